/*
 * A linear model as a diagram file for src= (tools/lti_block.h).
 *
 * There is no public API to add blocks to an lb_model, so the diagram is composed as JSON text,
 * read by lb_model_load_string (which checks it like any file) and written by lb_model_save in
 * the format the file name asks for. Matrices are parameter expressions "[a b; c d]" whose
 * numbers are cli_num_format's shortest round-trip texts: the loader parses them back to the
 * same doubles.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/cli.h"
#include "tools/lti_block.h"
#include "tools/numfmt.h"

typedef struct text {
    char *s;
    size_t len, cap;
    int nomem;
} text;

static void put(text *t, const char *fmt, ...)
{
    va_list ap;
    int w;
    if (t->nomem) {
        return;
    }
    for (;;) {
        size_t room = t->cap - t->len;
        va_start(ap, fmt);
        w = vsnprintf(t->s == NULL ? NULL : t->s + t->len, t->s == NULL ? 0 : room, fmt, ap);
        va_end(ap);
        if (w < 0) {
            t->nomem = 1;
            return;
        }
        if (t->s != NULL && (size_t)w < room) {
            t->len += (size_t)w;
            return;
        }
        {
            size_t cap = (t->cap + (size_t)w + 1) * 2;
            char *s = realloc(t->s, cap);
            if (s == NULL) {
                t->nomem = 1;
                return;
            }
            t->s = s;
            t->cap = cap;
        }
    }
}

/* A rows x cols row-major matrix as an expression: "[a b; c d]". */
static void put_matrix(text *t, const double *M, int rows, int cols)
{
    char num[CLI_NUM_MAX];
    put(t, "\"[");
    for (int i = 0; i < rows; i++) {
        for (int j = 0; j < cols; j++) {
            cli_num_format(num, M[(size_t)i * cols + j] == 0.0 ? 0.0 : M[(size_t)i * cols + j]);
            put(t, "%s%s", j > 0 ? " " : i > 0 ? "; " : "", num);
        }
    }
    put(t, "]\"");
}

static int nonzero(const double *v, int n)
{
    for (int i = 0; v != NULL && i < n; i++) {
        if (v[i] != 0.0) {
            return 1;
        }
    }
    return 0;
}

/* The operating point of a port: a Constant block named name. */
static void put_constant(text *t, const char *name, const double *v, int n)
{
    put(t, ",\n    \"%s\": {\"type\": \"Constant\", \"params\": {\"value\": ", name);
    put_matrix(t, v, 1, n);
    put(t, "}}");
}

static void connect(text *c, const char *from, const char *to)
{
    put(c, "%s\n    {\"from\": \"%s\", \"to\": \"%s\"}", c->len > 0 ? "," : "", from, to);
}

/* blocks into t, connections into c. */
static void compose(text *t, text *c, const lti_block *b)
{
    const char *core = b->n == 0 ? "gain" : "ss";
    char src[160], dst[160], op[64];

    put(t, "{\n  \"schema\": 1,\n  \"name\": \"%s\",\n  \"inports\": [", b->name);
    for (int i = 0; i < b->n_in; i++) {
        put(t, "%s\"%s\"", i > 0 ? ", " : "", b->in[i].name);
    }
    put(t, "],\n  \"outports\": [\"%s\"],\n  \"blocks\": {\n    ", b->out.name);
    if (b->n == 0) {
        /* u = D y: a matrix product even for a 1 x 1 or a single-row D. */
        put(t, "\"gain\": {\"type\": \"Gain\", \"params\": {\"K\": ");
        put_matrix(t, b->D, b->p, b->m);
        put(t, ", \"multiplication\": \"matrix\"}}");
    } else {
        put(t, "\"ss\": {\"type\": \"%s\", \"params\": {\"A\": ",
            b->ts > 0.0 ? "DiscreteStateSpace" : "StateSpace");
        put_matrix(t, b->A, b->n, b->n);
        put(t, ", \"B\": ");
        put_matrix(t, b->B, b->n, b->m);
        put(t, ", \"C\": ");
        put_matrix(t, b->C, b->p, b->n);
        put(t, ", \"D\": ");
        put_matrix(t, b->D, b->p, b->m);
        if (b->ts > 0.0) {
            char num[CLI_NUM_MAX];
            cli_num_format(num, b->ts);
            put(t, ", \"sample_time\": \"%s\"", num);
        }
        put(t, "}}");
    }
    if (b->n_in > 1) {
        put(t, ",\n    \"mux\": {\"type\": \"Mux\", \"params\": {\"inputs\": \"[");
        for (int i = 0; i < b->n_in; i++) {
            put(t, "%s%d", i > 0 ? " " : "", b->in[i].width);
        }
        put(t, "]\"}}");
    }
    /* Each inport, less its operating point, into the core (through the Mux). */
    for (int i = 0; i < b->n_in; i++) {
        const lti_block_port *P = &b->in[i];
        snprintf(src, sizeof src, "%s", P->name);
        if (nonzero(P->offset, P->width)) {
            snprintf(op, sizeof op, "%s_op", P->name);
            put_constant(t, op, P->offset, P->width);
            put(t, ",\n    \"%s_dev\": {\"type\": \"Sum\", \"params\": {\"signs\": \"+-\"}}",
                P->name);
            snprintf(dst, sizeof dst, "%s_dev.u1", P->name);
            connect(c, P->name, dst);
            snprintf(dst, sizeof dst, "%s_dev.u2", P->name);
            snprintf(src, sizeof src, "%s.y", op);
            connect(c, src, dst);
            snprintf(src, sizeof src, "%s_dev.y", P->name);
        }
        if (b->n_in > 1) {
            snprintf(dst, sizeof dst, "mux.u%d", i + 1);
        } else {
            snprintf(dst, sizeof dst, "%s.u", core);
        }
        connect(c, src, dst);
    }
    if (b->n_in > 1) {
        snprintf(dst, sizeof dst, "%s.u", core);
        connect(c, "mux.y", dst);
    }
    /* The core's output, plus the outport's operating point. */
    snprintf(src, sizeof src, "%s.y", core);
    if (nonzero(b->out.offset, b->out.width)) {
        snprintf(op, sizeof op, "%s_op", b->out.name);
        put_constant(t, op, b->out.offset, b->out.width);
        put(t, ",\n    \"%s_abs\": {\"type\": \"Sum\", \"params\": {\"signs\": \"++\"}}",
            b->out.name);
        snprintf(dst, sizeof dst, "%s_abs.u1", b->out.name);
        connect(c, src, dst);
        snprintf(dst, sizeof dst, "%s_abs.u2", b->out.name);
        snprintf(src, sizeof src, "%s.y", op);
        connect(c, src, dst);
        snprintf(src, sizeof src, "%s_abs.y", b->out.name);
    }
    connect(c, src, b->out.name);
    put(t, "\n  },\n  \"connections\": [");
}

static const char *extension(const char *path)
{
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    return dot != NULL && (slash == NULL || dot > slash) ? dot + 1 : "";
}

int lti_block_write(const char *path, const lti_block *b)
{
    const char *ext = extension(path);
    lb_format fmt = strcmp(ext, "xml") == 0    ? LB_FORMAT_XML
                    : strcmp(ext, "json") == 0 ? LB_FORMAT_JSON
                                               : LB_FORMAT_AUTO;
    text t = {0}, c = {0};
    lb_model *m = NULL;
    lb_diag d;
    int rc = CLI_OK;

    if (fmt == LB_FORMAT_AUTO) {
        fprintf(stderr, "limber lti: --block needs a file name ending in .xml or .json, got '%s'\n",
                path);
        return CLI_BAD_INPUT;
    }
    compose(&t, &c, b);
    put(&t, "%s\n  ]\n}\n", c.s == NULL ? "" : c.s);
    lb_diag_clear(&d);
    if (t.nomem || c.nomem) {
        fprintf(stderr, "limber lti: out of memory\n");
        rc = CLI_BAD_INPUT;
    } else if (lb_model_load_string(NULL, t.s, t.len, LB_FORMAT_JSON, path, &m, &d) != LB_OK ||
               lb_model_save(m, path, fmt, &d) != LB_OK) {
        cli_print_diag(&d);
        rc = CLI_BAD_INPUT;
    }
    lb_model_destroy(m);
    free(t.s);
    free(c.s);
    return rc;
}
