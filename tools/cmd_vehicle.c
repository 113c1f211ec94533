/*
 * limber vehicle assemble VEHICLE.json [-o OUT.xml|OUT.json]: a diagram from a vehicle data file
 * (docs/vehicle-file.md). The file is read and checked (tools/vehicle_read.c), the diagram is
 * built from library blocks (tools/vehicle_build.c), loaded by the ordinary JSON reader,
 * compiled once as a check, and written by the ordinary writers (the format from the name).
 */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/cli.h"
#include "tools/vehicle.h"

typedef struct vehicle_args {
    const char *out;
    int rigid;
} vehicle_args;

#define VA(f) offsetof(vehicle_args, f)

static const cli_opt assemble_opts[] = {
    {.name = "output",
     .letter = 'o',
     .kind = CLI_STRING,
     .metavar = "FILE",
     .offset = VA(out),
     .help = "write the diagram to FILE (.xml or .json); default:\nXML on standard output"},
    {.name = "rigid",
     .kind = CLI_FLAG,
     .offset = VA(rigid),
     .help = "the rigid vehicle (the first design stage): no bending,\nno slosh, the liquid "
             "carried rigidly (spatial model)"},
    {0}};

const cli_command cli_cmd_vehicle_sub[] = {
    {.name = "vehicle assemble",
     .synopsis = "VEHICLE.json [-o OUT.xml] [--rigid]",
     .summary = "assemble a diagram of library blocks from a vehicle data file",
     .opts = assemble_opts,
     .epilog = "The vehicle file is described in docs/vehicle-file.md (schema:\n"
               "schemas/vehicle.schema.json). Exit codes: 0 success, 2 bad input or usage.\n",
     .pos_name = "vehicle file",
     .min_pos = 1,
     .max_pos = 1},
    {0}};

const cli_command *const cli_cmd_vehicle_all[] = {&cli_cmd_vehicle_sub[0], NULL};

static const cli_opt vehicle_opts_none[] = {{0}};

const cli_command cli_cmd_vehicle = {.name = "vehicle",
                                     .synopsis = "COMMAND VEHICLE.json [options]",
                                     .summary = "vehicle data files: assemble a diagram",
                                     .opts = vehicle_opts_none};

static void overview(FILE *f)
{
    fprintf(f, "usage: limber vehicle COMMAND VEHICLE.json [options]\ncommands:\n");
    for (int i = 0; cli_cmd_vehicle_all[i]; i++) {
        fprintf(f, "  %-10s%s\n", cli_cmd_vehicle_all[i]->name + 8,
                cli_cmd_vehicle_all[i]->summary);
    }
    fprintf(f, "limber vehicle COMMAND --help shows the options of a command.\n");
}

/* The assembled diagram, loaded and compiled: a failure here is the assembler's fault or a
 * number a block refuses, reported against the generated text with the hint to run check. */
static int assemble(const char *file, const char *out, int rigid)
{
    vehicle v;
    lb_diag d;
    cJSON *doc;
    char *text = NULL;
    lb_context *ctx = NULL;
    lb_model *m = NULL;
    lb_system *sys = NULL;
    int rc = CLI_BAD_INPUT;

    lb_diag_clear(&d);
    if (vehicle_read(file, &v, &d) != LB_OK) {
        cli_print_diag(&d);
        return CLI_BAD_INPUT;
    }
    if (rigid && !v.spatial) {
        fprintf(stderr,
                "limber vehicle: --rigid is for the spatial model (\"model\": \"spatial\" in "
                "'%s')\n",
                file);
        vehicle_free(&v);
        return CLI_BAD_INPUT;
    }
    v.rigid = rigid;
    doc = vehicle_diagram(&v);
    text = doc != NULL ? cJSON_Print(doc) : NULL;
    cJSON_Delete(doc);
    vehicle_free(&v);
    if (text == NULL) {
        fprintf(stderr, "limber vehicle: out of memory\n");
        return CLI_BAD_INPUT;
    }
    ctx = cli_context();
    if (ctx != NULL &&
        lb_model_load_string(ctx, text, strlen(text), LB_FORMAT_JSON,
                             out != NULL ? out : "assembled.json", &m, &d) == LB_OK &&
        lb_system_compile(ctx, m, &sys, &d) == LB_OK) {
        rc = CLI_OK;
    } else if (ctx != NULL) {
        fprintf(stderr, "limber vehicle: the diagram assembled from '%s' is refused:\n", file);
        cli_print_diag(&d);
    }
    lb_system_destroy(sys);
    if (rc == CLI_OK && out != NULL && lb_model_save(m, out, LB_FORMAT_AUTO, &d) != LB_OK) {
        cli_print_diag(&d);
        rc = CLI_BAD_INPUT;
    } else if (rc == CLI_OK && out == NULL) {
        char *s = NULL;
        if (lb_model_write_string(m, LB_FORMAT_XML, &s, &d) != LB_OK) {
            cli_print_diag(&d);
            rc = CLI_BAD_INPUT;
        } else {
            fputs(s, stdout);
            lb_free(ctx, s);
        }
    }
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    cJSON_free(text);
    return rc;
}

int cmd_vehicle(int argc, char **argv)
{
    vehicle_args a;
    cli_common c;
    int rc;
    if (argc > 1 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
        overview(stdout);
        return CLI_OK;
    }
    if (argc < 2 || strcmp(argv[1], "assemble") != 0) {
        if (argc >= 2 && argv[1][0] != '-') {
            const char *names[] = {"assemble"};
            const char *s = cli_suggest(argv[1], names, 1);
            fprintf(stderr, "limber vehicle: unknown command '%s'", argv[1]);
            fprintf(stderr, s ? "; did you mean '%s'?\n" : "\n", s);
        } else {
            fprintf(stderr, "limber vehicle: the command comes first: limber vehicle COMMAND "
                            "VEHICLE.json [options]\n");
        }
        overview(stderr);
        return CLI_BAD_INPUT;
    }
    memset(&a, 0, sizeof a);
    cli_common_init(&c);
    rc = cli_opts_parse(&cli_cmd_vehicle_sub[0], argc - 1, argv + 1, &a, &c);
    if (rc == CLI_OK) {
        rc = assemble(c.args.val[0], a.out, a.rigid);
    }
    cli_common_free(&c);
    return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
}
