/*
 * Chirp: a frequency sweep A sin(phi(t)) from f0 at t = 0 to f1 at t = T, linear or logarithmic
 * in frequency, then held at f1. The phase is the integral of 2 pi f, in closed form:
 *   linear  f(t) = f0 + (f1 - f0) t/T,   phi = 2 pi (f0 t + (f1 - f0) t^2 / (2 T)),
 *   log     f(t) = f0 k^(t/T), k = f1/f0, phi = 2 pi f0 T (k^(t/T) - 1) / ln k,
 * and past T, phi = phi(T) + 2 pi f1 (t - T). For identification and for checking a Bode plot in
 * the time domain (a slow sweep passes each frequency quasi-statically).
 */
#include "blocks/control/control.h"

#include <math.h>
#include <string.h>

enum { P_AMP = 0, P_F0, P_F1, P_T, P_SWEEP, P_PHASE };

static const char *const sweeps[] = {"linear", "log"};

static lb_status chirp_setup(lb_setup *s)
{
    const lb_param *p = s->params;
    int sweep = lb__ctl_choice(s, P_SWEEP, sweeps, 2);
    if (sweep < 0) {
        return LB_ERROR;
    }
    for (int k = P_AMP; k <= P_PHASE; k++) {
        if (k != P_SWEEP && (lb__core_numel(&p[k]) != 1 || !isfinite(p[k].v[0]))) {
            return lb__core_fail(s->host, "parameter '%s' must be a finite scalar",
                                 s->type->params[k].name);
        }
    }
    if (!(p[P_T].v[0] > 0.0)) {
        return lb__core_fail(s->host, "parameter 'T' (the sweep time) must be positive");
    }
    if (!(p[P_F0].v[0] >= 0.0) || !(p[P_F1].v[0] >= 0.0)) {
        return lb__core_fail(s->host, "parameters 'f0' and 'f1' must be >= 0 (Hz)");
    }
    if (sweep == 1 && !(p[P_F0].v[0] > 0.0 && p[P_F1].v[0] > 0.0)) {
        return lb__core_fail(s->host, "a logarithmic sweep needs f0 > 0 and f1 > 0");
    }
    s->out_width[0] = 1;
    s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    return LB_OK;
}

/* The phase at t (t < 0 counts as 0: the sweep starts at the start of time). */
static double chirp_phase(const lb_param *p, double t)
{
    double f0 = p[P_F0].v[0], f1 = p[P_F1].v[0], T = p[P_T].v[0], tt = t < T ? t : T, ph;
    const double two_pi = 2.0 * 3.14159265358979323846;
    if (tt < 0.0) {
        tt = 0.0;
    }
    if (strcmp(p[P_SWEEP].str, "log") == 0 && f1 != f0) {
        double lk = log(f1 / f0);
        ph = two_pi * f0 * T * expm1(lk * tt / T) / lk;
    } else {
        ph = two_pi * (f0 * tt + (f1 - f0) * tt * tt / (2.0 * T));
    }
    if (t > T) {
        ph += two_pi * f1 * (t - T);
    }
    return ph + p[P_PHASE].v[0];
}

static lb_status chirp_outputs(lb_block *b)
{
    b->y[0][0] = b->params[P_AMP].v[0] * sin(chirp_phase(b->params, b->t));
    return LB_OK;
}

static const lb_port_decl chirp_out[] = {{"y", "amplitude sin(phi(t))."}};

static const lb_param_decl chirp_params[] = {
    {"amplitude", LB_PARAM_REAL, "1", "Amplitude A."},
    {"f0", LB_PARAM_REAL, "0.1", "Frequency at t = 0 (Hz), >= 0 (> 0 for a log sweep)."},
    {"f1", LB_PARAM_REAL, "10", "Frequency at t = T (Hz) and after."},
    {"T", LB_PARAM_REAL, "10", "Sweep time (s), > 0."},
    {"sweep", LB_PARAM_STRING, "linear", "\"linear\" or \"log\" (exponential) in frequency."},
    {"phase", LB_PARAM_REAL, "0", "Phase at t = 0 (rad)."},
};

const lb_block_type lb_block_Chirp = {
    LB_BLOCK_TYPE_HEADER,
    .name = "Chirp",
    .version = 1,
    .doc = "A frequency sweep y = amplitude sin(phi(t)), the instantaneous frequency phi'/(2 pi) "
           "going from f0 at t = 0 to f1 at t = T linearly (f0 + (f1 - f0) t/T) or "
           "logarithmically (f0 (f1/f0)^(t/T)), then held at f1. The phase is the closed-form "
           "integral of the frequency, so it is exact at any t. See docs/control-blocks.md.",
    .n_inputs = 0,
    .outputs = chirp_out,
    .n_outputs = 1,
    .params = chirp_params,
    .n_params = 6,
    .setup = chirp_setup,
    .output = chirp_outputs,
};
