/*
 * Helpers for block authors: parameter access and the setup-time checks every block needs,
 * with messages that name the parameter. The built-in blocks use exactly these, so a built-in
 * block's file builds unchanged as a plugin (tests/plugins/aero_atmosphere.c builds the
 * built-in Atmosphere that way).
 *
 * Header-only: every function is static inline and calls nothing but the lb_host it is given,
 * so a plugin needs no symbol of liblimber (a plugin is a module loaded with dlopen, never
 * linked against the engine). All are pure apart from logging through the host, allocation-
 * free (but lb_host_alloc, the host's own allocator) and re-entrant. Checks log one error through s->host naming the parameter (its
 * descriptor name) and return LB_ERROR, or return LB_OK; index is the parameter's position in
 * the descriptor.
 */
#ifndef LIMBER_BLOCKUTIL_H
#define LIMBER_BLOCKUTIL_H

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#include "limber/block.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Larger than any count a diagram can sensibly give, small enough that sums of widths stay far
 * from int overflow. */
#define LB_BLOCKUTIL_MAX_COUNT 1000000

/* Elements of a real parameter (0 for an empty matrix). */
static inline int lb_param_numel(const lb_param *p)
{
    return p->rows * p->cols;
}

/* A row or a column (or a scalar); an empty matrix is not a vector. */
static inline int lb_param_is_vector(const lb_param *p)
{
    return p->rows * p->cols > 0 && (p->rows == 1 || p->cols == 1);
}

/* Element i of a real parameter with scalar broadcast: a scalar gives its value for every i. */
static inline double lb_param_bcast(const lb_param *p, int i)
{
    return p->rows * p->cols == 1 ? p->v[0] : p->v[i];
}

/* Log an error through host and return LB_ERROR, so callers write `return lb_block_fail(...)`. */
static inline lb_status lb_block_fail(const lb_host *host, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static inline lb_status lb_block_fail(const lb_host *host, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    host->log(host->data, LB_LOG_ERROR, "%s", msg);
    return LB_ERROR;
}

/* Whether the host offers alloc and free (ABI 1.2). */
static inline int lb_host_has_alloc(const lb_host *host)
{
    return host->struct_size >= offsetof(lb_host, free) + sizeof host->free &&
           host->alloc != NULL && host->free != NULL;
}

/* size zeroed bytes from the engine's allocator, or NULL when out of memory or when the host is
 * older than ABI 1.2: never the C library's malloc behind the embedding program's back (the
 * block reports out of memory instead). */
static inline void *lb_host_alloc(const lb_host *host, size_t size)
{
    return lb_host_has_alloc(host) ? host->alloc(host->data, size) : NULL;
}

/* Give back what lb_host_alloc gave (NULL is a no-op). */
static inline void lb_host_free(const lb_host *host, void *p)
{
    if (p != NULL && lb_host_has_alloc(host)) {
        host->free(host->data, p);
    }
}

static inline const char *lb_setup_param_name(const lb_setup *s, int index)
{
    return s->type->params[index].name;
}

/* The parameter is a scalar or, when width > 0, has exactly width elements (width 0: any
 * vector). */
static inline lb_status lb_setup_check_bcast(const lb_setup *s, int index, int width)
{
    const lb_param *p = &s->params[index];
    int n = lb_param_numel(p);
    if (n == 1 || (width > 0 && n == width) || (width == 0 && n > 1 && lb_param_is_vector(p))) {
        return LB_OK;
    }
    if (width > 0) {
        return lb_block_fail(s->host,
                             "parameter '%s' must be a scalar or have %d elements, got %d x %d",
                             lb_setup_param_name(s, index), width, p->rows, p->cols);
    }
    return lb_block_fail(s->host, "parameter '%s' must be a scalar or a vector, got %d x %d",
                         lb_setup_param_name(s, index), p->rows, p->cols);
}

/* The parameter is a non-empty vector (a scalar counts). */
static inline lb_status lb_setup_check_vector(const lb_setup *s, int index)
{
    const lb_param *p = &s->params[index];
    if (lb_param_is_vector(p)) {
        return LB_OK;
    }
    return lb_block_fail(s->host, "parameter '%s' must be a non-empty vector, got %d x %d",
                         lb_setup_param_name(s, index), p->rows, p->cols);
}

/* The parameter is a scalar integer >= min (and at most LB_BLOCKUTIL_MAX_COUNT); stores it in
 * *out (min on failure, so *out is always set). */
static inline lb_status lb_setup_int_param(const lb_setup *s, int index, int min, int *out)
{
    const lb_param *p = &s->params[index];
    double v = lb_param_numel(p) == 1 ? p->v[0] : NAN;
    *out = min;
    if (!(v >= min && v <= LB_BLOCKUTIL_MAX_COUNT && v == floor(v))) {
        return lb_block_fail(s->host, "parameter '%s' must be an integer >= %d",
                             lb_setup_param_name(s, index), min);
    }
    *out = (int)v;
    return LB_OK;
}

/* Limits lower and upper: each a scalar or width elements (width 0: not known yet, any common
 * length), optionally empty (no limit) when optional is set, and lower <= upper elementwise. */
static inline lb_status lb_setup_check_limits(const lb_setup *s, int lower, int upper, int width,
                                              int optional)
{
    const lb_param *lo = &s->params[lower], *up = &s->params[upper];
    int nl = lb_param_numel(lo), nu = lb_param_numel(up);
    int w = width > 0 ? width : (nl > nu ? nl : nu);
    const int idx[2] = {lower, upper};
    for (int k = 0; k < 2; k++) {
        if (lb_param_numel(&s->params[idx[k]]) == 0) {
            if (!optional) {
                return lb_block_fail(s->host, "parameter '%s' must not be empty",
                                     lb_setup_param_name(s, idx[k]));
            }
        } else if (lb_setup_check_bcast(s, idx[k], w) != LB_OK) {
            return LB_ERROR;
        }
    }
    if (nl == 0 || nu == 0) {
        return LB_OK;
    }
    for (int i = 0; i < w; i++) {
        if (lb_param_bcast(lo, i) > lb_param_bcast(up, i)) {
            return lb_block_fail(s->host, "parameter '%s' (%g) must not exceed '%s' (%g)",
                                 lb_setup_param_name(s, lower), lb_param_bcast(lo, i),
                                 lb_setup_param_name(s, upper), lb_param_bcast(up, i));
        }
    }
    return LB_OK;
}

/* The parameter is a vector of finite, strictly increasing values. */
static inline lb_status lb_setup_check_increasing(const lb_setup *s, int index)
{
    const lb_param *p = &s->params[index];
    int n = lb_param_numel(p);
    if (lb_setup_check_vector(s, index) != LB_OK) {
        return LB_ERROR;
    }
    for (int k = 0; k < n; k++) {
        if (!isfinite(p->v[k])) {
            return lb_block_fail(s->host, "parameter '%s' must be finite (element %d is %g)",
                                 lb_setup_param_name(s, index), k + 1, p->v[k]);
        }
        if (k > 0 && !(p->v[k] > p->v[k - 1])) {
            return lb_block_fail(s->host,
                                 "parameter '%s' must be strictly increasing (element %d = %g "
                                 "follows %g)",
                                 lb_setup_param_name(s, index), k + 1, p->v[k], p->v[k - 1]);
        }
    }
    return LB_OK;
}

#ifdef __cplusplus
}
#endif

#endif /* LIMBER_BLOCKUTIL_H */
