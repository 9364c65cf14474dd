"""The elements' geometry kept between time steps (``geometry_refresh_distance``, kernel.c
``element_geometry``): at distance 0 the loads are the exact evaluation's bit for bit; at a
distance d each element's geometry is the exact one of the cell of length d its top lies in, and
the hook load stays within a bound of the exact trace (benchmarks/dynamics_kernel.py measures
the error and the speed)."""
from __future__ import annotations

import ctypes

import numpy as np
import pytest

from hookload_physics import HookLoadModel, kernel
from hookload_physics.model import library

# A 300 m string in a well of 3-D minimum curvature arcs (inclination and azimuth both turning).
PARAMETERS = dict(
    pipe_length=280.0, pipe_od=0.127, pipe_id=0.1086, pipe_linear_mass=30.0, bha_length=20.0, bha_od=0.1651,
    bha_id=0.0714, bha_linear_mass=200.0, element_count=30, bha_element_count=2, hole_diameter=0.2159,
    hole_length=320.0, survey="0, 0, 0; 60, 5, 20; 150, 35, 60; 240, 60, 110; 320, 70, 130", annulus_sections="",
    annulus_filled=True, mud_density=1200.0, mud_viscosity=0.01, top_spring_enabled=False, initial_equilibrium=True,
    mu_static_pipe=0.3, mu_kinetic_pipe=0.25, mu_static_bha=0.3, mu_kinetic_bha=0.25, mu_static_outside=0.3,
    mu_kinetic_outside=0.25, number_of_lines=1)
# The largest hook-load difference from the exact trace at a 0.1 m refresh distance over 1.5 s of
# pulling at 0.5 m/s: 23.4 N measured (of 187 kN; 1.4 N at 1 cm, 102 N at 0.3 m), the bound about
# three times that.
BOUND_AT_10_CM = 70.0   # N


def _cached_loads(model, displacement, cache):
    """The loads at ``displacement`` as the time steps take them, from ``cache``, and exactly."""
    lib = library()
    lib.hl_element_loads_cached.restype = None
    lib.hl_element_loads_cached.argtypes = [ctypes.c_void_p, *lib.hl_element_loads.argtypes[1:],
                                            ctypes.POINTER(ctypes.c_double)]
    config = lib.hl_model_config(model.c_model)
    n = displacement.size
    arrays = {name: np.zeros(n) for name in kernel.LOAD_NAMES}
    loads = kernel._Loads(**{name: kernel._doubles(array) for name, array in arrays.items()})
    zeros, inner = np.zeros(n), np.zeros(n)
    displacement = np.ascontiguousarray(displacement, dtype=float)
    lib.hl_element_loads_cached(config, kernel._doubles(displacement), kernel._doubles(zeros), 0.0, 0.0,
                                kernel._doubles(zeros), ctypes.byref(loads), kernel._doubles(inner),
                                kernel._doubles(cache))
    return arrays, kernel.element_loads(config, n, displacement, zeros, 0.0, 0.0, zeros)


def _cache(n: int) -> np.ndarray:
    lib = library()
    lib.hl_geometry_cache_size.restype = ctypes.c_size_t
    lib.hl_geometry_cache_size.argtypes = [ctypes.c_int]
    return np.zeros(lib.hl_geometry_cache_size(n))


def _moves(n: int) -> list[np.ndarray]:
    """Displacements of a string pulled a few millimetres at a time, some elements held, and
    back to where it was."""
    rng = np.random.default_rng(3)
    x, moves = np.zeros(n), []
    for _ in range(12):
        x = x + rng.uniform(0.0, 0.004, n) * (rng.random(n) < 0.7)
        moves.append(x.copy())
    return moves + moves[3:6]


def test_at_distance_zero_the_kept_geometry_is_the_exact_evaluation_bit_for_bit():
    model = HookLoadModel(PARAMETERS)
    n = model.state.displacement.size
    cache = _cache(n)
    for x in _moves(n):
        cached, exact = _cached_loads(model, x, cache)
        for name in kernel.LOAD_NAMES:
            if name != "inclination":   # the steps ask for none
                assert np.array_equal(cached[name], getattr(exact, name)), name


def test_at_a_distance_each_element_has_the_exact_geometry_of_its_cell():
    distance = 0.1
    model = HookLoadModel({**PARAMETERS, "geometry_refresh_distance": distance})
    n = model.state.displacement.size
    config = library().hl_model_config(model.c_model)
    cache = _cache(n)
    for x in _moves(n)[:4] + [np.full(n, 0.26)]:
        cached, exact = _cached_loads(model, x, cache)
        centre = (np.floor(exact.top / distance) + 0.5) * distance   # the top of each element's cell's centre
        snapped = kernel.element_loads(config, n, x + exact.top - centre, np.zeros(n), 0.0, 0.0, np.zeros(n))
        for name in ("sin_inclination", "inclination_change", "azimuth_change"):
            assert np.array_equal(cached[name], getattr(snapped, name)), name
        assert not np.array_equal(cached["sin_inclination"], exact.sin_inclination)


def _pull(distance: float) -> np.ndarray:
    model = HookLoadModel({**PARAMETERS, "geometry_refresh_distance": distance})
    loads = []
    for _ in range(30):
        model.advance(0.05, 0.5, 0.0, 0.0)
        loads.append(model.outputs()["hook_load"])
    return np.array(loads)


@pytest.mark.parametrize("distance", [0.0, 0.1])
def test_the_hook_load_at_a_refresh_distance_stays_near_the_exact_trace(distance):
    difference = np.max(np.abs(_pull(distance) - _pull(0.0)))
    assert difference <= (0.0 if distance == 0.0 else BOUND_AT_10_CM), difference
