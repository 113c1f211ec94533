/*
 * The single-block runner (runner.h): one block outside any diagram, on the engine's host
 * services and with buffers laid out as the engine lays them out.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/budget.h"
#include "engine/core/engine.h"
#include "engine/core/host.h"
#include "engine/core/runner.h"

/* ---- memory: the runner's allocator (r->alloc, the C library's from lb__runner_begin) ------- */

static void *zalloc(const lb_allocator *a, size_t count, size_t size)
{
    if (size != 0 && count > SIZE_MAX / size) {
        return NULL;
    }
    return lb__alloc_with(a, count * size);
}

/* ---- the host: the engine's services, the programs and the auxiliary buffer kept here ------ */

static void host_log(void *data, lb_log_level level, const char *fmt, ...)
{
    lb_runner *r = data;
    va_list ap;
    if (level == LB_LOG_WARNING) {
        r->n_warnings++;
    }
    if (level != LB_LOG_ERROR) {
        return;
    }
    r->n_errors++;
    if (r->log[0]) {
        return;
    }
    va_start(ap, fmt);
    vsnprintf(r->log, sizeof r->log, fmt, ap);
    va_end(ap);
}

/* Outside a context the default limit of one expression's work holds (budget.c). */
static double runner_flops(void)
{
    lb_limits lim;
    lb_limits_init(&lim);
    return lim.expr_flops;
}

static lb_expr_fn *host_compile(void *data, const char *text, const char *const *vars,
                                const int *widths, int n_vars)
{
    lb_runner *r = data;
    lb_expr_prog *prog;
    lb_expr_budget one;
    char msg[700];
    if (r->host_refuses) {
        host_log(r, LB_LOG_ERROR, "the test host refuses to compile '%s'", text);
        return NULL;
    }
    if (r->n_progs == r->cap_progs) {
        int cap = r->cap_progs ? 2 * r->cap_progs : 8;
        lb_expr_prog **a = r->alloc->realloc(r->alloc->user, r->progs, (size_t)cap * sizeof *a);
        if (!a) {
            return NULL;
        }
        r->progs = a;
        r->cap_progs = cap;
    }
    /* Outside a diagram there are no other names than the variables. */
    lb__expr_budget_one(&one, runner_flops());
    prog = lb__host_expr_compile(r->alloc, text, vars, widths, n_vars, NULL, NULL, &one, msg,
                                 sizeof msg, NULL);
    if (!prog) {
        host_log(r, LB_LOG_ERROR, "%s", msg);
        return NULL;
    }
    r->progs[r->n_progs++] = prog;
    return (lb_expr_fn *)prog;
}

/* The engine's noise for a block at r->path in a run with the default seed 1. */
static double host_randn(void *data, uint64_t stream, uint64_t index)
{
    lb_runner *r = data;
    return lb__host_randn(1, r->path, stream, index);
}

/* No diagram file: relative to the current directory. */
static const char *host_resolve_path(void *data, const char *name, char *buf, size_t size)
{
    (void)data;
    return lb__host_resolve_path(NULL, name, buf, size);
}

/* The runner's allocator (the C library's), as the engine's host gives the context's. */
static void *host_alloc(void *data, size_t size)
{
    lb_runner *r = data;
    return lb__alloc_with(r->alloc, size);
}

static void host_free(void *data, void *p)
{
    lb_runner *r = data;
    lb__free_with(r->alloc, p);
}

static void *host_aux_resize(void *data, size_t bytes)
{
    lb_runner *r = data;
    unsigned char *p = r->alloc->realloc(r->alloc->user, r->aux, bytes ? bytes : 1);
    if (!p) {
        return NULL;
    }
    if (bytes > r->aux_size) {
        memset(p + r->aux_size, 0, bytes - r->aux_size);
    }
    r->aux = p;
    r->aux_size = bytes;
    r->b.aux = p;
    r->b.aux_size = bytes;
    return p;
}

lb_status lb__runner_begin(lb_runner *r, const lb_block_type *t, const char *path)
{
    int n = t && t->n_params > 0 ? t->n_params : 0;
    memset(r, 0, sizeof *r);
    r->alloc = lb__std_allocator();
    r->type = t;
    r->path = path ? path : "block";
    r->host.struct_size = sizeof r->host;
    r->host.data = r;
    r->host.log = host_log;
    r->host.expr_compile = host_compile;
    r->host.expr_eval = lb__host_expr_eval;
    r->host.randn = host_randn;
    r->host.aux_resize = host_aux_resize;
    r->host.resolve_path = host_resolve_path;
    r->host.alloc = host_alloc;
    r->host.free = host_free;
    r->params = zalloc(r->alloc, (size_t)n + 1, sizeof *r->params);
    r->vals = zalloc(r->alloc, (size_t)n + 1, sizeof *r->vals);
    if (!r->params || !r->vals) {
        return LB_ERR_NOMEM;
    }
    for (int k = 0; k < n; k++) {
        r->params[k].kind = t->params[k].kind;
    }
    r->b.struct_size = sizeof r->b;
    r->b.type = t;
    r->b.host = &r->host;
    r->b.path = r->path;
    r->b.params = r->params;
    r->b.n_params = n;
    r->b.zc_index = -1;
    return LB_OK;
}

/* ---- parameters -------------------------------------------------------------------------- */

lb_status lb__runner_param(lb_runner *r, int k, const char *text, int given, char *msg,
                           size_t msg_size)
{
    const lb_param_decl *pd = &r->type->params[k];
    lb_param *p = &r->params[k];
    lb_expr *e = NULL;
    lb_expr_error err = {0, ""};
    lb_status st;
    lb__value_free(&r->vals[k]);
    memset(p, 0, sizeof *p);
    p->kind = pd->kind;
    p->given = given;
    if (pd->kind == LB_PARAM_STRING) {
        p->str = text;
        return LB_OK;
    }
    if (!given && !text[0]) {
        return LB_OK; /* optional and not given: the empty matrix */
    }
    st = lb__expr_parse(NULL, text, &e, &err);
    if (st == LB_OK) {
        st = lb__expr_eval(e, NULL, NULL, &r->vals[k], &err);
    }
    lb__expr_free(e);
    if (st != LB_OK) {
        snprintf(msg, msg_size, "%s", err.message);
        return st;
    }
    p->rows = r->vals[k].rows;
    p->cols = r->vals[k].cols;
    p->v = r->vals[k].v;
    return LB_OK;
}

lb_status lb__runner_defaults(lb_runner *r, char *msg, size_t msg_size)
{
    for (int k = 0; r->type && k < r->type->n_params; k++) {
        const lb_param_decl *pd = &r->type->params[k];
        lb_status st;
        if (r->params[k].given || r->params[k].v || r->params[k].str) {
            continue;
        }
        if (!pd->default_value) {
            if (pd->kind == LB_PARAM_STRING) {
                r->params[k].str = "";
            }
            continue; /* required: left empty for the caller to give */
        }
        st = lb__runner_param(r, k, pd->default_value, 0, msg, msg_size);
        if (st != LB_OK) {
            return st;
        }
    }
    return LB_OK;
}

int lb__runner_param_index(const lb_runner *r, const char *name)
{
    for (int k = 0; r->type && k < r->type->n_params; k++) {
        if (strcmp(r->type->params[k].name, name) == 0) {
            return k;
        }
    }
    return -1;
}

/* ---- setup ------------------------------------------------------------------------------- */

void lb__runner_shape_free(lb_runner_shape *sh)
{
    if (sh->alloc == NULL) {
        memset(sh, 0, sizeof *sh); /* never filled */
        return;
    }
    lb__free_with(sh->alloc, sh->in_w);
    lb__free_with(sh->alloc, sh->out_w);
    lb__free_with(sh->alloc, sh->ft);
    memset(sh, 0, sizeof *sh);
}

int lb__runner_shape_equal(const lb_runner_shape *a, const lb_runner_shape *b)
{
    return a->n_in == b->n_in && a->n_out == b->n_out && a->nx == b->nx && a->nz == b->nz &&
           a->nzc == b->nzc && a->nmode == b->nmode && a->work == b->work &&
           a->st.kind == b->st.kind && a->st.period == b->st.period &&
           a->st.offset == b->st.offset && a->max_step == b->max_step &&
           memcmp(a->in_w, b->in_w, (size_t)a->n_in * sizeof(int)) == 0 &&
           memcmp(a->out_w, b->out_w, (size_t)a->n_out * sizeof(int)) == 0 &&
           memcmp(a->ft, b->ft, (size_t)a->n_in * (size_t)a->n_out) == 0;
}

static lb_status copy_shape(const lb_allocator *a, const lb_setup *s, lb_runner_shape *out)
{
    out->alloc = a;
    out->n_in = s->n_in;
    out->n_out = s->n_out;
    out->in_w = zalloc(a, (size_t)s->n_in + 1, sizeof(int));
    out->out_w = zalloc(a, (size_t)s->n_out + 1, sizeof(int));
    out->ft = zalloc(a, (size_t)s->n_in * (size_t)s->n_out + 1, 1);
    if (!out->in_w || !out->out_w || !out->ft) {
        return LB_ERR_NOMEM;
    }
    memcpy(out->in_w, s->in_width, (size_t)s->n_in * sizeof(int));
    memcpy(out->out_w, s->out_width, (size_t)s->n_out * sizeof(int));
    for (int o = 0; o < s->n_out; o++) {
        for (int i = 0; i < s->n_in; i++) {
            out->ft[o * s->n_in + i] = s->feedthrough[o * s->in_cap + i] ? 1 : 0;
        }
    }
    out->nx = s->n_cstates;
    out->nz = s->n_dstates;
    out->nzc = s->n_zc;
    out->nmode = s->n_modes;
    out->work = s->work_size;
    out->st = s->sample_time;
    out->max_step = s->max_step;
    return LB_OK;
}

/* The setup call with explicit port counts and widths (either array may be NULL: unknown). */
static lb_status call_with(lb_runner *r, int final, int n_in, int n_out, const int *in_w,
                           const int *out_w, lb_runner_shape *out)
{
    lb_setup s;
    lb_status st;
    memset(out, 0, sizeof *out);
    st =
        lb__setup_call(r->alloc, r->type, &r->host, r->params, final, n_in, n_out, in_w, out_w, &s);
    if (st == LB_ERR_USAGE) {
        return LB_ERROR; /* keeps asking for more ports */
    }
    if (st != LB_OK) {
        return st;
    }
    if (s.n_in < 0 || s.n_out < 0) {
        st = LB_ERROR;
        snprintf(r->log, sizeof r->log, "negative port counts %d, %d", s.n_in, s.n_out);
    } else {
        st = copy_shape(r->alloc, &s, out);
    }
    lb__setup_free(r->alloc, &s);
    if (st != LB_OK) {
        lb__runner_shape_free(out);
    }
    return st;
}

lb_status lb__runner_setup_call(lb_runner *r, int final, const lb_runner_shape *prev,
                                lb_runner_shape *out)
{
    const lb_block_type *t = r->type;
    int n_in = prev ? prev->n_in : (t->n_inputs == LB_PORTS_VARIADIC ? 1 : t->n_inputs);
    int n_out = prev ? prev->n_out : (t->n_outputs == LB_PORTS_VARIADIC ? 1 : t->n_outputs);
    return call_with(r, final, n_in, n_out, prev ? prev->in_w : NULL, prev ? prev->out_w : NULL,
                     out);
}

lb_status lb__runner_setup(lb_runner *r, int final, int n, const int *widths)
{
    const lb_block_type *t = r->type;
    int n_in = t->n_inputs == LB_PORTS_VARIADIC ? n : t->n_inputs;
    int n_out = t->n_outputs == LB_PORTS_VARIADIC ? 1 : t->n_outputs;
    int *w = zalloc(r->alloc, (size_t)(n_in > 0 ? n_in : 0) + 1, sizeof *w);
    lb_runner_shape sh;
    lb_status st;
    if (!w) {
        return LB_ERR_NOMEM;
    }
    for (int i = 0; i < n_in && i < n; i++) {
        w[i] = widths[i];
    }
    r->log[0] = 0;
    st = call_with(r, final, n_in, n_out, w, NULL, &sh);
    lb__free_with(r->alloc, w);
    if (st != LB_OK) {
        return st;
    }
    lb__runner_shape_free(&r->sh);
    r->sh = sh;
    return LB_OK;
}

/* ---- the instance ------------------------------------------------------------------------ */

static void free_buffers(lb_runner *r)
{
    lb__free_with(r->alloc, r->ubuf);
    lb__free_with(r->alloc, r->ybuf);
    lb__free_with(r->alloc, r->u);
    lb__free_with(r->alloc, r->y);
    lb__free_with(r->alloc, r->x);
    lb__free_with(r->alloc, r->dx);
    lb__free_with(r->alloc, r->z);
    lb__free_with(r->alloc, r->zc);
    lb__free_with(r->alloc, r->mode);
    lb__free_with(r->alloc, r->zc_dir);
    lb__free_with(r->alloc, r->work);
    lb__free_with(r->alloc, r->aux);
    r->ubuf = r->ybuf = r->x = r->dx = r->z = r->zc = NULL;
    r->u = r->y = NULL;
    r->mode = r->zc_dir = NULL;
    r->work = r->aux = NULL;
    r->aux_size = 0;
}

lb_status lb__runner_use_shape(lb_runner *r, lb_runner_shape *sh)
{
    lb__runner_shape_free(&r->sh);
    r->sh = *sh;
    memset(sh, 0, sizeof *sh);
    return lb__runner_alloc(r);
}

lb_status lb__runner_alloc(lb_runner *r)
{
    const lb_runner_shape *sh = &r->sh;
    size_t off = 0;
    lb_block *b = &r->b;
    free_buffers(r);
    r->n_u = 0;
    r->n_y = 0;
    for (int i = 0; i < sh->n_in; i++) {
        r->n_u += sh->in_w[i];
    }
    for (int o = 0; o < sh->n_out; o++) {
        r->n_y += sh->out_w[o];
    }
    r->ubuf = zalloc(r->alloc, (size_t)r->n_u + 1, sizeof(double));
    r->ybuf = zalloc(r->alloc, (size_t)r->n_y + 1, sizeof(double));
    r->u = zalloc(r->alloc, (size_t)sh->n_in + 1, sizeof *r->u);
    r->y = zalloc(r->alloc, (size_t)sh->n_out + 1, sizeof *r->y);
    r->x = zalloc(r->alloc, (size_t)sh->nx + 1, sizeof(double));
    r->dx = zalloc(r->alloc, (size_t)sh->nx + 1, sizeof(double));
    r->z = zalloc(r->alloc, (size_t)sh->nz + 1, sizeof(double));
    r->zc = zalloc(r->alloc, (size_t)sh->nzc + 1, sizeof(double));
    r->mode = zalloc(r->alloc, (size_t)sh->nmode + 1, sizeof(int));
    r->zc_dir = zalloc(r->alloc, (size_t)sh->nzc + 1, sizeof(int));
    r->work = zalloc(r->alloc, sh->work + 1, 1);
    if (!r->ubuf || !r->ybuf || !r->u || !r->y || !r->x || !r->dx || !r->z || !r->zc || !r->mode ||
        !r->zc_dir || !r->work) {
        return LB_ERR_NOMEM;
    }
    for (int i = 0; i < sh->n_in; i++) {
        r->u[i] = r->ubuf + off;
        off += (size_t)sh->in_w[i];
    }
    off = 0;
    for (int o = 0; o < sh->n_out; o++) {
        r->y[o] = r->ybuf + off;
        off += (size_t)sh->out_w[o];
    }
    memset(b, 0, sizeof *b);
    b->struct_size = sizeof *b;
    b->type = r->type;
    b->host = &r->host;
    b->path = r->path;
    b->params = r->params;
    b->n_params = r->type->n_params;
    b->n_in = sh->n_in;
    b->n_out = sh->n_out;
    b->in_width = sh->in_w;
    b->out_width = sh->out_w;
    b->u = (const double *const *)r->u;
    b->y = r->y;
    b->x = r->x;
    b->dx = r->dx;
    b->z = r->z;
    b->mode = r->mode;
    b->zc = r->zc;
    b->zc_dir = r->zc_dir;
    b->work = r->work;
    b->n_x = sh->nx;
    b->n_z = sh->nz;
    b->n_zc = sh->nzc;
    b->n_mode = sh->nmode;
    b->work_size = sh->work;
    b->zc_index = -1;
    return LB_OK;
}

void lb__runner_zero(lb_runner *r)
{
    memset(r->x, 0, (size_t)r->sh.nx * sizeof(double));
    memset(r->z, 0, (size_t)r->sh.nz * sizeof(double));
    memset(r->mode, 0, (size_t)r->sh.nmode * sizeof(int));
    memset(r->work, 0, r->sh.work);
    lb__free_with(r->alloc, r->aux);
    r->aux = NULL;
    r->aux_size = 0;
    r->b.aux = NULL;
    r->b.aux_size = 0;
}

lb_status lb__runner_init(lb_runner *r)
{
    return r->type->init ? r->type->init(&r->b) : LB_OK;
}

static void free_progs(lb_runner *r)
{
    for (int k = 0; k < r->n_progs; k++) {
        lb__expr_prog_free(r->progs[k]);
    }
    lb__free_with(r->alloc, r->progs);
    r->progs = NULL;
    r->n_progs = r->cap_progs = 0;
}

void lb__runner_release(lb_runner *r)
{
    free_buffers(r);
    free_progs(r);
}

void lb__runner_free(lb_runner *r)
{
    lb__runner_release(r);
    lb__runner_shape_free(&r->sh);
    for (int k = 0; r->vals && r->type && k < r->type->n_params; k++) {
        lb__value_free(&r->vals[k]);
    }
    lb__free_with(r->alloc, r->vals);
    lb__free_with(r->alloc, r->params);
    r->vals = NULL;
    r->params = NULL;
}
