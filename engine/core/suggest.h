/*
 * "Did you mean" for error messages (internal): the closest of a list of known names to a name
 * that was not found, by optimal-string-alignment distance (Damerau-Levenshtein with adjacent
 * transpositions), ignoring case. Used for block types, parameters, ports, settings, solvers and
 * --set names, so every message suggests the same way.
 */
#ifndef LIMBER_CORE_SUGGEST_H
#define LIMBER_CORE_SUGGEST_H

#include <stddef.h>

/* Edit distance between a and b (case-insensitive); names longer than 63 bytes compare by a
 * plain case-insensitive equality (0 or a large number). Re-entrant, allocation-free. */
int lb__edit_distance(const char *a, const char *b);

/* The candidate closest to name, or NULL when none is close enough to be a plausible typo
 * (distance at most 1 for names up to 4 characters, 2 up to 8, else 3) or several candidates
 * tie at the best distance with different spellings. Candidates may contain NULLs (skipped).
 * Returns a borrowed pointer into candidates. */
const char *lb__suggest(const char *name, const char *const *candidates, int n);

/* Write "; did you mean 'X'?" into buf (or "" when there is no suggestion) and return buf. */
const char *lb__suggest_text(char *buf, size_t size, const char *name,
                             const char *const *candidates, int n);

#endif
