/*
 * Parameter scopes: each subsystem has its own <parameters>; names resolve lexically (the
 * block's scope, then its parents up to the diagram). Definitions are evaluated lazily in
 * dependency order; a definition met again while it is being evaluated closes a cycle, which is
 * reported with all its members.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/budget.h"
#include "engine/core/engine.h"
#include "engine/core/suggest.h"

typedef struct eval_ctx {
    lb_scope *scope; /* where names are looked up */
    lb_pdef *self;   /* the definition being evaluated, NULL for block parameters */
    lb_diag *diag;
    int failed; /* a nested evaluation already reported an error */
} eval_ctx;

static lb_status eval_def(lb_pdef *d, lb_diag *diag);

lb_scope *lb__scope_create(lb_context *ctx, lb_scope *parent, const char *path, const lb_msys *sys)
{
    lb_scope *s = lb__alloc(ctx, sizeof *s);
    if (!s) {
        return NULL;
    }
    s->parent = parent;
    s->path = lb__ctx_strdup(ctx, path);
    s->n_defs = sys->n_defs;
    s->defs = lb__alloc(ctx, (size_t)(sys->n_defs ? sys->n_defs : 1) * sizeof *s->defs);
    if (!s->path || !s->defs) {
        lb__scope_destroy(ctx, s);
        return NULL;
    }
    lb__names_init(&s->index, ctx);
    for (int i = 0; i < sys->n_defs; i++) {
        const char *name = sys->defs[i].name;
        s->defs[i].def = &sys->defs[i];
        s->defs[i].owner = s;
        /* The last definition of a name wins, so a later --set overrides an earlier one. */
        if (lb__names_put(&s->index, name, strlen(name), i) != LB_OK) {
            lb__scope_destroy(ctx, s);
            return NULL;
        }
    }
    return s;
}

void lb__scope_destroy(lb_context *ctx, lb_scope *s)
{
    if (!s) {
        return;
    }
    for (int i = 0; s->defs && i < s->n_defs; i++) {
        lb__value_free(&s->defs[i].value);
    }
    lb__free(ctx, s->defs);
    lb__names_free(&s->index);
    lb__free(ctx, s->path);
    lb__free(ctx, s);
}

static lb_pdef *find_local(lb_scope *s, const char *name)
{
    int i = lb__names_find(&s->index, name);
    return i >= 0 ? &s->defs[i] : NULL;
}

lb_status lb__scope_override(lb_scope *s, const lb_mblock *sub, lb_scope *outer, lb_diag *diag)
{
    lb_context *ctx = s->index.ctx;
    for (int i = 0; i < sub->n_params; i++) {
        const lb_mparam *p = &sub->params[i];
        lb_pdef *d = find_local(s, p->name);
        if (!d) {
            char list[512] = "", hint[96] = "";
            size_t len = 0;
            const char **cand = lb__alloc(ctx, (size_t)(s->n_defs + 1) * sizeof *cand);
            for (int k = 0; k < s->n_defs && len < sizeof list; k++) {
                len += (size_t)snprintf(list + len, sizeof list - len, "%s%s", k ? ", " : "",
                                        s->defs[k].def->name);
            }
            if (cand) {
                for (int k = 0; k < s->n_defs; k++) {
                    cand[k] = s->defs[k].def->name;
                }
                lb__suggest_text(hint, sizeof hint, p->name, cand, s->n_defs);
                lb__free(ctx, cand);
            }
            lb__diag_at(diag, LB_ERR_MODEL, &p->loc, s->path,
                        "subsystem '%s' has no parameter '%s' to override; its parameters are: "
                        "%s%s",
                        s->path, p->name, s->n_defs ? list : "none", hint);
            return LB_ERR_MODEL;
        }
        d->override = p;
        d->override_scope = outer;
    }
    return LB_OK;
}

static void qualified(const lb_pdef *d, char *buf, size_t size)
{
    if (d->owner->path[0]) {
        snprintf(buf, size, "%s.%s", d->owner->path, d->def->name);
    } else {
        snprintf(buf, size, "%s", d->def->name);
    }
}

static void report_cycle(lb_pdef *start, lb_pdef *self, lb_diag *diag)
{
    char chain[768] = "";
    char name[128];
    size_t len = 0;
    lb_pdef *d = start;
    /* start is waiting on ... which ends at self, which asked for start again. */
    for (int guard = 0; d && guard < 64; guard++) {
        qualified(d, name, sizeof name);
        len += (size_t)snprintf(chain + len, len < sizeof chain ? sizeof chain - len : 0, "%s -> ",
                                name);
        if (d == self || len >= sizeof chain) {
            break;
        }
        d = d->waiting;
    }
    qualified(start, name, sizeof name);
    if (len < sizeof chain) {
        snprintf(chain + len, sizeof chain - len, "%s", name);
    }
    lb__diag_at(diag, LB_ERR_MODEL, &start->def->loc, start->owner->path, "parameter cycle: %s",
                chain);
}

static int lookup_tracked(void *user, const char *name, const lb_value **out)
{
    eval_ctx *ec = user;
    for (lb_scope *s = ec->scope; s; s = s->parent) {
        lb_pdef *d = find_local(s, name);
        if (!d) {
            continue;
        }
        if (d->state == 1) {
            report_cycle(d, ec->self ? ec->self : d, ec->diag);
            ec->failed = 1;
            return 0;
        }
        if (d->state == 0) {
            if (ec->self) {
                ec->self->waiting = d;
            }
            if (eval_def(d, ec->diag) != LB_OK) {
                ec->failed = 1;
                return 0;
            }
        }
        *out = &d->value;
        return 1;
    }
    return 0;
}

/* For "unknown name 'X'": "; did you mean 'Y'?" with Y the closest parameter visible from
 * scope, or "". */
static const char *name_suggest(const lb_scope *scope, const char *message, char *buf, size_t size)
{
    lb_context *ctx = scope->index.ctx;
    static const char prefix[] = "unknown name '";
    const char *q;
    char name[64];
    int n = 0, k = 0;
    const char **cand;
    buf[0] = 0;
    if (strncmp(message, prefix, sizeof prefix - 1) != 0) {
        return buf;
    }
    message += sizeof prefix - 1;
    q = strchr(message, '\'');
    if (!q || (size_t)(q - message) >= sizeof name) {
        return buf;
    }
    snprintf(name, sizeof name, "%.*s", (int)(q - message), message);
    for (const lb_scope *s = scope; s; s = s->parent) {
        n += s->n_defs;
    }
    cand = lb__alloc(ctx, (size_t)(n + 1) * sizeof *cand);
    if (!cand) {
        return buf;
    }
    for (const lb_scope *s = scope; s; s = s->parent) {
        for (int i = 0; i < s->n_defs; i++) {
            cand[k++] = s->defs[i].def->name;
        }
    }
    lb__suggest_text(buf, size, name, cand, k);
    lb__free(ctx, cand);
    return buf;
}

static lb_status eval_in(lb_scope *scope, lb_pdef *self, const char *text, const lb_loc *loc,
                         const char *path, const char *what, lb_value *out, lb_diag *diag)
{
    lb_expr *e = NULL;
    lb_expr_error err = {0, ""};
    eval_ctx ec = {scope, self, diag, 0};
    lb_status st = lb__expr_parse(&scope->index.ctx->alloc, text, &e, &err);
    if (st != LB_OK) {
        /* Out of memory is no fault of the diagram: it keeps its status. */
        st = st == LB_ERR_NOMEM ? LB_ERR_NOMEM : LB_ERR_MODEL;
        lb__diag_at(diag, st, loc, path, "bad expression for %s: %s at offset %d in '%s'", what,
                    err.message, err.offset, text);
        return st;
    }
    st = lb__expr_eval_budget(e, lookup_tracked, &ec, lb__budget_expr(scope->index.ctx), out, &err);
    lb__expr_free(e);
    if (st != LB_OK) {
        if (!ec.failed) {
            char hint[96];
            st = st == LB_ERR_NOMEM ? LB_ERR_NOMEM : LB_ERR_MODEL;
            lb__diag_at(diag, st, loc, path, "cannot evaluate %s '%s': %s%s", what, text,
                        err.message, name_suggest(scope, err.message, hint, sizeof hint));
            return st;
        }
        /* A definition it refers to failed and said why (its status is in diag). */
        return diag && diag->status == LB_ERR_NOMEM ? LB_ERR_NOMEM : LB_ERR_MODEL;
    }
    for (int i = 0; i < out->rows * out->cols; i++) {
        if (out->v[i] != out->v[i] || out->v[i] - out->v[i] != 0.0) {
            lb__diag_at(diag, LB_ERR_MODEL, loc, path, "%s '%s' is not finite", what, text);
            lb__value_free(out);
            return LB_ERR_MODEL;
        }
    }
    return LB_OK;
}

static lb_status eval_def(lb_pdef *d, lb_diag *diag)
{
    char what[160];
    const lb_mparam *src = d->override ? d->override : d->def;
    lb_scope *where = d->override ? d->override_scope : d->owner;
    lb_status st;
    char name[128];
    qualified(d, name, sizeof name);
    snprintf(what, sizeof what, "parameter '%s'", name);
    d->state = 1;
    st = eval_in(where, d, src->value, &src->loc, d->owner->path, what, &d->value, diag);
    d->waiting = NULL;
    d->state = st == LB_OK ? 2 : 0;
    return st;
}

lb_status lb__scope_eval_all(lb_scope *s, lb_diag *diag)
{
    for (int i = 0; i < s->n_defs; i++) {
        if (s->defs[i].state == 0) {
            lb_status st = eval_def(&s->defs[i], diag);
            if (st != LB_OK) {
                return st;
            }
        }
    }
    return LB_OK;
}

lb_status lb__scope_eval_text(lb_scope *s, const char *text, const lb_loc *loc, const char *path,
                              const char *what, lb_value *out, lb_diag *diag)
{
    return eval_in(s, NULL, text, loc, path, what, out, diag);
}

int lb__scope_lookup(void *scope, const char *name, const lb_value **out)
{
    for (lb_scope *s = scope; s; s = s->parent) {
        lb_pdef *d = find_local(s, name);
        if (d && d->state == 2) {
            *out = &d->value;
            return 1;
        }
    }
    return 0;
}
