/*
 * The journal of a shard of limber mc (docs/montecarlo.md, "Interrupted campaigns"):
 * DIR/journal_<I>of<K>.txt gets one line per finished run, appended by a single write(2), so a
 * run is committed whole or not at all (a line cut by a crash has no newline and is dropped
 * when read back). The line holds everything the shard's results need from that run: its exit
 * code, its values at the statistics instants, its row (drawn values, metrics, envelope
 * values) and its status, the numbers in C99's %a (hexadecimal, exact). --resume reads the
 * journal back into the results and runs only the runs it lacks, so an interrupted campaign
 * completed by --resume writes the files one uninterrupted campaign would have.
 *
 * After the first line, "S" lines say how the report is made (the percentiles, the metrics'
 * names and definitions, the envelope's signals and instants), so that limber mc-merge can
 * rebuild the metrics and envelopes of a split campaign from its shards' journals
 * (mc_journal_load): their percentiles need every run's value, which only the journals hold.
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tools/mc.h"

/* The campaign a journal belongs to: a resumed campaign must be the same one. */
static char *header(const mc_args *a, int width, int n_pts)
{
    size_t len = 256;
    char *h;
    for (int k = 0; k < a->n_vary; k++) {
        len += strlen(a->vary[k].name) + strlen(a->vary[k].text) + 4;
    }
    for (int k = 0; k < a->n_metrics; k++) {
        len += strlen(a->metrics[k].name) + strlen(a->metrics[k].text) + 4;
    }
    h = malloc(len);
    if (h) {
        size_t at = (size_t)snprintf(h, len,
                                     "limber-mc-journal 1 runs=%ld seed=%.17g shard=%ld/%ld "
                                     "width=%d points=%d",
                                     a->runs, a->seed, a->shard, a->n_shards, width, n_pts);
        for (int k = 0; k < a->n_vary; k++) {
            at += (size_t)snprintf(h + at, len - at, " %s=%s", a->vary[k].name, a->vary[k].text);
        }
        for (int k = 0; k < a->n_metrics; k++) {
            at += (size_t)snprintf(h + at, len - at, " %s:%s", a->metrics[k].name,
                                   a->metrics[k].text);
        }
        snprintf(h + at, len - at, "\n");
    }
    return h;
}

static char *journal_path(const mc_args *a)
{
    size_t len = strlen(a->dir) + 80;
    char *p = malloc(len);
    if (p) {
        snprintf(p, len, "%s/journal_%ldof%ld.txt", a->dir, a->shard, a->n_shards);
    }
    return p;
}

/* Append text whole (one write: O_APPEND places it at the end in one piece). */
static int append(mc_journal *j, const char *text, size_t n)
{
    size_t done = 0;
    while (done < n) {
        ssize_t w = write(j->fd, text + done, n - done);
        if (w < 0 && errno == EINTR) {
            continue;
        }
        if (w <= 0) {
            j->failed = 1;
            return -1;
        }
        done += (size_t)w;
    }
    return 0;
}

/* A growing text buffer. */
typedef struct text {
    char *p;
    size_t n, cap;
    int bad;
} text;

static void add(text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void add(text *t, const char *fmt, ...)
{
    va_list ap;
    int need;
    if (t->bad) {
        return;
    }
    for (;;) {
        va_start(ap, fmt);
        need = vsnprintf(t->p ? t->p + t->n : NULL, t->p ? t->cap - t->n : 0, fmt, ap);
        va_end(ap);
        if (need < 0) {
            t->bad = 1;
            return;
        }
        if (t->p && t->n + (size_t)need < t->cap) {
            t->n += (size_t)need;
            return;
        }
        {
            size_t cap = (t->cap ? 2 * t->cap : 1024) + (size_t)need + 1;
            char *grown = realloc(t->p, cap);
            if (!grown) {
                t->bad = 1;
                return;
            }
            t->p = grown;
            t->cap = cap;
        }
    }
}

/* The text with control characters as spaces (one line). */
static void add_line_text(text *t, const char *s)
{
    for (; *s && !t->bad; s++) {
        unsigned char ch = (unsigned char)*s;
        add(t, "%c", ch < 0x20 || ch == 0x7f ? ' ' : (char)ch);
    }
}

/* The report's S lines: "S\tvary", "S\tpct", "S\tmetric", "S\tenvelope", "S\tat", fields
 * separated by tabs, numbers in %a. */
static void add_spec(text *t, const mc_args *a)
{
    add(t, "S\tvary\t%d\n", a->n_vary);
    add(t, "S\tpct");
    for (int k = 0; k < a->n_pct; k++) {
        add(t, "\t%a", a->pct[k]);
    }
    add(t, "\n");
    for (int k = 0; k < a->n_metrics; k++) {
        add(t, "S\tmetric\t");
        add_line_text(t, a->metrics[k].name);
        add(t, "\t");
        add_line_text(t, a->metrics[k].text);
        add(t, "\n");
    }
    add(t, "S\tenvelope");
    for (int k = 0; k < a->n_env; k++) {
        add(t, "\t");
        add_line_text(t, a->env[k]);
    }
    add(t, "\nS\tat");
    for (int k = 0; k < a->n_env_at; k++) {
        add(t, "\t%a", a->env_at[k]);
    }
    add(t, "\n");
}

void mc_journal_add(mc_journal *j, long i, const mc_outcome *o, const mc_results *r, int cols_new)
{
    text t = {NULL, 0, 0, 0};
    int n_vals = o->code == CLI_OK && o->s.val ? r->n_cols * r->n_pts : 0;
    if (j->fd < 0 || j->failed) {
        return;
    }
    if (cols_new) {
        add(&t, "C");
        for (int c = 0; c < r->n_cols; c++) {
            add(&t, "\t");
            add_line_text(&t, r->cols[c]);
        }
        add(&t, "\n");
    }
    add(&t, "R %ld %d %d %d %a %d", i, o->code, o->started, o->compiled_here, o->s.prev_t, n_vals);
    for (int k = 0; k < n_vals; k++) {
        add(&t, " %a", o->s.val[k]);
    }
    add(&t, " %d", r->width);
    for (int k = 0; k < r->width; k++) {
        add(&t, " %a", o->row ? o->row[k] : NAN);
    }
    add(&t, " ");
    add_line_text(&t, o->code == CLI_OK ? "ok" : o->status);
    add(&t, "\n");
    if (t.bad || append(j, t.p, t.n) != 0) {
        j->failed = 1;
    }
    free(t.p);
}

/* Split line at tabs into names (the C line). */
static char **split_tabs(char *line, int *n)
{
    char **names = NULL;
    *n = 0;
    for (char *p = line; p;) {
        char *tab = strchr(p, '\t'), **grown;
        if (tab) {
            *tab = 0;
        }
        grown = realloc(names, (size_t)(*n + 1) * sizeof *grown);
        if (!grown || !(grown[*n] = strdup(p))) {
            mc_free_names(grown ? grown : names, *n);
            return NULL;
        }
        names = grown;
        (*n)++;
        p = tab ? tab + 1 : NULL;
    }
    return names;
}

/* One R line back into the results; 0, or -1 when it is malformed. */
static int replay(char *line, mc_results *r, char **cols, int n_cols, long *run)
{
    mc_outcome o;
    char *p = line, *end;
    int n_vals, width, rc = -1;
    memset(&o, 0, sizeof o);
    errno = 0;
    *run = strtol(p, &end, 10);
    if (end == p || *run < 0) {
        return -1;
    }
    p = end;
    o.code = (int)strtol(p, &end, 10);
    p = end;
    o.started = (int)strtol(p, &end, 10);
    p = end;
    o.compiled_here = (int)strtol(p, &end, 10);
    p = end;
    o.s.prev_t = strtod(p, &end);
    p = end;
    n_vals = (int)strtol(p, &end, 10);
    if (end == p || n_vals < 0 || (n_vals > 0 && (!cols || n_vals != n_cols * r->n_pts))) {
        return -1;
    }
    p = end;
    o.s.val = malloc((size_t)n_vals * sizeof *o.s.val + 1);
    if (!o.s.val) {
        return -1;
    }
    for (int k = 0; k < n_vals; k++) {
        o.s.val[k] = strtod(p, &end);
        if (end == p) {
            goto done;
        }
        p = end;
    }
    width = (int)strtol(p, &end, 10);
    if (end == p || width != r->width) {
        goto done;
    }
    p = end;
    o.row = malloc((size_t)width * sizeof *o.row + 1);
    if (!o.row) {
        goto done;
    }
    for (int k = 0; k < width; k++) {
        o.row[k] = strtod(p, &end);
        if (end == p) {
            goto done;
        }
        p = end;
    }
    if (*p != ' ') {
        goto done;
    }
    snprintf(o.status, sizeof o.status, "%s", p + 1);
    if (n_vals > 0) {
        o.s.n_values = n_cols;
        o.s.cols = calloc((size_t)n_cols + 1, sizeof *o.s.cols);
        for (int c = 0; o.s.cols && c < n_cols; c++) {
            o.s.cols[c] = strdup(cols[c]);
        }
    }
    mc_results_add(r, *run, &o);
    rc = 0;
done:
    mc_free_names(o.s.cols, o.s.n_values);
    free(o.s.val);
    free(o.row);
    return rc;
}

/* Read the journal at path into r; done[pos] = 1 for each run it holds. */
static int read_back(mc_journal *j, const char *path, const mc_args *a, const char *want,
                     mc_results *r, unsigned char *done, long n_runs)
{
    FILE *f = fopen(path, "r");
    char *line = NULL, **cols = NULL;
    size_t cap = 0;
    ssize_t len;
    int lineno = 0, n_cols = 0, rc = CLI_OK;
    if (!f) {
        fprintf(stderr, "limber mc: --resume: cannot read '%s': %s\n", path, strerror(errno));
        return CLI_BAD_INPUT;
    }
    while (rc == CLI_OK && (len = getline(&line, &cap, f)) >= 0) {
        long run = -1;
        lineno++;
        if (len == 0 || line[len - 1] != '\n') {
            break; /* a line cut short: its run was not committed */
        }
        line[--len] = 0;
        j->good_end = ftell(f);
        if (lineno == 1) {
            if (strncmp(line, want, strlen(want) - 1) != 0 || strlen(line) != strlen(want) - 1) {
                fprintf(stderr,
                        "limber mc: --resume: '%s' is the journal of another campaign (its "
                        "first line: %s); give the command line it was started with\n",
                        path, line);
                rc = CLI_BAD_INPUT;
            }
            continue;
        }
        if (line[0] == 'S' && line[1] == '\t') {
            continue; /* the report's spec, for mc-merge */
        }
        if (line[0] == 'C' && (line[1] == '\t' || line[1] == 0)) {
            mc_free_names(cols, n_cols);
            cols = line[1] ? split_tabs(line + 2, &n_cols) : NULL;
            n_cols = cols ? n_cols : 0;
            continue;
        }
        if (line[0] != 'R' || line[1] != ' ' || replay(line + 2, r, cols, n_cols, &run) != 0) {
            fprintf(stderr, "limber mc: --resume: %s:%d: malformed journal line\n", path, lineno);
            rc = CLI_BAD_INPUT;
            break;
        }
        {
            long pos = (run - a->shard) / a->n_shards;
            if (run < a->shard || (run - a->shard) % a->n_shards != 0 || pos >= n_runs ||
                done[pos]) {
                fprintf(stderr,
                        "limber mc: --resume: %s:%d: run %ld is not of this shard, or "
                        "twice in the journal\n",
                        path, lineno, run);
                rc = CLI_BAD_INPUT;
                break;
            }
            done[pos] = 1;
            j->n_replayed++;
        }
    }
    if (rc == CLI_OK && lineno == 0) {
        fprintf(stderr, "limber mc: --resume: '%s' is empty\n", path);
        rc = CLI_BAD_INPUT;
    }
    mc_free_names(cols, n_cols);
    free(line);
    fclose(f);
    return rc;
}

int mc_journal_open(mc_journal *j, const mc_args *a, int resume, mc_results *r, unsigned char *done,
                    long n_runs)
{
    char *path = journal_path(a), *want = header(a, r->width, r->n_pts);
    int rc = CLI_OK;
    memset(j, 0, sizeof *j);
    j->fd = -1;
    if (!path || !want) {
        free(path);
        free(want);
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_SIM_FAILED;
    }
    if (resume) {
        rc = read_back(j, path, a, want, r, done, n_runs);
    }
    if (rc == CLI_OK && resume && truncate(path, (off_t)j->good_end) != 0) {
        /* A line cut short is dropped, so that the next line starts a line of its own. */
        fprintf(stderr, "limber mc: cannot write '%s': %s\n", path, strerror(errno));
        rc = CLI_SIM_FAILED;
    }
    if (rc == CLI_OK) {
        j->fd = open(path, O_WRONLY | O_CREAT | O_APPEND | (resume ? 0 : O_TRUNC), 0666);
        if (j->fd < 0) {
            fprintf(stderr, "limber mc: cannot write '%s': %s\n", path, strerror(errno));
            rc = CLI_SIM_FAILED;
        } else if (!resume) {
            text t = {NULL, 0, 0, 0};
            add(&t, "%s", want);
            add_spec(&t, a);
            if (t.bad || append(j, t.p, t.n) != 0) {
                fprintf(stderr, "limber mc: cannot write '%s': %s\n", path,
                        t.bad ? "out of memory" : strerror(errno));
                rc = CLI_SIM_FAILED;
            }
            free(t.p);
        }
    }
    free(path);
    free(want);
    return rc;
}

int mc_journal_close(mc_journal *j)
{
    int failed = j->failed;
    if (j->fd >= 0 && close(j->fd) != 0) {
        failed = 1;
    }
    j->fd = -1;
    return failed ? -1 : 0;
}

/* ---- read for limber mc-merge ---- */

/* Tab-separated fields of line (cut in place) after its first two. */
static char **fields(char *line, int *n)
{
    char *p = strchr(line, '\t');
    p = p ? strchr(p + 1, '\t') : NULL;
    *n = 0;
    return p ? split_tabs(p + 1, n) : calloc(1, sizeof(char *));
}

static int numbers_of(char **f, int n, double **out)
{
    *out = malloc((size_t)n * sizeof **out + 1);
    if (!*out) {
        return -1;
    }
    for (int k = 0; k < n; k++) {
        char *end = NULL;
        (*out)[k] = strtod(f[k], &end);
        if (end == f[k] || *end) {
            return -1;
        }
    }
    return 0;
}

static int spec_line(char *line, mc_journal_data *d)
{
    char key[16] = "";
    char **f;
    int n = 0, rc = 0;
    sscanf(line + 2, "%15[a-z]", key);
    f = fields(line, &n);
    if (!f) {
        return -1;
    }
    if (strcmp(key, "vary") == 0 && n == 1) {
        d->n_vary = atoi(f[0]);
    } else if (strcmp(key, "pct") == 0) {
        rc = numbers_of(f, n, &d->pct);
        d->n_pct = n;
    } else if (strcmp(key, "metric") == 0 && n == 2) {
        mc_metric *grown = realloc(d->metrics, (size_t)(d->n_metrics + 1) * sizeof *grown);
        if (!grown) {
            rc = -1;
        } else {
            d->metrics = grown;
            memset(&grown[d->n_metrics], 0, sizeof *grown);
            grown[d->n_metrics].name = f[0];
            grown[d->n_metrics++].text = f[1];
            f[0] = f[1] = NULL;
        }
    } else if (strcmp(key, "envelope") == 0) {
        d->env = f;
        d->n_env = n;
        f = NULL;
    } else if (strcmp(key, "at") == 0) {
        rc = numbers_of(f, n, &d->env_at);
        d->n_env_at = n;
    } else {
        rc = -1;
    }
    mc_free_names(f, n);
    if (rc == 0) {
        d->has_spec = 1;
    }
    return rc;
}

/* An R line's run, exit code, row and status into d->res (its statistics' values skipped). */
static int row_line(char *p, mc_journal_data *d)
{
    mc_results *r = &d->res;
    mc_run_row *row;
    char *end;
    int n_vals, width, code;
    long run;
    errno = 0;
    run = strtol(p, &end, 10);
    if (end == p || run < 0) {
        return -1;
    }
    code = (int)strtol(end, &p, 10);
    strtol(p, &end, 10); /* started */
    strtol(end, &p, 10); /* compiled here */
    strtod(p, &end);     /* the last time */
    n_vals = (int)strtol(end, &p, 10);
    for (int k = 0; k < n_vals; k++) {
        strtod(p, &end);
        if (end == p) {
            return -1;
        }
        p = end;
    }
    width = (int)strtol(p, &end, 10);
    if (end == p || width != r->width) {
        return -1;
    }
    p = end;
    if (r->n_rows == r->cap_rows) {
        long cap = r->cap_rows ? 2 * r->cap_rows : 256;
        mc_run_row *grown = realloc(r->rows, (size_t)cap * sizeof *grown);
        if (!grown) {
            return -1;
        }
        r->rows = grown;
        r->cap_rows = cap;
    }
    row = &r->rows[r->n_rows];
    memset(row, 0, sizeof *row);
    row->v = malloc((size_t)width * sizeof *row->v + 1);
    if (!row->v) {
        return -1;
    }
    r->n_rows++;
    row->run = run;
    row->code = code;
    for (int k = 0; k < width; k++) {
        row->v[k] = strtod(p, &end);
        if (end == p) {
            return -1;
        }
        p = end;
    }
    if (*p != ' ') {
        return -1;
    }
    if (code != CLI_OK) {
        row->status = strdup(p + 1);
        if (!row->status) {
            return -1;
        }
        r->n_failed++;
    } else {
        r->n_ok++;
    }
    return 0;
}

int mc_journal_load(const char *path, mc_journal_data *d)
{
    FILE *f = fopen(path, "r");
    char *line = NULL;
    size_t cap = 0;
    ssize_t len;
    int lineno = 0, rc = CLI_OK;
    memset(d, 0, sizeof *d);
    if (!f) {
        fprintf(stderr, "limber mc-merge: cannot read '%s': %s\n", path, strerror(errno));
        return CLI_BAD_INPUT;
    }
    while (rc == CLI_OK && (len = getline(&line, &cap, f)) >= 0) {
        int bad = 0;
        lineno++;
        if (len == 0 || line[len - 1] != '\n') {
            fprintf(stderr,
                    "limber mc-merge: %s:%d: the journal's last line is cut short (the "
                    "shard was interrupted: complete it with --resume)\n",
                    path, lineno);
            rc = CLI_BAD_INPUT;
            break;
        }
        line[--len] = 0;
        if (lineno == 1) {
            /* The campaign, without its shard=I/K: every shard's must be the same. */
            char *sh = strstr(line, " shard="), *sp = sh ? strchr(sh + 1, ' ') : NULL;
            bad = strncmp(line, "limber-mc-journal 1 ", 20) != 0 || !sh ||
                  sscanf(line, "limber-mc-journal 1 runs=%ld", &d->runs) != 1;
            if (!bad) {
                size_t head = (size_t)(sh - line);
                d->campaign = malloc((size_t)len + 1);
                bad = !d->campaign;
                if (!bad) {
                    memcpy(d->campaign, line, head);
                    snprintf(d->campaign + head, (size_t)len + 1 - head, "%s", sp ? sp : "");
                }
            }
        } else if (line[0] == 'S' && line[1] == '\t') {
            bad = spec_line(line, d) != 0;
            d->res.width = d->n_vary + d->n_metrics + d->n_env * d->n_env_at;
        } else if (line[0] == 'C' && (line[1] == '\t' || line[1] == 0)) {
            continue;
        } else if (line[0] == 'R' && line[1] == ' ' && d->has_spec) {
            bad = row_line(line + 2, d) != 0;
        } else {
            bad = 1;
        }
        if (bad) {
            fprintf(stderr, "limber mc-merge: %s:%d: %s\n", path, lineno,
                    lineno == 1   ? "not a limber mc journal"
                    : d->has_spec ? "malformed journal line"
                                  : "the journal of an older limber (it does not say how its "
                                    "metrics and envelopes are made)");
            rc = CLI_BAD_INPUT;
        }
    }
    if (rc == CLI_OK && lineno == 0) {
        fprintf(stderr, "limber mc-merge: '%s' is empty\n", path);
        rc = CLI_BAD_INPUT;
    }
    free(line);
    fclose(f);
    return rc;
}

void mc_journal_data_free(mc_journal_data *d)
{
    free(d->campaign);
    for (int k = 0; k < d->n_metrics; k++) {
        free(d->metrics[k].name);
        free(d->metrics[k].text);
    }
    free(d->metrics);
    free(d->pct);
    mc_free_names(d->env, d->n_env);
    free(d->env_at);
    mc_results_free(&d->res);
    memset(d, 0, sizeof *d);
}
