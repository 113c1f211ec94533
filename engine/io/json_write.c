/*
 * JSON diagram writer: the canonical spelling, two-space indent, with any object or array that
 * fits on its line written inline (blocks and connections always get one line each).
 *
 * The model is first turned into a cJSON tree (plain numbers as raw number text, so "1e-3"
 * stays exact and is not reformatted by cJSON), then printed by the small pretty printer here
 * because cJSON's own printer indents with tabs and never keeps short arrays on one line.
 */
#include <cjson/cJSON.h>
#include <stdio.h>
#include <string.h>

#include "engine/io/io.h"

#define LINE_WIDTH 100

/* ---- building the tree ----------------------------------------------------------------- */

/* A value text is a JSON number when it is a plain number literal, otherwise a string. */
static cJSON *value_node(const char *text)
{
    char num[40];
    if (lb__number_canon(text, num, sizeof num)) {
        return cJSON_CreateRaw(num);
    }
    return cJSON_CreateString(text);
}

/* Add item under key; on failure item is freed and 0 returned. */
static int add(cJSON *obj, const char *key, cJSON *item)
{
    if (item == NULL) {
        return 0;
    }
    if (!cJSON_AddItemToObject(obj, key, item)) {
        cJSON_Delete(item);
        return 0;
    }
    return 1;
}

static int append(cJSON *arr, cJSON *item)
{
    if (item == NULL) {
        return 0;
    }
    if (!cJSON_AddItemToArray(arr, item)) {
        cJSON_Delete(item);
        return 0;
    }
    return 1;
}

static cJSON *params_node(const lb_mparam *p, int n)
{
    cJSON *obj = cJSON_CreateObject();
    int i;
    for (i = 0; obj != NULL && i < n; i++) {
        if (!add(obj, p[i].name, value_node(p[i].value))) {
            cJSON_Delete(obj);
            return NULL;
        }
    }
    return obj;
}

static cJSON *ports_node(const lb_mport *p, int n)
{
    cJSON *arr = cJSON_CreateArray();
    int i;
    for (i = 0; arr != NULL && i < n; i++) {
        if (!append(arr, cJSON_CreateString(p[i].name))) {
            cJSON_Delete(arr);
            return NULL;
        }
    }
    return arr;
}

static cJSON *conn_node(const lb_mconn *c)
{
    cJSON *obj = cJSON_CreateObject(), *to;
    int i, ok = obj != NULL && add(obj, "from", cJSON_CreateString(c->from));

    if (ok && c->n_to == 1) {
        ok = add(obj, "to", cJSON_CreateString(c->to[0]));
    } else if (ok) {
        to = cJSON_CreateArray();
        for (i = 0; to != NULL && i < c->n_to; i++) {
            if (!append(to, cJSON_CreateString(c->to[i]))) {
                cJSON_Delete(to);
                to = NULL;
            }
        }
        ok = add(obj, "to", to);
    }
    if (!ok) {
        cJSON_Delete(obj);
        return NULL;
    }
    return obj;
}

static int add_scope(cJSON *obj, const lb_msys *s);

static cJSON *block_node(const lb_mblock *b)
{
    int is_sub = b->sys != NULL || b->src != NULL;
    cJSON *obj = cJSON_CreateObject();
    int ok = obj != NULL && add(obj, "type", cJSON_CreateString(is_sub ? "subsystem" : b->type));

    if (ok && b->src != NULL) {
        ok = add(obj, "src", cJSON_CreateString(b->src));
    }
    if (ok && is_sub && b->src == NULL && b->sys->n_defs > 0) {
        ok = add(obj, "parameters", params_node(b->sys->defs, b->sys->n_defs));
    }
    if (ok && b->n_params > 0) {
        ok = add(obj, "params", params_node(b->params, b->n_params));
    }
    if (ok && is_sub && b->src == NULL) {
        ok = add_scope(obj, b->sys);
    }
    if (!ok) {
        cJSON_Delete(obj);
        return NULL;
    }
    return obj;
}

/* Ports, blocks and connections of a scope (its parameters are added by the caller, because
 * a subsystem's overrides go between them). */
static int add_scope(cJSON *obj, const lb_msys *s)
{
    cJSON *blocks, *conns;
    int i, ok = 1;

    if (s->n_inports > 0) {
        ok = add(obj, "inports", ports_node(s->inports, s->n_inports));
    }
    if (ok && s->n_outports > 0) {
        ok = add(obj, "outports", ports_node(s->outports, s->n_outports));
    }
    if (ok && s->n_blocks > 0) {
        blocks = cJSON_CreateObject();
        for (i = 0; blocks != NULL && i < s->n_blocks; i++) {
            if (!add(blocks, s->blocks[i].name, block_node(&s->blocks[i]))) {
                cJSON_Delete(blocks);
                blocks = NULL;
            }
        }
        ok = add(obj, "blocks", blocks);
    }
    if (ok && s->n_conns > 0) {
        conns = cJSON_CreateArray();
        for (i = 0; conns != NULL && i < s->n_conns; i++) {
            if (!append(conns, conn_node(&s->conns[i]))) {
                cJSON_Delete(conns);
                conns = NULL;
            }
        }
        ok = add(obj, "connections", conns);
    }
    return ok;
}

static cJSON *log_node(const lb_mlog *l)
{
    cJSON *obj = cJSON_CreateObject();
    int ok = obj != NULL && add(obj, "signal", cJSON_CreateString(l->signal));
    if (ok && l->name != NULL) {
        ok = add(obj, "name", cJSON_CreateString(l->name));
    }
    if (ok && l->unit != NULL) {
        ok = add(obj, "unit", cJSON_CreateString(l->unit));
    }
    if (!ok) {
        cJSON_Delete(obj);
        return NULL;
    }
    return obj;
}

/* "use": the libraries written in this diagram (not those of files it includes). */
static int add_uses(cJSON *root, const lb_model *m)
{
    cJSON *uses;
    int i, n = 0;
    for (i = 0; i < m->n_uses; i++) {
        n += !m->uses[i].included;
    }
    if (n == 0) {
        return 1;
    }
    uses = cJSON_CreateArray();
    for (i = 0; uses != NULL && i < m->n_uses; i++) {
        if (!m->uses[i].included && !append(uses, cJSON_CreateString(m->uses[i].library))) {
            cJSON_Delete(uses);
            uses = NULL;
        }
    }
    return add(root, "use", uses);
}

static cJSON *model_node(const lb_model *m)
{
    cJSON *root = cJSON_CreateObject(), *logs;
    int i, ok = root != NULL;

    ok = ok &&
         add(root, "schema", cJSON_CreateNumber(m->schema > 0 ? m->schema : LB_SCHEMA_VERSION));
    if (ok && m->name != NULL) {
        ok = add(root, "name", cJSON_CreateString(m->name));
    }
    if (ok) {
        ok = add_uses(root, m);
    }
    if (ok && m->root.n_defs > 0) {
        ok = add(root, "parameters", params_node(m->root.defs, m->root.n_defs));
    }
    if (ok && m->n_settings > 0) {
        ok = add(root, "simulation", params_node(m->settings, m->n_settings));
    }
    ok = ok && add_scope(root, &m->root);
    if (ok && m->n_logs > 0) {
        logs = cJSON_CreateArray();
        for (i = 0; logs != NULL && i < m->n_logs; i++) {
            if (!append(logs, log_node(&m->logs[i]))) {
                cJSON_Delete(logs);
                logs = NULL;
            }
        }
        ok = add(root, "log", logs);
    }
    if (!ok) {
        cJSON_Delete(root);
        return NULL;
    }
    return root;
}

/* ---- printing -------------------------------------------------------------------------- */

static size_t put_string(FILE *f, const char *s)
{
    size_t n = 2;
    const unsigned char *p;
    if (f != NULL) {
        fputc('"', f);
    }
    for (p = (const unsigned char *)s; *p != '\0'; p++) {
        const char *esc = NULL;
        char u[8];
        switch (*p) {
        case '"':
            esc = "\\\"";
            break;
        case '\\':
            esc = "\\\\";
            break;
        case '\n':
            esc = "\\n";
            break;
        case '\r':
            esc = "\\r";
            break;
        case '\t':
            esc = "\\t";
            break;
        case '\b':
            esc = "\\b";
            break;
        case '\f':
            esc = "\\f";
            break;
        default:
            if (*p < 0x20) {
                snprintf(u, sizeof u, "\\u%04x", *p);
                esc = u;
            }
        }
        if (esc != NULL) {
            n += strlen(esc);
            if (f != NULL) {
                fputs(esc, f);
            }
        } else {
            n++;
            if (f != NULL) {
                fputc(*p, f);
            }
        }
    }
    if (f != NULL) {
        fputc('"', f);
    }
    return n;
}

/* Print n on one line (f == NULL only measures); returns the length. */
static size_t put_inline(FILE *f, const cJSON *n)
{
    const cJSON *c;
    size_t len = 2;
    int first = 1;

    if (cJSON_IsRaw(n)) {
        if (f != NULL) {
            fputs(n->valuestring, f);
        }
        return strlen(n->valuestring);
    }
    if (cJSON_IsNumber(n)) {
        char num[40];
        lb__number_format(n->valuedouble, num, sizeof num);
        if (f != NULL) {
            fputs(num, f);
        }
        return strlen(num);
    }
    if (cJSON_IsString(n)) {
        return put_string(f, n->valuestring);
    }
    if (f != NULL) {
        fputc(cJSON_IsObject(n) ? '{' : '[', f);
    }
    cJSON_ArrayForEach(c, n)
    {
        if (!first) {
            len += 2;
            if (f != NULL) {
                fputs(", ", f);
            }
        }
        first = 0;
        if (cJSON_IsObject(n)) {
            len += put_string(f, c->string) + 2;
            if (f != NULL) {
                fputs(": ", f);
            }
        }
        len += put_inline(f, c);
    }
    if (f != NULL) {
        fputc(cJSON_IsObject(n) ? '}' : ']', f);
    }
    return len;
}

static int always_expanded(const char *key)
{
    return key != NULL && (strcmp(key, "blocks") == 0 || strcmp(key, "connections") == 0 ||
                           strcmp(key, "log") == 0);
}

/* Print n starting at column col of a line indented by depth levels. */
static void put_pretty(FILE *f, const cJSON *n, int depth, size_t col, int expand)
{
    const cJSON *c;
    int is_obj = cJSON_IsObject(n);

    if ((!cJSON_IsObject(n) && !cJSON_IsArray(n)) || n->child == NULL ||
        (!expand && col + put_inline(NULL, n) <= LINE_WIDTH)) {
        put_inline(f, n);
        return;
    }
    fputs(is_obj ? "{\n" : "[\n", f);
    cJSON_ArrayForEach(c, n)
    {
        size_t at = (size_t)(2 * depth + 2);
        fprintf(f, "%*s", 2 * depth + 2, "");
        if (is_obj) {
            at += put_string(f, c->string) + 2;
            fputs(": ", f);
        }
        put_pretty(f, c, depth + 1, at + (c->next != NULL ? 1 : 0),
                   is_obj && always_expanded(c->string));
        fputs(c->next != NULL ? ",\n" : "\n", f);
    }
    fprintf(f, "%*s%c", 2 * depth, "", is_obj ? '}' : ']');
}

lb_status lb__json_write(const lb_model *m, FILE *f, lb_diag *diag)
{
    cJSON *root = model_node(m);
    if (root == NULL) {
        lb__diag_at(diag, LB_ERR_NOMEM, NULL, NULL, "out of memory");
        return LB_ERR_NOMEM;
    }
    put_pretty(f, root, 0, 0, 1);
    fputc('\n', f);
    cJSON_Delete(root);
    return ferror(f) ? LB_ERR_IO : LB_OK;
}
