/* Internal: a small, fast, reproducible PRNG (xoshiro256**, seeded through
 * splitmix64), so a seed names a bed bit for bit on every platform. */
#ifndef IMPACTDEM_SRC_RNG_H
#define IMPACTDEM_SRC_RNG_H

#include <stdint.h>

typedef struct idm_rng {
    uint64_t s[4];
} idm_rng;

static inline uint64_t idm__splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static inline void idm_rng_seed(idm_rng *r, uint64_t seed)
{
    for (int i = 0; i < 4; i++)
        r->s[i] = idm__splitmix64(&seed);
}

static inline uint64_t idm__rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

static inline uint64_t idm_rng_next(idm_rng *r)
{
    uint64_t *s = r->s;
    const uint64_t result = idm__rotl(s[1] * 5, 7) * 9;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = idm__rotl(s[3], 45);
    return result;
}

/* Uniform in [0, 1). */
static inline double idm_rng_uniform(idm_rng *r)
{
    return (double)(idm_rng_next(r) >> 11) * 0x1.0p-53;
}

static inline double idm_rng_range(idm_rng *r, double lo, double hi)
{
    return lo + (hi - lo) * idm_rng_uniform(r);
}

#endif
