"""The compiled part of the model: element forces and time stepping (``kernel.c``).

Nothing is compiled or loaded when this module is imported.  :func:`library` loads the library
the first time the model needs it: the one the package ships, built with the wheel, or where
the sources have changed since (an editable checkout), the one compiled from them on first use
(see :mod:`hookload_physics.libraries`).  An FMU ships the library already built.  The library
holds the model's set-up too (``SETUP_SOURCES``, see model.py), which makes each model's
configuration; :class:`Config` and ``_Loads`` mirror the C structures, checked against their
own tables (``hl_config_layout``, ``hl_loads_layout``) before first use.
"""
from __future__ import annotations

import ctypes
import functools
import itertools
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .libraries import KernelError, compiled_library, sources

# kernel.c, and the set-up, stepping and outputs of the model with the well's tables, the
# friction fluctuation's random stream and their messages, in the kernel's library.
SOURCE, SETUP_SOURCES = sources("kernel")[0], sources("kernel")[1:]

_double_p = ctypes.POINTER(ctypes.c_double)
_byte_p = ctypes.POINTER(ctypes.c_uint8)
_int_p = ctypes.POINTER(ctypes.c_int32)


class Config(ctypes.Structure):
    """Mirror of ``Config`` in kernel.c (field order and types must match)."""

    _fields_ = [
        ("n", ctypes.c_int32), ("mass", _double_p), ("length", _double_p), ("top0", _double_p),
        ("od", _double_p), ("string_area", _double_p), ("spring", _double_p), ("spring_offset", _double_p),
        ("mu_static_in", _double_p), ("mu_kinetic_in", _double_p), ("is_bha", _byte_p), ("shoulder", ctypes.c_int32),
        ("mu_static_outside", ctypes.c_double), ("mu_kinetic_outside", ctypes.c_double),
        ("gravity", ctypes.c_double), ("mud_ratio", ctypes.c_double), ("hole_length", ctypes.c_double),
        ("survey_count", ctypes.c_int32), ("survey_md", _double_p), ("survey_inclination", _double_p),
        ("survey_azimuth", _double_p),
        ("segment_count", ctypes.c_int32), ("segment_top", _double_p), ("segment_bottom", _double_p),
        ("segment_diameter", _double_p), ("segment_scale", _double_p), ("segment_friction_per_speed", _double_p),
        ("hole_area", _double_p),
        ("gap_area", _double_p), ("prepared", _double_p),
        ("restriction_count", ctypes.c_int32), ("restriction_md", _double_p), ("restriction_length", _double_p),
        ("restriction_static", _double_p), ("restriction_kinetic", _double_p), ("restriction_part", _int_p),
        ("restriction_min_od", _double_p),
        ("annulus_filled", ctypes.c_int32), ("mud_density", ctypes.c_double), ("mud_viscosity", ctypes.c_double),
        ("annulus_eccentricity", ctypes.c_double), ("drag_model", ctypes.c_int32),
        ("top_spring_enabled", ctypes.c_int32), ("top_spring", ctypes.c_double), ("top_damping", ctypes.c_double),
        ("top_offset", ctypes.c_double), ("theta", ctypes.c_double), ("geometry_refresh", ctypes.c_double),
    ]


LOAD_NAMES = ("top", "bottom", "inside", "inclination", "inclination_change", "azimuth_change", "weight",
              "axial_weight", "tension", "normal", "mu_static", "mu_kinetic", "restriction_static", "restriction_kinetic",
              "drag", "pressure", "damping", "flow_gain", "mu_viscous", "sin_inclination")


class _Loads(ctypes.Structure):
    _fields_ = [(name, _double_p) for name in LOAD_NAMES]


@dataclass(frozen=True)
class ElementLoads:
    """Every element's loads at one state (see ``hl_element_loads`` in kernel.c): MD of top and
    bottom (m), fraction in the hole, inclination (rad) with its sine and its change across the element (rad),
    buoyed weight and its component along the hole, mean tension and normal force (N),
    friction coefficients, restriction forces (N), mud drag and pressure force toward the exit
    (N), their damping (N s/m) and their gain per unit pump flow rate (N s/m^3), and the viscous
    friction coefficient mu_v (s/m): a sliding element's kinetic friction is (mu_k + mu_v |v|) F_n."""

    top: np.ndarray
    bottom: np.ndarray
    inside: np.ndarray
    inclination: np.ndarray
    inclination_change: np.ndarray
    azimuth_change: np.ndarray
    weight: np.ndarray
    axial_weight: np.ndarray
    tension: np.ndarray
    normal: np.ndarray
    mu_static: np.ndarray
    mu_kinetic: np.ndarray
    restriction_static: np.ndarray
    restriction_kinetic: np.ndarray
    drag: np.ndarray
    pressure: np.ndarray
    damping: np.ndarray
    flow_gain: np.ndarray
    mu_viscous: np.ndarray
    sin_inclination: np.ndarray


def library_path() -> Path:
    """The compiled kernel for this source, with the model's set-up linked in (see
    :func:`compiled_library`)."""
    return compiled_library(SOURCE, *SETUP_SOURCES)


class FieldLayout(ctypes.Structure):
    """Mirror of ``hl_field_layout`` (layout.h): one entry of a structure's layout table."""

    _fields_ = [("name", ctypes.c_char_p), ("offset", ctypes.c_size_t), ("size", ctypes.c_size_t)]


def _describe(field: tuple[str, int, int] | None) -> str:
    return "no such field" if field is None else f"'{field[0]}' at offset {field[1]}, {field[2]} bytes"


def check_layout(structure: type[ctypes.Structure], layout, source: Path = SOURCE) -> None:
    """Raise :class:`KernelError` unless the ctypes ``structure`` has the fields, offsets and size
    of the C structure of ``source`` whose layout table (a pointer to ``FieldLayout`` entries) is
    given; the message names the first field that differs."""
    c_fields = []
    for index in itertools.count():
        entry = layout[index]
        if entry.name is None:
            c_size = entry.offset
            break
        c_fields.append((entry.name.decode(), entry.offset, entry.size))
    mirror = [(name, getattr(structure, name).offset, getattr(structure, name).size)
              for name, _ in structure._fields_]
    for position, (in_c, in_python) in enumerate(itertools.zip_longest(c_fields, mirror)):
        if in_c != in_python:
            name = (in_c or in_python)[0]
            raise KernelError(f"{structure.__name__} does not match its C structure in "
                              f"{source.name} at field {position} ('{name}'): {source.name} has {_describe(in_c)}, "
                              f"the ctypes mirror {_describe(in_python)}")
    if ctypes.sizeof(structure) != c_size:
        raise KernelError(f"{structure.__name__} is {ctypes.sizeof(structure)} bytes, "
                          f"its C structure in {source.name} {c_size}")


@functools.cache
def library() -> ctypes.CDLL:
    """The compiled kernel, built (see :func:`library_path`), loaded and checked on first use."""
    if not sys.platform.startswith("linux") and not sys.platform == "darwin":
        raise KernelError(f"the compiled kernel is built with cc on Linux and macOS; this is {sys.platform}")
    loaded = ctypes.CDLL(str(library_path()))
    for symbol, structure in (("hl_config_layout", Config), ("hl_loads_layout", _Loads)):
        layout = getattr(loaded, symbol)
        layout.restype = ctypes.POINTER(FieldLayout)
        layout.argtypes = []
        check_layout(structure, layout())
    loaded.hl_element_loads.restype = None
    loaded.hl_element_loads.argtypes = [ctypes.c_void_p, _double_p, _double_p, ctypes.c_double,
                                        ctypes.c_double, _double_p, ctypes.POINTER(_Loads), _double_p]
    loaded.hl_normal_force.restype = ctypes.c_double
    loaded.hl_normal_force.argtypes = [ctypes.c_double] * 5
    loaded.hl_normal_force_slope.restype = ctypes.c_double
    loaded.hl_normal_force_slope.argtypes = [ctypes.c_double] * 5
    loaded.hl_laminar_annulus_friction_number.restype = ctypes.c_double
    loaded.hl_laminar_annulus_friction_number.argtypes = [ctypes.c_double]
    loaded.hl_eccentric_laminar_factor.restype = ctypes.c_double
    loaded.hl_eccentric_laminar_factor.argtypes = [ctypes.c_double]
    loaded.hl_eccentric_turbulent_factor.restype = ctypes.c_double
    loaded.hl_eccentric_turbulent_factor.argtypes = [ctypes.c_double, ctypes.c_double]
    loaded.hl_solve_friction_step.restype = ctypes.c_int
    loaded.hl_solve_friction_step.argtypes = [ctypes.c_int, _double_p, _double_p, _double_p, _double_p, _byte_p,
                                              _double_p, _double_p, _double_p, _double_p]
    loaded.hl_solve_tridiagonal.restype = None
    loaded.hl_solve_tridiagonal.argtypes = [ctypes.c_int, _double_p, _double_p, _double_p, _double_p, _double_p,
                                            _double_p]
    loaded.hl_friction_work_size.restype = ctypes.c_size_t
    loaded.hl_friction_work_size.argtypes = [ctypes.c_int]
    return loaded


def _doubles(array: np.ndarray):
    return array.ctypes.data_as(_double_p)


def _bytes(array: np.ndarray):
    return array.ctypes.data_as(_byte_p)


def _contiguous(values) -> np.ndarray:
    return np.ascontiguousarray(values, dtype=float)


def element_loads(config: int, count: int, displacement, velocity, hook_position: float, pump_flow_rate: float,
                  noise) -> ElementLoads:
    """Every element's loads at this state (see :class:`ElementLoads`) in the configuration at
    address ``config`` of ``count`` elements."""
    arrays = {name: np.zeros(count) for name in LOAD_NAMES}
    loads = _Loads(**{name: _doubles(array) for name, array in arrays.items()})
    displacement, velocity, noise = _contiguous(displacement), _contiguous(velocity), _contiguous(noise)
    inner = np.zeros(max(count - 1, 1))
    library().hl_element_loads(config, _doubles(displacement), _doubles(velocity), float(hook_position),
                               float(pump_flow_rate), _doubles(noise), ctypes.byref(loads), _doubles(inner))
    return ElementLoads(**arrays)


def normal_force(weight, inclination, inclination_change, azimuth_change, tension):
    """Soft-string normal force (thesis eq. 12, ``hl_normal_force`` in kernel.c), N, element-wise."""
    return np.vectorize(library().hl_normal_force, otypes=[float])(
        weight, inclination, inclination_change, azimuth_change, tension)


def normal_force_slope(weight, inclination, inclination_change, azimuth_change, tension):
    """dF_n/dT of the soft-string normal force (thesis eq. 12, ``hl_normal_force_slope`` in
    kernel.c), dimensionless, element-wise; zero in a straight hole."""
    return np.vectorize(library().hl_normal_force_slope, otypes=[float])(
        weight, inclination, inclination_change, azimuth_change, tension)


def laminar_annulus_friction_number(radius_ratio):
    """f Re of laminar flow in a concentric annulus (``hl_laminar_annulus_friction_number``)."""
    return np.vectorize(library().hl_laminar_annulus_friction_number, otypes=[float])(radius_ratio)


def eccentric_laminar_factor(eccentricity):
    """Laminar pressure drop of the eccentric annulus over the concentric one,
    1 / (1 + 1.5 e^2) (``hl_eccentric_laminar_factor``)."""
    return np.vectorize(library().hl_eccentric_laminar_factor, otypes=[float])(eccentricity)


def eccentric_turbulent_factor(eccentricity, radius_ratio):
    """Turbulent pressure drop of the eccentric annulus over the concentric one (Haciislamoglu &
    Cartalos 1994 for n = 1, ``hl_eccentric_turbulent_factor``)."""
    return np.vectorize(library().hl_eccentric_turbulent_factor, otypes=[float])(eccentricity, radius_ratio)


def solve_friction_step(off_diagonal, diagonal, rhs, impulse_bound, at_rest, velocity):
    """The friction problem of one step (``hl_solve_friction_step``): v with A v = rhs + p,
    |p_i| <= b_i, p_i = -b_i sign(v_i) where v_i != 0.  Returns v and the impulse p (N s)."""
    n = len(diagonal)
    arrays = [_contiguous(a) for a in (off_diagonal, diagonal, rhs, impulse_bound, velocity)]
    off, diag, b, bound, v0 = arrays
    if n == 1:
        off = np.zeros(1)
    rest = np.ascontiguousarray(at_rest, dtype=np.uint8)
    v, impulse = np.zeros(n), np.zeros(n)
    work = np.zeros(library().hl_friction_work_size(n))
    library().hl_solve_friction_step(n, _doubles(off), _doubles(diag), _doubles(b), _doubles(bound), _bytes(rest),
                                     _doubles(v0), _doubles(v), _doubles(impulse), _doubles(work))
    return v, impulse


def solve_tridiagonal(lower, diagonal, upper, rhs) -> np.ndarray:
    """Solve T x = rhs, T tridiagonal (Thomas algorithm, ``hl_solve_tridiagonal``)."""
    n = len(diagonal)
    lower, diagonal, upper, rhs = (_contiguous(a) for a in (lower, diagonal, upper, rhs))
    if n == 1:
        lower = upper = np.zeros(1)
    x, work = np.zeros(n), np.zeros(n)
    library().hl_solve_tridiagonal(n, _doubles(lower), _doubles(diagonal), _doubles(upper), _doubles(rhs),
                                   _doubles(x), _doubles(work))
    return x
