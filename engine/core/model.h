/*
 * The format-neutral diagram tree (internal).
 *
 * The readers in engine/io build it, the writers print it, the compiler flattens it. It keeps
 * everything as written: parameter values are expression text (a JSON number becomes its text,
 * a JSON array "[a, b; c, d]"), and every element carries its source location so errors can
 * point at it. All strings are owned by the tree and freed by lb__model_free.
 *
 * Memory: the whole tree (strings, arrays, locations, the name indices) comes from the model's
 * context allocator (m->ctx), so the readers, the CLI's edits and lb__model_free all pass that
 * context to the helpers below; a NULL context means the C library's allocator (a model loaded
 * without a context, a lin.json set made without one).
 */
#ifndef LIMBER_CORE_MODEL_H
#define LIMBER_CORE_MODEL_H

#include "engine/core/names.h"
#include "limber/limber.h"

#define LB_SCHEMA_VERSION 1

/* Where an element was written. file is shared (owned by the model's file list). */
typedef struct lb_loc {
    const char *file;
    int line, col;
    char *pointer; /* JSON pointer ("/blocks/ctrl/params/num"), NULL for XML */
} lb_loc;

/* name = value, as written. Used for parameter definitions, block parameters, overrides and
 * simulation settings. */
typedef struct lb_mparam {
    char *name;
    char *value; /* expression text, or literal text for string-kind parameters */
    lb_loc loc;
} lb_mparam;

typedef struct lb_mport {
    char *name;
    lb_loc loc;
} lb_mport;

typedef struct lb_mconn {
    char *from;
    char **to; /* fan-out: n_to endpoints */
    int n_to;
    lb_loc loc;
} lb_mconn;

typedef struct lb_msys lb_msys;

typedef struct lb_mblock {
    char *name;
    char *type;        /* block type name; "subsystem" for subsystems */
    lb_mparam *params; /* for blocks: parameter values; for subsystems: parameter overrides */
    int n_params;
    lb_loc loc;
    lb_msys *sys; /* subsystem contents (inline or loaded from src), NULL for plain blocks */
    char *src;    /* subsystem file as written in the diagram, NULL when inline */
} lb_mblock;

struct lb_msys {
    lb_mparam *defs; /* <parameters>: this scope's parameter definitions, in file order */
    int n_defs;
    lb_mport *inports;
    int n_inports;
    lb_mport *outports;
    int n_outports;
    lb_mblock *blocks;
    int n_blocks;
    lb_mconn *conns;
    int n_conns;
    const char *file; /* file this scope was read from */
    /* lb__mblock_find's index of blocks[0..n_indexed) by name, and lb__mdef_find's and
     * lb__mport_taken's of defs and ports, each grown on demand. */
    lb_names block_names;
    int n_indexed;
    lb_names def_names;
    int n_defs_indexed;
    lb_names port_names;
    int n_in_indexed, n_out_indexed;
};

/* A plugin library the diagram uses (<use library="acme.flex"/>, JSON "use": [...]). Only a
 * library name: it is resolved on the plugin search path, never as a path from the file.
 * included is 1 when it was written in a file used through src= (not written back with the
 * root diagram). */
typedef struct lb_muse {
    char *library;
    lb_loc loc;
    int included;
} lb_muse;

typedef struct lb_mlog {
    char *signal;
    char *name; /* NULL: the signal text is the name */
    char *unit; /* NULL: none given (a label for plots, "rad", "m/s"; never converted) */
    lb_loc loc;
} lb_mlog;

struct lb_model {
    lb_context *ctx;
    char *name;
    int schema;
    lb_loc loc;
    lb_msys root;
    lb_mparam *settings; /* <simulation> attributes, in file order */
    int n_settings;
    lb_loc settings_loc;
    lb_mlog *logs;
    int n_logs;
    char **files; /* every file read (the root first), owned here; lb_loc.file points in */
    int n_files;
    lb_muse *uses; /* plugin libraries, in file order */
    int n_uses;
};

/* Memory of ctx, or of the C library when ctx is NULL: lb__mem_alloc's and lb__mem_calloc's
 * are zeroed; all return NULL when out of memory (lb__mem_free of NULL is a no-op). */
void *lb__mem_alloc(lb_context *ctx, size_t size);
void *lb__mem_realloc(lb_context *ctx, void *p, size_t size);
void *lb__mem_calloc(lb_context *ctx, size_t count, size_t size); /* count * size checked */
void lb__mem_free(lb_context *ctx, void *p);
/* Copies in ctx's memory; NULL when s is NULL or out of memory. */
char *lb__strdup(lb_context *ctx, const char *s);
char *lb__strndup(lb_context *ctx, const char *s, size_t n);
/* Append an element to a growable array in ctx's memory; returns a pointer to the new zeroed
 * slot or NULL (the array is unchanged then). */
void *lb__array_push(lb_context *ctx, void *arrayp, int *count, size_t elem_size);
/* An empty scope whose name indices use ctx's memory (lb__msys_init for one embedded in
 * another object, lb__msys_new for a subsystem's own; NULL when out of memory). */
void lb__msys_init(lb_msys *s, lb_context *ctx);
lb_msys *lb__msys_new(lb_context *ctx);
/* Record a file name in the model and return the stored copy (NULL when out of memory). */
const char *lb__model_add_file(lb_model *m, const char *path);
void lb__model_free(lb_model *m);
void lb__msys_free(lb_context *ctx, lb_msys *s);
/* Fill a diagnostic from a location. */
void lb__diag_at(lb_diag *d, lb_status st, const lb_loc *loc, const char *path, const char *fmt,
                 ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;

/* ---- added by the io module ----------------------------------------------------------- */

/* A string the API returns: text (len bytes from a stdio memory stream, the C library's) copied
 * into ctx's memory, so the caller frees it with lb_free(ctx, p). text is freed either way;
 * NULL when text is NULL or out of memory. (engine/io/load.c) */
char *lb__model_string(lb_context *ctx, char *text, size_t len);

/* lb__model_free frees the whole model including m (NULL is a no-op); lb__msys_free frees what
 * s holds but not s itself (the root scope is embedded in the model). */

/* Record a used library (the reader's <use>); returns LB_ERR_NOMEM or LB_OK. loc is taken over
 * (its pointer is owned by the entry afterwards). */
lb_status lb__model_add_use(lb_model *m, const char *library, const lb_loc *loc, int included);

/* Index of the parameter called name in p[0..n), or -1. */
int lb__mparam_find(const lb_mparam *p, int n, const char *name);
/* Index of the block called name in s, or -1 (the first one when a name repeats). Keeps an
 * index in s that takes in blocks appended since the last call, so a reader that checks every
 * new name stays linear. */
int lb__mblock_find(lb_msys *s, const char *name);
/* Index of the <parameters> definition called name in s, or -1 (the first one when a name
 * repeats), through an index kept like lb__mblock_find's. */
int lb__mdef_find(lb_msys *s, const char *name);
/* 1 when s has an inport or an outport called name (they share one namespace), else 0. */
int lb__mport_taken(lb_msys *s, const char *name);
/* Free the strings a location owns (the pointer) and clear it. */
void lb__loc_free(lb_context *ctx, lb_loc *loc);

/* Simulation settings a diagram may set, as one line for messages ("stop_time, start_time,
 * ..."), and a check of one name against it. */
const char *lb__setting_names(void);
int lb__setting_known(const char *name);
/* "; did you mean 'stop_time'?" for a misspelled setting, or "" (see suggest.h); returns buf. */
const char *lb__setting_suggest(char *buf, size_t size, const char *name);

/* Shortest text ("%.15g", "%.16g" or "%.17g") that reads back as exactly v. */
void lb__number_format(double v, char *buf, size_t size);
/* When text is a plain decimal number literal ("2", "-1.5", "1e-3": no blanks, no names, finite)
 * write its canonical shortest form into buf and return 1; otherwise return 0. Lets the dump
 * and the JSON writer treat "1e-3" and 0.001 as the same value. */
int lb__number_canon(const char *text, char *buf, size_t size);

#endif /* LIMBER_CORE_MODEL_H */
