"""Running scenarios: one in this process, or many in parallel worker processes.

pythonfmu FMUs run Python under the GIL, so parallel scenarios need processes.  Each scenario
runs in a fresh process of its own (started with ``spawn``), so that one that crashes - even
one whose FMU aborts the process - ends only itself; the others go on.  A worker re-reads its
scenario file and reports progress and its result as JSON lines over a pipe.
"""
from __future__ import annotations

import errno
import importlib.metadata
import json
import multiprocessing
import multiprocessing.connection
import os
import platform
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from tqdm import tqdm

from ..atomic import atomic_folder, write_json
from ..fmus.build import stored_build_key
from ..scenarios import checks, references, report
from ..scenarios.loading import parse
from ..scenarios.resolving import resolve
from . import interrupts, master


def versions(scenario) -> dict:
    """Versions of the tools and FMUs a run used."""
    def version(package: str) -> str:
        try:
            return importlib.metadata.version(package)
        except importlib.metadata.PackageNotFoundError:
            return "not installed"

    build_keys = {name: key for name, component in scenario.components.items()
                  if (key := stored_build_key(component.fmu)) is not None}
    return {
        "hookload": version("hookload"), "fmpy": version("fmpy"), "pythonfmu": version("pythonfmu"),
        "numpy": version("numpy"), "python": platform.python_version(),
        "fmus": {name: {"file": str(c.fmu), "model_identifier": c.model_identifier, "guid": c.guid,
                        "generation_tool": c.generation_tool, "version": c.fmu_version,
                        "build_key": build_keys.get(name)}
                 for name, c in scenario.components.items()},
        "build_keys": build_keys,
    }


def settings(scenario, order: list[str]) -> dict:
    """The run's settings as the summary records them."""
    return {
        "start_time_s": scenario.start_time, "stop_time_s": scenario.stop_time, "step_s": scenario.step,
        "record_interval_s": scenario.record_interval, "scheme": scenario.scheme, "order": order,
        "parameters": {name: c.parameters for name, c in scenario.components.items()},
        "connections": [f"{c.source}.{c.output} -> {c.target}.{c.input}" for c in scenario.connections],
        "recorded": {signal: scenario.column(signal) for signal in scenario.recorded},
        "files": [str(path) for path in scenario.sources],
    }


def run_scenario(scenario, out_dir: Path, progress: Callable[[float], None] | None = None) -> dict:
    """Simulate, check and write ``OUT/<scenario>/`` (trace.csv, summary.json, plot.png) as one
    folder that replaces the older one whole, or not at all; return the batch table's row."""
    started = time.perf_counter()
    result = master.simulate(scenario, progress)
    simulated = time.perf_counter()
    folder = Path(out_dir) / scenario.name
    loaded = checks.load_references(scenario, result.time, result.signals) if result.time.size > 1 else {}
    results = [] if result.failure else checks.evaluate_all(scenario, result.time, result.signals, loaded)
    status = "error" if result.failure else checks.verdict(results)
    worst = checks.worst(results)
    unjudged = [r.name for r in checks.not_judged(results)]
    checked = time.perf_counter()
    failure = result.failure
    error = None if failure is None else {"component": failure.component, "call": failure.call,
                                          "time_s": failure.time_s, "status": failure.status, "log": failure.log,
                                          "message": str(failure)}
    stopped = None if result.stopped is None else {"component": result.stopped.component,
                                                   "time_s": result.stopped.time_s, "message": str(result.stopped)}
    outputs = {"summary": report.SUMMARY_FILE}
    with atomic_folder(folder) as written:
        if result.time.size:
            report.write_trace(written / report.TRACE_FILE, scenario, result.time, result.signals)
            outputs["trace"] = report.TRACE_FILE
            available = {name: ref for name, ref in loaded.items() if isinstance(ref, references.ReferenceTrace)}
            if report.write_plot(written / report.PLOT_FILE, scenario, result.time, result.signals, available,
                                 status):
                outputs["plot"] = report.PLOT_FILE
        wall = time.perf_counter() - started
        summary = {
            "scenario": scenario.name, "file": str(scenario.path), "title": scenario.title,
            "description": scenario.description, "test_matrix": scenario.test_matrix, "status": status,
            "error": error, "stopped": stopped, "versions": versions(scenario),
            "settings": settings(scenario, result.order),
            "simulated_s": result.simulated_s, "steps": result.steps_done,
            "checks": [r.as_dict() for r in results],
            "not_judged": unjudged,
            "references": {name: (ref.source if isinstance(ref, references.ReferenceTrace) else f"unavailable: {ref}")
                           for name, ref in loaded.items()},
            "timings": {"wall_s": wall, "simulation_s": simulated - started, "checks_s": checked - simulated,
                        "outputs_s": wall - (checked - started), **result.timings.as_dict(),
                        "real_time_factor": (result.simulated_s / (simulated - started) if simulated > started
                                             else None)},
            "fmu_logs": {name: log[-20:] for name, log in result.logs.items() if log},
            "outputs": outputs,
        }
        write_json(written / report.SUMMARY_FILE, summary)
    return {"scenario": scenario.name, "title": scenario.title, "status": status,
            "worst": worst.line() if worst else (f"{failure.component}: {failure.reason}" if failure
                                                 else "no deciding checks"),
            "wall_s": wall, "simulated_s": result.simulated_s, "plot": "plot" in outputs,
            "error": str(failure) if failure else None, "stopped": stopped and stopped["message"],
            "checks": [r.line() for r in results], "not_judged": len(unjudged),
            "do_step_s": result.timings.do_step_total_s, "loop_s": result.timings.loop_s}


def run_trace(scenario, out_dir: Path, progress: Callable[[float], None] | None = None) -> dict:
    """Simulate and write ``OUT/<scenario>/trace.csv`` only, without checks, plot or summary (the
    extra seeds of ``hookload validate``); return the batch table's row."""
    started = time.perf_counter()
    result = master.simulate(scenario, progress)
    if result.time.size:
        report.write_trace(Path(out_dir) / scenario.name / report.TRACE_FILE, scenario, result.time, result.signals)
    failure = result.failure
    return {"scenario": scenario.name, "title": scenario.title, "status": "error" if failure else "pass",
            "worst": f"{failure.component}: {failure.reason}" if failure else "trace only",
            "wall_s": time.perf_counter() - started, "error": str(failure) if failure else None}


def make_references(scenario, progress: Callable[[float], None] | None = None) -> dict:
    """Run every regression reference of a scenario and write its file; the batch table's row."""
    started = time.perf_counter()
    written, problems = [], []
    for name in references.regression_names(scenario):
        reference_scenario = references.regression_scenario(scenario, name)
        result = master.simulate(reference_scenario, progress)
        if result.failure:
            problems.append(f"{name}: {result.failure}")
            continue
        columns = {"time_s": result.time,
                   **{scenario.column(signal): result.signals[signal] for signal in reference_scenario.recorded}}
        header = references.header_lines(scenario, reference_scenario, name, versions(scenario))
        written.append(str(references.write_regression(Path(scenario.references[name]["file"]), header, columns)))
    status = "error" if problems else "pass"
    return {"scenario": scenario.name, "title": scenario.title, "status": status,
            "worst": "; ".join(problems) or ", ".join(Path(p).name for p in written) or "no regression reference",
            "wall_s": time.perf_counter() - started, "written": written, "error": "; ".join(problems) or None}


# -- parallel runs ----------------------------------------------------------------------------

@dataclass
class Task:
    """One scenario for a worker: its file, the --set overrides and what to do with it."""

    path: Path
    overrides: list[str]
    fmu_paths: dict[str, str]
    out_dir: str
    action: str
    simulated_s: float
    name: str
    result: dict | None = field(default=None)


def _worker(connection, task_json: str) -> None:
    task = json.loads(task_json)

    def send(message: dict) -> None:
        connection.send_bytes(json.dumps(message).encode())

    try:
        interrupts.taken()
        parsed = parse(task["path"], task["overrides"])
        # a trace alone compares with nothing: its command read the references as it resolved the scenario
        scenario = resolve(parsed, {name: Path(p) for name, p in task["fmu_paths"].items()},
                           read_references=task["action"] != "trace")

        def report_progress(now: float) -> None:
            send({"progress": now - scenario.start_time})

        if task["action"] == "reference":
            row = make_references(scenario, report_progress)
        elif task["action"] == "trace":
            row = run_trace(scenario, Path(task["out_dir"]), report_progress)
        else:
            row = run_scenario(scenario, Path(task["out_dir"]), report_progress)
        send({"done": row})
    except BaseException as error:
        send({"done": {"scenario": Path(task["path"]).stem, "status": "error", "worst": None, "wall_s": 0.0,
                       "error": f"{type(error).__name__}: {error}", "traceback": traceback.format_exc(),
                       "errno": error.errno if isinstance(error, OSError) else None}})
    finally:
        connection.close()


def _crashed(task: Task, exit_code: int | None, wall: float) -> dict:
    how = f"signal {-exit_code}" if exit_code is not None and exit_code < 0 else f"exit code {exit_code}"
    return {"scenario": task.name, "title": task.name, "status": "error", "worst": None, "wall_s": wall,
            "error": f"the worker process crashed ({how}) before reporting", "plot": False}


def time_bar(total_s: float, label: str, show: bool, bar_format: str) -> tqdm:
    """A progress bar over simulated seconds on standard error.  It counts whole milliseconds,
    so that the steps :func:`advance` makes add up to its total exactly."""
    return tqdm(total=round(total_s * 1000), unit="s", unit_scale=1e-3, desc=label, disable=not show,
                file=sys.stderr, dynamic_ncols=True, bar_format=bar_format)


def advance(bar: tqdm, seconds: float) -> None:
    """Move a :func:`time_bar` on by ``seconds``, never past its total (where tqdm warns about
    clamping and shows a negative time remaining)."""
    bar.update(max(0, min(round(seconds * 1000), bar.total - bar.n)))


# A task that failed so (the output's file system full or read-only) stops the tasks not started:
# they would fail alike.
NO_ROOM = (errno.ENOSPC, errno.EDQUOT, errno.EROFS)


def run_parallel(tasks: list[Task], jobs: int, show_progress: bool = True, label: str = "simulated") -> list[dict]:
    """Run the tasks, at most ``jobs`` at a time, each in its own process; rows in task order.
    Raises OSError once the running tasks have ended if one found no room for its output
    (:data:`NO_ROOM`); the tasks not started then are not run."""
    context = multiprocessing.get_context("spawn")
    pending = list(tasks)
    running: dict = {}
    no_room = None
    bar = time_bar(sum(t.simulated_s for t in tasks), label, show_progress,
                   "{l_bar}{bar}| {n:.0f}/{total:.0f} s [{elapsed}<{remaining}]")
    try:
        while pending or running:
            while pending and len(running) < max(1, jobs):
                task = pending.pop(0)
                receiver, sender = context.Pipe(duplex=False)
                process = context.Process(target=_worker, args=(sender, json.dumps({
                    "path": str(task.path), "overrides": task.overrides, "fmu_paths": task.fmu_paths,
                    "out_dir": task.out_dir, "action": task.action})), daemon=True)
                with interrupts.ignored():
                    process.start()
                sender.close()
                running[receiver] = [process, task, 0.0, time.perf_counter()]
            for receiver in multiprocessing.connection.wait(list(running), timeout=1.0):
                process, task, shown, started = running[receiver]
                try:
                    message = json.loads(receiver.recv_bytes())
                except EOFError:
                    process.join()
                    task.result = _crashed(task, process.exitcode, time.perf_counter() - started)
                    advance(bar, task.simulated_s - shown)
                    del running[receiver]
                    continue
                if "progress" in message:
                    now = min(float(message["progress"]), task.simulated_s)
                    advance(bar, now - shown)
                    running[receiver][2] = max(shown, now)
                    continue
                task.result = message["done"]
                if task.result.get("errno") in NO_ROOM:
                    no_room = OSError(task.result["errno"], os.strerror(task.result["errno"]))
                    pending.clear()
                advance(bar, task.simulated_s - shown)
                bar.write(f"{task.name}: {task.result['status']}", file=sys.stderr)
                process.join()
                receiver.close()
                del running[receiver]
    finally:
        for process, *_ in running.values():
            process.terminate()
            process.join()
        bar.close()
    if no_room is not None:
        raise no_room
    return [task.result for task in tasks]
