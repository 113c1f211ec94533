/*
 * Reading a run's CSV for limber plot and limber animate (csv_read.h). The format is the one tools/csv.c writes
 * (docs/cli.md "The CSV format"); every malformed line is an error with its line number.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/cli.h"
#include "tools/csv_read.h"

void cli_table_free(cli_table *t)
{
    for (int i = 0; t->names && i < t->ncol; i++) {
        free(t->names[i]);
    }
    free(t->names);
    free(t->v);
    memset(t, 0, sizeof *t);
}

static int oom(const char *cmd)
{
    fprintf(stderr, "limber %s: out of memory\n", cmd);
    return CLI_BAD_INPUT;
}

/* Cut line at its commas in place; fields[] points into it. Returns the number of fields, or
 * -1 when there are more than max. */
static int split(char *line, char **fields, int max)
{
    int n = 0;
    size_t len = strlen(line);
    while (len > 0 && (line[len - 1] == '\n' || line[len - 1] == '\r')) {
        line[--len] = 0;
    }
    for (char *p = line;; p++) {
        char *comma = strchr(p, ',');
        if (n == max) {
            return -1;
        }
        fields[n++] = p;
        if (!comma) {
            return n;
        }
        *comma = 0;
        p = comma;
    }
}

static int read_header(const char *cmd, cli_table *t, char *line, const char *path, int flags)
{
    int n = 1;
    char **fields;
    for (const char *p = line; *p; p++) {
        n += *p == ',';
    }
    fields = malloc((size_t)n * sizeof *fields);
    t->names = calloc((size_t)n, sizeof *t->names);
    if (!fields || !t->names) {
        free(fields);
        return oom(cmd);
    }
    t->ncol = split(line, fields, n);
    for (int i = 0; i < t->ncol; i++) {
        if (fields[i][0] == 0) {
            fprintf(stderr, "limber %s: %s:1: column %d of the header has no name\n", cmd, path,
                    i + 1);
            free(fields);
            return CLI_BAD_INPUT;
        }
        t->names[i] = strdup(fields[i]);
        if (!t->names[i]) {
            free(fields);
            return oom(cmd);
        }
    }
    free(fields);
    if (strcmp(t->names[0], "time") != 0) {
        fprintf(stderr, "limber %s: %s:1: the header must start with 'time', got '%s'\n", cmd, path,
                t->names[0]);
        return CLI_BAD_INPUT;
    }
    if ((flags & CLI_TABLE_SIGNALS) && t->ncol < 2) {
        fprintf(stderr, "limber %s: %s:1: the header names no signal, only 'time'\n", cmd, path);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

/* A cell as a number. nan and inf (which %.17g writes for them) are accepted: they leave a gap
 * in the curve. */
static int parse_cell(const char *s, double *out)
{
    char *end = NULL;
    errno = 0;
    *out = strtod(s, &end);
    return end != s && *end == 0 && (errno == 0 || errno == ERANGE);
}

static int read_row(const char *cmd, cli_table *t, char *line, char **fields, const char *path,
                    long lineno, int flags)
{
    int n = split(line, fields, t->ncol);
    double *row;
    if (n != t->ncol) {
        fprintf(stderr, "limber %s: %s:%ld: %s fields than the header's %d\n", cmd, path, lineno,
                n < 0 ? "more" : "fewer", t->ncol);
        return CLI_BAD_INPUT;
    }
    if (t->nrow == t->cap) {
        size_t cap = t->cap ? 2 * t->cap : 256;
        double *v = realloc(t->v, cap * (size_t)t->ncol * sizeof *v);
        if (!v) {
            return oom(cmd);
        }
        t->v = v;
        t->cap = cap;
    }
    row = t->v + t->nrow * (size_t)t->ncol;
    for (int i = 0; i < n; i++) {
        if (!parse_cell(fields[i], &row[i])) {
            fprintf(stderr, "limber %s: %s:%ld: column '%s' is not a number: '%s'\n", cmd, path,
                    lineno, t->names[i], fields[i]);
            return CLI_BAD_INPUT;
        }
    }
    if ((flags & CLI_TABLE_SORTED) && t->nrow > 0 && !(row[0] >= row[-t->ncol])) {
        fprintf(stderr, "limber %s: %s:%ld: time %s goes back from the row before\n", cmd, path,
                lineno, fields[0]);
        return CLI_BAD_INPUT;
    }
    t->nrow++;
    return CLI_OK;
}

static int read_rows(const char *cmd, cli_table *t, FILE *f, char **line, size_t *cap,
                     const char *path, int flags)
{
    char **fields = malloc((size_t)t->ncol * sizeof *fields);
    long lineno = 1;
    int rc = CLI_OK;
    if (!fields) {
        return oom(cmd);
    }
    while (rc == CLI_OK && getline(line, cap, f) >= 0) {
        lineno++;
        if (strcmp(*line, "\n") == 0 || strcmp(*line, "\r\n") == 0) {
            continue; /* a blank line, such as a trailing one, carries no row */
        }
        rc = read_row(cmd, t, *line, fields, path, lineno, flags);
    }
    free(fields);
    if (rc == CLI_OK && ferror(f)) {
        fprintf(stderr, "limber %s: cannot read '%s': %s\n", cmd, path, strerror(errno));
        rc = CLI_BAD_INPUT;
    }
    if (rc == CLI_OK && t->nrow == 0) {
        fprintf(stderr, "limber %s: %s has a header but no data rows\n", cmd, path);
        rc = CLI_BAD_INPUT;
    }
    return rc;
}

int cli_table_read(const char *cmd, const char *path, int flags, cli_table *t)
{
    FILE *f = fopen(path, "r");
    char *line = NULL;
    size_t cap = 0;
    int rc;
    memset(t, 0, sizeof *t);
    if (!f) {
        fprintf(stderr, "limber %s: cannot read '%s': %s\n", cmd, path, strerror(errno));
        return CLI_BAD_INPUT;
    }
    if (getline(&line, &cap, f) < 0) {
        fprintf(stderr, "limber %s: %s is empty\n", cmd, path);
        rc = CLI_BAD_INPUT;
    } else {
        rc = read_header(cmd, t, line, path, flags);
    }
    if (rc == CLI_OK) {
        rc = read_rows(cmd, t, f, &line, &cap, path, flags);
    }
    free(line);
    fclose(f);
    return rc;
}

int cli_table_signal(const char *cmd, const cli_table *t, const char *csv, const char *opt,
                     const char *name, int *cols, int *n, int *vector)
{
    size_t len = strlen(name);
    int count = 0;
    for (int i = 1; i < t->ncol; i++) {
        if (strcmp(t->names[i], name) == 0) {
            cols[0] = i;
            *n = 1;
            *vector = 0;
            return CLI_OK;
        }
    }
    for (int i = 1; len > 0 && i < t->ncol; i++) {
        const char *nm = t->names[i];
        char *end = NULL;
        long k;
        if (strncmp(nm, name, len) != 0 || nm[len] != '[') {
            continue;
        }
        k = strtol(nm + len + 1, &end, 10);
        if (!end || strcmp(end, "]") != 0 || k != count + 1) {
            fprintf(stderr, "limber %s: %s: column '%s' is not element %d of '%s'\n", cmd, opt, nm,
                    count + 1, name);
            return CLI_BAD_INPUT;
        }
        cols[count++] = i; /* the CSV lists a vector's elements in order */
    }
    if (count == 0) {
        fprintf(stderr, "limber %s: %s: no signal '%s' in %s (columns:", cmd, opt, name, csv);
        for (int i = 1; i < t->ncol; i++) {
            fprintf(stderr, " %s", t->names[i]);
        }
        fprintf(stderr, ")\n");
        return CLI_BAD_INPUT;
    }
    *n = count;
    *vector = 1;
    return CLI_OK;
}
