/*
 * limber: the headless command-line tool. Dispatches to one command per file; the registry of
 * commands (cli_commands) also drives the command list, the completion and the man pages.
 */
#include <stdio.h>
#include <string.h>

#include "tools/cli.h"

const cli_entry cli_commands[] = {
    {"run", cmd_run, &cli_cmd_run, NULL, "run FILE [options]", NULL},
    {"check", cmd_check, &cli_cmd_check, NULL, "check FILE", NULL},
    {"blocks", cmd_blocks, &cli_cmd_blocks, NULL, "blocks [TYPE]", NULL},
    {"convert", cmd_convert, &cli_cmd_convert, NULL, "convert IN OUT", NULL},
    {"linearize", cmd_linearize, &cli_cmd_linearize, NULL, "linearize FILE ...", NULL},
    {"lti", cmd_lti, &cli_cmd_lti, cli_cmd_lti_all, "lti COMMAND LIN.json", NULL},
    {"tune", cmd_tune, &cli_cmd_tune, NULL, "tune FILE --param ...", NULL},
    {"new-block", cmd_new_block, &cli_cmd_new_block, NULL, "new-block NAME", NULL},
    {"test-block", cmd_test_block, &cli_cmd_test_block, NULL, "test-block --plugin P", NULL},
    {"mc", cmd_mc, &cli_cmd_mc, NULL, "mc FILE --runs N ...", NULL},
    {"mc-merge", cmd_mc_merge, &cli_cmd_mc_merge, NULL, "mc-merge DIR", NULL},
    {"plot", cmd_plot, &cli_cmd_plot, NULL, "plot CSV [-o OUT.png]", NULL},
    {"draw", cmd_draw, &cli_cmd_draw, NULL, "draw FILE [-o OUT.svg]", NULL},
    {"vehicle", cmd_vehicle, &cli_cmd_vehicle, cli_cmd_vehicle_all, "vehicle assemble FILE", NULL},
    {"animate", cmd_animate, &cli_cmd_animate, NULL, "animate CSV -o P.html", NULL},
    {"schema", cmd_schema, &cli_cmd_schema, NULL, "schema --xsd|--json", NULL},
    {"completion", cmd_completion, &cli_cmd_completion, NULL, "completion bash", NULL},
    {"man", cmd_man, &cli_cmd_man, NULL, "man --dir DIR", NULL},
    {NULL, NULL, NULL, NULL, NULL, NULL}};

static void usage(FILE *f)
{
    fprintf(f, "usage: limber COMMAND [ARGS]\n\ncommands:\n");
    for (const cli_entry *e = cli_commands; e->name; e++) {
        fprintf(f, "  %-22s %s\n", e->brief, e->spec ? e->spec->summary : e->summary);
    }
    fprintf(f, "\nlimber COMMAND --help shows the options of a command. Version " LB_VERSION_STRING
               ".\n");
}

int main(int argc, char **argv)
{
    const char *names[32];
    const char *s;
    int n = 0;
    if (argc < 2) {
        usage(stderr);
        return CLI_BAD_INPUT;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
        strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return CLI_OK;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("limber %s\n", LB_VERSION_STRING);
        return CLI_OK;
    }
    for (const cli_entry *e = cli_commands; e->name; e++) {
        if (strcmp(argv[1], e->name) == 0) {
            return e->fn(argc - 1, argv + 1);
        }
        if (n < 32) {
            names[n++] = e->name;
        }
    }
    s = cli_suggest(argv[1], names, n);
    fprintf(stderr, "limber: unknown command '%s'", argv[1]);
    fprintf(stderr, s ? "; did you mean '%s'?\n" : "\n", s);
    fprintf(stderr, "limber --help lists the commands\n");
    return CLI_BAD_INPUT;
}
