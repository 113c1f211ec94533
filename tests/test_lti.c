/*
 * Linear analysis (engine/lti, engine/io/lin_json.c): every reference value is a closed form
 * named next to its check.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "limber/lti.h"
#include "testlib.h"

#define PI 3.14159265358979323846

/* A SISO model from row-major matrices. */
static lb_lti *siso(int n, const double *A, const double *B, const double *C, double D)
{
    lb_lti *md = lb_lti_model_create(NULL, n, 1, 1);
    if (md == NULL) {
        return NULL;
    }
    memcpy(md->A, A, (size_t)n * n * sizeof *A);
    memcpy(md->B, B, (size_t)n * sizeof *B);
    memcpy(md->C, C, (size_t)n * sizeof *C);
    md->D[0] = D;
    lb_lti_model_set_name(md, LB_LTI_INPUT, 0, "u");
    lb_lti_model_set_name(md, LB_LTI_OUTPUT, 0, "y");
    return md;
}

/* wn^2 / (s^2 + 2 zeta wn s + wn^2) in companion form. */
static lb_lti *second_order(double wn, double zeta)
{
    double A[4] = {0, 1, -wn * wn, -2 * zeta * wn}, B[2] = {0, 1}, C[2] = {wn * wn, 0};
    return siso(2, A, B, C, 0.0);
}

static void test_second_order(void)
{
    const double wn = 2.0, zeta = 0.3;
    lb_lti *md = second_order(wn, zeta);
    double re[2], im[2], num[3], den[3], w = wn, mag, ph;
    lb_diag d;
    lb_diag_clear(&d);
    CHECK(md != NULL);
    /* Poles -zeta wn +- j wn sqrt(1 - zeta^2) (closed form of the quadratic). */
    CHECK(lb_lti_poles(md, re, im, &d) == LB_OK);
    CHECK_NEAR(re[0], -zeta * wn, 1e-12);
    CHECK_NEAR(re[1], -zeta * wn, 1e-12);
    CHECK_NEAR(im[0], -wn * sqrt(1 - zeta * zeta), 1e-12);
    CHECK_NEAR(im[1], wn * sqrt(1 - zeta * zeta), 1e-12);
    /* num = wn^2, den = s^2 + 2 zeta wn s + wn^2 exactly (coefficients of the definition). */
    CHECK(lb_lti_tf(md, 0, 0, num, den, &d) == LB_OK);
    CHECK(num[0] == 0.0);
    CHECK_NEAR(num[1], 0.0, 1e-13);
    CHECK_NEAR(num[2], wn * wn, 1e-12);
    CHECK_NEAR(den[0], 1.0, 0.0);
    CHECK_NEAR(den[1], 2 * zeta * wn, 1e-13);
    CHECK_NEAR(den[2], wn * wn, 1e-12);
    /* |G(j wn)| = 1 / (2 zeta), phase -90 deg at wn. */
    CHECK(lb_lti_freqresp(md, 0, 0, &w, 1, &mag, &ph, &d) == LB_OK);
    CHECK_NEAR(mag, 20 * log10(1 / (2 * zeta)), 1e-10);
    CHECK_NEAR(ph, -90.0, 1e-10);
    lb_lti_model_destroy(md);
}

static void test_tf_feedthrough_and_zero(void)
{
    /* (s + 3) / ((s + 1)(s + 2)) = (s + 3) / (s^2 + 3 s + 2), controllable companion form. */
    double A[4] = {0, 1, -2, -3}, B[2] = {0, 1}, C[2] = {3, 1};
    lb_lti *md = siso(2, A, B, C, 0.0);
    double num[3], den[3], zr[3], zi[3];
    int nz = -1;
    lb_diag d;
    lb_diag_clear(&d);
    CHECK(lb_lti_tf(md, 0, 0, num, den, &d) == LB_OK);
    CHECK_NEAR(num[0], 0.0, 0.0);
    CHECK_NEAR(num[1], 1.0, 1e-12);
    CHECK_NEAR(num[2], 3.0, 1e-12);
    CHECK_NEAR(den[1], 3.0, 1e-12);
    CHECK_NEAR(den[2], 2.0, 1e-12);
    /* Transmission zero at -3 (root of the numerator). */
    CHECK(lb_lti_zeros(md, 0, 0, zr, zi, &nz, &d) == LB_OK);
    CHECK(nz == 1);
    CHECK_NEAR(zr[0], -3.0, 1e-10);
    CHECK_NEAR(zi[0], 0.0, 1e-12);
    /* The whole (square) system gives the same zero. */
    CHECK(lb_lti_zeros(md, -1, -1, zr, zi, &nz, &d) == LB_OK);
    CHECK(nz == 1 && fabs(zr[0] + 3.0) < 1e-10);
    lb_lti_model_destroy(md);

    /* G = 1 + 2 / (s + 1) = (s + 3) / (s + 1): a = -1, b = 1, c = 2, d = 1. */
    {
        double a1 = -1, b1 = 1, c1 = 2;
        md = siso(1, &a1, &b1, &c1, 1.0);
        CHECK(lb_lti_tf(md, 0, 0, num, den, &d) == LB_OK);
        CHECK_NEAR(num[0], 1.0, 1e-14);
        CHECK_NEAR(num[1], 3.0, 1e-13);
        CHECK_NEAR(den[1], 1.0, 1e-14);
        CHECK(lb_lti_zeros(md, 0, 0, zr, zi, &nz, &d) == LB_OK);
        CHECK(nz == 1 && fabs(zr[0] + 3.0) < 1e-12);
        lb_lti_model_destroy(md);
    }
    /* Bad pair index. */
    md = second_order(1, 0.5);
    CHECK(lb_lti_tf(md, 1, 0, num, den, &d) == LB_ERR_USAGE);
    CHECK(strstr(d.message, "input index 1") != NULL);
    lb_lti_model_destroy(md);
}

/* L(s) = K / (s (s + 1)(s + 2)) as a chain: s^3 + 3 s^2 + 2 s. */
static lb_lti *loop_type1(double K)
{
    double A[9] = {0, 1, 0, 0, 0, 1, 0, -2, -3}, B[3] = {0, 0, 1}, C[3] = {K, 0, 0};
    return siso(3, A, B, C, 0.0);
}

static void test_margins(void)
{
    lb_lti_margins mg;
    lb_diag d;
    lb_lti *md;
    double gr, gi;
    lb_diag_clear(&d);

    /* K / (s (s+1)(s+2)): phase -90 - atan w - atan(w/2) = -180 at w = sqrt 2, where
     * |L| = K / 6, so GM = 6 / K (Routh-Hurwitz gives the same critical gain 6). */
    md = loop_type1(2.0);
    CHECK(lb_lti_margins_compute(md, 0, 0, 0, 0, &mg, &d) == LB_OK);
    CHECK(mg.n_phase_cross == 1);
    CHECK_NEAR(mg.w_phase_cross, sqrt(2.0), 1e-9);
    CHECK_NEAR(mg.gain_margin, 3.0, 1e-6);
    CHECK_NEAR(mg.gain_margin_db, 20 * log10(3.0), 1e-6);
    CHECK(mg.n_gain_cross == 1);
    /* At the gain crossover |L| = 1 and PM = 180 + arg L. */
    CHECK(lb_lti_eval(md, 0, 0, 0, mg.w_gain_cross, &gr, &gi, &d) == LB_OK);
    CHECK_NEAR(hypot(gr, gi), 1.0, 1e-9);
    CHECK_NEAR(mg.phase_margin_deg, 180 + atan2(gi, gr) * 180 / PI, 1e-9);
    lb_lti_margins_free(&mg);
    lb_lti_model_destroy(md);

    /* K / (s + 1)^3: -3 atan w = -180 at w = sqrt 3, |L| = K / 8 there, GM = 8 / K. */
    {
        double A[9] = {0, 1, 0, 0, 0, 1, -1, -3, -3}, B[3] = {0, 0, 1}, C[3] = {4, 0, 0};
        md = siso(3, A, B, C, 0.0);
        CHECK(lb_lti_margins_compute(md, 0, 0, 0, 0, &mg, &d) == LB_OK);
        CHECK_NEAR(mg.w_phase_cross, sqrt(3.0), 1e-9);
        CHECK_NEAR(mg.gain_margin, 2.0, 1e-6);
        /* |L| = 1: 16 = (1 + w^2)^3, w = sqrt(16^(1/3) - 1); PM = 180 - 3 atan w. */
        {
            double wc = sqrt(pow(16.0, 1.0 / 3.0) - 1.0);
            CHECK_NEAR(mg.w_gain_cross, wc, 1e-9);
            CHECK_NEAR(mg.phase_margin_deg, 180 - 3 * atan(wc) * 180 / PI, 1e-6);
        }
        lb_lti_margins_free(&mg);
        lb_lti_model_destroy(md);
    }

    /* 1 / (s (s + 1)): |L| = 1 at w^2 = (-1 + sqrt 5) / 2, PM = 180 - 90 - atan w; the phase
     * only tends to -180, so there is no phase crossover (GM infinite). */
    {
        double A[4] = {0, 1, 0, -1}, B[2] = {0, 1}, C[2] = {1, 0};
        double wc = sqrt((-1 + sqrt(5.0)) / 2);
        md = siso(2, A, B, C, 0.0);
        CHECK(lb_lti_margins_compute(md, 0, 0, 0, 0, &mg, &d) == LB_OK);
        CHECK_NEAR(mg.w_gain_cross, wc, 1e-9);
        CHECK_NEAR(mg.phase_margin_deg, 90 - atan(wc) * 180 / PI, 1e-6);
        CHECK(mg.n_phase_cross == 0);
        CHECK(isinf(mg.gain_margin) && isnan(mg.w_phase_cross));
        lb_lti_margins_free(&mg);
        lb_lti_model_destroy(md);
    }
}

/* The series connection g2 * g1 (g1 first) of two SISO models: x = (x1, x2). */
static lb_lti *series(const lb_lti *g1, const lb_lti *g2)
{
    int n1 = g1->n, n2 = g2->n, n = n1 + n2;
    lb_lti *md = lb_lti_model_create(NULL, n, 1, 1);
    if (md == NULL) {
        return NULL;
    }
    for (int i = 0; i < n1; i++) {
        for (int j = 0; j < n1; j++) {
            md->A[i * n + j] = g1->A[i * n1 + j];
        }
        md->B[i] = g1->B[i];
    }
    for (int i = 0; i < n2; i++) {
        for (int j = 0; j < n2; j++) {
            md->A[(n1 + i) * n + n1 + j] = g2->A[i * n2 + j];
        }
        for (int j = 0; j < n1; j++) {
            md->A[(n1 + i) * n + j] = g2->B[i] * g1->C[j]; /* x2' gets B2 y1 */
        }
        md->B[n1 + i] = g2->B[i] * g1->D[0];
        md->C[n1 + i] = g2->C[i];
    }
    for (int j = 0; j < n1; j++) {
        md->C[j] = g2->D[0] * g1->C[j];
    }
    md->D[0] = g2->D[0] * g1->D[0];
    return md;
}

/* A rigid, aerodynamically unstable vehicle under a PD law, L(s) = K (1 + Td s) / (s^2 - a):
 * theta'' = a theta + delta with a > 0 (the static instability, A6 of the paper's notation) and
 * delta = -K (theta + Td theta') (K = K1 K_theta). The closed loop s^2 + K Td s + (K - a) is
 * stable iff K > a (and K Td > 0), so the loop gain may drop by the factor a / K before the
 * vehicle diverges through s = 0: L(0) = -K / a is a phase crossover at w = 0 with gain margin
 * a / K < 1. The actuator wa^2 / (s^2 + 2 za wa s + wa^2) and a first-order Pade delay
 * (1 - s tau/2) / (1 + s tau/2) have unit DC gain, so they leave L(0) and the margin alone. */
static lb_lti *rigid_pd(double a, double K, double Td)
{
    double A[4] = {0, 1, a, 0}, B[2] = {0, 1}, C[2] = {K, K * Td};
    return siso(2, A, B, C, 0.0);
}

static void test_allmargins(void)
{
    lb_lti_allmargins mg;
    lb_lti_margins old;
    lb_diag d;
    lb_lti *md;
    lb_diag_clear(&d);

    /* (1) The bare rigid PD loop, a = 2, K = 5, Td = 0.5. Lower GM a/K = 0.4 at w = 0. |L| = 1
     * where K^2 (1 + Td^2 w^2) = (w^2 + a)^2, i.e. w^4 + (2a - K^2 Td^2) w^2 + a^2 - K^2 = 0, and
     * arg L = -180 + atan(Td w) there (1 / (s^2 - a) is real negative on the axis), so
     * PM = atan(Td w) and the delay margin is PM (rad) / w. Closed-loop poles: the roots of
     * s^2 + 2.5 s + 3, -1.25 +- j sqrt(3 - 1.5625). */
    {
        const double a = 2, K = 5, Td = 0.5, p = 2 * a - K * K * Td * Td, q = a * a - K * K;
        const double wc = sqrt((-p + sqrt(p * p - 4 * q)) / 2), pm = atan(Td * wc);
        md = rigid_pd(a, K, Td);
        CHECK(lb_lti_allmargins_compute(md, 0, 0, 0, 0, &mg, &d) == LB_OK);
        CHECK(mg.n_cross == 2);
        CHECK(mg.cross[0].kind == LB_LTI_CROSS_PHASE && mg.cross[0].w == 0.0);
        CHECK_NEAR(mg.cross[0].gm, a / K, 1e-14);
        CHECK_NEAR(mg.gm_low, a / K, 1e-14);
        CHECK_NEAR(mg.gm_low_db, 20 * log10(a / K), 1e-12);
        CHECK(mg.w_gm_low == 0.0);
        CHECK(isinf(mg.gm_up) && isnan(mg.w_gm_up));
        CHECK(mg.cross[1].kind == LB_LTI_CROSS_GAIN);
        CHECK_NEAR(mg.w_pm, wc, 1e-10);
        CHECK_NEAR(mg.pm_deg, pm * 180 / PI, 1e-8);
        CHECK_NEAR(mg.delay_margin, pm / wc, 1e-10);
        CHECK(mg.stable && mg.n_unstable == 0 && mg.n_poles == 2);
        CHECK_NEAR(mg.pole_re[0], -1.25, 1e-12);
        CHECK_NEAR(fabs(mg.pole_im[0]), sqrt(3 - 1.5625), 1e-12);
        CHECK_NEAR(mg.max_re, -1.25, 1e-12);
        lb_lti_allmargins_free(&mg);
        lb_lti_allmargins_free(&mg); /* twice is safe */
        /* The old interface lists the DC crossover first. */
        CHECK(lb_lti_margins_compute(md, 0, 0, 0, 0, &old, &d) == LB_OK);
        CHECK(old.n_phase_cross == 1 && old.phase_cross_w[0] == 0.0);
        CHECK_NEAR(old.gain_margin, a / K, 1e-14);
        lb_lti_margins_free(&old);
        lb_lti_model_destroy(md);
    }

    /* (2) With the actuator and the Pade delay, at four "instants" of a flight (a and K vary):
     * the lower gain margin is still a / K (to 1e-6 relative, the requirement; it is
     * evaluated at s = 0 directly, so it holds to rounding). */
    {
        const double as[4] = {0.8, 2.0, 3.5, 1.2}, Ks[4] = {2.4, 5.0, 6.0, 3.0};
        const double wa = 50, za = 0.7, tau = 0.02;
        double Aa[4] = {0, 1, -wa * wa, -2 * za * wa}, Ba[2] = {0, 1}, Ca[2] = {wa * wa, 0};
        double Ap[1] = {-2 / tau}, Bp[1] = {1}, Cp[1] = {4 / tau}; /* -1 + (4/tau)/(s + 2/tau) */
        lb_lti *act = siso(2, Aa, Ba, Ca, 0.0), *pade = siso(1, Ap, Bp, Cp, -1.0);
        for (int k = 0; k < 4; k++) {
            lb_lti *pd = rigid_pd(as[k], Ks[k], 0.6), *l1 = series(act, pade);
            md = l1 != NULL && pd != NULL ? series(l1, pd) : NULL;
            CHECK(md != NULL && md->n == 5);
            CHECK(lb_lti_allmargins_compute(md, 0, 0, 0, 0, &mg, &d) == LB_OK);
            CHECK(mg.w_gm_low == 0.0);
            CHECK(fabs(mg.gm_low / (as[k] / Ks[k]) - 1) < 1e-6);
            CHECK(mg.stable);
            CHECK(isfinite(mg.gm_up) && mg.gm_up > 1); /* the actuator and delay lag */
            /* Scaling the gain just inside and outside (gm_low, gm_up) moves the loop across
             * the stability boundary: the closed-loop poles agree with the margins. */
            for (int side = 0; side < 2; side++) {
                double f = side == 0 ? mg.gm_low : mg.gm_up, kk[2] = {1.001, 0.999};
                for (int j = 0; j < 2; j++) {
                    lb_lti *sc = lb_lti_model_copy(md);
                    lb_lti_allmargins m2;
                    for (int i = 0; sc != NULL && i < sc->n; i++) {
                        sc->C[i] *= f * kk[j];
                    }
                    CHECK(lb_lti_allmargins_compute(sc, 0, 0, 0, 0, &m2, &d) == LB_OK);
                    CHECK(m2.stable == (side == 0 ? j == 0 : j == 1));
                    lb_lti_allmargins_free(&m2);
                    lb_lti_model_destroy(sc);
                }
            }
            lb_lti_allmargins_free(&mg);
            lb_lti_model_destroy(md);
            lb_lti_model_destroy(pd);
            lb_lti_model_destroy(l1);
        }
        lb_lti_model_destroy(act);
        lb_lti_model_destroy(pade);
    }

    /* (3) Delay margin of K / s: |L| = 1 at w = K with PM = 90 deg, so the delay margin is
     * (pi/2) / K (s + K e^{-s tau} has roots on the axis from tau = pi / (2K) on). With a
     * first-order Pade delay, all-pass, the crossover stays at w = K and the phase loses
     * 2 atan(K tau / 2): PM = 90 - 2 atan(K tau / 2) deg. */
    {
        const double K = 4, tau = 0.1;
        double A0[1] = {0}, B0[1] = {1}, C0[1] = {K};
        double Ap[2 * 2] = {0, 0, K, -2 / tau}, Bp[2] = {1, 0}, Cp[2] = {-K, 4 / tau};
        md = siso(1, A0, B0, C0, 0.0);
        CHECK(lb_lti_allmargins_compute(md, 0, 0, 0, 0, &mg, &d) == LB_OK);
        CHECK(mg.n_cross == 1);
        CHECK_NEAR(mg.w_dm, K, 1e-11);
        CHECK_NEAR(mg.pm_deg, 90, 1e-9);
        CHECK_NEAR(mg.delay_margin, PI / (2 * K), 1e-12);
        CHECK(mg.stable);
        lb_lti_allmargins_free(&mg);
        lb_lti_model_destroy(md);
        /* K/s then (-1 + (4/tau)/(s + 2/tau)): x1' = u, x2' = K x1 - (2/tau) x2,
         * y = -K x1 + (4/tau) x2. */
        md = siso(2, Ap, Bp, Cp, 0.0);
        CHECK(lb_lti_allmargins_compute(md, 0, 0, 0, 0, &mg, &d) == LB_OK);
        {
            double pm = PI / 2 - 2 * atan(K * tau / 2);
            CHECK_NEAR(mg.w_pm, K, 1e-10);
            CHECK_NEAR(mg.pm_deg, pm * 180 / PI, 1e-8);
            CHECK_NEAR(mg.delay_margin, pm / K, 1e-10);
        }
        lb_lti_allmargins_free(&mg);
        lb_lti_model_destroy(md);
    }

    /* (4) The high-frequency end: L = -0.5 + 2 / (s + 1) has L(inf) = d = -0.5, a phase
     * crossover at w = inf with GM 2. 1 + k L has its pole at -1 - 2k / (1 - 0.5 k), which runs
     * to -inf as k -> 2 and comes back from +inf: unstable beyond k = 2. Closed loop at k = 1:
     * -1 - 2 / 0.5 = -5. */
    {
        double A[1] = {-1}, B[1] = {1}, C[1] = {2};
        md = siso(1, A, B, C, -0.5);
        CHECK(lb_lti_allmargins_compute(md, 0, 0, 0, 0, &mg, &d) == LB_OK);
        CHECK(mg.n_cross >= 1 && isinf(mg.cross[mg.n_cross - 1].w));
        CHECK_NEAR(mg.gm_up, 2.0, 1e-14);
        CHECK(isinf(mg.w_gm_up));
        CHECK(mg.n_poles == 1 && mg.stable);
        CHECK_NEAR(mg.pole_re[0], -5, 1e-13);
        lb_lti_allmargins_free(&mg);
        lb_lti_model_destroy(md);
        /* d = -1: 1 + d = 0, no closed loop to speak of. */
        md = siso(1, A, B, C, -1.0);
        lb_diag_clear(&d);
        CHECK(lb_lti_allmargins_compute(md, 0, 0, 0, 0, &mg, &d) == LB_ERR_MODEL);
        CHECK(strstr(d.message, "not well posed") != NULL);
        CHECK(mg.cross == NULL && mg.pole_re == NULL);
        lb_lti_model_destroy(md);
        lb_diag_clear(&d);
    }

    /* (5) An unstable loop is never called stable: K / (s (s+1)(s+2)) with K = 8 > 6 (Routh).
     * Its only phase crossover (w = sqrt 2) has GM 6/8 < 1, a lower margin with nothing above:
     * the closed loop s^3 + 3 s^2 + 2 s + 8 has two poles in the right half plane. */
    {
        md = loop_type1(8.0);
        CHECK(lb_lti_allmargins_compute(md, 0, 0, 0, 0, &mg, &d) == LB_OK);
        CHECK_NEAR(mg.gm_low, 0.75, 1e-9);
        CHECK_NEAR(mg.w_gm_low, sqrt(2.0), 1e-9);
        CHECK(!mg.stable && mg.n_unstable == 2 && mg.max_re > 0);
        lb_lti_allmargins_free(&mg);
        lb_lti_model_destroy(md);
    }
}

static void test_unwrapped_phase(void)
{
    /* 1 / s^3: phase -270 at every frequency (three integrators), not +90. */
    double A[9] = {0, 1, 0, 0, 0, 1, 0, 0, 0}, B[3] = {0, 0, 1}, C[3] = {1, 0, 0};
    double w[3] = {0.1, 1, 10}, mag[3], ph[3];
    lb_lti *md = siso(3, A, B, C, 0.0);
    lb_diag d;
    lb_diag_clear(&d);
    CHECK(lb_lti_freqresp(md, 0, 0, w, 3, mag, ph, &d) == LB_OK);
    for (int i = 0; i < 3; i++) {
        CHECK_NEAR(ph[i], -270.0, 1e-9);
        CHECK_NEAR(mag[i], -60 * log10(w[i]), 1e-9);
    }
    lb_lti_model_destroy(md);

    /* 1 / (s + 1)^4 sweeps to -360: phase -4 atan w (sum of four first-order lags). */
    {
        double A4[16] = {0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, -1, -4, -6, -4};
        double B4[4] = {0, 0, 0, 1}, C4[4] = {1, 0, 0, 0}, ww[200], m4[200], p4[200];
        md = siso(4, A4, B4, C4, 0.0);
        for (int i = 0; i < 200; i++) {
            ww[i] = 1e-2 * pow(1e4, i / 199.0);
        }
        CHECK(lb_lti_freqresp(md, 0, 0, ww, 200, m4, p4, &d) == LB_OK);
        for (int i = 0; i < 200; i += 37) {
            CHECK_NEAR(p4[i], -4 * atan(ww[i]) * 180 / PI, 1e-9);
        }
        lb_lti_model_destroy(md);
    }
}

static void test_time(void)
{
    lb_diag d;
    double y[501];
    lb_diag_clear(&d);
    /* First order 1 / (tau s + 1): step 1 - exp(-t / tau), impulse exp(-t / tau) / tau. */
    {
        const double tau = 0.7;
        double a = -1 / tau, b = 1, c = 1 / tau;
        lb_lti *md = siso(1, &a, &b, &c, 0.0);
        CHECK(lb_lti_step(md, 0, 5.0, 501, y, &d) == LB_OK);
        for (int k = 0; k < 501; k += 50) {
            double t = 5.0 * k / 500;
            CHECK_NEAR(y[k], 1 - exp(-t / tau), 1e-9);
        }
        CHECK(lb_lti_impulse(md, 0, 5.0, 501, y, &d) == LB_OK);
        for (int k = 0; k < 501; k += 50) {
            double t = 5.0 * k / 500;
            CHECK_NEAR(y[k], exp(-t / tau) / tau, 1e-9);
        }
        lb_lti_model_destroy(md);
    }
    /* Underdamped second order: 1 - e^{-zeta wn t} (cos wd t + zeta / sqrt(1 - zeta^2) sin wd t),
     * wd = wn sqrt(1 - zeta^2) (Ogata, Modern Control Engineering, sec. 5-3). */
    {
        const double wn = 3.0, zeta = 0.2, wd = wn * sqrt(1 - zeta * zeta);
        lb_lti *md = second_order(wn, zeta);
        CHECK(lb_lti_step(md, 0, 10.0, 501, y, &d) == LB_OK);
        for (int k = 0; k < 501; k += 25) {
            double t = 10.0 * k / 500;
            double ref = 1 - exp(-zeta * wn * t) *
                                 (cos(wd * t) + zeta / sqrt(1 - zeta * zeta) * sin(wd * t));
            CHECK_NEAR(y[k], ref, 1e-9);
        }
        CHECK(lb_lti_default_t_end(md) > 8 / (zeta * wn) - 1e-9);
        CHECK(lb_lti_step(md, 0, -1.0, 501, y, &d) == LB_ERR_USAGE);
        lb_lti_model_destroy(md);
    }
}

static void test_modes(void)
{
    /* Two masses (m = 1) each on its own spring to ground, k1 = 1 and k2 = 100, coupled by a
     * weak spring kc = 0.01. States x1, v1, x2, v2. The squared natural frequencies are the
     * eigenvalues of K = [k1 + kc, -kc; -kc, k2 + kc]: w^2 = (tr -+ sqrt(tr^2 - 4 det)) / 2.
     * The slow mode lives on mass 1, the fast one on mass 2. */
    const double k1 = 1, k2 = 100, kc = 0.01;
    double tr = k1 + k2 + 2 * kc, det = (k1 + kc) * (k2 + kc) - kc * kc;
    double w1 = sqrt((tr - sqrt(tr * tr - 4 * det)) / 2),
           w2 = sqrt((tr + sqrt(tr * tr - 4 * det)) / 2);
    lb_lti *md = lb_lti_model_create(NULL, 4, 1, 1);
    lb_lti_mode *modes = NULL;
    int nm = 0;
    lb_diag d;
    const char *names[4] = {"m1.x", "m1.v", "m2.x", "m2.v"};
    double A[16] = {0, 1, 0, 0, -(k1 + kc), 0, kc, 0, 0, 0, 0, 1, kc, 0, -(k2 + kc), 0};

    lb_diag_clear(&d);
    memcpy(md->A, A, sizeof A);
    for (int i = 0; i < 4; i++) {
        lb_lti_model_set_name(md, LB_LTI_STATE, i, names[i]);
    }
    CHECK(lb_lti_modes(md, &modes, &nm, &d) == LB_OK);
    CHECK(nm == 2);
    if (nm == 2) {
        CHECK_NEAR(modes[0].wn, w1, 1e-9);
        CHECK_NEAR(modes[1].wn, w2, 1e-9);
        CHECK_NEAR(modes[0].zeta, 0.0, 1e-9);
        CHECK(modes[0].im > 0);
        /* Undamped oscillator: position and velocity share the participation equally. */
        CHECK(modes[0].order[0] <= 1 && modes[0].order[1] <= 1);
        CHECK(modes[1].order[0] >= 2 && modes[1].order[1] >= 2);
        CHECK(modes[0].participation[0] > 0.49 && modes[0].participation[2] < 0.01);
        CHECK(modes[1].participation[3] > 0.49);
        CHECK_NEAR(modes[0].participation[0] + modes[0].participation[1] +
                       modes[0].participation[2] + modes[0].participation[3],
                   1.0, 1e-12);
    }
    lb_lti_modes_free(NULL, modes, nm);
    lb_lti_model_destroy(md);

    /* Damping of the second order system is zeta (definition of the standard form). */
    md = second_order(2.0, 0.3);
    CHECK(lb_lti_modes(md, &modes, &nm, &d) == LB_OK);
    CHECK(nm == 1);
    if (nm == 1) {
        CHECK_NEAR(modes[0].wn, 2.0, 1e-12);
        CHECK_NEAR(modes[0].zeta, 0.3, 1e-12);
    }
    lb_lti_modes_free(NULL, modes, nm);
    lb_lti_model_destroy(md);
}

static lb_lti_set *sample_set(void)
{
    lb_lti_set *s = lb_lti_set_create(NULL, "pitch \"loop\"", "0123abcd", NULL);
    for (int k = 0; k < 2; k++) {
        lb_lti *md = lb_lti_model_create(NULL, 2, 1, 2);
        double v[] = {0.1, 1.0 / 3.0, -0.0, 1e-300, 2.5e17, -7, PI, 1e-5};
        md->t = 2.5 * k;
        for (int i = 0; i < 4; i++) {
            md->A[i] = v[(i + k) % 8];
        }
        md->B[0] = 1, md->B[1] = v[5];
        md->C[0] = v[6], md->C[3] = v[7];
        md->D[1] = 0.25;
        md->x0[1] = 9.75, md->u0[0] = -1, md->y0[1] = v[1];
        lb_lti_model_set_name(md, LB_LTI_STATE, 0, "plant.x1");
        lb_lti_model_set_name(md, LB_LTI_STATE, 1, "plant.x\\2");
        lb_lti_model_set_name(md, LB_LTI_INPUT, 0, "ctrl.y");
        lb_lti_model_set_name(md, LB_LTI_OUTPUT, 0, "plant.y");
        lb_lti_model_set_name(md, LB_LTI_OUTPUT, 1, "sensor.y");
        lb_lti_model_add_method(md, "plant", "exact");
        lb_lti_model_add_method(md, "fcn", "numeric");
        lb_lti_set_append(s, md);
    }
    return s;
}

static int same_model(const lb_lti *a, const lb_lti *b)
{
    int ok = a->n == b->n && a->m == b->m && a->p == b->p && a->t == b->t &&
             a->n_methods == b->n_methods;
    size_t n = (size_t)a->n, m = (size_t)a->m, p = (size_t)a->p;
    if (!ok) {
        return 0;
    }
    ok = memcmp(a->A, b->A, n * n * sizeof(double)) == 0 &&
         memcmp(a->B, b->B, n * m * sizeof(double)) == 0 &&
         memcmp(a->C, b->C, p * n * sizeof(double)) == 0 &&
         memcmp(a->D, b->D, p * m * sizeof(double)) == 0 &&
         memcmp(a->x0, b->x0, n * sizeof(double)) == 0 &&
         memcmp(a->y0, b->y0, p * sizeof(double)) == 0;
    for (int i = 0; ok && i < a->n; i++) {
        ok = strcmp(a->states[i], b->states[i]) == 0;
    }
    for (int i = 0; ok && i < a->p; i++) {
        ok = strcmp(a->outputs[i], b->outputs[i]) == 0;
    }
    for (int i = 0; ok && i < a->n_methods; i++) {
        ok = strcmp(a->method_blocks[i], b->method_blocks[i]) == 0 &&
             strcmp(a->method_names[i], b->method_names[i]) == 0;
    }
    return ok;
}

static void test_roundtrip(void)
{
    lb_lti_set *s = sample_set(), *back = NULL, *back2 = NULL;
    char *text = NULL, *text2 = NULL;
#ifdef LIMBER_BINARY_DIR
    const char *path = LIMBER_BINARY_DIR "/test_lti_roundtrip.lin.json";
#else
    const char *path = "test_lti_roundtrip.lin.json";
#endif
    lb_diag d;
    lb_diag_clear(&d);
    CHECK(lb_lti_write_string(s, &text, &d) == LB_OK);
    CHECK(text != NULL && lb_lti_load_string(NULL, text, strlen(text), "mem", &back, &d) == LB_OK);
    CHECK(back != NULL && back->n == 2);
    if (back != NULL && back->n == 2) {
        CHECK(same_model(s->models[0], back->models[0]));
        CHECK(same_model(s->models[1], back->models[1]));
        CHECK(strcmp(back->model, "pitch \"loop\"") == 0);
        CHECK(strcmp(back->model_hash, "0123abcd") == 0);
        CHECK(strcmp(back->limber_version, LB_VERSION_STRING) == 0);
        CHECK(signbit(back->models[0]->A[2]));
        /* Writing what was read gives the same text. */
        CHECK(lb_lti_write_string(back, &text2, &d) == LB_OK);
        CHECK(text2 != NULL && strcmp(text, text2) == 0);
    }
    CHECK(lb_lti_save(s, path, &d) == LB_OK);
    CHECK(lb_lti_load(NULL, path, &back2, &d) == LB_OK);
    CHECK(back2 != NULL && back2->n == 2 && same_model(s->models[1], back2->models[1]));
    remove(path);
    {
        lb_lti *c = lb_lti_model_copy(s->models[1]);
        CHECK(c != NULL && same_model(c, s->models[1]));
        lb_lti_model_destroy(c);
    }
    /* Non-finite entries are refused on write. */
    s->models[1]->C[2] = NAN;
    lb_free(NULL, text2);
    text2 = NULL;
    CHECK(lb_lti_write_string(s, &text2, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "C[1][0]") != NULL);
    lb_free(NULL, text);
    lb_free(NULL, text2);
    lb_lti_set_destroy(s);
    lb_lti_set_destroy(back);
    lb_lti_set_destroy(back2);
}

/* Load text expected to fail; returns the status and leaves the message in d. */
static lb_status load_bad(const char *text, lb_diag *d)
{
    lb_lti_set *s = NULL;
    lb_status st;
    lb_diag_clear(d);
    st = lb_lti_load_string(NULL, text, strlen(text), "bad.lin.json", &s, d);
    CHECK(s == NULL);
    lb_lti_set_destroy(s);
    return st;
}

static void test_bad_input(void)
{
    lb_diag d;
    lb_lti_set *s = NULL;
    const char *sizes = "{\"models\": [{\"t\": 0,\n \"states\": [\"a\", \"b\", \"c\"], "
                        "\"inputs\": [\"u\"], \"outputs\": [\"y\"],\n"
                        " \"A\": [[0, 1, 0], [0, 0, 1]], \"B\": [[0], [0], [1]],"
                        " \"C\": [[1, 0, 0]], \"D\": [[0]]}]}";
    char buf[2048];

    CHECK(load_bad("{\"models\": [ {\"t\": 1,, } ]}", &d) == LB_ERR_PARSE);
    CHECK(strcmp(d.file, "bad.lin.json") == 0 && d.line == 1);
    CHECK(load_bad(sizes, &d) == LB_ERR_MODEL);
    CHECK(strcmp(d.pointer, "/models/0/A") == 0);
    CHECK(d.line == 3);
    CHECK(strstr(d.message, "A has 2 rows, expected 3") != NULL);
    lb_diag_format(&d, buf, sizeof buf);
    CHECK(strstr(buf, "bad.lin.json:3:") == buf);
    CHECK(load_bad("{\"models\": [{\"states\": [\"a\"], \"inputs\": [], \"outputs\": [],"
                   " \"A\": [[1, \"x\"]], \"B\": [], \"C\": [], \"D\": []}]}",
                   &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "row 0 of A has 2 entries, expected 1") != NULL);
    CHECK(load_bad("{\"models\": [{\"states\": [\"a\"], \"inputs\": [], \"outputs\": [],"
                   " \"A\": [[\"x\"]], \"B\": [], \"C\": [], \"D\": []}]}",
                   &d) == LB_ERR_MODEL);
    CHECK(strcmp(d.pointer, "/models/0/A/0/0") == 0);
    CHECK(load_bad("{\"models\": [{\"states\": [\"a\"], \"inputs\": [], \"outputs\": [],"
                   " \"A\": [[1e400]], \"B\": [], \"C\": [], \"D\": []}]}",
                   &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "out of range") != NULL);
    CHECK(load_bad("{\"models\": []}", &d) == LB_ERR_MODEL);
    CHECK(load_bad("[1, 2]", &d) == LB_ERR_MODEL);
    CHECK(load_bad("{\"models\": [{\"states\": [], \"inputs\": [\"u\", \"u\"], \"outputs\": [],"
                   " \"A\": [], \"B\": [], \"C\": [], \"D\": []}]}",
                   &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "names 'u' twice") != NULL);
    CHECK(load_bad("{\"models\": [{\"inputs\": [], \"outputs\": []}]}", &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "missing \"states\"") != NULL);
    CHECK(strcmp(d.pointer, "/models/0") == 0);
    lb_diag_clear(&d);
    CHECK(lb_lti_load(NULL, "/nonexistent/dir/x.lin.json", &s, &d) == LB_ERR_IO);
    CHECK(strstr(d.message, "/nonexistent/dir/x.lin.json") != NULL);
    /* A static gain (no states) is a valid model. */
    {
        const char *gain = "{\"models\": [{\"states\": [], \"inputs\": [\"u\"], \"outputs\": "
                           "[\"y\"], \"A\": [], \"B\": [], \"C\": [], \"D\": [[2]]}]}";
        double num[1], den[1];
        lb_diag_clear(&d);
        CHECK(lb_lti_load_string(NULL, gain, strlen(gain), "gain", &s, &d) == LB_OK);
        CHECK(s != NULL && lb_lti_tf(s->models[0], 0, 0, num, den, &d) == LB_OK);
        CHECK(num[0] == 2.0 && den[0] == 1.0);
        lb_lti_set_destroy(s);
    }
}

static void test_lqr_kalman(void)
{
    lb_diag d;
    lb_lti *md;
    double K[2], X[4], Q[4] = {1, 0, 0, 1}, R = 1, L, P;
    lb_diag_clear(&d);
    /* Double integrator, Q = I, R = 1: K = [1, sqrt 3], X = [sqrt 3, 1; 1, sqrt 3] (the Riccati
     * equation solved by hand: x12^2 = 1, x22^2 = 2 x12 + 1, x11 = x12 x22). */
    {
        double A[4] = {0, 1, 0, 0}, B[2] = {0, 1}, C[2] = {1, 0};
        md = siso(2, A, B, C, 0.0);
        CHECK(lb_lti_lqr(md, Q, &R, K, X, &d) == LB_OK);
        CHECK_NEAR(K[0], 1.0, 1e-10);
        CHECK_NEAR(K[1], sqrt(3.0), 1e-10);
        CHECK_NEAR(X[0], sqrt(3.0), 1e-10);
        CHECK_NEAR(X[1], 1.0, 1e-10);
        CHECK_NEAR(X[2], 1.0, 1e-10);
        lb_lti_model_destroy(md);
    }
    /* Scalar: 2 a X - X^2 b^2 / r + q = 0, X = r (a + sqrt(a^2 + q b^2 / r)) / b^2; a = b = q =
     * r = 1 gives X = K = 1 + sqrt 2. Kalman of a = -1, c = w = v = 1: -2P - P^2 + 1 = 0,
     * P = L = sqrt 2 - 1. */
    {
        double a = 1, b = 1, c = 1, q = 1;
        md = siso(1, &a, &b, &c, 0.0);
        CHECK(lb_lti_lqr(md, &q, &R, K, X, &d) == LB_OK);
        CHECK_NEAR(K[0], 1 + sqrt(2.0), 1e-12);
        md->A[0] = -1;
        CHECK(lb_lti_kalman(md, &q, &R, &L, &P, &d) == LB_OK);
        CHECK_NEAR(L, sqrt(2.0) - 1, 1e-12);
        CHECK_NEAR(P, sqrt(2.0) - 1, 1e-12);
        /* Unstable and not controllable: no stabilizing solution. */
        md->A[0] = 1, md->B[0] = 0;
        CHECK(lb_lti_lqr(md, &q, &R, K, X, &d) == LB_ERR_MODEL);
        CHECK(strstr(d.message, "stabilizing") != NULL);
        lb_lti_model_destroy(md);
    }
}

/* max over s of |G(s) - Gr(s)| for one pair at the points s = j w[i]. */
static double max_error(const lb_lti *g, const lb_lti *gr, int in, int out, const double *w, int nw)
{
    double worst = 0.0;
    for (int i = 0; i < nw; i++) {
        double a_re, a_im, b_re, b_im;
        if (lb_lti_eval(g, in, out, 0.0, w[i], &a_re, &a_im, NULL) != LB_OK ||
            lb_lti_eval(gr, in, out, 0.0, w[i], &b_re, &b_im, NULL) != LB_OK) {
            return INFINITY;
        }
        worst = fmax(worst, hypot(a_re - b_re, a_im - b_im));
    }
    return worst;
}

static void test_reduce(void)
{
    lb_diag d;
    lb_lti *md, *r = NULL;
    double hsv[6];
    lb_diag_clear(&d);
    /* (1) Kalman decomposition: G1 = 4 / (s^2 + 1.2 s + 4) in companion form, an uncontrollable
     * state x3 (no input, drives x1) and an unobservable one x4 (driven by x1, seen by nobody).
     * The transfer function is G1 + D exactly, so two Hankel singular values are 0 and the
     * order-2 reduction is exact. */
    {
        double A[16] = {0, 1, 0.5, 0, -4, -1.2, 0, 0, 0, 0, -1, 0, 0.7, 0, 0, -3};
        double B[4] = {0, 1, 0, 1}, C[4] = {4, 0, 1, 0};
        const double pts[][2] = {{0, 0}, {0, 0.5}, {0, 2}, {1, 3}, {-0.5, 7}, {3, -1}};
        md = siso(4, A, B, C, 0.5);
        md->u0[0] = 2, md->y0[0] = -1, md->x0[0] = 9;
        CHECK(lb_lti_model_add_method(md, "plant", "exact") == LB_OK);
        CHECK(lb_lti_reduce(md, 2, &r, hsv, &d) == LB_OK);
        CHECK(r != NULL && r->n == 2 && r->m == 1 && r->p == 1);
        CHECK(hsv[0] >= hsv[1] && hsv[1] > 1e-3);
        CHECK(hsv[2] < 1e-10 * hsv[0] && hsv[3] < 1e-10 * hsv[0]);
        for (size_t i = 0; r != NULL && i < sizeof pts / sizeof pts[0]; i++) {
            double g_re, g_im, h_re, h_im;
            CHECK(lb_lti_eval(md, 0, 0, pts[i][0], pts[i][1], &g_re, &g_im, &d) == LB_OK);
            CHECK(lb_lti_eval(r, 0, 0, pts[i][0], pts[i][1], &h_re, &h_im, &d) == LB_OK);
            CHECK_NEAR(h_re, g_re, 1e-9);
            CHECK_NEAR(h_im, g_im, 1e-9);
        }
        if (r != NULL) {
            CHECK(r->D[0] == 0.5 && r->u0[0] == 2 && r->y0[0] == -1);
            CHECK(r->x0[0] == 0.0 && r->x0[1] == 0.0);
            CHECK(strcmp(r->states[0], "red1") == 0 && strcmp(r->states[1], "red2") == 0);
            CHECK(strcmp(r->inputs[0], "u") == 0 && strcmp(r->outputs[0], "y") == 0);
            CHECK(r->n_methods == 2 && strcmp(r->method_blocks[0], "plant") == 0);
            CHECK(r->n_methods == 2 && strcmp(r->method_blocks[1], "reduced") == 0 &&
                  strcmp(r->method_names[1], "balanced truncation") == 0);
        }
        lb_lti_model_destroy(r);
        /* Keeping a zero Hankel singular value would divide by it: refused. */
        lb_diag_clear(&d);
        CHECK(lb_lti_reduce(md, 3, &r, hsv, &d) == LB_ERR_MODEL && r == NULL);
        CHECK(strstr(d.message, "Hankel singular value") != NULL);
        CHECK(lb_lti_reduce(md, 5, &r, hsv, &d) == LB_ERR_USAGE && r == NULL);
        lb_lti_model_destroy(md);
    }
    /* (2) The a-priori bound of balanced truncation (Enns 1984; Glover 1984):
     * ||G - Gr||_inf <= 2 (s_{k+1} + ... + s_n), for a stable 6-state model of three lightly
     * coupled modes, sampled on 400 log-spaced frequencies in [1e-3, 1e3] rad/s. */
    {
        double A[36] = {-0.2, 1, 0,  0,  0, 0,   -1,  -0.2, 0.3, 0, 0,  0,  0, 0, -1, 4, 0,   0,
                        0,    0, -4, -1, 0, 0.5, 0.1, 0,    0,   0, -5, 20, 0, 0, 0,  0, -20, -5};
        double B[6] = {0, 1, 0.5, 1, 0, 2}, C[6] = {1, 0, 0.8, 0.3, 1, 0};
        double w[400], tail;
        md = siso(6, A, B, C, 0.0);
        for (int i = 0; i < 400; i++) {
            w[i] = pow(10.0, -3.0 + 6.0 * i / 399.0);
        }
        for (int k = 0; k <= 6; k++) {
            CHECK(lb_lti_reduce(md, k, &r, hsv, &d) == LB_OK);
            tail = 0.0;
            for (int j = k; j < 6; j++) {
                tail += hsv[j];
            }
            if (r != NULL) {
                double err = max_error(md, r, 0, 0, w, 400);
                /* Dropping only s_6 attains the bound here (the sampled peak is 2 s_6 to 6
                 * digits), so the tolerance is relative. Any order-k model errs by at least s_{k+1} (Glover 1984,
                 * the Hankel norm bound), which the sampled peak shows too. */
                CHECK(err <= 2 * tail * (1 + 1e-9) + 1e-12);
                CHECK(k == 6 ? err < 1e-9 : err >= hsv[k]);
            }
            lb_lti_model_destroy(r);
        }
        for (int j = 1; j < 6; j++) {
            CHECK(hsv[j] <= hsv[j - 1] && hsv[j] > 0.0);
        }
        lb_lti_model_destroy(md);
    }
    /* (3) G = b c / (s + a): P = b^2 / (2a), Q = c^2 / (2a), so the Hankel singular value is
     * sqrt(P Q) = |b c| / (2a) (closed form of the scalar Lyapunov equations). */
    {
        double a = 3, b = 2, c = -5, g_re, g_im, h_re, h_im;
        double A[1] = {-3};
        md = siso(1, A, &b, &c, 0.0);
        CHECK(lb_lti_reduce(md, 1, &r, hsv, &d) == LB_OK);
        CHECK_NEAR(hsv[0], fabs(b * c) / (2 * a), 1e-14);
        if (r != NULL) {
            CHECK(lb_lti_eval(r, 0, 0, 0.0, 1.0, &h_re, &h_im, &d) == LB_OK);
            CHECK(lb_lti_eval(md, 0, 0, 0.0, 1.0, &g_re, &g_im, &d) == LB_OK);
            CHECK_NEAR(h_re, g_re, 1e-13);
            CHECK_NEAR(h_im, g_im, 1e-13);
        }
        lb_lti_model_destroy(r);
        lb_lti_model_destroy(md);
    }
    /* (4) An unstable model has no Gramians: refused, naming the pole +1. */
    {
        double A[4] = {1, 0, 0, -2}, B[2] = {1, 1}, C[2] = {1, 1};
        md = siso(2, A, B, C, 0.0);
        r = md;
        lb_diag_clear(&d); /* a diag keeps the first error */
        CHECK(lb_lti_reduce(md, 1, &r, hsv, &d) == LB_ERR_MODEL && r == NULL);
        CHECK(strstr(d.message, "unstable pole 1+0j") != NULL);
        lb_lti_model_destroy(md);
    }
}

int main(void)
{
    test_lqr_kalman();
    test_second_order();
    test_tf_feedthrough_and_zero();
    test_margins();
    test_allmargins();
    test_unwrapped_phase();
    test_time();
    test_modes();
    test_roundtrip();
    test_bad_input();
    test_reduce();
    return lb_test_report("lti");
}
