/*
 * Tokenizer of the expression language. Whitespace is not a token, but every token records
 * whether whitespace (and a newline) preceded it: inside brackets the parser needs that to tell
 * [1 -2] (two elements) from [1 - 2] (one).
 */
#include <stdlib.h>
#include <string.h>

#include "engine/expr/expr_ast.h"

typedef struct lexer {
    const lb_allocator *alloc;
    const char *text;
    int pos;
    lb_expr_tok *toks;
    int n, cap;
} lexer;

static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

static int is_name_start(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

static lb_status push(lexer *lx, lb_expr_tok tok)
{
    if (lx->n == lx->cap) {
        int cap = lx->cap ? 2 * lx->cap : 32;
        lb_expr_tok *t = lb__expr_realloc(lx->alloc, lx->toks, (size_t)cap * sizeof *t);
        if (!t) {
            return LB_ERR_NOMEM;
        }
        lx->toks = t;
        lx->cap = cap;
    }
    lx->toks[lx->n++] = tok;
    return LB_OK;
}

/* Length of the number starting at s: digits, an optional fraction and exponent. A '.' that
 * starts an elementwise operator (1.*x, 2./x, 2.^x, 2.') stays with the operator. */
static int number_length(const char *s)
{
    int i = 0;
    while (is_digit(s[i])) {
        i++;
    }
    if (s[i] == '.' &&
        !(s[i + 1] == '*' || s[i + 1] == '/' || s[i + 1] == '^' || s[i + 1] == '\'')) {
        i++;
        while (is_digit(s[i])) {
            i++;
        }
    }
    if (s[i] == 'e' || s[i] == 'E') {
        int j = i + 1;
        if (s[j] == '+' || s[j] == '-') {
            j++;
        }
        if (is_digit(s[j])) {
            while (is_digit(s[j])) {
                j++;
            }
            i = j;
        }
    }
    return i;
}

static lb_status lex_number(lexer *lx, lb_expr_tok *tok)
{
    char small[64];
    char *buf = small;
    int len = number_length(lx->text + lx->pos);
    /* strtod needs a terminated copy: the number may be followed by anything, even hex-looking
     * letters strtod would swallow. */
    if (len >= (int)sizeof small) {
        buf = lb__expr_malloc(lx->alloc, (size_t)len + 1);
        if (!buf) {
            return LB_ERR_NOMEM;
        }
    }
    memcpy(buf, lx->text + lx->pos, (size_t)len);
    buf[len] = '\0';
    tok->kind = LB_TOK_NUM;
    tok->num = strtod(buf, NULL);
    tok->len = len;
    if (buf != small) {
        lb__expr_mfree(lx->alloc, buf);
    }
    return LB_OK;
}

/* Operators, longest first. */
static const struct {
    const char *text;
    int kind;
} operators[] = {
    {".*", LB_TOK_DOT_STAR}, {"./", LB_TOK_DOT_SLASH}, {".^", LB_TOK_DOT_CARET},
    {".'", LB_TOK_QUOTE},    {"<=", LB_TOK_LE},        {">=", LB_TOK_GE},
    {"==", LB_TOK_EQ},       {"~=", LB_TOK_NE},        {"!=", LB_TOK_NE},
    {"&&", LB_TOK_AMPAMP},   {"||", LB_TOK_BARBAR},    {"+", LB_TOK_PLUS},
    {"-", LB_TOK_MINUS},     {"*", LB_TOK_STAR},       {"/", LB_TOK_SLASH},
    {"^", LB_TOK_CARET},     {"'", LB_TOK_QUOTE},      {"(", LB_TOK_LPAREN},
    {")", LB_TOK_RPAREN},    {"[", LB_TOK_LBRACKET},   {"]", LB_TOK_RBRACKET},
    {",", LB_TOK_COMMA},     {";", LB_TOK_SEMI},       {"<", LB_TOK_LT},
    {">", LB_TOK_GT},        {"&", LB_TOK_AMP},        {"|", LB_TOK_BAR},
    {"!", LB_TOK_NOT},       {"~", LB_TOK_NOT},        {":", LB_TOK_COLON},
};

static int lex_operator(const char *s, lb_expr_tok *tok)
{
    size_t i;
    for (i = 0; i < sizeof operators / sizeof operators[0]; i++) {
        size_t n = strlen(operators[i].text);
        if (strncmp(s, operators[i].text, n) == 0) {
            tok->kind = operators[i].kind;
            tok->len = (int)n;
            return 1;
        }
    }
    return 0;
}

static lb_status lex_one(lexer *lx, lb_expr_tok *tok, lb_expr_error *err)
{
    const char *s = lx->text + lx->pos;
    unsigned char c = (unsigned char)*s;
    if (is_digit(*s) || (*s == '.' && is_digit(s[1]))) {
        return lex_number(lx, tok);
    }
    if (is_name_start(*s)) {
        int i = 1;
        while (is_name_start(s[i]) || is_digit(s[i])) {
            i++;
        }
        tok->kind = LB_TOK_NAME;
        tok->len = i;
        return LB_OK;
    }
    if (lex_operator(s, tok)) {
        return LB_OK;
    }
    if (c >= 0x21 && c < 0x7f) {
        lb__expr_set_error(err, lx->pos, "unexpected character '%c'", *s);
    } else {
        lb__expr_set_error(err, lx->pos, "unexpected byte 0x%02x", c);
    }
    return LB_ERR_PARSE;
}

lb_status lb__expr_lex(const lb_allocator *alloc, const char *text, lb_expr_tok **out, int *n_out,
                       lb_expr_error *err)
{
    lexer lx = {alloc, text, 0, NULL, 0, 0};
    lb_status rc = LB_OK;
    for (;;) {
        lb_expr_tok tok;
        memset(&tok, 0, sizeof tok);
        while (is_space(text[lx.pos])) {
            tok.space_before = 1;
            if (text[lx.pos] == '\n' || text[lx.pos] == '\r') {
                tok.newline_before = 1;
            }
            lx.pos++;
        }
        tok.start = lx.pos;
        if (text[lx.pos] == '\0') {
            tok.kind = LB_TOK_END;
            rc = push(&lx, tok);
            break;
        }
        if (lx.pos > 0x7fffff00) {
            lb__expr_set_error(err, lx.pos, "expression too long");
            rc = LB_ERR_PARSE;
            break;
        }
        rc = lex_one(&lx, &tok, err);
        if (rc == LB_OK) {
            rc = push(&lx, tok);
        }
        if (rc != LB_OK) {
            break;
        }
        lx.pos += tok.len;
    }
    if (rc != LB_OK) {
        if (rc == LB_ERR_NOMEM) {
            lb__expr_set_error(err, lx.pos, "out of memory");
        }
        lb__expr_mfree(alloc, lx.toks);
        return rc;
    }
    *out = lx.toks;
    *n_out = lx.n;
    return LB_OK;
}
