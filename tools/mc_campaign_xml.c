/*
 * The XML campaign file of limber mc, read by libxml2 (tools/mc_campaign.h; docs/montecarlo.md);
 * tools/mc_campaign_json.c reads the JSON spelling into the same model.
 *
 * libxml2 nodes carry the line where a start tag ends but no column, so, as the diagram reader
 * does, positions are found in the text itself: an element's is its '<', an attribute's its
 * name, searched from the element's '<'.
 */
#include <errno.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/cli.h"
#include "tools/mc.h"

typedef struct reader {
    const char *file;
    const char *text;
    size_t len;
    int have_err, err_line, err_col;
    char err_msg[512];
} reader;

/* ---- positions ------------------------------------------------------------------------------ */

static size_t line_start(const reader *R, int line)
{
    size_t off = 0;
    for (int l = 1; l < line && off < R->len; off++) {
        l += R->text[off] == '\n';
    }
    return off;
}

static void linecol(const reader *R, size_t off, int *line, int *col)
{
    size_t start = 0;
    *line = 1;
    for (size_t k = 0; k < off && k < R->len; k++) {
        if (R->text[k] == '\n') {
            (*line)++;
            start = k + 1;
        }
    }
    *col = (int)(off - start) + 1;
}

/* The offset of node's '<': the last "<name" that begins at or before the end of its line. */
static size_t node_offset(const reader *R, xmlNodePtr n)
{
    size_t end = line_start(R, (int)xmlGetLineNo(n) + 1), nl = strlen((const char *)n->name);
    for (size_t k = end; k-- > 0;) {
        if (R->text[k] == '<' && k + 1 + nl <= R->len &&
            memcmp(R->text + k + 1, n->name, nl) == 0) {
            return k;
        }
    }
    return 0;
}

static size_t attr_offset(const reader *R, xmlNodePtr n, const char *attr)
{
    size_t from = node_offset(R, n), al = strlen(attr);
    for (size_t k = from; k + al < R->len && R->text[k] != '>'; k++) {
        if ((R->text[k] == ' ' || R->text[k] == '\t' || R->text[k] == '\n' || R->text[k] == '\r') &&
            memcmp(R->text + k + 1, attr, al) == 0 &&
            (R->text[k + 1 + al] == '=' || R->text[k + 1 + al] == ' ')) {
            return k + 1;
        }
    }
    return from;
}

static void where(const reader *R, xmlNodePtr n, const char *attr, char *buf, size_t size)
{
    int line, col;
    linecol(R, attr ? attr_offset(R, n, attr) : node_offset(R, n), &line, &col);
    snprintf(buf, size, "%s:%d:%d", R->file, line, col);
}

static int fail(const reader *R, xmlNodePtr n, const char *attr, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static int fail(const reader *R, xmlNodePtr n, const char *attr, const char *fmt, ...)
{
    char loc[1200];
    va_list ap;
    where(R, n, attr, loc, sizeof loc);
    fprintf(stderr, "%s: error: ", loc);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return CLI_BAD_INPUT;
}

/* ---- values --------------------------------------------------------------------------------- */

/* Only the attributes in allowed (NULL-terminated) may appear on n. */
static int check_attrs(const reader *R, xmlNodePtr n, const char *const *allowed)
{
    for (xmlAttrPtr a = n->properties; a; a = a->next) {
        const char *name = (const char *)a->name, *hint;
        int k, count = 0;
        for (k = 0; allowed[k]; k++) {
            if (strcmp(allowed[k], name) == 0) {
                break;
            }
        }
        if (allowed[k]) {
            continue;
        }
        while (allowed[count]) {
            count++;
        }
        hint = cli_suggest(name, allowed, count);
        if (hint) {
            return fail(R, n, name, "<%s> has no attribute '%s'; did you mean '%s'?", n->name, name,
                        hint);
        }
        return fail(R, n, name, "<%s> has no attribute '%s'", n->name, name);
    }
    return CLI_OK;
}

static char *attr(xmlNodePtr n, const char *name)
{
    return (char *)xmlGetProp(n, (const xmlChar *)name);
}

/* A finite number in attribute name of n into *x; 1 when absent and optional. */
static int number_attr(const reader *R, xmlNodePtr n, const char *name, double *x, int required)
{
    char *s = attr(n, name), *end = NULL;
    int rc = CLI_OK;
    if (!s) {
        return required ? fail(R, n, NULL, "<%s> needs the attribute '%s'", n->name, name) : 1;
    }
    errno = 0;
    *x = strtod(s, &end);
    while (end && (*end == ' ' || *end == '\t')) {
        end++;
    }
    if (end == s || *end != 0 || errno != 0 || !isfinite(*x)) {
        rc = fail(R, n, name, "%s must be a finite number, got '%s'", name, s);
    }
    xmlFree(s);
    return rc;
}

static int whole_attr(const reader *R, xmlNodePtr n, const char *name, double lo, double hi,
                      double *x)
{
    int rc = number_attr(R, n, name, x, 0);
    if (rc == CLI_OK && !(*x >= lo && *x <= hi && *x == floor(*x))) {
        return fail(R, n, name, "%s must be a whole number from %.17g to %.17g, got %.17g", name,
                    lo, hi, *x);
    }
    return rc;
}

/* Numbers separated by spaces or commas. */
static int numbers_attr(const reader *R, xmlNodePtr n, const char *name, double **v, int *count)
{
    char *s = attr(n, name), *p;
    int rc = CLI_OK;
    if (!s) {
        return fail(R, n, NULL, "<%s> needs the attribute '%s'", n->name, name);
    }
    *count = 0;
    for (p = s; rc == CLI_OK;) {
        char *end = NULL;
        double x, *grown;
        while (*p == ' ' || *p == '\t' || *p == '\n' || *p == ',') {
            p++;
        }
        if (!*p) {
            break;
        }
        errno = 0;
        x = strtod(p, &end);
        if (end == p || errno != 0 || !isfinite(x) ||
            !(*end == 0 || *end == ' ' || *end == ',' || *end == '\t' || *end == '\n')) {
            rc = fail(R, n, name, "%s: '%s' is not a list of finite numbers", name, s);
            break;
        }
        grown = realloc(*v, (size_t)(*count + 1) * sizeof *grown);
        if (!grown) {
            rc = fail(R, n, NULL, "out of memory");
            break;
        }
        *v = grown;
        (*v)[(*count)++] = x;
        p = end;
    }
    xmlFree(s);
    return rc;
}

static int string_attr(const reader *R, xmlNodePtr n, const char *name, char **out)
{
    char *s = attr(n, name);
    if (!s) {
        return fail(R, n, NULL, "<%s> needs the attribute '%s'", n->name, name);
    }
    *out = strdup(s);
    xmlFree(s);
    return *out ? CLI_OK : fail(R, n, NULL, "out of memory");
}

/* ---- elements ------------------------------------------------------------------------------- */

/* The numbers of a distribution with fixed arguments: the attributes of names after "name" and
 * "dist", each required, into d->v in that order. */
static int fixed_numbers(const reader *R, xmlNodePtr n, const char *const *names, lb_mc_dist *d)
{
    int k = 0, rc = check_attrs(R, n, names);
    while (names[2 + k]) {
        k++;
    }
    if (rc == CLI_OK) {
        d->v = calloc((size_t)k, sizeof *d->v);
        d->n = k;
        rc = d->v ? CLI_OK : fail(R, n, NULL, "out of memory");
    }
    for (int i = 0; rc == CLI_OK && i < k; i++) {
        rc = number_attr(R, n, names[2 + i], &d->v[i], 1);
    }
    return rc;
}

static int read_vary(const reader *R, xmlNodePtr n, mc_campaign_file *f)
{
    static const char *const kinds[] = {"normal",    "uniform",  "list", "truncnormal",
                                        "lognormal", "discrete", NULL};
    static const char *const a_mu_sigma[] = {"name", "dist", "mu", "sigma", NULL};
    static const char *const a_ab[] = {"name", "dist", "a", "b", NULL};
    static const char *const a_trunc[] = {"name", "dist", "mu", "sigma", "a", "b", NULL};
    static const char *const a_list[] = {"name", "dist", "values", NULL};
    static const char *const a_discrete[] = {"name", "dist", "values", "weights", NULL};
    lb_mc_param *p = mc_campaign_new_vary(f);
    char *kind = NULL, err[512], loc[1200];
    const char *first;
    int rc, bad;
    if (!p) {
        return fail(R, n, NULL, "out of memory");
    }
    rc = string_attr(R, n, "name", &p->name);
    if (rc == CLI_OK && !mc_campaign_is_name(p->name)) {
        rc = fail(R, n, "name", "'%s' is not a parameter name", p->name);
    }
    if (rc == CLI_OK && (first = mc_campaign_dispersed(f, p->name)) != NULL) {
        rc = fail(R, n, "name", "'%s' is dispersed twice (first at %s)", p->name, first);
    }
    if (rc == CLI_OK) {
        rc = string_attr(R, n, "dist", &kind);
    }
    if (rc == CLI_OK && !lb_mc_dist_kind_of(kind, strlen(kind), &p->d.kind)) {
        const char *hint = cli_suggest(kind, kinds, 6);
        rc = fail(R, n, "dist",
                  "unknown distribution '%s'%s%s%s; use normal, uniform, list, "
                  "truncnormal, lognormal or discrete",
                  kind, hint ? " (did you mean '" : "", hint ? hint : "", hint ? "'?)" : "");
    }
    if (rc == CLI_OK) {
        switch (p->d.kind) {
        case LB_MC_DIST_NORMAL:
        case LB_MC_DIST_LOGNORMAL:
            rc = fixed_numbers(R, n, a_mu_sigma, &p->d);
            break;
        case LB_MC_DIST_UNIFORM:
            rc = fixed_numbers(R, n, a_ab, &p->d);
            break;
        case LB_MC_DIST_TRUNCNORMAL:
            rc = fixed_numbers(R, n, a_trunc, &p->d);
            break;
        case LB_MC_DIST_LIST:
            rc = check_attrs(R, n, a_list);
            rc = rc ? rc : numbers_attr(R, n, "values", &p->d.v, &p->d.n);
            break;
        case LB_MC_DIST_DISCRETE: {
            char *w = attr(n, "weights");
            rc = check_attrs(R, n, a_discrete);
            rc = rc ? rc : numbers_attr(R, n, "values", &p->d.v, &p->d.n);
            if (rc == CLI_OK && w) {
                int nw = 0;
                rc = numbers_attr(R, n, "weights", &p->d.w, &nw);
                if (rc == CLI_OK && nw != p->d.n) {
                    rc = fail(R, n, "weights", "%d weights for %d values", nw, p->d.n);
                }
            }
            xmlFree(w);
            break;
        }
        }
        if (rc == CLI_OK && (p->d.n > 0 && !p->d.v)) {
            rc = fail(R, n, NULL, "out of memory");
        }
    }
    if (rc == CLI_OK && (bad = lb_mc_dist_check(&p->d, err, sizeof err)) != 0) {
        rc = fail(R, n, NULL, "%s: %s", p->name, err);
    }
    if (rc == CLI_OK) {
        where(R, n, NULL, loc, sizeof loc);
        if (mc_campaign_vary_done(p, kind, loc) != 0) {
            rc = fail(R, n, NULL, "out of memory");
        }
    }
    xmlFree(kind);
    return rc;
}

/* <correlation names="A B C"> with one <row> of numbers per name. */
static int read_correlation(const reader *R, xmlNodePtr n, mc_campaign_file *f)
{
    static const char *const allowed[] = {"names", NULL};
    char *names = NULL, loc[1200];
    int rc = check_attrs(R, n, allowed), rows = 0;
    if (f->corr_names) {
        return fail(R, n, NULL,
                    "a campaign has one <correlation> (put every correlated "
                    "parameter in it)");
    }
    rc = rc ? rc : string_attr(R, n, "names", &names);
    for (char *tok = rc == CLI_OK ? strtok(names, " \t\n,") : NULL; tok && rc == CLI_OK;
         tok = strtok(NULL, " \t\n,")) {
        char **grown = realloc(f->corr_names, (size_t)(f->n_corr + 1) * sizeof *grown);
        if (!grown) {
            rc = fail(R, n, NULL, "out of memory");
            break;
        }
        f->corr_names = grown;
        for (int k = 0; k < f->n_corr; k++) {
            if (strcmp(f->corr_names[k], tok) == 0) {
                rc = fail(R, n, "names", "'%s' is named twice", tok);
            }
        }
        f->corr_names[f->n_corr] = strdup(tok);
        if (!f->corr_names[f->n_corr++]) {
            rc = fail(R, n, NULL, "out of memory");
        }
    }
    free(names);
    if (rc != CLI_OK) {
        return rc;
    }
    if (f->n_corr < 2 || f->n_corr > LB_MC_CORR_MAX) {
        return fail(R, n, "names", "a correlation needs 2 to %d parameter names, got %d",
                    LB_MC_CORR_MAX, f->n_corr);
    }
    f->corr = calloc((size_t)f->n_corr * (size_t)f->n_corr, sizeof *f->corr);
    if (!f->corr) {
        return fail(R, n, NULL, "out of memory");
    }
    for (xmlNodePtr c = n->children; c && rc == CLI_OK; c = c->next) {
        double *v = NULL;
        int count = 0;
        char *s, *p, *end = NULL;
        if (c->type != XML_ELEMENT_NODE) {
            continue;
        }
        if (strcmp((const char *)c->name, "row") != 0) {
            return fail(R, c, NULL, "<correlation> holds <row> elements, not <%s>", c->name);
        }
        if (rows == f->n_corr) {
            return fail(R, c, NULL, "more rows than the %d names", f->n_corr);
        }
        s = (char *)xmlNodeGetContent(c);
        for (p = s; p && rc == CLI_OK;) {
            double x, *grown;
            while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r' || *p == ',') {
                p++;
            }
            if (!*p) {
                break;
            }
            errno = 0;
            x = strtod(p, &end);
            if (end == p || errno != 0 || !isfinite(x)) {
                rc = fail(R, c, NULL, "'%s' is not a row of numbers", s);
                break;
            }
            grown = realloc(v, (size_t)(count + 1) * sizeof *grown);
            if (!grown) {
                rc = fail(R, c, NULL, "out of memory");
                break;
            }
            v = grown;
            v[count++] = x;
            p = end;
        }
        if (rc == CLI_OK && count != f->n_corr) {
            rc = fail(R, c, NULL, "row %d has %d number%s; the correlation names %d parameters",
                      rows + 1, count, count == 1 ? "" : "s", f->n_corr);
        }
        if (rc == CLI_OK) {
            memcpy(f->corr + (size_t)rows * (size_t)f->n_corr, v, (size_t)count * sizeof *v);
            rows++;
        }
        free(v);
        xmlFree(s);
    }
    if (rc == CLI_OK && rows != f->n_corr) {
        return fail(R, n, NULL, "%d rows for %d names", rows, f->n_corr);
    }
    where(R, n, NULL, loc, sizeof loc);
    f->corr_where = strdup(loc);
    return rc == CLI_OK && !f->corr_where ? fail(R, n, NULL, "out of memory") : rc;
}

static int read_edit(const reader *R, xmlNodePtr n, mc_campaign_file *f, int is_set)
{
    static const char *const set_attrs[] = {"name", "value", NULL};
    static const char *const log_attrs[] = {"signal", "name", NULL};
    char *a = NULL, *b = NULL;
    int rc = check_attrs(R, n, is_set ? set_attrs : log_attrs);
    rc = rc ? rc : string_attr(R, n, is_set ? "name" : "signal", &a);
    if (rc == CLI_OK && is_set) {
        rc = string_attr(R, n, "value", &b);
    } else if (rc == CLI_OK) {
        char *s = attr(n, "name");
        b = s ? strdup(s) : NULL;
        xmlFree(s);
    }
    if (rc == CLI_OK && mc_campaign_add_edit(f, is_set ? "set" : "log", a, b) != 0) {
        rc = fail(R, n, NULL, "out of memory");
    }
    free(a);
    free(b);
    return rc;
}

static int read_simulation(const reader *R, xmlNodePtr n, mc_campaign_file *f)
{
    static const char *const allowed[] = {"start_time",     "stop_time", "solver",   "step",
                                          "rtol",           "atol",      "max_step", "output_step",
                                          "zero_crossings", NULL};
    struct {
        const char *name;
        double *dst;
    } nums[] = {{"start_time", &f->sim.start_time},
                {"stop_time", &f->sim.stop_time},
                {"step", &f->sim.step},
                {"rtol", &f->sim.rtol},
                {"atol", &f->sim.atol},
                {"max_step", &f->sim.max_step},
                {"output_step", &f->sim.output_step}};
    char *zc;
    int rc = check_attrs(R, n, allowed);
    for (size_t k = 0; rc == CLI_OK && k < sizeof nums / sizeof nums[0]; k++) {
        double x;
        int got = number_attr(R, n, nums[k].name, &x, 0);
        if (got == CLI_OK) {
            *nums[k].dst = x;
        } else if (got != 1) {
            rc = got;
        }
    }
    if (rc == CLI_OK && xmlHasProp(n, (const xmlChar *)"solver")) {
        rc = string_attr(R, n, "solver", &f->solver);
        f->sim.solver = f->solver;
    }
    zc = rc == CLI_OK ? attr(n, "zero_crossings") : NULL;
    if (zc) {
        if (strcmp(zc, "on") == 0 || strcmp(zc, "true") == 0) {
            f->sim.zero_crossings = 1;
        } else if (strcmp(zc, "off") == 0 || strcmp(zc, "false") == 0) {
            f->sim.zero_crossings = 0;
        } else {
            rc = fail(R, n, "zero_crossings", "zero_crossings must be on or off, got '%s'", zc);
        }
        xmlFree(zc);
    }
    return rc;
}

/* <metric name="peak" value="max_abs(theta)"/>: as --metric peak=max_abs(theta). */
static int read_metric(const reader *R, xmlNodePtr n, mc_campaign_file *f)
{
    static const char *const allowed[] = {"name", "value", NULL};
    char *name = NULL, *value = NULL, *text = NULL, loc[512];
    mc_metric *grown;
    int rc = check_attrs(R, n, allowed);
    rc = rc ? rc : string_attr(R, n, "name", &name);
    rc = rc ? rc : string_attr(R, n, "value", &value);
    if (rc == CLI_OK) {
        size_t len = strlen(name) + strlen(value) + 2;
        text = malloc(len);
        grown = realloc(f->metrics, (size_t)(f->n_metrics + 1) * sizeof *grown);
        if (!text || !grown) {
            rc = fail(R, n, NULL, "out of memory");
        } else {
            f->metrics = grown;
            snprintf(text, len, "%s=%s", name, value);
            where(R, n, NULL, loc, sizeof loc);
            rc = mc_metric_parse(&f->metrics[f->n_metrics], text, loc);
            f->n_metrics++; /* freed by mc_campaign_free even when it failed */
        }
    }
    free(name);
    free(value);
    free(text);
    return rc;
}

/* <envelope signals="theta q" step="0.05"/>: as --envelope theta,q --envelope-step 0.05. */
static int read_envelope(const reader *R, xmlNodePtr n, mc_campaign_file *f)
{
    static const char *const allowed[] = {"signals", "step", NULL};
    char *list = NULL;
    double x;
    int rc = check_attrs(R, n, allowed), got;
    rc = rc ? rc : string_attr(R, n, "signals", &list);
    for (char *tok = list ? strtok(list, " \t\n,") : NULL; rc == CLI_OK && tok;
         tok = strtok(NULL, " \t\n,")) {
        char **grown = realloc(f->env, (size_t)(f->n_env + 1) * sizeof *grown);
        if (!grown || !(grown[f->n_env] = strdup(tok))) {
            if (grown) {
                f->env = grown;
            }
            rc = fail(R, n, NULL, "out of memory");
            break;
        }
        f->env = grown;
        f->n_env++;
    }
    if (rc == CLI_OK && f->n_env == 0) {
        rc = fail(R, n, "signals", "an envelope needs at least one signal");
    }
    if (rc == CLI_OK && (got = number_attr(R, n, "step", &x, 0)) != 1) {
        rc = got;
        if (rc == CLI_OK && !(x > 0)) {
            rc = fail(R, n, "step", "the envelope step must be positive, got %.17g", x);
        }
        f->env_step = x;
    }
    free(list);
    return rc;
}

static int read_root(const reader *R, xmlNodePtr root, mc_campaign_file *f)
{
    static const char *const allowed[] = {"schema",   "runs",        "seed",    "jobs", "output",
                                          "stats_at", "percentiles", "per_run", NULL};
    static const char *const children[] = {"vary",       "correlation", "set",      "log",
                                           "simulation", "metric",      "envelope", NULL};
    double x;
    char *s;
    int rc, got;
    if (strcmp((const char *)root->name, "campaign") != 0) {
        return fail(R, root, NULL, "a campaign file's root element is <campaign>, not <%s>",
                    root->name);
    }
    rc = check_attrs(R, root, allowed);
    s = rc == CLI_OK ? attr(root, "schema") : NULL;
    if (s && strcmp(s, "1") != 0) {
        rc = fail(R, root, "schema", "unknown campaign schema '%s' (this limber reads 1)", s);
    }
    xmlFree(s);
    if (rc == CLI_OK && (got = whole_attr(R, root, "runs", 1, 1e9, &x)) != 1) {
        rc = got;
        f->runs = (long)x;
    }
    if (rc == CLI_OK && (got = whole_attr(R, root, "seed", 0, 9007199254740992.0, &x)) != 1) {
        rc = got;
        f->seed = x;
    }
    if (rc == CLI_OK && (got = whole_attr(R, root, "jobs", 1, 256, &x)) != 1) {
        rc = got;
        f->jobs = (long)x;
    }
    if (rc == CLI_OK && xmlHasProp(root, (const xmlChar *)"output")) {
        rc = string_attr(R, root, "output", &f->dir);
    }
    if (rc == CLI_OK && xmlHasProp(root, (const xmlChar *)"stats_at")) {
        rc = numbers_attr(R, root, "stats_at", &f->at, &f->n_at);
        if (rc == CLI_OK && f->n_at == 0) {
            rc = fail(R, root, "stats_at", "stats_at needs at least one time");
        }
    }
    if (rc == CLI_OK && xmlHasProp(root, (const xmlChar *)"percentiles")) {
        rc = numbers_attr(R, root, "percentiles", &f->pct, &f->n_pct);
        for (int k = 0; rc == CLI_OK && k < f->n_pct; k++) {
            if (!(f->pct[k] >= 0 && f->pct[k] <= 100)) {
                rc = fail(R, root, "percentiles", "a percentile lies in [0, 100], got %.17g",
                          f->pct[k]);
            }
        }
        if (rc == CLI_OK && f->n_pct == 0) {
            rc = fail(R, root, "percentiles", "percentiles needs at least one number");
        }
    }
    s = rc == CLI_OK ? attr(root, "per_run") : NULL;
    if (s) {
        if (strcmp(s, "on") == 0 || strcmp(s, "off") == 0) {
            f->per_run = s[1] == 'n' ? 1 : 0;
        } else {
            rc = fail(R, root, "per_run", "per_run must be on or off, got '%s'", s);
        }
        xmlFree(s);
    }
    for (xmlNodePtr c = root->children; c && rc == CLI_OK; c = c->next) {
        const char *name = (const char *)c->name, *hint;
        if (c->type == XML_TEXT_NODE) {
            for (const xmlChar *t = c->content; t && *t; t++) {
                if (*t != ' ' && *t != '\t' && *t != '\n' && *t != '\r') {
                    return fail(R, root, NULL, "<campaign> holds elements, not text");
                }
            }
            continue;
        }
        if (c->type != XML_ELEMENT_NODE) {
            continue;
        }
        if (strcmp(name, "vary") == 0) {
            rc = read_vary(R, c, f);
        } else if (strcmp(name, "correlation") == 0) {
            rc = read_correlation(R, c, f);
        } else if (strcmp(name, "set") == 0 || strcmp(name, "log") == 0) {
            rc = read_edit(R, c, f, name[0] == 's');
        } else if (strcmp(name, "simulation") == 0) {
            rc = read_simulation(R, c, f);
        } else if (strcmp(name, "metric") == 0) {
            rc = read_metric(R, c, f);
        } else if (strcmp(name, "envelope") == 0) {
            rc = read_envelope(R, c, f);
        } else {
            hint = cli_suggest(name, children, 7);
            rc = fail(R, c, NULL,
                      "unknown element <%s> in <campaign>%s%s%s; it holds <vary>, "
                      "<correlation>, <set>, <log>, <simulation>, <metric> and "
                      "<envelope>",
                      name, hint ? " (did you mean <" : "", hint ? hint : "", hint ? ">?)" : "");
        }
    }
    return rc;
}

/* libxml2 reports through the parser context's structured-error hook (nothing global). */
static void on_xml_error(void *data, xmlErrorPtr err)
{
    xmlParserCtxtPtr ctxt = data;
    reader *R = ctxt ? ctxt->_private : NULL;
    size_t n;
    if (!R || !err || err->level < XML_ERR_ERROR || R->have_err) {
        return;
    }
    R->have_err = 1;
    R->err_line = err->line;
    R->err_col = err->int2;
    snprintf(R->err_msg, sizeof R->err_msg, "%s", err->message ? err->message : "?");
    n = strlen(R->err_msg);
    while (n > 0 && (R->err_msg[n - 1] == '\n' || R->err_msg[n - 1] == ' ')) {
        R->err_msg[--n] = 0;
    }
}

int mc_campaign_read_xml(const char *path, const char *text, size_t len, mc_campaign_file *f)
{
    const int options = XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING |
                        XML_PARSE_BIG_LINES | XML_PARSE_NOCDATA;
    reader R;
    xmlParserCtxtPtr ctxt;
    xmlDocPtr doc = NULL;
    int rc = CLI_OK;
    memset(&R, 0, sizeof R);
    R.file = path;
    R.text = text;
    R.len = len;
    if (strstr(R.text, "<!DOCTYPE")) {
        int line, col;
        linecol(&R, (size_t)(strstr(R.text, "<!DOCTYPE") - R.text), &line, &col);
        fprintf(stderr, "%s:%d:%d: error: DTDs are not allowed\n", path, line, col);
        return CLI_BAD_INPUT;
    }
    ctxt = xmlNewParserCtxt();
    if (!ctxt) {
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_BAD_INPUT;
    }
    ctxt->_private = &R;
    ctxt->sax->serror = on_xml_error;
    doc = xmlCtxtReadMemory(ctxt, R.text, (int)R.len, path, NULL, options);
    if (R.have_err || !doc) {
        fprintf(stderr, "%s:%d:%d: error: %s\n", path, R.err_line, R.err_col,
                R.have_err ? R.err_msg : "cannot parse the XML");
        rc = CLI_BAD_INPUT;
    } else {
        rc = read_root(&R, xmlDocGetRootElement(doc), f);
    }
    xmlFreeParserCtxt(ctxt);
    xmlFreeDoc(doc);
    return rc;
}
