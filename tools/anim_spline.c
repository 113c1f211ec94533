/*
 * The spline derivatives of anim_spline.h. The unknowns are the second derivatives M_i at the
 * stations (the moment form of the cubic spline, de Boor, A Practical Guide to Splines, ch. IV):
 * on each interior station
 *   h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (D_i - D_{i-1}),  D_i = (y_{i+1} - y_i) / h_i,
 * with M_0 = 0 (natural) or 2 h_0 M_0 + h_0 M_1 = 6 D_0 (zero slope at s_0), and M_{n-1} = 0.
 * The slopes follow from each piece: y'_i = D_i - h_i (2 M_i + M_{i+1}) / 6, and at the last
 * station y'_{n-1} = D_{n-2} + h_{n-2} (M_{n-2} + 2 M_{n-1}) / 6.
 */
#include <lapacke.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "tools/anim_spline.h"

int anim_spline_slopes(int n, const double *s, int clamped, size_t frames, const double *y,
                       double *d1, double *d2)
{
    double *dl = malloc((size_t)n * sizeof *dl), *d = malloc((size_t)n * sizeof *d);
    double *du = malloc((size_t)n * sizeof *du);
    int rc = -1;
    if (!dl || !d || !du || n < 2 || frames == 0 || frames > (size_t)INT32_MAX) {
        goto done;
    }
    d[0] = clamped ? 2.0 * (s[1] - s[0]) : 1.0;
    du[0] = clamped ? s[1] - s[0] : 0.0;
    for (int i = 1; i < n - 1; i++) {
        dl[i - 1] = s[i] - s[i - 1];
        d[i] = 2.0 * (s[i + 1] - s[i - 1]);
        du[i] = s[i + 1] - s[i];
    }
    dl[n - 2] = 0.0;
    d[n - 1] = 1.0;
    /* The right-hand sides, one column (frame) of n after the other: LAPACK's column-major
     * n x frames matrix, solved in place in d2. */
    for (size_t k = 0; k < frames; k++) {
        const double *yk = y + k * (size_t)n;
        double *b = d2 + k * (size_t)n;
        b[0] = clamped ? 6.0 * (yk[1] - yk[0]) / (s[1] - s[0]) : 0.0;
        for (int i = 1; i < n - 1; i++) {
            b[i] = 6.0 * ((yk[i + 1] - yk[i]) / (s[i + 1] - s[i]) -
                          (yk[i] - yk[i - 1]) / (s[i] - s[i - 1]));
        }
        b[n - 1] = 0.0;
    }
    if (LAPACKE_dgtsv(LAPACK_COL_MAJOR, n, (lapack_int)frames, dl, d, du, d2, n) != 0) {
        goto done;
    }
    for (size_t k = 0; k < frames; k++) {
        const double *yk = y + k * (size_t)n, *M = d2 + k * (size_t)n;
        double *sl = d1 + k * (size_t)n;
        for (int i = 0; i < n - 1; i++) {
            double h = s[i + 1] - s[i];
            sl[i] = (yk[i + 1] - yk[i]) / h - h * (2.0 * M[i] + M[i + 1]) / 6.0;
        }
        {
            double h = s[n - 1] - s[n - 2];
            sl[n - 1] = (yk[n - 1] - yk[n - 2]) / h + h * (M[n - 2] + 2.0 * M[n - 1]) / 6.0;
        }
    }
    rc = 0;
done:
    free(dl);
    free(d);
    free(du);
    return rc;
}
