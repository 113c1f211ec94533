/*
 * FlightProgram: the attitude program of paper §2.9 in both planes, the source of the attitude
 * command that the regulator of Fig. 1 follows (docs/physics/flight-program.md).
 *
 * The pitch and yaw commands are tables over an independent variable x wired by the diagram
 * (time from a Clock, the airspeed, the altitude); linear between breakpoints, held at the end
 * values outside them. With mode "gravity_turn" the pitch command follows the table until
 * t_turn and from then on the flight-path angle of a gravity turn, gamma' = -g cos(gamma) / V,
 * integrated by the block from the speed V it is given.
 */
#include "blocks/aero/aero.h"
#include "limber/blockutil.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

enum { P_BREAK = 0, P_PITCH, P_YAW, P_MODE, P_T_TURN, P_GAMMA_TURN, P_G, P_V_MIN, N_PARAMS };
enum { I_X = 0, I_V, N_INPUTS };
enum { O_THETA = 0, O_PSI, N_OUTPUTS };
enum { MODE_OFF = 0, MODE_TURNING = 1 };

static int is_turn(const lb_block *b)
{
    return strcmp(b->params[P_MODE].str, "gravity_turn") == 0;
}

static lb_status flight_program_setup(lb_setup *s)
{
    int n;
    const char *mode = s->params[P_MODE].str;
    if (lb_setup_check_increasing(s, P_BREAK) != LB_OK) {
        return LB_ERROR;
    }
    n = lb_param_numel(&s->params[P_BREAK]);
    if (lb_param_numel(&s->params[P_PITCH]) != n || !lb_param_is_vector(&s->params[P_PITCH])) {
        return lb_block_fail(s->host,
                             "parameter 'pitch' must be a vector as long as 'breakpoints' (%d), "
                             "got %d x %d",
                             n, s->params[P_PITCH].rows, s->params[P_PITCH].cols);
    }
    if (lb_setup_check_bcast(s, P_YAW, n) != LB_OK) {
        return LB_ERROR;
    }
    if (strcmp(mode, "table") != 0 && strcmp(mode, "gravity_turn") != 0) {
        return lb_block_fail(s->host,
                             "parameter 'mode' must be 'table' or 'gravity_turn', got '%s'", mode);
    }
    for (int p = P_T_TURN; p < N_PARAMS; p++) {
        int np = lb_param_numel(&s->params[p]);
        if (p == P_GAMMA_TURN && np == 0) {
            continue; /* not given: the pitch table's value at t_turn */
        }
        if (np != 1 || !isfinite(s->params[p].v[0])) {
            return lb_block_fail(s->host, "parameter '%s' must be a finite scalar",
                                 lb_setup_param_name(s, p));
        }
    }
    if (!(s->params[P_G].v[0] >= 0.0) || !(s->params[P_V_MIN].v[0] > 0.0)) {
        return lb_block_fail(s->host, "parameter 'g' must be >= 0 and 'V_min' > 0");
    }
    for (int i = 0; i < N_INPUTS; i++) {
        if (s->final && s->in_width[i] != 1) {
            s->in_width[i] = 1;
        }
    }
    s->out_width[O_THETA] = 1;
    s->out_width[O_PSI] = 1;
    /* The tables read x directly; V only enters the turn rate, i.e. the derivative. */
    s->feedthrough[O_THETA * s->in_cap + I_V] = 0;
    s->feedthrough[O_PSI * s->in_cap + I_V] = 0;
    s->n_cstates = 1;
    s->n_modes = 1;
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

/* Linear interpolation of table at x over the strictly increasing breakpoints bp (n of them),
 * held at the end values outside; a scalar table is a constant. */
static double table_at(const lb_param *bp, const lb_param *table, double x)
{
    int n = lb_param_numel(bp), lo = 0, hi = n - 1;
    const double *xs = bp->v;
    if (lb_param_numel(table) == 1) {
        return table->v[0];
    }
    if (!(x > xs[0])) {
        return table->v[0];
    }
    if (x >= xs[n - 1]) {
        return table->v[n - 1];
    }
    while (hi - lo > 1) { /* xs[lo] < x < xs[hi] */
        int mid = lo + (hi - lo) / 2;
        if (xs[mid] <= x) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    {
        double f = (x - xs[lo]) / (xs[hi] - xs[lo]);
        return table->v[lo] + f * (table->v[hi] - table->v[lo]);
    }
}

static double pitch_table(const lb_block *b)
{
    return table_at(&b->params[P_BREAK], &b->params[P_PITCH], b->u[I_X][0]);
}

static lb_status flight_program_init(lb_block *b)
{
    if (!b->restoring) {
        b->x[0] = 0.0;
        b->mode[0] = MODE_OFF;
    }
    return LB_OK;
}

/* At every major step: the turn starts at the first one at or after t_turn, from gamma_turn or
 * from the table's value there (so the command is continuous when gamma_turn is not given). */
static lb_status flight_program_event(lb_block *b)
{
    if (is_turn(b) && b->mode[0] == MODE_OFF && b->t >= b->params[P_T_TURN].v[0]) {
        const lb_param *g0 = &b->params[P_GAMMA_TURN];
        b->x[0] = lb_param_numel(g0) == 1 ? g0->v[0] : pitch_table(b);
        b->mode[0] = MODE_TURNING;
        b->x_changed = 1;
    }
    return LB_OK;
}

static lb_status flight_program_outputs(lb_block *b)
{
    b->y[O_THETA][0] = b->mode[0] == MODE_TURNING ? b->x[0] : pitch_table(b);
    b->y[O_PSI][0] = table_at(&b->params[P_BREAK], &b->params[P_YAW], b->u[I_X][0]);
    return LB_OK;
}

static lb_status flight_program_derivatives(lb_block *b)
{
    double v = fmax(b->u[I_V][0], b->params[P_V_MIN].v[0]);
    /* The velocity turns under gravity alone (no normal thrust or lift: alpha = 0). */
    b->dx[0] = b->mode[0] == MODE_TURNING ? -b->params[P_G].v[0] * cos(b->x[0]) / v : 0.0;
    return LB_OK;
}

static double flight_program_next_event(const lb_block *b, double t)
{
    double at = b->params[P_T_TURN].v[0];
    return is_turn(b) && at > t ? at : INFINITY;
}

static const lb_ext_time_events flight_program_events = {sizeof flight_program_events,
                                                         flight_program_next_event};

static const char *const flight_program_example_params[] = {"breakpoints", "[0 10 100]", "pitch",
                                                            "[1.5708 1.5 0.8]"};
static const lb_ext_example flight_program_example = {sizeof flight_program_example,
                                                      flight_program_example_params, 2};

static const void *flight_program_extension(const char *name)
{
    if (strcmp(name, LB_EXT_TIME_EVENTS) == 0) {
        return &flight_program_events;
    }
    if (strcmp(name, LB_EXT_EXAMPLE) == 0) {
        return &flight_program_example;
    }
    return NULL;
}

static const lb_port_decl flight_program_in[] = {
    {"x", "The tables' independent variable: time (a Clock), airspeed (m/s) or altitude (m), "
          "whatever the breakpoints are in."},
    {"V", "Airspeed (m/s) for the gravity turn's rate -g cos(gamma)/V; not read in mode "
          "'table' (connect any scalar)."},
};
static const lb_port_decl flight_program_out[] = {
    {"theta_c", "Pitch attitude command (rad, nose-up from the horizontal x_e axis)."},
    {"psi_c", "Yaw attitude command (rad, about z_e, nose right)."},
};

static const lb_param_decl flight_program_params[] = {
    {"breakpoints", LB_PARAM_REAL, NULL,
     "Values of the input x at which the programs are given: strictly increasing."},
    {"pitch", LB_PARAM_REAL, NULL, "Pitch program (rad) at the breakpoints."},
    {"yaw", LB_PARAM_REAL, "0", "Yaw program (rad) at the breakpoints, or a constant."},
    {"mode", LB_PARAM_STRING, "table",
     "'table': both commands from the tables; 'gravity_turn': the pitch command follows the "
     "gravity turn from t_turn on."},
    {"t_turn", LB_PARAM_REAL, "0", "Time the gravity turn starts (s), mode 'gravity_turn'."},
    {"gamma_turn", LB_PARAM_REAL, "",
     "Flight-path angle at t_turn (rad); not given: the pitch table's value then."},
    {"g", LB_PARAM_REAL, "9.80665", "Gravity (m/s^2) in the turn rate."},
    {"V_min", LB_PARAM_REAL, "1",
     "Speed (m/s) below which the turn rate uses V_min (the rate is singular at V = 0)."},
};

const lb_block_type lb_block_FlightProgram = {
    LB_BLOCK_TYPE_HEADER,
    .name = "FlightProgram",
    .version = 1,
    .doc = "The flight program (paper §2.9): pitch and yaw attitude commands theta_c, psi_c as "
           "tables over an input x (time, airspeed or altitude), linear between breakpoints "
           "and held at the end values. Mode 'gravity_turn': from the time t_turn on (a time "
           "event) theta_c is the flight-path angle gamma of a gravity turn, gamma' = -g "
           "cos(gamma)/max(V, V_min), started from gamma_turn or the pitch table's value at "
           "t_turn. docs/physics/flight-program.md.",
    .inputs = flight_program_in,
    .n_inputs = N_INPUTS,
    .outputs = flight_program_out,
    .n_outputs = N_OUTPUTS,
    .params = flight_program_params,
    .n_params = N_PARAMS,
    .setup = flight_program_setup,
    .init = flight_program_init,
    .output = flight_program_outputs,
    .derivatives = flight_program_derivatives,
    .event = flight_program_event,
    .extension = flight_program_extension,
};
