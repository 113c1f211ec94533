/*
 * Backlash: play between an input and an output, as in a gear train with slack. The output stays
 * where it is until the input has moved width/2 away from it, then is dragged along at that
 * distance (the "play" operator): y = clamp(y_last, u - width/2, u + width/2).
 *
 * Each element is disengaged (y held), engaged upward (y = u - width/2) or engaged downward
 * (y = u + width/2). With y_ref the output at the last major step (work memory), the two
 * surfaces u - (y_ref + width/2) and u - (y_ref - width/2) serve every mode: disengaged, their
 * crossings are the input taking up the slack on either side; engaged upward, y_ref =
 * u_k - width/2 and the first surface is u - u_k, which falls through 0 where the input has come
 * back to its value at the last major step, i.e. has reversed (the mirror image downward). The
 * release is therefore located at that return rather than at the turning point itself, which a
 * block cannot see without u': after the turn the output follows u back down to y_ref, the
 * value at the last major step, and is held there, an error bounded by how far u rose within
 * that step. Simulink's block has the same property (it releases at the major step after the
 * turn).
 */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <string.h>

#include <math.h>

enum { P_WIDTH = 0, P_X0 };
/* The zeroed mode is disengaged: y starts at x0. */
enum { BL_FREE = 0, BL_UP = 1, BL_DOWN = -1 };
enum { ZC_UP = 0, ZC_DOWN, ZC_PER_ELEMENT };

static lb_status backlash_setup(lb_setup *s)
{
    int width = s->in_width[0];
    const lb_param *w = &s->params[P_WIDTH];
    if (lb__core_check_bcast(s, P_WIDTH, width) != LB_OK ||
        lb__core_check_bcast(s, P_X0, width) != LB_OK) {
        return LB_ERROR;
    }
    for (int i = 0; i < lb__core_numel(w); i++) {
        if (!(w->v[i] >= 0.0 && isfinite(w->v[i]))) {
            return lb__core_fail(s->host, "parameter 'width' must be finite and >= 0, got %g",
                                 w->v[i]);
        }
    }
    s->out_width[0] = width;
    s->n_modes = width;
    s->n_zc = ZC_PER_ELEMENT * width;
    s->work_size = (size_t)width * sizeof(double);
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status backlash_init(lb_block *b)
{
    double *y_ref = b->work;
    if (!b->restoring) {
        for (int i = 0; i < b->n_mode; i++) {
            y_ref[i] = lb__core_bcast(&b->params[P_X0], i);
        }
    }
    return LB_OK;
}

static double half_width(const lb_block *b, int i)
{
    return 0.5 * lb__core_bcast(&b->params[P_WIDTH], i);
}

/* The play operator with the output of the last major step; a located crossing decides by its
 * direction, and an input exactly at a contact point keeps the present mode. */
static lb_status backlash_event(lb_block *b)
{
    double *y_ref = b->work;
    for (int i = 0; i < b->n_mode; i++) {
        double u = b->u[0][i], h = half_width(b, i);
        int m = b->mode[i];
        int up = lb__core_zc_side(b, ZC_PER_ELEMENT * i + ZC_UP, u - (y_ref[i] + h));
        int down = lb__core_zc_side(b, ZC_PER_ELEMENT * i + ZC_DOWN, u - (y_ref[i] - h));
        if (up > 0 || (up == 0 && m == BL_UP)) {
            b->mode[i] = BL_UP;
            y_ref[i] = u - h;
        } else if (down < 0 || (down == 0 && m == BL_DOWN)) {
            b->mode[i] = BL_DOWN;
            y_ref[i] = u + h;
        } else {
            b->mode[i] = BL_FREE;
        }
    }
    return LB_OK;
}

/* The modes alone, from the output of the last major step (y_ref is not moved): engaged where u
 * has left the band around y_ref, else as committed. For trial points without located
 * crossings; y_ref itself moves only in event(). */
static lb_status backlash_select(lb_block *b)
{
    const double *y_ref = b->work;
    for (int i = 0; i < b->n_mode; i++) {
        double u = b->u[0][i], h = half_width(b, i);
        if (u > y_ref[i] + h) {
            b->mode[i] = BL_UP;
        } else if (u < y_ref[i] - h) {
            b->mode[i] = BL_DOWN;
        }
    }
    return LB_OK;
}

static lb_status backlash_zero_crossings(lb_block *b)
{
    const double *y_ref = b->work;
    for (int i = 0; i < b->n_mode; i++) {
        double u = b->u[0][i], h = half_width(b, i);
        b->zc[ZC_PER_ELEMENT * i + ZC_UP] = u - (y_ref[i] + h);
        b->zc[ZC_PER_ELEMENT * i + ZC_DOWN] = u - (y_ref[i] - h);
    }
    return LB_OK;
}

/* Disengaged: y_ref. Engaged upward: u - width/2, but never back below y_ref (downward the
 * mirror image). The bound matters where the input turns just after a major step: the release
 * surface u - u_k starts at 0 there and goes straight negative, so the root finder sees no sign
 * change, and a bare "u - width/2" piece would drag the output back down for the whole step and
 * jump up at its end. With the bound the only kinks inside a step lie on the surfaces. */
static lb_status backlash_outputs(lb_block *b)
{
    const double *y_ref = b->work;
    for (int i = 0; i < b->n_mode; i++) {
        int m = b->mode[i];
        double u = b->u[0][i], h = half_width(b, i);
        if (m == BL_UP) {
            b->y[0][i] = fmax(u - h, y_ref[i]);
        } else if (m == BL_DOWN) {
            b->y[0][i] = fmin(u + h, y_ref[i]);
        } else {
            b->y[0][i] = y_ref[i];
        }
    }
    return LB_OK;
}

/* The modes are a function of the inputs and the committed state: when crossings are not
 * located the engine applies backlash_select() at every trial point, so the output is the block's
 * true function there (docs/zero-crossings.md). */
static const lb_ext_mode_function backlash_modes = {sizeof backlash_modes, backlash_select, 1};

static const void *backlash_extension(const char *name)
{
    return strcmp(name, LB_EXT_MODE_FUNCTION) == 0 ? &backlash_modes : NULL;
}

static const lb_port_decl backlash_in[] = {{"u", "Input (the driving side), any width."}};
static const lb_port_decl backlash_out[] = {
    {"y", "The driven side: held until u is width/2 away, then dragged at that distance."},
};

static const lb_param_decl backlash_params[] = {
    {"width", LB_PARAM_REAL, "1", "Total play (finite, >= 0): a scalar or one per element."},
    {"x0", LB_PARAM_REAL, "0", "Initial output: a scalar or one per element."},
};

const lb_block_type lb_block_Backlash = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Backlash",
    .version = 1,
    .doc = "Backlash (play), elementwise: the output stays where it is until the input has moved "
           "width/2 away from it, then follows at that distance, y = u - width/2 while the input "
           "pushes up and y = u + width/2 while it pushes down; when the input reverses the "
           "output is held again. It starts at x0 (and is dragged at once if |u(t0) - x0| > "
           "width/2). At every major step the mode (disengaged, engaged up, engaged down) is set "
           "by y = clamp(y_k, u - width/2, u + width/2), y_k being the output at the previous "
           "major step. Zero crossings: two surfaces per element, u - (y_k + width/2) and "
           "u - (y_k - width/2). Disengaged, they locate where the input takes up the slack; "
           "engaged, one of them is u - u_k, which locates where the input has come back to its "
           "value at the last major step: the release is found there rather than at the turning "
           "point itself (a block sees u but not u'), so after a turn the output may follow u back "
           "down (up) to its value at the last major step, by at most how far u moved within "
           "that step, and is held there. See docs/zero-crossings.md.",
    .inputs = backlash_in,
    .n_inputs = 1,
    .outputs = backlash_out,
    .n_outputs = 1,
    .params = backlash_params,
    .n_params = 2,
    .setup = backlash_setup,
    .init = backlash_init,
    .output = backlash_outputs,
    .zero_crossings = backlash_zero_crossings,
    .event = backlash_event,
    .extension = backlash_extension,
};
