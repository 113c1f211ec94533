/*
 * limber mc FILE --runs N [options]: a Monte Carlo campaign (docs/montecarlo.md).
 *
 * Run i of a campaign is a pure function of the command line and i: its noise seed is S + i, and
 * each --vary parameter is drawn by a counter-based generator keyed by (S, i, name). So run i
 * writes the same files whichever machine (--shard), thread (--jobs) or order runs it. This file
 * holds the options and the checks made before any run; tools/mc.h lists the other pieces.
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tools/mc.h"

/* ---- options ---- */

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
    a->shard_given = 1;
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
    lb_mc_param *grown = realloc(a->vary, (size_t)(a->n_vary + 1) * sizeof *grown);
    (void)opt;
    if (!grown) {
        fprintf(stderr, "limber %s: out of memory\n", cmd);
        return CLI_BAD_INPUT;
    }
    a->vary = grown;
    memset(&a->vary[a->n_vary], 0, sizeof a->vary[0]);
    return mc_parse_vary(&a->vary[a->n_vary++], text);
}

static int add_metric(const char *cmd, const char *opt, const char *text, void *dst)
{
    mc_args *a = dst;
    mc_metric *grown = realloc(a->metrics, (size_t)(a->n_metrics + 1) * sizeof *grown);
    (void)opt;
    if (!grown) {
        fprintf(stderr, "limber %s: out of memory\n", cmd);
        return CLI_BAD_INPUT;
    }
    a->metrics = grown;
    return mc_metric_parse(&a->metrics[a->n_metrics++], text, NULL);
}

static int parse_percentiles(const char *cmd, const char *opt, const char *text, void *dst)
{
    mc_args *a = dst;
    int rc;
    free(a->pct); /* the last --percentiles wins */
    a->pct = NULL;
    a->n_pct = 0;
    rc = cli_parse_times(cmd, opt, text, &a->pct, &a->n_pct);
    for (int k = 0; rc == CLI_OK && k < a->n_pct; k++) {
        if (!(a->pct[k] >= 0 && a->pct[k] <= 100)) {
            fprintf(stderr, "limber mc: --percentiles: a percentile lies in [0, 100], got %.17g\n",
                    a->pct[k]);
            rc = CLI_BAD_INPUT;
        }
    }
    return rc;
}

/* Append the signals of one --envelope list ("theta,q"). */
static int add_envelope(const char *cmd, const char *opt, const char *text, void *dst)
{
    mc_args *a = dst;
    const char *p = text;
    for (;;) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        char **grown;
        if (len == 0) {
            fprintf(stderr, "limber %s: %s needs signals separated by commas, got '%s'\n", cmd, opt,
                    text);
            return CLI_BAD_INPUT;
        }
        grown = realloc(a->env, (size_t)(a->n_env + 1) * sizeof *grown);
        if (!grown || !(grown[a->n_env] = strndup(p, len))) {
            if (grown) {
                a->env = grown;
            }
            fprintf(stderr, "limber %s: out of memory\n", cmd);
            return CLI_BAD_INPUT;
        }
        a->env = grown;
        a->n_env++;
        if (!comma) {
            return CLI_OK;
        }
        p = comma + 1;
    }
}

#define MC(field) offsetof(mc_args, field)

static const cli_opt mc_opts[] = {
    {.name = "runs",
     .kind = CLI_WHOLE,
     .metavar = "N",
     .offset = MC(runs),
     .min = 1,
     .max = 1000000000L,
     .help = "number of runs of the campaign (run i for 0 <= i < N)"},
    {.name = "seed",
     .kind = CLI_CUSTOM,
     .metavar = "S",
     .parse = parse_seed,
     .help = "campaign seed (default 1): run i uses noise seed S + i"},
    {.name = "vary",
     .kind = CLI_CUSTOM,
     .metavar = "NAME=DIST",
     .parse = add_vary,
     .help = "draw the top-level parameter NAME in every run; DIST is\n"
             "normal(mu,sigma), uniform(a,b), list(v1,v2,...) (run i\n"
             "takes the value i mod n of the list), truncnormal(mu,sigma,a,b),\n"
             "lognormal(mu,sigma) or discrete(v1,v2,...) (drawn, equally\n"
             "likely); repeatable"},
    {.name = "campaign",
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = MC(campaign),
     .help = "read the runs, seed, dispersions, correlation and settings\n"
             "from a campaign file (XML or JSON); the command line\n"
             "overrides it"},
    {.name = "shard",
     .kind = CLI_CUSTOM,
     .metavar = "I/K",
     .parse = parse_shard,
     .help = "run only the runs with i mod K = I (default 0/1)"},
    {.name = "jobs",
     .kind = CLI_WHOLE,
     .metavar = "J",
     .offset = MC(jobs),
     .min = 1,
     .max = 256,
     .help = "run J runs at a time, in threads (default 1)"},
    {.name = "output",
     .letter = 'o',
     .kind = CLI_STRING,
     .metavar = "DIR",
     .offset = MC(dir),
     .help = "output folder (default mc), created when missing:\n"
             "summary_<I>of<K>.csv, runs_<I>of<K>.csv, ..."},
    {.name = "resume",
     .kind = CLI_FLAG,
     .offset = MC(resume),
     .help = "complete an interrupted campaign: the runs its journal\n"
             "(DIR/journal_<I>of<K>.txt) lacks; give the same options"},
    {.name = "per-run",
     .kind = CLI_FLAG,
     .offset = MC(per_run),
     .help = "also write every run's rows and record: run_<i>.csv, run_<i>.json"},
    {.name = "metric",
     .kind = CLI_CUSTOM,
     .metavar = "NAME=KIND(SIGNAL,...)",
     .parse = add_metric,
     .help = "a number per run, in runs_<I>of<K>.csv and summarized in\n"
             "metrics_<I>of<K>.csv/.json; KIND is max_abs(S), max(S), min(S),\n"
             "at(S,T), time_above(S,X), time_below(S,X), rms(S,T0,T1),\n"
             "first_above(S,X) or first_below(S,X); repeatable"},
    {.name = "percentiles",
     .kind = CLI_CUSTOM,
     .metavar = "P1,P2,...",
     .parse = parse_percentiles,
     .help = "the percentiles of the metrics and envelopes (default 5,50,95)"},
    {.name = "envelope",
     .kind = CLI_CUSTOM,
     .metavar = "S1,S2,...",
     .parse = add_envelope,
     .help = "write envelope_<I>of<K>.csv: min, percentiles, max and mean of\n"
             "these signals (CSV column names) over the runs at each\n"
             "envelope instant; repeatable"},
    {.name = "envelope-step",
     .kind = CLI_NUMBER,
     .metavar = "DT",
     .offset = MC(env_step),
     .help = "the envelope's instants: start, start + DT, ... up to the stop\n"
             "time (default: the output step, else 1/100 of the run)"},
    {.kind = CLI_INCLUDE, .include = cli_opts_log},
    {.name = "stats-at",
     .kind = CLI_CUSTOM,
     .metavar = "T1,T2,...",
     .parse = parse_times,
     .help = "summary instants (default: each run's last row);\nrepeatable"},
    {.name = "set",
     .kind = CLI_LIST,
     .metavar = "NAME=EXPR",
     .common = 1,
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

static int parse_args(int argc, char **argv, mc_args *a)
{
    int rc = cli_opts_parse(&cli_cmd_mc, argc, argv, a, &a->c);
    if (rc != CLI_OK) {
        return rc;
    }
    a->file = a->c.args.val[0];
    rc = mc_check_names(a); /* the command line's own, before the file's are added */
    if (rc == CLI_OK && a->campaign) {
        rc = mc_campaign_read(a->campaign, &a->cf);
        rc = rc == CLI_OK ? mc_merge_campaign(a) : rc;
    }
    if (rc != CLI_OK) {
        return rc;
    }
    rc = mc_check_metrics(a);
    if (rc != CLI_OK) {
        return rc;
    }
    a->dir = a->dir ? a->dir : "mc";
    a->seed = isnan(a->seed) ? 1 : a->seed;
    a->jobs = a->jobs ? a->jobs : 1;
    a->opts = a->c.sim;
    a->opts.max_abs = a->limits.max_abs;
    a->lc.seed = a->seed;
    a->lc.vary = a->vary;
    a->lc.n_vary = a->n_vary;
    a->lc.corr = a->corr.n > 0 ? &a->corr : NULL;
    a->lc.opts = a->opts;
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

/* ---- the model ---- */

lb_context *mc_context(const mc_args *a)
{
    lb_context *ctx = cli_context_with(&a->c.plugins);
    cli_limits_apply(ctx, &a->limits);
    return ctx;
}

lb_model *mc_load_model(lb_context *ctx, const mc_args *a)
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
/* The columns of the run's rows, as the engine would hand them to a sink: a simulation stopped
 * by its sink's begin, before any step. */
typedef struct probe {
    char **cols;
    int n;
    int oom;
} probe;

static int probe_begin(void *user, int n, const char *const *names, const int *widths)
{
    probe *p = user;
    int total = 0, c = 0;
    for (int i = 0; i < n; i++) {
        total += widths[i];
    }
    p->cols = calloc((size_t)total + 1, sizeof *p->cols);
    p->oom = p->cols == NULL;
    for (int i = 0; p->cols && i < n; i++) {
        for (int k = 0; k < widths[i]; k++, c++) {
            size_t len = strlen(names[i]) + 16;
            p->cols[c] = malloc(len);
            if (!p->cols[c]) {
                p->oom = 1;
                break;
            }
            snprintf(p->cols[c], len, widths[i] == 1 ? "%s" : "%s[%d]", names[i], k + 1);
        }
    }
    p->n = p->cols ? total : 0;
    return -1; /* stop here: only the names were wanted */
}

static int probe_row(void *user, double t, const double *v, int n)
{
    (void)user;
    (void)t;
    (void)v;
    (void)n;
    return -1;
}

static int has_column(const probe *p, const char *name)
{
    for (int c = 0; c < p->n; c++) {
        if (p->cols[c] && strcmp(p->cols[c], name) == 0) {
            return 1;
        }
    }
    return 0;
}

static void list_columns(const probe *p)
{
    for (int c = 0; c < p->n && c < 20; c++) {
        fprintf(stderr, "%s%s", c ? ", " : "", p->cols[c] ? p->cols[c] : "?");
    }
    fprintf(stderr, "%s)\n", p->n > 20 ? ", ..." : "");
}

/* Every metric's and envelope's signal is a column of the rows. */
static int check_columns(const lb_system *sys, const mc_args *a)
{
    lb_sim_options opts = a->opts;
    lb_sim_stats stats;
    probe p = {NULL, 0, 0};
    lb_sink sink;
    lb_diag d;
    int rc = CLI_OK;
    memset(&sink, 0, sizeof sink);
    sink.user = &p;
    sink.begin = probe_begin;
    sink.row = probe_row;
    lb_diag_clear(&d);
    opts.seed = a->seed;
    lb_system_simulate(sys, &opts, &sink, &stats, &d);
    if (p.oom) {
        fprintf(stderr, "limber mc: out of memory\n");
        rc = CLI_BAD_INPUT;
    }
    for (int k = 0; rc == CLI_OK && k < a->n_metrics; k++) {
        if (!has_column(&p, a->metrics[k].signal)) {
            fprintf(stderr, "limber mc: metric %s: the runs log no column '%s' (columns: ",
                    a->metrics[k].name, a->metrics[k].signal);
            list_columns(&p);
            rc = CLI_BAD_INPUT;
        }
    }
    for (int k = 0; rc == CLI_OK && k < a->n_env; k++) {
        if (!has_column(&p, a->env[k])) {
            fprintf(stderr,
                    "limber mc: --envelope: the runs log no column '%s' (columns: ", a->env[k]);
            list_columns(&p);
            rc = CLI_BAD_INPUT;
        }
    }
    mc_free_names(p.cols, p.n);
    return rc;
}

/* The envelope's instants: start, start + h, ... up to the stop time, h the envelope step, or
 * the output step, or a hundredth of the run. */
static int envelope_instants(const lb_system *sys, mc_args *a)
{
    lb_sim_options eff;
    lb_diag d;
    double h, span;
    long n;
    lb_diag_clear(&d);
    if (lb_system_effective_options(sys, &a->opts, &eff, &d) != LB_OK) {
        cli_print_diag(&d);
        return CLI_BAD_INPUT;
    }
    span = eff.stop_time - eff.start_time;
    h = !isnan(a->env_step)                                  ? a->env_step
        : (isfinite(eff.output_step) && eff.output_step > 0) ? eff.output_step
                                                             : span / 100.0;
    if (!(span >= 0) || !(h > 0) || span / h > 1e6) {
        fprintf(stderr,
                "limber mc: the envelope would have more than 1000000 instants (step %.17g over "
                "%.17g); give a larger --envelope-step\n",
                h, span);
        return CLI_BAD_INPUT;
    }
    n = (long)floor(span / h * (1.0 + 1e-12) + 1e-9) + 1;
    a->env_at = malloc((size_t)n * sizeof *a->env_at);
    if (!a->env_at) {
        fprintf(stderr, "limber mc: out of memory\n");
        return CLI_BAD_INPUT;
    }
    for (long k = 0; k < n; k++) {
        a->env_at[k] = fmin(eff.start_time + (double)k * h, eff.stop_time);
    }
    a->n_env_at = (int)n;
    return CLI_OK;
}

static int validate(mc_args *a)
{
    lb_context *ctx = mc_context(a);
    lb_model *m = ctx ? mc_load_model(ctx, a) : NULL;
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
    if (rc == CLI_OK && (a->n_metrics > 0 || a->n_env > 0)) {
        rc = check_columns(sys, a);
    }
    if (rc == CLI_OK && a->n_env > 0) {
        rc = envelope_instants(sys, a);
    }
    lb_system_destroy(sys);
    if (rc == CLI_OK) {
        rc = check_vary_names(m, a);
    }
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    return rc;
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

static void free_args(mc_args *a)
{
    for (int k = 0; k < a->n_vary; k++) {
        free(a->vary[k].name);
        free(a->vary[k].where);
        lb_mc_dist_free(&a->vary[k].d);
    }
    free(a->vary);
    free(a->corr.idx);
    free(a->corr.L);
    free(a->at);
    for (int k = 0; k < a->n_metrics; k++) {
        mc_metric_free(&a->metrics[k]);
    }
    free(a->metrics);
    mc_free_names(a->env, a->n_env);
    free(a->pct);
    free(a->env_at);
    cli_common_free(&a->c);
    mc_campaign_free(&a->cf);
}

/* A SLURM job array's task, when --shard is not given: task k of K (SLURM_ARRAY_TASK_ID minus
 * SLURM_ARRAY_TASK_MIN, divided by SLURM_ARRAY_TASK_STEP) runs shard k/K. */
static int shard_from_slurm(mc_args *a)
{
    const char *id = getenv("SLURM_ARRAY_TASK_ID"), *count = getenv("SLURM_ARRAY_TASK_COUNT");
    const char *min = getenv("SLURM_ARRAY_TASK_MIN"), *step = getenv("SLURM_ARRAY_TASK_STEP");
    long v[4] = {0, 0, 0, 1};
    const char *text[4] = {id, count, min, step};
    if (a->shard_given || !id) {
        return CLI_OK;
    }
    for (int k = 0; k < 4; k++) {
        char *end = NULL;
        if (!text[k]) {
            continue;
        }
        errno = 0;
        v[k] = strtol(text[k], &end, 10);
        if (end == text[k] || *end != 0 || errno != 0) {
            v[1] = 0; /* refused below */
            break;
        }
    }
    if (v[1] >= 1 && v[3] >= 1 && v[0] >= v[2] && (v[0] - v[2]) % v[3] == 0 &&
        (v[0] - v[2]) / v[3] < v[1] && v[1] <= 1000000000L) {
        a->shard = (v[0] - v[2]) / v[3];
        a->n_shards = v[1];
        return CLI_OK;
    }
    fprintf(stderr,
            "limber mc: SLURM_ARRAY_TASK_ID=%s with SLURM_ARRAY_TASK_COUNT=%s, "
            "SLURM_ARRAY_TASK_MIN=%s, SLURM_ARRAY_TASK_STEP=%s is not a shard; give --shard I/K\n",
            id, count ? count : "(unset)", min ? min : "(unset)", step ? step : "(unset)");
    return CLI_BAD_INPUT;
}

/* Ranks other than 0 check the same command line as rank 0: their messages are kept aside
 * (a temporary file in place of standard output and error) so that a bad option is said once,
 * and shown only when rank 0 found nothing wrong (this rank's machine differs). */
typedef struct quiet {
    int out, err; /* the saved descriptors, -1 when not quieted */
    FILE *kept;
} quiet;

static void quiet_start(quiet *q)
{
    q->out = q->err = -1;
    q->kept = tmpfile();
    if (!q->kept) {
        return;
    }
    fflush(stdout);
    fflush(stderr);
    q->out = dup(1);
    q->err = dup(2);
    dup2(fileno(q->kept), 1);
    dup2(fileno(q->kept), 2);
}

static void quiet_end(quiet *q, int show, int rank)
{
    char buf[4096];
    size_t n;
    if (q->err < 0) {
        return;
    }
    fflush(stdout);
    fflush(stderr);
    dup2(q->out, 1);
    dup2(q->err, 2);
    close(q->out);
    close(q->err);
    if (show) {
        fprintf(stderr, "limber mc: MPI rank %d could not set the campaign up:\n", rank);
        rewind(q->kept);
        while ((n = fread(buf, 1, sizeof buf, q->kept)) > 0) {
            fwrite(buf, 1, n, stderr);
        }
    }
    fclose(q->kept);
}

/* Parse, check and prepare the campaign: CLI_OK to run it. */
static int prepare(int argc, char **argv, mc_args *a)
{
    int rc = parse_args(argc, argv, a);
    if (rc == CLI_OK) {
        rc = shard_from_slurm(a);
    }
    if (rc == CLI_OK && a->resume && a->mpi.on) {
        fprintf(stderr, "limber mc: --resume runs without mpirun (rank 0 keeps no journal of the "
                        "other ranks' runs)\n");
        rc = CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        rc = validate(a);
    }
    if (rc == CLI_OK) {
        rc = make_dir(a->dir);
    }
    return rc;
}

int cmd_mc(int argc, char **argv)
{
    mc_args a;
    quiet q = {-1, -1, NULL};
    int rc;
    memset(&a, 0, sizeof a);
    cli_common_init(&a.c);
    a.seed = NAN; /* NAN, NULL and 0: not given (the campaign file may give them) */
    a.env_step = NAN;
    a.per_run = -1;
    a.n_shards = 1;
    cli_limits_init(&a.limits);
    if (mc_mpi_start(&a.mpi) != 0) {
        cli_common_free(&a.c);
        return CLI_SIM_FAILED;
    }
    if (a.mpi.rank > 0) {
        quiet_start(&q);
    }
    rc = prepare(argc, argv, &a);
    if (a.mpi.on) {
        /* Every rank runs the campaign, or none does. */
        int mine = rc == CLI_HELP_SHOWN ? CLI_OK : rc;
        int first = mc_mpi_bcast(&a.mpi, mine), worst = mc_mpi_max(&a.mpi, mine);
        quiet_end(&q, mine != CLI_OK && first == CLI_OK, a.mpi.rank);
        rc = rc == CLI_HELP_SHOWN ? rc : worst;
    }
    if (rc == CLI_OK) {
        rc = mc_campaign_run(&a);
        rc = mc_mpi_bcast(&a.mpi, rc); /* rank 0 has the campaign's exit code */
    }
    free_args(&a);
    mc_mpi_end(&a.mpi);
    return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
}
