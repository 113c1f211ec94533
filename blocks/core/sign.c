/* Sign: y = sign(u) elementwise, with sign(0) = 0; the mode is the output value. */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <string.h>

static lb_status sign_setup(lb_setup *s)
{
    s->out_width[0] = s->in_width[0];
    s->n_modes = s->in_width[0];
    s->n_zc = s->in_width[0];
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

/* The mode is -1, 0 or 1: the sign of u, or the direction of a located crossing of u (which
 * gives the sign u takes just after the crossing, even where u is 0 to rounding). */
static lb_status sign_event(lb_block *b)
{
    for (int i = 0; i < b->in_width[0]; i++) {
        b->mode[i] = lb__core_zc_side(b, i, b->u[0][i]);
    }
    return LB_OK;
}

static lb_status sign_zero_crossings(lb_block *b)
{
    for (int i = 0; i < b->in_width[0]; i++) {
        b->zc[i] = b->u[0][i];
    }
    return LB_OK;
}

static lb_status sign_outputs(lb_block *b)
{
    for (int i = 0; i < b->in_width[0]; i++) {
        b->y[0][i] = (double)b->mode[i];
    }
    return LB_OK;
}

/* The modes are a function of the inputs: at output rows the engine
 * applies sign_event() so the row shows the block's true function (its
 * output jumps, so trial points keep the committed modes) (docs/zero-crossings.md). */
static const lb_ext_mode_function sign_modes = {sizeof sign_modes, sign_event, 0};

static const void *sign_extension(const char *name)
{
    return strcmp(name, LB_EXT_MODE_FUNCTION) == 0 ? &sign_modes : NULL;
}

static const lb_port_decl sign_in[] = {{"u", "Input of any width."}};
static const lb_port_decl sign_out[] = {{"y", "1 where u > 0, -1 where u < 0, 0 where u = 0."}};

const lb_block_type lb_block_Sign = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Sign",
    .version = 2,
    .doc = "Sign function, elementwise: y = 1 for u > 0, -1 for u < 0 and 0 for u = 0 (and for "
           "NaN). Zero crossings: each element has a mode (the output value) and one surface, u. "
           "The mode is set at every major step, from the direction of a located crossing when "
           "the step ended on one (so y is 1 at a rising crossing) and from the sign of u "
           "otherwise; between major steps y holds that value. See docs/zero-crossings.md.",
    .inputs = sign_in,
    .n_inputs = 1,
    .outputs = sign_out,
    .n_outputs = 1,
    .n_params = 0,
    .setup = sign_setup,
    .output = sign_outputs,
    .zero_crossings = sign_zero_crossings,
    .event = sign_event,
    .extension = sign_extension,
};
