/*
 * limber mc FILE --runs N [options]: Monte Carlo campaigns; limber mc-merge DIR: shard summaries.
 *
 * Run i of a campaign is a pure function of the command line and i: its noise seed is S + i, and
 * each --vary parameter is drawn by a counter-based generator keyed by (S, i, name). So run i
 * writes the same files whichever machine (--shard), thread (--jobs) or order runs it. Each run
 * has its own context, model and system (contexts never interact, so threads may each own one).
 * A shard's summary keeps its sums exactly, as non-overlapping partials (Shewchuk's expansions,
 * as in Python's math.fsum), so that merging the shard summaries gives bit for bit the summary
 * one machine running every run would write, whatever the split. Details: docs/montecarlo.md.
 */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "tools/cli.h"
#include "tools/mc_campaign.h"
#include "tools/mc_dist.h"
#include "tools/sidecar.h"

/* ---- exact sums ---------------------------------------------------------------------------- */

/* Non-overlapping partials never number more than a few unless the terms span about 2000
 * binary orders of magnitude; past this count the two smallest are folded (inexact). */
#define EXACT_PARTS 40

typedef struct exact_sum {
    int n;
    double part[EXACT_PARTS]; /* non-overlapping, increasing magnitude; their sum is exact */
    double special;           /* sum of the non-finite terms (and overflows); 0 when none */
} exact_sum;

/* Add x without rounding (Shewchuk's grow-expansion, the msum of Python's math.fsum). */
static void exact_add(exact_sum *e, double x)
{
    int k = 0;
    if (!isfinite(x)) {
        e->special += x;
        return;
    }
    for (int j = 0; j < e->n; j++) {
        double y = e->part[j], hi, lo;
        if (fabs(x) < fabs(y)) {
            double t = x;
            x = y;
            y = t;
        }
        hi = x + y;
        lo = y - (hi - x);
        if (lo != 0.0) {
            e->part[k++] = lo;
        }
        x = hi;
    }
    if (!isfinite(x)) {
        e->special += x; /* the sum left the range of doubles */
        e->n = 0;
        return;
    }
    if (k == EXACT_PARTS) {
        e->part[1] += e->part[0];
        memmove(e->part, e->part + 1, (size_t)(k - 1) * sizeof e->part[0]);
        k--;
    }
    e->part[k++] = x;
    e->n = k;
}

/* a * b without rounding: the product and its error (fma) as two terms. */
static void exact_add_product(exact_sum *e, double a, double b)
{
    double p = a * b;
    exact_add(e, p);
    if (isfinite(p)) {
        exact_add(e, fma(a, b, -p));
    }
}

/* The exact sum rounded once to the nearest double (the last step of math.fsum). */
static double exact_round(const exact_sum *e)
{
    int n = e->n;
    double hi = 0.0, lo = 0.0;
    if (e->special != 0.0) {
        return e->special; /* also NAN, which compares unequal to 0 */
    }
    if (n == 0) {
        return 0.0;
    }
    hi = e->part[--n];
    while (n > 0) {
        double x = hi, y = e->part[--n];
        hi = x + y;
        lo = y - (hi - x);
        if (lo != 0.0) {
            break;
        }
    }
    /* Round half to even needs the sign of what lies below lo. */
    if (n > 0 && ((lo < 0.0 && e->part[n - 1] < 0.0) || (lo > 0.0 && e->part[n - 1] > 0.0))) {
        double y = lo * 2.0, x = hi + y;
        if (y == x - hi) {
            hi = x;
        }
    }
    return hi;
}

/* What remains of the exact sum after taking hi away, rounded: the low half of a
 * double-double. */
static double exact_rest(const exact_sum *e, double hi)
{
    exact_sum r = *e;
    exact_add(&r, -hi);
    return exact_round(&r);
}

/* ---- statistics of one signal element at one instant --------------------------------------- */

typedef struct mc_cell {
    long count;
    exact_sum sum, sumsq;
    double min, max; /* NAN once a NAN was seen */
} mc_cell;

static void cell_init(mc_cell *c)
{
    memset(c, 0, sizeof *c);
    c->min = INFINITY;
    c->max = -INFINITY;
}

static void cell_minmax(mc_cell *c, double lo, double hi)
{
    if (isnan(lo) || isnan(hi) || isnan(c->min)) {
        c->min = c->max = NAN;
        return;
    }
    c->min = lo < c->min ? lo : c->min;
    c->max = hi > c->max ? hi : c->max;
}

static void cell_add(mc_cell *c, double x)
{
    c->count++;
    exact_add(&c->sum, x);
    exact_add_product(&c->sumsq, x, x);
    cell_minmax(c, x, x);
}

static void cell_merge(mc_cell *into, const mc_cell *from)
{
    if (from->count == 0) {
        return;
    }
    into->count += from->count;
    for (int j = 0; j < from->sum.n; j++) {
        exact_add(&into->sum, from->sum.part[j]);
    }
    for (int j = 0; j < from->sumsq.n; j++) {
        exact_add(&into->sumsq, from->sumsq.part[j]);
    }
    into->sum.special += from->sum.special;
    into->sumsq.special += from->sumsq.special;
    cell_minmax(into, from->min, from->max);
}

/* Every statistic below is a function of the exact sums and the count only: the same numbers
 * whatever order the runs were added in. */
static double cell_mean(const mc_cell *c)
{
    double n = (double)c->count, hi;
    if (c->count == 0) {
        return NAN;
    }
    hi = exact_round(&c->sum);
    if (!isfinite(hi)) {
        return hi;
    }
    return hi / n + exact_rest(&c->sum, hi) / n;
}

/* The sample standard deviation (divisor n - 1). n * sumsq - sum^2 is formed exactly, so the
 * cancellation of a large mean against a small spread costs nothing. */
static double cell_std(const mc_cell *c)
{
    double n = (double)c->count;
    exact_sum d;
    if (c->count < 2 || c->sum.special != 0.0 || c->sumsq.special != 0.0) {
        return NAN;
    }
    memset(&d, 0, sizeof d);
    for (int j = 0; j < c->sumsq.n; j++) {
        exact_add_product(&d, n, c->sumsq.part[j]);
    }
    for (int j = 0; j < c->sum.n; j++) {
        for (int k = 0; k < c->sum.n; k++) {
            exact_add_product(&d, -c->sum.part[j], c->sum.part[k]);
        }
    }
    return sqrt(fmax(exact_round(&d) / (n * (n - 1.0)), 0.0));
}

/* ---- the summary file ------------------------------------------------------------------------ */

static const char summary_header[] =
    "signal,time,count,mean,std,min,max,sum,sumsq,sum_parts,sumsq_parts";
enum { SUMMARY_FIELDS = 11 };

/* The exact sum as its partials separated by spaces (%.17g reads back exactly). */
static void write_parts(FILE *f, const exact_sum *e)
{
    if (e->special != 0.0) {
        fprintf(f, "%.17g", e->special);
        return;
    }
    if (e->n == 0) {
        fputc('0', f);
    }
    for (int j = 0; j < e->n; j++) {
        fprintf(f, "%s%.17g", j ? " " : "", e->part[j]);
    }
}

static void write_summary_row(FILE *f, const char *signal, double t, const mc_cell *c)
{
    int none = c->count == 0;
    fprintf(f, "%s,%.17g,%ld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,", signal, t, c->count,
            cell_mean(c), cell_std(c), none ? NAN : c->min, none ? NAN : c->max,
            exact_round(&c->sum), exact_round(&c->sumsq));
    write_parts(f, &c->sum);
    fputc(',', f);
    write_parts(f, &c->sumsq);
    fputc('\n', f);
}

/* One row of a summary: a signal element at an instant. */
typedef struct summary_row {
    char *signal;
    double time;
    mc_cell cell;
} summary_row;

/* Returns CLI_OK, or CLI_SIM_FAILED with the message printed. */
static int write_summary(const char *cmd, const char *path, const summary_row *rows, int n)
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

/* ---- --vary: a distribution's text (tools/mc_dist.h draws it) -------------------------------- */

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
static int parse_numbers(mc_param *p, const char *s, const char *end)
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
static int find_kind(mc_param *p, const char *s, const char *end)
{
    s = skip_spaces(s);
    while (end > s && (end[-1] == ' ' || end[-1] == '\t')) {
        end--;
    }
    if (mc_dist_kind_of(s, (size_t)(end - s), &p->d.kind)) {
        return CLI_OK;
    }
    fprintf(stderr, "limber mc: --vary %s: unknown distribution '%.*s'; use %s\n", p->name,
            (int)(end - s), s, mc_dist_forms());
    return CLI_BAD_INPUT;
}

/* The numbers make sense for the distribution. */
static int check_vary(const mc_param *p)
{
    char err[512];
    int bad = mc_dist_check(&p->d, err, sizeof err);
    if (bad) {
        fprintf(stderr, "limber mc: --vary %s: %s", p->name, err);
        if (bad == 2 && p->d.kind != MC_DIST_LIST && p->d.kind != MC_DIST_DISCRETE) {
            fprintf(stderr, " in '%s'", p->text);
        }
        fputc('\n', stderr);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

/* NAME=KIND(NUMBER,NUMBER,...), spaces allowed around the numbers. */
static int parse_vary(mc_param *p, const char *text)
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
        fprintf(stderr, "limber mc: --vary %s: expected %s, got '%s'\n", p->name, mc_dist_forms(),
                p->text);
        return CLI_BAD_INPUT;
    }
    if (find_kind(p, p->text, open) != CLI_OK || parse_numbers(p, open + 1, close) != CLI_OK) {
        return CLI_BAD_INPUT;
    }
    return check_vary(p);
}

/* ---- options --------------------------------------------------------------------------------- */

typedef struct mc_args {
    const char *file, *dir;
    long runs;
    double seed;
    long shard, n_shards;
    long jobs;
    cli_common c; /* c.sim: the command line's settings (NAN or NULL where not given); c.edits:
                   * --set and --log in command-line order; c.plugins */
    lb_sim_options opts; /* c.sim, as every run starts from it */
    mc_param *vary; /* the dispersed parameters */
    int n_vary;
    mc_corr corr; /* corr.n = 0: none correlated */
    const char *campaign; /* --campaign FILE */
    mc_campaign_file cf;  /* its contents (what the runs use is moved or pointed to) */
    double *at; /* every --stats-at list, joined */
    int n_at;
    cli_limits limits; /* --limit, --max-abs (the output limit is per run's CSV) */
} mc_args;

static int parse_seed(const char *cmd, const char *opt, const char *text, void *dst)
{
    mc_args *a = dst;
    if (!cli_number(cmd, opt, text, &a->seed)) {
        return CLI_BAD_INPUT;
    }
    if (!(a->seed >= 0 && a->seed <= 9007199254740992.0 && a->seed == floor(a->seed))) {
        fprintf(stderr, "limber mc: --seed needs a whole number from 0 to 2^53, got '%s'\n", text);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

static int parse_shard(const char *cmd, const char *opt, const char *text, void *dst)
{
    mc_args *a = dst;
    char *end = NULL;
    const char *k;
    (void)cmd;
    (void)opt;
    errno = 0;
    a->shard = strtol(text, &end, 10);
    if (end == text || *end != '/' || errno != 0) {
        goto bad;
    }
    k = end + 1;
    a->n_shards = strtol(k, &end, 10);
    if (end == k || *end != 0 || errno != 0 || a->n_shards < 1 || a->n_shards > 1000000000L ||
        a->shard < 0 || a->shard >= a->n_shards) {
        goto bad;
    }
    return CLI_OK;
bad:
    fprintf(stderr, "limber mc: --shard needs I/K with 0 <= I < K (for example 0/4), got '%s'\n",
            text);
    return CLI_BAD_INPUT;
}

/* Append the times of one --stats-at list ("1,2.5,10"). */
static int parse_times(const char *cmd, const char *opt, const char *text, void *dst)
{
    mc_args *a = dst;
    return cli_parse_times(cmd, opt, text, &a->at, &a->n_at);
}

static int add_vary(const char *cmd, const char *opt, const char *text, void *dst)
{
    mc_args *a = dst;
    mc_param *grown = realloc(a->vary, (size_t)(a->n_vary + 1) * sizeof *grown);
    (void)opt;
    if (!grown) {
        fprintf(stderr, "limber %s: out of memory\n", cmd);
        return CLI_BAD_INPUT;
    }
    a->vary = grown;
    memset(&a->vary[a->n_vary], 0, sizeof a->vary[0]);
    return parse_vary(&a->vary[a->n_vary++], text);
}

#define MC(field) offsetof(mc_args, field)

static const cli_opt mc_opts[] = {
    {.name = "runs", .kind = CLI_WHOLE, .metavar = "N", .offset = MC(runs), .min = 1,
     .max = 1000000000L, .help = "number of runs of the campaign (run i for 0 <= i < N)"},
    {.name = "seed", .kind = CLI_CUSTOM, .metavar = "S", .parse = parse_seed,
     .help = "campaign seed (default 1): run i uses noise seed S + i"},
    {.name = "vary", .kind = CLI_CUSTOM, .metavar = "NAME=DIST", .parse = add_vary,
     .help = "draw the top-level parameter NAME in every run; DIST is\n"
             "normal(mu,sigma), uniform(a,b), list(v1,v2,...) (run i\n"
             "takes the value i mod n of the list), truncnormal(mu,sigma,a,b),\n"
             "lognormal(mu,sigma) or discrete(v1,v2,...) (drawn, equally\n"
             "likely); repeatable"},
    {.name = "campaign", .kind = CLI_STRING, .metavar = "FILE.xml", .offset = MC(campaign),
     .help = "read the runs, seed, dispersions, correlation and settings\n"
             "from a campaign file; the command line overrides it"},
    {.name = "shard", .kind = CLI_CUSTOM, .metavar = "I/K", .parse = parse_shard,
     .help = "run only the runs with i mod K = I (default 0/1)"},
    {.name = "jobs", .kind = CLI_WHOLE, .metavar = "J", .offset = MC(jobs), .min = 1, .max = 256,
     .help = "run J runs at a time, in threads (default 1)"},
    {.name = "output", .letter = 'o', .kind = CLI_STRING, .metavar = "DIR", .offset = MC(dir),
     .help = "output folder (default mc), created when missing:\n"
             "run_<i>.csv, run_<i>.json, summary_<I>of<K>.csv"},
    {.kind = CLI_INCLUDE, .include = cli_opts_log},
    {.name = "stats-at", .kind = CLI_CUSTOM, .metavar = "T1,T2,...", .parse = parse_times,
     .help = "summary instants (default: each run's last row);\nrepeatable"},
    {.name = "set", .kind = CLI_LIST, .metavar = "NAME=EXPR", .common = 1,
     .offset = offsetof(cli_common, edits),
     .help = "override a top-level parameter in every run; repeatable"},
    {.kind = CLI_INCLUDE, .include = cli_opts_times},
    {.kind = CLI_INCLUDE, .include = cli_opts_solver},
    {.kind = CLI_INCLUDE, .include = cli_opts_plugin},
    {.kind = CLI_INCLUDE, .include = cli_opts_quiet},
    CLI_LIMIT_OPT(mc_args, limits),
    CLI_MAX_ABS_OPT(mc_args, limits),
    {0}};

#undef MC

const cli_command cli_cmd_mc = {
    .name = "mc",
    .synopsis = "FILE --runs N [options]",
    .summary = "Monte Carlo runs, shardable across machines",
    .opts = mc_opts,
    .epilog = "The solver and time options are as for limber run. limber mc-merge DIR merges\n"
              "the shard summaries.\n",
    .pos_name = "diagram file",
    .min_pos = 1,
    .max_pos = 1};

/* A name given twice, or both fixed by --set and drawn by --vary, is a mistake. */
static int check_names(const mc_args *a)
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

/* ---- the campaign file, under the command line ------------------------------------------------ */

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

static int find_vary(const mc_param *p, int n, const char *name)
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
    const char **val = malloc((size_t)n * sizeof *val + 1), **opt = malloc((size_t)n * sizeof *opt + 1);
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
                    fprintf(stderr, "%s: error: '%s' is both dispersed and fixed by a <set>\n",
                            f->vary[k].where, f->vary[k].name);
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
        if (!mc_dist_is_normal_family(a->vary[j].d.kind)) {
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
    if (n > 0 && mc_corr_factor(n, a->corr.L, a->corr.L, err, sizeof err) != 0) {
        fprintf(stderr, "%s: error: %s\n", f->corr_where, err);
        return CLI_BAD_INPUT;
    }
    a->corr.n = n;
    return CLI_OK;
}

/* Whatever the command line leaves unset comes from the campaign file. */
static int merge_campaign(mc_args *a)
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
        mc_param *grown;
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
    return f->n_corr > 0 ? merge_correlation(a) : CLI_OK;
}

static int parse_args(int argc, char **argv, mc_args *a)
{
    int rc = cli_opts_parse(&cli_cmd_mc, argc, argv, a, &a->c);
    if (rc != CLI_OK) {
        return rc;
    }
    a->file = a->c.args.val[0];
    rc = check_names(a); /* the command line's own, before the file's are added */
    if (rc == CLI_OK && a->campaign) {
        rc = mc_campaign_read(a->campaign, &a->cf);
        rc = rc == CLI_OK ? merge_campaign(a) : rc;
    }
    if (rc != CLI_OK) {
        return rc;
    }
    a->dir = a->dir ? a->dir : "mc";
    a->seed = isnan(a->seed) ? 1 : a->seed;
    a->jobs = a->jobs ? a->jobs : 1;
    a->opts = a->c.sim;
    a->opts.max_abs = a->limits.max_abs;
    if (a->runs == 0) {
        fprintf(stderr, "limber mc: --runs N is required\n");
        return CLI_BAD_INPUT;
    }
    if (a->seed + (double)(a->runs - 1) > 9007199254740992.0) {
        fprintf(stderr, "limber mc: the noise seeds S + i pass 2^53 (--seed %.17g, --runs %ld)\n",
                a->seed, a->runs);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

/* ---- the model --------------------------------------------------------------------------- */

/* A context with the plugins and the limits of the command line. */
static lb_context *mc_context(const mc_args *a)
{
    lb_context *ctx = cli_context_with(&a->c.plugins);
    cli_limits_apply(ctx, &a->limits);
    return ctx;
}

/* The diagram with --set and --log applied; NULL (message printed) on failure. */
static lb_model *load_model(lb_context *ctx, const mc_args *a)
{
    lb_model *m = cli_load(ctx, a->file);
    if (m && cli_model_edits("mc", m, &a->c.edits) != CLI_OK) {
        lb_model_destroy(m);
        m = NULL;
    }
    return m;
}

/* A --vary of a name the diagram lacks would vary nothing. */
static int check_vary_names(const lb_model *m, const mc_args *a)
{
    for (int k = 0; k < a->n_vary; k++) {
        if (!lb_model_has_param(m, a->vary[k].name) && a->vary[k].where) {
            fprintf(stderr, "%s: error: the diagram has no top-level parameter '%s'\n",
                    a->vary[k].where, a->vary[k].name);
            return CLI_BAD_INPUT;
        }
        if (!lb_model_has_param(m, a->vary[k].name)) {
            fprintf(stderr, "limber mc: --vary %s: the diagram has no top-level parameter '%s'\n",
                    a->vary[k].name, a->vary[k].name);
            return CLI_BAD_INPUT;
        }
    }
    return CLI_OK;
}

/* Load and compile the diagram once as given (--set, --log), before any run, so that a bad
 * diagram or option exits with 2 at once instead of failing N runs. Loading it in the main
 * thread first also initializes the XML reader before threads use it. */
static int validate(const mc_args *a)
{
    lb_context *ctx = mc_context(a);
    lb_model *m = ctx ? load_model(ctx, a) : NULL;
    lb_system *sys = NULL;
    int rc = m ? CLI_OK : CLI_BAD_INPUT;
    lb_diag d;
    lb_diag_clear(&d);
    if (rc == CLI_OK && lb_system_compile(ctx, m, &sys, &d) != LB_OK) {
        cli_print_diag(&d);
        rc = CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        /* The command line's settings over the file's, checked as every run will, and the
         * size of one run's CSV. */
        if (lb_system_check_output(sys, &a->opts, CLI_CSV_VALUE_BYTES, &d) != LB_OK) {
            cli_print_diag(&d);
            rc = CLI_BAD_INPUT;
        }
    }
    lb_system_destroy(sys);
    if (rc == CLI_OK) {
        rc = check_vary_names(m, a);
    }
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    return rc;
}

/* ---- one run's sink: the CSV, and the values at the statistics instants ------------------------
 */

typedef struct mc_sink {
    cli_csv csv;
    lb_sink out; /* the CSV sink this one wraps */
    const double *at;
    int n_at;  /* 0: the statistics are taken at the last row */
    int n_pts; /* max(1, n_at) */
    int n_values;
    char **cols; /* the column names, n_values */
    double *prev, prev_t;
    int have_prev;
    double *val; /* n_pts rows of n_values */
    unsigned char *got;
    int oom;
} mc_sink;

static void free_names(char **names, int n)
{
    for (int i = 0; names && i < n; i++) {
        free(names[i]);
    }
    free(names);
}

static void sink_free(mc_sink *s)
{
    cli_csv_free(&s->csv);
    free_names(s->cols, s->n_values);
    free(s->prev);
    free(s->val);
    free(s->got);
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
    if (s->out.begin(s->out.user, n, names, widths) != 0) {
        return -1;
    }
    if (build_columns(s, n, names, widths) != 0) {
        s->oom = 1;
        return -1;
    }
    return 0;
}

static int same_instant(double a, double b)
{
    return fabs(a - b) <= 1e-9 * fmax(1.0, fmax(fabs(a), fabs(b)));
}

/* Each --stats-at instant takes the row at that instant, or interpolates linearly between the
 * two rows around it. */
static int sink_row(void *user, double t, const double *v, int n)
{
    mc_sink *s = user;
    if (s->out.row(s->out.user, t, v, n) != 0) {
        return -1;
    }
    for (int k = 0; k < s->n_at; k++) {
        double *dst = s->val + (size_t)k * (size_t)s->n_values;
        double T = s->at[k];
        if (s->got[k]) {
            continue;
        }
        if (same_instant(t, T)) {
            memcpy(dst, v, (size_t)n * sizeof *v);
            s->got[k] = 1;
        } else if (t > T && s->have_prev && T > s->prev_t) {
            double w = (T - s->prev_t) / (t - s->prev_t);
            for (int j = 0; j < n; j++) {
                dst[j] = s->prev[j] + w * (v[j] - s->prev[j]);
            }
            s->got[k] = 1;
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
    cli_csv_sink(&s->csv, f, &s->out);
    s->at = a->at;
    s->n_at = a->n_at;
    s->n_pts = a->n_at > 0 ? a->n_at : 1;
}

/* ---- the campaign --------------------------------------------------------------------------- */

typedef struct mc_campaign {
    const mc_args *a;
    pthread_mutex_t lock;           /* guards everything below, and the order of lines on stderr */
    long next, n_runs;              /* the next position in the shard's runs, and their number */
    long n_ok, n_failed, n_refused; /* refused: failed before the simulation began */
    int n_cols;
    char **cols;
    int cols_differ, oom, setup_failed;
    int n_pts;
    mc_cell *cells;  /* n_cols x n_pts */
    long end_run;    /* without --stats-at: the lowest successful run, whose last time ... */
    double end_time; /* ... is the summary's time */
    /* Without --vary every run simulates the same compiled system (only the noise seed differs):
     * it is compiled once, before the workers start, and shared by all of them (a compiled
     * system is immutable, so threads may run it at once). */
    const lb_system *shared;
    long n_compiles;
    cli_progress progress; /* runs done, on a terminal */
} mc_campaign;

typedef struct run_outcome {
    int code;    /* the run's exit code, as limber run would give */
    int started; /* the simulation began (the CSV header was written) */
    int compiled;
    unsigned long long hash;
    lb_sim_stats stats;
    char status[2048]; /* "ok", or the first error */
} run_outcome;

static void run_fail(run_outcome *r, int code, const char *msg)
{
    if (r->code == CLI_OK) {
        r->code = code;
        snprintf(r->status, sizeof r->status, "%s", msg);
    }
}

static void run_fail_diag(run_outcome *r, int code, const lb_diag *d)
{
    char buf[2048];
    lb_diag_format(d, buf, sizeof buf);
    run_fail(r, code, buf);
}

static void run_fail_write(run_outcome *r, const char *path, int err)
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

/* Draw this run's parameters and set them on the model (replacing the last run's). */
static void set_params(lb_model *m, const mc_args *a, long i, double *params, run_outcome *r)
{
    mc_draw_run(a->vary, a->n_vary, a->corr.n > 0 ? &a->corr : NULL, (uint64_t)a->seed,
                (uint64_t)i, params);
    for (int k = 0; k < a->n_vary && r->code == CLI_OK; k++) {
        char text[40];
        lb_diag d;
        snprintf(text, sizeof text, "%.17g", params[k]);
        if (lb_model_set_param(m, a->vary[k].name, text, &d) != LB_OK) {
            run_fail_diag(r, CLI_BAD_INPUT, &d);
        }
    }
}

/* Simulate into csv_path; the run's errors go into r. */
static void simulate(const lb_system *sys, const mc_args *a, long i, const char *csv_path,
                     mc_sink *s, run_outcome *r)
{
    lb_sim_options opts = a->opts;
    lb_sink sink;
    lb_diag d;
    lb_status st;
    FILE *f = fopen(csv_path, "w");
    if (!f) {
        run_fail_write(r, csv_path, errno);
        return;
    }
    sink_init(s, f, a);
    memset(&sink, 0, sizeof sink);
    sink.user = s;
    sink.begin = sink_begin;
    sink.row = sink_row;
    opts.seed = a->seed + (double)i;
    lb_diag_clear(&d);
    st = lb_system_simulate(sys, &opts, &sink, &r->stats, &d);
    cli_csv_flush(&s->csv); /* the rows still buffered; a failure sets csv.failed */
    r->started = s->csv.begun;
    if (s->csv.failed) {
        run_fail_write(r, csv_path, s->csv.err);
    } else if (s->oom) {
        run_fail(r, CLI_SIM_FAILED, "out of memory");
    } else if (st != LB_OK) {
        run_fail_diag(
            r, st == LB_ERR_SOLVER || st == LB_ERR_ABORTED ? CLI_SIM_FAILED : CLI_BAD_INPUT, &d);
    }
    errno = 0;
    if (fclose(f) != 0) {
        run_fail_write(r, csv_path, errno ? errno : EIO);
    }
}

/* Without --stats-at the statistics are the last row's; with it, every instant must lie
 * within the run's rows. */
static void check_points(mc_sink *s, const mc_args *a, run_outcome *r)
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
static void json_run(FILE *f, const mc_args *a, long i, const double *params, const run_outcome *r,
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

static void write_json(const mc_args *a, long i, const double *params, run_outcome *r)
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

/* The first successful run fixes the columns; later ones must log the same. Called locked. */
static int take_columns(mc_campaign *c, mc_sink *s)
{
    if (!c->cols && !c->cols_differ) {
        c->cells = calloc((size_t)s->n_values * (size_t)c->n_pts + 1, sizeof *c->cells);
        if (!c->cells) {
            c->oom = 1;
            return -1;
        }
        for (long k = 0; k < (long)s->n_values * c->n_pts; k++) {
            cell_init(&c->cells[k]);
        }
        c->cols = s->cols;
        c->n_cols = s->n_values;
        s->cols = NULL;
        return 0;
    }
    if (c->cols_differ || c->n_cols != s->n_values) {
        c->cols_differ = 1;
        return -1;
    }
    for (int k = 0; k < c->n_cols; k++) {
        if (strcmp(c->cols[k], s->cols[k]) != 0) {
            c->cols_differ = 1;
            return -1;
        }
    }
    return 0;
}

static void record(mc_campaign *c, long i, mc_sink *s, const run_outcome *r)
{
    pthread_mutex_lock(&c->lock);
    if (r->code != CLI_OK) {
        c->n_failed++;
        c->n_refused += !r->started;
        cli_progress_clear(&c->progress);
        fprintf(stderr, "limber mc: run %ld: %s\n", i, r->status);
    } else {
        c->n_ok++;
        if (take_columns(c, s) == 0) {
            for (int col = 0; col < c->n_cols; col++) {
                for (int pt = 0; pt < c->n_pts; pt++) {
                    cell_add(&c->cells[col * c->n_pts + pt], s->val[pt * c->n_cols + col]);
                }
            }
        }
        if (c->end_run < 0 || i < c->end_run) {
            c->end_run = i;
            c->end_time = s->prev_t;
        }
    }
    cli_progress_runs(&c->progress, c->n_ok + c->n_failed, c->n_failed, c->n_runs);
    pthread_mutex_unlock(&c->lock);
}

static void remove_regular(const char *path)
{
    struct stat sb;
    if (path && stat(path, &sb) == 0 && S_ISREG(sb.st_mode)) {
        remove(path);
    }
}

static void run_one(mc_campaign *c, lb_context *ctx, lb_model *m, double *params, long i)
{
    const mc_args *a = c->a;
    char *csv_path = run_path(a->dir, i, "csv");
    lb_system *sys = NULL;
    run_outcome r;
    mc_sink s;
    lb_diag d;
    memset(&r, 0, sizeof r);
    memset(&s, 0, sizeof s);
    snprintf(r.status, sizeof r.status, "ok");
    lb_diag_clear(&d);
    if (!csv_path) {
        run_fail(&r, CLI_SIM_FAILED, "out of memory");
    }
    if (c->shared) {
        r.compiled = 1;
        r.hash = lb_system_hash(c->shared);
        simulate(c->shared, a, i, csv_path, &s, &r);
    } else {
        set_params(m, a, i, params, &r);
        if (r.code == CLI_OK && lb_system_compile(ctx, m, &sys, &d) != LB_OK) {
            run_fail_diag(&r, CLI_BAD_INPUT, &d);
        }
        pthread_mutex_lock(&c->lock);
        c->n_compiles += sys != NULL;
        pthread_mutex_unlock(&c->lock);
        if (r.code == CLI_OK) {
            r.compiled = 1;
            r.hash = lb_system_hash(sys);
            simulate(sys, a, i, csv_path, &s, &r);
        }
        lb_system_destroy(sys);
    }
    if (!r.started) {
        remove_regular(csv_path); /* a run that never began leaves no CSV, as limber run */
    }
    check_points(&s, a, &r);
    write_json(a, i, params, &r);
    record(c, i, &s, &r);
    sink_free(&s);
    free(csv_path);
}

/* The next run of the shard (i = I + k K), or -1 when all are taken. */
static long next_run(mc_campaign *c)
{
    long i = -1;
    pthread_mutex_lock(&c->lock);
    if (c->next < c->n_runs) {
        i = c->a->shard + c->next * c->a->n_shards;
        c->next++;
    }
    pthread_mutex_unlock(&c->lock);
    return i;
}

/* A worker owns a context and a model (with --set and --log applied) for all its runs. */
static void *worker_main(void *arg)
{
    mc_campaign *c = arg;
    lb_context *ctx = mc_context(c->a);
    lb_model *m = ctx ? load_model(ctx, c->a) : NULL;
    double *params = malloc((size_t)c->a->n_vary * sizeof *params + 1);
    if (m && params) {
        for (long i = next_run(c); i >= 0; i = next_run(c)) {
            run_one(c, ctx, m, params, i);
        }
    } else {
        pthread_mutex_lock(&c->lock);
        c->setup_failed = 1;
        pthread_mutex_unlock(&c->lock);
    }
    free(params);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    return NULL;
}

static int run_workers(mc_campaign *c)
{
    long jobs = c->a->jobs < c->n_runs ? c->a->jobs : c->n_runs;
    pthread_t threads[256];
    long started = 0;
    if (jobs <= 1) {
        worker_main(c);
        return CLI_OK;
    }
    for (; started < jobs; started++) {
        if (pthread_create(&threads[started], NULL, worker_main, c) != 0) {
            break; /* the threads already started share the remaining runs */
        }
    }
    if (started == 0) {
        worker_main(c);
    }
    for (long k = 0; k < started; k++) {
        pthread_join(threads[k], NULL);
    }
    return CLI_OK;
}

static int make_dir(const char *dir)
{
    struct stat sb;
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "limber mc: cannot create the folder '%s': %s\n", dir, strerror(errno));
        return CLI_BAD_INPUT;
    }
    if (stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
        fprintf(stderr, "limber mc: '%s' is not a folder\n", dir);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

/* The shard's rows, signal-major: every instant of the first column, then of the next. */
static int write_campaign_summary(const mc_campaign *c, const char *path, int n_cols)
{
    const mc_args *a = c->a;
    double end = c->end_run >= 0 ? c->end_time : NAN;
    summary_row *rows = malloc((size_t)n_cols * (size_t)c->n_pts * sizeof *rows + 1);
    int n = 0, rc;
    if (!rows) {
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_SIM_FAILED;
    }
    for (int col = 0; col < n_cols; col++) {
        for (int pt = 0; pt < c->n_pts; pt++, n++) {
            rows[n].signal = c->cols[col];
            rows[n].time = a->n_at > 0 ? a->at[pt] : end;
            rows[n].cell = c->cells[n];
        }
    }
    rc = write_summary("mc", path, rows, n);
    free(rows);
    return rc;
}

static int finish(mc_campaign *c)
{
    const mc_args *a = c->a;
    size_t len = strlen(a->dir) + 64;
    char *path = malloc(len);
    int rc = CLI_OK;
    if (!path) {
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_SIM_FAILED;
    }
    snprintf(path, len, "%s/summary_%ldof%ld.csv", a->dir, a->shard, a->n_shards);
    if (c->cols_differ) {
        fprintf(stderr, "limber mc: the runs log different columns (a varied parameter changes "
                        "a width?); the summary is left empty\n");
        rc = CLI_SIM_FAILED;
    } else if (c->oom) {
        fprintf(stderr, "limber mc: out of memory; the summary is left empty\n");
        rc = CLI_SIM_FAILED;
    }
    if (write_campaign_summary(c, path, rc == CLI_OK ? c->n_cols : 0) != CLI_OK) {
        rc = CLI_SIM_FAILED;
    }
    fprintf(stderr,
            "limber mc: shard %ld/%ld: %ld runs, %ld ok, %ld failed, %ld compiled system%s; "
            "summary in %s\n",
            a->shard, a->n_shards, c->n_runs, c->n_ok, c->n_failed, c->n_compiles,
            c->n_compiles == 1 ? "" : "s", path);
    free(path);
    if (c->setup_failed && c->next < c->n_runs) {
        fprintf(stderr, "limber mc: %ld runs could not be started\n", c->n_runs - c->next);
        return CLI_SIM_FAILED;
    }
    if (c->n_failed > 0 && c->n_refused == c->n_runs) {
        return CLI_BAD_INPUT; /* every run was refused before it began: the input is bad */
    }
    return c->n_failed > 0 ? CLI_SIM_FAILED : rc;
}

static int campaign(const mc_args *a)
{
    mc_campaign c;
    int rc;
    memset(&c, 0, sizeof c);
    c.a = a;
    c.n_pts = a->n_at > 0 ? a->n_at : 1;
    c.end_run = -1;
    c.n_runs = a->shard < a->runs ? (a->runs - a->shard + a->n_shards - 1) / a->n_shards : 0;
    if (pthread_mutex_init(&c.lock, NULL) != 0) {
        fprintf(stderr, "limber mc: cannot create a mutex\n");
        return CLI_SIM_FAILED;
    }
    {
        /* One compiled system for the whole campaign when no parameter varies. A compile error
         * is left to the runs, which report it as before. */
        lb_context *ctx = a->n_vary == 0 && c.n_runs > 0 ? mc_context(a) : NULL;
        lb_model *m = ctx ? load_model(ctx, a) : NULL;
        lb_system *sys = NULL;
        lb_diag d;
        lb_diag_clear(&d);
        if (m && lb_system_compile(ctx, m, &sys, &d) == LB_OK) {
            c.shared = sys;
            c.n_compiles = 1;
        }
        cli_progress_start(&c.progress, "mc", a->c.quiet);
        rc = run_workers(&c);
        cli_progress_clear(&c.progress);
        if (rc == CLI_OK) {
            rc = finish(&c);
        }
        lb_system_destroy(sys);
        lb_model_destroy(m);
        lb_context_destroy(ctx);
    }
    pthread_mutex_destroy(&c.lock);
    free_names(c.cols, c.n_cols);
    free(c.cells);
    return rc;
}

static void free_args(mc_args *a)
{
    for (int k = 0; k < a->n_vary; k++) {
        free(a->vary[k].name);
        free(a->vary[k].where);
        mc_dist_free(&a->vary[k].d);
    }
    free(a->vary);
    free(a->corr.idx);
    free(a->corr.L);
    free(a->at);
    cli_common_free(&a->c);
    mc_campaign_free(&a->cf);
}

int cmd_mc(int argc, char **argv)
{
    mc_args a;
    int rc;
    memset(&a, 0, sizeof a);
    cli_common_init(&a.c);
    a.seed = NAN; /* NAN, NULL and 0: not given (the campaign file may give them) */
    a.n_shards = 1;
    cli_limits_init(&a.limits);
    rc = parse_args(argc, argv, &a);
    if (rc == CLI_OK) {
        rc = validate(&a);
    }
    if (rc == CLI_OK) {
        rc = make_dir(a.dir);
    }
    if (rc == CLI_OK) {
        rc = campaign(&a);
    }
    free_args(&a);
    return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
}

/* ---- limber mc-merge ---------------------------------------------------------------------------
 */

typedef struct merge_table {
    summary_row *rows;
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

static int parse_double(const char *s, double *out)
{
    char *end = NULL;
    *out = strtod(s, &end);
    return end != s && *end == 0;
}

/* A partials field: numbers separated by spaces, added exactly. */
static int parse_parts(char *s, exact_sum *e)
{
    memset(e, 0, sizeof *e);
    for (char *tok = s; *tok;) {
        char *end = NULL;
        double x = strtod(tok, &end);
        if (end == tok || (*end != ' ' && *end != 0)) {
            return 0;
        }
        exact_add(e, x);
        tok = *end ? end + 1 : end;
    }
    return 1;
}

/* One summary line into r; 0 when it is malformed. The line is cut up in place. */
static int parse_row(char *line, summary_row *r)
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
    cell_init(&r->cell);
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

static int read_summary(const char *path, merge_table *t)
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
        summary_row *grown;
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
        grown = realloc(t->rows, (size_t)(t->n + 1) * sizeof *grown);
        if (!grown) {
            fprintf(stderr, "limber mc-merge: out of memory\n");
            rc = CLI_BAD_INPUT;
            break;
        }
        t->rows = grown;
        if (!parse_row(line, &t->rows[t->n])) {
            fprintf(stderr, "limber mc-merge: %s:%d: malformed summary row\n", path, lineno);
            rc = CLI_BAD_INPUT;
            break;
        }
        t->n++;
    }
    if (rc == CLI_OK && lineno == 0) {
        fprintf(stderr, "limber mc-merge: '%s' is empty\n", path);
        rc = CLI_BAD_INPUT;
    }
    free(line);
    fclose(f);
    return rc;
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
        summary_row *into = &m->rows[k];
        const summary_row *from = &t->rows[k];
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
        cell_merge(&into->cell, &from->cell);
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
        rc = read_summary(path, &t);
        if (rc == CLI_OK) {
            rc = merge_into(&m, &t, path);
        }
        table_free(&t);
    }
    if (rc == CLI_OK) {
        rc = write_summary("mc-merge", out, m.rows, m.n) == CLI_OK ? CLI_OK : CLI_SIM_FAILED;
    }
    if (rc == CLI_OK) {
        fprintf(stderr, "limber mc-merge: %ld shards merged into %s\n", n, out);
    }
    table_free(&m);
    free(path);
    return rc;
}

typedef struct merge_args {
    const char *out;
} merge_args;

static const cli_opt merge_opts[] = {
    {.name = "output", .letter = 'o', .kind = CLI_STRING, .metavar = "FILE",
     .offset = offsetof(merge_args, out), .help = "the merged summary (default DIR/summary.csv)"},
    {0}};

const cli_command cli_cmd_mc_merge = {
    .name = "mc-merge",
    .synopsis = "DIR [-o FILE]",
    .summary = "merge the shard summaries of an mc campaign",
    .opts = merge_opts,
    .epilog = "Merges every DIR/summary_<I>of<K>.csv into DIR/summary.csv (or FILE).\n",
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
