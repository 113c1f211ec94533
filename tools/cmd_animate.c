/*
 * limber animate CSV --bending SIGNAL | --flight [options] -o PAGE.html: the paper's animations
 * (its section 3: "animations of a bending modes of an elastic axis" and "the three-dimensional
 * animation of flight with a capability to exaggerate bending and oscillations of a liquid in
 * tanks") as self-contained HTML pages, played in any browser with no network.
 *
 * This file picks the columns and rows of the run's CSV (csv_read.c), computes what the pages
 * draw (the elastic line's slope and curvature, anim_spline.c; the attitude as a quaternion)
 * and writes the page (anim_html.c, with the scripts of tools/anim/ and, for the flight, three.js
 * from Debian's libjs-three, inlined). The page only draws: every number on it was computed here.
 * Why the elastic line comes from the logged displacement at the stations: docs/cli.md
 * ("limber animate").
 *
 * Every error (usage, a file that cannot be read, a malformed CSV, an unknown signal, three.js
 * missing) exits with 2 before the page is written.
 */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "tools/anim_html.h"
#include "tools/anim_spline.h"
#include "tools/cli.h"
#include "tools/csv_read.h"
#include "tools/numfmt.h"
#include "tools/opts.h"
#include "tools/plot_meta.h"

#ifndef LIMBER_THREE_DIR
#define LIMBER_THREE_DIR "/usr/share/javascript/three"
#endif

/* Frames by default: every row up to this many, spread evenly (about 25 a simulated second
 * for a 20 s run: smooth at 1x, and the page stays under 1 MB of data). */
enum { ANIM_DEFAULT_FRAMES = 500 };

typedef struct anim_args {
    cli_common c;
    const char *csv, *out, *title, *diagram, *three;
    const char *bending, *stations, *attitude, *position, *slosh;
    int flight, clamped, frames, every;
    double tank, cg, radius, exag, slosh_exag; /* NAN when not given */
    cli_span body;
} anim_args;

/* ---- options ----------------------------------------------------------------------------- */

static int parse_positive(const char *cmd, const char *opt, const char *val, void *dst)
{
    if (!cli_number(cmd, opt, val, dst)) {
        return CLI_BAD_INPUT;
    }
    if (!(*(double *)dst > 0)) {
        fprintf(stderr, "limber %s: %s needs a number above 0, got '%s'\n", cmd, opt, val);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

static const char *const boundaries[] = {"free", "clamped", NULL};

#define ANIM(field) offsetof(anim_args, field)

static const cli_opt animate_opts[] = {
    {.name = "output",
     .letter = 'o',
     .kind = CLI_STRING,
     .metavar = "PAGE.html",
     .offset = ANIM(out),
     .help = "write the page to PAGE.html (default: CSV with .csv\nreplaced by .html)"},
    {.name = "bending",
     .kind = CLI_STRING,
     .metavar = "SIGNAL",
     .offset = ANIM(bending),
     .help = "the elastic line: the vector SIGNAL of displacements\n"
             "at the stations (FlexBeam's w); alone, the page of\n"
             "w, w' and w'' along x; with --flight, the bending of\n"
             "the vehicle drawn in 3D"},
    {.name = "flight",
     .kind = CLI_FLAG,
     .offset = ANIM(flight),
     .help = "the 3D flight page: attitude, path, bending, slosh"},
    {.name = "stations",
     .kind = CLI_STRING,
     .metavar = "x1,x2,...",
     .offset = ANIM(stations),
     .help = "the stations of SIGNAL's elements (m from the nose,\n"
             "increasing; default 1, 2, ..., n)"},
    {.name = "boundary",
     .kind = CLI_ENUM,
     .offset = ANIM(clamped),
     .choices = boundaries,
     .help = "the beam's ends, as FlexBeam's boundary: the spline\n"
             "through the stations is natural at both ends (free,\n"
             "the default) or has zero slope at the first (clamped)"},
    {.name = "frames",
     .kind = CLI_CUSTOM,
     .metavar = "N",
     .offset = ANIM(frames),
     .parse = cli_parse_count,
     .help = "N frames evenly spread over the run (default: every\nrow, at most 500)"},
    {.name = "every",
     .kind = CLI_CUSTOM,
     .metavar = "K",
     .offset = ANIM(every),
     .parse = cli_parse_count,
     .help = "a frame every K rows instead"},
    {.name = "exaggerate",
     .kind = CLI_CUSTOM,
     .metavar = "K",
     .offset = ANIM(exag),
     .parse = parse_positive,
     .help = "the bending exaggeration the page starts with\n"
             "(default: the largest deflection drawn at a few %\nof the length)"},
    {.name = "attitude",
     .kind = CLI_STRING,
     .metavar = "SIGNAL",
     .offset = ANIM(attitude),
     .help = "--flight: the attitude: a pitch angle theta (rad, a\n"
             "planar run), 3-2-1 Euler angles (3 elements, rad) or\n"
             "the quaternion body to NED (4, scalar first)"},
    {.name = "position",
     .kind = CLI_STRING,
     .metavar = "SIGNAL|N,D",
     .offset = ANIM(position),
     .help = "--flight: the CG's inertial position: a 3-vector\n"
             "(north, east, down; m) or two scalars north,down\n"
             "(RigidBodyPitch's x_e,z_e); default: none, no path"},
    {.name = "slosh",
     .kind = CLI_STRING,
     .metavar = "SIGNAL",
     .offset = ANIM(slosh),
     .help = "--flight: the slosh pendulum angle (rad; of a vector,\n"
             "such as Slosh's state, its first element)"},
    {.name = "tank",
     .kind = CLI_NUMBER,
     .metavar = "S",
     .offset = ANIM(tank),
     .help = "--flight: the tank's station (default: mid-body)"},
    {.name = "slosh-exaggerate",
     .kind = CLI_CUSTOM,
     .metavar = "K",
     .offset = ANIM(slosh_exag),
     .parse = parse_positive,
     .help = "--flight: the slosh angle's exaggeration the page\n"
             "starts with (default: about 30 degrees at most)"},
    {.name = "body",
     .kind = CLI_CUSTOM,
     .metavar = "S0:S1",
     .offset = ANIM(body),
     .parse = cli_parse_span,
     .help = "--flight: the body from station S0 to S1 (default: the\nfirst to the last station)"},
    {.name = "cg",
     .kind = CLI_NUMBER,
     .metavar = "S",
     .offset = ANIM(cg),
     .help = "--flight: the CG's station, about which the body turns\n(default: mid-body)"},
    {.name = "radius",
     .kind = CLI_CUSTOM,
     .metavar = "R",
     .offset = ANIM(radius),
     .parse = parse_positive,
     .help = "--flight: the body's radius as drawn (default: length/20)"},
    {.name = "title",
     .kind = CLI_STRING,
     .metavar = "T",
     .offset = ANIM(title),
     .help = "the page's title (default: from the CSV's name)"},
    {.name = "diagram",
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = ANIM(diagram),
     .help = "the run's diagram, for the unit of SIGNAL (default:\n"
             "the one the run's sidecar names, if any)"},
    {.name = "three",
     .kind = CLI_STRING,
     .metavar = "DIR",
     .offset = ANIM(three),
     .help = "--flight: where three.min.js is (Debian libjs-three;\n"
             "default: $LIMBER_THREE_DIR, else " LIMBER_THREE_DIR ")"},
    {0}};

#undef ANIM

const cli_command cli_cmd_animate = {
    .name = "animate",
    .synopsis = "CSV --bending SIGNAL | --flight --attitude SIGNAL [options]",
    .summary = "write the bending or 3D flight animation of a run (HTML)",
    .opts = animate_opts,
    .pos_name = "CSV file",
    .min_pos = 1,
    .max_pos = 1};

static int check_args(const anim_args *a)
{
    const char *msg = NULL;
    int flight_opt = a->attitude || a->position || a->slosh || !isnan(a->tank) || !isnan(a->cg) ||
                     !isnan(a->radius) || !isnan(a->slosh_exag) || a->body.lo < a->body.hi ||
                     a->three;
    if (!a->flight && !a->bending) {
        msg = "give --bending SIGNAL (the elastic line) or --flight (the 3D flight)";
    } else if (!a->flight && flight_opt) {
        msg = "--attitude, --position, --slosh, --tank, --slosh-exaggerate, --body, --cg, "
              "--radius and --three need --flight";
    } else if (a->flight && !a->attitude) {
        msg = "--flight needs --attitude SIGNAL (theta, Euler angles or a quaternion)";
    } else if (!a->bending && (a->stations || a->clamped || !isnan(a->exag))) {
        msg = "--stations, --boundary and --exaggerate need --bending";
    } else if (a->frames && a->every) {
        msg = "give --frames or --every, not both";
    } else if (!isnan(a->slosh_exag) && !a->slosh) {
        msg = "--slosh-exaggerate needs --slosh";
    }
    if (msg) {
        fprintf(stderr, "limber animate: %s\n", msg);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

/* ---- what the pages show ----------------------------------------------------------------- */

typedef struct anim_data {
    size_t *rows; /* the CSV row of each frame */
    size_t frames;
    /* the elastic line (--bending): n stations, frames x n values each */
    int n;
    double *st, *w, *d1, *d2;
    const char *unit;
    /* the flight */
    double *quat, *pos, *slosh; /* frames x 4, frames x 3 (NULL: none), frames (NULL: none) */
    const char *att_kind;
    double body0, body1, cg, radius, tank;
} anim_data;

static void data_free(anim_data *d)
{
    free(d->rows);
    free(d->st);
    free(d->w);
    free(d->d1);
    free(d->d2);
    free(d->quat);
    free(d->pos);
    free(d->slosh);
}

static int oom(void)
{
    fprintf(stderr, "limber animate: out of memory\n");
    return CLI_BAD_INPUT;
}

/* The row of each frame: N spread evenly from the first row to the last (--frames), every K-th
 * from the first (--every), or every row up to ANIM_DEFAULT_FRAMES frames. */
static int pick_rows(const cli_table *t, const anim_args *a, anim_data *d)
{
    size_t every = a->every ? (size_t)a->every : 1;
    size_t n = a->every                        ? (t->nrow + every - 1) / every
               : t->nrow < ANIM_DEFAULT_FRAMES ? t->nrow
                                               : ANIM_DEFAULT_FRAMES;
    if (a->frames) {
        if ((size_t)a->frames > t->nrow) {
            fprintf(stderr, "limber animate: --frames %d is more than the %zu rows of %s\n",
                    a->frames, t->nrow, a->csv);
            return CLI_BAD_INPUT;
        }
        n = (size_t)a->frames;
    }
    d->rows = malloc(n * sizeof *d->rows);
    if (!d->rows) {
        return oom();
    }
    for (size_t k = 0; k < n; k++) {
        d->rows[k] = a->every ? k * every
                     : n == 1
                         ? 0
                         : (size_t)llround((double)k * (double)(t->nrow - 1) / (double)(n - 1));
    }
    d->frames = n;
    return CLI_OK;
}

static double cell(const cli_table *t, const anim_data *d, size_t frame, int col)
{
    return t->v[d->rows[frame] * (size_t)t->ncol + (size_t)col];
}

/* The stations: --stations, n increasing numbers, or 1..n. */
static int parse_stations(const anim_args *a, int n, double *st)
{
    const char *p = a->stations;
    int k = 0;
    for (; !p && k < n; k++) {
        st[k] = k + 1;
    }
    while (p) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        char buf[64];
        double v;
        snprintf(buf, sizeof buf, "%.*s", (int)(len < sizeof buf ? len : sizeof buf - 1), p);
        if (!cli_number("animate", "--stations", buf, &v)) {
            return CLI_BAD_INPUT;
        }
        if (k < n) {
            st[k] = v;
        }
        k++;
        p = comma ? comma + 1 : NULL;
    }
    if (k != n) {
        fprintf(stderr, "limber animate: --stations gives %d values, but '%s' has %d elements\n", k,
                a->bending, n);
        return CLI_BAD_INPUT;
    }
    for (k = 1; k < n; k++) {
        if (!(st[k] > st[k - 1])) {
            fprintf(stderr, "limber animate: --stations must increase: %g comes after %g\n", st[k],
                    st[k - 1]);
            return CLI_BAD_INPUT;
        }
    }
    return CLI_OK;
}

/* The signal's columns (cols has t->ncol entries). */
static int signal_cols(const cli_table *t, const anim_args *a, const char *opt, const char *name,
                       int *cols, int *n, int *vector)
{
    return cli_table_signal("animate", t, a->csv, opt, name, cols, n, vector);
}

/* --bending: the displacements at the stations and their spline slopes and curvatures. */
static int bending_data(const cli_table *t, const anim_args *a, const cli_plot_meta *m, int *cols,
                        anim_data *d)
{
    int n, vector;
    size_t cells;
    if (signal_cols(t, a, "--bending", a->bending, cols, &n, &vector) != CLI_OK) {
        return CLI_BAD_INPUT;
    }
    if (!vector || n < 2) {
        fprintf(stderr,
                "limber animate: --bending needs a vector of at least 2 stations, and "
                "'%s' is a single column\n",
                a->bending);
        return CLI_BAD_INPUT;
    }
    cells = d->frames * (size_t)n;
    d->n = n;
    d->st = malloc((size_t)n * sizeof *d->st);
    d->w = malloc(cells * sizeof *d->w);
    d->d1 = malloc(cells * sizeof *d->d1);
    d->d2 = malloc(cells * sizeof *d->d2);
    if (!d->st || !d->w || !d->d1 || !d->d2) {
        return oom();
    }
    if (parse_stations(a, n, d->st) != CLI_OK) {
        return CLI_BAD_INPUT;
    }
    for (size_t k = 0; k < d->frames; k++) {
        for (int i = 0; i < n; i++) {
            d->w[k * (size_t)n + (size_t)i] = cell(t, d, k, cols[i]);
        }
    }
    if (anim_spline_slopes(n, d->st, a->clamped, d->frames, d->w, d->d1, d->d2) != 0) {
        fprintf(stderr,
                "limber animate: the spline of '%s' could not be solved (out of memory "
                "or LAPACK dgtsv failed)\n",
                a->bending);
        return CLI_BAD_INPUT;
    }
    d->unit = cli_plot_meta_unit(m, t->names[cols[0]]);
    return CLI_OK;
}

/* The quaternion (scalar first, body to NED) of a pitch angle, 3-2-1 Euler angles or a
 * quaternion, normalized; not finite when the attitude is not (or is the zero quaternion). */
static void to_quat(int n, const double *v, double *q)
{
    double norm = 0;
    if (n == 1) {
        q[0] = cos(v[0] / 2);
        q[1] = 0;
        q[2] = sin(v[0] / 2);
        q[3] = 0;
    } else if (n == 3) {
        double cr = cos(v[0] / 2), sr = sin(v[0] / 2), cp = cos(v[1] / 2), sp = sin(v[1] / 2);
        double cy = cos(v[2] / 2), sy = sin(v[2] / 2);
        q[0] = cr * cp * cy + sr * sp * sy;
        q[1] = sr * cp * cy - cr * sp * sy;
        q[2] = cr * sp * cy + sr * cp * sy;
        q[3] = cr * cp * sy - sr * sp * cy;
    } else {
        memcpy(q, v, 4 * sizeof *q);
    }
    for (int i = 0; i < 4; i++) {
        norm += q[i] * q[i];
    }
    norm = sqrt(norm);
    for (int i = 0; i < 4; i++) {
        q[i] = norm > 0 ? q[i] / norm : NAN;
    }
}

static int attitude_data(const cli_table *t, const anim_args *a, int *cols, anim_data *d)
{
    int n, vector;
    if (signal_cols(t, a, "--attitude", a->attitude, cols, &n, &vector) != CLI_OK) {
        return CLI_BAD_INPUT;
    }
    if (n != 1 && n != 3 && n != 4) {
        fprintf(stderr,
                "limber animate: --attitude needs a pitch angle (1 column), Euler angles "
                "(3) or a quaternion (4), and '%s' has %d elements\n",
                a->attitude, n);
        return CLI_BAD_INPUT;
    }
    d->att_kind = n == 1 ? "pitch angle" : n == 3 ? "Euler angles 3-2-1" : "quaternion";
    d->quat = malloc(d->frames * 4 * sizeof *d->quat);
    if (!d->quat) {
        return oom();
    }
    for (size_t k = 0; k < d->frames; k++) {
        double v[4];
        for (int i = 0; i < n; i++) {
            v[i] = cell(t, d, k, cols[i]);
        }
        to_quat(n, v, d->quat + 4 * k);
    }
    return CLI_OK;
}

/* --position: one 3-vector (N, E, D), or "N,D" two scalars. */
static int position_data(const cli_table *t, const anim_args *a, int *cols, anim_data *d)
{
    const char *comma = strchr(a->position, ',');
    int n, vector, col[3];
    if (comma) {
        char first[128];
        int n2;
        snprintf(first, sizeof first, "%.*s", (int)(comma - a->position), a->position);
        if (signal_cols(t, a, "--position", first, cols, &n, &vector) != CLI_OK) {
            return CLI_BAD_INPUT;
        }
        col[0] = cols[0];
        if (signal_cols(t, a, "--position", comma + 1, cols, &n2, &vector) != CLI_OK) {
            return CLI_BAD_INPUT;
        }
        col[2] = cols[0];
        col[1] = -1;
        if (n != 1 || n2 != 1) {
            fprintf(stderr,
                    "limber animate: --position N,D needs two single columns (north, "
                    "down), got '%s'\n",
                    a->position);
            return CLI_BAD_INPUT;
        }
    } else {
        if (signal_cols(t, a, "--position", a->position, cols, &n, &vector) != CLI_OK) {
            return CLI_BAD_INPUT;
        }
        if (n != 3) {
            fprintf(stderr,
                    "limber animate: --position needs a 3-vector (north, east, down) or "
                    "N,D, and '%s' has %d element%s\n",
                    a->position, n, n == 1 ? "" : "s");
            return CLI_BAD_INPUT;
        }
        memcpy(col, cols, sizeof col);
    }
    d->pos = malloc(d->frames * 3 * sizeof *d->pos);
    if (!d->pos) {
        return oom();
    }
    for (size_t k = 0; k < d->frames; k++) {
        for (int i = 0; i < 3; i++) {
            d->pos[3 * k + (size_t)i] = col[i] < 0 ? 0 : cell(t, d, k, col[i]);
        }
    }
    return CLI_OK;
}

static int flight_data(const cli_table *t, const anim_args *a, int *cols, anim_data *d)
{
    int n, vector;
    if (attitude_data(t, a, cols, d) != CLI_OK ||
        (a->position && position_data(t, a, cols, d) != CLI_OK)) {
        return CLI_BAD_INPUT;
    }
    if (a->body.lo < a->body.hi) {
        d->body0 = a->body.lo;
        d->body1 = a->body.hi;
    } else if (d->st) {
        d->body0 = d->st[0];
        d->body1 = d->st[d->n - 1];
    } else {
        fprintf(stderr, "limber animate: --flight needs the body's extent: --bending with its "
                        "--stations, or --body S0:S1\n");
        return CLI_BAD_INPUT;
    }
    d->cg = isnan(a->cg) ? (d->body0 + d->body1) / 2 : a->cg;
    d->tank = isnan(a->tank) ? (d->body0 + d->body1) / 2 : a->tank;
    d->radius = isnan(a->radius) ? (d->body1 - d->body0) / 20 : a->radius;
    if (!(d->cg >= d->body0 && d->cg <= d->body1) ||
        !(d->tank >= d->body0 && d->tank <= d->body1)) {
        fprintf(stderr,
                "limber animate: --cg and --tank must lie on the body, stations %g to "
                "%g\n",
                d->body0, d->body1);
        return CLI_BAD_INPUT;
    }
    if (a->slosh) {
        if (signal_cols(t, a, "--slosh", a->slosh, cols, &n, &vector) != CLI_OK) {
            return CLI_BAD_INPUT;
        }
        d->slosh = malloc(d->frames * sizeof *d->slosh);
        if (!d->slosh) {
            return oom();
        }
        for (size_t k = 0; k < d->frames; k++) {
            d->slosh[k] = cell(t, d, k, cols[0]);
        }
    }
    return CLI_OK;
}

/* ---- the page ---------------------------------------------------------------------------- */

static void json_rows(anim_writer *w, const char *key, const double *v, size_t frames, size_t n)
{
    anim_json_key(w, key);
    if (!v) {
        anim_json_str(w, NULL);
        return;
    }
    anim_json_open(w, '[');
    for (size_t k = 0; k < frames; k++) {
        anim_json_nums(w, v + k * n, n, 1);
    }
    anim_json_close(w, ']');
}

static void write_data(anim_writer *w, const cli_table *t, const anim_args *a, const anim_data *d,
                       const char *title)
{
    anim_put(w, "<script type=\"application/json\" id=\"limber-data\">");
    w->first = 1;
    anim_json_open(w, '{');
    anim_json_key(w, "kind");
    anim_json_str(w, a->flight ? "flight" : "bending");
    anim_json_key(w, "title");
    anim_json_str(w, title);
    anim_json_key(w, "csv");
    anim_json_str(w, a->csv);
    anim_json_key(w, "t");
    anim_json_open(w, '[');
    for (size_t k = 0; k < d->frames; k++) {
        anim_json_num(w, t->v[d->rows[k] * (size_t)t->ncol]);
    }
    anim_json_close(w, ']');
    anim_json_key(w, "signal");
    anim_json_str(w, a->bending);
    anim_json_key(w, "unit");
    anim_json_str(w, d->unit);
    anim_json_key(w, "boundary");
    anim_json_str(w, a->bending ? (a->clamped ? "clamped" : "free") : NULL);
    anim_json_key(w, "stations");
    if (d->st) {
        anim_json_nums(w, d->st, (size_t)d->n, 1);
    } else {
        anim_json_str(w, NULL);
    }
    json_rows(w, "w", d->w, d->frames, (size_t)d->n);
    json_rows(w, "d1", d->d1, d->frames, (size_t)d->n);
    json_rows(w, "d2", d->d2, d->frames, (size_t)d->n);
    if (a->flight) {
        double body[2] = {d->body0, d->body1};
        anim_json_key(w, "attitude");
        anim_json_str(w, d->att_kind);
        json_rows(w, "quat", d->quat, d->frames, 4);
        json_rows(w, "pos", d->pos, d->frames, 3);
        anim_json_key(w, "slosh");
        if (d->slosh) {
            anim_json_nums(w, d->slosh, d->frames, 1);
        } else {
            anim_json_str(w, NULL);
        }
        anim_json_key(w, "body");
        anim_json_nums(w, body, 2, 1);
        anim_json_key(w, "cg");
        anim_json_num(w, d->cg);
        anim_json_key(w, "tank");
        anim_json_num(w, d->tank);
        anim_json_key(w, "radius");
        anim_json_num(w, d->radius);
    }
    anim_json_close(w, '}');
    anim_put(w, "</script>\n");
}

static void put_number_input(anim_writer *w, const char *id, const char *label, double v)
{
    char buf[CLI_NUM_MAX];
    anim_put(w, "<label>");
    anim_put(w, label);
    anim_put(w, " <input id=\"");
    anim_put(w, id);
    anim_put(w, "\" type=\"number\" min=\"0\" step=\"any\" value=\"");
    if (!isnan(v)) {
        cli_num_format(buf, v);
        anim_put(w, buf);
    }
    anim_put(w, "\"></label>\n");
}

static void write_controls(anim_writer *w, const anim_args *a)
{
    static const char *const speeds[] = {"0.05", "0.1", "0.25", "0.5", "1", "2", "5", NULL};
    anim_put(w, "<div id=\"controls\">\n<button id=\"play\" type=\"button\">Play</button>\n"
                "<input id=\"slider\" type=\"range\" aria-label=\"time\">\n"
                "<span id=\"time\"></span>\n<label>speed <select id=\"speed\">");
    for (int i = 0; speeds[i]; i++) {
        anim_put(w, "<option value=\"");
        anim_put(w, speeds[i]);
        anim_put(w, strcmp(speeds[i], "1") == 0 ? "\" selected>" : "\">");
        anim_put(w, speeds[i]);
        anim_put(w, "\xc3\x97</option>");
    }
    anim_put(w, "</select></label>\n");
    if (a->bending) {
        put_number_input(w, "exag", "bending \xc3\x97", a->exag);
    }
    if (a->flight) {
        if (a->slosh) {
            put_number_input(w, "slosh_exag", "slosh \xc3\x97", a->slosh_exag);
        }
        anim_put(w, "<label><input id=\"follow\" type=\"checkbox\" checked> follow</label>\n"
                    "<span id=\"info\"></span>\n");
    } else {
        anim_put(w, "<label><input id=\"normalized\" type=\"checkbox\"> normalized</label>\n");
    }
    anim_put(w, "</div>\n<div id=\"error\" hidden></div>\n");
}

static void write_note(anim_writer *w, const cli_table *t, const anim_args *a, const anim_data *d)
{
    char buf[256];
    double t0 = t->v[d->rows[0] * (size_t)t->ncol];
    double t1 = t->v[d->rows[d->frames - 1] * (size_t)t->ncol];
    anim_put(w, "<div id=\"note\">");
    anim_put_html(w, a->csv);
    snprintf(buf, sizeof buf, ": %zu frames from t = %.6g s to %.6g s", d->frames, t0, t1);
    anim_put(w, buf);
    if (a->bending) {
        snprintf(buf, sizeof buf, "; %d stations, the spline through them %s", d->n,
                 a->clamped ? "clamped at the first (zero slope), natural at the last"
                            : "natural at both ends (free-free)");
        anim_put(w, buf);
    }
    if (a->flight) {
        anim_put(w, "; attitude from ");
        anim_put_html(w, a->attitude);
        anim_put(w, " (");
        anim_put(w, d->att_kind);
        anim_put(w, ")");
    }
    anim_put(w, ". Written by limber animate " LB_VERSION_STRING ".</div>\n");
}

/* three.js and its OrbitControls, from dir (Debian's libjs-three layout). */
static int three_paths(const anim_args *a, char *three, char *orbit, size_t size)
{
    const char *env = getenv("LIMBER_THREE_DIR");
    const char *dir = a->three ? a->three : env && *env ? env : LIMBER_THREE_DIR;
    FILE *f;
    snprintf(three, size, "%s/three.min.js", dir);
    snprintf(orbit, size, "%s/examples/js/controls/OrbitControls.js", dir);
    for (int i = 0; i < 2; i++) {
        const char *p = i == 0 ? three : orbit;
        f = fopen(p, "rb");
        if (!f) {
            fprintf(stderr,
                    "limber animate: three.js is needed for --flight, and '%s' cannot be "
                    "read (%s): install Debian's libjs-three, or give --three DIR or "
                    "LIMBER_THREE_DIR\n",
                    p, strerror(errno));
            return CLI_BAD_INPUT;
        }
        fclose(f);
    }
    return CLI_OK;
}

static int write_page(FILE *f, const cli_table *t, const anim_args *a, const anim_data *d,
                      const char *title, const char *three, const char *orbit)
{
    anim_writer w = {f, 0, 1};
    anim_put(&w, "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>");
    anim_put_html(&w, title);
    anim_put(&w, "</title>\n<meta name=\"generator\" content=\"limber animate " LB_VERSION_STRING
                 "\">\n<style>\n");
    anim_put(&w, anim_css);
    anim_put(&w, "</style>\n</head>\n<body data-status=\"loading\">\n<header><h1>");
    anim_put_html(&w, title);
    anim_put(&w, "</h1>\n");
    write_note(&w, t, a, d);
    anim_put(&w, "</header>\n");
    write_controls(&w, a);
    anim_put(&w, a->flight ? "<div id=\"view\"></div>\n<div id=\"legend\">The body (grey, "
                             "its bending exaggerated), its elastic axis and mass points (blue), "
                             "the tank and its slosh pendulum (green, the angle exaggerated), the "
                             "path flown (red) and to come (grey), a grid below. Drag to turn "
                             "the camera, wheel to zoom, right-drag to pan.</div>\n"
                           : "<div id=\"view\"><canvas id=\"plot\"></canvas></div>\n");
    write_data(&w, t, a, d, title);
    anim_put(&w, "<script>\n");
    anim_put(&w, anim_js_player);
    anim_put(&w, "</script>\n");
    if (a->flight &&
        (anim_put_script_file(&w, three) != 0 || anim_put_script_file(&w, orbit) != 0)) {
        return -1;
    }
    anim_put(&w, "<script>\n");
    anim_put(&w, a->flight ? anim_js_flight : anim_js_bending);
    anim_put(&w, "</script>\n</body>\n</html>\n");
    return w.err ? -1 : 0;
}

/* ---- the command ------------------------------------------------------------------------- */

/* CSV with its .csv replaced by .html (or .html appended). malloc'ed. */
static char *default_output(const char *csv)
{
    size_t n = strlen(csv);
    char *out = malloc(n + 6);
    if (out) {
        memcpy(out, csv, n + 1);
        if (n > 4 && strcmp(csv + n - 4, ".csv") == 0) {
            out[n - 4] = 0;
        }
        strcat(out, ".html");
    }
    return out;
}

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

static int write_file(const char *path, const cli_table *t, const anim_args *a, const anim_data *d,
                      const char *title)
{
    char three[4096], orbit[4096];
    FILE *f;
    int bad;
    if (a->flight && three_paths(a, three, orbit, sizeof three) != CLI_OK) {
        return CLI_BAD_INPUT;
    }
    f = fopen(path, "wb");
    if (!f) {
        fprintf(stderr, "limber animate: cannot write '%s': %s\n", path, strerror(errno));
        return CLI_BAD_INPUT;
    }
    errno = 0;
    bad = write_page(f, t, a, d, title, three, orbit) != 0;
    bad = fclose(f) != 0 || bad;
    if (bad) {
        if (errno != 0) {
            fprintf(stderr, "limber animate: cannot write '%s': %s\n", path, strerror(errno));
        }
        remove(path);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

static int animate(const anim_args *a, const char *path)
{
    cli_table t;
    anim_data d;
    cli_plot_meta m;
    int *cols = NULL, rc;
    char title[512];
    memset(&d, 0, sizeof d);
    memset(&m, 0, sizeof m);
    rc = cli_table_read("animate", a->csv, CLI_TABLE_SORTED, &t);
    if (rc == CLI_OK) {
        rc = cli_plot_meta_for_csv("animate", a->diagram, a->csv, 0, &m);
    }
    if (rc == CLI_OK) {
        cols = malloc((size_t)t.ncol * sizeof *cols);
        rc = cols ? pick_rows(&t, a, &d) : oom();
    }
    if (rc == CLI_OK && a->bending) {
        rc = bending_data(&t, a, &m, cols, &d);
    }
    if (rc == CLI_OK && a->flight) {
        rc = flight_data(&t, a, cols, &d);
    }
    if (rc == CLI_OK) {
        if (a->title) {
            snprintf(title, sizeof title, "%s", a->title);
        } else if (a->flight) {
            snprintf(title, sizeof title, "%s: the flight", base_name(a->csv));
        } else {
            snprintf(title, sizeof title, "%s: the elastic line %s", base_name(a->csv), a->bending);
        }
        rc = write_file(path, &t, a, &d, title);
    }
    free(cols);
    data_free(&d);
    cli_plot_meta_free(&m);
    cli_table_free(&t);
    return rc;
}

int cmd_animate(int argc, char **argv)
{
    anim_args a;
    char *out = NULL;
    int rc;
    memset(&a, 0, sizeof a);
    cli_common_init(&a.c);
    a.tank = a.cg = a.radius = a.exag = a.slosh_exag = NAN;
    rc = cli_opts_parse(&cli_cmd_animate, argc, argv, &a, &a.c);
    if (rc == CLI_OK) {
        a.csv = a.c.args.val[0];
        rc = check_args(&a);
    }
    if (rc == CLI_OK && !a.out) {
        out = default_output(a.csv);
        rc = out ? CLI_OK : oom();
    }
    if (rc == CLI_OK) {
        const char *path = a.out ? a.out : out;
        size_t n = strlen(path);
        if ((n < 5 || strcmp(path + n - 5, ".html") != 0) &&
            (n < 4 || strcmp(path + n - 4, ".htm") != 0)) {
            fprintf(stderr, "limber animate: the page is HTML: name it .html, not '%s'\n", path);
            rc = CLI_BAD_INPUT;
        } else {
            rc = animate(&a, path);
        }
    }
    free(out);
    cli_common_free(&a.c);
    return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
}
