/* Gain: y = K .* u (scalar or vector K) or y = K * u (matrix K). */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <string.h>

enum { P_K = 0, P_MULTIPLICATION };

typedef enum gain_mode { GAIN_SCALAR = 0, GAIN_ELEMENTWISE, GAIN_MATRIX } gain_mode;

typedef struct gain_work {
    gain_mode mode;
} gain_work;

/* The multiplication actually performed, or -1 for an unknown multiplication string. */
static int gain_mode_of(const lb_param *params)
{
    const lb_param *K = &params[P_K];
    const char *how = params[P_MULTIPLICATION].str;
    int matrix;
    if (strcmp(how, "auto") == 0) {
        matrix = K->rows > 1 && K->cols > 1;
    } else if (strcmp(how, "matrix") == 0) {
        matrix = 1;
    } else if (strcmp(how, "elementwise") == 0) {
        matrix = 0;
    } else {
        return -1;
    }
    if (matrix) {
        return GAIN_MATRIX;
    }
    return lb__core_numel(K) == 1 ? GAIN_SCALAR : GAIN_ELEMENTWISE;
}

static lb_status gain_setup(lb_setup *s)
{
    const lb_param *K = &s->params[P_K];
    int mode = gain_mode_of(s->params);
    int need_in = 0;
    if (mode < 0) {
        return lb__core_fail(s->host,
                             "parameter 'multiplication' must be \"auto\", \"elementwise\" or "
                             "\"matrix\", got \"%s\"",
                             s->params[P_MULTIPLICATION].str);
    }
    if (lb__core_numel(K) == 0) {
        return lb__core_fail(s->host, "parameter 'K' must not be empty");
    }
    if (mode == GAIN_SCALAR) {
        s->out_width[0] = s->in_width[0];
    } else if (mode == GAIN_ELEMENTWISE) {
        s->out_width[0] = need_in = lb__core_numel(K);
    } else {
        s->out_width[0] = K->rows;
        need_in = K->cols;
    }
    if (s->final && need_in > 0 && s->in_width[0] != need_in) {
        s->in_width[0] = need_in;
    }
    s->work_size = sizeof(gain_work);
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status gain_init(lb_block *b)
{
    gain_work *w = b->work;
    w->mode = (gain_mode)gain_mode_of(b->params);
    return LB_OK;
}

static lb_status gain_outputs(lb_block *b)
{
    const gain_work *w = b->work;
    const lb_param *K = &b->params[P_K];
    const double *u = b->u[0];
    double *y = b->y[0];
    int n = b->out_width[0];
    if (w->mode == GAIN_SCALAR) {
        double k = K->v[0];
        for (int i = 0; i < n; i++) {
            y[i] = k * u[i];
        }
    } else if (w->mode == GAIN_ELEMENTWISE) {
        for (int i = 0; i < n; i++) {
            y[i] = K->v[i] * u[i];
        }
    } else {
        lb__core_matvec2(y, K->rows, K->v, u, K->cols, NULL, NULL, 0);
    }
    return LB_OK;
}

/* Exact first derivatives for the linearizer: y = K u. */
static lb_status gain_jacobian(lb_block *b, double *dfdx, double *dfdu, double *dydx, double *dydu)
{
    const gain_work *w = b->work;
    const lb_param *K = &b->params[P_K];
    int p = b->out_width[0], m = b->in_width[0];
    (void)dfdx;
    (void)dfdu;
    (void)dydx;
    if (!dydu) {
        return LB_OK;
    }
    memset(dydu, 0, (size_t)(p * m) * sizeof *dydu);
    for (int i = 0; i < p; i++) {
        if (w->mode == GAIN_MATRIX) {
            for (int j = 0; j < m; j++) {
                dydu[i * m + j] = K->v[i * m + j];
            }
        } else {
            dydu[i * m + i] = w->mode == GAIN_SCALAR ? K->v[0] : K->v[i];
        }
    }
    return LB_OK;
}

static const lb_ext_jacobian gain_jac = {sizeof gain_jac, gain_jacobian};

/* "lb.packed": scalar gains on scalar signals (kernel 0, the value K); others the usual way. */
static lb_status gain_plan(const lb_block *b, lb_packed_plan *pl)
{
    if (gain_mode_of(b->params) != GAIN_SCALAR || b->in_width[0] != 1) {
        return LB_ERROR;
    }
    pl->kernel = 0;
    pl->n_param = 1;
    return LB_OK;
}

static void gain_pack(const lb_block *b, double *param, int stride)
{
    (void)stride;
    param[0] = b->params[P_K].v[0];
}

static lb_status gain_packed_output(const lb_packed *p)
{
    const double *k = p->param;
    const int *uo = p->u_off, *yo = p->y_off;
    double *sig = p->sig;
    for (int j = 0; j < p->n; j++) {
        sig[yo[j]] = k[j] * sig[uo[j]];
    }
    return LB_OK;
}

static const lb_ext_packed gain_packed = {sizeof gain_packed, gain_plan, gain_pack,
                                          gain_packed_output, NULL,      NULL};

static const void *gain_extension(const char *name)
{
    if (strcmp(name, LB_EXT_PACKED) == 0) {
        return &gain_packed;
    }
    return strcmp(name, LB_EXT_JACOBIAN) == 0 ? &gain_jac : NULL;
}

static const lb_port_decl gain_in[] = {
    {"u", "Input: any width for a scalar K, numel(K) for a vector K, cols(K) for a matrix K."},
};

static const lb_port_decl gain_out[] = {
    {"y", "K .* u (width of u), or K * u (width rows(K))."},
};

static const lb_param_decl gain_params[] = {
    {"K", LB_PARAM_REAL, "1", "The gain: a scalar, a vector or a matrix."},
    {"multiplication", LB_PARAM_STRING, "auto",
     "\"auto\": elementwise for a scalar or vector K, matrix product for a 2-D matrix K; "
     "\"elementwise\" or \"matrix\" force one (a forced elementwise matrix K is taken row by "
     "row)."},
};

const lb_block_type lb_block_Gain = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Gain",
    .version = 1,
    .doc = "Multiplies its input by a gain. A scalar K scales every element; a vector K "
           "multiplies elementwise (its length must equal the input width); a matrix K gives the "
           "product y = K * u, with input width cols(K) and output width rows(K).",
    .inputs = gain_in,
    .n_inputs = 1,
    .outputs = gain_out,
    .n_outputs = 1,
    .params = gain_params,
    .n_params = 2,
    .setup = gain_setup,
    .init = gain_init,
    .output = gain_outputs,
    .extension = gain_extension,
};
