/*
 * Optional block interfaces reached through lb_block_type.extension(name).
 *
 * A block type that offers an interface returns a pointer to a static const struct for its
 * name, and NULL for every name it does not know (the engine asks for names it may not offer).
 * Each struct starts with struct_size and only grows at the end, like the descriptors in
 * block.h: a caller reads a field only when struct_size covers it.
 *
 * Names are namespaced: "lb." names are defined here; a plugin may define its own under its
 * namespace ("acme.something") for its own tools.
 */
#ifndef LIMBER_EXTENSIONS_H
#define LIMBER_EXTENSIONS_H

#include "limber/block.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- "lb.jacobian": exact first derivatives ----------------------------------------------
 *
 * With n = n_x states, m = the sum of the input widths and p = the sum of the output widths
 * (inputs and outputs packed in port order, as the linearizer packs them), jacobian() writes,
 * at the time, states and inputs in b:
 *   dfdx  n x n   d(dx_i)/d(x_j)       dfdu  n x m   d(dx_i)/d(u_j)
 *   dydx  p x n   d(y_i)/d(x_j)        dydu  p x m   d(y_i)/d(u_j)
 * all row-major. Any pointer may be NULL (that block is not wanted). It follows the rules of
 * derivatives(): pure, no allocation, returns LB_OK or LB_ERROR. The conformance suite compares
 * it with central differences of derivatives() and output(). */
#define LB_EXT_JACOBIAN "lb.jacobian"

typedef struct lb_ext_jacobian {
    size_t struct_size; /* sizeof(lb_ext_jacobian) at build time */
    lb_status (*jacobian)(lb_block *b, double *dfdx, double *dfdu, double *dydx, double *dydu);
} lb_ext_jacobian;

/* ---- "lb.example": parameter values for the conformance suite ----------------------------
 *
 * A block type whose parameters have no defaults (required parameters) gives example values
 * here so the conformance suite can run it: params holds n_params name/value pairs,
 * params[2k] the name and params[2k+1] the value as a diagram would write it. */
#define LB_EXT_EXAMPLE "lb.example"

typedef struct lb_ext_example {
    size_t struct_size;
    const char *const *params;
    int n_params; /* pairs */
} lb_ext_example;

/* ---- "lb.linear_model": a block's own linear model for the linearizer --------------------
 *
 * For blocks whose linearization is not the Jacobian of their states, above all delays,
 * modelled by a Pade approximant with states of its own. order() gives the number of states n
 * of the linear model for the requested Pade order; model() writes, at the operating point in
 * b, A (n x n), B (n x m), C (p x n), D (p x m), row-major, with m and p the packed input and
 * output widths as for "lb.jacobian". The model's states start at zero deviation. */
#define LB_EXT_LINEAR_MODEL "lb.linear_model"

typedef struct lb_ext_linear_model {
    size_t struct_size;
    int (*order)(const lb_block *b, int pade_order);
    lb_status (*model)(lb_block *b, int pade_order, double *A, double *B, double *C, double *D);
    const char *method; /* what the linearizer records, e.g. "pade" */
} lb_ext_linear_model;

/* ---- "lb.time_events": discontinuities known in advance ---------------------------------
 *
 * A block whose output (or derivative) is discontinuous at times it can name beforehand (a
 * step time, a pulse edge, a breakpoint of a time table, a recorded jump arriving at the end of
 * a delay line) returns the first such time strictly after t from next_event(), or INFINITY
 * when there is none. The engine asks at every major step (so the answer may change after an
 * update, as a delay records new jumps) and lands every solver exactly on the earliest one:
 * variable-step solvers stop there and restart, fixed-step solvers shorten the step that would
 * cross it and then continue on their grid. At the major step on an event the block's output()
 * sees t == t_major and gives the value from the event on; inside the step before it, t >
 * t_major and the block gives the value before (it chooses its piece from lb_block.t_major). So
 * a Step integrates exactly with every solver. next_event is pure and allocation-free. */
#define LB_EXT_TIME_EVENTS "lb.time_events"

typedef struct lb_ext_time_events {
    size_t struct_size;
    double (*next_event)(const lb_block *b, double t);
} lb_ext_time_events;

/* ---- "lb.mode_function": modes that are a function of the inputs --------------------------
 *
 * For a block whose event() only sets its modes from its current inputs (and from its modes
 * themselves, for memory such as a relay's), and changes nothing else (no x, z, work or aux):
 * select() is that function. At output rows between major steps the engine calls select()
 * before output(), on a scratch copy of the modes that it discards afterwards, so every row
 * shows the block's true function of its inputs (a saturation never passes its limits). When
 * the output is continuous across a change of mode (continuous = 1: a saturation, a dead zone,
 * an absolute value) and zero crossings are not located (fixed-step solvers, zero_crossings=
 * "off"), it does so at every trial point too, so the solver integrates the true function and an
 * adaptive one resolves the kink by its error control. A block whose output jumps (a sign, a
 * relay, a switch) keeps its modes frozen between major steps there instead: an adaptive
 * solver cannot pass a jump inside a step, and the jump then happens at the next major step.
 * Committed modes change only at major steps, in event(). */
#define LB_EXT_MODE_FUNCTION "lb.mode_function"

typedef struct lb_ext_mode_function {
    size_t struct_size;
    lb_block_fn select;
    int continuous; /* 1: the output is continuous where the modes change */
} lb_ext_mode_function;

/* ---- "lb.history": blocks that record their input (delay lines) ---------------------------
 *
 * A delay line keeps its input's past and must know where that past jumps, so it never
 * interpolates across a jump. At a major step where the input may be discontinuous (a sample
 * hit, a time event, a located zero crossing) the engine first evaluates the diagram at the
 * left limit (t_major still the previous major step) and calls record(b, -1): b->u holds the
 * values just before t. After the major step, when an update reset continuous states at t, it
 * evaluates again and calls record(b, +1) with the values just after. The block's own update()
 * records the value at every major step as usual. record may change the block's aux buffer
 * (lb_host.aux_resize) and nothing else; it is called only at accepted major steps. */
#define LB_EXT_HISTORY "lb.history"

typedef struct lb_ext_history {
    size_t struct_size;
    lb_status (*record)(lb_block *b, int side);
} lb_ext_history;

/* ---- "lb.packed": one kernel call for many blocks of one type -----------------------------
 *
 * In right-hand-side evaluations the engine calls output() and derivatives() of every
 * continuous block. A type with many small instances in a diagram (a transfer function, a
 * gain) can offer kernels that do that for a whole group of its blocks in one call, over data
 * the engine lays out flat: no lb_block views, no per-block pointers. The engine groups blocks
 * of one type that plan() puts in the same kernel, and hands the kernel
 *   - integer offsets into the run's arenas: input i of block k starts at
 *     sig[u_off[i * n + k]] (in_width[i] values, contiguous), output o at sig[y_off[o * n + k]],
 *     the states at x[x_off[k]] and the derivatives at dx[x_off[k]] (n_x values each);
 *   - the values each block packed for the kernel, structure of arrays: value j of block k is
 *     param[j * n + k].
 * Kernels follow the rules of output() and derivatives(): pure, no allocation, LB_OK or
 * LB_ERROR / LB_DISCARD (the engine then calls the blocks' own callbacks one by one to name
 * the block that failed).
 *
 * The engine may compute the outputs of a block whose outputs depend on no input (no
 * feedthrough) earlier than its place in the sorted order, and calls derivatives of a group
 * only once every input of the group is final. Blocks inside algebraic loops, and blocks whose
 * output receives an injection, are always called the ordinary way.
 *
 *   plan(b, &pl)  before init, for each block: return LB_OK and set pl.kernel (>= 0, the type's
 *                 own numbering; blocks of one type share a call only when their kernel, n_param,
 *                 port counts and state counts agree, so the kernel may rely on whatever shape
 *                 its number stands for) and pl.n_param (values per block); any other status
 *                 means "call this block the ordinary way". Reads parameters, widths and
 *                 counts only.
 *   pack(b, param, stride)  after init: write the block's n_param values, value j at
 *                 param[j * stride]. They must not change while the run goes on (a type whose
 *                 run-time data change after init does not offer this interface).
 *   output(p)     the outputs of the n blocks, block 0 first: block k may read an output of a
 *                 block j < k of the same call, written by this call.
 *   derivatives(p)  the derivatives of the n blocks (required when the blocks have states).
 *   output_derivatives(p)  optional: exactly output(p) followed by derivatives(p). When
 *                 p->ordered is 1, every input of block k is final before block k (it comes
 *                 from before the call or from a block j < k of the call), so the kernel may
 *                 finish block by block; when 0, an input may be the output of a later block of
 *                 the same call. */
#define LB_EXT_PACKED "lb.packed"

typedef struct lb_packed {
    size_t struct_size;
    int kernel;  /* what plan() chose for these blocks */
    int n;       /* blocks in this call */
    int n_param; /* values per block in param */
    int ordered; /* output_derivatives: inputs are final block by block (see above) */
    double t;
    double *sig;         /* the run's signals: inputs and outputs, reached through offsets */
    double *x, *dx;      /* the run's continuous states and derivatives */
    const double *param; /* param[j * n + k]: value j of block k */
    const int *u_off;    /* n_in x n */
    const int *y_off;    /* n_out x n */
    const int *x_off;    /* n */
    /* Layout hints, for kernels that specialise on them (the offsets are valid either way):
     * x_step > 0 when x_off[k] == x_off[0] + k * x_step for every k (the blocks' states lie
     * one after another, in call order), y_step > 0 when y_off[o * n + k] == y_off[o * n] +
     * k * y_step for every output o and block k; 0 otherwise. u_chain is 1 when input 0 of
     * every block k >= 1 is output 0 of block k - 1 (u_off[k] == y_off[k - 1]): blocks in
     * series, in call order. */
    int x_step, y_step, u_chain;
} lb_packed;

typedef struct lb_packed_plan {
    size_t struct_size;
    int kernel;
    int n_param;
} lb_packed_plan;

typedef struct lb_ext_packed {
    size_t struct_size;
    lb_status (*plan)(const lb_block *b, lb_packed_plan *plan);
    void (*pack)(const lb_block *b, double *param, int stride);
    lb_status (*output)(const lb_packed *p);
    lb_status (*derivatives)(const lb_packed *p);
    lb_status (*output_derivatives)(const lb_packed *p); /* may be NULL */
} lb_ext_packed;

#ifdef __cplusplus
}
#endif

#endif /* LIMBER_EXTENSIONS_H */
