/*
 * Plugin loading through the public API: the refusals (each naming the file), the search path,
 * a diagram's <use library> in XML and JSON with its round trip, and a run through a plugin
 * type; and trust: a file that is not a limber plugin never runs code (its dynamic symbol table
 * is read before dlopen), relative search-path entries are ignored, files that are not regular
 * files are refused without blocking. The plugins are built from the C files in tests/plugins
 * into LIMBER_TEST_PLUGIN_DIR.
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "limber/conformance.h"
#include "limber/limber.h"
#include "limber/plugin.h"
#include "testlib.h"

#ifndef LIMBER_TEST_PLUGIN_DIR
#define LIMBER_TEST_PLUGIN_DIR "plugins"
#endif
#define PLUGIN(name) LIMBER_TEST_PLUGIN_DIR "/" name ".so"

static lb_context *quiet_context(void)
{
    lb_context *ctx = lb_context_create(NULL);
    if (ctx) {
        lb_context_set_logger(ctx, NULL, NULL);
    }
    return ctx;
}

static int type_count(const lb_context *ctx)
{
    int n = 0;
    while (lb_context_type_at(ctx, n)) {
        n++;
    }
    return n;
}

/* Loading name must fail with st, the diagnostic naming file, its message containing words. */
static void expect_refused(lb_context *ctx, const char *path, lb_status st, const char *words)
{
    lb_diag d;
    int before = type_count(ctx);
    lb_diag_clear(&d);
    CHECK(lb_context_load_plugin(ctx, path, NULL, &d) == st);
    CHECK(strcmp(d.file, path) == 0);
    if (!strstr(d.message, words)) {
        lb_test_fail(__FILE__, __LINE__, "%s: expected '%s' in '%s'", path, words, d.message);
    }
    CHECK(type_count(ctx) == before); /* a refused plugin registers nothing */
}

static void test_refusals(void)
{
    lb_context *ctx = quiet_context();
    const lb_library *lib = NULL;
    lb_diag d;
    char want[1024];
    lb_diag_clear(&d);
    CHECK(lb_context_load_plugin(ctx, PLUGIN("good"), &lib, &d) == LB_OK);
    CHECK(lib != NULL && lib->n_types == 1);
    CHECK(lb_context_find_type(ctx, "test.Gain") != NULL);
    /* The same file again is a no-op, not a duplicate. */
    CHECK(lb_context_load_plugin(ctx, PLUGIN("good"), NULL, &d) == LB_OK);
    snprintf(want, sizeof want, "block type 'test.Gain' is defined twice: in %s and in %s",
             PLUGIN("good"), PLUGIN("duplicate"));
    expect_refused(ctx, PLUGIN("duplicate"), LB_ERR_MODEL, want);
    expect_refused(ctx, PLUGIN("abi_major"), LB_ERR_MODEL,
                   "the plugin library was built for block ABI 2.0, this limber has ABI 1.2");
    expect_refused(ctx, PLUGIN("no_symbol"), LB_ERR_MODEL,
                   "not a limber plugin: it exports no 'limber_library' symbol");
    expect_refused(ctx, PLUGIN("short_size"), LB_ERR_MODEL,
                   "block type 'test.Short' of library 'short' has struct_size");
    expect_refused(ctx, PLUGIN("no_namespace"), LB_ERR_MODEL,
                   "block type 'Gain2' of library 'bare' has no namespace");
    expect_refused(ctx, PLUGIN("does_not_exist"), LB_ERR_IO, "cannot load plugin");
    lb_context_destroy(ctx);
}

static void test_search_path(void)
{
    lb_context *ctx = quiet_context();
    const lb_library *lib = NULL;
    lb_diag d;
    lb_diag_clear(&d);
    CHECK(lb_context_set_plugin_path(ctx, "/nonexistent/dir::" LIMBER_TEST_PLUGIN_DIR) == LB_OK);
    CHECK(lb_context_use_library(ctx, "nope", NULL, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "library 'nope' is not on the plugin search path: no nope.so in "
                            "/nonexistent/dir, " LIMBER_TEST_PLUGIN_DIR) != NULL);
    lb_diag_clear(&d);
    CHECK(lb_context_use_library(ctx, "../plugins/good", NULL, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "is not a library name") != NULL);
    lb_diag_clear(&d);
    CHECK(lb_context_use_library(ctx, "good", &lib, &d) == LB_OK);
    CHECK(lib != NULL && lb_context_find_type(ctx, "test.Gain") != NULL);
    /* Known by its file stem and by its library name once loaded. */
    CHECK(lb_context_use_library(ctx, "test", NULL, &d) == LB_OK);
    CHECK(lb_context_set_plugin_path(ctx, "") == LB_OK);
    lb_diag_clear(&d);
    CHECK(lb_context_use_library(ctx, "other", NULL, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "the path is empty (set LIMBER_PLUGIN_PATH)") != NULL);
    lb_context_destroy(ctx);
}

/* ---- diagrams using a library ------------------------------------------------------------ */

static const char xml_diagram[] =
    "<diagram schema=\"1\" name=\"uses\">\n"
    "  <use library=\"good\"/>\n"
    "  <simulation stop_time=\"0.2\" solver=\"euler\" step=\"0.1\"/>\n"
    "  <block name=\"c\" type=\"Constant\"><param name=\"value\" value=\"1.5\"/></block>\n"
    "  <block name=\"g\" type=\"test.Gain\"><param name=\"k\" value=\"3\"/></block>\n"
    "  <connect from=\"c.y\" to=\"g.u\"/>\n"
    "  <log signal=\"g.y\" name=\"y\"/>\n"
    "</diagram>\n";

static const char json_diagram[] =
    "{\"schema\": 1, \"name\": \"uses\", \"use\": [\"good\"],\n"
    " \"simulation\": {\"stop_time\": 0.2, \"solver\": \"euler\", \"step\": 0.1},\n"
    " \"blocks\": {\"c\": {\"type\": \"Constant\", \"params\": {\"value\": 1.5}},\n"
    "            \"g\": {\"type\": \"test.Gain\", \"params\": {\"k\": 3}}},\n"
    " \"connections\": [{\"from\": \"c.y\", \"to\": \"g.u\"}],\n"
    " \"log\": [{\"signal\": \"g.y\", \"name\": \"y\"}]}\n";

typedef struct rows {
    int n;
    double last;
} rows;

static int on_row(void *user, double t, const double *v, int n)
{
    rows *r = user;
    (void)t;
    r->n++;
    r->last = n > 0 ? v[0] : NAN;
    return 0;
}

static void run_diagram(const char *text, lb_format fmt, const char *name)
{
    lb_context *ctx = quiet_context();
    lb_model *m = NULL, *back = NULL;
    lb_system *sys = NULL;
    lb_sim_options o;
    lb_sink sink;
    rows r = {0, 0};
    lb_sim_stats stats;
    char *out = NULL, *d1 = NULL, *d2 = NULL;
    lb_diag d;
    lb_diag_clear(&d);
    lb_context_set_plugin_path(ctx, LIMBER_TEST_PLUGIN_DIR);
    CHECK(lb_model_load_string(ctx, text, strlen(text), fmt, name, &m, &d) == LB_OK);
    if (!m) {
        fprintf(stderr, "%s: %s\n", name, d.message);
        lb_context_destroy(ctx);
        return;
    }
    CHECK(lb_system_compile(ctx, m, &sys, &d) == LB_OK);
    memset(&sink, 0, sizeof sink);
    sink.user = &r;
    sink.row = on_row;
    lb_sim_options_init(&o);
    CHECK(sys && lb_system_simulate(sys, &o, &sink, &stats, &d) == LB_OK);
    if (d.status != LB_OK) {
        fprintf(stderr, "%s: %s\n", name, d.message);
    }
    CHECK(r.n >= 2);
    CHECK_NEAR(r.last, 4.5, 0.0); /* y = k u = 3 * 1.5 exactly */
    /* The use survives writing in either format and reading back. */
    d1 = lb_model_dump(m);
    CHECK(d1 && strstr(d1, "use \"good\"\n") != NULL);
    for (int f = 0; f < 2; f++) {
        lb_format wf = f ? LB_FORMAT_JSON : LB_FORMAT_XML;
        CHECK(lb_model_write_string(m, wf, &out, &d) == LB_OK);
        CHECK(out && strstr(out, f ? "\"use\": [\"good\"]" : "<use library=\"good\"/>"));
        CHECK(out && lb_model_load_string(ctx, out, strlen(out), wf, "back", &back, &d) == LB_OK);
        d2 = back ? lb_model_dump(back) : NULL;
        CHECK(d1 && d2 && strcmp(d1, d2) == 0);
        lb_free(ctx, d2);
        lb_free(ctx, out);
        lb_model_destroy(back);
        back = NULL;
    }
    lb_free(ctx, d1);
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
}

static void test_use_missing(void)
{
    static const char text[] =
        "<diagram schema=\"1\">\n  <use library=\"acme.flex\"/>\n</diagram>\n";
    static const char nested[] = "<diagram schema=\"1\">\n  <subsystem name=\"s\">\n"
                                 "    <use library=\"good\"/>\n  </subsystem>\n</diagram>\n";
    lb_context *ctx = quiet_context();
    lb_model *m = NULL;
    lb_diag d;
    char buf[2048];
    lb_diag_clear(&d);
    lb_context_set_plugin_path(ctx, "/no/such/dir");
    CHECK(lb_model_load_string(ctx, text, strlen(text), LB_FORMAT_XML, "u.xml", &m, &d) ==
          LB_ERR_MODEL);
    lb_diag_format(&d, buf, sizeof buf);
    CHECK(strcmp(buf, "u.xml:2:3: error: library 'acme.flex' is not on the plugin search path: "
                      "no acme.flex.so in /no/such/dir") == 0);
    fprintf(stderr, "%s\n", buf);
    /* Without a context the model is only read (the readers' own tests do that). */
    CHECK(lb_model_load_string(NULL, text, strlen(text), LB_FORMAT_XML, "u.xml", &m, &d) == LB_OK);
    lb_model_destroy(m);
    m = NULL;
    lb_diag_clear(&d);
    CHECK(lb_model_load_string(ctx, nested, strlen(nested), LB_FORMAT_XML, "n.xml", &m, &d) ==
          LB_ERR_MODEL);
    CHECK(strstr(d.message, "<use> is only allowed at the top level") != NULL);
    lb_context_destroy(ctx);
}

static void test_plugin_conformance(void)
{
    lb_context *ctx = quiet_context();
    const lb_library *lib = NULL;
    lb_conformance_options o;
    lb_conformance_result r;
    lb_diag d;
    lb_diag_clear(&d);
    CHECK(lb_context_load_plugin(ctx, PLUGIN("good"), &lib, &d) == LB_OK);
    lb_conformance_options_init(&o);
    o.plugin = 1;
    CHECK(lib && lb_conformance_run(lib->types[0], &o, &r) == LB_OK);
    CHECK(r.failures == 0 && r.checks > 10);
    lb_context_destroy(ctx);
}

/* ---- trust -------------------------------------------------------------------------------- */

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static void test_trust(void)
{
    lb_context *ctx = quiet_context();
    char dir[] = "/tmp/limber-test-plugin-XXXXXX", marker[64], fifo[64], text[64], cwd[4096];
    lb_diag d;
    FILE *f;
    void *h;

    CHECK(mkdtemp(dir) != NULL);
    snprintf(marker, sizeof marker, "%s/marker", dir);
    snprintf(fifo, sizeof fifo, "%s/fifo.so", dir);
    snprintf(text, sizeof text, "%s/text.so", dir);
    CHECK(setenv("LIMBER_EVIL_MARKER", marker, 1) == 0);

    /* evil.so has a constructor that writes the marker and no limber_library: refused by file
     * and by name from the search path, and the constructor never ran. */
    expect_refused(ctx, PLUGIN("evil"), LB_ERR_MODEL,
                   "not a limber plugin: it exports no 'limber_library' symbol");
    CHECK(lb_context_set_plugin_path(ctx, LIMBER_TEST_PLUGIN_DIR) == LB_OK);
    lb_diag_clear(&d);
    CHECK(lb_context_use_library(ctx, "evil", NULL, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "not a limber plugin") != NULL);
    CHECK(!exists(marker));

    /* A FIFO must not block the loader; a directory and a text file are not plugins. */
    CHECK(mkfifo(fifo, 0600) == 0);
    expect_refused(ctx, fifo, LB_ERR_MODEL, "not a limber plugin: it is not a regular file");
    expect_refused(ctx, dir, LB_ERR_MODEL, "not a limber plugin: it is not a regular file");
    f = fopen(text, "w");
    CHECK(f != NULL && fputs("INPUT(-lc)\n", f) >= 0 && fclose(f) == 0);
    expect_refused(ctx, text, LB_ERR_MODEL, "not a limber plugin: it is not an ELF file");

    /* A relative search-path entry is ignored, even where it would name the plugin folder. */
    CHECK(getcwd(cwd, sizeof cwd) != NULL);
    CHECK(chdir(LIMBER_TEST_PLUGIN_DIR "/..") == 0);
    CHECK(lb_context_set_plugin_path(ctx, "plugins") == LB_OK);
    lb_diag_clear(&d);
    CHECK(lb_context_use_library(ctx, "good", NULL, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "no good.so in plugins (ignored: not absolute)") != NULL);
    CHECK(lb_context_find_type(ctx, "test.Gain") == NULL);
    CHECK(chdir(cwd) == 0);

    /* Folders for src= files must exist. */
    CHECK(lb_context_allow_path(ctx, "/no/such/folder") == LB_ERR_USAGE);
    CHECK(lb_context_allow_path(ctx, marker) == LB_ERR_USAGE);
    CHECK(lb_context_allow_path(ctx, dir) == LB_OK);
    lb_context_destroy(ctx);

    /* The control: loading evil.so does run its constructor, so the checks above could fail. */
    h = dlopen(PLUGIN("evil"), RTLD_NOW | RTLD_LOCAL);
    CHECK(h != NULL && exists(marker));
    if (h != NULL) {
        dlclose(h);
    }
    unlink(marker);
    unlink(fifo);
    unlink(text);
    rmdir(dir);
}

int main(void)
{
    test_refusals();
    test_search_path();
    run_diagram(xml_diagram, LB_FORMAT_XML, "uses.xml");
    run_diagram(json_diagram, LB_FORMAT_JSON, "uses.json");
    test_use_missing();
    test_plugin_conformance();
    test_trust();
    return lb_test_report("plugin");
}
