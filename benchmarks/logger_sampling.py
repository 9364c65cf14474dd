"""How the rig's logger samples the hook load, measured on the finely sampled Volve logs: the
dynamic model's hook load through every stroke (the replay, driven by the logged block position)
compared with the log as an instant reading at a time-stamp lag L (the model at t - L) and as the
mean over the logging interval before the stamp (the model averaged over [t - L - dt, t - L]),
for L from -6 s to 6 s.  Each stroke's mean difference is taken out first (the friction fit is
not what is measured here, only the timing and the averaging), so the score is the RMS of what
remains over the moving samples whose readings lie inside the simulated stroke at every lag
tried (one set of samples for every lag and both kinds).  A reading that runs ahead of the block channel shows as a
negative best lag.  The mean over one, two and three intervals, on time (on the samples that all three windows
keep inside the stroke), tells the logger's averaging
from the model's own transients: a logger that averages over its interval fits best at one
interval; a fit that keeps improving past it smooths what the model gets wrong within a stroke
(the string's axial oscillation after break-over), not how the logger reads.

Usage (from the repository root):

    python benchmarks/logger_sampling.py

This is a benchmark, not a test: it prints numbers and asserts nothing.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from hookload.field.calibration import calibrate
from hookload.field.pulls import block_velocity, find_pulls
from hookload.field.replay import simulate_trace
from hookload.field.scoring import moving_samples
from hookload.field.trip import load_trip

ROOT = Path(__file__).resolve().parents[1]
TRIPS = ("F-9_tubing", "F-9", "F-7", "F-4")   # 2-3 s logs first, then 10 s
LAGS_S = np.arange(-6.0, 6.01, 0.5)
WIDTHS = (1.0, 2.0, 3.0)   # averaging windows on time, in logging intervals


def _averaged(times: np.ndarray, loads: np.ndarray, at: np.ndarray, interval: float) -> np.ndarray:
    """The mean of the trace over [t - interval, t] at each time ``at`` (trapezoids on a fine grid)."""
    out = np.empty(at.size)
    for k, end in enumerate(at):
        grid = np.linspace(end - interval, end, 21)
        out[k] = float(np.mean(np.interp(grid, times, loads)))
    return out


def _within_stroke_rms(trip, traces, velocity: np.ndarray, reach: float, model_at) -> float:
    """RMS (kN) over the strokes' moving samples of the log minus ``model_at(times, loads, stamps)``,
    each stroke's mean difference taken out; only samples whose readings ``reach`` s back and the
    earliest lag forward stay inside the simulated stroke count."""
    residuals = []
    for pull, times, loads in traces:
        samples = moving_samples(trip, pull, velocity)
        stamps = trip.log.time_s[samples]
        inside = (stamps - reach >= times[0]) & (stamps - LAGS_S.min() <= times[-1])
        if inside.sum() < 2:
            continue
        difference = trip.log.channels["hook_load"][samples][inside] - model_at(times, loads, stamps[inside])
        residuals.append(difference - difference.mean())
    return float(np.sqrt(np.mean(np.concatenate(residuals) ** 2))) / 1e3


def main() -> None:
    for name in TRIPS:
        trip = load_trip(ROOT / "scenarios" / "trips" / f"{name}.toml")
        pulls, _ = find_pulls(trip)
        trip = calibrate(trip, pulls, trip.calibrate).trip
        velocity = block_velocity(trip)
        interval = trip.log_interval_s
        traces = [(pull, *simulate_trace(trip, pull)) for pull in pulls]
        # one set of samples for every lag and kind, another for every width: those whose every reading lies in the trace
        reach = LAGS_S.max() + interval
        scores = {(lag, kind): _within_stroke_rms(trip, traces, velocity, reach, lambda times, loads, stamps, lag=lag,
                                                  kind=kind: np.interp(stamps - lag, times, loads) if kind == "instant"
                                                  else _averaged(times, loads, stamps - lag, interval))
                  for lag in LAGS_S for kind in ("instant", "averaged")}
        widths = {width: _within_stroke_rms(trip, traces, velocity, max(WIDTHS) * interval,
                                            lambda times, loads, stamps, width=width:
                                            _averaged(times, loads, stamps, width * interval)) for width in WIDTHS}
        best = min(scores, key=scores.get)
        at_zero = {kind: scores[0.0, kind] for kind in ("instant", "averaged")}
        print(f"{name}: log every {interval:g} s; within-stroke RMS at no lag: instant {at_zero['instant']:.2f} kN, "
              f"averaged {at_zero['averaged']:.2f} kN; best: {best[1]} at a lag of {best[0]:+.1f} s, "
              f"{scores[best]:.2f} kN; averaged on time over "
              + ", ".join(f"{width:g}" for width in WIDTHS) + " intervals: "
              + ", ".join(f"{widths[width]:.2f}" for width in WIDTHS) + " kN")


if __name__ == "__main__":
    main()
