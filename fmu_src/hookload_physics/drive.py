"""Surface drives: the travelling-block pull profile, position-table replay and the mud-pump ramp.

The formulas, the position table's parsing and its error messages are C (``drive.c``, every
formula with its source), compiled and loaded on first use as the physics kernel is (see
:mod:`hookload_physics.libraries`), so that the pythonfmu FMUs and the native
FMUs compute with the same code.  Every function is a closed-form expression of time, so a
value at the end of a communication step does not depend on the step sizes that led there.
The same library holds the generic range check of every numeric parameter
(``parameter_check.c``), which :func:`fmu_base.check_parameter` calls.
"""
from __future__ import annotations

import ctypes
import functools
import numbers
from dataclasses import astuple, dataclass
from pathlib import Path

from .kernel import FieldLayout, check_layout
from .libraries import compiled_library, sources

SOURCE, CHECK_SOURCE = sources("drive")
_MESSAGE_SIZE = 512

_double_p = ctypes.POINTER(ctypes.c_double)


@dataclass(frozen=True)
class BlockKinematics:
    """Position (m, upward from the start position), velocity (m/s) and acceleration (m/s2)."""

    position: float
    velocity: float
    acceleration: float


@dataclass(frozen=True)
class PullProfile:
    """A trapezoidal pull of the travelling block over a fixed distance.

    The block rests until ``start_time``, accelerates at ``acceleration`` until ``cruise_start``,
    moves at ``peak_velocity`` until ``brake_start``, and decelerates at ``acceleration`` so
    that it comes to rest at ``pull_distance`` at ``stop_time``.  A distance too short to
    reach the cruise velocity gives a triangular profile (``cruise_start == brake_start``).
    Its C mirror, which :func:`pull_kinematics` passes to ``hl_pull_kinematics``, is made once.
    """

    start_time: float
    cruise_start: float
    brake_start: float
    stop_time: float
    peak_velocity: float
    acceleration: float
    pull_distance: float

    def __post_init__(self):
        object.__setattr__(self, "mirror", _Profile(*astuple(self)))


class _Kinematics(ctypes.Structure):
    """Mirror of ``hl_block_kinematics`` in drive.h."""

    _fields_ = [(name, ctypes.c_double) for name in ("position", "velocity", "acceleration")]


class _Profile(ctypes.Structure):
    """Mirror of ``hl_pull_profile`` in drive.h (the fields of :class:`PullProfile`, in order)."""

    _fields_ = [(name, ctypes.c_double) for name in PullProfile.__dataclass_fields__]


def library_path() -> Path:
    """The compiled drives with the parameter check linked in (see :func:`compiled_library`)."""
    return compiled_library(SOURCE, CHECK_SOURCE)


@functools.cache
def library() -> ctypes.CDLL:
    """The compiled drives (drive.c) and parameter check (parameter_check.c), built and loaded on
    first use; the ctypes mirrors are checked against the C structures' layout tables first."""
    loaded = ctypes.CDLL(str(library_path()))
    for symbol, structure in (("hl_block_kinematics_layout", _Kinematics), ("hl_pull_profile_layout", _Profile)):
        layout = getattr(loaded, symbol)
        layout.restype = ctypes.POINTER(FieldLayout)
        layout.argtypes = []
        check_layout(structure, layout(), SOURCE)
    loaded.hl_cruise_velocity.restype = ctypes.c_double
    loaded.hl_cruise_velocity.argtypes = [ctypes.c_double, ctypes.c_double]
    loaded.hl_plan_pull.restype = None
    loaded.hl_plan_pull.argtypes = [ctypes.c_double] * 4 + [ctypes.POINTER(_Profile)]
    loaded.hl_pull_kinematics.restype = None
    loaded.hl_pull_kinematics.argtypes = [ctypes.POINTER(_Profile), ctypes.c_double, ctypes.POINTER(_Kinematics)]
    loaded.hl_position_table_is_empty.restype = ctypes.c_int
    loaded.hl_position_table_is_empty.argtypes = [ctypes.c_char_p]
    loaded.hl_position_table_capacity.restype = ctypes.c_size_t
    loaded.hl_position_table_capacity.argtypes = [ctypes.c_char_p]
    loaded.hl_parse_position_table.restype = ctypes.c_long
    loaded.hl_parse_position_table.argtypes = [ctypes.c_char_p, _double_p, _double_p, ctypes.c_size_t,
                                               ctypes.c_char_p, ctypes.c_size_t]
    loaded.hl_position_table_error.restype = ctypes.c_int
    loaded.hl_position_table_error.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_size_t]
    loaded.hl_replay_kinematics.restype = None
    loaded.hl_replay_kinematics.argtypes = [_double_p, _double_p, ctypes.c_size_t, ctypes.c_double,
                                            ctypes.POINTER(_Kinematics)]
    loaded.hl_pump_flow_rate.restype = ctypes.c_double
    loaded.hl_pump_flow_rate.argtypes = [ctypes.c_double] * 4
    loaded.hl_parameter_problem.restype = ctypes.c_size_t
    loaded.hl_parameter_problem.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_double,
                                            ctypes.c_int, ctypes.c_double, ctypes.c_int, ctypes.c_double,
                                            ctypes.c_int, ctypes.c_double, ctypes.c_char_p, ctypes.c_char_p,
                                            ctypes.c_size_t]
    return loaded


def parameter_problem(name: str, value: float, minimum: float | None, above: float | None,
                      maximum: float | None, accepted: str) -> str | None:
    """What is wrong with ``value`` for the numeric parameter ``name`` (not finite, below the
    inclusive ``minimum`` or not above the exclusive ``above``, above the inclusive
    ``maximum``; None for a bound that is not there), as the message names it with
    ``accepted``, the accepted range in words; None if it is accepted (``hl_parameter_problem``).
    An integer value is shown as an integer, any other as Python's repr of the float."""
    drives = library()
    arguments = (name.encode(), int(isinstance(value, numbers.Integral)), float(value),
                 int(minimum is not None), float(minimum if minimum is not None else 0.0),
                 int(above is not None), float(above if above is not None else 0.0),
                 int(maximum is not None), float(maximum if maximum is not None else 0.0), accepted.encode())
    message = ctypes.create_string_buffer(_MESSAGE_SIZE)
    length = drives.hl_parameter_problem(*arguments, message, _MESSAGE_SIZE)
    if length >= _MESSAGE_SIZE:
        message = ctypes.create_string_buffer(length + 1)
        drives.hl_parameter_problem(*arguments, message, length + 1)
    return message.value.decode() if length else None


def _kinematics(motion: _Kinematics) -> BlockKinematics:
    return BlockKinematics(motion.position, motion.velocity, motion.acceleration)


def cruise_velocity(motor_frequency: float, velocity_per_hz: float) -> float:
    """Block velocity of the drawworks at a motor frequency: v = k * f  (m/s = m/s/Hz * Hz)."""
    return library().hl_cruise_velocity(motor_frequency, velocity_per_hz)


def pull_profile(start_time: float, cruise: float, acceleration: float, pull_distance: float) -> PullProfile:
    """Plan a pull at cruise velocity ``cruise`` (m/s) over ``pull_distance`` (m), accelerating
    and braking at ``acceleration`` (m/s2) from ``start_time`` (s) on (``hl_plan_pull``)."""
    planned = _Profile()
    library().hl_plan_pull(start_time, cruise, acceleration, pull_distance, planned)
    return PullProfile(*(getattr(planned, name) for name, _ in _Profile._fields_))


def pull_kinematics(profile: PullProfile, time: float) -> BlockKinematics:
    """Block motion of a planned pull at ``time`` (s), phases closed on the left
    (``hl_pull_kinematics``)."""
    motion = _Kinematics()
    library().hl_pull_kinematics(profile.mirror, time, motion)
    return _kinematics(motion)


def position_table_is_empty(text: str) -> bool:
    """True if the position table holds nothing but white space: the pull profile is used then."""
    return bool(library().hl_position_table_is_empty(text.encode()))


def parse_position_table(text: str) -> tuple[ctypes.Array, ctypes.Array]:
    """Parse ``"t0,x0;t1,x1;..."`` (s, m) into times and positions (``hl_parse_position_table``).

    The times and positions are C arrays of doubles, as :func:`replay_kinematics` passes them.
    Raises ``ValueError`` with the message of a bad ``position_table`` parameter (naming the
    offending row and what is accepted) unless there are at least two rows of finite numbers
    with strictly increasing times.
    """
    drives = library()
    encoded = text.encode()
    capacity = drives.hl_position_table_capacity(encoded)
    times, positions = (ctypes.c_double * capacity)(), (ctypes.c_double * capacity)()
    problem = ctypes.create_string_buffer(_MESSAGE_SIZE)
    rows = drives.hl_parse_position_table(encoded, times, positions, capacity, problem, _MESSAGE_SIZE)
    if rows < 0:
        size = drives.hl_position_table_error(encoded, problem.value, None, 0) + 1
        message = ctypes.create_string_buffer(size)
        drives.hl_position_table_error(encoded, problem.value, message, size)
        raise ValueError(message.value.decode(errors="replace"))
    return (ctypes.c_double * rows)(*times[:rows]), (ctypes.c_double * rows)(*positions[:rows])


def replay_kinematics(times: ctypes.Array, positions: ctypes.Array, time: float) -> BlockKinematics:
    """Piecewise-linear replay of a parsed position table at ``time`` (s)
    (``hl_replay_kinematics``)."""
    motion = _Kinematics()
    library().hl_replay_kinematics(times, positions, len(times), time, motion)
    return _kinematics(motion)


def pump_flow_rate(setpoint: float, start_time: float, ramp_time: float, time: float) -> float:
    """Mud-pump flow rate (m3/s) at ``time`` (s): zero before ``start_time``, a linear ramp over
    ``ramp_time`` (s), then the setpoint (``hl_pump_flow_rate``)."""
    return library().hl_pump_flow_rate(setpoint, start_time, ramp_time, time)
