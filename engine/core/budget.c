/*
 * Budgets: the limits of lb_limits, their defaults, their names on the command line, and the
 * checks that are not made where the work happens (the output estimate). See budget.h and
 * docs/limits.md, whose table these defaults must match.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/budget.h"
#include "engine/core/plan.h"
#include "engine/core/run.h"
#include "engine/core/size.h"
#include "solver/newton.h"

/* The defaults: far above every diagram of the tree and its tests, far below what takes a
 * machine down. A 16-file include chain (each file including the next twice) instantiates
 * 65,536 blocks; ones(2048)*ones(2048) is 8.6e9 operations; 200 zeros(2048) are 6.7 GB. */
#define DEFAULT_BLOCKS 50000.0
#define DEFAULT_EXPR_FLOPS 1e8
#define DEFAULT_EXPR_FLOPS_TOTAL 1e9
#define DEFAULT_MEMORY 1073741824.0 /* 1 GiB */
#define DEFAULT_OUTPUT_BYTES 1e11

typedef struct limit_name {
    const char *name;
    size_t offset;
} limit_name;

static const limit_name names[] = {
    {"blocks", offsetof(lb_limits, blocks)},
    {"expr_flops", offsetof(lb_limits, expr_flops)},
    {"expr_flops_total", offsetof(lb_limits, expr_flops_total)},
    {"memory", offsetof(lb_limits, memory)},
    {"output_bytes", offsetof(lb_limits, output_bytes)},
};

void lb_limits_init(lb_limits *l)
{
    memset(l, 0, sizeof *l);
    l->struct_size = sizeof *l;
    l->blocks = DEFAULT_BLOCKS;
    l->expr_flops = DEFAULT_EXPR_FLOPS;
    l->expr_flops_total = DEFAULT_EXPR_FLOPS_TOTAL;
    l->memory = DEFAULT_MEMORY;
    l->output_bytes = DEFAULT_OUTPUT_BYTES;
}

lb_status lb_limits_parse(lb_limits *l, const char *assignment, lb_diag *diag)
{
    const char *eq = strchr(assignment, '=');
    size_t len = eq ? (size_t)(eq - assignment) : strlen(assignment);
    char *end = NULL;
    double v;
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++) {
        if (strlen(names[k].name) != len || strncmp(assignment, names[k].name, len) != 0) {
            continue;
        }
        if (!eq) {
            break;
        }
        if (strcmp(eq + 1, "none") == 0) {
            v = INFINITY;
        } else {
            v = strtod(eq + 1, &end);
            if (end == eq + 1 || *end != '\0' || !(v > 0)) {
                lb__diag_at(diag, LB_ERR_USAGE, NULL, "",
                            "--limit %s needs a positive number or 'none', got '%s'", names[k].name,
                            eq + 1);
                return LB_ERR_USAGE;
            }
        }
        *(double *)((char *)l + names[k].offset) = v;
        return LB_OK;
    }
    lb__diag_at(diag, LB_ERR_USAGE, NULL, "",
                "--limit '%s' is not NAME=VALUE with NAME one of blocks, expr_flops, "
                "expr_flops_total, memory, output_bytes",
                assignment);
    return LB_ERR_USAGE;
}

void lb__limits_of(const lb_context *ctx, lb_limits *out)
{
    lb_limits_init(out);
    if (ctx->limits.struct_size > 0) {
        /* A caller built against a shorter struct keeps the defaults of what it lacks. */
        size_t n = ctx->limits.struct_size < sizeof *out ? ctx->limits.struct_size : sizeof *out;
        memcpy((char *)out + sizeof out->struct_size,
               (const char *)&ctx->limits + sizeof out->struct_size, n - sizeof out->struct_size);
        out->struct_size = sizeof *out;
    }
}

void lb_context_set_limits(lb_context *ctx, const lb_limits *l)
{
    lb_limits_init(&ctx->limits);
    if (l && l->struct_size > sizeof l->struct_size) {
        size_t n = l->struct_size < sizeof *l ? l->struct_size : sizeof *l;
        memcpy((char *)&ctx->limits + sizeof l->struct_size,
               (const char *)l + sizeof l->struct_size, n - sizeof l->struct_size);
    }
}

void lb_context_get_limits(const lb_context *ctx, lb_limits *out)
{
    lb__limits_of(ctx, out);
}

size_t lb__limit_size(double limit)
{
    if (!(limit > 0) || !(limit < 18446744073709551616.0) || limit >= (double)SIZE_MAX) {
        return SIZE_MAX;
    }
    return (size_t)limit;
}

void lb__budget_open(lb_context *ctx, lb_budget *b)
{
    memset(b, 0, sizeof *b);
    lb__limits_of(ctx, &b->lim);
    b->expr.flops = isfinite(b->lim.expr_flops) ? b->lim.expr_flops : 0;
    b->expr.flops_total = isfinite(b->lim.expr_flops_total) ? b->lim.expr_flops_total : 0;
    b->expr.total = &b->expr_total;
    b->expr.bytes_limit = lb__limit_size(b->lim.memory);
    b->expr.bytes = &b->param_bytes;
    ctx->budget = b;
}

void lb__budget_close(lb_context *ctx)
{
    ctx->budget = NULL;
}

void lb__expr_budget_one(lb_expr_budget *b, double flops)
{
    memset(b, 0, sizeof *b);
    b->flops = isfinite(flops) ? flops : 0;
    b->bytes_limit = SIZE_MAX;
}

lb_expr_budget *lb__budget_expr(lb_context *ctx)
{
    return ctx && ctx->budget ? &ctx->budget->expr : NULL;
}

lb_status lb__budget_refuse(lb_diag *diag, const lb_loc *loc, const char *path, const char *name,
                            double value, const char *what)
{
    lb__diag_at(diag, LB_ERR_MODEL, loc, path,
                "%s: that exceeds the limit %s = %.4g (raise it with --limit %s=N)", what, name,
                value, name);
    return LB_ERR_MODEL;
}

/* ---- the solvers' memory ------------------------------------------------------------------ */

size_t lb__budget_loops_bytes(const lb_system *sys)
{
    size_t bytes = 0;
    for (int k = 0; k < sys->n_loops; k++) {
        if (lb__size_add(bytes, lb__newton_bytes((size_t)sys->loops[k].width), &bytes) != 0) {
            return SIZE_MAX;
        }
    }
    return bytes;
}

lb_status lb__budget_check_solver(const lb_context *ctx, const lb_loc *loc, size_t base,
                                  size_t jac_bytes, const char *solver, size_t n,
                                  const lb_solver_memory *m, lb_diag *diag)
{
    lb_limits lim;
    size_t total = 0, limit;
    char what[480], part[160] = "", jac[96] = "";
    lb__limits_of(ctx, &lim);
    limit = lb__limit_size(lim.memory);
    if (lb__size_add(base, m->bytes, &total) == 0 && lb__size_add(total, jac_bytes, &total) == 0 &&
        total <= limit) {
        return LB_OK;
    }
    if (jac_bytes > 0) {
        snprintf(jac, sizeof jac, " and %.4g bytes assembling its Jacobian", (double)jac_bytes);
    }
    if (m->matrix && m->matrix_bytes > 0) {
        snprintf(part, sizeof part, ", %s%.4g of them for its %s Newton matrices",
                 m->matrix_bytes == SIZE_MAX ? "more than " : "", (double)m->matrix_bytes,
                 m->matrix);
    }
    snprintf(what, sizeof what,
             "the solver %s would need %s%.4g bytes for %.4g states%s, on top of %.4g bytes of "
             "buffers and parameters%s",
             solver, m->bytes == SIZE_MAX ? "more than " : "", (double)m->bytes, (double)n, part,
             (double)base, jac);
    return lb__budget_refuse(diag, loc, "", "memory", lim.memory, what);
}

/* ---- the output estimate ------------------------------------------------------------------- */

/* The solver of the run these options make, with its Jacobian's structure worked out as the run
 * would (on a run that is never started), as the run checks it before creating the solver. */
static lb_status check_solver(const lb_system *sys, const plan *p, lb_diag *diag)
{
    run r;
    lb_ode ode;
    lb_solver_memory m;
    lb_status st = LB_OK;
    lb_loc at = lb__run_loc(sys);
    if (!p->ops->memory) {
        return LB_OK;
    }
    memset(&r, 0, sizeof r);
    memset(&ode, 0, sizeof ode);
    r.sys = sys;
    if (p->ops->wants_jacobian && lb__run_jacobian_attach(&r, &ode) != LB_OK) {
        lb__run_jacobian_free(&r);
        return LB_OK; /* out of memory here: the run reports it */
    }
    if (p->zero_crossings && p->ops->variable_step) {
        ode.n_roots = (int)sys->n_zc;
    }
    p->ops->memory(sys->n_x, (size_t)ode.n_roots, ode.jac_pattern, p->set.linear_solver, &m);
    st = lb__budget_check_solver(sys->ctx, &at, sys->mem_bytes, lb__run_jacobian_bytes(&r),
                                 p->ops->name, sys->n_x, &m, diag);
    lb__run_jacobian_free(&r);
    return st;
}

lb_status lb_system_check_output(const lb_system *sys, const lb_sim_options *opts,
                                 double bytes_per_value, lb_diag *diag)
{
    lb_limits lim;
    plan p;
    lb_status st;
    double rows, bytes;
    char what[256];
    memset(&p, 0, sizeof p);
    st = lb__make_plan(sys, opts, &p, diag);
    lb__free(sys->ctx, p.stops);
    if (st != LB_OK) {
        return st;
    }
    st = check_solver(sys, &p, diag);
    lb__limits_of(sys->ctx, &lim);
    if (st != LB_OK || !(lim.output_bytes > 0) || !isfinite(lim.output_bytes)) {
        return st;
    }
    /* A row at every output instant and at the stop time (events add a few more). */
    rows = floor((p.stop - p.t_begin) / p.dt_out) + 2;
    bytes = rows * ((double)lb_system_logged_width(sys) + 1) * bytes_per_value;
    if (bytes > lim.output_bytes) {
        lb_loc at = lb__run_loc(sys);
        snprintf(what, sizeof what,
                 "the output would take about %.3g bytes (%.4g rows of %d values at up to %g "
                 "bytes each)",
                 bytes, rows, lb_system_logged_width(sys) + 1, bytes_per_value);
        return lb__budget_refuse(diag, &at, "", "output_bytes", lim.output_bytes, what);
    }
    return LB_OK;
}
