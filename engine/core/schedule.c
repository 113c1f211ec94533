/*
 * The compiled schedule of a run's right-hand-side evaluations: what lb__run_eval_minor and
 * the solver's rhs do, flattened once per run from the call lists (calls.c).
 *
 * Blocks whose type offers "lb.packed" (limber/extensions.h) are grouped: one kernel call per
 * group, on integer offsets into the run's arenas and on values packed structure-of-arrays, so
 * an evaluation does not chase a view, a port array and a work pointer per block. Two kinds of
 * group:
 *   - blocks whose outputs depend on no input (a strictly proper transfer function) may be
 *     computed anywhere before their first reader, so all of them that share a kernel become
 *     one group, placed where its inputs are final when that is before its first reader (then
 *     outputs and derivatives go in one call), else at the front with the derivatives after
 *     every output. This is what makes the chain of sections one call whatever order the names
 *     give the sort;
 *   - blocks with feedthrough keep their place; consecutive ones with one kernel share a call.
 * Every other block is called as before (fused and batched as calls.c decided). Derivatives
 * not fused into the output pass come after it, grouped too; when the outputs are already
 * those of the last major step, one call per kernel computes every packed block's derivatives.
 *
 * Moving an output earlier changes no number: outputs are pure functions of the states and
 * time (and of inputs the move respects). The kernels compute the same expressions, in the
 * same order, as the blocks' own callbacks.
 */
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/run.h"
#include "limber/extensions.h"

enum { OP_CALL = 0, OP_LOOP, OP_PACKED };
enum { DO_OUT = 1, DO_DERIV = 2, DO_BOTH = 3 };

typedef struct sched_op {
    int kind;
    int what;                            /* OP_PACKED: DO_OUT, DO_DERIV or DO_BOTH */
    call c;                              /* OP_CALL, OP_LOOP: the call as calls.c made it */
    const lb_ext_output_derivatives *fx; /* OP_CALL: the fused call's extension, for batches */
    const lb_ext_packed *ext;
    lb_status (*kernel)(const lb_packed *p);
    lb_packed p;
    int *blk;      /* OP_PACKED: the p.n blocks */
    double *param; /* storage behind p.param, shared by the ops of one group */
} sched_op;

struct lb_schedule {
    sched_op *minor, *deriv, *deriv_all;
    int n_minor, n_deriv, n_deriv_all;
    int packed; /* the blocks' values are in the ops (done at the first evaluation, after init) */
    lb_block **batch_views;
    void **mem; /* every allocation behind the ops */
    int n_mem, cap_mem;
};

/* What puts blocks into one kernel call. */
typedef struct pkey {
    const lb_ext_packed *ext;
    int kernel, n_param, n_in, n_out, n_x, nonft;
} pkey;

static void *sched_alloc(run *r, struct lb_schedule *s, size_t bytes)
{
    void *p;
    if (s->n_mem == s->cap_mem) {
        int cap = s->cap_mem ? 2 * s->cap_mem : 16;
        void **m = lb__realloc(r->sys->ctx, s->mem, (size_t)cap * sizeof *m);
        if (!m) {
            return NULL;
        }
        s->mem = m;
        s->cap_mem = cap;
    }
    p = lb__alloc(r->sys->ctx, bytes ? bytes : 1);
    if (p) {
        s->mem[s->n_mem++] = p;
    }
    return p;
}

void lb__schedule_free(run *r)
{
    struct lb_schedule *s = r->sched;
    if (!s) {
        return;
    }
    for (int k = 0; k < s->n_mem; k++) {
        lb__free(r->sys->ctx, s->mem[k]);
    }
    lb__free(r->sys->ctx, s->mem);
    lb__free(r->sys->ctx, s);
    r->sched = NULL;
}

/* The block's packed kernel, or NULL: it is called the ordinary way. */
static const lb_ext_packed *packed_ext(run *r, int b, pkey *key)
{
    const lb_inst *in = &r->sys->insts[b];
    const lb_block *v = &r->views[b];
    const lb_ext_packed *e;
    lb_packed_plan pl = {sizeof pl, -1, 0};
    if (!in->type->extension || in->rate != LB_RATE_CONT) {
        return NULL;
    }
    e = in->type->extension(LB_EXT_PACKED);
    if (!e || e->struct_size < sizeof *e || !e->plan || !e->pack || !e->output ||
        (in->n_x > 0 && !e->derivatives)) {
        return NULL;
    }
    if (e->plan(v, &pl) != LB_OK || pl.kernel < 0 || pl.n_param < 0) {
        return NULL;
    }
    /* Offsets are ints; inputs outside the signal arena (a loop's guess) are not packed. */
    for (int i = 0; i < in->n_in; i++) {
        if (v->u[i] < r->sig || v->u[i] >= r->sig + r->sys->n_signals) {
            return NULL;
        }
    }
    *key = (pkey){e, pl.kernel, pl.n_param, in->n_in, in->n_out, in->n_x, 1};
    for (int i = 0; i < in->n_out * in->n_in; i++) {
        key->nonft &= !in->ft[i];
    }
    return e;
}

static int same_key(const pkey *a, const pkey *b)
{
    return a->ext == b->ext && a->kernel == b->kernel && a->n_param == b->n_param &&
           a->n_in == b->n_in && a->n_out == b->n_out && a->n_x == b->n_x && a->nonft == b->nonft;
}

/* A packed op over blocks[0..n-1]: offsets filled now, values packed at the first evaluation
 * into param (shared when param is given). */
static int packed_op(run *r, struct lb_schedule *s, sched_op *op, const pkey *key,
                     const int *blocks, int n, double *param)
{
    const lb_system *sys = r->sys;
    int ni = key->n_in, no = key->n_out;
    int *mem = sched_alloc(r, s, (size_t)(n * (2 + ni + no)) * sizeof(int));
    if (!mem) {
        return -1;
    }
    if (!param) {
        param = sched_alloc(r, s, (size_t)(n * key->n_param) * sizeof(double));
        if (!param) {
            return -1;
        }
    }
    *op = (sched_op){.kind = OP_PACKED, .ext = key->ext, .blk = mem, .param = param};
    op->p = (lb_packed){.struct_size = sizeof op->p,
                        .kernel = key->kernel,
                        .n = n,
                        .n_param = key->n_param,
                        .sig = r->sig,
                        .x = r->x,
                        .dx = r->dx,
                        .param = param};
    {
        int *x_off = mem + n, *u_off = x_off + n, *y_off = u_off + n * ni;
        for (int k = 0; k < n; k++) {
            const lb_inst *in = &sys->insts[blocks[k]];
            op->blk[k] = blocks[k];
            x_off[k] = (int)in->x_off;
            for (int i = 0; i < ni; i++) {
                u_off[i * n + k] = (int)(r->views[blocks[k]].u[i] - r->sig);
            }
            for (int o = 0; o < no; o++) {
                y_off[o * n + k] = (int)in->y_off[o];
            }
        }
        op->p.x_off = x_off;
        op->p.u_off = u_off;
        op->p.y_off = y_off;
        op->p.x_step = key->n_x;
        op->p.y_step = n > 1 && no > 0 ? y_off[1] - y_off[0] : 1;
        for (int k = 0; k < n; k++) {
            if (x_off[k] != x_off[0] + k * key->n_x) {
                op->p.x_step = 0;
            }
            for (int o = 0; o < no; o++) {
                if (y_off[o * n + k] != y_off[o * n] + k * op->p.y_step) {
                    op->p.y_step = 0;
                }
            }
        }
        if (op->p.y_step < 0) {
            op->p.y_step = 0;
        }
        op->p.u_chain = ni > 0 && no > 0;
        for (int k = 1; k < n; k++) {
            op->p.u_chain &= u_off[k] == y_off[k - 1];
        }
    }
    return 0;
}

static void set_what(sched_op *op, int what)
{
    op->what = what;
    op->kernel = what == DO_BOTH  ? op->ext->output_derivatives
                 : what == DO_OUT ? op->ext->output
                                  : op->ext->derivatives;
}

/* Merge runs of consecutive fused calls of one type that offers a batch entry point (as
 * calls.c does for cont). */
static void batch_calls(struct lb_schedule *s)
{
    int out = 0, used = 0;
    for (int k = 0; k < s->n_minor;) {
        const sched_op *a = &s->minor[k];
        const lb_ext_output_derivatives *e = a->kind == OP_CALL ? a->fx : NULL;
        int len = 1;
        if (e && e->struct_size >= sizeof *e && e->output_derivatives_n) {
            while (k + len < s->n_minor && s->minor[k + len].kind == OP_CALL &&
                   s->minor[k + len].fx == e) {
                len++;
            }
        }
        s->minor[out] = s->minor[k];
        if (len > 1) {
            call *c = &s->minor[out].c;
            c->fn_n = e->output_derivatives_n;
            c->batch = s->batch_views + used;
            c->n_batch = len;
            for (int j = 0; j < len; j++) {
                s->batch_views[used++] = s->minor[k + j].c.v;
            }
        }
        out++;
        k += len;
    }
    s->n_minor = out;
}

/* Scratch of the build, per cont entry (ce), per block (bl) or per group (gr). */
typedef struct build {
    pkey *key;   /* ce: valid where packed */
    int *packed; /* ce: goes through a kernel */
    int *occ;    /* bl: entries of cont that call it */
    int *pkb;    /* bl: its packed cont entry, -1 */
    int *group;  /* bl: its hoisted group, -1 */
    int *lastb;  /* bl: the last base entry that computes it, -1 */
    int *done;   /* bl: outputs final at this point of the walk */
    int *fused;  /* bl: calls.c fused its derivatives into its output call */
    int *list;   /* bl: scratch, the blocks of one op */
    int *gfirst; /* gr: the cont entry that opened the group */
    int *place;  /* gr: the base entry it goes before (nb: after the last) */
    int *ready;  /* gr: the first base entry after which its inputs are final */
    int *base;   /* ce: the entries that keep their place, in order */
    int *taken;  /* ce: already in a derivative op of deriv_all */
    int nb, ng;
} build;

static int *scratch(run *r, size_t n, int fill)
{
    int *p = lb__alloc(r->sys->ctx, (n + 1) * sizeof *p);
    for (size_t i = 0; p && fill && i < n; i++) {
        p[i] = fill;
    }
    return p;
}

static void build_free(run *r, build *bd)
{
    lb_context *ctx = r->sys->ctx;
    int **a[] = {&bd->packed, &bd->occ,   &bd->pkb,  &bd->group,  &bd->lastb,
                 &bd->done,   &bd->fused, &bd->list, &bd->gfirst, &bd->place,
                 &bd->ready,  &bd->base,  &bd->taken};
    for (size_t k = 0; k < sizeof a / sizeof a[0]; k++) {
        lb__free(ctx, *a[k]);
    }
    lb__free(ctx, bd->key);
}

static int build_alloc(run *r, build *bd)
{
    size_t nc = (size_t)r->n_cont, ni = (size_t)r->sys->n_insts;
    bd->key = lb__alloc(r->sys->ctx, (nc + 1) * sizeof *bd->key);
    bd->packed = scratch(r, nc, 0);
    bd->occ = scratch(r, ni, 0);
    bd->pkb = scratch(r, ni, -1);
    bd->group = scratch(r, ni, -1);
    bd->lastb = scratch(r, ni, -1);
    bd->done = scratch(r, ni, 0);
    bd->fused = scratch(r, ni, 0);
    bd->list = scratch(r, ni, 0);
    bd->gfirst = scratch(r, nc, 0);
    bd->place = scratch(r, nc, 0);
    bd->ready = scratch(r, nc, 0);
    bd->base = scratch(r, nc, 0);
    bd->taken = scratch(r, nc, 0);
    return bd->key && bd->packed && bd->occ && bd->pkb && bd->group && bd->lastb && bd->done &&
                   bd->fused && bd->list && bd->gfirst && bd->place && bd->ready && bd->base &&
                   bd->taken
               ? 0
               : -1;
}

/* The block's outputs depend on no input. */
static int state_only(const run *r, int b)
{
    const lb_inst *in = &r->sys->insts[b];
    for (int i = 0; i < in->n_out * in->n_in; i++) {
        if (in->ft[i]) {
            return 0;
        }
    }
    return 1;
}

/* Which entries are packed, the hoisted groups, and the entries that keep their place. */
static void classify(run *r, build *bd, const lb_ext_output_derivatives *const *ext)
{
    for (int k = 0; k < r->n_cont; k++) {
        if (!r->cont[k].loop1) {
            bd->occ[r->cont[k].blk]++;
            bd->fused[r->cont[k].blk] |= ext[k] != NULL;
        }
    }
    for (int k = 0; k < r->n_cont; k++) {
        const call *c = &r->cont[k];
        bd->packed[k] = !c->loop1 && !c->inject && bd->occ[c->blk] == 1 &&
                        packed_ext(r, c->blk, &bd->key[k]) != NULL;
        /* Ordinary calls that read nothing computed in this pass (a source; a block without
         * feedthrough called for its outputs alone) go first, so the groups that read them can
         * be placed early. */
        if (!bd->packed[k] && !c->loop1 && bd->occ[c->blk] == 1 && state_only(r, c->blk) &&
            (ext[k] == NULL || r->sys->insts[c->blk].n_in == 0)) {
            bd->base[bd->nb++] = k;
            bd->packed[k] = -1; /* placed; an ordinary call */
        }
    }
    for (int k = 0; k < r->n_cont; k++) {
        const call *c = &r->cont[k];
        int b = c->blk, g = 0;
        if (bd->packed[k] < 0) {
            bd->packed[k] = 0;
            continue;
        }
        if (!bd->packed[k] || !bd->key[k].nonft) {
            bd->base[bd->nb++] = k;
            if (bd->packed[k]) {
                bd->pkb[b] = k;
            }
            continue;
        }
        bd->pkb[b] = k;
        while (g < bd->ng && !same_key(&bd->key[bd->gfirst[g]], &bd->key[k])) {
            g++;
        }
        if (g == bd->ng) {
            bd->gfirst[bd->ng++] = k;
        }
        bd->group[b] = g;
    }
}

typedef struct need_ctx {
    build *bd;
    int at;
} need_ctx;

static void note_reader(void *user, int src)
{
    need_ctx *nc = user;
    int g = nc->bd->group[src];
    if (g >= 0 && nc->at < nc->bd->place[g]) {
        nc->bd->place[g] = nc->at;
    }
}

/* Call fn(user, source block) for every input of the blocks cont entry c computes. */
static void for_sources(const run *r, const call *c, void (*fn)(void *, int), void *user)
{
    const lb_system *sys = r->sys;
    if (c->loop1) {
        const lb_loop *L = &sys->loops[c->loop1 - 1];
        for (int j = 0; j < L->n_blocks; j++) {
            const lb_inst *in = &sys->insts[L->blocks[j]];
            for (int i = 0; i < in->n_in; i++) {
                fn(user, in->in_src[i].blk);
            }
        }
        return;
    }
    for (int i = 0; i < sys->insts[c->blk].n_in; i++) {
        fn(user, sys->insts[c->blk].in_src[i].blk);
    }
}

/* Each hoisted group goes right after the last entry its inputs need, or before its first
 * reader when that comes earlier (its derivatives then wait for the end). */
static void place_groups(run *r, build *bd)
{
    const lb_system *sys = r->sys;
    for (int i = 0; i < bd->nb; i++) {
        const call *c = &r->cont[bd->base[i]];
        if (c->loop1) {
            const lb_loop *L = &sys->loops[c->loop1 - 1];
            for (int j = 0; j < L->n_blocks; j++) {
                bd->lastb[L->blocks[j]] = i;
            }
        } else {
            bd->lastb[c->blk] = i;
        }
    }
    for (int g = 0; g < bd->ng; g++) {
        bd->place[g] = bd->nb;
    }
    for (int i = 0; i < bd->nb; i++) {
        need_ctx nc = {bd, i};
        for_sources(r, &r->cont[bd->base[i]], note_reader, &nc);
    }
    for (int k = 0; k < r->n_cont; k++) {
        const lb_inst *in;
        int g = r->cont[k].loop1 ? -1 : bd->group[r->cont[k].blk];
        if (g < 0 || bd->pkb[r->cont[k].blk] != k) {
            continue;
        }
        in = &sys->insts[r->cont[k].blk];
        for (int i = 0; i < in->n_in; i++) {
            int src = in->in_src[i].blk;
            if (bd->group[src] < 0 && bd->lastb[src] + 1 > bd->ready[g]) {
                bd->ready[g] = bd->lastb[src] + 1;
            }
        }
    }
    for (int g = 0; g < bd->ng; g++) {
        if (bd->ready[g] < bd->place[g]) {
            bd->place[g] = bd->ready[g];
        }
    }
}

/* Fusion of a packed op, decided by walking the final order: ordered when every input is final
 * before its block, and outputs with derivatives in one call when every input is final after
 * the op's outputs. Otherwise the derivatives are deferred to s->deriv. */
static void walk_packed(run *r, struct lb_schedule *s, build *bd, sched_op *op)
{
    const lb_system *sys = r->sys;
    int ordered = 1, ready = 1;
    for (int k = 0; k < op->p.n; k++) {
        const lb_inst *in = &sys->insts[op->blk[k]];
        for (int i = 0; i < in->n_in; i++) {
            ordered &= bd->done[in->in_src[i].blk];
        }
        bd->done[op->blk[k]] = 1;
    }
    for (int k = 0; k < op->p.n; k++) {
        const lb_inst *in = &sys->insts[op->blk[k]];
        for (int i = 0; i < in->n_in; i++) {
            ready &= bd->done[in->in_src[i].blk];
        }
    }
    if (sys->insts[op->blk[0]].n_x == 0) {
        set_what(op, DO_OUT);
    } else if (ready && op->ext->output_derivatives) {
        set_what(op, DO_BOTH);
        op->p.ordered = ordered;
    } else {
        set_what(op, DO_OUT);
        s->deriv[s->n_deriv] = *op;
        set_what(&s->deriv[s->n_deriv++], DO_DERIV);
    }
}

static void walk(run *r, struct lb_schedule *s, build *bd)
{
    const lb_system *sys = r->sys;
    for (int b = 0; b < sys->n_insts; b++) {
        bd->done[b] = sys->insts[b].rate != LB_RATE_CONT; /* held, or computed at init */
    }
    for (int k = 0; k < s->n_minor; k++) {
        sched_op *op = &s->minor[k];
        if (op->kind == OP_PACKED) {
            walk_packed(r, s, bd, op);
        } else if (op->kind == OP_LOOP) {
            const lb_loop *L = &sys->loops[op->c.loop1 - 1];
            for (int j = 0; j < L->n_blocks; j++) {
                bd->done[L->blocks[j]] = 1;
            }
        } else {
            bd->done[op->c.blk] = 1;
        }
    }
}

/* Order a hoisted group's blocks list[0..n-1] so that a block comes after the members it reads
 * (Kahn's algorithm on the edges inside the group), members on a cycle last in their old
 * order: then the fused call can finish block by block whatever order the sort left them in.
 * Without memory the order stays (the walk then finds it unordered). */
static void order_group(run *r, build *bd, int g, int *list, int n)
{
    const lb_system *sys = r->sys;
    lb_context *ctx = sys->ctx;
    int n_edge = 0, head = 0, tail = 0;
    int *indeg = scratch(r, (size_t)n, 0), *start = scratch(r, (size_t)n + 1, 0);
    int *queue = scratch(r, (size_t)n, 0), *adj = NULL;
    for (int k = 0; k < n; k++) {
        bd->done[list[k]] = k; /* scratch until the walk: position in list */
        n_edge += sys->insts[list[k]].n_in;
    }
    adj = scratch(r, (size_t)n_edge, 0);
    if (!indeg || !start || !queue || !adj) {
        goto out;
    }
    for (int k = 0; k < n; k++) {
        const lb_inst *in = &sys->insts[list[k]];
        for (int i = 0; i < in->n_in; i++) {
            if (bd->group[in->in_src[i].blk] == g) {
                start[bd->done[in->in_src[i].blk] + 1]++;
                indeg[k]++;
            }
        }
    }
    for (int k = 0; k < n; k++) {
        start[k + 1] += start[k];
    }
    for (int k = 0; k < n; k++) {
        const lb_inst *in = &sys->insts[list[k]];
        for (int i = 0; i < in->n_in; i++) {
            if (bd->group[in->in_src[i].blk] == g) {
                int from = bd->done[in->in_src[i].blk];
                adj[start[from] + queue[from]++] = k; /* queue counts the edges placed so far */
            }
        }
    }
    for (int k = 0; k < n; k++) {
        if (indeg[k] == 0) {
            queue[tail++] = k;
        }
    }
    while (head < tail) {
        int k = queue[head++];
        for (int e = start[k]; e < start[k + 1]; e++) {
            if (--indeg[adj[e]] == 0) {
                queue[tail++] = adj[e];
            }
        }
    }
    for (int k = 0; k < n && tail < n; k++) {
        if (indeg[k] > 0) {
            queue[tail++] = k; /* on a cycle */
        }
    }
    for (int k = 0; k < n; k++) {
        indeg[k] = list[queue[k]];
    }
    memcpy(list, indeg, (size_t)n * sizeof *list);
out:
    lb__free(ctx, indeg);
    lb__free(ctx, start);
    lb__free(ctx, queue);
    lb__free(ctx, adj);
}

/* The output pass: groups where place_groups put them, the other entries in order, with
 * consecutive packed entries of one kernel merged. */
static int order_minor(run *r, struct lb_schedule *s, build *bd,
                       const lb_ext_output_derivatives *const *ext)
{
    for (int i = 0; i <= bd->nb; i++) {
        for (int g = 0; g < bd->ng; g++) {
            int n = 0;
            if (bd->place[g] != i) {
                continue;
            }
            for (int k = 0; k < r->n_cont; k++) {
                if (bd->packed[k] && !r->cont[k].loop1 && bd->group[r->cont[k].blk] == g) {
                    bd->list[n++] = r->cont[k].blk;
                }
            }
            order_group(r, bd, g, bd->list, n);
            if (packed_op(r, s, &s->minor[s->n_minor++], &bd->key[bd->gfirst[g]], bd->list, n,
                          NULL) != 0) {
                return -1;
            }
        }
        if (i == bd->nb) {
            break;
        }
        if (bd->packed[bd->base[i]]) {
            const pkey *key = &bd->key[bd->base[i]];
            int n = 0, j = i;
            for (; j < bd->nb && bd->packed[bd->base[j]] && same_key(&bd->key[bd->base[j]], key);
                 j++) {
                int before = 0; /* a group placed before entry j ends the run */
                for (int g = 0; j > i && g < bd->ng; g++) {
                    before |= bd->place[g] == j;
                }
                if (before) {
                    break;
                }
                bd->list[n++] = r->cont[bd->base[j]].blk;
            }
            if (packed_op(r, s, &s->minor[s->n_minor++], key, bd->list, n, NULL) != 0) {
                return -1;
            }
            i = j - 1;
            continue;
        }
        s->minor[s->n_minor++] = (sched_op){.kind = r->cont[bd->base[i]].loop1 ? OP_LOOP : OP_CALL,
                                            .what = DO_OUT,
                                            .c = r->cont[bd->base[i]],
                                            .fx = ext[bd->base[i]]};
    }
    return 0;
}

static int by_index(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

/* Derivatives: after the output pass (those it left), and all of them (when the outputs are
 * those of the last major step): one op per kernel over every packed block with states. */
static int order_derivs(run *r, struct lb_schedule *s, build *bd)
{
    const lb_system *sys = r->sys;
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        call c = {.fn = in->type->derivatives, .v = &r->views[b], .blk = b, .rate = in->rate};
        if (in->n_x == 0 || bd->pkb[b] >= 0) {
            continue;
        }
        s->deriv_all[s->n_deriv_all++] = (sched_op){.kind = OP_CALL, .what = DO_DERIV, .c = c};
        if (!bd->fused[b]) {
            s->deriv[s->n_deriv++] = (sched_op){.kind = OP_CALL, .what = DO_DERIV, .c = c};
        }
    }
    for (int k = 0; k < r->n_cont; k++) {
        int n = 0;
        sched_op *op;
        if (!bd->packed[k] || bd->taken[k] || bd->key[k].n_x == 0) {
            continue;
        }
        for (int j = k; j < r->n_cont; j++) {
            if (bd->packed[j] && !bd->taken[j] && same_key(&bd->key[j], &bd->key[k])) {
                bd->taken[j] = 1;
                bd->list[n++] = r->cont[j].blk;
            }
        }
        /* Each block's derivatives read only its states and the signals, so the order is
         * free: the blocks' own (their states' and outputs' layout, compile.c), so that a
         * kernel finds the states contiguous whatever order the names gave the sort. */
        qsort(bd->list, (size_t)n, sizeof *bd->list, by_index);
        op = &s->deriv_all[s->n_deriv_all++];
        if (packed_op(r, s, op, &bd->key[k], bd->list, n, NULL) != 0) {
            return -1;
        }
        set_what(op, DO_DERIV);
    }
    return 0;
}

void lb__schedule_build(run *r, const lb_ext_output_derivatives *const *ext)
{
    const lb_system *sys = r->sys;
    struct lb_schedule *s;
    build bd;
    size_t nops = (size_t)(r->n_cont + sys->n_insts) + 1;
    int ok;
    if (sys->n_signals > INT_MAX / 2 || sys->n_x > INT_MAX / 2) {
        return; /* offsets would not fit the kernels' ints: walk the call lists */
    }
    memset(&bd, 0, sizeof bd);
    s = lb__alloc(sys->ctx, sizeof *s);
    if (!s) {
        return;
    }
    r->sched = s;
    ok = build_alloc(r, &bd) == 0;
    if (ok) {
        s->minor = sched_alloc(r, s, 3 * nops * sizeof *s->minor); /* then deriv, see below */
        s->deriv = sched_alloc(r, s, 2 * nops * sizeof *s->deriv);
        s->deriv_all = sched_alloc(r, s, nops * sizeof *s->deriv_all);
        s->batch_views = sched_alloc(r, s, nops * sizeof *s->batch_views);
        ok = s->minor && s->deriv && s->deriv_all && s->batch_views;
    }
    if (ok) {
        classify(r, &bd, ext);
        place_groups(r, &bd);
        ok = order_minor(r, s, &bd, ext) == 0;
    }
    if (ok) {
        walk(r, s, &bd);
        ok = order_derivs(r, s, &bd) == 0;
    }
    if (ok) {
        /* The derivatives right after the outputs: a right-hand side walks one list. */
        batch_calls(s);
        memcpy(s->minor + s->n_minor, s->deriv, (size_t)s->n_deriv * sizeof *s->deriv);
        s->deriv = s->minor + s->n_minor;
    }
    build_free(r, &bd);
    if (!ok) {
        lb__schedule_free(r); /* an optimization: without memory, do without it */
    }
}

/* ---- running it ---------------------------------------------------------------------------- */

/* The values the kernels read, packed once the blocks have had init (at the first
 * evaluation). */
static void pack_all(run *r, struct lb_schedule *s)
{
    sched_op *lists[3] = {s->minor, s->deriv, s->deriv_all};
    int counts[3] = {s->n_minor, s->n_deriv, s->n_deriv_all};
    for (int l = 0; l < 3; l++) {
        for (int k = 0; k < counts[l]; k++) {
            sched_op *op = &lists[l][k];
            for (int j = 0; op->kind == OP_PACKED && j < op->p.n; j++) {
                op->ext->pack(&r->views[op->blk[j]], op->param + j, op->p.n);
            }
        }
    }
    s->packed = 1;
}

static int failed(run *r, int b, lb_status st, const char *what, double t)
{
    return lb__run_call_failed(r, b, st, what, t);
}

/* A kernel failed: find the block by calling the blocks' own callbacks (pure) one by one. */
static int packed_failed(run *r, const sched_op *op, lb_status st, double t)
{
    for (int want = DO_OUT; want <= DO_DERIV; want++) {
        for (int k = 0; (op->what & want) && k < op->p.n; k++) {
            lb_block *v = &r->views[op->blk[k]];
            lb_status sk;
            v->t = t;
            sk = want == DO_OUT ? v->type->output(v) : v->type->derivatives(v);
            if (sk != LB_OK) {
                return failed(r, op->blk[k], sk, want == DO_OUT ? "outputs" : "derivatives", t);
            }
        }
    }
    return failed(r, op->blk[0], st, op->what & DO_OUT ? "outputs" : "derivatives", t);
}

static int run_ops(run *r, sched_op *op, const sched_op *end, double t)
{
    for (; op < end; op++) {
        lb_status st;
        if (op->kind == OP_PACKED) {
            op->p.t = t;
            st = op->kernel(&op->p);
            if (st != LB_OK) {
                return packed_failed(r, op, st, t);
            }
            continue;
        }
        if (op->kind == OP_LOOP) {
            int rc = lb__run_solve_loop(r, op->c.loop1 - 1, t);
            if (rc != 0) {
                return rc;
            }
            continue;
        }
        if (op->c.fn_n) {
            st = op->c.fn_n(op->c.batch, op->c.n_batch, t);
            if (st != LB_OK) {
                return lb__run_batch_failed(r, &op->c, st, t);
            }
            continue;
        }
        op->c.v->t = t;
        st = op->c.fn(op->c.v);
        if (st != LB_OK) {
            return failed(r, op->c.blk, st, op->what == DO_DERIV ? "derivatives" : "outputs", t);
        }
        if (op->c.inject) {
            lb__run_add_injection(r);
        }
    }
    return 0;
}

int lb__schedule_minor(run *r, double t)
{
    struct lb_schedule *s = r->sched;
    if (!s->packed) {
        pack_all(r, s);
    }
    return run_ops(r, s->minor, s->minor + s->n_minor, t);
}

int lb__schedule_rhs(run *r, double t, int reuse)
{
    struct lb_schedule *s = r->sched;
    if (!s->packed) {
        pack_all(r, s);
    }
    if (reuse) {
        return run_ops(r, s->deriv_all, s->deriv_all + s->n_deriv_all, t);
    }
    return run_ops(r, s->minor, s->deriv + s->n_deriv, t); /* deriv follows minor */
}
