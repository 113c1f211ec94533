/*
 * The distributions and random streams of Monte Carlo campaigns (engine/mc/dist.c), checked
 * statistically.
 *
 * Each distribution is drawn N = 200000 times from the campaign streams (runs 0..N-1 of one
 * seed), and every estimate must lie within 5 standard errors of the estimator of its exact
 * value (two-sided 5 sigma: a correct generator fails one such check with probability
 * 5.7e-7):
 * - mean: se = sd / sqrt(N);
 * - variance: se = sqrt((m4 - s^4) / N), m4 the sample's fourth central moment;
 * - percentile p: the count of draws at or below the exact quantile is Binomial(N, p), se =
 *   sqrt(N p (1 - p)); the quantiles are scipy's (norm.ppf, truncnorm.ppf, values below);
 * - correlation r against rho: Fisher's atanh(r) is normal with sd 1 / sqrt(N - 3);
 * - discrete frequencies: Pearson's chi-square below scipy's chi2.isf(5.733e-7, k - 1)
 *   (31.812108348602646 for k = 4, 34.55504656488841 for k = 5).
 * The exact moments are closed forms (uniform; truncated normal: mu + sigma (phi(a) - phi(b)) /
 * Z and its variance; log-normal: its log is normal). The draws are deterministic, so these
 * checks pass or fail the same way every time.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "limber/mc.h"
#include "limber/random.h"
#include "testlib.h"

enum { N = 200000 };
static const double SIGMAS = 5.0;
static const double P[5] = {0.01, 0.1, 0.5, 0.9, 0.99};
/* scipy.stats.norm.ppf(P) */
static const double Z[5] = {-2.3263478740408408, -1.2815515655446004, 0.0, 1.2815515655446004,
                            2.3263478740408408};

static double sample[N];

static void draw(const lb_mc_dist *d, const char *name, uint64_t seed)
{
    lb_mc_param p = {(char *)name, "", *d, NULL};
    for (long i = 0; i < N; i++) {
        lb_mc_draw_run(&p, 1, NULL, seed, (uint64_t)i, &sample[i]);
    }
}

/* The mean and the variance of f(sample) within 5 standard errors of mean and var. */
static void check_moments(const char *what, double mean, double var, int take_log)
{
    double s = 0, m, m2 = 0, m4 = 0, se_mean, se_var;
    for (long i = 0; i < N; i++) {
        s += take_log ? log(sample[i]) : sample[i];
    }
    m = s / N;
    for (long i = 0; i < N; i++) {
        double d = (take_log ? log(sample[i]) : sample[i]) - m;
        m2 += d * d;
        m4 += d * d * d * d;
    }
    m2 /= N - 1;
    m4 /= N;
    se_mean = sqrt(var / N);
    se_var = sqrt((m4 - m2 * m2) / N);
    if (fabs(m - mean) > SIGMAS * se_mean || fabs(m2 - var) > SIGMAS * se_var) {
        lb_test_fail(__FILE__, __LINE__,
                     "%s: mean %.9g (want %.9g, 5 se %.3g), var %.9g (want %.9g, 5 se %.3g)", what,
                     m, mean, SIGMAS * se_mean, m2, var, SIGMAS * se_var);
    }
    lb_test_checks++;
}

/* The count of draws <= q[k] is Binomial(N, P[k]). */
static void check_percentiles(const char *what, const double *q)
{
    for (int k = 0; k < 5; k++) {
        long c = 0;
        double want = N * P[k], se = sqrt(N * P[k] * (1 - P[k]));
        for (long i = 0; i < N; i++) {
            c += sample[i] <= q[k];
        }
        lb_test_checks++;
        if (fabs((double)c - want) > SIGMAS * se) {
            lb_test_fail(__FILE__, __LINE__,
                         "%s: %ld draws <= the %g quantile %.9g, want %.0f +- %.0f", what, c, P[k],
                         q[k], want, SIGMAS * se);
        }
    }
}

static lb_mc_dist dist(lb_mc_dist_kind kind, int n, const double *v)
{
    lb_mc_dist d = {kind, (double *)v, n, NULL};
    return d;
}

static void test_normal(void)
{
    double v[2] = {3.0, 0.5}, q[5];
    lb_mc_dist d = dist(LB_MC_DIST_NORMAL, 2, v);
    draw(&d, "K", 11);
    check_moments("normal(3,0.5)", 3.0, 0.25, 0);
    for (int k = 0; k < 5; k++) {
        q[k] = 3.0 + 0.5 * Z[k];
    }
    check_percentiles("normal(3,0.5)", q);
}

static void test_uniform(void)
{
    double v[2] = {-1.0, 3.0}, q[5], lo = INFINITY, hi = -INFINITY;
    lb_mc_dist d = dist(LB_MC_DIST_UNIFORM, 2, v);
    draw(&d, "wind", 2);
    check_moments("uniform(-1,3)", 1.0, 16.0 / 12.0, 0);
    for (int k = 0; k < 5; k++) {
        q[k] = -1.0 + 4.0 * P[k];
    }
    check_percentiles("uniform(-1,3)", q);
    for (long i = 0; i < N; i++) {
        lo = fmin(lo, sample[i]);
        hi = fmax(hi, sample[i]);
    }
    CHECK(lo >= -1.0 && hi <= 3.0);
}

static double phi(double x)
{
    return exp(-0.5 * x * x) / sqrt(6.283185307179586);
}

static double Phi(double x)
{
    return 0.5 * erfc(-x / sqrt(2.0));
}

static void test_truncnormal(void)
{
    double v[4] = {1.0, 2.0, -0.5, 4.0}, lo = INFINITY, hi = -INFINITY;
    /* scipy.stats.truncnorm(-0.75, 1.5, loc=1, scale=2).ppf(P) */
    static const double q[5] = {-0.4534774901045868, -0.06445686169631726, 1.4033268725647385,
                                3.1835705543896755, 3.895080217123892};
    double a = (v[2] - v[0]) / v[1], b = (v[3] - v[0]) / v[1], Zm = Phi(b) - Phi(a);
    double r = (phi(a) - phi(b)) / Zm;
    double mean = v[0] + v[1] * r;
    double var = v[1] * v[1] * (1 + (a * phi(a) - b * phi(b)) / Zm - r * r);
    lb_mc_dist d = dist(LB_MC_DIST_TRUNCNORMAL, 4, v);
    char err[256];
    CHECK(lb_mc_dist_check(&d, err, sizeof err) == 0);
    /* The closed form against scipy's truncnorm(...).mean(), .std(). */
    CHECK_NEAR(mean, 1.4857861005641708, 1e-12);
    CHECK_NEAR(sqrt(var), 1.1771065629744086, 1e-12);
    draw(&d, "x_cg", 4);
    check_moments("truncnormal(1,2,-0.5,4)", mean, var, 0);
    check_percentiles("truncnormal(1,2,-0.5,4)", q);
    for (long i = 0; i < N; i++) {
        lo = fmin(lo, sample[i]);
        hi = fmax(hi, sample[i]);
    }
    CHECK(lo >= -0.5 && hi <= 4.0);
    /* One-sided tail: [mu + 2 sigma, mu + 3 sigma] holds 2.1 % and is respected. */
    {
        double w[4] = {0.0, 1.0, 2.0, 3.0};
        lb_mc_dist t = dist(LB_MC_DIST_TRUNCNORMAL, 4, w);
        draw(&t, "tail", 9);
        lo = INFINITY;
        hi = -INFINITY;
        for (long i = 0; i < N; i++) {
            lo = fmin(lo, sample[i]);
            hi = fmax(hi, sample[i]);
        }
        CHECK(lo >= 2.0 && hi <= 3.0);
    }
}

static void test_lognormal(void)
{
    double v[2] = {0.5, 0.3}, q[5];
    lb_mc_dist d = dist(LB_MC_DIST_LOGNORMAL, 2, v);
    draw(&d, "T", 5);
    for (long i = 0; i < N; i++) {
        if (!(sample[i] > 0)) {
            CHECK(sample[i] > 0);
            return;
        }
    }
    check_moments("log of lognormal(0.5,0.3)", 0.5, 0.09, 1);
    for (int k = 0; k < 5; k++) {
        q[k] = exp(0.5 + 0.3 * Z[k]);
    }
    check_percentiles("lognormal(0.5,0.3)", q);
    /* The mean itself: exp(mu + sigma^2 / 2), sd sqrt(exp(s^2) - 1) times it. */
    {
        double mean = exp(0.5 + 0.045), sd = mean * sqrt(exp(0.09) - 1), s = 0;
        for (long i = 0; i < N; i++) {
            s += sample[i];
        }
        CHECK_NEAR(s / N, mean, SIGMAS * sd / sqrt(N));
    }
}

/* Pearson's chi-square of the value counts against weights w (k values 1..k). */
static double chi_square(int k, const double *w)
{
    double total = 0, x2 = 0;
    long count[8] = {0};
    for (int j = 0; j < k; j++) {
        total += w[j];
    }
    for (long i = 0; i < N; i++) {
        int j = (int)sample[i] - 1;
        if (j < 0 || j >= k || sample[i] != j + 1) {
            return INFINITY;
        }
        count[j]++;
    }
    for (int j = 0; j < k; j++) {
        double e = N * w[j] / total;
        x2 += (count[j] - e) * (count[j] - e) / e;
    }
    return x2;
}

static void test_discrete(void)
{
    double v[5] = {1, 2, 3, 4, 5}, w[4] = {1, 2, 3, 4}, ones[5] = {1, 1, 1, 1, 1};
    lb_mc_dist d = dist(LB_MC_DIST_DISCRETE, 5, v);
    double x2;
    draw(&d, "cfg", 3);
    x2 = chi_square(5, ones);
    if (!(x2 < 34.55504656488841)) {
        lb_test_fail(__FILE__, __LINE__, "discrete(1..5): chi-square %g", x2);
    }
    lb_test_checks++;
    d.n = 4;
    d.w = w;
    draw(&d, "cfg", 3);
    x2 = chi_square(4, w);
    if (!(x2 < 31.812108348602646)) {
        lb_test_fail(__FILE__, __LINE__, "discrete weights 1:2:3:4: chi-square %g", x2);
    }
    lb_test_checks++;
    /* A weight of 0 is never drawn. */
    {
        double w0[3] = {1, 0, 1};
        d.n = 3;
        d.w = w0;
        draw(&d, "zero", 1);
        for (long i = 0; i < N; i++) {
            if (sample[i] == 2) {
                CHECK(sample[i] != 2);
                break;
            }
        }
    }
}

/* Today's --vary draws, pinned: run 7 of docs/montecarlo.md's campaign (seed 1), as the
 * pre-lb_mc_dist limber mc wrote them in run_7.json; list cycles with the run number. */
static void test_pinned(void)
{
    double vn[2] = {2, 0.2}, vu[2] = {2.8, 3.4}, vl[3] = {1, 4, 9}, out[3];
    lb_mc_param p[3] = {{"Kp", "", dist(LB_MC_DIST_NORMAL, 2, vn), NULL},
                        {"wn", "", dist(LB_MC_DIST_UNIFORM, 2, vu), NULL},
                        {"x0", "", dist(LB_MC_DIST_LIST, 3, vl), NULL}};
    lb_mc_draw_run(p, 3, NULL, 1, 7, out);
    CHECK(out[0] == 1.7259649953740512);
    CHECK(out[1] == 3.0998197442674202);
    CHECK(out[2] == 4);
}

static void test_correlation(void)
{
    static const double c[9] = {1, 0.6, -0.3, 0.6, 1, 0.2, -0.3, 0.2, 1};
    double L[9], vn[2] = {10, 2}, vl[2] = {0.1, 0.5}, vm[2] = {-1, 0.1}, x[3];
    static double y[3][N];
    int idx[3] = {0, 1, 2};
    lb_mc_param p[3] = {{"m", "", dist(LB_MC_DIST_NORMAL, 2, vn), NULL},
                        {"Iyy", "", dist(LB_MC_DIST_LOGNORMAL, 2, vl), NULL},
                        {"x_cg", "", dist(LB_MC_DIST_NORMAL, 2, vm), NULL}};
    lb_mc_corr corr = {3, idx, L};
    char err[512];
    CHECK(lb_mc_corr_factor(3, c, L, err, sizeof err) == 0);
    /* L L^T is the matrix. */
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            double s = 0;
            for (int k = 0; k < 3; k++) {
                s += L[i * 3 + k] * L[j * 3 + k];
            }
            CHECK_NEAR(s, c[i * 3 + j], 1e-15);
        }
    }
    CHECK(L[1] == 0 && L[2] == 0 && L[5] == 0);
    for (long i = 0; i < N; i++) {
        lb_mc_draw_run(p, 3, &corr, 21, (uint64_t)i, x);
        y[0][i] = x[0];
        y[1][i] = log(x[1]);
        y[2][i] = x[2];
    }
    for (int a = 0; a < 3; a++) {
        double mu = p[a].d.v[0], sd = p[a].d.v[1];
        memcpy(sample, y[a], sizeof sample);
        check_moments(p[a].name, mu, sd * sd, 0);
        for (int b = a + 1; b < 3; b++) {
            double ma = 0, mb = 0, sab = 0, saa = 0, sbb = 0, r;
            for (long i = 0; i < N; i++) {
                ma += y[a][i];
                mb += y[b][i];
            }
            ma /= N;
            mb /= N;
            for (long i = 0; i < N; i++) {
                sab += (y[a][i] - ma) * (y[b][i] - mb);
                saa += (y[a][i] - ma) * (y[a][i] - ma);
                sbb += (y[b][i] - mb) * (y[b][i] - mb);
            }
            r = sab / sqrt(saa * sbb);
            CHECK_NEAR(atanh(r), atanh(c[a * 3 + b]), SIGMAS / sqrt(N - 3.0));
        }
    }
    /* The identity correlation draws what independent parameters draw, bit for bit. */
    {
        static const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        double free_[3];
        CHECK(lb_mc_corr_factor(3, id, L, err, sizeof err) == 0);
        for (long i = 0; i < 1000; i++) {
            lb_mc_draw_run(p, 3, &corr, 5, (uint64_t)i, x);
            lb_mc_draw_run(p, 3, NULL, 5, (uint64_t)i, free_);
            if (memcmp(x, free_, sizeof x) != 0) {
                CHECK(memcmp(x, free_, sizeof x) == 0);
                break;
            }
        }
    }
}

static void refused(int n, const double *c, const char *want)
{
    double L[16];
    char err[512] = "";
    lb_test_checks++;
    if (lb_mc_corr_factor(n, c, L, err, sizeof err) == 0 || strstr(err, want) == NULL) {
        lb_test_fail(__FILE__, __LINE__, "expected a refusal with '%s', got '%s'", want, err);
    }
}

static void test_bad(void)
{
    static const double nonsym[4] = {1, 0.5, 0.4, 1};
    static const double diag[4] = {2, 0.5, 0.5, 1};
    static const double big[4] = {1, 1.5, 1.5, 1};
    static const double one[4] = {1, 1, 1, 1};
    /* Pairwise fine, jointly impossible: eigenvalues of this matrix include -0.8. */
    static const double npd[9] = {1, 0.9, 0.9, 0.9, 1, -0.9, 0.9, -0.9, 1};
    double v2[2] = {1, -1}, v4[4] = {0, 1, 3, 2}, far[4] = {0, 1, 10, 11}, w[2] = {1, -1};
    char err[512];
    lb_mc_dist d;
    refused(2, nonsym, "not symmetric: row 1, column 2 is 0.5 but row 2, column 1 is 0.40");
    refused(2, diag, "diagonal must be 1, got 2 in row 1");
    refused(2, big, "must lie in [-1, 1], got 1.5 in row 1, column 2");
    refused(2, one, "not positive definite (its leading 2 x 2 minor is not)");
    refused(3, npd, "not positive definite (its leading 3 x 3 minor is not)");
    d = dist(LB_MC_DIST_LOGNORMAL, 2, v2);
    CHECK(lb_mc_dist_check(&d, err, sizeof err) == 1 && strstr(err, "sigma must not be negative"));
    d = dist(LB_MC_DIST_TRUNCNORMAL, 2, v2);
    CHECK(lb_mc_dist_check(&d, err, sizeof err) == 2 &&
          strcmp(err, "truncnormal(mu,sigma,a,b) needs 4 numbers, got 2") == 0);
    d = dist(LB_MC_DIST_TRUNCNORMAL, 4, v4);
    CHECK(lb_mc_dist_check(&d, err, sizeof err) == 1 &&
          strstr(err, "needs a < b, got a = 3, b = 2"));
    d = dist(LB_MC_DIST_TRUNCNORMAL, 4, far);
    CHECK(lb_mc_dist_check(&d, err, sizeof err) == 1 && strstr(err, "holds less than 0.001"));
    d = dist(LB_MC_DIST_DISCRETE, 2, v2);
    d.w = w;
    CHECK(lb_mc_dist_check(&d, err, sizeof err) == 1 && strstr(err, "weight 2 must be"));
}

int main(void)
{
    test_pinned();
    test_normal();
    test_uniform();
    test_truncnormal();
    test_lognormal();
    test_discrete();
    test_correlation();
    test_bad();
    return lb_test_report("test_mc_dist");
}
