/*
 * Integrators behind one ops table (internal). The only place that sees SUNDIALS headers is
 * the .c files in solver/; the engine sees this interface.
 *
 * The engine presents an ODE x' = f(t, x) of n states with optional root functions g(t, x).
 * A solver advances one step at a time, never past t_limit (a discrete sample hit or the stop
 * time), and offers dense output inside the last step so output instants never change the
 * solution. After a discontinuity (a discrete update, a state reset) the engine calls reset.
 */
#ifndef LIMBER_SOLVER_H
#define LIMBER_SOLVER_H

#include <stddef.h>

#include "limber/limber.h"

/* Right-hand side: return 0 on success, > 0 for a recoverable failure (retry a smaller step),
 * < 0 for an unrecoverable one. */
typedef int (*lb_rhs_fn)(void *user, double t, const double *x, double *dx);
typedef int (*lb_root_fn)(void *user, double t, const double *x, double *g);

/* The structure of df/dx in compressed sparse rows: row i has the entries
 * col[row_ptr[i]] .. col[row_ptr[i+1]-1], columns ascending, the diagonal always present (an
 * implicit solver forms I - gamma J). Fixed for the life of a solver. */
typedef struct lb_jac_pattern {
    int n, nnz;
    const int *row_ptr; /* n + 1 */
    const int *col;     /* nnz */
} lb_jac_pattern;

/* The Jacobian df/dx at (t, x): writes vals[k] = d f_i / d x_col[k] for the entries of the
 * pattern, in its order. Returns like lb_rhs_fn (0, > 0 recoverable, < 0 unrecoverable). */
typedef int (*lb_jac_fn)(void *user, double t, const double *x, double *vals);

typedef struct lb_ode {
    int n;       /* states; may be 0 (the solver then only advances time) */
    int n_roots; /* root functions; 0 for none */
    lb_rhs_fn rhs;
    lb_root_fn roots; /* NULL when n_roots == 0 */
    void *user;
    /* Optional (may be NULL): the arrays rhs reads x from and writes dx into without copying.
     * A solver that builds its stage states in x_buf and takes stage derivatives from dx_buf
     * saves two copies per evaluation. The solver must not keep data in them across rhs calls. */
    double *x_buf, *dx_buf;
    /* Optional (NULL: the solver makes its own difference-quotient Jacobian): df/dx with its
     * structure, for the implicit solvers' Newton iteration. Both or neither. */
    lb_jac_fn jac;
    const lb_jac_pattern *jac_pattern;
} lb_ode;

/* The linear solver of the implicit solvers' Newton iteration. AUTO picks from the structure
 * of the Jacobian (see lb__solver_pick_linear); the others force one (tests, benchmarks). */
typedef enum lb_linear_solver {
    LB_LINSOL_AUTO = 0,
    LB_LINSOL_DENSE,
    LB_LINSOL_BAND,
    LB_LINSOL_SPARSE /* KLU */
} lb_linear_solver;

typedef struct lb_solver_settings {
    double h; /* fixed step (fixed-step solvers), initial step hint otherwise (0 = auto) */
    double rtol, atol;
    double max_step; /* 0 = unlimited */
    long max_steps;  /* internal steps per call before giving up; 0 = default */
    /* Fixed-step solvers: the time their step grid counts from (t = origin + k h). A run
     * resumed from a snapshot passes the original run's origin so it steps on the same grid;
     * NAN: start the grid at t0. */
    double grid_origin;
    lb_linear_solver linear_solver; /* implicit solvers with a Jacobian; 0 = AUTO */
    /* Where the solver's own buffers come from (copied; must outlive the solver); NULL: the C
     * library's. SUNDIALS' objects use SUNDIALS' allocator. */
    const lb_allocator *alloc;
} lb_solver_settings;

/* What a solver's own buffers will take, predicted before it is created (the memory budget,
 * docs/limits.md). SUNDIALS' vectors and matrices are counted by their data; the few hundred
 * bytes of each object's header are not. */
typedef struct lb_solver_memory {
    size_t bytes;        /* everything, SIZE_MAX when the count does not fit a size */
    size_t matrix_bytes; /* of which the Newton iteration's matrices (0 for none) */
    const char *matrix;  /* "dense", "band", "sparse (KLU)" or NULL for none */
} lb_solver_memory;

/* alloc.c: *a, or the C library's allocator when a is NULL. */
lb_allocator lb__solver_allocator(const lb_allocator *a);
void *lb__solver_alloc(const lb_allocator *a, size_t size); /* zeroed; NULL when out of memory */
void lb__solver_free(const lb_allocator *a, void *p);
/* m->bytes += count * size, saturating at SIZE_MAX (the count of a memory op). */
void lb__solver_memory_add(lb_solver_memory *m, size_t count, size_t size);

typedef struct lb_solver_stats {
    long steps, rejected, rhs_evals, root_evals;
    long jac_evals; /* Jacobians the caller's jac assembled (not counted in rhs_evals) */
} lb_solver_stats;

typedef enum lb_step_result {
    LB_STEP_OK = 0,   /* advanced to *t_out */
    LB_STEP_ROOT = 1, /* stopped at a root at *t_out; see roots_found */
    LB_STEP_FAIL = -1 /* failure: reason in the solver's message */
} lb_step_result;

typedef struct lb_solver lb_solver;

typedef struct lb_solver_ops {
    const char *name;
    int variable_step;  /* 1 for adaptive solvers */
    int wants_jacobian; /* 1 when the solver uses lb_ode.jac if given (Newton iterations) */
    /* Create for the ODE at (t0, x0). Returns NULL with a message in msg on failure. */
    lb_solver *(*create)(const lb_ode *ode, const lb_solver_settings *set, double t0,
                         const double *x0, char *msg, size_t msg_size);
    /* Take one step (fixed-step solvers: one step of h, shortened to land on t_limit). On return
     * the new state is readable through state(). */
    lb_step_result (*step)(lb_solver *s, double t_limit, double *t_out);
    /* State at the end of the last step (borrowed, n values). */
    const double *(*state)(lb_solver *s);
    /* Dense output: x(t) for t inside the last step. Returns 0 on success. */
    int (*dense)(lb_solver *s, double t, double *x);
    /* Restart at (t, x) after a discontinuity. Returns 0 on success. */
    int (*reset)(lb_solver *s, double t, const double *x);
    /* Which roots were found by the last LB_STEP_ROOT (flags[i] = +1 rising, -1 falling, 0). */
    void (*roots_found)(lb_solver *s, int *flags);
    void (*stats)(const lb_solver *s, lb_solver_stats *out);
    /* Fixed-step solvers: the current grid origin (for snapshots); NULL for the others. */
    double (*grid_origin)(const lb_solver *s);
    /* Last failure reason (static or solver-owned text). */
    const char *(*message)(const lb_solver *s);
    void (*destroy)(lb_solver *s);
    /* The memory of a solver for n states and n_roots root functions, given the Jacobian's
     * structure it will get (NULL: none, the solver forms its own if it needs one) and the
     * linear solver of the settings (AUTO: from the structure). */
    void (*memory)(size_t n, size_t n_roots, const lb_jac_pattern *jac, lb_linear_solver linsol,
                   lb_solver_memory *out);
} lb_solver_ops;

/* Look a solver up by name (euler, heun, rk4, dopri5, bdf, bdf-dq, adams, adams-fixed); NULL
 * when unknown. */
const lb_solver_ops *lb__solver_find(const char *name);
/* Comma-separated list of solver names, for messages. */
const char *lb__solver_names(void);

/* The linear solver AUTO chooses for a Jacobian pattern, and its lower and upper bandwidths
 * (see cvode.c for the rule). */
lb_linear_solver lb__solver_pick_linear(const lb_jac_pattern *p, int *ml, int *mu);

#endif /* LIMBER_SOLVER_H */
