/*
 * What the sensors share (docs/physics/sensors.md): each computes its true measurand from its
 * inputs, and this file turns it into a reading through the sensor dynamics (ideal, first- or
 * second-order), scale factor, bias, seeded band-limited noise and quantization. The single-axis
 * types (RateGyro, IntegratingGyro, Accelerometer) have one measurand; the 3-axis types
 * (RateGyro3, IntegratingGyro3, Accelerometer3) have three, each read through its own copy of the
 * chain (its own filter states and its own noise stream, the axis number). The common parameters
 * sit at a base index in each descriptor, in the order of the enum below; LB__AERO_SENSOR_PARAMS
 * expands to their declarations.
 */
#ifndef LIMBER_BLOCKS_AERO_SENSOR_COMMON_H
#define LIMBER_BLOCKS_AERO_SENSOR_COMMON_H

#include "limber/block.h"

enum {
    LB__AERO_SENSOR_BANDWIDTH = 0,
    LB__AERO_SENSOR_DAMPING,
    LB__AERO_SENSOR_BIAS,
    LB__AERO_SENSOR_SCALE,
    LB__AERO_SENSOR_NOISE,
    LB__AERO_SENSOR_NOISE_TS,
    LB__AERO_SENSOR_QUANT,
    LB__AERO_SENSOR_CHANNEL,
    LB__AERO_SENSOR_N_PARAMS
};

/* The most axes a sensor reads (a 3-axis type). */
enum { LB__AERO_SENSOR_MAX_AXES = 3 };

/* The common parameter declarations, in enum order (put them at the descriptor's base index). */
#define LB__AERO_SENSOR_PARAMS                                                                     \
    {"bandwidth", LB_PARAM_REAL, "0",                                                              \
     "Sensor bandwidth omega_s (rad/s); 0 = ideal (no dynamics)."},                                \
        {"damping", LB_PARAM_REAL, "0",                                                            \
         "0: first-order lag omega_s / (s + omega_s); > 0: second order with this damping "        \
         "ratio."},                                                                                \
        {"bias", LB_PARAM_REAL, "0",                                                               \
         "Constant bias added to the reading (output units); a 3-axis sensor takes one value "     \
         "or one per axis."},                                                                      \
        {"scale_factor", LB_PARAM_REAL, "1",                                                       \
         "Scale factor multiplying the filtered measurand; a 3-axis sensor takes one value or "    \
         "one per axis."},                                                                         \
        {"noise_density", LB_PARAM_REAL, "0",                                                      \
         "White-noise density sigma_d (output units x sqrt(s)); each held sample has standard "    \
         "deviation sigma_d / sqrt(noise_sample_time). 0 = off."},                                 \
        {"noise_sample_time", LB_PARAM_REAL, "0.001",                                              \
         "Hold period of the band-limited noise (s), > 0."},                                       \
        {"quantization", LB_PARAM_REAL, "0", "Quantization step of the reading; 0 = off."},        \
    {                                                                                              \
        "channel", LB_PARAM_REAL, "1",                                                             \
            "Which element (1-based) of the elastic input(s) is this sensor's station."            \
    }

/* Check the common parameters (at base), fix every input to width 1 except elastic_input (any
 * width >= channel), the output to width 1, the states (0, 1 or 2) and the feedthrough (none
 * when the sensor has dynamics). */
lb_status lb__aero_sensor_setup(lb_setup *s, int base, int elastic_input);
/* The same for n_axes measurands (1 .. LB__AERO_SENSOR_MAX_AXES): width[i] > 0 fixes input i to
 * that width, width[i] == 0 marks an elastic input (any width >= channel); the output has n_axes
 * values and the block order * n_axes states (axis a owns states a * order ..). */
lb_status lb__aero_sensor_setup_axes(lb_setup *s, int base, int n_axes, const int *width);
/* Zero the filter states (unless restoring). */
lb_status lb__aero_sensor_init(lb_block *b);
/* The element of the elastic input this sensor reads. */
double lb__aero_sensor_elastic(const lb_block *b, int base, int elastic_input);
/* y[0] = quantize(scale * filtered + bias + noise(t)). Pure. */
void lb__aero_sensor_outputs(lb_block *b, int base, double truth);
/* The filter's derivatives driven by the true measurand. Pure. */
void lb__aero_sensor_derivatives(lb_block *b, int base, double truth);
/* n_axes readings y[0][a], axis a with noise stream a; truth (n_axes values) is only read by an
 * ideal sensor (pass NULL when the block has states: its inputs may not be final). Pure. */
void lb__aero_sensor_outputs_axes(lb_block *b, int base, int n_axes, const double *truth);
/* The filters' derivatives of the n_axes measurands. Pure. */
void lb__aero_sensor_derivatives_axes(lb_block *b, int base, int n_axes, const double *truth);

#endif
