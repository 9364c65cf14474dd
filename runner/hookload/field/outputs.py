"""What a replay writes: pulls.csv, trace.csv, summary.json, replay.png and broomstick.png.

Every file is written atomically; units are in the column and key names (kN, m, s, m/s).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..atomic import write_with
from .drawworks import sensor_name
from .model import free_hanging_load, in_slips_load, steady_pulling_load
from .replay import Replay
from .string_fill import stroke_missing
from .trip import FROM_THE_TOP

PULLS_FILE, TRACE_FILE, SUMMARY_FILE = "pulls.csv", "trace.csv", "summary.json"
REPLAY_PLOT, BROOMSTICK_PLOT, CALIBRATION_PLOT = "replay.png", "broomstick.png", "calibration.png"
BROOMSTICK_FACTORS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)


def _kn(value: float) -> float:
    return value / 1e3


def _rms(values) -> float:
    values = np.asarray(values, dtype=float)
    return float(np.sqrt(np.mean(values ** 2))) if values.size else math.nan


def pull_rows(result: Replay) -> list[dict]:
    """One row a pull, units in the names."""
    rows = []
    for r in result.pulls:
        p = r.pull
        rows.append({
            "pull": p.number, "start_time_s": p.start_time_s, "end_time_s": p.end_time_s,
            "bit_depth_start_m": p.bit_depth_start_m, "pull_length_m": p.length_m, "pull_speed_m_per_s": p.speed_m_per_s,
            "measured_hook_load_kN": _kn(p.measured_steady_N), "predicted_hook_load_kN": _kn(r.predicted_steady_N),
            "error_kN": _kn(r.error_N), "measured_max_kN": _kn(p.measured_max_N),
            "predicted_max_kN": _kn(r.predicted_max_N), "overpull_kN": _kn(r.overpull_N),
            "flagged": r.overpull_N > result.threshold_N, "expected_hook_load_kN": _kn(r.expected_N)})
    return rows


def summary(result: Replay) -> dict:
    """Friction used, errors, flagged pulls and the service company's expected load on the same pulls."""
    measured = np.array([r.pull.measured_steady_N for r in result.pulls])
    errors = np.array([r.error_N for r in result.pulls])
    expected = np.array([r.expected_N for r in result.pulls])
    compared = np.isfinite(expected)
    expected_errors = expected[compared] - measured[compared]
    ours_there = errors[compared]
    trip = result.trip
    return {
        "trip": trip.name, "title": trip.title, "files": [str(path) for path in trip.files],
        "friction": {"cased_hole": result.friction.cased_hole, "open_hole": result.friction.open_hole,
                     "static_ratio": result.friction.static_ratio},
        "travelling_equipment_weight_kN": _kn(trip.travelling_weight),
        "drawworks": {"hook_load_sensor": sensor_name(trip.hook_load_sensor),
                      "sheave_efficiency": trip.sheave_efficiency, "number_of_lines": trip.number_of_lines},
        "pulls": len(result.pulls),
        "rms_error_kN": _kn(_rms(errors)), "mean_error_kN": _kn(float(errors.mean())) if errors.size else math.nan,
        "rms_error_percent": 100.0 * _rms(errors / measured) if errors.size else math.nan,
        "mean_error_percent": 100.0 * float(np.mean(errors / measured)) if errors.size else math.nan,
        "overpull_threshold_kN": _kn(result.threshold_N),
        "flagged_pulls": [{"pull": r.pull.number, "bit_depth_start_m": r.pull.bit_depth_start_m,
                           "overpull_kN": _kn(r.overpull_N)} for r in result.flagged()],
        "expected_hook_load": {
            "source": trip.expected.source if trip.expected else None, "pulls_compared": int(compared.sum()),
            "rms_error_kN": _kn(_rms(expected_errors)),
            "mean_error_kN": _kn(float(expected_errors.mean())) if expected_errors.size else math.nan,
            "rms_error_percent": 100.0 * _rms(expected_errors / measured[compared]) if expected_errors.size
            else math.nan,
            "ours_rms_error_kN_on_the_same_pulls": _kn(_rms(ours_there)),
        },
    }


def _cells(values) -> list[str]:
    """A column's cells as the table writes them: numbers of a float column to 6 significant digits
    (``%.6g``), NaN empty; whole numbers, True/False and text as they are."""
    column = np.asarray(values)
    if column.dtype.kind == "f":
        return ["" if math.isnan(value) else "%.6g" % value for value in column.tolist()]
    return [str(value) for value in column.tolist()]


def _write_csv(path: Path, columns: dict[str, np.ndarray | list]) -> Path:
    """``columns`` (name -> numbers, True/False or text, one a row) as a CSV table, the header first."""
    import csv

    if any(np.asarray(values).dtype.kind not in "biufU" for values in columns.values()):
        raise TypeError(f"{path.name}: a column of mixed or missing cells; accepted: numbers, True/False or text")
    cells = [_cells(values) for values in columns.values()]
    rows = zip(*cells) if cells else ()

    def writer(temporary: Path) -> None:
        with temporary.open("w", newline="") as handle:
            table = csv.writer(handle, lineterminator="\n")
            table.writerow(columns)
            table.writerows(rows)
    return write_with(path, writer)


def _finite_json(value):
    """JSON has no NaN: missing numbers become null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {key: _finite_json(item) for key, item in value.items()}
    if isinstance(value, list):
        return [_finite_json(item) for item in value]
    return value


def write_replay(result: Replay, folder: Path) -> dict[str, Path]:
    """Write the replay's five files into ``folder``; their paths by name."""
    folder = Path(folder)
    rows = pull_rows(result)
    written = {"pulls": _write_csv(folder / PULLS_FILE, {key: [row[key] for row in rows] for key in rows[0]}
                                   if rows else {"pull": []}),
               "trace": _write_csv(folder / TRACE_FILE, {
                   "time_s": result.time_s, "measured_hook_load_kN": result.measured / 1e3,
                   "predicted_hook_load_kN": result.predicted / 1e3,
                   "block_position_m": result.trip.log.channels["block_position"],
                   "bit_depth_m": result.trip.log.channels["bit_depth"]})}
    text = json.dumps(_finite_json(summary(result)), indent=2)
    written["summary"] = write_with(folder / SUMMARY_FILE, lambda temporary: temporary.write_text(text + "\n"))
    written["replay_plot"] = plot_replay(result, folder / REPLAY_PLOT)
    written["broomstick_plot"] = plot_broomstick(result, folder / BROOMSTICK_PLOT)
    return written


def _figure(*args, figsize: tuple[float, float], **kwargs):
    """A figure of ``figsize`` (in) and its axes (``Figure.subplots`` of ``args`` and ``kwargs``),
    drawn by Agg when saved: no pyplot, whose state machine and import only cost time here."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=figsize)
    return figure, figure.subplots(*args, **kwargs)


SPLIT_GAP_M = 1.5      # m: a pull that starts this close to where the one before it ended continues it
SPLIT_LENGTH = 1.3     # ... when the two together are no longer than this many of the trip's median pull


def split_pulls(pulls) -> dict[int, int]:
    """The pulls that continue the one before them, a joint or stand pulled in two goes (it starts
    within SPLIT_GAP_M of bit depth of where the pull before it ended, and the two together are no
    longer than SPLIT_LENGTH median pulls), as pull number -> the number of the pull it continues.
    ``pulls``: every pull found, those left out too, in time order."""
    if len(pulls) < 2:
        return {}
    median = float(np.median([pull.length_m for pull in pulls]))
    return {b.number: a.number for a, b in zip(pulls, pulls[1:])
            if abs(b.bit_depth_start_m - (a.bit_depth_start_m - a.length_m)) < SPLIT_GAP_M
            and a.length_m + b.length_m <= SPLIT_LENGTH * median}


def finish(figure, legend_axes, caption: str, ncol: int = 3) -> None:
    """Lay out ``figure`` with the legend of ``legend_axes`` below the plots, clear of the data, and
    ``caption`` (what the points are, in which units) under it."""
    import textwrap

    width, height = figure.get_size_inches()
    lines = textwrap.wrap(caption, width=int(width * 15.5))
    handles, labels = legend_axes.get_legend_handles_labels()
    # each label broken to its column's width (less the handle's), which a long one would overrun
    labels = ["\n".join(textwrap.wrap(label, int(width * 15.5 / ncol) - 8)) or label for label in labels]
    rows = math.ceil(len(labels) / ncol) if labels else 0
    tallest = max((sum(label.count("\n") + 1 for label in labels[column * rows:(column + 1) * rows])
                   for column in range(ncol)), default=0)   # the legend fills its columns one after another
    caption_in, legend_in = 0.1 + 0.16 * len(lines), (0.12 + 0.2 * rows + 0.13 * (tallest - rows)) if rows else 0.0
    figure.text(0.5, 0.08 / height, "\n".join(lines), ha="center", va="bottom", fontsize=8, color="0.2")
    if labels:
        figure.legend(handles, labels, loc="lower center", ncol=ncol, fontsize=8, frameon=False,
                      bbox_to_anchor=(0.5, caption_in / height))
    figure.tight_layout(rect=(0.0, (caption_in + legend_in) / height, 1.0, 1.0))


def title_lines(text: str, width: int = 110) -> str:
    """A figure's title broken into lines of at most ``width`` characters, so that a long trip
    title is read whole instead of cut at the figure's edges."""
    import textwrap

    return "\n".join(textwrap.wrap(text, width)) or text


def _save(figure, path: Path) -> Path:
    def writer(temporary: Path) -> None:
        figure.savefig(temporary, format="png", dpi=110, metadata={"Software": None})

    return write_with(path, writer)


def plot_replay(result: Replay, path: Path) -> Path:
    """Measured and predicted hook load against time, flagged pulls marked."""
    figure, axis = _figure(figsize=(11, 5.2))
    hours = result.time_s / 3600.0
    axis.plot(hours, result.measured / 1e3, color="0.45", lw=0.8, label="measured (rig log)")
    axis.plot(hours, result.predicted / 1e3, color="tab:blue", lw=1.0, label="predicted (model)")
    for r in result.flagged():
        axis.axvspan(r.pull.start_time_s / 3600.0, r.pull.end_time_s / 3600.0, color="tab:red", alpha=0.25)
    if result.flagged():
        axis.plot([], [], color="tab:red", alpha=0.25, lw=6, label="flagged pull (possible restriction)")
    axis.set_xlabel(f"time since {result.trip.log.start:%Y-%m-%d %H:%M} UTC (h)")
    axis.set_ylabel("hook load (kN)")
    axis.set_title(title_lines(result.trip.title, 120), fontsize=10)
    axis.grid(alpha=0.3)
    finish(figure, axis, "Hook load (kN) as the rig logged it and as the dynamic model predicts it, driven by the "
                         "logged block position, at every sample of the trip; a shaded span is a pull whose "
                         "overpull is flagged.", ncol=3)
    return _save(figure, path)


def plot_broomstick(result: Replay, path: Path) -> Path:
    """Hook load against bit depth, both branches: predicted steady curves for friction factors
    0.0 to 0.5 (in cased and open hole alike) pulling (pick-up, solid) and lowering (slack-off,
    dashed), the free-hanging weight, the measured steady loads of the pulls and lowering strokes
    and the service company's expected load."""
    trip = result.trip
    strokes = [r.pull for r in result.pulls]
    depths = np.array([pull.bit_depth_start_m for pull in strokes])
    speed = float(np.median([pull.speed_m_per_s for pull in strokes]))
    stroke = float(np.median([pull.length_m for pull in strokes]))
    grid = np.linspace(depths.min(), depths.max(), 8)
    figure, axis = _figure(figsize=(7.0, 8.0))
    from matplotlib import colormaps

    colours = colormaps["viridis"](np.linspace(0.0, 0.9, len(BROOMSTICK_FACTORS)))
    for factor, colour in zip(BROOMSTICK_FACTORS, colours):
        friction = trip.friction.with_factors(cased_hole=factor, open_hole=factor)
        for sign, style in ((1, "-"), (-1, "--")):
            loads = [steady_pulling_load(trip, depth, 0.5 * sign * stroke, sign * speed, friction) / 1e3
                     for depth in grid]
            label = f"friction factor {factor:.1f}" if sign > 0 else None
            axis.plot(loads, grid, style, color=colour, lw=1.0, label=label)
    axis.plot([], [], "k-", lw=1.0, label="pulling (pick-up)")
    axis.plot([], [], "k--", lw=1.0, label="lowering (slack-off)")
    axis.plot([free_hanging_load(trip, depth) / 1e3 for depth in grid], grid, ":", color="k", lw=1.2,
              label="free-hanging weight")
    axis.axvline(in_slips_load(trip) / 1e3, color="0.6", lw=0.8, ls=":", label="in slips (travelling equipment)")
    unfilled = trip.fills == FROM_THE_TOP   # the curves weigh the string full: its points get the fluid back
    for lowering, marker, colour, label in ((False, "o", "tab:orange", "measured, pulls"),
                                            (True, "v", "tab:blue", "measured, lowering strokes")):
        chosen = [r for r in result.pulls if r.pull.lowering == lowering]
        if chosen:
            loads = [r.pull.measured_steady_N + (stroke_missing(trip, r.pull) if unfilled else 0.0) for r in chosen]
            axis.plot([load / 1e3 for load in loads], [r.pull.bit_depth_start_m for r in chosen], marker, ms=4,
                      color=colour, ls="none", label=label + (" + the fluid the string lacks" if unfilled else ""))
    expected = [(r.expected_N / 1e3, r.pull.bit_depth_start_m) for r in result.pulls if math.isfinite(r.expected_N)]
    if expected:
        axis.plot(*zip(*expected), "x", ms=4, color="tab:red", ls="none",
                  label="service company's expected (TRIPEXPHKLD)")
    axis.invert_yaxis()
    axis.set_xlabel("hook load (kN)")
    axis.set_ylabel("bit depth at the stroke's start (m MD)")
    axis.set_title(f"{trip.name}: broomstick, both branches at {speed:.2f} m/s", fontsize=10)
    axis.grid(alpha=0.3)
    finish(figure, axis, "Points: each stroke's measured steady hook load (kN) at the bit depth where it starts "
                         "(m MD), pulls and lowering strokes apart; lines: the model's steady load at the median "
                         "stroke speed for each friction factor (cased and open hole alike), pulling (solid) and "
                         "lowering (dashed), and the string's free-hanging weight (dotted)."
                         + (" The curves weigh the string full; it runs in unfilled (`[string] fills`), so each "
                            "point adds back the fluid its empty bore lacked over the stroke." if unfilled else ""),
           ncol=2)
    return _save(figure, path)


def plot_calibration(calibration, pulls, path: Path) -> Path:
    """Measured and fitted steady loads of the strokes, and their residuals, against bit depth."""
    depths = [pull.bit_depth_start_m for pull in pulls]
    figure, (loads, residuals) = _figure(1, 2, figsize=(9, 5.6), sharey=True)
    loads.plot(calibration.measured / 1e3, depths, "o", ms=4, color="tab:orange", label="measured")
    loads.plot(calibration.predicted / 1e3, depths, "-", color="tab:blue", label="fitted model")
    loads.set_xlabel("steady hook load (kN)")
    loads.set_ylabel("bit depth at the stroke's start (m MD)")
    loads.invert_yaxis()
    residuals.plot(calibration.residuals / 1e3, depths, "o", ms=4, color="tab:gray")
    residuals.axvline(0.0, color="k", lw=0.8)
    residuals.set_xlabel("measured - fitted (kN)")
    fitted = ", ".join(f"{name} = {value:.4g}" for name, value in calibration.values.items())
    figure.suptitle(f"{calibration.trip.name}: {fitted}; residual RMS {calibration.rms_N / 1e3:.1f} kN", fontsize=10)
    for axis in (loads, residuals):
        axis.grid(alpha=0.3)
    finish(figure, loads, "Points: each stroke's measured hook load (kN, the median of its moving samples) at the "
                          "bit depth where it starts (m MD); line: the model fitted on all of them (least squares); "
                          "right: measured minus fitted (kN).", ncol=2)
    return _save(figure, path)
