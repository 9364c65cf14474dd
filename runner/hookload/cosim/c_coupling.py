"""The coupling of a resolved scenario as a plain text file for a C master.

``tests/c_host/coupled_host.c`` co-simulates the FMUs of a scenario in a C process, coupled as
:func:`hookload.cosim.master.simulate` couples them: the same stepping order
(:func:`hookload.cosim.master.dependency_order`), scheme, parameters, connections, step and recorded
signals.  This module writes what it needs, one record a line, text as hexadecimal bytes (see
the C file for the format), and reads back the trace it writes.
"""
from __future__ import annotations

import os
import site
import sys
import sysconfig
from pathlib import Path
from typing import Mapping

import numpy as np

from ..scenarios.scenario import Scenario
from .master import dependency_order

VERSION = 1
_TYPES = {"Real": "R", "Integer": "I", "Enumeration": "I", "Boolean": "B", "String": "S"}


def _hex(text: str) -> str:
    return text.encode("utf-8").hex()


def _value(value_type: str, value) -> str:
    if value_type == "String":
        return _hex(str(value))
    if value_type == "Real":
        return repr(float(value))
    return str(int(value))


def coupling_text(scenario: Scenario, unzipped: Mapping[str, str | Path]) -> str:
    """The coupling file's text; ``unzipped`` maps each component to its FMU's extracted folder."""
    order = dependency_order(scenario)
    index = {name: position for position, name in enumerate(order)}
    steps_per_record = max(1, int(round(scenario.record_interval / scenario.step)))
    lines = [f"hookload-coupling {VERSION}",
             f"time {scenario.start_time!r} {scenario.stop_time!r} {scenario.step!r} {steps_per_record}",
             f"scheme {scenario.scheme}"]
    for name in order:
        component = scenario.components[name]
        lines.append(f"component {_hex(name)} {_hex(str(Path(unzipped[name]).resolve()))} "
                     f"{_hex(component.model_identifier)} {_hex(component.guid)}")
    for name in order:
        component = scenario.components[name]
        for parameter, value in component.parameters.items():
            variable = component.variables[parameter]
            lines.append(f"parameter {index[name]} {_TYPES[variable.type]} {variable.value_reference} "
                         f"{_value(variable.type, value)}")
    for connection in scenario.connections:
        output = scenario.components[connection.source].variables[connection.output]
        target = scenario.components[connection.target].variables[connection.input]
        lines.append(f"connection {index[connection.source]} {output.value_reference} {index[connection.target]} "
                     f"{target.value_reference} {_TYPES[target.type]}")
    for signal in scenario.recorded:
        component, name = signal.split(".", 1)
        variable = scenario.variable(signal)
        lines.append(f"record {index[component]} {variable.value_reference} {_TYPES[variable.type]}")
    return "\n".join(lines) + "\n"


def write_coupling(scenario: Scenario, unzipped: Mapping[str, str | Path], path: str | Path) -> Path:
    """Write :func:`coupling_text` to ``path``; return the path."""
    path = Path(path)
    path.write_text(coupling_text(scenario, unzipped), encoding="utf-8")
    return path


def read_trace(scenario: Scenario, path: str | Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The C master's trace file as the time and one array per recorded signal."""
    rows = np.loadtxt(path, ndmin=2)
    return rows[:, 0], {signal: rows[:, 1 + column] for column, signal in enumerate(scenario.recorded)}


def embedded_python_environment() -> dict[str, str] | None:
    """The environment a pythonfmu FMU's embedded Python needs in a C process: this Python's
    shared libpython preloaded, its PYTHONHOME and its packages (numpy) on PYTHONPATH; None if
    this Python has no shared libpython."""
    library = Path(sysconfig.get_config_var("LIBDIR") or "") / (sysconfig.get_config_var("INSTSONAME") or "")
    if not library.is_file():
        return None
    return {**os.environ, "LD_PRELOAD": str(library), "PYTHONHOME": sys.base_prefix,
            "PYTHONPATH": os.pathsep.join(site.getsitepackages())}
