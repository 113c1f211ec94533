/*
 * Per-station parameters: a block that takes one value per station (FlexBeam's masses,
 * mass_per_length and EI; DistributedAero's cn) accepts either a vector of N values or one
 * scalar that holds at every station, so a uniform beam is written mass_per_length="12" rather
 * than repmat(12, 1, N). Setup checks the parameter with lb__aero_station_check; setup and init
 * read it as N values with lb__aero_station_values (element i with lb_param_bcast).
 *
 * Written against limber/blockutil.h only, like every file of blocks/aero, so a block using it
 * still builds unchanged as a plugin (with this file beside it).
 */
#ifndef LIMBER_BLOCKS_AERO_STATION_COMMON_H
#define LIMBER_BLOCKS_AERO_STATION_COMMON_H

#include "limber/block.h"

/* The parameter at index is a scalar or a vector of n values (one per station); with positive
 * set, every value is also positive and finite. Logs one error naming the parameter and returns
 * LB_ERROR, or returns LB_OK. */
lb_status lb__aero_station_check(const lb_setup *s, int index, int n, int positive);

/* The n values of a checked per-station parameter: p->v itself when it holds n values, else
 * scratch (room for n doubles) filled with the scalar. */
const double *lb__aero_station_values(const lb_param *p, int n, double *scratch);

#endif
