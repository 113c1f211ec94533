/*
 * The linearizer (see limber/linearize.h).
 *
 * Block by block, then assembled. With s the outputs of the active blocks (continuous blocks
 * of the subgraph), x their linear states and u the input points, each block gives
 *     x_b' = A_b x_b + B_b v_b,   y_b = C_b x_b + D_b v_b,
 * and its inputs are v = P s + R u (P: connections from active blocks that are not opened;
 * R: the input points). So (I - D P) s = C x + D R u, and with S = (I - D P)^-1 [C, D R]
 *     A = Abd + Bbd P Sx,  B = Bbd (P Su + R),  C = E Sx,  D = E Su + F,
 * where E selects the measured signals and F adds an input point measured at its own, not
 * opened, signal. One dense LU solve per instant; algebraic loops need nothing special.
 */
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/run.h"
#include "limber/extensions.h"
#include "limber/linearize.h"

void lb_lin_options_init(lb_lin_options *o)
{
    memset(o, 0, sizeof *o);
    o->struct_size = sizeof *o;
    o->rel_step = 1e-5;
    o->pade_order = 2;
}

/* A signal point: the producer and port, its width, and where its elements go. */
typedef struct point {
    lb_src src;
    int width;
    int pos; /* first index among the inputs (or outputs) */
    const char *name;
} point;

/* The linearization of one active block. */
typedef struct blin {
    int blk;
    int n, m, p;          /* states of its linear model, packed input and output widths */
    int xpos, upos, spos; /* offsets in x, in the packed block inputs v, in s */
    double *A, *B, *C, *D;
    const char *method;
    int pade; /* its states are a Pade model's */
} blin;

typedef struct lin {
    const lb_system *sys;
    const lb_lin_options *o;
    lb_diag *diag;
    unsigned char *in_set; /* block in the subgraph */
    point *ins, *outs;
    int n_ins, n_outs, U, Y;
    lb_src *opened;
    int n_open;
} lin;

/* "block.u" naming an input port of a block: the signal that drives it. */
static int find_driver(const lb_system *sys, const char *name, lb_src *out)
{
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        size_t len = strlen(in->path);
        int k;
        if (strncmp(in->path, name, len) != 0 || name[len] != '.') {
            continue;
        }
        k = lb__port_find(in, 1, name + len + 1);
        if (k >= 0 && in->in_src[k].blk >= 0) {
            *out = in->in_src[k];
            return 0;
        }
    }
    return -1;
}

static lb_status find_point(lin *L, const char *name, point *p, const char *what)
{
    const lb_system *sys = L->sys;
    /* An input or output point may be named by the input port it feeds (--input plant.u);
     * an opening may not: it breaks a signal for all its consumers, not one connection. */
    int by_port = strcmp(what, "opening") != 0;
    if (lb__find_signal(sys, name, &p->src) != 0 &&
        (!by_port || find_driver(sys, name, &p->src) != 0)) {
        lb__diag_at(L->diag, LB_ERR_USAGE, NULL, "", "%s '%s' names no signal of the diagram", what,
                    name);
        return LB_ERR_USAGE;
    }
    p->width = sys->insts[p->src.blk].out_width[p->src.port];
    p->name = name;
    return LB_OK;
}

static int same_src(lb_src a, lb_src b)
{
    return a.blk == b.blk && a.port == b.port;
}

static int is_open(const lin *L, lb_src s)
{
    for (int k = 0; k < L->n_open; k++) {
        if (same_src(L->opened[k], s)) {
            return 1;
        }
    }
    return 0;
}

static lb_status choose_blocks(lin *L)
{
    lb_context *ctx = L->sys->ctx;
    const lb_system *sys = L->sys;
    const lb_lin_options *o = L->o;
    L->in_set = lb__alloc(ctx, (size_t)sys->n_insts + 1);
    if (!L->in_set) {
        return LB_ERR_NOMEM;
    }
    for (int b = 0; b < sys->n_insts; b++) {
        const char *path = sys->insts[b].path;
        size_t len = o->subsystem ? strlen(o->subsystem) : 0;
        L->in_set[b] = !o->blocks && !o->subsystem;
        if (o->subsystem && strncmp(path, o->subsystem, len) == 0 && path[len] == '.') {
            L->in_set[b] = 1;
        }
    }
    if (o->subsystem) {
        int any = 0;
        for (int b = 0; b < sys->n_insts; b++) {
            any |= L->in_set[b];
        }
        if (!any) {
            lb__diag_at(L->diag, LB_ERR_USAGE, NULL, "", "no blocks under subsystem '%s'",
                        o->subsystem);
            return LB_ERR_USAGE;
        }
    }
    for (int k = 0; o->blocks && k < o->n_blocks; k++) {
        int found = 0;
        for (int b = 0; b < sys->n_insts; b++) {
            if (strcmp(sys->insts[b].path, o->blocks[k]) == 0) {
                L->in_set[b] = 1;
                found = 1;
            }
        }
        if (!found) {
            lb__diag_at(L->diag, LB_ERR_USAGE, NULL, "", "no block '%s' in the diagram",
                        o->blocks[k]);
            return LB_ERR_USAGE;
        }
    }
    return LB_OK;
}

static lb_status choose_points(lin *L)
{
    lb_context *ctx = L->sys->ctx;
    const lb_lin_options *o = L->o;
    lb_status st = LB_OK;
    L->ins = lb__alloc(ctx, ((size_t)o->n_inputs + 1) * sizeof *L->ins);
    L->outs = lb__alloc(ctx, ((size_t)o->n_outputs + 1) * sizeof *L->outs);
    L->opened = lb__alloc(ctx, ((size_t)o->n_open + 1) * sizeof *L->opened);
    if (!L->ins || !L->outs || !L->opened) {
        return LB_ERR_NOMEM;
    }
    for (int k = 0; st == LB_OK && k < o->n_inputs; k++) {
        st = find_point(L, o->inputs[k], &L->ins[k], "input");
        L->ins[k].pos = L->U;
        L->U += L->ins[k].width;
    }
    L->n_ins = o->n_inputs;
    for (int k = 0; st == LB_OK && k < o->n_outputs; k++) {
        st = find_point(L, o->outputs[k], &L->outs[k], "output");
        L->outs[k].pos = L->Y;
        L->Y += L->outs[k].width;
    }
    L->n_outs = o->n_outputs;
    for (int k = 0; st == LB_OK && k < o->n_open; k++) {
        point p;
        st = find_point(L, o->open[k], &p, "opening");
        L->opened[k] = p.src;
    }
    L->n_open = o->n_open;
    return st;
}

/* ---- one block's linear model ------------------------------------------------------------ */

static void blin_free(lb_context *ctx, blin *b)
{
    lb__free(ctx, b->A);
    lb__free(ctx, b->B);
    lb__free(ctx, b->C);
    lb__free(ctx, b->D);
}

/* Evaluate the block alone at (x, v) on a copy of its view: y and dx. */
static lb_status eval_block(lb_block *view, const double *x, const double *v, double *y, double *dx,
                            const double **uptr, double **yptr, double *xs)
{
    lb_block vb = *view;
    int upos = 0, ypos = 0;
    lb_status st = LB_OK;
    for (int i = 0; i < vb.n_in; i++) {
        uptr[i] = v + upos;
        upos += vb.in_width[i];
    }
    for (int o = 0; o < vb.n_out; o++) {
        yptr[o] = y + ypos;
        ypos += vb.out_width[o];
    }
    memcpy(xs, x, (size_t)vb.n_x * sizeof *x);
    vb.u = uptr;
    vb.y = yptr;
    vb.x = xs;
    vb.dx = dx;
    if (vb.type->output) {
        st = vb.type->output(&vb);
    }
    if (st == LB_OK && vb.n_x > 0) {
        st = vb.type->derivatives(&vb);
    }
    return st;
}

/* Central differences of (dx, y) with respect to x and the packed inputs. */
static lb_status numeric(lin *L, lb_block *view, blin *bl, const double *x0, const double *v0)
{
    lb_context *ctx = L->sys->ctx;
    int n = bl->n, m = bl->m, p = bl->p;
    size_t big = (size_t)(n + m + p + 4);
    double *x = lb__alloc(ctx, big * sizeof *x), *v = lb__alloc(ctx, big * sizeof *v);
    double *y1 = lb__alloc(ctx, big * sizeof *y1), *y2 = lb__alloc(ctx, big * sizeof *y2);
    double *d1 = lb__alloc(ctx, big * sizeof *d1), *d2 = lb__alloc(ctx, big * sizeof *d2);
    double *xs = lb__alloc(ctx, big * sizeof *xs);
    const double **uptr = lb__alloc(ctx, (size_t)(view->n_in + 1) * sizeof *uptr);
    double **yptr = lb__alloc(ctx, (size_t)(view->n_out + 1) * sizeof *yptr);
    lb_status st = LB_OK;
    if (!x || !v || !y1 || !y2 || !d1 || !d2 || !xs || !uptr || !yptr) {
        st = LB_ERR_NOMEM;
        goto done;
    }
    memcpy(x, x0, (size_t)n * sizeof *x);
    memcpy(v, v0, (size_t)m * sizeof *v);
    for (int j = 0; st == LB_OK && j < n + m; j++) {
        double *var = j < n ? &x[j] : &v[j - n];
        double keep = *var, h = L->o->rel_step * fmax(fabs(keep), 1.0);
        *var = keep + h;
        st = eval_block(view, x, v, y1, d1, uptr, yptr, xs);
        *var = keep - h;
        if (st == LB_OK) {
            st = eval_block(view, x, v, y2, d2, uptr, yptr, xs);
        }
        *var = keep;
        for (int i = 0; st == LB_OK && i < n; i++) {
            double g = (d1[i] - d2[i]) / (2 * h);
            if (j < n) {
                bl->A[i * n + j] = g;
            } else {
                bl->B[i * m + (j - n)] = g;
            }
        }
        for (int i = 0; st == LB_OK && i < p; i++) {
            double g = (y1[i] - y2[i]) / (2 * h);
            if (j < n) {
                bl->C[i * n + j] = g;
            } else {
                bl->D[i * m + (j - n)] = g;
            }
        }
    }
    if (st != LB_OK) {
        lb__diag_at(L->diag, LB_ERR_SOLVER, NULL, view->path,
                    "block '%s' failed while being perturbed for the linearization", view->path);
    }
done:
    lb__free(ctx, x);
    lb__free(ctx, v);
    lb__free(ctx, y1);
    lb__free(ctx, y2);
    lb__free(ctx, d1);
    lb__free(ctx, d2);
    lb__free(ctx, xs);
    lb__free(ctx, uptr);
    lb__free(ctx, yptr);
    return st;
}

/* The linear model of block b at the operating point held by the run. */
static lb_status block_model(lin *L, run *r, int b, blin *bl)
{
    lb_context *ctx = L->sys->ctx;
    lb_block *view = &r->views[b];
    const lb_block_type *t = view->type;
    const lb_ext_linear_model *lm = t->extension ? t->extension(LB_EXT_LINEAR_MODEL) : NULL;
    const lb_ext_jacobian *jac = t->extension ? t->extension(LB_EXT_JACOBIAN) : NULL;
    double *v0;
    lb_status st = LB_OK;
    bl->blk = b;
    bl->m = 0;
    bl->p = 0;
    for (int i = 0; i < view->n_in; i++) {
        bl->m += view->in_width[i];
    }
    for (int o = 0; o < view->n_out; o++) {
        bl->p += view->out_width[o];
    }
    if (lm && lm->struct_size >= sizeof *lm && lm->order && lm->model) {
        bl->n = lm->order(view, L->o->pade_order);
        bl->pade = 1;
    } else {
        bl->n = view->n_x;
    }
    bl->A = lb__alloc(ctx, ((size_t)(bl->n * bl->n) + 1) * sizeof(double));
    bl->B = lb__alloc(ctx, ((size_t)(bl->n * bl->m) + 1) * sizeof(double));
    bl->C = lb__alloc(ctx, ((size_t)(bl->p * bl->n) + 1) * sizeof(double));
    bl->D = lb__alloc(ctx, ((size_t)(bl->p * bl->m) + 1) * sizeof(double));
    v0 = lb__alloc(ctx, (size_t)(bl->m + 1) * sizeof *v0);
    if (!bl->A || !bl->B || !bl->C || !bl->D || !v0) {
        lb__free(ctx, v0);
        return LB_ERR_NOMEM;
    }
    for (int i = 0, pos = 0; i < view->n_in; i++) {
        memcpy(v0 + pos, view->u[i], (size_t)view->in_width[i] * sizeof *v0);
        pos += view->in_width[i];
    }
    view->t = r->t_fail; /* the instant being linearized (set by the caller) */
    if (bl->pade) {
        bl->method = lm->method ? lm->method : "linear model";
        st = lm->model(view, L->o->pade_order, bl->A, bl->B, bl->C, bl->D);
    } else if (jac && jac->struct_size >= sizeof *jac && jac->jacobian) {
        bl->method = "exact";
        st = jac->jacobian(view, bl->A, bl->B, bl->C, bl->D);
    } else {
        bl->method = "numeric";
        st = numeric(L, view, bl, view->x, v0);
    }
    lb__free(ctx, v0);
    if (st != LB_OK && L->diag && L->diag->status == LB_OK) {
        lb__diag_at(L->diag, LB_ERR_SOLVER, NULL, view->path, "block '%s' could not be linearized",
                    view->path);
    }
    return st;
}

/* ---- assembly ---------------------------------------------------------------------------- */

typedef struct mats {
    int N, X, M;
    double *Abd, *Bbd, *Cbd, *Dbd; /* block diagonal: X x X, X x M, N x X, N x M */
    double *P, *R;                 /* M x N, M x U */
} mats;

static void mats_free(lb_context *ctx, mats *m)
{
    lb__free(ctx, m->Abd);
    lb__free(ctx, m->Bbd);
    lb__free(ctx, m->Cbd);
    lb__free(ctx, m->Dbd);
    lb__free(ctx, m->P);
    lb__free(ctx, m->R);
}

/* Position in s of a signal produced by an active block, or -1. */
static int signal_pos(const lb_system *sys, const blin *bl, int n_bl, const int *act, lb_src s)
{
    int k = act[s.blk];
    int pos;
    if (k < 0) {
        return -1;
    }
    pos = bl[k].spos;
    for (int o = 0; o < s.port; o++) {
        pos += sys->insts[s.blk].out_width[o];
    }
    (void)n_bl;
    return pos;
}

static lb_status assemble(lin *L, blin *bl, int n_bl, const int *act, lb_lti *model)
{
    lb_context *ctx = L->sys->ctx;
    const lb_system *sys = L->sys;
    mats m = {0, 0, 0, NULL, NULL, NULL, NULL, NULL, NULL};
    int U = L->U, Y = L->Y, N, X, M;
    double *K = NULL, *rhs = NULL;
    lapack_int *ipiv = NULL;
    lb_status st = LB_ERR_NOMEM;
    for (int k = 0; k < n_bl; k++) {
        bl[k].xpos = m.X;
        bl[k].upos = m.M;
        bl[k].spos = m.N;
        m.X += bl[k].n;
        m.M += bl[k].m;
        m.N += bl[k].p;
    }
    N = m.N;
    X = m.X;
    M = m.M;
    m.Abd = lb__alloc(ctx, ((size_t)(X * X) + 1) * sizeof(double));
    m.Bbd = lb__alloc(ctx, ((size_t)(X * M) + 1) * sizeof(double));
    m.Cbd = lb__alloc(ctx, ((size_t)(N * X) + 1) * sizeof(double));
    m.Dbd = lb__alloc(ctx, ((size_t)(N * M) + 1) * sizeof(double));
    m.P = lb__alloc(ctx, ((size_t)(M * N) + 1) * sizeof(double));
    m.R = lb__alloc(ctx, ((size_t)(M * U) + 1) * sizeof(double));
    K = lb__alloc(ctx, ((size_t)(N * N) + 1) * sizeof(double));
    rhs = lb__alloc(ctx, ((size_t)(N * (X + U)) + 1) * sizeof(double));
    ipiv = lb__alloc(ctx, ((size_t)N + 1) * sizeof *ipiv);
    if (!m.Abd || !m.Bbd || !m.Cbd || !m.Dbd || !m.P || !m.R || !K || !rhs || !ipiv) {
        goto done;
    }
    for (int k = 0; k < n_bl; k++) {
        const blin *b = &bl[k];
        const lb_inst *in = &sys->insts[b->blk];
        for (int i = 0; i < b->n; i++) {
            for (int j = 0; j < b->n; j++) {
                m.Abd[(b->xpos + i) * X + b->xpos + j] = b->A[i * b->n + j];
            }
            for (int j = 0; j < b->m; j++) {
                m.Bbd[(b->xpos + i) * M + b->upos + j] = b->B[i * b->m + j];
            }
        }
        for (int i = 0; i < b->p; i++) {
            for (int j = 0; j < b->n; j++) {
                m.Cbd[(b->spos + i) * X + b->xpos + j] = b->C[i * b->n + j];
            }
            for (int j = 0; j < b->m; j++) {
                m.Dbd[(b->spos + i) * M + b->upos + j] = b->D[i * b->m + j];
            }
        }
        /* The block's inputs: from active producers (P) unless opened, plus input points. */
        for (int i = 0, pos = b->upos; i < in->n_in; i++) {
            lb_src src = in->in_src[i];
            int w = in->in_width[i];
            int sp = is_open(L, src) ? -1 : signal_pos(sys, bl, n_bl, act, src);
            for (int e = 0; e < w; e++) {
                if (sp >= 0) {
                    m.P[(pos + e) * N + sp + e] = 1.0;
                }
            }
            for (int q = 0; q < L->n_ins; q++) {
                if (same_src(L->ins[q].src, src)) {
                    for (int e = 0; e < w; e++) {
                        m.R[(pos + e) * U + L->ins[q].pos + e] = 1.0;
                    }
                }
            }
            pos += w;
        }
    }
    /* K = I - D P; rhs = [C, D R]. */
    for (int i = 0; i < N; i++) {
        for (int j = 0; j < N; j++) {
            double s = i == j ? 1.0 : 0.0;
            for (int q = 0; q < M; q++) {
                s -= m.Dbd[i * M + q] * m.P[q * N + j];
            }
            K[i * N + j] = s;
        }
        for (int j = 0; j < X; j++) {
            rhs[i * (X + U) + j] = m.Cbd[i * X + j];
        }
        for (int j = 0; j < U; j++) {
            double s = 0;
            for (int q = 0; q < M; q++) {
                s += m.Dbd[i * M + q] * m.R[q * U + j];
            }
            rhs[i * (X + U) + X + j] = s;
        }
    }
    if (N > 0 && X + U > 0 &&
        LAPACKE_dgesv(LAPACK_ROW_MAJOR, N, X + U, K, N, ipiv, rhs, X + U) != 0) {
        lb__diag_at(L->diag, LB_ERR_SOLVER, NULL, "",
                    "the linearized interconnection is singular (an algebraic loop with no "
                    "unique solution)");
        st = LB_ERR_SOLVER;
        goto done;
    }
    /* rhs now holds [Sx, Su]: A = Abd + Bbd P Sx, B = Bbd (P Su + R). */
    for (int i = 0; i < X; i++) {
        for (int j = 0; j < X + U; j++) {
            double s = j < X ? m.Abd[i * X + j] : 0.0;
            for (int q = 0; q < M; q++) {
                double bq = m.Bbd[i * M + q], ps = 0;
                if (bq == 0.0) {
                    continue;
                }
                for (int r = 0; r < N; r++) {
                    ps += m.P[q * N + r] * rhs[r * (X + U) + j];
                }
                s += bq * (ps + (j >= X ? m.R[q * U + (j - X)] : 0.0));
            }
            if (j < X) {
                model->A[i * X + j] = s;
            } else {
                model->B[i * U + (j - X)] = s;
            }
        }
    }
    /* Outputs: the producer's signal (0 deviation when it is not active) plus F. */
    for (int k = 0; k < L->n_outs; k++) {
        const point *o = &L->outs[k];
        int sp = signal_pos(sys, bl, n_bl, act, o->src);
        for (int e = 0; e < o->width; e++) {
            int row = o->pos + e;
            for (int j = 0; j < X + U; j++) {
                double s = sp >= 0 ? rhs[(sp + e) * (X + U) + j] : 0.0;
                if (j < X) {
                    model->C[row * X + j] = s;
                } else {
                    model->D[row * U + (j - X)] = s;
                }
            }
            for (int q = 0; q < L->n_ins; q++) {
                if (same_src(L->ins[q].src, o->src) && !is_open(L, o->src)) {
                    model->D[row * U + L->ins[q].pos + e] += 1.0;
                }
            }
        }
    }
    (void)Y;
    st = LB_OK;
done:
    mats_free(ctx, &m);
    lb__free(ctx, K);
    lb__free(ctx, rhs);
    lb__free(ctx, ipiv);
    return st;
}

/* ---- one instant --------------------------------------------------------------------------- */

/* Whether a block of the subgraph is linearized. A discrete block is held. A block at the
 * constant rate with inputs (a Gain fed by a Constant) is linearized like a continuous block
 * without states: an input point upstream moves its inputs, and freezing it would cut the path
 * (a zero column of B, silently). A constant source (no inputs) cannot move. */
static int moves(const lb_inst *in)
{
    return in->rate == LB_RATE_CONT || (in->rate == LB_RATE_CONST && in->n_in > 0);
}

static lb_status name_model(lin *L, const blin *bl, int n_bl, const run *r, lb_lti *model)
{
    const lb_system *sys = L->sys;
    char name[512];
    for (int k = 0; k < n_bl; k++) {
        const lb_inst *in = &sys->insts[bl[k].blk];
        for (int i = 0; i < bl[k].n; i++) {
            snprintf(name, sizeof name, "%s.%s%d", in->path, bl[k].pade ? "pade" : "x", i + 1);
            if (lb_lti_model_set_name(model, LB_LTI_STATE, bl[k].xpos + i, name) != LB_OK) {
                return LB_ERR_NOMEM;
            }
            model->x0[bl[k].xpos + i] = bl[k].pade ? 0.0 : r->x[in->x_off + (size_t)i];
        }
        if (lb_lti_model_add_method(model, in->path, bl[k].method) != LB_OK) {
            return LB_ERR_NOMEM;
        }
    }
    for (int pass = 0; pass < 2; pass++) {
        const point *pts = pass ? L->outs : L->ins;
        int np = pass ? L->n_outs : L->n_ins;
        for (int k = 0; k < np; k++) {
            const lb_inst *in = &sys->insts[pts[k].src.blk];
            const double *val = r->sig + in->y_off[pts[k].src.port];
            for (int e = 0; e < pts[k].width; e++) {
                if (pts[k].width > 1) {
                    snprintf(name, sizeof name, "%s[%d]", pts[k].name, e + 1);
                } else {
                    snprintf(name, sizeof name, "%s", pts[k].name);
                }
                if (lb_lti_model_set_name(model, pass ? LB_LTI_OUTPUT : LB_LTI_INPUT,
                                          pts[k].pos + e, name) != LB_OK) {
                    return LB_ERR_NOMEM;
                }
                (pass ? model->y0 : model->u0)[pts[k].pos + e] = val[e];
            }
        }
    }
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        if (L->in_set[b] && !moves(in) &&
            lb_lti_model_add_method(model, in->path,
                                    in->rate == LB_RATE_CONST ? "constant" : "held (discrete)") !=
                LB_OK) {
            return LB_ERR_NOMEM;
        }
    }
    return LB_OK;
}

static lb_status at_instant(lin *L, const lb_snapshot *snap, lb_lti **out)
{
    lb_context *ctx = L->sys->ctx;
    const lb_system *sys = L->sys;
    run r;
    lb_sim_stats stats;
    lb_sim_options none;
    blin *bl = NULL;
    int *act = NULL, n_bl = 0, X = 0;
    double t = lb_snapshot_time(snap);
    lb_lti *model = NULL;
    lb_status st;
    memset(&r, 0, sizeof r);
    memset(&stats, 0, sizeof stats);
    lb_sim_options_init(&none);
    r.sys = sys;
    r.diag = L->diag;
    r.stats = &stats;
    r.opts = &none;
    r.inject_blk = -1;
    st = lb__run_alloc(&r);
    if (st == LB_OK) {
        lb__run_views(&r);
        st = lb__snapshot_restore(&r, snap, L->diag);
    }
    if (st == LB_OK) {
        st = lb__run_init_blocks(&r, t, 1);
    }
    if (st == LB_OK && lb__run_eval_major(&r, t) != 0) {
        st = LB_ERR_SOLVER;
    }
    bl = lb__alloc(ctx, ((size_t)sys->n_insts + 1) * sizeof *bl);
    act = lb__alloc(ctx, ((size_t)sys->n_insts + 1) * sizeof *act);
    if (st == LB_OK && (!bl || !act)) {
        st = LB_ERR_NOMEM;
    }
    r.t_fail = t;
    for (int b = 0; st == LB_OK && b < sys->n_insts; b++) {
        act[b] = -1;
        if (!L->in_set[b] || !moves(&sys->insts[b])) {
            continue;
        }
        act[b] = n_bl;
        st = block_model(L, &r, b, &bl[n_bl]);
        X += bl[n_bl].n;
        n_bl++;
    }
    if (st == LB_OK) {
        model = lb_lti_model_create(L->sys->ctx, X, L->U, L->Y);
        if (!model) {
            st = LB_ERR_NOMEM;
        }
    }
    if (st == LB_OK) {
        model->t = t;
        st = assemble(L, bl, n_bl, act, model);
    }
    if (st == LB_OK) {
        st = name_model(L, bl, n_bl, &r, model);
    }
    lb__run_terminate(&r);
    lb__run_free(&r);
    for (int k = 0; k < n_bl; k++) {
        blin_free(ctx, &bl[k]);
    }
    lb__free(ctx, bl);
    lb__free(ctx, act);
    if (st != LB_OK) {
        lb_lti_model_destroy(model);
        return st;
    }
    *out = model;
    return LB_OK;
}

/* ---- snapshots at the instants ------------------------------------------------------------ */

typedef struct collect {
    lb_context *ctx;
    lb_snapshot **snaps;
    int n, cap;
    int nomem; /* keeping a snapshot failed for want of memory (the run is then aborted) */
} collect;

/* A run our own callback aborted because it ran out of memory is LB_ERR_NOMEM. */
static lb_status nomem_if(lb_status st, int nomem, lb_diag *diag)
{
    if (st == LB_ERR_ABORTED && nomem) {
        lb__diag_at(diag, LB_ERR_NOMEM, NULL, "", "out of memory");
        return LB_ERR_NOMEM;
    }
    return st;
}

static int keep_snapshot(void *user, const lb_snapshot *s)
{
    collect *c = user;
    if (c->n == c->cap) {
        int cap = c->cap ? 2 * c->cap : 16;
        lb_snapshot **a = lb__realloc(c->ctx, c->snaps, (size_t)cap * sizeof *a);
        if (!a) {
            c->nomem = 1;
            return -1;
        }
        c->snaps = a;
        c->cap = cap;
    }
    c->snaps[c->n] = lb_snapshot_copy(s);
    if (!c->snaps[c->n]) {
        c->nomem = 1;
        return -1;
    }
    c->n++;
    return 0;
}

static const lb_snapshot *snapshot_at(const collect *c, double t)
{
    for (int i = 0; i < c->n; i++) {
        double ts = lb_snapshot_time(c->snaps[i]);
        if (fabs(ts - t) <= 1e-9 * fmax(1.0, fabs(t))) {
            return c->snaps[i];
        }
    }
    return NULL;
}

static lb_status get_snapshots(lin *L, collect *c)
{
    const lb_lin_options *o = L->o;
    if (o->trajectory) {
        lb_status st = lb_trajectory_load(L->sys, o->trajectory, &c->snaps, &c->n, L->diag);
        c->cap = c->n;
        return st;
    }
    {
        lb_sim_options so;
        double t_max = -INFINITY;
        if (o->sim) {
            so = *o->sim;
        } else {
            lb_sim_options_init(&so);
        }
        for (int i = 0; i < o->n_times; i++) {
            double t0 = isnan(so.start_time) ? L->sys->settings.start_time : so.start_time;
            if (!(o->times[i] >= t0) || !isfinite(o->times[i])) {
                lb__diag_at(L->diag, LB_ERR_USAGE, NULL, "",
                            "cannot linearize at t = %g: the run starts at %g", o->times[i], t0);
                return LB_ERR_USAGE;
            }
            t_max = fmax(t_max, o->times[i]);
        }
        /* Simulate only as far as needed: the last instant (a little past it at the start). */
        so.stop_time =
            t_max > L->sys->settings.start_time ? t_max : L->sys->settings.start_time + 1e-6;
        so.snapshot_times = o->times;
        so.n_snapshot_times = o->n_times;
        so.on_snapshot = keep_snapshot;
        so.snapshot_user = c;
        so.output_step =
            so.stop_time - (isnan(so.start_time) ? L->sys->settings.start_time : so.start_time);
        lb_status st = lb_system_simulate(L->sys, &so, NULL, NULL, L->diag);
        return nomem_if(st, c->nomem, L->diag); /* after the run: it sets c->nomem */
    }
}

lb_status lb_system_linearize(const lb_system *sys, const lb_lin_options *o, lb_lti_set **out,
                              lb_diag *diag)
{
    lb_context *ctx = sys->ctx;
    lin L;
    collect c = {sys->ctx, NULL, 0, 0, 0};
    lb_lti_set *set = NULL;
    char hash[32];
    lb_status st;
    *out = NULL;
    memset(&L, 0, sizeof L);
    L.sys = sys;
    L.o = o;
    L.diag = diag;
    if (o->n_times < 1) {
        lb__diag_at(diag, LB_ERR_USAGE, NULL, "", "no instant to linearize at");
        return LB_ERR_USAGE;
    }
    st = choose_blocks(&L);
    if (st == LB_OK) {
        st = choose_points(&L);
    }
    if (st == LB_OK) {
        st = get_snapshots(&L, &c);
    }
    snprintf(hash, sizeof hash, "%016llx", (unsigned long long)sys->hash);
    if (st == LB_OK) {
        set = lb_lti_set_create(sys->ctx, sys->model->name ? sys->model->name : "", hash, NULL);
        if (!set) {
            st = LB_ERR_NOMEM;
        }
    }
    for (int i = 0; st == LB_OK && i < o->n_times; i++) {
        const lb_snapshot *snap = snapshot_at(&c, o->times[i]);
        lb_lti *model = NULL;
        if (!snap) {
            lb__diag_at(diag, LB_ERR_USAGE, NULL, "", "no snapshot at t = %g%s%s", o->times[i],
                        o->trajectory ? " in " : "", o->trajectory ? o->trajectory : "");
            st = LB_ERR_USAGE;
            break;
        }
        st = at_instant(&L, snap, &model);
        if (st == LB_OK) {
            st = lb_lti_set_append(set, model);
        }
    }
    for (int i = 0; i < c.n; i++) {
        lb_snapshot_destroy(c.snaps[i]);
    }
    lb__free(ctx, c.snaps);
    lb__free(ctx, L.in_set);
    lb__free(ctx, L.ins);
    lb__free(ctx, L.outs);
    lb__free(ctx, L.opened);
    if (st != LB_OK) {
        lb__diag_at(diag, st, NULL, "", "%s", lb_status_str(st)); /* unless already said */
        lb_lti_set_destroy(set);
        return st;
    }
    *out = set;
    return LB_OK;
}

/* ---- the nonlinear response, for comparing --------------------------------------------------- */

typedef struct rows {
    lb_context *ctx;
    double *v;
    int width, n, cap;
    int nomem;
} rows;

static int rows_begin(void *user, int n, const char *const *names, const int *widths)
{
    rows *r = user;
    (void)names;
    r->width = 0;
    for (int i = 0; i < n; i++) {
        r->width += widths[i];
    }
    return 0;
}

static int rows_add(void *user, double t, const double *v, int n)
{
    rows *r = user;
    (void)t;
    if (r->n == r->cap) {
        int cap = r->cap ? 2 * r->cap : 64;
        double *a = lb__realloc(r->ctx, r->v, (size_t)cap * (size_t)(n ? n : 1) * sizeof *a);
        if (!a) {
            r->nomem = 1;
            return -1;
        }
        r->v = a;
        r->cap = cap;
    }
    memcpy(r->v + (size_t)r->n * (size_t)n, v, (size_t)n * sizeof *v);
    r->n++;
    return 0;
}

lb_status lb_system_step_deviation(const lb_system *sys, const lb_lin_options *o, double amplitude,
                                   double duration, int n_points, double *dev, int *width,
                                   lb_diag *diag)
{
    lb_context *ctx = sys->ctx;
    lin L;
    collect c = {sys->ctx, NULL, 0, 0, 0};
    const lb_snapshot *snap;
    rows base = {sys->ctx, NULL, 0, 0, 0, 0}, pert = {sys->ctx, NULL, 0, 0, 0, 0};
    lb_status st;
    memset(&L, 0, sizeof L);
    L.sys = sys;
    L.o = o;
    L.diag = diag;
    if (o->n_times != 1 || o->n_inputs != 1 || !(amplitude != 0) || !(duration > 0) ||
        n_points < 2) {
        lb__diag_at(diag, LB_ERR_USAGE, NULL, "",
                    "a step response needs one instant, one input, a non-zero amplitude, a "
                    "positive duration and at least 2 points");
        return LB_ERR_USAGE;
    }
    st = get_snapshots(&L, &c);
    snap = st == LB_OK ? snapshot_at(&c, o->times[0]) : NULL;
    if (st == LB_OK && !snap) {
        lb__diag_at(diag, LB_ERR_USAGE, NULL, "", "no snapshot at t = %g", o->times[0]);
        st = LB_ERR_USAGE;
    }
    for (int pass = 0; st == LB_OK && pass < 2; pass++) {
        lb_sim_options so;
        lb_sink sink = {pass ? &pert : &base, rows_begin, rows_add, NULL};
        if (o->sim) {
            so = *o->sim;
        } else {
            lb_sim_options_init(&so);
        }
        so.resume = snap;
        so.stop_time = o->times[0] + duration;
        so.output_step = duration / (n_points - 1);
        so.snapshot_times = NULL;
        so.n_snapshot_times = 0;
        so.snapshot_every = 0;
        so.on_snapshot = NULL;
        so.inject_signal = pass ? o->inputs[0] : NULL;
        so.inject_value = amplitude;
        st = lb_system_simulate(sys, &so, &sink, NULL, diag);
        st = nomem_if(st, pass ? pert.nomem : base.nomem, diag);
    }
    if (st == LB_OK && (base.n < n_points || pert.n < n_points || base.width != pert.width)) {
        lb__diag_at(diag, LB_ERR_SOLVER, NULL, "",
                    "the step response runs gave %d and %d rows, "
                    "expected %d",
                    base.n, pert.n, n_points);
        st = LB_ERR_SOLVER;
    }
    if (st == LB_OK) {
        *width = base.width;
        for (int k = 0; k < n_points; k++) {
            for (int j = 0; j < base.width; j++) {
                size_t at = (size_t)k * (size_t)base.width + (size_t)j;
                dev[at] = (pert.v[at] - base.v[at]) / amplitude;
            }
        }
    }
    for (int i = 0; i < c.n; i++) {
        lb_snapshot_destroy(c.snaps[i]);
    }
    lb__free(ctx, c.snaps);
    lb__free(ctx, base.v);
    lb__free(ctx, pert.v);
    return st;
}
