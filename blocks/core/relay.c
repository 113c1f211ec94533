/* Relay: an on/off switch with hysteresis; the mode is the relay's state. */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <string.h>

enum { P_ON = 0, P_OFF, P_ON_VALUE, P_OFF_VALUE };
/* The zeroed mode is off: a relay starts off unless u >= on at the first major step. */
enum { RELAY_OFF = 0, RELAY_ON = 1 };

static lb_status relay_setup(lb_setup *s)
{
    int width = s->in_width[0];
    /* check_limits names both points when off > on (the band would be inverted). */
    if (lb__core_check_limits(s, P_OFF, P_ON, width, 0) != LB_OK ||
        lb__core_check_bcast(s, P_ON_VALUE, width) != LB_OK ||
        lb__core_check_bcast(s, P_OFF_VALUE, width) != LB_OK) {
        return LB_ERROR;
    }
    s->out_width[0] = width;
    s->n_modes = width;
    s->n_zc = width;
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

/* Off switches on when u >= on, on switches off when u <= off (u < off when on = off, so an
 * input resting on the single switching point does not toggle at every step). A located crossing
 * of the surface decides by its direction. */
static lb_status relay_event(lb_block *b)
{
    for (int i = 0; i < b->in_width[0]; i++) {
        double u = b->u[0][i];
        double on = lb__core_bcast(&b->params[P_ON], i), off = lb__core_bcast(&b->params[P_OFF], i);
        int dir = lb__core_zc_dir(b, i);
        if (b->mode[i] == RELAY_ON) {
            int leave = dir != 0 ? dir < 0 : (on > off ? u <= off : u < off);
            b->mode[i] = leave ? RELAY_OFF : RELAY_ON;
        } else {
            int enter = dir != 0 ? dir > 0 : u >= on;
            b->mode[i] = enter ? RELAY_ON : RELAY_OFF;
        }
    }
    return LB_OK;
}

/* The surface of the switching point that ends the present state: u - off while on,
 * u - on while off. */
static lb_status relay_zero_crossings(lb_block *b)
{
    for (int i = 0; i < b->in_width[0]; i++) {
        int p = b->mode[i] == RELAY_ON ? P_OFF : P_ON;
        b->zc[i] = lb__core_zc_gap(b->u[0][i], lb__core_bcast(&b->params[p], i));
    }
    return LB_OK;
}

static lb_status relay_outputs(lb_block *b)
{
    for (int i = 0; i < b->in_width[0]; i++) {
        int p = b->mode[i] == RELAY_ON ? P_ON_VALUE : P_OFF_VALUE;
        b->y[0][i] = lb__core_bcast(&b->params[p], i);
    }
    return LB_OK;
}

/* The modes are a function of the inputs and the committed state: at output rows the engine
 * applies relay_event() so the row shows the block's true function (its
 * output jumps, so trial points keep the committed modes) (docs/zero-crossings.md). */
static const lb_ext_mode_function relay_modes = {sizeof relay_modes, relay_event, 0};

static const void *relay_extension(const char *name)
{
    return strcmp(name, LB_EXT_MODE_FUNCTION) == 0 ? &relay_modes : NULL;
}

static const lb_port_decl relay_in[] = {{"u", "Input of any width."}};
static const lb_port_decl relay_out[] = {{"y", "on_value while on, off_value while off."}};

static const lb_param_decl relay_params[] = {
    {"on", LB_PARAM_REAL, "0.5", "Switch-on point: the relay turns on when u >= on."},
    {"off", LB_PARAM_REAL, "-0.5", "Switch-off point (<= on): the relay turns off when u <= off."},
    {"on_value", LB_PARAM_REAL, "1", "Output while on: a scalar or one per element."},
    {"off_value", LB_PARAM_REAL, "0", "Output while off: a scalar or one per element."},
};

const lb_block_type lb_block_Relay = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Relay",
    .version = 1,
    .doc = "Relay with hysteresis, elementwise: y = on_value while the relay is on and "
           "off_value while it is off. It starts off, turns on when u >= on and turns off when "
           "u <= off (u < off when on = off); between the two points it keeps its state. on and "
           "off may be scalars or one per element, and off must not exceed on. Zero crossings: "
           "the mode is the relay's state, changed only at major steps, and each element has one "
           "surface, the one that ends the present state: u - on while off, u - off while on. A "
           "variable-step solver with detection on switches exactly at the crossing; a "
           "fixed-step solver at the first step past it. See docs/zero-crossings.md.",
    .inputs = relay_in,
    .n_inputs = 1,
    .outputs = relay_out,
    .n_outputs = 1,
    .params = relay_params,
    .n_params = 4,
    .setup = relay_setup,
    .output = relay_outputs,
    .zero_crossings = relay_zero_crossings,
    .event = relay_event,
    .extension = relay_extension,
};
