/*
 * Counter-based random numbers (limber/random.h): the one implementation behind the engine's
 * noise sources, the conformance suite's host and limber mc's parameter draws.
 */
#include <math.h>

#include "limber/random.h"

uint64_t lb_random_mix(uint64_t z)
{
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

uint64_t lb_random_hash(const char *s)
{
    uint64_t h = 1469598103934665603ULL;
    for (; *s; s++) {
        h = (h ^ (unsigned char)*s) * 1099511628211ULL;
    }
    return h;
}

double lb_random_uniform(uint64_t key)
{
    return (double)(lb_random_mix(key ^ 0x5851f42d4c957f2dULL) >> 11) * 0x1.0p-53;
}

double lb_random_normal(uint64_t key)
{
    double u1 = ((double)(lb_random_mix(key) >> 11) + 1.0) * 0x1.0p-53;
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * lb_random_uniform(key));
}
