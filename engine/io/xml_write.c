/*
 * XML diagram writer: the canonical spelling, two-space indent, one element per line.
 *
 * Order inside a scope: (used libraries), parameters, (simulation), ports, blocks and subsystems
 * in file order,
 * connections, (logs). A subsystem read from a src file is written as that reference plus its
 * overrides, never with the contents that were loaded from the file.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/io/io.h"

typedef struct xw {
    lb_context *ctx; /* the model's: scratch memory */
    FILE *f;
    lb_diag *diag;
    lb_status rc;
} xw;

/* An attribute value with the XML escapes. XML 1.0 cannot hold most control characters at
 * all, so a value carrying one is refused rather than written unreadable. */
static void put_attr(xw *W, const char *name, const char *value)
{
    const unsigned char *s;
    fprintf(W->f, " %s=\"", name);
    for (s = (const unsigned char *)value; *s != '\0'; s++) {
        switch (*s) {
        case '&':
            fputs("&amp;", W->f);
            break;
        case '<':
            fputs("&lt;", W->f);
            break;
        case '>':
            fputs("&gt;", W->f);
            break;
        case '"':
            fputs("&quot;", W->f);
            break;
        case '\n':
            fputs("&#10;", W->f);
            break;
        case '\r':
            fputs("&#13;", W->f);
            break;
        case '\t':
            fputs("&#9;", W->f);
            break;
        default:
            if (*s < 0x20) {
                if (W->rc == LB_OK) {
                    lb__diag_at(W->diag, LB_ERR_MODEL, NULL, NULL,
                                "the value of '%s' holds a control character XML cannot store",
                                name);
                    W->rc = LB_ERR_MODEL;
                }
            } else {
                fputc(*s, W->f);
            }
        }
    }
    fputc('"', W->f);
}

static void indent(xw *W, int depth)
{
    fprintf(W->f, "%*s", 2 * depth, "");
}

static void put_param(xw *W, int depth, const lb_mparam *p)
{
    indent(W, depth);
    fputs("<param", W->f);
    put_attr(W, "name", p->name);
    put_attr(W, "value", p->value);
    fputs("/>\n", W->f);
}

static void put_ports(xw *W, int depth, const char *tag, const lb_mport *p, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        indent(W, depth);
        fprintf(W->f, "<%s", tag);
        put_attr(W, "name", p[i].name);
        fputs("/>\n", W->f);
    }
}

static void put_connect(xw *W, int depth, const lb_mconn *c)
{
    size_t n = 0;
    char *to;
    int i;

    for (i = 0; i < c->n_to; i++) {
        n += strlen(c->to[i]) + 1;
    }
    to = lb__io_alloc(W->ctx, n + 1);
    if (to == NULL) {
        if (W->rc == LB_OK) {
            lb__diag_at(W->diag, LB_ERR_NOMEM, NULL, NULL, "out of memory");
            W->rc = LB_ERR_NOMEM;
        }
        return;
    }
    to[0] = '\0';
    for (i = 0; i < c->n_to; i++) {
        if (i > 0) {
            strcat(to, " ");
        }
        strcat(to, c->to[i]);
    }
    indent(W, depth);
    fputs("<connect", W->f);
    put_attr(W, "from", c->from);
    put_attr(W, "to", to);
    fputs("/>\n", W->f);
    lb__io_free(W->ctx, to);
}

static void put_scope(xw *W, int depth, const lb_msys *s);

static void put_block(xw *W, int depth, const lb_mblock *b)
{
    int i, is_sub = b->sys != NULL || b->src != NULL;
    int has_body = b->n_params > 0 || (b->src == NULL && b->sys != NULL &&
                                       (b->sys->n_defs + b->sys->n_inports + b->sys->n_outports +
                                        b->sys->n_blocks + b->sys->n_conns) > 0);

    indent(W, depth);
    fputs(is_sub ? "<subsystem" : "<block", W->f);
    put_attr(W, "name", b->name);
    if (is_sub) {
        if (b->src != NULL) {
            put_attr(W, "src", b->src);
        }
    } else {
        put_attr(W, "type", b->type);
    }
    if (!has_body) {
        fputs("/>\n", W->f);
        return;
    }
    fputs(">\n", W->f);
    for (i = 0; i < b->n_params; i++) {
        put_param(W, depth + 1, &b->params[i]);
    }
    if (is_sub && b->src == NULL) {
        put_scope(W, depth + 1, b->sys);
    }
    indent(W, depth);
    fputs(is_sub ? "</subsystem>\n" : "</block>\n", W->f);
}

static void put_defs(xw *W, int depth, const lb_msys *s)
{
    int i;
    if (s->n_defs == 0) {
        return;
    }
    indent(W, depth);
    fputs("<parameters>\n", W->f);
    for (i = 0; i < s->n_defs; i++) {
        put_param(W, depth + 1, &s->defs[i]);
    }
    indent(W, depth);
    fputs("</parameters>\n", W->f);
}

/* Everything of a scope after its parameters. */
static void put_scope_body(xw *W, int depth, const lb_msys *s)
{
    int i;
    put_ports(W, depth, "inport", s->inports, s->n_inports);
    put_ports(W, depth, "outport", s->outports, s->n_outports);
    for (i = 0; i < s->n_blocks; i++) {
        put_block(W, depth, &s->blocks[i]);
    }
    for (i = 0; i < s->n_conns; i++) {
        put_connect(W, depth, &s->conns[i]);
    }
}

static void put_scope(xw *W, int depth, const lb_msys *s)
{
    put_defs(W, depth, s);
    put_scope_body(W, depth, s);
}

lb_status lb__xml_write(const lb_model *m, FILE *f, lb_diag *diag)
{
    xw W = {m->ctx, f, diag, LB_OK};
    int i;

    fprintf(f, "<diagram schema=\"%d\"", m->schema > 0 ? m->schema : LB_SCHEMA_VERSION);
    if (m->name != NULL) {
        put_attr(&W, "name", m->name);
    }
    fputs(">\n", f);
    for (i = 0; i < m->n_uses; i++) {
        if (!m->uses[i].included) {
            indent(&W, 1);
            fputs("<use", f);
            put_attr(&W, "library", m->uses[i].library);
            fputs("/>\n", f);
        }
    }
    put_defs(&W, 1, &m->root);
    if (m->n_settings > 0) {
        indent(&W, 1);
        fputs("<simulation", f);
        for (i = 0; i < m->n_settings; i++) {
            put_attr(&W, m->settings[i].name, m->settings[i].value);
        }
        fputs("/>\n", f);
    }
    put_scope_body(&W, 1, &m->root);
    for (i = 0; i < m->n_logs; i++) {
        indent(&W, 1);
        fputs("<log", f);
        put_attr(&W, "signal", m->logs[i].signal);
        if (m->logs[i].name != NULL) {
            put_attr(&W, "name", m->logs[i].name);
        }
        if (m->logs[i].unit != NULL) {
            put_attr(&W, "unit", m->logs[i].unit);
        }
        fputs("/>\n", f);
    }
    fputs("</diagram>\n", f);
    if (W.rc == LB_OK && ferror(f)) {
        W.rc = LB_ERR_IO;
    }
    return W.rc;
}
