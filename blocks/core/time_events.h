/*
 * Helpers for blocks that declare time events ("lb.time_events" in limber/extensions.h): the
 * next of a set of known times after t.
 */
#ifndef LIMBER_BLOCKS_CORE_TIME_EVENTS_H
#define LIMBER_BLOCKS_CORE_TIME_EVENTS_H

#include "limber/block.h"

/* The first of the n strictly increasing times x after t, or INFINITY (binary search). */
double lb__core_next_sorted(const double *x, int n, double t);

/* The smallest element of a real parameter after t, or INFINITY (any order, linear). */
double lb__core_next_any(const lb_param *p, double t);

#endif
