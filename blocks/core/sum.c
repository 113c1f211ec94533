/* Sum: adds and subtracts its inputs, one sign per input; a single input sums its elements. */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <string.h>

enum { P_SIGNS = 0 };

/* Count the signs; returns -1 on a character other than '+', '-' or '|'. */
static int count_signs(const char *signs, double *out)
{
    int n = 0;
    for (const char *c = signs; *c != '\0'; c++) {
        if (*c == '+' || *c == '-') {
            if (out != NULL) {
                out[n] = *c == '+' ? 1.0 : -1.0;
            }
            n++;
        } else if (*c != '|') {
            return -1;
        }
    }
    return n;
}

static lb_status sum_setup(lb_setup *s)
{
    int n = count_signs(s->params[P_SIGNS].str, NULL);
    if (n < 1) {
        return lb__core_fail(s->host,
                             "parameter 'signs' must list one '+' or '-' per input ('|' may "
                             "separate them), got \"%s\"",
                             s->params[P_SIGNS].str);
    }
    s->n_in = n;
    if (n > s->in_cap) {
        return LB_OK; /* the engine grows the port arrays and calls again */
    }
    s->out_width[0] = n == 1 ? 1 : lb__core_broadcast_width(s);
    s->work_size = (size_t)n * sizeof(double);
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status sum_init(lb_block *b)
{
    count_signs(b->params[P_SIGNS].str, b->work);
    return LB_OK;
}

static lb_status sum_outputs(lb_block *b)
{
    const double *sign = b->work;
    double *y = b->y[0];
    int width = b->out_width[0];
    if (b->n_in == 1) {
        double acc = 0.0;
        for (int j = 0; j < b->in_width[0]; j++) {
            acc += b->u[0][j];
        }
        y[0] = sign[0] * acc;
        return LB_OK;
    }
    for (int j = 0; j < width; j++) {
        y[j] = 0.0;
    }
    for (int i = 0; i < b->n_in; i++) {
        const double *u = b->u[i];
        double g = sign[i];
        if (b->in_width[i] == 1) {
            for (int j = 0; j < width; j++) {
                y[j] += g * u[0];
            }
        } else {
            for (int j = 0; j < width; j++) {
                y[j] += g * u[j];
            }
        }
    }
    return LB_OK;
}

/* Exact first derivatives for the linearizer: each output is a signed sum of inputs. */
static lb_status sum_jacobian(lb_block *b, double *dfdx, double *dfdu, double *dydx, double *dydu)
{
    const double *sign = b->work;
    int p = b->out_width[0], m = 0, col = 0;
    (void)dfdx;
    (void)dfdu;
    (void)dydx;
    for (int i = 0; i < b->n_in; i++) {
        m += b->in_width[i];
    }
    if (!dydu) {
        return LB_OK;
    }
    memset(dydu, 0, (size_t)(p * m) * sizeof *dydu);
    for (int i = 0; i < b->n_in; i++) {
        int w = b->in_width[i];
        for (int j = 0; j < w; j++) {
            for (int o = 0; o < p; o++) {
                /* one input: all of it into the scalar; else scalars broadcast, vectors match */
                if (b->n_in == 1 || w == 1 || o == j) {
                    dydu[o * m + col + j] = sign[i];
                }
            }
        }
        col += w;
    }
    return LB_OK;
}

static const lb_ext_jacobian sum_jac = {sizeof sum_jac, sum_jacobian};

/* "lb.packed": two or more scalar inputs (kernel 0; the values are the signs). The sum starts
 * from 0.0 and adds sign * input in port order, as sum_outputs does. */
static lb_status sum_plan(const lb_block *b, lb_packed_plan *pl)
{
    if (b->n_in < 2 || b->out_width[0] != 1) {
        return LB_ERROR;
    }
    for (int i = 0; i < b->n_in; i++) {
        if (b->in_width[i] != 1) {
            return LB_ERROR;
        }
    }
    pl->kernel = 0;
    pl->n_param = b->n_in;
    return LB_OK;
}

static void sum_pack(const lb_block *b, double *param, int stride)
{
    const double *sign = b->work;
    for (int i = 0; i < b->n_in; i++) {
        param[(size_t)i * (size_t)stride] = sign[i];
    }
}

static lb_status sum_packed_output(const lb_packed *p)
{
    const int n = p->n, m = p->n_param;
    const double *g = p->param;
    const int *uo = p->u_off, *yo = p->y_off;
    double *sig = p->sig;
    if (m == 2) {
        for (int k = 0; k < n; k++) {
            double y = 0.0;
            y += g[k] * sig[uo[k]];
            y += g[n + k] * sig[uo[n + k]];
            sig[yo[k]] = y;
        }
        return LB_OK;
    }
    for (int k = 0; k < n; k++) {
        double y = 0.0;
        for (int i = 0; i < m; i++) {
            y += g[i * n + k] * sig[uo[i * n + k]];
        }
        sig[yo[k]] = y;
    }
    return LB_OK;
}

static const lb_ext_packed sum_packed = {sizeof sum_packed, sum_plan, sum_pack,
                                         sum_packed_output, NULL,     NULL};

static const void *sum_extension(const char *name)
{
    if (strcmp(name, LB_EXT_PACKED) == 0) {
        return &sum_packed;
    }
    return strcmp(name, LB_EXT_JACOBIAN) == 0 ? &sum_jac : NULL;
}

static const lb_port_decl sum_in[] = {
    {"u", "Inputs u1..un, one per sign; scalars broadcast to the width of the others."},
};

static const lb_port_decl sum_out[] = {
    {"y", "The signed sum (elementwise), or with one input the sum of its elements."},
};

static const lb_param_decl sum_params[] = {
    {"signs", LB_PARAM_STRING, "++",
     "One '+' or '-' per input, in port order; '|' is ignored and may be used for spacing."},
};

const lb_block_type lb_block_Sum = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Sum",
    .version = 1,
    .doc = "Adds or subtracts its inputs elementwise: y = s1 u1 + s2 u2 + ... with one sign per "
           "input. Scalar inputs broadcast to the width of the vector inputs, which must all have "
           "the same width. With a single input the block sums the elements of that input into a "
           "scalar (as Simulink does).",
    .inputs = sum_in,
    .n_inputs = LB_PORTS_VARIADIC,
    .outputs = sum_out,
    .n_outputs = 1,
    .params = sum_params,
    .n_params = 1,
    .setup = sum_setup,
    .init = sum_init,
    .output = sum_outputs,
    .extension = sum_extension,
};
