/*
 * What the GimbaledEngine and GimbaledEngine2Axis blocks share (docs/physics/engine.md): the
 * parameters both descriptors start with, in this order, their checks, and the lever arm and
 * inertia terms of eq. 11 derived from them. Pure functions but the check, which logs its
 * message through the setup's host.
 */
#ifndef LIMBER_BLOCKS_AERO_ENGINE_MODEL_H
#define LIMBER_BLOCKS_AERO_ENGINE_MODEL_H

#include "limber/block.h"

enum {
    LB__ENGINE_P_XG = 0,
    LB__ENGINE_P_XCG,
    LB__ENGINE_P_MD,
    LB__ENGINE_P_LH,
    LB__ENGINE_P_JD,
    LB__ENGINE_P_SMALL,
    LB__ENGINE_P_FORCE,
    LB__ENGINE_N_COMMON
};

typedef struct lb__aero_engine_arm {
    double l_cg;     /* gimbal station - x_cg, m */
    double mlh;      /* m_d l_h, kg m */
    double I_hinge;  /* J_d + m_d l_h^2, kg m^2: the engine's inertia about the hinge */
    int small_angle; /* 1: the linear static form */
    int paper_force; /* 1: F_d = M_d / l_cg (paper eq. 11); 0: F_d = m_d l_h delta'' */
} lb__aero_engine_arm;

/* Check the shared parameters; LB_OK or LB_ERROR with a message naming the parameter. */
lb_status lb__aero_engine_check(const lb_setup *s);
/* The arm from checked parameters. */
void lb__aero_engine_arm_init(const lb_param *params, lb__aero_engine_arm *w);

#endif
