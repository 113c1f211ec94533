/*
 * Reading a run's CSV for limber animate (anim_csv.h). The format is the one tools/csv.c writes
 * (docs/cli.md "The CSV format"); every malformed line is an error with its line number.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/anim_csv.h"
#include "tools/cli.h"

void anim_table_free(anim_table *t)
{
    for (int i = 0; t->names && i < t->ncol; i++) {
        free(t->names[i]);
    }
    free(t->names);
    free(t->v);
    memset(t, 0, sizeof *t);
}

static int oom(void)
{
    fprintf(stderr, "limber animate: out of memory\n");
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

static int read_header(anim_table *t, char *line, const char *path)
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
        return oom();
    }
    t->ncol = split(line, fields, n);
    for (int i = 0; i < t->ncol; i++) {
        if (fields[i][0] == 0) {
            fprintf(stderr, "limber animate: %s:1: column %d of the header has no name\n", path,
                    i + 1);
            free(fields);
            return CLI_BAD_INPUT;
        }
        t->names[i] = strdup(fields[i]);
        if (!t->names[i]) {
            free(fields);
            return oom();
        }
    }
    free(fields);
    if (strcmp(t->names[0], "time") != 0) {
        fprintf(stderr, "limber animate: %s:1: the header must start with 'time', got '%s'\n", path,
                t->names[0]);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

static int parse_cell(const char *s, double *out)
{
    char *end = NULL;
    errno = 0;
    *out = strtod(s, &end);
    return end != s && *end == 0 && (errno == 0 || errno == ERANGE);
}

static int read_row(anim_table *t, char *line, char **fields, const char *path, long lineno)
{
    int n = split(line, fields, t->ncol);
    double *row;
    if (n != t->ncol) {
        fprintf(stderr, "limber animate: %s:%ld: %s fields than the header's %d\n", path, lineno,
                n < 0 ? "more" : "fewer", t->ncol);
        return CLI_BAD_INPUT;
    }
    if (t->nrow == t->cap) {
        size_t cap = t->cap ? 2 * t->cap : 256;
        double *v = realloc(t->v, cap * (size_t)t->ncol * sizeof *v);
        if (!v) {
            return oom();
        }
        t->v = v;
        t->cap = cap;
    }
    row = t->v + t->nrow * (size_t)t->ncol;
    for (int i = 0; i < n; i++) {
        if (!parse_cell(fields[i], &row[i])) {
            fprintf(stderr, "limber animate: %s:%ld: column '%s' is not a number: '%s'\n", path,
                    lineno, t->names[i], fields[i]);
            return CLI_BAD_INPUT;
        }
    }
    if (t->nrow > 0 && !(row[0] >= row[-t->ncol])) {
        fprintf(stderr, "limber animate: %s:%ld: time %s goes back from the row before\n", path,
                lineno, fields[0]);
        return CLI_BAD_INPUT;
    }
    t->nrow++;
    return CLI_OK;
}

static int read_rows(anim_table *t, FILE *f, char **line, size_t *cap, const char *path)
{
    char **fields = malloc((size_t)t->ncol * sizeof *fields);
    long lineno = 1;
    int rc = CLI_OK;
    if (!fields) {
        return oom();
    }
    while (rc == CLI_OK && getline(line, cap, f) >= 0) {
        lineno++;
        if (strcmp(*line, "\n") == 0 || strcmp(*line, "\r\n") == 0) {
            continue; /* a blank line, such as a trailing one, carries no row */
        }
        rc = read_row(t, *line, fields, path, lineno);
    }
    free(fields);
    if (rc == CLI_OK && ferror(f)) {
        fprintf(stderr, "limber animate: cannot read '%s': %s\n", path, strerror(errno));
        rc = CLI_BAD_INPUT;
    }
    if (rc == CLI_OK && t->nrow == 0) {
        fprintf(stderr, "limber animate: %s has a header but no data rows\n", path);
        rc = CLI_BAD_INPUT;
    }
    return rc;
}

int anim_table_read(const char *path, anim_table *t)
{
    FILE *f = fopen(path, "r");
    char *line = NULL;
    size_t cap = 0;
    int rc;
    memset(t, 0, sizeof *t);
    if (!f) {
        fprintf(stderr, "limber animate: cannot read '%s': %s\n", path, strerror(errno));
        return CLI_BAD_INPUT;
    }
    if (getline(&line, &cap, f) < 0) {
        fprintf(stderr, "limber animate: %s is empty\n", path);
        rc = CLI_BAD_INPUT;
    } else {
        rc = read_header(t, line, path);
    }
    if (rc == CLI_OK) {
        rc = read_rows(t, f, &line, &cap, path);
    }
    free(line);
    fclose(f);
    return rc;
}

int anim_table_signal(const anim_table *t, const char *csv, const char *opt, const char *name,
                      int *cols, int *n, int *vector)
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
            fprintf(stderr, "limber animate: %s: column '%s' is not element %d of '%s'\n", opt, nm,
                    count + 1, name);
            return CLI_BAD_INPUT;
        }
        cols[count++] = i; /* the CSV lists a vector's elements in order */
    }
    if (count == 0) {
        fprintf(stderr, "limber animate: %s: no signal '%s' in %s (columns:", opt, name, csv);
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
