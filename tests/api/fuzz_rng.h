/* The fuzzers' random numbers (tests/api/fuzz_api.c, fuzz_est.c): xorshift64, seeded by the
 * caller through rng_state. */
#ifndef FUZZ_RNG_H
#define FUZZ_RNG_H

static unsigned long long rng_state;

static unsigned rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (unsigned)(rng_state >> 32);
}

static int chance(unsigned percent) { return rnd() % 100u < percent; }

#endif
