/* Abs: y = |u| elementwise, one mode (the sign taken) and one surface (u) per element. */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <string.h>

/* The zeroed mode is the positive piece. */
enum { ABS_POSITIVE = 0, ABS_NEGATIVE = 1 };

static lb_status abs_setup(lb_setup *s)
{
    s->out_width[0] = s->in_width[0];
    s->n_modes = s->in_width[0];
    s->n_zc = s->in_width[0];
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status abs_event(lb_block *b)
{
    for (int i = 0; i < b->in_width[0]; i++) {
        b->mode[i] = lb__core_zc_side(b, i, b->u[0][i]) < 0 ? ABS_NEGATIVE : ABS_POSITIVE;
    }
    return LB_OK;
}

static lb_status abs_zero_crossings(lb_block *b)
{
    for (int i = 0; i < b->in_width[0]; i++) {
        b->zc[i] = b->u[0][i];
    }
    return LB_OK;
}

/* y = u or -u by the mode: a trial step past 0 gives a negative value, which keeps the piece
 * smooth until the crossing is located. */
static lb_status abs_outputs(lb_block *b)
{
    for (int i = 0; i < b->in_width[0]; i++) {
        double u = b->u[0][i];
        b->y[0][i] = b->mode[i] == ABS_NEGATIVE ? -u : u;
    }
    return LB_OK;
}

/* The modes are a function of the inputs: when crossings are not
 * located the engine applies abs_event() at every trial point, so the output is the block's
 * true function there (docs/zero-crossings.md). */
static const lb_ext_mode_function abs_modes = {sizeof abs_modes, abs_event, 1};

static const void *abs_extension(const char *name)
{
    return strcmp(name, LB_EXT_MODE_FUNCTION) == 0 ? &abs_modes : NULL;
}

static const lb_port_decl abs_in[] = {{"u", "Input of any width."}};
static const lb_port_decl abs_out[] = {{"y", "|u|, elementwise (same width as u)."}};

const lb_block_type lb_block_Abs = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Abs",
    .version = 2,
    .doc = "Absolute value, elementwise: y = |u|. Zero crossings: each element has a mode (y = u "
           "or y = -u) and one surface, u; the mode is set at every major step from the sign of "
           "u (a located crossing decides at u = 0) and frozen in between, so a trial step past "
           "0 gives -|u| until the solver locates the crossing. See docs/zero-crossings.md.",
    .inputs = abs_in,
    .n_inputs = 1,
    .outputs = abs_out,
    .n_outputs = 1,
    .n_params = 0,
    .setup = abs_setup,
    .output = abs_outputs,
    .zero_crossings = abs_zero_crossings,
    .event = abs_event,
    .extension = abs_extension,
};
