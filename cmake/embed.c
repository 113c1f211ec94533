/*
 * A build helper, not part of limber: writes text files into a C source as NUL-terminated char
 * arrays, so that the pages of limber animate (tools/anim/*.js, *.css) are edited as the
 * JavaScript and CSS they are and still built into the program (CMakeLists.txt runs it).
 *
 *   limber_embed OUT.c HEADER NAME=FILE...
 *
 * OUT.c includes "HEADER" (which declares the arrays) and defines `const char NAME[]` for each
 * file. An array initializer, not a string literal, because ISO C bounds the length of a
 * literal (4095 characters) and the scripts are longer.
 */
#include <stdio.h>
#include <string.h>

static int embed(FILE *out, const char *name, const char *path)
{
    FILE *in = fopen(path, "rb");
    int c, n = 0;
    if (!in) {
        perror(path);
        return 1;
    }
    fprintf(out, "\n/* %s */\nconst char %s[] = {", path, name);
    while ((c = fgetc(in)) != EOF) {
        fprintf(out, "%s%d,", n++ % 20 ? "" : "\n    ", c);
    }
    fprintf(out, "\n    0};\n");
    if (ferror(in)) {
        perror(path);
        fclose(in);
        return 1;
    }
    fclose(in);
    return 0;
}

int main(int argc, char **argv)
{
    FILE *out;
    int status = 0;
    if (argc < 4) {
        fprintf(stderr, "usage: limber_embed OUT.c HEADER NAME=FILE...\n");
        return 2;
    }
    out = fopen(argv[1], "w");
    if (!out) {
        perror(argv[1]);
        return 1;
    }
    fprintf(out, "/* Written by cmake/embed.c from the files named below: edit those. */\n");
    fprintf(out, "#include \"%s\"\n", argv[2]);
    for (int k = 3; k < argc && status == 0; k++) {
        char *eq = strchr(argv[k], '=');
        if (!eq) {
            fprintf(stderr, "limber_embed: '%s' is not NAME=FILE\n", argv[k]);
            status = 2;
            break;
        }
        *eq = 0;
        status = embed(out, argv[k], eq + 1);
    }
    if (fclose(out) != 0 || status != 0) {
        remove(argv[1]);
        return status ? status : 1;
    }
    return 0;
}
