/*
 * "Did you mean": the closest known name to a misspelled one. See suggest.h.
 */
#include "engine/core/suggest.h"

#include <ctype.h>
#include <stdio.h>
#include <string.h>

enum { MAX_NAME = 63 };

static int min3(int a, int b, int c)
{
    int m = a < b ? a : b;
    return m < c ? m : c;
}

int lb__edit_distance(const char *a, const char *b)
{
    /* Three rows of the dynamic programme: i-2, i-1 and i. */
    int rows[3][MAX_NAME + 2];
    size_t na = strlen(a), nb = strlen(b);
    if (na > MAX_NAME || nb > MAX_NAME) {
        size_t i;
        if (na != nb) {
            return 1000;
        }
        for (i = 0; i < na; i++) {
            if (tolower((unsigned char)a[i]) != tolower((unsigned char)b[i])) {
                return 1000;
            }
        }
        return 0;
    }
    for (size_t j = 0; j <= nb; j++) {
        rows[1][j] = (int)j;
    }
    for (size_t i = 1; i <= na; i++) {
        int *cur = rows[(i + 1) % 3], *prev = rows[i % 3], *prev2 = rows[(i + 2) % 3];
        int ca = tolower((unsigned char)a[i - 1]);
        cur[0] = (int)i;
        for (size_t j = 1; j <= nb; j++) {
            int cb = tolower((unsigned char)b[j - 1]);
            int cost = ca != cb;
            int d = min3(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost);
            if (i > 1 && j > 1 && ca == tolower((unsigned char)b[j - 2]) &&
                tolower((unsigned char)a[i - 2]) == cb && prev2[j - 2] + 1 < d) {
                d = prev2[j - 2] + 1; /* adjacent transposition */
            }
            cur[j] = d;
        }
    }
    return rows[(na + 1) % 3][nb];
}

const char *lb__suggest(const char *name, const char *const *candidates, int n)
{
    size_t len = strlen(name);
    int limit = len <= 4 ? 1 : len <= 8 ? 2 : 3;
    int best = limit + 1;
    const char *pick = NULL;
    int tie = 0;
    for (int k = 0; k < n; k++) {
        int d;
        if (!candidates[k]) {
            continue;
        }
        d = lb__edit_distance(name, candidates[k]);
        if (d < best) {
            best = d;
            pick = candidates[k];
            tie = 0;
        } else if (d == best && pick && strcmp(pick, candidates[k]) != 0) {
            tie = 1;
        }
    }
    return tie ? NULL : pick;
}

const char *lb__suggest_text(char *buf, size_t size, const char *name,
                             const char *const *candidates, int n)
{
    const char *s = lb__suggest(name, candidates, n);
    if (size == 0) {
        return buf;
    }
    if (s) {
        snprintf(buf, size, "; did you mean '%s'?", s);
    } else {
        buf[0] = 0;
    }
    return buf;
}
