/*
 * JSON positions: a strict syntax pass over the same text cJSON parses, recording the JSON
 * pointer and line:col of every value.
 *
 * cJSON keeps no positions and reports a syntax error only as a pointer into the text, so
 * this pass is what gives JSON errors their line:col. It also rejects duplicate keys, which
 * cJSON silently keeps. The table is sorted by pointer once the pass is done so that the
 * reader can look each element up as it walks the cJSON tree.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/io/io.h"

#define MAX_NESTING 512

/* ---- JSON pointers --------------------------------------------------------------------- */

static int jptr_reserve(lb_jptr *p, size_t extra)
{
    size_t need = p->len + extra + 1;
    char *s;
    if (need <= p->cap) {
        return 1;
    }
    if (need < 2 * p->cap) {
        need = 2 * p->cap;
    }
    s = lb__io_realloc(p->ctx, p->s, need);
    if (s == NULL) {
        return 0;
    }
    p->s = s;
    p->cap = need;
    return 1;
}

int lb__jptr_push_key(lb_jptr *p, const char *key)
{
    const char *k;
    size_t n = 1;
    for (k = key; *k != '\0'; k++) {
        n += (*k == '~' || *k == '/') ? 2 : 1;
    }
    if (!jptr_reserve(p, n)) {
        return 0;
    }
    p->s[p->len++] = '/';
    for (k = key; *k != '\0'; k++) {
        if (*k == '~' || *k == '/') {
            p->s[p->len++] = '~';
            p->s[p->len++] = *k == '~' ? '0' : '1';
        } else {
            p->s[p->len++] = *k;
        }
    }
    p->s[p->len] = '\0';
    return 1;
}

int lb__jptr_push_index(lb_jptr *p, int index)
{
    char buf[24];
    int n = snprintf(buf, sizeof buf, "/%d", index);
    if (n < 0 || !jptr_reserve(p, (size_t)n)) {
        return 0;
    }
    memcpy(p->s + p->len, buf, (size_t)n + 1);
    p->len += (size_t)n;
    return 1;
}

void lb__jptr_pop(lb_jptr *p, size_t len)
{
    if (p->s != NULL && len <= p->len) {
        p->len = len;
        p->s[len] = '\0';
    }
}

int lb__jptr_init(lb_jptr *p, lb_context *ctx)
{
    memset(p, 0, sizeof *p);
    p->ctx = ctx;
    if (!jptr_reserve(p, 0)) {
        return 0;
    }
    p->s[0] = '\0';
    return 1;
}

void lb__jptr_free(lb_jptr *p)
{
    lb__io_free(p->ctx, p->s);
    memset(p, 0, sizeof *p);
}

void lb__text_linecol(const char *text, size_t off, int *line, int *col)
{
    size_t i, start = 0;
    int l = 1;
    for (i = 0; i < off; i++) {
        if (text[i] == '\n') {
            l++;
            start = i + 1;
        }
    }
    *line = l;
    *col = (int)(off - start) + 1;
}

/* ---- the scanner ----------------------------------------------------------------------- */

typedef struct scan {
    const char *s;
    size_t len, pos;
    int line;
    size_t line_start;
    const char *file;
    lb_jtable *t;
    lb_jptr ptr;
    lb_diag *diag;
    int depth;
} scan;

static lb_status fail_at(scan *S, lb_status st, size_t off, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static lb_status fail_at(scan *S, lb_status st, size_t off, const char *fmt, ...)
{
    char msg[512];
    lb_loc loc;
    va_list ap;

    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    loc.file = S->file;
    lb__text_linecol(S->s, off, &loc.line, &loc.col);
    loc.pointer = S->ptr.s != NULL ? S->ptr.s : "";
    lb__diag_at(S->diag, st, &loc, NULL, "%s", msg);
    return st;
}

static lb_status fail_nomem(scan *S)
{
    return fail_at(S, LB_ERR_NOMEM, S->pos, "out of memory");
}

static void skip_ws(scan *S)
{
    while (S->pos < S->len) {
        char c = S->s[S->pos];
        if (c == '\n') {
            S->line++;
            S->line_start = S->pos + 1;
        } else if (c != ' ' && c != '\t' && c != '\r') {
            return;
        }
        S->pos++;
    }
}

static int col_of(const scan *S, size_t off)
{
    return (int)(off - S->line_start) + 1;
}

static lb_status unexpected(scan *S, const char *expected)
{
    unsigned char c;
    if (S->pos >= S->len) {
        return fail_at(S, LB_ERR_PARSE, S->pos, "unexpected end of input, expected %s", expected);
    }
    c = (unsigned char)S->s[S->pos];
    if (c >= 0x20 && c < 0x7f) {
        return fail_at(S, LB_ERR_PARSE, S->pos, "unexpected '%c', expected %s", c, expected);
    }
    return fail_at(S, LB_ERR_PARSE, S->pos, "unexpected byte 0x%02x, expected %s", c, expected);
}

static int hex4(const char *p, unsigned *v)
{
    int i;
    *v = 0;
    for (i = 0; i < 4; i++) {
        char c = p[i];
        unsigned d;
        if (c >= '0' && c <= '9') {
            d = (unsigned)(c - '0');
        } else if (c >= 'a' && c <= 'f') {
            d = (unsigned)(c - 'a' + 10);
        } else if (c >= 'A' && c <= 'F') {
            d = (unsigned)(c - 'A' + 10);
        } else {
            return 0;
        }
        *v = *v * 16 + d;
    }
    return 1;
}

static size_t put_utf8(char *out, unsigned cp)
{
    if (cp < 0x80) {
        out[0] = (char)cp;
        return 1;
    }
    if (cp < 0x800) {
        out[0] = (char)(0xc0 | (cp >> 6));
        out[1] = (char)(0x80 | (cp & 0x3f));
        return 2;
    }
    if (cp < 0x10000) {
        out[0] = (char)(0xe0 | (cp >> 12));
        out[1] = (char)(0x80 | ((cp >> 6) & 0x3f));
        out[2] = (char)(0x80 | (cp & 0x3f));
        return 3;
    }
    out[0] = (char)(0xf0 | (cp >> 18));
    out[1] = (char)(0x80 | ((cp >> 12) & 0x3f));
    out[2] = (char)(0x80 | ((cp >> 6) & 0x3f));
    out[3] = (char)(0x80 | (cp & 0x3f));
    return 4;
}

/* A \u escape at S->pos (just past the 'u'), surrogate pairs combined as cJSON does. */
static lb_status scan_unicode(scan *S, size_t esc, unsigned *cp)
{
    unsigned lo;
    if (S->pos + 4 > S->len || !hex4(S->s + S->pos, cp)) {
        return fail_at(S, LB_ERR_PARSE, esc, "invalid \\u escape");
    }
    S->pos += 4;
    if (*cp >= 0xdc00 && *cp <= 0xdfff) {
        return fail_at(S, LB_ERR_PARSE, esc, "invalid \\u escape (lone low surrogate)");
    }
    if (*cp < 0xd800 || *cp > 0xdbff) {
        return LB_OK;
    }
    if (S->pos + 6 > S->len || S->s[S->pos] != '\\' || S->s[S->pos + 1] != 'u' ||
        !hex4(S->s + S->pos + 2, &lo) || lo < 0xdc00 || lo > 0xdfff) {
        return fail_at(S, LB_ERR_PARSE, esc, "invalid \\u escape (unpaired high surrogate)");
    }
    S->pos += 6;
    *cp = 0x10000 + (((*cp & 0x3ff) << 10) | (lo & 0x3ff));
    return LB_OK;
}

/* A string at S->pos (on the opening quote). With out, the decoded text is returned. */
static lb_status scan_string(scan *S, char **out)
{
    size_t start = S->pos, n = 0;
    char *buf = NULL;
    lb_status rc;

    S->pos++;
    if (out != NULL) {
        /* Decoding never makes a string longer than its source, so the source up to the
         * closing quote bounds the buffer (not the rest of the file: that made reading a
         * large file quadratic). */
        size_t end = S->pos;
        while (end < S->len && S->s[end] != '"') {
            end += S->s[end] == '\\' ? 2 : 1;
        }
        buf = lb__io_realloc(S->t->ctx, NULL, (end < S->len ? end : S->len) - S->pos + 1);
        if (buf == NULL) {
            return fail_nomem(S);
        }
    }
    for (;;) {
        unsigned char c;
        size_t esc;
        unsigned cp = 0;
        if (S->pos >= S->len) {
            lb__io_free(S->t->ctx, buf);
            return fail_at(S, LB_ERR_PARSE, start, "unterminated string");
        }
        c = (unsigned char)S->s[S->pos];
        if (c == '"') {
            S->pos++;
            break;
        }
        if (c < 0x20) {
            lb__io_free(S->t->ctx, buf);
            return fail_at(S, LB_ERR_PARSE, S->pos, "control character in a string");
        }
        if (c != '\\') {
            if (buf != NULL) {
                buf[n++] = (char)c;
            }
            S->pos++;
            continue;
        }
        esc = S->pos;
        S->pos++;
        c = S->pos < S->len ? (unsigned char)S->s[S->pos] : 0;
        S->pos++;
        switch (c) {
        case '"':
        case '\\':
        case '/':
            cp = c;
            break;
        case 'b':
            cp = '\b';
            break;
        case 'f':
            cp = '\f';
            break;
        case 'n':
            cp = '\n';
            break;
        case 'r':
            cp = '\r';
            break;
        case 't':
            cp = '\t';
            break;
        case 'u':
            rc = scan_unicode(S, esc, &cp);
            if (rc != LB_OK) {
                lb__io_free(S->t->ctx, buf);
                return rc;
            }
            break;
        default:
            lb__io_free(S->t->ctx, buf);
            return fail_at(S, LB_ERR_PARSE, esc, "invalid escape in a string");
        }
        if (buf != NULL) {
            n += put_utf8(buf + n, cp);
        }
    }
    if (out != NULL) {
        buf[n] = '\0';
        *out = buf;
    }
    return LB_OK;
}

static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

/* -?(0|[1-9][0-9]*)(.[0-9]+)?([eE][+-]?[0-9]+)? */
static lb_status scan_number(scan *S)
{
    size_t start = S->pos;
    const char *s = S->s;
    size_t p = S->pos, n = S->len;

    if (p < n && s[p] == '-') {
        p++;
    }
    if (p < n && s[p] == '0') {
        p++;
        if (p < n && is_digit(s[p])) {
            return fail_at(S, LB_ERR_PARSE, start, "invalid number (leading zero)");
        }
    } else if (p < n && is_digit(s[p])) {
        while (p < n && is_digit(s[p])) {
            p++;
        }
    } else {
        return fail_at(S, LB_ERR_PARSE, start, "invalid number");
    }
    if (p < n && s[p] == '.') {
        p++;
        if (p >= n || !is_digit(s[p])) {
            return fail_at(S, LB_ERR_PARSE, start, "invalid number");
        }
        while (p < n && is_digit(s[p])) {
            p++;
        }
    }
    if (p < n && (s[p] == 'e' || s[p] == 'E')) {
        p++;
        if (p < n && (s[p] == '+' || s[p] == '-')) {
            p++;
        }
        if (p >= n || !is_digit(s[p])) {
            return fail_at(S, LB_ERR_PARSE, start, "invalid number");
        }
        while (p < n && is_digit(s[p])) {
            p++;
        }
    }
    S->pos = p;
    return LB_OK;
}

static lb_status scan_literal(scan *S, const char *word)
{
    size_t n = strlen(word);
    if (S->len - S->pos < n || memcmp(S->s + S->pos, word, n) != 0) {
        return unexpected(S, "a value");
    }
    S->pos += n;
    return LB_OK;
}

static lb_status record(scan *S, int kline, int kcol)
{
    lb_jpos *e = lb__array_push(S->t->ctx, &S->t->v, &S->t->n, sizeof *S->t->v);
    if (e == NULL) {
        return fail_nomem(S);
    }
    e->ptr = lb__strdup(S->t->ctx, S->ptr.s != NULL ? S->ptr.s : "");
    if (e->ptr == NULL) {
        S->t->n--;
        return fail_nomem(S);
    }
    e->vline = S->line;
    e->vcol = col_of(S, S->pos);
    e->line = kline > 0 ? kline : e->vline;
    e->col = kline > 0 ? kcol : e->vcol;
    return LB_OK;
}

static lb_status scan_value(scan *S, int kline, int kcol);

static void free_keys(lb_context *ctx, char **keys, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        lb__io_free(ctx, keys[i]);
    }
    lb__io_free(ctx, keys);
}

/* One "key": value member; the key is kept in keys (and index) to find duplicates. */
static lb_status scan_member(scan *S, char ***keys, int *n_keys, lb_names *index)
{
    size_t saved = S->ptr.len, kstart = S->pos;
    int kline = S->line, kcol = col_of(S, S->pos), i;
    char *key = NULL, **slot;
    lb_status rc;

    if (S->pos >= S->len || S->s[S->pos] != '"') {
        return unexpected(S, "a string key");
    }
    rc = scan_string(S, &key);
    if (rc != LB_OK) {
        return rc;
    }
    if (!lb__jptr_push_key(&S->ptr, key)) {
        lb__io_free(S->t->ctx, key);
        return fail_nomem(S);
    }
    i = lb__names_add(index, key, strlen(key), *n_keys);
    if (i >= 0) {
        rc = fail_at(S, LB_ERR_PARSE, kstart, "duplicate key '%s'", key);
        lb__io_free(S->t->ctx, key);
        return rc;
    }
    slot = i == -1 ? lb__array_push(S->t->ctx, keys, n_keys, sizeof *slot) : NULL;
    if (slot == NULL) {
        lb__names_free(index); /* it may hold key */
        lb__io_free(S->t->ctx, key);
        return fail_nomem(S);
    }
    *slot = key;
    skip_ws(S);
    if (S->pos >= S->len || S->s[S->pos] != ':') {
        return unexpected(S, "':' after the key");
    }
    S->pos++;
    skip_ws(S);
    rc = scan_value(S, kline, kcol);
    lb__jptr_pop(&S->ptr, saved);
    return rc;
}

static lb_status scan_object(scan *S)
{
    char **keys = NULL;
    int n_keys = 0;
    lb_names index;
    lb_status rc = LB_OK;

    lb__names_init(&index, S->t->ctx);
    S->pos++;
    skip_ws(S);
    if (S->pos < S->len && S->s[S->pos] == '}') {
        S->pos++;
        return LB_OK;
    }
    for (;;) {
        rc = scan_member(S, &keys, &n_keys, &index);
        if (rc != LB_OK) {
            break;
        }
        skip_ws(S);
        if (S->pos < S->len && S->s[S->pos] == ',') {
            S->pos++;
            skip_ws(S);
            continue;
        }
        if (S->pos < S->len && S->s[S->pos] == '}') {
            S->pos++;
            break;
        }
        rc = unexpected(S, "',' or '}'");
        break;
    }
    lb__names_free(&index);
    free_keys(S->t->ctx, keys, n_keys);
    return rc;
}

static lb_status scan_array(scan *S)
{
    size_t saved = S->ptr.len;
    int index = 0;
    lb_status rc;

    S->pos++;
    skip_ws(S);
    if (S->pos < S->len && S->s[S->pos] == ']') {
        S->pos++;
        return LB_OK;
    }
    for (;;) {
        if (!lb__jptr_push_index(&S->ptr, index++)) {
            return fail_nomem(S);
        }
        rc = scan_value(S, 0, 0);
        lb__jptr_pop(&S->ptr, saved);
        if (rc != LB_OK) {
            return rc;
        }
        skip_ws(S);
        if (S->pos < S->len && S->s[S->pos] == ',') {
            S->pos++;
            skip_ws(S);
            continue;
        }
        if (S->pos < S->len && S->s[S->pos] == ']') {
            S->pos++;
            return LB_OK;
        }
        return unexpected(S, "',' or ']'");
    }
}

static lb_status scan_value(scan *S, int kline, int kcol)
{
    lb_status rc;
    char c;

    if (S->pos >= S->len) {
        return unexpected(S, "a value");
    }
    rc = record(S, kline, kcol);
    if (rc != LB_OK) {
        return rc;
    }
    c = S->s[S->pos];
    switch (c) {
    case '{':
    case '[':
        if (++S->depth > MAX_NESTING) {
            return fail_at(S, LB_ERR_PARSE, S->pos, "nesting deeper than %d levels", MAX_NESTING);
        }
        rc = c == '{' ? scan_object(S) : scan_array(S);
        S->depth--;
        return rc;
    case '"':
        return scan_string(S, NULL);
    case 't':
        return scan_literal(S, "true");
    case 'f':
        return scan_literal(S, "false");
    case 'n':
        return scan_literal(S, "null");
    default:
        if (c == '-' || is_digit(c)) {
            return scan_number(S);
        }
        return unexpected(S, "a value");
    }
}

static int cmp_pos(const void *a, const void *b)
{
    return strcmp(((const lb_jpos *)a)->ptr, ((const lb_jpos *)b)->ptr);
}

lb_status lb__json_scan(lb_context *ctx, const char *text, size_t len, const char *file,
                        lb_jtable *t, lb_diag *diag)
{
    scan S;
    lb_status rc;

    memset(&S, 0, sizeof S);
    S.s = text;
    S.len = len;
    S.line = 1;
    S.file = file;
    S.t = t;
    S.diag = diag;
    t->ctx = ctx;
    t->v = NULL;
    t->n = 0;
    if (!lb__jptr_init(&S.ptr, ctx)) {
        return fail_nomem(&S);
    }
    skip_ws(&S);
    rc = scan_value(&S, 0, 0);
    if (rc == LB_OK) {
        skip_ws(&S);
        if (S.pos < S.len) {
            rc =
                fail_at(&S, LB_ERR_PARSE, S.pos, "unexpected text after the end of the JSON value");
        }
    }
    lb__jptr_free(&S.ptr);
    if (rc != LB_OK) {
        lb__json_table_free(t);
        return rc;
    }
    qsort(t->v, (size_t)t->n, sizeof *t->v, cmp_pos);
    return LB_OK;
}

const lb_jpos *lb__json_find(const lb_jtable *t, const char *ptr)
{
    char *probe;
    lb_jpos key;
    const lb_jpos *hit = NULL;
    size_t n;

    if (t == NULL || t->n == 0 || ptr == NULL) {
        return NULL;
    }
    probe = lb__strdup(t->ctx, ptr);
    if (probe == NULL) {
        return &t->v[0];
    }
    /* A pointer the scanner did not record (a key cJSON decoded differently) falls back to
     * its closest recorded ancestor, and the root is always recorded. */
    for (;;) {
        key.ptr = probe;
        hit = bsearch(&key, t->v, (size_t)t->n, sizeof *t->v, cmp_pos);
        n = strlen(probe);
        if (hit != NULL || n == 0) {
            break;
        }
        while (n > 0 && probe[n - 1] != '/') {
            n--;
        }
        probe[n > 0 ? n - 1 : 0] = '\0';
    }
    lb__io_free(t->ctx, probe);
    return hit != NULL ? hit : &t->v[0];
}

void lb__json_table_free(lb_jtable *t)
{
    int i;
    for (i = 0; i < t->n; i++) {
        lb__io_free(t->ctx, t->v[i].ptr);
    }
    lb__io_free(t->ctx, t->v);
    t->v = NULL;
    t->n = 0;
}
