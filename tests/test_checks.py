"""Check metrics: each one passes within its tolerance and fails beyond it, and reports the
measured value next to the tolerance."""
from __future__ import annotations

import math

import numpy as np
import pytest

from hookload.scenarios.checks import FAIL, PASS, UNAVAILABLE, evaluate, verdict, worst
from hookload.scenarios.references import ReferenceTrace
from hookload.scenarios.units import column_name, conversion_factor, unit_from_header

TIME = np.arange(0.0, 20.0 + 1e-9, 0.01)
UNITS = {"hl.hook_load": "N", "hl.string_travel": "m"}


def pulse(peak_time: float, height: float = 30.0) -> np.ndarray:
    return 140.0 + height * np.exp(-((TIME - peak_time) / 0.3) ** 2)


def signals(load: np.ndarray) -> dict[str, np.ndarray]:
    return {"hl.hook_load": load, "hl.string_travel": 0.12 * TIME}


def reference(load: np.ndarray, time: np.ndarray = TIME) -> ReferenceTrace:
    return ReferenceTrace("ref", "regression", time, {"hl.hook_load": load, "hl.string_travel": 0.12 * time}, "test")


def check(kind: str, tolerance: float, **extra) -> dict:
    return {"name": kind, "kind": kind, "signal": "hl.hook_load", "tolerance": tolerance, **extra}


BASE = pulse(10.0)


@pytest.mark.parametrize("kind, offset, tolerance", [("rms_error", 0.5, 1.0), ("max_abs_error", 0.5, 1.0)])
def test_trace_error_passes_within_and_fails_beyond(kind, offset, tolerance):
    ref = reference(BASE)
    inside = evaluate(check(kind, tolerance, reference="ref"), TIME, signals(BASE + offset), UNITS, ref)
    beyond = evaluate(check(kind, tolerance, reference="ref"), TIME, signals(BASE + 3 * offset), UNITS, ref)
    assert inside.status == PASS and inside.measured == pytest.approx(offset)
    assert beyond.status == FAIL and beyond.measured == pytest.approx(3 * offset)
    assert "tolerance 1 N" in beyond.line() and "1.5 N" in beyond.line()


def test_max_abs_error_sees_a_single_spike_that_rms_forgives():
    spiked = BASE.copy()
    spiked[1000] += 5.0
    ref = reference(BASE)
    rms = evaluate(check("rms_error", 1.0, reference="ref"), TIME, signals(spiked), UNITS, ref)
    largest = evaluate(check("max_abs_error", 1.0, reference="ref"), TIME, signals(spiked), UNITS, ref)
    assert rms.status == PASS and largest.status == FAIL
    assert largest.measured == pytest.approx(5.0)


def test_window_limits_the_comparison():
    perturbed = BASE + np.where(TIME > 15.0, 10.0, 0.0)
    ref = reference(BASE)
    early = evaluate(check("max_abs_error", 1.0, reference="ref", window=[0.0, 14.9]), TIME, signals(perturbed),
                     UNITS, ref)
    whole = evaluate(check("max_abs_error", 1.0, reference="ref"), TIME, signals(perturbed), UNITS, ref)
    assert early.status == PASS and whole.status == FAIL


def test_reference_at_other_times_is_compared_at_its_own_samples():
    coarse = np.arange(0.0, 20.0 + 1e-9, 1.0)
    ref = reference(np.interp(coarse, TIME, BASE), coarse)
    result = evaluate(check("rms_error", 0.01, reference="ref"), TIME, signals(BASE), UNITS, ref)
    assert result.status == PASS and result.measured < 1e-9


@pytest.mark.parametrize("shift, expected", [(0.5, PASS), (3.0, FAIL)])
def test_window_mean_against_a_fixed_value(shift, expected):
    result = evaluate(check("window_mean", 1.0, value=140.0, window=[0.0, 5.0]), TIME, signals(BASE + shift),
                      UNITS, None)
    assert result.status == expected
    assert result.measured == pytest.approx(140.0 + shift, abs=1e-6)
    assert result.expected == 140.0 and result.deviation == pytest.approx(shift, abs=1e-6)


def test_window_mean_against_a_reference():
    ref = reference(BASE)
    result = evaluate(check("window_mean", 1.0, reference="ref", window=[0.0, 5.0]), TIME, signals(BASE + 2.0),
                      UNITS, ref)
    assert result.status == FAIL and result.deviation == pytest.approx(2.0, abs=1e-6)


@pytest.mark.parametrize("peak_at, expected", [(10.1, PASS), (10.6, FAIL)])
def test_peak_time(peak_at, expected):
    ref = reference(BASE)
    result = evaluate(check("peak_time", 0.25, reference="ref"), TIME, signals(pulse(peak_at)), UNITS, ref)
    assert result.status == expected
    assert result.measured == pytest.approx(peak_at, abs=0.006) and result.expected == pytest.approx(10.0)
    assert result.unit == "s"


@pytest.mark.parametrize("peak_at, expected", [(10.2, PASS), (11.0, FAIL)])
def test_peak_position_against_a_fixed_position(peak_at, expected):
    spec = check("peak_position", 0.05, value=1.2, position="hl.string_travel")
    result = evaluate(spec, TIME, signals(pulse(peak_at)), UNITS, None)
    assert result.status == expected
    assert result.measured == pytest.approx(0.12 * peak_at, abs=1e-3) and result.unit == "m"


def test_peak_in_a_window_of_string_position_and_minimum():
    load = pulse(5.0) - 2 * pulse(15.0, 10.0) + 280.0
    spec = check("peak_position", 0.01, value=1.8, position="hl.string_travel", extremum="min",
                 window_signal="hl.string_travel", window=[1.5, 2.0])
    assert evaluate(spec, TIME, signals(load), UNITS, None).status == PASS
    spec["window"] = [0.2, 1.0]
    assert evaluate(spec, TIME, signals(load), UNITS, None).status == FAIL


@pytest.mark.parametrize("height, expected", [(30.5, PASS), (35.0, FAIL)])
def test_peak_value(height, expected):
    result = evaluate(check("peak_value", 1.0, reference="ref"), TIME, signals(pulse(10.0, height)), UNITS,
                      reference(BASE))
    assert result.status == expected and result.expected == pytest.approx(170.0)


def test_tolerance_in_another_unit():
    spec = check("window_mean", 0.001, value=0.140, unit="kN", window=[0.0, 5.0])
    assert evaluate(spec, TIME, signals(BASE + 0.5), UNITS, None).status == PASS
    failed = evaluate(spec, TIME, signals(BASE + 2.0), UNITS, None)
    assert failed.status == FAIL and failed.measured == pytest.approx(0.142, abs=1e-6) and failed.unit == "kN"


def test_empty_window_cannot_be_evaluated():
    result = evaluate(check("window_mean", 1.0, value=140.0, window=[50.0, 60.0]), TIME, signals(BASE), UNITS, None)
    assert result.status == UNAVAILABLE and not result.passed and math.isinf(result.ratio)


def test_verdict_ignores_informational_checks_and_worst_is_the_deciding_one_nearest_failure():
    deciding = evaluate(check("window_mean", 1.0, value=140.5, window=[0.0, 5.0]), TIME, signals(BASE), UNITS, None)
    close = evaluate(check("window_mean", 1.0, value=140.9, window=[0.0, 5.0]), TIME, signals(BASE), UNITS, None)
    informational = evaluate(check("window_mean", 1.0, value=200.0, informational=True), TIME, signals(BASE),
                             UNITS, None)
    assert informational.status == FAIL
    assert verdict([deciding, close, informational]) == PASS
    assert worst([deciding, close, informational]) is close
    assert verdict([deciding, evaluate(check("window_mean", 0.1, value=150.0), TIME, signals(BASE), UNITS,
                                       None)]) == FAIL


def test_units_in_column_names_and_headers():
    assert column_name("hook_load", "N") == "hook_load_N"
    assert column_name("string_top_velocity", "m/s") == "string_top_velocity_m_per_s"
    assert column_name("stuck_element_count", "") == "stuck_element_count"
    assert unit_from_header("hook_load [kN]") == "kN"
    assert unit_from_header("HKL (klbf)") == "klbf"
    assert unit_from_header("hook_load_kN") == "kN"
    assert unit_from_header("pump_flow_rate_m3_per_s") == "m3/s"
    assert unit_from_header("position") is None
    assert conversion_factor("kN", "N") == 1000.0
    assert conversion_factor("ms", "s") == pytest.approx(1e-3)
    with pytest.raises(ValueError):
        conversion_factor("N", "m")
