/*
 * A name index (internal): an open-addressing hash table from a name to an int, so that every
 * lookup of a block, port, signal or parameter by name costs O(1) instead of a scan of its
 * siblings (a scan makes loading and compiling an N-block diagram O(N^2)).
 *
 * Keys are borrowed: the table stores the pointer and length, never a copy, so a key must stay
 * valid and unchanged while it is in the table. A key is (pointer, length), so the prefix of a
 * longer string ("sub" in "sub.port") can be looked up without copying it. Comparison is exact
 * (case-sensitive). Memory comes from the context's allocator (libc when ctx is NULL).
 * Not thread-safe for writers; concurrent lookups on a table nobody modifies are safe.
 */
#ifndef LIMBER_CORE_NAMES_H
#define LIMBER_CORE_NAMES_H

#include <stddef.h>
#include <stdint.h>

#include "limber/limber.h"

typedef struct lb_name_slot {
    const char *key; /* NULL: empty slot */
    size_t len;
    uint32_t hash;
    int value;
} lb_name_slot;

typedef struct lb_names {
    lb_context *ctx;
    lb_name_slot *slot;
    size_t cap; /* a power of two, or 0 before the first insertion */
    size_t n;
} lb_names;

/* An empty table whose memory comes from ctx (NULL: libc). No allocation until the first
 * insertion. */
void lb__names_init(lb_names *t, lb_context *ctx);
/* Free the slots (not the keys); the table is empty and usable again. NULL is a no-op. */
void lb__names_free(lb_names *t);

/* Insert key[0..len) -> value unless the key is present. Returns the value already stored for
 * the key (the table is unchanged), -1 after inserting, or -2 when out of memory. Values must
 * be >= 0. */
int lb__names_add(lb_names *t, const char *key, size_t len, int value);
/* Insert or replace: afterwards key maps to value. LB_OK or LB_ERR_NOMEM. */
lb_status lb__names_put(lb_names *t, const char *key, size_t len, int value);
/* The value stored for key[0..len), or -1. */
int lb__names_get(const lb_names *t, const char *key, size_t len);
/* The same for a NUL-terminated key. */
int lb__names_find(const lb_names *t, const char *key);

#endif /* LIMBER_CORE_NAMES_H */
