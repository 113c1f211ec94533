/*
 * limber tune FILE --param NAME[,...] --loop SIG --at T1,T2,... --pm-min DEG|--gm-min DB|
 * --gm-low-max DB [options]: adjust top-level parameters so that the margin requirements hold at
 * every instant, maximizing the worst normalized slack (docs/lti.md, "Tuning: limber tune").
 *
 * The search is NLopt's COBYLA on the epigraph form of the max-min problem: maximize tau over
 * (z, tau) subject to tau <= slack_ik(p(z)) for every instant k and requirement i, z the
 * parameters mapped onto [0, 1] by their bounds (on a log scale for a positive box). COBYLA is
 * derivative-free (each slack costs a simulation and a linearization; there is no gradient) and
 * takes the many inequality constraints directly; the max-min objective itself is not smooth,
 * which the epigraph form hides from it. Every evaluation is one run of the diagram to the last
 * instant: the operating points move with the parameters.
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <nlopt.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "tools/cli.h"
#include "tools/numfmt.h"
#include "tools/tune.h"

/* The exit code when the requirements still fail after the search (as lti margins' 3). */
enum { TUNE_REQUIREMENT_FAILED = 3 };

typedef struct names {
    char **v;
    int n;
} names;

typedef struct tune_args {
    const char *file, *loop, *out, *table;
    names params, bounds;
    cli_times times;
    double pm_min, gm_min, gm_low_max, drift_max, w_min, w_max;
    long max_evals;
    cli_common c;
    cli_limits limits;
} tune_args;

static int add_names(names *l, const char *text, int split)
{
    char *copy = strdup(text);
    char *save = NULL;
    if (!copy) {
        return -1;
    }
    for (char *tok = split ? strtok_r(copy, ",", &save) : copy; tok;
         tok = split ? strtok_r(NULL, ",", &save) : NULL) {
        char **v = realloc(l->v, (size_t)(l->n + 1) * sizeof *v);
        if (!v) {
            free(copy);
            return -1;
        }
        l->v = v;
        if (!(v[l->n] = strdup(tok))) {
            free(copy);
            return -1;
        }
        l->n++;
    }
    free(copy);
    return 0;
}

static void names_free(names *l)
{
    for (int i = 0; i < l->n; i++) {
        free(l->v[i]);
    }
    free(l->v);
}

static int param_option(const char *cmd, const char *opt, const char *val, void *dst)
{
    if (add_names(dst, val, 1) != 0) {
        fprintf(stderr, "limber %s: %s: out of memory\n", cmd, opt);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

static int bounds_option(const char *cmd, const char *opt, const char *val, void *dst)
{
    if (add_names(dst, val, 0) != 0) {
        fprintf(stderr, "limber %s: %s: out of memory\n", cmd, opt);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

#define TUNE(field) offsetof(tune_args, field)

static const cli_opt tune_opts[] = {
    {.name = "param",
     .kind = CLI_CUSTOM,
     .metavar = "NAME[,...]",
     .offset = TUNE(params),
     .parse = param_option,
     .help = "the top-level parameters to adjust; repeatable"},
    {.name = "loop",
     .kind = CLI_STRING,
     .metavar = "SIG",
     .offset = TUNE(loop),
     .help = "the loop signal, as limber linearize --loop SIG"},
    {.name = "at",
     .kind = CLI_TIMES,
     .metavar = "T[,T2,...]",
     .offset = TUNE(times),
     .help = "the instants where the requirements must hold; repeatable"},
    {.name = "pm-min",
     .kind = CLI_NUMBER,
     .metavar = "DEG",
     .offset = TUNE(pm_min),
     .help = "requirement |phase margin| >= DEG (> 0) at every\ngain crossover"},
    {.name = "gm-min",
     .kind = CLI_NUMBER,
     .metavar = "DB",
     .offset = TUNE(gm_min),
     .help = "requirement upper gain margin >= DB (> 0)"},
    {.name = "gm-low-max",
     .kind = CLI_NUMBER,
     .metavar = "DB",
     .offset = TUNE(gm_low_max),
     .help = "requirement lower gain margin <= DB (< 0)"},
    {.name = "drift-max",
     .kind = CLI_NUMBER,
     .metavar = "SIGMA",
     .offset = TUNE(drift_max),
     .help = "closed-loop poles with re < SIGMA (1/s) count as stable\n(default 0)"},
    {.name = "bounds",
     .kind = CLI_CUSTOM,
     .metavar = "NAME=LO:HI",
     .offset = TUNE(bounds),
     .parse = bounds_option,
     .help = "the search box of a parameter (default: a factor 4\neither side of its start "
             "value); repeatable"},
    {.name = "max-evals",
     .kind = CLI_WHOLE,
     .metavar = "N",
     .offset = TUNE(max_evals),
     .min = 1,
     .max = 1000000L,
     .help = "at most N evaluations (runs) in the search (default 200)"},
    {.name = "w-min",
     .kind = CLI_NUMBER,
     .metavar = "W",
     .offset = TUNE(w_min),
     .help = "lowest frequency of the margin search, rad/s"},
    {.name = "w-max",
     .kind = CLI_NUMBER,
     .metavar = "W",
     .offset = TUNE(w_max),
     .help = "highest frequency of the margin search, rad/s"},
    {.name = "output-file",
     .letter = 'o',
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = TUNE(out),
     .help = "write the --set lines there (default: standard output)"},
    {.name = "table",
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = TUNE(table),
     .help = "also write the margin tables before and after as CSV"},
    {.kind = CLI_INCLUDE, .include = cli_opts_lin},
    {.kind = CLI_INCLUDE, .include = cli_opts_solver},
    {.kind = CLI_INCLUDE, .include = cli_opts_set},
    {.kind = CLI_INCLUDE, .include = cli_opts_plugin},
    {.kind = CLI_INCLUDE, .include = cli_opts_quiet},
    CLI_LIMIT_OPT(tune_args, limits),
    CLI_MAX_ABS_OPT(tune_args, limits),
    {0}};

#undef TUNE

const cli_command cli_cmd_tune = {
    .name = "tune",
    .synopsis = "FILE --param NAME[,...] --loop SIG --at T[,T2,...] --pm-min DEG [options]",
    .summary = "adjust parameters so that loop margins hold at every instant",
    .opts = tune_opts,
    .epilog = "Maximizes the worst normalized slack of the requirements over the instants\n"
              "(NLopt COBYLA); the margin tables before and after go to standard error, the\n"
              "tuned values as --set NAME=VALUE lines to standard output (or -o). The solver\n"
              "options and --set are the settings of the runs (--set also gives start values).\n"
              "Exit codes: 0 success, 1 a run failed, 2 bad input or usage, 3 the requirements\n"
              "cannot all be met within the bounds (the best values found are written).\n",
    .pos_name = "diagram file",
    .min_pos = 1,
    .max_pos = 1};

/* ---- the parameters: start values and the search box ---------------------------------------- */

typedef struct space {
    int n;
    double *p0, *lo, *hi;
    int *logscale;
} space;

static void space_free(space *s)
{
    free(s->p0);
    free(s->lo);
    free(s->hi);
    free(s->logscale);
}

/* The start values: each parameter's text in the diagram (after --set) must be a number. The
 * tools see a model through the public API only, so the text is read back from its JSON. */
static int start_values(lb_context *ctx, const lb_model *m, const names *par, double *p0)
{
    char *text = NULL;
    lb_diag d;
    cJSON *root, *defs;
    int rc = CLI_OK;
    lb_diag_clear(&d);
    if (lb_model_write_string(m, LB_FORMAT_JSON, &text, &d) != LB_OK) {
        cli_print_diag(&d);
        return CLI_BAD_INPUT;
    }
    root = cJSON_Parse(text);
    lb_free(ctx, text);
    if (!root) {
        fprintf(stderr, "limber tune: out of memory\n");
        return CLI_BAD_INPUT;
    }
    defs = cJSON_GetObjectItemCaseSensitive(root, "parameters");
    for (int i = 0; i < par->n && rc == CLI_OK; i++) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(defs, par->v[i]);
        char *end = NULL;
        if (cJSON_IsNumber(v)) {
            p0[i] = v->valuedouble;
        } else if (cJSON_IsString(v)) {
            p0[i] = strtod(v->valuestring, &end);
            while (end && (*end == ' ' || *end == '\t')) {
                end++;
            }
            if (end == v->valuestring || *end != '\0') {
                fprintf(stderr,
                        "limber tune: --param %s: its value is the expression '%s'; "
                        "tune starts from a number (give one with --set %s=VALUE)\n",
                        par->v[i], v->valuestring, par->v[i]);
                rc = CLI_BAD_INPUT;
            }
        } else {
            fprintf(stderr, "limber tune: --param %s: no such top-level parameter\n", par->v[i]);
            rc = CLI_BAD_INPUT;
        }
        if (rc == CLI_OK && !isfinite(p0[i])) {
            fprintf(stderr, "limber tune: --param %s: the start value is not finite\n", par->v[i]);
            rc = CLI_BAD_INPUT;
        }
    }
    cJSON_Delete(root);
    return rc;
}

/* --bounds NAME=LO:HI for parameters of --param; the rest get a factor 4 either side. */
static int make_space(const tune_args *a, space *s)
{
    s->n = a->params.n;
    for (int i = 0; i < s->n; i++) {
        double p = s->p0[i];
        s->lo[i] = p > 0 ? p / 4 : 4 * p;
        s->hi[i] = p > 0 ? 4 * p : p / 4;
        s->logscale[i] = -1; /* not bounded yet */
    }
    for (int b = 0; b < a->bounds.n; b++) {
        const char *t = a->bounds.v[b], *eq = strchr(t, '=');
        char *end = NULL, *end2 = NULL;
        double lo, hi;
        int i = 0;
        if (!eq) {
            fprintf(stderr, "limber tune: --bounds needs NAME=LO:HI, got '%s'\n", t);
            return CLI_BAD_INPUT;
        }
        while (i < s->n && (strlen(a->params.v[i]) != (size_t)(eq - t) ||
                            strncmp(a->params.v[i], t, (size_t)(eq - t)) != 0)) {
            i++;
        }
        if (i == s->n) {
            fprintf(stderr, "limber tune: --bounds %s: '%.*s' is not one of the --param names\n", t,
                    (int)(eq - t), t);
            return CLI_BAD_INPUT;
        }
        lo = strtod(eq + 1, &end);
        hi = end && *end == ':' ? strtod(end + 1, &end2) : NAN;
        if (end == eq + 1 || !end2 || end2 == end + 1 || *end2 != '\0' || !isfinite(lo) ||
            !isfinite(hi) || !(lo < hi)) {
            fprintf(stderr, "limber tune: --bounds %s: needs NAME=LO:HI with finite LO < HI\n", t);
            return CLI_BAD_INPUT;
        }
        if (!(s->p0[i] >= lo && s->p0[i] <= hi)) {
            fprintf(stderr, "limber tune: --bounds %s: the start value %g of %s is outside\n", t,
                    s->p0[i], a->params.v[i]);
            return CLI_BAD_INPUT;
        }
        s->lo[i] = lo;
        s->hi[i] = hi;
        s->logscale[i] = 0;
    }
    for (int i = 0; i < s->n; i++) {
        if (s->logscale[i] < 0 && s->p0[i] == 0) {
            fprintf(stderr,
                    "limber tune: --param %s starts at 0: give its box with --bounds "
                    "%s=LO:HI\n",
                    a->params.v[i], a->params.v[i]);
            return CLI_BAD_INPUT;
        }
        /* A box on one side of 0 is searched on a log scale: gains and frequencies matter by
         * ratio. */
        s->logscale[i] = (s->lo[i] > 0 && s->hi[i] > 0) || (s->lo[i] < 0 && s->hi[i] < 0);
    }
    return CLI_OK;
}

static double to_p(const space *s, int i, double z)
{
    z = z < 0 ? 0 : z > 1 ? 1 : z;
    if (s->logscale[i]) {
        double sign = s->lo[i] > 0 ? 1 : -1, a = fabs(s->lo[i]), b = fabs(s->hi[i]);
        /* |p| from |lo| to |hi| for a positive box, from |hi| to |lo| for a negative one */
        return sign > 0 ? a * pow(b / a, z) : -(b * pow(a / b, z));
    }
    return s->lo[i] + z * (s->hi[i] - s->lo[i]);
}

static double to_z(const space *s, int i, double p)
{
    if (s->logscale[i]) {
        double a = fabs(s->lo[i]), b = fabs(s->hi[i]);
        return s->lo[i] > 0 ? log(p / a) / log(b / a) : log(-p / b) / log(a / b);
    }
    return (p - s->lo[i]) / (s->hi[i] - s->lo[i]);
}

/* ---- the search ------------------------------------------------------------------------------ */

typedef struct search {
    tune_problem *P;
    const space *S;
    nlopt_opt opt;
    double *p, *best;
    double best_worst;
    long evals, failed, max_evals;
    int error; /* out of memory or a value that cannot be set: stop */
    cli_progress prog;
} search;

/* NLopt's vector constraint: tau - slack_ik(p(z)) <= 0 for every instant and given requirement.
 * Each call is one evaluation; the best parameters by the true worst slack are kept. */
static void constraints(unsigned m, double *result, unsigned n, const double *x, double *grad,
                        void *data)
{
    search *S = data;
    tune_problem *P = S->P;
    tune_result r;
    int given[TUNE_N_REQ] = {P->req.has_pm, P->req.has_gm, P->req.has_low};
    unsigned c = 0;
    (void)grad; /* COBYLA asks for none */
    for (int i = 0; i < S->S->n; i++) {
        S->p[i] = to_p(S->S, i, x[i]);
    }
    if (tune_evaluate(P, S->p, &r) != 0) {
        S->error = 1;
        nlopt_force_stop(S->opt);
        for (unsigned i = 0; i < m; i++) {
            result[i] = 0;
        }
        tune_result_free(&r);
        return;
    }
    S->evals++;
    S->failed += r.failed;
    for (int k = 0; k < r.n; k++) {
        for (int q = 0; q < TUNE_N_REQ; q++) {
            if (given[q] && c < m) {
                result[c++] = x[n - 1] - r.inst[k].slack[q];
            }
        }
    }
    if (r.worst > S->best_worst) {
        S->best_worst = r.worst;
        memcpy(S->best, S->p, (size_t)S->S->n * sizeof *S->best);
    }
    cli_progress_runs(&S->prog, S->evals, S->failed, S->max_evals);
    tune_result_free(&r);
}

static double objective(unsigned n, const double *x, double *grad, void *data)
{
    (void)grad;
    (void)data;
    return x[n - 1]; /* tau, the worst slack the constraints allow */
}

/* Returns the NLopt result; S->best holds the best values found (the start values at worst). */
static nlopt_result run_search(search *S, const double *p0, double worst0)
{
    int n = S->S->n, given = S->P->req.has_pm + S->P->req.has_gm + S->P->req.has_low;
    unsigned m = (unsigned)(given * S->P->lo.n_times);
    double *x = malloc((size_t)(n + 1) * sizeof *x), *lo = malloc((size_t)(n + 1) * sizeof *lo);
    double *hi = malloc((size_t)(n + 1) * sizeof *hi),
           *step = malloc((size_t)(n + 1) * sizeof *step);
    double *tol = calloc(m, sizeof *tol), f = 0;
    nlopt_result res = NLOPT_OUT_OF_MEMORY;
    S->opt = nlopt_create(NLOPT_LN_COBYLA, (unsigned)n + 1);
    if (!x || !lo || !hi || !step || !tol || !S->opt) {
        goto done;
    }
    for (int i = 0; i < n; i++) {
        x[i] = to_z(S->S, i, p0[i]);
        lo[i] = 0;
        hi[i] = 1;
        step[i] = 0.1;
    }
    x[n] = worst0;
    lo[n] = TUNE_SLACK_FAILED - 1;
    hi[n] = TUNE_SLACK_CAP;
    step[n] = 0.1;
    nlopt_set_lower_bounds(S->opt, lo);
    nlopt_set_upper_bounds(S->opt, hi);
    nlopt_set_initial_step(S->opt, step);
    nlopt_set_max_objective(S->opt, objective, S);
    nlopt_add_inequality_mconstraint(S->opt, m, constraints, S, tol);
    nlopt_set_xtol_abs1(S->opt, 1e-4);
    nlopt_set_maxeval(S->opt, (int)S->max_evals);
    res = nlopt_optimize(S->opt, x, &f);
done:
    if (res == NLOPT_OUT_OF_MEMORY) {
        fprintf(stderr, "limber tune: out of memory\n");
        S->error = 1;
    }
    nlopt_destroy(S->opt);
    S->opt = NULL;
    free(x);
    free(lo);
    free(hi);
    free(step);
    free(tol);
    return res;
}

/* ---- the report -------------------------------------------------------------------------------- */

static void print_values(FILE *f, const names *par, const double *p, const char *sep,
                         const char *prefix)
{
    for (int i = 0; i < par->n; i++) {
        char text[CLI_NUM_MAX];
        cli_num_format(text, p[i]);
        fprintf(f, "%s%s%s=%s", i ? sep : "", prefix, par->v[i], text);
    }
}

static void report(const char *when, const names *par, const double *p, const tune_result *r,
                   FILE *table)
{
    fprintf(stderr, "limber tune: %s: ", when);
    print_values(stderr, par, p, ", ", "");
    if (r->failed) {
        fprintf(stderr, ": the run or the linearization failed\n");
    } else {
        fprintf(stderr,
                ": worst slack %.4g (%s at t = %g); requirements fail at %d of %d "
                "instants\n",
                r->worst, tune_req_name(r->worst_r), r->inst[r->worst_k].t, r->n_failed, r->n);
    }
    tune_table_print(stderr, r);
    if (table) {
        char *text = NULL;
        size_t len = 0;
        FILE *mem = open_memstream(&text, &len);
        if (mem) {
            tune_table_print(mem, r);
            fclose(mem);
            /* the same rows with "when" first */
            for (char *line = text, *nl; line && *line; line = nl ? nl + 1 : NULL) {
                nl = strchr(line, '\n');
                if (line == text) {
                    if (ftell(table) == 0) {
                        fprintf(table, "when,%.*s\n", (int)(nl ? nl - line : (long)strlen(line)),
                                line);
                    }
                    continue;
                }
                fprintf(table, "%s,%.*s\n", when, (int)(nl ? nl - line : (long)strlen(line)), line);
            }
        }
        free(text);
    }
}

/* ---- the command ------------------------------------------------------------------------------ */

static int parse(tune_args *a, int argc, char **argv)
{
    int rc = cli_opts_parse(&cli_cmd_tune, argc, argv, a, &a->c);
    if (rc != CLI_OK) {
        return rc;
    }
    a->file = a->c.args.val[0];
    if (a->params.n == 0) {
        fprintf(stderr, "limber tune: no --param to adjust\n");
        return CLI_BAD_INPUT;
    }
    if (!a->loop) {
        fprintf(stderr, "limber tune: no --loop signal\n");
        return CLI_BAD_INPUT;
    }
    if (a->times.n == 0) {
        fprintf(stderr, "limber tune: no --at instants\n");
        return CLI_BAD_INPUT;
    }
    if (isnan(a->pm_min) && isnan(a->gm_min) && isnan(a->gm_low_max)) {
        fprintf(stderr, "limber tune: no requirement: give --pm-min, --gm-min or --gm-low-max\n");
        return CLI_BAD_INPUT;
    }
    /* The slacks are relative to the requirements, so each must be away from 0. */
    if (!isnan(a->pm_min) && !(a->pm_min > 0 && a->pm_min < 180)) {
        fprintf(stderr, "limber tune: --pm-min must be between 0 and 180 degrees, got %g\n",
                a->pm_min);
        return CLI_BAD_INPUT;
    }
    if (!isnan(a->gm_min) && !(a->gm_min > 0)) {
        fprintf(stderr, "limber tune: --gm-min must be > 0 dB, got %g\n", a->gm_min);
        return CLI_BAD_INPUT;
    }
    if (!isnan(a->gm_low_max) && !(a->gm_low_max < 0)) {
        fprintf(stderr, "limber tune: --gm-low-max must be < 0 dB, got %g\n", a->gm_low_max);
        return CLI_BAD_INPUT;
    }
    for (int i = 0; i < a->params.n; i++) {
        for (int j = 0; j < i; j++) {
            if (strcmp(a->params.v[i], a->params.v[j]) == 0) {
                fprintf(stderr, "limber tune: --param %s is given twice\n", a->params.v[i]);
                return CLI_BAD_INPUT;
            }
        }
    }
    return CLI_OK;
}

static int check_params(lb_model *m, const names *par)
{
    for (int i = 0; i < par->n; i++) {
        if (!lb_model_has_param(m, par->v[i])) {
            lb_diag d;
            /* the override's message suggests the closest name the diagram defines */
            lb_model_override_param(m, par->v[i], "0", &d);
            fprintf(stderr, "limber tune: --param %s: %s\n", par->v[i], d.message);
            return CLI_BAD_INPUT;
        }
    }
    return CLI_OK;
}

static int write_values(const tune_args *a, const double *p)
{
    FILE *f = a->out ? fopen(a->out, "w") : stdout;
    if (!f) {
        fprintf(stderr, "limber tune: cannot write '%s'\n", a->out);
        return CLI_BAD_INPUT;
    }
    print_values(f, &a->params, p, "\n", "--set ");
    fputc('\n', f);
    if (a->out && fclose(f) != 0) {
        fprintf(stderr, "limber tune: cannot write '%s'\n", a->out);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

static int tune(tune_args *a, lb_context *ctx, lb_model *m)
{
    tune_problem P;
    space sp;
    search S;
    tune_result before, after;
    FILE *table = NULL;
    const char *loop[1] = {a->loop};
    int rc = CLI_OK, n = a->params.n;
    nlopt_result res;
    memset(&P, 0, sizeof P);
    memset(&sp, 0, sizeof sp);
    memset(&S, 0, sizeof S);
    memset(&before, 0, sizeof before);
    memset(&after, 0, sizeof after);
    sp.p0 = calloc((size_t)n, sizeof *sp.p0);
    sp.lo = calloc((size_t)n, sizeof *sp.lo);
    sp.hi = calloc((size_t)n, sizeof *sp.hi);
    sp.logscale = calloc((size_t)n, sizeof *sp.logscale);
    S.p = calloc((size_t)n, sizeof *S.p);
    S.best = calloc((size_t)n, sizeof *S.best);
    if (!sp.p0 || !sp.lo || !sp.hi || !sp.logscale || !S.p || !S.best) {
        fprintf(stderr, "limber tune: out of memory\n");
        rc = CLI_BAD_INPUT;
        goto done;
    }
    if ((rc = check_params(m, &a->params)) != CLI_OK ||
        (rc = start_values(ctx, m, &a->params, sp.p0)) != CLI_OK ||
        (rc = make_space(a, &sp)) != CLI_OK) {
        goto done;
    }
    P.ctx = ctx;
    P.model = m;
    P.n_par = n;
    P.names = a->params.v;
    lb_lin_options_init(&P.lo);
    if (a->c.rel_step > 0) {
        P.lo.rel_step = a->c.rel_step;
    }
    if (a->c.pade_order > 0) {
        P.lo.pade_order = (int)a->c.pade_order;
    }
    P.lo.times = a->times.v;
    P.lo.n_times = a->times.n;
    P.lo.inputs = P.lo.outputs = P.lo.open = loop;
    P.lo.n_inputs = P.lo.n_outputs = P.lo.n_open = 1;
    P.lo.sim = &a->c.sim;
    P.w_min = a->w_min;
    P.w_max = a->w_max;
    P.req = (tune_req){a->pm_min,         a->gm_min,         a->gm_low_max,        a->drift_max,
                       !isnan(a->pm_min), !isnan(a->gm_min), !isnan(a->gm_low_max)};
    if (a->table && !(table = fopen(a->table, "w"))) {
        fprintf(stderr, "limber tune: cannot write '%s'\n", a->table);
        rc = CLI_BAD_INPUT;
        goto done;
    }

    /* The start values: a diagram that does not compile, or a loop signal it does not have,
     * is bad input; a run that fails there is only a bad start. */
    if (tune_evaluate(&P, sp.p0, &before) != 0) {
        rc = CLI_BAD_INPUT;
        goto done;
    }
    if (before.failed && before.diag.status != LB_ERR_SOLVER) {
        cli_print_diag(&before.diag);
        rc = CLI_BAD_INPUT;
        goto done;
    }
    report("before", &a->params, sp.p0, &before, table);

    S.P = &P;
    S.S = &sp;
    S.best_worst = before.worst;
    memcpy(S.best, sp.p0, (size_t)n * sizeof *S.best);
    S.max_evals = a->max_evals > 0 ? a->max_evals : 200;
    cli_progress_start(&S.prog, "tune", a->c.quiet);
    res = run_search(&S, sp.p0, before.failed ? TUNE_SLACK_FAILED : before.worst);
    cli_progress_clear(&S.prog);
    if (S.error) {
        rc = CLI_BAD_INPUT;
        goto done;
    }
    fprintf(stderr, "limber tune: %ld evaluations (NLopt COBYLA: %s)%s\n", S.evals,
            nlopt_result_to_string(res), S.failed ? "; some runs failed and counted as worst" : "");
    if (tune_evaluate(&P, S.best, &after) != 0) {
        rc = CLI_BAD_INPUT;
        goto done;
    }
    report("after", &a->params, S.best, &after, table);
    if ((rc = write_values(a, S.best)) != CLI_OK) {
        goto done;
    }
    if (after.failed) {
        cli_print_diag(&after.diag);
        rc = CLI_SIM_FAILED;
    } else if (after.n_failed > 0) {
        fprintf(stderr,
                "limber tune: the requirements cannot all be met within the bounds: "
                "%s still fails at %d of %d instants (worst at t = %g); the best values "
                "found are written\n",
                tune_req_name(after.worst_r), after.n_failed, after.n, after.inst[after.worst_k].t);
        rc = TUNE_REQUIREMENT_FAILED;
    }
done:
    if (table && fclose(table) != 0 && rc == CLI_OK) {
        fprintf(stderr, "limber tune: cannot write '%s'\n", a->table);
        rc = CLI_BAD_INPUT;
    }
    tune_result_free(&before);
    tune_result_free(&after);
    space_free(&sp);
    free(S.p);
    free(S.best);
    return rc;
}

int cmd_tune(int argc, char **argv)
{
    tune_args a;
    lb_context *ctx = NULL;
    lb_model *m = NULL;
    int rc;
    memset(&a, 0, sizeof a);
    a.pm_min = a.gm_min = a.gm_low_max = NAN;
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
    if (!m || cli_model_edits("tune", m, &a.c.edits) != CLI_OK) {
        rc = CLI_BAD_INPUT;
        goto done;
    }
    rc = tune(&a, ctx, m);
done:
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    free(a.times.v);
    names_free(&a.params);
    names_free(&a.bounds);
    cli_common_free(&a.c);
    return rc;
}
