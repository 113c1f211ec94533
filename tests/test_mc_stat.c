/*
 * The exact statistics of Monte Carlo campaigns (engine/mc/stat.c, limber/mc.h).
 *
 * References: the rounded sums are Python's math.fsum of the same terms (its documentation's
 * fsum([0.1] * 10) == 1.0; the ties are worked out by hand from the binary values and agree with
 * fsum: 1 + 2^-53 is halfway between 1 and 1 + 2^-52 and rounds to the even 1, 1 + 2^-52 + 2^-53
 * to the even 1 + 2^-51, and 1 + 2^-53 + 2^-80 lies above the tie and rounds up to 1 + 2^-52).
 * The standard deviations are closed forms (1e9 - 1, 1e9, 1e9 + 1 have the sample standard
 * deviation 1: squared deviations 1, 0, 1 over n - 1 = 2). Order independence is checked bit for
 * bit: the same terms added forwards, backwards, and in three groups merged, give identical
 * statistics, and the same canonical partials (lb_mc_sum_canonical).
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "limber/mc.h"
#include "limber/random.h"
#include "testlib.h"

static double sum_of(const double *x, int n)
{
    lb_mc_sum s;
    memset(&s, 0, sizeof s);
    for (int k = 0; k < n; k++) {
        lb_mc_sum_add(&s, x[k]);
    }
    return lb_mc_sum_round(&s);
}

static void test_rounding(void)
{
    double tenth[10], cancel[3] = {1e100, 1.0, -1e100};
    double tie_even[2] = {1.0, 0x1p-53}, tie_up[2] = {1.0 + 0x1p-52, 0x1p-53};
    double above[3] = {1.0, 0x1p-53, 0x1p-80}, above_rev[3] = {0x1p-80, 0x1p-53, 1.0};
    double naive = 0;
    for (int k = 0; k < 10; k++) {
        tenth[k] = 0.1;
        naive += 0.1;
    }
    CHECK(naive != 1.0); /* the case is a real one: plain addition misses it */
    CHECK(sum_of(tenth, 10) == 1.0);
    CHECK(sum_of(cancel, 3) == 1.0);
    CHECK(sum_of(tie_even, 2) == 1.0);
    CHECK(sum_of(tie_up, 2) == 1.0 + 0x1p-51);
    CHECK(sum_of(above, 3) == 1.0 + 0x1p-52);
    CHECK(sum_of(above_rev, 3) == 1.0 + 0x1p-52);
    CHECK(sum_of(NULL, 0) == 0.0);
}

static void test_products(void)
{
    /* (1 + 2^-30)^2 = 1 + 2^-29 + 2^-60: the product's rounding error 2^-60 is kept. */
    lb_mc_sum s;
    double x = 1.0 + 0x1p-30;
    memset(&s, 0, sizeof s);
    lb_mc_sum_add_product(&s, x, x);
    lb_mc_sum_add(&s, -1.0);
    lb_mc_sum_add(&s, -0x1p-29);
    CHECK(lb_mc_sum_round(&s) == 0x1p-60);
}

static void test_std(void)
{
    lb_mc_stat s;
    double big[3] = {1e9 - 1, 1e9, 1e9 + 1};
    lb_mc_stat_init(&s);
    CHECK(isnan(lb_mc_stat_mean(&s)) && isnan(lb_mc_stat_std(&s)));
    for (int k = 0; k < 3; k++) {
        lb_mc_stat_add(&s, big[k]);
    }
    CHECK(s.count == 3);
    CHECK(lb_mc_stat_mean(&s) == 1e9);
    CHECK(lb_mc_stat_std(&s) == 1.0);
    CHECK(s.min == 1e9 - 1 && s.max == 1e9 + 1);
    /* A mean of 1e15 with a spread of 0.5: the one-pass formula in doubles loses it all. */
    lb_mc_stat_init(&s);
    lb_mc_stat_add(&s, 1e15);
    lb_mc_stat_add(&s, 1e15 + 1.0);
    CHECK(lb_mc_stat_mean(&s) == 1e15 + 0.5);
    CHECK_NEAR(lb_mc_stat_std(&s), sqrt(0.5), 1e-16); /* (0.25 + 0.25) / 1 */
}

static void test_special(void)
{
    lb_mc_stat s;
    lb_mc_sum e;
    lb_mc_stat_init(&s);
    lb_mc_stat_add(&s, 1.0);
    lb_mc_stat_add(&s, INFINITY);
    CHECK(lb_mc_stat_mean(&s) == INFINITY);
    CHECK(isnan(lb_mc_stat_std(&s)));
    CHECK(s.max == INFINITY && s.min == 1.0);
    lb_mc_stat_add(&s, NAN);
    CHECK(isnan(s.min) && isnan(s.max) && isnan(lb_mc_stat_mean(&s)));
    /* The sum leaving the range of doubles is an infinity, not a wrong finite number. */
    memset(&e, 0, sizeof e);
    lb_mc_sum_add(&e, 1e308);
    lb_mc_sum_add(&e, 1e308);
    CHECK(lb_mc_sum_round(&e) == INFINITY);
}

/* Values over about 100 binary orders of magnitude (their squares 200: well within the 40
 * partials of an exact sum), of both signs, from a fixed stream. */
static double term(int k)
{
    uint64_t key = lb_random_mix((uint64_t)k);
    double u = lb_random_uniform(key), z = lb_random_normal(key ^ 1);
    return (u < 0.5 ? -1.0 : 1.0) * exp(8.0 * z);
}

static int same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

static void test_order(void)
{
    enum { N = 3000 };
    lb_mc_stat fwd, rev, part[3], merged;
    lb_mc_stat_init(&fwd);
    lb_mc_stat_init(&rev);
    lb_mc_stat_init(&merged);
    for (int g = 0; g < 3; g++) {
        lb_mc_stat_init(&part[g]);
    }
    for (int k = 0; k < N; k++) {
        lb_mc_stat_add(&fwd, term(k));
        lb_mc_stat_add(&rev, term(N - 1 - k));
        lb_mc_stat_add(&part[k % 3], term(k));
    }
    for (int g = 2; g >= 0; g--) {
        lb_mc_stat_merge(&merged, &part[g]);
    }
    CHECK(fwd.count == N && rev.count == N && merged.count == N);
    CHECK(same_bits(lb_mc_stat_mean(&fwd), lb_mc_stat_mean(&rev)));
    CHECK(same_bits(lb_mc_stat_mean(&fwd), lb_mc_stat_mean(&merged)));
    CHECK(same_bits(lb_mc_stat_std(&fwd), lb_mc_stat_std(&rev)));
    CHECK(same_bits(lb_mc_stat_std(&fwd), lb_mc_stat_std(&merged)));
    CHECK(same_bits(lb_mc_sum_round(&fwd.sumsq), lb_mc_sum_round(&merged.sumsq)));
    CHECK(fwd.min == merged.min && fwd.max == merged.max);
    /* The canonical partials are the same numbers, though the partials themselves need not be;
     * they add up to the sum, the first (largest) being the rounded sum. */
    {
        lb_mc_sum a, b, c;
        lb_mc_sum_canonical(&fwd.sum, &a);
        lb_mc_sum_canonical(&merged.sum, &b);
        CHECK(a.n == b.n && a.n > 0 && memcmp(a.part, b.part, (size_t)a.n * sizeof a.part[0]) == 0);
        CHECK(same_bits(a.part[a.n - 1], lb_mc_sum_round(&fwd.sum)));
        for (int k = 1; k < a.n; k++) {
            CHECK(fabs(a.part[k - 1]) < fabs(a.part[k]));
        }
        memset(&c, 0, sizeof c);
        for (int k = 0; k < a.n; k++) {
            lb_mc_sum_add(&c, a.part[k]);
        }
        for (int k = 0; k < fwd.sum.n; k++) {
            lb_mc_sum_add(&c, -fwd.sum.part[k]);
        }
        CHECK(lb_mc_sum_round(&c) == 0.0); /* the canonical parts sum to the same exact value */
        lb_mc_sum_canonical(&fwd.sumsq, &a);
        lb_mc_sum_canonical(&rev.sumsq, &b);
        CHECK(a.n == b.n && memcmp(a.part, b.part, (size_t)a.n * sizeof a.part[0]) == 0);
    }
    CHECK(isfinite(lb_mc_stat_mean(&fwd)) && lb_mc_stat_std(&fwd) > 0);
    /* Merging an empty set changes nothing. */
    lb_mc_stat_init(&part[0]);
    lb_mc_stat_merge(&merged, &part[0]);
    CHECK(merged.count == N && same_bits(lb_mc_stat_mean(&fwd), lb_mc_stat_mean(&merged)));
}

int main(void)
{
    test_rounding();
    test_products();
    test_std();
    test_special();
    test_order();
    return lb_test_report("test_mc_stat");
}
