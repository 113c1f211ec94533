/*
 * The block conformance suite over every built-in block type (core and aero, whatever
 * lb_context_create registers), plus a few extra parameter sets, and the suite's own test: block
 * types broken on purpose, each of which it must refuse for the right reason.
 *
 * The suite counts the allocations a block makes through its host; a direct malloc is not seen.
 */
#include <stdlib.h>
#include <string.h>

#include "limber/conformance.h"
#include "limber/extensions.h"
#include "limber/limber.h"
#include "testlib.h"

/* Values for the required parameters of core types (they have no defaults). An aero type with
 * required parameters gives its own through the "lb.example" extension. */
static const char *const ex_state_space[] = {"A", "[-1 0; 1 -2]", "B", "[1; 0]",
                                             "C", "[0 1]",        "D", "0"};
static const char *const ex_discrete_ss[] = {
    "A", "[0.5 0; 0.1 0.8]", "B", "[1; 0]", "C", "[0 1]", "D", "0.5", "sample_time", "0.1"};
static const char *const ex_time_table[] = {"times", "[0 1 2]", "values", "[0; 1; 4]"};
static const char *const ex_fcn[] = {"expr", "sin(u) + 2*u^2"};
static const char *const ex_lookup[] = {"x", "[0 1 2]", "y", "[1 3 2]"};
static const char *const ex_zero_pole[] = {"zeros", "-3", "poles", "[-1 -2]", "gain", "2"};

/* Aero types with required parameters: station layout of a 30 m vehicle (illustrative values;
 * the physics tests of blocks/aero check the numbers, this only drives the callbacks). */
static const char *const ex_slosh[] = {"R", "1.5", "x_tank", "10", "x_cg", "20"};
static const char *const ex_gimbal[] = {"x_gimbal", "30", "x_cg", "20"};
static const char *const ex_dist_aero[] = {"stations", "[1 10 20 28]", "cn", "0.5", "x_cg", "15"};

/* Extra parameter sets that reach other code paths (limits, vectors, several ports). */
static const char *const ex_tf[] = {"num", "[1 3]", "den", "[1 3 2]"};
static const char *const ex_tf_proper[] = {"num", "[2 1]", "den", "[1 4]"};
static const char *const ex_integrator[] = {"x0", "[0.5 -0.5]", "lower", "-1", "upper", "1"};
static const char *const ex_sum[] = {"signs", "+-+"};
static const char *const ex_fcn2[] = {"expr", "u1*u2 - u2^2", "inputs", "2"};
static const char *const ex_mux[] = {"inputs", "[2 1]"};
static const char *const ex_discrete_tf[] = {"num",      "[1 0.5]",     "den",
                                             "[1 -0.9]", "sample_time", "0.01"};

typedef struct example {
    const char *type;
    const char *const *params;
    int n_pairs;
} example;

extern const lb_library lb_core_library; /* blocks/core/library.c */

static int is_core(const lb_block_type *t)
{
    for (int i = 0; i < lb_core_library.n_types; i++) {
        if (lb_core_library.types[i] == t) {
            return 1;
        }
    }
    return 0;
}

/* clang-format off */
#define EX(t, a) {t, a, (int)(sizeof a / sizeof a[0] / 2)}
/* clang-format on */

static const example required[] = {
    EX("StateSpace", ex_state_space),
    EX("DiscreteStateSpace", ex_discrete_ss),
    EX("TimeTable", ex_time_table),
    EX("Fcn", ex_fcn),
    EX("Lookup1D", ex_lookup),
    EX("ZeroPole", ex_zero_pole),
    EX("Slosh", ex_slosh),
    EX("GimbaledEngine", ex_gimbal),
    EX("Slosh2Axis", ex_slosh),
    EX("GimbaledEngine2Axis", ex_gimbal),
    EX("DistributedAero", ex_dist_aero),
};

static const example extra[] = {
    EX("TransferFcn", ex_tf),
    EX("TransferFcn", ex_tf_proper),
    EX("Integrator", ex_integrator),
    EX("Sum", ex_sum),
    EX("Fcn", ex_fcn2),
    EX("Mux", ex_mux),
    EX("DiscreteTransferFcn", ex_discrete_tf),
};

/* ---- collecting the report ---------------------------------------------------------------- */

typedef struct collect {
    char text[8192];
    size_t len;
} collect;

static void on_line(void *user, const char *line)
{
    collect *c = user;
    int n = snprintf(c->text + c->len, sizeof c->text - c->len, "%s\n", line);
    if (n > 0 && c->len + (size_t)n < sizeof c->text) {
        c->len += (size_t)n;
    }
    fprintf(stderr, "  %s\n", line);
}

static lb_status run(const lb_block_type *t, const char *const *params, int n_pairs, int plugin,
                     collect *c, lb_conformance_result *res)
{
    lb_conformance_options o;
    lb_conformance_options_init(&o);
    o.plugin = plugin;
    o.params = params;
    o.n_params = n_pairs;
    o.report = on_line;
    o.report_user = c;
    memset(c, 0, sizeof *c);
    return lb_conformance_run(t, &o, res);
}

static const example *find_example(const example *list, size_t n, const char *type)
{
    for (size_t i = 0; i < n; i++) {
        if (strcmp(list[i].type, type) == 0) {
            return &list[i];
        }
    }
    return NULL;
}

/* ---- every built-in type ------------------------------------------------------------------ */

static void test_builtins(void)
{
    lb_context *ctx = lb_context_create(NULL);
    int n_types = 0, n_core_skipped = 0;
    CHECK(ctx != NULL);
    for (int i = 0; ctx && lb_context_type_at(ctx, i); i++) {
        const lb_block_type *t = lb_context_type_at(ctx, i);
        const example *ex = find_example(required, sizeof required / sizeof required[0], t->name);
        lb_conformance_result res;
        collect c;
        lb_status st;
        fprintf(stderr, "conformance: %s\n", t->name);
        st = run(t, ex ? ex->params : NULL, ex ? ex->n_pairs : 0, 0, &c, &res);
        if (st != LB_OK) {
            lb_test_fail(__FILE__, __LINE__, "block type '%s' fails the conformance suite:\n%s",
                         t->name, c.text);
        }
        CHECK(res.checks > 10);
        /* Every core type must be checked in full (its values are in the table above). */
        if (res.skipped != 0 && is_core(t)) {
            n_core_skipped++;
        }
        n_types++;
    }
    CHECK(n_types >= 27); /* the core library alone has 27 types */
    CHECK(n_core_skipped == 0);
    lb_context_destroy(ctx);
}

static void test_extra_parameters(void)
{
    lb_context *ctx = lb_context_create(NULL);
    for (size_t k = 0; ctx && k < sizeof extra / sizeof extra[0]; k++) {
        const lb_block_type *t = lb_context_find_type(ctx, extra[k].type);
        lb_conformance_result res;
        collect c;
        CHECK(t != NULL);
        if (!t) {
            continue;
        }
        fprintf(stderr, "conformance: %s (extra parameters %zu)\n", t->name, k);
        if (run(t, extra[k].params, extra[k].n_pairs, 0, &c, &res) != LB_OK) {
            lb_test_fail(__FILE__, __LINE__, "'%s' with extra parameters fails:\n%s", t->name,
                         c.text);
        }
        CHECK(res.skipped == 0);
    }
    lb_context_destroy(ctx);
}

/* ---- broken blocks the suite must refuse -------------------------------------------------- */

static const lb_port_decl one_in[] = {{"u", "input"}};
static const lb_port_decl one_out[] = {{"y", "output"}};

static lb_status scalar_setup(lb_setup *s)
{
    s->out_width[0] = 1;
    s->work_size = sizeof(double);
    return LB_OK;
}

static lb_status ok_output(lb_block *b)
{
    b->y[0][0] = 2.0 * b->u[0][0];
    return LB_OK;
}

/* Writes its work memory in output: impure. */
static lb_status impure_output(lb_block *b)
{
    double *w = b->work;
    *w += 1.0;
    b->y[0][0] = *w;
    return LB_OK;
}

/* Declares no feedthrough but reads its input in output. */
static lb_status lying_setup(lb_setup *s)
{
    s->out_width[0] = 1;
    s->feedthrough[0] = 0;
    return LB_OK;
}

/* Allocates through its host in output: compiles an expression (the program stays with the
 * host until the instance is released). */
static lb_status allocating_output(lb_block *b)
{
    static const char *const vars[1] = {"u"};
    static const int widths[1] = {1};
    if (!b->host->expr_compile(b->host->data, "2*u", vars, widths, 1)) {
        return LB_ERROR;
    }
    b->y[0][0] = b->u[0][0];
    return LB_OK;
}

/* Leaves its output unwritten (NaN in the suite's buffer) on purpose. */
static lb_status lazy_output(lb_block *b)
{
    (void)b;
    return LB_OK;
}

/* Declares states but no derivatives. */
static lb_status states_setup(lb_setup *s)
{
    s->out_width[0] = 1;
    s->n_cstates = 2;
    return LB_OK;
}

#define BROKEN(id, nm, st, out)                                                                    \
    static const lb_block_type id = {                                                              \
        LB_BLOCK_TYPE_HEADER, .name = nm,    .version = 1,       .doc = "broken on purpose",       \
        .inputs = one_in,     .n_inputs = 1, .outputs = one_out, .n_outputs = 1,                   \
        .setup = st,          .output = out}

BROKEN(good_type, "test.Good", scalar_setup, ok_output);
BROKEN(impure_type, "test.Impure", scalar_setup, impure_output);
BROKEN(lying_type, "test.Lying", lying_setup, ok_output);
BROKEN(alloc_type, "test.Alloc", scalar_setup, allocating_output);
BROKEN(lazy_type, "test.Lazy", scalar_setup, lazy_output);
BROKEN(states_type, "test.States", states_setup, ok_output);
BROKEN(bare_type, "Bare", scalar_setup, ok_output);
BROKEN(badname_type, "test..Bad", scalar_setup, ok_output);

static const lb_param_decl bad_default[] = {{"k", LB_PARAM_REAL, "2*(", "unbalanced"}};
static const lb_block_type bad_default_type = {LB_BLOCK_TYPE_HEADER,  .name = "test.BadDefault",
                                               .version = 1,          .doc = "broken on purpose",
                                               .inputs = one_in,      .n_inputs = 1,
                                               .outputs = one_out,    .n_outputs = 1,
                                               .params = bad_default, .n_params = 1,
                                               .setup = scalar_setup, .output = ok_output};

/* A continuous block x' = -3 x + u, y = x with a Jacobian that is wrong in d(dx)/dx. */
static lb_status lag_setup(lb_setup *s)
{
    s->out_width[0] = 1;
    s->n_cstates = 1;
    s->feedthrough[0] = 0;
    return LB_OK;
}

static lb_status lag_output(lb_block *b)
{
    b->y[0][0] = b->x[0];
    return LB_OK;
}

static lb_status lag_derivatives(lb_block *b)
{
    b->dx[0] = -3.0 * b->x[0] + b->u[0][0];
    return LB_OK;
}

static lb_status wrong_jacobian(lb_block *b, double *fx, double *fu, double *yx, double *yu)
{
    (void)b;
    *fx = -2.0; /* should be -3 */
    *fu = 1.0;
    *yx = 1.0;
    *yu = 0.0;
    return LB_OK;
}

static const lb_ext_jacobian wrong_jac = {sizeof(lb_ext_jacobian), wrong_jacobian};

static const void *lag_extension(const char *name)
{
    return strcmp(name, LB_EXT_JACOBIAN) == 0 ? &wrong_jac : NULL;
}

static const lb_block_type wrong_jacobian_type = {LB_BLOCK_TYPE_HEADER,
                                                  .name = "test.WrongJacobian",
                                                  .version = 1,
                                                  .doc = "broken on purpose",
                                                  .inputs = one_in,
                                                  .n_inputs = 1,
                                                  .outputs = one_out,
                                                  .n_outputs = 1,
                                                  .setup = lag_setup,
                                                  .output = lag_output,
                                                  .derivatives = lag_derivatives,
                                                  .extension = lag_extension};

/* A required parameter whose value comes from the "lb.example" extension. */
static const lb_param_decl required_k[] = {{"k", LB_PARAM_REAL, NULL, "required"}};
static const char *const example_k[] = {"k", "4"};
static const lb_ext_example example_ext = {sizeof(lb_ext_example), example_k, 1};

static const void *example_extension(const char *name)
{
    return strcmp(name, LB_EXT_EXAMPLE) == 0 ? &example_ext : NULL;
}

static lb_status k_output(lb_block *b)
{
    b->y[0][0] = b->params[0].v[0] * b->u[0][0];
    return b->params[0].v[0] == 4.0 ? LB_OK : LB_ERROR;
}

static const lb_block_type example_type = {LB_BLOCK_TYPE_HEADER,
                                           .name = "test.Example",
                                           .version = 1,
                                           .doc = "needs k",
                                           .inputs = one_in,
                                           .n_inputs = 1,
                                           .outputs = one_out,
                                           .n_outputs = 1,
                                           .params = required_k,
                                           .n_params = 1,
                                           .setup = scalar_setup,
                                           .output = k_output,
                                           .extension = example_extension};

static void expect_failure(const lb_block_type *t, int plugin, const char *check, const char *words)
{
    lb_conformance_result res;
    collect c;
    char want[128];
    lb_status st = run(t, NULL, 0, plugin, &c, &res);
    snprintf(want, sizeof want, "FAIL %s: %s", t->name, check);
    CHECK(st == LB_ERROR);
    CHECK(res.failures >= 1);
    if (!strstr(c.text, want) || !strstr(c.text, words)) {
        lb_test_fail(__FILE__, __LINE__, "'%s': expected '%s' ... '%s' in:\n%s", t->name, want,
                     words, c.text);
    }
}

static void test_broken_blocks(void)
{
    lb_conformance_result res;
    collect c;
    CHECK(run(&good_type, NULL, 0, 1, &c, &res) == LB_OK);
    CHECK(res.failures == 0 && res.skipped == 0);
    expect_failure(&impure_type, 1, "purity", "output changed the work memory");
    expect_failure(&lying_type, 1, "feedthrough", "output 1 changed when input 1 changed");
    expect_failure(&alloc_type, 1, "allocation", "output made 2 allocations");
    expect_failure(&lazy_type, 1, "finite", "output value 1 is nan");
    expect_failure(&states_type, 1, "setup", "2 continuous states but no derivatives");
    expect_failure(&bare_type, 1, "descriptor", "needs a namespace");
    expect_failure(&badname_type, 0, "descriptor", "not identifiers joined by dots");
    expect_failure(&bad_default_type, 1, "descriptor", "the default '2*(' of parameter 'k'");
    expect_failure(&wrong_jacobian_type, 1, "extensions",
                   "lb.jacobian: d(dx1)/d(x1) is -2, central differences give -3");
    CHECK(run(&example_type, NULL, 0, 1, &c, &res) == LB_OK);
    CHECK(res.skipped == 0 && res.failures == 0);
    /* A bare name is fine for a built-in. */
    CHECK(run(&bare_type, NULL, 0, 0, &c, &res) == LB_OK);
}

/* A required parameter without a value is reported as skipped, not passed silently. */
static void test_required_skipped(void)
{
    lb_context *ctx = lb_context_create(NULL);
    const lb_block_type *t = ctx ? lb_context_find_type(ctx, "StateSpace") : NULL;
    lb_conformance_result res;
    collect c;
    CHECK(t != NULL);
    if (t) {
        CHECK(run(t, NULL, 0, 0, &c, &res) == LB_OK);
        CHECK(res.skipped == 1);
        CHECK(strstr(c.text, "SKIP StateSpace: run time: parameter 'A' is required") != NULL);
    }
    lb_context_destroy(ctx);
}

int main(void)
{
    test_broken_blocks();
    test_required_skipped();
    test_builtins();
    test_extra_parameters();
    return lb_test_report("conformance");
}
