/*
 * The command line of every limber command, declared as tables and parsed by getopt_long.
 *
 * A command is a cli_command: its name, synopsis, summary and a table of cli_opt entries. An
 * entry names a long option (and maybe a short letter), the kind of value it takes and where the
 * value goes: an offset into the command's own argument struct, or (common = 1) into the
 * cli_common every command gets, which holds the settings several commands share (the
 * simulation options, --set/--log, --plugin, --quiet) and the positional arguments. Tables the
 * commands share (cli_opts_solver, ...) are included by an entry of kind CLI_INCLUDE, so run, mc
 * and linearize (and linearize and tune) declare their common options once. The same tables give
 * --help, the bash completion (tools/completion.c) and the man pages (tools/man.c).
 *
 * Conventions (docs/cli.md "Options"): --opt=value and --opt value are the same; options and
 * positional arguments may come in any order and are taken in command-line order; "--" ends
 * the options; a unique prefix of a long option is accepted (getopt_long's rule); -h and --help
 * print the help on standard output and exit 0. Every error is one line "limber CMD: ..." on
 * standard error and exit code 2.
 */
#ifndef LIMBER_TOOLS_OPTS_H
#define LIMBER_TOOLS_OPTS_H

#include <stddef.h>
#include <stdio.h>

#include "limber/limber.h"

typedef enum cli_kind {
    CLI_END = 0, /* ends a table */
    CLI_FLAG,    /* no value: the int at offset becomes 1 */
    CLI_NUMBER,  /* a finite number of normal size: double */
    CLI_WHOLE,   /* a whole number from min to max: long */
    CLI_TIMES,   /* a list T1,T2,... of finite numbers: appended to a cli_times; repeatable */
    CLI_STRING,  /* any text: const char * (the last one given wins) */
    CLI_ENUM,    /* one of choices: int (values[i], or the index i when values is NULL) */
    CLI_LIST,    /* any text, repeatable: appended to a cli_list with the option's name */
    CLI_CUSTOM,  /* parsed by parse(cmd, "--name", value, the destination) */
    CLI_INCLUDE  /* the entries of the table include, in this place */
} cli_kind;

/* Values of a repeatable option, in command-line order: val[i] was given to --opt[i] (the
 * long name without the dashes). Several options may share one list (--set and --log do, so
 * that their order is kept). The strings are argv's. */
typedef struct cli_list {
    const char **val;
    const char **opt;
    int n;
} cli_list;

typedef struct cli_times {
    double *v;
    int n;
} cli_times;

typedef struct cli_opt {
    const char *name; /* long name, without the dashes */
    int letter;       /* short option letter, 0 when none */
    cli_kind kind;
    const char *metavar; /* the value's name in the help: "T", "FILE" (CLI_ENUM: the choices) */
    const char *help;    /* one or more lines separated by \n */
    size_t offset;       /* the destination: offsetof(the command's struct, field) */
    int common;          /* 1: offset is into cli_common instead */
    const char *const *choices; /* CLI_ENUM: the accepted values, NULL-terminated; CLI_STRING:
                                 * values completion offers (not enforced) */
    const int *values;          /* CLI_ENUM: the value stored for each choice; NULL: its index */
    long min, max;              /* CLI_WHOLE: the accepted range */
    int (*parse)(const char *cmd, const char *opt, const char *val, void *dst); /* CLI_CUSTOM:
                                 * CLI_OK, or CLI_BAD_INPUT with the message printed */
    const struct cli_opt *include;                                              /* CLI_INCLUDE */
} cli_opt;

/* The settings several commands share, filled by the shared tables below. */
typedef struct cli_common {
    lb_sim_options sim; /* cli_opts_solver, cli_opts_times: NAN, NULL or -1 where not given */
    cli_list edits;     /* --set NAME=EXPR and --log SIGNAL[=NAME], in command-line order */
    cli_list plugins;   /* --plugin PATH.so */
    int quiet;          /* --quiet: no progress line */
    double rel_step;    /* cli_opts_lin: --rel-step, NAN where not given */
    long pade_order;    /* cli_opts_lin: --pade-order, 0 where not given */
    cli_list args;      /* the positional arguments (opt[i] is NULL) */
} cli_common;

typedef struct cli_command {
    const char *name;     /* as typed after limber: "run", "lti bode" */
    const char *synopsis; /* after "limber NAME ": "FILE [options]" */
    const char *summary;  /* one line: what it does (the command list, the man page NAME) */
    const cli_opt *opts;  /* its options (help and -h are implicit) */
    const char *epilog;   /* text printed after the options by --help; NULL for none */
    const char *pos_name; /* what a positional argument is: "diagram file" */
    int min_pos, max_pos; /* how many positional arguments it takes; max_pos -1: any */
} cli_command;

/* Shared tables (tools/opts.c), included with {.kind = CLI_INCLUDE, .include = cli_opts_X}. */
extern const cli_opt cli_opts_solver[]; /* --solver --step --rtol --atol --max-step
                                         * --zero-crossings */
extern const cli_opt cli_opts_times[];  /* --start-time --stop-time --output-step */
extern const cli_opt cli_opts_set[];    /* --set */
extern const cli_opt cli_opts_log[];    /* --log */
extern const cli_opt cli_opts_plugin[]; /* --plugin */
extern const cli_opt cli_opts_quiet[];  /* --quiet */
extern const cli_opt cli_opts_lin[];    /* --rel-step --pade-order (linearize, tune) */

/* Value parsers for CLI_CUSTOM entries that several commands use. */
typedef struct cli_span {
    double lo, hi; /* lo >= hi: not given */
} cli_span;
/* A whole number from 1 to 1e9 into an int (--frames, --every). */
int cli_parse_count(const char *cmd, const char *opt, const char *val, void *dst);
/* LO:HI with LO < HI, both finite, into a cli_span (--xrange, --body). */
int cli_parse_span(const char *cmd, const char *opt, const char *val, void *dst);

enum { CLI_HELP_SHOWN = -1 };

void cli_common_init(cli_common *c);
void cli_common_free(cli_common *c);
void cli_list_free(cli_list *l);

/* Parse argv[1..argc-1] (argv[0] is the command's name) into own and common. Returns CLI_OK;
 * CLI_HELP_SHOWN when -h or --help printed the help (the command then exits 0); or
 * CLI_BAD_INPUT with one line "limber CMD: ..." printed on standard error. The positional
 * arguments (counted against min_pos and max_pos) are in common->args. */
int cli_opts_parse(const cli_command *cmd, int argc, char **argv, void *own, cli_common *common);

/* Print the help of a command: "usage: limber NAME SYNOPSIS", the options, the epilog. */
void cli_opts_help(const cli_command *cmd, FILE *f);

/* The entries of a table with the includes expanded, in order, at most max of them; returns
 * how many there are (which may be more than max). */
int cli_opts_flatten(const cli_opt *table, const cli_opt **out, int max);

/* The metavariable of an option as --help shows it: metavar, or "a|b|c" for a CLI_ENUM
 * without one; NULL for a flag. */
const char *cli_opt_metavar(const cli_opt *o, char *buf, size_t size);

/* The closest of n names to word by edit distance, or NULL when none is close enough to be
 * what was meant (at most a third of the word's length, at least 1, away). */
const char *cli_suggest(const char *word, const char *const *names, int n);

#endif
