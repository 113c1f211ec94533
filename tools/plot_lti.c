/*
 * limber lti ... --plot FILE: the table an lti command printed, drawn by plot_chart.c. The table
 * is the one the command writes (its CSV text), so the picture shows exactly the numbers the
 * command gives: bode as magnitude and phase panels over a log frequency axis, nichols as
 * magnitude against phase, step and impulse against time, poles as a map of the complex plane
 * with each instant's poles in a colour from blue (the first instant) to red (the last).
 * Over the table go marks computed from the same models: on a Bode plot of one pair, its
 * margins as lti margins finds them over the plotted range (each gain crossover's phase margin
 * as a segment from -180 degrees to the phase, each phase crossover's gain margin as a segment
 * from the magnitude to 0 dB, the lower gain margin at w = 0 written at the left edge); on a
 * pole map, the lightly damped modes of the last instant (zeta < 0.2: bending, slosh) labelled
 * with the block of their dominant state, as lti modes ranks them, and their frequency.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "limber/lti.h"
#include "tools/cli.h"
#include "tools/numfmt.h"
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

/* The table's curves in the chart's palette order (Tableau 10), as they were before any mark was
 * drawn among them: given as colours of their own, so that the marks do not shift them. */
static unsigned table_colour(int k)
{
    static const unsigned c[10] = {0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd,
                                   0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22, 0x17becf};
    return c[k % 10];
}

/* From blue (f = 0) to red (f = 1) through purple. */
static unsigned time_colour(double f)
{
    unsigned r = (unsigned)lround(31 + f * (214 - 31)), g = (unsigned)lround(119 - f * (119 - 39));
    unsigned b = (unsigned)lround(180 - f * (180 - 40));
    return r << 16 | g << 8 | b;
}

/* What is drawn over the table: extra curves (reference lines, margin segments, in the
 * panel of index panel) and texts. */
enum { MAX_MARKS = 48 };
typedef struct marks {
    int n, n_notes;
    int panel[MAX_MARKS];
    double xy[MAX_MARKS][4]; /* x0, y0, x1, y1: a segment (x0 = x1: vertical) */
    char label[MAX_MARKS][96];
    unsigned rgb[MAX_MARKS];
    cli_note notes[MAX_MARKS];
    char note_text[MAX_MARKS][160];
} marks;

enum { RGB_REF = 0x888888, RGB_GM = 0xd62728, RGB_PM = 0x2ca02c, RGB_MODE = 0x000000 };

static void mark(marks *M, int panel, double x0, double y0, double x1, double y1, unsigned rgb,
                 const char *label)
{
    if (M->n < MAX_MARKS) {
        int k = M->n++;
        M->panel[k] = panel;
        M->xy[k][0] = x0;
        M->xy[k][1] = y0;
        M->xy[k][2] = x1;
        M->xy[k][3] = y1;
        M->rgb[k] = rgb;
        snprintf(M->label[k], sizeof M->label[k], "%s", label);
    }
}

static void note(marks *M, int panel, double x, double y, const char *text, double just)
{
    if (M->n_notes < MAX_MARKS) {
        int k = M->n_notes++;
        snprintf(M->note_text[k], sizeof M->note_text[k], "%s", text);
        M->notes[k] = (cli_note){panel, x, y, M->note_text[k], just};
    }
}

/* The model the table's one-model commands used: nearest --at, else the first. */
static const lb_lti *chosen_model(const cli_plot_lti_src *src)
{
    const lb_lti_set *s = src->set;
    int best = 0;
    for (int i = 1; src->has_at && i < s->n; i++) {
        if (fabs(s->models[i]->t - src->at) < fabs(s->models[best]->t - src->at)) {
            best = i;
        }
    }
    return s->n > 0 ? s->models[best] : NULL;
}

/* Column col of the table at frequency w (column 0), linear in log w. */
static double at_w(const lti_table *t, int col, double w)
{
    size_t st = (size_t)t->ncol;
    for (size_t r = 0; r + 1 < t->nrow; r++) {
        double w0 = t->v[r * st], w1 = t->v[(r + 1) * st];
        if (w >= w0 && w <= w1 && w1 > w0) {
            double f = (log(w) - log(w0)) / (log(w1) - log(w0));
            return t->v[r * st + col] + f * (t->v[(r + 1) * st + col] - t->v[r * st + col]);
        }
    }
    return NAN;
}

static const char *num(char *buf, double v)
{
    snprintf(buf, 32, "%.3g", v);
    return buf;
}

/* The margins of the one pair of a Bode (nichols: 0) table over its frequency range. */
static void bode_marks(const lti_table *t, const cli_plot_lti_src *src, int nichols, marks *M)
{
    const lb_lti *md = src ? chosen_model(src) : NULL;
    lb_lti_allmargins mg;
    lb_diag d;
    int in = 0, out = 0;
    double wlo, whi, plo = INFINITY, phi = -INFINITY;
    char a[32], text[96];
    if (!md || t->ncol != 3 || t->nrow < 2) {
        return; /* several pairs: margins are of a loop, one pair */
    }
    in = src->input ? lb_lti_find_input(md, src->input) : md->m == 1 ? 0 : -1;
    out = src->output ? lb_lti_find_output(md, src->output) : md->p == 1 ? 0 : -1;
    wlo = t->v[0];
    whi = t->v[(t->nrow - 1) * (size_t)t->ncol];
    lb_diag_clear(&d);
    if (in < 0 || out < 0 || lb_lti_allmargins_compute(md, in, out, wlo, whi, &mg, &d) != LB_OK) {
        lb_lti_allmargins_free(&mg);
        return;
    }
    for (size_t r = 0; r < t->nrow; r++) {
        double p = t->v[r * 3 + 2];
        plo = isfinite(p) ? fmin(plo, p) : plo;
        phi = isfinite(p) ? fmax(phi, p) : phi;
    }
    if (!nichols) {
        mark(M, 0, wlo, 0, whi, 0, RGB_REF, "0 dB");
        for (int k = (int)ceil((plo + 180) / 360); - 180 + 360.0 * k <= phi; k++) {
            char ref[32];
            snprintf(ref, sizeof ref, "%g deg", -180 + 360.0 * k);
            mark(M, 1, wlo, -180 + 360.0 * k, whi, -180 + 360.0 * k, RGB_REF, ref);
        }
    }
    for (int i = 0; i < mg.n_cross; i++) {
        const lb_lti_crossing *c = &mg.cross[i];
        double ph = at_w(t, 2, c->w);
        if (c->kind == LB_LTI_CROSS_PHASE && c->w == 0) {
            snprintf(text, sizeof text, " GM %s dB at \xcf\x89 = 0", num(a, c->gm_db));
            note(M, 0, wlo, -c->gm_db, text, 0);
            continue;
        }
        if (!(c->w > wlo && c->w < whi) || !isfinite(ph)) {
            continue; /* w = infinity, or rounding at the ends */
        }
        /* The legend is narrow: the value only; where it is, the segment shows. */
        if (c->kind == LB_LTI_CROSS_PHASE) {
            snprintf(text, sizeof text, "GM %s dB", num(a, c->gm_db));
            if (nichols) {
                mark(M, 0, ph, -c->gm_db, ph, 0, RGB_GM, text);
            } else {
                mark(M, 0, c->w, -c->gm_db, c->w, 0, RGB_GM, text);
            }
        } else {
            snprintf(text, sizeof text, "PM %s\xc2\xb0", num(a, c->pm_deg));
            if (nichols) {
                mark(M, 0, ph - c->pm_deg, 0, ph, 0, RGB_PM, text);
            } else {
                mark(M, 1, c->w, ph - c->pm_deg, c->w, ph, RGB_PM, text);
            }
        }
    }
    lb_lti_allmargins_free(&mg);
}

/* The lightly damped modes of the pole map's last instant, labelled. */
static void pole_marks(const lti_table *t, const cli_plot_lti_src *src, marks *M)
{
    const lb_lti_set *s = src ? src->set : NULL;
    const lb_lti *md = NULL;
    lb_lti_mode *modes = NULL;
    int nm = 0;
    lb_diag d;
    double tl, lo = INFINITY, hi = -INFINITY;
    if (!s || s->n == 0 || t->nrow == 0) {
        return;
    }
    for (size_t r = 0; r < t->nrow; r++) {
        for (int c = 1; c + 1 < t->ncol; c += 2) {
            double re = t->v[r * (size_t)t->ncol + (size_t)c];
            lo = isfinite(re) ? fmin(lo, re) : lo;
            hi = isfinite(re) ? fmax(hi, re) : hi;
        }
    }
    tl = t->v[(t->nrow - 1) * (size_t)t->ncol];
    for (int i = 0; i < s->n; i++) {
        if (!md || fabs(s->models[i]->t - tl) < fabs(md->t - tl)) {
            md = s->models[i];
        }
    }
    lb_diag_clear(&d);
    if (lb_lti_modes(md, &modes, &nm, &d) != LB_OK) {
        return;
    }
    for (int i = 0; i < nm; i++) {
        const lb_lti_mode *mo = &modes[i];
        char block[64], a[32], b[32], text[160];
        const char *st, *dot;
        size_t len;
        if (!(mo->im > 0) || !(mo->zeta < 0.2) || md->n == 0) {
            continue;
        }
        st = md->states[mo->order[0]];
        dot = strrchr(st, '.');
        len = dot ? (size_t)(dot - st) : strlen(st);
        snprintf(block, sizeof block, "%.*s", (int)(len < 60 ? len : 60), st);
        /* beside the pole, on the side with room (the map spans lo .. hi) */
        if (mo->re > (lo + hi) / 2) {
            snprintf(text, sizeof text, "%s: %s rad/s, \xce\xb6 %s  ", block, num(a, mo->wn),
                     num(b, mo->zeta));
        } else {
            snprintf(text, sizeof text, "  %s: %s rad/s, \xce\xb6 %s", block, num(a, mo->wn),
                     num(b, mo->zeta));
        }
        note(M, 0, mo->re, mo->im, text, mo->re > (lo + hi) / 2 ? 1 : 0);
    }
    lb_lti_modes_free(md->ctx, modes, nm);
}

static int draw(const char *command, const lti_table *t, const char *out, const char *title,
                const cli_plot_lti_src *src)
{
    int nc = t->ncol - 1, n_curves = 0, n_panels = 1, rc;
    cli_curve *cu = calloc((size_t)(nc > 0 ? nc : 1) + t->nrow + MAX_MARKS, sizeof *cu);
    char(*labels)[64] = calloc((size_t)t->nrow + 1, sizeof *labels);
    marks *M = calloc(1, sizeof *M);
    cli_panel panels[3];
    cli_chart c;
    size_t stride = (size_t)t->ncol;
    memset(panels, 0, sizeof panels);
    memset(&c, 0, sizeof c);
    if (!cu || !labels || !M) {
        free(cu);
        free(labels);
        free(M);
        fprintf(stderr, "limber lti: out of memory\n");
        return CLI_BAD_INPUT;
    }
    c.path = out;
    c.w = 800;
    c.title = title;
    if (strcmp(command, "bode") == 0) {
        /* columns w, then mag and phase of each pair; each panel's marks after its curves */
        int first_phase;
        bode_marks(t, src, 0, M);
        for (int k = 0; 2 * k + 2 < t->ncol; k++) {
            cu[n_curves++] =
                (cli_curve){t->names[1 + 2 * k], t->v, t->v + 1 + 2 * k, t->nrow, stride, 0, 0, 1,
                            table_colour(k)};
        }
        for (int k = 0; k < M->n; k++) {
            if (M->panel[k] == 0) {
                cu[n_curves++] =
                    (cli_curve){M->label[k], &M->xy[k][0], &M->xy[k][1], 2, 2, 0, 0, 1, M->rgb[k]};
            }
        }
        first_phase = n_curves;
        for (int k = 0; 2 * k + 2 < t->ncol; k++) {
            cu[n_curves++] = (cli_curve){
                t->names[2 + 2 * k],     t->v, t->v + 2 + 2 * k, t->nrow, stride, 0, 0, 1,
                table_colour(nc / 2 + k)};
        }
        for (int k = 0; k < M->n; k++) {
            if (M->panel[k] == 1) {
                cu[n_curves++] =
                    (cli_curve){M->label[k], &M->xy[k][0], &M->xy[k][1], 2, 2, 0, 0, 1, M->rgb[k]};
            }
        }
        n_panels = 2;
        panels[0] = (cli_panel){"magnitude (dB)", 0, first_phase, 0, 0};
        panels[1] = (cli_panel){"phase (deg)", first_phase, n_curves - first_phase, 0, 0};
        c.logx = 1;
        c.xlabel = "frequency (rad/s)";
        c.h = 650;
    } else if (strcmp(command, "nichols") == 0) {
        bode_marks(t, src, 1, M);
        for (int k = 0; 2 * k + 2 < t->ncol; k++) {
            cu[n_curves++] = (cli_curve){
                t->names[1 + 2 * k], t->v + 2 + 2 * k, t->v + 1 + 2 * k, t->nrow, stride, 0, 0, 1,
                table_colour(k)};
        }
        for (int k = 0; k < M->n; k++) {
            cu[n_curves++] =
                (cli_curve){M->label[k], &M->xy[k][0], &M->xy[k][1], 2, 2, 0, 0, 1, M->rgb[k]};
        }
        panels[0] = (cli_panel){"magnitude (dB)", 0, n_curves, 0, 0};
        c.xlabel = "phase (deg)";
        c.h = 560;
    } else if (strcmp(command, "poles") == 0) {
        /* one row per instant: t, re1, im1, re2, im2, ... */
        pole_marks(t, src, M);
        for (size_t r = 0; r < t->nrow; r++) {
            const double *row = t->v + r * stride;
            snprintf(labels[r], sizeof labels[r], "t = %.6g s", row[0]);
            cu[r] = (cli_curve){labels[r],
                                row + 1,
                                row + 2,
                                (size_t)nc / 2,
                                2,
                                0,
                                1,
                                1,
                                time_colour(t->nrow > 1 ? (double)r / (double)(t->nrow - 1) : 0)};
        }
        n_curves = (int)t->nrow;
        panels[0] = (cli_panel){"Im (rad/s)", 0, n_curves, 0, 0};
        c.xlabel = "Re (1/s)";
        c.h = 600;
    } else if (strcmp(command, "margins") == 0) {
        /* one row per instant (the columns of lti margins), the margins against time; a margin
         * an instant does not have (an empty field) leaves a gap */
        static const char *const want[4] = {"pm_deg", "gm_up_db", "gm_low_db", "delay_margin_s"};
        static const char *const ylabel[3] = {"phase margin (deg)", "gain margins (dB)",
                                              "delay margin (s)"};
        static const int panel_of[4] = {0, 1, 1, 2};
        for (int k = 0; k < 4; k++) {
            for (int i = 1; i < t->ncol; i++) {
                if (strcmp(t->names[i], want[k]) == 0) {
                    int p = panel_of[k];
                    if (panels[p].n == 0) {
                        panels[p] = (cli_panel){ylabel[p], n_curves, 0, 0, 0};
                    }
                    cu[n_curves++] =
                        (cli_curve){t->names[i], t->v,        t->v + i, t->nrow,        stride,
                                    0,           t->nrow < 2, 1,        table_colour(k)};
                    panels[p].n++;
                }
            }
        }
        n_panels = 0;
        for (int p = 0; p < 3; p++) {
            if (panels[p].n > 0) {
                panels[n_panels++] = panels[p];
            }
        }
        c.xlabel = "time (s)";
        c.h = 650;
    } else { /* step, impulse: t, then one column per pair */
        for (int k = 0; k < nc; k++) {
            cu[k] = (cli_curve){t->names[1 + k], t->v, t->v + 1 + k, t->nrow, stride, 0, 0, 0, 0};
        }
        n_curves = nc;
        panels[0] = (cli_panel){strcmp(command, "step") == 0 ? "step response" : "impulse response",
                                0, n_curves, 0, 0};
        c.xlabel = "time (s)";
        c.h = 500;
    }
    c.curves = cu;
    c.panels = panels;
    c.n_panels = n_panels;
    c.notes = M->notes;
    c.n_notes = M->n_notes;
    rc = n_curves > 0 ? cli_chart_write("lti", &c) : CLI_BAD_INPUT;
    if (n_curves == 0) {
        fprintf(stderr, "limber lti: nothing to plot\n");
    }
    free(cu);
    free(labels);
    free(M);
    return rc;
}

int cli_plot_lti_ok(const char *out)
{
    if (!cli_chart_device(out)) {
        fprintf(stderr,
                "limber lti: cannot tell the format of '%s': name it .png, .svg or "
                ".pdf\n",
                out);
        return 0;
    }
    return 1;
}

int cli_plot_lti(const char *command, const char *text, const char *out, const char *lin,
                 const cli_plot_lti_src *src)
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
    rc = draw(command, &t, out, title, src);
    table_free(&t);
    return rc;
}
