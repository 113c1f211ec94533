/*
 * The history of a delayed signal, shared by TransportDelay, VariableTransportDelay and
 * VectorDelay (delay_history.c).
 *
 * A delay block must remember its input over the last max-delay seconds. The record lives in the
 * block's engine-owned auxiliary buffer (lb_block.aux), so snapshots include it and the block
 * stores nothing of its own. The buffer is a header followed by a ring of records, each a time
 * and `width` values. The engine may move the buffer when it grows it or restores a snapshot,
 * so the header holds indices only, never pointers.
 *
 * Records are taken at accepted (major) steps only, in update(): output() and derivatives() run
 * at trial points that may be thrown away and only ever read the history. Reading interpolates
 * with a cubic Hermite polynomial whose slopes are estimated from the neighbouring records (the
 * block ABI carries no input derivatives, so u' cannot be recorded): the slope at a record is
 * the derivative there of the cubic through four records around it (two before, one after;
 * shifted inwards at the oldest and newest records). The slopes are then third-order accurate,
 * so the interpolation error is O(h^4) in the record spacing h, and the interpolant is C1 and
 * exact for cubics. With three records the slopes come from a parabola, with two the interpolant
 * is linear.
 * Before the start time the delayed signal is the block's initial value.
 *
 * Jumps. Where the input jumps (a held signal's sample hit, a step, an event) the history holds
 * two records with the same time: the left limit, recorded by lb__dhist_record_side(-1) before
 * the major step (the engine's "lb.history" interface), then the right limit from update(). Slope
 * stencils never reach across such a pair and no interval lies between its two records, so a
 * piecewise-constant input reads back piecewise constant, exactly; a piecewise-smooth one reads
 * back to the same order on each piece. lb__dhist_next_jump gives the delay's time events (the
 * arrival of a recorded jump at the end of the line), and the sided reads pick the side of a jump
 * from the major step the solver's step started at (lb_block.t_major).
 *
 * Everything here except lb__dhist_init and lb__dhist_record is allocation-free and pure.
 */
#ifndef LIMBER_BLOCKS_CORE_DELAY_HISTORY_H
#define LIMBER_BLOCKS_CORE_DELAY_HISTORY_H

#include "limber/block.h"
#include "limber/extensions.h"

#include <stddef.h>
#include <stdint.h>

/* The header at the start of the aux buffer; cap records of 1 + width doubles follow it. Fixed
 * width integers keep the layout the same for every build, so a snapshot is just bytes. */
typedef struct lb__dhist {
    uint64_t width;   /* values per record */
    uint64_t cap;     /* records the buffer has room for */
    uint64_t head;    /* slot of the oldest record */
    uint64_t count;   /* records held */
    uint64_t total;   /* records taken since the start (an accepted step each) */
    uint64_t warned;  /* 1 once the "step larger than the delay" warning was logged */
    double t0;        /* start time: the delayed signal is `initial` before it */
    double keep;      /* records older than newest - keep are dropped (the largest delay) */
    double max_gap;   /* warn when accepted steps exceed this (the smallest delay); 0: never */
    double left_t;    /* time of the newest record when it is a left limit, else NAN */
    double last_jump; /* time of the newest jump (a pair of records), -INFINITY for none */
} lb__dhist;

/* Create an empty history in b->aux, from init: width values per record, start time b->t,
 * room for delays up to keep seconds, and a warning (once) when an accepted step is longer
 * than max_gap (0: no warning). When b->restoring is set and the buffer already holds a
 * history of that width, it is kept as restored. Logs and returns LB_ERROR when out of memory. */
lb_status lb__dhist_init(lb_block *b, int width, double keep, double max_gap);

/* Record the values v (width of them) at time t, from update at an accepted step. Drops records
 * no read can need any more and grows the buffer (doubling) when it is full. A record at the
 * time of the newest one replaces it, and one at an earlier time first drops the newer records,
 * so times are always strictly increasing. Logs and returns LB_ERROR when out of memory. */
lb_status lb__dhist_record(lb_block *b, double t, const double *v);

/* Record the values v at time t as one side of a possible jump: side -1 records the left limit
 * (the values just before t); +1 the right limit after a jump at t whose newest record holds the
 * values before it (a state reset after update). A record from update() after a left one at the
 * same time is the right limit: when the values differ the pair is kept, else it is one record.
 * Logs and returns LB_ERROR when out of memory. */
lb_status lb__dhist_record_side(lb_block *b, double t, const double *v, int side);

/* The first jump after time `after` (beyond rounding), or INFINITY. Pure. */
double lb__dhist_next_jump(const lb_block *b, double after);

/* Like lb__dhist_read, choosing the side of a jump from qm, the history time of the major step
 * where the solver's present step started (t_major - delay): a jump after qm and not after q (to
 * rounding) gives its left limit, for the step before the jump's arrival is still on that side;
 * a jump at q that is not after qm gives its right limit. The rounding tolerance scales with
 * t_now, the current time. Pure and allocation-free. */
void lb__dhist_read_sided(const lb_block *b, double q, double qm, const double *u_now, double t_now,
                          double *out);
double lb__dhist_read1_sided(const lb_block *b, double q, double qm, int j, const double *u_now,
                             double t_now);

/* 1 while the piece is still the initial value: qm (the history time of the step's start,
 * t_major - delay) is before the start time beyond rounding. The end of the initial piece is a
 * jump too, and lb__dhist_next_arrival names it. */
int lb__dhist_before_start(const lb_block *b, double qm, double t_now);

/* The delay line's next time event after t for a delay tau: the end of the initial piece
 * (start + tau) or the arrival of the next recorded jump (jump + tau), or INFINITY. */
double lb__dhist_next_arrival(const lb_block *b, double t, double tau);

/* The "lb.history" interface of a delay line whose recorded signal is input 0. */
extern const lb_ext_history lb__dhist_history;

/* The recorded signal at time q (q >= the start time), all width values into out.
 * Between records: cubic Hermite. After the newest record: when u_now is not NULL (the block
 * may read its input now, at t_now >= q), linear between the newest record and (t_now, u_now);
 * otherwise the newest record is held. Before the oldest record (only possible when nothing was
 * recorded since the start): the oldest record, or u_now, or zeros when there is neither.
 * Pure and allocation-free. */
void lb__dhist_read(const lb_block *b, double q, const double *u_now, double t_now, double *out);

/* The same for element j alone (0 <= j < width). */
double lb__dhist_read1(const lb_block *b, double q, int j, const double *u_now, double t_now);

/* The start time recorded by lb__dhist_init. */
double lb__dhist_t0(const lb_block *b);

/* Records held now, and records taken since the start (for tests and diagnostics). */
size_t lb__dhist_count(const lb_block *b);
size_t lb__dhist_total(const lb_block *b);

#endif
