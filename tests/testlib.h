/*
 * A tiny test harness: CHECK records a failure and goes on, so one run reports every failure.
 * main() returns lb_test_report() (non-zero when anything failed). Also a results sink that
 * keeps every row in memory, for tests that run diagrams through the public API.
 */
#ifndef LIMBER_TESTLIB_H
#define LIMBER_TESTLIB_H

#include <math.h>
#include <stdio.h>

#include "limber/limber.h"

extern int lb_test_failures;
extern int lb_test_checks;

void lb_test_fail(const char *file, int line, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
int lb_test_report(const char *name);

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        lb_test_checks++;                                                                          \
        if (!(cond)) {                                                                             \
            lb_test_fail(__FILE__, __LINE__, "CHECK(%s)", #cond);                                  \
        }                                                                                          \
    } while (0)

/* |a - b| <= tol, printing both values when it fails. */
#define CHECK_NEAR(a, b, tol)                                                                      \
    do {                                                                                           \
        double lb_a_ = (a), lb_b_ = (b), lb_t_ = (tol);                                            \
        lb_test_checks++;                                                                          \
        if (!(fabs(lb_a_ - lb_b_) <= lb_t_)) {                                                     \
            lb_test_fail(__FILE__, __LINE__, "%s = %.17g, %s = %.17g, |diff| = %.3g > %.3g", #a,   \
                         lb_a_, #b, lb_b_, fabs(lb_a_ - lb_b_), lb_t_);                            \
        }                                                                                          \
    } while (0)

/* Every row of a run, in memory, with the logged signals' names (the first 64). */
typedef struct lb_test_table {
    int width; /* values per row, without the time */
    int rows, cap;
    double *t, *v;
    int n_sig;
    char names[64][32];
    int first[64]; /* first column of each logged signal */
} lb_test_table;

/* Point sink at tb (emptied). */
void lb_test_table_sink(lb_test_table *tb, lb_sink *sink);
double lb_test_at(const lb_test_table *tb, int row, int col);
/* The column of element k (0-based) of the logged signal called name; -1 when absent. */
int lb_test_col(const lb_test_table *tb, const char *name, int k);
void lb_test_table_free(lb_test_table *tb);

/* Load a diagram (XML text, or the file path when text is NULL), compile it and simulate it with
 * o (NULL: the diagram's settings) into out. Prints the diagnostic on failure and copies it to
 * diag when given; stats may be NULL. */
lb_status lb_test_run(const char *text, const char *path, const lb_sim_options *o,
                      lb_test_table *out, lb_sim_stats *stats, lb_diag *diag);

#endif
