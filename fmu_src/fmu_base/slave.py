"""Base class of the project's pythonfmu slaves: registers a variable table, checks parameters,
logs every failure through the FMI logger and keeps hidden state restorable."""
from __future__ import annotations

import copy
import math
import sys
import traceback
from pathlib import Path
from typing import Any, ClassVar

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from .start_values import file_problem, read_start_value, resource_folder, with_start_files
from .variables import ParameterError, Variable, check_parameter

_FMI_TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}
# Communication points are taken on a grid of 1 ns, the clock resolution of libcosim, so that
# importers that count time differently (k * h, t += h, integer nanoseconds) step the FMUs
# through bit-identical times and step sizes.
TIME_RESOLUTION_S = 1e-9
_CONVERT = {"Real": float, "Integer": int, "Boolean": bool, "String": str}
# The instance's modes, as the native FMI layer (fmi_native/cosimulation.c) has them.
INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED = "instantiated", "initialization", "stepping", "terminated"


def _error_shim_present(resources: str | None, model_identifier: str) -> bool:
    """True where this FMU's binary is the project's front library (fmu_src/fmi_shim), which
    keeps pythonfmu's binary beside it as ``<model>_pythonfmu.so``."""
    if not resources or not sys.platform.startswith("linux"):
        return False
    return (Path(resources).parent / "binaries" / "linux64" / f"{model_identifier}_pythonfmu.so").is_file()


def communication_interval(current_time: float, step_size: float) -> tuple[float, float]:
    """The step [t, t + h] snapped to the :data:`TIME_RESOLUTION_S` grid: (t, h) in s.  A step
    that ends within half the resolution of where it starts (h >= 0 below the resolution, such
    as the remainder an importer that sums its steps takes last) snaps to h = 0."""
    if not step_size >= 0.0:
        raise ValueError(f"communication step size must be >= 0 s, got {step_size!r}")
    start = round(current_time / TIME_RESOLUTION_S)
    end = round((current_time + step_size) / TIME_RESOLUTION_S)
    return start * TIME_RESOLUTION_S, (end - start) * TIME_RESOLUTION_S


class TableSlave(Fmi2Slave):
    """A slave whose interface is the class attribute ``VARIABLES``.

    Subclasses implement :meth:`initialize_model` (parameters are checked and readable in
    ``self.values``), :meth:`advance` (one communication step) and, where computing the
    outputs costs, :meth:`publish` (writes them into ``self.values`` when they are read);
    cheap outputs may be written by :meth:`advance` itself.  Hidden state lives in the dict
    ``self.model_state``; it is deep-copied by FMU state get/set so that a restored state is
    bit-identical.

    pythonfmu turns a Python exception into a failed FMI call; before that happens, the
    reason is logged with status error so that the host learns which parameter or which
    step failed and why.  A call out of the FMI call order (a parameter set after
    initialisation, an output set, a step before initialisation or after fmi2Terminate, a
    communication point before the end of the last step) is refused as the native FMI layer
    refuses it, with its message: the reason is logged with status error and no exception is
    raised, so that the instance stays usable; the project's front library (fmi_shim) returns
    fmi2Error for a call that logged an error.
    """

    VARIABLES: ClassVar[tuple[Variable, ...]] = ()

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        folder = resource_folder(self.resources)
        found = {v.name: read_start_value(folder, v.name) for v in self.VARIABLES if v.type == "String" and folder}
        # String start values from the FMU's resources (start_values.py), read once
        self.start_files = {name: file for name, file in found.items() if file is not None}
        self.values: dict[str, Any] = {v.name: v.start if v.start is not None else _CONVERT[v.type]()
                                       for v in self.VARIABLES}
        self.values.update({name: file.text for name, file in self.start_files.items() if file.text is not None})
        self.model_state: dict[str, Any] = {}
        self.experiment_start_time = 0.0
        self.mode = INSTANTIATED
        self.step_end = 0.0   # the end of the last step (s), or the experiment's start
        self._outputs_stale = False
        self._message_is_format = not _error_shim_present(self.resources, self.__class__.__name__)
        self._by_name = {variable.name: variable for variable in self.VARIABLES}
        for variable in self.VARIABLES:
            self.register_variable(self._fmi_variable(variable))

    def log(self, msg: str, status: Fmi2Status = Fmi2Status.ok, category: str | None = None, debug=None):
        """Log ``msg`` as text.  The host's logger takes a printf format (FMI 2.0, section 2.1.5)
        and pythonfmu's own binaries pass the message as that format, so there every '%' is
        doubled here; the project's front library doubles them itself."""
        super().log(msg.replace("%", "%%") if self._message_is_format else msg, status, category, debug)

    def _fmi_variable(self, variable: Variable):
        name, convert = variable.name, _CONVERT[variable.type]

        def getter():
            return self.values[name]

        def output_getter():
            if self._outputs_stale:
                self._outputs_stale = False
                self.publish()
                self._check_outputs()
            return self.values[name]

        def setter(value):
            self.values[name] = convert(value)

        def real_input_setter(value):
            if not math.isfinite(value):
                message = (f"{self.modelName} '{self.instance_name}': input '{name}' = {value!r} refused; "
                           f"accepted: a finite number{f' in {variable.unit}' if variable.unit else ''}")
                self.log(message, Fmi2Status.error)
                raise ValueError(message)
            self.values[name] = float(value)

        variability = {"fixed": Fmi2Variability.fixed, "continuous": Fmi2Variability.continuous,
                       "discrete": Fmi2Variability.discrete}[variable.variability]
        return _FMI_TYPES[variable.type](
            name, causality=getattr(Fmi2Causality, variable.causality), variability=variability,
            description=variable.description, start=variable.start,
            getter=output_getter if variable.causality == "output" else getter,
            setter=real_input_setter if variable.causality == "input" and variable.type == "Real" else setter)

    def _check_outputs(self) -> None:
        """Raise (logged) where an output is not a finite number: an input or parameter beyond what
        the model computes (a block velocity of 1e308 m/s) must not give NaN with fmi2OK."""
        for variable in self.VARIABLES:
            value = self.values[variable.name]
            if variable.causality == "output" and variable.type == "Real" and not math.isfinite(value):
                message = (f"{self.modelName} '{self.instance_name}': output '{variable.name}' is {value!r} at t = "
                           f"{self.step_end!r} s: the inputs or parameters are beyond what the model computes")
                self.log(message, Fmi2Status.error)
                raise ValueError(message)

    def refuse(self, message: str) -> None:
        """Log a refused call with status error; the instance stays usable."""
        self.log(message, Fmi2Status.error)

    def _settable(self, function: str, vr: int) -> bool:
        """False, after refusing the call, where value reference ``vr`` cannot be set now."""
        variable = self._by_name[self.vars[vr].name]
        if variable.causality == "output":
            self.refuse(f"{function}: '{variable.name}' is an output of {self.modelName} and cannot be set")
            return False
        if variable.causality == "parameter" and self.mode not in (INSTANTIATED, INITIALIZATION):
            self.refuse(f"{function}: parameter '{variable.name}' can be set only before the end of initialisation")
            return False
        return True

    def _set(self, function: str, setter, vrs, values) -> None:
        for vr, value in zip(vrs, values):
            if not self._settable(function, vr):
                return
            variable = self._by_name[self.vars[vr].name]
            if variable.causality == "parameter" and variable.type == "Real" and not math.isfinite(value):
                # refused at the call that sets it, as the native layer does; the instance stays usable
                self.refuse(f"{function}: parameter '{variable.name}' = {value!r} refused: not a finite number; "
                            f"accepted: a finite number{f' in {variable.unit}' if variable.unit else ''}")
                return
            setter([vr], [value])

    def set_real(self, vrs, values):
        self._set("fmi2SetReal", super().set_real, vrs, values)

    def set_integer(self, vrs, values):
        self._set("fmi2SetInteger", super().set_integer, vrs, values)

    def set_boolean(self, vrs, values):
        self._set("fmi2SetBoolean", super().set_boolean, vrs, values)

    def set_string(self, vrs, values):
        self._set("fmi2SetString", super().set_string, vrs, values)

    def setup_experiment(self, start_time, stop_time, tolerance):
        self.experiment_start_time = start_time

    def enter_initialization_mode(self):
        self.mode = INITIALIZATION

    def terminate(self):
        self.mode = TERMINATED

    def parameters(self) -> dict[str, Any]:
        """The current parameter values by name."""
        return {v.name: self.values[v.name] for v in self.VARIABLES if v.causality == "parameter"}

    def exit_initialization_mode(self):
        try:
            for name, file in self.start_files.items():
                if file.problem is not None and self.values[name] == self._by_name[name].start:
                    raise ParameterError(file_problem(name, file))
            for variable in self.VARIABLES:
                if variable.causality == "parameter":
                    check_parameter(variable, self.values[variable.name])
            self.initialize_model()
            self._outputs_stale = True
            self.mode = STEPPING
            self.step_end = self.experiment_start_time
        except ParameterError as error:
            message = with_start_files(str(error), self.start_files, self.values)
            self.log(f"{self.modelName} '{self.instance_name}': {message}", Fmi2Status.error)
            raise
        except Exception as error:
            self.log(f"{self.modelName} '{self.instance_name}': initialization failed: "
                     f"{type(error).__name__}: {error}\n{traceback.format_exc()}", Fmi2Status.error)
            raise

    def do_step(self, current_time: float, step_size: float) -> bool:
        if self.mode != STEPPING:
            where = f"fmi2DoStep: {self.modelName} '{self.instance_name}'"
            self.refuse(f"{where} is terminated (fmi2Terminate was called)" if self.mode == TERMINATED else
                        f"{where} is not initialised (call fmi2ExitInitializationMode first)")
            return True
        try:
            start, step = communication_interval(current_time, step_size)
            if round(start / TIME_RESOLUTION_S) < round(self.step_end / TIME_RESOLUTION_S):
                self.refuse(f"fmi2DoStep: {self.modelName} '{self.instance_name}': communication point "
                            f"{current_time!r} s is before the end of the last step, {self.step_end!r} s; accepted: "
                            "a point at or after it (or an FMU state set back)")
                return True
            if step > 0.0:     # a step below the grid leaves the state, outputs and time as they are
                self.advance(start, step)
                self.step_end = start + step
                self._outputs_stale = True
        except Exception as error:
            self.log(f"{self.modelName} '{self.instance_name}': step at t = {current_time:.6g} s "
                     f"failed: {type(error).__name__}: {error}", Fmi2Status.error)
            raise
        return True

    def initialize_model(self) -> None:
        raise NotImplementedError

    def advance(self, current_time: float, step_size: float) -> None:
        raise NotImplementedError

    def publish(self) -> None:
        """Write the outputs into ``self.values``; called when a host first reads an output
        after initialisation or a step, so that a step whose outputs nobody reads costs none."""

    def _get_fmu_state(self) -> dict[str, Any]:
        return {"values": dict(self.values), "model_state": copy.deepcopy(self.model_state), "mode": self.mode,
                "step_end": self.step_end}

    def _set_fmu_state(self, state: dict[str, Any]) -> None:
        self.values = dict(state["values"])
        self.model_state = copy.deepcopy(state["model_state"])
        self.mode, self.step_end = state["mode"], state["step_end"]
        self._outputs_stale = True
