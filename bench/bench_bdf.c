/*
 * Benchmark: bdf with the Jacobian assembled from the blocks' partials against bdf with
 * CVODE's difference-quotient Jacobian (solver bdf-dq: what bdf did before), on the chain of N
 * second-order sections wn^2 / (s^2 + 2 zeta wn s + wn^2) (wn = 10, zeta = 0.2) behind a unit
 * step, 0..100 s, rtol 1e-6, atol 1e-9 (the model of bench_chain.c).
 *
 * The hand-written references run CVODE directly on a hand-written rhs of the same equations:
 * with a dense difference-quotient Jacobian (as bdf-dq), and with a hand-written band Jacobian
 * (the best a hand-coded program would do). Everything runs in this process, best of several
 * repetitions, so a noisy machine affects all alike.
 * Run: build/bench/bench_bdf [N] [repetitions]
 */
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <time.h>

#include "benchlib.h"
#include "limber/limber.h"

#define WN BENCH_WN
#define ZETA BENCH_ZETA
#define T_END 100.0

typedef struct result {
    double time, y_end, peak;
    long rhs, steps;
} result;

static int keep_last(void *user, double t, const double *v, int n)
{
    result *r = user;
    (void)t;
    if (n > 0) {
        r->y_end = v[0];
        r->peak = fmax(r->peak, fabs(v[0]));
    }
    return 0;
}

static result engine_run(lb_system *sys, const char *solver)
{
    lb_sim_options o;
    lb_sim_stats st;
    result r = {0, 0, 0, 0, 0};
    lb_sink sink = {&r, NULL, keep_last, NULL};
    lb_diag d;
    double t0;
    lb_sim_options_init(&o);
    o.solver = solver;
    o.stop_time = T_END;
    o.rtol = 1e-6;
    o.atol = 1e-9;
    o.output_step = 1.0;
    lb_diag_clear(&d);
    t0 = bench_now();
    if (lb_system_simulate(sys, &o, &sink, &st, &d) != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "%s\n", buf);
        exit(1);
    }
    r.time = bench_now() - t0;
    r.rhs = st.rhs_evals;
    r.steps = st.steps;
    return r;
}

/* ---- hand-written reference --------------------------------------------------------------- */

typedef struct hand {
    int n;
    long rhs;
} hand;

/* Section i: z1' = z2, z2' = -wn^2 z1 - 2 zeta wn z2 + u_i, y_i = wn^2 z1, u_0 = 1, u_i = y_{i-1}. */
static int hand_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user)
{
    hand *h = user;
    const double a0 = WN * WN, a1 = 2 * ZETA * WN, *x = N_VGetArrayPointer(y);
    double *dx = N_VGetArrayPointer(ydot), u = 1.0;
    (void)t;
    h->rhs++;
    for (int i = 0; i < h->n; i++) {
        const double z1 = x[2 * i], z2 = x[2 * i + 1];
        dx[2 * i] = z2;
        dx[2 * i + 1] = -a0 * z1 - a1 * z2 + u;
        u = a0 * z1;
    }
    return 0;
}

static int hand_jac(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *user, N_Vector t1,
                    N_Vector t2, N_Vector t3)
{
    hand *h = user;
    const double a0 = WN * WN, a1 = 2 * ZETA * WN;
    (void)t;
    (void)y;
    (void)fy;
    (void)t1;
    (void)t2;
    (void)t3;
    SUNMatZero(J);
    for (int i = 0; i < h->n; i++) {
        SM_ELEMENT_B(J, 2 * i, 2 * i + 1) = 1.0;
        SM_ELEMENT_B(J, 2 * i + 1, 2 * i) = -a0;
        SM_ELEMENT_B(J, 2 * i + 1, 2 * i + 1) = -a1;
        if (i > 0) {
            SM_ELEMENT_B(J, 2 * i + 1, 2 * i - 2) = a0;
        }
    }
    return 0;
}

static result hand_run(int n, int band_jac)
{
    SUNContext sun;
    N_Vector y;
    void *mem;
    SUNMatrix A;
    SUNLinearSolver LS;
    hand h = {n, 0};
    result r = {0, 0, 0, 0, 0};
    double t = 0, t0;
    SUNContext_Create(NULL, &sun);
    y = N_VNew_Serial(2 * n, sun);
    N_VConst(0.0, y);
    t0 = bench_now();
    mem = CVodeCreate(CV_BDF, sun);
    CVodeInit(mem, hand_rhs, 0.0, y);
    CVodeSStolerances(mem, 1e-6, 1e-9);
    CVodeSetUserData(mem, &h);
    CVodeSetMaxNumSteps(mem, 1000000);
    if (band_jac) {
        A = SUNBandMatrix(2 * n, 1, 3, sun);
        LS = SUNLinSol_Band(y, A, sun);
        CVodeSetLinearSolver(mem, LS, A);
        CVodeSetJacFn(mem, hand_jac);
    } else {
        A = SUNDenseMatrix(2 * n, 2 * n, sun);
        LS = SUNLinSol_Dense(y, A, sun);
        CVodeSetLinearSolver(mem, LS, A);
    }
    for (int k = 1; k <= 100; k++) {
        CVode(mem, (double)k, y, &t, CV_NORMAL);
        r.peak = fmax(r.peak, fabs(WN * WN * N_VGetArrayPointer(y)[2 * n - 2]));
    }
    CVodeGetNumSteps(mem, &r.steps);
    CVodeFree(&mem);
    r.time = bench_now() - t0;
    r.rhs = h.rhs;
    r.y_end = WN * WN * N_VGetArrayPointer(y)[2 * n - 2];
    SUNLinSolFree(LS);
    SUNMatDestroy(A);
    N_VDestroy(y);
    SUNContext_Free(&sun);
    return r;
}

static void best(result *b, result r)
{
    if (b->time == 0 || r.time < b->time) {
        *b = r;
    }
}

static void row(const char *what, const result *r, const result *ref)
{
    printf("%-34s %9.4f %9ld %7ld %12.3g %8.2f %8.2f\n", what, r->time, r->rhs, r->steps, r->y_end,
           r->time / ref->time, (double)r->rhs / (double)ref->rhs);
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 50;
    int reps = argc > 2 ? atoi(argv[2]) : 3;
    char *xml = bench_chain_xml(n, 0, 0);
    lb_context *ctx = lb_context_create(NULL);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_diag d;
    result dq = {0, 0, 0, 0, 0}, blk = {0, 0, 0, 0, 0};
    result hdq = {0, 0, 0, 0, 0}, hband = {0, 0, 0, 0, 0};
    lb_diag_clear(&d);
    if (n < 1 || reps < 1 ||
        lb_model_load_string(ctx, xml, strlen(xml), LB_FORMAT_XML, "chain.xml", &m, &d) != LB_OK ||
        lb_system_compile(ctx, m, &sys, &d) != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "usage: bench_bdf [N >= 1] [repetitions >= 1]\n%s\n", buf);
        return 2;
    }
    for (int r = 0; r < reps; r++) {
        best(&dq, engine_run(sys, "bdf-dq"));
        best(&blk, engine_run(sys, "bdf"));
        best(&hdq, hand_run(n, 0));
        best(&hband, hand_run(n, 1));
    }
    printf("bdf on a chain of %d second-order TransferFcn sections (%d states), 0..%g s, rtol "
           "1e-6, atol 1e-9, best of %d\n",
           n, 2 * n, T_END, reps);
    printf("%-34s %9s %9s %7s %12s %8s %8s\n", "", "time [s]", "rhs", "steps", "y(100)", "time/dq",
           "rhs/dq");
    row("engine bdf-dq (DQ Jacobian, dense)", &dq, &dq);
    row("engine bdf (block Jacobian, auto)", &blk, &dq);
    row("hand CVODE, DQ Jacobian, dense", &hdq, &dq);
    row("hand CVODE, hand Jacobian, band", &hband, &dq);
    /* The step excites every section at resonance: the output peaks near 5e18 around t = 24 s,
     * so y(100) (which should settle at 1) carries errors of order rtol of that peak. */
    printf("engine bdf vs bdf-dq: |dy(100)|/peak = %.3g (peak %.3g)\n",
           fabs(blk.y_end - dq.y_end) / dq.peak, dq.peak);
    printf("engine bdf: %.2f x the rhs evaluations and %.2f x the time of bdf-dq; %.2f x the "
           "time of the hand-written band-Jacobian CVODE\n",
           (double)blk.rhs / (double)dq.rhs, blk.time / dq.time, blk.time / hband.time);
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    free(xml);
    return 0;
}
