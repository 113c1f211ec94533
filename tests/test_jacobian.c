/*
 * The implicit solvers' Jacobian (engine/core/jacobian.c) and linear solvers (solver/cvode.c):
 *  - the assembled df/dx equals central differences of the whole right-hand side (the run's
 *    own output and derivative calls) at several stored instants and at points off the
 *    trajectory, for a chain of TransferFcn/Gain/Sum blocks with feedback, the flexible test
 *    vehicle (diagrams/vehicle_pitch.xml: rate limiter, saturation, Fcn blocks without analytic
 *    partials), the paper's Fig. 1 vehicle (blocks emitted twice in the sorted order) and a
 *    diagram with modes (Saturation) and an algebraic loop, also with crossings not located;
 *  - bdf with block Jacobians, bdf-dq, adams and adams-fixed against the exact solution of a
 *    linear chain (matrix exponential of Van Loan's augmented matrix, lti's expm: no
 *    integrator involved), and bdf against bdf-dq and a tight dopri5 run on the vehicle and
 *    the loop diagram;
 *  - diagrams whose structure picks the band solver (a chain) and KLU (a chain closed by
 *    feedback, a hub feeding 30 sections and fed back by their sum): Jacobian against
 *    differences, bdf and bdf-dq against a tight dopri5 run;
 *  - the linear solvers (dense, band, KLU) on a stiff tridiagonal ODE against its exact
 *    solution, the structure rule that picks among them, and a malformed pattern refused;
 *  - building the structure fails cleanly at each of its allocations.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/run.h"
#include "engine/lti/lti_internal.h"
#include "solver/solver.h"
#include "testlib.h"

/* ---- diagrams ------------------------------------------------------------------------------ */

/* Sections wn_i^2 / (s^2 + 2 zeta wn_i s + wn_i^2), wn_i = wn0 * ratio^i, in series behind a
 * unit step; with kf != 0 the first section sees 1 - kf * y_last (a Sum and a Gain). */
static char *chain_xml(int n, double wn0, double ratio, double kf)
{
    size_t cap = 4096 + (size_t)n * 512, len = 0;
    char *s = malloc(cap);
    len += (size_t)snprintf(s + len, cap - len,
                            "<diagram schema=\"1\" name=\"chain\">\n"
                            "  <block name=\"input\" type=\"Step\"/>\n");
    if (kf != 0) {
        len += (size_t)snprintf(s + len, cap - len,
                                "  <block name=\"sum\" type=\"Sum\"><param name=\"signs\" "
                                "value=\"+-\"/></block>\n"
                                "  <block name=\"fb\" type=\"Gain\"><param name=\"K\" "
                                "value=\"%.17g\"/></block>\n"
                                "  <connect from=\"input.y\" to=\"sum.u1\"/>\n"
                                "  <connect from=\"fb.y\" to=\"sum.u2\"/>\n"
                                "  <connect from=\"s%d.y\" to=\"fb.u\"/>\n",
                                kf, n - 1);
    }
    for (int i = 0; i < n; i++) {
        double wn = wn0 * pow(ratio, i);
        len += (size_t)snprintf(s + len, cap - len,
                                "  <block name=\"s%d\" type=\"TransferFcn\"><param name=\"num\" "
                                "value=\"%.17g\"/><param name=\"den\" value=\"[1 %.17g "
                                "%.17g]\"/></block>\n",
                                i, wn * wn, 2 * 0.5 * wn, wn * wn);
        if (i == 0) {
            len += (size_t)snprintf(s + len, cap - len, "  <connect from=\"%s.y\" to=\"s0.u\"/>\n",
                                    kf != 0 ? "sum" : "input");
        } else {
            len += (size_t)snprintf(s + len, cap - len,
                                    "  <connect from=\"s%d.y\" to=\"s%d.u\"/>\n", i - 1, i);
        }
    }
    snprintf(s + len, cap - len, "  <log signal=\"s%d.y\" name=\"y\"/>\n</diagram>\n", n - 1);
    return s;
}

/* a' = b, b' = -4 sat(s) - 0.5 b, where s solves the algebraic loop s = a - 0.5 s^3 and sat
 * limits to +-0.5: the saturation switches modes twice per swing. */
static const char *const loop_xml =
    "<diagram schema=\"1\" name=\"modes_loop\">\n"
    "  <simulation stop_time=\"6\" loop_rtol=\"1e-14\" loop_atol=\"1e-15\"/>\n"
    "  <block name=\"a\" type=\"Integrator\"><param name=\"x0\" value=\"0.9\"/></block>\n"
    "  <block name=\"b\" type=\"Integrator\"/>\n"
    "  <block name=\"sum\" type=\"Sum\"><param name=\"signs\" value=\"+-\"/></block>\n"
    "  <block name=\"cube\" type=\"Fcn\"><param name=\"expr\" value=\"0.5*u^3\"/></block>\n"
    "  <block name=\"sat\" type=\"Saturation\"><param name=\"lower\" value=\"-0.5\"/>"
    "<param name=\"upper\" value=\"0.5\"/></block>\n"
    "  <block name=\"k\" type=\"Gain\"><param name=\"K\" value=\"-4\"/></block>\n"
    "  <block name=\"damp\" type=\"Gain\"><param name=\"K\" value=\"0.5\"/></block>\n"
    "  <block name=\"acc\" type=\"Sum\"><param name=\"signs\" value=\"+-\"/></block>\n"
    "  <connect from=\"a.y\" to=\"sum.u1\"/>\n"
    "  <connect from=\"cube.y\" to=\"sum.u2\"/>\n"
    "  <connect from=\"sum.y\" to=\"cube.u sat.u\"/>\n"
    "  <connect from=\"sat.y\" to=\"k.u\"/>\n"
    "  <connect from=\"k.y\" to=\"acc.u1\"/>\n"
    "  <connect from=\"b.y\" to=\"damp.u a.u\"/>\n"
    "  <connect from=\"damp.y\" to=\"acc.u2\"/>\n"
    "  <connect from=\"acc.y\" to=\"b.u\"/>\n"
    "  <log signal=\"a.y\" name=\"a\"/>\n"
    "  <log signal=\"sat.y\" name=\"sat\"/>\n"
    "</diagram>\n";

/* A hub: an Integrator drives n sections, and the sum of their outputs feeds it back,
 * hub' = 1 - 0.05 sum(y_i). Its Jacobian is an arrow (the hub's row and column full), wide
 * but sparse: the structure for KLU. */
static char *hub_xml(int n)
{
    size_t cap = 4096 + (size_t)n * 400, len = 0;
    char *s = malloc(cap);
    len += (size_t)snprintf(s + len, cap - len,
                            "<diagram schema=\"1\" name=\"hub\">\n"
                            "  <block name=\"input\" type=\"Step\"/>\n"
                            "  <block name=\"hub\" type=\"Integrator\"/>\n"
                            "  <block name=\"err\" type=\"Sum\"><param name=\"signs\" "
                            "value=\"+-\"/></block>\n"
                            "  <block name=\"k\" type=\"Gain\"><param name=\"K\" "
                            "value=\"0.05\"/></block>\n"
                            "  <block name=\"total\" type=\"Sum\"><param name=\"signs\" "
                            "value=\"");
    for (int i = 0; i < n; i++) {
        s[len++] = '+';
    }
    len += (size_t)snprintf(s + len, cap - len,
                            "\"/></block>\n"
                            "  <connect from=\"input.y\" to=\"err.u1\"/>\n"
                            "  <connect from=\"total.y\" to=\"k.u\"/>\n"
                            "  <connect from=\"k.y\" to=\"err.u2\"/>\n"
                            "  <connect from=\"err.y\" to=\"hub.u\"/>\n");
    for (int i = 0; i < n; i++) {
        double wn = 1.0 + i;
        len += (size_t)snprintf(s + len, cap - len,
                                "  <block name=\"s%d\" type=\"TransferFcn\"><param name=\"num\" "
                                "value=\"%.17g\"/><param name=\"den\" value=\"[1 %.17g "
                                "%.17g]\"/></block>\n"
                                "  <connect from=\"hub.y\" to=\"s%d.u\"/>\n"
                                "  <connect from=\"s%d.y\" to=\"total.u%d\"/>\n",
                                i, wn * wn, wn, wn * wn, i, i, i + 1);
    }
    snprintf(s + len, cap - len,
             "  <log signal=\"hub.y\" name=\"hub\"/>\n  <log signal=\"total.y\" "
             "name=\"total\"/>\n</diagram>\n");
    return s;
}

typedef struct model {
    lb_context *ctx;
    lb_model *m;
    lb_system *sys;
} model;

static int model_open(model *md, const char *xml, const char *path)
{
    lb_diag d;
    lb_status st;
    lb_diag_clear(&d);
    memset(md, 0, sizeof *md);
    md->ctx = lb_context_create(NULL);
    st = xml ? lb_model_load_string(md->ctx, xml, strlen(xml), LB_FORMAT_XML, "jac.xml", &md->m, &d)
             : lb_model_load(md->ctx, path, LB_FORMAT_AUTO, &md->m, &d);
    if (st == LB_OK) {
        st = lb_system_compile(md->ctx, md->m, &md->sys, &d);
    }
    if (st != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        lb_test_fail(__FILE__, __LINE__, "cannot open %s: %s", path ? path : "diagram", buf);
        return 0;
    }
    return 1;
}

static void model_close(model *md)
{
    lb_system_destroy(md->sys);
    lb_model_destroy(md->m);
    lb_context_destroy(md->ctx);
}

/* ---- the Jacobian against differences of the right-hand side ------------------------------ */

typedef struct snaps {
    lb_snapshot *s[8];
    int n;
} snaps;

static int keep(void *user, const lb_snapshot *s)
{
    snaps *c = user;
    if (c->n < 8) {
        c->s[c->n++] = lb_snapshot_copy(s);
    }
    return 0;
}

/* The right-hand side as the run computes it: outputs in sorted order, then derivatives. */
static int full_rhs(run *r, double t, const double *x, double *dx)
{
    memcpy(r->x, x, r->sys->n_x * sizeof *x);
    if (lb__run_eval_minor(r, t) != 0) {
        return -1;
    }
    for (int k = 0; k < r->n_deriv_all; k++) {
        r->deriv_all[k].v->t = t;
        if (r->deriv_all[k].fn(r->deriv_all[k].v) != LB_OK) {
            return -1;
        }
    }
    memcpy(dx, r->dx, r->sys->n_x * sizeof *dx);
    return 0;
}

/* Compare the assembled Jacobian at (t, x) with central differences; returns the largest
 * deviation relative to its row's scale. */
static lb_linear_solver last_pick; /* what AUTO picks for the last structure compared */

static double compare_at(run *r, double t, const double *x0, const char *what)
{
    int n = (int)r->sys->n_x;
    lb_ode ode;
    const lb_jac_pattern *p;
    double *J = calloc((size_t)(n * n), sizeof *J), *F = calloc((size_t)(n * n), sizeof *F);
    double *x = malloc((size_t)n * sizeof *x), *f1 = malloc((size_t)n * sizeof *f1);
    double *f2 = malloc((size_t)n * sizeof *f2), *vals = NULL, worst = 0;
    memset(&ode, 0, sizeof ode);
    CHECK(lb__run_jacobian_attach(r, &ode) == LB_OK);
    p = ode.jac_pattern;
    CHECK(p != NULL && p->n == n && ode.jac == lb__run_jacobian);
    if (!p) {
        goto done;
    }
    {
        int ml, mu;
        last_pick = lb__solver_pick_linear(p, &ml, &mu);
    }
    vals = malloc((size_t)(p->nnz + 1) * sizeof *vals);
    CHECK(lb__run_jacobian(r, t, x0, vals) == 0);
    for (int i = 0; i < n; i++) {
        for (int k = p->row_ptr[i]; k < p->row_ptr[i + 1]; k++) {
            J[i * n + p->col[k]] = vals[k];
        }
    }
    for (int j = 0; j < n; j++) {
        double h = 1e-6 * fmax(1.0, fabs(x0[j]));
        memcpy(x, x0, (size_t)n * sizeof *x);
        x[j] = x0[j] + h;
        CHECK(full_rhs(r, t, x, f1) == 0);
        x[j] = x0[j] - h;
        CHECK(full_rhs(r, t, x, f2) == 0);
        for (int i = 0; i < n; i++) {
            F[i * n + j] = (f1[i] - f2[i]) / (2 * h);
        }
    }
    for (int i = 0; i < n; i++) {
        double scale = 1e-300;
        for (int j = 0; j < n; j++) {
            scale = fmax(scale, fmax(fabs(J[i * n + j]), fabs(F[i * n + j])));
        }
        for (int j = 0; j < n; j++) {
            double dev = fabs(J[i * n + j] - F[i * n + j]) / scale;
            if (dev > worst) {
                worst = dev;
            }
            if (dev > 1e-6) {
                lb_test_fail(__FILE__, __LINE__,
                             "%s at t = %g: J[%d][%d] = %.10g, differences %.10g (row scale %g)",
                             what, t, i, j, J[i * n + j], F[i * n + j], scale);
            }
        }
    }
done:
    lb__run_jacobian_free(r);
    free(J);
    free(F);
    free(x);
    free(f1);
    free(f2);
    free(vals);
    return worst;
}

/* Simulate to the instants (solver: bdf), then at each: restore a run from the snapshot and
 * compare there and at a point nearby off the trajectory. */
static void check_jacobian(const char *what, const char *xml, const char *path, const double *times,
                           int nt, int live, int *n_states)
{
    model md;
    snaps c = {{NULL}, 0};
    lb_sim_options o;
    lb_diag d;
    double worst = 0;
    if (!model_open(&md, xml, path)) {
        return;
    }
    lb_sim_options_init(&o);
    o.solver = "bdf";
    o.stop_time = times[nt - 1];
    o.snapshot_times = times;
    o.n_snapshot_times = nt;
    o.on_snapshot = keep;
    o.snapshot_user = &c;
    lb_diag_clear(&d);
    CHECK(lb_system_simulate(md.sys, &o, NULL, NULL, &d) == LB_OK);
    CHECK(c.n == nt);
    for (int k = 0; k < c.n; k++) {
        run r;
        lb_sim_stats stats;
        lb_sim_options none;
        double t = lb_snapshot_time(c.s[k]);
        int n = (int)md.sys->n_x;
        double *x0 = malloc((size_t)n * sizeof *x0);
        memset(&r, 0, sizeof r);
        memset(&stats, 0, sizeof stats);
        lb_sim_options_init(&none);
        r.sys = md.sys;
        r.diag = &d;
        r.stats = &stats;
        r.opts = &none;
        r.inject_blk = -1;
        CHECK(lb__run_alloc(&r) == LB_OK);
        lb__run_views(&r);
        CHECK(lb__snapshot_restore(&r, c.s[k], &d) == LB_OK);
        CHECK(lb__run_init_blocks(&r, t, 1) == LB_OK);
        CHECK(lb__run_eval_major(&r, t) == 0);
        if (live) {
            /* Crossings not located: the rhs applies the mode functions at every point. */
            CHECK(r.n_sel_trial > 0);
            r.live = 1;
        }
        memcpy(x0, r.x, (size_t)n * sizeof *x0);
        worst = fmax(worst, compare_at(&r, t, x0, what));
        /* Off the trajectory (the modes stay those of the instant, as within a step). */
        for (int i = 0; i < n; i++) {
            x0[i] += 1e-3 * fmax(1.0, fabs(x0[i])) * sin(1.7 * i + 0.3 * k);
        }
        worst = fmax(worst, compare_at(&r, t, x0, what));
        if (live) {
            /* Far across the saturation's limits from its committed mode: the live pieces. */
            for (int dir = -1; dir <= 1; dir += 2) {
                x0[0] += 1.5 * dir;
                worst = fmax(worst, compare_at(&r, t, x0, what));
                x0[0] -= 1.5 * dir;
            }
        }
        *n_states = n;
        lb__run_terminate(&r);
        lb__run_free(&r);
        free(x0);
        lb_snapshot_destroy(c.s[k]);
    }
    printf("%-28s %3d states, %d instants: largest deviation from differences %.2g of the row "
           "scale\n",
           what, *n_states, nt, worst);
    model_close(&md);
}

static void test_jacobian_vs_differences(void)
{
    static const double t_chain[] = {0.05, 0.3, 1.0, 2.5};
    static const double t_vehicle[] = {0.5, 2.0, 4.0, 7.5};
    static const double t_loop[] = {0.4, 1.1, 2.3, 3.7, 5.2};
    char *xml = chain_xml(6, 1.0, 3.0, 0.2);
    int n = 0;
    check_jacobian("chain with feedback", xml, NULL, t_chain, 4, 0, &n);
    CHECK(n == 12);
    free(xml);
    /* 40 sections: the feedback from the last to the first makes the band as wide as the
     * matrix, but it stays sparse. */
    xml = chain_xml(40, 1.0, 1.05, 0.2);
    check_jacobian("chain of 40 with feedback", xml, NULL, t_chain, 4, 0, &n);
    CHECK(n == 80);
    CHECK(last_pick == LB_LINSOL_SPARSE);
    free(xml);
    xml = chain_xml(40, 1.0, 1.05, 0.0);
    check_jacobian("chain of 40", xml, NULL, t_chain, 2, 0, &n);
    CHECK(last_pick == LB_LINSOL_BAND);
    free(xml);
    xml = hub_xml(30);
    check_jacobian("hub and 30 sections", xml, NULL, t_chain, 4, 0, &n);
    CHECK(n == 61);
    CHECK(last_pick == LB_LINSOL_SPARSE);
    check_jacobian("vehicle_pitch", NULL, LIMBER_SOURCE_DIR "/diagrams/vehicle_pitch.xml",
                   t_vehicle, 4, 0, &n);
    CHECK(n > 10);
    {
        /* The paper's Fig. 1 vehicle: blocks emitted twice in the order, sensor noise. */
        static const double t_fig1[] = {1.0, 2.0, 3.0};
        check_jacobian("paper_fig1", NULL, LIMBER_SOURCE_DIR "/diagrams/paper_fig1.xml", t_fig1, 3,
                       0, &n);
        CHECK(n == 17);
    }
    check_jacobian("modes and algebraic loop", loop_xml, NULL, t_loop, 5, 0, &n);
    CHECK(n == 2);
    check_jacobian("same, crossings not located", loop_xml, NULL, t_loop, 5, 1, &n);
    free(xml);
}

/* ---- solutions against the exact one ------------------------------------------------------ */

/* y(t) of the chain without feedback, from expm([A b; 0 0] t): A and b written here in the
 * state order (z_i, z_i'), independent of how the TransferFcn block realizes its sections. */
static double chain_exact(int n, double wn0, double ratio, double t)
{
    int N = 2 * n + 1;
    double *M = calloc((size_t)(N * N), sizeof *M), *E = calloc((size_t)(N * N), sizeof *E);
    double y;
    for (int i = 0; i < n; i++) {
        double wn = wn0 * pow(ratio, i);
        int z = 2 * i, v = 2 * i + 1;
        M[z * N + v] = t;
        M[v * N + z] = -wn * wn * t;
        M[v * N + v] = -2 * 0.5 * wn * t;
        if (i == 0) {
            M[v * N + 2 * n] = t; /* the unit step */
        } else {
            M[v * N + 2 * (i - 1)] = wn0 * pow(ratio, i - 1) * wn0 * pow(ratio, i - 1) * t;
        }
    }
    CHECK(lb__lti_expm(NULL, N, M, E, NULL) == LB_OK);
    {
        double wl = wn0 * pow(ratio, n - 1);
        y = wl * wl * E[(2 * (n - 1)) * N + 2 * n]; /* y = wn^2 z of the last section */
    }
    free(M);
    free(E);
    return y;
}

static void run_chain(const char *solver, const char *xml, double rtol, lb_test_table *tb,
                      lb_sim_stats *stats)
{
    lb_sim_options o;
    lb_sim_options_init(&o);
    o.solver = solver;
    o.stop_time = 5;
    o.output_step = 0.5;
    o.rtol = rtol;
    o.atol = 1e-12;
    CHECK(lb_test_run(xml, NULL, &o, tb, stats, NULL) == LB_OK);
}

static double worst_vs_exact(const lb_test_table *tb, int n, double wn0, double ratio)
{
    double worst = 0;
    for (int k = 1; k < tb->rows; k++) {
        worst = fmax(worst, fabs(lb_test_at(tb, k, 0) - chain_exact(n, wn0, ratio, tb->t[k])));
    }
    return worst;
}

static void test_solutions_chain(void)
{
    /* Stiff: wn from 1 to 10^3.5 (eigenvalues spread over 3.5 decades). */
    char *stiff = chain_xml(8, 1.0, pow(10.0, 0.5), 0.0);
    /* Not stiff, for the Adams methods. */
    char *soft = chain_xml(5, 1.0, 1.3, 0.0);
    lb_test_table a, b;
    lb_sim_stats sa, sb;
    double ea, eb, diff = 0;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    run_chain("bdf", stiff, 1e-8, &a, &sa);
    run_chain("bdf-dq", stiff, 1e-8, &b, &sb);
    ea = worst_vs_exact(&a, 8, 1.0, pow(10.0, 0.5));
    eb = worst_vs_exact(&b, 8, 1.0, pow(10.0, 0.5));
    CHECK(a.rows == 11 && b.rows == 11);
    for (int k = 0; k < a.rows && k < b.rows; k++) {
        diff = fmax(diff, fabs(lb_test_at(&a, k, 0) - lb_test_at(&b, k, 0)));
    }
    printf("stiff chain, rtol 1e-8: bdf error %.2g (%ld rhs), bdf-dq error %.2g (%ld rhs), "
           "|bdf - bdf-dq| %.2g\n",
           ea, sa.rhs_evals, eb, sb.rhs_evals, diff);
    /* The output is of order 1: the global error stays within a few times rtol. */
    CHECK(ea < 1e-6);
    CHECK(eb < 1e-6);
    CHECK(diff < 1e-6);
    /* Without the difference-quotient columns (16 per Jacobian) fewer evaluations; CVODE
     * reuses a Jacobian over many steps, so on 16 states the saving is modest (bench_bdf
     * measures the 100-state chain). */
    CHECK(sa.rhs_evals + 16 < sb.rhs_evals);
    lb_test_table_free(&a);
    lb_test_table_free(&b);

    {
        static const char *const adams[] = {"adams", "adams-fixed", "bdf"};
        for (int s = 0; s < 3; s++) {
            double e;
            memset(&a, 0, sizeof a);
            run_chain(adams[s], soft, 1e-9, &a, &sa);
            e = worst_vs_exact(&a, 5, 1.0, 1.3);
            printf("non-stiff chain, rtol 1e-9: %-11s error %.2g, %ld rhs, %ld steps\n", adams[s],
                   e, sa.rhs_evals, sa.steps);
            CHECK(a.rows == 11);
            CHECK(e < 1e-7);
            lb_test_table_free(&a);
        }
    }
    free(stiff);
    free(soft);
}

/* bdf and bdf-dq against a tight dopri5 run, every logged signal at every row. */
static void compare_runs(const char *what, const char *xml, const char *path, double stop,
                         double tol)
{
    static const char *const solvers[] = {"bdf", "bdf-dq", "dopri5"};
    lb_test_table tb[3];
    lb_sim_stats st[3];
    double dev[2] = {0, 0};
    for (int s = 0; s < 3; s++) {
        lb_sim_options o;
        lb_sim_options_init(&o);
        o.solver = solvers[s];
        o.stop_time = stop;
        o.output_step = stop / 20;
        o.rtol = s == 2 ? 1e-11 : 1e-8;
        o.atol = s == 2 ? 1e-13 : 1e-10;
        memset(&tb[s], 0, sizeof tb[s]);
        CHECK(lb_test_run(xml, path, &o, &tb[s], &st[s], NULL) == LB_OK);
    }
    CHECK(tb[0].rows == tb[2].rows && tb[1].rows == tb[2].rows && tb[0].width == tb[2].width);
    for (int c = 0; c < tb[2].width && tb[0].width == tb[2].width; c++) {
        double scale = 1e-300;
        for (int k = 0; k < tb[2].rows; k++) {
            scale = fmax(scale, fabs(lb_test_at(&tb[2], k, c)));
        }
        for (int s = 0; s < 2; s++) {
            for (int k = 0; k < tb[2].rows && k < tb[s].rows; k++) {
                double d = fabs(lb_test_at(&tb[s], k, c) - lb_test_at(&tb[2], k, c)) / scale;
                dev[s] = fmax(dev[s], d);
            }
        }
    }
    printf("%-26s bdf %.2g (%ld rhs, %ld steps), bdf-dq %.2g (%ld rhs, %ld steps) from dopri5 "
           "at 1e-11, relative to each signal's peak\n",
           what, dev[0], st[0].rhs_evals, st[0].steps, dev[1], st[1].rhs_evals, st[1].steps);
    CHECK(dev[0] < tol);
    CHECK(dev[1] < tol);
    for (int s = 0; s < 3; s++) {
        lb_test_table_free(&tb[s]);
    }
}

static void test_solutions_diagrams(void)
{
    compare_runs("vehicle_pitch, rtol 1e-8", NULL, LIMBER_SOURCE_DIR "/diagrams/vehicle_pitch.xml",
                 4.0, 1e-5);
    compare_runs("modes and loop, rtol 1e-8", loop_xml, NULL, 6.0, 1e-5);
    {
        /* Solved through KLU (the structure check above) and the band solver. */
        char *xml = hub_xml(30);
        compare_runs("hub and 30 sections (KLU)", xml, NULL, 10.0, 1e-5);
        free(xml);
        /* 60 s: the step needs some 20 s to come through 40 sections. */
        xml = chain_xml(40, 1.0, 1.05, 0.2);
        compare_runs("chain of 40, feedback (KLU)", xml, NULL, 60.0, 1e-5);
        free(xml);
        xml = chain_xml(40, 1.0, 1.05, 0.0);
        compare_runs("chain of 40 (band)", xml, NULL, 60.0, 1e-5);
        free(xml);
    }
}

/* ---- the linear solvers ------------------------------------------------------------------- */

/* x' = K x + e_0, K = tridiag(c, -2c, c) + diag(-d_i): a stiff heat equation. */
#define HEAT_N 60

typedef struct heat {
    int row_ptr[HEAT_N + 1], col[3 * HEAT_N];
    lb_jac_pattern p;
    double c, d[HEAT_N];
} heat;

static int heat_rhs(void *user, double t, const double *x, double *dx)
{
    const heat *h = user;
    (void)t;
    for (int i = 0; i < HEAT_N; i++) {
        double l = i > 0 ? x[i - 1] : 0, r = i + 1 < HEAT_N ? x[i + 1] : 0;
        dx[i] = h->c * (l - 2 * x[i] + r) - h->d[i] * x[i] + (i == 0 ? 1.0 : 0.0);
    }
    return 0;
}

static int heat_jac(void *user, double t, const double *x, double *vals)
{
    const heat *h = user;
    (void)t;
    (void)x;
    for (int i = 0; i < HEAT_N; i++) {
        for (int k = h->row_ptr[i]; k < h->row_ptr[i + 1]; k++) {
            vals[k] = h->col[k] == i ? -2 * h->c - h->d[i] : h->c;
        }
    }
    return 0;
}

static void heat_init(heat *h)
{
    int nnz = 0;
    h->c = 400.0;
    for (int i = 0; i < HEAT_N; i++) {
        h->d[i] = 0.1 * i;
        h->row_ptr[i] = nnz;
        for (int j = i - 1; j <= i + 1; j++) {
            if (j >= 0 && j < HEAT_N) {
                h->col[nnz++] = j;
            }
        }
    }
    h->row_ptr[HEAT_N] = nnz;
    h->p = (lb_jac_pattern){HEAT_N, nnz, h->row_ptr, h->col};
}

static void test_linear_solvers(void)
{
    static const lb_linear_solver kinds[] = {LB_LINSOL_AUTO, LB_LINSOL_DENSE, LB_LINSOL_BAND,
                                             LB_LINSOL_SPARSE};
    static const char *const names[] = {"auto (band)", "dense", "band", "sparse (KLU)"};
    heat h;
    double xe[HEAT_N], x0[HEAT_N] = {0};
    int ml = -1, mu = -1;
    long jac_runs = 0, rhs_block = 0;
    heat_init(&h);
    CHECK(lb__solver_pick_linear(&h.p, &ml, &mu) == LB_LINSOL_BAND);
    CHECK(ml == 1 && mu == 1);
    {
        /* Exact x(1) from expm([K e0; 0 0]). */
        int N = HEAT_N + 1;
        double *M = calloc((size_t)(N * N), sizeof *M), *E = calloc((size_t)(N * N), sizeof *E);
        for (int i = 0; i < HEAT_N; i++) {
            for (int j = 0; j < HEAT_N; j++) {
                M[i * N + j] = i == j ? -2 * h.c - h.d[i] : (abs(i - j) == 1 ? h.c : 0);
            }
        }
        M[0 * N + HEAT_N] = 1.0;
        CHECK(lb__lti_expm(NULL, N, M, E, NULL) == LB_OK);
        for (int i = 0; i < HEAT_N; i++) {
            xe[i] = E[i * N + HEAT_N];
        }
        free(M);
        free(E);
    }
    for (int k = 0; k < 5; k++) {
        const lb_solver_ops *ops = lb__solver_find(k < 4 ? "bdf" : "bdf-dq");
        lb_ode ode = {HEAT_N, 0, heat_rhs, NULL, &h, NULL, NULL, heat_jac, &h.p};
        lb_solver_settings set;
        lb_solver_stats ss;
        char msg[512] = "";
        lb_solver *s;
        double t = 0, err = 0, peak = 0;
        memset(&set, 0, sizeof set);
        set.rtol = 1e-9;
        set.atol = 1e-12;
        set.linear_solver = k < 4 ? kinds[k] : LB_LINSOL_AUTO;
        s = ops->create(&ode, &set, 0.0, x0, msg, sizeof msg);
        CHECK(s != NULL);
        if (!s) {
            fprintf(stderr, "%s\n", msg);
            continue;
        }
        while (t < 1.0 && ops->step(s, 1.0, &t) == LB_STEP_OK) {
        }
        CHECK(t == 1.0);
        for (int i = 0; i < HEAT_N; i++) {
            err = fmax(err, fabs(ops->state(s)[i] - xe[i]));
            peak = fmax(peak, fabs(xe[i]));
        }
        ops->stats(s, &ss);
        printf("heat equation, %-13s error %.2g of peak %.3g, %ld rhs, %ld Jacobians, %ld "
               "steps\n",
               k < 4 ? names[k] : "bdf-dq", err, peak, ss.rhs_evals, ss.jac_evals, ss.steps);
        CHECK(err < 1e-7 * peak);
        CHECK(k < 4 ? ss.jac_evals > 0 : ss.jac_evals == 0);
        if (k == 0) {
            jac_runs = ss.jac_evals;
            rhs_block = ss.rhs_evals;
        }
        if (k == 4) {
            /* The difference quotients cost one rhs per state and Jacobian (same step sequence
             * here, so the same number of Jacobians, give or take the last one). */
            CHECK(ss.rhs_evals >= rhs_block + (jac_runs - 1) * HEAT_N);
        }
        ops->destroy(s);
    }
}

static void test_pick_rule(void)
{
    enum { N = 100 };
    static int rp[N + 1], col[3 * N + 4];
    lb_jac_pattern p;
    int nnz = 0, ml, mu;
    /* An arrow: row 0 and column 0 full, plus the diagonal (a hub signal feeding every state):
     * the bandwidth is the whole matrix, but 3 % of it is non-zero. */
    for (int i = 0; i < N; i++) {
        rp[i] = nnz;
        if (i == 0) {
            for (int j = 0; j < N; j++) {
                col[nnz++] = j;
            }
        } else {
            col[nnz++] = 0;
            col[nnz++] = i;
        }
    }
    rp[N] = nnz;
    p = (lb_jac_pattern){N, nnz, rp, col};
    CHECK(lb__solver_pick_linear(&p, &ml, &mu) == LB_LINSOL_SPARSE);
    CHECK(ml == N - 1 && mu == N - 1);
    /* Full: dense. */
    {
        static int frp[21], fcol[400];
        for (int i = 0; i <= 20; i++) {
            frp[i] = 20 * i;
        }
        for (int k = 0; k < 400; k++) {
            fcol[k] = k % 20;
        }
        p = (lb_jac_pattern){20, 400, frp, fcol};
        CHECK(lb__solver_pick_linear(&p, &ml, &mu) == LB_LINSOL_DENSE);
    }
    /* Small: dense whatever the structure. */
    p = (lb_jac_pattern){1, 1, (const int[]){0, 1}, (const int[]){0}};
    CHECK(lb__solver_pick_linear(&p, &ml, &mu) == LB_LINSOL_DENSE);
    /* A malformed pattern is refused with a message, not used: columns out of order, then a
     * row without its diagonal (an implicit solver adds to it). */
    for (int bad = 0; bad < 2; bad++) {
        heat h;
        lb_ode ode = {HEAT_N, 0, heat_rhs, NULL, &h, NULL, NULL, heat_jac, NULL};
        lb_solver_settings set;
        double x0[HEAT_N] = {0};
        char msg[512] = "";
        heat_init(&h);
        ode.jac_pattern = &h.p;
        if (bad == 0) {
            h.col[1] = 0; /* row 0: columns 0, 0 */
        } else {
            h.col[0] = 1; /* row 0: columns 1, 1: not ascending either, so drop one */
            h.p.row_ptr = h.row_ptr;
            for (int k = 1; k + 1 < h.p.nnz; k++) {
                h.col[k] = h.col[k + 1];
            }
            for (int i = 1; i <= HEAT_N; i++) {
                h.row_ptr[i]--;
            }
            h.p.nnz--; /* row 0 is now {1}: no diagonal */
        }
        memset(&set, 0, sizeof set);
        CHECK(lb__solver_find("bdf")->create(&ode, &set, 0.0, x0, msg, sizeof msg) == NULL);
        CHECK(strstr(msg, "bdf") != NULL && strstr(msg, "structure is malformed") != NULL);
    }
}

/* ---- out of memory ------------------------------------------------------------------------ */

typedef struct failing {
    long count, fail_at; /* fail the fail_at-th allocation (1-based); 0: never */
} failing;

static void *fail_malloc(void *user, size_t size)
{
    failing *f = user;
    return ++f->count == f->fail_at ? NULL : malloc(size);
}

static void *fail_realloc(void *user, void *ptr, size_t size)
{
    failing *f = user;
    return ++f->count == f->fail_at ? NULL : realloc(ptr, size);
}

static void fail_free(void *user, void *ptr)
{
    (void)user;
    free(ptr);
}

/* Building the Jacobian's structure fails cleanly at every one of its allocations: an error,
 * nothing attached, nothing leaked (the sanitizer build's LeakSanitizer checks that). */
static void test_out_of_memory(void)
{
    static const double t[] = {1.1};
    model md;
    snaps c = {{NULL}, 0};
    lb_sim_options o;
    lb_diag d;
    char *xml = hub_xml(20);
    int ok_at = 0;
    if (!model_open(&md, loop_xml, NULL)) {
        free(xml);
        return;
    }
    for (int which = 0; which < 2; which++) {
        if (which == 1) {
            model_close(&md);
            if (!model_open(&md, xml, NULL)) {
                break;
            }
        }
        lb_sim_options_init(&o);
        o.stop_time = t[0];
        o.snapshot_times = t;
        o.n_snapshot_times = 1;
        o.on_snapshot = keep;
        o.snapshot_user = &c;
        c.n = 0;
        lb_diag_clear(&d);
        CHECK(lb_system_simulate(md.sys, &o, NULL, NULL, &d) == LB_OK && c.n == 1);
        for (long k = 1; c.n == 1 && k < 1000; k++) {
            run r;
            lb_sim_stats stats;
            lb_sim_options none;
            lb_ode ode;
            failing f = {0, k};
            lb_allocator keep_alloc = md.ctx->alloc;
            lb_status st;
            memset(&r, 0, sizeof r);
            memset(&stats, 0, sizeof stats);
            memset(&ode, 0, sizeof ode);
            lb_sim_options_init(&none);
            r.sys = md.sys;
            r.diag = &d;
            r.stats = &stats;
            r.opts = &none;
            r.inject_blk = -1;
            CHECK(lb__run_alloc(&r) == LB_OK);
            lb__run_views(&r);
            CHECK(lb__snapshot_restore(&r, c.s[0], &d) == LB_OK);
            CHECK(lb__run_init_blocks(&r, t[0], 1) == LB_OK);
            md.ctx->alloc = (lb_allocator){fail_malloc, fail_realloc, fail_free, &f};
            st = lb__run_jacobian_attach(&r, &ode);
            md.ctx->alloc = keep_alloc;
            if (f.count < k) {
                /* Every allocation succeeded: done, and it works. */
                CHECK(st == LB_OK && ode.jac != NULL && r.jac != NULL);
                ok_at = (int)k;
            } else {
                CHECK(st == LB_ERR_NOMEM && ode.jac == NULL && r.jac == NULL);
            }
            lb__run_terminate(&r);
            lb__run_free(&r);
            if (f.count < k) {
                break;
            }
        }
        CHECK(ok_at > 2); /* the arena, scratch pools and patterns: several allocations */
        printf("attach out of memory (%s): a clean LB_ERR_NOMEM at each of its %d allocations\n",
               which ? "hub" : "loop", ok_at - 1);
        for (int i = 0; i < c.n; i++) {
            lb_snapshot_destroy(c.s[i]);
        }
    }
    model_close(&md);
    free(xml);
}

int main(void)
{
    test_jacobian_vs_differences();
    test_solutions_chain();
    test_solutions_diagrams();
    test_linear_solvers();
    test_pick_rule();
    test_out_of_memory();
    return lb_test_report("test_jacobian");
}
