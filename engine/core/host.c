/*
 * Host services offered to blocks through lb_host: logging with the block's path and source
 * location, compiled scalar expressions, and counter-based normal random numbers.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/engine.h"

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
    if (level == LB_LOG_ERROR && diag && diag->status == LB_OK) {
        lb__inst_error(in, diag, LB_ERR_MODEL, "block '%s' (%s): %s", in->path, in->type->name,
                       msg);
        return;
    }
    lb__ctx_log(sys->ctx, level, "block '%s' (%s): %s", in->path, in->type->name, msg);
}

static lb_expr_fn *host_expr_compile(void *data, const char *text, const char *const *vars,
                                     const int *widths, int n_vars)
{
    lb_hostctx *c = data;
    lb_inst *in = c->in;
    lb_system *sys = in->sys;
    lb_expr *e = NULL;
    lb_expr_prog *prog = NULL;
    lb_expr_error err = {0, ""};
    lb_status st = lb__expr_parse(text, &e, &err);
    if (st == LB_OK) {
        st = lb__expr_compile_scalar(e, vars, widths, n_vars, lb__scope_lookup, in->scope, &prog,
                                     &err);
    }
    lb__expr_free(e);
    if (st != LB_OK) {
        host_log(data, LB_LOG_ERROR, "bad expression '%s': %s at offset %d", text, err.message,
                 err.offset);
        return NULL;
    }
    if (c->run) {
        /* Compiled while running (a block's init): the run owns it, not the system. */
        if (lb__run_keep_prog(c->run, prog) != LB_OK) {
            lb__expr_prog_free(prog);
            return NULL;
        }
        return (lb_expr_fn *)prog;
    }
    if (sys->n_progs == sys->cap_progs) {
        int cap = sys->cap_progs ? 2 * sys->cap_progs : 8;
        lb_expr_prog **a = lb__realloc(sys->ctx, sys->progs, (size_t)cap * sizeof *a);
        if (!a) {
            lb__expr_prog_free(prog);
            return NULL;
        }
        sys->progs = a;
        sys->cap_progs = cap;
    }
    sys->progs[sys->n_progs++] = prog;
    return (lb_expr_fn *)prog;
}

static double host_expr_eval(const lb_expr_fn *fn, double t, const double *vars)
{
    return lb__expr_prog_eval((const lb_expr_prog *)fn, t, vars);
}

/* splitmix64: a good 64-bit mixer; the stream is a hash of (seed, block, stream, index). */
static uint64_t mix64(uint64_t z)
{
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static uint64_t path_hash(const char *s)
{
    uint64_t h = 1469598103934665603ULL; /* FNV-1a */
    for (; *s; s++) {
        h = (h ^ (unsigned char)*s) * 1099511628211ULL;
    }
    return h;
}

static double host_randn(void *data, uint64_t stream, uint64_t index)
{
    lb_hostctx *c = data;
    lb_inst *in = c->in;
    uint64_t seed = c->run ? lb__run_seed(c->run) : (uint64_t)in->sys->settings.seed;
    uint64_t k = mix64(path_hash(in->path) ^ mix64(seed) ^ mix64(stream ^ mix64(index)));
    uint64_t a = mix64(k), b = mix64(k ^ 0x5851f42d4c957f2dULL);
    /* Box-Muller from two uniforms in (0, 1]. */
    double u1 = ((double)(a >> 11) + 1.0) * 0x1.0p-53;
    double u2 = (double)(b >> 11) * 0x1.0p-53;
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

static void *host_aux_resize(void *data, size_t bytes)
{
    lb_hostctx *c = data;
    if (!c->run) {
        host_log(data, LB_LOG_ERROR, "aux buffers can only be resized while running");
        return NULL;
    }
    return lb__run_aux_resize(c->run, c->blk, bytes);
}

void lb__host_init(lb_host *h, lb_hostctx *c)
{
    h->struct_size = sizeof *h;
    h->data = c;
    h->log = host_log;
    h->expr_compile = host_expr_compile;
    h->expr_eval = host_expr_eval;
    h->randn = host_randn;
    h->aux_resize = host_aux_resize;
}
