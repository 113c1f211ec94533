/*
 * limber tune: the margins of a loop at many instants as functions of top-level parameters
 * (tools/tune_eval.c), and the command that maximizes the worst of them (tools/cmd_tune.c).
 *
 * One evaluation sets the parameters on the model, compiles it, simulates to the instants and
 * linearizes the loop there (lb_system_linearize with an input, an output and an opening at the
 * loop signal, signs changed: L(s) for negative feedback, as limber linearize --loop writes it),
 * and computes the complete margins of every instant (lb_lti_allmargins_compute), exactly as
 * limber linearize followed by limber lti margins would. The requirements are turned into
 * normalized slacks (docs/lti.md, "Tuning"): a slack >= 0 means the requirement holds, 0.5
 * that the margin is 50 % above what is asked.
 */
#ifndef LIMBER_TOOLS_TUNE_H
#define LIMBER_TOOLS_TUNE_H

#include <stdio.h>

#include "limber/linearize.h"
#include "limber/lti.h"

/* The requirements of lti margins: given ones have has_* = 1. */
typedef struct tune_req {
    double pm_min, gm_min, gm_low_max, drift_max;
    int has_pm, has_gm, has_low;
} tune_req;

enum { TUNE_PM = 0, TUNE_GM = 1, TUNE_LOW = 2, TUNE_N_REQ = 3 };

/* A slack is capped there (a margin that does not exist, e.g. no lower gain margin, is
 * infinitely far from its requirement): the optimizer then looks at the other ones. */
#define TUNE_SLACK_CAP 10.0
/* The slack of every requirement at an instant whose run or linearization failed: worse than
 * any unstable loop (whose slacks are in [-2, -1)). */
#define TUNE_SLACK_FAILED -3.0

typedef struct tune_problem {
    lb_context *ctx;
    lb_model *model; /* the parameters are set on it, evaluation after evaluation */
    int n_par;
    char **names;        /* the tuned top-level parameters */
    lb_lin_options lo;   /* the instants, the loop, the simulation settings */
    double w_min, w_max; /* the margin search range (<= 0: from the poles and zeros) */
    tune_req req;
} tune_problem;

typedef struct tune_instant {
    double t;
    lb_lti_allmargins mg; /* valid when has_mg */
    int has_mg;
    int stable;               /* max_re < drift_max */
    double slack[TUNE_N_REQ]; /* of the given requirements; TUNE_SLACK_CAP for the others */
    char fail[64];            /* as lti margins' fail column: "unstable;pm;gm;gm_low" */
} tune_instant;

typedef struct tune_result {
    int n;
    tune_instant *inst;
    double worst;         /* the smallest slack of a given requirement over the instants */
    int worst_k, worst_r; /* where: instant and requirement (TUNE_PM, ...) */
    int n_failed;         /* instants where a requirement fails */
    int failed;           /* the run or the linearization failed: diag says why */
    lb_diag diag;
} tune_result;

/* Evaluate at the parameter values p[0..n_par). Returns 0; or -1 when out of memory or when a
 * value cannot be set (message printed). A failure of the compile, the run or the linearization
 * is not an error here: r->failed is set, r->diag holds the message and every slack is
 * TUNE_SLACK_FAILED. Free r with tune_result_free. */
int tune_evaluate(tune_problem *P, const double *p, tune_result *r);
void tune_result_free(tune_result *r);

/* The table of lti margins (the same header and columns, numbers printed the same way), one
 * row per instant; a failed evaluation prints its message instead. */
void tune_table_print(FILE *f, const tune_result *r);
/* The name of a requirement: "pm", "gm", "gm_low". */
const char *tune_req_name(int r);

#endif
