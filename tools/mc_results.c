/*
 * What a shard of limber mc has found (docs/montecarlo.md): the counts, the summary's exact
 * statistics per signal element and instant, and one row per run (its exit code, drawn values
 * and status) for runs_<I>of<K>.csv. Results of threads are added run by run; results of MPI
 * ranks are packed into bytes, sent to rank 0 and merged there. Every merge is exact and the
 * table is sorted by run, so the files do not depend on how the runs were spread.
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/mc.h"
#include "tools/sidecar.h"

void mc_results_init(mc_results *r, const mc_args *a)
{
    memset(r, 0, sizeof *r);
    r->n_pts = a->n_at > 0 ? a->n_at : 1;
    r->end_run = -1;
    r->width = a->n_vary + a->n_metrics + a->n_env * a->n_env_at;
}

void mc_results_free(mc_results *r)
{
    mc_free_names(r->cols, r->n_cols);
    free(r->cells);
    for (long k = 0; k < r->n_rows; k++) {
        free(r->rows[k].v);
        free(r->rows[k].status);
    }
    free(r->rows);
    memset(r, 0, sizeof *r);
}

/* The first successful run fixes the columns; later ones must log the same. *names is taken
 * when it becomes the results' own (set to NULL). */
static int take_columns(mc_results *r, char ***names, int n)
{
    if (!r->cols && !r->cols_differ) {
        r->cells = calloc((size_t)n * (size_t)r->n_pts + 1, sizeof *r->cells);
        if (!r->cells) {
            r->oom = 1;
            return -1;
        }
        for (long k = 0; k < (long)n * r->n_pts; k++) {
            lb_mc_stat_init(&r->cells[k]);
        }
        r->cols = *names;
        r->n_cols = n;
        *names = NULL;
        return 0;
    }
    if (r->cols_differ || r->n_cols != n) {
        r->cols_differ = 1;
        return -1;
    }
    for (int k = 0; k < r->n_cols; k++) {
        if (strcmp(r->cols[k], (*names)[k]) != 0) {
            r->cols_differ = 1;
            return -1;
        }
    }
    return 0;
}

static int add_row(mc_results *r, long run, int code, const double *v, const char *status)
{
    mc_run_row *row;
    if (r->n_rows == r->cap_rows) {
        long cap = r->cap_rows ? 2 * r->cap_rows : 64;
        mc_run_row *grown = realloc(r->rows, (size_t)cap * sizeof *grown);
        if (!grown) {
            r->oom = 1;
            return -1;
        }
        r->rows = grown;
        r->cap_rows = cap;
    }
    row = &r->rows[r->n_rows];
    row->run = run;
    row->code = code;
    row->v = malloc((size_t)r->width * sizeof *row->v + 1);
    row->status = status ? strdup(status) : NULL;
    if (!row->v || (status && !row->status)) {
        free(row->v);
        free(row->status);
        r->oom = 1;
        return -1;
    }
    memcpy(row->v, v, (size_t)r->width * sizeof *v);
    r->n_rows++;
    return 0;
}

void mc_results_add(mc_results *r, long i, mc_outcome *o)
{
    mc_sink *s = &o->s;
    r->n_compiles += o->compiled_here;
    if (!o->row) {
        r->oom = 1; /* finish_row could not allocate it */
    } else {
        add_row(r, i, o->code, o->row, o->code == CLI_OK ? NULL : o->status);
    }
    if (o->code != CLI_OK) {
        r->n_failed++;
        r->n_refused += !o->started;
        return;
    }
    r->n_ok++;
    if (take_columns(r, &s->cols, s->n_values) == 0) {
        for (int col = 0; col < r->n_cols; col++) {
            for (int pt = 0; pt < r->n_pts; pt++) {
                lb_mc_stat_add(&r->cells[col * r->n_pts + pt], s->val[pt * r->n_cols + col]);
            }
        }
    }
    if (r->end_run < 0 || i < r->end_run) {
        r->end_run = i;
        r->end_time = s->prev_t;
    }
}

void mc_results_merge(mc_results *into, mc_results *from)
{
    into->n_ok += from->n_ok;
    into->n_failed += from->n_failed;
    into->n_refused += from->n_refused;
    into->n_compiles += from->n_compiles;
    into->oom |= from->oom;
    into->setup_failed |= from->setup_failed;
    into->cols_differ |= from->cols_differ;
    if (from->cols && take_columns(into, &from->cols, from->n_cols) == 0) {
        for (long k = 0; k < (long)into->n_cols * into->n_pts; k++) {
            lb_mc_stat_merge(&into->cells[k], &from->cells[k]);
        }
    }
    if (from->end_run >= 0 && (into->end_run < 0 || from->end_run < into->end_run)) {
        into->end_run = from->end_run;
        into->end_time = from->end_time;
    }
    for (long k = 0; k < from->n_rows; k++) {
        const mc_run_row *row = &from->rows[k];
        add_row(into, row->run, row->code, row->v, row->status);
    }
}

/* ---- bytes, for MPI (the ranks run one binary, so raw values mean the same on both ends) ---- */

typedef struct bytes {
    unsigned char *p;
    size_t n, cap, at;
    int bad;
} bytes;

static void put(bytes *b, const void *x, size_t n)
{
    if (b->bad) {
        return;
    }
    if (b->n + n > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        unsigned char *grown;
        while (cap < b->n + n) {
            cap *= 2;
        }
        grown = realloc(b->p, cap);
        if (!grown) {
            b->bad = 1;
            return;
        }
        b->p = grown;
        b->cap = cap;
    }
    memcpy(b->p + b->n, x, n);
    b->n += n;
}

static void put_long(bytes *b, long x)
{
    put(b, &x, sizeof x);
}

static void put_string(bytes *b, const char *s)
{
    long len = s ? (long)strlen(s) : -1;
    put_long(b, len);
    if (s) {
        put(b, s, (size_t)len);
    }
}

static void get(bytes *b, void *x, size_t n)
{
    if (b->bad || b->at + n > b->n) {
        b->bad = 1;
        memset(x, 0, n);
        return;
    }
    memcpy(x, b->p + b->at, n);
    b->at += n;
}

static long get_long(bytes *b)
{
    long x = 0;
    get(b, &x, sizeof x);
    return x;
}

static char *get_string(bytes *b)
{
    long len = get_long(b);
    char *s;
    if (len == -1 || b->bad) {
        return NULL; /* NULL was put */
    }
    if (len < -1 || (size_t)len > b->n - b->at) {
        b->bad = 1;
        return NULL;
    }
    s = malloc((size_t)len + 1);
    if (!s) {
        b->bad = 1;
        return NULL;
    }
    get(b, s, (size_t)len);
    s[len] = 0;
    return s;
}

int mc_results_pack(const mc_results *r, unsigned char **buf, size_t *n)
{
    bytes b = {NULL, 0, 0, 0, 0};
    long counts[10] = {r->n_ok,         r->n_failed,    r->n_refused, r->n_compiles, r->oom,
                       r->setup_failed, r->cols_differ, r->end_run,   r->n_cols,     r->n_rows};
    put(&b, counts, sizeof counts);
    put(&b, &r->end_time, sizeof r->end_time);
    for (int k = 0; r->cols && k < r->n_cols; k++) {
        put_string(&b, r->cols[k]);
    }
    if (r->cols) {
        put(&b, r->cells, (size_t)r->n_cols * (size_t)r->n_pts * sizeof *r->cells);
    }
    for (long k = 0; k < r->n_rows; k++) {
        put_long(&b, r->rows[k].run);
        put_long(&b, r->rows[k].code);
        put(&b, r->rows[k].v, (size_t)r->width * sizeof *r->rows[k].v);
        put_string(&b, r->rows[k].status);
    }
    if (b.bad) {
        free(b.p);
        return -1;
    }
    *buf = b.p;
    *n = b.n;
    return 0;
}

/* Into r, initialized for the same campaign (so the same n_pts and width). */
int mc_results_unpack(mc_results *r, const unsigned char *buf, size_t n)
{
    bytes b = {(unsigned char *)buf, n, n, 0, 0};
    long counts[10], n_rows;
    get(&b, counts, sizeof counts);
    r->n_ok = counts[0];
    r->n_failed = counts[1];
    r->n_refused = counts[2];
    r->n_compiles = counts[3];
    r->oom = (int)counts[4];
    r->setup_failed = (int)counts[5];
    r->cols_differ = (int)counts[6];
    r->end_run = counts[7];
    n_rows = counts[9];
    get(&b, &r->end_time, sizeof r->end_time);
    if (counts[8] > 0 && !b.bad) {
        r->n_cols = (int)counts[8];
        r->cols = calloc((size_t)r->n_cols + 1, sizeof *r->cols);
        r->cells = calloc((size_t)r->n_cols * (size_t)r->n_pts + 1, sizeof *r->cells);
        if (!r->cols || !r->cells) {
            return -1;
        }
        for (int k = 0; k < r->n_cols; k++) {
            r->cols[k] = get_string(&b);
            b.bad |= r->cols[k] == NULL;
        }
        get(&b, r->cells, (size_t)r->n_cols * (size_t)r->n_pts * sizeof *r->cells);
    }
    for (long k = 0; k < n_rows && !b.bad; k++) {
        long run = get_long(&b), code = get_long(&b);
        double *v = malloc((size_t)r->width * sizeof *v + 1);
        char *status;
        if (!v) {
            return -1;
        }
        get(&b, v, (size_t)r->width * sizeof *v);
        status = get_string(&b);
        if (add_row(r, run, (int)code, v, status) != 0) {
            b.bad = 1;
        }
        free(v);
        free(status);
    }
    return b.bad || r->oom ? -1 : 0;
}

/* ---- the files ---- */

/* The shard's rows, signal-major: every instant of the first column, then of the next. */
static int write_summary(const mc_results *r, const mc_args *a, const char *path, int n_cols)
{
    double end = r->end_run >= 0 ? r->end_time : NAN;
    mc_summary_row *rows = malloc((size_t)n_cols * (size_t)r->n_pts * sizeof *rows + 1);
    int n = 0, rc;
    if (!rows) {
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_SIM_FAILED;
    }
    for (int col = 0; col < n_cols; col++) {
        for (int pt = 0; pt < r->n_pts; pt++, n++) {
            rows[n].signal = r->cols[col];
            rows[n].time = a->n_at > 0 ? a->at[pt] : end;
            rows[n].cell = r->cells[n];
        }
    }
    rc = mc_summary_write("mc", path, rows, n);
    free(rows);
    return rc;
}

static int by_run(const void *x, const void *y)
{
    const mc_run_row *a = x, *b = y;
    return (a->run > b->run) - (a->run < b->run);
}

/* A CSV field per RFC 4180, on one line: quoted when it holds a comma or a quote; a line break
 * (or any control character) becomes a space, so that every row is one line. */
static void csv_field(FILE *f, const char *s)
{
    int quote = strpbrk(s, ",\"") != NULL;
    if (quote) {
        fputc('"', f);
    }
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"') {
            fputc('"', f);
        }
        fputc(ch < 0x20 || ch == 0x7f ? ' ' : ch, f);
    }
    if (quote) {
        fputc('"', f);
    }
}

/* runs_<I>of<K>.csv: run, exit_code, the drawn values, status; one row per run, by run. */
static int write_table(mc_results *r, const mc_args *a, const char *path)
{
    char *tmp = NULL;
    FILE *f = cli_atomic_open(path, &tmp);
    int err;
    if (!f) {
        fprintf(stderr, "limber mc: cannot write '%s': %s\n", path, strerror(errno));
        return CLI_SIM_FAILED;
    }
    if (r->n_rows > 1) {
        qsort(r->rows, (size_t)r->n_rows, sizeof *r->rows, by_run);
    }
    fputs("run,exit_code", f);
    for (int k = 0; k < a->n_vary; k++) {
        fputc(',', f);
        csv_field(f, a->vary[k].name);
    }
    for (int k = 0; k < a->n_metrics; k++) {
        fputc(',', f);
        csv_field(f, a->metrics[k].name);
    }
    fputs(",status\n", f);
    for (long k = 0; k < r->n_rows; k++) {
        const mc_run_row *row = &r->rows[k];
        fprintf(f, "%ld,%d", row->run, row->code);
        for (int j = 0; j < a->n_vary + a->n_metrics; j++) {
            fprintf(f, ",%.17g", row->v[j]);
        }
        fputc(',', f);
        csv_field(f, row->status ? row->status : "ok");
        fputc('\n', f);
    }
    err = cli_atomic_commit(f, tmp, path);
    if (err != 0) {
        fprintf(stderr, "limber mc: cannot write '%s': %s\n", path, strerror(err));
        return CLI_SIM_FAILED;
    }
    return CLI_OK;
}

static char *shard_path(const mc_args *a, const char *stem)
{
    size_t len = strlen(a->dir) + 80;
    char *p = malloc(len);
    if (p) {
        snprintf(p, len, "%s/%s_%ldof%ld.csv", a->dir, stem, a->shard, a->n_shards);
    }
    return p;
}

int mc_results_write(mc_results *r, const mc_args *a, long n_runs)
{
    char *path = shard_path(a, "summary"), *table = shard_path(a, "runs");
    long done = r->n_ok + r->n_failed;
    char ranks[40] = "";
    int rc = CLI_OK;
    if (!path || !table) {
        free(path);
        free(table);
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_SIM_FAILED;
    }
    if (r->cols_differ) {
        fprintf(stderr, "limber mc: the runs log different columns (a varied parameter changes "
                        "a width?); the summary is left empty\n");
        rc = CLI_SIM_FAILED;
    } else if (r->oom) {
        fprintf(stderr, "limber mc: out of memory; the summary is left empty\n");
        rc = CLI_SIM_FAILED;
    }
    if (write_summary(r, a, path, rc == CLI_OK ? r->n_cols : 0) != CLI_OK) {
        rc = CLI_SIM_FAILED;
    }
    if (!r->oom && write_table(r, a, table) != CLI_OK) {
        rc = CLI_SIM_FAILED;
    }
    if (!r->oom && mc_report_write(r, a, n_runs) != CLI_OK) {
        rc = CLI_SIM_FAILED;
    }
    if (a->mpi.size > 1) {
        snprintf(ranks, sizeof ranks, " on %d MPI ranks", a->mpi.size);
    }
    fprintf(stderr,
            "limber mc: shard %ld/%ld: %ld runs, %ld ok, %ld failed, %ld compiled system%s%s; "
            "summary in %s\n",
            a->shard, a->n_shards, n_runs, r->n_ok, r->n_failed, r->n_compiles,
            r->n_compiles == 1 ? "" : "s", ranks, path);
    free(path);
    free(table);
    if (cli_csv_signal() != 0) {
        int sig = cli_csv_signal();
        fprintf(stderr,
                "limber mc: interrupted by %s: %ld of %ld runs finished, the summary is of "
                "those; --resume completes the campaign\n",
                sig == SIGINT    ? "SIGINT"
                : sig == SIGTERM ? "SIGTERM"
                                 : "SIGHUP",
                done, n_runs);
        return 128 + sig;
    }
    if (done < n_runs) {
        fprintf(stderr, "limber mc: %ld runs could not be started\n", n_runs - done);
        return CLI_SIM_FAILED;
    }
    if (r->n_failed > 0 && r->n_refused == n_runs) {
        return CLI_BAD_INPUT; /* every run was refused before it began: the input is bad */
    }
    return r->n_failed > 0 ? CLI_SIM_FAILED : rc;
}
