"""A scenario ready for the master: its components (FMU instances with their variables),
connections and recorded signals; and the error of scenario files that cannot be run."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

from .units import column_name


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
    fmi_version: str = "2.0"   # of the FMU's model description: "2.0" or "3.0"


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
    written_stop_time: float | None = None
    """The stop time the scenario files give; ``stop_time`` is earlier when an override shortened the run."""

    @property
    def shortened(self) -> bool:
        """Whether an override made the run end before the scenario files' stop time."""
        return self.written_stop_time is not None and self.stop_time < self.written_stop_time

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
