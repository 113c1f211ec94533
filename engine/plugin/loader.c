/*
 * Plugin loading: dlopen a shared object, find its library descriptor, check it against this
 * engine's ABI and naming rules, and register its types through lb_context_register (which adds
 * the duplicate check, naming both files). This is the only file that sees <dlfcn.h>.
 *
 * The checks run before anything is registered, so a refused plugin leaves the context as it
 * was and is unloaded again at once.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "engine/plugin/plugin.h"

/* Sizes of the ABI x.0 descriptors: a plugin built against any later minor version has at least
 * these, and the engine reads a field past them only when struct_size covers it. */
#define LIB_MIN_SIZE (offsetof(lb_library, n_types) + sizeof(int))
#define TYPE_MIN_SIZE (offsetof(lb_block_type, extension) + sizeof(lb_extension_fn))

static char *ctx_strdup(lb_context *ctx, const char *s, size_t n)
{
    char *r = lb__alloc(ctx, n + 1);
    if (r) {
        memcpy(r, s, n);
        r[n] = 0;
    }
    return r;
}

static struct lb_plugins *plugins_of(lb_context *ctx)
{
    if (!ctx->plugins) {
        ctx->plugins = lb__alloc(ctx, sizeof *ctx->plugins);
    }
    return ctx->plugins;
}

void lb__plugins_free(lb_context *ctx)
{
    struct lb_plugins *p = ctx ? ctx->plugins : NULL;
    if (!p) {
        return;
    }
    for (int i = 0; i < p->n; i++) {
        dlclose(p->v[i].handle);
        lb__free(ctx, p->v[i].path);
        lb__free(ctx, p->v[i].stem);
    }
    lb__free(ctx, p->v);
    lb__free(ctx, p->search_path);
    lb__free(ctx, p->allowed_dirs);
    lb__free(ctx, p);
    ctx->plugins = NULL;
}

/* ---- checks ------------------------------------------------------------------------------ */

static lb_status refuse(lb_diag *diag, const char *file, lb_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static lb_status refuse(lb_diag *diag, const char *file, lb_status st, const char *fmt, ...)
{
    lb_loc loc = {file, 0, 0, NULL};
    char msg[900];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    lb__diag_at(diag, st, &loc, "", "%s", msg);
    return st;
}

/* "ns.Type": a namespace, a dot, a type name; neither part empty. */
static int has_namespace(const char *name)
{
    const char *dot = strrchr(name, '.');
    return dot && dot != name && dot[1] != 0 && name[0] != '.';
}

static lb_status check_abi(const char *file, const char *what, uint32_t abi, lb_diag *diag)
{
    if (LB_ABI_MAJOR(abi) == LB_ABI_VERSION_MAJOR) {
        return LB_OK;
    }
    return refuse(diag, file, LB_ERR_MODEL,
                  "%s was built for block ABI %u.%u, this limber has ABI %d.%d: rebuild it "
                  "against this limber's headers",
                  what, (unsigned)LB_ABI_MAJOR(abi), (unsigned)(abi & 0xffffu),
                  LB_ABI_VERSION_MAJOR, LB_ABI_VERSION_MINOR);
}

static lb_status check_type(const char *file, const lb_library *lib, int i, lb_diag *diag)
{
    const lb_block_type *t = lib->types[i];
    char what[300];
    if (!t) {
        return refuse(diag, file, LB_ERR_MODEL, "block type %d of library '%s' is NULL", i,
                      lib->name);
    }
    if (t->struct_size >= offsetof(lb_block_type, name) + sizeof t->name && t->name) {
        snprintf(what, sizeof what, "block type '%.200s' of library '%s'", t->name, lib->name);
    } else {
        snprintf(what, sizeof what, "block type %d of library '%s'", i, lib->name);
    }
    if (t->struct_size >= offsetof(lb_block_type, abi_version) + sizeof t->abi_version &&
        check_abi(file, what, t->abi_version, diag) != LB_OK) {
        return LB_ERR_MODEL;
    }
    if (t->struct_size < TYPE_MIN_SIZE) {
        return refuse(diag, file, LB_ERR_MODEL,
                      "%s has struct_size %zu, less than the %zu bytes of block ABI %d.0", what,
                      t->struct_size, TYPE_MIN_SIZE, LB_ABI_VERSION_MAJOR);
    }
    if (!t->name || !t->name[0] || !t->setup) {
        return refuse(diag, file, LB_ERR_MODEL, "%s has no name or no setup callback", what);
    }
    if (!has_namespace(t->name)) {
        return refuse(diag, file, LB_ERR_MODEL,
                      "%s has no namespace: plugin types are named 'namespace.Type' (for "
                      "example '%s.%s')",
                      what, lib->name, t->name);
    }
    for (int k = 0; k < i; k++) {
        if (strcmp(lib->types[k]->name, t->name) == 0) {
            return refuse(diag, file, LB_ERR_MODEL, "block type '%s' is defined twice in %s",
                          t->name, file);
        }
    }
    return LB_OK;
}

static lb_status check_library(const char *file, const lb_library *lib, lb_diag *diag)
{
    if (lib->struct_size >= offsetof(lb_library, abi_version) + sizeof lib->abi_version &&
        check_abi(file, "the plugin library", lib->abi_version, diag) != LB_OK) {
        return LB_ERR_MODEL;
    }
    if (lib->struct_size < LIB_MIN_SIZE) {
        return refuse(diag, file, LB_ERR_MODEL,
                      "the library descriptor has struct_size %zu, less than the %zu bytes of "
                      "block ABI %d.0",
                      lib->struct_size, LIB_MIN_SIZE, LB_ABI_VERSION_MAJOR);
    }
    if (!lib->name || !lib->name[0] || lib->n_types < 0 || (lib->n_types > 0 && !lib->types)) {
        return refuse(diag, file, LB_ERR_MODEL,
                      "the library descriptor has no name or an invalid type list");
    }
    for (int i = 0; i < lib->n_types; i++) {
        if (check_type(file, lib, i, diag) != LB_OK) {
            return LB_ERR_MODEL;
        }
    }
    return LB_OK;
}

/* ---- loading ----------------------------------------------------------------------------- */

static const lb_plugin *find_handle(const struct lb_plugins *p, const void *handle)
{
    for (int i = 0; p && i < p->n; i++) {
        if (p->v[i].handle == handle) {
            return &p->v[i];
        }
    }
    return NULL;
}

/* File name without its folder and a trailing ".so". */
static char *stem_of(lb_context *ctx, const char *path)
{
    const char *base = strrchr(path, '/');
    size_t n;
    base = base ? base + 1 : path;
    n = strlen(base);
    if (n > 3 && strcmp(base + n - 3, ".so") == 0) {
        n -= 3;
    }
    return ctx_strdup(ctx, base, n);
}

static lb_status add_plugin(lb_context *ctx, void *handle, const char *path, const lb_library *lib)
{
    struct lb_plugins *p = plugins_of(ctx);
    lb_plugin *e;
    if (!p) {
        return LB_ERR_NOMEM;
    }
    if (p->n == p->cap) {
        int cap = p->cap ? 2 * p->cap : 4;
        lb_plugin *v = lb__realloc(ctx, p->v, (size_t)cap * sizeof *v);
        if (!v) {
            return LB_ERR_NOMEM;
        }
        p->v = v;
        p->cap = cap;
    }
    e = &p->v[p->n];
    memset(e, 0, sizeof *e);
    e->handle = handle;
    e->lib = lib;
    e->path = ctx_strdup(ctx, path, strlen(path));
    e->stem = stem_of(ctx, path);
    if (!e->path || !e->stem) {
        lb__free(ctx, e->path);
        lb__free(ctx, e->stem);
        return LB_ERR_NOMEM;
    }
    p->n++;
    return LB_OK;
}

static lb_status load_file(lb_context *ctx, const char *path, const lb_library **out, lb_diag *diag)
{
    const lb_plugin *known;
    const lb_library *lib;
    const char *why = NULL;
    lb_status st;
    void *handle;
    char *local = NULL;

    /* A bare file name would make dlopen search the system library folders. */
    if (!strchr(path, '/')) {
        size_t n = strlen(path);
        local = lb__alloc(ctx, n + 3);
        if (!local) {
            return refuse(diag, path, LB_ERR_NOMEM, "out of memory");
        }
        memcpy(local, "./", 2);
        memcpy(local + 2, path, n + 1);
    }
    /* Before dlopen, which runs the file's constructors: a file that is not a limber plugin
     * never runs code (elf_check.c). */
    st = lb__plugin_elf_check(local ? local : path, &why);
    if (st == LB_ERR_IO) {
        lb__free(ctx, local);
        return refuse(diag, path, st, "cannot load plugin: %s: cannot open shared object file: %s",
                      path, why);
    }
    if (st != LB_OK) {
        lb__free(ctx, local);
        return refuse(diag, path, st, "not a limber plugin: %s", why);
    }
    handle = dlopen(local ? local : path, RTLD_NOW | RTLD_LOCAL);
    lb__free(ctx, local);
    if (!handle) {
        why = dlerror();
        return refuse(diag, path, LB_ERR_IO, "cannot load plugin: %s", why ? why : "unknown error");
    }
    known = find_handle(ctx->plugins, handle);
    if (known) {
        /* The same file again (dlopen counted it once more). */
        dlclose(handle);
        if (out) {
            *out = known->lib;
        }
        return LB_OK;
    }
    lib = dlsym(handle, LB_LIBRARY_SYMBOL);
    if (!lib) {
        dlclose(handle);
        return refuse(diag, path, LB_ERR_MODEL,
                      "not a limber plugin: it exports no '%s' symbol (a const lb_library)",
                      LB_LIBRARY_SYMBOL);
    }
    st = check_library(path, lib, diag);
    if (st == LB_OK) {
        st = add_plugin(ctx, handle, path, lib);
        if (st != LB_OK) {
            refuse(diag, path, st, "out of memory");
        }
    }
    if (st != LB_OK) {
        dlclose(handle);
        return st;
    }
    /* The stored path outlives the registry entries that point at it. */
    st = lb_context_register(ctx, lib, ctx->plugins->v[ctx->plugins->n - 1].path, diag);
    if (st != LB_OK) {
        ctx->plugins->n--;
        lb__free(ctx, ctx->plugins->v[ctx->plugins->n].path);
        lb__free(ctx, ctx->plugins->v[ctx->plugins->n].stem);
        dlclose(handle);
        return st;
    }
    if (out) {
        *out = lib;
    }
    return LB_OK;
}

lb_status lb_context_load_plugin(lb_context *ctx, const char *path, const lb_library **lib,
                                 lb_diag *diag)
{
    if (!ctx || !path || !path[0]) {
        return refuse(diag, "", LB_ERR_USAGE, "lb_context_load_plugin: no context or no path");
    }
    return load_file(ctx, path, lib, diag);
}

lb_status lb_context_set_plugin_path(lb_context *ctx, const char *dirs)
{
    struct lb_plugins *p = plugins_of(ctx);
    char *copy = NULL;
    if (!p) {
        return LB_ERR_NOMEM;
    }
    if (dirs && !(copy = ctx_strdup(ctx, dirs, strlen(dirs)))) {
        return LB_ERR_NOMEM;
    }
    lb__free(ctx, p->search_path);
    p->search_path = copy;
    return LB_OK;
}

lb_status lb_context_allow_path(lb_context *ctx, const char *dir)
{
    struct lb_plugins *p = ctx != NULL ? plugins_of(ctx) : NULL;
    char cwd[4096];
    size_t old, n, base = 0;
    struct stat st;
    char *grown;
    if (p == NULL) {
        return ctx == NULL ? LB_ERR_USAGE : LB_ERR_NOMEM;
    }
    if (dir == NULL || strchr(dir, ':') != NULL || stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        return LB_ERR_USAGE;
    }
    /* A relative folder is taken against the working directory now, not at each load. */
    if (dir[0] != '/') {
        if (getcwd(cwd, sizeof cwd) == NULL) {
            return LB_ERR_USAGE;
        }
        base = strlen(cwd) + 1;
        cwd[base - 1] = '/';
    }
    old = p->allowed_dirs != NULL ? strlen(p->allowed_dirs) : 0;
    n = strlen(dir);
    grown = lb__realloc(ctx, p->allowed_dirs, old + base + n + 2);
    if (grown == NULL) {
        return LB_ERR_NOMEM;
    }
    if (old > 0) {
        grown[old++] = ':';
    }
    memcpy(grown + old, cwd, base);
    memcpy(grown + old + base, dir, n + 1);
    p->allowed_dirs = grown;
    return LB_OK;
}

const char *lb__trusted_dirs(const lb_context *ctx)
{
    return ctx != NULL && ctx->plugins != NULL ? ctx->plugins->allowed_dirs : NULL;
}

/* ---- the search path --------------------------------------------------------------------- */

/* A library name is a file stem, never a path: a diagram must not pick a file by itself. */
static int valid_library_name(const char *s)
{
    if (!((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z') || (*s >= '0' && *s <= '9') ||
          *s == '_')) {
        return 0;
    }
    for (; *s; s++) {
        int ok = (*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z') || (*s >= '0' && *s <= '9') ||
                 *s == '_' || *s == '.' || *s == '-';
        if (!ok) {
            return 0;
        }
    }
    return 1;
}

static const lb_plugin *find_loaded(const struct lb_plugins *p, const char *name)
{
    for (int i = 0; p && i < p->n; i++) {
        if (strcmp(p->v[i].stem, name) == 0 || strcmp(p->v[i].lib->name, name) == 0) {
            return &p->v[i];
        }
    }
    return NULL;
}

/* Look for DIR/NAME.so along the path, in its absolute directories only; *found gets a new
 * string, or NULL. searched collects the directories for the error message. */
static lb_status search(lb_context *ctx, const char *dirs, const char *name, char **found,
                        char *searched, size_t size)
{
    const char *d = dirs;
    size_t used = 0;
    *found = NULL;
    searched[0] = 0;
    while (d && *d) {
        const char *end = strchr(d, ':');
        size_t n = end ? (size_t)(end - d) : strlen(d);
        if (n > 0 && d[0] != '/') {
            /* A relative entry would resolve against the working directory, which is often the
             * folder of a stranger's diagram: ignored, and said so when nothing is found. */
            if (used + n + 24 < size) {
                used +=
                    (size_t)snprintf(searched + used, size - used, "%s%.*s (ignored: not absolute)",
                                     used ? ", " : "", (int)n, d);
            }
        } else if (n > 0) {
            size_t len = n + 1 + strlen(name) + 4;
            char *cand = lb__alloc(ctx, len);
            if (!cand) {
                return LB_ERR_NOMEM;
            }
            snprintf(cand, len, "%.*s/%s.so", (int)n, d, name);
            if (access(cand, F_OK) == 0) {
                *found = cand;
                return LB_OK;
            }
            lb__free(ctx, cand);
            if (used + n + 3 < size) {
                used += (size_t)snprintf(searched + used, size - used, "%s%.*s", used ? ", " : "",
                                         (int)n, d);
            }
        }
        d = end ? end + 1 : NULL;
    }
    return LB_OK;
}

static lb_status use_library(lb_context *ctx, const char *name, const lb_loc *at,
                             const lb_library **lib, lb_diag *diag)
{
    const struct lb_plugins *p = ctx->plugins;
    const lb_plugin *known = find_loaded(p, name);
    const char *dirs;
    char searched[600];
    char *file = NULL;
    lb_status st;

    if (known) {
        if (lib) {
            *lib = known->lib;
        }
        return LB_OK;
    }
    if (!valid_library_name(name)) {
        lb__diag_at(diag, LB_ERR_MODEL, at, "",
                    "'%s' is not a library name (letters, digits, '_', '.' and '-'; a diagram "
                    "names a library, never a file)",
                    name);
        return LB_ERR_MODEL;
    }
    dirs = p && p->search_path ? p->search_path : getenv(LB_PLUGIN_PATH_ENV);
    st = search(ctx, dirs, name, &file, searched, sizeof searched);
    if (st != LB_OK) {
        lb__diag_at(diag, st, at, "", "out of memory");
        return st;
    }
    if (!file) {
        if (searched[0]) {
            lb__diag_at(diag, LB_ERR_MODEL, at, "",
                        "library '%s' is not on the plugin search path: no %s.so in %s", name, name,
                        searched);
        } else {
            lb__diag_at(diag, LB_ERR_MODEL, at, "",
                        "library '%s' is not on the plugin search path: the path is empty (set "
                        "%s)",
                        name, LB_PLUGIN_PATH_ENV);
        }
        return LB_ERR_MODEL;
    }
    st = load_file(ctx, file, lib, diag);
    lb__free(ctx, file);
    return st;
}

lb_status lb_context_use_library(lb_context *ctx, const char *name, const lb_library **lib,
                                 lb_diag *diag)
{
    if (!ctx || !name) {
        return refuse(diag, "", LB_ERR_USAGE, "lb_context_use_library: no context or no name");
    }
    return use_library(ctx, name, NULL, lib, diag);
}

lb_status lb__plugins_use(lb_context *ctx, const char *name, const lb_loc *at, lb_diag *diag)
{
    return use_library(ctx, name, at, NULL, diag);
}
