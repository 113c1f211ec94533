/*
 * The diagram tree: allocation helpers shared by the readers, freeing, the edits the CLI makes
 * (--set, settings, extra logs) and the canonical dump used to compare two models.
 */
#include <ctype.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/engine.h"
#include "engine/core/model.h"
#include "engine/core/suggest.h"

/* ---- allocation helpers ------------------------------------------------------------------ */

/* The tree lives in its context's memory; a NULL context (a model or lin.json set made without
 * one) means the C library's, through the engine's one wrapper of it (context.c). */
static const lb_allocator *mem_of(lb_context *ctx)
{
    return ctx != NULL ? &ctx->alloc : lb__std_allocator();
}

void *lb__mem_alloc(lb_context *ctx, size_t size)
{
    return lb__alloc_with(mem_of(ctx), size);
}

void *lb__mem_realloc(lb_context *ctx, void *p, size_t size)
{
    const lb_allocator *a = mem_of(ctx);
    return a->realloc(a->user, p, size ? size : 1);
}

void *lb__mem_calloc(lb_context *ctx, size_t count, size_t size)
{
    if (size != 0 && count > SIZE_MAX / size) {
        return NULL;
    }
    return lb__mem_alloc(ctx, count * size);
}

void lb__mem_free(lb_context *ctx, void *p)
{
    lb__free_with(mem_of(ctx), p);
}

char *lb__strdup(lb_context *ctx, const char *s)
{
    return s != NULL ? lb__strndup(ctx, s, strlen(s)) : NULL;
}

char *lb__strndup(lb_context *ctx, const char *s, size_t n)
{
    char *r;
    if (s == NULL || n == SIZE_MAX) {
        return NULL;
    }
    r = lb__mem_realloc(ctx, NULL, n + 1);
    if (r != NULL) {
        memcpy(r, s, n);
        r[n] = '\0';
    }
    return r;
}

void *lb__array_push(lb_context *ctx, void *arrayp, int *count, size_t elem_size)
{
    void **slot = arrayp;
    size_t n = (size_t)*count;
    char *grown;

    if (*count < 0 || *count == INT32_MAX || elem_size == 0) {
        return NULL;
    }
    /* Grow at powers of two; count itself tells the capacity, so no extra field is needed. */
    if ((n & (n - 1)) == 0) {
        size_t cap = n == 0 ? 1 : 2 * n;
        if (cap > SIZE_MAX / elem_size) {
            return NULL;
        }
        grown = lb__mem_realloc(ctx, *slot, cap * elem_size);
        if (grown == NULL) {
            return NULL;
        }
        *slot = grown;
    }
    grown = (char *)*slot + n * elem_size;
    memset(grown, 0, elem_size);
    (*count)++;
    return grown;
}

void lb__msys_init(lb_msys *s, lb_context *ctx)
{
    memset(s, 0, sizeof *s);
    lb__names_init(&s->block_names, ctx);
    lb__names_init(&s->def_names, ctx);
    lb__names_init(&s->port_names, ctx);
}

lb_msys *lb__msys_new(lb_context *ctx)
{
    lb_msys *s = lb__mem_alloc(ctx, sizeof *s);
    if (s != NULL) {
        lb__msys_init(s, ctx);
    }
    return s;
}

const char *lb__model_add_file(lb_model *m, const char *path)
{
    char **slot;
    int i;

    if (m == NULL || path == NULL) {
        return NULL;
    }
    for (i = 0; i < m->n_files; i++) {
        if (strcmp(m->files[i], path) == 0) {
            return m->files[i];
        }
    }
    slot = lb__array_push(m->ctx, &m->files, &m->n_files, sizeof *m->files);
    if (slot == NULL) {
        return NULL;
    }
    *slot = lb__strdup(m->ctx, path);
    if (*slot == NULL) {
        m->n_files--;
        return NULL;
    }
    return *slot;
}

/* ---- freeing ----------------------------------------------------------------------------- */

void lb__loc_free(lb_context *ctx, lb_loc *loc)
{
    if (loc != NULL) {
        lb__mem_free(ctx, loc->pointer);
        memset(loc, 0, sizeof *loc);
    }
}

static void mparams_free(lb_context *ctx, lb_mparam *p, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        lb__mem_free(ctx, p[i].name);
        lb__mem_free(ctx, p[i].value);
        lb__loc_free(ctx, &p[i].loc);
    }
    lb__mem_free(ctx, p);
}

static void mports_free(lb_context *ctx, lb_mport *p, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        lb__mem_free(ctx, p[i].name);
        lb__loc_free(ctx, &p[i].loc);
    }
    lb__mem_free(ctx, p);
}

static void mconns_free(lb_context *ctx, lb_mconn *c, int n)
{
    int i, j;
    for (i = 0; i < n; i++) {
        lb__mem_free(ctx, c[i].from);
        for (j = 0; j < c[i].n_to; j++) {
            lb__mem_free(ctx, c[i].to[j]);
        }
        lb__mem_free(ctx, c[i].to);
        lb__loc_free(ctx, &c[i].loc);
    }
    lb__mem_free(ctx, c);
}

static void mblock_free(lb_context *ctx, lb_mblock *b)
{
    lb__mem_free(ctx, b->name);
    lb__mem_free(ctx, b->type);
    mparams_free(ctx, b->params, b->n_params);
    lb__loc_free(ctx, &b->loc);
    if (b->sys != NULL) {
        lb__msys_free(ctx, b->sys);
        lb__mem_free(ctx, b->sys);
    }
    lb__mem_free(ctx, b->src);
}

void lb__msys_free(lb_context *ctx, lb_msys *s)
{
    int i;
    if (s == NULL) {
        return;
    }
    mparams_free(ctx, s->defs, s->n_defs);
    mports_free(ctx, s->inports, s->n_inports);
    mports_free(ctx, s->outports, s->n_outports);
    for (i = 0; i < s->n_blocks; i++) {
        mblock_free(ctx, &s->blocks[i]);
    }
    lb__mem_free(ctx, s->blocks);
    mconns_free(ctx, s->conns, s->n_conns);
    lb__names_free(&s->block_names);
    lb__names_free(&s->def_names);
    lb__names_free(&s->port_names);
    memset(s, 0, sizeof *s);
}

void lb__model_free(lb_model *m)
{
    lb_context *ctx;
    int i;
    if (m == NULL) {
        return;
    }
    ctx = m->ctx;
    lb__mem_free(ctx, m->name);
    lb__loc_free(ctx, &m->loc);
    lb__msys_free(ctx, &m->root);
    mparams_free(ctx, m->settings, m->n_settings);
    lb__loc_free(ctx, &m->settings_loc);
    for (i = 0; i < m->n_logs; i++) {
        lb__mem_free(ctx, m->logs[i].signal);
        lb__mem_free(ctx, m->logs[i].name);
        lb__mem_free(ctx, m->logs[i].unit);
        lb__loc_free(ctx, &m->logs[i].loc);
    }
    lb__mem_free(ctx, m->logs);
    for (i = 0; i < m->n_uses; i++) {
        lb__mem_free(ctx, m->uses[i].library);
        lb__loc_free(ctx, &m->uses[i].loc);
    }
    lb__mem_free(ctx, m->uses);
    for (i = 0; i < m->n_files; i++) {
        lb__mem_free(ctx, m->files[i]);
    }
    lb__mem_free(ctx, m->files);
    lb__mem_free(ctx, m);
}

void lb_model_destroy(lb_model *m)
{
    lb__model_free(m);
}

lb_status lb__model_add_use(lb_model *m, const char *library, const lb_loc *loc, int included)
{
    lb_context *ctx = m->ctx;
    lb_muse *slot = lb__array_push(ctx, &m->uses, &m->n_uses, sizeof *m->uses);
    if (slot == NULL) {
        return LB_ERR_NOMEM;
    }
    slot->library = lb__strdup(ctx, library);
    if (slot->library == NULL) {
        m->n_uses--;
        return LB_ERR_NOMEM;
    }
    if (loc != NULL) {
        slot->loc = *loc;
    }
    slot->included = included;
    return LB_OK;
}

/* ---- look-ups ---------------------------------------------------------------------------- */

int lb__mparam_find(const lb_mparam *p, int n, const char *name)
{
    int i;
    for (i = 0; i < n; i++) {
        if (strcmp(p[i].name, name) == 0) {
            return i;
        }
    }
    return -1;
}

int lb__mblock_find(lb_msys *s, const char *name)
{
    for (; s->n_indexed < s->n_blocks; s->n_indexed++) {
        const char *n = s->blocks[s->n_indexed].name;
        if (n && lb__names_add(&s->block_names, n, strlen(n), s->n_indexed) == -2) {
            /* No memory for the index: answer by a scan. */
            for (int i = 0; i < s->n_blocks; i++) {
                if (s->blocks[i].name && strcmp(s->blocks[i].name, name) == 0) {
                    return i;
                }
            }
            return -1;
        }
    }
    return lb__names_find(&s->block_names, name);
}

int lb__mdef_find(lb_msys *s, const char *name)
{
    for (; s->n_defs_indexed < s->n_defs; s->n_defs_indexed++) {
        const char *n = s->defs[s->n_defs_indexed].name;
        if (n && lb__names_add(&s->def_names, n, strlen(n), s->n_defs_indexed) == -2) {
            return lb__mparam_find(s->defs, s->n_defs, name); /* no memory: scan */
        }
    }
    return lb__names_find(&s->def_names, name);
}

int lb__mport_taken(lb_msys *s, const char *name)
{
    int failed = 0;
    /* Inports are indexed as k, outports as n_inports + k: only presence matters. */
    for (; s->n_in_indexed < s->n_inports && !failed; s->n_in_indexed++) {
        const char *n = s->inports[s->n_in_indexed].name;
        failed = n && lb__names_add(&s->port_names, n, strlen(n), s->n_in_indexed) == -2;
    }
    for (; s->n_out_indexed < s->n_outports && !failed; s->n_out_indexed++) {
        const char *n = s->outports[s->n_out_indexed].name;
        failed = n && lb__names_add(&s->port_names, n, strlen(n), s->n_out_indexed) == -2;
    }
    if (failed) {
        for (int i = 0; i < s->n_inports; i++) {
            if (strcmp(s->inports[i].name, name) == 0) {
                return 1;
            }
        }
        for (int i = 0; i < s->n_outports; i++) {
            if (strcmp(s->outports[i].name, name) == 0) {
                return 1;
            }
        }
        return 0;
    }
    return lb__names_find(&s->port_names, name) >= 0;
}

static const char *const setting_names[] = {
    "stop_time",      "start_time",  "solver",          "step",      "rtol",      "atol",
    "max_step",       "output_step", "algebraic_loops", "loop_rtol", "loop_atol", "loop_max_iter",
    "zero_crossings", "seed",        "max_abs",
};

const char *lb__setting_names(void)
{
    return "stop_time, start_time, solver, step, rtol, atol, max_step, output_step, "
           "algebraic_loops, loop_rtol, loop_atol, loop_max_iter, zero_crossings, seed, max_abs";
}

const char *lb__setting_suggest(char *buf, size_t size, const char *name)
{
    /* "stop" is short for stop_time, though "step" is closer by spelling: a name that is the
     * first word of exactly one setting suggests that one. */
    const int n = (int)(sizeof setting_names / sizeof setting_names[0]);
    size_t len = strlen(name);
    const char *word = NULL;
    int words = 0;
    for (int i = 0; i < n; i++) {
        if (len > 0 && strncmp(setting_names[i], name, len) == 0 && setting_names[i][len] == '_') {
            word = setting_names[i];
            words++;
        }
    }
    if (words == 1) {
        snprintf(buf, size, "; did you mean '%s'?", word);
        return buf;
    }
    return lb__suggest_text(buf, size, name, setting_names, n);
}

int lb__setting_known(const char *name)
{
    size_t i;
    for (i = 0; i < sizeof setting_names / sizeof setting_names[0]; i++) {
        if (strcmp(setting_names[i], name) == 0) {
            return 1;
        }
    }
    return 0;
}

/* ---- numbers ----------------------------------------------------------------------------- */

void lb__number_format(double v, char *buf, size_t size)
{
    static const char *const fmts[] = {"%.15g", "%.16g", "%.17g"};
    int i;
    for (i = 0; i < 3; i++) {
        snprintf(buf, size, fmts[i], v);
        if (strtod(buf, NULL) == v) {
            return;
        }
    }
}

/* [+-]? (digits [. digits?] | . digits) ([eE] [+-]? digits)? */
static int is_plain_number(const char *s)
{
    int digits = 0;
    if (*s == '+' || *s == '-') {
        s++;
    }
    while (isdigit((unsigned char)*s)) {
        s++, digits++;
    }
    if (*s == '.') {
        s++;
        while (isdigit((unsigned char)*s)) {
            s++, digits++;
        }
    }
    if (digits == 0) {
        return 0;
    }
    if (*s == 'e' || *s == 'E') {
        s++;
        if (*s == '+' || *s == '-') {
            s++;
        }
        if (!isdigit((unsigned char)*s)) {
            return 0;
        }
        while (isdigit((unsigned char)*s)) {
            s++;
        }
    }
    return *s == '\0';
}

int lb__number_canon(const char *text, char *buf, size_t size)
{
    double v;
    if (text == NULL || !is_plain_number(text)) {
        return 0;
    }
    v = strtod(text, NULL);
    if (!isfinite(v)) {
        return 0;
    }
    lb__number_format(v, buf, size);
    return 1;
}

/* ---- edits ------------------------------------------------------------------------------- */

static int is_identifier(const char *s)
{
    if (!isalpha((unsigned char)*s) && *s != '_') {
        return 0;
    }
    for (s++; *s != '\0'; s++) {
        if (!isalnum((unsigned char)*s) && *s != '_') {
            return 0;
        }
    }
    return 1;
}

/* Replace the value of p[name], or append name = value; the location of a replaced entry is
 * cleared because the value no longer comes from the file. */
static lb_status mparam_set(lb_context *ctx, lb_mparam **p, int *n, const char *name,
                            const char *value)
{
    char *v = lb__strdup(ctx, value);
    lb_mparam *slot;
    int i;

    if (v == NULL) {
        return LB_ERR_NOMEM;
    }
    i = lb__mparam_find(*p, *n, name);
    if (i >= 0) {
        lb__mem_free(ctx, (*p)[i].value);
        (*p)[i].value = v;
        lb__loc_free(ctx, &(*p)[i].loc);
        return LB_OK;
    }
    slot = lb__array_push(ctx, p, n, sizeof **p);
    if (slot == NULL) {
        lb__mem_free(ctx, v);
        return LB_ERR_NOMEM;
    }
    slot->name = lb__strdup(ctx, name);
    slot->value = v;
    if (slot->name == NULL) {
        lb__mem_free(ctx, v);
        (*n)--;
        return LB_ERR_NOMEM;
    }
    return LB_OK;
}

lb_status lb_model_set_param(lb_model *m, const char *name, const char *expr, lb_diag *diag)
{
    lb_status rc;

    lb_diag_clear(diag);
    if (m == NULL || name == NULL || expr == NULL) {
        lb__diag_at(diag, LB_ERR_USAGE, NULL, NULL, "lb_model_set_param: NULL argument");
        return LB_ERR_USAGE;
    }
    if (!is_identifier(name)) {
        lb__diag_at(diag, LB_ERR_USAGE, NULL, NULL, "invalid parameter name '%s'", name);
        return LB_ERR_USAGE;
    }
    rc = mparam_set(m->ctx, &m->root.defs, &m->root.n_defs, name, expr);
    if (rc != LB_OK) {
        lb__diag_at(diag, rc, NULL, NULL, "out of memory");
    }
    return rc;
}

lb_status lb_model_override_param(lb_model *m, const char *name, const char *expr, lb_diag *diag)
{
    lb_diag_clear(diag);
    if (m && name && expr && lb__mparam_find(m->root.defs, m->root.n_defs, name) < 0) {
        const char **names = lb__mem_alloc(m->ctx, (size_t)(m->root.n_defs + 1) * sizeof *names);
        char hint[128] = "";
        if (names) {
            for (int i = 0; i < m->root.n_defs; i++) {
                names[i] = m->root.defs[i].name;
            }
            lb__suggest_text(hint, sizeof hint, name, names, m->root.n_defs);
            lb__mem_free(m->ctx, names);
        }
        lb__diag_at(diag, LB_ERR_USAGE, NULL, NULL,
                    "the diagram defines no top-level parameter '%s'%s", name, hint);
        return LB_ERR_USAGE;
    }
    return lb_model_set_param(m, name, expr, diag);
}

lb_status lb_model_set_setting(lb_model *m, const char *name, const char *value, lb_diag *diag)
{
    lb_status rc;

    lb_diag_clear(diag);
    if (m == NULL || name == NULL || value == NULL) {
        lb__diag_at(diag, LB_ERR_USAGE, NULL, NULL, "lb_model_set_setting: NULL argument");
        return LB_ERR_USAGE;
    }
    if (!lb__setting_known(name)) {
        char hint[128];
        lb__diag_at(diag, LB_ERR_USAGE, NULL, NULL, "unknown simulation setting '%s' (known: %s)%s",
                    name, lb__setting_names(), lb__setting_suggest(hint, sizeof hint, name));
        return LB_ERR_USAGE;
    }
    rc = mparam_set(m->ctx, &m->settings, &m->n_settings, name, value);
    if (rc != LB_OK) {
        lb__diag_at(diag, rc, NULL, NULL, "out of memory");
    }
    return rc;
}

lb_status lb_model_add_log(lb_model *m, const char *signal, const char *name, lb_diag *diag)
{
    lb_context *ctx;
    lb_mlog *slot;

    lb_diag_clear(diag);
    if (m == NULL || signal == NULL || signal[0] == '\0') {
        lb__diag_at(diag, LB_ERR_USAGE, NULL, NULL, "lb_model_add_log: no signal given");
        return LB_ERR_USAGE;
    }
    ctx = m->ctx;
    slot = lb__array_push(ctx, &m->logs, &m->n_logs, sizeof *m->logs);
    if (slot == NULL) {
        lb__diag_at(diag, LB_ERR_NOMEM, NULL, NULL, "out of memory");
        return LB_ERR_NOMEM;
    }
    slot->signal = lb__strdup(ctx, signal);
    slot->name = name != NULL ? lb__strdup(ctx, name) : NULL;
    if (slot->signal == NULL || (name != NULL && slot->name == NULL)) {
        lb__mem_free(ctx, slot->signal);
        lb__mem_free(ctx, slot->name);
        m->n_logs--;
        lb__diag_at(diag, LB_ERR_NOMEM, NULL, NULL, "out of memory");
        return LB_ERR_NOMEM;
    }
    return LB_OK;
}

/* ---- canonical dump ---------------------------------------------------------------------- */

static void dump_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; s != NULL && *s != '\0'; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') {
            fprintf(f, "\\%c", c);
        } else if (c < 0x20) {
            fprintf(f, "\\x%02x", c);
        } else {
            fputc(c, f);
        }
    }
    fputc('"', f);
}

static void dump_value(FILE *f, const char *v)
{
    char num[40];
    if (lb__number_canon(v, num, sizeof num)) {
        fputs(num, f);
    } else {
        dump_str(f, v);
    }
}

static void dump_params(FILE *f, int indent, const char *what, const lb_mparam *p, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        fprintf(f, "%*s%s ", indent, "", what);
        dump_str(f, p[i].name);
        fputs(" = ", f);
        dump_value(f, p[i].value);
        fputc('\n', f);
    }
}

static void dump_sys(FILE *f, int indent, const lb_msys *s)
{
    int i, j;
    dump_params(f, indent, "def", s->defs, s->n_defs);
    for (i = 0; i < s->n_inports; i++) {
        fprintf(f, "%*sinport ", indent, "");
        dump_str(f, s->inports[i].name);
        fputc('\n', f);
    }
    for (i = 0; i < s->n_outports; i++) {
        fprintf(f, "%*soutport ", indent, "");
        dump_str(f, s->outports[i].name);
        fputc('\n', f);
    }
    for (i = 0; i < s->n_blocks; i++) {
        const lb_mblock *b = &s->blocks[i];
        fprintf(f, "%*sblock ", indent, "");
        dump_str(f, b->name);
        fputs(" type ", f);
        dump_str(f, b->type);
        if (b->src != NULL) {
            fputs(" src ", f);
            dump_str(f, b->src);
        }
        fputc('\n', f);
        dump_params(f, indent + 2, b->sys != NULL ? "override" : "param", b->params, b->n_params);
        if (b->sys != NULL) {
            dump_sys(f, indent + 2, b->sys);
        }
    }
    for (i = 0; i < s->n_conns; i++) {
        fprintf(f, "%*sconnect ", indent, "");
        dump_str(f, s->conns[i].from);
        fputs(" ->", f);
        for (j = 0; j < s->conns[i].n_to; j++) {
            fputc(' ', f);
            dump_str(f, s->conns[i].to[j]);
        }
        fputc('\n', f);
    }
}

char *lb_model_dump(const lb_model *m)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f;
    int i;

    if (m == NULL) {
        return NULL;
    }
    f = open_memstream(&text, &len);
    if (f == NULL) {
        return NULL;
    }
    fprintf(f, "diagram schema %d name ", m->schema);
    dump_str(f, m->name);
    fputc('\n', f);
    for (i = 0; i < m->n_uses; i++) {
        if (!m->uses[i].included) {
            fputs("use ", f);
            dump_str(f, m->uses[i].library);
            fputc('\n', f);
        }
    }
    dump_params(f, 0, "setting", m->settings, m->n_settings);
    dump_sys(f, 0, &m->root);
    for (i = 0; i < m->n_logs; i++) {
        fputs("log ", f);
        dump_str(f, m->logs[i].signal);
        if (m->logs[i].name != NULL) {
            fputs(" name ", f);
            dump_str(f, m->logs[i].name);
        }
        fputc('\n', f);
    }
    if (ferror(f)) {
        fclose(f);
        free(text); /* the stdio memory stream's, from the C library */
        return NULL;
    }
    if (fclose(f) != 0) {
        free(text); /* the stream's */
        return NULL;
    }
    return lb__model_string(m->ctx, text, len);
}

int lb_model_has_param(const lb_model *m, const char *name)
{
    return lb__mparam_find(m->root.defs, m->root.n_defs, name) >= 0;
}

void lb_model_clear_logs(lb_model *m)
{
    lb_context *ctx = m->ctx;
    for (int i = 0; i < m->n_logs; i++) {
        lb__mem_free(ctx, m->logs[i].signal);
        lb__mem_free(ctx, m->logs[i].name);
        lb__mem_free(ctx, m->logs[i].unit);
        lb__loc_free(ctx, &m->logs[i].loc);
    }
    lb__mem_free(ctx, m->logs);
    m->logs = NULL;
    m->n_logs = 0;
}
