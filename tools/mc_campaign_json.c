/*
 * The JSON campaign file of limber mc, read by cJSON into the model the XML reader fills
 * (tools/mc_campaign.h; docs/montecarlo.md, "Campaign files"). The spelling follows the JSON
 * diagrams' (docs/format.md): the root element's attributes are the root object's keys, a
 * repeated element keyed by name is an object ("vary": {"K": {...}}, "metrics", "set"), lists
 * of numbers are arrays, "log" is the diagram's array of {"signal", "name"}.
 *
 * cJSON keeps no positions, so the text is first scanned by the diagram reader's json_pos.c,
 * which checks the syntax (and duplicate keys: a parameter dispersed twice is one) and records
 * the line:col of every value by its JSON pointer; as tools/vehicle_read.c does, this file walks
 * the tree building the same pointers, so every error says file:line:col, the message and the
 * pointer.
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/io/io.h"
#include "tools/cli.h"
#include "tools/mc.h"
#include "tools/numfmt.h"

typedef struct jr {
    const char *file;
    lb_jtable t;
    lb_jptr p;
} jr;

/* ---- positions and errors ------------------------------------------------------------------ */

static void locate(const jr *R, int at_value, int *line, int *col)
{
    const lb_jpos *pos = lb__json_find(&R->t, R->p.s);
    *line = pos ? (at_value ? pos->vline : pos->line) : 0;
    *col = pos ? (at_value ? pos->vcol : pos->col) : 0;
}

/* "file:line:col" of the current pointer's key (at_value 0) or value. */
static void where(const jr *R, int at_value, char *buf, size_t size)
{
    int line, col;
    locate(R, at_value, &line, &col);
    snprintf(buf, size, "%s:%d:%d", R->file, line, col);
}

static int fail(const jr *R, int at_value, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* An error at the current pointer, printed as the diagram reader's are. */
static int fail(const jr *R, int at_value, const char *fmt, ...)
{
    lb_diag d;
    va_list ap;
    lb_diag_clear(&d);
    d.status = LB_ERR_MODEL;
    snprintf(d.file, sizeof d.file, "%s", R->file);
    locate(R, at_value, &d.line, &d.col);
    snprintf(d.pointer, sizeof d.pointer, "%s", R->p.s ? R->p.s : "");
    va_start(ap, fmt);
    vsnprintf(d.message, sizeof d.message, fmt, ap);
    va_end(ap);
    cli_print_diag(&d);
    return CLI_BAD_INPUT;
}

static int nomem(void)
{
    fprintf(stderr, "limber mc: out of memory\n");
    return CLI_BAD_INPUT;
}

static int push(jr *R, const char *key)
{
    return lb__jptr_push_key(&R->p, key) ? CLI_OK : nomem();
}

static int push_index(jr *R, int i)
{
    return lb__jptr_push_index(&R->p, i) ? CLI_OK : nomem();
}

/* ---- values (each at the current pointer) ------------------------------------------------------ */

/* Every member of obj (what: "the campaign", "vary 'K'") is one of keys (NULL-ended). */
static int check_keys(jr *R, const cJSON *obj, const char *what, const char *const *keys)
{
    const cJSON *m;
    if (!cJSON_IsObject(obj)) {
        return fail(R, 1, "%s must be an object", what);
    }
    cJSON_ArrayForEach(m, obj)
    {
        int n = 0, known = 0;
        while (keys[n]) {
            known |= strcmp(keys[n], m->string) == 0;
            n++;
        }
        if (!known) {
            const char *hint = cli_suggest(m->string, keys, n);
            int rc = push(R, m->string);
            return rc ? rc
                      : fail(R, 0, "unknown key '%s' in %s%s%s%s", m->string, what,
                             hint ? "; did you mean '" : "", hint ? hint : "", hint ? "'?" : "");
        }
    }
    return CLI_OK;
}

static int finite_number(jr *R, const cJSON *v, const char *name, double *x)
{
    if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble)) {
        return fail(R, 1, "'%s' must be a finite number", name);
    }
    *x = v->valuedouble;
    return CLI_OK;
}

static int whole_number(jr *R, const cJSON *v, const char *name, double lo, double hi, double *x)
{
    int rc = finite_number(R, v, name, x);
    if (rc == CLI_OK && !(*x >= lo && *x <= hi && *x == floor(*x))) {
        return fail(R, 1, "%s must be a whole number from %.17g to %.17g, got %.17g", name, lo, hi,
                    *x);
    }
    return rc;
}

/* An array of finite numbers (or one number) into *v, *count. */
static int numbers(jr *R, const cJSON *v, const char *name, double **out, int *count)
{
    const cJSON *x;
    int k = 0, rc = CLI_OK;
    *count = 0;
    if (cJSON_IsNumber(v)) {
        *out = malloc(sizeof **out);
        if (!*out) {
            return nomem();
        }
        *count = 1;
        return finite_number(R, v, name, *out);
    }
    if (!cJSON_IsArray(v)) {
        return fail(R, 1, "'%s' must be an array of numbers", name);
    }
    *out = malloc((size_t)cJSON_GetArraySize(v) * sizeof **out + 1);
    if (!*out) {
        return nomem();
    }
    cJSON_ArrayForEach(x, v)
    {
        size_t saved = R->p.len;
        rc = push_index(R, k);
        if (rc == CLI_OK && (!cJSON_IsNumber(x) || !isfinite(x->valuedouble))) {
            rc = fail(R, 1, "'%s' must be an array of finite numbers", name);
        }
        lb__jptr_pop(&R->p, saved);
        if (rc != CLI_OK) {
            return rc;
        }
        (*out)[k++] = x->valuedouble;
    }
    *count = k;
    return CLI_OK;
}

/* "on"/"off" or true/false into *flag. */
static int on_off(jr *R, const cJSON *v, const char *name, int *flag)
{
    if (cJSON_IsBool(v)) {
        *flag = cJSON_IsTrue(v);
        return CLI_OK;
    }
    if (cJSON_IsString(v) &&
        (strcmp(v->valuestring, "on") == 0 || strcmp(v->valuestring, "off") == 0)) {
        *flag = v->valuestring[1] == 'n';
        return CLI_OK;
    }
    return fail(R, 1, "%s must be \"on\", \"off\", true or false", name);
}

static int string(jr *R, const cJSON *v, const char *name, char **out)
{
    if (!cJSON_IsString(v) || v->valuestring[0] == 0) {
        return fail(R, 1, "'%s' must be a non-empty string", name);
    }
    *out = strdup(v->valuestring);
    return *out ? CLI_OK : nomem();
}

/* Strings (an array of them, or one string of names separated by blanks or commas) into names. */
static int names(jr *R, const cJSON *v, const char *name, char ***out, int *n)
{
    const cJSON *x;
    int k = 0;
    if (cJSON_IsString(v)) {
        char *copy = strdup(v->valuestring);
        int rc = copy ? CLI_OK : nomem();
        for (char *tok = copy ? strtok(copy, " \t\n,") : NULL; rc == CLI_OK && tok;
             tok = strtok(NULL, " \t\n,")) {
            rc = mc_campaign_add_name(out, n, tok) == 0 ? CLI_OK : nomem();
        }
        free(copy);
        return rc;
    }
    if (!cJSON_IsArray(v)) {
        return fail(R, 1, "'%s' must be an array of strings", name);
    }
    cJSON_ArrayForEach(x, v)
    {
        size_t saved = R->p.len;
        int rc = push_index(R, k++);
        if (rc == CLI_OK && (!cJSON_IsString(x) || x->valuestring[0] == 0)) {
            rc = fail(R, 1, "'%s' must be an array of non-empty strings", name);
        }
        if (rc == CLI_OK && mc_campaign_add_name(out, n, x->valuestring) != 0) {
            rc = nomem();
        }
        lb__jptr_pop(&R->p, saved);
        if (rc != CLI_OK) {
            return rc;
        }
    }
    return CLI_OK;
}

/* A value as the XML's attribute text would hold it: a number's shortest exact text, a string
 * itself, true/false as 1/0 (as a diagram's parameter value, docs/format.md). */
static int value_text(jr *R, const cJSON *v, char *buf, size_t size)
{
    if (cJSON_IsNumber(v) && isfinite(v->valuedouble) && size >= CLI_NUM_MAX) {
        cli_num_format(buf, v->valuedouble);
    } else if (cJSON_IsString(v) && v->valuestring[0] != 0 && strlen(v->valuestring) < size) {
        snprintf(buf, size, "%s", v->valuestring);
    } else if (cJSON_IsBool(v)) {
        snprintf(buf, size, "%s", cJSON_IsTrue(v) ? "1" : "0");
    } else {
        return fail(R, 1, "a value must be a finite number, a non-empty string or a boolean");
    }
    return CLI_OK;
}

/* ---- members of the root ----------------------------------------------------------------------- */

/* "K": {"dist": "normal", "mu": 1, "sigma": 0.2}, at the pointer /vary/K. */
static int read_vary(jr *R, const cJSON *m, mc_campaign_file *f)
{
    static const char *const kinds[] = {"normal",    "uniform",  "list", "truncnormal",
                                        "lognormal", "discrete", NULL};
    static const char *const a_mu_sigma[] = {"dist", "mu", "sigma", NULL};
    static const char *const a_ab[] = {"dist", "a", "b", NULL};
    static const char *const a_trunc[] = {"dist", "mu", "sigma", "a", "b", NULL};
    static const char *const a_list[] = {"dist", "values", NULL};
    static const char *const a_discrete[] = {"dist", "values", "weights", NULL};
    static const char *const a_all[] = {"dist", "mu", "sigma", "a", "b", "values", "weights", NULL};
    const char *const *keys = a_all;
    lb_mc_param *p = mc_campaign_new_vary(f);
    const cJSON *dist;
    char what[300], err[512], loc[1200];
    size_t saved = R->p.len;
    int rc;
    if (!p) {
        return nomem();
    }
    if (!mc_campaign_is_name(m->string)) {
        return fail(R, 0, "'%s' is not a parameter name", m->string);
    }
    p->name = strdup(m->string);
    if (!p->name) {
        return nomem();
    }
    snprintf(what, sizeof what, "vary '%s'", p->name);
    rc = check_keys(R, m, what, a_all);
    dist = rc == CLI_OK ? cJSON_GetObjectItemCaseSensitive(m, "dist") : NULL;
    if (rc == CLI_OK && !dist) {
        rc = fail(R, 1, "%s needs the key 'dist'", what);
    }
    rc = rc ? rc : push(R, "dist");
    if (rc == CLI_OK && !cJSON_IsString(dist)) {
        rc = fail(R, 1,
                  "'dist' must be a string: normal, uniform, list, truncnormal, lognormal "
                  "or discrete");
    }
    if (rc == CLI_OK &&
        !lb_mc_dist_kind_of(dist->valuestring, strlen(dist->valuestring), &p->d.kind)) {
        const char *hint = cli_suggest(dist->valuestring, kinds, 6);
        rc = fail(R, 1,
                  "unknown distribution '%s'%s%s%s; use normal, uniform, list, "
                  "truncnormal, lognormal or discrete",
                  dist->valuestring, hint ? " (did you mean '" : "", hint ? hint : "",
                  hint ? "'?)" : "");
    }
    lb__jptr_pop(&R->p, saved);
    if (rc == CLI_OK) {
        switch (p->d.kind) {
        case LB_MC_DIST_NORMAL:
        case LB_MC_DIST_LOGNORMAL:
            keys = a_mu_sigma;
            break;
        case LB_MC_DIST_UNIFORM:
            keys = a_ab;
            break;
        case LB_MC_DIST_TRUNCNORMAL:
            keys = a_trunc;
            break;
        case LB_MC_DIST_LIST:
            keys = a_list;
            break;
        case LB_MC_DIST_DISCRETE:
            keys = a_discrete;
            break;
        }
        rc = check_keys(R, m, what, keys);
    }
    if (rc == CLI_OK && (p->d.kind == LB_MC_DIST_LIST || p->d.kind == LB_MC_DIST_DISCRETE)) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(m, "values"),
                    *w = cJSON_GetObjectItemCaseSensitive(m, "weights");
        if (!v) {
            return fail(R, 1, "%s needs the key 'values'", what);
        }
        rc = push(R, "values");
        rc = rc ? rc : numbers(R, v, "values", &p->d.v, &p->d.n);
        lb__jptr_pop(&R->p, saved);
        if (rc == CLI_OK && w) {
            int nw = 0;
            rc = push(R, "weights");
            rc = rc ? rc : numbers(R, w, "weights", &p->d.w, &nw);
            if (rc == CLI_OK && nw != p->d.n) {
                rc = fail(R, 1, "%d weights for %d values", nw, p->d.n);
            }
            lb__jptr_pop(&R->p, saved);
        }
    } else if (rc == CLI_OK) {
        int k = 0;
        while (keys[1 + k]) {
            k++;
        }
        p->d.v = calloc((size_t)k, sizeof *p->d.v);
        p->d.n = k;
        if (!p->d.v) {
            return nomem();
        }
        for (int i = 0; rc == CLI_OK && i < k; i++) {
            const cJSON *x = cJSON_GetObjectItemCaseSensitive(m, keys[1 + i]);
            if (!x) {
                return fail(R, 1, "%s needs the key '%s'", what, keys[1 + i]);
            }
            rc = push(R, keys[1 + i]);
            rc = rc ? rc : finite_number(R, x, keys[1 + i], &p->d.v[i]);
            lb__jptr_pop(&R->p, saved);
        }
    }
    if (rc == CLI_OK && lb_mc_dist_check(&p->d, err, sizeof err) != 0) {
        rc = fail(R, 0, "%s: %s", p->name, err);
    }
    if (rc == CLI_OK) {
        where(R, 0, loc, sizeof loc);
        rc = mc_campaign_vary_done(p, dist->valuestring, loc) == 0 ? CLI_OK : nomem();
    }
    return rc;
}

/* "correlation": {"names": ["A", "B"], "rows": [[1, 0.5], [0.5, 1]]} */
static int read_correlation(jr *R, const cJSON *v, mc_campaign_file *f)
{
    static const char *const keys[] = {"names", "rows", NULL};
    const cJSON *nm, *rows, *row;
    size_t saved = R->p.len;
    char loc[1200];
    int rc = check_keys(R, v, "the correlation", keys), r = 0;
    nm = cJSON_GetObjectItemCaseSensitive(v, "names");
    rows = cJSON_GetObjectItemCaseSensitive(v, "rows");
    if (rc == CLI_OK && (!nm || !rows)) {
        return fail(R, 1, "the correlation needs the keys 'names' and 'rows'");
    }
    rc = rc ? rc : push(R, "names");
    rc = rc ? rc : names(R, nm, "names", &f->corr_names, &f->n_corr);
    for (int k = 0; rc == CLI_OK && k < f->n_corr; k++) {
        for (int j = 0; j < k; j++) {
            if (strcmp(f->corr_names[j], f->corr_names[k]) == 0) {
                return fail(R, 1, "'%s' is named twice", f->corr_names[k]);
            }
        }
    }
    if (rc == CLI_OK && (f->n_corr < 2 || f->n_corr > LB_MC_CORR_MAX)) {
        return fail(R, 1, "a correlation needs 2 to %d parameter names, got %d", LB_MC_CORR_MAX,
                    f->n_corr);
    }
    lb__jptr_pop(&R->p, saved);
    if (rc != CLI_OK) {
        return rc;
    }
    rc = push(R, "rows");
    if (rc == CLI_OK && !cJSON_IsArray(rows)) {
        rc = fail(R, 1, "'rows' must be an array of rows, one array of numbers per name");
    }
    f->corr = rc == CLI_OK ? calloc((size_t)f->n_corr * (size_t)f->n_corr, sizeof *f->corr) : NULL;
    if (rc == CLI_OK && !f->corr) {
        return nomem();
    }
    for (row = rc == CLI_OK ? rows->child : NULL; row && rc == CLI_OK; row = row->next) {
        size_t at = R->p.len;
        double *x = NULL;
        int count = 0;
        rc = push_index(R, r);
        if (rc == CLI_OK && r == f->n_corr) {
            rc = fail(R, 1, "more rows than the %d names", f->n_corr);
        }
        rc = rc ? rc : numbers(R, row, "a row", &x, &count);
        if (rc == CLI_OK && count != f->n_corr) {
            rc = fail(R, 1, "row %d has %d number%s; the correlation names %d parameters", r + 1,
                      count, count == 1 ? "" : "s", f->n_corr);
        }
        if (rc == CLI_OK) {
            memcpy(f->corr + (size_t)r * (size_t)f->n_corr, x, (size_t)count * sizeof *x);
            r++;
        }
        free(x);
        lb__jptr_pop(&R->p, at);
    }
    if (rc == CLI_OK && r != f->n_corr) {
        rc = fail(R, 1, "%d rows for %d names", r, f->n_corr);
    }
    lb__jptr_pop(&R->p, saved);
    if (rc == CLI_OK) {
        where(R, 0, loc, sizeof loc);
        f->corr_where = strdup(loc);
        rc = f->corr_where ? CLI_OK : nomem();
    }
    return rc;
}

/* "set": {"M": 2, "K": "2*a"}: as --set M=2 --set K=2*a, in order. */
static int read_set(jr *R, const cJSON *v, mc_campaign_file *f)
{
    const cJSON *m;
    int rc = cJSON_IsObject(v) ? CLI_OK : fail(R, 1, "'set' must be an object: {\"NAME\": value}");
    for (m = rc == CLI_OK ? v->child : NULL; m; m = m->next) {
        size_t saved = R->p.len;
        char text[4096];
        rc = push(R, m->string);
        if (rc == CLI_OK && !mc_campaign_is_name(m->string)) {
            rc = fail(R, 0, "'%s' is not a parameter name", m->string);
        }
        rc = rc ? rc : value_text(R, m, text, sizeof text);
        if (rc == CLI_OK && mc_campaign_add_edit(f, "set", m->string, text) != 0) {
            rc = nomem();
        }
        lb__jptr_pop(&R->p, saved);
        if (rc != CLI_OK) {
            return rc;
        }
    }
    return rc;
}

/* "log": [{"signal": "plant.y", "name": "y"}]: the diagram's spelling, as --log. */
static int read_log(jr *R, const cJSON *v, mc_campaign_file *f)
{
    static const char *const keys[] = {"signal", "name", NULL};
    const cJSON *e;
    int k = 0, rc = cJSON_IsArray(v) ? CLI_OK
                                     : fail(R, 1,
                                            "'log' must be an array of "
                                            "{\"signal\": ..., \"name\": ...}");
    for (e = rc == CLI_OK ? v->child : NULL; e && rc == CLI_OK; e = e->next) {
        size_t saved = R->p.len;
        const cJSON *sig, *name;
        char *s = NULL, *n = NULL;
        rc = push_index(R, k++);
        rc = rc ? rc : check_keys(R, e, "a log entry", keys);
        sig = cJSON_GetObjectItemCaseSensitive(e, "signal");
        name = cJSON_GetObjectItemCaseSensitive(e, "name");
        if (rc == CLI_OK && !sig) {
            rc = fail(R, 1, "a log entry needs a 'signal' key");
        }
        if (rc == CLI_OK) {
            size_t at = R->p.len;
            rc = push(R, "signal");
            rc = rc ? rc : string(R, sig, "signal", &s);
            lb__jptr_pop(&R->p, at);
            if (rc == CLI_OK && name) {
                rc = push(R, "name");
                rc = rc ? rc : string(R, name, "name", &n);
                lb__jptr_pop(&R->p, at);
            }
        }
        if (rc == CLI_OK && mc_campaign_add_edit(f, "log", s, n) != 0) {
            rc = nomem();
        }
        free(s);
        free(n);
        lb__jptr_pop(&R->p, saved);
    }
    return rc;
}

static int read_simulation(jr *R, const cJSON *v, mc_campaign_file *f)
{
    static const char *const keys[] = {"start_time",     "stop_time", "solver",   "step",
                                       "rtol",           "atol",      "max_step", "output_step",
                                       "zero_crossings", NULL};
    double *dst[] = {&f->sim.start_time, &f->sim.stop_time,  NULL,
                     &f->sim.step,       &f->sim.rtol,       &f->sim.atol,
                     &f->sim.max_step,   &f->sim.output_step};
    int rc = check_keys(R, v, "the simulation settings", keys);
    const cJSON *m;
    for (m = rc == CLI_OK ? v->child : NULL; m; m = m->next) {
        size_t saved = R->p.len;
        int k = 0;
        while (strcmp(keys[k], m->string) != 0) {
            k++;
        }
        rc = push(R, m->string);
        if (rc == CLI_OK && strcmp(m->string, "solver") == 0) {
            rc = string(R, m, "solver", &f->solver);
            f->sim.solver = f->solver;
        } else if (rc == CLI_OK && strcmp(m->string, "zero_crossings") == 0) {
            rc = on_off(R, m, "zero_crossings", &f->sim.zero_crossings);
        } else if (rc == CLI_OK) {
            rc = finite_number(R, m, m->string, dst[k]);
        }
        lb__jptr_pop(&R->p, saved);
        if (rc != CLI_OK) {
            return rc;
        }
    }
    return rc;
}

/* "metrics": {"peak": "max_abs(theta)"}: as --metric peak=max_abs(theta), in order. */
static int read_metrics(jr *R, const cJSON *v, mc_campaign_file *f)
{
    const cJSON *m;
    int rc = cJSON_IsObject(v)
                 ? CLI_OK
                 : fail(R, 1, "'metrics' must be an object: {\"NAME\": \"KIND(...)\"}");
    for (m = rc == CLI_OK ? v->child : NULL; m; m = m->next) {
        size_t saved = R->p.len, len;
        char loc[1200], *text;
        mc_metric *grown;
        rc = push(R, m->string);
        if (rc == CLI_OK && (!cJSON_IsString(m) || m->valuestring[0] == 0)) {
            rc = fail(R, 1, "metric %s must be a string such as \"max_abs(theta)\"", m->string);
        }
        if (rc == CLI_OK) {
            len = strlen(m->string) + strlen(m->valuestring) + 2;
            text = malloc(len);
            grown = realloc(f->metrics, (size_t)(f->n_metrics + 1) * sizeof *grown);
            if (grown) {
                f->metrics = grown;
            }
            if (!text || !grown) {
                free(text);
                return nomem();
            }
            snprintf(text, len, "%s=%s", m->string, m->valuestring);
            where(R, 0, loc, sizeof loc);
            rc = mc_metric_parse(&f->metrics[f->n_metrics], text, loc);
            f->n_metrics++; /* freed by mc_campaign_free even when it failed */
            free(text);
        }
        lb__jptr_pop(&R->p, saved);
        if (rc != CLI_OK) {
            return rc;
        }
    }
    return rc;
}

/* "envelope": {"signals": ["theta", "q"], "step": 0.05} */
static int read_envelope(jr *R, const cJSON *v, mc_campaign_file *f)
{
    static const char *const keys[] = {"signals", "step", NULL};
    const cJSON *sig, *step;
    size_t saved = R->p.len;
    int rc = check_keys(R, v, "the envelope", keys);
    sig = cJSON_GetObjectItemCaseSensitive(v, "signals");
    step = cJSON_GetObjectItemCaseSensitive(v, "step");
    if (rc == CLI_OK && !sig) {
        return fail(R, 1, "the envelope needs the key 'signals'");
    }
    rc = rc ? rc : push(R, "signals");
    rc = rc ? rc : names(R, sig, "signals", &f->env, &f->n_env);
    if (rc == CLI_OK && f->n_env == 0) {
        rc = fail(R, 1, "an envelope needs at least one signal");
    }
    lb__jptr_pop(&R->p, saved);
    if (rc == CLI_OK && step) {
        rc = push(R, "step");
        rc = rc ? rc : finite_number(R, step, "step", &f->env_step);
        if (rc == CLI_OK && !(f->env_step > 0)) {
            rc = fail(R, 1, "the envelope step must be positive, got %.17g", f->env_step);
        }
        lb__jptr_pop(&R->p, saved);
    }
    return rc;
}

static int read_member(jr *R, const cJSON *m, mc_campaign_file *f)
{
    const char *k = m->string;
    double x;
    int rc = CLI_OK;
    if (strcmp(k, "schema") == 0) {
        if (!cJSON_IsNumber(m) || m->valuedouble != 1) {
            rc = fail(R, 1, "unknown campaign schema (this limber reads 1)");
        }
    } else if (strcmp(k, "runs") == 0) {
        rc = whole_number(R, m, "runs", 1, 1e9, &x);
        f->runs = (long)x;
    } else if (strcmp(k, "seed") == 0) {
        rc = whole_number(R, m, "seed", 0, 9007199254740992.0, &f->seed);
    } else if (strcmp(k, "jobs") == 0) {
        rc = whole_number(R, m, "jobs", 1, 256, &x);
        f->jobs = (long)x;
    } else if (strcmp(k, "output") == 0) {
        rc = string(R, m, "output", &f->dir);
    } else if (strcmp(k, "stats_at") == 0) {
        rc = numbers(R, m, "stats_at", &f->at, &f->n_at);
        if (rc == CLI_OK && f->n_at == 0) {
            rc = fail(R, 1, "stats_at needs at least one time");
        }
    } else if (strcmp(k, "percentiles") == 0) {
        rc = numbers(R, m, "percentiles", &f->pct, &f->n_pct);
        for (int j = 0; rc == CLI_OK && j < f->n_pct; j++) {
            if (!(f->pct[j] >= 0 && f->pct[j] <= 100)) {
                rc = fail(R, 1, "a percentile lies in [0, 100], got %.17g", f->pct[j]);
            }
        }
        if (rc == CLI_OK && f->n_pct == 0) {
            rc = fail(R, 1, "percentiles needs at least one number");
        }
    } else if (strcmp(k, "per_run") == 0) {
        rc = on_off(R, m, "per_run", &f->per_run);
    } else if (strcmp(k, "vary") == 0) {
        const cJSON *e;
        if (!cJSON_IsObject(m)) {
            return fail(R, 1, "'vary' must be an object: {\"NAME\": {\"dist\": ...}}");
        }
        cJSON_ArrayForEach(e, m)
        {
            size_t saved = R->p.len;
            rc = push(R, e->string);
            rc = rc ? rc : read_vary(R, e, f);
            lb__jptr_pop(&R->p, saved);
            if (rc != CLI_OK) {
                break;
            }
        }
    } else if (strcmp(k, "correlation") == 0) {
        rc = read_correlation(R, m, f);
    } else if (strcmp(k, "set") == 0) {
        rc = read_set(R, m, f);
    } else if (strcmp(k, "log") == 0) {
        rc = read_log(R, m, f);
    } else if (strcmp(k, "simulation") == 0) {
        rc = read_simulation(R, m, f);
    } else if (strcmp(k, "metrics") == 0) {
        rc = read_metrics(R, m, f);
    } else {
        rc = read_envelope(R, m, f);
    }
    return rc;
}

static int read_root(jr *R, const cJSON *root, mc_campaign_file *f)
{
    static const char *const keys[] = {
        "schema", "runs",        "seed", "jobs", "output",     "stats_at", "percentiles", "per_run",
        "vary",   "correlation", "set",  "log",  "simulation", "metrics",  "envelope",    NULL};
    const cJSON *m;
    int rc;
    if (!cJSON_IsObject(root)) {
        return fail(R, 1, "a campaign file's root is an object {\"runs\": ..., \"vary\": ...}");
    }
    rc = check_keys(R, root, "the campaign", keys);
    for (m = rc == CLI_OK ? root->child : NULL; m; m = m->next) {
        size_t saved = R->p.len;
        rc = push(R, m->string);
        rc = rc ? rc : read_member(R, m, f);
        lb__jptr_pop(&R->p, saved);
        if (rc != CLI_OK) {
            break;
        }
    }
    return rc;
}

int mc_campaign_read_json(const char *path, const char *text, size_t len, mc_campaign_file *f)
{
    jr R;
    lb_diag d;
    cJSON *root = NULL;
    int rc = CLI_OK;
    memset(&R, 0, sizeof R);
    R.file = path;
    if (lb__json_scan(NULL, text, len, path, &R.t, &d) != LB_OK) {
        cli_print_diag(&d);
        rc = CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        root = cJSON_ParseWithLength(text, len);
        rc = root ? CLI_OK : nomem();
    }
    if (rc == CLI_OK) {
        rc = lb__jptr_init(&R.p, NULL) ? CLI_OK : nomem();
    }
    rc = rc ? rc : read_root(&R, root, f);
    cJSON_Delete(root);
    lb__jptr_free(&R.p);
    lb__json_table_free(&R.t);
    return rc;
}
