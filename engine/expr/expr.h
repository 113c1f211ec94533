/*
 * The parameter expression language (internal).
 *
 * MATLAB-like expressions: numbers, names, + - * / ^ (matrix semantics for * and ^ with a
 * scalar exponent; .* ./ .^ elementwise), unary minus and plus, parentheses, comparisons
 * (< <= > >= == ~= !=, giving 1 or 0), ranges a:b and a:s:b (MATLAB's colon), matrices
 * [1 2; 3 4] and [1, 2], the transpose ', pi, e, functions sin cos tan asin acos atan atan2 sqrt
 * exp log log10 abs min max floor ceil round numel length size, the reductions sum prod cumsum
 * any all (and min max along a dimension), zeros ones eye diag linspace repmat kron, and
 * interp1. Indexing x(i) and x(i,j) is 1-based, with vectors of indices, ':' and 'end'.
 * Functions apply elementwise where that makes sense. docs/format.md section 4 is the
 * reference, each with its MATLAB semantics.
 *
 * A text is parsed once into an lb_expr; it can then be evaluated many times against a lookup
 * for names, or compiled into an allocation-free scalar program for run-time use (Fcn).
 * Errors carry the byte offset inside the text. All functions are re-entrant.
 *
 * Memory: lb__expr_parse takes the allocator everything derived from the expression uses (the
 * tree, every value an evaluation returns, a compiled program); NULL means the C library's. An
 * engine caller passes its context's, so an allocation-failure test reaches the expressions
 * too. Every failure to allocate is a clean LB_ERR_NOMEM that frees what was allocated.
 *
 * Details a caller may rely on (the private syntax tree is in expr_ast.h):
 *  - Precedence is MATLAB's: -2^2 == -4, 2^-1 == 0.5, ^ is left-associative (2^3^2 == 64), and
 *    ! (also ~) binds tighter than the binary operators. & and | are elementwise, && and ||
 *    need scalars (both sides are always evaluated). Comparisons give 1 or 0; NaN ~= NaN is 1.
 *  - Inside brackets whitespace separates elements, and "a -b" is two elements while "a - b"
 *    and "a-b" are one; a newline inside brackets ends a row; empty rows and [] parts are
 *    dropped from concatenations.
 *  - x(k) on a matrix is MATLAB's column-major linear index; x(i,j) is row i, column j; x() is x.
 *    'end' is a keyword (only inside an index); interp1 refuses a query outside its table
 *    (MATLAB gives NaN).
 *    A name the lookup knows is a variable even when a builtin function has the same name.
 *  - Constants pi, e, Inf (inf), NaN (nan) are used only when the lookup does not know the name.
 *  - Domain problems are values, not errors: sqrt(-1) is NaN, log(0) is -Inf, a singular
 *    matrix to a negative power is all Inf. min/max skip NaN (fmin/fmax).
 *  - Limits against hostile input: nesting (parentheses, brackets, arguments, prefix operators)
 *    at most 200 levels, tree height at most 1000 operations (a chain 1+1+...+1 of more than
 *    ~1000 terms is refused), matrices at most 4194304 elements.
 */
#ifndef LIMBER_EXPR_H
#define LIMBER_EXPR_H

#include "limber/block.h"
#include "limber/limber.h" /* lb_allocator */

/* A matrix value, row-major. A scalar is 1 x 1; an empty matrix is 0 x 0. Owns v, allocated
 * with alloc (NULL: the C library's), so lb__value_free needs no allocator argument. */
typedef struct lb_value {
    int rows, cols;
    double *v;
    const lb_allocator *alloc;
} lb_value;

typedef struct lb_expr_error {
    int offset; /* byte offset into the expression text, 0-based */
    char message[256];
} lb_expr_error;

typedef struct lb_expr lb_expr;

/* Parse text. On failure returns LB_ERR_PARSE and fills err (offset and message such as
 * "expected ')'"), LB_ERR_NOMEM when out of memory. alloc (borrowed: it must outlive the
 * expression, its values and its programs) may be NULL for the C library's allocator. */
lb_status lb__expr_parse(const lb_allocator *alloc, const char *text, lb_expr **out,
                         lb_expr_error *err);
void lb__expr_free(lb_expr *e);

/* Free variables the expression refers to, each once, in order of first appearance. The strings
 * belong to the expression. Builtin function names in call position are not listed (sin(x)
 * lists x), but a call of any other name is indexing and is listed (foo(2) lists foo). pi, e,
 * Inf and NaN ARE listed: the caller decides whether they resolve to a user parameter; when the
 * lookup does not know them the evaluator falls back to the constants. Caveat: a parameter
 * that shadows a builtin function and is used only in call position (max(2) with a parameter
 * named max) is not listed. */
int lb__expr_name_count(const lb_expr *e);
const char *lb__expr_name_at(const lb_expr *e, int i);

/* Resolve a name: return 1 and set *out to a borrowed value (it must stay valid during the
 * evaluation), or 0 when the name is unknown. */
typedef int (*lb_expr_lookup)(void *user, const char *name, const lb_value **out);

/* Evaluate. On failure returns LB_ERR_MODEL (unknown name, shape mismatch, bad function
 * arguments, ...) with err->offset pointing at the offending part (LB_ERR_NOMEM when out of
 * memory); out is then empty. lookup may be NULL. out is owned by the caller
 * (lb__value_free). */
lb_status lb__expr_eval(const lb_expr *e, lb_expr_lookup lookup, void *user, lb_value *out,
                        lb_expr_error *err);

/* The work and memory an evaluation may take (engine/core/budget.c fills it from lb_limits):
 * work is counted in arithmetic operations, estimated before each matrix product or power (n*k*m
 * for a product, that times the number of products for ^) and counted as one per element of
 * every intermediate value; memory is the bytes of the values evaluations return (what their
 * callers keep). A refusal is LB_ERR_MODEL whose message names the limit (expr_flops,
 * expr_flops_total or memory), its value and "--limit NAME=N". */
typedef struct lb_expr_budget {
    double flops;       /* one evaluation; <= 0: no limit */
    double flops_total; /* every evaluation counted in *total; <= 0: no limit */
    double *total;      /* running count of the work, may be NULL */
    size_t bytes_limit; /* SIZE_MAX: no limit */
    size_t *bytes;      /* running count of the bytes returned, may be NULL */
    size_t bytes_base;  /* bytes already spent elsewhere under the same limit */
} lb_expr_budget;

/* lb__expr_eval within a budget (NULL: none). */
lb_status lb__expr_eval_budget(const lb_expr *e, lb_expr_lookup lookup, void *user,
                               lb_expr_budget *budget, lb_value *out, lb_expr_error *err);

/* Value helpers. alloc may be NULL (the C library's); the value remembers it. */
lb_status lb__value_alloc(lb_value *v, const lb_allocator *alloc, int rows, int cols); /* zeroed */
lb_status lb__value_copy(lb_value *dst, const lb_allocator *alloc, const lb_value *src);
void lb__value_free(lb_value *v);

/* Scalar programs for the run-time hot path. Variables are vars[i] with widths[i] values each,
 * packed (widths NULL: all scalars); "t" is the time argument; other names are resolved once
 * through lookup and must be scalars (or indexed to one). The result must be a scalar.
 * Names resolve as: vars, then t, then lookup, then the builtin constants. A vector variable is
 * indexed u(k) with a constant k (1-based, checked against its width); numel(u) is its width.
 * Every subtree that mentions no variable and not t is evaluated once at compile time with the
 * full language (so K(2), max(K), size(A,1) are fine) and must give a scalar; what depends on
 * variables must be scalar arithmetic: matrix literals other than [x] and zeros/ones/eye/diag/
 * size are refused with a positioned LB_ERR_MODEL. The operand stack is a fixed local array of
 * 256 values; deeper expressions are refused at compile time. The program is immutable, so one
 * program may be evaluated from several threads at once. */
typedef struct lb_expr_prog lb_expr_prog;
lb_status lb__expr_compile_scalar(const lb_expr *e, const char *const *vars, const int *widths,
                                  int n_vars, lb_expr_lookup lookup, void *user, lb_expr_prog **out,
                                  lb_expr_error *err);
/* The same, with the constant subtrees folded within budget (NULL: no limits): the work of all
 * folds of one expression together is held to budget->flops. */
lb_status lb__expr_compile_scalar_budget(const lb_expr *e, const char *const *vars,
                                         const int *widths, int n_vars, lb_expr_lookup lookup,
                                         void *user, lb_expr_budget *budget, lb_expr_prog **out,
                                         lb_expr_error *err);
/* The program is allocated with the expression's allocator and remembers it. */
/* Allocation-free evaluation; p NULL gives NaN. */
double lb__expr_prog_eval(const lb_expr_prog *p, double t, const double *vars);
void lb__expr_prog_free(lb_expr_prog *p);

#endif /* LIMBER_EXPR_H */
