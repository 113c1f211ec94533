/*
 * The flexible-vehicles paper's figures as diagrams (docs/paper-figures.md):
 *  - Fig. 2 (diagrams/paper_fig2.xml): the equivalent disturbance of eq. (8). The statistics of
 *    W = |DZ1(x1)| + W_const - |DZ2(x2)| follow from the Gaussian x1, x2 (variances sigma^2
 *    (2T/h) tanh(h/(2T)), VALIDATION.md) in closed form: for x ~ N(0, s^2) and a dead zone of
 *    half width d = c s,
 *        E|DZ(x)|   = 2 s (phi(c) - c Q(c)),
 *        E DZ(x)^2  = 2 s^2 ((1 + c^2) Q(c) - c phi(c)),
 *        P(DZ = 0)  = 1 - 2 Q(c),
 *    checked here also by quadrature, as are the third and fourth moments the tolerance needs.
 *    Tolerances: any function f of the two independent Gauss-Markov inputs decorrelates at least
 *    as fast as they do (Mehler's expansion: Cov(f(X_t), f(X_t+tau)) <= rho(tau) Var f for
 *    rho >= 0), so the time average of N samples a lag h apart has a standard deviation at most
 *    sqrt(Var f (1 + a) / ((1 - a) N)) with a = exp(-h/T_v); the checks allow 4 of them. The
 *    vector scheme of delay is checked tap by tap against W itself.
 *  - Fig. 1 (diagrams/paper_fig1.xml): the test vehicle with regulator, filters, sensors and the
 *    shared disturbance. Without disturbance and with an initial angle of attack the closed loop
 *    settles; open loop (KP = KD = 0) it diverges; disturbed, every signal stays bounded, the
 *    response is stationary and the engine holds the wind's aerodynamic moment.
 * Each diagram's JSON twin gives bit-identical output.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "limber/limber.h"
#include "testlib.h"

/* ---- a memory sink that keeps column names ---------------------------------------------- */

typedef lb_test_table table;

static void tbl_free(table *tb)
{
    lb_test_table_free(tb);
}

static double at(const table *tb, int row, int col)
{
    return lb_test_at(tb, row, col);
}

/* The column of element k (0-based) of the logged signal called name; -1 when absent. */
static int col_of(const table *tb, const char *name, int k)
{
    return lb_test_col(tb, name, k);
}

/* Run diagrams/<file> with "NAME=EXPR" parameter overrides (n of them). */
static int run_file(const char *file, const char *const *sets, int n, double stop, table *out)
{
    char path[1024];
    lb_context *ctx = lb_context_create(NULL);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_diag d;
    lb_sim_options o;
    lb_sink sink;
    lb_status st;
    lb_test_table_sink(out, &sink);
    snprintf(path, sizeof path, "%s/diagrams/%s", LIMBER_SOURCE_DIR, file);
    lb_diag_clear(&d);
    lb_sim_options_init(&o);
    o.stop_time = stop;
    st = lb_model_load(ctx, path, LB_FORMAT_AUTO, &m, &d);
    for (int i = 0; st == LB_OK && i < n; i++) {
        char name[64];
        const char *eq = strchr(sets[i], '=');
        snprintf(name, sizeof name, "%.*s", (int)(eq - sets[i]), sets[i]);
        st = lb_model_set_param(m, name, eq + 1, &d);
    }
    if (st == LB_OK) {
        st = lb_system_compile(ctx, m, &sys, &d);
    }
    if (st == LB_OK) {
        st = lb_system_simulate(sys, &o, &sink, NULL, &d);
    }
    if (st != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "run %s: %s\n", file, buf);
    }
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    return st == LB_OK;
}

/* The JSON twin of an XML diagram gives exactly the same rows (both run to stop). */
static void check_twin(const char *xml, double stop)
{
    char json[256];
    table a, b;
    int same;
    snprintf(json, sizeof json, "%.*s.json", (int)(strlen(xml) - 4), xml);
    CHECK(run_file(xml, NULL, 0, stop, &a));
    CHECK(run_file(json, NULL, 0, stop, &b));
    same = b.rows == a.rows && b.width == a.width && a.rows > 0;
    for (int r = 0; same && r < a.rows; r++) {
        same = a.t[r] == b.t[r] &&
               memcmp(a.v + (size_t)r * (size_t)a.width, b.v + (size_t)r * (size_t)b.width,
                      (size_t)a.width * sizeof(double)) == 0;
    }
    printf("%s: JSON twin %s over %d rows\n", json, same ? "bit-identical" : "DIFFERENT", a.rows);
    CHECK(same);
    tbl_free(&a);
    tbl_free(&b);
}

/* ---- the dead-zone moments --------------------------------------------------------------- */

static double phi(double c)
{
    return exp(-0.5 * c * c) / sqrt(2 * 3.14159265358979323846);
}

static double Q(double c)
{
    return 0.5 * erfc(c / sqrt(2.0));
}

/* E|DZ(x)|^k for x ~ N(0, s^2), dead zone half width d, by Simpson's rule over [d, d + 12 s]
 * (both tails, by symmetry). */
static double dz_moment(double s, double d, int k)
{
    const int n = 4000;
    const double w = 12 * s / n;
    double sum = 0;
    for (int i = 0; i <= n; i++) {
        double y = i * w, f = pow(y, k) * phi((d + y) / s) / s;
        sum += f * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
    }
    return 2 * sum * w / 3;
}

/* Central moments 2..4 of |DZ(x)| from its raw moments. */
static void dz_central(double s, double d, double *mean, double c[5])
{
    double m1 = dz_moment(s, d, 1), m2 = dz_moment(s, d, 2);
    double m3 = dz_moment(s, d, 3), m4 = dz_moment(s, d, 4);
    *mean = m1;
    c[2] = m2 - m1 * m1;
    c[3] = m3 - 3 * m1 * m2 + 2 * m1 * m1 * m1;
    c[4] = m4 - 4 * m1 * m3 + 6 * m1 * m1 * m2 - 3 * m1 * m1 * m1 * m1;
}

/* ---- Fig. 2 --------------------------------------------------------------------------------- */

static void test_fig2(void)
{
    /* The diagram's values (paper_fig2.xml, subsystems/disturbance.xml). */
    const double sigma = 3, T = 0.5, Wc = 5, h = 0.01, V = 400, stop = 600;
    const double f = (2 * T / h) * tanh(h / (2 * T)); /* VALIDATION.md: held-noise variance */
    const double s1 = sigma * sqrt(f), s2 = 0.3 * sigma * sqrt(f), d1 = sigma, d2 = 0.3 * sigma;
    const double a = exp(-h / T), corr = (1 + a) / (1 - a);
    const int skip = (int)(20 * T / h); /* 20 time constants of start-up (filters at rest) */
    double mA, mB, cA[5], cB[5], mean_ref, var_ref, p0_ref, mu4, var_g;
    table tb;
    int cw, cwe, cx1, cx2, n;

    /* The closed forms against quadrature. */
    dz_central(s1, d1, &mA, cA);
    dz_central(s2, d2, &mB, cB);
    CHECK_NEAR(mA, 2 * s1 * (phi(d1 / s1) - d1 / s1 * Q(d1 / s1)), 1e-9);
    CHECK_NEAR(cA[2] + mA * mA,
               2 * s1 * s1 * ((1 + d1 * d1 / (s1 * s1)) * Q(d1 / s1) - d1 / s1 * phi(d1 / s1)),
               1e-9);
    mean_ref = Wc + mA - mB;
    var_ref = cA[2] + cB[2];
    p0_ref = (1 - 2 * Q(d1 / s1)) * (1 - 2 * Q(d2 / s2));
    /* W - mean = A' - B' with A', B' independent and centred: its fourth central moment. */
    mu4 = cA[4] + 6 * cA[2] * cB[2] + cB[4];
    var_g = mu4 - var_ref * var_ref;
    printf("Fig. 2 derived: mean W = %.5f m/s, var W = %.5f (m/s)^2 (sd %.5f), P(no vortex) = "
           "%.5f\n",
           mean_ref, var_ref, sqrt(var_ref), p0_ref);
    /* The numbers docs/paper-figures.md quotes. */
    CHECK_NEAR(mean_ref, 5.3499, 1e-4);
    CHECK_NEAR(var_ref, 1.2057, 1e-4);
    CHECK_NEAR(p0_ref, 0.46608, 1e-5);

    CHECK(run_file("paper_fig2.xml", NULL, 0, NAN, &tb));
    cw = col_of(&tb, "W", 0);
    cwe = col_of(&tb, "We", 0);
    cx1 = col_of(&tb, "x1", 0);
    cx2 = col_of(&tb, "x2", 0);
    CHECK(tb.rows == (int)lround(stop / h) + 1 && cw >= 0 && cwe >= 0 && cx1 >= 0 && cx2 >= 0);
    if (tb.rows != (int)lround(stop / h) + 1 || cw < 0 || cwe < 0 || cx1 < 0 || cx2 < 0) {
        tbl_free(&tb);
        return;
    }
    n = tb.rows - skip;
    {
        double sw = 0, sww = 0, zero = 0, s11 = 0, s22 = 0, lo = INFINITY, hi = -INFINITY;
        double mean, var, p0, sd_mean, sd_var, sd_p0;
        for (int r = skip; r < tb.rows; r++) {
            double w = at(&tb, r, cw);
            sw += w;
            zero += w == Wc;
            s11 += at(&tb, r, cx1) * at(&tb, r, cx1);
            s22 += at(&tb, r, cx2) * at(&tb, r, cx2);
            lo = fmin(lo, w);
            hi = fmax(hi, w);
        }
        mean = sw / n;
        for (int r = skip; r < tb.rows; r++) {
            double e = at(&tb, r, cw) - mean;
            sww += e * e;
        }
        var = sww / n;
        p0 = zero / n;
        sd_mean = sqrt(var_ref * corr / n);
        sd_var = sqrt(var_g * corr / n);
        sd_p0 = sqrt(p0_ref * (1 - p0_ref) * corr / n);
        printf("Fig. 2 run (%g s, %d samples after %g s): mean W %.4f (1 sd <= %.4f), var W %.4f "
               "(1 sd <= %.4f), P(W = W_const) %.4f (1 sd <= %.4f), W in [%.3f, %.3f] m/s\n",
               stop, n, skip * h, mean, sd_mean, var, sd_var, p0, sd_p0, lo, hi);
        printf("  shaping filters: var x1 / sigma^2 = %.4f, var x2 / (0.3 sigma)^2 = %.4f "
               "(expected %.5f)\n",
               s11 / n / (sigma * sigma), s22 / n / (0.09 * sigma * sigma), f);
        CHECK(fabs(mean - mean_ref) < 4 * sd_mean);
        CHECK(fabs(var - var_ref) < 4 * sd_var);
        CHECK(fabs(p0 - p0_ref) < 4 * sd_p0);
        /* The filters' own variance sigma^2 (VALIDATION.md), spread of an AR(1) estimate. */
        CHECK(fabs(s11 / n / (sigma * sigma * f) - 1) <
              4 * sqrt(2 * (1 + a * a) / (1 - a * a) / n));
        CHECK(fabs(s22 / n / (0.09 * sigma * sigma * f) - 1) <
              4 * sqrt(2 * (1 + a * a) / (1 - a * a) / n));
        /* The two summands push with and against the wind: W goes both ways around W_const. */
        CHECK(lo < Wc - 0.5 && hi > Wc + 2);
    }
    {
        /* Vector scheme of delay: station x_i sees W (t - x_i / V) / V. Stations 0, 12 and 24 m
         * are 0, 3 and 6 output steps aft of the nose, where the history holds W exactly. */
        const int taps[] = {0, 4, 8}, lag[] = {0, 3, 6};
        double worst = 0;
        for (int k = 0; k < 3; k++) {
            for (int r = lag[k] + 1; r < tb.rows; r++) {
                double want = at(&tb, r - lag[k], cw) / V;
                worst = fmax(worst, fabs(at(&tb, r, cwe + taps[k]) - want));
            }
        }
        printf("  vector delay: taps at 0, 12, 24 m vs W(t - x/V)/V: max difference %.3g rad\n",
               worst);
        CHECK(worst < 1e-12);
        /* Before the first vortex reaches a station it sees the steady wind alone. */
        CHECK(at(&tb, 0, cwe + 10) == Wc / V);
    }
    tbl_free(&tb);
    check_twin("paper_fig2.xml", 20);
}

/* ---- Fig. 1 --------------------------------------------------------------------------------- */

/* Peak-to-peak of column c over t in [t0, t1). */
static double pp(const table *tb, int c, double t0, double t1)
{
    double lo = INFINITY, hi = -INFINITY;
    for (int r = 0; r < tb->rows; r++) {
        if (tb->t[r] >= t0 && tb->t[r] < t1) {
            lo = fmin(lo, at(tb, r, c));
            hi = fmax(hi, at(tb, r, c));
        }
    }
    return hi - lo;
}

/* Mean and rms about the mean of column c over t in [t0, t1). */
static double window_mean(const table *tb, int c, double t0, double t1, double *rms)
{
    double s = 0, ss = 0;
    int n = 0;
    for (int r = 0; r < tb->rows; r++) {
        if (tb->t[r] >= t0 && tb->t[r] < t1) {
            s += at(tb, r, c);
            ss += at(tb, r, c) * at(tb, r, c);
            n++;
        }
    }
    if (rms) {
        *rms = n ? sqrt(fmax(ss / n - (s / n) * (s / n), 0)) : NAN;
    }
    return n ? s / n : NAN;
}

static double max_abs(const table *tb, int c)
{
    double m = 0;
    for (int r = 0; r < tb->rows; r++) {
        m = fmax(m, fabs(at(tb, r, c)));
    }
    return m;
}

/* Undisturbed, from alpha0 = 0.02: the loop settles (as vehicle_pitch does); open loop the
 * statically unstable airframe (mu_alpha = 0.913 s^-2) diverges. */
static void test_fig1_stability(void)
{
    const char *quiet[] = {"sigma_v=0", "W_const=0", "theta_step=0", "alpha0=0.02"};
    const char *open[] = {"KP=0", "KD=0"};
    table tb;
    CHECK(run_file("paper_fig1.xml", quiet, 4, NAN, &tb));
    {
        int cq = col_of(&tb, "q_gyro", 0), ce = col_of(&tb, "eta", 0), cs = col_of(&tb, "slosh", 1);
        CHECK(cq >= 0 && ce >= 0 && cs >= 0);
        if (cq >= 0 && ce >= 0 && cs >= 0) {
            double g0 = pp(&tb, cq, 1, 2), g1 = pp(&tb, cq, 18, 20);
            double e0 = pp(&tb, ce, 1, 2), e1 = pp(&tb, ce, 18, 20);
            double s0 = pp(&tb, cs, 1, 3), s1 = pp(&tb, cs, 17, 19);
            printf("Fig. 1 undisturbed from alpha0 = 0.02: peak-to-peak gyro %.3g -> %.3g rad/s, "
                   "mode 1 %.3g -> %.3g, slosh rate %.3g -> %.3g\n",
                   g0, g1, e0, e1, s0, s1);
            CHECK(g1 < 0.5 * g0 && e1 < 0.5 * e0 && s1 < 0.5 * s0);
        }
    }
    tbl_free(&tb);
    CHECK(run_file("paper_fig1.xml", open, 2, 10, &tb));
    {
        int ct = col_of(&tb, "theta", 0);
        double th = ct >= 0 ? max_abs(&tb, ct) : 0;
        printf("Fig. 1 open loop (KP = KD = 0): |theta| reaches %.3g rad in 10 s\n", th);
        CHECK(th > 1.0);
    }
    tbl_free(&tb);
}

/* The flight program alone (no disturbance): nothing moves before the step at 5 s, then the
 * measured attitude follows the 0.005 rad command, over it by the trim error delta / KP the
 * loop needs to hold the aerodynamic moment of the new angle of attack. */
static void test_fig1_program(void)
{
    const char *sets[] = {"sigma_v=0", "W_const=0"};
    const double theta_step = 0.005;
    table tb;
    CHECK(run_file("paper_fig1.xml", sets, 2, NAN, &tb));
    {
        int ctg = col_of(&tb, "theta_gyro", 0);
        double before = 0, th1;
        CHECK(ctg >= 0);
        if (ctg >= 0) {
            for (int r = 0; r < tb.rows && tb.t[r] < 5; r++) {
                before = fmax(before, fabs(at(&tb, r, ctg)));
            }
            th1 = window_mean(&tb, ctg, 8, 10, NULL);
            printf(
                "Fig. 1 program step %g rad at 5 s: |attitude| before %g, mean 8-10 s %.4f rad\n",
                theta_step, before, th1);
            CHECK(before == 0.0);
            CHECK(th1 > 0.8 * theta_step && th1 < 1.5 * theta_step);
        }
    }
    tbl_free(&tb);
}

static void test_fig1_disturbed(void)
{
    const double delta_max = 0.1, W_const = 5, V = 400;
    table tb;
    CHECK(run_file("paper_fig1.xml", NULL, 0, NAN, &tb));
    {
        int ct = col_of(&tb, "theta", 0), ca = col_of(&tb, "alpha", 0);
        int cd = col_of(&tb, "delta", 0), cq = col_of(&tb, "q_gyro", 0);
        int ce = col_of(&tb, "eta", 0), cw = col_of(&tb, "W", 0);
        int cma = col_of(&tb, "My_aero", 0), cme = col_of(&tb, "My_engine", 0);
        int cms = col_of(&tb, "My_slosh", 0), ctg = col_of(&tb, "theta_gyro", 0);
        double rms2, rms3, ma, me, ms;
        int ok = ct >= 0 && ca >= 0 && cd >= 0 && cq >= 0 && ce >= 0 && cw >= 0 && cma >= 0 &&
                 cme >= 0 && cms >= 0 && ctg >= 0;
        CHECK(ok && tb.rows == 2001);
        if (!ok || tb.rows != 2001) {
            tbl_free(&tb);
            return;
        }
        for (int c = 0; c < tb.width; c++) {
            CHECK(isfinite(max_abs(&tb, c)));
        }
        /* The aerodynamic moment at t = 0 is the steady wind's alone: qbar S sum(cn_i r_i)
         * W_const / V, with rho(10 km) = 0.41351 kg/m^3 (US 1976), S = 7 m^2 and
         * sum(cn_i r_i) = 11.7 m (docs/physics/test-vehicle.md). */
        {
            double ref = 0.5 * 0.41351 * V * V * 7 * 11.7 * W_const / V;
            printf("Fig. 1 disturbed: My_aero(0) = %.1f N m, steady-wind moment %.1f N m\n",
                   at(&tb, 0, cma), ref);
            CHECK(fabs(at(&tb, 0, cma) / ref - 1) < 1e-3 && at(&tb, 0, cw) == W_const);
        }
        /* Bounded: small angles, the actuator inside its limits, the bending bounded. */
        printf("  max |theta| %.4f, |alpha| %.4f, |delta| %.4f rad (limit %g), |eta1| %.3f\n",
               max_abs(&tb, ct), max_abs(&tb, ca), max_abs(&tb, cd), delta_max, max_abs(&tb, ce));
        CHECK(max_abs(&tb, ct) < 0.05 && max_abs(&tb, ca) < 0.05);
        CHECK(max_abs(&tb, cd) < 0.5 * delta_max);
        CHECK(max_abs(&tb, ce) < 10);
        /* Stationary: the gyro's rms does not grow from the third to the last quarter. */
        window_mean(&tb, cq, 10, 15, &rms2);
        window_mean(&tb, cq, 15, 20, &rms3);
        printf("  gyro rms %.3g (10-15 s), %.3g (15-20 s) rad/s\n", rms2, rms3);
        CHECK(rms3 < 2 * rms2 && rms3 > 0);
        /* The engine holds the wind: over the last 10 s the mean moments cancel, q' ~ 0. */
        ma = window_mean(&tb, cma, 10, 20, NULL);
        me = window_mean(&tb, cme, 10, 20, NULL);
        ms = window_mean(&tb, cms, 10, 20, NULL);
        printf(
            "  mean moments 10-20 s: aero %.0f, engine %.0f, slosh %.0f N m (residual %.2f %%)\n",
            ma, me, ms, 100 * fabs(ma + me + ms) / fabs(ma));
        CHECK(ma > 0 && me < 0 && fabs(ma + me + ms) < 0.05 * fabs(ma));
    }
    tbl_free(&tb);
    check_twin("paper_fig1.xml", 10);
}

int main(void)
{
    test_fig2();
    test_fig1_stability();
    test_fig1_program();
    test_fig1_disturbed();
    return lb_test_report("test_paper");
}
