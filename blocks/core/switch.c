/* Switch: y = u1 where u2 >= threshold, else u3; one mode and one surface per control element. */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <string.h>

enum { P_THRESHOLD = 0 };
enum { U_TRUE = 0, U_CONTROL, U_FALSE };
/* The zeroed mode passes u3. */
enum { SWITCH_FALSE = 0, SWITCH_TRUE = 1 };

static lb_status switch_setup(lb_setup *s)
{
    int *w = s->in_width;
    int width = w[U_TRUE] > 0 ? w[U_TRUE] : w[U_FALSE];
    if (lb__core_numel(&s->params[P_THRESHOLD]) != 1) {
        return lb__core_fail(s->host, "parameter 'threshold' must be a scalar");
    }
    if (s->final) {
        if (w[U_FALSE] != width) {
            w[U_FALSE] = width;
        }
        if (w[U_CONTROL] != 1 && w[U_CONTROL] != width) {
            w[U_CONTROL] = width;
        }
    }
    s->out_width[0] = width;
    /* One decision per control element: a scalar control switches the whole vector at once. */
    s->n_modes = w[U_CONTROL] == 1 ? 1 : (w[U_CONTROL] > 0 ? width : 0);
    s->n_zc = s->n_modes;
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

/* u1 from the major step where u2 >= threshold; a located crossing of u2 - threshold decides
 * when u2 sits on the threshold (falling: u3, rising: u1). */
static lb_status switch_event(lb_block *b)
{
    const double *u2 = b->u[U_CONTROL];
    double threshold = b->params[P_THRESHOLD].v[0];
    for (int j = 0; j < b->n_mode; j++) {
        int dir = lb__core_zc_dir(b, j);
        int pass_u1 = dir != 0 ? dir > 0 : u2[j] >= threshold;
        b->mode[j] = pass_u1 ? SWITCH_TRUE : SWITCH_FALSE;
    }
    return LB_OK;
}

static lb_status switch_zero_crossings(lb_block *b)
{
    const double *u2 = b->u[U_CONTROL];
    double threshold = b->params[P_THRESHOLD].v[0];
    for (int j = 0; j < b->n_zc; j++) {
        b->zc[j] = u2[j] - threshold;
    }
    return LB_OK;
}

static lb_status switch_outputs(lb_block *b)
{
    const double *u1 = b->u[U_TRUE], *u3 = b->u[U_FALSE];
    int step = b->n_mode == 1 ? 0 : 1;
    for (int j = 0; j < b->out_width[0]; j++) {
        b->y[0][j] = b->mode[j * step] == SWITCH_TRUE ? u1[j] : u3[j];
    }
    return LB_OK;
}

/* The modes are a function of the inputs: at output rows the engine
 * applies switch_event() so the row shows the block's true function (its
 * output jumps, so trial points keep the committed modes) (docs/zero-crossings.md). */
static const lb_ext_mode_function switch_modes = {sizeof switch_modes, switch_event, 0};

static const void *switch_extension(const char *name)
{
    return strcmp(name, LB_EXT_MODE_FUNCTION) == 0 ? &switch_modes : NULL;
}

static const lb_port_decl switch_in[] = {
    {"u1", "Passed through where the control input is >= threshold."},
    {"u2", "Control input: a scalar, or the width of u1 (elementwise choice)."},
    {"u3", "Passed through where the control input is < threshold; same width as u1."},
};

static const lb_port_decl switch_out[] = {{"y", "u1 or u3, element by element."}};

static const lb_param_decl switch_params[] = {
    {"threshold", LB_PARAM_REAL, "0", "The control input selects u1 when it is >= threshold."},
};

const lb_block_type lb_block_Switch = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Switch",
    .version = 2,
    .doc = "Selects between two inputs: y = u1 where u2 >= threshold, y = u3 elsewhere. u1 and "
           "u3 have the same width; u2 is a scalar or has that width, choosing element by "
           "element. Zero crossings: one mode (which input passes) and one surface, "
           "u2 - threshold, per control element. The choice is made at every major step (a "
           "located crossing decides when u2 sits on the threshold) and frozen in between, so "
           "the output stays smooth until the solver locates the crossing. See "
           "docs/zero-crossings.md.",
    .inputs = switch_in,
    .n_inputs = 3,
    .outputs = switch_out,
    .n_outputs = 1,
    .params = switch_params,
    .n_params = 1,
    .setup = switch_setup,
    .output = switch_outputs,
    .zero_crossings = switch_zero_crossings,
    .event = switch_event,
    .extension = switch_extension,
};
