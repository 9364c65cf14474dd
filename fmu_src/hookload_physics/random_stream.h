/*
 * The friction fluctuation's random stream (random_stream.c): numpy's default generator,
 * numpy.random.default_rng(seed), reproduced bit for bit so that a run draws the same numbers
 * whichever build computes it.  A generator is four 64-bit words: the PCG64 state (high, low)
 * and increment (high, low).  The rough wall's fluctuation is a draw per place instead
 * (hl_random_at), which needs no stream.
 */
#ifndef HOOKLOAD_RANDOM_STREAM_H
#define HOOKLOAD_RANDOM_STREAM_H

#include <stdint.h>

enum { HL_GENERATOR_WORDS = 4 };

/* The generator of numpy.random.default_rng(seed), seed >= 0. */
void hl_random_seed(uint64_t seed, uint64_t generator[HL_GENERATOR_WORDS]);

/* The next 64 random bits (numpy PCG64.random_raw). */
uint64_t hl_random_next(uint64_t generator[HL_GENERATOR_WORDS]);

/* One draw of numpy Generator.uniform(low, high): low + (high - low) u, u in [0, 1). */
double hl_random_uniform(uint64_t generator[HL_GENERATOR_WORDS], double low, double high);

/* A draw low + (high - low) u, u in [0, 1), that depends on the seed and an index alone (the
 * index of a length of hole): the SplitMix64 output function (Steele, Lea & Flood 2014, OOPSLA)
 * of the seed's and the index's mixed bits. */
double hl_random_at(uint64_t seed, int64_t index, double low, double high);

#endif
