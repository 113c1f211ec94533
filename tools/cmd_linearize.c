/*
 * limber linearize FILE --at T[,T2...] --input SIG[,...] --output SIG[,...] [options]:
 * linear models of a diagram (or part of it) at instants of a run, as lin.json or an
 * Octave/MATLAB script.
 */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "limber/linearize.h"
#include "tools/cli.h"
#include "tools/mat.h"

/* A list of names given as "a,b,c", possibly over several options; each name owned. */
typedef struct list {
    char **v;
    int n;
} list;

static int add_list(list *l, const char *text)
{
    char *copy = strdup(text);
    if (!copy) {
        return -1;
    }
    for (char *tok = strtok(copy, ","); tok; tok = strtok(NULL, ",")) {
        char **v = realloc(l->v, (size_t)(l->n + 1) * sizeof *v);
        if (!v || !(v[l->n] = strdup(tok))) {
            if (v) {
                l->v = v;
            }
            free(copy);
            return -1;
        }
        l->v = v;
        l->n++;
    }
    free(copy);
    return 0;
}

static void list_free(list *l)
{
    for (int i = 0; i < l->n; i++) {
        free(l->v[i]);
    }
    free(l->v);
    l->v = NULL;
    l->n = 0;
}

static void write_m(FILE *f, const lb_lti_set *set)
{
    for (int k = 0; k < set->n; k++) {
        const lb_lti *m = set->models[k];
        const char *mat[4] = {"A", "B", "C", "D"};
        const double *val[4] = {m->A, m->B, m->C, m->D};
        int rows[4] = {m->n, m->n, m->p, m->p}, cols[4] = {m->n, m->m, m->n, m->m};
        fprintf(f, "%% limber linearize: model at t = %.17g\n", m->t);
        for (int q = 0; q < 4; q++) {
            fprintf(f, "%s = [", mat[q]);
            for (int i = 0; i < rows[q]; i++) {
                for (int j = 0; j < cols[q]; j++) {
                    fprintf(f, "%s%.17g", j ? " " : "", val[q][i * cols[q] + j]);
                }
                fprintf(f, "%s", i + 1 < rows[q] ? "; " : "");
            }
            fprintf(f, "];\n");
            if (rows[q] == 0 || cols[q] == 0) {
                fprintf(f, "%s = zeros(%d, %d);\n", mat[q], rows[q], cols[q]);
            }
        }
        fprintf(f, "sys%d = ss(A, B, C, D);\n", k + 1);
        fprintf(f, "sys%d.StateName = {", k + 1);
        for (int i = 0; i < m->n; i++) {
            fprintf(f, "%s'%s'", i ? ", " : "", m->states[i]);
        }
        fprintf(f, "};\nsys%d.InputName = {", k + 1);
        for (int i = 0; i < m->m; i++) {
            fprintf(f, "%s'%s'", i ? ", " : "", m->inputs[i]);
        }
        fprintf(f, "};\nsys%d.OutputName = {", k + 1);
        for (int i = 0; i < m->p; i++) {
            fprintf(f, "%s'%s'", i ? ", " : "", m->outputs[i]);
        }
        fprintf(f, "};\n\n");
    }
}

typedef struct lin_args {
    const char *file, *out, *subsystem, *trajectory, *loop;
    int format; /* an index into formats; -1 when not given (-o's extension decides) */
    cli_times times;
    list inputs, outputs, blocks, open;
    lb_lin_options lo;
    cli_common c;      /* c.sim: the solver settings; c.edits: --set; c.plugins; c.rel_step */
    cli_limits limits; /* --limit, --max-abs */
} lin_args;

/* --input, --output, --blocks and --open: names separated by commas, repeatable. */
static int list_option(const char *cmd, const char *opt, const char *val, void *dst)
{
    if (add_list(dst, val) != 0) {
        fprintf(stderr, "limber %s: %s: out of memory\n", cmd, opt);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

/* --format's choices; LIN_JSON and LIN_M are the first two, the rest are tools/mat.h's. */
static const char *const formats[] = {"json", "m", "mat", "mat73", "mat5", NULL};
enum { LIN_JSON = 0, LIN_M = 1 };

#define LIN(field) offsetof(lin_args, field)

static const cli_opt lin_opts[] = {
    {.name = "at",
     .kind = CLI_TIMES,
     .metavar = "T[,T2,...]",
     .offset = LIN(times),
     .help = "the instants of the run to linearize at; repeatable"},
    {.name = "input",
     .kind = CLI_CUSTOM,
     .metavar = "SIG[,...]",
     .offset = LIN(inputs),
     .parse = list_option,
     .help = "the inputs of the model; repeatable"},
    {.name = "output",
     .kind = CLI_CUSTOM,
     .metavar = "SIG[,...]",
     .offset = LIN(outputs),
     .parse = list_option,
     .help = "the outputs of the model; repeatable"},
    {.name = "blocks",
     .kind = CLI_CUSTOM,
     .metavar = "PATH,...",
     .offset = LIN(blocks),
     .parse = list_option,
     .help = "the subgraph: these blocks (default: the whole diagram)"},
    {.name = "subsystem",
     .kind = CLI_STRING,
     .metavar = "PATH",
     .offset = LIN(subsystem),
     .help = "the subgraph: every block under this subsystem"},
    {.name = "open",
     .kind = CLI_CUSTOM,
     .metavar = "SIG[,...]",
     .offset = LIN(open),
     .parse = list_option,
     .help = "break these signals (their consumers see a constant)"},
    {.name = "loop",
     .kind = CLI_STRING,
     .metavar = "SIG",
     .offset = LIN(loop),
     .help = "loop transfer L(s) at SIG for negative feedback: input,\n"
             "output and opening at SIG, sign changed"},
    {.name = "trajectory",
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = LIN(trajectory),
     .help = "take the instants from a stored trajectory (limber run\n"
             "--trajectory) instead of simulating to them"},
    {.name = "output-file",
     .letter = 'o',
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = LIN(out),
     .help = "write there (default: standard output)"},
    {.name = "format",
     .kind = CLI_ENUM,
     .offset = LIN(format),
     .choices = formats,
     .help = "lin.json (default), an Octave/MATLAB script, or a MAT\n"
             "file v7.3 (mat) or v5; -o NAME.mat means mat"},
    {.kind = CLI_INCLUDE, .include = cli_opts_lin},
    {.kind = CLI_INCLUDE, .include = cli_opts_solver},
    {.kind = CLI_INCLUDE, .include = cli_opts_set},
    {.kind = CLI_INCLUDE, .include = cli_opts_plugin},
    {.kind = CLI_INCLUDE, .include = cli_opts_quiet},
    CLI_LIMIT_OPT(lin_args, limits),
    CLI_MAX_ABS_OPT(lin_args, limits),
    {0}};

#undef LIN

const cli_command cli_cmd_linearize = {
    .name = "linearize",
    .synopsis = "FILE --at T[,T2,...] --input SIG[,...] --output SIG[,...] [options]",
    .summary = "linear models of a diagram at instants of a run",
    .opts = lin_opts,
    .epilog = "The solver options and --set are the settings of the simulation to the instants.\n"
              "Signals are block.port, a block with one output, or a subsystem port; for\n"
              "--input and --output, an input port (block.u) means the signal that drives it.\n",
    .pos_name = "diagram file",
    .min_pos = 1,
    .max_pos = 1};

/* 1 when the models go to a MAT file: --format mat, mat73 or mat5, or no --format and -o NAME.mat
 * (v, when not NULL, gets the version). */
static int mat_output(const lin_args *a, cli_mat_version *v)
{
    cli_mat_version ver = CLI_MAT_V73;
    int is_mat = a->format == LIN_JSON || a->format == LIN_M
                     ? 0
                     : cli_mat_format(a->format >= 0 ? formats[a->format] : NULL, a->out, &ver) > 0;
    if (v) {
        *v = ver;
    }
    return is_mat;
}

static int parse(lin_args *a, int argc, char **argv)
{
    int rc = cli_opts_parse(&cli_cmd_linearize, argc, argv, a, &a->c);
    if (rc != CLI_OK) {
        return rc;
    }
    a->file = a->c.args.val[0];
    if (!isnan(a->c.rel_step)) {
        a->lo.rel_step = a->c.rel_step;
    }
    if (a->c.pade_order > 0) {
        a->lo.pade_order = (int)a->c.pade_order;
    }
    if (a->times.n == 0) {
        fprintf(stderr, "limber linearize: no --at instants\n");
        return CLI_BAD_INPUT;
    }
    if (a->loop) {
        if (add_list(&a->inputs, a->loop) || add_list(&a->outputs, a->loop) ||
            add_list(&a->open, a->loop)) {
            fprintf(stderr, "limber linearize: out of memory\n");
            return CLI_BAD_INPUT;
        }
    }
    if (a->inputs.n == 0 || a->outputs.n == 0) {
        fprintf(stderr,
                "limber linearize: give at least one --input and one --output (or --loop)\n");
        return CLI_BAD_INPUT;
    }
    if (mat_output(a, NULL) && !a->out) {
        fprintf(stderr, "limber linearize: a MAT file needs -o FILE\n");
        return CLI_BAD_INPUT;
    }
    if (a->subsystem && a->blocks.n > 0) {
        fprintf(stderr, "limber linearize: give --blocks or --subsystem, not both\n");
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

static int emit(const lin_args *a, lb_lti_set *set)
{
    lb_diag d;
    lb_diag_clear(&d);
    if (a->loop) {
        /* The transfer from the injected to the returning signal is -L(s) for negative
         * feedback: change the sign so margins apply directly. */
        for (int k = 0; k < set->n; k++) {
            lb_lti *m = set->models[k];
            for (int i = 0; i < m->p * m->n; i++) {
                m->C[i] = m->C[i] != 0 ? -m->C[i] : 0.0; /* no -0 in the file */
            }
            for (int i = 0; i < m->p * m->m; i++) {
                m->D[i] = m->D[i] != 0 ? -m->D[i] : 0.0;
            }
        }
    }
    {
        cli_mat_version v;
        if (mat_output(a, &v)) {
            char err[1024];
            if (cli_mat_write_lti(a->out, v, set, a->file, err, sizeof err) != 0) {
                fprintf(stderr, "limber linearize: %s\n", err);
                return CLI_SIM_FAILED;
            }
            return CLI_OK;
        }
    }
    if (a->format == LIN_M) {
        FILE *f = a->out ? fopen(a->out, "w") : stdout;
        if (!f) {
            perror(a->out);
            return CLI_BAD_INPUT;
        }
        write_m(f, set);
        if (a->out && fclose(f) != 0) {
            perror(a->out);
            return CLI_SIM_FAILED;
        }
        return CLI_OK;
    }
    if (a->out) {
        if (lb_lti_save(set, a->out, &d) != LB_OK) {
            cli_print_diag(&d);
            return CLI_SIM_FAILED;
        }
        return CLI_OK;
    }
    {
        char *text = NULL;
        if (lb_lti_write_string(set, &text, &d) != LB_OK) {
            cli_print_diag(&d);
            return CLI_SIM_FAILED;
        }
        fputs(text, stdout);
        lb_free(set->ctx, text);
    }
    return CLI_OK;
}

int cmd_linearize(int argc, char **argv)
{
    lin_args a;
    lb_context *ctx = NULL;
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_lti_set *set = NULL;
    lb_diag d;
    int rc;
    memset(&a, 0, sizeof a);
    a.format = -1;
    lb_lin_options_init(&a.lo);
    cli_limits_init(&a.limits);
    cli_common_init(&a.c);
    rc = parse(&a, argc, argv);
    a.c.sim.max_abs = a.limits.max_abs;
    if (rc != CLI_OK) {
        rc = rc == CLI_HELP_SHOWN ? CLI_OK : rc;
        goto done;
    }
    ctx = cli_context_with(&a.c.plugins);
    cli_limits_apply(ctx, &a.limits);
    m = ctx ? cli_load(ctx, a.file) : NULL;
    if (!m || cli_model_edits("linearize", m, &a.c.edits) != CLI_OK) {
        rc = CLI_BAD_INPUT;
        goto done;
    }
    lb_diag_clear(&d);
    if (lb_system_compile(ctx, m, &sys, &d) != LB_OK) {
        cli_print_diag(&d);
        rc = CLI_BAD_INPUT;
        goto done;
    }
    a.lo.times = a.times.v;
    a.lo.n_times = a.times.n;
    a.lo.inputs = (const char *const *)a.inputs.v;
    a.lo.n_inputs = a.inputs.n;
    a.lo.outputs = (const char *const *)a.outputs.v;
    a.lo.n_outputs = a.outputs.n;
    a.lo.blocks = a.blocks.n ? (const char *const *)a.blocks.v : NULL;
    a.lo.n_blocks = a.blocks.n;
    a.lo.open = a.open.n ? (const char *const *)a.open.v : NULL;
    a.lo.n_open = a.open.n;
    a.lo.subsystem = a.subsystem;
    a.lo.trajectory = a.trajectory;
    a.lo.sim = &a.c.sim;
    {
        /* The engine reports no progress while it simulates to the instants: the line shows
         * what it does and for how long (on a terminal). */
        cli_progress p;
        lb_status st;
        char what[96];
        snprintf(what, sizeof what, "%s %d instant%s",
                 a.trajectory ? "linearizing at" : "simulating to and linearizing at", a.times.n,
                 a.times.n == 1 ? "" : "s");
        cli_progress_start(&p, "linearize", a.c.quiet);
        cli_progress_ticker_start(&p, what);
        st = lb_system_linearize(sys, &a.lo, &set, &d);
        cli_progress_ticker_stop(&p);
        if (st != LB_OK) {
            cli_print_diag(&d);
            rc = st == LB_ERR_SOLVER || st == LB_ERR_NOMEM ? CLI_SIM_FAILED : CLI_BAD_INPUT;
            goto done;
        }
    }
    rc = emit(&a, set);
done:
    lb_lti_set_destroy(set);
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    free(a.times.v);
    list_free(&a.inputs);
    list_free(&a.outputs);
    list_free(&a.blocks);
    list_free(&a.open);
    cli_common_free(&a.c);
    return rc;
}
