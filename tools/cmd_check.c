/*
 * limber check FILE: validate a diagram and print its blocks, states, sample times and the
 * sorted evaluation order. Exit 0 when it would run.
 */
#include <string.h>

#include "tools/cli.h"

static void sample_text(const lb_sample_time *st, char *buf, size_t size)
{
    switch (st->kind) {
    case LB_SAMPLE_CONTINUOUS:
        snprintf(buf, size, "continuous");
        break;
    case LB_SAMPLE_CONSTANT:
        snprintf(buf, size, "constant");
        break;
    case LB_SAMPLE_DISCRETE:
        if (st->offset != 0) {
            snprintf(buf, size, "discrete %g (offset %g)", st->period, st->offset);
        } else {
            snprintf(buf, size, "discrete %g", st->period);
        }
        break;
    default:
        snprintf(buf, size, "inherited");
        break;
    }
}

/* Each algebraic loop with its blocks and tear signals (solved by Newton at run time). */
static void print_loops(const lb_system *sys)
{
    int n = lb_system_loop_count(sys);
    if (n == 0) {
        printf("\nalgebraic loops: none\n");
        return;
    }
    printf("\nalgebraic loops: %d (solved by Newton on the tear signals at every evaluation)\n", n);
    for (int k = 0; k < n; k++) {
        lb_loop_info info;
        char name[256];
        lb_system_loop_info(sys, k, &info);
        printf("  loop %d: %d blocks, %d unknowns\n    blocks:", k + 1, info.n_blocks,
               info.n_unknowns);
        for (int i = 0; i < info.n_blocks; i++) {
            printf(" %s", lb_system_loop_block(sys, k, i));
        }
        printf("\n    tear signals:");
        for (int i = 0; i < info.n_tears; i++) {
            int w = lb_system_loop_tear(sys, k, i, name, sizeof name);
            printf(w > 1 ? " %s[%d]" : " %s", name, w);
        }
        printf("\n    edges: %s\n", info.description);
    }
}

static void print_system(const char *file, const lb_system *sys)
{
    int n = lb_system_block_count(sys);
    printf("%s: %d blocks, %d continuous states\n", file, n, lb_system_state_count(sys));
    printf("\nblocks:\n");
    printf("  %-32s %-25s %4s %4s %6s %6s %4s  %s\n", "path", "type", "in", "out", "cstate",
           "dstate", "zc", "sample time");
    for (int i = 0; i < n; i++) {
        lb_block_info b;
        char st[64];
        lb_system_block_info(sys, i, &b);
        sample_text(&b.sample_time, st, sizeof st);
        printf("  %-32s %-25s %4d %4d %6d %6d %4d  %s\n", b.path, b.type, b.n_in, b.n_out,
               b.n_cstates, b.n_dstates, b.n_zc, st);
    }
    printf("\nsorted order (outputs):\n");
    for (int k = 0; lb_system_sorted_at(sys, k) >= 0; k++) {
        lb_block_info b;
        lb_system_block_info(sys, lb_system_sorted_at(sys, k), &b);
        printf("  %3d  %s\n", k + 1, b.path);
    }
    print_loops(sys);
}

/* check's own options: the budgets. */
typedef struct cli_limits_holder {
    cli_limits limits;
} cli_limits_holder;

static const cli_opt check_opts[] = {{.kind = CLI_INCLUDE, .include = cli_opts_plugin},
                                     CLI_LIMIT_OPT(cli_limits_holder, limits),
                                     {0}};

const cli_command cli_cmd_check = {.name = "check",
                                   .synopsis =
                                       "FILE [--plugin PATH.so ...] [--limit NAME=VALUE ...]",
                                   .summary = "validate a diagram and show blocks, states, order",
                                   .opts = check_opts,
                                   .pos_name = "diagram file",
                                   .min_pos = 1,
                                   .max_pos = 1};

int cmd_check(int argc, char **argv)
{
    lb_context *ctx = NULL;
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_diag d;
    cli_common c;
    cli_limits_holder own;
    int rc;
    cli_common_init(&c);
    cli_limits_init(&own.limits);
    rc = cli_opts_parse(&cli_cmd_check, argc, argv, &own, &c);
    if (rc == CLI_OK) {
        ctx = cli_context_with(&c.plugins);
        cli_limits_apply(ctx, &own.limits);
        rc = ctx ? CLI_OK : CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        m = cli_load(ctx, c.args.val[0]);
        rc = m ? CLI_OK : CLI_BAD_INPUT;
    }
    lb_diag_clear(&d);
    if (rc == CLI_OK && (lb_system_compile(ctx, m, &sys, &d) != LB_OK ||
                         lb_system_check_output(sys, NULL, CLI_CSV_VALUE_BYTES, &d) != LB_OK)) {
        /* What run refuses before it starts, check refuses too: the output estimate of a run
         * with the diagram's settings is the one check can make. */
        cli_print_diag(&d);
        rc = CLI_BAD_INPUT;
    } else if (rc == CLI_OK) {
        print_system(c.args.val[0], sys);
    }
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    cli_common_free(&c);
    return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
}
