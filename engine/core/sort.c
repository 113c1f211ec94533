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
 * Ties are broken by block path, so the order never depends on the order of the file.
 * Strongly connected components (Tarjan) are the algebraic loops.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/engine.h"

typedef struct graph {
    int n;        /* nodes */
    int *base;    /* first node of each block */
    int *node_blk, *node_port;
    int *adj_off; /* CSR adjacency */
    int *adj;
    int *adj_in;  /* input port of the target block that carries each edge */
} graph;

static void graph_free(graph *g)
{
    free(g->base);
    free(g->node_blk);
    free(g->node_port);
    free(g->adj_off);
    free(g->adj);
    free(g->adj_in);
}

static lb_status graph_build(const lb_system *sys, graph *g)
{
    int nb = sys->n_insts;
    int n = 0, m = 0, *fill;
    memset(g, 0, sizeof *g);
    g->base = malloc((size_t)(nb + 1) * sizeof(int));
    if (!g->base) {
        return LB_ERR_NOMEM;
    }
    for (int b = 0; b < nb; b++) {
        g->base[b] = n;
        n += sys->insts[b].n_out;
    }
    g->base[nb] = n;
    g->n = n;
    g->node_blk = malloc((size_t)(n + 1) * sizeof(int));
    g->node_port = malloc((size_t)(n + 1) * sizeof(int));
    g->adj_off = calloc((size_t)(n + 1), sizeof(int));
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
        fill = pass ? calloc((size_t)(n + 1), sizeof(int)) : NULL;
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
            g->adj = malloc((size_t)(m + 1) * sizeof(int));
            g->adj_in = malloc((size_t)(m + 1) * sizeof(int));
            if (!g->adj || !g->adj_in) {
                return LB_ERR_NOMEM;
            }
        }
        free(fill);
    }
    return LB_OK;
}

/* ---- strongly connected components (iterative Tarjan) ----------------------------------- */

typedef struct scc_out {
    int *comp;   /* component of each node */
    int n_comp;
    int *size;   /* nodes per component */
} scc_out;

static lb_status tarjan(const graph *g, scc_out *r)
{
    int n = g->n, index = 0, sp = 0, cp = 0;
    int *idx = malloc((size_t)(n + 1) * sizeof(int));
    int *low = malloc((size_t)(n + 1) * sizeof(int));
    int *on = calloc((size_t)(n + 1), sizeof(int));
    int *stack = malloc((size_t)(n + 1) * sizeof(int));
    int *call = malloc((size_t)(n + 1) * sizeof(int));
    int *edge = malloc((size_t)(n + 1) * sizeof(int));
    lb_status st = LB_OK;
    r->comp = malloc((size_t)(n + 1) * sizeof(int));
    r->size = calloc((size_t)(n + 1), sizeof(int));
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
    free(idx);
    free(low);
    free(on);
    free(stack);
    free(call);
    free(edge);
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
static void describe_loop(const lb_system *sys, const graph *g, const scc_out *r, int c,
                          char *msg, size_t size)
{
    size_t len = 0;
    msg[0] = 0;
    for (int v = 0; v < g->n && len < size; v++) {
        if (r->comp[v] != c) {
            continue;
        }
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
    int first = 0;
    for (int v = 0; v < g->n; v++) {
        if (r->comp[v] == c) {
            first = g->node_blk[v];
            break;
        }
    }
    describe_loop(sys, g, r, c, msg, sizeof msg);
    lb__inst_error(&sys->insts[first], diag, LB_ERR_MODEL,
                   "algebraic loop: %s; every block on it passes its input straight to its output "
                   "(algebraic_loops=\"error\" refuses it; break the loop with a UnitDelay, an "
                   "Integrator or a block without direct feedthrough)",
                   msg);
}

/* ---- topological order and emission list ------------------------------------------------ */

/* rank[b] = position of block b in path order. */
static lb_status rank_blocks(const lb_system *sys, int *rank)
{
    int n = sys->n_insts;
    int *by = malloc((size_t)(n + 1) * sizeof(int));
    if (!by) {
        return LB_ERR_NOMEM;
    }
    for (int b = 0; b < n; b++) {
        by[b] = b;
    }
    /* Insertion sort: qsort's comparator could not see sys without global state. Paths are
     * unique, so the order is total. */
    for (int i = 1; i < n; i++) {
        int v = by[i], j = i - 1;
        while (j >= 0 && strcmp(sys->insts[by[j]].path, sys->insts[v].path) > 0) {
            by[j + 1] = by[j];
            j--;
        }
        by[j + 1] = v;
    }
    for (int i = 0; i < n; i++) {
        rank[by[i]] = i;
    }
    free(by);
    return LB_OK;
}

/* A binary min-heap of node ids keyed by (rank of block, port). */
typedef struct heap {
    int *a, n;
    const int *key; /* node -> sort key */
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
static lb_status build_loop(lb_system *sys, const graph *g, const scc_out *r, int c,
                            const int *key, lb_loop *L, lb_diag *diag)
{
    int n = r->size[c], *mem = malloc((size_t)n * sizeof(int));
    unsigned char *flag = calloc((size_t)(g->n + 1), 1);
    int *indeg = malloc((size_t)(g->n + 1) * sizeof(int));
    int *queue = malloc((size_t)(g->n + 1) * sizeof(int));
    int *ideg = calloc((size_t)(g->n + 1), sizeof(int));
    char msg[900];
    lb_status st = LB_ERR_NOMEM;
    int m = 0;
    memset(L, 0, sizeof *L);
    if (!mem || !flag || !indeg || !queue || !ideg) {
        goto done;
    }
    for (int v = 0; v < g->n; v++) {
        if (r->comp[v] == c) {
            mem[m++] = v;
            flag[v] = 1;
        }
    }
    /* Members in key (path) order, so every choice below is independent of the file order. */
    for (int i = 1; i < n; i++) {
        int v = mem[i], j = i - 1;
        while (j >= 0 && key[mem[j]] > key[v]) {
            mem[j + 1] = mem[j];
            j--;
        }
        mem[j + 1] = v;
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
    L->desc = lb__strdup(msg);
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
    free(mem);
    free(flag);
    free(indeg);
    free(queue);
    free(ideg);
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
    for (int v = 0; v < g->n; v++) {
        if (r->comp[v] == c) {
            em->ready[v] = pos;
            em->last[g->node_blk[v]] = pos;
        }
    }
}

static lb_status node_keys(const lb_system *sys, const graph *g, int *key)
{
    int *rank = malloc((size_t)(sys->n_insts + 1) * sizeof(int));
    int *rbase = malloc((size_t)(sys->n_insts + 1) * sizeof(int));
    int *by = malloc((size_t)(sys->n_insts + 1) * sizeof(int));
    lb_status st = rank && rbase && by ? rank_blocks(sys, rank) : LB_ERR_NOMEM;
    int acc = 0;
    if (st == LB_OK) {
        for (int b = 0; b < sys->n_insts; b++) {
            by[rank[b]] = b;
        }
        for (int k = 0; k < sys->n_insts; k++) {
            rbase[by[k]] = acc;
            acc += sys->insts[by[k]].n_out;
        }
        for (int v = 0; v < g->n; v++) {
            key[v] = rbase[g->node_blk[v]] + g->node_port[v];
        }
    }
    free(rank);
    free(rbase);
    free(by);
    return st;
}

lb_status lb__sort(lb_system *sys, lb_diag *diag)
{
    graph g;
    scc_out r = {NULL, 0, NULL};
    int *key = NULL, *cdeg = NULL, *ckey = NULL, *cloop = NULL;
    heap h = {NULL, 0, NULL};
    emitter em = {sys, &g, NULL, NULL};
    lb_status st = graph_build(sys, &g);
    if (st == LB_OK) {
        st = tarjan(&g, &r);
    }
    if (st != LB_OK) {
        goto done;
    }
    key = malloc((size_t)(g.n + 1) * sizeof(int));
    cdeg = calloc((size_t)(r.n_comp + 1), sizeof(int));
    ckey = malloc((size_t)(r.n_comp + 1) * sizeof(int));
    cloop = malloc((size_t)(r.n_comp + 1) * sizeof(int));
    h.a = malloc((size_t)(r.n_comp + 1) * sizeof(int));
    em.last = malloc((size_t)(sys->n_insts + 1) * sizeof(int));
    em.ready = malloc((size_t)(g.n + 1) * sizeof(int));
    sys->order = lb__alloc(sys->ctx, (size_t)(g.n + 1) * sizeof(int));
    if (!key || !cdeg || !ckey || !cloop || !h.a || !em.last || !em.ready || !sys->order) {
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
    /* Kahn over the condensation, smallest key first. */
    for (int v = 0; v < g.n; v++) {
        for (int e = g.adj_off[v]; e < g.adj_off[v + 1]; e++) {
            if (r.comp[g.adj[e]] != r.comp[v]) {
                cdeg[r.comp[g.adj[e]]]++;
            }
        }
    }
    h.key = ckey;
    for (int c = 0; c < r.n_comp; c++) {
        if (cdeg[c] == 0) {
            heap_push(&h, c);
        }
    }
    for (int b = 0; b < sys->n_insts; b++) {
        em.last[b] = -1;
    }
    sys->n_order = 0;
    while (h.n > 0) {
        int c = heap_pop(&h);
        for (int v = 0; v < g.n; v++) {
            if (r.comp[v] != c) {
                continue;
            }
            if (cloop[c] < 0) {
                emit_node(&em, v);
            }
            for (int e = g.adj_off[v]; e < g.adj_off[v + 1]; e++) {
                int d = r.comp[g.adj[e]];
                if (d != c && --cdeg[d] == 0) {
                    heap_push(&h, d);
                }
            }
        }
        if (cloop[c] >= 0) {
            emit_loop(&em, &r, c, cloop[c]);
        }
    }
done:
    free(key);
    free(cdeg);
    free(ckey);
    free(cloop);
    free(h.a);
    free(em.last);
    free(em.ready);
    free(r.comp);
    free(r.size);
    graph_free(&g);
    return st;
}
