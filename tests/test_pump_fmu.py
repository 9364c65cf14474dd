"""Pump.fmu through fmpy: flow-rate ramp, parameter errors, FMU state, independent instances."""
from __future__ import annotations

import pytest
from fmpy.fmi1 import FMICallException

from hookload_physics.drive import pump_flow_rate

OUTPUTS = ("pump_flow_rate",)
ERROR = 3


def started(instantiate, **parameters):
    pump = instantiate("Pump")
    pump.initialize(**parameters)
    return pump


def test_default_ramp_reaches_37_litres_per_minute(instantiate):
    pump = started(instantiate)
    rows = pump.trace(OUTPUTS, 0.1, 100)
    flows = [flow for _, flow in rows]
    assert all(later >= earlier for earlier, later in zip(flows, flows[1:]))
    assert flows[-1] == 0.000617
    assert flows[-1] * 60000.0 == pytest.approx(37.02)
    assert flows[24] == pytest.approx(0.000617 / 2, rel=1e-12)


def test_flow_is_evaluated_in_closed_form_at_each_step_end(instantiate):
    pump = started(instantiate, flow_rate_setpoint=0.002, start_time=1.3, ramp_time=2.7)
    for time, flow in pump.trace(OUTPUTS, 0.033, 200):
        assert flow == pump_flow_rate(0.002, 1.3, 2.7, time)


def test_zero_ramp_time_switches_on_at_start_time(instantiate):
    pump = started(instantiate, start_time=1.0, ramp_time=0.0)
    rows = dict((round(time, 9), flow) for time, flow in pump.trace(OUTPUTS, 0.5, 4))
    assert rows == {0.5: 0.0, 1.0: 0.000617, 1.5: 0.000617, 2.0: 0.000617}


def test_restored_state_repeats_the_steps_bit_identically(instantiate):
    pump = started(instantiate, start_time=0.5, ramp_time=3.0)
    pump.trace(OUTPUTS, 0.01, 120)
    state, time = pump.slave.getFMUstate(), pump.time
    first = pump.trace(OUTPUTS, 0.01, 300)
    pump.slave.setFMUstate(state)
    pump.time = time
    second = pump.trace(OUTPUTS, 0.01, 300)
    pump.slave.freeFMUstate(state)
    assert first == second


def test_same_parameters_give_bit_identical_traces_in_several_instances(instantiate):
    pumps = [started(instantiate, flow_rate_setpoint=0.001, ramp_time=2.0) for _ in range(3)]
    traces = [pump.trace(OUTPUTS, 0.01, 400) for pump in pumps]
    assert traces[0] == traces[1] == traces[2]


@pytest.mark.parametrize("parameter, value, words", [
    ("flow_rate_setpoint", -0.001, "out of range"),
    ("flow_rate_setpoint", float("nan"), "not a finite number"),
    ("ramp_time", -1.0, "out of range"),
    ("start_time", -2.0, "out of range"),
])
def test_bad_parameter_is_an_error_naming_it(instantiate, parameter, value, words):
    pump = instantiate("Pump")
    with pytest.raises(FMICallException) as failure:
        pump.initialize(**{parameter: value})
    assert failure.value.status == ERROR
    assert f"'{parameter}'" in pump.errors()
    assert words in pump.errors()
    assert "accepted" in pump.errors()


def test_failed_instance_refuses_further_calls_without_crashing(instantiate):
    pump = instantiate("Pump")
    with pytest.raises(FMICallException):
        pump.initialize(ramp_time=-1.0)
    with pytest.raises(FMICallException) as failure:
        pump.get("pump_flow_rate")
    assert failure.value.status == ERROR
    assert "fmi2GetReal refused" in pump.errors()
