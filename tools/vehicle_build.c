/*
 * The diagram of a vehicle (docs/vehicle-file.md, "What is assembled"): library blocks only,
 * wired as the hand-written test vehicle diagrams/vehicle_pitch.xml is, with every number a
 * named top-level parameter so the result can be read, edited and varied with --set.
 *
 * The diagram is built as a JSON diagram document with cJSON; the command loads it with the
 * ordinary reader (which checks it like any file) and writes it with the ordinary writers.
 *
 * Layout: a subsystem 'vehicle' (the plant: inport delta_c, the gimbal command of the pitch
 * plane; outports the trajectory and every sensor), a FlightProgram 'program' (the attitude
 * command) and, when the file has a control law, a subsystem 'autopilot' (attitude command and
 * sensors in, gimbal command out), as in Fig. 1 of the paper.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/vehicle.h"
#include "tools/vehicle_build.h"

vb_text vb_fmt(const char *f, ...)
{
    vb_text t;
    va_list ap;
    va_start(ap, f);
    vsnprintf(t.s, sizeof t.s, f, ap);
    va_end(ap);
    return t;
}

cJSON *vb_ok(vb *B, cJSON *item)
{
    B->nomem |= item == NULL;
    return item;
}

void vb_put_num(vb *B, cJSON *obj, const char *key, double x)
{
    vb_ok(B, cJSON_AddNumberToObject(obj, key, x));
}

void vb_put_str(vb *B, cJSON *obj, const char *key, const char *s)
{
    vb_ok(B, cJSON_AddStringToObject(obj, key, s));
}

void vb_put_vec(vb *B, cJSON *obj, const char *key, const vh_vec *v)
{
    cJSON *a = vb_ok(B, cJSON_CreateDoubleArray(v->v, v->n));
    if (a != NULL && !cJSON_AddItemToObject(obj, key, a)) {
        cJSON_Delete(a);
        B->nomem = 1;
    }
}

/* The shortest decimal text that reads back as x. */
void vb_shortest(char *buf, size_t size, double x)
{
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, size, "%.*g", prec, x);
        if (strtod(buf, NULL) == x) {
            return;
        }
    }
}

/* A vector parameter, written "c*ones(1, n)" when every element is c (the file's one number
 * for every station), so the diagram reads as the file does. */
void vb_put_vec_or_uniform(vb *B, cJSON *obj, const char *key, const vh_vec *v)
{
    int uniform = v->n > 1;
    for (int i = 1; i < v->n && uniform; i++) {
        uniform = v->v[i] == v->v[0];
    }
    if (uniform) {
        char num[40];
        vb_shortest(num, sizeof num, v->v[0]);
        vb_put_str(B, obj, key, vb_fmt("%s*ones(1, %d)", num, v->n).s);
    } else {
        vb_put_vec(B, obj, key, v);
    }
}

/* A block of type in blocks; its params object (created on first use by the callers). */
cJSON *vb_block(vb *B, cJSON *blocks, const char *name, const char *type)
{
    cJSON *b = vb_ok(B, cJSON_AddObjectToObject(blocks, name));
    if (b != NULL) {
        vb_put_str(B, b, "type", type);
        return vb_ok(B, cJSON_AddObjectToObject(b, "params"));
    }
    return NULL;
}

/* A subsystem in blocks with its ports (NULL-ended lists); its blocks and connections. */
void vb_subsystem(vb *B, cJSON *blocks, const char *name, const char *const *in, int n_in,
                  const char *const *out, int n_out, cJSON **sub_blocks, cJSON **sub_conns)
{
    cJSON *s = vb_ok(B, cJSON_AddObjectToObject(blocks, name));
    cJSON *a;
    *sub_blocks = *sub_conns = NULL;
    if (s == NULL) {
        return;
    }
    vb_put_str(B, s, "type", "subsystem");
    if (n_in > 0) {
        a = vb_ok(B, cJSON_CreateStringArray(in, n_in));
        if (a != NULL && !cJSON_AddItemToObject(s, "inports", a)) {
            cJSON_Delete(a);
            B->nomem = 1;
        }
    }
    a = vb_ok(B, cJSON_CreateStringArray(out, n_out));
    if (a != NULL && !cJSON_AddItemToObject(s, "outports", a)) {
        cJSON_Delete(a);
        B->nomem = 1;
    }
    *sub_blocks = vb_ok(B, cJSON_AddObjectToObject(s, "blocks"));
    *sub_conns = vb_ok(B, cJSON_AddArrayToObject(s, "connections"));
}

void vb_connect(vb *B, cJSON *conns, const char *from, const char *to)
{
    cJSON *c = vb_ok(B, cJSON_CreateObject());
    if (c == NULL) {
        return;
    }
    vb_put_str(B, c, "from", from);
    vb_put_str(B, c, "to", to);
    if (!cJSON_AddItemToArray(conns, c)) {
        cJSON_Delete(c);
        B->nomem = 1;
    }
}

void vb_log_signal(vb *B, cJSON *logs, const char *signal, const char *name)
{
    cJSON *c = vb_ok(B, cJSON_CreateObject());
    if (c == NULL) {
        return;
    }
    vb_put_str(B, c, "signal", signal);
    vb_put_str(B, c, "name", name);
    if (!cJSON_AddItemToArray(logs, c)) {
        cJSON_Delete(c);
        B->nomem = 1;
    }
}

/* "[a_x b_x ...]" of parameter names. */
void vb_name_list(char *buf, size_t size, const char *const *names, int n, const char *suffix)
{
    size_t len = (size_t)snprintf(buf, size, "[");
    for (int i = 0; i < n && len < size; i++) {
        len += (size_t)snprintf(buf + len, size - len, "%s%s%s", i ? " " : "", names[i], suffix);
    }
    if (len < size) {
        snprintf(buf + len, size - len, "]");
    }
}

/* ---- parameters ---------------------------------------------------------------------------- */

void vb_parameters(vb *B, cJSON *p, const vehicle *v)
{
    int n = v->stations.n;
    /* flight condition */
    vb_put_num(B, p, "V0", v->V);
    vb_put_num(B, p, "h0", v->altitude);
    vb_put_num(B, p, "alpha0", v->alpha);
    if (v->ascent) {
        vb_put_num(B, p, "theta0", v->theta);
        vb_put_num(B, p, "g0", v->gravity);
    }
    /* structure and rigid-body mass properties */
    vb_put_vec(B, p, "stations", &v->stations);
    vb_put_vec_or_uniform(B, p, "masses", &v->masses);
    if (v->has_mass) {
        vb_put_num(B, p, "M0", v->mass);
    } else {
        vb_put_str(B, p, "M0", vb_fmt("masses*ones(%d, 1)", n).s);
    }
    if (v->has_x_cg) {
        vb_put_num(B, p, "x_cg", v->x_cg);
    } else {
        vb_put_str(B, p, "x_cg", vb_fmt("masses*stations'/(masses*ones(%d, 1))", n).s);
    }
    if (v->has_Iyy) {
        vb_put_num(B, p, "Iyy", v->Iyy);
    } else {
        vb_put_str(B, p, "Iyy", "masses*((stations - x_cg).^2)'");
    }
    if (v->compliance.n > 0) {
        /* rows of the matrix: [a, b; c, d] */
        int n2 = v->stations.n;
        cJSON *m = vb_ok(B, cJSON_CreateArray());
        for (int i = 0; m != NULL && i < n2; i++) {
            cJSON *row = vb_ok(B, cJSON_CreateDoubleArray(v->compliance.v + i * n2, n2));
            if (row != NULL && !cJSON_AddItemToArray(m, row)) {
                cJSON_Delete(row);
                B->nomem = 1;
            }
        }
        if (m != NULL && !cJSON_AddItemToObject(p, "compliance", m)) {
            cJSON_Delete(m);
            B->nomem = 1;
        }
    } else {
        vb_put_vec_or_uniform(B, p, "EI", &v->EI);
    }
    vb_put_num(B, p, "zeta_bend", v->bend_damping);
    /* engines and their actuators */
    for (int i = 0; i < v->n_engines; i++) {
        const vh_engine *e = &v->engines[i];
        vb_put_num(B, p, vb_fmt("%s_T", e->name).s, e->thrust);
        vb_put_num(B, p, vb_fmt("%s_x_gimbal", e->name).s, e->gimbal);
        vb_put_num(B, p, vb_fmt("%s_m", e->name).s, e->mass);
        vb_put_num(B, p, vb_fmt("%s_l_h", e->name).s, e->l_h);
        vb_put_num(B, p, vb_fmt("%s_J", e->name).s, e->inertia);
        vb_put_num(B, p, vb_fmt("%s_wn", e->name).s, e->wn);
        vb_put_num(B, p, vb_fmt("%s_zeta", e->name).s, e->zeta);
        vb_put_num(B, p, vb_fmt("%s_delta_max", e->name).s, e->limit);
        vb_put_num(B, p, vb_fmt("%s_rate_max", e->name).s, e->rate_limit);
    }
    /* tanks: the slosh mass of the first mode of an upright cylinder (NASA SP-106; the same
     * expression as the Slosh block's, docs/physics/slosh.md), for the axial balance */
    if (v->n_tanks > 0) {
        vb_put_num(B, p, "xi1", 1.8411837813406593); /* the first zero of J1', as Slosh uses */
    }
    for (int i = 0; i < v->n_tanks; i++) {
        const vh_tank *t = &v->tanks[i];
        const char *k = t->name;
        vb_put_num(B, p, vb_fmt("%s_R", k).s, t->radius);
        vb_put_num(B, p, vb_fmt("%s_h_fill", k).s, t->fill);
        vb_put_num(B, p, vb_fmt("%s_rho", k).s, t->density);
        vb_put_num(B, p, vb_fmt("%s_x", k).s, t->bottom);
        if (t->has_damping) {
            vb_put_num(B, p, vb_fmt("%s_zeta", k).s, t->damping);
        }
        vb_put_str(B, p, vb_fmt("%s_e2", k).s, vb_fmt("exp(2*xi1*%s_h_fill/%s_R)", k, k).s);
        vb_put_str(
            B, p, vb_fmt("%s_m1", k).s,
            vb_fmt("%s_rho*pi*%s_R^2*%s_h_fill*2*((%s_e2-1)/(%s_e2+1))/((%s_h_fill/%s_R)*xi1*"
                   "(xi1^2-1))",
                   k, k, k, k, k, k, k)
                .s);
    }
    {
        char sum[512] = "0";
        size_t len = 0;
        for (int i = 0; i < v->n_tanks; i++) {
            len += (size_t)snprintf(sum + len, sizeof sum - len, "%s%s_m1", i ? " + " : "",
                                    v->tanks[i].name);
        }
        vb_put_str(B, p, "m_slosh", sum);
    }
    /* aerodynamics */
    vb_put_num(B, p, "S_ref", v->S_ref);
    vb_put_vec(B, p, "cn", &v->cn);
    /* sensors */
    for (int i = 0; i < v->n_sensors; i++) {
        vb_put_num(B, p, vb_fmt("%s_x", v->sensors[i].name).s, v->sensors[i].station);
    }
    /* flight program and control law */
    if (v->has_program) {
        vb_put_vec(B, p, "prog_breakpoints", &v->prog_x);
        vb_put_vec(B, p, "prog_pitch", &v->prog_pitch);
        if (v->prog_yaw.n > 0) {
            vb_put_vec(B, p, "prog_yaw", &v->prog_yaw);
        }
    }
    if (v->has_control) {
        vb_put_num(B, p, "KP", v->KP);
        vb_put_num(B, p, "KD", v->KD);
        vb_put_num(B, p, "w_f", v->w_f);
    }
}

/* ---- the plant ------------------------------------------------------------------------------ */

void vb_beam_params(vb *B, cJSON *beam, const vehicle *v)
{
    char list[4096]; /* 2 VH_MAX_ITEMS names of VH_NAME, each with its suffix, fit */
    size_t len = (size_t)snprintf(list, sizeof list, "[");
    vb_put_str(B, beam, "stations", "stations");
    vb_put_str(B, beam, "masses", "masses");
    vb_put_str(B, beam, v->compliance.n > 0 ? "compliance" : "EI",
               v->compliance.n > 0 ? "compliance" : "EI");
    vb_put_num(B, beam, "modes", v->modes);
    vb_put_str(B, beam, "modal_damping", "zeta_bend");
    for (int i = 0; i < v->n_engines + v->n_tanks && len < sizeof list; i++) {
        int e = i < v->n_engines;
        len += (size_t)snprintf(list + len, sizeof list - len, "%s%s%s", i ? " " : "",
                                e ? v->engines[i].name : v->tanks[i - v->n_engines].name,
                                e ? "_x_gimbal" : "_x");
    }
    if (len < sizeof list) {
        snprintf(list + len, sizeof list - len, "]");
    }
    vb_put_str(B, beam, "load_stations", list);
}

void vb_sum_block(vb *B, cJSON *blocks, const char *name, int n)
{
    char signs[VH_MAX_ITEMS * 3 + 4];
    cJSON *p = vb_block(B, blocks, name, "Sum");
    memset(signs, '+', (size_t)n);
    signs[n] = 0;
    if (p != NULL) {
        vb_put_str(B, p, "signs", signs);
    }
}

static void plant(vb *B, cJSON *top, const vehicle *v)
{
    const char *in[] = {"delta_c"};
    const char *out[8 + VH_MAX_ITEMS];
    static const char *const traj[] = {"theta", "q",   "alpha", "V",   "altitude",
                                       "qbar",  "x_e", "z_e",   "a_x", "a_z"};
    static const char *const traj_from[] = {"body.theta", "body.q",  "body.alpha", "body.V",
                                            "altitude.y", "qbar.q",  "body.x_e",   "body.z_e",
                                            "body.a_x",   "body.a_z"};
    const int n_traj = (int)(sizeof traj / sizeof traj[0]);
    const char *names[2 * VH_MAX_ITEMS];
    char list[2048];
    cJSON *bl, *cn, *p;
    int n_out = 0, ne = v->n_engines, nt = v->n_tanks, ns = v->n_sensors;
    char thrust_x[VH_NAME + 16], thrust[VH_NAME + 16];
    const char *a_z = v->ascent ? "specific_z.y" : "body.a_z";

    for (int i = 0; i < n_traj; i++) {
        out[n_out++] = traj[i];
    }
    for (int i = 0; i < ns; i++) {
        out[n_out++] = v->sensors[i].name;
    }
    vb_subsystem(B, top, "vehicle", in, 1, out, n_out, &bl, &cn);
    if (bl == NULL || cn == NULL) {
        return;
    }

    /* rigid body: mass M0 without the slosh masses */
    if ((p = vb_block(B, bl, "body", "RigidBodyPitch")) != NULL) {
        vb_put_str(B, p, "mass", "M0");
        vb_put_str(B, p, "Iyy", "Iyy");
        vb_put_str(B, p, "u0", "V0");
        vb_put_str(B, p, "w0", "V0*tan(alpha0)");
        if (v->ascent) {
            vb_put_str(B, p, "theta0", "theta0");
        }
    }
    vb_sum_block(B, bl, "Fx", ne + nt + 1);
    if (!v->ascent) {
        /* the axial equation held at equilibrium (frozen flight condition): -T M0/(M0 + m_slosh) */
        if ((p = vb_block(B, bl, "axial_balance", "Gain")) != NULL) {
            vb_put_str(B, p, "K", "-M0/(M0 + m_slosh)");
        }
    } else {
        /* uniform gravity on the rigid mass in body axes (z_e down, theta nose-up from the
         * horizontal); the slosh masses feel it through the specific forces they are given */
        if ((p = vb_block(B, bl, "gravity_x", "Fcn")) != NULL) {
            vb_put_str(B, p, "expr", "-M0*g0*sin(u)");
        }
        if ((p = vb_block(B, bl, "gravity_z", "Fcn")) != NULL) {
            vb_put_str(B, p, "expr", "M0*g0*cos(u)");
        }
        /* accelerometers read the specific force: a_z less gravity's g0 cos(theta) */
        if ((p = vb_block(B, bl, "specific_z", "Fcn")) != NULL) {
            vb_put_str(B, p, "expr", "u(1) - g0*cos(u(2))");
        }
        if ((p = vb_block(B, bl, "az_theta", "Mux")) != NULL) {
            vb_put_num(B, p, "inputs", 2);
        }
    }
    vb_sum_block(B, bl, "Fz", ne + 1 + nt + v->ascent);
    vb_sum_block(B, bl, "My", ne + 1 + nt);

    /* elastic line: loads at the stations (aero), then at the gimbals and the tanks */
    if ((p = vb_block(B, bl, "beam", "FlexBeam")) != NULL) {
        int k = 0;
        vb_beam_params(B, p, v);
        k = 0;
        for (int i = 0; i < ns; i++) {
            names[k++] = v->sensors[i].name;
        }
        for (int i = 0; i < nt; i++) {
            names[k++] = v->tanks[i].name;
        }
        if (k > 0) {
            vb_name_list(list, sizeof list, names, k, "_x");
            vb_put_str(B, p, "sensor_stations", list);
        }
    }
    if ((p = vb_block(B, bl, "loads", "Mux")) != NULL) {
        size_t len = (size_t)snprintf(list, sizeof list, "[%d", v->stations.n);
        for (int i = 0; i < ne + nt; i++) {
            len += (size_t)snprintf(list + len, sizeof list - len, " 1");
        }
        snprintf(list + len, sizeof list - len, "]");
        vb_put_str(B, p, "inputs", list);
    }

    /* atmosphere and aerodynamics */
    if ((p = vb_block(B, bl, "altitude", "Fcn")) != NULL) {
        vb_put_str(B, p, "expr", "h0 - u");
    }
    vb_block(B, bl, "atm", "Atmosphere");
    vb_block(B, bl, "qbar", "DynamicPressure");
    if ((p = vb_block(B, bl, "aero", "DistributedAero")) != NULL) {
        vb_put_str(B, p, "stations", "stations");
        vb_put_str(B, p, "cn", "cn");
        vb_put_str(B, p, "S_ref", "S_ref");
        vb_put_str(B, p, "x_cg", "x_cg");
    }
    if ((p = vb_block(B, bl, "no_gust", "Constant")) != NULL) {
        vb_put_num(B, p, "value", 0);
    }

    /* propulsion: each engine with its thrust and its actuator, all on the one command */
    for (int i = 0; i < ne; i++) {
        const char *e = v->engines[i].name;
        if ((p = vb_block(B, bl, vb_fmt("%s_thrust", e).s, "Constant")) != NULL) {
            vb_put_str(B, p, "value", vb_fmt("%s_T", e).s);
        }
        if ((p = vb_block(B, bl, e, "GimbaledEngine")) != NULL) {
            vb_put_str(B, p, "x_gimbal", vb_fmt("%s_x_gimbal", e).s);
            vb_put_str(B, p, "x_cg", "x_cg");
            vb_put_str(B, p, "m_engine", vb_fmt("%s_m", e).s);
            vb_put_str(B, p, "l_h", vb_fmt("%s_l_h", e).s);
            vb_put_str(B, p, "J_engine", vb_fmt("%s_J", e).s);
        }
        if ((p = vb_block(B, bl, vb_fmt("%s_actuator", e).s, "Actuator")) != NULL) {
            vb_put_str(B, p, "wn", vb_fmt("%s_wn", e).s);
            vb_put_str(B, p, "zeta", vb_fmt("%s_zeta", e).s);
            vb_put_str(B, p, "lower", vb_fmt("-%s_delta_max", e).s);
            vb_put_str(B, p, "upper", vb_fmt("%s_delta_max", e).s);
            vb_put_str(B, p, "rate_limit", vb_fmt("%s_rate_max", e).s);
        }
    }
    /* one engine feeds the balance and the slosh directly; several through sums */
    if (ne == 1) {
        snprintf(thrust, sizeof thrust, "%s_thrust.y", v->engines[0].name);
        snprintf(thrust_x, sizeof thrust_x, "%s.Fx", v->engines[0].name);
    } else {
        snprintf(thrust, sizeof thrust, "thrust_total.y");
        snprintf(thrust_x, sizeof thrust_x, "thrust_x.y");
    }
    if (ne > 1) {
        if (!v->ascent) {
            vb_sum_block(B, bl, "thrust_total", ne);
        }
        if (nt > 0) {
            vb_sum_block(B, bl, "thrust_x", ne);
        }
    }

    /* slosh: axial acceleration from the thrust, lateral from an ideal accelerometer at the tank
     * bottom (rigid + elastic) */
    if (nt > 0 && (p = vb_block(B, bl, "a_axial", "Gain")) != NULL) {
        vb_put_str(B, p, "K", "1/(M0 + m_slosh)");
    }
    for (int i = 0; i < nt; i++) {
        const vh_tank *t = &v->tanks[i];
        const char *k = t->name;
        if ((p = vb_block(B, bl, vb_fmt("%s_fill", k).s, "Constant")) != NULL) {
            vb_put_str(B, p, "value", vb_fmt("%s_h_fill", k).s);
        }
        if ((p = vb_block(B, bl, vb_fmt("%s_acc", k).s, "Accelerometer")) != NULL) {
            vb_put_str(B, p, "x_sensor", vb_fmt("%s_x", k).s);
            vb_put_str(B, p, "x_cg", "x_cg");
            vb_put_num(B, p, "channel", ns + i + 1);
        }
        if ((p = vb_block(B, bl, k, "Slosh")) != NULL) {
            vb_put_str(B, p, "R", vb_fmt("%s_R", k).s);
            vb_put_str(B, p, "x_tank", vb_fmt("%s_x", k).s);
            vb_put_str(B, p, "x_cg", "x_cg");
            vb_put_str(B, p, "rho_liquid", vb_fmt("%s_rho", k).s);
            if (t->has_damping) {
                vb_put_str(B, p, "damping", vb_fmt("%s_zeta", k).s);
            }
        }
    }

    /* sensors at their stations of the elastic line */
    for (int i = 0; i < ns; i++) {
        const vh_sensor *s = &v->sensors[i];
        static const char *const types[] = {"RateGyro", "IntegratingGyro", "Accelerometer"};
        if ((p = vb_block(B, bl, s->name, types[s->kind])) == NULL) {
            continue;
        }
        if (s->kind == VH_ACCELEROMETER) {
            vb_put_str(B, p, "x_sensor", vb_fmt("%s_x", s->name).s);
            vb_put_str(B, p, "x_cg", "x_cg");
        }
        if (s->bandwidth > 0) {
            vb_put_num(B, p, "bandwidth", s->bandwidth);
            vb_put_num(B, p, "damping", s->damping);
        }
        vb_put_num(B, p, "channel", i + 1);
    }

    /* forces on the rigid body */
    {
        int f = 1, z = 1, m = 1;
        for (int i = 0; i < ne; i++) {
            const char *e = v->engines[i].name;
            vb_connect(B, cn, vb_fmt("%s.Fx", e).s, vb_fmt("Fx.u%d", f++).s);
            vb_connect(B, cn, vb_fmt("%s.Fz", e).s, vb_fmt("Fz.u%d", z++).s);
            vb_connect(B, cn, vb_fmt("%s.My", e).s, vb_fmt("My.u%d", m++).s);
        }
        vb_connect(B, cn, "aero.Fz", vb_fmt("Fz.u%d", z++).s);
        vb_connect(B, cn, "aero.My", vb_fmt("My.u%d", m++).s);
        for (int i = 0; i < nt; i++) {
            const char *k = v->tanks[i].name;
            vb_connect(B, cn, vb_fmt("%s.Fx", k).s, vb_fmt("Fx.u%d", f++).s);
            vb_connect(B, cn, vb_fmt("%s.Fz", k).s, vb_fmt("Fz.u%d", z++).s);
            vb_connect(B, cn, vb_fmt("%s.My", k).s, vb_fmt("My.u%d", m++).s);
        }
        if (v->ascent) {
            vb_connect(B, cn, "body.theta", "gravity_x.u");
            vb_connect(B, cn, "body.theta", "gravity_z.u");
            vb_connect(B, cn, "gravity_x.y", vb_fmt("Fx.u%d", f++).s);
            vb_connect(B, cn, "gravity_z.y", vb_fmt("Fz.u%d", z++).s);
            vb_connect(B, cn, "body.a_z", "az_theta.u1");
            vb_connect(B, cn, "body.theta", "az_theta.u2");
            vb_connect(B, cn, "az_theta.y", "specific_z.u");
        } else {
            vb_connect(B, cn, "axial_balance.y", vb_fmt("Fx.u%d", f++).s);
        }
        vb_connect(B, cn, "Fx.y", "body.Fx");
        vb_connect(B, cn, "Fz.y", "body.Fz");
        vb_connect(B, cn, "My.y", "body.My");
    }
    /* loads on the elastic line */
    vb_connect(B, cn, "aero.F", "loads.u1");
    for (int i = 0; i < ne; i++) {
        vb_connect(B, cn, vb_fmt("%s.load", v->engines[i].name).s, vb_fmt("loads.u%d", i + 2).s);
    }
    for (int i = 0; i < nt; i++) {
        vb_connect(B, cn, vb_fmt("%s.load", v->tanks[i].name).s, vb_fmt("loads.u%d", ne + i + 2).s);
    }
    vb_connect(B, cn, "loads.y", "beam.f");
    /* air data and aerodynamics */
    vb_connect(B, cn, "body.z_e", "altitude.u");
    vb_connect(B, cn, "altitude.y", "atm.h");
    vb_connect(B, cn, "atm.rho", "qbar.rho");
    vb_connect(B, cn, "body.V", "qbar.V");
    vb_connect(B, cn, "body.V", "aero.V");
    vb_connect(B, cn, "qbar.q", "aero.qbar");
    vb_connect(B, cn, "body.alpha", "aero.alpha");
    vb_connect(B, cn, "body.q", "aero.q");
    vb_connect(B, cn, "beam.w_dot", "aero.w_dot");
    vb_connect(B, cn, "beam.slope", "aero.slope");
    vb_connect(B, cn, "no_gust.y", "aero.We");
    /* propulsion */
    for (int i = 0; i < ne; i++) {
        const char *e = v->engines[i].name;
        vb_connect(B, cn, vb_fmt("%s_thrust.y", e).s, vb_fmt("%s.T", e).s);
        vb_connect(B, cn, "delta_c", vb_fmt("%s_actuator.u", e).s);
        vb_connect(B, cn, vb_fmt("%s_actuator.delta", e).s, vb_fmt("%s.delta", e).s);
        vb_connect(B, cn, vb_fmt("%s_actuator.delta_ddot", e).s, vb_fmt("%s.delta_ddot", e).s);
        if (ne > 1) {
            if (!v->ascent) {
                vb_connect(B, cn, vb_fmt("%s_thrust.y", e).s, vb_fmt("thrust_total.u%d", i + 1).s);
            }
            if (nt > 0) {
                vb_connect(B, cn, vb_fmt("%s.Fx", e).s, vb_fmt("thrust_x.u%d", i + 1).s);
            }
        }
    }
    if (!v->ascent) {
        vb_connect(B, cn, thrust, "axial_balance.u");
    }
    /* slosh */
    if (nt > 0) {
        vb_connect(B, cn, thrust_x, "a_axial.u");
    }
    for (int i = 0; i < nt; i++) {
        const char *k = v->tanks[i].name;
        vb_connect(B, cn, vb_fmt("%s_fill.y", k).s, vb_fmt("%s.h", k).s);
        vb_connect(B, cn, "a_axial.y", vb_fmt("%s.a", k).s);
        vb_connect(B, cn, a_z, vb_fmt("%s_acc.a_z", k).s);
        vb_connect(B, cn, "body.q_dot", vb_fmt("%s_acc.q_dot", k).s);
        vb_connect(B, cn, "body.q_dot", vb_fmt("%s.q_dot", k).s);
        vb_connect(B, cn, "beam.w_ddot_s", vb_fmt("%s_acc.w_ddot", k).s);
        vb_connect(B, cn, vb_fmt("%s_acc.y", k).s, vb_fmt("%s.a_lat", k).s);
    }
    /* sensors */
    for (int i = 0; i < ns; i++) {
        const vh_sensor *s = &v->sensors[i];
        if (s->kind == VH_RATE_GYRO) {
            vb_connect(B, cn, "body.q", vb_fmt("%s.q", s->name).s);
            vb_connect(B, cn, "beam.slope_rate_s", vb_fmt("%s.slope_rate", s->name).s);
        } else if (s->kind == VH_INTEGRATING_GYRO) {
            vb_connect(B, cn, "body.theta", vb_fmt("%s.theta", s->name).s);
            vb_connect(B, cn, "beam.slope_s", vb_fmt("%s.slope", s->name).s);
        } else {
            vb_connect(B, cn, a_z, vb_fmt("%s.a_z", s->name).s);
            vb_connect(B, cn, "body.q_dot", vb_fmt("%s.q_dot", s->name).s);
            vb_connect(B, cn, "beam.w_ddot_s", vb_fmt("%s.w_ddot", s->name).s);
        }
        vb_connect(B, cn, vb_fmt("%s.y", s->name).s, s->name);
    }
    /* the trajectory out */
    for (int i = 0; i < n_traj; i++) {
        vb_connect(B, cn, traj_from[i], traj[i]);
    }
}

/* ---- the program and the control law ------------------------------------------------------- */

void vb_program(vb *B, cJSON *top, cJSON *conns, const vehicle *v)
{
    cJSON *p = vb_block(B, top, "program", "FlightProgram");
    static const char *const from[] = {"clock.y", "vehicle.V", "vehicle.altitude"};
    if (p == NULL) {
        return;
    }
    if (v->has_program) {
        vb_put_str(B, p, "breakpoints", "prog_breakpoints");
        vb_put_str(B, p, "pitch", "prog_pitch");
        if (v->prog_yaw.n > 0) {
            vb_put_str(B, p, "yaw", "prog_yaw");
        }
        if (v->gravity_turn) {
            vb_put_str(B, p, "mode", "gravity_turn");
            vb_put_num(B, p, "t_turn", v->t_turn);
            if (v->has_gamma_turn) {
                vb_put_num(B, p, "gamma_turn", v->gamma_turn);
            }
        }
    } else {
        /* no program: hold the attitude the run starts from (theta = 0 in body terms; the
         * spatial model's attitude is the inertial one, so its ascent holds theta0) */
        vb_put_num(B, p, "breakpoints", 0);
        if (v->spatial && v->ascent) {
            vb_put_str(B, p, "pitch", "theta0");
        } else {
            vb_put_num(B, p, "pitch", 0);
        }
    }
    if (v->prog_variable == VH_BY_TIME) {
        vb_block(B, top, "clock", "Clock");
    }
    vb_connect(B, conns, from[v->prog_variable], "program.x");
    vb_connect(B, conns, "vehicle.V", "program.V");
}

static void autopilot(vb *B, cJSON *top, cJSON *conns, const vehicle *v)
{
    const char *in[] = {"theta_c", "q_m", "theta_m"};
    const char *out[] = {"delta_c"};
    int integrate = v->attitude_sensor < 0;
    cJSON *bl, *cn, *p;
    vb_subsystem(B, top, "autopilot", in, integrate ? 2 : 3, out, 1, &bl, &cn);
    if (bl == NULL || cn == NULL) {
        return;
    }
    /* delta_c = -(KP (theta_m - theta_c) + KD q_f), q_f = w_f/(s + w_f) q_m (bending filter) */
    if ((p = vb_block(B, bl, "bending_filter", "TransferFcn")) != NULL) {
        vb_put_str(B, p, "num", "w_f");
        vb_put_str(B, p, "den", "[1 w_f]");
    }
    if (integrate && (p = vb_block(B, bl, "attitude", "Integrator")) != NULL && v->ascent) {
        vb_put_str(B, p, "x0", "theta0"); /* the integrated rate starts from the launch attitude */
    }
    if ((p = vb_block(B, bl, "att_error", "Sum")) != NULL) {
        vb_put_str(B, p, "signs", "+-");
    }
    if ((p = vb_block(B, bl, "kp", "Gain")) != NULL) {
        vb_put_str(B, p, "K", "KP");
    }
    if ((p = vb_block(B, bl, "kd", "Gain")) != NULL) {
        vb_put_str(B, p, "K", "KD");
    }
    if ((p = vb_block(B, bl, "law", "Sum")) != NULL) {
        vb_put_str(B, p, "signs", "--");
    }
    vb_connect(B, cn, "q_m", "bending_filter.u");
    if (integrate) {
        vb_connect(B, cn, "q_m", "attitude.u");
        vb_connect(B, cn, "attitude.y", "att_error.u1");
    } else {
        vb_connect(B, cn, "theta_m", "att_error.u1");
    }
    vb_connect(B, cn, "theta_c", "att_error.u2");
    vb_connect(B, cn, "att_error.y", "kp.u");
    vb_connect(B, cn, "bending_filter.y", "kd.u");
    vb_connect(B, cn, "kp.y", "law.u1");
    vb_connect(B, cn, "kd.y", "law.u2");
    vb_connect(B, cn, "law.y", "delta_c");

    vb_connect(B, conns, "program.theta_c", "autopilot.theta_c");
    vb_connect(B, conns, vb_fmt("vehicle.%s", v->sensors[v->rate_sensor].name).s, "autopilot.q_m");
    if (!integrate) {
        vb_connect(B, conns, vb_fmt("vehicle.%s", v->sensors[v->attitude_sensor].name).s,
                   "autopilot.theta_m");
    }
    vb_connect(B, conns, "autopilot.delta_c", "vehicle.delta_c");
}

/* ---- the document ---------------------------------------------------------------------------- */

void vb_settings(vb *B, cJSON *top, const vehicle *v)
{
    cJSON *s = vb_ok(B, cJSON_AddObjectToObject(top, "simulation"));
    int have_stop = 0;
    if (s == NULL) {
        return;
    }
    for (int i = 0; i < v->n_settings; i++) {
        const char *name = v->settings[i][0], *val = v->settings[i][1];
        char *end;
        double x = strtod(val, &end);
        have_stop |= strcmp(name, "stop_time") == 0;
        if (end != val && *end == 0) {
            vb_put_num(B, s, name, x);
        } else {
            vb_put_str(B, s, name, val);
        }
    }
    if (!have_stop) {
        vb_put_num(B, s, "stop_time", 10);
    }
}

cJSON *vehicle_diagram(const vehicle *v)
{
    vb B = {0};
    cJSON *doc = cJSON_CreateObject(), *blocks, *conns, *logs, *p;
    if (v->spatial) {
        cJSON_Delete(doc);
        return vehicle_diagram_spatial(v);
    }
    if (doc == NULL) {
        return NULL;
    }
    vb_put_num(&B, doc, "schema", 1);
    vb_put_str(&B, doc, "name", v->name);
    p = vb_ok(&B, cJSON_AddObjectToObject(doc, "parameters"));
    if (p != NULL) {
        vb_parameters(&B, p, v);
    }
    vb_settings(&B, doc, v);
    blocks = vb_ok(&B, cJSON_AddObjectToObject(doc, "blocks"));
    conns = vb_ok(&B, cJSON_AddArrayToObject(doc, "connections"));
    logs = vb_ok(&B, cJSON_AddArrayToObject(doc, "log"));
    if (blocks == NULL || conns == NULL || logs == NULL) {
        cJSON_Delete(doc);
        return NULL;
    }
    plant(&B, blocks, v);
    if (v->has_control) {
        vb_program(&B, blocks, conns, v);
        autopilot(&B, blocks, conns, v);
    } else {
        /* no control law in the file: the gimbal command is an input the user wires */
        if ((p = vb_block(&B, blocks, "gimbal_command", "Constant")) != NULL) {
            vb_put_num(&B, p, "value", 0);
        }
        vb_connect(&B, conns, "gimbal_command.y", "vehicle.delta_c");
        if (v->has_program) {
            vb_program(&B, blocks, conns, v);
        }
    }
    {
        static const char *const traj[] = {"theta", "alpha", "q", "V", "altitude", "qbar", "a_x"};
        for (size_t i = 0; i < sizeof traj / sizeof traj[0]; i++) {
            vb_log_signal(&B, logs, vb_fmt("vehicle.%s", traj[i]).s, traj[i]);
        }
        for (int i = 0; i < v->n_engines; i++) {
            vb_log_signal(&B, logs, vb_fmt("vehicle.%s_actuator.delta", v->engines[i].name).s,
                          vb_fmt("%s_delta", v->engines[i].name).s);
        }
        for (int i = 0; i < v->n_sensors; i++) {
            vb_log_signal(&B, logs, vb_fmt("vehicle.%s", v->sensors[i].name).s, v->sensors[i].name);
        }
        vb_log_signal(&B, logs, "vehicle.beam.eta", "eta");
        for (int i = 0; i < v->n_tanks; i++) {
            vb_log_signal(&B, logs, vb_fmt("vehicle.%s.state", v->tanks[i].name).s,
                          vb_fmt("%s_state", v->tanks[i].name).s);
        }
        if (v->has_control || v->has_program) {
            vb_log_signal(&B, logs, "program.theta_c", "theta_c");
        }
    }
    if (B.nomem) {
        cJSON_Delete(doc);
        return NULL;
    }
    return doc;
}
