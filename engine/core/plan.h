/*
 * The plan of a run (internal): the settings a run uses, merged from the diagram's <simulation>
 * and the caller's lb_sim_options, checked, with the snapshot instants sorted. make_plan is the
 * one place that decides what a setting means; the run loop (sim.c) only reads the plan.
 */
#ifndef LIMBER_CORE_PLAN_H
#define LIMBER_CORE_PLAN_H

#include "engine/core/engine.h"
#include "solver/solver.h"

typedef struct plan {
    double t0, stop, dt_out;
    double t_begin; /* t0, or the time of the snapshot the run resumes from */
    double *stops;  /* snapshot instants, sorted, in (t_begin, stop] plus t_begin itself */
    int n_stops;
    int zero_crossings;
    double max_abs; /* the growth watchdog's bound (states and outputs); 0: none */
    const lb_solver_ops *ops;
    lb_solver_settings set;
    /* The solvers' allocator (set.alloc points here): the context's, noting a failure in nomem
     * so that a solver that cannot start for want of memory is LB_ERR_NOMEM. */
    lb_allocator alloc;
    const lb_allocator *ctx_alloc;
    int nomem;
} plan;

/* Merge and check the settings of a run. On failure diag says which setting is wrong; p->stops
 * may still need free(). */
lb_status lb__make_plan(const lb_system *sys, const lb_sim_options *o, plan *p, lb_diag *diag);
/* The checks of lb__make_plan on the diagram's settings alone (what limber check promises):
 * the compiler calls it, so a diagram that compiles has settings a run accepts. */
lb_status lb__plan_check(const lb_system *sys, lb_diag *diag);
/* Two instants equal to rounding (relative 1e-12). */
int lb__same_time(double a, double b);
/* Where run-time errors point: the diagram's <simulation> element, else the file itself. */
lb_loc lb__run_loc(const lb_system *sys);

#endif
