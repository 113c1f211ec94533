/*
 * The frames of limber plot --animate, each drawn from scratch by PLplot into memory (its
 * memcairo driver): grid and ticks, the undeformed axis (zero), the deflected line through the
 * stations with a circle at each mass point, and the frame's time in the top-left corner of the
 * plot area. The frames become an APNG (plot_apng.c).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>

#include <plplot.h>
#include <stdlib.h>
#include <string.h>

#include "tools/plot_anim.h"
#include "tools/plot_apng.h"

enum { FPS = 25 };
/* Margins in pixels, as the still charts' (plot_chart.c). */
enum { LEFT_PX = 96, RIGHT_PX = 24, TOP_PX = 34, TOP_NOTITLE_PX = 14, BOTTOM_PX = 56 };

typedef struct span {
    double lo, hi;
} span;

/* Widen a single value, then add 5% on both sides; with no finite value at all, [-1, 1]. */
static span with_margins(double lo, double hi)
{
    span s;
    if (!(lo <= hi)) {
        lo = -1;
        hi = 1;
    } else if (hi == lo) {
        double d = lo != 0 ? fabs(lo) * 0.1 : 1;
        lo -= d;
        hi += d;
    }
    s.lo = lo - 0.05 * (hi - lo);
    s.hi = hi + 0.05 * (hi - lo);
    return s;
}

static double value(const cli_anim *a, int frame_no, int k)
{
    return a->scale * a->v[a->rows[frame_no] * a->ncol + (size_t)a->cols[k]];
}

/* Fixed axes: the stations across, the scaled values of every frame up (zero included, so the
 * undeformed axis is always in view). */
static void ranges(const cli_anim *a, span *x, span *y)
{
    double xlo = INFINITY, xhi = -INFINITY, ylo = 0, yhi = 0;
    for (int k = 0; k < a->n; k++) {
        xlo = fmin(xlo, a->stations[k]);
        xhi = fmax(xhi, a->stations[k]);
    }
    for (int f = 0; f < a->frames; f++) {
        for (int k = 0; k < a->n; k++) {
            double v = value(a, f, k);
            if (isfinite(v)) {
                ylo = fmin(ylo, v);
                yhi = fmax(yhi, v);
            }
        }
    }
    *x = with_margins(xlo, xhi);
    *y = with_margins(ylo, yhi);
}

/* Colour map 0: background, frame and text, grid, the undeformed axis, the line. */
enum { COL_BG = 0, COL_FG = 1, COL_GRID = 2, COL_AXIS = 3, COL_LINE = 4 };

static void set_colours(void)
{
    plscol0(COL_BG, 255, 255, 255);
    plscol0(COL_FG, 0, 0, 0);
    plscol0(COL_GRID, 215, 215, 215);
    plscol0(COL_AXIS, 120, 120, 120);
    plscol0(COL_LINE, 31, 119, 180);
}

/* PLplot reads '#' as its escape character: double it so names are drawn as written. */
static void escape_text(const char *s, char *buf, size_t n)
{
    size_t k = 0;
    for (; *s && k + 2 < n; s++) {
        if (*s == '#') {
            buf[k++] = '#';
        }
        buf[k++] = *s;
    }
    buf[k] = 0;
}

static void draw_labels(const cli_anim *a)
{
    char name[160], buf[200];
    escape_text(a->signal, name, sizeof name);
    if (a->scale != 1) {
        snprintf(buf, sizeof buf, "%s \xc3\x97 %g%s%s%s", name, a->scale, a->unit ? " (" : "",
                 a->unit ? a->unit : "", a->unit ? ")" : "");
    } else {
        snprintf(buf, sizeof buf, "%s%s%s%s", name, a->unit ? " (" : "", a->unit ? a->unit : "",
                 a->unit ? ")" : "");
    }
    plmtex("l", 6.2, 0.5, 0.5, buf);
    plmtex("b", 2.8, 0.5, 0.5, "station");
    if (a->title && *a->title) {
        escape_text(a->title, buf, sizeof buf);
        plschr(0, 1.1);
        plmtex("t", 1.0, 0.5, 0.5, buf);
        plschr(0, 0.9);
    }
}

/* The deflected line through the stations (a gap at a value that is not finite), an open
 * circle at each mass point, over the undeformed axis. */
static void draw_line(const cli_anim *a, int f, const span *x, PLFLT *px, PLFLT *py)
{
    PLFLT zx[2] = {x->lo, x->hi}, zy[2] = {0, 0};
    PLINT m = 0;
    plcol0(COL_AXIS);
    plline(2, zx, zy);
    plcol0(COL_LINE);
    plwidth(2);
    for (int k = 0; k <= a->n; k++) {
        double v = k < a->n ? value(a, f, k) : NAN;
        if (k == a->n || !isfinite(v) || !isfinite(a->stations[k])) {
            if (m > 1) {
                plline(m, px, py);
            }
            if (m > 0) {
                plssym(0, 1.4);
                plpoin(m, px, py, 4); /* Hershey circle */
            }
            m = 0;
            continue;
        }
        px[m] = a->stations[k];
        py[m] = v;
        m++;
    }
    plwidth(1);
}

/* One frame into rgb (w x h RGB), drawn by PLplot's memory driver on cairo. */
static void draw_frame(unsigned char *rgb, const cli_anim *a, int f, const span *x, const span *y,
                       PLFLT *px, PLFLT *py)
{
    char buf[64];
    memset(rgb, 255, (size_t)a->w * (size_t)a->h * 3);
    plsdev("memcairo");
    plsmem(a->w, a->h, rgb);
    set_colours();
    plinit();
    pladv(0);
    plschr(0, 0.9);
    plvpor(LEFT_PX / (double)a->w, 1 - RIGHT_PX / (double)a->w, BOTTOM_PX / (double)a->h,
           1 - (a->title && *a->title ? TOP_PX : TOP_NOTITLE_PX) / (double)a->h);
    plwind(x->lo, x->hi, y->lo, y->hi);
    plcol0(COL_GRID);
    plwidth(0.5);
    plbox("g", 0, 0, "g", 0, 0);
    plwidth(1);
    plcol0(COL_FG);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    draw_labels(a);
    draw_line(a, f, x, px, py);
    plcol0(COL_FG);
    snprintf(buf, sizeof buf, "t = %.4g s", a->v[a->rows[f] * a->ncol]);
    plschr(0, 1.2);
    plmtex("t", -1.6, 0.03, 0, buf);
    plend();
}

int cli_plot_animate(FILE *f, const cli_anim *a)
{
    span x, y;
    cli_apng *png;
    unsigned char *rgb = malloc((size_t)a->w * (size_t)a->h * 3);
    PLFLT *px = malloc(((size_t)a->n + 1) * sizeof *px),
          *py = malloc(((size_t)a->n + 1) * sizeof *py);
    int rc = 0;
    if (!rgb || !px || !py) {
        free(rgb);
        free(px);
        free(py);
        errno = ENOMEM;
        return -1;
    }
    ranges(a, &x, &y);
    png = cli_apng_begin(f, a->w, a->h, a->frames, 1, FPS);
    for (int k = 0; png && k < a->frames && rc == 0; k++) {
        draw_frame(rgb, a, k, &x, &y, px, py);
        rc = cli_apng_frame(png, rgb);
    }
    if (!png) {
        rc = -1;
    } else if (rc != 0) {
        int e = errno; /* the frame's failure, not that too few frames were written */
        cli_apng_end(png);
        errno = e;
    } else {
        rc = cli_apng_end(png);
    }
    free(rgb);
    free(px);
    free(py);
    return rc;
}
