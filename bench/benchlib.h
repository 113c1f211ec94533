/*
 * What the benchmarks share: the clock, the median of repeated runs, and bench_chain's model —
 * the chain of second-order TransferFcn sections as a diagram, and the same chain's right-hand
 * side written by hand (the reference every ratio is taken against).
 */
#ifndef LIMBER_BENCH_BENCHLIB_H
#define LIMBER_BENCH_BENCHLIB_H

/* Every section is wn^2 / (s^2 + 2 zeta wn s + wn^2). */
#define BENCH_WN 10.0
#define BENCH_ZETA 0.2

/* Monotonic wall-clock time, seconds. */
double bench_now(void);

/* CPU time of the calling thread, seconds: on a loaded machine it leaves out the time the
 * thread waited for a core, which wall-clock ratios between runs of one process suffer from. */
double bench_cpu_now(void);

/* The median of n values (sorts v). */
double bench_median(double *v, int n);

/* The chain of n sections driven by a unit Step, logging the last section as "y" (malloc'd;
 * NULL when out of memory). with_loop: the step goes through an algebraic loop first,
 * y0 = u - 0.5 y0, so the chain sees 2/3. reversed: section i (in data-flow order) is named
 * s(n-1-i), so the names sort against the data flow. */
char *bench_chain_xml(int n, int with_loop, int reversed);

/* The chain by hand: section i has z1' = z2, z2' = -wn^2 z1 - 2 zeta wn z2 + u_i, y_i = wn^2 z1,
 * u_0 = 1 (t >= 0), u_i = y_{i-1} (the controllable canonical form TransferFcn uses). */
void bench_chain_rhs(int n, const double *x, double *dx);

#endif
