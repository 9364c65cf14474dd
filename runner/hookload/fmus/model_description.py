"""Completion of pythonfmu's modelDescription.xml from a slave's variable table.

pythonfmu writes names, causalities and start values only.  :func:`complete_model_description`
adds what the FMI 2.0 standard and ``fmpy.validation.validate_fmu`` ask for: unit definitions,
``unit``/``min``/``max`` attributes, descriptions, a default experiment, outputs without direct
feedthrough and the initial unknowns.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

from fmu_base import Variable

VENDOR_TOOL = "hookload"


class ModelDescriptionError(ValueError):
    """The variable table does not match the model description, or uses an unknown unit."""


@dataclass(frozen=True)
class Unit:
    """An FMI unit: SI base-unit exponents, value_SI = factor * value + offset, display units."""

    exponents: dict[str, int]
    factor: float = 1.0
    offset: float = 0.0
    display: dict[str, float] = field(default_factory=dict)


UNITS: dict[str, Unit] = {
    "1": Unit({}),
    "m": Unit({"m": 1}),
    "m2": Unit({"m": 2}),
    "m3": Unit({"m": 3}),
    "m4": Unit({"m": 4}),
    "s": Unit({"s": 1}),
    "kg": Unit({"kg": 1}),
    "K": Unit({"K": 1}),
    "N": Unit({"kg": 1, "m": 1, "s": -2}, display={"kN": 1e-3}),
    "N.m": Unit({"kg": 1, "m": 2, "s": -2}),
    "W": Unit({"kg": 1, "m": 2, "s": -3}),
    "Pa": Unit({"kg": 1, "m": -1, "s": -2}, display={"bar": 1e-5}),
    "Pa.s": Unit({"kg": 1, "m": -1, "s": -1}),
    "m/s": Unit({"m": 1, "s": -1}),
    "m/s2": Unit({"m": 1, "s": -2}),
    "m3/s": Unit({"m": 3, "s": -1}, display={"L/min": 6e4}),
    "kg/s": Unit({"kg": 1, "s": -1}),
    "kg/m": Unit({"kg": 1, "m": -1}),
    "kg/m3": Unit({"kg": 1, "m": -3}, display={"g/cm3": 1e-3}),
    "N/m": Unit({"kg": 1, "s": -2}),
    "N.s/m": Unit({"kg": 1, "s": -1}),
    "1/s": Unit({"s": -1}),
    "Hz": Unit({"s": -1}),
    "m/s/Hz": Unit({"m": 1}),
    "rad": Unit({"rad": 1}),
    "rad/s": Unit({"rad": 1, "s": -1}),
    "deg": Unit({"rad": 1}, factor=math.pi / 180.0),
}

_BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
_ELEMENT_ORDER = ("ModelExchange", "CoSimulation", "UnitDefinitions", "TypeDefinitions",
                  "LogCategories", "DefaultExperiment", "VendorAnnotations", "ModelVariables",
                  "ModelStructure")


def _number(value: float) -> str:
    return repr(float(value))


def _unit_definitions(names: list[str]) -> ET.Element:
    definitions = ET.Element("UnitDefinitions")
    for name in names:
        unit = UNITS[name]
        element = ET.SubElement(definitions, "Unit", name=name)
        base = {key: str(unit.exponents[key]) for key in _BASE_UNITS if key in unit.exponents}
        if unit.factor != 1.0:
            base["factor"] = _number(unit.factor)
        if unit.offset != 0.0:
            base["offset"] = _number(unit.offset)
        ET.SubElement(element, "BaseUnit", base)
        for display, factor in unit.display.items():
            ET.SubElement(element, "DisplayUnit", name=display, factor=_number(factor))
    return definitions


def _bounds(variable: Variable) -> dict[str, str]:
    """``min``/``max`` attributes; an exclusive bound becomes the nearest inclusive one."""
    bounds = {}
    if variable.type == "Real":
        if variable.above is not None:
            bounds["min"] = _number(math.nextafter(variable.above, math.inf))
        elif variable.minimum is not None:
            bounds["min"] = _number(variable.minimum)
        if variable.maximum is not None:
            bounds["max"] = _number(variable.maximum)
    elif variable.type == "Integer":
        if variable.above is not None:
            bounds["min"] = str(int(variable.above) + 1)
        elif variable.minimum is not None:
            bounds["min"] = str(int(variable.minimum))
        if variable.maximum is not None:
            bounds["max"] = str(int(variable.maximum))
    return bounds


def _check_table(model_name: str, variables: tuple[Variable, ...], scalars: list[ET.Element]) -> None:
    described = [scalar.get("name") for scalar in scalars]
    declared = [variable.name for variable in variables]
    if described != declared:
        raise ModelDescriptionError(f"{model_name}: model variables {described} do not match the "
                                    f"variable table {declared}")
    for variable in variables:
        if not variable.description.strip():
            raise ModelDescriptionError(f"{model_name}: variable '{variable.name}' has no description")
        if variable.unit and variable.unit not in UNITS:
            raise ModelDescriptionError(
                f"{model_name}: unit '{variable.unit}' of variable '{variable.name}' is not defined; "
                f"known units: {', '.join(UNITS)} (add it to hookload.fmus.model_description.UNITS)")
        if variable.unit and variable.type != "Real":
            raise ModelDescriptionError(f"{model_name}: variable '{variable.name}' of type "
                                        f"{variable.type} cannot carry a unit")


def _place(root: ET.Element, element: ET.Element) -> None:
    """Insert ``element`` where the FMI schema orders it, replacing one of the same tag."""
    for old in root.findall(element.tag):
        root.remove(old)
    earlier = _ELEMENT_ORDER[:_ELEMENT_ORDER.index(element.tag)]
    position = max((index + 1 for index, child in enumerate(root) if child.tag in earlier), default=0)
    root.insert(position, element)


def complete_model_description(xml: bytes, variables: tuple[Variable, ...],
                               default_experiment: tuple[float, float, float] | None,
                               build_key: str) -> bytes:
    """Return pythonfmu's model description ``xml`` completed from the variable table.

    ``default_experiment`` is (start time, stop time, step size) in s or None; ``build_key``
    is stored under ``VendorAnnotations`` to recognise an FMU built from other sources.
    The guid and the value references are kept.
    """
    root = ET.fromstring(xml)
    model_name = root.get("modelName")
    scalars = root.findall("ModelVariables/ScalarVariable")
    _check_table(model_name, variables, scalars)

    for scalar, variable in zip(scalars, variables):
        scalar.set("description", variable.description)
        typed = scalar.find(variable.type)
        if typed is None:
            raise ModelDescriptionError(f"{model_name}: variable '{variable.name}' is not of type "
                                        f"{variable.type} in the model description")
        if variable.unit:
            typed.set("unit", variable.unit)
        for key, value in _bounds(variable).items():
            typed.set(key, value)

    used_units = sorted({variable.unit for variable in variables if variable.unit})
    if used_units:
        _place(root, _unit_definitions(used_units))

    if default_experiment is not None:
        start, stop, step = default_experiment
        _place(root, ET.Element("DefaultExperiment", startTime=_number(start), stopTime=_number(stop),
                                stepSize=_number(step)))

    annotations = ET.Element("VendorAnnotations")
    tool = ET.SubElement(annotations, "Tool", name=VENDOR_TOOL)
    ET.SubElement(tool, "Build", key=build_key)
    _place(root, annotations)

    structure = ET.Element("ModelStructure")
    outputs = [str(index) for index, variable in enumerate(variables, start=1)
               if variable.causality == "output"]
    if outputs:
        listed = ET.SubElement(structure, "Outputs")
        for index in outputs:
            ET.SubElement(listed, "Unknown", index=index, dependencies="")
        initial = ET.SubElement(structure, "InitialUnknowns")
        for index in outputs:
            ET.SubElement(initial, "Unknown", index=index)
    _place(root, structure)

    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def stored_build_key(xml: bytes) -> str | None:
    """The build key written by :func:`complete_model_description`, or None."""
    try:
        root = ET.fromstring(xml)
    except ET.ParseError:
        return None
    build = root.find(f"VendorAnnotations/Tool[@name='{VENDOR_TOOL}']/Build")   # FMI 2.0
    if build is None:
        build = root.find(f"Annotations/Annotation[@type='{VENDOR_TOOL}']/Build")   # FMI 3.0
    return None if build is None else build.get("key")
