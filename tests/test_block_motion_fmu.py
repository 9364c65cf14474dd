"""BlockMotion.fmu through fmpy: pull profile, table replay, parameter errors, FMU state."""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from hookload_physics.drive import pull_kinematics, pull_profile

OUTPUTS = ("block_position", "block_velocity", "block_acceleration")
ERROR = 3


def started(instantiate, **parameters):
    block = instantiate("BlockMotion")
    block.initialize(**parameters)
    return block


def test_profile_reaches_pull_distance_and_stops(instantiate):
    block = started(instantiate)
    rows = block.trace(OUTPUTS, 0.01, 6000)
    positions = [row[1] for row in rows]
    assert positions[-1] == 4.9
    assert all(later >= earlier for earlier, later in zip(positions, positions[1:]))
    assert max(positions) == 4.9
    assert max(row[2] for row in rows) == pytest.approx(0.12, rel=1e-12)
    stopped = [row for row in rows if row[0] > 45.0]
    assert stopped and all(row[1:] == (4.9, 0.0, 0.0) for row in stopped)


def test_profile_is_evaluated_in_closed_form_at_each_step_end(instantiate):
    block = started(instantiate, motor_frequency=30.0, acceleration=0.2, pull_distance=2.0, start_time=0.5)
    profile = pull_profile(0.5, 30.0 * 0.006, 0.2, 2.0)
    for time, *outputs in block.trace(OUTPUTS, 0.037, 500):
        expected = pull_kinematics(profile, time)
        assert tuple(outputs) == (expected.position, expected.velocity, expected.acceleration)


def test_short_pull_never_reaches_cruise_velocity(instantiate):
    block = started(instantiate, acceleration=0.01, pull_distance=0.5, start_time=0.0)
    rows = block.trace(OUTPUTS, 0.1, 200)
    triangle_peak = math.sqrt(0.01 * 0.5)
    assert 0.99 * triangle_peak < max(row[2] for row in rows) <= triangle_peak < 0.12
    assert rows[-1][1:] == (0.5, 0.0, 0.0)


def test_position_table_is_replayed_through_its_points(instantiate):
    table = "0,0; 1,0.5; 2.5,2.0; 4,2.0;"
    block = started(instantiate, position_table=table)
    rows = {round(row[0], 9): row[1:] for row in block.trace(OUTPUTS, 0.25, 24)}
    for time, position in ((1.0, 0.5), (2.5, 2.0), (4.0, 2.0), (6.0, 2.0)):
        assert rows[time][0] == position
    assert rows[0.5][0] == pytest.approx(0.25, rel=1e-12)
    assert rows[1.75] == pytest.approx((1.25, 1.0, 0.0), rel=1e-12)


def test_same_parameters_give_bit_identical_traces(instantiate):
    parameters = dict(motor_frequency=17.3, acceleration=0.07, pull_distance=3.3)
    first = started(instantiate, **parameters).trace(OUTPUTS, 0.01, 5000)
    second = started(instantiate, **parameters).trace(OUTPUTS, 0.01, 5000)
    assert first == second


def test_restored_state_repeats_the_steps_bit_identically(instantiate):
    block = started(instantiate, position_table="")
    block.trace(OUTPUTS, 0.01, 150)
    state, time = block.slave.getFMUstate(), block.time
    first = block.trace(OUTPUTS, 0.01, 300)
    block.slave.setFMUstate(state)
    block.time = time
    second = block.trace(OUTPUTS, 0.01, 300)
    block.slave.freeFMUstate(state)
    assert first == second


def test_instances_are_independent(instantiate):
    frequencies = (10.0, 20.0, 40.0)
    alone = [started(instantiate, motor_frequency=f).trace(OUTPUTS, 0.05, 400) for f in frequencies]
    together = [started(instantiate, motor_frequency=f) for f in frequencies]
    interleaved = [[] for _ in frequencies]
    for _ in range(400):
        for rows, block in zip(interleaved, together):
            rows.extend(block.trace(OUTPUTS, 0.05, 1))
    assert interleaved == alone


@pytest.mark.parametrize("parameter, value, words", [
    ("acceleration", -1.0, "out of range"),
    ("acceleration", float("nan"), "not a finite number"),
    ("pull_distance", 0.0, "out of range"),
    ("motor_frequency", 0.0, "out of range"),
    ("start_time", float("inf"), "not a finite number"),
    ("position_table", "0,0", "at least 2 rows"),
    ("position_table", "0,0;0,1", "does not increase"),
    ("position_table", "0,0;1,abc", "not a pair of numbers"),
    ("position_table", "0,0;1,nan", "non-finite"),
    ("position_table", "0,0;1", "form 'time,position'"),
])
def test_bad_parameter_is_an_error_naming_it(instantiate, parameter, value, words):
    healthy = started(instantiate, motor_frequency=25.0, start_time=0.0)
    before = healthy.trace(OUTPUTS, 0.1, 10)
    block = instantiate("BlockMotion")
    with pytest.raises(FMICallException) as failure:
        block.initialize(**{parameter: value})
    assert failure.value.status == ERROR
    assert f"'{parameter}'" in block.errors()
    assert words in block.errors()
    assert "accepted" in block.errors()
    after = healthy.trace(OUTPUTS, 0.1, 10)
    reference = started(instantiate, motor_frequency=25.0, start_time=0.0).trace(OUTPUTS, 0.1, 20)
    assert before + after == reference


def test_time_counted_by_adding_steps_or_multiplying_them_gives_identical_outputs(instantiate):
    """The FMUs take communication points on a 1 ns grid: an importer's t += h and k * h give
    bit-identical steps."""
    added = started(instantiate).trace(OUTPUTS, 0.001, 3000)
    multiplied = started(instantiate)
    rows = []
    for k in range(3000):
        multiplied.slave.doStep(k * 0.001, 0.001)
        rows.append(multiplied.get(*OUTPUTS))
    assert [row[1:] for row in added] == rows
    added_times = np.cumsum(np.full(3000, 0.001))
    assert np.any(added_times != 0.001 * np.arange(1, 3001))      # the two clocks do differ


def test_a_step_below_the_time_resolution_is_taken_as_no_step(instantiate):
    block = started(instantiate)
    block.trace(OUTPUTS, 0.1, 15)
    before = block.get(*OUTPUTS)
    block.step(4e-10)
    assert block.get(*OUTPUTS) == before and block.errors() == ""
    with pytest.raises(FMICallException) as failure:
        block.step(-4e-10)
    assert failure.value.status == ERROR
    assert "communication step size must be >= 0 s, got -4e-10" in block.errors()
