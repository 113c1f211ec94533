/*
 * Helpers shared by the core block types: parameter checks that log a message naming the
 * parameter, sample-time parsing, input broadcasting, breakpoint search, and the rational
 * transfer-function and state-space machinery behind TransferFcn, ZeroPole, StateSpace and their
 * discrete twins. Shared here so that no two blocks carry their own copy.
 */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <math.h>
#include <stdarg.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#endif
#include <stdio.h>
#include <string.h>

/* Larger than any count a diagram can sensibly give, small enough that sums of widths stay far
 * from int overflow. */
#define MAX_COUNT LB_BLOCKUTIL_MAX_COUNT

static const char *param_name(const lb_setup *s, int index)
{
    return s->type->params[index].name;
}

static int is_count(double v)
{
    return v >= 1 && v <= MAX_COUNT && v == floor(v);
}

int lb__core_port_count(const lb_param *p)
{
    int n = lb__core_numel(p);
    if (n == 1) {
        return is_count(p->v[0]) ? (int)p->v[0] : 0;
    }
    if (!lb__core_is_vector(p)) {
        return 0;
    }
    for (int i = 0; i < n; i++) {
        if (!is_count(p->v[i])) {
            return 0;
        }
    }
    return n;
}

lb_status lb__core_sample_time(lb_setup *s, int index)
{
    const lb_param *p = &s->params[index];
    int n = lb__core_numel(p);
    double period = n >= 1 ? p->v[0] : NAN;
    double offset = n == 2 ? p->v[1] : 0.0;

    if ((n == 1 || n == 2) && period == -1.0 && offset == 0.0) {
        s->sample_time.kind = LB_SAMPLE_INHERITED;
        s->sample_time.period = 0.0;
        s->sample_time.offset = 0.0;
        return LB_OK;
    }
    if ((n == 1 || n == 2) && period > 0.0 && isfinite(period) && offset >= 0.0 &&
        offset < period) {
        s->sample_time.kind = LB_SAMPLE_DISCRETE;
        s->sample_time.period = period;
        s->sample_time.offset = offset;
        return LB_OK;
    }
    return lb__core_fail(s->host,
                         "parameter '%s' must be -1 (inherited), a period > 0, or [period offset] "
                         "with 0 <= offset < period",
                         param_name(s, index));
}

int lb__core_broadcast_width(lb_setup *s)
{
    int common = 0, unknown = 0;
    for (int i = 0; i < s->n_in; i++) {
        int w = s->in_width[i];
        if (w == 0) {
            unknown = 1;
        } else if (w > 1 && common == 0) {
            common = w;
        }
    }
    if (common == 0) {
        return unknown ? 0 : 1;
    }
    if (s->final) {
        for (int i = 0; i < s->n_in; i++) {
            if (s->in_width[i] != 1 && s->in_width[i] != common) {
                s->in_width[i] = common;
            }
        }
    }
    return common;
}

int lb__core_locate(const double *x, int n, double t, double *frac)
{
    int lo = 0, hi = n - 1;
    *frac = 0.0;
    if (!(t > x[0])) {
        return 0;
    }
    if (t >= x[n - 1]) {
        return n - 1;
    }
    /* Invariant: x[lo] < t < x[hi] until they are neighbours (or t hits a breakpoint). */
    while (hi - lo > 1) {
        int mid = lo + (hi - lo) / 2;
        if (x[mid] <= t) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    *frac = (t - x[lo]) / (x[hi] - x[lo]);
    return lo;
}

/* ---- two-limit modes (Saturation, DeadZone) ------------------------------------------------ */

lb_status lb__core_limits_event(lb_block *b, int lower, int upper)
{
    const lb_param *lo = &b->params[lower], *up = &b->params[upper];
    for (int i = 0; i < b->in_width[0]; i++) {
        double u = b->u[0][i];
        int above = lb__core_zc_side(b, 2 * i, u - lb__core_bcast(up, i));
        int below = lb__core_zc_side(b, 2 * i + 1, u - lb__core_bcast(lo, i));
        /* Exactly at a limit without a located crossing both pieces give the same value; the
         * inside piece is taken. */
        b->mode[i] = above > 0 ? LB__CORE_ABOVE : (below < 0 ? LB__CORE_BELOW : LB__CORE_INSIDE);
    }
    return LB_OK;
}

lb_status lb__core_limits_surfaces(lb_block *b, int lower, int upper)
{
    const lb_param *lo = &b->params[lower], *up = &b->params[upper];
    for (int i = 0; i < b->in_width[0]; i++) {
        double u = b->u[0][i];
        b->zc[2 * i] = lb__core_zc_gap(u, lb__core_bcast(up, i));
        b->zc[2 * i + 1] = lb__core_zc_gap(u, lb__core_bcast(lo, i));
    }
    return LB_OK;
}

/* ---- transfer functions -------------------------------------------------------------------- */

size_t lb__core_tf_work_size(int n, int extra_doubles)
{
    return sizeof(lb__core_tf) + (size_t)(2 * n + extra_doubles) * sizeof(double);
}

lb_status lb__core_tf_check(const lb_setup *s, int num_index, int den_index, int *order, int *has_d)
{
    const lb_param *num = &s->params[num_index];
    const lb_param *den = &s->params[den_index];
    int nn = lb__core_numel(num), nd = lb__core_numel(den), lead = 0;

    if (lb__core_check_vector(s, num_index) != LB_OK ||
        lb__core_check_vector(s, den_index) != LB_OK) {
        return LB_ERROR;
    }
    if (den->v[0] == 0.0) {
        return lb__core_fail(s->host, "parameter '%s' must have a nonzero leading coefficient",
                             param_name(s, den_index));
    }
    while (lead < nn && num->v[lead] == 0.0) {
        lead++;
    }
    if (nn - lead > nd) {
        return lb__core_fail(s->host,
                             "improper transfer function: degree of '%s' (%d) exceeds degree of "
                             "'%s' (%d)",
                             param_name(s, num_index), nn - lead - 1, param_name(s, den_index),
                             nd - 1);
    }
    *order = nd - 1;
    *has_d = nn - lead == nd;
    return LB_OK;
}

void lb__core_tf_realize(lb__core_tf *w, const double *num, int nn, const double *den, int nd)
{
    int n = nd - 1;
    double *a = w->coef, *c = w->coef + n;
    double b0 = nn == nd ? num[0] / den[0] : 0.0;

    w->n = n;
    w->has_d = nn == nd;
    w->d = b0;
    for (int i = 0; i < n; i++) {
        /* num padded on the left to n + 1 coefficients; b[i + 1] is its s^(n-1-i) term. */
        int j = i + 1 - (nd - nn);
        double bi = j >= 0 ? num[j] / den[0] : 0.0;
        a[i] = den[i + 1] / den[0];
        c[i] = bi - a[i] * b0;
    }
}

lb_status lb__core_tf_init_params(lb_block *b, int num_index, int den_index)
{
    const lb_param *num = &b->params[num_index];
    const lb_param *den = &b->params[den_index];
    int nn = lb__core_numel(num), lead = 0;
    while (lead < nn && num->v[lead] == 0.0) {
        lead++;
    }
    lb__core_tf_realize(b->work, num->v + lead, nn - lead, den->v, lb__core_numel(den));
    return LB_OK;
}

lb_status lb__core_tf_outputs(lb_block *b)
{
    const lb__core_tf *w = b->work;
    const double *x = b->n_z > 0 ? b->z : b->x;
    const double *c = w->coef + w->n;
    double y = 0.0;
    for (int i = 0; i < w->n; i++) {
        y += c[i] * x[i];
    }
    /* Read u only with feedthrough: otherwise it may not be computed yet at this point. */
    if (w->has_d) {
        y += w->d * b->u[0][0];
    }
    b->y[0][0] = y;
    return LB_OK;
}

lb_status lb__core_tf_derivatives(lb_block *b)
{
    const lb__core_tf *w = b->work;
    const double *x = b->x, *a = w->coef;
    double *dx = b->dx;
    double d0 = b->u[0][0];
    for (int i = 0; i < w->n; i++) {
        d0 -= a[i] * x[i];
    }
    dx[0] = d0;
    for (int i = 1; i < w->n; i++) {
        dx[i] = x[i - 1];
    }
    return LB_OK;
}

/* Output and derivatives in one pass over the state (the engine's fused call). The output is
 * summed as lb__core_tf_outputs sums it (C x first, then D u), so fusing changes no bit. */
static inline void tf_fused_one(lb_block *b)
{
    const lb__core_tf *w = b->work;
    const int n = b->n_x;
    const double *x = b->x, *a = w->coef, *c = w->coef + n;
    double *dx = b->dx;
    double u = b->u[0][0], y = 0.0, d0 = u;
    if (n == 2) {
        /* Second-order sections are the common case: straight-line code. */
        double x0 = x[0], x1 = x[1];
        y = y + c[0] * x0 + c[1] * x1;
        b->y[0][0] = w->has_d ? y + w->d * u : y;
        dx[0] = d0 - a[0] * x0 - a[1] * x1;
        dx[1] = x0;
        return;
    }
    for (int i = 0; i < n; i++) {
        y += c[i] * x[i];
        d0 -= a[i] * x[i];
    }
    if (w->has_d) {
        y += w->d * u;
    }
    b->y[0][0] = y;
    if (n > 0) {
        dx[0] = d0;
    }
    for (int i = 1; i < n; i++) {
        dx[i] = x[i - 1];
    }
}

static lb_status tf_output_derivatives(lb_block *b)
{
    tf_fused_one(b);
    return LB_OK;
}

static lb_status tf_output_derivatives_n(lb_block *const *b, int n, double t)
{
    (void)t; /* time-invariant */
    for (int k = 0; k < n; k++) {
        lb_block *v = b[k];
        const lb__core_tf *w = v->work;
        if (v->n_x == 2 && !w->has_d) {
            /* The common strictly proper second-order section, without a loop or a branch on
             * the coefficients: a = coef[0..1], c = coef[2..3]. */
            const double *cf = w->coef, *x = v->x;
            double x0 = x[0], x1 = x[1];
            v->y[0][0] = cf[2] * x0 + cf[3] * x1;
            v->dx[0] = v->u[0][0] - cf[0] * x0 - cf[1] * x1;
            v->dx[1] = x0;
            continue;
        }
        tf_fused_one(v);
    }
    return LB_OK;
}

static const lb_ext_output_derivatives tf_fused = {sizeof tf_fused, tf_output_derivatives,
                                                   tf_output_derivatives_n};

/* The exact Jacobian of the controllable canonical realization, for the linearizer. */
static lb_status tf_jacobian(lb_block *b, double *dfdx, double *dfdu, double *dydx, double *dydu)
{
    const lb__core_tf *w = b->work;
    const int n = w->n;
    const double *a = w->coef, *c = w->coef + n;
    for (int i = 0; dfdx && i < n; i++) {
        for (int j = 0; j < n; j++) {
            dfdx[i * n + j] = i == 0 ? -a[j] : (j == i - 1 ? 1.0 : 0.0);
        }
    }
    for (int i = 0; dfdu && i < n; i++) {
        dfdu[i] = i == 0 ? 1.0 : 0.0;
    }
    for (int j = 0; dydx && j < n; j++) {
        dydx[j] = c[j];
    }
    if (dydu) {
        dydu[0] = w->has_d ? w->d : 0.0;
    }
    return LB_OK;
}

static const lb_ext_jacobian tf_jac = {sizeof tf_jac, tf_jacobian};

const void *lb__core_tf_extension(const char *name)
{
    if (strcmp(name, LB_EXT_JACOBIAN) == 0) {
        return &tf_jac;
    }
    return strcmp(name, LB_EXT_OUTPUT_DERIVATIVES) == 0 ? &tf_fused : NULL;
}

/* ---- packed kernels ("lb.packed") of the continuous realizations ----------------------------
 * Kernel 2 n + has_d for order n; the values are a[0..n-1], c[0..n-1], then d with has_d. The
 * sums are those of lb__core_tf_outputs and lb__core_tf_derivatives, term by term. */

int lb__core_tf_kernel(int n, int has_d, int *n_param)
{
    *n_param = 2 * n + has_d;
    return 2 * n + has_d;
}

void lb__core_tf_pack(const lb_block *b, double *param, int stride)
{
    const lb__core_tf *w = b->work;
    for (int i = 0; i < 2 * w->n; i++) {
        param[(size_t)i * (size_t)stride] = w->coef[i];
    }
    if (w->has_d) {
        param[(size_t)(2 * w->n) * (size_t)stride] = w->d;
    }
}

/* Block k's output and derivatives for order n (constants in the specialised callers, so the
 * loops unroll). */
static inline void tf_out_k(const lb_packed *p, int k, int n, int has_d)
{
    const size_t N = (size_t)p->n;
    const double *x = p->x + p->x_off[k], *c = p->param + (size_t)n * N + (size_t)k;
    double y = 0.0;
    for (int i = 0; i < n; i++) {
        y += c[(size_t)i * N] * x[i];
    }
    if (has_d) {
        y += p->param[(size_t)(2 * n) * N + (size_t)k] * p->sig[p->u_off[k]];
    }
    p->sig[p->y_off[k]] = y;
}

static inline void tf_der_k(const lb_packed *p, int k, int n)
{
    const size_t N = (size_t)p->n;
    const double *x = p->x + p->x_off[k], *a = p->param + (size_t)k;
    double *dx = p->dx + p->x_off[k];
    double d0 = p->sig[p->u_off[k]];
    for (int i = 0; i < n; i++) {
        d0 -= a[(size_t)i * N] * x[i];
    }
    for (int i = n - 1; i > 0; i--) {
        dx[i] = x[i - 1];
    }
    if (n > 0) {
        dx[0] = d0;
    }
}

/* The strictly proper second-order section, the chain's building block: both in one pass. */
static void tf2_both_ordered(const lb_packed *p)
{
    const int N = p->n;
    const double *a0 = p->param, *a1 = a0 + N, *c0 = a1 + N, *c1 = c0 + N;
    const int *xo = p->x_off, *uo = p->u_off, *yo = p->y_off;
    const double *x = p->x;
    double *sig = p->sig, *dx = p->dx;
    for (int k = 0; k < N; k++) {
        const double x0 = x[xo[k]], x1 = x[xo[k] + 1];
        sig[yo[k]] = c0[k] * x0 + c1[k] * x1;
        dx[xo[k]] = sig[uo[k]] - a0[k] * x0 - a1[k] * x1;
        dx[xo[k] + 1] = x0;
    }
}

#if defined(__GNUC__) && defined(__x86_64__)
#define LB_CORE_TF_AVX2 1
/* Sections in series on contiguous states, four per iteration in the lanes of AVX2 registers:
 * lane j computes section k + j with the operations of the scalar code, in its order (no fused
 * multiply-add: only AVX2 is enabled, and ISO C mode does not contract), so the same bits.
 * Does all N sections (the last N mod 4 one by one) and leaves the last output in *u. */
__attribute__((target("avx2"))) static void tf2_chain_avx2(int N, const double *a0,
                                                           const double *a1, const double *c0,
                                                           const double *c1, const double *x,
                                                           double *y, double *dx, double *u)
{
    __m256d last = _mm256_set1_pd(*u); /* every lane: the input of the next group */
    int k = 0;
    for (; k + 4 <= N; k += 4) {
        const __m256d xa = _mm256_loadu_pd(x + 2 * k), xb = _mm256_loadu_pd(x + 2 * k + 4);
        /* unpack works within 128-bit halves: sections (k, k+2, k+1, k+3), then reorder */
        const __m256d x0 = _mm256_permute4x64_pd(_mm256_unpacklo_pd(xa, xb), 0xD8);
        const __m256d x1 = _mm256_permute4x64_pd(_mm256_unpackhi_pd(xa, xb), 0xD8);
        const __m256d yk = _mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(c0 + k), x0),
                                         _mm256_mul_pd(_mm256_loadu_pd(c1 + k), x1));
        /* inputs (y[k-1], y[k], y[k+1], y[k+2]) */
        const __m256d uk = _mm256_blend_pd(_mm256_permute4x64_pd(yk, 0x90), last, 0x1);
        const __m256d d0 =
            _mm256_sub_pd(_mm256_sub_pd(uk, _mm256_mul_pd(_mm256_loadu_pd(a0 + k), x0)),
                          _mm256_mul_pd(_mm256_loadu_pd(a1 + k), x1));
        const __m256d lo = _mm256_unpacklo_pd(d0, x0), hi = _mm256_unpackhi_pd(d0, x0);
        _mm256_storeu_pd(y + k, yk);
        _mm256_storeu_pd(dx + 2 * k, _mm256_permute2f128_pd(lo, hi, 0x20));
        _mm256_storeu_pd(dx + 2 * k + 4, _mm256_permute2f128_pd(lo, hi, 0x31));
        last = _mm256_permute4x64_pd(yk, 0xFF);
    }
    {
        double uk = _mm256_cvtsd_f64(last);
        for (; k < N; k++) { /* the rest as tf2_chain does it */
            const double x0 = x[2 * k], x1 = x[2 * k + 1];
            const double yk = c0[k] * x0 + c1[k] * x1;
            y[k] = yk;
            dx[2 * k] = uk - a0[k] * x0 - a1[k] * x1;
            dx[2 * k + 1] = x0;
            uk = yk;
        }
        *u = uk;
    }
}

/* Measured on the 50-section chain: the AVX2 kernel takes about half the instructions of the
 * SSE2 one. The CPU model is filled in by libgcc before main; reading it is a load and a test,
 * and keeps no state of our own that threads would share. */
static int have_avx2(void)
{
    return __builtin_cpu_supports("avx2") != 0;
}
#endif

/* Sections in series on contiguous states (x, dx: 2 n values), outputs to y[0..n-1]: each input
 * is the output just computed, the first is *u; leaves the last output in *u. */
static inline void tf2_chain(int N, const double *a0, const double *a1, const double *c0,
                             const double *c1, const double *x, double *y, double *dx, double *u_io)
{
    double u = *u_io;
    int k = 0;
#if defined(LB_CORE_TF_AVX2)
    if (N >= 8 && have_avx2()) {
        tf2_chain_avx2(N, a0, a1, c0, c1, x, y, dx, u_io);
        return;
    }
#endif
#if defined(__SSE2__)
    {
        /* Two sections per iteration, one in each lane: the same products, sums and
         * differences in the same order as below, so the same bits. */
        __m128d yprev = _mm_set1_pd(u); /* upper lane: the input of the next pair */
        for (; k + 2 <= N; k += 2) {
            const __m128d xa = _mm_loadu_pd(x + 2 * k), xb = _mm_loadu_pd(x + 2 * k + 2);
            const __m128d x0 = _mm_unpacklo_pd(xa, xb), x1 = _mm_unpackhi_pd(xa, xb);
            const __m128d yk = _mm_add_pd(_mm_mul_pd(_mm_loadu_pd(c0 + k), x0),
                                          _mm_mul_pd(_mm_loadu_pd(c1 + k), x1));
            const __m128d uk = _mm_shuffle_pd(yprev, yk, 1); /* (y[k-1], y[k]) */
            const __m128d d0 = _mm_sub_pd(_mm_sub_pd(uk, _mm_mul_pd(_mm_loadu_pd(a0 + k), x0)),
                                          _mm_mul_pd(_mm_loadu_pd(a1 + k), x1));
            _mm_storeu_pd(y + k, yk);
            _mm_storeu_pd(dx + 2 * k, _mm_unpacklo_pd(d0, x0));
            _mm_storeu_pd(dx + 2 * k + 2, _mm_unpackhi_pd(d0, x0));
            yprev = yk;
        }
        u = _mm_cvtsd_f64(_mm_unpackhi_pd(yprev, yprev));
    }
#endif
    for (; k < N; k++) {
        const double x0 = x[2 * k], x1 = x[2 * k + 1];
        const double yk = c0[k] * x0 + c1[k] * x1;
        y[k] = yk;
        dx[2 * k] = u - a0[k] * x0 - a1[k] * x1;
        dx[2 * k + 1] = x0;
        u = yk;
    }
    *u_io = u;
}

/* The same on contiguous states (a chain written in data-flow order): no offset to load but
 * the input's, or none at all for sections in series. Outputs that are not contiguous (other
 * blocks' signals between them) are written through their offsets. */
static void tf2_both_contiguous(const lb_packed *p)
{
    enum { CHUNK = 64 };
    const int N = p->n;
    const double *a0 = p->param, *a1 = a0 + N, *c0 = a1 + N, *c1 = c0 + N;
    const int *uo = p->u_off, *yo = p->y_off;
    const double *x = p->x + p->x_off[0];
    double *sig = p->sig, *dx = p->dx + p->x_off[0];
    if (p->u_chain) {
        double u = sig[uo[0]];
        if (p->y_step == 1) {
            tf2_chain(N, a0, a1, c0, c1, x, sig + yo[0], dx, &u);
            return;
        }
        for (int base = 0; base < N; base += CHUNK) {
            double buf[CHUNK];
            int m = N - base < CHUNK ? N - base : CHUNK;
            tf2_chain(m, a0 + base, a1 + base, c0 + base, c1 + base, x + 2 * base, buf,
                      dx + 2 * base, &u);
            for (int j = 0; j < m; j++) {
                sig[yo[base + j]] = buf[j];
            }
        }
        return;
    }
    for (int k = 0; k < N; k++) {
        const double x0 = x[2 * k], x1 = x[2 * k + 1];
        sig[yo[k]] = c0[k] * x0 + c1[k] * x1;
        dx[2 * k] = sig[uo[k]] - a0[k] * x0 - a1[k] * x1;
        dx[2 * k + 1] = x0;
    }
}

static void tf2_out(const lb_packed *p)
{
    const int N = p->n;
    const double *c0 = p->param + 2 * N, *c1 = c0 + N;
    const int *xo = p->x_off, *yo = p->y_off;
    const double *x = p->x;
    double *sig = p->sig;
    for (int k = 0; k < N; k++) {
        sig[yo[k]] = c0[k] * x[xo[k]] + c1[k] * x[xo[k] + 1];
    }
}

#if defined(LB_CORE_TF_AVX2)
/* Derivatives only, of sections on contiguous states whose inputs are contiguous too (u[k] is
 * section k's): four sections per iteration, the scalar operations in their order, so the
 * same bits (as tf2_chain_avx2). */
__attribute__((target("avx2"))) static void tf2_der_avx2(int N, const double *a0, const double *a1,
                                                         const double *x, const double *u,
                                                         double *dx)
{
    int k = 0;
    for (; k + 4 <= N; k += 4) {
        const __m256d xa = _mm256_loadu_pd(x + 2 * k), xb = _mm256_loadu_pd(x + 2 * k + 4);
        const __m256d x0 = _mm256_permute4x64_pd(_mm256_unpacklo_pd(xa, xb), 0xD8);
        const __m256d x1 = _mm256_permute4x64_pd(_mm256_unpackhi_pd(xa, xb), 0xD8);
        const __m256d d0 = _mm256_sub_pd(
            _mm256_sub_pd(_mm256_loadu_pd(u + k), _mm256_mul_pd(_mm256_loadu_pd(a0 + k), x0)),
            _mm256_mul_pd(_mm256_loadu_pd(a1 + k), x1));
        const __m256d lo = _mm256_unpacklo_pd(d0, x0), hi = _mm256_unpackhi_pd(d0, x0);
        _mm256_storeu_pd(dx + 2 * k, _mm256_permute2f128_pd(lo, hi, 0x20));
        _mm256_storeu_pd(dx + 2 * k + 4, _mm256_permute2f128_pd(lo, hi, 0x31));
    }
    for (; k < N; k++) {
        const double x0 = x[2 * k], x1 = x[2 * k + 1];
        dx[2 * k] = u[k] - a0[k] * x0 - a1[k] * x1;
        dx[2 * k + 1] = x0;
    }
}
#endif

/* Derivatives only. This is what a step after a major-step output costs (the outputs are
 * reused, schedule.c), so on contiguous states it goes without offsets: for sections in
 * series (each reads the one before, outputs contiguous) the inputs are contiguous as well. */
static void tf2_der(const lb_packed *p)
{
    const int N = p->n;
    const double *a0 = p->param, *a1 = a0 + N;
    const int *xo = p->x_off, *uo = p->u_off;
    const double *x = p->x, *sig = p->sig;
    double *dx = p->dx;
    if (p->x_step == 2 && N > 0) {
        const double *xc = x + xo[0];
        double *dxc = dx + xo[0];
        int k = 0;
        if (p->u_chain && p->y_step == 1 && N > 1) {
            /* section 0 reads its own source; section k >= 1 reads y[k-1] */
            const double x0 = xc[0], x1 = xc[1];
            dxc[0] = sig[uo[0]] - a0[0] * x0 - a1[0] * x1;
            dxc[1] = x0;
#if defined(LB_CORE_TF_AVX2)
            if (N >= 9 && have_avx2()) {
                tf2_der_avx2(N - 1, a0 + 1, a1 + 1, xc + 2, sig + p->y_off[0], dxc + 2);
                return;
            }
#endif
            k = 1;
        }
        for (; k < N; k++) {
            const double x0 = xc[2 * k], x1 = xc[2 * k + 1];
            dxc[2 * k] = sig[uo[k]] - a0[k] * x0 - a1[k] * x1;
            dxc[2 * k + 1] = x0;
        }
        return;
    }
    for (int k = 0; k < N; k++) {
        const double x0 = x[xo[k]], x1 = x[xo[k] + 1];
        dx[xo[k]] = sig[uo[k]] - a0[k] * x0 - a1[k] * x1;
        dx[xo[k] + 1] = x0;
    }
}

/* Kernel numbers of the specialised shapes. */
enum { TF_K1 = 2, TF_K2 = 4 };

static void tf_out_all(const lb_packed *p)
{
    const int n = p->kernel / 2, has_d = p->kernel % 2;
    if (p->kernel == TF_K2) {
        tf2_out(p);
    } else if (p->kernel == TF_K1) {
        for (int k = 0; k < p->n; k++) {
            tf_out_k(p, k, 1, 0);
        }
    } else {
        for (int k = 0; k < p->n; k++) {
            tf_out_k(p, k, n, has_d);
        }
    }
}

static void tf_der_all(const lb_packed *p)
{
    const int n = p->kernel / 2;
    if (p->kernel == TF_K2) {
        tf2_der(p);
    } else if (n == 1) {
        for (int k = 0; k < p->n; k++) {
            tf_der_k(p, k, 1);
        }
    } else {
        for (int k = 0; k < p->n; k++) {
            tf_der_k(p, k, n);
        }
    }
}

lb_status lb__core_tf_packed_output(const lb_packed *p)
{
    tf_out_all(p);
    return LB_OK;
}

lb_status lb__core_tf_packed_derivatives(const lb_packed *p)
{
    tf_der_all(p);
    return LB_OK;
}

lb_status lb__core_tf_packed_both(const lb_packed *p)
{
    if (!p->ordered) {
        /* An input may be a later block's output: every output first. */
        tf_out_all(p);
        tf_der_all(p);
        return LB_OK;
    }
    if (p->kernel == TF_K2) {
        if (p->x_step == 2) {
            tf2_both_contiguous(p);
        } else {
            tf2_both_ordered(p);
        }
        return LB_OK;
    }
    for (int k = 0; k < p->n; k++) {
        const int n = p->kernel / 2;
        tf_out_k(p, k, n, p->kernel % 2);
        tf_der_k(p, k, n);
    }
    return LB_OK;
}

lb_status lb__core_tf_update(lb_block *b)
{
    const lb__core_tf *w = b->work;
    const double *a = w->coef;
    double *z = b->z;
    double z0 = b->u[0][0];
    for (int i = 0; i < w->n; i++) {
        z0 -= a[i] * z[i];
    }
    /* Shift from the end so every z[i-1] is still the old value when copied. */
    for (int i = w->n - 1; i > 0; i--) {
        z[i] = z[i - 1];
    }
    if (w->n > 0) {
        z[0] = z0;
    }
    return LB_OK;
}

/* ---- state space --------------------------------------------------------------------------- */

enum { SS_A = 0, SS_B, SS_C, SS_D, SS_X0 };

lb__core_ss_dims lb__core_ss_dims_of(const lb_param *params)
{
    lb__core_ss_dims d;
    const lb_param *D = &params[SS_D];
    d.n = params[SS_A].rows * params[SS_A].cols > 0 ? params[SS_A].rows : 0;
    if (d.n > 0) {
        d.m = params[SS_B].cols;
        d.p = params[SS_C].rows;
    } else {
        d.m = D->cols;
        d.p = D->rows;
    }
    d.d_zero = 1;
    for (int i = 0; i < lb__core_numel(D); i++) {
        if (D->v[i] != 0.0) {
            d.d_zero = 0;
        }
    }
    return d;
}

static lb_status ss_shape(const lb_setup *s, int index, int rows, int cols)
{
    const lb_param *p = &s->params[index];
    if (p->rows == rows && p->cols == cols) {
        return LB_OK;
    }
    return lb__core_fail(s->host, "parameter '%s' must be %d x %d, got %d x %d",
                         param_name(s, index), rows, cols, p->rows, p->cols);
}

static lb_status ss_check(const lb_setup *s, const lb__core_ss_dims *d)
{
    const lb_param *A = &s->params[SS_A], *D = &s->params[SS_D];
    if (d->n > 0) {
        if (A->rows != A->cols) {
            return lb__core_fail(s->host, "parameter 'A' must be square, got %d x %d", A->rows,
                                 A->cols);
        }
        if (d->m < 1 || s->params[SS_B].rows != d->n) {
            return lb__core_fail(s->host, "parameter 'B' must be %d x m with m >= 1, got %d x %d",
                                 d->n, s->params[SS_B].rows, s->params[SS_B].cols);
        }
        if (d->p < 1 || s->params[SS_C].cols != d->n) {
            return lb__core_fail(s->host, "parameter 'C' must be p x %d with p >= 1, got %d x %d",
                                 d->n, s->params[SS_C].rows, s->params[SS_C].cols);
        }
    } else {
        if (lb__core_numel(D) == 0) {
            return lb__core_fail(s->host, "parameter 'D' must not be empty when 'A' is empty");
        }
        if (lb__core_numel(&s->params[SS_B]) != 0) {
            return lb__core_fail(s->host, "parameter 'B' must be empty when 'A' is empty");
        }
        if (lb__core_numel(&s->params[SS_C]) != 0) {
            return lb__core_fail(s->host, "parameter 'C' must be empty when 'A' is empty");
        }
    }
    /* A scalar zero D stands for the p x m zero matrix. */
    if (!(lb__core_numel(D) == 1 && D->v[0] == 0.0) && ss_shape(s, SS_D, d->p, d->m) != LB_OK) {
        return LB_ERROR;
    }
    if (d->n > 0 && lb__core_check_bcast(s, SS_X0, d->n) != LB_OK) {
        return LB_ERROR;
    }
    return LB_OK;
}

lb_status lb__core_ss_setup(lb_setup *s, int discrete)
{
    lb__core_ss_dims d = lb__core_ss_dims_of(s->params);
    if (ss_check(s, &d) != LB_OK) {
        return LB_ERROR;
    }
    s->out_width[0] = d.p;
    if (s->final && s->in_width[0] != d.m) {
        s->in_width[0] = d.m;
    }
    s->feedthrough[0] = d.d_zero ? 0 : 1;
    if (discrete) {
        s->n_dstates = d.n;
        s->work_size = (size_t)d.n * sizeof(double);
    } else {
        s->n_cstates = d.n;
        s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    }
    return LB_OK;
}

void lb__core_matvec2(double *out, int rows, const double *M, const double *x, int nx,
                      const double *N, const double *u, int nu)
{
    for (int r = 0; r < rows; r++) {
        const double *mr = M + (size_t)r * (size_t)nx;
        double acc = 0.0;
        for (int k = 0; k < nx; k++) {
            acc += mr[k] * x[k];
        }
        if (N != NULL) {
            const double *nr = N + (size_t)r * (size_t)nu;
            for (int k = 0; k < nu; k++) {
                acc += nr[k] * u[k];
            }
        }
        out[r] = acc;
    }
}

/* Four partial sums per row, so consecutive additions do not wait for each other (a long row
 * is otherwise bound by the latency of one addition per element): s0 + s1 + s2 + s3 in that
 * order, then the tail, then N u in order. */
static inline double dot_acc4(const double *a, const double *x, int n)
{
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    int k = 0;
    for (; k + 4 <= n; k += 4) {
        s0 += a[k] * x[k];
        s1 += a[k + 1] * x[k + 1];
        s2 += a[k + 2] * x[k + 2];
        s3 += a[k + 3] * x[k + 3];
    }
    s0 = (s0 + s1) + (s2 + s3);
    for (; k < n; k++) {
        s0 += a[k] * x[k];
    }
    return s0;
}

void lb__core_matvec2_acc(double *out, int rows, const double *M, const double *x, int nx,
                          const double *N, const double *u, int nu)
{
    if (nx < 16) {
        lb__core_matvec2(out, rows, M, x, nx, N, u, nu); /* short rows: one sum is as fast */
        return;
    }
    for (int r = 0; r < rows; r++) {
        double acc = dot_acc4(M + (size_t)r * (size_t)nx, x, nx);
        if (N != NULL) {
            const double *nr = N + (size_t)r * (size_t)nu;
            for (int k = 0; k < nu; k++) {
                acc += nr[k] * u[k];
            }
        }
        out[r] = acc;
    }
}
