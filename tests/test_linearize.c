/*
 * The linearizer against models assembled by hand:
 *  - a feedback loop of linear blocks (Sum, Gain, TransferFcn, StateSpace): closed-loop
 *    eigenvalues and transfer function equal the hand-assembled ones (1e-9);
 *  - a nonlinear pendulum (Fcn with sin) at a stored instant of a trajectory file: its analytic
 *    Jacobian (1e-7);
 *  - a plant whose coefficient comes from a TimeTable: the frozen-time models at three
 *    instants (one simulation);
 *  - a loop transfer K/(s(s+1)(s+2)) through an opening: the gain margin 6/K at sqrt(2) rad/s;
 *  - a TransportDelay as a second-order Pade approximant;
 *  - an input point on a Constant's signal, through a Gain that runs at the constant rate
 *    because its input is constant: B = K (it was silently 0), and C, D through the Gain as
 *    an output point.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "limber/linearize.h"
#include "testlib.h"

typedef struct model {
    lb_context *ctx;
    lb_model *m;
    lb_system *sys;
} model;

static int open_xml(model *md, const char *xml)
{
    lb_diag d;
    lb_diag_clear(&d);
    md->ctx = lb_context_create(NULL);
    md->m = NULL;
    md->sys = NULL;
    if (lb_model_load_string(md->ctx, xml, strlen(xml), LB_FORMAT_XML, "lin.xml", &md->m, &d) !=
            LB_OK ||
        lb_system_compile(md->ctx, md->m, &md->sys, &d) != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "%s\n", buf);
        return 0;
    }
    return 1;
}

static void close_model(model *md)
{
    lb_system_destroy(md->sys);
    lb_model_destroy(md->m);
    lb_context_destroy(md->ctx);
}

static lb_lti_set *linearize(model *md, const double *t, int nt, const char *in, const char *out,
                             const char *open, const char *traj)
{
    lb_lin_options o;
    lb_lti_set *set = NULL;
    lb_diag d;
    const char *ins[1] = {in}, *outs[1] = {out}, *opens[1] = {open};
    lb_lin_options_init(&o);
    lb_diag_clear(&d);
    o.times = t;
    o.n_times = nt;
    o.inputs = ins;
    o.n_inputs = 1;
    o.outputs = outs;
    o.n_outputs = 1;
    o.open = open ? opens : NULL;
    o.n_open = open ? 1 : 0;
    o.trajectory = traj;
    if (lb_system_linearize(md->sys, &o, &set, &d) != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "%s\n", buf);
        return NULL;
    }
    return set;
}

static const char *method_of(const lb_lti *m, const char *block)
{
    for (int i = 0; i < m->n_methods; i++) {
        if (strcmp(m->method_blocks[i], block) == 0) {
            return m->method_names[i];
        }
    }
    return "";
}

static int cmp_re(const void *a, const void *b)
{
    const double *x = a, *y = b;
    return x[0] < y[0] ? -1 : x[0] > y[0] ? 1 : (x[1] < y[1] ? -1 : x[1] > y[1]);
}

static void test_linear_loop(void)
{
    const char *xml =
        "<diagram schema=\"1\" name=\"loop\">\n"
        "  <parameters><param name=\"K\" value=\"3\"/></parameters>\n"
        "  <simulation stop_time=\"2\" solver=\"rk4\" step=\"1e-3\"/>\n"
        "  <block name=\"ref\" type=\"Step\"/>\n"
        "  <block name=\"sum\" type=\"Sum\"><param name=\"signs\" value=\"+-\"/></block>\n"
        "  <block name=\"k\" type=\"Gain\"><param name=\"K\" value=\"K\"/></block>\n"
        "  <block name=\"lag\" type=\"TransferFcn\"><param name=\"den\" value=\"[1 1]\"/></block>\n"
        "  <block name=\"plant\" type=\"StateSpace\">\n"
        "    <param name=\"A\" value=\"[0 1; -2 -3]\"/><param name=\"B\" value=\"[0; 1]\"/>\n"
        "    <param name=\"C\" value=\"[1 0]\"/><param name=\"D\" value=\"0\"/>\n"
        "  </block>\n"
        "  <connect from=\"ref.y\" to=\"sum.u1\"/><connect from=\"sum.y\" to=\"k.u\"/>\n"
        "  <connect from=\"k.y\" to=\"lag.u\"/><connect from=\"lag.y\" to=\"plant.u\"/>\n"
        "  <connect from=\"plant.y\" to=\"sum.u2\"/>\n"
        "</diagram>\n";
    /* Input added at sum.y, output plant.y: G = K T P / (1 + K T P), T = 1/(s+1),
     * P = 1/(s^2+3s+2): den s^3 + 4 s^2 + 5 s + 2 + K, num K. */
    const double K = 3, den[4] = {1, 4, 5, 2 + K};
    model md;
    double t = 1.0, num_got[8], den_got[8], re[8], im[8], er[8][2], gr[8][2];
    lb_lti_set *set;
    lb_diag d;
    lb_diag_clear(&d);
    CHECK(open_xml(&md, xml));
    set = linearize(&md, &t, 1, "sum.y", "plant.y", NULL, NULL);
    CHECK(set != NULL && set->n == 1);
    if (!set) {
        close_model(&md);
        return;
    }
    CHECK(set->models[0]->n == 3);
    CHECK(lb_lti_tf(set->models[0], 0, 0, num_got, den_got, &d) == LB_OK);
    for (int i = 0; i < 4; i++) {
        CHECK_NEAR(den_got[i], den[i], 1e-9);
    }
    CHECK_NEAR(num_got[3], K, 1e-9);
    CHECK_NEAR(num_got[1], 0.0, 1e-9);
    CHECK_NEAR(num_got[2], 0.0, 1e-9);
    /* Eigenvalues against the hand-assembled closed loop x = [lag, plant1, plant2]:
     * lag' = -lag + K (r - plant1), plant1' = plant2, plant2' = -2 plant1 - 3 plant2 + lag. */
    {
        lb_lti *h = lb_lti_model_create(NULL, 3, 1, 1);
        const double A[9] = {-1, -K, 0, 0, 0, 1, 1, -2, -3};
        memcpy(h->A, A, sizeof A);
        CHECK(lb_lti_poles(h, re, im, &d) == LB_OK);
        for (int i = 0; i < 3; i++) {
            er[i][0] = re[i];
            er[i][1] = im[i];
        }
        CHECK(lb_lti_poles(set->models[0], re, im, &d) == LB_OK);
        for (int i = 0; i < 3; i++) {
            gr[i][0] = re[i];
            gr[i][1] = im[i];
        }
        qsort(er, 3, sizeof er[0], cmp_re);
        qsort(gr, 3, sizeof gr[0], cmp_re);
        for (int i = 0; i < 3; i++) {
            CHECK_NEAR(gr[i][0], er[i][0], 1e-9);
            CHECK_NEAR(gr[i][1], er[i][1], 1e-9);
        }
        lb_lti_model_destroy(h);
    }
    for (int i = 0; i < 4; i++) {
        static const char *const blocks[] = {"sum", "k", "lag", "plant"};
        CHECK(strcmp(method_of(set->models[0], blocks[i]), "exact") == 0);
    }
    lb_lti_set_destroy(set);
    close_model(&md);
}

static int store(void *user, const lb_snapshot *s)
{
    lb_diag d;
    lb_diag_clear(&d);
    return lb_trajectory_append(user, s, &d) == LB_OK ? 0 : -1;
}

/* theta'' = -(g/L) sin theta - c theta': A(T) = [0 1; -(g/L) cos theta(T), -c]. */
static void test_pendulum(void)
{
    const char *xml =
        "<diagram schema=\"1\" name=\"pendulum\">\n"
        "  <simulation stop_time=\"3\" solver=\"rk4\" step=\"1e-3\"/>\n"
        "  <block name=\"torque\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>\n"
        "  <block name=\"acc\" type=\"Fcn\">\n"
        "    <param name=\"expr\" value=\"-9.81/2*sin(u1) - 0.3*u2 + u3\"/>\n"
        "    <param name=\"inputs\" value=\"3\"/>\n"
        "  </block>\n"
        "  <block name=\"rate\" type=\"Integrator\"/>\n"
        "  <block name=\"angle\" type=\"Integrator\"><param name=\"x0\" value=\"1.2\"/></block>\n"
        "  <connect from=\"angle.y\" to=\"acc.u1\"/><connect from=\"rate.y\" to=\"acc.u2\"/>\n"
        "  <connect from=\"torque.y\" to=\"acc.u3\"/><connect from=\"acc.y\" to=\"rate.u\"/>\n"
        "  <connect from=\"rate.y\" to=\"angle.u\"/>\n"
        "</diagram>\n";
    model md;
    lb_sim_options so;
    lb_trajectory *tr = NULL;
    lb_diag d;
    lb_lti_set *set;
    double at = 1.7;
    const char *path = "test_linearize.lbt";
    CHECK(open_xml(&md, xml));
    lb_diag_clear(&d);
    CHECK(lb_trajectory_create(md.sys, path, &tr, &d) == LB_OK);
    lb_sim_options_init(&so);
    so.snapshot_every = 0.1;
    so.snapshot_user = tr;
    so.on_snapshot = store; /* every 0.1 s into the file */
    CHECK(lb_system_simulate(md.sys, &so, NULL, NULL, &d) == LB_OK);
    CHECK(lb_trajectory_close(tr, &d) == LB_OK);
    set = linearize(&md, &at, 1, "torque.y", "angle.y", NULL, path);
    CHECK(set != NULL);
    if (set) {
        const lb_lti *m = set->models[0];
        /* The states: rate.x1 (theta') and angle.x1 (theta), in block order. */
        int ir = strcmp(m->states[0], "rate.x1") == 0 ? 0 : 1, ia = 1 - ir;
        double theta = m->x0[ia];
        CHECK(m->n == 2);
        CHECK_NEAR(m->A[ir * 2 + ia], -9.81 / 2 * cos(theta), 1e-7);
        CHECK_NEAR(m->A[ir * 2 + ir], -0.3, 1e-7);
        CHECK_NEAR(m->A[ia * 2 + ir], 1.0, 1e-7);
        CHECK_NEAR(m->A[ia * 2 + ia], 0.0, 1e-7);
        CHECK_NEAR(m->B[ir], 1.0, 1e-7);
        CHECK_NEAR(m->t, 1.7, 1e-12);
        printf("pendulum at t = 1.7: theta = %.6f, A21 = %.9f (analytic %.9f)\n", theta,
               m->A[ir * 2 + ia], -9.81 / 2 * cos(theta));
        lb_lti_set_destroy(set);
    }
    /* An instant that is not stored is refused. */
    at = 1.75;
    CHECK(linearize(&md, &at, 1, "torque.y", "angle.y", NULL, path) == NULL);
    remove(path);
    close_model(&md);
}

/* x' = -a(t) x + u with a(t) from a TimeTable: A(T) = -a(T) at each instant. */
static void test_time_varying(void)
{
    const char *xml =
        "<diagram schema=\"1\" name=\"tv\">\n"
        "  <simulation stop_time=\"4\" solver=\"dopri5\"/>\n"
        "  <block name=\"u\" type=\"Step\"/>\n"
        "  <block name=\"a\" type=\"TimeTable\">\n"
        "    <param name=\"times\" value=\"[0 1 2 3 4]\"/>\n"
        "    <param name=\"values\" value=\"[1 2 4 3 5]\"/>\n"
        "  </block>\n"
        "  <block name=\"ax\" type=\"Product\"/>\n"
        "  <block name=\"sum\" type=\"Sum\"><param name=\"signs\" value=\"+-\"/></block>\n"
        "  <block name=\"x\" type=\"Integrator\"/>\n"
        "  <connect from=\"a.y\" to=\"ax.u1\"/><connect from=\"x.y\" to=\"ax.u2\"/>\n"
        "  <connect from=\"u.y\" to=\"sum.u1\"/><connect from=\"ax.y\" to=\"sum.u2\"/>\n"
        "  <connect from=\"sum.y\" to=\"x.u\"/>\n"
        "</diagram>\n";
    const double at[3] = {0.5, 1.5, 3.25}, a[3] = {1.5, 3.0, 3.5};
    model md;
    lb_lti_set *set;
    CHECK(open_xml(&md, xml));
    set = linearize(&md, at, 3, "u.y", "x.y", NULL, NULL);
    CHECK(set != NULL && set->n == 3);
    for (int k = 0; set && k < 3; k++) {
        CHECK_NEAR(set->models[k]->t, at[k], 1e-12);
        CHECK_NEAR(set->models[k]->A[0], -a[k], 1e-7);
        CHECK_NEAR(set->models[k]->B[0], 1.0, 1e-7);
        CHECK_NEAR(set->models[k]->C[0], 1.0, 1e-12);
    }
    lb_lti_set_destroy(set);
    close_model(&md);
}

/* L(s) = K / (s (s + 1) (s + 2)) around a unit feedback loop, opened at the controller output:
 * the returning signal is -L u, the phase crosses -180 deg at sqrt(2) rad/s, GM = 6 / K. */
static void test_loop_margin(void)
{
    const char *xml =
        "<diagram schema=\"1\" name=\"margins\">\n"
        "  <simulation stop_time=\"1\" solver=\"rk4\" step=\"1e-3\"/>\n"
        "  <block name=\"ref\" type=\"Constant\"><param name=\"value\" value=\"0\"/></block>\n"
        "  <block name=\"err\" type=\"Sum\"><param name=\"signs\" value=\"+-\"/></block>\n"
        "  <block name=\"ctrl\" type=\"Gain\"><param name=\"K\" value=\"2\"/></block>\n"
        "  <block name=\"plant\" type=\"ZeroPole\">\n"
        "    <param name=\"poles\" value=\"[0 -1 -2]\"/><param name=\"gain\" value=\"1\"/>\n"
        "  </block>\n"
        "  <connect from=\"ref.y\" to=\"err.u1\"/><connect from=\"err.y\" to=\"ctrl.u\"/>\n"
        "  <connect from=\"ctrl.y\" to=\"plant.u\"/><connect from=\"plant.y\" to=\"err.u2\"/>\n"
        "</diagram>\n";
    model md;
    double t = 0.5, g_re, g_im;
    lb_lti_set *set;
    lb_diag d;
    lb_diag_clear(&d);
    CHECK(open_xml(&md, xml));
    set = linearize(&md, &t, 1, "ctrl.y", "ctrl.y", "ctrl.y", NULL);
    CHECK(set != NULL);
    if (set) {
        /* -L(j sqrt 2) = -K / (j w (j w + 1)(j w + 2)) = K / 6 (real, positive). */
        CHECK(lb_lti_eval(set->models[0], 0, 0, 0.0, sqrt(2.0), &g_re, &g_im, &d) == LB_OK);
        CHECK_NEAR(g_re, 2.0 / 6.0, 1e-9);
        CHECK_NEAR(g_im, 0.0, 1e-9);
        lb_lti_set_destroy(set);
    }
    close_model(&md);
}

static void test_delay_pade(void)
{
    const char *xml = "<diagram schema=\"1\" name=\"delay\">\n"
                      "  <simulation stop_time=\"1\" solver=\"rk4\" step=\"1e-3\"/>\n"
                      "  <block name=\"u\" type=\"Step\"/>\n"
                      "  <block name=\"d\" type=\"TransportDelay\"><param name=\"delay\" "
                      "value=\"0.3\"/></block>\n"
                      "  <connect from=\"u.y\" to=\"d.u\"/>\n"
                      "</diagram>\n";
    model md;
    double t = 0.5, num[4], den[4];
    const double tau = 0.3;
    lb_lti_set *set;
    lb_diag d;
    lb_diag_clear(&d);
    CHECK(open_xml(&md, xml));
    set = linearize(&md, &t, 1, "u.y", "d.y", NULL, NULL);
    CHECK(set != NULL);
    if (set) {
        /* (1 - tau s/2 + (tau s)^2/12) / (1 + tau s/2 + (tau s)^2/12), normalized. */
        CHECK(set->models[0]->n == 2);
        CHECK(lb_lti_tf(set->models[0], 0, 0, num, den, &d) == LB_OK);
        CHECK_NEAR(den[0], 1.0, 1e-12);
        CHECK_NEAR(den[1], 6.0 / tau, 1e-9);
        CHECK_NEAR(den[2], 12.0 / (tau * tau), 1e-9);
        CHECK_NEAR(num[0], 1.0, 1e-9);
        CHECK_NEAR(num[1], -6.0 / tau, 1e-9);
        CHECK_NEAR(num[2], 12.0 / (tau * tau), 1e-9);
        CHECK(strcmp(method_of(set->models[0], "d"), "pade") == 0);
        lb_lti_set_destroy(set);
    }
    close_model(&md);
}

static void test_constant_rate_path(void)
{
    /* c (Constant) -> k (Gain 3, constant rate: its only input is constant) -> p = 1/(s+1).
     * By hand: x' = -x + 3 u, y = x with u added to c.y, so A = -1, B = 3, C = 1, D = 0; and
     * from u to k.y, C = 0, D = 3. */
    const char *xml = "<diagram schema=\"1\" name=\"const\">\n"
                      "  <simulation stop_time=\"1\" solver=\"dopri5\"/>\n"
                      "  <block name=\"c\" type=\"Constant\"><param name=\"value\" "
                      "value=\"2\"/></block>\n"
                      "  <block name=\"k\" type=\"Gain\"><param name=\"K\" value=\"3\"/></block>\n"
                      "  <block name=\"p\" type=\"TransferFcn\"><param name=\"num\" value=\"1\"/>"
                      "<param name=\"den\" value=\"[1 1]\"/></block>\n"
                      "  <connect from=\"c.y\" to=\"k.u\"/>\n"
                      "  <connect from=\"k.y\" to=\"p.u\"/>\n"
                      "</diagram>\n";
    model md;
    double t = 0.5;
    lb_lti_set *set;
    CHECK(open_xml(&md, xml));
    set = linearize(&md, &t, 1, "c.y", "p.y", NULL, NULL);
    CHECK(set != NULL);
    if (set) {
        const lb_lti *m = set->models[0];
        CHECK(m->n == 1 && m->m == 1 && m->p == 1);
        CHECK_NEAR(m->A[0], -1.0, 1e-12);
        CHECK_NEAR(m->B[0], 3.0, 1e-12);
        CHECK_NEAR(m->C[0], 1.0, 1e-12);
        CHECK_NEAR(m->D[0], 0.0, 1e-12);
        CHECK(strcmp(method_of(m, "k"), "exact") == 0);
        lb_lti_set_destroy(set);
    }
    set = linearize(&md, &t, 1, "c.y", "k.y", NULL, NULL);
    CHECK(set != NULL);
    if (set) {
        CHECK_NEAR(set->models[0]->D[0], 3.0, 1e-12);
        CHECK_NEAR(set->models[0]->C[0], 0.0, 1e-12);
        lb_lti_set_destroy(set);
    }
    close_model(&md);
}

int main(void)
{
    test_linear_loop();
    test_pendulum();
    test_time_varying();
    test_loop_margin();
    test_delay_pade();
    test_constant_rate_path();
    return lb_test_report("test_linearize");
}
