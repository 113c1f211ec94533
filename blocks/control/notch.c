/*
 * Notch: the bending filter (s^2 + 2 zeta_z w s + w^2) / (s^2 + 2 zeta_p w s + w^2). At s = j w
 * its gain is exactly zeta_z / zeta_p (the depth of the notch), and it is 1 far from w. Realized
 * like TransferFcn (controllable canonical form, the core library's realization and Jacobian).
 */
#include "blocks/control/control.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

enum { P_W = 0, P_ZZ, P_ZP };

static lb_status notch_setup(lb_setup *s)
{
    const lb_param *p = s->params;
    for (int k = P_W; k <= P_ZP; k++) {
        if (lb__core_numel(&p[k]) != 1 || !isfinite(p[k].v[0])) {
            return lb__core_fail(s->host, "parameter '%s' must be a finite scalar",
                                 s->type->params[k].name);
        }
    }
    if (!(p[P_W].v[0] > 0.0)) {
        return lb__core_fail(s->host,
                             "parameter 'w' (the notch frequency, rad/s) must be "
                             "positive, got %g",
                             p[P_W].v[0]);
    }
    if (!(p[P_ZZ].v[0] >= 0.0)) {
        return lb__core_fail(s->host, "parameter 'zeta_z' must be >= 0, got %g", p[P_ZZ].v[0]);
    }
    if (!(p[P_ZP].v[0] > 0.0)) {
        return lb__core_fail(s->host,
                             "parameter 'zeta_p' must be positive (a stable filter), "
                             "got %g",
                             p[P_ZP].v[0]);
    }
    if (s->final && s->in_width[0] != 1) {
        s->in_width[0] = 1;
    }
    s->out_width[0] = 1;
    s->n_cstates = 2;
    s->work_size = lb__core_tf_work_size(2, 0);
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

static lb_status notch_init(lb_block *b)
{
    double w = b->params[P_W].v[0], zz = b->params[P_ZZ].v[0], zp = b->params[P_ZP].v[0];
    const double num[3] = {1.0, 2.0 * zz * w, w * w};
    const double den[3] = {1.0, 2.0 * zp * w, w * w};
    if (!b->restoring) {
        b->x[0] = b->x[1] = 0.0;
    }
    lb__core_tf_realize(b->work, num, 3, den, 3);
    return LB_OK;
}

static const lb_port_decl notch_in[] = {{"u", "Scalar input."}};
static const lb_port_decl notch_out[] = {{"y", "Scalar output."}};

static const lb_param_decl notch_params[] = {
    {"w", LB_PARAM_REAL, "10", "Notch frequency (rad/s), > 0: the bending mode's."},
    {"zeta_z", LB_PARAM_REAL, "0.05", "Damping of the zeros, >= 0 (0: a zero of gain at w)."},
    {"zeta_p", LB_PARAM_REAL, "0.5", "Damping of the poles, > 0 (sets the notch width)."},
};

const lb_block_type lb_block_Notch = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Notch",
    .version = 1,
    .doc = "The bending (notch) filter (s^2 + 2 zeta_z w s + w^2) / (s^2 + 2 zeta_p w s + w^2): "
           "gain zeta_z/zeta_p at w, 1 far from it. Realized like TransferFcn (controllable "
           "canonical form, zero initial state, exact Jacobian). See docs/control-blocks.md.",
    .inputs = notch_in,
    .n_inputs = 1,
    .outputs = notch_out,
    .n_outputs = 1,
    .params = notch_params,
    .n_params = 3,
    .setup = notch_setup,
    .init = notch_init,
    .output = lb__core_tf_outputs,
    .derivatives = lb__core_tf_derivatives,
    .extension = lb__core_tf_extension,
};
