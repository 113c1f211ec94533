/*
 * limber test-block --plugin PATH.so [TYPE] [--param NAME=VALUE ...] [--verbose]: run the block
 * conformance suite (limber/conformance.h) over every type of the plugins, or over one type
 * (a built-in one too). The suite counts the allocations a block makes through its host.
 *
 * Exit codes: 0 every check passed, 1 a check failed or could not be made, 2 bad usage or a
 * plugin was refused.
 */
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "limber/conformance.h"
#include "limber/plugin.h"
#include "tools/cli.h"

#define MAX_PARAMS 64

typedef struct tb_args {
    cli_common c; /* c.plugins: --plugin; c.args: TYPE */
    const char *type;
    const char *pairs[2 * MAX_PARAMS];
    char *owned[MAX_PARAMS];
    int n_pairs;
    int verbose;
} tb_args;

static void args_free(tb_args *a)
{
    for (int k = 0; k < a->n_pairs; k++) {
        free(a->owned[k]);
    }
    cli_common_free(&a->c);
}

static int add_param(tb_args *a, const char *text)
{
    char *copy, *eq;
    if (a->n_pairs == MAX_PARAMS || !(copy = strdup(text))) {
        fprintf(stderr, "limber test-block: too many --param options\n");
        return 0;
    }
    eq = strchr(copy, '=');
    if (!eq || eq == copy) {
        fprintf(stderr, "limber test-block: --param needs NAME=VALUE, got '%s'\n", text);
        free(copy);
        return 0;
    }
    *eq = 0;
    a->owned[a->n_pairs] = copy;
    a->pairs[2 * a->n_pairs] = copy;
    a->pairs[2 * a->n_pairs + 1] = eq + 1;
    a->n_pairs++;
    return 1;
}

static int param_option(const char *cmd, const char *opt, const char *val, void *dst)
{
    (void)cmd;
    (void)opt;
    return add_param(dst, val) ? CLI_OK : CLI_BAD_INPUT;
}

static const cli_opt tb_opts[] = {{.name = "plugin",
                                   .kind = CLI_LIST,
                                   .metavar = "PATH.so",
                                   .common = 1,
                                   .offset = offsetof(cli_common, plugins),
                                   .help = "load a plugin; without TYPE all its types are tested"},
                                  {.name = "param",
                                   .kind = CLI_CUSTOM,
                                   .metavar = "NAME=VALUE",
                                   .offset = 0,
                                   .parse = param_option,
                                   .help = "a parameter value instead of the default; repeatable"},
                                  {.name = "verbose",
                                   .kind = CLI_FLAG,
                                   .offset = offsetof(tb_args, verbose),
                                   .help = "also print how many checks of each kind passed"},
                                  {0}};

const cli_command cli_cmd_test_block = {
    .name = "test-block",
    .synopsis = "[--plugin PATH.so ...] [TYPE] [options]",
    .summary = "run the block conformance suite on a plugin",
    .opts = tb_opts,
    .epilog = "TYPE may be a built-in type. Exit 0 when every check passes, 1 when one fails or\n"
              "could not be made (a required parameter without a value: give --param).\n",
    .pos_name = "block type",
    .min_pos = 0,
    .max_pos = 1};

static int parse(int argc, char **argv, tb_args *a)
{
    int rc = cli_opts_parse(&cli_cmd_test_block, argc, argv, a, &a->c);
    if (rc != CLI_OK) {
        return rc;
    }
    a->type = a->c.args.n ? a->c.args.val[0] : NULL;
    if (a->c.plugins.n == 0 && !a->type) {
        fprintf(stderr, "limber test-block: give --plugin PATH.so, a block TYPE or both\n");
        fprintf(stderr, "usage: limber test-block %s\n", cli_cmd_test_block.synopsis);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

static void print_line(void *user, const char *line)
{
    (void)user;
    printf("  %s\n", line);
}

static const char *verdict(lb_status st, const lb_conformance_result *r)
{
    if (st != LB_OK) {
        return "FAIL";
    }
    return r->skipped ? "INCOMPLETE" : "pass";
}

/* Run the suite on one type; returns 1 when it passed. */
static int test_one(const lb_block_type *t, const tb_args *a, int plugin)
{
    lb_conformance_options o;
    lb_conformance_result r;
    lb_status st;
    lb_conformance_options_init(&o);
    o.plugin = plugin;
    o.params = a->pairs;
    o.n_params = a->n_pairs;
    o.report = print_line;
    o.verbose = a->verbose;
    printf("%s\n", t->name);
    fflush(stdout);
    st = lb_conformance_run(t, &o, &r);
    /* A check that could not be made is not a pass: the author would never see it. */
    printf("  %s: %d checks, %d failed, %d skipped\n", verdict(st, &r), r.checks, r.failures,
           r.skipped);
    fflush(stdout);
    return st == LB_OK && r.skipped == 0;
}

static int run_tests(lb_context *ctx, const lb_library *const *libs, const tb_args *a)
{
    int failed = 0, tested = 0;
    if (a->type) {
        const lb_block_type *t = lb_context_find_type(ctx, a->type);
        int plugin = 0;
        if (!t) {
            fprintf(stderr, "limber test-block: unknown block type '%s'\n", a->type);
            return CLI_BAD_INPUT;
        }
        for (int k = 0; k < a->c.plugins.n; k++) {
            for (int i = 0; i < libs[k]->n_types; i++) {
                plugin |= libs[k]->types[i] == t;
            }
        }
        return test_one(t, a, plugin) ? CLI_OK : CLI_SIM_FAILED;
    }
    for (int k = 0; k < a->c.plugins.n; k++) {
        for (int i = 0; i < libs[k]->n_types; i++) {
            failed += !test_one(libs[k]->types[i], a, 1);
            tested++;
        }
    }
    printf("limber test-block: %d block types, %d failed\n", tested, failed);
    return failed ? CLI_SIM_FAILED : CLI_OK;
}

int cmd_test_block(int argc, char **argv)
{
    const lb_library **libs;
    lb_context *ctx;
    tb_args a;
    int rc;
    memset(&a, 0, sizeof a);
    cli_common_init(&a.c);
    rc = parse(argc, argv, &a);
    if (rc != CLI_OK) {
        args_free(&a);
        return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
    }
    libs = calloc((size_t)a.c.plugins.n + 1, sizeof *libs);
    ctx = libs ? cli_context() : NULL;
    for (int k = 0; ctx && k < a.c.plugins.n; k++) {
        lb_diag d;
        lb_diag_clear(&d);
        if (lb_context_load_plugin(ctx, a.c.plugins.val[k], &libs[k], &d) != LB_OK) {
            cli_print_diag(&d);
            lb_context_destroy(ctx);
            free(libs);
            args_free(&a);
            return CLI_BAD_INPUT;
        }
    }
    rc = ctx ? run_tests(ctx, libs, &a) : CLI_BAD_INPUT;
    lb_context_destroy(ctx);
    free(libs);
    args_free(&a);
    return rc;
}
