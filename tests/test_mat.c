/*
 * The MAT sink (tools/mat.c) at its limit: a sink holds at most max_bytes of rows; the row that
 * would pass the cap stops the run with a message, and the file still gets every row held, with
 * limber.complete false. Read back with libmatio itself, for both versions. (What the files
 * hold in a normal run is checked against the CSV by tests/ref_mat.py, with h5py and scipy.)
 */
#include <matio.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "testlib.h"
#include "tools/mat.h"

static double value(int row, int k)
{
    return 0.1 * row + k; /* k = 0: the time */
}

static void capped(cli_mat_version v, const char *path)
{
    const char *names[] = {"x.y"};
    const int widths[] = {2};
    char err[256];
    cli_mat w;
    lb_sink sink;
    cli_mat_meta meta;
    int accepted = 0;
    mat_t *mat;

    CHECK(cli_mat_open(&w, path, v, err, sizeof err) == 0);
    w.max_bytes = 10 * 3 * sizeof(double); /* ten rows of the time and two values */
    cli_mat_sink(&w, &sink);
    CHECK(sink.begin(sink.user, 1, names, widths) == 0);
    for (int r = 0; r < 100; r++) {
        double vals[2] = {value(r, 1), value(r, 2)};
        if (sink.row(sink.user, value(r, 0), vals, 2) != 0) {
            break;
        }
        accepted++;
    }
    CHECK(accepted == 10);
    CHECK(w.failed == 1);
    CHECK(strstr(w.why, "a MAT file holds at most") != NULL);
    memset(&meta, 0, sizeof meta);
    meta.diagram = "capped.xml";
    meta.complete = 0;
    meta.status = w.why;
    CHECK(cli_mat_finish(&w, &meta, err, sizeof err) == 0);

    mat = Mat_Open(path, MAT_ACC_RDONLY);
    CHECK(mat != NULL);
    if (!mat) {
        return;
    }
    {
        matvar_t *t = Mat_VarRead(mat, "time");
        matvar_t *x = Mat_VarRead(mat, "x_y");
        matvar_t *lim = Mat_VarRead(mat, "limber");
        matvar_t *complete = lim ? Mat_VarGetStructFieldByName(lim, "complete", 0) : NULL;
        CHECK(t && t->rank == 2 && t->dims[0] == 10 && t->dims[1] == 1);
        CHECK(x && x->rank == 2 && x->dims[0] == 10 && x->dims[1] == 2);
        if (t && x && t->dims[0] == 10 && x->dims[0] == 10) {
            const double *td = t->data, *xd = x->data;
            for (int r = 0; r < 10; r++) {
                /* column-major: column k of row r at k * 10 + r */
                CHECK(td[r] == value(r, 0));
                CHECK(xd[r] == value(r, 1) && xd[10 + r] == value(r, 2));
            }
        }
        CHECK(complete && complete->isLogical && *(const mat_uint8_t *)complete->data == 0);
        Mat_VarFree(t);
        Mat_VarFree(x);
        Mat_VarFree(lim);
    }
    Mat_Close(mat);
}

int main(void)
{
    char dir[] = "/tmp/limber_test_mat.XXXXXX", path[64];
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    snprintf(path, sizeof path, "%s/v5.mat", dir);
    capped(CLI_MAT_V5, path);
    remove(path);
    snprintf(path, sizeof path, "%s/v73.mat", dir);
    capped(CLI_MAT_V73, path);
    remove(path);
    rmdir(dir);
    return lb_test_report("test_mat");
}
