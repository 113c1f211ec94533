/*
 * lin.json: the linearizer's output and `limber lti`'s input (format in docs/lti.md).
 *
 * Reading walks the cJSON tree with a JSON pointer in step, so every error names the file, the
 * line:col (from the json_pos.c scan) and the pointer of the offending value. Unknown keys are
 * ignored so that later versions may add fields. Writing is done by hand rather than through
 * cJSON so that each matrix row sits on one line and every number is printed with the fewest
 * digits that read back to the same double (the round trip is exact).
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "engine/core/model.h"
#include "engine/io/io.h"
#include "limber/lti.h"

/* ---- reading ----------------------------------------------------------------------------- */

typedef struct lr {
    lb_context *ctx; /* the set's memory (NULL: the C library's) */
    const char *file;
    lb_diag *diag;
    lb_jtable t;
    lb_jptr p;
} lr;

static lb_status fail(lr *R, lb_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static lb_status fail(lr *R, lb_status st, const char *fmt, ...)
{
    char msg[768];
    const lb_jpos *pos = lb__json_find(&R->t, R->p.s);
    lb_loc loc;
    va_list ap;

    loc.file = R->file;
    loc.line = pos != NULL ? pos->vline : 0;
    loc.col = pos != NULL ? pos->vcol : 0;
    loc.pointer = R->p.s;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    lb__diag_at(R->diag, st, &loc, NULL, "%s", msg);
    return st;
}

static lb_status nomem(lr *R)
{
    return fail(R, LB_ERR_NOMEM, "out of memory");
}

/* Descend into a member or element; the caller restores the pointer with lb__jptr_pop. */
static lb_status push_key(lr *R, const char *key)
{
    return lb__jptr_push_key(&R->p, key) ? LB_OK : nomem(R);
}

static lb_status push_index(lr *R, int index)
{
    return lb__jptr_push_index(&R->p, index) ? LB_OK : nomem(R);
}

/* Member key of obj; when required and missing, an error at obj. */
static lb_status member(lr *R, const cJSON *obj, const char *key, int required, const cJSON **out)
{
    *out = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (*out == NULL && required) {
        return fail(R, LB_ERR_MODEL, "missing \"%s\"", key);
    }
    return LB_OK;
}

static lb_status read_string_member(lr *R, const cJSON *obj, const char *key, char **dst)
{
    const cJSON *v;
    size_t saved = R->p.len;
    char *copy;
    lb_status st = member(R, obj, key, 0, &v);
    if (st != LB_OK || v == NULL) {
        return st;
    }
    st = push_key(R, key);
    if (st == LB_OK && !cJSON_IsString(v)) {
        st = fail(R, LB_ERR_MODEL, "\"%s\" must be a string", key);
    }
    if (st == LB_OK) {
        copy = lb__strdup(R->ctx, v->valuestring);
        if (copy == NULL) {
            st = nomem(R);
        } else {
            lb__mem_free(R->ctx, *dst);
            *dst = copy;
        }
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

/* A list of names: returns the array and its length through v and *count (no copy yet). */
static lb_status names_size(lr *R, const cJSON *obj, const char *key, const cJSON **v, int *count)
{
    size_t saved = R->p.len;
    lb_status st = member(R, obj, key, 1, v);
    if (st != LB_OK) {
        return st;
    }
    st = push_key(R, key);
    if (st == LB_OK && !cJSON_IsArray(*v)) {
        st = fail(R, LB_ERR_MODEL, "\"%s\" must be an array of names", key);
    }
    if (st == LB_OK) {
        *count = cJSON_GetArraySize(*v);
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

static lb_status read_names(lr *R, const cJSON *arr, const char *key, lb_lti *md, lb_lti_kind kind,
                            int unique)
{
    size_t saved = R->p.len;
    const cJSON *e;
    int i = 0;
    lb_status st = push_key(R, key);

    cJSON_ArrayForEach(e, arr)
    {
        size_t inner = R->p.len;
        if (st != LB_OK) {
            break;
        }
        st = push_index(R, i);
        if (st == LB_OK && !cJSON_IsString(e)) {
            st = fail(R, LB_ERR_MODEL, "a name in \"%s\" must be a string", key);
        }
        if (st == LB_OK && unique) {
            char **names = kind == LB_LTI_INPUT ? md->inputs : md->outputs;
            for (int j = 0; j < i && st == LB_OK; j++) {
                if (strcmp(names[j], e->valuestring) == 0) {
                    st = fail(R, LB_ERR_MODEL, "\"%s\" names '%s' twice", key, e->valuestring);
                }
            }
        }
        if (st == LB_OK && lb_lti_model_set_name(md, kind, i, e->valuestring) != LB_OK) {
            st = nomem(R);
        }
        lb__jptr_pop(&R->p, inner);
        i++;
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

static lb_status read_number(lr *R, const cJSON *v, double *dst)
{
    if (!cJSON_IsNumber(v)) {
        return fail(R, LB_ERR_MODEL, "expected a number");
    }
    if (!isfinite(v->valuedouble)) {
        return fail(R, LB_ERR_MODEL, "number out of range");
    }
    *dst = v->valuedouble;
    return LB_OK;
}

/* A vector of len numbers. Optional vectors that are missing stay zero. */
static lb_status read_vector(lr *R, const cJSON *obj, const char *key, int len, double *dst,
                             const char *what)
{
    size_t saved = R->p.len;
    const cJSON *v, *e;
    int i = 0;
    lb_status st = member(R, obj, key, 0, &v);
    if (st != LB_OK || v == NULL) {
        return st;
    }
    st = push_key(R, key);
    if (st == LB_OK && !cJSON_IsArray(v)) {
        st = fail(R, LB_ERR_MODEL, "\"%s\" must be an array of numbers", key);
    }
    if (st == LB_OK && cJSON_GetArraySize(v) != len) {
        st = fail(R, LB_ERR_MODEL, "\"%s\" has %d entries, expected %d (the number of %s)", key,
                  cJSON_GetArraySize(v), len, what);
    }
    cJSON_ArrayForEach(e, v)
    {
        size_t inner = R->p.len;
        if (st != LB_OK) {
            break;
        }
        st = push_index(R, i);
        if (st == LB_OK) {
            st = read_number(R, e, &dst[i]);
        }
        lb__jptr_pop(&R->p, inner);
        i++;
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

static lb_status read_row(lr *R, const cJSON *row, const char *key, int r, int cols,
                          const char *what, double *dst)
{
    const cJSON *e;
    int j = 0;
    lb_status st = LB_OK;
    if (!cJSON_IsArray(row)) {
        return fail(R, LB_ERR_MODEL, "row %d of %s must be an array of numbers", r, key);
    }
    if (cJSON_GetArraySize(row) != cols) {
        return fail(R, LB_ERR_MODEL, "row %d of %s has %d entries, expected %d (the number of %s)",
                    r, key, cJSON_GetArraySize(row), cols, what);
    }
    cJSON_ArrayForEach(e, row)
    {
        size_t inner = R->p.len;
        st = push_index(R, j);
        if (st == LB_OK) {
            st = read_number(R, e, &dst[(size_t)r * cols + j]);
        }
        lb__jptr_pop(&R->p, inner);
        if (st != LB_OK) {
            break;
        }
        j++;
    }
    return st;
}

/* A rows x cols matrix as an array of rows. When either size is 0, [] is accepted (and so are
 * rows x [] when only cols is 0). */
static lb_status read_matrix(lr *R, const cJSON *obj, const char *key, int rows, int cols,
                             const char *rows_what, const char *cols_what, double *dst)
{
    size_t saved = R->p.len;
    const cJSON *v, *row;
    int got, r = 0;
    lb_status st = member(R, obj, key, 1, &v);
    if (st != LB_OK) {
        return st;
    }
    st = push_key(R, key);
    if (st == LB_OK && !cJSON_IsArray(v)) {
        st = fail(R, LB_ERR_MODEL, "%s must be an array of rows", key);
    }
    got = st == LB_OK ? cJSON_GetArraySize(v) : 0;
    if (st == LB_OK && got == 0 && (rows == 0 || cols == 0)) {
        lb__jptr_pop(&R->p, saved);
        return LB_OK;
    }
    if (st == LB_OK && got != rows) {
        st = fail(R, LB_ERR_MODEL, "%s has %d rows, expected %d (the number of %s)", key, got, rows,
                  rows_what);
    }
    cJSON_ArrayForEach(row, v)
    {
        size_t inner = R->p.len;
        if (st != LB_OK) {
            break;
        }
        st = push_index(R, r);
        if (st == LB_OK) {
            st = read_row(R, row, key, r, cols, cols_what, dst);
        }
        lb__jptr_pop(&R->p, inner);
        r++;
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

static lb_status read_methods(lr *R, const cJSON *obj, lb_lti *md)
{
    size_t saved = R->p.len;
    const cJSON *v, *e;
    lb_status st = member(R, obj, "methods", 0, &v);
    if (st != LB_OK || v == NULL) {
        return st;
    }
    st = push_key(R, "methods");
    if (st == LB_OK && !cJSON_IsObject(v)) {
        st = fail(R, LB_ERR_MODEL, "\"methods\" must be an object of block: method");
    }
    cJSON_ArrayForEach(e, v)
    {
        size_t inner = R->p.len;
        if (st != LB_OK) {
            break;
        }
        st = push_key(R, e->string);
        if (st == LB_OK && !cJSON_IsString(e)) {
            st = fail(R, LB_ERR_MODEL, "the method of '%s' must be a string", e->string);
        }
        if (st == LB_OK && lb_lti_model_add_method(md, e->string, e->valuestring) != LB_OK) {
            st = nomem(R);
        }
        lb__jptr_pop(&R->p, inner);
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

static lb_status read_model(lr *R, const cJSON *obj, lb_lti **out)
{
    const cJSON *states, *inputs, *outputs, *t;
    int n = 0, m = 0, p = 0;
    lb_lti *md = NULL;
    lb_status st;

    *out = NULL;
    if (!cJSON_IsObject(obj)) {
        return fail(R, LB_ERR_MODEL, "a model must be an object");
    }
    st = names_size(R, obj, "states", &states, &n);
    if (st == LB_OK) {
        st = names_size(R, obj, "inputs", &inputs, &m);
    }
    if (st == LB_OK) {
        st = names_size(R, obj, "outputs", &outputs, &p);
    }
    if (st != LB_OK) {
        return st;
    }
    md = lb_lti_model_create(R->ctx, n, m, p);
    if (md == NULL) {
        return nomem(R);
    }
    st = member(R, obj, "t", 0, &t);
    if (st == LB_OK && t != NULL) {
        size_t saved = R->p.len;
        st = push_key(R, "t");
        if (st == LB_OK) {
            st = read_number(R, t, &md->t);
        }
        lb__jptr_pop(&R->p, saved);
    }
    if (st == LB_OK) {
        st = read_names(R, states, "states", md, LB_LTI_STATE, 0);
    }
    if (st == LB_OK) {
        st = read_names(R, inputs, "inputs", md, LB_LTI_INPUT, 1);
    }
    if (st == LB_OK) {
        st = read_names(R, outputs, "outputs", md, LB_LTI_OUTPUT, 1);
    }
    if (st == LB_OK) {
        st = read_matrix(R, obj, "A", n, n, "states", "states", md->A);
    }
    if (st == LB_OK) {
        st = read_matrix(R, obj, "B", n, m, "states", "inputs", md->B);
    }
    if (st == LB_OK) {
        st = read_matrix(R, obj, "C", p, n, "outputs", "states", md->C);
    }
    if (st == LB_OK) {
        st = read_matrix(R, obj, "D", p, m, "outputs", "inputs", md->D);
    }
    if (st == LB_OK) {
        st = read_vector(R, obj, "x0", n, md->x0, "states");
    }
    if (st == LB_OK) {
        st = read_vector(R, obj, "u0", m, md->u0, "inputs");
    }
    if (st == LB_OK) {
        st = read_vector(R, obj, "y0", p, md->y0, "outputs");
    }
    if (st == LB_OK) {
        st = read_methods(R, obj, md);
    }
    if (st != LB_OK) {
        lb_lti_model_destroy(md);
        return st;
    }
    *out = md;
    return LB_OK;
}

static lb_status read_root(lr *R, const cJSON *root, lb_lti_set *set)
{
    const cJSON *models, *e;
    size_t saved;
    int i = 0;
    lb_status st;

    if (!cJSON_IsObject(root)) {
        return fail(R, LB_ERR_MODEL, "a lin.json file must hold an object");
    }
    st = read_string_member(R, root, "limber_version", &set->limber_version);
    if (st == LB_OK) {
        st = read_string_member(R, root, "model", &set->model);
    }
    if (st == LB_OK) {
        st = read_string_member(R, root, "model_hash", &set->model_hash);
    }
    if (st == LB_OK) {
        st = member(R, root, "models", 1, &models);
    }
    if (st != LB_OK) {
        return st;
    }
    saved = R->p.len;
    st = push_key(R, "models");
    if (st == LB_OK && (!cJSON_IsArray(models) || cJSON_GetArraySize(models) == 0)) {
        st = fail(R, LB_ERR_MODEL, "\"models\" must be a non-empty array of models");
    }
    cJSON_ArrayForEach(e, models)
    {
        size_t inner = R->p.len;
        lb_lti *md = NULL;
        if (st != LB_OK) {
            break;
        }
        st = push_index(R, i++);
        if (st == LB_OK) {
            st = read_model(R, e, &md);
        }
        if (st == LB_OK && lb_lti_set_append(set, md) != LB_OK) {
            st = nomem(R);
        }
        lb__jptr_pop(&R->p, inner);
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

lb_status lb_lti_load_string(lb_context *ctx, const char *text, size_t len, const char *name,
                             lb_lti_set **out, lb_diag *diag)
{
    lr R;
    cJSON *root = NULL;
    lb_lti_set *set = NULL;
    lb_status st;

    *out = NULL;
    memset(&R, 0, sizeof R);
    R.ctx = ctx;
    R.file = name != NULL ? name : "";
    R.diag = diag;
    if (len >= 3 && memcmp(text, "\xef\xbb\xbf", 3) == 0) {
        text += 3;
        len -= 3;
    }
    st = lb__json_scan(ctx, text, len, R.file, &R.t, diag);
    if (st != LB_OK) {
        return st;
    }
    lb__jptr_init(&R.p, ctx); /* R.p.s NULL when out of memory */
    set = lb_lti_set_create(ctx, NULL, NULL, "");
    root = cJSON_ParseWithLength(text, len);
    if (R.p.s == NULL || set == NULL) {
        st = nomem(&R);
    } else if (root == NULL) {
        st = fail(&R, LB_ERR_PARSE, "cJSON could not parse the text");
    } else {
        st = read_root(&R, root, set);
    }
    cJSON_Delete(root);
    lb__json_table_free(&R.t);
    lb__jptr_free(&R.p);
    if (st != LB_OK) {
        lb_lti_set_destroy(set);
        return st;
    }
    *out = set;
    return LB_OK;
}

static lb_status read_all(lb_context *ctx, const char *path, char **text, size_t *len,
                          lb_diag *diag)
{
    lb_loc loc = {path, 0, 0, NULL};
    size_t cap = 4096, n = 0;
    char *buf = NULL;
    FILE *f = fopen(path, "rb");

    if (f == NULL) {
        lb__diag_at(diag, LB_ERR_IO, &loc, NULL, "cannot open '%s': %s", path, strerror(errno));
        return LB_ERR_IO;
    }
    for (;;) {
        size_t got;
        if (buf == NULL || n + 1 >= cap) {
            char *grown = lb__mem_realloc(ctx, buf, buf == NULL ? cap : (cap *= 2));
            if (grown == NULL) {
                lb__diag_at(diag, LB_ERR_NOMEM, &loc, NULL, "out of memory");
                break;
            }
            buf = grown;
        }
        got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
        if (n > LB_IO_MAX_BYTES) {
            lb__diag_at(diag, LB_ERR_IO, &loc, NULL, "'%s' is larger than %zu MiB", path,
                        LB_IO_MAX_BYTES >> 20);
            break;
        }
        if (got == 0) {
            if (ferror(f)) {
                lb__diag_at(diag, LB_ERR_IO, &loc, NULL, "cannot read '%s'", path);
                break;
            }
            fclose(f);
            buf[n] = '\0';
            *text = buf;
            *len = n;
            return LB_OK;
        }
    }
    fclose(f);
    lb__mem_free(ctx, buf);
    return diag != NULL && diag->status != LB_OK ? diag->status : LB_ERR_IO;
}

lb_status lb_lti_load(lb_context *ctx, const char *path, lb_lti_set **out, lb_diag *diag)
{
    char *text = NULL;
    size_t len = 0;
    lb_status st;

    *out = NULL;
    st = read_all(ctx, path, &text, &len, diag);
    if (st != LB_OK) {
        return st;
    }
    st = lb_lti_load_string(ctx, text, len, path, out, diag);
    lb__mem_free(ctx, text);
    return st;
}

/* ---- writing ----------------------------------------------------------------------------- */

static void put_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *c = (const unsigned char *)s; *c != '\0'; c++) {
        if (*c == '"' || *c == '\\') {
            fputc('\\', f);
            fputc(*c, f);
        } else if (*c < 0x20) {
            fprintf(f, "\\u%04x", *c);
        } else {
            fputc(*c, f);
        }
    }
    fputc('"', f);
}

/* The shortest %g rendering that reads back to exactly v. */
static void put_number(FILE *f, double v)
{
    char buf[40];
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, sizeof buf, "%.*g", prec, v);
        if (strtod(buf, NULL) == v) {
            break;
        }
    }
    fputs(buf, f);
}

static void put_names(FILE *f, const char *key, char **names, int count)
{
    fprintf(f, "      \"%s\": [", key);
    for (int i = 0; i < count; i++) {
        fputs(i > 0 ? ", " : "", f);
        put_string(f, names[i]);
    }
    fputs("],\n", f);
}

static void put_row(FILE *f, const double *v, int count)
{
    fputc('[', f);
    for (int j = 0; j < count; j++) {
        fputs(j > 0 ? ", " : "", f);
        put_number(f, v[j]);
    }
    fputc(']', f);
}

static void put_matrix(FILE *f, const char *key, const double *a, int rows, int cols)
{
    fprintf(f, "      \"%s\": [", key);
    if (rows == 0 || cols == 0) {
        fputs("],\n", f);
        return;
    }
    for (int i = 0; i < rows; i++) {
        fputs(i > 0 ? ",\n        " : "\n        ", f);
        put_row(f, a + (size_t)i * cols, cols);
    }
    fputs("\n      ],\n", f);
}

static void put_model(FILE *f, const lb_lti *md)
{
    fputs("    {\n      \"t\": ", f);
    put_number(f, md->t);
    fputs(",\n", f);
    put_names(f, "states", md->states, md->n);
    put_names(f, "inputs", md->inputs, md->m);
    put_names(f, "outputs", md->outputs, md->p);
    put_matrix(f, "A", md->A, md->n, md->n);
    put_matrix(f, "B", md->B, md->n, md->m);
    put_matrix(f, "C", md->C, md->p, md->n);
    put_matrix(f, "D", md->D, md->p, md->m);
    fputs("      \"x0\": ", f);
    put_row(f, md->x0, md->n);
    fputs(",\n      \"u0\": ", f);
    put_row(f, md->u0, md->m);
    fputs(",\n      \"y0\": ", f);
    put_row(f, md->y0, md->p);
    fputs(",\n      \"methods\": {", f);
    for (int i = 0; i < md->n_methods; i++) {
        fputs(i > 0 ? ", " : "", f);
        put_string(f, md->method_blocks[i]);
        fputs(": ", f);
        put_string(f, md->method_names[i]);
    }
    fputs("}\n    }", f);
}

static lb_status check_set(const lb_lti_set *set, lb_diag *diag)
{
    if (set == NULL || set->n == 0) {
        lb__diag_at(diag, LB_ERR_USAGE, NULL, NULL, "no models to write");
        return LB_ERR_USAGE;
    }
    for (int i = 0; i < set->n; i++) {
        lb_diag d;
        lb_diag_clear(&d);
        if (lb_lti_model_check(set->models[i], &d) != LB_OK) {
            lb__diag_at(diag, LB_ERR_MODEL, NULL, NULL, "model %d: %s", i, d.message);
            return LB_ERR_MODEL;
        }
    }
    return LB_OK;
}

static void put_set(FILE *f, const lb_lti_set *set)
{
    fputs("{\n  \"limber_version\": ", f);
    put_string(f, set->limber_version != NULL ? set->limber_version : "");
    fputs(",\n  \"model\": ", f);
    put_string(f, set->model != NULL ? set->model : "");
    fputs(",\n  \"model_hash\": ", f);
    put_string(f, set->model_hash != NULL ? set->model_hash : "");
    fputs(",\n  \"models\": [\n", f);
    for (int i = 0; i < set->n; i++) {
        put_model(f, set->models[i]);
        fputs(i + 1 < set->n ? ",\n" : "\n", f);
    }
    fputs("  ]\n}\n", f);
}

lb_status lb_lti_save(const lb_lti_set *set, const char *path, lb_diag *diag)
{
    lb_loc loc = {path, 0, 0, NULL};
    lb_status st = check_set(set, diag);
    FILE *f;
    int bad;

    if (st != LB_OK) {
        return st;
    }
    f = fopen(path, "wb");
    if (f == NULL) {
        lb__diag_at(diag, LB_ERR_IO, &loc, NULL, "cannot write '%s': %s", path, strerror(errno));
        return LB_ERR_IO;
    }
    put_set(f, set);
    bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        lb__diag_at(diag, LB_ERR_IO, &loc, NULL, "cannot write '%s'", path);
        return LB_ERR_IO;
    }
    return LB_OK;
}

lb_status lb_lti_write_string(const lb_lti_set *set, char **out, lb_diag *diag)
{
    char *buf = NULL;
    size_t size = 0;
    FILE *f;
    lb_status st = check_set(set, diag);

    *out = NULL;
    if (st != LB_OK) {
        return st;
    }
    f = open_memstream(&buf, &size);
    if (f == NULL) {
        lb__diag_at(diag, LB_ERR_NOMEM, NULL, NULL, "out of memory");
        return LB_ERR_NOMEM;
    }
    put_set(f, set);
    if (fclose(f) != 0 || buf == NULL) {
        free(buf); /* the stream's, from the C library */
        lb__diag_at(diag, LB_ERR_NOMEM, NULL, NULL, "out of memory");
        return LB_ERR_NOMEM;
    }
    /* The caller frees with lb_free(set->ctx, p): a copy in the set's memory. */
    *out = lb__model_string(set->ctx, buf, size);
    if (*out == NULL) {
        lb__diag_at(diag, LB_ERR_NOMEM, NULL, NULL, "out of memory");
        return LB_ERR_NOMEM;
    }
    return LB_OK;
}
