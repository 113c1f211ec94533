/* What the benchmarks share (benchlib.h). */
#include "benchlib.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double bench_cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double bench_median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, by_value);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

char *bench_chain_xml(int n, int with_loop, int reversed)
{
    size_t cap = 8192 + (size_t)n * 400, len = 0;
    char *s = malloc(cap);
    if (!s) {
        return NULL;
    }
    len += (size_t)snprintf(s + len, cap - len,
                            "<diagram schema=\"1\" name=\"chain\">\n"
                            "  <parameters><param name=\"wn\" value=\"%g\"/>"
                            "<param name=\"zeta\" value=\"%g\"/></parameters>\n"
                            "  <block name=\"input\" type=\"Step\"/>\n",
                            BENCH_WN, BENCH_ZETA);
    for (int i = 0; i < n; i++) {
        int me = reversed ? n - 1 - i : i, prev = reversed ? n - i : i - 1;
        len += (size_t)snprintf(s + len, cap - len,
                                "  <block name=\"s%d\" type=\"TransferFcn\"><param name=\"num\" "
                                "value=\"wn^2\"/><param name=\"den\" value=\"[1 2*zeta*wn "
                                "wn^2]\"/></block>\n"
                                "  <connect from=\"%s%d.y\" to=\"s%d.u\"/>\n",
                                me, i ? "s" : "input", i ? prev : 0, me);
    }
    /* The first connection reads "input0.y": fix it to "input.y". */
    {
        char *p = strstr(s, "input0.y");
        if (p) {
            memmove(p + 5, p + 6, strlen(p + 6) + 1);
        }
    }
    if (with_loop) {
        /* Route the step through the loop: input.y -> sum.u1, sum.y -> s0.u and half.u. */
        char *p = strstr(s, "<connect from=\"input.y\" to=\"s0.u\"/>");
        const char *loop = "<block name=\"sum\" type=\"Sum\"><param name=\"signs\" value=\"+-\"/>"
                           "</block><block name=\"half\" type=\"Gain\"><param name=\"K\" "
                           "value=\"0.5\"/></block><connect from=\"input.y\" to=\"sum.u1\"/>"
                           "<connect from=\"half.y\" to=\"sum.u2\"/>"
                           "<connect from=\"sum.y\" to=\"s0.u half.u\"/>";
        if (p) {
            size_t old = strlen("<connect from=\"input.y\" to=\"s0.u\"/>"), add = strlen(loop);
            memmove(p + add, p + old, strlen(p + old) + 1);
            memcpy(p, loop, add);
        }
    }
    snprintf(s + strlen(s), cap - strlen(s), "  <log signal=\"s%d.y\" name=\"y\"/>\n</diagram>\n",
             reversed ? 0 : n - 1);
    return s;
}

void bench_chain_rhs(int n, const double *x, double *dx)
{
    const double a0 = BENCH_WN * BENCH_WN, a1 = 2 * BENCH_ZETA * BENCH_WN;
    double u = 1.0;
    for (int i = 0; i < n; i++) {
        const double z1 = x[2 * i], z2 = x[2 * i + 1];
        dx[2 * i] = z2;
        dx[2 * i + 1] = -a0 * z1 - a1 * z2 + u;
        u = a0 * z1;
    }
}
