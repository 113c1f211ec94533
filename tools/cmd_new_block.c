/*
 * limber new-block NS.TYPE [--dir DIR]: create a block plugin project (one block source with its
 * descriptor, a CMakeLists.txt using find_package(limber), a test diagram and a conformance
 * test) that builds and passes as it is. Existing files are never overwritten.
 */
#include <ctype.h>
#include <errno.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "tools/cli.h"
#include "tools/new_block.h"

typedef struct nb_names {
    char ns[64], type[64], name[130], lib[130], type_file[64], target[130];
} nb_names;

static int is_ident(const char *s, size_t n)
{
    if (n == 0 || !(isalpha((unsigned char)s[0]) || s[0] == '_')) {
        return 0;
    }
    for (size_t i = 1; i < n; i++) {
        if (!(isalnum((unsigned char)s[i]) || s[i] == '_')) {
            return 0;
        }
    }
    return 1;
}

static int make_names(const char *arg, nb_names *nm)
{
    const char *dot = strchr(arg, '.');
    size_t nl, tl;
    if (!dot || strchr(dot + 1, '.')) {
        return 0;
    }
    nl = (size_t)(dot - arg);
    tl = strlen(dot + 1);
    if (!is_ident(arg, nl) || !is_ident(dot + 1, tl) || nl >= sizeof nm->ns ||
        tl >= sizeof nm->type) {
        return 0;
    }
    memcpy(nm->ns, arg, nl);
    nm->ns[nl] = 0;
    memcpy(nm->type, dot + 1, tl + 1);
    for (size_t i = 0; i <= tl; i++) {
        nm->type_file[i] = (char)tolower((unsigned char)nm->type[i]);
    }
    snprintf(nm->name, sizeof nm->name, "%s.%s", nm->ns, nm->type);
    snprintf(nm->lib, sizeof nm->lib, "%s.%s", nm->ns, nm->type_file);
    snprintf(nm->target, sizeof nm->target, "%s_%s", nm->ns, nm->type_file);
    return 1;
}

/* Write line with the placeholders replaced. */
static void put_line(FILE *f, const char *line, const nb_names *nm)
{
    static const char *const keys[] = {"@NS@",        "@TYPE@",   "@NAME@",   "@LIB@",
                                       "@TYPE_FILE@", "@TARGET@", "@VERSION@"};
    const char *vals[] = {nm->ns,        nm->type,   nm->name,         nm->lib,
                          nm->type_file, nm->target, LB_VERSION_STRING};
    while (*line) {
        size_t k = 0, n = sizeof keys / sizeof keys[0];
        for (; k < n && strncmp(line, keys[k], strlen(keys[k])) != 0; k++) {
        }
        if (k < n) {
            fputs(vals[k], f);
            line += strlen(keys[k]);
        } else {
            fputc(*line++, f);
        }
    }
    fputc('\n', f);
}

/* The template's path with placeholders, under dir. */
static void file_path(const char *dir, const char *tpl, const nb_names *nm, char *out, size_t size)
{
    FILE *f;
    char *text = NULL;
    size_t len = 0;
    f = open_memstream(&text, &len);
    if (!f) {
        out[0] = 0;
        return;
    }
    fprintf(f, "%s/", dir);
    put_line(f, tpl, nm);
    fclose(f);
    if (len > 0) {
        text[len - 1] = 0; /* the newline put_line added */
    }
    snprintf(out, size, "%s", text);
    free(text);
}

static int make_dir(const char *path)
{
    if (mkdir(path, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "limber new-block: cannot create '%s': %s\n", path, strerror(errno));
        return 0;
    }
    return 1;
}

static int write_file(const char *path, const char *const *lines, const nb_names *nm)
{
    FILE *f = fopen(path, "w");
    int ok;
    if (!f) {
        fprintf(stderr, "limber new-block: cannot write '%s': %s\n", path, strerror(errno));
        return 0;
    }
    for (int i = 0; lines[i]; i++) {
        put_line(f, lines[i], nm);
    }
    ok = !ferror(f);
    ok &= fclose(f) == 0;
    if (!ok) {
        fprintf(stderr, "limber new-block: cannot write '%s'\n", path);
    }
    return ok;
}

static int create_project(const char *dir, const nb_names *nm)
{
    char path[1024], sub[1100];
    struct stat st;
    /* Refuse before writing anything, so a second run cannot clobber edited files. */
    for (int i = 0; nb_templates[i].path; i++) {
        file_path(dir, nb_templates[i].path, nm, path, sizeof path);
        if (stat(path, &st) == 0) {
            fprintf(stderr, "limber new-block: '%s' exists; not overwriting anything\n", path);
            return CLI_BAD_INPUT;
        }
    }
    snprintf(sub, sizeof sub, "%s/test", dir);
    if (!make_dir(dir) || !make_dir(sub)) {
        return CLI_BAD_INPUT;
    }
    for (int i = 0; nb_templates[i].path; i++) {
        file_path(dir, nb_templates[i].path, nm, path, sizeof path);
        if (!write_file(path, nb_templates[i].lines, nm)) {
            return CLI_BAD_INPUT;
        }
        printf("created %s\n", path);
    }
    printf("build and test it:\n  cmake -S %s -B %s/build -DCMAKE_PREFIX_PATH=<limber prefix>\n"
           "  cmake --build %s/build && ctest --test-dir %s/build\n",
           dir, dir, dir, dir);
    return CLI_OK;
}

typedef struct nb_args {
    const char *dir;
} nb_args;

static const cli_opt nb_opts[] = {
    {.name = "dir",
     .kind = CLI_STRING,
     .metavar = "DIR",
     .offset = offsetof(nb_args, dir),
     .help = "the project folder (default: the library name, e.g.\nacme.widget)"},
    {0}};

const cli_command cli_cmd_new_block = {
    .name = "new-block",
    .synopsis = "NAMESPACE.TYPE [--dir DIR]",
    .summary = "create a block plugin project",
    .opts = nb_opts,
    .epilog = "Creates DIR with the block source, CMakeLists.txt (find_package(limber)),\n"
              "README.md, test/type.xml (the type in lower case) and a conformance test.\n",
    .pos_name = "block name",
    .min_pos = 1,
    .max_pos = 1};

int cmd_new_block(int argc, char **argv)
{
    const char *name;
    nb_args a = {NULL};
    nb_names nm;
    cli_common c;
    int rc;
    cli_common_init(&c);
    rc = cli_opts_parse(&cli_cmd_new_block, argc, argv, &a, &c);
    if (rc != CLI_OK) {
        cli_common_free(&c);
        return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
    }
    name = c.args.val[0];
    memset(&nm, 0, sizeof nm);
    if (!make_names(name, &nm)) {
        fprintf(stderr,
                "limber new-block: '%s' is not NAMESPACE.TYPE (two identifiers joined by one "
                "dot, e.g. acme.Widget)\n",
                name);
        cli_common_free(&c);
        return CLI_BAD_INPUT;
    }
    rc = create_project(a.dir ? a.dir : nm.lib, &nm);
    cli_common_free(&c);
    return rc;
}
