/*
 * The journal of a shard of limber mc (docs/montecarlo.md, "Interrupted campaigns"):
 * DIR/journal_<I>of<K>.txt gets one line per finished run, appended by a single write(2), so a
 * run is committed whole or not at all (a line cut by a crash has no newline and is dropped
 * when read back). The line holds everything the shard's results need from that run: its exit
 * code, its values at the statistics instants, its row (drawn values, metrics, envelope
 * values) and its status, the numbers in C99's %a (hexadecimal, exact). --resume reads the
 * journal back into the results and runs only the runs it lacks, so an interrupted campaign
 * completed by --resume writes the files one uninterrupted campaign would have.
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
        } else if (!resume && append(j, want, strlen(want)) != 0) {
            fprintf(stderr, "limber mc: cannot write '%s': %s\n", path, strerror(errno));
            rc = CLI_SIM_FAILED;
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
