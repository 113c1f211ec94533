/*
 * limber plugin loading: block libraries in shared objects.
 *
 * A plugin is a shared object that exports one data symbol, LB_LIBRARY_SYMBOL ("limber_library"),
 * an lb_library whose types are namespaced ("acme.FlexPanel"). Plugins enter a context in two
 * ways only, both chosen by the user and never by a diagram on its own:
 *  - explicitly, by file (the CLI's --plugin PATH.so): lb_context_load_plugin;
 *  - by library name from the plugin search path (a diagram's <use library="acme.flex"/>, or
 *    lb_context_use_library): the name must be a plain file stem ([A-Za-z0-9_][A-Za-z0-9_.-]*,
 *    no '/'), and DIR/NAME.so is looked for in each absolute directory of the path in order
 *    (relative entries are ignored: they would depend on the working directory).
 * Either way the file's dynamic symbol table must define LB_LIBRARY_SYMBOL before it is loaded:
 * a file that is not a limber plugin is refused without running any of its code.
 *
 * Every refusal fills diag with the file name and the reason and returns LB_ERR_MODEL (LB_ERR_IO
 * when the file cannot be loaded at all); the context is then unchanged. A context keeps its
 * plugins loaded until it is destroyed. Not thread-safe per context (like every lb_context call).
 */
#ifndef LIMBER_PLUGIN_H
#define LIMBER_PLUGIN_H

#include "limber/limber.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Environment variable read when no search path was set: directories separated by ':'. */
#define LB_PLUGIN_PATH_ENV "LIMBER_PLUGIN_PATH"

/* Load the plugin at path and register its types. Refuses a file that does not load, one with no
 * LB_LIBRARY_SYMBOL, a library or type descriptor whose struct_size is smaller than ABI
 * LB_ABI_VERSION_MAJOR.0 defines, another ABI major version, a type name without a namespace and
 * a type name that is already registered (naming both files). Loading the same file twice is a
 * no-op. lib (may be NULL) receives the library descriptor, valid while the context lives. */
lb_status lb_context_load_plugin(lb_context *ctx, const char *path, const lb_library **lib,
                                 lb_diag *diag);

/* Set the plugin search path (directories separated by ':'; copied). NULL goes back to the
 * default, the LB_PLUGIN_PATH_ENV environment variable read when a library is looked up.
 * Returns LB_ERR_NOMEM or LB_OK. */
lb_status lb_context_set_plugin_path(lb_context *ctx, const char *dirs);

/* Allow a diagram's src= subsystem files from the folder dir and the folders below it, besides
 * the folder tree of the diagram itself (docs/security.md). Repeatable; a relative dir is taken
 * against the working directory of this call. LB_ERR_USAGE when dir is not an existing folder
 * (or holds a ':'), LB_ERR_NOMEM, or LB_OK. */
lb_status lb_context_allow_path(lb_context *ctx, const char *dir);

/* Make the library called name available: a no-op when a loaded plugin already has that file
 * stem or library name, else NAME.so is loaded from the first search-path directory holding it.
 * When it is nowhere, the message lists the directories searched. */
lb_status lb_context_use_library(lb_context *ctx, const char *name, const lb_library **lib,
                                 lb_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* LIMBER_PLUGIN_H */
