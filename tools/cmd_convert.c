/*
 * limber convert IN OUT: convert a diagram between XML and JSON (by the files' extensions).
 */
#include "tools/cli.h"

static const cli_opt convert_opts[] = {{.kind = CLI_INCLUDE, .include = cli_opts_plugin}, {0}};

const cli_command cli_cmd_convert = {.name = "convert",
                                     .synopsis = "IN OUT",
                                     .summary = "convert between XML and JSON diagrams",
                                     .opts = convert_opts,
                                     .epilog =
                                         "The formats come from the extensions (.xml, .json).\n",
                                     .pos_name = "file",
                                     .min_pos = 2,
                                     .max_pos = 2};

int cmd_convert(int argc, char **argv)
{
    lb_context *ctx = NULL;
    lb_model *m = NULL;
    lb_diag d;
    cli_common c;
    int rc;
    cli_common_init(&c);
    rc = cli_opts_parse(&cli_cmd_convert, argc, argv, NULL, &c);
    if (rc == CLI_OK) {
        ctx = cli_context_with(&c.plugins);
        rc = ctx ? CLI_OK : CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        m = cli_load(ctx, c.args.val[0]);
        rc = m ? CLI_OK : CLI_BAD_INPUT;
    }
    lb_diag_clear(&d);
    if (rc == CLI_OK && lb_model_save(m, c.args.val[1], LB_FORMAT_AUTO, &d) != LB_OK) {
        cli_print_diag(&d);
        rc = CLI_BAD_INPUT;
    }
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    cli_common_free(&c);
    return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
}
