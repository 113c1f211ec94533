/*
 * A counting lb_allocator for tests: it counts every allocation made through it (malloc and
 * realloc calls), keeps the live bytes and blocks (so a test can see that everything it made was
 * freed), and can fail one chosen allocation, for allocation-failure sweeps.
 *
 * Not thread-safe: one allocator per thread (the sweeps are single-threaded).
 */
#ifndef LIMBER_TEST_ALLOC_H
#define LIMBER_TEST_ALLOC_H

#include <stddef.h>

#include "limber/limber.h"

typedef struct lb_test_alloc {
    lb_allocator a;     /* give &a to lb_context_create; a.user is this record */
    long n_allocs;      /* malloc and realloc calls so far, the failed one included */
    long fail_at;       /* fail the allocation with this number (1-based); 0: never */
    long n_failed;      /* allocations refused */
    long live_blocks;   /* blocks allocated and not yet freed */
    size_t live_bytes;  /* their bytes */
    long foreign_frees; /* free or realloc of a pointer this allocator never gave (a bug) */
} lb_test_alloc;

/* Counting from zero; fail_at 0 never fails. */
void lb_test_alloc_init(lb_test_alloc *ta, long fail_at);

#endif
