/*
 * limber block ABI.
 *
 * This header is the whole contract between the engine and a block type, built-in or plugin.
 * A block type is a static const lb_block_type descriptor: its name, declared ports and
 * parameters, and callbacks. The engine owns every byte of block state (continuous states x,
 * discrete states z, modes, zero-crossing values, work memory) and passes fresh pointers to it on
 * every call through lb_block; a block never caches those pointers between calls.
 *
 * Rules a block follows (checked by the conformance suite, see docs/plugin-guide.md):
 *  - output, derivatives and zero_crossings are pure: they may be called at trial points that
 *    are thrown away, so they never change z, mode or work; state changes only in update and
 *    event.
 *  - hot-path callbacks (output, derivatives, zero_crossings, update) never allocate, lock or
 *    print.
 *  - the feedthrough matrix is pre-filled with 1; a block lowers only the entries it can prove.
 *
 * Discontinuities (modes and zero crossings). A block whose output or derivative switches
 * between smooth pieces (a saturation, a relay) keeps the piece in an integer mode and declares
 * zero-crossing surfaces: continuous functions, computed by the pure zero_crossings(), whose
 * sign changes where the piece should change. output() and derivatives() use the mode only, so
 * between major steps the right-hand side is smooth. At every major step the engine calls
 * event() before output(), in sorted order, so the block can set its modes from its current
 * inputs; zc_dir says which surfaces were located crossing (and in which direction) when the
 * step ended on a crossing, and is all zero otherwise. Variable-step solvers locate crossings by
 * root finding and restart after an event; fixed-step solvers (and runs with
 * zero_crossings="off") only update modes at each major step.
 *
 * Structures start with struct_size and only ever grow at the end, so a plugin built against an
 * older header keeps working on a newer engine of the same ABI major version.
 */
#ifndef LIMBER_BLOCK_H
#define LIMBER_BLOCK_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define LB_ABI_VERSION_MAJOR 1
#define LB_ABI_VERSION_MINOR 2
#define LB_ABI_VERSION ((uint32_t)((LB_ABI_VERSION_MAJOR << 16) | LB_ABI_VERSION_MINOR))
#define LB_ABI_MAJOR(v) ((uint32_t)(v) >> 16)

/* One status enum for blocks and the public API, declared once with its descriptions.
 * Blocks return LB_OK, LB_DISCARD (the step is rejected and retried smaller) or LB_ERROR. */
#define LB_STATUS_LIST(X)                                                                          \
    X(LB_OK, 0, "ok")                                                                              \
    X(LB_DISCARD, 1, "step discarded, retry with a smaller step")                                  \
    X(LB_ERROR, 2, "block error")                                                                  \
    X(LB_ERR_NOMEM, 3, "out of memory")                                                            \
    X(LB_ERR_IO, 4, "input/output error")                                                          \
    X(LB_ERR_PARSE, 5, "syntax error")                                                             \
    X(LB_ERR_MODEL, 6, "invalid model")                                                            \
    X(LB_ERR_SOLVER, 7, "solver failure")                                                          \
    X(LB_ERR_USAGE, 8, "invalid argument")                                                         \
    X(LB_ERR_ABORTED, 9, "aborted by the caller")

typedef enum lb_status {
#define LB_STATUS_ENUM(name, value, text) name = value,
    LB_STATUS_LIST(LB_STATUS_ENUM)
#undef LB_STATUS_ENUM
} lb_status;

/* Log levels for lb_host.log. */
typedef enum lb_log_level {
    LB_LOG_ERROR = 0,
    LB_LOG_WARNING,
    LB_LOG_INFO,
    LB_LOG_DEBUG
} lb_log_level;

/* Sample-time kinds. */
typedef enum lb_sample_kind {
    LB_SAMPLE_CONTINUOUS = 0, /* evaluated at every solver evaluation */
    LB_SAMPLE_DISCRETE,       /* hits at offset + k * period */
    LB_SAMPLE_INHERITED,      /* takes the sample time of its inputs */
    LB_SAMPLE_CONSTANT        /* outputs computed once at init */
} lb_sample_kind;

typedef struct lb_sample_time {
    lb_sample_kind kind;
    double period; /* LB_SAMPLE_DISCRETE only, > 0 */
    double offset; /* LB_SAMPLE_DISCRETE only, 0 <= offset < period */
} lb_sample_time;

/* Parameter kinds. A real parameter is a matrix of doubles (a scalar is 1 x 1), stored row-major;
 * a string parameter is taken literally from the file (Sum signs, Fcn expressions). */
typedef enum lb_param_kind { LB_PARAM_REAL = 0, LB_PARAM_STRING } lb_param_kind;

typedef struct lb_param {
    lb_param_kind kind;
    int rows, cols;  /* LB_PARAM_REAL: shape; an empty matrix has rows * cols == 0 */
    const double *v; /* LB_PARAM_REAL: rows * cols values, row-major */
    const char *str; /* LB_PARAM_STRING: the text */
    int given;       /* 1 when the diagram set it, 0 when it is the descriptor's default */
} lb_param;

typedef struct lb_port_decl {
    const char *name;
    const char *doc;
} lb_port_decl;

typedef struct lb_param_decl {
    const char *name;
    lb_param_kind kind;
    /* Default as it would be written in a diagram (an expression for real parameters), or NULL
     * when the parameter is required. An empty string "" means "not given" for optional
     * parameters with no default value: the block sees rows * cols == 0 and given == 0. */
    const char *default_value;
    const char *doc;
} lb_param_decl;

/* Variadic port count: the block's setup decides n_in (or n_out); ports are named u1..un
 * (y1..yn), and a single port is also reachable as u (y). */
#define LB_PORTS_VARIADIC (-1)

struct lb_host;
struct lb_block_type;

/* Services the engine offers to blocks. Everything is optional to use; nothing is optional to
 * provide: the engine fills every field. */
typedef struct lb_expr_fn lb_expr_fn; /* a compiled scalar expression, engine-owned */

typedef struct lb_host {
    size_t struct_size;
    void *data; /* engine-private; pass back as the first argument */
    /* Log a message; the engine prefixes the block path and the diagram's file:line. Not for the
     * hot path (it may allocate). */
    void (*log)(void *data, lb_log_level level, const char *fmt, ...)
#if defined(__GNUC__)
        __attribute__((format(printf, 3, 4)))
#endif
        ;
    /* Compile a scalar expression once, at setup or init. Its variables are vars[i] (widths[i]
     * values each, packed one after another; widths NULL means all scalars; a vector variable is
     * indexed 1-based as u(2)), t (time), and the diagram parameters in the block's scope.
     * Returns NULL and logs a positioned error on failure. The engine frees it with the system. */
    lb_expr_fn *(*expr_compile)(void *data, const char *text, const char *const *vars,
                                const int *widths, int n_vars);
    /* Evaluate a compiled expression with the packed variable values; allocation-free. */
    double (*expr_eval)(const lb_expr_fn *fn, double t, const double *vars);
    /* Draw a standard-normal number from the block's own counter-based stream: the value depends
     * only on (the run seed, the block path, stream, index), so runs are reproducible and
     * snapshots need no generator state. */
    double (*randn)(void *data, uint64_t stream, uint64_t index);
    /* Resize the block's engine-owned auxiliary buffer (lb_block.aux) to bytes, keeping its
     * contents like realloc (new bytes are zero). For storage whose size is only known while
     * running, such as a delay's history. Only from init, update and event; returns the new
     * pointer (also stored in lb_block.aux), or NULL when out of memory (the old buffer stays).
     * The buffer is part of the run's state: snapshots include it. */
    void *(*aux_resize)(void *data, size_t bytes);
    /* ABI 1.2: the path of a file named in the block's parameters (a table file). A relative
     * name is taken relative to the folder of the diagram file that holds the block, as a
     * subsystem's src= is; an absolute name is kept. Writes the path into buf (size bytes) and
     * returns buf, or NULL when it does not fit. Outside any diagram file (a diagram given as
     * text, the conformance suite) a relative name stays relative to the current directory.
     * For setup and init; a block reads the file itself. Check struct_size before calling. */
    const char *(*resolve_path)(void *data, const char *name, char *buf, size_t size);
    /* ABI 1.2: memory from the engine's allocator (the lb_allocator the context was created
     * with), for a block's scratch and tables in setup and init, so the embedding program's
     * allocator and its out-of-memory tests reach the blocks too. alloc returns size zeroed
     * bytes, or NULL when out of memory (the block then fails: a run reports LB_ERR_NOMEM);
     * free gives back what alloc gave (NULL is a no-op). Not for the hot path. Check
     * struct_size before calling (lb_host_alloc in blockutil.h does). */
    void *(*alloc)(void *data, size_t size);
    void (*free)(void *data, void *p);
} lb_host;

/* The setup record: the engine fills the inputs (evaluated parameters, connected input widths),
 * the block fills the rest. setup may be called several times while widths propagate; an input
 * width of 0 means "not known yet" and the block then leaves what depends on it at 0. On the final
 * call (final == 1) every input width is known and the block must fix everything. */
typedef struct lb_setup {
    size_t struct_size;
    const struct lb_block_type *type;
    const lb_host *host;
    const lb_param *params; /* descriptor order, n_params of them */
    int n_params;
    int final;

    /* Ports. For fixed ports the counts come from the descriptor; a variadic block sets them.
     * The arrays have room for in_cap / out_cap ports: a block that needs more sets n_in / n_out
     * above the capacity and returns LB_OK; the engine grows the arrays and calls again. */
    int n_in, n_out;
    int in_cap, out_cap;
    /* In: the width of the signal connected to each input (0 = unknown yet). A block may replace
     * a width with the one it requires; the engine reports a mismatch naming both ends. */
    int *in_width;
    int *out_width; /* out: width of each output (0 = not known yet) */
    /* out: feedthrough[o * in_cap + i] = 1 when output o depends directly on input i (pre-filled
     * with 1). */
    unsigned char *feedthrough;

    int n_cstates;              /* continuous states */
    int n_dstates;              /* discrete states (doubles) */
    int n_zc;                   /* zero-crossing surfaces */
    int n_modes;                /* integer modes */
    size_t work_size;           /* bytes of engine-owned work memory, zeroed before init */
    lb_sample_time sample_time; /* default: continuous */
    /* Largest step a variable-step solver should take for this block to be accurate (e.g. a
     * transport delay's smallest delay); 0 = no limit. */
    double max_step;
} lb_setup;

/* The instance view passed to every run-time callback. Engine-owned; pointers are valid for the
 * duration of one call only. */
typedef struct lb_block {
    size_t struct_size;
    /* The fields every hot callback touches come first, so they share one cache line. */
    double t;
    const double *const *u; /* u[i]: input i, in_width[i] values */
    double *const *y;       /* y[o]: output o, out_width[o] values */
    double *x;              /* n_x continuous states (read-only except in init, update, event) */
    double *dx;             /* n_x derivatives, written by derivatives() */
    void *work;             /* work_size bytes */
    int n_x, n_in;

    double *z;  /* n_z discrete states */
    int *mode;  /* n_mode modes */
    double *zc; /* n_zc zero-crossing values, written by zero_crossings() */
    int n_z, n_zc, n_mode, n_out;
    const int *in_width, *out_width;
    size_t work_size;

    const struct lb_block_type *type;
    const lb_host *host;
    const char *path; /* flattened path, e.g. "airframe.plant" */
    const lb_param *params;
    int n_params;

    /* update/event: set to 1 when the block changed x (a reset) so a variable-step solver
     * restarts. */
    int x_changed;
    /* event: index of the surface that crossed, or -1 for a mode update at a major step. */
    int zc_index;
    /* init: 1 when the block is being restored from a snapshot (its state is already set). */
    int restoring;
    /* event: for each of the n_zc surfaces, +1 when it crossed rising, -1 falling, 0 not at all
     * (all 0 for a mode update at a major step without a located crossing). */
    const int *zc_dir;
    /* The engine-owned auxiliary buffer (see lb_host.aux_resize); NULL and 0 until resized. */
    void *aux;
    size_t aux_size;
    /* ABI 1.1: the time of the last major step, where the step now being taken started. It
     * equals t in init, update, event and at a major step's output(); at trial points inside a
     * step, and at output rows between steps, t > t_major. A block whose output jumps at times
     * it declares ("lb.time_events" in extensions.h) picks its piece from t_major: no solver
     * steps across such a time, so the piece chosen at the step's start holds until its end,
     * and no Runge-Kutta stage sees a value that only changes at the next major step. */
    double t_major;
    /* Room for fields of later minor versions; keeps the view a whole number of cache lines. */
    void *reserved[6];
} lb_block;

typedef lb_status (*lb_setup_fn)(lb_setup *s);
typedef lb_status (*lb_block_fn)(lb_block *b);
typedef void (*lb_terminate_fn)(lb_block *b);
typedef const void *(*lb_extension_fn)(const char *name);

typedef struct lb_block_type {
    size_t struct_size;
    uint32_t abi_version; /* LB_ABI_VERSION at build time */
    /* Type name. Built-in types have bare names ("Gain"); plugin types are namespaced
     * ("acme.FlexPanel"). */
    const char *name;
    uint32_t version;
    const char *doc; /* one paragraph, Markdown */

    const lb_port_decl *inputs;
    int n_inputs; /* or LB_PORTS_VARIADIC */
    const lb_port_decl *outputs;
    int n_outputs; /* or LB_PORTS_VARIADIC */
    const lb_param_decl *params;
    int n_params;

    lb_setup_fn setup;          /* required */
    lb_block_fn init;           /* initial states; may be NULL */
    lb_block_fn output;         /* computes the outputs; pure; may be NULL for sinks */
    lb_block_fn derivatives;    /* pure; required when n_cstates > 0 */
    lb_block_fn update;         /* discrete/major-step update; may be NULL */
    lb_block_fn zero_crossings; /* pure; required when n_zc > 0 */
    lb_block_fn event;          /* after a zero crossing or at a mode update; may be NULL */
    lb_terminate_fn terminate;  /* may be NULL; also called after a failed init */
    lb_extension_fn extension;  /* optional interfaces by name; may be NULL */
} lb_block_type;

/* A library of block types: what a plugin exports under LB_LIBRARY_SYMBOL, and how the built-in
 * blocks register themselves too. */
typedef struct lb_library {
    size_t struct_size;
    uint32_t abi_version;
    const char *name; /* namespace, e.g. "acme" */
    const lb_block_type *const *types;
    int n_types;
} lb_library;

#define LB_LIBRARY_SYMBOL "limber_library"

/* ---- optional interfaces, returned by lb_block_type.extension(name) ------------------------ */

/* "lb.output_derivatives": output and derivatives in one call (both pure). The engine uses it in
 * right-hand-side evaluations when every input of the block is final before the block's place
 * in the sorted order, which saves a call per block and stage; otherwise it calls output and
 * derivatives separately. The result must equal output() followed by derivatives(). */
#define LB_EXT_OUTPUT_DERIVATIVES "lb.output_derivatives"
typedef struct lb_ext_output_derivatives {
    size_t struct_size;
    lb_block_fn output_derivatives;
    /* Optional (may be NULL): the same for n blocks of this type at time t, in order: b[0]
     * first, and a later block may read what an earlier one wrote. The engine passes runs of
     * consecutive blocks of one type that are all eligible for the fused call; it does not set
     * b[k]->t (use t). */
    lb_status (*output_derivatives_n)(lb_block *const *b, int n, double t);
} lb_ext_output_derivatives;

/* Helpers for block authors: a designated initializer prefix for descriptors. */
#define LB_BLOCK_TYPE_HEADER .struct_size = sizeof(lb_block_type), .abi_version = LB_ABI_VERSION

#ifdef __cplusplus
}
#endif

#endif /* LIMBER_BLOCK_H */
