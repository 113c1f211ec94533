/*
 * limber/random.h, the one implementation of the engine's noise, the conformance host's and
 * limber mc's draws. References: SplitMix64's published output for seed 0 (Vigna's
 * splitmix64.c), and values computed independently in Python 3 with exact integers (the
 * formulas of random.h, quoted next to each).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "limber/random.h"
#include "testlib.h"

int main(void)
{
    /* SplitMix64 seeded with 0: state += 0x9e3779b97f4a7c15 before each output. */
    static const uint64_t splitmix0[] = {0xe220a8397b1dcdafULL, 0x6e789e6aa1b965f4ULL,
                                         0x06c45d188009454fULL, 0xf88bb8a8724c81ecULL};
    uint64_t state = 0;
    double sum = 0, sum2 = 0, usum = 0, umin = 1, umax = 0;
    const int n = 200000;
    for (int i = 0; i < 4; i++) {
        CHECK(lb_random_mix(state) == splitmix0[i]);
        state += 0x9e3779b97f4a7c15ULL;
    }
    /* FNV-1a's prime and xor-then-multiply step from the offset 1469598103934665603 (the
     * engine's since its first noise source): h("a") = (offset ^ 0x61) * 1099511628211 mod 2^64,
     * h("foobar") by Python. */
    CHECK(lb_random_hash("") == 1469598103934665603ULL);
    CHECK(lb_random_hash("a") == 0x44bd8ad473cd9906ULL);
    CHECK(lb_random_hash("foobar") == 0x88fad7c0a8ff07f2ULL);
    /* Python: u1 = ((mix(12345) >> 11) + 1) * 2**-53, u2 = (mix(12345 ^ 0x5851f42d4c957f2d) >> 11)
     * * 2**-53, sqrt(-2 log u1) cos(6.283185307179586 u2). */
    CHECK(lb_random_uniform(12345) == 0.1840764708501983);
    CHECK_NEAR(lb_random_normal(12345), 0.8083083836043511, 1e-15);
    /* Moments over n keys: the mean within 5 standard errors, the variance within 5 % . */
    for (int i = 0; i < n; i++) {
        uint64_t k = lb_random_mix((uint64_t)i);
        double g = lb_random_normal(k), u = lb_random_uniform(k);
        sum += g;
        sum2 += g * g;
        usum += u;
        umin = fmin(umin, u);
        umax = fmax(umax, u);
    }
    CHECK_NEAR(sum / n, 0.0, 5.0 / sqrt(n));
    CHECK_NEAR(sum2 / n, 1.0, 0.05);
    CHECK_NEAR(usum / n, 0.5, 5.0 * sqrt(1.0 / 12.0 / n));
    CHECK(umin >= 0.0 && umax < 1.0);
    return lb_test_report("random");
}
