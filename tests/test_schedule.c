/*
 * The compiled schedule (engine/core/schedule.c) and the packed kernels of TransferFcn, Gain
 * and Sum ("lb.packed"), checked against the blocks' own callbacks:
 *  - the same diagram built from "plain." copies of the three types, which offer everything but
 *    "lb.packed" and so run through the ordinary calls, gives the same numbers (== on every
 *    value of every row) as the built-ins through the kernels, for rk4 and dopri5;
 *  - the numbers do not depend on the names: the diagram with its names along the data flow,
 *    against it, and written in a shuffled order gives the same rows;
 *  - the diagram mixes what the schedule distinguishes: strictly proper sections of orders 1,
 *    2 and 3 in series (hoisted groups, one reading the other), a section with feedthrough, a
 *    cycle of sections closed through a Sum (a group whose derivatives must wait), Gains and a
 *    three-input Sum in place; and long chains of second-order sections (the vector kernels).
 * And StateSpace's two new paths against the exact zero-order-hold step response of the same
 * model (lb_lti_step, scaling and squaring): a dense 24-state A (four partial sums per row) and
 * a diagonal 12-state A (compressed rows).
 */
#include <stdlib.h>
#include <string.h>

#include "limber/block.h"
#include "limber/lti.h"
#include "testlib.h"

/* ---- "plain." copies: the built-ins without "lb.packed" ----------------------------------- */

static const lb_block_type *core_tf, *core_gain, *core_sum;
static lb_block_type plain_tf, plain_gain, plain_sum;

static const void *plain_tf_ext(const char *name)
{
    return strcmp(name, "lb.packed") == 0 ? NULL : core_tf->extension(name);
}

static const void *plain_gain_ext(const char *name)
{
    return strcmp(name, "lb.packed") == 0 ? NULL : core_gain->extension(name);
}

static const void *plain_sum_ext(const char *name)
{
    return strcmp(name, "lb.packed") == 0 ? NULL : core_sum->extension(name);
}

static const lb_block_type *plain_types[3];
static const lb_library plain_lib = {sizeof plain_lib, LB_ABI_VERSION, "plain", plain_types, 3};

static lb_context *context(void)
{
    lb_context *ctx = lb_context_create(NULL);
    lb_diag d;
    lb_diag_clear(&d);
    core_tf = lb_context_find_type(ctx, "TransferFcn");
    core_gain = lb_context_find_type(ctx, "Gain");
    core_sum = lb_context_find_type(ctx, "Sum");
    CHECK(core_tf && core_gain && core_sum);
    CHECK(core_tf->extension("lb.packed") != NULL); /* else the test compares a path to itself */
    plain_tf = *core_tf;
    plain_tf.name = "plain.TransferFcn";
    plain_tf.extension = plain_tf_ext;
    plain_gain = *core_gain;
    plain_gain.name = "plain.Gain";
    plain_gain.extension = plain_gain_ext;
    plain_sum = *core_sum;
    plain_sum.name = "plain.Sum";
    plain_sum.extension = plain_sum_ext;
    plain_types[0] = &plain_tf;
    plain_types[1] = &plain_gain;
    plain_types[2] = &plain_sum;
    CHECK(lb_context_register(ctx, &plain_lib, "test", &d) == LB_OK);
    return ctx;
}

/* ---- the diagram ---------------------------------------------------------------------------- */

enum { N_BLOCKS = 17 };

typedef struct bdef {
    const char *type; /* without the prefix */
    const char *params;
} bdef;

/* Blocks in data-flow order, named b0..b16 (or renamed, see below). */
static const bdef blocks[N_BLOCKS] = {
    {"Sum", "<param name=\"signs\" value=\"+-\"/>"}, /* 0: src - fb */
    {"TransferFcn", "<param name=\"num\" value=\"100\"/><param name=\"den\" value=\"[1 4 100]\"/>"},
    {"TransferFcn", "<param name=\"num\" value=\"2\"/><param name=\"den\" value=\"[1 2]\"/>"},
    {"TransferFcn", "<param name=\"num\" value=\"64\"/><param name=\"den\" value=\"[1 3 64]\"/>"},
    {"TransferFcn", "<param name=\"num\" value=\"3\"/><param name=\"den\" value=\"[1 3]\"/>"},
    {"TransferFcn", "<param name=\"num\" value=\"[1 1]\"/><param name=\"den\" value=\"[1 3]\"/>"},
    {"Gain", "<param name=\"K\" value=\"0.5\"/>"}, /* 6: fb */
    {"TransferFcn",
     "<param name=\"num\" value=\"[2 5]\"/><param name=\"den\" value=\"[1 3 5 4]\"/>"},
    {"Sum", "<param name=\"signs\" value=\"++-\"/>"}, /* 8 */
    {"TransferFcn", "<param name=\"num\" value=\"25\"/><param name=\"den\" value=\"[1 1 25]\"/>"},
    {"TransferFcn", "<param name=\"num\" value=\"9\"/><param name=\"den\" value=\"[1 2 9]\"/>"},
    {"Gain", "<param name=\"K\" value=\"-0.3\"/>"}, /* 11 */
    {"TransferFcn", "<param name=\"num\" value=\"36\"/><param name=\"den\" value=\"[1 6 36]\"/>"},
    {"TransferFcn", "<param name=\"num\" value=\"49\"/><param name=\"den\" value=\"[1 7 49]\"/>"},
    {"TransferFcn", "<param name=\"num\" value=\"1\"/><param name=\"den\" value=\"[1 1]\"/>"},
    {"TransferFcn", "<param name=\"num\" value=\"16\"/><param name=\"den\" value=\"[1 2 16]\"/>"},
    {"Gain", "<param name=\"K\" value=\"2\"/>"}, /* 16 */
};

/* Connections by data-flow index (-1: the Sine source "src"). */
static const int conn[][2] = {
    {-1, 0}, {6, 0},                                        /* sum0 = src - fb */
    {0, 1},  {1, 2},  {2, 3},   {3, 4},   {4, 5},   {5, 6}, /* a series of mixed orders, then fb */
    {5, 7},                                                 /* order 3 */
    {7, 8},  {-1, 8}, {10, 8}, /* sum8 = b7 + src - b10: closes a cycle b8 -> b9 -> b10 */
    {8, 9},  {9, 10}, {10, 11}, {11, 12}, {12, 13}, {13, 14}, {14, 15}, {15, 16},
};

/* name_of[i]: the name number of block i; order[k]: the block written k-th. */
static char *diagram(const char *prefix, const int *name_of, const int *order)
{
    size_t cap = 16384, len = 0;
    char *s = malloc(cap);
    if (!s) {
        return NULL;
    }
    len += (size_t)snprintf(s + len, cap - len,
                            "<diagram schema=\"1\" name=\"sched\">\n"
                            "  <block name=\"src\" type=\"Sine\"><param name=\"frequency\" "
                            "value=\"3\"/></block>\n");
    for (int k = 0; k < N_BLOCKS; k++) {
        int i = order[k];
        const char *type = blocks[i].type;
        len +=
            (size_t)snprintf(s + len, cap - len, "  <block name=\"b%d\" type=\"%s%s\">%s</block>\n",
                             name_of[i], prefix, type, blocks[i].params);
    }
    for (size_t c = 0; c < sizeof conn / sizeof conn[0]; c++) {
        int from = conn[c][0], to = conn[c][1];
        static int port[N_BLOCKS];
        char src[16];
        if (from < 0) {
            snprintf(src, sizeof src, "src");
        } else {
            snprintf(src, sizeof src, "b%d", name_of[from]);
        }
        if (c == 0) {
            memset(port, 0, sizeof port);
        }
        port[to]++;
        if (strcmp(blocks[to].type, "Sum") == 0) {
            len +=
                (size_t)snprintf(s + len, cap - len, "  <connect from=\"%s.y\" to=\"b%d.u%d\"/>\n",
                                 src, name_of[to], port[to]);
        } else {
            len += (size_t)snprintf(s + len, cap - len, "  <connect from=\"%s.y\" to=\"b%d.u\"/>\n",
                                    src, name_of[to]);
        }
    }
    for (int i = 0; i < N_BLOCKS; i++) {
        len += (size_t)snprintf(s + len, cap - len, "  <log signal=\"b%d.y\" name=\"y%d\"/>\n",
                                name_of[i], i);
    }
    snprintf(s + len, cap - len, "</diagram>\n");
    return s;
}

static lb_status run_text(lb_context *ctx, const char *xml, const char *solver, lb_test_table *out)
{
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_sim_options o;
    lb_sink sink;
    lb_diag d;
    lb_status st;
    lb_sim_options_init(&o);
    o.solver = solver;
    o.stop_time = 3.0;
    o.step = 1e-3;
    o.output_step = 0.01;
    o.rtol = 1e-8;
    o.atol = 1e-10;
    lb_diag_clear(&d);
    lb_test_table_sink(out, &sink);
    st = lb_model_load_string(ctx, xml, strlen(xml), LB_FORMAT_XML, "sched.xml", &m, &d);
    if (st == LB_OK) {
        st = lb_system_compile(ctx, m, &sys, &d);
    }
    if (st == LB_OK) {
        st = lb_system_simulate(sys, &o, &sink, NULL, &d);
    }
    if (st != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "%s\n", buf);
    }
    lb_system_destroy(sys);
    lb_model_destroy(m);
    return st;
}

/* Same rows, value for value (== so that +0 and -0 agree). Columns are named y0..y16 by the
 * data-flow index in every variant, so they line up. */
static int same_rows(const lb_test_table *a, const lb_test_table *b)
{
    if (a->rows != b->rows || a->width != b->width || a->rows < 2) {
        return 0;
    }
    for (int i = 0; i < N_BLOCKS; i++) {
        char name[8];
        int ca, cb;
        snprintf(name, sizeof name, "y%d", i);
        ca = lb_test_col(a, name, 0);
        cb = lb_test_col(b, name, 0);
        if (ca < 0 || cb < 0) {
            return 0;
        }
        for (int r = 0; r < a->rows; r++) {
            if (!(a->t[r] == b->t[r]) || !(lb_test_at(a, r, ca) == lb_test_at(b, r, cb))) {
                fprintf(stderr, "row %d (t = %g), y%d: %.17g != %.17g\n", r, a->t[r], i,
                        lb_test_at(a, r, ca), lb_test_at(b, r, cb));
                return 0;
            }
        }
    }
    return 1;
}

static void test_packed_equals_plain(lb_context *ctx)
{
    int along[N_BLOCKS], against[N_BLOCKS], in_order[N_BLOCKS], shuffled[N_BLOCKS];
    static const char *const solvers[] = {"rk4", "dopri5"};
    uint64_t h = 12345;
    for (int i = 0; i < N_BLOCKS; i++) {
        along[i] = i;
        against[i] = N_BLOCKS - 1 - i;
        in_order[i] = shuffled[i] = i;
    }
    for (int i = N_BLOCKS - 1; i > 0; i--) { /* a fixed Fisher-Yates shuffle */
        int j, tmp;
        h = h * 6364136223846793005u + 1442695040888963407u;
        j = (int)((h >> 33) % (uint64_t)(i + 1));
        tmp = shuffled[i];
        shuffled[i] = shuffled[j];
        shuffled[j] = tmp;
    }
    for (size_t s = 0; s < 2; s++) {
        const int *names[3] = {along, against, along};
        const int *orders[3] = {in_order, in_order, shuffled};
        lb_test_table ref, got;
        char *xml = diagram("plain.", along, in_order);
        memset(&ref, 0, sizeof ref);
        CHECK(xml && run_text(ctx, xml, solvers[s], &ref) == LB_OK);
        CHECK(ref.rows == 301);
        free(xml);
        for (int v = 0; v < 3; v++) {
            memset(&got, 0, sizeof got);
            xml = diagram("", names[v], orders[v]);
            CHECK(xml && run_text(ctx, xml, solvers[s], &got) == LB_OK);
            if (!same_rows(&ref, &got)) {
                lb_test_fail(__FILE__, __LINE__, "%s, variant %d: packed != plain", solvers[s], v);
            }
            lb_test_checks++;
            lb_test_table_free(&got);
            free(xml);
            /* The plain types too must not depend on the names. */
            memset(&got, 0, sizeof got);
            xml = diagram("plain.", names[v], orders[v]);
            CHECK(xml && run_text(ctx, xml, solvers[s], &got) == LB_OK);
            CHECK(same_rows(&ref, &got));
            lb_test_table_free(&got);
            free(xml);
        }
        /* Something moved: a test of constant rows would prove nothing. */
        CHECK(fabs(lb_test_at(&ref, ref.rows - 1, lb_test_col(&ref, "y16", 0))) > 1e-3);
        lb_test_table_free(&ref);
    }
}

/* A chain of n second-order sections in series (each its own coefficients, so a kernel that
 * mixed up its lanes would show), on states laid out in data-flow order: the kernels' fastest
 * path (four or two sections at a time, then the rest one by one). */
static char *chain(const char *prefix, int n, int reversed, int taps)
{
    size_t cap = 4096 + (size_t)n * 400, len = 0;
    char *s = malloc(cap);
    if (!s) {
        return NULL;
    }
    len += (size_t)snprintf(s + len, cap - len,
                            "<diagram schema=\"1\" name=\"chain\"><block name=\"src\" "
                            "type=\"Sine\"><param name=\"frequency\" value=\"5\"/></block>\n");
    for (int i = 0; i < n; i++) {
        int me = reversed ? n - 1 - i : i, prev = reversed ? n - i : i - 1;
        double w = 3.0 + 0.7 * i, z = 0.1 + 0.03 * i;
        len += (size_t)snprintf(s + len, cap - len,
                                "<block name=\"s%d\" type=\"%sTransferFcn\"><param name=\"num\" "
                                "value=\"%.17g\"/><param name=\"den\" value=\"[1 %.17g %.17g]\"/>"
                                "</block><connect from=\"%s%d.y\" to=\"s%d.u\"/>\n",
                                me, prefix, w * w, 2 * z * w, w * w, i ? "s" : "src", i ? prev : -1,
                                me);
        if (taps) {
            /* A Gain reading each section, written between them, so the sections' outputs are
             * not contiguous in the signal arena, and a lag behind it, so the minor steps'
             * values of those outputs reach a state. */
            len += (size_t)snprintf(s + len, cap - len,
                                    "<block name=\"g%d\" type=\"%sGain\"><param name=\"K\" "
                                    "value=\"%d\"/></block><connect from=\"s%d.y\" "
                                    "to=\"g%d.u\"/>\n",
                                    me, prefix, i + 2, me, me);
        }
    }
    for (int i = 0; taps && i < n; i++) {
        /* The lags come after every section: the sections' states stay contiguous. */
        int me = reversed ? n - 1 - i : i;
        len += (size_t)snprintf(s + len, cap - len,
                                "<block name=\"h%d\" type=\"%sTransferFcn\"><param name=\"den\" "
                                "value=\"[1 %d]\"/></block><connect from=\"g%d.y\" "
                                "to=\"h%d.u\"/><log signal=\"h%d.y\" name=\"h%d\"/>\n",
                                me, prefix, i + 1, me, me, me, i);
    }
    snprintf(s + len, cap - len, "<log signal=\"s%d.y\" name=\"y\"/></diagram>\n",
             reversed ? 0 : n - 1);
    /* "src-1.y" for the first connection: the source's name. */
    {
        char *p = strstr(s, "src-1.y");
        if (p) {
            memmove(p + 3, p + 5, strlen(p + 5) + 1);
        }
    }
    return s;
}

static void test_chain(lb_context *ctx, int n, int taps)
{
    lb_test_table ref, got;
    char *xml = chain("plain.", n, 0, taps);
    memset(&ref, 0, sizeof ref);
    CHECK(xml && run_text(ctx, xml, "rk4", &ref) == LB_OK);
    free(xml);
    for (int reversed = 0; reversed < 2; reversed++) {
        int ca, cb, same = 1;
        memset(&got, 0, sizeof got);
        xml = chain("", n, reversed, taps);
        CHECK(xml && run_text(ctx, xml, "rk4", &got) == LB_OK);
        CHECK(got.rows == ref.rows && ref.rows == 301 && got.width == ref.width);
        for (int c = 0; c < ref.n_sig && c < got.n_sig; c++) {
            ca = lb_test_col(&ref, ref.names[c], 0);
            cb = lb_test_col(&got, ref.names[c], 0);
            CHECK(ca >= 0 && cb >= 0);
            for (int r = 0; same && ca >= 0 && cb >= 0 && r < ref.rows && r < got.rows; r++) {
                same = lb_test_at(&ref, r, ca) == lb_test_at(&got, r, cb);
            }
        }
        if (!same) {
            lb_test_fail(__FILE__, __LINE__, "chain of %d, reversed %d: packed != plain", n,
                         reversed);
        }
        lb_test_checks++;
        lb_test_table_free(&got);
        free(xml);
    }
    CHECK(ref.rows > 0 && fabs(lb_test_at(&ref, ref.rows - 1, 0)) > 1e-6);
    lb_test_table_free(&ref);
}

/* ---- StateSpace against the exact step response ------------------------------------------- */

static void test_state_space(lb_context *ctx, int n, int diagonal)
{
    lb_lti *model = lb_lti_model_create(NULL, n, 1, 1);
    size_t cap = (size_t)n * (size_t)n * 28 + 4096, len = 0;
    char *xml = malloc(cap);
    double *y = calloc(201, sizeof *y);
    lb_test_table got;
    lb_diag d;
    uint64_t h = 99;
    CHECK(model && xml && y);
    if (!model || !xml || !y) {
        return;
    }
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            double r;
            h = h * 6364136223846793005u + 1442695040888963407u;
            r = (double)(h >> 11) / 9007199254740992.0 * 2.0 - 1.0;
            model->A[i * n + j] =
                diagonal ? (i == j ? -1.0 - 0.25 * i : 0.0) : (i == j ? -3.0 : 0.1 * r);
        }
        model->B[i] = 1.0 + 0.1 * i;
        model->C[i] = 1.0 / (1.0 + i);
    }
    len +=
        (size_t)snprintf(xml + len, cap - len,
                         "<diagram schema=\"1\" name=\"ss\"><block name=\"one\" "
                         "type=\"Constant\"><param name=\"value\" value=\"1\"/></block>"
                         "<block name=\"plant\" type=\"StateSpace\"><param name=\"A\" value=\"[");
    for (int i = 0; i < n * n; i++) {
        len += (size_t)snprintf(xml + len, cap - len, "%.17g%s", model->A[i],
                                i + 1 == n * n ? "" : ((i + 1) % n == 0 ? ";" : " "));
    }
    len += (size_t)snprintf(xml + len, cap - len, "]\"/><param name=\"B\" value=\"[");
    for (int i = 0; i < n; i++) {
        len += (size_t)snprintf(xml + len, cap - len, "%.17g%s", model->B[i], i + 1 < n ? ";" : "");
    }
    len += (size_t)snprintf(xml + len, cap - len, "]\"/><param name=\"C\" value=\"[");
    for (int i = 0; i < n; i++) {
        len += (size_t)snprintf(xml + len, cap - len, "%.17g%s", model->C[i], i + 1 < n ? " " : "");
    }
    snprintf(xml + len, cap - len,
             "]\"/><param name=\"D\" value=\"0\"/></block><connect from=\"one.y\" "
             "to=\"plant.u\"/><log signal=\"plant.y\" name=\"y\"/><simulation solver=\"rk4\" "
             "step=\"1e-3\" stop_time=\"2\" output_step=\"0.01\"/></diagram>");
    lb_diag_clear(&d);
    CHECK(lb_lti_step(model, 0, 2.0, 201, y, &d) == LB_OK);
    memset(&got, 0, sizeof got);
    CHECK(lb_test_run(xml, NULL, NULL, &got, NULL, NULL) == LB_OK);
    (void)ctx;
    CHECK(got.rows == 201);
    for (int r = 0; r < got.rows && r < 201; r++) {
        /* rk4 at h = 1e-3 on eigenvalues of modulus <= 5: a global error far below 1e-10. */
        CHECK_NEAR(lb_test_at(&got, r, 0), y[r], 1e-10);
    }
    CHECK(fabs(y[200]) > 0.1);
    lb_test_table_free(&got);
    lb_lti_model_destroy(model);
    free(xml);
    free(y);
}

int main(void)
{
    lb_context *ctx = context();
    test_packed_equals_plain(ctx);
    test_chain(ctx, 7, 0);  /* two at a time (three times), then one */
    test_chain(ctx, 15, 0); /* four at a time where the machine has AVX2, then two, then one */
    test_chain(ctx, 15, 1); /* the same with the outputs written through their offsets */
    test_state_space(ctx, 24, 0);
    test_state_space(ctx, 12, 1);
    lb_context_destroy(ctx);
    return lb_test_report("schedule");
}
