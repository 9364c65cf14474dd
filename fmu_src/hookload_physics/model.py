"""The hook-load model: drawworks/block, string dynamics and well friction put together.

The set-up (the parameters' cross checks, the parsing of the well's tables, the
discretisation, the derived quantities and the initial equilibrium), the stepping with the
friction fluctuation's random stream, and the outputs are C (``model.c``, with ``well.c`` and
``random_stream.c``, in the kernel's library; see :mod:`hookload_physics.kernel`), so that the
pythonfmu FMU and the native FMU compute with the same code.  One object holds the
configuration (made and checked once from the parameters) and a :class:`StringState` (all that
changes in time), so that a host can save and restore the state whole.
"""
from __future__ import annotations

import copy
import ctypes
import functools
from dataclasses import dataclass, field

import numpy as np

from fmu_base import ParameterError

from . import kernel
from .drill_string import DrillString, Elements, SectionMirror
from .kernel import Config, ElementLoads, FieldLayout, check_layout
from .parameters import DEFAULTS, VARIABLES

GENERATOR_WORDS = 4
_C_TYPES = {"Real": ctypes.c_double, "Integer": ctypes.c_int64, "Boolean": ctypes.c_int32,
            "String": ctypes.c_char_p}


class _Parameters(ctypes.Structure):
    """Mirror of ``hl_parameters`` in model.h: the parameters of the variable table, in order."""

    _fields_ = [(v.name, _C_TYPES[v.type]) for v in VARIABLES if v.causality == "parameter"]


class _Outputs(ctypes.Structure):
    """Mirror of ``hl_outputs`` in model.h: the outputs of the variable table, in order."""

    _fields_ = [(v.name, _C_TYPES[v.type]) for v in VARIABLES if v.causality == "output"]


class _State(ctypes.Structure):
    """Mirror of ``hl_string_state`` in model.h (the arrays by address)."""

    _fields_ = [*((name, ctypes.c_void_p) for name in ("displacement", "velocity", "friction_noise", "at_rest",
                                                       "generator")),
                *((name, ctypes.c_double) for name in ("hook_position", "time", "next_noise_time", "block_velocity",
                                                       "block_acceleration", "friction", "drag", "pressure",
                                                       "weight")),
                ("safeguarded_steps", ctypes.c_int64)]


class _Tables(ctypes.Structure):
    """Mirror of ``hl_tables`` in model.h (the rows by address)."""

    _fields_ = [("survey_count", ctypes.c_int32), ("survey", ctypes.c_void_p), ("annulus_count", ctypes.c_int32),
                ("annulus", ctypes.c_void_p)]


_OUTPUT_TYPES = {v.name: {"Integer": int, "Boolean": bool}.get(v.type, float)
                 for v in VARIABLES if v.causality == "output"}

# The table parameters that may be given as rows of numbers: their columns (the text's, well.h)
# with the defaults of the optional ones.
TABLE_COLUMNS = {"survey": (("md_m", "inclination_deg"), (("azimuth_deg", 0.0),)),
                 "annulus_sections": (("md_top_m", "md_bottom_m", "diameter_m"),
                                      (("friction_scale", 1.0), ("friction_per_speed_s_per_m", 0.0)))}


@functools.cache
def library() -> ctypes.CDLL:
    """The kernel's library with the model's functions declared; the ctypes mirrors are checked
    against the C structures' layout tables first."""
    loaded = kernel.library()
    for symbol, structure in (("hl_parameters_layout", _Parameters), ("hl_elements_layout", Elements),
                              ("hl_string_state_layout", _State), ("hl_outputs_layout", _Outputs),
                              ("hl_section_layout", SectionMirror), ("hl_tables_layout", _Tables)):
        layout = getattr(loaded, symbol)
        layout.restype = ctypes.POINTER(FieldLayout)
        layout.argtypes = []
        check_layout(structure, layout(), kernel.SETUP_SOURCES[0])
    loaded.hl_section_elements.restype = ctypes.c_int32
    loaded.hl_section_elements.argtypes = [ctypes.POINTER(SectionMirror), ctypes.c_int32]
    loaded.hl_discretise.restype = None
    loaded.hl_discretise.argtypes = [ctypes.POINTER(SectionMirror), ctypes.c_int32, ctypes.c_double,
                                     ctypes.c_double, ctypes.c_double, ctypes.POINTER(Elements)]
    loaded.hl_deadline_tension.restype = ctypes.c_double
    loaded.hl_deadline_tension.argtypes = [ctypes.c_double, ctypes.c_int64, ctypes.c_double, ctypes.c_double]
    loaded.hl_fast_line_tension.restype = ctypes.c_double
    loaded.hl_fast_line_tension.argtypes = [ctypes.c_double, ctypes.c_int64, ctypes.c_double, ctypes.c_double]
    loaded.hl_sensed_line_tension.restype = ctypes.c_double
    loaded.hl_sensed_line_tension.argtypes = [ctypes.c_double, ctypes.c_int64, ctypes.c_double, ctypes.c_double,
                                              ctypes.c_int64]
    loaded.hl_indicated_hook_load.restype = ctypes.c_double
    loaded.hl_indicated_hook_load.argtypes = [ctypes.c_double, ctypes.c_int64]
    loaded.hl_model_create_tables.restype = ctypes.c_void_p
    loaded.hl_model_create_tables.argtypes = [ctypes.POINTER(_Parameters), ctypes.POINTER(Elements),
                                              ctypes.POINTER(_Tables), ctypes.POINTER(ctypes.c_void_p)]
    loaded.hl_model_free.restype = None
    loaded.hl_model_free.argtypes = [ctypes.c_void_p]
    loaded.hl_message_free.restype = None
    loaded.hl_message_free.argtypes = [ctypes.c_void_p]
    loaded.hl_model_elements.restype = ctypes.POINTER(Elements)
    loaded.hl_model_elements.argtypes = [ctypes.c_void_p]
    loaded.hl_model_config.restype = ctypes.c_void_p
    loaded.hl_model_config.argtypes = [ctypes.c_void_p]
    loaded.hl_model_initial_state.restype = None
    loaded.hl_model_initial_state.argtypes = [ctypes.c_void_p, ctypes.POINTER(_State)]
    loaded.hl_model_advance.restype = None
    loaded.hl_model_advance.argtypes = [ctypes.c_void_p, ctypes.POINTER(_State), ctypes.c_double, ctypes.c_double,
                                        ctypes.c_double, ctypes.c_double, ctypes.c_int, ctypes.c_double]
    loaded.hl_model_advance_through.restype = None
    loaded.hl_model_advance_through.argtypes = [ctypes.c_void_p, ctypes.POINTER(_State), ctypes.c_int32,
                                                ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    loaded.hl_model_read_outputs.restype = None
    loaded.hl_model_read_outputs.argtypes = [ctypes.c_void_p, ctypes.POINTER(_State), ctypes.POINTER(_Outputs)]
    return loaded


@dataclass
class StringState:
    """Everything that evolves: element displacements toward the exit (m) and velocities
    (m/s), which elements are at rest, the hook's travel (m), time (s) and the friction
    fluctuation with its random generator (PCG64 state and increment, ``random_stream.h``).
    The compiled model changes the arrays in place."""

    displacement: np.ndarray
    velocity: np.ndarray
    at_rest: np.ndarray
    hook_position: float
    time: float
    friction_noise: np.ndarray
    next_noise_time: float
    generator: np.ndarray = field(repr=False)


@dataclass
class StepForces:
    """Totals over the string at the end of a step, positive down-hole (adding to hook load), N."""

    friction: float = 0.0
    drag: float = 0.0
    pressure: float = 0.0
    weight: float = 0.0


class _Setup:
    """The C model of one configuration (``hl_model``), freed with this object; it never changes,
    so a copied model shares it."""

    def __init__(self, parameters: _Parameters, elements: Elements | None, tables: _Tables):
        self._library = library()
        problem = ctypes.c_void_p()
        self.address = self._library.hl_model_create_tables(ctypes.byref(parameters),
                                                            None if elements is None else ctypes.byref(elements),
                                                            ctypes.byref(tables), ctypes.byref(problem))
        if not self.address:
            message = ctypes.string_at(problem.value).decode(errors="replace") if problem.value else "out of memory"
            self._library.hl_message_free(problem)
            raise ParameterError(message)

    def __deepcopy__(self, memo):
        return self

    def __del__(self):
        if getattr(self, "address", None):
            self._library.hl_model_free(self.address)


def _parameters(p: dict) -> _Parameters:
    values = {}
    for name, kind in _Parameters._fields_:
        value = p[name]
        values[name] = ((value.encode() if isinstance(value, str) else b"") if kind is ctypes.c_char_p else
                        int(value) if kind in (ctypes.c_int64, ctypes.c_int32) else float(value))
    return _Parameters(**values)


def table_rows(name: str, value) -> np.ndarray:
    """The rows of numbers given for table parameter ``name`` (:data:`TABLE_COLUMNS`) with every
    column, the optional ones left out filled with their defaults: a C-contiguous float array of
    shape (rows, columns); raises :class:`ParameterError` naming the parameter otherwise."""
    required, optional = TABLE_COLUMNS[name]
    columns = len(required) + len(optional)
    layout = ", ".join([*required, *(f"{column} [{default}]" for column, default in optional)])
    try:
        rows = np.array(value, dtype=float, ndmin=2)
    except (TypeError, ValueError):
        raise ParameterError(f"parameter '{name}': accepted a text or rows of numbers: {layout}") from None
    if rows.size == 0:
        rows = rows.reshape(0, columns)
    if rows.ndim != 2 or not len(required) <= rows.shape[1] <= columns:
        raise ParameterError(f"parameter '{name}': rows of {len(required)} to {columns} numbers accepted "
                             f"({layout}), got an array of shape {rows.shape}")
    defaults = [default for _, default in optional[rows.shape[1] - len(required):]]
    filled = np.hstack([rows, np.broadcast_to(np.array(defaults, dtype=float), (rows.shape[0], len(defaults)))])
    return np.ascontiguousarray(filled)


class HookLoadModel:
    """Build from a parameter dict (missing names take the laboratory defaults); ``string``, if
    given, replaces the pipe-and-BHA string the parameters describe (a string of any sections,
    :meth:`DrillString.from_sections`).  The tables ``survey`` and ``annulus_sections`` may be
    given as their text or as rows of numbers (:func:`table_rows`), which C takes as they are.
    ``annulus_top``, ``annulus_bottom`` (m MD) and ``annulus_friction_scale`` are the annulus
    segments the model made of ``annulus_sections`` and ``hole_diameter`` (gaps filled).
    ``safeguarded_steps`` counts the steps whose friction problem needed the kernel's last
    safeguard (projected Gauss-Seidel)."""

    def __init__(self, parameters: dict, string: DrillString | None = None):
        unknown = set(parameters) - set(DEFAULTS)
        if unknown:
            raise ParameterError(f"unknown parameter(s) {sorted(unknown)}; accepted: {sorted(DEFAULTS)}")
        p = {**DEFAULTS, **parameters}
        self.p = p
        rows = {name: table_rows(name, p[name]) for name in TABLE_COLUMNS if not isinstance(p[name], str)}
        survey, annulus = rows.get("survey"), rows.get("annulus_sections")
        tables = _Tables(0 if survey is None else survey.shape[0], None if survey is None else survey.ctypes.data,
                         0 if annulus is None else annulus.shape[0], None if annulus is None else annulus.ctypes.data)
        self._setup = _Setup(_parameters(p), None if string is None else string.elements(), tables)
        made = library().hl_model_elements(self._setup.address).contents
        self.string = DrillString.copy_of(made)
        config = Config.from_address(library().hl_model_config(self._setup.address))
        n = self.string.count
        self.gravity = config.gravity
        self.mass = self.string.mass
        self.top_spring = config.top_spring
        self.top_damping = config.top_damping
        self.top_offset = config.top_offset
        self.spring_offset = np.ctypeslib.as_array(config.spring_offset, (max(n - 1, 1),))[:n - 1].copy()
        sections = config.segment_count
        self.annulus_top, self.annulus_bottom, self.annulus_friction_scale = (
            np.ctypeslib.as_array(array, (sections,)).copy()
            for array in (config.segment_top, config.segment_bottom, config.segment_scale))
        self._state = _State()
        self._outputs = _Outputs()
        self._pointers: dict[str, tuple[np.ndarray, int]] = {}
        self.safeguarded_steps = 0
        self.last_forces = StepForces()
        self.block_velocity = 0.0
        self.block_acceleration = 0.0
        self.state = self.initial_state()

    def __deepcopy__(self, memo):
        """A copy with its own state and C buffers, sharing the configuration."""
        copied = copy.copy(self)
        copied.p = copy.deepcopy(self.p, memo)
        copied.state = copy.deepcopy(self.state, memo)
        copied._state, copied._outputs, copied._pointers = _State(), _Outputs(), {}
        return copied

    def initial_state(self) -> StringState:
        """At rest, undisplaced, the generator seeded with the parameter ``seed``
        (``hl_model_initial_state``)."""
        n = self.string.count
        state = StringState(np.zeros(n), np.zeros(n), np.ones(n, dtype=bool), 0.0, 0.0, np.zeros(n), 0.0,
                            np.zeros(GENERATOR_WORDS, dtype=np.uint64))
        library().hl_model_initial_state(self._setup.address, self._bind(state))
        return state

    @property
    def c_model(self) -> int:
        """Address of the C model (``hl_model``, model.h), for the library's functions that
        take one; valid while this object or a copy lives."""
        return self._setup.address

    def friction_noise_address(self) -> int:
        """Address of the present state's friction fluctuation (n doubles), for the library's
        functions that read the element loads; raises TypeError if it is not such an array."""
        return self._address("friction_noise", self.state.friction_noise, np.float64, self.string.count)

    # -- the C state ---------------------------------------------------------------------------
    def _address(self, slot: str, array: np.ndarray, dtype, size: int) -> int:
        """Address of a state array, looked up again only when the array object changes."""
        cached = self._pointers.get(slot)
        if cached is None or cached[0] is not array:
            if not (isinstance(array, np.ndarray) and array.flags.c_contiguous and array.dtype == dtype
                    and array.size == size):
                raise TypeError(f"StringState.{slot}: accepted a contiguous {np.dtype(dtype)} array of {size} "
                                "elements")
            cached = (array, array.ctypes.data)
            self._pointers[slot] = cached
        return cached[1]

    def _bind(self, state: StringState) -> _State:
        """The C mirror of ``state`` and of the last step's record."""
        c = self._state
        n = self.string.count
        c.displacement = self._address("displacement", state.displacement, np.float64, n)
        c.velocity = self._address("velocity", state.velocity, np.float64, n)
        c.friction_noise = self._address("friction_noise", state.friction_noise, np.float64, n)
        c.at_rest = self._address("at_rest", state.at_rest, np.bool_, n)
        c.generator = self._address("generator", state.generator, np.uint64, GENERATOR_WORDS)
        c.hook_position, c.time, c.next_noise_time = state.hook_position, state.time, state.next_noise_time
        c.block_velocity, c.block_acceleration = self.block_velocity, self.block_acceleration
        forces = self.last_forces
        c.friction, c.drag, c.pressure, c.weight = forces.friction, forces.drag, forces.pressure, forces.weight
        c.safeguarded_steps = self.safeguarded_steps
        return c

    # -- forces ------------------------------------------------------------------------------
    def element_loads(self, displacement, velocity, hook_position: float = 0.0,
                      pump_flow_rate: float = 0.0) -> ElementLoads:
        """Every element's geometry, weight, normal force, friction coefficients (with the
        current friction fluctuation), restriction and mud forces at this state (kernel.c,
        ``hl_element_loads``)."""
        return kernel.element_loads(library().hl_model_config(self._setup.address), self.string.count,
                                    displacement, velocity, hook_position, pump_flow_rate, self.state.friction_noise)

    # -- time stepping ------------------------------------------------------------------------
    def advance(self, duration: float, block_velocity: float, block_acceleration: float,
                pump_flow_rate: float, block_position: float | None = None) -> None:
        """Advance by ``duration`` (s) with the block moving at ``block_velocity`` (m/s); with
        ``block_position`` (m) given, the hook starts the step there (block_drive 2).  The
        steps run in C (``hl_model_advance``: the kernel's Moreau-Jean theta scheme, friction
        solved exactly per step, the friction fluctuation drawn anew every
        friction_noise_interval or, on a rough wall, taken from where each element is)."""
        state = self.state
        c = self._bind(state)
        library().hl_model_advance(self._setup.address, c, duration, block_velocity, block_acceleration, pump_flow_rate,
                                   block_position is not None, 0.0 if block_position is None else block_position)
        state.hook_position, state.time, state.next_noise_time = c.hook_position, c.time, c.next_noise_time
        self.last_forces = StepForces(c.friction, c.drag, c.pressure, c.weight)
        self.safeguarded_steps = c.safeguarded_steps
        self.block_velocity = block_velocity
        self.block_acceleration = block_acceleration

    def advance_through(self, durations: np.ndarray, block_velocities: np.ndarray, pump_flow_rates: np.ndarray
                        ) -> np.ndarray:
        """:meth:`advance` through each of ``durations`` (s) in turn with the block at
        ``block_velocities`` (m/s) and no acceleration, the pump at ``pump_flow_rates`` (m3/s): the
        hook load (N) at the end of each, as :meth:`outputs` reads it, in one C call
        (``hl_model_advance_through``)."""
        durations = np.ascontiguousarray(durations, dtype=np.float64)
        velocities = np.ascontiguousarray(block_velocities, dtype=np.float64)
        flows = np.ascontiguousarray(pump_flow_rates, dtype=np.float64)
        if durations.ndim != 1 or velocities.shape != durations.shape or flows.shape != durations.shape:
            raise ValueError("durations, block_velocities and pump_flow_rates: accepted one-dimensional arrays of the "
                             f"same length (given {durations.shape}, {velocities.shape} and {flows.shape})")
        loads = np.empty(durations.size)
        if durations.size == 0:
            return loads
        state = self.state
        c = self._bind(state)
        library().hl_model_advance_through(self._setup.address, c, durations.size, durations.ctypes.data,
                                           velocities.ctypes.data, flows.ctypes.data, loads.ctypes.data)
        state.hook_position, state.time, state.next_noise_time = c.hook_position, c.time, c.next_noise_time
        self.last_forces = StepForces(c.friction, c.drag, c.pressure, c.weight)
        self.safeguarded_steps = c.safeguarded_steps
        self.block_velocity = float(velocities[-1])
        self.block_acceleration = 0.0
        return loads

    # -- outputs ------------------------------------------------------------------------------
    def outputs(self) -> dict:
        """The FMU's outputs at the present state (``hl_model_read_outputs``)."""
        outputs = self._outputs
        library().hl_model_read_outputs(self._setup.address, self._bind(self.state), ctypes.byref(outputs))
        return {name: convert(getattr(outputs, name)) for name, convert in _OUTPUT_TYPES.items()}
