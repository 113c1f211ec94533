/*
 * What limber plot knows about a run's signals beyond the CSV: the unit of each logged signal
 * (the optional unit attribute of <log>) and whether it comes from a discrete block (drawn as
 * stairs). Both are read from the diagram the run was made of: named with --diagram, or the
 * one the run's sidecar (out.stats.json) records.
 */
#ifndef LIMBER_TOOLS_PLOT_META_H
#define LIMBER_TOOLS_PLOT_META_H

typedef struct cli_plot_log {
    char *name;   /* the CSV column (a vector's elements are name[1], name[2], ...) */
    char *signal; /* the endpoint logged: block.port, a block, a subsystem port */
    char *unit;   /* NULL: none */
} cli_plot_log;

typedef struct cli_plot_meta {
    cli_plot_log *logs;
    int n_logs;
    char **discrete; /* paths of the blocks with a discrete sample time */
    int n_discrete;
} cli_plot_meta;

/* Read the logs and discrete blocks of the diagram at path (loaded and compiled). Returns
 * CLI_OK, or CLI_BAD_INPUT with the diagnostic printed. */
int cli_plot_meta_load(const char *path, cli_plot_meta *m);
/* The diagram named by the sidecar of csv (csv minus .csv plus .stats.json), when there is one.
 * malloc'ed; NULL when there is no sidecar or it names no diagram. */
char *cli_plot_meta_sidecar_diagram(const char *csv);
void cli_plot_meta_free(cli_plot_meta *m);
/* The meta of the run in csv: from diagram when given (an error, CLI_BAD_INPUT, if it cannot be
 * read), or else from the diagram the run's sidecar names. That one is optional: when it cannot
 * be read or does not load, m stays empty and, with notes, "limber CMD: note: ..." says why. */
int cli_plot_meta_for_csv(const char *cmd, const char *diagram, const char *csv, int notes,
                          cli_plot_meta *m);

/* The unit of CSV column col (x[2] looks up x), or NULL. */
const char *cli_plot_meta_unit(const cli_plot_meta *m, const char *col);
/* 1 when column col holds the output of a discrete block. */
int cli_plot_meta_discrete(const cli_plot_meta *m, const char *col);

#endif
