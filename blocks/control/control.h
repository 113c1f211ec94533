/*
 * The control block library: the controller blocks a Simulink user looks for (PID, a discrete
 * integrator with limits, a filtered derivative, the bending notch, a chirp, a quantizer) and
 * the scheduled ("unsteady") regulators and filters of the paper's section 2.7, whose
 * coefficients come from tables over time or over a scheduling input (docs/control-blocks.md).
 *
 * Written against limber/block.h like the core library, and built on the core library's shared
 * helpers (blocks/core/core.h: parameter checks, breakpoint search, the canonical transfer
 * function realization, sample times), so no helper exists twice. Registered by the engine like
 * the core and aero libraries.
 */
#ifndef LIMBER_BLOCKS_CONTROL_H
#define LIMBER_BLOCKS_CONTROL_H

#include "blocks/core/core.h"

extern const lb_block_type lb_block_PID;
extern const lb_block_type lb_block_ScheduledPID;
extern const lb_block_type lb_block_DiscreteIntegrator;
extern const lb_block_type lb_block_Derivative;
extern const lb_block_type lb_block_Notch;
extern const lb_block_type lb_block_Chirp;
extern const lb_block_type lb_block_Quantizer;
extern const lb_block_type lb_block_ScheduledGain;
extern const lb_block_type lb_block_ScheduledTransferFcn;
extern const lb_block_type lb_block_Lookup2D;

/* Every type above, namespace "control" (library.c). */
extern const lb_library lb_control_library;

/* ---- string choices ------------------------------------------------------------------------ */

/* The index of the string parameter's value among the n choices, or -1 after logging an error
 * that lists them. */
int lb__ctl_choice(const lb_setup *s, int index, const char *const *choices, int n);

/* ---- schedules (tables over a scheduling variable) ------------------------------------------
 * A schedule is rows breakpoints, strictly increasing, each with cols values, stored row-major
 * as rows x (1 + cols) doubles: the breakpoint, then its values. Values between breakpoints are
 * interpolated linearly and held beyond the ends (clamped). */
typedef struct lb__ctl_point {
    int k;        /* the row at or below the variable */
    double frac;  /* in [0, 1): the weight of row k + 1 */
    double dfrac; /* d(frac)/d(variable): 1 / (x[k+1] - x[k]) strictly inside the table, else 0 */
} lb__ctl_point;

/* Locate s among the breakpoints of a schedule of rows rows (stride 1 + cols). */
lb__ctl_point lb__ctl_locate(const double *table, int rows, int cols, double s);
/* Column j (0-based, not counting the breakpoint) at a located point, and its derivative with
 * respect to the variable in *slope (may be NULL). */
double lb__ctl_value(const double *table, int cols, const lb__ctl_point *p, int j, double *slope);

/* Read a schedule from a CSV file: one row per breakpoint, comma-separated numbers, the first
 * the breakpoint, then cols values (cols = 0: whatever the first row has, all rows alike). One
 * line that is not numbers before the first row is a header (column names) and skipped; blank
 * lines and lines starting with '#' are skipped. The name is resolved relative to the block's diagram
 * file (lb_host.resolve_path). Only regular files up to LB_CTL_MAX_FILE bytes are read. With
 * out NULL only counts: *rows and *cols. Errors are logged through host and return LB_ERROR. */
#define LB_CTL_MAX_FILE (4u << 20)
lb_status lb__ctl_read_csv(const lb_host *host, const char *name, int *rows, int *cols, double *out,
                           int cap_rows);

#endif
