"""Scenario files: loading (TOML with ``extends``), schema validation and checks against the FMUs.

A scenario is a TOML file.  ``extends = "common/lab_rig.toml"`` (a path relative to the file)
makes it inherit another file: tables merge key by key, the extending file wins, and a list
(``connections``, ``checks``, ``record.variables``) is replaced whole.  Every file is checked
against :data:`SCHEMA` on its own, the merged document again with the required keys, and then
against the model descriptions of its FMUs.  Every problem becomes one line
``FILE: KEY: what is wrong; accepted: ...`` collected in a :class:`ScenarioError`.
"""
from __future__ import annotations

import copy
import difflib
import functools
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import jsonschema
from fmpy import read_model_description

from ..paths import display_path
from .references import regression_problems, trace_problems
from .units import column_name

PROJECT_MODELS = ("HookLoad", "BlockMotion", "Pump")
SCHEMES = ("gauss-seidel", "jacobi")
CHECK_KINDS = ("rms_error", "max_abs_error", "window_mean", "peak_time", "peak_position", "peak_value")
REFERENCE_KINDS = ("regression", "trace", "thesis_model")
_COMPARES_TRACES = ("rms_error", "max_abs_error")

_NAME = "^[A-Za-z_][A-Za-z0-9_]*$"
_SIGNAL = "^[A-Za-z_][A-Za-z0-9_]*\\.[^.\\s][^\\s]*$"
_SIGNAL_TEXT = "'component.variable', e.g. 'hookload.hook_load'"


def number_schema(description: str, **limits) -> dict:
    """JSON schema of a number with its description (what is accepted) and limits."""
    return {"type": "number", "description": description, **limits}


def _signal(description: str = _SIGNAL_TEXT) -> dict:
    return {"type": "string", "pattern": _SIGNAL, "description": description}


def _window(description: str) -> dict:
    return {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2,
            "description": description}


_PARAMETER_VALUE = {"type": ["number", "boolean", "string"], "description": "a number, true/false or a string"}

SCHEMA: dict = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "type": "object",
    "additionalProperties": False,
    "required": ["simulation", "components"],
    "properties": {
        "extends": {"type": "string", "description": "path of the TOML file this one inherits"},
        "title": {"type": "string", "description": "a one-line title"},
        "description": {"type": "string", "description": "free text"},
        "test_matrix": {
            "type": "object", "additionalProperties": False,
            "description": "the test's row of the thesis's table 4",
            "properties": {
                "test": {"type": "integer", "minimum": 1, "maximum": 18, "description": "an integer 1..18"},
                "motor_frequency_Hz": number_schema("motor frequency in Hz, > 0", exclusiveMinimum=0),
                "expansion": {"type": "integer", "enum": [0, 1, 2],
                              "description": "0 (none), 1 (96 cm washout) or 2 (20 cm washout)"},
                "circulation": {"type": "boolean", "description": "true or false"},
            },
        },
        "simulation": {
            "type": "object", "additionalProperties": False,
            "required": ["stop_time_s", "step_s"],
            "description": "start_time_s, stop_time_s, step_s, record_interval_s, scheme",
            "properties": {
                "start_time_s": number_schema("a number >= 0 (s)", minimum=0),
                "stop_time_s": number_schema("a number > 0 (s)", exclusiveMinimum=0),
                "step_s": number_schema("a communication step > 0 (s)", exclusiveMinimum=0),
                "record_interval_s": number_schema("a multiple of step_s, > 0 (s)", exclusiveMinimum=0),
                "scheme": {"type": "string", "enum": list(SCHEMES), "description": " or ".join(SCHEMES)},
            },
        },
        "components": {
            "type": "object", "minProperties": 1,
            "description": "one table per component, named like a Python identifier",
            "propertyNames": {"pattern": _NAME},
            "additionalProperties": {
                "type": "object", "additionalProperties": False,
                "description": "model or fmu, and parameters",
                "properties": {
                    "model": {"type": "string", "enum": list(PROJECT_MODELS),
                              "description": "one of the project's FMUs: " + ", ".join(PROJECT_MODELS)},
                    "fmu": {"type": "string", "description": "path of an FMI 2.0 co-simulation FMU"},
                    "parameters": {"type": "object", "additionalProperties": _PARAMETER_VALUE,
                                   "description": "variable name = value"},
                },
            },
        },
        "connections": {
            "type": "array",
            "description": "a list of {from = 'component.output', to = 'component.input'}",
            "items": {
                "type": "object", "additionalProperties": False, "required": ["from", "to"],
                "description": "from and to",
                "properties": {"from": _signal("'component.output'"), "to": _signal("'component.input'")},
            },
        },
        "record": {
            "type": "object", "additionalProperties": False,
            "description": "variables",
            "properties": {"variables": {"type": "array", "items": _signal(),
                                         "description": f"a list of {_SIGNAL_TEXT}"}},
        },
        "plot": {
            "type": "object", "additionalProperties": False,
            "description": "load and position",
            "properties": {"load": _signal(), "position": _signal(),
                           "title": {"type": "string", "description": "a string"}},
        },
        "references": {
            "type": "object",
            "propertyNames": {"pattern": _NAME},
            "description": "one table per reference, named like a Python identifier",
            "additionalProperties": {
                "type": "object", "additionalProperties": False,
                "description": "kind, file, ... (see scenarios/README.md)",
                "properties": {
                    "kind": {"type": "string", "enum": list(REFERENCE_KINDS),
                             "description": " or ".join(REFERENCE_KINDS)},
                    "description": {"type": "string", "description": "free text"},
                    "file": {"type": "string", "description": "path of a CSV file"},
                    "time_column": {"type": "string", "description": "the CSV's time column"},
                    "columns": {"type": "object", "additionalProperties": {"type": "string"},
                                "description": "'component.variable' = 'CSV column'"},
                    "units": {"type": "object", "additionalProperties": {"type": "string"},
                              "description": "'CSV column' = 'unit'"},
                    "step_s": number_schema("the reference run's step > 0 (s)", exclusiveMinimum=0),
                    "record_interval_s": number_schema("a multiple of step_s, > 0 (s)", exclusiveMinimum=0),
                    "signals": {"type": "array", "items": _signal(),
                                "description": f"a list of {_SIGNAL_TEXT}"},
                    "overrides": {"type": "object", "additionalProperties": _PARAMETER_VALUE,
                                  "description": "'component.parameter' = value"},
                    "sample_interval_s": number_schema("a sampling interval > 0 (s)", exclusiveMinimum=0),
                    "position": _signal(),
                    "seed": {"type": "integer", "minimum": 0, "description": "an integer >= 0"},
                },
            },
        },
        "checks": {
            "type": "array",
            "description": "a list of check tables",
            "items": {
                "type": "object", "additionalProperties": False,
                "required": ["name", "kind", "signal", "tolerance"],
                "description": "name, kind, signal, reference or value, tolerance, ...",
                "properties": {
                    "name": {"type": "string", "description": "a string"},
                    "kind": {"type": "string", "enum": list(CHECK_KINDS), "description": ", ".join(CHECK_KINDS)},
                    "signal": _signal(),
                    "reference": {"type": "string", "description": "the name of a table under [references]"},
                    "value": number_schema("a number in the signal's unit (or s, or the position's unit)"),
                    "unit": {"type": "string", "description": "the unit of value and tolerance"},
                    "tolerance": number_schema("a number >= 0", minimum=0),
                    "window": _window("[from, to] in s, or in the unit of window_signal"),
                    "window_signal": _signal(),
                    "extremum": {"type": "string", "enum": ["max", "min"], "description": "max or min"},
                    "position": _signal(),
                    "informational": {"type": "boolean", "description": "true or false"},
                    "source": {"type": "string", "description": "free text"},
                },
            },
        },
    },
}


class ScenarioError(Exception):
    """Scenario files that cannot be run; ``lines`` holds one message per problem."""

    def __init__(self, lines: Iterable[str]):
        self.lines = list(lines)
        super().__init__("\n".join(self.lines))


@dataclass(frozen=True)
class FmuVariable:
    """One variable of a component's FMU, as its model description declares it."""

    name: str
    type: str
    causality: str
    variability: str
    unit: str
    value_reference: int
    minimum: float | None
    maximum: float | None


@dataclass
class Component:
    """One FMU instance of a scenario."""

    name: str
    fmu: Path
    model: str | None
    parameters: dict[str, Any]
    variables: dict[str, FmuVariable]
    model_identifier: str
    guid: str
    generation_tool: str
    fmu_version: str


@dataclass(frozen=True)
class Connection:
    """An output of one component fed into an input of another."""

    source: str
    output: str
    target: str
    input: str


@dataclass
class Scenario:
    """A validated scenario, ready for the master."""

    name: str
    path: Path
    title: str
    description: str
    test_matrix: dict
    start_time: float
    stop_time: float
    step: float
    record_interval: float
    scheme: str
    components: dict[str, Component]
    connections: list[Connection]
    recorded: list[str]
    plot: dict
    references: dict[str, dict]
    checks: list[dict]
    document: dict = field(repr=False)
    sources: list[Path] = field(default_factory=list)

    def variable(self, signal: str) -> FmuVariable:
        component, name = signal.split(".", 1)
        return self.components[component].variables[name]

    def unit(self, signal: str) -> str:
        return self.variable(signal).unit

    def column(self, signal: str) -> str:
        """The trace column of a signal: its variable name with the unit, prefixed by the
        component when two recorded signals share a variable name."""
        component, name = signal.split(".", 1)
        shared = sum(1 for other in self.recorded if other.split(".", 1)[1] == name) > 1
        base = f"{component}_{name}" if shared else name
        return column_name(base, self.unit(signal))


# -- reading and merging ----------------------------------------------------------------------

def _key(path: Iterable) -> str:
    parts = []
    for part in path:
        if isinstance(part, int):
            parts.append(f"[{part}]")
        else:
            parts.append(("." if parts else "") + str(part))
    return "".join(parts) or "(top level)"


@dataclass
class _Document:
    """A merged scenario document and, per key path, the file that wrote it."""

    data: dict
    origin: dict[tuple, str]
    files: list[Path]

    def origin_of(self, path: tuple) -> str:
        for length in range(len(path), -1, -1):
            if path[:length] in self.origin:
                return self.origin[path[:length]]
        return self.origin[()]


def _read_toml(path: Path, named_by: str) -> dict:
    try:
        with path.open("rb") as handle:
            return tomllib.load(handle)
    except FileNotFoundError:
        raise ScenarioError([f"{named_by}: file {display_path(path)} does not exist; accepted: an existing "
                             "TOML file, its path relative to the file that names it"]) from None
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError([f"{display_path(path)}: TOML syntax error: {error}; accepted: TOML 1.0"]) from None
    except OSError as error:
        raise ScenarioError([f"{display_path(path)}: cannot be read: {error.strerror}"]) from None


def _record_origin(data: Any, path: tuple, file: str, origin: dict) -> None:
    origin[path] = file
    if isinstance(data, dict):
        for key, value in data.items():
            _record_origin(value, path + (key,), file, origin)
    elif isinstance(data, list):
        for index, value in enumerate(data):
            _record_origin(value, path + (index,), file, origin)


def _merge(base: dict, overlay: dict) -> dict:
    merged = dict(base)
    for key, value in overlay.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _merge(merged[key], value)
        else:
            merged[key] = copy.deepcopy(value)
    return merged


def _drop_origin(origin: dict, path: tuple) -> None:
    for key in [key for key in origin if key[:len(path)] == path and len(key) > len(path)]:
        del origin[key]


def _own_file_errors(data: dict, file: str) -> list[str]:
    partial = copy.deepcopy(SCHEMA)
    partial.pop("required")
    partial["properties"]["simulation"].pop("required")
    errors = sorted(jsonschema.Draft202012Validator(partial).iter_errors(data), key=lambda e: list(e.path))
    return [f"{file}: {line}" for error in errors for line in describe_schema_error(error)]


def _load(path: Path, named_by: str, chain: tuple[Path, ...]) -> _Document:
    path = path.resolve()
    if path in chain:
        cycle = " -> ".join(display_path(p) for p in (*chain, path))
        raise ScenarioError([f"{display_path(chain[-1])}: extends: the files extend each other ({cycle}); "
                             "accepted: a chain of files that ends"])
    data = _read_toml(path, named_by)
    file = display_path(path)
    problems = _own_file_errors(data, file)
    if problems:
        raise ScenarioError(problems)
    _resolve_paths(data, path.parent)
    own_origin: dict[tuple, str] = {}
    _record_origin(data, (), file, own_origin)
    if "extends" not in data:
        return _Document(data, own_origin, [path])
    base = _load(Path(data["extends"]), f"{file}: extends", (*chain, path))
    origin = dict(base.origin)
    for key_path in own_origin:
        if isinstance(_lookup(data, key_path), list):
            _drop_origin(origin, key_path)
    origin.update({key: value for key, value in own_origin.items() if key != ()})
    merged = _merge(base.data, data)
    merged.pop("extends", None)
    return _Document(merged, origin | {(): file}, [*base.files, path])


def _lookup(data: Any, path: tuple) -> Any:
    for part in path:
        data = data[part]
    return data


def _resolve_paths(data: dict, folder: Path) -> None:
    """Make every path a file names absolute, relative to that file's folder."""
    if "extends" in data:
        data["extends"] = str(folder / data["extends"])
    for component in data.get("components", {}).values():
        if isinstance(component, dict) and isinstance(component.get("fmu"), str):
            component["fmu"] = str(folder / component["fmu"])
    for reference in data.get("references", {}).values():
        if isinstance(reference, dict) and isinstance(reference.get("file"), str):
            reference["file"] = str(folder / reference["file"])


def parse_assignment(assignment: str, example: str,
                     error: type[ScenarioError] = ScenarioError) -> tuple[tuple[str, ...], Any]:
    """The key's parts and the value of a ``--set KEY=VALUE`` (VALUE read as TOML, else taken as
    text); raises ``error`` naming ``example`` for anything else."""
    key, separator, text = assignment.partition("=")
    if not separator or not key.strip():
        raise error([f"--set {assignment}: accepted: KEY=VALUE, e.g. {example}"])
    try:
        value = tomllib.loads(f"value = {text.strip()}")["value"]
    except tomllib.TOMLDecodeError:
        value = text.strip()
    return tuple(key.strip().split(".")), value


def _set_override(document: _Document, assignment: str) -> None:
    parts, value = parse_assignment(assignment, "simulation.stop_time_s=5")
    if parts[0] in ("components", "references") and len(parts) > 3 and parts[2] in ("parameters", "overrides"):
        parts = (*parts[:3], ".".join(parts[3:]))
    if isinstance(value, str) and (parts[0], parts[-1]) in (("components", "fmu"), ("references", "file")):
        value = str(Path.cwd() / value)
    table = document.data
    for part in parts[:-1]:
        table = table.setdefault(part, {})
        if not isinstance(table, dict):
            raise ScenarioError([f"--set {assignment}: {'.'.join(parts[:-1])} is not a table"])
    table[parts[-1]] = value
    document.origin[parts] = "command line --set"


# -- schema messages --------------------------------------------------------------------------

def _accepted(schema: dict) -> str:
    return schema.get("description", "see scenarios/README.md")


def describe_schema_error(error: jsonschema.ValidationError) -> list[str]:
    """One message 'KEY: problem; accepted: ...' per problem of a schema error."""
    path = tuple(error.absolute_path)
    schema = error.schema if isinstance(error.schema, dict) else {}
    if error.validator == "additionalProperties" and isinstance(error.instance, dict):
        known = list(schema.get("properties", {}))
        unknown = [key for key in error.instance if key not in known]
        return [f"{_key(path + (key,))}: unknown key; accepted: {', '.join(known)}" for key in unknown]
    if error.validator == "required":
        return [f"{_key(path)}: {error.message}; accepted: {_accepted(schema)}"]
    if error.validator == "propertyNames":
        return [f"{_key(path)}: name {error.instance!r} is not allowed; accepted: letters, digits and _, "
                "not starting with a digit"]
    value = error.instance
    shown = f"{value!r}" if not isinstance(value, (dict, list)) else type(value).__name__
    rule = {
        "type": f"has the wrong type ({type(value).__name__})",
        "enum": "is not one of the accepted values",
        "pattern": "is malformed",
        "minimum": f"is below the minimum {schema.get('minimum')}",
        "exclusiveMinimum": f"must be greater than {schema.get('exclusiveMinimum')}",
        "maximum": f"is above the maximum {schema.get('maximum')}",
        "minItems": "has too few items",
        "maxItems": "has too many items",
        "minProperties": "is empty",
    }.get(error.validator, error.message)
    return [f"{_key(path)}: {shown} {rule}; accepted: {_accepted(schema)}"]


def _schema_errors(document: _Document) -> list[str]:
    validator = jsonschema.Draft202012Validator(SCHEMA)
    lines = []
    for error in sorted(validator.iter_errors(document.data), key=lambda e: list(e.path)):
        file = document.origin_of(tuple(error.absolute_path))
        lines += [f"{file}: {line}" for line in describe_schema_error(error)]
    return lines


# -- checks against the FMUs ------------------------------------------------------------------

def _variables(model_description) -> dict[str, FmuVariable]:
    variables = {}
    for v in model_description.modelVariables:
        unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None) or ""
        minimum = float(v.min) if v.min is not None else None
        maximum = float(v.max) if v.max is not None else None
        variables[v.name] = FmuVariable(v.name, v.type, v.causality, v.variability, unit, v.valueReference,
                                     minimum, maximum)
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
        low = variable.minimum if variable.minimum is not None and variable.minimum > -1e300 else None
        high = variable.maximum if variable.maximum is not None and variable.maximum < 1e300 else None
        if (low is not None and value < low) or (high is not None and value > high):
            unit = f" {variable.unit}" if variable.unit else ""
            span = f"[{low if low is not None else '-inf'}, {high if high is not None else 'inf'}]{unit}"
            return f"{value!r} is out of range; accepted: {span}"
    return None


def _unknown_name(name: str, choices: Iterable[str], what: str) -> str:
    """'<what> 'x' does not exist; accepted: ...', listing the closest names first when there are many."""
    choices = list(choices)
    close = difflib.get_close_matches(name, choices, n=3)
    listed = ", ".join(choices) if len(choices) <= 8 or not close else f"{', '.join(close)} (closest of {len(choices)})"
    return f"{what} {name!r} does not exist; accepted: {listed or '(none)'}"


class _Checker:
    """Collects the problems of one merged document, each with the file that wrote the key."""

    def __init__(self, document: _Document):
        self.document = document
        self.lines: list[str] = []

    def problem(self, path: tuple, message: str) -> None:
        self.lines.append(f"{self.document.origin_of(path)}: {_key(path)}: {message}")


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
    if description.fmiVersion != "2.0" or description.coSimulation is None:
        checker.problem(key, f"{display_path(fmu)} is FMI {description.fmiVersion} "
                        f"{'without' if description.coSimulation is None else 'with'} co-simulation; "
                        "accepted: FMI 2.0 co-simulation")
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
                     description.guid, description.generationTool or "", description.version or "")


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
    if abs(steps - round(steps)) > 1e-6 * max(1.0, steps):
        checker.problem(("simulation", "step_s"), f"{step:g} s does not divide stop - start = {stop - start:g} s; "
                        "accepted: a step that divides the simulated time")
    ratio = interval / step
    if abs(ratio - round(ratio)) > 1e-6 * max(1.0, ratio) or round(ratio) < 1:
        checker.problem(("simulation", "record_interval_s"), f"{interval:g} s is not a multiple of step_s "
                        f"{step:g} s; accepted: k * step_s, k = 1, 2, ...")
    return start, stop, step, interval


def _unit_of(components: dict, signal: str) -> str:
    owner, name = signal.split(".", 1)
    variable = components[owner].variables.get(name)
    return variable.unit if variable else ""


def _check_references(checker: _Checker, data: dict, components: dict) -> None:
    for name, reference in data.get("references", {}).items():
        path = ("references", name)
        kind = reference.get("kind")
        if kind is None:
            checker.problem(path, f"has no kind; accepted: kind = {' or '.join(REFERENCE_KINDS)}")
            continue
        needs_file = kind in ("regression", "trace")
        if needs_file and "file" not in reference:
            checker.problem(path, "has no file; accepted: file = 'path/to/trace.csv'")
        if kind == "regression" and "file" in reference:
            for key, message in regression_problems(reference):
                checker.problem(path + key, message)
        if kind == "trace" and "file" in reference:
            if not Path(reference["file"]).is_file():
                what = "is not a file" if Path(reference["file"]).exists() else "does not exist"
                checker.problem(path + ("file",), f"{display_path(Path(reference['file']))} {what}; "
                                "accepted: a CSV file, its path relative to the file that names it")
            elif all(signal.split(".", 1)[0] in components for signal in reference.get("columns", {})):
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
        _signal_variable(checker, components, path + ("signal",), check["signal"], _ANY)
        for key in ("window_signal", "position"):
            if key in check:
                _signal_variable(checker, components, path + (key,), check[key], _ANY)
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


def _build(document: _Document, name: str, path: Path, fmu_paths: dict[str, Path]) -> Scenario:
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
    _check_references(checker, data, components)
    _check_checks(checker, data, components)
    if checker.lines:
        raise ScenarioError(checker.lines)
    return Scenario(
        name=name, path=path, title=data.get("title", name), description=data.get("description", ""),
        test_matrix=dict(data.get("test_matrix", {})), start_time=start, stop_time=stop, step=step,
        record_interval=interval, scheme=data["simulation"].get("scheme", "gauss-seidel"),
        components=components, connections=connections, recorded=recorded, plot=dict(data.get("plot", {})),
        references=copy.deepcopy(data.get("references", {})), checks=copy.deepcopy(data.get("checks", [])),
        document=data, sources=document.files)


# -- public interface -------------------------------------------------------------------------

@dataclass
class ParsedScenario:
    """A scenario file read, merged and checked against the schema, not yet against its FMUs."""

    name: str
    path: Path
    document: _Document = field(repr=False)

    @property
    def project_models(self) -> set[str]:
        return {table["model"] for table in self.document.data["components"].values() if "model" in table}


def parse(path: str | Path, overrides: Iterable[str] = ()) -> ParsedScenario:
    """Read one scenario file (and what it extends), apply ``--set`` overrides, check the schema."""
    path = Path(path)
    return with_overrides(ParsedScenario(path.stem, path.resolve(), _load(path, "command line", ())), overrides)


def with_overrides(parsed: ParsedScenario, overrides: Iterable[str]) -> ParsedScenario:
    """A copy of a parsed scenario with more ``--set`` overrides applied and the schema checked
    again; no file is read (a sweep makes its variants so)."""
    document = _Document(copy.deepcopy(parsed.document.data), dict(parsed.document.origin),
                         list(parsed.document.files))
    for assignment in overrides:
        _set_override(document, assignment)
    problems = _schema_errors(document)
    if problems:
        raise ScenarioError(problems)
    return ParsedScenario(parsed.name, parsed.path, document)


def resolve(parsed: ParsedScenario, fmu_paths: dict[str, Path]) -> Scenario:
    """Check a parsed scenario against its FMUs' model descriptions and return it ready to run;
    ``fmu_paths`` maps the project's model names to their built FMU files."""
    return _build(parsed.document, parsed.name, parsed.path, fmu_paths)


def scenario_files(arguments: Iterable[str | Path]) -> list[Path]:
    """The scenario files named: a folder stands for its ``*.toml`` files (not its subfolders)."""
    files: list[Path] = []
    problems = []
    for argument in arguments:
        path = Path(argument)
        if path.is_dir():
            found = sorted(path.glob("*.toml"))
            if not found:
                problems.append(f"{argument}: no *.toml scenario files in this folder")
            files += found
        elif path.is_file():
            files.append(path)
        else:
            problems.append(f"{argument}: no such file or folder; accepted: scenario .toml files or folders")
    if problems:
        raise ScenarioError(problems)
    return files
