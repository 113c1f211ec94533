/*
 * PID and ScheduledPID: one controller, continuous or discrete, parallel or ideal form, with a
 * filtered derivative, output limits with clamping or back-calculation anti-windup, an external
 * reset and a tracking input. ScheduledPID takes P, I, D and N from a schedule over time or over
 * a scheduling input (a table in the diagram or a CSV file). Equations: docs/control-blocks.md.
 *
 * Continuous form, with the effective gains Kp = P, Ki = I, Kd = D (parallel) or Kp = P,
 * Ki = P I, Kd = P D (ideal):
 *   v = Kp e + xi + Kd N (e - xf),   y = v clamped into [lower, upper],
 *   xf' = N (e - xf),                 (the derivative filter: Kd N s / (s + N) from e)
 *   xi' = Ki e [0 while clamped] + Kb (y - v) [back-calculation] + Kt (tr - y) [tracking].
 * The integral state xi is kept in output units, so a change of gains never makes the output
 * jump through the integral (the "bumpless" choice for a scheduled controller).
 *
 * Discrete form (sample period Ts; method forward, backward or trapezoidal: a = 0, 1, 1/2):
 *   F = (f + a Ts N e) / (1 + a Ts N),  Iout = xi + a Ts Ki e,
 *   v = Kp e + Iout + Kd N (e - F),     y = clamp(v),
 *   f+ = F + (1 - a) Ts N (e - F),      xi+ = Iout + (1 - a) Ts Ki e + Ts [Kb (y - v) + Kt (tr - y)],
 * and xi+ = xi while clamped. This is num/den of Simulink's discrete PID: the integrator Ts K(z)
 * with K(z) = 1/(z-1), z/(z-1) or (z+1)/(2(z-1)), the filter D N / (1 + N Ts K(z)).
 */
#include "blocks/control/control.h"
#include "blocks/core/time_events.h"
#include "limber/extensions.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum {
    P_P = 0,
    P_I,
    P_D,
    P_N,
    P_FORM,
    P_SAMPLE,
    P_METHOD,
    P_LOWER,
    P_UPPER,
    P_AW,
    P_KB,
    P_RESET,
    P_TRACK,
    P_KT,
    P_XI0,
    N_PID_PARAMS,
    P_BREAK = N_PID_PARAMS,
    P_SCHED,
    P_FILE,
    N_SPID_PARAMS
};
enum { AW_NONE = 0, AW_CLAMP, AW_BACK };
enum { COLS = 4 }; /* schedule columns: P I D N */

static const char *const forms[] = {"parallel", "ideal"};
static const char *const methods[] = {"forward", "backward", "trapezoidal"};
static const char *const aws[] = {"none", "clamping", "back-calculation"};
static const char *const resets[] = {"none", "rising"};
static const char *const scheds[] = {"time", "input"};

typedef struct pid_work {
    int sched, on_input, ideal, discrete, aw, has_i, has_d, has_lim, reset, track;
    int ix, iflt, ir;      /* state indices (x, or z when discrete); -1 when absent */
    int in_s, in_r, in_tr; /* input ports; -1 when absent (the error is input 0) */
    int m_sat, m_reset;    /* mode indices, -1 */
    int zc_sat, zc_reset;  /* first surface of each, -1 */
    int n_states, n_modes, n_zc, n_in, ft_e;
    double a, Ts, lower, upper, Kb, Kt, xi0;
    int rows;
    double table[]; /* rows x (1 + COLS): breakpoint, P, I, D, N */
} pid_work;

typedef struct gains {
    double Kp, Ki, Kd, N;     /* effective */
    double dKp, dKi, dKd, dN; /* their derivatives with respect to the scheduling input */
} gains;

static int is_sched(const lb_block_type *t)
{
    return t->n_params == N_SPID_PARAMS;
}

/* ---- the schedule (one row for a plain PID) -------------------------------------------------- */

/* Fill rows x (1 + COLS) from the parameters (P, I, D, N scalars or one per breakpoint). */
static void table_from_params(const lb_param *p, int sched, int rows, double *t)
{
    for (int r = 0; r < rows; r++) {
        double *row = t + (size_t)r * (1 + COLS);
        row[0] = sched ? p[P_BREAK].v[r] : 0.0;
        for (int j = 0; j < COLS; j++) {
            row[1 + j] = lb__core_bcast(&p[P_P + j], r);
        }
    }
}

/* A CSV row is breakpoint, P, I, D[, N]; without N the parameter N (a scalar) fills it in. */
static lb_status table_from_file(const lb_host *host, const lb_param *p, int rows, int cols,
                                 double *t)
{
    int r2 = rows, c2 = cols;
    double *raw = t;
    if (cols == COLS - 1) {
        raw = lb_host_alloc(host, (size_t)rows * (1 + (size_t)cols) * sizeof(double));
        if (raw == NULL) {
            return lb_block_fail(host, "out of memory reading the table file");
        }
    }
    if (lb__ctl_read_csv(host, p[P_FILE].str, &r2, &c2, raw, rows) != LB_OK) {
        if (raw != t) {
            lb_host_free(host, raw);
        }
        return LB_ERROR;
    }
    if (raw != t) {
        for (int r = 0; r < rows; r++) {
            memcpy(t + (size_t)r * (1 + COLS), raw + (size_t)r * (1 + (size_t)cols),
                   (1 + (size_t)cols) * sizeof(double));
            t[(size_t)r * (1 + COLS) + COLS] = p[P_N].v[0];
        }
        lb_host_free(host, raw);
    }
    return LB_OK;
}

static gains gains_at(const pid_work *w, double s)
{
    lb__ctl_point pt = lb__ctl_locate(w->table, w->rows, COLS, s);
    double P, I, D, N, dP, dI, dD, dN;
    gains g;
    P = lb__ctl_value(w->table, COLS, &pt, 0, &dP);
    I = lb__ctl_value(w->table, COLS, &pt, 1, &dI);
    D = lb__ctl_value(w->table, COLS, &pt, 2, &dD);
    N = lb__ctl_value(w->table, COLS, &pt, 3, &dN);
    g.Kp = P;
    g.dKp = dP;
    g.N = N;
    g.dN = dN;
    if (w->ideal) {
        g.Ki = P * I;
        g.dKi = dP * I + P * dI;
        g.Kd = P * D;
        g.dKd = dP * D + P * dD;
    } else {
        g.Ki = I;
        g.dKi = dI;
        g.Kd = D;
        g.dKd = dD;
    }
    if (!w->on_input) {
        /* Scheduled on time (or not at all): nothing to differentiate against. */
        g.dKp = g.dKi = g.dKd = g.dN = 0.0;
    }
    return g;
}

static double sched_var(const lb_block *b, const pid_work *w)
{
    return w->on_input ? b->u[w->in_s][0] : b->t;
}

/* ---- layout: the same in setup and init ----------------------------------------------------- */

/* Everything but the table, from the parameters and the table values (rows x (1 + COLS)).
 * Checks are made in setup; this only derives. */
static void layout(const lb_param *p, int sched, const double *t, int rows, pid_work *w)
{
    int k = 0;
    memset(w, 0, sizeof *w);
    w->sched = sched;
    w->rows = rows;
    w->on_input = sched && strcmp(p[P_SCHED].str, "input") == 0;
    w->ideal = strcmp(p[P_FORM].str, "ideal") == 0;
    w->discrete = !(lb__core_numel(&p[P_SAMPLE]) == 1 && p[P_SAMPLE].v[0] == 0.0);
    w->Ts = w->discrete ? p[P_SAMPLE].v[0] : 0.0;
    w->a = strcmp(p[P_METHOD].str, "backward") == 0      ? 1.0
           : strcmp(p[P_METHOD].str, "trapezoidal") == 0 ? 0.5
                                                         : 0.0;
    w->aw = strcmp(p[P_AW].str, "clamping") == 0           ? AW_CLAMP
            : strcmp(p[P_AW].str, "back-calculation") == 0 ? AW_BACK
                                                           : AW_NONE;
    w->reset = strcmp(p[P_RESET].str, "rising") == 0;
    w->track = p[P_TRACK].v[0] != 0.0;
    w->Kb = p[P_KB].v[0];
    w->Kt = p[P_KT].v[0];
    w->xi0 = p[P_XI0].v[0];
    w->lower = lb__core_numel(&p[P_LOWER]) ? p[P_LOWER].v[0] : -INFINITY;
    w->upper = lb__core_numel(&p[P_UPPER]) ? p[P_UPPER].v[0] : INFINITY;
    w->has_lim = lb__core_numel(&p[P_LOWER]) > 0 || lb__core_numel(&p[P_UPPER]) > 0;
    w->has_i = w->track || w->xi0 != 0.0;
    for (int r = 0; r < rows; r++) {
        const double *row = t + (size_t)r * (1 + COLS);
        w->has_i |= row[2] != 0.0;
        w->has_d |= row[3] != 0.0;
        w->ft_e |= row[1] != 0.0;
    }
    w->ft_e |= w->has_d;
    w->ix = w->has_i ? k++ : -1;
    w->iflt = w->has_d ? k++ : -1;
    w->ir = w->discrete && w->reset ? k++ : -1;
    w->n_states = k;
    k = 1;
    w->in_s = w->on_input ? k++ : -1;
    w->in_r = w->reset ? k++ : -1;
    w->in_tr = w->track ? k++ : -1;
    w->n_in = k;
    k = 0;
    w->m_sat = !w->discrete && w->has_lim ? k++ : -1;
    w->m_reset = !w->discrete && w->reset ? k++ : -1;
    w->n_modes = k;
    k = 0;
    w->zc_sat = w->m_sat >= 0 ? (k += 2) - 2 : -1;
    w->zc_reset = w->m_reset >= 0 ? k++ : -1;
    w->n_zc = k;
}

static lb_status check_scalar(const lb_setup *s, int index)
{
    const lb_param *p = &s->params[index];
    if (lb__core_numel(p) != 1 || !isfinite(p->v[0])) {
        return lb__core_fail(s->host, "parameter '%s' must be a finite scalar",
                             s->type->params[index].name);
    }
    return LB_OK;
}

static lb_status check_params(lb_setup *s, int sched, int *rows, int *file_cols)
{
    const lb_param *p = s->params;
    *rows = 1;
    *file_cols = 0;
    if (lb__ctl_choice(s, P_FORM, forms, 2) < 0 || lb__ctl_choice(s, P_METHOD, methods, 3) < 0 ||
        lb__ctl_choice(s, P_AW, aws, 3) < 0 || lb__ctl_choice(s, P_RESET, resets, 2) < 0 ||
        (sched && lb__ctl_choice(s, P_SCHED, scheds, 2) < 0)) {
        return LB_ERROR;
    }
    if (check_scalar(s, P_KB) != LB_OK || check_scalar(s, P_KT) != LB_OK ||
        check_scalar(s, P_XI0) != LB_OK || check_scalar(s, P_TRACK) != LB_OK ||
        lb__core_check_limits(s, P_LOWER, P_UPPER, 1, 1) != LB_OK) {
        return LB_ERROR;
    }
    if (lb__core_numel(&p[P_SAMPLE]) == 1 && p[P_SAMPLE].v[0] == 0.0) {
        s->sample_time.kind = LB_SAMPLE_CONTINUOUS;
    } else if (lb__core_sample_time(s, P_SAMPLE) != LB_OK) {
        return LB_ERROR;
    } else if (s->sample_time.kind == LB_SAMPLE_INHERITED) {
        return lb__core_fail(s->host, "parameter 'sample_time' must be 0 (continuous) or a "
                                      "period > 0: the discrete form needs its period");
    }
    if (strcmp(p[P_AW].str, "none") != 0 && lb__core_numel(&p[P_LOWER]) == 0 &&
        lb__core_numel(&p[P_UPPER]) == 0) {
        return lb__core_fail(s->host,
                             "anti_windup=\"%s\" needs output limits ('lower' or "
                             "'upper')",
                             p[P_AW].str);
    }
    if (p[P_TRACK].v[0] != 0.0 && p[P_TRACK].v[0] != 1.0) {
        return lb__core_fail(s->host, "parameter 'tracking' must be 0 or 1");
    }
    if (sched && p[P_FILE].str[0] != '\0') {
        if (p[P_BREAK].given) {
            return lb__core_fail(s->host, "give the schedule either as 'breakpoints' with "
                                          "vectors P, I, D, N or as 'table_file', not both");
        }
        if (lb__ctl_read_csv(s->host, p[P_FILE].str, rows, file_cols, NULL, 0) != LB_OK) {
            return LB_ERROR;
        }
        if (*file_cols != COLS && *file_cols != COLS - 1) {
            return lb__core_fail(s->host,
                                 "table file '%s' must have the columns breakpoint, P, "
                                 "I, D and optionally N; it has %d values per row",
                                 p[P_FILE].str, *file_cols);
        }
        if (*file_cols == COLS - 1 && check_scalar(s, P_N) != LB_OK) {
            return LB_ERROR;
        }
        return LB_OK;
    }
    if (sched) {
        if (lb__core_check_increasing(s, P_BREAK) != LB_OK) {
            return LB_ERROR;
        }
        *rows = lb__core_numel(&p[P_BREAK]);
    }
    for (int j = P_P; j <= P_N; j++) {
        if (sched ? lb__core_check_bcast(s, j, *rows) != LB_OK : check_scalar(s, j) != LB_OK) {
            return LB_ERROR;
        }
        for (int r = 0; r < lb__core_numel(&p[j]); r++) {
            if (!isfinite(p[j].v[r])) {
                return lb__core_fail(s->host, "parameter '%s' must be finite",
                                     s->type->params[j].name);
            }
        }
    }
    return LB_OK;
}

/* N must be positive wherever the derivative is used: N = inf (a pure derivative) is improper
 * and would differentiate every step of the error into an impulse. */
static lb_status check_table(const lb_setup *s, const double *t, int rows)
{
    for (int r = 0; r < rows; r++) {
        const double *row = t + (size_t)r * (1 + COLS);
        if (row[3] != 0.0 && !(row[4] > 0.0 && isfinite(row[4]))) {
            return lb__core_fail(s->host,
                                 "the derivative filter coefficient N must be positive and "
                                 "finite where D is nonzero (got N = %g at row %d): a pure "
                                 "derivative is improper, give the filter bandwidth N (rad/s)",
                                 row[4], r + 1);
        }
        if (!isfinite(row[1]) || !isfinite(row[2]) || !isfinite(row[3])) {
            return lb__core_fail(s->host, "the gains must be finite (row %d)", r + 1);
        }
        /* The forward-Euler filter's pole is 1 - N Ts: outside the unit circle from N Ts = 2. */
        if (row[3] != 0.0 && s->sample_time.kind == LB_SAMPLE_DISCRETE &&
            strcmp(s->params[P_METHOD].str, "forward") == 0 &&
            !(row[4] * s->sample_time.period < 2.0)) {
            return lb__core_fail(s->host,
                                 "the forward-Euler derivative filter is unstable for N Ts >= 2 "
                                 "(N Ts = %g at row %d): use method=\"backward\" or "
                                 "\"trapezoidal\", a smaller N or a shorter sample time",
                                 row[4] * s->sample_time.period, r + 1);
        }
    }
    return LB_OK;
}

static lb_status pid_setup(lb_setup *s)
{
    int sched = is_sched(s->type), rows, file_cols;
    double *t;
    pid_work w;
    lb_status rc;
    if (check_params(s, sched, &rows, &file_cols) != LB_OK) {
        return LB_ERROR;
    }
    t = lb_host_alloc(s->host, (size_t)rows * (1 + COLS) * sizeof(double));
    if (t == NULL) {
        return lb__core_fail(s->host, "out of memory");
    }
    if (sched && s->params[P_FILE].str[0] != '\0') {
        rc = table_from_file(s->host, s->params, rows, file_cols, t);
    } else {
        table_from_params(s->params, sched, rows, t);
        rc = LB_OK;
    }
    if (rc == LB_OK) {
        rc = check_table(s, t, rows);
    }
    if (rc == LB_OK) {
        layout(s->params, sched, t, rows, &w);
    }
    lb_host_free(s->host, t);
    if (rc != LB_OK) {
        return LB_ERROR;
    }
    s->n_in = w.n_in;
    if (s->n_in > s->in_cap) {
        return LB_OK; /* the engine grows the port arrays and calls again */
    }
    for (int i = 0; i < s->n_in; i++) {
        if (s->final && s->in_width[i] != 1) {
            s->in_width[i] = 1;
        }
        s->feedthrough[i] = 0;
    }
    s->out_width[0] = 1;
    s->feedthrough[0] = (unsigned char)(w.ft_e || w.discrete);
    if (w.in_s >= 0) {
        s->feedthrough[w.in_s] = 1;
    }
    if (w.in_r >= 0 && w.discrete) {
        s->feedthrough[w.in_r] = 1; /* a reset acts at the sample it rises */
    }
    if (w.discrete) {
        s->n_dstates = w.n_states;
    } else {
        s->n_cstates = w.n_states;
        s->n_modes = w.n_modes;
        s->n_zc = w.n_zc;
    }
    s->work_size = sizeof(pid_work) + (size_t)rows * (1 + COLS) * sizeof(double);
    return LB_OK;
}

static lb_status pid_init(lb_block *b)
{
    pid_work *w = b->work;
    int sched = is_sched(b->type);
    int rows = w->rows, file = sched && b->params[P_FILE].str[0] != '\0';
    double *st;
    int file_cols = 0;
    if (file) {
        int r2 = 0;
        /* The shape the setup saw, from the work size the engine laid out. */
        rows = (int)((b->work_size - sizeof(pid_work)) / ((1 + COLS) * sizeof(double)));
        if (lb__ctl_read_csv(b->host, b->params[P_FILE].str, &r2, &file_cols, NULL, 0) != LB_OK) {
            return LB_ERROR;
        }
        if (r2 != rows) {
            return lb_block_fail(b->host, "table file '%s' changed after the diagram was compiled",
                                 b->params[P_FILE].str);
        }
        if (table_from_file(b->host, b->params, rows, file_cols, w->table) != LB_OK) {
            return LB_ERROR;
        }
    } else {
        rows = sched ? lb__core_numel(&b->params[P_BREAK]) : 1;
        table_from_params(b->params, sched, rows, w->table);
    }
    layout(b->params, sched, w->table, rows, w);
    st = w->discrete ? b->z : b->x; /* known once the layout is */
    if (!b->restoring) {
        if (w->ix >= 0) {
            st[w->ix] = w->xi0;
        }
        if (w->iflt >= 0) {
            st[w->iflt] = 0.0;
        }
        if (w->ir >= 0) {
            st[w->ir] = 0.0;
        }
    }
    return LB_OK;
}

/* ---- continuous --------------------------------------------------------------------------- */

typedef struct pid_now {
    double e, s, r, tr, xi, xf, df, v;
    gains g;
} pid_now;

static pid_now now_of(const lb_block *b, const pid_work *w, const double *st)
{
    pid_now n;
    n.e = b->u[0][0];
    n.s = sched_var(b, w);
    n.r = w->in_r >= 0 ? b->u[w->in_r][0] : 0.0;
    n.tr = w->in_tr >= 0 ? b->u[w->in_tr][0] : 0.0;
    n.xi = w->ix >= 0 ? st[w->ix] : 0.0;
    n.xf = w->iflt >= 0 ? st[w->iflt] : 0.0;
    n.g = gains_at(w, n.s);
    n.df = w->has_d ? n.e - n.xf : 0.0;
    n.v = n.g.Kp * n.e + n.xi + (w->has_d ? n.g.Kd * n.g.N * n.df : 0.0);
    return n;
}

static int sat_mode(const pid_work *w, const int *mode)
{
    return w->m_sat >= 0 ? mode[w->m_sat] : LB__CORE_INSIDE;
}

static double clamp_to(const pid_work *w, int m, double v)
{
    return m == LB__CORE_ABOVE ? w->upper : (m == LB__CORE_BELOW ? w->lower : v);
}

/* Clamping: the integral stops while the output is saturated and the error drives it further
 * into the limit (Ki e = 0 at the switch, so the rate stays continuous). */
static int clamped(const pid_work *w, int m, double kie)
{
    return w->aw == AW_CLAMP &&
           ((m == LB__CORE_ABOVE && kie > 0.0) || (m == LB__CORE_BELOW && kie < 0.0));
}

static lb_status pid_outputs(lb_block *b)
{
    const pid_work *w = b->work;
    b->y[0][0] = clamp_to(w, sat_mode(w, b->mode), now_of(b, w, b->x).v);
    return LB_OK;
}

static lb_status pid_derivatives(lb_block *b)
{
    const pid_work *w = b->work;
    pid_now n = now_of(b, w, b->x);
    int m = sat_mode(w, b->mode);
    double y = clamp_to(w, m, n.v);
    if (w->ix >= 0) {
        double kie = n.g.Ki * n.e, d = clamped(w, m, kie) ? 0.0 : kie;
        if (w->aw == AW_BACK) {
            d += w->Kb * (y - n.v);
        }
        if (w->track) {
            d += w->Kt * (n.tr - y);
        }
        b->dx[w->ix] = d;
    }
    if (w->iflt >= 0) {
        b->dx[w->iflt] = n.g.N * n.df;
    }
    return LB_OK;
}

static void set_sat_modes(lb_block *b, const pid_work *w, double v)
{
    if (w->m_sat >= 0) {
        int above = lb__core_zc_side(b, w->zc_sat, lb__core_zc_gap(v, w->upper));
        int below = lb__core_zc_side(b, w->zc_sat + 1, lb__core_zc_gap(v, w->lower));
        int m = b->mode[w->m_sat];
        /* Exactly on a limit without a located crossing the mode is kept: a clamped integral
         * holds v on the limit to the bit, and taking the inside piece there would let it
         * integrate past the limit until the next crossing is located. */
        if ((above == 0 && m == LB__CORE_ABOVE) || (below == 0 && m == LB__CORE_BELOW)) {
            return;
        }
        b->mode[w->m_sat] =
            above > 0 ? LB__CORE_ABOVE : (below < 0 ? LB__CORE_BELOW : LB__CORE_INSIDE);
    }
}

static lb_status pid_select(lb_block *b)
{
    const pid_work *w = b->work;
    if (!w->discrete) {
        set_sat_modes(b, w, now_of(b, w, b->x).v);
    }
    return LB_OK;
}

/* A rising reset puts the integral back to xi0 and the filter to 0 (their initial values), then
 * the saturation mode is set from the output that follows. */
static lb_status pid_event(lb_block *b)
{
    const pid_work *w = b->work;
    if (w->discrete) {
        return LB_OK;
    }
    if (w->m_reset >= 0) {
        int high = lb__core_zc_side(b, w->zc_reset, b->u[w->in_r][0]) > 0;
        if (high && b->mode[w->m_reset] == 0) {
            if (w->ix >= 0 && b->x[w->ix] != w->xi0) {
                b->x[w->ix] = w->xi0;
                b->x_changed = 1;
            }
            if (w->iflt >= 0 && b->x[w->iflt] != 0.0) {
                b->x[w->iflt] = 0.0;
                b->x_changed = 1;
            }
        }
        b->mode[w->m_reset] = high;
    }
    return pid_select(b);
}

static lb_status pid_zero_crossings(lb_block *b)
{
    const pid_work *w = b->work;
    if (w->zc_sat >= 0) {
        double v = now_of(b, w, b->x).v;
        b->zc[w->zc_sat] = lb__core_zc_gap(v, w->upper);
        b->zc[w->zc_sat + 1] = lb__core_zc_gap(v, w->lower);
    }
    if (w->zc_reset >= 0) {
        b->zc[w->zc_reset] = b->u[w->in_r][0];
    }
    return LB_OK;
}

/* The discrete form has no continuous states; its output's derivatives in the inputs, with
 * e - F = (e - f) / (1 + a Ts N):  v = (Kp + a Ts Ki) e + xi + Kd N (e - f) / (1 + a Ts N). */
static lb_status discrete_jacobian(const lb_block *b, const pid_work *w, double *dydu)
{
    double e = b->u[0][0], r = w->in_r >= 0 ? b->u[w->in_r][0] : 0.0;
    int reset_now = w->reset && r > 0.0 && b->z[w->ir] <= 0.0;
    double xi = w->ix >= 0 ? (reset_now ? w->xi0 : b->z[w->ix]) : 0.0;
    double f = w->iflt >= 0 && !reset_now ? b->z[w->iflt] : 0.0;
    gains g = gains_at(w, sched_var(b, w));
    double c = w->a * w->Ts, q = 1.0 + c * g.N, kdn = w->has_d ? g.Kd * g.N / q : 0.0;
    double dkdn =
        w->has_d ? (g.dKd * g.N + g.Kd * g.dN) / q - g.Kd * g.N * c * g.dN / (q * q) : 0.0;
    double v = (g.Kp + c * g.Ki) * e + xi + kdn * (e - f);
    int inside = !(v > w->upper) && !(v < w->lower);
    for (int j = 0; dydu && j < b->n_in; j++) {
        dydu[j] = 0.0;
    }
    if (dydu && inside) {
        dydu[0] = g.Kp + c * g.Ki + kdn;
        if (w->in_s >= 0) {
            dydu[w->in_s] = (g.dKp + c * g.dKi) * e + dkdn * (e - f);
        }
    }
    return LB_OK;
}

/* Exact first derivatives, columns: the states, then the inputs in port order. */
static lb_status continuous_jacobian(lb_block *b, double *dfdx, double *dfdu, double *dydx,
                                     double *dydu)
{
    enum { MAXV = 8 };
    const pid_work *w = b->work;
    pid_now n = now_of(b, w, b->x);
    const int nx = b->n_x, nu = b->n_in, nv = nx + nu;
    const int m = sat_mode(w, b->mode);
    const int inside = m == LB__CORE_INSIDE;
    double dv[MAXV] = {0}, dy[MAXV], dxi[MAXV] = {0}, dxf[MAXV] = {0}, kie = n.g.Ki * n.e;
    const int ce = nx, cs = w->in_s >= 0 ? nx + w->in_s : -1,
              ctr = w->in_tr >= 0 ? nx + w->in_tr : -1;
    dv[ce] = n.g.Kp + (w->has_d ? n.g.Kd * n.g.N : 0.0);
    if (w->ix >= 0) {
        dv[w->ix] = 1.0;
    }
    if (w->iflt >= 0) {
        dv[w->iflt] = -n.g.Kd * n.g.N;
        dxf[ce] = n.g.N;
        dxf[w->iflt] = -n.g.N;
    }
    if (cs >= 0) {
        dv[cs] = n.g.dKp * n.e + (w->has_d ? (n.g.dKd * n.g.N + n.g.Kd * n.g.dN) * n.df : 0.0);
        dxf[cs] = w->has_d ? n.g.dN * n.df : 0.0;
    }
    for (int j = 0; j < nv; j++) {
        dy[j] = inside ? dv[j] : 0.0;
    }
    if (!clamped(w, m, kie)) {
        dxi[ce] = n.g.Ki;
        if (cs >= 0) {
            dxi[cs] = n.g.dKi * n.e;
        }
    }
    for (int j = 0; j < nv; j++) {
        if (w->aw == AW_BACK) {
            dxi[j] += w->Kb * (dy[j] - dv[j]);
        }
        if (w->track) {
            dxi[j] -= w->Kt * dy[j];
        }
    }
    if (ctr >= 0) {
        dxi[ctr] += w->Kt;
    }
    for (int i = 0; i < nx; i++) {
        const double *row = i == w->ix ? dxi : dxf;
        for (int j = 0; j < nx && dfdx; j++) {
            dfdx[i * nx + j] = row[j];
        }
        for (int j = 0; j < nu && dfdu; j++) {
            dfdu[i * nu + j] = row[nx + j];
        }
    }
    for (int j = 0; j < nx && dydx; j++) {
        dydx[j] = dy[j];
    }
    for (int j = 0; j < nu && dydu; j++) {
        dydu[j] = dy[nx + j];
    }
    return LB_OK;
}

/* ---- discrete ----------------------------------------------------------------------------- */

typedef struct pid_step {
    double v, y, xi_next, f_next;
} pid_step;

static pid_step discrete_step(const lb_block *b, const pid_work *w)
{
    const double *z = b->z;
    double e = b->u[0][0], r = w->in_r >= 0 ? b->u[w->in_r][0] : 0.0;
    double tr = w->in_tr >= 0 ? b->u[w->in_tr][0] : 0.0;
    int reset_now = w->reset && r > 0.0 && z[w->ir] <= 0.0;
    double xi = w->ix >= 0 ? (reset_now ? w->xi0 : z[w->ix]) : 0.0;
    double f = w->iflt >= 0 && !reset_now ? z[w->iflt] : 0.0;
    gains g = gains_at(w, sched_var(b, w));
    double aTs = w->a * w->Ts, F = 0.0, df = 0.0, iout, dterm = 0.0;
    pid_step s;
    if (w->has_d) {
        F = (f + aTs * g.N * e) / (1.0 + aTs * g.N);
        df = e - F;
        dterm = g.Kd * g.N * df;
    }
    iout = xi + aTs * g.Ki * e;
    s.v = g.Kp * e + iout + dterm;
    s.y = s.v > w->upper ? w->upper : (s.v < w->lower ? w->lower : s.v);
    s.f_next = F + (1.0 - w->a) * w->Ts * g.N * df;
    {
        int m =
            s.v > w->upper ? LB__CORE_ABOVE : (s.v < w->lower ? LB__CORE_BELOW : LB__CORE_INSIDE);
        if (clamped(w, m, g.Ki * e)) {
            s.xi_next = xi;
        } else {
            s.xi_next = iout + (1.0 - w->a) * w->Ts * g.Ki * e;
        }
        if (w->aw == AW_BACK) {
            s.xi_next += w->Ts * w->Kb * (s.y - s.v);
        }
        if (w->track) {
            s.xi_next += w->Ts * w->Kt * (tr - s.y);
        }
    }
    return s;
}

static lb_status pid_any_outputs(lb_block *b)
{
    const pid_work *w = b->work;
    if (w->discrete) {
        b->y[0][0] = discrete_step(b, w).y;
        return LB_OK;
    }
    return pid_outputs(b);
}

static lb_status pid_update(lb_block *b)
{
    const pid_work *w = b->work;
    pid_step s;
    if (!w->discrete) {
        return LB_OK;
    }
    s = discrete_step(b, w);
    if (w->ix >= 0) {
        b->z[w->ix] = s.xi_next;
    }
    if (w->iflt >= 0) {
        b->z[w->iflt] = s.f_next;
    }
    if (w->ir >= 0) {
        b->z[w->ir] = b->u[w->in_r][0];
    }
    return LB_OK;
}

/* ---- extensions --------------------------------------------------------------------------- */

/* Scheduled on time, the gains have kinks at the breakpoints: solvers land on them. */
static double pid_next_event(const lb_block *b, double t)
{
    const pid_work *w = b->work;
    double best = INFINITY;
    if (!w->sched || w->on_input) {
        return INFINITY;
    }
    for (int r = 0; r < w->rows; r++) {
        double x = w->table[(size_t)r * (1 + COLS)];
        if (x > t) {
            best = x;
            break;
        }
    }
    return best;
}

static lb_status pid_jacobian(lb_block *b, double *dfdx, double *dfdu, double *dydx, double *dydu)
{
    const pid_work *w = b->work;
    /* The discrete form has no continuous states to read. */
    return w->discrete ? discrete_jacobian(b, w, dydu)
                       : continuous_jacobian(b, dfdx, dfdu, dydx, dydu);
}

static const lb_ext_jacobian pid_jac = {sizeof pid_jac, pid_jacobian};
/* The saturation's modes are a function of the inputs and states (the reset's are not, and the
 * select leaves them alone); the output is continuous where they change. */
static const lb_ext_mode_function pid_modes = {sizeof pid_modes, pid_select, 1};
static const lb_ext_time_events pid_events = {sizeof pid_events, pid_next_event};

static const void *pid_extension(const char *name)
{
    if (strcmp(name, LB_EXT_JACOBIAN) == 0) {
        return &pid_jac;
    }
    if (strcmp(name, LB_EXT_MODE_FUNCTION) == 0) {
        return &pid_modes;
    }
    return NULL;
}

static const void *spid_extension(const char *name)
{
    if (strcmp(name, LB_EXT_TIME_EVENTS) == 0) {
        return &pid_events;
    }
    return pid_extension(name);
}

/* ---- descriptors -------------------------------------------------------------------------- */

static const lb_port_decl pid_in[] = {
    {"u", "The error e (u1); then, each only when enabled and in this order: the scheduling "
          "variable (ScheduledPID with schedule=\"input\"), the reset signal (reset=\"rising\") "
          "and the tracking signal tr (tracking=1). With e alone the port is u."},
};
static const lb_port_decl pid_out[] = {{"y", "The controller output, within [lower, upper]."}};

#define PID_COMMON_PARAMS                                                                          \
    {"form", LB_PARAM_STRING, "parallel",                                                          \
     "\"parallel\": P + I/s + D N s/(s + N); \"ideal\": P (1 + I/s + D N s/(s + N))."},            \
        {"sample_time", LB_PARAM_REAL, "0",                                                        \
         "0: continuous; a period Ts > 0 (or [period offset]): the discrete form."},               \
        {"method", LB_PARAM_STRING, "forward",                                                     \
         "Discrete integrator and filter: \"forward\", \"backward\" or \"trapezoidal\" (Euler, "   \
         "Euler, Tustin)."},                                                                       \
        {"lower", LB_PARAM_REAL, "", "Lower output limit (empty: none)."},                         \
        {"upper", LB_PARAM_REAL, "", "Upper output limit (empty: none)."},                         \
        {"anti_windup", LB_PARAM_STRING, "none",                                                   \
         "\"none\", \"clamping\" (the integral stops while saturated and the error pushes "        \
         "further) or \"back-calculation\" (Kb (y - v) is fed back into the integral)."},          \
        {"Kb", LB_PARAM_REAL, "1", "Back-calculation gain (1/s)."},                                \
        {"reset", LB_PARAM_STRING, "none",                                                         \
         "\"rising\": an extra input whose rise through 0 resets the integral to xi0 and the "     \
         "filter to 0."},                                                                          \
        {"tracking", LB_PARAM_REAL, "0",                                                           \
         "1: an extra input tr; Kt (tr - y) is added to the integral's rate (bumpless transfer, "  \
         "or the measured actuator position)."},                                                   \
        {"Kt", LB_PARAM_REAL, "1", "Tracking gain (1/s)."},                                        \
    {                                                                                              \
        "xi0", LB_PARAM_REAL, "0", "Initial value of the integral term (output units)."            \
    }

static const lb_param_decl pid_params[] = {
    {"P", LB_PARAM_REAL, "1", "Proportional gain."},
    {"I", LB_PARAM_REAL, "1", "Integral gain (parallel) or 1/Ti (ideal)."},
    {"D", LB_PARAM_REAL, "0", "Derivative gain (parallel) or Td (ideal)."},
    {"N", LB_PARAM_REAL, "100", "Derivative filter bandwidth (rad/s), > 0 when D is nonzero."},
    PID_COMMON_PARAMS,
};

static const lb_param_decl spid_params[] = {
    {"P", LB_PARAM_REAL, "[1 2]", "Proportional gain: a scalar or one per breakpoint."},
    {"I", LB_PARAM_REAL, "[1 0.5]", "Integral gain or 1/Ti: a scalar or one per breakpoint."},
    {"D", LB_PARAM_REAL, "0", "Derivative gain or Td: a scalar or one per breakpoint."},
    {"N", LB_PARAM_REAL, "100",
     "Derivative filter bandwidth (rad/s): a scalar or one per "
     "breakpoint."},
    PID_COMMON_PARAMS,
    {"breakpoints", LB_PARAM_REAL, "[0 1]",
     "Values of the scheduling variable (strictly increasing) where the gains are given."},
    {"schedule", LB_PARAM_STRING, "time",
     "\"time\": the gains follow the simulation time; \"input\": an extra input (after e)."},
    {"table_file", LB_PARAM_STRING, "",
     "A CSV file (relative to the diagram's folder) with rows breakpoint, P, I, D[, N] instead "
     "of 'breakpoints' and vectors."},
};

const lb_block_type lb_block_PID = {
    LB_BLOCK_TYPE_HEADER,
    .name = "PID",
    .version = 1,
    .doc = "A PID controller on the error e: parallel P + I/s + D N s/(s + N) or ideal "
           "P (1 + I/s + D N s/(s + N)), continuous or discrete (sample_time, with forward, "
           "backward or trapezoidal integrator and filter). The derivative is always filtered "
           "(N > 0): a pure derivative is improper. Optional output limits with clamping or "
           "back-calculation anti-windup, an external rising reset and a tracking input. The "
           "integral is kept in output units, xi' = Ki e (+ Kb (y - v)) (+ Kt (tr - y)). States: "
           "the integral (when used) and the filter (when D is nonzero). The continuous form "
           "has the saturation's modes and surfaces (like Saturation) and an exact Jacobian. "
           "Inputs: u1 the error e, then, each only when enabled and in this order, the "
           "scheduling variable (ScheduledPID, schedule=\"input\"), the reset and the "
           "tracking signal tr; with e alone the port is u. "
           "See docs/control-blocks.md.",
    .inputs = pid_in,
    .n_inputs = LB_PORTS_VARIADIC,
    .outputs = pid_out,
    .n_outputs = 1,
    .params = pid_params,
    .n_params = N_PID_PARAMS,
    .setup = pid_setup,
    .init = pid_init,
    .output = pid_any_outputs,
    .derivatives = pid_derivatives,
    .update = pid_update,
    .zero_crossings = pid_zero_crossings,
    .event = pid_event,
    .extension = pid_extension,
};

const lb_block_type lb_block_ScheduledPID = {
    LB_BLOCK_TYPE_HEADER,
    .name = "ScheduledPID",
    .version = 1,
    .doc = "The PID block with P, I, D and N from a schedule: given at breakpoints of the "
           "simulation time (schedule=\"time\") or of an extra input (schedule=\"input\"), "
           "interpolated linearly and held beyond the ends; from vectors in the diagram or from "
           "a CSV table_file. At a breakpoint it is the fixed PID with that row's gains. The "
           "integral is kept in output units, so a change of gains never makes the output jump. "
           "Linearized at an instant of a time schedule it is the fixed PID with the "
           "interpolated gains; scheduled on an input, the Jacobian also has the gains' slope "
           "times the signals (the true linearization). "
           "Inputs: u1 the error e, then, each only when enabled and in this order, the "
           "scheduling variable (ScheduledPID, schedule=\"input\"), the reset and the "
           "tracking signal tr; with e alone the port is u. "
           "See docs/control-blocks.md.",
    .inputs = pid_in,
    .n_inputs = LB_PORTS_VARIADIC,
    .outputs = pid_out,
    .n_outputs = 1,
    .params = spid_params,
    .n_params = N_SPID_PARAMS,
    .setup = pid_setup,
    .init = pid_init,
    .output = pid_any_outputs,
    .derivatives = pid_derivatives,
    .update = pid_update,
    .zero_crossings = pid_zero_crossings,
    .event = pid_event,
    .extension = spid_extension,
};
