"""The friction fluctuation's random stream in C (random_stream.c) is numpy's default
generator bit for bit: numpy.random.default_rng(seed).uniform(low, high, n)."""
from __future__ import annotations

import ctypes

import numpy as np
import pytest

from hookload_physics import model

SEEDS = [0, 1, 2, 7, 42, 255, 256, 65535, 2**31 - 1, 2**32 - 1, 2**32, 2**32 + 1, 2**48 + 12345, 2**63 + 5,
         2**64 - 1, *range(3, 200, 7), *np.random.default_rng(2024).integers(0, 2**63, 40).tolist()]


@pytest.fixture(scope="module")
def stream():
    library = model.library()
    library.hl_random_seed.restype = None
    library.hl_random_seed.argtypes = [ctypes.c_uint64, ctypes.POINTER(ctypes.c_uint64)]
    library.hl_random_uniform.restype = ctypes.c_double
    library.hl_random_uniform.argtypes = [ctypes.POINTER(ctypes.c_uint64), ctypes.c_double, ctypes.c_double]
    return library


@pytest.mark.parametrize("seed", SEEDS)
def test_seeded_state_is_numpy_s_seed_sequence_and_pcg64(stream, seed):
    generator = (ctypes.c_uint64 * 4)()
    stream.hl_random_seed(seed, generator)
    state = np.random.default_rng(seed).bit_generator.state["state"]
    assert [generator[0] << 64 | generator[1], generator[2] << 64 | generator[3]] == [state["state"], state["inc"]]


@pytest.mark.parametrize("seed", SEEDS)
def test_uniform_draws_are_numpy_s(stream, seed):
    generator = (ctypes.c_uint64 * 4)()
    stream.hl_random_seed(seed, generator)
    reference = np.random.default_rng(seed)
    for low, high, count in ((-0.05, 0.05, 1000), (0.0, 1.0, 500), (-3.5e-7, 2.25, 300)):
        drawn = [stream.hl_random_uniform(generator, low, high) for _ in range(count)]
        assert np.array_equal(np.array(drawn), reference.uniform(low, high, count))
