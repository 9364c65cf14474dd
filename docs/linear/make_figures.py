"""Regenerate the figures and numbers of docs/linear/README.md.

    python docs/linear/make_figures.py
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from hookload_physics import HookLoadModel

from hookload.linear.analysis import (analyse, format_report, linearize_scenario, plot_rod_convergence, rod_convergence,
                                      write_plots)

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
LAB_SCENARIO = ROOT / "scenarios" / "test01_20Hz.toml"
FIELD_STRING = dict(length=3000.0, od=0.127, id_=0.1086)   # 5 in, 19.5 lb/ft drill pipe, 3000 m
COUNTS = [2, 3, 4, 5, 6, 8, 10, 15, 20, 30, 50, 100, 200]
RECOMMENDED = 20


def rod_study() -> None:
    exact, errors = rod_convergence(COUNTS, **FIELD_STRING, mode_count=3)
    plot_rod_convergence(COUNTS, errors, exact, HERE / "rod_convergence.png", RECOMMENDED,
                         "3000 m steel string (5 in pipe) hung from the hook: axial modes")
    print("rod modes (Hz):", ", ".join(f"{f:.5g}" for f in exact))
    print(f"{'N':>4} " + " ".join(f"{'mode ' + str(j + 1):>11}" for j in range(errors.shape[1])))
    for count, row in zip(COUNTS, errors):
        print(f"{count:>4} " + " ".join(f"{e:>+11.3e}" for e in row))


def lab_study() -> None:
    point, linear = linearize_scenario(LAB_SCENARIO)
    analysis = analyse(linear, point.name)
    print(format_report(analysis))
    for path in write_plots(linear, analysis, HERE / "lab"):
        print(path.relative_to(ROOT))
    total = float(linear.mass.sum())
    rigid = math.sqrt(linear.top_spring / total) / (2.0 * math.pi)
    first = analysis.modes[0].frequency_hz
    print(f"string mass {total:.5g} kg, top spring {linear.top_spring:g} N/m: sqrt(k/m)/(2 pi) = {rigid:.6g} Hz; "
          f"model {first:.6g} Hz ({first / rigid - 1.0:+.3%})")
    springs = HookLoadModel(linear.parameters).string.spring_stiffness
    in_series = 1.0 / np.sum(1.0 / springs)
    print(f"string springs in series {in_series:.4g} N/m = {in_series / linear.top_spring:.0f} x the top spring")


if __name__ == "__main__":
    rod_study()
    print()
    lab_study()
