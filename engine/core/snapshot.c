/*
 * Snapshots and trajectory files.
 *
 * Because the engine owns every byte of block state, a snapshot is a copy of the run's arenas:
 * continuous states, discrete states, modes, work memory, each block's auxiliary buffer (delay
 * histories), the signal arena (discrete blocks hold their outputs there between hits) and the
 * algebraic loops' last solutions (their warm starts, so a resumed run iterates the same way).
 *
 * The trajectory file (docs/trajectory.md) is a header followed by one record per snapshot,
 * each flushed when written, little-endian as the machine writes it (files are not portable
 * across byte orders; the header says which one).
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "engine/core/run.h"

#define LBT_MAGIC "LBTRAJ02"

struct lb_snapshot {
    lb_allocator alloc; /* a copy: a snapshot may outlive the context it was taken in */
    double t;
    double grid_origin; /* fixed-step solvers' grid origin (NAN otherwise) */
    uint64_t hash;
    size_t n_sig, n_x, n_z, n_mode, work, n_loopz;
    int n_blocks;
    double *sig, *x, *z, *loop_z;
    int *mode;
    unsigned char *workmem;
    size_t *aux_size;
    unsigned char **aux;
};

static size_t loop_width(const lb_system *sys)
{
    size_t w = 0;
    for (int k = 0; k < sys->n_loops; k++) {
        w += (size_t)sys->loops[k].width;
    }
    return w;
}

void lb_snapshot_destroy(lb_snapshot *s)
{
    lb_allocator a;
    if (!s) {
        return;
    }
    a = s->alloc;
    for (int b = 0; s->aux && b < s->n_blocks; b++) {
        lb__free_with(&a, s->aux[b]);
    }
    lb__free_with(&a, s->aux);
    lb__free_with(&a, s->aux_size);
    lb__free_with(&a, s->sig);
    lb__free_with(&a, s->x);
    lb__free_with(&a, s->z);
    lb__free_with(&a, s->loop_z);
    lb__free_with(&a, s->mode);
    lb__free_with(&a, s->workmem);
    lb__free_with(&a, s);
}

double lb_snapshot_time(const lb_snapshot *s)
{
    return s->t;
}

double lb__snapshot_grid_origin(const lb_snapshot *s)
{
    return s->grid_origin;
}

/* An empty snapshot with arrays of the given sizes (zeroed). */
static lb_snapshot *snap_alloc(const lb_allocator *a, uint64_t hash, size_t n_sig, size_t n_x,
                               size_t n_z, size_t n_mode, size_t work, size_t n_loopz, int n_blocks)
{
    lb_snapshot *s = lb__alloc_with(a, sizeof *s);
    if (!s) {
        return NULL;
    }
    s->alloc = *a;
    s->hash = hash;
    s->n_sig = n_sig;
    s->n_x = n_x;
    s->n_z = n_z;
    s->n_mode = n_mode;
    s->work = work;
    s->n_loopz = n_loopz;
    s->n_blocks = n_blocks;
    s->sig = lb__alloc_with(a, (n_sig + 1) * sizeof *s->sig);
    s->x = lb__alloc_with(a, (n_x + 1) * sizeof *s->x);
    s->z = lb__alloc_with(a, (n_z + 1) * sizeof *s->z);
    s->loop_z = lb__alloc_with(a, (n_loopz + 1) * sizeof *s->loop_z);
    s->mode = lb__alloc_with(a, (n_mode + 1) * sizeof *s->mode);
    s->workmem = lb__alloc_with(a, work + 1);
    s->aux_size = lb__alloc_with(a, ((size_t)n_blocks + 1) * sizeof *s->aux_size);
    s->aux = lb__alloc_with(a, ((size_t)n_blocks + 1) * sizeof *s->aux);
    if (!s->sig || !s->x || !s->z || !s->loop_z || !s->mode || !s->workmem || !s->aux_size ||
        !s->aux) {
        lb_snapshot_destroy(s);
        return NULL;
    }
    return s;
}

static int set_aux(lb_snapshot *s, int b, const void *data, size_t size)
{
    s->aux_size[b] = size;
    if (size == 0) {
        return 0;
    }
    s->aux[b] = lb__alloc_with(&s->alloc, size);
    if (!s->aux[b]) {
        return -1;
    }
    memcpy(s->aux[b], data, size);
    return 0;
}

lb_snapshot *lb_snapshot_copy(const lb_snapshot *s)
{
    lb_snapshot *c = snap_alloc(&s->alloc, s->hash, s->n_sig, s->n_x, s->n_z, s->n_mode, s->work,
                                s->n_loopz, s->n_blocks);
    if (!c) {
        return NULL;
    }
    c->t = s->t;
    c->grid_origin = s->grid_origin;
    memcpy(c->sig, s->sig, s->n_sig * sizeof *s->sig);
    memcpy(c->x, s->x, s->n_x * sizeof *s->x);
    memcpy(c->z, s->z, s->n_z * sizeof *s->z);
    memcpy(c->loop_z, s->loop_z, s->n_loopz * sizeof *s->loop_z);
    memcpy(c->mode, s->mode, s->n_mode * sizeof *s->mode);
    memcpy(c->workmem, s->workmem, s->work);
    for (int b = 0; b < s->n_blocks; b++) {
        if (set_aux(c, b, s->aux[b], s->aux_size[b]) != 0) {
            lb_snapshot_destroy(c);
            return NULL;
        }
    }
    return c;
}

lb_snapshot *lb__snapshot_take(const run *r, double t)
{
    const lb_system *sys = r->sys;
    lb_snapshot *s = snap_alloc(&sys->ctx->alloc, sys->hash, sys->n_signals, sys->n_x, sys->n_z,
                                sys->n_mode, sys->work_bytes, loop_width(sys), sys->n_insts);
    if (!s) {
        return NULL;
    }
    s->t = t;
    s->grid_origin = lb__run_grid_origin(r);
    memcpy(s->sig, r->sig, s->n_sig * sizeof *s->sig);
    memcpy(s->x, r->x, s->n_x * sizeof *s->x);
    memcpy(s->z, r->z, s->n_z * sizeof *s->z);
    memcpy(s->loop_z, r->loop_z, s->n_loopz * sizeof *s->loop_z);
    memcpy(s->mode, r->mode, s->n_mode * sizeof *s->mode);
    memcpy(s->workmem, r->work, s->work);
    for (int b = 0; b < sys->n_insts; b++) {
        if (set_aux(s, b, r->views[b].aux, r->views[b].aux_size) != 0) {
            lb_snapshot_destroy(s);
            return NULL;
        }
    }
    return s;
}

lb_status lb__snapshot_restore(run *r, const lb_snapshot *s, lb_diag *diag)
{
    const lb_system *sys = r->sys;
    if (s->hash != sys->hash || s->n_sig != sys->n_signals || s->n_x != sys->n_x ||
        s->n_z != sys->n_z || s->n_mode != sys->n_mode || s->work != sys->work_bytes ||
        s->n_loopz != loop_width(sys) || s->n_blocks != sys->n_insts) {
        lb__diag_at(diag, LB_ERR_USAGE, NULL, "",
                    "the snapshot was taken from another model (hash %016llx, this model "
                    "%016llx)",
                    (unsigned long long)s->hash, (unsigned long long)sys->hash);
        return LB_ERR_USAGE;
    }
    memcpy(r->sig, s->sig, s->n_sig * sizeof *s->sig);
    memcpy(r->x, s->x, s->n_x * sizeof *s->x);
    memcpy(r->z, s->z, s->n_z * sizeof *s->z);
    memcpy(r->loop_z, s->loop_z, s->n_loopz * sizeof *s->loop_z);
    memcpy(r->mode, s->mode, s->n_mode * sizeof *s->mode);
    memcpy(r->work, s->workmem, s->work);
    for (int b = 0; b < sys->n_insts; b++) {
        if (s->aux_size[b] == 0 && r->views[b].aux_size == 0) {
            continue;
        }
        if (!lb__run_aux_resize(r, b, s->aux_size[b])) {
            return LB_ERR_NOMEM;
        }
        memcpy(r->views[b].aux, s->aux[b], s->aux_size[b]);
    }
    return LB_OK;
}

/* ---- the file ---------------------------------------------------------------------------- */

struct lb_trajectory {
    lb_context *ctx;
    FILE *f;
    char *path;
    uint64_t hash;
};

static int put(FILE *f, const void *p, size_t n)
{
    return n == 0 || fwrite(p, 1, n, f) == n ? 0 : -1;
}

static int put_u64(FILE *f, uint64_t v)
{
    return put(f, &v, sizeof v);
}

/* The state layout, one line per block: path, type, and the offsets and sizes of its slices;
 * the continuous-state names follow ("path.x1" ...). Text, so a reader needs no schema. */
static char *layout_text(const lb_system *sys)
{
    lb_context *ctx = sys->ctx;
    size_t cap = 256, len = 0;
    char *s = lb__alloc(ctx, cap);
    for (int b = 0; s && b < sys->n_insts; b++) {
        const lb_inst *in = &sys->insts[b];
        size_t need = strlen(in->path) + strlen(in->type->name) + 160;
        if (len + need >= cap) {
            char *t;
            while (len + need >= cap) {
                cap *= 2;
            }
            t = lb__realloc(ctx, s, cap);
            if (!t) {
                lb__free(ctx, s);
                return NULL;
            }
            s = t;
        }
        len += (size_t)snprintf(s + len, cap - len,
                                "%s %s x %zu %d z %zu %d mode %zu %d work %zu %zu\n", in->path,
                                in->type->name, in->x_off, in->n_x, in->z_off, in->n_z,
                                in->mode_off, in->n_mode, in->work_off, in->work_size);
    }
    if (s && len == 0) {
        s[0] = 0;
    }
    return s;
}

lb_status lb_trajectory_create(const lb_system *sys, const char *path, lb_trajectory **out,
                               lb_diag *diag)
{
    lb_context *ctx = sys->ctx;
    lb_trajectory *tr = lb__alloc(ctx, sizeof *tr);
    char *layout = layout_text(sys);
    char version[16] = {0};
    uint32_t endian = 0x01020304;
    int bad;
    *out = NULL;
    if (!tr || !layout) {
        lb__free(ctx, tr);
        lb__free(ctx, layout);
        return LB_ERR_NOMEM;
    }
    tr->ctx = ctx;
    tr->f = fopen(path, "wb");
    if (!tr->f) {
        lb_loc loc = {path, 0, 0, NULL};
        lb__diag_at(diag, LB_ERR_IO, &loc, "", "cannot write the trajectory: %s", strerror(errno));
        lb__free(ctx, tr);
        lb__free(ctx, layout);
        return LB_ERR_IO;
    }
    tr->hash = sys->hash;
    snprintf(version, sizeof version, "%s", LB_VERSION_STRING);
    bad = put(tr->f, LBT_MAGIC, 8) || put(tr->f, &endian, 4) || put(tr->f, version, 16) ||
          put_u64(tr->f, sys->hash) || put_u64(tr->f, sys->n_signals) || put_u64(tr->f, sys->n_x) ||
          put_u64(tr->f, sys->n_z) || put_u64(tr->f, sys->n_mode) ||
          put_u64(tr->f, sys->work_bytes) || put_u64(tr->f, loop_width(sys)) ||
          put_u64(tr->f, (uint64_t)sys->n_insts) || put_u64(tr->f, strlen(layout)) ||
          put(tr->f, layout, strlen(layout)) || fflush(tr->f) != 0;
    lb__free(ctx, layout);
    if (bad) {
        lb_loc loc = {path, 0, 0, NULL};
        lb__diag_at(diag, LB_ERR_IO, &loc, "", "cannot write the trajectory header");
        fclose(tr->f);
        lb__free(ctx, tr);
        return LB_ERR_IO;
    }
    tr->path = lb__ctx_strdup(ctx, path);
    if (!tr->path) {
        fclose(tr->f);
        lb__free(ctx, tr);
        return LB_ERR_NOMEM;
    }
    *out = tr;
    return LB_OK;
}

lb_status lb_trajectory_append(lb_trajectory *tr, const lb_snapshot *s, lb_diag *diag)
{
    int bad = put(tr->f, "SNAP", 4) || put(tr->f, &s->t, sizeof s->t) ||
              put(tr->f, &s->grid_origin, sizeof s->grid_origin) ||
              put(tr->f, s->sig, s->n_sig * sizeof *s->sig) ||
              put(tr->f, s->x, s->n_x * sizeof *s->x) || put(tr->f, s->z, s->n_z * sizeof *s->z) ||
              put(tr->f, s->mode, s->n_mode * sizeof *s->mode) || put(tr->f, s->workmem, s->work) ||
              put(tr->f, s->loop_z, s->n_loopz * sizeof *s->loop_z);
    for (int b = 0; !bad && b < s->n_blocks; b++) {
        bad = put_u64(tr->f, s->aux_size[b]) || put(tr->f, s->aux[b], s->aux_size[b]);
    }
    if (bad || fflush(tr->f) != 0) {
        lb_loc loc = {tr->path, 0, 0, NULL};
        lb__diag_at(diag, LB_ERR_IO, &loc, "", "cannot write a snapshot: %s", strerror(errno));
        return LB_ERR_IO;
    }
    return LB_OK;
}

lb_status lb_trajectory_close(lb_trajectory *tr, lb_diag *diag)
{
    lb_status st = LB_OK;
    lb_context *ctx;
    if (!tr) {
        return LB_OK;
    }
    ctx = tr->ctx;
    if (fclose(tr->f) != 0) {
        lb_loc loc = {tr->path, 0, 0, NULL};
        lb__diag_at(diag, LB_ERR_IO, &loc, "", "cannot close the trajectory: %s", strerror(errno));
        st = LB_ERR_IO;
    }
    lb__free(ctx, tr->path);
    lb__free(ctx, tr);
    return st;
}

static int get(FILE *f, void *p, size_t n)
{
    return n == 0 || fread(p, 1, n, f) == n ? 0 : -1;
}

/* Bytes of f after the current position: a size field read from the file can be no larger, so
 * a forged one cannot make the reader allocate (and zero) more than the file holds. */
static uint64_t remaining(FILE *f)
{
    struct stat st;
    long pos = ftell(f);
    if (fstat(fileno(f), &st) != 0 || pos < 0 || (uint64_t)st.st_size < (uint64_t)pos) {
        return 0;
    }
    return (uint64_t)st.st_size - (uint64_t)pos;
}

static lb_status read_fail(lb_diag *diag, const char *path, const char *what)
{
    lb_loc loc = {path, 0, 0, NULL};
    lb__diag_at(diag, LB_ERR_IO, &loc, "", "bad trajectory file: %s", what);
    return LB_ERR_IO;
}

lb_status lb_trajectory_load(const lb_system *sys, const char *path, lb_snapshot ***snaps, int *n,
                             lb_diag *diag)
{
    lb_context *ctx = sys->ctx;
    FILE *f = fopen(path, "rb");
    char magic[8], version[16];
    uint32_t endian;
    uint64_t h[9];
    lb_snapshot **list = NULL;
    int count = 0, cap = 0;
    lb_status st = LB_OK;
    *snaps = NULL;
    *n = 0;
    if (!f) {
        lb_loc loc = {path, 0, 0, NULL};
        lb__diag_at(diag, LB_ERR_IO, &loc, "", "cannot open the trajectory: %s", strerror(errno));
        return LB_ERR_IO;
    }
    if (get(f, magic, 8) || memcmp(magic, LBT_MAGIC, 8) != 0 || get(f, &endian, 4) ||
        get(f, version, 16) || get(f, h, sizeof h)) {
        fclose(f);
        return read_fail(diag, path, "not a limber trajectory");
    }
    version[15] = 0;
    if (endian != 0x01020304) {
        fclose(f);
        return read_fail(diag, path, "written on a machine of another byte order");
    }
    if (h[0] != sys->hash || h[1] != sys->n_signals || h[2] != sys->n_x || h[3] != sys->n_z ||
        h[4] != sys->n_mode || h[5] != sys->work_bytes || h[6] != loop_width(sys) ||
        h[7] != (uint64_t)sys->n_insts) {
        lb_loc loc = {path, 0, 0, NULL};
        lb__diag_at(diag, LB_ERR_USAGE, &loc, "",
                    "the trajectory was written for another model (hash %016llx by limber %s; "
                    "this model has hash %016llx)",
                    (unsigned long long)h[0], version, (unsigned long long)sys->hash);
        fclose(f);
        return LB_ERR_USAGE;
    }
    if (fseek(f, (long)h[8], SEEK_CUR) != 0) {
        fclose(f);
        return read_fail(diag, path, "truncated header");
    }
    for (;;) {
        char tag[4];
        lb_snapshot *s;
        int bad;
        if (fread(tag, 1, 4, f) != 4) {
            break; /* the end (a record cut short by a crash is dropped below) */
        }
        if (memcmp(tag, "SNAP", 4) != 0) {
            st = read_fail(diag, path, "a record does not start with SNAP");
            break;
        }
        s = snap_alloc(&sys->ctx->alloc, sys->hash, sys->n_signals, sys->n_x, sys->n_z, sys->n_mode,
                       sys->work_bytes, loop_width(sys), sys->n_insts);
        if (!s) {
            st = LB_ERR_NOMEM;
            break;
        }
        bad = get(f, &s->t, sizeof s->t) || get(f, &s->grid_origin, sizeof s->grid_origin) ||
              get(f, s->sig, s->n_sig * sizeof *s->sig) || get(f, s->x, s->n_x * sizeof *s->x) ||
              get(f, s->z, s->n_z * sizeof *s->z) || get(f, s->mode, s->n_mode * sizeof *s->mode) ||
              get(f, s->workmem, s->work) || get(f, s->loop_z, s->n_loopz * sizeof *s->loop_z);
        for (int b = 0; !bad && b < s->n_blocks; b++) {
            uint64_t size;
            bad = get(f, &size, sizeof size) || size > ((uint64_t)1 << 40) || size > remaining(f);
            if (!bad && size > 0) {
                s->aux_size[b] = (size_t)size;
                s->aux[b] = lb__alloc_with(&s->alloc, (size_t)size);
                bad = !s->aux[b] || get(f, s->aux[b], (size_t)size);
            }
        }
        if (bad) {
            lb_snapshot_destroy(s); /* a record cut short: keep what came before */
            break;
        }
        if (count == cap) {
            lb_snapshot **a;
            cap = cap ? 2 * cap : 16;
            a = lb__realloc(ctx, list, (size_t)cap * sizeof *a);
            if (!a) {
                lb_snapshot_destroy(s);
                st = LB_ERR_NOMEM;
                break;
            }
            list = a;
        }
        list[count++] = s;
    }
    fclose(f);
    if (st != LB_OK) {
        for (int i = 0; i < count; i++) {
            lb_snapshot_destroy(list[i]);
        }
        lb__free(ctx, list);
        return st;
    }
    *snaps = list;
    *n = count;
    return LB_OK;
}
