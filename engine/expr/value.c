/*
 * Matrix values and error records of the expression language.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/engine.h"
#include "engine/expr/expr_ast.h"

/* NULL a: the C library's, through the engine's one wrapper of it (engine/core/context.c). */
void *lb__expr_malloc(const lb_allocator *a, size_t size)
{
    a = a ? a : lb__std_allocator();
    return a->malloc(a->user, size ? size : 1);
}

void *lb__expr_realloc(const lb_allocator *a, void *p, size_t size)
{
    a = a ? a : lb__std_allocator();
    return a->realloc(a->user, p, size ? size : 1);
}

void lb__expr_mfree(const lb_allocator *a, void *p)
{
    if (!p) {
        return;
    }
    a = a ? a : lb__std_allocator();
    a->free(a->user, p);
}

lb_status lb__value_alloc(lb_value *v, const lb_allocator *alloc, int rows, int cols)
{
    size_t n;
    v->rows = 0;
    v->cols = 0;
    v->v = NULL;
    v->alloc = alloc;
    if (rows < 0 || cols < 0) {
        return LB_ERR_USAGE;
    }
    n = (size_t)rows * (size_t)cols;
    if (n > LB_EXPR_MAX_ELEMENTS) {
        return LB_ERR_NOMEM;
    }
    /* One element at least, so that an empty matrix still owns a pointer that free accepts and
     * callers never need to special-case v == NULL. */
    v->v = lb__expr_malloc(alloc, (n ? n : 1) * sizeof(double));
    if (!v->v) {
        return LB_ERR_NOMEM;
    }
    memset(v->v, 0, (n ? n : 1) * sizeof(double));
    v->rows = rows;
    v->cols = cols;
    return LB_OK;
}

lb_status lb__value_copy(lb_value *dst, const lb_allocator *alloc, const lb_value *src)
{
    lb_status rc = lb__value_alloc(dst, alloc, src->rows, src->cols);
    if (rc != LB_OK) {
        return rc;
    }
    if (src->rows * src->cols > 0) {
        memcpy(dst->v, src->v, (size_t)src->rows * (size_t)src->cols * sizeof(double));
    }
    return LB_OK;
}

void lb__value_free(lb_value *v)
{
    if (!v) {
        return;
    }
    /* An empty out left by a failed helper may hold no allocator: v == NULL needs none. */
    if (v->v) {
        lb__expr_mfree(v->alloc, v->v);
    }
    v->v = NULL;
    v->rows = 0;
    v->cols = 0;
}

lb_status lb__expr_value_new(lb_value *v, const lb_allocator *alloc, int rows, int cols, int offset,
                             lb_expr_error *err)
{
    lb_status rc;
    if (rows < 0) {
        rows = 0;
    }
    if (cols < 0) {
        cols = 0;
    }
    if ((double)rows * (double)cols > LB_EXPR_MAX_ELEMENTS) {
        v->rows = v->cols = 0;
        v->v = NULL;
        v->alloc = alloc;
        lb__expr_set_error(err, offset, "matrix too large (%dx%d, at most %d elements)", rows, cols,
                           LB_EXPR_MAX_ELEMENTS);
        return LB_ERR_MODEL;
    }
    rc = lb__value_alloc(v, alloc, rows, cols);
    if (rc != LB_OK) {
        lb__expr_set_error(err, offset, "out of memory");
    }
    return rc;
}

void lb__expr_set_error(lb_expr_error *err, int offset, const char *fmt, ...)
{
    va_list ap;
    if (!err) {
        return;
    }
    err->offset = offset;
    va_start(ap, fmt);
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
}
