/*
 * The block conformance suite: one set of checks run over any lb_block_type, built-in or plugin
 * (tests/test_conformance.c runs it over every built-in type, `limber test-block` over a
 * plugin's). It needs no diagram: it evaluates the parameters (defaults, the caller's values or
 * the type's "lb.example" extension), calls setup as the compiler would (a probe with unknown
 * widths, then final calls with every input of width 1 unless the block asks for another) and
 * drives the run-time callbacks on engine-style buffers it owns. It runs on the engine's own
 * single-block runner and host services: expressions compile with the engine's compiler (no
 * names beyond the block's variables), and randn is the engine's noise for a block at path
 * "conformance" with the default seed 1.
 *
 * Checks (each failure is one reported line "FAIL <type>: <check>: <what>"):
 *  descriptor   struct_size and ABI major, a valid name (namespaced "ns.Type" with plugin set),
 *               a doc string, setup present, port and parameter declarations well formed and
 *               unique, every real default parses and evaluates to finite values;
 *  setup        succeeds with the parameters, gives consistent counts and widths, derivatives /
 *               zero_crossings present when states / surfaces are declared, a valid sample time,
 *               and the same answer when called again (setup is called several times);
 *  lifecycle    terminate on a zeroed instance (init failed before doing anything), init while
 *               the host refuses to compile expressions followed by terminate (terminate after a
 *               failed init), then init with a working host returns LB_OK;
 *  purity       output, derivatives and zero_crossings called twice on the same state give
 *               identical results and leave x, z, mode and work byte for byte untouched;
 *  feedthrough  an output declared independent of an input does not change when that input
 *               changes;
 *  allocation   output, derivatives, zero_crossings, update and the Jacobian make no
 *               allocation through the host (aux_resize, expr_compile; a direct malloc is not
 *               seen unless the caller's alloc_count sees it);
 *  finite       every output, derivative and zero-crossing value written is finite;
 *  extensions   extension() returns NULL for an unknown name; an "lb.jacobian" extension
 *               agrees with central differences.
 * Nothing here is global; lb_conformance_run is re-entrant.
 */
#ifndef LIMBER_CONFORMANCE_H
#define LIMBER_CONFORMANCE_H

#include "limber/block.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct lb_conformance_options {
    size_t struct_size;
    /* 1: the plugin rules apply (type names must be "namespace.Type"). */
    int plugin;
    /* Parameter values instead of the defaults: n_params pairs, params[2k] the name and
     * params[2k+1] the value as written in a diagram. Names the type does not have fail. */
    const char *const *params;
    int n_params;
    /* Optional: allocations the suite cannot see, made so far (any monotonic count, e.g. a
     * sanitizer's allocation hook counting the process), added to the allocations through the
     * host that the suite always counts. NULL: the host's alone. */
    unsigned long (*alloc_count)(void *user);
    void *alloc_user;
    /* Where findings go, one line each without the newline; NULL: standard error. */
    void (*report)(void *user, const char *line);
    void *report_user;
    /* 1: also a summary line per check category ("ok <type>: <check>: N checks, 0 failed"). */
    int verbose;
} lb_conformance_options;

typedef struct lb_conformance_result {
    int checks;   /* checks made */
    int failures; /* checks failed */
    int skipped;  /* checks that could not be made (the reason is reported) */
} lb_conformance_result;

/* Defaults: not a plugin, no parameter values, no extra allocation counter, report to stderr. */
void lb_conformance_options_init(lb_conformance_options *o);

/* Run the suite on t. opts may be NULL (the defaults); res may be NULL. Returns LB_OK when no
 * check failed, LB_ERROR when one did, LB_ERR_NOMEM when the suite itself ran out of memory. */
lb_status lb_conformance_run(const lb_block_type *t, const lb_conformance_options *opts,
                             lb_conformance_result *res);

#ifdef __cplusplus
}
#endif

#endif /* LIMBER_CONFORMANCE_H */
