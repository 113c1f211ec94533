/*
 * The solvers' own buffers come from the caller's lb_allocator (the context's, passed down in
 * lb_solver_settings.alloc and to lb__newton_create), so allocation-failure tests reach them.
 * SUNDIALS' objects stay with SUNDIALS' allocator.
 */
#include <string.h>

#include "engine/core/engine.h"
#include "engine/core/size.h"
#include "solver/solver.h"

/* NULL: the C library's, the engine's one wrapper of it (engine/core/context.c). */
lb_allocator lb__solver_allocator(const lb_allocator *a)
{
    return a ? *a : *lb__std_allocator();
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

void lb__solver_memory_add(lb_solver_memory *m, size_t count, size_t size)
{
    if (lb__size_add_mul(&m->bytes, count, size) != 0) {
        m->bytes = SIZE_MAX;
    }
}
