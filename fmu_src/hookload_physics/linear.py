"""The string dynamics linearised about steady sliding at the block velocity.

At steady sliding every element moves at the block velocity V and carries its kinetic
friction: the force balance of each element (thesis eqs. 29-32) gives the tension profile,
solved from the bit upward.  For a small perturbation about that state, with every element
still sliding in the direction of V,

    M dv/dt = -(K + G) y - (C_mud + C_top + C_f) v + c_top e_0 V_b + b_q q,    dy/dt = v - 1 V_b,

where y is each element's displacement relative to the hook (m), v its velocity (m/s), V_b
the block velocity and q the pump flow rate (small-signal parts), M the element masses (kg),
K the chain stiffness with the top spring on element 0 (N/m), C_top the top spring's
damping and C_mud the mud damping d(-F)/dv of :meth:`HookLoadModel.element_loads` at V
(N s/m), and b_q the mud force per unit flow rate (N s/m^3): the kernel's mud forces, so with
its annulus eccentricity and drag model (thesis eq. 9 or wall shear).  Kinetic friction is
(mu_k + mu_v abs(V)) F_n, Coulomb plus viscous friction (Armstrong-Helouvry 1991; mu_v = mu_k beta
of the BHA in an annulus section of friction per speed beta, s/m, see kernel.c
hl_element_loads): its viscous part gives the friction damping C_f = diag(mu_v F_n) (N s/m);
its Coulomb part is constant where the normal force does not depend on tension (a straight
hole, eq. 6) and drops out; in a curved hole F_n depends on the tension (eq. 12) and its
derivative enters G = sign(V) diag((mu_k + mu_v abs(V)) dF_n/dT) T(y), T(y) the mean tension
change over each element.
Displacements relative to the hook remove the hook's own integrator, so the state matrix
has no eigenvalue at zero.

The stick state does not enter: every element is sliding at the operating point and stays
so while its perturbed velocity keeps the sign of V.  Once an element stops, static friction
holds it and the linear model no longer applies.  Geometry (inclination, immersed fraction,
annulus sections, friction scale) is frozen at the operating point's position.

This module needs numpy only; :meth:`LinearString.state_space` imports python-control.
"""
from __future__ import annotations

import ctypes
import functools
import math
import threading
from dataclasses import astuple, dataclass, replace

import numpy as np

from fmu_base import ParameterError, check_parameter

from . import drawworks
from .drill_string import DrillString, Section, SectionMirror
from .kernel import SETUP_SOURCES, ElementLoads, FieldLayout, check_layout, normal_force, normal_force_slope
from .model import HookLoadModel
from .model import library as model_library
from .parameters import VARIABLES


class OperatingPointError(ValueError):
    """The string has no steady sliding state at the requested block velocity and flow."""


@dataclass(frozen=True)
class SlidingState:
    """Steady sliding at the block velocity: the operating point of the linear model.

    ``displacement`` (m, toward the exit) and ``hook_position`` (m) place the string and the
    hook; ``tension`` is the axial force at the top of each element (N, element 0: the hook
    connection); ``friction`` the kinetic friction and ``fluid_force`` the mud drag plus
    pressure force on each element (N, toward the exit); ``hook_load`` the FMU's output (N);
    ``geometry_passes`` how many evaluations of the element loads the solution took (the
    displacements settle against the well's geometry, see :func:`steady_sliding`).
    """

    block_velocity: float
    pump_flow_rate: float
    displacement: np.ndarray
    hook_position: float
    tension: np.ndarray
    friction: np.ndarray
    fluid_force: np.ndarray
    hook_load: float
    geometry_passes: int = 0

    @property
    def string_top_force(self) -> float:
        """Force between hook and string top, N."""
        return float(self.tension[0])


@dataclass(frozen=True)
class LinearString:
    """The small-signal model dz/dt = A z + B u, w = C z + D u about a :class:`SlidingState`.

    States are the N element displacements relative to the hook (m) and then the N element
    velocities (m/s); inputs and outputs are named in ``input_names`` and ``output_names``.
    ``mass`` (kg), ``stiffness`` K + G (N/m), ``top_damping``, ``mud_damping`` and
    ``friction_damping`` (the viscous friction, N s/m) are
    the second-order matrices the state matrix is made of, ``top_spring`` k_top (N/m); ``parameters`` the model's
    complete parameter set.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    mass: np.ndarray
    stiffness: np.ndarray
    top_spring: float
    top_damping: np.ndarray
    mud_damping: np.ndarray
    friction_damping: np.ndarray
    operating_point: SlidingState
    is_bha: np.ndarray
    element_top_md: np.ndarray
    element_length: np.ndarray
    parameters: dict

    @property
    def element_count(self) -> int:
        return self.mass.shape[0]

    def state_space(self):
        """The model as a ``control.StateSpace`` with named states, inputs and outputs."""
        import control

        return control.ss(self.A, self.B, self.C, self.D, states=list(self.state_names),
                          inputs=list(self.input_names), outputs=list(self.output_names),
                          name="drill_string")


def check_parameters(parameters: dict) -> None:
    """Raise :class:`ParameterError` for a parameter outside the range the FMU accepts."""
    variables = {v.name: v for v in VARIABLES if v.causality == "parameter"}
    for name, value in parameters.items():
        if name in variables:
            check_parameter(variables[name], value)


def steady_sliding(model: HookLoadModel, block_velocity: float, pump_flow_rate: float = 0.0,
                   string_travel: float = 0.0) -> SlidingState:
    """Steady sliding of every element at ``block_velocity`` (m/s) with ``pump_flow_rate``
    (m^3/s), the string top ``string_travel`` (m) above its initial position.

    Element i balances T_i - T_(i+1) - w_i cos(theta_i) + F_fluid,i - sign(V) ((mu_k + mu_v abs(V))
    F_n(T) + F_r) = 0 (thesis eqs. 29-32 at zero acceleration), solved from the bit up in one pass,
    the tension T_i at its top in closed form (the root of a quadratic; Newton's method in a bend so
    tight that the balance has more roots); the geometry is re-evaluated at the resulting
    displacements until they move by at most 1e-8 (1 m + the string's length), 26 um on a 2.6 km
    string, which takes two passes on the field's trips (``geometry_passes``; a bound of 1e-12
    takes three, and moves their hook loads by at most 3e-9 of themselves, 5 mN).  The solution is C
    (``hl_model_steady_sliding`` in model.c, on the element loads of kernel.c that the time
    stepping uses).  Raises
    :class:`OperatingPointError` if V = 0 or the tension-only top spring would have to push.
    """
    library = _steady_library()
    n = model.string.count
    profiles = np.empty((4, n))
    result = _SteadyResult()
    address = profiles.ctypes.data
    library.hl_model_steady_sliding(model.c_model, block_velocity, pump_flow_rate, string_travel,
                                    model.friction_noise_address(), None, address, address + 8 * n,
                                    address + 16 * n, address + 24 * n, ctypes.byref(result), _work(library, n))
    if result.status != _STEADY_OK:
        raise OperatingPointError(_steady_problem(result, block_velocity, pump_flow_rate, string_travel))
    displacement, tension, friction, fluid = profiles
    return SlidingState(float(block_velocity), float(pump_flow_rate), displacement, result.hook_position,
                        tension, friction, fluid, result.hook_load, result.passes)


def _broadcast_friction_scale(shape: tuple, friction_scale, segments: int) -> tuple[tuple, np.ndarray | None]:
    """The operating points' ``shape`` broadcast with that of ``friction_scale`` (shape (...,
    segments), one scale per annulus segment), and the scales as one contiguous array of
    (*shape, segments), or None where none are given; raises ValueError for another last axis."""
    if friction_scale is None:
        return shape, None
    friction_scale = np.asarray(friction_scale, dtype=float)
    if friction_scale.ndim == 0 or friction_scale.shape[-1] != segments:
        raise ValueError(f"friction_scale of shape {friction_scale.shape}: accepted (..., {segments}), one "
                         f"scale per annulus segment of the model")
    shape = np.broadcast_shapes(shape, friction_scale.shape[:-1])
    return shape, np.ascontiguousarray(np.broadcast_to(friction_scale, (*shape, segments)))


def steady_hook_loads(model: HookLoadModel, block_velocity, pump_flow_rate=0.0, string_travel=0.0,
                      friction_scale=None, strict: bool = True) -> np.ndarray:
    """The hook load (N) of :func:`steady_sliding` for many operating points of one model in one
    call into C (``hl_model_steady_hook_loads``): a broomstick of block velocities (m/s), pump flow
    rates (m^3/s), string travels (m) and friction scales, numbers or arrays broadcast together.

    ``friction_scale``, if given, replaces the friction scales of the model's annulus segments
    (:attr:`HookLoadModel.annulus_friction_scale`, one per segment of ``annulus_top`` ..
    ``annulus_bottom``): shape (..., segments).  With ``strict`` an operating point without a
    steady sliding state raises :class:`OperatingPointError` (naming it), else its hook load is NaN.
    A bit depth is a string of its own length, so another model.
    """
    library = _steady_library()
    inputs = [np.asarray(value, dtype=float) for value in (block_velocity, pump_flow_rate, string_travel)]
    shape, friction_scale = _broadcast_friction_scale(np.broadcast_shapes(*(value.shape for value in inputs)),
                                                      friction_scale, model.annulus_friction_scale.size)
    velocity, flow, travel = (np.ascontiguousarray(np.broadcast_to(value, shape)).ravel() for value in inputs)
    count = velocity.size
    hook_load = np.empty(count)
    status = np.empty(count, dtype=np.int32)
    work = _work(library, model.string.count)
    library.hl_model_steady_hook_loads(model.c_model, count, velocity.ctypes.data, flow.ctypes.data,
                                       travel.ctypes.data, model.friction_noise_address(),
                                       None if friction_scale is None else friction_scale.ctypes.data,
                                       hook_load.ctypes.data, status.ctypes.data, work)
    failed = np.flatnonzero(status != _STEADY_OK)
    if strict and failed.size:
        k = int(failed[0])
        scale = None if friction_scale is None else friction_scale.reshape(count, model.annulus_friction_scale.size)[k]
        result = _SteadyResult()
        library.hl_model_steady_sliding(model.c_model, velocity[k], flow[k], travel[k],
                                        model.friction_noise_address(),
                                        None if scale is None else scale.ctypes.data, None, None, None, None,
                                        ctypes.byref(result), work)
        index = tuple(int(i) for i in np.unravel_index(k, shape))
        raise OperatingPointError(f"operating point {index}: "
                                  + _steady_problem(result, float(velocity[k]), float(flow[k]), float(travel[k])))
    return hook_load.reshape(shape)


class SteadyStrings:
    """Steady sliding of strings of ``sections`` (top down) in the well of ``model`` (its
    parameters, survey, annulus sections and restrictions; its own string is not used), the top
    section of each string of its own length and element count: a bit depth and its string, the
    well built once.  The strings are made in C as :meth:`DrillString.from_sections` makes them
    with the model's ``steel_density``, ``youngs_modulus`` and ``string_top_md``, and the hook
    loads are those of :func:`steady_sliding` on the model of each string
    (``hl_model_steady_at_depths`` in model.c, no friction fluctuation)."""

    def __init__(self, model: HookLoadModel, sections: list[Section]):
        self.model = model
        self.sections = list(sections)
        self._library = _steady_library()
        self._mirrors = (SectionMirror * len(self.sections))(*(SectionMirror(*astuple(s)) for s in self.sections))
        self.segments = model.annulus_friction_scale.size

    def hook_loads(self, top_length, top_elements, block_velocity, pump_flow_rate=0.0, string_travel=0.0,
                   friction_scale=None, strict: bool = True) -> np.ndarray:
        """The hook loads (N) with the top section ``top_length`` (m) long in ``top_elements``
        elements at ``block_velocity`` (m/s), ``pump_flow_rate`` (m^3/s), ``string_travel`` (m)
        and ``friction_scale`` (as in :func:`steady_hook_loads`), broadcast together, in one call
        into C, which makes each string once for a run of points of one top section (the arrays'
        order: keep a bit depth's points together).  With ``strict`` a point without a steady
        sliding state raises :class:`OperatingPointError` (naming it), or :class:`ParameterError`
        if its string cannot be made; else its hook load is NaN."""
        inputs = [np.asarray(value, dtype=float) for value in (top_length, block_velocity, pump_flow_rate,
                                                                  string_travel)]
        counts = np.asarray(top_elements)
        if not np.issubdtype(counts.dtype, np.integer):
            raise ValueError(f"top_elements of type {counts.dtype}: accepted whole numbers")
        segments = self.segments
        shape, friction_scale = _broadcast_friction_scale(
            np.broadcast_shapes(counts.shape, *(value.shape for value in inputs)), friction_scale, segments)
        length, velocity, flow, travel = (np.ascontiguousarray(np.broadcast_to(value, shape)).ravel()
                                          for value in inputs)
        whole = np.all((counts >= 1) & (counts <= np.iinfo(np.int32).max))
        if not (np.all(np.isfinite(length) & (length > 0.0)) and whole):
            raise ValueError("top_length: accepted finite lengths > 0 m; top_elements: accepted whole numbers >= 1")
        elements = np.ascontiguousarray(np.broadcast_to(counts, shape), dtype=np.int32).ravel()
        count = velocity.size
        hook_load = np.empty(count)
        status = np.empty(count, dtype=np.int32)
        self._library.hl_model_steady_at_depths(
            self.model.c_model, self._mirrors, len(self.sections), count, length.ctypes.data, elements.ctypes.data,
            velocity.ctypes.data, flow.ctypes.data, travel.ctypes.data,
            None if friction_scale is None else friction_scale.ctypes.data, hook_load.ctypes.data, status.ctypes.data)
        failed = np.flatnonzero(status != _STEADY_OK)
        if strict and failed.size:
            k = int(failed[0])
            scale = None if friction_scale is None else friction_scale.reshape(count, segments)[k]
            self._raise(tuple(int(i) for i in np.unravel_index(k, shape)), float(length[k]), int(elements[k]),
                        float(velocity[k]), float(flow[k]), float(travel[k]), scale)
        return hook_load.reshape(shape)

    def hook_load(self, top_length: float, top_elements: int, block_velocity: float, pump_flow_rate: float = 0.0,
                  string_travel: float = 0.0, friction_scale: np.ndarray | None = None) -> float:
        """:meth:`hook_loads` of one point (numbers; ``friction_scale`` a contiguous float array of
        one scale per segment, or None), strict, without the arrays' overhead."""
        if friction_scale is not None and not (isinstance(friction_scale, np.ndarray) and friction_scale.dtype == float
                                               and friction_scale.shape == (self.segments,)
                                               and friction_scale.flags.c_contiguous):
            return float(self.hook_loads(top_length, top_elements, block_velocity, pump_flow_rate, string_travel,
                                         friction_scale))
        if not (math.isfinite(top_length) and top_length > 0.0 and 1 <= top_elements <= np.iinfo(np.int32).max):
            raise ValueError("top_length: accepted a finite length > 0 m; top_elements: accepted a whole number >= 1")
        values = [ctypes.c_double(float(value)) for value in (top_length, block_velocity, pump_flow_rate,
                                                               string_travel)]
        elements, load, status = ctypes.c_int32(int(top_elements)), ctypes.c_double(), ctypes.c_int32()
        self._library.hl_model_steady_at_depths(
            self.model.c_model, self._mirrors, len(self.sections), 1, *(ctypes.byref(value) for value in values[:1]),
            ctypes.byref(elements), *(ctypes.byref(value) for value in values[1:]),
            None if friction_scale is None else friction_scale.ctypes.data, ctypes.byref(load), ctypes.byref(status))
        if status.value != _STEADY_OK:
            self._raise((), float(top_length), int(top_elements), float(block_velocity), float(pump_flow_rate),
                        float(string_travel), friction_scale)
        return load.value

    def _raise(self, index: tuple, top_length: float, top_elements: int, velocity: float, flow: float, travel: float,
               scale) -> None:
        """Raise why the point has no steady sliding state, the model of its string made in Python."""
        strung = [replace(self.sections[0], length=top_length, element_count=top_elements), *self.sections[1:]]
        p = self.model.p
        named = f"operating point {index}: " if index else ""
        try:
            own = HookLoadModel(p, DrillString.from_sections(strung, steel_density=p["steel_density"],
                                                             youngs_modulus=p["youngs_modulus"],
                                                             string_top_md=p["string_top_md"]))
        except ParameterError as error:
            raise ParameterError(f"{named}the string with its top section {top_length!r} m long in {top_elements} "
                                 f"elements: {error}") from None
        result = _SteadyResult()
        self._library.hl_model_steady_sliding(own.c_model, velocity, flow, travel, None,
                                              None if scale is None else np.ascontiguousarray(scale).ctypes.data,
                                              None, None, None, None, ctypes.byref(result),
                                              _work(self._library, own.string.count))
        raise OperatingPointError(named + _steady_problem(result, velocity, flow, travel))


def linearize(model: HookLoadModel | dict, block_velocity: float, pump_flow_rate: float = 0.0,
              string_travel: float = 0.0, element_forces: bool = False) -> LinearString:
    """Linearise the string about steady sliding (see the module docstring for the equations).

    ``model`` is a :class:`HookLoadModel` or its parameter dict (checked against the FMU's
    ranges).  Inputs: ``block_velocity`` (m/s); ``pump_flow_rate`` (m^3/s) when mud fills the
    annulus; ``block_acceleration`` (m/s^2) when the block has mass.  Outputs: ``hook_load``
    (N, thesis eq. 1 on the sensed line, :func:`drawworks.reading_gain`),
    ``bit_velocity`` (m/s) and, with ``element_forces``, ``tension_i`` (N), the axial force at
    the top of element i.
    """
    if isinstance(model, dict):
        check_parameters(model)
        model = HookLoadModel(model)
    s = model.string
    if not np.all(s.mass > 0.0):
        raise ParameterError("every element needs a mass > 0 kg; check pipe_length, bha_length, "
                             "pipe_linear_mass, bha_linear_mass and steel_density")
    state = steady_sliding(model, block_velocity, pump_flow_rate, string_travel)
    loads = _element_loads(model, state.displacement, block_velocity, pump_flow_rate)
    n = s.count
    k_top = model.top_spring
    c_top = model.top_damping
    above = _tension_map(s.spring_stiffness, k_top)
    element_tension = _element_tension_map(above)
    direction = math.copysign(1.0, block_velocity)
    mean_tension = 0.5 * (state.tension + np.concatenate([state.tension[1:], [0.0]]))
    slope = normal_force_slope(loads.weight, loads.inclination, loads.inclination_change, loads.azimuth_change,
                               mean_tension)
    sliding_mu = loads.mu_kinetic + loads.mu_viscous * abs(block_velocity)
    capstan = direction * (sliding_mu * slope)[:, None] * element_tension
    stiffness = _chain_stiffness(s.spring_stiffness, k_top) + capstan
    top_damping = np.zeros((n, n))
    top_damping[0, 0] = c_top
    mud_damping = np.diag(loads.damping)
    normal = normal_force(loads.weight, loads.inclination, loads.inclination_change, loads.azimuth_change,
                          mean_tension)
    friction_damping = np.diag(loads.mu_viscous * normal)
    inverse_mass = 1.0 / s.mass
    damping = top_damping + mud_damping + friction_damping
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-inverse_mass[:, None] * stiffness, -inverse_mass[:, None] * damping]])

    reading_gain = _reading_gain(model, block_velocity)
    input_names = ["block_velocity"]
    if model.p["annulus_filled"]:
        input_names.append("pump_flow_rate")
    if model.p["block_mass"] > 0.0:
        input_names.append("block_acceleration")
    B = np.zeros((2 * n, len(input_names)))
    B[:n, 0] = -1.0
    B[n, 0] = c_top * inverse_mass[0]
    if "pump_flow_rate" in input_names:
        B[n:, input_names.index("pump_flow_rate")] = inverse_mass * loads.flow_gain

    first = np.eye(n)[0]
    output_rows = {"hook_load": reading_gain * np.concatenate([-k_top * first, -c_top * first]),
                   "bit_velocity": np.concatenate([np.zeros(n), np.eye(n)[-1]])}
    if element_forces:
        for i in range(n):
            output_rows[f"tension_{i}"] = np.concatenate([above[i], -c_top * first if i == 0 else np.zeros(n)])
    output_names = list(output_rows)
    C = np.vstack(list(output_rows.values()))
    D = np.zeros((len(output_names), len(input_names)))
    D[0, 0] = reading_gain * c_top
    if "block_acceleration" in input_names:
        D[0, input_names.index("block_acceleration")] = reading_gain * model.p["block_mass"]
    if element_forces:
        D[output_names.index("tension_0"), 0] = c_top

    top = model.element_loads(state.displacement, np.zeros(n)).top
    states = tuple(f"relative_displacement_{i}" for i in range(n)) + tuple(f"velocity_{i}" for i in range(n))
    return LinearString(A, B, C, D, states, tuple(input_names), tuple(output_names), s.mass.copy(), stiffness,
                        k_top, top_damping, mud_damping, friction_damping, state, s.is_bha.copy(), top, s.length.copy(), dict(model.p))


def _reading_gain(model: HookLoadModel, block_velocity: float) -> float:
    """d(hook load)/d(load on the hook): thesis eq. 1 on the sensed line's tension
    (:func:`drawworks.reading_gain`), linear in the load for a given direction of motion."""
    p = model.p
    return drawworks.reading_gain(int(p["number_of_lines"]), p["sheave_efficiency"], block_velocity,
                                  int(p["hook_load_sensor"]))


# -- element loads at the operating point ----------------------------------------------------------
def _element_loads(model: HookLoadModel, displacement, block_velocity, pump_flow_rate) -> ElementLoads:
    """Gravity, mud and friction data of every element at ``displacement``, all sliding at V
    (the model's own element loads, kernel.c ``hl_element_loads``)."""
    velocity = np.full(model.string.count, float(block_velocity))
    return model.element_loads(displacement, velocity, 0.0, pump_flow_rate)


# -- the steady sliding solution in C (model.c) ------------------------------------------------------
_STEADY_OK, _NOT_SLIDING, _BAD_INPUT, _LOCKUP, _NOT_CONVERGED, _NOT_SETTLED, _TOP_SPRING_PUSHES = range(7)  # kernel.h


class _SteadyResult(ctypes.Structure):
    """Mirror of ``hl_steady_result`` in model.h."""

    _fields_ = [("hook_load", ctypes.c_double), ("string_top_force", ctypes.c_double),
                ("hook_position", ctypes.c_double), ("status", ctypes.c_int32), ("element", ctypes.c_int32),
                ("passes", ctypes.c_int32)]


@functools.cache
def _steady_library() -> ctypes.CDLL:
    """The model's library with the steady sliding functions declared (arrays by address); the
    result's mirror is checked against its C layout first."""
    loaded = model_library()
    loaded.hl_steady_result_layout.restype = ctypes.POINTER(FieldLayout)
    loaded.hl_steady_result_layout.argtypes = []
    check_layout(_SteadyResult, loaded.hl_steady_result_layout(), SETUP_SOURCES[0])
    loaded.hl_steady_work_size.restype = ctypes.c_size_t
    loaded.hl_steady_work_size.argtypes = [ctypes.c_int32]
    loaded.hl_model_steady_sliding.restype = ctypes.c_int32
    loaded.hl_model_steady_sliding.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_double,
                                               *[ctypes.c_void_p] * 6, ctypes.POINTER(_SteadyResult),
                                               ctypes.c_void_p]
    loaded.hl_model_steady_hook_loads.restype = ctypes.c_int32
    loaded.hl_model_steady_hook_loads.argtypes = [ctypes.c_void_p, ctypes.c_int32, *[ctypes.c_void_p] * 8]
    loaded.hl_model_steady_at_depths.restype = ctypes.c_int32
    loaded.hl_model_steady_at_depths.argtypes = [ctypes.c_void_p, ctypes.POINTER(SectionMirror), ctypes.c_int32,
                                                 ctypes.c_int32, *[ctypes.c_void_p] * 8]
    return loaded


_scratch = threading.local()


def _work(library: ctypes.CDLL, n: int) -> int:
    """Address of this thread's scratch memory for the steady sliding of n elements (kept
    between calls: it holds nothing from one call to the next)."""
    memory = getattr(_scratch, "memory", None)
    size = library.hl_steady_work_size(n)
    if memory is None or memory[0].size < size:
        array = np.empty(size)
        memory = _scratch.memory = (array, array.ctypes.data)
    return memory[1]


def _steady_problem(result: _SteadyResult, block_velocity: float, pump_flow_rate: float,
                    string_travel: float) -> str:
    """Why there is no steady sliding state (``result.status``), for people."""
    status, element = result.status, result.element
    if status == _NOT_SLIDING:
        return (f"block_velocity = {block_velocity!r} m/s: the sliding linearisation needs a finite, nonzero block "
                "velocity (at rest static friction holds the string and there is no sliding operating point)")
    if status == _BAD_INPUT:
        for name, value in (("pump_flow_rate", pump_flow_rate), ("string_travel", string_travel)):
            if not math.isfinite(value):
                return f"{name} = {value!r}: accepted a finite number"
        return "friction_scale: accepted finite numbers >= 0"
    if status == _LOCKUP:
        return (f"element {element}: its friction grows faster with tension than the tension itself (capstan "
                "lock-up in a tight bend); the string cannot slide steadily")
    if status == _NOT_CONVERGED:
        return f"element {element}: the steady tension did not converge"
    if status == _NOT_SETTLED:
        return ("the steady sliding state did not settle: the string's stretch moves elements across changes of "
                "the well geometry; choose another string_travel")
    if status == _TOP_SPRING_PUSHES:
        return (f"block_velocity = {block_velocity:g} m/s: steady sliding would need a top-spring force of "
                f"{result.string_top_force:.6g} N, but the top spring only pulls (the string cannot slide at this "
                "block velocity: lowered, its weight does not overcome friction and mud forces)")
    return f"hl_model_steady_sliding returned status {status}"


# -- matrices --------------------------------------------------------------------------------------
def _chain_stiffness(springs, top_spring):
    """Stiffness matrix of a chain hung from the hook: k_top on element 0, springs between
    neighbours (N/m)."""
    n = springs.size + 1
    K = np.zeros((n, n))
    K[0, 0] = top_spring
    index = np.arange(n - 1)
    K[index, index] += springs
    K[index + 1, index + 1] += springs
    K[index, index + 1] -= springs
    K[index + 1, index] -= springs
    return K


def _tension_map(springs, top_spring):
    """Rows map relative displacements y to the tension at each element's top: k_top (-y_0)
    for the hook connection, k_j (y_j - y_(j+1)) for spring j (thesis eqs. 29, 32), N/m."""
    n = springs.size + 1
    T = np.zeros((n, n))
    T[0, 0] = -top_spring
    index = np.arange(1, n)
    T[index, index - 1] = springs
    T[index, index] = -springs
    return T


def _element_tension_map(above):
    """Mean of the tensions at an element's top and bottom, the tension the normal force of
    eq. 12 sees (zero below the bit)."""
    below = np.vstack([above[1:], np.zeros((1, above.shape[1]))])
    return 0.5 * (above + below)
