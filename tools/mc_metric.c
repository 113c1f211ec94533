/*
 * Per-run metrics of limber mc (docs/montecarlo.md, "Metrics"): NAME=KIND(SIGNAL[,X[,Y]]), each
 * a number computed from one run's output rows as they stream by, with the signal taken as
 * the straight line between two rows (as the statistics instants are):
 *
 *   max_abs(s), max(s), min(s)      over every row
 *   at(s,T)                         the value at T (interpolated)
 *   time_above(s,X), time_below(s,X) the time s spends above (below) X
 *   rms(s,T0,T1)                    sqrt of the mean of s^2 over [T0, T1] (exact integral of
 *                                   the square of the straight lines)
 *   first_above(s,X), first_below(s,X) the first time s is above (below) X; nan when never
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/mc.h"

static const struct {
    const char *name, *form;
    mc_metric_kind kind;
    int n_numbers;
} kinds[] = {
    {"max_abs", "max_abs(SIGNAL)", MC_METRIC_MAX_ABS, 0},
    {"max", "max(SIGNAL)", MC_METRIC_MAX, 0},
    {"min", "min(SIGNAL)", MC_METRIC_MIN, 0},
    {"at", "at(SIGNAL,T)", MC_METRIC_AT, 1},
    {"time_above", "time_above(SIGNAL,X)", MC_METRIC_TIME_ABOVE, 1},
    {"time_below", "time_below(SIGNAL,X)", MC_METRIC_TIME_BELOW, 1},
    {"rms", "rms(SIGNAL,T0,T1)", MC_METRIC_RMS, 2},
    {"first_above", "first_above(SIGNAL,X)", MC_METRIC_FIRST_ABOVE, 1},
    {"first_below", "first_below(SIGNAL,X)", MC_METRIC_FIRST_BELOW, 1},
};
enum { N_KINDS = sizeof kinds / sizeof kinds[0] };

static const char forms[] = "max_abs(SIGNAL), max(SIGNAL), min(SIGNAL), at(SIGNAL,T), "
                            "time_above(SIGNAL,X), time_below(SIGNAL,X), rms(SIGNAL,T0,T1), "
                            "first_above(SIGNAL,X) or first_below(SIGNAL,X)";

static int is_name(const char *s, size_t len)
{
    if (len == 0 || !((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z') || *s == '_')) {
        return 0;
    }
    for (size_t k = 0; k < len; k++) {
        char ch = s[k];
        if (!((ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') ||
              ch == '_')) {
            return 0;
        }
    }
    return 1;
}

/* s[0..len-1] without the spaces around it, as a new string. */
static char *trimmed(const char *s, size_t len)
{
    while (len > 0 && (*s == ' ' || *s == '\t')) {
        s++;
        len--;
    }
    while (len > 0 && (s[len - 1] == ' ' || s[len - 1] == '\t')) {
        len--;
    }
    return strndup(s, len);
}

int mc_metric_parse(mc_metric *m, const char *text, const char *where)
{
    const char *eq = strchr(text, '='), *open, *close, *p;
    char *fields[4] = {NULL, NULL, NULL, NULL};
    int n = 0, k, rc = CLI_BAD_INPUT;
    char prefix[600];
    memset(m, 0, sizeof *m);
    if (where) {
        snprintf(prefix, sizeof prefix, "%s: error: metric", where);
    } else {
        snprintf(prefix, sizeof prefix, "limber mc: --metric");
    }
    if (!eq || !is_name(text, (size_t)(eq - text))) {
        fprintf(stderr,
                "%s needs NAME=KIND(SIGNAL,...) (for example peak=max_abs(theta)), got '%s'\n",
                prefix, text);
        return CLI_BAD_INPUT;
    }
    m->name = strndup(text, (size_t)(eq - text));
    m->text = strdup(eq + 1);
    open = strchr(eq + 1, '(');
    close = strrchr(eq + 1, ')');
    if (!m->name || !m->text) {
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_BAD_INPUT;
    }
    if (!open || !close || close < open || close[1] != 0) {
        fprintf(stderr, "%s %s: expected %s, got '%s'\n", prefix, m->name, forms, eq + 1);
        return CLI_BAD_INPUT;
    }
    {
        char *kind = trimmed(eq + 1, (size_t)(open - eq - 1));
        for (k = 0; kind && k < N_KINDS && strcmp(kinds[k].name, kind) != 0; k++) {
        }
        if (!kind || k == N_KINDS) {
            fprintf(stderr, "%s %s: unknown metric '%s'; use %s\n", prefix, m->name,
                    kind ? kind : "", forms);
            free(kind);
            return CLI_BAD_INPUT;
        }
        free(kind);
    }
    m->kind = kinds[k].kind;
    for (p = open + 1; n < 4;) {
        const char *comma = memchr(p, ',', (size_t)(close - p));
        const char *stop = comma ? comma : close;
        fields[n++] = trimmed(p, (size_t)(stop - p));
        if (!comma) {
            break;
        }
        p = comma + 1;
    }
    if (n != kinds[k].n_numbers + 1 || !fields[0] || fields[0][0] == 0) {
        fprintf(stderr, "%s %s: %s needs a signal and %d number%s, got '%s'\n", prefix, m->name,
                kinds[k].form, kinds[k].n_numbers, kinds[k].n_numbers == 1 ? "" : "s", eq + 1);
        goto done;
    }
    m->signal = fields[0];
    fields[0] = NULL;
    for (int j = 1; j < n; j++) {
        char *end = NULL;
        errno = 0;
        m->x[j - 1] = strtod(fields[j], &end);
        if (!fields[j] || end == fields[j] || *end != 0 || errno != 0 || !isfinite(m->x[j - 1])) {
            fprintf(stderr, "%s %s: '%s' is not a number (in '%s')\n", prefix, m->name,
                    fields[j] ? fields[j] : "", eq + 1);
            goto done;
        }
    }
    if (m->kind == MC_METRIC_RMS && !(m->x[0] < m->x[1])) {
        fprintf(stderr, "%s %s: rms(SIGNAL,T0,T1) needs T0 < T1, got T0 = %.17g, T1 = %.17g\n",
                prefix, m->name, m->x[0], m->x[1]);
        goto done;
    }
    rc = CLI_OK;
done:
    for (int j = 0; j < 4; j++) {
        free(fields[j]);
    }
    return rc;
}

void mc_metric_free(mc_metric *m)
{
    free(m->name);
    free(m->text);
    free(m->signal);
    memset(m, 0, sizeof *m);
}

static int same_instant(double a, double b)
{
    return fabs(a - b) <= 1e-9 * fmax(1.0, fmax(fabs(a), fabs(b)));
}

void mc_metric_start(const mc_metric *m, mc_metric_state *s)
{
    memset(s, 0, sizeof *s);
    switch (m->kind) {
    case MC_METRIC_MAX_ABS:
    case MC_METRIC_MAX:
        s->acc = -INFINITY;
        break;
    case MC_METRIC_MIN:
        s->acc = INFINITY;
        break;
    case MC_METRIC_AT:
    case MC_METRIC_FIRST_ABOVE:
    case MC_METRIC_FIRST_BELOW:
        s->acc = NAN;
        break;
    default:
        s->acc = 0.0;
        break;
    }
}

static int beyond(const mc_metric *m, double v)
{
    return m->kind == MC_METRIC_FIRST_ABOVE || m->kind == MC_METRIC_TIME_ABOVE ? v > m->x[0]
                                                                               : v < m->x[0];
}

/* Where the straight line from (t0, v0) to (t1, v1) reaches x. */
static double crossing(double t0, double v0, double t1, double v1, double x)
{
    return t0 + (x - v0) / (v1 - v0) * (t1 - t0);
}

void mc_metric_row(const mc_metric *m, mc_metric_state *s, double t, double v, int have_prev,
                   double tp, double vp)
{
    if (!have_prev) {
        s->t_first = t;
    }
    s->t_last = t;
    switch (m->kind) {
    case MC_METRIC_MAX_ABS:
        v = fabs(v);
        /* fall through */
    case MC_METRIC_MAX:
        s->acc = isnan(v) || isnan(s->acc) ? NAN : fmax(s->acc, v);
        return;
    case MC_METRIC_MIN:
        s->acc = isnan(v) || isnan(s->acc) ? NAN : fmin(s->acc, v);
        return;
    case MC_METRIC_AT:
        if (s->got) {
            return;
        }
        if (same_instant(t, m->x[0])) {
            s->acc = v;
            s->got = 1;
        } else if (have_prev && t > m->x[0] && m->x[0] > tp) {
            s->acc = vp + (m->x[0] - tp) / (t - tp) * (v - vp);
            s->got = 1;
        }
        return;
    case MC_METRIC_FIRST_ABOVE:
    case MC_METRIC_FIRST_BELOW:
        if (s->got || !beyond(m, v)) {
            return;
        }
        s->acc = have_prev ? crossing(tp, vp, t, v, m->x[0]) : t;
        s->got = 1;
        return;
    case MC_METRIC_TIME_ABOVE:
    case MC_METRIC_TIME_BELOW:
        if (!have_prev) {
            return;
        }
        if (beyond(m, vp) && beyond(m, v)) {
            s->acc += t - tp;
        } else if (beyond(m, vp)) {
            s->acc += crossing(tp, vp, t, v, m->x[0]) - tp;
        } else if (beyond(m, v)) {
            s->acc += t - crossing(tp, vp, t, v, m->x[0]);
        }
        return;
    case MC_METRIC_RMS: {
        /* The integral of the square of the straight line over the part of [tp, t] inside
         * [T0, T1]: h (a^2 + a b + b^2) / 3 with a, b its ends. */
        double lo = fmax(tp, m->x[0]), hi = fmin(t, m->x[1]), a, b;
        if (!have_prev || !(hi > lo)) {
            return;
        }
        a = vp + (lo - tp) / (t - tp) * (v - vp);
        b = vp + (hi - tp) / (t - tp) * (v - vp);
        s->acc += (hi - lo) * (a * a + a * b + b * b) / 3.0;
        return;
    }
    }
}

int mc_metric_finish(const mc_metric *m, const mc_metric_state *s, double *value, char *err,
                     size_t size)
{
    switch (m->kind) {
    case MC_METRIC_AT:
        if (!s->got) {
            snprintf(err, size,
                     "metric %s: at(%s,%.17g) is outside the run's output rows (the last at t = "
                     "%.17g)",
                     m->name, m->signal, m->x[0], s->t_last);
            return -1;
        }
        break;
    case MC_METRIC_RMS:
        if (!(s->t_first <= m->x[0] || same_instant(s->t_first, m->x[0])) ||
            !(s->t_last >= m->x[1] || same_instant(s->t_last, m->x[1]))) {
            snprintf(err, size,
                     "metric %s: rms(%s,%.17g,%.17g) needs output rows from t = %.17g to %.17g "
                     "(the run's are from %.17g to %.17g)",
                     m->name, m->signal, m->x[0], m->x[1], m->x[0], m->x[1], s->t_first, s->t_last);
            return -1;
        }
        *value = sqrt(s->acc / (m->x[1] - m->x[0]));
        return 0;
    default:
        break;
    }
    *value = s->acc;
    return 0;
}

/* ---- the campaign's statistics of a metric ---- */

static int cmp_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

double mc_percentile(const double *sorted, long n, double p)
{
    double h, lo;
    long k;
    if (n == 0) {
        return NAN;
    }
    /* Linear between the closest ranks (Hyndman and Fan's type 7, numpy's default). */
    h = (double)(n - 1) * p / 100.0;
    lo = floor(h);
    k = (long)lo;
    if (k + 1 >= n) {
        return sorted[n - 1];
    }
    return sorted[k] + (h - lo) * (sorted[k + 1] - sorted[k]);
}

int mc_column_stats(const double *v, const long *run, long n, const double *pct, int n_pct,
                    mc_column *out, double *pct_out)
{
    double *sorted = malloc((size_t)n * sizeof *sorted + 1);
    long m = 0;
    if (!sorted) {
        return -1;
    }
    memset(out, 0, sizeof *out);
    lb_mc_stat_init(&out->stat);
    out->min_run = out->max_run = -1;
    for (long k = 0; k < n; k++) {
        if (isnan(v[k])) {
            out->missing++;
            continue;
        }
        lb_mc_stat_add(&out->stat, v[k]);
        sorted[m++] = v[k];
        /* The lowest-numbered run of each extreme (the rows come in run order). */
        if (out->min_run < 0 || v[k] < out->stat_min ||
            (v[k] == out->stat_min && run[k] < out->min_run)) {
            out->stat_min = v[k];
            out->min_run = run[k];
        }
        if (out->max_run < 0 || v[k] > out->stat_max ||
            (v[k] == out->stat_max && run[k] < out->max_run)) {
            out->stat_max = v[k];
            out->max_run = run[k];
        }
    }
    qsort(sorted, (size_t)m, sizeof *sorted, cmp_double);
    for (int j = 0; j < n_pct; j++) {
        pct_out[j] = mc_percentile(sorted, m, pct[j]);
    }
    free(sorted);
    return 0;
}
