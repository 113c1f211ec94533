/*
 * Compile once, run many: one compiled system simulated by four threads at once gives, bit for
 * bit, what four runs one after another give, and the system is the same afterwards (its hash,
 * its expression programs). The diagrams carry every kind of run state: expression programs
 * (Fcn, compiled at init), delay histories (aux buffers), algebraic loops (Newton memory), noise
 * (counter-based), modes and zero crossings, discrete states. Run under ThreadSanitizer too
 * (the sanitizer preset builds it with the rest).
 */
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "limber/limber.h"
#include "testlib.h"

enum { N_THREADS = 4 };

typedef struct job {
    const lb_system *sys;
    lb_sim_options opts;
    lb_test_table tb;
    lb_status st;
} job;

static void *run_job(void *arg)
{
    job *j = arg;
    lb_sink sink;
    lb_diag d;
    lb_diag_clear(&d);
    lb_test_table_sink(&j->tb, &sink);
    j->st = lb_system_simulate(j->sys, &j->opts, &sink, NULL, &d);
    return NULL;
}

static int same_table(const lb_test_table *a, const lb_test_table *b)
{
    return a->rows == b->rows && a->width == b->width && a->rows > 0 &&
           memcmp(a->t, b->t, (size_t)a->rows * sizeof *a->t) == 0 &&
           memcmp(a->v, b->v, (size_t)a->rows * (size_t)a->width * sizeof *a->v) == 0;
}

static void check_diagram(const char *path, const char *solver)
{
    lb_context *ctx = lb_context_create(NULL);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_diag d;
    job serial[N_THREADS], par[N_THREADS];
    pthread_t th[N_THREADS];
    unsigned long long hash;
    int same = 0;
    lb_diag_clear(&d);
    CHECK(lb_model_load(ctx, path, LB_FORMAT_AUTO, &m, &d) == LB_OK);
    CHECK(m && lb_system_compile(ctx, m, &sys, &d) == LB_OK);
    if (!sys) {
        lb_model_destroy(m);
        lb_context_destroy(ctx);
        return;
    }
    hash = lb_system_hash(sys);
    for (int k = 0; k < N_THREADS; k++) {
        /* Four different runs (seeds), so a mix-up between threads would show. */
        memset(&serial[k], 0, sizeof serial[k]);
        serial[k].sys = sys;
        lb_sim_options_init(&serial[k].opts);
        serial[k].opts.solver = solver;
        serial[k].opts.seed = 11 + k;
        par[k] = serial[k];
        run_job(&serial[k]);
        CHECK(serial[k].st == LB_OK);
    }
    for (int k = 0; k < N_THREADS; k++) {
        CHECK(pthread_create(&th[k], NULL, run_job, &par[k]) == 0);
    }
    for (int k = 0; k < N_THREADS; k++) {
        pthread_join(th[k], NULL);
        CHECK(par[k].st == LB_OK);
        same += same_table(&serial[k].tb, &par[k].tb);
    }
    /* Different seeds give different runs where the diagram has noise; same ones where not. */
    printf("%s with %s: %d of %d threaded runs bit-identical to the serial ones (%d rows each)\n",
           path, solver, same, N_THREADS, serial[0].tb.rows);
    CHECK(same == N_THREADS);
    CHECK(lb_system_hash(sys) == hash);
    for (int k = 0; k < N_THREADS; k++) {
        lb_test_table_free(&serial[k].tb);
        lb_test_table_free(&par[k].tb);
    }
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
}

int main(void)
{
    /* The paper's Fig. 1: vehicle, flex, slosh, noise, delays, the regulator. */
    check_diagram(LIMBER_SOURCE_DIR "/diagrams/paper_fig1.xml", "rk4");
    check_diagram(LIMBER_SOURCE_DIR "/diagrams/paper_fig1.xml", "dopri5");
    /* An algebraic loop with an Fcn (Newton memory, an expression program per run). */
    check_diagram(LIMBER_SOURCE_DIR "/diagrams/implicit_loop.xml", "bdf");
    /* Modes and zero crossings. */
    check_diagram(LIMBER_SOURCE_DIR "/diagrams/deadzone_saturation.xml", "dopri5");
    return lb_test_report("test_threads");
}
