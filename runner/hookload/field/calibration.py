"""Friction factors (and the BHA's weight, or the density of the fluid in the hole, where the
data lacks them) fitted to a trip's steady loads, pulling and lowering.

The residual of stroke k is r_k = measured_k - predicted_k(theta), measured and predicted as the
forecaster defines them (:mod:`forecast`: the median of the stroke's moving samples, and the
median of the model's steady sliding loads at those samples, at their speed, negative for a
lowering stroke), so that ``hookload calibrate`` and ``hookload forecast`` fit
the same values on the same strokes when the forecast is given no prior: this is the
forecaster's fit (:func:`forecast.fit`) without its prior.  The parameters minimise sum r_k^2 by Gauss-Newton with a
forward-difference Jacobian J (Nocedal & Wright, Numerical Optimization, 2nd ed., section 10.3),
kept in their bounds.  Their standard errors are the square roots of the diagonal of
s^2 (J^T J)^-1, s^2 = sum r^2 / (m - p) for m strokes and p parameters (the same book, section
10.3; Seber & Wild, Nonlinear Regression, ch. 2).

Pick-up loads alone cannot tell the string's weight from its friction: both raise them.  Slack-off
loads (a trip in, ``[pulls] lowering = true``) move the other way with friction, so a fit on both
branches (the trip file's ``[calibration] with``: trips of the same well fitted together with it)
separates friction from a weight the model lacks: the mass per metre of one section
(``section_linear_mass``, kg/m, the section the trip file marks ``fitted_mass``: a tubular whose
weight in the hole the tubular file does not give, its grade or the fluid inside it; it enters
the weight and buoyancy of thesis eq. 6 as the section's mass) or the density of the fluid in the
hole (``fluid_density``, kg/m3: it sets the buoyancy of the whole string, thesis eq. 6).  The
trips fitted together share every parameter but a BHA's mass.
A factor that moves no prediction (no part of the string ever lies where it acts) cannot be
fitted; that is an error naming the factor.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

import numpy as np

from ..atomic import write_with
from ..paths import INPUT_FILE_TEXT, InputFileError, check_input_file
from .pulls import Pull
from .stroke_ends import NO_ENDS, StrokeEnds
from .trip import FLUID_DENSITY_RANGE, FRICTION_FACTORS, Trip

ITERATIONS = 8       # Gauss-Newton steps at most, for calibrate and forecast alike
RESULT_VERSION = 1
BHA_MASS = "bha_linear_mass"
FLUID_DENSITY = "fluid_density"
SECTION_MASS = "section_linear_mass"
ONE_FACTOR = "friction"   # one factor for cased and open hole alike
PARAMETERS = (*FRICTION_FACTORS, ONE_FACTOR, BHA_MASS, FLUID_DENSITY, SECTION_MASS)
BOUNDS = {"cased_hole": (0.0, 1.0), "open_hole": (0.0, 1.0), ONE_FACTOR: (0.0, 1.0), BHA_MASS: (0.0, math.inf),
           FLUID_DENSITY: FLUID_DENSITY_RANGE, SECTION_MASS: (0.0, math.inf)}
_STEPS = {"cased_hole": 0.01, "open_hole": 0.01, ONE_FACTOR: 0.01, BHA_MASS: None,   # None: 1 % of the value
          FLUID_DENSITY: 10.0, SECTION_MASS: None}
UNITS = {BHA_MASS: "kg/m", FLUID_DENSITY: "kg/m3", SECTION_MASS: "kg/m"}


class CalibrationError(ValueError):
    """The parameters asked for cannot be fitted to the pulls."""


@dataclass(frozen=True)
class Calibration:
    """Fitted parameters, their standard errors, the pulls used, their residuals (N), the
    calibrated trip, the trips fitted together with it (names), how many strokes of the trip's
    earlier windows the fit continued and the strokes' ends it learned from all of them."""

    trip: Trip
    values: dict[str, float]
    standard_errors: dict[str, float]
    pulls: tuple[int, ...]
    measured: np.ndarray
    predicted: np.ndarray
    iterations: int
    together: tuple[str, ...] = ()
    earlier_strokes: int = 0
    ends: StrokeEnds = NO_ENDS   # the strokes' ends the fit read its strokes with (:mod:`stroke_ends`)

    @property
    def residuals(self) -> np.ndarray:
        return self.measured - self.predicted

    @property
    def rms_N(self) -> float:
        return float(np.sqrt(np.mean(self.residuals ** 2)))

    def describe(self) -> str:
        """The fitted values with their units and standard errors, for people."""
        parts = []
        for name, value in self.values.items():
            error = self.standard_errors[name]
            unit = f" {UNITS[name]}" if name in UNITS else ""
            spread = f" +/- {error:.2g}" if math.isfinite(error) else " (exact fit)"
            low, high = BOUNDS[name]
            if math.isfinite(error) and error > high - low:
                spread += f" (not determined by these strokes: its standard error is wider than its range {low:g}-{high:g})"
            parts.append(f"{name} = {value:.4g}{unit}{spread}")
        return "; ".join(parts)

    def as_dict(self) -> dict:
        friction = self.trip.friction
        return {
            "version": RESULT_VERSION, "trip": self.trip.name, "fitted": {
                name: {"value": self.values[name],
                       "standard_error": self.standard_errors[name] if math.isfinite(self.standard_errors[name])
                       else None,
                       "unit": UNITS.get(name, "1")} for name in self.values},
            "friction": {name: {"kinetic": getattr(friction, name)} for name in FRICTION_FACTORS},
            "static_ratio": friction.static_ratio, "pulls": list(self.pulls), "fitted_with": list(self.together),
            "earlier_window_strokes": self.earlier_strokes,
            "stroke_ends": self.ends.as_dict(),
            "residual_rms_kN": self.rms_N / 1e3, "residual_mean_kN": float(self.residuals.mean()) / 1e3,
            "iterations": self.iterations}


def bha_section(trip: Trip) -> int:
    """Index of the trip's one BHA section; raises CalibrationError."""
    return _marked_section(trip, BHA_MASS, "bha")


def fitted_section(trip: Trip) -> int:
    """Index of the trip's one section marked ``fitted_mass``; raises CalibrationError."""
    return _marked_section(trip, SECTION_MASS, "fitted_mass")


def _marked_section(trip: Trip, parameter: str, mark: str) -> int:
    marked = [index for index, section in enumerate(trip.string) if getattr(section, mark)]
    if len(marked) != 1:
        raise CalibrationError(f"{parameter}: {trip.name} marks {len(marked)} sections with {mark} = true; "
                               "accepted: exactly one, whose linear mass is fitted")
    return marked[0]


def applied(trip: Trip, values: dict[str, float]) -> Trip:
    """The trip with ``values`` of :data:`PARAMETERS` in place of its own."""
    factors = {name: value for name, value in values.items() if name in FRICTION_FACTORS}
    if ONE_FACTOR in values:
        factors.update(dict.fromkeys(FRICTION_FACTORS, values[ONE_FACTOR]))
    trip = replace(trip, friction=trip.friction.with_factors(**factors))
    if FLUID_DENSITY in values:
        trip = replace(trip, fluid_density=values[FLUID_DENSITY])
    for name, section in ((BHA_MASS, bha_section), (SECTION_MASS, fitted_section)):
        if name in values:
            index = section(trip)
            string = list(trip.string)
            string[index] = replace(string[index], linear_mass_kg_per_m=values[name])
            trip = replace(trip, string=string)
    return trip


def difference_step(name: str, value: float) -> float:
    """The forward-difference step of parameter ``name`` at ``value``: its fixed step (1 % of the
    value for a mass), taken backwards where it would leave the parameter's bounds."""
    step = _STEPS[name] or 0.01 * max(value, 1.0)
    return step if value + step <= BOUNDS[name][1] else -step


def difference_cell(name: str, value: float) -> int:
    """The cell of one difference step that ``value`` of parameter ``name`` lies in: its fixed
    step's multiples, or for a mass, whose step is 1 % of the value, the powers of 1.01 (so that a
    mass 1 % away lies in another cell, as a friction factor 0.01 away does)."""
    if _STEPS[name]:
        return round(value / _STEPS[name])
    return round(math.log(max(value, 1.0)) / math.log1p(0.01))


def current_value(trip: Trip, name: str) -> float:
    """The trip's value of parameter ``name`` (a friction factor, a section's mass per metre, the
    hole fluid's density)."""
    if name == BHA_MASS:
        return trip.string[bha_section(trip)].linear_mass_kg_per_m
    if name == SECTION_MASS:
        return trip.string[fitted_section(trip)].linear_mass_kg_per_m
    if name == FLUID_DENSITY:
        return trip.fluid_density
    return trip.friction.cased_hole if name == ONE_FACTOR else getattr(trip.friction, name)


def calibrate(trip: Trip, pulls: list[Pull], parameters: tuple[str, ...] = ("cased_hole",),
              progress: Callable[[int], None] | None = None, together: list = (),
              continued: list = ()) -> Calibration:
    """Fit ``parameters`` (names from :data:`PARAMETERS`; the others stay as the trip has them)
    to the steady loads of ``pulls`` (strokes of either direction), of every stroke of the
    earlier windows of the same trip it ``continued`` (:class:`forecast.TripData`, which share
    every value: :func:`forecast.earlier_windows`) and of every stroke of the trips ``together``
    (the trip file's ``[calibration] with``, which share all but a BHA's mass), with no prior, as
    the forecast fits them.  With as many strokes as parameters the fit is exact and has no
    standard error (NaN)."""
    unknown = [name for name in parameters if name not in PARAMETERS]
    if ONE_FACTOR in parameters and set(parameters) & set(FRICTION_FACTORS):
        raise CalibrationError(f"--fit {ONE_FACTOR} sets cased_hole and open_hole alike; accepted: it or them, "
                               "not both")
    if unknown or not parameters:
        raise CalibrationError(f"--fit {', '.join(unknown) or '(none)'}: accepted one or more of "
                               f"{', '.join(PARAMETERS)}")
    strokes = len(pulls) + sum(len(other.pulls) for other in [*continued, *together])
    if strokes < len(parameters):
        raise CalibrationError(f"{strokes} stroke(s) for {len(parameters)} parameter(s); accepted: at least as "
                               "many pulls as parameters")
    from .forecast import PullPredictions, fit, prepare, shared_values

    names = tuple(parameters)
    values = np.array([current_value(trip, name) for name in names], dtype=float)
    data = prepare(trip, pulls, [])
    rows = [(data, i, True) for i in range(len(pulls))] + [
        (window, i, True) for window in continued for i in range(len(window.pulls))] + [
        (other, i, False) for other in together for i in range(len(other.pulls))]
    model = PullPredictions()
    model.learn_ends(c for window in (data, *continued, *together) for c in window.compared)

    def jacobian_at(at: dict[str, float]) -> np.ndarray:
        return np.array([model.sensitivity(d, i, at, names, own) for d, i, own in rows])

    start = jacobian_at(dict(zip(names, map(float, values))))
    idle = [name for column, name in enumerate(names) if not np.any(np.abs(start[:, column]) > 1e-6)]
    if idle:
        raise CalibrationError(f"{', '.join(idle)} moves no pull's load: no part of the string lies where it "
                               "acts on any pull; fit the others only")
    result = fit(data, len(pulls), list(together), names, model, prior=(values, np.full(len(names), math.inf)),
                 progress=progress, continued=list(continued))
    fitted_values = dict(zip(names, map(float, result.values)))
    shared = shared_values(fitted_values)
    every = np.array([d.compared[i].measured_N for d, i, _ in rows])
    residuals = every - np.array([model.pull(d, i, fitted_values if own else shared) for d, i, own in rows])
    freedom = len(rows) - len(names)
    if freedom > 0:
        jacobian = jacobian_at(fitted_values)
        covariance = float(residuals @ residuals) / freedom * np.linalg.inv(jacobian.T @ jacobian)
        errors = np.sqrt(np.diag(covariance))
    else:
        errors = np.full(len(names), math.nan)
    own = len(pulls)
    return Calibration(applied(trip, fitted_values), fitted_values, dict(zip(names, map(float, errors))),
                       tuple(pull.number for pull in pulls), every[:own], every[:own] - residuals[:own],
                       result.iterations, tuple(other.trip.name for other in together),
                       sum(len(window.pulls) for window in continued), model.ends)


def fitted_with(trip: Trip) -> list:
    """The trips ``trip``'s ``[calibration] with`` names, read, checked (each of the same well and
    not the trip itself) and their strokes found (:class:`forecast.TripData`); raises TripError
    naming the item."""
    from ..paths import display_path
    from .forecast import prepared
    from .model import check_model
    from .trip import TripError, load_trip

    file = display_path(trip.path)
    together, lines = [], []
    for index, path in enumerate(trip.fitted_with):
        key = f"{file}: calibration.with[{index}]"
        if Path(path).resolve() == Path(trip.path).resolve():
            lines.append(f"{key}: names the trip itself; accepted: other trips of its well")
            continue
        try:
            other = load_trip(path)
            check_model(other)
            data = prepared(other)
        except TripError as error:
            raise TripError([f"{key}: {line}" for line in error.lines]) from None
        if other.well is None or other.well != trip.well:
            lines.append(f"{key}: {display_path(path)} is of well {other.well!r}, this trip of {trip.well!r}; "
                         "accepted: trips of the same well (both with well_name)")
        together.append(data)
    if lines:
        raise TripError(lines)
    return together


def write_result(path: Path, calibration: Calibration) -> Path:
    """The calibration as JSON (for ``hookload replay --friction``), written atomically."""
    text = json.dumps(calibration.as_dict(), indent=2, allow_nan=False)
    return write_with(path, lambda temporary: temporary.write_text(text + "\n"))


def read_result(path: Path, trip: Trip) -> Trip:
    """The trip with the friction factors and fitted masses (BHA, marked section) a calibration
    file gives; raises CalibrationError."""
    accepted = "accepted: the calibration.json that 'hookload calibrate' writes"
    try:
        check_input_file(path)
        data = json.loads(Path(path).read_text())
    except InputFileError as error:
        raise CalibrationError(f"{path} {error}; accepted: {INPUT_FILE_TEXT}, the calibration.json that "
                               "'hookload calibrate' writes") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise CalibrationError(f"{path}: not a readable calibration file ({error}); {accepted}") from None
    if not isinstance(data, dict) or data.get("version") != RESULT_VERSION or not isinstance(data.get("friction"), dict):
        raise CalibrationError(f"{path}: not a calibration file of version {RESULT_VERSION}; {accepted}")
    values = {}
    for name, entry in data["friction"].items():
        value = entry.get("kinetic") if isinstance(entry, dict) else None
        if name not in FRICTION_FACTORS or not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
            raise CalibrationError(f"{path}: friction.{name}: accepted one of {', '.join(FRICTION_FACTORS)} with a "
                                   "kinetic factor in [0, 1]")
        values[name] = float(value)
    for name in (BHA_MASS, SECTION_MASS):
        mass = data.get("fitted", {}).get(name) if isinstance(data.get("fitted"), dict) else None
        if mass is not None:
            value = mass.get("value") if isinstance(mass, dict) else None
            if not isinstance(value, (int, float)) or not 0.0 < value < math.inf:
                raise CalibrationError(f"{path}: fitted.{name}.value: accepted a mass per metre > 0 (kg/m)")
            values[name] = float(value)
    return applied(trip, values)
