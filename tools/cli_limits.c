/*
 * The options every command that compiles or runs a diagram shares for its budgets:
 * --limit NAME=VALUE (repeatable; lb_limits_parse says what NAME may be) and, for the commands
 * that simulate, --max-abs X (the growth watchdog of lb_sim_options). Each command puts a
 * cli_limits in its argument struct and CLI_LIMIT_OPTS / CLI_MAX_ABS_OPT entries in its option
 * table (tools/opts.h). See docs/limits.md.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tools/cli.h"

void cli_limits_init(cli_limits *l)
{
    lb_limits_init(&l->lim);
    l->max_abs = NAN;
}

int cli_limit_parse(const char *cmd, const char *opt, const char *val, void *dst)
{
    lb_diag d;
    (void)opt;
    lb_diag_clear(&d);
    if (lb_limits_parse(dst, val, &d) != LB_OK) {
        fprintf(stderr, "limber %s: %s\n", cmd, d.message);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

int cli_max_abs_parse(const char *cmd, const char *opt, const char *val, void *dst)
{
    double *x = dst;
    if (!cli_number(cmd, opt, val, x)) {
        return CLI_BAD_INPUT;
    }
    if (!(*x > 0)) {
        fprintf(stderr, "limber %s: %s needs a positive bound, got '%s'\n", cmd, opt, val);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

void cli_limits_apply(lb_context *ctx, const cli_limits *l)
{
    if (ctx) {
        lb_context_set_limits(ctx, &l->lim);
    }
}
