/*
 * MAT files through libmatio (declared in tools/mat.h): the run sink and the linear models.
 *
 * libmatio writes both MAT v5 (the classic format every reader knows: scipy.io.loadmat, Octave,
 * MATLAB) and v7.3 (HDF5, what MATLAB writes for large data; h5py reads it), so this file never
 * lays out a MAT byte itself. Data handed to libmatio is column-major, as MATLAB stores it.
 */
#include <errno.h>
#include <hdf5.h>
#include <math.h>
#include <matio.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "tools/mat.h"

/* MATLAB's namelengthmax. */
#define NAME_MAX_LEN 63

static void say(char *err, size_t size, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static void say(char *err, size_t size, const char *fmt, ...)
{
    va_list ap;
    if (!err || size == 0) {
        return;
    }
    va_start(ap, fmt);
    vsnprintf(err, size, fmt, ap);
    va_end(ap);
}

int cli_mat_format(const char *format, const char *path, cli_mat_version *v)
{
    *v = CLI_MAT_V73;
    if (format) {
        if (strcmp(format, "csv") == 0) {
            return 0;
        }
        if (strcmp(format, "mat") == 0 || strcmp(format, "mat73") == 0) {
            return 1;
        }
        if (strcmp(format, "mat5") == 0) {
            *v = CLI_MAT_V5;
            return 1;
        }
        return -1;
    }
    if (path) {
        size_t n = strlen(path);
        if (n > 4 && strcmp(path + n - 4, ".mat") == 0) {
            return 1;
        }
    }
    return 0;
}

/* ---- variables ------------------------------------------------------------------------------ */

static matvar_t *new_double(const char *name, int rank, size_t *dims, const double *data)
{
    /* libmatio only reads the data (MAT_F_DONT_COPY_DATA keeps it from copying a large block);
     * the cast drops const for its interface. */
    return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, rank, dims, (void *)data,
                         MAT_F_DONT_COPY_DATA);
}

static matvar_t *new_scalar(const char *name, double v)
{
    size_t dims[2] = {1, 1};
    /* A scalar is copied: the value lives on this function's stack. */
    return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &v, 0);
}

static matvar_t *new_string(const char *name, const char *s)
{
    size_t dims[2] = {1, strlen(s ? s : "")};
    /* MAT_T_UTF8: libmatio stores the bytes as 8-bit characters (v5) or UTF-16 code units
     * (v7.3); the names limber writes are ASCII in practice, and UTF-8 passes through v5. */
    return Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UTF8, 2, dims, (void *)(s ? s : ""), 0);
}

static matvar_t *new_logical(const char *name, int v)
{
    size_t dims[2] = {1, 1};
    mat_uint8_t b = v ? 1 : 0;
    return Mat_VarCreate(name, MAT_C_UINT8, MAT_T_UINT8, 2, dims, &b, MAT_F_LOGICAL);
}

/* An n x 1 cell array of strings. */
static matvar_t *new_cellstr(const char *name, const char *const *s, int n)
{
    size_t dims[2] = {(size_t)n, 1};
    matvar_t *cell = Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, NULL, 0);
    for (int i = 0; cell && i < n; i++) {
        matvar_t *e = new_string(NULL, s[i]);
        if (!e) {
            Mat_VarFree(cell);
            return NULL;
        }
        Mat_VarSetCell(cell, i, e);
    }
    return cell;
}

/* A 1 x 1 struct with these fields, each filled from vals (NULL entries make it fail). The
 * struct takes the values, even on failure. */
static matvar_t *new_struct(const char *name, const char *const *fields, matvar_t **vals, int n)
{
    size_t dims[2] = {1, 1};
    /* libmatio copies the field names; its prototype lacks the const. */
    matvar_t *st =
        Mat_VarCreateStruct(name, 2, dims, (const char **)(uintptr_t)fields, (unsigned)n);
    int ok = st != NULL;
    for (int i = 0; i < n; i++) {
        if (!vals[i]) {
            ok = 0;
        } else if (st) {
            Mat_VarSetStructFieldByName(st, fields[i], 0, vals[i]);
        } else {
            Mat_VarFree(vals[i]);
        }
    }
    if (!ok) {
        Mat_VarFree(st);
        return NULL;
    }
    return st;
}

/* Write and free a variable; a NULL one (creation failed) is out of memory. */
static int put(mat_t *mat, matvar_t *v, char *err, size_t errsize)
{
    int rc;
    if (!v) {
        say(err, errsize, "out of memory");
        return -1;
    }
    rc = Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE);
    if (rc != 0) {
        say(err, errsize, "cannot write '%s': libmatio could not write variable '%s' (disk full?)",
            Mat_GetFilename(mat), v->name ? v->name : "?");
    }
    Mat_VarFree(v);
    return rc != 0 ? -1 : 0;
}

static mat_t *create(const char *path, cli_mat_version v, char *err, size_t errsize)
{
    char header[116];
    mat_t *mat;
    snprintf(header, sizeof header, "MATLAB %s MAT-file, written by limber %s through libmatio",
             v == CLI_MAT_V5 ? "5.0" : "7.3", LB_VERSION_STRING);
    /* Open the file ourselves first, for the reason in words when it cannot be written. */
    {
        FILE *f = fopen(path, "wb");
        if (!f || fclose(f) != 0) {
            say(err, errsize, "cannot write '%s': %s", path, strerror(errno));
            return NULL;
        }
    }
    /* HDF5 prints its error stack on stderr by default; limber says what failed itself. */
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    errno = 0;
    mat = Mat_CreateVer(path, header, v == CLI_MAT_V5 ? MAT_FT_MAT5 : MAT_FT_MAT73);
    if (!mat) {
        say(err, errsize, "cannot write '%s': %s", path,
            errno != 0 ? strerror(errno) : "libmatio could not create the file");
    }
    return mat;
}

/* ---- names ---------------------------------------------------------------------------------- */

static int is_keyword(const char *s)
{
    static const char *const kw[] = {"break",  "case",   "catch",     "classdef", "continue",
                                     "else",   "elseif", "end",       "for",      "function",
                                     "global", "if",     "otherwise", "parfor",   "persistent",
                                     "return", "spmd",   "switch",    "try",      "while"};
    for (size_t i = 0; i < sizeof kw / sizeof kw[0]; i++) {
        if (strcmp(s, kw[i]) == 0) {
            return 1;
        }
    }
    return 0;
}

static int ident_char(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

/* name made a MATLAB identifier into out (NAME_MAX_LEN + 1 bytes): other characters become '_',
 * a name not starting with a letter gets "x" in front, a keyword gets "_" after. */
static void identifier(const char *name, char *out)
{
    size_t k = 0;
    if (!((name[0] >= 'a' && name[0] <= 'z') || (name[0] >= 'A' && name[0] <= 'Z'))) {
        out[k++] = 'x';
    }
    for (const char *s = name; *s && k < NAME_MAX_LEN; s++) {
        out[k++] = ident_char(*s) ? *s : '_';
    }
    out[k] = 0;
    if (is_keyword(out) && k < NAME_MAX_LEN) {
        out[k++] = '_';
        out[k] = 0;
    }
}

/* Variable names for the signals: identifiers, unique among themselves and against the names
 * the file uses itself (time, limber); a clash gets _2, _3, ... Each entry NAME_MAX_LEN + 1. */
static void variable_names(char (*var)[NAME_MAX_LEN + 1], char *const *names, int n)
{
    for (int i = 0; i < n; i++) {
        char base[NAME_MAX_LEN + 1];
        identifier(names[i], base);
        snprintf(var[i], NAME_MAX_LEN + 1, "%s", base);
        for (int suffix = 2;; suffix++) {
            int taken = strcmp(var[i], "time") == 0 || strcmp(var[i], "limber") == 0;
            for (int j = 0; !taken && j < i; j++) {
                taken = strcmp(var[i], var[j]) == 0;
            }
            if (!taken) {
                break;
            }
            {
                char tail[16];
                int tl = snprintf(tail, sizeof tail, "_%d", suffix);
                int keep = (int)strlen(base);
                if (keep + tl > NAME_MAX_LEN) {
                    keep = NAME_MAX_LEN - tl;
                }
                snprintf(var[i], NAME_MAX_LEN + 1, "%.*s%s", keep, base, tail);
            }
        }
    }
}

/* ---- the run sink ---------------------------------------------------------------------------- */

static int mat_begin(void *user, int n, const char *const *names, const int *widths)
{
    cli_mat *w = user;
    w->begun = 1;
    w->names = calloc((size_t)(n > 0 ? n : 1), sizeof *w->names);
    w->widths = calloc((size_t)(n > 0 ? n : 1), sizeof *w->widths);
    if (!w->names || !w->widths) {
        goto nomem;
    }
    w->n_signals = n;
    for (int i = 0; i < n; i++) {
        w->names[i] = strdup(names[i]);
        if (!w->names[i]) {
            goto nomem;
        }
        w->widths[i] = widths[i];
        w->width += widths[i];
    }
    return 0;
nomem:
    w->failed = 1;
    snprintf(w->why, sizeof w->why, "out of memory");
    return -1;
}

static int mat_row(void *user, double t, const double *v, int n)
{
    cli_mat *w = user;
    size_t per = (size_t)w->width + 1;
    if (w->failed) {
        return -1;
    }
    if (w->n_rows == w->cap_rows) {
        size_t cap = w->cap_rows ? 2 * w->cap_rows : 1024;
        double *p;
        if (cap * per * sizeof(double) > w->max_bytes) {
            cap = w->max_bytes / (per * sizeof(double));
        }
        if (cap <= w->n_rows) {
            w->failed = 1;
            snprintf(w->why, sizeof w->why,
                     "a MAT file holds at most %zu MiB of rows in memory (%zu rows of %zu "
                     "values here); write CSV (-o FILE.csv), which streams, for a run this long",
                     w->max_bytes >> 20, w->n_rows, per);
            return -1;
        }
        p = realloc(w->rows, cap * per * sizeof *p);
        if (!p) {
            w->failed = 1;
            snprintf(w->why, sizeof w->why, "out of memory holding %zu rows for the MAT file",
                     w->n_rows);
            return -1;
        }
        w->rows = p;
        w->cap_rows = cap;
    }
    {
        double *r = w->rows + w->n_rows * per;
        r[0] = t;
        memcpy(r + 1, v, (size_t)n * sizeof *v);
    }
    w->n_rows++;
    return 0;
}

int cli_mat_open(cli_mat *w, const char *path, cli_mat_version v, char *err, size_t errsize)
{
    memset(w, 0, sizeof *w);
    w->version = v;
    w->max_bytes = CLI_MAT_MAX_BYTES;
    w->path = strdup(path);
    if (!w->path) {
        say(err, errsize, "out of memory");
        return -1;
    }
    w->file = create(path, v, err, errsize);
    if (!w->file) {
        free(w->path);
        w->path = NULL;
        return -1;
    }
    return 0;
}

void cli_mat_sink(cli_mat *w, lb_sink *sink)
{
    memset(sink, 0, sizeof *sink);
    sink->user = w;
    sink->begin = mat_begin;
    sink->row = mat_row;
}

static void release(cli_mat *w)
{
    for (int i = 0; w->names && i < w->n_signals; i++) {
        free(w->names[i]);
    }
    free(w->names);
    free(w->widths);
    free(w->rows);
    free(w->path);
    memset(w, 0, sizeof *w);
}

void cli_mat_discard(cli_mat *w)
{
    if (w->file) {
        Mat_Close(w->file);
    }
    release(w);
}

/* Column k (of 1 + width) of the rows held, as an N x 1 block; or, for a signal at column k
 * of width wd, its N x wd block, column-major. */
static void gather(const cli_mat *w, int k, int wd, double *out)
{
    size_t per = (size_t)w->width + 1, n = w->n_rows;
    for (int j = 0; j < wd; j++) {
        for (size_t i = 0; i < n; i++) {
            out[(size_t)j * n + i] = w->rows[i * per + (size_t)k + (size_t)j];
        }
    }
}

static matvar_t *settings_struct(const lb_sim_options *o)
{
    static const char *const fields[] = {"solver",         "start_time", "stop_time", "step",
                                         "rtol",           "atol",       "max_step",  "output_step",
                                         "zero_crossings", "seed"};
    lb_sim_options none;
    matvar_t *vals[10];
    if (!o) {
        lb_sim_options_init(&none);
        o = &none;
    }
    /* Settings a run does not use (a fixed step for a variable-step solver) are NaN. */
    vals[0] = new_string(NULL, o->solver ? o->solver : "");
    vals[1] = new_scalar(NULL, o->start_time);
    vals[2] = new_scalar(NULL, o->stop_time);
    vals[3] = new_scalar(NULL, o->step);
    vals[4] = new_scalar(NULL, o->rtol);
    vals[5] = new_scalar(NULL, o->atol);
    vals[6] = new_scalar(NULL, o->max_step);
    vals[7] = new_scalar(NULL, o->output_step);
    vals[8] = new_string(NULL, o->zero_crossings < 0 ? "" : o->zero_crossings ? "on" : "off");
    vals[9] = new_scalar(NULL, o->seed < 0 ? NAN : o->seed);
    return new_struct(NULL, fields, vals, 10);
}

static matvar_t *meta_struct(const cli_mat *w, char (*var)[NAME_MAX_LEN + 1],
                             const cli_mat_meta *meta)
{
    static const char *const fields[] = {"version", "diagram", "model_hash", "complete",
                                         "status",  "signals", "variables",  "widths",
                                         "units",   "settings"};
    int n = w->n_signals;
    const char **vars = calloc((size_t)(n > 0 ? n : 1), sizeof *vars);
    const char **units = calloc((size_t)(n > 0 ? n : 1), sizeof *units);
    double *widths = calloc((size_t)(n > 0 ? n : 1), sizeof *widths);
    matvar_t *vals[10], *st;
    char hash[32];
    size_t wdims[2] = {1, (size_t)n};
    if (!vars || !units || !widths) {
        free(vars);
        free(units);
        free(widths);
        return NULL;
    }
    for (int i = 0; i < n; i++) {
        vars[i] = var[i];
        /* The diagram format carries no units yet: every entry is "" (unknown). */
        units[i] = "";
        widths[i] = w->widths[i];
    }
    snprintf(hash, sizeof hash, "%016llx", meta->model_hash);
    vals[0] = new_string(NULL, LB_VERSION_STRING);
    vals[1] = new_string(NULL, meta->diagram ? meta->diagram : "");
    vals[2] = new_string(NULL, hash);
    vals[3] = new_logical(NULL, meta->complete);
    vals[4] = new_string(NULL, meta->status ? meta->status : "");
    vals[5] = new_cellstr(NULL, (const char *const *)w->names, n);
    vals[6] = new_cellstr(NULL, vars, n);
    /* widths is copied: MAT_F_DONT_COPY_DATA would leave the struct pointing at freed memory. */
    vals[7] = Mat_VarCreate(NULL, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, wdims, widths, 0);
    vals[8] = new_cellstr(NULL, units, n);
    vals[9] = settings_struct(meta->used);
    st = new_struct("limber", fields, vals, 10);
    free(vars);
    free(units);
    free(widths);
    return st;
}

int cli_mat_finish(cli_mat *w, const cli_mat_meta *meta, char *err, size_t errsize)
{
    size_t n = w->n_rows;
    char(*var)[NAME_MAX_LEN + 1] =
        calloc((size_t)(w->n_signals > 0 ? w->n_signals : 1), sizeof *var);
    int maxw = 1, rc = 0;
    double *col = NULL;
    for (int i = 0; i < w->n_signals; i++) {
        maxw = w->widths[i] > maxw ? w->widths[i] : maxw;
    }
    col = malloc((n > 0 ? n : 1) * (size_t)maxw * sizeof *col);
    if (!var || !col) {
        say(err, errsize, "out of memory writing '%s'", w->path);
        rc = -1;
    }
    if (rc == 0) {
        size_t dims[2] = {n, 1};
        gather(w, 0, 1, col);
        rc = put(w->file, new_double("time", 2, dims, col), err, errsize);
    }
    if (rc == 0) {
        variable_names(var, w->names, w->n_signals);
    }
    for (int i = 0, k = 1; rc == 0 && i < w->n_signals; k += w->widths[i], i++) {
        size_t dims[2] = {n, (size_t)w->widths[i]};
        gather(w, k, w->widths[i], col);
        rc = put(w->file, new_double(var[i], 2, dims, col), err, errsize);
    }
    if (rc == 0) {
        rc = put(w->file, meta_struct(w, var, meta), err, errsize);
    }
    if (Mat_Close(w->file) != 0 && rc == 0) {
        say(err, errsize, "cannot write '%s': libmatio could not close it", w->path);
        rc = -1;
    }
    w->file = NULL;
    free(col);
    free(var);
    release(w);
    return rc;
}

/* ---- linear models --------------------------------------------------------------------------- */

/* One matrix of every model (which: 0 A, 1 B, 2 C, 3 D) as rows x cols (x K when K > 1),
 * column-major. */
static matvar_t *stack_matrix(const lb_lti_set *set, int which, const char *name)
{
    const lb_lti *m0 = set->models[0];
    size_t rows = (size_t)(which < 2 ? m0->n : m0->p);
    size_t cols = (size_t)(which == 0 || which == 2 ? m0->n : m0->m);
    size_t K = (size_t)set->n, per = rows * cols;
    size_t dims[3] = {rows, cols, K};
    double *data = malloc((per * K > 0 ? per * K : 1) * sizeof *data);
    matvar_t *v;
    if (!data) {
        return NULL;
    }
    for (size_t k = 0; k < K; k++) {
        const lb_lti *m = set->models[k];
        const double *src = which == 0 ? m->A : which == 1 ? m->B : which == 2 ? m->C : m->D;
        for (size_t i = 0; i < rows; i++) {
            for (size_t j = 0; j < cols; j++) {
                data[k * per + j * rows + i] = src[i * cols + j];
            }
        }
    }
    v = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, K > 1 ? 3 : 2, dims, data, 0);
    free(data);
    return v;
}

/* The operating point (which: 0 x0, 1 u0, 2 y0) as length x K. */
static matvar_t *stack_point(const lb_lti_set *set, int which, const char *name)
{
    const lb_lti *m0 = set->models[0];
    size_t len = (size_t)(which == 0 ? m0->n : which == 1 ? m0->m : m0->p), K = (size_t)set->n;
    size_t dims[2] = {len, K};
    double *data = malloc((len * K > 0 ? len * K : 1) * sizeof *data);
    matvar_t *v;
    if (!data) {
        return NULL;
    }
    for (size_t k = 0; len > 0 && k < K; k++) {
        /* A model without states has no x0 array at all. */
        const lb_lti *m = set->models[k];
        const double *src = which == 0 ? m->x0 : which == 1 ? m->u0 : m->y0;
        memcpy(data + k * len, src, len * sizeof *data);
    }
    v = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data, 0);
    free(data);
    return v;
}

/* Every model of a set has the first one's sizes and names, or the arrays cannot be stacked. */
static int same_shape(const lb_lti_set *set, char *err, size_t errsize)
{
    const lb_lti *a = set->models[0];
    for (int k = 1; k < set->n; k++) {
        const lb_lti *b = set->models[k];
        int same = a->n == b->n && a->m == b->m && a->p == b->p;
        for (int i = 0; same && i < a->n; i++) {
            same = strcmp(a->states[i], b->states[i]) == 0;
        }
        if (!same) {
            say(err, errsize,
                "the models at t = %.17g and t = %.17g have different states: a MAT file "
                "stacks them in one array, so write lin.json instead",
                a->t, b->t);
            return -1;
        }
    }
    return 0;
}

int cli_mat_write_lti(const char *path, cli_mat_version v, const lb_lti_set *set,
                      const char *diagram, char *err, size_t errsize)
{
    static const char *const mnames[4] = {"A", "B", "C", "D"};
    static const char *const pnames[3] = {"x0", "u0", "y0"};
    static const char *const fields[] = {"version", "model", "model_hash", "diagram"};
    const lb_lti *m0;
    mat_t *mat;
    int rc = 0;
    if (set->n < 1) {
        say(err, errsize, "no model to write");
        return -1;
    }
    if (same_shape(set, err, errsize) != 0) {
        return -1;
    }
    m0 = set->models[0];
    mat = create(path, v, err, errsize);
    if (!mat) {
        return -1;
    }
    for (int q = 0; rc == 0 && q < 4; q++) {
        rc = put(mat, stack_matrix(set, q, mnames[q]), err, errsize);
    }
    for (int q = 0; rc == 0 && q < 3; q++) {
        rc = put(mat, stack_point(set, q, pnames[q]), err, errsize);
    }
    if (rc == 0) {
        size_t dims[2] = {(size_t)set->n, 1};
        double *t = malloc((size_t)set->n * sizeof *t);
        for (int k = 0; t && k < set->n; k++) {
            t[k] = set->models[k]->t;
        }
        rc = put(mat, t ? Mat_VarCreate("t", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, t, 0) : NULL, err,
                 errsize);
        free(t);
    }
    if (rc == 0) {
        rc = put(mat, new_cellstr("states", (const char *const *)m0->states, m0->n), err, errsize);
    }
    if (rc == 0) {
        rc = put(mat, new_cellstr("inputs", (const char *const *)m0->inputs, m0->m), err, errsize);
    }
    if (rc == 0) {
        rc =
            put(mat, new_cellstr("outputs", (const char *const *)m0->outputs, m0->p), err, errsize);
    }
    if (rc == 0) {
        matvar_t *vals[4];
        vals[0] = new_string(NULL, set->limber_version);
        vals[1] = new_string(NULL, set->model);
        vals[2] = new_string(NULL, set->model_hash);
        vals[3] = new_string(NULL, diagram ? diagram : "");
        rc = put(mat, new_struct("limber", fields, vals, 4), err, errsize);
    }
    if (Mat_Close(mat) != 0 && rc == 0) {
        say(err, errsize, "cannot write '%s': libmatio could not close it", path);
        rc = -1;
    }
    if (rc != 0) {
        struct stat sb;
        /* Never a device such as /dev/full. */
        if (stat(path, &sb) == 0 && S_ISREG(sb.st_mode)) {
            remove(path);
        }
    }
    return rc;
}
