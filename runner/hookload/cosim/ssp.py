"""Export a scenario as an SSP 1.0 package (System Structure and Parameterization).

The package is a zip with ``SystemStructure.ssd`` at its root, every FMU under ``resources/``
and one SSV parameter set per component, ``resources/<component>.ssv``, bound to its component
through a ``ParameterBinding``.  Parameter names in a set are the FMU's variable names, as
libcosim expects; one set per component keeps the names apart where two FMUs share one (the
block's and the pump's ``start_time``).  Connectors are declared for every connected variable
and every recorded output, so that an importer can connect and record them.  The fixed step is
written as the Open Simulation Platform's ``FixedStepAlgorithm`` annotation of the
``DefaultExperiment``, which libcosim reads, and as OpenModelica's simulation information of the
system (``org.openmodelica``: a ``FixedStepMaster``, the co-simulation system of OMSimulator, which
refuses a system without one); fmpy reads no step from an SSD and takes its step as an argument.

OMSimulator reads no ``ssv:String`` (its issue #1518: it logs an error for each and passes the
FMU no value), so the String values of a component of a project model travel in the FMU instead:
the component gets its own copy, ``resources/<component>/<FMU file>``, that carries each value
as ``resources/start_values/<parameter>.txt`` (which the FMU takes as the parameter's start
value, ``fmu_src/fmu_base/start_values.py``) and as the start value of its model description,
and its parameter set leaves them out.  That copy is the scenario's.  A component given as an
FMU file, which may read no such file, gets its String values in its parameter set.
"""
from __future__ import annotations

import io
import zipfile
from pathlib import Path
from typing import Any, Iterable
from xml.etree import ElementTree

from ..atomic import write_with
from ..fmus.build import ensure_fmus
from ..fmus.native_build import native_fmu_paths
from ..paths import display_path
from ..scenarios.loading import parse
from ..scenarios.resolving import resolve
from ..scenarios.scenario import Scenario, ScenarioError

SSD_NAME = "SystemStructure.ssd"
NAMESPACES = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
    "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
}
OSP_ANNOTATION = "com.opensimulationplatform"
OMS_ANNOTATION = "org.openmodelica"
# SSP types per FMI type; an enumeration travels as its integer value.
_SSP_TYPES = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean",
              "String": "String"}

for _prefix, _uri in NAMESPACES.items():
    ElementTree.register_namespace(_prefix, _uri)


def _tag(qualified: str) -> str:
    prefix, name = qualified.split(":")
    return f"{{{NAMESPACES[prefix]}}}{name}"


def _element(parent: ElementTree.Element | None, qualified: str, **attributes: str) -> ElementTree.Element:
    if parent is None:
        return ElementTree.Element(_tag(qualified), attributes)
    return ElementTree.SubElement(parent, _tag(qualified), attributes)


def _text(value: Any, value_type: str) -> str:
    """A parameter value as SSV writes it: xs:double, xs:int, xs:boolean or a string."""
    if value_type == "Real":
        return repr(float(value))
    if value_type in ("Integer", "Enumeration"):
        return str(int(value))
    if value_type == "Boolean":
        return "true" if value else "false"
    return str(value)


def start_values(scenario: Scenario, component: str) -> dict[str, str]:
    """The String values of a component of a project model, which its copy in the package
    carries as start-value files; none for a component given as an FMU file, which may read no
    such file."""
    found = scenario.components[component]
    if found.model is None:
        return {}
    return {name: _text(value, "String") for name, value in found.parameters.items()
            if found.variables[name].type == "String"}


def resource_name(scenario: Scenario, component: str) -> str:
    """The path of a component's FMU inside the package: the FMU's file, shared by the components
    of that file, or the component's own copy where it carries start values."""
    name = scenario.components[component].fmu.name
    return f"resources/{component}/{name}" if start_values(scenario, component) else f"resources/{name}"


def _described_start_values(description: bytes, values: dict[str, str]) -> bytes:
    """An FMI 2.0 model description with the start values of its String variables in ``values``."""
    root = ElementTree.fromstring(description)
    for variable in root.iterfind("ModelVariables/ScalarVariable"):
        if variable.get("name") in values:
            variable.find("String").set("start", values[variable.get("name")])
    return ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)


def with_start_values(fmu: Path, values: dict[str, str]) -> bytes:
    """A copy of a project FMU (a zip) whose String start values are ``values``: each as the file
    ``resources/start_values/<parameter>.txt`` (UTF-8, the value's text alone) and in the model
    description; every other entry as it is."""
    folder = "resources/start_values/"
    copy = io.BytesIO()
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(copy, "w", zipfile.ZIP_DEFLATED) as target:
        for entry in source.infolist():
            if not entry.filename.startswith(folder):
                data = source.read(entry)
                if entry.filename == "modelDescription.xml":
                    data = _described_start_values(data, values)
                target.writestr(entry, data)
        for name, text in values.items():
            target.writestr(f"{folder}{name}.txt", text.encode("utf-8"))
    return copy.getvalue()


def parameter_file(component: str) -> str:
    """The path of a component's parameter set inside the package."""
    return f"resources/{component}.ssv"


def connectors(scenario: Scenario) -> dict[str, dict[str, str]]:
    """Per component, the variables declared as connectors and their kind (input or output):
    connection ends and recorded outputs.  An input nothing feeds is left out, because an
    importer would expect a connection for it."""
    declared: dict[str, dict[str, str]] = {name: {} for name in scenario.components}
    for connection in scenario.connections:
        declared[connection.source][connection.output] = "output"
        declared[connection.target][connection.input] = "input"
    for signal in scenario.recorded:
        component, name = signal.split(".", 1)
        if scenario.variable(signal).causality == "output":
            declared[component].setdefault(name, "output")
    return declared


def set_values(scenario: Scenario, component: str) -> dict[str, Any]:
    """The parameter values of a component that its parameter set carries: all of the scenario's
    but those its FMU copy carries (:func:`start_values`)."""
    carried = start_values(scenario, component)
    return {name: value for name, value in scenario.components[component].parameters.items() if name not in carried}


def parameter_set(scenario: Scenario, component: str) -> ElementTree.Element:
    """The SSV ParameterSet of one component: its :func:`set_values`, typed as the FMU declares
    them."""
    root = _element(None, "ssv:ParameterSet", version="1.0", name=f"{scenario.name}.{component}")
    parameters = _element(root, "ssv:Parameters")
    for name, value in set_values(scenario, component).items():
        variable = scenario.components[component].variables[name]
        entry = _element(parameters, "ssv:Parameter", name=name)
        _element(entry, f"ssv:{_SSP_TYPES[variable.type]}", value=_text(value, variable.type))
    return root


def system_structure(scenario: Scenario) -> ElementTree.Element:
    """The SystemStructureDescription of the scenario: one system, one component per scenario
    component, its connectors, parameter binding, the connections and the default experiment."""
    root = _element(None, "ssd:SystemStructureDescription", version="1.0", name=scenario.name)
    system = _element(root, "ssd:System", name=scenario.name)
    if scenario.title:
        system.set("description", scenario.title)
    elements = _element(system, "ssd:Elements")
    for name, kinds in connectors(scenario).items():
        component = scenario.components[name]
        node = _element(elements, "ssd:Component", name=name, source=resource_name(scenario, name),
                        type="application/x-fmu-sharedlibrary")
        if kinds:
            connector_list = _element(node, "ssd:Connectors")
            for variable_name, kind in kinds.items():
                variable = component.variables[variable_name]
                connector = _element(connector_list, "ssd:Connector", name=variable_name, kind=kind)
                _element(connector, f"ssc:{_SSP_TYPES[variable.type]}")
        if set_values(scenario, name):
            bindings = _element(node, "ssd:ParameterBindings")
            _element(bindings, "ssd:ParameterBinding", source=parameter_file(name))
    if scenario.connections:
        connection_list = _element(system, "ssd:Connections")
        for connection in scenario.connections:
            _element(connection_list, "ssd:Connection", startElement=connection.source,
                     startConnector=connection.output, endElement=connection.target, endConnector=connection.input)
    information = _element(_element(_element(_element(system, "ssd:Annotations"), "ssc:Annotation",
                                             type=OMS_ANNOTATION), "oms:Annotations"), "oms:SimulationInformation")
    _element(information, "oms:FixedStepMaster", description="oms-ma", stepSize=repr(float(scenario.step)))
    experiment = _element(root, "ssd:DefaultExperiment", startTime=repr(float(scenario.start_time)),
                          stopTime=repr(float(scenario.stop_time)))
    annotation = _element(_element(experiment, "ssd:Annotations"), "ssc:Annotation", type=OSP_ANNOTATION)
    _element(_element(annotation, "osp:Algorithm"), "osp:FixedStepAlgorithm",
             baseStepSize=repr(float(scenario.step)))
    return root


def _xml(root: ElementTree.Element) -> bytes:
    ElementTree.indent(root)
    return ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)


def write_package(scenario: Scenario, out_file: str | Path) -> Path:
    """Write the SSP package of a resolved scenario to ``out_file`` atomically."""
    def writer(temporary: Path) -> None:
        with zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED) as package:
            package.writestr(SSD_NAME, _xml(system_structure(scenario)))
            written = set()
            for name, component in scenario.components.items():
                resource = resource_name(scenario, name)
                values = start_values(scenario, name)
                if values:
                    package.writestr(resource, with_start_values(component.fmu, values))
                elif resource not in written:
                    package.write(component.fmu, resource)
                    written.add(resource)
                if set_values(scenario, name):
                    package.writestr(parameter_file(name), _xml(parameter_set(scenario, name)))

    return write_with(out_file, writer)


def _check_fmu_names(scenario: Scenario) -> None:
    """Two different FMU files of one name would share one resource: name them both."""
    by_name: dict[str, tuple[str, Path]] = {}
    lines = []
    for name, component in scenario.components.items():
        first = by_name.setdefault(component.fmu.name, (name, component.fmu.resolve()))
        if first[1] != component.fmu.resolve():
            lines.append(f"{display_path(scenario.path)}: components.{name}.fmu: {display_path(component.fmu)} "
                         f"has the file name of components.{first[0]}'s FMU {display_path(first[1])}; "
                         "accepted: FMU files of different names (the package keeps one per name)")
    if lines:
        raise ScenarioError(lines)


def export_ssp(scenario_path: str | Path, out_file: str | Path, overrides: Iterable[str] = (),
               fmu_dir: str | Path = "build", native: bool = False) -> Path:
    """Export the scenario file (with ``--set`` style ``overrides``) as an SSP package at
    ``out_file``; the project's FMUs are built into ``fmu_dir`` if missing or stale (with
    ``native``, the native FMUs of ``fmu_dir``/native are packaged).  Raises
    :class:`ScenarioError` (lines ``FILE: KEY: problem``) for a scenario that does not validate."""
    return write_package(scenario_for_export(scenario_path, overrides, fmu_dir, native), out_file)


def scenario_for_export(scenario_path: str | Path, overrides: Iterable[str] = (),
                        fmu_dir: str | Path = "build", native: bool = False) -> Scenario:
    """The resolved scenario of a file to be packaged with its FMUs (SSP or container FMU): the
    project's FMUs built into ``fmu_dir`` if missing or stale (with ``native``, the native FMUs
    of ``fmu_dir``/native, which must have been built), and no two FMU files of one name.
    Raises :class:`ScenarioError` (lines ``FILE: KEY: problem``) for a scenario that does not
    validate."""
    parsed = parse(scenario_path, overrides)
    models = sorted(parsed.project_models)
    build = native_fmu_paths if native else ensure_fmus
    scenario = resolve(parsed, build(fmu_dir, models) if models else {})
    _check_fmu_names(scenario)
    return scenario
