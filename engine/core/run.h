/*
 * The state of one run (internal), shared by the run loop (sim.c), snapshots (snapshot.c) and
 * the linearizer (linearize.c). A run owns the arenas; the system it runs is borrowed.
 */
#ifndef LIMBER_CORE_RUN_H
#define LIMBER_CORE_RUN_H

#include "engine/core/engine.h"
#include "engine/core/plan.h"
#include "solver/newton.h"
#include "solver/solver.h"

/* One callback on the hot path: the function and the view it gets, nothing else to chase. */
typedef struct call {
    lb_block_fn fn;
    lb_block *v;
    int blk;
    int rate; /* LB_RATE_CONT or the discrete rate whose hits the call waits for */
    /* A batch: n_batch consecutive fused calls of one type made by one call of fn_n. */
    lb_status (*fn_n)(lb_block *const *b, int n, double t);
    lb_block **batch;
    int n_batch;
    int loop1;  /* an algebraic loop to solve: its index + 1 (0: a block call) */
    int inject; /* after the call, add the run's injection to the block's output */
} call;

typedef struct lb_run {
    const lb_system *sys;
    lb_diag *diag;
    double *sig, *x, *dx, *z, *zc;
    int *zcdir;     /* per surface: direction of a located crossing at this major step */
    int *mode_prev; /* the modes before this major step's events */
    int *roots;     /* the solver's root flags (n_zc) */
    int *mode;
    unsigned char *work;
    void *arena; /* the one allocation every array of the run is carved from */
    lb_block *views;
    lb_block **batch_views; /* storage behind the batches of cont */
    lb_host *hosts;         /* run-time services, one per block (data = hctx[b]) */
    lb_hostctx *hctx;
    const double **uptr;
    double **yptr;
    call *cont; /* output calls of continuous blocks, in sorted order */
    int n_cont;
    call *deriv; /* derivative calls not fused into an output call */
    int n_deriv;
    call *deriv_all; /* derivative calls of every block with continuous states */
    int n_deriv_all;
    call *major; /* output calls at major steps: continuous and discrete blocks, sorted */
    int n_major;
    call *upd; /* update calls at major steps */
    int n_upd;
    call *zcs; /* zero_crossings calls, for root finding */
    int n_zcs;
    int n_event; /* blocks with an event callback */
    int *late;   /* blocks whose event must wait for inputs computed later in the order */
    int n_late;
    int check_dx; /* variable-step solvers: a non-finite derivative discards the step */
    /* The first non-finite derivative since the last accepted step (bad_blk -1: none): what a
     * variable-step solver's failure is blamed on. */
    int bad_blk, bad_state;
    double bad_t, bad_value;
    uint64_t seed; /* of the noise sources in this run */
    int nomem;     /* a host service ran out of memory: a block's failure is LB_ERR_NOMEM */
    /* The memory limit (SIZE_MAX: none) and what the run holds against it: the system's
     * mem_bytes, the solver's memory and the blocks' aux buffers as they grow. over_budget: a
     * buffer's growth was refused (the run stops with LB_ERR_MODEL, the message in diag). */
    size_t mem_limit, mem_used;
    int over_budget;
    int inject_blk; /* the block whose output gets inject_value added, -1 for none */
    int inject_port;
    double inject_value;
    int event_x_changed;       /* an event at this major step moved continuous states */
    unsigned char *event_here; /* per major entry: call the block's event first */
    int roots_on;
    lb_newton **newton; /* per loop */
    double *loop_z;     /* per loop: the last solution (warm start), at loop_zoff[k] */
    int *loop_zoff;
    double *loop_guess;  /* per loop: the guess the loop's own blocks read, at loop_zoff[k] */
    const double *stops; /* snapshot instants still to come, from stop_k */
    int n_stops, stop_k;
    const lb_sim_options *opts;
    const struct lb_solver_ops *sops; /* the solver while one runs, for snapshots */
    struct lb_solver *solver;
    double grid_origin; /* before the solver exists: the grid it will start on */
    char loop_msg[1024];
    int loop_fail_blk;
    lb_sim_stats *stats;
    /* The signal arena holds the outputs at (valid_t, x) of the last major step, so the next
     * right-hand side at that point need not compute them again. */
    int valid;
    double valid_t;
    int x_reset;        /* an update at this major step reset continuous states */
    int evaluated;      /* the outputs were computed at this major step */
    long *rate_k;       /* per rate: index of the next hit */
    unsigned char *hit; /* per rate: hit at the current major step */
    double *row;
    int row_width;
    int initialized; /* blocks [0, initialized) have had init called */
    double t_fail;
    lb_expr_prog **progs; /* expression programs compiled by blocks while this run goes */
    int n_progs, cap_progs;
    /* Discontinuities (discont.c). */
    double t_major; /* the last major step: where the step being taken started */
    int n_tev;      /* blocks with time events: their index, next_event, and next event */
    int *tev_blk;
    double (**tev_fn)(const lb_block *, double);
    double *tev_next;
    lb_block_fn *sel;         /* per block: its mode function, or NULL */
    unsigned char *sel_trial; /* per block: apply it at trial points too (continuous output) */
    int n_sel, n_sel_trial;
    int live; /* evaluate mode functions at every trial point (crossings not located) */
    int *mode_save;
    int n_hist; /* delay lines: their index and record function */
    int *hist_blk;
    lb_status (**hist_fn)(lb_block *, int);
    /* The compiled schedule of right-hand-side evaluations (schedule.c); NULL: walk cont and
     * deriv instead (the schedule is an optimization, dropped when out of memory). */
    struct lb_schedule *sched;
    struct lb_jac *jac; /* df/dx assembly for the implicit solvers (jacobian.c), or NULL */
} run;

/* calls.c: build the run's call lists. */
void lb__run_build_calls(run *r);
/* loops.c: inside loops, point tear inputs at the guesses, and seed the LoopGuess tears (call
 * on zeroed arenas, before a snapshot restore). */
void lb__run_redirect_tears(run *r);
/* schedule.c: build the schedule from the call lists (cont before batching; ext[k] the fused
 * call of cont[k] or NULL), run it, free it. minor: every continuous output at t (and the
 * derivatives it fuses); rhs: the outputs and every derivative at t and r->x, or with reuse
 * (the outputs are already those at t and r->x) the derivatives only. Both return 0, 1 (retry
 * smaller) or -1 like the solver's callbacks. */
void lb__schedule_build(run *r, const lb_ext_output_derivatives *const *ext);
int lb__schedule_minor(run *r, double t);
int lb__schedule_rhs(run *r, double t, int reuse);
void lb__schedule_free(run *r);
/* loops.c: solve loop k at t: 0, or 1 (retry a smaller step) / -1 with r->loop_msg set. */
int lb__run_solve_loop(run *r, int k, double t);
/* sim.c: add the run's injection to its block's output. */
void lb__run_add_injection(run *r);
/* sim.c: the fixed-step grid origin now (NAN for variable-step solvers). */
double lb__run_grid_origin(const run *r);
/* snapshot.c */
double lb__snapshot_grid_origin(const lb_snapshot *s);
lb_snapshot *lb__snapshot_take(const run *r, double t);
/* Put a snapshot into a run whose arenas are allocated; checks it belongs to the system. */
lb_status lb__snapshot_restore(run *r, const lb_snapshot *s, lb_diag *diag);

/* The run's arena: slices carved one after another, aligned; with base NULL only counted. */
typedef struct lb_carve {
    unsigned char *base;
    size_t used;
    int overflow;
} lb_carve;
/* A slice of count + 1 elements of size bytes at the given alignment (a power of two). */
void *lb__carve(lb_carve *c, size_t count, size_t size, size_t align);

/* discont.c: time events, mode functions and one-sided records of delay lines. Their arrays
 * are carved from the run's arena (layout), then filled (lists). */
void lb__run_discont_layout(run *r, lb_carve *c);
void lb__run_discont_lists(run *r);
/* Every view's t_major becomes t (at a major step, init, a restored instant). */
void lb__run_set_t_major(run *r, double t);
/* Ask every time-event block for its next event after t; the earliest of them; whether one of
 * them falls at t (to rounding). */
void lb__run_time_events(run *r, double t);
double lb__run_next_event(const run *r);
int lb__run_event_at(const run *r, double t);
/* Minor-step outputs with the mode functions applied on scratch modes (the committed modes are
 * left as they were); at an output row: that when any block has a mode function. */
int lb__run_eval_live(run *r, double t);
/* The outputs of the call list at t, mode functions as sel says (0 none, 1 trial, 2 row). */
int lb__run_walk_cont(run *r, double t, int sel);
int lb__run_eval_row(run *r, double t);
/* Evaluate at t and hand the inputs of every delay line to its record(side). 0 or -1. */
int lb__run_record_side(run *r, double t, int side);

/* sim.c: report a failed callback and map the status for the solver (1 retry, -1 give up). */
int lb__run_call_failed(run *r, int b, lb_status st, const char *what, double t);
int lb__run_batch_failed(run *r, const call *c, lb_status st, double t);
/* jacobian.c: df/dx from the blocks' partials. attach builds the structure for the run and points
 * ode->jac / ode->jac_pattern at it (nothing when there are no states); lb__run_jacobian is the
 * lb_jac_fn (user: the run); free is safe when nothing was attached. */
lb_status lb__run_jacobian_attach(run *r, lb_ode *ode);
int lb__run_jacobian(void *user, double t, const double *x, double *vals);
void lb__run_jacobian_free(run *r);
/* The bytes the attached Jacobian's assembly holds (0 when none is attached). */
size_t lb__run_jacobian_bytes(const run *r);

/* sim.c: the pieces of a run the other files use. */
lb_status lb__run_alloc(run *r);
void lb__run_views(run *r);
void lb__run_free(run *r);
lb_status lb__run_init_blocks(run *r, double t0, int restoring);
void lb__run_terminate(run *r);
int lb__run_eval_minor(run *r, double t);
/* Outputs (with events) at a major step at t, as the run loop computes them, without updates. */
int lb__run_eval_major(run *r, double t);

#endif
