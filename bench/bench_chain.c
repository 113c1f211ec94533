/*
 * Benchmark: a chain of N second-order sections wn^2 / (s^2 + 2 zeta wn s + wn^2) (wn = 10,
 * zeta = 0.2) in series, driven by a unit step, 0..100 s.
 *
 *   rk4 at h = 1e-3   whole engine runs (load + compile + simulate) vs a hand-written RK4 loop
 *                     over the same equations, median of the repetitions, with the block names
 *                     along the data flow and against it
 *   dopri5, bdf       engine vs ARKODE / CVODE called directly with a hand-written rhs,
 *                     rtol 1e-6, atol 1e-9 (best of up to 3)
 *   StateSpace        one StateSpace with a 200 x 200 A, dense and diagonal, rk4 over 0..1 s,
 *                     vs hand loops (dense rows with four partial sums; the diagonal alone)
 *
 * Both sides run in this process, one after the other, so a noisy machine affects both alike.
 * The final outputs of both sides are shown to prove they compute the same model.
 * Run: build/bench/bench_chain [N (50)] [repetitions (5)] [one part: rk4, dopri5, bdf, loop, ss]
 */
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <time.h>

#include "benchlib.h"
#include "limber/limber.h"

#define WN BENCH_WN
#define ZETA BENCH_ZETA
#define T_END 100.0
#define H 1e-3

/* ---- the diagram ------------------------------------------------------------------------ */

typedef struct last_row {
    double y, peak;
} last_row;

static int keep_last(void *user, double t, const double *v, int n)
{
    last_row *l = user;
    (void)t;
    if (n > 0) {
        l->y = v[0];
        l->peak = fmax(l->peak, fabs(v[0]));
    }
    return 0;
}

static double engine_run(lb_system *sys, const char *solver, double *y_end, double *peak)
{
    lb_sim_options o;
    last_row last = {0, 0};
    lb_sink sink = {&last, NULL, keep_last, NULL};
    lb_diag d;
    double t0;
    lb_sim_options_init(&o);
    o.solver = solver;
    o.stop_time = T_END;
    o.step = H;
    o.rtol = 1e-6;
    o.atol = 1e-9;
    o.output_step = 1.0; /* a handful of rows: the benchmark measures integration */
    lb_diag_clear(&d);
    t0 = bench_now();
    if (lb_system_simulate(sys, &o, &sink, NULL, &d) != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "%s\n", buf);
        exit(1);
    }
    *y_end = last.y;
    *peak = last.peak;
    return bench_now() - t0;
}

/* ---- hand-written reference ------------------------------------------------------------ */

static double hand_rk4(int n, double *y_end)
{
    int m = 2 * n;
    double *x = calloc((size_t)m, sizeof *x), *k = calloc((size_t)(5 * m), sizeof *k);
    double *k1 = k, *k2 = k + m, *k3 = k + 2 * m, *k4 = k + 3 * m, *tmp = k + 4 * m;
    long steps = (long)llround(T_END / H);
    double t0 = bench_now();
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
    }
    t0 = bench_now() - t0;
    *y_end = WN * WN * x[m - 2];
    free(x);
    free(k);
    return t0;
}

static int sun_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user)
{
    (void)t;
    bench_chain_rhs(*(int *)user, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    return 0;
}

static double hand_sundials(int n, int bdf, double *y_end)
{
    SUNContext sun;
    N_Vector y;
    void *mem;
    SUNMatrix A = NULL;
    SUNLinearSolver LS = NULL;
    double t = 0, t0;
    int nn = n;
    SUNContext_Create(NULL, &sun);
    y = N_VNew_Serial(2 * n, sun);
    N_VConst(0.0, y);
    t0 = bench_now();
    if (bdf) {
        mem = CVodeCreate(CV_BDF, sun);
        CVodeInit(mem, sun_rhs, 0.0, y);
        CVodeSStolerances(mem, 1e-6, 1e-9);
        CVodeSetUserData(mem, &nn);
        CVodeSetMaxNumSteps(mem, 1000000);
        A = SUNDenseMatrix(2 * n, 2 * n, sun);
        LS = SUNLinSol_Dense(y, A, sun);
        CVodeSetLinearSolver(mem, LS, A);
        for (int k = 1; k <= 100; k++) {
            CVode(mem, (double)k, y, &t, CV_NORMAL);
        }
        CVodeFree(&mem);
    } else {
        mem = ERKStepCreate(sun_rhs, 0.0, y, sun);
        ERKStepSetTableNum(mem, ARKODE_DORMAND_PRINCE_7_4_5);
        ERKStepSStolerances(mem, 1e-6, 1e-9);
        ERKStepSetUserData(mem, &nn);
        ERKStepSetMaxNumSteps(mem, 1000000);
        for (int k = 1; k <= 100; k++) {
            ERKStepEvolve(mem, (double)k, y, &t, ARK_NORMAL);
        }
        ERKStepFree(&mem);
    }
    t0 = bench_now() - t0;
    *y_end = WN * WN * N_VGetArrayPointer(y)[2 * n - 2];
    SUNLinSolFree(LS);
    SUNMatDestroy(A);
    N_VDestroy(y);
    SUNContext_Free(&sun);
    return t0;
}

/* ---- whole runs, medians ------------------------------------------------------------- */

static void fail_diag(const lb_diag *d)
{
    char buf[2048];
    lb_diag_format(d, buf, sizeof buf);
    fprintf(stderr, "%s\n", buf);
    exit(1);
}

static lb_system *compile_xml(lb_context *ctx, const char *xml, const char *file, lb_model **m)
{
    lb_system *sys = NULL;
    lb_diag d;
    lb_diag_clear(&d);
    if (lb_model_load_string(ctx, xml, strlen(xml), LB_FORMAT_XML, file, m, &d) != LB_OK ||
        lb_system_compile(ctx, *m, &sys, &d) != LB_OK) {
        fail_diag(&d);
    }
    return sys;
}

/* Everything the engine does for one run of a diagram: load, compile, simulate, destroy. */
static double whole_run(lb_context *ctx, const char *xml, const char *solver, double *y_end)
{
    double t0 = bench_now(), peak;
    lb_model *m = NULL;
    lb_system *sys = compile_xml(ctx, xml, "chain.xml", &m);
    engine_run(sys, solver, y_end, &peak);
    lb_system_destroy(sys);
    lb_model_destroy(m);
    return bench_now() - t0;
}

/* ---- one large StateSpace ------------------------------------------------------------- */

#define SS_T_END 1.0

/* A stable n x n matrix: -4 I plus small deterministic off-diagonal terms (Gershgorin keeps
 * every eigenvalue left of -2), or, diagonal, -1 - i / n on the diagonal only. */
static void ss_matrix(int n, int diagonal, double *A)
{
    uint64_t h = 0x9e3779b97f4a7c15u;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            double r;
            h ^= h << 13;
            h ^= h >> 7;
            h ^= h << 17;
            r = (double)(h >> 11) / 9007199254740992.0 * 2.0 - 1.0;
            A[i * n + j] =
                diagonal ? (i == j ? -1.0 - (double)i / n : 0.0) : (i == j ? -4.0 : 0.01 * r);
        }
    }
}

/* Step -> StateSpace(A, B = ones, C = ones / n, D = 0), logging y. */
static char *ss_xml(int n, const double *A)
{
    size_t cap = (size_t)n * (size_t)n * 26 + (size_t)n * 60 + 4096, len = 0;
    char *s = malloc(cap);
    if (!s) {
        return NULL;
    }
    len += (size_t)snprintf(s + len, cap - len,
                            "<diagram schema=\"1\" name=\"ss\">\n  <block name=\"input\" "
                            "type=\"Step\"/>\n  <block name=\"plant\" type=\"StateSpace\">"
                            "<param name=\"A\" value=\"[");
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            len += (size_t)snprintf(s + len, cap - len, "%.17g%s", A[i * n + j],
                                    j + 1 < n ? " " : (i + 1 < n ? ";" : ""));
        }
    }
    len += (size_t)snprintf(s + len, cap - len, "]\"/><param name=\"B\" value=\"[");
    for (int i = 0; i < n; i++) {
        len += (size_t)snprintf(s + len, cap - len, "1%s", i + 1 < n ? ";" : "");
    }
    len += (size_t)snprintf(s + len, cap - len, "]\"/><param name=\"C\" value=\"[");
    for (int i = 0; i < n; i++) {
        len += (size_t)snprintf(s + len, cap - len, "%.17g%s", 1.0 / n, i + 1 < n ? " " : "");
    }
    snprintf(s + len, cap - len,
             "]\"/><param name=\"D\" value=\"0\"/></block>\n"
             "  <connect from=\"input.y\" to=\"plant.u\"/>\n"
             "  <log signal=\"plant.y\" name=\"y\"/>\n</diagram>\n");
    return s;
}

/* x' = A x + 1 (t >= 0) by hand: dense rows with four partial sums, or the diagonal alone. */
static void ss_rhs(int n, const double *A, int diagonal, const double *x, double *dx)
{
    for (int i = 0; i < n; i++) {
        const double *a = A + (size_t)i * (size_t)n;
        double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
        int k = 0;
        if (diagonal) {
            dx[i] = a[i] * x[i] + 1.0;
            continue;
        }
        for (; k + 4 <= n; k += 4) {
            s0 += a[k] * x[k];
            s1 += a[k + 1] * x[k + 1];
            s2 += a[k + 2] * x[k + 2];
            s3 += a[k + 3] * x[k + 3];
        }
        s0 = (s0 + s1) + (s2 + s3);
        for (; k < n; k++) {
            s0 += a[k] * x[k];
        }
        dx[i] = s0 + 1.0;
    }
}

static double hand_ss_rk4(int n, const double *A, int diagonal, double *y_end)
{
    double *x = calloc((size_t)n, sizeof *x), *k = calloc((size_t)(5 * n), sizeof *k);
    double *k1 = k, *k2 = k + n, *k3 = k + 2 * n, *k4 = k + 3 * n, *tmp = k + 4 * n, y = 0;
    long steps = (long)llround(SS_T_END / H);
    double t0 = bench_now();
    for (long s = 0; s < steps; s++) {
        ss_rhs(n, A, diagonal, x, k1);
        for (int i = 0; i < n; i++) {
            tmp[i] = x[i] + 0.5 * H * k1[i];
        }
        ss_rhs(n, A, diagonal, tmp, k2);
        for (int i = 0; i < n; i++) {
            tmp[i] = x[i] + 0.5 * H * k2[i];
        }
        ss_rhs(n, A, diagonal, tmp, k3);
        for (int i = 0; i < n; i++) {
            tmp[i] = x[i] + H * k3[i];
        }
        ss_rhs(n, A, diagonal, tmp, k4);
        for (int i = 0; i < n; i++) {
            x[i] += H / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        }
    }
    t0 = bench_now() - t0;
    for (int i = 0; i < n; i++) {
        y += x[i] / n;
    }
    *y_end = y;
    free(x);
    free(k);
    return t0;
}

static double ss_engine_run(lb_system *sys, double *y_end)
{
    lb_sim_options o;
    last_row last = {0, 0};
    lb_sink sink = {&last, NULL, keep_last, NULL};
    lb_diag d;
    double t0;
    lb_sim_options_init(&o);
    o.solver = "rk4";
    o.stop_time = SS_T_END;
    o.step = H;
    o.output_step = SS_T_END;
    lb_diag_clear(&d);
    t0 = bench_now();
    if (lb_system_simulate(sys, &o, &sink, NULL, &d) != LB_OK) {
        fail_diag(&d);
    }
    *y_end = last.y;
    return bench_now() - t0;
}

/* One StateSpace of n states, dense and diagonal A, against the hand loops (median of reps). */
static void bench_state_space(lb_context *ctx, int n, int reps)
{
    double *A = malloc((size_t)n * (size_t)n * sizeof *A);
    printf("\none StateSpace, %d states, rk4 h = %g over 0..%g s (median of %d)\n", n, H, SS_T_END,
           reps);
    printf("%-10s %12s %12s %8s %14s %14s\n", "A", "engine [s]", "hand [s]", "ratio",
           "y(end) engine", "y(end) hand");
    for (int diagonal = 0; A && diagonal < 2; diagonal++) {
        char *xml;
        lb_model *m = NULL;
        lb_system *sys;
        double te[16], th[16], y_e = 0, y_h = 0;
        int nr = reps < 16 ? reps : 16;
        ss_matrix(n, diagonal, A);
        xml = ss_xml(n, A);
        if (!xml) {
            break;
        }
        sys = compile_xml(ctx, xml, "ss.xml", &m);
        for (int r = 0; r < nr; r++) {
            te[r] = ss_engine_run(sys, &y_e);
            th[r] = hand_ss_rk4(n, A, diagonal, &y_h);
        }
        {
            double me = bench_median(te, nr), mh = bench_median(th, nr);
            printf("%-10s %12.4f %12.4f %8.2f %14.10g %14.10g\n", diagonal ? "diagonal" : "dense",
                   me, mh, me / mh, y_e, y_h);
        }
        lb_system_destroy(sys);
        lb_model_destroy(m);
        free(xml);
    }
    free(A);
}

/* ---- main -------------------------------------------------------------------------------- */

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 50;
    int reps = argc > 2 ? atoi(argv[2]) : 5;
    const char *only = argc > 3 ? argv[3] : NULL; /* run one part only (for profiling) */
    char *xml = bench_chain_xml(n, 0, 0), *rxml = bench_chain_xml(n, 0, 1);
    lb_context *ctx = lb_context_create(NULL);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    double t_load, y_e = 0, y_h = 0, peak = 0;
    static const char *const solvers[] = {"dopri5", "bdf"};
    if (!xml || !rxml || !ctx) {
        return 1;
    }
    t_load = bench_now();
    sys = compile_xml(ctx, xml, "chain.xml", &m);
    t_load = bench_now() - t_load;
    printf("chain of %d second-order TransferFcn sections (%d states), 0..%g s\n", n, 2 * n, T_END);
    printf("load + compile: %.3f ms\n", 1e3 * t_load);
    if (!only || strcmp(only, "rk4") == 0) {
        /* Whole runs (load, compile, simulate), paired: forward names, reversed names, hand. */
        double tf[16], tr[16], th[16], y_r = 0;
        int nr = reps < 16 ? reps : 16;
        for (int r = 0; r < nr; r++) {
            tf[r] = whole_run(ctx, xml, "rk4", &y_e);
            tr[r] = whole_run(ctx, rxml, "rk4", &y_r);
            th[r] = hand_rk4(n, &y_h);
        }
        {
            double mf = bench_median(tf, nr), mr = bench_median(tr, nr), mh = bench_median(th, nr);
            printf("rk4, whole runs (load + compile + simulate), median of %d:\n", nr);
            printf("  engine, names along the data flow    %.4f s  %.2f x hand  y(100) = %.17g\n",
                   mf, mf / mh, y_e);
            printf("  engine, names against the data flow  %.4f s  %.2f x hand  y(100) = %.17g\n",
                   mr, mr / mh, y_r);
            printf("  hand-written RK4 loop                %.4f s            y(100) = %.17g\n", mh,
                   y_h);
        }
    }
    printf("%-8s %12s %12s %8s %16s %14s %14s\n", "solver", "engine [s]", "hand [s]", "ratio",
           "|dy|/peak", "y(100) engine", "y(100) hand");
    for (size_t s = 0; s < sizeof solvers / sizeof solvers[0]; s++) {
        double te = INFINITY, th = INFINITY;
        if (only && strcmp(only, solvers[s]) != 0) {
            continue;
        }
        for (int r = 0; r < (reps < 3 ? reps : 3); r++) {
            te = fmin(te, engine_run(sys, solvers[s], &y_e, &peak));
            th = fmin(th, hand_sundials(n, s == 1, &y_h));
        }
        printf("%-8s %12.4f %12.4f %8.2f %16.3g %14.6g %14.6g\n", solvers[s], te, th, te / th,
               fabs(y_e - y_h) / peak, y_e, y_h);
    }
    if (!only || strcmp(only, "loop") == 0) {
        /* The same chain behind a scalar algebraic loop (issue 3: at most 2x the loop-free). */
        char *lxml = bench_chain_xml(n, 1, 0);
        lb_model *lm = NULL;
        lb_system *lsys = compile_xml(ctx, lxml, "chain_loop.xml", &lm);
        double t_plain = INFINITY, t_loop = INFINITY, y_loop = 0, pk;
        for (int r = 0; r < (reps < 3 ? reps : 3); r++) {
            t_plain = fmin(t_plain, engine_run(sys, "rk4", &y_e, &pk));
            t_loop = fmin(t_loop, engine_run(lsys, "rk4", &y_loop, &pk));
        }
        printf("rk4 with one algebraic loop: %.4f s, %.2f x the loop-free %.4f s (y(100) = %.12g, "
               "expected 2/3)\n",
               t_loop, t_loop / t_plain, t_plain, y_loop);
        lb_system_destroy(lsys);
        lb_model_destroy(lm);
        free(lxml);
    }
    if (!only || strcmp(only, "ss") == 0) {
        bench_state_space(ctx, 200, reps);
    }
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    free(xml);
    free(rxml);
    return 0;
}
