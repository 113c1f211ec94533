/*
 * DynamicPressure: q = rho V^2 / 2 from a density and an airspeed (a scalar, or a velocity
 * vector whose magnitude is the airspeed). docs/physics/atmosphere.md.
 */
#include "blocks/aero/aero.h"
#include "limber/blockutil.h"

static lb_status dynamic_pressure_setup(lb_setup *s)
{
    if (s->final && s->in_width[0] != 1) {
        s->in_width[0] = 1;
    }
    s->out_width[0] = 1;
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status dynamic_pressure_outputs(lb_block *b)
{
    double v2 = 0.0;
    for (int i = 0; i < b->in_width[1]; i++) {
        v2 += b->u[1][i] * b->u[1][i];
    }
    b->y[0][0] = 0.5 * b->u[0][0] * v2;
    return LB_OK;
}

static const lb_port_decl dynamic_pressure_in[] = {
    {"rho", "Air density, kg/m^3 (scalar)."},
    {"V", "Airspeed, m/s: a scalar, or the air-relative velocity vector (any width; its "
          "magnitude is used)."},
};
static const lb_port_decl dynamic_pressure_out[] = {
    {"q", "Dynamic pressure rho |V|^2 / 2, Pa."},
};

const lb_block_type lb_block_DynamicPressure = {
    LB_BLOCK_TYPE_HEADER,
    .name = "DynamicPressure",
    .version = 1,
    .doc = "Dynamic pressure q = rho |V|^2 / 2 (Pa) from the density rho and the airspeed V (a "
           "scalar, or a velocity vector of any width whose magnitude is taken).",
    .inputs = dynamic_pressure_in,
    .n_inputs = 2,
    .outputs = dynamic_pressure_out,
    .n_outputs = 1,
    .setup = dynamic_pressure_setup,
    .output = dynamic_pressure_outputs,
};
