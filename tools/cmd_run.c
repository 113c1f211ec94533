/*
 * limber run FILE [-o out.csv] [options]: simulate a diagram and write its logged signals as CSV.
 *
 * Around the simulation itself, run stores snapshots in a trajectory file (--trajectory), starts
 * from one (--resume, --at), and leaves a JSON sidecar of statistics and provenance next to the
 * CSV (out.csv gives out.stats.json). Errors found before the run starts (usage, the diagram, the
 * trajectory to resume from) exit with 2 and leave no file behind; errors during the run exit with
 * 1 and leave the CSV rows, the snapshots and the sidecar written so far.
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "tools/cli.h"
#include "tools/mat.h"
#include "tools/numfmt.h"
#include "tools/sidecar.h"

typedef struct run_args {
    const char *file, *out;
    int format;   /* --format: an index into formats; -1 when not given (-o's extension decides) */
    cli_common c; /* c.sim: the command line's settings (NAN, NULL or -1 where not given);
                    * c.edits: --set and --log in command-line order; c.plugins */
    lb_sim_options opts; /* c.sim with the trajectory's settings, handed to the engine */
    int stats;
    const char *traj;    /* --trajectory */
    cli_times snap_at;   /* every --snapshot-at list, joined */
    double snap_every;   /* 0 when not given */
    const char *resume;  /* --resume */
    double at;           /* --at; NAN when not given */
    const char *at_text; /* --at as typed, for messages */
    cli_limits limits;   /* --limit, --max-abs */
    const char *plot;    /* --plot */
} run_args;

/* ---- options ----------------------------------------------------------------------------- */

static int positive_interval(const char *cmd, const char *opt, const char *val, void *dst)
{
    if (!cli_number(cmd, opt, val, dst)) {
        return CLI_BAD_INPUT;
    }
    if (!(*(double *)dst > 0)) {
        fprintf(stderr, "limber %s: %s needs a positive interval, got '%s'\n", cmd, opt, val);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

/* The formats of -o's file (tools/mat.h). */
static const char *const formats[] = {"csv", "mat", "mat73", "mat5", NULL};

#define RUN(field) offsetof(run_args, field)

static const cli_opt run_opts[] = {
    {.name = "output",
     .letter = 'o',
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = RUN(out),
     .help = "write CSV to FILE (default: standard output); a JSON\n"
             "sidecar FILE.stats.json (FILE minus .csv) goes next to it"},
    {.name = "format",
     .kind = CLI_ENUM,
     .offset = RUN(format),
     .choices = formats,
     .help = "the format of -o's file: CSV, or a MAT file v7.3 (HDF5;\n"
             "mat is mat73) or v5; default: mat73 for a name ending\n"
             "in .mat, else CSV"},
    {.kind = CLI_INCLUDE, .include = cli_opts_times},
    {.kind = CLI_INCLUDE, .include = cli_opts_solver},
    {.kind = CLI_INCLUDE, .include = cli_opts_log},
    {.kind = CLI_INCLUDE, .include = cli_opts_set},
    {.name = "stats",
     .kind = CLI_FLAG,
     .offset = RUN(stats),
     .help = "print run statistics to standard error"},
    {.name = "trajectory",
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = RUN(traj),
     .help = "store snapshots in FILE; needs --snapshot-every,\n--snapshot-at or both"},
    {.name = "snapshot-every",
     .kind = CLI_CUSTOM,
     .metavar = "H",
     .offset = RUN(snap_every),
     .parse = positive_interval,
     .help = "a snapshot at every multiple of H from the start time"},
    {.name = "snapshot-at",
     .kind = CLI_TIMES,
     .metavar = "T1,T2,...",
     .offset = RUN(snap_at),
     .help = "snapshots at these times; repeatable"},
    {.name = "resume",
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = RUN(resume),
     .help = "start from the snapshot at time --at T of trajectory FILE"},
    {.name = "at",
     .kind = CLI_STRING,
     .metavar = "T",
     .offset = RUN(at_text),
     .help = "the time of the snapshot --resume starts from"},
    {.kind = CLI_INCLUDE, .include = cli_opts_plugin},
    {.kind = CLI_INCLUDE, .include = cli_opts_quiet},
    CLI_LIMIT_OPT(run_args, limits),
    CLI_MAX_ABS_OPT(run_args, limits),
    {.name = "plot",
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = RUN(plot),
     .help = "after the run, draw the CSV (needs -o) as limber plot\ndoes: FILE.png, .svg or .pdf"},
    {0}};

#undef RUN

const cli_command cli_cmd_run = {.name = "run",
                                 .synopsis = "FILE [options]",
                                 .summary = "simulate a diagram, write CSV",
                                 .opts = run_opts,
                                 .epilog =
                                     "Options override the diagram's <simulation> settings.\n",
                                 .pos_name = "diagram file",
                                 .min_pos = 1,
                                 .max_pos = 1};

/* Options that only make sense together. */
static int check_combinations(const run_args *a)
{
    const char *msg = NULL;
    if (a->traj && a->snap_every == 0 && a->snap_at.n == 0) {
        msg = "--trajectory needs --snapshot-every or --snapshot-at";
    } else if (!a->traj && (a->snap_every > 0 || a->snap_at.n > 0)) {
        msg = "--snapshot-every and --snapshot-at need --trajectory FILE";
    } else if (a->resume && isnan(a->at)) {
        msg = "--resume needs --at T, the time of the snapshot to start from";
    } else if (!a->resume && !isnan(a->at)) {
        msg = "--at needs --resume FILE";
    } else if (a->plot && !a->out) {
        msg = "--plot draws the CSV the run writes: it needs -o FILE";
    } else if (a->plot && !cli_plot_format_ok(a->plot)) {
        msg = "--plot FILE: name it .png, .svg or .pdf";
    }
    if (msg) {
        fprintf(stderr, "limber run: %s\n", msg);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

static int parse_args(int argc, char **argv, run_args *a)
{
    int rc = cli_opts_parse(&cli_cmd_run, argc, argv, a, &a->c);
    if (rc != CLI_OK) {
        return rc;
    }
    a->file = a->c.args.val[0];
    a->opts = a->c.sim;
    a->opts.max_abs = a->limits.max_abs;
    if (a->at_text && !cli_number("run", "--at", a->at_text, &a->at)) {
        return CLI_BAD_INPUT;
    }
    if (!a->out && a->format >= 0 && strcmp(formats[a->format], "csv") != 0) {
        fprintf(stderr, "limber run: a MAT file needs -o FILE (--format %s)\n", formats[a->format]);
        return CLI_BAD_INPUT;
    }
    return check_combinations(a);
}

/* ---- snapshots ----------------------------------------------------------------------------- */

/* The trajectory being written: each snapshot is appended (and flushed) as the run hands it over,
 * so a run that fails later still leaves a valid file of what it stored. */
typedef struct snap_writer {
    lb_trajectory *tr;
    long count;
    int failed;
    lb_diag diag;
} snap_writer;

static int on_snapshot(void *user, const lb_snapshot *snap)
{
    snap_writer *w = user;
    if (lb_trajectory_append(w->tr, snap, &w->diag) != LB_OK) {
        w->failed = 1;
        return 1;
    }
    w->count++;
    return 0;
}

static int same_instant(double a, double b)
{
    return fabs(a - b) <= 1e-9 * fmax(1.0, fmax(fabs(a), fabs(b)));
}

static void print_times(const lb_snapshot *const *snaps, int n)
{
    if (n <= 8) {
        fprintf(stderr, "its %d snapshot%s: t = ", n, n == 1 ? " is at" : "s are at");
        for (int i = 0; i < n; i++) {
            fprintf(stderr, "%s%.12g", i ? ", " : "", lb_snapshot_time(snaps[i]));
        }
        return;
    }
    fprintf(stderr, "it has %d snapshots, the first at t = %.12g, the last at t = %.12g", n,
            lb_snapshot_time(snaps[0]), lb_snapshot_time(snaps[n - 1]));
}

/* The snapshot at time at, or NULL with a message listing the times the file has. */
static const lb_snapshot *pick_snapshot(const lb_snapshot *const *snaps, int n, double at,
                                        const char *at_text, const char *path)
{
    for (int i = 0; i < n; i++) {
        if (same_instant(lb_snapshot_time(snaps[i]), at)) {
            return snaps[i];
        }
    }
    if (n == 0) {
        fprintf(stderr, "limber run: '%s' holds no snapshot\n", path);
        return NULL;
    }
    fprintf(stderr, "limber run: '%s' has no snapshot at t = %s; ", path, at_text);
    print_times(snaps, n);
    fprintf(stderr, "\n");
    return NULL;
}

static void free_snapshots(lb_context *ctx, lb_snapshot **snaps, int n)
{
    for (int i = 0; i < n; i++) {
        lb_snapshot_destroy(snaps[i]);
    }
    lb_free(ctx, snaps);
}

/* Load --resume's file (refused when written for another model) and point opts.resume at the
 * snapshot at --at. The snapshots stay loaded until the run ends. */
static int prepare_resume(const lb_system *sys, run_args *a, lb_snapshot ***snaps, int *n)
{
    lb_diag d;
    lb_diag_clear(&d);
    if (lb_trajectory_load(sys, a->resume, snaps, n, &d) != LB_OK) {
        cli_print_diag(&d);
        return CLI_BAD_INPUT;
    }
    a->opts.resume =
        pick_snapshot((const lb_snapshot *const *)*snaps, *n, a->at, a->at_text, a->resume);
    return a->opts.resume ? CLI_OK : CLI_BAD_INPUT;
}

static int open_trajectory(const lb_system *sys, run_args *a, snap_writer *w)
{
    lb_diag d;
    lb_diag_clear(&d);
    if (lb_trajectory_create(sys, a->traj, &w->tr, &d) != LB_OK) {
        cli_print_diag(&d);
        return CLI_BAD_INPUT;
    }
    lb_diag_clear(&w->diag);
    a->opts.snapshot_every = a->snap_every;
    a->opts.on_snapshot = on_snapshot;
    a->opts.snapshot_user = w;
    return CLI_OK;
}

/* The instants the run stops at for snapshots: --snapshot-at's (--snapshot-every is the
 * engine's). A resumed run needs no others: the snapshot carries the fixed-step grid. */
static int plan_stops(run_args *a)
{
    a->opts.snapshot_times = a->snap_at.v;
    a->opts.n_snapshot_times = a->snap_at.n;
    return CLI_OK;
}

/* ---- the outcome: statistics, messages, the sidecar ----------------------------------------- */

typedef struct run_result {
    unsigned long long hash;
    lb_sim_options used; /* the merged settings of the run (valid when have_used) */
    int have_used;
    lb_sim_stats stats;
    long snapshots;
    int code;          /* the exit code */
    char status[2048]; /* "ok", or the first error message printed */
} run_result;

/* Print an error line and remember the first one, with its exit code, for the sidecar. */
static void fail(run_result *r, int code, const char *msg)
{
    fprintf(stderr, "%s\n", msg);
    if (r->code == CLI_OK) {
        r->code = code;
        snprintf(r->status, sizeof r->status, "%s", msg);
    }
}

static void fail_diag(run_result *r, int code, const lb_diag *d)
{
    char buf[2048];
    lb_diag_format(d, buf, sizeof buf);
    fail(r, code, buf);
}

static void fail_write(run_result *r, const char *path, int err)
{
    char buf[1024];
    if (path) {
        snprintf(buf, sizeof buf, "limber run: cannot write '%s': %s", path, strerror(err));
    } else {
        snprintf(buf, sizeof buf, "limber run: cannot write the standard output: %s",
                 strerror(err));
    }
    fail(r, CLI_SIM_FAILED, buf);
}

static double loop_iters_mean(const lb_sim_stats *s)
{
    return s->loop_solves > 0 ? (double)s->loop_iters / (double)s->loop_solves : 0.0;
}

static void print_stats(const lb_sim_stats *s)
{
    fprintf(stderr,
            "limber run: %ld steps, %ld rejected, %ld right-hand-side evaluations, %ld "
            "algebraic-loop solves (%.2f iterations mean, %ld max), %ld events, %ld sample "
            "hits, %ld output rows, %.3f s wall time\n",
            s->steps, s->rejected_steps, s->rhs_evals, s->loop_solves, loop_iters_mean(s),
            s->loop_iters_max, s->events, s->sample_hits, s->output_rows, s->wall_time);
}

/* out.csv (or out.mat) gives out.stats.json; another name gets .stats.json appended. */
static char *sidecar_path(const char *out)
{
    size_t len = strlen(out);
    char *p = malloc(len + sizeof ".stats.json");
    if (!p) {
        return NULL;
    }
    memcpy(p, out, len + 1);
    if (len > 4 && (strcmp(out + len - 4, ".csv") == 0 || strcmp(out + len - 4, ".mat") == 0)) {
        p[len - 4] = 0;
    }
    strcat(p, ".stats.json");
    return p;
}

/* A number, or null when it was not given (NAN) or is not finite (JSON has no inf). */
static void json_number(FILE *f, double v)
{
    if (isfinite(v)) {
        fprintf(f, "%.17g", v);
    } else {
        fputs("null", f);
    }
}

static void json_string_or_null(FILE *f, const char *s)
{
    if (s) {
        cli_json_string(f, s);
    } else {
        fputs("null", f);
    }
}

/* The --set or --log values, as a JSON array of the strings given. */
static void json_edits(FILE *f, const run_args *a, const char *opt)
{
    int first = 1;
    fputc('[', f);
    for (int i = 0; i < a->c.edits.n; i++) {
        if (strcmp(a->c.edits.opt[i], opt) == 0) {
            fputs(first ? "" : ", ", f);
            cli_json_string(f, a->c.edits.val[i]);
            first = 0;
        }
    }
    fputc(']', f);
}

/* The settings the run used (the command line over the diagram's <simulation> over the
 * defaults), or null where the run never got that far. */
static void json_settings(FILE *f, const lb_sim_options *o)
{
    const char *zc = o->zero_crossings < 0 ? NULL : o->zero_crossings ? "on" : "off";
    fputs("  \"settings\": {\n    \"solver\": ", f);
    json_string_or_null(f, o->solver);
    fputs(",\n    \"start_time\": ", f);
    json_number(f, o->start_time);
    fputs(",\n    \"stop_time\": ", f);
    json_number(f, o->stop_time);
    fputs(",\n    \"step\": ", f);
    json_number(f, o->step);
    fputs(",\n    \"rtol\": ", f);
    json_number(f, o->rtol);
    fputs(",\n    \"atol\": ", f);
    json_number(f, o->atol);
    fputs(",\n    \"max_step\": ", f);
    json_number(f, o->max_step);
    fputs(",\n    \"output_step\": ", f);
    json_number(f, o->output_step);
    fputs(",\n    \"zero_crossings\": ", f);
    json_string_or_null(f, zc);
    fputs(",\n    \"seed\": ", f);
    json_number(f, o->seed);
    fputs("\n  },\n", f);
}

static void json_snapshots(FILE *f, const run_args *a)
{
    fputs("  \"trajectory\": ", f);
    if (a->traj) {
        fputs("{\"file\": ", f);
        cli_json_string(f, a->traj);
        fputs(", \"snapshot_every\": ", f);
        json_number(f, a->snap_every > 0 ? a->snap_every : NAN);
        fputs(", \"snapshot_at\": [", f);
        for (int i = 0; i < a->snap_at.n; i++) {
            fputs(i ? ", " : "", f);
            json_number(f, a->snap_at.v[i]);
        }
        fputs("]}", f);
    } else {
        fputs("null", f);
    }
    fputs(",\n  \"resume\": ", f);
    if (a->resume) {
        fputs("{\"file\": ", f);
        cli_json_string(f, a->resume);
        fputs(", \"at\": ", f);
        json_number(f, a->at);
        fputc('}', f);
    } else {
        fputs("null", f);
    }
    fputs(",\n", f);
}

static void json_stats(FILE *f, const run_result *r)
{
    const lb_sim_stats *s = &r->stats;
    fprintf(f,
            "  \"stats\": {\n"
            "    \"steps\": %ld,\n"
            "    \"rejected_steps\": %ld,\n"
            "    \"rhs_evals\": %ld,\n"
            "    \"loop_solves\": %ld,\n"
            "    \"loop_iters\": %ld,\n"
            "    \"loop_iters_mean\": %.17g,\n"
            "    \"loop_iters_max\": %ld,\n"
            "    \"events\": %ld,\n"
            "    \"sample_hits\": %ld,\n"
            "    \"output_rows\": %ld,\n"
            "    \"snapshots\": %ld,\n"
            "    \"wall_time\": %.6f\n"
            "  }\n",
            s->steps, s->rejected_steps, s->rhs_evals, s->loop_solves, s->loop_iters,
            loop_iters_mean(s), s->loop_iters_max, s->events, s->sample_hits, s->output_rows,
            r->snapshots, s->wall_time);
}

static void write_sidecar(const run_args *a, run_result *r)
{
    char *path = sidecar_path(a->out), *tmp = NULL;
    /* Written whole or not at all: a full disk leaves no empty or cut sidecar. */
    FILE *f = path ? cli_atomic_open(path, &tmp) : NULL;
    int err;
    if (!f) {
        fail_write(r, path ? path : "the sidecar", path ? errno : ENOMEM);
        free(path);
        return;
    }
    fputs("{\n  \"limber_version\": ", f);
    cli_json_string(f, LB_VERSION_STRING);
    fputs(",\n  \"diagram\": ", f);
    cli_json_string(f, a->file);
    fprintf(f, ",\n  \"model_hash\": \"%016llx\",\n  \"status\": ", r->hash);
    cli_json_string(f, r->status);
    fprintf(f, ",\n  \"exit_code\": %d,\n  \"complete\": %s,\n  \"reason\": ", r->code,
            r->code == CLI_OK ? "true" : "false");
    json_string_or_null(f, r->code == CLI_OK ? NULL : r->status);
    fputs(",\n  \"csv\": ", f);
    cli_json_string(f, a->out);
    fputs(",\n", f);
    {
        lb_sim_options none;
        lb_sim_options_init(&none);
        json_settings(f, r->have_used ? &r->used : &none);
    }
    fputs("  \"set\": ", f);
    json_edits(f, a, "set");
    fputs(",\n  \"log\": ", f);
    json_edits(f, a, "log");
    fputs(",\n", f);
    json_snapshots(f, a);
    json_stats(f, r);
    fputs("}\n", f);
    err = cli_atomic_commit(f, tmp, path);
    if (err != 0) {
        fail_write(r, path, err);
    }
    free(path);
}

/* ---- the run ------------------------------------------------------------------------------ */

static int exit_code(lb_status st)
{
    return st == LB_ERR_SOLVER || st == LB_ERR_ABORTED ? CLI_SIM_FAILED : CLI_BAD_INPUT;
}

static int is_regular(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0 && S_ISREG(sb.st_mode);
}

/* Remove a file this run created and must not leave behind; never a device such as /dev/null. */
static void remove_created(const char *path)
{
    if (path && is_regular(path)) {
        remove(path);
    }
}

/* Open -o's file: a CSV stream in *f, or a MAT writer in *mat (*f then NULL). Only a regular
 * file gets a sidecar: /dev/null or /dev/full get none. */
static int open_output(const run_args *a, FILE **f, cli_mat *mat, int *sidecar)
{
    cli_mat_version v;
    *f = stdout;
    *sidecar = 0;
    if (!a->out) {
        return CLI_OK;
    }
    if (cli_mat_format(a->format >= 0 ? formats[a->format] : NULL, a->out, &v) > 0) {
        char err[1024];
        *f = NULL;
        if (cli_mat_open(mat, a->out, v, err, sizeof err) != 0) {
            fprintf(stderr, "limber run: %s\n", err);
            return CLI_BAD_INPUT;
        }
        *sidecar = is_regular(a->out);
        return CLI_OK;
    }
    *f = fopen(a->out, "w");
    if (!*f) {
        fprintf(stderr, "limber run: cannot write '%s': %s\n", a->out, strerror(errno));
        return CLI_BAD_INPUT;
    }
    *sidecar = is_regular(a->out);
    return CLI_OK;
}

/* The first error of the run: a CSV or trajectory write that failed comes before the engine's
 * "aborted by the caller", which it caused. */
static void report_failure(run_result *r, const run_args *a, const cli_csv *csv, const cli_mat *mat,
                           const snap_writer *w, lb_status st, const lb_diag *d)
{
    int sig = mat ? 0 : cli_csv_signal();
    if (mat && mat->failed) {
        char buf[512];
        snprintf(buf, sizeof buf, "limber run: %s", mat->why);
        fail(r, CLI_SIM_FAILED, buf);
    } else if (sig != 0 && !csv->failed) {
        /* The sink stopped the run at the first row after the signal (cli_csv_stop_on_signal). */
        char buf[256], t[CLI_NUM_MAX];
        const char *name = sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP";
        if (csv->begun && !isnan(csv->last_t)) {
            cli_num_format(t, csv->last_t);
            snprintf(buf, sizeof buf,
                     "limber run: interrupted by %s at t = %s; the output "
                     "holds the rows up to there",
                     name, t);
        } else {
            snprintf(buf, sizeof buf, "limber run: interrupted by %s before the first row", name);
        }
        fail(r, 128 + sig, buf);
    } else if (csv->failed) {
        fail_write(r, a->out, csv->err);
    } else if (w->failed) {
        fail_diag(r, CLI_SIM_FAILED, &w->diag);
    } else if (st != LB_OK) {
        fail_diag(r, exit_code(st), d);
    }
}

/* The progress line (on a terminal): a sink in front of the CSV's that passes every call on and
 * reports the time of each row. */
typedef struct progress_sink {
    lb_sink inner;
    cli_progress p;
    double start, stop;
} progress_sink;

static int progress_begin(void *user, int n, const char *const *names, const int *widths)
{
    progress_sink *ps = user;
    return ps->inner.begin ? ps->inner.begin(ps->inner.user, n, names, widths) : 0;
}

static int progress_row(void *user, double t, const double *v, int n)
{
    progress_sink *ps = user;
    cli_progress_sim(&ps->p, t, ps->start, ps->stop);
    return ps->inner.row ? ps->inner.row(ps->inner.user, t, v, n) : 0;
}

static int progress_end(void *user, lb_status st)
{
    progress_sink *ps = user;
    cli_progress_clear(&ps->p);
    return ps->inner.end ? ps->inner.end(ps->inner.user, st) : 0;
}

/* Put the progress sink in front of *sink when standard error is a terminal. */
static void progress_wrap(progress_sink *ps, const run_args *a, const run_result *r, lb_sink *sink)
{
    cli_progress_start(&ps->p, "run", a->c.quiet);
    if (!ps->p.on || !r->have_used) {
        return;
    }
    ps->inner = *sink;
    ps->start = a->opts.resume ? lb_snapshot_time(a->opts.resume) : r->used.start_time;
    ps->stop = r->used.stop_time;
    sink->user = ps;
    sink->begin = progress_begin;
    sink->row = progress_row;
    sink->end = progress_end;
}

/* Simulate into f, close the CSV and the trajectory, print the statistics and errors, write the
 * sidecar. When the engine refused the options before the run began (no header was asked for),
 * the run never started: the files it created are removed, as for any error found up front.
 * Returns the exit code. */
/* The MAT file is written once the run is over: its rows, then what the run was. */
static void finish_mat(run_result *r, const run_args *a, cli_mat *mat, int complete)
{
    cli_mat_meta meta;
    char err[1024];
    memset(&meta, 0, sizeof meta);
    meta.diagram = a->file;
    meta.used = r->have_used ? &r->used : NULL;
    meta.model_hash = r->hash;
    meta.complete = complete;
    meta.status = r->status;
    if (cli_mat_finish(mat, &meta, err, sizeof err) != 0) {
        char buf[1100];
        snprintf(buf, sizeof buf, "limber run: %s", err);
        fail(r, CLI_SIM_FAILED, buf);
    }
}

static int run_and_report(lb_system *sys, const run_args *a, FILE *f, cli_mat *mat, snap_writer *w,
                          int sidecar)
{
    run_result r;
    cli_csv csv;
    progress_sink ps;
    lb_sink sink;
    lb_diag d;
    lb_status st;
    int started;
    memset(&r, 0, sizeof r);
    snprintf(r.status, sizeof r.status, "ok");
    r.hash = lb_system_hash(sys);
    lb_diag_clear(&d);
    r.have_used = lb_system_effective_options(sys, &a->opts, &r.used, &d) == LB_OK;
    lb_diag_clear(&d);
    memset(&csv, 0, sizeof csv);
    if (mat) {
        cli_mat_sink(mat, &sink);
    } else {
        cli_csv_stop_on_signal(); /* a signal ends the run at its next row, with a sidecar */
        cli_csv_sink(&csv, f, &sink);
    }
    progress_wrap(&ps, a, &r, &sink);
    st = lb_system_simulate(sys, &a->opts, &sink, &r.stats, &d);
    cli_progress_clear(&ps.p);
    if (!mat) {
        cli_csv_flush(&csv); /* the rows still buffered; a failure sets csv.failed */
    }
    started = mat ? mat->begun : csv.begun;
    r.snapshots = w->count;
    if (a->stats && started) {
        print_stats(&r.stats);
    }
    report_failure(&r, a, &csv, mat, w, st, &d);
    errno = 0;
    if (mat && started) {
        finish_mat(&r, a, mat, st == LB_OK && !mat->failed);
    } else if (mat) {
        cli_mat_discard(mat);
    } else if ((a->out ? fclose(f) : fflush(f)) != 0 && !csv.failed) {
        fail_write(&r, a->out, errno != 0 ? errno : EIO);
    }
    if (!mat) {
        cli_csv_free(&csv);
    }
    lb_diag_clear(&d);
    if (w->tr && lb_trajectory_close(w->tr, &d) != LB_OK) {
        fail_diag(&r, CLI_SIM_FAILED, &d);
    }
    w->tr = NULL;
    if (!started) {
        if (sidecar) {
            remove_created(a->out);
        }
        remove_created(a->traj);
    } else if (sidecar) {
        write_sidecar(a, &r);
    }
    return r.code;
}

static int simulate(lb_context *ctx, lb_model *m, run_args *a)
{
    lb_system *sys = NULL;
    lb_snapshot **snaps = NULL;
    int n_snaps = 0, sidecar = 0, rc = CLI_OK;
    snap_writer w;
    FILE *f = NULL;
    cli_mat mat;
    lb_diag d;
    memset(&w, 0, sizeof w);
    memset(&mat, 0, sizeof mat);
    lb_diag_clear(&d);
    if (lb_system_compile(ctx, m, &sys, &d) != LB_OK) {
        cli_print_diag(&d);
        return CLI_BAD_INPUT;
    }
    if (a->resume) {
        rc = prepare_resume(sys, a, &snaps, &n_snaps);
    }
    if (rc == CLI_OK) {
        rc = plan_stops(a);
    }
    if (rc == CLI_OK && lb_system_check_output(sys, &a->opts, CLI_CSV_VALUE_BYTES, &d) != LB_OK) {
        cli_print_diag(&d);
        rc = CLI_BAD_INPUT;
    }
    if (rc == CLI_OK && a->traj) {
        rc = open_trajectory(sys, a, &w);
    }
    if (rc == CLI_OK) {
        rc = open_output(a, &f, &mat, &sidecar);
    }
    if (rc == CLI_OK) {
        rc = run_and_report(sys, a, f, f ? NULL : &mat, &w, sidecar);
    }
    if (w.tr) {
        /* The CSV could not be opened: the trajectory holds only a header, so it goes. */
        lb_trajectory_close(w.tr, NULL);
        remove_created(a->traj);
    }
    free_snapshots(ctx, snaps, n_snaps);
    lb_system_destroy(sys);
    return rc;
}

/* No output may overwrite the diagram, the trajectory resumed from, or another output. */
static int check_paths(const run_args *a)
{
    char *side = a->out ? sidecar_path(a->out) : NULL;
    const cli_path paths[] = {{"-o", a->out, 1},
                              {"--trajectory", a->traj, 1},
                              {"the sidecar", side, 1},
                              {"the diagram", a->file, 0},
                              {"--resume", a->resume, 0}};
    int rc = cli_check_paths("run", paths, (int)(sizeof paths / sizeof paths[0]));
    free(side);
    return rc;
}

int cmd_run(int argc, char **argv)
{
    run_args a;
    lb_context *ctx = NULL;
    lb_model *m = NULL;
    int rc;
    memset(&a, 0, sizeof a);
    cli_common_init(&a.c);
    a.at = NAN;
    a.format = -1;
    cli_limits_init(&a.limits);
    rc = parse_args(argc, argv, &a);
    if (rc == CLI_OK) {
        rc = check_paths(&a);
    }
    if (rc == CLI_OK) {
        ctx = cli_context_with(&a.c.plugins);
        cli_limits_apply(ctx, &a.limits);
        rc = ctx ? CLI_OK : CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        m = cli_load(ctx, a.file);
        rc = m ? CLI_OK : CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        rc = cli_model_edits("run", m, &a.c.edits);
    }
    if (rc == CLI_OK) {
        rc = simulate(ctx, m, &a);
    }
    if (rc == CLI_OK && a.plot) {
        rc = cli_plot_csv(a.out, a.plot, a.file);
    }
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    cli_common_free(&a.c);
    free(a.snap_at.v);
    return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
}
