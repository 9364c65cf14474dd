"""The master's compiled stepping loop (runner/hookload/cosim/step_loop.c) against its per-call
loop: the same trace bit for bit on the native laboratory system in both schemes, with Integer
and Boolean values exchanged and recorded, and the same account of a component that fails or
asks to stop; and which loop a run takes."""
from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np
import pytest
from hookload_physics.kernel import KernelError, check_layout
from pythonfmu import FmuBuilder

from hookload.cosim import master, step_loop
from hookload.scenarios.loading import parse
from hookload.scenarios.resolving import resolve
from test_master import FAULTY, fault_fmu, scenario_file  # noqa: F401  (fault_fmu is a fixture)

ROOT = Path(__file__).resolve().parents[1]
TEST_01 = ROOT / "scenarios" / "test01_20Hz.toml"


def both(scenario) -> tuple[master.RunResult, master.RunResult]:
    """The scenario run by the per-call loop and by the compiled one."""
    per_call, compiled = (master.simulate(scenario, stepping=stepping) for stepping in ("per-call", "compiled"))
    assert (per_call.timings.stepping, compiled.timings.stepping) == ("per-call", "compiled")
    return per_call, compiled


def assert_same_run(per_call: master.RunResult, compiled: master.RunResult) -> None:
    assert np.array_equal(per_call.time, compiled.time)
    assert per_call.signals.keys() == compiled.signals.keys()
    for signal, values in per_call.signals.items():
        assert np.array_equal(values, compiled.signals[signal]), signal
    assert (per_call.steps_done, per_call.stopped) == (compiled.steps_done, compiled.stopped)
    failures = [None if run.failure is None else (run.failure.component, run.failure.call, run.failure.time_s,
                                                  run.failure.status, run.failure.log)
                for run in (per_call, compiled)]
    assert failures[0] == failures[1]


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_the_native_lab_system_steps_compiled_by_default_to_the_per_call_trace_bit_for_bit(native_fmus, scheme):
    parsed = parse(TEST_01, ["simulation.stop_time_s=2.5", f'simulation.scheme="{scheme}"'])
    scenario = resolve(parsed, {name: native_fmus[name] for name in parsed.project_models})
    per_call = master.simulate(scenario, stepping="per-call")
    compiled = master.simulate(scenario)
    assert compiled.timings.stepping == "compiled" and compiled.failure is None and compiled.steps_done == 2500
    assert_same_run(per_call, compiled)
    assert compiled.time.size == 251 and np.ptp(compiled.signals["hookload.hook_load"]) > 1.0
    timings = compiled.timings
    assert set(timings.do_step_s) == set(timings.exchange_s) == set(scenario.components)
    assert 0 < timings.do_step_total_s + timings.exchange_total_s <= timings.loop_s


def test_a_run_with_a_pythonfmu_component_steps_per_call(built_fmus):
    scenario = resolve(parse(TEST_01, ["simulation.stop_time_s=0.05"]), built_fmus)
    assert all(map(master.runs_python, scenario.components.values()))
    assert master.simulate(scenario).timings.stepping == "per-call"
    with pytest.raises(ValueError, match="stepping 'fast'; accepted: 'auto', 'compiled', 'per-call'"):
        master.simulate(scenario, stepping="fast")


@pytest.fixture(scope="module")
def value_types_fmu(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("value_types")
    return Path(FmuBuilder.build_FMU(ROOT / "tests" / "fmus" / "value_types.py", dest=folder))


VALUE_TYPES = """
    [simulation]
    stop_time_s = 0.3
    step_s = 0.01
    record_interval_s = 0.03
    scheme = "{scheme}"
    [components.first]
    fmu = "{fmu}"
    [components.second]
    fmu = "{fmu}"
    [[connections]]
    from = "first.count"
    to = "second.count_in"
    [[connections]]
    from = "first.odd"
    to = "second.odd_in"
    [[connections]]
    from = "second.count"
    to = "first.count_in"
    [record]
    variables = ["first.count", "first.odd", "second.count_seen", "second.odd_seen", "first.count_seen"]
    [plot]
    load = "second.count_seen"
"""


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_integer_and_boolean_values_are_exchanged_and_recorded_alike(value_types_fmu, tmp_path, scheme):
    """The connection from second back to first closes a cycle: first sees second's count of the
    step before."""
    path = scenario_file(tmp_path, VALUE_TYPES.format(fmu=value_types_fmu, scheme=scheme))
    per_call, compiled = both(resolve(parse(path), {}))
    assert_same_run(per_call, compiled)
    signals = compiled.signals
    assert list(signals["first.count"]) == [0, 3, 6, 9, 12, 15, 18, 21, 24, 27, 30]
    assert list(signals["first.odd"]) == [count % 2 for count in signals["first.count"]]
    lag = 1 if scheme == "gauss-seidel" else 2
    assert list(signals["second.count_seen"][1:]) == list(signals["first.count"][1:] - lag + 1)
    assert list(signals["first.count_seen"][1:]) == list(signals["first.count"][1:] - 1)


@pytest.mark.parametrize("mode", [1, 3])
def test_a_failing_or_stopping_component_ends_both_loops_alike(built_fmus, fault_fmu, tmp_path, mode):  # noqa: F811
    per_call, compiled = both(resolve(parse(scenario_file(tmp_path, FAULTY.format(fmu=fault_fmu, mode=mode))),
                                      built_fmus))
    assert_same_run(per_call, compiled)
    if mode == 1:
        assert compiled.failure.component == "fault" and compiled.failure.time_s == pytest.approx(0.05)
        assert "injected failure at t = 0.060 s" in str(compiled.failure)
    else:
        assert compiled.stopped == master.StopRequest("fault", pytest.approx(0.05)) and compiled.failure is None
    assert compiled.steps_done == 5 and compiled.time.size == 6


def test_a_mirror_that_differs_from_its_c_structure_is_refused():
    class Outcome(ctypes.Structure):
        _fields_ = [("steps", ctypes.c_long), ("member", ctypes.c_int), ("status", ctypes.c_int),
                    ("failed_in", ctypes.c_int)]

    table = step_loop.library().hookload_loop_layout(step_loop._MIRRORS.index(step_loop._Outcome))
    check_layout(step_loop._Outcome, table, step_loop.SOURCE)
    with pytest.raises(KernelError, match="at field 2 \\('failed_in'\\)"):
        check_layout(Outcome, table, step_loop.SOURCE)
