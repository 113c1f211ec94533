/*
 * Atmosphere: the U.S. Standard Atmosphere 1976 (NOAA/NASA/USAF, NOAA-S/T 76-1562) from -5 km to
 * 86 km geometric altitude: density, pressure, temperature and speed of sound. The seven
 * layers of linear molecular-scale temperature in geopotential altitude (Table 4 of the
 * standard), the hydrostatic pressure formulas (eqs. 33a/33b) with base pressures chained from
 * sea level, the molecular-weight ratio of Table 8 between 80 and 86 km for the kinetic
 * temperature. Physics and validation: docs/physics/atmosphere.md.
 */
#include "blocks/aero/aero.h"
#include "limber/blockutil.h"

#include <math.h>
#include <string.h>

enum { P_ALTITUDE = 0 };

/* Defining constants of the 1976 standard (Table 2 and section 1.2). */
#define G0 9.80665        /* m/s^2, sea-level gravity, also the geopotential unit */
#define RSTAR 8.31432     /* J/(mol K), the standard's gas constant (not CODATA) */
#define M0 28.9644e-3     /* kg/mol, sea-level mean molecular weight */
#define R_EARTH 6356766.0 /* m, the effective Earth radius r0 for geopotential */
#define GAMMA 1.4         /* ratio of specific heats */
#define P_SEA 101325.0    /* Pa */
#define T_SEA 288.15      /* K */
#define N_LAYERS 7

/* Layer bases in geopotential metres and lapse rates in K per geopotential metre (Table 4). */
static const double layer_H[N_LAYERS + 1] = {0.0,     11000.0, 20000.0, 32000.0,
                                             47000.0, 51000.0, 71000.0, 84852.0};
static const double layer_L[N_LAYERS] = {-0.0065, 0.0, 0.001, 0.0028, 0.0, -0.0028, -0.002};

/* Table 8: M/M0 at geometric altitudes 80.0, 80.5, ..., 86.0 km. Below 80 km it is 1. */
static const double mratio[13] = {1.000000, 0.999996, 0.999989, 0.999971, 0.999941,
                                  0.999909, 0.999870, 0.999829, 0.999786, 0.999741,
                                  0.999694, 0.999641, 0.999579};

typedef struct atmo_work {
    int geopotential;        /* 1 when the input is geopotential altitude */
    double Tb[N_LAYERS + 1]; /* molecular-scale temperature at each base, K */
    double Pb[N_LAYERS + 1]; /* pressure at each base, Pa */
} atmo_work;

static const double hydro = G0 * M0 / RSTAR; /* g0 M0 / R*, K/m */

/* Pressure at geopotential altitude H inside the layer with base index k (eqs. 33a, 33b). */
static double layer_pressure(const atmo_work *w, int k, double H)
{
    double dH = H - layer_H[k];
    if (layer_L[k] == 0.0) {
        return w->Pb[k] * exp(-hydro * dH / w->Tb[k]);
    }
    return w->Pb[k] * pow(w->Tb[k] / (w->Tb[k] + layer_L[k] * dH), hydro / layer_L[k]);
}

static void atmo_tables(atmo_work *w)
{
    w->Tb[0] = T_SEA;
    w->Pb[0] = P_SEA;
    for (int k = 0; k < N_LAYERS; k++) {
        double dH = layer_H[k + 1] - layer_H[k];
        w->Tb[k + 1] = w->Tb[k] + layer_L[k] * dH;
        w->Pb[k + 1] = layer_pressure(w, k, layer_H[k + 1]);
    }
}

typedef struct atmo_state {
    double rho, p, T, a;
} atmo_state;

/* The atmosphere at altitude h (geometric or geopotential as w says). */
static atmo_state atmo_eval(const atmo_work *w, double h)
{
    atmo_state out;
    double H = w->geopotential ? h : R_EARTH * h / (R_EARTH + h);
    double Z = w->geopotential ? R_EARTH * h / (R_EARTH - h) : h;
    double TM, ratio = 1.0;
    int k = 0;
    /* The last layer continues isothermally above 86 km (documented extrapolation). */
    while (k < N_LAYERS && H >= layer_H[k + 1]) {
        k++;
    }
    if (k == N_LAYERS) {
        TM = w->Tb[N_LAYERS];
        out.p = w->Pb[N_LAYERS] * exp(-hydro * (H - layer_H[N_LAYERS]) / TM);
    } else {
        TM = w->Tb[k] + layer_L[k] * (H - layer_H[k]);
        out.p = layer_pressure(w, k, H);
    }
    /* Table 8 is given in geometric altitude, linear interpolation as the standard says. */
    if (Z > 80000.0) {
        double pos = (Z - 80000.0) / 500.0;
        int i = pos >= 12.0 ? 11 : (int)pos;
        double f = pos >= 12.0 ? 1.0 : pos - i;
        ratio = mratio[i] + f * (mratio[i + 1] - mratio[i]);
    }
    out.rho = out.p * M0 / (RSTAR * TM);
    out.T = TM * ratio;
    out.a = sqrt(GAMMA * RSTAR * TM / M0);
    return out;
}

static int altitude_kind(const char *s)
{
    if (strcmp(s, "geometric") == 0) {
        return 0;
    }
    if (strcmp(s, "geopotential") == 0) {
        return 1;
    }
    return -1;
}

static lb_status atmosphere_setup(lb_setup *s)
{
    if (altitude_kind(s->params[P_ALTITUDE].str) < 0) {
        return lb_block_fail(s->host,
                             "parameter 'altitude' must be \"geometric\" or \"geopotential\", "
                             "got \"%s\"",
                             s->params[P_ALTITUDE].str);
    }
    for (int o = 0; o < 4; o++) {
        s->out_width[o] = s->in_width[0];
    }
    s->work_size = sizeof(atmo_work);
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status atmosphere_init(lb_block *b)
{
    atmo_work *w = b->work;
    w->geopotential = altitude_kind(b->params[P_ALTITUDE].str);
    atmo_tables(w);
    return LB_OK;
}

static lb_status atmosphere_outputs(lb_block *b)
{
    const atmo_work *w = b->work;
    for (int i = 0; i < b->in_width[0]; i++) {
        atmo_state a = atmo_eval(w, b->u[0][i]);
        b->y[0][i] = a.rho;
        b->y[1][i] = a.p;
        b->y[2][i] = a.T;
        b->y[3][i] = a.a;
    }
    return LB_OK;
}

static const lb_port_decl atmosphere_in[] = {
    {"h", "Altitude, m (geometric by default; see 'altitude'). Any width: elementwise."},
};
static const lb_port_decl atmosphere_out[] = {
    {"rho", "Density, kg/m^3."},
    {"p", "Static pressure, Pa."},
    {"T", "Kinetic temperature, K."},
    {"a", "Speed of sound, m/s."},
};
static const lb_param_decl atmosphere_params[] = {
    {"altitude", LB_PARAM_STRING, "geometric",
     "\"geometric\" (height above sea level, the default) or \"geopotential\" (the standard's "
     "H = r0 Z / (r0 + Z), r0 = 6356766 m)."},
};

const lb_block_type lb_block_Atmosphere = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Atmosphere",
    .version = 1,
    .doc = "U.S. Standard Atmosphere 1976, -5 to 86 km: density, pressure, kinetic temperature "
           "and speed of sound at altitude h (geometric by default, or geopotential). Seven "
           "layers of linear molecular-scale temperature (Table 4 of the standard), hydrostatic "
           "pressure, rho = p M0 / (R* T_M), a = sqrt(1.4 R* T_M / M0); T = T_M M/M0 with Table 8 "
           "between 80 and 86 km. Above 86 km the last layer is continued isothermally (an "
           "extrapolation, not the standard). See docs/physics/atmosphere.md.",
    .inputs = atmosphere_in,
    .n_inputs = 1,
    .outputs = atmosphere_out,
    .n_outputs = 4,
    .params = atmosphere_params,
    .n_params = 1,
    .setup = atmosphere_setup,
    .init = atmosphere_init,
    .output = atmosphere_outputs,
};
