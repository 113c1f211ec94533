/*
 * PLplot line charts (plot_chart.h). PLplot draws the axes, ticks, labels, legend and text
 * (through cairo and fontconfig's fonts for PNG and PDF); this file only lays the panels out,
 * works out the ranges and turns each curve into the polylines PLplot draws: pieces between
 * gaps, steps for discrete signals, log10 values for log axes.
 */
#include <errno.h>
#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/cli.h"
#include "tools/plot_chart.h"

/* Colour map 0: the background, the frame and text, the grid, then the curves. */
enum { COL_BG = 0, COL_FG = 1, COL_GRID = 2, COL_CURVE = 3, N_PALETTE = 10 };

/* Tableau 10, the matplotlib default cycle: distinct on white and for most colour vision. */
static const unsigned char palette[N_PALETTE][3] = {
    {31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
    {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};

/* Margins in pixels: room for the y tick labels and the axis name on the left, the legend on
 * the right, the title on top and the x tick labels and name at the bottom. */
enum {
    LEFT_PX = 92,
    LEGEND_PX = 150,
    TOP_PX = 34,
    TOP_NOTITLE_PX = 14,
    BOTTOM_PX = 56,
    GAP_PX = 16
};
/* Text height as a fraction of PLplot's default (about 13 px on an 800 px wide PNG). */
#define TEXT_SCALE 0.72
/* The height of one legend line at that size, in pixels. */
#define LEGEND_ROW_PX 16.5
/* At that size, measured on the SVG PLplot writes for an 800 x 650 chart: one unit of
 * plmtex's displacement (a character height), the widest advance of a tick label's character
 * (a digit of DejaVu Sans, 0.64 em of its 13 px), a legend entry's (0.64 em of 15 px), the room
 * from the viewport's left edge to the tick labels' right end, and from the panel's right edge
 * to the legend's text. Only used to make room: too large a width leaves a little white space,
 * too small one lets a label run into the axis name (a minus sign hidden under it reads as a
 * positive number). */
#define CHAR_H_PX 10.44
#define TICK_CHAR_PX 8.4
#define LEGEND_CHAR_PX 9.6
#define TICK_GAP_PX 5.2
#define LEGEND_TEXT_PX 39.0

const char *cli_chart_device(const char *path)
{
    size_t n = strlen(path);
    if (n > 4 && strcmp(path + n - 4, ".png") == 0) {
        return "pngcairo";
    }
    if (n > 4 && strcmp(path + n - 4, ".svg") == 0) {
        return "svg"; /* PLplot's own: labels stay text (svgcairo turns them into outlines) */
    }
    if (n > 4 && strcmp(path + n - 4, ".pdf") == 0) {
        return "pdfcairo";
    }
    return NULL;
}

/* ---- ranges ------------------------------------------------------------------------------ */

/* A value as drawn on an axis: log10 on a log axis, where values <= 0 have no place (NAN). */
static double axis_value(double v, int log_axis)
{
    if (!isfinite(v)) {
        return NAN;
    }
    return log_axis ? (v > 0 ? log10(v) : NAN) : v;
}

static double cx(const cli_curve *c, size_t i, int logx)
{
    return axis_value(c->x[i * c->stride], logx);
}

static double cy(const cli_curve *c, size_t i, int logy)
{
    return axis_value(c->y[i * c->stride], logy);
}

/* Widen a range that is a single value, then add margins of frac on both sides. */
static void with_margins(double *lo, double *hi, double frac)
{
    if (*hi == *lo) {
        double d = *lo != 0 ? fabs(*lo) * 0.1 : 1;
        *lo -= d;
        *hi += d;
    }
    *lo -= frac * (*hi - *lo);
    *hi += frac * (*hi - *lo);
}

/* The x range over every curve's drawable points, in axis values. 0 when there is none. */
static int x_range(const cli_chart *c, int n_curves, double *lo, double *hi)
{
    *lo = INFINITY;
    *hi = -INFINITY;
    if (c->xlo < c->xhi) {
        *lo = axis_value(c->xlo, c->logx);
        *hi = axis_value(c->xhi, c->logx);
        return isfinite(*lo) && isfinite(*hi);
    }
    for (int k = 0; k < n_curves; k++) {
        const cli_curve *cu = &c->curves[k];
        for (size_t i = 0; i < cu->n; i++) {
            double x = cx(cu, i, c->logx), y = cy(cu, i, c->logy);
            if (isfinite(x) && isfinite(y)) {
                *lo = fmin(*lo, x);
                *hi = fmax(*hi, x);
            }
        }
    }
    if (!(*lo <= *hi)) {
        return 0;
    }
    /* A time or frequency axis spans the data exactly; a map of points gets margins, so the
     * outermost points are not drawn on the frame. */
    with_margins(lo, hi, n_curves > 0 && c->curves[0].points ? 0.05 : 0);
    return 1;
}

/* A panel's y range over the points inside the x range, in axis values; 5% margins. */
static int y_range(const cli_chart *c, const cli_panel *p, double xlo, double xhi, double *lo,
                   double *hi)
{
    *lo = INFINITY;
    *hi = -INFINITY;
    if (p->ylo < p->yhi) {
        *lo = axis_value(p->ylo, c->logy);
        *hi = axis_value(p->yhi, c->logy);
        return isfinite(*lo) && isfinite(*hi);
    }
    for (int k = p->first; k < p->first + p->n; k++) {
        const cli_curve *cu = &c->curves[k];
        for (size_t i = 0; i < cu->n; i++) {
            double x = cx(cu, i, c->logx), y = cy(cu, i, c->logy);
            if (isfinite(x) && isfinite(y) && x >= xlo && x <= xhi) {
                *lo = fmin(*lo, y);
                *hi = fmax(*hi, y);
            }
        }
    }
    if (!(*lo <= *hi)) {
        *lo = c->logy ? 0 : -1; /* nothing to draw in this panel: an empty axis */
        *hi = 1;
    }
    with_margins(lo, hi, 0.05);
    return isfinite(*hi - *lo);
}

/* ---- drawing ----------------------------------------------------------------------------- */

/* The colour map entry of curve k: its own (after the palette) when it has an rgb. */
static PLINT curve_colour(const cli_chart *c, int k)
{
    return c->curves[k].has_rgb ? COL_CURVE + N_PALETTE + k : COL_CURVE + k % N_PALETTE;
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

/* One curve as polylines: a piece ends at a gap (a value that cannot be drawn); a discrete
 * signal holds its value to the next sample, then steps. Two samples at one instant (the rows
 * before and after an event) make a vertical segment at that instant in both cases. */
static void draw_curve(const cli_chart *c, const cli_curve *cu, PLFLT *px, PLFLT *py)
{
    PLINT m = 0;
    if (cu->points) {
        for (size_t i = 0; i < cu->n; i++) {
            double x = cx(cu, i, c->logx), y = cy(cu, i, c->logy);
            if (isfinite(x) && isfinite(y)) {
                px[m] = x;
                py[m] = y;
                m++;
            }
        }
        plssym(0, 0.7);
        plpoin(m, px, py, 5); /* Hershey x */
        return;
    }
    for (size_t i = 0; i <= cu->n; i++) {
        double x = i < cu->n ? cx(cu, i, c->logx) : NAN;
        double y = i < cu->n ? cy(cu, i, c->logy) : NAN;
        if (!isfinite(x) || !isfinite(y)) {
            if (m > 1) {
                plline(m, px, py);
            } else if (m == 1) {
                plpoin(1, px, py, 1); /* an isolated sample: a dot */
            }
            m = 0;
            continue;
        }
        if (cu->stairs && m > 0) {
            px[m] = x;
            py[m] = py[m - 1];
            m++;
        }
        px[m] = x;
        py[m] = y;
        m++;
    }
}

/* The legend to the right of the panel. Entries that would not fit beside it are summed up in
 * a last line, "+ 5 more". */
static void draw_legend(const cli_chart *c, const cli_panel *p, double panel_px)
{
    enum { MAX_ROWS = 64 };
    PLINT opt[MAX_ROWS], colours[MAX_ROWS], styles[MAX_ROWS];
    PLFLT widths[MAX_ROWS], sym_scales[MAX_ROWS], lw, lh;
    PLINT sym_numbers[MAX_ROWS];
    const char *symbols[MAX_ROWS];
    char text[MAX_ROWS][96];
    const char *ptrs[MAX_ROWS];
    /* The box starts 4.5 % of the panel's height below its top and pads its rows by about a
     * row's height in all. */
    int fit = (int)((0.955 * panel_px - LEGEND_ROW_PX) / LEGEND_ROW_PX), n = p->n;
    fit = fit < 2 ? 2 : fit > MAX_ROWS ? MAX_ROWS : fit;
    if (n > fit) {
        n = fit;
    }
    for (int k = 0; k < n; k++) {
        opt[k] = c->curves[p->first + k].points ? PL_LEGEND_SYMBOL : PL_LEGEND_LINE;
        colours[k] = curve_colour(c, p->first + k);
        styles[k] = 1;
        widths[k] = 1.5;
        sym_scales[k] = 0.7;
        sym_numbers[k] = 1;
        symbols[k] = "\xc3\x97"; /* U+00D7, the x that plpoin(5) draws */
        escape_text(c->curves[p->first + k].label, text[k], sizeof text[k]);
        ptrs[k] = text[k];
    }
    if (n < p->n) {
        opt[n - 1] = PL_LEGEND_NONE;
        colours[n - 1] = COL_FG;
        snprintf(text[n - 1], sizeof text[n - 1], "+ %d more", p->n - n + 1);
    }
    /* Placed from the panel's top-left corner and moved past its right edge (x is a fraction
     * of the panel's width). */
    plschr(0, TEXT_SCALE);
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND,
             PL_POSITION_LEFT | PL_POSITION_TOP | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT, 1.005,
             0, 0.045, COL_BG, COL_FG, 1, 0, 0, n, opt, 0.5, 0.8, 1.7, 0, colours, ptrs, NULL, NULL,
             NULL, NULL, colours, styles, widths, colours, sym_scales, sym_numbers, symbols);
}

/* ---- the y axes' ticks and the margins they need ------------------------------------------- */

/* A linear y axis's major tick step, chosen as PLplot's pldtik chooses it (1, 2 or 5 times a
 * power of ten, 3 to 7 ticks over the range). The step is worked out here, and the labels
 * written by y_label, because the longest label must be known before the panels are placed:
 * it decides how far left the axis name goes. */
static double y_tick_step(double lo, double hi)
{
    /* plwind widens the window by 1e-5 of its span at each end, and pldtik sees that span. */
    double t1 = log10(fabs(hi - lo) * (1 + 2e-5)), np = floor(t1), m;
    t1 -= np;
    if (t1 > 0.7781512503) { /* log10(6) */
        m = 2;
    } else if (t1 > 0.4771212549) { /* log10(3) */
        m = 1;
    } else if (t1 > 0.1760912591) { /* log10(1.5) */
        m = 5, np -= 1;
    } else {
        m = 2, np -= 1;
    }
    return m * pow(10, np);
}

/* The label of a tick at value v of an axis with major step `step`: fixed-point with as many
 * decimals as the step has (plsyax(8, 0) asks PLplot for the same), exponent form for values
 * that would need more than 8 digits either way. A tick at zero is "0", not rounding noise. */
static void y_tick_format(double v, double step, char *buf, size_t n)
{
    double big = fmax(fabs(v), step);
    int decimals = (int)fmax(0, -floor(log10(step) + 1e-9));
    if (fabs(v) < 1e-9 * step) {
        v = 0;
    }
    if (decimals > 8 || big >= 1e8) {
        int sig = (int)(floor(log10(big) + 1e-9) - floor(log10(step) + 1e-9)) + 1;
        snprintf(buf, n, "%.*g", sig < 1 ? 1 : sig > 15 ? 15 : sig, v);
    } else {
        snprintf(buf, n, "%.*f", decimals, v);
    }
}

static void y_label(PLINT axis, PLFLT value, char *label, PLINT length, PLPointer data)
{
    (void)axis;
    y_tick_format(value, *(const double *)data, label, (size_t)length);
}

/* The widest tick label of a linear axis over [lo, hi], in characters. */
static size_t y_tick_chars(double lo, double hi, double step)
{
    char buf[64];
    size_t most = 1;
    for (double k = ceil(lo / step - 1e-9); k <= floor(hi / step + 1e-9); k++) {
        y_tick_format(k * step, step, buf, sizeof buf);
        most = strlen(buf) > most ? strlen(buf) : most;
    }
    return most;
}

/* Where the panels go across the page and where the y axes' names sit. */
typedef struct chart_layout {
    double left_px, right_px; /* the panels' left edge; the legend's width */
    double ylabel_disp;       /* the axis names' plmtex displacement, in character heights */
    double k;                 /* text_scale: the pixel sizes above are for k = 1 */
} chart_layout;

/* PLplot's text grows with the page (its character height is a share of the page's size): the
 * character height in pixels (plgchr's millimetres at the page's pixels per millimetre) over
 * CHAR_H_PX, which is what it is on the 800 x 650 page the constants above were measured on
 * (10.44 there, by this formula and in the SVG alike). Every margin and text width of the
 * layout is scaled by it. Called after plinit. */
static double text_scale(const cli_chart *c)
{
    PLFLT def, ht, xmin, xmax, ymin, ymax;
    plgchr(&def, &ht);
    plgspa(&xmin, &xmax, &ymin, &ymax);
    double px = xmax > xmin ? ht * c->w / (xmax - xmin) : 0;
    return px > 0 && isfinite(px) ? px / CHAR_H_PX : 1;
}

static chart_layout layout_for(const cli_chart *c, const double *ylo, const double *yhi)
{
    double ks = text_scale(c);
    chart_layout L = {LEFT_PX * ks, LEGEND_PX * ks, 5.4, ks};
    size_t ticks = 4, legend = 0; /* a log axis's labels, 10^k, about 4 characters wide */
    for (int k = 0; k < c->n_panels && !c->logy; k++) {
        size_t n = y_tick_chars(ylo[k], yhi[k], y_tick_step(ylo[k], yhi[k]));
        ticks = n > ticks ? n : ticks;
    }
    for (int k = 0; k < c->n_panels; k++) {
        for (int i = c->panels[k].first; i < c->panels[k].first + c->panels[k].n; i++) {
            size_t n = strlen(c->curves[i].label);
            legend = n > legend ? n : legend;
        }
    }
    /* The name's centre half a character height (plus a gap) past the labels' left end. */
    double name_px = ks * (TICK_GAP_PX + ticks * TICK_CHAR_PX + 0.5 * CHAR_H_PX + 6);
    L.ylabel_disp = fmax(L.ylabel_disp, name_px / (ks * CHAR_H_PX));
    L.left_px = fmax(L.left_px, ks * (L.ylabel_disp * CHAR_H_PX + 0.5 * CHAR_H_PX + 4));
    L.right_px = fmax(L.right_px, ks * (LEGEND_TEXT_PX + legend * LEGEND_CHAR_PX + 6));
    /* Names too long for a third of the page are cut by the page's edge rather than squeezing
     * the panels to nothing. */
    L.right_px = fmin(L.right_px, c->w / 3.0);
    return L;
}

/* The panel's frame, grid and tick labels; numbers on the x axis only at the bottom. */
static void draw_axes(const cli_chart *c, const cli_panel *p, int bottom, double ystep,
                      double ylabel_disp)
{
    char xopt[16], yopt[16], label[256];
    plcol0(COL_GRID);
    plwidth(0.5);
    plbox(c->logx ? "gl" : "g", 0, 0, c->logy ? "gl" : "g", c->logy ? 0 : ystep, 0);
    plcol0(COL_FG);
    plwidth(1);
    snprintf(xopt, sizeof xopt, "bcst%s%s", c->logx ? "l" : "", bottom ? "n" : "");
    snprintf(yopt, sizeof yopt, "bcnstv%s", c->logy ? "l" : "o");
    if (!c->logy) {
        plslabelfunc(y_label, &ystep);
    }
    plbox(xopt, 0, 0, yopt, c->logy ? 0 : ystep, 0);
    plslabelfunc(NULL, NULL);
    if (p->ylabel) {
        escape_text(p->ylabel, label, sizeof label);
        plmtex("l", ylabel_disp, 0.5, 0.5, label);
    }
    if (bottom && c->xlabel) {
        escape_text(c->xlabel, label, sizeof label);
        plmtex("b", 3.2, 0.5, 0.5, label);
    }
}

static void set_colours(const cli_chart *c, int n_curves)
{
    plscmap0n(COL_CURVE + N_PALETTE + n_curves);
    for (int k = 0; k < n_curves; k++) {
        unsigned v = c->curves[k].rgb;
        plscol0(COL_CURVE + N_PALETTE + k, (PLINT)(v >> 16 & 255), (PLINT)(v >> 8 & 255),
                (PLINT)(v & 255));
    }
    plscol0(COL_BG, 255, 255, 255);
    plscol0(COL_FG, 0, 0, 0);
    plscol0(COL_GRID, 215, 215, 215);
    for (int k = 0; k < N_PALETTE; k++) {
        plscol0(COL_CURVE + k, palette[k][0], palette[k][1], palette[k][2]);
    }
}

static const char *chart_cmd = "plot";

/* PLplot ends the process after a fatal error of its own (it cannot go on): say it our way. */
static int plplot_exit(const char *message)
{
    fprintf(stderr, "limber %s: PLplot: %s\n", chart_cmd, message);
    return CLI_BAD_INPUT;
}

static void draw_panels(const cli_chart *c, double xlo, double xhi, const double *ylo,
                        const double *yhi, PLFLT *px, PLFLT *py)
{
    chart_layout L = layout_for(c, ylo, yhi);
    double top = L.k * (c->title && *c->title ? TOP_PX : TOP_NOTITLE_PX) / (double)c->h;
    double bottom = L.k * BOTTOM_PX / (double)c->h, gap = L.k * GAP_PX / (double)c->h;
    double each = (1 - top - bottom - gap * (c->n_panels - 1)) / c->n_panels;
    double left = L.left_px / c->w, right = 1 - L.right_px / c->w;
    char title[256], label[256];
    for (int k = 0; k < c->n_panels; k++) {
        const cli_panel *p = &c->panels[k];
        double y1 = 1 - top - k * (each + gap);
        plvpor(left, right, y1 - each, y1);
        plwind(xlo, xhi, ylo[k], yhi[k]);
        draw_axes(c, p, k == c->n_panels - 1, c->logy ? 0 : y_tick_step(ylo[k], yhi[k]),
                  L.ylabel_disp);
        if (k == 0 && c->title && *c->title) {
            escape_text(c->title, title, sizeof title);
            plschr(0, 1.25 * TEXT_SCALE);
            plmtex("t", 0.8, 0.5, 0.5, title);
            plschr(0, TEXT_SCALE);
        }
        plwidth(1.1);
        for (int i = p->first; i < p->first + p->n; i++) {
            plcol0(curve_colour(c, i));
            draw_curve(c, &c->curves[i], px, py);
        }
        plwidth(1);
        plcol0(COL_FG);
        for (int i = 0; i < c->n_notes; i++) {
            const cli_note *nt = &c->notes[i];
            double x = axis_value(nt->x, c->logx), y = axis_value(nt->y, c->logy);
            if (nt->panel == k && isfinite(x) && isfinite(y)) {
                escape_text(nt->text, label, sizeof label);
                plptex(x, y, 1, 0, nt->just, label);
            }
        }
        draw_legend(c, p, each * c->h / L.k);
    }
}

/* Points on log axes that are not > 0 are not drawn: say how many, so none vanish unseen. */
static void count_left_out(const cli_chart *c, int n_curves)
{
    for (int k = 0; k < n_curves; k++) {
        const cli_curve *cu = &c->curves[k];
        size_t out = 0;
        for (size_t i = 0; i < cu->n; i++) {
            double x = cu->x[i * cu->stride], y = cu->y[i * cu->stride];
            out += (c->logx && isfinite(x) && x <= 0) || (c->logy && isfinite(y) && y <= 0);
        }
        if (out) {
            fprintf(stderr,
                    "limber %s: %zu values of %s are not > 0 and are left out of the log "
                    "axis\n",
                    chart_cmd, out, cu->label);
        }
    }
}

int cli_chart_write(const char *cmd, const cli_chart *c)
{
    const char *dev = cli_chart_device(c->path);
    int n_curves = 0;
    size_t most = 1;
    double xlo, xhi, *ylo = NULL, *yhi = NULL;
    PLFLT *px = NULL, *py = NULL;
    FILE *probe;
    chart_cmd = cmd;
    for (int k = 0; k < c->n_panels; k++) {
        int end = c->panels[k].first + c->panels[k].n;
        n_curves = end > n_curves ? end : n_curves;
    }
    for (int k = 0; k < n_curves; k++) {
        most = c->curves[k].n > most ? c->curves[k].n : most;
    }
    if (!dev) {
        fprintf(stderr, "limber %s: cannot tell the format of '%s': name it .png, .svg or .pdf\n",
                cmd, c->path);
        return CLI_BAD_INPUT;
    }
    if (!x_range(c, n_curves, &xlo, &xhi)) {
        fprintf(stderr, "limber %s: the chosen signals have no %svalue to draw\n", cmd,
                c->logx || c->logy ? "positive finite " : "finite ");
        return CLI_BAD_INPUT;
    }
    ylo = malloc((size_t)c->n_panels * sizeof *ylo);
    yhi = malloc((size_t)c->n_panels * sizeof *yhi);
    px = malloc(2 * most * sizeof *px);
    py = malloc(2 * most * sizeof *py);
    if (!ylo || !yhi || !px || !py) {
        fprintf(stderr, "limber %s: out of memory\n", cmd);
        goto fail;
    }
    for (int k = 0; k < c->n_panels; k++) {
        if (!y_range(c, &c->panels[k], xlo, xhi, &ylo[k], &yhi[k])) {
            fprintf(stderr, "limber %s: the values span too wide a range to draw\n", cmd);
            goto fail;
        }
    }
    /* PLplot cannot report a file it fails to open other than by ending the process: find out
     * first, so an unwritable path is an ordinary error. */
    probe = fopen(c->path, "wb");
    if (!probe) {
        fprintf(stderr, "limber %s: cannot write '%s': %s\n", cmd, c->path, strerror(errno));
        goto fail;
    }
    fclose(probe);
    count_left_out(c, n_curves);
    plsexit(plplot_exit);
    plsdev(dev);
    plsfnam(c->path);
    plspage(0, 0, c->w, c->h, 0, 0);
    set_colours(c, n_curves);
    plinit();
    pladv(0);
    plschr(0, TEXT_SCALE);
    /* Tick labels written out (0.005) rather than scaled by an exponent over the axis, which
     * would sit in the panel above. */
    plsyax(8, 0);
    plsxax(8, 0);
    draw_panels(c, xlo, xhi, ylo, yhi, px, py);
    plend();
    free(ylo);
    free(yhi);
    free(px);
    free(py);
    return CLI_OK;
fail:
    free(ylo);
    free(yhi);
    free(px);
    free(py);
    return CLI_BAD_INPUT;
}
