/*
 * The page writers of anim_html.h.
 */
#include <cjson/cJSON.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "tools/anim_html.h"
#include "tools/numfmt.h"

void anim_put(anim_writer *w, const char *s)
{
    if (fputs(s, w->f) == EOF) {
        w->err = 1;
    }
}

void anim_put_html(anim_writer *w, const char *s)
{
    for (; *s; s++) {
        const char *e = *s == '&'   ? "&amp;"
                        : *s == '<' ? "&lt;"
                        : *s == '>' ? "&gt;"
                        : *s == '"' ? "&quot;"
                                    : NULL;
        if (e) {
            anim_put(w, e);
        } else if (fputc(*s, w->f) == EOF) {
            w->err = 1;
        }
    }
}

static void comma(anim_writer *w)
{
    if (!w->first) {
        anim_put(w, ",");
    }
    w->first = 0;
}

void anim_json_open(anim_writer *w, char bracket)
{
    char s[2] = {bracket, 0};
    comma(w);
    anim_put(w, s);
    w->first = 1;
}

void anim_json_close(anim_writer *w, char bracket)
{
    char s[2] = {bracket, 0};
    anim_put(w, s);
    w->first = 0;
}

void anim_json_key(anim_writer *w, const char *key)
{
    anim_json_str(w, key);
    anim_put(w, ":");
    w->first = 1; /* the value follows without a comma */
}

void anim_json_num(anim_writer *w, double v)
{
    char buf[CLI_NUM_MAX];
    comma(w);
    if (v != v || v - v != 0) {
        anim_put(w, "null");
        return;
    }
    cli_num_format(buf, v);
    anim_put(w, buf);
}

void anim_json_nums(anim_writer *w, const double *v, size_t n, size_t stride)
{
    anim_json_open(w, '[');
    for (size_t i = 0; i < n; i++) {
        anim_json_num(w, v[i * stride]);
    }
    anim_json_close(w, ']');
}

/* cJSON escapes the string for JSON; '<' is escaped once more so that no text of the data can
 * end the <script> element it is in ("</script>") or open a comment there. */
void anim_json_str(anim_writer *w, const char *s)
{
    cJSON *item;
    char *text;
    comma(w);
    if (!s) {
        anim_put(w, "null");
        return;
    }
    item = cJSON_CreateString(s);
    text = item ? cJSON_PrintUnformatted(item) : NULL;
    if (!text) {
        w->err = 1;
    } else {
        for (const char *p = text; *p; p++) {
            if (*p == '<') {
                anim_put(w, "\\u003c");
            } else if (fputc(*p, w->f) == EOF) {
                w->err = 1;
            }
        }
    }
    cJSON_free(text);
    cJSON_Delete(item);
}

int anim_put_script_file(anim_writer *w, const char *path)
{
    FILE *f = fopen(path, "rb");
    char *text = NULL;
    long len = -1;
    int rc = -1;
    if (!f) {
        fprintf(stderr, "limber animate: cannot read '%s': %s\n", path, strerror(errno));
        return -1;
    }
    if (fseek(f, 0, SEEK_END) == 0 && (len = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0) {
        text = malloc((size_t)len + 1);
    }
    if (!text || fread(text, 1, (size_t)len, f) != (size_t)len) {
        fprintf(stderr, "limber animate: cannot read '%s': %s\n", path,
                text ? strerror(errno ? errno : EIO) : "out of memory");
    } else {
        text[len] = 0;
        if (memchr(text, 0, (size_t)len)) {
            fprintf(stderr, "limber animate: '%s' is not a script (it holds a NUL byte)\n", path);
        } else {
            int closes = 0;
            for (const char *p = text; (p = strchr(p, '<')) != NULL && !closes; p++) {
                closes = strncasecmp(p, "</script", 8) == 0;
            }
            if (closes) {
                fprintf(stderr,
                        "limber animate: '%s' holds \"</script\": it cannot be inlined "
                        "into the page\n",
                        path);
            } else {
                anim_put(w, "<script>\n");
                anim_put(w, text);
                anim_put(w, "\n</script>\n");
                rc = 0;
            }
        }
    }
    free(text);
    fclose(f);
    return rc;
}
