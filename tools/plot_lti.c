/*
 * limber lti ... --plot FILE: the table an lti command printed, drawn by plot_chart.c. The table
 * is the one the command writes (its CSV text), so the picture shows exactly the numbers the
 * command gives: bode as magnitude and phase panels over a log frequency axis, nichols as
 * magnitude against phase, step and impulse against time, poles as a map of the complex plane
 * with each instant's poles in a colour from blue (the first instant) to red (the last).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/cli.h"
#include "tools/plot_chart.h"

typedef struct lti_table {
    int ncol;
    char **names;
    double *v; /* rows of ncol values; an empty field is NAN */
    size_t nrow;
} lti_table;

static void table_free(lti_table *t)
{
    for (int i = 0; t->names && i < t->ncol; i++) {
        free(t->names[i]);
    }
    free(t->names);
    free(t->v);
}

static int count_fields(const char *line, size_t len)
{
    int n = 1;
    for (size_t i = 0; i < len; i++) {
        n += line[i] == ',';
    }
    return n;
}

/* The CSV text: a header, then rows of numbers ("nan", "inf" and empty fields allowed). */
static int read_table(const char *text, lti_table *t)
{
    const char *p = text, *nl = strchr(p, '\n');
    size_t lines = 0, cap;
    memset(t, 0, sizeof *t);
    if (!nl) {
        return -1;
    }
    t->ncol = count_fields(p, (size_t)(nl - p));
    t->names = calloc((size_t)t->ncol, sizeof *t->names);
    for (const char *q = text; *q; q++) {
        lines += *q == '\n';
    }
    cap = lines + 1;
    t->v = malloc(cap * (size_t)t->ncol * sizeof *t->v);
    if (!t->names || !t->v) {
        return -1;
    }
    for (int i = 0; i < t->ncol; i++) {
        const char *end = memchr(p, ',', (size_t)(nl - p));
        size_t len = end ? (size_t)(end - p) : (size_t)(nl - p);
        if (!(t->names[i] = malloc(len + 1))) {
            return -1;
        }
        memcpy(t->names[i], p, len);
        t->names[i][len] = 0;
        p += len + 1;
    }
    p = nl + 1;
    while (*p && (nl = strchr(p, '\n')) != NULL) {
        double *row = t->v + t->nrow * (size_t)t->ncol;
        for (int i = 0; i < t->ncol; i++) {
            char *end;
            row[i] = strtod(p, &end);
            if (end == p) {
                row[i] = NAN; /* an empty field: this instant has fewer roots */
            }
            p = end;
            while (p < nl && *p != ',') {
                p++;
            }
            p += p < nl;
        }
        t->nrow++;
        p = nl + 1;
    }
    return t->nrow > 0 ? 0 : -1;
}

/* From blue (f = 0) to red (f = 1) through purple. */
static unsigned time_colour(double f)
{
    unsigned r = (unsigned)lround(31 + f * (214 - 31)), g = (unsigned)lround(119 - f * (119 - 39));
    unsigned b = (unsigned)lround(180 - f * (180 - 40));
    return r << 16 | g << 8 | b;
}

static int draw(const char *command, const lti_table *t, const char *out, const char *title)
{
    int nc = t->ncol - 1, n_curves = 0, n_panels = 1, rc;
    cli_curve *cu = calloc((size_t)(nc > 0 ? nc : 1) + t->nrow, sizeof *cu);
    char (*labels)[64] = calloc((size_t)t->nrow + 1, sizeof *labels);
    cli_panel panels[2];
    cli_chart c;
    size_t stride = (size_t)t->ncol;
    memset(panels, 0, sizeof panels);
    memset(&c, 0, sizeof c);
    if (!cu || !labels) {
        free(cu);
        free(labels);
        fprintf(stderr, "limber lti: out of memory\n");
        return CLI_BAD_INPUT;
    }
    c.path = out;
    c.w = 800;
    c.title = title;
    if (strcmp(command, "bode") == 0) {
        /* columns w, then mag and phase of each pair */
        for (int k = 0; 2 * k + 2 < t->ncol; k++) {
            cu[k] = (cli_curve){t->names[1 + 2 * k], t->v, t->v + 1 + 2 * k, t->nrow, stride, 0,
                                0, 0, 0};
            cu[nc / 2 + k] = (cli_curve){t->names[2 + 2 * k], t->v, t->v + 2 + 2 * k, t->nrow,
                                         stride, 0, 0, 0, 0};
        }
        n_curves = nc;
        n_panels = 2;
        panels[0] = (cli_panel){"magnitude (dB)", 0, nc / 2, 0, 0};
        panels[1] = (cli_panel){"phase (deg)", nc / 2, nc / 2, 0, 0};
        c.logx = 1;
        c.xlabel = "frequency (rad/s)";
        c.h = 650;
    } else if (strcmp(command, "nichols") == 0) {
        for (int k = 0; 2 * k + 2 < t->ncol; k++) {
            cu[k] = (cli_curve){t->names[1 + 2 * k], t->v + 2 + 2 * k, t->v + 1 + 2 * k, t->nrow,
                                stride, 0, 0, 0, 0};
        }
        n_curves = nc / 2;
        panels[0] = (cli_panel){"magnitude (dB)", 0, n_curves, 0, 0};
        c.xlabel = "phase (deg)";
        c.h = 560;
    } else if (strcmp(command, "poles") == 0) {
        /* one row per instant: t, re1, im1, re2, im2, ... */
        for (size_t r = 0; r < t->nrow; r++) {
            const double *row = t->v + r * stride;
            snprintf(labels[r], sizeof labels[r], "t = %.6g s", row[0]);
            cu[r] = (cli_curve){labels[r], row + 1, row + 2, (size_t)nc / 2, 2, 0, 1, 1,
                                time_colour(t->nrow > 1 ? (double)r / (double)(t->nrow - 1) : 0)};
        }
        n_curves = (int)t->nrow;
        panels[0] = (cli_panel){"Im (rad/s)", 0, n_curves, 0, 0};
        c.xlabel = "Re (1/s)";
        c.h = 600;
    } else { /* step, impulse: t, then one column per pair */
        for (int k = 0; k < nc; k++) {
            cu[k] = (cli_curve){t->names[1 + k], t->v, t->v + 1 + k, t->nrow, stride, 0, 0, 0, 0};
        }
        n_curves = nc;
        panels[0] = (cli_panel){strcmp(command, "step") == 0 ? "step response"
                                                              : "impulse response",
                                0, n_curves, 0, 0};
        c.xlabel = "time (s)";
        c.h = 500;
    }
    c.curves = cu;
    c.panels = panels;
    c.n_panels = n_panels;
    rc = n_curves > 0 ? cli_chart_write("lti", &c) : CLI_BAD_INPUT;
    if (n_curves == 0) {
        fprintf(stderr, "limber lti: nothing to plot\n");
    }
    free(cu);
    free(labels);
    return rc;
}

int cli_plot_lti_ok(const char *out)
{
    if (!cli_chart_device(out)) {
        fprintf(stderr, "limber lti: cannot tell the format of '%s': name it .png, .svg or "
                        ".pdf\n", out);
        return 0;
    }
    return 1;
}

int cli_plot_lti(const char *command, const char *text, const char *out, const char *lin)
{
    lti_table t;
    char title[256];
    int rc;
    const char *slash = strrchr(lin, '/');
    if (read_table(text, &t) != 0) {
        table_free(&t);
        fprintf(stderr, "limber lti: nothing to plot\n");
        return CLI_BAD_INPUT;
    }
    snprintf(title, sizeof title, "%s: %s", command, slash ? slash + 1 : lin);
    rc = draw(command, &t, out, title);
    table_free(&t);
    return rc;
}
