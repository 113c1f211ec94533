/*
 * The lb_lti model and the lb_lti_set batch: creation, copies, names, consistency checks.
 *
 * Every array of a model is allocated at create time with its final size, so code that fills a
 * model (the linearizer, the lin.json reader) only writes into it and never reallocates.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/model.h"
#include "engine/lti/lti_internal.h"

lb_status lb__lti_fail(lb_diag *diag, lb_status st, const char *fmt, ...)
{
    char msg[900];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    lb__diag_at(diag, st, NULL, NULL, "%s", msg);
    return st;
}

lb_status lb__lti_check_pair(const lb_lti *model, int in, int out, lb_diag *diag)
{
    if (model == NULL) {
        return lb__lti_fail(diag, LB_ERR_USAGE, "no model");
    }
    if (in < 0 || in >= model->m) {
        return lb__lti_fail(diag, LB_ERR_USAGE, "input index %d out of range (the model has %d)",
                            in, model->m);
    }
    if (out < 0 || out >= model->p) {
        return lb__lti_fail(diag, LB_ERR_USAGE, "output index %d out of range (the model has %d)",
                            out, model->p);
    }
    return LB_OK;
}

/* calloc that returns a valid "empty" NULL for zero elements and tells it apart from failure. */
static int alloc_zero(lb_context *ctx, void **p, size_t count, size_t size)
{
    *p = NULL;
    if (count == 0) {
        return 1;
    }
    *p = lb__mem_calloc(ctx, count, size);
    return *p != NULL;
}

static int alloc_names(lb_context *ctx, char ***names, int count)
{
    if (!alloc_zero(ctx, (void **)names, (size_t)count, sizeof **names)) {
        return 0;
    }
    for (int i = 0; i < count; i++) {
        (*names)[i] = lb__strdup(ctx, "");
        if ((*names)[i] == NULL) {
            return 0;
        }
    }
    return 1;
}

static void free_names(lb_context *ctx, char **names, int count)
{
    if (names == NULL) {
        return;
    }
    for (int i = 0; i < count; i++) {
        lb__mem_free(ctx, names[i]);
    }
    lb__mem_free(ctx, names);
}

lb_lti *lb_lti_model_create(lb_context *ctx, int n, int m, int p)
{
    lb_lti *md;
    size_t un = (size_t)n, um = (size_t)m, up = (size_t)p;
    int ok;

    if (n < 0 || m < 0 || p < 0) {
        return NULL;
    }
    md = lb__mem_calloc(ctx, 1, sizeof *md);
    if (md == NULL) {
        return NULL;
    }
    md->ctx = ctx;
    md->n = n;
    md->m = m;
    md->p = p;
    ok = alloc_zero(ctx, (void **)&md->A, un * un, sizeof(double)) &&
         alloc_zero(ctx, (void **)&md->B, un * um, sizeof(double)) &&
         alloc_zero(ctx, (void **)&md->C, up * un, sizeof(double)) &&
         alloc_zero(ctx, (void **)&md->D, up * um, sizeof(double)) &&
         alloc_zero(ctx, (void **)&md->x0, un, sizeof(double)) &&
         alloc_zero(ctx, (void **)&md->u0, um, sizeof(double)) &&
         alloc_zero(ctx, (void **)&md->y0, up, sizeof(double)) &&
         alloc_names(ctx, &md->states, n) && alloc_names(ctx, &md->inputs, m) &&
         alloc_names(ctx, &md->outputs, p);
    if (!ok) {
        lb_lti_model_destroy(md);
        return NULL;
    }
    return md;
}

void lb_lti_model_destroy(lb_lti *model)
{
    lb_context *ctx;
    if (model == NULL) {
        return;
    }
    ctx = model->ctx;
    lb__mem_free(ctx, model->A);
    lb__mem_free(ctx, model->B);
    lb__mem_free(ctx, model->C);
    lb__mem_free(ctx, model->D);
    lb__mem_free(ctx, model->x0);
    lb__mem_free(ctx, model->u0);
    lb__mem_free(ctx, model->y0);
    free_names(ctx, model->states, model->n);
    free_names(ctx, model->inputs, model->m);
    free_names(ctx, model->outputs, model->p);
    free_names(ctx, model->method_blocks, model->n_methods);
    free_names(ctx, model->method_names, model->n_methods);
    lb__mem_free(ctx, model);
}

static void copy_doubles(double *dst, const double *src, size_t count)
{
    if (count > 0) {
        memcpy(dst, src, count * sizeof *dst);
    }
}

lb_lti *lb_lti_model_copy(const lb_lti *model)
{
    lb_lti *c;
    size_t n, m, p;
    lb_status st = LB_OK;

    if (model == NULL) {
        return NULL;
    }
    c = lb_lti_model_create(model->ctx, model->n, model->m, model->p);
    if (c == NULL) {
        return NULL;
    }
    n = (size_t)model->n;
    m = (size_t)model->m;
    p = (size_t)model->p;
    c->t = model->t;
    copy_doubles(c->A, model->A, n * n);
    copy_doubles(c->B, model->B, n * m);
    copy_doubles(c->C, model->C, p * n);
    copy_doubles(c->D, model->D, p * m);
    copy_doubles(c->x0, model->x0, n);
    copy_doubles(c->u0, model->u0, m);
    copy_doubles(c->y0, model->y0, p);
    for (int i = 0; i < model->n && st == LB_OK; i++) {
        st = lb_lti_model_set_name(c, LB_LTI_STATE, i, model->states[i]);
    }
    for (int i = 0; i < model->m && st == LB_OK; i++) {
        st = lb_lti_model_set_name(c, LB_LTI_INPUT, i, model->inputs[i]);
    }
    for (int i = 0; i < model->p && st == LB_OK; i++) {
        st = lb_lti_model_set_name(c, LB_LTI_OUTPUT, i, model->outputs[i]);
    }
    for (int i = 0; i < model->n_methods && st == LB_OK; i++) {
        st = lb_lti_model_add_method(c, model->method_blocks[i], model->method_names[i]);
    }
    if (st != LB_OK) {
        lb_lti_model_destroy(c);
        return NULL;
    }
    return c;
}

lb_status lb_lti_model_set_name(lb_lti *model, lb_lti_kind kind, int index, const char *name)
{
    char **names;
    int count;
    char *copy;

    if (model == NULL) {
        return LB_ERR_USAGE;
    }
    names = kind == LB_LTI_STATE   ? model->states
            : kind == LB_LTI_INPUT ? model->inputs
                                   : model->outputs;
    count = kind == LB_LTI_STATE ? model->n : kind == LB_LTI_INPUT ? model->m : model->p;
    if (index < 0 || index >= count) {
        return LB_ERR_USAGE;
    }
    copy = lb__strdup(model->ctx, name != NULL ? name : "");
    if (copy == NULL) {
        return LB_ERR_NOMEM;
    }
    lb__mem_free(model->ctx, names[index]);
    names[index] = copy;
    return LB_OK;
}

lb_status lb_lti_model_add_method(lb_lti *model, const char *block, const char *method)
{
    lb_context *ctx;
    size_t k;
    char **b, **mth;
    char *bs, *ms;

    if (model == NULL) {
        return LB_ERR_USAGE;
    }
    ctx = model->ctx;
    k = (size_t)model->n_methods + 1;
    bs = lb__strdup(ctx, block != NULL ? block : "");
    ms = lb__strdup(ctx, method != NULL ? method : "");
    b = bs != NULL && ms != NULL ? lb__mem_realloc(ctx, model->method_blocks, k * sizeof *b) : NULL;
    if (b != NULL) {
        model->method_blocks = b;
    }
    mth = b != NULL ? lb__mem_realloc(ctx, model->method_names, k * sizeof *mth) : NULL;
    if (mth == NULL) {
        lb__mem_free(ctx, bs);
        lb__mem_free(ctx, ms);
        return LB_ERR_NOMEM;
    }
    model->method_names = mth;
    b[k - 1] = bs;
    mth[k - 1] = ms;
    model->n_methods = (int)k;
    return LB_OK;
}

static int find_name(char **names, int count, const char *name)
{
    if (name == NULL) {
        return -1;
    }
    for (int i = 0; i < count; i++) {
        if (strcmp(names[i], name) == 0) {
            return i;
        }
    }
    return -1;
}

int lb_lti_find_input(const lb_lti *model, const char *name)
{
    return model != NULL ? find_name(model->inputs, model->m, name) : -1;
}

int lb_lti_find_output(const lb_lti *model, const char *name)
{
    return model != NULL ? find_name(model->outputs, model->p, name) : -1;
}

/* Index of the first non-finite entry of a rows x cols matrix, or -1. */
static long first_nonfinite(const double *a, size_t count)
{
    for (size_t i = 0; i < count; i++) {
        if (!isfinite(a[i])) {
            return (long)i;
        }
    }
    return -1;
}

lb_status lb_lti_model_check(const lb_lti *model, lb_diag *diag)
{
    const char *names[] = {"A", "B", "C", "D", "x0", "u0", "y0"};
    const double *arrays[7];
    size_t n, m, p, sizes[7], cols[7];

    if (model == NULL || model->n < 0 || model->m < 0 || model->p < 0) {
        return lb__lti_fail(diag, LB_ERR_MODEL, "model has negative sizes");
    }
    n = (size_t)model->n;
    m = (size_t)model->m;
    p = (size_t)model->p;
    arrays[0] = model->A, sizes[0] = n * n, cols[0] = n;
    arrays[1] = model->B, sizes[1] = n * m, cols[1] = m;
    arrays[2] = model->C, sizes[2] = p * n, cols[2] = n;
    arrays[3] = model->D, sizes[3] = p * m, cols[3] = m;
    arrays[4] = model->x0, sizes[4] = n, cols[4] = n;
    arrays[5] = model->u0, sizes[5] = m, cols[5] = m;
    arrays[6] = model->y0, sizes[6] = p, cols[6] = p;
    if (!isfinite(model->t)) {
        return lb__lti_fail(diag, LB_ERR_MODEL, "model time is not finite");
    }
    for (int k = 0; k < 7; k++) {
        long bad;
        if (sizes[k] > 0 && arrays[k] == NULL) {
            return lb__lti_fail(diag, LB_ERR_MODEL, "model has no %s", names[k]);
        }
        bad = sizes[k] > 0 ? first_nonfinite(arrays[k], sizes[k]) : -1;
        if (bad >= 0) {
            return lb__lti_fail(diag, LB_ERR_MODEL, "%s[%ld][%ld] is not finite", names[k],
                                bad / (long)cols[k], bad % (long)cols[k]);
        }
    }
    return LB_OK;
}

/* ---- sets -------------------------------------------------------------------------------- */

lb_lti_set *lb_lti_set_create(lb_context *ctx, const char *model_name, const char *model_hash,
                              const char *limber_version)
{
    lb_lti_set *s = lb__mem_calloc(ctx, 1, sizeof *s);
    if (s == NULL) {
        return NULL;
    }
    s->ctx = ctx;
    s->limber_version =
        lb__strdup(ctx, limber_version != NULL ? limber_version : LB_VERSION_STRING);
    s->model = lb__strdup(ctx, model_name != NULL ? model_name : "");
    s->model_hash = lb__strdup(ctx, model_hash != NULL ? model_hash : "");
    if (s->limber_version == NULL || s->model == NULL || s->model_hash == NULL) {
        lb_lti_set_destroy(s);
        return NULL;
    }
    return s;
}

lb_status lb_lti_set_append(lb_lti_set *set, lb_lti *model)
{
    lb_lti **grown;
    if (set == NULL || model == NULL) {
        lb_lti_model_destroy(model);
        return LB_ERR_USAGE;
    }
    grown = lb__mem_realloc(set->ctx, set->models, ((size_t)set->n + 1) * sizeof *grown);
    if (grown == NULL) {
        lb_lti_model_destroy(model);
        return LB_ERR_NOMEM;
    }
    set->models = grown;
    set->models[set->n++] = model;
    return LB_OK;
}

void lb_lti_set_destroy(lb_lti_set *set)
{
    lb_context *ctx;
    if (set == NULL) {
        return;
    }
    ctx = set->ctx;
    for (int i = 0; i < set->n; i++) {
        lb_lti_model_destroy(set->models[i]);
    }
    lb__mem_free(ctx, set->models);
    lb__mem_free(ctx, set->limber_version);
    lb__mem_free(ctx, set->model);
    lb__mem_free(ctx, set->model_hash);
    lb__mem_free(ctx, set);
}
