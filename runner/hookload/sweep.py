"""Parameter sweeps: one scenario run for many parameter sets on a Dask cluster, one table.

A sweep is a list of variants, each a set of scenario overrides: the cartesian product of the
``--grid`` axes, and with ``--samples`` N Monte Carlo draws (uniform over each ``--range``,
from a seeded generator) for every grid point.  Every variant is simulated in a Dask worker
process, its deciding checks evaluated, and its hook load reduced to a few numbers; nothing is
written per variant unless ``--traces`` asks for the traces.  The rows, one per variant in
variant order, make a CSV table and a summary plot, both written atomically.
"""
from __future__ import annotations

import dataclasses
import difflib
import itertools
import json
import logging
import math
import sys
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from . import checks, master, report  # noqa: E402
from .atomic import write_with  # noqa: E402
from .scenario import SCHEMA, ScenarioError, parse, resolve  # noqa: E402

TABLE_FILE = "sweep.csv"
PLOT_FILE = "sweep.png"
LOAD_SIGNAL = "hookload.hook_load"
_SIMULATION_KEYS = tuple(SCHEMA["properties"]["simulation"]["properties"])


class SweepError(ValueError):
    """A --grid, --range or --samples argument that cannot make a sweep; one line."""


@dataclass(frozen=True)
class Axis:
    """One swept scenario key: as written, its full override key and its values (TOML text)."""

    name: str
    key: str
    values: tuple[str, ...] = ()
    low: float | None = None
    high: float | None = None
    integer: bool = False


@dataclass(frozen=True)
class Variant:
    """One parameter set of a sweep: its index and the value of every axis."""

    index: int
    values: dict[str, Any]
    overrides: tuple[str, ...]


@dataclass(frozen=True)
class VariantTask:
    """Everything a worker needs to run one variant."""

    index: int
    path: str
    overrides: tuple[str, ...]
    fmu_paths: dict[str, str]
    values: dict[str, Any]
    traces_dir: str | None = None


def _toml_value(text: str) -> Any:
    try:
        return tomllib.loads(f"value = {text.strip()}")["value"]
    except tomllib.TOMLDecodeError:
        return text.strip()


def _toml_text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    return repr(value)


def _split(argument: str, option: str, accepted: str) -> tuple[str, str]:
    key, separator, text = argument.partition("=")
    if not separator or not key.strip() or not text.strip():
        raise SweepError(f"{option} {argument}: malformed; accepted: {accepted}")
    return key.strip(), text.strip()


def parse_grid(argument: str) -> tuple[str, tuple[str, ...]]:
    """``key=v1,v2,...`` as the key and the values' TOML texts."""
    key, text = _split(argument, "--grid", "KEY=V1,V2,..., e.g. mu_kinetic_bha=0.7,0.8,0.9")
    values = tuple(value.strip() for value in text.split(","))
    if any(not value for value in values):
        raise SweepError(f"--grid {argument}: an empty value; accepted: KEY=V1,V2,... with no empty value")
    return key, values


def parse_range(argument: str) -> tuple[str, float, float]:
    """``key=lo:hi`` as the key and the bounds."""
    accepted = "KEY=LOW:HIGH with numbers LOW <= HIGH, e.g. mu_kinetic_bha=0.6:1.0"
    key, text = _split(argument, "--range", accepted)
    low_text, separator, high_text = text.partition(":")
    try:
        low, high = float(low_text), float(high_text)
    except ValueError:
        raise SweepError(f"--range {argument}: malformed; accepted: {accepted}") from None
    if not separator or not (math.isfinite(low) and math.isfinite(high)) or low > high:
        raise SweepError(f"--range {argument}: malformed; accepted: {accepted}")
    return key, low, high


def _settable(scenario) -> dict[str, list[str]]:
    """Per component, the names of the FMU parameters a scenario may set."""
    return {name: [v.name for v in component.variables.values()
                   if v.causality == "parameter" and v.variability != "constant"]
            for name, component in scenario.components.items()}


def resolve_key(scenario, key: str, option: str) -> tuple[str, str | None]:
    """The full override key of a swept key and the FMU type of the variable it sets (None for a
    simulation key).  Accepted: ``simulation.NAME``, ``components.C.parameters.P``, ``C.P`` and a
    bare ``P`` that only one component has."""
    settable = _settable(scenario)
    parts = key.split(".")
    component = parameter = None
    if parts[0] == "simulation" and len(parts) == 2:
        if parts[1] in _SIMULATION_KEYS:
            return key, None
    elif parts[0] == "components" and len(parts) >= 4 and parts[2] == "parameters":
        component, parameter = parts[1], ".".join(parts[3:])
    elif len(parts) >= 2 and parts[0] in settable:
        component, parameter = parts[0], ".".join(parts[1:])
    elif len(parts) == 1:
        owners = [name for name, names in settable.items() if key in names]
        if len(owners) > 1:
            raise SweepError(f"{option} {key}: ambiguous key; accepted: one of "
                             + ", ".join(f"{owner}.{key}" for owner in owners))
        if owners:
            component, parameter = owners[0], key
    if component in settable and parameter in settable[component]:
        variable = scenario.components[component].variables[parameter]
        return f"components.{component}.parameters.{parameter}", variable.type
    known = [*(f"simulation.{name}" for name in _SIMULATION_KEYS),
             *(f"{owner}.{name}" for owner, names in settable.items() for name in names)]
    close = difflib.get_close_matches(key, known, n=3) or difflib.get_close_matches(
        key, [name.split(".", 1)[1] for name in known], n=3)
    hint = f"closest: {', '.join(close)}" if close else "a parameter of a component (see `hookload variables`)"
    raise SweepError(f"{option} {key}: unknown key; accepted: simulation.NAME or COMPONENT.PARAMETER; {hint}")


def build_axes(scenario, grids: list[str], ranges: list[str], samples: int | None) -> tuple[list[Axis], list[Axis]]:
    """Check the sweep arguments against the scenario; the grid axes and the Monte Carlo axes."""
    if samples is not None and samples < 1:
        raise SweepError(f"--samples {samples}: accepted: an integer >= 1")
    if ranges and samples is None:
        raise SweepError("--range needs --samples N; accepted: --samples N --range KEY=LOW:HIGH")
    if samples is not None and not ranges:
        raise SweepError("--samples needs at least one --range KEY=LOW:HIGH")
    if not grids and not ranges:
        raise SweepError("nothing to sweep; accepted: --grid KEY=V1,V2,... and/or --samples N --range KEY=LOW:HIGH")
    grid_axes, random_axes, seen = [], [], {}
    for argument in grids:
        name, values = parse_grid(argument)
        key, _ = resolve_key(scenario, name, "--grid")
        grid_axes.append(Axis(name, key, values))
    for argument in ranges:
        name, low, high = parse_range(argument)
        key, value_type = resolve_key(scenario, name, "--range")
        if value_type not in (None, "Real", "Integer"):
            raise SweepError(f"--range {argument}: {name} is a {value_type} parameter; accepted: a number "
                             "parameter (Real or Integer)")
        random_axes.append(Axis(name, key, low=low, high=high, integer=value_type == "Integer"))
    for axis in (*grid_axes, *random_axes):
        if axis.key in seen:
            raise SweepError(f"{axis.name}: swept twice (also as {seen[axis.key]}); accepted: each key once")
        seen[axis.key] = axis.name
    return grid_axes, random_axes


def variants(grid_axes: list[Axis], random_axes: list[Axis], samples: int | None, seed: int) -> list[Variant]:
    """Every grid point, each with the same ``samples`` seeded uniform draws over the ranges."""
    draws: list[dict[str, Any]] = [{}]
    if random_axes:
        uniform = np.random.default_rng(seed).random((samples, len(random_axes)))
        draws = []
        for row in uniform:
            draw = {}
            for axis, fraction in zip(random_axes, row):
                value = axis.low + float(fraction) * (axis.high - axis.low)
                draw[axis.name] = int(round(value)) if axis.integer else value
            draws.append(draw)
    keys = {axis.name: axis.key for axis in (*grid_axes, *random_axes)}
    result = []
    for point in itertools.product(*(axis.values for axis in grid_axes)):
        for draw in draws:
            values = {axis.name: _toml_value(text) for axis, text in zip(grid_axes, point)} | draw
            overrides = [f"{axis.key}={text}" for axis, text in zip(grid_axes, point)]
            overrides += [f"{keys[name]}={_toml_text(value)}" for name, value in draw.items()]
            result.append(Variant(len(result), values, tuple(overrides)))
    return result


# -- one variant, in a worker ------------------------------------------------------------------

def _deciding(scenario):
    """The scenario with only its deciding checks and the references they compare with."""
    deciding = [check for check in scenario.checks if not check.get("informational", False)]
    needed = {check["reference"] for check in deciding if "reference" in check}
    return dataclasses.replace(scenario, checks=deciding,
                               references={k: v for k, v in scenario.references.items() if k in needed})


def _load_signal(scenario) -> str:
    return scenario.plot.get("load", LOAD_SIGNAL)


def error_row(task: VariantTask, message: str = "") -> dict:
    """A row without results: that of a variant that did not run, ``message`` saying why."""
    return {"variant": task.index, **task.values, "status": "error", "failed_checks": "",
            "hook_load_mean": math.nan, "hook_load_peak": math.nan, "hook_load_min": math.nan, "unit": "",
            "simulated_s": 0.0, "wall_s": 0.0, "error": message}


def run_variant(task: VariantTask) -> dict:
    """Simulate one variant, evaluate its deciding checks and reduce its hook load: its row."""
    started = time.perf_counter()
    row = error_row(task)
    try:
        parsed = parse(task.path, task.overrides)
        scenario = _deciding(resolve(parsed, {name: Path(p) for name, p in task.fmu_paths.items()}))
        result = master.simulate(scenario)
        signal = _load_signal(scenario)
        row["unit"] = scenario.unit(signal)
        row["simulated_s"] = result.simulated_s
        if result.failure:
            row["error"] = str(result.failure)
        if result.time.size and task.traces_dir:
            report.write_trace(trace_path(task.traces_dir, task.index), scenario, result.time, result.signals)
        if result.time.size:
            load = result.signals[signal]
            row["hook_load_mean"] = float(np.mean(load))
            row["hook_load_peak"] = float(np.max(load))
            row["hook_load_min"] = float(np.min(load))
        if not result.failure:
            loaded = checks.load_references(scenario, result.time, result.signals) if result.time.size > 1 else {}
            results = checks.evaluate_all(scenario, result.time, result.signals, loaded)
            row["status"] = checks.verdict(results)
            row["failed_checks"] = "; ".join(r.name for r in results if not r.passed)
    except ScenarioError as error:
        row["error"] = "\n".join(error.lines)
    except Exception as error:
        row["error"] = f"{type(error).__name__}: {error}"
    row["error"] = _one_line(row["error"])
    row["wall_s"] = time.perf_counter() - started
    return row


def trace_path(folder: str | Path, index: int) -> Path:
    """Where ``--traces`` puts the trace of variant ``index``."""
    return Path(folder) / f"variant_{index:04d}.csv"


def _one_line(text: str) -> str:
    return " | ".join(line.strip() for line in text.splitlines() if line.strip())


# -- the cluster -------------------------------------------------------------------------------

def run_on_dask(tasks: list[VariantTask], scheduler: str | None = None, workers: int | None = None,
                progress: Callable[[dict], None] | None = None) -> list[dict]:
    """Run the variants on the Dask scheduler at ``scheduler``, or on a local cluster of
    ``workers`` single-threaded processes; the rows in variant order.  A variant that raises or
    whose worker dies gets an error row; the others go on.  Dask is imported here, on first use,
    so that the command line starts quickly."""
    from dask.distributed import Client, LocalCluster, as_completed

    if scheduler:
        client, cluster = Client(scheduler, timeout="20s"), None
    else:
        cluster = LocalCluster(n_workers=max(1, workers or 1), threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None, silence_logs=logging.ERROR)
        client = Client(cluster)
    futures = []
    try:
        futures = client.map(run_variant, tasks, pure=False, retries=0)
        by_key = {future.key: task for future, task in zip(futures, tasks)}
        rows = []
        for future in as_completed(futures):
            task = by_key[future.key]
            if future.status == "finished":
                row = future.result()
            else:
                problem = future.exception()
                row = error_row(task, _one_line(f"the worker gave no result: {type(problem).__name__}: {problem}"))
            future.release()
            rows.append(row)
            if progress:
                progress(row)
        return sorted(rows, key=lambda row: row["variant"])
    finally:
        if futures:
            client.cancel(futures)
        client.close()
        if cluster is not None:
            cluster.close()


# -- the table and the plot --------------------------------------------------------------------

def table(rows: list[dict], axes: list[Axis]):
    """The rows as a DataFrame; the hook-load columns carry the load's unit in their names."""
    frame = pd.DataFrame(rows)
    units = sorted({row["unit"] for row in rows if row["unit"]})
    unit = units[0] if len(units) == 1 else ""
    suffix = f"_{unit}" if unit else ""
    frame = frame.drop(columns="unit").rename(columns={
        f"hook_load_{kind}": f"hook_load_{kind}{suffix}" for kind in ("mean", "peak", "min")})
    order = ["variant", *(axis.name for axis in axes), "status", "failed_checks",
             *(f"hook_load_{kind}{suffix}" for kind in ("mean", "peak", "min")), "simulated_s", "wall_s", "error"]
    return frame[order].sort_values("variant").reset_index(drop=True)


def write_table(path: Path, frame) -> Path:
    """Write the table as CSV atomically."""
    return write_with(path, lambda temporary: frame.to_csv(temporary, index=False))


def write_summary_plot(path: Path, frame, axes: list[Axis], title: str) -> Path:
    """Mean and peak hook load against the first swept parameter, one line per combination of
    the other grid axes (a friction sweep gives the broomstick chart)."""
    mean_column = next(c for c in frame.columns if c.startswith("hook_load_mean"))
    peak_column = next(c for c in frame.columns if c.startswith("hook_load_peak"))
    unit = mean_column[len("hook_load_mean"):].lstrip("_")
    first = axes[0].name
    numeric = pd.api.types.is_numeric_dtype(frame[first]) and not pd.api.types.is_bool_dtype(frame[first])
    others = [axis.name for axis in axes[1:] if axis.values]
    groups = list(frame.groupby(others, sort=False)) if others else [((), frame)]
    scatter = any(not axis.values for axis in axes) or len(groups) > 8
    figure, axis = plt.subplots(figsize=(8, 5))
    for number, (values, group) in enumerate(groups):
        label = ", ".join(f"{name}={value}" for name, value in zip(others, np.atleast_1d(values)))
        group = group.sort_values(first) if numeric else group
        positions = group[first] if numeric else np.arange(len(group))
        colour = f"C{number % 10}"
        axis.plot(positions, group[peak_column], marker="^", linestyle="none" if scatter else "-", color=colour,
                  label=f"peak {label}".strip())
        axis.plot(positions, group[mean_column], marker="o", linestyle="none" if scatter else "--", color=colour,
                  label=f"mean {label}".strip())
        if not numeric:
            axis.set_xticks(positions, [str(value) for value in group[first]])
    axis.set_xlabel(first)
    axis.set_ylabel(f"hook load ({unit})" if unit else "hook load")
    axis.set_title(title)
    axis.grid(True, alpha=0.3)
    axis.legend(fontsize="small")
    figure.tight_layout()
    try:
        write_with(path, lambda temporary: figure.savefig(temporary, format="png", dpi=110))
    finally:
        plt.close(figure)
    return path


def tasks_for(scenario_path: Path, base_overrides: list[str], plan: list[Variant],
              fmu_paths: dict[str, Path], traces_dir: Path | None = None) -> list[VariantTask]:
    """One task per variant: the base overrides, then the variant's; with ``traces_dir`` each
    variant writes its trace there."""
    paths = {name: str(path) for name, path in fmu_paths.items()}
    folder = str(traces_dir.resolve()) if traces_dir else None
    return [VariantTask(variant.index, str(scenario_path), (*base_overrides, *variant.overrides), paths,
                        variant.values, folder) for variant in plan]


def print_rows(rows: list[dict], file=sys.stdout) -> None:
    """One line per failed variant."""
    for row in rows:
        if row["status"] == "error":
            print(f"variant {row['variant']}: error: {row['error']}", file=file)
