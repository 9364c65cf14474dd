"""The FMI 3.0 model description of a native FMU, made from its FMI 2.0 one.

The FMI 2.0 description (``native_build.native_model_description``: the slave's variable table,
completed and validated) is rewritten element by element into the FMI 3.0 schema (FMI 3.0,
section 2.4): the GUID becomes the ``instantiationToken``; each ``ScalarVariable`` with its
``Real``, ``Integer``, ``Boolean`` or ``String`` child becomes a ``Float64``, ``Int32``,
``Boolean`` or ``String`` element with the same name, value reference, causality, variability,
initial, description, start, unit and range (a String's start as a ``Start`` child), after the
independent variable ``time`` that FMI 3.0 asks for; the model
structure's ``Unknown`` indices become value references; each vendor annotation ``Tool``
becomes an ``Annotation`` of that type (holding the build key); the source files leave the model
description (FMI 3.0 lists them in ``sources/buildDescription.xml``).  Units, log categories and
the default experiment are the same elements in both versions.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET

_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
# FMI 2.0 co-simulation attributes -> FMI 3.0's (those FMI 3.0 has: capitalised "State",
# "Derivatives" in the plural); the rest have no FMI 3.0 counterpart.
_CO_SIMULATION = {"modelIdentifier": "modelIdentifier", "needsExecutionTool": "needsExecutionTool",
                  "canBeInstantiatedOnlyOncePerProcess": "canBeInstantiatedOnlyOncePerProcess",
                  "canGetAndSetFMUstate": "canGetAndSetFMUState", "canSerializeFMUstate": "canSerializeFMUState",
                  "providesDirectionalDerivative": "providesDirectionalDerivatives",
                  "canHandleVariableCommunicationStepSize": "canHandleVariableCommunicationStepSize"}
_ROOT = ("modelName", "description", "author", "version", "copyright", "license", "generationTool",
         "generationDateAndTime", "variableNamingConvention")
_VARIABLE = ("name", "valueReference", "description", "causality", "variability", "initial")


def fmi3_model_description(fmi2_description: bytes) -> bytes:
    """The FMI 3.0 co-simulation model description equivalent to ``fmi2_description``."""
    old = ET.fromstring(fmi2_description)
    root = ET.Element("fmiModelDescription", fmiVersion="3.0")
    for name in _ROOT:
        if old.get(name) is not None:
            root.set(name, old.get(name))
        if name == "modelName":
            root.set("instantiationToken", old.get("guid"))
    co_simulation = ET.SubElement(root, "CoSimulation")
    for name, value in old.find("CoSimulation").attrib.items():
        if name in _CO_SIMULATION:
            co_simulation.set(_CO_SIMULATION[name], value)
    co_simulation.set("hasEventMode", "false")
    for name in ("UnitDefinitions", "LogCategories", "DefaultExperiment"):
        if old.find(name) is not None:
            root.append(old.find(name))
    variables = ET.SubElement(root, "ModelVariables")
    scalars = list(old.find("ModelVariables"))
    # FMI 3.0 wants its independent variable declared: the time, under the value reference after
    # the table's last (fmi3GetFloat64 gives it, fmi3SetFloat64 refuses it: cosimulation3.c).
    time = ET.SubElement(variables, "Float64", name="time", valueReference=str(len(scalars)),
                         description="Simulation time", causality="independent", variability="continuous")
    if old.find("UnitDefinitions/Unit[@name='s']") is not None:
        time.set("unit", "s")
    references = []
    for scalar in scalars:
        (typed,) = list(scalar)
        variable = ET.SubElement(variables, _TYPES[typed.tag])
        for name in _VARIABLE:
            if scalar.get(name) is not None:
                variable.set(name, scalar.get(name))
        for name, value in typed.attrib.items():
            if typed.tag == "String" and name == "start":
                ET.SubElement(variable, "Start", value=value)
            else:
                variable.set(name, value)
        references.append(scalar.get("valueReference"))
    structure = ET.SubElement(root, "ModelStructure")
    old_structure = old.find("ModelStructure")
    for group, tag in (("Outputs", "Output"), ("InitialUnknowns", "InitialUnknown")):
        for unknown in old_structure.find(group) if old_structure.find(group) is not None else ():
            element = ET.SubElement(structure, tag, valueReference=references[int(unknown.get("index")) - 1])
            if unknown.get("dependencies") is not None:
                element.set("dependencies", " ".join(references[int(index) - 1]
                                                     for index in unknown.get("dependencies").split()))
            if unknown.get("dependenciesKind") is not None:
                element.set("dependenciesKind", unknown.get("dependenciesKind"))
    vendors = old.find("VendorAnnotations")
    if vendors is not None:
        annotations = ET.SubElement(root, "Annotations")
        for tool in vendors:
            annotation = ET.SubElement(annotations, "Annotation", type=tool.get("name"))
            annotation.extend(list(tool))
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def build_description(model_identifier: str, source_files: list[str]) -> bytes:
    """``sources/buildDescription.xml`` (FMI 3.0, section 2.5.1.5): the C files to compile."""
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    configuration = ET.SubElement(root, "BuildConfiguration", modelIdentifier=model_identifier)
    files = ET.SubElement(configuration, "SourceFileSet", language="C11")
    for name in source_files:
        ET.SubElement(files, "SourceFile", name=name)
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)
