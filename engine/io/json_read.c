/*
 * JSON diagram reader: json_pos.c checks the syntax and records positions, cJSON parses the
 * values, and this file walks the cJSON tree against the diagram format, building the JSON
 * pointer of each element as it goes so every element and error gets a line:col and pointer.
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/suggest.h"
#include "engine/io/io.h"

typedef struct jr {
    lb_io_load *L;
    lb_context *ctx; /* the model's: the tree is made in its memory */
    const char *file;
    lb_jtable t;
    lb_jptr p;
} jr;

/* ---- positions and errors -------------------------------------------------------------- */

/* Location of the current pointer: its key (at_value == 0) or its value. The pointer text is
 * borrowed from J->p: copy it (own_loc) before keeping the location. */
static lb_loc cur_loc(const jr *J, int at_value)
{
    const lb_jpos *pos = lb__json_find(&J->t, J->p.s);
    lb_loc loc;
    loc.file = J->file;
    loc.line = pos != NULL ? (at_value ? pos->vline : pos->line) : 0;
    loc.col = pos != NULL ? (at_value ? pos->vcol : pos->col) : 0;
    loc.pointer = J->p.s;
    return loc;
}

static lb_status fail(jr *J, lb_status st, int at_value, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static lb_status fail(jr *J, lb_status st, int at_value, const char *fmt, ...)
{
    char msg[768];
    lb_loc loc = cur_loc(J, at_value);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    lb__diag_at(J->L->diag, st, &loc, NULL, "%s", msg);
    return st;
}

static lb_status nomem(jr *J)
{
    return fail(J, LB_ERR_NOMEM, 0, "out of memory");
}

static lb_status own_loc(jr *J, int at_value, lb_loc *out)
{
    *out = cur_loc(J, at_value);
    out->pointer = lb__strdup(J->ctx, J->p.s);
    return out->pointer != NULL ? LB_OK : nomem(J);
}

static lb_status push_key(jr *J, const char *key)
{
    return lb__jptr_push_key(&J->p, key) ? LB_OK : nomem(J);
}

static lb_status push_index(jr *J, int i)
{
    return lb__jptr_push_index(&J->p, i) ? LB_OK : nomem(J);
}

static lb_status expect(jr *J, int ok, const char *what, const char *type)
{
    return ok ? LB_OK : fail(J, LB_ERR_MODEL, 1, "'%s' must be %s", what, type);
}

static lb_status unknown_key(jr *J, const char *key, const char *where)
{
    return fail(J, LB_ERR_MODEL, 0, "unknown key '%s' in %s", key, where);
}

/* ---- values ---------------------------------------------------------------------------- */

static int is_scalar(const cJSON *v)
{
    return cJSON_IsNumber(v) || cJSON_IsString(v) || cJSON_IsBool(v);
}

static void put_scalar(FILE *f, const cJSON *v)
{
    char num[40];
    if (cJSON_IsNumber(v)) {
        lb__number_format(v->valuedouble, num, sizeof num);
        fputs(num, f);
    } else if (cJSON_IsString(v)) {
        fputs(v->valuestring, f);
    } else {
        fputs(cJSON_IsTrue(v) ? "1" : "0", f);
    }
}

/* A row "a, b, c" of scalars; *bad is the index of the first non-scalar, or -1. */
static void put_row(FILE *f, const cJSON *row, int *bad)
{
    const cJSON *x;
    int i = 0;
    *bad = -1;
    cJSON_ArrayForEach(x, row)
    {
        if (!is_scalar(x)) {
            *bad = i;
            return;
        }
        if (i++ > 0) {
            fputs(", ", f);
        }
        put_scalar(f, x);
    }
}

/* An array as matrix text: scalars "[a, b, c]", arrays of scalars "[a, b; c, d]". */
static lb_status array_text(jr *J, const cJSON *v, FILE *f)
{
    const cJSON *first = v->child, *row;
    size_t saved = J->p.len;
    int bad, r = 0;

    fputc('[', f);
    if (first == NULL || is_scalar(first)) {
        put_row(f, v, &bad);
    } else {
        bad = -1;
        cJSON_ArrayForEach(row, v)
        {
            if (!cJSON_IsArray(row)) {
                bad = r;
                break;
            }
            if (r++ > 0) {
                fputs("; ", f);
            }
            put_row(f, row, &bad);
            if (bad >= 0) {
                if (push_index(J, r - 1) != LB_OK) {
                    return LB_ERR_NOMEM;
                }
                break;
            }
        }
    }
    if (bad >= 0) {
        lb_status rc = push_index(J, bad);
        if (rc == LB_OK) {
            rc = fail(J, LB_ERR_MODEL, 1,
                      "an array value must hold numbers or strings, or rows of them (a matrix)");
        }
        lb__jptr_pop(&J->p, saved);
        return rc;
    }
    fputc(']', f);
    return LB_OK;
}

/* The expression text of a parameter value at the current pointer, in the context's memory
 * (an array is printed into a stdio memory stream, then copied). */
static lb_status value_text(jr *J, const cJSON *v, char **out)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f;
    lb_status rc = LB_OK;

    *out = NULL;
    if (cJSON_IsString(v)) {
        *out = lb__strdup(J->ctx, v->valuestring);
        return *out != NULL ? LB_OK : nomem(J);
    }
    if (!is_scalar(v) && !cJSON_IsArray(v)) {
        return fail(J, LB_ERR_MODEL, 1,
                    "a parameter value must be a number, string, boolean or array");
    }
    f = open_memstream(&text, &len);
    if (f == NULL) {
        return nomem(J);
    }
    if (cJSON_IsArray(v)) {
        rc = array_text(J, v, f);
    } else {
        put_scalar(f, v);
    }
    if (fclose(f) != 0 && rc == LB_OK) {
        rc = nomem(J);
    }
    if (rc != LB_OK) {
        free(text); /* the stream's, from the C library */
        return rc;
    }
    *out = lb__model_string(J->ctx, text, len);
    return *out != NULL ? LB_OK : nomem(J);
}

/* ---- elements -------------------------------------------------------------------------- */

/* An object of name: value pairs appended to p (definitions, parameters, overrides). */
static lb_status read_params(jr *J, const cJSON *obj, const char *what, lb_mparam **p, int *n)
{
    const cJSON *v;
    lb_status rc = expect(J, cJSON_IsObject(obj), what, "an object");

    cJSON_ArrayForEach(v, obj)
    {
        size_t saved = J->p.len;
        lb_mparam *slot;
        if (rc != LB_OK) {
            break;
        }
        rc = push_key(J, v->string);
        if (rc == LB_OK && v->string[0] == '\0') {
            rc = fail(J, LB_ERR_MODEL, 0, "a parameter name must not be empty");
        }
        if (rc != LB_OK) {
            break;
        }
        slot = lb__array_push(J->ctx, p, n, sizeof **p);
        if (slot == NULL) {
            return nomem(J);
        }
        slot->name = lb__strdup(J->ctx, v->string);
        if (slot->name == NULL) {
            return nomem(J);
        }
        rc = value_text(J, v, &slot->value);
        if (rc == LB_OK) {
            rc = own_loc(J, 0, &slot->loc);
        }
        lb__jptr_pop(&J->p, saved);
    }
    return rc;
}

static lb_status read_settings(jr *J, const cJSON *obj, lb_model *m)
{
    const cJSON *v;
    lb_status rc = expect(J, cJSON_IsObject(obj), "simulation", "an object");

    if (rc == LB_OK) {
        rc = own_loc(J, 0, &m->settings_loc);
    }
    cJSON_ArrayForEach(v, obj)
    {
        size_t saved = J->p.len;
        if (rc != LB_OK) {
            break;
        }
        rc = push_key(J, v->string);
        if (rc == LB_OK && !lb__setting_known(v->string)) {
            char hint[128];
            rc = fail(J, LB_ERR_MODEL, 0, "unknown key '%s' in simulation (known: %s)%s", v->string,
                      lb__setting_names(), lb__setting_suggest(hint, sizeof hint, v->string));
        }
        lb__jptr_pop(&J->p, saved);
    }
    return rc == LB_OK ? read_params(J, obj, "simulation", &m->settings, &m->n_settings) : rc;
}

static int port_taken(lb_msys *sys, const char *name)
{
    return lb__mport_taken(sys, name);
}

static lb_status read_ports(jr *J, const cJSON *arr, const char *what, lb_msys *sys, int is_out)
{
    const cJSON *v;
    int i = 0;
    lb_status rc = expect(J, cJSON_IsArray(arr), what, "an array of port names");

    cJSON_ArrayForEach(v, arr)
    {
        size_t saved = J->p.len;
        lb_mport *slot;
        if (rc != LB_OK) {
            break;
        }
        rc = push_index(J, i++);
        if (rc == LB_OK && (!cJSON_IsString(v) || v->valuestring[0] == '\0')) {
            rc = fail(J, LB_ERR_MODEL, 1, "a port name must be a non-empty string");
        }
        if (rc == LB_OK && port_taken(sys, v->valuestring)) {
            rc = fail(J, LB_ERR_MODEL, 1, "duplicate port name '%s'", v->valuestring);
        }
        if (rc == LB_OK) {
            slot = is_out ? lb__array_push(J->ctx, &sys->outports, &sys->n_outports, sizeof *slot)
                          : lb__array_push(J->ctx, &sys->inports, &sys->n_inports, sizeof *slot);
            if (slot == NULL || (slot->name = lb__strdup(J->ctx, v->valuestring)) == NULL) {
                return nomem(J);
            }
            rc = own_loc(J, 1, &slot->loc);
        }
        lb__jptr_pop(&J->p, saved);
    }
    return rc;
}

/* The XML spelling separates fan-out endpoints with blanks or commas, so no endpoint may
 * contain one (the pointer is at the endpoint). */
static lb_status add_endpoint(jr *J, const char *text, lb_mconn *c)
{
    char **slot;
    if (strpbrk(text, " \t\n\r,") != NULL) {
        return fail(J, LB_ERR_MODEL, 1, "endpoint '%s' must not contain blanks or commas", text);
    }
    slot = lb__array_push(J->ctx, &c->to, &c->n_to, sizeof *slot);
    if (slot == NULL) {
        return nomem(J);
    }
    *slot = lb__strdup(J->ctx, text);
    if (*slot == NULL) {
        c->n_to--;
        return nomem(J);
    }
    return LB_OK;
}

/* "to": one endpoint or an array of them (fan-out); the pointer is at "to". */
static lb_status read_endpoints(jr *J, const cJSON *to, lb_mconn *c)
{
    const cJSON *v;
    int i = 0;
    lb_status rc = LB_OK;

    if (cJSON_IsString(to) && to->valuestring[0] != '\0') {
        return add_endpoint(J, to->valuestring, c);
    }
    if (!cJSON_IsArray(to) || to->child == NULL) {
        return fail(J, LB_ERR_MODEL, 1, "'to' must be an endpoint or a non-empty array of them");
    }
    cJSON_ArrayForEach(v, to)
    {
        size_t saved = J->p.len;
        if (rc != LB_OK) {
            break;
        }
        rc = push_index(J, i++);
        if (rc == LB_OK && (!cJSON_IsString(v) || v->valuestring[0] == '\0')) {
            rc = fail(J, LB_ERR_MODEL, 1, "an endpoint must be a non-empty string");
        }
        if (rc == LB_OK) {
            rc = add_endpoint(J, v->valuestring, c);
        }
        lb__jptr_pop(&J->p, saved);
    }
    return rc;
}

static lb_status read_conn(jr *J, const cJSON *obj, lb_msys *sys)
{
    const cJSON *v, *from = NULL, *to = NULL;
    size_t saved = J->p.len;
    lb_mconn *c;
    lb_status rc = expect(J, cJSON_IsObject(obj), "a connection", "an object");

    cJSON_ArrayForEach(v, obj)
    {
        if (rc != LB_OK) {
            break;
        }
        if (strcmp(v->string, "from") == 0) {
            from = v;
        } else if (strcmp(v->string, "to") == 0) {
            to = v;
        } else {
            rc = push_key(J, v->string);
            if (rc == LB_OK) {
                rc = unknown_key(J, v->string, "a connection");
            }
        }
    }
    if (rc == LB_OK && (from == NULL || to == NULL)) {
        rc =
            fail(J, LB_ERR_MODEL, 1, "a connection needs a '%s' key", from == NULL ? "from" : "to");
    }
    if (rc == LB_OK && (!cJSON_IsString(from) || from->valuestring[0] == '\0')) {
        rc = push_key(J, "from");
        if (rc == LB_OK) {
            rc = fail(J, LB_ERR_MODEL, 1, "'from' must be a non-empty string");
        }
    }
    lb__jptr_pop(&J->p, saved);
    if (rc != LB_OK) {
        return rc;
    }
    c = lb__array_push(J->ctx, &sys->conns, &sys->n_conns, sizeof *c);
    if (c == NULL || (c->from = lb__strdup(J->ctx, from->valuestring)) == NULL) {
        return nomem(J);
    }
    rc = own_loc(J, 1, &c->loc);
    if (rc == LB_OK) {
        rc = push_key(J, "to");
    }
    if (rc == LB_OK) {
        rc = read_endpoints(J, to, c);
    }
    lb__jptr_pop(&J->p, saved);
    return rc;
}

static lb_status read_conns(jr *J, const cJSON *arr, lb_msys *sys)
{
    const cJSON *v;
    int i = 0;
    lb_status rc = expect(J, cJSON_IsArray(arr), "connections", "an array");

    cJSON_ArrayForEach(v, arr)
    {
        size_t saved = J->p.len;
        if (rc != LB_OK) {
            break;
        }
        rc = push_index(J, i++);
        if (rc == LB_OK) {
            rc = read_conn(J, v, sys);
        }
        lb__jptr_pop(&J->p, saved);
    }
    return rc;
}

static lb_status read_log(jr *J, const cJSON *obj, lb_model *m)
{
    const cJSON *v, *signal = NULL, *name = NULL, *unit = NULL;
    lb_mlog *slot;
    lb_status rc = expect(J, cJSON_IsObject(obj), "a log entry", "an object");

    cJSON_ArrayForEach(v, obj)
    {
        size_t saved = J->p.len;
        if (rc != LB_OK) {
            break;
        }
        rc = push_key(J, v->string);
        if (rc != LB_OK) {
            break;
        }
        if (strcmp(v->string, "signal") == 0 || strcmp(v->string, "name") == 0 ||
            strcmp(v->string, "unit") == 0) {
            if (!cJSON_IsString(v) || v->valuestring[0] == '\0') {
                rc = fail(J, LB_ERR_MODEL, 1, "'%s' must be a non-empty string", v->string);
            }
            *(v->string[0] == 's' ? &signal : v->string[0] == 'n' ? &name : &unit) = v;
        } else {
            rc = unknown_key(J, v->string, "a log entry");
        }
        lb__jptr_pop(&J->p, saved);
    }
    if (rc == LB_OK && signal == NULL) {
        rc = fail(J, LB_ERR_MODEL, 1, "a log entry needs a 'signal' key");
    }
    if (rc != LB_OK) {
        return rc;
    }
    slot = lb__array_push(J->ctx, &m->logs, &m->n_logs, sizeof *slot);
    if (slot == NULL || (slot->signal = lb__strdup(J->ctx, signal->valuestring)) == NULL) {
        return nomem(J);
    }
    if (name != NULL && (slot->name = lb__strdup(J->ctx, name->valuestring)) == NULL) {
        return nomem(J);
    }
    if (unit != NULL && (slot->unit = lb__strdup(J->ctx, unit->valuestring)) == NULL) {
        return nomem(J);
    }
    return own_loc(J, 1, &slot->loc);
}

static lb_status read_logs(jr *J, const cJSON *arr, lb_model *m)
{
    const cJSON *v;
    int i = 0;
    lb_status rc = expect(J, cJSON_IsArray(arr), "log", "an array");

    cJSON_ArrayForEach(v, arr)
    {
        size_t saved = J->p.len;
        if (rc != LB_OK) {
            break;
        }
        rc = push_index(J, i++);
        if (rc == LB_OK) {
            rc = read_log(J, v, m);
        }
        lb__jptr_pop(&J->p, saved);
    }
    return rc;
}

/* "use": ["acme.flex", ...]: plugin libraries by name, resolved on the search path at load. */
static lb_status read_uses(jr *J, const cJSON *arr, int included)
{
    const cJSON *v;
    int i = 0;
    lb_status rc = expect(J, cJSON_IsArray(arr), "use", "an array of library names");

    cJSON_ArrayForEach(v, arr)
    {
        size_t saved = J->p.len;
        lb_loc loc;
        if (rc != LB_OK) {
            break;
        }
        rc = push_index(J, i++);
        if (rc == LB_OK && (!cJSON_IsString(v) || v->valuestring[0] == '\0')) {
            rc = fail(J, LB_ERR_MODEL, 1, "a 'use' entry must be a non-empty string");
        }
        if (rc == LB_OK) {
            rc = own_loc(J, 1, &loc);
        }
        if (rc == LB_OK && lb__model_add_use(J->L->m, v->valuestring, &loc, included) != LB_OK) {
            lb__loc_free(J->ctx, &loc);
            rc = nomem(J);
        }
        lb__jptr_pop(&J->p, saved);
    }
    return rc;
}

static lb_status read_blocks(jr *J, const cJSON *obj, lb_msys *sys);

/* A member of a scope (the diagram, an inline subsystem or a file used through src). Returns
 * 1 in *done when key was one of the scope keys. */
static lb_status read_scope_key(jr *J, const cJSON *v, lb_msys *sys, int *done)
{
    const char *k = v->string;
    *done = 1;
    if (strcmp(k, "parameters") == 0) {
        return read_params(J, v, "parameters", &sys->defs, &sys->n_defs);
    }
    if (strcmp(k, "inports") == 0 || strcmp(k, "outports") == 0) {
        return read_ports(J, v, k, sys, k[0] == 'o');
    }
    if (strcmp(k, "blocks") == 0) {
        return read_blocks(J, v, sys);
    }
    if (strcmp(k, "connections") == 0) {
        return read_conns(J, v, sys);
    }
    *done = 0;
    return LB_OK;
}

static const cJSON *member(const cJSON *obj, const char *key)
{
    return cJSON_GetObjectItemCaseSensitive(obj, key);
}

static lb_status read_subsystem(jr *J, const cJSON *obj, lb_mblock *b)
{
    const cJSON *v, *src = member(obj, "src");
    lb_status rc = LB_OK;
    lb_loc src_loc;

    if (J->L->depth >= LB_IO_MAX_DEPTH) {
        return fail(J, LB_ERR_MODEL, 0, "subsystems nested deeper than %d levels", LB_IO_MAX_DEPTH);
    }
    b->sys = lb__msys_new(J->ctx);
    if (b->sys == NULL) {
        return nomem(J);
    }
    b->sys->file = J->file;
    cJSON_ArrayForEach(v, obj)
    {
        size_t saved = J->p.len;
        int done = 0;
        const char *k = v->string;
        if (rc != LB_OK) {
            break;
        }
        rc = push_key(J, k);
        if (rc != LB_OK) {
            break;
        }
        if (strcmp(k, "type") == 0) {
            done = 1;
        } else if (strcmp(k, "src") == 0) {
            done = 1;
            rc = expect(J, cJSON_IsString(v) && v->valuestring[0] != '\0', "src",
                        "a non-empty file name");
            if (rc == LB_OK) {
                b->src = lb__strdup(J->ctx, v->valuestring);
                rc = b->src != NULL ? LB_OK : nomem(J);
            }
        } else if (strcmp(k, "params") == 0) {
            done = 1;
            rc = read_params(J, v, "params", &b->params, &b->n_params);
        } else if (src != NULL && (strcmp(k, "parameters") == 0 || strcmp(k, "inports") == 0 ||
                                   strcmp(k, "outports") == 0 || strcmp(k, "blocks") == 0 ||
                                   strcmp(k, "connections") == 0)) {
            done = 1;
            rc = fail(J, LB_ERR_MODEL, 0,
                      "a subsystem with 'src' cannot also have '%s' (its contents come from the "
                      "file; only 'params' overrides may be given)",
                      k);
        } else if (strcmp(k, "log") == 0) {
            done = 1;
            rc = fail(J, LB_ERR_MODEL, 0,
                      "log entries are only allowed at the top level of the "
                      "diagram");
        } else {
            J->L->depth++;
            rc = read_scope_key(J, v, b->sys, &done);
            J->L->depth--;
        }
        if (rc == LB_OK && !done) {
            rc = unknown_key(J, k, "a subsystem");
        }
        lb__jptr_pop(&J->p, saved);
    }
    if (rc == LB_OK && b->src != NULL) {
        /* src_loc borrows J->p: rebuild it now that the pointer has moved on. */
        size_t saved = J->p.len;
        rc = push_key(J, "src");
        if (rc == LB_OK) {
            src_loc = cur_loc(J, 1);
            J->L->depth++;
            rc = lb__io_include(J->L, J->file, b->src, &src_loc, b->sys);
            J->L->depth--;
        }
        lb__jptr_pop(&J->p, saved);
    }
    return rc;
}

/* An unknown key in a block: a subsystem's key under a misspelt "subsystem" type says so;
 * otherwise the closest key a block has is suggested. */
static lb_status unknown_block_key(jr *J, const char *key, const char *type)
{
    static const char *const keys[] = {"type", "params"};
    static const char *const sub_keys[] = {"inports",     "outports",   "blocks",
                                           "connections", "parameters", "src"};
    static const char *const subsystem[] = {"subsystem"};
    char hint[96];
    for (size_t i = 0; i < sizeof sub_keys / sizeof sub_keys[0]; i++) {
        if (strcmp(key, sub_keys[i]) == 0) {
            return fail(
                J, LB_ERR_MODEL, 0,
                "unknown key '%s' in a block of type '%s': only a subsystem has it%s", key, type,
                lb__suggest(type, subsystem, 1) ? "; did you mean \"type\": \"subsystem\"?" : "");
        }
    }
    return fail(J, LB_ERR_MODEL, 0, "unknown key '%s' in a block%s", key,
                lb__suggest_text(hint, sizeof hint, key, keys, 2));
}

static lb_status read_block(jr *J, const cJSON *obj, lb_msys *sys)
{
    const cJSON *v, *type;
    lb_mblock *b;
    lb_status rc;

    if (!cJSON_IsObject(obj)) {
        return fail(J, LB_ERR_MODEL, 1, "a block must be an object");
    }
    type = member(obj, "type");
    if (type == NULL) {
        return fail(J, LB_ERR_MODEL, 0, "block '%s' needs a 'type' key", obj->string);
    }
    if (!cJSON_IsString(type) || type->valuestring[0] == '\0') {
        size_t saved = J->p.len;
        rc = push_key(J, "type");
        if (rc == LB_OK) {
            rc = fail(J, LB_ERR_MODEL, 1, "'type' must be a non-empty string");
        }
        lb__jptr_pop(&J->p, saved);
        return rc;
    }
    b = lb__array_push(J->ctx, &sys->blocks, &sys->n_blocks, sizeof *b);
    if (b == NULL || (b->name = lb__strdup(J->ctx, obj->string)) == NULL ||
        (b->type = lb__strdup(J->ctx, type->valuestring)) == NULL) {
        return nomem(J);
    }
    rc = own_loc(J, 0, &b->loc);
    if (rc != LB_OK) {
        return rc;
    }
    if (strcmp(b->type, "subsystem") == 0) {
        return read_subsystem(J, obj, b);
    }
    cJSON_ArrayForEach(v, obj)
    {
        size_t saved = J->p.len;
        if (rc != LB_OK) {
            break;
        }
        rc = push_key(J, v->string);
        if (rc != LB_OK) {
            break;
        }
        if (strcmp(v->string, "params") == 0) {
            rc = read_params(J, v, "params", &b->params, &b->n_params);
        } else if (strcmp(v->string, "type") != 0) {
            rc = unknown_block_key(J, v->string, b->type);
        }
        lb__jptr_pop(&J->p, saved);
    }
    return rc;
}

static lb_status read_blocks(jr *J, const cJSON *obj, lb_msys *sys)
{
    const cJSON *v;
    lb_status rc = expect(J, cJSON_IsObject(obj), "blocks", "an object");

    cJSON_ArrayForEach(v, obj)
    {
        size_t saved = J->p.len;
        if (rc != LB_OK) {
            break;
        }
        rc = push_key(J, v->string);
        if (rc == LB_OK && v->string[0] == '\0') {
            rc = fail(J, LB_ERR_MODEL, 0, "a block name must not be empty");
        }
        if (rc == LB_OK) {
            rc = read_block(J, v, sys);
        }
        lb__jptr_pop(&J->p, saved);
    }
    return rc;
}

/* ---- the document ---------------------------------------------------------------------- */

/* A finite whole number (any size: compare it as a double, cast only once it is in range). */
static int is_integral(double x)
{
    return isfinite(x) && floor(x) == x;
}

static lb_status read_schema(jr *J, const cJSON *root, int *schema)
{
    const cJSON *v = member(root, "schema");
    size_t saved = J->p.len;
    char num[40];
    lb_status rc;

    if (v == NULL) {
        return fail(J, LB_ERR_MODEL, 1, "the diagram needs a 'schema' key");
    }
    rc = push_key(J, "schema");
    /* Checked as a double before any cast: 1e400 (infinite) or 1e300 do not fit an integer
     * type, and converting them would be undefined behaviour. */
    if (rc == LB_OK && (!cJSON_IsNumber(v) || !is_integral(v->valuedouble))) {
        rc = fail(J, LB_ERR_MODEL, 1, "'schema' must be an integer");
    }
    if (rc == LB_OK) {
        lb__number_format(v->valuedouble, num, sizeof num);
        if (v->valuedouble < 1) {
            rc = fail(J, LB_ERR_MODEL, 1, "invalid schema %s (expected a positive integer)", num);
        } else if (v->valuedouble > LB_SCHEMA_VERSION) {
            rc = fail(J, LB_ERR_MODEL, 1,
                      "diagram schema %s is newer than this limber supports (%d)", num,
                      LB_SCHEMA_VERSION);
        } else {
            *schema = (int)v->valuedouble;
        }
    }
    lb__jptr_pop(&J->p, saved);
    return rc;
}

static lb_status read_root(jr *J, const cJSON *root, lb_msys *sys, int is_root)
{
    lb_model *m = J->L->m;
    const cJSON *v;
    int schema = 0;
    lb_status rc;

    if (!cJSON_IsObject(root)) {
        return fail(J, LB_ERR_MODEL, 1, "the diagram must be a JSON object");
    }
    rc = read_schema(J, root, &schema);
    if (rc != LB_OK) {
        return rc;
    }
    sys->file = J->file;
    if (is_root) {
        m->schema = schema;
        rc = own_loc(J, 1, &m->loc);
    }
    cJSON_ArrayForEach(v, root)
    {
        size_t saved = J->p.len;
        const char *k = v->string;
        int done = 1;
        if (rc != LB_OK) {
            break;
        }
        rc = push_key(J, k);
        if (rc != LB_OK) {
            break;
        }
        if (strcmp(k, "schema") == 0) {
            /* read above */
        } else if (strcmp(k, "$schema") == 0) {
            /* The JSON Schema an editor checks the file against (limber schema --json). */
            rc = expect(J, cJSON_IsString(v), "$schema", "a string");
        } else if (strcmp(k, "name") == 0) {
            rc = expect(J, cJSON_IsString(v), "name", "a string");
            if (rc == LB_OK && is_root && (m->name = lb__strdup(J->ctx, v->valuestring)) == NULL) {
                rc = nomem(J);
            }
        } else if (strcmp(k, "simulation") == 0) {
            /* A file used through src= is a diagram of its own: its settings and logs are not
             * ours and are not read. */
            rc = is_root ? read_settings(J, v, m) : LB_OK;
        } else if (strcmp(k, "log") == 0) {
            rc = is_root ? read_logs(J, v, m) : LB_OK;
        } else if (strcmp(k, "use") == 0) {
            rc = read_uses(J, v, !is_root);
        } else {
            rc = read_scope_key(J, v, sys, &done);
        }
        if (rc == LB_OK && !done) {
            rc = unknown_key(J, k, "the diagram");
        }
        lb__jptr_pop(&J->p, saved);
    }
    return rc;
}

lb_status lb__json_read(lb_io_load *L, const char *text, size_t len, const char *file, lb_msys *sys,
                        int is_root)
{
    const char *end = NULL;
    cJSON *root = NULL;
    lb_status rc;
    jr J;

    memset(&J, 0, sizeof J);
    J.L = L;
    J.ctx = L->m->ctx;
    J.file = file;
    if (len > LB_IO_MAX_BYTES) {
        lb_loc loc = {file, 0, 0, NULL};
        lb__diag_at(L->diag, LB_ERR_IO, &loc, NULL, "diagram is larger than %zu MiB",
                    LB_IO_MAX_BYTES >> 20);
        return LB_ERR_IO;
    }
    if (len >= 3 && memcmp(text, "\xef\xbb\xbf", 3) == 0) {
        text += 3;
        len -= 3;
    }
    rc = lb__json_scan(L->m->ctx, text, len, file, &J.t, L->diag);
    if (rc != LB_OK) {
        return rc;
    }
    /* The root's pointer is the empty string. */
    if (!lb__jptr_init(&J.p, L->m->ctx)) {
        rc = nomem(&J);
        goto done;
    }
    root = cJSON_ParseWithLengthOpts(text, len, &end, 0);
    if (root == NULL) {
        /* The scan accepted the text, so this is cJSON running out of memory or disagreeing
         * about a detail; point at where it stopped. */
        lb_loc loc = {file, 0, 0, ""};
        if (end != NULL && end >= text && end <= text + len) {
            lb__text_linecol(text, (size_t)(end - text), &loc.line, &loc.col);
        }
        lb__diag_at(L->diag, LB_ERR_PARSE, &loc, NULL, "cJSON could not parse the text");
        rc = LB_ERR_PARSE;
        goto done;
    }
    rc = read_root(&J, root, sys, is_root);
done:
    cJSON_Delete(root);
    lb__json_table_free(&J.t);
    lb__jptr_free(&J.p);
    return rc;
}
