/*
 * Line charts of limber's pictures (limber plot, and any command that draws curves against a
 * shared x axis), drawn by PLplot: PNG and PDF through its cairo drivers, SVG through its own
 * svg driver, whose labels stay <text> elements that a reader can search and a test can parse.
 * The chart is a column of panels stacked on one x axis, each with its own y axis, label and
 * legend; only the bottom panel numbers the x axis.
 */
#ifndef LIMBER_TOOLS_PLOT_CHART_H
#define LIMBER_TOOLS_PLOT_CHART_H

#include <stddef.h>

/* One curve: n points (x[i * stride], y[i * stride]); a non-finite x or y leaves a gap. */
typedef struct cli_curve {
    const char *label; /* in the panel's legend */
    const double *x, *y;
    size_t n, stride;
    int stairs;  /* hold each value until the next sample (a discrete signal) */
    int points;  /* a marker at each point, no line (a pole map) */
    int has_rgb; /* drawn in rgb (0xRRGGBB) instead of the palette's colour */
    unsigned rgb;
} cli_curve;

typedef struct cli_panel {
    const char *ylabel; /* "theta (rad)"; NULL: none */
    int first, n;       /* its curves: curves[first .. first + n) */
    double ylo, yhi;    /* the y range; ylo >= yhi: from the data, with 5% margins */
} cli_panel;

/* A text in a panel at (x, y) in data units (a label next to a marked point): its left end
 * there (just 0), its middle (0.5) or its right end (1). */
typedef struct cli_note {
    int panel;
    double x, y;
    const char *text;
    double just;
} cli_note;

typedef struct cli_chart {
    const char *path;   /* the file; its extension (.png, .svg, .pdf) chooses the format */
    int w, h;           /* pixels (points for SVG and PDF) */
    const char *title;  /* above the top panel; NULL or "" for none */
    const char *xlabel; /* under the bottom panel: "time (s)" */
    double xlo, xhi;    /* xlo >= xhi: from the data, without margins */
    int logx, logy;     /* logarithmic axes (values <= 0 are left out, and counted) */
    const cli_curve *curves;
    const cli_panel *panels;
    int n_panels;
    const cli_note *notes; /* drawn over the curves; NULL: none */
    int n_notes;
} cli_chart;

/* The device for path's extension ("pngcairo", "svg", "pdfcairo"), NULL for any other. */
const char *cli_chart_device(const char *path);

/* Draw the chart into its file. Returns 0; or prints "limber CMD: ..." and returns 2 (the file
 * cannot be written, no finite value to draw); a half-written file is removed. Not
 * re-entrant: PLplot keeps one global state. */
int cli_chart_write(const char *cmd, const cli_chart *c);

#endif
