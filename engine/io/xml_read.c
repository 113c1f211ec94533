/*
 * XML diagram reader: libxml2 parses the text into a tree, this file checks it against the
 * diagram format and copies it into an lb_model.
 *
 * libxml2 nodes carry a line but no column, and their line is where the start tag ends, so
 * every element's position is found again in the raw text: elements are visited in document
 * order, and the next "<name" start tag after the previous element's is the one being read.
 *
 * Untrusted input: no network, no external DTD, no entity substitution; a DOCTYPE is refused
 * outright (before libxml2 sees it), so entity expansion cannot happen at all.
 */
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/suggest.h"
#include "engine/io/io.h"

typedef enum scope_kind { SCOPE_ROOT, SCOPE_INCLUDE, SCOPE_SUBSYSTEM } scope_kind;

typedef struct xr {
    lb_io_load *L;
    lb_context *ctx; /* the model's: the tree is made in its memory */
    const char *file;
    const char *text;
    size_t len;
    size_t cursor; /* just past the '<' of the last element located */
    /* Incremental line counting: offsets only move forward, except for rare look-backs. */
    size_t lc_off, lc_start;
    int lc_line;
    /* First libxml2 error. */
    int have_err;
    int err_line, err_col;
    char err_msg[512];
} xr;

/* An element being read and where it starts. */
typedef struct elem {
    xmlNode *n;
    const char *name;
    size_t off;
    int found;
    lb_loc loc;
} elem;

/* ---- positions ------------------------------------------------------------------------- */

static void linecol(xr *X, size_t off, int *line, int *col)
{
    if (off < X->lc_off) {
        X->lc_off = 0;
        X->lc_start = 0;
        X->lc_line = 1;
    }
    for (; X->lc_off < off; X->lc_off++) {
        if (X->text[X->lc_off] == '\n') {
            X->lc_line++;
            X->lc_start = X->lc_off + 1;
        }
    }
    *line = X->lc_line;
    *col = (int)(off - X->lc_start) + 1;
}

static int starts(const xr *X, size_t off, const char *s)
{
    size_t n = strlen(s);
    return off + n <= X->len && memcmp(X->text + off, s, n) == 0;
}

/* Offset just past the next occurrence of end at or after off (X->len when there is none). */
static size_t skip_past(const xr *X, size_t off, const char *end)
{
    while (off < X->len && !starts(X, off, end)) {
        off++;
    }
    return off < X->len ? off + strlen(end) : X->len;
}

static int is_name_end(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '/' || c == '>';
}

/* Offset of the next start tag <name after from, skipping comments, CDATA and PIs. */
static int find_tag(const xr *X, size_t from, const char *name, size_t *at)
{
    size_t n = strlen(name), off = from;
    while (off < X->len) {
        if (X->text[off] != '<') {
            off++;
        } else if (starts(X, off, "<!--")) {
            off = skip_past(X, off + 4, "-->");
        } else if (starts(X, off, "<![CDATA[")) {
            off = skip_past(X, off + 9, "]]>");
        } else if (starts(X, off, "<?")) {
            off = skip_past(X, off + 2, "?>");
        } else if (off + 1 + n < X->len && memcmp(X->text + off + 1, name, n) == 0 &&
                   is_name_end(X->text[off + 1 + n])) {
            *at = off;
            return 1;
        } else {
            off++;
        }
    }
    return 0;
}

static void elem_begin(xr *X, xmlNode *n, elem *e)
{
    memset(e, 0, sizeof *e);
    e->n = n;
    e->name = (const char *)n->name;
    e->loc.file = X->file;
    if (find_tag(X, X->cursor, e->name, &e->off)) {
        e->found = 1;
        X->cursor = e->off + 1;
        linecol(X, e->off, &e->loc.line, &e->loc.col);
    } else {
        e->loc.line = (int)xmlGetLineNo(n);
    }
}

/* Location of attribute attr in e's start tag (the element's location when not found). */
static lb_loc attr_loc(xr *X, const elem *e, const char *attr)
{
    lb_loc loc = e->loc;
    size_t off, n = strlen(attr);
    if (!e->found) {
        return loc;
    }
    off = e->off + 1 + strlen(e->name);
    while (off < X->len && X->text[off] != '>') {
        char c = X->text[off];
        if (c == '"' || c == '\'') {
            off = skip_past(X, off + 1, c == '"' ? "\"" : "'");
            continue;
        }
        if ((c == ' ' || c == '\t' || c == '\n' || c == '\r') && off + 1 + n < X->len &&
            memcmp(X->text + off + 1, attr, n) == 0) {
            char d = X->text[off + 1 + n];
            if (d == '=' || d == ' ' || d == '\t' || d == '\n' || d == '\r') {
                linecol(X, off + 1, &loc.line, &loc.col);
                return loc;
            }
        }
        off++;
    }
    return loc;
}

/* ---- errors ---------------------------------------------------------------------------- */

static lb_status fail(xr *X, lb_status st, const lb_loc *loc, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static lb_status fail(xr *X, lb_status st, const lb_loc *loc, const char *fmt, ...)
{
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    lb__diag_at(X->L->diag, st, loc, NULL, "%s", msg);
    return st;
}

static lb_status nomem(xr *X, const elem *e)
{
    return fail(X, LB_ERR_NOMEM, &e->loc, "out of memory");
}

/* ---- attributes ------------------------------------------------------------------------ */

static lb_status check_attrs(xr *X, const elem *e, const char *const *allowed)
{
    xmlAttr *a;
    for (a = e->n->properties; a != NULL; a = a->next) {
        const char *const *k;
        for (k = allowed; *k != NULL; k++) {
            if (strcmp(*k, (const char *)a->name) == 0) {
                break;
            }
        }
        if (*k == NULL) {
            lb_loc loc = attr_loc(X, e, (const char *)a->name);
            char hint[96];
            return fail(X, LB_ERR_MODEL, &loc, "unknown attribute '%s' on <%s>%s",
                        (const char *)a->name, e->name,
                        lb__suggest_text(hint, sizeof hint, (const char *)a->name, allowed,
                                         (int)(k - allowed)));
        }
    }
    return LB_OK;
}

/* The value of attribute name as a new string; *out is NULL when it is absent and optional.
 * Only a parameter value may be empty (names, types and endpoints never are). */
static lb_status get_attr(xr *X, const elem *e, const char *name, int required, char **out)
{
    xmlChar *v = xmlGetProp(e->n, (const xmlChar *)name);
    *out = NULL;
    if (v == NULL) {
        if (required) {
            return fail(X, LB_ERR_MODEL, &e->loc, "<%s> needs a '%s' attribute", e->name, name);
        }
        return LB_OK;
    }
    if (v[0] == '\0' && strcmp(name, "value") != 0) {
        lb_loc loc = attr_loc(X, e, name);
        xmlFree(v);
        return fail(X, LB_ERR_MODEL, &loc, "<%s> '%s' must not be empty", e->name, name);
    }
    *out = lb__strdup(X->ctx, (const char *)v);
    xmlFree(v);
    return *out != NULL ? LB_OK : nomem(X, e);
}

/* Text between child elements may only be blanks; comments and PIs are skipped. *is_elem
 * tells the caller to read the node as an element. */
static lb_status check_node(xr *X, const elem *parent, xmlNode *c, int *is_elem)
{
    const xmlChar *s;
    *is_elem = 0;
    switch (c->type) {
    case XML_ELEMENT_NODE:
        *is_elem = 1;
        return LB_OK;
    case XML_COMMENT_NODE:
    case XML_PI_NODE:
        return LB_OK;
    case XML_TEXT_NODE:
        for (s = c->content; s != NULL && *s != '\0'; s++) {
            if (*s != ' ' && *s != '\t' && *s != '\n' && *s != '\r') {
                return fail(X, LB_ERR_MODEL, &parent->loc, "unexpected text in <%s>", parent->name);
            }
        }
        return LB_OK;
    default:
        return fail(X, LB_ERR_MODEL, &parent->loc, "unexpected content in <%s>", parent->name);
    }
}

/* An element that must have no element children (ports, connections, logs, parameters). */
static lb_status check_empty(xr *X, const elem *e)
{
    xmlNode *c;
    int is_elem;
    lb_status rc;
    for (c = e->n->children; c != NULL; c = c->next) {
        rc = check_node(X, e, c, &is_elem);
        if (rc != LB_OK) {
            return rc;
        }
        if (is_elem) {
            elem ce;
            elem_begin(X, c, &ce);
            return fail(X, LB_ERR_MODEL, &ce.loc, "unknown element <%s> in <%s>", ce.name, e->name);
        }
    }
    return LB_OK;
}

/* ---- elements -------------------------------------------------------------------------- */

/* <param name="" value=""/> appended to p (defs, block parameters or overrides). defs_of: the
 * scope when p is its <parameters> (duplicates are then found through its index). */
static lb_status read_param(xr *X, const elem *e, lb_mparam **p, int *n, lb_msys *defs_of)
{
    static const char *const attrs[] = {"name", "value", NULL};
    char *name = NULL, *value = NULL;
    lb_mparam *slot;
    lb_status rc;

    rc = check_attrs(X, e, attrs);
    if (rc == LB_OK) {
        rc = check_empty(X, e);
    }
    if (rc == LB_OK) {
        rc = get_attr(X, e, "name", 1, &name);
    }
    if (rc == LB_OK) {
        rc = get_attr(X, e, "value", 1, &value);
    }
    if (rc == LB_OK &&
        (defs_of ? lb__mdef_find(defs_of, name) : lb__mparam_find(*p, *n, name)) >= 0) {
        rc = fail(X, LB_ERR_MODEL, &e->loc, "duplicate parameter '%s'", name);
    }
    if (rc == LB_OK) {
        slot = lb__array_push(X->ctx, p, n, sizeof **p);
        if (slot == NULL) {
            rc = nomem(X, e);
        } else {
            slot->name = name;
            slot->value = value;
            slot->loc = e->loc;
            return LB_OK;
        }
    }
    lb__mem_free(X->ctx, name);
    lb__mem_free(X->ctx, value);
    return rc;
}

static lb_status read_parameters(xr *X, const elem *e, lb_msys *sys)
{
    static const char *const attrs[] = {NULL};
    xmlNode *c;
    int is_elem;
    lb_status rc = check_attrs(X, e, attrs);

    for (c = e->n->children; rc == LB_OK && c != NULL; c = c->next) {
        elem ce;
        rc = check_node(X, e, c, &is_elem);
        if (rc != LB_OK || !is_elem) {
            continue;
        }
        elem_begin(X, c, &ce);
        if (strcmp(ce.name, "param") != 0) {
            return fail(X, LB_ERR_MODEL, &ce.loc, "unknown element <%s> in <parameters>", ce.name);
        }
        rc = read_param(X, &ce, &sys->defs, &sys->n_defs, sys);
    }
    return rc;
}

static lb_status read_simulation(xr *X, const elem *e, lb_model *m)
{
    xmlAttr *a;
    lb_status rc;

    if (m->settings_loc.line > 0) {
        return fail(X, LB_ERR_MODEL, &e->loc, "more than one <simulation> element");
    }
    m->settings_loc = e->loc;
    rc = check_empty(X, e);
    for (a = e->n->properties; rc == LB_OK && a != NULL; a = a->next) {
        const char *name = (const char *)a->name;
        lb_loc loc = attr_loc(X, e, name);
        lb_mparam *slot;
        char *value;
        if (!lb__setting_known(name)) {
            char hint[128];
            return fail(X, LB_ERR_MODEL, &loc,
                        "unknown attribute '%s' on <simulation> (known: %s)%s", name,
                        lb__setting_names(), lb__setting_suggest(hint, sizeof hint, name));
        }
        rc = get_attr(X, e, name, 1, &value);
        if (rc != LB_OK) {
            return rc;
        }
        slot = lb__array_push(X->ctx, &m->settings, &m->n_settings, sizeof *m->settings);
        if (slot == NULL) {
            lb__mem_free(X->ctx, value);
            return nomem(X, e);
        }
        slot->value = value;
        slot->loc = loc;
        slot->name = lb__strdup(X->ctx, name);
        if (slot->name == NULL) {
            return nomem(X, e);
        }
    }
    return rc;
}

static int port_taken(lb_msys *sys, const char *name)
{
    return lb__mport_taken(sys, name);
}

static lb_status read_port(xr *X, const elem *e, lb_msys *sys, int is_out)
{
    static const char *const attrs[] = {"name", NULL};
    lb_mport *slot;
    char *name = NULL;
    lb_status rc;

    rc = check_attrs(X, e, attrs);
    if (rc == LB_OK) {
        rc = check_empty(X, e);
    }
    if (rc == LB_OK) {
        rc = get_attr(X, e, "name", 1, &name);
    }
    if (rc == LB_OK && port_taken(sys, name)) {
        rc = fail(X, LB_ERR_MODEL, &e->loc, "duplicate port name '%s'", name);
    }
    if (rc != LB_OK) {
        lb__mem_free(X->ctx, name);
        return rc;
    }
    slot = is_out ? lb__array_push(X->ctx, &sys->outports, &sys->n_outports, sizeof *slot)
                  : lb__array_push(X->ctx, &sys->inports, &sys->n_inports, sizeof *slot);
    if (slot == NULL) {
        lb__mem_free(X->ctx, name);
        return nomem(X, e);
    }
    slot->name = name;
    slot->loc = e->loc;
    return LB_OK;
}

/* Append a block called name to sys (checking the name is new); takes name. */
static lb_status new_block(xr *X, const elem *e, lb_msys *sys, char *name, lb_mblock **out)
{
    lb_mblock *b;
    if (lb__mblock_find(sys, name) >= 0) {
        lb_status rc = fail(X, LB_ERR_MODEL, &e->loc, "duplicate block name '%s'", name);
        lb__mem_free(X->ctx, name);
        return rc;
    }
    b = lb__array_push(X->ctx, &sys->blocks, &sys->n_blocks, sizeof *b);
    if (b == NULL) {
        lb__mem_free(X->ctx, name);
        return nomem(X, e);
    }
    b->name = name;
    b->loc = e->loc;
    *out = b;
    return LB_OK;
}

static lb_status read_block(xr *X, const elem *e, lb_msys *sys)
{
    static const char *const attrs[] = {"name", "type", NULL};
    char *name = NULL;
    lb_mblock *b = NULL;
    xmlNode *c;
    int is_elem;
    lb_status rc;

    rc = check_attrs(X, e, attrs);
    if (rc == LB_OK) {
        rc = get_attr(X, e, "name", 1, &name);
    }
    if (rc == LB_OK) {
        rc = new_block(X, e, sys, name, &b);
    }
    if (rc == LB_OK) {
        rc = get_attr(X, e, "type", 1, &b->type);
    }
    if (rc == LB_OK && strcmp(b->type, "subsystem") == 0) {
        lb_loc loc = attr_loc(X, e, "type");
        return fail(
            X, LB_ERR_MODEL, &loc,
            "a subsystem is written <subsystem name=\"...\">, not <block type=\"subsystem\">");
    }
    for (c = e->n->children; rc == LB_OK && c != NULL; c = c->next) {
        elem ce;
        rc = check_node(X, e, c, &is_elem);
        if (rc != LB_OK || !is_elem) {
            continue;
        }
        elem_begin(X, c, &ce);
        if (strcmp(ce.name, "param") != 0) {
            static const char *const known[] = {"param"};
            return fail(X, LB_ERR_MODEL, &ce.loc, "unknown element <%s> in <block>%s", ce.name,
                        lb__suggest(ce.name, known, 1) ? "; did you mean <param>?" : "");
        }
        rc = read_param(X, &ce, &b->params, &b->n_params, NULL);
    }
    return rc;
}

/* Split a fan-out list ("b.u c.u1" or "b.u, c.u1") into c->to. */
static lb_status split_to(xr *X, const elem *e, const char *list, lb_mconn *c)
{
    const char *s = list;
    for (;;) {
        const char *start;
        char **slot;
        while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r' || *s == ',') {
            s++;
        }
        if (*s == '\0') {
            break;
        }
        start = s;
        while (*s != '\0' && *s != ' ' && *s != '\t' && *s != '\n' && *s != '\r' && *s != ',') {
            s++;
        }
        slot = lb__array_push(X->ctx, &c->to, &c->n_to, sizeof *slot);
        if (slot == NULL) {
            return nomem(X, e);
        }
        *slot = lb__strndup(X->ctx, start, (size_t)(s - start));
        if (*slot == NULL) {
            c->n_to--;
            return nomem(X, e);
        }
    }
    if (c->n_to == 0) {
        lb_loc loc = attr_loc(X, e, "to");
        return fail(X, LB_ERR_MODEL, &loc, "<connect> 'to' lists no endpoint");
    }
    return LB_OK;
}

static lb_status read_connect(xr *X, const elem *e, lb_msys *sys)
{
    static const char *const attrs[] = {"from", "to", NULL};
    char *from = NULL, *to = NULL;
    lb_mconn *c;
    lb_status rc;

    rc = check_attrs(X, e, attrs);
    if (rc == LB_OK) {
        rc = check_empty(X, e);
    }
    if (rc == LB_OK) {
        rc = get_attr(X, e, "from", 1, &from);
    }
    if (rc == LB_OK) {
        rc = get_attr(X, e, "to", 1, &to);
    }
    if (rc != LB_OK) {
        lb__mem_free(X->ctx, from);
        lb__mem_free(X->ctx, to);
        return rc;
    }
    c = lb__array_push(X->ctx, &sys->conns, &sys->n_conns, sizeof *c);
    if (c == NULL) {
        lb__mem_free(X->ctx, from);
        lb__mem_free(X->ctx, to);
        return nomem(X, e);
    }
    c->from = from;
    c->loc = e->loc;
    rc = split_to(X, e, to, c);
    lb__mem_free(X->ctx, to);
    return rc;
}

static lb_status read_log(xr *X, const elem *e, lb_model *m)
{
    static const char *const attrs[] = {"signal", "name", "unit", NULL};
    char *signal = NULL, *name = NULL, *unit = NULL;
    lb_mlog *slot;
    lb_status rc;

    rc = check_attrs(X, e, attrs);
    if (rc == LB_OK) {
        rc = check_empty(X, e);
    }
    if (rc == LB_OK) {
        rc = get_attr(X, e, "signal", 1, &signal);
    }
    if (rc == LB_OK) {
        rc = get_attr(X, e, "name", 0, &name);
    }
    if (rc == LB_OK) {
        rc = get_attr(X, e, "unit", 0, &unit);
    }
    if (rc == LB_OK) {
        slot = lb__array_push(X->ctx, &m->logs, &m->n_logs, sizeof *slot);
        if (slot != NULL) {
            slot->signal = signal;
            slot->name = name;
            slot->unit = unit;
            slot->loc = e->loc;
            return LB_OK;
        }
        rc = nomem(X, e);
    }
    lb__mem_free(X->ctx, signal);
    lb__mem_free(X->ctx, name);
    lb__mem_free(X->ctx, unit);
    return rc;
}

/* <use library="acme.flex"/>: a plugin library by name, resolved on the search path at load. */
static lb_status read_use(xr *X, const elem *e, int included)
{
    static const char *const attrs[] = {"library", NULL};
    char *library = NULL;
    lb_status rc;

    rc = check_attrs(X, e, attrs);
    if (rc == LB_OK) {
        rc = check_empty(X, e);
    }
    if (rc == LB_OK) {
        rc = get_attr(X, e, "library", 1, &library);
    }
    if (rc == LB_OK && lb__model_add_use(X->L->m, library, &e->loc, included) != LB_OK) {
        rc = nomem(X, e);
    }
    lb__mem_free(X->ctx, library);
    return rc;
}

static lb_status read_scope(xr *X, const elem *e, lb_msys *sys, scope_kind kind, lb_mblock *owner);

/* A subsystem that names a src file may only carry parameter overrides. */
static lb_status read_src_children(xr *X, const elem *e, lb_mblock *b)
{
    xmlNode *c;
    int is_elem;
    lb_status rc = LB_OK;

    for (c = e->n->children; rc == LB_OK && c != NULL; c = c->next) {
        elem ce;
        rc = check_node(X, e, c, &is_elem);
        if (rc != LB_OK || !is_elem) {
            continue;
        }
        elem_begin(X, c, &ce);
        if (strcmp(ce.name, "param") != 0) {
            return fail(X, LB_ERR_MODEL, &ce.loc,
                        "<%s> is not allowed in a <subsystem> with src (its contents come from "
                        "the file; only <param> overrides may be given)",
                        ce.name);
        }
        rc = read_param(X, &ce, &b->params, &b->n_params, NULL);
    }
    return rc;
}

static lb_status read_subsystem(xr *X, const elem *e, lb_msys *sys)
{
    static const char *const attrs[] = {"name", "src", NULL};
    char *name = NULL;
    lb_mblock *b = NULL;
    lb_status rc;

    rc = check_attrs(X, e, attrs);
    if (rc == LB_OK) {
        rc = get_attr(X, e, "name", 1, &name);
    }
    if (rc == LB_OK) {
        rc = new_block(X, e, sys, name, &b);
    }
    if (rc != LB_OK) {
        return rc;
    }
    if (X->L->depth >= LB_IO_MAX_DEPTH) {
        return fail(X, LB_ERR_MODEL, &e->loc, "subsystems nested deeper than %d levels",
                    LB_IO_MAX_DEPTH);
    }
    b->type = lb__strdup(X->ctx, "subsystem");
    b->sys = lb__msys_new(X->ctx);
    if (b->type == NULL || b->sys == NULL) {
        return nomem(X, e);
    }
    rc = get_attr(X, e, "src", 0, &b->src);
    if (rc != LB_OK) {
        return rc;
    }
    X->L->depth++;
    if (b->src != NULL) {
        lb_loc loc = attr_loc(X, e, "src");
        rc = read_src_children(X, e, b);
        if (rc == LB_OK) {
            rc = lb__io_include(X->L, X->file, b->src, &loc, b->sys);
        }
    } else {
        b->sys->file = X->file;
        rc = read_scope(X, e, b->sys, SCOPE_SUBSYSTEM, b);
    }
    X->L->depth--;
    return rc;
}

/* One child of <diagram> or of an inline <subsystem>; owner is the subsystem's block, which
 * takes the <param> overrides. */
static lb_status read_child(xr *X, const elem *ce, lb_msys *sys, scope_kind kind, lb_mblock *owner)
{
    const char *n = ce->name;
    lb_model *m = X->L->m;

    if (strcmp(n, "parameters") == 0) {
        return read_parameters(X, ce, sys);
    }
    if (strcmp(n, "inport") == 0 || strcmp(n, "outport") == 0) {
        return read_port(X, ce, sys, n[0] == 'o');
    }
    if (strcmp(n, "block") == 0) {
        return read_block(X, ce, sys);
    }
    if (strcmp(n, "subsystem") == 0) {
        return read_subsystem(X, ce, sys);
    }
    if (strcmp(n, "connect") == 0) {
        return read_connect(X, ce, sys);
    }
    if (strcmp(n, "param") == 0 && kind == SCOPE_SUBSYSTEM) {
        return read_param(X, ce, &owner->params, &owner->n_params, NULL);
    }
    if (strcmp(n, "simulation") == 0 && kind != SCOPE_SUBSYSTEM) {
        /* A file used through src= is also a diagram of its own; its settings are not ours. */
        return kind == SCOPE_ROOT ? read_simulation(X, ce, m) : LB_OK;
    }
    if (strcmp(n, "use") == 0) {
        /* A file used through src= needs its libraries too; they are not written back with
         * the diagram that includes it. */
        if (kind == SCOPE_SUBSYSTEM) {
            return fail(X, LB_ERR_MODEL, &ce->loc,
                        "<use> is only allowed at the top level of a diagram file");
        }
        return read_use(X, ce, kind == SCOPE_INCLUDE);
    }
    if (strcmp(n, "log") == 0) {
        /* Logs of a file used through src= are ignored: only the diagram being run decides
         * what is logged. Inside an inline subsystem a log is a mistake. */
        if (kind == SCOPE_SUBSYSTEM) {
            return fail(X, LB_ERR_MODEL, &ce->loc,
                        "<log> is only allowed at the top level of the diagram");
        }
        return kind == SCOPE_ROOT ? read_log(X, ce, m) : LB_OK;
    }
    {
        static const char *const known[] = {"parameters", "inport",  "outport", "block",
                                            "subsystem",  "connect", "param",   "simulation",
                                            "use",        "log"};
        const char *pick = lb__suggest(n, known, (int)(sizeof known / sizeof known[0]));
        return fail(X, LB_ERR_MODEL, &ce->loc, "unknown element <%s> in <%s>%s%s%s", n,
                    kind == SCOPE_SUBSYSTEM ? "subsystem" : "diagram",
                    pick ? "; did you mean <" : "", pick ? pick : "", pick ? ">?" : "");
    }
}

static lb_status read_scope(xr *X, const elem *e, lb_msys *sys, scope_kind kind, lb_mblock *owner)
{
    xmlNode *c;
    int is_elem;
    lb_status rc = LB_OK;

    for (c = e->n->children; rc == LB_OK && c != NULL; c = c->next) {
        elem ce;
        rc = check_node(X, e, c, &is_elem);
        if (rc != LB_OK || !is_elem) {
            continue;
        }
        elem_begin(X, c, &ce);
        rc = read_child(X, &ce, sys, kind, owner);
    }
    return rc;
}

/* ---- the document ---------------------------------------------------------------------- */

static lb_status read_schema(xr *X, const elem *e, int *schema)
{
    char *text = NULL;
    const char *s;
    lb_loc loc = attr_loc(X, e, "schema");
    lb_status rc = get_attr(X, e, "schema", 1, &text);

    if (rc != LB_OK) {
        return rc;
    }
    for (s = text; *s >= '0' && *s <= '9'; s++) {
    }
    if (*s != '\0' || s == text || (s - text < 10 && atoi(text) < 1)) {
        rc = fail(X, LB_ERR_MODEL, &loc, "invalid schema '%s' (expected a positive integer)", text);
    } else if (s - text >= 10 || atoi(text) > LB_SCHEMA_VERSION) {
        rc =
            fail(X, LB_ERR_MODEL, &loc, "diagram schema %s is newer than this limber supports (%d)",
                 text, LB_SCHEMA_VERSION);
    } else {
        *schema = atoi(text);
    }
    lb__mem_free(X->ctx, text);
    return rc;
}

static lb_status read_root(xr *X, xmlDoc *doc, lb_msys *sys, int is_root)
{
    static const char *const attrs[] = {"schema", "name", NULL};
    xmlNode *root = xmlDocGetRootElement(doc);
    lb_model *m = X->L->m;
    int schema = 0;
    elem e;
    lb_status rc;

    if (root == NULL) {
        lb_loc loc = {X->file, 1, 1, NULL};
        return fail(X, LB_ERR_MODEL, &loc, "no root element");
    }
    elem_begin(X, root, &e);
    if (strcmp(e.name, "diagram") != 0) {
        return fail(X, LB_ERR_MODEL, &e.loc, "the root element must be <diagram>, not <%s>",
                    e.name);
    }
    rc = check_attrs(X, &e, attrs);
    if (rc == LB_OK) {
        rc = read_schema(X, &e, &schema);
    }
    if (rc != LB_OK) {
        return rc;
    }
    sys->file = X->file;
    if (is_root) {
        m->schema = schema;
        m->loc = e.loc;
        rc = get_attr(X, &e, "name", 0, &m->name);
        if (rc != LB_OK) {
            return rc;
        }
    }
    return read_scope(X, &e, sys, is_root ? SCOPE_ROOT : SCOPE_INCLUDE, NULL);
}

/* libxml2 reports through the parser context's SAX structured-error hook, so nothing global
 * is touched; data is the context (libxml2 passes ctxt->userData, which is the context). */
static void on_xml_error(void *data, xmlErrorPtr err)
{
    xmlParserCtxtPtr ctxt = data;
    xr *X = ctxt != NULL ? ctxt->_private : NULL;
    size_t n;

    if (X == NULL || err == NULL || err->level < XML_ERR_ERROR || X->have_err) {
        return;
    }
    X->have_err = 1;
    X->err_line = err->line;
    X->err_col = err->int2;
    snprintf(X->err_msg, sizeof X->err_msg, "%s", err->message != NULL ? err->message : "?");
    n = strlen(X->err_msg);
    while (n > 0 && (X->err_msg[n - 1] == '\n' || X->err_msg[n - 1] == ' ')) {
        X->err_msg[--n] = '\0';
    }
}

/* A DOCTYPE can only come before the root element: look for one past the XML declaration,
 * comments and PIs, so that libxml2 never processes a DTD at all. */
static lb_status refuse_dtd(xr *X)
{
    size_t off = 0;
    if (starts(X, 0, "\xef\xbb\xbf")) {
        off = 3;
    }
    while (off < X->len) {
        char c = X->text[off];
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
            off++;
        } else if (starts(X, off, "<?")) {
            off = skip_past(X, off + 2, "?>");
        } else if (starts(X, off, "<!--")) {
            off = skip_past(X, off + 4, "-->");
        } else if (starts(X, off, "<!DOCTYPE")) {
            lb_loc loc = {X->file, 0, 0, NULL};
            linecol(X, off, &loc.line, &loc.col);
            return fail(X, LB_ERR_PARSE, &loc, "DTDs are not allowed");
        } else {
            break;
        }
    }
    return LB_OK;
}

lb_status lb__xml_read(lb_io_load *L, const char *text, size_t len, const char *file, lb_msys *sys,
                       int is_root)
{
    const int options = XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING |
                        XML_PARSE_BIG_LINES | XML_PARSE_NOCDATA | XML_PARSE_COMPACT |
                        XML_PARSE_NOBLANKS;
    xmlParserCtxtPtr ctxt;
    xmlDocPtr doc;
    lb_status rc;
    xr X;

    memset(&X, 0, sizeof X);
    X.L = L;
    X.ctx = L->m->ctx;
    X.file = file;
    X.text = text;
    X.len = len;
    X.lc_line = 1;
    if (len > LB_IO_MAX_BYTES || len > (size_t)0x7fffffff) {
        lb_loc loc = {file, 0, 0, NULL};
        return fail(&X, LB_ERR_IO, &loc, "diagram is larger than %zu MiB", LB_IO_MAX_BYTES >> 20);
    }
    rc = refuse_dtd(&X);
    if (rc != LB_OK) {
        return rc;
    }
    ctxt = xmlNewParserCtxt();
    if (ctxt == NULL) {
        return fail(&X, LB_ERR_NOMEM, NULL, "out of memory");
    }
    ctxt->_private = &X;
    ctxt->sax->serror = on_xml_error;
    doc = xmlCtxtReadMemory(ctxt, text, (int)len, file != NULL ? file : "string", NULL, options);
    if (X.have_err || doc == NULL) {
        lb_loc loc = {file, X.err_line, X.err_col, NULL};
        rc = fail(&X, LB_ERR_PARSE, &loc, "%s", X.have_err ? X.err_msg : "cannot parse the XML");
    } else if (doc->intSubset != NULL || doc->extSubset != NULL) {
        lb_loc loc = {file, 1, 1, NULL};
        rc = fail(&X, LB_ERR_PARSE, &loc, "DTDs are not allowed");
    } else {
        rc = read_root(&X, doc, sys, is_root);
    }
    /* The parser context first: it holds a copy of the whole text, and freeing that large
     * block after the tree's many small ones makes glibc consolidate all of them at once,
     * which costs more than the tree itself on large files. */
    xmlFreeParserCtxt(ctxt);
    xmlFreeDoc(doc);
    return rc;
}
