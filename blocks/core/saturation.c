/* Saturation: clamps its input into [lower, upper], one mode and two surfaces per element. */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <string.h>

enum { P_LOWER = 0, P_UPPER };

static lb_status saturation_setup(lb_setup *s)
{
    int width = s->in_width[0];
    if (lb__core_check_limits(s, P_LOWER, P_UPPER, width, 0) != LB_OK) {
        return LB_ERROR;
    }
    s->out_width[0] = width;
    s->n_modes = width;
    s->n_zc = 2 * width;
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status saturation_event(lb_block *b)
{
    return lb__core_limits_event(b, P_LOWER, P_UPPER);
}

static lb_status saturation_zero_crossings(lb_block *b)
{
    return lb__core_limits_surfaces(b, P_LOWER, P_UPPER);
}

/* The piece comes from the mode alone, so between major steps the output is smooth: in the
 * inside mode it is u even where u has passed a limit in a trial step. */
static lb_status saturation_outputs(lb_block *b)
{
    const lb_param *lo = &b->params[P_LOWER], *up = &b->params[P_UPPER];
    for (int i = 0; i < b->in_width[0]; i++) {
        int m = b->mode[i];
        b->y[0][i] = m == LB__CORE_ABOVE   ? lb__core_bcast(up, i)
                     : m == LB__CORE_BELOW ? lb__core_bcast(lo, i)
                                           : b->u[0][i];
    }
    return LB_OK;
}

/* The modes are a function of the inputs: when crossings are not
 * located the engine applies saturation_event() at every trial point, so the output is the block's
 * true function there (docs/zero-crossings.md). */
static const lb_ext_mode_function saturation_modes = {sizeof saturation_modes, saturation_event, 1};

static const void *saturation_extension(const char *name)
{
    return strcmp(name, LB_EXT_MODE_FUNCTION) == 0 ? &saturation_modes : NULL;
}

static const lb_port_decl saturation_in[] = {{"u", "Input of any width."}};
static const lb_port_decl saturation_out[] = {{"y", "u clamped into [lower, upper]."}};

static const lb_param_decl saturation_params[] = {
    {"lower", LB_PARAM_REAL, "-1", "Lower limit: a scalar or one per element."},
    {"upper", LB_PARAM_REAL, "1", "Upper limit: a scalar or one per element."},
};

const lb_block_type lb_block_Saturation = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Saturation",
    .version = 2,
    .doc = "Saturation, elementwise: y = lower below lower, upper above upper, u in between. "
           "lower must not exceed upper. Zero crossings: each element has a mode (linear, at "
           "upper, at lower) and two surfaces, u - upper and u - lower. The mode is set at every "
           "major step from the input (a located crossing decides when u sits on a limit); "
           "between major steps the piece is frozen, so in the linear mode y = u even if u passes "
           "a limit in a trial step, until the solver locates the crossing and ends the step "
           "there. Where crossings are not located (fixed-step solvers, zero_crossings=\"off\") "
           "and at every output row, the true clamp is evaluated instead. See "
           "docs/zero-crossings.md.",
    .inputs = saturation_in,
    .n_inputs = 1,
    .outputs = saturation_out,
    .n_outputs = 1,
    .params = saturation_params,
    .n_params = 2,
    .setup = saturation_setup,
    .output = saturation_outputs,
    .zero_crossings = saturation_zero_crossings,
    .event = saturation_event,
    .extension = saturation_extension,
};
