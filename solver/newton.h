/*
 * The solver of the algebraic loops (internal): small dense nonlinear systems F(z) = 0.
 *
 * Damped Newton first: forward-difference Jacobian, LU by LAPACK, reused across iterations and
 * calls while it keeps converging (modified Newton), refreshed when the residual stops falling
 * fast; every step is checked by a backtracking line search on the weighted sum of squares of
 * F, with weights frozen for the iteration. When Newton cannot go on (line search stalled,
 * singular Jacobian, iteration limit) a fallback starts from the best point Newton reached:
 * for one unknown, a bracket search and Brent's method, which find any root a sign change
 * encloses; for several, Levenberg-Marquardt, which also walks through singular Jacobians.
 * Everything is allocated at create; solve never allocates. See docs/algebraic-loops.md.
 */
#ifndef LIMBER_SOLVER_NEWTON_H
#define LIMBER_SOLVER_NEWTON_H

#include <stddef.h>

#include "limber/limber.h"

/* F = residual at z; return 0, or non-zero when it cannot be evaluated. */
typedef int (*lb_resid_fn)(void *user, const double *z, double *F);

typedef struct lb_newton lb_newton;

/* alloc: where its buffers come from (copied; must outlive it); NULL: the C library's. */
lb_newton *lb__newton_create(const lb_allocator *alloc, int n);
/* The bytes lb__newton_create(n) allocates (SIZE_MAX when they do not fit a size): two n x n
 * matrices, twelve vectors and the pivots (the memory budget counts it before creating). */
size_t lb__newton_bytes(size_t n);
void lb__newton_destroy(lb_newton *nw);
/* Forget the Jacobian (after a discontinuity). */
void lb__newton_reset(lb_newton *nw);

typedef struct lb_newton_result {
    int iters;       /* Newton iterations plus fallback iterations */
    int evals;       /* residual evaluations, all of them */
    int fallback;    /* 0: Newton converged (or failed before any fallback); 1: the fallback ran */
    double residual; /* max |F_i| / (atol + rtol |z_i|) at best; <= 1 when converged */
    /* The point of least sum (F_i / w_i)^2, w_i = atol + rtol |z_i| at the guess (n values,
     * owned by the solver): the solution on success, the closest approach on failure. */
    const double *best;
    const double *last; /* the last point evaluated before the final one (owned by the solver) */
    const char *newton_why; /* why Newton gave up (before a fallback), or NULL */
    const char *why;        /* failure reason (of the fallback when it ran), NULL on success */
} lb_newton_result;

/* Solve from the guess in z (overwritten with the solution). Converged when every
 * |F_i| <= atol + rtol |z_i|; the last residual evaluation is at the returned z. Newton and
 * the fallback each get max_iter iterations (Brent's method at least 100). Returns 0 on
 * success; 1 when no solution was found, with z the best point reached (and evaluated last);
 * -1 when the residual failed. Not re-entrant on one nw; separate solvers are independent. */
int lb__newton_solve(lb_newton *nw, lb_resid_fn f, void *user, double *z, double rtol, double atol,
                     int max_iter, lb_newton_result *res);

#endif
