/*
 * Recursive-descent parser of the expression language, with MATLAB precedence (lowest first):
 *   ||   &&   |   &   < <= > >= == ~= !=   :   + -   * / .* ./   unary + - ! ~   ^ .^ '
 * The range a:b or a:s:b is one node with two or three operands (MATLAB's colon is not a
 * binary operator: a:s:b is not (a:s):b). Inside the arguments of a call, which may be an index,
 * a lone ':' is LB_EXPR_COLON and the keyword 'end' is LB_EXPR_END; the evaluator gives them a
 * meaning when the call turns out to index a value.
 * Power and transpose bind tighter than a prefix minus (-2^2 == -4) but the exponent may carry
 * its own prefix (2^-1 == 0.5); all binary operators, ^ included, are left-associative.
 *
 * Recursion is bounded twice: the nesting depth (parentheses, brackets, arguments, prefix
 * operators) by LB_EXPR_MAX_DEPTH, so 100000 '(' fail early, and the tree height by
 * LB_EXPR_MAX_HEIGHT, so the evaluator and the compiler can recurse over any tree we accept.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/expr/expr_ast.h"

typedef struct parser {
    const char *text;
    const lb_expr_tok *toks;
    int pos;
    lb_expr *e;
    lb_expr_error *err;
    int depth;
    int in_matrix; /* directly inside brackets, where whitespace separates elements */
    int in_args;   /* inside the arguments of a call, where 'end' and a lone ':' may appear */
    lb_status rc;
} parser;

#define N_LEVELS 8    /* binary precedence levels, see level_op */
#define RANGE_LEVEL 5 /* the colon, between comparisons and + - */
#define ADD_LEVEL 6

static int parse_level(parser *p, int level);
static int parse_unary(parser *p);

static int fail(parser *p, int offset, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static int fail(parser *p, int offset, const char *fmt, ...)
{
    va_list ap;
    if (p->rc != LB_OK) {
        return -1; /* keep the first error */
    }
    p->rc = LB_ERR_PARSE;
    if (p->err) {
        p->err->offset = offset;
        va_start(ap, fmt);
        vsnprintf(p->err->message, sizeof p->err->message, fmt, ap);
        va_end(ap);
    }
    return -1;
}

static int fail_nomem(parser *p)
{
    fail(p, p->toks[p->pos].start, "out of memory");
    p->rc = LB_ERR_NOMEM;
    return -1;
}

static const lb_expr_tok *peek(const parser *p)
{
    return &p->toks[p->pos];
}

static const lb_expr_tok *peek2(const parser *p)
{
    return p->toks[p->pos].kind == LB_TOK_END ? &p->toks[p->pos] : &p->toks[p->pos + 1];
}

static void advance(parser *p)
{
    if (p->toks[p->pos].kind != LB_TOK_END) {
        p->pos++;
    }
}

static int fail_unexpected(parser *p)
{
    const lb_expr_tok *t = peek(p);
    if (t->kind == LB_TOK_END) {
        return fail(p, t->start, "unexpected end of expression");
    }
    return fail(p, t->start, "unexpected '%.*s'", t->len > 32 ? 32 : t->len, p->text + t->start);
}

static int enter(parser *p)
{
    if (++p->depth > LB_EXPR_MAX_DEPTH) {
        return fail(p, peek(p)->start, "expression nested too deeply (more than %d levels)",
                    LB_EXPR_MAX_DEPTH);
    }
    return 0;
}

static int new_node(parser *p, int kind, int offset)
{
    lb_expr *e = p->e;
    lb_expr_node *n;
    if (e->n_nodes == e->cap_nodes) {
        int cap = e->cap_nodes ? 2 * e->cap_nodes : 32;
        lb_expr_node *nodes = lb__expr_realloc(e->alloc, e->nodes, (size_t)cap * sizeof *nodes);
        if (!nodes) {
            return fail_nomem(p);
        }
        e->nodes = nodes;
        e->cap_nodes = cap;
    }
    n = &e->nodes[e->n_nodes];
    memset(n, 0, sizeof *n);
    n->kind = kind;
    n->fn = -1;
    n->offset = offset;
    n->child = -1;
    n->next = -1;
    n->height = 1;
    return e->n_nodes++;
}

/* Append child to parent; *tail is the parent's last child so far (-1 at first). */
static int link_child(parser *p, int parent, int *tail, int child)
{
    lb_expr_node *nodes = p->e->nodes;
    if (*tail < 0) {
        nodes[parent].child = child;
    } else {
        nodes[*tail].next = child;
    }
    *tail = child;
    nodes[parent].n_child++;
    if (nodes[child].height + 1 > nodes[parent].height) {
        nodes[parent].height = nodes[child].height + 1;
    }
    if (nodes[parent].height > LB_EXPR_MAX_HEIGHT) {
        return fail(p, nodes[parent].offset,
                    "expression too complex (more than %d levels of operations)",
                    LB_EXPR_MAX_HEIGHT);
    }
    return 0;
}

static int make_op(parser *p, int kind, int op, int offset, int a, int b)
{
    int tail = -1;
    int n = new_node(p, kind, offset);
    if (n < 0) {
        return -1;
    }
    p->e->nodes[n].op = op;
    if (link_child(p, n, &tail, a) < 0) {
        return -1;
    }
    if (b >= 0 && link_child(p, n, &tail, b) < 0) {
        return -1;
    }
    return n;
}

static int add_string(parser *p, const char *s, int len)
{
    lb_expr *e = p->e;
    size_t off = e->n_strs;
    if (e->n_strs + (size_t)len + 1 > e->cap_strs) {
        size_t cap = e->cap_strs ? 2 * e->cap_strs : 256;
        char *strs;
        while (cap < e->n_strs + (size_t)len + 1) {
            cap *= 2;
        }
        strs = lb__expr_realloc(e->alloc, e->strs, cap);
        if (!strs) {
            return fail_nomem(p);
        }
        e->strs = strs;
        e->cap_strs = cap;
    }
    memcpy(e->strs + off, s, (size_t)len);
    e->strs[off + (size_t)len] = '\0';
    e->n_strs += (size_t)len + 1;
    return (int)off;
}

/* The binary operator of token kind at a precedence level (0 lowest), or -1. */
static int level_op(int level, int kind)
{
    static const int table[][3] = {
        /* level, token, op */
        {0, LB_TOK_BARBAR, LB_OP_OR},     {1, LB_TOK_AMPAMP, LB_OP_AND},
        {2, LB_TOK_BAR, LB_OP_EOR},       {3, LB_TOK_AMP, LB_OP_EAND},
        {4, LB_TOK_LT, LB_OP_LT},         {4, LB_TOK_LE, LB_OP_LE},
        {4, LB_TOK_GT, LB_OP_GT},         {4, LB_TOK_GE, LB_OP_GE},
        {4, LB_TOK_EQ, LB_OP_EQ},         {4, LB_TOK_NE, LB_OP_NE},
        {6, LB_TOK_PLUS, LB_OP_ADD},      {6, LB_TOK_MINUS, LB_OP_SUB},
        {7, LB_TOK_STAR, LB_OP_MUL},      {7, LB_TOK_SLASH, LB_OP_DIV},
        {7, LB_TOK_DOT_STAR, LB_OP_EMUL}, {7, LB_TOK_DOT_SLASH, LB_OP_EDIV},
    };
    size_t i;
    for (i = 0; i < sizeof table / sizeof table[0]; i++) {
        if (table[i][0] == level && table[i][1] == kind) {
            return table[i][2];
        }
    }
    return -1;
}

/* Inside brackets, "a -b" is two elements: a + or - preceded by whitespace and directly followed
 * by its operand starts a new element instead of continuing this one (MATLAB's rule). */
static int starts_new_element(const parser *p)
{
    const lb_expr_tok *t = peek(p);
    return p->in_matrix && t->space_before && !peek2(p)->space_before &&
           (t->kind == LB_TOK_PLUS || t->kind == LB_TOK_MINUS);
}

static int parse_expr(parser *p)
{
    return parse_level(p, 0);
}

/* a, a:b or a:s:b, the operands at the level of + -. */
static int parse_range(parser *p)
{
    int first = parse_level(p, ADD_LEVEL), second, third, n, tail = -1;
    int offset;
    if (first < 0 || peek(p)->kind != LB_TOK_COLON) {
        return first;
    }
    offset = peek(p)->start;
    advance(p);
    second = parse_level(p, ADD_LEVEL);
    if (second < 0) {
        return -1;
    }
    third = -1;
    if (peek(p)->kind == LB_TOK_COLON) {
        advance(p);
        third = parse_level(p, ADD_LEVEL);
        if (third < 0) {
            return -1;
        }
    }
    n = new_node(p, LB_EXPR_RANGE, offset);
    if (n < 0 || link_child(p, n, &tail, first) < 0 || link_child(p, n, &tail, second) < 0 ||
        (third >= 0 && link_child(p, n, &tail, third) < 0)) {
        return -1;
    }
    return n;
}

static int parse_level(parser *p, int level)
{
    int lhs;
    if (level == N_LEVELS) {
        return parse_unary(p);
    }
    if (level == RANGE_LEVEL) {
        return parse_range(p);
    }
    lhs = parse_level(p, level + 1);
    while (lhs >= 0) {
        int op = level_op(level, peek(p)->kind);
        int offset = peek(p)->start;
        int rhs;
        if (op < 0 || (level == ADD_LEVEL && starts_new_element(p))) {
            break;
        }
        advance(p);
        rhs = parse_level(p, level + 1);
        if (rhs < 0) {
            return -1;
        }
        lhs = make_op(p, LB_EXPR_BINARY, op, offset, lhs, rhs);
    }
    return lhs;
}

static int prefix_op(int kind)
{
    switch (kind) {
    case LB_TOK_MINUS:
        return LB_OP_NEG;
    case LB_TOK_PLUS:
        return LB_OP_PLUS;
    case LB_TOK_NOT:
        return LB_OP_NOT;
    default:
        return -1;
    }
}

static int parse_call(parser *p, int name_tok);
static int parse_matrix(parser *p);

static int parse_primary(parser *p)
{
    const lb_expr_tok *t = peek(p);
    int n, saved, inner;
    switch (t->kind) {
    case LB_TOK_NUM:
        n = new_node(p, LB_EXPR_NUM, t->start);
        if (n >= 0) {
            p->e->nodes[n].num = t->num;
        }
        advance(p);
        return n;
    case LB_TOK_NAME:
        if (t->len == 3 && strncmp(p->text + t->start, "end", 3) == 0) {
            if (!p->in_args) {
                return fail(p, t->start, "'end' is only meaningful inside an index, as in v(end)");
            }
            n = new_node(p, LB_EXPR_END, t->start);
            advance(p);
            return n;
        }
        /* In brackets "a (1)" is two elements, outside "f (x)" is a call. */
        if (peek2(p)->kind == LB_TOK_LPAREN && !(p->in_matrix && peek2(p)->space_before)) {
            return parse_call(p, p->pos);
        }
        n = new_node(p, LB_EXPR_NAME, t->start);
        if (n >= 0) {
            int s = add_string(p, p->text + t->start, t->len);
            if (s < 0) {
                return -1;
            }
            p->e->nodes[n].name = s;
        }
        advance(p);
        return n;
    case LB_TOK_LPAREN:
        if (enter(p) < 0) {
            return -1;
        }
        advance(p);
        saved = p->in_matrix;
        p->in_matrix = 0;
        inner = parse_expr(p);
        p->in_matrix = saved;
        if (inner >= 0 && peek(p)->kind != LB_TOK_RPAREN) {
            return fail(p, peek(p)->start, "expected ')'");
        }
        advance(p);
        p->depth--;
        return inner;
    case LB_TOK_LBRACKET:
        return parse_matrix(p);
    default:
        return fail_unexpected(p);
    }
}

static int parse_call(parser *p, int name_tok)
{
    const lb_expr_tok *t = &p->toks[name_tok];
    int saved = p->in_matrix, tail = -1, s;
    int n = new_node(p, LB_EXPR_CALL, t->start);
    if (n < 0 || enter(p) < 0) {
        return -1;
    }
    s = add_string(p, p->text + t->start, t->len);
    if (s < 0) {
        return -1;
    }
    p->e->nodes[n].name = s;
    p->e->nodes[n].fn = lb__expr_fn_find(p->e->strs + s);
    advance(p); /* name */
    advance(p); /* ( */
    p->in_matrix = 0;
    p->in_args++;
    if (peek(p)->kind != LB_TOK_RPAREN) {
        for (;;) {
            int arg;
            if (peek(p)->kind == LB_TOK_COLON &&
                (peek2(p)->kind == LB_TOK_COMMA || peek2(p)->kind == LB_TOK_RPAREN)) {
                arg = new_node(p, LB_EXPR_COLON, peek(p)->start);
                advance(p);
            } else {
                arg = parse_expr(p);
            }
            if (arg < 0 || link_child(p, n, &tail, arg) < 0) {
                return -1;
            }
            if (peek(p)->kind != LB_TOK_COMMA) {
                break;
            }
            advance(p);
        }
    }
    p->in_matrix = saved;
    p->in_args--;
    if (peek(p)->kind != LB_TOK_RPAREN) {
        return fail(p, peek(p)->start, "expected ')'");
    }
    advance(p);
    p->depth--;
    return n;
}

/* Close the row being built: keep it when it has elements (MATLAB drops empty rows). */
static int finish_row(parser *p, int matrix, int *row_tail, int *row)
{
    int r = *row;
    *row = -1;
    if (r < 0) {
        return 0;
    }
    return link_child(p, matrix, row_tail, r);
}

static int can_start_element(int kind)
{
    return kind == LB_TOK_NUM || kind == LB_TOK_NAME || kind == LB_TOK_LPAREN ||
           kind == LB_TOK_LBRACKET || kind == LB_TOK_PLUS || kind == LB_TOK_MINUS ||
           kind == LB_TOK_NOT;
}

static int parse_matrix_body(parser *p, int m)
{
    int row = -1, row_tail = -1, elem_tail = -1;
    int after_elem = 0; /* the previous token ended an element */
    for (;;) {
        const lb_expr_tok *t = peek(p);
        int elem;
        if (t->kind == LB_TOK_RBRACKET) {
            return finish_row(p, m, &row_tail, &row);
        }
        if (t->kind == LB_TOK_SEMI || (after_elem && t->newline_before)) {
            if (finish_row(p, m, &row_tail, &row) < 0) {
                return -1;
            }
            after_elem = 0;
            if (t->kind == LB_TOK_SEMI) {
                advance(p);
            }
            continue;
        }
        if (t->kind == LB_TOK_COMMA && after_elem) {
            after_elem = 0;
            advance(p);
            continue;
        }
        if (t->kind == LB_TOK_END || (after_elem && !t->space_before) ||
            !can_start_element(t->kind)) {
            return after_elem || t->kind == LB_TOK_END ? fail(p, t->start, "expected ']'")
                                                       : fail_unexpected(p);
        }
        if (row < 0) {
            row = new_node(p, LB_EXPR_ROW, t->start);
            elem_tail = -1;
            if (row < 0) {
                return -1;
            }
        }
        elem = parse_expr(p);
        if (elem < 0 || link_child(p, row, &elem_tail, elem) < 0) {
            return -1;
        }
        after_elem = 1;
    }
}

static int parse_matrix(parser *p)
{
    int saved = p->in_matrix;
    int m = new_node(p, LB_EXPR_MATRIX, peek(p)->start);
    if (m < 0 || enter(p) < 0) {
        return -1;
    }
    advance(p); /* [ */
    p->in_matrix = 1;
    if (parse_matrix_body(p, m) < 0) {
        return -1;
    }
    p->in_matrix = saved;
    advance(p); /* ] */
    p->depth--;
    return m;
}

/* Power level: primary, then any number of ' and ^ / .^ operand, left to right. */
static int parse_power_operand(parser *p)
{
    int op = prefix_op(peek(p)->kind);
    int offset = peek(p)->start, x;
    if (op < 0) {
        return parse_primary(p);
    }
    if (enter(p) < 0) {
        return -1;
    }
    advance(p);
    x = parse_power_operand(p);
    p->depth--;
    return x < 0 ? -1 : make_op(p, LB_EXPR_UNARY, op, offset, x, -1);
}

static int parse_power(parser *p)
{
    int base = parse_primary(p);
    while (base >= 0) {
        const lb_expr_tok *t = peek(p);
        int offset = t->start, rhs, op;
        if (t->kind == LB_TOK_QUOTE) {
            advance(p);
            base = make_op(p, LB_EXPR_TRANSPOSE, 0, offset, base, -1);
            continue;
        }
        if (t->kind != LB_TOK_CARET && t->kind != LB_TOK_DOT_CARET) {
            break;
        }
        op = t->kind == LB_TOK_CARET ? LB_OP_POW : LB_OP_EPOW;
        advance(p);
        rhs = parse_power_operand(p);
        if (rhs < 0) {
            return -1;
        }
        base = make_op(p, LB_EXPR_BINARY, op, offset, base, rhs);
    }
    return base;
}

static int parse_unary(parser *p)
{
    int op = prefix_op(peek(p)->kind);
    int offset = peek(p)->start, x;
    if (op < 0) {
        return parse_power(p);
    }
    if (enter(p) < 0) {
        return -1;
    }
    advance(p);
    x = parse_unary(p);
    p->depth--;
    return x < 0 ? -1 : make_op(p, LB_EXPR_UNARY, op, offset, x, -1);
}

void lb__expr_free(lb_expr *e)
{
    if (!e) {
        return;
    }
    lb__expr_mfree(e->alloc, e->nodes);
    lb__expr_mfree(e->alloc, e->strs);
    lb__expr_mfree(e->alloc, e->free_names);
    lb__expr_mfree(e->alloc, e);
}

lb_status lb__expr_parse(const lb_allocator *alloc, const char *text, lb_expr **out,
                         lb_expr_error *err)
{
    parser p;
    lb_expr_tok *toks = NULL;
    int n_toks = 0;
    lb_status rc;
    *out = NULL;
    if (err) {
        err->offset = 0;
        err->message[0] = '\0';
    }
    if (!text) {
        lb__expr_set_error(err, 0, "no expression");
        return LB_ERR_USAGE;
    }
    rc = lb__expr_lex(alloc, text, &toks, &n_toks, err);
    if (rc != LB_OK) {
        return rc;
    }
    memset(&p, 0, sizeof p);
    p.text = text;
    p.toks = toks;
    p.err = err;
    p.rc = LB_OK;
    p.e = lb__expr_malloc(alloc, sizeof *p.e);
    if (!p.e) {
        lb__expr_mfree(alloc, toks);
        lb__expr_set_error(err, 0, "out of memory");
        return LB_ERR_NOMEM;
    }
    memset(p.e, 0, sizeof *p.e);
    p.e->alloc = alloc;
    p.e->root = parse_expr(&p);
    if (p.rc == LB_OK && peek(&p)->kind != LB_TOK_END) {
        fail_unexpected(&p);
    }
    lb__expr_mfree(alloc, toks);
    if (p.rc == LB_OK && lb__expr_collect_names(p.e) != LB_OK) {
        lb__expr_set_error(err, 0, "out of memory");
        p.rc = LB_ERR_NOMEM;
    }
    if (p.rc != LB_OK) {
        lb__expr_free(p.e);
        return p.rc;
    }
    *out = p.e;
    return LB_OK;
}
