/*
 * The algebraic-loop solver: damped modified Newton, then a fallback; see newton.h.
 *
 * The weights w_i = atol + rtol |z_i| of the convergence test depend on the point. Comparing
 * scaled residuals of two different points therefore measures the weights as much as F: from
 * z = 0 to z = 1 the scaled residual of y = 1 - y^3 falls a hundredfold while |F| stays 1, so
 * the old test ("ten times smaller") kept a stale Jacobian and cycled between 0 and 1 for
 * ever. Every comparison here uses one set of weights: those of the iteration's starting
 * point, or for the best point so far those of the solve's guess.
 */
#include "solver/newton.h"
#include "engine/core/size.h"
#include "solver/solver.h"

#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct lb_newton {
    lb_allocator alloc; /* of every buffer here and of the struct */
    int n;
    int have_lu; /* J holds the LU factors of a Jacobian still worth using */
    double *J;   /* column-major n x n */
    double *H;   /* n x n: Levenberg-Marquardt's normal matrix */
    double *F, *Ft, *zt, *d, *w, *g;
    double *w0; /* the weights at the start of the solve, by which "best" is judged */
    double *D;  /* Levenberg-Marquardt's scaling, Moré's running max of diag(A'A) */
    double *best, *bestF, *last;
    lapack_int *ipiv;
    /* the current solve */
    lb_resid_fn f;
    void *user;
    double rtol, atol, best_res, best_merit;
    int evals;
    int dirty; /* the last call of f was a difference quotient's, not at nw->last */
};

size_t lb__newton_bytes(size_t n)
{
    size_t m = n > 0 ? n : 1, mm = 0, bytes = sizeof(lb_newton);
    if (lb__size_mul(m, m, &mm) != 0 || lb__size_add_mul(&bytes, mm, 2 * sizeof(double)) != 0 ||
        lb__size_add_mul(&bytes, m, 12 * sizeof(double) + sizeof(lapack_int)) != 0) {
        return SIZE_MAX;
    }
    return bytes;
}

lb_newton *lb__newton_create(const lb_allocator *alloc, int n)
{
    lb_allocator al = lb__solver_allocator(alloc);
    lb_newton *nw = lb__solver_alloc(&al, sizeof *nw);
    size_t m = (size_t)(n > 0 ? n : 1);
    if (!nw) {
        return NULL;
    }
    nw->alloc = al;
    nw->n = n;
    nw->J = lb__solver_alloc(&al, m * m * sizeof(double));
    nw->H = lb__solver_alloc(&al, m * m * sizeof(double));
    nw->F = lb__solver_alloc(&al, m * sizeof(double));
    nw->Ft = lb__solver_alloc(&al, m * sizeof(double));
    nw->zt = lb__solver_alloc(&al, m * sizeof(double));
    nw->d = lb__solver_alloc(&al, m * sizeof(double));
    nw->w = lb__solver_alloc(&al, m * sizeof(double));
    nw->g = lb__solver_alloc(&al, m * sizeof(double));
    nw->w0 = lb__solver_alloc(&al, m * sizeof(double));
    nw->D = lb__solver_alloc(&al, m * sizeof(double));
    nw->best = lb__solver_alloc(&al, m * sizeof(double));
    nw->bestF = lb__solver_alloc(&al, m * sizeof(double));
    nw->last = lb__solver_alloc(&al, m * sizeof(double));
    nw->ipiv = lb__solver_alloc(&al, m * sizeof *nw->ipiv);
    if (!nw->J || !nw->H || !nw->F || !nw->Ft || !nw->zt || !nw->d || !nw->w || !nw->g || !nw->w0 ||
        !nw->D || !nw->best || !nw->bestF || !nw->last || !nw->ipiv) {
        lb__newton_destroy(nw);
        return NULL;
    }
    return nw;
}

void lb__newton_destroy(lb_newton *nw)
{
    lb_allocator al;
    if (!nw) {
        return;
    }
    al = nw->alloc;
    lb__solver_free(&al, nw->J);
    lb__solver_free(&al, nw->H);
    lb__solver_free(&al, nw->F);
    lb__solver_free(&al, nw->Ft);
    lb__solver_free(&al, nw->zt);
    lb__solver_free(&al, nw->d);
    lb__solver_free(&al, nw->w);
    lb__solver_free(&al, nw->g);
    lb__solver_free(&al, nw->w0);
    lb__solver_free(&al, nw->D);
    lb__solver_free(&al, nw->best);
    lb__solver_free(&al, nw->bestF);
    lb__solver_free(&al, nw->last);
    lb__solver_free(&al, nw->ipiv);
    lb__solver_free(&al, nw);
}

void lb__newton_reset(lb_newton *nw)
{
    nw->have_lu = 0;
}

/* max |F_i| / (atol + rtol |z_i|); NaN counts as infinite. */
static double scaled_norm(const lb_newton *nw, const double *F, const double *z)
{
    double m = 0;
    for (int i = 0; i < nw->n; i++) {
        double r = fabs(F[i]) / (nw->atol + nw->rtol * fabs(z[i]));
        if (!(r <= m)) {
            m = r;
        }
    }
    return m;
}

static void set_weights(lb_newton *nw, const double *z)
{
    for (int i = 0; i < nw->n; i++) {
        nw->w[i] = nw->atol + nw->rtol * fabs(z[i]);
    }
}

/* The merit function: sum of (F_i / w_i)^2 with the frozen weights; NaN counts as infinite. */
static double merit(const lb_newton *nw, const double *F)
{
    double s = 0;
    for (int i = 0; i < nw->n; i++) {
        double r = F[i] / nw->w[i];
        s += r * r;
    }
    return s == s ? s : INFINITY;
}

static double inf_norm(int n, const double *v)
{
    double m = 0;
    for (int i = 0; i < n; i++) {
        m = fmax(m, fabs(v[i]));
    }
    return m;
}

/* F = F(z), remembering the last point and the best so far. Returns the scaled residual, or
 * -1 when the blocks failed. The best point is the one of least sum (F_i / w0_i)^2, the
 * weights of the solve's start: the scaled residual itself, with each point's own weights,
 * would prefer points far from 0 for their looser tolerance. */
static double eval(lb_newton *nw, const double *z, double *F)
{
    double s, m = 0;
    if (nw->f(nw->user, z, F) != 0) {
        return -1;
    }
    nw->evals++;
    s = scaled_norm(nw, F, z);
    for (int i = 0; i < nw->n; i++) {
        double r = F[i] / nw->w0[i];
        m += r * r;
    }
    if (m != m) {
        m = INFINITY;
    }
    if (nw->evals == 1 || m < nw->best_merit) {
        nw->best_res = s;
        nw->best_merit = m;
        memcpy(nw->best, z, (size_t)nw->n * sizeof *z);
        memcpy(nw->bestF, F, (size_t)nw->n * sizeof *F);
    }
    memcpy(nw->last, z, (size_t)nw->n * sizeof *z);
    nw->dirty = 0;
    return s;
}

/* J = dF/dz at z by forward differences (F holds F(z)), into nw->J, not factored. Column j
 * uses the step sqrt(eps) max(|z_j|, 1), rounded to one representable from z_j. */
static int fd_jacobian(lb_newton *nw, const double *z, const double *F)
{
    int n = nw->n;
    memcpy(nw->zt, z, (size_t)n * sizeof *z);
    for (int j = 0; j < n; j++) {
        double h = 1.4901161193847656e-08 * fmax(fabs(z[j]), 1.0);
        nw->zt[j] = z[j] + h;
        h = nw->zt[j] - z[j];
        if (nw->f(nw->user, nw->zt, nw->Ft) != 0) {
            return -1;
        }
        nw->evals++;
        for (int i = 0; i < n; i++) {
            nw->J[(size_t)j * (size_t)n + (size_t)i] = (nw->Ft[i] - F[i]) / h;
        }
        nw->zt[j] = z[j];
    }
    nw->dirty = 1;
    return 0;
}

/* ---- damped Newton -------------------------------------------------------------------------- */

enum { NEWTON_OK = 0, NEWTON_STUCK = 1, NEWTON_FAILED = -1 };

/* A fresh Jacobian at z, factored. 0, 1 when singular, -1 when the blocks failed. */
static int refresh(lb_newton *nw, const double *z)
{
    int n = nw->n;
    nw->have_lu = 0;
    if (fd_jacobian(nw, z, nw->F) != 0) {
        return -1;
    }
    for (size_t k = 0; k < (size_t)n * (size_t)n; k++) {
        if (!isfinite(nw->J[k])) {
            return 1;
        }
    }
    if (LAPACKE_dgetrf(LAPACK_COL_MAJOR, n, n, nw->J, n, nw->ipiv) != 0) {
        return 1;
    }
    nw->have_lu = 1;
    return 0;
}

/* Newton from z, with F = F(z) in nw->F and its scaled residual in *s. Each iteration freezes
 * the weights at z and takes the Newton step, capped at 1e3 max(1, |z|) like KINSOL's
 * mxnewtstep, times the largest lambda in 1, then by quadratic backtracking, that lowers the
 * merit function by Armijo's rule. A reused Jacobian gets one chance, the full step: if it
 * fails, the Jacobian is refreshed at the same point. It is also refreshed after any step that
 * did not cut the residual tenfold (stagnation). */
static int damped_newton(lb_newton *nw, double *z, double *s, int max_iter, int *iters,
                         const char **why)
{
    int n = nw->n;
    int stale = 0, slow = 0;
    for (int it = 0; it < max_iter; it++) {
        int fresh = 0;
        double phi0, lam = 1, cap, dn, phi = INFINITY;
        int accepted = 0;
        set_weights(nw, z);
        phi0 = merit(nw, nw->F);
        (*iters)++;
        if (!nw->have_lu || stale) {
            int rc = refresh(nw, z);
            if (rc != 0) {
                *why = "the loop's Jacobian is singular";
                return rc < 0 ? NEWTON_FAILED : NEWTON_STUCK;
            }
            fresh = 1;
        }
        for (;;) {
            for (int i = 0; i < n; i++) {
                nw->d[i] = -nw->F[i];
            }
            LAPACKE_dgetrs(LAPACK_COL_MAJOR, 'N', n, 1, nw->J, n, nw->ipiv, nw->d, n);
            dn = inf_norm(n, nw->d);
            cap = 1e3 * fmax(1.0, inf_norm(n, z));
            if (dn > cap) {
                for (int i = 0; i < n; i++) {
                    nw->d[i] *= cap / dn;
                }
                dn = cap;
            }
            lam = 1;
            while (dn == dn && lam * dn > 4 * DBL_EPSILON * fmax(1.0, inf_norm(n, z))) {
                double st;
                for (int i = 0; i < n; i++) {
                    nw->zt[i] = z[i] + lam * nw->d[i];
                }
                st = eval(nw, nw->zt, nw->Ft);
                if (st < 0) {
                    return NEWTON_FAILED;
                }
                phi = merit(nw, nw->Ft);
                /* Armijo's rule even for a point that passes the residual test: far from 0
                 * the test's rtol |z| lets a bounded F pass without being any smaller. */
                if (phi <= (1.0 - 2e-4 * lam) * phi0) {
                    *s = st;
                    accepted = 1;
                    break;
                }
                if (!fresh) {
                    break;
                }
                /* The minimum of the quadratic through phi(0), phi'(0) = -2 phi(0) and
                 * phi(lam), kept within [0.1, 0.5] lam. */
                {
                    double c = (phi - phi0 + 2 * lam * phi0) / (lam * lam);
                    double next = isfinite(c) && c > 0 ? phi0 / c : 0.1 * lam;
                    lam = fmin(fmax(next, 0.1 * lam), 0.5 * lam);
                }
            }
            if (accepted || fresh) {
                break;
            }
            /* The reused Jacobian failed its full step: a fresh one at the same point. */
            {
                int rc = refresh(nw, z);
                if (rc != 0) {
                    *why = "the loop's Jacobian is singular";
                    return rc < 0 ? NEWTON_FAILED : NEWTON_STUCK;
                }
                fresh = 1;
            }
        }
        if (!accepted) {
            *why = "the line search found no decrease of the residual along the Newton step";
            return NEWTON_STUCK;
        }
        memcpy(z, nw->zt, (size_t)n * sizeof *z);
        memcpy(nw->F, nw->Ft, (size_t)n * sizeof *z);
        if (*s <= 1.0) {
            return NEWTON_OK;
        }
        stale = !(lam == 1 && phi <= 0.01 * phi0);
        /* Fresh Jacobians and a merit falling by less than a tenth, three times running:
         * Newton is creeping into a minimum of |F| that is not a root (the slope of F goes to
         * 0 there). Leave it to the fallback rather than spend the iteration limit. */
        slow = fresh && phi > 0.9 * phi0 ? slow + 1 : 0;
        if (slow == 3) {
            *why = "stalled, the residual stopped falling (a minimum of |F| that is not a "
                   "root?)";
            return NEWTON_STUCK;
        }
    }
    *why = "no convergence within the iteration limit";
    return NEWTON_STUCK;
}

/* ---- fallback for one unknown: bracket, then Brent ------------------------------------------ */

/* Look for a sign change of F around z0 at distances growing twofold from 1e-2 max(1, |z0|)
 * to 1e12 times that, both sides at each distance. a and fa get a point whose F has the other
 * sign. 0 when found, 1 when not, -1 when the blocks failed. */
static int bracket(lb_newton *nw, double z0, double f0, double *a, double *fa)
{
    double step = 1e-2 * fmax(1.0, fabs(z0));
    for (int k = 0; k < 48; k++, step *= 2) {
        for (int side = 0; side < 2; side++) {
            double x = side ? z0 - step : z0 + step, fx, st;
            st = eval(nw, &x, &fx);
            if (st < 0) {
                return -1;
            }
            /* Only a sign change counts, not a point that passes the residual test: far from
             * 0 the relative tolerance rtol |z| passes any bounded F (y = 1 + y "converges"
             * at y = 1e10), and a bracket proves there is a root. */
            if (fx == fx && (fx == 0 || (fx > 0) != (f0 > 0))) {
                *a = x;
                *fa = fx;
                return 0;
            }
        }
    }
    return 1;
}

/* Brent's method (R. P. Brent, Algorithms for Minimization without Derivatives, 1973, ch. 4,
 * the procedure zero) on [a, b] with F(a), F(b) of opposite signs, stopping at the loop's
 * residual test rather than at an interval width: the answer is a root, not a bracket. When
 * the bracket shrinks to a few ulps without a root, F changes sign by a jump there. */
static int brent(lb_newton *nw, double a, double fa, double b, double fb, int max_iter, int *iters,
                 double *root, const char **why)
{
    double c = a, fc = fa, d = b - a, e = d;
    if (scaled_norm(nw, &fb, &b) <= 1.0) {
        *root = b;
        return 0;
    }
    if (scaled_norm(nw, &fa, &a) <= 1.0) {
        *root = a;
        return 0;
    }
    for (int it = 0; it < max_iter; it++) {
        double tol, xm, st;
        (*iters)++;
        if ((fb > 0) == (fc > 0)) {
            c = a;
            fc = fa;
            d = e = b - a;
        }
        if (fabs(fc) < fabs(fb)) {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        tol = 2 * DBL_EPSILON * fabs(b) + DBL_MIN;
        xm = 0.5 * (c - b);
        if (fabs(xm) <= tol) {
            *why = "F changes sign without a root (a jump in the loop's blocks)";
            return 1;
        }
        if (fabs(e) >= tol && fabs(fa) > fabs(fb)) {
            double p, q, r, s = fb / fa;
            if (a == c) {
                p = 2 * xm * s;
                q = 1 - s;
            } else {
                q = fa / fc;
                r = fb / fc;
                p = s * (2 * xm * q * (q - r) - (b - a) * (r - 1));
                q = (q - 1) * (r - 1) * (s - 1);
            }
            if (p > 0) {
                q = -q;
            } else {
                p = -p;
            }
            if (2 * p < fmin(3 * xm * q - fabs(tol * q), fabs(e * q))) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += fabs(d) > tol ? d : (xm > 0 ? tol : -tol);
        st = eval(nw, &b, &fb);
        if (st < 0) {
            return -1;
        }
        if (st <= 1.0) {
            *root = b;
            return 0;
        }
    }
    *why = "no convergence within the iteration limit";
    return 1;
}

static int scalar_fallback(lb_newton *nw, double *z, int max_iter, int *iters, const char **why)
{
    double z0 = nw->best[0], f0 = nw->bestF[0], a, fa;
    int rc = bracket(nw, z0, f0, &a, &fa);
    if (rc != 0) {
        if (rc > 0) {
            *why = "no sign change of the residual within 1.4e12 max(1, |z|) of the best point";
        }
        return rc;
    }
    return brent(nw, a, fa, z0, f0, max_iter > 100 ? max_iter : 100, iters, z, why);
}

/* ---- fallback for several unknowns: Levenberg-Marquardt ------------------------------------ */

/* From a point where the merit phi (weights in nw->w) is stationary but not 0, a step of
 * 1e-2 max(1, |z_j|) along each axis, both ways: move to the lowest of those points when it is
 * lower. A saddle of the merit (y1^2 + y2^2 = 4 from 0: the Jacobian vanishes with F) is left
 * that way; a true minimum is not. 1 when moved, 0 when not, -1 when the blocks failed. */
static int escape(lb_newton *nw, double *z, double phi)
{
    int n = nw->n, moved = 0;
    double low = phi;
    memcpy(nw->zt, z, (size_t)n * sizeof *z);
    for (int j = 0; j < n; j++) {
        for (int side = 0; side < 2; side++) {
            double m;
            nw->zt[j] = z[j] + (side ? -1e-2 : 1e-2) * fmax(1.0, fabs(z[j]));
            if (eval(nw, nw->zt, nw->Ft) < 0) {
                return -1;
            }
            m = merit(nw, nw->Ft);
            if (m < low) {
                low = m;
                memcpy(nw->d, nw->zt, (size_t)n * sizeof *z); /* d keeps the best probe */
                memcpy(nw->g, nw->Ft, (size_t)n * sizeof *z);
                moved = 1;
            }
        }
        nw->zt[j] = z[j];
    }
    if (moved) {
        memcpy(z, nw->d, (size_t)n * sizeof *z);
        memcpy(nw->F, nw->g, (size_t)n * sizeof *z);
    }
    return moved;
}

/* Minimizes sum (F_i / w_i)^2, weights frozen at each iterate: (A'A + mu D) d = -A'r with
 * A = W J, r = W F and D the running maximum of diag(A'A) (J. J. Moré, The Levenberg-Marquardt
 * algorithm: implementation and theory, 1978), so that unknowns of very different scales are
 * damped alike; mu starts at 1e-3 and follows H. B. Nielsen's update (Damping parameter in
 * Marquardt's method, IMM-REP-1999-05): times max(1/3, 1 - (2 rho - 1)^3) after a good step,
 * times nu (doubling) after a bad one. Where the gradient A'r vanishes (every column of A
 * orthogonal to r, MINPACK's gtol test), the axis probes of escape() get up to three chances;
 * then it is a minimum of the residual that is not a root. */
static int levenberg_marquardt(lb_newton *nw, double *z, int max_iter, int *iters, const char **why)
{
    int n = nw->n;
    size_t nn = (size_t)n * (size_t)n;
    double mu = -1, nu = 2;
    int escapes = 0;
    memcpy(z, nw->best, (size_t)n * sizeof *z);
    memcpy(nw->F, nw->bestF, (size_t)n * sizeof *z);
    for (int it = 0; it < max_iter; it++) {
        double phi, gcos = 0, hmax = 0;
        int flat;
        (*iters)++;
        set_weights(nw, z);
        phi = merit(nw, nw->F);
        if (fd_jacobian(nw, z, nw->F) != 0) {
            return -1;
        }
        for (int j = 0; j < n; j++) { /* A = W J in place; g = A' r */
            double gj = 0;
            for (int i = 0; i < n; i++) {
                nw->J[(size_t)j * (size_t)n + (size_t)i] /= nw->w[i];
                gj += nw->J[(size_t)j * (size_t)n + (size_t)i] * nw->F[i] / nw->w[i];
            }
            nw->g[j] = gj;
        }
        for (int j = 0; j < n; j++) {
            double hjj;
            for (int k = 0; k < n; k++) {
                double h = 0;
                for (int i = 0; i < n; i++) {
                    h += nw->J[(size_t)j * (size_t)n + (size_t)i] *
                         nw->J[(size_t)k * (size_t)n + (size_t)i];
                }
                nw->H[(size_t)k * (size_t)n + (size_t)j] = h;
            }
            hjj = nw->H[(size_t)j * (size_t)n + (size_t)j];
            hmax = fmax(hmax, hjj);
            if (hjj > 0) {
                gcos = fmax(gcos, fabs(nw->g[j]) / sqrt(hjj * phi));
            } else if (!(hjj == 0)) {
                gcos = NAN;
            }
        }
        if (!isfinite(gcos) || !isfinite(hmax)) {
            *why = "the loop's Jacobian is not finite";
            return 1;
        }
        /* flat: the gradient vanishes, or no damping gives a decrease */
        flat = gcos <= 1e-10;
        for (int j = 0; !flat && j < n; j++) {
            double hjj = nw->H[(size_t)j * (size_t)n + (size_t)j];
            /* A column of zeros (an unknown F does not depend on here) still gets damped. */
            double floor = 1e-12 * hmax > 0 ? 1e-12 * hmax : 1.0;
            nw->D[j] = fmax(mu < 0 ? floor : nw->D[j], fmax(hjj, floor));
        }
        if (mu < 0) {
            mu = 1e-3;
        }
        while (!flat) {
            double st, phit, pred = 0;
            memcpy(nw->J, nw->H, nn * sizeof *nw->H); /* J is free until the next iteration */
            for (int j = 0; j < n; j++) {
                nw->J[(size_t)j * (size_t)n + (size_t)j] += mu * nw->D[j];
                nw->d[j] = -nw->g[j];
            }
            if (LAPACKE_dposv(LAPACK_COL_MAJOR, 'U', n, 1, nw->J, n, nw->d, n) != 0) {
                mu *= nu;
                nu *= 2;
            } else {
                for (int i = 0; i < n; i++) {
                    nw->zt[i] = z[i] + nw->d[i];
                    pred += nw->d[i] * (mu * nw->D[i] * nw->d[i] - nw->g[i]);
                }
                st = eval(nw, nw->zt, nw->Ft);
                if (st < 0) {
                    return -1;
                }
                phit = merit(nw, nw->Ft);
                if (st <= 1.0 && phit < phi) { /* lower too, as in Newton's line search */
                    memcpy(z, nw->zt, (size_t)n * sizeof *z);
                    return 0;
                }
                if (phit < phi && pred > 0) {
                    double rho = (phi - phit) / pred, t = 2 * rho - 1;
                    mu *= fmax(1.0 / 3.0, 1 - t * t * t);
                    nu = 2;
                    memcpy(z, nw->zt, (size_t)n * sizeof *z);
                    memcpy(nw->F, nw->Ft, (size_t)n * sizeof *z);
                    break;
                }
                mu *= nu;
                nu *= 2;
            }
            flat = !(mu <= 1e30);
        }
        if (flat) {
            int rc = escapes < 3 ? escape(nw, z, phi) : 0;
            if (rc < 0) {
                return -1;
            }
            if (rc == 0) {
                *why = "stalled at a minimum of the residual that is not a solution";
                return 1;
            }
            escapes++;
            mu = -1;
            nu = 2;
        }
    }
    *why = "no convergence within the iteration limit";
    return 1;
}

/* ---- the solve ---------------------------------------------------------------------------- */

int lb__newton_solve(lb_newton *nw, lb_resid_fn f, void *user, double *z, double rtol, double atol,
                     int max_iter, lb_newton_result *res)
{
    int n = nw->n, rc;
    double s;
    nw->f = f;
    nw->user = user;
    nw->rtol = rtol;
    nw->atol = atol;
    res->iters = 0;
    res->fallback = 0;
    res->why = NULL;
    res->newton_why = NULL;
    res->best = nw->best;
    res->last = nw->last;
    /* The common case first, at no more cost than the test: a warm start that already solves
     * the loop (a linear loop whose inputs have not changed, most stages of a smooth run). */
    if (f(user, z, nw->F) != 0) {
        res->why = "the loop's blocks failed to evaluate";
        res->residual = INFINITY;
        res->evals = 1;
        return NEWTON_FAILED;
    }
    s = scaled_norm(nw, nw->F, z);
    if (s <= 1.0) {
        res->residual = s;
        res->evals = 1;
        return NEWTON_OK;
    }
    /* Otherwise the guess is the first point of the search, and the best so far. */
    nw->evals = 1;
    nw->dirty = 0;
    nw->best_res = s;
    nw->best_merit = 0;
    for (int i = 0; i < n; i++) {
        double r;
        nw->w0[i] = atol + rtol * fabs(z[i]);
        r = nw->F[i] / nw->w0[i];
        nw->best_merit += r * r;
    }
    if (nw->best_merit != nw->best_merit) {
        nw->best_merit = INFINITY;
    }
    memcpy(nw->best, z, (size_t)n * sizeof *z);
    memcpy(nw->bestF, nw->F, (size_t)n * sizeof *z);
    memcpy(nw->last, z, (size_t)n * sizeof *z);
    rc = damped_newton(nw, z, &s, max_iter, &res->iters, &res->newton_why);
    if (rc == NEWTON_STUCK) {
        res->fallback = 1;
        nw->have_lu = 0; /* the fallback may end far from where the factors were taken */
        rc = n == 1 ? scalar_fallback(nw, z, max_iter, &res->iters, &res->why)
                    : levenberg_marquardt(nw, z, max_iter, &res->iters, &res->why);
    }
    if (rc == NEWTON_OK) {
        res->why = NULL;
        /* The loop's outputs must be those of the solution: the last call may have been a
         * difference quotient or another point. */
        if (nw->dirty || memcmp(z, nw->last, (size_t)n * sizeof *z) != 0) {
            if (nw->f(nw->user, z, nw->Ft) != 0) {
                rc = NEWTON_FAILED;
            }
        }
    } else if (rc == NEWTON_STUCK) {
        /* End at the best point, evaluated there, so a retry starts from it and the loop's
         * outputs show it; res->last keeps where the search ended. */
        memcpy(z, nw->best, (size_t)n * sizeof *z);
        if (nw->f(nw->user, z, nw->Ft) != 0) {
            rc = NEWTON_FAILED;
        }
    }
    if (rc == NEWTON_FAILED) {
        res->why = "the loop's blocks failed to evaluate";
    }
    res->residual = nw->best_res;
    res->evals = nw->evals;
    return rc;
}
