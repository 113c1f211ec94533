/*
 * Lumped-mass Euler–Bernoulli beam: influence coefficients, inertia relief, modes, splines.
 * See beam_model.h for the contract and docs/physics/flex-beam.md for the derivations.
 */
#include "blocks/aero/beam_model.h"
#include "limber/blockutil.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void lb__aero_beam_lump(int n, const double *s, const double *mu, double *m)
{
    for (int i = 0; i < n; i++) {
        m[i] = 0.0;
    }
    /* Each half interval of a linear mu: the half next to station i holds h (3 mu_i + mu_j) / 8. */
    for (int i = 0; i + 1 < n; i++) {
        double h = s[i + 1] - s[i];
        m[i] += h * (3.0 * mu[i] + mu[i + 1]) / 8.0;
        m[i + 1] += h * (mu[i] + 3.0 * mu[i + 1]) / 8.0;
    }
}

/* 5-point Gauss–Legendre on [-1, 1]: exact for polynomials up to degree 9. */
static const double gl_x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                               0.9061798459386640};
static const double gl_w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                               0.4786286704993665, 0.2369268850561891};

/* integral over [s_k, s_k+1] of (a - x)(b - x) / EI(x), EI linear on the interval. */
static double segment_integral(double s0, double s1, double ei0, double ei1, double a, double b)
{
    double half = 0.5 * (s1 - s0), mid = 0.5 * (s0 + s1), acc = 0.0;
    for (int g = 0; g < 5; g++) {
        double x = mid + half * gl_x[g];
        double ei = ei0 + (ei1 - ei0) * (x - s0) / (s1 - s0);
        acc += gl_w[g] * (a - x) * (b - x) / ei;
    }
    return acc * half;
}

void lb__aero_beam_clamped(int n, const double *s, const double *EI, double *C)
{
    for (int i = 0; i < n; i++) {
        for (int j = i; j < n; j++) {
            /* The unit-load method: the moment of a unit load at s_j about x < s_j is (s_j - x);
             * the integral runs over the beam between the clamp and the nearer load point. */
            double acc = 0.0;
            for (int k = 0; k < i; k++) {
                acc += segment_integral(s[k], s[k + 1], EI[k], EI[k + 1], s[i], s[j]);
            }
            C[i * n + j] = acc;
            C[j * n + i] = acc;
        }
    }
}

lb_status lb__aero_beam_relieve(const lb_host *host, int n, const double *s, const double *m,
                                const double *C, double *G)
{
    /* R^T M R = [sum m, sum m s; sum m s, sum m s^2]; A = I - R (R^T M R)^-1 R^T M. */
    double a = 0, b = 0, c = 0, det;
    double *A = lb_host_alloc(host, (size_t)n * (size_t)n * sizeof *A);
    double *T = lb_host_alloc(host, (size_t)n * (size_t)n * sizeof *T);
    if (!A || !T) {
        lb_host_free(host, A);
        lb_host_free(host, T);
        return LB_ERR_NOMEM;
    }
    for (int i = 0; i < n; i++) {
        a += m[i];
        b += m[i] * s[i];
        c += m[i] * s[i] * s[i];
    }
    det = a * c - b * b;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            /* Row i of R (R^T M R)^-1 times column j of R^T M: [1 s_i] inv [m_j; m_j s_j]. */
            double p0 = (c - b * s[i]) / det, p1 = (-b + a * s[i]) / det;
            A[i * n + j] = (i == j ? 1.0 : 0.0) - m[j] * (p0 + p1 * s[j]);
        }
    }
    /* T = C A^T, then G = A T. */
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            double acc = 0.0;
            for (int k = 0; k < n; k++) {
                acc += C[i * n + k] * A[j * n + k];
            }
            T[i * n + j] = acc;
        }
    }
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            double acc = 0.0;
            for (int k = 0; k < n; k++) {
                acc += A[i * n + k] * T[k * n + j];
            }
            G[i * n + j] = acc;
        }
    }
    /* Symmetrize what rounding left unsymmetric so dsyev sees the symmetric matrix it assumes. */
    for (int i = 0; i < n; i++) {
        for (int j = i + 1; j < n; j++) {
            double v = 0.5 * (G[i * n + j] + G[j * n + i]);
            G[i * n + j] = v;
            G[j * n + i] = v;
        }
    }
    lb_host_free(host, A);
    lb_host_free(host, T);
    return LB_OK;
}

lb_status lb__aero_beam_modes(const lb_host *host, int n, const double *m, const double *G,
                              int n_max, double *omega, double *phi, int *n_elastic)
{
    double *S = lb_host_alloc(host, (size_t)n * (size_t)n * sizeof *S);
    double *lam = lb_host_alloc(host, (size_t)n * sizeof *lam);
    lapack_int info;
    int count = 0;
    if (!S || !lam) {
        lb_host_free(host, S);
        lb_host_free(host, lam);
        return LB_ERR_NOMEM;
    }
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            S[i * n + j] = sqrt(m[i]) * G[i * n + j] * sqrt(m[j]);
        }
    }
    info = LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'V', 'U', n, S, n, lam);
    if (info != 0) {
        lb_host_free(host, S);
        lb_host_free(host, lam);
        return LB_ERROR;
    }
    /* Ascending lambda = 1 / omega^2: the elastic modes are the largest, lowest mode last. */
    for (int e = n - 1; e >= 0 && lam[e] > 1e-12 * lam[n - 1] && lam[n - 1] > 0.0; e--) {
        if (count < n_max) {
            double sign = 0.0;
            for (int i = 0; i < n && sign == 0.0; i++) {
                if (fabs(S[i * n + e]) > 1e-9) {
                    sign = S[i * n + e] > 0.0 ? 1.0 : -1.0;
                }
            }
            omega[count] = 1.0 / sqrt(lam[e]);
            for (int i = 0; i < n; i++) {
                phi[i * n_max + count] = sign * S[i * n + e] / sqrt(m[i]);
            }
        }
        count++;
    }
    *n_elastic = count;
    lb_host_free(host, S);
    lb_host_free(host, lam);
    return LB_OK;
}

/* Second derivatives of the cubic spline (the tridiagonal system, Thomas algorithm). */
static lb_status spline_moments(const lb_host *host, int n, const double *s, const double *y,
                                int clamped, double *M)
{
    double *c = lb_host_alloc(host, (size_t)n * sizeof *c);
    double *d = lb_host_alloc(host, (size_t)n * sizeof *d);
    if (!c || !d) {
        lb_host_free(host, c);
        lb_host_free(host, d);
        return LB_ERR_NOMEM;
    }
    /* Row 0: natural M_0 = 0, or zero slope: 2 h0 M0 + h0 M1 = 6 (y1 - y0) / h0. */
    if (clamped && n > 1) {
        double h0 = s[1] - s[0];
        c[0] = 0.5;
        d[0] = 3.0 * (y[1] - y[0]) / (h0 * h0);
    } else {
        c[0] = 0.0;
        d[0] = 0.0;
    }
    for (int i = 1; i < n - 1; i++) {
        double h0 = s[i] - s[i - 1], h1 = s[i + 1] - s[i];
        double rhs = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
        double diag = 2.0 * (h0 + h1) - h0 * c[i - 1];
        c[i] = h1 / diag;
        d[i] = (rhs - h0 * d[i - 1]) / diag;
    }
    M[n - 1] = 0.0; /* natural at the last station */
    for (int i = n - 2; i >= 0; i--) {
        M[i] = d[i] - c[i] * M[i + 1];
    }
    lb_host_free(host, c);
    lb_host_free(host, d);
    return LB_OK;
}

lb_status lb__aero_beam_spline(const lb_host *host, int n, const double *s, const double *y,
                               int clamped, int n_x, const double *x, double *value, double *slope)
{
    double *M = lb_host_alloc(host, (size_t)n * sizeof *M);
    if (!M || spline_moments(host, n, s, y, clamped, M) != LB_OK) {
        lb_host_free(host, M);
        return LB_ERR_NOMEM;
    }
    for (int p = 0; p < n_x; p++) {
        int k = 0;
        while (k < n - 2 && x[p] > s[k + 1]) {
            k++;
        }
        double h = s[k + 1] - s[k], a = s[k + 1] - x[p], b = x[p] - s[k];
        double ca = y[k] / h - M[k] * h / 6.0, cb = y[k + 1] / h - M[k + 1] * h / 6.0;
        if (value) {
            value[p] = (M[k] * a * a * a + M[k + 1] * b * b * b) / (6.0 * h) + ca * a + cb * b;
        }
        if (slope) {
            slope[p] = (-M[k] * a * a + M[k + 1] * b * b) / (2.0 * h) - ca + cb;
        }
    }
    lb_host_free(host, M);
    return LB_OK;
}

int lb__aero_beam_share(int n, const double *s, double x, double *frac)
{
    *frac = 0.0;
    if (x <= s[0]) {
        return 0;
    }
    if (x >= s[n - 1]) {
        return n - 1;
    }
    int k = 0;
    while (x >= s[k + 1]) {
        k++;
    }
    *frac = (x - s[k]) / (s[k + 1] - s[k]);
    return k;
}

int lb__aero_beam_mobile(int n, const double *C)
{
    int count = 0;
    for (int i = 0; i < n; i++) {
        count += C[i * n + i] > 0.0;
    }
    return count;
}

double lb__aero_beam_beta_l(int clamped, int n)
{
    /* VALIDATION.md, Euler–Bernoulli constants. */
    static const double free_free[4] = {4.7300407, 7.8532046, 10.9956078, 14.1371655};
    static const double cantilever[4] = {1.8751041, 4.6940911, 7.8547574, 10.9955407};
    if (n < 1 || n > 4) {
        return 0.0;
    }
    return clamped ? cantilever[n - 1] : free_free[n - 1];
}
