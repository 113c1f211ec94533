/*
 * limber draw FILE [-o diagram.svg|png|pdf] [--depth N]: the block diagram as a picture, laid
 * out by Graphviz (cgraph builds the graph, gvc lays it out with dot and renders it). Every
 * block is a record with its input ports on the left and its outputs on the right; a subsystem
 * down to --depth levels is a cluster holding its ports and blocks, deeper ones are a record of
 * their ports. Every connection is an edge labelled with the signal (the source port); edges
 * that close a feedback loop are drawn bold in purple, blocks of an algebraic loop filled in
 * red with the loop's edges red, and each logged signal ends in a note with its column name.
 *
 * The model is read through the public API only: lb_model_write_string gives its JSON (cJSON
 * reads it back), subsystems used with src= are loaded from their files, port names come from
 * the block types' descriptors, algebraic loops from the compiled system.
 */
#include <cjson/cJSON.h>
#include <errno.h>
#include <graphviz/cgraph.h>
#include <graphviz/gvc.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/cli.h"
#include "tools/opts.h"

enum { DRAW_MAX_PORTS = 256, DRAW_ID_MAX = 512 };

/* One name of a scope: a block, a subsystem (drawn open as a cluster or closed as a record), or
 * one of the scope's own ports. */
typedef enum item_kind { ITEM_BLOCK, ITEM_OPEN, ITEM_CLOSED, ITEM_INPORT, ITEM_OUTPORT } item_kind;

typedef struct item {
    const char *name;
    item_kind kind;
    char *ins[DRAW_MAX_PORTS], *outs[DRAW_MAX_PORTS]; /* port names (malloc'ed) */
    int n_in, n_out;
    int var_in, var_out; /* the type's ports are variadic: taken from the connections */
} item;

typedef struct drawer {
    lb_context *ctx;
    Agraph_t *g;
    int depth;
    int n_edges;  /* edges made, for unique names */
    cJSON **docs; /* the JSON of the files read for src=, freed at the end */
    int n_docs;
} drawer;

/* ---- small helpers ------------------------------------------------------------------------- */

static char *join_path(const char *prefix, const char *name)
{
    size_t a = strlen(prefix), b = strlen(name);
    char *s = malloc(a + b + 2);
    if (s) {
        memcpy(s, prefix, a);
        s[a] = a ? '.' : 0;
        memcpy(s + (a ? a + 1 : 0), name, b + 1);
    }
    return s;
}

/* Text inside an HTML-like label: &, <, > and " as entities. */
static void put_escaped(char *buf, size_t n, size_t *k, const char *s)
{
    for (; *s && *k + 7 < n; s++) {
        const char *ent = *s == '&'   ? "&amp;"
                          : *s == '<' ? "&lt;"
                          : *s == '>' ? "&gt;"
                          : *s == '"' ? "&quot;"
                                      : NULL;
        if (ent) {
            memcpy(buf + *k, ent, strlen(ent));
            *k += strlen(ent);
        } else {
            buf[(*k)++] = *s;
        }
    }
    buf[*k] = 0;
}

static void put_raw(char *buf, size_t n, size_t *k, const char *s)
{
    for (; *s && *k + 1 < n; s++) {
        buf[(*k)++] = *s;
    }
    buf[*k] = 0;
}

/* A column of port cells, each a port of the node ("i_u", "o_y") edges attach to. */
static void put_ports(char *buf, size_t n, size_t *k, char *const *ports, int count, char side)
{
    char field[DRAW_ID_MAX];
    put_raw(buf, n, k, "<td><table border=\"0\" cellborder=\"1\" cellspacing=\"0\">");
    for (int i = 0; i < count; i++) {
        snprintf(field, sizeof field, "<tr><td port=\"%c_%s\" align=\"%s\">", side, ports[i],
                 side == 'i' ? "left" : "right");
        put_raw(buf, n, k, field);
        put_escaped(buf, n, k, ports[i]);
        put_raw(buf, n, k, "</td></tr>");
    }
    put_raw(buf, n, k, "</table></td>");
}

/* A block as a table: its inputs down the left, name and type, its outputs down the right.
 * (HTML-like labels rather than records: dot loses edges between records on one rank.) */
static void record_label(char *buf, size_t n, const item *it, const char *type)
{
    size_t k = 0;
    buf[0] = 0;
    put_raw(buf, n, &k,
            "<table border=\"1\" cellborder=\"0\" cellspacing=\"0\" "
            "cellpadding=\"2\"><tr>");
    if (it->n_in) {
        put_ports(buf, n, &k, it->ins, it->n_in, 'i');
    }
    put_raw(buf, n, &k, "<td><b>");
    put_escaped(buf, n, &k, it->name);
    put_raw(buf, n, &k, "</b><br/>");
    put_escaped(buf, n, &k, type);
    put_raw(buf, n, &k, "</td>");
    if (it->n_out) {
        put_ports(buf, n, &k, it->outs, it->n_out, 'o');
    }
    put_raw(buf, n, &k, "</tr></table>");
}

/* Set a node's label to the HTML-like table in html. */
static void set_html_label(Agnode_t *nd, const char *html)
{
    Agraph_t *g = agraphof(nd);
    char *h = agstrdup_html(g, (char *)html);
    agsafeset(nd, "label", h, "");
    agstrfree(g, h);
}

static int add_port(char **ports, int *n, const char *name)
{
    for (int i = 0; i < *n; i++) {
        if (strcmp(ports[i], name) == 0) {
            return 0;
        }
    }
    if (*n == DRAW_MAX_PORTS || !(ports[*n] = strdup(name))) {
        return -1;
    }
    (*n)++;
    return 0;
}

/* Variadic ports (u1, u2, ..., u10) in their natural order: shorter names first. */
static int port_order(const void *a, const void *b)
{
    const char *x = *(char *const *)a, *y = *(char *const *)b;
    size_t lx = strlen(x), ly = strlen(y);
    return lx != ly ? (lx < ly ? -1 : 1) : strcmp(x, y);
}

static void items_free(item *items, int n)
{
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < items[i].n_in; k++) {
            free(items[i].ins[k]);
        }
        for (int k = 0; k < items[i].n_out; k++) {
            free(items[i].outs[k]);
        }
    }
    free(items);
}

static item *find_item(item *items, int n, const char *name, size_t len)
{
    for (int i = 0; i < n; i++) {
        if (strlen(items[i].name) == len && strncmp(items[i].name, name, len) == 0) {
            return &items[i];
        }
    }
    return NULL;
}

static const cJSON *strings_of(const cJSON *obj, const char *key)
{
    return cJSON_GetObjectItemCaseSensitive(obj, key);
}

/* ---- reading the model --------------------------------------------------------------------- */

/* The JSON of a model; NULL with the diagnostic printed. */
static cJSON *model_json(lb_context *ctx, const lb_model *m)
{
    char *text = NULL;
    lb_diag d;
    cJSON *root;
    lb_diag_clear(&d);
    if (lb_model_write_string(m, LB_FORMAT_JSON, &text, &d) != LB_OK) {
        cli_print_diag(&d);
        return NULL;
    }
    root = cJSON_Parse(text);
    lb_free(ctx, text);
    if (!root) {
        fprintf(stderr, "limber draw: out of memory\n");
    }
    return root;
}

/* The folder of a file, for the src= paths it names ("" for the current one). malloc'ed. */
static char *folder_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    size_t n = slash ? (size_t)(slash - path) + 1 : 0;
    char *s = malloc(n + 1);
    if (s) {
        memcpy(s, path, n);
        s[n] = 0;
    }
    return s;
}

/* A subsystem's contents: inline, or the file its src= names (loaded, kept in D->docs). *dir is
 * the folder its own src= paths are relative to (malloc'ed). */
static const cJSON *subsystem_body(drawer *D, const cJSON *sub, const char *dir, char **subdir)
{
    const cJSON *src = cJSON_GetObjectItemCaseSensitive(sub, "src");
    lb_model *m = NULL;
    char *path;
    cJSON *doc, **grown;
    lb_diag d;
    if (!cJSON_IsString(src)) {
        *subdir = strdup(dir);
        return *subdir ? sub : NULL;
    }
    path = malloc(strlen(dir) + strlen(src->valuestring) + 1);
    if (!path) {
        return NULL;
    }
    sprintf(path, "%s%s", src->valuestring[0] == '/' ? "" : dir, src->valuestring);
    lb_diag_clear(&d);
    if (lb_model_load(D->ctx, path, LB_FORMAT_AUTO, &m, &d) != LB_OK) {
        cli_print_diag(&d);
        free(path);
        return NULL;
    }
    doc = model_json(D->ctx, m);
    lb_model_destroy(m);
    *subdir = folder_of(path);
    free(path);
    grown = realloc(D->docs, (size_t)(D->n_docs + 1) * sizeof *grown);
    if (grown) {
        D->docs = grown;
    }
    if (!doc || !grown || !*subdir) {
        cJSON_Delete(doc);
        fprintf(stderr, "limber draw: out of memory\n");
        return NULL;
    }
    D->docs[D->n_docs++] = doc;
    return doc;
}

/* ---- one scope ------------------------------------------------------------------------------ */

static int scope_items(drawer *D, const cJSON *scope, int level, item **out, int *n)
{
    const cJSON *blocks = cJSON_GetObjectItemCaseSensitive(scope, "blocks"), *b, *p;
    int cap = cJSON_GetArraySize(blocks) + cJSON_GetArraySize(strings_of(scope, "inports")) +
              cJSON_GetArraySize(strings_of(scope, "outports")) + 1;
    item *items = calloc((size_t)cap, sizeof *items);
    *n = 0;
    if (!items) {
        return -1;
    }
    cJSON_ArrayForEach(p, strings_of(scope, "inports"))
    {
        items[*n].name = p->valuestring;
        items[(*n)++].kind = ITEM_INPORT;
    }
    cJSON_ArrayForEach(p, strings_of(scope, "outports"))
    {
        items[*n].name = p->valuestring;
        items[(*n)++].kind = ITEM_OUTPORT;
    }
    cJSON_ArrayForEach(b, blocks)
    {
        item *it = &items[(*n)++];
        const cJSON *type = cJSON_GetObjectItemCaseSensitive(b, "type");
        it->name = b->string;
        if (cJSON_IsString(type) && strcmp(type->valuestring, "subsystem") == 0) {
            it->kind = level < D->depth ? ITEM_OPEN : ITEM_CLOSED;
            continue; /* its ports: filled when its body is read */
        }
        it->kind = ITEM_BLOCK;
        {
            const lb_block_type *t =
                cJSON_IsString(type) ? lb_context_find_type(D->ctx, type->valuestring) : NULL;
            it->var_in = !t || t->n_inputs == LB_PORTS_VARIADIC;
            it->var_out = !t || t->n_outputs == LB_PORTS_VARIADIC;
            for (int k = 0; t && !it->var_in && k < t->n_inputs; k++) {
                if (add_port(it->ins, &it->n_in, t->inputs[k].name) != 0) {
                    *out = items;
                    return -1;
                }
            }
            for (int k = 0; t && !it->var_out && k < t->n_outputs; k++) {
                if (add_port(it->outs, &it->n_out, t->outputs[k].name) != 0) {
                    *out = items;
                    return -1;
                }
            }
        }
    }
    *out = items;
    return 0;
}

/* A variadic block's port named by one endpoint of a connection. */
static int note_end(item *items, int n, const cJSON *end_, int is_from)
{
    const char *s = cJSON_IsString(end_) ? end_->valuestring : NULL;
    const char *dot = s ? strchr(s, '.') : NULL;
    item *it = dot ? find_item(items, n, s, (size_t)(dot - s)) : NULL;
    if (!it || it->kind != ITEM_BLOCK || !(is_from ? it->var_out : it->var_in)) {
        return 0;
    }
    return add_port(is_from ? it->outs : it->ins, is_from ? &it->n_out : &it->n_in, dot + 1);
}

/* The ports of variadic blocks (Sum's u1, u2, ...), from the endpoints the connections name. */
static int variadic_ports(const cJSON *scope, item *items, int n)
{
    const cJSON *c, *t;
    cJSON_ArrayForEach(c, cJSON_GetObjectItemCaseSensitive(scope, "connections"))
    {
        const cJSON *to = cJSON_GetObjectItemCaseSensitive(c, "to");
        if (note_end(items, n, cJSON_GetObjectItemCaseSensitive(c, "from"), 1) != 0) {
            return -1;
        }
        if (cJSON_IsString(to) && note_end(items, n, to, 0) != 0) {
            return -1;
        }
        for (t = cJSON_IsArray(to) ? to->child : NULL; t; t = t->next) {
            if (note_end(items, n, t, 0) != 0) {
                return -1;
            }
        }
    }
    for (int i = 0; i < n; i++) {
        if (items[i].var_in) {
            qsort(items[i].ins, (size_t)items[i].n_in, sizeof *items[i].ins, port_order);
        }
        if (items[i].var_out) {
            qsort(items[i].outs, (size_t)items[i].n_out, sizeof *items[i].outs, port_order);
        }
    }
    return 0;
}

typedef struct end {
    char id[DRAW_ID_MAX];   /* the node */
    char port[DRAW_ID_MAX]; /* its record field ("o_y"), "" for none */
    char signal[DRAW_ID_MAX];
} end;

/* Resolve an endpoint of a connection in the scope at prefix: a block's port, a subsystem's port
 * (its port node when open, its record field when closed), a block alone (its only port), or
 * one of the scope's own ports. 0 when it names nothing drawn. */
static int resolve(const char *prefix, item *items, int n, const char *s, int is_from, end *e)
{
    const char *dot = strchr(s, '.');
    item *it = find_item(items, n, s, dot ? (size_t)(dot - s) : strlen(s));
    char *p;
    if (!it) {
        return 0;
    }
    p = join_path(prefix, it->name);
    if (!p) {
        return 0;
    }
    e->port[0] = 0;
    snprintf(e->signal, sizeof e->signal, "%s", dot ? dot + 1 : it->name);
    if (it->kind == ITEM_OPEN && dot) {
        snprintf(e->id, sizeof e->id, "%s.%s", p, dot + 1); /* the port node in its cluster */
    } else {
        snprintf(e->id, sizeof e->id, "%s", p);
        if (dot) {
            snprintf(e->port, sizeof e->port, "%c_%s:%c", is_from ? 'o' : 'i', dot + 1,
                     is_from ? 'e' : 'w');
        } else if (it->kind == ITEM_BLOCK && (is_from ? it->n_out : it->n_in) == 1) {
            snprintf(e->port, sizeof e->port, "%c_%s:%c", is_from ? 'o' : 'i',
                     is_from ? it->outs[0] : it->ins[0], is_from ? 'e' : 'w');
            snprintf(e->signal, sizeof e->signal, "%s", is_from ? it->outs[0] : it->ins[0]);
        }
    }
    free(p);
    return 1;
}

static Agedge_t *make_edge(drawer *D, const end *from, const end *to, const char *label)
{
    Agnode_t *t = agnode(D->g, (char *)from->id, 0), *h = agnode(D->g, (char *)to->id, 0);
    char name[32];
    Agedge_t *e;
    if (!t || !h) {
        return NULL;
    }
    snprintf(name, sizeof name, "e%d", D->n_edges++);
    e = agedge(D->g, t, h, name, 1);
    if (e) {
        if (from->port[0]) {
            agsafeset(e, "tailport", (char *)from->port, "");
        }
        if (to->port[0]) {
            agsafeset(e, "headport", (char *)to->port, "");
        }
        agsafeset(e, "label", (char *)label, "");
    }
    return e;
}

static int connect_scope(drawer *D, const cJSON *scope, const char *prefix, item *items, int n)
{
    const cJSON *c;
    cJSON_ArrayForEach(c, cJSON_GetObjectItemCaseSensitive(scope, "connections"))
    {
        const cJSON *from = cJSON_GetObjectItemCaseSensitive(c, "from");
        const cJSON *to = cJSON_GetObjectItemCaseSensitive(c, "to"), *t;
        end a, b;
        if (!cJSON_IsString(from) || !resolve(prefix, items, n, from->valuestring, 1, &a)) {
            fprintf(stderr, "limber draw: %s%sthe connection from '%s' names nothing drawn\n",
                    prefix, *prefix ? ": " : "", cJSON_IsString(from) ? from->valuestring : "?");
            return CLI_BAD_INPUT;
        }
        for (t = cJSON_IsString(to) ? to
                 : to               ? to->child
                                    : NULL;
             t; t = cJSON_IsString(to) ? NULL : t->next) {
            if (!cJSON_IsString(t) || !resolve(prefix, items, n, t->valuestring, 0, &b) ||
                !make_edge(D, &a, &b, a.signal)) {
                fprintf(stderr, "limber draw: %s%sthe connection to '%s' names nothing drawn\n",
                        prefix, *prefix ? ": " : "", cJSON_IsString(t) ? t->valuestring : "?");
                return CLI_BAD_INPUT;
            }
        }
    }
    return CLI_OK;
}

static int draw_scope(drawer *D, Agraph_t *graph, const cJSON *scope, const char *prefix,
                      const char *dir, int level);

/* A subsystem: a cluster of its contents when open; a record of its ports when closed. */
static int draw_subsystem(drawer *D, Agraph_t *graph, const cJSON *sub, const char *prefix,
                          const char *dir, int level, item *it)
{
    char *subdir = NULL, *path = join_path(prefix, it->name);
    const cJSON *body = path ? subsystem_body(D, sub, dir, &subdir) : NULL;
    const cJSON *p, *src = cJSON_GetObjectItemCaseSensitive(sub, "src");
    int rc = body ? CLI_OK : CLI_BAD_INPUT;
    if (rc == CLI_OK) {
        cJSON_ArrayForEach(p, strings_of(body, "inports"))
        {
            rc = add_port(it->ins, &it->n_in, p->valuestring) == 0 ? rc : CLI_BAD_INPUT;
        }
        cJSON_ArrayForEach(p, strings_of(body, "outports"))
        {
            rc = add_port(it->outs, &it->n_out, p->valuestring) == 0 ? rc : CLI_BAD_INPUT;
        }
    }
    if (rc == CLI_OK && it->kind == ITEM_OPEN) {
        char name[DRAW_ID_MAX], label[DRAW_ID_MAX];
        Agraph_t *cl;
        snprintf(name, sizeof name, "cluster_%s", path);
        snprintf(label, sizeof label, "%s%s%s%s", it->name, cJSON_IsString(src) ? " (" : "",
                 cJSON_IsString(src) ? src->valuestring : "", cJSON_IsString(src) ? ")" : "");
        cl = agsubg(graph, name, 1);
        agsafeset(cl, "label", label, "");
        agsafeset(cl, "style", "rounded", "");
        agsafeset(cl, "color", "#7f7f7f", "");
        rc = draw_scope(D, cl, body, path, subdir, level + 1);
    } else if (rc == CLI_OK) {
        char label[16384];
        Agnode_t *nd = agnode(graph, path, 1);
        record_label(label, sizeof label, it, cJSON_IsString(src) ? src->valuestring : "subsystem");
        set_html_label(nd, label);
        agsafeset(nd, "style", "filled", "");
        agsafeset(nd, "fillcolor", "#eeeeee", "");
        agsafeset(nd, "class", "block subsystem", "");
    }
    free(subdir);
    free(path);
    return rc;
}

static int draw_scope(drawer *D, Agraph_t *graph, const cJSON *scope, const char *prefix,
                      const char *dir, int level)
{
    item *items = NULL;
    int n = 0, rc = CLI_OK;
    const cJSON *blocks = cJSON_GetObjectItemCaseSensitive(scope, "blocks");
    if (scope_items(D, scope, level, &items, &n) != 0 || variadic_ports(scope, items, n) != 0) {
        fprintf(stderr, "limber draw: out of memory (or a block of more than %d ports)\n",
                DRAW_MAX_PORTS);
        items_free(items, n);
        return CLI_BAD_INPUT;
    }
    for (int i = 0; rc == CLI_OK && i < n; i++) {
        item *it = &items[i];
        char *path = join_path(prefix, it->name);
        const cJSON *b = cJSON_GetObjectItemCaseSensitive(blocks, it->name);
        if (!path) {
            rc = CLI_BAD_INPUT;
        } else if (it->kind == ITEM_INPORT || it->kind == ITEM_OUTPORT) {
            Agnode_t *nd = agnode(graph, path, 1);
            agsafeset(nd, "shape", it->kind == ITEM_INPORT ? "cds" : "rarrow", "");
            agsafeset(nd, "label", (char *)it->name, "");
            agsafeset(nd, "class", it->kind == ITEM_INPORT ? "inport" : "outport", "");
        } else if (it->kind == ITEM_BLOCK) {
            char label[16384];
            const cJSON *type = cJSON_GetObjectItemCaseSensitive(b, "type");
            Agnode_t *nd = agnode(graph, path, 1);
            record_label(label, sizeof label, it, cJSON_IsString(type) ? type->valuestring : "?");
            set_html_label(nd, label);
            agsafeset(nd, "class", "block", "");
        } else {
            rc = draw_subsystem(D, graph, b, prefix, dir, level, it);
        }
        free(path);
    }
    if (rc == CLI_OK) {
        rc = connect_scope(D, scope, prefix, items, n);
    }
    items_free(items, n);
    return rc;
}

/* ---- logs, feedback, algebraic loops --------------------------------------------------------- */

/* Each logged signal ends in a note with its column name, on a dashed blue edge. */
static int draw_logs(drawer *D, const cJSON *root, item *items, int n)
{
    const cJSON *l;
    cJSON_ArrayForEach(l, cJSON_GetObjectItemCaseSensitive(root, "log"))
    {
        const cJSON *sig = cJSON_GetObjectItemCaseSensitive(l, "signal");
        const cJSON *name = cJSON_GetObjectItemCaseSensitive(l, "name");
        const char *col = cJSON_IsString(name) ? name->valuestring : sig->valuestring;
        end from, to;
        Agnode_t *nd;
        Agedge_t *e;
        if (!resolve("", items, n, sig->valuestring, 1, &from)) {
            continue; /* a path deeper than the drawing (a.b.c): not drawn */
        }
        snprintf(to.id, sizeof to.id, "log:%s", col);
        to.port[0] = 0;
        nd = agnode(D->g, to.id, 1);
        agsafeset(nd, "shape", "note", "");
        agsafeset(nd, "label", (char *)col, "");
        agsafeset(nd, "color", "#1f77b4", "");
        agsafeset(nd, "fontcolor", "#1f77b4", "");
        agsafeset(nd, "class", "log", "");
        e = make_edge(D, &from, &to, "");
        if (!e) {
            return CLI_BAD_INPUT;
        }
        agsafeset(e, "style", "dashed", "");
        agsafeset(e, "color", "#1f77b4", "");
        agsafeset(e, "class", "log", "");
    }
    return CLI_OK;
}

/* Feedback: the edges a depth-first walk from the blocks finds going back to a block still on
 * its path. dot would reverse them silently; they are drawn bold in purple instead. */
static void mark_feedback(Agraph_t *g, Agnode_t *v, int *state, int *count)
{
    Agedge_t *e;
    state[AGSEQ(v)] = 1;
    for (e = agfstout(g, v); e; e = agnxtout(g, e)) {
        Agnode_t *w = aghead(e);
        if (state[AGSEQ(w)] == 1) {
            agsafeset(e, "color", "#9467bd", "");
            agsafeset(e, "penwidth", "2", "");
            agsafeset(e, "class", "connection feedback", "");
            (*count)++;
        } else if (state[AGSEQ(w)] == 0) {
            mark_feedback(g, w, state, count);
        }
    }
    state[AGSEQ(v)] = 2;
}

static int feedback(Agraph_t *g)
{
    int *state = calloc((size_t)agnnodes(g) + 2, sizeof *state), count = 0;
    Agnode_t *v;
    if (!state) {
        return -1;
    }
    for (v = agfstnode(g); v; v = agnxtnode(g, v)) {
        if (state[AGSEQ(v)] == 0 && agfstin(g, v) == NULL) {
            mark_feedback(g, v, state, &count); /* from the sources first */
        }
    }
    for (v = agfstnode(g); v; v = agnxtnode(g, v)) {
        if (state[AGSEQ(v)] == 0) {
            mark_feedback(g, v, state, &count);
        }
    }
    free(state);
    return count;
}

/* The node a compiled block is drawn as: itself, or the closed subsystem holding it. */
static Agnode_t *node_of(Agraph_t *g, const char *path)
{
    char id[DRAW_ID_MAX];
    snprintf(id, sizeof id, "%s", path);
    for (;;) {
        Agnode_t *v = agnode(g, id, 0);
        char *dot;
        if (v) {
            return v;
        }
        dot = strrchr(id, '.');
        if (!dot) {
            return NULL;
        }
        *dot = 0;
    }
}

static int algebraic_loops(drawer *D, const lb_model *m)
{
    lb_system *sys = NULL;
    lb_diag d;
    int loops;
    lb_diag_clear(&d);
    if (lb_system_compile(D->ctx, m, &sys, &d) != LB_OK) {
        cli_print_diag(&d);
        return CLI_BAD_INPUT;
    }
    loops = lb_system_loop_count(sys);
    for (int k = 0; k < loops; k++) {
        const char *b;
        char mark[16];
        snprintf(mark, sizeof mark, "%d", k + 1);
        for (int i = 0; (b = lb_system_loop_block(sys, k, i)) != NULL; i++) {
            Agnode_t *v = node_of(D->g, b);
            if (v) {
                agsafeset(v, "style", "filled", "");
                agsafeset(v, "fillcolor", "#f8d0d0", "");
                agsafeset(v, "class", "block algebraic-loop", "");
                agsafeset(v, "loop", mark, "");
            }
        }
    }
    /* the edges between two blocks of one loop */
    for (Agnode_t *v = agfstnode(D->g); v; v = agnxtnode(D->g, v)) {
        const char *lv = agget(v, "loop");
        for (Agedge_t *e = agfstout(D->g, v); lv && *lv && e; e = agnxtout(D->g, e)) {
            const char *lw = agget(aghead(e), "loop");
            if (lw && strcmp(lv, lw) == 0) {
                agsafeset(e, "color", "#d62728", "");
                agsafeset(e, "penwidth", "2.5", "");
                agsafeset(e, "class", "connection algebraic-loop", "");
            }
        }
    }
    lb_system_destroy(sys);
    return CLI_OK;
}

/* ---- the command ----------------------------------------------------------------------------- */

static const char *render_format(const char *path)
{
    size_t n = strlen(path);
    if (n > 4 && strcmp(path + n - 4, ".svg") == 0) {
        return "svg";
    }
    if (n > 4 && strcmp(path + n - 4, ".png") == 0) {
        return "png:cairo";
    }
    if (n > 4 && strcmp(path + n - 4, ".pdf") == 0) {
        return "pdf:cairo";
    }
    return NULL;
}

static char *default_output(const char *file)
{
    const char *slash = strrchr(file, '/'), *dot = strrchr(file, '.');
    size_t n = dot && (!slash || dot > slash) ? (size_t)(dot - file) : strlen(file);
    char *out = malloc(n + 5);
    if (out) {
        memcpy(out, file, n);
        strcpy(out + n, ".svg");
    }
    return out;
}

typedef struct draw_args {
    const char *out;
    long depth;
} draw_args;

static const cli_opt draw_opts[] = {{.name = "output",
                                     .letter = 'o',
                                     .kind = CLI_STRING,
                                     .metavar = "FILE",
                                     .offset = offsetof(draw_args, out),
                                     .help =
                                         "write the drawing to FILE: .svg, .png or .pdf (default:\n"
                                         "FILE with its extension replaced by .svg)"},
                                    {.name = "depth",
                                     .kind = CLI_WHOLE,
                                     .metavar = "N",
                                     .offset = offsetof(draw_args, depth),
                                     .min = 0,
                                     .max = 1000,
                                     .help = "draw subsystems N levels deep as clusters of their\n"
                                             "blocks; deeper ones as one block (default: all)"},
                                    {0}};

const cli_command cli_cmd_draw = {.name = "draw",
                                  .synopsis = "FILE [options]",
                                  .summary = "draw the block diagram (SVG, PNG, PDF)",
                                  .opts = draw_opts,
                                  .pos_name = "diagram file",
                                  .min_pos = 1,
                                  .max_pos = 1};

static void graph_style(Agraph_t *g, const char *title)
{
    agattr(g, AGRAPH, "rankdir", "LR");
    agattr(g, AGRAPH, "fontname", "DejaVu Sans");
    agattr(g, AGRAPH, "fontsize", "11");
    agattr(g, AGRAPH, "label", (char *)title);
    agattr(g, AGRAPH, "labelloc", "t");
    agattr(g, AGRAPH, "nodesep", "0.15");
    agattr(g, AGRAPH, "ranksep", "0.5");
    agattr(g, AGNODE, "shape", "plain");
    agattr(g, AGNODE, "fontname", "DejaVu Sans");
    agattr(g, AGNODE, "fontsize", "9");
    agattr(g, AGNODE, "height", "0.3");
    agattr(g, AGNODE, "style", "");
    agattr(g, AGNODE, "fillcolor", "white");
    agattr(g, AGNODE, "color", "black");
    agattr(g, AGNODE, "fontcolor", "black");
    agattr(g, AGNODE, "class", "");
    agattr(g, AGNODE, "loop", "");
    agattr(g, AGEDGE, "fontname", "DejaVu Sans");
    agattr(g, AGEDGE, "fontsize", "8");
    agattr(g, AGEDGE, "arrowsize", "0.6");
    agattr(g, AGEDGE, "label", "");
    agattr(g, AGEDGE, "tailport", "");
    agattr(g, AGEDGE, "headport", "");
    agattr(g, AGEDGE, "color", "black");
    agattr(g, AGEDGE, "penwidth", "1");
    agattr(g, AGEDGE, "style", "solid");
    agattr(g, AGEDGE, "class", "connection");
    agattr(g, AGRAPH, "label", (char *)title);
    agattr(g, AGRAPH, "style", "");
    agattr(g, AGRAPH, "color", "black");
}

/* Lay the graph out and render it; a half-written file is removed. */
static int render(Agraph_t *g, const char *fmt, const char *out)
{
    GVC_t *gvc = gvContext();
    FILE *probe = fopen(out, "wb");
    int rc = CLI_OK;
    if (!probe) {
        fprintf(stderr, "limber draw: cannot write '%s': %s\n", out, strerror(errno));
        gvFreeContext(gvc);
        return CLI_BAD_INPUT;
    }
    fclose(probe);
    if (!gvc || gvLayout(gvc, g, "dot") != 0) {
        fprintf(stderr, "limber draw: Graphviz could not lay the diagram out\n");
        rc = CLI_BAD_INPUT;
    } else {
        if (gvRenderFilename(gvc, g, fmt, out) != 0) {
            fprintf(stderr, "limber draw: Graphviz could not write '%s' as %s\n", out, fmt);
            rc = CLI_BAD_INPUT;
        }
        /* No gvFreeLayout: Graphviz 2.42's dot cleanup frees some graphs' layout twice (paper_fig1
         * at --depth 1 under ASan: a double free in libgvplugin_dot_layout from gvFreeLayout).
         * The graph is drawn once and closed right after, by a command that then ends, so its
         * layout memory is left to the process's end (tests/lsan-graphics.supp knows it). */
    }
    if (rc != CLI_OK) {
        remove(out);
    }
    gvFreeContext(gvc);
    return rc;
}

static int draw_model(drawer *D, const lb_model *m, const char *file, const char *fmt,
                      const char *out)
{
    cJSON *root = model_json(D->ctx, m);
    const cJSON *name = root ? cJSON_GetObjectItemCaseSensitive(root, "name") : NULL;
    char *dir = folder_of(file);
    item *items = NULL;
    int n = 0, rc = root && dir ? CLI_OK : CLI_BAD_INPUT;
    if (rc == CLI_OK) {
        D->g = agopen(cJSON_IsString(name) ? name->valuestring : "diagram", Agdirected, NULL);
        rc = D->g ? CLI_OK : CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        graph_style(D->g, cJSON_IsString(name) ? name->valuestring : file);
        rc = draw_scope(D, D->g, root, "", dir, 0);
    }
    if (rc == CLI_OK) {
        /* the top level's names again, to resolve the logged signals against */
        rc = scope_items(D, root, 0, &items, &n) == 0 && variadic_ports(root, items, n) == 0
                 ? CLI_OK
                 : CLI_BAD_INPUT;
        for (int i = 0; rc == CLI_OK && i < n; i++) {
            if (items[i].kind == ITEM_OPEN || items[i].kind == ITEM_CLOSED) {
                items[i].kind = D->depth > 0 ? ITEM_OPEN : ITEM_CLOSED;
            }
        }
    }
    if (rc == CLI_OK) {
        rc = draw_logs(D, root, items, n);
    }
    if (rc == CLI_OK) {
        rc = feedback(D->g) >= 0 ? CLI_OK : CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        rc = algebraic_loops(D, m);
    }
    if (rc == CLI_OK) {
        rc = render(D->g, fmt, out);
    }
    items_free(items, n);
    if (D->g) {
        agclose(D->g);
    }
    free(dir);
    cJSON_Delete(root);
    return rc;
}

int cmd_draw(int argc, char **argv)
{
    const char *file = NULL, *out = NULL, *fmt = NULL;
    char *def = NULL;
    draw_args a = {NULL, 1000};
    cli_common c;
    drawer D;
    lb_model *m = NULL;
    int rc;
    memset(&D, 0, sizeof D);
    cli_common_init(&c);
    rc = cli_opts_parse(&cli_cmd_draw, argc, argv, &a, &c);
    if (rc == CLI_OK) {
        file = c.args.val[0];
        D.depth = (int)a.depth;
        out = a.out;
        if (!out) {
            out = def = default_output(file);
            rc = def ? CLI_OK : CLI_BAD_INPUT;
        }
    }
    fmt = rc == CLI_OK ? render_format(out) : NULL;
    if (rc == CLI_OK && !fmt) {
        fprintf(stderr,
                "limber draw: cannot tell the format of '%s': name it .svg, .png or "
                ".pdf\n",
                out);
        rc = CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        D.ctx = cli_context();
        rc = D.ctx ? CLI_OK : CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        m = cli_load(D.ctx, file);
        rc = m ? CLI_OK : CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        rc = draw_model(&D, m, file, fmt, out);
    }
    for (int i = 0; i < D.n_docs; i++) {
        cJSON_Delete(D.docs[i]);
    }
    free(D.docs);
    lb_model_destroy(m);
    if (D.ctx) {
        lb_context_destroy(D.ctx);
    }
    free(def);
    cli_common_free(&c);
    return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
}
