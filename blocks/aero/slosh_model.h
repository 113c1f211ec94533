/*
 * The first-mode mechanical analog of liquid slosh behind the Slosh block
 * (docs/physics/slosh.md): slosh mass, frequency, pendulum length and the locations of the slosh
 * mass and the pendulum hinge for an upright cylindrical tank with a flat bottom (NASA SP-106,
 * Abramson 1966, ch. 6; Dodge 2000, ch. 3) or a spherical tank (frequency tabulated after
 * Budiansky 1960), and the empirical viscous damping of a smooth-walled cylinder.
 *
 * Pure functions of their arguments: no allocation, safe on the hot path and re-entrant.
 * Heights are measured from the tank bottom toward the free surface, which under a forward
 * thrust acceleration is toward the nose (so a station is x_tank - height).
 */
#ifndef LIMBER_BLOCKS_AERO_SLOSH_MODEL_H
#define LIMBER_BLOCKS_AERO_SLOSH_MODEL_H

#include "limber/block.h"

/* First root of J1'(x) = 0: the first antisymmetric slosh mode of an upright cylinder. */
#define LB__AERO_XI1 1.8411837813406593

typedef struct lb__aero_slosh_mode {
    double m_liquid; /* liquid mass m_T, kg */
    double m1;       /* first-mode slosh mass, kg */
    double lambda;   /* frequency parameter omega_1^2 R / a */
    double L1;       /* pendulum length a / omega_1^2 = R / lambda, m */
    double h_mass;   /* height of the slosh mass (the pendulum bob at rest) above the bottom, m */
    double h_hinge;  /* height of the pendulum hinge above the bottom, h_mass + L1, m */
} lb__aero_slosh_mode;

/* Upright cylinder of radius R filled to depth h with liquid of density rho:
 *   lambda = xi1 tanh(xi1 h / R),  m1 / m_T = 2 tanh(xi1 h/R) / ((h/R) xi1 (xi1^2 - 1)),
 *   h_mass = h - (2 R / xi1) tanh(xi1 h / (2R)),  L1 = R / lambda.
 * h <= 0 gives an empty tank (all zeros but L1 = lambda = 0). */
void lb__aero_slosh_cylinder(double R, double h, double rho, lb__aero_slosh_mode *out);

/* The built-in sphere table: fill fraction h / (2R) and omega_1^2 R / a (n entries). */
int lb__aero_sphere_table(const double **fill, const double **lambda);

/* Sphere of radius R filled to depth h (0 < h < 2R): lambda from the table (fill[], lam[], n
 * entries, fill strictly increasing; NULL for the built-in one) by linear interpolation, the
 * hinge at the centre (pressure forces on a sphere all pass through its centre), L1 = R / lambda,
 * and m1 from the static moment identity m1 L1 = m_T d_cg (d_cg: the liquid CG below the centre),
 * capped at m_T. */
void lb__aero_slosh_sphere(double R, double h, double rho, const double *fill, const double *lam,
                           int n, lb__aero_slosh_mode *out);

/* Damping ratio of the first mode in a smooth-walled upright cylinder (Stephens, Leonard & Perry
 * 1962, in SP-106 ch. 4 and Dodge 2000 eq. 4.x): zeta = 0.83 sqrt(nu / sqrt(a R^3)), nu the
 * kinematic viscosity, a the axial acceleration. Returns 0 for a <= 0. */
double lb__aero_slosh_damping(double R, double a, double nu);

/* ---- What the Slosh and Slosh2Axis blocks share -------------------------------------------
 * Both descriptors start with these parameters in this order (slosh.c, slosh_2axis.c). */
enum {
    LB__SLOSH_P_TANK = 0,
    LB__SLOSH_P_MODEL,
    LB__SLOSH_P_R,
    LB__SLOSH_P_XTANK,
    LB__SLOSH_P_XCG,
    LB__SLOSH_P_RHO,
    LB__SLOSH_P_DAMPING,
    LB__SLOSH_P_NU,
    LB__SLOSH_P_STATE0,
    LB__SLOSH_P_TABLE,
    LB__SLOSH_N_COMMON
};

/* The tank as the parameters describe it (work memory of both blocks). */
typedef struct lb__aero_slosh_tank {
    int sphere; /* 1: spherical tank */
    int spring; /* 1: spring-mass states (displacement), 0: pendulum (angle) */
    double R, x_tank, x_cg, rho, nu;
    double zeta; /* given damping ratio, or < 0 for the empirical one */
} lb__aero_slosh_tank;

/* The analog at the current fill and acceleration, with everything the equations need. */
typedef struct lb__aero_slosh_now {
    lb__aero_slosh_mode m;
    double a;   /* axial acceleration, clamped at 0 (no settling: no restoring force) */
    double w2;  /* omega_1^2 */
    double zw2; /* 2 zeta omega_1 */
    double zeta;
    double r_hinge; /* body-x of the hinge, x_cg - station (positive ahead of the CG) */
    double r_mass;  /* body-x of the slosh mass */
} lb__aero_slosh_now;

/* Check the shared parameters (all but state0, which each block checks): the message names the
 * parameter. LB_OK or LB_ERROR (logged through s->host). */
lb_status lb__aero_slosh_check(const lb_setup *s);
/* The tank from checked parameters. */
void lb__aero_slosh_tank_init(const lb_param *params, lb__aero_slosh_tank *w);
/* The analog at fill depth h and axial acceleration a; table is the sphere_table parameter.
 * Pure. */
lb__aero_slosh_now lb__aero_slosh_at(const lb__aero_slosh_tank *w, const lb_param *table, double h,
                                     double a);

#endif
