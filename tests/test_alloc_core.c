/*
 * Allocation failures in the engine core: compile, run (with snapshots and a resume) and
 * linearize fail the k-th allocation of the context's lb_allocator, for every k, and must
 * return a clean error (LB_ERR_NOMEM), free what they allocated and never crash.
 *
 * The model is loaded before the allocator is armed (the readers are tested elsewhere), so the
 * sweep covers the core and the solvers. The counting allocator also keeps the number of live
 * blocks it handed out: after everything is destroyed it must be zero, a leak check that does
 * not need LSan (which the debug preset adds on top).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "limber/limber.h"
#include "limber/linearize.h"
#include "limber/lti.h"
#include "testlib.h"

typedef struct failing {
    long count;   /* allocations asked for while armed */
    long fail_at; /* fail the fail_at-th (1-based); 0: never */
    long live;    /* blocks handed out and not freed */
    int armed;
} failing;

static int should_fail(failing *f)
{
    return f->armed && ++f->count == f->fail_at;
}

static void *f_malloc(void *user, size_t size)
{
    failing *f = user;
    void *p;
    if (should_fail(f)) {
        return NULL;
    }
    p = malloc(size);
    f->live += p != NULL;
    return p;
}

static void *f_realloc(void *user, void *ptr, size_t size)
{
    failing *f = user;
    void *p;
    if (should_fail(f)) {
        return NULL;
    }
    p = realloc(ptr, size);
    f->live += p != NULL && ptr == NULL;
    return p;
}

static void f_free(void *user, void *ptr)
{
    failing *f = user;
    f->live -= ptr != NULL;
    free(ptr);
}

typedef struct keep {
    lb_snapshot *snap;
    int copy_failed; /* our callback aborted the run */
} keep;

static int keep_first(void *user, const lb_snapshot *s)
{
    keep *k = user;
    if (!k->snap) {
        k->snap = lb_snapshot_copy(s);
        if (!k->snap) {
            k->copy_failed = 1;
            return 1; /* out of memory: abort the run */
        }
    }
    return 0;
}

static int count_row(void *user, double t, const double *v, int n)
{
    (void)t;
    (void)v;
    (void)n;
    ++*(long *)user;
    return 0;
}

typedef struct sweep_case {
    const char *file;
    const char *input, *output; /* for the linearization */
    double stop, snap_at;
    const char *solver; /* NULL: the diagram's */
} sweep_case;

/* One pass with the k-th allocation failing (0: none). Returns 1 when nothing failed, i.e. k
 * is past the last allocation. rows_ok is the row count of the clean pass. */
static int one_pass(const sweep_case *c, long k, long *rows_out, long *n_allocs)
{
    failing f = {0, k, 0, 0};
    lb_allocator a = {f_malloc, f_realloc, f_free, &f};
    lb_context *ctx = lb_context_create(&a);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_lti_set *set = NULL;
    lb_diag d;
    lb_status st;
    keep kp = {NULL, 0};
    long rows = 0;
    int clean = 1;
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", LIMBER_SOURCE_DIR, c->file);
    CHECK(ctx != NULL);
    if (!ctx) {
        return 1;
    }
    lb_context_set_logger(ctx, NULL, NULL);
    lb_diag_clear(&d);
    st = lb_model_load(ctx, path, LB_FORMAT_AUTO, &m, &d);
    CHECK(st == LB_OK);
    f.armed = 1;
    if (st == LB_OK) {
        st = lb_system_compile(ctx, m, &sys, &d);
    }
    if (st == LB_OK) {
        lb_sim_options o;
        lb_sink sink = {&rows, NULL, count_row, NULL};
        double at = c->snap_at;
        lb_sim_options_init(&o);
        o.stop_time = c->stop;
        o.solver = c->solver;
        o.snapshot_times = &at;
        o.n_snapshot_times = 1;
        o.on_snapshot = keep_first;
        o.snapshot_user = &kp;
        lb_diag_clear(&d);
        st = lb_system_simulate(sys, &o, &sink, NULL, &d);
        if (st == LB_OK) {
            CHECK(kp.snap != NULL);
        }
        if (st == LB_OK && kp.snap) {
            long tail = 0;
            lb_sink sink2 = {&tail, NULL, count_row, NULL};
            lb_sim_options_init(&o);
            o.stop_time = c->stop;
            o.solver = c->solver;
            o.resume = kp.snap;
            lb_diag_clear(&d);
            st = lb_system_simulate(sys, &o, &sink2, NULL, &d);
            if (st == LB_OK) {
                CHECK(tail > 0 && tail < rows);
            }
        }
    }
    if (st == LB_OK) {
        lb_lin_options lo;
        double t = c->snap_at;
        lb_lin_options_init(&lo);
        lo.times = &t;
        lo.n_times = 1;
        lo.inputs = &c->input;
        lo.n_inputs = 1;
        lo.outputs = &c->output;
        lo.n_outputs = 1;
        lb_diag_clear(&d);
        st = lb_system_linearize(sys, &lo, &set, &d);
    }
    if (st != LB_OK) {
        clean = 0;
        /* Only an allocation failure may end a pass, and with the right status. */
        int ours = st == LB_ERR_ABORTED && kp.copy_failed;
        if ((st != LB_ERR_NOMEM && !ours) || !d.message[0]) {
            char msg[2048];
            lb_diag_format(&d, msg, sizeof msg);
            printf("%s: allocation %ld failed: status %d: %s\n", c->file, k, (int)st, msg);
        }
        CHECK(k > 0 && f.count >= k);
        CHECK(st == LB_ERR_NOMEM || ours);
        CHECK(d.message[0] != 0);
    } else if (k > 0 && f.count >= k) {
        clean = 0; /* an allocation failed and was absorbed (a fallback path): fine */
    }
    f.armed = 0;
    *n_allocs = f.count;
    *rows_out = rows;
    lb_lti_set_destroy(set);
    lb_snapshot_destroy(kp.snap);
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    if (f.live != 0) {
        printf("%s: allocation %ld failed: %ld blocks of the allocator left live\n", c->file, k,
               f.live);
    }
    CHECK(f.live == 0);
    return clean;
}

static void sweep(const sweep_case *c)
{
    long rows_ok = 0, n_allocs = 0, rows, n;
    long k;
    int failures_before = lb_test_failures;
    CHECK(one_pass(c, 0, &rows_ok, &n_allocs) == 1);
    CHECK(rows_ok > 0 && n_allocs > 0);
    for (k = 1; k <= n_allocs; k++) {
        one_pass(c, k, &rows, &n);
        if (lb_test_failures > failures_before + 20) {
            break; /* enough to go on */
        }
    }
    printf("%s (%s): compile, run, snapshot, resume and linearize: %ld allocations, each failed "
           "once, %s\n",
           c->file, c->solver ? c->solver : "its solver", n_allocs,
           lb_test_failures == failures_before ? "all clean" : "FAILURES");
}

int main(void)
{
    static const sweep_case cases[] = {
        {"diagrams/implicit_loop.xml", "src", "acc", 0.5, 0.2, NULL},
        {"diagrams/implicit_loop.xml", "src", "acc", 0.5, 0.2, "bdf"},
        {"diagrams/implicit_loop.xml", "src", "acc", 0.5, 0.2, "dopri5"},
        {"diagrams/implicit_loop.xml", "src", "acc", 0.5, 0.2, "adams-fixed"},
        {"diagrams/paper_fig1.xml", "actuator.delta", "body.q", 0.02, 0.01, NULL},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        sweep(&cases[i]);
    }
    return lb_test_report("alloc_core");
}
