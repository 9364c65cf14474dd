"""A scenario's whole system as one FMI 2.0 co-simulation FMU, for hosts that take a single FMU.

The FMU's binary is the project's own co-simulation master, ``fmu_src/fmi_container/container.c``,
compiled for every platform all the scenario's FMUs carry whose C compiler is here: the
scenario's FMUs go unpacked under ``resources/``, their connections, start values and the
container's variables into ``resources/container.txt`` (data only: numbers, and text as
hexadecimal bytes), and the container's own variables are

- every parameter of every component, named ``<component>.<parameter>``, starting at the
  scenario's value (or the FMU's default), so that a host can change any of them;
- every output of every component, ``<component>.<output>``;
- every input that no connection feeds, ``<component>.<input>``, as an input of the container.

The container steps the components one after the other from the outputs of the last
communication point (Jacobi), as ``hookload run --set simulation.scheme="jacobi"`` does, at the
scenario's step; a communication step of any length >= 0 is taken as whole steps and a shorter
last one, as the components take it (one below their 1 ns grid as no step).  Its first variable
is the time (independent), as in fmpy's container FMU, whose configuration classes describe it.
"""
from __future__ import annotations

import hashlib
import logging
import shutil
import tempfile
import uuid
import zipfile
from pathlib import Path
from typing import Iterable

from fmpy import read_model_description
from fmpy.container_fmu import Configuration
from fmpy.container_fmu.config import Component as ContainerComponent
from fmpy.container_fmu.config import Connection as ContainerConnection
from fmpy.model_description import CoSimulation, DefaultExperiment, ModelDescription, ModelVariable, Unknown
from fmpy.model_description import write_model_description

import hookload_fmu_src

from ..atomic import write_with
from ..fmus import build, native_build, platforms
from ..fmus.build import FmuBuildError
from ..scenarios.scenario import Scenario

log = logging.getLogger(__name__)
MODEL_IDENTIFIER = "container"
CONTAINER_SOURCE = Path(hookload_fmu_src.__file__).resolve().parent / "fmi_container" / "container.c"
DESCRIPTION_FILE = "container.txt"      # resources/: read by container.c
VERSION = 1
_LETTERS = {"Real": "R", "Integer": "I", "Enumeration": "I", "Boolean": "B", "String": "S"}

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
        connections.append(ContainerConnection(startElement=components[c.source], startConnectors=[source],
                                               endElement=components[c.target],
                                               endConnectors=[described[c.target][c.input]]))
    token = "{" + str(uuid.uuid4()) + "}"
    description = ModelDescription(fmiVersion="2.0", modelName=scenario.name, instantiationToken=token,
                                   description=f"Scenario {scenario.name} as one FMU (container FMU)",
                                   generationTool="hookload export-fmu")
    description.guid = token
    description.coSimulation = CoSimulation(modelIdentifier=MODEL_IDENTIFIER,
                                            canHandleVariableCommunicationStepSize=True)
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


def _hex(text: str) -> str:
    return text.encode("utf-8").hex()


def _number(variable_type: str, text: str) -> str:
    """A start value in the description file: a number, or a String's text in hexadecimal."""
    if variable_type == "String":
        return _hex(text)
    if variable_type == "Boolean":
        return "1" if text == "true" else "0"
    return repr(float(text)) if variable_type == "Real" else str(int(text))


def description_text(config: Configuration, step: float) -> str:
    """``resources/container.txt`` (its format: the top of fmu_src/fmi_container/container.c)."""
    index = {component.name: position for position, component in enumerate(config.components)}
    lines = [f"hookload-container {VERSION}", f"step {step!r}"]
    for component in config.components:
        lines.append(f"part {_hex(component.name)} {_hex(component.name)} "
                     f"{_hex(component.modelDescription.coSimulation.modelIdentifier)} "
                     f"{_hex(component.modelDescription.guid)}")
    for reference, variable in enumerate(config.modelDescription.modelVariables):
        if reference == 0:
            continue
        ((component, inner),) = config.variableMappings[variable]
        lines.append(f"variable {reference} {index[component.name]} {_LETTERS[inner.type]} {inner.valueReference}")
        if variable.start is not None:
            lines.append(f"start {index[component.name]} {_LETTERS[inner.type]} {inner.valueReference} "
                         f"{_number(inner.type, variable.start)}")
    for connection in config.connections:
        (output,), (input_,) = connection.startConnectors, connection.endConnectors
        lines.append(f"connection {index[connection.startElement.name]} {output.valueReference} "
                     f"{index[connection.endElement.name]} {input_.valueReference} {_LETTERS[input_.type]}")
    return "\n".join(lines) + "\n"


def shipped_binary() -> Path:
    """Where the wheel ships the container's linux64 binary (setup.py, :func:`ship_binary`),
    named after a digest of its sources, so that an installed package needs no C compiler."""
    digest = hashlib.sha256(CONTAINER_SOURCE.read_bytes())
    for header in build.FMI2_HEADERS:
        digest.update((build.FMI2_HEADER_FOLDER / header).read_bytes())
    return Path(__file__).resolve().with_name(f"container_{digest.hexdigest()[:16]}.so")


def _compile(names: tuple[str, ...], folder: Path) -> list[Path]:
    """The container's binaries for the platforms ``names``, compiled in ``folder``."""
    sources = folder / "sources"
    sources.mkdir(parents=True)
    shutil.copyfile(CONTAINER_SOURCE, sources / CONTAINER_SOURCE.name)
    for header in build.FMI2_HEADERS:
        shutil.copyfile(build.FMI2_HEADER_FOLDER / header, sources / header)
    binaries = [(name, platforms.PLATFORMS[name].architectures,
                 folder / "binaries" / name / platforms.PLATFORMS[name].library_name(MODEL_IDENTIFIER))
                for name in names]
    native_build.compile_binaries(sources, binaries)
    return [binary for _, _, binary in binaries]


def ship_binary() -> Path:
    """Compile the container's linux64 binary to :func:`shipped_binary` (the wheel's build)."""
    with tempfile.TemporaryDirectory(prefix="hookload_container_") as work:
        (binary,) = _compile((platforms.HOST,), Path(work))
        shutil.copyfile(binary, shipped_binary())
    return shipped_binary()


def container_binaries(config: Configuration, folder: Path) -> list[Path]:
    """The container's binaries, in ``folder``/binaries/<platform>/, for every platform all the
    components carry a binary for: compiled where its C compiler is here, linux64 otherwise the
    wheel's (the others logged as left out); raises :class:`FmuBuildError` if there is none."""
    common = [name for name in platforms.PLATFORMS
              if all(name in native_build.fmu_platforms(Path(c.filename)) for c in config.components)]
    buildable, shipped = [], []
    for name in common:
        try:
            platforms.compiler_commands(platforms.PLATFORMS[name])
            buildable.append(name)
        except FmuBuildError as error:
            if name == platforms.HOST and shipped_binary().is_file():
                shipped.append(name)
            else:
                log.warning("the container FMU gets no %s binary: %s", name, error)
    if not buildable and not shipped:
        raise FmuBuildError(f"the container FMU's binary cannot be built: its components carry binaries for "
                            f"{', '.join(common) or 'no common platform'} and no C compiler for them is here; "
                            "install gcc (or set CC to a C compiler)")
    binaries = _compile(tuple(buildable), folder) if buildable else []
    for name in shipped:
        binary = folder / "binaries" / name / platforms.PLATFORMS[name].library_name(MODEL_IDENTIFIER)
        binary.parent.mkdir(parents=True)
        shutil.copyfile(shipped_binary(), binary)
        binaries.append(binary)
    return binaries


def write_container(scenario: Scenario, out_file: str | Path) -> Path:
    """Write the container FMU of a resolved scenario to ``out_file`` atomically."""
    config = configuration(scenario)
    for reference, variable in enumerate(config.modelDescription.modelVariables):
        variable.valueReference = reference

    def writer(temporary: Path) -> None:
        with tempfile.TemporaryDirectory(prefix="hookload_container_") as work:
            work = Path(work)
            binaries = container_binaries(config, work)
            write_model_description(config.modelDescription, work / "modelDescription.xml")
            with zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED) as fmu:
                fmu.write(work / "modelDescription.xml", "modelDescription.xml")
                for binary in binaries:
                    fmu.write(binary, f"binaries/{binary.parent.name}/{binary.name}")
                fmu.write(CONTAINER_SOURCE, f"sources/{CONTAINER_SOURCE.name}")
                fmu.writestr(f"resources/{DESCRIPTION_FILE}", description_text(config, scenario.step))
                for component in config.components:
                    with zipfile.ZipFile(component.filename) as part:
                        for entry in part.infolist():
                            if not entry.is_dir():
                                fmu.writestr(f"resources/{component.name}/{entry.filename}", part.read(entry))

    return write_with(out_file, writer)


def export_container(scenario_path: str | Path, out_file: str | Path, overrides: Iterable[str] = (),
                     fmu_dir: str | Path = "build", native: bool = False) -> Path:
    """Export the scenario file (with ``--set`` style ``overrides``) as one container FMU at
    ``out_file``; the project's FMUs are built into ``fmu_dir`` if missing or stale (with
    ``native``, the native FMUs of ``fmu_dir``/native are packed).  Raises
    :class:`ScenarioError` for a scenario that does not validate."""
    from .ssp import scenario_for_export   # the scenarios' readers (pandas): not for shipping the binary at build time

    return write_container(scenario_for_export(scenario_path, overrides, fmu_dir, native), out_file)
