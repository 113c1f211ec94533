/*
 * What a campaign is, from the command line of limber mc: --vary's distribution text (the
 * library draws it, limber/mc.h), the checks of the names, and a campaign file under the
 * command line (docs/montecarlo.md, "Campaign files": the command line overrides the file).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/mc.h"

/* ---- --vary: a distribution's text ---- */

static int is_name(const char *s, const char *end)
{
    if (s == end || !((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z') || *s == '_')) {
        return 0;
    }
    for (; s < end; s++) {
        if (!((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z') || (*s >= '0' && *s <= '9') ||
              *s == '_')) {
            return 0;
        }
    }
    return 1;
}

static const char *skip_spaces(const char *s)
{
    while (*s == ' ' || *s == '\t') {
        s++;
    }
    return s;
}

/* Parse the comma-separated numbers of [s, end) into p->d.v. */
static int parse_numbers(lb_mc_param *p, const char *s, const char *end)
{
    if (*skip_spaces(s) == ')') {
        return CLI_OK; /* no numbers at all */
    }
    for (;;) {
        const char *comma = memchr(s, ',', (size_t)(end - s));
        const char *stop = comma ? comma : end;
        char buf[64], *tail = NULL;
        size_t len = (size_t)(stop - s);
        int too_long = len >= sizeof buf;
        double x, *grown;
        memcpy(buf, s, too_long ? 0 : len);
        buf[too_long ? 0 : len] = 0;
        errno = 0;
        x = strtod(buf, &tail);
        if (too_long || tail == buf || *skip_spaces(tail) != 0 || errno != 0 || !isfinite(x)) {
            fprintf(stderr, "limber mc: --vary %s: '%.*s' is not a number (in '%s')\n", p->name,
                    (int)len, s, p->text);
            return CLI_BAD_INPUT;
        }
        grown = realloc(p->d.v, (size_t)(p->d.n + 1) * sizeof *grown);
        if (!grown) {
            fprintf(stderr, "limber mc: out of memory\n");
            return CLI_BAD_INPUT;
        }
        p->d.v = grown;
        p->d.v[p->d.n++] = x;
        if (!comma) {
            return CLI_OK;
        }
        s = comma + 1;
    }
}

/* The distribution's name. */
static int find_kind(lb_mc_param *p, const char *s, const char *end)
{
    s = skip_spaces(s);
    while (end > s && (end[-1] == ' ' || end[-1] == '\t')) {
        end--;
    }
    if (lb_mc_dist_kind_of(s, (size_t)(end - s), &p->d.kind)) {
        return CLI_OK;
    }
    fprintf(stderr, "limber mc: --vary %s: unknown distribution '%.*s'; use %s\n", p->name,
            (int)(end - s), s, lb_mc_dist_forms());
    return CLI_BAD_INPUT;
}

/* The numbers make sense for the distribution. */
static int check_vary(const lb_mc_param *p)
{
    char err[512];
    int bad = lb_mc_dist_check(&p->d, err, sizeof err);
    if (bad) {
        fprintf(stderr, "limber mc: --vary %s: %s", p->name, err);
        if (bad == 2 && p->d.kind != LB_MC_DIST_LIST && p->d.kind != LB_MC_DIST_DISCRETE) {
            fprintf(stderr, " in '%s'", p->text);
        }
        fputc('\n', stderr);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

/* NAME=KIND(NUMBER,NUMBER,...), spaces allowed around the numbers. */
int mc_parse_vary(lb_mc_param *p, const char *text)
{
    const char *eq = strchr(text, '='), *open, *close;
    if (!eq || !is_name(text, eq)) {
        fprintf(stderr,
                "limber mc: --vary needs NAME=DIST (for example K=normal(2,0.5)), got '%s'\n",
                text);
        return CLI_BAD_INPUT;
    }
    p->name = strndup(text, (size_t)(eq - text));
    if (!p->name) {
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_BAD_INPUT;
    }
    p->text = eq + 1;
    open = strchr(p->text, '(');
    close = strrchr(p->text, ')');
    if (!open || !close || close < open || *skip_spaces(close + 1) != 0) {
        fprintf(stderr, "limber mc: --vary %s: expected %s, got '%s'\n", p->name,
                lb_mc_dist_forms(), p->text);
        return CLI_BAD_INPUT;
    }
    if (find_kind(p, p->text, open) != CLI_OK || parse_numbers(p, open + 1, close) != CLI_OK) {
        return CLI_BAD_INPUT;
    }
    return check_vary(p);
}

/* A name given twice, or both fixed by --set and drawn by --vary, is a mistake. */
int mc_check_names(const mc_args *a)
{
    for (int k = 0; k < a->n_vary; k++) {
        const char *name = a->vary[k].name;
        size_t len = strlen(name);
        for (int j = 0; j < k; j++) {
            if (strcmp(a->vary[j].name, name) == 0) {
                fprintf(stderr, "limber mc: --vary %s is given twice\n", name);
                return CLI_BAD_INPUT;
            }
        }
        for (int e = 0; e < a->c.edits.n; e++) {
            const char *val = a->c.edits.val[e];
            if (strcmp(a->c.edits.opt[e], "set") == 0 && strncmp(val, name, len) == 0 &&
                val[len] == '=') {
                fprintf(stderr, "limber mc: %s is given by both --set and --vary\n", name);
                return CLI_BAD_INPUT;
            }
        }
    }
    return CLI_OK;
}

/* ---- the campaign file, under the command line ---- */

static int cli_sets(const mc_args *a, const char *name)
{
    size_t len = strlen(name);
    for (int e = 0; e < a->c.edits.n; e++) {
        const char *val = a->c.edits.val[e];
        if (strcmp(a->c.edits.opt[e], "set") == 0 && strncmp(val, name, len) == 0 &&
            val[len] == '=') {
            return 1;
        }
    }
    return 0;
}

static int find_vary(const lb_mc_param *p, int n, const char *name)
{
    for (int k = 0; k < n; k++) {
        if (strcmp(p[k].name, name) == 0) {
            return k;
        }
    }
    return -1;
}

/* The file's --set and --log first, then the command line's (so a --set wins); a file <set> of
 * a name the command line disperses is dropped. */
static int merge_edits(mc_args *a, int n_cli_vary)
{
    const mc_campaign_file *f = &a->cf;
    int n = f->n_edits + a->c.edits.n, m = 0;
    const char **val = malloc((size_t)n * sizeof *val + 1),
               **opt = malloc((size_t)n * sizeof *opt + 1);
    if (!val || !opt) {
        free(val);
        free(opt);
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_BAD_INPUT;
    }
    for (int e = 0; e < f->n_edits; e++) {
        const char *v = f->edit_val[e];
        if (strcmp(f->edit_opt[e], "set") == 0) {
            size_t len = strcspn(v, "=");
            int k, dropped = 0;
            for (k = 0; k < n_cli_vary; k++) {
                dropped |= strlen(a->vary[k].name) == len && strncmp(a->vary[k].name, v, len) == 0;
            }
            for (k = 0; k < f->n_vary; k++) {
                if (f->vary[k].name && strlen(f->vary[k].name) == len &&
                    strncmp(f->vary[k].name, v, len) == 0) {
                    fprintf(stderr, "%s: error: '%s' is both dispersed and fixed by %s\n",
                            f->vary[k].where, f->vary[k].name,
                            f->is_json ? "its \"set\" entry" : "a <set>");
                    free(val);
                    free(opt);
                    return CLI_BAD_INPUT;
                }
            }
            if (dropped) {
                continue;
            }
        }
        val[m] = v;
        opt[m++] = f->edit_opt[e];
    }
    for (int e = 0; e < a->c.edits.n; e++) {
        val[m] = a->c.edits.val[e];
        opt[m++] = a->c.edits.opt[e];
    }
    cli_list_free(&a->c.edits);
    a->c.edits.val = val;
    a->c.edits.opt = opt;
    a->c.edits.n = m;
    return CLI_OK;
}

/* The file's correlated parameters that are still dispersed, by the file or by a --vary of
 * the normal family; a --set drops one (what is left, a principal submatrix of a positive
 * definite matrix, is positive definite). */
static int merge_correlation(mc_args *a)
{
    const mc_campaign_file *f = &a->cf;
    int n = 0, *keep = malloc((size_t)f->n_corr * sizeof *keep + 1);
    char err[512];
    if (!keep) {
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_BAD_INPUT;
    }
    for (int k = 0; k < f->n_corr; k++) {
        int j = find_vary(a->vary, a->n_vary, f->corr_names[k]);
        if (j < 0) {
            continue;
        }
        if (!lb_mc_dist_is_normal_family(a->vary[j].d.kind)) {
            fprintf(stderr,
                    "limber mc: --vary %s: %s is correlated (%s); a correlation mixes normal and "
                    "lognormal parameters only\n",
                    a->vary[j].name, a->vary[j].name, f->corr_where);
            free(keep);
            return CLI_BAD_INPUT;
        }
        keep[n++] = k;
    }
    a->corr.idx = malloc((size_t)n * sizeof *a->corr.idx + 1);
    a->corr.L = malloc((size_t)n * (size_t)n * sizeof *a->corr.L + 1);
    if (!a->corr.idx || !a->corr.L) {
        free(keep);
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_BAD_INPUT;
    }
    for (int r = 0; r < n; r++) {
        a->corr.idx[r] = find_vary(a->vary, a->n_vary, f->corr_names[keep[r]]);
        for (int c = 0; c < n; c++) {
            a->corr.L[r * n + c] = f->corr[keep[r] * f->n_corr + keep[c]];
        }
    }
    free(keep);
    if (n > 0 && lb_mc_corr_factor(n, a->corr.L, a->corr.L, err, sizeof err) != 0) {
        fprintf(stderr, "%s: error: %s\n", f->corr_where, err);
        return CLI_BAD_INPUT;
    }
    a->corr.n = n;
    return CLI_OK;
}

/* Whatever the command line leaves unset comes from the campaign file. */
int mc_merge_campaign(mc_args *a)
{
    mc_campaign_file *f = &a->cf;
    lb_sim_options *s = &a->c.sim;
    int n_cli_vary = a->n_vary, rc;
    a->runs = a->runs ? a->runs : f->runs;
    a->seed = isnan(a->seed) ? f->seed : a->seed;
    a->jobs = a->jobs ? a->jobs : f->jobs;
    a->dir = a->dir ? a->dir : f->dir;
    if (a->n_at == 0 && f->n_at > 0) {
        a->at = malloc((size_t)f->n_at * sizeof *a->at);
        if (!a->at) {
            fprintf(stderr, "limber mc: out of memory\n");
            return CLI_BAD_INPUT;
        }
        memcpy(a->at, f->at, (size_t)f->n_at * sizeof *a->at);
        a->n_at = f->n_at;
    }
#define TAKE(field)                                                                                \
    if (isnan(s->field)) {                                                                         \
        s->field = f->sim.field;                                                                   \
    }
    TAKE(start_time)
    TAKE(stop_time)
    TAKE(step)
    TAKE(rtol)
    TAKE(atol)
    TAKE(max_step)
    TAKE(output_step)
#undef TAKE
    s->solver = s->solver ? s->solver : f->sim.solver;
    s->zero_crossings = s->zero_crossings >= 0 ? s->zero_crossings : f->sim.zero_crossings;
    rc = merge_edits(a, n_cli_vary);
    if (rc != CLI_OK) {
        return rc;
    }
    /* The file's dispersions after the command line's, except those it replaces or fixes. */
    for (int k = 0; k < f->n_vary; k++) {
        lb_mc_param *grown;
        if (find_vary(a->vary, n_cli_vary, f->vary[k].name) >= 0 || cli_sets(a, f->vary[k].name)) {
            continue;
        }
        grown = realloc(a->vary, (size_t)(a->n_vary + 1) * sizeof *grown);
        if (!grown) {
            fprintf(stderr, "limber mc: out of memory\n");
            return CLI_BAD_INPUT;
        }
        a->vary = grown;
        a->vary[a->n_vary++] = f->vary[k];
        memset(&f->vary[k], 0, sizeof f->vary[k]); /* a->vary owns it now */
    }
    /* The file's metrics after the command line's, except those of a name it gives. */
    for (int k = 0; k < f->n_metrics; k++) {
        mc_metric *grown;
        int j;
        for (j = 0; j < a->n_metrics && strcmp(a->metrics[j].name, f->metrics[k].name) != 0; j++) {
        }
        if (j < a->n_metrics) {
            continue;
        }
        grown = realloc(a->metrics, (size_t)(a->n_metrics + 1) * sizeof *grown);
        if (!grown) {
            fprintf(stderr, "limber mc: out of memory\n");
            return CLI_BAD_INPUT;
        }
        a->metrics = grown;
        a->metrics[a->n_metrics++] = f->metrics[k];
        memset(&f->metrics[k], 0, sizeof f->metrics[k]); /* a->metrics owns it now */
    }
    if (a->n_env == 0 && f->n_env > 0) {
        a->env = f->env;
        a->n_env = f->n_env;
        f->env = NULL;
        f->n_env = 0;
    }
    a->env_step = isnan(a->env_step) ? f->env_step : a->env_step;
    if (a->n_pct == 0 && f->n_pct > 0) {
        a->pct = f->pct;
        a->n_pct = f->n_pct;
        f->pct = NULL;
        f->n_pct = 0;
    }
    a->per_run = a->per_run >= 0 ? a->per_run : f->per_run;
    return f->n_corr > 0 ? merge_correlation(a) : CLI_OK;
}

int mc_check_metrics(mc_args *a)
{
    static const double default_pct[] = {5, 50, 95};
    for (int k = 0; k < a->n_metrics; k++) {
        const char *name = a->metrics[k].name;
        int clash = strcmp(name, "run") == 0 || strcmp(name, "exit_code") == 0 ||
                    strcmp(name, "status") == 0;
        for (int j = 0; j < k; j++) {
            clash |= strcmp(a->metrics[j].name, name) == 0;
        }
        for (int j = 0; j < a->n_vary; j++) {
            clash |= strcmp(a->vary[j].name, name) == 0;
        }
        if (clash) {
            fprintf(stderr,
                    "limber mc: metric %s: the name is taken (by another metric, a dispersed "
                    "parameter, or a column of runs_<I>of<K>.csv: run, exit_code, status)\n",
                    name);
            return CLI_BAD_INPUT;
        }
    }
    if (!isnan(a->env_step) && !(a->env_step > 0)) {
        fprintf(stderr, "limber mc: --envelope-step must be positive, got %.17g\n", a->env_step);
        return CLI_BAD_INPUT;
    }
    if (a->n_pct == 0) {
        a->pct = malloc(sizeof default_pct);
        if (!a->pct) {
            fprintf(stderr, "limber mc: out of memory\n");
            return CLI_BAD_INPUT;
        }
        memcpy(a->pct, default_pct, sizeof default_pct);
        a->n_pct = 3;
    }
    a->per_run = a->per_run > 0;
    return CLI_OK;
}
