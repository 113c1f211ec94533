/*
 * The solvers' own buffers come from the caller's lb_allocator (the context's, passed down in
 * lb_solver_settings.alloc and to lb__newton_create), so allocation-failure tests reach them.
 * SUNDIALS' objects stay with SUNDIALS' allocator.
 */
#include <stdlib.h>
#include <string.h>

#include "solver/solver.h"

static void *std_malloc(void *user, size_t size)
{
    (void)user;
    return malloc(size);
}

static void *std_realloc(void *user, void *p, size_t size)
{
    (void)user;
    return realloc(p, size);
}

static void std_free(void *user, void *p)
{
    (void)user;
    free(p);
}

lb_allocator lb__solver_allocator(const lb_allocator *a)
{
    lb_allocator std = {std_malloc, std_realloc, std_free, NULL};
    return a ? *a : std;
}

void *lb__solver_alloc(const lb_allocator *a, size_t size)
{
    void *p = a->malloc(a->user, size ? size : 1);
    if (p) {
        memset(p, 0, size ? size : 1);
    }
    return p;
}

void lb__solver_free(const lb_allocator *a, void *p)
{
    if (p) {
        a->free(a->user, p);
    }
}
