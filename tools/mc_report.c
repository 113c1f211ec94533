/*
 * The campaign's report of its metrics and envelopes (docs/montecarlo.md, "Metrics and
 * envelopes"), computed from the runs' rows once every run is in (tools/mc_results.c): the
 * rows come sorted by run, so the numbers depend on the set of runs only, not on how they were
 * spread over threads, ranks or shards. Percentiles are exact order statistics of the values
 * (linear between the closest ranks); means and standard deviations come from exact sums.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/mc.h"
#include "tools/sidecar.h"

static void num(FILE *f, double v)
{
    fprintf(f, "%.17g", v);
}

static void json_num(FILE *f, double v)
{
    if (isfinite(v)) {
        fprintf(f, "%.17g", v);
    } else {
        fputs("null", f);
    }
}

/* Column col of every successful row, into v and run (n of them). */
static long gather(const mc_results *r, int col, double *v, long *run)
{
    long n = 0;
    for (long k = 0; k < r->n_rows; k++) {
        if (r->rows[k].code == CLI_OK) {
            v[n] = r->rows[k].v[col];
            run[n++] = r->rows[k].run;
        }
    }
    return n;
}

static int open_out(const char *path, FILE **f, char **tmp)
{
    *f = cli_atomic_open(path, tmp);
    if (!*f) {
        fprintf(stderr, "limber mc: cannot write '%s': %s\n", path, strerror(errno));
        return CLI_SIM_FAILED;
    }
    return CLI_OK;
}

static int close_out(FILE *f, char *tmp, const char *path)
{
    int err = cli_atomic_commit(f, tmp, path);
    if (err != 0) {
        fprintf(stderr, "limber mc: cannot write '%s': %s\n", path, strerror(err));
        return CLI_SIM_FAILED;
    }
    return CLI_OK;
}

static char *out_path(const mc_args *a, const char *stem, const char *ext)
{
    size_t len = strlen(a->dir) + strlen(stem) + 80;
    char *p = malloc(len);
    if (p && a->n_shards == 0) {
        snprintf(p, len, "%s/%s.%s", a->dir, stem, ext); /* merged by limber mc-merge */
    } else if (p) {
        snprintf(p, len, "%s/%s_%ldof%ld.%s", a->dir, stem, a->shard, a->n_shards, ext);
    }
    return p;
}

static int write_metrics(const mc_results *r, const mc_args *a, long n_runs, const mc_column *cs,
                         const double *pct)
{
    char *csv = out_path(a, "metrics", "csv"), *json = out_path(a, "metrics", "json"), *tmp = NULL;
    FILE *f;
    int rc = csv && json ? CLI_OK : CLI_SIM_FAILED;
    if (rc == CLI_OK) {
        rc = open_out(csv, &f, &tmp);
    }
    if (rc == CLI_OK) {
        fputs("metric,count,missing,mean,std,min,min_run,max,max_run", f);
        for (int j = 0; j < a->n_pct; j++) {
            fprintf(f, ",p%.17g", a->pct[j]);
        }
        fputc('\n', f);
        for (int k = 0; k < a->n_metrics; k++) {
            const mc_column *c = &cs[k];
            int none = c->stat.count == 0;
            fprintf(f, "%s,%ld,%ld,", a->metrics[k].name, c->stat.count, c->missing);
            num(f, lb_mc_stat_mean(&c->stat));
            fputc(',', f);
            num(f, lb_mc_stat_std(&c->stat));
            fputc(',', f);
            num(f, none ? NAN : c->stat_min);
            fprintf(f, none ? "," : ",%ld", c->min_run);
            fputc(',', f);
            num(f, none ? NAN : c->stat_max);
            fprintf(f, none ? "," : ",%ld", c->max_run);
            for (int j = 0; j < a->n_pct; j++) {
                fputc(',', f);
                num(f, pct[k * a->n_pct + j]);
            }
            fputc('\n', f);
        }
        rc = close_out(f, tmp, csv);
    }
    if (rc == CLI_OK) {
        rc = open_out(json, &f, &tmp);
    }
    if (rc == CLI_OK) {
        fprintf(f, "{\n  \"runs\": %ld,\n  \"ok\": %ld,\n  \"failed\": %ld,\n  \"percentiles\": [",
                n_runs, r->n_ok, r->n_failed);
        for (int j = 0; j < a->n_pct; j++) {
            fprintf(f, "%s%.17g", j ? ", " : "", a->pct[j]);
        }
        fputs("],\n  \"metrics\": [", f);
        for (int k = 0; k < a->n_metrics; k++) {
            const mc_column *c = &cs[k];
            int none = c->stat.count == 0;
            fputs(k ? ",\n    {\"name\": " : "\n    {\"name\": ", f);
            cli_json_string(f, a->metrics[k].name);
            fputs(", \"definition\": ", f);
            cli_json_string(f, a->metrics[k].text);
            fprintf(f, ", \"count\": %ld, \"missing\": %ld, \"mean\": ", c->stat.count, c->missing);
            json_num(f, lb_mc_stat_mean(&c->stat));
            fputs(", \"std\": ", f);
            json_num(f, lb_mc_stat_std(&c->stat));
            fputs(", \"min\": ", f);
            json_num(f, none ? NAN : c->stat_min);
            fputs(none ? ", \"min_run\": null" : ", \"min_run\": ", f);
            if (!none) {
                fprintf(f, "%ld", c->min_run);
            }
            fputs(", \"max\": ", f);
            json_num(f, none ? NAN : c->stat_max);
            fputs(none ? ", \"max_run\": null" : ", \"max_run\": ", f);
            if (!none) {
                fprintf(f, "%ld", c->max_run);
            }
            fputs(", \"percentiles\": [", f);
            for (int j = 0; j < a->n_pct; j++) {
                fputs(j ? ", " : "", f);
                json_num(f, pct[k * a->n_pct + j]);
            }
            fputs("]}", f);
        }
        fputs(a->n_metrics ? "\n  ]\n}\n" : "]\n}\n", f);
        rc = close_out(f, tmp, json);
    }
    free(csv);
    free(json);
    return rc;
}

/* envelope_<I>of<K>.csv: one row per envelope instant; per signal S its S.min, S.pP ..., S.max,
 * S.mean over the successful runs (a CSV limber plot draws). */
static int write_envelope(const mc_results *r, const mc_args *a, double *v, long *run)
{
    char *path = out_path(a, "envelope", "csv"), *tmp = NULL;
    int base = a->n_vary + a->n_metrics, rc;
    double *pct = malloc((size_t)a->n_pct * sizeof *pct + 1);
    FILE *f;
    if (!path || !pct) {
        free(path);
        free(pct);
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_SIM_FAILED;
    }
    rc = open_out(path, &f, &tmp);
    if (rc == CLI_OK) {
        fputs("time", f);
        for (int j = 0; j < a->n_env; j++) {
            fprintf(f, ",%s.min", a->env[j]);
            for (int q = 0; q < a->n_pct; q++) {
                fprintf(f, ",%s.p%.17g", a->env[j], a->pct[q]);
            }
            fprintf(f, ",%s.max,%s.mean", a->env[j], a->env[j]);
        }
        fputc('\n', f);
        for (int k = 0; k < a->n_env_at && rc == CLI_OK; k++) {
            num(f, a->env_at[k]);
            for (int j = 0; j < a->n_env; j++) {
                mc_column c;
                long n = gather(r, base + k * a->n_env + j, v, run);
                if (mc_column_stats(v, run, n, a->pct, a->n_pct, &c, pct) != 0) {
                    rc = CLI_SIM_FAILED;
                    break;
                }
                fputc(',', f);
                num(f, c.stat.count ? c.stat_min : NAN);
                for (int q = 0; q < a->n_pct; q++) {
                    fputc(',', f);
                    num(f, pct[q]);
                }
                fputc(',', f);
                num(f, c.stat.count ? c.stat_max : NAN);
                fputc(',', f);
                num(f, lb_mc_stat_mean(&c.stat));
            }
            fputc('\n', f);
        }
        if (rc == CLI_OK) {
            rc = close_out(f, tmp, path);
        } else {
            fclose(f);
            remove(tmp);
            free(tmp);
            fprintf(stderr, "limber mc: out of memory\n");
        }
    }
    free(pct);
    free(path);
    return rc;
}

int mc_report_write(const mc_results *r, const mc_args *a, long n_runs)
{
    double *v = malloc((size_t)r->n_rows * sizeof *v + 1);
    long *run = malloc((size_t)r->n_rows * sizeof *run + 1);
    mc_column *cs = calloc((size_t)a->n_metrics + 1, sizeof *cs);
    double *pct = malloc((size_t)a->n_metrics * (size_t)a->n_pct * sizeof *pct + 1);
    int rc = v && run && cs && pct ? CLI_OK : CLI_SIM_FAILED;
    for (int k = 0; rc == CLI_OK && k < a->n_metrics; k++) {
        long n = gather(r, a->n_vary + k, v, run);
        if (mc_column_stats(v, run, n, a->pct, a->n_pct, &cs[k], pct + k * a->n_pct) != 0) {
            rc = CLI_SIM_FAILED;
        }
    }
    if (rc != CLI_OK) {
        fprintf(stderr, "limber mc: out of memory\n");
    }
    if (rc == CLI_OK && a->n_metrics > 0) {
        rc = write_metrics(r, a, n_runs, cs, pct);
    }
    if (rc == CLI_OK && a->n_env > 0) {
        rc = write_envelope(r, a, v, run);
    }
    free(v);
    free(run);
    free(cs);
    free(pct);
    return rc;
}
