/*
 * Benchmark: what CSV output costs. The 50-section chain of bench_chain (wn^2 / (s^2 + 2 zeta wn
 * s + wn^2), wn = 10, zeta = 0.2, unit step, 0..100 s, rk4 at h = 1e-3, 100 000 steps, the last
 * section logged) is run through the CLI's own CSV writer (tools/csv.c, tools/numfmt.c) into a
 * regular file:
 *
 *   two rows       output_step 100: the rows at 0 and 100 s
 *   row per step   output_step 1e-3: 100 001 rows
 *
 * against the hand-written RK4 loop over the same equations, without output and with a
 * fprintf("%.17g,%.17g\n") per step on a default stdio buffer. Issue 10's target: the row per
 * step run costs at most 1.6 x the two-row run. Each variant runs `repetitions` times,
 * interleaved, and the median is shown. Then the number printers are timed alone on the run's
 * own values (docs/numbers.md). Run: build/bench/bench_output [repetitions (5)] [two|step|drop]
 * (with a last argument, that variant alone, once per repetition, for a profiler).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "benchlib.h"
#include "limber/limber.h"
#include "tools/cli.h"
#include "tools/numfmt.h"

#define N_SECTIONS 50
#define WN BENCH_WN
#define ZETA BENCH_ZETA
#define T_END 100.0
#define H 1e-3
#define MAX_REPS 15

/* ---- the diagram: bench_chain's loop-free chain ------------------------------------------ */

/* ---- the engine through the CLI's writer -------------------------------------------------- */

/* One run into path with the CLI's CSV sink; the time, or a negative number on failure; the
 * thread's CPU time of it in *cpu. */
static double engine_csv(lb_system *sys, double output_step, const char *path, double *cpu)
{
    lb_sim_options o;
    lb_diag d;
    cli_csv csv;
    lb_sink sink;
    FILE *f = fopen(path, "w");
    double t0;
    int bad;
    if (!f) {
        perror(path);
        return -1;
    }
    lb_sim_options_init(&o);
    o.solver = "rk4";
    o.stop_time = T_END;
    o.step = H;
    o.output_step = output_step;
    lb_diag_clear(&d);
    *cpu = bench_cpu_now();
    t0 = bench_now();
    cli_csv_sink(&csv, f, &sink);
    bad = lb_system_simulate(sys, &o, &sink, NULL, &d) != LB_OK;
    bad = cli_csv_flush(&csv) != 0 || bad;
    bad = fclose(f) != 0 || bad;
    t0 = bench_now() - t0;
    *cpu = bench_cpu_now() - *cpu;
    cli_csv_free(&csv);
    if (bad) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "engine run failed: %s\n", buf);
        return -1;
    }
    return t0;
}

static int drop_row(void *user, double t, const double *v, int n)
{
    (void)user;
    (void)t;
    (void)v;
    (void)n;
    return 0;
}

/* The row-per-step run into a sink that drops every row: the engine's own cost of the rows. */
static double engine_drop(lb_system *sys)
{
    lb_sim_options o;
    lb_diag d;
    lb_sink sink = {NULL, NULL, drop_row, NULL};
    double t0;
    lb_sim_options_init(&o);
    o.solver = "rk4";
    o.stop_time = T_END;
    o.step = H;
    o.output_step = H;
    lb_diag_clear(&d);
    t0 = bench_now();
    if (lb_system_simulate(sys, &o, &sink, NULL, &d) != LB_OK) {
        return -1;
    }
    return bench_now() - t0;
}

/* ---- hand-written reference ---------------------------------------------------------------- */

/* RK4 over the chain; with out, a row "t,y" per step (and at t = 0) by fprintf %.17g. */
static double hand_rk4(int n, FILE *out, double *y_end)
{
    int m = 2 * n;
    double *x = calloc((size_t)m, sizeof *x), *k = calloc((size_t)(5 * m), sizeof *k);
    double *k1 = k, *k2 = k + m, *k3 = k + 2 * m, *k4 = k + 3 * m, *tmp = k + 4 * m;
    long steps = (long)llround(T_END / H);
    double t0 = bench_now();
    if (out) {
        fprintf(out, "time,y\n%.17g,%.17g\n", 0.0, 0.0);
    }
    for (long s = 0; s < steps; s++) {
        bench_chain_rhs(n, x, k1);
        for (int i = 0; i < m; i++) {
            tmp[i] = x[i] + 0.5 * H * k1[i];
        }
        bench_chain_rhs(n, tmp, k2);
        for (int i = 0; i < m; i++) {
            tmp[i] = x[i] + 0.5 * H * k2[i];
        }
        bench_chain_rhs(n, tmp, k3);
        for (int i = 0; i < m; i++) {
            tmp[i] = x[i] + H * k3[i];
        }
        bench_chain_rhs(n, tmp, k4);
        for (int i = 0; i < m; i++) {
            x[i] += H / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        }
        if (out) {
            fprintf(out, "%.17g,%.17g\n", (double)(s + 1) * H, WN * WN * x[m - 2]);
        }
    }
    if (out) {
        fflush(out);
    }
    t0 = bench_now() - t0;
    *y_end = WN * WN * x[m - 2];
    free(x);
    free(k);
    return t0;
}

/* ---- checks of the CSV ------------------------------------------------------------------- */

/* The number of rows of a CSV and the y of its last row. */
static long csv_rows(const char *path, double *last_y)
{
    FILE *f = fopen(path, "r");
    char line[256];
    long n = -1;
    if (!f) {
        return -1;
    }
    while (fgets(line, sizeof line, f)) {
        char *comma = strchr(line, ',');
        if (n >= 0 && comma) {
            *last_y = strtod(comma + 1, NULL);
        }
        n++;
    }
    fclose(f);
    return n;
}

/* ---- the number printers alone --------------------------------------------------------------- */

/* The %.15g, %.16g, %.17g ladder: the first that reads back. Shortest except in rare cases near
 * a power of two, where a 16-digit text exists that is not the nearest. */
static int ladder(char *buf, double v)
{
    int len = 0;
    for (int p = 15; p <= 17; p++) {
        len = snprintf(buf, 32, "%.*g", p, v);
        if (p == 17 || strtod(buf, NULL) == v) {
            break;
        }
    }
    return len;
}

static void time_printers(const double *v, int n)
{
    char buf[64];
    size_t sink = 0;
    double t;
    printf("\nnumber printers on the %d values of the row-per-step run (y and t), ns per number:\n",
           n);
    t = bench_now();
    for (int i = 0; i < n; i++) {
        sink += (size_t)snprintf(buf, sizeof buf, "%.17g", v[i]);
    }
    printf("  snprintf %%.17g (round-trips, not shortest)  %7.1f   %5.2f bytes\n",
           1e9 * (bench_now() - t) / n, (double)sink / n);
    sink = 0;
    t = bench_now();
    for (int i = 0; i < n; i++) {
        sink += (size_t)ladder(buf, v[i]);
    }
    printf("  %%.15g/%%.16g/%%.17g + strtod check          %7.1f   %5.2f bytes\n",
           1e9 * (bench_now() - t) / n, (double)sink / n);
    sink = 0;
    t = bench_now();
    for (int i = 0; i < n; i++) {
        sink += cli_num_format(buf, v[i]);
    }
    printf("  cli_num_format (shortest, Ryu)             %7.1f   %5.2f bytes\n",
           1e9 * (bench_now() - t) / n, (double)sink / n);
}

/* ---- main -------------------------------------------------------------------------------- */

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 5;
    const char *only = argc > 2 ? argv[2] : NULL;
    char *xml = bench_chain_xml(N_SECTIONS, 0, 0);
    const char *dir = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
    char two_path[512], step_path[530], hand_path[530];
    double t_two[MAX_REPS], t_step[MAX_REPS], t_hand[MAX_REPS], t_hand_out[MAX_REPS];
    double t_drop[MAX_REPS], c_two[MAX_REPS], c_step[MAX_REPS];
    double y_two = 0, y_step = 0, y_hand = 0, y_hand_out = 0;
    long rows_two, rows_step;
    lb_context *ctx = lb_context_create(NULL);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_diag d;
    int fd;
    if (reps < 1 || reps > MAX_REPS) {
        fprintf(stderr, "repetitions: 1 to %d\n", MAX_REPS);
        return 2;
    }
    snprintf(two_path, sizeof two_path, "%s/bench_output_XXXXXX", dir);
    fd = mkstemp(two_path);
    if (fd < 0) {
        perror(two_path);
        return 1;
    }
    close(fd);
    snprintf(step_path, sizeof step_path, "%s.step.csv", two_path);
    snprintf(hand_path, sizeof hand_path, "%s.hand.csv", two_path);
    lb_diag_clear(&d);
    if (!xml || !ctx ||
        lb_model_load_string(ctx, xml, strlen(xml), LB_FORMAT_XML, "chain.xml", &m, &d) != LB_OK ||
        lb_system_compile(ctx, m, &sys, &d) != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "%s\n", buf);
        return 1;
    }
    if (only) {
        /* One variant alone, for callgrind or perf: no hand-written runs, no checks. */
        for (int r = 0; r < reps; r++) {
            double cpu = 0;
            double t = strcmp(only, "two") == 0    ? engine_csv(sys, T_END, two_path, &cpu)
                       : strcmp(only, "step") == 0 ? engine_csv(sys, H, step_path, &cpu)
                       : strcmp(only, "drop") == 0 ? engine_drop(sys)
                                                   : -2;
            if (t == -2) {
                fprintf(stderr, "bench_output: the variant is two, step or drop\n");
                return 2;
            }
            printf("%s %.4f s\n", only, t);
        }
        remove(two_path);
        remove(step_path);
        remove(hand_path);
        return 0;
    }
    for (int r = 0; r < reps; r++) {
        FILE *hf = fopen(hand_path, "w");
        if (!hf) {
            perror(hand_path);
            return 1;
        }
        t_two[r] = engine_csv(sys, T_END, two_path, &c_two[r]);
        t_step[r] = engine_csv(sys, H, step_path, &c_step[r]);
        t_drop[r] = engine_drop(sys);
        t_hand[r] = hand_rk4(N_SECTIONS, NULL, &y_hand);
        t_hand_out[r] = hand_rk4(N_SECTIONS, hf, &y_hand_out);
        fclose(hf);
        if (t_two[r] < 0 || t_step[r] < 0 || t_drop[r] < 0) {
            return 1;
        }
    }
    rows_two = csv_rows(two_path, &y_two);
    rows_step = csv_rows(step_path, &y_step);
    {
        double two = bench_median(t_two, reps), step = bench_median(t_step, reps);
        double hand = bench_median(t_hand, reps), hand_out = bench_median(t_hand_out, reps);
        double drop = bench_median(t_drop, reps);
        printf("chain of %d TransferFcn sections, rk4 h = %g, 0..%g s, CSV through the CLI's "
               "writer, median of %d\n",
               N_SECTIONS, H, T_END, reps);
        printf("%-34s %10s %8s %12s\n", "run", "time [s]", "rows", "x hand C");
        printf("%-34s %10.4f %8s %12.2f\n", "hand C, no output", hand, "-", 1.0);
        printf("%-34s %10.4f %8ld %12.2f\n", "hand C, fprintf %.17g per step", hand_out,
               (long)llround(T_END / H) + 1, hand_out / hand);
        printf("%-34s %10.4f %8ld %12.2f\n", "engine, two rows", two, rows_two, two / hand);
        printf("%-34s %10.4f %8ld %12.2f\n", "engine, row per step, rows dropped", drop,
               (long)llround(T_END / H) + 1, drop / hand);
        printf("%-34s %10.4f %8ld %12.2f\n", "engine, one row per step", step, rows_step,
               step / hand);
        printf("one row per step / two rows: %.2f (issue 10: at most 1.6)\n", step / two);
        /* The same from the thread's CPU time, which a loaded machine disturbs less. */
        printf("the same by CPU time: %.2f\n",
               bench_median(c_step, reps) / bench_median(c_two, reps));
        printf("y(100): two rows %.17g, row per step %.17g, hand %.17g\n", y_two, y_step, y_hand);
        if (rows_two != 2 || rows_step != (long)llround(T_END / H) + 1 || y_two != y_step ||
            fabs(y_step - y_hand) > 1e-9 * fmax(1.0, fabs(y_hand))) {
            fprintf(stderr, "the CSVs do not hold the run: %ld and %ld rows\n", rows_two,
                    rows_step);
            return 1;
        }
    }
    {
        /* The printers alone, on the values the row-per-step CSV holds. */
        int n = 2 * ((int)llround(T_END / H) + 1), k = 0;
        double *v = malloc((size_t)n * sizeof *v);
        FILE *f = fopen(step_path, "r");
        char line[256];
        if (!v || !f) {
            return 1;
        }
        if (!fgets(line, sizeof line, f)) {
            return 1;
        }
        while (k + 1 < n && fgets(line, sizeof line, f)) {
            char *end;
            v[k++] = strtod(line, &end);
            v[k++] = strtod(end + 1, NULL);
        }
        fclose(f);
        time_printers(v, k);
        free(v);
    }
    remove(two_path);
    remove(step_path);
    remove(hand_path);
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    free(xml);
    return 0;
}
