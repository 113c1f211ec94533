/* The next known time after t, for blocks with time events (time_events.h). */
#include "blocks/core/time_events.h"

#include <math.h>

double lb__core_next_sorted(const double *x, int n, double t)
{
    int lo = 0, hi = n;
    /* The first index with x > t: x[lo - 1] <= t < x[hi] throughout. */
    while (lo < hi) {
        int mid = lo + (hi - lo) / 2;
        if (x[mid] > t) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    return lo < n ? x[lo] : INFINITY;
}

double lb__core_next_any(const lb_param *p, double t)
{
    double best = INFINITY;
    for (int i = 0; i < p->rows * p->cols; i++) {
        if (p->v[i] > t && p->v[i] < best) {
            best = p->v[i];
        }
    }
    return best;
}
