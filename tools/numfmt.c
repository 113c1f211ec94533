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
        int round_up = 0;
        if (vp / 100 > vm / 100) {
            round_up = vr % 100 >= 50;
            vr /= 100;
            vp /= 100;
            vm /= 100;
            removed += 2;
        }
        while (vp / 10 > vm / 10) {
            round_up = vr % 10 >= 5;
            vr /= 10;
            vp /= 10;
            vm /= 10;
            removed++;
        }
        d.digits = vr + (vr == vm || round_up);
    }
    d.exp = e10 + removed;
    return d;
}

static int decimal_length(uint64_t v)
{
    int n = 1;
    while (v >= 10) {
        v /= 10;
        n++;
    }
    return n;
}

static const char two_digits[201] = "00010203040506070809101112131415161718192021222324252627282930"
                                    "31323334353637383940414243444546474849505152535455565758596061"
                                    "62636465666768697071727374757677787980818283848586878889909192"
                                    "93949596979899";

/* The n digits of v into p[0..n). */
static void put_digits(char *p, uint64_t v, int n)
{
    while (n >= 2) {
        uint64_t r = v % 100;
        v /= 100;
        n -= 2;
        memcpy(p + n, two_digits + 2 * r, 2);
    }
    if (n == 1) {
        p[0] = (char)('0' + v);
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

size_t cli_num_format(char *buf, double v)
{
    uint64_t bits, mant;
    uint32_t exp;
    size_t len = 0;
    decimal d;
    char dig[20];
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
        buf[len++] = dig[0];
        if (n > 1) {
            buf[len++] = '.';
            memcpy(buf + len, dig + 1, (size_t)n - 1);
            len += (size_t)n - 1;
        }
        len += put_exponent(buf + len, x);
    } else if (x < 0) {
        memcpy(buf + len, "0.0000", (size_t)(1 - x));
        len += (size_t)(1 - x);
        memcpy(buf + len, dig, (size_t)n);
        len += (size_t)n;
    } else if (x + 1 >= n) {
        memcpy(buf + len, dig, (size_t)n);
        len += (size_t)n;
        memset(buf + len, '0', (size_t)(x + 1 - n));
        len += (size_t)(x + 1 - n);
    } else {
        memcpy(buf + len, dig, (size_t)x + 1);
        len += (size_t)x + 1;
        buf[len++] = '.';
        memcpy(buf + len, dig + x + 1, (size_t)(n - x - 1));
        len += (size_t)(n - x - 1);
    }
    buf[len] = 0;
    return len;
}
