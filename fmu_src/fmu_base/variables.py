"""FMI variable tables.

Each FMU declares its interface once, as a tuple of :class:`Variable`.  The slave registers
its variables from it, validates parameters against it, and the build writes units, ranges
and descriptions into ``modelDescription.xml`` from the same table.
"""
from __future__ import annotations

import importlib
import numbers
from dataclasses import dataclass
from typing import Any

TYPES = ("Real", "Integer", "Boolean", "String")
# The module of the C parameter check: hookload_physics, the package beside this one, is
# imported when a parameter is first checked (it imports this package).  Inside a pythonfmu FMU
# both are the FMU's own copies, under its private package (fmu_entry.py), which prefixes this
# module's name too.
_DRIVE_MODULE = __name__.removesuffix("fmu_base.variables") + "hookload_physics.drive"
CAUSALITIES = ("parameter", "input", "output")


class ParameterError(ValueError):
    """A parameter value outside what the model accepts; the message names it and the range."""


@dataclass(frozen=True)
class Variable:
    """One FMI scalar variable.

    ``minimum``/``maximum`` are inclusive bounds, ``above`` an exclusive lower bound (a length
    must be > 0).  ``unit`` is an SI unit string as written into the model description.
    """

    name: str
    type: str
    causality: str
    description: str
    start: Any = None
    unit: str = ""
    minimum: float | None = None
    maximum: float | None = None
    above: float | None = None

    def __post_init__(self):
        if self.type not in TYPES:
            raise ValueError(f"variable {self.name}: type {self.type!r} not in {TYPES}")
        if self.causality not in CAUSALITIES:
            raise ValueError(f"variable {self.name}: causality {self.causality!r} not in {CAUSALITIES}")
        if self.causality in ("parameter", "input") and self.start is None:
            raise ValueError(f"variable {self.name}: a {self.causality} needs a start value")

    @property
    def variability(self) -> str:
        if self.causality == "parameter":
            return "fixed"
        return "continuous" if self.type == "Real" else "discrete"

    def accepted(self) -> str:
        """The accepted range in words, for error messages."""
        if self.type == "Boolean":
            return "true or false"
        if self.type == "String":
            return "see the parameter's description"
        low = "-inf"
        bracket = "["
        if self.above is not None:
            low, bracket = f"{self.above:g}", "("
        elif self.minimum is not None:
            low = f"{self.minimum:g}"
        high = f"{self.maximum:g}]" if self.maximum is not None else "inf)"
        if bracket == "[" and low == "-inf":
            bracket = "("
        unit = f" {self.unit}" if self.unit else ""
        return f"{bracket}{low}, {high}{unit}"


def check_parameter(variable: Variable, value: Any) -> None:
    """Raise :class:`ParameterError` if ``value`` is not finite or lies outside the variable's
    range: the check and its message are C, the same function as the native FMUs'
    (``hookload_physics/parameter_check.c``, through :func:`hookload_physics.drive.parameter_problem`)."""
    if variable.type not in ("Real", "Integer"):
        return
    if not isinstance(value, numbers.Real):
        raise TypeError(f"parameter '{variable.name}' = {value!r}: accepted a number")
    drive = importlib.import_module(_DRIVE_MODULE)
    problem = drive.parameter_problem(variable.name, value, variable.minimum, variable.above, variable.maximum,
                                      variable.accepted())
    if problem is not None:
        raise ParameterError(problem)
