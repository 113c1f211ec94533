/*
 * Tests of the diagram readers and writers (engine/io) and the model tree (engine/core/model.c).
 *
 * Run from tests/ (ctest sets the working directory): data files live in tests/io/. Expected
 * line:col values are counted by hand in the texts below (1-based, bytes).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "engine/core/model.h"
#include "testlib.h"

/* ---- helpers --------------------------------------------------------------------------- */

static lb_model *load_file(const char *path)
{
    lb_model *m = NULL;
    lb_diag d;
    char msg[2048];
    if (lb_model_load(NULL, path, LB_FORMAT_AUTO, &m, &d) != LB_OK) {
        lb_diag_format(&d, msg, sizeof msg);
        lb_test_fail(__FILE__, __LINE__, "loading %s: %s", path, msg);
        return NULL;
    }
    return m;
}

static lb_model *load_text(const char *text, lb_format fmt, const char *name)
{
    lb_model *m = NULL;
    lb_diag d;
    char msg[2048];
    if (lb_model_load_string(NULL, text, strlen(text), fmt, name, &m, &d) != LB_OK) {
        lb_diag_format(&d, msg, sizeof msg);
        lb_test_fail(__FILE__, __LINE__, "loading text %s: %s", name ? name : "(null)", msg);
        return NULL;
    }
    return m;
}

/* Loading text must fail with status st and exactly the formatted message want. */
static void expect_error_at(int line, const char *text, lb_format fmt, const char *name,
                            lb_status st, const char *want)
{
    lb_model *m = (lb_model *)&m; /* must be reset to NULL on failure */
    lb_diag d;
    char got[2048];
    lb_status rc = lb_model_load_string(NULL, text, strlen(text), fmt, name, &m, &d);

    lb_test_checks++;
    lb_diag_format(&d, got, sizeof got);
    if (rc != st || d.status != st || m != NULL || strcmp(got, want) != 0) {
        lb_test_fail(__FILE__, line, "status %d (want %d), message\n  got:  %s\n  want: %s",
                     (int)rc, (int)st, got, want);
    }
}
#define EXPECT_ERROR(text, fmt, name, st, want) expect_error_at(__LINE__, text, fmt, name, st, want)

static int dumps_equal(const lb_model *a, const lb_model *b)
{
    char *da = lb_model_dump(a), *db = lb_model_dump(b);
    int same = da != NULL && db != NULL && strcmp(da, db) == 0;
    if (!same) {
        fprintf(stderr, "--- dump a ---\n%s--- dump b ---\n%s", da ? da : "(null)",
                db ? db : "(null)");
    }
    lb_free(NULL, da); /* the models here are loaded without a context */
    lb_free(NULL, db);
    return same;
}

static char *write_text(const lb_model *m, lb_format fmt)
{
    char *s = NULL;
    lb_diag d;
    CHECK(lb_model_write_string(m, fmt, &s, &d) == LB_OK);
    return s;
}

/* ---- twins and round trips ------------------------------------------------------------- */

static void test_twins(void)
{
    lb_model *x = load_file("io/pitch.xml"), *j = load_file("io/pitch.json");
    const lb_mblock *ctrl;

    CHECK(x != NULL && j != NULL);
    if (x == NULL || j == NULL) {
        lb_model_destroy(x);
        lb_model_destroy(j);
        return;
    }
    CHECK(dumps_equal(x, j));
    CHECK(x->schema == 1 && strcmp(x->name, "pitch_loop") == 0);
    CHECK(x->root.n_blocks == 4 && x->root.n_conns == 4 && x->n_logs == 1);
    CHECK(x->n_settings == 4 && strcmp(x->settings[2].name, "step") == 0);
    CHECK(strcmp(x->settings[2].value, "1e-3") == 0);  /* XML keeps the text as written */
    CHECK(strcmp(j->settings[2].value, "0.001") == 0); /* JSON: shortest round-trip text */
    CHECK(x->n_files == 1 && strcmp(x->files[0], "io/pitch.xml") == 0);
    CHECK(x->root.file == x->files[0]);

    /* <block name="ctrl" ...> starts line 11, column 3 of pitch.xml. */
    ctrl = &x->root.blocks[2];
    CHECK(strcmp(ctrl->name, "ctrl") == 0 && ctrl->loc.line == 11 && ctrl->loc.col == 3);
    CHECK(ctrl->loc.pointer == NULL && ctrl->loc.file == x->files[0]);
    /* its second <param> is on line 12 after the first: column 39 */
    CHECK(ctrl->n_params == 2 && ctrl->params[1].loc.line == 12 && ctrl->params[1].loc.col == 39);
    /* "ctrl": key at line 7, column 5 of pitch.json */
    ctrl = &j->root.blocks[2];
    CHECK(ctrl->loc.line == 7 && ctrl->loc.col == 5);
    CHECK(ctrl->loc.pointer != NULL && strcmp(ctrl->loc.pointer, "/blocks/ctrl") == 0);
    CHECK(strcmp(ctrl->params[0].loc.pointer, "/blocks/ctrl/params/num") == 0);
    CHECK(ctrl->params[0].loc.line == 7 && ctrl->params[0].loc.col == 48);
    /* the subsystem and its contents */
    CHECK(x->root.blocks[3].sys != NULL && x->root.blocks[3].src == NULL);
    CHECK(strcmp(x->root.blocks[3].type, "subsystem") == 0);
    CHECK(x->root.blocks[3].sys->n_inports == 1 && x->root.blocks[3].sys->n_blocks == 1);
    CHECK(strcmp(j->root.blocks[3].sys->conns[1].loc.pointer, "/blocks/airframe/connections/1") ==
          0);
    lb_model_destroy(x);
    lb_model_destroy(j);
}

/* load -> write in either format -> load gives the same dump, and writing is stable. */
static void round_trip(const char *path)
{
    static const lb_format fmts[] = {LB_FORMAT_XML, LB_FORMAT_JSON};
    lb_model *m = load_file(path);
    int i;

    if (m == NULL) {
        return;
    }
    for (i = 0; i < 2; i++) {
        char *t1 = write_text(m, fmts[i]), *t2 = NULL;
        /* named inside io/ so that src= files resolve as they did in the original */
        lb_model *back = t1 != NULL ? load_text(t1, fmts[i], "io/written") : NULL;
        CHECK(back != NULL);
        if (back != NULL) {
            CHECK(dumps_equal(m, back));
            t2 = write_text(back, fmts[i]);
            CHECK(t2 != NULL && strcmp(t1, t2) == 0);
        }
        lb_free(NULL, t1);
        lb_free(NULL, t2);
        lb_model_destroy(back);
    }
    lb_model_destroy(m);
}

static void test_round_trips(void)
{
    round_trip("io/pitch.xml");
    round_trip("io/pitch.json");
    round_trip("io/inc_main.xml");
    round_trip("io/inc_main.json");
    round_trip("io/leaf.json");
}

static void test_written_forms(void)
{
    static const char xml[] =
        "<diagram schema='1' name='w'>\n"
        "  <simulation stop_time='2.50' solver='rk4' zero_crossings='1'/>\n"
        "  <block name='a' type='Gain'><param name='k' value='1e-3'/>"
        "<param name='s' value='a &amp; &lt;b&gt; \"q\"'/></block>\n"
        "  <block name='b' type='Scope'/>\n"
        "  <subsystem name='s' src='sub_gain.xml'><param name='gain' value='4'/></subsystem>\n"
        "  <connect from='a.y' to='b.u1 b.u2'/>\n"
        "</diagram>\n";
    static const char want_xml[] =
        "<diagram schema=\"1\" name=\"w\">\n"
        "  <simulation stop_time=\"2.50\" solver=\"rk4\" zero_crossings=\"1\"/>\n"
        "  <block name=\"a\" type=\"Gain\">\n"
        "    <param name=\"k\" value=\"1e-3\"/>\n"
        "    <param name=\"s\" value=\"a &amp; &lt;b&gt; &quot;q&quot;\"/>\n"
        "  </block>\n"
        "  <block name=\"b\" type=\"Scope\"/>\n"
        "  <subsystem name=\"s\" src=\"sub_gain.xml\">\n"
        "    <param name=\"gain\" value=\"4\"/>\n"
        "  </subsystem>\n"
        "  <connect from=\"a.y\" to=\"b.u1 b.u2\"/>\n"
        "</diagram>\n";
    static const char want_json[] =
        "{\n"
        "  \"schema\": 1,\n"
        "  \"name\": \"w\",\n"
        "  \"simulation\": {\"stop_time\": 2.5, \"solver\": \"rk4\", \"zero_crossings\": 1},\n"
        "  \"blocks\": {\n"
        "    \"a\": {\"type\": \"Gain\", \"params\": {\"k\": 0.001, \"s\": \"a & <b> "
        "\\\"q\\\"\"}},\n"
        "    \"b\": {\"type\": \"Scope\"},\n"
        "    \"s\": {\"type\": \"subsystem\", \"src\": \"sub_gain.xml\", \"params\": {\"gain\": "
        "4}}\n"
        "  },\n"
        "  \"connections\": [\n"
        "    {\"from\": \"a.y\", \"to\": [\"b.u1\", \"b.u2\"]}\n"
        "  ]\n"
        "}\n";
    lb_model *m = load_text(xml, LB_FORMAT_AUTO, "io/w.xml");
    char *s;

    if (m == NULL) {
        return;
    }
    CHECK(strcmp(m->root.blocks[0].params[1].value, "a & <b> \"q\"") == 0);
    s = write_text(m, LB_FORMAT_XML);
    CHECK(s != NULL && strcmp(s, want_xml) == 0);
    if (s != NULL && strcmp(s, want_xml) != 0) {
        fprintf(stderr, "%s", s);
    }
    lb_free(NULL, s);
    s = write_text(m, LB_FORMAT_JSON);
    CHECK(s != NULL && strcmp(s, want_json) == 0);
    if (s != NULL && strcmp(s, want_json) != 0) {
        fprintf(stderr, "%s", s);
    }
    lb_free(NULL, s);
    lb_model_destroy(m);
}

static void test_save(void)
{
    const char *dir = getenv("TMPDIR");
    char path[512];
    lb_model *m = load_file("io/pitch.json"), *back;
    lb_diag d;

    if (m == NULL) {
        return;
    }
    snprintf(path, sizeof path, "%s/limber_test_io_%ld.xml", dir != NULL ? dir : "/tmp",
             (long)getpid());
    CHECK(lb_model_save(m, path, LB_FORMAT_AUTO, &d) == LB_OK);
    back = load_file(path);
    CHECK(back != NULL && dumps_equal(m, back));
    lb_model_destroy(back);
    remove(path);
    CHECK(lb_model_save(m, "/tmp/limber_test_io.txt", LB_FORMAT_AUTO, &d) == LB_ERR_USAGE);
    CHECK(lb_model_save(m, "/nonexistent-dir/x.json", LB_FORMAT_AUTO, &d) == LB_ERR_IO);
    CHECK(strcmp(d.message, "cannot write '/nonexistent-dir/x.json': No such file or directory") ==
          0);
    lb_model_destroy(m);
}

/* ---- includes and fan-out -------------------------------------------------------------- */

static void test_includes(void)
{
    lb_model *x = load_file("io/inc_main.xml"), *j = load_file("io/inc_main.json");
    const lb_mblock *g1, *leaf;

    if (x == NULL || j == NULL) {
        lb_model_destroy(x);
        lb_model_destroy(j);
        return;
    }
    CHECK(dumps_equal(x, j));
    /* the root, sub_gain.xml and leaf.json, each recorded once though used twice */
    CHECK(x->n_files == 3);
    CHECK(x->n_files == 3 && strcmp(x->files[1], "io/sub_gain.xml") == 0 &&
          strcmp(x->files[2], "io/leaf.json") == 0);
    g1 = &x->root.blocks[1];
    CHECK(strcmp(g1->src, "sub_gain.xml") == 0 && g1->sys != NULL);
    CHECK(g1->n_params == 1 && strcmp(g1->params[0].name, "gain") == 0 &&
          strcmp(g1->params[0].value, "k*2") == 0);
    /* the included file's parameters are the subsystem's definitions */
    CHECK(g1->sys->n_defs == 1 && strcmp(g1->sys->defs[0].value, "1.5") == 0);
    CHECK(g1->sys->file == x->files[1] && g1->sys->blocks[0].loc.file == x->files[1]);
    /* its <block name="g"> is at line 6, column 3 of sub_gain.xml */
    CHECK(g1->sys->blocks[0].loc.line == 6 && g1->sys->blocks[0].loc.col == 3);
    /* the included file's own simulation, name and logs are not read */
    CHECK(x->n_settings == 0 && x->n_logs == 1 && strcmp(x->name, "inc") == 0);
    leaf = &g1->sys->blocks[1];
    CHECK(leaf->sys != NULL && leaf->sys->file == x->files[2]);
    CHECK(strcmp(leaf->sys->blocks[0].loc.pointer, "/blocks/b") == 0);
    CHECK(leaf->sys->blocks[0].loc.line == 4 && leaf->sys->blocks[0].loc.col == 13);
    CHECK(strcmp(leaf->sys->blocks[0].params[1].value, "[1, 2; 3, 4]") == 0);
    /* fan-out: "g1.u, g2.u" in XML and ["g1.u", "g2.u"] in JSON */
    CHECK(x->root.n_conns == 1 && x->root.conns[0].n_to == 2);
    CHECK(strcmp(x->root.conns[0].to[1], "g2.u") == 0 && j->root.conns[0].n_to == 2);
    lb_model_destroy(x);
    lb_model_destroy(j);
}

static void test_fanout_and_values(void)
{
    static const char xml[] = "<diagram schema=\"1\">\n"
                              "  <connect from=\"a.y\" to=\" b.u,c.u1 ,\n\td.u  \"/>\n"
                              "</diagram>";
    static const char json[] =
        "{\"schema\": 1, \"parameters\": {\"v\": [1, -2.5, \"Kp\"], \"t\": true, \"f\": false,"
        " \"e\": [], \"m\": [[1e300, 0.1], [\"a\", 2]], \"big\": 12345678901234567890},"
        " \"connections\": [{\"from\": \"a.y\", \"to\": \"b.u\"}]}";
    lb_model *m = load_text(xml, LB_FORMAT_XML, NULL);
    const lb_msys *r;

    if (m != NULL) {
        CHECK(m->root.n_conns == 1 && m->root.conns[0].n_to == 3);
        CHECK(m->root.conns[0].n_to == 3 && strcmp(m->root.conns[0].to[0], "b.u") == 0 &&
              strcmp(m->root.conns[0].to[1], "c.u1") == 0 &&
              strcmp(m->root.conns[0].to[2], "d.u") == 0);
        CHECK(m->n_files == 0 && m->root.conns[0].loc.file == NULL);
        lb_model_destroy(m);
    }
    m = load_text(json, LB_FORMAT_AUTO, NULL);
    if (m == NULL) {
        return;
    }
    r = &m->root;
    CHECK(r->n_defs == 6);
    CHECK(r->n_defs == 6 && strcmp(r->defs[0].value, "[1, -2.5, Kp]") == 0);
    CHECK(r->n_defs == 6 && strcmp(r->defs[1].value, "1") == 0 &&
          strcmp(r->defs[2].value, "0") == 0);
    CHECK(r->n_defs == 6 && strcmp(r->defs[3].value, "[]") == 0);
    CHECK(r->n_defs == 6 && strcmp(r->defs[4].value, "[1e+300, 0.1; a, 2]") == 0);
    CHECK(r->n_defs == 6 && strcmp(r->defs[5].value, "1.2345678901234567e+19") == 0);
    CHECK(r->n_conns == 1 && r->conns[0].n_to == 1 && strcmp(r->conns[0].to[0], "b.u") == 0);
    lb_model_destroy(m);
}

/* src= of a nameless string resolves against the working directory (tests/). */
static void test_include_from_string(void)
{
    static const char xml[] =
        "<diagram schema=\"1\"><subsystem name=\"l\" src=\"io/leaf.json\"/></diagram>";
    lb_model *m = load_text(xml, LB_FORMAT_AUTO, NULL);
    if (m != NULL) {
        CHECK(m->root.blocks[0].sys->n_blocks == 1);
        CHECK(m->n_files == 1 && strcmp(m->files[0], "io/leaf.json") == 0);
        lb_model_destroy(m);
    }
}

/* ---- errors ---------------------------------------------------------------------------- */

static void test_xml_errors(void)
{
    const lb_format X = LB_FORMAT_XML;
    EXPECT_ERROR("<diagram schema=\"1\">\n  <block name=\"a\" type=\"Gain\">\n</diagram>\n", X,
                 "t.xml", LB_ERR_PARSE,
                 "t.xml:3:11: error: Opening and ending tag mismatch: block line 2 and diagram");
    EXPECT_ERROR("<diagram schema=\"1\">\n  <block name=\"a\" type=\"Gain\" name=\"b\"/>\n"
                 "</diagram>\n",
                 X, "t.xml", LB_ERR_PARSE, "t.xml:2:39: error: Attribute name redefined");
    EXPECT_ERROR("<diagram schema=\"1\"><param name=\"v\" value=\"&foo;\"/></diagram>", X, "t.xml",
                 LB_ERR_PARSE, "t.xml:1:49: error: Entity 'foo' not defined");
    EXPECT_ERROR("", X, "t.xml", LB_ERR_PARSE, "t.xml:1:1: error: Document is empty");
    EXPECT_ERROR("<diagram schema=\"1\">\n  <foo/>\n</diagram>", X, "t.xml", LB_ERR_MODEL,
                 "t.xml:2:3: error: unknown element <foo> in <diagram>");
    EXPECT_ERROR("<diagram schema=\"1\">\n  <block name=\"a\" type=\"Gain\"><port/></block>\n"
                 "</diagram>",
                 X, "t.xml", LB_ERR_MODEL, "t.xml:2:31: error: unknown element <port> in <block>");
    EXPECT_ERROR("<diagram schema=\"1\"><parameters>\n"
                 "  <param name=\"k\" val=\"1\"/></parameters></diagram>",
                 X, "t.xml", LB_ERR_MODEL, "t.xml:2:19: error: unknown attribute 'val' on <param>");
    EXPECT_ERROR("<diagram schema=\"1\">\n\n    <block name=\"a\"/>\n</diagram>", X, "t.xml",
                 LB_ERR_MODEL, "t.xml:3:5: error: <block> needs a 'type' attribute");
    EXPECT_ERROR("<diagram schema=\"1\">\n  <block type=\"Gain\"/>\n</diagram>", X, "t.xml",
                 LB_ERR_MODEL, "t.xml:2:3: error: <block> needs a 'name' attribute");
    EXPECT_ERROR("<diagram schema=\"2\" name=\"n\"/>", X, "t.xml", LB_ERR_MODEL,
                 "t.xml:1:10: error: diagram schema 2 is newer than this limber supports (1)");
    EXPECT_ERROR("<diagram name=\"n\"/>", X, "t.xml", LB_ERR_MODEL,
                 "t.xml:1:1: error: <diagram> needs a 'schema' attribute");
    EXPECT_ERROR("<diagram schema=\"1.0\"/>", X, "t.xml", LB_ERR_MODEL,
                 "t.xml:1:10: error: invalid schema '1.0' (expected a positive integer)");
    EXPECT_ERROR("<diagram schema=\"0\"/>", X, "t.xml", LB_ERR_MODEL,
                 "t.xml:1:10: error: invalid schema '0' (expected a positive integer)");
    EXPECT_ERROR("<model schema=\"1\"/>", X, "t.xml", LB_ERR_MODEL,
                 "t.xml:1:1: error: the root element must be <diagram>, not <model>");
    EXPECT_ERROR("<diagram schema=\"1\">\n  <simulation stop_time=\"1\" stoptime=\"2\"/>\n"
                 "</diagram>",
                 X, "t.xml", LB_ERR_MODEL,
                 "t.xml:2:29: error: unknown attribute 'stoptime' on <simulation> (known: "
                 "stop_time, start_time, solver, step, rtol, atol, max_step, output_step, "
                 "algebraic_loops, loop_rtol, loop_atol, loop_max_iter, zero_crossings, seed, "
                 "max_abs); did you mean 'stop_time'?");
    EXPECT_ERROR("<?xml version=\"1.0\"?>\n<!-- c -->\n<!DOCTYPE diagram [\n"
                 "  <!ENTITY a \"aaaaaaaaaa\"><!ENTITY b \"&a;&a;&a;&a;&a;&a;\">\n]>\n"
                 "<diagram schema=\"1\" name=\"&b;\"/>",
                 X, "t.xml", LB_ERR_PARSE, "t.xml:3:1: error: DTDs are not allowed");
    EXPECT_ERROR("<!DOCTYPE diagram SYSTEM \"http://example.com/x.dtd\"><diagram schema=\"1\"/>", X,
                 NULL, LB_ERR_PARSE, "limber:1:1: error: DTDs are not allowed");
    EXPECT_ERROR("<diagram schema=\"1\">\n  <subsystem name=\"s\">\n    <log signal=\"x\"/>\n"
                 "  </subsystem>\n</diagram>",
                 X, "t.xml", LB_ERR_MODEL,
                 "t.xml:3:5: error: <log> is only allowed at the top level of the diagram");
    EXPECT_ERROR("<diagram schema=\"1\">\n  <block name=\"a\" type=\"G\"/>\n"
                 "  <block name=\"a\" type=\"H\"/>\n</diagram>",
                 X, "t.xml", LB_ERR_MODEL, "t.xml:3:3: error: duplicate block name 'a'");
    EXPECT_ERROR("<diagram schema=\"1\">\n  <block name=\"a\" type=\"G\">text</block>\n</diagram>",
                 X, "t.xml", LB_ERR_MODEL, "t.xml:2:3: error: unexpected text in <block>");
    EXPECT_ERROR("<diagram schema=\"1\">\n  <connect from=\"a.y\" to=\" , \"/>\n</diagram>", X,
                 "t.xml", LB_ERR_MODEL, "t.xml:2:23: error: <connect> 'to' lists no endpoint");
    EXPECT_ERROR("<diagram schema=\"1\">\n  <subsystem name=\"s\"\n     src=\"nope.xml\"/>\n"
                 "</diagram>",
                 X, "io/t.xml", LB_ERR_IO,
                 "io/t.xml:3:6: error: cannot open 'io/nope.xml': No such file or directory");
    EXPECT_ERROR("<diagram schema=\"1\">\n  <subsystem name=\"s\" src=\"leaf.json\">\n"
                 "    <block name=\"x\" type=\"G\"/>\n  </subsystem>\n</diagram>",
                 X, "io/t.xml", LB_ERR_MODEL,
                 "io/t.xml:3:5: error: <block> is not allowed in a <subsystem> with src (its "
                 "contents come from the file; only <param> overrides may be given)");
    EXPECT_ERROR("<diagram schema=\"1\"><block name=\"s\" type=\"subsystem\"/></diagram>", X,
                 "t.xml", LB_ERR_MODEL,
                 "t.xml:1:37: error: a subsystem is written <subsystem name=\"...\">, not "
                 "<block type=\"subsystem\">");
}

static void test_json_errors(void)
{
    const lb_format J = LB_FORMAT_JSON;
    EXPECT_ERROR("{\"schema\": 1,\n \"blocks\": {\"a\": {\"type\": \"G\"}\n \"b\": 2}}", J,
                 "t.json", LB_ERR_PARSE,
                 "t.json:3:2: error: unexpected '\"', expected ',' or '}' (at /blocks)");
    EXPECT_ERROR("{\"schema\": 1,\n \"connections\": [{\"from\": \"a\", \"to\": \"b\"},]}", J,
                 "t.json", LB_ERR_PARSE,
                 "t.json:2:43: error: unexpected ']', expected a value (at /connections/1)");
    EXPECT_ERROR("{\"schema\": 1, \"name\": \"abc}", J, "t.json", LB_ERR_PARSE,
                 "t.json:1:23: error: unterminated string (at /name)");
    EXPECT_ERROR("{\"schema\": 1, \"name\": 01}", J, "t.json", LB_ERR_PARSE,
                 "t.json:1:23: error: invalid number (leading zero) (at /name)");
    EXPECT_ERROR("", J, "t.json", LB_ERR_PARSE,
                 "t.json:1:1: error: unexpected end of input, expected a value");
    EXPECT_ERROR("{\"schema\": 1} x", J, "t.json", LB_ERR_PARSE,
                 "t.json:1:15: error: unexpected text after the end of the JSON value");
    EXPECT_ERROR("{\"schema\": 1,\n \"parameters\": {\"k\": 1,\n   \"k\": 2}}", J, "t.json",
                 LB_ERR_PARSE, "t.json:3:4: error: duplicate key 'k' (at /parameters/k)");
    EXPECT_ERROR("{\"schema\": 1,\n \"blocks\": 3}", J, "t.json", LB_ERR_MODEL,
                 "t.json:2:12: error: 'blocks' must be an object (at /blocks)");
    EXPECT_ERROR("{\"schema\": 1, \"connections\": {}}", J, "t.json", LB_ERR_MODEL,
                 "t.json:1:30: error: 'connections' must be an array (at /connections)");
    EXPECT_ERROR("{\"schema\": 1,\n \"blocks\": {\"a\": {\"type\": \"G\", \"parms\": {}}}}", J,
                 "t.json", LB_ERR_MODEL,
                 "t.json:2:32: error: unknown key 'parms' in a block; did you mean 'params'? "
                 "(at /blocks/a/parms)");
    EXPECT_ERROR("{\"schema\": 1, \"blcks\": {}}", J, "t.json", LB_ERR_MODEL,
                 "t.json:1:15: error: unknown key 'blcks' in the diagram (at /blcks)");
    EXPECT_ERROR("{\"schema\": 1,\n \"blocks\": {\n   \"a\": {\"params\": {}}}}", J, "t.json",
                 LB_ERR_MODEL, "t.json:3:4: error: block 'a' needs a 'type' key (at /blocks/a)");
    EXPECT_ERROR("{\"schema\": 1, \"blocks\": {\"a\": {\"type\": 5}}}", J, "t.json", LB_ERR_MODEL,
                 "t.json:1:40: error: 'type' must be a non-empty string (at /blocks/a/type)");
    EXPECT_ERROR("{\"name\": \"x\", \"schema\": 2}", J, "t.json", LB_ERR_MODEL,
                 "t.json:1:25: error: diagram schema 2 is newer than this limber supports (1) "
                 "(at /schema)");
    EXPECT_ERROR("{\"name\": \"x\"}", J, "t.json", LB_ERR_MODEL,
                 "t.json:1:1: error: the diagram needs a 'schema' key");
    EXPECT_ERROR("{\"schema\": \"1\"}", J, "t.json", LB_ERR_MODEL,
                 "t.json:1:12: error: 'schema' must be an integer (at /schema)");
    EXPECT_ERROR("{\"schema\": 1.5}", J, "t.json", LB_ERR_MODEL,
                 "t.json:1:12: error: 'schema' must be an integer (at /schema)");
    EXPECT_ERROR("{\"schema\": 0}", J, "t.json", LB_ERR_MODEL,
                 "t.json:1:12: error: invalid schema 0 (expected a positive integer) (at /schema)");
    EXPECT_ERROR("[1, 2]", J, "t.json", LB_ERR_MODEL,
                 "t.json:1:1: error: the diagram must be a JSON object");
    EXPECT_ERROR(
        "{\"schema\": 1, \"simulation\": {\"stop\": 3}}", J, "t.json", LB_ERR_MODEL,
        "t.json:1:30: error: unknown key 'stop' in simulation (known: stop_time, "
        "start_time, solver, step, rtol, atol, max_step, output_step, algebraic_loops, "
        "loop_rtol, loop_atol, loop_max_iter, zero_crossings, seed, max_abs); did you mean "
        "'stop_time'? (at /simulation/stop)");
    EXPECT_ERROR("{\"schema\": 1, \"parameters\": {\"k\": null}}", J, "t.json", LB_ERR_MODEL,
                 "t.json:1:35: error: a parameter value must be a number, string, boolean or "
                 "array (at /parameters/k)");
    EXPECT_ERROR("{\"schema\": 1, \"parameters\": {\"k\": [[1, 2], 3]}}", J, "t.json", LB_ERR_MODEL,
                 "t.json:1:44: error: an array value must hold numbers or strings, or rows of "
                 "them (a matrix) (at /parameters/k/1)");
    EXPECT_ERROR("{\"schema\": 1, \"connections\": [{\"from\": \"a\"}]}", J, "t.json", LB_ERR_MODEL,
                 "t.json:1:31: error: a connection needs a 'to' key (at /connections/0)");
    EXPECT_ERROR("{\"schema\": 1, \"connections\": [{\"from\": \"a\", \"to\": [\"b\", 1]}]}", J,
                 "t.json", LB_ERR_MODEL,
                 "t.json:1:57: error: an endpoint must be a non-empty string (at "
                 "/connections/0/to/1)");
    EXPECT_ERROR("{\"schema\": 1, \"blocks\": {\"s\": {\"type\": \"subsystem\",\n"
                 "  \"log\": [{\"signal\": \"x\"}]}}}",
                 J, "t.json", LB_ERR_MODEL,
                 "t.json:2:3: error: log entries are only allowed at the top level of the diagram "
                 "(at /blocks/s/log)");
    EXPECT_ERROR("{\"schema\": 1, \"blocks\": {\"s\": {\"type\": \"subsystem\",\n"
                 "  \"src\": \"missing.json\"}}}",
                 J, "io/t.json", LB_ERR_IO,
                 "io/t.json:2:10: error: cannot open 'io/missing.json': No such file or directory "
                 "(at /blocks/s/src)");
    EXPECT_ERROR(
        "{\"schema\": 1, \"blocks\": {\"s\": {\"type\": \"subsystem\", \"src\": \"x.json\",\n"
        "  \"blocks\": {}}}}",
        J, "io/t.json", LB_ERR_MODEL,
        "io/t.json:2:3: error: a subsystem with 'src' cannot also have 'blocks' (its "
        "contents come from the file; only 'params' overrides may be given) (at "
        "/blocks/s/blocks)");
    EXPECT_ERROR("{\"schema\": 1, \"inports\": [\"u\"], \"outports\": [\"u\"]}", J, "t.json",
                 LB_ERR_MODEL, "t.json:1:46: error: duplicate port name 'u' (at /outports/0)");
    EXPECT_ERROR("{\"schema\": 1, \"name\": \"\\x\"}", J, "t.json", LB_ERR_PARSE,
                 "t.json:1:24: error: invalid escape in a string (at /name)");
}

static void test_include_errors(void)
{
    /* cyc_a.xml -> cyc_b.json -> cyc_a.xml: the error is at the src that closes the cycle,
     * "src": "cyc_a.xml" on line 2, column 47 of cyc_b.json. */
    lb_model *m = NULL;
    lb_diag d;
    char msg[2048];

    CHECK(lb_model_load(NULL, "io/cyc_a.xml", LB_FORMAT_AUTO, &m, &d) == LB_ERR_MODEL);
    CHECK(m == NULL);
    lb_diag_format(&d, msg, sizeof msg);
    CHECK(strcmp(msg, "io/cyc_b.json:2:47: error: include cycle: io/cyc_a.xml -> io/cyc_b.json "
                      "-> io/cyc_a.xml (at /blocks/a/src)") == 0);
    /* a file including itself, spelled differently */
    EXPECT_ERROR(
        "<diagram schema=\"1\"><subsystem name=\"s\" src=\"./../io/cyc_a.xml\"/></diagram>",
        LB_FORMAT_AUTO, "io/cyc_a.xml", LB_ERR_MODEL,
        "io/cyc_a.xml:1:41: error: include cycle: io/cyc_a.xml -> io/./../io/cyc_a.xml");
    CHECK(lb_model_load(NULL, "io/does_not_exist.json", LB_FORMAT_AUTO, &m, &d) == LB_ERR_IO);
    lb_diag_format(&d, msg, sizeof msg);
    CHECK(strcmp(msg, "limber: error: cannot open 'io/does_not_exist.json': No such file or "
                      "directory") == 0);
    EXPECT_ERROR("schema = 1", LB_FORMAT_AUTO, "x.txt", LB_ERR_PARSE,
                 "limber: error: cannot tell whether 'x.txt' is XML or JSON (name it .xml or "
                 ".json)");
}

static void test_limits(void)
{
    char *text = malloc(70 * 40 + 100), *p;
    lb_model *m = NULL;
    lb_diag d;
    int i;

    if (text == NULL) {
        return;
    }
    /* 65 nested subsystems on line 2: the 65th is one too deep (column 2 + 20 * 64) */
    p = text + sprintf(text, "<diagram schema=\"1\">\n ");
    for (i = 0; i < 65; i++) {
        p += sprintf(p, "<subsystem name=\"s\">");
    }
    for (i = 0; i < 65; i++) {
        p += sprintf(p, "</subsystem>");
    }
    sprintf(p, "\n</diagram>");
    CHECK(lb_model_load_string(NULL, text, strlen(text), LB_FORMAT_XML, "deep.xml", &m, &d) ==
          LB_ERR_MODEL);
    CHECK(d.line == 2 && d.col == 2 + 20 * 64);
    CHECK(strcmp(d.message, "subsystems nested deeper than 64 levels") == 0);
    /* 64 levels are fine */
    sprintf(text + strlen("<diagram schema=\"1\">\n ") + 20 * 64, "%s", "");
    p = text + strlen(text);
    for (i = 0; i < 64; i++) {
        p += sprintf(p, "</subsystem>");
    }
    sprintf(p, "</diagram>");
    CHECK(lb_model_load_string(NULL, text, strlen(text), LB_FORMAT_XML, "deep.xml", &m, &d) ==
          LB_OK);
    lb_model_destroy(m);
    /* JSON nesting is bounded before cJSON recurses */
    memset(text, '[', 600);
    text[600] = '\0';
    CHECK(lb_model_load_string(NULL, text, 600, LB_FORMAT_JSON, "deep.json", &m, &d) ==
          LB_ERR_PARSE);
    CHECK(strcmp(d.message, "nesting deeper than 512 levels") == 0 && d.col == 513);
    free(text);
    EXPECT_ERROR("<diagram schema=\"1\">\n  <block name=\"\" type=\"G\"/>\n</diagram>",
                 LB_FORMAT_XML, "t.xml", LB_ERR_MODEL,
                 "t.xml:2:10: error: <block> 'name' must not be empty");
    EXPECT_ERROR("{\"schema\": 1, \"connections\": [{\"from\": \"a\", \"to\": \"b. c\"}]}",
                 LB_FORMAT_JSON, "t.json", LB_ERR_MODEL,
                 "t.json:1:51: error: endpoint 'b. c' must not contain blanks or commas (at "
                 "/connections/0/to)");
}

/* ---- edits, diagnostics, numbers ------------------------------------------------------- */

static void test_edits(void)
{
    lb_model *m = load_file("io/pitch.xml");
    lb_diag d;
    int i;

    if (m == NULL) {
        return;
    }
    CHECK(lb_model_set_param(m, "Kp", "5", &d) == LB_OK);
    CHECK(m->root.n_defs == 2 && strcmp(m->root.defs[0].value, "5") == 0);
    CHECK(m->root.defs[0].loc.line == 0);
    CHECK(lb_model_set_param(m, "Ki", "0.1*Kp", &d) == LB_OK);
    CHECK(m->root.n_defs == 3 && strcmp(m->root.defs[2].name, "Ki") == 0);
    CHECK(lb_model_set_param(m, "2x", "1", &d) == LB_ERR_USAGE);
    CHECK(strcmp(d.message, "invalid parameter name '2x'") == 0);
    CHECK(lb_model_set_setting(m, "stop_time", "5", &d) == LB_OK);
    CHECK(lb_model_set_setting(m, "rtol", "1e-8", &d) == LB_OK);
    CHECK(m->n_settings == 5 && strcmp(m->settings[0].value, "5") == 0);
    CHECK(strcmp(m->settings[4].name, "rtol") == 0);
    CHECK(lb_model_set_setting(m, "stoptime", "5", &d) == LB_ERR_USAGE);
    CHECK(strncmp(d.message, "unknown simulation setting 'stoptime' (known: stop_time, ", 56) == 0);
    CHECK(lb_model_add_log(m, "ctrl.y", NULL, &d) == LB_OK);
    CHECK(lb_model_add_log(m, "err.y", "e", &d) == LB_OK);
    CHECK(lb_model_add_log(m, "", NULL, &d) == LB_ERR_USAGE);
    CHECK(m->n_logs == 3 && m->logs[1].name == NULL && strcmp(m->logs[2].name, "e") == 0);
    for (i = 0; i < 100; i++) {
        CHECK(lb_model_set_param(m, "Kp", "6", &d) == LB_OK);
    }
    CHECK(m->root.n_defs == 3);
    lb_model_destroy(m);
    lb_model_destroy(NULL);
}

static void test_diag(void)
{
    lb_diag d;
    lb_loc loc = {"a.json", 3, 7, "/blocks/x"};
    char buf[256];

    lb_diag_clear(&d);
    lb__diag_at(&d, LB_ERR_MODEL, &loc, "sub.x", "bad %s %d", "thing", 42);
    CHECK(d.status == LB_ERR_MODEL && strcmp(d.path, "sub.x") == 0);
    lb__diag_at(&d, LB_ERR_IO, NULL, NULL, "second"); /* the first error wins */
    CHECK(d.status == LB_ERR_MODEL && strcmp(d.message, "bad thing 42") == 0);
    lb_diag_format(&d, buf, sizeof buf);
    CHECK(strcmp(buf, "a.json:3:7: error: bad thing 42 (at /blocks/x)") == 0);
    lb_diag_clear(&d);
    lb__diag_at(&d, LB_ERR_USAGE, NULL, NULL, "no place");
    lb_diag_format(&d, buf, sizeof buf);
    CHECK(strcmp(buf, "limber: error: no place") == 0);
    lb_diag_format(&d, buf, 8);
    CHECK(strcmp(buf, "limber:") == 0);
    lb__diag_at(NULL, LB_ERR_USAGE, NULL, NULL, "ignored");
    CHECK(strcmp(lb_status_str(LB_OK), "ok") == 0);
    CHECK(strcmp(lb_status_str(LB_ERR_PARSE), "syntax error") == 0);
    CHECK(strcmp(lb_status_str((lb_status)99), "unknown status") == 0);
}

static void test_numbers(void)
{
    char buf[40];
    CHECK(lb__number_canon("1e-3", buf, sizeof buf) && strcmp(buf, "0.001") == 0);
    CHECK(lb__number_canon("2.50", buf, sizeof buf) && strcmp(buf, "2.5") == 0);
    CHECK(lb__number_canon("-0.1", buf, sizeof buf) && strcmp(buf, "-0.1") == 0);
    CHECK(lb__number_canon(".5", buf, sizeof buf) && strcmp(buf, "0.5") == 0);
    CHECK(lb__number_canon("+7", buf, sizeof buf) && strcmp(buf, "7") == 0);
    CHECK(!lb__number_canon("1/3", buf, sizeof buf));
    CHECK(!lb__number_canon(" 1", buf, sizeof buf));
    CHECK(!lb__number_canon("inf", buf, sizeof buf));
    CHECK(!lb__number_canon("1e999", buf, sizeof buf));
    CHECK(!lb__number_canon("0x10", buf, sizeof buf));
    CHECK(!lb__number_canon("1e", buf, sizeof buf));
    CHECK(!lb__number_canon("", buf, sizeof buf));
    /* Shortest round-trip texts of IEEE 754 doubles (the same as Python's repr): 1/3 needs 16
     * digits, 0.1 + 0.2 all 17, 0.1 only 15. */
    lb__number_format(1.0 / 3.0, buf, sizeof buf);
    CHECK(strcmp(buf, "0.3333333333333333") == 0 && strtod(buf, NULL) == 1.0 / 3.0);
    lb__number_format(0.1, buf, sizeof buf);
    CHECK(strcmp(buf, "0.1") == 0);
    lb__number_format(0.1 + 0.2, buf, sizeof buf);
    CHECK(strcmp(buf, "0.30000000000000004") == 0);
}

int main(void)
{
    test_twins();
    test_round_trips();
    test_written_forms();
    test_save();
    test_includes();
    test_fanout_and_values();
    test_include_from_string();
    test_xml_errors();
    test_json_errors();
    test_include_errors();
    test_limits();
    test_edits();
    test_diag();
    test_numbers();
    return lb_test_report("test_io");
}
