/*
 * Scalar programs: the compiled form of a Fcn expression for the run-time hot path.
 *
 * Compilation walks the tree once. A subtree that mentions neither a variable nor t is evaluated
 * right away by the tree evaluator and folded into one constant, so diagram parameters (looked up
 * once), matrices indexed with constants (K(2)) and even max(K) cost nothing at run time; it must
 * give a scalar. What is left is scalar arithmetic on variables, emitted as a postfix program whose
 * operand stack depth is known at compile time, so evaluation needs neither allocation nor
 * bounds checks.
 *
 * Names resolve in this order: the variables, then t (time), then the lookup, then the builtin
 * constants.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/expr/expr_ast.h"

typedef enum prog_code {
    P_CONST,
    P_VAR,
    P_TIME,
    P_NEG,
    P_NOT,
    P_FN1, /* arg: builtin function id */
    P_ADD,
    P_SUB,
    P_MUL,
    P_DIV,
    P_BINOP /* arg: any other lb_expr_op */
} prog_code;

typedef struct prog_op {
    int code;
    int arg;  /* P_VAR: slot in the packed vars; P_FN1: function; P_BINOP: operator */
    double c; /* P_CONST */
} prog_op;

struct lb_expr_prog {
    const lb_allocator *alloc; /* the expression's: frees the program */
    int n_ops;
    int stack_size;
    prog_op ops[];
};

typedef struct compiler {
    const lb_expr *e;
    const char *const *vars;
    int n_vars;
    int *var_offset;        /* n_vars + 1: packed start of each variable, then the total */
    unsigned char *runtime; /* per node: the subtree depends on a variable or t */
    lb_expr_ctx ctx;        /* for folding constant subtrees */
    prog_op *ops;
    int n_ops, cap_ops;
    int depth, max_depth;
} compiler;

static int emit(compiler *c, int node);

static const lb_expr_node *node_at(const compiler *c, int node)
{
    return &c->e->nodes[node];
}

static const char *node_name(const compiler *c, int node)
{
    return c->e->strs + c->e->nodes[node].name;
}

static int width_of(const compiler *c, int var)
{
    return c->var_offset[var + 1] - c->var_offset[var];
}

/* Variable index of name, n_vars for t, or -1 for anything else. */
static int find_var(const compiler *c, const char *name)
{
    int i;
    for (i = 0; i < c->n_vars; i++) {
        if (c->vars[i] && strcmp(c->vars[i], name) == 0) {
            return i;
        }
    }
    return strcmp(name, "t") == 0 ? c->n_vars : -1;
}

static int error(compiler *c, int offset, int rc, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static int error(compiler *c, int offset, int rc, const char *fmt, ...)
{
    va_list ap;
    lb_expr_error *err = c->ctx.err;
    if (err) {
        err->offset = offset;
        va_start(ap, fmt);
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
    }
    return rc;
}

static unsigned char mark_runtime(compiler *c, int node)
{
    const lb_expr_node *n = node_at(c, node);
    unsigned char r = 0;
    int k;
    for (k = n->child; k >= 0; k = node_at(c, k)->next) {
        r |= mark_runtime(c, k);
    }
    if ((n->kind == LB_EXPR_NAME || n->kind == LB_EXPR_CALL) &&
        find_var(c, node_name(c, node)) >= 0) {
        r = 1;
    }
    c->runtime[node] = r;
    return r;
}

static int push_op(compiler *c, int code, int arg, double value)
{
    if (c->n_ops == c->cap_ops) {
        int cap = c->cap_ops ? 2 * c->cap_ops : 16;
        prog_op *ops = lb__expr_realloc(c->e->alloc, c->ops, (size_t)cap * sizeof *ops);
        if (!ops) {
            lb__expr_set_error(c->ctx.err, 0, "out of memory");
            return LB_ERR_NOMEM;
        }
        c->ops = ops;
        c->cap_ops = cap;
    }
    c->ops[c->n_ops].code = code;
    c->ops[c->n_ops].arg = arg;
    c->ops[c->n_ops].c = value;
    c->n_ops++;
    if (code == P_CONST || code == P_VAR || code == P_TIME) {
        if (++c->depth > c->max_depth) {
            c->max_depth = c->depth;
        }
    } else if (code != P_NEG && code != P_NOT && code != P_FN1) {
        c->depth--;
    }
    return LB_OK;
}

/* Evaluate a subtree free of variables with the tree evaluator. */
static int eval_constant(compiler *c, int node, double *out)
{
    const lb_expr_node *n = node_at(c, node);
    lb_value v;
    lb_status rc = lb__expr_eval_node(&c->ctx, node, &v);
    if (rc != LB_OK) {
        return rc;
    }
    if (v.rows * v.cols != 1) {
        if (n->kind == LB_EXPR_NAME) {
            rc = error(c, n->offset, LB_ERR_MODEL,
                       "'%s' is %dx%d; a compiled expression needs a scalar (index it)",
                       node_name(c, node), v.rows, v.cols);
        } else {
            rc = error(c, n->offset, LB_ERR_MODEL,
                       "%dx%d value where a compiled expression needs a scalar", v.rows, v.cols);
        }
    } else {
        *out = v.v[0];
    }
    lb__value_free(&v);
    return rc;
}

static int emit_constant(compiler *c, int node)
{
    double x = 0.0;
    int rc = eval_constant(c, node, &x);
    return rc != LB_OK ? rc : push_op(c, P_CONST, 0, x);
}

/* A variable (or t) by name, u, or indexed with a constant, u(2). */
static int emit_var(compiler *c, int node)
{
    const lb_expr_node *n = node_at(c, node);
    const char *name = node_name(c, node);
    int var = find_var(c, name);
    int width = var == c->n_vars ? 1 : width_of(c, var);
    int slot = var == c->n_vars ? 0 : c->var_offset[var];
    double k = 1.0;
    int rc;
    if (n->kind == LB_EXPR_CALL && n->n_child > 1) {
        return error(c, n->offset, LB_ERR_MODEL, "'%s' is a vector; index it with one index", name);
    }
    if (n->kind == LB_EXPR_CALL && n->n_child == 1) {
        int a = n->child;
        if (c->runtime[a]) {
            return error(c, node_at(c, a)->offset, LB_ERR_MODEL,
                         "the index of '%s' must be a constant", name);
        }
        c->ctx.end = width; /* u(end) is u(width) */
        rc = eval_constant(c, a, &k);
        c->ctx.end = -1;
        if (rc != LB_OK) {
            return rc;
        }
        if (!(k >= 1.0) || k != floor(k) || k > width) {
            lb__expr_set_error(c->ctx.err, node_at(c, a)->offset,
                               "index %.17g out of bounds for '%s' (%d values)", k, name, width);
            return LB_ERR_MODEL;
        }
    } else if (width != 1) {
        return error(c, n->offset, LB_ERR_MODEL, "'%s' has %d values; index it as %s(k)", name,
                     width, name);
    }
    if (var == c->n_vars) {
        return push_op(c, P_TIME, 0, 0.0);
    }
    return push_op(c, P_VAR, slot + (int)k - 1, 0.0);
}

static int emit_children(compiler *c, int node)
{
    int k, rc = LB_OK;
    for (k = node_at(c, node)->child; k >= 0 && rc == LB_OK; k = node_at(c, k)->next) {
        rc = emit(c, k);
    }
    return rc;
}

/* numel(x) with x depending on variables: the width of a bare vector variable, else 1 (anything
 * else that compiles is a scalar; it is compiled only to check it, then dropped). */
static int emit_numel(compiler *c, int node)
{
    int a = node_at(c, node)->child, var = -1, n_ops = c->n_ops, depth = c->depth, rc;
    const lb_expr_node *arg = node_at(c, a);
    if (arg->kind == LB_EXPR_NAME || (arg->kind == LB_EXPR_CALL && arg->n_child == 0)) {
        var = find_var(c, node_name(c, a));
    }
    if (var >= 0 && var < c->n_vars) {
        return push_op(c, P_CONST, 0, width_of(c, var));
    }
    rc = emit(c, a);
    c->n_ops = n_ops;
    c->depth = depth;
    return rc != LB_OK ? rc : push_op(c, P_CONST, 0, 1.0);
}

static int emit_call(compiler *c, int node)
{
    const lb_expr_node *n = node_at(c, node);
    const char *name = node_name(c, node);
    const char *expected;
    const lb_value *found;
    lb_value tmp;
    double storage;
    int rc;
    if (find_var(c, name) >= 0) {
        return emit_var(c, node);
    }
    if (lb__expr_resolve(&c->ctx, name, &found, &tmp, &storage)) {
        return error(c, n->offset, LB_ERR_MODEL,
                     "'%s' is not a variable here, so its index must be a constant", name);
    }
    if (n->fn < 0) {
        return error(c, n->offset, LB_ERR_MODEL, "unknown function '%s'", name);
    }
    if (!lb__expr_fn_arity_ok(n->fn, n->n_child, &expected)) {
        lb__expr_set_error(c->ctx.err, n->offset,
                           "wrong number of arguments for '%s' (expected %s, got %d)", name,
                           expected, n->n_child);
        return LB_ERR_MODEL;
    }
    if (n->fn == LB_FN_NUMEL || n->fn == LB_FN_LENGTH) {
        return emit_numel(c, node); /* the length of a vector variable is its width too */
    }
    if ((n->fn == LB_FN_SUM || n->fn == LB_FN_PROD || n->fn == LB_FN_CUMSUM) && n->n_child == 1) {
        return emit(c, n->child); /* of a scalar: the scalar */
    }
    if ((n->fn >= LB_FN_ATAN2 && n->fn <= LB_FN_MAX && n->n_child == 3) || n->fn == LB_FN_SUM ||
        n->fn == LB_FN_PROD || n->fn == LB_FN_CUMSUM || n->fn == LB_FN_ANY || n->fn == LB_FN_ALL ||
        n->fn == LB_FN_INTERP1) {
        return error(c, n->offset, LB_ERR_MODEL,
                     "'%s' of an input or t cannot be used in a compiled expression", name);
    }
    if (n->fn > LB_FN_MAX) {
        return error(c, n->offset, LB_ERR_MODEL,
                     "'%s' returns a matrix; it cannot be used in a compiled expression", name);
    }
    rc = emit_children(c, node);
    if (rc != LB_OK || n->n_child == 1) {
        /* min(x) and max(x) of a scalar are x. */
        return rc != LB_OK || n->fn > LB_FN_ROUND ? rc : push_op(c, P_FN1, n->fn, 0.0);
    }
    return push_op(c, P_BINOP,
                   n->fn == LB_FN_ATAN2 ? LB_OP_ATAN2
                   : n->fn == LB_FN_MIN ? LB_OP_MIN
                                        : LB_OP_MAX,
                   0.0);
}

static int binary_code(int op)
{
    switch (op) {
    case LB_OP_ADD:
        return P_ADD;
    case LB_OP_SUB:
        return P_SUB;
    case LB_OP_MUL:
    case LB_OP_EMUL:
        return P_MUL;
    case LB_OP_DIV:
    case LB_OP_EDIV:
        return P_DIV;
    default:
        return P_BINOP;
    }
}

static int emit(compiler *c, int node)
{
    const lb_expr_node *n = node_at(c, node);
    int rc;
    if (!c->runtime[node]) {
        return emit_constant(c, node);
    }
    switch (n->kind) {
    case LB_EXPR_NAME:
        return emit_var(c, node);
    case LB_EXPR_CALL:
        return emit_call(c, node);
    case LB_EXPR_UNARY:
        rc = emit(c, n->child);
        if (rc != LB_OK || n->op == LB_OP_PLUS) {
            return rc;
        }
        return push_op(c, n->op == LB_OP_NEG ? P_NEG : P_NOT, 0, 0.0);
    case LB_EXPR_BINARY:
        rc = emit_children(c, node);
        return rc != LB_OK ? rc : push_op(c, binary_code(n->op), n->op, 0.0);
    case LB_EXPR_TRANSPOSE:
        return emit(c, n->child); /* of a scalar */
    case LB_EXPR_MATRIX:
        if (n->n_child == 1 && node_at(c, n->child)->n_child == 1) {
            return emit(c, node_at(c, n->child)->child); /* [x] is x */
        }
        return error(c, n->offset, LB_ERR_MODEL,
                     "matrix literals are not allowed in a compiled expression");
    case LB_EXPR_RANGE:
        return error(c, n->offset, LB_ERR_MODEL,
                     "a range of an input or t is a vector; it cannot be used in a compiled "
                     "expression");
    default:
        return error(c, n->offset, LB_ERR_MODEL, "internal error: bad node");
    }
}

static int setup_vars(compiler *c, const int *widths, int n_vars)
{
    int i;
    c->var_offset = lb__expr_malloc(c->e->alloc, ((size_t)n_vars + 1) * sizeof *c->var_offset);
    if (!c->var_offset) {
        return error(c, 0, LB_ERR_NOMEM, "out of memory");
    }
    c->var_offset[0] = 0;
    for (i = 0; i < n_vars; i++) {
        int w = widths ? widths[i] : 1;
        if (w < 0 || w > LB_EXPR_MAX_ELEMENTS) {
            return error(c, 0, LB_ERR_USAGE, "variable '%s' has a bad width %d",
                         c->vars[i] ? c->vars[i] : "?", w);
        }
        c->var_offset[i + 1] = c->var_offset[i] + w;
        if (c->var_offset[i + 1] > LB_EXPR_MAX_ELEMENTS) {
            return error(c, 0, LB_ERR_USAGE, "variables too wide");
        }
    }
    return LB_OK;
}

static lb_status finish(compiler *c, lb_expr_prog **out)
{
    lb_expr_prog *p;
    if (c->max_depth > LB_EXPR_PROG_MAX_STACK) {
        return (lb_status)error(c, 0, LB_ERR_MODEL,
                                "expression too complex to compile (needs a stack of %d "
                                "values, at most %d)",
                                c->max_depth, LB_EXPR_PROG_MAX_STACK);
    }
    p = lb__expr_malloc(c->e->alloc, sizeof *p + (size_t)c->n_ops * sizeof p->ops[0]);
    if (!p) {
        return (lb_status)error(c, 0, LB_ERR_NOMEM, "out of memory");
    }
    p->alloc = c->e->alloc;
    p->n_ops = c->n_ops;
    p->stack_size = c->max_depth;
    memcpy(p->ops, c->ops, (size_t)c->n_ops * sizeof p->ops[0]);
    *out = p;
    return LB_OK;
}

lb_status lb__expr_compile_scalar(const lb_expr *e, const char *const *vars, const int *widths,
                                  int n_vars, lb_expr_lookup lookup, void *user, lb_expr_prog **out,
                                  lb_expr_error *err)
{
    return lb__expr_compile_scalar_budget(e, vars, widths, n_vars, lookup, user, NULL, out, err);
}

lb_status lb__expr_compile_scalar_budget(const lb_expr *e, const char *const *vars,
                                         const int *widths, int n_vars, lb_expr_lookup lookup,
                                         void *user, lb_expr_budget *budget, lb_expr_prog **out,
                                         lb_expr_error *err)
{
    compiler c;
    double work = 0;
    int rc;
    *out = NULL;
    if (err) {
        err->offset = 0;
        err->message[0] = '\0';
    }
    if (!e || n_vars < 0 || (n_vars > 0 && !vars)) {
        lb__expr_set_error(err, 0, "bad arguments to compile");
        return LB_ERR_USAGE;
    }
    memset(&c, 0, sizeof c);
    c.e = e;
    c.vars = vars;
    c.n_vars = n_vars;
    c.ctx.e = e;
    c.ctx.lookup = lookup;
    c.ctx.user = user;
    c.ctx.err = err;
    c.ctx.budget = budget;
    c.ctx.work = &work;
    c.ctx.end = -1;
    rc = setup_vars(&c, widths, n_vars);
    if (rc == LB_OK) {
        c.runtime = lb__expr_malloc(e->alloc, (size_t)e->n_nodes + 1);
        rc = c.runtime ? LB_OK : error(&c, 0, LB_ERR_NOMEM, "out of memory");
    }
    if (rc == LB_OK) {
        mark_runtime(&c, e->root);
        rc = emit(&c, e->root);
    }
    if (rc == LB_OK) {
        rc = finish(&c, out);
    }
    lb__expr_mfree(e->alloc, c.var_offset);
    lb__expr_mfree(e->alloc, c.runtime);
    lb__expr_mfree(e->alloc, c.ops);
    if (rc != LB_OK && rc != LB_ERR_NOMEM && rc != LB_ERR_USAGE) {
        rc = LB_ERR_MODEL;
    }
    return (lb_status)rc;
}

double lb__expr_prog_eval(const lb_expr_prog *p, double t, const double *vars)
{
    double s[LB_EXPR_PROG_MAX_STACK];
    int sp = -1, i;
    if (!p) {
        return NAN;
    }
    for (i = 0; i < p->n_ops; i++) {
        const prog_op *o = &p->ops[i];
        switch (o->code) {
        case P_CONST:
            s[++sp] = o->c;
            break;
        case P_VAR:
            s[++sp] = vars[o->arg];
            break;
        case P_TIME:
            s[++sp] = t;
            break;
        case P_NEG:
            s[sp] = -s[sp];
            break;
        case P_NOT:
            s[sp] = s[sp] == 0;
            break;
        case P_FN1:
            s[sp] = lb__expr_fn1(o->arg, s[sp]);
            break;
        case P_ADD:
            sp--;
            s[sp] = s[sp] + s[sp + 1];
            break;
        case P_SUB:
            sp--;
            s[sp] = s[sp] - s[sp + 1];
            break;
        case P_MUL:
            sp--;
            s[sp] = s[sp] * s[sp + 1];
            break;
        case P_DIV:
            sp--;
            s[sp] = s[sp] / s[sp + 1];
            break;
        default:
            sp--;
            s[sp] = lb__expr_scalar_binop(o->arg, s[sp], s[sp + 1]);
            break;
        }
    }
    return sp == 0 ? s[0] : NAN;
}

void lb__expr_prog_free(lb_expr_prog *p)
{
    if (p) {
        lb__expr_mfree(p->alloc, p);
    }
}
