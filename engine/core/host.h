/*
 * The host services in their own right (host.c), for every lb_host the engine builds: the one a
 * compiled system gives its blocks (lb__host_init) and the conformance suite's.
 */
#ifndef LIMBER_ENGINE_HOST_H
#define LIMBER_ENGINE_HOST_H

#include <stddef.h>
#include <stdint.h>

#include "engine/expr/expr.h"
#include "limber/block.h"

/* lb_host.randn of the block at path in a run with this noise seed: a standard normal that is a
 * pure function of (seed, path, stream, index) (limber/random.h). */
double lb__host_randn(uint64_t seed, const char *path, uint64_t stream, uint64_t index);

/* lb_host.expr_compile's work: parse text and compile it over the variables, names resolved by
 * lookup in scope (both may be NULL: no names beyond the variables). On failure NULL, with the
 * message the host logs ("bad expression '...': ... at offset N") in msg and the status in
 * *status (may be NULL; LB_ERR_NOMEM tells the engine's memory from a bad expression). The
 * constant parts folded at compile time are held to budget (NULL: none): the compile's while a
 * diagram compiles, else lb__expr_budget_one of the limit expr_flops. */
lb_expr_prog *lb__host_expr_compile(const lb_allocator *alloc, const char *text,
                                    const char *const *vars, const int *widths, int n_vars,
                                    lb_expr_lookup lookup, void *scope, lb_expr_budget *budget,
                                    char *msg, size_t msg_size, lb_status *status);

/* lb_host.resolve_path's work: name relative to the folder of the file from (NULL or without
 * a folder: name as it is), into buf; NULL when it does not fit. */
const char *lb__host_resolve_path(const char *from, const char *name, char *buf, size_t size);

/* lb_host.expr_eval. */
double lb__host_expr_eval(const lb_expr_fn *fn, double t, const double *vars);

#endif
