/*
 * limber mc-merge DIR: the shard summaries of a campaign merged into the summary one machine
 * running every run would write (docs/montecarlo.md, "limber mc-merge"). The sums merge exactly
 * (limber/mc.h), so the split does not show in any statistic. The runs tables are merged by
 * run, and the metrics' statistics and the envelopes are computed again from the runs' rows in
 * the shards' journals (their percentiles need every run's value): the same bytes as one
 * machine's.
 */
#include <dirent.h>
#include <errno.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sys/stat.h>

#include "tools/mc.h"
#include "tools/sidecar.h"

typedef struct merge_table {
    mc_summary_row *rows;
    int n;
} merge_table;

static void table_free(merge_table *t)
{
    for (int k = 0; k < t->n; k++) {
        free(t->rows[k].signal);
    }
    free(t->rows);
    t->rows = NULL;
    t->n = 0;
}

/* Add shard table t into the merged table m, row by row. A shard without a successful run has
 * no rows (no run logged any column) or rows with count 0 and no time (nan): both match any. */
static int merge_into(merge_table *m, merge_table *t, const char *path)
{
    if (t->n == 0) {
        return CLI_OK;
    }
    if (m->n == 0) {
        *m = *t;
        t->rows = NULL;
        t->n = 0;
        return CLI_OK;
    }
    if (m->n != t->n) {
        fprintf(stderr, "limber mc-merge: '%s' has %d rows, the other shards %d\n", path, t->n,
                m->n);
        return CLI_BAD_INPUT;
    }
    for (int k = 0; k < m->n; k++) {
        mc_summary_row *into = &m->rows[k];
        const mc_summary_row *from = &t->rows[k];
        int time_ok = into->time == from->time || into->cell.count == 0 || from->cell.count == 0;
        if (strcmp(into->signal, from->signal) != 0 || !time_ok) {
            fprintf(stderr,
                    "limber mc-merge: %s:%d: row '%s' at t = %.17g does not match the other "
                    "shards' '%s' at t = %.17g\n",
                    path, k + 2, from->signal, from->time, into->signal, into->time);
            return CLI_BAD_INPUT;
        }
        if (into->cell.count == 0) {
            into->time = from->time;
        }
        lb_mc_stat_merge(&into->cell, &from->cell);
    }
    return CLI_OK;
}

typedef struct shard_id {
    long i, k;
} shard_id;

static int cmp_shard(const void *x, const void *y)
{
    const shard_id *a = x, *b = y;
    if (a->k != b->k) {
        return (a->k > b->k) - (a->k < b->k);
    }
    return (a->i > b->i) - (a->i < b->i);
}

/* DIR's summary_<I>of<K>.csv files, sorted by K then I. */
static int list_shards(const char *dir, shard_id **ids, long *n)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    *n = 0;
    if (!d) {
        fprintf(stderr, "limber mc-merge: cannot read the folder '%s': %s\n", dir, strerror(errno));
        return CLI_BAD_INPUT;
    }
    while ((e = readdir(d)) != NULL) {
        shard_id s, *grown;
        char canon[96];
        if (sscanf(e->d_name, "summary_%ldof%ld.csv", &s.i, &s.k) != 2) {
            continue;
        }
        snprintf(canon, sizeof canon, "summary_%ldof%ld.csv", s.i, s.k);
        if (strcmp(canon, e->d_name) != 0 || s.k < 1 || s.i < 0 || s.i >= s.k) {
            continue;
        }
        grown = realloc(*ids, (size_t)(*n + 1) * sizeof *grown);
        if (!grown) {
            fprintf(stderr, "limber mc-merge: out of memory\n");
            closedir(d);
            return CLI_BAD_INPUT;
        }
        *ids = grown;
        (*ids)[(*n)++] = s;
    }
    closedir(d);
    if (*n > 0) {
        qsort(*ids, (size_t)*n, sizeof **ids, cmp_shard);
    }
    return CLI_OK;
}

/* The shards of DIR, sorted, all of one split into K. */
static int find_shards(const char *dir, shard_id **ids, long *n, long *k)
{
    int rc = list_shards(dir, ids, n);
    if (rc != CLI_OK) {
        return rc;
    }
    if (*n == 0) {
        fprintf(stderr, "limber mc-merge: no shard summaries (summary_<I>of<K>.csv) in '%s'\n",
                dir);
        return CLI_BAD_INPUT;
    }
    *k = (*ids)[0].k;
    if ((*ids)[*n - 1].k != *k) {
        fprintf(stderr,
                "limber mc-merge: '%s' holds summaries of two splits (of %ld and of %ld shards)\n",
                dir, *k, (*ids)[*n - 1].k);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

/* Merging part of a campaign would give plausible but wrong statistics: name what is missing. */
static int check_complete(const char *dir, const shard_id *ids, long n, long k)
{
    long shown = 0;
    if (n == k) {
        return CLI_OK;
    }
    fprintf(stderr, "limber mc-merge: '%s' lacks the summaries of %ld of %ld shards:", dir, k - n,
            k);
    for (long i = 0, j = 0; i < k && shown < 10; i++) {
        if (j < n && ids[j].i == i) {
            j++;
        } else {
            fprintf(stderr, " summary_%ldof%ld.csv", i, k);
            shown++;
        }
    }
    fprintf(stderr, "%s\n", k - n > shown ? " ..." : "");
    return CLI_BAD_INPUT;
}

/* ---- the per-run tables: runs_<I>of<K>.csv into DIR/runs.csv, sorted by run ---- */

typedef struct table_line {
    long run;
    char *text;
} table_line;

static int by_run(const void *x, const void *y)
{
    const table_line *a = x, *b = y;
    return (a->run > b->run) - (a->run < b->run);
}

/* Append path's rows to *lines; its header must be *header's (set by the first table). Every
 * row is one line (limber mc writes the status on one line) starting with its run number. */
static int read_table(const char *path, char **header, table_line **lines, long *n, long *cap)
{
    FILE *f = fopen(path, "r");
    char *line = NULL;
    size_t size = 0;
    ssize_t len;
    int lineno = 0, rc = CLI_OK;
    if (!f) {
        fprintf(stderr, "limber mc-merge: cannot read '%s': %s\n", path, strerror(errno));
        return CLI_BAD_INPUT;
    }
    while (rc == CLI_OK && (len = getline(&line, &size, f)) >= 0) {
        char *end = NULL;
        long run;
        lineno++;
        while (len > 0 && (line[len - 1] == '\n' || line[len - 1] == '\r')) {
            line[--len] = 0;
        }
        if (lineno == 1) {
            if (!*header) {
                *header = strdup(line);
                rc = *header ? CLI_OK : CLI_BAD_INPUT;
            } else if (strcmp(*header, line) != 0) {
                fprintf(stderr,
                        "limber mc-merge: %s:1: its columns differ from the other shards'\n", path);
                rc = CLI_BAD_INPUT;
            }
            continue;
        }
        errno = 0;
        run = strtol(line, &end, 10);
        if (end == line || *end != ',' || errno != 0 || run < 0) {
            fprintf(stderr, "limber mc-merge: %s:%d: malformed row\n", path, lineno);
            rc = CLI_BAD_INPUT;
            break;
        }
        if (*n == *cap) {
            long grown_cap = *cap ? 2 * *cap : 256;
            table_line *grown = realloc(*lines, (size_t)grown_cap * sizeof *grown);
            if (!grown) {
                rc = CLI_BAD_INPUT;
                break;
            }
            *lines = grown;
            *cap = grown_cap;
        }
        (*lines)[*n].run = run;
        (*lines)[*n].text = strdup(line);
        if (!(*lines)[*n].text) {
            rc = CLI_BAD_INPUT;
            break;
        }
        (*n)++;
    }
    free(line);
    fclose(f);
    return rc;
}

/* When every shard wrote its table, DIR/runs.csv holds them all, by run. */
static int merge_tables(const char *dir, const shard_id *ids, long n, long k)
{
    size_t len = strlen(dir) + 96;
    char *path = malloc(len), *header = NULL, *tmp = NULL;
    table_line *lines = NULL;
    long n_lines = 0, cap = 0;
    int rc = CLI_OK;
    FILE *f;
    if (!path) {
        fprintf(stderr, "limber mc-merge: out of memory\n");
        return CLI_SIM_FAILED;
    }
    for (long s = 0; s < n; s++) {
        struct stat sb;
        snprintf(path, len, "%s/runs_%ldof%ld.csv", dir, ids[s].i, k);
        if (stat(path, &sb) != 0) {
            free(path);
            return CLI_OK; /* a campaign of an older limber: no tables to merge */
        }
    }
    for (long s = 0; rc == CLI_OK && s < n; s++) {
        snprintf(path, len, "%s/runs_%ldof%ld.csv", dir, ids[s].i, k);
        rc = read_table(path, &header, &lines, &n_lines, &cap);
    }
    if (rc == CLI_OK && header) {
        qsort(lines, (size_t)n_lines, sizeof *lines, by_run);
        snprintf(path, len, "%s/runs.csv", dir);
        f = cli_atomic_open(path, &tmp);
        if (!f) {
            fprintf(stderr, "limber mc-merge: cannot write '%s': %s\n", path, strerror(errno));
            rc = CLI_SIM_FAILED;
        } else {
            int err;
            fprintf(f, "%s\n", header);
            for (long j = 0; j < n_lines; j++) {
                fprintf(f, "%s\n", lines[j].text);
            }
            err = cli_atomic_commit(f, tmp, path);
            if (err != 0) {
                fprintf(stderr, "limber mc-merge: cannot write '%s': %s\n", path, strerror(err));
                rc = CLI_SIM_FAILED;
            }
        }
    }
    for (long j = 0; j < n_lines; j++) {
        free(lines[j].text);
    }
    free(lines);
    free(header);
    free(path);
    return rc;
}

static int by_row_run(const void *x, const void *y)
{
    const mc_run_row *a = x, *b = y;
    return (a->run > b->run) - (a->run < b->run);
}

/* Does DIR hold a metrics or envelope file of shard 0 of k? */
static int has_report(const char *dir, long k)
{
    size_t len = strlen(dir) + 96;
    char *path = malloc(len);
    struct stat sb;
    int found = 0;
    for (int j = 0; path && j < 2 && !found; j++) {
        snprintf(path, len, "%s/%s_0of%ld.csv", dir, j ? "envelope" : "metrics", k);
        found = stat(path, &sb) == 0;
    }
    free(path);
    return found;
}

/* metrics.csv, metrics.json and envelope.csv from the rows in every shard's journal. */
static int merge_reports(const char *dir, const shard_id *ids, long n, long k)
{
    size_t len = strlen(dir) + 96;
    char *path = malloc(len);
    mc_journal_data all, d;
    mc_args a;
    int rc = CLI_OK;
    if (!path) {
        fprintf(stderr, "limber mc-merge: out of memory\n");
        return CLI_SIM_FAILED;
    }
    memset(&all, 0, sizeof all);
    for (long s = 0; rc == CLI_OK && s < n; s++) {
        struct stat sb;
        snprintf(path, len, "%s/journal_%ldof%ld.txt", dir, ids[s].i, k);
        if (stat(path, &sb) != 0) {
            fprintf(stderr,
                    "limber mc-merge: the metrics and envelopes are not merged: '%s' is "
                    "missing (a shard run under mpirun keeps no journal)\n",
                    path);
            rc = CLI_SIM_FAILED;
            break;
        }
        rc = mc_journal_load(path, s == 0 ? &all : &d);
        if (rc != CLI_OK || s == 0) {
            continue;
        }
        if (strcmp(d.campaign, all.campaign) != 0 || d.n_pct != all.n_pct ||
            d.n_env_at != all.n_env_at ||
            (d.n_pct && memcmp(d.pct, all.pct, (size_t)d.n_pct * sizeof *d.pct) != 0) ||
            (d.n_env_at &&
             memcmp(d.env_at, all.env_at, (size_t)d.n_env_at * sizeof *d.env_at) != 0)) {
            fprintf(stderr,
                    "limber mc-merge: '%s' is the journal of another campaign than "
                    "journal_%ldof%ld.txt's\n",
                    path, ids[0].i, k);
            rc = CLI_BAD_INPUT;
        }
        for (long j = 0; rc == CLI_OK && j < d.res.n_rows; j++) {
            /* the rows move over (d keeps none) */
            if (all.res.n_rows == all.res.cap_rows) {
                long cap = all.res.cap_rows ? 2 * all.res.cap_rows : 256;
                mc_run_row *grown = realloc(all.res.rows, (size_t)cap * sizeof *grown);
                if (!grown) {
                    fprintf(stderr, "limber mc-merge: out of memory\n");
                    rc = CLI_SIM_FAILED;
                    break;
                }
                all.res.rows = grown;
                all.res.cap_rows = cap;
            }
            all.res.rows[all.res.n_rows++] = d.res.rows[j];
        }
        if (rc == CLI_OK) {
            all.res.n_ok += d.res.n_ok;
            all.res.n_failed += d.res.n_failed;
        }
        if (strcmp(d.campaign, all.campaign) == 0) {
            d.res.n_rows = 0; /* moved (all of them, or on running out of memory some: lost) */
        }
        mc_journal_data_free(&d);
    }
    if (rc == CLI_OK) {
        qsort(all.res.rows, (size_t)all.res.n_rows, sizeof *all.res.rows, by_row_run);
        for (long j = 1; j < all.res.n_rows; j++) {
            if (all.res.rows[j].run == all.res.rows[j - 1].run) {
                fprintf(stderr, "limber mc-merge: run %ld is in two journals\n",
                        all.res.rows[j].run);
                rc = CLI_BAD_INPUT;
                break;
            }
        }
    }
    if (rc == CLI_OK) {
        memset(&a, 0, sizeof a);
        a.dir = dir;
        a.n_shards = 0; /* the merged names: metrics.csv, envelope.csv */
        a.n_vary = all.n_vary;
        a.metrics = all.metrics;
        a.n_metrics = all.n_metrics;
        a.pct = all.pct;
        a.n_pct = all.n_pct;
        a.env = all.env;
        a.n_env = all.n_env;
        a.env_at = all.env_at;
        a.n_env_at = all.n_env_at;
        rc = mc_report_write(&all.res, &a, all.runs);
        if (rc == CLI_OK) {
            fprintf(stderr, "limber mc-merge: %ld runs' metrics and envelopes merged into %s/%s\n",
                    all.res.n_rows, dir,
                    all.n_metrics && all.n_env ? "metrics.csv, metrics.json, envelope.csv"
                    : all.n_metrics            ? "metrics.csv, metrics.json"
                                               : "envelope.csv");
        }
    }
    mc_journal_data_free(&all);
    free(path);
    return rc;
}

static int merge_shards(const char *dir, const shard_id *ids, long n, long k, const char *out)
{
    merge_table m = {NULL, 0};
    int rc = CLI_OK;
    size_t len = strlen(dir) + 96;
    char *path = malloc(len);
    if (!path) {
        fprintf(stderr, "limber mc-merge: out of memory\n");
        return CLI_BAD_INPUT;
    }
    for (long s = 0; rc == CLI_OK && s < n; s++) {
        merge_table t = {NULL, 0};
        snprintf(path, len, "%s/summary_%ldof%ld.csv", dir, ids[s].i, k);
        rc = mc_summary_read(path, &t.rows, &t.n);
        if (rc == CLI_OK) {
            rc = merge_into(&m, &t, path);
        }
        table_free(&t);
    }
    if (rc == CLI_OK) {
        rc = mc_summary_write("mc-merge", out, m.rows, m.n) == CLI_OK ? CLI_OK : CLI_SIM_FAILED;
    }
    if (rc == CLI_OK) {
        fprintf(stderr, "limber mc-merge: %ld shards merged into %s\n", n, out);
        rc = merge_tables(dir, ids, n, k);
    }
    if (rc == CLI_OK && has_report(dir, k)) {
        rc = merge_reports(dir, ids, n, k);
    }
    table_free(&m);
    free(path);
    return rc;
}

typedef struct merge_args {
    const char *out;
} merge_args;

static const cli_opt merge_opts[] = {{.name = "output",
                                      .letter = 'o',
                                      .kind = CLI_STRING,
                                      .metavar = "FILE",
                                      .offset = offsetof(merge_args, out),
                                      .help = "the merged summary (default DIR/summary.csv)"},
                                     {0}};

const cli_command cli_cmd_mc_merge = {
    .name = "mc-merge",
    .synopsis = "DIR [-o FILE]",
    .summary = "merge the shard summaries of an mc campaign",
    .opts = merge_opts,
    .epilog = "Merges every DIR/summary_<I>of<K>.csv into DIR/summary.csv (or FILE), the\n"
              "runs tables into DIR/runs.csv, and, from the shards' journals, the metrics\n"
              "and envelopes into DIR/metrics.csv, metrics.json and envelope.csv.\n",
    .pos_name = "folder",
    .min_pos = 1,
    .max_pos = 1};

int cmd_mc_merge(int argc, char **argv)
{
    const char *dir, *out;
    char *def = NULL;
    shard_id *ids = NULL;
    long n = 0, k = 0;
    merge_args a = {NULL};
    cli_common c;
    int rc;
    cli_common_init(&c);
    rc = cli_opts_parse(&cli_cmd_mc_merge, argc, argv, &a, &c);
    if (rc != CLI_OK) {
        cli_common_free(&c);
        return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
    }
    dir = c.args.val[0];
    out = a.out;
    if (!out) {
        size_t len = strlen(dir) + sizeof "/summary.csv";
        def = malloc(len);
        if (!def) {
            fprintf(stderr, "limber mc-merge: out of memory\n");
            cli_common_free(&c);
            return CLI_BAD_INPUT;
        }
        snprintf(def, len, "%s/summary.csv", dir);
        out = def;
    }
    rc = find_shards(dir, &ids, &n, &k);
    if (rc == CLI_OK) {
        rc = check_complete(dir, ids, n, k);
    }
    if (rc == CLI_OK) {
        rc = merge_shards(dir, ids, n, k, out);
    }
    free(ids);
    free(def);
    cli_common_free(&c);
    return rc;
}
