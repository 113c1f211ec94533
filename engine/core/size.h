/*
 * Checked size arithmetic (internal): the one place where widths, counts and byte sizes are
 * summed and multiplied. A diagram is untrusted input, so a sum of widths it asks for can be as
 * large as it likes; each helper returns 0 and the result, or -1 (leaving *out at SIZE_MAX) when
 * the true result does not fit, and the caller turns that into an error naming what was too
 * large. Header-only and dependency-free so that engine/expr and blocks/ may use it too.
 */
#ifndef LIMBER_CORE_SIZE_H
#define LIMBER_CORE_SIZE_H

#include <limits.h>
#include <stddef.h>
#include <stdint.h>

/* *out = a + b; -1 on overflow. */
static inline int lb__size_add(size_t a, size_t b, size_t *out)
{
    if (a > SIZE_MAX - b) {
        *out = SIZE_MAX;
        return -1;
    }
    *out = a + b;
    return 0;
}

/* *out = a * b; -1 on overflow. */
static inline int lb__size_mul(size_t a, size_t b, size_t *out)
{
    if (a != 0 && b > SIZE_MAX / a) {
        *out = SIZE_MAX;
        return -1;
    }
    *out = a * b;
    return 0;
}

/* *acc += a * b (a count times a size): -1 on overflow, *acc then SIZE_MAX. Once an
 * accumulation has overflowed it stays at SIZE_MAX, so a loop may check only at its end. */
static inline int lb__size_add_mul(size_t *acc, size_t a, size_t b)
{
    size_t p;
    if (lb__size_mul(a, b, &p) != 0 || lb__size_add(*acc, p, acc) != 0) {
        *acc = SIZE_MAX;
        return -1;
    }
    return 0;
}

/* A size that an int-typed interface (a port width, lb_sink's n_values) can carry. */
static inline int lb__size_to_int(size_t a, int *out)
{
    if (a > (size_t)INT_MAX) {
        *out = INT_MAX;
        return -1;
    }
    *out = (int)a;
    return 0;
}

#endif /* LIMBER_CORE_SIZE_H */
