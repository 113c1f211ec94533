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
/* A NUL-terminated string as a key: FNV-1a's xor-then-multiply step and 64-bit prime, from the
 * offset 1469598103934665603. (FNV's published basis is 14695981039346656037; this one, a digit
 * short, is the engine's since its first noise source, and is kept so that every noise stream
 * and every drawn parameter stays as it was.) */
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
