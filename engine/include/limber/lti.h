/*
 * limber linear analysis: linear time-invariant models and what can be learnt from them.
 *
 * An lb_lti is one frozen-time state-space model dx = A dx + B du, dy = C dx + D du in deviation
 * variables around an operating point (t, x0, u0, y0), with the names of its states, inputs and
 * outputs. The linearizer builds them (lb_lti_model_create, fill the fields, lb_lti_set_append,
 * lb_lti_save); `limber lti` reads them back (lb_lti_load) and analyses them: transfer functions,
 * poles, transmission zeros, frequency response, gain and phase margins, step and impulse
 * responses, and modes with the states that dominate them. The file format (lin.json) is
 * described in docs/lti.md.
 *
 * Matrices are dense, row-major, double: A is n x n, B n x m, C p x n, D p x m, element (i, j) of
 * A at A[i * n + j]. Inputs and outputs are picked by index (lb_lti_find_input/_output turn a name
 * into one). Frequencies are in rad/s, phases in degrees, magnitudes in dB (20 log10 |G|).
 *
 * Ownership: lb_lti_model_create / lb_lti_model_destroy and lb_lti_set_create /
 * lb_lti_set_destroy pair up; destroying NULL is a no-op; a set owns the models appended to it.
 * Memory: a model and a set live in the memory of the context they were made with (the ctx
 * field; NULL means the C library's allocator), and so does everything the analyses allocate
 * for a model, their scratch included, so an allocation-failing lb_allocator reaches all of it.
 * Returned strings are freed with lb_free(ctx, p), returned arrays with their _free function.
 * Functions that fill caller buffers say how large they must be. Every function that can fail
 * returns an lb_status and, when given one, fills the caller-owned lb_diag with the message (and
 * for files, the file name, line, column and JSON pointer). There is no global state: all
 * functions are re-entrant and may run on different models from different threads at once.
 */
#ifndef LIMBER_LTI_H
#define LIMBER_LTI_H

#include <stddef.h>

#include "limber/limber.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- models ----------------------------------------------------------------------------- */

typedef struct lb_lti {
    int n, m, p;           /* states, inputs, outputs (each may be 0) */
    double t;              /* the instant the model was taken at */
    double *A, *B, *C, *D; /* row-major, owned; NULL only when the size is 0 */
    double *x0, *u0, *y0;  /* operating point (n, m, p entries), owned */
    char **states;         /* n names, owned; never NULL entries after create ("") */
    char **inputs;         /* m names */
    char **outputs;        /* p names */
    int n_methods;         /* how each block was linearized: block path and method */
    char **method_blocks;  /* ("plant", "exact"), ("fcn", "numeric"), ... owned */
    char **method_names;
    lb_context *ctx; /* whose memory the model is in (NULL: the C library's); not owned */
} lb_lti;

/* Create a model in ctx's memory (NULL: the C library's; ctx must outlive the model) with all
 * matrices and the operating point zero and every name "". Returns NULL when out of memory or
 * when a size is negative. */
lb_lti *lb_lti_model_create(lb_context *ctx, int n, int m, int p);
void lb_lti_model_destroy(lb_lti *model);
/* A deep copy, in the same context's memory as model; NULL when out of memory. */
lb_lti *lb_lti_model_copy(const lb_lti *model);

typedef enum lb_lti_kind { LB_LTI_STATE = 0, LB_LTI_INPUT, LB_LTI_OUTPUT } lb_lti_kind;

/* Name the index-th state, input or output (the name is copied). LB_ERR_USAGE for an index out
 * of range, LB_ERR_NOMEM when out of memory. */
lb_status lb_lti_model_set_name(lb_lti *model, lb_lti_kind kind, int index, const char *name);
/* Record how a block was linearized ("exact", "numeric", "pade2", ...); both strings copied. */
lb_status lb_lti_model_add_method(lb_lti *model, const char *block, const char *method);
/* Index of the input / output with this name, or -1. */
int lb_lti_find_input(const lb_lti *model, const char *name);
int lb_lti_find_output(const lb_lti *model, const char *name);
/* Check internal consistency (sizes, finite entries). LB_ERR_MODEL with the first problem. */
lb_status lb_lti_model_check(const lb_lti *model, lb_diag *diag);

/* A family of models of one diagram, usually one per instant of a flight (a "batch"). */
typedef struct lb_lti_set {
    char *limber_version; /* owned; "" when unknown */
    char *model;          /* the diagram's name */
    char *model_hash;     /* hex hash of the compiled model */
    int n;                /* models */
    lb_lti **models;      /* owned */
    lb_context *ctx;      /* whose memory the set is in (NULL: the C library's); not owned */
} lb_lti_set;

/* An empty set in ctx's memory (NULL: the C library's; ctx must outlive the set); any string
 * argument may be NULL (stored as ""). limber_version defaults to LB_VERSION_STRING when NULL.
 * Returns NULL when out of memory. */
lb_lti_set *lb_lti_set_create(lb_context *ctx, const char *model_name, const char *model_hash,
                              const char *limber_version);
/* Append a model (best made in the set's context); the set takes ownership (also on failure,
 * when the model is destroyed). */
lb_status lb_lti_set_append(lb_lti_set *set, lb_lti *model);
void lb_lti_set_destroy(lb_lti_set *set);

/* ---- lin.json (engine/io/lin_json.c) ---------------------------------------------------- */

/* Read a lin.json file into a set in ctx's memory (NULL: the C library's). On failure *out is
 * NULL and diag names the file, line, column and JSON pointer of the offending value
 * (LB_ERR_IO, LB_ERR_PARSE, LB_ERR_MODEL, or LB_ERR_NOMEM when out of memory). */
lb_status lb_lti_load(lb_context *ctx, const char *path, lb_lti_set **out, lb_diag *diag);
/* The same from a string; name is used in messages (may be NULL). */
lb_status lb_lti_load_string(lb_context *ctx, const char *text, size_t len, const char *name,
                             lb_lti_set **out, lb_diag *diag);
/* Write a set as lin.json. Numbers are written with the fewest digits that read back to the same
 * double, so a save/load round trip is exact. Non-finite entries are refused (LB_ERR_MODEL). */
lb_status lb_lti_save(const lb_lti_set *set, const char *path, lb_diag *diag);
/* Write into a newly allocated string in the set's memory: free with lb_free(set->ctx, p). */
lb_status lb_lti_write_string(const lb_lti_set *set, char **out, lb_diag *diag);

/* ---- transfer functions, poles, zeros (lti_tf.c, lti_poles.c) -------------------------- */

/* Transfer function from input in to output out: G(s) = num(s) / den(s) with n + 1 coefficients
 * each, highest power first; den is monic (den[0] = 1) and equals det(sI - A); num has leading
 * zeros when G is strictly proper. The numerator comes from the matrix determinant lemma,
 * c (sI - A)^-1 b = (det(sI - A + a b c) - det(sI - A)) / (a det(sI - A)), with both determinants
 * expanded from eigenvalues (LAPACK dgeev) and the scale a chosen so a b c is as large as A;
 * coefficients below the cancellation noise of that difference are set to exactly 0. No pole-zero
 * cancellation is done (an unobservable or uncontrollable mode stays in both). */
lb_status lb_lti_tf(const lb_lti *model, int in, int out, double *num, double *den, lb_diag *diag);
/* Poles: the n eigenvalues of A (dgeev, which balances A first) into re[n], im[n], sorted by
 * modulus, then real part, then imaginary part (negative first, so pairs stay together). */
lb_status lb_lti_poles(const lb_lti *model, double *re, double *im, lb_diag *diag);
/* Transmission zeros: finite generalized eigenvalues of the Rosenbrock pencil
 * [A - sI, B; C, D] (dggev). With in, out >= 0 the SISO pair is used; with in = out = -1 the
 * whole system, which must be square (m = p). re and im need n + m entries (n + 1 for a pair);
 * *n_zeros receives the count. Eigenvalues with |alpha| > 1e10 * max(1, |pencil|) |beta| are
 * taken as infinite. Sorted like poles. */
lb_status lb_lti_zeros(const lb_lti *model, int in, int out, double *re, double *im, int *n_zeros,
                       lb_diag *diag);

/* ---- frequency response and margins (lti_freq.c) --------------------------------------- */

/* G(s) for one pair at the complex point s = s_re + j s_im, by an LU solve of (sI - A) x = b.
 * LB_ERR_MODEL when s is a pole (singular). */
lb_status lb_lti_eval(const lb_lti *model, int in, int out, double s_re, double s_im, double *g_re,
                      double *g_im, lb_diag *diag);
/* Frequency response of one pair at nw frequencies w[] (rad/s, > 0, increasing): magnitude in dB
 * and UNWRAPPED phase in degrees. The branch at w[0] follows the pole/zero angles (so
 * 1/s^3 starts at -270, not +90) and later points never jump by more than 180 degrees. A point
 * exactly on a pole gives +inf dB. */
lb_status lb_lti_freqresp(const lb_lti *model, int in, int out, const double *w, int nw,
                          double *mag_db, double *phase_deg, lb_diag *diag);

/* Margins of a loop transfer L (the pair in -> out) closed by NEGATIVE unit feedback.
 * Phase crossovers are where the unwrapped phase of L equals -180 (mod 360); the gain margin
 * there is 1 / |L| (a factor; in dB: -20 log10 |L|). Gain crossovers are where |L| = 1; the phase
 * margin there is 180 + phase(L), reduced to (-180, 180]. All crossings are found on a log grid of
 * 100 points per decade over [w_min, w_max], plus 61 points across each complex pole and zero
 * (wd + |sigma| tan(theta), theta uniform in +-88.5 degrees, so a lightly damped resonance is
 * never stepped over), and refined by bisection to 1e-12 relative in w;
 * the phase crossovers at w = 0 and w = INFINITY of lb_lti_allmargins_compute are listed too
 * (first and last). The reported minimum margins are the crossing whose gain margin is closest to 1
 * in log terms, and the one with the smallest |phase margin|. Without crossings: margin INFINITY,
 * frequency NAN. The per-crossing arrays are owned by the struct (in the model's memory, ctx);
 * free with lb_lti_margins_free. */
typedef struct lb_lti_margins {
    double gain_margin;      /* factor (6 for L = 1/(s(s+1)(s+2))); INFINITY when none */
    double gain_margin_db;   /* 20 log10(gain_margin) */
    double w_phase_cross;    /* rad/s of that crossing; NAN when none */
    double phase_margin_deg; /* degrees; INFINITY when none */
    double w_gain_cross;     /* rad/s; NAN when none */
    int n_phase_cross;       /* every crossing, by increasing frequency */
    double *phase_cross_w, *phase_cross_gm_db;
    int n_gain_cross;
    double *gain_cross_w, *gain_cross_pm_deg;
    lb_context *ctx; /* the model's: whose memory the arrays are in */
} lb_lti_margins;

/* w_min, w_max <= 0 choose the range from the poles and zeros: three decades below the smallest
 * and above the largest non-zero modulus (1e-3 .. 1e3 when there are none). */
lb_status lb_lti_margins_compute(const lb_lti *model, int in, int out, double w_min, double w_max,
                                 lb_lti_margins *out_margins, lb_diag *diag);
void lb_lti_margins_free(lb_lti_margins *mg);

/* ---- complete margins (lti_freq.c) ------------------------------------------------------
 * Every crossing of the loop L (the pair in -> out, NEGATIVE unit feedback), as MATLAB's
 * allmargin lists them, with the closed-loop poles that say whether the loop is stable.
 *
 * Phase crossovers (L(jw) real and negative) between w_min and w_max come from the grid search
 * of lb_lti_margins_compute; two more are looked at whatever the range: w = 0, when L(0) is finite
 * and negative (an aerodynamically unstable vehicle under a PD law: L(0) = -K/a, gain margin a/K
 * below 1, the LOWER gain margin), and w = INFINITY, when the feedthrough d of L is negative.
 * lb_lti_margins_compute lists those two as well. Since the closed loop with the gain scaled by k
 * has a pole on the imaginary axis exactly when k = 1/|L(jw)| at a phase crossover (or, at
 * w = INFINITY, when 1 + k d = 0), a loop that is stable at k = 1 stays stable for every k between
 * the largest gain margin below 1 (gm_low) and the smallest above 1 (gm_up), and for no k beyond.
 * Gain crossovers (|L| = 1) carry the phase margin and the delay margin: the smallest delay
 * tau > 0 whose phase lag w tau brings L(jw) e^{-jw tau} onto -1, (pm + 360 [pm < 0]) / w with
 * pm in radians.
 * The closed-loop poles are the eigenvalues of A - b c / (1 + d) (dgeev): the loop is stable when
 * every one has a negative real part. A pole on the axis (a rigid-body drift mode at 0) makes
 * it unstable: the margins of an unstable loop are no promise of anything. */
typedef enum lb_lti_crossing_kind {
    LB_LTI_CROSS_PHASE = 0,
    LB_LTI_CROSS_GAIN = 1
} lb_lti_crossing_kind;

typedef struct lb_lti_crossing {
    lb_lti_crossing_kind kind;
    double w;            /* rad/s; 0 at DC, INFINITY for the high-frequency end */
    double gm, gm_db;    /* phase crossover: 1 / |L| as a factor and in dB; NAN for gain */
    double pm_deg;       /* gain crossover: 180 + arg L in (-180, 180]; NAN for phase */
    double delay_margin; /* gain crossover: seconds (INFINITY at w = 0); NAN for phase */
} lb_lti_crossing;

typedef struct lb_lti_allmargins {
    int n_cross;            /* every crossing, by increasing w (phase before gain at equal w) */
    lb_lti_crossing *cross; /* owned */
    double gm_low, gm_low_db, w_gm_low; /* largest gm < 1; 0, -INFINITY, NAN when none */
    double gm_up, gm_up_db, w_gm_up;    /* smallest gm > 1 (gm = 1 counts here); INFINITY,
                                           INFINITY, NAN when none */
    double pm_deg, w_pm;                /* smallest |pm| (signed); INFINITY, NAN when none */
    double delay_margin, w_dm;          /* smallest delay margin; INFINITY, NAN when none */
    int n_poles;                        /* closed-loop poles (n), sorted like lb_lti_poles */
    double *pole_re, *pole_im;          /* owned */
    double max_re;                      /* largest real part; -INFINITY when n = 0 */
    int n_unstable;                     /* poles with re >= 0 */
    int stable;                         /* n_unstable == 0 */
    lb_context *ctx;                    /* the model's: whose memory the arrays are in */
} lb_lti_allmargins;

/* w_min, w_max as for lb_lti_margins_compute. LB_ERR_MODEL when 1 + d = 0 (the closed loop is not
 * well posed). Free with lb_lti_allmargins_free (also after a failure; freeing twice is safe). */
lb_status lb_lti_allmargins_compute(const lb_lti *model, int in, int out, double w_min,
                                    double w_max, lb_lti_allmargins *out_margins, lb_diag *diag);
void lb_lti_allmargins_free(lb_lti_allmargins *mg);

/* ---- time responses (lti_time.c) ------------------------------------------------------- */

/* Unit step (or unit impulse) on input in from the zero deviation state: y[k * p + j] is output j
 * at t_k = k t_end / (n_points - 1), for k < n_points (n_points >= 2, t_end > 0). Exact at the
 * grid points up to rounding: the zero-order-hold map of one grid step, [Phi Gamma; 0 I] =
 * expm([A B; 0 0] h), is computed once (scaling and squaring with a [6/6] Pade approximant) and
 * stepped. The step is exact because the input is constant; the impulse response is
 * y(t) = C e^{At} B, leaving out the D delta(t) term at t = 0. */
lb_status lb_lti_step(const lb_lti *model, int in, double t_end, int n_points, double *y,
                      lb_diag *diag);
lb_status lb_lti_impulse(const lb_lti *model, int in, double t_end, int n_points, double *y,
                         lb_diag *diag);
/* A time span that shows the response: 8 time constants of the slowest stable pole (and 4
 * periods of the slowest oscillation), clamped to [1e-6, 1e6]; 10 when there is no such pole. */
double lb_lti_default_t_end(const lb_lti *model);

/* ---- modes (lti_modes.c) --------------------------------------------------------------- */

/* One mode: a real eigenvalue or a complex-conjugate pair (reported once, im > 0).
 * wn = |lambda|, zeta = -Re(lambda) / |lambda| (MATLAB's damp convention; -1 for lambda = 0).
 * participation[k] is the participation factor of state k, |w_k v_k| / sum_j |w_j v_j| with v
 * the right and w the left eigenvector (sums to 1; independent of how states are scaled), and
 * order[] lists the states by decreasing participation. shape[k] = |v_k| / max |v| is the right
 * eigenvector's magnitude (the mode shape as the states are scaled). */
typedef struct lb_lti_mode {
    double re, im, wn, zeta;
    double *participation; /* n, owned by the array */
    double *shape;         /* n */
    int *order;            /* n state indices */
} lb_lti_mode;

/* Modes sorted like poles (one per pair). *modes is allocated in the model's memory; free with
 * lb_lti_modes_free(model->ctx, *modes, *n_modes). */
lb_status lb_lti_modes(const lb_lti *model, lb_lti_mode **modes, int *n_modes, lb_diag *diag);
void lb_lti_modes_free(lb_context *ctx, lb_lti_mode *modes, int n_modes);

/* ---- synthesis (lti_lqr.c) --------------------------------------------------------------- */

/* Continuous-time LQR: the gain K (m x n, u = -K x) minimizing the integral of x'Qx + u'Ru, from
 * the stabilizing solution X (n x n, may be NULL) of A'X + XA - X B R^-1 B' X + Q = 0. Q is n x n
 * symmetric positive semi-definite, R m x m symmetric positive definite. The Riccati equation is
 * solved by the Schur method (Laub, 1979): the ordered real Schur form of the Hamiltonian
 * [A, -B R^-1 B'; -Q, -A'] (dgees, stable eigenvalues first) gives X = U21 U11^-1.
 * LB_ERR_MODEL when R is singular or there is no stabilizing solution (an unstabilizable or
 * undetectable pair, or Hamiltonian eigenvalues on the imaginary axis). */
lb_status lb_lti_lqr(const lb_lti *model, const double *Q, const double *R, double *K, double *X,
                     lb_diag *diag);
/* Steady-state Kalman filter gain L (n x p) for dx = A x + B u + w, y = C x + D u + v with white
 * noises of covariance W (n x n) and V (p x p): L = P C' V^-1 with P (n x n, may be NULL) the
 * stabilizing solution of A P + P A' - P C' V^-1 C P + W = 0 (the dual LQR problem). */
lb_status lb_lti_kalman(const lb_lti *model, const double *W, const double *V, double *L, double *P,
                        lb_diag *diag);

/* ---- model reduction (lti_reduce.c) ------------------------------------------------------ */

/* Balanced truncation of a stable model to `order` states (0 <= order <= n). The Gramians
 * P, Q of A P + P A' + B B' = 0 and A' Q + Q A + C' C = 0 come from Bartels-Stewart (real
 * Schur form, dgees, then dtrsyl); their factors (Cholesky, or an eigendecomposition when a
 * Gramian is only semidefinite) give the Hankel singular values as the singular values of
 * Lq' Lp (dgesvd), and the square-root method projects onto the `order` largest. hsv (may be
 * NULL) receives all n of them, descending. The reduced model keeps D, t, u0, y0 and the input
 * and output names; its states are "red1".."redK" with x0 = 0, and ("reduced", "balanced
 * truncation") is appended to the methods. The H-infinity error is at most twice the sum of
 * the discarded values. *out is a new model in the same context's memory as model (destroy with
 * lb_lti_model_destroy), NULL on failure.
 * LB_ERR_MODEL for an unstable A (naming the pole) or when a kept Hankel singular value is
 * numerically zero; LB_ERR_USAGE for an order out of range. */
lb_status lb_lti_reduce(const lb_lti *model, int order, lb_lti **out, double *hsv, lb_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* LIMBER_LTI_H */
