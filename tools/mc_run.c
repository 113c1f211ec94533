/*
 * One run of limber mc (docs/montecarlo.md, "The output folder"): the library draws, compiles
 * and simulates it (limber/mc.h); here its rows go to run_<i>.csv, its values at the
 * statistics instants are taken for the summary, and run_<i>.json records what became of it.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "tools/mc.h"
#include "tools/sidecar.h"

/* ---- the sink: the CSV, and the values at the statistics instants ---- */

void mc_free_names(char **names, int n)
{
    for (int i = 0; names && i < n; i++) {
        free(names[i]);
    }
    free(names);
}

static void sink_free(mc_sink *s)
{
    cli_csv_free(&s->csv);
    mc_free_names(s->cols, s->n_values);
    free(s->prev);
    free(s->val);
    free(s->got);
    free(s->mstate);
    free(s->mcol);
    free(s->ecol);
    free(s->eval);
    free(s->egot);
}

/* The column called name; -1 when there is none. */
static int column_of(const mc_sink *s, const char *name)
{
    for (int c = 0; c < s->n_values; c++) {
        if (strcmp(s->cols[c], name) == 0) {
            return c;
        }
    }
    return -1;
}

/* Each metric's and envelope signal's column (validate() has checked that they exist). */
static int resolve(mc_sink *s)
{
    const mc_args *a = s->a;
    s->mstate = calloc((size_t)a->n_metrics + 1, sizeof *s->mstate);
    s->mcol = calloc((size_t)a->n_metrics + 1, sizeof *s->mcol);
    s->ecol = calloc((size_t)a->n_env + 1, sizeof *s->ecol);
    s->eval = calloc((size_t)a->n_env * (size_t)a->n_env_at + 1, sizeof *s->eval);
    s->egot = calloc((size_t)a->n_env_at + 1, 1);
    if (!s->mstate || !s->mcol || !s->ecol || !s->eval || !s->egot) {
        return -1;
    }
    for (int k = 0; k < a->n_metrics; k++) {
        s->mcol[k] = column_of(s, a->metrics[k].signal);
        mc_metric_start(&a->metrics[k], &s->mstate[k]);
    }
    for (int k = 0; k < a->n_env; k++) {
        s->ecol[k] = column_of(s, a->env[k]);
    }
    return 0;
}

/* The CSV's column names: name, or name[1], name[2], ... for a vector. */
static int build_columns(mc_sink *s, int n, const char *const *names, const int *widths)
{
    int c = 0;
    for (int i = 0; i < n; i++) {
        s->n_values += widths[i];
    }
    s->cols = calloc((size_t)s->n_values + 1, sizeof *s->cols);
    s->prev = calloc((size_t)s->n_values + 1, sizeof *s->prev);
    s->val = calloc((size_t)s->n_pts * (size_t)s->n_values + 1, sizeof *s->val);
    s->got = calloc((size_t)s->n_pts, 1);
    if (!s->cols || !s->prev || !s->val || !s->got) {
        return -1;
    }
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < widths[i]; k++, c++) {
            size_t len = strlen(names[i]) + 16;
            s->cols[c] = malloc(len);
            if (!s->cols[c]) {
                return -1;
            }
            if (widths[i] == 1) {
                snprintf(s->cols[c], len, "%s", names[i]);
            } else {
                snprintf(s->cols[c], len, "%s[%d]", names[i], k + 1);
            }
        }
    }
    return 0;
}

static int sink_begin(void *user, int n, const char *const *names, const int *widths)
{
    mc_sink *s = user;
    if (s->file && s->out.begin(s->out.user, n, names, widths) != 0) {
        return -1;
    }
    s->begun = 1;
    if (build_columns(s, n, names, widths) != 0 || resolve(s) != 0) {
        s->oom = 1;
        return -1;
    }
    return 0;
}

static int same_instant(double a, double b)
{
    return fabs(a - b) <= 1e-9 * fmax(1.0, fmax(fabs(a), fabs(b)));
}

/* Each instant at[k] takes the row at that instant, or interpolates linearly between the two
 * rows around it: the columns col[0..n_col-1] (NULL: all n of them) into dst[k * n_col ...]. */
static void sample(const double *at, int n_at, unsigned char *got, double *dst, const int *col,
                   int n_col, double t, const double *v, const mc_sink *s)
{
    for (int k = 0; k < n_at; k++) {
        double *row = dst + (size_t)k * (size_t)n_col;
        double T = at[k];
        if (got[k]) {
            continue;
        }
        if (same_instant(t, T)) {
            for (int j = 0; j < n_col; j++) {
                row[j] = v[col ? col[j] : j];
            }
            got[k] = 1;
        } else if (t > T && s->have_prev && T > s->prev_t) {
            double w = (T - s->prev_t) / (t - s->prev_t);
            for (int j = 0; j < n_col; j++) {
                int c = col ? col[j] : j;
                row[j] = s->prev[c] + w * (v[c] - s->prev[c]);
            }
            got[k] = 1;
        }
    }
}

static int sink_row(void *user, double t, const double *v, int n)
{
    mc_sink *s = user;
    const mc_args *a = s->a;
    if (cli_csv_signal() != 0) {
        s->interrupted = 1; /* SIGINT, SIGTERM or SIGHUP: the campaign stops, this run with it */
        return -1;
    }
    if (s->file && s->out.row(s->out.user, t, v, n) != 0) {
        s->interrupted = cli_csv_signal() != 0;
        return -1;
    }
    sample(s->at, s->n_at, s->got, s->val, NULL, n, t, v, s);
    sample(a->env_at, a->n_env_at, s->egot, s->eval, s->ecol, a->n_env, t, v, s);
    for (int k = 0; k < a->n_metrics; k++) {
        int c = s->mcol[k];
        if (c >= 0) {
            mc_metric_row(&a->metrics[k], &s->mstate[k], t, v[c], s->have_prev, s->prev_t,
                          s->prev[c]);
        }
    }
    memcpy(s->prev, v, (size_t)n * sizeof *v);
    s->prev_t = t;
    s->have_prev = 1;
    return 0;
}

static void sink_init(mc_sink *s, FILE *f, const mc_args *a)
{
    memset(s, 0, sizeof *s);
    s->a = a;
    s->file = f;
    if (f) {
        cli_csv_sink(&s->csv, f, &s->out);
    }
    s->at = a->at;
    s->n_at = a->n_at;
    s->n_pts = a->n_at > 0 ? a->n_at : 1;
}

/* ---- the run ---- */

static void run_fail(mc_outcome *r, int code, const char *msg)
{
    if (r->code == CLI_OK) {
        r->code = code;
        snprintf(r->status, sizeof r->status, "%s", msg);
    }
}

static void run_fail_diag(mc_outcome *r, int code, const lb_diag *d)
{
    char buf[2048];
    lb_diag_format(d, buf, sizeof buf);
    run_fail(r, code, buf);
}

static void run_fail_write(mc_outcome *r, const char *path, int err)
{
    char buf[1200];
    snprintf(buf, sizeof buf, "cannot write '%s': %s", path, strerror(err));
    run_fail(r, CLI_SIM_FAILED, buf);
}

static char *run_path(const char *dir, long i, const char *ext)
{
    size_t len = strlen(dir) + 48;
    char *p = malloc(len);
    if (p) {
        snprintf(p, len, "%s/run_%ld.%s", dir, i, ext);
    }
    return p;
}

/* Simulate into csv_path (NULL: no CSV); the run's errors go into r. */
static void simulate(const lb_system *sys, const mc_args *a, long i, const char *csv_path,
                     mc_sink *s, mc_outcome *r)
{
    lb_sink sink;
    lb_diag d;
    lb_status st;
    FILE *f = csv_path ? fopen(csv_path, "w") : NULL;
    if (csv_path && !f) {
        run_fail_write(r, csv_path, errno);
        return;
    }
    sink_init(s, f, a);
    memset(&sink, 0, sizeof sink);
    sink.user = s;
    sink.begin = sink_begin;
    sink.row = sink_row;
    st = lb_mc_run_simulate(&a->lc, sys, i, &sink, &r->stats, &d);
    if (f) {
        cli_csv_flush(&s->csv); /* the rows still buffered; a failure sets csv.failed */
    }
    r->started = s->begun;
    r->interrupted = s->interrupted;
    if (r->interrupted) {
        run_fail(r, CLI_SIM_FAILED, "interrupted");
    } else if (f && s->csv.failed) {
        run_fail_write(r, csv_path, s->csv.err);
    } else if (s->oom) {
        run_fail(r, CLI_SIM_FAILED, "out of memory");
    } else if (st != LB_OK) {
        run_fail_diag(
            r, st == LB_ERR_SOLVER || st == LB_ERR_ABORTED ? CLI_SIM_FAILED : CLI_BAD_INPUT, &d);
    }
    errno = 0;
    if (f && fclose(f) != 0) {
        run_fail_write(r, csv_path, errno ? errno : EIO);
    }
}

/* Without --stats-at the statistics are the last row's; with it, every instant must lie
 * within the run's rows. */
static void check_points(mc_sink *s, const mc_args *a, mc_outcome *r)
{
    char buf[256];
    if (r->code != CLI_OK) {
        return;
    }
    if (a->n_at == 0) {
        if (s->have_prev) {
            memcpy(s->val, s->prev, (size_t)s->n_values * sizeof *s->val);
            s->got[0] = 1;
        }
        return;
    }
    for (int k = 0; k < a->n_at; k++) {
        if (!s->got[k]) {
            snprintf(buf, sizeof buf,
                     "the --stats-at time %.17g is outside the run's output rows (the last at "
                     "t = %.17g)",
                     a->at[k], s->prev_t);
            run_fail(r, CLI_BAD_INPUT, buf);
            return;
        }
    }
}

static void json_number(FILE *f, double v)
{
    if (isfinite(v)) {
        fprintf(f, "%.17g", v);
    } else {
        fputs("null", f);
    }
}

/* run_<i>.json holds nothing that depends on where or when the run ran (no wall time), so the
 * files of run i are the same from any shard or job count. */
static void json_run(FILE *f, const mc_args *a, long i, const double *params, const mc_outcome *r,
                     const char *csv_name)
{
    fputs("{\n  \"limber_version\": ", f);
    cli_json_string(f, LB_VERSION_STRING);
    fputs(",\n  \"diagram\": ", f);
    cli_json_string(f, a->file);
    fprintf(f, ",\n  \"run\": %ld,\n  \"seed\": %.17g,\n  \"params\": {", i, a->seed + (double)i);
    for (int k = 0; k < a->n_vary; k++) {
        fputs(k ? ", " : "", f);
        cli_json_string(f, a->vary[k].name);
        fputs(": ", f);
        json_number(f, params[k]);
    }
    fputs("},\n  \"status\": ", f);
    cli_json_string(f, r->status);
    fprintf(f, ",\n  \"exit_code\": %d,\n  \"csv\": ", r->code);
    if (r->started) {
        cli_json_string(f, csv_name);
    } else {
        fputs("null", f);
    }
    if (r->compiled) {
        fprintf(f, ",\n  \"model_hash\": \"%016llx\"", r->hash);
    } else {
        fputs(",\n  \"model_hash\": null", f);
    }
    fputs(",\n  \"vary\": {", f);
    for (int k = 0; k < a->n_vary; k++) {
        fputs(k ? ", " : "", f);
        cli_json_string(f, a->vary[k].name);
        fputs(": ", f);
        cli_json_string(f, a->vary[k].text);
    }
    fputs("},\n  \"set\": [", f);
    for (int e = 0, first = 1; e < a->c.edits.n; e++) {
        if (strcmp(a->c.edits.opt[e], "set") == 0) {
            fputs(first ? "" : ", ", f);
            cli_json_string(f, a->c.edits.val[e]);
            first = 0;
        }
    }
    fprintf(f,
            "],\n  \"stats\": {\"steps\": %ld, \"rejected_steps\": %ld, \"rhs_evals\": %ld, "
            "\"events\": %ld, \"output_rows\": %ld}\n}\n",
            r->stats.steps, r->stats.rejected_steps, r->stats.rhs_evals, r->stats.events,
            r->stats.output_rows);
}

static void write_json(const mc_args *a, long i, const double *params, mc_outcome *r)
{
    char *path = run_path(a->dir, i, "json");
    char csv_name[48], *tmp = NULL;
    /* Whole or not at all (tools/sidecar.h): no cut run_<i>.json on a full disk. */
    FILE *f = path ? cli_atomic_open(path, &tmp) : NULL;
    int err;
    snprintf(csv_name, sizeof csv_name, "run_%ld.csv", i);
    if (!f) {
        run_fail_write(r, path ? path : "run_<i>.json", path ? errno : ENOMEM);
        free(path);
        return;
    }
    json_run(f, a, i, params, r, csv_name);
    err = cli_atomic_commit(f, tmp, path);
    if (err != 0) {
        /* The file could not be written whole: the run counts as failed. */
        run_fail_write(r, path, err);
    }
    free(path);
}

static void remove_regular(const char *path)
{
    struct stat sb;
    if (path && stat(path, &sb) == 0 && S_ISREG(sb.st_mode)) {
        remove(path);
    }
}

void mc_outcome_free(mc_outcome *o)
{
    sink_free(&o->s);
    free(o->row);
}

/* The run's row of results: its drawn values, its metrics, its envelope values (nan for a run
 * that failed). A metric or envelope instant the rows cannot give fails the run, as a
 * --stats-at instant does. */
static void finish_row(const mc_args *a, const double *params, mc_outcome *r)
{
    const mc_sink *s = &r->s;
    int w = a->n_vary + a->n_metrics + a->n_env * a->n_env_at;
    double *m, *e;
    char buf[1024];
    r->row = malloc((size_t)w * sizeof *r->row + 1);
    if (!r->row) {
        run_fail(r, CLI_SIM_FAILED, "out of memory");
        return;
    }
    memcpy(r->row, params, (size_t)a->n_vary * sizeof *params);
    m = r->row + a->n_vary;
    e = m + a->n_metrics;
    for (int k = 0; k < a->n_metrics + a->n_env * a->n_env_at; k++) {
        m[k] = NAN;
    }
    if (r->code != CLI_OK || !s->begun) {
        return;
    }
    for (int k = 0; k < a->n_metrics; k++) {
        if (s->mcol[k] < 0 ||
            mc_metric_finish(&a->metrics[k], &s->mstate[k], &m[k], buf, sizeof buf) != 0) {
            if (s->mcol[k] < 0) {
                snprintf(buf, sizeof buf, "metric %s: the run logs no column '%s'",
                         a->metrics[k].name, a->metrics[k].signal);
            }
            run_fail(r, CLI_BAD_INPUT, buf);
            return;
        }
    }
    for (int k = 0; k < a->n_env_at; k++) {
        if (!s->egot[k]) {
            snprintf(buf, sizeof buf,
                     "the envelope instant %.17g is outside the run's output rows (the last at "
                     "t = %.17g)",
                     a->env_at[k], s->prev_t);
            run_fail(r, CLI_BAD_INPUT, buf);
            return;
        }
    }
    for (int j = 0; j < a->n_env; j++) {
        if (s->ecol[j] < 0) {
            snprintf(buf, sizeof buf, "envelope: the run logs no column '%s'", a->env[j]);
            run_fail(r, CLI_BAD_INPUT, buf);
            return;
        }
    }
    memcpy(e, s->eval, (size_t)a->n_env * (size_t)a->n_env_at * sizeof *e);
}

void mc_run_one(const mc_args *a, const lb_system *shared, lb_context *ctx, lb_model *m,
                double *params, long i, mc_outcome *r)
{
    char *csv_path = a->per_run ? run_path(a->dir, i, "csv") : NULL;
    lb_system *sys = NULL;
    lb_diag d;
    memset(r, 0, sizeof *r);
    snprintf(r->status, sizeof r->status, "ok");
    lb_diag_clear(&d);
    if (a->per_run && !csv_path) {
        run_fail(r, CLI_SIM_FAILED, "out of memory");
    }
    if (shared) {
        r->compiled = 1;
        r->hash = lb_system_hash(shared);
        if (r->code == CLI_OK) {
            simulate(shared, a, i, csv_path, &r->s, r);
        }
    } else {
        if (r->code != CLI_OK) {
            lb_mc_campaign_draw(&a->lc, i, params); /* for run_<i>.json */
        } else if (lb_mc_run_compile(&a->lc, ctx, m, i, params, &sys, &d) != LB_OK) {
            run_fail_diag(r, CLI_BAD_INPUT, &d);
        }
        r->compiled_here = sys != NULL;
        if (r->code == CLI_OK) {
            r->compiled = 1;
            r->hash = lb_system_hash(sys);
            simulate(sys, a, i, csv_path, &r->s, r);
        }
        lb_system_destroy(sys);
    }
    if (!r->started && csv_path) {
        remove_regular(csv_path); /* a run that never began leaves no CSV, as limber run */
    }
    check_points(&r->s, a, r);
    finish_row(a, params, r);
    if (a->per_run && !r->interrupted) {
        write_json(a, i, params, r);
    }
    free(csv_path);
}
