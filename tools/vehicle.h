/*
 * limber vehicle: the vehicle data file (docs/vehicle-file.md, schemas/vehicle.schema.json) and
 * the diagram assembled from it.
 *
 * vehicle_read.c reads the file (cJSON, with json_pos.c's positions so every error is
 * file:line:col with its JSON pointer); vehicle_build.c turns the data into a diagram made only
 * of library blocks, as a cJSON diagram document that the ordinary JSON diagram reader loads
 * into the model tree (so the writers of engine/io print it, in XML or JSON).
 */
#ifndef LIMBER_TOOLS_VEHICLE_H
#define LIMBER_TOOLS_VEHICLE_H

#include <cjson/cJSON.h>

#include "limber/limber.h"

enum { VH_NAME = 48, VH_MAX_ITEMS = 16 };

/* A vector of numbers as written (n of them). */
typedef struct vh_vec {
    double *v;
    int n;
} vh_vec;

typedef struct vh_tank {
    char name[VH_NAME];
    double radius, bottom, fill, density, damping;
    int has_damping;
    int spherical; /* spatial model: the exact spherical pendulum (0: the linearised one) */
    double share;  /* propellant mass model: this tank's share of the engines' flow */
    int has_share;
    vh_vec fill_table; /* mass table model: the fill depth at each of the table's times */
} vh_tank;

typedef struct vh_engine {
    char name[VH_NAME];
    double thrust, gimbal, mass, l_h, inertia;
    double y_gimbal, z_gimbal; /* spatial model: the hinge's offset from the centerline */
    double isp;                /* propellant mass model: specific impulse, s */
    int has_isp;
    /* the gimbal actuator: second order, position and rate limits */
    double wn, zeta, limit, rate_limit;
} vh_engine;

typedef enum vh_sensor_kind {
    VH_RATE_GYRO = 0,
    VH_INTEGRATING_GYRO,
    VH_ACCELEROMETER
} vh_sensor_kind;

typedef struct vh_sensor {
    char name[VH_NAME];
    vh_sensor_kind kind;
    double station, bandwidth, damping;
} vh_sensor;

typedef enum vh_variable { VH_BY_TIME = 0, VH_BY_AIRSPEED, VH_BY_ALTITUDE } vh_variable;

/* How the rigid-body mass properties vary: constant, a table over time, or the propellant
 * the engines draw from the tanks. */
typedef enum vh_mass_model {
    VH_MASS_CONSTANT = 0,
    VH_MASS_TABLE,
    VH_MASS_PROPELLANT
} vh_mass_model;

typedef struct vehicle {
    char name[VH_NAME];
    vh_vec stations;
    /* structure: lumped masses and bending stiffness per station (a scalar is broadcast) */
    vh_vec masses, EI;
    vh_vec compliance; /* instead of EI: N x N, row-major (n = N * N), m/N */
    int modes;
    double bend_damping;
    /* rigid-body mass properties; each may be left to the structure's lumped masses */
    double mass, x_cg, Iyy, Ixx, Izz;
    int has_mass, has_x_cg, has_Iyy, has_Ixx, has_Izz;
    /* spatial model: how they vary (tables: n rows of times, m, x_cg, [Ixx Iyy Izz]; propellant:
     * the dry vehicle and the tanks' liquid) and which variable-mass terms the body models */
    vh_mass_model mass_model;
    vh_vec mt_times, mt_m, mt_x_cg, mt_I; /* mt_I: 3 per row */
    double dry_mass, x_dry, I_dry[3];
    int terms; /* 0 none, 1 jet_damping, 2 full */
    /* aerodynamics: normal-force slope of each station's segment, on S_ref */
    double S_ref;
    vh_vec cn;
    /* spatial model: coefficients against Mach (cn, cn_yaw: one row of N per Mach number) */
    vh_vec mach, cn_table, cn_yaw;
    vh_tank tanks[VH_MAX_ITEMS];
    int n_tanks;
    vh_engine engines[VH_MAX_ITEMS];
    int n_engines;
    vh_sensor sensors[VH_MAX_ITEMS];
    int n_sensors;
    /* the flight: frozen (V and qbar held, the axial equation balanced) or an ascent under
     * uniform gravity from the initial attitude theta */
    int ascent;
    double V, altitude, alpha, theta, gravity;
    /* the flight program */
    int has_program;
    vh_variable prog_variable;
    vh_vec prog_x, prog_pitch, prog_yaw;
    int gravity_turn, has_gamma_turn;
    double t_turn, gamma_turn;
    /* the attitude control law: delta_c = -(KP (theta_m - theta_c) + KD w_f/(s + w_f) q_m) */
    int has_control;
    double KP, KD, w_f;
    double KP_yaw, KD_yaw, KP_roll, KD_roll; /* spatial model: the yaw and roll channels */
    int rate_sensor, attitude_sensor; /* indices into sensors; attitude -1: integrate the rate */
    /* simulation settings, copied as written (name, value text) */
    char settings[8][2][40];
    int n_settings;
    /* the model: the pitch plane (0) or spatial (1); rigid: no bending, no slosh (spatial) */
    int spatial, rigid;
} vehicle;

/* Read and check a vehicle file; on failure diag holds file:line:col and the message, and the
 * status is LB_ERR_PARSE, LB_ERR_MODEL (bad content), LB_ERR_IO or LB_ERR_NOMEM. */
lb_status vehicle_read(const char *path, vehicle *v, lb_diag *diag);
void vehicle_free(vehicle *v);

/* The diagram of v as a JSON diagram document (cJSON_Delete it); NULL when out of memory. */
cJSON *vehicle_diagram(const vehicle *v);

/* The spatial model's diagram (tools/vehicle_build3d.c), called by vehicle_diagram. */
cJSON *vehicle_diagram_spatial(const vehicle *v);

#endif
