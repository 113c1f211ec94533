/*
 * Run settings through the library: a caller's setting is checked like the file's and refused
 * with its name, its value and its origin (no file location); NAN means "not given"; the
 * effective settings of a good merge are what the run uses; lb_model_override_param refuses a
 * name the diagram does not define, with a suggestion, while lb_model_set_param adds it.
 * The command line and the file's attributes are covered by tests/cli_settings.sh and
 * tests/bad/set_*.
 */
#include <math.h>
#include <string.h>

#include "limber/limber.h"
#include "testlib.h"

static const char *const DIAGRAM =
    "<diagram schema=\"1\" name=\"s\">\n"
    "  <parameters><param name=\"gain\" value=\"2\"/></parameters>\n"
    "  <simulation stop_time=\"4\" solver=\"rk4\" step=\"0.5\"/>\n"
    "  <block name=\"c\" type=\"Constant\"/>\n"
    "  <block name=\"k\" type=\"Gain\"><param name=\"K\" value=\"gain\"/></block>\n"
    "  <connect from=\"c.y\" to=\"k.u\"/>\n"
    "</diagram>\n";

static lb_system *compile(lb_context *ctx, const char *text, lb_model **m, lb_diag *d)
{
    lb_system *sys = NULL;
    *m = NULL;
    if (lb_model_load_string(ctx, text, strlen(text), LB_FORMAT_XML, "s.xml", m, d) != LB_OK) {
        return NULL;
    }
    if (lb_system_compile(ctx, *m, &sys, d) != LB_OK) {
        return NULL;
    }
    return sys;
}

/* A caller's bad value: refused as a usage error, with the message, at no file location. */
static void expect_refused(const lb_system *sys, const lb_sim_options *o, const char *want)
{
    lb_sim_options used;
    lb_diag d;
    lb_diag_clear(&d);
    CHECK(lb_system_effective_options(sys, o, &used, &d) == LB_ERR_USAGE);
    CHECK(d.file[0] == 0 && d.line == 0);
    if (strcmp(d.message, want) != 0) {
        lb_test_fail(__FILE__, __LINE__, "message\n  got:  %s\n  want: %s", d.message, want);
    }
}

static void test_caller_settings(lb_context *ctx)
{
    lb_model *m;
    lb_diag d;
    lb_sim_options o, used;
    lb_system *sys;
    lb_diag_clear(&d);
    sys = compile(ctx, DIAGRAM, &m, &d);
    CHECK(sys != NULL);
    if (!sys) {
        lb_model_destroy(m);
        return;
    }
    /* Nothing given: the file's settings, and the fixed-step default of one row per step. */
    lb_sim_options_init(&o);
    CHECK(lb_system_effective_options(sys, &o, &used, &d) == LB_OK);
    CHECK(strcmp(used.solver, "rk4") == 0);
    CHECK(used.step == 0.5 && used.output_step == 0.5 && used.stop_time == 4);
    CHECK(used.start_time == 0);

    lb_sim_options_init(&o);
    o.output_step = 0;
    expect_refused(sys, &o,
                   "setting 'output_step' must be positive, got 0 (from the caller's options)");
    o.origin = "the test";
    expect_refused(sys, &o, "setting 'output_step' must be positive, got 0 (from the test)");

    lb_sim_options_init(&o);
    o.origin = "the test";
    o.step = INFINITY;
    expect_refused(sys, &o, "setting 'step' must be a finite number, got inf (from the test)");
    o.step = NAN; /* not given again */
    o.max_step = -0.5;
    expect_refused(sys, &o, "setting 'max_step' must not be negative, got -0.5 (from the test)");
    o.max_step = NAN;
    o.atol = 1e-310;
    expect_refused(sys, &o,
                   "setting 'atol' must be positive (and not subnormal), got 1e-310 (from the "
                   "test)");
    o.atol = NAN;
    o.start_time = 4;
    expect_refused(sys, &o, "stop_time (4) must be after start_time (4, from the test)");
    o.start_time = NAN;
    o.solver = "Euler";
    expect_refused(sys, &o,
                   "unknown solver 'Euler' (from the test); choose one of euler, heun, rk4, "
                   "dopri5, bdf, bdf-dq, adams, adams-fixed; did you mean 'euler'?");
    o.solver = "euler";
    o.stop_time = 1e11; /* 2e11 rows of 0.5 */
    expect_refused(sys, &o,
                   "output_step (the step: 0.5) gives more than 1e10 rows from start_time (0, "
                   "the default) to stop_time (1e+11, from the test)");

    /* A good override is what the run uses; a refused one never starts the run. */
    lb_sim_options_init(&o);
    o.solver = "heun";
    o.step = 0.25;
    CHECK(lb_system_effective_options(sys, &o, &used, &d) == LB_OK);
    CHECK(strcmp(used.solver, "heun") == 0 && used.step == 0.25 && used.output_step == 0.25);
    {
        lb_test_table tb;
        lb_sink sink;
        lb_sim_stats st;
        lb_test_table_sink(&tb, &sink);
        o.output_step = -1;
        lb_diag_clear(&d);
        CHECK(lb_system_simulate(sys, &o, &sink, &st, &d) == LB_ERR_USAGE);
        CHECK(tb.rows == 0);
        o.output_step = 1;
        lb_diag_clear(&d);
        CHECK(lb_system_simulate(sys, &o, &sink, &st, &d) == LB_OK);
        CHECK(tb.rows == 5); /* 0, 1, 2, 3, 4 */
        lb_test_table_free(&tb);
    }
    lb_system_destroy(sys);
    lb_model_destroy(m);
}

/* The file's values are checked when compiling, at the attribute. */
static void test_file_settings(lb_context *ctx)
{
    static const struct {
        const char *attrs, *want;
    } cases[] = {
        {"step=\"0\"", "t.xml:2:15: error: setting 'step' must be positive, got 0"},
        {"stop_time=\"2\" output_step=\"-2\"",
         "t.xml:2:29: error: setting 'output_step' must be positive, got -2"},
        {"loop_atol=\"-1\"", "t.xml:2:15: error: setting 'loop_atol' must be positive, got -1"},
        {"solver=\"bfd\"", "t.xml:2:15: error: unknown solver 'bfd'; choose one of euler, heun, "
                           "rk4, dopri5, bdf, bdf-dq, adams, adams-fixed; did you mean 'bdf'?"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char text[512], got[1024];
        lb_model *m = NULL;
        lb_system *sys;
        lb_diag d;
        snprintf(text, sizeof text,
                 "<diagram schema=\"1\" name=\"x\">\n  <simulation %s/>\n"
                 "  <block name=\"a\" type=\"Constant\"/>\n</diagram>\n",
                 cases[i].attrs);
        lb_diag_clear(&d);
        if (lb_model_load_string(ctx, text, strlen(text), LB_FORMAT_XML, "t.xml", &m, &d) !=
            LB_OK) {
            lb_test_fail(__FILE__, __LINE__, "did not load: %s", d.message);
            continue;
        }
        sys = NULL;
        CHECK(lb_system_compile(ctx, m, &sys, &d) == LB_ERR_MODEL);
        lb_diag_format(&d, got, sizeof got);
        if (strcmp(got, cases[i].want) != 0) {
            lb_test_fail(__FILE__, __LINE__, "message\n  got:  %s\n  want: %s", got, cases[i].want);
        }
        lb_system_destroy(sys);
        lb_model_destroy(m);
    }
}

static void test_override_param(lb_context *ctx)
{
    lb_model *m = NULL;
    lb_diag d;
    lb_diag_clear(&d);
    CHECK(lb_model_load_string(ctx, DIAGRAM, strlen(DIAGRAM), LB_FORMAT_XML, "s.xml", &m, &d) ==
          LB_OK);
    if (!m) {
        return;
    }
    CHECK(lb_model_override_param(m, "gain", "3", &d) == LB_OK);
    CHECK(lb_model_override_param(m, "gian", "3", &d) == LB_ERR_USAGE);
    CHECK(strcmp(d.message, "the diagram defines no top-level parameter 'gian'; did you mean "
                            "'gain'?") == 0);
    CHECK(!lb_model_has_param(m, "gian"));
    CHECK(lb_model_override_param(m, "xyzzy", "3", &d) == LB_ERR_USAGE);
    CHECK(strcmp(d.message, "the diagram defines no top-level parameter 'xyzzy'") == 0);
    /* The unchecked form still adds a definition. */
    CHECK(lb_model_set_param(m, "xyzzy", "3", &d) == LB_OK);
    CHECK(lb_model_has_param(m, "xyzzy"));
    lb_model_destroy(m);
}

int main(void)
{
    lb_context *ctx = lb_context_create(NULL);
    CHECK(ctx != NULL);
    if (ctx) {
        test_caller_settings(ctx);
        test_file_settings(ctx);
        test_override_param(ctx);
    }
    lb_context_destroy(ctx);
    return lb_test_report("test_settings");
}
