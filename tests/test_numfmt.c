/*
 * The CSV writer's number printer (tools/numfmt.c): every text reads back (strtod) as the same
 * double, has the fewest significant digits that do, and of those is the nearest to the double.
 * The reference for "fewest" and "nearest" is glibc's correctly rounded printf("%.*e") and
 * strtod, used another way: for n digits, the nearest n-digit decimal is printf's, and a shorter
 * text exists exactly when one of the (n-1)-digit decimals next to the double reads back as it.
 */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testlib.h"
#include "tools/numfmt.h"

/* CHECK with a message: records the check and returns cond. */
static int expect(int ok, int line, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static int expect(int ok, int line, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    lb_test_checks++;
    if (ok) {
        return 1;
    }
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    lb_test_fail(__FILE__, line, "%s", msg);
    return 0;
}
#define EXPECT(cond, ...) expect((cond), __LINE__, __VA_ARGS__)

/* The significant digits (no leading or trailing zeros) and the leading digit's exponent of a
 * decimal text such as "-0.00123", "1.5e+20" or "120". */
static void digits_of(const char *s, char *dig, int *x)
{
    char all[64];
    int n = 0, before = -1, lead = 0, e = 0;
    const char *p = s + (*s == '-');
    for (; *p && *p != 'e' && n < 63; p++) {
        if (*p == '.') {
            before = n;
        } else {
            all[n++] = *p;
        }
    }
    if (before < 0) {
        before = n;
    }
    if (*p == 'e') {
        e = atoi(p + 1);
    }
    while (lead < n - 1 && all[lead] == '0') {
        lead++;
    }
    while (n > lead + 1 && all[n - 1] == '0') {
        n--;
    }
    memcpy(dig, all + lead, (size_t)(n - lead));
    dig[n - lead] = 0;
    *x = before - 1 - lead + e;
}

static int reads_back(const char *s, double v)
{
    double r = strtod(s, NULL);
    return memcmp(&r, &v, sizeof r) == 0;
}

static long n_checked, n_17;

/* The shortest text of the n-digit decimals next to v: the nearest (printf's), and the two
 * decimals one unit in the last place away. */
static int shorter_exists(double v, int n)
{
    char t[64], dig[40];
    int x;
    if (n <= 1) {
        return 0;
    }
    snprintf(t, sizeof t, "%.*e", n - 2, v);
    if (reads_back(t, v)) {
        return 1;
    }
    digits_of(t, dig, &x);
    for (int s = -1; s <= 1; s += 2) {
        /* t's significand plus or minus one in its last place, as a number */
        double m = strtod(t, NULL);
        double unit = pow(10.0, x - (n - 2));
        char u[64];
        snprintf(u, sizeof u, "%.*e", n - 2, m + s * unit);
        if (reads_back(u, v)) {
            return 1;
        }
    }
    return 0;
}

static void check_one(double v)
{
    char s[CLI_NUM_MAX + 8], dig[40], want[64], wdig[40];
    size_t len;
    int x, wx, n;
    memset(s, 'Z', sizeof s);
    len = cli_num_format(s, v);
    n_checked++;
    if (!EXPECT(len == strlen(s) && len < CLI_NUM_MAX, "%a: length %zu of '%s'", v, len, s)) {
        return;
    }
    if (isnan(v)) {
        EXPECT(strcmp(s, "nan") == 0, "NaN printed as '%s'", s);
        return;
    }
    if (!EXPECT(reads_back(s, v), "%a (%.17g) printed as '%s', which reads back as %.17g", v, v, s,
                strtod(s, NULL))) {
        return;
    }
    if (!isfinite(v) || v == 0) {
        return;
    }
    digits_of(s, dig, &x);
    n = (int)strlen(dig);
    n_17 += n == 17;
    EXPECT(!shorter_exists(v, n), "%a printed as '%s' (%d digits): a shorter text reads back", v, s,
           n);
    /* The nearest n-digit decimal, when it reads back, is the one printed. */
    snprintf(want, sizeof want, "%.*e", n - 1, v);
    if (reads_back(want, v)) {
        digits_of(want, wdig, &wx);
        EXPECT(strcmp(wdig, dig) == 0 && wx == x, "%a printed as '%s', the nearest is '%s'", v, s,
               want);
    }
    /* The layout: plain for -4 <= x < 16, d.ddde+XX otherwise, as Python's repr. */
    EXPECT((strchr(s, 'e') == NULL) == (x >= -4 && x < 16), "%a printed as '%s': layout", v, s);
}

static uint64_t rng_state = 0x0123456789abcdefULL;
static uint64_t next64(void)
{
    /* xorshift64*: any well-spread source of bit patterns will do */
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 2685821657736338717ULL;
}

static double from_bits(uint64_t b)
{
    double v;
    memcpy(&v, &b, sizeof v);
    return v;
}

/* Texts fixed by the format, compared with Python 3's repr() of the same doubles (Python's
 * float repr is the shortest round-trip text, David Gay's algorithm). */
static void check_texts(void)
{
    static const struct {
        double v;
        const char *text;
    } cases[] = {
        {0.0, "0"},
        {-0.0, "-0"},
        {1.0, "1"},
        {-2.5, "-2.5"},
        {0.1, "0.1"},
        {0.3, "0.3"},
        {0.1 + 0.2, "0.30000000000000004"},
        {1.0 / 3.0, "0.3333333333333333"},
        {2.0 / 3.0, "0.6666666666666666"},
        {0.03, "0.03"},
        {100.0, "100"},
        {1e15, "1000000000000000"},
        {9007199254740992.0, "9007199254740992"},
        {9007199254740993.0, "9007199254740992"},
        {1e16, "1e+16"},
        {123456789012345678.0, "1.2345678901234568e+17"},
        {1e22, "1e+22"},
        {1e23, "1e+23"},
        {1e308, "1e+308"},
        {DBL_MAX, "1.7976931348623157e+308"},
        {DBL_MIN, "2.2250738585072014e-308"},
        {0x0.fffffffffffffp-1022, "2.225073858507201e-308"},
        {5e-324, "5e-324"},
        {-5e-324, "-5e-324"},
        {1e-323, "1e-323"},
        {0.0001, "0.0001"},
        {0.00001, "1e-05"},
        {1.5e-5, "1.5e-05"},
        {123.456, "123.456"},
        {5e-310, "5e-310"},
        {2.0e-7, "2e-07"},
        {4.35, "4.35"},
        {299792458.0, "299792458"},
        {6.02214076e23, "6.02214076e+23"},
        {3.141592653589793, "3.141592653589793"},
        {2.718281828459045, "2.718281828459045"},
        {-1.7976931348623157e308, "-1.7976931348623157e+308"},
        {0.029999999999999999, "0.03"},
        {0x1p-1074 * 3, "1.5e-323"},
        {0x1.0p+1023, "8.98846567431158e+307"},
        {0x1.0p-1022, "2.2250738585072014e-308"},
        {1.0 / 0.0, "inf"},
        {-1.0 / 0.0, "-inf"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char s[CLI_NUM_MAX];
        cli_num_format(s, cases[i].v);
        EXPECT(strcmp(s, cases[i].text) == 0, "%a printed as '%s', Python's repr is '%s'",
               cases[i].v, s, cases[i].text);
    }
    {
        char s[CLI_NUM_MAX];
        cli_num_format(s, nan(""));
        EXPECT(strcmp(s, "nan") == 0, "NaN printed as '%s'", s);
    }
}

int main(void)
{
    check_texts();
    /* Every power of two and its neighbours: the interval is asymmetric there. */
    for (int e = -1074; e <= 1023; e++) {
        double p = ldexp(1.0, e);
        check_one(p);
        check_one(nextafter(p, 0));
        check_one(nextafter(p, INFINITY));
        check_one(-p);
    }
    /* Powers of ten and their neighbours, short decimals (exact ends and ties), integers. */
    for (int e = -323; e <= 308; e++) {
        char t[32];
        double p;
        snprintf(t, sizeof t, "1e%d", e);
        p = strtod(t, NULL);
        check_one(p);
        check_one(nextafter(p, 0));
        check_one(nextafter(p, INFINITY));
    }
    for (int i = 0; i < 200000; i++) {
        /* d digits times a power of ten: short decimals at every scale, exact ties among them */
        static const uint64_t ten[] = {1ULL,
                                       10ULL,
                                       100ULL,
                                       1000ULL,
                                       10000ULL,
                                       100000ULL,
                                       1000000ULL,
                                       10000000ULL,
                                       100000000ULL,
                                       1000000000ULL,
                                       10000000000ULL,
                                       100000000000ULL,
                                       1000000000000ULL,
                                       10000000000000ULL,
                                       100000000000000ULL,
                                       1000000000000000ULL,
                                       10000000000000000ULL,
                                       100000000000000000ULL};
        char t[48];
        int d = 1 + i % 17;
        snprintf(t, sizeof t, "%llue%d", (unsigned long long)(next64() % ten[d]),
                 (int)(next64() % 640) - 330);
        check_one(strtod(t, NULL));
        snprintf(t, sizeof t, "%llue%d", (unsigned long long)(next64() % ten[d]),
                 (int)(next64() % 60) - 30);
        check_one(strtod(t, NULL));
        check_one((double)(int64_t)(next64() >> (i % 64)));
    }
    /* Uniformly random bit patterns: every exponent, subnormals, both signs. */
    for (int i = 0; i < 400000; i++) {
        check_one(from_bits(next64()));
    }
    /* Subnormals in particular. */
    for (int i = 0; i < 50000; i++) {
        check_one(from_bits(next64() >> 12));
    }
    check_one(from_bits(0x7ff8000000000000ULL));
    check_one(from_bits(0xfff8000000000001ULL));
    printf("%ld doubles checked, %ld of them need 17 digits\n", n_checked, n_17);
    EXPECT(n_17 > 1000, "only %ld doubles needing 17 digits were tried", n_17);
    return lb_test_report("numfmt");
}
