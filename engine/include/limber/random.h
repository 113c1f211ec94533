/*
 * Counter-based random numbers: each value is a pure function of a 64-bit key, with no generator
 * state, so what a run draws never depends on what was drawn before it or in another thread.
 * The engine's noise sources (lb_host.randn: a key from the run's seed, the block's path, the
 * stream and the sample index) and limber mc's --vary draws (a key from the campaign's seed, the
 * run and the parameter's name) are built on these four functions, and nothing else.
 */
#ifndef LIMBER_RANDOM_H
#define LIMBER_RANDOM_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* SplitMix64's output function (Steele, Lea and Flood, OOPSLA 2014): z + 0x9e3779b97f4a7c15,
 * then two xor-shift-multiply rounds. lb_random_mix(0) is the first output of SplitMix64 seeded
 * with 0. Combine keys as lb_random_mix(a ^ lb_random_mix(b)). */
uint64_t lb_random_mix(uint64_t z);
/* FNV-1a (64 bits) of a NUL-terminated string: how names enter a key. */
uint64_t lb_random_hash(const char *s);
/* Uniform in [0, 1), 53 random bits: (lb_random_mix(key ^ 0x5851f42d4c957f2d) >> 11) 2^-53. */
double lb_random_uniform(uint64_t key);
/* Standard normal by Box-Muller: sqrt(-2 ln u1) cos(2 pi u2), u1 = ((lb_random_mix(key) >> 11)
 * + 1) 2^-53 in (0, 1] and u2 = lb_random_uniform(key). */
double lb_random_normal(uint64_t key);

#ifdef __cplusplus
}
#endif

#endif /* LIMBER_RANDOM_H */
