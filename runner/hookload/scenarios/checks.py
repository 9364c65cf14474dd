"""Check metrics: a recorded signal against a reference trace or a fixed value, with a tolerance.

Kinds (``kind`` of a ``[[checks]]`` entry); the deviation is compared with ``tolerance``:

* ``rms_error`` - sqrt(mean((s - r)^2)) over the reference's sample times in the window, the
  simulation interpolated linearly onto them; deviation = that value.
* ``max_abs_error`` - max abs(s - r) over the same samples; deviation = that value.
* ``window_mean`` - mean of the signal's samples in the window; deviation = abs(mean - expected),
  expected being ``value`` or the reference's mean over the same window.
* ``peak_time`` - time of the signal's maximum (``extremum = "min"``: minimum) in the window.
* ``peak_position`` - value of ``position`` (e.g. the string travel) at that time.
* ``peak_value`` - the maximum (minimum) itself.

``window = [a, b]`` is a time interval in s, or with ``window_signal`` the interval of that
signal's values (e.g. string travel 1.5 to 2.6 m); the window is taken from the simulation and
applied to the reference at its own sample times.  ``unit`` states the unit of ``value`` and
``tolerance`` (default: the signal's unit, s for peak_time, the position's unit for
peak_position).  A check with ``informational = true`` is reported but does not decide whether
the scenario passes.

A run shortened by an override (``--stop-time``, ``--set simulation.stop_time_s``) to end before
the scenario files' stop time cannot judge a check that measures its whole window when the run
ends inside that window (a mean, a peak: the cut part would change them): such a check is
*not judged (shortened run)* and decides nothing.  An ``rms_error`` or ``max_abs_error`` check
compares sample by sample and is judged on the samples of its window that the run reached.
A window of time is whole when it ends by the run's end; a window of a signal's values
(``window_signal``) when the run entered it and has left it by its end; no window means the
whole run, which a shortened run does not have.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import asdict, dataclass

import numpy as np

from .references import ReferenceTrace, ReferenceUnavailable
from .references import load as load_reference
from .units import UnitError, conversion_factor

PASS, FAIL, UNAVAILABLE, NOT_JUDGED = "pass", "fail", "unavailable", "not judged"
_SAMPLE_BY_SAMPLE = ("rms_error", "max_abs_error")


@dataclass
class CheckResult:
    """The outcome of one check: measured value, expected value, deviation against tolerance."""

    name: str
    kind: str
    signal: str
    status: str
    measured: float | None
    expected: float | None
    deviation: float | None
    tolerance: float
    unit: str
    informational: bool = False
    reference: str | None = None
    detail: str = ""
    source: str = ""

    @property
    def passed(self) -> bool:
        return self.status == PASS

    @property
    def ratio(self) -> float:
        """Deviation over tolerance: above 1 fails; infinite when the check could not be made."""
        if self.deviation is None or not math.isfinite(self.deviation):
            return math.inf
        if self.tolerance == 0:
            return 0.0 if self.deviation == 0 else math.inf
        return self.deviation / self.tolerance

    def line(self) -> str:
        """A one-line account, e.g. 'rms hook load: 1.2 N <= 3 N (pass)'."""
        if self.status == UNAVAILABLE:
            return f"{self.name}: not evaluated: {self.detail}"
        if self.status == NOT_JUDGED:
            return f"{self.name}: not judged (shortened run): {self.detail}"
        unit = f" {self.unit}" if self.unit else ""
        shown = f"{_fmt(self.measured)}{unit}"
        if self.expected is not None:
            shown += f" vs {_fmt(self.expected)}{unit}, |difference| {_fmt(self.deviation)}{unit}"
        relation = "<=" if self.passed else ">"
        return f"{self.name}: {shown} {relation} tolerance {_fmt(self.tolerance)}{unit} ({self.status})"

    def as_dict(self) -> dict:
        data = asdict(self)
        data["ratio"] = self.ratio if math.isfinite(self.ratio) else None
        return data


def _fmt(value: float | None) -> str:
    return "n/a" if value is None or not math.isfinite(value) else f"{value:.4g}"


class _NoSamples(ValueError):
    """A window that holds no samples."""


def _window_mask(check: dict, time: np.ndarray, signals: dict, at: np.ndarray | None = None) -> np.ndarray:
    """Samples (at the simulation's times, or at the times ``at``) inside the check's window."""
    points = time if at is None else at
    if "window" not in check:
        return np.ones(points.size, dtype=bool)
    low, high = check["window"]
    if "window_signal" in check:
        values = signals[check["window_signal"]]
        values = values if at is None else np.interp(at, time, values)
    else:
        values = points
    return (values >= low) & (values <= high)


def _paired(check: dict, time: np.ndarray, signals: dict, reference: ReferenceTrace):
    """(simulation, reference) values at the reference's times inside the window and the run."""
    ref_values = reference.signals.get(check["signal"])
    if ref_values is None:
        raise ReferenceUnavailable(f"reference '{reference.name}' has no signal {check['signal']}")
    inside = (reference.time >= time[0] - 1e-9) & (reference.time <= time[-1] + 1e-9)
    mask = inside & _window_mask(check, time, signals, reference.time) & np.isfinite(ref_values)
    if not mask.any():
        raise _NoSamples(f"no reference sample in the window {check.get('window', 'of the run')}")
    simulated = np.interp(reference.time[mask], time, signals[check["signal"]])
    return simulated, ref_values[mask]


def _scalar(kind: str, check: dict, time: np.ndarray, signals: dict) -> float:
    """The scalar a window_mean / peak_* check measures on one trace."""
    mask = _window_mask(check, time, signals)
    if not mask.any():
        raise _NoSamples(f"no sample in the window {check.get('window', 'of the run')}")
    values = signals[check["signal"]][mask]
    finite = np.isfinite(values)
    if not finite.any():
        raise _NoSamples("only missing values in the window")
    if kind == "window_mean":
        return float(np.mean(values[finite]))
    masked = np.where(finite, values, -np.inf if check.get("extremum", "max") == "max" else np.inf)
    index = int(np.argmax(masked) if check.get("extremum", "max") == "max" else np.argmin(masked))
    if kind == "peak_value":
        return float(values[index])
    if kind == "peak_time":
        return float(time[mask][index])
    return float(signals[check["position"]][mask][index])


def _natural_unit(check: dict, units: dict[str, str]) -> str:
    if check["kind"] == "peak_time":
        return "s"
    if check["kind"] == "peak_position":
        return units[check["position"]]
    return units[check["signal"]]


def evaluate(check: dict, time: np.ndarray, signals: dict[str, np.ndarray], units: dict[str, str],
             reference: ReferenceTrace | None) -> CheckResult:
    """Evaluate one check on a run; ``units`` maps signals to their units."""
    kind = check["kind"]
    natural = _natural_unit(check, units)
    unit = check.get("unit", natural)
    result = CheckResult(check["name"], kind, check["signal"], UNAVAILABLE, None, None, None, check["tolerance"],
                         unit, check.get("informational", False), check.get("reference"),
                         source=check.get("source", ""))
    try:
        to_unit = conversion_factor(natural, unit)
        if kind in ("rms_error", "max_abs_error"):
            simulated, expected = _paired(check, time, signals, reference)
            error = simulated - expected
            measured = float(np.sqrt(np.mean(error ** 2)) if kind == "rms_error" else np.max(np.abs(error)))
            result.measured = result.deviation = measured * to_unit
        else:
            measured = _scalar(kind, check, time, signals) * to_unit
            if reference is not None:
                expected = _scalar(kind, check, reference.time, _with_window_signal(check, time, signals, reference))
                expected *= to_unit
            else:
                expected = float(check["value"])
            result.measured, result.expected = measured, expected
            result.deviation = abs(measured - expected)
    except (_NoSamples, ReferenceUnavailable, UnitError) as error:
        result.detail = str(error)
        return result
    result.status = PASS if result.deviation <= result.tolerance else FAIL
    return result


def _with_window_signal(check: dict, time: np.ndarray, signals: dict, reference: ReferenceTrace) -> dict:
    """The reference's signals, plus the window and position signals the check needs, taken
    from the reference where it has them and else from the simulation at the reference's times."""
    merged = dict(reference.signals)
    if check["signal"] not in merged:
        raise ReferenceUnavailable(f"reference '{reference.name}' has no signal {check['signal']}")
    for key in ("window_signal", "position"):
        signal = check.get(key)
        if signal and signal not in merged:
            merged[signal] = np.interp(reference.time, time, signals[signal])
    return merged


def load_references(scenario, time: np.ndarray,
                    signals: dict[str, np.ndarray]) -> dict[str, ReferenceTrace | ReferenceUnavailable]:
    """Every reference of a scenario, or the reason it cannot be had, by name."""
    loaded: dict[str, ReferenceTrace | ReferenceUnavailable] = {}
    for name in scenario.references:
        try:
            loaded[name] = load_reference(name, scenario, time, signals)
        except ReferenceUnavailable as error:
            loaded[name] = error
    return loaded


def window_is_whole(check: dict, signals: dict[str, np.ndarray], stop: float) -> bool:
    """Whether the check's window lies whole inside a run that ends at ``stop`` (s)."""
    if "window" not in check:
        return False
    low, high = check["window"]
    if "window_signal" not in check:
        return high <= stop + 1e-9 * max(1.0, abs(stop))
    values = signals[check["window_signal"]]
    inside = (values >= low) & (values <= high)
    return bool(inside.any()) and not bool(inside[-1])


def _shortened(result: CheckResult, check: dict, scenario, signals: dict[str, np.ndarray]) -> CheckResult:
    """``result``, or, when the run was shortened and cannot judge the check, the check not judged."""
    if not scenario.shortened or (check["kind"] in _SAMPLE_BY_SAMPLE and result.status != UNAVAILABLE):
        return result
    if window_is_whole(check, signals, scenario.stop_time):
        return result
    ends = f"the run ends at {scenario.stop_time:g} s instead of the scenario's {scenario.written_stop_time:g} s"
    if "window" not in check:
        detail = f"the check measures the whole run; {ends}"
    elif "window_signal" not in check:
        detail = f"{ends}, inside the check's window {check['window'][0]:g}-{check['window'][1]:g} s"
    else:
        detail = (f"{ends}, before the run has passed the check's window of {check['window_signal']} "
                  f"[{check['window'][0]:g}, {check['window'][1]:g}]")
    return dataclasses.replace(result, status=NOT_JUDGED, measured=None, expected=None, deviation=None,
                               detail=detail)


def evaluate_all(scenario, time: np.ndarray, signals: dict[str, np.ndarray],
                 loaded: dict[str, ReferenceTrace | ReferenceUnavailable]) -> list[CheckResult]:
    """Every check of a scenario against the references ``loaded`` (see :func:`load_references`);
    on a shortened run the checks it cannot judge are not judged."""
    units = {signal: scenario.unit(signal) for signal in scenario.recorded}
    results = []
    for check in scenario.checks:
        reference = loaded.get(check["reference"]) if "reference" in check else None
        if isinstance(reference, ReferenceUnavailable):
            result = CheckResult(check["name"], check["kind"], check["signal"], UNAVAILABLE, None, None,
                                 None, check["tolerance"], check.get("unit", _natural_unit(check, units)),
                                 check.get("informational", False), check["reference"], str(reference),
                                 check.get("source", ""))
        else:
            result = evaluate(check, time, signals, units, reference)
        results.append(_shortened(result, check, scenario, signals))
    return results


def verdict(results: list[CheckResult]) -> str:
    """'pass' when every deciding (not informational) check that was judged passed, else 'fail'."""
    return PASS if all(r.passed for r in results if not r.informational and r.status != NOT_JUDGED) else FAIL


def not_judged(results: list[CheckResult]) -> list[CheckResult]:
    """The deciding checks a shortened run did not judge."""
    return [r for r in results if not r.informational and r.status == NOT_JUDGED]


def worst(results: list[CheckResult]) -> CheckResult | None:
    """The judged deciding check closest to failing (or failing worst); None if there is none."""
    deciding = [r for r in results if not r.informational and r.status != NOT_JUDGED]
    return max(deciding, key=lambda r: r.ratio) if deciding else None
