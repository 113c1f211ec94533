/*
 * The context: allocator, logger and block-type registry. Every allocation of the compiler and
 * the run loop goes through the context's allocator, so tests can inject failures.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/engine.h"

extern const lb_library lb_core_library;
extern const lb_library lb_aero_library;
extern const lb_library lb_control_library;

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

static void std_log(void *user, lb_log_level level, const char *message)
{
    static const char *const names[] = {"error", "warning", "info", "debug"};
    (void)user;
    fprintf(stderr, "limber: %s: %s\n", names[level], message);
}

const lb_allocator *lb__std_allocator(void)
{
    static const lb_allocator std = {std_malloc, std_realloc, std_free, NULL};
    return &std;
}

void *lb__alloc_with(const lb_allocator *a, size_t size)
{
    void *p = a->malloc(a->user, size ? size : 1);
    if (p) {
        memset(p, 0, size ? size : 1);
    }
    return p;
}

void lb__free_with(const lb_allocator *a, void *p)
{
    if (p) {
        a->free(a->user, p);
    }
}

void *lb__alloc(lb_context *ctx, size_t size)
{
    return lb__alloc_with(&ctx->alloc, size);
}

void *lb__realloc(lb_context *ctx, void *p, size_t size)
{
    return ctx->alloc.realloc(ctx->alloc.user, p, size ? size : 1);
}

void lb__free(lb_context *ctx, void *p)
{
    if (p) {
        ctx->alloc.free(ctx->alloc.user, p);
    }
}

char *lb__ctx_strdup(lb_context *ctx, const char *s)
{
    size_t n;
    char *p;
    if (!s) {
        return NULL;
    }
    n = strlen(s) + 1;
    p = ctx->alloc.malloc(ctx->alloc.user, n);
    if (p) {
        memcpy(p, s, n);
    }
    return p;
}

void lb__ctx_log(lb_context *ctx, lb_log_level level, const char *fmt, ...)
{
    char buf[1024];
    va_list ap;
    if (!ctx->log) {
        return;
    }
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    ctx->log(ctx->log_user, level, buf);
}

lb_context *lb_context_create(const lb_allocator *alloc)
{
    lb_allocator a = {std_malloc, std_realloc, std_free, NULL};
    lb_context *ctx;
    if (alloc) {
        a = *alloc;
    }
    ctx = a.malloc(a.user, sizeof *ctx);
    if (!ctx) {
        return NULL;
    }
    memset(ctx, 0, sizeof *ctx);
    ctx->alloc = a;
    ctx->log = std_log;
    if (lb_context_register(ctx, &lb_core_library, "built-in", NULL) != LB_OK ||
        lb_context_register(ctx, &lb_aero_library, "built-in", NULL) != LB_OK ||
        lb_context_register(ctx, &lb_control_library, "built-in", NULL) != LB_OK) {
        lb_context_destroy(ctx);
        return NULL;
    }
    return ctx;
}

void lb_context_destroy(lb_context *ctx)
{
    if (!ctx) {
        return;
    }
    lb__free(ctx, ctx->types);
    lb__plugins_free(ctx);
    ctx->alloc.free(ctx->alloc.user, ctx);
}

void lb_context_set_logger(lb_context *ctx, lb_log_fn fn, void *user)
{
    ctx->log = fn;
    ctx->log_user = user;
}

static int type_index(const lb_context *ctx, const char *name)
{
    for (int i = 0; i < ctx->n_types; i++) {
        if (strcmp(ctx->types[i].type->name, name) == 0) {
            return i;
        }
    }
    return -1;
}

/* Check a library and all its types before adding any, so a refused library leaves the
 * registry as it was. */
static lb_status check_library(const lb_context *ctx, const lb_library *lib, const char *origin,
                               lb_diag *diag)
{
    lb_loc loc = {origin, 0, 0, NULL};
    if (lib->struct_size < offsetof(lb_library, n_types) + sizeof lib->n_types) {
        lb__diag_at(diag, LB_ERR_MODEL, &loc, "", "library descriptor struct_size %zu is too small",
                    lib->struct_size);
        return LB_ERR_MODEL;
    }
    if (LB_ABI_MAJOR(lib->abi_version) != LB_ABI_VERSION_MAJOR) {
        lb__diag_at(diag, LB_ERR_MODEL, &loc, "",
                    "library '%s' was built for block ABI %u, this limber has ABI %d",
                    lib->name ? lib->name : "?", (unsigned)LB_ABI_MAJOR(lib->abi_version),
                    LB_ABI_VERSION_MAJOR);
        return LB_ERR_MODEL;
    }
    for (int i = 0; i < lib->n_types; i++) {
        const lb_block_type *t = lib->types[i];
        int dup;
        if (!t || t->struct_size < offsetof(lb_block_type, extension) + sizeof t->extension) {
            lb__diag_at(diag, LB_ERR_MODEL, &loc, "",
                        "block type %d of library '%s' has a too small struct_size", i,
                        lib->name ? lib->name : "?");
            return LB_ERR_MODEL;
        }
        if (!t->name || !t->setup) {
            lb__diag_at(diag, LB_ERR_MODEL, &loc, "",
                        "block type %d of library '%s' has no name or no setup callback", i,
                        lib->name ? lib->name : "?");
            return LB_ERR_MODEL;
        }
        dup = type_index(ctx, t->name);
        if (dup >= 0) {
            lb__diag_at(diag, LB_ERR_MODEL, &loc, "",
                        "block type '%s' is defined twice: in %s and in %s", t->name,
                        ctx->types[dup].origin, origin);
            return LB_ERR_MODEL;
        }
    }
    return LB_OK;
}

lb_status lb_context_register(lb_context *ctx, const lb_library *lib, const char *origin,
                              lb_diag *diag)
{
    lb_status st = check_library(ctx, lib, origin, diag);
    if (st != LB_OK) {
        return st;
    }
    if (ctx->n_types + lib->n_types > ctx->cap_types) {
        int cap = ctx->cap_types ? ctx->cap_types : 64;
        lb_type_entry *t;
        while (cap < ctx->n_types + lib->n_types) {
            cap *= 2;
        }
        t = lb__realloc(ctx, ctx->types, (size_t)cap * sizeof *t);
        if (!t) {
            return LB_ERR_NOMEM;
        }
        ctx->types = t;
        ctx->cap_types = cap;
    }
    for (int i = 0; i < lib->n_types; i++) {
        ctx->types[ctx->n_types].type = lib->types[i];
        ctx->types[ctx->n_types].origin = origin;
        ctx->n_types++;
    }
    return LB_OK;
}

const lb_block_type *lb_context_find_type(const lb_context *ctx, const char *name)
{
    int i = type_index(ctx, name);
    return i >= 0 ? ctx->types[i].type : NULL;
}

const lb_block_type *lb_context_type_at(const lb_context *ctx, int index)
{
    if (index < 0 || index >= ctx->n_types) {
        return NULL;
    }
    return ctx->types[index].type;
}

/* The API's returned strings (lb_model_write_string, lb_model_dump); NULL ctx: a model loaded
 * without a context, whose strings come from the C library. */
void lb_free(lb_context *ctx, void *p)
{
    lb__free_with(ctx != NULL ? &ctx->alloc : lb__std_allocator(), p);
}
