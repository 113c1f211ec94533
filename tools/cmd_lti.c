/*
 * limber lti COMMAND LIN.json [options]: linear analysis of the models a linearizer wrote.
 *
 * Every command prints CSV (one header line) on standard output. Commands that describe a model
 * as a whole (tf, poles, zeros, margins, modes) run over every model of a batch file, t first in
 * each row; commands that print a curve (bode, step, impulse) use one model, picked with --at.
 */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "limber/lti.h"
#include "tools/cli.h"
#include "tools/lti_block.h"

typedef struct lti_args {
    const char *command, *file, *input, *output, *out_file, *plot, *block;
    double ts;                      /* --ts: the block's sample period, 0 for a continuous block */
    const char *weight[4];          /* --q, --r, --w, --v: diagonal weights as "a,b,..." */
    double at, w_min, w_max, t_end; /* at: NAN when not given, others 0 */
    long points, top, order;        /* 0 (order -1) when not given */
    double pm_min, gm_min, gm_low_max, drift_max; /* margins: requirements (NAN, drift 0) */
    int has_at, all, has_order, worst;
    int has_req, has_pm_min, has_gm_min, has_gm_low_max;
} lti_args;

typedef struct lti_run {
    const lti_args *a;
    lb_lti_set *set;
    FILE *f;
} lti_run;

/* ---- output helpers ---------------------------------------------------------------------- */

/* 15 significant digits: beyond the accuracy of any analysis here, and free of the last-digit
 * noise that 17 digits show (0.9999999999999997). inf and nan as printf spells them. */
static void put_num(FILE *f, double v)
{
    if (!isfinite(v)) {
        fputs(isnan(v) ? "nan" : v > 0 ? "inf" : "-inf", f);
        return;
    }
    fprintf(f, "%.15g", v == 0.0 ? 0.0 : v); /* no "-0" */
}

static int fail_diag(const lb_diag *d)
{
    cli_print_diag(d);
    return d->status == LB_ERR_SOLVER ? CLI_SIM_FAILED : CLI_BAD_INPUT;
}

/* ---- model and pair selection ------------------------------------------------------------ */

/* Indices of the models to use: all, or the one nearest --at (one_only forces one). */
static int model_range(const lti_run *R, int one_only, int *first, int *last)
{
    const lb_lti_set *s = R->set;
    if (R->a->has_at) {
        int best = 0;
        for (int i = 1; i < s->n; i++) {
            if (fabs(s->models[i]->t - R->a->at) < fabs(s->models[best]->t - R->a->at)) {
                best = i;
            }
        }
        *first = *last = best;
        return best;
    }
    *first = 0;
    *last = one_only ? 0 : s->n - 1;
    if (one_only && s->n > 1) {
        fprintf(stderr,
                "limber lti: %s holds %d models; using the one at t = %g (pick with --at)\n",
                R->a->file, s->n, s->models[0]->t);
    }
    return 0;
}

static void list_names(char **names, int count, char *buf, size_t size)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < count && used + 1 < size; i++) {
        int w = snprintf(buf + used, size - used, "%s%s", i > 0 ? ", " : "", names[i]);
        if (w < 0) {
            break;
        }
        used += (size_t)w;
    }
}

/* Resolve --input/--output in one model. With want_all, a missing option selects every index
 * (*idx = -1); otherwise the first. Returns 0 after printing an error. */
static int pick(const lti_run *R, const lb_lti *md, int is_input, int want_all, int *idx)
{
    int k = 0;
    const char *name = is_input ? R->a->input : R->a->output;
    int count = is_input ? md->m : md->p;
    char **names = is_input ? md->inputs : md->outputs;
    char list[512];

    while (k < R->set->n && R->set->models[k] != md) {
        k++;
    }
    if (count == 0) {
        fprintf(stderr, "%s: error: model %d (t = %g) has no %ss (at /models/%d)\n", R->a->file, k,
                md->t, is_input ? "input" : "output", k);
        return 0;
    }
    if (name == NULL) {
        *idx = want_all ? -1 : 0;
        return 1;
    }
    *idx = is_input ? lb_lti_find_input(md, name) : lb_lti_find_output(md, name);
    if (*idx < 0) {
        list_names(names, count, list, sizeof list);
        fprintf(stderr,
                "%s: error: model %d (t = %g) has no %s '%s'; it has: %s (at /models/%d/%s)\n",
                R->a->file, k, md->t, is_input ? "input" : "output", name, list, k,
                is_input ? "inputs" : "outputs");
        return 0;
    }
    return 1;
}

/* ---- commands ------------------------------------------------------------------------------ */

static int cmd_tf(const lti_run *R)
{
    int first, last;
    model_range(R, 0, &first, &last);
    fprintf(R->f, "t,input,output,num,den\n");
    for (int k = first; k <= last; k++) {
        const lb_lti *md = R->set->models[k];
        int ii, oo;
        double *buf;
        if (!pick(R, md, 1, 1, &ii) || !pick(R, md, 0, 1, &oo)) {
            return CLI_BAD_INPUT;
        }
        buf = malloc(2 * ((size_t)md->n + 1) * sizeof *buf);
        if (buf == NULL) {
            fprintf(stderr, "limber lti: out of memory\n");
            return CLI_BAD_INPUT;
        }
        for (int i = ii < 0 ? 0 : ii; i <= (ii < 0 ? md->m - 1 : ii); i++) {
            for (int o = oo < 0 ? 0 : oo; o <= (oo < 0 ? md->p - 1 : oo); o++) {
                lb_diag d;
                lb_diag_clear(&d);
                if (lb_lti_tf(md, i, o, buf, buf + md->n + 1, &d) != LB_OK) {
                    free(buf);
                    return fail_diag(&d);
                }
                put_num(R->f, md->t);
                fprintf(R->f, ",%s,%s,", md->inputs[i], md->outputs[o]);
                for (int c = 0; c <= md->n; c++) {
                    fputs(c > 0 ? " " : "", R->f);
                    put_num(R->f, buf[c]);
                }
                fputc(',', R->f);
                for (int c = 0; c <= md->n; c++) {
                    fputs(c > 0 ? " " : "", R->f);
                    put_num(R->f, buf[md->n + 1 + c]);
                }
                fputc('\n', R->f);
            }
        }
        free(buf);
    }
    return CLI_OK;
}

/* Rows of roots (poles or zeros) per model: t,re1,im1,... with empty cells past a row's end. */
static int print_roots(const lti_run *R, int zeros)
{
    int first, last, width = 0, rc = CLI_OK;
    int *counts = NULL;
    double **roots = NULL;

    model_range(R, 0, &first, &last);
    counts = calloc((size_t)R->set->n, sizeof *counts);
    roots = calloc((size_t)R->set->n, sizeof *roots);
    if (counts == NULL || roots == NULL) {
        fprintf(stderr, "limber lti: out of memory\n");
        rc = CLI_BAD_INPUT;
        goto done;
    }
    for (int k = first; k <= last && rc == CLI_OK; k++) {
        const lb_lti *md = R->set->models[k];
        size_t cap = (size_t)md->n + (size_t)md->m + 1;
        int ii = 0, oo = 0;
        lb_diag d;
        lb_status st;
        lb_diag_clear(&d);
        if (zeros && (!pick(R, md, 1, 0, &ii) || !pick(R, md, 0, 0, &oo))) {
            rc = CLI_BAD_INPUT;
            break;
        }
        roots[k] = malloc(2 * cap * sizeof **roots);
        if (roots[k] == NULL) {
            fprintf(stderr, "limber lti: out of memory\n");
            rc = CLI_BAD_INPUT;
            break;
        }
        if (zeros) {
            st = lb_lti_zeros(md, ii, oo, roots[k], roots[k] + cap, &counts[k], &d);
        } else {
            st = lb_lti_poles(md, roots[k], roots[k] + cap, &d);
            counts[k] = md->n;
        }
        if (st != LB_OK) {
            rc = fail_diag(&d);
            break;
        }
        /* Keep re and im side by side for printing. */
        memmove(roots[k] + counts[k], roots[k] + cap, (size_t)counts[k] * sizeof **roots);
        width = counts[k] > width ? counts[k] : width;
    }
    if (rc != CLI_OK) {
        goto done;
    }
    fprintf(R->f, "t");
    for (int i = 1; i <= width; i++) {
        fprintf(R->f, ",re%d,im%d", i, i);
    }
    fputc('\n', R->f);
    for (int k = first; k <= last; k++) {
        put_num(R->f, R->set->models[k]->t);
        for (int i = 0; i < width; i++) {
            if (i < counts[k]) {
                fputc(',', R->f);
                put_num(R->f, roots[k][i]);
                fputc(',', R->f);
                put_num(R->f, roots[k][counts[k] + i]);
            } else {
                fputs(",,", R->f);
            }
        }
        fputc('\n', R->f);
    }
done:
    for (int k = 0; roots != NULL && k < R->set->n; k++) {
        free(roots[k]);
    }
    free(roots);
    free(counts);
    return rc;
}

/* Exit code of `lti margins` when a requirement (--pm-min, --gm-min, --gm-low-max) fails: apart
 * from 1 (a numerical failure) and 2 (bad input), so a script can tell a bad loop from a bad
 * call. */
enum { LTI_REQUIREMENT_FAILED = 3 };

static void put_row(FILE *f, const double *row, int n)
{
    for (int i = 0; i < n; i++) {
        fputs(i > 0 ? "," : "", f);
        put_num(f, row[i]);
    }
}

/* The loop at one instant passes the requirements that were given? Writes the failed ones,
 * ';'-separated, into buf (empty when all pass or none was given). */
static int check_requirements(const lti_args *a, const lb_lti_allmargins *mg, char *buf,
                              size_t size)
{
    size_t used = 0;
    buf[0] = '\0';
    if (!a->has_req) {
        return 1;
    }
    {
        const char *names[4] = {"unstable", "pm", "gm", "gm_low"};
        int failed[4] = {!(mg->max_re < a->drift_max),
                         a->has_pm_min && !(fabs(mg->pm_deg) >= a->pm_min),
                         a->has_gm_min && !(mg->gm_up_db >= a->gm_min),
                         a->has_gm_low_max && !(mg->gm_low_db <= a->gm_low_max)};
        for (int i = 0; i < 4; i++) {
            if (failed[i] && used + 16 < size) {
                used += (size_t)snprintf(buf + used, size - used, "%s%s", used > 0 ? ";" : "",
                                         names[i]);
            }
        }
    }
    return used == 0;
}

/* The worst instant of a batch for each margin. */
typedef struct worst {
    int k[5]; /* model index per margin, -1 when no instant has one */
    double v[5], show[5], w[5];
} worst;

static const char *const worst_names[5] = {"pm_deg", "gm_up_db", "gm_low_db", "delay_margin_s",
                                           "max_re"};

static void worst_update(worst *W, int k, const lb_lti_allmargins *mg)
{
    /* Smaller is worse except for the lower gain margin (closest to 0 dB from below) and the
     * rightmost closed-loop pole. */
    double v[5] = {fabs(mg->pm_deg), mg->gm_up_db, mg->gm_low_db, mg->delay_margin, mg->max_re};
    double w[5] = {mg->w_pm, mg->w_gm_up, mg->w_gm_low, mg->w_dm, NAN};
    int larger_worse[5] = {0, 0, 1, 0, 1};
    for (int i = 0; i < 5; i++) {
        int has = i == 4 ? mg->n_poles > 0 : !isnan(w[i]);
        if (!has) {
            continue;
        }
        if (W->k[i] < 0 || (larger_worse[i] ? v[i] > W->v[i] : v[i] < W->v[i])) {
            W->k[i] = k;
            W->v[i] = v[i];
            W->show[i] = i == 0 ? mg->pm_deg : v[i]; /* the signed phase margin */
            W->w[i] = w[i];
        }
    }
}

static void worst_print(const lti_run *R, const worst *W, int csv, int n_models, int n_failed)
{
    FILE *f = csv ? R->f : stderr;
    if (csv) {
        fputs("margin,t,value,w\n", f);
    } else {
        fprintf(f, "limber lti margins: worst of %d instants:", n_models);
    }
    for (int i = 0; i < 5; i++) {
        if (W->k[i] < 0) {
            continue;
        }
        if (csv) {
            double row[3] = {R->set->models[W->k[i]]->t, W->show[i], W->w[i]};
            fprintf(f, "%s,", worst_names[i]);
            put_row(f, row, 3);
            fputc('\n', f);
        } else {
            fprintf(f, " %s %.6g at t = %g%s", worst_names[i], W->show[i],
                    R->set->models[W->k[i]]->t, i < 4 ? ";" : "");
        }
    }
    if (!csv) {
        fputc('\n', f);
    }
    if (n_failed > 0) {
        fprintf(stderr, "limber lti margins: requirements fail at %d of %d instants\n", n_failed,
                n_models);
    }
}

static int cmd_margins(const lti_run *R)
{
    const lti_args *a = R->a;
    int first, last, n_failed = 0;
    worst W;

    for (int i = 0; i < 5; i++) {
        W.k[i] = -1;
        W.v[i] = W.show[i] = W.w[i] = NAN;
    }
    model_range(R, 0, &first, &last);
    if (!a->worst) {
        fputs(a->all ? "t,kind,w,margin,delay_margin_s\n"
                     : "t,gm,gm_db,w_pc,pm_deg,w_gc,gm_low_db,w_gm_low,gm_up_db,w_gm_up,"
                       "delay_margin_s,w_dm,max_re,stable,fail\n",
              R->f);
    }
    for (int k = first; k <= last; k++) {
        const lb_lti *md = R->set->models[k];
        lb_lti_allmargins mg;
        lb_diag d;
        char failed[64];
        int ii, oo;
        lb_diag_clear(&d);
        if (!pick(R, md, 1, 0, &ii) || !pick(R, md, 0, 0, &oo)) {
            return CLI_BAD_INPUT;
        }
        if (lb_lti_allmargins_compute(md, ii, oo, a->w_min, a->w_max, &mg, &d) != LB_OK) {
            return fail_diag(&d);
        }
        n_failed += !check_requirements(a, &mg, failed, sizeof failed);
        worst_update(&W, k, &mg);
        if (a->worst) {
            /* only the summary below */
        } else if (a->all) {
            for (int i = 0; i < mg.n_cross; i++) {
                const lb_lti_crossing *c = &mg.cross[i];
                int phase = c->kind == LB_LTI_CROSS_PHASE;
                double row[2] = {c->w, phase ? c->gm_db : c->pm_deg};
                put_num(R->f, md->t);
                fputs(phase ? ",gain_margin_db," : ",phase_margin_deg,", R->f);
                put_row(R->f, row, 2);
                fputc(',', R->f);
                put_num(R->f, c->delay_margin);
                fputc('\n', R->f);
            }
        } else {
            /* gm: the gain margin closest to 1 in log terms, either side (today's column). */
            int low = !isnan(mg.w_gm_low) && !(fabs(mg.gm_low_db) >= fabs(mg.gm_up_db));
            double row[14] = {md->t,
                              low ? mg.gm_low : mg.gm_up,
                              low ? mg.gm_low_db : mg.gm_up_db,
                              low ? mg.w_gm_low : mg.w_gm_up,
                              mg.pm_deg,
                              mg.w_pm,
                              mg.gm_low_db,
                              mg.w_gm_low,
                              mg.gm_up_db,
                              mg.w_gm_up,
                              mg.delay_margin,
                              mg.w_dm,
                              mg.max_re,
                              mg.max_re < a->drift_max};
            put_row(R->f, row, 14);
            fprintf(R->f, ",%s\n", failed);
        }
        lb_lti_allmargins_free(&mg);
    }
    if (a->worst || last > first || n_failed > 0) {
        worst_print(R, &W, a->worst, last - first + 1, n_failed);
    }
    return n_failed > 0 ? LTI_REQUIREMENT_FAILED : CLI_OK;
}

/* The pairs a curve command shows: every (input, output) allowed by --input/--output. */
typedef struct pairs {
    int n;
    int *in, *out;
} pairs;

static int collect_pairs(const lti_run *R, const lb_lti *md, pairs *P)
{
    int ii, oo;
    P->n = 0;
    P->in = P->out = NULL;
    if (!pick(R, md, 1, 1, &ii) || !pick(R, md, 0, 1, &oo)) {
        return 0;
    }
    P->in = malloc((size_t)md->m * (size_t)md->p * sizeof *P->in);
    P->out = malloc((size_t)md->m * (size_t)md->p * sizeof *P->out);
    if (P->in == NULL || P->out == NULL) {
        fprintf(stderr, "limber lti: out of memory\n");
        return 0;
    }
    for (int i = 0; i < md->m; i++) {
        for (int o = 0; o < md->p; o++) {
            if ((ii < 0 || ii == i) && (oo < 0 || oo == o)) {
                P->in[P->n] = i;
                P->out[P->n] = o;
                P->n++;
            }
        }
    }
    return 1;
}

static void pairs_free(pairs *P)
{
    free(P->in);
    free(P->out);
}

/* Two decades beyond the smallest and largest non-zero pole modulus (0.01 .. 100 without). */
static void default_w_range(const lb_lti *md, double *lo, double *hi)
{
    double *re = malloc(2 * ((size_t)md->n + 1) * sizeof *re), a = INFINITY, b = 0.0;
    lb_diag dq;
    lb_diag_clear(&dq);
    if (re != NULL && lb_lti_poles(md, re, re + md->n + 1, &dq) == LB_OK) {
        for (int k = 0; k < md->n; k++) {
            double r = hypot(re[k], re[md->n + 1 + k]);
            if (r > 0.0) {
                a = fmin(a, r);
                b = fmax(b, r);
            }
        }
    }
    free(re);
    *lo = b > 0.0 ? a * 1e-2 : 1e-2;
    *hi = b > 0.0 ? b * 1e2 : 1e2;
}

static int cmd_bode(const lti_run *R)
{
    int first, last, np = R->a->points > 0 ? (int)R->a->points : 400, rc = CLI_OK;
    const lb_lti *md = R->set->models[model_range(R, 1, &first, &last)];
    double w_min = R->a->w_min, w_max = R->a->w_max, *buf;
    pairs P;

    if (!collect_pairs(R, md, &P)) {
        pairs_free(&P);
        return CLI_BAD_INPUT;
    }
    if (!(w_min > 0.0) || !(w_max > 0.0)) {
        double lo, hi;
        default_w_range(md, &lo, &hi);
        w_min = w_min > 0.0 ? w_min : lo;
        w_max = w_max > 0.0 ? w_max : hi;
    }
    if (!(w_max > w_min) || np < 2) {
        fprintf(stderr, "limber lti bode: need w-max > w-min and at least 2 points\n");
        pairs_free(&P);
        return CLI_BAD_INPUT;
    }
    buf = malloc((size_t)np * (1 + 2 * (size_t)P.n) * sizeof *buf);
    if (buf == NULL) {
        fprintf(stderr, "limber lti: out of memory\n");
        pairs_free(&P);
        return CLI_BAD_INPUT;
    }
    for (int i = 0; i < np; i++) {
        buf[i] = w_min * pow(w_max / w_min, (double)i / (np - 1));
    }
    for (int k = 0; k < P.n && rc == CLI_OK; k++) {
        lb_diag d;
        double *mag = buf + (size_t)np * (1 + 2 * (size_t)k), *ph = mag + np;
        lb_diag_clear(&d);
        if (lb_lti_freqresp(md, P.in[k], P.out[k], buf, np, mag, ph, &d) != LB_OK) {
            rc = fail_diag(&d);
        }
    }
    if (rc == CLI_OK) {
        fputs("w", R->f);
        for (int k = 0; k < P.n; k++) {
            if (P.n == 1) {
                fputs(",mag_db,phase_deg", R->f);
            } else {
                fprintf(R->f, ",mag_db:%s->%s,phase_deg:%s->%s", md->inputs[P.in[k]],
                        md->outputs[P.out[k]], md->inputs[P.in[k]], md->outputs[P.out[k]]);
            }
        }
        fputc('\n', R->f);
        for (int i = 0; i < np; i++) {
            put_num(R->f, buf[i]);
            for (int k = 0; k < P.n; k++) {
                double *mag = buf + (size_t)np * (1 + 2 * (size_t)k);
                fputc(',', R->f);
                put_num(R->f, mag[i]);
                fputc(',', R->f);
                put_num(R->f, mag[np + i]);
            }
            fputc('\n', R->f);
        }
    }
    free(buf);
    pairs_free(&P);
    return rc;
}

static int cmd_time(const lti_run *R, int impulse)
{
    int first, last, np = R->a->points > 0 ? (int)R->a->points : 1001, rc = CLI_OK;
    const lb_lti *md = R->set->models[model_range(R, 1, &first, &last)];
    double t_end = R->a->t_end > 0.0 ? R->a->t_end : lb_lti_default_t_end(md), *y = NULL;
    double **cols = NULL;
    pairs P;

    if (!collect_pairs(R, md, &P)) {
        pairs_free(&P);
        return CLI_BAD_INPUT;
    }
    if (np < 2) {
        fprintf(stderr, "limber lti: --points needs at least 2\n");
        pairs_free(&P);
        return CLI_BAD_INPUT;
    }
    /* One response per input covers every output of that input. */
    cols = calloc((size_t)md->m, sizeof *cols);
    if (cols == NULL) {
        rc = CLI_BAD_INPUT;
        goto done;
    }
    for (int k = 0; k < P.n && rc == CLI_OK; k++) {
        int i = P.in[k];
        lb_diag d;
        lb_status st;
        if (cols[i] != NULL) {
            continue;
        }
        cols[i] = malloc((size_t)np * (size_t)md->p * sizeof *y);
        if (cols[i] == NULL) {
            fprintf(stderr, "limber lti: out of memory\n");
            rc = CLI_BAD_INPUT;
            break;
        }
        lb_diag_clear(&d);
        st = impulse ? lb_lti_impulse(md, i, t_end, np, cols[i], &d)
                     : lb_lti_step(md, i, t_end, np, cols[i], &d);
        if (st != LB_OK) {
            rc = fail_diag(&d);
        }
    }
    if (rc != CLI_OK) {
        goto done;
    }
    fputs("t", R->f);
    for (int k = 0; k < P.n; k++) {
        if (P.n == 1) {
            fputs(",y", R->f);
        } else {
            fprintf(R->f, ",%s->%s", md->inputs[P.in[k]], md->outputs[P.out[k]]);
        }
    }
    fputc('\n', R->f);
    for (int j = 0; j < np; j++) {
        put_num(R->f, t_end * j / (np - 1));
        for (int k = 0; k < P.n; k++) {
            fputc(',', R->f);
            put_num(R->f, cols[P.in[k]][(size_t)j * md->p + P.out[k]]);
        }
        fputc('\n', R->f);
    }
done:
    for (int i = 0; cols != NULL && i < md->m; i++) {
        free(cols[i]);
    }
    free(cols);
    pairs_free(&P);
    return rc;
}

static int cmd_modes(const lti_run *R)
{
    int first, last, top = R->a->top > 0 ? (int)R->a->top : 3;
    model_range(R, 0, &first, &last);
    fprintf(R->f, "t,re,im,wn,zeta,states\n");
    for (int k = first; k <= last; k++) {
        const lb_lti *md = R->set->models[k];
        lb_lti_mode *modes;
        int nm;
        lb_diag d;
        lb_diag_clear(&d);
        if (lb_lti_modes(md, &modes, &nm, &d) != LB_OK) {
            return fail_diag(&d);
        }
        for (int i = 0; i < nm; i++) {
            double row[5] = {md->t, modes[i].re, modes[i].im, modes[i].wn, modes[i].zeta};
            for (int c = 0; c < 5; c++) {
                fputs(c > 0 ? "," : "", R->f);
                put_num(R->f, row[c]);
            }
            fputc(',', R->f);
            for (int j = 0; j < top && j < md->n; j++) {
                int s = modes[i].order[j];
                fprintf(R->f, "%s%s:%.3f", j > 0 ? ";" : "", md->states[s],
                        modes[i].participation[s]);
            }
            fputc('\n', R->f);
        }
        lb_lti_modes_free(md->ctx, modes, nm);
    }
    return CLI_OK;
}

/* A size x size diagonal matrix from "a,b,..." (NULL: identity; one value: that times I). */
static double *diagonal(const char *opt, const char *text, int size)
{
    double *M = calloc((size_t)size * (size_t)size + 1, sizeof *M);
    const char *c = text;
    int count = 0;
    if (M == NULL) {
        fprintf(stderr, "limber lti: out of memory\n");
        return NULL;
    }
    for (int i = 0; i < size; i++) {
        M[(size_t)i * size + i] = 1.0;
    }
    while (text != NULL && *c != '\0') {
        char *end = NULL;
        double v = strtod(c, &end);
        if (end == c || (*end != ',' && *end != '\0') || !isfinite(v) || count >= size) {
            fprintf(stderr, "limber lti: %s needs 1 or %d comma-separated numbers, got '%s'\n", opt,
                    size, text);
            free(M);
            return NULL;
        }
        M[(size_t)count * size + count] = v;
        count++;
        c = *end == ',' ? end + 1 : end;
    }
    if (count == 1) {
        for (int i = 1; i < size; i++) {
            M[(size_t)i * size + i] = M[0];
        }
    } else if (count != 0 && count != size) {
        fprintf(stderr, "limber lti: %s needs 1 or %d numbers, got %d\n", opt, size, count);
        free(M);
        return NULL;
    }
    return M;
}

/* ---- design to diagram (--block) ---------------------------------------------------------- */

/* Names of one port's elements, for the note on standard error: "[a, b]". */
static void port_note(char *buf, size_t size, char **names, int count)
{
    char list[400];
    list_names(names, count, list, sizeof list);
    snprintf(buf, size, "[%s]", list);
}

/* The zero-order-hold discretization of a model with period h: Ad = e^{Ah}, Bd = the integral of
 * e^{As} B over [0, h], Cd = C, Dd = D; exact for inputs held over each period. Both come from
 * the exact time responses of lti.h (one expm of [A B; 0 0] h): column i of e^{Ah} is the
 * impulse response at t = h of (A, I, I), column i of Bd the step response of (A, B, I). */
static int discretize(const lb_lti *md, double h, lb_lti **out)
{
    int n = md->n, m = md->m, rc = CLI_OK;
    lb_lti *dz = lb_lti_model_copy(md), *imp = lb_lti_model_create(NULL, n, n, n),
           *stp = lb_lti_model_create(NULL, n, m, n);
    double *y = malloc(2 * ((size_t)n + 1) * sizeof *y);
    lb_diag d;
    lb_diag_clear(&d);
    *out = NULL;
    if (dz == NULL || imp == NULL || stp == NULL || y == NULL) {
        fprintf(stderr, "limber lti: out of memory\n");
        rc = CLI_BAD_INPUT;
        goto done;
    }
    memcpy(imp->A, md->A, (size_t)n * n * sizeof *y);
    memcpy(stp->A, md->A, (size_t)n * n * sizeof *y);
    memcpy(stp->B, md->B, (size_t)n * m * sizeof *y);
    for (int i = 0; i < n; i++) {
        imp->B[(size_t)i * n + i] = imp->C[(size_t)i * n + i] = stp->C[(size_t)i * n + i] = 1.0;
    }
    for (int i = 0; i < n + m && rc == CLI_OK; i++) {
        lb_status st =
            i < n ? lb_lti_impulse(imp, i, h, 2, y, &d) : lb_lti_step(stp, i - n, h, 2, y, &d);
        if (st != LB_OK) {
            rc = fail_diag(&d);
            break;
        }
        for (int r = 0; r < n; r++) {
            if (i < n) {
                dz->A[(size_t)r * n + i] = y[n + r];
            } else {
                dz->B[(size_t)r * m + (i - n)] = y[n + r];
            }
        }
    }
done:
    lb_lti_model_destroy(imp);
    lb_lti_model_destroy(stp);
    free(y);
    if (rc != CLI_OK) {
        lb_lti_model_destroy(dz);
        return rc;
    }
    *out = dz;
    return CLI_OK;
}

/* Write the linear model md (deviations from u0, y0) as a diagram for src=: its inputs split
 * into n_in inports of the given names and widths, its outputs one outport. */
static int write_block(const lti_run *R, const lb_lti *md, int n_in, const char *const *in_names,
                       const int *widths, const char *out_name)
{
    lti_block b;
    lb_lti *dz = NULL;
    int at = 0, rc;
    char note[2][512];
    memset(&b, 0, sizeof b);
    if (R->a->ts > 0.0 && md->n > 0) {
        rc = discretize(md, R->a->ts, &dz);
        if (rc != CLI_OK) {
            return rc;
        }
        md = dz;
        b.ts = R->a->ts;
    }
    b.name = R->a->command;
    b.n = md->n, b.m = md->m, b.p = md->p;
    b.A = md->A, b.B = md->B, b.C = md->C, b.D = md->D;
    b.n_in = n_in;
    for (int i = 0; i < n_in; i++) {
        b.in[i].name = in_names[i];
        b.in[i].width = widths[i];
        b.in[i].offset = md->u0 == NULL ? NULL : md->u0 + at;
        at += widths[i];
    }
    b.out.name = out_name;
    b.out.width = md->p;
    b.out.offset = md->y0;
    rc = lti_block_write(R->a->block, &b);
    if (rc == CLI_OK) {
        if (b.ts > 0.0) {
            fprintf(stderr, "limber lti: %s: zero-order hold, sample period %g s\n", R->a->block,
                    b.ts);
        }
        port_note(note[0], sizeof note[0], md->inputs, md->m);
        port_note(note[1], sizeof note[1], md->outputs, md->p);
        fprintf(stderr, "limber lti: wrote %s (t = %g, %d states): in %s", R->a->block, md->t,
                md->n, in_names[0]);
        for (int i = 1; i < n_in; i++) {
            fprintf(stderr, ", %s", in_names[i]);
        }
        fprintf(stderr, " = %s; out %s = %s\n", note[0], out_name, note[1]);
    }
    lb_lti_model_destroy(dz);
    return rc;
}

/* The Riccati solver finds a solution whenever the Hamiltonian has n stable eigenvalues, which
 * it also has for an unstabilizable pair whose unstable mode the input cannot reach (B = 0):
 * check that A - B K (kalman: A - L C) is stable, so such a gain is never written. */
static int check_stabilizes(const lb_lti *md, const double *G, int kalman)
{
    int n = md->n, m = md->m, p = md->p, rc = CLI_OK;
    lb_lti *cl = lb_lti_model_create(NULL, n, 0, 0);
    double *re = malloc(((size_t)n + 1) * sizeof *re), *im = malloc(((size_t)n + 1) * sizeof *im);
    lb_diag d;
    lb_diag_clear(&d);
    if (cl == NULL || re == NULL || im == NULL) {
        fprintf(stderr, "limber lti: out of memory\n");
        rc = CLI_BAD_INPUT;
        goto done;
    }
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            double a = md->A[(size_t)i * n + j];
            for (int k = 0; k < (kalman ? p : m); k++) {
                a -= kalman ? G[(size_t)i * p + k] * md->C[(size_t)k * n + j]
                            : md->B[(size_t)i * m + k] * G[(size_t)k * n + j];
            }
            cl->A[(size_t)i * n + j] = a;
        }
    }
    if (lb_lti_poles(cl, re, im, &d) != LB_OK) {
        rc = fail_diag(&d);
        goto done;
    }
    for (int i = 0; i < n; i++) {
        if (!(re[i] < 0.0)) {
            fprintf(stderr,
                    "limber lti: t = %g: the %s gain leaves a pole at %g%+gi of %s unstable: is "
                    "the pair %s?\n",
                    md->t, kalman ? "Kalman" : "LQR", re[i], im[i], kalman ? "A - L C" : "A - B K",
                    kalman ? "(A, C) detectable" : "(A, B) stabilizable");
            rc = CLI_BAD_INPUT;
            break;
        }
    }
done:
    lb_lti_model_destroy(cl);
    free(re);
    free(im);
    return rc;
}

/* The LQR gain K (m x n) and/or the Kalman gain L (n x p) of a plant with the weights given. */
static int design_gains(const lti_run *R, const lb_lti *md, double *K, double *L)
{
    static const char *const opts[] = {"--q", "--r", "--w", "--v"};
    int rc = CLI_OK;
    for (int kalman = 0; kalman < 2 && rc == CLI_OK; kalman++) {
        double *G = kalman ? L : K, *W1, *W2;
        lb_diag d;
        if (G == NULL) {
            continue;
        }
        W1 = diagonal(opts[kalman ? 2 : 0], R->a->weight[kalman ? 2 : 0], md->n);
        W2 = diagonal(opts[kalman ? 3 : 1], R->a->weight[kalman ? 3 : 1], kalman ? md->p : md->m);
        lb_diag_clear(&d);
        if (W1 == NULL || W2 == NULL) {
            rc = CLI_BAD_INPUT;
        } else if ((kalman ? lb_lti_kalman(md, W1, W2, G, NULL, &d)
                           : lb_lti_lqr(md, W1, W2, G, NULL, &d)) != LB_OK) {
            rc = fail_diag(&d);
        } else {
            rc = check_stabilizes(md, G, kalman);
        }
        free(W1);
        free(W2);
    }
    return rc;
}

static int name_all(lb_lti *out, lb_lti_kind kind, char **names, int count, const char *prefix)
{
    char buf[512];
    for (int i = 0; i < count; i++) {
        snprintf(buf, sizeof buf, "%s%s", prefix, names[i]);
        if (lb_lti_model_set_name(out, kind, i, buf) != LB_OK) {
            return 0;
        }
    }
    return 1;
}

/* The design as a linear model, so that one writer (write_block) and lin.json serve all:
 *   lqr:    no states; in x (deviation from x0), out u = u0 - K (x - x0)
 *   kalman: xhat' = (A - L C) xhat + (B - L D) du + L dy; in [u; y], out xhat (+ x0)
 *   lqg:    xhat' = (A - B K - L C + L D K) xhat + L dy, u = u0 - K xhat; in y, out u
 * Returns NULL after printing a message. */
static lb_lti *design_model(const lti_run *R, const lb_lti *md, const char *kind)
{
    int n = md->n, m = md->m, p = md->p;
    int lqr = strcmp(kind, "lqr") == 0, kalman = strcmp(kind, "kalman") == 0;
    double *K = malloc(((size_t)m * n + 1) * sizeof *K),
           *L = malloc(((size_t)n * p + 1) * sizeof *L);
    lb_lti *out = NULL;
    int ok = 0;

    if (K == NULL || L == NULL) {
        fprintf(stderr, "limber lti: out of memory\n");
        goto done;
    }
    if (design_gains(R, md, kalman ? NULL : K, lqr ? NULL : L) != CLI_OK) {
        goto done;
    }
    out = lqr      ? lb_lti_model_create(NULL, 0, n, m)
          : kalman ? lb_lti_model_create(NULL, n, m + p, n)
                   : lb_lti_model_create(NULL, n, p, m);
    if (out == NULL) {
        fprintf(stderr, "limber lti: out of memory\n");
        goto done;
    }
    out->t = md->t;
    if (lqr) {
        for (size_t i = 0; i < (size_t)m * n; i++) {
            out->D[i] = -K[i];
        }
        memcpy(out->u0, md->x0, (size_t)n * sizeof *md->x0);
        memcpy(out->y0, md->u0, (size_t)m * sizeof *md->u0);
        ok = name_all(out, LB_LTI_INPUT, md->states, n, "") &&
             name_all(out, LB_LTI_OUTPUT, md->inputs, m, "");
    } else {
        /* LC[i][j] = (L C)_ij and LD = L D, used by both. */
        for (int i = 0; i < n; i++) {
            for (int j = 0; j < n; j++) {
                double a = md->A[(size_t)i * n + j];
                for (int k = 0; k < p; k++) {
                    a -= L[(size_t)i * p + k] * md->C[(size_t)k * n + j];
                }
                if (!kalman) {
                    for (int k = 0; k < m; k++) {
                        double bk = md->B[(size_t)i * m + k];
                        for (int q = 0; q < p; q++) {
                            bk -= L[(size_t)i * p + q] * md->D[(size_t)q * m + k];
                        }
                        a -= bk * K[(size_t)k * n + j];
                    }
                }
                out->A[(size_t)i * n + j] = a;
            }
        }
        if (kalman) {
            for (int i = 0; i < n; i++) {
                for (int k = 0; k < m; k++) {
                    double bk = md->B[(size_t)i * m + k];
                    for (int q = 0; q < p; q++) {
                        bk -= L[(size_t)i * p + q] * md->D[(size_t)q * m + k];
                    }
                    out->B[(size_t)i * (m + p) + k] = bk;
                }
                for (int q = 0; q < p; q++) {
                    out->B[(size_t)i * (m + p) + m + q] = L[(size_t)i * p + q];
                }
                out->C[(size_t)i * n + i] = 1.0;
            }
            memcpy(out->u0, md->u0, (size_t)m * sizeof *md->u0);
            memcpy(out->u0 + m, md->y0, (size_t)p * sizeof *md->y0);
            memcpy(out->y0, md->x0, (size_t)n * sizeof *md->x0);
            ok = name_all(out, LB_LTI_STATE, md->states, n, "xhat.") &&
                 name_all(out, LB_LTI_INPUT, md->inputs, m, "") &&
                 name_all(out, LB_LTI_OUTPUT, md->states, n, "");
            for (int q = 0; ok && q < p; q++) {
                ok = lb_lti_model_set_name(out, LB_LTI_INPUT, m + q, md->outputs[q]) == LB_OK;
            }
        } else {
            memcpy(out->B, L, (size_t)n * p * sizeof *L);
            for (size_t i = 0; i < (size_t)m * n; i++) {
                out->C[i] = -K[i];
            }
            memcpy(out->u0, md->y0, (size_t)p * sizeof *md->y0);
            memcpy(out->y0, md->u0, (size_t)m * sizeof *md->u0);
            ok = name_all(out, LB_LTI_STATE, md->states, n, "xhat.") &&
                 name_all(out, LB_LTI_INPUT, md->outputs, p, "") &&
                 name_all(out, LB_LTI_OUTPUT, md->inputs, m, "");
        }
    }
    ok = ok && lb_lti_model_add_method(out, "regulator", kind) == LB_OK;
    if (!ok) {
        fprintf(stderr, "limber lti: out of memory\n");
    }
done:
    free(K);
    free(L);
    if (!ok) {
        lb_lti_model_destroy(out);
        return NULL;
    }
    return out;
}

/* lqr and kalman --block: the design at one instant as a diagram. */
static int gain_block(const lti_run *R, int kalman)
{
    int first, last;
    const lb_lti *md = R->set->models[model_range(R, 1, &first, &last)];
    lb_lti *des = design_model(R, md, kalman ? "kalman" : "lqr");
    int rc;
    if (des == NULL) {
        return CLI_BAD_INPUT;
    }
    if (kalman) {
        static const char *const names[] = {"u", "y"};
        int widths[2] = {md->m, md->p};
        rc = write_block(R, des, 2, names, widths, "xhat");
    } else {
        static const char *const names[] = {"x"};
        rc = write_block(R, des, 1, names, &md->n, "u");
    }
    lb_lti_model_destroy(des);
    return rc;
}

/* lqg: the regulator of every model (or the one at --at) as a lin.json; with --block, the
 * regulator of one model as a diagram too. */
static int cmd_lqg(const lti_run *R)
{
    int first, last, rc = CLI_OK;
    lb_lti_set *out = lb_lti_set_create(NULL, R->set->model, R->set->model_hash, NULL);
    char *text = NULL;
    lb_diag d;

    if (out == NULL) {
        fprintf(stderr, "limber lti: out of memory\n");
        return CLI_BAD_INPUT;
    }
    lb_diag_clear(&d);
    model_range(R, R->a->block != NULL, &first, &last);
    for (int k = first; k <= last && rc == CLI_OK; k++) {
        lb_lti *reg = design_model(R, R->set->models[k], "lqg");
        if (reg == NULL) {
            rc = CLI_BAD_INPUT;
        } else if (lb_lti_set_append(out, reg) != LB_OK) {
            fprintf(stderr, "limber lti: out of memory\n");
            rc = CLI_BAD_INPUT;
        }
    }
    if (rc == CLI_OK && R->a->block != NULL) {
        static const char *const names[] = {"y"};
        rc = write_block(R, out->models[0], 1, names, &out->models[0]->m, "u");
    }
    if (rc == CLI_OK && lb_lti_write_string(out, &text, &d) != LB_OK) {
        rc = fail_diag(&d);
    }
    if (rc == CLI_OK) {
        fputs(text, R->f);
    }
    lb_free(out->ctx, text);
    lb_lti_set_destroy(out);
    return rc;
}

/* reduce --block: a reduced regulator (its methods name "regulator") keeps the regulator's
 * ports, measurements y in and commands u out; any other model is a plant, u in and y out. */
static int reduce_block(const lti_run *R, const lb_lti *red)
{
    int regulator = 0;
    const char *in_name, *out_name;
    for (int i = 0; i < red->n_methods; i++) {
        regulator |= strcmp(red->method_blocks[i], "regulator") == 0;
    }
    in_name = regulator ? "y" : "u";
    out_name = regulator ? "u" : "y";
    return write_block(R, red, 1, &in_name, &red->m, out_name);
}

/* lqr: rows "t,input,k[state]..." ; kalman: rows "t,state,l[output]...". */
static int cmd_gain(const lti_run *R, int kalman)
{
    static const char *const opts[] = {"--q", "--r", "--w", "--v"};
    int first, last, rc = CLI_OK;
    model_range(R, R->a->block != NULL, &first, &last);
    for (int k = first; k <= last && rc == CLI_OK; k++) {
        const lb_lti *md = R->set->models[k];
        int rows = kalman ? md->n : md->m, cols = kalman ? md->p : md->n;
        double *W1 = diagonal(opts[kalman ? 2 : 0], R->a->weight[kalman ? 2 : 0], md->n);
        double *W2 =
            diagonal(opts[kalman ? 3 : 1], R->a->weight[kalman ? 3 : 1], kalman ? md->p : md->m);
        double *G = malloc(((size_t)rows * (size_t)cols + 1) * sizeof *G);
        lb_diag d;
        lb_diag_clear(&d);
        if (W1 == NULL || W2 == NULL || G == NULL) {
            rc = CLI_BAD_INPUT;
        } else if ((kalman ? lb_lti_kalman(md, W1, W2, G, NULL, &d)
                           : lb_lti_lqr(md, W1, W2, G, NULL, &d)) != LB_OK) {
            rc = fail_diag(&d);
        } else {
            char **rn = kalman ? md->states : md->inputs, **cn = kalman ? md->outputs : md->states;
            if (k == first) {
                fprintf(R->f, "t,%s", kalman ? "state" : "input");
                for (int j = 0; j < cols; j++) {
                    fprintf(R->f, ",%s", cn[j]);
                }
                fputc('\n', R->f);
            }
            for (int i = 0; i < rows; i++) {
                put_num(R->f, md->t);
                fprintf(R->f, ",%s", rn[i]);
                for (int j = 0; j < cols; j++) {
                    fputc(',', R->f);
                    put_num(R->f, G[(size_t)i * cols + j]);
                }
                fputc('\n', R->f);
            }
        }
        free(W1);
        free(W2);
        free(G);
    }
    if (rc == CLI_OK && R->a->block != NULL) {
        rc = gain_block(R, kalman);
    }
    return rc;
}

/* The Hankel singular values of one model on standard error, the kept ones first. */
static void print_hsv(const lb_lti *md, const double *hsv, int order)
{
    fprintf(stderr, "limber lti: t = %g: Hankel singular values", md->t);
    for (int i = 0; i < md->n; i++) {
        fprintf(stderr, "%s %.6g", i == order ? " |" : "", hsv[i]);
    }
    fprintf(stderr, " (%d kept)\n", order);
}

/* reduce: every model of the file (or the one at --at) to --order states, as a lin.json written
 * the same way lb_lti_save writes it. */
static int cmd_reduce(const lti_run *R)
{
    const lti_args *a = R->a;
    int first, last, rc = CLI_OK;
    lb_lti_set *out;
    char *text = NULL;
    lb_diag d;

    if (!a->has_order) {
        fprintf(stderr, "limber lti: reduce needs --order K (a whole number >= 0)\n");
        return CLI_BAD_INPUT;
    }
    out = lb_lti_set_create(R->set->ctx, R->set->model, R->set->model_hash, NULL);
    if (out == NULL) {
        fprintf(stderr, "limber lti: out of memory\n");
        return CLI_BAD_INPUT;
    }
    lb_diag_clear(&d);
    model_range(R, a->block != NULL, &first, &last);
    for (int k = first; k <= last && rc == CLI_OK; k++) {
        const lb_lti *md = R->set->models[k];
        double *hsv = malloc(((size_t)md->n + 1) * sizeof *hsv);
        lb_lti *red = NULL;
        if (hsv == NULL) {
            fprintf(stderr, "limber lti: out of memory\n");
            rc = CLI_BAD_INPUT;
        } else if (lb_lti_reduce(md, (int)a->order, &red, hsv, &d) != LB_OK) {
            rc = fail_diag(&d);
        } else if (lb_lti_set_append(out, red) != LB_OK) {
            fprintf(stderr, "limber lti: out of memory\n");
            rc = CLI_BAD_INPUT;
        } else {
            print_hsv(md, hsv, (int)a->order);
        }
        free(hsv);
    }
    if (rc == CLI_OK && a->block != NULL) {
        rc = reduce_block(R, out->models[0]);
    }
    if (rc == CLI_OK && lb_lti_write_string(out, &text, &d) != LB_OK) {
        rc = fail_diag(&d);
    }
    if (rc == CLI_OK) {
        fputs(text, R->f);
    }
    lb_free(out->ctx, text);
    lb_lti_set_destroy(out);
    return rc;
}

/* ---- arguments ------------------------------------------------------------------------------ */

#define LTI(field) offsetof(lti_args, field)

/* Every command: the file's models and the pair. */
static const cli_opt lti_opts_all[] = {
    {.name = "input",
     .kind = CLI_STRING,
     .metavar = "NAME",
     .offset = LTI(input),
     .help = "the input of the pair (default: the first; tf, bode, step\n"
             "and impulse: every pair)"},
    {.name = "output",
     .kind = CLI_STRING,
     .metavar = "NAME",
     .offset = LTI(output),
     .help = "the output of the pair (default as for --input)"},
    {.name = "at",
     .kind = CLI_NUMBER,
     .metavar = "T",
     .offset = LTI(at),
     .help = "use the model nearest time T (default: all for\n"
             "tf/poles/zeros/margins/modes, the first for curves)"},
    {.name = "output-file",
     .letter = 'o',
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = LTI(out_file),
     .help = "write to FILE instead of standard output"},
    {0}};

static const cli_opt lti_opts_w[] = {{.name = "w-min",
                                      .kind = CLI_NUMBER,
                                      .metavar = "W",
                                      .offset = LTI(w_min),
                                      .help = "lowest frequency in rad/s"},
                                     {.name = "w-max",
                                      .kind = CLI_NUMBER,
                                      .metavar = "W",
                                      .offset = LTI(w_max),
                                      .help = "highest frequency in rad/s"},
                                     {0}};

static const cli_opt lti_opts_points[] = {
    {.name = "points",
     .kind = CLI_WHOLE,
     .metavar = "N",
     .offset = LTI(points),
     .min = 2,
     .max = 10000000L,
     .help = "number of points (bode 400, step/impulse 1001)"},
    {0}};

static const cli_opt lti_opts_curve[] = {
    {.name = "t-end",
     .kind = CLI_NUMBER,
     .metavar = "T",
     .offset = LTI(t_end),
     .help = "end of the time response (default from the poles)"},
    {0}};

static const cli_opt lti_tf_opts[] = {{.kind = CLI_INCLUDE, .include = lti_opts_all}, {0}};

static const cli_opt lti_opts_plot[] = {{.name = "plot",
                                         .kind = CLI_STRING,
                                         .metavar = "FILE",
                                         .offset = LTI(plot),
                                         .help = "also draw the table as FILE.png, .svg or .pdf"},
                                        {0}};

static const cli_opt lti_poles_opts[] = {{.kind = CLI_INCLUDE, .include = lti_opts_all},
                                         {.kind = CLI_INCLUDE, .include = lti_opts_plot},
                                         {0}};

static const cli_opt lti_bode_opts[] = {{.kind = CLI_INCLUDE, .include = lti_opts_all},
                                        {.kind = CLI_INCLUDE, .include = lti_opts_w},
                                        {.kind = CLI_INCLUDE, .include = lti_opts_points},
                                        {.kind = CLI_INCLUDE, .include = lti_opts_plot},
                                        {0}};

static const cli_opt lti_time_opts[] = {{.kind = CLI_INCLUDE, .include = lti_opts_all},
                                        {.kind = CLI_INCLUDE, .include = lti_opts_curve},
                                        {.kind = CLI_INCLUDE, .include = lti_opts_points},
                                        {.kind = CLI_INCLUDE, .include = lti_opts_plot},
                                        {0}};

static const cli_opt lti_margins_opts[] = {
    {.kind = CLI_INCLUDE, .include = lti_opts_all},
    {.kind = CLI_INCLUDE, .include = lti_opts_w},
    {.kind = CLI_INCLUDE, .include = lti_opts_plot},
    {.name = "all",
     .kind = CLI_FLAG,
     .offset = LTI(all),
     .help = "list every crossing instead of the margins"},
    {.name = "worst",
     .kind = CLI_FLAG,
     .offset = LTI(worst),
     .help = "the worst instant of each margin instead"},
    {.name = "pm-min",
     .kind = CLI_NUMBER,
     .metavar = "DEG",
     .offset = LTI(pm_min),
     .help = "requirement |phase margin| >= DEG; exit 3 when it fails"},
    {.name = "gm-min",
     .kind = CLI_NUMBER,
     .metavar = "DB",
     .offset = LTI(gm_min),
     .help = "requirement upper gain margin >= DB; exit 3 when it fails"},
    {.name = "gm-low-max",
     .kind = CLI_NUMBER,
     .metavar = "DB",
     .offset = LTI(gm_low_max),
     .help = "requirement lower gain margin <= DB < 0; exit 3 when it\n"
             "fails (any requirement also needs a stable closed loop)"},
    {.name = "drift-max",
     .kind = CLI_NUMBER,
     .metavar = "SIGMA",
     .offset = LTI(drift_max),
     .help = "closed-loop poles with re < SIGMA (1/s) count as stable\n(default 0)"},
    {0}};

static const cli_opt lti_modes_opts[] = {{.kind = CLI_INCLUDE, .include = lti_opts_all},
                                         {.name = "top",
                                          .kind = CLI_WHOLE,
                                          .metavar = "K",
                                          .offset = LTI(top),
                                          .min = 1,
                                          .max = 1000000L,
                                          .help = "states listed per mode (default 3)"},
                                         {0}};

/* lqr, kalman, lqg and reduce: the design as a diagram (docs/lti.md "Design to diagram"). */
static const cli_opt lti_opts_block[] = {
    {.name = "block",
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = LTI(block),
     .help = "also write the design, at one instant (--at), as a\n"
             "diagram FILE.xml or FILE.json for <subsystem src=\"FILE\"/>"},
    {.name = "ts",
     .kind = CLI_NUMBER,
     .metavar = "T",
     .offset = LTI(ts),
     .help = "--block: a DiscreteStateSpace with sample period T, the\n"
             "zero-order-hold discretization (default: continuous)"},
    {0}};

static const cli_opt lti_lqr_opts[] = {
    {.kind = CLI_INCLUDE, .include = lti_opts_all},
    {.kind = CLI_INCLUDE, .include = lti_opts_block},
    {.name = "q",
     .kind = CLI_STRING,
     .metavar = "LIST",
     .offset = LTI(weight[0]),
     .help = "diagonal of Q (default 1; one value applies to every entry)"},
    {.name = "r",
     .kind = CLI_STRING,
     .metavar = "LIST",
     .offset = LTI(weight[1]),
     .help = "diagonal of R (default 1)"},
    {0}};

static const cli_opt lti_kalman_opts[] = {
    {.kind = CLI_INCLUDE, .include = lti_opts_all},
    {.kind = CLI_INCLUDE, .include = lti_opts_block},
    {.name = "w",
     .kind = CLI_STRING,
     .metavar = "LIST",
     .offset = LTI(weight[2]),
     .help = "diagonal of the process noise covariance W (default 1)"},
    {.name = "v",
     .kind = CLI_STRING,
     .metavar = "LIST",
     .offset = LTI(weight[3]),
     .help = "diagonal of the measurement noise covariance V (default 1)"},
    {0}};

/* lqg: both designs' weights (the Kalman table's entries after its own includes). */
static const cli_opt lti_lqg_opts[] = {{.kind = CLI_INCLUDE, .include = lti_lqr_opts},
                                       {.kind = CLI_INCLUDE, .include = lti_kalman_opts + 2},
                                       {0}};

static const cli_opt lti_reduce_opts[] = {
    {.kind = CLI_INCLUDE, .include = lti_opts_all},
    {.kind = CLI_INCLUDE, .include = lti_opts_block},
    {.name = "order",
     .kind = CLI_WHOLE,
     .metavar = "K",
     .offset = LTI(order),
     .min = 0,
     .max = 1000000L,
     .help = "states kept (Hankel singular values on standard error)"},
    {0}};

#undef LTI

#define LTI_EXIT "Exit codes: 0 success, 1 numerical failure, 2 bad input or usage.\n"

/* Every command takes one lin.json file. */
#define LTI_FILE .pos_name = "lin.json file", .min_pos = 1, .max_pos = 1

const cli_command cli_cmd_lti_sub[] = {
    {.name = "lti tf",
     .synopsis = "LIN.json [options]",
     .summary = "numerator and denominator of each input/output pair",
     .opts = lti_tf_opts,
     LTI_FILE},
    {.name = "lti poles",
     .synopsis = "LIN.json [options]",
     .summary = "eigenvalues of A, one row per model: t,re1,im1,...",
     .opts = lti_poles_opts,
     LTI_FILE},
    {.name = "lti zeros",
     .synopsis = "LIN.json [options]",
     .summary = "transmission zeros of a pair, one row per model",
     .opts = lti_tf_opts,
     LTI_FILE},
    {.name = "lti bode",
     .synopsis = "LIN.json [options]",
     .summary = "frequency response: w,mag_db,phase_deg (phase unwrapped)",
     .opts = lti_bode_opts,
     LTI_FILE},
    {.name = "lti nichols",
     .synopsis = "LIN.json [options]",
     .summary = "the same table as bode, drawn (--plot) as magnitude against phase",
     .opts = lti_bode_opts,
     LTI_FILE},
    {.name = "lti margins",
     .synopsis = "LIN.json [options]",
     .summary = "gain and phase margins of a loop transfer (negative feedback)",
     .opts = lti_margins_opts,
     LTI_FILE,
     .epilog = "Exit codes: 0 success, 1 numerical failure, 2 bad input or usage, 3 a margin\n"
               "requirement fails.\n"},
    {.name = "lti step",
     .synopsis = "LIN.json [options]",
     .summary = "unit step response: t,y",
     .opts = lti_time_opts,
     LTI_FILE},
    {.name = "lti impulse",
     .synopsis = "LIN.json [options]",
     .summary = "unit impulse response: t,y",
     .opts = lti_time_opts,
     LTI_FILE},
    {.name = "lti modes",
     .synopsis = "LIN.json [options]",
     .summary = "natural frequency, damping and dominant states of each mode",
     .opts = lti_modes_opts,
     LTI_FILE},
    {.name = "lti lqr",
     .synopsis = "LIN.json [options]",
     .summary = "LQR state-feedback gain K (u = -K x), one row per input",
     .opts = lti_lqr_opts,
     LTI_FILE},
    {.name = "lti kalman",
     .synopsis = "LIN.json [options]",
     .summary = "steady-state Kalman gain L, one row per state",
     .opts = lti_kalman_opts,
     LTI_FILE},
    {.name = "lti lqg",
     .synopsis = "LIN.json [options]",
     .summary = "LQG regulator (Kalman estimator + LQR gain): writes its lin.json",
     .opts = lti_lqg_opts,
     LTI_FILE},
    {.name = "lti reduce",
     .synopsis = "LIN.json --order K [options]",
     .summary = "balanced truncation to --order K states: writes lin.json",
     .opts = lti_reduce_opts,
     LTI_FILE},
    {0}};

/* The subcommands, compare last, NULL-terminated: for the overview and completion. */
const cli_command *const cli_cmd_lti_all[] = {
    &cli_cmd_lti_sub[0],  &cli_cmd_lti_sub[1],  &cli_cmd_lti_sub[2],
    &cli_cmd_lti_sub[3],  &cli_cmd_lti_sub[4],  &cli_cmd_lti_sub[5],
    &cli_cmd_lti_sub[6],  &cli_cmd_lti_sub[7],  &cli_cmd_lti_sub[8],
    &cli_cmd_lti_sub[9],  &cli_cmd_lti_sub[10], &cli_cmd_lti_sub[11],
    &cli_cmd_lti_sub[12], &cli_cmd_lti_compare, NULL};

static const cli_opt lti_opts_none[] = {{0}};

const cli_command cli_cmd_lti = {.name = "lti",
                                 .synopsis = "COMMAND LIN.json [options]",
                                 .summary = "linear analysis: tf, poles, zeros, bode, margins, ...",
                                 .opts = lti_opts_none};

/* limber lti --help: the commands; each has its own --help. */
static void lti_overview(FILE *f)
{
    fprintf(f, "usage: limber lti COMMAND LIN.json [options]\ncommands:\n");
    for (int i = 0; cli_cmd_lti_all[i]; i++) {
        fprintf(f, "  %-10s%s\n", cli_cmd_lti_all[i]->name + 4, cli_cmd_lti_all[i]->summary);
    }
    fprintf(f, "limber lti COMMAND --help shows the options of a command.\n" LTI_EXIT);
}

static void finish_args(lti_args *a)
{
    a->has_at = !isnan(a->at);
    a->has_order = a->order >= 0;
    a->has_pm_min = !isnan(a->pm_min);
    a->has_gm_min = !isnan(a->gm_min);
    a->has_gm_low_max = !isnan(a->gm_low_max);
    a->has_req = a->has_pm_min || a->has_gm_min || a->has_gm_low_max;
}

static int parse_args(const cli_command *cmd, int argc, char **argv, lti_args *a)
{
    cli_common c;
    int rc;
    memset(a, 0, sizeof *a);
    a->at = a->pm_min = a->gm_min = a->gm_low_max = a->ts = NAN;
    a->order = -1;
    cli_common_init(&c);
    rc = cli_opts_parse(cmd, argc, argv, a, &c);
    if (rc == CLI_OK) {
        a->file = c.args.val[0];
    }
    cli_common_free(&c);
    if (rc != CLI_OK) {
        return rc;
    }
    a->command = cmd->name + 4;
    finish_args(a);
    if (a->all && a->worst) {
        fprintf(stderr, "limber lti: margins takes --all or --worst, not both\n");
        return CLI_BAD_INPUT;
    }
    if (!isnan(a->ts) && !(a->ts > 0.0 && a->block != NULL)) {
        fprintf(stderr, "limber lti: --ts needs a sample period > 0 and --block, got %g%s\n", a->ts,
                a->block == NULL ? " without --block" : "");
        return CLI_BAD_INPUT;
    }
    a->ts = isnan(a->ts) ? 0.0 : a->ts;
    return CLI_OK;
}

/* Resolve --input/--output (and, for commands about a pair, that there is one) in every model
 * before printing anything, so a bad name never leaves a half-written table. */
static int check_names(const lti_run *R, int needs_pair)
{
    for (int k = 0; k < R->set->n; k++) {
        const lb_lti *md = R->set->models[k];
        int idx;
        if (((needs_pair || R->a->input != NULL) && !pick(R, md, 1, 1, &idx)) ||
            ((needs_pair || R->a->output != NULL) && !pick(R, md, 0, 1, &idx))) {
            return 0;
        }
    }
    return 1;
}

static int dispatch(const lti_run *R)
{
    const char *c = R->a->command;
    if (!check_names(R, strcmp(c, "poles") != 0 && strcmp(c, "modes") != 0 &&
                            strcmp(c, "reduce") != 0)) {
        return CLI_BAD_INPUT;
    }
    if (strcmp(c, "tf") == 0) {
        return cmd_tf(R);
    }
    if (strcmp(c, "poles") == 0 || strcmp(c, "zeros") == 0) {
        return print_roots(R, c[0] == 'z');
    }
    if (strcmp(c, "bode") == 0 || strcmp(c, "nichols") == 0) {
        return cmd_bode(R);
    }
    if (strcmp(c, "margins") == 0) {
        return cmd_margins(R);
    }
    if (strcmp(c, "step") == 0 || strcmp(c, "impulse") == 0) {
        return cmd_time(R, c[0] == 'i');
    }
    if (strcmp(c, "lqr") == 0 || strcmp(c, "kalman") == 0) {
        return cmd_gain(R, c[0] == 'k');
    }
    if (strcmp(c, "lqg") == 0) {
        return cmd_lqg(R);
    }
    if (strcmp(c, "reduce") == 0) {
        return cmd_reduce(R);
    }
    return cmd_modes(R);
}

/* --plot: the table goes to memory, then to its usual place and to the picture. */
static int lti_plot(lti_run *R)
{
    char *text = NULL;
    size_t len = 0;
    FILE *to = R->f, *mem = open_memstream(&text, &len);
    int rc;
    if (!mem) {
        fprintf(stderr, "limber lti: out of memory\n");
        return CLI_BAD_INPUT;
    }
    R->f = mem;
    rc = dispatch(R);
    R->f = to;
    if (fclose(mem) != 0 && rc == CLI_OK) {
        fprintf(stderr, "limber lti: out of memory\n");
        rc = CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        fwrite(text, 1, len, to);
        cli_plot_lti_src src = {R->set, R->a->has_at, R->a->at, R->a->input, R->a->output};
        rc = cli_plot_lti(R->a->command, text, R->a->plot, R->a->file, &src);
    }
    free(text);
    return rc;
}

int cmd_lti(int argc, char **argv)
{
    const cli_command *cmd = NULL;
    lti_args a;
    lti_run R;
    lb_diag d;
    int rc;

    if (argc > 1 && strcmp(argv[1], "compare") == 0) {
        return cmd_lti_compare(argc - 1, argv + 1);
    }
    if (argc > 1 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
        lti_overview(stdout);
        return CLI_OK;
    }
    if (argc < 2 || argv[1][0] == '-') {
        fprintf(stderr, "limber lti: the command comes first: limber lti COMMAND LIN.json "
                        "[options]\n");
        lti_overview(stderr);
        return CLI_BAD_INPUT;
    }
    for (const cli_command *c = cli_cmd_lti_sub; c->name; c++) {
        cmd = strcmp(c->name + 4, argv[1]) == 0 ? c : cmd;
    }
    if (!cmd) {
        const char *names[16];
        const char *s;
        int n = 0;
        for (; cli_cmd_lti_all[n] && n < 16; n++) {
            names[n] = cli_cmd_lti_all[n]->name + 4;
        }
        s = cli_suggest(argv[1], names, n);
        fprintf(stderr, "limber lti: unknown command '%s'", argv[1]);
        fprintf(stderr, s ? "; did you mean '%s'?\n" : "\n", s);
        lti_overview(stderr);
        return CLI_BAD_INPUT;
    }
    rc = parse_args(cmd, argc - 1, argv + 1, &a);
    if (rc != CLI_OK) {
        return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
    }
    if (a.plot && !cli_plot_lti_ok(a.plot)) {
        return CLI_BAD_INPUT;
    }
    memset(&R, 0, sizeof R);
    R.a = &a;
    lb_diag_clear(&d);
    if (lb_lti_load(NULL, a.file, &R.set, &d) != LB_OK) {
        cli_print_diag(&d);
        return CLI_BAD_INPUT;
    }
    R.f = stdout;
    if (a.out_file != NULL) {
        R.f = fopen(a.out_file, "w");
        if (R.f == NULL) {
            fprintf(stderr, "limber lti: cannot write '%s'\n", a.out_file);
            lb_lti_set_destroy(R.set);
            return CLI_BAD_INPUT;
        }
    }
    if (a.plot) {
        rc = lti_plot(&R);
    } else {
        rc = dispatch(&R);
    }
    if (R.f != stdout && fclose(R.f) != 0 && rc == CLI_OK) {
        fprintf(stderr, "limber lti: cannot write '%s'\n", a.out_file);
        rc = CLI_BAD_INPUT;
    }
    lb_lti_set_destroy(R.set);
    return rc;
}
