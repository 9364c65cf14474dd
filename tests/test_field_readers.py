"""Field data readers on the shipped Volve files and on mutated copies of them: the CSV tables and
the WITSML files they came from agree, and bad input is refused with a message naming the file
and the item."""
from __future__ import annotations

import datetime
import json
import re
from pathlib import Path

import numpy as np
import pytest

from hookload.field.logs import DEFAULT_MNEMONICS, REQUIRED, read_time_log
from hookload.field.sources import FieldDataError
from hookload.field.wellbore import read_trajectory, read_tubulars, read_wellbore_geometry

VOLVE = Path(__file__).resolve().parents[1] / "data" / "volve"
F4_CSV = VOLVE / "F-4" / "F-4_tripout_20161004T1725.csv"
F9_CSV = VOLVE / "F-9" / "F-9_tripout_20160929T2112.csv"
F4_CEMENT = VOLVE / "F-4" / "witsml" / "log" / "CementData_00004.xml"
F4_GENTIME = VOLVE / "F-4" / "witsml" / "log" / "GenTime2_00008.xml"
F9_GENTIME = VOLVE / "F-9" / "witsml" / "log" / "GenTime_00003.xml"
UTC = datetime.timezone.utc

# Rounding of the project's CSV: kN and m with three decimals.
CSV_HALF_STEP = {"hook_load": 0.5 + 1e-6, "block_position": 0.0005 + 1e-9, "bit_depth": 0.0005 + 1e-9}


def window(csv_path: Path) -> tuple[datetime.datetime, datetime.datetime]:
    log = read_time_log(csv_path)
    return log.start, log.start + datetime.timedelta(seconds=float(log.time_s[-1]))


def on_common_times(first, second) -> tuple[np.ndarray, np.ndarray, int]:
    """Row indices of two logs at the same UTC times, and how many times they share."""
    offset = (second.start - first.start).total_seconds()
    times_us = np.round(first.time_s * 1e6).astype(np.int64)
    other_us = np.round((second.time_s + offset) * 1e6).astype(np.int64)
    common, in_first, in_second = np.intersect1d(times_us, other_us, return_indices=True)
    return in_first, in_second, common.size


def short_log(path: Path, rows: int) -> tuple[str, list[str]]:
    """The text of a WITSML log cut to its first ``rows`` data rows, with a placeholder for them,
    and those rows' texts."""
    text = path.read_text(encoding="utf-8")
    data = list(re.finditer(r"<data>(.*?)</data>", text))
    return text[: data[0].start()] + "{rows}" + text[data[-1].end():], [match.group(1) for match in data[:rows]]


def write_log(tmp_path: Path, template: str, rows: list[str], name: str = "log.xml") -> Path:
    path = tmp_path / name
    path.write_text(template.replace("{rows}", "".join(f"<data>{row}</data>" for row in rows)), encoding="utf-8")
    return path


def column_of(template: str, mnemonic: str) -> int:
    return re.search(r"<mnemonicList>(.*?)</mnemonicList>", template).group(1).split(",").index(mnemonic)


def with_value(row: str, column: int, value: str) -> str:
    cells = row.split(",")
    cells[column] = value
    return ",".join(cells)


def refused(call, *fragments: str) -> str:
    with pytest.raises(FieldDataError) as caught:
        call()
    message = str(caught.value)
    for fragment in fragments:
        assert fragment in message, (fragment, message)
    return message


# Time logs: the shipped files


@pytest.mark.parametrize("path, first_hook_load_kN, first_block_m, first_bit_m, rows, step_s", [
    (F4_CSV, 666.96, 13.122, 2573.9, 1969, 10.0),
    (F9_CSV, 714.523, 32.406, 200.051, 997, None),
])
def test_csv_trip_log_in_si_units(path, first_hook_load_kN, first_block_m, first_bit_m, rows, step_s):
    log = read_time_log(path)
    assert log.source == path.name
    assert log.start.tzinfo is not None and log.start.utcoffset() == datetime.timedelta(0)
    assert log.time_s.size == rows and log.time_s[0] == 0.0 and (np.diff(log.time_s) > 0).all()
    if step_s is not None:
        assert (np.diff(log.time_s) == step_s).all()
    assert log.channels["hook_load"][0] == pytest.approx(first_hook_load_kN * 1e3)
    assert log.channels["block_position"][0] == pytest.approx(first_block_m)
    assert log.channels["bit_depth"][0] == pytest.approx(first_bit_m)
    assert set(log.channels) == set(DEFAULT_MNEMONICS)
    assert log.mnemonics["hook_load"] == "hook_load_kN" and log.mnemonics["flow_in"] == "flow_in_Lpm"
    with pytest.raises(ValueError):
        log.channels["hook_load"][0] = 0.0


def test_csv_flow_rpm_and_pressure_converted_from_their_header_units(tmp_path):
    path = tmp_path / "trip.csv"
    path.write_text("time_s,datetime,hook_load_kN,block_position_m,bit_depth_m,flow_in_Lpm,rpm,"
                    "standpipe_pressure_bar\n"
                    "0,2016-10-04T17:25:00Z,600,10,2000,3000,120,150\n"
                    "10,2016-10-04T19:25:10+02:00,610,11,1999,,60,-999.25\n", encoding="utf-8")
    log = read_time_log(path)
    assert log.start == datetime.datetime(2016, 10, 4, 17, 25, tzinfo=UTC)
    assert list(log.time_s) == [0.0, 10.0]
    assert log.channels["flow_in"][0] == pytest.approx(0.05)
    assert np.isnan(log.channels["flow_in"][1])
    assert list(log.channels["rpm"]) == pytest.approx([2.0, 1.0])
    assert log.channels["standpipe_pressure"][0] == pytest.approx(150e5)
    assert np.isnan(log.channels["standpipe_pressure"][1])
    assert "hole_depth" not in log.channels


def test_witsml_log_in_the_csv_window_gives_the_csv_base_log_samples():
    """F-4's CSV takes hook load and block position from CementData and bit depth from GenTime2
    (same timestamps on the 5 s grid); F-9's CSV takes all three from GenTime."""
    f4_start, f4_end = window(F4_CSV)
    f9_start, f9_end = window(F9_CSV)
    cases = [
        (F4_CSV, read_time_log(F4_CEMENT, start=f4_start, end=f4_end, required=("hook_load", "block_position")),
         ("hook_load", "block_position")),
        (F4_CSV, read_time_log(F4_GENTIME, start=f4_start, end=f4_end, required=("bit_depth",)), ("bit_depth",)),
        (F9_CSV, read_time_log(F9_GENTIME, start=f9_start, end=f9_end), ("hook_load", "block_position", "bit_depth")),
    ]
    for csv_path, witsml_log, channels in cases:
        csv_log = read_time_log(csv_path)
        assert witsml_log.start == csv_log.start
        in_csv, in_witsml, shared = on_common_times(csv_log, witsml_log)
        assert shared == csv_log.time_s.size
        for channel in channels:
            recorded, tabled = witsml_log.channels[channel][in_witsml], csv_log.channels[channel][in_csv]
            assert np.isfinite(recorded).all() and np.isfinite(tabled).all()
            assert np.abs(recorded - tabled).max() <= CSV_HALF_STEP[channel], (csv_path.name, channel)


def test_witsml_window_bounds_are_included_and_the_rest_left_out():
    start = datetime.datetime(2016, 10, 4, 17, 25, tzinfo=UTC)
    end = datetime.datetime(2016, 10, 4, 17, 26, tzinfo=UTC)
    log = read_time_log(F4_GENTIME, start=start, end=end, required=("bit_depth",))
    assert log.start == start and list(log.time_s) == [5.0 * step for step in range(13)]
    whole = read_time_log(F4_GENTIME, required=("bit_depth",))
    assert whole.start == datetime.datetime(2016, 10, 4, 11, 16, 45, tzinfo=UTC) and whole.time_s.size == 10000


def test_first_present_mnemonic_wins_and_the_caller_may_choose_another():
    assert DEFAULT_MNEMONICS["hook_load"][:2] == ("HKLD", "HKLD_AVG") and REQUIRED == (
        "hook_load", "block_position", "bit_depth")
    start, end = window(F9_CSV)
    average = read_time_log(F9_GENTIME, start=start, end=end)
    assert average.mnemonics["hook_load"] == "HKLD_AVG" and average.mnemonics["rpm"] == "SURF_RPM"
    peak = read_time_log(F9_GENTIME, mnemonics={"hook_load": "HKLD_MAX"}, start=start, end=end)
    assert peak.mnemonics["hook_load"] == "HKLD_MAX"
    assert (np.abs(peak.channels["hook_load"] - average.channels["hook_load"]) > 1e3).sum() > 100
    tabled = read_time_log(F9_CSV, mnemonics={"hook_load": ("hook_load_max",)})
    assert np.abs(tabled.channels["hook_load"] - peak.channels["hook_load"]).max() <= CSV_HALF_STEP["hook_load"]
    in_cement = read_time_log(F4_CEMENT, required=("hook_load",))
    assert in_cement.mnemonics["hook_load"] == "HKLD" and "bit_depth" not in in_cement.channels


def test_format_is_told_by_content_not_by_suffix(tmp_path):
    template, rows = short_log(F9_GENTIME, 5)
    disguised = write_log(tmp_path, template, rows, name="log.csv")
    assert read_time_log(disguised).mnemonics["hook_load"] == "HKLD_AVG"
    table = tmp_path / "trip.xml"
    table.write_text(F9_CSV.read_text(encoding="utf-8"), encoding="utf-8")
    assert read_time_log(table).time_s.size == 997


# Trajectory, wellbore geometry, tubulars: the shipped files


@pytest.mark.parametrize("well, stations, deepest_md_m, steepest_deg", [
    ("F-4", 87, 3510.0, 55.23), ("F-9", 25, 1206.0, 59.07)])
def test_trajectory_table_and_witsml_agree(well, stations, deepest_md_m, steepest_deg):
    tabled = read_trajectory(VOLVE / well / f"{well}_trajectory.csv")
    recorded = read_trajectory(VOLVE / well / "witsml" / "trajectory" / "1.xml")
    for trajectory in (tabled, recorded):
        assert trajectory.md_m.size == stations and (np.diff(trajectory.md_m) > 0).all()
        assert trajectory.md_m[-1] == pytest.approx(deepest_md_m)
        assert trajectory.inclination_deg.max() == pytest.approx(steepest_deg, abs=0.005)
        assert ((trajectory.azimuth_deg >= 0.0) & (trajectory.azimuth_deg < 360.0)).all()
    assert np.abs(tabled.md_m - recorded.md_m).max() < 0.005
    assert np.abs(tabled.inclination_deg - recorded.inclination_deg).max() < 0.005
    turn = (tabled.azimuth_deg - recorded.azimuth_deg + 180.0) % 360.0 - 180.0
    assert np.abs(turn).max() < 0.005
    assert recorded.source == "1.xml"
