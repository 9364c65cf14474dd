"""The compiled drives (hookload_physics/drive.c): their ctypes mirrors are checked against the
C structures, and the formulas hold against hand computations."""
from __future__ import annotations

import ctypes
import math

import pytest

from hookload_physics import drive, kernel


def test_the_ctypes_mirrors_match_the_c_structures():
    library = drive.library()
    kernel.check_layout(drive._Kinematics, library.hl_block_kinematics_layout(), drive.SOURCE)
    kernel.check_layout(drive._Profile, library.hl_pull_profile_layout(), drive.SOURCE)


def test_a_mismatched_mirror_is_refused_naming_the_first_wrong_field():
    swapped = type("_Profile", (ctypes.Structure,), {"_fields_": [
        (name, ctypes.c_double) for name in ("start_time", "brake_start", "cruise_start", "stop_time",
                                             "peak_velocity", "acceleration", "pull_distance")]})
    with pytest.raises(kernel.KernelError, match=r"_Profile does not match its C structure in drive.c at field 1 "
                                                 r"\('cruise_start'\)"):
        kernel.check_layout(swapped, drive.library().hl_pull_profile_layout(), drive.SOURCE)


def test_pull_profile_by_hand():
    """v = 0.006 m/s/Hz * 20 Hz = 0.12 m/s at 0.05 m/s2: 2.4 s to cruise speed over 0.144 m each
    way, then (4.9 - 0.288) / 0.12 = 38.43 s of cruise."""
    profile = drive.pull_profile(1.0, drive.cruise_velocity(20.0, 0.006), 0.05, 4.9)
    assert profile.peak_velocity == pytest.approx(0.12, rel=1e-15)
    assert profile.cruise_start == pytest.approx(3.4, rel=1e-15)
    assert profile.brake_start - profile.cruise_start == pytest.approx((4.9 - 0.288) / 0.12, rel=1e-13)
    assert drive.pull_kinematics(profile, 2.0).position == pytest.approx(0.5 * 0.05 * 1.0, rel=1e-15)
    assert drive.pull_kinematics(profile, profile.stop_time) == drive.BlockKinematics(4.9, 0.0, 0.0)
    triangle = drive.pull_profile(0.0, 1.0, 0.01, 0.5)
    assert triangle.brake_start - triangle.cruise_start < 1e-12      # no cruise but for rounding
    assert triangle.peak_velocity == math.sqrt(0.01 * 0.5)


def test_replay_and_pump_by_hand():
    times, positions = drive.parse_position_table(" 0,0; 1,0.5;2.5 , 2.0;;")
    assert (list(times), list(positions)) == ([0.0, 1.0, 2.5], [0.0, 0.5, 2.0])
    assert drive.replay_kinematics(times, positions, 1.75) == drive.BlockKinematics(1.25, 1.0, 0.0)
    assert drive.replay_kinematics(times, positions, -1.0) == drive.BlockKinematics(0.0, 0.0, 0.0)
    assert drive.replay_kinematics(times, positions, 9.0) == drive.BlockKinematics(2.0, 0.0, 0.0)
    assert drive.pump_flow_rate(0.002, 1.0, 4.0, 2.0) == 0.002 * (1.0 / 4.0)
    assert drive.pump_flow_rate(0.002, 1.0, 0.0, 1.0) == 0.002
    assert drive.pump_flow_rate(0.002, 1.0, 4.0, 0.5) == 0.0


@pytest.mark.parametrize("table, problem", [
    ("0,0", "at least 2 rows are needed, got 1"),
    ("0,0;0x1,2", "row 2 '0x1,2' is not a pair of numbers"),
    ("0,0;1,2,3", "row 2 '1,2,3' does not have the form 'time,position'"),
    ("0,0; 1,inf", "row 2 '1,inf' contains a non-finite number"),
    ("0,0;2,1;1.5,0", "row 3 '1.5,0': time 1.5 s does not increase (previous row has 2 s)"),
])
def test_a_malformed_table_is_refused_naming_its_row(table, problem):
    with pytest.raises(ValueError) as failure:
        drive.parse_position_table(table)
    assert str(failure.value) == (f"parameter 'position_table' = '{table}' is malformed: {problem}; accepted: "
                                  "'t0,x0;t1,x1;...' in s and m, at least 2 rows of finite numbers with strictly "
                                  "increasing times, or '' for the pull profile")
    assert not drive.position_table_is_empty(table) and drive.position_table_is_empty(" \t\n")
