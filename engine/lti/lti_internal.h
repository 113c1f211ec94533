/*
 * Helpers shared by the linear-analysis files (engine/lti only): error reporting, the LAPACK
 * eigenvalue wrapper, polynomials from roots, root ordering and the matrix exponential.
 */
#ifndef LIMBER_LTI_INTERNAL_H
#define LIMBER_LTI_INTERNAL_H

#include "engine/core/model.h" /* lb__mem_*: a model's memory is its context's (model->ctx) */
#include "limber/lti.h"

/* Record an error in diag (without a file location) and return st. */
lb_status lb__lti_fail(lb_diag *diag, lb_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* LB_ERR_USAGE unless 0 <= in < m and 0 <= out < p. */
lb_status lb__lti_check_pair(const lb_lti *model, int in, int out, lb_diag *diag);

/* Eigenvalues of the n x n row-major matrix a (not modified) into re[n], im[n], unsorted.
 * LB_ERR_SOLVER when LAPACK does not converge, LB_ERR_NOMEM. */
lb_status lb__lti_eig(lb_context *ctx, int n, const double *a, double *re, double *im,
                      lb_diag *diag);

/* Monic real polynomial prod (s - r_k) of n roots given as conjugate-closed (re, im) lists,
 * into coef[n + 1], highest power first. Imaginary parts of the result are dropped.
 * LB_ERR_NOMEM when out of memory. */
lb_status lb__lti_poly_from_roots(lb_context *ctx, int n, const double *re, const double *im,
                                  double *coef, lb_diag *diag);

/* Sort roots by modulus, then real part, then imaginary part; perm (may be NULL) receives the
 * original index of each sorted root. */
void lb__lti_sort_roots(int n, double *re, double *im, int *perm);

/* e = expm(a) for the n x n row-major matrix a (scaling and squaring, [6/6] Pade). */
lb_status lb__lti_expm(lb_context *ctx, int n, const double *a, double *e, lb_diag *diag);

#endif /* LIMBER_LTI_INTERNAL_H */
