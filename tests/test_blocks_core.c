/*
 * Tests of the core block library, driven through the block ABI alone: the engine's single-block
 * runner (engine/core/runner.h) evaluates the parameters, calls setup and lays the instance out
 * as the engine would, and every expected value is a
 * closed form computed by hand in the comment next to it, or is computed independently of the
 * block (transfer functions evaluated from their coefficients, a closed-form step response).
 */
#include "blocks/core/core.h"
#include "engine/core/runner.h"
#include "testlib.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TB_CAP 8

/* ---- harness: the engine's single-block runner (engine/core/runner.h) --------------------- */

typedef lb_runner tb;

/* What the fake expression compiler of test_fcn was given. */
typedef struct fake_fn {
    int n_vars;
    int total; /* packed width */
    char names[TB_CAP][8];
    char text[64];
} fake_fn;
static fake_fn fake;

static lb_expr_fn *compile_null(void *data, const char *text, const char *const *vars,
                                const int *widths, int n_vars)
{
    (void)text;
    (void)vars;
    (void)widths;
    (void)n_vars;
    ((tb *)data)->host.log(data, LB_LOG_ERROR, "stub compiler");
    return NULL;
}

/* A fake compiler: records its arguments; the "expression" is t + sum_k (k + 1) * var_k over the
 * packed variables. */
static lb_expr_fn *compile_fake(void *data, const char *text, const char *const *vars,
                                const int *widths, int n_vars)
{
    (void)data;
    fake.n_vars = n_vars;
    fake.total = 0;
    snprintf(fake.text, sizeof fake.text, "%s", text);
    for (int i = 0; i < n_vars && i < TB_CAP; i++) {
        snprintf(fake.names[i], sizeof fake.names[i], "%s", vars[i]);
        fake.total += widths != NULL ? widths[i] : 1;
    }
    return (lb_expr_fn *)(void *)&fake;
}

static double eval_fake(const lb_expr_fn *fn, double time, const double *vars)
{
    const fake_fn *f = (const fake_fn *)(const void *)fn;
    double acc = time;
    for (int k = 0; k < f->total; k++) {
        acc += (k + 1) * vars[k];
    }
    return acc;
}

static int param_index(const tb *t, const char *name)
{
    int k = lb__runner_param_index(t, name);
    if (k < 0) {
        fprintf(stderr, "test bug: %s has no parameter %s\n", t->type->name, name);
        abort();
    }
    return k;
}

/* Start a block of the given type with its descriptor defaults (required ones left empty). */
static void tb_begin(tb *t, const lb_block_type *type)
{
    char msg[256];
    if (lb__runner_begin(t, type, "test") != LB_OK ||
        lb__runner_defaults(t, msg, sizeof msg) != LB_OK) {
        fprintf(stderr, "test bug: %s: a default does not evaluate\n", type->name);
        abort();
    }
}

/* Set a parameter from text as written in a diagram, such as "[1 2; 3 4]". */
static void tb_set(tb *t, const char *name, const char *value)
{
    char msg[256];
    if (lb__runner_param(t, param_index(t, name), value, 1, msg, sizeof msg) != LB_OK) {
        fprintf(stderr, "test bug: %s = '%s': %s\n", name, value, msg);
        abort();
    }
}

static void tb_str(tb *t, const char *name, const char *value)
{
    tb_set(t, name, value);
}

/* Run setup with the given connected input widths (n of them; for fixed ports n must match). */
static lb_status tb_setup_widths(tb *t, int final, int n, const int *widths)
{
    return lb__runner_setup(t, final, n, widths);
}

static lb_status tb_setup(tb *t, int n, ...)
{
    int widths[TB_CAP] = {0};
    va_list ap;
    va_start(ap, n);
    for (int i = 0; i < n; i++) {
        widths[i] = va_arg(ap, int);
    }
    va_end(ap);
    return tb_setup_widths(t, 1, n, widths);
}

static int ft(const tb *t, int o, int i)
{
    return t->sh.ft[o * t->sh.n_in + i];
}

/* Allocate the run-time buffers the engine would, and call init. */
static lb_status tb_init(tb *t)
{
    if (lb__runner_alloc(t) != LB_OK) {
        return LB_ERR_NOMEM;
    }
    return lb__runner_init(t);
}

/* The instance goes; the parameters stay for the next setup. */
static void tb_free(tb *t)
{
    lb__runner_release(t);
}

/* Everything goes. */
static void tb_end(tb *t)
{
    lb__runner_free(t);
}

static void tb_u(tb *t, int i, int n, ...)
{
    va_list ap;
    va_start(ap, n);
    for (int j = 0; j < n; j++) {
        t->u[i][j] = va_arg(ap, double);
    }
    va_end(ap);
}

/* The outputs at a major step: the engine calls event (which sets the modes) before output. */
static double tb_out(tb *t, double time, int o, int j)
{
    t->b.t = time;
    t->b.t_major = time;
    if (t->type->event != NULL) {
        CHECK(t->type->event(&t->b) == LB_OK);
    }
    CHECK(t->type->output(&t->b) == LB_OK);
    return t->y[o][j];
}

static int has_error(const tb *t, lb_status rc, const char *text)
{
    if (rc != LB_ERROR || strstr(t->log, text) == NULL) {
        fprintf(stderr, "  expected error containing \"%s\", got rc %d: \"%s\"\n", text, (int)rc,
                t->log);
        return 0;
    }
    return 1;
}

/* ---- library ------------------------------------------------------------------------------- */

static void test_library(void)
{
    const lb_library *lib = &lb_core_library;
    CHECK(lib->struct_size == sizeof(lb_library));
    CHECK(lib->abi_version == LB_ABI_VERSION);
    CHECK(strcmp(lib->name, "core") == 0);
    CHECK(lib->n_types == 38); /* every core type; update when one is added */
    for (int k = 0; k < lib->n_types; k++) {
        const lb_block_type *ty = lib->types[k];
        tb t;
        CHECK(ty->struct_size == sizeof(lb_block_type));
        CHECK(ty->abi_version == LB_ABI_VERSION);
        CHECK(ty->setup != NULL && ty->output != NULL);
        CHECK(ty->doc != NULL && strlen(ty->doc) > 20);
        for (int j = 0; j < k; j++) {
            CHECK(strcmp(lib->types[j]->name, ty->name) != 0);
        }
        for (int p = 0; p < ty->n_params; p++) {
            CHECK(ty->params[p].doc != NULL && ty->params[p].doc[0] != '\0');
        }
        for (int p = 0; p < (ty->n_inputs < 0 ? 1 : ty->n_inputs); p++) {
            CHECK(ty->inputs[p].doc != NULL && ty->inputs[p].name != NULL);
        }
        for (int p = 0; p < (ty->n_outputs < 0 ? 1 : ty->n_outputs); p++) {
            CHECK(ty->outputs[p].doc != NULL && ty->outputs[p].name != NULL);
        }
        tb_begin(&t, ty); /* aborts when a default does not evaluate */
        tb_end(&t);
    }
}

/* ---- sources ------------------------------------------------------------------------------- */

static void test_sources(void)
{
    tb t;

    tb_begin(&t, &lb_block_Constant);
    tb_set(&t, "value", "[1 2; 3 4]");
    CHECK(tb_setup(&t, 0) == LB_OK);
    CHECK(t.sh.out_w[0] == 4);
    CHECK(t.sh.st.kind == LB_SAMPLE_CONSTANT);
    CHECK(tb_init(&t) == LB_OK);
    CHECK(tb_out(&t, 0, 0, 2) == 3.0); /* row-major: [1 2 3 4] */
    tb_free(&t);
    tb_set(&t, "value", "[]");
    CHECK(has_error(&t, tb_setup(&t, 0), "parameter 'value' must not be empty"));

    tb_end(&t);
    tb_begin(&t, &lb_block_Step);
    tb_set(&t, "time", "2");
    tb_set(&t, "before", "[1 2 3]");
    tb_set(&t, "after", "-1");
    CHECK(tb_setup(&t, 0) == LB_OK);
    CHECK(t.sh.out_w[0] == 3);
    CHECK(t.sh.st.kind == LB_SAMPLE_CONTINUOUS);
    CHECK(tb_init(&t) == LB_OK);
    CHECK(tb_out(&t, 1.999, 0, 1) == 2.0);
    CHECK(tb_out(&t, 2.0, 0, 1) == -1.0); /* after from t >= time */
    /* Inside the step that ends on the step time, a trial point at t = 2 still sees 'before':
     * the piece comes from the step's start (t_major). */
    t.b.t_major = 1.9;
    t.b.t = 2.0;
    CHECK(t.type->output(&t.b) == LB_OK && t.y[0][1] == 2.0);
    tb_free(&t);
    tb_set(&t, "after", "[1 2]");
    CHECK(has_error(&t, tb_setup(&t, 0), "parameter 'after' must be a scalar or have 3 elements"));

    tb_end(&t);
    tb_begin(&t, &lb_block_Ramp);
    tb_set(&t, "slope", "2");
    tb_set(&t, "start", "1");
    tb_set(&t, "initial", "[0.5 -1]");
    CHECK(tb_setup(&t, 0) == LB_OK && t.sh.out_w[0] == 2);
    CHECK(tb_init(&t) == LB_OK);
    CHECK_NEAR(tb_out(&t, 0.5, 0, 0), 0.5, 0);     /* before start: initial */
    CHECK_NEAR(tb_out(&t, 3.0, 0, 0), 4.5, 1e-15); /* 0.5 + 2 (3 - 1) */
    CHECK_NEAR(tb_out(&t, 3.0, 0, 1), 3.0, 1e-15); /* -1 + 2 (3 - 1) */
    tb_free(&t);

    tb_end(&t);
    tb_begin(&t, &lb_block_Sine);
    tb_set(&t, "amplitude", "2");
    tb_set(&t, "frequency", "[3 1]");
    tb_set(&t, "phase", "0.5");
    tb_set(&t, "bias", "1");
    CHECK(tb_setup(&t, 0) == LB_OK && t.sh.out_w[0] == 2);
    CHECK(tb_init(&t) == LB_OK);
    CHECK_NEAR(tb_out(&t, 0.7, 0, 0), 2 * sin(3 * 0.7 + 0.5) + 1, 1e-15);
    CHECK_NEAR(tb_out(&t, 0.7, 0, 1), 2 * sin(0.7 + 0.5) + 1, 1e-15);
    tb_free(&t);

    tb_end(&t);
    tb_begin(&t, &lb_block_Clock);
    CHECK(tb_setup(&t, 0) == LB_OK && t.sh.out_w[0] == 1);
    CHECK(tb_init(&t) == LB_OK);
    CHECK(tb_out(&t, 1.25, 0, 0) == 1.25);
    tb_free(&t);
    tb_end(&t);
}

static void test_time_table(void)
{
    tb t;
    tb_begin(&t, &lb_block_TimeTable);
    tb_set(&t, "times", "[0 1 3]");
    tb_set(&t, "values", "[0 10 30]");
    CHECK(tb_setup(&t, 0) == LB_OK && t.sh.out_w[0] == 1);
    CHECK(tb_init(&t) == LB_OK);
    CHECK(tb_out(&t, -1.0, 0, 0) == 0.0);           /* held before times(1) */
    CHECK_NEAR(tb_out(&t, 0.5, 0, 0), 5.0, 1e-14);  /* halfway 0..10 */
    CHECK(tb_out(&t, 1.0, 0, 0) == 10.0);           /* on a breakpoint */
    CHECK_NEAR(tb_out(&t, 2.5, 0, 0), 25.0, 1e-14); /* 10 + 0.75 * 20 */
    CHECK(tb_out(&t, 9.0, 0, 0) == 30.0);           /* held after times(n) */
    tb_free(&t);

    /* Matrix values: row k is the output at times(k). */
    tb_set(&t, "values", "[0 1; 10 -1; 30 -3]");
    CHECK(tb_setup(&t, 0) == LB_OK && t.sh.out_w[0] == 2);
    CHECK(tb_init(&t) == LB_OK);
    CHECK_NEAR(tb_out(&t, 2.0, 0, 0), 20.0, 1e-14);
    CHECK_NEAR(tb_out(&t, 2.0, 0, 1), -2.0, 1e-14);
    CHECK_NEAR(tb_out(&t, 0.25, 0, 1), 0.5, 1e-14); /* 1 + 0.25 (-1 - 1) */
    CHECK(tb_out(&t, 5.0, 0, 1) == -3.0);
    tb_free(&t);

    tb_set(&t, "times", "[0 1 1]");
    CHECK(has_error(&t, tb_setup(&t, 0), "parameter 'times' must be strictly increasing"));
    tb_set(&t, "times", "[0 1 2 3]");
    CHECK(has_error(&t, tb_setup(&t, 0), "must be a vector of 4 elements or a 4 x m matrix"));
    tb_end(&t);
}

/* ---- math ---------------------------------------------------------------------------------- */

static void test_gain(void)
{
    tb t;
    tb_begin(&t, &lb_block_Gain);
    tb_set(&t, "K", "3");
    CHECK(tb_setup_widths(&t, 0, 1, (int[]){0}) == LB_OK && t.sh.out_w[0] == 0);
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.out_w[0] == 2);
    CHECK(t.sh.st.kind == LB_SAMPLE_INHERITED);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 1.5, -2.0);
    CHECK(tb_out(&t, 0, 0, 1) == -6.0);
    tb_free(&t);

    tb_set(&t, "K", "[1 2 3]");
    CHECK(tb_setup(&t, 1, 3) == LB_OK && t.sh.out_w[0] == 3);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 3, 1.0, 1.0, 2.0);
    CHECK(tb_out(&t, 0, 0, 2) == 6.0);
    tb_free(&t);
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.in_w[0] == 3); /* width 2 replaced: mismatch */

    /* Matrix: y = K u with K 2 x 3. */
    tb_set(&t, "K", "[1 2 3; 4 5 6]");
    CHECK(tb_setup(&t, 1, 3) == LB_OK && t.sh.out_w[0] == 2);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 3, 1.0, 0.0, -1.0);
    CHECK(tb_out(&t, 0, 0, 0) == -2.0); /* 1 - 3 */
    CHECK(t.y[0][1] == -2.0);           /* 4 - 6 */
    tb_free(&t);

    /* Forced elementwise: the matrix is taken row by row. */
    tb_str(&t, "multiplication", "elementwise");
    CHECK(tb_setup(&t, 1, 6) == LB_OK && t.sh.out_w[0] == 6);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 6, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0);
    CHECK(tb_out(&t, 0, 0, 4) == 10.0);
    tb_free(&t);

    /* Forced matrix with a row vector: a dot product. */
    tb_str(&t, "multiplication", "matrix");
    tb_set(&t, "K", "[1 2 3]");
    CHECK(tb_setup(&t, 1, 3) == LB_OK && t.sh.out_w[0] == 1);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 3, 1.0, 1.0, 1.0);
    CHECK(tb_out(&t, 0, 0, 0) == 6.0);
    tb_free(&t);

    tb_str(&t, "multiplication", "dot");
    CHECK(has_error(&t, tb_setup(&t, 1, 3), "parameter 'multiplication' must be \"auto\""));
    tb_end(&t);
}

static void test_sum_product(void)
{
    tb t;
    tb_begin(&t, &lb_block_Sum);
    tb_str(&t, "signs", "+-");
    CHECK(tb_setup_widths(&t, 0, 2, (int[]){1, 0}) == LB_OK && t.sh.out_w[0] == 0);
    CHECK(tb_setup(&t, 2, 3, 1) == LB_OK);
    CHECK(t.sh.n_in == 2 && t.sh.out_w[0] == 3);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 3, 1.0, 2.0, 3.0);
    tb_u(&t, 1, 1, 0.5);
    CHECK(tb_out(&t, 0, 0, 0) == 0.5 && t.y[0][2] == 2.5); /* scalar broadcast */
    tb_free(&t);

    tb_str(&t, "signs", "|+-+");
    CHECK(tb_setup(&t, 3, 1, 1, 1) == LB_OK && t.sh.n_in == 3 && t.sh.out_w[0] == 1);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 1, 1.0);
    tb_u(&t, 1, 1, 2.0);
    tb_u(&t, 2, 1, 4.0);
    CHECK(tb_out(&t, 0, 0, 0) == 3.0);
    tb_free(&t);

    /* One input: the sum of its elements. */
    tb_str(&t, "signs", "-");
    CHECK(tb_setup(&t, 1, 3) == LB_OK && t.sh.out_w[0] == 1);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 3, 1.0, 2.0, 4.0);
    CHECK(tb_out(&t, 0, 0, 0) == -7.0);
    tb_free(&t);

    tb_str(&t, "signs", "++");
    CHECK(tb_setup(&t, 2, 2, 3) == LB_OK && t.sh.in_w[0] == 2 && t.sh.in_w[1] == 2);
    tb_str(&t, "signs", "+*");
    CHECK(has_error(&t, tb_setup(&t, 2, 1, 1), "parameter 'signs' must list one '+' or '-'"));

    tb_end(&t);
    tb_begin(&t, &lb_block_Product);
    tb_str(&t, "ops", "*/*");
    CHECK(tb_setup(&t, 3, 2, 1, 2) == LB_OK && t.sh.out_w[0] == 2);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 3.0, 4.0);
    tb_u(&t, 1, 1, 2.0);
    tb_u(&t, 2, 2, 5.0, -1.0);
    CHECK(tb_out(&t, 0, 0, 0) == 7.5 && t.y[0][1] == -2.0); /* 3/2*5, 4/2*(-1) */
    tb_free(&t);
    tb_str(&t, "ops", "/");
    CHECK(tb_setup(&t, 1, 3) == LB_OK && t.sh.out_w[0] == 1);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 3, 2.0, 4.0, 0.5);
    CHECK(tb_out(&t, 0, 0, 0) == 0.25); /* 1 / (2 * 4 * 0.5) */
    tb_free(&t);
    tb_str(&t, "ops", "");
    CHECK(has_error(&t, tb_setup(&t, 0), "parameter 'ops' must list one '*' or '/'"));
    tb_end(&t);
}

static void test_elementwise(void)
{
    tb t;
    tb_begin(&t, &lb_block_Abs);
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.out_w[0] == 2);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, -2.5, 1.0);
    CHECK(tb_out(&t, 0, 0, 0) == 2.5 && t.y[0][1] == 1.0);
    tb_free(&t);

    tb_end(&t);
    tb_begin(&t, &lb_block_Sign);
    CHECK(tb_setup(&t, 1, 3) == LB_OK && t.sh.out_w[0] == 3);
    CHECK(t.sh.st.kind == LB_SAMPLE_INHERITED);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 3, -0.1, 0.0, 7.0);
    CHECK(tb_out(&t, 0, 0, 0) == -1.0 && t.y[0][1] == 0.0 && t.y[0][2] == 1.0);
    tb_free(&t);

    tb_end(&t);
    tb_begin(&t, &lb_block_Lookup1D);
    tb_set(&t, "x", "[-1 0 2]");
    tb_set(&t, "y", "[4 0 2]");
    CHECK(tb_setup(&t, 1, 4) == LB_OK && t.sh.out_w[0] == 4);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 4, -5.0, -0.5, 1.5, 3.0);
    CHECK(tb_out(&t, 0, 0, 0) == 4.0); /* clamped below */
    CHECK_NEAR(t.y[0][1], 2.0, 1e-15); /* halfway 4..0 */
    CHECK_NEAR(t.y[0][2], 1.5, 1e-15); /* 0 + 0.75 * 2 */
    CHECK(t.y[0][3] == 2.0);           /* clamped above */
    tb_free(&t);
    tb_set(&t, "y", "[4 0]");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'y' must have as many elements as 'x'"));

    tb_end(&t);
    tb_begin(&t, &lb_block_DeadZone);
    CHECK(tb_setup(&t, 1, 3) == LB_OK);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 3, -2.0, 0.3, 1.0);
    CHECK(tb_out(&t, 0, 0, 0) == -1.5 && t.y[0][1] == 0.0 && t.y[0][2] == 0.5);
    tb_free(&t);
    tb_set(&t, "lower", "1");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'lower' (1) must not exceed 'upper'"));
    tb_set(&t, "lower", "[-1 -2]");
    CHECK(has_error(&t, tb_setup(&t, 1, 3), "parameter 'lower' must be a scalar or have 3"));

    tb_end(&t);
    tb_begin(&t, &lb_block_Saturation);
    tb_set(&t, "upper", "[1 2]");
    CHECK(tb_setup(&t, 1, 2) == LB_OK);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 5.0, 5.0);
    CHECK(tb_out(&t, 0, 0, 0) == 1.0 && t.y[0][1] == 2.0);
    tb_u(&t, 0, 2, -5.0, 0.5);
    CHECK(tb_out(&t, 0, 0, 0) == -1.0 && t.y[0][1] == 0.5);
    tb_free(&t);
    tb_end(&t);
}

static void test_fcn(void)
{
    tb t;
    tb_begin(&t, &lb_block_Fcn);
    tb_str(&t, "expr", "u(1) + 2*u(2)");
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.out_w[0] == 1 && t.sh.n_in == 1);
    CHECK(ft(&t, 0, 0) == 1);
    /* The engine's compiler: u = (3, 5) gives 3 + 2*5 = 13. */
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 3.0, 5.0);
    CHECK(tb_out(&t, 0.5, 0, 0) == 13.0);
    tb_free(&t);
    t.host.expr_compile = compile_null;
    CHECK(tb_init(&t) == LB_ERROR); /* the compiler returned NULL */
    tb_free(&t);

    t.host.expr_compile = compile_fake;
    t.host.expr_eval = eval_fake;
    CHECK(tb_init(&t) == LB_OK);
    CHECK(fake.n_vars == 1 && strcmp(fake.names[0], "u") == 0 && fake.total == 2);
    CHECK(strcmp(fake.text, "u(1) + 2*u(2)") == 0);
    tb_u(&t, 0, 2, 3.0, 5.0);
    CHECK(tb_out(&t, 0.5, 0, 0) == 13.5); /* fake: t + 1*3 + 2*5 */
    tb_free(&t);

    /* Three inputs packed one after another as u1, u2, u3. */
    tb_set(&t, "inputs", "3");
    CHECK(tb_setup(&t, 3, 1, 2, 1) == LB_OK && t.sh.n_in == 3);
    CHECK(tb_init(&t) == LB_OK);
    CHECK(fake.n_vars == 3 && strcmp(fake.names[2], "u3") == 0 && fake.total == 4);
    tb_u(&t, 0, 1, 1.0);
    tb_u(&t, 1, 2, 2.0, 3.0);
    tb_u(&t, 2, 1, 4.0);
    CHECK(tb_out(&t, 0, 0, 0) == 1.0 + 4.0 + 9.0 + 16.0);
    tb_free(&t);

    /* Several inputs wider than the stack buffer in total are refused (output() may not use
     * work memory as scratch); one wide vector input is fine. */
    tb_set(&t, "inputs", "2");
    CHECK(has_error(&t, tb_setup(&t, 2, 150, 50),
                    "the inputs total 200 values, more than the 128 several inputs may have"));
    tb_free(&t);

    tb_set(&t, "inputs", "0");
    CHECK(has_error(&t, tb_setup(&t, 0), "parameter 'inputs' must be an integer >= 1"));
    tb_set(&t, "inputs", "1");
    tb_str(&t, "expr", "");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'expr' must not be empty"));
    tb_end(&t);
}

static void test_routing(void)
{
    tb t;
    tb_begin(&t, &lb_block_Mux);
    tb_set(&t, "inputs", "3");
    CHECK(tb_setup_widths(&t, 0, 3, (int[]){2, 0, 1}) == LB_OK && t.sh.out_w[0] == 0);
    CHECK(tb_setup(&t, 3, 2, 1, 3) == LB_OK && t.sh.n_in == 3 && t.sh.out_w[0] == 6);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 1.0, 2.0);
    tb_u(&t, 1, 1, 3.0);
    tb_u(&t, 2, 3, 4.0, 5.0, 6.0);
    tb_out(&t, 0, 0, 0);
    for (int j = 0; j < 6; j++) {
        CHECK(t.y[0][j] == j + 1.0);
    }
    tb_free(&t);
    tb_set(&t, "inputs", "[2 2]");
    CHECK(tb_setup(&t, 2, 2, 3) == LB_OK && t.sh.in_w[1] == 2 && t.sh.out_w[0] == 4);
    tb_set(&t, "inputs", "[2 0.5]");
    CHECK(has_error(&t, tb_setup(&t, 2, 2, 1), "parameter 'inputs' must be a count >= 1"));

    tb_end(&t);
    tb_begin(&t, &lb_block_Demux);
    tb_set(&t, "outputs", "3");
    CHECK(tb_setup(&t, 1, 6) == LB_OK && t.sh.n_out == 3 && t.sh.out_w[2] == 2);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 6, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
    CHECK(tb_out(&t, 0, 1, 0) == 3.0 && t.y[2][1] == 6.0);
    tb_free(&t);
    CHECK(has_error(&t, tb_setup(&t, 1, 5), "input width 5 cannot be split evenly into 3"));
    tb_set(&t, "outputs", "[1 3]");
    CHECK(tb_setup(&t, 1, 4) == LB_OK && t.sh.n_out == 2 && t.sh.out_w[1] == 3);
    CHECK(tb_setup(&t, 1, 5) == LB_OK && t.sh.in_w[0] == 4); /* mismatch left to the engine */

    tb_end(&t);
    tb_begin(&t, &lb_block_Switch);
    tb_set(&t, "threshold", "0.5");
    CHECK(tb_setup(&t, 3, 2, 1, 2) == LB_OK && t.sh.out_w[0] == 2);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 1.0, 2.0);
    tb_u(&t, 1, 1, 0.5);
    tb_u(&t, 2, 2, -1.0, -2.0);
    CHECK(tb_out(&t, 0, 0, 1) == 2.0); /* 0.5 >= 0.5 selects u1 */
    t.u[1][0] = 0.4;
    CHECK(tb_out(&t, 0, 0, 1) == -2.0);
    tb_free(&t);
    CHECK(tb_setup(&t, 3, 2, 2, 2) == LB_OK);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 1.0, 2.0);
    tb_u(&t, 1, 2, 1.0, 0.0);
    tb_u(&t, 2, 2, -1.0, -2.0);
    CHECK(tb_out(&t, 0, 0, 0) == 1.0 && t.y[0][1] == -2.0); /* elementwise control */
    tb_free(&t);
    CHECK(tb_setup(&t, 3, 2, 3, 1) == LB_OK && t.sh.in_w[1] == 2 && t.sh.in_w[2] == 2);

    tb_end(&t);
    tb_begin(&t, &lb_block_MinMax);
    CHECK(tb_setup(&t, 1, 3) == LB_OK && t.sh.out_w[0] == 1);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 3, 2.0, -4.0, 1.0);
    CHECK(tb_out(&t, 0, 0, 0) == -4.0);
    tb_free(&t);
    tb_str(&t, "function", "max");
    tb_set(&t, "inputs", "2");
    CHECK(tb_setup(&t, 2, 3, 1) == LB_OK && t.sh.out_w[0] == 3);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 3, 2.0, -4.0, 1.0);
    tb_u(&t, 1, 1, 1.5);
    CHECK(tb_out(&t, 0, 0, 0) == 2.0 && t.y[0][1] == 1.5 && t.y[0][2] == 1.5);
    tb_free(&t);
    tb_str(&t, "function", "median");
    CHECK(has_error(&t, tb_setup(&t, 2, 1, 1), "parameter 'function' must be \"min\" or \"max\""));
    tb_end(&t);
}

/* ---- continuous ---------------------------------------------------------------------------- */

static void test_integrator(void)
{
    tb t;
    tb_begin(&t, &lb_block_Integrator);
    tb_set(&t, "x0", "[1 2]");
    CHECK(tb_setup_widths(&t, 0, 1, (int[]){0}) == LB_OK && t.sh.out_w[0] == 2);
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.nx == 2 && ft(&t, 0, 0) == 0);
    CHECK(t.sh.st.kind == LB_SAMPLE_CONTINUOUS);
    CHECK(tb_init(&t) == LB_OK && t.x[0] == 1.0 && t.x[1] == 2.0);
    tb_u(&t, 0, 2, -3.0, 4.0);
    CHECK(t.type->derivatives(&t.b) == LB_OK && t.dx[0] == -3.0 && t.dx[1] == 4.0);
    CHECK(tb_out(&t, 0, 0, 1) == 2.0);
    tb_free(&t);
    CHECK(tb_setup(&t, 1, 3) == LB_OK && t.sh.in_w[0] == 2);

    /* Scalar x0 broadcast to the input width, with limits [-1, 1]. */
    tb_set(&t, "x0", "0.5");
    tb_set(&t, "lower", "-1");
    tb_set(&t, "upper", "[1 2 3]");
    CHECK(tb_setup(&t, 1, 3) == LB_OK && t.sh.nx == 3);
    CHECK(tb_init(&t) == LB_OK && t.x[2] == 0.5);
    t.x[0] = 1.0;  /* at the upper limit */
    t.x[1] = -1.0; /* at the lower limit */
    t.x[2] = 3.5;  /* beyond the upper limit (a fixed step overshot) */
    tb_u(&t, 0, 3, 2.0, -2.0, -1.0);
    /* The modes are set at the major step (event), and derivatives uses only them. */
    CHECK(t.type->event(&t.b) == LB_OK && t.x[2] == 3.0 && t.b.x_changed == 1); /* put back */
    CHECK(t.type->derivatives(&t.b) == LB_OK);
    CHECK(t.dx[0] == 0.0 && t.dx[1] == 0.0); /* anti-windup */
    CHECK(t.dx[2] == -1.0);                  /* leaving the limit is allowed */
    tb_u(&t, 0, 3, -2.0, 2.0, 1.0);
    CHECK(t.type->event(&t.b) == LB_OK);
    CHECK(t.type->derivatives(&t.b) == LB_OK && t.dx[0] == -2.0 && t.dx[1] == 2.0);
    CHECK(t.dx[2] == 0.0);
    CHECK(tb_out(&t, 0, 0, 2) == 3.0); /* held on the limit */
    t.x[2] = 3.5;                      /* a state beyond a limit, as a trial point might give */
    CHECK(t.type->output(&t.b) == LB_OK && t.x[2] == 3.5); /* outputs is pure */
    t.b.x_changed = 0;
    CHECK(t.type->update(&t.b) == LB_OK && t.x[2] == 3.0 && t.b.x_changed == 1);
    t.b.x_changed = 0;
    CHECK(t.type->update(&t.b) == LB_OK && t.b.x_changed == 0);
    tb_free(&t);

    tb_set(&t, "x0", "[0 2.5 0]");
    CHECK(has_error(&t, tb_setup(&t, 1, 3), "parameter 'x0' (element 2 = 2.5) must lie within"));
    tb_set(&t, "x0", "0");
    tb_set(&t, "upper", "[1 2]");
    CHECK(has_error(&t, tb_setup(&t, 1, 3), "parameter 'upper' must be a scalar or have 3"));
    tb_set(&t, "upper", "-2");
    CHECK(has_error(&t, tb_setup(&t, 1, 3), "parameter 'lower' (-1) must not exceed 'upper' (-2)"));
    tb_end(&t);
}

/* Horner evaluation of a polynomial in descending powers. */
static double polyval(const double *c, int n, double s)
{
    double acc = 0.0;
    for (int k = 0; k < n; k++) {
        acc = acc * s + c[k];
    }
    return acc;
}

/* Extract (A, B, C, D) of a SISO block through its callbacks (unit state and input vectors),
 * then evaluate C (sI - A)^-1 B + D at real s by Gaussian elimination. The block must have been
 * set up and initialized. */
static double realized_value(tb *t, double s)
{
    int n = t->b.n_x > 0 ? t->b.n_x : t->b.n_z;
    double *state = t->b.n_x > 0 ? t->x : t->z;
    double M[8][9], c[8], d = 0.0;
    for (int j = 0; j <= n; j++) {
        for (int i = 0; i < n; i++) {
            state[i] = i == j ? 1.0 : 0.0;
        }
        t->u[0][0] = j == n ? 1.0 : 0.0;
        tb_out(t, 0, 0, 0);
        if (j < n) {
            c[j] = t->y[0][0];
        } else {
            d = t->y[0][0];
        }
        if (t->b.n_x > 0) {
            t->type->derivatives(&t->b);
            for (int i = 0; i < n; i++) {
                /* column j of (sI - A), or B as the right-hand side */
                M[i][j] = j < n ? (i == j ? s : 0.0) - t->dx[i] : t->dx[i];
            }
        } else if (n > 0) {
            t->type->update(&t->b);
            for (int i = 0; i < n; i++) {
                M[i][j] = j < n ? (i == j ? s : 0.0) - t->z[i] : t->z[i];
            }
        }
    }
    for (int k = 0; k < n; k++) { /* forward elimination with partial pivoting */
        int p = k;
        for (int i = k + 1; i < n; i++) {
            p = fabs(M[i][k]) > fabs(M[p][k]) ? i : p;
        }
        for (int j = 0; j <= n; j++) {
            double tmp = M[k][j];
            M[k][j] = M[p][j];
            M[p][j] = tmp;
        }
        for (int i = k + 1; i < n; i++) {
            double f = M[i][k] / M[k][k];
            for (int j = k; j <= n; j++) {
                M[i][j] -= f * M[k][j];
            }
        }
    }
    for (int k = n - 1; k >= 0; k--) {
        for (int j = k + 1; j < n; j++) {
            M[k][n] -= M[k][j] * M[j][n];
        }
        M[k][n] /= M[k][k];
    }
    for (int k = 0; k < n; k++) {
        d += c[k] * M[k][n];
    }
    return d;
}

static void check_tf(const char *num_text, const double *num, int nn, const char *den_text,
                     const double *den, int nd, int feedthrough)
{
    static const double points[] = {0.3, 2.0, -0.7, 5.5};
    tb t;
    tb_begin(&t, &lb_block_TransferFcn);
    tb_set(&t, "num", num_text);
    tb_set(&t, "den", den_text);
    CHECK(tb_setup(&t, 1, 1) == LB_OK);
    CHECK(t.sh.nx == nd - 1 && t.sh.out_w[0] == 1);
    CHECK(ft(&t, 0, 0) == feedthrough);
    CHECK(tb_init(&t) == LB_OK);
    for (int k = 0; k < 4; k++) {
        double s = points[k];
        CHECK_NEAR(realized_value(&t, s), polyval(num, nn, s) / polyval(den, nd, s), 1e-12);
    }
    tb_free(&t);
    tb_end(&t);
}

/* Step response of wn^2 / (s^2 + 2 zeta wn s + wn^2) by RK4 through the block's callbacks,
 * against the closed form 1 - exp(-zeta wn t) / sqrt(1 - zeta^2) sin(wd t + acos(zeta)),
 * wd = wn sqrt(1 - zeta^2) (shared/design/VALIDATION.md). */
static void test_tf_step_response(void)
{
    const double wn = 2.0, zeta = 0.3, h = 1e-3, wd = wn * sqrt(1 - zeta * zeta);
    double k[4][2], x0[2], worst = 0.0;
    tb t;
    tb_begin(&t, &lb_block_TransferFcn);
    tb_set(&t, "num", "4");
    tb_set(&t, "den", "[1 1.2 4]"); /* 2 zeta wn = 1.2, wn^2 = 4 */
    CHECK(tb_setup(&t, 1, 1) == LB_OK && tb_init(&t) == LB_OK);
    t.u[0][0] = 1.0;
    for (int step = 1; step <= 5000; step++) {
        double time, exact;
        x0[0] = t.x[0];
        x0[1] = t.x[1];
        for (int stage = 0; stage < 4; stage++) {
            double a = stage == 0 ? 0.0 : (stage == 3 ? h : h / 2);
            for (int i = 0; i < 2; i++) {
                t.x[i] = x0[i] + (stage == 0 ? 0.0 : a * k[stage - 1][i]);
            }
            t.type->derivatives(&t.b);
            k[stage][0] = t.dx[0];
            k[stage][1] = t.dx[1];
        }
        for (int i = 0; i < 2; i++) {
            t.x[i] = x0[i] + h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
        }
        time = step * h;
        exact = 1 - exp(-zeta * wn * time) / sqrt(1 - zeta * zeta) * sin(wd * time + acos(zeta));
        worst = fmax(worst, fabs(tb_out(&t, time, 0, 0) - exact));
    }
    CHECK(worst < 1e-10); /* RK4 at h = 1e-3: error of order h^4 */
    tb_free(&t);
    tb_end(&t);
}

static void test_transfer_fcn(void)
{
    tb t;
    check_tf("[2 3]", (const double[]){2, 3}, 2, "[4 8 12]", (const double[]){4, 8, 12}, 3, 0);
    check_tf("[1 2 3]", (const double[]){1, 2, 3}, 3, "[2 1 5]", (const double[]){2, 1, 5}, 3, 1);
    check_tf("[0 0 1]", (const double[]){1}, 1, "[1 2]", (const double[]){1, 2}, 2, 0);
    check_tf("[1 -1 0.5 2]", (const double[]){1, -1, 0.5, 2}, 4, "[1 3 3 1]",
             (const double[]){1, 3, 3, 1}, 4, 1);
    check_tf("3", (const double[]){3}, 1, "2", (const double[]){2}, 1, 1); /* pure gain 1.5 */

    /* The default 1 / (s + 1): x' = -x + u, y = x. */
    tb_begin(&t, &lb_block_TransferFcn);
    CHECK(tb_setup(&t, 1, 1) == LB_OK && tb_init(&t) == LB_OK);
    t.x[0] = 2.0;
    t.u[0][0] = 0.5;
    CHECK(t.type->derivatives(&t.b) == LB_OK && t.dx[0] == -1.5);
    CHECK(tb_out(&t, 0, 0, 0) == 2.0);
    tb_free(&t);
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.in_w[0] == 1);

    tb_set(&t, "den", "[0 1 1]");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'den' must have a nonzero leading"));
    tb_set(&t, "num", "[1 0 0]");
    tb_set(&t, "den", "[1 1]");
    CHECK(has_error(&t, tb_setup(&t, 1, 1),
                    "improper transfer function: degree of 'num' (2) exceeds degree of 'den' (1)"));
    tb_set(&t, "num", "[1 1; 1 1]");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'num' must be a non-empty vector"));
    test_tf_step_response();
    tb_end(&t);
}

static void test_zero_pole(void)
{
    static const double points[] = {0.3, 2.0, -0.7};
    tb t;

    /* 2 (s + 1) / ((s^2 + 2 s + 5)(s + 3)): poles -1 +/- 2i and -3. */
    tb_begin(&t, &lb_block_ZeroPole);
    tb_set(&t, "zeros", "-1");
    tb_set(&t, "poles", "[-1 2; -3 0]");
    tb_set(&t, "gain", "2");
    CHECK(tb_setup(&t, 1, 1) == LB_OK && t.sh.nx == 3 && ft(&t, 0, 0) == 0);
    CHECK(tb_init(&t) == LB_OK);
    for (int k = 0; k < 3; k++) {
        double s = points[k];
        double exact = 2 * (s + 1) / ((s * s + 2 * s + 5) * (s + 3));
        CHECK_NEAR(realized_value(&t, s), exact, 1e-12);
    }
    tb_free(&t);

    /* Both conjugates listed count once; zeros as a pair too: (s^2 + 1) / (s^2 + 2 s + 5). */
    tb_set(&t, "zeros", "[0 1; 0 -1]");
    tb_set(&t, "poles", "[-1 2; -1 -2]");
    tb_set(&t, "gain", "1");
    CHECK(tb_setup(&t, 1, 1) == LB_OK && t.sh.nx == 2 && ft(&t, 0, 0) == 1);
    CHECK(tb_init(&t) == LB_OK);
    for (int k = 0; k < 3; k++) {
        double s = points[k];
        CHECK_NEAR(realized_value(&t, s), (s * s + 1) / (s * s + 2 * s + 5), 1e-12);
    }
    tb_free(&t);

    /* Real vectors; no zeros: 3 / ((s + 1)(s + 2)). */
    tb_set(&t, "zeros", "[]");
    tb_set(&t, "poles", "[-1 -2]");
    tb_set(&t, "gain", "3");
    CHECK(tb_setup(&t, 1, 1) == LB_OK && t.sh.nx == 2);
    CHECK(tb_init(&t) == LB_OK);
    CHECK_NEAR(realized_value(&t, 0.5), 3 / (1.5 * 2.5), 1e-12);
    tb_free(&t);

    tb_set(&t, "zeros", "[1 2 3]");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "improper transfer function: 3 zeros exceed 2 poles"));
    tb_set(&t, "zeros", "[1 2 3; 4 5 6]");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'zeros' must be a vector of real roots"));
    tb_end(&t);
}

static void test_state_space(void)
{
    tb t;
    tb_begin(&t, &lb_block_StateSpace);
    tb_set(&t, "A", "[0 1; -2 -3]");
    tb_set(&t, "B", "[0; 1]");
    tb_set(&t, "C", "[1 0]");
    tb_set(&t, "D", "0");
    tb_set(&t, "x0", "[1 -1]");
    CHECK(tb_setup(&t, 1, 1) == LB_OK && t.sh.nx == 2 && t.sh.out_w[0] == 1);
    CHECK(ft(&t, 0, 0) == 0);
    CHECK(tb_init(&t) == LB_OK && t.x[0] == 1.0 && t.x[1] == -1.0);
    t.u[0][0] = 2.0;
    CHECK(t.type->derivatives(&t.b) == LB_OK);
    CHECK(t.dx[0] == -1.0 && t.dx[1] == -2.0 + 3.0 + 2.0); /* A x + B u */
    CHECK(tb_out(&t, 0, 0, 0) == 1.0);
    /* Against its transfer function 1 / (s^2 + 3 s + 2). */
    CHECK_NEAR(realized_value(&t, 0.5), 1 / (0.25 + 1.5 + 2), 1e-12);
    tb_free(&t);

    /* Two inputs, two outputs, D nonzero. */
    tb_set(&t, "B", "[1 0; 0 1]");
    tb_set(&t, "C", "[1 1; 0 2]");
    tb_set(&t, "D", "[0 1; 0 0]");
    tb_set(&t, "x0", "0.5");
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.out_w[0] == 2 && ft(&t, 0, 0) == 1);
    CHECK(tb_init(&t) == LB_OK && t.x[1] == 0.5);
    tb_u(&t, 0, 2, 3.0, 4.0);
    CHECK(tb_out(&t, 0, 0, 0) == 0.5 + 0.5 + 4.0 && t.y[0][1] == 1.0);
    tb_free(&t);
    CHECK(tb_setup(&t, 1, 3) == LB_OK && t.sh.in_w[0] == 2);

    tb_set(&t, "B", "[1 0 0; 0 1 0; 0 0 1]");
    CHECK(has_error(&t, tb_setup(&t, 1, 2), "parameter 'B' must be 2 x m"));
    tb_set(&t, "B", "[1 0; 0 1]");
    tb_set(&t, "D", "1");
    CHECK(has_error(&t, tb_setup(&t, 1, 2), "parameter 'D' must be 2 x 2, got 1 x 1"));
    tb_set(&t, "D", "0");
    tb_set(&t, "A", "[1 2 3; 4 5 6]");
    CHECK(has_error(&t, tb_setup(&t, 1, 2), "parameter 'A' must be square"));
    tb_set(&t, "A", "[0 1; -2 -3]");
    tb_set(&t, "x0", "[1 2 3]");
    CHECK(has_error(&t, tb_setup(&t, 1, 2), "parameter 'x0' must be a scalar or have 2 elements"));

    /* No states: a pure gain. */
    tb_set(&t, "A", "[]");
    tb_set(&t, "B", "[]");
    tb_set(&t, "C", "[]");
    tb_set(&t, "D", "[2 3]");
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.nx == 0 && t.sh.out_w[0] == 1);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 1.0, 1.0);
    CHECK(tb_out(&t, 0, 0, 0) == 5.0);
    tb_free(&t);
    tb_end(&t);
}

/* ---- discrete ------------------------------------------------------------------------------ */

static void test_sample_time(void)
{
    tb t;
    tb_begin(&t, &lb_block_ZeroOrderHold);
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.st.kind == LB_SAMPLE_INHERITED);
    CHECK(t.sh.out_w[0] == 2 && ft(&t, 0, 0) == 1);
    tb_set(&t, "sample_time", "0.1");
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.st.kind == LB_SAMPLE_DISCRETE);
    CHECK(t.sh.st.period == 0.1 && t.sh.st.offset == 0.0);
    tb_set(&t, "sample_time", "[0.1 0.05]");
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.st.offset == 0.05);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 1.0, 2.0);
    CHECK(tb_out(&t, 0.05, 0, 1) == 2.0);
    tb_free(&t);
    tb_set(&t, "sample_time", "0");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'sample_time' must be -1 (inherited)"));
    tb_set(&t, "sample_time", "-2");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'sample_time' must be -1"));
    tb_set(&t, "sample_time", "[0.1 0.1]");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "with 0 <= offset < period"));
    tb_end(&t);
}

static void test_unit_delay(void)
{
    tb t;
    tb_begin(&t, &lb_block_UnitDelay);
    tb_set(&t, "x0", "[1 2]");
    tb_set(&t, "sample_time", "0.5");
    CHECK(tb_setup(&t, 1, 2) == LB_OK && t.sh.nz == 2 && ft(&t, 0, 0) == 0);
    CHECK(t.sh.st.kind == LB_SAMPLE_DISCRETE && t.sh.st.period == 0.5);
    CHECK(tb_init(&t) == LB_OK);
    tb_u(&t, 0, 2, 5.0, 6.0);
    CHECK(tb_out(&t, 0, 0, 1) == 2.0); /* y[0] = x0 */
    CHECK(t.type->update(&t.b) == LB_OK);
    CHECK(tb_out(&t, 0.5, 0, 1) == 6.0); /* y[1] = u[0] */
    tb_free(&t);
    tb_set(&t, "x0", "0");
    CHECK(tb_setup(&t, 1, 3) == LB_OK && t.sh.nz == 3);
    tb_set(&t, "x0", "[]");
    CHECK(has_error(&t, tb_setup(&t, 1, 3), "parameter 'x0' must not be empty"));
    tb_end(&t);
}

static void test_discrete_tf(void)
{
    static const double points[] = {0.3, 2.0, -0.7};
    tb t;
    /* 1 / (z - 0.5): z[k+1] = 0.5 z[k] + u[k], y = z; a unit step gives y[k] = 2 (1 - 0.5^k). */
    tb_begin(&t, &lb_block_DiscreteTransferFcn);
    tb_set(&t, "den", "[1 -0.5]");
    tb_set(&t, "sample_time", "0.1");
    CHECK(tb_setup(&t, 1, 1) == LB_OK && t.sh.nz == 1 && ft(&t, 0, 0) == 0);
    CHECK(t.sh.nx == 0 && t.sh.st.kind == LB_SAMPLE_DISCRETE);
    CHECK(tb_init(&t) == LB_OK);
    t.u[0][0] = 1.0;
    for (int k = 0; k < 6; k++) {
        CHECK_NEAR(tb_out(&t, 0.1 * k, 0, 0), 2 * (1 - pow(0.5, k)), 1e-15);
        CHECK(t.type->update(&t.b) == LB_OK);
    }
    tb_free(&t);

    /* (z^2 + 0.2) / (2 z^2 - z + 0.3), biproper, against direct evaluation at real z. */
    tb_set(&t, "num", "[1 0 0.2]");
    tb_set(&t, "den", "[2 -1 0.3]");
    CHECK(tb_setup(&t, 1, 1) == LB_OK && t.sh.nz == 2 && ft(&t, 0, 0) == 1);
    CHECK(tb_init(&t) == LB_OK);
    for (int k = 0; k < 3; k++) {
        double z = points[k];
        CHECK_NEAR(realized_value(&t, z), (z * z + 0.2) / (2 * z * z - z + 0.3), 1e-12);
    }
    tb_free(&t);
    tb_set(&t, "sample_time", "[0.1 -0.1]");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'sample_time' must be -1"));
    tb_end(&t);
}

static void test_discrete_ss(void)
{
    tb t;
    tb_begin(&t, &lb_block_DiscreteStateSpace);
    tb_set(&t, "A", "[0.5 0; 0.1 0.2]");
    tb_set(&t, "B", "[1; 0]");
    tb_set(&t, "C", "[0 1]");
    tb_set(&t, "D", "0.5");
    tb_set(&t, "x0", "[2 1]");
    CHECK(tb_setup(&t, 1, 1) == LB_OK && t.sh.nz == 2 && t.sh.nx == 0);
    CHECK(ft(&t, 0, 0) == 1 && t.sh.st.kind == LB_SAMPLE_INHERITED);
    CHECK(tb_init(&t) == LB_OK);
    t.u[0][0] = 4.0;
    CHECK(tb_out(&t, 0, 0, 0) == 1.0 + 2.0); /* C z + D u = 1 + 0.5 * 4 */
    CHECK(t.type->update(&t.b) == LB_OK);
    /* z1 = A z0 + B u = [0.5*2 + 4, 0.1*2 + 0.2*1] = [5, 0.4] */
    CHECK_NEAR(t.z[0], 5.0, 1e-15);
    CHECK_NEAR(t.z[1], 0.4, 1e-15);
    CHECK(t.type->update(&t.b) == LB_OK);
    /* z2 = [0.5*5 + 4, 0.1*5 + 0.2*0.4] = [6.5, 0.58] */
    CHECK_NEAR(t.z[0], 6.5, 1e-15);
    CHECK_NEAR(t.z[1], 0.58, 1e-15);
    tb_free(&t);
    tb_set(&t, "C", "[0 1 0]");
    CHECK(has_error(&t, tb_setup(&t, 1, 1), "parameter 'C' must be p x 2"));
    tb_end(&t);
}

int main(void)
{
    test_library();
    test_sources();
    test_time_table();
    test_gain();
    test_sum_product();
    test_elementwise();
    test_fcn();
    test_routing();
    test_integrator();
    test_transfer_fcn();
    test_zero_pole();
    test_state_space();
    test_sample_time();
    test_unit_delay();
    test_discrete_tf();
    test_discrete_ss();
    return lb_test_report("test_blocks_core");
}
