/*
 * The single-block runner: one block type driven outside any diagram, the way the compiler and
 * the run loop drive it (parameters evaluated by the expression language, setup through
 * lb__setup_call, instance buffers laid out and zeroed as the engine's), with the engine's host
 * services (host.h). The conformance suite and the block tests (tests/test_blocks_*.c) build
 * on it; they call the block's callbacks on r->b themselves.
 */
#ifndef LIMBER_ENGINE_RUNNER_H
#define LIMBER_ENGINE_RUNNER_H

#include <stddef.h>

#include "engine/expr/expr.h"
#include "limber/block.h"
#include "limber/limber.h"

/* What a setup call fixed. Feedthrough is compact: ft[o * n_in + i]. */
typedef struct lb_runner_shape {
    const lb_allocator *alloc; /* whose memory the arrays are (NULL: never filled) */
    int n_in, n_out;
    int *in_w, *out_w;
    unsigned char *ft;
    int nx, nz, nzc, nmode;
    size_t work;
    lb_sample_time st;
    double max_step; /* the block's hint (0: none) */
} lb_runner_shape;

typedef struct lb_runner {
    const lb_allocator *alloc; /* its memory: the C library's (lb__runner_begin), or a caller's
                                  set right after lb__runner_begin and before anything else */
    const lb_block_type *type;
    const char *path; /* the block's path: in r->b, and the noise's key */
    lb_host host;
    int host_refuses; /* expr_compile fails (logging why): how a caller makes init fail */
    char log[512];    /* the first error the block logged since log[0] was last cleared */
    int n_errors;     /* errors logged since lb__runner_begin */
    int n_warnings;   /* warnings logged since lb__runner_begin */
    lb_expr_prog **progs;
    int n_progs, cap_progs;
    lb_param *params; /* type->n_params, evaluated by lb__runner_param */
    lb_value *vals;
    lb_runner_shape sh; /* the final setup the instance is laid out for */
    int n_u, n_y;       /* total input and output widths */
    double *ubuf, *ybuf;
    double **u, **y; /* u[i] = ubuf + offset of input i, likewise y */
    double *x, *dx, *z, *zc;
    int *mode, *zc_dir;
    unsigned char *work, *aux;
    size_t aux_size;
    lb_block b;
} lb_runner;

/* An empty runner for t at path (NULL: "block"); no parameter has a value yet. LB_ERR_NOMEM.
 * t NULL gives a host and an lb_block bound to it, with no type: for code that works on a
 * block's host alone (the delay history of blocks/core/delay_history.h). */
lb_status lb__runner_begin(lb_runner *r, const lb_block_type *t, const char *path);
/* Parameter k from text as written in a diagram (given: it was written, not a default). A real
 * parameter is evaluated without names; "" not given is the empty matrix. LB_ERR_MODEL with
 * the evaluator's message in msg when it does not evaluate. */
lb_status lb__runner_param(lb_runner *r, int k, const char *text, int given, char *msg,
                           size_t msg_size);
/* Every parameter still without a value from its default (a required one stays empty). */
lb_status lb__runner_defaults(lb_runner *r, char *msg, size_t msg_size);
/* The index of the parameter called name, or -1. */
int lb__runner_param_index(const lb_runner *r, const char *name);

/* One setup call as the compiler makes it, the answer copied into out (lb__runner_shape_free).
 * prev NULL is the probe: port counts from the descriptor, every width unknown; otherwise the
 * ports and widths of prev. LB_ERROR when the block keeps asking for more ports. */
lb_status lb__runner_setup_call(lb_runner *r, int final, const lb_runner_shape *prev,
                                lb_runner_shape *out);
/* A setup call (final 0: the probe, 0 for a width not known) with n connected inputs of these
 * widths (a variadic block gets n inputs); its answer becomes r->sh. The block's status; its
 * error in r->log. */
lb_status lb__runner_setup(lb_runner *r, int final, int n, const int *widths);
/* Lay the instance out for sh (taken over), as lb__runner_alloc does for r->sh. */
lb_status lb__runner_use_shape(lb_runner *r, lb_runner_shape *sh);
/* Allocate and zero the buffers for r->sh and fill r->b as the engine would (zc_index -1). */
lb_status lb__runner_alloc(lb_runner *r);
/* Free the instance (buffers, the programs init compiled), keeping the parameters and r->sh. */
void lb__runner_release(lb_runner *r);
/* x, z, modes, work and the auxiliary buffer back to zero, as before init. */
void lb__runner_zero(lb_runner *r);
/* init (when the type has one) on the laid-out instance. */
lb_status lb__runner_init(lb_runner *r);
void lb__runner_free(lb_runner *r);

void lb__runner_shape_free(lb_runner_shape *sh);
int lb__runner_shape_equal(const lb_runner_shape *a, const lb_runner_shape *b);

#endif
