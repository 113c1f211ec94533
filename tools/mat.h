/*
 * MAT files (MATLAB, Octave, scipy.io, h5py) written through libmatio: the results of
 * `limber run -o out.mat` and the linear models of `limber linearize -o lin.mat`. libmatio's
 * types stay inside tools/mat.c.
 *
 * A run's file holds `time` (N x 1), one variable per logged signal (N x width) named after the
 * signal but made a valid MATLAB identifier, and a struct `limber` with the original names, the
 * widths, the units, the settings the run used, the diagram, the limber version and whether the
 * run completed. Rows are held in memory until the run ends, because a MAT v5 variable is
 * written whole (its header carries its size); the values held are capped at CLI_MAT_MAX_BYTES,
 * past which the run stops with an error and the file keeps the rows up to the cap.
 */
#ifndef LIMBER_TOOLS_MAT_H
#define LIMBER_TOOLS_MAT_H

#include <stddef.h>

#include "limber/limber.h"
#include "limber/lti.h"

/* The largest block of row values a MAT sink holds (1 GiB): a v5 variable cannot exceed 2 GiB,
 * and a run this long is better written as CSV, which streams. */
#define CLI_MAT_MAX_BYTES ((size_t)1 << 30)

typedef enum cli_mat_version { CLI_MAT_V73 = 0, CLI_MAT_V5 } cli_mat_version;

/* The output format of -o FILE: "csv", "mat" (v7.3), "mat73" or "mat5"; with no --format, a
 * name ending in .mat means v7.3 and anything else CSV. Returns 0 for CSV, 1 for MAT (with
 * *v set), -1 for an unknown format name. */
int cli_mat_format(const char *format, const char *path, cli_mat_version *v);

/* A run's results sink. Holds the rows in memory; cli_mat_finish writes the file. */
typedef struct cli_mat {
    void *file; /* libmatio's mat_t, open from cli_mat_open to cli_mat_finish */
    char *path;
    cli_mat_version version;
    int n_signals;
    char **names; /* the signals' names as the run gave them */
    int *widths;
    int width;    /* values per row, time excluded */
    double *rows; /* n_rows rows of 1 + width values: t, then the signals */
    size_t n_rows, cap_rows;
    size_t max_bytes; /* the cap on rows held: CLI_MAT_MAX_BYTES (tests set a small one) */
    int begun;        /* the run got past its checks and started */
    int failed;       /* the sink stopped the run: too many rows, or out of memory */
    char why[256];    /* the reason, when failed */
} cli_mat;

/* Everything the file records about the run besides its rows. */
typedef struct cli_mat_meta {
    const char *diagram;        /* the diagram's path as given */
    const lb_sim_options *used; /* the settings the run used, or NULL when unknown */
    unsigned long long model_hash;
    int complete;       /* 1 when the run reached its stop time */
    const char *status; /* "ok", or the first error */
} cli_mat_meta;

/* Create the file now (so a path that cannot be written is refused before the run). 0, or -1
 * with a message in err. */
int cli_mat_open(cli_mat *w, const char *path, cli_mat_version v, char *err, size_t errsize);
/* Point sink at the writer. */
void cli_mat_sink(cli_mat *w, lb_sink *sink);
/* Write the rows held and the metadata, close the file and free the writer. 0, or -1 with a
 * message in err (the file is then incomplete). */
int cli_mat_finish(cli_mat *w, const cli_mat_meta *meta, char *err, size_t errsize);
/* Close and free without writing (the run never started; the caller removes the file). */
void cli_mat_discard(cli_mat *w);

/* Write a set of linear models: A, B, C, D (n x n x K ... for K > 1 instants), t, the operating
 * point x0, u0, y0, and the state, input and output names as cell arrays of strings. diagram
 * may be NULL. 0, or -1 with a message in err (a file left half-written is removed). */
int cli_mat_write_lti(const char *path, cli_mat_version v, const lb_lti_set *set,
                      const char *diagram, char *err, size_t errsize);

#endif
