/*
 * The vehicle data file, read by cJSON (docs/vehicle-file.md).
 *
 * cJSON keeps no positions, so the text is first scanned by the diagram reader's json_pos.c,
 * which checks the syntax (and duplicate keys) and records the line:col of every value by its
 * JSON pointer; this file walks the cJSON tree building the same pointers, so every error names
 * the place it is about: file:line:col, the pointer, the message.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/io/io.h"
#include "tools/cli.h"
#include "tools/vehicle.h"

#define VH_MAX_BYTES ((size_t)16 << 20)

typedef struct vr {
    const char *file;
    lb_jtable t;
    lb_jptr p;
    lb_diag *d;
    const char *per; /* what a vector's elements are one per: NULL for the stations */
} vr;

/* ---- errors ------------------------------------------------------------------------------ */

static lb_status vr_fail(vr *R, int at_value, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* An error at the current pointer: its key (at_value 0) or its value. */
static lb_status vr_fail(vr *R, int at_value, const char *fmt, ...)
{
    const lb_jpos *pos = lb__json_find(&R->t, R->p.s);
    va_list ap;
    lb_diag_clear(R->d);
    R->d->status = LB_ERR_MODEL;
    snprintf(R->d->file, sizeof R->d->file, "%s", R->file);
    if (pos != NULL) {
        R->d->line = at_value ? pos->vline : pos->line;
        R->d->col = at_value ? pos->vcol : pos->col;
    }
    snprintf(R->d->pointer, sizeof R->d->pointer, "%s", R->p.s ? R->p.s : "");
    va_start(ap, fmt);
    vsnprintf(R->d->message, sizeof R->d->message, fmt, ap);
    va_end(ap);
    return LB_ERR_MODEL;
}

static lb_status vr_nomem(vr *R)
{
    lb_diag_clear(R->d);
    R->d->status = LB_ERR_NOMEM;
    snprintf(R->d->message, sizeof R->d->message, "out of memory");
    return LB_ERR_NOMEM;
}

static lb_status vr_push(vr *R, const char *key)
{
    return lb__jptr_push_key(&R->p, key) ? LB_OK : vr_nomem(R);
}

static lb_status vr_push_index(vr *R, int i)
{
    return lb__jptr_push_index(&R->p, i) ? LB_OK : vr_nomem(R);
}

/* ---- objects and values ------------------------------------------------------------------ */

/* Every member of obj (at the current pointer, called what) is one of keys (NULL-ended). */
static lb_status vr_keys(vr *R, const cJSON *obj, const char *what, const char *const *keys)
{
    const cJSON *m;
    if (!cJSON_IsObject(obj)) {
        return vr_fail(R, 1, "%s must be an object", what);
    }
    cJSON_ArrayForEach(m, obj)
    {
        int n = 0, known = 0;
        while (keys[n] != NULL) {
            known |= strcmp(keys[n], m->string) == 0;
            n++;
        }
        if (!known) {
            size_t saved = R->p.len;
            const char *s = cli_suggest(m->string, keys, n);
            lb_status st = vr_push(R, m->string);
            if (st == LB_OK) {
                st = vr_fail(R, 0, "unknown key '%s' in %s%s%s%s", m->string, what,
                             s ? "; did you mean '" : "", s ? s : "", s ? "'?" : "");
            }
            lb__jptr_pop(&R->p, saved);
            return st;
        }
    }
    return LB_OK;
}

/* The member key of obj, or NULL; a required one that is missing is an error at obj. */
static lb_status vr_member(vr *R, const cJSON *obj, const char *key, const char *what, int required,
                           const cJSON **out)
{
    *out = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (*out == NULL && required) {
        return vr_fail(R, 1, "%s needs the key '%s'", what, key);
    }
    return LB_OK;
}

/* A finite number at obj.key (left as it is when absent and not required); *given says
 * whether it was there. lo, hi: the accepted range ([lo, hi]; lo_open: (lo, hi]). */
static lb_status vr_number(vr *R, const cJSON *obj, const char *key, const char *what, int required,
                           double lo, int lo_open, double hi, double *out, int *given)
{
    const cJSON *v;
    size_t saved = R->p.len;
    lb_status st = vr_member(R, obj, key, what, required, &v);
    if (given != NULL) {
        *given = v != NULL;
    }
    if (st != LB_OK || v == NULL) {
        return st;
    }
    if ((st = vr_push(R, key)) != LB_OK) {
        return st;
    }
    if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble)) {
        st = vr_fail(R, 1, "'%s' must be a number", key);
    } else if (v->valuedouble < lo || (lo_open && v->valuedouble == lo) || v->valuedouble > hi) {
        st = isinf(hi)
                 ? vr_fail(R, 1, "'%s' must be %s %g, got %g", key, lo_open ? ">" : ">=", lo,
                           v->valuedouble)
                 : vr_fail(R, 1, "'%s' must be in [%g, %g], got %g", key, lo, hi, v->valuedouble);
    } else {
        *out = v->valuedouble;
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

#define VR_ANY -INFINITY, 0, INFINITY
#define VR_POS 0.0, 1, INFINITY
#define VR_NONNEG 0.0, 0, INFINITY

/* A vector at obj.key: an array of n numbers (n 0: any length >= 1), or, with scalar_ok, one
 * number broadcast to n. Each element at least lo (strictly with lo_open). */
static lb_status vr_vector(vr *R, const cJSON *obj, const char *key, const char *what, int required,
                           int n, int scalar_ok, double lo, int lo_open, vh_vec *out)
{
    const cJSON *v, *x;
    size_t saved = R->p.len;
    lb_status st = vr_member(R, obj, key, what, required, &v);
    int k = 0;
    if (st != LB_OK || v == NULL) {
        return st;
    }
    if ((st = vr_push(R, key)) != LB_OK) {
        return st;
    }
    if (cJSON_IsNumber(v) && scalar_ok && n > 0) {
        if (v->valuedouble < lo || (lo_open && v->valuedouble == lo)) {
            st = vr_fail(R, 1, "'%s' must be %s %g, got %g", key, lo_open ? ">" : ">=", lo,
                         v->valuedouble);
            lb__jptr_pop(&R->p, saved);
            return st;
        }
        out->v = calloc((size_t)n, sizeof(double));
        if (out->v == NULL) {
            return vr_nomem(R);
        }
        out->n = n;
        for (int i = 0; i < n; i++) {
            out->v[i] = v->valuedouble;
        }
    } else if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) == 0) {
        st = vr_fail(R, 1, "'%s' must be %s%s", key,
                     n > 0 ? (R->per ? "an array of numbers, one per time"
                                     : "an array of numbers, one per station")
                           : "a non-empty array of numbers",
                     scalar_ok ? " (or one number)" : "");
    } else if (n > 0 && cJSON_GetArraySize(v) != n) {
        st = vr_fail(R, 1, "'%s' must have %d elements (one per %s), got %d", key, n,
                     R->per ? R->per : "station", cJSON_GetArraySize(v));
    } else {
        out->n = cJSON_GetArraySize(v);
        out->v = calloc((size_t)out->n, sizeof(double));
        if (out->v == NULL) {
            return vr_nomem(R);
        }
        cJSON_ArrayForEach(x, v)
        {
            size_t at = R->p.len;
            if ((st = vr_push_index(R, k)) != LB_OK) {
                return st;
            }
            if (!cJSON_IsNumber(x) || !isfinite(x->valuedouble)) {
                return vr_fail(R, 1, "element %d of '%s' must be a number", k + 1, key);
            }
            out->v[k] = x->valuedouble;
            lb__jptr_pop(&R->p, at);
            k++;
        }
    }
    if (st == LB_OK && out->v != NULL) {
        for (k = 0; k < out->n; k++) {
            if (out->v[k] < lo || (lo_open && out->v[k] == lo)) {
                st = vr_fail(R, 1, "element %d of '%s' must be %s %g, got %g", k + 1, key,
                             lo_open ? ">" : ">=", lo, out->v[k]);
                break;
            }
        }
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

/* A name for the diagram: an identifier (it becomes a block name and a parameter prefix). */
static lb_status vr_name(vr *R, const cJSON *obj, const char *key, const char *what, int required,
                         char *out, size_t size)
{
    const cJSON *v;
    size_t saved = R->p.len;
    lb_status st = vr_member(R, obj, key, what, required, &v);
    const char *s;
    if (st != LB_OK || v == NULL) {
        return st;
    }
    if ((st = vr_push(R, key)) != LB_OK) {
        return st;
    }
    s = cJSON_IsString(v) ? v->valuestring : NULL;
    if (s == NULL) {
        st = vr_fail(R, 1, "'%s' must be a string", key);
    } else if (strlen(s) == 0 || strlen(s) >= size ||
               strspn(s, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") !=
                   strlen(s) ||
               (s[0] >= '0' && s[0] <= '9')) {
        st = vr_fail(R, 1,
                     "'%s' must be a name of letters, digits and '_' not starting with a digit "
                     "(at most %d characters), got '%s'",
                     key, (int)size - 1, s);
    } else {
        snprintf(out, size, "%s", s);
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

/* One of choices (NULL-ended) at obj.key, its index in *out. */
static lb_status vr_choice(vr *R, const cJSON *obj, const char *key, const char *what, int required,
                           const char *const *choices, int *out)
{
    const cJSON *v;
    size_t saved = R->p.len;
    lb_status st = vr_member(R, obj, key, what, required, &v);
    if (st != LB_OK || v == NULL) {
        return st;
    }
    if ((st = vr_push(R, key)) != LB_OK) {
        return st;
    }
    {
        char list[160] = "";
        int found = -1;
        for (int i = 0; choices[i]; i++) {
            size_t used = strlen(list);
            snprintf(list + used, sizeof list - used, "%s'%s'", i ? ", " : "", choices[i]);
            if (cJSON_IsString(v) && strcmp(v->valuestring, choices[i]) == 0) {
                found = i;
            }
        }
        if (found >= 0) {
            *out = found;
        } else {
            st = vr_fail(R, 1, "'%s' must be one of %s", key, list);
        }
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

/* The object obj.key (NULL when absent and not required), the pointer pushed to it: the caller
 * pops back to saved. */
static lb_status vr_enter(vr *R, const cJSON *obj, const char *key, const char *what, int required,
                          const cJSON **out, size_t *saved)
{
    lb_status st = vr_member(R, obj, key, what, required, out);
    *saved = R->p.len;
    if (st != LB_OK || *out == NULL) {
        return st;
    }
    return vr_push(R, key);
}

/* ---- the sections ------------------------------------------------------------------------ */

/* An N x N matrix at obj.key (an array of N rows of N numbers), finite and symmetric as
 * FlexBeam requires (the same relative tolerance, 1e-9). */
static lb_status vr_matrix(vr *R, const cJSON *obj, const char *key, int n, vh_vec *out)
{
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(obj, key), *row, *x;
    size_t saved = R->p.len;
    lb_status st;
    int i = 0;
    if ((st = vr_push(R, key)) != LB_OK) {
        return st;
    }
    if (!cJSON_IsArray(m) || cJSON_GetArraySize(m) != n) {
        return vr_fail(R, 1, "'%s' must be an array of %d rows (one per station)", key, n);
    }
    out->v = calloc((size_t)n * (size_t)n, sizeof(double));
    if (out->v == NULL) {
        return vr_nomem(R);
    }
    out->n = n * n;
    cJSON_ArrayForEach(row, m)
    {
        size_t at = R->p.len;
        int j = 0;
        if ((st = vr_push_index(R, i)) != LB_OK) {
            return st;
        }
        if (!cJSON_IsArray(row) || cJSON_GetArraySize(row) != n) {
            return vr_fail(R, 1, "row %d of '%s' must be an array of %d numbers", i + 1, key, n);
        }
        cJSON_ArrayForEach(x, row)
        {
            if (!cJSON_IsNumber(x) || !isfinite(x->valuedouble)) {
                vr_push_index(R, j);
                return vr_fail(R, 1, "element (%d, %d) of '%s' must be a number", i + 1, j + 1,
                               key);
            }
            out->v[i * n + j++] = x->valuedouble;
        }
        lb__jptr_pop(&R->p, at);
        i++;
    }
    for (i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            double a = out->v[i * n + j], b = out->v[j * n + i];
            if (fabs(a - b) > 1e-9 * (fabs(a) + 1e-300)) {
                return vr_fail(R, 1, "'%s' must be symmetric: element (%d, %d) is %g, (%d, %d) %g",
                               key, i + 1, j + 1, a, j + 1, i + 1, b);
            }
        }
    }
    lb__jptr_pop(&R->p, saved);
    return LB_OK;
}

/* A table at obj.key: n rows (n 0: any number >= 2) of k numbers each, every element at least lo
 * (strictly with lo_open); row-major into out. */
static lb_status vr_table(vr *R, const cJSON *obj, const char *key, const char *what, int n, int k,
                          double lo, int lo_open, vh_vec *out)
{
    const cJSON *m, *row, *x;
    size_t saved = R->p.len;
    lb_status st = vr_member(R, obj, key, what, 1, &m);
    int i = 0;
    if (st != LB_OK) {
        return st;
    }
    if ((st = vr_push(R, key)) != LB_OK) {
        return st;
    }
    if (!cJSON_IsArray(m) || (n > 0 && cJSON_GetArraySize(m) != n) ||
        (n == 0 && cJSON_GetArraySize(m) < 2)) {
        if (n > 0) {
            return vr_fail(R, 1, "'%s' must be an array of %d rows of %d numbers", key, n, k);
        }
        return vr_fail(R, 1, "'%s' must be an array of at least 2 rows of %d numbers", key, k);
    }
    n = cJSON_GetArraySize(m);
    out->v = calloc((size_t)n * (size_t)k, sizeof(double));
    if (out->v == NULL) {
        return vr_nomem(R);
    }
    out->n = n * k;
    cJSON_ArrayForEach(row, m)
    {
        size_t at = R->p.len;
        int j = 0;
        if ((st = vr_push_index(R, i)) != LB_OK) {
            return st;
        }
        if (!cJSON_IsArray(row) || cJSON_GetArraySize(row) != k) {
            return vr_fail(R, 1, "row %d of '%s' must be an array of %d numbers", i + 1, key, k);
        }
        cJSON_ArrayForEach(x, row)
        {
            if (!cJSON_IsNumber(x) || !isfinite(x->valuedouble) || x->valuedouble < lo ||
                (lo_open && x->valuedouble == lo)) {
                vr_push_index(R, j);
                if (!cJSON_IsNumber(x) || !isfinite(x->valuedouble)) {
                    return vr_fail(R, 1, "element (%d, %d) of '%s' must be a number", i + 1, j + 1,
                                   key);
                }
                return vr_fail(R, 1, "element (%d, %d) of '%s' must be %s %g, got %g", i + 1, j + 1,
                               key, lo_open ? ">" : ">=", lo, x->valuedouble);
            }
            out->v[i * k + j++] = x->valuedouble;
        }
        lb__jptr_pop(&R->p, at);
        i++;
    }
    lb__jptr_pop(&R->p, saved);
    return LB_OK;
}

/* Breakpoints at obj.key: at least 2, strictly increasing. */
static lb_status vr_breakpoints(vr *R, const cJSON *obj, const char *key, const char *what,
                                vh_vec *out)
{
    lb_status st = vr_vector(R, obj, key, what, 1, 0, 0, -INFINITY, 0, out);
    size_t saved = R->p.len;
    if (st == LB_OK && out->n < 2) {
        vr_push(R, key);
        st = vr_fail(R, 1, "'%s' needs at least 2 values, got %d", key, out->n);
    }
    for (int k = 1; st == LB_OK && k < out->n; k++) {
        if (!(out->v[k] > out->v[k - 1])) {
            vr_push(R, key);
            st = vr_fail(R, 1, "'%s' must be strictly increasing (element %d = %g follows %g)", key,
                         k + 1, out->v[k], out->v[k - 1]);
        }
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

static lb_status read_structure(vr *R, const cJSON *root, vehicle *v)
{
    static const char *const keys[] = {"masses", "EI", "compliance", "modes", "damping", NULL};
    const char *what = "'structure'";
    const cJSON *s;
    size_t saved;
    int n = v->stations.n;
    double modes = 2;
    lb_status st = vr_enter(R, root, "structure", "the vehicle", 1, &s, &saved);
    if (st == LB_OK) {
        st = vr_keys(R, s, what, keys);
    }
    if (st == LB_OK) {
        st = vr_vector(R, s, "masses", what, 1, n, 1, 0.0, 1, &v->masses);
    }
    if (st == LB_OK) {
        int has_ei = cJSON_GetObjectItemCaseSensitive(s, "EI") != NULL;
        int has_c = cJSON_GetObjectItemCaseSensitive(s, "compliance") != NULL;
        if (has_ei == has_c) {
            st = vr_fail(R, 1, "%s needs either 'EI' or 'compliance' (%s)", what,
                         has_ei ? "not both" : "neither is given");
        } else if (has_ei) {
            st = vr_vector(R, s, "EI", what, 1, n, 1, 0.0, 1, &v->EI);
        } else {
            st = vr_matrix(R, s, "compliance", n, &v->compliance);
        }
    }
    if (st == LB_OK) {
        st = vr_number(R, s, "modes", what, 0, 1, 0, n - 2 > 1 ? n - 2 : 1, &modes, NULL);
    }
    if (st == LB_OK && modes != floor(modes)) {
        vr_push(R, "modes");
        st = vr_fail(R, 1, "'modes' must be a whole number, got %g", modes);
    }
    v->modes = (int)modes;
    v->bend_damping = 0.02;
    if (st == LB_OK) {
        st = vr_number(R, s, "damping", what, 0, 0.0, 0, 1.0, &v->bend_damping, NULL);
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

static lb_status read_mass(vr *R, const cJSON *root, vehicle *v)
{
    static const char *const keys[][8] = {
        {"variation", "mass", "x_cg", "Iyy", "Ixx", "Izz", "terms", NULL},
        {"variation", "times", "m", "x_cg", "I", "terms", NULL},
        {"variation", "dry_mass", "x_dry", "I_dry", "terms", NULL}};
    static const char *const variations[] = {"constant", "time", "propellant", NULL};
    static const char *const terms[] = {"none", "jet_damping", "full", NULL};
    const char *what = "'mass'";
    const cJSON *s;
    size_t saved;
    int var = 0;
    lb_status st = vr_enter(R, root, "mass", "the vehicle", 0, &s, &saved);
    if (st != LB_OK || s == NULL) {
        return st;
    }
    if (!cJSON_IsObject(s)) {
        st = vr_fail(R, 1, "%s must be an object", what);
    }
    if (st == LB_OK) {
        st = vr_choice(R, s, "variation", what, 0, variations, &var);
    }
    v->mass_model = (vh_mass_model)var;
    if (st == LB_OK) {
        st = vr_keys(R, s,
                     var == 0   ? "'mass' (constant)"
                     : var == 1 ? "'mass' (a table over time)"
                                : "'mass' (from the propellant)",
                     keys[var]);
    }
    if (st == LB_OK) {
        st = vr_choice(R, s, "terms", what, 0, terms, &v->terms);
    }
    if (st == LB_OK && var == VH_MASS_CONSTANT) {
        st = vr_number(R, s, "mass", what, 0, VR_POS, &v->mass, &v->has_mass);
        if (st == LB_OK) {
            st = vr_number(R, s, "x_cg", what, 0, VR_ANY, &v->x_cg, &v->has_x_cg);
        }
        if (st == LB_OK) {
            st = vr_number(R, s, "Iyy", what, 0, VR_POS, &v->Iyy, &v->has_Iyy);
        }
        if (st == LB_OK) {
            st = vr_number(R, s, "Ixx", what, 0, VR_POS, &v->Ixx, &v->has_Ixx);
        }
        if (st == LB_OK) {
            st = vr_number(R, s, "Izz", what, 0, VR_POS, &v->Izz, &v->has_Izz);
        }
    } else if (st == LB_OK && var == VH_MASS_TABLE) {
        int n;
        st = vr_breakpoints(R, s, "times", what, &v->mt_times);
        n = v->mt_times.n;
        R->per = "time";
        if (st == LB_OK) {
            st = vr_vector(R, s, "m", what, 1, n, 0, 0.0, 1, &v->mt_m);
        }
        if (st == LB_OK) {
            st = vr_vector(R, s, "x_cg", what, 1, n, 0, -INFINITY, 0, &v->mt_x_cg);
        }
        if (st == LB_OK) {
            st = vr_table(R, s, "I", what, n, 3, 0.0, 1, &v->mt_I);
        }
        R->per = NULL;
    } else if (st == LB_OK) {
        vh_vec I = {0};
        st = vr_number(R, s, "dry_mass", what, 1, VR_POS, &v->dry_mass, NULL);
        if (st == LB_OK) {
            st = vr_number(R, s, "x_dry", what, 1, VR_ANY, &v->x_dry, NULL);
        }
        if (st == LB_OK) {
            st = vr_vector(R, s, "I_dry", what, 1, 0, 0, 0.0, 1, &I);
        }
        if (st == LB_OK && I.n != 3) {
            vr_push(R, "I_dry");
            st = vr_fail(R, 1, "'I_dry' must be [Ixx, Iyy, Izz], got %d numbers", I.n);
        }
        for (int k = 0; st == LB_OK && k < 3; k++) {
            v->I_dry[k] = I.v[k];
        }
        free(I.v);
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

static lb_status read_aero(vr *R, const cJSON *root, vehicle *v)
{
    static const char *const keys[] = {"S_ref", "cn", "cn_yaw", "mach", NULL};
    const char *what = "'aerodynamics'";
    const cJSON *s;
    size_t saved;
    lb_status st = vr_enter(R, root, "aerodynamics", "the vehicle", 1, &s, &saved);
    if (st == LB_OK) {
        st = vr_keys(R, s, what, keys);
    }
    if (st == LB_OK) {
        st = vr_number(R, s, "S_ref", what, 1, VR_POS, &v->S_ref, NULL);
    }
    if (st == LB_OK && cJSON_GetObjectItemCaseSensitive(s, "mach") != NULL) {
        /* coefficients against Mach: one row of N per Mach number */
        const cJSON *yaw = cJSON_GetObjectItemCaseSensitive(s, "cn_yaw");
        st = vr_breakpoints(R, s, "mach", what, &v->mach);
        if (st == LB_OK) {
            st = vr_table(R, s, "cn", what, v->mach.n, v->stations.n, -INFINITY, 0, &v->cn_table);
        }
        if (st == LB_OK && yaw != NULL) {
            st = vr_table(R, s, "cn_yaw", what, v->mach.n, v->stations.n, -INFINITY, 0, &v->cn_yaw);
        }
        /* the pitch plane's cn (its parameter, for the parts that read it) is the first row */
        if (st == LB_OK) {
            v->cn.v = calloc((size_t)v->stations.n, sizeof(double));
            if (v->cn.v == NULL) {
                return vr_nomem(R);
            }
            v->cn.n = v->stations.n;
            memcpy(v->cn.v, v->cn_table.v, (size_t)v->stations.n * sizeof(double));
        }
    } else {
        if (st == LB_OK) {
            st = vr_vector(R, s, "cn", what, 1, v->stations.n, 0, -INFINITY, 0, &v->cn);
        }
        if (st == LB_OK) {
            st = vr_vector(R, s, "cn_yaw", what, 0, v->stations.n, 0, -INFINITY, 0, &v->cn_yaw);
        }
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

/* An array of objects at root.key, each read by one(R, item, index, v). */
static lb_status read_list(vr *R, const cJSON *root, const char *key, int required, int max,
                           lb_status (*one)(vr *, const cJSON *, int, vehicle *), vehicle *v)
{
    const cJSON *a, *it;
    size_t saved;
    int i = 0;
    lb_status st = vr_enter(R, root, key, "the vehicle", required, &a, &saved);
    if (st != LB_OK || a == NULL) {
        return st;
    }
    if (!cJSON_IsArray(a) || (required && cJSON_GetArraySize(a) == 0)) {
        st = vr_fail(R, 1, "'%s' must be %sarray of objects", key,
                     required ? "a non-empty " : "an ");
    } else if (cJSON_GetArraySize(a) > max) {
        st = vr_fail(R, 1, "'%s' has %d entries; at most %d are supported", key,
                     cJSON_GetArraySize(a), max);
    }
    cJSON_ArrayForEach(it, a)
    {
        size_t at = R->p.len;
        if (st != LB_OK || (st = vr_push_index(R, i)) != LB_OK) {
            break;
        }
        st = one(R, it, i++, v);
        lb__jptr_pop(&R->p, at);
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

/* The names of tanks, engines and sensors are block names in one diagram: all different. */
static lb_status unique_name(vr *R, const cJSON *item, const vehicle *v, const char *name)
{
    int count = 0;
    /* the plant's own blocks and ports (vehicle_build.c) */
    static const char *const reserved[] = {
        "body", "beam", "loads", "aero", "atm", "qbar", "altitude", "no_gust", "Fx", "Fz", "My",
        "axial_balance", "thrust_total", "thrust_x", "a_axial", "gravity_x", "gravity_z",
        "specific_z", "az_theta", "delta_c", "theta", "q", "alpha", "V", "x_e", "z_e", "a_x", "a_z",
        /* the spatial model's (vehicle_build3d.c) */
        "mass", "mixer", "mixer_split", "F_sum", "M_sum", "beam_pitch", "beam_yaw", "loads_pitch",
        "loads_yaw", "wind", "wind_b", "wind_bx", "wind_by", "wind_bz", "no_bend", "mach",
        "gravity_b", "gravity_y", "weight", "specific", "F_ref", "lever", "cg_offset",
        "moment_shift", "m_rigid", "fill", "flow", "aero_Fz", "aero_Fy", "aero_yz", "aero_F",
        "aero_M", "thrust_F", "euler", "omega", "quat", "V_body", "V_e", "pos", "beta", "x_cg",
        "accel", NULL};
    for (int i = 0; i < v->n_tanks; i++) {
        count += strcmp(v->tanks[i].name, name) == 0;
    }
    for (int i = 0; i < v->n_engines; i++) {
        count += strcmp(v->engines[i].name, name) == 0;
    }
    for (int i = 0; i < v->n_sensors; i++) {
        count += strcmp(v->sensors[i].name, name) == 0;
    }
    for (int i = 0; reserved[i]; i++) {
        count += strcmp(reserved[i], name) == 0 ? 2 : 0;
    }
    if (count > 1) {
        size_t saved = R->p.len;
        lb_status st = vr_push(R, "name");
        (void)item;
        if (st == LB_OK) {
            st = vr_fail(R, 1,
                         "the name '%s' is taken (tanks, engines and sensors need different "
                         "names, and not those of the plant's own blocks and ports)",
                         name);
        }
        lb__jptr_pop(&R->p, saved);
        return st;
    }
    return LB_OK;
}

static lb_status read_tank(vr *R, const cJSON *it, int i, vehicle *v)
{
    static const char *const keys[] = {"name",  "shape",      "radius",  "bottom_station",
                                       "fill",  "density",    "damping", "pendulum",
                                       "share", "fill_table", NULL};
    static const char *const shapes[] = {"cylinder", NULL};
    static const char *const pendula[] = {"linear", "spherical", NULL};
    const char *what = "a tank";
    vh_tank *t = &v->tanks[i];
    int shape = 0;
    lb_status st = vr_keys(R, it, what, keys);
    v->n_tanks = i + 1;
    if (st == LB_OK) {
        st = vr_name(R, it, "name", what, 1, t->name, sizeof t->name);
    }
    if (st == LB_OK) {
        st = unique_name(R, it, v, t->name);
    }
    if (st == LB_OK) {
        st = vr_choice(R, it, "shape", what, 0, shapes, &shape);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "radius", what, 1, VR_POS, &t->radius, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "bottom_station", what, 1, VR_ANY, &t->bottom, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "fill", what, 1, VR_POS, &t->fill, NULL);
    }
    t->density = 1000;
    if (st == LB_OK) {
        st = vr_number(R, it, "density", what, 0, VR_POS, &t->density, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "damping", what, 0, 0.0, 0, 1.0, &t->damping, &t->has_damping);
    }
    t->spherical = 1;
    if (st == LB_OK) {
        st = vr_choice(R, it, "pendulum", what, 0, pendula, &t->spherical);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "share", what, 0, 0.0, 0, 1.0, &t->share, &t->has_share);
    }
    if (st == LB_OK && cJSON_GetObjectItemCaseSensitive(it, "fill_table") != NULL) {
        if (v->mass_model != VH_MASS_TABLE) {
            vr_push(R, "fill_table");
            st = vr_fail(R, 0,
                         "'fill_table' is for a mass table over time (\"variation\": \"time\" "
                         "in 'mass')");
        } else {
            R->per = "time";
            st = vr_vector(R, it, "fill_table", what, 1, v->mt_times.n, 0, 0.0, 0, &t->fill_table);
            R->per = NULL;
        }
    }
    if (st == LB_OK && v->mass_model == VH_MASS_TABLE && t->fill_table.n == 0) {
        /* no table: the fill stays as given */
        t->fill_table.v = calloc((size_t)v->mt_times.n, sizeof(double));
        if (t->fill_table.v == NULL) {
            return vr_nomem(R);
        }
        t->fill_table.n = v->mt_times.n;
        for (int k = 0; k < t->fill_table.n; k++) {
            t->fill_table.v[k] = t->fill;
        }
    }
    if (st == LB_OK && t->has_share && v->mass_model != VH_MASS_PROPELLANT) {
        vr_push(R, "share");
        st = vr_fail(R, 0,
                     "'share' is for the mass from the propellant (\"variation\": "
                     "\"propellant\" in 'mass')");
    }
    return st;
}

static lb_status read_engine(vr *R, const cJSON *it, int i, vehicle *v)
{
    static const char *const keys[] = {"name",    "thrust",   "gimbal_station", "mass",     "l_h",
                                       "inertia", "actuator", "y_gimbal",       "z_gimbal", "isp",
                                       NULL};
    static const char *const akeys[] = {"wn", "zeta", "limit", "rate_limit", NULL};
    const char *what = "an engine", *awhat = "'actuator'";
    vh_engine *e = &v->engines[i];
    const cJSON *a;
    size_t saved;
    lb_status st = vr_keys(R, it, what, keys);
    v->n_engines = i + 1;
    if (st == LB_OK) {
        st = vr_name(R, it, "name", what, 1, e->name, sizeof e->name);
    }
    if (st == LB_OK) {
        st = unique_name(R, it, v, e->name);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "thrust", what, 1, VR_NONNEG, &e->thrust, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "gimbal_station", what, 1, VR_ANY, &e->gimbal, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "mass", what, 0, VR_NONNEG, &e->mass, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "l_h", what, 0, VR_NONNEG, &e->l_h, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "inertia", what, 0, VR_NONNEG, &e->inertia, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "y_gimbal", what, 0, VR_ANY, &e->y_gimbal, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "z_gimbal", what, 0, VR_ANY, &e->z_gimbal, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "isp", what, 0, VR_POS, &e->isp, &e->has_isp);
    }
    if (st != LB_OK || (st = vr_enter(R, it, "actuator", what, 1, &a, &saved)) != LB_OK) {
        return st;
    }
    e->zeta = 0.7;
    e->limit = 0.1;
    e->rate_limit = 1.0;
    st = vr_keys(R, a, awhat, akeys);
    if (st == LB_OK) {
        st = vr_number(R, a, "wn", awhat, 1, VR_POS, &e->wn, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, a, "zeta", awhat, 0, VR_POS, &e->zeta, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, a, "limit", awhat, 0, VR_POS, &e->limit, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, a, "rate_limit", awhat, 0, VR_POS, &e->rate_limit, NULL);
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

static lb_status read_sensor(vr *R, const cJSON *it, int i, vehicle *v)
{
    static const char *const keys[] = {"name", "type", "station", "bandwidth", "damping", NULL};
    static const char *const kinds[] = {"rate_gyro", "integrating_gyro", "accelerometer", NULL};
    const char *what = "a sensor";
    vh_sensor *s = &v->sensors[i];
    int kind = 0;
    lb_status st = vr_keys(R, it, what, keys);
    v->n_sensors = i + 1;
    if (st == LB_OK) {
        st = vr_name(R, it, "name", what, 1, s->name, sizeof s->name);
    }
    if (st == LB_OK) {
        st = unique_name(R, it, v, s->name);
    }
    if (st == LB_OK) {
        st = vr_choice(R, it, "type", what, 1, kinds, &kind);
    }
    s->kind = (vh_sensor_kind)kind;
    if (st == LB_OK) {
        st = vr_number(R, it, "station", what, 1, VR_ANY, &s->station, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "bandwidth", what, 0, VR_NONNEG, &s->bandwidth, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, it, "damping", what, 0, VR_NONNEG, &s->damping, NULL);
    }
    return st;
}

static lb_status read_flight(vr *R, const cJSON *root, vehicle *v)
{
    static const char *const keys[] = {"mode", "V", "altitude", "alpha", "theta", "gravity", NULL};
    static const char *const modes[] = {"frozen", "ascent", NULL};
    const char *what = "'flight'";
    const cJSON *s;
    size_t saved;
    int mode = 0, given = 0;
    lb_status st = vr_enter(R, root, "flight", "the vehicle", 1, &s, &saved);
    if (st == LB_OK) {
        st = vr_keys(R, s, what, keys);
    }
    if (st == LB_OK) {
        st = vr_choice(R, s, "mode", what, 0, modes, &mode);
    }
    v->ascent = mode == 1;
    if (st == LB_OK) {
        st = vr_number(R, s, "V", what, 1, VR_POS, &v->V, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, s, "altitude", what, 1, -5000, 0, 1e6, &v->altitude, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, s, "alpha", what, 0, -1.5, 0, 1.5, &v->alpha, NULL);
    }
    /* an ascent starts vertical unless told otherwise */
    v->theta = v->ascent ? 1.5707963267948966 : 0.0;
    v->gravity = 9.80665;
    if (st == LB_OK) {
        st = vr_number(R, s, "theta", what, 0, -3.2, 0, 3.2, &v->theta, &given);
    }
    if (st == LB_OK) {
        st = vr_number(R, s, "gravity", what, 0, VR_NONNEG, &v->gravity, NULL);
    }
    if (st == LB_OK && !v->ascent && (given || cJSON_GetObjectItemCaseSensitive(s, "gravity"))) {
        vr_push(R, given ? "theta" : "gravity");
        st = vr_fail(R, 0,
                     "'%s' is for mode 'ascent'; a frozen flight has no attitude or "
                     "gravity of its own",
                     given ? "theta" : "gravity");
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

static lb_status read_program(vr *R, const cJSON *root, vehicle *v)
{
    static const char *const keys[] = {"variable", "breakpoints",  "pitch",
                                       "yaw",      "gravity_turn", NULL};
    static const char *const tkeys[] = {"t_turn", "gamma", NULL};
    static const char *const vars[] = {"time", "airspeed", "altitude", NULL};
    const char *what = "'program'";
    const cJSON *s, *g;
    size_t saved, gsaved;
    int var = 0;
    lb_status st = vr_enter(R, root, "program", "the vehicle", 0, &s, &saved);
    if (st != LB_OK || s == NULL) {
        return st;
    }
    v->has_program = 1;
    st = vr_keys(R, s, what, keys);
    if (st == LB_OK) {
        st = vr_choice(R, s, "variable", what, 0, vars, &var);
    }
    v->prog_variable = (vh_variable)var;
    if (st == LB_OK) {
        st = vr_vector(R, s, "breakpoints", what, 1, 0, 0, -INFINITY, 0, &v->prog_x);
    }
    for (int k = 1; st == LB_OK && k < v->prog_x.n; k++) {
        if (!(v->prog_x.v[k] > v->prog_x.v[k - 1])) {
            vr_push(R, "breakpoints");
            st = vr_fail(R, 1,
                         "'breakpoints' must be strictly increasing (element %d = %g "
                         "follows %g)",
                         k + 1, v->prog_x.v[k], v->prog_x.v[k - 1]);
        }
    }
    if (st == LB_OK) {
        st = vr_vector(R, s, "pitch", what, 1, v->prog_x.n, 0, -INFINITY, 0, &v->prog_pitch);
    }
    if (st == LB_OK) {
        st = vr_vector(R, s, "yaw", what, 0, v->prog_x.n, 1, -INFINITY, 0, &v->prog_yaw);
    }
    if (st == LB_OK) {
        st = vr_enter(R, s, "gravity_turn", what, 0, &g, &gsaved);
        if (st == LB_OK && g != NULL) {
            v->gravity_turn = 1;
            st = vr_keys(R, g, "'gravity_turn'", tkeys);
            if (st == LB_OK) {
                st = vr_number(R, g, "t_turn", "'gravity_turn'", 1, VR_ANY, &v->t_turn, NULL);
            }
            if (st == LB_OK) {
                st = vr_number(R, g, "gamma", "'gravity_turn'", 0, -1.6, 0, 1.6, &v->gamma_turn,
                               &v->has_gamma_turn);
            }
            lb__jptr_pop(&R->p, gsaved);
        }
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

static int sensor_index(const vehicle *v, const char *name)
{
    for (int i = 0; i < v->n_sensors; i++) {
        if (strcmp(v->sensors[i].name, name) == 0) {
            return i;
        }
    }
    return -1;
}

/* A sensor named at obj.key, of the kind wanted; its index in *out. */
static lb_status read_sensor_ref(vr *R, const cJSON *obj, const char *key, const vehicle *v,
                                 vh_sensor_kind kind, int required, int *out)
{
    char name[VH_NAME];
    size_t saved = R->p.len;
    lb_status st = vr_name(R, obj, key, "'control'", required, name, sizeof name);
    if (st != LB_OK || cJSON_GetObjectItemCaseSensitive(obj, key) == NULL) {
        return st;
    }
    *out = sensor_index(v, name);
    vr_push(R, key);
    if (*out < 0) {
        st = vr_fail(R, 1, "'%s' names no sensor: '%s'", key, name);
    } else if (v->sensors[*out].kind != kind) {
        st = vr_fail(R, 1, "'%s' must name a %s, '%s' is not one", key,
                     kind == VH_RATE_GYRO ? "rate_gyro" : "integrating_gyro", name);
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

static lb_status read_control(vr *R, const cJSON *root, vehicle *v)
{
    static const char *const keys[] = {
        "KP",     "KD",     "rate_filter", "rate_sensor", "attitude_sensor",
        "KP_yaw", "KD_yaw", "KP_roll",     "KD_roll",     NULL};
    const char *what = "'control'";
    const cJSON *s;
    size_t saved;
    lb_status st = vr_enter(R, root, "control", "the vehicle", 0, &s, &saved);
    if (st != LB_OK || s == NULL) {
        return st;
    }
    v->has_control = 1;
    v->attitude_sensor = -1;
    st = vr_keys(R, s, what, keys);
    if (st == LB_OK) {
        st = vr_number(R, s, "KP", what, 1, VR_ANY, &v->KP, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, s, "KD", what, 1, VR_ANY, &v->KD, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, s, "rate_filter", what, 1, VR_POS, &v->w_f, NULL);
    }
    if (st == LB_OK) {
        st = read_sensor_ref(R, s, "rate_sensor", v, VH_RATE_GYRO, 1, &v->rate_sensor);
    }
    if (st == LB_OK) {
        st = read_sensor_ref(R, s, "attitude_sensor", v, VH_INTEGRATING_GYRO, 0,
                             &v->attitude_sensor);
    }
    /* the spatial model's yaw channel is the pitch one unless told; roll is off unless told */
    v->KP_yaw = v->KP;
    v->KD_yaw = v->KD;
    if (st == LB_OK) {
        st = vr_number(R, s, "KP_yaw", what, 0, VR_ANY, &v->KP_yaw, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, s, "KD_yaw", what, 0, VR_ANY, &v->KD_yaw, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, s, "KP_roll", what, 0, VR_ANY, &v->KP_roll, NULL);
    }
    if (st == LB_OK) {
        st = vr_number(R, s, "KD_roll", what, 0, VR_ANY, &v->KD_roll, NULL);
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

/* Settings are copied as text for the diagram's <simulation>, which checks them. */
static lb_status read_simulation(vr *R, const cJSON *root, vehicle *v)
{
    static const char *const keys[] = {"stop_time", "start_time", "solver",   "step", "output_step",
                                       "rtol",      "atol",       "max_step", NULL};
    const cJSON *s, *m;
    size_t saved;
    lb_status st = vr_enter(R, root, "simulation", "the vehicle", 0, &s, &saved);
    if (st != LB_OK || s == NULL) {
        return st;
    }
    st = vr_keys(R, s, "'simulation'", keys);
    cJSON_ArrayForEach(m, s)
    {
        size_t at = R->p.len;
        if (st != LB_OK || (st = vr_push(R, m->string)) != LB_OK) {
            break;
        }
        if (cJSON_IsNumber(m) && isfinite(m->valuedouble)) {
            snprintf(v->settings[v->n_settings][1], sizeof v->settings[0][1], "%.17g",
                     m->valuedouble);
        } else if (cJSON_IsString(m) && strlen(m->valuestring) < sizeof v->settings[0][1]) {
            snprintf(v->settings[v->n_settings][1], sizeof v->settings[0][1], "%s", m->valuestring);
        } else {
            st = vr_fail(R, 1, "'%s' must be a number or a short string", m->string);
        }
        snprintf(v->settings[v->n_settings][0], sizeof v->settings[0][0], "%s", m->string);
        v->n_settings++;
        lb__jptr_pop(&R->p, at);
    }
    lb__jptr_pop(&R->p, saved);
    return st;
}

/* Stations the items are at lie on the structure (FlexBeam interpolates, never extrapolates). */
static lb_status check_stations(vr *R, const vehicle *v)
{
    double lo = v->stations.v[0], hi = v->stations.v[v->stations.n - 1];
    const char *what = NULL;
    int idx = 0;
    double s = 0;
    for (int i = 0; i < v->n_tanks && !what; i++) {
        s = v->tanks[i].bottom;
        what = s < lo || s > hi ? "tanks" : NULL;
        idx = i;
    }
    for (int i = 0; i < v->n_engines && !what; i++) {
        s = v->engines[i].gimbal;
        what = s < lo || s > hi ? "engines" : NULL;
        idx = i;
    }
    for (int i = 0; i < v->n_sensors && !what; i++) {
        s = v->sensors[i].station;
        what = s < lo || s > hi ? "sensors" : NULL;
        idx = i;
    }
    if (what) {
        vr_push(R, what);
        vr_push_index(R, idx);
        vr_push(R, what[0] == 't'   ? "bottom_station"
                   : what[0] == 'e' ? "gimbal_station"
                                    : "station");
        return vr_fail(R, 1, "station %g lies off the structure (stations %g to %g)", s, lo, hi);
    }
    return LB_OK;
}

/* The keys only the spatial model reads are refused in the pitch plane (a number given and
 * silently left out would be a wrong vehicle); the spatial model's own needs. */
static lb_status check_model(vr *R, const cJSON *root, const vehicle *v)
{
    static const struct {
        const char *section;
        int list;
        const char *key;
    } spatial_only[] = {
        {"mass", 0, "Ixx"},           {"mass", 0, "Izz"},         {"mass", 0, "terms"},
        {"mass", 0, "variation"},     {"engines", 1, "y_gimbal"}, {"engines", 1, "z_gimbal"},
        {"engines", 1, "isp"},        {"tanks", 1, "pendulum"},   {"tanks", 1, "share"},
        {"tanks", 1, "fill_table"},   {"control", 0, "KP_yaw"},   {"control", 0, "KD_yaw"},
        {"control", 0, "KP_roll"},    {"control", 0, "KD_roll"},  {"aerodynamics", 0, "mach"},
        {"aerodynamics", 0, "cn_yaw"}};
    if (!v->spatial) {
        for (size_t k = 0; k < sizeof spatial_only / sizeof spatial_only[0]; k++) {
            const cJSON *sec = cJSON_GetObjectItemCaseSensitive(root, spatial_only[k].section);
            int n = spatial_only[k].list ? cJSON_GetArraySize(sec) : 1;
            for (int i = 0; i < n; i++) {
                const cJSON *obj = spatial_only[k].list ? cJSON_GetArrayItem(sec, i) : sec;
                if (cJSON_IsObject(obj) &&
                    cJSON_GetObjectItemCaseSensitive(obj, spatial_only[k].key) != NULL) {
                    vr_push(R, spatial_only[k].section);
                    if (spatial_only[k].list) {
                        vr_push_index(R, i);
                    }
                    vr_push(R, spatial_only[k].key);
                    return vr_fail(R, 0,
                                   "'%s' is for the spatial model (\"model\": \"spatial\"); the "
                                   "pitch plane has no use for it",
                                   spatial_only[k].key);
                }
            }
        }
        return LB_OK;
    }
    if (v->mass_model != VH_MASS_CONSTANT && !v->ascent) {
        vr_push(R, "mass");
        vr_push(R, "variation");
        return vr_fail(R, 1,
                       "a mass that varies needs flight mode 'ascent' (a frozen flight holds "
                       "its mass)");
    }
    if (v->mass_model == VH_MASS_PROPELLANT) {
        if (v->n_tanks == 0) {
            vr_push(R, "mass");
            vr_push(R, "variation");
            return vr_fail(R, 1, "the mass from the propellant needs tanks to draw it from");
        }
        for (int i = 0; i < v->n_engines; i++) {
            if (!v->engines[i].has_isp) {
                vr_push(R, "engines");
                vr_push_index(R, i);
                return vr_fail(R, 1,
                               "an engine needs the key 'isp' when the mass comes from the "
                               "propellant (its flow is thrust/(isp g0))");
            }
        }
    }
    if (v->mass_model == VH_MASS_CONSTANT && !v->has_Ixx) {
        const cJSON *m = cJSON_GetObjectItemCaseSensitive(root, "mass");
        if (m != NULL) {
            vr_push(R, "mass");
        }
        return vr_fail(R, 1,
                       "the spatial model needs the roll inertia 'Ixx' in 'mass' (the lumped "
                       "masses lie on the centerline and have none)");
    }
    return LB_OK;
}

static lb_status read_root(vr *R, const cJSON *root, vehicle *v)
{
    static const char *const keys[] = {
        "$schema",   "vehicle", "name",         "description", "sources", "stations",
        "structure", "mass",    "aerodynamics", "tanks",       "engines", "sensors",
        "flight",    "program", "control",      "simulation",  "model",   NULL};
    static const char *const models[] = {"pitch", "spatial", NULL};
    double version = 0;
    lb_status st = vr_keys(R, root, "the vehicle", keys);
    if (st == LB_OK) {
        st = vr_number(R, root, "vehicle", "the vehicle", 1, VR_ANY, &version, NULL);
    }
    if (st == LB_OK && version != 1) {
        vr_push(R, "vehicle");
        st = vr_fail(R, 1, "'vehicle' is the format version and must be 1, got %g", version);
        lb__jptr_pop(&R->p, 0);
    }
    snprintf(v->name, sizeof v->name, "vehicle");
    if (st == LB_OK) {
        st = vr_name(R, root, "name", "the vehicle", 0, v->name, sizeof v->name);
    }
    if (st == LB_OK) {
        st = vr_choice(R, root, "model", "the vehicle", 0, models, &v->spatial);
    }
    for (int k = 0; st == LB_OK && k < 2; k++) {
        const char *key = k ? "sources" : "description";
        const cJSON *d = cJSON_GetObjectItemCaseSensitive(root, key);
        if (d != NULL && !cJSON_IsString(d)) {
            vr_push(R, key);
            st = vr_fail(R, 1, "'%s' must be a string", key);
        }
    }
    if (st == LB_OK) {
        st = vr_vector(R, root, "stations", "the vehicle", 1, 0, 0, -INFINITY, 0, &v->stations);
    }
    if (st == LB_OK && v->stations.n < 3) {
        vr_push(R, "stations");
        st = vr_fail(R, 1, "'stations' needs at least 3 stations, got %d", v->stations.n);
    }
    for (int k = 1; st == LB_OK && k < v->stations.n; k++) {
        if (!(v->stations.v[k] > v->stations.v[k - 1])) {
            vr_push(R, "stations");
            st = vr_fail(R, 1,
                         "'stations' must be strictly increasing (element %d = %g "
                         "follows %g)",
                         k + 1, v->stations.v[k], v->stations.v[k - 1]);
        }
    }
    if (st == LB_OK) {
        st = read_structure(R, root, v);
    }
    v->terms = 2;
    if (st == LB_OK) {
        st = read_mass(R, root, v);
    }
    if (st == LB_OK) {
        st = read_aero(R, root, v);
    }
    if (st == LB_OK) {
        st = read_list(R, root, "tanks", 0, VH_MAX_ITEMS, read_tank, v);
    }
    if (st == LB_OK) {
        st = read_list(R, root, "engines", 1, VH_MAX_ITEMS, read_engine, v);
    }
    if (st == LB_OK) {
        st = read_list(R, root, "sensors", 0, VH_MAX_ITEMS, read_sensor, v);
    }
    if (st == LB_OK) {
        st = check_stations(R, v);
    }
    if (st == LB_OK) {
        st = read_flight(R, root, v);
    }
    if (st == LB_OK) {
        st = read_program(R, root, v);
    }
    if (st == LB_OK) {
        st = read_control(R, root, v);
    }
    if (st == LB_OK) {
        st = read_simulation(R, root, v);
    }
    if (st == LB_OK) {
        st = check_model(R, root, v);
    }
    return st;
}

/* ---- the file ---------------------------------------------------------------------------- */

static char *slurp(const char *path, size_t *len, lb_diag *d)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL;
    size_t cap = 0, n = 0;
    if (f == NULL) {
        lb_diag_clear(d);
        d->status = LB_ERR_IO;
        snprintf(d->message, sizeof d->message, "cannot open '%s': %s", path, strerror(errno));
        return NULL;
    }
    for (;;) {
        size_t got;
        if (n + 4096 + 1 > cap) {
            char *nb;
            cap = cap ? 2 * cap : 8192;
            nb = cap <= VH_MAX_BYTES + 8192 ? realloc(buf, cap) : NULL;
            if (nb == NULL) {
                free(buf);
                fclose(f);
                lb_diag_clear(d);
                d->status = LB_ERR_IO;
                snprintf(d->message, sizeof d->message,
                         "'%s' is larger than %zu bytes or memory ran out", path, VH_MAX_BYTES);
                return NULL;
            }
            buf = nb;
        }
        got = fread(buf + n, 1, 4096, f);
        n += got;
        if (got < 4096) {
            break;
        }
    }
    if (ferror(f)) {
        free(buf);
        fclose(f);
        lb_diag_clear(d);
        d->status = LB_ERR_IO;
        snprintf(d->message, sizeof d->message, "cannot read '%s'", path);
        return NULL;
    }
    fclose(f);
    buf[n] = 0;
    *len = n;
    return buf;
}

lb_status vehicle_read(const char *path, vehicle *v, lb_diag *diag)
{
    vr R;
    size_t len = 0;
    char *text;
    cJSON *root = NULL;
    lb_status st;

    memset(v, 0, sizeof *v);
    memset(&R, 0, sizeof R);
    R.file = path;
    R.d = diag;
    text = slurp(path, &len, diag);
    if (text == NULL) {
        return diag->status;
    }
    st = lb__json_scan(NULL, text, len, path, &R.t, diag);
    if (st == LB_OK) {
        root = cJSON_ParseWithLength(text, len);
        st = root != NULL ? LB_OK : vr_nomem(&R);
    }
    if (st == LB_OK) {
        st = lb__jptr_init(&R.p, NULL) ? LB_OK : vr_nomem(&R);
    }
    if (st == LB_OK) {
        st = read_root(&R, root, v);
    }
    cJSON_Delete(root);
    lb__jptr_free(&R.p);
    lb__json_table_free(&R.t);
    free(text);
    if (st != LB_OK) {
        vehicle_free(v);
    }
    return st;
}

void vehicle_free(vehicle *v)
{
    vh_vec *vecs[] = {&v->stations, &v->masses,     &v->EI,       &v->compliance, &v->cn,
                      &v->prog_x,   &v->prog_pitch, &v->prog_yaw, &v->mt_times,   &v->mt_m,
                      &v->mt_x_cg,  &v->mt_I,       &v->mach,     &v->cn_table,   &v->cn_yaw};
    for (size_t i = 0; i < sizeof vecs / sizeof vecs[0]; i++) {
        free(vecs[i]->v);
        vecs[i]->v = NULL;
        vecs[i]->n = 0;
    }
    for (int i = 0; i < VH_MAX_ITEMS; i++) {
        free(v->tanks[i].fill_table.v);
        v->tanks[i].fill_table.v = NULL;
        v->tanks[i].fill_table.n = 0;
    }
}
