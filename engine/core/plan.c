/*
 * The plan of a run: settings merged from the diagram and the caller, checked, and the snapshot
 * instants. See plan.h.
 *
 * A setting is "not given" when the file has no such attribute (key) and the caller's option is
 * NAN (NULL for the solver); then its default applies. A value that is given is used as it is or
 * refused: step="0" is an error, not a request for the default. Each refusal names the setting,
 * its value and where it came from: the attribute in the file, or the caller's options (the
 * command line, for the tools) when it came from there.
 */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/plan.h"
#include "engine/core/run.h"
#include "engine/core/suggest.h"

int lb__same_time(double a, double b)
{
    return fabs(a - b) <= 1e-12 * fmax(1.0, fmax(fabs(a), fabs(b)));
}

lb_loc lb__run_loc(const lb_system *sys)
{
    const lb_model *m = sys->model;
    lb_loc loc = {m->n_files > 0 ? m->files[0] : "", 0, 0, NULL};
    if (m->settings_loc.file && m->settings_loc.line > 0) {
        loc = m->settings_loc;
    }
    return loc;
}

/* ---- where each setting came from ---------------------------------------------------------- */

/* One setting of the run: its value and where it came from. */
typedef struct setting {
    const char *name;
    double value;
    const char *caller; /* the caller gave it: how messages name the caller; else NULL */
    const lb_loc *loc;  /* the file gave it: the attribute; NULL for a default or the caller's */
} setting;

typedef struct checker {
    const lb_system *sys;
    lb_loc where; /* the <simulation> element (or the file): for defaults */
    lb_diag *diag;
} checker;

/* The file's attribute of that name (the last one wins, as when reading), or NULL. */
static const lb_mparam *file_setting(const lb_system *sys, const char *name)
{
    const lb_model *m = sys->model;
    for (int i = m->n_settings - 1; i >= 0; i--) {
        if (strcmp(m->settings[i].name, name) == 0) {
            return &m->settings[i];
        }
    }
    return NULL;
}

static const char *caller_name(const lb_sim_options *o)
{
    return o->origin ? o->origin : "the caller's options";
}

/* The caller's value when given (not NAN), else the file's. file is what the compiler read:
 * the attribute's value, or the default where the file has none. */
static setting pick(const checker *c, const lb_sim_options *o, const char *name, double opt,
                    double file)
{
    setting s = {name, file, NULL, NULL};
    const lb_mparam *p = file_setting(c->sys, name);
    if (!isnan(opt)) {
        s.value = opt;
        s.caller = caller_name(o);
    } else if (p) {
        s.loc = &p->loc;
    }
    return s;
}

static int given(const setting *s)
{
    return s->caller || s->loc;
}

/* Refuse: the message gets "(from the command line)" when the caller gave the value, and points
 * at the attribute when the file did. Caller errors are usage errors, file errors model errors.
 * s NULL: a caller's error whose message says itself where its values came from. */
static lb_status refuse(const checker *c, const setting *s, const char *fmt, ...)
{
    char msg[768];
    va_list ap;
    lb_status st = !s || s->caller ? LB_ERR_USAGE : LB_ERR_MODEL;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (!s) {
        lb__diag_at(c->diag, st, NULL, "", "%s", msg);
    } else if (s->caller) {
        lb__diag_at(c->diag, st, NULL, "", "%s (from %s)", msg, s->caller);
    } else {
        lb__diag_at(c->diag, st, s->loc ? s->loc : &c->where, "", "%s", msg);
    }
    return st;
}

/* ---- the checks ------------------------------------------------------------------------------ */

/* The smallest step that still advances time over the run: a few units in the last place of
 * the largest time, and never subnormal. */
static double time_resolution(double t0, double stop)
{
    return fmax(DBL_MIN, 4.0 * DBL_EPSILON * fmax(fabs(t0), fabs(stop)));
}

static lb_status check_finite(const checker *c, const setting *s)
{
    if (!isfinite(s->value)) {
        return refuse(c, s, "setting '%s' must be a finite number, got %g", s->name, s->value);
    }
    return LB_OK;
}

/* A positive duration (step, output_step, max_step when bounded) that time can advance by. */
static lb_status check_duration(const checker *c, const setting *s, double t0, double stop)
{
    double res = time_resolution(t0, stop);
    if (!(s->value > 0)) {
        return refuse(c, s, "setting '%s' must be positive, got %g", s->name, s->value);
    }
    if (s->value < res) {
        return refuse(c, s,
                      "setting '%s' (%g) is too small to advance time from %.15g to %.15g: it "
                      "must be at least %.3g",
                      s->name, s->value, t0, stop, res);
    }
    return LB_OK;
}

/* A value for a message that compares two: "5", "5, from the command line", "10, the default". */
static const char *describe(const setting *s, char *buf, size_t size)
{
    snprintf(buf, size, "%g%s%s", s->value,
             s->caller  ? ", from "
             : given(s) ? ""
                        : ", the default",
             s->caller ? s->caller : "");
    return buf;
}

/* Beyond this magnitude time cannot resolve the steps a solver needs (its resolution there,
 * 4 ulp, is 0.89): an adaptive solver starting at 1e100 fails its first error test because no
 * step it may take moves t. Predictable, so a settings error rather than a solver failure. */
#define MAX_TIME 1e15

static lb_status check_magnitude(const checker *c, const setting *s)
{
    if (fabs(s->value) > MAX_TIME) {
        return refuse(c, s,
                      "setting '%s' (%g) is beyond +-%g: time there resolves only steps of %.3g "
                      "or more",
                      s->name, s->value, MAX_TIME, time_resolution(s->value, s->value));
    }
    return LB_OK;
}

static lb_status check_times(const checker *c, const setting *t0, const setting *stop)
{
    lb_status st = check_finite(c, t0);
    if (st == LB_OK) {
        st = check_finite(c, stop);
    }
    if (st != LB_OK) {
        return st;
    }
    if (!(stop->value > t0->value)) {
        /* Blame the caller's value when one of the two came from there, else the one the file
         * gave (stop_time first); each value says where it came from. */
        const setting *s = (t0->caller && !stop->caller) || (!given(stop) && given(t0)) ? t0 : stop;
        char a[160], b[160];
        return refuse(c, s->caller ? NULL : s, "stop_time (%s) must be after start_time (%s)",
                      describe(stop, a, sizeof a), describe(t0, b, sizeof b));
    }
    if (!isfinite(stop->value - t0->value)) {
        const setting *s = stop->caller ? stop : t0->caller ? t0 : given(stop) ? stop : t0;
        return refuse(c, s, "the run from start_time %g to stop_time %g is too long to represent",
                      t0->value, stop->value);
    }
    st = check_magnitude(c, t0);
    return st == LB_OK ? check_magnitude(c, stop) : st;
}

/* Relative tolerances below a double's precision cannot be met; 1 or more means no accuracy. */
static lb_status check_tolerances(const checker *c, const setting *rtol, const setting *atol)
{
    if (!(rtol->value > 0) || !isfinite(rtol->value)) {
        return refuse(c, rtol, "setting 'rtol' must be positive, got %g", rtol->value);
    }
    if (rtol->value < DBL_EPSILON || rtol->value >= 1) {
        return refuse(c, rtol, "setting 'rtol' must be at least %.2g and below 1, got %g",
                      DBL_EPSILON, rtol->value);
    }
    if (!(atol->value >= DBL_MIN) || !isfinite(atol->value)) {
        return refuse(c, atol, "setting 'atol' must be positive (and not subnormal), got %g",
                      atol->value);
    }
    return LB_OK;
}

/* The settings only the file has: the algebraic-loop solver's tolerances. */
static lb_status check_loop_settings(const checker *c)
{
    const lb_settings *s = &c->sys->settings;
    setting r = {"loop_rtol", s->loop_rtol, NULL, NULL},
            a = {"loop_atol", s->loop_atol, NULL, NULL};
    const lb_mparam *pr = file_setting(c->sys, "loop_rtol"),
                    *pa = file_setting(c->sys, "loop_atol");
    r.loc = pr ? &pr->loc : NULL;
    a.loc = pa ? &pa->loc : NULL;
    if (!(r.value > 0) || !isfinite(r.value)) {
        return refuse(c, &r, "setting 'loop_rtol' must be positive, got %g", r.value);
    }
    if (!(a.value > 0) || !isfinite(a.value)) {
        return refuse(c, &a, "setting 'loop_atol' must be positive, got %g", a.value);
    }
    return LB_OK;
}

/* The solver by name, with "did you mean" for a misspelled one. */
static lb_status find_solver(const checker *c, const lb_sim_options *o, plan *p)
{
    const lb_mparam *fp = file_setting(c->sys, "solver");
    setting s = {"solver", 0, NULL, NULL};
    const char *name = c->sys->settings.solver;
    char names[256], hint[128], from[128] = "";
    const char *cand[16];
    int n = 0;
    if (o->solver) {
        name = o->solver;
        s.caller = caller_name(o);
    } else if (fp) {
        name = fp->value; /* the text as written: the compiler's copy is bounded */
        s.loc = &fp->loc;
    }
    p->ops = lb__solver_find(name);
    if (p->ops) {
        return LB_OK;
    }
    snprintf(names, sizeof names, "%s", lb__solver_names());
    for (char *tok = strtok(names, ", "); tok && n < 16; tok = strtok(NULL, ", ")) {
        cand[n++] = tok;
    }
    lb__suggest_text(hint, sizeof hint, name, cand, n);
    if (s.caller) {
        snprintf(from, sizeof from, " (from %s)", s.caller);
    }
    lb__diag_at(c->diag, s.caller ? LB_ERR_USAGE : LB_ERR_MODEL,
                s.caller ? NULL
                : s.loc  ? s.loc
                         : &c->where,
                "", "unknown solver '%s'%s; choose one of %s%s", name, from, lb__solver_names(),
                hint);
    return s.caller ? LB_ERR_USAGE : LB_ERR_MODEL;
}

/* The solvers' allocator: the context's, noting failures. */
static void *plan_malloc(void *user, size_t size)
{
    plan *p = user;
    void *q = p->ctx_alloc->malloc(p->ctx_alloc->user, size);
    p->nomem |= q == NULL;
    return q;
}

static void *plan_realloc(void *user, void *ptr, size_t size)
{
    plan *p = user;
    void *q = p->ctx_alloc->realloc(p->ctx_alloc->user, ptr, size);
    p->nomem |= q == NULL;
    return q;
}

static void plan_free(void *user, void *ptr)
{
    plan *p = user;
    p->ctx_alloc->free(p->ctx_alloc->user, ptr);
}

static lb_status make_stops(lb_context *ctx, const lb_sim_options *o, plan *p, const lb_loc *at,
                            lb_diag *diag);

lb_status lb__make_plan(const lb_system *sys, const lb_sim_options *o, plan *p, lb_diag *diag)
{
    lb_context *ctx = sys->ctx;
    const lb_settings *s = &sys->settings;
    checker c = {sys, lb__run_loc(sys), diag};
    setting t0, stop, step, rtol, atol, max_step, out, max_abs;
    lb_sim_options none;
    lb_status st;
    lb_sim_options_init(&none);
    if (!o) {
        o = &none;
    }
    st = find_solver(&c, o, p);
    if (st == LB_OK) {
        st = check_loop_settings(&c);
    }
    if (st != LB_OK) {
        return st;
    }
    t0 = pick(&c, o, "start_time", o->start_time, s->start_time);
    stop = pick(&c, o, "stop_time", o->stop_time, s->stop_time);
    step = pick(&c, o, "step", o->step, s->step);
    rtol = pick(&c, o, "rtol", o->rtol, s->rtol);
    atol = pick(&c, o, "atol", o->atol, s->atol);
    max_step = pick(&c, o, "max_step", o->max_step, s->max_step);
    out = pick(&c, o, "output_step", o->output_step, s->output_step);
    /* A caller built before max_abs existed has a shorter struct: not given. */
    max_abs = pick(
        &c, o, "max_abs",
        o->struct_size >= offsetof(lb_sim_options, max_abs) + sizeof o->max_abs ? o->max_abs : NAN,
        s->max_abs);
    st = check_times(&c, &t0, &stop);
    if (st == LB_OK && given(&step)) {
        st = check_finite(&c, &step);
        st = st == LB_OK ? check_duration(&c, &step, t0.value, stop.value) : st;
    }
    if (st == LB_OK) {
        st = check_tolerances(&c, &rtol, &atol);
    }
    if (st == LB_OK && given(&max_step)) {
        st = check_finite(&c, &max_step);
        if (st == LB_OK && max_step.value < 0) {
            st = refuse(&c, &max_step, "setting 'max_step' must not be negative, got %g",
                        max_step.value);
        }
        /* 0 asks for the automatic bound; any other bound must let time advance. */
        if (st == LB_OK && max_step.value != 0) {
            st = check_duration(&c, &max_step, t0.value, stop.value);
        }
    }
    if (st == LB_OK && given(&out)) {
        st = check_finite(&c, &out);
        st = st == LB_OK ? check_duration(&c, &out, t0.value, stop.value) : st;
    }
    if (st == LB_OK && given(&max_abs)) {
        st = check_finite(&c, &max_abs);
        if (st == LB_OK && !(max_abs.value > 0)) {
            st = refuse(&c, &max_abs, "setting 'max_abs' must be positive, got %g", max_abs.value);
        }
    }
    if (st != LB_OK) {
        return st;
    }
    p->zero_crossings = o->zero_crossings >= 0 ? o->zero_crossings != 0 : s->zero_crossings;
    p->max_abs = given(&max_abs) ? max_abs.value : 0;
    p->t0 = t0.value;
    p->stop = stop.value;
    memset(&p->set, 0, sizeof p->set);
    p->set.grid_origin = o->resume ? lb__snapshot_grid_origin(o->resume) : NAN;
    /* Not given: the fixed-step solvers' default step; the variable-step ones choose (0). */
    p->set.h = given(&step) ? step.value : p->ops->variable_step ? 0 : 1e-3;
    p->set.rtol = rtol.value;
    p->ctx_alloc = &sys->ctx->alloc;
    p->alloc = (lb_allocator){plan_malloc, plan_realloc, plan_free, p};
    p->nomem = 0;
    p->set.alloc = &p->alloc;
    p->set.atol = atol.value;
    p->set.max_step = given(&max_step) ? max_step.value : 0;
    /* Blocks may ask for a bound (a delay's length): the smallest one wins. */
    for (int b = 0; b < sys->n_insts; b++) {
        double m = sys->insts[b].max_step;
        if (m > 0 && (!(p->set.max_step > 0) || m < p->set.max_step)) {
            p->set.max_step = m;
        }
    }
    /* Like Simulink's "auto": an adaptive solver never steps over more than a fiftieth of the
     * run, so a surface that crosses and crosses back within one step is still seen. */
    if (p->ops->variable_step && !(p->set.max_step > 0)) {
        p->set.max_step = (p->stop - p->t0) / 50.0;
    }
    if (given(&out)) {
        p->dt_out = out.value;
    } else {
        p->dt_out = p->ops->variable_step ? (p->stop - p->t0) / 1000.0 : p->set.h;
        /* The rows follow the step: a step that is too fine is blamed for them. */
        out = step;
        out.value = p->dt_out;
    }
    if ((p->stop - p->t0) / p->dt_out > 1e10) {
        /* Three settings make the count: each says where it came from, and the caller is
         * blamed when it gave any of them. */
        char a[160], b[160], r[160];
        const setting *blame = out.caller || t0.caller || stop.caller ? NULL : &out;
        describe(&out, r, sizeof r);
        return refuse(&c, blame,
                      "output_step (%s%s) gives more than 1e10 rows from start_time (%s) to "
                      "stop_time (%s)",
                      strcmp(out.name, "step") == 0 ? "the step: " : "", r,
                      describe(&t0, a, sizeof a), describe(&stop, b, sizeof b));
    }
    p->t_begin = o->resume ? lb_snapshot_time(o->resume) : p->t0;
    if (!(p->t_begin >= p->t0 && p->t_begin < p->stop)) {
        lb__diag_at(diag, LB_ERR_USAGE, &c.where, "",
                    "the snapshot to resume from (t = %g) is outside the run [%g, %g)", p->t_begin,
                    p->t0, p->stop);
        return LB_ERR_USAGE;
    }
    return make_stops(ctx, o, p, &c.where, diag);
}

lb_status lb__plan_check(const lb_system *sys, lb_diag *diag)
{
    lb_context *ctx = sys->ctx;
    plan p;
    lb_status st;
    memset(&p, 0, sizeof p);
    st = lb__make_plan(sys, NULL, &p, diag);
    lb__free(ctx, p.stops);
    return st;
}
static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The snapshot instants of the run, sorted, without duplicates. */
static lb_status make_stops(lb_context *ctx, const lb_sim_options *o, plan *p, const lb_loc *at,
                            lb_diag *diag)
{
    long every = 0;
    int n = 0;
    if (o->snapshot_every > 0) {
        double count = floor((p->stop - p->t0) / o->snapshot_every + 1e-9) + 1;
        if (count > 1e7) {
            lb__diag_at(diag, LB_ERR_USAGE, at, "",
                        "snapshot interval %g gives more than 1e7 snapshots", o->snapshot_every);
            return LB_ERR_USAGE;
        }
        every = (long)count;
    }
    p->stops = lb__alloc(ctx, (size_t)(o->n_snapshot_times + every + 1) * sizeof *p->stops);
    if (!p->stops) {
        lb__diag_at(diag, LB_ERR_NOMEM, at, "", "out of memory for the snapshot instants");
        return LB_ERR_NOMEM;
    }
    for (int i = 0; i < o->n_snapshot_times; i++) {
        double t = o->snapshot_times[i];
        if (!(t >= p->t0 && t <= p->stop)) {
            lb__diag_at(diag, LB_ERR_USAGE, at, "", "snapshot time %g is outside the run [%g, %g]",
                        t, p->t0, p->stop);
            return LB_ERR_USAGE;
        }
        p->stops[n++] = t;
    }
    for (long k = 0; k < every; k++) {
        p->stops[n++] = p->t0 + (double)k * o->snapshot_every;
    }
    qsort(p->stops, (size_t)n, sizeof *p->stops, cmp_double);
    p->n_stops = 0;
    for (int i = 0; i < n; i++) {
        if (p->stops[i] < p->t_begin && !lb__same_time(p->stops[i], p->t_begin)) {
            continue; /* before the resumed instant */
        }
        if (p->n_stops > 0 && lb__same_time(p->stops[i], p->stops[p->n_stops - 1])) {
            continue;
        }
        p->stops[p->n_stops++] = p->stops[i];
    }
    return LB_OK;
}
