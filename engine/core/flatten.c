/*
 * Flattening: walk the diagram tree top-down, give every block instance its path
 * ("airframe.plant"), evaluate its parameters in its lexical scope, probe its setup for the
 * port counts, and resolve every connection to the block output that drives each input.
 *
 * Subsystem ports are virtual: an inport is driven from outside and read inside, an outport is
 * driven inside and read outside. Following drivers through them leaves only real block
 * outputs, so the compiled system has no trace of the hierarchy except the paths.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/budget.h"
#include "engine/core/engine.h"
#include "engine/core/suggest.h"

enum end_kind { END_NONE = 0, END_OUT, END_IN, END_VIRT };

typedef struct end {
    enum end_kind kind;
    int a, b; /* END_OUT/END_IN: block, port; END_VIRT: virtual port id */
} end;

typedef struct vport {
    char *name; /* full path: "airframe.delta" */
    int is_out;
    end drv;
    const lb_loc *drv_loc;
    const lb_loc *loc;
    const lb_mblock *owner; /* the subsystem element it belongs to; NULL for the root's ports */
} vport;

/* Per-input driver while connections are collected. */
typedef struct drv_slot {
    end drv;
    const lb_loc *loc;
} drv_slot;

typedef struct flat {
    lb_system *sys;
    lb_diag *diag;
    vport *vports;
    int n_vports, cap_vports;
    drv_slot **in_drv; /* per instance, per input */
    int cap_insts;
    lb_names vport_index; /* vport name -> vport id */
    lb_names type_index;  /* block type name -> index in the context's registry */
} flat;

/* What a name in a scope refers to while its connections are resolved. */
typedef struct local {
    const lb_mblock *mb;
    int inst;        /* instance index for blocks, -1 for subsystems */
    int vin, vout;   /* first virtual port id of a subsystem's inports / outports */
    lb_scope *scope; /* a subsystem's parameter scope */
} local;

/* The blocks of one scope while it is walked: locs[i] for ms->blocks[i], found by name. */
typedef struct scope_blocks {
    const lb_msys *ms;
    local *locs;
    lb_names index; /* block name -> i */
} scope_blocks;

static int valid_name(const char *s)
{
    if (!s || !*s) {
        return 0;
    }
    for (const char *p = s; *p; p++) {
        int ok = (*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || *p == '_' ||
                 (p != s && *p >= '0' && *p <= '9');
        if (!ok) {
            return 0;
        }
    }
    return 1;
}

static char *join_path(lb_context *ctx, const char *prefix, const char *name)
{
    size_t a = strlen(prefix), b = strlen(name);
    char *s = lb__alloc(ctx, a + b + 2);
    if (!s) {
        return NULL;
    }
    if (a) {
        memcpy(s, prefix, a);
        s[a] = '.';
        memcpy(s + a + 1, name, b + 1);
    } else {
        memcpy(s, name, b + 1);
    }
    return s;
}

const char *lb__port_name(const lb_inst *in, int input, int port, char *buf, size_t size)
{
    int n = input ? in->type->n_inputs : in->type->n_outputs;
    const lb_port_decl *decl = input ? in->type->inputs : in->type->outputs;
    int count = input ? in->n_in : in->n_out;
    if (n == LB_PORTS_VARIADIC || !decl) {
        if (count == 1) {
            snprintf(buf, size, "%s", input ? "u" : "y");
        } else {
            snprintf(buf, size, "%s%d", input ? "u" : "y", port + 1);
        }
    } else {
        snprintf(buf, size, "%s", port < n ? decl[port].name : "?");
    }
    return buf;
}

int lb__port_find(const lb_inst *in, int input, const char *name)
{
    int count = input ? in->n_in : in->n_out;
    int n = input ? in->type->n_inputs : in->type->n_outputs;
    const lb_port_decl *decl = input ? in->type->inputs : in->type->outputs;
    if (n == LB_PORTS_VARIADIC || !decl) {
        /* Numbered ports u1..uN are read off the name rather than generated and compared one
         * by one, so a Sum or Mux with thousands of inputs connects in linear time. A single
         * port is "u", and answers to "u1" as well. */
        long k = 0;
        if (name[0] != (input ? 'u' : 'y')) {
            return -1;
        }
        if (name[1] == 0) {
            return count == 1 ? 0 : -1;
        }
        if (name[1] < '1' || name[1] > '9') {
            return -1;
        }
        for (const char *p = name + 1; *p; p++) {
            if (*p < '0' || *p > '9' || k > count) {
                return -1;
            }
            k = 10 * k + (*p - '0');
        }
        return k <= count ? (int)k - 1 : -1;
    }
    for (int i = 0; i < count && i < n; i++) {
        if (strcmp(decl[i].name, name) == 0) {
            return i;
        }
    }
    return -1;
}

static void port_list(const lb_inst *in, int input, char *buf, size_t size)
{
    size_t len = 0;
    char name[64];
    int count = input ? in->n_in : in->n_out;
    buf[0] = 0;
    for (int i = 0; i < count && len < size; i++) {
        if (i == 8 && count > 10) {
            /* Numbered ports: the first few and the last say it all. */
            i = count - 1;
            len += (size_t)snprintf(buf + len, size - len, ", ...");
        }
        len += (size_t)snprintf(buf + len, size - len, "%s%s", i ? ", " : "",
                                lb__port_name(in, input, i, name, sizeof name));
    }
    if (count == 0) {
        snprintf(buf, size, "none");
    }
}

/* "; did you mean 'X'?" for a misspelt port name of a block, or "". */
static const char *port_suggest(const lb_inst *in, int input, const char *name, char *buf,
                                size_t size)
{
    lb_context *ctx = in->sys->ctx;
    int count = input ? in->n_in : in->n_out;
    char(*names)[64] = lb__alloc(ctx, (size_t)(count ? count : 1) * sizeof *names);
    const char **cand = lb__alloc(ctx, (size_t)(count ? count : 1) * sizeof *cand);
    buf[0] = 0;
    if (names && cand) {
        for (int i = 0; i < count; i++) {
            cand[i] = lb__port_name(in, input, i, names[i], sizeof names[i]);
        }
        lb__suggest_text(buf, size, name, cand, count);
    }
    lb__free(ctx, names);
    lb__free(ctx, cand);
    return buf;
}

/* "a, b, c" (or "none") for declared ports, and the closest of them to name. */
static void mport_list(lb_context *ctx, const lb_mport *ports, int n, const char *name, char *list,
                       size_t size, char *hint, size_t hsize)
{
    size_t len = 0;
    const char **cand = lb__alloc(ctx, (size_t)(n ? n : 1) * sizeof *cand);
    list[0] = 0;
    hint[0] = 0;
    for (int i = 0; i < n && len < size; i++) {
        len += (size_t)snprintf(list + len, size - len, "%s%s", i ? ", " : "", ports[i].name);
    }
    if (n == 0) {
        snprintf(list, size, "none");
    }
    if (cand) {
        for (int i = 0; i < n; i++) {
            cand[i] = ports[i].name;
        }
        lb__suggest_text(hint, hsize, name, cand, n);
    }
    lb__free(ctx, cand);
}

/* ---- block parameters ---------------------------------------------------------------- */

static const lb_mparam *given_param(const lb_mblock *mb, const char *name)
{
    for (int i = 0; i < mb->n_params; i++) {
        if (strcmp(mb->params[i].name, name) == 0) {
            return &mb->params[i];
        }
    }
    return NULL;
}

static lb_status check_param_names(const lb_inst *in, lb_diag *diag)
{
    lb_context *ctx = in->sys->ctx;
    const lb_mblock *mb = in->mb;
    for (int i = 0; i < mb->n_params; i++) {
        int known = 0;
        for (int k = 0; k < in->type->n_params; k++) {
            known |= strcmp(in->type->params[k].name, mb->params[i].name) == 0;
        }
        for (int j = 0; j < i; j++) {
            if (strcmp(mb->params[j].name, mb->params[i].name) == 0) {
                lb__diag_at(diag, LB_ERR_MODEL, &mb->params[i].loc, in->path,
                            "block '%s': parameter '%s' is given twice", in->path,
                            mb->params[i].name);
                return LB_ERR_MODEL;
            }
        }
        if (!known) {
            char list[512] = "", hint[96] = "";
            size_t len = 0;
            const char **cand = lb__alloc(ctx, (size_t)(in->type->n_params + 1) * sizeof *cand);
            for (int k = 0; k < in->type->n_params && len < sizeof list; k++) {
                len += (size_t)snprintf(list + len, sizeof list - len, "%s%s", k ? ", " : "",
                                        in->type->params[k].name);
            }
            if (cand) {
                for (int k = 0; k < in->type->n_params; k++) {
                    cand[k] = in->type->params[k].name;
                }
                lb__suggest_text(hint, sizeof hint, mb->params[i].name, cand, in->type->n_params);
                lb__free(ctx, cand);
            }
            lb__diag_at(diag, LB_ERR_MODEL, &mb->params[i].loc, in->path,
                        "block '%s' (%s) has no parameter '%s'; its parameters are: %s%s", in->path,
                        in->type->name, mb->params[i].name, in->type->n_params ? list : "none",
                        hint);
            return LB_ERR_MODEL;
        }
    }
    return LB_OK;
}

static lb_status eval_params(lb_system *sys, lb_inst *in, lb_diag *diag)
{
    const lb_block_type *t = in->type;
    int n = t->n_params;
    lb_status st = check_param_names(in, diag);
    if (st != LB_OK) {
        return st;
    }
    in->params = lb__alloc(sys->ctx, (size_t)(n ? n : 1) * sizeof *in->params);
    in->pvals = lb__alloc(sys->ctx, (size_t)(n ? n : 1) * sizeof *in->pvals);
    if (!in->params || !in->pvals) {
        return LB_ERR_NOMEM;
    }
    for (int k = 0; k < n; k++) {
        const lb_param_decl *pd = &t->params[k];
        const lb_mparam *mp = given_param(in->mb, pd->name);
        const char *text = mp ? mp->value : pd->default_value;
        lb_param *p = &in->params[k];
        char what[128];
        p->kind = pd->kind;
        p->given = mp != NULL;
        if (!text) {
            lb__diag_at(diag, LB_ERR_MODEL, &in->mb->loc, in->path,
                        "block '%s' (%s) needs parameter '%s'", in->path, t->name, pd->name);
            return LB_ERR_MODEL;
        }
        if (pd->kind == LB_PARAM_STRING) {
            p->str = text;
            continue;
        }
        if (!mp && text[0] == 0) {
            continue; /* optional, not given: an empty matrix */
        }
        snprintf(what, sizeof what, "parameter '%s'", pd->name);
        st = lb__scope_eval_text(mp ? in->scope : sys->scopes[0], text,
                                 mp ? &mp->loc : &in->mb->loc, in->path, what, &in->pvals[k], diag);
        if (st != LB_OK) {
            return st;
        }
        p->rows = in->pvals[k].rows;
        p->cols = in->pvals[k].cols;
        p->v = in->pvals[k].v;
    }
    return LB_OK;
}

/* ---- instances and scopes ------------------------------------------------------------- */

static lb_status add_scope(lb_system *sys, lb_scope *s)
{
    lb_scope **a = lb__realloc(sys->ctx, sys->scopes, (size_t)(sys->n_scopes + 1) * sizeof *a);
    if (!a) {
        lb__scope_destroy(sys->ctx, s);
        return LB_ERR_NOMEM;
    }
    sys->scopes = a;
    sys->scopes[sys->n_scopes++] = s;
    return LB_OK;
}

static int add_inst(flat *f, const lb_mblock *mb, const lb_block_type *t, lb_scope *scope,
                    char *path)
{
    lb_context *ctx = f->sys->ctx;
    lb_system *sys = f->sys;
    lb_inst *in;
    if (sys->n_insts == f->cap_insts) {
        int cap = f->cap_insts ? 2 * f->cap_insts : 32;
        lb_inst *a = lb__realloc(sys->ctx, sys->insts, (size_t)cap * sizeof *a);
        drv_slot **d = lb__realloc(sys->ctx, f->in_drv, (size_t)cap * sizeof *d);
        if (a) {
            sys->insts = a;
        }
        if (d) {
            f->in_drv = d;
        }
        if (!a || !d) {
            lb__free(ctx, path);
            return -1;
        }
        f->cap_insts = cap;
    }
    in = &sys->insts[sys->n_insts];
    memset(in, 0, sizeof *in);
    in->path = path;
    in->type = t;
    in->mb = mb;
    in->scope = scope;
    in->sys = sys;
    in->hctx.in = in;
    in->hctx.blk = sys->n_insts;
    lb__host_init(&in->host, &in->hctx);
    f->in_drv[sys->n_insts] = NULL;
    return sys->n_insts++;
}

static int add_vport(flat *f, const char *sub_path, const lb_mport *p, int is_out,
                     const lb_mblock *owner)
{
    lb_context *ctx = f->sys->ctx;
    vport *v;
    if (f->n_vports == f->cap_vports) {
        int cap = f->cap_vports ? 2 * f->cap_vports : 32;
        vport *a = lb__realloc(ctx, f->vports, (size_t)cap * sizeof *a);
        if (!a) {
            return -1;
        }
        f->vports = a;
        f->cap_vports = cap;
    }
    v = &f->vports[f->n_vports];
    memset(v, 0, sizeof *v);
    v->name = join_path(ctx, sub_path, p->name);
    v->is_out = is_out;
    v->loc = &p->loc;
    v->owner = owner;
    if (!v->name) {
        return -1;
    }
    /* Port names are unique in their subsystem and paths are unique, so is the full name. */
    if (lb__names_add(&f->vport_index, v->name, strlen(v->name), f->n_vports) == -2) {
        lb__free(ctx, v->name);
        return -1;
    }
    return f->n_vports++;
}

/* ---- endpoints ------------------------------------------------------------------------ */

/* The virtual port called prefix.name (name alone at the root), or -1. */
static int find_vport(const flat *f, const char *prefix, const char *name)
{
    lb_context *ctx = f->sys->ctx;
    char small[256];
    size_t a = strlen(prefix), b = strlen(name), len = a ? a + 1 + b : b;
    char *key = len < sizeof small ? small : lb__alloc(ctx, len + 1);
    int v;
    if (!key) {
        return -1;
    }
    if (a) {
        memcpy(key, prefix, a);
        key[a] = '.';
        memcpy(key + a + 1, name, b + 1);
    } else {
        memcpy(key, name, b + 1);
    }
    v = lb__names_get(&f->vport_index, key, len);
    if (key != small) {
        lb__free(ctx, key);
    }
    return v;
}

/* "; did you mean 'X'?" for a block name of the scope, or "". name is name[0..len). */
static const char *block_suggest(lb_context *ctx, const scope_blocks *sb, const char *name,
                                 size_t len, char *buf, size_t size)
{
    const lb_msys *ms = sb->ms;
    const char **cand = lb__alloc(ctx, (size_t)(ms->n_blocks + 1) * sizeof *cand);
    char *word = lb__alloc(ctx, len + 1);
    buf[0] = 0;
    if (cand && word) {
        memcpy(word, name, len);
        word[len] = 0;
        for (int i = 0; i < ms->n_blocks; i++) {
            cand[i] = ms->blocks[i].name;
        }
        lb__suggest_text(buf, size, word, cand, ms->n_blocks);
    }
    lb__free(ctx, cand);
    lb__free(ctx, word);
    return buf;
}

/* Resolve an endpoint text in a scope. as_source: 1 when it is a connection's from. */
static lb_status resolve_end(flat *f, const scope_blocks *sb, const char *scope_path, int vin,
                             int vout, const char *text, int as_source, const lb_loc *loc, end *out)
{
    lb_context *ctx = f->sys->ctx;
    const lb_msys *ms = sb->ms;
    const char *dot = strchr(text, '.');
    const char *where = scope_path[0] ? scope_path : "the diagram";
    lb_system *sys = f->sys;
    char list[512], hint[96];
    if (!dot) {
        int v = find_vport(f, scope_path, text);
        int i = v >= vin && v < vin + ms->n_inports ? v - vin : -1;
        int o = v >= vout && v < vout + ms->n_outports ? v - vout : -1;
        if (as_source && i >= 0) {
            *out = (end){END_VIRT, vin + i, 0};
            return LB_OK;
        }
        if (!as_source && o >= 0) {
            *out = (end){END_VIRT, vout + o, 0};
            return LB_OK;
        }
        if (i >= 0 || o >= 0) {
            lb__diag_at(f->diag, LB_ERR_MODEL, loc, scope_path,
                        "'%s' is an %s of %s: it can only be %s", text,
                        i >= 0 ? "inport" : "outport", where,
                        i >= 0 ? "read (used in 'from')" : "written (used in 'to')");
        } else {
            if (as_source) {
                mport_list(ctx, ms->inports, ms->n_inports, text, list, sizeof list, hint,
                           sizeof hint);
            } else {
                mport_list(ctx, ms->outports, ms->n_outports, text, list, sizeof list, hint,
                           sizeof hint);
            }
            lb__diag_at(f->diag, LB_ERR_MODEL, loc, scope_path,
                        "endpoint '%s' names no %s of %s (write block.port for a block's "
                        "port); its %ss are: %s%s",
                        text, as_source ? "inport" : "outport", where,
                        as_source ? "inport" : "outport", list, hint);
        }
        return LB_ERR_MODEL;
    }
    {
        size_t blen = (size_t)(dot - text);
        int bi = lb__names_get(&sb->index, text, blen);
        const local *l = bi >= 0 ? &sb->locs[bi] : NULL;
        const char *port = dot + 1;
        if (!l) {
            lb__diag_at(f->diag, LB_ERR_MODEL, loc, scope_path,
                        "unknown block '%.*s' in endpoint '%s'%s", (int)blen, text, text,
                        block_suggest(ctx, sb, text, blen, hint, sizeof hint));
            return LB_ERR_MODEL;
        }
        if (l->inst < 0) {
            const lb_msys *sub = l->mb->sys;
            /* From outside, an outport is read and an inport is written. The ranges also keep a
             * connection from reaching a port of a subsystem nested deeper ("a.b.y"). */
            int v = find_vport(f, scope_path, text);
            int lo = as_source ? l->vout : l->vin, n = as_source ? sub->n_outports : sub->n_inports;
            int lo2 = as_source ? l->vin : l->vout;
            int n2 = as_source ? sub->n_inports : sub->n_outports;
            if (v >= lo && v < lo + n) {
                *out = (end){END_VIRT, v, 0};
                return LB_OK;
            }
            if (v >= lo2 && v < lo2 + n2) {
                lb__diag_at(f->diag, LB_ERR_MODEL, loc, scope_path,
                            "'%s' is an %s of subsystem '%s': from outside it can only be %s", port,
                            as_source ? "inport" : "outport", l->mb->name,
                            as_source ? "written (used in 'to')" : "read (used in 'from')");
                return LB_ERR_MODEL;
            }
            if (as_source) {
                mport_list(ctx, sub->outports, sub->n_outports, port, list, sizeof list, hint,
                           sizeof hint);
            } else {
                mport_list(ctx, sub->inports, sub->n_inports, port, list, sizeof list, hint,
                           sizeof hint);
            }
            lb__diag_at(f->diag, LB_ERR_MODEL, loc, scope_path,
                        "subsystem '%s' has no %s '%s'; its %ss are: %s%s", l->mb->name,
                        as_source ? "outport" : "inport", port, as_source ? "outport" : "inport",
                        list, hint);
            return LB_ERR_MODEL;
        }
        {
            const lb_inst *in = &sys->insts[l->inst];
            int k = lb__port_find(in, !as_source, port);
            if (k < 0) {
                port_list(in, !as_source, list, sizeof list);
                lb__diag_at(f->diag, LB_ERR_MODEL, loc, in->path,
                            "block '%s' (%s) has no %s '%s'; its %ss are: %s%s", in->path,
                            in->type->name, as_source ? "output" : "input", port,
                            as_source ? "output" : "input", list,
                            port_suggest(in, !as_source, port, hint, sizeof hint));
                return LB_ERR_MODEL;
            }
            *out = (end){as_source ? END_OUT : END_IN, l->inst, k};
            return LB_OK;
        }
    }
}

static lb_status set_driver(flat *f, const end *dst, const end *src, const lb_loc *loc,
                            const char *text)
{
    end *slot;
    const lb_loc **slot_loc;
    if (dst->kind == END_IN) {
        drv_slot *d = &f->in_drv[dst->a][dst->b];
        slot = &d->drv;
        slot_loc = &d->loc;
    } else {
        slot = &f->vports[dst->a].drv;
        slot_loc = &f->vports[dst->a].drv_loc;
    }
    if (slot->kind != END_NONE) {
        lb__diag_at(f->diag, LB_ERR_MODEL, loc, "",
                    "'%s' is driven twice (it is already connected at line %d)", text,
                    (*slot_loc)->line);
        return LB_ERR_MODEL;
    }
    *slot = *src;
    *slot_loc = loc;
    return LB_OK;
}

static lb_status connect_scope(flat *f, const scope_blocks *sb, const char *path, int vin, int vout)
{
    const lb_msys *ms = sb->ms;
    for (int c = 0; c < ms->n_conns; c++) {
        const lb_mconn *mc = &ms->conns[c];
        end src, dst;
        lb_status st = resolve_end(f, sb, path, vin, vout, mc->from, 1, &mc->loc, &src);
        if (st != LB_OK) {
            return st;
        }
        if (mc->n_to == 0) {
            lb__diag_at(f->diag, LB_ERR_MODEL, &mc->loc, path, "connection from '%s' goes nowhere",
                        mc->from);
            return LB_ERR_MODEL;
        }
        for (int k = 0; k < mc->n_to; k++) {
            st = resolve_end(f, sb, path, vin, vout, mc->to[k], 0, &mc->loc, &dst);
            if (st == LB_OK) {
                st = set_driver(f, &dst, &src, &mc->loc, mc->to[k]);
            }
            if (st != LB_OK) {
                return st;
            }
        }
    }
    return LB_OK;
}

/* ---- the walk ------------------------------------------------------------------------- */

/* Check the block names of a scope and index them (sb->index: name -> position). */
static lb_status check_names(flat *f, scope_blocks *sb, const char *path)
{
    const lb_msys *ms = sb->ms;
    for (int i = 0; i < ms->n_blocks; i++) {
        const lb_mblock *b = &ms->blocks[i];
        int j;
        if (!valid_name(b->name)) {
            lb__diag_at(f->diag, LB_ERR_MODEL, &b->loc, path,
                        "bad block name '%s': use letters, digits and '_', not starting with a "
                        "digit",
                        b->name ? b->name : "");
            return LB_ERR_MODEL;
        }
        j = lb__names_add(&sb->index, b->name, strlen(b->name), i);
        if (j == -2) {
            return LB_ERR_NOMEM;
        }
        if (j >= 0) {
            lb__diag_at(f->diag, LB_ERR_MODEL, &b->loc, path,
                        "duplicate block name '%s' (first defined at line %d)", b->name,
                        ms->blocks[j].loc.line);
            return LB_ERR_MODEL;
        }
    }
    return LB_OK;
}

/* The registered type called name, through an index of the registry built on first use. */
static const lb_block_type *find_type(flat *f, const char *name)
{
    lb_context *ctx = f->sys->ctx;
    int i;
    if (f->type_index.n == 0) {
        for (int k = 0; k < ctx->n_types; k++) {
            const char *tn = ctx->types[k].type->name;
            if (lb__names_add(&f->type_index, tn, strlen(tn), k) == -2) {
                return lb_context_find_type(ctx, name); /* no memory for the index: scan */
            }
        }
    }
    i = lb__names_find(&f->type_index, name);
    return i >= 0 ? ctx->types[i].type : NULL;
}

/* "; did you mean 'X'?" for a misspelt block type, or "". */
static const char *type_suggest(const flat *f, const char *name, char *buf, size_t size)
{
    lb_context *ctx = f->sys->ctx;
    const char **cand = lb__alloc(ctx, (size_t)(ctx->n_types + 1) * sizeof *cand);
    buf[0] = 0;
    if (cand) {
        for (int k = 0; k < ctx->n_types; k++) {
            cand[k] = ctx->types[k].type->name;
        }
        lb__suggest_text(buf, size, name, cand, ctx->n_types);
        lb__free(ctx, cand);
    }
    return buf;
}

static lb_status create_block(flat *f, const lb_mblock *mb, lb_scope *scope, const char *prefix,
                              int *inst_out)
{
    lb_context *ctx = f->sys->ctx;
    lb_system *sys = f->sys;
    const lb_block_type *t = find_type(f, mb->type);
    char *path = join_path(ctx, prefix, mb->name);
    int idx;
    lb_status st;
    if (!path) {
        return LB_ERR_NOMEM;
    }
    if (!t) {
        char hint[96];
        lb__diag_at(f->diag, LB_ERR_MODEL, &mb->loc, path, "unknown block type '%s' (block '%s')%s",
                    mb->type, path, type_suggest(f, mb->type, hint, sizeof hint));
        lb__free(ctx, path);
        return LB_ERR_MODEL;
    }
    if (ctx->budget && ctx->budget->lim.blocks > 0 &&
        (double)sys->n_insts + 1 > ctx->budget->lim.blocks) {
        /* Subsystems that include a file twice double the blocks per level: a few small files
         * would otherwise take hours and gigabytes before anything else is checked. */
        char what[160];
        snprintf(what, sizeof what, "the diagram instantiates more than %d blocks (at '%s')",
                 sys->n_insts, path);
        lb__budget_refuse(f->diag, &mb->loc, "", "blocks", ctx->budget->lim.blocks, what);
        lb__free(ctx, path);
        return LB_ERR_MODEL;
    }
    idx = add_inst(f, mb, t, scope, path);
    if (idx < 0) {
        return LB_ERR_NOMEM;
    }
    st = eval_params(sys, &sys->insts[idx], f->diag);
    if (st == LB_OK) {
        st = lb__inst_setup(sys, idx, 0, f->diag);
    }
    if (st == LB_OK) {
        int n = sys->insts[idx].n_in;
        f->in_drv[idx] = lb__alloc(sys->ctx, (size_t)(n ? n : 1) * sizeof(drv_slot));
        if (!f->in_drv[idx]) {
            st = LB_ERR_NOMEM;
        }
    }
    *inst_out = idx;
    return st;
}

static lb_status walk(flat *f, const lb_msys *ms, lb_scope *scope, const char *prefix, int vin,
                      int vout, int depth)
{
    lb_context *ctx = f->sys->ctx;
    lb_system *sys = f->sys;
    scope_blocks sb;
    lb_status st;
    if (depth > 64) {
        lb__diag_at(f->diag, LB_ERR_MODEL, NULL, prefix, "subsystems nested deeper than 64");
        return LB_ERR_MODEL;
    }
    sb.ms = ms;
    lb__names_init(&sb.index, NULL);
    sb.locs = lb__alloc(ctx, (ms->n_blocks > 0 ? (size_t)ms->n_blocks : 1) * sizeof *sb.locs);
    st = sb.locs ? check_names(f, &sb, prefix) : LB_ERR_NOMEM;
    /* Subsystem scopes first, so a block's parameters can depend on nothing below it but its
     * own scope chain, and overrides are in place before anything is evaluated lazily. */
    for (int i = 0; i < ms->n_blocks && st == LB_OK; i++) {
        const lb_mblock *mb = &ms->blocks[i];
        local *l = &sb.locs[i];
        l->mb = mb;
        l->inst = -1;
        if (!mb->sys) {
            continue;
        }
        {
            char *path = join_path(ctx, prefix, mb->name);
            lb_scope *child = path ? lb__scope_create(sys->ctx, scope, path, mb->sys) : NULL;
            if (!child) {
                lb__free(ctx, path);
                st = LB_ERR_NOMEM;
                break;
            }
            st = add_scope(sys, child);
            if (st == LB_OK) {
                l->scope = child;
                st = lb__scope_override(child, mb, scope, f->diag);
            }
            l->vin = f->n_vports;
            for (int k = 0; k < mb->sys->n_inports && st == LB_OK; k++) {
                st = add_vport(f, path, &mb->sys->inports[k], 0, mb) < 0 ? LB_ERR_NOMEM : LB_OK;
            }
            l->vout = f->n_vports;
            for (int k = 0; k < mb->sys->n_outports && st == LB_OK; k++) {
                st = add_vport(f, path, &mb->sys->outports[k], 1, mb) < 0 ? LB_ERR_NOMEM : LB_OK;
            }
            lb__free(ctx, path);
        }
    }
    for (int i = 0; i < ms->n_blocks && st == LB_OK; i++) {
        if (!ms->blocks[i].sys) {
            st = create_block(f, &ms->blocks[i], scope, prefix, &sb.locs[i].inst);
        }
    }
    if (st == LB_OK) {
        st = connect_scope(f, &sb, prefix, vin, vout);
    }
    lb__names_free(&sb.index); /* the children do not need this scope's names */
    for (int i = 0; i < ms->n_blocks && st == LB_OK; i++) {
        const lb_mblock *mb = &ms->blocks[i];
        if (mb->sys) {
            char *path = join_path(ctx, prefix, mb->name);
            st = path ? walk(f, mb->sys, sb.locs[i].scope, path, sb.locs[i].vin, sb.locs[i].vout,
                             depth + 1)
                      : LB_ERR_NOMEM;
            lb__free(ctx, path);
        }
    }
    lb__free(ctx, sb.locs);
    return st;
}

/* ---- driver resolution ---------------------------------------------------------------- */

/* An input fed from a subsystem inport that nothing drives: the fix is at the subsystem's use,
 * so the error points at the subsystem element (in the caller's file) and names the inport's
 * declaration (maybe in the src= file) as a note. */
static void report_open_inport(flat *f, const vport *vp, const lb_inst *in, const char *pname)
{
    const char *dot = strrchr(vp->name, '.');
    size_t plen = dot ? (size_t)(dot - vp->name) : 0;
    char sub[256];
    snprintf(sub, sizeof sub, "%.*s", (int)plen, vp->name);
    lb__diag_at(f->diag, LB_ERR_MODEL, &vp->owner->loc, sub,
                "subsystem '%s' leaves its inport '%s' unconnected: connect a signal to '%s.%s' "
                "(the inport feeds input '%s' of block '%s'); note: %s:%d:%d: inport '%s' is "
                "declared here",
                sub, dot + 1, vp->owner->name, dot + 1, pname, in->path,
                vp->loc->file ? vp->loc->file : "", vp->loc->line, vp->loc->col, dot + 1);
}

static lb_status resolve_inputs(flat *f)
{
    lb_system *sys = f->sys;
    for (int b = 0; b < sys->n_insts; b++) {
        lb_inst *in = &sys->insts[b];
        in->in_src = lb__alloc(sys->ctx, (size_t)(in->n_in ? in->n_in : 1) * sizeof *in->in_src);
        if (!in->in_src) {
            return LB_ERR_NOMEM;
        }
        for (int i = 0; i < in->n_in; i++) {
            end e = f->in_drv[b][i].drv;
            const vport *via = NULL;
            char pname[64];
            int guard = 0;
            while (e.kind == END_VIRT && guard++ < 100000) {
                via = &f->vports[e.a];
                e = f->vports[e.a].drv;
            }
            if (e.kind != END_OUT) {
                lb__port_name(in, 1, i, pname, sizeof pname);
                if (via && via->owner && !via->is_out && strrchr(via->name, '.')) {
                    report_open_inport(f, via, in, pname);
                } else if (via) {
                    lb__inst_error(in, f->diag, LB_ERR_MODEL,
                                   "subsystem port '%s' is not connected (it feeds input '%s' of "
                                   "block '%s')",
                                   via->name, pname, in->path);
                } else {
                    lb__inst_error(in, f->diag, LB_ERR_MODEL,
                                   "input '%s' of block '%s' (%s) is not connected", pname,
                                   in->path, in->type->name);
                }
                return LB_ERR_MODEL;
            }
            in->in_src[i].blk = e.a;
            in->in_src[i].port = e.b;
        }
    }
    return LB_OK;
}

/* Follow a vport to the block output behind it; END_NONE when nothing drives it. */
static end vport_source(const flat *f, int v)
{
    end e = f->vports[v].drv;
    int guard = 0;
    while (e.kind == END_VIRT && guard++ < 100000) {
        e = f->vports[e.a].drv;
    }
    return e;
}

/* "; did you mean 'X'?" for a signal name: the closest block path or subsystem port, or, for
 * "blk.port" with a misspelt block, the closest block with that port. */
static const char *signal_suggest(const flat *f, const char *text, char *buf, size_t size)
{
    lb_context *ctx = f->sys->ctx;
    const lb_system *sys = f->sys;
    int n = sys->n_insts + f->n_vports;
    const char **cand = lb__alloc(ctx, (size_t)(n + 1) * sizeof *cand);
    const char *dot = strrchr(text, '.');
    buf[0] = 0;
    if (!cand) {
        return buf;
    }
    if (dot) {
        char *head = lb__strndup(ctx, text, (size_t)(dot - text));
        int m = 0;
        const char *pick;
        for (int b = 0; head && b < sys->n_insts; b++) {
            if (lb__port_find(&sys->insts[b], 0, dot + 1) >= 0) {
                cand[m++] = sys->insts[b].path;
            }
        }
        pick = head ? lb__suggest(head, cand, m) : NULL;
        lb__free(ctx, head);
        if (pick) {
            snprintf(buf, size, "; did you mean '%s%s'?", pick, dot);
            lb__free(ctx, cand);
            return buf;
        }
    }
    for (int b = 0; b < sys->n_insts; b++) {
        cand[b] = sys->insts[b].path;
    }
    for (int v = 0; v < f->n_vports; v++) {
        cand[sys->n_insts + v] = f->vports[v].name;
    }
    lb__suggest_text(buf, size, text, cand, n);
    lb__free(ctx, cand);
    return buf;
}

/* text names a subsystem (its path): log its only outport, or say which ones there are. */
static lb_status subsystem_signal(flat *f, const char *text, const lb_loc *loc, lb_src *out,
                                  int *found)
{
    size_t len = strlen(text), used = 0;
    int n_out = 0, n_ports = 0, only = -1;
    char list[512] = "";
    *found = 0;
    for (int v = 0; v < f->n_vports; v++) {
        const char *name = f->vports[v].name;
        if (!f->vports[v].owner || strncmp(name, text, len) != 0 || name[len] != '.' ||
            strchr(name + len + 1, '.')) {
            continue;
        }
        n_ports++;
        if (f->vports[v].is_out) {
            if (used < sizeof list) {
                used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", n_out ? ", " : "",
                                         name);
            }
            n_out++;
            only = v;
        }
    }
    if (n_ports == 0) {
        return LB_OK; /* not a subsystem */
    }
    *found = 1;
    if (n_out == 1) {
        end e = vport_source(f, only);
        if (e.kind != END_OUT) {
            lb__diag_at(f->diag, LB_ERR_MODEL, loc, "", "logged signal '%s' is not connected",
                        f->vports[only].name);
            return LB_ERR_MODEL;
        }
        out->blk = e.a;
        out->port = e.b;
        return LB_OK;
    }
    if (n_out == 0) {
        lb__diag_at(f->diag, LB_ERR_MODEL, loc, text,
                    "logged signal '%s' is a subsystem without outports: log a block inside it "
                    "('%s.<block>.<port>')",
                    text, text);
    } else {
        lb__diag_at(f->diag, LB_ERR_MODEL, loc, text,
                    "logged signal '%s' is ambiguous: subsystem '%s' has %d outports (%s); log one "
                    "of them",
                    text, text, n_out, list);
    }
    return LB_ERR_MODEL;
}

/* text = "sub.nope" where sub (text[0..len)) is a subsystem without a port "nope": report it
 * with the ports it has and return 1; 0 when text[0..len) is no subsystem. */
static int subsystem_port_error(flat *f, const char *text, size_t len, const lb_loc *loc)
{
    lb_context *ctx = f->sys->ctx;
    size_t used = 0;
    int n = 0;
    char list[512] = "", hint[96] = "";
    const char **cand = lb__alloc(ctx, (size_t)(f->n_vports + 1) * sizeof *cand);
    for (int v = 0; v < f->n_vports; v++) {
        const char *name = f->vports[v].name;
        if (!f->vports[v].owner || strncmp(name, text, len) != 0 || name[len] != '.' ||
            strchr(name + len + 1, '.')) {
            continue;
        }
        if (used < sizeof list) {
            used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", n ? ", " : "",
                                     name + len + 1);
        }
        if (cand) {
            cand[n] = name + len + 1;
        }
        n++;
    }
    if (n > 0) {
        if (cand) {
            lb__suggest_text(hint, sizeof hint, text + len + 1, cand, n);
        }
        lb__diag_at(f->diag, LB_ERR_MODEL, loc, "",
                    "logged signal '%s': subsystem '%.*s' has no port '%s'; its ports are: %s%s",
                    text, (int)len, text, text + len + 1, list, hint);
    }
    lb__free(ctx, cand);
    return n > 0;
}

/* Resolve a signal path from the root ("airframe.theta", "plant.y", "plant", or a subsystem
 * with one outport) to the block output behind it. */
static lb_status resolve_signal(flat *f, const char *text, const lb_loc *loc, lb_src *out)
{
    lb_system *sys = f->sys;
    const char *dot = strrchr(text, '.');
    int v = lb__names_find(&f->vport_index, text);
    int b = lb__names_find(&sys->block_index, text);
    char hint[160];
    if (v >= 0) {
        end e = vport_source(f, v);
        if (e.kind != END_OUT) {
            lb__diag_at(f->diag, LB_ERR_MODEL, loc, "", "logged signal '%s' is not connected",
                        text);
            return LB_ERR_MODEL;
        }
        out->blk = e.a;
        out->port = e.b;
        return LB_OK;
    }
    if (b >= 0) {
        const lb_inst *in = &sys->insts[b];
        if (in->n_out != 1) {
            lb__diag_at(f->diag, LB_ERR_MODEL, loc, in->path,
                        "block '%s' has %d outputs: log one of them as '%s.<port>'", in->path,
                        in->n_out, in->path);
            return LB_ERR_MODEL;
        }
        out->blk = b;
        out->port = 0;
        return LB_OK;
    }
    if (dot) {
        b = lb__names_get(&sys->block_index, text, (size_t)(dot - text));
        if (b >= 0) {
            const lb_inst *in = &sys->insts[b];
            int k = lb__port_find(in, 0, dot + 1);
            char list[256];
            if (k >= 0) {
                out->blk = b;
                out->port = k;
                return LB_OK;
            }
            port_list(in, 0, list, sizeof list);
            lb__diag_at(f->diag, LB_ERR_MODEL, loc, in->path,
                        "logged signal '%s': block '%s' (%s) has no output '%s'; its outputs are: "
                        "%s%s",
                        text, in->path, in->type->name, dot + 1, list,
                        port_suggest(in, 0, dot + 1, hint, sizeof hint));
            return LB_ERR_MODEL;
        }
        if (subsystem_port_error(f, text, (size_t)(dot - text), loc)) {
            return LB_ERR_MODEL;
        }
    }
    {
        int found;
        lb_status st = subsystem_signal(f, text, loc, out, &found);
        if (found || st != LB_OK) {
            return st;
        }
    }
    lb__diag_at(f->diag, LB_ERR_MODEL, loc, "", "logged signal '%s' names no block output%s", text,
                signal_suggest(f, text, hint, sizeof hint));
    return LB_ERR_MODEL;
}

static lb_status resolve_logs(flat *f)
{
    lb_context *ctx = f->sys->ctx;
    lb_system *sys = f->sys;
    const lb_model *m = sys->model;
    int n = m->n_logs;
    if (n == 0) {
        /* No log entries: log every block output, named by its path. */
        for (int b = 0; b < sys->n_insts; b++) {
            n += sys->insts[b].n_out;
        }
    }
    sys->logs = lb__alloc(sys->ctx, (size_t)(n ? n : 1) * sizeof *sys->logs);
    if (!sys->logs) {
        return LB_ERR_NOMEM;
    }
    if (m->n_logs == 0) {
        for (int b = 0; b < sys->n_insts; b++) {
            const lb_inst *in = &sys->insts[b];
            for (int o = 0; o < in->n_out; o++) {
                char pname[64];
                lb_logsig *l = &sys->logs[sys->n_logs++];
                l->src = (lb_src){b, o};
                l->name = in->n_out == 1 ? lb__ctx_strdup(ctx, in->path)
                                         : join_path(ctx, in->path,
                                                     lb__port_name(in, 0, o, pname, sizeof pname));
                if (!l->name) {
                    return LB_ERR_NOMEM;
                }
            }
        }
        return LB_OK;
    }
    for (int i = 0; i < m->n_logs; i++) {
        const lb_mlog *ml = &m->logs[i];
        lb_logsig *l = &sys->logs[sys->n_logs];
        lb_status st = resolve_signal(f, ml->signal, &ml->loc, &l->src);
        if (st != LB_OK) {
            return st;
        }
        l->name = lb__ctx_strdup(ctx, ml->name ? ml->name : ml->signal);
        if (!l->name) {
            return LB_ERR_NOMEM;
        }
        sys->n_logs++;
    }
    return LB_OK;
}

/* Remember what each connected subsystem port resolves to, for naming signals later. */
static lb_status keep_aliases(flat *f)
{
    lb_context *ctx = f->sys->ctx;
    lb_system *sys = f->sys;
    sys->aliases = lb__alloc(sys->ctx, (size_t)(f->n_vports + 1) * sizeof *sys->aliases);
    if (!sys->aliases) {
        return LB_ERR_NOMEM;
    }
    lb__names_init(&sys->alias_index, sys->ctx);
    for (int v = 0; v < f->n_vports; v++) {
        end e = vport_source(f, v);
        lb_alias *a = &sys->aliases[sys->n_aliases];
        if (e.kind != END_OUT) {
            continue;
        }
        a->name = lb__ctx_strdup(ctx, f->vports[v].name);
        if (!a->name) {
            return LB_ERR_NOMEM;
        }
        a->src = (lb_src){e.a, e.b};
        sys->n_aliases++;
        if (lb__names_add(&sys->alias_index, a->name, strlen(a->name), sys->n_aliases - 1) == -2) {
            return LB_ERR_NOMEM;
        }
    }
    return LB_OK;
}

/* Index every block path: signal names, log entries and the run-time lookups go through it. */
static lb_status index_blocks(lb_system *sys)
{
    lb__names_init(&sys->block_index, sys->ctx);
    for (int b = 0; b < sys->n_insts; b++) {
        const char *p = sys->insts[b].path;
        if (lb__names_add(&sys->block_index, p, strlen(p), b) == -2) {
            return LB_ERR_NOMEM;
        }
    }
    return LB_OK;
}

int lb__find_signal(const lb_system *sys, const char *name, lb_src *out)
{
    int a = lb__names_find(&sys->alias_index, name);
    int b = lb__names_find(&sys->block_index, name);
    const char *dot = strrchr(name, '.');
    if (a >= 0) {
        *out = sys->aliases[a].src;
        return 0;
    }
    if (b >= 0 && sys->insts[b].n_out == 1) {
        *out = (lb_src){b, 0};
        return 0;
    }
    if (dot) {
        b = lb__names_get(&sys->block_index, name, (size_t)(dot - name));
        if (b >= 0) {
            int k = lb__port_find(&sys->insts[b], 0, dot + 1);
            if (k >= 0) {
                *out = (lb_src){b, k};
                return 0;
            }
        }
    }
    return -1;
}

lb_status lb__flatten(lb_system *sys, lb_diag *diag)
{
    lb_context *ctx = sys->ctx;
    flat f;
    lb_scope *root;
    lb_status st;
    memset(&f, 0, sizeof f);
    f.sys = sys;
    f.diag = diag;
    lb__names_init(&f.vport_index, NULL);
    lb__names_init(&f.type_index, NULL);
    root = lb__scope_create(sys->ctx, NULL, "", &sys->model->root);
    if (!root) {
        return LB_ERR_NOMEM;
    }
    st = add_scope(sys, root);
    {
        /* A file meant for src= has ports of its own; run directly, they are virtual ports
         * that nothing drives, reported only if something reads them. */
        const lb_msys *ms = &sys->model->root;
        int vin = f.n_vports, vout;
        for (int k = 0; k < ms->n_inports && st == LB_OK; k++) {
            st = add_vport(&f, "", &ms->inports[k], 0, NULL) < 0 ? LB_ERR_NOMEM : LB_OK;
        }
        vout = f.n_vports;
        for (int k = 0; k < ms->n_outports && st == LB_OK; k++) {
            st = add_vport(&f, "", &ms->outports[k], 1, NULL) < 0 ? LB_ERR_NOMEM : LB_OK;
        }
        if (st == LB_OK) {
            st = walk(&f, ms, root, "", vin, vout, 0);
        }
    }
    if (st == LB_OK) {
        st = index_blocks(sys);
    }
    for (int s = 0; st == LB_OK && s < sys->n_scopes; s++) {
        st = lb__scope_eval_all(sys->scopes[s], diag);
    }
    if (st == LB_OK) {
        st = resolve_inputs(&f);
    }
    if (st == LB_OK) {
        st = resolve_logs(&f);
    }
    if (st == LB_OK) {
        st = keep_aliases(&f);
    }
    for (int v = 0; v < f.n_vports; v++) {
        lb__free(ctx, f.vports[v].name);
    }
    lb__free(ctx, f.vports);
    lb__names_free(&f.vport_index);
    lb__names_free(&f.type_index);
    for (int b = 0; b < sys->n_insts; b++) {
        lb__free(sys->ctx, f.in_drv[b]);
    }
    lb__free(sys->ctx, f.in_drv);
    return st;
}
