/*
 * Sorting by port-level feedthrough.
 *
 * The graph's nodes are block outputs; output (A, o) points at output (B, k) when (A, o) drives
 * an input i of B and B declares that k depends directly on i. A block output that does not
 * depend on an input is not held back by it, so a loop closed through a non-feedthrough port is
 * not an algebraic loop even when the same block has other, feedthrough, outputs.
 *
 * The topological order of output nodes becomes an emission list of outputs() calls: a block is
 * called again when a later output of it needs inputs that were not ready at its previous call.
 * Ties are broken by data flow (see "the order" below) and only then by block path, so the
 * order depends neither on the order of the file nor, where the data flow decides, on names.
 * Strongly connected components (Tarjan) are the algebraic loops. Everything here is
 * O(n log n) in the number of blocks and connections, except tearing inside one loop.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/engine.h"

typedef struct graph {
    int n;     /* nodes */
    int *base; /* first node of each block */
    int *node_blk, *node_port;
    int *adj_off; /* CSR adjacency */
    int *adj;
    int *adj_in; /* input port of the target block that carries each edge */
} graph;

static void graph_free(lb_context *ctx, graph *g)
{
    lb__free(ctx, g->base);
    lb__free(ctx, g->node_blk);
    lb__free(ctx, g->node_port);
    lb__free(ctx, g->adj_off);
    lb__free(ctx, g->adj);
    lb__free(ctx, g->adj_in);
}

static lb_status graph_build(const lb_system *sys, graph *g)
{
    lb_context *ctx = sys->ctx;
    int nb = sys->n_insts;
    int n = 0, m = 0, *fill;
    memset(g, 0, sizeof *g);
    g->base = lb__alloc(ctx, (size_t)(nb + 1) * sizeof(int));
    if (!g->base) {
        return LB_ERR_NOMEM;
    }
    for (int b = 0; b < nb; b++) {
        g->base[b] = n;
        n += sys->insts[b].n_out;
    }
    g->base[nb] = n;
    g->n = n;
    g->node_blk = lb__alloc(ctx, (size_t)(n + 1) * sizeof(int));
    g->node_port = lb__alloc(ctx, (size_t)(n + 1) * sizeof(int));
    g->adj_off = lb__alloc(ctx, (size_t)(n + 1) * sizeof(int));
    if (!g->node_blk || !g->node_port || !g->adj_off) {
        return LB_ERR_NOMEM;
    }
    for (int b = 0; b < nb; b++) {
        for (int o = 0; o < sys->insts[b].n_out; o++) {
            g->node_blk[g->base[b] + o] = b;
            g->node_port[g->base[b] + o] = o;
        }
    }
    /* Count, then fill, the edges. */
    for (int pass = 0; pass < 2; pass++) {
        fill = pass ? lb__alloc(ctx, (size_t)(n + 1) * sizeof(int)) : NULL;
        if (pass && !fill) {
            return LB_ERR_NOMEM;
        }
        for (int b = 0; b < nb; b++) {
            const lb_inst *in = &sys->insts[b];
            for (int i = 0; i < in->n_in; i++) {
                int from = g->base[in->in_src[i].blk] + in->in_src[i].port;
                for (int o = 0; o < in->n_out; o++) {
                    if (!in->ft[o * in->n_in + i]) {
                        continue;
                    }
                    if (!pass) {
                        g->adj_off[from + 1]++;
                        m++;
                    } else {
                        int slot = g->adj_off[from] + fill[from]++;
                        g->adj[slot] = g->base[b] + o;
                        g->adj_in[slot] = i;
                    }
                }
            }
        }
        if (!pass) {
            for (int k = 0; k < n; k++) {
                g->adj_off[k + 1] += g->adj_off[k];
            }
            g->adj = lb__alloc(ctx, (size_t)(m + 1) * sizeof(int));
            g->adj_in = lb__alloc(ctx, (size_t)(m + 1) * sizeof(int));
            if (!g->adj || !g->adj_in) {
                return LB_ERR_NOMEM;
            }
        }
        lb__free(ctx, fill);
    }
    return LB_OK;
}

/* ---- strongly connected components (iterative Tarjan) ----------------------------------- */

typedef struct scc_out {
    int *comp; /* component of each node */
    int n_comp;
    int *size;    /* nodes per component */
    int *mem_off; /* members of component c: mem[mem_off[c] .. mem_off[c + 1]), ascending */
    int *mem;
} scc_out;

/* Member lists of the components, so that nothing below scans every node per component. */
static lb_status scc_members(lb_context *ctx, const graph *g, scc_out *r)
{
    int *fill;
    r->mem_off = lb__alloc(ctx, (size_t)(r->n_comp + 2) * sizeof(int));
    r->mem = lb__alloc(ctx, (size_t)(g->n + 1) * sizeof(int));
    fill = lb__alloc(ctx, (size_t)(r->n_comp + 1) * sizeof(int));
    if (!r->mem_off || !r->mem || !fill) {
        lb__free(ctx, fill);
        return LB_ERR_NOMEM;
    }
    for (int v = 0; v < g->n; v++) {
        r->mem_off[r->comp[v] + 1]++;
    }
    for (int c = 0; c < r->n_comp; c++) {
        r->mem_off[c + 1] += r->mem_off[c];
    }
    for (int v = 0; v < g->n; v++) {
        int c = r->comp[v];
        r->mem[r->mem_off[c] + fill[c]++] = v;
    }
    lb__free(ctx, fill);
    return LB_OK;
}

static void scc_free(lb_context *ctx, scc_out *r)
{
    lb__free(ctx, r->comp);
    lb__free(ctx, r->size);
    lb__free(ctx, r->mem_off);
    lb__free(ctx, r->mem);
}

static lb_status tarjan(lb_context *ctx, const graph *g, scc_out *r)
{
    int n = g->n, index = 0, sp = 0, cp = 0;
    int *idx = lb__alloc(ctx, (size_t)(n + 1) * sizeof(int));
    int *low = lb__alloc(ctx, (size_t)(n + 1) * sizeof(int));
    int *on = lb__alloc(ctx, (size_t)(n + 1) * sizeof(int));
    int *stack = lb__alloc(ctx, (size_t)(n + 1) * sizeof(int));
    int *call = lb__alloc(ctx, (size_t)(n + 1) * sizeof(int));
    int *edge = lb__alloc(ctx, (size_t)(n + 1) * sizeof(int));
    lb_status st = LB_OK;
    r->comp = lb__alloc(ctx, (size_t)(n + 1) * sizeof(int));
    r->size = lb__alloc(ctx, (size_t)(n + 1) * sizeof(int));
    r->n_comp = 0;
    if (!idx || !low || !on || !stack || !call || !edge || !r->comp || !r->size) {
        st = LB_ERR_NOMEM;
        goto done;
    }
    for (int v = 0; v < n; v++) {
        idx[v] = -1;
    }
    for (int root = 0; root < n; root++) {
        if (idx[root] >= 0) {
            continue;
        }
        call[cp] = root;
        edge[cp++] = g->adj_off[root];
        idx[root] = low[root] = index++;
        stack[sp++] = root;
        on[root] = 1;
        while (cp > 0) {
            int v = call[cp - 1];
            if (edge[cp - 1] < g->adj_off[v + 1]) {
                int w = g->adj[edge[cp - 1]++];
                if (idx[w] < 0) {
                    idx[w] = low[w] = index++;
                    stack[sp++] = w;
                    on[w] = 1;
                    call[cp] = w;
                    edge[cp++] = g->adj_off[w];
                } else if (on[w] && idx[w] < low[v]) {
                    low[v] = idx[w];
                }
                continue;
            }
            if (low[v] == idx[v]) {
                int w;
                do {
                    w = stack[--sp];
                    on[w] = 0;
                    r->comp[w] = r->n_comp;
                    r->size[r->n_comp]++;
                } while (w != v);
                r->n_comp++;
            }
            cp--;
            if (cp > 0 && low[v] < low[call[cp - 1]]) {
                low[call[cp - 1]] = low[v];
            }
        }
    }
done:
    lb__free(ctx, idx);
    lb__free(ctx, low);
    lb__free(ctx, on);
    lb__free(ctx, stack);
    lb__free(ctx, call);
    lb__free(ctx, edge);
    return st;
}

static int self_loop(const graph *g, int v)
{
    for (int e = g->adj_off[v]; e < g->adj_off[v + 1]; e++) {
        if (g->adj[e] == v) {
            return 1;
        }
    }
    return 0;
}

/* "a.y -> b.u (-> b.y), ..." for every edge inside component c. */
static void describe_loop(const lb_system *sys, const graph *g, const scc_out *r, int c, char *msg,
                          size_t size)
{
    size_t len = 0;
    msg[0] = 0;
    for (int m = r->mem_off[c]; m < r->mem_off[c + 1] && len < size; m++) {
        int v = r->mem[m];
        for (int e = g->adj_off[v]; e < g->adj_off[v + 1] && len < size; e++) {
            int w = g->adj[e];
            const lb_inst *a = &sys->insts[g->node_blk[v]];
            const lb_inst *b = &sys->insts[g->node_blk[w]];
            char pa[64], pb[64], pc[64];
            if (r->comp[w] != c) {
                continue;
            }
            len += (size_t)snprintf(msg + len, size - len, "%s%s.%s -> %s.%s (-> %s.%s)",
                                    len ? ", " : "", a->path,
                                    lb__port_name(a, 0, g->node_port[v], pa, sizeof pa), b->path,
                                    lb__port_name(b, 1, g->adj_in[e], pb, sizeof pb), b->path,
                                    lb__port_name(b, 0, g->node_port[w], pc, sizeof pc));
        }
    }
}

static void report_loop(const lb_system *sys, const graph *g, const scc_out *r, int c,
                        lb_diag *diag)
{
    char msg[900];
    int first = g->node_blk[r->mem[r->mem_off[c]]];
    describe_loop(sys, g, r, c, msg, sizeof msg);
    lb__inst_error(&sys->insts[first], diag, LB_ERR_MODEL,
                   "algebraic loop: %s; every block on it passes its input straight to its output "
                   "(algebraic_loops=\"error\" refuses it; break the loop with a UnitDelay, an "
                   "Integrator or a block without direct feedthrough)",
                   msg);
}

/* ---- topological order and emission list ------------------------------------------------ */

typedef struct keyed {
    int key, id;
} keyed;

static int keyed_cmp(const void *pa, const void *pb)
{
    const keyed *a = pa, *b = pb;
    return (a->key > b->key) - (a->key < b->key);
}

/* Sort node ids a[0..n) by their (distinct) keys; LB_ERR_NOMEM leaves a unchanged. */
static lb_status sort_by_key(lb_context *ctx, int *a, int n, const int *key)
{
    keyed *t = lb__alloc(ctx, (size_t)(n + 1) * sizeof *t);
    if (!t) {
        return LB_ERR_NOMEM;
    }
    for (int i = 0; i < n; i++) {
        t[i] = (keyed){key[a[i]], a[i]};
    }
    qsort(t, (size_t)n, sizeof *t, keyed_cmp);
    for (int i = 0; i < n; i++) {
        a[i] = t[i].id;
    }
    lb__free(ctx, t);
    return LB_OK;
}

typedef struct path_ref {
    const char *path;
    int blk;
} path_ref;

static int path_cmp(const void *pa, const void *pb)
{
    return strcmp(((const path_ref *)pa)->path, ((const path_ref *)pb)->path);
}

/* rank[b] = position of block b in path order (paths are unique, so the order is total). */
static lb_status rank_blocks(const lb_system *sys, int *rank)
{
    lb_context *ctx = sys->ctx;
    int n = sys->n_insts;
    path_ref *by = lb__alloc(ctx, (size_t)(n + 1) * sizeof *by);
    if (!by) {
        return LB_ERR_NOMEM;
    }
    for (int b = 0; b < n; b++) {
        by[b] = (path_ref){sys->insts[b].path, b};
    }
    qsort(by, (size_t)n, sizeof *by, path_cmp);
    for (int i = 0; i < n; i++) {
        rank[by[i].blk] = i;
    }
    lb__free(ctx, by);
    return LB_OK;
}

/* A binary min-heap of ids keyed by key[id]. */
typedef struct heap {
    int *a, n;
    const int *key; /* id -> sort key */
} heap;

static void heap_push(heap *h, int v)
{
    int i = h->n++;
    h->a[i] = v;
    while (i > 0 && h->key[h->a[(i - 1) / 2]] > h->key[h->a[i]]) {
        int p = (i - 1) / 2, t = h->a[p];
        h->a[p] = h->a[i];
        h->a[i] = t;
        i = p;
    }
}

static int heap_pop(heap *h)
{
    int top = h->a[0], i = 0;
    h->a[0] = h->a[--h->n];
    for (;;) {
        int l = 2 * i + 1, r = l + 1, m = i, t;
        if (l < h->n && h->key[h->a[l]] < h->key[h->a[m]]) {
            m = l;
        }
        if (r < h->n && h->key[h->a[r]] < h->key[h->a[m]]) {
            m = r;
        }
        if (m == i) {
            break;
        }
        t = h->a[m];
        h->a[m] = h->a[i];
        h->a[i] = t;
        i = m;
    }
    return top;
}

/* ---- loops ---------------------------------------------------------------------------- */

/* Is the subgraph of nodes in[] (flags over all nodes), with edges out of tear nodes removed,
 * acyclic? Kahn's algorithm over the members. */
static int acyclic(const graph *g, const int *mem, int n, const unsigned char *tear, int *indeg,
                   int *queue)
{
    int head = 0, tail = 0, done = 0;
    for (int i = 0; i < n; i++) {
        indeg[mem[i]] = 0;
    }
    for (int i = 0; i < n; i++) {
        int v = mem[i];
        if (tear[v] == 2) {
            continue;
        }
        for (int e = g->adj_off[v]; e < g->adj_off[v + 1]; e++) {
            if (tear[g->adj[e]]) {
                indeg[g->adj[e]]++;
            }
        }
    }
    for (int i = 0; i < n; i++) {
        if (indeg[mem[i]] == 0) {
            queue[tail++] = mem[i];
        }
    }
    while (head < tail) {
        int v = queue[head++];
        done++;
        if (tear[v] == 2) {
            continue;
        }
        for (int e = g->adj_off[v]; e < g->adj_off[v + 1]; e++) {
            int w = g->adj[e];
            if (tear[w] && --indeg[w] == 0) {
                queue[tail++] = w;
            }
        }
    }
    return done == n;
}

/* Build loop k from component c: choose tear nodes greedily (most in x out edges inside the
 * component, ties by path order) until the rest is acyclic, then order the pass. flag[v] is 1
 * for members, 2 for tears, 0 outside. */
static lb_status build_loop(lb_system *sys, const graph *g, const scc_out *r, int c, const int *key,
                            lb_loop *L, lb_diag *diag)
{
    lb_context *ctx = sys->ctx;
    int n = r->size[c], *mem = lb__alloc(ctx, (size_t)n * sizeof(int));
    unsigned char *flag = lb__alloc(ctx, (size_t)(g->n + 1));
    int *indeg = lb__alloc(ctx, (size_t)(g->n + 1) * sizeof(int));
    int *queue = lb__alloc(ctx, (size_t)(g->n + 1) * sizeof(int));
    int *ideg = lb__alloc(ctx, (size_t)(g->n + 1) * sizeof(int));
    char msg[900];
    lb_status st = LB_ERR_NOMEM;
    int m = 0;
    memset(L, 0, sizeof *L);
    if (!mem || !flag || !indeg || !queue || !ideg) {
        goto done;
    }
    for (int k = r->mem_off[c]; k < r->mem_off[c + 1]; k++) {
        mem[m++] = r->mem[k];
        flag[r->mem[k]] = 1;
    }
    /* Members in key (path) order, so every choice below is independent of the file order. */
    if (sort_by_key(ctx, mem, n, key) != LB_OK) {
        goto done;
    }
    /* A LoopGuess output is a tear, so the guess it carries is where the solver starts. */
    for (int i = 0; i < n; i++) {
        if (strcmp(sys->insts[g->node_blk[mem[i]]].type->name, "LoopGuess") == 0) {
            flag[mem[i]] = 2;
            L->n_tear++;
        }
    }
    while (!acyclic(g, mem, n, flag, indeg, queue)) {
        int best = -1;
        long best_score = -1;
        for (int i = 0; i < n; i++) {
            int v = mem[i];
            long in = 0, out = 0;
            if (flag[v] == 2) {
                continue;
            }
            for (int e = g->adj_off[v]; e < g->adj_off[v + 1]; e++) {
                out += flag[g->adj[e]] == 1;
            }
            for (int j = 0; j < n; j++) {
                int u = mem[j];
                if (flag[u] != 1) {
                    continue;
                }
                for (int e = g->adj_off[u]; e < g->adj_off[u + 1]; e++) {
                    in += g->adj[e] == v;
                }
            }
            if (in * out > best_score) {
                best_score = in * out;
                best = v;
            }
        }
        flag[best] = 2;
        L->n_tear++;
    }
    /* The pass: members in topological order of the torn graph (queue[] from the last check,
     * which ran on the final tear set), tie-broken by key through the sorted member list. */
    {
        int head = 0, tail = 0;
        for (int i = 0; i < n; i++) {
            ideg[mem[i]] = 0;
        }
        for (int i = 0; i < n; i++) {
            int v = mem[i];
            if (flag[v] == 2) {
                continue;
            }
            for (int e = g->adj_off[v]; e < g->adj_off[v + 1]; e++) {
                if (flag[g->adj[e]]) {
                    ideg[g->adj[e]]++;
                }
            }
        }
        for (int i = 0; i < n; i++) {
            if (ideg[mem[i]] == 0) {
                queue[tail++] = mem[i];
            }
        }
        while (head < tail) {
            int v = queue[head++];
            if (flag[v] == 2) {
                continue;
            }
            for (int e = g->adj_off[v]; e < g->adj_off[v + 1]; e++) {
                int w = g->adj[e];
                if (flag[w] && --ideg[w] == 0) {
                    queue[tail++] = w;
                }
            }
        }
    }
    L->n_steps = n;
    L->step_blk = lb__alloc(sys->ctx, (size_t)n * sizeof(int));
    L->tear = lb__alloc(sys->ctx, (size_t)L->n_tear * sizeof(lb_src));
    L->tear_pos = lb__alloc(sys->ctx, (size_t)L->n_tear * sizeof(int));
    L->blocks = lb__alloc(sys->ctx, (size_t)n * sizeof(int));
    if (!L->step_blk || !L->tear || !L->tear_pos || !L->blocks) {
        goto done;
    }
    {
        int t = 0;
        for (int i = 0; i < n; i++) { /* tears in key order */
            int v = mem[i];
            if (flag[v] == 2) {
                L->tear[t].blk = g->node_blk[v];
                L->tear[t].port = g->node_port[v];
                L->tear_pos[t] = L->width;
                L->width += sys->insts[g->node_blk[v]].out_width[g->node_port[v]];
                t++;
            }
        }
    }
    for (int s = 0; s < n; s++) {
        L->step_blk[s] = g->node_blk[queue[s]];
    }
    for (int i = 0; i < n; i++) {
        int b = g->node_blk[mem[i]], seen = 0;
        for (int j = 0; j < L->n_blocks; j++) {
            seen |= L->blocks[j] == b;
        }
        if (!seen) {
            L->blocks[L->n_blocks++] = b;
        }
    }
    L->rate = sys->insts[L->blocks[0]].rate;
    describe_loop(sys, g, r, c, msg, sizeof msg);
    L->desc = lb__ctx_strdup(ctx, msg);
    if (!L->desc) {
        goto done;
    }
    st = LB_OK;
    for (int j = 1; j < L->n_blocks; j++) {
        if (sys->insts[L->blocks[j]].rate != L->rate) {
            lb__inst_error(&sys->insts[L->blocks[0]], diag, LB_ERR_MODEL,
                           "algebraic loop spans blocks of different sample rates: %s", msg);
            st = LB_ERR_MODEL;
            break;
        }
    }
done:
    lb__free(ctx, mem);
    lb__free(ctx, flag);
    lb__free(ctx, indeg);
    lb__free(ctx, queue);
    lb__free(ctx, ideg);
    return st;
}

/* ---- emission ---------------------------------------------------------------------------- */

typedef struct emitter {
    lb_system *sys;
    const graph *g;
    int *last;  /* per block: position of its last emission, -1 none */
    int *ready; /* per node: emission position that computed it */
} emitter;

static void emit_node(emitter *em, int v)
{
    lb_system *sys = em->sys;
    const graph *g = em->g;
    int b = g->node_blk[v], o = g->node_port[v];
    const lb_inst *in = &sys->insts[b];
    int need = -1;
    for (int i = 0; i < in->n_in; i++) {
        if (in->ft[o * in->n_in + i]) {
            int src = g->base[in->in_src[i].blk] + in->in_src[i].port;
            if (em->ready[src] > need) {
                need = em->ready[src];
            }
        }
    }
    if (em->last[b] < 0 || em->last[b] <= need) {
        em->last[b] = sys->n_order;
        sys->order[sys->n_order++] = b;
    }
    em->ready[v] = em->last[b];
}

static void emit_loop(emitter *em, const scc_out *r, int c, int k)
{
    lb_system *sys = em->sys;
    const graph *g = em->g;
    int pos = sys->n_order;
    sys->order[sys->n_order++] = -(k + 1);
    for (int m = r->mem_off[c]; m < r->mem_off[c + 1]; m++) {
        int v = r->mem[m];
        em->ready[v] = pos;
        em->last[g->node_blk[v]] = pos;
    }
}

/* ---- keys: data flow first, then path ---------------------------------------------------- */

/* height[b]: the longest chain of connections from block b to a block that feeds nobody, over
 * every connection whether or not it is direct feedthrough, with feedback cycles (closed
 * through states) condensed to one step. Blocks early in the data flow have large heights. */
static lb_status block_heights(const lb_system *sys, int *height)
{
    lb_context *ctx = sys->ctx;
    int nb = sys->n_insts, m = 0, *fill = NULL, *ch = NULL;
    graph bg;
    scc_out br = {NULL, 0, NULL, NULL, NULL};
    lb_status st = LB_ERR_NOMEM;
    memset(&bg, 0, sizeof bg);
    bg.n = nb;
    bg.adj_off = lb__alloc(ctx, (size_t)(nb + 2) * sizeof(int));
    fill = lb__alloc(ctx, (size_t)(nb + 1) * sizeof(int));
    if (!bg.adj_off || !fill) {
        goto done;
    }
    for (int b = 0; b < nb; b++) {
        for (int i = 0; i < sys->insts[b].n_in; i++) {
            bg.adj_off[sys->insts[b].in_src[i].blk + 1]++;
            m++;
        }
    }
    for (int b = 0; b < nb; b++) {
        bg.adj_off[b + 1] += bg.adj_off[b];
    }
    bg.adj = lb__alloc(ctx, (size_t)(m + 1) * sizeof(int));
    if (!bg.adj) {
        goto done;
    }
    for (int b = 0; b < nb; b++) {
        for (int i = 0; i < sys->insts[b].n_in; i++) {
            int s = sys->insts[b].in_src[i].blk;
            bg.adj[bg.adj_off[s] + fill[s]++] = b;
        }
    }
    st = tarjan(ctx, &bg, &br);
    if (st == LB_OK) {
        st = scc_members(ctx, &bg, &br);
    }
    ch = st == LB_OK ? lb__alloc(ctx, (size_t)(br.n_comp + 1) * sizeof(int)) : NULL;
    if (st == LB_OK && !ch) {
        st = LB_ERR_NOMEM;
    }
    if (st != LB_OK) {
        goto done;
    }
    /* Tarjan numbers a component after every component it reaches, so the heights of the
     * successors are final when a component is visited in increasing order. */
    for (int c = 0; c < br.n_comp; c++) {
        for (int k = br.mem_off[c]; k < br.mem_off[c + 1]; k++) {
            int v = br.mem[k];
            for (int e = bg.adj_off[v]; e < bg.adj_off[v + 1]; e++) {
                int d = br.comp[bg.adj[e]];
                if (d != c && ch[d] + 1 > ch[c]) {
                    ch[c] = ch[d] + 1;
                }
            }
        }
    }
    for (int b = 0; b < nb; b++) {
        height[b] = ch[br.comp[b]];
    }
done:
    lb__free(ctx, fill);
    lb__free(ctx, ch);
    scc_free(ctx, &br);
    graph_free(ctx, &bg);
    return st;
}

typedef struct block_ref {
    int height, rank, blk;
} block_ref;

static int block_ref_cmp(const void *pa, const void *pb)
{
    const block_ref *a = pa, *b = pb;
    if (a->height != b->height) {
        return a->height > b->height ? -1 : 1; /* early in the data flow first */
    }
    return (a->rank > b->rank) - (a->rank < b->rank);
}

/* key[v] for every output node: blocks ordered by height (early in the data flow first), then
 * by path; a block's outputs in port order. Within an algebraic loop every block has the same
 * height, so the loop's choices are made in path order. */
static lb_status node_keys(const lb_system *sys, const graph *g, int *key)
{
    lb_context *ctx = sys->ctx;
    int nb = sys->n_insts, acc = 0;
    int *rank = lb__alloc(ctx, (size_t)(nb + 1) * sizeof(int));
    int *height = lb__alloc(ctx, (size_t)(nb + 1) * sizeof(int));
    int *rbase = lb__alloc(ctx, (size_t)(nb + 1) * sizeof(int));
    block_ref *by = lb__alloc(ctx, (size_t)(nb + 1) * sizeof *by);
    lb_status st = rank && height && rbase && by ? rank_blocks(sys, rank) : LB_ERR_NOMEM;
    if (st == LB_OK) {
        st = block_heights(sys, height);
    }
    if (st == LB_OK) {
        for (int b = 0; b < nb; b++) {
            by[b] = (block_ref){height[b], rank[b], b};
        }
        qsort(by, (size_t)nb, sizeof *by, block_ref_cmp);
        for (int k = 0; k < nb; k++) {
            rbase[by[k].blk] = acc;
            acc += sys->insts[by[k].blk].n_out;
        }
        for (int v = 0; v < g->n; v++) {
            key[v] = rbase[g->node_blk[v]] + g->node_port[v];
        }
    }
    lb__free(ctx, rank);
    lb__free(ctx, height);
    lb__free(ctx, rbase);
    lb__free(ctx, by);
    return st;
}

/* ---- the order ---------------------------------------------------------------------------- */

/* Kahn's algorithm over the components of the feedthrough graph. Feedthrough edges are hard:
 * a component waits for them. Every other connection is a preference: among the components
 * that may go, those whose inputs have all been computed go first (so a block that integrates
 * its input comes after the block feeding it, and its output and derivative calls can be
 * fused); among those, one of the type just emitted (so runs of one type stay together and are
 * batched); then the smallest key. Only when every ready component still waits for an input
 * (a feedback cycle through states) does the smallest key among them go first. Names decide
 * only between blocks that the data flow does not tell apart. */
typedef struct order {
    const lb_system *sys;
    const graph *g;
    const scc_out *r;
    int *cdeg;             /* per component: feedthrough edges from components not yet emitted */
    int *soft;             /* per component: other connections from components not yet emitted */
    int *ctype;            /* per component: type id of its first block (loops: their own id) */
    unsigned char *queued; /* per component: pushed to the ready heaps */
    unsigned char *done;   /* per component: emitted */
    int *cons_off, *cons;  /* per node: the blocks it feeds, one entry per input */
    heap ready, blocked;
    heap *by_type; /* ready components per type id */
    int n_types;
} order;

static void make_ready(order *o, int c)
{
    if (o->done[c] || o->queued[c]) {
        return;
    }
    o->queued[c] = 1;
    heap_push(&o->ready, c);
    heap_push(&o->by_type[o->ctype[c]], c);
}

/* After component c is emitted: release what waited for it. */
static void release(order *o, int c)
{
    const graph *g = o->g;
    const scc_out *r = o->r;
    for (int m = r->mem_off[c]; m < r->mem_off[c + 1]; m++) {
        int v = r->mem[m];
        for (int e = g->adj_off[v]; e < g->adj_off[v + 1]; e++) {
            int d = r->comp[g->adj[e]];
            if (d != c && --o->cdeg[d] == 0) {
                if (o->soft[d] == 0) {
                    make_ready(o, d);
                } else {
                    heap_push(&o->blocked, d);
                }
            }
        }
        for (int k = o->cons_off[v]; k < o->cons_off[v + 1]; k++) {
            int b = o->cons[k];
            for (int w = g->base[b]; w < g->base[b + 1]; w++) {
                int d = r->comp[w];
                if (d != c && --o->soft[d] == 0 && o->cdeg[d] == 0) {
                    make_ready(o, d);
                }
            }
        }
    }
}

/* The next component to emit, or -1 when all are. */
static int next_component(order *o, int last_type)
{
    for (;;) {
        heap *h = last_type >= 0 && o->by_type[last_type].n > 0 ? &o->by_type[last_type]
                  : o->ready.n > 0                              ? &o->ready
                  : o->blocked.n > 0                            ? &o->blocked
                                                                : NULL;
        int c;
        if (!h) {
            return -1;
        }
        c = heap_pop(h);
        if (!o->done[c]) {
            return c;
        }
    }
}

static lb_status order_init(order *o, const lb_system *sys, const graph *g, const scc_out *r,
                            const int *ckey, const int *cfirst, const int *cloop)
{
    lb_context *ctx = sys->ctx;
    int nc = r->n_comp, n = g->n, m = 0, *fill = NULL, *tcount = NULL, *pool;
    lb_names types;
    lb_status st = LB_ERR_NOMEM;
    int *tid = lb__alloc(ctx, (size_t)(sys->n_insts + 1) * sizeof(int));
    lb__names_init(&types, NULL);
    memset(o, 0, sizeof *o);
    o->sys = sys;
    o->g = g;
    o->r = r;
    o->cdeg = lb__alloc(ctx, (size_t)(nc + 1) * sizeof(int));
    o->soft = lb__alloc(ctx, (size_t)(nc + 1) * sizeof(int));
    o->ctype = lb__alloc(ctx, (size_t)(nc + 1) * sizeof(int));
    o->queued = lb__alloc(ctx, (size_t)(nc + 1));
    o->done = lb__alloc(ctx, (size_t)(nc + 1));
    o->cons_off = lb__alloc(ctx, (size_t)(n + 2) * sizeof(int));
    o->ready.a = lb__alloc(ctx, (size_t)(nc + 1) * sizeof(int));
    o->blocked.a = lb__alloc(ctx, (size_t)(nc + 1) * sizeof(int));
    o->ready.key = o->blocked.key = ckey;
    fill = lb__alloc(ctx, (size_t)(n + 1) * sizeof(int));
    if (!tid || !o->cdeg || !o->soft || !o->ctype || !o->queued || !o->done || !o->cons_off ||
        !o->ready.a || !o->blocked.a || !fill) {
        goto done;
    }
    /* Type ids, by name (a type is registered once under its name). */
    for (int b = 0; b < sys->n_insts; b++) {
        const char *name = sys->insts[b].type->name;
        int t = lb__names_add(&types, name, strlen(name), o->n_types);
        if (t == -2) {
            goto done;
        }
        tid[b] = t >= 0 ? t : o->n_types++;
    }
    for (int c = 0; c < nc; c++) {
        o->ctype[c] = cloop[c] >= 0 ? o->n_types : tid[g->node_blk[cfirst[c]]];
    }
    o->n_types++; /* the id of loops */
    o->by_type = lb__alloc(ctx, ((size_t)o->n_types) * sizeof *o->by_type);
    tcount = lb__alloc(ctx, ((size_t)o->n_types + 1) * sizeof(int));
    pool = lb__alloc(ctx, (size_t)(nc + 1) * sizeof(int));
    if (!o->by_type || !tcount || !pool) {
        lb__free(ctx, pool);
        goto done;
    }
    for (int c = 0; c < nc; c++) {
        tcount[o->ctype[c] + 1]++;
    }
    for (int t = 0; t < o->n_types; t++) {
        tcount[t + 1] += tcount[t];
        o->by_type[t].a = pool + tcount[t];
        o->by_type[t].key = ckey;
    }
    /* by_type[0].a is the pool: freed through it. */
    /* Feedthrough in-degrees, and the consumers of each node. */
    for (int v = 0; v < n; v++) {
        for (int e = g->adj_off[v]; e < g->adj_off[v + 1]; e++) {
            if (r->comp[g->adj[e]] != r->comp[v]) {
                o->cdeg[r->comp[g->adj[e]]]++;
            }
        }
    }
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        for (int i = 0; i < in->n_in; i++) {
            int u = g->base[in->in_src[i].blk] + in->in_src[i].port;
            o->cons_off[u + 1]++;
            m++;
            for (int w = g->base[b]; w < g->base[b + 1]; w++) {
                if (r->comp[w] != r->comp[u]) {
                    o->soft[r->comp[w]]++;
                }
            }
        }
    }
    for (int v = 0; v < n; v++) {
        o->cons_off[v + 1] += o->cons_off[v];
    }
    o->cons = lb__alloc(ctx, (size_t)(m + 1) * sizeof(int));
    if (!o->cons) {
        goto done;
    }
    for (int b = 0; b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        for (int i = 0; i < in->n_in; i++) {
            int u = g->base[in->in_src[i].blk] + in->in_src[i].port;
            o->cons[o->cons_off[u] + fill[u]++] = b;
        }
    }
    for (int c = 0; c < nc; c++) {
        if (o->cdeg[c] == 0) {
            if (o->soft[c] == 0) {
                make_ready(o, c);
            } else {
                heap_push(&o->blocked, c);
            }
        }
    }
    st = LB_OK;
done:
    lb__free(ctx, tid);
    lb__free(ctx, fill);
    lb__free(ctx, tcount);
    lb__names_free(&types);
    return st;
}

static void order_free(lb_context *ctx, order *o)
{
    lb__free(ctx, o->cdeg);
    lb__free(ctx, o->soft);
    lb__free(ctx, o->ctype);
    lb__free(ctx, o->queued);
    lb__free(ctx, o->done);
    lb__free(ctx, o->cons_off);
    lb__free(ctx, o->cons);
    lb__free(ctx, o->ready.a);
    lb__free(ctx, o->blocked.a);
    if (o->by_type) {
        lb__free(ctx, o->by_type[0].a);
    }
    lb__free(ctx, o->by_type);
}

lb_status lb__sort(lb_system *sys, lb_diag *diag)
{
    lb_context *ctx = sys->ctx;
    graph g;
    scc_out r = {NULL, 0, NULL, NULL, NULL};
    int *key = NULL, *ckey = NULL, *cfirst = NULL, *cloop = NULL;
    order o;
    emitter em = {sys, &g, NULL, NULL};
    lb_status st = graph_build(sys, &g);
    memset(&o, 0, sizeof o);
    if (st == LB_OK) {
        st = tarjan(ctx, &g, &r);
    }
    if (st == LB_OK) {
        st = scc_members(ctx, &g, &r);
    }
    if (st != LB_OK) {
        goto done;
    }
    key = lb__alloc(ctx, (size_t)(g.n + 1) * sizeof(int));
    ckey = lb__alloc(ctx, (size_t)(r.n_comp + 1) * sizeof(int));
    cfirst = lb__alloc(ctx, (size_t)(r.n_comp + 1) * sizeof(int));
    cloop = lb__alloc(ctx, (size_t)(r.n_comp + 1) * sizeof(int));
    em.last = lb__alloc(ctx, (size_t)(sys->n_insts + 1) * sizeof(int));
    em.ready = lb__alloc(ctx, (size_t)(g.n + 1) * sizeof(int));
    sys->order = lb__alloc(sys->ctx, (size_t)(g.n + 1) * sizeof(int));
    if (!key || !ckey || !cfirst || !cloop || !em.last || !em.ready || !sys->order) {
        st = LB_ERR_NOMEM;
        goto done;
    }
    st = node_keys(sys, &g, key);
    if (st != LB_OK) {
        goto done;
    }
    /* Components: their key is their smallest node key; loops are those with more than one
     * node or a self edge. */
    for (int c = 0; c < r.n_comp; c++) {
        ckey[c] = -1;
        cloop[c] = -1;
    }
    for (int v = 0; v < g.n; v++) {
        int c = r.comp[v];
        if (ckey[c] < 0 || key[v] < ckey[c]) {
            ckey[c] = key[v];
            cfirst[c] = v;
        }
        if (r.size[c] > 1 || self_loop(&g, v)) {
            cloop[c] = 0;
        }
    }
    for (int c = 0; c < r.n_comp; c++) {
        if (cloop[c] < 0) {
            continue;
        }
        if (!sys->settings.loops_allowed) {
            report_loop(sys, &g, &r, c, diag);
            st = LB_ERR_MODEL;
            goto done;
        }
        {
            lb_loop *a = lb__realloc(sys->ctx, sys->loops, (size_t)(sys->n_loops + 1) * sizeof *a);
            if (!a) {
                st = LB_ERR_NOMEM;
                goto done;
            }
            sys->loops = a;
            cloop[c] = sys->n_loops++;
            st = build_loop(sys, &g, &r, c, key, &sys->loops[cloop[c]], diag);
            if (st != LB_OK) {
                goto done;
            }
        }
    }
    st = order_init(&o, sys, &g, &r, ckey, cfirst, cloop);
    if (st != LB_OK) {
        goto done;
    }
    for (int b = 0; b < sys->n_insts; b++) {
        em.last[b] = -1;
    }
    sys->n_order = 0;
    for (int c = next_component(&o, -1); c >= 0; c = next_component(&o, o.ctype[c])) {
        o.done[c] = 1;
        if (cloop[c] >= 0) {
            emit_loop(&em, &r, c, cloop[c]);
        } else {
            for (int m = r.mem_off[c]; m < r.mem_off[c + 1]; m++) {
                emit_node(&em, r.mem[m]);
            }
        }
        release(&o, c);
    }
done:
    order_free(ctx, &o);
    lb__free(ctx, key);
    lb__free(ctx, ckey);
    lb__free(ctx, cfirst);
    lb__free(ctx, cloop);
    lb__free(ctx, em.last);
    lb__free(ctx, em.ready);
    scc_free(ctx, &r);
    graph_free(ctx, &g);
    return st;
}
