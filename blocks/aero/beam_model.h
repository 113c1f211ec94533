/*
 * The lumped-mass elastic line behind FlexBeam (docs/physics/flex-beam.md): lumping a distributed
 * mass onto stations, exact Euler–Bernoulli influence coefficients (clamped at the first station),
 * the free–free compliance by inertia relief, the elastic modes, load distribution onto stations
 * and cubic-spline interpolation of nodal shapes. Setup/init-time code only: these functions may
 * call LAPACK and allocate scratch; none of them is meant for the hot path.
 *
 * Matrices are dense, row-major, n x n (n = number of stations). Stations are strictly
 * increasing, measured from the nose, positive aft (docs/physics/conventions.md).
 *
 * Scratch comes from the block's host (lb_host_alloc: the context's allocator), so an
 * out-of-memory test of the embedding program reaches it; LB_ERR_NOMEM when it refuses.
 */
#ifndef LIMBER_BLOCKS_AERO_BEAM_MODEL_H
#define LIMBER_BLOCKS_AERO_BEAM_MODEL_H

#include "limber/block.h"

/* Lump a mass per length mu (given at the stations, linear in between) onto the stations: each
 * station receives the exact integral of mu over its tributary length (half of each adjacent
 * interval), so the masses add up to the exact integral of mu over [s_0, s_{n-1}]. */
void lb__aero_beam_lump(int n, const double *s, const double *mu, double *m);

/* Exact influence coefficients of an Euler–Bernoulli beam clamped at s[0] (a cantilever), with
 * EI given at the stations and linear in between:
 *   C_ij = integral_{s_0}^{min(s_i, s_j)} (s_i - x)(s_j - x) / EI(x) dx      (m/N),
 * integrated by 5-point Gauss–Legendre per interval: exact to rounding for a uniform interval. */
void lb__aero_beam_clamped(int n, const double *s, const double *EI, double *C);

/* Free–free compliance with inertia relief: G = A C A^T, A = I - R (R^T M R)^-1 R^T M, with R the
 * rigid modes [1, s_i] (heave, pitch) and M = diag(m). G is symmetric, G M R = 0 and R^T M G = 0:
 * a load is first balanced by the rigid-body inertia loads, and the deflection is measured from
 * the mean axes. Idempotent (projecting an already free–free G leaves it unchanged). C and G may
 * be the same array. Returns LB_ERR_NOMEM or LB_OK. */
lb_status lb__aero_beam_relieve(const lb_host *host, int n, const double *s, const double *m,
                                const double *C, double *G);

/* Elastic modes of G M phi = (1 / omega^2) phi (paper eq. 3 undamped, Delta = G): the eigenvalues
 * of the symmetric M^1/2 G M^1/2 by LAPACK dsyev. Eigenvalues at or below 1e-12 of the largest
 * are rigid-body or immobile (clamped) directions and are not elastic modes. Returns in omega[k]
 * (ascending) and the columns of phi (n x n_max, row-major: phi[i * n_max + k]) the first
 * min(n_max, elastic) modes, mass-normalized (phi^T M phi = 1) with phi at the first station
 * made positive (or the first nonzero entry), and the number of elastic modes found in
 * *n_elastic (which may exceed n_max). Returns LB_ERROR when LAPACK fails. */
lb_status lb__aero_beam_modes(const lb_host *host, int n, const double *m, const double *G,
                              int n_max, double *omega, double *phi, int *n_elastic);

/* Cubic spline through the nodal values y[0..n-1] at stations s: natural at both ends, or with
 * zero slope at s[0] when clamped is set. Evaluates the value and the slope d/ds at the n_x
 * points x (held to the end value/slope of the end cubic outside [s_0, s_{n-1}]: extrapolated by
 * the end cubic). Either output may be NULL. Returns LB_ERR_NOMEM or LB_OK. */
lb_status lb__aero_beam_spline(const lb_host *host, int n, const double *s, const double *y,
                               int clamped, int n_x, const double *x, double *value, double *slope);

/* Linear shape functions distributing a point load at station x onto the two stations around it:
 * returns k with weights (1 - frac) on k and frac on k + 1 (frac 0 at or beyond an end, or on a
 * station). This keeps both the resultant force and its moment. */
int lb__aero_beam_share(int n, const double *s, double x, double *frac);

/* The number of stations that can move under load (C_ii > 0): the elastic modes a clamped
 * compliance can have. */
int lb__aero_beam_mobile(int n, const double *C);

/* Frequency constants beta_n L of a uniform Euler–Bernoulli beam (VALIDATION.md): free–free
 * (clamped == 0) or cantilever, n = 1..4; 0 outside that range. */
double lb__aero_beam_beta_l(int clamped, int n);

#endif
