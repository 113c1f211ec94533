/*
 * Private to engine/expr: the syntax tree, the token stream and the helpers the parser, the
 * evaluator and the scalar compiler share. Nothing outside engine/expr (and its test) includes
 * this header.
 *
 * The tree lives in one growable array of nodes addressed by index; children form a linked list
 * (child, next) so that a call or a matrix row can collect any number of children without a
 * temporary buffer. Node indices grow in text order, which is what the free-name list relies on.
 */
#ifndef LIMBER_EXPR_AST_H
#define LIMBER_EXPR_AST_H

#include <stddef.h>

#include "engine/expr/expr.h"

/* Nesting of parentheses, brackets, call arguments and prefix operators. */
#define LB_EXPR_MAX_DEPTH 200
/* Height of the tree (a long chain a+b+c+... is as tall as it is long): it bounds the recursion
 * of the evaluator and the compiler. */
#define LB_EXPR_MAX_HEIGHT 1000
/* Largest matrix an expression may build (elements): a diagram is untrusted input. */
#define LB_EXPR_MAX_ELEMENTS (1 << 22)
/* Operand stack of a compiled scalar program, a local array of lb__expr_prog_eval. */
#define LB_EXPR_PROG_MAX_STACK 256

typedef enum lb_expr_kind {
    LB_EXPR_NUM,       /* num */
    LB_EXPR_NAME,      /* name */
    LB_EXPR_CALL,      /* name(children): a builtin function (fn >= 0) or indexing */
    LB_EXPR_UNARY,     /* op, one child */
    LB_EXPR_BINARY,    /* op, two children */
    LB_EXPR_TRANSPOSE, /* one child */
    LB_EXPR_MATRIX,    /* children are LB_EXPR_ROW nodes (empty rows dropped) */
    LB_EXPR_ROW,       /* children are the elements of one row */
    LB_EXPR_RANGE,     /* a:b (two children) or a:s:b (three, the step in the middle) */
    LB_EXPR_COLON,     /* a lone ':' argument, A(:, 1): every index of that dimension */
    LB_EXPR_END        /* 'end' inside an index: the size of the dimension it indexes */
} lb_expr_kind;

typedef enum lb_expr_op {
    LB_OP_ADD,
    LB_OP_SUB,
    LB_OP_MUL,  /* matrix product */
    LB_OP_DIV,  /* division by a scalar */
    LB_OP_POW,  /* scalar power, integer power of a square matrix */
    LB_OP_EMUL, /* .* */
    LB_OP_EDIV, /* ./ */
    LB_OP_EPOW, /* .^ */
    LB_OP_LT,
    LB_OP_LE,
    LB_OP_GT,
    LB_OP_GE,
    LB_OP_EQ,
    LB_OP_NE,
    LB_OP_EAND, /* & elementwise */
    LB_OP_EOR,  /* | elementwise */
    LB_OP_AND,  /* && scalars */
    LB_OP_OR,   /* || scalars */
    LB_OP_NEG,
    LB_OP_PLUS,
    LB_OP_NOT,
    /* Not produced by the parser: two-argument functions share the broadcasting code of the
     * operators and the binary opcodes of compiled programs. */
    LB_OP_ATAN2,
    LB_OP_MIN,
    LB_OP_MAX
} lb_expr_op;

typedef struct lb_expr_node {
    int kind;    /* lb_expr_kind */
    int op;      /* lb_expr_op for UNARY and BINARY */
    int fn;      /* CALL: builtin function id, or -1 when the name is not a builtin */
    int offset;  /* byte offset of the node in the text */
    int child;   /* first child, -1 when none */
    int next;    /* next sibling, -1 when last */
    int n_child; /* number of children */
    int height;  /* 1 for a leaf */
    int name;    /* NAME and CALL: offset into the string pool */
    double num;  /* NUM */
} lb_expr_node;

struct lb_expr {
    const lb_allocator *alloc; /* NULL: the C library's */
    lb_expr_node *nodes;
    int n_nodes, cap_nodes;
    char *strs; /* NUL-terminated names, back to back */
    size_t n_strs, cap_strs;
    int *free_names; /* offsets into strs, first appearance order, each once */
    int n_free;
    int root;
};

/* ---- tokens (expr_lex.c) ---------------------------------------------------------------- */

typedef enum lb_expr_tok_kind {
    LB_TOK_END,
    LB_TOK_NUM,
    LB_TOK_NAME,
    LB_TOK_PLUS,
    LB_TOK_MINUS,
    LB_TOK_STAR,
    LB_TOK_SLASH,
    LB_TOK_CARET,
    LB_TOK_DOT_STAR,
    LB_TOK_DOT_SLASH,
    LB_TOK_DOT_CARET,
    LB_TOK_QUOTE, /* ' and .' */
    LB_TOK_LPAREN,
    LB_TOK_RPAREN,
    LB_TOK_LBRACKET,
    LB_TOK_RBRACKET,
    LB_TOK_COMMA,
    LB_TOK_SEMI,
    LB_TOK_LT,
    LB_TOK_LE,
    LB_TOK_GT,
    LB_TOK_GE,
    LB_TOK_EQ,
    LB_TOK_NE,
    LB_TOK_AMP,
    LB_TOK_BAR,
    LB_TOK_AMPAMP,
    LB_TOK_BARBAR,
    LB_TOK_NOT, /* ! and ~ */
    LB_TOK_COLON
} lb_expr_tok_kind;

typedef struct lb_expr_tok {
    int kind;
    int start, len;     /* bytes of the token in the text */
    int space_before;   /* whitespace precedes the token */
    int newline_before; /* that whitespace holds a newline */
    double num;         /* LB_TOK_NUM */
} lb_expr_tok;

/* Split text into tokens ending with LB_TOK_END. *out is allocated with alloc (the caller frees
 * it with lb__expr_mfree) on LB_OK. */
lb_status lb__expr_lex(const lb_allocator *alloc, const char *text, lb_expr_tok **out, int *n_out,
                       lb_expr_error *err);

/* Fill e->free_names from the finished tree (expr_names.c). */
lb_status lb__expr_collect_names(lb_expr *e);

/* ---- shared helpers --------------------------------------------------------------------- */

/* Memory through an allocator, or the C library's when a is NULL (value.c). */
void *lb__expr_malloc(const lb_allocator *a, size_t size);
void *lb__expr_realloc(const lb_allocator *a, void *p, size_t size);
void lb__expr_mfree(const lb_allocator *a, void *p);

/* Fill err (may be NULL) with an offset and a printf-style message. */
void lb__expr_set_error(lb_expr_error *err, int offset, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Builtin functions (expr_builtin.c). */
typedef enum lb_expr_fn_id {
    LB_FN_SIN,
    LB_FN_COS,
    LB_FN_TAN,
    LB_FN_ASIN,
    LB_FN_ACOS,
    LB_FN_ATAN,
    LB_FN_SQRT,
    LB_FN_EXP,
    LB_FN_LOG,
    LB_FN_LOG10,
    LB_FN_ABS,
    LB_FN_FLOOR,
    LB_FN_CEIL,
    LB_FN_ROUND, /* the last elementwise one-argument function */
    LB_FN_ATAN2,
    LB_FN_MIN,
    LB_FN_MAX,
    LB_FN_NUMEL,
    LB_FN_SIZE,
    LB_FN_ZEROS,
    LB_FN_ONES,
    LB_FN_EYE,
    LB_FN_DIAG,
    LB_FN_LENGTH,
    LB_FN_SUM, /* the reductions along a dimension, sum to all (expr_reduce.c) */
    LB_FN_PROD,
    LB_FN_CUMSUM,
    LB_FN_ANY,
    LB_FN_ALL,
    LB_FN_LINSPACE, /* the constructors of expr_build.c */
    LB_FN_REPMAT,
    LB_FN_KRON,
    LB_FN_INTERP1,
    LB_FN_COUNT
} lb_expr_fn_id;

int lb__expr_fn_find(const char *name); /* id or -1 */
const char *lb__expr_fn_name(int fn);
/* 1 when fn accepts argc arguments; *expected describes the accepted counts ("1 or 2"). */
int lb__expr_fn_arity_ok(int fn, int argc, const char **expected);
/* Elementwise one-argument functions (fn <= LB_FN_ROUND). */
double lb__expr_fn1(int fn, double x);
/* Builtin constants pi, e, Inf, NaN: 1 and *out when name is one. */
int lb__expr_constant(const char *name, double *out);
/* Scalar semantics of every binary and unary operator; the tree evaluator applies them
 * elementwise and the compiled program inlines the same arithmetic. */
double lb__expr_scalar_binop(int op, double a, double b);
double lb__expr_scalar_unop(int op, double a);
const char *lb__expr_op_text(int op);

/* ---- matrix helpers (expr_matrix.c); they own nothing but out (allocated with alloc) ---- */

/* out = a op b elementwise, a scalar operand broadcast; err names op at offset on mismatch. */
lb_status lb__expr_elementwise(const lb_allocator *alloc, int op, const lb_value *a,
                               const lb_value *b, lb_value *out, int offset, lb_expr_error *err);
lb_status lb__expr_matmul(const lb_allocator *alloc, const lb_value *a, const lb_value *b,
                          lb_value *out, int offset, lb_expr_error *err);
lb_status lb__expr_mpower(const lb_allocator *alloc, const lb_value *a, const lb_value *b,
                          lb_value *out, int offset, lb_expr_error *err);
lb_status lb__expr_transpose(const lb_allocator *alloc, const lb_value *a, lb_value *out);
/* The operations lb__expr_matmul and lb__expr_mpower will do on these operands (0 for the cases
 * they refuse or hand to the elementwise code, which the result's size pays for). */
double lb__expr_matmul_cost(const lb_value *a, const lb_value *b);
double lb__expr_mpower_cost(const lb_value *a, const lb_value *b);
/* Horizontal (dim 2) or vertical (dim 1) concatenation of n parts; empty parts are skipped.
 * offsets[i] locates part i in the text for the error. */
lb_status lb__expr_concat(const lb_allocator *alloc, int dim, const lb_value *parts,
                          const int *offsets, int n, lb_value *out, lb_expr_error *err);
/* Allocate a user-sized matrix, with a clear error when it is too large. */
lb_status lb__expr_value_new(lb_value *v, const lb_allocator *alloc, int rows, int cols, int offset,
                             lb_expr_error *err);

/* ---- evaluation (expr_eval.c, expr_call.c) --------------------------------------------- */

typedef struct lb_expr_ctx {
    const lb_expr *e;
    lb_expr_lookup lookup;
    void *user;
    lb_expr_error *err;
    lb_expr_budget *budget; /* NULL: no limits */
    double *work;           /* operations of this evaluation so far */
    /* What 'end' means here: the size of the dimension the innermost enclosing index indexes
     * (set on a copy of the context for each index argument), or -1 outside any index. */
    double end;
} lb_expr_ctx;

/* Count ops operations of the node at offset against the budget (before doing them, where they
 * can be known): LB_OK, or LB_ERR_MODEL with the limit named in c->err. */
lb_status lb__expr_charge(const lb_expr_ctx *c, double ops, int offset);
/* Whether ops more operations would stay within the budget, without counting them: checked
 * before making a value whose size is its work (a range, repmat, kron, an index), whose
 * elements are then counted as every value's are. */
lb_status lb__expr_afford(const lb_expr_ctx *c, double ops, int offset);
/* Allocate out (rows x cols, zeroed), sizes given as size_t so that a product that overflows is
 * refused rather than wrapped: first the budget (lb__expr_afford of its elements, so 1:1e12 is
 * refused naming expr_flops before anything is allocated), then the element limit. */
lb_status lb__expr_value_make(const lb_expr_ctx *c, size_t rows, size_t cols, int offset,
                              lb_value *out);

/* Indexing x(args) of a resolved value (expr_index.c): scalars, vectors of indices, ':' and
 * 'end', 1-based, column-major for one index. */
lb_status lb__expr_eval_index(const lb_expr_ctx *c, int node, const lb_value *x, lb_value *out);
/* The range a:b or a:s:b (expr_build.c), MATLAB's element count and values. */
lb_status lb__expr_eval_range(const lb_expr_ctx *c, int node, lb_value *out);
/* The builtins of expr_build.c (diag linspace repmat kron), expr_reduce.c (min max with one or
 * three arguments, sum prod cumsum any all) and expr_interp.c (interp1) on evaluated args. */
lb_status lb__expr_build(const lb_expr_ctx *c, int node, const lb_value *args, lb_value *out);
lb_status lb__expr_reduce(const lb_expr_ctx *c, int node, const lb_value *args, lb_value *out);
lb_status lb__expr_interp1(const lb_expr_ctx *c, int node, const lb_value *args, lb_value *out);

/* Evaluate the subtree at node into out (initialized by the callee, empty on failure). */
lb_status lb__expr_eval_node(const lb_expr_ctx *c, int node, lb_value *out);
/* A CALL node: builtin function or indexing of a variable. */
lb_status lb__expr_eval_call(const lb_expr_ctx *c, int node, lb_value *out);
/* Resolve a name: lookup first, then builtin constants. Returns 1 when found (the value is
 * borrowed, or *tmp is filled for a constant and *found points at it). */
int lb__expr_resolve(const lb_expr_ctx *c, const char *name, const lb_value **found, lb_value *tmp,
                     double *tmp_storage);

#endif /* LIMBER_EXPR_AST_H */
