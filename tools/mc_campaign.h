/*
 * A limber mc campaign file (docs/montecarlo.md, "Campaign files"): what the command line of
 * limber mc sets (runs, seed, jobs, output folder, statistics instants, --set, --log, the
 * simulation settings) and the dispersions with their correlation. One model, two readers:
 * tools/mc_campaign_xml.c (libxml2) and tools/mc_campaign_json.c (cJSON) fill it alike, and
 * tools/mc_campaign.c holds what they share. The command line overrides it; tools/mc_spec.c does
 * the merging.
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
    int is_json; /* read from JSON (the messages name its keys, not elements) */
} mc_campaign_file;

/* Read path into f (zeroed first). 0; or 2 (bad input) with one message on standard error,
 * "FILE:LINE:COL: error: ...". */
int mc_campaign_read(const char *path, mc_campaign_file *f);
void mc_campaign_free(mc_campaign_file *f);

/* ---- for the two readers (tools/mc_campaign.c) ---- */

/* Each reads text (len bytes, NUL-ended) of path into f (initialized); 0 or 2 (printed). */
int mc_campaign_read_xml(const char *path, const char *text, size_t len, mc_campaign_file *f);
int mc_campaign_read_json(const char *path, const char *text, size_t len, mc_campaign_file *f);

void mc_campaign_init(mc_campaign_file *f);
/* A parameter name: a letter or '_', then letters, digits or '_'. */
int mc_campaign_is_name(const char *s);
/* A zeroed new last entry of f->vary (freed with f), or NULL when out of memory. */
lb_mc_param *mc_campaign_new_vary(mc_campaign_file *f);
/* Where name was dispersed before the last entry of f->vary, or NULL. */
const char *mc_campaign_dispersed(const mc_campaign_file *f, const char *name);
/* Finish a dispersion read at loc ("file:line:col"): its where and its --vary text, kind(...)
 * with %.17g numbers. 0, or -1 when out of memory. */
int mc_campaign_vary_done(lb_mc_param *p, const char *kind, const char *loc);
/* Append a --set (a=b) or --log (a or a=b) in file order. 0, or -1 when out of memory. */
int mc_campaign_add_edit(mc_campaign_file *f, const char *opt, const char *a, const char *b);
/* Append a copy of s to names[n]. 0, or -1 when out of memory. */
int mc_campaign_add_name(char ***names, int *n, const char *s);
/* The checks of the whole campaign (the correlation): 0 or 2 (printed). */
int mc_campaign_check(const mc_campaign_file *f);

#endif
