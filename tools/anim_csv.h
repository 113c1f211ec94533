/*
 * The CSV of a `limber run`, read whole for limber animate: the header names the columns (time
 * first, a vector's elements as name[1], name[2], ...), every row is numbers (nan and inf
 * accepted: they leave a gap). Also the lookups animate needs: a scalar column by name, the
 * columns of a vector signal in element order.
 */
#ifndef LIMBER_TOOLS_ANIM_CSV_H
#define LIMBER_TOOLS_ANIM_CSV_H

#include <stddef.h>

typedef struct anim_table {
    int ncol;
    char **names;
    double *v; /* nrow rows of ncol values, row-major; column 0 is time */
    size_t nrow, cap;
} anim_table;

/* Read path into t (zeroed first). Returns CLI_OK, or CLI_BAD_INPUT with the message printed
 * ("limber animate: FILE:LINE: ..."). t is to be freed with anim_table_free either way. */
int anim_table_read(const char *path, anim_table *t);
void anim_table_free(anim_table *t);

/* The columns of signal name, in element order, into cols (t->ncol entries at least): the one
 * column of that name (*n = 1, *vector = 0), or its elements name[1] ... name[n] (*vector = 1).
 * Returns CLI_OK, or CLI_BAD_INPUT with a message naming opt and the columns there are. */
int anim_table_signal(const anim_table *t, const char *csv, const char *opt, const char *name,
                      int *cols, int *n, int *vector);

#endif
