/*
 * Helpers shared by the control blocks: string choices, schedules (breakpoint tables with
 * clamped linear interpolation and its slope, for the Jacobians), and the one file reader of the
 * library, for schedules kept in CSV files next to the diagram.
 */
#include "blocks/control/control.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int lb__ctl_choice(const lb_setup *s, int index, const char *const *choices, int n)
{
    const char *v = s->params[index].str;
    char list[256] = "";
    size_t len = 0;
    for (int k = 0; k < n; k++) {
        if (v != NULL && strcmp(v, choices[k]) == 0) {
            return k;
        }
        if (len < sizeof list) {
            int w = snprintf(list + len, sizeof list - len, "%s\"%s\"",
                             k == 0 ? "" : (k == n - 1 ? " or " : ", "), choices[k]);
            len += w > 0 ? (size_t)w : 0;
        }
    }
    lb__core_fail(s->host, "parameter '%s' must be %s, got \"%s\"", s->type->params[index].name,
                  list, v != NULL ? v : "");
    return -1;
}

/* ---- schedules ----------------------------------------------------------------------------- */

lb__ctl_point lb__ctl_locate(const double *table, int rows, int cols, double s)
{
    const int stride = 1 + cols;
    lb__ctl_point p = {0, 0.0, 0.0};
    int lo = 0, hi = rows - 1;
    if (rows < 2 || !(s > table[0])) {
        return p;
    }
    if (s >= table[(size_t)(rows - 1) * (size_t)stride]) {
        p.k = rows - 1;
        return p;
    }
    /* table[lo] <= s < table[hi] until they are neighbours. */
    while (hi - lo > 1) {
        int mid = lo + (hi - lo) / 2;
        if (table[(size_t)mid * (size_t)stride] <= s) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    {
        double x0 = table[(size_t)lo * (size_t)stride], x1 = table[(size_t)hi * (size_t)stride];
        p.k = lo;
        p.frac = (s - x0) / (x1 - x0);
        p.dfrac = 1.0 / (x1 - x0);
    }
    return p;
}

double lb__ctl_value(const double *table, int cols, const lb__ctl_point *p, int j, double *slope)
{
    const size_t stride = 1 + (size_t)cols;
    double a = table[(size_t)p->k * stride + 1 + (size_t)j], d = 0.0, v = a;
    if (p->dfrac > 0.0) {
        /* Strictly inside the table: row k + 1 exists. On a breakpoint frac is 0 and the value
         * is row k's exactly, so a design point reproduces its row to the bit. */
        double b = table[(size_t)(p->k + 1) * stride + 1 + (size_t)j];
        d = (b - a) * p->dfrac;
        v = p->frac > 0.0 ? a + p->frac * (b - a) : a;
    }
    if (slope != NULL) {
        *slope = d;
    }
    return v;
}

/* ---- CSV schedules ------------------------------------------------------------------------- */

static int blank_or_comment(const char *line)
{
    while (*line == ' ' || *line == '\t' || *line == '\r') {
        line++;
    }
    return *line == '\0' || *line == '\n' || *line == '#';
}

/* Parse the numbers of one line into out (at most cap); returns their count, or -1 at the first
 * field that is not a finite number (*bad: its 1-based column). */
static int parse_row(const char *line, double *out, int cap, int *bad)
{
    int n = 0;
    const char *p = line;
    for (;;) {
        char *end;
        double v;
        while (*p == ' ' || *p == '\t') {
            p++;
        }
        errno = 0;
        v = strtod(p, &end);
        if (end == p || errno == ERANGE || !isfinite(v)) {
            *bad = n + 1;
            return -1;
        }
        if (n < cap) {
            out[n] = v;
        }
        n++;
        p = end;
        while (*p == ' ' || *p == '\t' || *p == '\r') {
            p++;
        }
        if (*p == ',') {
            p++;
            continue;
        }
        if (*p == '\0' || *p == '\n') {
            return n;
        }
        *bad = n;
        return -1;
    }
}

lb_status lb__ctl_read_csv(const lb_host *host, const char *name, int *rows, int *cols, double *out,
                           int cap_rows)
{
    enum { MAX_COLS = 64 };
    char path[4096], line[4096];
    const char *full = NULL;
    struct stat st;
    FILE *f;
    int row = 0, lineno = 0, want = *cols, header = 0;
    double prev = 0.0;
    lb_status rc = LB_OK;

    if (host->struct_size >= offsetof(lb_host, resolve_path) + sizeof host->resolve_path &&
        host->resolve_path != NULL) {
        full = host->resolve_path(host->data, name, path, sizeof path);
    }
    if (full == NULL) {
        return lb_block_fail(host, "cannot resolve the table file name '%s'", name);
    }
    /* Regular files of a sane size only: never a device, a FIFO that blocks, or a directory. */
    if (stat(full, &st) != 0) {
        return lb_block_fail(host, "cannot open table file '%s': %s", full, strerror(errno));
    }
    if (!S_ISREG(st.st_mode)) {
        return lb_block_fail(host, "table file '%s' is not a regular file", full);
    }
    if ((unsigned long long)st.st_size > LB_CTL_MAX_FILE) {
        return lb_block_fail(host, "table file '%s' is larger than %u MiB", full,
                             LB_CTL_MAX_FILE >> 20);
    }
    f = fopen(full, "r");
    if (f == NULL) {
        return lb_block_fail(host, "cannot open table file '%s': %s", full, strerror(errno));
    }
    while (fgets(line, sizeof line, f) != NULL) {
        double v[MAX_COLS];
        int bad = 0, n;
        lineno++;
        if (strchr(line, '\n') == NULL && !feof(f)) {
            rc = lb_block_fail(host, "%s:%d: line longer than %zu characters", full, lineno,
                               sizeof line - 2);
            break;
        }
        if (blank_or_comment(line)) {
            continue;
        }
        n = parse_row(line, v, MAX_COLS, &bad);
        if (n < 0 && row == 0 && !header) {
            header = 1; /* the column names, before the first row of numbers */
            continue;
        }
        if (n < 0) {
            rc = lb_block_fail(host, "%s:%d: field %d is not a finite number", full, lineno, bad);
            break;
        }
        if (n > MAX_COLS || n < 2) {
            rc = lb_block_fail(host,
                               "%s:%d: %d fields; a schedule row has a breakpoint and 1 to "
                               "%d values",
                               full, lineno, n, MAX_COLS - 1);
            break;
        }
        if (want == 0) {
            want = n - 1;
        }
        if (n - 1 != want) {
            rc = lb_block_fail(host, "%s:%d: %d values after the breakpoint, expected %d", full,
                               lineno, n - 1, want);
            break;
        }
        if (row > 0 && !(v[0] > prev)) {
            rc = lb_block_fail(host,
                               "%s:%d: breakpoint %g does not follow %g (they must increase "
                               "strictly)",
                               full, lineno, v[0], prev);
            break;
        }
        prev = v[0];
        if (out != NULL) {
            if (row >= cap_rows) {
                rc = lb_block_fail(host, "table file '%s' changed while it was read", full);
                break;
            }
            memcpy(out + (size_t)row * (size_t)(1 + want), v, (size_t)n * sizeof(double));
        }
        row++;
        if (row > LB_BLOCKUTIL_MAX_COUNT) {
            rc = lb_block_fail(host, "table file '%s' has too many rows", full);
            break;
        }
    }
    if (rc == LB_OK && ferror(f)) {
        rc = lb_block_fail(host, "cannot read table file '%s'", full);
    }
    fclose(f);
    if (rc == LB_OK && row == 0) {
        rc = lb_block_fail(host, "table file '%s' has no rows", full);
    }
    if (rc == LB_OK && out != NULL && row != cap_rows) {
        rc = lb_block_fail(host, "table file '%s' changed while it was read", full);
    }
    *rows = row;
    *cols = want;
    return rc;
}
