/*
 * Exact statistics of Monte Carlo campaigns (limber/mc.h; docs/montecarlo.md, "Why merging is
 * exact"): a sum is kept as non-overlapping partials (Shewchuk's expansions, as Python's
 * math.fsum), so that every statistic is a function of the exact sums and the count alone and
 * does not depend on the order or grouping in which the runs were added.
 */
#include <math.h>
#include <string.h>

#include "limber/mc.h"

void lb_mc_sum_add(lb_mc_sum *e, double x)
{
    int k = 0;
    if (!isfinite(x)) {
        e->special += x;
        return;
    }
    for (int j = 0; j < e->n; j++) {
        double y = e->part[j], hi, lo;
        if (fabs(x) < fabs(y)) {
            double t = x;
            x = y;
            y = t;
        }
        hi = x + y;
        lo = y - (hi - x);
        if (lo != 0.0) {
            e->part[k++] = lo;
        }
        x = hi;
    }
    if (!isfinite(x)) {
        e->special += x; /* the sum left the range of doubles */
        e->n = 0;
        return;
    }
    if (k == LB_MC_SUM_PARTS) {
        e->part[1] += e->part[0];
        memmove(e->part, e->part + 1, (size_t)(k - 1) * sizeof e->part[0]);
        k--;
    }
    e->part[k++] = x;
    e->n = k;
}

void lb_mc_sum_add_product(lb_mc_sum *e, double a, double b)
{
    double p = a * b;
    lb_mc_sum_add(e, p);
    if (isfinite(p)) {
        lb_mc_sum_add(e, fma(a, b, -p));
    }
}

void lb_mc_sum_merge(lb_mc_sum *e, const lb_mc_sum *from)
{
    for (int j = 0; j < from->n; j++) {
        lb_mc_sum_add(e, from->part[j]);
    }
    e->special += from->special;
}

double lb_mc_sum_round(const lb_mc_sum *e)
{
    int n = e->n;
    double hi = 0.0, lo = 0.0;
    if (e->special != 0.0) {
        return e->special; /* also NAN, which compares unequal to 0 */
    }
    if (n == 0) {
        return 0.0;
    }
    hi = e->part[--n];
    while (n > 0) {
        double x = hi, y = e->part[--n];
        hi = x + y;
        lo = y - (hi - x);
        if (lo != 0.0) {
            break;
        }
    }
    /* Round half to even needs the sign of what lies below lo. */
    if (n > 0 && ((lo < 0.0 && e->part[n - 1] < 0.0) || (lo > 0.0 && e->part[n - 1] > 0.0))) {
        double y = lo * 2.0, x = hi + y;
        if (y == x - hi) {
            hi = x;
        }
    }
    return hi;
}

double lb_mc_sum_rest(const lb_mc_sum *e, double hi)
{
    lb_mc_sum r = *e;
    lb_mc_sum_add(&r, -hi);
    return lb_mc_sum_round(&r);
}

void lb_mc_sum_canonical(const lb_mc_sum *e, lb_mc_sum *out)
{
    lb_mc_sum r = *e;
    double top[LB_MC_SUM_PARTS];
    int n = 0;
    memset(out, 0, sizeof *out);
    out->special = e->special;
    if (e->special != 0.0) {
        return;
    }
    /* Each rounded part takes the top 53 bits of what is left, so the loop ends after about as
     * many steps as the sum has parts. */
    while (r.n > 0 && n < LB_MC_SUM_PARTS) {
        double h = lb_mc_sum_round(&r);
        if (h == 0.0) {
            break;
        }
        top[n++] = h;
        lb_mc_sum_add(&r, -h);
    }
    out->n = n;
    for (int k = 0; k < n; k++) {
        out->part[k] = top[n - 1 - k];
    }
}

void lb_mc_stat_init(lb_mc_stat *s)
{
    memset(s, 0, sizeof *s);
    s->min = INFINITY;
    s->max = -INFINITY;
}

static void stat_minmax(lb_mc_stat *s, double lo, double hi)
{
    if (isnan(lo) || isnan(hi) || isnan(s->min)) {
        s->min = s->max = NAN;
        return;
    }
    s->min = lo < s->min ? lo : s->min;
    s->max = hi > s->max ? hi : s->max;
}

void lb_mc_stat_add(lb_mc_stat *s, double x)
{
    s->count++;
    lb_mc_sum_add(&s->sum, x);
    lb_mc_sum_add_product(&s->sumsq, x, x);
    stat_minmax(s, x, x);
}

void lb_mc_stat_merge(lb_mc_stat *into, const lb_mc_stat *from)
{
    if (from->count == 0) {
        return;
    }
    into->count += from->count;
    lb_mc_sum_merge(&into->sum, &from->sum);
    lb_mc_sum_merge(&into->sumsq, &from->sumsq);
    stat_minmax(into, from->min, from->max);
}

double lb_mc_stat_mean(const lb_mc_stat *s)
{
    double n = (double)s->count, hi;
    if (s->count == 0) {
        return NAN;
    }
    hi = lb_mc_sum_round(&s->sum);
    if (!isfinite(hi)) {
        return hi;
    }
    return hi / n + lb_mc_sum_rest(&s->sum, hi) / n;
}

double lb_mc_stat_std(const lb_mc_stat *s)
{
    double n = (double)s->count;
    lb_mc_sum d;
    if (s->count < 2 || s->sum.special != 0.0 || s->sumsq.special != 0.0) {
        return NAN;
    }
    memset(&d, 0, sizeof d);
    for (int j = 0; j < s->sumsq.n; j++) {
        lb_mc_sum_add_product(&d, n, s->sumsq.part[j]);
    }
    for (int j = 0; j < s->sum.n; j++) {
        for (int k = 0; k < s->sum.n; k++) {
            lb_mc_sum_add_product(&d, -s->sum.part[j], s->sum.part[k]);
        }
    }
    return sqrt(fmax(lb_mc_sum_round(&d) / (n * (n - 1.0)), 0.0));
}
