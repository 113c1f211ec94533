/*
 * limber test-block --plugin PATH.so [TYPE] [--param NAME=VALUE ...] [--verbose]: run the block
 * conformance suite (limber/conformance.h) over every type of the plugins, or over one type
 * (a built-in one too). The suite counts the allocations a block makes through its host.
 *
 * Exit codes: 0 every check passed, 1 a check failed or could not be made, 2 bad usage or a
 * plugin was refused.
 */
#include <stdlib.h>
#include <string.h>

#include "limber/conformance.h"
#include "limber/plugin.h"
#include "tools/cli.h"

#define MAX_PARAMS 64

static void usage(FILE *f)
{
    fprintf(f, "usage: limber test-block [--plugin PATH.so ...] [TYPE] [options]\n"
               "  --plugin PATH.so     load a plugin; without TYPE all its types are tested\n"
               "  --param NAME=VALUE   a parameter value instead of the default; repeatable\n"
               "  --verbose            also print how many checks of each kind passed\n"
               "TYPE may be a built-in type. Exit 0 when every check passes, 1 when one fails or\n"
               "could not be made (a required parameter without a value: give --param).\n");
}

typedef struct tb_args {
    cli_plugins plugins;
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

static int parse(int argc, char **argv, tb_args *a)
{
    for (int i = 1; i < argc; i++) {
        int plugin = cli_plugin_option("test-block", argc, argv, &i, &a->plugins);
        if (plugin < 0) {
            return CLI_BAD_INPUT;
        }
        if (plugin > 0) {
            continue;
        }
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            return -1;
        }
        if (strcmp(argv[i], "--verbose") == 0) {
            a->verbose = 1;
        } else if (strcmp(argv[i], "--param") == 0) {
            if (i + 1 >= argc || !add_param(a, argv[++i])) {
                return CLI_BAD_INPUT;
            }
        } else if (argv[i][0] == '-' || a->type) {
            usage(stderr);
            return CLI_BAD_INPUT;
        } else {
            a->type = argv[i];
        }
    }
    if (a->plugins.n == 0 && !a->type) {
        usage(stderr);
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
        for (int k = 0; k < a->plugins.n; k++) {
            for (int i = 0; i < libs[k]->n_types; i++) {
                plugin |= libs[k]->types[i] == t;
            }
        }
        return test_one(t, a, plugin) ? CLI_OK : CLI_SIM_FAILED;
    }
    for (int k = 0; k < a->plugins.n; k++) {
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
    const lb_library *libs[CLI_MAX_PLUGINS];
    lb_context *ctx;
    tb_args a;
    int rc;
    memset(&a, 0, sizeof a);
    rc = parse(argc, argv, &a);
    if (rc != CLI_OK) {
        args_free(&a);
        return rc < 0 ? CLI_OK : rc;
    }
    ctx = cli_context();
    for (int k = 0; ctx && k < a.plugins.n; k++) {
        lb_diag d;
        lb_diag_clear(&d);
        if (lb_context_load_plugin(ctx, a.plugins.path[k], &libs[k], &d) != LB_OK) {
            cli_print_diag(&d);
            lb_context_destroy(ctx);
            args_free(&a);
            return CLI_BAD_INPUT;
        }
    }
    rc = ctx ? run_tests(ctx, libs, &a) : CLI_BAD_INPUT;
    lb_context_destroy(ctx);
    args_free(&a);
    return rc;
}
