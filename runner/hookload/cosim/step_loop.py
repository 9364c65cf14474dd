"""The master's stepping loop compiled (``step_loop.c``): whole stretches of a run stepped in one
call, without a Python call per FMI call.

:class:`CompiledLoop` is made from the master's instances, their exchanged values and its
recorder (``master.py``) once they are initialised: the plan hands the C loop each instance's
FMI functions, taken from the FMU's library, and the master's own value arrays and recorded
columns, so that the loop leaves everything where the per-call loop leaves it.  Nothing is
compiled or loaded when this module is imported: :func:`library` loads the library shipped with
the package, or compiles it from ``step_loop.c`` on first use (see
:mod:`hookload_physics.libraries`), and checks the ctypes mirrors below against the C structures'
layout tables.
"""
from __future__ import annotations

import ctypes
import functools
from dataclasses import dataclass
from pathlib import Path

from hookload_physics.kernel import FieldLayout, check_layout
from hookload_physics.libraries import compiled_library

SOURCE = Path(__file__).resolve().with_name("step_loop.c")
# FMI call types of step_loop.c by FMI variable type (an Enumeration travels as an Integer).
_CALL_TYPES = {"Real": 0, "Integer": 1, "Enumeration": 1, "Boolean": 2}
_GETTERS = ("fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean")
_SETTERS = ("fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean")
# What a stretch ended in (the enumeration of step_loop.c).
DONE, SETTING, STEPPING, GETTING, RECORDING = range(5)
_double_p = ctypes.POINTER(ctypes.c_double)


class _Values(ctypes.Structure):
    _fields_ = [("type", ctypes.c_int), ("count", ctypes.c_size_t), ("references", ctypes.POINTER(ctypes.c_uint)),
                ("values", ctypes.c_void_p)]


class _Feed(ctypes.Structure):
    _fields_ = [("source", ctypes.POINTER(_Values)), ("position", ctypes.c_size_t)]


class _Input(ctypes.Structure):
    _fields_ = [("target", _Values), ("feeds", ctypes.POINTER(_Feed))]


class _Member(ctypes.Structure):
    _fields_ = [("instance", ctypes.c_void_p), ("do_step", ctypes.c_void_p), ("get", ctypes.c_void_p * 3),
                ("set", ctypes.c_void_p * 3), ("output_count", ctypes.c_size_t), ("outputs", ctypes.POINTER(_Values)),
                ("input_count", ctypes.c_size_t), ("inputs", ctypes.POINTER(_Input))]


class _Reader(ctypes.Structure):
    _fields_ = [("member", ctypes.c_int), ("read", _Values), ("columns", ctypes.POINTER(_double_p))]


class _Plan(ctypes.Structure):
    _fields_ = [("member_count", ctypes.c_size_t), ("members", ctypes.POINTER(_Member)),
                ("reader_count", ctypes.c_size_t), ("readers", ctypes.POINTER(_Reader)), ("jacobi", ctypes.c_int),
                ("start", ctypes.c_double), ("step", ctypes.c_double), ("every", ctypes.c_long),
                ("time", _double_p), ("do_step_s", _double_p), ("exchange_s", _double_p)]


class _Outcome(ctypes.Structure):
    _fields_ = [("steps", ctypes.c_long), ("member", ctypes.c_int), ("failed_in", ctypes.c_int),
                ("status", ctypes.c_int)]


# In the order of hookload_loop_layout's tables.
_MIRRORS = (_Values, _Feed, _Input, _Member, _Reader, _Plan, _Outcome)


@functools.cache
def library() -> ctypes.CDLL:
    """The compiled loop, its structures' mirrors checked (raises
    :class:`hookload_physics.libraries.KernelError` if it cannot be built, or a mirror differs)."""
    loaded = ctypes.CDLL(str(compiled_library(SOURCE)))
    loaded.hookload_loop_layout.restype = ctypes.POINTER(FieldLayout)
    loaded.hookload_loop_layout.argtypes = [ctypes.c_int]
    for which, mirror in enumerate(_MIRRORS):
        check_layout(mirror, loaded.hookload_loop_layout(which), SOURCE)
    loaded.hookload_step_loop.restype = ctypes.c_int
    loaded.hookload_step_loop.argtypes = [ctypes.POINTER(_Plan), ctypes.c_long, ctypes.c_long,
                                          ctypes.POINTER(_Outcome)]
    return loaded


@dataclass(frozen=True)
class Outcome:
    """Where a stretch ended: the steps done in all (on a failure, the index of the step under
    way), and on a failure the member (its index in stepping order), what it was doing
    (:data:`SETTING`, :data:`STEPPING`, :data:`GETTING` or :data:`RECORDING`) and the FMI status
    it returned."""

    steps: int
    member: int
    failed_in: int
    status: int

    @property
    def failed(self) -> bool:
        return self.failed_in != DONE

    @property
    def call(self) -> str:
        """The FMI function that failed, by kind (the values' types are not told apart)."""
        return {SETTING: "fmi2Set", STEPPING: "fmi2DoStep", GETTING: "fmi2Get", RECORDING: "fmi2Get"}[self.failed_in]


def _function(dll: ctypes.CDLL, name: str) -> int:
    return ctypes.cast(dll[name], ctypes.c_void_p).value


def _values(buffer) -> _Values:
    """A mirror of one of the master's value buffers, on the buffer's own arrays."""
    return _Values(_CALL_TYPES[buffer.type], buffer.count,
                   ctypes.cast(buffer.references, ctypes.POINTER(ctypes.c_uint)),
                   ctypes.cast(buffer.values, ctypes.c_void_p))


class CompiledLoop:
    """The plan of a run for the compiled loop: ``sequence`` the master's initialised instances
    in stepping order, ``recorder`` its recorder (row 0 recorded), the scenario's start time,
    step, steps per recorded row and scheme."""

    def __init__(self, sequence, recorder, start_s: float, step_s: float, every: int, jacobi: bool):
        self._loop = library().hookload_step_loop
        count = len(sequence)
        members = (_Member * count)()
        outputs, kept = {}, []
        for member, instance in zip(members, sequence):
            mirrors = (_Values * max(1, len(instance.outputs)))(*map(_values, instance.outputs))
            for position, buffer in enumerate(instance.outputs):
                outputs[id(buffer)] = ctypes.pointer(mirrors[position])
            member.instance = instance.component_pointer
            member.do_step = _function(instance.fmu.dll, "fmi2DoStep")
            member.get[:] = [_function(instance.fmu.dll, name) for name in _GETTERS]
            member.set[:] = [_function(instance.fmu.dll, name) for name in _SETTERS]
            member.output_count, member.outputs = len(instance.outputs), mirrors
            kept.append(mirrors)
        for member, instance in zip(members, sequence):
            inputs = (_Input * max(1, len(instance.inputs)))()
            for entry, (target, sources) in zip(inputs, instance.inputs):
                feeds = (_Feed * max(1, len(sources)))(*(_Feed(outputs[id(source)], position)
                                                          for source, position in sources))
                entry.target, entry.feeds = _values(target), feeds
                kept.append(feeds)
            member.input_count, member.inputs = len(instance.inputs), inputs
            kept.append(inputs)
        index = {id(instance): position for position, instance in enumerate(sequence)}
        readers = (_Reader * max(1, len(recorder.readers)))()
        for reader, (instance, buffer, columns) in zip(readers, recorder.readers):
            pointers = (_double_p * max(1, buffer.count))()
            for position, column in columns:
                pointers[position] = column.ctypes.data_as(_double_p)
            reader.member, reader.read, reader.columns = index[id(instance)], _values(buffer), pointers
            kept.append(pointers)
        self._do_step_s = (ctypes.c_double * count)()
        self._exchange_s = (ctypes.c_double * count)()
        self._plan = _Plan(count, members, len(recorder.readers), readers, int(jacobi), start_s, step_s, every,
                           recorder.time.ctypes.data_as(_double_p), self._do_step_s, self._exchange_s)
        self._kept = (members, readers, kept, recorder)
        self._outcome = _Outcome()

    def run(self, first: int, count: int) -> Outcome:
        """Steps ``first`` to ``first + count - 1`` of the run, or up to the first failing call."""
        self._loop(ctypes.byref(self._plan), first, count, ctypes.byref(self._outcome))
        outcome = self._outcome
        return Outcome(outcome.steps, outcome.member, outcome.failed_in, outcome.status)

    @property
    def do_step_s(self) -> list[float]:
        """Seconds inside fmi2DoStep so far, per member."""
        return list(self._do_step_s)

    @property
    def exchange_s(self) -> list[float]:
        """Seconds in the get and set calls of the exchanged values so far, per member."""
        return list(self._exchange_s)
