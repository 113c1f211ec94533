/*
 * Engine internals shared by the compiler (scope.c, flatten.c, compile.c, sort.c) and the run
 * loop (sim.c). Nothing here is public: tools and blocks see limber.h and block.h only.
 */
#ifndef LIMBER_CORE_ENGINE_H
#define LIMBER_CORE_ENGINE_H

#include <stddef.h>
#include <stdint.h>

#include "engine/core/model.h"
#include "engine/core/names.h"
#include "engine/expr/expr.h"
#include "limber/limber.h"

/* ---- context -------------------------------------------------------------------------- */

typedef struct lb_type_entry {
    const lb_block_type *type;
    const char *origin; /* library file or "built-in" */
} lb_type_entry;

struct lb_plugins; /* engine/plugin: loaded shared objects and the search path */

struct lb_context {
    lb_allocator alloc;
    lb_log_fn log;
    void *log_user;
    lb_type_entry *types;
    int n_types, cap_types;
    struct lb_plugins *plugins; /* NULL until a plugin is loaded */
    lb_limits limits;           /* struct_size 0: the defaults (budget.c) */
    struct lb_budget *budget;   /* the compile going on in this context, else NULL */
};

/* engine/plugin/loader.c: unload every plugin (after the registry no longer needs them). */
void lb__plugins_free(lb_context *ctx);

void *lb__alloc(lb_context *ctx, size_t size); /* zeroed; NULL when out of memory */
void *lb__realloc(lb_context *ctx, void *p, size_t size);
void lb__free(lb_context *ctx, void *p);
/* The same with an allocator of its own (objects that may outlive their context: snapshots). */
void *lb__alloc_with(const lb_allocator *a, size_t size); /* zeroed */
/* The C library's allocator (for callers without a context: the single-block runner). */
const lb_allocator *lb__std_allocator(void);
void lb__free_with(const lb_allocator *a, void *p);
/* A copy of s from the context's allocator (NULL when out of memory or s is NULL). */
char *lb__ctx_strdup(lb_context *ctx, const char *s);
void lb__ctx_log(lb_context *ctx, lb_log_level level, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* ---- parameter scopes (scope.c) ------------------------------------------------------- */

typedef struct lb_scope lb_scope;

typedef struct lb_pdef {
    const lb_mparam *def;      /* the definition in <parameters> */
    const lb_mparam *override; /* a parent's <param> override or --set, may be NULL */
    lb_scope *override_scope;  /* where the override expression is evaluated */
    lb_value value;
    int state;               /* 0 not evaluated, 1 being evaluated, 2 done */
    struct lb_pdef *waiting; /* while being evaluated: the definition it is looking up */
    struct lb_scope *owner;
} lb_pdef;

struct lb_scope {
    lb_scope *parent;
    char *path; /* "" for the root, "airframe" for a subsystem */
    lb_pdef *defs;
    int n_defs;
    lb_names index; /* definition name -> index in defs (the last definition of a name) */
};

/* Evaluation errors go to diag; cycles are reported with their members. */
lb_scope *lb__scope_create(lb_context *ctx, lb_scope *parent, const char *path, const lb_msys *sys);
void lb__scope_destroy(lb_context *ctx, lb_scope *s);
/* Attach overrides (the <param> children of a subsystem element), evaluated in `outer`. */
lb_status lb__scope_override(lb_scope *s, const lb_mblock *sub, lb_scope *outer, lb_diag *diag);
/* Evaluate every definition (so unused ones are checked too). */
lb_status lb__scope_eval_all(lb_scope *s, lb_diag *diag);
/* Evaluate an expression text written at loc in scope s. what names it in messages
 * ("parameter 'den'"). out is caller-owned. */
lb_status lb__scope_eval_text(lb_scope *s, const char *text, const lb_loc *loc, const char *path,
                              const char *what, lb_value *out, lb_diag *diag);
/* Lookup callback for expression evaluation without dependency tracking (run time). */
int lb__scope_lookup(void *scope, const char *name, const lb_value **out);

/* ---- compiled system ------------------------------------------------------------------ */

/* A signal source: block instance and output port. */
typedef struct lb_src {
    int blk, port;
} lb_src;

struct lb_inst;

/* What a block's host services need to know: the instance, and the run while one is going
 * (NULL at compile time). */
typedef struct lb_hostctx {
    struct lb_inst *in;
    struct lb_run *run;
    int blk;
} lb_hostctx;

typedef struct lb_inst {
    char *path;
    const lb_block_type *type;
    const lb_mblock *mb; /* where it is written (location) */
    lb_scope *scope;     /* enclosing scope (for Fcn expressions) */
    lb_param *params;    /* n_params = type->n_params */
    lb_value *pvals;     /* storage behind params */
    int n_in, n_out;
    int *in_width, *out_width;
    unsigned char *ft; /* n_out x n_in */
    lb_src *in_src;    /* driver of each input */
    int n_x, n_z, n_zc, n_mode;
    size_t work_size;
    lb_sample_time st; /* resolved */
    double max_step;   /* setup's hint, 0 = none */
    int rate;          /* discrete rate index, or LB_RATE_CONT / LB_RATE_CONST */
    size_t *y_off;     /* offset of each output in the signal arena */
    size_t x_off, z_off, zc_off, mode_off, work_off;
    lb_host host; /* compile-time services (setup) */
    lb_hostctx hctx;
    struct lb_system *sys;
} lb_inst;

#define LB_RATE_CONT (-1)
#define LB_RATE_CONST (-2)

typedef struct lb_rate {
    double period, offset;
} lb_rate;

/* An algebraic loop: a strongly connected component of the port-level feedthrough graph,
 * solved by Newton on its tear signals. Inside the loop, inputs driven by a tear signal read
 * the guess (a buffer of the run, not the signal itself); one evaluation pass calls the blocks
 * of step_blk in order, after which the tear signals hold the values computed from the guess. */
typedef struct lb_loop {
    int n_blocks;
    int *blocks; /* distinct blocks, in path order */
    int n_steps;
    int *step_blk;
    int n_tear;
    lb_src *tear;
    int *tear_pos; /* offset of each tear in the unknown vector */
    int width;     /* number of unknowns */
    int rate;
    char *desc; /* "a.y -> b.u (-> b.y), ..." for messages */
} lb_loop;

/* A subsystem port's name ("airframe.theta") and the block output behind it. */
typedef struct lb_alias {
    char *name;
    lb_src src;
} lb_alias;

typedef struct lb_logsig {
    char *name;
    lb_src src;
    int width;
} lb_logsig;

typedef struct lb_settings {
    double start_time, stop_time, step, rtol, atol, max_step, output_step;
    char solver[32];
    int zero_crossings; /* 1: variable-step solvers locate crossings (default) */
    int loops_allowed;  /* 0: algebraic_loops="error" */
    double loop_rtol, loop_atol;
    int loop_max_iter;
    double seed;    /* the noise sources' seed (a whole number) */
    double max_abs; /* the growth watchdog's bound; 0: none */
} lb_settings;

struct lb_system {
    lb_context *ctx;
    const lb_model *model;
    lb_scope **scopes;
    int n_scopes;
    lb_inst *insts;
    int n_insts;
    int *order; /* emission list: block index, or -(k + 1) for loop k; a block may repeat */
    int n_order;
    lb_loop *loops;
    int n_loops;
    lb_rate *rates;
    int n_rates;
    size_t n_signals, n_x, n_z, n_zc, n_mode, work_bytes;
    /* Bytes of the parameters, one run's buffers and the loops' Newton memory (check_memory):
     * where a run's count against the memory limit starts. */
    size_t mem_bytes;
    lb_logsig *logs;
    int n_logs;
    lb_alias *aliases;
    int n_aliases;
    lb_settings settings;
    lb_expr_prog **progs; /* compiled Fcn expressions, freed with the system */
    int n_progs, cap_progs;
    lb_diag *diag; /* where host->log errors go while compiling/running */
    uint64_t hash; /* of the compiled model: what snapshots and trajectories are checked by */
    lb_names block_index; /* block path -> index in insts */
    lb_names alias_index; /* subsystem port name -> index in aliases */
    int *sorted;          /* the blocks of order[] without loop entries (lb_system_sorted_at) */
    int n_sorted;
};

/* setup_call.c: call t->setup with scratch port arrays of n_in/n_out ports holding the widths
 * known so far (in_w/out_w NULL: all unknown; the arrays from alloc, NULL: the C library's),
 * feedthrough pre-filled with 1, growing them when the block asks for more ports. LB_OK: *s holds
 * the answer and owns its arrays until lb__setup_free. Otherwise the block's status, LB_ERR_NOMEM,
 * or LB_ERR_USAGE when it keeps asking for more ports (the arrays are then freed). */
lb_status lb__setup_call(const lb_allocator *alloc, const lb_block_type *t, const lb_host *host,
                         const lb_param *params, int final, int n_in, int n_out, const int *in_w,
                         const int *out_w, lb_setup *s);
void lb__setup_free(const lb_allocator *alloc, lb_setup *s);

/* Call a block's setup. final == 0 is the probe (port counts from parameters alone, widths may
 * be unknown); results are copied into the instance. */
lb_status lb__inst_setup(lb_system *sys, int idx, int final, lb_diag *diag);
/* Find a port by name; returns its index or -1. */
int lb__port_find(const lb_inst *in, int input, const char *name);

/* A signal by name: a subsystem port ("airframe.theta"), a block output ("plant.y"), or a
 * block with a single output ("plant"). Returns 0 and fills out, or -1. */
int lb__find_signal(const lb_system *sys, const char *name, lb_src *out);

/* Phases of lb_system_compile. */
lb_status lb__flatten(lb_system *sys, lb_diag *diag);
lb_status lb__sort(lb_system *sys, lb_diag *diag);
/* Host services for a block instance: fills h with data = c. */
void lb__host_init(lb_host *h, lb_hostctx *c);
/* sim.c: the noise seed of a run. */
uint64_t lb__run_seed(const struct lb_run *run);
/* sim.c: resize a block's auxiliary buffer in the current run. */
void *lb__run_aux_resize(struct lb_run *run, int blk, size_t bytes);
/* The diagnostic record of the run (errors blocks log while it runs go there, not into the
 * system, which a run never changes). */
lb_diag *lb__run_diag(const struct lb_run *run);
/* Keep an expression program compiled while running (a block's init); freed with the run. */
lb_status lb__run_keep_prog(struct lb_run *run, lb_expr_prog *prog);
/* Report an error about a block instance at its source location. */
void lb__inst_error(const lb_inst *in, lb_diag *diag, lb_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
/* Port name for messages: "u", "u2", or the declared name. Writes into buf. */
const char *lb__port_name(const lb_inst *in, int input, int port, char *buf, size_t size);

#endif /* LIMBER_CORE_ENGINE_H */
