"""What a forecast writes: forecast.csv (one row a pull), forecast.json (the scores and the
settings) and forecast.png (the band against the measured loads along the trip).

Every file is written atomically; units are in the column and key names (kN, m, s, %).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..atomic import write_json
from .flags import FLAG_SIGMA, OVERPULL_LENGTH_M, SHORTEST_AT_STOP, STRETCH_WORDS
from .forecast import FIRST_SCORED_PULL, CrossTrip, PullForecast, TripData
from .outputs import _figure, _finite_json, _save, _write_csv, finish, split_pulls, title_lines
from .scoring import expected_pairs, expected_rms, score
from .stroke_medians import forecast_strokes, matching, stroke_score
from .trip import Trip

FORECAST_CSV, FORECAST_JSON, FORECAST_PLOT = "forecast.csv", "forecast.json", "forecast.png"


def _kn(value: float) -> float:
    return value / 1e3


def forecast_columns(forecasts: list[PullForecast]) -> dict[str, list]:
    """The per-pull table: the forecast made before the pull, its band, what was measured."""
    names = forecasts[0].fit.names if forecasts else ()
    columns = {
        "pull": [f.pull.number for f in forecasts],
        "start_time_s": [f.pull.start_time_s for f in forecasts],
        "bit_depth_start_m": [f.pull.bit_depth_start_m for f in forecasts],
        "pulls_fitted": [f.fit.pulls_used for f in forecasts],
        "predicted_hook_load_kN": [_kn(f.predicted_N) for f in forecasts],
        "sigma_kN": [_kn(f.sigma_N) for f in forecasts],
        "band_low_kN": [_kn(f.predicted_N - f.band_N) for f in forecasts],
        "band_high_kN": [_kn(f.predicted_N + f.band_N) for f in forecasts],
        "measured_hook_load_kN": [_kn(f.measured_N) for f in forecasts],
        "measured_samples": [f.compared.samples for f in forecasts],
        "measured_uncertainty_kN": [_kn(f.compared.uncertainty_N) for f in forecasts],
        "error_kN": [_kn(f.error_N) for f in forecasts],
        "error_percent": [100.0 * f.error_N / f.measured_N for f in forecasts],
        "inside_band": [abs(f.error_N) <= f.band_N for f in forecasts],
        "overpull_kN": [_kn(f.overpull_N) for f in forecasts],
        "flag_limit_kN": [_kn(f.flag_limit_N) for f in forecasts],
        "flagged": [f.flagged for f in forecasts],
    }
    for name in names:
        columns[f"fitted_{name}"] = [f.fit.as_dict()[name] for f in forecasts]
    return columns


def stroke_median_scores(trip: Trip, forecasts: list[PullForecast]) -> dict:
    """The one-pull-ahead forecasts scored against the trip's stroke medians
    (:mod:`stroke_medians`), over every pull and from the FIRST_SCORED_PULL-th on."""
    pairs = forecast_strokes(trip, [(f.pull, f.predicted_N) for f in forecasts])
    later = forecast_strokes(trip, [(f.pull, f.predicted_N) for f in forecasts[FIRST_SCORED_PULL - 1:]])
    return {"all_pulls": stroke_score(pairs, trip.travelling_weight).as_dict(),
            f"from_the_{FIRST_SCORED_PULL}th_pull": stroke_score(later, trip.travelling_weight).as_dict()}


def forecast_summary(name: str, forecasts: list[PullForecast], trip: Trip | None = None) -> dict:
    """Scores of the one-pull-ahead forecast: over every pull and from the trip's
    FIRST_SCORED_PULL-th pull on; with ``trip`` and its stroke medians, against those too."""
    later = forecasts[FIRST_SCORED_PULL - 1:]

    def block(items):
        s = score([f.compared for f in items])
        inside = [abs(f.error_N) <= f.band_N for f in items]
        return {"pulls": s.pulls, "steady_rms_kN": _kn(s.steady_rms_N), "steady_rms_percent": s.steady_rms_percent,
                "steady_mean_kN": _kn(s.steady_mean_N), "moving_rms_kN": _kn(s.moving_rms_N),
                "moving_rms_percent": s.moving_rms_percent, "moving_samples": s.moving_samples,
                "inside_band_percent": 100.0 * float(np.mean(inside)) if inside else math.nan,
                "flagged_pulls": [f.pull.number for f in items if f.flagged]}
    last = forecasts[-1].fit if forecasts else None
    return {"trip": name, "all_pulls": block(forecasts),
            f"from_the_{FIRST_SCORED_PULL}th_pull": block(later), "flag_sigma": FLAG_SIGMA,
            "prior": last.prior() if last else {},
            "last_fit": {"pulls": last.pulls_used, "values": last.as_dict(),
                         "standard_errors": last.standard_errors()} if last else {},
            "stroke_ends": forecasts[-1].ends.as_dict() if forecasts else {},
            **({"stroke_medians": stroke_median_scores(trip, forecasts)} if trip and trip.stroke_medians else {})}


def write_forecast(folder: Path, name: str, title: str, forecasts: list[PullForecast],
                   trip: Trip | None = None) -> dict[str, Path]:
    """forecast.csv, forecast.json and forecast.png in ``folder``; with ``trip``, its stroke
    medians scored and its pulls left out (:func:`hookload.field.pulls.left_out`) marked on the
    plot."""
    from .pulls import all_pulls, left_out

    skipped = left_out(trip, all_pulls(trip)[0]) if trip is not None else ()
    return {"csv": _write_csv(folder / FORECAST_CSV, forecast_columns(forecasts)),
            "json": write_json(folder / FORECAST_JSON, _finite_json(forecast_summary(name, forecasts, trip))),
            "plot": plot_forecast(forecasts, title, folder / FORECAST_PLOT, skipped, expected_points(trip, forecasts))}


def expected_points(trip: Trip | None, forecasts: list[PullForecast]) -> list[tuple[float, float]]:
    """The service company's expected load (kN) paired with the forecast pulls, at their start
    bit depth (m), for the plot (:func:`scoring.expected_pairs`)."""
    if trip is None or trip.expected is None:
        return []
    pairing = expected_pairs(trip, [f.pull for f in forecasts], {f.pull.number: f.measured_N for f in forecasts})
    return [(_kn(pair.expected_N), pair.pull.bit_depth_start_m) for pair in pairing.pairs]


WIDE_BAND = 3.0   # a band wider than this many times the trip's median band is left to run off the error axis


def error_axis_limit(errors_kN: np.ndarray, band_kN: np.ndarray) -> float:
    """Half-width (kN) of the error axis: every error and every band but those wider than WIDE_BAND
    times the median band (the first pulls', forecast from the prior alone), which would flatten
    the others."""
    usual = band_kN[band_kN <= WIDE_BAND * float(np.median(band_kN))]
    return 1.15 * max(float(np.max(np.abs(errors_kN))), float(np.max(usual, initial=0.0)))


def plot_forecast(forecasts: list[PullForecast], title: str, path: Path, left_out: list = (),
                  expected: list[tuple[float, float]] = ()) -> Path:
    """The one-pull-ahead band and the measured loads against bit depth, the flag limit, the
    service company's expected load where it has one, and the errors with each pull's highest
    stretch against its flag limit; pulls that continue the one before them and pulls left out
    marked."""
    depths = np.array([f.pull.bit_depth_start_m for f in forecasts])
    predicted = np.array([_kn(f.predicted_N) for f in forecasts])
    band = np.array([_kn(f.band_N) for f in forecasts])
    measured = np.array([_kn(f.measured_N) for f in forecasts])
    figure, (loads, errors) = _figure(1, 2, figsize=(10, 6.6), sharey=True)
    direction = np.array([f.pull.direction for f in forecasts])
    flag_limit = np.array([_kn(f.flag_limit_N) for f in forecasts])
    branches = [direction == sense for sense in (1, -1) if np.any(direction == sense)]
    both = len(branches) > 1   # a window that lowers and pulls: each branch its own line and band
    for number, on in enumerate(branches):
        first = number == 0
        if on.sum() > 1:
            loads.fill_betweenx(depths[on], (predicted - band)[on], (predicted + band)[on], color="tab:blue",
                                alpha=0.25, label="forecast band (before the pull)" if first else None)
        else:   # one stroke of its direction: its band as a bar
            loads.errorbar(predicted[on], depths[on], xerr=band[on], fmt="none", ecolor="tab:blue", alpha=0.5,
                           elinewidth=6, label="forecast band (before the pull)" if first else None)
        loads.plot(predicted[on], depths[on], ("-" if direction[on][0] > 0 else "-.") + ("" if on.sum() > 1 else "|"),
                   color="tab:blue", lw=1.0, ms=10,
                   label=("forecast, pulling" if direction[on][0] > 0 else "forecast, lowering") if both else
                   "forecast")
        loads.plot((predicted + direction * flag_limit)[on], depths[on], "--" + ("" if on.sum() > 1 else "|"),
                   color="tab:red", lw=0.9, ms=10, label="flag limit (a stretch beyond it is flagged)" if first else None)
    loads.plot(measured, depths, "o", ms=4, color="tab:orange", label="measured (median of the moving samples)")
    if expected:
        loads.plot(*zip(*expected), "x", ms=5, color="k", ls="none", label="TRIPEXPHKLD (service company)")
    flagged = [f for f in forecasts if f.flagged]
    if flagged:
        loads.plot([_kn(f.measured_N) for f in flagged], [f.pull.bit_depth_start_m for f in flagged], "s", ms=8,
                   mfc="none", color="tab:red", label="flagged (overpull, or set-down while lowering)")
    found = sorted([f.pull for f in forecasts] + [entry.pull for entry in left_out], key=lambda pull: pull.start)
    split = split_pulls(found)
    if any(f.pull.number in split for f in forecasts):
        at = [i for i, f in enumerate(forecasts) if f.pull.number in split]
        loads.plot(measured[at], depths[at], "D", ms=8, mfc="none", color="tab:purple",
                   label="split: continues the pull before it")
        errors.plot((measured - predicted)[at], depths[at], "D", ms=8, mfc="none", color="tab:purple")
    for number, entry in enumerate(left_out):
        for axis in (loads, errors):
            axis.axhline(entry.pull.bit_depth_start_m, color="0.5", ls=":", lw=1.0,
                         label="left out (not forecast)" if number == 0 and axis is loads else None)
        loads.annotate(f"pull {entry.pull.number} left out: {entry.reason.split(' while')[0].split(':')[0]}",
                       (0.02, entry.pull.bit_depth_start_m), xycoords=("axes fraction", "data"), fontsize=7,
                       color="0.35", va="bottom")
    loads.invert_yaxis()
    loads.set_xlabel("steady hook load (kN)")
    loads.set_ylabel("bit depth at the pull's start (m MD)")
    error = measured - predicted
    flag_limit = np.array([_kn(f.flag_limit_N) for f in forecasts])
    limit = max(error_axis_limit(error, band), error_axis_limit(np.zeros(1), flag_limit))
    for on in branches:
        if on.sum() > 1:
            errors.fill_betweenx(depths[on], -band[on], band[on], color="tab:blue", alpha=0.25)
        else:
            errors.errorbar(np.zeros(1), depths[on], xerr=band[on], fmt="none", ecolor="tab:blue", alpha=0.5,
                            elinewidth=6)
        errors.plot((direction * flag_limit)[on], depths[on], "--" + ("" if on.sum() > 1 else "|"), color="tab:red",
                    lw=0.9, ms=10)
    errors.plot(error, depths, "o", ms=4, color="tab:gray")
    stretch = np.array([_kn(f.overpull_N) for f in forecasts])
    errors.plot(direction * stretch, depths, "^", ms=4, mfc="none", color="tab:red", ls="none")
    errors.axvline(0.0, color="k", lw=0.8)
    errors.set_xlim(-limit, limit)
    for f, depth, width in zip(forecasts, depths, band):
        if width > limit:
            errors.annotate(f"pull {f.pull.number}: band +/- {width:.0f} kN", (0.98, depth),
                            xycoords=("axes fraction", "data"), ha="right", va="bottom", fontsize=7, color="tab:blue")
    shown = np.concatenate([measured, predicted - np.minimum(band, limit), predicted + np.minimum(band, limit),
                            predicted + direction * np.minimum(flag_limit, limit), [e for e, _ in expected]])
    low, high = float(np.min(shown)), float(np.max(shown))
    loads.set_xlim(low - 0.05 * (high - low), high + 0.05 * (high - low))
    errors.set_xlabel("measured - forecast (kN)")
    figure.suptitle(title_lines(f"{title}: one pull ahead"), fontsize=10)
    for axis in (loads, errors):
        axis.grid(alpha=0.3)
    loads.plot([], [], "^", ms=4, mfc="none", color="tab:red", ls="none",   # the right panel's triangles, in the legend
               label=f"highest {STRETCH_WORDS} over the updated band (right)")
    finish(figure, loads, "Points: each pull's measured hook load (kN, the median of its moving samples) at the "
                          "bit depth where it starts (m MD); line and band: its forecast made before the pull, from "
                          "the pulls before it, and the forecast band; dashed red: the flag limit, where a "
                          f"{STRETCH_WORDS} standing beyond the band updated with the pull's other samples "
                          f"is flagged (in the stroke's last {OVERPULL_LENGTH_M:g} m, where the block stops, one of "
                          f"{SHORTEST_AT_STOP} samples or more "
                          "by its lowest sample; right: each pull's highest stretch, triangles); right: measured minus "
                          "forecast (kN). A band wider than the axis is named at its edge.", ncol=3)
    return _save(figure, path)


def cross_trip_row(cross: CrossTrip, target: TripData) -> dict:
    """One row of the cross-trip table (units in the names), with TRIPEXPHKLD on the same pulls."""
    s = score(cross.compared)
    pairing = expected_pairs(target.trip, target.pulls, {c.pull.number: c.measured_N for c in target.compared})
    theirs, ours, count = expected_rms(pairing, cross.compared)
    strokes = stroke_score(forecast_strokes(cross.trip, [(c.pull, c.predicted_N) for c in cross.compared]),
                           cross.trip.travelling_weight) if cross.trip.stroke_medians else None
    return _finite_json({"fitted_on": cross.source, "predicted": cross.target, "pulls": s.pulls,
                         **({"stroke_medians": strokes.as_dict()} if strokes else {}),
                         **{f"fitted_{name}": value for name, value in cross.fit.as_dict().items()},
                         "steady_rms_percent": s.steady_rms_percent, "steady_mean_kN": _kn(s.steady_mean_N),
                         "moving_rms_percent": s.moving_rms_percent, "tripexphkld_pulls": count,
                         "tripexphkld_rms_percent": theirs, "ours_rms_percent_on_those_pulls": ours,
                         "pairing": pairing.describe()})


CROSS_CSV, CROSS_JSON, CROSS_PLOT = "cross_trip.csv", "cross_trip.json", "cross_trip.png"


def write_cross_trip(folder: Path, cross: CrossTrip, target: TripData) -> dict[str, Path]:
    """cross_trip.json (the row of :func:`cross_trip_row`), cross_trip.csv (one row a stroke:
    predicted, measured, error, the data's stroke median where it has one) and cross_trip.png in
    ``folder``."""
    medians = [matching(cross.trip.stroke_medians, c.pull.bit_depth_start_m, c.pull.direction)
               for c in cross.compared]
    columns = {
        "pull": [c.pull.number for c in cross.compared],
        "direction": ["up" if c.pull.direction > 0 else "down" for c in cross.compared],
        "bit_depth_start_m": [c.pull.bit_depth_start_m for c in cross.compared],
        "predicted_hook_load_kN": [_kn(c.predicted_N) for c in cross.compared],
        "measured_hook_load_kN": [_kn(c.measured_N) for c in cross.compared],
        "error_kN": [_kn(c.steady_error_N) for c in cross.compared],
        "samples": [c.samples for c in cross.compared],
        "stroke_median_kN": [_kn(stroke.median_N) if stroke is not None else math.nan for stroke in medians],
    }
    return {"json": write_json(folder / CROSS_JSON, cross_trip_row(cross, target)),
            "csv": _write_csv(folder / CROSS_CSV, columns),
            "plot": plot_cross_trip(cross, columns, folder / CROSS_PLOT)}


def plot_cross_trip(cross: CrossTrip, columns: dict, path: Path) -> Path:
    """The target's strokes predicted with the source's fit against bit depth, and the errors."""
    depths = np.array(columns["bit_depth_start_m"])
    predicted, measured = np.array(columns["predicted_hook_load_kN"]), np.array(columns["measured_hook_load_kN"])
    medians = np.array(columns["stroke_median_kN"], dtype=float)
    figure, (loads, errors) = _figure(1, 2, figsize=(10, 6.2), sharey=True)
    loads.plot(predicted, depths, "-", color="tab:blue", lw=1.0, label=f"predicted with {cross.source}'s fit")
    loads.plot(measured, depths, "o", ms=4, color="tab:orange", label="measured (median of the moving samples)")
    if np.isfinite(medians).any():
        loads.plot(medians, depths, "+", ms=7, color="k", ls="none", label="the data's stroke median")
    loads.invert_yaxis()
    loads.set_xlabel("steady hook load (kN)")
    loads.set_ylabel("bit depth at the stroke's start (m MD)")
    errors.plot(measured - predicted, depths, "o", ms=4, color="tab:gray")
    errors.axvline(0.0, color="k", lw=0.8)
    errors.set_xlabel("measured - predicted (kN)")
    fitted = ", ".join(f"{name} = {value:.3g}" for name, value in cross.fit.as_dict().items())
    figure.suptitle(title_lines(f"{cross.target} predicted with what {cross.source} fits ({fitted})"), fontsize=10)
    for axis in (loads, errors):
        axis.grid(alpha=0.3)
    finish(figure, loads, "Points: each stroke's measured hook load (kN, the median of its moving samples) and the "
                          "data's own stroke median at the bit depth where it starts (m MD); line: the model's steady "
                          "load with the parameters fitted on all of the other trip; right: measured minus "
                          "predicted (kN).", ncol=3)
    return _save(figure, path)
