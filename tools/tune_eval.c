/*
 * One evaluation of limber tune (tools/tune.h): the parameters set, the model compiled, the
 * loop linearized at every instant and its margins and slacks computed, in process, through the
 * same library calls limber linearize --loop and limber lti margins make.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "tools/cli.h"
#include "tools/numfmt.h"
#include "tools/tune.h"

const char *tune_req_name(int r)
{
    return r == TUNE_PM ? "pm" : r == TUNE_GM ? "gm" : "gm_low";
}

static double capped(double s)
{
    return isnan(s) ? TUNE_SLACK_FAILED : s > TUNE_SLACK_CAP ? TUNE_SLACK_CAP : s;
}

/* The slacks of one instant (docs/lti.md, "Tuning"). A stable loop has PM >= 0 and margins on
 * the right side of 0 dB, so every slack is >= -1; an unstable one gets -1 - (2/pi) atan(the
 * distance of its rightmost pole from --drift-max), in [-2, -1): worse than any stable loop, and
 * less bad the closer it is to stable, so the search is led back. */
static void slacks(const tune_req *q, tune_instant *in)
{
    const lb_lti_allmargins *mg = &in->mg;
    int given[TUNE_N_REQ] = {q->has_pm, q->has_gm, q->has_low};
    size_t used = 0;
    int stable = mg->max_re < q->drift_max;
    double s[TUNE_N_REQ] = {(fabs(mg->pm_deg) - q->pm_min) / q->pm_min,
                            (mg->gm_up_db - q->gm_min) / q->gm_min,
                            (q->gm_low_max - mg->gm_low_db) / -q->gm_low_max};
    int failed[TUNE_N_REQ] = {q->has_pm && !(fabs(mg->pm_deg) >= q->pm_min),
                              q->has_gm && !(mg->gm_up_db >= q->gm_min),
                              q->has_low && !(mg->gm_low_db <= q->gm_low_max)};
    in->fail[0] = '\0';
    in->stable = stable;
    if (!stable) {
        used += (size_t)snprintf(in->fail, sizeof in->fail, "unstable");
    }
    for (int r = 0; r < TUNE_N_REQ; r++) {
        if (!given[r]) {
            in->slack[r] = TUNE_SLACK_CAP;
            continue;
        }
        in->slack[r] =
            stable ? capped(s[r]) : -1.0 - atan(fmax(mg->max_re - q->drift_max, 0.0)) / asin(1.0);
        if (failed[r] && used + 8 < sizeof in->fail) {
            used += (size_t)snprintf(in->fail + used, sizeof in->fail - used, "%s%s",
                                     used > 0 ? ";" : "", tune_req_name(r));
        }
    }
}

static void all_failed(tune_result *r)
{
    r->failed = 1;
    r->n_failed = r->n;
    for (int k = 0; k < r->n; k++) {
        for (int q = 0; q < TUNE_N_REQ; q++) {
            r->inst[k].slack[q] = TUNE_SLACK_FAILED;
        }
        snprintf(r->inst[k].fail, sizeof r->inst[k].fail, "failed");
    }
}

/* The transfer from the injected to the returning signal is -L(s): change the sign, as limber
 * linearize --loop does, so the margins are those of negative feedback. */
static void negate_loop(lb_lti *m)
{
    for (int i = 0; i < m->p * m->n; i++) {
        m->C[i] = m->C[i] != 0 ? -m->C[i] : 0.0;
    }
    for (int i = 0; i < m->p * m->m; i++) {
        m->D[i] = m->D[i] != 0 ? -m->D[i] : 0.0;
    }
}

int tune_evaluate(tune_problem *P, const double *p, tune_result *r)
{
    lb_system *sys = NULL;
    lb_lti_set *set = NULL;
    lb_status st;
    const tune_req *q = &P->req;
    memset(r, 0, sizeof *r);
    r->n = P->lo.n_times;
    r->inst = calloc((size_t)r->n, sizeof *r->inst);
    if (!r->inst) {
        fprintf(stderr, "limber tune: out of memory\n");
        return -1;
    }
    for (int k = 0; k < r->n; k++) {
        r->inst[k].t = P->lo.times[k];
    }
    for (int i = 0; i < P->n_par; i++) {
        /* The shortest text that reads back as p[i]: what the --set lines say, so a run with
         * them builds this very model. */
        char text[CLI_NUM_MAX];
        lb_diag d;
        cli_num_format(text, p[i]);
        if (lb_model_override_param(P->model, P->names[i], text, &d) != LB_OK) {
            fprintf(stderr, "limber tune: --param %s: %s\n", P->names[i], d.message);
            return -1;
        }
    }
    lb_diag_clear(&r->diag);
    st = lb_system_compile(P->ctx, P->model, &sys, &r->diag);
    if (st == LB_OK) {
        st = lb_system_linearize(sys, &P->lo, &set, &r->diag);
    }
    if (st == LB_ERR_NOMEM) {
        cli_print_diag(&r->diag);
        lb_lti_set_destroy(set);
        lb_system_destroy(sys);
        return -1;
    }
    if (st != LB_OK) {
        all_failed(r);
        lb_lti_set_destroy(set);
        lb_system_destroy(sys);
        return 0;
    }
    for (int k = 0; k < r->n && k < set->n; k++) {
        lb_lti *m = set->models[k];
        tune_instant *in = &r->inst[k];
        if (m->m != 1 || m->p != 1) {
            fprintf(stderr,
                    "limber tune: --loop %s is a signal of width %d: tune needs a scalar "
                    "loop\n",
                    P->lo.inputs[0], m->m);
            lb_lti_set_destroy(set);
            lb_system_destroy(sys);
            return -1;
        }
        negate_loop(m);
        if (lb_lti_allmargins_compute(m, 0, 0, P->w_min, P->w_max, &in->mg, &r->diag) != LB_OK) {
            lb_lti_allmargins_free(&in->mg);
            if (r->diag.status == LB_ERR_NOMEM) {
                cli_print_diag(&r->diag);
                lb_lti_set_destroy(set);
                lb_system_destroy(sys);
                return -1;
            }
            all_failed(r);
            break;
        }
        in->has_mg = 1;
        slacks(q, in);
    }
    lb_lti_set_destroy(set);
    lb_system_destroy(sys);
    r->worst = INFINITY;
    r->worst_k = r->worst_r = 0;
    for (int k = 0; k < r->n; k++) {
        int any = r->failed;
        for (int s = 0; s < TUNE_N_REQ; s++) {
            if (r->inst[k].slack[s] < r->worst) {
                r->worst = r->inst[k].slack[s];
                r->worst_k = k;
                r->worst_r = s;
            }
        }
        any = any || r->inst[k].fail[0] != '\0';
        r->n_failed += !r->failed && any;
    }
    if (r->failed) {
        r->n_failed = r->n;
    }
    return 0;
}

void tune_result_free(tune_result *r)
{
    for (int k = 0; r->inst && k < r->n; k++) {
        if (r->inst[k].has_mg) {
            lb_lti_allmargins_free(&r->inst[k].mg);
        }
    }
    free(r->inst);
    r->inst = NULL;
    r->n = 0;
}

/* As lti margins prints: 15 significant digits, inf and nan spelled out, no "-0". */
static void put_num(FILE *f, double v)
{
    if (!isfinite(v)) {
        fputs(isnan(v) ? "nan" : v > 0 ? "inf" : "-inf", f);
        return;
    }
    fprintf(f, "%.15g", v == 0.0 ? 0.0 : v);
}

void tune_table_print(FILE *f, const tune_result *r)
{
    if (r->failed) {
        char buf[2048];
        lb_diag_format(&r->diag, buf, sizeof buf);
        fprintf(f, "(no table: %s)\n", buf);
        return;
    }
    fputs("t,gm,gm_db,w_pc,pm_deg,w_gc,gm_low_db,w_gm_low,gm_up_db,w_gm_up,delay_margin_s,w_dm,"
          "max_re,stable,fail\n",
          f);
    for (int k = 0; k < r->n; k++) {
        const tune_instant *in = &r->inst[k];
        const lb_lti_allmargins *mg = &in->mg;
        /* gm: the gain margin closest to 1 in log terms, either side (lti margins' column). */
        int low = !isnan(mg->w_gm_low) && !(fabs(mg->gm_low_db) >= fabs(mg->gm_up_db));
        double row[13] = {in->t,
                          low ? mg->gm_low : mg->gm_up,
                          low ? mg->gm_low_db : mg->gm_up_db,
                          low ? mg->w_gm_low : mg->w_gm_up,
                          mg->pm_deg,
                          mg->w_pm,
                          mg->gm_low_db,
                          mg->w_gm_low,
                          mg->gm_up_db,
                          mg->w_gm_up,
                          mg->delay_margin,
                          mg->w_dm,
                          mg->max_re};
        for (int i = 0; i < 13; i++) {
            fputs(i > 0 ? "," : "", f);
            put_num(f, row[i]);
        }
        fprintf(f, ",%d,%s\n", in->stable, in->fail);
    }
}
