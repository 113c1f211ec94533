/*
 * Plugin loader internals (engine/plugin is the only place that sees <dlfcn.h>).
 *
 * The context owns one lb_plugins record, created by the first plugin or search path: the
 * shared objects loaded so far (each handle, its file name, which also serves as the origin
 * string of its registered types, and its library descriptor), the search path, and the
 * folders the user trusts for a diagram's src= files: what the user trusts, in one record.
 */
#ifndef LIMBER_PLUGIN_PLUGIN_H
#define LIMBER_PLUGIN_PLUGIN_H

#include "engine/core/engine.h"
#include "limber/plugin.h"

typedef struct lb_plugin {
    void *handle;
    char *path; /* as given or as found on the search path; origin of the types */
    char *stem; /* file name without folder and ".so": what <use library> matches */
    const lb_library *lib;
} lb_plugin;

struct lb_plugins {
    lb_plugin *v;
    int n, cap;
    char *search_path;  /* NULL: read LB_PLUGIN_PATH_ENV at look-up */
    char *allowed_dirs; /* lb_context_allow_path: folders joined by ':', or NULL */
};

/* The folders besides a diagram's own that its src= files may come from (':'-separated,
 * absolute; NULL when none or ctx is NULL). Read by engine/io/load.c. */
const char *lb__trusted_dirs(const lb_context *ctx);

/* Resolve a diagram's <use library=NAME> for the context: like lb_context_use_library, with the
 * error located at the element (loc may be NULL). */
lb_status lb__plugins_use(lb_context *ctx, const char *name, const lb_loc *at, lb_diag *diag);

/* Check from the file's bytes, without loading it, that path is a shared object of this machine
 * that defines the data symbol LB_LIBRARY_SYMBOL in its dynamic symbol table (elf_check.c).
 * LB_OK; LB_ERR_IO when it cannot be opened, LB_ERR_MODEL when it is not a limber plugin; *why
 * then says why (static storage or strerror's). */
lb_status lb__plugin_elf_check(const char *path, const char **why);

#endif /* LIMBER_PLUGIN_PLUGIN_H */
