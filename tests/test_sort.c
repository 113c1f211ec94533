/*
 * The sorted order and the schedule built from it depend on the data flow, not on the names:
 * the same diagram with its blocks named forwards, backwards and scrambled against the data
 * flow gets the same call list shape (the same blocks types in the same order, with the same
 * batches of fused calls that calls.c's make_batches forms) and bit-identical results.
 */
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/run.h"
#include "limber/limber.h"
#include "testlib.h"

enum { NAMING_FORWARD, NAMING_REVERSED, NAMING_SCRAMBLED };

/* The name of block number `role` out of n under a naming. */
static void name_of(char *buf, size_t size, int role, int n, int naming)
{
    int k = naming == NAMING_FORWARD    ? role
            : naming == NAMING_REVERSED ? n - 1 - role
                                        : (role * 5 + 3) % n;
    snprintf(buf, size, "b%03d", k);
}

typedef struct text {
    char s[65536];
    size_t len;
} text;

static void put(text *t, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    t->len += (size_t)vsnprintf(t->s + t->len, sizeof t->s - t->len, fmt, ap);
    va_end(ap);
}

/* A chain: Step -> n TransferFcn sections in series. Roles: 0 the step, 1..n the sections. */
static void chain_xml(text *t, int n, int naming)
{
    char a[16], b[16];
    t->len = 0;
    put(t, "<diagram schema=\"1\" name=\"chain\">\n"
           "<simulation solver=\"rk4\" step=\"0.01\" stop_time=\"1\" output_step=\"1\"/>\n");
    name_of(a, sizeof a, 0, n + 1, naming);
    put(t, "<block name=\"%s\" type=\"Step\"/>\n", a);
    for (int i = 1; i <= n; i++) {
        name_of(a, sizeof a, i - 1, n + 1, naming);
        name_of(b, sizeof b, i, n + 1, naming);
        put(t,
            "<block name=\"%s\" type=\"TransferFcn\"><param name=\"num\" value=\"4\"/>"
            "<param name=\"den\" value=\"[1 0.8 4]\"/></block>\n<connect from=\"%s.y\" "
            "to=\"%s.u\"/>\n",
            b, a, b);
    }
    name_of(a, sizeof a, n, n + 1, naming);
    put(t, "<log signal=\"%s\" name=\"out\"/>\n</diagram>\n", a);
}

/* Two branches of different shapes behind one step, and a feedback loop closed through a
 * TransferFcn (a cycle of connections that is not an algebraic loop). */
static void mixed_xml(text *t, int naming)
{
    static const char *const type[] = {"Step",        "TransferFcn", "TransferFcn", "Gain",
                                       "TransferFcn", "TransferFcn", "Gain",        "TransferFcn",
                                       "TransferFcn", "Sum",         "TransferFcn", "Gain"};
    /* role -> the role that drives its input u (or u1), -1 none */
    static const int from[] = {-1, 0, 1, 2, 3, 0, 5, 6, 7, 8, 9, 10};
    enum { N = 12 };
    char name[N][16];
    t->len = 0;
    for (int i = 0; i < N; i++) {
        name_of(name[i], sizeof name[i], i, N, naming);
    }
    put(t, "<diagram schema=\"1\" name=\"mixed\">\n"
           "<simulation solver=\"rk4\" step=\"0.01\" stop_time=\"1\" output_step=\"1\"/>\n");
    for (int i = 0; i < N; i++) {
        put(t, "<block name=\"%s\" type=\"%s\">", name[i], type[i]);
        if (strcmp(type[i], "TransferFcn") == 0) {
            put(t, "<param name=\"num\" value=\"2\"/><param name=\"den\" value=\"[1 2]\"/>");
        } else if (strcmp(type[i], "Gain") == 0) {
            put(t, "<param name=\"K\" value=\"0.5\"/>");
        } else if (strcmp(type[i], "Sum") == 0) {
            put(t, "<param name=\"signs\" value=\"+-\"/>");
        }
        put(t, "</block>\n");
        if (from[i] >= 0) {
            put(t, "<connect from=\"%s.y\" to=\"%s.%s\"/>\n", name[from[i]], name[i],
                strcmp(type[i], "Sum") == 0 ? "u1" : "u");
        }
    }
    /* The feedback: the last Gain (role 11) into the Sum's second input. */
    put(t, "<connect from=\"%s.y\" to=\"%s.u2\"/>\n", name[11], name[9]);
    put(t, "<log signal=\"%s\" name=\"a\"/><log signal=\"%s\" name=\"b\"/>\n</diagram>\n", name[4],
        name[11]);
}

static lb_system *compile_text(lb_context *ctx, const text *t, lb_model **m)
{
    lb_system *sys = NULL;
    lb_diag d;
    lb_diag_clear(&d);
    if (lb_model_load_string(ctx, t->s, t->len, LB_FORMAT_XML, "sort.xml", m, &d) != LB_OK ||
        lb_system_compile(ctx, *m, &sys, &d) != LB_OK) {
        char buf[1400];
        lb_diag_format(&d, buf, sizeof buf);
        lb_test_fail(__FILE__, __LINE__, "%s", buf);
        return NULL;
    }
    return sys;
}

/* The shape of the continuous call list: "Step TransferFcn*20 ..." (type, and *n for a batch
 * of n fused calls). */
static void schedule_shape(lb_system *sys, char *buf, size_t size)
{
    run r;
    size_t len = 0;
    memset(&r, 0, sizeof r);
    r.sys = sys;
    r.inject_blk = -1;
    buf[0] = 0;
    if (lb__run_alloc(&r) != LB_OK) {
        lb_test_fail(__FILE__, __LINE__, "lb__run_alloc failed");
        lb__run_free(&r);
        return;
    }
    lb__run_views(&r);
    for (int k = 0; k < r.n_cont && len < size; k++) {
        const call *c = &r.cont[k];
        const char *type = c->loop1 ? "loop" : sys->insts[c->blk].type->name;
        len += (size_t)snprintf(buf + len, size - len, "%s%s", k ? " " : "", type);
        if (c->n_batch > 1 && len < size) {
            len += (size_t)snprintf(buf + len, size - len, "*%d", c->n_batch);
        }
    }
    lb__run_free(&r);
}

typedef struct last_row {
    double v[4];
    int n;
} last_row;

static int keep_row(void *user, double t, const double *y, int n)
{
    last_row *l = user;
    (void)t;
    l->n = n < 4 ? n : 4;
    memcpy(l->v, y, (size_t)l->n * sizeof *y);
    return 0;
}

static last_row simulate(lb_system *sys)
{
    last_row l = {{0, 0, 0, 0}, 0};
    lb_sink sink = {&l, NULL, keep_row, NULL};
    lb_diag d;
    lb_diag_clear(&d);
    CHECK(lb_system_simulate(sys, NULL, &sink, NULL, &d) == LB_OK);
    return l;
}

static void check_namings(lb_context *ctx, const char *what, void (*make)(text *, int),
                          const char *expect)
{
    static text t;
    char shape[3][512];
    last_row res[3];
    for (int naming = 0; naming < 3; naming++) {
        lb_model *m = NULL;
        lb_system *sys;
        make(&t, naming);
        sys = compile_text(ctx, &t, &m);
        shape[naming][0] = 0;
        if (sys) {
            schedule_shape(sys, shape[naming], sizeof shape[naming]);
            res[naming] = simulate(sys);
        }
        lb_system_destroy(sys);
        lb_model_destroy(m);
    }
    printf("%s: %s\n", what, shape[0]);
    if (strcmp(shape[0], expect) != 0) {
        lb_test_fail(__FILE__, __LINE__, "%s: got '%s', expected '%s'", what, shape[0], expect);
    }
    for (int naming = 1; naming < 3; naming++) {
        if (strcmp(shape[naming], shape[0]) != 0) {
            lb_test_fail(__FILE__, __LINE__, "%s, naming %d: '%s', forward: '%s'", what, naming,
                         shape[naming], shape[0]);
        }
        CHECK(res[naming].n == res[0].n && res[0].n > 0);
        for (int k = 0; k < res[0].n; k++) {
            /* The same operations in the same order: identical bits. */
            CHECK(memcmp(&res[naming].v[k], &res[0].v[k], sizeof(double)) == 0);
        }
    }
}

static void make_chain(text *t, int naming)
{
    chain_xml(t, 20, naming);
}

int main(void)
{
    lb_context *ctx = lb_context_create(NULL);
    CHECK(ctx != NULL);
    /* The whole chain is one batch of fused calls, whatever the names. */
    check_namings(ctx, "chain of 20", make_chain, "Step TransferFcn*20");
    /* Runs of one type stay together: both branches' first TransferFcns and the second of
     * the first branch, then both Gains, then the TransferFcns after them. The feedback loop
     * starts at its TransferFcn (the only block of the cycle that need not wait), which
     * therefore cannot be fused: its input comes from the Sum after it. */
    check_namings(ctx, "two branches and a feedback", mixed_xml,
                  "Step TransferFcn*3 Gain Gain TransferFcn*3 TransferFcn Gain Sum");
    lb_context_destroy(ctx);
    return lb_test_report("test_sort");
}
