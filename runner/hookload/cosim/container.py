"""A scenario's whole system as one FMI 2.0 co-simulation FMU, for hosts that take a single FMU.

The FMU is fmpy's container FMU (``fmpy.container_fmu``, a compiled co-simulation master shipped
with fmpy): the scenario's FMUs go under ``resources/``, their connections into
``resources/container.json``, and the container's own variables are

- every parameter of every component, named ``<component>.<parameter>``, starting at the
  scenario's value (or the FMU's default), so that a host can change any of them;
- every output of every component, ``<component>.<output>``;
- every input that no connection feeds, ``<component>.<input>``, as an input of the container.

The container steps the components one after the other from the outputs of the last
communication point (Jacobi), as ``hookload run --set simulation.scheme="jacobi"`` does.

Two details of fmpy 0.3.32's container are handled here: it reads value reference 0 as its time
(so the first variable is ``time``, independent), and it needs the connections' types in its own
names (``Float64``, ``Int32``).
"""
from __future__ import annotations

import shutil
import tempfile
import uuid
from pathlib import Path
from typing import Iterable

import attrs
from fmpy import read_model_description
from fmpy.container_fmu import Configuration
from fmpy.container_fmu.cli import create_container_fmu
from fmpy.container_fmu.config import Component as ContainerComponent
from fmpy.container_fmu.config import Connection as ContainerConnection
from fmpy.model_description import CoSimulation, DefaultExperiment, ModelDescription, ModelVariable, Unknown

from ..atomic import write_with
from ..scenarios.scenario import Scenario
from .ssp import scenario_for_export

_CONTAINER_TYPES = {"Real": "Float64", "Integer": "Int32", "Enumeration": "Int32"}


def _start_text(variable_type: str, value) -> str:
    """A start value as the container's configuration wants it: text."""
    if variable_type == "Boolean":
        return "true" if value in (True, 1, "true", "1") else "false"
    if variable_type == "Real":
        return repr(float(value))
    return str(value)


def _variable(name: str, like: ModelVariable, causality: str, variability: str, start=None,
              initial: str | None = None) -> ModelVariable:
    variable = ModelVariable(name=name, type=like.type, causality=causality, variability=variability,
                             initial=initial, description=like.description)
    variable.start = start
    variable.unit = like.unit
    return variable


def configuration(scenario: Scenario) -> Configuration:
    """The container's configuration for a resolved scenario."""
    components, described = {}, {}
    for name, component in scenario.components.items():
        description = read_model_description(str(component.fmu))
        described[name] = {v.name: v for v in description.modelVariables}
        components[name] = ContainerComponent(name=name, filename=Path(component.fmu), modelDescription=description)
    time = ModelVariable(name="time", type="Real", causality="independent", variability="continuous",
                         description="Simulation time")
    variables, mappings, outputs = [time], {}, []
    fed = {(c.target, c.input) for c in scenario.connections}
    for name, component in scenario.components.items():
        for inner in described[name].values():
            label = f"{name}.{inner.name}"
            if inner.causality == "parameter":
                value = component.parameters.get(inner.name, inner.start)
                outer = _variable(label, inner, "parameter", inner.variability or "fixed",
                                  _start_text(inner.type, value), "exact")
            elif inner.causality == "output":
                outer = _variable(label, inner, "output", inner.variability or "continuous")
                outputs.append(outer)
            elif inner.causality == "input" and (name, inner.name) not in fed:
                outer = _variable(label, inner, "input", inner.variability or "continuous",
                                  _start_text(inner.type, inner.start))
            else:
                continue
            variables.append(outer)
            mappings[outer] = [(components[name], inner)]
    connections = []
    for c in scenario.connections:
        source = described[c.source][c.output]
        source = attrs.evolve(source, type=_CONTAINER_TYPES.get(source.type, source.type))
        connections.append(ContainerConnection(startElement=components[c.source], startConnectors=[source],
                                               endElement=components[c.target],
                                               endConnectors=[described[c.target][c.input]]))
    token = "{" + str(uuid.uuid4()) + "}"
    description = ModelDescription(fmiVersion="2.0", modelName=scenario.name, instantiationToken=token,
                                   description=f"Scenario {scenario.name} as one FMU (fmpy container FMU)",
                                   generationTool="hookload export-fmu")
    description.guid = token
    description.coSimulation = CoSimulation(modelIdentifier="container_fmu", fixedInternalStepSize=scenario.step)
    description.defaultExperiment = DefaultExperiment(startTime=repr(scenario.start_time),
                                                      stopTime=repr(scenario.stop_time), stepSize=repr(scenario.step))
    units = {}
    for component in components.values():
        for unit in component.modelDescription.unitDefinitions:
            units.setdefault(unit.name, unit)
    description.unitDefinitions = list(units.values())
    description.modelVariables = variables
    description.outputs = [Unknown(index=variables.index(v) + 1, variable=v) for v in outputs]
    description.initialUnknowns = list(description.outputs)
    return Configuration(parallelDoStep=False, modelDescription=description, components=list(components.values()),
                         connections=connections, variableMappings=mappings)


def write_container(scenario: Scenario, out_file: str | Path) -> Path:
    """Write the container FMU of a resolved scenario to ``out_file`` atomically."""
    config = configuration(scenario)

    def writer(temporary: Path) -> None:
        with tempfile.TemporaryDirectory(prefix="hookload_container_") as work:
            built, tree = Path(work) / "container.fmu", Path(work) / "tree"
            tree.mkdir()
            create_container_fmu(config, tree, built)
            shutil.copyfile(built, temporary)

    return write_with(out_file, writer)


def export_container(scenario_path: str | Path, out_file: str | Path, overrides: Iterable[str] = (),
                     fmu_dir: str | Path = "build", native: bool = False) -> Path:
    """Export the scenario file (with ``--set`` style ``overrides``) as one container FMU at
    ``out_file``; the project's FMUs are built into ``fmu_dir`` if missing or stale (with
    ``native``, the native FMUs of ``fmu_dir``/native are packed).  Raises
    :class:`ScenarioError` for a scenario that does not validate."""
    return write_container(scenario_for_export(scenario_path, overrides, fmu_dir, native), out_file)
