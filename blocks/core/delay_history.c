/*
 * The delay history: a ring of (time, values) records in a block's aux buffer, taken at accepted
 * steps and read back by cubic Hermite interpolation (see delay_history.h for the contract).
 *
 * Layout: the lb__dhist header, then cap slots of (1 + width) doubles, slot k holding the time
 * and the values of one record. Logical record k (0 = oldest) lives in slot (head + k) % cap.
 */
#include "blocks/core/delay_history.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* Records the first buffer holds; it doubles whenever it is full. */
#define INITIAL_CAP 64

/* A record closer than this fraction of the kept span to the newest one replaces it: finite-
 * difference slopes over a near-zero interval would only amplify rounding errors. */
#define MIN_GAP_FRACTION 1e-8

static size_t stride(const lb__dhist *h)
{
    return (size_t)(1 + h->width);
}

static double *slot(lb__dhist *h, uint64_t k)
{
    return (double *)(void *)(h + 1) + (size_t)k * stride(h);
}

/* Logical record k (0 = oldest): its time, then its width values. */
static const double *rec(const lb__dhist *h, uint64_t k)
{
    return (const double *)(const void *)(h + 1) + (size_t)((h->head + k) % h->cap) * stride(h);
}

static size_t bytes_for(uint64_t cap, uint64_t width)
{
    size_t per = (size_t)(1 + width) * sizeof(double);
    if (cap > (SIZE_MAX - sizeof(lb__dhist)) / per) {
        return 0;
    }
    return sizeof(lb__dhist) + (size_t)cap * per;
}

static int host_has_aux(const lb_host *host)
{
    return host->struct_size >= offsetof(lb_host, aux_resize) + sizeof host->aux_resize &&
           host->aux_resize != NULL;
}

/* A restored buffer is kept only when it is a well-formed history of the expected width. */
static int restored_ok(const lb_block *b, int width)
{
    const lb__dhist *h = b->aux;
    size_t need;
    if (!b->restoring || h == NULL || b->aux_size < sizeof *h || h->width != (uint64_t)width ||
        h->cap == 0 || h->count > h->cap || h->head >= h->cap) {
        return 0;
    }
    need = bytes_for(h->cap, h->width);
    return need != 0 && need <= b->aux_size;
}

lb_status lb__dhist_init(lb_block *b, int width, double keep, double max_gap)
{
    lb__dhist *h;
    size_t bytes = bytes_for(INITIAL_CAP, (uint64_t)width);
    if (restored_ok(b, width)) {
        return LB_OK;
    }
    if (!host_has_aux(b->host)) {
        b->host->log(b->host->data, LB_LOG_ERROR,
                     "the host offers no auxiliary buffer (lb_host.aux_resize) for the delay "
                     "history");
        return LB_ERROR;
    }
    h = bytes ? b->host->aux_resize(b->host->data, bytes) : NULL;
    if (h == NULL) {
        b->host->log(b->host->data, LB_LOG_ERROR, "out of memory for the delay history");
        return LB_ERROR;
    }
    memset(h, 0, sizeof *h);
    h->width = (uint64_t)width;
    h->cap = INITIAL_CAP;
    h->t0 = b->t;
    h->keep = keep;
    h->max_gap = max_gap;
    h->left_t = NAN;
    h->last_jump = -INFINITY;
    return LB_OK;
}

/* Drop the oldest record while no read can need it. Reads come at q >= t - keep; once record 3
 * is that old, every read lies in an interval starting at record 3 or later, whose slope
 * stencils reach back two records, to record 1 at the earliest. Dropping never changes the
 * value read at any q >= t - keep. */
static void drop_old(lb__dhist *h, double t)
{
    while (h->count >= 5 && rec(h, 3)[0] <= t - h->keep) {
        h->head = (h->head + 1) % h->cap;
        h->count--;
    }
}

/* Double the buffer. The records that had wrapped around to the front move behind the old end,
 * so logical record k stays at slot head + k. */
static lb__dhist *grow(lb_block *b, lb__dhist *h)
{
    uint64_t cap = h->cap, head = h->head;
    size_t bytes = cap <= UINT64_MAX / 2 ? bytes_for(2 * cap, h->width) : 0;
    lb__dhist *g = bytes ? b->host->aux_resize(b->host->data, bytes) : NULL;
    if (g == NULL) {
        b->host->log(b->host->data, LB_LOG_ERROR,
                     "out of memory growing the delay history beyond %llu records at t = %.17g",
                     (unsigned long long)cap, b->t);
        return NULL;
    }
    g->cap = 2 * cap;
    memcpy(slot(g, cap), slot(g, 0), (size_t)head * stride(g) * sizeof(double));
    return g;
}

static void warn_gap(lb_block *b, lb__dhist *h, double gap)
{
    if (h->warned || !(h->max_gap > 0) || !(gap > h->max_gap * (1 + 1e-9))) {
        return;
    }
    h->warned = 1;
    b->host->log(b->host->data, LB_LOG_WARNING,
                 "step %g at t = %.17g is longer than the delay %g: delayed values newer than the "
                 "last step are held (first order); use a step of at most %g",
                 gap, b->t, h->max_gap, h->max_gap);
}

/* A new record at the end (not at the time of the newest). */
static double *append(lb_block *b, lb__dhist **hp, double t)
{
    lb__dhist *h = *hp;
    if (h->count > 0) {
        warn_gap(b, h, t - rec(h, h->count - 1)[0]);
    }
    drop_old(h, t);
    if (h->count == h->cap) {
        h = grow(b, h);
        if (h == NULL) {
            return NULL;
        }
        *hp = h;
    }
    h->count++;
    return slot(h, (h->head + h->count - 1) % h->cap);
}

static int pair_at_end(const lb__dhist *h)
{
    return h->count >= 2 && rec(h, h->count - 2)[0] == rec(h, h->count - 1)[0];
}

lb_status lb__dhist_record_side(lb_block *b, double t, const double *v, int side)
{
    lb__dhist *h = b->aux;
    size_t bytes = (size_t)h->width * sizeof(double);
    double *dst;
    /* A step retaken from an earlier time (a restart) supersedes the records after it. */
    while (h->count > 0 && rec(h, h->count - 1)[0] > t) {
        h->count--;
        h->left_t = NAN;
        if (h->last_jump > t) {
            h->last_jump = t; /* a bound: the scan in next_jump finds what is really left */
        }
    }
    h->total++;
    if (h->count > 0 && t - rec(h, h->count - 1)[0] <= MIN_GAP_FRACTION * h->keep) {
        /* At the time of the newest record. */
        double tn = rec(h, h->count - 1)[0];
        int newest_left = tn == h->left_t;
        if (side < 0) {
            /* A left limit replaces the newest record (the right one of a pair stays). */
            dst = slot(h, (h->head + h->count - 1) % h->cap);
            if (pair_at_end(h)) {
                dst = append(b, &h, tn);
                if (dst == NULL) {
                    return LB_ERROR;
                }
            }
            h->left_t = tn;
            dst[0] = tn;
            memcpy(dst + 1, v, bytes);
            return LB_OK;
        }
        if ((newest_left || side > 0) && !pair_at_end(h) &&
            memcmp(rec(h, h->count - 1) + 1, v, bytes) != 0) {
            /* The right limit of a jump: a second record at exactly the same time. */
            dst = append(b, &h, tn);
            if (dst == NULL) {
                return LB_ERROR;
            }
            h->last_jump = tn;
        } else {
            dst = slot(h, (h->head + h->count - 1) % h->cap);
        }
        h->left_t = NAN;
        dst[0] = tn;
        memcpy(dst + 1, v, bytes);
        return LB_OK;
    }
    dst = append(b, &h, t);
    if (dst == NULL) {
        return LB_ERROR;
    }
    h->left_t = side < 0 ? t : NAN;
    dst[0] = t;
    memcpy(dst + 1, v, bytes);
    return LB_OK;
}

lb_status lb__dhist_record(lb_block *b, double t, const double *v)
{
    return lb__dhist_record_side(b, t, v, 0);
}

/* ---- reading ----------------------------------------------------------------------------- */

/* The slope at a record: the derivative there of the cubic through the four records around it,
 * two before and one after (shifted to fit at the ends; fewer points while fewer exist). */
typedef struct stencil {
    const double *p[4];
    int n;
    double t_at;
} stencil;

static stencil make_stencil(const lb__dhist *h, uint64_t j)
{
    stencil s;
    uint64_t lo = j, hi = j, n, a;
    /* The stencil stays on j's side of any jump (a pair of records with one time). */
    while (lo > 0 && j - lo < 3 && rec(h, lo - 1)[0] != rec(h, lo)[0]) {
        lo--;
    }
    while (hi + 1 < h->count && hi - j < 3 && rec(h, hi + 1)[0] != rec(h, hi)[0]) {
        hi++;
    }
    n = hi - lo + 1 < 4 ? hi - lo + 1 : 4;
    a = j >= lo + 2 ? j - 2 : lo;
    if (a > hi + 1 - n) {
        a = hi + 1 - n;
    }
    s.n = (int)n;
    for (int k = 0; k < s.n; k++) {
        s.p[k] = rec(h, a + (uint64_t)k);
    }
    s.t_at = rec(h, j)[0];
    return s;
}

/* The derivative at t_at of the Newton-form interpolating polynomial through the stencil:
 * p = f0 + f01 (t - t0) + f012 (t - t0)(t - t1) + f0123 (t - t0)(t - t1)(t - t2). */
static double stencil_slope(const stencil *s, int e)
{
    double t[4] = {0.0, 0.0, 0.0, 0.0}, dd[4] = {0.0, 0.0, 0.0, 0.0};
    double x, slope;
    for (int k = 0; k < s->n; k++) {
        t[k] = s->p[k][0];
        dd[k] = s->p[k][1 + e];
    }
    /* In place: dd[k] becomes the divided difference f[t0 .. tk]. */
    for (int order = 1; order < s->n; order++) {
        for (int k = s->n - 1; k >= order; k--) {
            dd[k] = (dd[k] - dd[k - 1]) / (t[k] - t[k - order]);
        }
    }
    x = s->t_at;
    slope = dd[1];
    if (s->n >= 3) {
        slope += dd[2] * ((x - t[0]) + (x - t[1]));
    }
    if (s->n >= 4) {
        slope +=
            dd[3] * ((x - t[1]) * (x - t[2]) + (x - t[0]) * (x - t[2]) + (x - t[0]) * (x - t[1]));
    }
    return slope;
}

/* Where q falls: an interval between records (Hermite), after the newest, or before the oldest
 * (or nothing recorded). */
typedef enum { SPAN_INSIDE, SPAN_AFTER, SPAN_BEFORE } span_kind;

typedef struct span {
    span_kind kind;
    const double *r0, *r1; /* INSIDE: the records around q; AFTER: r0 the newest; BEFORE: r0 the
                              oldest or NULL */
    stencil m0, m1;        /* INSIDE: slopes at r0 and r1 */
    double h, s;           /* INSIDE: interval length and position in it, 0 <= s < 1 */
} span;

/* The last logical index k with t_k <= q, given t_0 <= q < t_(count-1). */
static uint64_t locate(const lb__dhist *h, double q)
{
    uint64_t lo = 0, hi = h->count - 1;
    while (hi - lo > 1) {
        uint64_t mid = lo + (hi - lo) / 2;
        if (rec(h, mid)[0] <= q) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}

static span find_span(const lb__dhist *h, double q)
{
    span sp;
    uint64_t k;
    memset(&sp, 0, sizeof sp);
    if (h->count == 0 || q < rec(h, 0)[0]) {
        sp.kind = SPAN_BEFORE;
        sp.r0 = h->count > 0 ? rec(h, 0) : NULL;
        return sp;
    }
    if (q >= rec(h, h->count - 1)[0]) {
        sp.kind = SPAN_AFTER;
        sp.r0 = rec(h, h->count - 1);
        return sp;
    }
    k = locate(h, q);
    sp.kind = SPAN_INSIDE;
    sp.r0 = rec(h, k);
    sp.r1 = rec(h, k + 1);
    sp.h = sp.r1[0] - sp.r0[0];
    sp.s = (q - sp.r0[0]) / sp.h;
    sp.m0 = make_stencil(h, k);
    sp.m1 = make_stencil(h, k + 1);
    return sp;
}

static double span_value(const span *sp, int e, double q, const double *u_now, double t_now)
{
    if (sp->kind == SPAN_INSIDE) {
        double s = sp->s, s2 = s * s, s3 = s2 * s;
        double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
        double h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
        return h00 * sp->r0[1 + e] + h10 * sp->h * stencil_slope(&sp->m0, e) + h01 * sp->r1[1 + e] +
               h11 * sp->h * stencil_slope(&sp->m1, e);
    }
    if (sp->kind == SPAN_AFTER) {
        double tn = sp->r0[0], vn = sp->r0[1 + e];
        if (u_now != NULL && q >= t_now) {
            return u_now[e];
        }
        if (u_now != NULL && t_now > tn) {
            return vn + (q - tn) / (t_now - tn) * (u_now[e] - vn);
        }
        return vn;
    }
    if (sp->r0 != NULL) {
        return sp->r0[1 + e];
    }
    return u_now != NULL ? u_now[e] : 0.0;
}

/* The last logical index k with t_k <= q, or -1 when q is before every record. */
static int64_t last_at_or_before(const lb__dhist *h, double q)
{
    if (h->count == 0 || q < rec(h, 0)[0]) {
        return -1;
    }
    if (q >= rec(h, h->count - 1)[0]) {
        return (int64_t)h->count - 1;
    }
    return (int64_t)locate(h, q);
}

/* The record to read instead of interpolating, when q meets a jump (see read_sided), or NULL. */
static const double *jump_record(const lb__dhist *h, double q, double qm, double t_now)
{
    double tol = 1e-12 * fmax(1.0, fabs(t_now));
    int64_t k, i;
    if (!(h->last_jump > qm - tol)) {
        return NULL; /* no jump near or after the step's start */
    }
    /* A jump after the step's start and not after q: its left limit. */
    for (i = last_at_or_before(h, qm + tol) + 1; i + 1 < (int64_t)h->count; i++) {
        const double *r = rec(h, (uint64_t)i);
        if (r[0] > q + tol) {
            break;
        }
        if (rec(h, (uint64_t)i + 1)[0] == r[0]) {
            return r;
        }
    }
    /* A jump at q itself, at the step's start: its right limit. */
    k = last_at_or_before(h, q + tol);
    if (k >= 1 && rec(h, (uint64_t)k)[0] == rec(h, (uint64_t)k - 1)[0] &&
        rec(h, (uint64_t)k)[0] >= q - tol) {
        return rec(h, (uint64_t)k);
    }
    return NULL;
}

void lb__dhist_read_sided(const lb_block *b, double q, double qm, const double *u_now, double t_now,
                          double *out)
{
    const lb__dhist *h = b->aux;
    const double *r = jump_record(h, q, qm, t_now);
    if (r != NULL) {
        memcpy(out, r + 1, (size_t)h->width * sizeof *out);
        return;
    }
    lb__dhist_read(b, q, u_now, t_now, out);
}

double lb__dhist_read1_sided(const lb_block *b, double q, double qm, int j, const double *u_now,
                             double t_now)
{
    const double *r = jump_record(b->aux, q, qm, t_now);
    return r != NULL ? r[1 + j] : lb__dhist_read1(b, q, j, u_now, t_now);
}

double lb__dhist_next_jump(const lb_block *b, double after)
{
    const lb__dhist *h = b->aux;
    double tol = 1e-12 * fmax(1.0, fabs(after));
    if (h == NULL || !(h->last_jump > after + tol)) {
        return INFINITY;
    }
    for (int64_t i = last_at_or_before(h, after + tol) + 1; i + 1 < (int64_t)h->count; i++) {
        double ti = rec(h, (uint64_t)i)[0];
        if (rec(h, (uint64_t)i + 1)[0] == ti) {
            return ti;
        }
    }
    return INFINITY;
}

void lb__dhist_read(const lb_block *b, double q, const double *u_now, double t_now, double *out)
{
    const lb__dhist *h = b->aux;
    span sp = find_span(h, q);
    for (int e = 0; e < (int)h->width; e++) {
        out[e] = span_value(&sp, e, q, u_now, t_now);
    }
}

double lb__dhist_read1(const lb_block *b, double q, int j, const double *u_now, double t_now)
{
    span sp = find_span(b->aux, q);
    return span_value(&sp, j, q, u_now, t_now);
}

double lb__dhist_t0(const lb_block *b)
{
    return ((const lb__dhist *)b->aux)->t0;
}

size_t lb__dhist_count(const lb_block *b)
{
    return b->aux ? (size_t)((const lb__dhist *)b->aux)->count : 0;
}

size_t lb__dhist_total(const lb_block *b)
{
    return b->aux ? (size_t)((const lb__dhist *)b->aux)->total : 0;
}

int lb__dhist_before_start(const lb_block *b, double qm, double t_now)
{
    double t0 = lb__dhist_t0(b);
    return qm < t0 && !(t0 - qm <= 1e-12 * fmax(1.0, fabs(t_now)));
}

double lb__dhist_next_arrival(const lb_block *b, double t, double tau)
{
    double start = lb__dhist_t0(b) + tau, jump = lb__dhist_next_jump(b, t - tau) + tau;
    double e = jump;
    if (start > t && start < e) {
        e = start;
    }
    return e;
}

static lb_status history_record(lb_block *b, int side)
{
    return lb__dhist_record_side(b, b->t, b->u[0], side);
}

const lb_ext_history lb__dhist_history = {sizeof lb__dhist_history, history_record};
