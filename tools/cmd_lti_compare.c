/*
 * limber lti compare LIN.json DIAGRAM [options]: a linear model against the diagram it came
 * from: the response of both to a small step on the model's input at the model's instant.
 */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "limber/linearize.h"
#include "tools/cli.h"

typedef struct cmp_args {
    const char *lin, *diagram, *input, *output, *trajectory;
    double at, amplitude, t_end; /* at: NAN when not given */
    long points;
    int have_at;
} cmp_args;

#define CMP(field) offsetof(cmp_args, field)

static const cli_opt compare_opts[] = {
    {.name = "at",
     .kind = CLI_NUMBER,
     .metavar = "T",
     .offset = CMP(at),
     .help = "the model nearest T (default: the first)"},
    {.name = "input",
     .kind = CLI_STRING,
     .metavar = "NAME",
     .offset = CMP(input),
     .help = "the model input to step (default: the first)"},
    {.name = "output",
     .kind = CLI_STRING,
     .metavar = "NAME",
     .offset = CMP(output),
     .help = "the model output to compare (default: the first)"},
    {.name = "amplitude",
     .kind = CLI_NUMBER,
     .metavar = "A",
     .offset = CMP(amplitude),
     .help = "step size on the diagram (default 1e-4 max(|u0|, 1))"},
    {.name = "t-end",
     .kind = CLI_NUMBER,
     .metavar = "D",
     .offset = CMP(t_end),
     .help = "duration (default: from the model's slowest pole)"},
    {.name = "points",
     .kind = CLI_WHOLE,
     .metavar = "N",
     .offset = CMP(points),
     .min = 2,
     .max = 1000000L,
     .help = "rows (default 201)"},
    {.name = "trajectory",
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = CMP(trajectory),
     .help = "resume the diagram from this trajectory instead of\nrunning to T"},
    {0}};

#undef CMP

const cli_command cli_cmd_lti_compare = {
    .name = "lti compare",
    .synopsis = "LIN.json DIAGRAM [options]",
    .summary = "the model against its diagram: the step response of both",
    .opts = compare_opts,
    .epilog = "Prints CSV: t, linear, nonlinear (both per unit of step) and the largest\n"
              "difference on standard error.\n",
    .pos_name = "file",
    .min_pos = 0,
    .max_pos = 2};

/* Returns CLI_OK, CLI_HELP_SHOWN or CLI_BAD_INPUT (message printed). */
static int parse(cmp_args *a, int argc, char **argv)
{
    cli_common c;
    int rc;
    a->at = NAN;
    cli_common_init(&c);
    rc = cli_opts_parse(&cli_cmd_lti_compare, argc, argv, a, &c);
    if (rc == CLI_OK && c.args.n < 2) {
        fprintf(stderr, "limber lti compare: give a lin.json file and its diagram\n");
        fprintf(stderr, "usage: limber lti compare %s\n", cli_cmd_lti_compare.synopsis);
        rc = CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        a->lin = c.args.val[0];
        a->diagram = c.args.val[1];
        a->have_at = !isnan(a->at);
    }
    cli_common_free(&c);
    return rc;
}

static const lb_lti *pick_model(const lb_lti_set *set, const cmp_args *a)
{
    const lb_lti *best = set->n > 0 ? set->models[0] : NULL;
    for (int k = 0; a->have_at && k < set->n; k++) {
        if (fabs(set->models[k]->t - a->at) < fabs(best->t - a->at)) {
            best = set->models[k];
        }
    }
    return best;
}

int cmd_lti_compare(int argc, char **argv)
{
    cmp_args a;
    lb_lti_set *set = NULL;
    lb_context *ctx = NULL;
    lb_model *m = NULL;
    lb_system *sys = NULL;
    double *lin = NULL, *dev = NULL;
    lb_diag d;
    int rc = CLI_BAD_INPUT, in, out, n, width = 0, col = 0;
    const lb_lti *model;
    memset(&a, 0, sizeof a);
    rc = parse(&a, argc, argv);
    if (rc != CLI_OK) {
        return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
    }
    rc = CLI_BAD_INPUT; /* until the comparison is printed */
    lb_diag_clear(&d);
    if (lb_lti_load(NULL, a.lin, &set, &d) != LB_OK) {
        cli_print_diag(&d);
        return CLI_BAD_INPUT;
    }
    model = pick_model(set, &a);
    in = !model ? -1 : a.input ? lb_lti_find_input(model, a.input) : (model->m > 0 ? 0 : -1);
    out = !model ? -1 : a.output ? lb_lti_find_output(model, a.output) : (model->p > 0 ? 0 : -1);
    if (in < 0 || out < 0) {
        fprintf(stderr, "%s: no such %s in the model\n", a.lin, in < 0 ? "input" : "output");
        goto done;
    }
    ctx = cli_context();
    m = ctx ? cli_load(ctx, a.diagram) : NULL;
    if (!m) {
        goto done;
    }
    /* Log just the compared signal, so the runs' rows are that signal. A vector output is
     * named "signal[k]": log the signal and compare its k-th element. */
    {
        char base[512];
        const char *br = strrchr(model->outputs[out], '[');
        snprintf(base, sizeof base, "%s", model->outputs[out]);
        if (br && br != model->outputs[out] && br[strlen(br) - 1] == ']') {
            col = atoi(br + 1) - 1;
            base[br - model->outputs[out]] = 0;
        }
        lb_model_clear_logs(m);
        if (lb_model_add_log(m, base, NULL, &d) != LB_OK ||
            lb_system_compile(ctx, m, &sys, &d) != LB_OK) {
            cli_print_diag(&d);
            goto done;
        }
        if (col < 0 || col >= lb_system_logged_width(sys)) {
            fprintf(stderr, "%s: output '%s' does not match the diagram's signal\n", a.lin,
                    model->outputs[out]);
            goto done;
        }
    }
    if (set->model_hash[0] && strtoull(set->model_hash, NULL, 16) != lb_system_hash(sys)) {
        fprintf(stderr,
                "%s: the model was linearized from another diagram (hash %s, %s has "
                "%016llx)\n",
                a.lin, set->model_hash, a.diagram, lb_system_hash(sys));
        goto done;
    }
    {
        double t_end = a.t_end > 0 ? a.t_end : lb_lti_default_t_end(model);
        double amp = a.amplitude != 0 ? a.amplitude : 1e-4 * fmax(fabs(model->u0[in]), 1.0);
        const char *ins[1] = {model->inputs[in]};
        lb_lin_options o;
        double worst = 0, scale = 0;
        n = a.points > 0 ? (int)a.points : 201;
        lin = malloc((size_t)n * (size_t)(model->p + 1) * sizeof *lin);
        dev = malloc((size_t)n * (size_t)lb_system_logged_width(sys) * sizeof *dev);
        if (!lin || !dev || lb_lti_step(model, in, t_end, n, lin, &d) != LB_OK) {
            cli_print_diag(&d);
            rc = CLI_SIM_FAILED;
            goto done;
        }
        lb_lin_options_init(&o);
        o.times = &model->t;
        o.n_times = 1;
        o.inputs = ins;
        o.n_inputs = 1;
        o.trajectory = a.trajectory;
        if (lb_system_step_deviation(sys, &o, amp, t_end, n, dev, &width, &d) != LB_OK) {
            cli_print_diag(&d);
            rc = CLI_SIM_FAILED;
            goto done;
        }
        printf("t,linear,nonlinear\n");
        for (int k = 0; k < n; k++) {
            double yl = lin[k * model->p + out], yn = dev[(size_t)k * (size_t)width + (size_t)col];
            printf("%.17g,%.17g,%.17g\n", model->t + t_end * k / (n - 1), yl, yn);
            worst = fmax(worst, fabs(yl - yn));
            scale = fmax(scale, fabs(yl));
        }
        fprintf(stderr,
                "limber lti compare: %s -> %s at t = %g, step %g: largest difference %.3g "
                "(the linear response peaks at %.3g)\n",
                model->inputs[in], model->outputs[out], model->t, amp, worst, scale);
    }
    rc = CLI_OK;
done:
    free(lin);
    free(dev);
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    lb_lti_set_destroy(set);
    return rc;
}
