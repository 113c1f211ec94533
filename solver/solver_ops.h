/*
 * The ops tables of the built-in integrators (internal to solver/). registry.c lists them for
 * lb__solver_find; the engine reaches them only through that lookup.
 */
#ifndef LIMBER_SOLVER_OPS_H
#define LIMBER_SOLVER_OPS_H

#include "solver/solver.h"

/* Fixed step, own allocation-free loop (fixed.c). */
extern const lb_solver_ops lb__solver_euler;
extern const lb_solver_ops lb__solver_heun;
extern const lb_solver_ops lb__solver_rk4;

/* ARKODE ERKStep with the Dormand-Prince 5(4) table (arkode.c). */
extern const lb_solver_ops lb__solver_dopri5;

/* CVODE BDF and Adams-Moulton (cvode.c): Newton with the caller's Jacobian (dense, band or KLU)
 * or a difference-quotient one (bdf-dq), or fixed-point iteration (adams-fixed). */
extern const lb_solver_ops lb__solver_bdf;
extern const lb_solver_ops lb__solver_bdf_dq;
extern const lb_solver_ops lb__solver_adams;
extern const lb_solver_ops lb__solver_adams_fixed;

#endif /* LIMBER_SOLVER_OPS_H */
