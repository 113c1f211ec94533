/*
 * One run of a Monte Carlo campaign (limber/mc.h): run i is a pure function of the campaign and
 * i. Its dispersed values are drawn from keys of (S, i, name) and its noise seed is S + i, so it
 * gives the same numbers whichever thread, process or order runs it.
 */
#include <stdio.h>

#include "limber/mc.h"

void lb_mc_campaign_draw(const lb_mc_campaign *c, long i, double *values)
{
    lb_mc_draw_run(c->vary, c->n_vary, c->corr && c->corr->n > 0 ? c->corr : NULL,
                   (uint64_t)c->seed, (uint64_t)i, values);
}

lb_status lb_mc_run_compile(const lb_mc_campaign *c, lb_context *ctx, lb_model *m, long i,
                            double *values, lb_system **sys, lb_diag *diag)
{
    lb_status st;
    *sys = NULL;
    lb_mc_campaign_draw(c, i, values);
    for (int k = 0; k < c->n_vary; k++) {
        char text[40];
        snprintf(text, sizeof text, "%.17g", values[k]);
        st = lb_model_set_param(m, c->vary[k].name, text, diag);
        if (st != LB_OK) {
            return st;
        }
    }
    lb_diag_clear(diag);
    return lb_system_compile(ctx, m, sys, diag);
}

lb_status lb_mc_run_simulate(const lb_mc_campaign *c, const lb_system *sys, long i,
                             const lb_sink *sink, lb_sim_stats *stats, lb_diag *diag)
{
    lb_sim_options opts = c->opts;
    opts.seed = c->seed + (double)i;
    lb_diag_clear(diag);
    return lb_system_simulate(sys, &opts, sink, stats, diag);
}
