/* Fcn: a scalar expression of the inputs and t, compiled once by the host at init. */
#include "blocks/core/core.h"

#include <stdio.h>
#include <stdlib.h>

enum { P_EXPR = 0, P_INPUTS };

/* Several inputs are packed on the stack, so together they may have at most this many values. */
#define FCN_STACK_VARS 128

typedef struct fcn_work {
    lb_expr_fn *fn;
} fcn_work;

static lb_expr_fn *fcn_compile(const lb_host *host, const char *text, const int *width, int n);

static lb_status fcn_setup(lb_setup *s)
{
    int n, total = 0;
    if (s->params[P_EXPR].str[0] == '\0') {
        return lb__core_fail(s->host, "parameter 'expr' must not be empty");
    }
    if (lb__core_int_param(s, P_INPUTS, 1, &n) != LB_OK) {
        return LB_ERROR;
    }
    s->n_in = n;
    if (n > s->in_cap) {
        return LB_OK; /* the engine grows the port arrays and calls again */
    }
    for (int i = 0; i < n; i++) {
        total += s->in_width[i];
    }
    s->out_width[0] = 1;
    s->work_size = sizeof(fcn_work);
    if (s->final && n > 1 && total > FCN_STACK_VARS) {
        /* Several inputs are packed on the stack for the evaluation (output() may not write
         * work memory); one vector input of any width is read in place. */
        return lb__core_fail(s->host,
                             "the inputs total %d values, more than the %d several inputs may "
                             "have: Mux them into one input and index it as u(k)",
                             total, FCN_STACK_VARS);
    }
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    /* Compiled once while the diagram compiles, so that its constant parts are folded within
     * the diagram's budget (expr_flops_total too) and `limber check` sees a bad expression;
     * init compiles it again for the run (the engine keeps and frees both). */
    if (s->final && fcn_compile(s->host, s->params[P_EXPR].str, s->in_width, n) == NULL) {
        return LB_ERROR;
    }
    return LB_OK;
}

static lb_status fcn_init(lb_block *b)
{
    fcn_work *w = b->work;
    w->fn = fcn_compile(b->host, b->params[P_EXPR].str, b->in_width, b->n_in);
    return w->fn != NULL ? LB_OK : LB_ERROR;
}

static lb_expr_fn *fcn_compile(const lb_host *host, const char *text, const int *width, int n)
{
    lb_expr_fn *fn;
    static const char *const single[] = {"u"};
    const char *const *vars = single;
    const char **names = NULL;
    char *buf = NULL;

    if (n > 1) {
        /* Names u1..un; setup and init are not on the hot path, so they may allocate. */
        names = lb_host_alloc(host, (size_t)n * sizeof *names);
        buf = lb_host_alloc(host, (size_t)n * 12);
        if (names == NULL || buf == NULL) {
            lb_host_free(host, names);
            lb_host_free(host, buf);
            lb__core_fail(host, "out of memory compiling 'expr'");
            return NULL;
        }
        for (int i = 0; i < n; i++) {
            snprintf(buf + 12 * i, 12, "u%d", i + 1);
            names[i] = buf + 12 * i;
        }
        vars = names;
    }
    fn = host->expr_compile(host->data, text, vars, width, n);
    lb_host_free(host, names);
    lb_host_free(host, buf);
    return fn;
}

static lb_status fcn_outputs(lb_block *b)
{
    const fcn_work *w = b->work;
    double stack[FCN_STACK_VARS];
    const double *vars = b->u[0];
    if (b->n_in > 1) {
        double *packed = stack; /* setup keeps the total within the stack buffer */
        int k = 0;
        for (int i = 0; i < b->n_in; i++) {
            for (int j = 0; j < b->in_width[i]; j++) {
                packed[k++] = b->u[i][j];
            }
        }
        vars = packed;
    }
    b->y[0][0] = b->host->expr_eval(w->fn, b->t, vars);
    return LB_OK;
}

static const lb_port_decl fcn_in[] = {
    {"u", "Input u (one input) or u1..un; a vector input is indexed 1-based as u(2)."},
};

static const lb_port_decl fcn_out[] = {{"y", "The value of the expression (scalar)."}};

static const lb_param_decl fcn_params[] = {
    {"expr", LB_PARAM_STRING, NULL,
     "Expression in u (or u1..un), t and the diagram parameters, e.g. \"sin(u(1)) * u(2) + t\"."},
    {"inputs", LB_PARAM_REAL, "1", "Number of inputs."},
};

const lb_block_type lb_block_Fcn = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Fcn",
    .version = 1,
    .doc = "Evaluates a scalar expression of its inputs, the time t and the diagram's parameters, "
           "in the parameter expression language. With one input the variable is u, otherwise "
           "u1..un; vector inputs are indexed 1-based, u(2). The expression is compiled once at "
           "initialization.",
    .inputs = fcn_in,
    .n_inputs = LB_PORTS_VARIADIC,
    .outputs = fcn_out,
    .n_outputs = 1,
    .params = fcn_params,
    .n_params = 2,
    .setup = fcn_setup,
    .init = fcn_init,
    .output = fcn_outputs,
};
