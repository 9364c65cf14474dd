"""Fixed-step co-simulation master over fmpy's FMI 2.0 and FMI 3.0 co-simulation APIs.

Scheme: by default Gauss-Seidel.  Components are ordered so that every component steps after
the components feeding it (a topological order of the connection graph; a cycle is broken in
the order the scenario lists its components, and the inputs closing the cycle then lag one
step).  In one communication step t -> t + h each component in turn receives its inputs from
the outputs its sources have *now* (at t + h for a source already stepped, at t for one
closing a cycle) and steps.  With ``scheme = "jacobi"`` every component receives the outputs
at t and all step from there.  Initialisation follows the same order: a component leaves
initialisation mode after its sources have, with their initial outputs as inputs.

Every value reference array and buffer is made once, so that a step costs one ``fmi2GetReal``
per source, one ``fmi2SetReal`` per target and the ``fmi2DoStep`` calls.  The time spent inside
``fmi2DoStep`` and in the get/set calls of the connected inputs and outputs is measured per
component, so that the master's own overhead can be told apart.  An FMI 3.0 component (the
native FMI 3.0 builds) is driven through the same steps with the FMI 3.0 functions: its
Float64, Int32 and Boolean variables are the scenario's Real, Integer and Boolean ones.

Two loops make the same calls in the same order with the same arguments, so that their traces
are the same bit for bit: when no FMU of the scenario runs Python (none is made by PythonFMU),
the compiled loop (``step_loop.py``) steps whole stretches of the run in one call to C, with no
Python call per FMI call; otherwise a Python loop makes one call from Python per FMI call (a
pythonfmu step costs far more than the call).
"""
from __future__ import annotations

import ctypes
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Mapping

import numpy as np
from fmpy import calloc, extract, free
from fmpy.fmi1 import FMICallException
from fmpy.logging import addLoggerProxy
from fmpy.fmi2 import (FMU2Slave, fmi2Boolean, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2Integer, fmi2Real,
                       fmi2ValueReference)
from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Float64, fmi3Int32

from ..scenarios.scenario import Component, Scenario
from . import step_loop

_STATUS = ("ok", "warning", "discard", "error", "fatal", "pending")
_BUFFER_TYPES = {"Real": fmi2Real, "Integer": fmi2Integer, "Boolean": fmi2Boolean, "Enumeration": fmi2Integer}
_GETTERS = {"Real": "fmi2GetReal", "Integer": "fmi2GetInteger", "Boolean": "fmi2GetBoolean",
            "Enumeration": "fmi2GetInteger"}
_SETTERS = {"Real": "fmi2SetReal", "Integer": "fmi2SetInteger", "Boolean": "fmi2SetBoolean",
            "Enumeration": "fmi2SetInteger"}
_ARRAY_ARGUMENTS = {value_type: [ctypes.POINTER(fmi2ValueReference), ctypes.c_size_t, ctypes.POINTER(buffer_type)]
                    for value_type, buffer_type in _BUFFER_TYPES.items()}
_FMI3_BUFFER_TYPES = {"Real": fmi3Float64, "Integer": fmi3Int32, "Boolean": fmi3Boolean}
_FMI3_GETTERS = {"Real": "fmi3GetFloat64", "Integer": "fmi3GetInt32", "Boolean": "fmi3GetBoolean"}
_FMI3_SETTERS = {"Real": "fmi3SetFloat64", "Integer": "fmi3SetInt32", "Boolean": "fmi3SetBoolean"}
# fmi3Get/Set<Type>(instance, value references, their count, values, the values' count)
_FMI3_ARRAY_ARGUMENTS = {value_type: [ctypes.POINTER(fmi2ValueReference), ctypes.c_size_t,
                                      ctypes.POINTER(buffer_type), ctypes.c_size_t]
                         for value_type, buffer_type in _FMI3_BUFFER_TYPES.items()}
# Log of every live instance by instance name.  Some FMUs (pythonfmu's) deliver a message
# through the callbacks of whichever instance came last, so messages are filed by the
# instance name they carry.
_LOGS: dict[str, list[str]] = {}
# Instances left alone after fmi2Fatal (see _Instance.close), kept referenced on purpose.
_ABANDONED: list = []
_TERMINATED = 3  # fmi2StatusKind fmi2Terminated
STEPPINGS = ("auto", "compiled", "per-call")
# The compiled loop's first stretch (steps) and the wall time it aims each stretch at (s).
_FIRST_STRETCH = 256
_STRETCH_S = 0.05
_CALLOC = fmi2CallbackAllocateMemoryTYPE(calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(free)


def _raw_function(library: ctypes.CDLL, name: str, arguments: list):
    """A fresh ctypes prototype of an FMI function of ``library`` returning fmi2Status."""
    function = library[name]
    function.restype = ctypes.c_int
    function.argtypes = [ctypes.c_void_p, *arguments]
    return function


class ComponentFailure(RuntimeError):
    """A component's FMI call failed; names the component, the call, the time and the FMU's log."""

    def __init__(self, component: str, call: str, time_s: float, status: str, log: list[str]):
        self.component, self.call, self.time_s, self.status, self.log = component, call, time_s, status, log
        super().__init__(f"component '{component}': {call} failed with status {status} at communication point "
                         f"t = {time_s:.6g} s: {self.reason}")

    @property
    def reason(self) -> str:
        """What the FMU said last about an error (its last error or fatal message), else its
        last message."""
        errors = [line for line in self.log if line.startswith(("[error] ", "[fatal] "))]
        if errors:
            return errors[-1].split("] ", 1)[1]
        return self.log[-1] if self.log else "(the FMU logged nothing)"


@dataclass(frozen=True)
class StopRequest:
    """A component ended the run: its doStep returned fmi2Discard with fmi2Terminated set (FMI 2.0,
    section 4.2.3), at communication point ``time_s``."""

    component: str
    time_s: float

    def __str__(self) -> str:
        return f"component '{self.component}' asked to stop at t = {self.time_s:.6g} s"


class _Stopped(Exception):
    """Raised in the stepping loop when a component asks to stop."""


@dataclass
class Timings:
    """Wall-clock seconds of one run: set-up, the stepping loop, and inside it the doStep calls;
    and which loop stepped (``"compiled"`` or ``"per-call"``, see the module's description)."""

    stepping: str = ""
    setup_s: float = 0.0
    loop_s: float = 0.0
    teardown_s: float = 0.0
    do_step_s: dict[str, float] = field(default_factory=dict)
    exchange_s: dict[str, float] = field(default_factory=dict)

    @property
    def do_step_total_s(self) -> float:
        return sum(self.do_step_s.values())

    @property
    def exchange_total_s(self) -> float:
        return sum(self.exchange_s.values())

    @property
    def overhead_ratio(self) -> float:
        """Loop time over the bare doStep time: 1.0 means the master costs nothing."""
        return self.loop_s / self.do_step_total_s if self.do_step_total_s > 0 else float("nan")

    @property
    def own_overhead_ratio(self) -> float:
        """Loop time over the time inside the FMUs (doStep and the get/set calls of the inputs and
        outputs): what the master's own bookkeeping adds."""
        inside = self.do_step_total_s + self.exchange_total_s
        return self.loop_s / inside if inside > 0 else float("nan")

    def as_dict(self) -> dict:
        return {"stepping": self.stepping, "setup_s": self.setup_s, "loop_s": self.loop_s,
                "teardown_s": self.teardown_s,
                "do_step_s": dict(self.do_step_s), "do_step_total_s": self.do_step_total_s,
                "exchange_s": dict(self.exchange_s), "exchange_total_s": self.exchange_total_s,
                "overhead_ratio": self.overhead_ratio, "own_overhead_ratio": self.own_overhead_ratio}


@dataclass
class RunResult:
    """The recorded trace (time and one array per recorded signal), timings and a failure if any."""

    time: np.ndarray
    signals: dict[str, np.ndarray]
    order: list[str]
    timings: Timings
    steps_done: int
    failure: ComponentFailure | None = None
    logs: dict[str, list[str]] = field(default_factory=dict)
    stopped: StopRequest | None = None

    @property
    def simulated_s(self) -> float:
        return float(self.time[-1] - self.time[0]) if self.time.size else 0.0


def dependency_order(scenario: Scenario) -> list[str]:
    """Components sorted so that a source steps before the components it feeds (Kahn's algorithm,
    ties and cycles resolved in the scenario's order)."""
    names = list(scenario.components)
    sources = {name: {c.source for c in scenario.connections if c.target == name} for name in names}
    order: list[str] = []
    while len(order) < len(names):
        ready = [n for n in names if n not in order and sources[n] <= set(order)]
        order.append(ready[0] if ready else next(n for n in names if n not in order))
    return order


class _Buffer:
    """A value-reference array and a value array for one type of one component."""

    def __init__(self, value_type: str, references: list[int], buffer_types: Mapping[str, type] = _BUFFER_TYPES):
        self.type = value_type
        self.count = len(references)
        self.references = (fmi2ValueReference * self.count)(*references)
        self.values = (buffer_types[value_type] * self.count)()


def _needed_to_run(member: str) -> bool:
    """Whether a file of an FMU archive is needed to run it: all but its ``sources/`` and
    ``documentation/`` (an importer loads ``binaries/``, hands the FMU ``resources/`` and reads the
    model description; FMI 2.0, section 2.3), which are most of a native FMU's files."""
    return not member.startswith(("sources/", "documentation/"))


class _Instance:
    """One instantiated FMU with its log and its pre-made input and output buffers."""

    buffer_types = _BUFFER_TYPES
    calls = {"instantiate": "fmi2Instantiate", "setup": "fmi2SetupExperiment",
             "enter": "fmi2EnterInitializationMode", "exit": "fmi2ExitInitializationMode", "step": "fmi2DoStep"}

    def __init__(self, component: Component, work_dir: str, unzipped: str | None = None):
        self.component = component
        self.name = component.name
        self.log: list[str] = []
        _LOGS[self.name] = self.log
        self.unzipped = unzipped or extract(str(component.fmu), include=_needed_to_run,
                                            unzipdir=tempfile.mkdtemp(prefix=f"{self.name}_", dir=work_dir))
        self.fmu = FMU2Slave(guid=component.guid, unzipDirectory=self.unzipped,
                             modelIdentifier=component.model_identifier, instanceName=self.name)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(self._on_log)
        self.callbacks.allocateMemory = _CALLOC
        self.callbacks.freeMemory = _FREE
        addLoggerProxy(ctypes.byref(self.callbacks))
        self.instantiated = False
        self.initialized = False
        self.outputs: list[_Buffer] = []
        self.inputs: list[tuple[_Buffer, list[tuple[_Buffer, int]]]] = []

    def _on_log(self, environment, instance_name, status, category, message):
        text = message.decode("utf-8", "replace") if message else ""
        label = _STATUS[status] if 0 <= status < len(_STATUS) else str(status)
        sender = instance_name.decode("utf-8", "replace") if instance_name else self.name
        _LOGS.get(sender, self.log).append(f"[{label}] {text}")

    def instantiate(self) -> None:
        self.fmu.instantiate(callbacks=self.callbacks, loggingOn=True)
        self.instantiated = True
        self.bind_calls()

    def enter_initialization(self, start_time: float, stop_time: float, cursor: "_Cursor") -> None:
        cursor.call = self.calls["setup"]
        self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        cursor.call = self.calls["enter"]
        self.fmu.enterInitializationMode()

    def set_parameters(self) -> None:
        grouped: dict[str, tuple[list[int], list]] = {}
        for name, value in self.component.parameters.items():
            variable = self.component.variables[name]
            references, values = grouped.setdefault(variable.type, ([], []))
            references.append(variable.value_reference)
            values.append(value)
        setters = {"Real": self.fmu.setReal, "Integer": self.fmu.setInteger, "Enumeration": self.fmu.setInteger,
                   "Boolean": self.fmu.setBoolean, "String": self.fmu.setString}
        for value_type, (references, values) in grouped.items():
            setters[value_type](references, values)

    def bind_calls(self) -> None:
        """The FMI functions the stepping loop calls, taken straight from the FMU's library
        (fmpy's wrappers cost more than the calls themselves at millisecond steps)."""
        self.component_pointer = self.fmu.component
        self.do_step = _raw_function(self.fmu.dll, "fmi2DoStep", [fmi2Real, fmi2Real, fmi2Boolean])
        self.getters = {t: _raw_function(self.fmu.dll, name, _ARRAY_ARGUMENTS[t]) for t, name in _GETTERS.items()}
        self.setters = {t: _raw_function(self.fmu.dll, name, _ARRAY_ARGUMENTS[t]) for t, name in _SETTERS.items()}
        self.boolean_status = _raw_function(self.fmu.dll, "fmi2GetBooleanStatus",
                                            [ctypes.c_int, ctypes.POINTER(fmi2Boolean)])

    def terminated(self) -> bool:
        """Whether the FMU asks to end the simulation (fmi2GetBooleanStatus of fmi2Terminated)."""
        value = fmi2Boolean(0)
        return self.boolean_status(self.component_pointer, _TERMINATED, ctypes.byref(value)) == 0 and bool(value.value)

    def read(self, buffer: _Buffer) -> None:
        status = self.getters[buffer.type](self.component_pointer, buffer.references, buffer.count, buffer.values)
        if status > 1:
            raise FMICallException(function=_GETTERS[buffer.type], status=status)

    def write_inputs(self) -> None:
        for target, sources in self.inputs:
            values = target.values
            for index, (source, position) in enumerate(sources):
                values[index] = source.values[position]
            status = self.setters[target.type](self.component_pointer, target.references, target.count, values)
            if status > 1:
                raise FMICallException(function=_SETTERS[target.type], status=status)

    def read_outputs(self) -> None:
        for buffer in self.outputs:
            self.read(buffer)

    def close(self, failed_status: str | None) -> None:
        """Terminate (if initialised) and free.  After fmi2Fatal the FMI standard allows no
        further call to any instance of that FMU, so its instance and library are left alone
        (kept referenced, so that a late log message still finds its callback)."""
        if failed_status == "fatal":
            _ABANDONED.append(self)
            self.log.append("[master] fmi2Fatal: instance abandoned without fmi2Terminate/fmi2FreeInstance, "
                            "as the FMI standard requires")
            return
        if self.initialized and failed_status != "error":
            try:
                self.fmu.terminate()
            except Exception as error:
                self.log.append(f"[master] fmi2Terminate failed: {error}")
        if self.instantiated:
            try:
                self.fmu.freeInstance()
            except Exception as error:
                self.log.append(f"[master] fmi2FreeInstance failed: {error}")
        else:
            self.fmu.freeLibrary()
        _LOGS.pop(self.name, None)


class _Instance3(_Instance):
    """An FMI 3.0 co-simulation FMU in the same role: instantiated without event mode, its
    getters and setters given the values' count, its step's flags read after each step."""

    buffer_types = _FMI3_BUFFER_TYPES
    calls = {"instantiate": "fmi3InstantiateCoSimulation", "setup": "fmi3EnterInitializationMode",
             "enter": "fmi3EnterInitializationMode", "exit": "fmi3ExitInitializationMode", "step": "fmi3DoStep"}

    def __init__(self, component: Component, work_dir: str, unzipped: str | None = None):
        self.component = component
        self.name = component.name
        self.log = []
        _LOGS[self.name] = self.log
        self.unzipped = unzipped or extract(str(component.fmu),
                                            unzipdir=tempfile.mkdtemp(prefix=f"{self.name}_", dir=work_dir))
        self.fmu = FMU3Slave(guid=component.guid, unzipDirectory=self.unzipped,
                             modelIdentifier=component.model_identifier, instanceName=self.name)
        self.instantiated = False
        self.initialized = False
        self.outputs = []
        self.inputs = []
        self.flags = [fmi3Boolean(False) for _ in range(3)]   # event handling needed, terminate, early return
        self.last_time = fmi3Float64(0.0)

    def _on_log3(self, environment, status, category, message):
        text = message.decode("utf-8", "replace") if message else ""
        label = _STATUS[status] if 0 <= status < len(_STATUS) else str(status)
        self.log.append(f"[{label}] {text}")

    def instantiate(self) -> None:
        self.fmu.instantiate(loggingOn=True, logMessage=self._on_log3)
        self.instantiated = True
        self.bind_calls()

    def enter_initialization(self, start_time: float, stop_time: float, cursor: "_Cursor") -> None:
        cursor.call = self.calls["enter"]
        self.fmu.enterInitializationMode(startTime=start_time, stopTime=stop_time)

    def set_parameters(self) -> None:
        setters = {"Real": self.fmu.setFloat64, "Integer": self.fmu.setInt32, "Enumeration": self.fmu.setInt32,
                   "Boolean": self.fmu.setBoolean, "String": self.fmu.setString}
        for name, value in self.component.parameters.items():
            variable = self.component.variables[name]
            setters[variable.type]([variable.value_reference], [value])

    def bind_calls(self) -> None:
        self.component_pointer = self.fmu.component
        step = _raw_function(self.fmu.dll, "fmi3DoStep", [fmi3Float64, fmi3Float64, fmi3Boolean,
                                                          *[ctypes.POINTER(fmi3Boolean)] * 3,
                                                          ctypes.POINTER(fmi3Float64)])
        pointers = (*map(ctypes.byref, self.flags), ctypes.byref(self.last_time))
        self.do_step = lambda component, current, h, no_set_prior: step(component, current, h, no_set_prior,
                                                                       *pointers)
        self.getters = {t: _raw_function(self.fmu.dll, name, _FMI3_ARRAY_ARGUMENTS[t])
                        for t, name in _FMI3_GETTERS.items()}
        self.setters = {t: _raw_function(self.fmu.dll, name, _FMI3_ARRAY_ARGUMENTS[t])
                        for t, name in _FMI3_SETTERS.items()}

    def terminated(self) -> bool:
        """Whether the FMU asked, in its last fmi3DoStep, to end the simulation."""
        return bool(self.flags[1].value)

    def read(self, buffer: _Buffer) -> None:
        status = self.getters[buffer.type](self.component_pointer, buffer.references, buffer.count, buffer.values,
                                           buffer.count)
        if status > 1:
            raise FMICallException(function=_FMI3_GETTERS[buffer.type], status=status)

    def write_inputs(self) -> None:
        for target, sources in self.inputs:
            values = target.values
            for index, (source, position) in enumerate(sources):
                values[index] = source.values[position]
            status = self.setters[target.type](self.component_pointer, target.references, target.count, values,
                                               target.count)
            if status > 1:
                raise FMICallException(function=_FMI3_SETTERS[target.type], status=status)


def _instance(component: Component, work_dir: str, unzipped: str | None) -> _Instance:
    """The instance that drives ``component`` by its FMI version."""
    return (_Instance3 if component.fmi_version == "3.0" else _Instance)(component, work_dir, unzipped)


class _Recorder:
    """Preallocated arrays of the recorded signals, filled every ``every`` steps."""

    def __init__(self, scenario: Scenario, instances: dict[str, _Instance], rows: int):
        self.time = np.full(rows, np.nan)
        self.rows = 0
        self.reading: _Instance | None = None
        self.signals: dict[str, np.ndarray] = {}
        self.readers: list[tuple[_Instance, _Buffer, list[tuple[int, np.ndarray]]]] = []
        by_component: dict[tuple[str, str], list[tuple[int, str]]] = {}
        for signal in scenario.recorded:
            component, name = signal.split(".", 1)
            variable = scenario.components[component].variables[name]
            by_component.setdefault((component, variable.type), []).append((variable.value_reference, signal))
        for (component, value_type), entries in by_component.items():
            buffer = _Buffer(value_type, [reference for reference, _ in entries], instances[component].buffer_types)
            columns = []
            for position, (_, signal) in enumerate(entries):
                self.signals[signal] = np.full(rows, np.nan)
                columns.append((position, self.signals[signal]))
            self.readers.append((instances[component], buffer, columns))

    def record(self, time_s: float) -> None:
        """Read the recorded values into the next row; while a read is under way, ``reading`` is
        the instance read (so that a failing read is put down to its component)."""
        row = self.rows
        self.time[row] = time_s
        for instance, buffer, columns in self.readers:
            self.reading = instance
            instance.read(buffer)
            for position, column in columns:
                column[row] = buffer.values[position]
        self.reading = None
        self.rows += 1

    def trimmed(self) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        return self.time[:self.rows].copy(), {s: v[:self.rows].copy() for s, v in self.signals.items()}


def _wire(scenario: Scenario, instances: dict[str, _Instance]) -> None:
    """Make the output buffers each source reads and the input buffers each target writes."""
    outputs: dict[tuple[str, str], tuple[_Buffer, dict[str, int]]] = {}
    for connection in scenario.connections:
        variable = scenario.components[connection.source].variables[connection.output]
        entry = outputs.setdefault((connection.source, variable.type), ([], {}))
        if connection.output not in entry[1]:
            entry[1][connection.output] = len(entry[0])
            entry[0].append(variable.value_reference)
    made = {}
    for (source, value_type), (references, positions) in outputs.items():
        buffer = _Buffer(value_type, references, instances[source].buffer_types)
        instances[source].outputs.append(buffer)
        made[(source, value_type)] = (buffer, positions)
    inputs: dict[tuple[str, str], list] = {}
    for connection in scenario.connections:
        variable = scenario.components[connection.target].variables[connection.input]
        buffer, positions = made[(connection.source, variable.type)]
        inputs.setdefault((connection.target, variable.type), []).append(
            (variable.value_reference, buffer, positions[connection.output]))
    for (target, value_type), entries in inputs.items():
        buffer = _Buffer(value_type, [reference for reference, _, _ in entries], instances[target].buffer_types)
        instances[target].inputs.append((buffer, [(source, position) for _, source, position in entries]))


@dataclass
class _Cursor:
    """Where the run is: the component and FMI call under way, the time and the steps done."""

    component: str
    call: str = "fmi2Instantiate"
    time_s: float = 0.0
    steps: int = 0


def runs_python(component: Component) -> bool:
    """Whether the component's FMU runs Python in its steps (one made by PythonFMU)."""
    return component.generation_tool.startswith("PythonFMU")


def _stepping(scenario: Scenario, stepping: str) -> str:
    """The loop a run steps with: ``"compiled"`` or ``"per-call"`` (``"auto"``: the compiled loop
    when no component runs Python and all are FMI 2.0, whose functions it calls; see the module's
    description).  Loads the compiled loop when it is chosen, so that a library that cannot be
    built is told before anything runs."""
    if stepping not in STEPPINGS:
        raise ValueError(f"stepping {stepping!r}; accepted: {', '.join(map(repr, STEPPINGS))}")
    components = scenario.components.values()
    fmi3 = [c.name for c in components if c.fmi_version == "3.0"]
    if stepping == "auto":
        stepping = "per-call" if fmi3 or any(map(runs_python, components)) else "compiled"
    if stepping == "compiled" and fmi3:
        raise ValueError(f"stepping 'compiled' calls FMI 2.0 functions, and {', '.join(fmi3)} is an FMI 3.0 FMU; "
                         "accepted: 'per-call' or 'auto' for FMI 3.0 FMUs")
    if stepping == "compiled":
        step_loop.library()
    return stepping


def simulate(scenario: Scenario, progress: Callable[[float], None] | None = None,
             progress_every_s: float = 0.5, extracted: Mapping[Path, str] | None = None,
             stepping: str = "auto") -> RunResult:
    """Run the scenario from start to stop time; a failing component ends the run early and is
    reported in :attr:`RunResult.failure`, one that asks to stop ends it in :attr:`RunResult.stopped`.  Every instance is terminated and freed in all cases.
    ``progress`` is called with the simulated time now and then (about every ``progress_every_s``
    of wall time).  ``extracted`` maps FMU files to folders where they are already extracted (a
    sweep's worker extracts each FMU once); any other FMU is extracted for this run alone.
    ``stepping`` is one of :data:`STEPPINGS`: ``"auto"`` (the compiled loop when no component
    runs Python), ``"compiled"`` or ``"per-call"``; the compiled loop raises
    :class:`hookload_physics.libraries.KernelError` before the run if it cannot be built."""
    extracted = extracted or {}
    timings = Timings(stepping=_stepping(scenario, stepping))
    started = time.perf_counter()
    order = dependency_order(scenario)
    work_dir = tempfile.mkdtemp(prefix="hookload_run_")
    instances: dict[str, _Instance] = {}
    steps = int(round((scenario.stop_time - scenario.start_time) / scenario.step))
    every = max(1, int(round(scenario.record_interval / scenario.step)))
    cursor = _Cursor(order[0], time_s=scenario.start_time)
    failure: ComponentFailure | None = None
    stopped: StopRequest | None = None
    recorder = None
    try:
        for name in order:
            cursor.component = name
            component = scenario.components[name]
            instances[name] = _instance(component, work_dir, extracted.get(component.fmu))
        _wire(scenario, instances)
        recorder = _Recorder(scenario, instances, steps // every + 1)
        _initialize(scenario, order, instances, cursor)
        recorder.record(scenario.start_time)
        timings.setup_s = time.perf_counter() - started
        loop = _compiled_step_loop if timings.stepping == "compiled" else _step_loop
        loop(scenario, order, instances, recorder, steps, every, timings, cursor, progress, progress_every_s)
    except _Stopped:
        stopped = StopRequest(cursor.component, cursor.time_s)
    except FMICallException as error:
        status = _STATUS[error.status] if 0 <= error.status < len(_STATUS) else str(error.status)
        failure = ComponentFailure(cursor.component, cursor.call, cursor.time_s, status,
                                   list(instances[cursor.component].log) if cursor.component in instances else [])
    except Exception as error:
        log = list(instances[cursor.component].log) if cursor.component in instances else []
        failure = ComponentFailure(cursor.component, cursor.call, cursor.time_s, "exception",
                                   log + [f"{type(error).__name__}: {error}"])
    finally:
        closing = time.perf_counter()
        for name in reversed(order):
            if name in instances:
                instances[name].close(failure.status if failure and failure.component == name else None)
        shutil.rmtree(work_dir, ignore_errors=True)
        timings.teardown_s = time.perf_counter() - closing
    if failure is not None and timings.setup_s == 0.0:
        timings.setup_s = time.perf_counter() - started
    time_s, signals = recorder.trimmed() if recorder else (np.zeros(0), {})
    return RunResult(time_s, signals, order, timings, cursor.steps, failure,
                     {name: list(instance.log) for name, instance in instances.items()}, stopped)


def _initialize(scenario: Scenario, order: list[str], instances: dict[str, _Instance], cursor: _Cursor) -> None:
    """Instantiate, set parameters, set up and enter initialisation in order; then leave
    initialisation in order, each component with its sources' initial outputs as inputs."""
    for name in order:
        cursor.component = name
        instance = instances[name]
        cursor.call = instance.calls["instantiate"]
        instance.instantiate()
        cursor.call = "setting parameters"
        instance.set_parameters()
        instance.enter_initialization(scenario.start_time, scenario.stop_time, cursor)
        instance.initialized = True
    for name in order:
        cursor.component = name
        cursor.call = instances[name].calls["exit"]
        instances[name].write_inputs()
        instances[name].fmu.exitInitializationMode()
        instances[name].read_outputs()


def _step_loop(scenario: Scenario, order: list[str], instances: dict[str, _Instance], recorder: _Recorder,
               steps: int, every: int, timings: Timings, cursor: _Cursor,
               progress: Callable[[float], None] | None, progress_every_s: float) -> None:
    """The stepping loop (see the module's description of the two schemes)."""
    start, h = scenario.start_time, scenario.step
    sequence = [instances[name] for name in order]
    clock = time.perf_counter
    spent = {name: 0.0 for name in order}
    exchanged = {name: 0.0 for name in order}
    jacobi = scenario.scheme == "jacobi"
    cursor.call = "fmi2DoStep"
    loop_start = clock()
    next_report = loop_start + progress_every_s
    k, instance = 0, sequence[0]
    try:
        for k in range(steps):
            current = start + k * h
            if jacobi:
                for instance in sequence:
                    before = clock()
                    instance.write_inputs()
                    exchanged[instance.name] += clock() - before
            for instance in sequence:
                before = clock()
                if not jacobi:
                    instance.write_inputs()
                stepping = clock()
                status = instance.do_step(instance.component_pointer, current, h, 1)
                stepped = clock()
                spent[instance.name] += stepped - stepping
                if status > 1:
                    if status == 2 and instance.terminated():
                        raise _Stopped
                    raise FMICallException(function=instance.calls["step"], status=status)
                if not jacobi:
                    instance.read_outputs()
                exchanged[instance.name] += stepping - before + clock() - stepped
            if jacobi:
                for instance in sequence:
                    before = clock()
                    instance.read_outputs()
                    exchanged[instance.name] += clock() - before
            if (k + 1) % every == 0:
                recorder.record(start + (k + 1) * h)
                if progress is not None and clock() >= next_report:
                    progress(start + (k + 1) * h)
                    next_report = clock() + progress_every_s
        k = steps
    except BaseException:
        cursor.component, cursor.time_s, cursor.call = (recorder.reading or instance).name, start + k * h, \
            instance.calls["step"]
        raise
    finally:
        timings.loop_s = clock() - loop_start
        timings.do_step_s = spent
        timings.exchange_s = exchanged
        cursor.steps = k
    cursor.time_s = start + steps * h
    if progress is not None:
        progress(cursor.time_s)


def _compiled_step_loop(scenario: Scenario, order: list[str], instances: dict[str, _Instance],
                        recorder: _Recorder, steps: int, every: int, timings: Timings, cursor: _Cursor,
                        progress: Callable[[float], None] | None, progress_every_s: float) -> None:
    """The stepping loop compiled (``step_loop.py``), in stretches of about
    :data:`_STRETCH_S` of wall time, so that progress is told and Ctrl-C heard between them."""
    start, h = scenario.start_time, scenario.step
    sequence = [instances[name] for name in order]
    loop = step_loop.CompiledLoop(sequence, recorder, start, h, every, scenario.scheme == "jacobi")
    clock = time.perf_counter
    cursor.call = "fmi2DoStep"
    loop_start = clock()
    next_report = loop_start + progress_every_s
    k, stretch, instance = 0, _FIRST_STRETCH, sequence[0]
    try:
        while k < steps:
            began = clock()
            outcome = loop.run(k, min(stretch, steps - k))
            took = clock() - began
            k = outcome.steps
            recorder.rows = 1 + k // every
            if outcome.failed:
                instance = sequence[outcome.member]
                if outcome.failed_in == step_loop.STEPPING and outcome.status == 2 and instance.terminated():
                    raise _Stopped
                raise FMICallException(function=outcome.call, status=outcome.status)
            stretch = max(1, min(4 * stretch, int(stretch * _STRETCH_S / took))) if took > 0 else 4 * stretch
            if progress is not None and clock() >= next_report:
                progress(start + k * h)
                next_report = clock() + progress_every_s
    except BaseException:
        cursor.component, cursor.time_s = instance.name, start + k * h
        raise
    finally:
        timings.loop_s = clock() - loop_start
        timings.do_step_s = dict(zip(order, loop.do_step_s))
        timings.exchange_s = dict(zip(order, loop.exchange_s))
        cursor.steps = k
    cursor.time_s = start + steps * h
    if progress is not None:
        progress(cursor.time_s)
