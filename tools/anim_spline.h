/*
 * The elastic line between the stations for limber animate --bending: the cubic spline through
 * the logged displacements, with the end conditions FlexBeam interpolates its mode shapes with
 * (docs/physics/flex-beam.md, "Interpolation"): natural at both ends (zero bending moment) for a
 * free-free beam, zero slope at the first station and natural at the last for a clamped one.
 * Since FlexBeam's outputs are sums of such splines of its modes, and the spline of a sum is the
 * sum of the splines, the spline through w reproduces FlexBeam's own slope output (checked by
 * tests/ref_anim.py). Its value and first derivative at the stations define each piece (cubic
 * Hermite); the second derivative is linear on each piece.
 */
#ifndef LIMBER_TOOLS_ANIM_SPLINE_H
#define LIMBER_TOOLS_ANIM_SPLINE_H

#include <stddef.h>

/* For each of the frames sets of n values y (frame k at y[k * n], stations s strictly
 * increasing, n >= 2), the first and second derivatives d/ds at the stations into d1 and d2
 * (same layout). The tridiagonal system of the spline is solved by LAPACK dgtsv for all frames
 * at once. A value that is not finite makes its frame's derivatives not finite. Returns 0, or
 * -1 when out of memory or LAPACK fails. Re-entrant. */
int anim_spline_slopes(int n, const double *s, int clamped, size_t frames, const double *y,
                       double *d1, double *d2);

#endif
