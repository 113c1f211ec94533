/*
 * The plan of a run: settings merged from the diagram and the caller, checked, and the snapshot
 * instants. See plan.h.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/plan.h"
#include "engine/core/run.h"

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

static double pick(double opt, double file)
{
    return isnan(opt) ? file : opt;
}

static lb_status make_stops(const lb_sim_options *o, plan *p, const lb_loc *at, lb_diag *diag);

lb_status lb__make_plan(const lb_system *sys, const lb_sim_options *o, plan *p, lb_diag *diag)
{
    const lb_settings *s = &sys->settings;
    const lb_loc where = lb__run_loc(sys), *at = &where;
    const char *solver = o && o->solver ? o->solver : s->solver;
    lb_sim_options none;
    lb_sim_options_init(&none);
    if (!o) {
        o = &none;
    }
    p->ops = lb__solver_find(solver);
    if (!p->ops) {
        lb__diag_at(diag, LB_ERR_USAGE, at, "", "unknown solver '%s'; choose one of %s", solver,
                    lb__solver_names());
        return LB_ERR_USAGE;
    }
    p->zero_crossings = o->zero_crossings >= 0 ? o->zero_crossings != 0 : s->zero_crossings;
    p->t0 = pick(o->start_time, s->start_time);
    p->stop = pick(o->stop_time, s->stop_time);
    memset(&p->set, 0, sizeof p->set);
    p->set.grid_origin = o->resume ? lb__snapshot_grid_origin(o->resume) : NAN;
    p->set.h = pick(o->step, s->step);
    p->set.rtol = pick(o->rtol, s->rtol);
    p->set.atol = pick(o->atol, s->atol);
    p->set.max_step = pick(o->max_step, s->max_step);
    /* Blocks may ask for a bound (a delay's length): the smallest one wins. */
    for (int b = 0; b < sys->n_insts; b++) {
        double m = sys->insts[b].max_step;
        if (m > 0 && (!(p->set.max_step > 0) || m < p->set.max_step)) {
            p->set.max_step = m;
        }
    }
    p->dt_out = pick(o->output_step, s->output_step);
    if (!p->ops->variable_step && !(p->set.h > 0)) {
        p->set.h = p->set.h == 0 ? 1e-3 : p->set.h;
    }
    if (!(p->dt_out > 0)) {
        p->dt_out = p->ops->variable_step ? (p->stop - p->t0) / 1000.0 : p->set.h;
    }
    /* Like Simulink's "auto": an adaptive solver never steps over more than a fiftieth of the
     * run, so a surface that crosses and crosses back within one step is still seen. */
    if (p->ops->variable_step && !(p->set.max_step > 0)) {
        p->set.max_step = (p->stop - p->t0) / 50.0;
    }
    if (!(p->stop > p->t0) || !isfinite(p->stop)) {
        lb__diag_at(diag, LB_ERR_MODEL, at, "", "stop_time (%g) must be after start_time (%g)",
                    p->stop, p->t0);
        return LB_ERR_MODEL;
    }
    if (!(p->set.h > 0) && !p->ops->variable_step) {
        lb__diag_at(diag, LB_ERR_MODEL, at, "", "step must be positive, not %g", p->set.h);
        return LB_ERR_MODEL;
    }
    if (!(p->set.rtol > 0) || !(p->set.atol > 0) || p->set.max_step < 0 || !(p->dt_out > 0)) {
        lb__diag_at(diag, LB_ERR_MODEL, at, "",
                    "rtol (%g), atol (%g) and output_step (%g) must be positive and max_step (%g) "
                    "not negative",
                    p->set.rtol, p->set.atol, p->dt_out, p->set.max_step);
        return LB_ERR_MODEL;
    }
    if ((p->stop - p->t0) / p->dt_out > 1e10) {
        lb__diag_at(diag, LB_ERR_MODEL, at, "", "output_step %g gives more than 1e10 rows",
                    p->dt_out);
        return LB_ERR_MODEL;
    }
    p->t_begin = o->resume ? lb_snapshot_time(o->resume) : p->t0;
    if (!(p->t_begin >= p->t0 && p->t_begin < p->stop)) {
        lb__diag_at(diag, LB_ERR_USAGE, at, "",
                    "the snapshot to resume from (t = %g) is outside the run [%g, %g)", p->t_begin,
                    p->t0, p->stop);
        return LB_ERR_USAGE;
    }
    return make_stops(o, p, at, diag);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The snapshot instants of the run, sorted, without duplicates. */
static lb_status make_stops(const lb_sim_options *o, plan *p, const lb_loc *at, lb_diag *diag)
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
    p->stops = malloc((size_t)(o->n_snapshot_times + every + 1) * sizeof *p->stops);
    if (!p->stops) {
        return LB_ERR_NOMEM;
    }
    for (int i = 0; i < o->n_snapshot_times; i++) {
        double t = o->snapshot_times[i];
        if (!(t >= p->t0 && t <= p->stop)) {
            lb__diag_at(diag, LB_ERR_USAGE, at, "",
                        "snapshot time %g is outside the run [%g, %g]", t, p->t0, p->stop);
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

