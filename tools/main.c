/*
 * limber: the headless command-line tool. Dispatches to one command per file.
 */
#include <stdio.h>
#include <string.h>

#include "tools/cli.h"

static void usage(FILE *f)
{
    fprintf(f, "usage: limber COMMAND [ARGS]\n"
               "\n"
               "commands:\n"
               "  run FILE [options]     simulate a diagram, write CSV\n"
               "  check FILE             validate a diagram and show blocks, states, order\n"
               "  blocks [TYPE]          list block types, or describe one\n"
               "  convert IN OUT         convert between XML and JSON diagrams\n"
               "  linearize FILE ...     linear models of a diagram at instants of a run\n"
               "  lti COMMAND LIN.json   linear analysis: tf, poles, zeros, bode, margins, ...\n"
               "  new-block NAME         create a block plugin project\n"
               "  test-block --plugin P  run the block conformance suite on a plugin\n"
               "  mc FILE --runs N ...   Monte Carlo runs, shardable across machines\n"
               "  mc-merge DIR           merge the shard summaries of an mc campaign\n"
               "  plot CSV [-o OUT.png]  draw the signals of a run's CSV (PNG, SVG, PDF)\n"
               "  draw FILE [-o OUT.svg] draw the block diagram (SVG, PNG, PDF)\n"
               "  schema --xsd|--json    the diagram format as an XML Schema or a JSON Schema\n"
               "\n"
               "limber COMMAND --help shows the options of a command. Version " LB_VERSION_STRING
               ".\n");
}

int main(int argc, char **argv)
{
    static const struct {
        const char *name;
        int (*fn)(int, char **);
    } cmds[] = {{"run", cmd_run},           {"check", cmd_check},
                {"blocks", cmd_blocks},     {"convert", cmd_convert},
                {"linearize", cmd_linearize}, {"lti", cmd_lti},
                {"new-block", cmd_new_block}, {"test-block", cmd_test_block},
                {"mc", cmd_mc},             {"mc-merge", cmd_mc_merge}, {"plot", cmd_plot},
                {"schema", cmd_schema}, {"draw", cmd_draw}};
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
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
        if (strcmp(argv[1], cmds[i].name) == 0) {
            return cmds[i].fn(argc - 1, argv + 1);
        }
    }
    fprintf(stderr, "limber: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return CLI_BAD_INPUT;
}
