/* DeadZone: zero inside [lower, upper], offset by the nearer edge outside; one mode and two
 * surfaces per element. */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <string.h>

enum { P_LOWER = 0, P_UPPER };

static lb_status dead_zone_setup(lb_setup *s)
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

static lb_status dead_zone_event(lb_block *b)
{
    return lb__core_limits_event(b, P_LOWER, P_UPPER);
}

static lb_status dead_zone_zero_crossings(lb_block *b)
{
    return lb__core_limits_surfaces(b, P_LOWER, P_UPPER);
}

/* The piece comes from the mode alone: in the dead mode y = 0 even where u has left the zone
 * in a trial step. */
static lb_status dead_zone_outputs(lb_block *b)
{
    const lb_param *lo = &b->params[P_LOWER], *up = &b->params[P_UPPER];
    for (int i = 0; i < b->in_width[0]; i++) {
        int m = b->mode[i];
        double u = b->u[0][i];
        b->y[0][i] = m == LB__CORE_ABOVE   ? u - lb__core_bcast(up, i)
                     : m == LB__CORE_BELOW ? u - lb__core_bcast(lo, i)
                                           : 0.0;
    }
    return LB_OK;
}

/* The modes are a function of the inputs: when crossings are not
 * located the engine applies dead_zone_event() at every trial point, so the output is the block's
 * true function there (docs/zero-crossings.md). */
static const lb_ext_mode_function dead_zone_modes = {sizeof dead_zone_modes, dead_zone_event, 1};

static const void *dead_zone_extension(const char *name)
{
    return strcmp(name, LB_EXT_MODE_FUNCTION) == 0 ? &dead_zone_modes : NULL;
}

static const lb_port_decl dead_zone_in[] = {{"u", "Input of any width."}};
static const lb_port_decl dead_zone_out[] = {
    {"y", "0 for lower <= u <= upper, u - upper above, u - lower below."},
};

static const lb_param_decl dead_zone_params[] = {
    {"lower", LB_PARAM_REAL, "-0.5", "Lower edge of the dead zone: a scalar or one per element."},
    {"upper", LB_PARAM_REAL, "0.5", "Upper edge of the dead zone: a scalar or one per element."},
};

const lb_block_type lb_block_DeadZone = {
    LB_BLOCK_TYPE_HEADER,
    .name = "DeadZone",
    .version = 2,
    .doc = "Dead zone, elementwise: y = 0 for lower <= u <= upper, y = u - upper above the zone "
           "and y = u - lower below it. lower must not exceed upper. Zero crossings: each element "
           "has a mode (dead, above, below) and two surfaces, u - upper and u - lower; the mode "
           "is set at every major step from the input and frozen in between (in the dead mode "
           "y = 0 until the solver locates the crossing). See docs/zero-crossings.md.",
    .inputs = dead_zone_in,
    .n_inputs = 1,
    .outputs = dead_zone_out,
    .n_outputs = 1,
    .params = dead_zone_params,
    .n_params = 2,
    .setup = dead_zone_setup,
    .output = dead_zone_outputs,
    .zero_crossings = dead_zone_zero_crossings,
    .event = dead_zone_event,
    .extension = dead_zone_extension,
};
