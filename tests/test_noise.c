/*
 * BandLimitedWhiteNoise against the references of VALIDATION.md ("Disturbances"):
 *  - held white noise of intensity q over period h has sample variance q / h (and mean 0,
 *    Gaussian kurtosis 3, independent elements);
 *  - through the paper's shaping filter sigma sqrt(2/T) T/(T s + 1), discretised exactly (ZOH
 *    pole exp(-h/T)), the output variance is sigma^2 (2T/h) tanh(h/(2T)): 0.99917 sigma^2 at
 *    h/T = 0.1 and 0.92423 sigma^2 at h/T = 1, and the autocorrelation is exp(-|tau|/T) at the
 *    lags tau = m h; the continuous TransferFcn integrated by rk4 at h/20 gives the same signal;
 *  - the same seed gives the same numbers, another seed (or stream, or block) other numbers;
 *  - a run resumed from a snapshot draws the numbers of the uninterrupted run.
 *
 * Statistical tolerances are stated as multiples of the estimator's own standard deviation,
 * computed here from the closed forms (the variance of a sample variance is 2 s^4 / N for
 * independent samples and 2 s^4 (1 + a^2) / (N (1 - a^2)) for an AR(1) sequence of pole a; the
 * sample autocorrelation's variance is Bartlett's formula). The seed is fixed, so each run is
 * deterministic; the tolerances say the reference would pass for almost any seed.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "limber/limber.h"
#include "testlib.h"

/* ---- a memory sink ------------------------------------------------------------------------ */

typedef lb_test_table table;

static void tbl_free(table *tb)
{
    lb_test_table_free(tb);
}

static double at(const table *tb, int row, int col)
{
    return lb_test_at(tb, row, col);
}

/* ---- running a diagram given as text ------------------------------------------------------ */

typedef struct snaps {
    lb_snapshot *s[4];
    int n;
} snaps;

static int keep_snap(void *user, const lb_snapshot *s)
{
    snaps *k = user;
    if (k->n < 4) {
        k->s[k->n++] = lb_snapshot_copy(s);
    }
    return 0;
}

typedef struct run_opts {
    double seed;        /* < 0: the diagram's */
    double snapshot_at; /* NAN: none; else stored in *keep */
    snaps *keep;
    const lb_snapshot *resume;
} run_opts;

/* Load, compile and run xml; rows go to out. Returns the status, with the diagnostic in msg. */
static lb_status run_xml(const char *xml, const run_opts *ro, table *out, char *msg, size_t size)
{
    lb_context *ctx = lb_context_create(NULL);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_diag d;
    lb_sim_options o;
    lb_sink sink;
    lb_status st;
    lb_test_table_sink(out, &sink);
    lb_diag_clear(&d);
    lb_sim_options_init(&o);
    if (ro) {
        o.seed = ro->seed;
        if (!isnan(ro->snapshot_at)) {
            o.snapshot_times = &ro->snapshot_at;
            o.n_snapshot_times = 1;
            o.on_snapshot = keep_snap;
            o.snapshot_user = ro->keep;
        }
        o.resume = ro->resume;
    }
    lb_context_set_logger(ctx, NULL, NULL);
    st = lb_model_load_string(ctx, xml, strlen(xml), LB_FORMAT_XML, "noise.xml", &m, &d);
    if (st == LB_OK) {
        st = lb_system_compile(ctx, m, &sys, &d);
    }
    if (st == LB_OK) {
        st = lb_system_simulate(sys, &o, &sink, NULL, &d);
    }
    if (msg) {
        lb_diag_format(&d, msg, size);
    }
    if (st != LB_OK && msg == NULL) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "run: %s\n", buf);
    }
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    return st;
}

/* ---- statistics ---------------------------------------------------------------------------- */

static double col_mean(const table *tb, int c, int from)
{
    double s = 0;
    for (int r = from; r < tb->rows; r++) {
        s += at(tb, r, c);
    }
    return s / (tb->rows - from);
}

/* Central moment of order p of column c from row `from` on. */
static double col_moment(const table *tb, int c, int from, int p, double mean)
{
    double s = 0;
    for (int r = from; r < tb->rows; r++) {
        s += pow(at(tb, r, c) - mean, p);
    }
    return s / (tb->rows - from);
}

/* Sample correlation of columns c1 and c2 at lag m (c1 leading), rows from `from` on. */
static double col_corr(const table *tb, int c1, int c2, int from, int m)
{
    double m1 = col_mean(tb, c1, from), m2 = col_mean(tb, c2, from), s = 0;
    double v1 = col_moment(tb, c1, from, 2, m1), v2 = col_moment(tb, c2, from, 2, m2);
    for (int r = from; r + m < tb->rows; r++) {
        s += (at(tb, r, c1) - m1) * (at(tb, r + m, c2) - m2);
    }
    return s / (tb->rows - from) / sqrt(v1 * v2);
}

/* ---- sample variance q / h ----------------------------------------------------------------- */

static void test_sample_variance(void)
{
    /* Three elements: intensities 2.5 and 0.4, and a third of 2.5 again to check independence
     * of elements that share an intensity. */
    const double h = 0.01, q[3] = {2.5, 0.4, 2.5};
    const int n = 20000;
    char xml[1024];
    table tb;
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\" name=\"v\">"
             "<simulation stop_time=\"%g\" solver=\"rk4\" step=\"%g\" output_step=\"%g\"/>"
             "<block name=\"w\" type=\"BandLimitedWhiteNoise\">"
             "<param name=\"intensity\" value=\"[%g %g %g]\"/>"
             "<param name=\"sample_time\" value=\"%g\"/></block>"
             "<log signal=\"w.y\"/></diagram>",
             (n - 1) * h, h, h, q[0], q[1], q[2], h);
    CHECK(run_xml(xml, NULL, &tb, NULL, 0) == LB_OK);
    CHECK(tb.rows == n && tb.width == 3);
    if (tb.rows != n || tb.width != 3) {
        tbl_free(&tb);
        return;
    }
    for (int c = 0; c < 3; c++) {
        double mean = col_mean(&tb, c, 0), var = col_moment(&tb, c, 0, 2, mean);
        double kurt = col_moment(&tb, c, 0, 4, mean) / (var * var);
        double expect = q[c] / h;
        /* Spread of the estimators for n independent normal samples. */
        double sd_var = sqrt(2.0 / (n - 1)), sd_mean = sqrt(expect / n), sd_kurt = sqrt(24.0 / n);
        printf("white noise q = %g, h = %g: sample variance %.5g (q/h = %g, relative error %.4f, "
               "1 sd = %.4f), mean %.3g (1 sd %.3g), kurtosis %.3f (1 sd %.3f)\n",
               q[c], h, var, expect, var / expect - 1, sd_var, mean, sd_mean, kurt, sd_kurt);
        /* 3 % is 3 standard deviations of the variance estimate at n = 20000. */
        CHECK(fabs(var / expect - 1) < 0.03);
        CHECK(fabs(mean) < 4 * sd_mean);
        CHECK(fabs(kurt - 3) < 4 * sd_kurt);
        /* Whiteness: the lag-1 autocorrelation of independent samples has sd 1/sqrt(n). */
        CHECK(fabs(col_corr(&tb, c, c, 0, 1)) < 4 / sqrt(n));
    }
    /* Independent elements, also when they share an intensity. */
    CHECK(fabs(col_corr(&tb, 0, 2, 0, 0)) < 4 / sqrt(n));
    CHECK(fabs(col_corr(&tb, 0, 1, 0, 0)) < 4 / sqrt(n));
    /* A sample is held over its period: exact multiples of h, one new value per hit. */
    CHECK(tb.t[n - 1] == (n - 1) * h || fabs(tb.t[n - 1] - (n - 1) * h) < 1e-9);
    tbl_free(&tb);
}

/* ---- the paper's shaping filter ------------------------------------------------------------ */

/* The exactly discretised filter and the continuous one driven by the same noise:
 * y = sigma sqrt(2/T) T/(T s + 1) xi. The ZOH equivalent of K/(T s + 1), K = sigma sqrt(2T),
 * is K (1 - a)/(z - a) with a = exp(-h/T). */
static void filter_xml(char *xml, size_t size, double sigma, double T, double h, int n,
                       int continuous)
{
    char cont[512] = "";
    if (continuous) {
        snprintf(cont, sizeof cont,
                 "<block name=\"fc\" type=\"TransferFcn\">"
                 "<param name=\"num\" value=\"sigma*sqrt(2/T)*T\"/>"
                 "<param name=\"den\" value=\"[T 1]\"/></block>"
                 "<connect from=\"w.y\" to=\"fc.u\"/><log signal=\"fc.y\"/>");
    }
    snprintf(xml, size,
             "<diagram schema=\"1\" name=\"f\">"
             "<parameters><param name=\"sigma\" value=\"%.17g\"/>"
             "<param name=\"T\" value=\"%.17g\"/><param name=\"h\" value=\"%.17g\"/>"
             "<param name=\"a\" value=\"exp(-h/T)\"/></parameters>"
             "<simulation stop_time=\"%.17g\" solver=\"rk4\" step=\"%.17g\" output_step=\"h\"/>"
             "<block name=\"w\" type=\"BandLimitedWhiteNoise\">"
             "<param name=\"sample_time\" value=\"h\"/></block>"
             "<block name=\"fd\" type=\"DiscreteTransferFcn\">"
             "<param name=\"num\" value=\"sigma*sqrt(2*T)*(1 - a)\"/>"
             "<param name=\"den\" value=\"[1 -a]\"/><param name=\"sample_time\" value=\"h\"/>"
             "</block>"
             "<connect from=\"w.y\" to=\"fd.u\"/><log signal=\"fd.y\"/>%s</diagram>",
             sigma, T, h, (n - 1) * h, continuous ? h / 20 : h, cont);
}

/* Bartlett's variance of the lag-m sample autocorrelation of an AR(1) sequence of pole a. */
static double bartlett_sd(double a, int m, int n)
{
    double a2 = a * a, a2m = pow(a2, m);
    return sqrt(((1 + a2) * (1 - a2m) / (1 - a2) - 2 * m * a2m) / n);
}

static void check_filter(double sigma, double T, double h, int n, int continuous, double published)
{
    static char xml[4096];
    const double a = exp(-h / T);
    const double expect = sigma * sigma * (2 * T / h) * tanh(h / (2 * T));
    /* Discard 20 time constants of start-up transient (the filter starts at rest). */
    const int skip = (int)ceil(20 * T / h);
    const int lags[] = {1, 2, 5, 10, 20};
    table tb;
    filter_xml(xml, sizeof xml, sigma, T, h, n, continuous);
    CHECK(run_xml(xml, NULL, &tb, NULL, 0) == LB_OK);
    CHECK(tb.rows == n);
    if (tb.rows != n) {
        tbl_free(&tb);
        return;
    }
    {
        int ne = n - skip;
        double mean = col_mean(&tb, 0, skip), var = col_moment(&tb, 0, skip, 2, mean);
        double sd_rel = sqrt(2.0 * (1 + a * a) / (ne * (1 - a * a)));
        printf("filter sigma = %g, h/T = %g (%d samples): variance / sigma^2 = %.5f, "
               "(2T/h) tanh(h/2T) = %.5f (published %.5f), 1 sd = %.4f; forward Euler would "
               "give %.5f\n",
               sigma, h / T, ne, var / (sigma * sigma), expect / (sigma * sigma), published, sd_rel,
               1 / (1 - h / (2 * T)));
        /* The closed form reproduces VALIDATION.md's published digits. */
        CHECK_NEAR(expect / (sigma * sigma), published, 5e-6);
        CHECK(4 * sd_rel < 0.03);
        CHECK(fabs(var / expect - 1) < 4 * sd_rel);
        CHECK(fabs(mean) < 4 * sqrt(expect * (1 + a) / ((1 - a) * ne)));
        for (size_t k = 0; k < sizeof lags / sizeof lags[0]; k++) {
            int m = lags[k];
            double r = col_corr(&tb, 0, 0, skip, m), ref = exp(-m * h / T);
            double sd = bartlett_sd(a, m, ne);
            if (ref < 0.05) {
                continue; /* a lag past 3 T says nothing */
            }
            printf("  lag tau = %g T: autocorrelation %.4f, exp(-tau/T) = %.4f, 1 sd = %.4f\n",
                   m * h / T, r, ref, sd);
            CHECK(fabs(r - ref) < 4 * sd);
        }
    }
    if (continuous) {
        /* The continuous filter integrated by rk4 at h/20 through the held input is the exact
         * ZOH solution to rk4's error, (h/20/T)^4 / 120 relative per step. */
        double worst = 0;
        for (int r = 0; r < tb.rows; r++) {
            worst = fmax(worst, fabs(at(&tb, r, 0) - at(&tb, r, 1)));
        }
        printf("  continuous TransferFcn (rk4, h/20) vs exact discretisation: max difference "
               "%.3g sigma\n",
               worst / sigma);
        CHECK(worst / sigma < 1e-6);
    }
    tbl_free(&tb);
}

/* ---- reproducibility ----------------------------------------------------------------------- */

static const char repro_xml[] =
    "<diagram schema=\"1\" name=\"r\">"
    "<simulation stop_time=\"2\" solver=\"rk4\" step=\"0.005\" output_step=\"0.01\" seed=\"7\"/>"
    "<block name=\"w\" type=\"BandLimitedWhiteNoise\"/>"
    "<block name=\"w2\" type=\"BandLimitedWhiteNoise\"/>"
    "<block name=\"w3\" type=\"BandLimitedWhiteNoise\"><param name=\"stream\" value=\"1\"/>"
    "</block>"
    "<block name=\"lag\" type=\"TransferFcn\"><param name=\"den\" value=\"[0.1 1]\"/></block>"
    "<connect from=\"w.y\" to=\"lag.u\"/>"
    "<log signal=\"w.y\"/><log signal=\"w2.y\"/><log signal=\"w3.y\"/><log signal=\"lag.y\"/>"
    "</diagram>";

/* Number of rows where column c of a and b are equal. */
static int same_rows(const table *a, const table *b, int c)
{
    int same = 0;
    for (int r = 0; r < a->rows && r < b->rows; r++) {
        same += at(a, r, c) == at(b, r, c);
    }
    return same;
}

static void test_seeds(void)
{
    table a, b, c, d;
    run_opts ro = {-1, NAN, NULL, NULL};
    CHECK(run_xml(repro_xml, &ro, &a, NULL, 0) == LB_OK);
    CHECK(run_xml(repro_xml, &ro, &b, NULL, 0) == LB_OK);
    ro.seed = 8;
    CHECK(run_xml(repro_xml, &ro, &c, NULL, 0) == LB_OK);
    ro.seed = 7; /* the option equal to the diagram's setting */
    CHECK(run_xml(repro_xml, &ro, &d, NULL, 0) == LB_OK);
    CHECK(a.rows == 201 && b.rows == 201 && c.rows == 201 && d.rows == 201);
    /* The same seed: the same numbers, bit for bit. */
    CHECK(same_rows(&a, &b, 0) == a.rows && same_rows(&a, &b, 3) == a.rows);
    CHECK(same_rows(&a, &d, 0) == a.rows);
    /* Another seed, another block, another stream: other numbers (no row equal). */
    CHECK(same_rows(&a, &c, 0) == 0);
    CHECK(same_rows(&a, &a, 0) == a.rows);
    {
        int w_w2 = 0, w_w3 = 0;
        for (int r = 0; r < a.rows; r++) {
            w_w2 += at(&a, r, 0) == at(&a, r, 1);
            w_w3 += at(&a, r, 0) == at(&a, r, 2);
        }
        CHECK(w_w2 == 0 && w_w3 == 0);
    }
    /* A sample is held between hits: rows at 0.01 spacing are distinct draws, and the lag's
     * output is finite and non-zero. */
    CHECK(at(&a, 1, 0) != at(&a, 2, 0));
    CHECK(isfinite(at(&a, a.rows - 1, 3)) && at(&a, a.rows - 1, 3) != 0.0);
    printf("seeds: seed 7 twice identical over %d rows, seed 8, another block and stream 1 share "
           "no sample\n",
           a.rows);
    tbl_free(&a);
    tbl_free(&b);
    tbl_free(&c);
    tbl_free(&d);
}

/* An offset shifts the hits, not the draws: sample k is at offset + k h. */
static void test_offset(void)
{
    const char *fmt = "<diagram schema=\"1\" name=\"o\">"
                      "<simulation stop_time=\"1\" solver=\"rk4\" step=\"0.005\" "
                      "output_step=\"0.005\"/>"
                      "<block name=\"w\" type=\"BandLimitedWhiteNoise\">"
                      "<param name=\"sample_time\" value=\"%s\"/></block>"
                      "<log signal=\"w.y\"/></diagram>";
    char xml[1024];
    table plain, shifted;
    int same = 0, rows = 0;
    snprintf(xml, sizeof xml, fmt, "0.01");
    CHECK(run_xml(xml, NULL, &plain, NULL, 0) == LB_OK);
    snprintf(xml, sizeof xml, fmt, "[0.01 0.005]");
    CHECK(run_xml(xml, NULL, &shifted, NULL, 0) == LB_OK);
    /* Row 2k of plain is t = k h (sample k); row 2k + 1 of shifted is t = 0.005 + k h. */
    for (int k = 0; 2 * k + 1 < shifted.rows && 2 * k < plain.rows; k++) {
        same += at(&plain, 2 * k, 0) == at(&shifted, 2 * k + 1, 0);
        rows++;
    }
    printf("offset 0.005: %d of %d samples equal to the unshifted block's\n", same, rows);
    CHECK(rows >= 99 && same == rows);
    tbl_free(&plain);
    tbl_free(&shifted);
}

/* ---- resume from a snapshot ---------------------------------------------------------------- */

static void check_resume(double t_at)
{
    snaps keep = {{NULL}, 0};
    run_opts ro = {-1, t_at, &keep, NULL};
    table full, tail;
    int off = 0;
    double worst = 0;
    CHECK(run_xml(repro_xml, &ro, &full, NULL, 0) == LB_OK);
    CHECK(keep.n == 1);
    if (keep.n != 1) {
        tbl_free(&full);
        return;
    }
    ro.snapshot_at = NAN;
    ro.resume = keep.s[0];
    CHECK(run_xml(repro_xml, &ro, &tail, NULL, 0) == LB_OK);
    while (tail.rows > 0 && off < full.rows && full.t[off] != tail.t[0]) {
        off++;
    }
    CHECK(tail.rows > 10 && off + tail.rows == full.rows);
    for (int r = 0; r < tail.rows && off + r < full.rows; r++) {
        for (int c = 0; c < full.width; c++) {
            worst = fmax(worst, fabs(at(&full, off + r, c) - at(&tail, r, c)));
        }
    }
    printf("resumed at t = %g: %d rows, max difference from the full run %.3g\n", t_at, tail.rows,
           worst);
    CHECK(worst == 0.0);
    lb_snapshot_destroy(keep.s[0]);
    tbl_free(&full);
    tbl_free(&tail);
}

/* ---- bad parameters ------------------------------------------------------------------------ */

static void check_refused(const char *param, const char *value, const char *needle)
{
    char xml[1024], msg[2048];
    table tb;
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\" name=\"b\"><simulation stop_time=\"0.1\"/>"
             "<block name=\"w\" type=\"BandLimitedWhiteNoise\">"
             "<param name=\"%s\" value=\"%s\"/></block><log signal=\"w.y\"/></diagram>",
             param, value);
    CHECK(run_xml(xml, NULL, &tb, msg, sizeof msg) != LB_OK);
    printf("refused %s=%s: %s\n", param, value, msg);
    CHECK(strstr(msg, needle) != NULL);
    tbl_free(&tb);
}

static void test_refusals(void)
{
    check_refused("sample_time", "-1", "cannot inherit");
    check_refused("sample_time", "0", "sample_time");
    check_refused("intensity", "[1 -2]", "intensity");
    check_refused("stream", "1.5", "stream");
    check_refused("width", "0", "width");
}

static void test_width(void)
{
    const char xml[] = "<diagram schema=\"1\" name=\"w\"><simulation stop_time=\"0.1\" "
                       "solver=\"rk4\" step=\"0.01\" output_step=\"0.01\"/>"
                       "<block name=\"w\" type=\"BandLimitedWhiteNoise\">"
                       "<param name=\"width\" value=\"4\"/><param name=\"intensity\" "
                       "value=\"0\"/></block><log signal=\"w.y\"/></diagram>";
    table tb;
    double worst = 0;
    CHECK(run_xml(xml, NULL, &tb, NULL, 0) == LB_OK);
    CHECK(tb.width == 4 && tb.rows == 11);
    for (int r = 0; r < tb.rows; r++) {
        for (int c = 0; c < tb.width; c++) {
            worst = fmax(worst, fabs(at(&tb, r, c)));
        }
    }
    CHECK(worst == 0.0); /* zero intensity: silence */
    tbl_free(&tb);
}

int main(void)
{
    test_sample_variance();
    check_filter(1.5, 0.1, 0.01, 400000, 0, 0.99917);
    check_filter(0.8, 0.1, 0.1, 100000, 1, 0.92423);
    test_seeds();
    test_offset();
    check_resume(1.0);
    check_resume(1.005);
    test_refusals();
    test_width();
    return lb_test_report("test_noise");
}
