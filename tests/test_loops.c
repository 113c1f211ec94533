/*
 * Algebraic loops: solved by Newton on tear signals at every evaluation.
 * (An Integrator of y makes every solver evaluate the loop at each of its stages.)
 *
 * Reference for the implicit loop y = sin(t) - 0.5 y^3: an independent scalar Newton iteration
 * in this file (the cubic 0.5 y^3 + y - sin t = 0 is strictly increasing in y, so its root is
 * unique). Linear vector loops are checked against the closed-form solution of (I + K) y = u.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "limber/limber.h"
#include "solver/newton.h"
#include "testlib.h"

typedef lb_test_table table;

static double at(const table *tb, int row, int col)
{
    return lb_test_at(tb, row, col);
}

static void tbl_free(table *tb)
{
    lb_test_table_free(tb);
}

/* Compile and run an XML diagram; returns the status and fills diag text on failure. */
static lb_status run_xml(const char *xml, const char *solver, table *out, lb_sim_stats *stats,
                         char *err, size_t err_size, int *n_loops)
{
    lb_context *ctx = lb_context_create(NULL);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_diag d;
    lb_sim_options o;
    lb_sink sink;
    lb_status st;
    lb_test_table_sink(out, &sink);
    lb_diag_clear(&d);
    lb_sim_options_init(&o);
    o.solver = solver;
    st = lb_model_load_string(ctx, xml, strlen(xml), LB_FORMAT_XML, "loop.xml", &m, &d);
    if (st == LB_OK) {
        st = lb_system_compile(ctx, m, &sys, &d);
    }
    if (st == LB_OK && n_loops) {
        *n_loops = lb_system_loop_count(sys);
    }
    if (st == LB_OK) {
        st = lb_system_simulate(sys, &o, &sink, stats, &d);
    }
    if (err) {
        err[0] = 0;
        if (st != LB_OK) {
            lb_diag_format(&d, err, err_size);
        }
    }
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    return st;
}

static const char *cubic_xml =
    "<diagram schema=\"1\" name=\"cubic\">\n"
    "  <simulation stop_time=\"10\" solver=\"dopri5\" rtol=\"1e-8\" atol=\"1e-10\" step=\"1e-2\""
    " output_step=\"0.05\" loop_rtol=\"1e-13\" loop_atol=\"1e-14\"/>\n"
    "  <block name=\"src\" type=\"Sine\"/>\n"
    "  <block name=\"sum\" type=\"Sum\"><param name=\"signs\" value=\"+-\"/></block>\n"
    "  <block name=\"cube\" type=\"Fcn\"><param name=\"expr\" value=\"0.5*u^3\"/></block>\n"
    "  <connect from=\"src.y\" to=\"sum.u1\"/>\n"
    "  <connect from=\"sum.y\" to=\"cube.u\"/>\n"
    "  <connect from=\"cube.y\" to=\"sum.u2\"/>\n"
    "  <block name=\"acc\" type=\"Integrator\"/>\n"
    "  <connect from=\"sum.y\" to=\"acc.u\"/>\n"
    "  <log signal=\"sum.y\" name=\"y\"/>\n"
    "</diagram>\n";

/* The same diagram with blocks and connections in another order. */
static const char *cubic_shuffled_xml =
    "<diagram schema=\"1\" name=\"cubic\">\n"
    "  <connect from=\"cube.y\" to=\"sum.u2\"/>\n"
    "  <log signal=\"sum.y\" name=\"y\"/>\n"
    "  <block name=\"cube\" type=\"Fcn\"><param name=\"expr\" value=\"0.5*u^3\"/></block>\n"
    "  <connect from=\"sum.y\" to=\"cube.u\"/>\n"
    "  <block name=\"sum\" type=\"Sum\"><param name=\"signs\" value=\"+-\"/></block>\n"
    "  <connect from=\"src.y\" to=\"sum.u1\"/>\n"
    "  <connect from=\"sum.y\" to=\"acc.u\"/>\n"
    "  <block name=\"src\" type=\"Sine\"/>\n"
    "  <block name=\"acc\" type=\"Integrator\"/>\n"
    "  <simulation stop_time=\"10\" solver=\"dopri5\" rtol=\"1e-8\" atol=\"1e-10\" step=\"1e-2\""
    " output_step=\"0.05\" loop_rtol=\"1e-13\" loop_atol=\"1e-14\"/>\n"
    "</diagram>\n";

static double cubic_root(double t)
{
    double y = 0, s = sin(t);
    for (int i = 0; i < 100; i++) {
        double f = 0.5 * y * y * y + y - s, d = 1.5 * y * y + 1;
        y -= f / d;
        if (fabs(f) < 1e-16) {
            break;
        }
    }
    return y;
}

static void test_cubic(void)
{
    static const char *const solvers[] = {"euler", "heun", "rk4", "dopri5", "bdf", "adams"};
    table base;
    for (size_t s = 0; s < sizeof solvers / sizeof solvers[0]; s++) {
        table tb;
        lb_sim_stats stats;
        char err[1024];
        double worst = 0;
        int loops = 0;
        CHECK(run_xml(cubic_xml, solvers[s], &tb, &stats, err, sizeof err, &loops) == LB_OK);
        CHECK(loops == 1);
        CHECK(tb.rows == 201);
        for (int r = 0; r < tb.rows; r++) {
            worst = fmax(worst, fabs(at(&tb, r, 0) - cubic_root(tb.t[r])));
        }
        printf("cubic loop with %s: max error vs Newton reference %.3g; %ld solves, %.2f "
               "iterations on average, %ld at most\n",
               solvers[s], worst, stats.loop_solves,
               stats.loop_solves ? (double)stats.loop_iters / (double)stats.loop_solves : 0.0,
               stats.loop_iters_max);
        CHECK(worst < 1e-10);
        if (s == 3) {
            base = tb;
        } else {
            tbl_free(&tb);
        }
    }
    {
        table sh;
        double worst = 0;
        CHECK(run_xml(cubic_shuffled_xml, "dopri5", &sh, NULL, NULL, 0, NULL) == LB_OK);
        CHECK(sh.rows == base.rows);
        for (int r = 0; r < sh.rows && r < base.rows; r++) {
            worst = fmax(worst, fabs(at(&sh, r, 0) - at(&base, r, 0)));
        }
        printf("shuffled file: max difference %.3g\n", worst);
        CHECK(worst <= 1e-12);
        tbl_free(&sh);
    }
    tbl_free(&base);
}

/* y^3 + y - c = 0 has one real root (Cardano): y = cbrt(c/2 + d) + cbrt(c/2 - d),
 * d = sqrt(c^2/4 + 1/27). */
static double cardano_root(double c)
{
    double d = sqrt(c * c / 4 + 1.0 / 27.0);
    return cbrt(c / 2 + d) + cbrt(c / 2 - d);
}

/* Issue 9: y = 1 - y^3 as one Fcn fed back to itself, started from 0, did not converge (the
 * stale Jacobian cycled between 0 and 1). Here driven by 0.5 sin t so every solver solves it
 * at every stage, checked against Cardano's formula at every row. */
static void test_self_loop(void)
{
    static const char *const solvers[] = {"euler", "heun", "rk4", "dopri5", "bdf", "adams"};
    const char *xml =
        "<diagram schema=\"1\" name=\"self\">\n"
        "  <simulation stop_time=\"5\" step=\"1e-2\" output_step=\"0.05\"/>\n"
        "  <block name=\"f\" type=\"Fcn\"><param name=\"expr\" value=\"1 - u^3 + 0.5*sin(t)\"/>"
        "</block>\n"
        "  <connect from=\"f.y\" to=\"f.u\"/>\n"
        "  <block name=\"acc\" type=\"Integrator\"/>\n"
        "  <connect from=\"f.y\" to=\"acc.u\"/>\n"
        "  <log signal=\"f.y\" name=\"y\"/>\n"
        "</diagram>\n";
    for (size_t s = 0; s < sizeof solvers / sizeof solvers[0]; s++) {
        table tb;
        lb_sim_stats stats;
        char err[1024];
        double worst = 0;
        int loops = 0;
        CHECK(run_xml(xml, solvers[s], &tb, &stats, err, sizeof err, &loops) == LB_OK);
        if (err[0]) {
            fprintf(stderr, "%s\n", err);
        }
        CHECK(loops == 1);
        CHECK(tb.rows == 101);
        for (int r = 0; r < tb.rows; r++) {
            worst = fmax(worst, fabs(at(&tb, r, 0) - cardano_root(1 + 0.5 * sin(tb.t[r]))));
        }
        printf("y = 1 - y^3 + 0.5 sin t, one Fcn fed back to itself, with %s: max error vs "
               "Cardano %.3g; %ld solves, %.2f iterations on average, %ld at most (the first, "
               "from 0)\n",
               solvers[s], worst, stats.loop_solves,
               stats.loop_solves ? (double)stats.loop_iters / (double)stats.loop_solves : 0.0,
               stats.loop_iters_max);
        /* The loop tolerance is on the tear residual, |F| <= 1e-12 + 1e-10 |y| (y < 1.2); the
         * logged g(z) is within |F| |g'| / |1 - g'| < |F| of the root, g' = -3 z^2. */
        CHECK(worst < 1.3e-10);
        tbl_free(&tb);
    }
}

/* A LoopGuess on a vector loop y = y.^3 (a Product of its input three times): the tear is the
 * LoopGuess output, and each element goes to the root its guess leads to. */
static void test_vector_guess(void)
{
    static const struct {
        const char *guess;
        double want[3];
    } cases[] = {
        {"[0.9 -0.9 0.2]", {1, -1, 0}},
        {"0.9", {1, 1, 1}},
        {"-2", {-1, -1, -1}},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        char xml[2048];
        table tb;
        char err[1024];
        int loops = 0;
        snprintf(xml, sizeof xml,
                 "<diagram schema=\"1\" name=\"vguess\">\n"
                 "  <simulation stop_time=\"1\" solver=\"rk4\" step=\"0.5\"/>\n"
                 "  <block name=\"zero\" type=\"Constant\"><param name=\"value\" "
                 "value=\"[0 0 0]\"/></block>\n"
                 "  <block name=\"s\" type=\"Sum\"/>\n"
                 "  <block name=\"p\" type=\"Product\"><param name=\"ops\" value=\"***\"/>"
                 "</block>\n"
                 "  <block name=\"start\" type=\"LoopGuess\"><param name=\"guess\" "
                 "value=\"%s\"/></block>\n"
                 "  <connect from=\"zero.y\" to=\"s.u1\"/>\n"
                 "  <connect from=\"p.y\" to=\"s.u2\"/>\n"
                 "  <connect from=\"s.y\" to=\"start.u\"/>\n"
                 "  <connect from=\"start.y\" to=\"p.u1 p.u2 p.u3\"/>\n"
                 "  <log signal=\"start.y\"/>\n"
                 "</diagram>\n",
                 cases[c].guess);
        CHECK(run_xml(xml, NULL, &tb, NULL, err, sizeof err, &loops) == LB_OK);
        if (err[0]) {
            fprintf(stderr, "%s\n", err);
        }
        CHECK(loops == 1);
        CHECK(tb.rows == 3);
        for (int r = 0; r < tb.rows; r++) {
            for (int i = 0; i < 3; i++) {
                CHECK_NEAR(at(&tb, r, i), cases[c].want[i], 1e-9);
            }
        }
        printf("y = y.^3 with guess %s: [%g %g %g]\n", cases[c].guess, at(&tb, 0, 0), at(&tb, 0, 1),
               at(&tb, 0, 2));
        tbl_free(&tb);
    }
}

/* ---- the solver alone (solver/newton.c): which stage solves what ------------------------- */

typedef struct probe {
    int which;
    double last[2]; /* the point of the last residual call */
} probe;

/* The residuals F = g(z) - z of the diagrams in tests/loops/, and two without a root. */
static int probe_resid(void *user, const double *z, double *F)
{
    probe *p = user;
    double x = z[0], y = p->which >= 5 ? z[1] : 0; /* cases 5 on have two unknowns */
    switch (p->which) {
    case 0:
        F[0] = 1 - x * x * x - x;
        break; /* y = 1 - y^3 */
    case 1:
        F[0] = atan(5 * (2 - x));
        break; /* y = y + atan(5 (2 - y)) */
    case 2:
        F[0] = 2 * x - x * x * x - 2;
        break; /* y = 3 y - y^3 - 2 */
    case 3:
        F[0] = 8 - x * x * x;
        break; /* y = y + 8 - y^3 */
    case 4:
        F[0] = x * x - x + 1;
        break; /* y = y^2 + 1: no real root */
    case 5:    /* y1^3 + y2^3 = 9, y1 - y2 = 1 */
        F[0] = 9 - x * x * x - y * y * y;
        F[1] = x - y - 1;
        break;
    case 6: /* y1^2 + y2^2 = 4, y2 = 1 - e^y1 */
        F[0] = 4 - x * x - y * y;
        F[1] = 1 - exp(x) - y;
        break;
    default: /* y1^2 + y2^2 + 1 = 0: no root */
        F[0] = x * x + y * y + 1;
        F[1] = x;
        break;
    }
    p->last[0] = x;
    p->last[1] = p->which >= 5 ? y : 0;
    return 0;
}

static void test_solver_stages(void)
{
    static const struct {
        int which, n;
        double root[2];
        int fallback; /* expected: 0 Newton alone, 1 the fallback, -1 no solution */
        const char *name;
    } cases[] = {
        {0, 1, {0.68232780382801932737, 0}, 0, "y = 1 - y^3"},
        {1, 1, {2, 0}, 0, "y = y + atan(5 (2 - y))"},
        {2, 1, {-1.7692923542386314, 0}, 1, "y = 3y - y^3 - 2"},
        {3, 1, {2, 0}, 1, "y = y + 8 - y^3"},
        {4, 1, {0, 0}, -1, "y = y^2 + 1"},
        {5, 2, {2, 1}, 1, "y1^3 + y2^3 = 9, y1 - y2 = 1"},
        /* fsolve from (-2, 1): tests/ref_loops.py, vector_saddle.xml */
        {6, 2, {-1.81626406882515, 0.837367799891248}, 1, "y1^2 + y2^2 = 4, y2 = 1 - e^y1"},
        {7, 2, {0, 0}, -1, "y1^2 + y2^2 + 1 = 0, y2 = y1 + y2"},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        lb_newton *nw = lb__newton_create(NULL, cases[c].n);
        probe p = {cases[c].which, {0, 0}};
        double z[2] = {0, 0};
        lb_newton_result res;
        int rc = lb__newton_solve(nw, probe_resid, &p, z, 1e-10, 1e-12, 50, &res);
        printf("solver: %s from 0: rc %d, %s, %d iterations, %d evaluations, z = (%.17g, %.17g)"
               "%s%s\n",
               cases[c].name, rc, res.fallback ? "with the fallback" : "Newton alone", res.iters,
               res.evals, z[0], z[1], res.why ? ": " : "", res.why ? res.why : "");
        /* The loop's blocks must be left evaluated at the returned point. */
        CHECK(p.last[0] == z[0] && p.last[1] == (cases[c].n == 2 ? z[1] : 0));
        if (cases[c].fallback < 0) {
            CHECK(rc == 1);
            CHECK(res.fallback == 1);
            CHECK(res.why != NULL && res.newton_why != NULL);
            CHECK(res.residual > 1);
            CHECK(z[0] == res.best[0]);
        } else {
            CHECK(rc == 0);
            CHECK(res.fallback == cases[c].fallback);
            for (int i = 0; i < cases[c].n; i++) {
                CHECK_NEAR(z[i], cases[c].root[i], 1e-9);
            }
        }
        lb__newton_destroy(nw);
    }
}

/* Loops inside a subsystem, through two subsystems, two independent loops, a vector loop. */
static void test_shapes(void)
{
    const char *xml =
        "<diagram schema=\"1\" name=\"shapes\">\n"
        "  <simulation stop_time=\"1\" solver=\"rk4\" step=\"0.1\" output_step=\"0.5\"/>\n"
        "  <block name=\"one\" type=\"Constant\"/>\n"
        /* inside a subsystem: y = 1 - 3 y -> 0.25 */
        "  <subsystem name=\"inner\">\n"
        "    <inport name=\"u\"/><outport name=\"y\"/>\n"
        "    <block name=\"s\" type=\"Sum\"><param name=\"signs\" value=\"+-\"/></block>\n"
        "    <block name=\"k\" type=\"Gain\"><param name=\"K\" value=\"3\"/></block>\n"
        "    <connect from=\"u\" to=\"s.u1\"/><connect from=\"s.y\" to=\"k.u y\"/>\n"
        "    <connect from=\"k.y\" to=\"s.u2\"/>\n"
        "  </subsystem>\n"
        "  <connect from=\"one.y\" to=\"inner.u\"/>\n"
        /* through two subsystems: a = 1 - b, b = 4 a -> a = 0.2 */
        "  <subsystem name=\"left\">\n"
        "    <inport name=\"fb\"/><outport name=\"a\"/>\n"
        "    <block name=\"s\" type=\"Sum\"><param name=\"signs\" value=\"+-\"/></block>\n"
        "    <block name=\"c\" type=\"Constant\"/>\n"
        "    <connect from=\"c.y\" to=\"s.u1\"/><connect from=\"fb\" to=\"s.u2\"/>\n"
        "    <connect from=\"s.y\" to=\"a\"/>\n"
        "  </subsystem>\n"
        "  <subsystem name=\"right\">\n"
        "    <inport name=\"a\"/><outport name=\"b\"/>\n"
        "    <block name=\"g\" type=\"Gain\"><param name=\"K\" value=\"4\"/></block>\n"
        "    <connect from=\"a\" to=\"g.u\"/><connect from=\"g.y\" to=\"b\"/>\n"
        "  </subsystem>\n"
        "  <connect from=\"left.a\" to=\"right.a\"/><connect from=\"right.b\" to=\"left.fb\"/>\n"
        /* a vector loop: y = u - K y with K = [1 2; 0 1], u = [1 2] -> (I + K) y = u */
        "  <block name=\"u\" type=\"Constant\"><param name=\"value\" value=\"[1 2]\"/></block>\n"
        "  <block name=\"vs\" type=\"Sum\"><param name=\"signs\" value=\"+-\"/></block>\n"
        "  <block name=\"vk\" type=\"Gain\"><param name=\"K\" value=\"[1 2; 0 1]\"/></block>\n"
        "  <connect from=\"u.y\" to=\"vs.u1\"/><connect from=\"vs.y\" to=\"vk.u\"/>\n"
        "  <connect from=\"vk.y\" to=\"vs.u2\"/>\n"
        "  <log signal=\"inner.y\"/><log signal=\"left.a\"/><log signal=\"vs.y\"/>\n"
        "</diagram>\n";
    table tb;
    char err[1024];
    int loops = 0;
    CHECK(run_xml(xml, NULL, &tb, NULL, err, sizeof err, &loops) == LB_OK);
    if (err[0]) {
        fprintf(stderr, "%s\n", err);
    }
    CHECK(loops == 3);
    CHECK(tb.rows == 3);
    for (int r = 0; r < tb.rows; r++) {
        /* (I + K) = [2 2; 0 2]: y2 = 1, y1 = (1 - 2) / 2 = -0.5 */
        CHECK_NEAR(at(&tb, r, 0), 0.25, 1e-12);
        CHECK_NEAR(at(&tb, r, 1), 0.2, 1e-12);
        CHECK_NEAR(at(&tb, r, 2), -0.5, 1e-12);
        CHECK_NEAR(at(&tb, r, 3), 1.0, 1e-12);
    }
    tbl_free(&tb);
}

/* y = y + 1 has no solution: the error names the loop, what was tried, its best residual, the
 * last iterate and what to try. */
static void test_no_solution(void)
{
    const char *xml = "<diagram schema=\"1\" name=\"bad\">\n"
                      "  <simulation stop_time=\"1\" solver=\"rk4\" step=\"0.1\"/>\n"
                      "  <block name=\"one\" type=\"Constant\"/>\n"
                      "  <block name=\"s\" type=\"Sum\"/>\n"
                      "  <connect from=\"one.y\" to=\"s.u1\"/><connect from=\"s.y\" to=\"s.u2\"/>\n"
                      "</diagram>\n";
    table tb;
    char err[1024];
    lb_status st = run_xml(xml, NULL, &tb, NULL, err, sizeof err, NULL);
    printf("no solution: %s\n", err);
    CHECK(st == LB_ERR_SOLVER);
    CHECK(strstr(err, "algebraic loop failed at t = 0") != NULL);
    CHECK(strstr(err, "s.y -> s.u2 (-> s.y)") != NULL);
    CHECK(strstr(err, "no solution found (Newton: the loop's Jacobian is singular; then "
                      "bracketing: no sign change") != NULL);
    CHECK(strstr(err, "best scaled residual") != NULL);
    CHECK(strstr(err, "last iterate s.y = ") != NULL);
    CHECK(strstr(err, "try a LoopGuess block") != NULL);
    tbl_free(&tb);
}

/* A guess of the wrong width is bad input, named at the block. */
static void test_guess_width(void)
{
    const char *xml =
        "<diagram schema=\"1\" name=\"bad\">\n"
        "  <simulation stop_time=\"1\" solver=\"rk4\" step=\"0.1\"/>\n"
        "  <block name=\"c\" type=\"Constant\"><param name=\"value\" value=\"[1 2 3]\"/>"
        "</block>\n"
        "  <block name=\"start\" type=\"LoopGuess\"><param name=\"guess\" value=\"[1 2]\"/>"
        "</block>\n"
        "  <connect from=\"c.y\" to=\"start.u\"/>\n"
        "</diagram>\n";
    table tb;
    char err[1024];
    CHECK(run_xml(xml, NULL, &tb, NULL, err, sizeof err, NULL) == LB_ERR_MODEL);
    printf("guess width: %s\n", err);
    CHECK(strstr(err, "loop.xml:4:3: error: block 'start' (LoopGuess): parameter 'guess' has 2 "
                      "values but the input has width 3") != NULL);
    tbl_free(&tb);
}

static void test_refused(void)
{
    char xml[4096];
    table tb;
    char err[1024];
    const char *at_sim = strstr(cubic_xml, "<simulation ");
    snprintf(xml, sizeof xml, "%.*s<simulation algebraic_loops=\"error\" %s",
             (int)(at_sim - cubic_xml), cubic_xml, at_sim + strlen("<simulation "));
    CHECK(run_xml(xml, NULL, &tb, NULL, err, sizeof err, NULL) == LB_ERR_MODEL);
    printf("refused: %s\n", err);
    CHECK(strstr(err, "algebraic loop: sum.y -> cube.u (-> cube.y), cube.y -> sum.u2 (-> sum.y)") !=
          NULL);
    tbl_free(&tb);
}

int main(void)
{
    test_solver_stages();
    test_cubic();
    test_self_loop();
    test_vector_guess();
    test_shapes();
    test_no_solution();
    test_guess_width();
    test_refused();
    return lb_test_report("test_loops");
}
