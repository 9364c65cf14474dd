"""Parameter sweeps: one scenario run for many parameter sets on a Dask cluster, one table.

A sweep is a list of variants, each a set of scenario overrides: the cartesian product of the
``--grid`` axes, and with ``--samples`` N Monte Carlo draws (uniform over each ``--range``,
from a seeded generator) for every grid point.  The client resolves the scenario and every
variant and reads the FMUs and the reference traces once; the workers get them through Dask
(:mod:`hookload.cosim.worker_inputs`, once per worker), never as paths, and each task carries only its
variant's values and resolved settings.  Every variant is simulated in a Dask worker process,
and its hook load reduced to a few numbers: the mean and the lowest over the steady part of
the pull (:func:`steady_part`: the block at full speed, not the rest before it or the ramps) and
the peak over the whole run.  A variant is another system than the base scenario, so it is
judged by those numbers and by the checks that do not compare it with the base scenario's
regression references (the model's own trace of the unchanged scenario); with
``references=True`` (``--references``) by those as well.  A variant no check judges has the
status ``ran``.  Nothing is written per variant unless ``--traces`` asks for the traces, which
come back with the rows.  The client
writes the rows, one per variant in variant order, as a CSV table and a summary plot, and the
traces, all atomically.
"""
from __future__ import annotations

import contextlib
import dataclasses
import difflib
import itertools
import json
import logging
import math
import sys
import time
import tomllib
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from ..atomic import write_with  # noqa: E402
from ..scenarios import checks, references, report, scenario_data  # noqa: E402
from ..scenarios.loading import parse, with_overrides  # noqa: E402
from ..scenarios.resolving import resolve  # noqa: E402
from ..scenarios.scenario import Scenario, ScenarioError  # noqa: E402
from ..scenarios.schema import SCHEMA  # noqa: E402
from . import interrupts, master  # noqa: E402

if TYPE_CHECKING:
    from .worker_inputs import SweepInputs

TABLE_FILE = "sweep.csv"
PLOT_FILE = "sweep.png"
LOAD_SIGNAL = "hookload.hook_load"
RAN = "ran"
FULL_SPEED = 0.99
"""The steady part of a pull: the block moving at this fraction of its highest speed or more
(the validation report's full-speed rule, :meth:`hookload.validation.traces.Trace.steady`)."""
_SIMULATION_KEYS = tuple(SCHEMA["properties"]["simulation"]["properties"])
# References the client reads from their files once; a thesis_model reference is made by each
# variant from its own trace.
_READ_FROM_FILES = ("regression", "trace")
# A sweep whose scheduler has had no worker this long (s) gives up on the variants not run; a
# local cluster's nannies restart a worker that dies within a few seconds.
NO_WORKER_TIMEOUT_S = 120.0
MAX_VARIANTS = 100_000   # variants of one sweep: about 14 h on 2 cores at the ~1 s a variant of test01 takes
_WATCH_S, _POLL_S = 1.0, 0.05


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
    """One variant as a worker runs it: its index, its values and its resolved run settings
    (:func:`scenario_data.run_settings`); plain data, no path.  ``trace`` asks for its trace."""

    index: int
    values: dict[str, Any]
    settings: dict
    trace: bool = False


@dataclass
class PreparedSweep:
    """A sweep ready to run: the client's resolved scenario (with its deciding checks only), the
    inputs every worker shares, the tasks of the variants that resolved and the rows of those
    that did not."""

    scenario: Scenario
    inputs: SweepInputs
    tasks: list[VariantTask]
    rejected: list[dict]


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
    count = math.prod(len(axis.values) for axis in grid_axes) * (samples or 1)
    if count > MAX_VARIANTS:
        sizes = " x ".join([*(str(len(axis.values)) for axis in grid_axes), *([str(samples)] if samples else [])])
        raise SweepError(f"{sizes} = {count} variants; accepted: at most {MAX_VARIANTS} in one sweep (split it, "
                         "or sample it with fewer --samples)")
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


# -- the client: every input read once ------------------------------------------------------

def _deciding(scenario, with_references: bool):
    """The scenario with only the deciding checks that judge a variant and the references they
    compare with: without ``with_references``, none that compares with a regression reference;
    the block velocity recorded, for the steady part of the pull."""
    regression = {name for name, config in scenario.references.items() if config["kind"] == "regression"}
    deciding = [check for check in scenario.checks if not check.get("informational", False)
                and (with_references or check.get("reference") not in regression)]
    needed = {check["reference"] for check in deciding if "reference" in check}
    velocity = velocity_signal(scenario)
    recorded = scenario.recorded if velocity in scenario.recorded else [*scenario.recorded, velocity]
    return dataclasses.replace(scenario, checks=deciding, recorded=recorded,
                               references={k: v for k, v in scenario.references.items() if k in needed})


def velocity_signal(scenario) -> str:
    """The signal that feeds the block velocity of the load's component, by which the steady
    part of a pull is found; raises ScenarioError if nothing feeds it."""
    load_component = _load_signal(scenario).split(".", 1)[0]
    for connection in scenario.connections:
        if connection.target == load_component and connection.input == "block_velocity":
            return f"{connection.source}.{connection.output}"
    raise ScenarioError([f"connections: nothing feeds {load_component}.block_velocity; accepted: a scenario whose "
                         "block velocity comes from a component (a sweep measures the hook load over the steady "
                         "part of the pull, the block at full speed)"])


def steady_part(velocity: np.ndarray) -> np.ndarray:
    """The samples of the steady pull: the block moving up at :data:`FULL_SPEED` of its highest
    speed of the run or more; none if it never moves up."""
    top = float(np.max(velocity)) if velocity.size else 0.0
    return (velocity >= FULL_SPEED * top) if top > 0 else np.zeros(velocity.size, dtype=bool)


def prepare(scenario_path: Path, base_overrides: list[str], plan: list[Variant], fmu_paths: dict[str, Path],
            traces: bool = False, references: bool = False,
            resolved_one: Callable[[], None] | None = None) -> PreparedSweep:
    """Resolve the scenario and every variant here, on the client (the base overrides, then the
    variant's), read the FMUs and the references the variants' checks compare with (with
    ``references`` the base scenario's regression references too), once: after this nothing of
    the sweep reads a file.  A variant that does not resolve gets an error row; ``resolved_one`` is
    called after each variant (a progress bar: a large grid takes a while).
    :mod:`hookload.cosim.worker_inputs` imports Dask: it is imported here, and in the other functions
    that need it, so that the command line starts quickly."""
    from . import worker_inputs

    parsed = parse(scenario_path, base_overrides)
    scenario = _deciding(resolve(parsed, fmu_paths), references)
    fmus, ids = {}, {}
    for component in scenario.components.values():
        try:
            data = component.fmu.read_bytes()
        except OSError as error:
            raise ScenarioError([f"components.{component.name}: FMU {component.fmu} cannot be read: "
                                 f"{error.strerror or error}"]) from None
        ids[component.fmu] = worker_inputs.fmu_id(data)
        fmus[ids[component.fmu]] = data
    read = {name: scenario_data.reference_data(_read_reference(name, scenario))
            for name, config in scenario.references.items() if config["kind"] in _READ_FROM_FILES}
    inputs = worker_inputs.SweepInputs(scenario_data.to_data(scenario, ids), read, fmus,
                                       worker_inputs.installed_release())
    tasks, rejected = [], []
    for variant in plan:
        try:
            resolved = resolve(with_overrides(parsed, variant.overrides), fmu_paths)
        except ScenarioError as error:
            rejected.append(error_row(variant, _one_line("\n".join(error.lines))))
            continue
        finally:
            if resolved_one is not None:
                resolved_one()
        tasks.append(VariantTask(variant.index, variant.values, scenario_data.run_settings(resolved), traces))
    return PreparedSweep(scenario, inputs, tasks, rejected)


def _read_reference(name: str, scenario):
    """A reference read from its file, or the reason it cannot be had."""
    empty = np.zeros(0)
    try:
        return references.load(name, scenario, empty, {})
    except references.ReferenceUnavailable as error:
        return error


# -- one variant, in a worker ------------------------------------------------------------------

def _load_signal(scenario) -> str:
    return scenario.plot.get("load", LOAD_SIGNAL)


def error_row(task: VariantTask | Variant, message: str = "") -> dict:
    """A row without results: that of a variant that did not run, ``message`` saying why."""
    return {"variant": task.index, **task.values, "status": "error", "failed_checks": "",
            "hook_load_mean": math.nan, "hook_load_peak": math.nan, "hook_load_min": math.nan, "unit": "",
            "simulated_s": 0.0, "wall_s": 0.0, "error": message}


def run_variant(task: VariantTask, inputs: str) -> dict:
    """Simulate one variant with the sweep's ``inputs`` (the name they are registered under on
    this worker), evaluate its deciding checks and reduce its hook load: its row, and with
    ``task.trace`` its trace (time and signals) for the client to write."""
    from . import worker_inputs

    started = time.perf_counter()
    row, trace = error_row(task), None
    try:
        shared = worker_inputs.on_this_worker(inputs)
        scenario = scenario_data.with_run_settings(shared.scenario, task.settings)
        result = master.simulate(scenario, extracted=shared.extracted)
        signal = _load_signal(scenario)
        row["unit"] = scenario.unit(signal)
        row["simulated_s"] = result.simulated_s
        if result.failure:
            row["error"] = str(result.failure)
        if result.time.size and task.trace:
            trace = {"time": result.time, "signals": result.signals}
        if result.time.size:
            load = result.signals[signal]
            steady = steady_part(result.signals[velocity_signal(scenario)])
            row["hook_load_peak"] = float(np.max(load))
            if steady.any():
                row["hook_load_mean"] = float(np.mean(load[steady]))
                row["hook_load_min"] = float(np.min(load[steady]))
        if not result.failure:
            loaded = _references(scenario, shared.references, result) if result.time.size > 1 else {}
            results = checks.evaluate_all(scenario, result.time, result.signals, loaded)
            judged = [r for r in results if r.status != checks.NOT_JUDGED]
            row["status"] = checks.verdict(results) if judged else RAN
            row["failed_checks"] = "; ".join(r.name for r in judged if not r.passed)
    except Exception as error:
        row["error"] = str(error) if isinstance(error, worker_inputs.WorkerInputsError) else (
            f"{type(error).__name__}: {error}")
    row["error"] = _one_line(row["error"])
    row["wall_s"] = time.perf_counter() - started
    return {"row": row, "trace": trace}


def _references(scenario, read: dict, result) -> dict:
    """The scenario's references: those the client read from files, and those made from this
    run's own trace (the thesis model)."""
    loaded = {}
    for name in scenario.references:
        try:
            loaded[name] = read[name] if name in read else references.load(name, scenario, result.time,
                                                                             result.signals)
        except references.ReferenceUnavailable as error:
            loaded[name] = error
    return loaded


def trace_path(folder: str | Path, index: int) -> Path:
    """Where ``--traces`` puts the trace of variant ``index``."""
    return Path(folder) / f"variant_{index:04d}.csv"


def _one_line(text: str) -> str:
    return " | ".join(line.strip() for line in text.splitlines() if line.strip())


# -- the cluster -------------------------------------------------------------------------------

def run_on_dask(prepared: PreparedSweep, scheduler: str | None = None, workers: int | None = None,
                progress: Callable[[dict], None] | None = None, traces_dir: Path | None = None) -> list[dict]:
    """Run the variants on the Dask scheduler at ``scheduler``, or on a local cluster of
    ``workers`` single-threaded processes; the rows in variant order, the rejected variants'
    among them.  The sweep's inputs go to every worker once (:mod:`hookload.cosim.worker_inputs`);
    the traces come back with the rows and are written into ``traces_dir`` here.  A variant
    that raises or whose worker dies gets an error row; the others go on.  When the scheduler has
    had no worker for NO_WORKER_TIMEOUT_S, the variants not run get an error row saying so and
    the rows are returned (the finished ones among them).  Dask is imported
    here, on first use, so that the command line starts quickly."""
    from dask.distributed import Client, LocalCluster, as_completed

    from . import worker_inputs

    rows = []

    def done(row: dict) -> None:
        rows.append(row)
        if progress:
            progress(row)

    for row in prepared.rejected:
        done(row)
    if not prepared.tasks:
        return sorted(rows, key=lambda row: row["variant"])
    if scheduler:
        client, cluster = Client(scheduler, timeout="20s"), None
    else:
        # The workers leave Ctrl-C to this process, and their log to the rows: a variant's failure
        # is its row's error; what a worker logs as the cluster closes (a heartbeat that found the
        # scheduler gone, with its traceback, on a busy machine) is no one's business but Dask's.
        with interrupts.ignored():
            cluster = LocalCluster(n_workers=max(1, workers or 1), threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=None, silence_logs=logging.CRITICAL)
        client = Client(cluster)
    name = f"hookload-sweep-{uuid.uuid4().hex}"
    futures = []
    try:
        try:
            client.register_plugin(prepared.inputs, name=name)
        except Exception as error:
            message = _one_line(str(error) if isinstance(error, worker_inputs.WorkerInputsError) else (
                f"the workers could not take the sweep's inputs: {type(error).__name__}: {error}; accepted: "
                f"{prepared.inputs.release} installed on every worker"))
            for task in prepared.tasks:
                done(error_row(task, message))
            return sorted(rows, key=lambda row: row["variant"])
        futures = client.map(run_variant, prepared.tasks, inputs=name, pure=False, retries=0)
        by_key = {future.key: task for future, task in zip(futures, prepared.tasks)}
        completed, watch = as_completed(futures), _WorkerWatch(client)
        while not completed.is_empty():
            if not completed.has_ready():
                if watch.given_up():
                    message = (f"not run: the scheduler had no worker for {NO_WORKER_TIMEOUT_S:g} s (every worker "
                               "died or none joined); accepted: a cluster whose workers run")
                    for task in by_key.values():
                        done(error_row(task, message))
                    break
                time.sleep(_POLL_S)
                continue
            future = next(completed)
            if future.status not in ("finished", "error", "cancelled"):
                # lost with its worker and waiting for another: watched again, not waited for
                completed.add(future)
                continue
            task = by_key.pop(future.key)
            if future.status == "finished":
                result = future.result()
                row = result["row"]
                if result["trace"] is not None and traces_dir is not None:
                    _write_trace(traces_dir, prepared.scenario, row, result["trace"])
            else:
                problem = future.exception()
                row = error_row(task, _one_line(f"the worker gave no result: {type(problem).__name__}: {problem}"))
            future.release()
            done(row)
        return sorted(rows, key=lambda row: row["variant"])
    finally:
        if futures:
            client.cancel(futures)
        # ValueError: the scheduler never stored the inputs; KeyError: a worker never took them.
        with contextlib.suppress(ValueError, KeyError):
            client.unregister_worker_plugin(name)
        client.close()
        if cluster is not None:
            cluster.close()


class _WorkerWatch:
    """Whether the scheduler has had no worker for NO_WORKER_TIMEOUT_S (asked every _WATCH_S)."""

    def __init__(self, client):
        self.client = client
        self.asked = self.seen = time.monotonic()

    def given_up(self) -> bool:
        now = time.monotonic()
        if now - self.asked >= _WATCH_S:
            self.asked = now
            if self.client.scheduler_info().get("workers"):
                self.seen = now
        return now - self.seen >= NO_WORKER_TIMEOUT_S


def _write_trace(folder: Path, scenario, row: dict, trace: dict) -> None:
    """Write a variant's trace atomically; a trace that cannot be written makes its row an error."""
    try:
        report.write_trace(trace_path(folder, row["variant"]), scenario, trace["time"], trace["signals"])
    except OSError as error:
        row["status"] = "error"
        row["error"] = " | ".join(filter(None, [row["error"], f"the trace could not be written: {error}"]))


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
    """The steady pull's mean and lowest hook load and the run's peak against the first swept
    parameter, one line per combination of the other grid axes (a friction sweep gives the
    broomstick chart)."""
    mean_column = next(c for c in frame.columns if c.startswith("hook_load_mean"))
    peak_column = next(c for c in frame.columns if c.startswith("hook_load_peak"))
    min_column = next(c for c in frame.columns if c.startswith("hook_load_min"))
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
                  label=f"steady mean {label}".strip())
        axis.plot(positions, group[min_column], marker="v", linestyle="none" if scatter else ":", color=colour,
                  label=f"steady lowest {label}".strip())
        if not numeric:
            axis.set_xticks(positions, [str(value) for value in group[first]])
    axis.set_xlabel(first)
    axis.set_ylabel(f"hook load ({unit})" if unit else "hook load")
    axis.set_title(f"{title}\nmean and lowest over the steady pull (block at full speed), peak over the run",
                   fontsize="medium")
    axis.grid(True, alpha=0.3)
    axis.legend(fontsize="small")
    figure.tight_layout()
    try:
        write_with(path, lambda temporary: figure.savefig(temporary, format="png", dpi=110))
    finally:
        plt.close(figure)
    return path


def print_rows(rows: list[dict], file=sys.stdout) -> None:
    """One line per failed variant."""
    for row in rows:
        if row["status"] == "error":
            print(f"variant {row['variant']}: error: {row['error']}", file=file)
