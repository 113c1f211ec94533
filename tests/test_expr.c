/*
 * Tests of the parameter expression language (engine/expr): parsing and precedence, matrices
 * and MATLAB's whitespace rule inside brackets, functions, indexing, free names, positioned
 * errors, compiled scalar programs against the tree evaluator, and robustness on random input.
 *
 * Reference values are closed forms worked by hand with MATLAB semantics (precedence table of
 * the MATLAB documentation "Operator Precedence"; column-major linear indexing); matrix products
 * and powers are small enough to check on paper, e.g. [1 2; 3 4]^-1 = [-2 1; 1.5 -0.5].
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/expr/expr.h"
#include "testlib.h"

/* ---- a lookup over a fixed table ------------------------------------------------------ */

typedef struct entry {
    const char *name;
    lb_value value;
} entry;

typedef struct table {
    const entry *entries;
    int n;
} table;

static double d_a[] = {2}, d_b[] = {3}, d_K[] = {1, 2, 3}, d_A[] = {1, 2, 3, 4},
              d_B[] = {5, 6, 7, 8}, d_col[] = {1, 2, 3}, d_M23[] = {1, 2, 3, 4, 5, 6},
              d_empty[] = {0};

static const entry base_entries[] = {
    {"a", {1, 1, d_a, NULL}},     {"b", {1, 1, d_b, NULL}},     {"K", {1, 3, d_K, NULL}},
    {"A", {2, 2, d_A, NULL}},     {"B", {2, 2, d_B, NULL}},     {"col", {3, 1, d_col, NULL}},
    {"M23", {2, 3, d_M23, NULL}}, {"E", {0, 0, d_empty, NULL}},
};
static const table base = {base_entries, (int)(sizeof base_entries / sizeof base_entries[0])};

static int lookup(void *user, const char *name, const lb_value **out)
{
    const table *tb = user;
    int i;
    for (i = 0; i < tb->n; i++) {
        if (strcmp(tb->entries[i].name, name) == 0) {
            *out = &tb->entries[i].value;
            return 1;
        }
    }
    return 0;
}

/* ---- checking helpers (they take the caller's line so failures point at the case) ------- */

static void fail_at(int line, const char *text, const char *what)
{
    lb_test_fail(__FILE__, line, "'%s': %s", text, what);
}

/* Parse and evaluate against tb; returns LB_OK and fills out, or reports the failure. */
static lb_status eval_text(int line, const table *tb, const char *text, lb_value *out)
{
    lb_expr *e = NULL;
    lb_expr_error err;
    char buf[400];
    lb_status rc = lb__expr_parse(NULL, text, &e, &err);
    out->rows = out->cols = 0;
    out->v = NULL;
    if (rc == LB_OK) {
        rc = lb__expr_eval(e, lookup, (void *)tb, out, &err);
    }
    if (rc != LB_OK) {
        snprintf(buf, sizeof buf, "failed (%d) at %d: %s", (int)rc, err.offset, err.message);
        fail_at(line, text, buf);
    }
    lb__expr_free(e);
    return rc;
}

static void check_scalar(int line, const table *tb, const char *text, double expected)
{
    lb_value v;
    char buf[200];
    lb_test_checks++;
    if (eval_text(line, tb, text, &v) != LB_OK) {
        return;
    }
    if (v.rows != 1 || v.cols != 1) {
        snprintf(buf, sizeof buf, "is %dx%d, expected a scalar", v.rows, v.cols);
        fail_at(line, text, buf);
    } else if (!(fabs(v.v[0] - expected) <= 1e-12 * (1.0 + fabs(expected))) &&
               !(v.v[0] == expected) && !(isnan(expected) && isnan(v.v[0]))) {
        snprintf(buf, sizeof buf, "= %.17g, expected %.17g", v.v[0], expected);
        fail_at(line, text, buf);
    }
    lb__value_free(&v);
}

static void check_matrix(int line, const table *tb, const char *text, int rows, int cols,
                         const double *expected)
{
    lb_value v;
    char buf[200];
    int i;
    lb_test_checks++;
    if (eval_text(line, tb, text, &v) != LB_OK) {
        return;
    }
    if (v.rows != rows || v.cols != cols) {
        snprintf(buf, sizeof buf, "is %dx%d, expected %dx%d", v.rows, v.cols, rows, cols);
        fail_at(line, text, buf);
    } else {
        for (i = 0; i < rows * cols; i++) {
            if (!(fabs(v.v[i] - expected[i]) <= 1e-12 * (1.0 + fabs(expected[i]))) &&
                !(v.v[i] == expected[i])) {
                snprintf(buf, sizeof buf, "element %d (row-major) = %.17g, expected %.17g", i,
                         v.v[i], expected[i]);
                fail_at(line, text, buf);
                break;
            }
        }
    }
    lb__value_free(&v);
}

/* Expect a failure with status rc at offset with exactly message. stage 0 = parse, 1 = eval. */
static void check_error(int line, const char *text, lb_status want, int offset, const char *msg)
{
    lb_expr *e = NULL;
    lb_expr_error err;
    lb_value v = {0, 0, NULL, NULL};
    char buf[600];
    lb_status rc = lb__expr_parse(NULL, text, &e, &err);
    lb_test_checks++;
    if (rc == LB_OK) {
        rc = lb__expr_eval(e, lookup, (void *)&base, &v, &err);
    }
    if (rc == LB_OK) {
        fail_at(line, text, "succeeded, expected an error");
    } else if (rc != want || err.offset != offset || strcmp(err.message, msg) != 0) {
        snprintf(buf, sizeof buf, "got status %d at %d \"%s\", expected %d at %d \"%s\"", (int)rc,
                 err.offset, err.message, (int)want, offset, msg);
        fail_at(line, text, buf);
    }
    lb__value_free(&v);
    lb__expr_free(e);
}

#define SCALAR(text, expected) check_scalar(__LINE__, &base, text, expected)
#define MATRIX(text, r, c, ...)                                                                    \
    do {                                                                                           \
        static const double expected_[] = {__VA_ARGS__};                                           \
        check_matrix(__LINE__, &base, text, r, c, expected_);                                      \
    } while (0)
#define PARSE_ERROR(text, offset, msg) check_error(__LINE__, text, LB_ERR_PARSE, offset, msg)
#define EVAL_ERROR(text, offset, msg) check_error(__LINE__, text, LB_ERR_MODEL, offset, msg)

/* ---- cases ----------------------------------------------------------------------------- */

static void test_numbers(void)
{
    SCALAR("1", 1.0);
    SCALAR("1.5", 1.5);
    SCALAR("1e-3", 1e-3);
    SCALAR(".5", 0.5);
    SCALAR("1.5e2", 150.0);
    SCALAR("1E+2", 100.0);
    SCALAR("2.", 2.0);
    SCALAR("  42  ", 42.0);
    SCALAR("0.1", 0.1); /* the same double strtod gives */
    SCALAR("a", 2.0);
    SCALAR("pi", 3.14159265358979323846);
    SCALAR("e", 2.71828182845904523536);
    SCALAR("Inf", INFINITY);
    SCALAR("-inf", -INFINITY);
    SCALAR("NaN", NAN);
}

static void test_precedence(void)
{
    SCALAR("-2^2", -4.0);     /* power binds tighter than unary minus */
    SCALAR("2^-1", 0.5);      /* the exponent may carry a sign */
    SCALAR("2^-2^2", 0.0625); /* (2^-2)^2, left to right */
    SCALAR("2^3^2", 64.0);    /* MATLAB's ^ is left-associative */
    SCALAR("-2^-2", -0.25);
    SCALAR("2*3+4", 10.0);
    SCALAR("2+3*4", 14.0);
    SCALAR("(2+3)*4", 20.0);
    SCALAR("1 - 2 - 3", -4.0);
    SCALAR("8/2/2", 2.0);
    SCALAR("2*3^2", 18.0);
    SCALAR("-a*b", -6.0);
    SCALAR("--2", 2.0);
    SCALAR("2 - -2", 4.0);
    SCALAR("+a", 2.0);
    SCALAR("-+-a", 2.0);
    SCALAR("2.*3", 6.0);
    SCALAR("6./3", 2.0);
    SCALAR("2.^3", 8.0);
    SCALAR("1 + 2 < 4", 1.0);
    SCALAR("1 < 2 == 1", 1.0);
    SCALAR("3 > 2 > 1", 0.0); /* (3 > 2) > 1 */
    SCALAR("!0 + 1", 2.0);    /* (~0) + 1 */
    SCALAR("~1", 0.0);
    SCALAR("!a == 0", 1.0);
    SCALAR("2 ~= 3", 1.0);
    SCALAR("2 != 2", 0.0);
    SCALAR("3 >= 3", 1.0);
    SCALAR("3 <= 2", 0.0);
    SCALAR("2 == 2", 1.0);
    SCALAR("1 || 0 && 0", 1.0); /* && binds tighter than || */
    SCALAR("0 && 1 || 1", 1.0);
    SCALAR("0 || 0", 0.0);
    SCALAR("1 | 0 & 0", 1.0);
    SCALAR("a'", 2.0);
    SCALAR("-a'", -2.0);
    SCALAR("2*pi*0.5", 3.14159265358979323846);
    SCALAR("NaN == NaN", 0.0);
    SCALAR("NaN ~= NaN", 1.0);
    SCALAR("1/0", INFINITY);
}

static void test_matrices(void)
{
    MATRIX("[1 2; 3 4]", 2, 2, 1, 2, 3, 4);
    MATRIX("[1, 2]", 1, 2, 1, 2);
    MATRIX("[1,2;3,4]", 2, 2, 1, 2, 3, 4);
    MATRIX("[1 -2]", 1, 2, 1, -2);
    MATRIX("[1 - 2]", 1, 1, -1);
    MATRIX("[1 -2 + 3]", 1, 2, 1, 1);
    MATRIX("[a -b]", 1, 2, 2, -3);
    MATRIX("[a - b]", 1, 1, -1);
    MATRIX("[a-b]", 1, 1, -1);
    MATRIX("[a- b]", 1, 1, -1);
    MATRIX("[-1 +2]", 1, 2, -1, 2);
    MATRIX("[1 +2]", 1, 2, 1, 2);
    MATRIX("[1 + 2]", 1, 1, 3);
    MATRIX("[a (b)]", 1, 2, 2, 3);
    MATRIX("[(1 -2) 3]", 1, 2, -1, 3); /* the rule holds only directly inside brackets */
    MATRIX("[sin(0) 1]", 1, 2, 0, 1);
    MATRIX("[1 2\n3 4]", 2, 2, 1, 2, 3, 4);
    MATRIX("[1 2;]", 1, 2, 1, 2);
    MATRIX("[1 2;;3 4]", 2, 2, 1, 2, 3, 4);
    MATRIX("[1 2]'", 2, 1, 1, 2);
    MATRIX("[1 2].'", 2, 1, 1, 2);
    MATRIX("[a' b']", 1, 2, 2, 3);
    MATRIX("[A B]", 2, 4, 1, 2, 5, 6, 3, 4, 7, 8);
    MATRIX("[A; B]", 4, 2, 1, 2, 3, 4, 5, 6, 7, 8);
    MATRIX("[A [9;9]]", 2, 3, 1, 2, 9, 3, 4, 9);
    MATRIX("[A; 9 9]", 3, 2, 1, 2, 3, 4, 9, 9);
    MATRIX("[[1 2] [3]]", 1, 3, 1, 2, 3);
    MATRIX("[[1;2] [3;4]]", 2, 2, 1, 3, 2, 4);
    MATRIX("[K' col]", 3, 2, 1, 1, 2, 2, 3, 3);
    MATRIX("[[] 1]", 1, 1, 1);
    MATRIX("[E; 1 2]", 1, 2, 1, 2);
    MATRIX("[]", 0, 0, 0);
    MATRIX("[ ]", 0, 0, 0);
    MATRIX("[1 2 < 3]", 1, 2, 1, 1);
    MATRIX("[1 2*3]", 1, 2, 1, 6);
    MATRIX("[a ~b]", 1, 2, 2, 0);
    MATRIX("[1 e]", 1, 2, 1, 2.71828182845904523536);
}

static void test_arithmetic(void)
{
    MATRIX("A*B", 2, 2, 19, 22, 43, 50);
    MATRIX("A.*B", 2, 2, 5, 12, 21, 32);
    MATRIX("A./B", 2, 2, 1.0 / 5, 2.0 / 6, 3.0 / 7, 4.0 / 8);
    MATRIX("A^2", 2, 2, 7, 10, 15, 22);
    MATRIX("A^3", 2, 2, 37, 54, 81, 118);
    MATRIX("A^0", 2, 2, 1, 0, 0, 1);
    MATRIX("A^1", 2, 2, 1, 2, 3, 4);
    MATRIX("A^-1", 2, 2, -2, 1, 1.5, -0.5);
    MATRIX("A^-2", 2, 2, 5.5, -2.5, -3.75, 1.75); /* (A^-1)^2 */
    MATRIX("[1 1; 1 1]^-1", 2, 2, INFINITY, INFINITY, INFINITY, INFINITY);
    MATRIX("A.^2", 2, 2, 1, 4, 9, 16);
    MATRIX("2.^K", 1, 3, 2, 4, 8);
    MATRIX("2*A", 2, 2, 2, 4, 6, 8);
    MATRIX("A*2", 2, 2, 2, 4, 6, 8);
    MATRIX("A/2", 2, 2, 0.5, 1, 1.5, 2);
    MATRIX("A+1", 2, 2, 2, 3, 4, 5);
    MATRIX("1-A", 2, 2, 0, -1, -2, -3);
    MATRIX("A-B", 2, 2, -4, -4, -4, -4);
    MATRIX("-A", 2, 2, -1, -2, -3, -4);
    MATRIX("A'", 2, 2, 1, 3, 2, 4);
    MATRIX("M23'", 3, 2, 1, 4, 2, 5, 3, 6);
    MATRIX("A == A'", 2, 2, 1, 0, 0, 1);
    MATRIX("A > 2", 2, 2, 0, 0, 1, 1);
    MATRIX("!A", 2, 2, 0, 0, 0, 0);
    MATRIX("A & [1 0; 0 1]", 2, 2, 1, 0, 0, 1);
    MATRIX("K*col", 1, 1, 14);
    MATRIX("col*K", 3, 3, 1, 2, 3, 2, 4, 6, 3, 6, 9);
    MATRIX("M23*col", 2, 1, 14, 32);
    MATRIX("E+1", 0, 0, 0);
    MATRIX("E*E", 0, 0, 0);
    MATRIX("zeros(2,0)*zeros(0,3)", 2, 3, 0, 0, 0, 0, 0, 0);
    SCALAR("[1 2]*[3; 4]", 11.0);
}

static void test_functions(void)
{
    SCALAR("sin(pi/2)", 1.0);
    SCALAR("cos(0)", 1.0);
    SCALAR("tan(0)", 0.0);
    SCALAR("asin(1)", 3.14159265358979323846 / 2);
    SCALAR("acos(1)", 0.0);
    SCALAR("atan(1)", 3.14159265358979323846 / 4);
    SCALAR("atan2(1, 1)", 3.14159265358979323846 / 4);
    SCALAR("atan2(-1, -1)", -3 * 3.14159265358979323846 / 4);
    SCALAR("sqrt(16)", 4.0);
    SCALAR("exp(0)", 1.0);
    SCALAR("log(e)", 1.0);
    SCALAR("log10(1000)", 3.0);
    SCALAR("abs(-3)", 3.0);
    SCALAR("floor(-2.5)", -3.0);
    SCALAR("ceil(-2.5)", -2.0);
    SCALAR("round(2.5)", 3.0); /* half away from zero, as MATLAB */
    SCALAR("round(-2.5)", -3.0);
    SCALAR("sqrt(-1)", NAN); /* domain problems are values, not errors */
    SCALAR("log(0)", -INFINITY);
    SCALAR("min(K)", 1.0);
    SCALAR("max(K)", 3.0);
    SCALAR("min(col)", 1.0);
    SCALAR("max([2 NaN 1])", 2.0); /* NaN skipped, as MATLAB */
    SCALAR("min(3, 4)", 3.0);
    SCALAR("max(a, b)", 3.0);
    SCALAR("numel(A)", 4.0);
    SCALAR("numel([])", 0.0);
    SCALAR("numel(M23)", 6.0);
    SCALAR("size(M23, 1)", 2.0);
    SCALAR("size(M23, 2)", 3.0);
    SCALAR("size(M23, 3)", 1.0);
    SCALAR("sin (0)", 0.0); /* a space before ( outside brackets is still a call */
    SCALAR("zeros()", 0.0);
    SCALAR("eye()", 1.0);
    MATRIX("size(M23)", 1, 2, 2, 3);
    MATRIX("max([1 5], [4 2])", 1, 2, 4, 5);
    MATRIX("max(A)", 1, 2, 3, 4);
    MATRIX("min(M23)", 1, 3, 1, 2, 3);
    MATRIX("max(A, 2.5)", 2, 2, 2.5, 2.5, 3, 4);
    MATRIX("min(E)", 0, 0, 0);
    MATRIX("zeros(2)", 2, 2, 0, 0, 0, 0);
    MATRIX("zeros(2, 3)", 2, 3, 0, 0, 0, 0, 0, 0);
    MATRIX("zeros([1 2])", 1, 2, 0, 0);
    MATRIX("ones(2, 1)", 2, 1, 1, 1);
    MATRIX("ones(-1)", 0, 0, 0);
    MATRIX("eye(2)", 2, 2, 1, 0, 0, 1);
    MATRIX("eye(2, 3)", 2, 3, 1, 0, 0, 0, 1, 0);
    MATRIX("diag([1 2])", 2, 2, 1, 0, 0, 2);
    MATRIX("diag(col)", 3, 3, 1, 0, 0, 0, 2, 0, 0, 0, 3);
    MATRIX("diag(A)", 2, 1, 1, 4);
    MATRIX("diag(M23)", 2, 1, 1, 5);
    MATRIX("diag(7)", 1, 1, 7);
    MATRIX("abs(-A)", 2, 2, 1, 2, 3, 4);
    MATRIX("sqrt([4 9])", 1, 2, 2, 3);
    MATRIX("atan2([1 -1], 0)", 1, 2, 3.14159265358979323846 / 2, -3.14159265358979323846 / 2);
}

static void test_indexing(void)
{
    SCALAR("K(2)", 2.0);
    SCALAR("K(1,3)", 3.0);
    SCALAR("col(3)", 3.0);
    SCALAR("A(1)", 1.0);
    SCALAR("A(2)", 3.0); /* column-major: A(:) = [1 3 2 4] */
    SCALAR("A(3)", 2.0);
    SCALAR("A(4)", 4.0);
    SCALAR("A(2,1)", 3.0);
    SCALAR("A(1,2)", 2.0);
    SCALAR("M23(5)", 3.0); /* M23(1,3) */
    SCALAR("M23(2,3)", 6.0);
    SCALAR("a(1)", 2.0);
    SCALAR("K(1+1)", 2.0);
    SCALAR("K(a)*K(b)", 6.0);
    SCALAR("pi(1)", 3.14159265358979323846);
    MATRIX("K()", 1, 3, 1, 2, 3);
}

static void test_shadowing(void)
{
    static double five[] = {5}, three[] = {3}, vec[] = {4, 5, 6};
    static const entry shadow_entries[] = {{"e", {1, 1, five, NULL}},
                                           {"pi", {1, 1, three, NULL}},
                                           {"max", {1, 3, vec, NULL}},
                                           {"sin", {1, 1, five, NULL}}};
    static const table shadow = {shadow_entries, 4};
    check_scalar(__LINE__, &shadow, "e", 5.0);
    check_scalar(__LINE__, &shadow, "2*pi", 6.0);
    check_scalar(__LINE__, &shadow, "max(2)", 5.0); /* a variable wins over a function */
    check_scalar(__LINE__, &shadow, "sin(1)", 5.0);
    check_scalar(__LINE__, &shadow, "sin", 5.0);
    check_scalar(__LINE__, &shadow, "cos(0)", 1.0);
}

static void test_errors(void)
{
    EVAL_ERROR("Kq + 1", 0, "unknown name 'Kq'");
    EVAL_ERROR("1 + sinn(1)", 4, "unknown function 'sinn'");
    EVAL_ERROR("sin", 0, "unknown name 'sin'");
    PARSE_ERROR("2*(3+4", 6, "expected ')'");
    PARSE_ERROR("max(1, 2", 8, "expected ')'");
    PARSE_ERROR("max(1 2)", 6, "expected ')'");
    PARSE_ERROR("[1 2", 4, "expected ']'");
    PARSE_ERROR("[1 2)", 4, "expected ']'");
    PARSE_ERROR("[1(2)]", 2, "expected ']'");
    PARSE_ERROR("[,1]", 1, "unexpected ','");
    PARSE_ERROR("1 + * 2", 4, "unexpected '*'");
    PARSE_ERROR("1 +", 3, "unexpected end of expression");
    PARSE_ERROR("", 0, "unexpected end of expression");
    PARSE_ERROR("   ", 3, "unexpected end of expression");
    PARSE_ERROR("1 2", 2, "unexpected '2'");
    PARSE_ERROR("(1))", 3, "unexpected ')'");
    PARSE_ERROR("2 # 3", 2, "unexpected character '#'");
    PARSE_ERROR("2 \x80", 2, "unexpected byte 0x80");
    PARSE_ERROR("2pi", 1, "unexpected 'pi'");
    PARSE_ERROR("'a", 0, "unexpected '''");
    PARSE_ERROR("a..b", 1, "unexpected character '.'");
    EVAL_ERROR("[1 2; 3 4 5]", 6, "matrix rows have different lengths (2 and 3)");
    EVAL_ERROR("[1 2; 3]", 6, "matrix rows have different lengths (2 and 1)");
    EVAL_ERROR("[A [1;2;3]]", 3,
               "cannot put side by side matrices with different numbers of rows (2 and 3)");
    EVAL_ERROR("M23 * M23", 4, "inner dimensions do not agree for * (2x3 times 2x3)");
    EVAL_ERROR("[1 2] + [1 2 3]", 6, "dimensions do not agree for + (1x2 and 1x3)");
    EVAL_ERROR("A .* M23", 2, "dimensions do not agree for .* (2x2 and 2x3)");
    EVAL_ERROR("A < K", 2, "dimensions do not agree for < (2x2 and 1x3)");
    EVAL_ERROR("A / B", 2, "/ needs a scalar divisor (2x2 / 2x2); use ./ for elementwise division");
    EVAL_ERROR("M23^2", 3, "^ needs a square matrix; use .^ (2x3 ^ 1x1)");
    EVAL_ERROR("A^0.5", 1, "^ of a matrix needs an integer exponent (2x2 ^ 1x1)");
    EVAL_ERROR("2^A", 1, "the exponent of ^ must be a scalar; use .^ (1x1 ^ 2x2)");
    EVAL_ERROR("K && 1", 2, "operands of && must be scalars (got 1x3)");
    EVAL_ERROR("1 || E", 2, "operands of || must be scalars (got 0x0)");
    EVAL_ERROR("K(4)", 2, "index 4 out of bounds for 'K' (1x3)");
    EVAL_ERROR("K(0)", 2, "index must be a positive integer (got 0)");
    EVAL_ERROR("K(1.5)", 2, "index must be a positive integer (got 1.5)");
    EVAL_ERROR("A(3,1)", 2, "index (3,1) out of bounds for 'A' (2x2)");
    EVAL_ERROR("A(1,2,3)", 0, "too many indices for 'A' (3, at most 2)");
    EVAL_ERROR("E(1)", 2, "index 1 out of bounds for 'E' (0x0)");
    EVAL_ERROR("sin(1, 2)", 0, "wrong number of arguments for 'sin' (expected 1, got 2)");
    EVAL_ERROR("atan2(1)", 0, "wrong number of arguments for 'atan2' (expected 2, got 1)");
    EVAL_ERROR("max(1, 2, 3, 4)", 0,
               "wrong number of arguments for 'max' (expected 1 to 3, got 4)");
    EVAL_ERROR("zeros(1, 2, 3)", 0,
               "wrong number of arguments for 'zeros' (expected 0 to 2, got 3)");
    EVAL_ERROR("zeros(1.5)", 6, "size argument must be an integer (got 1.5)");
    EVAL_ERROR("zeros(1e6)", 0, "matrix too large (1000000x1000000, at most 4194304 elements)");
    EVAL_ERROR("size(A, 0)", 8, "dimension argument of size must be a positive integer");
    EVAL_ERROR("1 + (2 * Kq)", 9, "unknown name 'Kq'");
    EVAL_ERROR("[zeros(2048) zeros(2048)]", 1, "matrix too large (at most 4194304 elements)");
    EVAL_ERROR("zeros([1 2; 3 4])", 6, "size argument must be a scalar (got 2x2)");
}

static void test_misc(void)
{
    lb_expr *e = (lb_expr *)&base; /* must be overwritten with NULL */
    lb_expr_error err;
    lb_value v;
    /* A number longer than any fixed buffer still converts exactly. */
    SCALAR("000000000000000000000000000000000000000000000000000000000000000000000000001.25", 1.25);
    SCALAR("1.000000000000000000000000000000000000000000000000000000000000000000000000000", 1.0);
    CHECK(lb__expr_parse(NULL, NULL, &e, &err) == LB_ERR_USAGE && e == NULL);
    CHECK(lb__expr_eval(NULL, NULL, NULL, &v, &err) == LB_ERR_USAGE);
    CHECK(lb__expr_name_count(NULL) == 0);
    CHECK(isnan(lb__expr_prog_eval(NULL, 0.0, NULL)));
    lb__expr_free(NULL);
    lb__expr_prog_free(NULL);
    lb__value_free(NULL);
    /* NULL lookup: only constants resolve. */
    CHECK(lb__expr_parse(NULL, "2*pi + e", &e, &err) == LB_OK);
    CHECK(lb__expr_eval(e, NULL, NULL, &v, &err) == LB_OK &&
          v.v[0] == 2 * 3.14159265358979323846 + 2.71828182845904523536);
    lb__value_free(&v);
    lb__expr_free(e);
}

static void test_limits(void)
{
    size_t n = 100000, i;
    char *s = malloc(4 * n + 16);
    lb_expr *e = NULL;
    lb_expr_error err;
    lb_value v;
    lb_status rc;
    if (!s) {
        CHECK(0);
        return;
    }
    /* 100000 '(' fail at the nesting limit, without recursing 100000 deep. */
    memset(s, '(', n);
    s[n] = '\0';
    rc = lb__expr_parse(NULL, s, &e, &err);
    CHECK(rc == LB_ERR_PARSE && e == NULL);
    CHECK(err.offset == 200);
    CHECK(strcmp(err.message, "expression nested too deeply (more than 200 levels)") == 0);
    /* The same for prefix operators and brackets. */
    memset(s, '-', n);
    rc = lb__expr_parse(NULL, s, &e, &err);
    CHECK(rc == LB_ERR_PARSE && err.offset == 200);
    memset(s, '[', n);
    rc = lb__expr_parse(NULL, s, &e, &err);
    CHECK(rc == LB_ERR_PARSE && err.offset == 200);
    /* 200 levels are fine. */
    memset(s, '(', 200);
    s[200] = '1';
    memset(s + 201, ')', 200);
    s[401] = '\0';
    rc = lb__expr_parse(NULL, s, &e, &err);
    CHECK(rc == LB_OK);
    lb__expr_free(e);
    /* A chain a+b+... is as tall as it is long: refused beyond the height limit. */
    for (i = 0; i < n; i++) {
        s[2 * i] = '1';
        s[2 * i + 1] = '+';
    }
    s[2 * n - 1] = '\0';
    rc = lb__expr_parse(NULL, s, &e, &err);
    CHECK(rc == LB_ERR_PARSE);
    CHECK(strstr(err.message, "too complex") != NULL);
    s[2 * 999 - 1] = '\0'; /* 999 terms: 998 additions */
    rc = lb__expr_parse(NULL, s, &e, &err);
    CHECK(rc == LB_OK);
    if (rc == LB_OK) {
        rc = lb__expr_eval(e, NULL, NULL, &v, &err);
        CHECK(rc == LB_OK && v.rows == 1 && v.v[0] == 999.0);
        lb__value_free(&v);
        lb__expr_free(e);
    }
    /* A flat row of 100000 elements is not deep at all. */
    s[0] = '[';
    for (i = 0; i < n; i++) {
        s[1 + 2 * i] = '7';
        s[2 + 2 * i] = ' ';
    }
    s[1 + 2 * n] = ']';
    s[2 + 2 * n] = '\0';
    rc = lb__expr_parse(NULL, s, &e, &err);
    CHECK(rc == LB_OK);
    if (rc == LB_OK) {
        rc = lb__expr_eval(e, NULL, NULL, &v, &err);
        CHECK(rc == LB_OK && v.rows == 1 && v.cols == (int)n && v.v[n - 1] == 7.0);
        lb__value_free(&v);
        lb__expr_free(e);
    }
    free(s);
}

/* ---- ranges, 'end' and ':' indexing, reductions, constructors, interp1 (issue 15) ------------
 * Expected values are MATLAB's, worked by hand from its documentation (colon, linspace, repmat,
 * kron, diag, sum/prod/cumsum/min/max/any/all "along the first non-singleton dimension",
 * interp1 'linear') and, for the colon, from MathWorks' colonop.m; tests/ref_expr.py checks the
 * same operations against numpy through the limber binary. */

static void test_ranges(void)
{
    lb_value v;
    MATRIX("1:5", 1, 5, 1, 2, 3, 4, 5);
    MATRIX("5:-1:1", 1, 5, 5, 4, 3, 2, 1);
    MATRIX("1:2:6", 1, 3, 1, 3, 5);       /* stops before passing b */
    MATRIX("10:-3:1", 1, 4, 10, 7, 4, 1); /* integer step, downwards */
    MATRIX("1:2.5", 1, 2, 1, 2);
    MATRIX("0:0.25:1", 1, 5, 0, 0.25, 0.5, 0.75, 1);
    MATRIX("-1:-0.5:-2", 1, 3, -1, -1.5, -2);
    MATRIX("1:0", 1, 0, 0); /* empty: b < a with a positive step */
    MATRIX("1:-1:2", 1, 0, 0);
    MATRIX("1:0:5", 1, 0, 0); /* a zero step is empty, as in MATLAB */
    MATRIX("1:[]", 1, 0, 0);
    MATRIX("3:3", 1, 1, 3);
    /* Precedence: ':' is below + - and above comparisons. */
    MATRIX("1:2+1", 1, 3, 1, 2, 3);
    MATRIX("2*1:3", 1, 2, 2, 3);
    MATRIX("-1:1", 1, 3, -1, 0, 1);
    MATRIX("1:3 == 1:3", 1, 3, 1, 1, 1);
    MATRIX("(1:3)'", 3, 1, 1, 2, 3);
    MATRIX("[0 1:3 9]", 1, 5, 0, 1, 2, 3, 9);
    MATRIX("[1:2; 3:4]", 2, 2, 1, 2, 3, 4);
    MATRIX("a:b", 1, 2, 2, 3);
    SCALAR("sum(1:100)", 5050.0);
    /* MATLAB's count: (0.3 - 0) / 0.1 is 2.9999999999999996, so a bare floor would give three
     * elements; colonop's tolerance gives four, and the last is 0.3 itself. */
    SCALAR("numel(0:0.1:0.3)", 4.0);
    SCALAR("numel(0:0.1:1)", 11.0);
    SCALAR("numel(1:0.2:2)", 6.0);
    SCALAR("numel(0:1/3:1)", 4.0);
    /* The values come from both ends (colonop.m): element 4 of 0:0.1:1 is 3 * 0.1, the famous
     * 0.30000000000000004, element 8 is 1 - 3 * 0.1, which is the double 0.7, element 6 is the
     * midpoint (0 + 1) / 2, and the last is exactly 1. */
    if (eval_text(__LINE__, &base, "0:0.1:1", &v) == LB_OK) {
        double three = 3, tenth = 0.1;
        CHECK(v.cols == 11 && v.v[3] == three * tenth && v.v[3] != 0.3);
        CHECK(v.v[7] == 0.7 && v.v[5] == 0.5 && v.v[10] == 1.0 && v.v[0] == 0.0);
        lb__value_free(&v);
    }
    if (eval_text(__LINE__, &base, "0:0.1:0.3", &v) == LB_OK) {
        CHECK(v.cols == 4 && v.v[3] == 0.3 && v.v[1] == 0.1);
        lb__value_free(&v);
    }
    EVAL_ERROR("1:K", 2, "the operands of ':' must be scalars (got 1x3)");
    EVAL_ERROR("1:Inf", 1, "the operands of ':' must be finite (got 1:1:inf)");
    EVAL_ERROR("NaN:1", 3, "the operands of ':' must be finite (got nan:1:1)");
    /* No budget here: the element limit refuses it, before anything is allocated. */
    EVAL_ERROR("1:1e12", 1,
               "the range 1:1:1e+12 has 1000000000000 elements, more than the 4194304 of one "
               "matrix");
    EVAL_ERROR("0:1e-300:1", 1,
               "the range 0:1e-300:1 has 1e+300 elements, more than the 4194304 of one matrix");
    EVAL_ERROR("1:5e6", 1,
               "the range 1:1:5e+06 has 5000000 elements, more than the 4194304 of one matrix");
    PARSE_ERROR("1:2:3:4", 5, "unexpected ':'");
    PARSE_ERROR("1:", 2, "unexpected end of expression");
}

static void test_index_slices(void)
{
    SCALAR("K(end)", 3.0);
    SCALAR("K(end-1)", 2.0);
    SCALAR("A(end)", 4.0); /* one index: end is numel */
    SCALAR("A(end, 1)", 3.0);
    SCALAR("M23(end, end)", 6.0);
    SCALAR("a(end)", 2.0);
    SCALAR("K(min(end, 5))", 3.0);  /* end of K inside a function inside K's index */
    SCALAR("K(col(end) - 1)", 2.0); /* the inner end is col's */
    MATRIX("K(2:end)", 1, 2, 2, 3);
    MATRIX("K(end:-1:1)", 1, 3, 3, 2, 1);
    MATRIX("K([3 1])", 1, 2, 3, 1);
    MATRIX("K([3; 1])", 1, 2, 3, 1); /* a vector keeps its orientation */
    MATRIX("col([1 3])", 2, 1, 1, 3);
    MATRIX("col(2:3)", 2, 1, 2, 3);
    MATRIX("K(:)", 3, 1, 1, 2, 3);
    MATRIX("A(:)", 4, 1, 1, 3, 2, 4); /* column-major */
    MATRIX("A([1 4])", 1, 2, 1, 4);   /* a matrix indexed by a vector: the index's shape */
    MATRIX("A([1; 2])", 2, 1, 1, 3);
    MATRIX("A([1 2; 3 4])", 2, 2, 1, 3, 2, 4);
    MATRIX("a([1 1 1])", 1, 3, 2, 2, 2);
    MATRIX("A(2, :)", 1, 2, 3, 4);
    MATRIX("A(:, 1)", 2, 1, 1, 3);
    MATRIX("M23(:, 2:end)", 2, 2, 2, 3, 5, 6);
    MATRIX("M23([2 1], [3 1])", 2, 2, 6, 4, 3, 1);
    MATRIX("M23(:, :)", 2, 3, 1, 2, 3, 4, 5, 6);
    MATRIX("K(2:1)", 1, 0, 0);
    MATRIX("K([])", 0, 0, 0);
    EVAL_ERROR("K(end+1)", 5, "index 4 out of bounds for 'K' (1x3)");
    EVAL_ERROR("K([1 5 9])", 2, "index 5 out of bounds for 'K' (1x3)");
    EVAL_ERROR("A(3, :)", 2, "row index 3 out of bounds for 'A' (2x2)");
    EVAL_ERROR("A(:, [1 3])", 5, "column index 3 out of bounds for 'A' (2x2)");
    EVAL_ERROR("K(0:1)", 3, "index must be a positive integer (got 0)");
    EVAL_ERROR("K([1 2.5])", 2, "index must be a positive integer (got 2.5)");
    EVAL_ERROR("sin(end)", 4, "'end' is only meaningful inside an index, as in v(end)");
    EVAL_ERROR("sum(:)", 4, "a lone ':' is only meaningful as an index, as in A(:, 1)");
    PARSE_ERROR("end", 0, "'end' is only meaningful inside an index, as in v(end)");
    PARSE_ERROR("1 + end", 4, "'end' is only meaningful inside an index, as in v(end)");
    PARSE_ERROR("K(:+1)", 2, "unexpected ':'");
}

static void test_reductions(void)
{
    SCALAR("sum(K)", 6.0);
    SCALAR("sum(col)", 6.0);
    SCALAR("sum(5)", 5.0);
    SCALAR("sum(sum(A))", 10.0);
    SCALAR("sum([])", 0.0); /* MATLAB's special case of the 0x0 matrix */
    SCALAR("sum(zeros(1, 0))", 0.0);
    SCALAR("prod(K)", 6.0);
    SCALAR("prod([])", 1.0);
    SCALAR("sum([1 NaN])", NAN);
    MATRIX("sum(A)", 1, 2, 4, 6); /* columns: 1+3, 2+4 */
    MATRIX("sum(M23)", 1, 3, 5, 7, 9);
    MATRIX("sum(A, 2)", 2, 1, 3, 7);
    MATRIX("sum(A, 1)", 1, 2, 4, 6);
    MATRIX("sum(A, 3)", 2, 2, 1, 2, 3, 4); /* a singleton dimension: A itself */
    MATRIX("sum(zeros(0, 3))", 1, 3, 0, 0, 0);
    MATRIX("prod(A)", 1, 2, 3, 8);
    MATRIX("prod(A, 2)", 2, 1, 2, 12);
    MATRIX("cumsum(K)", 1, 3, 1, 3, 6);
    MATRIX("cumsum(col)", 3, 1, 1, 3, 6);
    MATRIX("cumsum(A)", 2, 2, 1, 2, 4, 6);
    MATRIX("cumsum(A, 2)", 2, 2, 1, 3, 3, 7);
    MATRIX("cumsum([])", 0, 0, 0);
    MATRIX("max(A, [], 2)", 2, 1, 2, 4);
    MATRIX("min(M23, [], 2)", 2, 1, 1, 4);
    MATRIX("max(M23, [], 1)", 1, 3, 4, 5, 6);
    MATRIX("min(A, [], 3)", 2, 2, 1, 2, 3, 4);
    MATRIX("min(zeros(0, 3))", 0, 3, 0);
    SCALAR("max([NaN NaN])", NAN); /* NaN only when every element is NaN */
    SCALAR("min([NaN 2 1])", 1.0);
    SCALAR("any(K > 2)", 1.0);
    SCALAR("any([0 0])", 0.0);
    SCALAR("all(K > 0)", 1.0);
    SCALAR("all([1 0])", 0.0);
    SCALAR("any([])", 0.0);
    SCALAR("all([])", 1.0);
    SCALAR("any(NaN)", 0.0); /* any ignores NaN */
    SCALAR("all(NaN)", 1.0); /* NaN is not zero */
    MATRIX("any(A > 3)", 1, 2, 0, 1);
    MATRIX("all(A > 1)", 1, 2, 0, 1);
    MATRIX("any(A > 3, 2)", 2, 1, 0, 1);
    MATRIX("all(A, 3)", 2, 2, 1, 1, 1, 1);
    SCALAR("length(M23)", 3.0);
    SCALAR("length(col)", 3.0);
    SCALAR("length([])", 0.0);
    SCALAR("length(zeros(3, 0))", 0.0);
    EVAL_ERROR("max(A, 1, 2)", 7, "the second argument of max(A, [], dim) must be []");
    EVAL_ERROR("sum(A, 0)", 7, "the dimension argument of sum must be a positive integer");
    EVAL_ERROR("cumsum(A, [1 2])", 10,
               "the dimension argument of cumsum must be a positive integer");
    EVAL_ERROR("sum(1, 2, 3)", 0, "wrong number of arguments for 'sum' (expected 1 or 2, got 3)");
}

static void test_constructors(void)
{
    MATRIX("linspace(0, 1, 5)", 1, 5, 0, 0.25, 0.5, 0.75, 1);
    MATRIX("linspace(0, 1, 4)", 1, 4, 0, 1.0 / 3, 2.0 / 3, 1);
    MATRIX("linspace(5, 1, 3)", 1, 3, 5, 3, 1);
    MATRIX("linspace(0, 1, 3.7)", 1, 3, 0, 0.5, 1); /* floor(n), as MATLAB */
    MATRIX("linspace(1, 2, 1)", 1, 1, 2);           /* one point: b */
    MATRIX("linspace(1, 2, 0)", 1, 0, 0);
    MATRIX("linspace(1, 2, -3)", 1, 0, 0);
    SCALAR("numel(linspace(0, 1))", 100.0);
    SCALAR("max(linspace(-1e308, 1e308, 5))", 1e308); /* b - a overflows: no Inf inside */
    SCALAR("sum(linspace(-1e308, 1e308, 5) == 0)", 1.0);
    EVAL_ERROR("linspace(0, K)", 12, "the arguments of linspace must be scalars (got 1x3)");
    EVAL_ERROR("linspace(0, Inf)", 12, "the arguments of linspace must be finite (got inf)");
    MATRIX("repmat(K, 2, 1)", 2, 3, 1, 2, 3, 1, 2, 3);
    MATRIX("repmat(K, 1, 2)", 1, 6, 1, 2, 3, 1, 2, 3);
    MATRIX("repmat(A, 2)", 4, 4, 1, 2, 1, 2, 3, 4, 3, 4, 1, 2, 1, 2, 3, 4, 3, 4);
    MATRIX("repmat(7, [2 3])", 2, 3, 7, 7, 7, 7, 7, 7);
    MATRIX("repmat(col, 1, 2)", 3, 2, 1, 1, 2, 2, 3, 3);
    MATRIX("repmat(K, 0, 2)", 0, 6, 0);
    MATRIX("repmat(K, -1, 1)", 0, 3, 0); /* negative counts are 0 */
    EVAL_ERROR("repmat(K, 1.5)", 10, "a replication factor of repmat must be an integer (got 1.5)");
    EVAL_ERROR("repmat(K, 1e10, 1e10)", 0,
               "matrix too large (10000000000x30000000000, at most 4194304 elements)");
    MATRIX("kron(eye(2), A)", 4, 4, 1, 2, 0, 0, 3, 4, 0, 0, 0, 0, 1, 2, 0, 0, 3, 4);
    MATRIX("kron(A, B)", 4, 4, 5, 6, 10, 12, 7, 8, 14, 16, 15, 18, 20, 24, 21, 24, 28, 32);
    MATRIX("kron([1 2], [1; 1])", 2, 2, 1, 2, 1, 2);
    MATRIX("kron(2, K)", 1, 3, 2, 4, 6);
    MATRIX("kron(K, [])", 0, 0, 0);
    MATRIX("diag(K, 1)", 4, 4, 0, 1, 0, 0, 0, 0, 2, 0, 0, 0, 0, 3, 0, 0, 0, 0);
    MATRIX("diag(K, -1)", 4, 4, 0, 0, 0, 0, 1, 0, 0, 0, 0, 2, 0, 0, 0, 0, 3, 0);
    MATRIX("diag(5, 1)", 2, 2, 0, 5, 0, 0);
    MATRIX("diag(M23, 1)", 2, 1, 2, 6);
    MATRIX("diag(M23, -1)", 1, 1, 4);
    MATRIX("diag(A, -1)", 1, 1, 3);
    MATRIX("diag(M23, 5)", 0, 1, 0);
    MATRIX("diag(M23, -1e300)", 0, 1, 0);
    MATRIX("diag(diag(A))", 2, 2, 1, 0, 0, 4);
    EVAL_ERROR("diag(K, 0.5)", 8, "the diagonal number of diag must be an integer (got 0.5)");
    EVAL_ERROR("diag(K, 1e300)", 0, "matrix too large (more than 4194304 elements)");
}

static void test_interp1(void)
{
    /* The table (0, 10), (1, 20), (3, 0): a rise of 10 per unit, then a fall of 10 per unit. */
    SCALAR("interp1([0 1 3], [10 20 0], 0.5)", 15.0);
    SCALAR("interp1([0 1 3], [10 20 0], 2)", 10.0);
    SCALAR("interp1([0 1 3], [10 20 0], 0)", 10.0); /* the breakpoints themselves */
    SCALAR("interp1([0 1 3], [10 20 0], 1)", 20.0);
    SCALAR("interp1([0 1 3], [10 20 0], 3)", 0.0);
    SCALAR("interp1([3 1 0], [0 20 10], 2)", 10.0);    /* decreasing points, the same table */
    SCALAR("interp1([10 20 40], 2.5)", 30.0);          /* x = 1:3 */
    SCALAR("interp1([0 1], [0 1], NaN)", NAN);         /* MATLAB: a NaN query gives NaN */
    SCALAR("interp1([0 0.1 0.3], [1 1 1], 0.2)", 1.0); /* a constant table stays exact */
    MATRIX("interp1([0 1 3], [10 20 0], [0.5 2; 1 3])", 2, 2, 15, 10, 20, 0);
    MATRIX("interp1([0 1 3]', [10 20 0]', [0.5 2])", 1, 2, 15, 10); /* the query's shape */
    /* Columns of a matrix side by side: row q holds the q-th query. */
    MATRIX("interp1([0 1], [1 2; 3 4], [0.5 0.25])", 2, 2, 2, 3, 1.5, 2.5);
    MATRIX("interp1([0 1], [1 2; 3 4], [0.5; 0.25])", 2, 2, 2, 3, 1.5, 2.5);
    EVAL_ERROR("interp1([0 1 3], [10 20 0], 4)", 28,
               "interp1: the query 4 is outside the table [0, 3] (limber does not extrapolate; "
               "clamp the query with min and max or extend the table)");
    EVAL_ERROR("interp1([0 1 3], [10 20 0], -1e-9)", 28,
               "interp1: the query -1.0000000000000001e-09 is outside the table [0, 3] (limber "
               "does not extrapolate; clamp the query with min and max or extend the table)");
    EVAL_ERROR("interp1([0 0 1], [1 2 3], 0.5)", 8,
               "the sample points of interp1 must be strictly monotonic (element 2 = 0 follows "
               "0)");
    EVAL_ERROR("interp1([0 2 1], [1 2 3], 0.5)", 8,
               "the sample points of interp1 must be strictly monotonic (element 3 = 1 follows "
               "2)");
    EVAL_ERROR("interp1([0 NaN], [1 2], 0.5)", 8,
               "the sample points of interp1 must be finite (element 2 is nan)");
    EVAL_ERROR("interp1([0 1], [1 2 3], 0.5)", 15,
               "interp1 needs one value per sample point: 2 points, values 1x3");
    EVAL_ERROR("interp1(1, 1, 1)", 8,
               "interp1 needs a vector of at least 2 sample points (got 1x1)");
    EVAL_ERROR("interp1(A, 1, 1)", 8,
               "interp1 needs a vector of at least 2 sample points (got 2x2)");
}

/* Every new operation within a budget: refused before its work when the work is too large. */
static void test_new_budgets(void)
{
    static const char *const big[] = {"1:1e12",
                                      "repmat(ones(1000), 1000, 1000)",
                                      "kron(eye(2000), eye(2000))",
                                      "linspace(0, 1, 1e9)",
                                      "K(ones(1, 4e6), ones(1, 4e6))",
                                      "diag(1:4e6)"};
    for (size_t i = 0; i < sizeof big / sizeof big[0]; i++) {
        lb_expr *e = NULL;
        lb_expr_error err;
        lb_value v = {0, 0, NULL, NULL};
        double total = 0;
        lb_expr_budget b = {1e8, 1e9, &total, SIZE_MAX, NULL, 0};
        lb_status rc = lb__expr_parse(NULL, big[i], &e, &err);
        lb_test_checks++;
        if (rc == LB_OK) {
            rc = lb__expr_eval_budget(e, lookup, (void *)&base, &b, &v, &err);
        }
        if (rc != LB_ERR_MODEL ||
            strstr(err.message, "the limit expr_flops = 1e+08 operations (raise it with --limit "
                                "expr_flops=N)") == NULL) {
            fail_at(__LINE__, big[i], err.message);
        }
        lb__value_free(&v);
        lb__expr_free(e);
    }
}

static void check_names(int line, const char *text, int n, const char *const *want)
{
    lb_expr *e = NULL;
    lb_expr_error err;
    int i;
    lb_test_checks++;
    if (lb__expr_parse(NULL, text, &e, &err) != LB_OK) {
        fail_at(line, text, err.message);
        return;
    }
    if (lb__expr_name_count(e) != n) {
        fail_at(line, text, "wrong number of names");
    } else {
        for (i = 0; i < n; i++) {
            if (strcmp(lb__expr_name_at(e, i), want[i]) != 0) {
                fail_at(line, text, lb__expr_name_at(e, i));
            }
        }
    }
    CHECK(lb__expr_name_at(e, n) == NULL && lb__expr_name_at(e, -1) == NULL);
    lb__expr_free(e);
}

static void test_names(void)
{
    static const char *const n1[] = {"a", "b", "K", "pi"};
    static const char *const n2[] = {"foo", "x"};
    static const char *const n3[] = {"e", "a", "b"};
    static const char *const n4[] = {"wn", "Kp"};
    check_names(__LINE__, "a*sin(b) + K(2) + pi", 4, n1);
    check_names(__LINE__, "foo(1) + x + x*foo", 2, n2);
    check_names(__LINE__, "e^2 + max(a, b) + a", 3, n3);
    check_names(__LINE__, "[1 2*0.3*wn wn^2 Kp]", 2, n4);
    check_names(__LINE__, "1 + sin(2)", 0, NULL);
}

/* ---- compiled scalar programs ------------------------------------------------------------ */

/* The run-time variables of the compile tests: x, y scalars and u of width 3, packed. */
static const char *const prog_vars[] = {"x", "y", "u"};
static const int prog_widths[] = {1, 1, 3};

static lb_expr_prog *compile_text(const char *text, lb_expr_error *err, lb_status *rc)
{
    lb_expr *e = NULL;
    lb_expr_prog *p = NULL;
    *rc = lb__expr_parse(NULL, text, &e, err);
    if (*rc == LB_OK) {
        *rc = lb__expr_compile_scalar(e, prog_vars, prog_widths, 3, lookup, (void *)&base, &p, err);
    }
    lb__expr_free(e);
    return p;
}

static void check_compile(int line, const char *text, double t, const double *vars, double want)
{
    lb_expr_error err;
    lb_status rc;
    lb_expr_prog *p = compile_text(text, &err, &rc);
    lb_test_checks++;
    if (!p) {
        fail_at(line, text, err.message);
        return;
    }
    if (fabs(lb__expr_prog_eval(p, t, vars) - want) > 1e-12 * (1 + fabs(want))) {
        char buf[100];
        snprintf(buf, sizeof buf, "= %.17g, expected %.17g", lb__expr_prog_eval(p, t, vars), want);
        fail_at(line, text, buf);
    }
    lb__expr_prog_free(p);
}

static void check_compile_error(int line, const char *text, int offset, const char *msg)
{
    lb_expr_error err;
    lb_status rc;
    lb_expr_prog *p = compile_text(text, &err, &rc);
    lb_test_checks++;
    if (p || rc != LB_ERR_MODEL || err.offset != offset || strcmp(err.message, msg) != 0) {
        char buf[600];
        snprintf(buf, sizeof buf, "got %d at %d \"%s\", expected an error at %d \"%s\"", (int)rc,
                 err.offset, err.message, offset, msg);
        fail_at(line, text, buf);
    }
    lb__expr_prog_free(p);
}

/* x+x*(x+x*(...)) keeps two operands waiting per level: 150 levels need a stack of 301. */
static void test_compile_stack(void)
{
    char text[2000] = "";
    const double v[] = {1, 0, 0, 0, 0};
    lb_expr_error err;
    lb_status rc;
    lb_expr_prog *p;
    int i, levels[] = {150, 100};
    for (i = 0; i < 2; i++) {
        int k;
        text[0] = '\0';
        for (k = 0; k < levels[i]; k++) {
            strcat(text, "x+x*(");
        }
        strcat(text, "x");
        for (k = 0; k < levels[i]; k++) {
            strcat(text, ")");
        }
        p = compile_text(text, &err, &rc);
        if (i == 0) {
            CHECK(p == NULL && rc == LB_ERR_MODEL);
            CHECK(strcmp(err.message, "expression too complex to compile (needs a stack of 301 "
                                      "values, at most 256)") == 0);
        } else {
            /* with x = 1 every level adds 1 + 1 * (...) */
            CHECK(p != NULL && lb__expr_prog_eval(p, 0.0, v) == 101.0);
        }
        lb__expr_prog_free(p);
    }
}

static void test_compile(void)
{
    const double v[] = {0.5, -1.25, 0.3, -0.7, 2.0}; /* x, y, u(1..3) */
    check_compile(__LINE__, "x", 0.0, v, 0.5);
    check_compile(__LINE__, "2*x + K(2)*u(3)", 0.0, v, 1.0 + 4.0);
    check_compile(__LINE__, "t*2", 1.5, v, 3.0);
    check_compile(__LINE__, "sin(t) + y^2", 0.7, v, sin(0.7) + 1.5625);
    check_compile(__LINE__, "-u(2)^2", 0.0, v, -0.49);
    check_compile(__LINE__, "numel(u)*x", 0.0, v, 1.5);
    check_compile(__LINE__, "numel(x+1)", 0.0, v, 1.0);
    check_compile(__LINE__, "max(K)*x", 0.0, v, 1.5);
    check_compile(__LINE__, "A(2,1) + x", 0.0, v, 3.5);
    check_compile(__LINE__, "max(x, y) + min(u(1), u(2))", 0.0, v, 0.5 - 0.7);
    check_compile(__LINE__, "atan2(y, x)", 0.0, v, atan2(-1.25, 0.5));
    check_compile(__LINE__, "x > 0 && y < 0", 0.0, v, 1.0);
    check_compile(__LINE__, "!(x > 0) || u(3) == 2", 0.0, v, 1.0);
    check_compile(__LINE__, "[x] + x'", 0.0, v, 1.0);
    check_compile(__LINE__, "min(x)", 0.0, v, 0.5);
    check_compile(__LINE__, "pi*x", 0.0, v, 3.14159265358979323846 / 2);
    check_compile(__LINE__, "u(1+1)", 0.0, v, -0.7);
    check_compile(__LINE__, "u(end)", 0.0, v, 2.0); /* end is the width of u */
    check_compile(__LINE__, "u(end-1) + x", 0.0, v, -0.2);
    check_compile(__LINE__, "length(u) + sum(x) + prod(y)", 0.0, v, 3 + 0.5 - 1.25);
    check_compile(__LINE__, "cumsum(x)", 0.0, v, 0.5);
    check_compile(__LINE__, "x * sum(K(2:end))", 0.0, v, 2.5); /* folded: 5 */
    check_compile(__LINE__, "interp1([0 1], [0 10], 0.25) * x", 0.0, v, 1.25);
    check_compile_error(__LINE__, "x:3", 1,
                        "a range of an input or t is a vector; it cannot be used in a compiled "
                        "expression");
    check_compile_error(__LINE__, "any(x)", 0,
                        "'any' of an input or t cannot be used in a compiled expression");
    check_compile_error(__LINE__, "interp1([0 1], [0 1], x)", 0,
                        "'interp1' of an input or t cannot be used in a compiled expression");
    check_compile_error(__LINE__, "sum(x, 1)", 0,
                        "'sum' of an input or t cannot be used in a compiled expression");
    check_compile_error(__LINE__, "repmat(x, 2)", 0,
                        "'repmat' returns a matrix; it cannot be used in a compiled expression");
    check_compile_error(__LINE__, "u(2:3)", 3,
                        "1x2 value where a compiled expression needs a scalar");
    check_compile_error(__LINE__, "u", 0, "'u' has 3 values; index it as u(k)");
    check_compile_error(__LINE__, "u(3, 1)", 0, "'u' is a vector; index it with one index");
    check_compile_error(__LINE__, "1 + u(4)", 6, "index 4 out of bounds for 'u' (3 values)");
    check_compile_error(__LINE__, "u(x)", 2, "the index of 'u' must be a constant");
    check_compile_error(__LINE__, "[x y]", 0,
                        "matrix literals are not allowed in a compiled expression");
    check_compile_error(__LINE__, "zeros(x)", 0,
                        "'zeros' returns a matrix; it cannot be used in a compiled expression");
    check_compile_error(__LINE__, "K*x", 0,
                        "'K' is 1x3; a compiled expression needs a scalar (index it)");
    check_compile_error(__LINE__, "x + [1 2]", 4,
                        "1x2 value where a compiled expression needs a scalar");
    check_compile_error(__LINE__, "K(x)", 0,
                        "'K' is not a variable here, so its index must be a constant");
    check_compile_error(__LINE__, "Kq*x", 0, "unknown name 'Kq'");
    check_compile_error(__LINE__, "sinn(x)", 0, "unknown function 'sinn'");
    check_compile_error(__LINE__, "sin(x, y)", 0,
                        "wrong number of arguments for 'sin' (expected 1, got 2)");
    test_compile_stack();
}

/* ---- random expressions: compiled program against the tree evaluator ------------------- */

static unsigned long long rng_state;

static unsigned rnd(unsigned n)
{
    /* 64-bit LCG (Knuth's MMIX constants); the high bits are the good ones. */
    rng_state = rng_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (unsigned)((rng_state >> 33) % n);
}

static void gen(char *buf, size_t cap, int depth)
{
    static const char *const leaves[] = {"x",    "y",      "u(1)", "u(2)", "u(3)", "t",
                                         "a",    "K(2)",   "2",    "0.5",  "3",    "pi",
                                         "1e-3", "A(2,1)", "[x]",  "x'"};
    static const char *const binops[] = {"+", "-",  "*",  "/",  "^",  ".*", "./", ".^", "<", "<=",
                                         ">", ">=", "==", "~=", "&&", "||", "&",  "|",  "!="};
    static const char *const fn1[] = {"sin",  "cos",   "tan", "asin",  "acos", "atan",
                                      "sqrt", "exp",   "log", "log10", "abs",  "floor",
                                      "ceil", "round", "min", "max"};
    static const char *const fn2[] = {"atan2", "min", "max"};
    size_t len = strlen(buf);
    char *p = buf + len;
    size_t room = cap - len;
    unsigned k = depth <= 0 ? 0 : rnd(6);
    if (room < 64) {
        snprintf(p, room, "1");
        return;
    }
    switch (k) {
    case 0:
        snprintf(p, room, "%s", leaves[rnd(sizeof leaves / sizeof leaves[0])]);
        break;
    case 1:
    case 2:
        strcat(p, "(");
        gen(buf, cap, depth - 1);
        strcat(buf, binops[rnd(sizeof binops / sizeof binops[0])]);
        gen(buf, cap, depth - 1);
        strcat(buf, ")");
        break;
    case 3:
        strcat(p, rnd(2) ? "-" : "!");
        gen(buf, cap, depth - 1);
        break;
    case 4:
        strcat(p, fn1[rnd(sizeof fn1 / sizeof fn1[0])]);
        strcat(buf, "(");
        gen(buf, cap, depth - 1);
        strcat(buf, ")");
        break;
    default:
        strcat(p, fn2[rnd(3)]);
        strcat(buf, "(");
        gen(buf, cap, depth - 1);
        strcat(buf, ", ");
        gen(buf, cap, depth - 1);
        strcat(buf, ")");
        break;
    }
}

static int same_double(double a, double b)
{
    return (isnan(a) && isnan(b)) || a == b;
}

static void test_compile_vs_tree(void)
{
    static double x[1], y[1], u[3], t[1];
    static const entry run_entries[] = {
        {"x", {1, 1, x, NULL}},   {"y", {1, 1, y, NULL}},   {"u", {3, 1, u, NULL}},
        {"t", {1, 1, t, NULL}},   {"a", {1, 1, d_a, NULL}}, {"K", {1, 3, d_K, NULL}},
        {"A", {2, 2, d_A, NULL}},
    };
    static const table run = {run_entries, 7};
    char text[2048];
    int iter, mismatches = 0, compiled = 0;
    rng_state = 12345;
    for (iter = 0; iter < 3000; iter++) {
        lb_expr *e = NULL;
        lb_expr_prog *p = NULL;
        lb_expr_error err;
        int trial;
        text[0] = '\0';
        gen(text, sizeof text, 1 + (int)rnd(6));
        if (lb__expr_parse(NULL, text, &e, &err) != LB_OK) {
            fail_at(__LINE__, text, err.message);
            continue;
        }
        if (lb__expr_compile_scalar(e, prog_vars, prog_widths, 3, lookup, (void *)&base, &p,
                                    &err) != LB_OK) {
            fail_at(__LINE__, text, err.message);
            lb__expr_free(e);
            continue;
        }
        compiled++;
        for (trial = 0; trial < 4; trial++) {
            double packed[5];
            lb_value v;
            x[0] = ((int)rnd(2001) - 1000) / 250.0;
            y[0] = ((int)rnd(2001) - 1000) / 250.0;
            u[0] = ((int)rnd(2001) - 1000) / 250.0;
            u[1] = trial == 3 ? 0.0 : ((int)rnd(2001) - 1000) / 250.0;
            u[2] = ((int)rnd(2001) - 1000) / 250.0;
            t[0] = rnd(1000) / 100.0;
            packed[0] = x[0];
            packed[1] = y[0];
            memcpy(packed + 2, u, sizeof u);
            if (lb__expr_eval(e, lookup, (void *)&run, &v, &err) != LB_OK || v.rows != 1 ||
                v.cols != 1) {
                fail_at(__LINE__, text, "tree evaluation failed");
            } else if (!same_double(v.v[0], lb__expr_prog_eval(p, t[0], packed))) {
                if (mismatches++ < 5) {
                    fail_at(__LINE__, text, "compiled and tree results differ");
                }
            }
            lb__value_free(&v);
        }
        lb__expr_prog_free(p);
        lb__expr_free(e);
    }
    CHECK(compiled == 3000);
    CHECK(mismatches == 0);
}

/* ---- robustness on garbage ----------------------------------------------------------------- */

static void check_garbage(const char *text, size_t len)
{
    lb_expr *e = NULL;
    lb_expr_prog *p = NULL;
    lb_expr_error err;
    lb_value v;
    lb_status rc = lb__expr_parse(NULL, text, &e, &err);
    if (rc != LB_OK) {
        if (rc != LB_ERR_PARSE || err.offset < 0 || (size_t)err.offset > len ||
            err.message[0] == '\0') {
            lb_test_fail(__FILE__, __LINE__, "bad parse failure %d at %d for a garbage input",
                         (int)rc, err.offset);
        }
        return;
    }
    rc = lb__expr_eval(e, lookup, (void *)&base, &v, &err);
    if (rc == LB_OK) {
        lb__value_free(&v);
    } else if (rc != LB_ERR_MODEL || err.offset < 0 || (size_t)err.offset > len ||
               err.message[0] == '\0') {
        lb_test_fail(__FILE__, __LINE__, "bad eval failure %d for '%s'", (int)rc, text);
    }
    rc = lb__expr_compile_scalar(e, prog_vars, prog_widths, 3, lookup, (void *)&base, &p, &err);
    if (rc == LB_OK) {
        const double vars[] = {1, 2, 3, 4, 5};
        (void)lb__expr_prog_eval(p, 0.5, vars);
        lb__expr_prog_free(p);
    } else if (rc != LB_ERR_MODEL || err.message[0] == '\0') {
        lb_test_fail(__FILE__, __LINE__, "bad compile failure %d for '%s'", (int)rc, text);
    }
    lb__expr_free(e);
}

static void test_garbage(void)
{
    static const char alphabet[] = "0123456789.eE+-*/^'()[],; \n<>=~!&|abxyuKAtpi_";
    static const char *const tokens[] = {
        "1",      "2.5", ".5",       "1e3",    "a",     "b",       "K",     "A",   "M23",
        "E",      "x",   "u",        "t",      "pi",    "e",       "sin",   "max", "zeros",
        "diag",   "eye", "size",     "numel",  "atan2", "(",       ")",     "[",   "]",
        ",",      ";",   " ",        " ",      "+",     "-",       "*",     "/",   "^",
        ".*",     "./",  ".^",       "'",      "<",     "==",      "~=",    "&&",  "||",
        "!",      "~",   "&",        "|",      "\n",    ":",       ":",     "end", "sum",
        "cumsum", "any", "linspace", "repmat", "kron",  "interp1", "length"};
    char text[300];
    int iter;
    size_t i, len;
    rng_state = 777;
    for (iter = 0; iter < 20000; iter++) {
        len = rnd(64);
        for (i = 0; i < len; i++) {
            unsigned r = rnd(4);
            /* Mostly characters of the language, sometimes any non-NUL byte. */
            text[i] = r ? alphabet[rnd(sizeof alphabet - 1)] : (char)(1 + rnd(255));
        }
        text[len] = '\0';
        check_garbage(text, len);
    }
    for (iter = 0; iter < 20000; iter++) {
        unsigned n = rnd(40);
        text[0] = '\0';
        for (i = 0; i < n; i++) {
            strcat(text, tokens[rnd(sizeof tokens / sizeof tokens[0])]);
        }
        check_garbage(text, strlen(text));
    }
    CHECK(1); /* reaching here without a crash or a sanitizer report is the test */
}

int main(void)
{
    test_numbers();
    test_precedence();
    test_matrices();
    test_arithmetic();
    test_functions();
    test_indexing();
    test_shadowing();
    test_errors();
    test_misc();
    test_limits();
    test_ranges();
    test_index_slices();
    test_reductions();
    test_constructors();
    test_interp1();
    test_new_budgets();
    test_names();
    test_compile();
    test_compile_vs_tree();
    test_garbage();
    return lb_test_report("test_expr");
}
