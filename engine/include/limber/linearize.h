/*
 * The linearizer: linear models of any part of a diagram at any instant of a run.
 *
 * At each instant the run's complete snapshot is restored (from a trajectory file, or from one
 * simulation that stops at every requested instant), the outputs are computed at that instant,
 * and each continuous block of the chosen subgraph is linearized on its own: exactly through
 * its "lb.jacobian" or "lb.linear_model" extension (delays: a Pade approximant), otherwise by
 * central differences with steps scaled to each variable. The block models are then assembled
 * through the connections (algebraic loops included, by one linear solve), with everything
 * outside the subgraph frozen at the snapshot. Discrete and constant blocks are held: their
 * outputs are frozen, their states are not in the model.
 *
 * Input points are signals perturbed additively (every consumer in the subgraph sees the
 * perturbation); output points are signals measured as their producer computes them, plus the
 * perturbation when the same signal is also an input point and not opened. An opened signal is
 * broken: its consumers see its operating value (plus any perturbation injected there), so an
 * input, an output and an opening at one signal give the transfer around the loop through it.
 */
#ifndef LIMBER_LINEARIZE_H
#define LIMBER_LINEARIZE_H

#include "limber/limber.h"
#include "limber/lti.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct lb_lin_options {
    size_t struct_size;
    const double *times; /* instants, within the run */
    int n_times;
    const char *const *inputs; /* signals: "block.port", "block", or a subsystem port */
    int n_inputs;
    const char *const *outputs;
    int n_outputs;
    const char *const *blocks; /* the subgraph as block paths; NULL: see subsystem */
    int n_blocks;
    const char *subsystem;   /* or every block under this subsystem path; NULL and no blocks: all */
    const char *const *open; /* signals to break */
    int n_open;
    const char *trajectory;    /* take snapshots from this file instead of simulating */
    double rel_step;           /* central-difference step relative to max(|v|, 1); default 1e-5 */
    int pade_order;            /* order of the delays' Pade approximants; default 2 */
    const lb_sim_options *sim; /* settings for the simulation to the instants; NULL: the file's */
} lb_lin_options;

void lb_lin_options_init(lb_lin_options *o);

/* Linear models at every instant, in the order of o->times, appended to a new set (destroy
 * with lb_lti_set_destroy). Errors (unknown signal, an instant not in the trajectory, a
 * simulation failure, a singular interconnection) go to diag. Many instants cost one
 * simulation. The system is not changed (each instant works in a run of its own), so several
 * threads may linearize one compiled system at once. */
lb_status lb_system_linearize(const lb_system *sys, const lb_lin_options *o, lb_lti_set **out,
                              lb_diag *diag);

/* The diagram's own response to a step of `amplitude` on o->inputs[0] from the instant
 * o->times[0] (a snapshot from o->trajectory, or a run to it), divided by the amplitude: the
 * difference of two runs resumed from the snapshot, with and without the step, sampled at
 * n_points instants over duration. The logged signals of the system are the outputs: dev holds
 * n_points rows of *width values (allocate n_points x the total logged width). For checking a
 * linear model against the nonlinear diagram (limber lti compare). */
lb_status lb_system_step_deviation(const lb_system *sys, const lb_lin_options *o, double amplitude,
                                   double duration, int n_points, double *dev, int *width,
                                   lb_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* LIMBER_LINEARIZE_H */
