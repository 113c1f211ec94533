/*
 * Snapshots and trajectories: a run resumed from a snapshot reproduces the run that stored it
 * (bit for bit with a fixed-step solver, within tolerance with a variable-step one), including
 * discrete states, held signals, multi-rate counters and delay histories; a trajectory file
 * round-trips; a trajectory of another model is refused.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "limber/limber.h"
#include "testlib.h"

typedef lb_test_table table;

typedef struct keep {
    lb_snapshot *snaps[64];
    int n;
} keep;

static int on_snap(void *user, const lb_snapshot *s)
{
    keep *k = user;
    if (k->n < 64) {
        k->snaps[k->n++] = lb_snapshot_copy(s);
    }
    return 0;
}

typedef struct model {
    lb_context *ctx;
    lb_model *m;
    lb_system *sys;
} model;

static int open_file(model *md, const char *file)
{
    char path[1024];
    lb_diag d;
    lb_diag_clear(&d);
    snprintf(path, sizeof path, "%s/%s", LIMBER_SOURCE_DIR, file);
    md->ctx = lb_context_create(NULL);
    md->m = NULL;
    md->sys = NULL;
    if (lb_model_load(md->ctx, path, LB_FORMAT_AUTO, &md->m, &d) != LB_OK ||
        lb_system_compile(md->ctx, md->m, &md->sys, &d) != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "%s\n", buf);
        return 0;
    }
    return 1;
}

static void close_model(model *md)
{
    lb_system_destroy(md->sys);
    lb_model_destroy(md->m);
    lb_context_destroy(md->ctx);
}

static lb_status run(model *md, const char *solver, const double *at, int n_at,
                     const lb_snapshot *resume, keep *k, table *tb)
{
    lb_sim_options o;
    lb_sink sink;
    lb_diag d;
    lb_status st;
    lb_test_table_sink(tb, &sink);
    lb_diag_clear(&d);
    lb_sim_options_init(&o);
    o.solver = solver;
    o.snapshot_times = at;
    o.n_snapshot_times = n_at;
    o.on_snapshot = k ? on_snap : NULL;
    o.snapshot_user = k;
    o.resume = resume;
    st = lb_system_simulate(md->sys, &o, &sink, NULL, &d);
    if (st != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "%s\n", buf);
    }
    return st;
}

/* Rows of b (a resumed run) against the rows of a at the same times; returns the largest
 * difference, or INFINITY when the rows do not line up. */
static double compare_tail(const table *a, const table *b)
{
    int off = 0;
    double worst = 0;
    while (off < a->rows && a->t[off] != b->t[0]) {
        off++;
    }
    if (off + b->rows != a->rows || a->width != b->width) {
        return INFINITY;
    }
    for (int r = 0; r < b->rows; r++) {
        worst = fmax(worst, fabs(a->t[off + r] - b->t[r]));
        for (int c = 0; c < a->width; c++) {
            worst = fmax(worst, fabs(a->v[(size_t)(off + r) * (size_t)a->width + (size_t)c] -
                                     b->v[(size_t)r * (size_t)b->width + (size_t)c]));
        }
    }
    return worst;
}

static void tbl_free(table *tb)
{
    lb_test_table_free(tb);
}

/* Resume from the snapshot at t_at and compare with the storing run. */
static void check_resume(const char *file, const char *solver, double t_at, double tol)
{
    model md;
    keep k = {{NULL}, 0};
    table full, tail;
    double diff;
    if (!open_file(&md, file)) {
        CHECK(0);
        return;
    }
    CHECK(run(&md, solver, &t_at, 1, NULL, &k, &full) == LB_OK);
    CHECK(k.n == 1);
    if (k.n == 1) {
        CHECK(lb_snapshot_time(k.snaps[0]) == t_at);
        CHECK(run(&md, solver, NULL, 0, k.snaps[0], NULL, &tail) == LB_OK);
        diff = compare_tail(&full, &tail);
        printf("%s with %s, resumed at t = %g: %d rows, max difference %.3g (allowed %.3g)\n", file,
               solver, t_at, tail.rows, diff, tol);
        CHECK(tail.rows > 10);
        CHECK(diff <= tol);
        tbl_free(&tail);
        lb_snapshot_destroy(k.snaps[0]);
    }
    tbl_free(&full);
    close_model(&md);
}

static void test_trajectory_file(void)
{
    model md, other;
    keep k = {{NULL}, 0};
    table full, tail;
    const double at[] = {1.0, 2.5, 4.0};
    lb_trajectory *tr = NULL;
    lb_snapshot **snaps = NULL;
    lb_diag d;
    int n = 0;
    const char *path = "test_snapshot.lbt";
    lb_diag_clear(&d);
    CHECK(open_file(&md, "diagrams/multirate.xml"));
    CHECK(run(&md, NULL, at, 3, NULL, &k, &full) == LB_OK);
    CHECK(k.n == 3);
    CHECK(lb_trajectory_create(md.sys, path, &tr, &d) == LB_OK);
    for (int i = 0; i < k.n; i++) {
        CHECK(lb_trajectory_append(tr, k.snaps[i], &d) == LB_OK);
    }
    CHECK(lb_trajectory_close(tr, &d) == LB_OK);
    CHECK(lb_trajectory_load(md.sys, path, &snaps, &n, &d) == LB_OK);
    CHECK(n == 3);
    if (n == 3) {
        CHECK(lb_snapshot_time(snaps[1]) == 2.5);
        CHECK(run(&md, NULL, NULL, 0, snaps[1], NULL, &tail) == LB_OK);
        CHECK(compare_tail(&full, &tail) == 0.0);
        tbl_free(&tail);
    }
    for (int i = 0; i < n; i++) {
        lb_snapshot_destroy(snaps[i]);
    }
    lb_free(md.ctx, snaps);
    /* Another model refuses the file, and a snapshot of it. */
    CHECK(open_file(&other, "diagrams/pi_loop.xml"));
    lb_diag_clear(&d);
    CHECK(lb_trajectory_load(other.sys, path, &snaps, &n, &d) == LB_ERR_USAGE);
    printf("refused: %s\n", d.message);
    CHECK(strstr(d.message, "written for another model") != NULL);
    CHECK(run(&other, NULL, NULL, 0, k.snaps[0], NULL, &tail) == LB_ERR_USAGE);
    tbl_free(&tail);
    for (int i = 0; i < k.n; i++) {
        lb_snapshot_destroy(k.snaps[i]);
    }
    tbl_free(&full);
    close_model(&other);
    close_model(&md);
    remove(path);
}

/* Snapshots on the step grid do not change a fixed-step run, and a resume from the middle of
 * many snapshots continues the same grid. */
static void test_grid_kept(void)
{
    model md;
    keep k = {{NULL}, 0};
    table plain, with, tail;
    double every[20];
    for (int i = 0; i < 20; i++) {
        every[i] = 1.0 + i;
    }
    CHECK(open_file(&md, "diagrams/pitch_loop.xml"));
    CHECK(run(&md, "rk4", NULL, 0, NULL, NULL, &plain) == LB_OK);
    CHECK(run(&md, "rk4", every, 19, NULL, &k, &with) == LB_OK);
    CHECK(k.n == 19);
    CHECK(compare_tail(&plain, &with) == 0.0);
    if (k.n > 9) {
        CHECK(run(&md, "rk4", NULL, 0, k.snaps[9], NULL, &tail) == LB_OK);
        CHECK(compare_tail(&plain, &tail) == 0.0);
        printf("pitch_loop: 19 snapshots leave the run bit for bit; resumed at t = %g: %d rows "
               "identical\n",
               lb_snapshot_time(k.snaps[9]), tail.rows);
        tbl_free(&tail);
    }
    for (int i = 0; i < k.n; i++) {
        lb_snapshot_destroy(k.snaps[i]);
    }
    tbl_free(&plain);
    tbl_free(&with);
    close_model(&md);
}

int main(void)
{
    test_grid_kept();
    check_resume("diagrams/pitch_loop.xml", "rk4", 5.0, 0.0);
    check_resume("diagrams/multirate.xml", "rk4", 2.345, 0.0);
    check_resume("diagrams/discrete_controller.xml", "rk4", 1.005, 0.0);
    check_resume("diagrams/deadzone_saturation.xml", "rk4", 3.0, 0.0);
    check_resume("diagrams/vehicle_pitch.xml", "rk4", 2.0, 0.0);
    check_resume("diagrams/implicit_loop.xml", "rk4", 3.0, 0.0);
    check_resume("diagrams/pitch_loop.xml", "dopri5", 5.0, 1e-6);
    check_resume("diagrams/filters.xml", "bdf", 1.0, 1e-5);
    test_trajectory_file();
    return lb_test_report("test_snapshot");
}
