/*
 * Shared pieces of the limber command-line tool. Every command is one file (cmd_<name>.c) with
 * one entry point; they use only the public API.
 *
 * Exit codes: 0 success, 1 the simulation failed, 2 bad input or usage.
 */
#ifndef LIMBER_TOOLS_CLI_H
#define LIMBER_TOOLS_CLI_H

#include <stdatomic.h>
#include <stdio.h>

#include "limber/limber.h"
#include "tools/opts.h"

enum { CLI_OK = 0, CLI_SIM_FAILED = 1, CLI_BAD_INPUT = 2 };

int cmd_run(int argc, char **argv);
int cmd_check(int argc, char **argv);
int cmd_blocks(int argc, char **argv);
int cmd_convert(int argc, char **argv);
int cmd_linearize(int argc, char **argv);
int cmd_lti(int argc, char **argv);
int cmd_lti_compare(int argc, char **argv);
int cmd_new_block(int argc, char **argv);
int cmd_test_block(int argc, char **argv);
int cmd_mc(int argc, char **argv); /* and cmd_mc_merge: both in cmd_mc.c */
int cmd_mc_merge(int argc, char **argv);
int cmd_plot(int argc, char **argv);
int cmd_schema(int argc, char **argv);
int cmd_draw(int argc, char **argv);
int cmd_tune(int argc, char **argv);
int cmd_vehicle(int argc, char **argv); /* tools/cmd_vehicle.c */
int cmd_animate(int argc, char **argv);
/* limber run --plot: draw csv into out (.png, .svg, .pdf) as limber plot does, with the units and
 * sample times of diagram. Returns CLI_OK or CLI_BAD_INPUT (message printed). */
int cli_plot_csv(const char *csv, const char *out, const char *diagram);
/* 1 when out names a format limber plot writes. */
int cli_plot_format_ok(const char *out);
/* limber lti COMMAND --plot OUT: 1 when out names a format (else a message and 0); which
 * commands take --plot is their option tables' to say (tools/cmd_lti.c). cli_plot_lti draws the
 * command's CSV text (tools/plot_lti.c). */
int cli_plot_lti_ok(const char *out);
/* What the table was computed from, for the marks drawn over it: the margins on a Bode or
 * Nichols plot of one pair, the modes labelled on a pole map. */
typedef struct cli_plot_lti_src {
    const struct lb_lti_set *set;
    int has_at;
    double at;
    const char *input, *output; /* NULL: not given */
} cli_plot_lti_src;
int cli_plot_lti(const char *command, const char *text, const char *out, const char *lin,
                 const cli_plot_lti_src *src);

int cmd_completion(int argc, char **argv); /* tools/completion.c */
int cmd_man(int argc, char **argv);        /* tools/man.c */

/* The option tables of the commands (tools/opts.h), for --help, completion and man pages. */
extern const cli_command cli_cmd_run, cli_cmd_check, cli_cmd_blocks, cli_cmd_convert,
    cli_cmd_linearize, cli_cmd_lti, cli_cmd_lti_compare, cli_cmd_new_block, cli_cmd_test_block,
    cli_cmd_mc, cli_cmd_mc_merge, cli_cmd_completion, cli_cmd_man, cli_cmd_schema, cli_cmd_plot,
    cli_cmd_draw, cli_cmd_tune, cli_cmd_animate;
extern const cli_command cli_cmd_lti_sub[];        /* lti tf, lti poles, ...; name NULL ends */
extern const cli_command *const cli_cmd_lti_all[]; /* those and lti compare; NULL ends */
extern const cli_command cli_cmd_vehicle, cli_cmd_vehicle_sub[]; /* vehicle assemble */
extern const cli_command *const cli_cmd_vehicle_all[];

/* The commands of limber (tools/main.c), in the order the help lists them; name NULL ends. */
typedef struct cli_entry {
    const char *name;
    int (*fn)(int argc, char **argv);
    const cli_command *spec;        /* its options; NULL when it parses its own (plot) */
    const cli_command *const *subs; /* its subcommands (lti), NULL-terminated; or NULL */
    const char *brief;              /* "run FILE [options]" for the command list */
    const char *summary;            /* when spec is NULL */
} cli_entry;
extern const cli_entry cli_commands[];

/* Print a diagnostic GCC-style to stderr. */
void cli_print_diag(const lb_diag *d);
/* Parse a number option value; prints an error and returns 0 when it is not a number. */
int cli_number(const char *cmd, const char *opt, const char *text, double *out);
/* Create a context with the logger on stderr; NULL (and a message) when out of memory. */
lb_context *cli_context(void);
/* cli_context, then load every plugin of the list (--plugin, cli_opts_plugin) in order, and
 * allow the folders of --allow-path given in the same list for src= files (the
 * search path comes from LIMBER_PLUGIN_PATH). NULL, with the diagnostic printed, when one is
 * refused: exit code 2. */
lb_context *cli_context_with(const cli_list *plugins);
/* Append the times of a list "1,2.5,10" given to option opt to (*v, *n) (realloc'ed); prints
 * "limber CMD: OPT needs times ..." and returns CLI_BAD_INPUT on a bad list. */
int cli_parse_times(const char *cmd, const char *opt, const char *text, double **v, int *n);
/* Apply a --set NAME=EXPR (opt "set" or "--set") or a --log SIGNAL[=NAME] (opt "log") to a
 * model, printing errors as "limber CMD: ...". Returns CLI_OK or CLI_BAD_INPUT. */
int cli_model_edit(const char *cmd, lb_model *m, const char *opt, const char *val);
/* Apply every --set and --log of the list (cli_common.edits) in order. */
int cli_model_edits(const char *cmd, lb_model *m, const cli_list *edits);
/* Load a diagram file, printing the diagnostic on failure. Returns NULL on failure. */
lb_model *cli_load(lb_context *ctx, const char *path);

/* Budgets (tools/cli_limits.c): --limit NAME=VALUE, repeatable, on every command that compiles
 * a diagram, and --max-abs X on those that simulate. */
typedef struct cli_limits {
    lb_limits lim;
    double max_abs; /* NAN: not given */
} cli_limits;
/* The longest a number is in the CSV (shortest round-trip text, sign, exponent) with its comma:
 * what the output estimate counts per value. */
#define CLI_CSV_VALUE_BYTES 25.0
void cli_limits_init(cli_limits *l);
/* CLI_CUSTOM parsers: --limit into an lb_limits, --max-abs into a double (positive). */
int cli_limit_parse(const char *cmd, const char *opt, const char *val, void *dst);
int cli_max_abs_parse(const char *cmd, const char *opt, const char *val, void *dst);
/* The option table entries; field is the cli_limits member of the command's struct S. */
#define CLI_LIMIT_OPT(S, field)                                                                    \
    {                                                                                              \
        .name = "limit", .kind = CLI_CUSTOM, .metavar = "NAME=VALUE",                              \
        .offset = offsetof(S, field.lim), .parse = cli_limit_parse,                                \
        .help = "raise or lower a budget: blocks, expr_flops,\nexpr_flops_total, memory, "         \
                "output_bytes ('none': no\nlimit; docs/limits.md); repeatable"                     \
    }
#define CLI_MAX_ABS_OPT(S, field)                                                                  \
    {                                                                                              \
        .name = "max-abs", .kind = CLI_CUSTOM, .metavar = "X",                                     \
        .offset = offsetof(S, field.max_abs), .parse = cli_max_abs_parse,                          \
        .help = "stop when a state or block output exceeds X in\nmagnitude (the growth watchdog)"  \
    }
/* The limits into a context (NULL: nothing). */
void cli_limits_apply(lb_context *ctx, const cli_limits *l);

/* A CSV results sink (tools/csv.c): header "time,name,...", vectors as name[1],name[2],...,
 * numbers in their shortest round-trip text (tools/numfmt.h). Rows are buffered and written
 * whole with write(2): when 64 KiB are waiting, when a second has passed since the last write,
 * at cli_csv_flush, and on SIGINT, SIGTERM or SIGHUP (the handler writes the complete rows, then
 * the signal ends the process as it would have; see cli_csv_stop_on_signal). A run that fails
 * or is interrupted therefore leaves a valid prefix: complete rows only (a write that fails
 * part-way is cut back to the last row). Names with a comma, quote, CR or LF are quoted (RFC
 * 4180). Several sinks may run at once in threads. */
typedef struct cli_csv {
    int fd;
    char *buf;
    size_t cap;
    atomic_size_t done;   /* bytes of buf already written */
    atomic_size_t ready;  /* bytes of buf that are complete lines */
    atomic_int busy;      /* buf, done or ready are being moved: the signal handler keeps off */
    long long last_write; /* CLOCK_MONOTONIC_COARSE, ns */
    int slot;             /* 1 + the sink's place among the live sinks the handler sees; 0: none */
    int failed;    /* a write failed (or a line could not be allocated): the run was aborted */
    int err;       /* errno of that failure, so the caller can say why (ENOSPC for a full disk) */
    int begun;     /* the header was asked for: the run got past its checks and started */
    double last_t; /* the time of the last row (NAN before the first) */
} cli_csv;
/* From now on SIGINT, SIGTERM and SIGHUP do not end the process: the next row is written and
 * the sink then refuses to go on (the run stops with LB_ERR_ABORTED); cli_csv_signal says
 * which signal came. For a command that flushes, records and exits by itself (limber run). */
void cli_csv_stop_on_signal(void);
/* The signal that came (SIGINT, SIGTERM, SIGHUP), or 0. */
int cli_csv_signal(void);
/* Point sink at a new CSV writer on f (flushed first; its file descriptor is written from then
 * on). */
void cli_csv_sink(cli_csv *c, FILE *f, lb_sink *sink);
/* Write every buffered row. 0, or -1 with failed and err set (the rows are dropped). */
int cli_csv_flush(cli_csv *c);
/* Forget the writer (after cli_csv_flush; rows still buffered are dropped). */
void cli_csv_free(cli_csv *c);

/* The progress line (tools/progress.c) of run, mc and linearize: on standard error, a few times
 * a second, only when it is a terminal and --quiet was not given; erased by cli_progress_clear
 * (call it before printing anything else on standard error, and at the end). */
typedef struct cli_progress {
    const char *cmd;
    int on;             /* standard error is a terminal, no --quiet */
    int shown;          /* a line is on the terminal */
    int ticking;        /* the ticker thread runs */
    long long t0, last; /* CLOCK_MONOTONIC ns: the start, the last update */
} cli_progress;
void cli_progress_start(cli_progress *p, const char *cmd, int quiet);
/* A simulation at time t of [start, stop]: rate in simulated seconds per second, time left. */
void cli_progress_sim(cli_progress *p, double t, double start, double stop);
/* A campaign with done of total runs finished, failed of them failed. Not thread-safe: call it
 * under the caller's lock. */
void cli_progress_runs(cli_progress *p, long done, long failed, long total);
void cli_progress_clear(cli_progress *p);
/* For work that reports no progress (linearize's simulation): "what, 3.2 s" from a thread of
 * its own until cli_progress_ticker_stop (which clears the line). One ticker at a time. */
int cli_progress_ticker_start(cli_progress *p, const char *what);
void cli_progress_ticker_stop(cli_progress *p);
/* The lines, as text (returns what snprintf returns), for tests and for the functions above. */
int cli_progress_format_sim(char *buf, size_t size, const char *cmd, double t, double start,
                            double stop, double elapsed);
int cli_progress_format_runs(char *buf, size_t size, const char *cmd, long done, long failed,
                             long total, double elapsed);

/* Write s to f as a JSON string literal: quoted, with \" \\ and control characters escaped
 * (\uXXXX), other bytes (UTF-8) copied as they are. Tools write JSON with fprintf, not cJSON. */
void cli_json_string(FILE *f, const char *s);

#endif
