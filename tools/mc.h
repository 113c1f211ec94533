/*
 * limber mc inside the CLI (docs/montecarlo.md). The engine-facing parts, the distributions,
 * the exact statistics and one run of a campaign, are the library's (limber/mc.h). Here:
 *
 *   tools/cmd_mc.c       the options, the checks made before any run, the command
 *   tools/mc_spec.c      --vary's text, and a campaign file under the command line
 *   tools/mc_campaign.c  the campaign file itself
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
    cli_limits limits; /* --limit, --max-abs (the output limit is per run's CSV) */
} mc_args;

/* ---- tools/mc_spec.c ---- */

/* NAME=KIND(NUMBER,...) into p (zeroed by the caller); CLI_OK or CLI_BAD_INPUT, printed. */
int mc_parse_vary(lb_mc_param *p, const char *text);
/* The command line's names: none dispersed twice, none both --set and --vary. */
int mc_check_names(const mc_args *a);
/* Whatever the command line leaves unset comes from the campaign file a->cf. */
int mc_merge_campaign(mc_args *a);

/* ---- tools/cmd_mc.c ---- */

/* A context with the plugins and the limits of the command line. */
lb_context *mc_context(const mc_args *a);
/* The diagram with --set and --log applied; NULL (message printed) on failure. */
lb_model *mc_load_model(lb_context *ctx, const mc_args *a);

/* ---- tools/mc_run.c ---- */

/* One run's sink: its CSV, and its values at the statistics instants. */
typedef struct mc_sink {
    cli_csv csv;
    lb_sink out; /* the CSV sink this one wraps */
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
} mc_sink;

/* What became of one run. */
typedef struct mc_outcome {
    int code;     /* the run's exit code, as limber run would give */
    int started;  /* the simulation began (the CSV header was written) */
    int compiled; /* it has a compiled system (its own or the shared one) */
    int compiled_here; /* it compiled its own */
    unsigned long long hash;
    lb_sim_stats stats;
    char status[2048]; /* "ok", or the first error */
    mc_sink s;
} mc_outcome;

/* Run i, with the shared system when there is one (else compiled from m in ctx, with params as
 * the scratch of its drawn values): its files written, its outcome in o (mc_outcome_free). */
void mc_run_one(const mc_args *a, const lb_system *shared, lb_context *ctx, lb_model *m,
                double *params, long i, mc_outcome *o);
void mc_outcome_free(mc_outcome *o);
void mc_free_names(char **names, int n);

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
