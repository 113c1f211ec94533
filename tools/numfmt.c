/*
 * Shortest round-trip number text: the Ryu algorithm (Ulf Adams, "Ryu: fast float-to-string
 * conversion", PLDI 2018), written for limber from the paper. Measurements and the reasons for
 * not using printf: docs/numbers.md.
 *
 * A finite nonzero double is m2 * 2^e2. Every real number strictly inside (or, for an even m2,
 * on the edge of) the interval between the midpoints to its neighbours reads back as it. Ryu
 * scales the interval's lower end, centre and upper end by a power of ten (one 64 x 128-bit
 * multiplication with a table entry each), then drops decimal digits while the scaled ends still
 * differ, keeping track of whether the dropped digits were all zero so that the edges and ties
 * are handled exactly. The result is the decimal with the fewest digits inside the interval,
 * and of those the nearest to the double.
 */
#include <stdint.h>
#include <string.h>

#include "tools/numfmt.h"

__extension__ typedef unsigned __int128 numfmt_u128;

#include "tools/numfmt_table.h"

#define MANTISSA_BITS 52
#define EXPONENT_BIAS 1023

/* floor(log10(2^e)), 0 <= e <= 1650. */
static int32_t log10_pow2(int32_t e)
{
    return (int32_t)(((uint32_t)e * 78913u) >> 18);
}

/* floor(log10(5^e)), 0 <= e <= 2620. */
static int32_t log10_pow5(int32_t e)
{
    return (int32_t)(((uint32_t)e * 732923u) >> 20);
}

/* The bit length of 5^e (1 for e = 0), 0 <= e <= 3528. */
static int32_t pow5_bits(int32_t e)
{
    return (int32_t)(((uint32_t)e * 1217359u) >> 19) + 1;
}

static int divisible_by_pow5(uint64_t v, int32_t p)
{
    for (int32_t k = 0; k < p; k++) {
        if (v % 5 != 0) {
            return 0;
        }
        v /= 5;
    }
    return 1;
}

static int divisible_by_pow2(uint64_t v, int32_t p)
{
    return (v & ((UINT64_C(1) << p) - 1)) == 0;
}

/* floor(m * mul / 2^j) for a table entry mul (at most 126 bits), m < 2^55 and j >= 64: the
 * product's top bits, which fit in 64 bits. */
static uint64_t mul_shift(uint64_t m, const uint64_t *mul, int32_t j)
{
    numfmt_u128 lo = (numfmt_u128)m * mul[0];
    numfmt_u128 hi = (numfmt_u128)m * mul[1];
    return (uint64_t)(((lo >> 64) + hi) >> (j - 64));
}

typedef struct decimal {
    uint64_t digits; /* the significand, without trailing zeros beyond the shortest */
    int32_t exp;     /* value = digits * 10^exp */
} decimal;

/* The shortest decimal of the finite nonzero double with these fields. */
static decimal shortest(uint64_t ieee_mantissa, uint32_t ieee_exponent)
{
    int32_t e2, e10, removed = 0;
    uint64_t m2, mv, vr, vp, vm;
    uint32_t mm_shift;
    int accept_bounds, vm_exact = 0, vr_exact = 0;
    uint8_t last = 0;
    decimal d;
    /* Two extra bits (e2 - 2) so that the interval's ends are integers too. */
    if (ieee_exponent == 0) {
        e2 = 1 - EXPONENT_BIAS - MANTISSA_BITS - 2;
        m2 = ieee_mantissa;
    } else {
        e2 = (int32_t)ieee_exponent - EXPONENT_BIAS - MANTISSA_BITS - 2;
        m2 = (UINT64_C(1) << MANTISSA_BITS) | ieee_mantissa;
    }
    /* An even significand rounds ties to itself: the interval's ends belong to it. */
    accept_bounds = (m2 & 1) == 0;
    mv = 4 * m2;
    /* The gap below is half the gap above at a power of two (not for the smallest exponent). */
    mm_shift = ieee_mantissa != 0 || ieee_exponent <= 1;
    if (e2 >= 0) {
        /* vr = floor(mv * 2^e2 / 10^q): a multiplication by 2^k / 5^q. */
        int32_t q = log10_pow2(e2) - (e2 > 3);
        int32_t k = NUMFMT_BITS + pow5_bits(q) - 1;
        int32_t j = -e2 + q + k;
        e10 = q;
        vr = mul_shift(mv, numfmt_inv[q], j);
        vp = mul_shift(mv + 2, numfmt_inv[q], j);
        vm = mul_shift(mv - 1 - mm_shift, numfmt_inv[q], j);
        /* Exact only when 5^q divides the scaled value (2^q does, as e2 >= q); 5^22 > 2^55. */
        if (q <= 21) {
            if (mv % 5 == 0) {
                vr_exact = divisible_by_pow5(mv, q);
            } else if (accept_bounds) {
                vm_exact = divisible_by_pow5(mv - 1 - mm_shift, q);
            } else {
                vp -= (uint64_t)divisible_by_pow5(mv + 2, q);
            }
        }
    } else {
        /* vr = floor(mv * 5^-e2 / 10^q). */
        int32_t q = log10_pow5(-e2) - (-e2 > 1);
        int32_t i = -e2 - q;
        int32_t k = pow5_bits(i) - NUMFMT_BITS;
        int32_t j = q - k;
        e10 = q + e2;
        vr = mul_shift(mv, numfmt_pow[i], j);
        vp = mul_shift(mv + 2, numfmt_pow[i], j);
        vm = mul_shift(mv - 1 - mm_shift, numfmt_pow[i], j);
        /* Exact only when 2^q divides the end (5^q divides 5^-e2 as -e2 >= q). mv has two
         * trailing zero bits, mv + 2 one, mv - 2 one and mv - 1 none. */
        if (q <= 1) {
            vr_exact = 1;
            if (accept_bounds) {
                vm_exact = q == 0 || mm_shift == 1;
            } else {
                vp -= 1;
            }
        } else if (q < 63) {
            vr_exact = divisible_by_pow2(mv, q);
        }
    }
    if (vm_exact || vr_exact) {
        /* Rare (under 1 %): an end or the centre is exact, so the dropped digits matter. */
        while (vp / 10 > vm / 10) {
            vm_exact &= vm % 10 == 0;
            vr_exact &= last == 0;
            last = (uint8_t)(vr % 10);
            vr /= 10;
            vp /= 10;
            vm /= 10;
            removed++;
        }
        if (vm_exact) {
            while (vm % 10 == 0) {
                vr_exact &= last == 0;
                last = (uint8_t)(vr % 10);
                vr /= 10;
                vp /= 10;
                vm /= 10;
                removed++;
            }
        }
        if (vr_exact && last == 5 && vr % 2 == 0) {
            last = 4; /* an exact tie ...5000: to even */
        }
        d.digits = vr + ((vr == vm && (!accept_bounds || !vm_exact)) || last >= 5);
    } else {
        /* The common case: no end is exact, so only the leading dropped digit decides the
         * rounding. Dropping k digits at once while vp / 10^k > vm / 10^k drops exactly the
         * digits the one-at-a-time loop would (floor(a / 10^k) > floor(b / 10^k) implies the
         * same for every smaller k), and the leading dropped digit is >= 5 exactly when the
         * dropped part is >= 5 * 10^(k-1). Short texts (the times of a run: 0.001, 12.345)
         * drop ten or more digits; here that costs three or four rounds, not ten. */
        int round_up = 0;
        while (vp / 100000000u > vm / 100000000u) {
            round_up = vr % 100000000u >= 50000000u;
            vr /= 100000000u;
            vp /= 100000000u;
            vm /= 100000000u;
            removed += 8;
        }
        if (vp / 10000u > vm / 10000u) {
            round_up = vr % 10000u >= 5000u;
            vr /= 10000u;
            vp /= 10000u;
            vm /= 10000u;
            removed += 4;
        }
        if (vp / 100u > vm / 100u) {
            round_up = vr % 100u >= 50u;
            vr /= 100u;
            vp /= 100u;
            vm /= 100u;
            removed += 2;
        }
        if (vp / 10u > vm / 10u) {
            round_up = vr % 10u >= 5u;
            vr /= 10u;
            removed++;
        }
        d.digits = vr + (vr == vm || round_up);
    }
    d.exp = e10 + removed;
    return d;
}

static const uint64_t pow10_table[18] = {1u,
                                         10u,
                                         100u,
                                         1000u,
                                         10000u,
                                         100000u,
                                         1000000u,
                                         10000000u,
                                         100000000u,
                                         1000000000u,
                                         10000000000u,
                                         100000000000u,
                                         1000000000000u,
                                         10000000000000u,
                                         100000000000000u,
                                         1000000000000000u,
                                         10000000000000000u,
                                         100000000000000000u};

/* The number of decimal digits of 0 < v < 10^17 (the shortest text has at most 17): the bit
 * length times log10(2) (1233 / 4096 is just above it) is the digit count or one more. */
static int decimal_length(uint64_t v)
{
    int t = ((64 - __builtin_clzll(v)) * 1233) >> 12;
    return t + 1 - (v < pow10_table[t]);
}

static const char two_digits[201] = "00010203040506070809101112131415161718192021222324252627282930"
                                    "31323334353637383940414243444546474849505152535455565758596061"
                                    "62636465666768697071727374757677787980818283848586878889909192"
                                    "93949596979899";

/* The four digits of w < 10000 into p[0..4). */
static void put4(char *p, uint32_t w)
{
    memcpy(p, two_digits + 2 * (w / 100u), 2);
    memcpy(p + 2, two_digits + 2 * (w % 100u), 2);
}

/* The n digits of v into p[0..n): eight at a time (a 64-bit division, the rest in 32 bits),
 * then two at a time. */
static void put_digits(char *p, uint64_t v, int n)
{
    while (n > 8) {
        uint32_t lo = (uint32_t)(v % 100000000u);
        v /= 100000000u;
        n -= 8;
        put4(p + n, lo / 10000u);
        put4(p + n + 4, lo % 10000u);
    }
    {
        uint32_t w = (uint32_t)v;
        while (n >= 2) {
            uint32_t r = w % 100u;
            w /= 100u;
            n -= 2;
            memcpy(p + n, two_digits + 2 * r, 2);
        }
        if (n == 1) {
            p[0] = (char)('0' + w);
        }
    }
}

static size_t put_exponent(char *p, int32_t x)
{
    size_t len = 0;
    p[len++] = 'e';
    p[len++] = x < 0 ? '-' : '+';
    x = x < 0 ? -x : x;
    if (x >= 100) {
        p[len++] = (char)('0' + x / 100);
        x %= 100;
    }
    memcpy(p + len, two_digits + 2 * x, 2);
    return len + 2;
}

/* The text is laid out with copies of fixed size (a few moves, not a call or a rep movs):
 * they may write past the text, never past buf[CLI_NUM_MAX - 1], and the bytes past the
 * text's NUL mean nothing (numfmt.h). The longest text is 24 bytes. */
size_t cli_num_format(char *buf, double v)
{
    uint64_t bits, mant;
    uint32_t exp;
    size_t len = 0;
    decimal d;
    char dig[40] = {0}; /* the n digits, then zeros that fixed-size copies may read */
    int n;
    int32_t x;
    memcpy(&bits, &v, sizeof bits);
    mant = bits & ((UINT64_C(1) << MANTISSA_BITS) - 1);
    exp = (uint32_t)(bits >> MANTISSA_BITS) & 0x7ffu;
    if (exp == 0x7ffu && mant != 0) {
        memcpy(buf, "nan", 4);
        return 3;
    }
    if (bits >> 63) {
        buf[len++] = '-';
    }
    if (exp == 0x7ffu) {
        memcpy(buf + len, "inf", 4);
        return len + 3;
    }
    if (exp == 0 && mant == 0) {
        memcpy(buf + len, "0", 2);
        return len + 1;
    }
    d = shortest(mant, exp);
    n = decimal_length(d.digits);
    put_digits(dig, d.digits, n);
    x = d.exp + n - 1; /* the exponent of the leading digit */
    if (x >= 16 || x < -4) {
        /* d.ddd (at most 1 + 1 + 16) then e-XXX: at most 24 bytes with the sign */
        buf[len] = dig[0];
        buf[len + 1] = '.';
        memcpy(buf + len + 2, dig + 1, 16);
        len += n > 1 ? (size_t)n + 1 : 1;
        len += put_exponent(buf + len, x);
    } else if (x < 0) {
        /* 0.000ddd: at most 1 + 5 + 17 bytes */
        memcpy(buf + len, "0.0000", 6);
        len += (size_t)(1 - x);
        memcpy(buf + len, dig, 24);
        len += (size_t)n;
    } else if (x + 1 >= n) {
        /* an integer of x + 1 <= 16 digits */
        memcpy(buf + len, dig, 16);
        memset(buf + len + n, '0', (size_t)(x + 1 - n));
        len += (size_t)x + 1;
    } else {
        /* ddd.ddd: x + 1 <= 16 digits, the point, n - x - 1 <= 16 digits */
        memcpy(buf + len, dig, 16);
        buf[len + (size_t)x + 1] = '.';
        if (x <= 13) {
            memcpy(buf + len + (size_t)x + 2, dig + x + 1, 16);
        } else {
            memcpy(buf + len + (size_t)x + 2, dig + x + 1, 2); /* n <= 17: 2 digits at most */
        }
        len += (size_t)n + 1;
    }
    buf[len] = 0;
    return len;
}
