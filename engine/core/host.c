/*
 * Host services offered to blocks through lb_host: logging with the block's path and source
 * location, compiled scalar expressions, and counter-based normal random numbers. The services
 * themselves (host.h) are also the single-block runner's host (runner.c), so the conformance
 * suite and the block tests check a block against the compiler and the noise of a diagram.
 */
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/budget.h"
#include "engine/core/engine.h"
#include "engine/core/host.h"
#include "engine/core/run.h"
#include "limber/random.h"

static void host_log(void *data, lb_log_level level, const char *fmt, ...)
{
    const lb_hostctx *c = data;
    lb_inst *in = c->in;
    lb_system *sys = in->sys;
    /* While running, errors go to the run's record: a run never writes into the system. */
    lb_diag *diag = c->run ? lb__run_diag(c->run) : sys->diag;
    char msg[800];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (level == LB_LOG_ERROR && c->run && c->run->over_budget) {
        return; /* the block failing because its buffer may not grow: diag already says why */
    }
    if (level == LB_LOG_ERROR && diag && diag->status == LB_OK) {
        lb__inst_error(in, diag, LB_ERR_MODEL, "block '%s' (%s): %s", in->path, in->type->name,
                       msg);
        return;
    }
    lb__ctx_log(sys->ctx, level, "block '%s' (%s): %s", in->path, in->type->name, msg);
}

lb_expr_prog *lb__host_expr_compile(const lb_allocator *alloc, const char *text,
                                    const char *const *vars, const int *widths, int n_vars,
                                    lb_expr_lookup lookup, void *scope, lb_expr_budget *budget,
                                    char *msg, size_t msg_size, lb_status *status)
{
    lb_expr *e = NULL;
    lb_expr_prog *prog = NULL;
    lb_expr_error err = {0, ""};
    lb_status st = lb__expr_parse(alloc, text, &e, &err);
    if (st == LB_OK) {
        st = lb__expr_compile_scalar_budget(e, vars, widths, n_vars, lookup, scope, budget, &prog,
                                            &err);
    }
    lb__expr_free(e);
    if (status) {
        *status = st;
    }
    if (st != LB_OK) {
        snprintf(msg, msg_size, "bad expression '%s': %s at offset %d", text, err.message,
                 err.offset);
        return NULL;
    }
    return prog;
}

double lb__host_expr_eval(const lb_expr_fn *fn, double t, const double *vars)
{
    return lb__expr_prog_eval((const lb_expr_prog *)fn, t, vars);
}

static lb_expr_fn *host_expr_compile(void *data, const char *text, const char *const *vars,
                                     const int *widths, int n_vars)
{
    lb_hostctx *c = data;
    lb_inst *in = c->in;
    lb_system *sys = in->sys;
    char msg[700];
    lb_status st = LB_OK;
    lb_limits lim;
    lb_expr_prog *prog;
    /* While the diagram compiles (a block's setup), the folds count in its budget, the total
     * expr_flops_total included; in a run's init, the limit of one expression holds. */
    lb_expr_budget one, *budget = lb__budget_expr(sys->ctx);
    if (!budget) {
        lb_context_get_limits(sys->ctx, &lim);
        lb__expr_budget_one(&one, lim.expr_flops);
        budget = &one;
    }
    prog = lb__host_expr_compile(&sys->ctx->alloc, text, vars, widths, n_vars, lb__scope_lookup,
                                 in->scope, budget, msg, sizeof msg, &st);
    if (!prog) {
        if (st == LB_ERR_NOMEM && c->run) {
            c->run->nomem = 1; /* the engine's memory, not the block's expression */
        } else if (st == LB_ERR_NOMEM && sys->diag) {
            /* in a setup: the compile fails with LB_ERR_NOMEM (lb__inst_setup) */
            lb__inst_error(in, sys->diag, LB_ERR_NOMEM, "block '%s' (%s): %s", in->path,
                           in->type->name, msg);
        }
        host_log(data, LB_LOG_ERROR, "%s", msg);
        return NULL;
    }
    if (c->run) {
        /* Compiled while running (a block's init): the run owns it, not the system. */
        if (lb__run_keep_prog(c->run, prog) != LB_OK) {
            lb__expr_prog_free(prog);
            c->run->nomem = 1;
            return NULL;
        }
        return (lb_expr_fn *)prog;
    }
    if (sys->n_progs == sys->cap_progs) {
        int cap = sys->cap_progs ? 2 * sys->cap_progs : 8;
        lb_expr_prog **a = lb__realloc(sys->ctx, sys->progs, (size_t)cap * sizeof *a);
        if (!a) {
            lb__expr_prog_free(prog);
            lb__inst_error(in, sys->diag, LB_ERR_NOMEM, "%s", lb_status_str(LB_ERR_NOMEM));
            return NULL;
        }
        sys->progs = a;
        sys->cap_progs = cap;
    }
    sys->progs[sys->n_progs++] = prog;
    return (lb_expr_fn *)prog;
}

/* The stream is a hash of (seed, block path, stream, index): no state, so any sample of any
 * block can be drawn in any order, in any thread, and again after a snapshot. */
double lb__host_randn(uint64_t seed, const char *path, uint64_t stream, uint64_t index)
{
    uint64_t k = lb_random_mix(lb_random_hash(path) ^ lb_random_mix(seed) ^
                               lb_random_mix(stream ^ lb_random_mix(index)));
    return lb_random_normal(k);
}

static double host_randn(void *data, uint64_t stream, uint64_t index)
{
    lb_hostctx *c = data;
    lb_inst *in = c->in;
    uint64_t seed = c->run ? lb__run_seed(c->run) : (uint64_t)in->sys->settings.seed;
    return lb__host_randn(seed, in->path, stream, index);
}

static void *host_aux_resize(void *data, size_t bytes)
{
    lb_hostctx *c = data;
    void *p;
    if (!c->run) {
        host_log(data, LB_LOG_ERROR, "aux buffers can only be resized while running");
        return NULL;
    }
    p = lb__run_aux_resize(c->run, c->blk, bytes);
    if (!p && !c->run->over_budget) {
        c->run->nomem = 1;
    }
    return p;
}

const char *lb__host_resolve_path(const char *from, const char *name, char *buf, size_t size)
{
    const char *slash = from != NULL ? strrchr(from, '/') : NULL;
    size_t dir = name[0] == '/' || slash == NULL ? 0 : (size_t)(slash - from) + 1;
    int n = snprintf(buf, size, "%.*s%s", (int)dir, dir ? from : "", name);
    return n >= 0 && (size_t)n < size ? buf : NULL;
}

static const char *host_resolve_path(void *data, const char *name, char *buf, size_t size)
{
    const lb_hostctx *c = data;
    const lb_mblock *mb = c->in->mb;
    return lb__host_resolve_path(mb != NULL ? mb->loc.file : NULL, name, buf, size);
}

/* The context's allocator, so a block's memory is the embedding program's too (and fails
 * where it fails). A refusal while running makes the run's failure out of memory. */
static void *host_alloc(void *data, size_t size)
{
    lb_hostctx *c = data;
    void *p = lb__alloc(c->in->sys->ctx, size);
    if (!p && c->run) {
        c->run->nomem = 1;
    } else if (!p) { /* in a setup: the compile fails with LB_ERR_NOMEM (lb__inst_setup) */
        lb__inst_error(c->in, c->in->sys->diag, LB_ERR_NOMEM, "%s", lb_status_str(LB_ERR_NOMEM));
    }
    return p;
}

static void host_free(void *data, void *p)
{
    const lb_hostctx *c = data;
    lb__free(c->in->sys->ctx, p);
}

void lb__host_init(lb_host *h, lb_hostctx *c)
{
    h->struct_size = sizeof *h;
    h->data = c;
    h->log = host_log;
    h->expr_compile = host_expr_compile;
    h->expr_eval = lb__host_expr_eval;
    h->randn = host_randn;
    h->aux_resize = host_aux_resize;
    h->resolve_path = host_resolve_path;
    h->alloc = host_alloc;
    h->free = host_free;
}
