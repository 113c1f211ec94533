/*
 * Every diagram in diagrams/ (and diagrams/subsystems/) survives conversion: XML -> JSON -> XML
 * gives the same model (compared through lb_model_dump, which leaves out source locations), and
 * each file's twin in the other format is the same model.
 */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>

#include "limber/limber.h"
#include "testlib.h"

static char *dump_file(lb_context *ctx, const char *path)
{
    lb_model *m = NULL;
    lb_diag d;
    char *s = NULL;
    lb_diag_clear(&d);
    if (lb_model_load(ctx, path, LB_FORMAT_AUTO, &m, &d) == LB_OK) {
        s = lb_model_dump(m);
    } else {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "%s\n", buf);
    }
    lb_model_destroy(m);
    return s;
}

/* Load path, write it in fmt, read that back (named like the original so src= resolves the
 * same way) and return the dump of the result. */
static char *dump_converted(lb_context *ctx, const char *path, lb_format fmt)
{
    lb_model *m = NULL, *back = NULL;
    lb_diag d;
    char *text = NULL, *s = NULL;
    lb_diag_clear(&d);
    if (lb_model_load(ctx, path, LB_FORMAT_AUTO, &m, &d) == LB_OK &&
        lb_model_write_string(m, fmt, &text, &d) == LB_OK &&
        lb_model_load_string(ctx, text, strlen(text), fmt, path, &back, &d) == LB_OK) {
        s = lb_model_dump(back);
    } else {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "%s: %s\n", path, buf);
    }
    lb_free(ctx, text);
    lb_model_destroy(m);
    lb_model_destroy(back);
    return s;
}

static int same(const char *a, const char *b)
{
    return a && b && strcmp(a, b) == 0;
}

static int check_dir(lb_context *ctx, const char *dir)
{
    DIR *dp = opendir(dir);
    struct dirent *de;
    int files = 0;
    if (!dp) {
        return 0;
    }
    while ((de = readdir(dp))) {
        const char *name = de->d_name;
        size_t len = strlen(name);
        char path[1024], twin[1024];
        int is_xml = len > 4 && strcmp(name + len - 4, ".xml") == 0;
        int is_json = len > 5 && strcmp(name + len - 5, ".json") == 0;
        char *orig, *via_json, *via_xml, *other;
        if (!is_xml && !is_json) {
            continue;
        }
        files++;
        snprintf(path, sizeof path, "%s/%s", dir, name);
        snprintf(twin, sizeof twin, "%s/%.*s.%s", dir, (int)(len - (is_xml ? 4 : 5)), name,
                 is_xml ? "json" : "xml");
        orig = dump_file(ctx, path);
        via_json = dump_converted(ctx, path, LB_FORMAT_JSON);
        via_xml = dump_converted(ctx, path, LB_FORMAT_XML);
        other = dump_file(ctx, twin);
        CHECK(orig != NULL);
        if (!same(orig, via_json) || !same(orig, via_xml)) {
            lb_test_fail(__FILE__, __LINE__, "%s does not survive conversion", path);
        }
        if (!same(orig, other)) {
            lb_test_fail(__FILE__, __LINE__, "%s and its twin %s differ", path, twin);
        }
        lb_free(ctx, orig);
        lb_free(ctx, via_json);
        lb_free(ctx, via_xml);
        lb_free(ctx, other);
    }
    closedir(dp);
    return files;
}

int main(void)
{
    lb_context *ctx = lb_context_create(NULL);
    int n = check_dir(ctx, LIMBER_SOURCE_DIR "/diagrams") +
            check_dir(ctx, LIMBER_SOURCE_DIR "/diagrams/subsystems");
    printf("round trip over %d diagram files\n", n);
    CHECK(n >= 14);
    lb_context_destroy(ctx);
    return lb_test_report("test_roundtrip");
}
