/*
 * The free names of a parsed expression, for dependency ordering of parameters: every NAME, and
 * every CALL whose name is not a builtin function (that is indexing, u(2)). pi, e, Inf and NaN
 * are listed too: whether they mean a user parameter or the constant is the caller's business
 * (the evaluator tries the lookup first and falls back to the constant).
 *
 * Nodes are created in text order, so one pass over the node array yields first appearances.
 * Duplicates are removed with a small open-addressing hash set, so long texts stay linear.
 */
#include <stdlib.h>
#include <string.h>

#include "engine/expr/expr_ast.h"

static unsigned hash_name(const char *s)
{
    unsigned h = 2166136261u; /* FNV-1a */
    while (*s) {
        h = (h ^ (unsigned char)*s++) * 16777619u;
    }
    return h;
}

static int is_free_name(const lb_expr_node *n)
{
    return n->kind == LB_EXPR_NAME || (n->kind == LB_EXPR_CALL && n->fn < 0);
}

lb_status lb__expr_collect_names(lb_expr *e)
{
    int i, n_cand = 0;
    size_t cap = 1, mask;
    int *set;
    for (i = 0; i < e->n_nodes; i++) {
        n_cand += is_free_name(&e->nodes[i]);
    }
    e->n_free = 0;
    if (n_cand == 0) {
        return LB_OK;
    }
    while (cap < 2 * (size_t)n_cand) {
        cap *= 2;
    }
    mask = cap - 1;
    set = lb__expr_malloc(e->alloc, cap * sizeof *set);
    e->free_names = lb__expr_malloc(e->alloc, (size_t)n_cand * sizeof *e->free_names);
    if (!set || !e->free_names) {
        lb__expr_mfree(e->alloc, set); /* free_names goes with e */
        return LB_ERR_NOMEM;
    }
    memset(set, -1, cap * sizeof *set);
    for (i = 0; i < e->n_nodes; i++) {
        const char *name;
        size_t slot;
        if (!is_free_name(&e->nodes[i])) {
            continue;
        }
        name = e->strs + e->nodes[i].name;
        slot = hash_name(name) & mask;
        while (set[slot] >= 0 && strcmp(e->strs + set[slot], name) != 0) {
            slot = (slot + 1) & mask;
        }
        if (set[slot] < 0) {
            set[slot] = e->nodes[i].name;
            e->free_names[e->n_free++] = e->nodes[i].name;
        }
    }
    lb__expr_mfree(e->alloc, set);
    return LB_OK;
}

int lb__expr_name_count(const lb_expr *e)
{
    return e ? e->n_free : 0;
}

const char *lb__expr_name_at(const lb_expr *e, int i)
{
    if (!e || i < 0 || i >= e->n_free) {
        return NULL;
    }
    return e->strs + e->free_names[i];
}
