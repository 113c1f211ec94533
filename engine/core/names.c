/*
 * The name index: open addressing with linear probing, FNV-1a hashes, at most half full.
 * See names.h.
 */
#include "engine/core/names.h"

#include <stdlib.h>
#include <string.h>

#include "engine/core/engine.h"

static uint32_t hash_of(const char *key, size_t len)
{
    uint32_t h = 2166136261u;
    for (size_t i = 0; i < len; i++) {
        h ^= (unsigned char)key[i];
        h *= 16777619u;
    }
    return h;
}

static void *table_alloc(lb_context *ctx, size_t size)
{
    return lb__mem_alloc(ctx, size); /* NULL ctx: the C library's (model.h) */
}

static void table_free(lb_context *ctx, void *p)
{
    lb__mem_free(ctx, p);
}

void lb__names_init(lb_names *t, lb_context *ctx)
{
    memset(t, 0, sizeof *t);
    t->ctx = ctx;
}

void lb__names_free(lb_names *t)
{
    if (!t) {
        return;
    }
    table_free(t->ctx, t->slot);
    t->slot = NULL;
    t->cap = 0;
    t->n = 0;
}

/* The slot holding key, or the empty slot where it would go. */
static lb_name_slot *probe(const lb_names *t, const char *key, size_t len, uint32_t h)
{
    size_t mask = t->cap - 1;
    for (size_t i = h & mask;; i = (i + 1) & mask) {
        lb_name_slot *s = &t->slot[i];
        if (!s->key || (s->hash == h && s->len == len && memcmp(s->key, key, len) == 0)) {
            return s;
        }
    }
}

static lb_status grow(lb_names *t)
{
    size_t cap = t->cap ? 2 * t->cap : 16;
    lb_name_slot *old = t->slot;
    size_t old_cap = t->cap;
    if (cap > SIZE_MAX / sizeof *old) {
        return LB_ERR_NOMEM;
    }
    t->slot = table_alloc(t->ctx, cap * sizeof *old);
    if (!t->slot) {
        t->slot = old;
        return LB_ERR_NOMEM;
    }
    t->cap = cap;
    for (size_t i = 0; i < old_cap; i++) {
        if (old[i].key) {
            *probe(t, old[i].key, old[i].len, old[i].hash) = old[i];
        }
    }
    table_free(t->ctx, old);
    return LB_OK;
}

/* The slot for key, inserting an empty-valued one (value -1) when it is new; NULL: no memory. */
static lb_name_slot *slot_for(lb_names *t, const char *key, size_t len, int *is_new)
{
    uint32_t h = hash_of(key, len);
    lb_name_slot *s;
    if (2 * (t->n + 1) > t->cap && grow(t) != LB_OK) {
        return NULL;
    }
    s = probe(t, key, len, h);
    *is_new = s->key == NULL;
    if (*is_new) {
        s->key = key;
        s->len = len;
        s->hash = h;
        s->value = -1;
        t->n++;
    }
    return s;
}

int lb__names_add(lb_names *t, const char *key, size_t len, int value)
{
    int is_new;
    lb_name_slot *s = slot_for(t, key, len, &is_new);
    if (!s) {
        return -2;
    }
    if (!is_new) {
        return s->value;
    }
    s->value = value;
    return -1;
}

lb_status lb__names_put(lb_names *t, const char *key, size_t len, int value)
{
    int is_new;
    lb_name_slot *s = slot_for(t, key, len, &is_new);
    if (!s) {
        return LB_ERR_NOMEM;
    }
    s->value = value;
    return LB_OK;
}

int lb__names_get(const lb_names *t, const char *key, size_t len)
{
    const lb_name_slot *s;
    if (t->n == 0) {
        return -1;
    }
    s = probe(t, key, len, hash_of(key, len));
    return s->key ? s->value : -1;
}

int lb__names_find(const lb_names *t, const char *key)
{
    return lb__names_get(t, key, strlen(key));
}
