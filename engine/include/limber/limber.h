/*
 * limber public API.
 *
 * The life of a run: create a context (allocator, logger, block registry), load a model from a
 * file or a string (XML or JSON), compile it into a system (flattened, parameters evaluated,
 * shapes fixed, blocks sorted), then simulate the system with options, streaming results to a
 * sink. Every function that can fail returns an lb_status and, when given one, fills a
 * caller-owned lb_diag with the file, line, column, block path and message of the first error.
 *
 * Objects come in create/destroy pairs; destroying NULL is a no-op; whoever creates destroys.
 * There is no global state: two contexts never interact, and different contexts may be used
 * from different threads at once. A single context is not thread-safe.
 */
#ifndef LIMBER_H
#define LIMBER_H

#include <stdio.h>

#include "limber/block.h"

#ifdef __cplusplus
extern "C" {
#endif

#define LB_VERSION_STRING "0.1.0"

/* Describe a status code in words (static storage). */
const char *lb_status_str(lb_status st);

/* ---- diagnostics ------------------------------------------------------------------------ */

typedef struct lb_diag {
    lb_status status;
    char file[512];    /* "" when not from a file */
    int line, col;     /* 1-based; 0 when unknown */
    char pointer[256]; /* JSON pointer of the element, "" for XML */
    char path[256];    /* block path, "" when not about a block */
    char message[1024];
} lb_diag;

/* Clear a diagnostics record. */
void lb_diag_clear(lb_diag *d);
/* Format a diagnostic GCC-style ("file:line:col: error: block 'a.b': message") into buf. */
void lb_diag_format(const lb_diag *d, char *buf, size_t size);

/* ---- context ---------------------------------------------------------------------------- */

typedef struct lb_allocator {
    void *(*malloc)(void *user, size_t size);
    void *(*realloc)(void *user, void *ptr, size_t size);
    void (*free)(void *user, void *ptr);
    void *user;
} lb_allocator;

typedef void (*lb_log_fn)(void *user, lb_log_level level, const char *message);

typedef struct lb_context lb_context;

/* Create a context with the built-in block libraries registered. alloc may be NULL (the C
 * library's allocator is used); the allocator is copied. Returns NULL when out of memory. */
lb_context *lb_context_create(const lb_allocator *alloc);
void lb_context_destroy(lb_context *ctx);
/* Free a string or buffer the API returned (lb_model_write_string, lb_model_dump) with ctx's
 * allocator: the context of the model it came from, NULL for a model loaded without a context
 * (then it is the C library's free). NULL p is a no-op. */
void lb_free(lb_context *ctx, void *p);
/* Route messages (warnings, block logs) to fn; NULL silences them. Default: stderr. */
void lb_context_set_logger(lb_context *ctx, lb_log_fn fn, void *user);
/* Register a block library. The library is borrowed: it must outlive the context. Refuses an
 * ABI major mismatch, a short struct_size and duplicate type names (LB_ERR_MODEL). */
lb_status lb_context_register(lb_context *ctx, const lb_library *lib, const char *origin,
                              lb_diag *diag);
/* Look a block type up by name; NULL when unknown. */
const lb_block_type *lb_context_find_type(const lb_context *ctx, const char *name);
/* Iterate over registered types in registration order; NULL past the end. */
const lb_block_type *lb_context_type_at(const lb_context *ctx, int index);

/* ---- limits (budgets against hostile or mistaken diagrams; docs/limits.md) ------------- */

/* What one diagram may cost. A diagram is untrusted input: a small file can ask for an
 * exponential number of blocks (subsystems that include a file twice), hours of expression work
 * (ones(2048)*ones(2048)) or gigabytes of parameters and buffers. Each limit is checked before the
 * work it bounds where that can be predicted, and a refusal is LB_ERR_MODEL (exit 2 in the CLI)
 * naming the limit, its value and how to raise it. A value <= 0 or infinite means no limit. */
typedef struct lb_limits {
    size_t struct_size;
    double blocks;           /* blocks one compiled diagram instantiates */
    double expr_flops;       /* arithmetic operations of one expression's evaluation */
    double expr_flops_total; /* ... of all expressions of one compile together */
    double memory;           /* bytes: parameter values plus the buffers of one run */
    double output_bytes;     /* bytes of one run's output file, estimated before the run */
} lb_limits;

/* The defaults (docs/limits.md). */
void lb_limits_init(lb_limits *l);
/* Set one limit from "NAME=VALUE" (the CLI's --limit): NAME one of blocks, expr_flops,
 * expr_flops_total, memory, output_bytes; VALUE a number, "none" for no limit. LB_ERR_USAGE with
 * a message naming the valid names or the bad value. */
lb_status lb_limits_parse(lb_limits *l, const char *assignment, lb_diag *diag);
/* The limits compiles and runs in ctx obey (copied; a short struct_size keeps the defaults of
 * the fields it lacks). Until it is called, the defaults. */
void lb_context_set_limits(lb_context *ctx, const lb_limits *l);
void lb_context_get_limits(const lb_context *ctx, lb_limits *out);

/* ---- models (the format-neutral diagram tree) ------------------------------------------ */

typedef struct lb_model lb_model;

typedef enum lb_format { LB_FORMAT_AUTO = 0, LB_FORMAT_XML, LB_FORMAT_JSON } lb_format;

/* Load a diagram file. The format is taken from the extension (.xml, .json) or the content when
 * fmt is LB_FORMAT_AUTO. Subsystems with src= are loaded relative to the including file. */
lb_status lb_model_load(lb_context *ctx, const char *path, lb_format fmt, lb_model **out,
                        lb_diag *diag);
/* Load from a string; name is used in messages and to resolve src= relative to its folder. */
lb_status lb_model_load_string(lb_context *ctx, const char *text, size_t len, lb_format fmt,
                               const char *name, lb_model **out, lb_diag *diag);
/* Write a model to a file in the given format (not AUTO: taken from the extension). */
lb_status lb_model_save(const lb_model *m, const char *path, lb_format fmt, lb_diag *diag);
/* Write a model into a newly allocated string, allocated with the model's context allocator:
 * free with lb_free(ctx, p), ctx the context the model was loaded with. */
lb_status lb_model_write_string(const lb_model *m, lb_format fmt, char **out, lb_diag *diag);
/* A canonical text dump of the model (for comparing two models); free with lb_free(ctx, p),
 * ctx the context the model was loaded with. NULL when out of memory. */
char *lb_model_dump(const lb_model *m);
void lb_model_destroy(lb_model *m);
/* Set a top-level parameter to an expression; a name the diagram lacks is added. */
lb_status lb_model_set_param(lb_model *m, const char *name, const char *expr, lb_diag *diag);
/* Override a top-level parameter the diagram defines (the CLI's --set): a name it does not
 * define is refused (LB_ERR_USAGE) with the closest defined name suggested. */
lb_status lb_model_override_param(lb_model *m, const char *name, const char *expr, lb_diag *diag);
/* Remove every log entry (then lb_model_add_log chooses exactly what is logged). */
void lb_model_clear_logs(lb_model *m);
/* 1 when the diagram defines a top-level parameter of this name, else 0. */
int lb_model_has_param(const lb_model *m, const char *name);
/* Override a simulation setting (stop_time, solver, step, ...) with a value as text. */
lb_status lb_model_set_setting(lb_model *m, const char *name, const char *value, lb_diag *diag);
/* Add a log entry: signal is an endpoint (block.port or block path), name may be NULL. */
lb_status lb_model_add_log(lb_model *m, const char *signal, const char *name, lb_diag *diag);

/* ---- compiled systems ------------------------------------------------------------------ */

typedef struct lb_system lb_system;

/* Flatten, evaluate parameters, set up every block, check shapes, sort. The model is borrowed
 * for the life of the system. */
lb_status lb_system_compile(lb_context *ctx, const lb_model *m, lb_system **out, lb_diag *diag);
void lb_system_destroy(lb_system *sys);

/* Read-only introspection (limber check). */
int lb_system_block_count(const lb_system *sys);
typedef struct lb_block_info {
    const char *path;
    const char *type;
    int n_in, n_out;
    int n_cstates, n_dstates, n_zc, n_modes;
    lb_sample_time sample_time; /* resolved (never INHERITED) */
} lb_block_info;
lb_status lb_system_block_info(const lb_system *sys, int index, lb_block_info *info);
/* Execution order: the i-th entry of the sorted output-evaluation list (a block may appear
 * more than once when port-level feedthrough needs it). Returns -1 past the end. */
int lb_system_sorted_at(const lb_system *sys, int i);
int lb_system_state_count(const lb_system *sys);
/* The number of values in one output row (the logged signals' widths summed). A compiled
 * system's row always fits an int: the compiler refuses wider ones. */
int lb_system_logged_width(const lb_system *sys);

/* Algebraic loops (solved by Newton on their tear signals at every evaluation). */
typedef struct lb_loop_info {
    int n_blocks, n_tears, n_unknowns;
    const char *description; /* "a.y -> b.u (-> b.y), ..." (borrowed) */
} lb_loop_info;
int lb_system_loop_count(const lb_system *sys);
lb_status lb_system_loop_info(const lb_system *sys, int k, lb_loop_info *info);
/* Path of the i-th block of loop k (borrowed), NULL past the end. */
const char *lb_system_loop_block(const lb_system *sys, int k, int i);
/* Name of the i-th tear signal of loop k into buf; returns its width, -1 past the end. */
int lb_system_loop_tear(const lb_system *sys, int k, int i, char *buf, size_t size);

/* ---- snapshots ------------------------------------------------------------------------- */

/* A complete copy of a run's state at one instant: continuous and discrete states, modes,
 * work memory, auxiliary buffers (delay histories), held signals and solver warm starts. A
 * snapshot is taken just before the major step at its time; resuming from it repeats that
 * major step and continues. */
typedef struct lb_snapshot lb_snapshot;

double lb_snapshot_time(const lb_snapshot *s);
/* Deep copy; NULL when out of memory. */
lb_snapshot *lb_snapshot_copy(const lb_snapshot *s);
void lb_snapshot_destroy(lb_snapshot *s);

/* ---- simulation ------------------------------------------------------------------------ */

/* Settings; NAN (what lb_sim_options_init sets) means "take it from the diagram, else the
 * default". */
typedef struct lb_sim_options {
    size_t struct_size;
    double start_time;
    double stop_time;
    /* euler, heun, rk4, dopri5, bdf, bdf-dq, adams, adams-fixed; NULL = diagram's */
    const char *solver;
    double step;
    double rtol, atol;
    double max_step;
    double output_step;
    int zero_crossings; /* -1: the diagram's setting; 0 off; 1 on */
    /* Snapshots: the run stops exactly at each of snapshot_times (sorted or not) and, when
     * snapshot_every > 0, at every multiple of it from the start time, and hands a snapshot to
     * on_snapshot (borrowed for the call: copy it to keep it). A non-zero return aborts. */
    const double *snapshot_times;
    int n_snapshot_times;
    double snapshot_every;
    int (*on_snapshot)(void *user, const lb_snapshot *snap);
    void *snapshot_user;
    /* Start from this snapshot (of this system) instead of the start time. */
    const lb_snapshot *resume;
    /* Seed of the noise sources; a negative value takes the diagram's (default 1). Runs with
     * the same seed draw the same numbers; Monte Carlo runs vary it. */
    double seed;
    /* Add inject_value to the signal named inject_signal (block.port, a block, or a subsystem
     * port) wherever it is used, for the whole run: a small step for comparing a linear model
     * with the diagram. NULL: none. */
    const char *inject_signal;
    double inject_value;
    /* How messages name where these settings came from when one is refused: "the command
     * line" for the tools. NULL: "the caller's options". A setting the caller gives is checked
     * like the file's (finite; positive steps, tolerances and output step; max_step >= 0; stop
     * after start) and refused with its name, its value and this origin. */
    const char *origin;
    /* Growth watchdog: stop the run (LB_ERR_SOLVER, naming the block, the state or output and
     * the time) when a continuous or discrete state or a block output exceeds max_abs in
     * magnitude at a major step. NAN: the diagram's setting max_abs, else none (only non-finite
     * values stop a run). */
    double max_abs;
} lb_sim_options;

void lb_sim_options_init(lb_sim_options *o);

/* Where results go. names/widths describe the logged signals; row gets their values flattened
 * (widths summed) at each output instant. A callback returning non-zero aborts the run with
 * LB_ERR_ABORTED. Any callback may be NULL. */
typedef struct lb_sink {
    void *user;
    int (*begin)(void *user, int n_signals, const char *const *names, const int *widths);
    int (*row)(void *user, double t, const double *values, int n_values);
    int (*end)(void *user, lb_status status);
} lb_sink;

typedef struct lb_sim_stats {
    long steps, rejected_steps, rhs_evals, output_rows, sample_hits;
    long events;                  /* located zero crossings */
    long loop_solves, loop_iters; /* algebraic-loop Newton solves and their iterations */
    long loop_iters_max;
    double wall_time;
} lb_sim_stats;

/* The settings a run with opts would use: opts merged over the diagram's <simulation> and the
 * defaults (solver points at a static name; max_step the effective bound; step NAN for
 * variable-step solvers). For records of a run. Returns an error for settings a run refuses. */
lb_status lb_system_effective_options(const lb_system *sys, const lb_sim_options *opts,
                                      lb_sim_options *out, lb_diag *diag);

/* Refuse a run whose output would exceed the context's output_bytes limit, estimated as rows x
 * (logged values + 1 for the time) x bytes_per_value (the longest a number can be written in the
 * caller's format, with its separator), or whose solver's memory (with the structure of its
 * Jacobian) would pass the memory limit. LB_OK, LB_ERR_MODEL/LB_ERR_USAGE for settings a run
 * refuses (as lb_system_effective_options), or LB_ERR_MODEL naming the limit. */
lb_status lb_system_check_output(const lb_system *sys, const lb_sim_options *opts,
                                 double bytes_per_value, lb_diag *diag);

/* Run the compiled system from start to stop time, streaming rows to sink. On a solver failure
 * returns LB_ERR_SOLVER with the time and reason in diag; rows already delivered stay valid.
 * The system is not changed: everything a run changes (states, work memory, diagnostics,
 * expression programs, solver and loop memory) belongs to the run, which lives only during
 * this call. Re-entrant: several threads may simulate one system at once, each with its own
 * sink, stats and diag (the context's allocator and log callback must then be thread-safe, as
 * the defaults are). */
lb_status lb_system_simulate(const lb_system *sys, const lb_sim_options *opts, const lb_sink *sink,
                             lb_sim_stats *stats, lb_diag *diag);

/* ---- trajectories (snapshot files) ----------------------------------------------------- */

/* A trajectory file holds snapshots of one compiled model (format: docs/trajectory.md). The
 * header carries the limber version, the model hash and the state layout with names. */
typedef struct lb_trajectory lb_trajectory;

/* A 64-bit hash of the compiled model (blocks, types, parameters, connections, layout). */
unsigned long long lb_system_hash(const lb_system *sys);
/* Open a trajectory file for writing (truncates). */
lb_status lb_trajectory_create(const lb_system *sys, const char *path, lb_trajectory **out,
                               lb_diag *diag);
/* Append a snapshot and flush it, so a failed run keeps a valid file of what it stored. */
lb_status lb_trajectory_append(lb_trajectory *tr, const lb_snapshot *snap, lb_diag *diag);
lb_status lb_trajectory_close(lb_trajectory *tr, lb_diag *diag);
/* Read every snapshot of a file written for sys; refuses a file of another model or version.
 * *snaps is an array of *n snapshots owned by the caller: lb_snapshot_destroy each, and free the
 * array with lb_free(ctx, *snaps), ctx being the context sys was compiled in (the array comes
 * from its allocator). A snapshot keeps a copy of that allocator, so the allocator's user data
 * must outlive the snapshots. */
lb_status lb_trajectory_load(const lb_system *sys, const char *path, lb_snapshot ***snaps, int *n,
                             lb_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* LIMBER_H */
