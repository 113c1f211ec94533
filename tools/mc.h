/*
 * limber mc inside the CLI (docs/montecarlo.md). The engine-facing parts, the distributions,
 * the exact statistics and one run of a campaign, are the library's (limber/mc.h). Here:
 *
 *   tools/cmd_mc.c       the options, the checks made before any run, the command
 *   tools/mc_spec.c      --vary's text, and a campaign file under the command line
 *   tools/mc_campaign.c  the campaign model (tools/mc_campaign.h); its readers
 *                        tools/mc_campaign_xml.c and tools/mc_campaign_json.c
 *   tools/mc_run.c       one run: its CSV, its values at the statistics instants, its JSON
 *   tools/mc_orch.c      the runs of a shard: threads (and MPI ranks), the shard's summary
 *   tools/mc_summary.c   the summary file, written and read
 *   tools/mc_merge.c     limber mc-merge
 */
#ifndef LIMBER_TOOLS_MC_H
#define LIMBER_TOOLS_MC_H

#include <stdio.h>

#include "limber/mc.h"
#include "tools/cli.h"
#include "tools/mc_campaign.h"

/* ---- tools/mc_mpi.c: MPI, when built with it and launched by mpirun ---- */

typedef struct mc_mpi {
    int on;   /* MPI was initialized: launched by mpirun (or another PMI launcher) */
    int rank; /* 0 when off */
    int size; /* 1 when off */
} mc_mpi;

/* Initialize MPI when launched by mpirun, else leave it off. 0, or -1 (printed). */
int mc_mpi_start(mc_mpi *m);
void mc_mpi_end(mc_mpi *m);
/* The largest v of every rank (v itself when off). */
int mc_mpi_max(const mc_mpi *m, int v);
/* Rank 0's v, on every rank. */
int mc_mpi_bcast(const mc_mpi *m, int v);
/* Rank 0: answer the other ranks' requests with grant's blocks (start, count) until every one
 * was told 0 runs or left. */
void mc_mpi_serve(const mc_mpi *m, long (*grant)(void *user, long *start), void *user);
/* Another rank: the next block from rank 0 (its count; 0: no runs left). */
long mc_mpi_ask(const mc_mpi *m, long *start);
/* Another rank: it will ask for no more blocks. */
void mc_mpi_leave(const mc_mpi *m);
/* Another rank: its results, n bytes, to rank 0. 0, or -1 when too large. */
int mc_mpi_send(const mc_mpi *m, const void *buf, size_t n);
/* Rank 0: the results of rank from (malloc'd, *n bytes). */
void *mc_mpi_recv(const mc_mpi *m, int from, size_t *n);

/* ---- tools/mc_metric.c: per-run metrics ---- */

typedef enum mc_metric_kind {
    MC_METRIC_MAX_ABS,
    MC_METRIC_MAX,
    MC_METRIC_MIN,
    MC_METRIC_AT,
    MC_METRIC_TIME_ABOVE,
    MC_METRIC_TIME_BELOW,
    MC_METRIC_RMS,
    MC_METRIC_FIRST_ABOVE,
    MC_METRIC_FIRST_BELOW
} mc_metric_kind;

typedef struct mc_metric {
    char *name; /* its column in runs_<I>of<K>.csv */
    char *text; /* KIND(SIGNAL,...) as given */
    mc_metric_kind kind;
    char *signal; /* a column name of the run's rows */
    double x[2];  /* T, X, or T0 and T1 */
} mc_metric;

/* One run's progress on one metric. */
typedef struct mc_metric_state {
    double acc, t_first, t_last;
    int got;
} mc_metric_state;

/* NAME=KIND(SIGNAL[,X[,Y]]) into m; where: "FILE:LINE:COL" of a campaign file, or NULL for the
 * command line. CLI_OK or CLI_BAD_INPUT (printed). */
int mc_metric_parse(mc_metric *m, const char *text, const char *where);
void mc_metric_free(mc_metric *m);
void mc_metric_start(const mc_metric *m, mc_metric_state *s);
/* A row: the signal's value v at t, after (tp, vp) when have_prev. */
void mc_metric_row(const mc_metric *m, mc_metric_state *s, double t, double v, int have_prev,
                   double tp, double vp);
/* The run's value; -1 with a message in err when the run's rows cannot give it. */
int mc_metric_finish(const mc_metric *m, const mc_metric_state *s, double *value, char *err,
                     size_t size);

/* The statistics of one column of values over runs. */
typedef struct mc_column {
    lb_mc_stat stat; /* of the values that are not nan */
    long missing;    /* nan values */
    double stat_min, stat_max;
    long min_run, max_run; /* the lowest-numbered run of each extreme; -1 when none */
} mc_column;

/* Percentile p (0 to 100) of sorted[0..n-1], linear between the closest ranks. */
double mc_percentile(const double *sorted, long n, double p);
/* Statistics and n_pct percentiles of v[0..n-1] (the values of the runs run[0..n-1]). 0, or -1
 * when out of memory. */
int mc_column_stats(const double *v, const long *run, long n, const double *pct, int n_pct,
                    mc_column *out, double *pct_out);

typedef struct mc_args {
    const char *file, *dir;
    long runs;
    double seed;
    long shard, n_shards;
    long jobs;
    cli_common c; /* c.sim: the command line's settings (NAN or NULL where not given); c.edits:
                   * --set and --log in command-line order; c.plugins */
    lb_sim_options opts; /* c.sim, as every run starts from it */
    lb_mc_param *vary;   /* the dispersed parameters */
    int n_vary;
    lb_mc_corr corr;      /* corr.n = 0: none correlated */
    lb_mc_campaign lc;    /* the library's view of the above (seed, vary, corr, opts) */
    const char *campaign; /* --campaign FILE */
    mc_campaign_file cf;  /* its contents (what the runs use is moved or pointed to) */
    double *at;           /* every --stats-at list, joined */
    int n_at;
    cli_limits limits;  /* --limit, --max-abs (the output limit is per run's CSV) */
    int shard_given;    /* --shard was given (else SLURM_ARRAY_TASK_ID may set it) */
    mc_metric *metrics; /* --metric, then the campaign file's */
    int n_metrics;
    double *pct; /* --percentiles (default 5, 50, 95) */
    int n_pct;
    char **env; /* --envelope: the signals (column names) whose bands are written */
    int n_env;
    double env_step; /* --envelope-step (NAN: the output step, else 1/100 of the run) */
    double *env_at;  /* the envelope's instants, set before the runs */
    int n_env_at;
    int per_run; /* --per-run: write run_<i>.csv and run_<i>.json */
    int resume;  /* --resume: complete the campaign of the journal in DIR */
    mc_mpi mpi;
} mc_args;

/* ---- tools/mc_spec.c ---- */

/* NAME=KIND(NUMBER,...) into p (zeroed by the caller); CLI_OK or CLI_BAD_INPUT, printed. */
int mc_parse_vary(lb_mc_param *p, const char *text);
/* The command line's names: none dispersed twice, none both --set and --vary. */
int mc_check_names(const mc_args *a);
/* Whatever the command line leaves unset comes from the campaign file a->cf. */
int mc_merge_campaign(mc_args *a);
/* The metric names are free, the envelope step positive; the default percentiles. */
int mc_check_metrics(mc_args *a);

/* ---- tools/cmd_mc.c ---- */

/* A context with the plugins and the limits of the command line. */
lb_context *mc_context(const mc_args *a);
/* The diagram with --set and --log applied; NULL (message printed) on failure. */
lb_model *mc_load_model(lb_context *ctx, const mc_args *a);

/* ---- tools/mc_run.c ---- */

/* One run's sink: its CSV, and its values at the statistics instants. */
typedef struct mc_sink {
    const struct mc_args *a;
    FILE *file; /* run_<i>.csv, NULL without --per-run */
    cli_csv csv;
    lb_sink out; /* the CSV sink this one wraps (with a file) */
    int begun;   /* the simulation began: the columns are known */
    const double *at;
    int n_at;  /* 0: the statistics are taken at the last row */
    int n_pts; /* max(1, n_at) */
    int n_values;
    char **cols; /* the column names, n_values */
    double *prev, prev_t;
    int have_prev;
    double *val; /* n_pts rows of n_values */
    unsigned char *got;
    int oom;
    int interrupted;         /* the sink stopped the run for a signal */
    mc_metric_state *mstate; /* per metric */
    int *mcol;               /* per metric: its column, -1 when the run lacks it */
    int *ecol;               /* per envelope signal: its column */
    double *eval;            /* n_env_at rows of n_env values */
    unsigned char *egot;
} mc_sink;

/* What became of one run. */
typedef struct mc_outcome {
    int code;          /* the run's exit code, as limber run would give */
    int started;       /* the simulation began (the CSV header was written) */
    int compiled;      /* it has a compiled system (its own or the shared one) */
    int compiled_here; /* it compiled its own */
    unsigned long long hash;
    lb_sim_stats stats;
    char status[2048]; /* "ok", or the first error */
    mc_sink s;
    double *row;     /* the results row: drawn values, metrics, envelope values */
    int interrupted; /* stopped by SIGINT, SIGTERM or SIGHUP: not a finished run */
} mc_outcome;

/* Run i, with the shared system when there is one (else compiled from m in ctx, with params as
 * the scratch of its drawn values): its files written, its outcome in o (mc_outcome_free). */
void mc_run_one(const mc_args *a, const lb_system *shared, lb_context *ctx, lb_model *m,
                double *params, long i, mc_outcome *o);
void mc_outcome_free(mc_outcome *o);
void mc_free_names(char **names, int n);

/* ---- tools/mc_results.c ---- */

/* One run's row of runs_<I>of<K>.csv. */
typedef struct mc_run_row {
    long run;
    int code;
    double *v;    /* width values: the drawn parameters, the metrics, the envelope values */
    char *status; /* NULL: ok */
} mc_run_row;

/* What a shard (or one rank, or one thread pool) has found so far. */
typedef struct mc_results {
    long n_ok, n_failed, n_refused, n_compiles; /* refused: failed before the simulation began */
    int oom, setup_failed, cols_differ;
    int n_cols; /* the logged signal elements, fixed by the first successful run */
    char **cols;
    int n_pts;         /* statistics instants: max(1, n_at) */
    lb_mc_stat *cells; /* n_cols x n_pts */
    long end_run;      /* without --stats-at: the lowest successful run, whose last time ... */
    double end_time;   /* ... is the summary's time */
    int width;         /* values per table row */
    mc_run_row *rows;
    long n_rows, cap_rows;
} mc_results;

void mc_results_init(mc_results *r, const mc_args *a);
void mc_results_free(mc_results *r);
/* Add run i (its column names may be taken from o). */
void mc_results_add(mc_results *r, long i, mc_outcome *o);
/* Add from into into, exactly (from's column names may be taken). */
void mc_results_merge(mc_results *into, mc_results *from);
/* As bytes (malloc'd) for another rank of the same binary; 0, or -1 when out of memory. */
int mc_results_pack(const mc_results *r, unsigned char **buf, size_t *n);
/* Bytes of mc_results_pack into r (initialized for the same campaign); 0 or -1. */
int mc_results_unpack(mc_results *r, const unsigned char *buf, size_t n);
/* Write summary_<I>of<K>.csv and runs_<I>of<K>.csv and the last line on stderr; the exit
 * code of the campaign of n_runs runs. */
int mc_results_write(mc_results *r, const mc_args *a, long n_runs);

/* ---- tools/mc_journal.c: finished runs, committed one line each, for --resume ---- */

typedef struct mc_journal {
    int fd; /* -1: none */
    int failed;
    long n_replayed; /* runs read back by --resume */
    long good_end;   /* the end of its last complete line */
} mc_journal;

/* Open DIR/journal_<I>of<K>.txt: anew, or with resume read back into r (done[pos] set for each
 * run it holds; a run's position pos = (i - I) / K). CLI_OK, or the exit code (printed). */
int mc_journal_open(mc_journal *j, const mc_args *a, int resume, mc_results *r, unsigned char *done,
                    long n_runs);
/* Commit run i (after mc_results_add; cols_new: r's columns were fixed by this run). */
void mc_journal_add(mc_journal *j, long i, const mc_outcome *o, const mc_results *r, int cols_new);
/* 0, or -1 when a line could not be written. */
int mc_journal_close(mc_journal *j);

/* A shard's journal as limber mc-merge reads it: the campaign, how its report is made, and its
 * runs' rows (res.rows, in journal order; res.n_ok, res.n_failed). */
typedef struct mc_journal_data {
    char *campaign; /* the first line without its shard=I/K */
    long runs;      /* the campaign's runs (all shards') */
    int has_spec;
    int n_vary;
    mc_metric *metrics; /* name and text only */
    int n_metrics;
    double *pct;
    int n_pct;
    char **env;
    int n_env;
    double *env_at;
    int n_env_at;
    mc_results res;
} mc_journal_data;

/* Read path into d (mc_journal_data_free); CLI_OK or CLI_BAD_INPUT, printed as mc-merge's. */
int mc_journal_load(const char *path, mc_journal_data *d);
void mc_journal_data_free(mc_journal_data *d);

/* ---- tools/mc_report.c ---- */

/* metrics_<I>of<K>.csv and .json (with metrics), envelope_<I>of<K>.csv (with --envelope), from
 * r's rows sorted by run; with a->n_shards 0 (limber mc-merge), metrics.csv, metrics.json and
 * envelope.csv. CLI_OK, or CLI_SIM_FAILED (printed). */
int mc_report_write(const mc_results *r, const mc_args *a, long n_runs);

/* ---- tools/mc_orch.c ---- */

/* Run the shard's runs and write its summary; the command's exit code. */
int mc_campaign_run(const mc_args *a);

/* ---- tools/mc_summary.c ---- */

/* One row of a summary: a signal element at an instant. */
typedef struct mc_summary_row {
    char *signal;
    double time;
    lb_mc_stat cell;
} mc_summary_row;

/* Write n rows to path; CLI_OK, or CLI_SIM_FAILED with the message printed ("limber CMD: "). */
int mc_summary_write(const char *cmd, const char *path, const mc_summary_row *rows, int n);
/* Read path's rows (appended to *rows, *n; each signal owned); CLI_OK or CLI_BAD_INPUT, printed
 * as limber mc-merge's. */
int mc_summary_read(const char *path, mc_summary_row **rows, int *n);

#endif
