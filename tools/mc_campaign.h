/*
 * A limber mc campaign file (docs/montecarlo.md, "Campaign files"): what the command line of
 * limber mc sets (runs, seed, jobs, output folder, statistics instants, --set, --log, the
 * simulation settings) and the dispersions with their correlation, read from XML by libxml2.
 * The command line overrides it; tools/cmd_mc.c does the merging.
 */
#ifndef LIMBER_TOOLS_MC_CAMPAIGN_H
#define LIMBER_TOOLS_MC_CAMPAIGN_H

#include "limber/limber.h"
#include "limber/mc.h"

typedef struct mc_campaign_file {
    long runs;   /* 0: not given */
    double seed; /* NAN: not given */
    long jobs;   /* 0: not given */
    char *dir;   /* NULL: not given */
    double *at;  /* the statistics instants; n_at = 0: not given */
    int n_at;
    lb_sim_options sim; /* NAN, NULL or -1 where not given */
    char *solver;       /* sim.solver's text */
    lb_mc_param *vary;  /* name, text and where (file:line:col) are owned */
    int n_vary;
    char **corr_names; /* the correlated parameters, n_corr; NULL when no correlation */
    int n_corr;
    double *corr; /* n_corr x n_corr, row-major */
    char *corr_where;
    const char **edit_opt; /* "set" or "log", in file order */
    char **edit_val;       /* NAME=EXPR or SIGNAL[=NAME] */
    int n_edits;
    struct mc_metric *metrics; /* <metric>, in file order */
    int n_metrics;
    char **env; /* <envelope signals=>; n_env = 0: none */
    int n_env;
    double env_step; /* <envelope step=>; NAN: not given */
    double *pct;     /* percentiles=; n_pct = 0: not given */
    int n_pct;
    int per_run; /* per_run=: 1 on, 0 off, -1 not given */
} mc_campaign_file;

/* Read path into f (zeroed first). 0; or 2 (bad input) with one message on standard error,
 * "FILE:LINE:COL: error: ...". */
int mc_campaign_read(const char *path, mc_campaign_file *f);
void mc_campaign_free(mc_campaign_file *f);

#endif
