/*
 * The summary file of limber mc and mc-merge (docs/montecarlo.md, "summary_<I>of<K>.csv"): one
 * row per logged signal element and instant, with the exact sums written as their partials
 * (%.17g, which reads back exactly), so that a summary read back merges exactly.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/mc.h"

static const char summary_header[] =
    "signal,time,count,mean,std,min,max,sum,sumsq,sum_parts,sumsq_parts";
enum { SUMMARY_FIELDS = 11 };

/* The exact sum as its canonical partials separated by spaces (%.17g reads back exactly): the
 * same text for the same exact sum, however the runs were split or ordered. */
static void write_parts(FILE *f, const lb_mc_sum *sum)
{
    lb_mc_sum e;
    if (sum->special != 0.0) {
        fprintf(f, "%.17g", sum->special);
        return;
    }
    lb_mc_sum_canonical(sum, &e);
    if (e.n == 0) {
        fputc('0', f);
    }
    for (int j = 0; j < e.n; j++) {
        fprintf(f, "%s%.17g", j ? " " : "", e.part[j]);
    }
}

static void write_summary_row(FILE *f, const char *signal, double t, const lb_mc_stat *c)
{
    int none = c->count == 0;
    fprintf(f, "%s,%.17g,%ld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,", signal, t, c->count,
            lb_mc_stat_mean(c), lb_mc_stat_std(c), none ? NAN : c->min, none ? NAN : c->max,
            lb_mc_sum_round(&c->sum), lb_mc_sum_round(&c->sumsq));
    write_parts(f, &c->sum);
    fputc(',', f);
    write_parts(f, &c->sumsq);
    fputc('\n', f);
}

int mc_summary_write(const char *cmd, const char *path, const mc_summary_row *rows, int n)
{
    FILE *f = fopen(path, "w");
    int bad;
    if (!f) {
        fprintf(stderr, "limber %s: cannot write '%s': %s\n", cmd, path, strerror(errno));
        return CLI_SIM_FAILED;
    }
    fprintf(f, "%s\n", summary_header);
    for (int r = 0; r < n; r++) {
        write_summary_row(f, rows[r].signal, rows[r].time, &rows[r].cell);
    }
    errno = 0;
    bad = fflush(f) != 0 || ferror(f);
    bad = fclose(f) != 0 || bad;
    if (bad) {
        fprintf(stderr, "limber %s: cannot write '%s': %s\n", cmd, path,
                strerror(errno ? errno : EIO));
        return CLI_SIM_FAILED;
    }
    return CLI_OK;
}

static int parse_double(const char *s, double *out)
{
    char *end = NULL;
    *out = strtod(s, &end);
    return end != s && *end == 0;
}

/* A partials field: numbers separated by spaces, added exactly. */
static int parse_parts(char *s, lb_mc_sum *e)
{
    memset(e, 0, sizeof *e);
    for (char *tok = s; *tok;) {
        char *end = NULL;
        double x = strtod(tok, &end);
        if (end == tok || (*end != ' ' && *end != 0)) {
            return 0;
        }
        lb_mc_sum_add(e, x);
        tok = *end ? end + 1 : end;
    }
    return 1;
}

/* One summary line into r; 0 when it is malformed. The line is cut up in place. */
static int parse_row(char *line, mc_summary_row *r)
{
    char *f[SUMMARY_FIELDS];
    int n = 0;
    char *end = NULL;
    for (char *p = line; n < SUMMARY_FIELDS; n++) {
        f[n] = p;
        p = strchr(p, ',');
        if (!p) {
            n++;
            break;
        }
        *p++ = 0;
    }
    if (n != SUMMARY_FIELDS || strchr(f[SUMMARY_FIELDS - 1], ',')) {
        return 0;
    }
    lb_mc_stat_init(&r->cell);
    errno = 0;
    r->cell.count = strtol(f[2], &end, 10);
    if (end == f[2] || *end != 0 || errno != 0 || r->cell.count < 0 ||
        !parse_double(f[1], &r->time) || !parse_double(f[5], &r->cell.min) ||
        !parse_double(f[6], &r->cell.max) || !parse_parts(f[9], &r->cell.sum) ||
        !parse_parts(f[10], &r->cell.sumsq)) {
        return 0;
    }
    r->signal = strdup(f[0]);
    return r->signal != NULL;
}

int mc_summary_read(const char *path, mc_summary_row **rows, int *n)
{
    FILE *f = fopen(path, "r");
    char *line = NULL;
    size_t cap = 0;
    ssize_t len;
    int lineno = 0, rc = CLI_OK;
    if (!f) {
        fprintf(stderr, "limber mc-merge: cannot read '%s': %s\n", path, strerror(errno));
        return CLI_BAD_INPUT;
    }
    while (rc == CLI_OK && (len = getline(&line, &cap, f)) >= 0) {
        mc_summary_row *grown;
        lineno++;
        while (len > 0 && (line[len - 1] == '\n' || line[len - 1] == '\r')) {
            line[--len] = 0;
        }
        if (lineno == 1) {
            if (strcmp(line, summary_header) != 0) {
                fprintf(stderr, "limber mc-merge: %s:1: not a limber mc summary (header '%s')\n",
                        path, line);
                rc = CLI_BAD_INPUT;
            }
            continue;
        }
        grown = realloc(*rows, (size_t)(*n + 1) * sizeof *grown);
        if (!grown) {
            fprintf(stderr, "limber mc-merge: out of memory\n");
            rc = CLI_BAD_INPUT;
            break;
        }
        *rows = grown;
        if (!parse_row(line, &(*rows)[*n])) {
            fprintf(stderr, "limber mc-merge: %s:%d: malformed summary row\n", path, lineno);
            rc = CLI_BAD_INPUT;
            break;
        }
        (*n)++;
    }
    if (rc == CLI_OK && lineno == 0) {
        fprintf(stderr, "limber mc-merge: '%s' is empty\n", path);
        rc = CLI_BAD_INPUT;
    }
    free(line);
    fclose(f);
    return rc;
}
