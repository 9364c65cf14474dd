"""A resolved scenario and its reference traces as plain data (dicts, lists, strings, numbers,
numpy arrays) and back: what a sweep's client sends its workers instead of file paths.

A component's FMU is named by an identifier (the sweep uses a hash of the file's bytes); the
side that rebuilds the scenario says where that FMU lies on its own disk.  Paths that are only
labels (the scenario's file and the files it was merged from) travel as text and are never
opened on the other side.
"""
from __future__ import annotations

import copy
import dataclasses
from pathlib import Path
from typing import Mapping

import numpy as np

from .references import ReferenceTrace, ReferenceUnavailable
from .scenario import Component, Connection, FmuVariable, Scenario

_SETTINGS = ("start_time", "stop_time", "written_stop_time", "step", "record_interval", "scheme")


def to_data(scenario: Scenario, fmu_ids: Mapping[Path, str]) -> dict:
    """The scenario as plain data; ``fmu_ids`` names each component's FMU file."""
    return {
        "name": scenario.name, "path": str(scenario.path), "title": scenario.title,
        "description": scenario.description, "test_matrix": copy.deepcopy(scenario.test_matrix),
        **{key: getattr(scenario, key) for key in _SETTINGS},
        "components": {name: {"name": c.name, "fmu": fmu_ids[c.fmu], "model": c.model,
                              "parameters": copy.deepcopy(c.parameters),
                              "variables": [dataclasses.asdict(v) for v in c.variables.values()],
                              "model_identifier": c.model_identifier, "guid": c.guid,
                              "generation_tool": c.generation_tool, "fmu_version": c.fmu_version,
                              "fmi_version": c.fmi_version}
                       for name, c in scenario.components.items()},
        "connections": [dataclasses.asdict(connection) for connection in scenario.connections],
        "recorded": list(scenario.recorded), "plot": copy.deepcopy(scenario.plot),
        "references": copy.deepcopy(scenario.references), "checks": copy.deepcopy(scenario.checks),
        "document": copy.deepcopy(scenario.document), "sources": [str(path) for path in scenario.sources],
    }


def from_data(data: dict, fmu_files: Mapping[str, Path]) -> Scenario:
    """The scenario :func:`to_data` made; ``fmu_files`` maps each FMU identifier to a file."""
    components = {}
    for name, c in data["components"].items():
        variables = {v["name"]: FmuVariable(**v) for v in c["variables"]}
        components[name] = Component(c["name"], Path(fmu_files[c["fmu"]]), c["model"], copy.deepcopy(c["parameters"]),
                                     variables, c["model_identifier"], c["guid"], c["generation_tool"],
                                     c["fmu_version"], c["fmi_version"])
    return Scenario(
        name=data["name"], path=Path(data["path"]), title=data["title"], description=data["description"],
        test_matrix=copy.deepcopy(data["test_matrix"]), **{key: data[key] for key in _SETTINGS},
        components=components, connections=[Connection(**c) for c in data["connections"]],
        recorded=list(data["recorded"]), plot=copy.deepcopy(data["plot"]),
        references=copy.deepcopy(data["references"]), checks=copy.deepcopy(data["checks"]),
        document=copy.deepcopy(data["document"]), sources=[Path(path) for path in data["sources"]])


def run_settings(scenario: Scenario) -> dict:
    """What a sweep's variant may change in a scenario: the simulation settings and every
    component's parameters."""
    return {**{key: getattr(scenario, key) for key in _SETTINGS},
            "parameters": {name: copy.deepcopy(c.parameters) for name, c in scenario.components.items()}}


def with_run_settings(scenario: Scenario, settings: dict) -> Scenario:
    """The scenario with the simulation settings and parameters of :func:`run_settings`."""
    components = {name: dataclasses.replace(c, parameters=copy.deepcopy(settings["parameters"][name]))
                  for name, c in scenario.components.items()}
    return dataclasses.replace(scenario, components=components, **{key: settings[key] for key in _SETTINGS})


def reference_data(reference: ReferenceTrace | ReferenceUnavailable) -> dict:
    """A reference trace, or the reason it cannot be had, as plain data."""
    if isinstance(reference, ReferenceUnavailable):
        return {"unavailable": str(reference)}
    return {"name": reference.name, "kind": reference.kind, "time": np.asarray(reference.time),
            "signals": {signal: np.asarray(values) for signal, values in reference.signals.items()},
            "source": reference.source}


def reference_from_data(data: dict) -> ReferenceTrace | ReferenceUnavailable:
    """The reference :func:`reference_data` made."""
    if "unavailable" in data:
        return ReferenceUnavailable(data["unavailable"])
    return ReferenceTrace(data["name"], data["kind"], data["time"], dict(data["signals"]), data["source"])
