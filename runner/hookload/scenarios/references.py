"""Reference traces a run is compared with.

Three kinds (``kind`` of a table under ``[references]``):

* ``regression`` - the model's own trace of the same scenario at higher accuracy (a smaller
  communication step and the overrides the table lists), written by ``hookload reference`` into
  ``file`` with a header that says how and from which version it was made;
* ``trace`` - any CSV with a time column and named columns, e.g. a measured record; units come
  from ``units`` in the scenario or from the header (``hook_load [kN]``, ``hook_load_kN``);
* ``thesis_model`` - the port of the thesis's Matlab model (:mod:`hookload.scenarios.thesis_model`),
  driven by the run's own string position sampled every ``sample_interval_s`` (1 s, as the rig
  sampled it).
"""
from __future__ import annotations

import copy
import csv
import dataclasses
import datetime
import io
import platform
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import atomic
from ..paths import display_path
from .units import UnitError, conversion_factor, unit_from_header

if TYPE_CHECKING:
    import pandas as pd

HEADER_PREFIX = "#"
REGRESSION_TITLE = "regression reference"


class ReferenceUnavailable(Exception):
    """A reference that cannot be had for this run; the message says why and what to do."""


@dataclass
class ReferenceTrace:
    """Time (s) and signals of a reference, each in the unit of the scenario's signal."""

    name: str
    kind: str
    time: np.ndarray
    signals: dict[str, np.ndarray]
    source: str


def _read_csv(path: Path) -> pd.DataFrame:
    import pandas as pd   # imported where a reference is read: a worker that writes a trace alone does not

    try:
        return pd.read_csv(path, comment=HEADER_PREFIX)
    except FileNotFoundError:
        raise ReferenceUnavailable(f"file {path} does not exist") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
        raise ReferenceUnavailable(f"{path} is not a readable CSV: {error}") from None


def _header(path: Path) -> list[str]:
    with path.open(newline="", encoding="utf-8") as handle:
        for line in handle:
            if line.strip() and not line.startswith(HEADER_PREFIX):
                return next(csv.reader(io.StringIO(line)))
    return []


def _column_unit(column: str, config: dict) -> str | None:
    """The unit of a CSV column: as the scenario declares it ("" and "1" both mean unitless),
    else as its header states it."""
    declared = config.get("units", {})
    return declared[column] if column in declared else unit_from_header(column)


def trace_problems(config: dict, unit_of) -> list[tuple[tuple, str]]:
    """Problems of a ``trace`` reference's CSV header: (key path inside the table, message).
    ``unit_of`` gives the unit of a scenario signal."""
    path = Path(config["file"])
    try:
        header = _header(path)
    except (OSError, UnicodeDecodeError) as error:
        return [(("file",), f"{path} cannot be read ({error}); accepted: a UTF-8 CSV file")]
    problems = []
    time_column = config.get("time_column", "time_s")
    wanted = [(("time_column",), time_column, "s"),
              *((("columns", signal), column, unit_of(signal)) for signal, column in config.get("columns", {}).items())]
    if not config.get("columns"):
        problems.append((("columns",), "names no column; accepted: 'component.variable' = 'CSV column'"))
    for key, column, unit in wanted:
        if column not in header:
            problems.append((key, f"column {column!r} is not in the header of {path.name}; accepted: "
                             f"{', '.join(header) or '(empty file)'}"))
            continue
        stated = _column_unit(column, config)
        if stated is None:
            problems.append((key, f"the unit of column {column!r} is not stated; accepted: a header "
                             f"'{column} [unit]' or units = {{ \"{column}\" = \"unit\" }} in the scenario"))
            continue
        try:
            conversion_factor(stated, unit)
        except UnitError as error:
            problems.append((key, f"column {column!r}: {error}"))
    if not problems:
        problems += _data_problems(path, [column for _, column, _ in wanted], time_column)
    return problems


def _data_problems(path: Path, columns: list[str], time_column: str) -> list[tuple[tuple, str]]:
    """Problems of a reference CSV's rows: every value of ``columns`` a number, time increasing."""
    import pandas as pd

    try:
        table = _read_csv(path)
    except ReferenceUnavailable as error:
        return [(("file",), f"{error}; accepted: a CSV file of numbers under its header")]
    if table.empty:
        return [(("file",), f"{path.name} has a header but no rows; accepted: at least two rows of numbers")]
    problems = []
    for column in columns:
        numbers = pd.to_numeric(table[column], errors="coerce")
        bad = numbers.isna() & table[column].notna()
        if bad.any():
            row = int(bad.idxmax())
            problems.append((("file",), f"{path.name}, column {column!r}, data row {row + 1}: "
                                        f"{table[column][row]!r} is not a number; accepted: numbers"))
    if not problems:
        time = pd.to_numeric(table[time_column]).to_numpy(float)
        if len(time) < 2 or not (np.diff(time) > 0).all():
            problems.append((("time_column",), f"{path.name}: column {time_column!r} does not increase from "
                                               "row to row; accepted: at least two rows, time increasing"))
    return problems


def regression_problems(config: dict) -> list[tuple[tuple, str]]:
    """Problems of a ``regression`` reference's file, if it exists (a missing one is made by
    ``hookload reference``): it must be a regression CSV this project wrote - never anything
    else, which ``hookload reference`` would overwrite."""
    path = Path(config["file"])
    if not path.exists():
        return []
    accepted = "accepted: a regression CSV written by 'hookload reference', or no file yet"
    if not path.is_file():
        return [(("file",), f"{display_path(path)} is not a file; {accepted}")]
    try:
        with path.open(encoding="utf-8") as handle:
            first = handle.readline()
        header = _header(path)
    except (OSError, UnicodeDecodeError) as error:
        return [(("file",), f"{display_path(path)} cannot be read ({error}); {accepted}")]
    if not first.startswith(f"{HEADER_PREFIX} {REGRESSION_TITLE}") or "time_s" not in header:
        return [(("file",), f"{display_path(path)} is not a regression reference (no '{HEADER_PREFIX} "
                            f"{REGRESSION_TITLE}' first line and time_s column); {accepted}")]
    return []


def _trace_reference(name: str, config: dict, scenario) -> ReferenceTrace:
    path = Path(config["file"])
    table = _read_csv(path)
    time_column = config.get("time_column", "time_s")
    factor = conversion_factor(_column_unit(time_column, config) or "s", "s")
    signals = {}
    for signal, column in config["columns"].items():
        to_signal_unit = conversion_factor(_column_unit(column, config), scenario.unit(signal))
        signals[signal] = table[column].to_numpy(float) * to_signal_unit
    return ReferenceTrace(name, "trace", table[time_column].to_numpy(float) * factor, signals,
                          f"measured trace {path.name}")


def _regression_reference(name: str, config: dict, scenario) -> ReferenceTrace:
    path = Path(config["file"])
    if not path.is_file():
        raise ReferenceUnavailable(f"regression file {path.name} does not exist yet; make it with "
                                   f"'hookload reference {scenario.path.name}'")
    table = _read_csv(path)
    signals = {}
    for signal in config.get("signals", scenario.recorded):
        column = scenario.column(signal)
        if column not in table.columns:
            raise ReferenceUnavailable(f"{path.name} has no column {column}; regenerate it with "
                                       f"'hookload reference {scenario.path.name}'")
        signals[signal] = table[column].to_numpy(float)
    return ReferenceTrace(name, "regression", table["time_s"].to_numpy(float), signals,
                          f"regression trace {path.name}")


def _thesis_reference(name: str, config: dict, scenario, time: np.ndarray,
                      signals: dict[str, np.ndarray]) -> ReferenceTrace:
    try:
        from .thesis_model import thesis_hook_load
    except ImportError:
        raise ReferenceUnavailable("hookload.scenarios.thesis_model (the port of the thesis's Matlab model) is "
                                   "not installed") from None
    interval = config.get("sample_interval_s", 1.0)
    position_signal = config.get("position", "hookload.string_travel")
    samples = np.arange(time[0], time[-1] + 1e-9, interval)
    position = np.interp(samples, time, signals[position_signal])
    matrix = scenario.test_matrix
    try:
        model = thesis_hook_load(samples, position, circulating=bool(matrix["circulation"]),
                                 expansion=int(matrix["expansion"]), seed=int(config.get("seed", 0)))
    except ValueError as error:
        raise ReferenceUnavailable(f"the thesis model refused the run's string position: {error}") from None
    load_signal = scenario.plot.get("load", "hookload.hook_load")
    return ReferenceTrace(name, "thesis_model", samples, {load_signal: model["hook_load_N"],
                                                          position_signal: position},
                          f"thesis model (Appendix A) on the run's {position_signal} at "
                          f"{1.0 / interval:g} Hz")


def load(name: str, scenario, time: np.ndarray, signals: dict[str, np.ndarray]) -> ReferenceTrace:
    """The reference ``name`` of ``scenario`` for a run with recorded ``time`` and ``signals``;
    raises :class:`ReferenceUnavailable`."""
    config = scenario.references[name]
    kind = config["kind"]
    if kind == "regression":
        return _regression_reference(name, config, scenario)
    if kind == "thesis_model":
        return _thesis_reference(name, config, scenario, time, signals)
    return _trace_reference(name, config, scenario)


# -- regression references --------------------------------------------------------------------

def regression_names(scenario) -> list[str]:
    """Names of the scenario's references of kind ``regression``."""
    return [name for name, config in scenario.references.items() if config["kind"] == "regression"]


def regression_scenario(scenario, name: str):
    """The scenario as the regression reference ``name`` runs it: its step, record interval,
    parameter overrides and recorded signals."""
    config = scenario.references[name]
    step = config.get("step_s", scenario.step)
    interval = config.get("record_interval_s", scenario.record_interval)
    components = copy.deepcopy(scenario.components)
    for target, value in config.get("overrides", {}).items():
        component, parameter = target.split(".", 1)
        components[component].parameters[parameter] = value
    return dataclasses.replace(scenario, step=step, record_interval=interval, components=components,
                               recorded=list(config.get("signals", scenario.recorded)))


def _git_revision() -> str:
    root = Path(__file__).resolve().parents[3]
    try:
        head = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=root, capture_output=True,
                              text=True, timeout=10)
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "fmu_src", "runner"], cwd=root,
                               capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return "unknown (no git)"
    if head.returncode != 0:
        return "unknown (not a git checkout)"
    return head.stdout.strip() + (" with uncommitted changes" if dirty.stdout.strip() else "")


def header_lines(scenario, reference_scenario, name: str, versions: dict) -> list[str]:
    """The comment lines that say how a regression file was made."""
    config = scenario.references[name]
    overrides = ", ".join(f"{k} = {v}" for k, v in config.get("overrides", {}).items()) or "none"
    fmus = "; ".join(f"{c.name}: {c.fmu.name} guid {c.guid}" + (f", build {versions['build_keys'][c.name][:16]}"
                                                                 if c.name in versions.get("build_keys", {}) else "")
                     for c in scenario.components.values())
    return [
        f"{REGRESSION_TITLE} '{name}' of scenario {scenario.name}",
        f"made by: hookload reference {display_path(scenario.path)} (regenerate the same way; never by hand)",
        f"made on: {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}",
        f"hookload {versions.get('hookload')}, git {_git_revision()}, fmpy {versions.get('fmpy')}, "
        f"pythonfmu {versions.get('pythonfmu')}, numpy {versions.get('numpy')}, python {platform.python_version()}",
        f"FMUs: {fmus}",
        f"run: {reference_scenario.scheme}, step {reference_scenario.step:g} s, recorded every "
        f"{reference_scenario.record_interval:g} s, {reference_scenario.start_time:g} to "
        f"{reference_scenario.stop_time:g} s; overrides: {overrides}",
        "columns: time and signals, unit after the last underscore",
    ]


def write_regression(path: Path, header: list[str], columns: dict[str, np.ndarray]) -> Path:
    """Write a regression CSV atomically: comment header, then ``time_s`` and the signals."""
    import pandas as pd

    table = pd.DataFrame(columns)

    def writer(temporary: Path) -> None:
        with temporary.open("w", encoding="utf-8", newline="") as handle:
            for line in header:
                handle.write(f"{HEADER_PREFIX} {line}\n")
            table.to_csv(handle, index=False, float_format="%.7g", lineterminator="\n")

    return atomic.write_with(path, writer)
