/*
 * The CSV of a `limber run`, read whole for limber plot and limber animate: the header names the columns (time
 * first, a vector's elements as name[1], name[2], ...), every row is numbers (nan and inf
 * accepted: they leave a gap). Also the lookup animate needs: a scalar column by name, the
 * columns of a vector signal in element order.
 */
#ifndef LIMBER_TOOLS_CSV_READ_H
#define LIMBER_TOOLS_CSV_READ_H

#include <stddef.h>

typedef struct cli_table {
    int ncol;
    char **names;
    double *v; /* nrow rows of ncol values, row-major; column 0 is time */
    size_t nrow, cap;
} cli_table;

enum {
    CLI_TABLE_SIGNALS = 1, /* the header must name a signal besides time */
    CLI_TABLE_SORTED = 2   /* time must not go back from one row to the next */
};

/* Read path into t (zeroed first), with the checks of flags. Returns CLI_OK, or CLI_BAD_INPUT
 * with the message printed ("limber CMD: FILE:LINE: ..."). t is to be freed with
 * cli_table_free either way. */
int cli_table_read(const char *cmd, const char *path, int flags, cli_table *t);
void cli_table_free(cli_table *t);

/* The columns of signal name, in element order, into cols (t->ncol entries at least): the one
 * column of that name (*n = 1, *vector = 0), or its elements name[1] ... name[n] (*vector = 1).
 * Returns CLI_OK, or CLI_BAD_INPUT with a message naming opt and the columns there are. */
int cli_table_signal(const char *cmd, const cli_table *t, const char *csv, const char *opt,
                     const char *name, int *cols, int *n, int *vector);

#endif
