/*
 * The animated PNG of limber plot --animate: frames drawn by PLplot (plot_anim.c) laid out as
 * APNG chunks, compressed by zlib. Still images are PLplot's own (plot_chart.c).
 */
#ifndef LIMBER_TOOLS_PLOT_APNG_H
#define LIMBER_TOOLS_PLOT_APNG_H

#include <stdio.h>

/* An animated PNG (APNG 1.0, the Mozilla specification) written frame by frame: every frame is
 * full size, replaces the previous one (dispose op NONE, blend op SOURCE) and shows for
 * delay_num/delay_den seconds; the animation loops forever. The first frame is also the still
 * image that viewers without APNG support show. Frames are compressed by zlib. */
typedef struct cli_apng cli_apng;

/* Write the signature, IHDR and acTL of a w x h animation of frames frames to f (borrowed, not
 * closed). Returns the writer, or NULL when out of memory or a write failed (errno says why). */
cli_apng *cli_apng_begin(FILE *f, int w, int h, int frames, unsigned delay_num, unsigned delay_den);
/* Append the next frame: rgb holds h rows of w RGB triples, the top row first. Returns 0, or
 * -1 (errno says why; EINVAL when all the frames announced were already written). */
int cli_apng_frame(cli_apng *a, const unsigned char *rgb);
/* Write IEND and free the writer (NULL-safe). Returns 0, or -1 when fewer frames than announced
 * were written (EINVAL) or the write failed; the writer is freed either way. */
int cli_apng_end(cli_apng *a);

#endif
