"""The JSON schema of a scenario file and its messages: one line ``KEY: what is wrong; accepted: ...``
per problem."""
from __future__ import annotations

import copy
import math
from typing import TYPE_CHECKING, Any, Iterable

import jsonschema
import jsonschema.validators

if TYPE_CHECKING:
    from .loading import Document

PROJECT_MODELS = ("HookLoad", "BlockMotion", "Pump")
SCHEMES = ("gauss-seidel", "jacobi")
CHECK_KINDS = ("rms_error", "max_abs_error", "window_mean", "peak_time", "peak_position", "peak_value")
REFERENCE_KINDS = ("regression", "trace", "thesis_model")

_NAME = "^[A-Za-z_][A-Za-z0-9_]*$"
_SIGNAL = "^[A-Za-z_][A-Za-z0-9_]*\\.[^.\\s][^\\s]*$"
_SIGNAL_TEXT = "'component.variable', e.g. 'hookload.hook_load'"
INTEGER_RANGE = (-2**31, 2**31 - 1)
"""The values of an FMI 2.0 Integer (a 32-bit int)."""
MAX_STEPS = 50_000_000
"""The most communication steps a scenario may take unless its ``simulation.max_steps`` says more."""
MAX_TIME_S = 1e9
"""The largest start, stop and step time a scenario may name (s; about 32 years)."""


def number_schema(description: str, **limits) -> dict:
    """JSON schema of a number with its description (what is accepted) and limits."""
    return {"type": "number", "description": description, **limits}


def _signal(description: str = _SIGNAL_TEXT) -> dict:
    return {"type": "string", "pattern": _SIGNAL, "description": description}


def _window(description: str) -> dict:
    return {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2,
            "description": description}


_PARAMETER_VALUE = {"type": ["number", "boolean", "string"],
                    "description": "a finite number, true/false or a string"}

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
            "description": "start_time_s, stop_time_s, step_s, record_interval_s, scheme, max_steps",
            "properties": {
                "start_time_s": number_schema(f"a number >= 0 (s), at most {MAX_TIME_S:g}", minimum=0,
                                              maximum=MAX_TIME_S),
                "stop_time_s": number_schema(f"a number > 0 (s), at most {MAX_TIME_S:g}", exclusiveMinimum=0,
                                             maximum=MAX_TIME_S),
                "step_s": number_schema("a communication step > 0 (s)", exclusiveMinimum=0, maximum=MAX_TIME_S),
                "record_interval_s": number_schema("a multiple of step_s, > 0 (s)", exclusiveMinimum=0),
                "scheme": {"type": "string", "enum": list(SCHEMES), "description": " or ".join(SCHEMES)},
                "max_steps": {"type": "integer", "minimum": 1,
                              "description": f"the most communication steps the run may take, >= 1 (default "
                                             f"{MAX_STEPS:.0e})"},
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
                    "seed": {"type": "integer", "minimum": 0, "maximum": INTEGER_RANGE[1],
                             "description": f"an integer in [0, {INTEGER_RANGE[1]}]"},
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


def _finite_type(validator, types, instance, schema):
    """The keyword ``type``, where a number is a finite one: NaN and the infinities that TOML
    writes as ``nan`` and ``inf`` are refused."""
    if (isinstance(instance, float) and not math.isfinite(instance)
            and "number" in ([types] if isinstance(types, str) else types)):
        yield jsonschema.ValidationError(f"{instance!r} is not a finite number", validator="finite",
                                         validator_value=True)
        return
    yield from jsonschema.Draft202012Validator.VALIDATORS["type"](validator, types, instance, schema)


Validator = jsonschema.validators.extend(jsonschema.Draft202012Validator, {"type": _finite_type})
"""JSON schema draft 2020-12 with finite numbers only."""


def schema_errors(schema: dict, data: Any) -> list[jsonschema.ValidationError]:
    """The errors of ``data`` against ``schema`` in key order; a value that is not a finite number
    gets that one error, not also the limits it then fails."""
    errors = sorted(Validator(schema).iter_errors(data), key=lambda e: list(e.path))
    non_finite = {tuple(e.absolute_path) for e in errors if e.validator == "finite"}
    return [e for e in errors if e.validator == "finite" or tuple(e.absolute_path) not in non_finite]


def key_text(path: Iterable) -> str:
    """A key path as a scenario file writes it: ``checks[0].signal``, or ``(top level)``."""
    parts = []
    for part in path:
        if isinstance(part, int):
            parts.append(f"[{part}]")
        else:
            parts.append(("." if parts else "") + str(part))
    return "".join(parts) or "(top level)"


def _accepted(schema: dict) -> str:
    return schema.get("description", "see scenarios/README.md")


def describe_schema_error(error: jsonschema.ValidationError) -> list[str]:
    """One message 'KEY: problem; accepted: ...' per problem of a schema error."""
    path = tuple(error.absolute_path)
    schema = error.schema if isinstance(error.schema, dict) else {}
    if error.validator == "additionalProperties" and isinstance(error.instance, dict):
        known = list(schema.get("properties", {}))
        unknown = [key for key in error.instance if key not in known]
        return [f"{key_text(path + (key,))}: unknown key; accepted: {', '.join(known)}" for key in unknown]
    if error.validator == "required":
        return [f"{key_text(path)}: {error.message}; accepted: {_accepted(schema)}"]
    if error.validator == "propertyNames":
        return [f"{key_text(path)}: name {error.instance!r} is not allowed; accepted: letters, digits and _, "
                "not starting with a digit"]
    value = error.instance
    shown = f"{value!r}" if not isinstance(value, (dict, list)) else type(value).__name__
    rule = {
        "type": f"has the wrong type ({type(value).__name__})",
        "finite": "is not a finite number",
        "enum": "is not one of the accepted values",
        "pattern": "is malformed",
        "minimum": f"is below the minimum {schema.get('minimum')}",
        "exclusiveMinimum": f"must be greater than {schema.get('exclusiveMinimum')}",
        "maximum": f"is above the maximum {schema.get('maximum')}",
        "minItems": "has too few items",
        "maxItems": "has too many items",
        "minProperties": "is empty",
        "oneOf": ("is not a finite number" if any(sub.validator == "finite" for sub in error.context)
                  else "is not one of the accepted values"),
    }.get(error.validator, error.message)
    return [f"{key_text(path)}: {shown} {rule}; accepted: {_accepted(schema)}"]


def document_errors(document: Document) -> list[str]:
    """The schema's messages on a merged document, each with the file that wrote the key."""
    lines = []
    for error in schema_errors(SCHEMA, document.data):
        file = document.origin_of(tuple(error.absolute_path))
        lines += [f"{file}: {line}" for line in describe_schema_error(error)]
    return lines


def own_file_errors(data: dict, file: str) -> list[str]:
    """The schema's messages on one file by itself, where the keys it may inherit are not required."""
    partial = copy.deepcopy(SCHEMA)
    partial.pop("required")
    partial["properties"]["simulation"].pop("required")
    return [f"{file}: {line}" for error in schema_errors(partial, data) for line in describe_schema_error(error)]
