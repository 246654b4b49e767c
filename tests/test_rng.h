/* Tests: a fixed, platform-independent noise source, xorshift64* and
 * Box-Muller (set rng_state to a non-zero seed first). */
#ifndef IMPACTDEM_TESTS_TEST_RNG_H
#define IMPACTDEM_TESTS_TEST_RNG_H

#include <math.h>
#include <stdint.h>

static uint64_t rng_state;

static double uniform01(void)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return ((rng_state * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}

static double gaussian(void)
{
    double u = uniform01(), v = uniform01();
    if (u < 1e-300)
        u = 1e-300;
    return sqrt(-2 * log(u)) * cos(2 * M_PI * v);
}

#endif
