/*
 * limber mc FILE --runs N [options]: a Monte Carlo campaign (docs/montecarlo.md).
 *
 * Run i of a campaign is a pure function of the command line and i: its noise seed is S + i, and
 * each --vary parameter is drawn by a counter-based generator keyed by (S, i, name). So run i
 * writes the same files whichever machine (--shard), thread (--jobs) or order runs it. This file
 * holds the options and the checks made before any run; tools/mc.h lists the other pieces.
 */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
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
static int validate(const mc_args *a)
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
