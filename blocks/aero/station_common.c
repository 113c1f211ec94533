/* Per-station parameters, a scalar broadcast to every station (station_common.h). */
#include "blocks/aero/station_common.h"

#include <math.h>

#include "limber/blockutil.h"

lb_status lb__aero_station_check(const lb_setup *s, int index, int n, int positive)
{
    const lb_param *p = &s->params[index];
    int count = lb_param_numel(p);
    if (!lb_param_is_vector(p) || (count != 1 && count != n)) {
        return lb_block_fail(s->host,
                             "parameter '%s' must be a scalar or a vector of %d values (one per "
                             "station), got %d x %d",
                             lb_setup_param_name(s, index), n, p->rows, p->cols);
    }
    for (int i = 0; positive && i < count; i++) {
        if (!(p->v[i] > 0.0) || !isfinite(p->v[i])) {
            return lb_block_fail(s->host,
                                 "parameter '%s' must be positive and finite (element %d is %g)",
                                 lb_setup_param_name(s, index), i + 1, p->v[i]);
        }
    }
    return LB_OK;
}

const double *lb__aero_station_values(const lb_param *p, int n, double *scratch)
{
    if (lb_param_numel(p) == n) {
        return p->v;
    }
    for (int i = 0; i < n; i++) {
        scratch[i] = lb_param_bcast(p, i);
    }
    return scratch;
}
