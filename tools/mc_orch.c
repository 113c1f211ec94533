/*
 * The runs of one shard of limber mc (docs/montecarlo.md, "Shards and jobs"): handed out one at a
 * time to --jobs threads, each with its own context and model, and added to the shard's
 * summary as they finish. The summary's sums are exact (limber/mc.h), so the order in which
 * the runs finish changes no statistic.
 */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/mc.h"

typedef struct mc_campaign {
    const mc_args *a;
    pthread_mutex_t lock;           /* guards everything below, and the order of lines on stderr */
    long next, n_runs;              /* the next position in the shard's runs, and their number */
    long n_ok, n_failed, n_refused; /* refused: failed before the simulation began */
    int n_cols;
    char **cols;
    int cols_differ, oom, setup_failed;
    int n_pts;
    lb_mc_stat *cells;  /* n_cols x n_pts */
    long end_run;    /* without --stats-at: the lowest successful run, whose last time ... */
    double end_time; /* ... is the summary's time */
    /* Without --vary every run simulates the same compiled system (only the noise seed differs):
     * it is compiled once, before the workers start, and shared by all of them (a compiled
     * system is immutable, so threads may run it at once). */
    const lb_system *shared;
    long n_compiles;
    cli_progress progress; /* runs done, on a terminal */
} mc_campaign;

/* The first successful run fixes the columns; later ones must log the same. Called locked. */
static int take_columns(mc_campaign *c, mc_sink *s)
{
    if (!c->cols && !c->cols_differ) {
        c->cells = calloc((size_t)s->n_values * (size_t)c->n_pts + 1, sizeof *c->cells);
        if (!c->cells) {
            c->oom = 1;
            return -1;
        }
        for (long k = 0; k < (long)s->n_values * c->n_pts; k++) {
            lb_mc_stat_init(&c->cells[k]);
        }
        c->cols = s->cols;
        c->n_cols = s->n_values;
        s->cols = NULL;
        return 0;
    }
    if (c->cols_differ || c->n_cols != s->n_values) {
        c->cols_differ = 1;
        return -1;
    }
    for (int k = 0; k < c->n_cols; k++) {
        if (strcmp(c->cols[k], s->cols[k]) != 0) {
            c->cols_differ = 1;
            return -1;
        }
    }
    return 0;
}

static void record(mc_campaign *c, long i, mc_outcome *r)
{
    mc_sink *s = &r->s;
    pthread_mutex_lock(&c->lock);
    if (r->code != CLI_OK) {
        c->n_failed++;
        c->n_refused += !r->started;
        cli_progress_clear(&c->progress);
        fprintf(stderr, "limber mc: run %ld: %s\n", i, r->status);
    } else {
        c->n_ok++;
        if (take_columns(c, s) == 0) {
            for (int col = 0; col < c->n_cols; col++) {
                for (int pt = 0; pt < c->n_pts; pt++) {
                    lb_mc_stat_add(&c->cells[col * c->n_pts + pt], s->val[pt * c->n_cols + col]);
                }
            }
        }
        if (c->end_run < 0 || i < c->end_run) {
            c->end_run = i;
            c->end_time = s->prev_t;
        }
    }
    c->n_compiles += r->compiled_here;
    cli_progress_runs(&c->progress, c->n_ok + c->n_failed, c->n_failed, c->n_runs);
    pthread_mutex_unlock(&c->lock);
}

/* The next run of the shard (i = I + k K), or -1 when all are taken. */
static long next_run(mc_campaign *c)
{
    long i = -1;
    pthread_mutex_lock(&c->lock);
    if (c->next < c->n_runs) {
        i = c->a->shard + c->next * c->a->n_shards;
        c->next++;
    }
    pthread_mutex_unlock(&c->lock);
    return i;
}

/* A worker owns a context and a model (with --set and --log applied) for all its runs. */
static void *worker_main(void *arg)
{
    mc_campaign *c = arg;
    lb_context *ctx = mc_context(c->a);
    lb_model *m = ctx ? mc_load_model(ctx, c->a) : NULL;
    double *params = malloc((size_t)c->a->n_vary * sizeof *params + 1);
    if (m && params) {
        for (long i = next_run(c); i >= 0; i = next_run(c)) {
            mc_outcome o;
            mc_run_one(c->a, c->shared, ctx, m, params, i, &o);
            record(c, i, &o);
            mc_outcome_free(&o);
        }
    } else {
        pthread_mutex_lock(&c->lock);
        c->setup_failed = 1;
        pthread_mutex_unlock(&c->lock);
    }
    free(params);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    return NULL;
}

static int run_workers(mc_campaign *c)
{
    long jobs = c->a->jobs < c->n_runs ? c->a->jobs : c->n_runs;
    pthread_t threads[256];
    long started = 0;
    if (jobs <= 1) {
        worker_main(c);
        return CLI_OK;
    }
    for (; started < jobs; started++) {
        if (pthread_create(&threads[started], NULL, worker_main, c) != 0) {
            break; /* the threads already started share the remaining runs */
        }
    }
    if (started == 0) {
        worker_main(c);
    }
    for (long k = 0; k < started; k++) {
        pthread_join(threads[k], NULL);
    }
    return CLI_OK;
}

/* The shard's rows, signal-major: every instant of the first column, then of the next. */
static int write_campaign_summary(const mc_campaign *c, const char *path, int n_cols)
{
    const mc_args *a = c->a;
    double end = c->end_run >= 0 ? c->end_time : NAN;
    mc_summary_row *rows = malloc((size_t)n_cols * (size_t)c->n_pts * sizeof *rows + 1);
    int n = 0, rc;
    if (!rows) {
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_SIM_FAILED;
    }
    for (int col = 0; col < n_cols; col++) {
        for (int pt = 0; pt < c->n_pts; pt++, n++) {
            rows[n].signal = c->cols[col];
            rows[n].time = a->n_at > 0 ? a->at[pt] : end;
            rows[n].cell = c->cells[n];
        }
    }
    rc = mc_summary_write("mc", path, rows, n);
    free(rows);
    return rc;
}

static int finish(mc_campaign *c)
{
    const mc_args *a = c->a;
    size_t len = strlen(a->dir) + 64;
    char *path = malloc(len);
    int rc = CLI_OK;
    if (!path) {
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_SIM_FAILED;
    }
    snprintf(path, len, "%s/summary_%ldof%ld.csv", a->dir, a->shard, a->n_shards);
    if (c->cols_differ) {
        fprintf(stderr, "limber mc: the runs log different columns (a varied parameter changes "
                        "a width?); the summary is left empty\n");
        rc = CLI_SIM_FAILED;
    } else if (c->oom) {
        fprintf(stderr, "limber mc: out of memory; the summary is left empty\n");
        rc = CLI_SIM_FAILED;
    }
    if (write_campaign_summary(c, path, rc == CLI_OK ? c->n_cols : 0) != CLI_OK) {
        rc = CLI_SIM_FAILED;
    }
    fprintf(stderr,
            "limber mc: shard %ld/%ld: %ld runs, %ld ok, %ld failed, %ld compiled system%s; "
            "summary in %s\n",
            a->shard, a->n_shards, c->n_runs, c->n_ok, c->n_failed, c->n_compiles,
            c->n_compiles == 1 ? "" : "s", path);
    free(path);
    if (c->setup_failed && c->next < c->n_runs) {
        fprintf(stderr, "limber mc: %ld runs could not be started\n", c->n_runs - c->next);
        return CLI_SIM_FAILED;
    }
    if (c->n_failed > 0 && c->n_refused == c->n_runs) {
        return CLI_BAD_INPUT; /* every run was refused before it began: the input is bad */
    }
    return c->n_failed > 0 ? CLI_SIM_FAILED : rc;
}

int mc_campaign_run(const mc_args *a)
{
    mc_campaign c;
    int rc;
    memset(&c, 0, sizeof c);
    c.a = a;
    c.n_pts = a->n_at > 0 ? a->n_at : 1;
    c.end_run = -1;
    c.n_runs = a->shard < a->runs ? (a->runs - a->shard + a->n_shards - 1) / a->n_shards : 0;
    if (pthread_mutex_init(&c.lock, NULL) != 0) {
        fprintf(stderr, "limber mc: cannot create a mutex\n");
        return CLI_SIM_FAILED;
    }
    {
        /* One compiled system for the whole campaign when no parameter varies. A compile error
         * is left to the runs, which report it as before. */
        lb_context *ctx = a->n_vary == 0 && c.n_runs > 0 ? mc_context(a) : NULL;
        lb_model *m = ctx ? mc_load_model(ctx, a) : NULL;
        lb_system *sys = NULL;
        lb_diag d;
        lb_diag_clear(&d);
        if (m && lb_system_compile(ctx, m, &sys, &d) == LB_OK) {
            c.shared = sys;
            c.n_compiles = 1;
        }
        cli_progress_start(&c.progress, "mc", a->c.quiet);
        rc = run_workers(&c);
        cli_progress_clear(&c.progress);
        if (rc == CLI_OK) {
            rc = finish(&c);
        }
        lb_system_destroy(sys);
        lb_model_destroy(m);
        lb_context_destroy(ctx);
    }
    pthread_mutex_destroy(&c.lock);
    mc_free_names(c.cols, c.n_cols);
    free(c.cells);
    return rc;
}
