/*
 * FlexBeam: the elastic line of paper eq. (3), Delta M q'' + Delta Xi q' + q = Delta f, as N lumped
 * masses on the centerline, solved in modal coordinates (docs/physics/flex-beam.md). Everything
 * expensive (influence coefficients, inertia relief, eigen decomposition, mode-shape splines) is
 * done once in init into work memory; the hot path is a modal state-space update.
 */
#include "blocks/aero/aero.h"
#include "blocks/aero/beam_model.h"
#include "limber/blockutil.h"
#include "limber/extensions.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum {
    P_STATIONS = 0,
    P_MASSES,
    P_MU,
    P_COMPLIANCE,
    P_EI,
    P_BOUNDARY,
    P_MODES,
    P_DAMPING_C,
    P_MODAL_DAMPING,
    P_LOAD_STATIONS,
    P_SENSOR_STATIONS,
    P_ETA0,
    P_ETA_DOT0,
    N_PARAMS
};

enum {
    O_W = 0,
    O_W_DOT,
    O_SLOPE,
    O_SLOPE_RATE,
    O_W_S,
    O_W_DOT_S,
    O_SLOPE_S,
    O_SLOPE_RATE_S,
    O_W_DDOT_S,
    O_ETA,
    O_OMEGA,
    N_OUTPUTS
};

/* Sizes fixed by setup; the arrays follow the header in work memory (offsets in flex_arrays). */
typedef struct flex_work {
    int N, L, S, n; /* stations, point loads, sensor stations, modes kept */
    double data[];
} flex_work;

typedef struct flex_arrays {
    double *omega, *two_zw, *w2; /* n each: omega_n, 2 zeta_n omega_n, omega_n^2 */
    double *phi, *dphi;          /* N x n: mode shapes and slopes at the stations */
    double *phi_s, *dphi_s;      /* S x n: at the sensor stations */
    double *B;                   /* n x (N + L): modal participation of each load input */
} flex_arrays;

static size_t flex_doubles(int N, int L, int S, int n)
{
    return (size_t)n * (3 + 2 * (size_t)N + 2 * (size_t)S + (size_t)(N + L));
}

static flex_arrays flex_map(flex_work *w)
{
    flex_arrays a;
    double *p = w->data;
    size_t n = (size_t)w->n;
    a.omega = p;
    a.two_zw = p + n;
    a.w2 = p + 2 * n;
    a.phi = p + 3 * n;
    a.dphi = a.phi + (size_t)w->N * n;
    a.phi_s = a.dphi + (size_t)w->N * n;
    a.dphi_s = a.phi_s + (size_t)w->S * n;
    a.B = a.dphi_s + (size_t)w->S * n;
    return a;
}

static int numel(const lb_param *p)
{
    return p->rows * p->cols;
}

static int is_clamped(const lb_param *params)
{
    return strcmp(params[P_BOUNDARY].str, "clamped") == 0;
}

/* ---- setup ------------------------------------------------------------------------------- */

static lb_status check_positive_vector(const lb_setup *s, int index, int N)
{
    const lb_param *p = &s->params[index];
    if (!lb_param_is_vector(p) || numel(p) != N) {
        return lb_block_fail(s->host,
                             "parameter '%s' must be a vector of %d values (one per station)",
                             s->type->params[index].name, N);
    }
    for (int i = 0; i < N; i++) {
        if (!(p->v[i] > 0.0) || !isfinite(p->v[i])) {
            return lb_block_fail(s->host, "parameter '%s' must be positive and finite",
                                 s->type->params[index].name);
        }
    }
    return LB_OK;
}

/* Exactly one of two alternative parameters is given. */
static lb_status one_of(const lb_setup *s, int a, int b)
{
    int ga = numel(&s->params[a]) > 0, gb = numel(&s->params[b]) > 0;
    if (ga == gb) {
        return lb_block_fail(s->host, "give exactly one of the parameters '%s' and '%s'",
                             s->type->params[a].name, s->type->params[b].name);
    }
    return LB_OK;
}

static lb_status check_stiffness(const lb_setup *s, int N)
{
    const lb_param *c = &s->params[P_COMPLIANCE];
    if (one_of(s, P_COMPLIANCE, P_EI) != LB_OK) {
        return LB_ERROR;
    }
    if (numel(c) == 0) {
        return check_positive_vector(s, P_EI, N);
    }
    if (c->rows != N || c->cols != N) {
        return lb_block_fail(s->host, "parameter 'compliance' must be %d x %d, got %d x %d", N, N,
                             c->rows, c->cols);
    }
    for (int i = 0; i < N; i++) {
        for (int j = 0; j < N; j++) {
            if (!isfinite(c->v[i * N + j]) ||
                fabs(c->v[i * N + j] - c->v[j * N + i]) > 1e-9 * (fabs(c->v[i * N + j]) + 1e-300)) {
                return lb_block_fail(s->host,
                                     "parameter 'compliance' must be finite and symmetric");
            }
        }
    }
    return LB_OK;
}

/* The elastic modes the model has (free–free: N - 2; clamped: the stations free to move). */
static int available_modes(const lb_setup *s, int N)
{
    if (!is_clamped(s->params)) {
        return N - 2;
    }
    if (numel(&s->params[P_COMPLIANCE]) > 0) {
        return lb__aero_beam_mobile(N, s->params[P_COMPLIANCE].v);
    }
    return N - 1;
}

static lb_status check_damping(const lb_setup *s, int n)
{
    const lb_param *c = &s->params[P_DAMPING_C], *z = &s->params[P_MODAL_DAMPING];
    if (numel(c) > 0 && numel(z) > 0) {
        return lb_block_fail(s->host, "give at most one of 'damping_c' and 'modal_damping'");
    }
    if (numel(c) > 0 && (numel(c) != 1 || !(c->v[0] >= 0.0))) {
        return lb_block_fail(s->host, "parameter 'damping_c' must be a scalar >= 0 (seconds)");
    }
    if (numel(z) > 0) {
        if (numel(z) != 1 && (!lb_param_is_vector(z) || numel(z) < n)) {
            return lb_block_fail(s->host,
                                 "parameter 'modal_damping' must be a scalar or have at least %d "
                                 "values (one per mode kept)",
                                 n);
        }
        for (int k = 0; k < numel(z); k++) {
            if (!(z->v[k] >= 0.0) || !isfinite(z->v[k])) {
                return lb_block_fail(s->host, "parameter 'modal_damping' must be >= 0");
            }
        }
    }
    return LB_OK;
}

static lb_status check_station_list(const lb_setup *s, int index, int inside, const double *st,
                                    int N)
{
    const lb_param *p = &s->params[index];
    if (numel(p) == 0) {
        return LB_OK;
    }
    if (!lb_param_is_vector(p)) {
        return lb_block_fail(s->host, "parameter '%s' must be a vector of stations",
                             s->type->params[index].name);
    }
    for (int i = 0; i < numel(p); i++) {
        if (!isfinite(p->v[i]) || (inside && (p->v[i] < st[0] || p->v[i] > st[N - 1]))) {
            return lb_block_fail(s->host, "parameter '%s': station %g is outside the beam [%g, %g]",
                                 s->type->params[index].name, p->v[i], st[0], st[N - 1]);
        }
    }
    return LB_OK;
}

static lb_status check_model(const lb_setup *s, int *N, int *n)
{
    const lb_param *st = &s->params[P_STATIONS];
    const char *bc = s->params[P_BOUNDARY].str;
    int avail, modes;
    if (lb_setup_check_increasing(s, P_STATIONS) != LB_OK) {
        return LB_ERROR;
    }
    *N = numel(st);
    if (strcmp(bc, "free") != 0 && strcmp(bc, "clamped") != 0) {
        return lb_block_fail(
            s->host, "parameter 'boundary' must be \"free\" or \"clamped\", got \"%s\"", bc);
    }
    if (*N < 3) {
        return lb_block_fail(s->host, "FlexBeam needs at least 3 stations, got %d", *N);
    }
    if (one_of(s, P_MASSES, P_MU) != LB_OK ||
        check_positive_vector(s, numel(&s->params[P_MASSES]) > 0 ? P_MASSES : P_MU, *N) != LB_OK ||
        check_stiffness(s, *N) != LB_OK || lb_setup_int_param(s, P_MODES, 0, &modes) != LB_OK) {
        return LB_ERROR;
    }
    avail = available_modes(s, *N);
    if (modes > avail || avail < 1) {
        return lb_block_fail(s->host, "parameter 'modes' = %d but the model has %d elastic modes",
                             modes, avail);
    }
    *n = modes > 0 ? modes : avail;
    if (check_damping(s, *n) != LB_OK ||
        check_station_list(s, P_LOAD_STATIONS, 1, st->v, *N) != LB_OK ||
        check_station_list(s, P_SENSOR_STATIONS, 0, st->v, *N) != LB_OK ||
        lb_setup_check_bcast(s, P_ETA0, *n) != LB_OK ||
        lb_setup_check_bcast(s, P_ETA_DOT0, *n) != LB_OK) {
        return LB_ERROR;
    }
    return LB_OK;
}

static lb_status flex_setup(lb_setup *s)
{
    int N = 0, n = 0, L = numel(&s->params[P_LOAD_STATIONS]);
    int S = numel(&s->params[P_SENSOR_STATIONS]);
    int S1 = S > 0 ? S : 1;
    const int widths[N_OUTPUTS] = {0, 0, 0, 0, S1, S1, S1, S1, S1, 0, 0};
    if (check_model(s, &N, &n) != LB_OK) {
        return LB_ERROR;
    }
    for (int o = 0; o < N_OUTPUTS; o++) {
        s->out_width[o] = o < O_W_S ? N : (o >= O_ETA ? n : widths[o]);
        /* Only the acceleration depends on the load in the same instant. */
        s->feedthrough[o * s->in_cap] = (unsigned char)(o == O_W_DDOT_S);
    }
    if (s->final && s->in_width[0] != N + L) {
        s->in_width[0] = N + L;
    }
    s->n_cstates = 2 * n;
    s->work_size = sizeof(flex_work) + flex_doubles(N, L, S, n) * sizeof(double);
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

/* ---- init: the model -------------------------------------------------------------------- */

/* Lumped masses and the compliance the modes come from (free–free: inertia-relieved). */
static lb_status build_compliance(const lb_block *b, int N, double *m, double *G)
{
    const lb_param *p = b->params;
    const double *st = p[P_STATIONS].v;
    if (numel(&p[P_MASSES]) > 0) {
        memcpy(m, p[P_MASSES].v, (size_t)N * sizeof *m);
    } else {
        lb__aero_beam_lump(N, st, p[P_MU].v, m);
    }
    if (numel(&p[P_COMPLIANCE]) > 0) {
        memcpy(G, p[P_COMPLIANCE].v, (size_t)N * (size_t)N * sizeof *G);
    } else {
        lb__aero_beam_clamped(N, st, p[P_EI].v, G);
    }
    return is_clamped(p) ? LB_OK : lb__aero_beam_relieve(b->host, N, st, m, G, G);
}

static void set_damping(const lb_block *b, flex_arrays *a, int n)
{
    const lb_param *c = &b->params[P_DAMPING_C], *z = &b->params[P_MODAL_DAMPING];
    for (int k = 0; k < n; k++) {
        /* Xi = c K gives phi^T Xi phi = c omega^2, i.e. zeta_n = c omega_n / 2. */
        double zeta = numel(z) > 0 ? lb_param_bcast(z, k) : 0.0;
        double two_zw =
            numel(c) > 0 ? c->v[0] * a->omega[k] * a->omega[k] : 2.0 * zeta * a->omega[k];
        a->two_zw[k] = two_zw;
        a->w2[k] = a->omega[k] * a->omega[k];
    }
}

/* Slopes at the stations and shapes at the sensor stations, by a cubic spline through each mode. */
static lb_status interpolate_modes(const lb_block *b, const flex_work *w, flex_arrays *a)
{
    const double *st = b->params[P_STATIONS].v, *xs = b->params[P_SENSOR_STATIONS].v;
    int N = w->N, S = w->S, n = w->n, clamped = is_clamped(b->params);
    double *buf = lb_host_alloc(b->host, (size_t)(3 * N + 2 * S + 1) * sizeof *buf);
    lb_status st_rc = LB_OK;
    if (!buf) {
        return LB_ERR_NOMEM;
    }
    double *y = buf, *dy = buf + N, *v = buf + 2 * N, *dv = v + S;
    for (int k = 0; k < n && st_rc == LB_OK; k++) {
        for (int i = 0; i < N; i++) {
            y[i] = a->phi[i * n + k];
        }
        st_rc = lb__aero_beam_spline(b->host, N, st, y, clamped, N, st, NULL, dy);
        if (st_rc == LB_OK && S > 0) {
            st_rc = lb__aero_beam_spline(b->host, N, st, y, clamped, S, xs, v, dv);
        }
        for (int i = 0; i < N; i++) {
            a->dphi[i * n + k] = dy[i];
        }
        for (int i = 0; i < S; i++) {
            a->phi_s[i * n + k] = v[i];
            a->dphi_s[i * n + k] = dv[i];
        }
    }
    lb_host_free(b->host, buf);
    return st_rc;
}

/* B = Phi^T T: the nodal loads directly, the point loads shared between the two stations around
 * them by linear shape functions. */
static void participation(const lb_block *b, const flex_work *w, flex_arrays *a)
{
    const double *st = b->params[P_STATIONS].v, *xl = b->params[P_LOAD_STATIONS].v;
    int N = w->N, n = w->n, nf = w->N + w->L;
    for (int k = 0; k < n; k++) {
        for (int j = 0; j < N; j++) {
            a->B[k * nf + j] = a->phi[j * n + k];
        }
        for (int p = 0; p < w->L; p++) {
            double frac;
            int j = lb__aero_beam_share(N, st, xl[p], &frac);
            double v = (1.0 - frac) * a->phi[j * n + k];
            if (frac > 0.0) {
                v += frac * a->phi[(j + 1) * n + k];
            }
            a->B[k * nf + N + p] = v;
        }
    }
}

static lb_status flex_init(lb_block *b)
{
    flex_work *w = b->work;
    int N = numel(&b->params[P_STATIONS]), n = b->n_x / 2, n_el = 0;
    flex_arrays a;
    lb_status rc = LB_ERR_NOMEM;
    double *m = lb_host_alloc(b->host, (size_t)N * sizeof *m);
    double *G = lb_host_alloc(b->host, (size_t)N * (size_t)N * sizeof *G);
    w->N = N;
    w->L = numel(&b->params[P_LOAD_STATIONS]);
    w->S = numel(&b->params[P_SENSOR_STATIONS]);
    w->n = n;
    a = flex_map(w);
    if (!m || !G) {
        goto fail;
    }
    rc = build_compliance(b, N, m, G);
    if (rc != LB_OK) {
        goto fail;
    }
    rc = lb__aero_beam_modes(b->host, N, m, G, n, a.omega, a.phi, &n_el);
    if (rc == LB_OK && n_el < n) {
        b->host->log(b->host->data, LB_LOG_ERROR,
                     "the compliance has %d elastic modes, fewer than the %d required", n_el, n);
        rc = LB_ERROR;
    }
    if (rc != LB_OK) {
        goto fail;
    }
    set_damping(b, &a, n);
    participation(b, w, &a);
    rc = interpolate_modes(b, w, &a);
    if (rc != LB_OK) {
        goto fail;
    }
    if (!b->restoring) {
        for (int k = 0; k < n; k++) {
            b->x[k] = lb_param_bcast(&b->params[P_ETA0], k);
            b->x[n + k] = lb_param_bcast(&b->params[P_ETA_DOT0], k);
        }
    }
fail:
    lb_host_free(b->host, m);
    lb_host_free(b->host, G);
    return rc == LB_OK ? LB_OK : LB_ERROR;
}

/* ---- hot path ------------------------------------------------------------------------------- */

/* out[0..rows-1] = P q, P rows x n (row-major). */
static void modal_sum(double *out, int rows, const double *P, const double *q, int n)
{
    for (int i = 0; i < rows; i++) {
        double acc = 0.0;
        for (int k = 0; k < n; k++) {
            acc += P[i * n + k] * q[k];
        }
        out[i] = acc;
    }
}

/* Modal acceleration eta'' = B f - 2 zeta omega eta' - omega^2 eta, for mode k. */
static double modal_accel(const flex_work *w, const flex_arrays *a, const double *x,
                          const double *f, int k)
{
    int nf = w->N + w->L;
    const double *row = a->B + (size_t)k * (size_t)nf;
    double acc = 0.0;
    for (int j = 0; j < nf; j++) {
        acc += row[j] * f[j];
    }
    return acc - a->two_zw[k] * x[w->n + k] - a->w2[k] * x[k];
}

static lb_status flex_outputs(lb_block *b)
{
    flex_work *w = b->work;
    flex_arrays a = flex_map(w);
    int n = w->n, N = w->N, S = w->S;
    const double *eta = b->x, *eta_dot = b->x + n;
    modal_sum(b->y[O_W], N, a.phi, eta, n);
    modal_sum(b->y[O_W_DOT], N, a.phi, eta_dot, n);
    modal_sum(b->y[O_SLOPE], N, a.dphi, eta, n);
    modal_sum(b->y[O_SLOPE_RATE], N, a.dphi, eta_dot, n);
    if (S == 0) {
        for (int o = O_W_S; o <= O_W_DDOT_S; o++) {
            b->y[o][0] = 0.0;
        }
    } else {
        modal_sum(b->y[O_W_S], S, a.phi_s, eta, n);
        modal_sum(b->y[O_W_DOT_S], S, a.phi_s, eta_dot, n);
        modal_sum(b->y[O_SLOPE_S], S, a.dphi_s, eta, n);
        modal_sum(b->y[O_SLOPE_RATE_S], S, a.dphi_s, eta_dot, n);
        for (int i = 0; i < S; i++) {
            double acc = 0.0;
            for (int k = 0; k < n; k++) {
                acc += a.phi_s[i * n + k] * modal_accel(w, &a, b->x, b->u[0], k);
            }
            b->y[O_W_DDOT_S][i] = acc;
        }
    }
    memcpy(b->y[O_ETA], eta, (size_t)n * sizeof *eta);
    memcpy(b->y[O_OMEGA], a.omega, (size_t)n * sizeof *eta);
    return LB_OK;
}

static lb_status flex_derivatives(lb_block *b)
{
    flex_work *w = b->work;
    flex_arrays a = flex_map(w);
    int n = w->n;
    for (int k = 0; k < n; k++) {
        b->dx[k] = b->x[n + k];
        b->dx[n + k] = modal_accel(w, &a, b->x, b->u[0], k);
    }
    return LB_OK;
}

/* ---- descriptor ----------------------------------------------------------------------------- */

static const lb_port_decl flex_in[] = {
    {"f", "Lateral loads (N, positive along body +z; along +y for a yaw-plane instance): N nodal "
          "loads at the stations, then one point load per entry of load_stations (width N + L)."},
};

static const lb_port_decl flex_out[] = {
    {"w", "Elastic displacement at each station (m, +z; +y for a yaw-plane instance)."},
    {"w_dot", "Elastic velocity at each station (m/s)."},
    {"slope", "Slope dw/ds at each station (rad; the local nose-up rotation; in a yaw-plane "
              "instance dv/ds turns the centerline nose-left)."},
    {"slope_rate", "Slope rate at each station (rad/s)."},
    {"w_s", "Displacement at each sensor station (m), from the splined mode shapes."},
    {"w_dot_s", "Velocity at each sensor station (m/s)."},
    {"slope_s", "Slope at each sensor station (rad)."},
    {"slope_rate_s", "Slope rate at each sensor station (rad/s)."},
    {"w_ddot_s", "Elastic acceleration at each sensor station (m/s^2); depends on f directly."},
    {"eta", "Modal coordinates (mass-normalized, kg^0.5 m)."},
    {"omega", "Natural frequencies of the modes kept (rad/s), ascending."},
};

static const lb_param_decl flex_params[] = {
    {"stations", LB_PARAM_REAL, NULL,
     "Stations of the lumped masses (m from the nose, positive aft), strictly increasing; the "
     "beam spans the first to the last."},
    {"masses", LB_PARAM_REAL, "", "Lumped masses (kg), one per station (or give mass_per_length)."},
    {"mass_per_length", LB_PARAM_REAL, "",
     "Mass per length (kg/m) at each station, linear in between; lumped onto the stations."},
    {"compliance", LB_PARAM_REAL, "",
     "Compliance (influence-coefficient) matrix Delta, N x N (m/N), symmetric (or give EI)."},
    {"EI", LB_PARAM_REAL, "",
     "Bending stiffness (N m^2) at each station, linear in between; the exact influence "
     "coefficients are built from it."},
    {"boundary", LB_PARAM_STRING, "free",
     "\"free\": free–free with inertia relief (a free vehicle); \"clamped\": the compliance is "
     "used "
     "as given (EI: a cantilever clamped at the first station)."},
    {"modes", LB_PARAM_REAL, "0", "Elastic modes kept; 0 keeps them all (the full lumped model)."},
    {"damping_c", LB_PARAM_REAL, "",
     "Stiffness-proportional damping Xi = c K (s): zeta_n = c omega_n / 2."},
    {"modal_damping", LB_PARAM_REAL, "",
     "Modal damping ratios: a scalar for every mode, or one per mode."},
    {"load_stations", LB_PARAM_REAL, "", "Stations of the point loads (the last L entries of f)."},
    {"sensor_stations", LB_PARAM_REAL, "", "Stations where the *_s outputs are evaluated."},
    {"eta0", LB_PARAM_REAL, "0", "Initial modal coordinates (scalar or one per mode)."},
    {"eta_dot0", LB_PARAM_REAL, "0", "Initial modal rates (scalar or one per mode)."},
};

static const char *const flex_example_params[] = {
    "stations",
    "[0 1 2 3 4]",
    "mass_per_length",
    "[1 1 2 1 1]",
    "EI",
    "[2 2 1 2 2]",
    "modal_damping",
    "0.02",
    "load_stations",
    "[2.5]",
    "sensor_stations",
    "[1.5 3]",
    "eta0",
    "[0.1 0.2 0]",
};

static const lb_ext_example flex_example = {sizeof(lb_ext_example), flex_example_params, 7};

/* Example parameters for the conformance suite (the required ones have no default). */
static const void *flex_extension(const char *name)
{
    return strcmp(name, LB_EXT_EXAMPLE) == 0 ? &flex_example : NULL;
}

const lb_block_type lb_block_FlexBeam = {
    LB_BLOCK_TYPE_HEADER,
    .name = "FlexBeam",
    .version = 1,
    .doc = "The elastic line of a flexible vehicle in one bending plane (paper eq. 3; one instance "
           "per plane, the yaw-plane one loaded along +y): N lumped "
           "masses on the centerline with a compliance given directly or built from EI(x) by exact "
           "Euler–Bernoulli influence coefficients, free–free with inertia relief (default) or "
           "clamped at the first station. Solved in mass-normalized modal coordinates (all elastic "
           "modes, or the first `modes`), damped by Xi = c K or by modal damping ratios. Loads at "
           "the stations and at load_stations; outputs displacement, velocity, slope and slope "
           "rate at the stations and at sensor_stations. See docs/physics/flex-beam.md.",
    .inputs = flex_in,
    .n_inputs = 1,
    .outputs = flex_out,
    .n_outputs = N_OUTPUTS,
    .params = flex_params,
    .n_params = N_PARAMS,
    .setup = flex_setup,
    .init = flex_init,
    .output = flex_outputs,
    .derivatives = flex_derivatives,
    .extension = flex_extension,
};
