/*
 * limber linearize FILE --at T[,T2...] --input SIG[,...] --output SIG[,...] [options]:
 * linear models of a diagram (or part of it) at instants of a run, as lin.json or an
 * Octave/MATLAB script.
 */
#include <stdlib.h>
#include <string.h>

#include "limber/linearize.h"
#include "tools/cli.h"
#include "tools/mat.h"

static void lin_usage(FILE *f)
{
    fprintf(f,
            "usage: limber linearize FILE --at T[,T2,...] --input SIG[,...] --output SIG[,...]\n"
            "  --blocks PATH,...     the subgraph: these blocks (default: the whole diagram)\n"
            "  --subsystem PATH      the subgraph: every block under this subsystem\n"
            "  --open SIG[,...]      break these signals (their consumers see a constant)\n"
            "  --loop SIG            loop transfer L(s) at SIG for negative feedback: input,\n"
            "                        output and opening at SIG, sign changed\n"
            "  --trajectory FILE     take the instants from a stored trajectory (limber run\n"
            "                        --trajectory) instead of simulating to them\n"
            "  -o, --output-file F   write there (default: standard output)\n"
            "  --format json|m|mat|mat73|mat5  lin.json (default), an Octave/MATLAB script,\n"
            "                        or a MAT file v7.3 (mat) or v5; -o NAME.mat means mat\n"
            "  --rel-step R          central-difference step relative to max(|v|, 1) (1e-5)\n"
            "  --pade-order N        order of the delays' Pade approximants (2)\n"
            "  --solver, --step, --rtol, --atol, --max-step, --set NAME=EXPR\n"
            "                        settings of the simulation to the instants\n"
            "  --limit NAME=VALUE, --max-abs X   budgets and the growth watchdog, as for run\n"
            "Signals are block.port, a block with one output, or a subsystem port; for\n"
            "--input and --output, an input port (block.u) means the signal that drives it.\n");
}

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
    const char *file, *out, *format, *subsystem, *trajectory, *loop;
    list times, inputs, outputs, blocks, open;
    lb_lin_options lo;
    lb_sim_options so;
    cli_limits limits; /* --limit, --max-abs */
} lin_args;

/* 1 when the models go to a MAT file: --format mat, mat73 or mat5, or no --format and -o NAME.mat
 * (v, when not NULL, gets the version). */
static int mat_output(const lin_args *a, cli_mat_version *v)
{
    cli_mat_version ver;
    int is_mat = a->format && (strcmp(a->format, "json") == 0 || strcmp(a->format, "m") == 0)
                     ? 0
                     : cli_mat_format(a->format, a->out, &ver) > 0;
    if (v) {
        *v = ver;
    }
    return is_mat;
}

static int parse(lin_args *a, int argc, char **argv)
{
    for (int i = 1; i < argc; i++) {
        const char *opt = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        list *l = strcmp(opt, "--at") == 0       ? &a->times
                  : strcmp(opt, "--input") == 0  ? &a->inputs
                  : strcmp(opt, "--output") == 0 ? &a->outputs
                  : strcmp(opt, "--blocks") == 0 ? &a->blocks
                  : strcmp(opt, "--open") == 0   ? &a->open
                                                 : NULL;
        double *num = strcmp(opt, "--rel-step") == 0 ? &a->lo.rel_step
                      : strcmp(opt, "--step") == 0   ? &a->so.step
                      : strcmp(opt, "--rtol") == 0   ? &a->so.rtol
                      : strcmp(opt, "--atol") == 0   ? &a->so.atol
                      : strcmp(opt, "--max-step") == 0 ? &a->so.max_step
                                                       : NULL;
        const char **str = strcmp(opt, "-o") == 0 || strcmp(opt, "--output-file") == 0
                               ? &a->out
                           : strcmp(opt, "--format") == 0     ? &a->format
                           : strcmp(opt, "--subsystem") == 0  ? &a->subsystem
                           : strcmp(opt, "--trajectory") == 0 ? &a->trajectory
                           : strcmp(opt, "--loop") == 0       ? &a->loop
                           : strcmp(opt, "--solver") == 0     ? &a->so.solver
                                                              : NULL;
        int lim = cli_limit_option("linearize", argc, argv, &i, &a->limits, 1);
        if (lim != 0) {
            if (lim < 0) {
                return CLI_BAD_INPUT;
            }
            continue;
        }
        if (strcmp(opt, "--help") == 0 || strcmp(opt, "-h") == 0) {
            lin_usage(stdout);
            return -1;
        }
        if (l || num || str || strcmp(opt, "--pade-order") == 0 || strcmp(opt, "--set") == 0) {
            if (!val) {
                fprintf(stderr, "limber linearize: %s needs a value\n", opt);
                return CLI_BAD_INPUT;
            }
            i++;
        }
        if (l) {
            if (add_list(l, val) != 0) {
                return CLI_BAD_INPUT;
            }
        } else if (num) {
            if (!cli_number("linearize", opt, val, num)) {
                return CLI_BAD_INPUT;
            }
        } else if (str) {
            *str = val;
        } else if (strcmp(opt, "--pade-order") == 0) {
            double v;
            if (!cli_number("linearize", opt, val, &v) || v < 1 || v > 10 || v != (int)v) {
                fprintf(stderr, "limber linearize: --pade-order needs a whole number 1..10\n");
                return CLI_BAD_INPUT;
            }
            a->lo.pade_order = (int)v;
        } else if (strcmp(opt, "--set") == 0) {
            /* applied to the model after loading */
        } else if (opt[0] == '-') {
            fprintf(stderr, "limber linearize: unknown option '%s'\n", opt);
            lin_usage(stderr);
            return CLI_BAD_INPUT;
        } else if (a->file) {
            fprintf(stderr, "limber linearize: more than one diagram file\n");
            return CLI_BAD_INPUT;
        } else {
            a->file = opt;
        }
    }
    if (!a->file || a->times.n == 0) {
        fprintf(stderr, "limber linearize: %s\n", !a->file ? "no diagram file" : "no --at instants");
        lin_usage(stderr);
        return CLI_BAD_INPUT;
    }
    if (a->loop) {
        if (add_list(&a->inputs, a->loop) || add_list(&a->outputs, a->loop) ||
            add_list(&a->open, a->loop)) {
            return CLI_BAD_INPUT;
        }
    }
    if (a->inputs.n == 0 || a->outputs.n == 0) {
        fprintf(stderr, "limber linearize: give at least one --input and one --output (or --loop)\n");
        return CLI_BAD_INPUT;
    }
    if (a->format && strcmp(a->format, "json") != 0 && strcmp(a->format, "m") != 0 &&
        !mat_output(a, NULL)) {
        fprintf(stderr, "limber linearize: --format is json, m, mat, mat73 or mat5, not '%s'\n",
                a->format);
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

static int apply_sets(lb_model *m, int argc, char **argv)
{
    for (int i = 1; i + 1 < argc; i++) {
        if (strcmp(argv[i], "--set") == 0) {
            if (cli_model_edit("linearize", m, "--set", argv[i + 1]) != CLI_OK) {
                return CLI_BAD_INPUT;
            }
            i++;
        }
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
    if (a->format && strcmp(a->format, "m") == 0) {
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
    double *times = NULL;
    lb_diag d;
    int rc;
    memset(&a, 0, sizeof a);
    lb_lin_options_init(&a.lo);
    lb_sim_options_init(&a.so);
    a.so.origin = "the command line";
    cli_limits_init(&a.limits);
    rc = parse(&a, argc, argv);
    a.so.max_abs = a.limits.max_abs;
    if (rc < 0) {
        rc = CLI_OK; /* --help */
        goto done;
    }
    if (rc != CLI_OK) {
        goto done;
    }
    times = malloc((size_t)a.times.n * sizeof *times);
    for (int i = 0; times && i < a.times.n; i++) {
        if (!cli_number("linearize", "--at", a.times.v[i], &times[i])) {
            rc = CLI_BAD_INPUT;
            goto done;
        }
    }
    ctx = cli_context();
    cli_limits_apply(ctx, &a.limits);
    m = ctx ? cli_load(ctx, a.file) : NULL;
    if (!m || apply_sets(m, argc, argv) != CLI_OK) {
        rc = CLI_BAD_INPUT;
        goto done;
    }
    lb_diag_clear(&d);
    if (lb_system_compile(ctx, m, &sys, &d) != LB_OK) {
        cli_print_diag(&d);
        rc = CLI_BAD_INPUT;
        goto done;
    }
    a.lo.times = times;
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
    a.lo.sim = &a.so;
    {
        lb_status st = lb_system_linearize(sys, &a.lo, &set, &d);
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
    free(times);
    list_free(&a.times);
    list_free(&a.inputs);
    list_free(&a.outputs);
    list_free(&a.blocks);
    list_free(&a.open);
    return rc;
}
