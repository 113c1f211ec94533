/*
 * The runs of one shard of limber mc (docs/montecarlo.md, "Shards and jobs", "MPI"): handed out
 * to --jobs threads, each with its own context and model, and under mpirun to the threads of
 * every rank. Rank 0 holds the counter of run positions: its own threads take one run at a
 * time, and its main thread serves the other ranks, which ask for their next block of runs
 * while half of the current one is left (a guided schedule: a block is a share of what is
 * left, so the ranks finish together; asking ahead hides the request's round trip). At the end each rank's results are merged into rank 0's, exactly (limber/mc.h),
 * so neither the order in which runs finish nor the ranks that ran them change a number.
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
    pthread_mutex_t lock;   /* guards everything below, and the order of lines on stderr */
    pthread_cond_t have;    /* a block arrived, or there are no more (ranks other than 0) */
    pthread_cond_t need;    /* a worker waits for a block, or a worker left */
    long next, n_runs;      /* rank 0: the next position in the shard's runs; their number */
    int remote;             /* a rank other than 0: positions come in blocks from rank 0 */
    long q_next, q_end;     /* remote: the block being run */
    long p_next, p_end;     /* remote: the next block, asked for before this one runs out */
    long q_len;             /* remote: the length of the block being run */
    int q_finished;         /* remote: rank 0 has no more runs */
    int n_waiting, n_alive; /* workers waiting for a block; workers still running */
    mc_results res;
    mc_journal journal;  /* without MPI: every finished run, for --resume */
    unsigned char *done; /* per position: the journal already holds the run */
    /* Without --vary every run simulates the same compiled system (only the noise seed differs):
     * it is compiled once, before the workers start, and shared by all of them (a compiled
     * system is immutable, so threads may run it at once). */
    const lb_system *shared;
    cli_progress progress; /* runs done, on a terminal */
} mc_campaign;

static void record(mc_campaign *c, long i, mc_outcome *o)
{
    int had_cols;
    if (o->interrupted) {
        return; /* not finished: --resume runs it again */
    }
    pthread_mutex_lock(&c->lock);
    if (o->code != CLI_OK) {
        cli_progress_clear(&c->progress);
        fprintf(stderr, "limber mc: run %ld: %s\n", i, o->status);
    }
    had_cols = c->res.cols != NULL;
    mc_results_add(&c->res, i, o);
    mc_journal_add(&c->journal, i, o, &c->res, !had_cols && c->res.cols != NULL);
    cli_progress_runs(&c->progress, c->res.n_ok + c->res.n_failed, c->res.n_failed, c->n_runs);
    pthread_mutex_unlock(&c->lock);
}

static long run_at(const mc_campaign *c, long pos)
{
    return c->a->shard + pos * c->a->n_shards;
}

/* A rank other than 0 asks for its next block while half of the one it runs (at least one run
 * per worker) is left, so that its workers do not wait for rank 0's answer: the request's
 * round trip (rank 0's main thread wakes from a nap of up to 5 ms, longer on a loaded core)
 * overlaps the runs. */
static int wants_block(const mc_campaign *c)
{
    long left = c->q_end - c->q_next, ahead = c->q_len / 2;
    return !c->q_finished && c->p_next >= c->p_end &&
           left <= (ahead > c->a->jobs ? ahead : c->a->jobs);
}

/* The next run of the shard (i = I + k K), or -1 when all are taken. */
static long next_run(mc_campaign *c)
{
    long i = -1;
    pthread_mutex_lock(&c->lock);
    if (cli_csv_signal() != 0) {
        i = -1; /* interrupted: no more runs start */
    } else if (!c->remote) {
        while (c->done && c->next < c->n_runs && c->done[c->next]) {
            c->next++; /* finished before the campaign was interrupted (--resume) */
        }
        if (c->next < c->n_runs) {
            i = run_at(c, c->next++);
        }
    } else {
        for (;;) {
            if (c->q_next >= c->q_end && c->p_next < c->p_end) {
                c->q_next = c->p_next; /* the block fetched ahead */
                c->q_end = c->p_end;
                c->q_len = c->p_end - c->p_next;
                c->p_next = c->p_end = 0;
            }
            if (c->q_next < c->q_end || c->q_finished) {
                break;
            }
            c->n_waiting++;
            pthread_cond_signal(&c->need);
            pthread_cond_wait(&c->have, &c->lock);
            c->n_waiting--;
        }
        if (c->q_next < c->q_end) {
            i = run_at(c, c->q_next++);
        }
        if (wants_block(c)) {
            pthread_cond_signal(&c->need);
        }
    }
    pthread_mutex_unlock(&c->lock);
    return i;
}

/* Rank 0, for another rank: a block of positions, a share of what is left. */
static long grant(void *user, long *start)
{
    mc_campaign *c = user;
    long left, count;
    pthread_mutex_lock(&c->lock);
    left = cli_csv_signal() != 0 ? 0 : c->n_runs - c->next;
    count = left / (2L * c->a->mpi.size * c->a->jobs);
    count = count < 1 ? (left > 0) : count;
    *start = c->next;
    c->next += count;
    pthread_mutex_unlock(&c->lock);
    return count;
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
        c->res.setup_failed = 1;
        pthread_mutex_unlock(&c->lock);
    }
    free(params);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    pthread_mutex_lock(&c->lock);
    c->n_alive--;
    pthread_cond_signal(&c->need);
    pthread_mutex_unlock(&c->lock);
    return NULL;
}

/* A rank other than 0: ask rank 0 for the next block whenever wants_block says so. */
static void feed(mc_campaign *c)
{
    const mc_mpi *mpi = &c->a->mpi;
    int told_done = 0;
    pthread_mutex_lock(&c->lock);
    for (;;) {
        long start = 0, count;
        while (c->n_alive > 0 && !wants_block(c)) {
            pthread_cond_wait(&c->need, &c->lock);
        }
        if (c->n_alive == 0 || cli_csv_signal() != 0) {
            break;
        }
        pthread_mutex_unlock(&c->lock);
        count = mc_mpi_ask(mpi, &start);
        pthread_mutex_lock(&c->lock);
        c->p_next = start; /* next_run takes it when the current block is done */
        c->p_end = start + count;
        told_done = count == 0;
        pthread_cond_broadcast(&c->have);
        if (told_done) {
            break;
        }
    }
    c->q_finished = 1; /* the workers waiting for a block stop waiting */
    pthread_cond_broadcast(&c->have);
    pthread_mutex_unlock(&c->lock);
    if (!told_done) {
        mc_mpi_leave(
            mpi); /* the workers are gone (or a signal came): rank 0 gives the rest to others */
    }
}

/* The workers, and under MPI the main thread's part: serving (rank 0) or feeding (others). */
static void run_workers(mc_campaign *c)
{
    const mc_mpi *mpi = &c->a->mpi;
    long jobs = c->a->jobs;
    pthread_t threads[256];
    long started = 0;
    if (!c->remote && mpi->size == 1 && c->n_runs < jobs) {
        jobs = c->n_runs;
    }
    c->n_alive = (int)jobs;
    if (jobs <= 1 && mpi->size == 1) {
        worker_main(c);
        return;
    }
    for (; started < jobs; started++) {
        if (pthread_create(&threads[started], NULL, worker_main, c) != 0) {
            break; /* the threads already started share the remaining runs */
        }
    }
    pthread_mutex_lock(&c->lock);
    c->n_alive -= (int)(jobs - started); /* those that did not start (the others may be done) */
    pthread_cond_signal(&c->need);
    pthread_mutex_unlock(&c->lock);
    if (mpi->size > 1 && mpi->rank == 0) {
        mc_mpi_serve(mpi, grant, c);
    } else if (c->remote) {
        feed(c);
    }
    if (started == 0) {
        pthread_mutex_lock(&c->lock);
        c->n_alive = 1;
        pthread_mutex_unlock(&c->lock);
        worker_main(c); /* no thread could start: this one works (rank 0 has served by now) */
    }
    for (long k = 0; k < started; k++) {
        pthread_join(threads[k], NULL);
    }
}

/* Every rank's results into rank 0's. */
static int gather(mc_campaign *c)
{
    const mc_mpi *mpi = &c->a->mpi;
    int rc = CLI_OK;
    if (mpi->rank != 0) {
        unsigned char *buf = NULL;
        size_t n = 0;
        if (mc_results_pack(&c->res, &buf, &n) != 0 || mc_mpi_send(mpi, buf, n) != 0) {
            /* Rank 0 must still hear from this rank: an empty message says "lost". */
            fprintf(stderr, "limber mc: rank %d: its results could not be sent (out of memory)\n",
                    mpi->rank);
            mc_mpi_send(mpi, "", 0);
        }
        free(buf);
        return CLI_OK;
    }
    for (int r = 1; r < mpi->size; r++) {
        size_t n = 0;
        unsigned char *buf = mc_mpi_recv(mpi, r, &n);
        mc_results from;
        mc_results_init(&from, c->a);
        if (!buf || n == 0 || mc_results_unpack(&from, buf, n) != 0) {
            fprintf(stderr, "limber mc: the results of rank %d were lost\n", r);
            rc = CLI_SIM_FAILED;
        } else {
            mc_results_merge(&c->res, &from);
        }
        mc_results_free(&from);
        free(buf);
    }
    return rc;
}

int mc_campaign_run(const mc_args *a)
{
    mc_campaign c;
    int rc = CLI_OK;
    memset(&c, 0, sizeof c);
    c.a = a;
    c.n_runs = a->shard < a->runs ? (a->runs - a->shard + a->n_shards - 1) / a->n_shards : 0;
    c.remote = a->mpi.rank > 0;
    mc_results_init(&c.res, a);
    c.journal.fd = -1;
    /* SIGINT, SIGTERM and SIGHUP stop the campaign: the runs in flight stop at their next row,
     * no new run starts, and the summary of the finished runs is written. */
    cli_csv_stop_on_signal();
    if (a->mpi.size == 1 && c.n_runs > 0) {
        c.done = calloc((size_t)c.n_runs, 1);
        rc = c.done ? mc_journal_open(&c.journal, a, a->resume, &c.res, c.done, c.n_runs)
                    : CLI_SIM_FAILED;
        if (rc != CLI_OK) {
            free(c.done);
            mc_results_free(&c.res);
            return rc;
        }
    }
    if (pthread_mutex_init(&c.lock, NULL) != 0 || pthread_cond_init(&c.have, NULL) != 0 ||
        pthread_cond_init(&c.need, NULL) != 0) {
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
            c.res.n_compiles = 1;
        }
        cli_progress_start(&c.progress, "mc", a->c.quiet);
        run_workers(&c);
        cli_progress_clear(&c.progress);
        if (a->mpi.size > 1) {
            rc = gather(&c);
        }
        if (mc_journal_close(&c.journal) != 0) {
            fprintf(stderr, "limber mc: the journal could not be written: --resume would run "
                            "some finished runs again\n");
            rc = CLI_SIM_FAILED;
        }
        if (a->mpi.rank == 0) {
            int wrc = mc_results_write(&c.res, a, c.n_runs);
            rc = rc != CLI_OK && wrc == CLI_OK ? rc : wrc;
        }
        lb_system_destroy(sys);
        lb_model_destroy(m);
        lb_context_destroy(ctx);
    }
    pthread_cond_destroy(&c.have);
    pthread_cond_destroy(&c.need);
    pthread_mutex_destroy(&c.lock);
    mc_results_free(&c.res);
    free(c.done);
    return rc;
}
