/*
 * limber plot --animate: a vector signal drawn against its station coordinates, one frame per
 * chosen row of the CSV, as an animated PNG. The axes are fixed over the whole animation so the
 * motion shows, as in the bending-mode animations of the elastic axis.
 */
#ifndef LIMBER_TOOLS_PLOT_ANIM_H
#define LIMBER_TOOLS_PLOT_ANIM_H

#include <stddef.h>
#include <stdio.h>

typedef struct cli_anim {
    const double *v; /* the CSV's rows, row-major, ncol values each; column 0 is time */
    size_t ncol;
    const size_t *rows; /* the row shown in each frame, frames of them */
    int frames;
    const int *cols;        /* the columns of the signal's elements 1..n */
    const double *stations; /* the n station coordinates */
    int n;
    double scale;       /* displacements are drawn multiplied by it */
    int w, h;           /* image size */
    const char *title;  /* above the chart; NULL or "" for none */
    const char *signal; /* the signal's name, for the vertical axis */
    const char *unit;   /* its unit, NULL for none */
} cli_anim;

/* Draw the frames and write them to f (borrowed) as an APNG at 25 frames per second. All
 * pointers in a are borrowed. Returns 0, or -1 when out of memory or a write failed (errno says
 * why). Re-entrant. */
int cli_plot_animate(FILE *f, const cli_anim *a);

#endif
