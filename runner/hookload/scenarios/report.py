"""Outputs of a run: trace CSV, JSON summary, plot in the thesis's style, and the batch's table and page."""
from __future__ import annotations

import csv
import html
import json
import math
from dataclasses import fields
from pathlib import Path

import numpy as np

from .. import atomic
from .checks import CheckResult, not_judged, worst

TRACE_FILE, SUMMARY_FILE, PLOT_FILE = "trace.csv", "summary.json", "plot.png"
PAGE_FILE = "index.html"
# References are drawn wider and translucent under the simulated line: where they agree, the
# reference shows as a band round it.
_REFERENCE_STYLE = {"regression": dict(linestyle="-", linewidth=3.0, alpha=0.5, color="tab:orange"),
                    "trace": dict(linestyle="-", linewidth=0.8, color="tab:green", alpha=0.8),
                    "thesis_model": dict(linestyle="-", linewidth=1.0, marker="o", markersize=3, color="tab:red")}
_REFERENCE_KIND = {"regression": "regression reference", "trace": "trace", "thesis_model": "thesis model"}
_SIMULATED_ON_TOP = 3     # matplotlib zorder: lines default to 2


def write_trace(path: Path, scenario, time: np.ndarray, signals: dict[str, np.ndarray]) -> Path:
    """The recorded trace as CSV: ``time_s`` and one column per signal, unit in the name; each
    value to nine significant digits (``%.9g``), an unrecorded one (NaN) left empty."""
    columns = {"time_s": time, **{scenario.column(signal): values for signal, values in signals.items()}}
    table = np.column_stack([np.asarray(values, dtype=float) for values in columns.values()])

    def writer(temporary: Path) -> None:
        with temporary.open("w", encoding="utf-8", newline="") as handle:
            csv.writer(handle, lineterminator="\n").writerow(columns)
            handle.writelines(",".join("" if value != value else "%.9g" % value for value in row) + "\n"
                              for row in table.tolist())

    return atomic.write_with(path, writer)


def _scale(values: np.ndarray, unit: str) -> tuple[float, str]:
    if unit == "N" and values.size and np.nanmax(np.abs(values)) > 2e4:
        return 1e-3, "kN"
    return 1.0, unit


def reference_label(name: str, kind: str) -> str:
    """Legend text of a reference: its kind, and its name where that says more."""
    described = _REFERENCE_KIND[kind]
    return described if name in (kind, kind.split("_")[0]) else f"{name} ({described})"


def _pyplot():
    """matplotlib's pyplot on the Agg backend, imported as a plot is drawn: a run that writes its
    trace alone (the extra seeds of ``hookload validate``, a worker process each) does not import it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_figure(scenario, time: np.ndarray, signals: dict[str, np.ndarray], references: dict, status: str):
    """The figure of :func:`write_plot`, or None without a load signal; the simulated line is
    drawn over the references, so that both stay visible where they agree."""
    load = scenario.plot.get("load")
    position = scenario.plot.get("position")
    if load is None or load not in signals or time.size == 0:
        return None
    figure, load_axis = _pyplot().subplots(figsize=(9, 4.5), dpi=100)
    factor, unit = _scale(signals[load], scenario.unit(load))
    load_axis.plot(time, signals[load] * factor, color="tab:blue", linewidth=0.8, label="hook load (simulated)",
                   zorder=_SIMULATED_ON_TOP)
    for name, reference in references.items():
        if load in reference.signals:
            load_axis.plot(reference.time, reference.signals[load] * factor,
                           label=f"hook load: {reference_label(name, reference.kind)}",
                           **_REFERENCE_STYLE[reference.kind])
    load_axis.set_xlabel("time [s]")
    load_axis.set_ylabel(f"hook load [{unit}]")
    load_axis.grid(True, alpha=0.3)
    handles, labels = load_axis.get_legend_handles_labels()
    if position and position in signals:
        position_axis = load_axis.twinx()
        position_axis.plot(time, signals[position], color="black", linewidth=1.0, linestyle=":",
                           label="string position")
        position_axis.set_ylabel(f"string position [{scenario.unit(position)}]")
        more_handles, more_labels = position_axis.get_legend_handles_labels()
        handles, labels = handles + more_handles, labels + more_labels
    load_axis.legend(handles, labels, loc="lower right", fontsize=7, framealpha=0.8)
    load_axis.set_title(f"{scenario.plot.get('title', scenario.title)}  [{status}]", fontsize=10)
    figure.tight_layout()
    return figure


def write_plot(path: Path, scenario, time: np.ndarray, signals: dict[str, np.ndarray], references: dict,
               status: str) -> Path | None:
    """Hook load and string position against time, references overlaid (thesis figures 18-28)."""
    figure = plot_figure(scenario, time, signals, references, status)
    if figure is None:
        return None
    atomic.write_with(path, lambda temporary: figure.savefig(temporary, format="png"))
    _pyplot().close(figure)
    return path


def status_text(row: dict, loud: bool = False) -> str:
    """A row's status with the number of deciding checks a shortened run did not judge, e.g.
    'pass, 3 checks not judged (shortened run)'; ``loud`` writes any status but pass in capitals."""
    status = row["status"].upper() if loud and row["status"] != "pass" else row["status"]
    count = row.get("not_judged", 0)
    if count:
        status += f", {count} check{'s' if count > 1 else ''} not judged (shortened run)"
    return status


def summary_table(rows: list[dict]) -> str:
    """The batch's table: scenario, status, worst deciding check, wall time."""
    header = ("scenario", "status", "worst check", "wall s")
    lines = [(row["scenario"], status_text(row, loud=True),
              row.get("worst") or row.get("error") or "-", f"{row.get('wall_s', math.nan):.1f}") for row in rows]
    widths = [max(len(header[i]), *(len(line[i]) for line in lines)) if lines else len(header[i]) for i in range(4)]
    widths[2] = min(widths[2], 90)
    text = [" | ".join(h.ljust(w) for h, w in zip(header, widths)), "-+-".join("-" * w for w in widths)]
    for line in lines:
        text.append(" | ".join((cell if len(cell) <= w else cell[:w - 3] + "...").ljust(w)
                               for cell, w in zip(line, widths)))
    return "\n".join(text)


_CHECK_FIELDS = {f.name for f in fields(CheckResult)}


def page_rows(out_dir: Path) -> list[dict]:
    """Every scenario's current result, read from ``OUT/<scenario>/summary.json`` (whichever
    command wrote it last), in the batch table's row format.  Only complete result folders count:
    ones with a summary, and not the hidden ``.<scenario>.*`` folders a run writes before it moves
    them into place (one is left behind only by a run killed outright)."""
    rows = []
    for path in sorted(Path(out_dir).glob(f"*/{SUMMARY_FILE}")):
        if path.parent.name.startswith("."):
            continue
        try:
            summary = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as error:
            rows.append({"scenario": path.parent.name, "status": "error", "error": f"unreadable {path.name}: {error}"})
            continue
        results = [CheckResult(**{k: v for k, v in check.items() if k in _CHECK_FIELDS}) for check in summary["checks"]]
        deciding = worst(results)
        failure = summary.get("error")
        rows.append({"scenario": summary["scenario"], "title": summary.get("title") or summary["scenario"],
                     "status": summary["status"], "worst": deciding.line() if deciding else None,
                     "not_judged": len(not_judged(results)),
                     "wall_s": summary.get("timings", {}).get("wall_s", math.nan),
                     "plot": "plot" in summary.get("outputs", {}),
                     "error": failure["message"] if failure else None})
    return rows


def write_page(out_dir: Path, latest: list[dict] = ()) -> Path:
    """One HTML page with the table and every scenario's plot side by side: each scenario's
    latest result, from ``latest`` (the rows of the command just run, which include runs that
    crashed before writing a summary) and else from its summary on disk."""
    merged = {row["scenario"]: row for row in page_rows(out_dir)}
    merged.update({row["scenario"]: row for row in latest})
    rows = [merged[name] for name in sorted(merged)]
    cells = []
    for row in rows:
        name = html.escape(row["scenario"])
        status = html.escape(row["status"])
        worst = html.escape(row.get("worst") or row.get("error") or "-")
        cells.append(f"<tr class='{status}'><td><a href='{name}/{SUMMARY_FILE}'>{name}</a></td>"
                     f"<td>{html.escape(status_text(row))}</td>"
                     f"<td>{worst}</td><td>{row.get('wall_s', math.nan):.1f}</td></tr>")
    figures = []
    for row in rows:
        name = html.escape(row["scenario"])
        if row.get("plot"):
            figures.append(f"<figure><a href='{name}/{PLOT_FILE}'><img src='{name}/{PLOT_FILE}' alt='{name}'></a>"
                           f"<figcaption>{html.escape(row.get('title', row['scenario']))} - "
                           f"{html.escape(status_text(row))}</figcaption></figure>")
        else:
            figures.append(f"<figure><figcaption>{name}: no plot ({html.escape(row.get('error') or row['status'])})"
                           "</figcaption></figure>")
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>hookload batch</title>
<style>
body {{ font-family: sans-serif; margin: 1em; }}
table {{ border-collapse: collapse; }} td, th {{ border: 1px solid #ccc; padding: 2px 8px; text-align: left; }}
tr.fail td, tr.error td {{ background: #fdd; }} tr.pass td {{ background: #efe; }}
.grid {{ display: grid; grid-template-columns: repeat(auto-fill, minmax(560px, 1fr)); gap: 8px; }}
figure {{ margin: 0; }} img {{ width: 100%; }} figcaption {{ font-size: 0.8em; }}
</style></head><body>
<h1>Hook-load scenarios</h1>
<table><tr><th>scenario</th><th>status</th><th>worst deciding check</th><th>wall s</th></tr>
{chr(10).join(cells)}
</table>
<h2>Hook load and string position</h2>
<div class="grid">
{chr(10).join(figures)}
</div></body></html>
"""
    return atomic.write_text(Path(out_dir) / PAGE_FILE, page)
