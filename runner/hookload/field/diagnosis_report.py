"""What ``hookload diagnose`` writes: diagnosis.json, diagnosis.md (the anomalies' table, the
friction trend and the friction across the well's trips), friction.png (the factor per pull
against bit depth and time, with its band), well_friction.png (the same for the trip after the
well's earlier trips) and hole.png (the well's vertical section with where each anomaly sits).

Every file is written atomically (in the caller's :func:`atomic.output_set`); units are in the
key and column names.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..atomic import write_text
from .diagnosis import UNDECIDED, Diagnosis
from .friction_trend import FrictionTrend
from .well_friction import WellFriction, file_name
from .well_friction import markdown as well_markdown
from .well_friction import plot as plot_well
from .outputs import _figure, _finite_json, _save, finish
from .trip import Trip

JSON_FILE, MARKDOWN_FILE, FRICTION_PLOT, HOLE_PLOT = "diagnosis.json", "diagnosis.md", "friction.png", "hole.png"
WELL_PLOT = "well_friction.png"
COLOURS = {"ledge": "tab:red", "key_seat": "tab:purple", "tight_hole": "tab:orange", "cuttings_bed": "tab:brown",
           "sticking": "tab:blue", UNDECIDED: "0.5"}
LISTED_CANDIDATES = 5   # candidate depths written per anomaly in the table (all in the JSON)


def diagnosis_rows(diagnoses: list[Diagnosis]) -> list[dict]:
    """One row an anomaly: kind, confidence, pattern, strokes, candidate depths with their
    half-widths (m MD), the catches (stroke, bit depth m, size kN, at break-over; flagged False:
    a meeting that stood out in a stroke the flag did not raise) and the evidence."""
    return [{"anomaly": number, "kind": d.kind, "confidence": d.confidence, "pattern": d.pattern,
             "strokes": list(d.strokes), "open_kinds": list(d.open_kinds),
             "depth_m": d.depth_m if math.isfinite(d.depth_m) else None,
             "candidates": [{"depth_m": round(c.depth_m, 3), "half_width_m": round(c.half_width_m, 3),
                             "elements": list(dict.fromkeys(c.elements))} for c in d.candidates],
             "catches": [{"stroke": c.stroke, "bit_depth_m": round(c.bit_depth_m, 3),
                          "size_kN": round(c.size_N / 1e3, 1),
                          "travel_m": round(c.travel_m, 2), "rest_s": round(c.rest_s, 1), "breakout": c.breakout,
                          "flagged": c.flagged}
                         for c in d.catches],
             "evidence": d.evidence}
            for number, d in enumerate(diagnoses, start=1)]


def summary(trip: Trip, strokes: int, diagnoses: list[Diagnosis], trend: FrictionTrend, well: WellFriction,
            injected: str | None = None) -> dict:
    named = [d for d in diagnoses if d.kind != UNDECIDED]
    return {"trip": trip.name, "title": trip.title, "strokes": strokes, "injected": injected,
            "anomalies": len(diagnoses), "named": len(named),
            "diagnoses": diagnosis_rows(diagnoses), "friction_trend": trend.as_dict(), "well_friction": well.as_dict()}


def _depths(d: Diagnosis) -> str:
    if not d.candidates:
        return "-"
    shown = sorted(d.candidates, key=lambda c: -c.depth_m)[:LISTED_CANDIDATES]
    text = ", ".join(f"{c.depth_m:.1f} +/- {c.half_width_m:.1f}" for c in shown)
    return text + (f" (+{len(d.candidates) - len(shown)} more)" if len(d.candidates) > len(shown) else "")


def markdown(data: dict, diagnoses: list[Diagnosis], trend: FrictionTrend, well: WellFriction) -> str:
    lines = [f"# Diagnosis of {data['trip']}", "", data["title"], ""]
    if data["injected"]:
        lines += [f"With an injected restriction: {data['injected']}.", ""]
    lines += [f"{data['strokes']} strokes; {data['anomalies']} anomalies caught, {data['named']} of them named.", ""]
    if diagnoses:
        lines += ["| # | kind | confidence | pattern | strokes | hole depth (m MD, deepest first) | evidence |",
                  "|---|---|---|---|---|---|---|"]
        for number, d in enumerate(diagnoses, start=1):
            kind = d.kind if d.kind != UNDECIDED else f"undecided ({', '.join(d.open_kinds)})"
            lines.append(f"| {number} | {kind} | {d.confidence:.2f} | {d.pattern} | "
                         f"{', '.join(map(str, d.strokes))} | {_depths(d)} | {d.evidence} |")
        lines.append("")
    mean, sd = trend.baseline
    alarm = f"alarm at pull {trend.alarm}" if trend.alarm is not None else "no alarm"
    lines += ["## Friction trend", "",
              f"The {trend.parameter} factor fitted on each pull alone: baseline {mean:.4f} +/- {sd:.4f} over the "
              f"first pulls; {alarm} (one-sided CUSUM, k = 0.5, h = 5).", "",
              "| pull | bit depth (m) | factor | sd | CUSUM |", "|---|---|---|---|---|"]
    for pull, value in zip(trend.pulls, trend.cusum):
        lines.append(f"| {pull.number} | {pull.bit_depth_m:.1f} | {pull.factor:.4f} | {pull.sd:.4f} | "
                     f"{'-' if not math.isfinite(value) else f'{value:.2f}'} |")
    earlier = ", ".join(t.name for t in well.trips if t.name != data["trip"]) or "none"
    lines += ["", "## Friction across the well's trips", "",
              f"Well {well.well}; its earlier trips that the trip file's `[forecast] priors` name: {earlier}. "
              "Each trip's strokes of each direction against the latest earlier trip's of the same direction (its "
              "mean and scatter the baseline, a one-sided CUSUM of the later trip's factors, k = 0.5, h = 5).", "",
              *well_markdown(well)]
    return "\n".join(lines).rstrip() + "\n"


def plot_friction(trend: FrictionTrend, title: str, band_sigma: float, path: Path) -> Path:
    """The factor per pull with its band against bit depth and against time."""
    figure, axes = _figure(1, 2, figsize=(10, 4.6), sharey=True)
    factor = np.array([p.factor for p in trend.pulls])
    sd = np.array([p.sd for p in trend.pulls])
    depth = np.array([p.bit_depth_m for p in trend.pulls])
    hours = np.array([p.time_s for p in trend.pulls]) / 3600.0
    for ax, x, label in ((axes[0], depth, "bit depth at the pull's start (m MD)"),
                         (axes[1], hours, "time from the log's start (h)")):
        ax.errorbar(x, factor, yerr=band_sigma * sd, fmt="o", ms=4, capsize=2, color="tab:blue",
                    label=f"factor fitted on the pull, +/- {band_sigma:g} sd")
        ax.axhline(trend.baseline[0], color="0.3", lw=1, label="baseline (first pulls)")
        ax.axhspan(trend.baseline[0] - trend.baseline[1], trend.baseline[0] + trend.baseline[1], color="0.85",
                   label="baseline +/- its scatter")
        if trend.alarm is not None:
            at = next(i for i, p in enumerate(trend.pulls) if p.number == trend.alarm)
            ax.plot(x[at], factor[at], "r^", ms=10, label=f"trend alarm (pull {trend.alarm})")
        ax.set_xlabel(label)
        ax.grid(alpha=0.3)
    axes[0].invert_xaxis()
    axes[0].set_ylabel(f"{trend.parameter} friction factor")
    axes[0].set_title(title, fontsize=9, loc="left")
    finish(figure, axes[0], "Each point: the friction factor fitted on that pull alone (the forecaster's fit), its "
           "band the fit's standard deviation; the alarm is a one-sided CUSUM of the rise over the baseline's scatter.")
    return _save(figure, path)


def section_path(trip: Trip) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Measured depth, true vertical depth and horizontal displacement (m) of the survey stations,
    by the average-angle method (Bourgoyne et al., Applied Drilling Engineering, SPE 1986, 8.2:
    dTVD = dMD cos(mean inclination), dH = dMD sin(mean inclination); azimuth changes neglected,
    the displacement measured along the hole)."""
    t = trip.trajectory
    step = np.diff(t.md_m)
    mean = np.radians(0.5 * (t.inclination_deg[1:] + t.inclination_deg[:-1]))
    return (t.md_m, np.concatenate([[0.0], np.cumsum(step * np.cos(mean))]) + t.md_m[0],
            np.concatenate([[0.0], np.cumsum(step * np.sin(mean))]))


def plot_hole(trip: Trip, diagnoses: list[Diagnosis], path: Path) -> Path:
    """The well's vertical section with each anomaly's candidate depths marked by its kind."""
    figure, ax = _figure(figsize=(7, 6.4))
    md, tvd, across = section_path(trip)
    deepest = trip.deepest_bit_depth
    inside = md <= deepest + 50.0
    ax.plot(across[inside], tvd[inside], color="0.4", lw=2, label="the hole (survey)")
    bit = np.interp(deepest, md, tvd), np.interp(deepest, md, across)
    ax.plot(bit[1], bit[0], "ks", ms=6, label=f"deepest bit depth {deepest:.0f} m MD")
    labelled = set()
    for number, d in enumerate(diagnoses, start=1):
        depths = np.array([c.depth_m for c in d.candidates])
        if depths.size == 0:
            continue
        label = d.kind if d.kind not in labelled else None
        labelled.add(d.kind)
        ax.plot(np.interp(depths, md, across), np.interp(depths, md, tvd), "o", color=COLOURS[d.kind], ms=5,
                mfc="none" if d.kind == UNDECIDED else COLOURS[d.kind], label=label)
        first = max(depths)
        ax.annotate(f"{number}", (np.interp(first, md, across), np.interp(first, md, tvd)), fontsize=8,
                    xytext=(5, 0), textcoords="offset points")
    ax.invert_yaxis()
    ax.set_xlabel("horizontal displacement along the hole (m)")
    ax.set_ylabel("true vertical depth (m)")
    ax.set_title(trip.title, fontsize=9, loc="left")
    ax.grid(alpha=0.3)
    finish(figure, ax, "Each marker: a hole depth that explains an anomaly's catches (numbered as in "
           "diagnosis.md; hollow: undecided kind); joints of one length repeat a restriction's candidates one "
           "joint apart.")
    return _save(figure, path)


def write_diagnosis(folder: Path, trip: Trip, strokes: int, diagnoses: list[Diagnosis], trend: FrictionTrend,
                    well: WellFriction, injected: str | None = None) -> dict[str, Path]:
    """Write the five files into ``folder``; their paths by name."""
    folder = Path(folder)
    data = summary(trip, strokes, diagnoses, trend, well, injected)
    return {"json": write_text(folder / JSON_FILE, json.dumps(_finite_json(data), indent=2) + "\n"),
            "markdown": write_text(folder / MARKDOWN_FILE, markdown(data, diagnoses, trend, well)),
            "friction_plot": plot_friction(trend, trip.title, trip.band_sigma, folder / FRICTION_PLOT),
            "well_plot": plot_well(well, folder / WELL_PLOT),
            "hole_plot": plot_hole(trip, diagnoses, folder / HOLE_PLOT)}


FIELD_INJECTIONS = 5   # injections a kind and trip in the field report (benchmarks/diagnosis.py: 20)


def field_section(rows: list[tuple[Trip, object, FrictionTrend]]) -> list[str]:
    """The Markdown of the field report's diagnosis part: per trip (its :class:`DiagnosisScore`
    and friction trend) the kind named right on injected restrictions, the nearest candidate
    depth within its target, the restrictions said fixed in the hole by the second stroke (of
    those two strokes or more meet), the false diagnoses and the trend alarm on the log as it is."""
    lines = ["## Diagnosis: where restrictions sit and what they are", "",
             f"`hookload diagnose` on each trip: {FIELD_INJECTIONS} restrictions of each kind the trip can have, "
             "of 100 kN over 2-3 log samples, injected one at a time at random (fixed seed; "
             "`runner/hookload/field/diagnosis_injections.py`) and diagnosed (`runner/hookload/field/diagnosis.py`); "
             "the hole-depth target is 2 m on the 3 s logs and half a joint on the 10 s ones, the depth that of the "
             "candidate nearest the truth (joints of one length repeat the candidates a joint apart); then the log "
             "as it is. `benchmarks/diagnosis.py` measures the same with 20 a kind "
             "(`docs/benchmarks/diagnosis.txt`).", "",
             "| trip | strokes | injected | kind right | depth within target | fixed in the hole by the 2nd stroke (of those two meet) "
             "| false diagnoses per 100 strokes | friction trend alarm |", "|---|---|---|---|---|---|---|---|"]
    for trip, scored, trend in rows:
        target = depth_target_m(trip)
        errors = scored.depth_errors()
        second, twice = scored.fixed_by_second()
        within = 100.0 * float(np.mean(errors <= target)) if errors.size else math.nan
        alarm = "none" if trend.alarm is None else f"pull {trend.alarm}"
        lines.append(f"| {trip.name} | {scored.strokes} | {len(scored.outcomes)} | {scored.right_percent:.0f} % | "
                     f"{within:.0f} % (of {errors.size}, {target:.1f} m) | {second:.0f} % (of {twice}) | "
                     f"{scored.false_per_100:.1f} | {alarm} |")
    return [*lines, ""]


def joint_length_m(trip: Trip) -> float:
    """The string's joint length (m): the median of its pipe's sections' (a BHA, one piece, has no
    joints; a string of BHA alone, its sections')."""
    pipe = [s.joint_length_m for s in trip.string if s.joint_length_m and not s.bha]
    return float(np.median(pipe or [s.joint_length_m for s in trip.string if s.joint_length_m]))


def depth_target_m(trip: Trip) -> float:
    """The hole-depth target of a diagnosed restriction (m): 2 m on the 1-3 s logs, half a joint on
    the slower ones, whose samples lie a few metres of travel apart."""
    return 2.0 if trip.log_interval_s <= 3.5 else 0.5 * joint_length_m(trip)


WELLS_FOLDER = "wells"


def wells_section(found: list[WellFriction], out: Path) -> list[str]:
    """The Markdown of the field report's friction across each well's trips, each well's plot
    written to ``out``/wells/<well>_friction.png."""
    lines = ["## Friction across the trips of a well", "",
             "Each trip's friction factor fitted per stroke (as `hookload diagnose` fits it) placed after the "
             "well's earlier trips in log time; a trip's strokes of each direction are judged against the latest "
             "earlier trip's of the same direction (its mean and scatter the baseline, a one-sided CUSUM of the "
             "later trip's factors, k = 0.5, h = 5; `runner/hookload/field/well_friction.py`).", ""]
    for well in found:
        path = plot_well(well, Path(out) / WELLS_FOLDER / f"{file_name(well.well)}_friction.png")
        lines += [f"### Well {well.well}", "", f"![friction across the trips of {well.well}]"
                  f"({WELLS_FOLDER}/{path.name})", "", *well_markdown(well)]
    return lines
