/*
 * The flexible-vehicle plant library (issue 5): one descriptor per block type, one file each in
 * blocks/aero/, written against limber/block.h only. Frames, signs and units for every type are
 * in docs/physics/conventions.md; each type's physics in docs/physics/<topic>.md.
 *
 * Internal helpers use the lb__aero_ prefix. The generic parameter helpers of the core library
 * (lb_block_fail, lb_param_numel, ... in limber/blockutil.h, public and header-only, which the
 * core library uses too) are reused rather than copied, so every file here builds unchanged as
 * a plugin (tests/plugins/aero_atmosphere.c proves it).
 */
#ifndef LIMBER_BLOCKS_AERO_H
#define LIMBER_BLOCKS_AERO_H

#include "limber/block.h"

/* Rigid body (docs/physics/rigid-body.md) */
extern const lb_block_type lb_block_RigidBody6DOF;
extern const lb_block_type lb_block_RigidBody6DOFVariableMass;
extern const lb_block_type lb_block_RigidBodyPitch;
/* Mass properties over the flight (docs/physics/variable-mass.md) */
extern const lb_block_type lb_block_MassProperties;
extern const lb_block_type lb_block_MassPropertiesTable;
/* Elastic line (docs/physics/flex-beam.md) */
extern const lb_block_type lb_block_FlexBeam;
/* Sensors (docs/physics/sensors.md) */
extern const lb_block_type lb_block_RateGyro;
extern const lb_block_type lb_block_IntegratingGyro;
extern const lb_block_type lb_block_Accelerometer;
extern const lb_block_type lb_block_RateGyro3;
extern const lb_block_type lb_block_IntegratingGyro3;
extern const lb_block_type lb_block_Accelerometer3;

/* ---- RigidBody6DOF core (rigid_body_6dof.c), shared with the variable-mass variant ----------
 * States: body velocity V (0..2), body rate Omega (3..5), quaternion q0..q3 (6..9, scalar first,
 * body to inertial), inertial position (10..12). The initial-condition parameters V0, omega0,
 * euler0, pos0 and the quaternion gain k_quat sit at ic_base .. ic_base + 4 of the descriptor;
 * inputs F (0) and M (1) come first. */
enum { LB__AERO_RB6_NX = 13, LB__AERO_RB6_N_OUT = 9, LB__AERO_RB6_N_IC = 5 };
/* Check the initial conditions, fix widths of F, M and the outputs, the states and feedthrough
 * (only the three acceleration outputs depend on the inputs). */
lb_status lb__aero_rb6_setup(lb_setup *s, int ic_base);
/* Initial states from the parameters (Euler angles to quaternion). */
lb_status lb__aero_rb6_init(lb_block *b, int ic_base);
/* The mass properties of one evaluation: m, I and I^-1 (row-major), and optionally (F_add and
 * M_add both set, or both NULL) a force and a moment about the CG added to the inputs F and M:
 * the variable-mass terms (docs/physics/variable-mass.md). */
typedef struct lb__aero_rb6_mass {
    double m;
    const double *I, *I_inv;
    const double *F_add, *M_add;
} lb__aero_rb6_mass;
/* Derivatives (when dx is not NULL) and the accelerations for given mass properties. Pure. */
void lb__aero_rb6_eval(const lb_block *b, int ic_base, const lb__aero_rb6_mass *mp, double *dx,
                       double *v_dot, double *omega_dot);
/* All outputs for given mass properties. Pure. */
void lb__aero_rb6_outputs(lb_block *b, int ic_base, const lb__aero_rb6_mass *mp);
/* Major-step renormalization of the quaternion when it drifted (sets x_changed). */
lb_status lb__aero_rb6_update(lb_block *b);
/* The output ports of both 6DOF types. */
extern const lb_port_decl lb__aero_rb6_out[LB__AERO_RB6_N_OUT];
/* inv = A^-1 for a 3 x 3 row-major A; returns 0 when A is singular (|det| tiny). */
int lb__aero_inv3(const double *A, double *inv);

/* Part B types (slosh, engine, actuator, aerodynamics, atmosphere) are declared below. */
/* Slosh (docs/physics/slosh.md) */
extern const lb_block_type lb_block_Slosh;
extern const lb_block_type lb_block_Slosh2Axis;
/* Engine and actuator (docs/physics/engine.md, docs/physics/actuator.md) */
extern const lb_block_type lb_block_GimbaledEngine;
extern const lb_block_type lb_block_GimbaledEngine2Axis;
extern const lb_block_type lb_block_Actuator;
/* Aerodynamics and atmosphere (docs/physics/aerodynamics.md, docs/physics/atmosphere.md) */
extern const lb_block_type lb_block_DistributedAero;
extern const lb_block_type lb_block_DistributedAero3D;
extern const lb_block_type lb_block_Atmosphere;
extern const lb_block_type lb_block_DynamicPressure;

/* Every type above, namespace "aero" (library.c). */
extern const lb_library lb_aero_library;

#endif
