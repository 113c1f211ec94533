/*
 * Budgets, checked sizes and numerical faults through the public API (docs/limits.md): the
 * defaults of lb_limits are the documented ones, a context's limits reach its compiles, each
 * refusal is LB_ERR_MODEL naming the limit, a raised limit lets the same diagram through, the
 * output estimate and the growth watchdog (lb_sim_options.max_abs) stop what they should, and
 * the size helpers refuse what overflows.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "engine/core/size.h"
#include "limber/limber.h"
#include "solver/solver.h"
#include "testlib.h"

static lb_status compile_text(lb_context *ctx, const char *xml, lb_system **sys, lb_model **m,
                              lb_diag *d)
{
    lb_status st;
    lb_diag_clear(d);
    *sys = NULL;
    st = lb_model_load_string(ctx, xml, strlen(xml), LB_FORMAT_XML, "t.xml", m, d);
    if (st != LB_OK) {
        return st;
    }
    return lb_system_compile(ctx, *m, sys, d);
}

/* Compile xml in a fresh context with limits l (NULL: the defaults); the status and message. */
static lb_status try_compile(const lb_limits *l, const char *xml, lb_diag *d)
{
    lb_context *ctx = lb_context_create(NULL);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_status st;
    if (l) {
        lb_context_set_limits(ctx, l);
    }
    st = compile_text(ctx, xml, &sys, &m, d);
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    return st;
}

static void test_defaults(void)
{
    lb_limits l, got;
    lb_context *ctx = lb_context_create(NULL);
    lb_diag d;
    lb_limits_init(&l);
    /* The table of docs/limits.md. */
    CHECK(l.struct_size == sizeof l);
    CHECK(l.blocks == 50000);
    CHECK(l.expr_flops == 1e8);
    CHECK(l.expr_flops_total == 1e9);
    CHECK(l.memory == 1073741824.0);
    CHECK(l.output_bytes == 1e11);
    lb_context_get_limits(ctx, &got);
    CHECK(memcmp(&got, &l, sizeof l) == 0);
    /* Parsing: names, 'none', refusals. */
    lb_diag_clear(&d);
    CHECK(lb_limits_parse(&l, "blocks=12", &d) == LB_OK && l.blocks == 12);
    CHECK(lb_limits_parse(&l, "memory=none", &d) == LB_OK && isinf(l.memory));
    CHECK(lb_limits_parse(&l, "output_bytes=2.5e9", &d) == LB_OK && l.output_bytes == 2.5e9);
    CHECK(lb_limits_parse(&l, "expr_flops_total=1e3", &d) == LB_OK && l.expr_flops_total == 1e3);
    CHECK(lb_limits_parse(&l, "expr_flop=1", &d) == LB_ERR_USAGE);
    CHECK(strstr(d.message, "NAME one of blocks, expr_flops") != NULL);
    CHECK(lb_limits_parse(&l, "blocks", &d) == LB_ERR_USAGE);
    CHECK(lb_limits_parse(&l, "blocks=-1", &d) == LB_ERR_USAGE);
    CHECK(lb_limits_parse(&l, "blocks=1x", &d) == LB_ERR_USAGE);
    CHECK(l.blocks == 12); /* a refused value leaves the limit as it was */
    /* A caller built against a shorter struct (only blocks) keeps the other defaults. */
    {
        lb_limits shortl;
        lb_limits_init(&shortl);
        shortl.blocks = 7;
        shortl.memory = 1; /* past its struct_size: ignored */
        shortl.struct_size = offsetof(lb_limits, blocks) + sizeof shortl.blocks;
        lb_context_set_limits(ctx, &shortl);
        lb_context_get_limits(ctx, &got);
        CHECK(got.blocks == 7 && got.memory == 1073741824.0 && got.struct_size == sizeof got);
    }
    lb_context_destroy(ctx);
}

static void test_blocks(void)
{
    static const char xml[] = "<diagram schema=\"1\"><block name=\"a\" type=\"Constant\"/>"
                              "<block name=\"b\" type=\"Gain\"/><block name=\"c\" type=\"Gain\"/>"
                              "<connect from=\"a.y\" to=\"b.u\"/><connect from=\"b.y\" to=\"c.u\"/>"
                              "</diagram>";
    lb_limits l;
    lb_diag d;
    lb_limits_init(&l);
    l.blocks = 2;
    CHECK(try_compile(&l, xml, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "the diagram instantiates more than 2 blocks (at 'c')") != NULL);
    CHECK(strstr(d.message, "the limit blocks = 2 (raise it with --limit blocks=N)") != NULL);
    CHECK(d.line == 1);
    l.blocks = 3;
    CHECK(try_compile(&l, xml, &d) == LB_OK);
    CHECK(try_compile(NULL, xml, &d) == LB_OK);
}

static void test_expressions(void)
{
    lb_limits l;
    lb_diag d;
    char xml[512];
    lb_limits_init(&l);
    /* ones(2048)*ones(2048): refused before the 8.6e9 operations (this test would take a
     * minute otherwise). */
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\"><parameters><param name=\"A\" value=\"%s\"/></parameters>"
             "<block name=\"c\" type=\"Constant\"/></diagram>",
             "ones(2048)*ones(2048)");
    CHECK(try_compile(NULL, xml, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "the limit expr_flops = 1e+08 operations") != NULL);
    /* 200^3 = 8e6 fits the default, not a limit of 1e6; a scalar power costs its elements. */
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\"><parameters><param name=\"A\" value=\"%s\"/></parameters>"
             "<block name=\"c\" type=\"Constant\"/></diagram>",
             "ones(200)*ones(200)");
    CHECK(try_compile(NULL, xml, &d) == LB_OK);
    l.expr_flops = 1e6;
    CHECK(try_compile(&l, xml, &d) == LB_ERR_MODEL);
    /* eye(n)^p counts 2 (floor(log2 p) + 1) products of n^3: eye(100)^1e300 is 2e9. */
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\"><block name=\"c\" type=\"Constant\"><param name=\"value\" "
             "value=\"%s\"/></block></diagram>",
             "eye(100)^1e300");
    CHECK(try_compile(NULL, xml, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.path, "c") != NULL || strstr(d.message, "'value'") != NULL);
    /* eye(100)^(2^20): 42 products of 1e6, a few hundredths of a second. */
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\"><block name=\"c\" type=\"Constant\"><param name=\"value\" "
             "value=\"%s\"/></block></diagram>",
             "eye(100)^1048576");
    CHECK(try_compile(NULL, xml, &d) == LB_OK); /* 4.2e7 <= 1e8 */
    l.expr_flops = 4e7;
    CHECK(try_compile(&l, xml, &d) == LB_ERR_MODEL);
    l.expr_flops = 0; /* no limit */
    CHECK(try_compile(&l, xml, &d) == LB_OK);
}

/* The operations of issue 15 (ranges, repmat, kron, indexing, linspace) are sized before their
 * work: each huge one is refused at once, naming the limit and its flag (each would take minutes
 * and terabytes otherwise, so finishing this test at all is the timing check). */
static void test_expression_builders(void)
{
    static const char *const huge[] = {"1:1e12",
                                       "repmat(ones(1000),1000,1000)",
                                       "kron(eye(2000),eye(2000))",
                                       "linspace(0,1,1e12)",
                                       "sum(1:1e12)",
                                       "diag(1:4e6)"};
    lb_limits l;
    lb_diag d;
    char xml[512];
    for (size_t i = 0; i < sizeof huge / sizeof huge[0]; i++) {
        snprintf(xml, sizeof xml,
                 "<diagram schema=\"1\"><block name=\"c\" type=\"Constant\"><param "
                 "name=\"value\" value=\"%s\"/></block></diagram>",
                 huge[i]);
        CHECK(try_compile(NULL, xml, &d) == LB_ERR_MODEL);
        CHECK(strstr(d.message, "the limit expr_flops = 1e+08 operations (raise it with --limit "
                                "expr_flops=N)") != NULL);
    }
    /* eye(3000) alone is past the fixed limit of one matrix (9e6 > 4194304 elements), so
     * kron(eye(3000), eye(3000)) stops there, as quickly. */
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\"><block name=\"c\" type=\"Constant\"><param name=\"value\" "
             "value=\"kron(eye(3000),eye(3000))\"/></block></diagram>");
    CHECK(try_compile(NULL, xml, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "matrix too large (3000x3000, at most 4194304 elements)") != NULL);
    /* Without the budget the element limit still refuses 1:1e12 before allocating. */
    lb_limits_init(&l);
    l.expr_flops = INFINITY;
    l.expr_flops_total = INFINITY;
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\"><block name=\"c\" type=\"Constant\"><param name=\"value\" "
             "value=\"1:1e12\"/></block></diagram>");
    CHECK(try_compile(&l, xml, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "the range 1:1:1e+12 has 1000000000000 elements, more than the "
                            "4194304 of one matrix") != NULL);
    /* 1:1e6 costs 1e6 for the range and 1e6 more for the sum: within 1e8, not within 1.5e6. */
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\"><block name=\"c\" type=\"Constant\"><param name=\"value\" "
             "value=\"sum(1:1e6)\"/></block></diagram>");
    CHECK(try_compile(NULL, xml, &d) == LB_OK);
    l.expr_flops = 1.5e6;
    CHECK(try_compile(&l, xml, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "expr_flops = 1.5e+06") != NULL);
}

/* A Fcn block's constant parts are folded while the diagram compiles, in its budget: three
 * blocks folding ones(300)*ones(300) (2.7e7 operations each, plus the elements) pass the
 * defaults and are refused by expr_flops_total = 5e7 at the second one. */
static void test_fcn_total(void)
{
    char xml[2048];
    size_t n = 0;
    lb_limits l;
    lb_diag d;
    n += (size_t)snprintf(xml + n, sizeof xml - n,
                          "<diagram schema=\"1\"><block name=\"s\" type=\"Sine\"/>");
    for (int i = 0; i < 3; i++) {
        n += (size_t)snprintf(xml + n, sizeof xml - n,
                              "<block name=\"f%d\" type=\"Fcn\"><param name=\"expr\" "
                              "value=\"u + max(max(ones(300)*ones(300)))\"/></block>"
                              "<connect from=\"s.y\" to=\"f%d.u\"/>",
                              i, i);
    }
    snprintf(xml + n, sizeof xml - n, "</diagram>");
    CHECK(try_compile(NULL, xml, &d) == LB_OK);
    lb_limits_init(&l);
    l.expr_flops_total = 5e7;
    CHECK(try_compile(&l, xml, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "block 'f1' (Fcn)") != NULL);
    CHECK(strstr(d.message, "the limit expr_flops_total = 5e+07 operations (raise it with "
                            "--limit expr_flops_total=N)") != NULL);
    l.expr_flops_total = 1e8;
    CHECK(try_compile(&l, xml, &d) == LB_OK);
}

static void test_memory(void)
{
    lb_limits l;
    lb_diag d;
    char xml[1024];
    lb_limits_init(&l);
    /* Four parameters of 1000 x 1000 are 32 MB: past a limit of 20 MB at the third. */
    snprintf(xml, sizeof xml,
             "<diagram schema=\"1\"><parameters><param name=\"A\" value=\"zeros(1000)\"/>"
             "<param name=\"B\" value=\"zeros(1000)\"/><param name=\"C\" value=\"zeros(1000)\"/>"
             "<param name=\"D\" value=\"zeros(1000)\"/></parameters>"
             "<block name=\"c\" type=\"Constant\"/></diagram>");
    CHECK(try_compile(NULL, xml, &d) == LB_OK);
    l.memory = 20e6;
    CHECK(try_compile(&l, xml, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "parameter 'C'") != NULL);
    CHECK(strstr(d.message, "the limit memory = 2e+07 bytes (raise it with --limit memory=N)") !=
          NULL);
    /* Signal buffers: a 4M-wide constant logged 300 times is a 10 GB row. */
    {
        char big[16384];
        size_t n = (size_t)snprintf(big, sizeof big,
                                    "<diagram schema=\"1\"><block name=\"c\" type=\"Constant\">"
                                    "<param name=\"value\" value=\"zeros(4194304,1)\"/></block>");
        for (int i = 0; i < 300; i++) {
            n += (size_t)snprintf(big + n, sizeof big - n, "<log signal=\"c.y\" name=\"s%d\"/>", i);
        }
        snprintf(big + n, sizeof big - n, "</diagram>");
        CHECK(try_compile(NULL, big, &d) == LB_ERR_MODEL);
        CHECK(strstr(d.message, "an output row of 1.258e+09 values") != NULL);
        CHECK(strstr(d.message, "exceeds the limit memory = 1.074e+09") != NULL);
    }
}

/* The output estimate and the watchdog, through a compiled system. */
static void test_run_checks(void)
{
    static const char xml[] =
        "<diagram schema=\"1\"><simulation stop_time=\"30\" solver=\"rk4\" step=\"0.1\"/>"
        "<block name=\"x\" type=\"Integrator\"><param name=\"x0\" value=\"1\"/></block>"
        "<connect from=\"x.y\" to=\"x.u\"/><log signal=\"x.y\"/></diagram>";
    lb_context *ctx = lb_context_create(NULL);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_sim_options o;
    lb_sim_stats stats;
    lb_limits l;
    lb_diag d;
    CHECK(compile_text(ctx, xml, &sys, &m, &d) == LB_OK);
    lb_sim_options_init(&o);
    CHECK(isnan(o.max_abs));
    /* 301 rows (+1 for the stop) of 2 values at 25 bytes: 15,100 bytes. */
    CHECK(lb_system_check_output(sys, NULL, 25, &d) == LB_OK);
    lb_limits_init(&l);
    l.output_bytes = 15000;
    lb_context_set_limits(ctx, &l);
    CHECK(lb_system_check_output(sys, NULL, 25, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "about 1.51e+04 bytes (302 rows of 2 values") != NULL);
    l.output_bytes = 15100;
    lb_context_set_limits(ctx, &l);
    CHECK(lb_system_check_output(sys, NULL, 25, &d) == LB_OK);
    /* Settings a run refuses are refused here too. */
    o.output_step = 0;
    CHECK(lb_system_check_output(sys, &o, 25, &d) == LB_ERR_USAGE);
    o.output_step = NAN;
    /* Without the watchdog x = e^t (rk4: (1 + h + h^2/2 + h^3/6 + h^4/24)^300) runs to the end;
     * with it the run stops at the first step past the bound, naming the state. */
    lb_diag_clear(&d);
    CHECK(lb_system_simulate(sys, &o, NULL, &stats, &d) == LB_OK);
    o.max_abs = 1e6;
    lb_diag_clear(&d);
    CHECK(lb_system_simulate(sys, &o, NULL, &stats, &d) == LB_ERR_SOLVER);
    CHECK(strstr(d.message, "simulation stopped at t = 13.9") != NULL);
    CHECK(strstr(d.message, "continuous state 1 of block 'x' (Integrator)") != NULL);
    CHECK(strcmp(d.path, "x") == 0);
    o.max_abs = -1;
    lb_diag_clear(&d);
    CHECK(lb_system_simulate(sys, &o, NULL, &stats, &d) == LB_ERR_USAGE);
    CHECK(strstr(d.message, "setting 'max_abs' must be positive") != NULL);
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
}

static void test_sizes(void)
{
    size_t r = 0;
    int i = 0;
    CHECK(lb__size_add(1, 2, &r) == 0 && r == 3);
    CHECK(lb__size_add(SIZE_MAX, 1, &r) == -1 && r == SIZE_MAX);
    CHECK(lb__size_mul(SIZE_MAX / 2, 2, &r) == 0 && r == SIZE_MAX - 1);
    CHECK(lb__size_mul(SIZE_MAX / 2, 3, &r) == -1 && r == SIZE_MAX);
    CHECK(lb__size_mul(0, SIZE_MAX, &r) == 0 && r == 0);
    r = 10;
    CHECK(lb__size_add_mul(&r, 4, 8) == 0 && r == 42);
    CHECK(lb__size_add_mul(&r, SIZE_MAX, 2) == -1 && r == SIZE_MAX);
    /* The 4M-wide signal logged 1025 times: 4,299,161,600 values wrap an int. */
    CHECK(lb__size_add_mul(&(size_t){0}, 4194304, 1025) == 0);
    CHECK(lb__size_to_int((size_t)4194304 * 1025, &i) == -1 && i == INT32_MAX);
    CHECK(lb__size_to_int(2147483647, &i) == 0 && i == 2147483647);
}

/* The solvers' memory, predicted before they are created, against closed forms of what they
 * allocate (solver/cvode.c, fixed.c): bdf-dq's dense Newton matrix and CVODE's saved copy,
 * 2 n^2 doubles, with 2 n column pointers and n pivots; the band of a tridiagonal structure
 * (ml = mu = 1, a storage band of ml + min(n - 1, ml + mu) + 1 = 4 rows); rk4's nine slices. */
static void test_solver_memory(void)
{
    const lb_solver_ops *dq = lb__solver_find("bdf-dq"), *bdf = lb__solver_find("bdf");
    const lb_solver_ops *rk4 = lb__solver_find("rk4");
    lb_solver_memory m;
    int row_ptr[101], col[298], nnz = 0;
    lb_jac_pattern tri;
    size_t n = 1000, idx = sizeof(int64_t); /* sunindextype: SUNDIALS' default 64-bit index */
    dq->memory(n, 0, NULL, LB_LINSOL_AUTO, &m);
    CHECK(m.matrix && strcmp(m.matrix, "dense") == 0);
    CHECK(m.matrix_bytes == 2 * n * n * 8 + 2 * n * sizeof(double *) + n * idx);
    CHECK(m.bytes > m.matrix_bytes && m.bytes < m.matrix_bytes + 30 * n * 8);
    for (int i = 0; i < 100; i++) {
        row_ptr[i] = nnz;
        for (int j = i - 1; j <= i + 1; j++) {
            if (j >= 0 && j < 100) {
                col[nnz++] = j;
            }
        }
    }
    row_ptr[100] = nnz;
    tri.n = 100;
    tri.nnz = nnz;
    tri.row_ptr = row_ptr;
    tri.col = col;
    bdf->memory(100, 0, &tri, LB_LINSOL_AUTO, &m);
    CHECK(m.matrix && strcmp(m.matrix, "band") == 0);
    CHECK(m.matrix_bytes == 2 * 100 * 4 * 8 + 2 * 100 * sizeof(double *) + 100 * idx);
    rk4->memory(n, 0, NULL, LB_LINSOL_AUTO, &m);
    CHECK(m.matrix == NULL && m.bytes >= (9 * n + 1) * 8 && m.bytes < (9 * n + 1) * 8 + 4096);
    /* A count that does not fit a size saturates instead of wrapping. */
    dq->memory(SIZE_MAX / 4, 0, NULL, LB_LINSOL_AUTO, &m);
    CHECK(m.bytes == SIZE_MAX);
}

/* Through the API: the dense matrix refused before the run (lb_system_check_output, as check
 * does) and by the run itself under a low limit, accepted under the default; a delay history
 * stopped as it grows past the limit, with LB_ERR_MODEL. */
static void test_solver_and_delay_budget(void)
{
    static const char jac[] =
        "<diagram schema=\"1\"><simulation stop_time=\"1\" solver=\"bdf-dq\"/>"
        "<block name=\"x\" type=\"Integrator\"><param name=\"x0\" value=\"ones(400,1)\"/></block>"
        "<block name=\"k\" type=\"Gain\"><param name=\"K\" value=\"-1\"/></block>"
        "<connect from=\"x.y\" to=\"k.u\"/><connect from=\"k.y\" to=\"x.u\"/></diagram>";
    static const char delay[] =
        "<diagram schema=\"1\"><simulation stop_time=\"5\" solver=\"rk4\" step=\"1e-3\"/>"
        "<block name=\"c\" type=\"Constant\"><param name=\"value\" value=\"ones(100,1)\"/></block>"
        "<block name=\"d\" type=\"TransportDelay\"><param name=\"delay\" value=\"10\"/></block>"
        "<connect from=\"c.y\" to=\"d.u\"/><log signal=\"d.y\"/></diagram>";
    lb_limits l;
    lb_diag d;
    lb_context *ctx;
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_sim_stats stats;
    lb_limits_init(&l);
    l.memory = 2e6;
    ctx = lb_context_create(NULL);
    lb_context_set_limits(ctx, &l);
    CHECK(compile_text(ctx, jac, &sys, &m, &d) == LB_OK);
    CHECK(lb_system_check_output(sys, NULL, 25, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "the solver bdf-dq would need 2.625e+06 bytes for 400 states, "
                            "2.57e+06 of them for its dense Newton matrices") != NULL);
    CHECK(strstr(d.message, "(raise it with --limit memory=N)") != NULL);
    lb_diag_clear(&d);
    CHECK(lb_system_simulate(sys, NULL, NULL, &stats, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "2.57e+06 of them for its dense Newton matrices") != NULL);
    CHECK(stats.steps == 0);
    lb_context_set_limits(ctx, NULL);
    lb_diag_clear(&d);
    CHECK(lb_system_check_output(sys, NULL, 25, &d) == LB_OK);
    CHECK(lb_system_simulate(sys, NULL, NULL, &stats, &d) == LB_OK);
    lb_system_destroy(sys);
    lb_model_destroy(m);
    sys = NULL;
    m = NULL;
    /* The history: an 88-byte header and records of 101 doubles, doubling from 64; at
     * t = 2.048 the 2049th record would take 2048 records (1,654,872 bytes) to 4096. */
    lb_context_set_limits(ctx, &l);
    CHECK(compile_text(ctx, delay, &sys, &m, &d) == LB_OK);
    lb_diag_clear(&d);
    CHECK(lb_system_simulate(sys, NULL, NULL, &stats, &d) == LB_ERR_MODEL);
    CHECK(strstr(d.message, "block 'd' (TransportDelay): at t = 2.048 its buffer would grow "
                            "from 1.655e+06 to 3.31e+06 bytes") != NULL);
    CHECK(strstr(d.message, "exceeds the limit memory = 2e+06") != NULL);
    lb_limits_init(&l);
    lb_context_set_limits(ctx, &l);
    lb_diag_clear(&d);
    CHECK(lb_system_simulate(sys, NULL, NULL, &stats, &d) == LB_OK);
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
}

int main(void)
{
    test_solver_memory();
    test_solver_and_delay_budget();
    test_defaults();
    test_blocks();
    test_expressions();
    test_expression_builders();
    test_fcn_total();
    test_memory();
    test_run_checks();
    test_sizes();
    return lb_test_report("test_limits");
}
