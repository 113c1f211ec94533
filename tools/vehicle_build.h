/*
 * The pieces both vehicle builders use (tools/vehicle_build.c: the pitch plane and the shared
 * helpers; tools/vehicle_build3d.c: the spatial model): a diagram document built with cJSON, one
 * failed allocation making the whole result NULL.
 */
#ifndef LIMBER_TOOLS_VEHICLE_BUILD_H
#define LIMBER_TOOLS_VEHICLE_BUILD_H

#include <stddef.h>

#include <cjson/cJSON.h>

#include "tools/vehicle.h"

/* An expression or a name from parts ("%s_T"), in a small buffer. */
typedef struct vb_text {
    char s[512];
} vb_text;

/* A build in progress: one failed allocation makes the whole result NULL. */
typedef struct vb {
    int nomem;
} vb;

vb_text vb_fmt(const char *f, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

cJSON *vb_ok(vb *B, cJSON *item);
void vb_put_num(vb *B, cJSON *obj, const char *key, double x);
void vb_put_str(vb *B, cJSON *obj, const char *key, const char *s);
void vb_put_vec(vb *B, cJSON *obj, const char *key, const vh_vec *v);
/* The shortest decimal text that reads back as x. */
void vb_shortest(char *buf, size_t size, double x);
/* A vector parameter, "c*ones(1, n)" when every element is c. */
void vb_put_vec_or_uniform(vb *B, cJSON *obj, const char *key, const vh_vec *v);
/* A block of type in blocks; its params object. */
cJSON *vb_block(vb *B, cJSON *blocks, const char *name, const char *type);
/* A subsystem in blocks with its ports; its blocks and connections. */
void vb_subsystem(vb *B, cJSON *blocks, const char *name, const char *const *in, int n_in,
                  const char *const *out, int n_out, cJSON **sub_blocks, cJSON **sub_conns);
void vb_connect(vb *B, cJSON *conns, const char *from, const char *to);
void vb_log_signal(vb *B, cJSON *logs, const char *signal, const char *name);
/* "[a_x b_x ...]" of parameter names. */
void vb_name_list(char *buf, size_t size, const char *const *names, int n, const char *suffix);
/* The parameters both models share: flight condition, structure, mass, engines, tanks, aero,
 * sensors, program and control law. */
void vb_parameters(vb *B, cJSON *p, const vehicle *v);
/* A FlexBeam's parameters from the structure (stations, masses, EI or compliance, modes,
 * damping) and its load stations: the gimbals (<E>_x_gimbal), then the tanks (<K>_x). The same
 * for the pitch plane and for both planes of the spatial model. */
void vb_beam_params(vb *B, cJSON *beam, const vehicle *v);
/* A Sum of n inputs, all '+'. */
void vb_sum_block(vb *B, cJSON *blocks, const char *name, int n);
/* The FlightProgram 'program' (and its 'clock'), wired to the plant's V (and altitude). */
void vb_program(vb *B, cJSON *top, cJSON *conns, const vehicle *v);
/* The <simulation> settings. */
void vb_settings(vb *B, cJSON *top, const vehicle *v);

#endif
