/*
 * The allocation-failure sweep: the whole life of a representative diagram (tests/alloc/
 * sweep.xml: parameters and an override, an inline subsystem, a subsystem file in the other
 * format, a Fcn inside an algebraic loop, a transport delay, a feedback loop) runs with a
 * counting allocator given to the context that refuses allocation number k, for every k from 1
 * until a run no longer reaches k (then the whole pipeline succeeded). Stages: create the
 * context, load the XML (the diagram tree, file texts, JSON positions of the subsystem file),
 * compile, simulate with a snapshot kept (copied in on_snapshot), resume from the snapshot,
 * linearize at an instant, the linear analysis of its result (lin.json written to a string and
 * read back into the context, all margins, modes), then load and compile the JSON twin.
 *
 * Each refused allocation must give a clean error: a non-OK status (LB_ERR_NOMEM; a snapshot
 * copy that fails inside our own on_snapshot makes us abort the run, LB_ERR_ABORTED) with a
 * message in the diag, no crash, and, after destroying everything, no block of the allocator
 * still live. Or, when the refused allocation was an optimization's (the run's compiled schedule
 * and fused kernels do without memory for them), the pipeline succeeds with bit-identical rows
 * and linear model. Only allocation k is refused; the next ones succeed again. Allocations that do not go through the context's allocator are not refused here;
 * the sanitizer build (LSan) checks that their failure paths, reached through the refused ones,
 * free them too.
 *
 * The block sweep (tests/alloc/flex.xml) does the same over load, compile and a short run of a
 * FlexBeam and a two-input Fcn, whose init memory comes from the host (lb_host.alloc).
 *
 * Also the per-step allocation check: a run of several times the steps makes no more
 * allocations through the context's allocator.
 *
 * Options (for chasing one failure): --only K runs the pipeline once refusing allocation K.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "alloc_test.h"
#include "limber/limber.h"
#include "limber/linearize.h"
#include "limber/lti.h"
#include "testlib.h"

enum {
    ST_CONTEXT,
    ST_LOAD_XML,
    ST_COMPILE,
    ST_SIMULATE,
    ST_RESUME,
    ST_LINEARIZE,
    ST_LTI,
    ST_LOAD_JSON,
    ST_COMPILE_JSON,
    N_STAGES
};

static const char *const stage_names[N_STAGES] = {
    "context",   "load XML", "compile",   "simulate + snapshot", "resume",
    "linearize", "lti",      "load JSON", "compile JSON"};

/* A short run: the sweep repeats it thousands of times. */
#define T_SNAP 0.02
#define T_STOP 0.04
#define SWEEP_XML LIMBER_SOURCE_DIR "/tests/alloc/sweep.xml"
#define SWEEP_JSON LIMBER_SOURCE_DIR "/tests/alloc/sweep.json"

typedef struct outcome {
    int stage;         /* the stage that failed; N_STAGES when all succeeded */
    lb_status status;  /* its status */
    int aborted_by_us; /* the snapshot copy failed in on_snapshot */
    char message[1024];
    long starts[N_STAGES]; /* allocations made before each stage began */
    long rows[2];          /* rows of the run and of the resumed run */
    uint64_t hash;         /* of every row value and of the linear model */
    int n_models;          /* models the linearizer gave */
    int n_cross, n_modes;  /* crossings and modes of its analysis */
} outcome;

/* FNV-1a over the bytes of n doubles: runs that fall back on a slower path (a refused
 * allocation of an optimization) must still give these exact numbers. */
static void hash_doubles(uint64_t *h, const double *v, int n)
{
    const unsigned char *p = (const unsigned char *)v;
    for (size_t i = 0; i < (size_t)n * sizeof *v; i++) {
        *h = (*h ^ p[i]) * 1099511628211ull;
    }
}

typedef struct keeper {
    lb_snapshot *snap;
    int copy_failed;
} keeper;

static int keep_snapshot(void *user, const lb_snapshot *s)
{
    keeper *k = user;
    if (k->snap) {
        return 0;
    }
    k->snap = lb_snapshot_copy(s);
    if (!k->snap) {
        k->copy_failed = 1;
        return 1;
    }
    return 0;
}

typedef struct rows {
    long *n;
    uint64_t *hash;
} rows;

static int count_row(void *user, double t, const double *v, int n)
{
    rows *r = user;
    (*r->n)++;
    hash_doubles(r->hash, &t, 1);
    hash_doubles(r->hash, v, n);
    return 0;
}

static void quiet(void *user, lb_log_level level, const char *message)
{
    (void)user;
    (void)level;
    (void)message;
}

/* Record a stage's failure; returns 1 when st is not OK. */
static int failed(outcome *o, int stage, lb_status st, const lb_diag *d)
{
    if (st == LB_OK) {
        return 0;
    }
    o->stage = stage;
    o->status = st;
    snprintf(o->message, sizeof o->message, "%s", d ? d->message : "");
    return 1;
}

static void pipeline(lb_test_alloc *ta, outcome *o)
{
    lb_context *ctx = NULL;
    lb_model *m = NULL, *mj = NULL;
    lb_system *sys = NULL, *sysj = NULL;
    lb_lti_set *set = NULL, *back = NULL;
    lb_lti_allmargins mg;
    lb_lti_mode *modes = NULL;
    int n_modes = 0;
    char *text = NULL;
    keeper kp = {NULL, 0};
    lb_sim_options so;
    lb_lin_options lo;
    lb_sink sink = {NULL, NULL, count_row, NULL};
    rows rw;
    lb_diag d;
    lb_status st;
    const double t_snap[1] = {T_SNAP};
    const char *ins[1] = {"ref.y"}, *outs[1] = {"plant.y"};

    memset(&mg, 0, sizeof mg);
    memset(o, 0, sizeof *o);
    o->stage = N_STAGES;
    o->hash = 14695981039346656037ull;
    lb_diag_clear(&d);

    o->starts[ST_CONTEXT] = ta->n_allocs;
    ctx = lb_context_create(&ta->a);
    if (!ctx) {
        /* No diag to fill: NULL is the documented out-of-memory answer. */
        o->stage = ST_CONTEXT;
        o->status = LB_ERR_NOMEM;
        snprintf(o->message, sizeof o->message, "lb_context_create returned NULL");
        goto done;
    }
    lb_context_set_logger(ctx, quiet, NULL);

    o->starts[ST_LOAD_XML] = ta->n_allocs;
    st = lb_model_load(ctx, SWEEP_XML, LB_FORMAT_AUTO, &m, &d);
    if (failed(o, ST_LOAD_XML, st, &d)) {
        goto done;
    }

    o->starts[ST_COMPILE] = ta->n_allocs;
    st = lb_system_compile(ctx, m, &sys, &d);
    if (failed(o, ST_COMPILE, st, &d)) {
        goto done;
    }

    o->starts[ST_SIMULATE] = ta->n_allocs;
    lb_sim_options_init(&so);
    so.stop_time = T_STOP;
    so.snapshot_times = t_snap;
    so.n_snapshot_times = 1;
    so.on_snapshot = keep_snapshot;
    so.snapshot_user = &kp;
    rw = (rows){&o->rows[0], &o->hash};
    sink.user = &rw;
    st = lb_system_simulate(sys, &so, &sink, NULL, &d);
    o->aborted_by_us = kp.copy_failed;
    if (failed(o, ST_SIMULATE, st, &d)) {
        goto done;
    }
    if (!kp.snap) {
        failed(o, ST_SIMULATE, LB_ERROR, NULL);
        snprintf(o->message, sizeof o->message, "the run gave no snapshot");
        goto done;
    }

    o->starts[ST_RESUME] = ta->n_allocs;
    lb_sim_options_init(&so);
    so.stop_time = T_STOP;
    so.resume = kp.snap;
    rw = (rows){&o->rows[1], &o->hash};
    sink.user = &rw;
    st = lb_system_simulate(sys, &so, &sink, NULL, &d);
    if (failed(o, ST_RESUME, st, &d)) {
        goto done;
    }

    o->starts[ST_LINEARIZE] = ta->n_allocs;
    lb_sim_options_init(&so);
    so.stop_time = T_STOP;
    lb_lin_options_init(&lo);
    lo.times = t_snap;
    lo.n_times = 1;
    lo.inputs = ins;
    lo.n_inputs = 1;
    lo.outputs = outs;
    lo.n_outputs = 1;
    lo.sim = &so;
    st = lb_system_linearize(sys, &lo, &set, &d);
    if (failed(o, ST_LINEARIZE, st, &d)) {
        goto done;
    }
    o->n_models = set ? set->n : 0;
    for (int i = 0; i < o->n_models; i++) {
        const lb_lti *lm = set->models[i];
        hash_doubles(&o->hash, lm->A, lm->n * lm->n);
        hash_doubles(&o->hash, lm->B, lm->n * lm->m);
        hash_doubles(&o->hash, lm->C, lm->p * lm->n);
        hash_doubles(&o->hash, lm->D, lm->p * lm->m);
    }

    /* What `limber lti` does with the linearizer's result, in the same context's memory. */
    o->starts[ST_LTI] = ta->n_allocs;
    st = lb_lti_write_string(set, &text, &d);
    if (st == LB_OK) {
        st = lb_lti_load_string(ctx, text, strlen(text), "sweep.lin.json", &back, &d);
    }
    if (st == LB_OK) {
        st = lb_lti_allmargins_compute(back->models[0], 0, 0, 0.0, 0.0, &mg, &d);
    }
    if (st == LB_OK) {
        st = lb_lti_modes(back->models[0], &modes, &n_modes, &d);
    }
    if (failed(o, ST_LTI, st, &d)) {
        goto done;
    }
    hash_doubles(&o->hash, &mg.gm_up, 1);
    hash_doubles(&o->hash, &mg.pm_deg, 1);
    hash_doubles(&o->hash, mg.pole_re, mg.n_poles);
    for (int i = 0; i < n_modes; i++) {
        hash_doubles(&o->hash, &modes[i].wn, 1);
        hash_doubles(&o->hash, modes[i].participation, back->models[0]->n);
    }
    o->n_cross = mg.n_cross;
    o->n_modes = n_modes;

    o->starts[ST_LOAD_JSON] = ta->n_allocs;
    st = lb_model_load(ctx, SWEEP_JSON, LB_FORMAT_AUTO, &mj, &d);
    if (failed(o, ST_LOAD_JSON, st, &d)) {
        goto done;
    }

    o->starts[ST_COMPILE_JSON] = ta->n_allocs;
    st = lb_system_compile(ctx, mj, &sysj, &d);
    failed(o, ST_COMPILE_JSON, st, &d);

done:
    lb_lti_modes_free(ctx, modes, n_modes);
    lb_lti_allmargins_free(&mg);
    lb_lti_set_destroy(back);
    lb_free(ctx, text);
    lb_system_destroy(sysj);
    lb_model_destroy(mj);
    lb_lti_set_destroy(set);
    lb_snapshot_destroy(kp.snap);
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
}

/* The stage in which allocation k falls, from a complete run's stage starts. */
static int stage_of(const outcome *full, long k)
{
    int s = 0;
    while (s + 1 < N_STAGES && full->starts[s + 1] < k) {
        s++;
    }
    return s;
}

/* Everything the allocator gave was given back, and only what it gave. */
static int all_freed(const lb_test_alloc *ta)
{
    return ta->live_blocks == 0 && ta->live_bytes == 0 && ta->foreign_frees == 0;
}

static void test_sweep(void)
{
    lb_test_alloc ta;
    outcome full, o;
    long swept[N_STAGES] = {0}, errors[N_STAGES] = {0}, fallbacks[N_STAGES] = {0}, k;
    int bad_reported = 0;

    /* The complete run: what every refused allocation is compared with. */
    lb_test_alloc_init(&ta, 0);
    pipeline(&ta, &full);
    CHECK(full.stage == N_STAGES);
    if (full.stage != N_STAGES) {
        fprintf(stderr, "the pipeline fails without any refused allocation at '%s': %s (%s)\n",
                stage_names[full.stage], full.message, lb_status_str(full.status));
        return;
    }
    CHECK(all_freed(&ta));
    CHECK(full.rows[0] > 2 && full.rows[1] > 1 && full.n_models == 1 && full.n_modes > 0);
    printf("a complete run makes %ld allocations through the context's allocator\n", ta.n_allocs);

    for (k = 1;; k++) {
        int s, ok;
        lb_test_alloc_init(&ta, k);
        pipeline(&ta, &o);
        if (ta.n_failed == 0) {
            /* k is past the last allocation: the pipeline ran to the end. */
            CHECK(o.stage == N_STAGES && o.hash == full.hash);
            CHECK(all_freed(&ta));
            break;
        }
        s = stage_of(&full, k);
        swept[s]++;
        if (o.stage == N_STAGES) {
            /* The refused allocation was an optimization's (the compiled schedule, fused
             * kernels): the run went the slower way and must give the same numbers. */
            ok = o.hash == full.hash && o.rows[0] == full.rows[0] && o.rows[1] == full.rows[1] &&
                 o.n_models == full.n_models && o.n_cross == full.n_cross &&
                 o.n_modes == full.n_modes;
            fallbacks[s]++;
        } else {
            ok = o.message[0] != 0 &&
                 (o.status == LB_ERR_NOMEM || (o.status == LB_ERR_ABORTED && o.aborted_by_us));
            errors[s]++;
        }
        ok = ok && all_freed(&ta);
        lb_test_checks++;
        if (!ok) {
            if (bad_reported++ < 30) {
                lb_test_fail(__FILE__, __LINE__,
                             "refusing allocation %ld (in '%s'): %s at '%s': '%s'; %ld blocks "
                             "(%zu bytes) left live, %ld foreign frees%s",
                             k, stage_names[s],
                             o.stage < N_STAGES ? lb_status_str(o.status) : "success",
                             o.stage < N_STAGES ? stage_names[o.stage] : "-", o.message,
                             ta.live_blocks, ta.live_bytes, ta.foreign_frees,
                             o.stage == N_STAGES && o.hash != full.hash ? ", other results" : "");
            } else {
                lb_test_failures++;
            }
        }
    }
    printf("refused each of the %ld allocations in turn:\n", k - 1);
    printf("  %-20s %13s %6s %6s %9s\n", "stage", "k", "swept", "errors", "fallbacks");
    for (int s = 0; s < N_STAGES; s++) {
        char range[48];
        long first = full.starts[s] + 1, last = s + 1 < N_STAGES ? full.starts[s + 1] : k - 1;
        snprintf(range, sizeof range, "%ld..%ld", first, last);
        printf("  %-20s %13s %6ld %6ld %9ld\n", stage_names[s], range, swept[s], errors[s],
               fallbacks[s]);
    }
    CHECK(k - 1 == full.starts[ST_COMPILE_JSON] + swept[ST_COMPILE_JSON]);
}

/* Allocations made through the context's allocator by one run of a compiled system to stop
 * with this solver (NULL: the diagram's); -1 when the run fails. */
static long run_allocs(const lb_system *sys, lb_test_alloc *ta, const char *solver, double stop,
                       long *steps)
{
    lb_sim_options so;
    lb_sim_stats stats;
    lb_diag d;
    long before = ta->n_allocs;
    lb_sim_options_init(&so);
    so.stop_time = stop;
    so.solver = solver;
    memset(&stats, 0, sizeof stats);
    lb_diag_clear(&d);
    if (lb_system_simulate(sys, &so, NULL, &stats, &d) != LB_OK) {
        fprintf(stderr, "run to %g with %s: %s\n", stop, solver ? solver : "the diagram's solver",
                d.message);
        return -1;
    }
    *steps = stats.steps;
    return ta->n_allocs - before;
}

/* The per-step allocation check: a run allocates while it starts, never per step, so a run of
 * several times the steps makes the same number of allocations through the context's
 * allocator. A delay's history grows until it holds the delay's length, so both runs are longer
 * than the longest delay (paper_fig1's gust filters keep 0.5 s). Allocations that bypass the
 * allocator are not seen. */
static void test_no_allocation_per_step(void)
{
    static const struct {
        const char *file, *solver;
        double stop, factor;
    } cases[] = {
        {"paper_fig1.xml", NULL, 0.6, 3},      /* rk4, aero blocks, noise, delay histories */
        {"pitch_loop.xml", "dopri5", 0.5, 10}, /* variable step */
        {"second_order.xml", "bdf", 0.5, 10},  /* implicit, the Jacobian from the blocks */
        {"multirate.xml", NULL, 0.5, 10},      /* several sample rates */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        lb_test_alloc ta;
        lb_context *ctx;
        lb_model *m = NULL;
        lb_system *sys = NULL;
        lb_diag d;
        char path[1024];
        long short_run, long_run, steps1 = 0, steps_long = 0;
        lb_test_alloc_init(&ta, 0);
        ctx = lb_context_create(&ta.a);
        CHECK(ctx != NULL);
        if (!ctx) {
            return;
        }
        lb_context_set_logger(ctx, quiet, NULL);
        snprintf(path, sizeof path, "%s/diagrams/%s", LIMBER_SOURCE_DIR, cases[i].file);
        lb_diag_clear(&d);
        CHECK(lb_model_load(ctx, path, LB_FORMAT_AUTO, &m, &d) == LB_OK);
        CHECK(m && lb_system_compile(ctx, m, &sys, &d) == LB_OK);
        if (sys) {
            short_run = run_allocs(sys, &ta, cases[i].solver, cases[i].stop, &steps1);
            long_run =
                run_allocs(sys, &ta, cases[i].solver, cases[i].factor * cases[i].stop, &steps_long);
            CHECK(short_run > 0 && steps_long >= 2 * steps1);
            if (long_run != short_run) {
                lb_test_fail(__FILE__, __LINE__,
                             "%s: %ld steps make %ld allocations, %ld steps %ld", cases[i].file,
                             steps1, short_run, steps_long, long_run);
            }
            printf("%s: a run makes %ld allocations through the context's allocator, with %ld "
                   "steps as with %ld\n",
                   cases[i].file, short_run, steps1, steps_long);
        }
        lb_system_destroy(sys);
        lb_model_destroy(m);
        lb_context_destroy(ctx);
        CHECK(all_freed(&ta));
    }
}

/* ---- the block sweep: allocations blocks make through their host (lb_host.alloc) ---------- */

#define FLEX_XML LIMBER_SOURCE_DIR "/tests/alloc/flex.xml"

/* Load, compile and run tests/alloc/flex.xml; the rows' hash in o->hash, the failing stage (of
 * ST_CONTEXT, ST_LOAD_XML, ST_COMPILE, ST_SIMULATE) in o->stage, N_STAGES when all succeeded. */
static void flex_pipeline(lb_test_alloc *ta, outcome *o)
{
    lb_context *ctx;
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_sim_options so;
    lb_sink sink = {NULL, NULL, count_row, NULL};
    rows rw;
    lb_diag d;
    memset(o, 0, sizeof *o);
    o->stage = N_STAGES;
    o->hash = 14695981039346656037ull;
    lb_diag_clear(&d);
    ctx = lb_context_create(&ta->a);
    if (!ctx) {
        o->stage = ST_CONTEXT;
        o->status = LB_ERR_NOMEM;
        snprintf(o->message, sizeof o->message, "lb_context_create returned NULL");
        return;
    }
    lb_context_set_logger(ctx, quiet, NULL);
    o->starts[ST_LOAD_XML] = ta->n_allocs;
    if (!failed(o, ST_LOAD_XML, lb_model_load(ctx, FLEX_XML, LB_FORMAT_AUTO, &m, &d), &d)) {
        o->starts[ST_COMPILE] = ta->n_allocs;
        if (!failed(o, ST_COMPILE, lb_system_compile(ctx, m, &sys, &d), &d)) {
            o->starts[ST_SIMULATE] = ta->n_allocs;
            lb_sim_options_init(&so);
            rw = (rows){&o->rows[0], &o->hash};
            sink.user = &rw;
            failed(o, ST_SIMULATE, lb_system_simulate(sys, &so, &sink, NULL, &d), &d);
        }
    }
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
}

/* Refuse each allocation of flex_pipeline in turn: a clean LB_ERR_NOMEM with a message (or an
 * optimization's fallback with the same rows), nothing left live. The FlexBeam's init scratch
 * (compliance, inertia relief, modes, splines) and the Fcn's variable names come from the
 * context's allocator now, so some refusals must name those blocks: at least the seven distinct
 * FlexBeam init sites (masses, compliance, the relief's two matrices, the eigenproblem's two,
 * the spline buffer) and the Fcn's two. */
static void test_flex_sweep(void)
{
    lb_test_alloc ta;
    outcome full, o;
    long k, errors = 0, fallbacks = 0, beam = 0, fcn = 0;
    int bad_reported = 0;
    lb_test_alloc_init(&ta, 0);
    flex_pipeline(&ta, &full);
    CHECK(full.stage == N_STAGES && full.rows[0] > 2);
    CHECK(all_freed(&ta));
    if (full.stage != N_STAGES) {
        fprintf(stderr, "the FlexBeam pipeline fails without any refused allocation: %s\n",
                full.message);
        return;
    }
    for (k = 1;; k++) {
        int ok;
        lb_test_alloc_init(&ta, k);
        flex_pipeline(&ta, &o);
        if (ta.n_failed == 0) {
            CHECK(o.stage == N_STAGES && o.hash == full.hash && all_freed(&ta));
            break;
        }
        if (o.stage == N_STAGES) {
            ok = o.hash == full.hash && o.rows[0] == full.rows[0];
            fallbacks++;
        } else {
            ok = o.message[0] != 0 && o.status == LB_ERR_NOMEM;
            errors++;
            beam += strstr(o.message, "block 'beam' (FlexBeam)") != NULL;
            fcn += strstr(o.message, "block 'shape' (Fcn)") != NULL;
        }
        ok = ok && all_freed(&ta);
        lb_test_checks++;
        if (!ok) {
            if (bad_reported++ < 30) {
                lb_test_fail(__FILE__, __LINE__,
                             "flex sweep, refusing allocation %ld: %s at '%s': '%s'; %ld blocks "
                             "(%zu bytes) left live, %ld foreign frees",
                             k, o.stage < N_STAGES ? lb_status_str(o.status) : "success",
                             o.stage < N_STAGES ? stage_names[o.stage] : "-", o.message,
                             ta.live_blocks, ta.live_bytes, ta.foreign_frees);
            } else {
                lb_test_failures++;
            }
        }
    }
    CHECK(beam >= 7 && fcn >= 2);
    printf("flex sweep: refused each of the %ld allocations in turn (load %ld, compile %ld, run "
           "%ld): %ld errors (%ld in FlexBeam's init, %ld in Fcn's), %ld fallbacks\n",
           k - 1, full.starts[ST_COMPILE] - full.starts[ST_LOAD_XML],
           full.starts[ST_SIMULATE] - full.starts[ST_COMPILE], k - 1 - full.starts[ST_SIMULATE],
           errors, beam, fcn, fallbacks);
}

static void run_only(long k)
{
    lb_test_alloc ta;
    outcome o;
    lb_test_alloc_init(&ta, k);
    pipeline(&ta, &o);
    printf("refusing allocation %ld: %s at '%s': '%s'; %ld blocks (%zu bytes) live\n", k,
           o.stage < N_STAGES ? lb_status_str(o.status) : "success",
           o.stage < N_STAGES ? stage_names[o.stage] : "-", o.message, ta.live_blocks,
           ta.live_bytes);
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--only") == 0) {
        run_only(atol(argv[2]));
        return 0;
    }
    test_no_allocation_per_step();
    test_sweep();
    test_flex_sweep();
    return lb_test_report("test_alloc_fail");
}
