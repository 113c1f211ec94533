/*
 * MassPropertiesTable: mass, CG station, inertia (and tank fill depths) as tables over time,
 * linearly interpolated, with their rates, the slopes of the pieces
 * (docs/physics/variable-mass.md). The outputs carry the names of MassProperties', so either feeds
 * RigidBody6DOFVariableMass.
 *
 * The breakpoints are time events: no solver step straddles a change of slope, and the piece of
 * a step comes from its start (t_major), so the rates are constant within every step and the
 * values are exactly the piece's line. The search is the core library's (blocks/core), the one
 * TimeTable uses.
 */
#include "blocks/aero/aero.h"
#include "blocks/core/core.h"
#include "blocks/core/time_events.h"
#include "limber/blockutil.h"
#include "limber/extensions.h"

#include <string.h>

enum { P_TIMES = 0, P_M, P_XCG, P_I, P_H, N_PARAMS };
enum { Y_M = 0, Y_MDOT, Y_XCG, Y_XCGDOT, Y_I, Y_IDOT, Y_H, N_OUT };

/* Columns of the inertia table: 9 (row-major tensors) or 3 (principal Ixx Iyy Izz). */
static int inertia_cols(const lb_param *I, int n)
{
    return I->rows == n && (I->cols == 9 || I->cols == 3) ? I->cols : 0;
}

static lb_status mpt_setup(lb_setup *s)
{
    const lb_param *p = s->params;
    int n, kh;
    if (lb_setup_check_increasing(s, P_TIMES) != LB_OK) {
        return LB_ERROR;
    }
    n = lb_param_numel(&p[P_TIMES]);
    for (int q = P_M; q <= P_XCG; q++) {
        if (!lb_param_is_vector(&p[q]) || lb_param_numel(&p[q]) != n) {
            return lb_block_fail(s->host,
                                 "parameter '%s' must be a vector of %d values, one per "
                                 "time",
                                 lb_setup_param_name(s, q), n);
        }
    }
    for (int k = 0; k < n; k++) {
        if (!(p[P_M].v[k] > 0.0) || !isfinite(p[P_M].v[k]) || !isfinite(p[P_XCG].v[k])) {
            return lb_block_fail(s->host, "row %d: 'm' must be positive and finite, 'x_cg' finite",
                                 k + 1);
        }
    }
    if (inertia_cols(&p[P_I], n) == 0) {
        return lb_block_fail(s->host,
                             "parameter 'I' must be a %d x 9 (row-major tensors) or %d x 3 "
                             "(principal moments) matrix, one row per time; got %d x %d",
                             n, n, p[P_I].rows, p[P_I].cols);
    }
    kh = lb_param_numel(&p[P_H]);
    if (kh > 0 && p[P_H].rows != n) {
        return lb_block_fail(s->host,
                             "parameter 'h' must have one row per time (%d), one column per "
                             "tank; got %d x %d",
                             n, p[P_H].rows, p[P_H].cols);
    }
    static const int width[N_OUT] = {1, 1, 1, 1, 9, 9, 0};
    for (int o = 0; o < N_OUT; o++) {
        s->out_width[o] = width[o] ? width[o] : (kh > 0 ? p[P_H].cols : 1);
    }
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

/* The piece of the step that starts at t_major: k (and the slopes' factor 1/dt, 0 outside the
 * table, where the values are held). */
static int piece(const lb_block *b, double *inv_dt)
{
    const lb_param *times = &b->params[P_TIMES];
    const double *x = times->v;
    int n = lb_param_numel(times), k;
    double frac;
    *inv_dt = 0.0;
    if (b->t_major < x[0]) {
        return 0;
    }
    if (b->t_major >= x[n - 1]) {
        return n - 1;
    }
    k = lb__core_locate(x, n, b->t_major, &frac);
    *inv_dt = 1.0 / (x[k + 1] - x[k]);
    return k;
}

/* Value and rate of column col (stride values a row) on piece k at time t. */
static void line(const lb_block *b, const double *v, int stride, int col, int k, double inv_dt,
                 double *val, double *rate)
{
    const double t0 = b->params[P_TIMES].v[k], a = v[k * stride + col];
    if (inv_dt == 0.0) {
        *val = a;
        *rate = 0.0;
        return;
    }
    *rate = (v[(k + 1) * stride + col] - a) * inv_dt;
    *val = a + *rate * (b->t - t0);
}

static lb_status mpt_outputs(lb_block *b)
{
    const lb_param *p = b->params;
    double inv_dt, rate;
    int k = piece(b, &inv_dt), ci = p[P_I].cols;
    line(b, p[P_M].v, 1, 0, k, inv_dt, &b->y[Y_M][0], &b->y[Y_MDOT][0]);
    line(b, p[P_XCG].v, 1, 0, k, inv_dt, &b->y[Y_XCG][0], &b->y[Y_XCGDOT][0]);
    if (ci == 9) {
        for (int j = 0; j < 9; j++) {
            line(b, p[P_I].v, 9, j, k, inv_dt, &b->y[Y_I][j], &b->y[Y_IDOT][j]);
        }
    } else {
        memset(b->y[Y_I], 0, 9 * sizeof(double));
        memset(b->y[Y_IDOT], 0, 9 * sizeof(double));
        for (int j = 0; j < 3; j++) {
            line(b, p[P_I].v, 3, j, k, inv_dt, &b->y[Y_I][4 * j], &b->y[Y_IDOT][4 * j]);
        }
    }
    if (lb_param_numel(&p[P_H]) == 0) {
        b->y[Y_H][0] = 0.0;
        return LB_OK;
    }
    for (int j = 0; j < p[P_H].cols; j++) {
        line(b, p[P_H].v, p[P_H].cols, j, k, inv_dt, &b->y[Y_H][j], &rate);
    }
    return LB_OK;
}

static double mpt_next_event(const lb_block *b, double t)
{
    const lb_param *times = &b->params[P_TIMES];
    return lb__core_next_sorted(times->v, lb_param_numel(times), t);
}

static const lb_ext_time_events mpt_events = {sizeof mpt_events, mpt_next_event};

static const char *const mpt_example_params[] = {
    "times", "[0 10 20]",      "m", "[5000 4000 3500]",
    "x_cg",  "[12 11.5 11.2]", "I", "[500 9e4 9e4; 450 8e4 8e4; 420 7.5e4 7.5e4]",
};

static const lb_ext_example mpt_example = {sizeof(lb_ext_example), mpt_example_params, 4};

static const void *mpt_extension(const char *name)
{
    if (strcmp(name, LB_EXT_TIME_EVENTS) == 0) {
        return &mpt_events;
    }
    return strcmp(name, LB_EXT_EXAMPLE) == 0 ? &mpt_example : NULL;
}

static const lb_port_decl mpt_out[] = {
    {"m", "Mass (kg), interpolated in t."},
    {"mdot", "dm/dt (kg/s): the slope of the current piece (0 outside the table)."},
    {"x_cg", "CG station (m from the nose, positive aft)."},
    {"x_cg_dot", "dx_cg/dt (m/s)."},
    {"I", "Inertia tensor about the CG in body axes, 9 values row-major (kg m^2)."},
    {"I_dot", "dI/dt, 9 values row-major (kg m^2/s)."},
    {"h", "Fill depth of each tank (m), a row of parameter h; a single 0 when h is not given."},
};

static const lb_param_decl mpt_params[] = {
    {"times", LB_PARAM_REAL, NULL, "Times (s): a strictly increasing vector of n values."},
    {"m", LB_PARAM_REAL, NULL, "Mass at each time (kg), n values."},
    {"x_cg", LB_PARAM_REAL, NULL, "CG station at each time (m from the nose), n values."},
    {"I", LB_PARAM_REAL, NULL,
     "Inertia about the CG at each time: n x 9 (row-major tensors) or n x 3 (Ixx Iyy Izz), "
     "kg m^2."},
    {"h", LB_PARAM_REAL, "", "Tank fill depths at each time (m): n x K, optional."},
};

const lb_block_type lb_block_MassPropertiesTable = {
    LB_BLOCK_TYPE_HEADER,
    .name = "MassPropertiesTable",
    .version = 1,
    .doc = "Mass, CG station, inertia about the CG (n x 9 or principal n x 3) and optional tank "
           "fill depths as tables over time, linearly interpolated and held beyond the ends, "
           "with their rates (the pieces' slopes); the times are time events. Outputs named as "
           "MassProperties', for RigidBody6DOFVariableMass. See docs/physics/variable-mass.md.",
    .n_inputs = 0,
    .outputs = mpt_out,
    .n_outputs = N_OUT,
    .params = mpt_params,
    .n_params = N_PARAMS,
    .setup = mpt_setup,
    .output = mpt_outputs,
    .extension = mpt_extension,
};
