/*
 * Fuzz target: the expression language (engine/expr). The input is an expression text; it is
 * parsed, evaluated by the tree evaluator against a few known names (a scalar x, a 2 x 2 matrix
 * K, a row v and the run-time variables u and t), and compiled into a scalar program over u
 * (width 3) and t, which is evaluated too.
 *
 * The tree evaluator runs within the default budget of a diagram's parameters (lb_limits_init:
 * expr_flops, memory), as `limber` evaluates them; a text the budget refuses
 * (`ones(2048)*ones(2048)`) is a clean error, not a timeout.
 *
 * Oracles: no crash, leak or undefined behaviour; a successful evaluation returns a value whose
 * shape fits its storage; and when both the program and the tree give a scalar, they give the
 * same number (expr.h: the two implementations keep one semantics), bit for bit, or both NaN.
 */
#include <math.h>
#include <string.h>

#include "engine/expr/expr.h"
#include "fuzz/fuzz.h"
#include "limber/limber.h"

enum { MAX_TEXT = 4096 };

static double x_v = 0.5, K_v[4] = {1.0, 2.0, -3.0, 4.0}, v_v[3] = {0.25, -1.0, 8.0};
static double u_v[3] = {1.5, -2.0, 0.125}, t_v = 0.75;
static const lb_value X = {1, 1, &x_v, NULL}, K = {2, 2, K_v, NULL}, V = {1, 3, v_v, NULL};
static const lb_value U = {3, 1, u_v, NULL}, T = {1, 1, &t_v, NULL};

/* The names of a diagram's parameters: x, K, v. */
static int lookup_params(void *user, const char *n, const lb_value **out)
{
    (void)user;
    if (strcmp(n, "x") == 0) {
        *out = &X;
    } else if (strcmp(n, "K") == 0) {
        *out = &K;
    } else if (strcmp(n, "v") == 0) {
        *out = &V;
    } else {
        return 0;
    }
    return 1;
}

/* The same, plus the run-time variables at the values the program is evaluated at. */
static int lookup_all(void *user, const char *n, const lb_value **out)
{
    if (strcmp(n, "u") == 0) {
        *out = &U;
        return 1;
    }
    if (strcmp(n, "t") == 0) {
        *out = &T;
        return 1;
    }
    return lookup_params(user, n, out);
}

/* The budget limber gives one parameter's evaluation under the default limits. */
static void limits_budget(lb_expr_budget *b, double *total, size_t *bytes)
{
    lb_limits lim;
    lb_limits_init(&lim);
    memset(b, 0, sizeof *b);
    b->flops = lim.expr_flops;
    b->flops_total = lim.expr_flops_total;
    b->total = total;
    b->bytes_limit = (size_t)lim.memory;
    b->bytes = bytes;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *const vars[] = {"u"};
    static const int widths[] = {3};
    char text[MAX_TEXT + 1];
    lb_expr *e = NULL;
    lb_expr_prog *p = NULL;
    lb_expr_error err;
    lb_value val = {0, 0, NULL, NULL};
    int tree_ok;
    lb_expr_budget budget;
    double total = 0.0;
    size_t bytes = 0;

    if (size > MAX_TEXT) {
        return 0;
    }
    memcpy(text, data, size);
    text[size] = '\0';
    if (lb__expr_parse(NULL, text, &e, &err) != LB_OK) {
        return 0;
    }
    for (int i = 0; i < lb__expr_name_count(e); i++) {
        if (lb__expr_name_at(e, i) == NULL) {
            fuzz_fail("a NULL name in the name list", text, NULL);
        }
    }
    limits_budget(&budget, &total, &bytes);
    tree_ok = lb__expr_eval_budget(e, lookup_all, NULL, &budget, &val, &err) == LB_OK;
    if (tree_ok && (val.rows < 0 || val.cols < 0 || (val.rows * val.cols > 0 && val.v == NULL))) {
        fuzz_fail("an evaluation returned an impossible value", text, NULL);
    }
    limits_budget(&budget, &total, &bytes);
    if (lb__expr_compile_scalar_budget(e, vars, widths, 1, lookup_params, NULL, &budget, &p,
                                       &err) == LB_OK) {
        double r = lb__expr_prog_eval(p, t_v, u_v);
        if (tree_ok && val.rows == 1 && val.cols == 1) {
            double s = val.v[0];
            if (!(isnan(r) && isnan(s)) && memcmp(&r, &s, sizeof r) != 0 && r != s) {
                char msg[160];
                snprintf(msg, sizeof msg, "program %.17g, tree %.17g", r, s);
                fuzz_fail("the compiled program and the tree evaluator disagree", text, msg);
            }
        }
        lb__expr_prog_free(p);
    }
    lb__value_free(&val);
    lb__expr_free(e);
    return 0;
}
