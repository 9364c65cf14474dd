"""Resolving a parsed scenario against its FMUs' model descriptions: every component, connection,
recorded signal, reference and check is checked against the variables the FMUs declare, and
the result is a :class:`~.scenario.Scenario` ready to run."""
from __future__ import annotations

import copy
import difflib
import functools
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable

from fmpy import read_model_description

from ..paths import display_path
from .references import regression_problems, trace_problems
from .scenario import Component, Connection, FmuVariable, Scenario, ScenarioError
from .schema import INTEGER_RANGE, MAX_STEPS, PROJECT_MODELS, REFERENCE_KINDS, key_text
from .units import UnitError, alike, conversion_factor, is_known

if TYPE_CHECKING:
    from .loading import Document, ParsedScenario

_COMPARES_TRACES = ("rms_error", "max_abs_error")


# The FMI 3.0 types of the project's FMI 3.0 FMUs under the FMI 2.0 names the scenarios use.
_FMI3_TYPES = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean", "String": "String"}


def _variables(model_description) -> dict[str, FmuVariable]:
    """The variables of an FMI 2.0 or 3.0 model description, typed by their FMI 2.0 names (FMI
    3.0's independent time is none of them)."""
    variables = {}
    fmi3 = model_description.fmiVersion == "3.0"
    for v in model_description.modelVariables:
        if v.causality == "independent":
            continue
        unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None) or ""
        minimum = float(v.min) if v.min is not None else None
        maximum = float(v.max) if v.max is not None else None
        variables[v.name] = FmuVariable(v.name, _FMI3_TYPES.get(v.type, v.type) if fmi3 else v.type, v.causality,
                                     v.variability, unit, v.valueReference, minimum, maximum)
    return variables


_PYTHON_TYPES = {"Real": (int, float), "Integer": (int,), "Boolean": (bool,), "String": (str,),
                 "Enumeration": (int,)}


def _parameter_problem(variable: FmuVariable, value: Any) -> str | None:
    if variable.causality not in ("parameter", "input"):
        return f"is a {variable.causality} of the FMU; accepted: a parameter or an input"
    if variable.variability == "constant":
        return "is a constant of the FMU and cannot be set; accepted: a parameter or an input"
    accepted = _PYTHON_TYPES.get(variable.type, ())
    if isinstance(value, bool) and variable.type != "Boolean" or not isinstance(value, accepted):
        words = {"Real": "a number", "Integer": "an integer", "Boolean": "true or false", "String": "a string"}
        return f"{value!r} has the wrong type; accepted: {words.get(variable.type, variable.type)}"
    if variable.type in ("Real", "Integer"):
        if not math.isfinite(value):
            return f"{value!r} is not finite; accepted: a finite number"
        if variable.type == "Integer" and not INTEGER_RANGE[0] <= value <= INTEGER_RANGE[1]:
            return (f"{value!r} does not fit the FMU's 32-bit Integer; accepted: an integer in "
                    f"[{INTEGER_RANGE[0]}, {INTEGER_RANGE[1]}]")
        low = variable.minimum if variable.minimum is not None and variable.minimum > -1e300 else None
        high = variable.maximum if variable.maximum is not None and variable.maximum < 1e300 else None
        if (low is not None and value < low) or (high is not None and value > high):
            unit = f" {variable.unit}" if variable.unit else ""
            span = f"[{low if low is not None else '-inf'}, {high if high is not None else 'inf'}]{unit}"
            return f"{value!r} is out of range; accepted: {span}"
    if variable.type == "String" and "\0" in value:
        # FMI passes a String as C text, which ends at its first NUL: the FMU would see less.
        return (f"has a NUL character at position {value.index(chr(0))}, where the FMU's text would end; "
                "accepted: text without NUL")
    return None


def _unknown_name(name: str, choices: Iterable[str], what: str) -> str:
    """'<what> 'x' does not exist; accepted: ...', listing the closest names first when there are many."""
    choices = list(choices)
    close = difflib.get_close_matches(name, choices, n=3)
    listed = ", ".join(choices) if len(choices) <= 8 or not close else f"{', '.join(close)} (closest of {len(choices)})"
    return f"{what} {name!r} does not exist; accepted: {listed or '(none)'}"


class _Checker:
    """Collects the problems of one merged document, each with the file that wrote the key."""

    def __init__(self, document: Document):
        self.document = document
        self.lines: list[str] = []

    def problem(self, path: tuple, message: str) -> None:
        self.lines.append(f"{self.document.origin_of(path)}: {key_text(path)}: {message}")


@functools.lru_cache(maxsize=16)
def _model_description(path: str, modified_ns: int, size: int):
    """An FMU's model description, read once for each version of the file (a sweep resolves
    every variant against the same FMUs)."""
    return read_model_description(path)


def _load_component(checker: _Checker, name: str, table: dict, fmu_paths: dict[str, Path]) -> Component | None:
    path = ("components", name)
    if ("model" in table) == ("fmu" in table):
        checker.problem(path, "needs exactly one of 'model' (a project FMU) and 'fmu' (a path); accepted: "
                        f"model = one of {', '.join(PROJECT_MODELS)}, or fmu = 'path/to/file.fmu'")
        return None
    model = table.get("model")
    fmu = fmu_paths.get(model) if model else Path(table["fmu"])
    key = path + (("model",) if model else ("fmu",))
    if fmu is None or not fmu.is_file():
        checker.problem(key, f"FMU {display_path(fmu) if fmu else model} does not exist; accepted: an FMI 2.0 "
                        "co-simulation FMU file, its path relative to the scenario file")
        return None
    try:
        status = fmu.stat()
        description = _model_description(str(fmu.resolve()), status.st_mtime_ns, status.st_size)
    except Exception as error:
        checker.problem(key, f"{display_path(fmu)} is not a readable FMU ({error}); accepted: an FMI 2.0 "
                        "co-simulation FMU")
        return None
    if description.fmiVersion not in ("2.0", "3.0") or description.coSimulation is None:
        checker.problem(key, f"{display_path(fmu)} is FMI {description.fmiVersion} "
                        f"{'without' if description.coSimulation is None else 'with'} co-simulation; "
                        "accepted: FMI 2.0 or 3.0 co-simulation")
        return None
    unknown_types = [v.name for v in description.modelVariables if description.fmiVersion == "3.0"
                     and v.causality != "independent" and v.type not in _FMI3_TYPES]
    if unknown_types:
        checker.problem(key, f"{display_path(fmu)} has FMI 3.0 variables of types the runner does not exchange "
                        f"({', '.join(unknown_types[:5])}); accepted: Float64, Int32, Boolean and String")
        return None
    variables = _variables(description)
    parameters = table.get("parameters", {})
    for parameter, value in parameters.items():
        variable = variables.get(parameter)
        if variable is None:
            settable = [v.name for v in variables.values() if v.causality in ("parameter", "input")]
            checker.problem(path + ("parameters", parameter),
                            _unknown_name(parameter, settable, f"{fmu.name} has no variable; variable"))
            continue
        problem = _parameter_problem(variable, value)
        if problem:
            checker.problem(path + ("parameters", parameter), problem)
    return Component(name, fmu, model, dict(parameters), variables, description.coSimulation.modelIdentifier,
                     description.guid, description.generationTool or "", description.version or "",
                     description.fmiVersion)


def _signal_variable(checker: _Checker, components: dict, path: tuple, signal: str,
                     causalities: tuple[str, ...] = ("output",)) -> FmuVariable | None:
    component, name = signal.split(".", 1)
    if component not in components:
        checker.problem(path, _unknown_name(component, components, "component"))
        return None
    variables = components[component].variables
    if name not in variables:
        choices = [v.name for v in variables.values() if v.causality in causalities]
        checker.problem(path, _unknown_name(name, choices, f"{component} ({components[component].fmu.name}) "
                                            "has no variable; variable"))
        return None
    variable = variables[name]
    if variable.causality not in causalities:
        checker.problem(path, f"{signal} is a {variable.causality}; accepted: a variable of causality "
                        f"{' or '.join(causalities)}")
        return None
    return variable


def _check_connections(checker: _Checker, data: dict, components: dict) -> list[Connection]:
    connections, fed = [], {}
    for index, entry in enumerate(data.get("connections", [])):
        path = ("connections", index)
        output = _signal_variable(checker, components, path + ("from",), entry["from"], ("output",))
        target = _signal_variable(checker, components, path + ("to",), entry["to"], ("input",))
        if output is None or target is None:
            continue
        if output.type not in _NUMERIC or target.type not in _NUMERIC:
            checker.problem(path, f"{entry['from']} is {output.type}, {entry['to']} is {target.type}; "
                            "accepted: Real, Integer or Boolean variables")
            continue
        if output.type != target.type:
            checker.problem(path, f"{entry['from']} is {output.type}, {entry['to']} is {target.type}; "
                            "accepted: an output and an input of the same type")
            continue
        if output.unit and target.unit and output.unit != target.unit:
            checker.problem(path, f"{entry['from']} is in {output.unit}, {entry['to']} in {target.unit}; "
                            "accepted: an output and an input of the same unit")
            continue
        if entry["to"] in fed:
            checker.problem(path + ("to",), f"{entry['to']} is already fed by {fed[entry['to']]}; "
                            "accepted: one connection per input")
            continue
        fed[entry["to"]] = entry["from"]
        source, source_var = entry["from"].split(".", 1)
        target_name, target_var = entry["to"].split(".", 1)
        if source == target_name:
            checker.problem(path, "connects a component to itself; accepted: two different components")
            continue
        connections.append(Connection(source, source_var, target_name, target_var))
    return connections


_ANY = ("output", "input", "parameter", "calculatedParameter", "local", "independent")
_NUMERIC = ("Real", "Integer", "Boolean", "Enumeration")


def _check_simulation(checker: _Checker, simulation: dict) -> tuple[float, float, float, float]:
    start = float(simulation.get("start_time_s", 0.0))
    stop = float(simulation["stop_time_s"])
    step = float(simulation["step_s"])
    interval = float(simulation.get("record_interval_s", step))
    if stop <= start:
        checker.problem(("simulation", "stop_time_s"), f"{stop:g} is not after start_time_s {start:g}; "
                        "accepted: a number > start_time_s (s)")
    steps = (stop - start) / step
    limit = simulation.get("max_steps", MAX_STEPS)
    if steps > limit:
        checker.problem(("simulation", "stop_time_s"), f"(stop_time_s - start_time_s) / step_s = {steps:.3g} "
                        f"steps is above the limit of {limit:.3g}; accepted: at most {limit} steps, or a higher "
                        "simulation.max_steps (e.g. --set simulation.max_steps=N)")
    elif abs(steps - round(steps)) > 1e-6 * max(1.0, steps):
        checker.problem(("simulation", "step_s"), f"{step:g} s does not divide stop - start = {stop - start:g} s; "
                        "accepted: a step that divides the simulated time")
    ratio = interval / step
    if not math.isfinite(ratio) or abs(ratio - round(ratio)) > 1e-6 * max(1.0, ratio) or round(ratio) < 1:
        checker.problem(("simulation", "record_interval_s"), f"{interval:g} s is not a multiple of step_s "
                        f"{step:g} s; accepted: k * step_s, k = 1, 2, ...")
    return start, stop, step, interval


def _unit_of(components: dict, signal: str) -> str:
    owner, name = signal.split(".", 1)
    variable = components[owner].variables.get(name)
    return variable.unit if variable else ""


def _check_references(checker: _Checker, data: dict, components: dict, read_files: bool = True) -> None:
    """The references' tables checked; with ``read_files`` their files' rows too."""
    for name, reference in data.get("references", {}).items():
        path = ("references", name)
        kind = reference.get("kind")
        if kind is None:
            checker.problem(path, f"has no kind; accepted: kind = {' or '.join(REFERENCE_KINDS)}")
            continue
        needs_file = kind in ("regression", "trace")
        if needs_file and "file" not in reference:
            checker.problem(path, "has no file; accepted: file = 'path/to/trace.csv'")
        if kind == "regression" and "file" in reference and read_files:
            for key, message in regression_problems(reference):
                checker.problem(path + key, message)
        if kind == "trace" and "file" in reference:
            if not Path(reference["file"]).is_file():
                what = "is not a file" if Path(reference["file"]).exists() else "does not exist"
                checker.problem(path + ("file",), f"{display_path(Path(reference['file']))} {what}; "
                                "accepted: a CSV file, its path relative to the file that names it")
            elif read_files and all(signal.split(".", 1)[0] in components for signal in reference.get("columns", {})):
                for key, message in trace_problems(reference, functools.partial(_unit_of, components)):
                    checker.problem(path + key, message)
        for index, signal in enumerate(reference.get("signals", [])):
            _signal_variable(checker, components, path + ("signals", index), signal, _ANY)
        for signal in reference.get("columns", {}):
            _signal_variable(checker, components, path + ("columns", signal), signal, _ANY)
        if "position" in reference:
            _signal_variable(checker, components, path + ("position",), reference["position"], _ANY)
        for target, value in reference.get("overrides", {}).items():
            component, _, parameter = target.partition(".")
            if component not in components or parameter not in components[component].variables:
                checker.problem(path + ("overrides", target), f"{target!r} does not name a component's "
                                "parameter; accepted: 'component.parameter'")
                continue
            problem = _parameter_problem(components[component].variables[parameter], value)
            if problem:
                checker.problem(path + ("overrides", target), problem)
        if kind == "thesis_model":
            matrix = data.get("test_matrix", {})
            if "circulation" not in matrix or "expansion" not in matrix:
                checker.problem(path, "a thesis_model reference needs test_matrix.circulation and "
                                "test_matrix.expansion; accepted: a scenario of the 18-test matrix")


def _check_checks(checker: _Checker, data: dict, components: dict) -> None:
    references = data.get("references", {})
    for index, check in enumerate(data.get("checks", [])):
        path = ("checks", index)
        measured = {"signal": _signal_variable(checker, components, path + ("signal",), check["signal"], _ANY)}
        for key in ("window_signal", "position"):
            if key in check:
                measured[key] = _signal_variable(checker, components, path + (key,), check[key], _ANY)
        if "unit" in check:
            _check_unit(checker, path + ("unit",), check, measured)
        if "reference" in check and check["reference"] not in references:
            checker.problem(path + ("reference",), _unknown_name(check["reference"], references, "reference"))
        kind = check["kind"]
        if kind in _COMPARES_TRACES and "reference" not in check:
            checker.problem(path, f"a {kind} check needs a reference; accepted: reference = one of "
                            f"{', '.join(references) or '(no references defined)'}")
        if kind not in _COMPARES_TRACES and ("reference" in check) == ("value" in check):
            checker.problem(path, f"a {kind} check needs exactly one of reference and value; accepted: "
                            "reference = NAME or value = NUMBER")
        if kind in _COMPARES_TRACES and "value" in check:
            checker.problem(path + ("value",), f"a {kind} check compares with a reference trace; accepted: "
                            "reference = NAME")
        if kind == "peak_position" and "position" not in check:
            checker.problem(path, "a peak_position check needs position = 'component.variable'; accepted: "
                            "e.g. position = 'hookload.string_travel'")
        if "window" in check and not check["window"][0] < check["window"][1]:
            checker.problem(path + ("window",), f"{check['window']} is empty; accepted: [from, to] with from < to")


def _check_unit(checker: _Checker, path: tuple, check: dict, measured: dict) -> None:
    """A check's ``unit`` must convert from the unit of what it measures: s for peak_time, the
    position's unit for peak_position, else the signal's."""
    if check["kind"] == "peak_time":
        natural, what = "s", "a peak_time check's time"
    else:
        key = "position" if check["kind"] == "peak_position" else "signal"
        if measured.get(key) is None:
            return
        natural, what = measured[key].unit, check[key]
    try:
        conversion_factor(natural, check["unit"])
    except UnitError:
        same = alike(natural) if is_known(natural or "1") else [natural or "1"]
        checker.problem(path, f"{check['unit']!r} is not a unit {what} ({natural or 'dimensionless'}) converts "
                        f"to; accepted: {', '.join(same)}")


def _recorded(data: dict) -> list[str]:
    signals = list(data.get("record", {}).get("variables", []))
    extra = [data.get("plot", {}).get(key) for key in ("load", "position")]
    for check in data.get("checks", []):
        extra += [check.get("signal"), check.get("window_signal"), check.get("position")]
    for reference in data.get("references", {}).values():
        extra += [reference.get("position"), *reference.get("signals", []), *reference.get("columns", {})]
    for signal in extra:
        if signal and signal not in signals:
            signals.append(signal)
    return signals


def _build(document: Document, name: str, path: Path, fmu_paths: dict[str, Path], read_references: bool = True
           ) -> Scenario:
    data = document.data
    checker = _Checker(document)
    components = {}
    for component_name, table in data["components"].items():
        component = _load_component(checker, component_name, table, fmu_paths)
        if component is not None:
            components[component_name] = component
    if len(components) < len(data["components"]):
        raise ScenarioError(checker.lines)
    connections = _check_connections(checker, data, components)
    recorded = _recorded(data)
    for signal in recorded:
        owner, variable_name = signal.split(".", 1)
        variable = components.get(owner) and components[owner].variables.get(variable_name)
        if variable and variable.type not in _NUMERIC:
            checker.problem(("record",), f"{signal} is a {variable.type} variable; accepted: Real, Integer or "
                            "Boolean variables")
    for index, signal in enumerate(data.get("record", {}).get("variables", [])):
        _signal_variable(checker, components, ("record", "variables", index), signal, _ANY)
    for key, signal in data.get("plot", {}).items():
        if key != "title":
            _signal_variable(checker, components, ("plot", key), signal, _ANY)
    start, stop, step, interval = _check_simulation(checker, data["simulation"])
    _check_references(checker, data, components, read_references)
    _check_checks(checker, data, components)
    if checker.lines:
        raise ScenarioError(checker.lines)
    return Scenario(
        name=name, path=path, title=data.get("title", name), description=data.get("description", ""),
        test_matrix=dict(data.get("test_matrix", {})), start_time=start, stop_time=stop, step=step,
        record_interval=interval, scheme=data["simulation"].get("scheme", "gauss-seidel"),
        components=components, connections=connections, recorded=recorded, plot=dict(data.get("plot", {})),
        references=copy.deepcopy(data.get("references", {})), checks=copy.deepcopy(data.get("checks", [])),
        document=data, sources=document.files, written_stop_time=_written_stop_time(document, stop))


def _written_stop_time(document: Document, stop: float) -> float:
    """The stop time the scenario files give, before any ``--set`` or ``--stop-time`` override."""
    written = document.written.get(("simulation", "stop_time_s"), stop)
    return float(written) if isinstance(written, (int, float)) and not isinstance(written, bool) else stop


def resolve(parsed: ParsedScenario, fmu_paths: dict[str, Path], read_references: bool = True) -> Scenario:
    """Check a parsed scenario against its FMUs' model descriptions and return it ready to run;
    ``fmu_paths`` maps the project's model names to their built FMU files.  Without
    ``read_references`` the reference files' rows are not read (a run that writes its trace alone,
    of a scenario its command resolved with them already)."""
    return _build(parsed.document, parsed.name, parsed.path, fmu_paths, read_references)
