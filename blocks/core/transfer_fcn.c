/* TransferFcn: a SISO rational transfer function num(s)/den(s), in controllable canonical form. */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <string.h>

enum { P_NUM = 0, P_DEN };

static lb_status transfer_fcn_setup(lb_setup *s)
{
    int order, has_d;
    if (lb__core_tf_check(s, P_NUM, P_DEN, &order, &has_d) != LB_OK) {
        return LB_ERROR;
    }
    if (s->final && s->in_width[0] != 1) {
        s->in_width[0] = 1;
    }
    s->out_width[0] = 1;
    s->feedthrough[0] = (unsigned char)has_d;
    s->n_cstates = order;
    s->work_size = lb__core_tf_work_size(order, 0);
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

static lb_status transfer_fcn_init(lb_block *b)
{
    if (!b->restoring) {
        for (int i = 0; i < b->n_x; i++) {
            b->x[i] = 0.0;
        }
    }
    return lb__core_tf_init_params(b, P_NUM, P_DEN);
}

/* "lb.packed": before init, so the shape comes from the parameters (setup checked them). */
static lb_status transfer_fcn_plan(const lb_block *b, lb_packed_plan *pl)
{
    const lb_param *num = &b->params[P_NUM];
    int nn = lb__core_numel(num), lead = 0;
    while (lead < nn && num->v[lead] == 0.0) {
        lead++;
    }
    pl->kernel =
        lb__core_tf_kernel(b->n_x, nn - lead == lb__core_numel(&b->params[P_DEN]), &pl->n_param);
    return LB_OK;
}

static const lb_ext_packed transfer_fcn_packed = {
    sizeof transfer_fcn_packed,
    transfer_fcn_plan,
    lb__core_tf_pack,
    lb__core_tf_packed_output,
    lb__core_tf_packed_derivatives,
    lb__core_tf_packed_both,
};

static const void *transfer_fcn_extension(const char *name)
{
    return strcmp(name, LB_EXT_PACKED) == 0 ? &transfer_fcn_packed : lb__core_tf_extension(name);
}

static const lb_port_decl transfer_fcn_in[] = {{"u", "Scalar input."}};
static const lb_port_decl transfer_fcn_out[] = {{"y", "Scalar output."}};

static const lb_param_decl transfer_fcn_params[] = {
    {"num", LB_PARAM_REAL, "1", "Numerator coefficients in descending powers of s."},
    {"den", LB_PARAM_REAL, "[1 1]",
     "Denominator coefficients in descending powers of s; the first must be nonzero."},
};

const lb_block_type lb_block_TransferFcn = {
    LB_BLOCK_TYPE_HEADER,
    .name = "TransferFcn",
    .version = 1,
    .doc = "A single-input single-output linear system given by its transfer function "
           "num(s)/den(s), coefficients in descending powers of s. Leading zeros of num are "
           "ignored; den(1) must be nonzero and deg num <= deg den (an improper transfer "
           "function is an error). Realized in controllable canonical form with zero initial "
           "state; the output depends directly on the input only when deg num = deg den.",
    .inputs = transfer_fcn_in,
    .n_inputs = 1,
    .outputs = transfer_fcn_out,
    .n_outputs = 1,
    .params = transfer_fcn_params,
    .n_params = 2,
    .setup = transfer_fcn_setup,
    .init = transfer_fcn_init,
    .output = lb__core_tf_outputs,
    .derivatives = lb__core_tf_derivatives,
    .extension = transfer_fcn_extension,
};
