/*
 * The option tables' parser (getopt_long), help printer and the tables the commands share.
 * Declarations and conventions: tools/opts.h.
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "tools/cli.h"

/* More entries than any command has; a table that grows past it is refused at parse time. */
#define CLI_MAX_OPTS 96
/* getopt_long's value for entry i of the flattened table: above every short letter. */
#define CLI_LONG_BASE 256

/* ---- the shared tables ----------------------------------------------------------------------- */

static const char *const solver_names[] = {"euler",  "heun",  "rk4",         "dopri5", "bdf",
                                           "bdf-dq", "adams", "adams-fixed", NULL};
static const char *const on_off[] = {"on", "off", NULL};
static const int on_off_values[] = {1, 0};

#define SIM(field) offsetof(cli_common, sim) + offsetof(lb_sim_options, field)

const cli_opt cli_opts_solver[] = {
    {.name = "solver",
     .kind = CLI_STRING,
     .metavar = "NAME",
     .common = 1,
     .offset = SIM(solver),
     .choices = solver_names,
     .help = "euler, heun, rk4, dopri5, bdf, bdf-dq, adams, adams-fixed"},
    {.name = "step",
     .kind = CLI_NUMBER,
     .metavar = "H",
     .common = 1,
     .offset = SIM(step),
     .help = "fixed step (euler, heun, rk4)"},
    {.name = "rtol",
     .kind = CLI_NUMBER,
     .metavar = "R",
     .common = 1,
     .offset = SIM(rtol),
     .help = "relative tolerance of the variable-step solvers"},
    {.name = "atol",
     .kind = CLI_NUMBER,
     .metavar = "A",
     .common = 1,
     .offset = SIM(atol),
     .help = "absolute tolerance of the variable-step solvers"},
    {.name = "max-step",
     .kind = CLI_NUMBER,
     .metavar = "H",
     .common = 1,
     .offset = SIM(max_step),
     .help = "largest step of the variable-step solvers"},
    {.name = "zero-crossings",
     .kind = CLI_ENUM,
     .common = 1,
     .offset = SIM(zero_crossings),
     .choices = on_off,
     .values = on_off_values,
     .help = "locate zero crossings (variable-step solvers)"},
    {0}};

const cli_opt cli_opts_times[] = {{.name = "stop-time",
                                   .kind = CLI_NUMBER,
                                   .metavar = "T",
                                   .common = 1,
                                   .offset = SIM(stop_time),
                                   .help = "simulation stop time"},
                                  {.name = "start-time",
                                   .kind = CLI_NUMBER,
                                   .metavar = "T",
                                   .common = 1,
                                   .offset = SIM(start_time),
                                   .help = "simulation start time"},
                                  {.name = "output-step",
                                   .kind = CLI_NUMBER,
                                   .metavar = "H",
                                   .common = 1,
                                   .offset = SIM(output_step),
                                   .help = "spacing of the output rows"},
                                  {0}};

const cli_opt cli_opts_set[] = {{.name = "set",
                                 .kind = CLI_LIST,
                                 .metavar = "NAME=EXPR",
                                 .common = 1,
                                 .offset = offsetof(cli_common, edits),
                                 .help = "override a top-level parameter; repeatable"},
                                {0}};

const cli_opt cli_opts_log[] = {{.name = "log",
                                 .kind = CLI_LIST,
                                 .metavar = "SIGNAL[=NAME]",
                                 .common = 1,
                                 .offset = offsetof(cli_common, edits),
                                 .help = "log a signal (block.port or block path); repeatable"},
                                {0}};

const cli_opt cli_opts_plugin[] = {
    {.name = "plugin",
     .kind = CLI_LIST,
     .metavar = "PATH.so",
     .common = 1,
     .offset = offsetof(cli_common, plugins),
     .help = "load a block plugin; repeatable (a diagram's <use library>\n"
             "is looked up on LIMBER_PLUGIN_PATH)"},
    /* The same list as --plugin: cli_context_with tells them apart by the option's name. */
    {.name = "allow-path",
     .kind = CLI_LIST,
     .metavar = "DIR",
     .common = 1,
     .offset = offsetof(cli_common, plugins),
     .help = "let the diagram's src= files come from DIR too (by default only\n"
             "from the diagram's own folder tree); repeatable"},
    {0}};

const cli_opt cli_opts_quiet[] = {
    {.name = "quiet",
     .letter = 'q',
     .kind = CLI_FLAG,
     .common = 1,
     .offset = offsetof(cli_common, quiet),
     .help = "no progress line on standard error (there is none when it\nis not a terminal)"},
    {0}};

/* The linearizer's numerical options, for every command that linearizes (lb_lin_options). */
const cli_opt cli_opts_lin[] = {{.name = "rel-step",
                                 .kind = CLI_NUMBER,
                                 .metavar = "R",
                                 .common = 1,
                                 .offset = offsetof(cli_common, rel_step),
                                 .help = "central-difference step relative to max(|v|, 1) (1e-5)"},
                                {.name = "pade-order",
                                 .kind = CLI_WHOLE,
                                 .metavar = "N",
                                 .common = 1,
                                 .offset = offsetof(cli_common, pade_order),
                                 .min = 1,
                                 .max = 10,
                                 .help = "order of the delays' Pade approximants (2)"},
                                {0}};

#undef SIM

/* ---- lists ----------------------------------------------------------------------------------- */

void cli_list_free(cli_list *l)
{
    free(l->val);
    free(l->opt);
    l->val = l->opt = NULL;
    l->n = 0;
}

static int list_add(cli_list *l, const char *opt, const char *val)
{
    const char **v = realloc(l->val, (size_t)(l->n + 1) * sizeof *v);
    const char **o;
    if (!v) {
        return -1;
    }
    l->val = v;
    o = realloc(l->opt, (size_t)(l->n + 1) * sizeof *o);
    if (!o) {
        return -1;
    }
    l->opt = o;
    l->val[l->n] = val;
    l->opt[l->n] = opt;
    l->n++;
    return 0;
}

void cli_common_init(cli_common *c)
{
    memset(c, 0, sizeof *c);
    lb_sim_options_init(&c->sim);
    c->sim.origin = "the command line";
    c->rel_step = NAN;
}

void cli_common_free(cli_common *c)
{
    cli_list_free(&c->edits);
    cli_list_free(&c->plugins);
    cli_list_free(&c->args);
}

/* ---- tables ---------------------------------------------------------------------------------- */

static int flatten(const cli_opt *t, const cli_opt **out, int max, int n)
{
    for (; t->kind != CLI_END; t++) {
        if (t->kind == CLI_INCLUDE) {
            n = flatten(t->include, out, max, n);
        } else {
            if (n < max) {
                out[n] = t;
            }
            n++;
        }
    }
    return n;
}

int cli_opts_flatten(const cli_opt *table, const cli_opt **out, int max)
{
    return table ? flatten(table, out, max, 0) : 0;
}

const char *cli_opt_metavar(const cli_opt *o, char *buf, size_t size)
{
    size_t len = 0;
    if (o->kind == CLI_FLAG) {
        return NULL;
    }
    if (o->metavar || o->kind != CLI_ENUM) {
        return o->metavar ? o->metavar : "VALUE";
    }
    buf[0] = 0;
    for (int i = 0; o->choices[i]; i++) {
        int w = snprintf(buf + len, size - len, "%s%s", i ? "|" : "", o->choices[i]);
        if (w < 0 || (size_t)w >= size - len) {
            break;
        }
        len += (size_t)w;
    }
    return buf;
}

/* ---- suggestions ----------------------------------------------------------------------------- */

/* Edit distance of two short strings, a swap of neighbours counting as one edit (optimal string
 * alignment: "rnu" is one edit from "run"). Longer strings count as far apart. */
static int distance(const char *a, const char *b)
{
    int d[64][64], la = (int)strlen(a), lb = (int)strlen(b);
    if (la >= 63 || lb >= 63) {
        return 1000;
    }
    for (int i = 0; i <= la; i++) {
        d[i][0] = i;
    }
    for (int j = 0; j <= lb; j++) {
        d[0][j] = j;
    }
    for (int i = 1; i <= la; i++) {
        for (int j = 1; j <= lb; j++) {
            int best = d[i - 1][j - 1] + (a[i - 1] != b[j - 1]);
            best = d[i - 1][j] + 1 < best ? d[i - 1][j] + 1 : best;
            best = d[i][j - 1] + 1 < best ? d[i][j - 1] + 1 : best;
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
                d[i - 2][j - 2] + 1 < best) {
                best = d[i - 2][j - 2] + 1;
            }
            d[i][j] = best;
        }
    }
    return d[la][lb];
}

const char *cli_suggest(const char *word, const char *const *names, int n)
{
    const char *best = NULL;
    int best_d = 1000, limit = (int)strlen(word) / 3;
    limit = limit < 1 ? 1 : limit;
    for (int i = 0; i < n; i++) {
        int d = distance(word, names[i]);
        if (d < best_d) {
            best_d = d;
            best = names[i];
        }
    }
    return best_d <= limit ? best : NULL;
}

/* ---- values ---------------------------------------------------------------------------------- */

static int parse_whole(const char *cmd, const char *opt, const char *val, const cli_opt *o,
                       long *out)
{
    char *end = NULL;
    long v;
    errno = 0;
    v = strtol(val, &end, 10);
    if (end == val || *end != 0 || errno != 0 || v < o->min || v > o->max) {
        fprintf(stderr, "limber %s: %s needs a whole number from %ld to %ld, got '%s'\n", cmd, opt,
                o->min, o->max, val);
        return CLI_BAD_INPUT;
    }
    *out = v;
    return CLI_OK;
}

static int parse_enum(const char *cmd, const char *opt, const char *val, const cli_opt *o, int *out)
{
    int n = 0;
    for (; o->choices[n]; n++) {
        if (strcmp(val, o->choices[n]) == 0) {
            *out = o->values ? o->values[n] : n;
            return CLI_OK;
        }
    }
    fprintf(stderr, "limber %s: %s needs ", cmd, opt);
    for (int i = 0; i < n; i++) {
        fprintf(stderr, "%s'%s'", i == 0 ? "" : i + 1 == n ? " or " : ", ", o->choices[i]);
    }
    fprintf(stderr, ", got '%s'\n", val);
    return CLI_BAD_INPUT;
}

/* Store one option's value at its destination. */
static int store(const char *cmd, const cli_opt *o, const char *val, void *own, cli_common *c)
{
    char opt[80];
    void *dst = (char *)(o->common ? (void *)c : own) + o->offset;
    snprintf(opt, sizeof opt, "--%s", o->name);
    switch (o->kind) {
    case CLI_FLAG:
        *(int *)dst = 1;
        return CLI_OK;
    case CLI_NUMBER:
        return cli_number(cmd, opt, val, dst) ? CLI_OK : CLI_BAD_INPUT;
    case CLI_WHOLE:
        return parse_whole(cmd, opt, val, o, dst);
    case CLI_TIMES: {
        cli_times *t = dst;
        return cli_parse_times(cmd, opt, val, &t->v, &t->n);
    }
    case CLI_STRING:
        *(const char **)dst = val;
        return CLI_OK;
    case CLI_ENUM:
        return parse_enum(cmd, opt, val, o, dst);
    case CLI_LIST:
        if (list_add(dst, o->name, val) != 0) {
            fprintf(stderr, "limber %s: out of memory\n", cmd);
            return CLI_BAD_INPUT;
        }
        return CLI_OK;
    case CLI_CUSTOM:
        return o->parse(cmd, opt, val, dst);
    case CLI_END:
    case CLI_INCLUDE:
        break;
    }
    return CLI_BAD_INPUT;
}

/* ---- errors ---------------------------------------------------------------------------------- */

static void see_help(const cli_command *cmd)
{
    fprintf(stderr, "limber %s --help lists the options\n", cmd->name);
}

/* An argument getopt_long refused with optopt 0: an unknown or ambiguous long option. */
static void bad_long(const cli_command *cmd, const char *text, const cli_opt *const *flat, int n)
{
    const char *names[CLI_MAX_OPTS + 1], *hit[CLI_MAX_OPTS];
    char name[128];
    size_t len = strcspn(text + 2, "=");
    int n_hit = 0;
    snprintf(name, sizeof name, "%.*s", (int)len, text + 2);
    for (int i = 0; i < n; i++) {
        names[i] = flat[i]->name;
        if (strncmp(flat[i]->name, name, len) == 0) {
            hit[n_hit++] = flat[i]->name;
        }
    }
    names[n] = "help";
    if (n_hit > 1) {
        fprintf(stderr, "limber %s: option '--%s' is ambiguous: ", cmd->name, name);
        for (int i = 0; i < n_hit; i++) {
            fprintf(stderr, "%s--%s", i == 0 ? "" : i + 1 == n_hit ? " or " : ", ", hit[i]);
        }
        fprintf(stderr, "?\n");
        return;
    }
    {
        const char *s = cli_suggest(name, names, n + 1);
        if (s) {
            fprintf(stderr, "limber %s: unknown option '--%s'; did you mean '--%s'?\n", cmd->name,
                    name, s);
        } else {
            fprintf(stderr, "limber %s: unknown option '--%s'\n", cmd->name, name);
        }
    }
    see_help(cmd);
}

/* The entry getopt_long's return value (or optopt) r stands for, or -1. */
static int entry_of(int r, const cli_opt *const *flat, int n)
{
    if (r >= CLI_LONG_BASE && r < CLI_LONG_BASE + n) {
        return r - CLI_LONG_BASE;
    }
    for (int i = 0; r > 0 && i < n; i++) {
        if (flat[i]->letter == r) {
            return i;
        }
    }
    return -1;
}

/* The refusal getopt_long reported as '?' or ':'. */
static void refused(const cli_command *cmd, int r, char **argv, const cli_opt *const *flat, int n)
{
    int e = entry_of(optopt, flat, n);
    const char *text = optind > 0 ? argv[optind - 1] : "";
    if (r == ':' && e >= 0) {
        fprintf(stderr, "limber %s: --%s needs a value\n", cmd->name, flat[e]->name);
    } else if (e >= 0) {
        fprintf(stderr, "limber %s: --%s takes no value\n", cmd->name, flat[e]->name);
    } else if (optopt != 0) {
        fprintf(stderr, "limber %s: unknown option '-%c'\n", cmd->name, optopt);
        see_help(cmd);
    } else {
        bad_long(cmd, strncmp(text, "--", 2) == 0 ? text : "--?", flat, n);
    }
}

static int count_positionals(const cli_command *cmd, const cli_common *c)
{
    const char *what = cmd->pos_name ? cmd->pos_name : "argument";
    if (c->args.n < cmd->min_pos) {
        fprintf(stderr, "limber %s: no %s given\n", cmd->name, what);
        fprintf(stderr, "usage: limber %s %s\n", cmd->name, cmd->synopsis);
        return CLI_BAD_INPUT;
    }
    if (cmd->max_pos >= 0 && c->args.n > cmd->max_pos) {
        if (cmd->max_pos == 1) {
            fprintf(stderr, "limber %s: more than one %s ('%s' and '%s')\n", cmd->name, what,
                    c->args.val[0], c->args.val[1]);
        } else {
            fprintf(stderr, "limber %s: unexpected argument '%s'\n", cmd->name,
                    c->args.val[cmd->max_pos]);
        }
        fprintf(stderr, "usage: limber %s %s\n", cmd->name, cmd->synopsis);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

/* ---- parsing --------------------------------------------------------------------------------- */

/* getopt_long's tables for the flattened entries: -h and --help added. */
static void build(const cli_opt *const *flat, int n, struct option *lo, char *shorts)
{
    size_t k = 0;
    /* '-': positional arguments come back in order (as 1), whatever POSIXLY_CORRECT says;
     * ':': a missing value is reported as ':' and we print the message. */
    shorts[k++] = '-';
    shorts[k++] = ':';
    shorts[k++] = 'h';
    for (int i = 0; i < n; i++) {
        lo[i].name = flat[i]->name;
        lo[i].has_arg = flat[i]->kind == CLI_FLAG ? no_argument : required_argument;
        lo[i].flag = NULL;
        lo[i].val = CLI_LONG_BASE + i;
        if (flat[i]->letter) {
            shorts[k++] = (char)flat[i]->letter;
            if (flat[i]->kind != CLI_FLAG) {
                shorts[k++] = ':';
            }
        }
    }
    shorts[k] = 0;
    lo[n].name = "help";
    lo[n].has_arg = no_argument;
    lo[n].flag = NULL;
    lo[n].val = 'h';
    memset(&lo[n + 1], 0, sizeof lo[n + 1]);
}

int cli_opts_parse(const cli_command *cmd, int argc, char **argv, void *own, cli_common *common)
{
    const cli_opt *flat[CLI_MAX_OPTS];
    struct option lo[CLI_MAX_OPTS + 2];
    char shorts[4 + 2 * CLI_MAX_OPTS];
    int n = cli_opts_flatten(cmd->opts, flat, CLI_MAX_OPTS), r;
    if (n > CLI_MAX_OPTS) {
        fprintf(stderr, "limber %s: more than %d options in its table\n", cmd->name, CLI_MAX_OPTS);
        return CLI_BAD_INPUT;
    }
    build(flat, n, lo, shorts);
    optind = 0; /* glibc: start over (each command parses once, lti's subcommands again) */
    opterr = 0;
    while ((r = getopt_long(argc, argv, shorts, lo, NULL)) != -1) {
        int e = entry_of(r, flat, n);
        if (r == 1) {
            if (list_add(&common->args, NULL, optarg) != 0) {
                fprintf(stderr, "limber %s: out of memory\n", cmd->name);
                return CLI_BAD_INPUT;
            }
        } else if (r == 'h') {
            cli_opts_help(cmd, stdout);
            return CLI_HELP_SHOWN;
        } else if (r == '?' || r == ':' || e < 0) {
            refused(cmd, r, argv, flat, n);
            return CLI_BAD_INPUT;
        } else if (store(cmd->name, flat[e], optarg, own, common) != CLI_OK) {
            return CLI_BAD_INPUT;
        }
    }
    for (; optind < argc; optind++) { /* after "--" */
        if (list_add(&common->args, NULL, argv[optind]) != 0) {
            fprintf(stderr, "limber %s: out of memory\n", cmd->name);
            return CLI_BAD_INPUT;
        }
    }
    return count_positionals(cmd, common);
}

/* ---- help ------------------------------------------------------------------------------------ */

/* The column the help texts start in, as the hand-written usages had it. */
#define HELP_COLUMN 24

static void print_entry(const cli_opt *o, FILE *f)
{
    char left[160], mv[160];
    const char *m = cli_opt_metavar(o, mv, sizeof mv), *h = o->help ? o->help : "";
    int w;
    if (o->letter) {
        w = snprintf(left, sizeof left, "  -%c, --%s%s%s", o->letter, o->name, m ? " " : "",
                     m ? m : "");
    } else {
        w = snprintf(left, sizeof left, "  --%s%s%s", o->name, m ? " " : "", m ? m : "");
    }
    fputs(left, f);
    fprintf(f, "%*s", w < HELP_COLUMN - 1 ? HELP_COLUMN - w : 2, "");
    for (;;) {
        size_t len = strcspn(h, "\n");
        fprintf(f, "%.*s\n", (int)len, h);
        if (h[len] == 0) {
            break;
        }
        h += len + 1;
        fprintf(f, "%*s", HELP_COLUMN, "");
    }
}

void cli_opts_help(const cli_command *cmd, FILE *f)
{
    const cli_opt *flat[CLI_MAX_OPTS];
    int n = cli_opts_flatten(cmd->opts, flat, CLI_MAX_OPTS);
    fprintf(f, "usage: limber %s %s\n", cmd->name, cmd->synopsis);
    for (int i = 0; i < n && i < CLI_MAX_OPTS; i++) {
        print_entry(flat[i], f);
    }
    if (cmd->epilog) {
        fputs(cmd->epilog, f);
    }
}

int cli_parse_count(const char *cmd, const char *opt, const char *val, void *dst)
{
    double v;
    if (!cli_number(cmd, opt, val, &v)) {
        return CLI_BAD_INPUT;
    }
    if (v != floor(v) || v < 1 || v > 1e9) {
        fprintf(stderr, "limber %s: %s needs a whole number of at least 1, got '%s'\n", cmd, opt,
                val);
        return CLI_BAD_INPUT;
    }
    *(int *)dst = (int)v;
    return CLI_OK;
}

int cli_parse_span(const char *cmd, const char *opt, const char *val, void *dst)
{
    cli_span *r = dst;
    const char *colon = strchr(val, ':');
    char buf[64];
    if (colon && (size_t)(colon - val) < sizeof buf) {
        snprintf(buf, sizeof buf, "%.*s", (int)(colon - val), val);
        if (cli_number(cmd, opt, buf, &r->lo) && cli_number(cmd, opt, colon + 1, &r->hi) &&
            isfinite(r->lo) && isfinite(r->hi) && r->lo < r->hi) {
            return CLI_OK;
        }
    }
    r->lo = r->hi = 0;
    fprintf(stderr, "limber %s: %s needs LO:HI with LO < HI, got '%s'\n", cmd, opt, val);
    return CLI_BAD_INPUT;
}
