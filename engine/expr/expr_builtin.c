/*
 * Builtin functions, constants and the scalar meaning of every operator. The tree evaluator
 * and the compiled scalar programs both come here, so a compiled Fcn and a parameter evaluated
 * from the same text agree to the last bit.
 */
#include <math.h>
#include <string.h>

#include "engine/expr/expr_ast.h"

static const char *const fn_names[LB_FN_COUNT] = {
    "sin",   "cos",   "tan",      "asin",   "acos",  "atan",    "sqrt", "exp",  "log",
    "log10", "abs",   "floor",    "ceil",   "round", "atan2",   "min",  "max",  "numel",
    "size",  "zeros", "ones",     "eye",    "diag",  "length",  "sum",  "prod", "cumsum",
    "any",   "all",   "linspace", "repmat", "kron",  "interp1",
};

int lb__expr_fn_find(const char *name)
{
    int i;
    for (i = 0; i < LB_FN_COUNT; i++) {
        if (strcmp(fn_names[i], name) == 0) {
            return i;
        }
    }
    return -1;
}

const char *lb__expr_fn_name(int fn)
{
    return fn >= 0 && fn < LB_FN_COUNT ? fn_names[fn] : "?";
}

int lb__expr_fn_arity_ok(int fn, int argc, const char **expected)
{
    if (fn <= LB_FN_ROUND || fn == LB_FN_NUMEL || fn == LB_FN_LENGTH) {
        *expected = "1";
        return argc == 1;
    }
    if (fn == LB_FN_ATAN2 || fn == LB_FN_KRON) {
        *expected = "2";
        return argc == 2;
    }
    if (fn == LB_FN_MIN || fn == LB_FN_MAX) {
        *expected = "1 to 3";
        return argc >= 1 && argc <= 3;
    }
    if (fn == LB_FN_SIZE || fn == LB_FN_DIAG || (fn >= LB_FN_SUM && fn <= LB_FN_ALL)) {
        *expected = "1 or 2";
        return argc == 1 || argc == 2;
    }
    if (fn == LB_FN_LINSPACE || fn == LB_FN_REPMAT || fn == LB_FN_INTERP1) {
        *expected = "2 or 3";
        return argc == 2 || argc == 3;
    }
    *expected = "0 to 2"; /* zeros ones eye */
    return argc <= 2;
}

double lb__expr_fn1(int fn, double x)
{
    switch (fn) {
    case LB_FN_SIN:
        return sin(x);
    case LB_FN_COS:
        return cos(x);
    case LB_FN_TAN:
        return tan(x);
    case LB_FN_ASIN:
        return asin(x);
    case LB_FN_ACOS:
        return acos(x);
    case LB_FN_ATAN:
        return atan(x);
    case LB_FN_SQRT:
        return sqrt(x);
    case LB_FN_EXP:
        return exp(x);
    case LB_FN_LOG:
        return log(x);
    case LB_FN_LOG10:
        return log10(x);
    case LB_FN_ABS:
        return fabs(x);
    case LB_FN_FLOOR:
        return floor(x);
    case LB_FN_CEIL:
        return ceil(x);
    case LB_FN_ROUND:
        return round(x); /* half away from zero, as MATLAB */
    default:
        return NAN;
    }
}

int lb__expr_constant(const char *name, double *out)
{
    if (strcmp(name, "pi") == 0) {
        *out = 3.14159265358979323846;
    } else if (strcmp(name, "e") == 0) {
        *out = 2.71828182845904523536;
    } else if (strcmp(name, "Inf") == 0 || strcmp(name, "inf") == 0) {
        *out = INFINITY;
    } else if (strcmp(name, "NaN") == 0 || strcmp(name, "nan") == 0) {
        *out = NAN;
    } else {
        return 0;
    }
    return 1;
}

double lb__expr_scalar_binop(int op, double a, double b)
{
    switch (op) {
    case LB_OP_ADD:
        return a + b;
    case LB_OP_SUB:
        return a - b;
    case LB_OP_MUL:
    case LB_OP_EMUL:
        return a * b;
    case LB_OP_DIV:
    case LB_OP_EDIV:
        return a / b;
    case LB_OP_POW:
    case LB_OP_EPOW:
        return pow(a, b);
    case LB_OP_LT:
        return a < b;
    case LB_OP_LE:
        return a <= b;
    case LB_OP_GT:
        return a > b;
    case LB_OP_GE:
        return a >= b;
    case LB_OP_EQ:
        return a == b;
    case LB_OP_NE:
        return a != b;
    case LB_OP_EAND:
    case LB_OP_AND:
        return a != 0 && b != 0;
    case LB_OP_EOR:
    case LB_OP_OR:
        return a != 0 || b != 0;
    case LB_OP_ATAN2:
        return atan2(a, b);
    case LB_OP_MIN:
        return fmin(a, b); /* NaN is ignored, as MATLAB's min does */
    case LB_OP_MAX:
        return fmax(a, b);
    default:
        return NAN;
    }
}

double lb__expr_scalar_unop(int op, double a)
{
    switch (op) {
    case LB_OP_NEG:
        return -a;
    case LB_OP_PLUS:
        return a;
    case LB_OP_NOT:
        return a == 0;
    default:
        return NAN;
    }
}

const char *lb__expr_op_text(int op)
{
    static const char *const text[] = {"+",  "-",  "*", "/",  "^",  ".*",    "./",  ".^",
                                       "<",  "<=", ">", ">=", "==", "~=",    "&",   "|",
                                       "&&", "||", "-", "+",  "!",  "atan2", "min", "max"};
    return op >= 0 && op < (int)(sizeof text / sizeof text[0]) ? text[op] : "?";
}
