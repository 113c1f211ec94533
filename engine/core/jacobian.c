/*
 * df/dx of the whole diagram for the implicit solvers, assembled from the blocks' own partial
 * derivatives (the ones the linearizer uses) by the chain rule along the sorted order.
 *
 * With s the signals of the continuous blocks and x the states, every signal element gets a
 * sparse row ds/dx. Walking the minor-step order, a block's output rows are
 *     dy/dx = dydx e_xb + sum over feedthrough inputs of dydu * d(u)/dx,
 * where d(u)/dx is the row of the signal driving the input (zero for discrete and constant
 * producers: they are held during a step). After the walk every input is final and the state
 * rows are
 *     d(dx_b)/dx = dfdx e_xb + sum over all inputs of dfdu * d(u)/dx.
 * A block's partials come from its "lb.jacobian" interface, or else from central differences of
 * that block alone (its output() and derivatives() on a copy of its view, as the linearizer
 * does). An algebraic loop is treated like one block with the loop's signals as unknowns:
 * (I - D_LL) dS/dx = (the loop blocks' state and outside-input terms), a dense solve of the
 * loop's size, the chain rule through the loop's solved Jacobian (the derivative of what the
 * loop's Newton converges to).
 *
 * The structure (which columns each row may have) is worked out once per run from the blocks'
 * feedthrough flags: a block's outputs may depend on all its states and feedthrough inputs, its
 * derivatives on all its states and inputs. Values are computed at each Jacobian request.
 */
#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/run.h"
#include "limber/extensions.h"

typedef struct lb_jac lb_jac;

struct lb_jac {
    void *mem, *pmem;   /* the two allocations (see attach); mem holds this struct */
    size_t bytes;       /* their sizes together (the memory budget) */
    int scratch;        /* spool and col are still the structure pass's growing scratch */
    lb_jac_pattern pat; /* rows: states */
    int *row_ptr, *col;
    /* Signal rows over the signal arena: element s has columns spool[sstart[s] ..+ slen[s]]. */
    int *sstart, *slen;
    int *spool;
    double *sval;
    int spool_n, spool_cap;
    /* Per block: where its four partial matrices start in bjac, and its interface. */
    size_t *boff;
    double *bjac;
    int *bm, *bp; /* packed input and output widths */
    const lb_ext_jacobian **ext;
    unsigned char *active; /* continuous blocks whose partials are needed */
    /* Per signal element of a loop: its index among the loop's unknowns, else -1. */
    int *sloc, *sloop;
    /* Loops: the unknown signal elements of each (loop k's start at lsig + lsig_off[k]), and
     * the scratch of the solve. */
    int *lsig, *lsig_off, *nl;
    double *K, *B;
    lapack_int *ipiv;
    /* Accumulating one row: a dense vector over the states, with the columns touched. */
    double *acc;
    int *mark, *touched, n_touched, stamp;
    int *cpos; /* column -> position in a loop's pattern */
    int *xblk; /* state -> the block that owns it */
    /* Differences of one block: copies of its ports and states. */
    double *fx, *fv, *fy1, *fy2, *fd1, *fd2, *fxs;
    const double **fuptr;
    double **fyptr;
    int changed; /* a structure pass grew some pattern */
    /* Crossings not located (r->live): the committed modes, kept while the blocks' partials are
     * taken with the modes of the point, as the right-hand side there uses them. */
    int *mode_keep;
    unsigned char *inloop; /* loops' blocks keep their committed modes, as in the rhs */
};

static int active_block(const lb_system *sys, int b)
{
    return sys->insts[b].rate == LB_RATE_CONT;
}

/* ---- rows: accumulate, then store along a pattern ---------------------------------------- */

static void acc_add(lb_jac *J, int c, double v)
{
    if (J->mark[c] != J->stamp) {
        J->mark[c] = J->stamp;
        J->touched[J->n_touched++] = c;
        J->acc[c] = 0.0;
    }
    J->acc[c] += v;
}

static void acc_row(lb_jac *J, int s, double coef)
{
    for (int k = 0; k < J->slen[s]; k++) {
        acc_add(J, J->spool[J->sstart[s] + k], coef * J->sval[J->sstart[s] + k]);
    }
}

static void acc_begin(lb_jac *J)
{
    J->stamp++;
    J->n_touched = 0;
}

/* Gather the accumulated row along cols (every touched column is among them: the structure
 * was built by the same walk). */
static void acc_store(lb_jac *J, const int *cols, int n, double *dst)
{
    for (int k = 0; k < n; k++) {
        dst[k] = J->mark[cols[k]] == J->stamp ? J->acc[cols[k]] : 0.0;
    }
}

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

/* The touched columns, sorted: the structure of the row just accumulated. */
static void acc_pattern(lb_jac *J)
{
    qsort(J->touched, (size_t)J->n_touched, sizeof *J->touched, cmp_int);
}

/* Add signal element s's present pattern to the touched list (patterns only grow, so repeated
 * emissions and passes converge). */
static void merge_old(lb_jac *J, int s)
{
    for (int k = 0; k < J->slen[s]; k++) {
        acc_add(J, J->spool[J->sstart[s] + k], 0.0);
    }
}

/* Give signal element s the (sorted) touched columns when they are more than it has. */
static lb_status store_touched(lb_jac *J, lb_context *ctx, int s)
{
    if (J->n_touched == J->slen[s]) {
        return LB_OK; /* the touched list contains the old pattern: nothing new */
    }
    if (J->spool_n + J->n_touched > J->spool_cap) {
        int cap = 2 * (J->spool_n + J->n_touched) + 64;
        int *p = lb__realloc(ctx, J->spool, (size_t)cap * sizeof *p);
        if (!p) {
            return LB_ERR_NOMEM;
        }
        J->spool = p;
        J->spool_cap = cap;
    }
    memcpy(J->spool + J->spool_n, J->touched, (size_t)J->n_touched * sizeof *J->touched);
    J->sstart[s] = J->spool_n;
    J->slen[s] = J->n_touched;
    J->spool_n += J->n_touched;
    J->changed = 1;
    return LB_OK;
}

/* ---- one block's partials ------------------------------------------------------------------ */

static double *part(const lb_jac *J, const lb_inst *in, int b, int which)
{
    size_t n = (size_t)in->n_x, m = (size_t)J->bm[b], p = (size_t)J->bp[b];
    double *base = J->bjac + J->boff[b];
    switch (which) {
    case 0: /* dfdx */
        return base;
    case 1: /* dfdu */
        return base + n * n;
    case 2: /* dydx */
        return base + n * n + n * m;
    default: /* dydu */
        return base + n * n + n * m + p * n;
    }
}

/* The block alone at (x, v) on a copy of its view: outputs into y, derivatives into dx. */
static lb_status eval_alone(lb_jac *J, const lb_block *view, const double *x, const double *v,
                            double *y, double *dx)
{
    lb_block vb = *view;
    lb_status st = LB_OK;
    for (int i = 0, pos = 0; i < vb.n_in; i++) {
        J->fuptr[i] = v + pos;
        pos += vb.in_width[i];
    }
    for (int o = 0, pos = 0; o < vb.n_out; o++) {
        J->fyptr[o] = y + pos;
        pos += vb.out_width[o];
    }
    memcpy(J->fxs, x, (size_t)vb.n_x * sizeof *x);
    vb.u = J->fuptr;
    vb.y = J->fyptr;
    vb.x = J->fxs;
    vb.dx = dx;
    if (vb.type->output) {
        st = vb.type->output(&vb);
    }
    if (st == LB_OK && vb.n_x > 0) {
        st = vb.type->derivatives(&vb);
    }
    return st;
}

/* Central differences of (dx, y) in the block's states and packed inputs. */
static lb_status differences(lb_jac *J, const lb_inst *in, int b, lb_block *view)
{
    int n = in->n_x, m = J->bm[b], p = J->bp[b];
    double *dfdx = part(J, in, b, 0), *dfdu = part(J, in, b, 1);
    double *dydx = part(J, in, b, 2), *dydu = part(J, in, b, 3);
    const double rel = cbrt(DBL_EPSILON);
    lb_status st = LB_OK;
    memcpy(J->fx, view->x, (size_t)n * sizeof *J->fx);
    for (int i = 0, pos = 0; i < view->n_in; i++) {
        memcpy(J->fv + pos, view->u[i], (size_t)view->in_width[i] * sizeof *J->fv);
        pos += view->in_width[i];
    }
    for (int j = 0; st == LB_OK && j < n + m; j++) {
        double *var = j < n ? &J->fx[j] : &J->fv[j - n];
        double keep = *var, h = rel * fmax(fabs(keep), 1.0);
        *var = keep + h;
        h = *var - keep; /* the step as represented */
        st = eval_alone(J, view, J->fx, J->fv, J->fy1, J->fd1);
        *var = keep - h;
        if (st == LB_OK) {
            st = eval_alone(J, view, J->fx, J->fv, J->fy2, J->fd2);
        }
        *var = keep;
        for (int i = 0; st == LB_OK && i < n; i++) {
            double g = (J->fd1[i] - J->fd2[i]) / (2 * h);
            if (j < n) {
                dfdx[i * n + j] = g;
            } else {
                dfdu[i * m + (j - n)] = g;
            }
        }
        for (int i = 0; st == LB_OK && i < p; i++) {
            double g = (J->fy1[i] - J->fy2[i]) / (2 * h);
            if (j < n) {
                dydx[i * n + j] = g;
            } else {
                dydu[i * m + (j - n)] = g;
            }
        }
    }
    return st;
}

/* Every active block's partials at the run's current point. 0, 1 (retry smaller) or -1. */
static int block_partials(run *r, lb_jac *J, double t)
{
    const lb_system *sys = r->sys;
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        lb_block *view = &r->views[b];
        lb_status st;
        /* Nothing to differentiate (a source), or nothing that depends on it (a sink). */
        if (!J->active[b] || in->n_x + J->bm[b] == 0 || in->n_x + J->bp[b] == 0) {
            continue;
        }
        view->t = t;
        if (J->ext[b]) {
            st = J->ext[b]->jacobian(view, part(J, in, b, 0), part(J, in, b, 1), part(J, in, b, 2),
                                     part(J, in, b, 3));
        } else {
            st = differences(J, in, b, view);
        }
        if (st == LB_DISCARD) {
            return 1;
        }
        if (st != LB_OK) {
            r->t_fail = t;
            lb__inst_error(in, r->diag, LB_ERR_SOLVER, "block '%s' (%s) failed in %s at t = %.17g",
                           in->path, in->type->name,
                           J->ext[b] ? "jacobian"
                                     : "outputs or derivatives (differenced for "
                                       "the Jacobian)",
                           t);
            return -1;
        }
    }
    return 0;
}

/* Crossings not located: the right-hand side applies the blocks' continuous mode functions at
 * every trial point (discont.c, on scratch modes). Do the same before taking the partials, from
 * the inputs just computed at the point; the caller restores the committed modes. */
static int live_modes(run *r, lb_jac *J, double t)
{
    const lb_system *sys = r->sys;
    memcpy(J->mode_keep, r->mode, sys->n_mode * sizeof *r->mode);
    for (int b = 0; b < sys->n_insts; b++) {
        lb_block *view = &r->views[b];
        if (!r->sel[b] || !r->sel_trial[b] || J->inloop[b] || !J->active[b]) {
            continue;
        }
        view->t = t;
        if (r->sel[b](view) != LB_OK) {
            return lb__run_call_failed(r, b, LB_ERROR, "mode selection", t);
        }
    }
    return 0;
}

/* ---- the walk ------------------------------------------------------------------------------ */

/* Signal element (offset in the arena) driving element e of input i of in. */
static int input_signal(const lb_system *sys, const lb_inst *in, int i, int e)
{
    const lb_inst *src = &sys->insts[in->in_src[i].blk];
    return (int)src->y_off[in->in_src[i].port] + e;
}

/* Accumulate output element (port o, element e, packed row ro) of block b: its state terms
 * and its feedthrough inputs' rows. Inputs that are unknowns of loop k go to the loop matrix
 * instead (io: the element's index among them). symbolic: only mark the columns. */
static void output_terms(lb_jac *J, const lb_system *sys, int b, int o, int ro, int loop, int io,
                         int symbolic)
{
    const lb_inst *in = &sys->insts[b];
    const double *dydx = symbolic ? NULL : part(J, in, b, 2);
    const double *dydu = symbolic ? NULL : part(J, in, b, 3);
    int m = J->bm[b], nl = loop >= 0 ? J->nl[loop] : 0;
    for (int k = 0; k < in->n_x; k++) {
        if (symbolic) {
            acc_add(J, (int)in->x_off + k, 0.0);
        } else if (dydx[ro * in->n_x + k] != 0.0) {
            acc_add(J, (int)in->x_off + k, dydx[ro * in->n_x + k]);
        }
    }
    for (int i = 0, upos = 0; i < in->n_in; upos += in->in_width[i], i++) {
        if (!in->ft[o * in->n_in + i]) {
            continue;
        }
        for (int e = 0; e < in->in_width[i]; e++) {
            int s = input_signal(sys, in, i, e);
            double coef = symbolic ? 1.0 : dydu[ro * m + upos + e];
            if (coef == 0.0) {
                continue;
            }
            if (loop >= 0 && J->sloop[s] == loop) {
                if (!symbolic) {
                    J->K[io * nl + J->sloc[s]] -= coef;
                }
                continue;
            }
            if (symbolic) {
                for (int k = 0; k < J->slen[s]; k++) {
                    acc_add(J, J->spool[J->sstart[s] + k], 0.0);
                }
            } else {
                acc_row(J, s, coef);
            }
        }
    }
}

/* One emission of block b outside loops. */
static lb_status walk_block(lb_jac *J, const lb_system *sys, int b, int symbolic)
{
    const lb_inst *in = &sys->insts[b];
    lb_status st = LB_OK;
    for (int o = 0, ro = 0; st == LB_OK && o < in->n_out; o++) {
        for (int e = 0; st == LB_OK && e < in->out_width[o]; e++, ro++) {
            int s = (int)in->y_off[o] + e;
            acc_begin(J);
            output_terms(J, sys, b, o, ro, -1, 0, symbolic);
            if (symbolic) {
                merge_old(J, s);
                acc_pattern(J);
                st = store_touched(J, sys->ctx, s);
            } else {
                acc_store(J, J->spool + J->sstart[s], J->slen[s], J->sval + J->sstart[s]);
            }
        }
    }
    return st;
}

/* Loop k: every output element of its blocks is an unknown; all share one pattern (the union
 * of what reaches the loop), solved together. */
static lb_status walk_loop(lb_jac *J, const lb_system *sys, int k, int symbolic)
{
    const lb_loop *L = &sys->loops[k];
    int nl = J->nl[k], nu = 0, s0 = J->lsig[J->lsig_off[k]];
    const int *ucol = NULL;
    lb_status st = LB_OK;
    if (symbolic) {
        acc_begin(J);
        for (int j = 0; j < L->n_blocks; j++) {
            const lb_inst *in = &sys->insts[L->blocks[j]];
            for (int o = 0, ro = 0; o < in->n_out; o++) {
                for (int e = 0; e < in->out_width[o]; e++, ro++) {
                    output_terms(J, sys, L->blocks[j], o, ro, k, 0, 1);
                }
            }
        }
        for (int q = 0; q < nl; q++) {
            merge_old(J, J->lsig[J->lsig_off[k] + q]);
        }
        acc_pattern(J);
        for (int q = 0; st == LB_OK && q < nl; q++) {
            st = store_touched(J, sys->ctx, J->lsig[J->lsig_off[k] + q]);
        }
        return st;
    }
    ucol = J->spool + J->sstart[s0];
    nu = J->slen[s0];
    for (int c = 0; c < nu; c++) {
        J->cpos[ucol[c]] = c;
    }
    memset(J->K, 0, (size_t)nl * (size_t)nl * sizeof *J->K);
    memset(J->B, 0, (size_t)nl * (size_t)(nu > 0 ? nu : 1) * sizeof *J->B);
    for (int j = 0; j < L->n_blocks; j++) {
        int b = L->blocks[j];
        const lb_inst *in = &sys->insts[b];
        for (int o = 0, ro = 0; o < in->n_out; o++) {
            for (int e = 0; e < in->out_width[o]; e++, ro++) {
                int io = J->sloc[(int)in->y_off[o] + e];
                J->K[io * nl + io] += 1.0;
                acc_begin(J);
                output_terms(J, sys, b, o, ro, k, io, 0);
                for (int t = 0; t < J->n_touched; t++) {
                    J->B[io * nu + J->cpos[J->touched[t]]] = J->acc[J->touched[t]];
                }
            }
        }
    }
    if (nu > 0 && LAPACKE_dgesv(LAPACK_ROW_MAJOR, nl, nu, J->K, nl, J->ipiv, J->B, nu) != 0) {
        return LB_DISCARD; /* the loop's linearization is singular here */
    }
    for (int q = 0; q < nl; q++) {
        int s = J->lsig[J->lsig_off[k] + q];
        memcpy(J->sval + J->sstart[s], J->B + (size_t)q * (size_t)nu, (size_t)nu * sizeof *J->B);
    }
    return st;
}

static lb_status walk_outputs(lb_jac *J, const lb_system *sys, int symbolic)
{
    lb_status st = LB_OK;
    for (int q = 0; st == LB_OK && q < sys->n_order; q++) {
        int b = sys->order[q];
        if (b < 0) {
            if (sys->loops[-b - 1].rate == LB_RATE_CONT) {
                st = walk_loop(J, sys, -b - 1, symbolic);
            }
        } else if (J->active[b] && sys->insts[b].type->output) {
            st = walk_block(J, sys, b, symbolic);
        }
    }
    return st;
}

/* State rows of block b: the diagonal always (I - gamma J needs it), its states, every input. */
static void state_terms(lb_jac *J, const lb_system *sys, int b, int i, int symbolic)
{
    const lb_inst *in = &sys->insts[b];
    const double *dfdx = symbolic ? NULL : part(J, in, b, 0);
    const double *dfdu = symbolic ? NULL : part(J, in, b, 1);
    int m = J->bm[b];
    acc_begin(J);
    acc_add(J, (int)in->x_off + i, 0.0);
    for (int k = 0; k < in->n_x; k++) {
        acc_add(J, (int)in->x_off + k, symbolic ? 0.0 : dfdx[i * in->n_x + k]);
    }
    for (int q = 0, upos = 0; q < in->n_in; upos += in->in_width[q], q++) {
        for (int e = 0; e < in->in_width[q]; e++) {
            int s = input_signal(sys, in, q, e);
            if (symbolic) {
                for (int c = 0; c < J->slen[s]; c++) {
                    acc_add(J, J->spool[J->sstart[s] + c], 0.0);
                }
            } else if (dfdu[i * m + upos + e] != 0.0) {
                acc_row(J, s, dfdu[i * m + upos + e]);
            }
        }
    }
}

/* ---- building ------------------------------------------------------------------------------ */

/* Two allocations per run: the arena holding the struct and every array sized by the system
 * (mem), and, once the structure is known, the patterns and their values (pmem). The structure
 * pass grows its pattern pools in scratch memory, freed before the run starts. */

typedef struct jac_sizes {
    size_t total; /* doubles of all blocks' partials */
    int big;      /* largest n_x + m + p of a block */
    int ports;    /* most ports of a block */
    int lmax;     /* most unknowns of a loop */
    int lsig_n;   /* unknowns of all loops */
} jac_sizes;

static int packed_width(int n, const int *w)
{
    int sum = 0;
    for (int i = 0; i < n; i++) {
        sum += w[i];
    }
    return sum;
}

static void jac_sizes_of(const lb_system *sys, jac_sizes *z)
{
    memset(z, 0, sizeof *z);
    z->big = z->ports = z->lmax = 1;
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        size_t nx = (size_t)in->n_x, m = (size_t)packed_width(in->n_in, in->in_width);
        size_t p = (size_t)packed_width(in->n_out, in->out_width);
        if (!active_block(sys, b)) {
            continue;
        }
        z->total += (nx + p) * (nx + m);
        z->big = (int)(nx + m + p) > z->big ? (int)(nx + m + p) : z->big;
        z->ports = in->n_in > z->ports ? in->n_in : z->ports;
        z->ports = in->n_out > z->ports ? in->n_out : z->ports;
    }
    for (int k = 0; k < sys->n_loops; k++) {
        const lb_loop *L = &sys->loops[k];
        int w = 0;
        for (int j = 0; j < L->n_blocks; j++) {
            const lb_inst *in = &sys->insts[L->blocks[j]];
            w += packed_width(in->n_out, in->out_width);
        }
        z->lsig_n += w;
        z->lmax = w > z->lmax ? w : z->lmax;
    }
}

/* Where the arrays sized by the system live in the arena; with c->base NULL it only measures. */
static void jac_layout(lb_jac *J, lb_carve *c, const lb_system *sys, const jac_sizes *z)
{
    size_t n = sys->n_x, ns = sys->n_signals, nb = (size_t)sys->n_insts, nd = sizeof(double);
    size_t lm = (size_t)z->lmax, big = (size_t)z->big, ports = (size_t)z->ports;
    J->bjac = lb__carve(c, z->total, nd, 64);
    J->acc = lb__carve(c, n, nd, 64);
    J->K = lb__carve(c, lm * lm, nd, nd);
    J->B = lb__carve(c, lm * (n + 1), nd, nd);
    J->fx = lb__carve(c, big, nd, nd);
    J->fv = lb__carve(c, big, nd, nd);
    J->fy1 = lb__carve(c, big, nd, nd);
    J->fy2 = lb__carve(c, big, nd, nd);
    J->fd1 = lb__carve(c, big, nd, nd);
    J->fd2 = lb__carve(c, big, nd, nd);
    J->fxs = lb__carve(c, big, nd, nd);
    J->boff = lb__carve(c, nb, sizeof *J->boff, sizeof *J->boff);
    J->ext = lb__carve(c, nb, sizeof *J->ext, sizeof *J->ext);
    J->fuptr = lb__carve(c, ports, sizeof *J->fuptr, sizeof *J->fuptr);
    J->fyptr = lb__carve(c, ports, sizeof *J->fyptr, sizeof *J->fyptr);
    J->ipiv = lb__carve(c, lm, sizeof *J->ipiv, sizeof *J->ipiv);
    J->bm = lb__carve(c, nb, sizeof(int), sizeof(int));
    J->bp = lb__carve(c, nb, sizeof(int), sizeof(int));
    J->sstart = lb__carve(c, ns, sizeof(int), sizeof(int));
    J->slen = lb__carve(c, ns, sizeof(int), sizeof(int));
    J->sloc = lb__carve(c, ns, sizeof(int), sizeof(int));
    J->sloop = lb__carve(c, ns, sizeof(int), sizeof(int));
    J->mark = lb__carve(c, n, sizeof(int), sizeof(int));
    J->touched = lb__carve(c, n, sizeof(int), sizeof(int));
    J->cpos = lb__carve(c, n, sizeof(int), sizeof(int));
    J->row_ptr = lb__carve(c, n, sizeof(int), sizeof(int));
    J->xblk = lb__carve(c, n, sizeof(int), sizeof(int));
    J->mode_keep = lb__carve(c, sys->n_mode, sizeof(int), sizeof(int));
    J->lsig = lb__carve(c, (size_t)z->lsig_n, sizeof(int), sizeof(int));
    J->lsig_off = lb__carve(c, (size_t)sys->n_loops, sizeof(int), sizeof(int));
    J->nl = lb__carve(c, (size_t)sys->n_loops, sizeof(int), sizeof(int));
    J->active = lb__carve(c, nb, 1, 1);
    J->inloop = lb__carve(c, nb, 1, 1);
}

/* What each block and loop brings: widths, interfaces, where partials go, loop unknowns. */
static void jac_fill(const lb_system *sys, lb_jac *J)
{
    size_t total = 0;
    int used = 0;
    for (size_t s = 0; s < sys->n_signals; s++) {
        J->sloc[s] = J->sloop[s] = -1;
    }
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        const lb_ext_jacobian *ext =
            in->type->extension ? in->type->extension(LB_EXT_JACOBIAN) : NULL;
        J->bm[b] = packed_width(in->n_in, in->in_width);
        J->bp[b] = packed_width(in->n_out, in->out_width);
        J->active[b] = (unsigned char)active_block(sys, b);
        J->ext[b] = ext && ext->struct_size >= sizeof *ext && ext->jacobian ? ext : NULL;
        J->boff[b] = total;
        for (int i = 0; i < in->n_x; i++) {
            J->xblk[in->x_off + (size_t)i] = b;
        }
        if (J->active[b]) {
            total += (size_t)(in->n_x + J->bp[b]) * (size_t)(in->n_x + J->bm[b]);
        }
    }
    for (int k = 0; k < sys->n_loops; k++) {
        const lb_loop *L = &sys->loops[k];
        J->lsig_off[k] = used;
        for (int j = 0; j < L->n_blocks; j++) {
            const lb_inst *in = &sys->insts[L->blocks[j]];
            J->inloop[L->blocks[j]] = 1;
            for (int o = 0; o < in->n_out; o++) {
                for (int e = 0; e < in->out_width[o]; e++) {
                    int s = (int)in->y_off[o] + e;
                    J->sloc[s] = J->nl[k];
                    J->sloop[s] = k;
                    J->lsig[used + J->nl[k]++] = s;
                }
            }
        }
        used += J->nl[k];
    }
}

void lb__run_jacobian_free(run *r)
{
    lb_jac *J = r->jac;
    lb_context *ctx = r->sys->ctx;
    if (!J) {
        return;
    }
    if (J->scratch) {
        lb__free(ctx, J->spool);
        lb__free(ctx, J->col);
    }
    lb__free(ctx, J->pmem);
    r->jac = NULL;
    lb__free(ctx, J->mem); /* J itself lives in it */
}

/* The state rows' pattern (CSR, into scratch col) from the final signal patterns. */
static lb_status state_pattern(run *r, lb_jac *J)
{
    const lb_system *sys = r->sys;
    int n = (int)sys->n_x, nnz = 0, cap = 4 * n + 16;
    J->col = lb__alloc(sys->ctx, (size_t)cap * sizeof *J->col);
    if (!J->col) {
        return LB_ERR_NOMEM;
    }
    J->row_ptr[0] = 0;
    for (int row = 0; row < n; row++) {
        int b = J->xblk[row];
        state_terms(J, sys, b, row - (int)sys->insts[b].x_off, 1);
        acc_pattern(J);
        if (nnz + J->n_touched > cap) {
            int *p;
            cap = 2 * (nnz + J->n_touched) + 16;
            p = lb__realloc(sys->ctx, J->col, (size_t)cap * sizeof *p);
            if (!p) {
                return LB_ERR_NOMEM;
            }
            J->col = p;
        }
        memcpy(J->col + nnz, J->touched, (size_t)J->n_touched * sizeof *J->col);
        nnz += J->n_touched;
        J->row_ptr[row + 1] = nnz;
    }
    J->pat.n = n;
    J->pat.nnz = nnz;
    J->pat.row_ptr = J->row_ptr;
    return LB_OK;
}

/* Move the final patterns out of scratch into pmem (signal patterns compacted), with room for
 * their values. */
static lb_status keep_patterns(lb_context *ctx, const lb_system *sys, lb_jac *J)
{
    lb_carve c = {NULL, 0, 0};
    size_t nsp = 0;
    int *spool, *col, pos = 0;
    for (size_t s = 0; s < sys->n_signals; s++) {
        nsp += (size_t)J->slen[s];
    }
    for (int pass = 0; pass < 2; pass++) {
        spool = lb__carve(&c, nsp, sizeof(int), sizeof(int));
        col = lb__carve(&c, (size_t)J->pat.nnz, sizeof(int), sizeof(int));
        J->sval = lb__carve(&c, nsp, sizeof(double), sizeof(double));
        if (pass == 0) {
            if (c.overflow || !(J->pmem = lb__alloc(ctx, c.used + 64))) {
                return LB_ERR_NOMEM;
            }
            J->bytes += c.used + 64;
            c.base = (unsigned char *)(((uintptr_t)J->pmem + 63) & ~(uintptr_t)63);
            c.used = 0;
        }
    }
    for (size_t s = 0; s < sys->n_signals; s++) {
        memcpy(spool + pos, J->spool + J->sstart[s], (size_t)J->slen[s] * sizeof *spool);
        J->sstart[s] = pos;
        pos += J->slen[s];
    }
    memcpy(col, J->col, (size_t)J->pat.nnz * sizeof *col);
    lb__free(ctx, J->spool);
    lb__free(ctx, J->col);
    J->spool = spool;
    J->col = col;
    J->pat.col = col;
    J->scratch = 0;
    return LB_OK;
}

lb_status lb__run_jacobian_attach(run *r, lb_ode *ode)
{
    const lb_system *sys = r->sys;
    lb_context *ctx = sys->ctx;
    const size_t head = (sizeof(lb_jac) + 63) & ~(size_t)63;
    lb_carve c = {NULL, 0, 0};
    lb_jac probe, *J;
    jac_sizes z;
    void *mem;
    lb_status st = LB_OK;
    if (sys->n_x == 0) {
        return LB_OK; /* nothing to iterate on */
    }
    jac_sizes_of(sys, &z);
    memset(&probe, 0, sizeof probe);
    jac_layout(&probe, &c, sys, &z);
    mem = c.overflow ? NULL : lb__alloc(ctx, head + c.used + 64);
    if (!mem) {
        return LB_ERR_NOMEM;
    }
    J = r->jac = mem;
    J->mem = mem;
    J->bytes = head + c.used + 64;
    J->scratch = 1;
    c.base = (unsigned char *)(((uintptr_t)mem + head + 63) & ~(uintptr_t)63);
    c.used = 0;
    jac_layout(J, &c, sys, &z);
    jac_fill(sys, J);
    /* Patterns grow monotonically: repeat the walk until it adds nothing (once more than the
     * first pass only when a block is emitted twice in the order). */
    for (int pass = 0; st == LB_OK && (pass == 0 || J->changed); pass++) {
        J->changed = 0;
        st = walk_outputs(J, sys, 1);
    }
    if (st == LB_OK) {
        st = state_pattern(r, J);
    }
    if (st == LB_OK) {
        st = keep_patterns(ctx, sys, J);
    }
    if (st != LB_OK) {
        lb__run_jacobian_free(r);
        return st;
    }
    ode->jac = lb__run_jacobian;
    ode->jac_pattern = &J->pat;
    return LB_OK;
}

size_t lb__run_jacobian_bytes(const run *r)
{
    return r->jac ? r->jac->bytes : 0;
}

int lb__run_jacobian(void *user, double t, const double *x, double *vals)
{
    run *r = user;
    lb_jac *J = r->jac;
    const lb_system *sys = r->sys;
    lb_status st;
    int rc;
    /* The blocks' partials read their inputs: bring the signals to (t, x) first. */
    if (x != r->x) {
        memcpy(r->x, x, sys->n_x * sizeof *x);
    }
    rc = lb__run_eval_minor(r, t);
    if (rc == 0 && r->live) {
        rc = live_modes(r, J, t);
    }
    if (rc == 0) {
        rc = block_partials(r, J, t);
    }
    if (r->live) {
        memcpy(r->mode, J->mode_keep, sys->n_mode * sizeof *r->mode);
    }
    if (rc != 0) {
        return rc;
    }
    st = walk_outputs(J, sys, 0);
    if (st != LB_OK) {
        return 1; /* a singular loop linearization: a smaller step may get past it */
    }
    for (int row = 0; row < (int)sys->n_x; row++) {
        int b = J->xblk[row];
        state_terms(J, sys, b, row - (int)sys->insts[b].x_off, 0);
        acc_store(J, J->col + J->row_ptr[row], J->row_ptr[row + 1] - J->row_ptr[row],
                  vals + J->row_ptr[row]);
    }
    return 0;
}
