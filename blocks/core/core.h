/*
 * The built-in core block library: one descriptor per block type (one file each in blocks/core/)
 * and the few helpers those files share (common.c). Everything here is written against
 * limber/block.h only, exactly as a plugin would be; the engine registers lb_core_library like
 * any other library.
 *
 * The helpers are internal to the library (lb__core_ prefix). Setup-time helpers log through the
 * host and return LB_ERROR on bad input; run-time helpers never allocate, lock or print.
 */
#ifndef LIMBER_BLOCKS_CORE_H
#define LIMBER_BLOCKS_CORE_H

#include "limber/block.h"

#include <math.h>
#include <stddef.h>

/* Sources */
extern const lb_block_type lb_block_Constant;
extern const lb_block_type lb_block_Step;
extern const lb_block_type lb_block_Ramp;
extern const lb_block_type lb_block_Pulse;
extern const lb_block_type lb_block_Sine;
extern const lb_block_type lb_block_Clock;
extern const lb_block_type lb_block_TimeTable;
extern const lb_block_type lb_block_BandLimitedWhiteNoise;
/* Math */
extern const lb_block_type lb_block_Gain;
extern const lb_block_type lb_block_Sum;
extern const lb_block_type lb_block_Product;
extern const lb_block_type lb_block_Abs;
extern const lb_block_type lb_block_Sign;
extern const lb_block_type lb_block_Fcn;
extern const lb_block_type lb_block_Lookup1D;
extern const lb_block_type lb_block_Mux;
extern const lb_block_type lb_block_Demux;
extern const lb_block_type lb_block_Switch;
extern const lb_block_type lb_block_MinMax;
extern const lb_block_type lb_block_LoopGuess;
/* Nonlinear */
extern const lb_block_type lb_block_DeadZone;
extern const lb_block_type lb_block_Saturation;
extern const lb_block_type lb_block_HitCrossing;
extern const lb_block_type lb_block_Relay;
extern const lb_block_type lb_block_RateLimiter;
extern const lb_block_type lb_block_Backlash;
/* Continuous */
extern const lb_block_type lb_block_Integrator;
extern const lb_block_type lb_block_TransferFcn;
extern const lb_block_type lb_block_StateSpace;
extern const lb_block_type lb_block_ZeroPole;
/* Discrete */
extern const lb_block_type lb_block_UnitDelay;
extern const lb_block_type lb_block_ZeroOrderHold;
extern const lb_block_type lb_block_DiscreteTransferFcn;
extern const lb_block_type lb_block_DiscreteStateSpace;
/* Delays */
extern const lb_block_type lb_block_TransportDelay;
extern const lb_block_type lb_block_VariableTransportDelay;
extern const lb_block_type lb_block_VectorDelay;
extern const lb_block_type lb_block_DiscreteDelay;

/* Every type above, namespace "core" (library.c). */
extern const lb_library lb_core_library;

/* ---- parameter access and setup-time checks --------------------------------------------
 * The public helpers of limber/blockutil.h, under the names the core files use. */
#include "limber/blockutil.h"

#define lb__core_numel lb_param_numel
#define lb__core_is_vector lb_param_is_vector
#define lb__core_bcast lb_param_bcast
#define lb__core_fail lb_block_fail
#define lb__core_check_bcast lb_setup_check_bcast
#define lb__core_check_vector lb_setup_check_vector
#define lb__core_int_param lb_setup_int_param
#define lb__core_check_increasing lb_setup_check_increasing
#define lb__core_check_limits lb_setup_check_limits

/* Ports of a Mux or Demux from its count parameter: a scalar count, or a vector of port widths
 * (integers >= 1, one per port). Returns the number of ports, 0 when the parameter is invalid. */
int lb__core_port_count(const lb_param *p);
/* Parse a sample_time parameter (-1 inherited, period > 0, or [period offset] with
 * 0 <= offset < period) into s->sample_time. */
lb_status lb__core_sample_time(lb_setup *s, int index);

/* Width of an elementwise combination of all inputs where scalar inputs broadcast: the common
 * non-scalar width, 1 when every input is scalar, 0 while that is not known yet. On the final call
 * an input whose width is neither 1 nor the common width is overwritten with the common width so
 * the engine reports the mismatch naming both ends. */
int lb__core_broadcast_width(lb_setup *s);

/* ---- modes and zero crossings (run time) ---------------------------------------------------
 * The blocks with pieces follow block.h: event() sets the modes from the current inputs and
 * states, output() and derivatives() read only the modes, zero_crossings() writes surfaces that
 * change sign where the mode should change (docs/zero-crossings.md). */

/* The direction in which surface k was located crossing at this event: +1 rising, -1 falling,
 * 0 not located (always 0 when the engine passes no zc_dir). */
static inline int lb__core_zc_dir(const lb_block *b, int k)
{
    return b->zc_dir != NULL ? b->zc_dir[k] : 0;
}

/* The side of surface k at an event: the located crossing direction when there is one, which
 * settles a surface that sits at 0 to rounding at the located instant; otherwise the sign of its
 * value (0 for exactly 0 and for NaN). */
static inline int lb__core_zc_side(const lb_block *b, int k, double value)
{
    int dir = lb__core_zc_dir(b, k);
    if (dir != 0) {
        return dir > 0 ? 1 : -1;
    }
    return value > 0.0 ? 1 : (value < 0.0 ? -1 : 0);
}

/* The surface v - limit, kept finite for an infinite limit (which is never crossed) so that root
 * finders never see inf - inf or a NaN. */
static inline double lb__core_zc_gap(double v, double limit)
{
    if (isinf(limit)) {
        return limit > 0.0 ? -1.0 : 1.0;
    }
    return v - limit;
}

/* Blocks with a lower and an upper limit per element (Saturation, DeadZone): mode
 * LB__CORE_INSIDE between them, LB__CORE_ABOVE past the upper one, LB__CORE_BELOW past the lower
 * one; surfaces 2 i (u - upper) and 2 i + 1 (u - lower) for element i. The limits are the real
 * parameters at indices lower and upper, each a scalar or one value per element. */
enum { LB__CORE_INSIDE = 0, LB__CORE_ABOVE = 1, LB__CORE_BELOW = -1 };
/* Set every element's mode from its input; a located crossing settles a tie at the limit. */
lb_status lb__core_limits_event(lb_block *b, int lower, int upper);
/* Write the 2 n surfaces of the n input elements. */
lb_status lb__core_limits_surfaces(lb_block *b, int lower, int upper);

/* ---- breakpoint tables (run time) ---------------------------------------------------------- */

/* Locate t in the strictly increasing x[0..n-1] for linear interpolation held beyond the ends
 * (binary search). Returns k and sets *frac in [0, 1) so the value is v[k] + frac (v[k+1] - v[k]);
 * at or beyond an end, and exactly on a breakpoint, frac is 0 and v[k+1] must not be read. */
int lb__core_locate(const double *x, int n, double t, double *frac);

/* The interpolated value of column v (stride apart) at a located position. */
static inline double lb__core_lerp(const double *v, int stride, int k, double frac)
{
    double a = v[(size_t)k * (size_t)stride];
    return frac > 0.0 ? a + frac * (v[(size_t)(k + 1) * (size_t)stride] - a) : a;
}

/* ---- SISO rational transfer functions (TransferFcn, ZeroPole, DiscreteTransferFcn) ----------
 * The controllable canonical realization of num(s)/den(s), precomputed once in init into work
 * memory so outputs and derivatives are tight loops over normalized coefficients:
 *   x0' = u - a[0] x0 - ... - a[n-1] x[n-1],   x[k]' = x[k-1] (k >= 1),
 *   y   = c[0] x0 + ... + c[n-1] x[n-1] + d u.
 * The discrete form uses the same A, B, C, D: z_{k+1} = A z_k + B u_k, y = C z_k + D u_k. */
typedef struct lb__core_tf {
    int n;         /* order (number of states) */
    int has_d;     /* 1 when deg num == deg den: the output depends directly on the input */
    double d;      /* D */
    double coef[]; /* a[0..n-1] (den(2..n+1) / den(1)), then c[0..n-1] */
} lb__core_tf;

/* Work bytes for a realization of order n, plus extra_doubles of scratch after it. */
size_t lb__core_tf_work_size(int n, int extra_doubles);
/* Validate the vector parameters num and den (leading zeros of num are ignored; den(1) must be
 * nonzero; deg num <= deg den) and return the order and whether D is nonzero. */
lb_status lb__core_tf_check(const lb_setup *s, int num_index, int den_index, int *order,
                            int *has_d);
/* Realize num[0..nn-1] / den[0..nd-1] (descending powers, num without leading zeros and
 * nn <= nd, den[0] != 0) into w, of order nd - 1. */
void lb__core_tf_realize(lb__core_tf *w, const double *num, int nn, const double *den, int nd);
/* Realize the parameters num and den (already checked by lb__core_tf_check) into b->work. */
lb_status lb__core_tf_init_params(lb_block *b, int num_index, int den_index);
/* Run-time callbacks shared by the three types (the states are b->x, or b->z when n_z > 0). */
lb_status lb__core_tf_outputs(lb_block *b);
lb_status lb__core_tf_derivatives(lb_block *b);
lb_status lb__core_tf_update(lb_block *b);
/* The "lb.output_derivatives" extension of the continuous realizations. */
const void *lb__core_tf_extension(const char *name);
/* The "lb.packed" pieces of the continuous realizations (the type's own plan decides n and
 * has_d from its parameters): the kernel number and values per block for order n, the packing
 * (after init), and the kernels. */
int lb__core_tf_kernel(int n, int has_d, int *n_param);
void lb__core_tf_pack(const lb_block *b, double *param, int stride);
struct lb_packed;
lb_status lb__core_tf_packed_output(const struct lb_packed *p);
lb_status lb__core_tf_packed_derivatives(const struct lb_packed *p);
lb_status lb__core_tf_packed_both(const struct lb_packed *p);

/* ---- state-space models (StateSpace, DiscreteStateSpace) ------------------------------------
 * Parameters A, B, C, D, x0 at indices 0..4. */
typedef struct lb__core_ss_dims {
    int n, m, p; /* states, input width, output width */
    int d_zero;  /* D is identically zero (given as zeros or as a broadcast scalar 0) */
} lb__core_ss_dims;

/* Check the shapes of A, B, C, D and x0, set widths, states (continuous or discrete), the
 * feedthrough flag and work_size (n doubles when discrete, for the update). */
lb_status lb__core_ss_setup(lb_setup *s, int discrete);
/* The dimensions of a checked model from its parameters. */
lb__core_ss_dims lb__core_ss_dims_of(const lb_param *params);
/* out[0..rows-1] = M x + N u, where M is rows x nx and N is rows x nu (N NULL: zero). */
void lb__core_matvec2(double *out, int rows, const double *M, const double *x, int nx,
                      const double *N, const double *u, int nu);
/* The same with four partial sums over each row of M when rows are long (nx >= 16; shorter
 * rows are summed as lb__core_matvec2 sums them), for large models: equal to rounding, not to
 * the bit. */
void lb__core_matvec2_acc(double *out, int rows, const double *M, const double *x, int nx,
                          const double *N, const double *u, int nu);

#endif
