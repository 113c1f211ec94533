/*
 * limber plot CSV [-o out.png|.svg|.pdf] [options]: draw the signals of a `limber run` CSV
 * against time, drawn by PLplot (plot_chart.c): panels stacked on one time axis, one per unit
 * by default, each with its axis label and unit and a legend; stairs for discrete signals. The
 * units and sample times come from the run's diagram (plot_meta.c). With --animate, one vector
 * signal is drawn against its stations instead, one frame per chosen row, as an animated PNG
 * (plot_anim.c); this file only picks the columns, stations and rows for it.
 *
 * Every error (usage, a file that cannot be read, a malformed CSV, an unknown signal) exits with
 * 2 before any image is written.
 */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "tools/cli.h"
#include "tools/csv_read.h"
#include "tools/opts.h"
#include "tools/plot_anim.h"
#include "tools/plot_chart.h"
#include "tools/plot_meta.h"

enum { PLOT_MIN_SIZE = 160, PLOT_MAX_SIZE = 16384, PLOT_MAX_PANELS = 16 };
/* The longest y label (names and units) that fits along a panel of the default height. */
enum { LABEL_MAX = 18 };

typedef struct plot_args {
    cli_common c;
    const char *csv, *out, *signals, *title, *panels, *stairs, *diagram;
    int w, h; /* h 0: from the number of panels */
    cli_span x, y;
    int logx, logy;
    const char *animate, *stations; /* --animate and its options */
    int frames, every;              /* 0 when not given */
    double scale;                   /* NAN when not given */
} plot_args;

/* ---- options ----------------------------------------------------------------------------- */

static int parse_size(const char *cmd, const char *opt, const char *val, void *dst)
{
    double v;
    if (!cli_number(cmd, opt, val, &v)) {
        return CLI_BAD_INPUT;
    }
    if (v != floor(v) || v < PLOT_MIN_SIZE || v > PLOT_MAX_SIZE) {
        fprintf(stderr, "limber %s: %s needs a whole number of pixels from %d to %d, got '%s'\n",
                cmd, opt, PLOT_MIN_SIZE, PLOT_MAX_SIZE, val);
        return CLI_BAD_INPUT;
    }
    *(int *)dst = (int)v;
    return CLI_OK;
}

static int parse_scale(const char *cmd, const char *opt, const char *val, void *dst)
{
    if (!cli_number(cmd, opt, val, dst)) {
        return CLI_BAD_INPUT;
    }
    if (*(double *)dst == 0) {
        fprintf(stderr, "limber %s: --scale must not be 0\n", cmd);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

#define PLOT(field) offsetof(plot_args, field)

static const cli_opt plot_opts[] = {
    {.name = "output",
     .letter = 'o',
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = PLOT(out),
     .help = "write the chart to FILE: .png, .svg or .pdf (default:\n"
             "CSV with .csv replaced by .png)"},
    {.name = "signals",
     .kind = CLI_STRING,
     .metavar = "A,B,...",
     .offset = PLOT(signals),
     .help = "columns to draw (default: all); a vector's name\n"
             "selects all its elements (x gives x[1], x[2], ...);\none panel per unit"},
    {.name = "panels",
     .kind = CLI_STRING,
     .metavar = "A,B;C",
     .offset = PLOT(panels),
     .help = "the panels, top to bottom: ';' between panels, ','\n"
             "between the signals of one (instead of --signals)"},
    {.name = "width",
     .kind = CLI_CUSTOM,
     .metavar = "W",
     .offset = PLOT(w),
     .parse = parse_size,
     .help = "image width in pixels (default 800, at least 160)"},
    {.name = "height",
     .kind = CLI_CUSTOM,
     .metavar = "H",
     .offset = PLOT(h),
     .parse = parse_size,
     .help = "image height (default 500, taller for more panels)"},
    {.name = "title",
     .kind = CLI_STRING,
     .metavar = "T",
     .offset = PLOT(title),
     .help = "title above the chart (default: the CSV file name;\nan empty T draws none)"},
    {.name = "xrange",
     .kind = CLI_CUSTOM,
     .metavar = "LO:HI",
     .offset = PLOT(x),
     .parse = cli_parse_span,
     .help = "the time axis (default: the whole run)"},
    {.name = "yrange",
     .kind = CLI_CUSTOM,
     .metavar = "LO:HI",
     .offset = PLOT(y),
     .parse = cli_parse_span,
     .help = "every panel's y axis (default: its data, with margins)"},
    {.name = "logx", .kind = CLI_FLAG, .offset = PLOT(logx), .help = "logarithmic time axis"},
    {.name = "logy",
     .kind = CLI_FLAG,
     .offset = PLOT(logy),
     .help = "logarithmic y axes (values <= 0 are left out, and said)"},
    {.name = "stairs",
     .kind = CLI_STRING,
     .metavar = "A,B,...",
     .offset = PLOT(stairs),
     .help = "draw these signals as stairs (signals of discrete\nblocks are drawn so anyway)"},
    {.name = "diagram",
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = PLOT(diagram),
     .help = "the run's diagram, for units (<log unit=...>) and\n"
             "sample times (default: the one the run's sidecar\n"
             "CSV minus .csv plus .stats.json names, if any)"},
    {.name = "animate",
     .kind = CLI_STRING,
     .metavar = "SIGNAL",
     .offset = PLOT(animate),
     .help = "write an animated PNG of the vector SIGNAL drawn\n"
             "against its stations, one frame per chosen row"},
    {.name = "stations",
     .kind = CLI_STRING,
     .metavar = "x1,x2,...",
     .offset = PLOT(stations),
     .help = "the station coordinates of SIGNAL's elements\n(default 1, 2, ..., n)"},
    {.name = "frames",
     .kind = CLI_CUSTOM,
     .metavar = "N",
     .offset = PLOT(frames),
     .parse = cli_parse_count,
     .help = "N frames evenly spread over the run (default: every\nrow, at most 100)"},
    {.name = "every",
     .kind = CLI_CUSTOM,
     .metavar = "K",
     .offset = PLOT(every),
     .parse = cli_parse_count,
     .help = "a frame every K rows instead"},
    {.name = "scale",
     .kind = CLI_CUSTOM,
     .metavar = "S",
     .offset = PLOT(scale),
     .parse = parse_scale,
     .help = "draw the values multiplied by S (default 1)"},
    {0}};

#undef PLOT

const cli_command cli_cmd_plot = {.name = "plot",
                                  .synopsis = "CSV [options]",
                                  .summary = "draw the signals of a run's CSV (PNG, SVG, PDF)",
                                  .opts = plot_opts,
                                  .pos_name = "CSV file",
                                  .min_pos = 1,
                                  .max_pos = 1};

/* The animation options only make sense together, and --animate replaces --signals. */
static int check_args(const plot_args *a)
{
    const char *msg = NULL;
    int anim_opt = a->stations || a->frames || a->every || !isnan(a->scale);
    if (anim_opt && !a->animate) {
        msg = "--stations, --frames, --every and --scale need --animate";
    } else if (a->animate && a->signals) {
        msg = "--animate draws one signal; it cannot take --signals";
    } else if (a->frames && a->every) {
        msg = "give --frames or --every, not both";
    } else if (a->panels && a->signals) {
        msg = "give --signals or --panels, not both";
    } else if (a->animate && (a->panels || a->stairs || a->logx || a->logy || a->x.lo < a->x.hi ||
                              a->y.lo < a->y.hi)) {
        msg = "--animate draws its own axes: it cannot take --panels, --stairs, --xrange, "
              "--yrange, --logx or --logy";
    }
    if (msg) {
        fprintf(stderr, "limber plot: %s\n", msg);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

static int parse_args(int argc, char **argv, plot_args *a)
{
    int rc = cli_opts_parse(&cli_cmd_plot, argc, argv, a, &a->c);
    if (rc != CLI_OK) {
        return rc;
    }
    a->csv = a->c.args.val[0];
    rc = check_args(a);
    a->scale = isnan(a->scale) ? 1 : a->scale;
    return rc;
}

/* ---- choosing the signals ---------------------------------------------------------------- */

/* Append the columns that name selects: the column of that name, or else every element
 * name[1], name[2], ... of a vector signal. Returns how many were added. */
static int select_name(const cli_table *t, const char *name, size_t len, int *cols, int n)
{
    int added = 0;
    for (int i = 1; i < t->ncol; i++) {
        if (strlen(t->names[i]) == len && strncmp(t->names[i], name, len) == 0) {
            cols[n] = i;
            return 1;
        }
    }
    for (int i = 1; i < t->ncol; i++) {
        if (strncmp(t->names[i], name, len) == 0 && t->names[i][len] == '[') {
            cols[n + added++] = i;
        }
    }
    return added;
}

static void no_signal_for(const char *what, const cli_table *t, const char *name, size_t len,
                          const char *csv)
{
    fprintf(stderr, "limber plot: %sno signal '%.*s' in %s (columns:", what, (int)len, name, csv);
    for (int i = 1; i < t->ncol; i++) {
        fprintf(stderr, " %s", t->names[i]);
    }
    fprintf(stderr, ")\n");
}

static void no_signal(const cli_table *t, const char *name, size_t len, const char *csv)
{
    no_signal_for("", t, name, len, csv);
}

/* The columns to draw, in --signals order (or all). *cols is malloc'ed. */
static int select_columns(const cli_table *t, const plot_args *a, int **cols, int *n)
{
    const char *p = a->signals;
    size_t max = (size_t)t->ncol * (a->signals ? strlen(a->signals) + 1 : 1);
    *n = 0;
    *cols = malloc(max * sizeof **cols);
    if (!*cols) {
        fprintf(stderr, "limber plot: out of memory\n");
        return CLI_BAD_INPUT;
    }
    if (!p) {
        for (int i = 1; i < t->ncol; i++) {
            (*cols)[(*n)++] = i;
        }
        return CLI_OK;
    }
    for (;;) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        int added = len ? select_name(t, p, len, *cols, *n) : 0;
        if (added == 0) {
            no_signal(t, p, len, a->csv);
            return CLI_BAD_INPUT;
        }
        *n += added;
        if (!comma) {
            return CLI_OK;
        }
        p = comma + 1;
    }
}

/* ---- panels and curves ------------------------------------------------------------------- */

/* The signal name of a column: x[2] belongs to x. */
static size_t base_len(const char *col)
{
    const char *b = strchr(col, '[');
    return b ? (size_t)(b - col) : strlen(col);
}

static int same_unit(const char *a, const char *b)
{
    return (!a && !b) || (a && b && strcmp(a, b) == 0);
}

/* The columns that the comma list p[0..len) names, appended to cols[*n..]. */
static int select_list(const cli_table *t, const char *p, size_t len, const char *csv, int *cols,
                       int *n)
{
    const char *end = p + len;
    for (;;) {
        const char *comma = memchr(p, ',', (size_t)(end - p));
        size_t l = comma ? (size_t)(comma - p) : (size_t)(end - p);
        int added = l ? select_name(t, p, l, cols, *n) : 0;
        if (added == 0) {
            no_signal(t, p, l, csv);
            return CLI_BAD_INPUT;
        }
        *n += added;
        if (!comma) {
            return CLI_OK;
        }
        p = comma + 1;
    }
}

typedef struct chart_plan {
    cli_curve *curves;
    cli_panel *panels;
    char **ylabels;
    int n_curves, n_panels;
} chart_plan;

static void plan_free(chart_plan *p)
{
    for (int k = 0; p->ylabels && k < p->n_panels; k++) {
        free(p->ylabels[k]);
    }
    free(p->ylabels);
    free(p->curves);
    free(p->panels);
}

/* "theta, theta_gyro (rad)": the signals of the panel and their unit (or units). malloc'ed. */
static char *panel_label(const cli_table *t, const cli_plot_meta *m, const int *cols, int n)
{
    char names[160] = "", units[96] = "", *out;
    int n_units = 0, first_unit = 1;
    for (int k = 0; k < n; k++) {
        const char *nm = t->names[cols[k]];
        size_t len = base_len(nm), used = strlen(names);
        const char *u = cli_plot_meta_unit(m, nm);
        int seen = 0, unit_seen = 0;
        for (int j = 0; j < k; j++) {
            const char *o = t->names[cols[j]];
            seen |= base_len(o) == len && strncmp(o, nm, len) == 0;
            unit_seen |= same_unit(cli_plot_meta_unit(m, o), u);
        }
        if (!seen && used + len + 8 < sizeof names) {
            snprintf(names + used, sizeof names - used, "%s%.*s", used ? ", " : "", (int)len, nm);
        } else if (!seen && !strstr(names, ", ...")) {
            snprintf(names + used, sizeof names - used, ", ...");
        }
        if (u && !unit_seen) {
            size_t uu = strlen(units);
            snprintf(units + uu, sizeof units - uu, "%s%s", first_unit ? "" : ", ", u);
            first_unit = 0;
            n_units++;
        }
    }
    /* A label longer than a panel is high names the first signal only, or else the unit. */
    if (n_units && strlen(names) + strlen(units) > LABEL_MAX) {
        char *comma = strchr(names, ',');
        if (comma && (size_t)(comma - names) + strlen(units) + 5 <= LABEL_MAX) {
            strcpy(comma, ", ...");
        } else {
            names[0] = 0;
        }
    }
    out = malloc(strlen(names) + strlen(units) + 4);
    if (out) {
        sprintf(out, !n_units ? "%s" : names[0] ? "%s (%s)" : "%s%s", names, units);
    }
    return out;
}

/* Order the chosen columns into panels: the --panels groups as given, or else one panel per
 * unit in the order the units first appear (signals without a unit share one). */
static int group_columns(const cli_table *t, const plot_args *a, const cli_plot_meta *m, int *cols,
                         int *starts, int *n_panels, int *n)
{
    *n = 0;
    *n_panels = 0;
    if (a->panels) {
        const char *p = a->panels;
        for (;;) {
            const char *semi = strchr(p, ';');
            size_t len = semi ? (size_t)(semi - p) : strlen(p);
            if (*n_panels == PLOT_MAX_PANELS) {
                fprintf(stderr, "limber plot: --panels gives more than %d panels\n",
                        PLOT_MAX_PANELS);
                return CLI_BAD_INPUT;
            }
            starts[(*n_panels)++] = *n;
            if (select_list(t, p, len, a->csv, cols, n) != CLI_OK) {
                return CLI_BAD_INPUT;
            }
            if (!semi) {
                break;
            }
            p = semi + 1;
        }
        starts[*n_panels] = *n;
        return CLI_OK;
    }
    {
        int *chosen = NULL, n_chosen = 0, *done;
        int rc = select_columns(t, a, &chosen, &n_chosen);
        done = calloc((size_t)n_chosen + 1, sizeof *done);
        if (rc != CLI_OK || !done) {
            free(chosen);
            free(done);
            return CLI_BAD_INPUT;
        }
        for (int k = 0; k < n_chosen; k++) {
            const char *u;
            if (done[k]) {
                continue;
            }
            if (*n_panels == PLOT_MAX_PANELS) {
                fprintf(stderr,
                        "limber plot: the signals have more than %d units: choose with "
                        "--signals or --panels\n",
                        PLOT_MAX_PANELS);
                free(chosen);
                free(done);
                return CLI_BAD_INPUT;
            }
            starts[(*n_panels)++] = *n;
            u = cli_plot_meta_unit(m, t->names[chosen[k]]);
            for (int j = k; j < n_chosen; j++) {
                if (!done[j] && same_unit(u, cli_plot_meta_unit(m, t->names[chosen[j]]))) {
                    cols[(*n)++] = chosen[j];
                    done[j] = 1;
                }
            }
        }
        starts[*n_panels] = *n;
        free(chosen);
        free(done);
    }
    return CLI_OK;
}

/* The columns --stairs names (flags[col] = 1). */
static int stairs_columns(const cli_table *t, const plot_args *a, int *flags)
{
    int *cols = malloc((size_t)t->ncol * sizeof *cols), n = 0;
    const char *p = a->stairs;
    if (!cols) {
        fprintf(stderr, "limber plot: out of memory\n");
        return CLI_BAD_INPUT;
    }
    while (p) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        n = len ? select_name(t, p, len, cols, 0) : 0;
        if (n == 0) {
            no_signal_for("--stairs: ", t, p, len, a->csv);
            free(cols);
            return CLI_BAD_INPUT;
        }
        for (int k = 0; k < n; k++) {
            flags[cols[k]] = 1;
        }
        p = comma ? comma + 1 : NULL;
    }
    free(cols);
    return CLI_OK;
}

static int make_plan(const cli_table *t, const plot_args *a, const cli_plot_meta *m, chart_plan *pl)
{
    size_t most = (size_t)t->ncol * (strlen(a->panels    ? a->panels
                                            : a->signals ? a->signals
                                                         : "") +
                                     1);
    int *cols = malloc(most * sizeof *cols), starts[PLOT_MAX_PANELS + 1], n = 0;
    int *stairs = calloc((size_t)t->ncol, sizeof *stairs);
    int rc = cols && stairs ? CLI_OK : CLI_BAD_INPUT;
    if (rc != CLI_OK) {
        fprintf(stderr, "limber plot: out of memory\n");
    }
    if (rc == CLI_OK) {
        rc = group_columns(t, a, m, cols, starts, &pl->n_panels, &n);
    }
    if (rc == CLI_OK) {
        rc = stairs_columns(t, a, stairs);
    }
    if (rc == CLI_OK) {
        pl->curves = calloc((size_t)n, sizeof *pl->curves);
        pl->panels = calloc((size_t)pl->n_panels, sizeof *pl->panels);
        pl->ylabels = calloc((size_t)pl->n_panels, sizeof *pl->ylabels);
        rc = pl->curves && pl->panels && pl->ylabels ? CLI_OK : CLI_BAD_INPUT;
    }
    for (int k = 0; rc == CLI_OK && k < n; k++) {
        cli_curve *c = &pl->curves[k];
        c->label = t->names[cols[k]];
        c->x = t->v;
        c->y = t->v + cols[k];
        c->n = t->nrow;
        c->stride = (size_t)t->ncol;
        c->stairs = stairs[cols[k]] || cli_plot_meta_discrete(m, t->names[cols[k]]);
    }
    for (int k = 0; rc == CLI_OK && k < pl->n_panels; k++) {
        cli_panel *p = &pl->panels[k];
        p->first = starts[k];
        p->n = starts[k + 1] - starts[k];
        p->ylo = a->y.lo;
        p->yhi = a->y.hi;
        pl->ylabels[k] = panel_label(t, m, cols + p->first, p->n);
        p->ylabel = pl->ylabels[k];
        rc = p->ylabel ? CLI_OK : CLI_BAD_INPUT;
    }
    pl->n_curves = n;
    free(cols);
    free(stairs);
    return rc;
}

static int draw_chart(const cli_table *t, const plot_args *a, const cli_plot_meta *m,
                      const char *out)
{
    chart_plan pl;
    cli_chart c;
    int rc;
    memset(&pl, 0, sizeof pl);
    rc = make_plan(t, a, m, &pl);
    if (rc == CLI_OK) {
        memset(&c, 0, sizeof c);
        c.path = out;
        c.w = a->w;
        c.h = a->h ? a->h : pl.n_panels == 1 ? 500 : 100 + 150 * pl.n_panels;
        c.title = a->title;
        c.xlabel = "time (s)";
        c.xlo = a->x.lo;
        c.xhi = a->x.hi;
        c.logx = a->logx;
        c.logy = a->logy;
        c.curves = pl.curves;
        c.panels = pl.panels;
        c.n_panels = pl.n_panels;
        rc = cli_chart_write("plot", &c);
    }
    plan_free(&pl);
    return rc;
}

/* ---- output ------------------------------------------------------------------------------ */

/* CSV with its .csv replaced by .png (or .png appended). malloc'ed. */
static char *default_output(const char *csv)
{
    size_t n = strlen(csv);
    char *out = malloc(n + 5);
    if (!out) {
        return NULL;
    }
    memcpy(out, csv, n + 1);
    if (n > 4 && strcmp(csv + n - 4, ".csv") == 0) {
        out[n - 4] = 0;
    }
    strcat(out, ".png");
    return out;
}

typedef int (*emit_fn)(FILE *f, const void *ctx);

static int emit_anim(FILE *f, const void *ctx)
{
    return cli_plot_animate(f, ctx);
}

/* Write the image that emit produces; a half-written file is removed. */
static int write_image(const char *path, emit_fn emit, const void *ctx)
{
    FILE *f = fopen(path, "wb");
    int bad;
    if (!f) {
        fprintf(stderr, "limber plot: cannot write '%s': %s\n", path, strerror(errno));
        return CLI_BAD_INPUT;
    }
    errno = 0;
    bad = emit(f, ctx) != 0;
    bad = fclose(f) != 0 || bad;
    if (bad) {
        fprintf(stderr, "limber plot: cannot write '%s': %s\n", path,
                strerror(errno != 0 ? errno : EIO));
        remove(path);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

/* ---- --animate: the columns, stations and rows --------------------------------------------- */

/* The columns of the vector signal name: name[1], ..., name[n], each present once. *cols is
 * malloc'ed. */
static int anim_columns(const cli_table *t, const plot_args *a, int **cols, int *n)
{
    const char *name = a->animate;
    size_t len = strlen(name);
    int count = 0;
    for (int i = 1; i < t->ncol; i++) {
        if (strcmp(t->names[i], name) == 0) {
            fprintf(stderr,
                    "limber plot: --animate needs a vector signal, and '%s' is a single "
                    "column\n",
                    name);
            return CLI_BAD_INPUT;
        }
    }
    *cols = malloc((size_t)t->ncol * sizeof **cols);
    if (!*cols) {
        fprintf(stderr, "limber plot: out of memory\n");
        return CLI_BAD_INPUT;
    }
    for (int i = 1; i < t->ncol; i++) {
        const char *nm = t->names[i];
        char *end = NULL;
        long k;
        if (strncmp(nm, name, len) != 0 || nm[len] != '[') {
            continue;
        }
        k = strtol(nm + len + 1, &end, 10);
        if (end && strcmp(end, "]") == 0 && k == count + 1) {
            (*cols)[count++] = i; /* the CSV lists a vector's elements in order */
        } else {
            fprintf(stderr, "limber plot: column '%s' is not element %d of the vector '%s'\n", nm,
                    count + 1, name);
            return CLI_BAD_INPUT;
        }
    }
    if (len == 0 || count == 0) {
        no_signal(t, name, len, a->csv);
        return CLI_BAD_INPUT;
    }
    *n = count;
    return CLI_OK;
}

/* The station coordinates: --stations, one number per element, or 1..n. *st is malloc'ed. */
static int anim_stations(const plot_args *a, int n, double **st)
{
    const char *p = a->stations;
    int k = 0;
    *st = malloc((size_t)n * sizeof **st);
    if (!*st) {
        fprintf(stderr, "limber plot: out of memory\n");
        return CLI_BAD_INPUT;
    }
    for (; !p && k < n; k++) {
        (*st)[k] = k + 1;
    }
    while (p) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        char buf[64];
        double v;
        snprintf(buf, sizeof buf, "%.*s", (int)(len < sizeof buf ? len : sizeof buf - 1), p);
        if (!cli_number("plot", "--stations", buf, &v)) {
            return CLI_BAD_INPUT;
        }
        if (k < n) {
            (*st)[k] = v;
        }
        k++;
        p = comma ? comma + 1 : NULL;
    }
    if (k != n) {
        fprintf(stderr, "limber plot: --stations gives %d values, but '%s' has %d elements\n", k,
                a->animate, n);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

/* The row of each frame: N spread evenly from the first row to the last (--frames), every K-th
 * from the first (--every), or every row up to 100 frames. *rows is malloc'ed. */
static int anim_rows(const cli_table *t, const plot_args *a, size_t **rows, int *frames)
{
    size_t every = a->every ? (size_t)a->every : 1;
    size_t n = a->every ? (t->nrow + every - 1) / every : t->nrow < 100 ? t->nrow : 100;
    if (a->frames) {
        if ((size_t)a->frames > t->nrow) {
            fprintf(stderr, "limber plot: --frames %d is more than the %zu rows of %s\n", a->frames,
                    t->nrow, a->csv);
            return CLI_BAD_INPUT;
        }
        n = (size_t)a->frames;
    }
    *rows = malloc(n * sizeof **rows);
    if (!*rows) {
        fprintf(stderr, "limber plot: out of memory\n");
        return CLI_BAD_INPUT;
    }
    for (size_t k = 0; k < n; k++) {
        (*rows)[k] = a->every ? k * every
                     : n == 1
                         ? 0
                         : (size_t)llround((double)k * (double)(t->nrow - 1) / (double)(n - 1));
    }
    *frames = (int)n;
    return CLI_OK;
}

static int animate(const cli_table *t, const plot_args *a, const cli_plot_meta *m, const char *out)
{
    cli_anim an;
    int *cols = NULL;
    double *st = NULL;
    size_t *rows = NULL;
    int rc;
    memset(&an, 0, sizeof an);
    rc = anim_columns(t, a, &cols, &an.n);
    if (rc == CLI_OK) {
        rc = anim_stations(a, an.n, &st);
    }
    if (rc == CLI_OK) {
        rc = anim_rows(t, a, &rows, &an.frames);
    }
    if (rc == CLI_OK) {
        size_t n = strlen(out);
        if (n < 4 || strcmp(out + n - 4, ".png") != 0) {
            fprintf(stderr,
                    "limber plot: --animate writes an animated PNG: name it .png, not "
                    "'%s'\n",
                    out);
            rc = CLI_BAD_INPUT;
        }
    }
    if (rc == CLI_OK) {
        an.v = t->v;
        an.ncol = (size_t)t->ncol;
        an.rows = rows;
        an.cols = cols;
        an.stations = st;
        an.scale = a->scale;
        an.w = a->w;
        an.h = a->h ? a->h : 500;
        an.title = a->title;
        an.signal = a->animate;
        an.unit = cli_plot_meta_unit(m, t->names[cols[0]]);
        rc = write_image(out, emit_anim, &an);
    }
    free(rows);
    free(st);
    free(cols);
    return rc;
}

/* The title by default: the CSV's file name without its folders. */
static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

int cmd_plot(int argc, char **argv)
{
    plot_args a;
    cli_table t;
    cli_plot_meta m;
    int rc;
    char *out = NULL;
    const char *path = NULL;
    memset(&a, 0, sizeof a);
    memset(&t, 0, sizeof t);
    memset(&m, 0, sizeof m);
    cli_common_init(&a.c);
    a.w = 800;
    a.scale = NAN;
    rc = parse_args(argc, argv, &a);
    if (rc == CLI_OK) {
        a.title = a.title ? a.title : base_name(a.csv);
        out = a.out ? NULL : default_output(a.csv);
        rc = a.out || out ? CLI_OK : CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        path = a.out ? a.out : out;
    }
    if (rc == CLI_OK && !a.animate && !cli_chart_device(path)) {
        fprintf(stderr,
                "limber plot: cannot tell the format of '%s': name it .png, .svg or "
                ".pdf\n",
                path);
        rc = CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        rc = cli_table_read("plot", a.csv, CLI_TABLE_SIGNALS, &t);
    }
    if (rc == CLI_OK) {
        rc = cli_plot_meta_for_csv("plot", a.diagram, a.csv, 1, &m);
    }
    if (rc == CLI_OK) {
        rc = a.animate ? animate(&t, &a, &m, path) : draw_chart(&t, &a, &m, path);
    }
    free(out);
    cli_plot_meta_free(&m);
    cli_table_free(&t);
    cli_common_free(&a.c);
    return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
}

int cli_plot_csv(const char *csv, const char *out, const char *diagram)
{
    char *argv[] = {"plot", (char *)csv, "-o", (char *)out, "--diagram", (char *)diagram, NULL};
    return cmd_plot(6, argv);
}

int cli_plot_format_ok(const char *out)
{
    return cli_chart_device(out) != NULL;
}
