/*
 * The per-station parameter helper of blocks/aero/station_common.h: a vector of N values is
 * taken as it is, a scalar is broadcast to every station, anything else (another length, a
 * matrix, an empty value, a non-positive value where positive ones are required) is refused
 * with a message naming the parameter.
 */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "blocks/aero/station_common.h"
#include "testlib.h"

static char logged[512];

static void record(void *data, lb_log_level level, const char *fmt, ...)
{
    va_list ap;
    (void)data;
    (void)level;
    va_start(ap, fmt);
    vsnprintf(logged, sizeof logged, fmt, ap);
    va_end(ap);
}

static const lb_param_decl decls[] = {{"EI", LB_PARAM_REAL, NULL, "per station"}};
static const lb_block_type type = {.name = "T", .params = decls, .n_params = 1};

static lb_status check(int rows, int cols, const double *v, int n, int positive)
{
    lb_host host;
    lb_param p;
    lb_setup s;
    memset(&host, 0, sizeof host);
    memset(&p, 0, sizeof p);
    memset(&s, 0, sizeof s);
    host.struct_size = sizeof host;
    host.log = record;
    p.kind = LB_PARAM_REAL;
    p.rows = rows;
    p.cols = cols;
    p.v = v;
    s.type = &type;
    s.host = &host;
    s.params = &p;
    s.n_params = 1;
    logged[0] = '\0';
    return lb__aero_station_check(&s, 0, n, positive);
}

int main(void)
{
    static const double four[] = {1, 2, 3, 4}, scalar[] = {2.5}, bad[] = {1, -2, 3, 4};
    double scratch[4] = {0, 0, 0, 0};
    lb_param p = {LB_PARAM_REAL, 1, 1, scalar, NULL, 1};
    const double *got;
    CHECK(check(1, 4, four, 4, 1) == LB_OK);
    CHECK(check(4, 1, four, 4, 1) == LB_OK);
    CHECK(check(1, 1, scalar, 4, 1) == LB_OK);
    CHECK(check(1, 3, four, 4, 1) == LB_ERROR);
    CHECK(strcmp(logged, "parameter 'EI' must be a scalar or a vector of 4 values (one per "
                         "station), got 1 x 3") == 0);
    CHECK(check(2, 2, four, 4, 1) == LB_ERROR);
    CHECK(check(0, 0, four, 4, 0) == LB_ERROR);
    CHECK(check(1, 4, bad, 4, 1) == LB_ERROR);
    CHECK(strcmp(logged, "parameter 'EI' must be positive and finite (element 2 is -2)") == 0);
    CHECK(check(1, 4, bad, 4, 0) == LB_OK);
    /* A scalar fills the scratch, a full vector is used in place. */
    got = lb__aero_station_values(&p, 4, scratch);
    CHECK(got == scratch && scratch[0] == 2.5 && scratch[3] == 2.5);
    p.cols = 4;
    p.v = four;
    got = lb__aero_station_values(&p, 4, scratch);
    CHECK(got == four);
    return lb_test_report("test_aero_station");
}
