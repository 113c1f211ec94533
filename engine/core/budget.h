/*
 * Budgets (internal): the limits of lb_limits applied in one place. A compile opens a budget on
 * its context (the parameter scopes reach the expression evaluator through the context), charges
 * blocks, expression work and parameter bytes to it as it goes, and closes it; the run's buffers
 * and the output estimate are checked against the same limits. Every refusal is LB_ERR_MODEL
 * with a message that names the limit, its value and the flag that raises it.
 */
#ifndef LIMBER_CORE_BUDGET_H
#define LIMBER_CORE_BUDGET_H

#include "engine/core/engine.h"
#include "engine/expr/expr.h"
#include "solver/solver.h"

typedef struct lb_budget {
    lb_limits lim;
    lb_expr_budget expr; /* handed to every expression evaluation of the compile */
    double expr_total;   /* work of the compile's expressions so far (expr.total points here) */
    size_t param_bytes;  /* bytes of the values they returned (expr.bytes points here) */
} lb_budget;

/* The limits of ctx with the defaults filled in. */
void lb__limits_of(const lb_context *ctx, lb_limits *out);
/* Open b on ctx for a compile (ctx->budget = b), close it again. */
void lb__budget_open(lb_context *ctx, lb_budget *b);
void lb__budget_close(lb_context *ctx);
/* What an expression evaluation in ctx obeys: NULL outside a compile. */
lb_expr_budget *lb__budget_expr(lb_context *ctx);
/* The budget of one expression outside a compile (a block compiling its expression in init,
 * the single-block runner): flops operations (<= 0 or infinite: none), no total, no memory. */
void lb__expr_budget_one(lb_expr_budget *b, double flops);
/* A limit as a number for the size computations: SIZE_MAX for none. */
size_t lb__limit_size(double limit);
/* The refusal: "NAME (VALUE)" and the flag that raises it, after what. */
lb_status lb__budget_refuse(lb_diag *diag, const lb_loc *loc, const char *path, const char *name,
                            double value, const char *what);

/* The solver named solver with its memory m for n states, on top of base bytes (the run's
 * buffers and parameters) and jac_bytes (the assembly of its Jacobian from the blocks'), against
 * the memory limit: LB_OK or the refusal. */
lb_status lb__budget_check_solver(const lb_context *ctx, const lb_loc *loc, size_t base,
                                  size_t jac_bytes, const char *solver, size_t n,
                                  const lb_solver_memory *m, lb_diag *diag);
/* The same for the loops' Newton memory of a system: the bytes of all its loops' iterations. */
size_t lb__budget_loops_bytes(const lb_system *sys);

#endif
