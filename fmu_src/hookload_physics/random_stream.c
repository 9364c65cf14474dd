/*
 * numpy's default random generator in C (see random_stream.h): SeedSequence (O'Neill's
 * seed_seq hash, numpy/random/bit_generator.pyx) turns the seed into the initial state of a
 * PCG64 generator (O'Neill 2014, "PCG: A Family of Simple Fast Space-Efficient Statistically
 * Good Algorithms for Random Number Generation", the 128-bit LCG with the XSL-RR output;
 * numpy/random/src/pcg64/pcg64.h), whose 64-bit outputs make doubles as numpy's
 * next_double does.
 */
#include "random_stream.h"

/* SeedSequence's constants (numpy/random/bit_generator.pyx). */
enum { POOL_SIZE = 4 };
static const uint32_t INIT_A = 0x43b0d7e5u, MULT_A = 0x931e8875u, INIT_B = 0x8b51f9ddu, MULT_B = 0x58f38dedu;
static const uint32_t MIX_MULT_L = 0xca01f9ddu, MIX_MULT_R = 0x4973f715u;
static const unsigned XSHIFT = 16;

/* PCG64's default multiplier, 47026247687942121848144207491837523525. */
static const uint64_t MULTIPLIER_HIGH = 2549297995355413924ull, MULTIPLIER_LOW = 4865540595714422341ull;

typedef unsigned __int128 u128;

static uint32_t hashmix(uint32_t value, uint32_t *hash_const)
{
    value ^= *hash_const;
    *hash_const *= MULT_A;
    value *= *hash_const;
    value ^= value >> XSHIFT;
    return value;
}

static uint32_t mix(uint32_t x, uint32_t y)
{
    uint32_t result = MIX_MULT_L * x - MIX_MULT_R * y;
    result ^= result >> XSHIFT;
    return result;
}

/* SeedSequence(seed).generate_state(4, numpy.uint64): the seed as 32-bit words (least
 * significant first; one word 0 for seed 0) mixed into a pool of four words, then eight
 * words drawn from the pool, paired little-endian into four 64-bit words. */
static void seed_sequence_state(uint64_t seed, uint64_t state[4])
{
    uint32_t entropy[2];
    int entropy_count = 0;
    do {
        entropy[entropy_count++] = (uint32_t)seed;
        seed >>= 32;
    } while (seed > 0);
    uint32_t pool[POOL_SIZE];
    uint32_t hash_const = INIT_A;
    for (int i = 0; i < POOL_SIZE; i++) {
        pool[i] = hashmix(i < entropy_count ? entropy[i] : 0u, &hash_const);
    }
    for (int source = 0; source < POOL_SIZE; source++) {
        for (int target = 0; target < POOL_SIZE; target++) {
            if (source != target) {
                pool[target] = mix(pool[target], hashmix(pool[source], &hash_const));
            }
        }
    }
    uint32_t words[8];
    hash_const = INIT_B;
    for (int i = 0; i < 8; i++) {
        uint32_t value = pool[i % POOL_SIZE];
        value ^= hash_const;
        hash_const *= MULT_B;
        value *= hash_const;
        value ^= value >> XSHIFT;
        words[i] = value;
    }
    for (int i = 0; i < 4; i++) {
        state[i] = (uint64_t)words[2 * i] | (uint64_t)words[2 * i + 1] << 32;
    }
}

static u128 join(uint64_t high, uint64_t low)
{
    return (u128)high << 64 | low;
}

/* The LCG step: state = state * multiplier + increment (mod 2^128). */
static u128 step(u128 state, u128 increment)
{
    return state * join(MULTIPLIER_HIGH, MULTIPLIER_LOW) + increment;
}

static void store(uint64_t generator[HL_GENERATOR_WORDS], u128 state, u128 increment)
{
    generator[0] = (uint64_t)(state >> 64);
    generator[1] = (uint64_t)state;
    generator[2] = (uint64_t)(increment >> 64);
    generator[3] = (uint64_t)increment;
}

void hl_random_seed(uint64_t seed, uint64_t generator[HL_GENERATOR_WORDS])
{
    uint64_t words[4];
    seed_sequence_state(seed, words);
    /* pcg64_set_seed: initial state words 0-1, sequence words 2-3; pcg_setseq_128_srandom_r */
    u128 initial = join(words[0], words[1]);
    u128 increment = join(words[2], words[3]) << 1 | 1u;
    u128 state = step(0, increment);
    state = step(state + initial, increment);
    store(generator, state, increment);
}

uint64_t hl_random_next(uint64_t generator[HL_GENERATOR_WORDS])
{
    u128 increment = join(generator[2], generator[3]);
    u128 state = step(join(generator[0], generator[1]), increment);
    store(generator, state, increment);
    /* XSL-RR: the two halves xor-ed, rotated right by the top six bits */
    uint64_t folded = (uint64_t)(state >> 64) ^ (uint64_t)state;
    unsigned rotation = (unsigned)(state >> 122);
    return (folded >> rotation) | (folded << ((-rotation) & 63u));
}

double hl_random_uniform(uint64_t generator[HL_GENERATOR_WORDS], double low, double high)
{
    double range = high - low;
    return low + range * ((double)(hl_random_next(generator) >> 11) * (1.0 / 9007199254740992.0));
}

/* SplitMix64's output function (Steele, Lea & Flood 2014): a bijective mix of 64 bits. */
static uint64_t splitmix64(uint64_t z)
{
    z += 0x9e3779b97f4a7c15u;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

double hl_random_at(uint64_t seed, int64_t index, double low, double high)
{
    uint64_t bits = splitmix64(splitmix64(seed) ^ (uint64_t)index);
    return low + (high - low) * ((double)(bits >> 11) * (1.0 / 9007199254740992.0));
}
