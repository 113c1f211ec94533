/*
 * The counting lb_allocator of alloc_test.h. Each block carries a small header with its size and
 * a tag, so live bytes can be kept and a pointer that did not come from here is noticed instead
 * of being handed to free().
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "alloc_test.h"

#define TAG 0x6c62616c6c6f6321ull /* "lballoc!" */

/* The header keeps the user's block aligned as malloc's is. */
typedef union header {
    struct {
        size_t size;
        uint64_t tag;
    } h;
    max_align_t align;
} header;

static header *head_of(lb_test_alloc *ta, void *p)
{
    header *h = (header *)p - 1;
    if (h->h.tag != TAG) {
        ta->foreign_frees++;
        return NULL;
    }
    return h;
}

/* 1 when this allocation is the one to refuse. */
static int refuse(lb_test_alloc *ta)
{
    ta->n_allocs++;
    if (ta->fail_at > 0 && ta->n_allocs == ta->fail_at) {
        ta->n_failed++;
        return 1;
    }
    return 0;
}

static void *ta_malloc(void *user, size_t size)
{
    lb_test_alloc *ta = user;
    header *h;
    if (refuse(ta) || size > SIZE_MAX - sizeof *h) {
        return NULL;
    }
    h = malloc(sizeof *h + size);
    if (!h) {
        return NULL;
    }
    h->h.size = size;
    h->h.tag = TAG;
    ta->live_blocks++;
    ta->live_bytes += size;
    return h + 1;
}

static void ta_free(void *user, void *p)
{
    lb_test_alloc *ta = user;
    header *h;
    if (!p || !(h = head_of(ta, p))) {
        return;
    }
    ta->live_blocks--;
    ta->live_bytes -= h->h.size;
    h->h.tag = 0;
    free(h);
}

static void *ta_realloc(void *user, void *p, size_t size)
{
    lb_test_alloc *ta = user;
    header *h, *n;
    size_t old;
    if (!p) {
        return ta_malloc(user, size);
    }
    if (!(h = head_of(ta, p))) {
        return NULL;
    }
    if (refuse(ta) || size > SIZE_MAX - sizeof *h) {
        return NULL; /* the old block stays, as realloc's does */
    }
    old = h->h.size;
    n = realloc(h, sizeof *n + size);
    if (!n) {
        return NULL;
    }
    n->h.size = size;
    ta->live_bytes = ta->live_bytes - old + size;
    return n + 1;
}

void lb_test_alloc_init(lb_test_alloc *ta, long fail_at)
{
    memset(ta, 0, sizeof *ta);
    ta->a.malloc = ta_malloc;
    ta->a.realloc = ta_realloc;
    ta->a.free = ta_free;
    ta->a.user = ta;
    ta->fail_at = fail_at;
}
