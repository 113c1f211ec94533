/*
 * FlexBeam and the lumped beam model (docs/physics/flex-beam.md) against VALIDATION.md:
 *  - uniform free–free and cantilever frequencies against the Euler–Bernoulli beta_n L constants,
 *    converging as N^-2 (N = 10, 20, 40);
 *  - the classic mistake: a cantilever compliance used for a free body gives the cantilever
 *    frequencies (the test expects that wrong answer), and inertia relief fixes it;
 *  - modal damping decays at the set ratio; Xi = c K gives zeta_n = c omega_n / 2;
 *  - free–free mode 1: nodes at x/L = 0.2242 and 0.7758, zero slope at x/L = 0.5;
 *  - the elastic response of a free beam carries no momentum (mean axes).
 * A uniform beam with L = 1, EI = 1, rho A = 1 has omega_n = (beta_n L)^2 exactly.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "aero_run.h"
#include "blocks/aero/beam_model.h"
#include "testlib.h"

/* The model functions take their scratch from a block's host: here a host of the C library's. */
static void *test_alloc(void *data, size_t size)
{
    (void)data;
    return calloc(1, size ? size : 1);
}

static void test_free(void *data, void *p)
{
    (void)data;
    free(p);
}

static const lb_host test_host = {
    .struct_size = sizeof(lb_host), .alloc = test_alloc, .free = test_free};

static void uniform_stations(int N, double *s)
{
    for (int i = 0; i < N; i++) {
        s[i] = (double)i / (N - 1);
    }
}

/* ---- frequencies and convergence -------------------------------------------------------------- */

/* Relative errors of the first four modes of a uniform beam with N stations (model functions). */
static void beam_errors(int N, int clamped, double err[4])
{
    double *s = malloc((size_t)N * sizeof *s), *mu = malloc((size_t)N * sizeof *mu);
    double *m = malloc((size_t)N * sizeof *m), *C = malloc((size_t)N * (size_t)N * sizeof *C);
    double *phi = malloc((size_t)N * 4 * sizeof *phi), omega[4];
    int n_el = 0;
    uniform_stations(N, s);
    for (int i = 0; i < N; i++) {
        mu[i] = 1.0;
    }
    lb__aero_beam_lump(N, s, mu, m);
    lb__aero_beam_clamped(N, s, mu, C); /* EI = 1 too */
    if (!clamped) {
        CHECK(lb__aero_beam_relieve(&test_host, N, s, m, C, C) == LB_OK);
    }
    CHECK(lb__aero_beam_modes(&test_host, N, m, C, 4, omega, phi, &n_el) == LB_OK);
    /* free–free keeps N - 2 elastic modes (heave and pitch excluded); a cantilever N - 1 (the
     * mass at the clamp cannot move). */
    CHECK(n_el == (clamped ? N - 1 : N - 2));
    for (int k = 0; k < 4; k++) {
        double b = lb__aero_beam_beta_l(clamped, k + 1);
        err[k] = fabs(omega[k] / (b * b) - 1.0);
    }
    free(s);
    free(mu);
    free(m);
    free(C);
    free(phi);
}

static void test_convergence(void)
{
    for (int clamped = 0; clamped < 2; clamped++) {
        double e[3][4];
        beam_errors(10, clamped, e[0]);
        beam_errors(20, clamped, e[1]);
        beam_errors(40, clamped, e[2]);
        for (int k = 0; k < 4; k++) {
            double r1 = e[0][k] / e[1][k], r2 = e[1][k] / e[2][k];
            printf("%s mode %d: err N=10 %.3e, N=20 %.3e, N=40 %.3e; ratios %.3f %.3f\n",
                   clamped ? "cantilever" : "free-free", k + 1, e[0][k], e[1][k], e[2][k], r1, r2);
            /* N^-2 (VALIDATION.md): doubling N divides the error by about 4 (h = L / (N - 1),
             * so the exact ratio of h^2 is 4.46 then 4.21). */
            CHECK(r1 > 3.5 && r1 < 4.8);
            CHECK(r2 > 3.5 && r2 < 4.8);
        }
        CHECK(e[2][0] < 3e-3);
    }
}

/* A FlexBeam diagram of a uniform beam; extra holds extra parameter elements. Logs omega. */
static int run_beam(int N, const char *stiffness, const char *extra, double stop, table *tb)
{
    char st[2048], xml[65536], masses[2048];
    double s[256], mu[256];
    uniform_stations(N, s);
    for (int i = 0; i < N; i++) {
        mu[i] = 1.0;
    }
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\" name=\"beam\">"
             "<simulation stop_time=\"%g\" solver=\"rk4\" step=\"1e-3\" output_step=\"1e-3\"/>"
             "<block name=\"load\" type=\"Constant\"><param name=\"value\" "
             "value=\"zeros(1,%d)\"/></block>"
             "<block name=\"beam\" type=\"FlexBeam\">"
             "<param name=\"stations\" value=\"%s\"/>"
             "<param name=\"mass_per_length\" value=\"%s\"/>%s%s</block>"
             "<connect from=\"load.y\" to=\"beam.f\"/>"
             "<log signal=\"beam.omega\" name=\"omega\"/>"
             "<log signal=\"beam.eta\" name=\"eta\"/>"
             "<log signal=\"beam.w\" name=\"w\"/>"
             "</diagram>",
             stop, N, vec(st, sizeof st, s, N), vec(masses, sizeof masses, mu, N), stiffness,
             extra);
    return run_xml(xml, tb);
}

static void test_block_frequencies(void)
{
    table tb;
    /* Free–free through the block: the same beta_n L constants within the N = 40 error. */
    CHECK(run_beam(40, "<param name=\"EI\" value=\"ones(1,40)\"/>",
                   "<param name=\"modes\" value=\"3\"/>", 0.01, &tb));
    if (tb.rows > 0) {
        for (int k = 0; k < 3; k++) {
            double b = lb__aero_beam_beta_l(0, k + 1);
            CHECK_NEAR(at(&tb, 0, k) / (b * b), 1.0, 6e-3);
        }
    }
    tbl_free(&tb);
}

/* The classic mistake (VALIDATION.md): the cantilever compliance used for a free body. */
static void test_cantilever_mistake(void)
{
    enum { N = 40 };
    double s[N], ei[N], m[N], C[N * N];
    char *text = malloc(200000), *xml_c = malloc(200000);
    size_t len = 0;
    table tb;
    uniform_stations(N, s);
    for (int i = 0; i < N; i++) {
        ei[i] = 1.0;
    }
    lb__aero_beam_clamped(N, s, ei, C);
    (void)m;
    len += (size_t)snprintf(text + len, 200000 - len, "[");
    for (int i = 0; i < N; i++) {
        for (int j = 0; j < N; j++) {
            len += (size_t)snprintf(text + len, 200000 - len, "%.17g%s", C[i * N + j],
                                    j + 1 < N ? " " : (i + 1 < N ? ";" : "]"));
        }
    }
    /* boundary = "clamped": the compliance is used as given; on a free body that is wrong, and
     * the frequencies come out as the cantilever's 1.8751^2, 4.6941^2 — which is what this test
     * expects, documenting the mistake. */
    snprintf(xml_c, 200000,
             "<param name=\"compliance\" value=\"%s\"/><param name=\"boundary\" value=\"clamped\"/>"
             "<param name=\"modes\" value=\"2\"/>",
             text);
    CHECK(run_beam(N, xml_c, "", 0.01, &tb));
    if (tb.rows > 0) {
        double b1 = lb__aero_beam_beta_l(1, 1), b2 = lb__aero_beam_beta_l(1, 2);
        double f1 = lb__aero_beam_beta_l(0, 1);
        CHECK_NEAR(at(&tb, 0, 0) / (b1 * b1), 1.0, 2e-3);
        CHECK_NEAR(at(&tb, 0, 1) / (b2 * b2), 1.0, 2e-3);
        CHECK(at(&tb, 0, 0) < 0.2 * f1 * f1); /* far from the free–free value it should be */
    }
    tbl_free(&tb);
    /* The same matrix with boundary = "free": inertia relief turns it into the free–free
     * compliance and the frequencies are right. */
    snprintf(xml_c, 200000,
             "<param name=\"compliance\" value=\"%s\"/><param name=\"modes\" value=\"2\"/>", text);
    CHECK(run_beam(N, xml_c, "", 0.01, &tb));
    if (tb.rows > 0) {
        double f1 = lb__aero_beam_beta_l(0, 1), f2 = lb__aero_beam_beta_l(0, 2);
        CHECK_NEAR(at(&tb, 0, 0) / (f1 * f1), 1.0, 3e-3);
        CHECK_NEAR(at(&tb, 0, 1) / (f2 * f2), 1.0, 4e-3);
    }
    tbl_free(&tb);
    free(text);
    free(xml_c);
}

/* ---- damping ------------------------------------------------------------------------------------ */

/* Damping ratio of a free decay eta(t) from the logarithmic decrement of successive maxima. */
static double measured_zeta(const table *tb, int col, double *omega_d)
{
    double first = 0, last = 0, t_first = 0, t_last = 0;
    int peaks = 0;
    for (int r = 1; r + 1 < tb->rows; r++) {
        double a = at(tb, r - 1, col), b = at(tb, r, col), c = at(tb, r + 1, col);
        if (b > a && b >= c && b > 0) {
            /* Parabolic refinement of the peak. */
            double d = 0.5 * (a - c) / (a - 2 * b + c);
            double peak = b - 0.25 * (a - c) * d, tp = tb->t[r] + d * (tb->t[r] - tb->t[r - 1]);
            if (peaks == 0) {
                first = peak;
                t_first = tp;
            }
            last = peak;
            t_last = tp;
            peaks++;
        }
    }
    if (peaks < 2) {
        return -1;
    }
    double delta = log(first / last) / (peaks - 1);
    *omega_d = 2 * AERO_PI * (peaks - 1) / (t_last - t_first);
    return delta / sqrt(4 * AERO_PI * AERO_PI + delta * delta);
}

static void test_modal_damping(void)
{
    table tb;
    double wd = 0;
    /* Mode 1 (omega = 22.4 rad/s) with zeta = 0.05, released from eta = 1. */
    CHECK(
        run_beam(20, "<param name=\"EI\" value=\"ones(1,20)\"/>",
                 "<param name=\"modes\" value=\"2\"/><param name=\"modal_damping\" value=\"0.05\"/>"
                 "<param name=\"eta0\" value=\"[1 0]\"/>",
                 2.0, &tb));
    if (tb.rows > 0) {
        double z = measured_zeta(&tb, 2, &wd), w = at(&tb, 0, 0);
        CHECK_NEAR(z, 0.05, 5e-4);
        CHECK_NEAR(wd, w * sqrt(1 - 0.05 * 0.05), 2e-3 * w);
        CHECK(fabs(at(&tb, tb.rows - 1, 3)) < 1e-12); /* mode 2 never excited */
    }
    tbl_free(&tb);
    /* Xi = c K: mode 2 (omega_2 = 61.7 rad/s) decays with zeta_2 = c omega_2 / 2. */
    CHECK(run_beam(20, "<param name=\"EI\" value=\"ones(1,20)\"/>",
                   "<param name=\"modes\" value=\"2\"/><param name=\"damping_c\" value=\"0.002\"/>"
                   "<param name=\"eta0\" value=\"[0 1]\"/>",
                   1.0, &tb));
    if (tb.rows > 0) {
        double w2 = at(&tb, 0, 1);
        double z = measured_zeta(&tb, 3, &wd);
        CHECK_NEAR(z, 0.002 * w2 / 2, 1e-3 * 0.002 * w2 / 2 + 2e-4);
    }
    tbl_free(&tb);
}

/* ---- mode shape ----------------------------------------------------------------------------------- */

static void test_mode_shape(void)
{
    enum { N = 40 };
    char st[2048], xml[16384], mu[2048];
    double s[N], ones[N];
    table tb;
    uniform_stations(N, s);
    for (int i = 0; i < N; i++) {
        ones[i] = 1.0;
    }
    snprintf(
        xml, sizeof xml,
        "<diagram schema=\"1\" name=\"shape\">"
        "<simulation stop_time=\"1e-3\" solver=\"rk4\" step=\"1e-3\"/>"
        "<block name=\"load\" type=\"Constant\"><param name=\"value\" "
        "value=\"zeros(1,%d)\"/></block>"
        "<block name=\"beam\" type=\"FlexBeam\">"
        "<param name=\"stations\" value=\"%s\"/><param name=\"mass_per_length\" value=\"%s\"/>"
        "<param name=\"EI\" value=\"%s\"/><param name=\"modes\" value=\"1\"/>"
        "<param name=\"eta0\" value=\"1\"/>"
        "<param name=\"sensor_stations\" value=\"[0.2242 0.5 0.7758 0]\"/></block>"
        "<connect from=\"load.y\" to=\"beam.f\"/>"
        "<log signal=\"beam.w_s\" name=\"w_s\"/><log signal=\"beam.slope_s\" name=\"slope_s\"/>"
        "</diagram>",
        N, vec(st, sizeof st, s, N), vec(mu, sizeof mu, ones, N), vec(mu, sizeof mu, ones, N));
    CHECK(run_xml(xml, &tb));
    if (tb.rows > 0) {
        double tip = at(&tb, 0, 3);
        CHECK(tip > 0); /* the sign convention: positive at the nose */
        printf("mode 1 (N = %d): w(0.2242) / w(0) = %.2e, w(0.7758) / w(0) = %.2e, "
               "slope(0.5) / w(0) = %.2e\n",
               N, at(&tb, 0, 0) / tip, at(&tb, 0, 2) / tip, at(&tb, 0, 5) / tip);
        /* VALIDATION.md: nodes at x/L = 0.2242 and 0.7758, zero slope at x/L = 0.5 (exact by
         * symmetry); the lumped, splined shape puts the nodes within O(h^2). */
        CHECK(fabs(at(&tb, 0, 0)) < 2e-3 * tip);
        CHECK(fabs(at(&tb, 0, 2)) < 2e-3 * tip);
        CHECK(fabs(at(&tb, 0, 4 + 1)) < 1e-10 * tip);
        CHECK(fabs(at(&tb, 0, 4 + 0)) > 0.5 * tip); /* the slope at a node is large */
    }
    tbl_free(&tb);
}

/* A static point load on a damped free beam: the deflection carries no momentum (mean axes). */
static void test_mean_axes(void)
{
    enum { N = 12 };
    char st[1024], xml[16384], mu[1024];
    double s[N], ms[N];
    table tb;
    uniform_stations(N, s);
    for (int i = 0; i < N; i++) {
        ms[i] = 1.0 + 0.1 * i; /* a non-uniform mass so the CG is not at mid-length */
    }
    snprintf(
        xml, sizeof xml,
        "<diagram schema=\"1\" name=\"mean\">"
        "<simulation stop_time=\"3\" solver=\"rk4\" step=\"1e-3\" output_step=\"0.5\"/>"
        "<block name=\"load\" type=\"Constant\"><param name=\"value\" value=\"[zeros(1,%d) "
        "1]\"/></block>"
        "<block name=\"beam\" type=\"FlexBeam\">"
        "<param name=\"stations\" value=\"%s\"/><param name=\"masses\" value=\"%s\"/>"
        "<param name=\"EI\" value=\"ones(1,%d)\"/><param name=\"modal_damping\" value=\"0.5\"/>"
        "<param name=\"load_stations\" value=\"0.33\"/></block>"
        "<connect from=\"load.y\" to=\"beam.f\"/>"
        "<log signal=\"beam.w\" name=\"w\"/>"
        "</diagram>",
        N, vec(st, sizeof st, s, N), vec(mu, sizeof mu, ms, N), N);
    CHECK(run_xml(xml, &tb));
    if (tb.rows > 0) {
        int r = tb.rows - 1;
        double p = 0, h = 0, wmax = 0;
        for (int i = 0; i < N; i++) {
            p += ms[i] * at(&tb, r, i);
            h += ms[i] * s[i] * at(&tb, r, i);
            wmax = fmax(wmax, fabs(at(&tb, r, i)));
        }
        CHECK(wmax > 1e-4);
        CHECK(fabs(p) < 1e-10 * wmax);
        CHECK(fabs(h) < 1e-10 * wmax);
    }
    tbl_free(&tb);
}

int main(void)
{
    test_convergence();
    test_block_frequencies();
    test_cantilever_mistake();
    test_modal_damping();
    test_mode_shape();
    test_mean_axes();
    return lb_test_report("aero_flex");
}
