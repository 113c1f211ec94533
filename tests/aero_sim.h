/*
 * Test support shared by the part-B aero tests (test_aero_actuator.c, test_aero_engine.c,
 * test_aero_aero.c, test_aero_slosh.c, test_aero_vehicle.c): run a diagram given as an XML
 * string or a file through the public API into a memory table, and drive one block through its
 * descriptor by hand. Header-only (static functions) because every test file is its own
 * executable linking only the library and testlib.c.
 */
#ifndef LIMBER_TESTS_AERO_SIM_H
#define LIMBER_TESTS_AERO_SIM_H

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "limber/limber.h"
#include "testlib.h"

/* The rows of a run, in testlib's in-memory sink. */
typedef lb_test_table table;

static inline void tbl_free(table *tb)
{
    lb_test_table_free(tb);
}

static inline double at(const table *tb, int row, int col)
{
    return lb_test_at(tb, row, col);
}

/* Load (from text, or from path when text is NULL), compile and simulate; 1 on success. */
static inline int run_model(const char *text, const char *path, table *out)
{
    return lb_test_run(text, path, NULL, out, NULL, NULL) == LB_OK;
}

/* Format a diagram into a static-size buffer and run it. */
static inline int run_xmlf(table *out, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static inline int run_xmlf(table *out, const char *fmt, ...)
{
    static char xml[16384];
    va_list ap;
    int n;
    va_start(ap, fmt);
    n = vsnprintf(xml, sizeof xml, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= sizeof xml) {
        fprintf(stderr, "diagram text too long\n");
        memset(out, 0, sizeof *out);
        return 0;
    }
    return run_model(xml, NULL, out);
}

/* Run a diagram file with overrides: sets[] are "name=expr" top-level parameters (or
 * "@setting=value" for simulation settings such as @solver=dopri5), logs[] extra logged
 * signals; both NULL-terminated or NULL. Returns 1 on success. */
static inline int run_file(const char *path, const char *const *sets, const char *const *logs,
                           table *out)
{
    lb_context *ctx = lb_context_create(NULL);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_diag d;
    lb_sim_options o;
    lb_sink sink;
    lb_status st;
    lb_test_table_sink(out, &sink);
    lb_diag_clear(&d);
    lb_sim_options_init(&o);
    st = lb_model_load(ctx, path, LB_FORMAT_AUTO, &m, &d);
    for (int k = 0; st == LB_OK && sets && sets[k]; k++) {
        char name[128];
        const char *eq = strchr(sets[k], '=');
        size_t n = eq ? (size_t)(eq - sets[k]) : 0;
        if (!eq || n >= sizeof name) {
            st = LB_ERR_USAGE;
            break;
        }
        memcpy(name, sets[k], n);
        name[n] = '\0';
        st = name[0] == '@' ? lb_model_set_setting(m, name + 1, eq + 1, &d)
                            : lb_model_set_param(m, name, eq + 1, &d);
    }
    for (int k = 0; st == LB_OK && logs && logs[k]; k++) {
        st = lb_model_add_log(m, logs[k], NULL, &d);
    }
    if (st == LB_OK) {
        st = lb_system_compile(ctx, m, &sys, &d);
    }
    if (st == LB_OK) {
        st = lb_system_simulate(sys, &o, &sink, NULL, &d);
    }
    if (st != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "run %s: %s\n", path, buf);
    }
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    return st == LB_OK;
}

#endif
