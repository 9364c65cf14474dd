"""Field data readers on the shipped Volve files and on mutated copies of them: the CSV tables and
the WITSML files they came from agree, and bad input is refused with a message naming the file
and the item."""
from __future__ import annotations

import datetime
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from hookload.field.logs import DEFAULT_MNEMONICS, REQUIRED, read_time_log
from hookload.field.sources import FieldDataError
from hookload.field.wellbore import read_trajectory, read_tubulars, read_wellbore_geometry
from hookload.scenarios.units import conversion_factor, unit_from_header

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


def with_unit(template: str, mnemonic: str, unit: str) -> str:
    """A log template with ``mnemonic`` declared in ``unit`` in its unitList and logCurveInfo."""
    units = re.search(r"<unitList>(.*?)</unitList>", template).group(1).split(",")
    units[column_of(template, mnemonic)] = unit
    template = re.sub(r"<unitList>.*?</unitList>", f"<unitList>{','.join(units)}</unitList>", template)
    return re.sub(rf"(<mnemonic>{mnemonic}</mnemonic>\s*<unit>)[^<]*<", rf"\g<1>{unit}<", template)


def refused(call, *fragments: str) -> str:
    with pytest.raises(FieldDataError) as caught:
        call()
    message = str(caught.value)
    assert not re.match(r"^([^:]+): \1:", message), message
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


def test_wellbore_geometry_table_and_witsml_agree():
    for well, kinds in (("F-4", ["riser", "casing", "casing", "open hole"]),
                        ("F-9", ["riser", "riser", "casing", "casing", "open hole"])):
        tabled = read_wellbore_geometry(VOLVE / well / f"{well}_wellbore_geometry.csv")
        recorded = read_wellbore_geometry(VOLVE / well / "witsml" / "wbGeometry" / "1.xml")
        assert [section.kind for section in tabled] == [section.kind for section in recorded] == kinds
        for table_section, witsml_section in zip(tabled, recorded):
            assert table_section.top_md_m == witsml_section.top_md_m
            assert table_section.bottom_md_m == witsml_section.bottom_md_m
            assert table_section.inner_diameter_m == pytest.approx(witsml_section.inner_diameter_m, abs=1e-5)
            if witsml_section.kind == "open hole":
                assert table_section.outer_diameter_m is None and witsml_section.outer_diameter_m is None
            else:
                assert table_section.outer_diameter_m == pytest.approx(witsml_section.outer_diameter_m, abs=1e-5)
        assert all(upper.bottom_md_m == lower.top_md_m for upper, lower in zip(recorded, recorded[1:]))


def test_tubulars_bit_first_from_json_and_witsml():
    tabled = read_tubulars(VOLVE / "F-4" / "F-4_tubulars.json", uid="16VIRG33")
    recorded = read_tubulars(VOLVE / "F-4" / "witsml" / "tubular" / "1.xml")
    assert tabled == recorded
    assert [component.kind for component in recorded] == ["tubing", "drill pipe"]
    tubing, drill_pipe = recorded
    assert (tubing.od_m, tubing.id_m, tubing.length_m) == pytest.approx((0.1778, 0.15748, 2054.0))
    assert (tubing.joint_length_m, tubing.joints_per_stand) == (pytest.approx(11.8), 1)
    assert (drill_pipe.joint_length_m, drill_pipe.joints_per_stand) == (pytest.approx(40.1), 3)
    assert tubing.linear_mass_kg_per_m is None
    trip_string = read_tubulars(VOLVE / "F-4" / "F-4_tubulars.json", uid="15VIRG33")
    assert [(c.kind, c.length_m) for c in trip_string] == [("tubing", 2621.0)]
    assert read_tubulars(VOLVE / "F-4" / "witsml" / "tubular" / "3.xml") == trip_string


@pytest.mark.parametrize("well", ["F-4", "F-9"])
def test_every_tubular_of_the_json_is_its_witsml_file(well):
    table = VOLVE / well / f"{well}_tubulars.json"
    document = json.loads(table.read_text(encoding="utf-8"))
    assert len(document["tubulars"]) >= 2
    for entry in document["tubulars"]:
        tabled = read_tubulars(table, uid=entry["uid"])
        assert tabled == read_tubulars(VOLVE / well / "witsml" / "tubular" / entry["source"].rsplit("/", 1)[1])
        assert [component.kind for component in tabled] == [stated["type"] for stated in entry["components"]]
        for component, stated in zip(tabled, entry["components"]):
            assert component.plain_body_mass_kg_per_m == pytest.approx(stated["plain_body_steel_kg_per_m"], abs=0.005)


def test_tubular_weight_per_length_converted_when_given(tmp_path):
    text = (VOLVE / "F-9" / "witsml" / "tubular" / "1.xml").read_text(encoding="utf-8")
    path = tmp_path / "tubular.xml"
    path.write_text(text.replace("<tensYield", '<wtPerLen uom="lbm/ft">21.9</wtPerLen><tensYield'), encoding="utf-8")
    (drill_pipe,) = read_tubulars(path)
    assert drill_pipe.linear_mass_kg_per_m == pytest.approx(21.9 * 1.48816394, rel=1e-6)
    assert read_tubulars(VOLVE / "F-9" / "witsml" / "tubular" / "1.xml")[0].linear_mass_kg_per_m is None


# Bad input: each refused with the file and the item named


def test_malformed_and_truncated_xml_refused(tmp_path):
    text = F4_GENTIME.read_text(encoding="utf-8")
    truncated = tmp_path / "truncated.xml"
    truncated.write_text(text[: len(text) // 2], encoding="utf-8")
    refused(lambda: read_time_log(truncated), "truncated.xml", "not well-formed XML")
    malformed = tmp_path / "malformed.xml"
    trajectory = (VOLVE / "F-4" / "witsml" / "trajectory" / "1.xml").read_text(encoding="utf-8")
    malformed.write_text(trajectory.replace("</md>", "</mdx>", 1), encoding="utf-8")
    refused(lambda: read_trajectory(malformed), "malformed.xml", "not well-formed XML", "line")


BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE lolz [
 <!ENTITY lol "lol">
 <!ENTITY lol1 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol2 "&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;">
 <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
 <!ENTITY lol4 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
 <!ENTITY lol5 "&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;">
 <!ENTITY lol6 "&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;">
 <!ENTITY lol7 "&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;">
 <!ENTITY lol8 "&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;">
 <!ENTITY lol9 "&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;">
]>
<logs xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1"><log><name>&lol9;</name></log></logs>
"""


def test_xml_bomb_and_external_entity_refused(tmp_path):
    bomb = tmp_path / "bomb.xml"
    bomb.write_text(BILLION_LAUGHS, encoding="utf-8")
    refused(lambda: read_time_log(bomb), "bomb.xml", "refused", "DTD")
    secret = tmp_path / "secret.txt"
    secret.write_text("rig password 1234", encoding="utf-8")
    text = (VOLVE / "F-4" / "witsml" / "wbGeometry" / "1.xml").read_text(encoding="utf-8")
    external = tmp_path / "external.xml"
    external.write_text(text.replace('<?xml version="1.0" encoding="UTF-8"?>',
                                     f'<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE wbGeometrys '
                                     f'[<!ENTITY secret SYSTEM "{secret.as_uri()}">]>', 1)
                        .replace("<name>15/9-F-4</name>", "<name>&secret;</name>"), encoding="utf-8")
    message = refused(lambda: read_wellbore_geometry(external), "external.xml", "refused", "external")
    assert "1234" not in message


def test_wrong_witsml_object_or_version_refused(tmp_path):
    refused(lambda: read_time_log(VOLVE / "F-4" / "witsml" / "trajectory" / "1.xml"),
            "1.xml", "<trajectorys>", "<logs>")
    old = tmp_path / "old.xml"
    old.write_text((VOLVE / "F-9" / "witsml" / "tubular" / "1.xml").read_text(encoding="utf-8")
                   .replace('version="1.4.1.1"', 'version="1.3.1.1"'), encoding="utf-8")
    refused(lambda: read_tubulars(old), "old.xml", "'1.3.1.1'", "1.4.")


def test_missing_required_mnemonic_names_what_the_file_has():
    message = refused(lambda: read_time_log(F4_CEMENT), "CementData_00004.xml", "'BITDEP'", "bit_depth",
                      "HKLD", "BLOCKCOMP")
    assert "CEMTEMPOUT" in message
    refused(lambda: read_time_log(F4_GENTIME), "GenTime2_00008.xml", "'HKLD' or 'HKLD_AVG'", "BITDEP")
    refused(lambda: read_time_log(F9_CSV, mnemonics={"hook_load": "HKLD"}), F9_CSV.name, "'HKLD'",
            "hook_load_kN")
    refused(lambda: read_time_log(F9_CSV, mnemonics={"hookload": "HKLD"}), "'hookload'", "hook_load")
    refused(lambda: read_time_log(F9_GENTIME, mnemonics={"flow_in": "FLOWIN_2"}), "'FLOWIN_2'", "'flow_in'",
            "FLOWIN,")
    assert "flow_in" not in read_time_log(F9_GENTIME, mnemonics={"flow_in": ()}).channels


def test_unknown_or_unfit_unit_refused(tmp_path):
    template, rows = short_log(F9_GENTIME, 5)
    unknown = write_log(tmp_path, with_unit(template, "HKLD_AVG", "klb"), rows)
    refused(lambda: read_time_log(unknown), "log.xml", "'HKLD_AVG'", "'klb'", "not known", "klbf")
    mass = write_log(tmp_path, with_unit(template, "HKLD_AVG", "t"), rows)
    refused(lambda: read_time_log(mass), "log.xml", "'HKLD_AVG'", "'t' (mass)", "a unit of force", "kN")
    clashing = write_log(tmp_path, re.sub(r"(<mnemonic>HKLD_AVG</mnemonic>\s*<unit>)N<", r"\1kN<", template), rows)
    refused(lambda: read_time_log(clashing), "log.xml", "'HKLD_AVG'", "<unitList>", "<logCurveInfo>")
    unfit = tmp_path / "trip.csv"
    unfit.write_text(F4_CSV.read_text(encoding="utf-8").replace("block_position_m", "block_position_kN", 1),
                     encoding="utf-8")
    refused(lambda: read_time_log(unfit), "trip.csv", "'block_position_kN'", "length")
    trajectory = tmp_path / "trajectory.xml"
    trajectory.write_text((VOLVE / "F-9" / "witsml" / "trajectory" / "1.xml").read_text(encoding="utf-8")
                          .replace('<incl uom="rad">', '<incl uom="m">'), encoding="utf-8")
    refused(lambda: read_trajectory(trajectory), "trajectory.xml", "<incl>", "'m' (length)", "plane angle", "dega")


def test_nonmonotonic_time_refused_with_the_row(tmp_path):
    template, rows = short_log(F4_GENTIME, 8)
    swapped = rows[:3] + [rows[4], rows[3]] + rows[5:]
    refused(lambda: read_time_log(write_log(tmp_path, template, swapped), required=("bit_depth",)),
            "log.xml", "<data> row 5", "2016-10-04T11:17:00", "strictly increasing")
    repeated = write_log(tmp_path, template, rows[:4] + [rows[3]] + rows[4:])
    refused(lambda: read_time_log(repeated, required=("bit_depth",)), "<data> row 5")
    lines = F4_CSV.read_text(encoding="utf-8").splitlines(keepends=True)
    table = tmp_path / "trip.csv"
    table.write_text("".join(lines[:6] + [lines[4]] + lines[6:]), encoding="utf-8")
    refused(lambda: read_time_log(table), "trip.csv", "line 7", "strictly increasing")


def test_null_values_read_as_nan_unless_a_required_channel_is_all_null(tmp_path):
    template, rows = short_log(F9_GENTIME, 6)
    hook_load = column_of(template, "HKLD_AVG")
    mutated = [with_value(rows[0], hook_load, "-999.25"), with_value(rows[1], hook_load, ""), *rows[2:]]
    log = read_time_log(write_log(tmp_path, template, mutated))
    assert np.isnan(log.channels["hook_load"][:2]).all() and np.isfinite(log.channels["hook_load"][2:]).all()
    own_null = write_log(tmp_path, template.replace("<nullValue>-999.25</nullValue>", "<nullValue>-1</nullValue>"),
                         [with_value(rows[0], hook_load, "-1"), *rows[1:]])
    assert np.isnan(read_time_log(own_null).channels["hook_load"][0])
    all_null = [with_value(row, hook_load, "-999.25") for row in rows]
    refused(lambda: read_time_log(write_log(tmp_path, template, all_null)), "log.xml", "'HKLD_AVG'",
            "hook_load", "missing")
    unused_null = [with_value(row, column_of(template, "SURF_RPM"), "") for row in rows]
    assert np.isnan(read_time_log(write_log(tmp_path, template, unused_null)).channels["rpm"]).all()


def test_non_numeric_values_refused_with_column_and_row(tmp_path):
    lines = F4_CSV.read_text(encoding="utf-8").splitlines(keepends=True)
    lines[4] = lines[4].replace(",661.96,", ",66l.96,", 1)
    table = tmp_path / "trip.csv"
    table.write_text("".join(lines), encoding="utf-8")
    refused(lambda: read_time_log(table), "trip.csv", "column 'hook_load_kN'", "line 5", "'66l.96'", "not a finite number")
    template, rows = short_log(F9_GENTIME, 4)
    mutated = rows[:2] + [with_value(rows[2], column_of(template, "BITDEP"), "n/a")] + rows[3:]
    refused(lambda: read_time_log(write_log(tmp_path, template, mutated)), "mnemonic 'BITDEP'",
            "<data> row 3", "'n/a'")
    short_row = write_log(tmp_path, template, rows[:1] + [rows[1].rsplit(",", 1)[0]] + rows[2:])
    refused(lambda: read_time_log(short_row), "<data> row 2", "values for")
    bad_time = write_log(tmp_path, template, rows[:1] + [rows[1].replace("2016-09-29T", "2016-09-29 ")
                                                         .replace(".000Z", "")] + rows[2:])
    refused(lambda: read_time_log(bad_time), "<data> row 2", "UTC offset")


def test_window_without_rows_or_without_time_zone_refused():
    start = datetime.datetime(2016, 10, 6, tzinfo=UTC)
    refused(lambda: read_time_log(F4_CSV, start=start), F4_CSV.name, "no row", "2016-10-04T17:25:00")
    with pytest.raises(ValueError, match="time zone"):
        read_time_log(F4_CSV, start=datetime.datetime(2016, 10, 4, 18))


def test_bad_trajectory_geometry_and_tubulars_refused(tmp_path):
    lines = (VOLVE / "F-4" / "F-4_trajectory.csv").read_text(encoding="utf-8").splitlines(keepends=True)
    shallower = tmp_path / "trajectory.csv"
    shallower.write_text("".join(lines[:4] + [lines[2]] + lines[4:]), encoding="utf-8")
    refused(lambda: read_trajectory(shallower), "trajectory.csv", "line 5", "increasing measured depth")
    geometry = tmp_path / "geometry.csv"
    geometry.write_text((VOLVE / "F-4" / "F-4_wellbore_geometry.csv").read_text(encoding="utf-8")
                        .replace("open hole,", "open-hole,"), encoding="utf-8")
    refused(lambda: read_wellbore_geometry(geometry), "geometry.csv", "line 5", "'open-hole'", "open hole")
    no_id = tmp_path / "wbGeometry.xml"
    no_id.write_text(re.sub(r"<idSection uom=\"m\">0\.17780*26</idSection>", "",
                            (VOLVE / "F-4" / "witsml" / "wbGeometry" / "1.xml").read_text(encoding="utf-8")),
                     encoding="utf-8")
    refused(lambda: read_wellbore_geometry(no_id), "wbGeometry.xml", "uid '19VIRG33'", "<idSection>")
    refused(lambda: read_tubulars(VOLVE / "F-4" / "F-4_tubulars.json"), "F-4_tubulars.json", "16VIRG33",
            "15VIRG33", "uid")
    refused(lambda: read_tubulars(VOLVE / "F-4" / "witsml" / "tubular" / "1.xml", uid="15VIRG33"),
            "1.xml", "16VIRG33")
    twice = tmp_path / "tubular.xml"
    twice.write_text((VOLVE / "F-4" / "witsml" / "tubular" / "1.xml").read_text(encoding="utf-8")
                     .replace("<sequence>2</sequence>", "<sequence>1</sequence>"), encoding="utf-8")
    refused(lambda: read_tubulars(twice), "tubular.xml", "[1, 1]", "1 = bottom")
    document = json.loads((VOLVE / "F-9" / "F-9_tubulars.json").read_text(encoding="utf-8"))
    document["tubulars"][0]["components"][0]["od_m"] = "5.5in"
    broken = tmp_path / "tubulars.json"
    broken.write_text(json.dumps(document), encoding="utf-8")
    refused(lambda: read_tubulars(broken, uid="12VIRG33"), "tubulars.json", "component 1", "'od_m'", "'5.5in'")
    broken.write_text("{\"tubulars\": [", encoding="utf-8")
    refused(lambda: read_tubulars(broken), "tubulars.json", "not valid JSON")


def test_missing_file_refused(tmp_path):
    refused(lambda: read_time_log(tmp_path / "absent.xml"), "absent.xml", "cannot be read")


def test_witsml_units_converted_feet_and_degrees(tmp_path):
    original = VOLVE / "F-9" / "witsml" / "trajectory" / "1.xml"
    text = original.read_text(encoding="utf-8")
    text = re.sub(r'<md uom="m">([^<]+)</md>', lambda m: f'<md uom="ft">{float(m.group(1)) / 0.3048!r}</md>', text)
    text = re.sub(r'<(incl|azi) uom="rad">([^<]+)</\1>',
                  lambda m: f'<{m.group(1)} uom="dega">{math.degrees(float(m.group(2)))!r}</{m.group(1)}>', text)
    converted = tmp_path / "trajectory.xml"
    converted.write_text(text, encoding="utf-8")
    in_feet, in_metres = read_trajectory(converted), read_trajectory(original)
    assert in_feet.md_m == pytest.approx(in_metres.md_m, rel=1e-12)
    assert in_feet.inclination_deg == pytest.approx(in_metres.inclination_deg, rel=1e-12)
    assert in_feet.azimuth_deg == pytest.approx(in_metres.azimuth_deg, rel=1e-12)
    template, rows = short_log(F9_GENTIME, 3)
    hook_load = column_of(template, "HKLD_AVG")
    in_klbf = [with_value(row, hook_load, repr(float(row.split(",")[hook_load]) / 4448.2216152605)) for row in rows]
    log = read_time_log(write_log(tmp_path, with_unit(template, "HKLD_AVG", "klbf"), in_klbf))
    in_newton = read_time_log(write_log(tmp_path, template, rows, name="newton.xml"))
    assert log.channels["hook_load"] == pytest.approx(in_newton.channels["hook_load"], rel=1e-12)


def test_witsml_stations_sorted_by_depth_and_a_repeated_depth_refused(tmp_path):
    original = VOLVE / "F-9" / "witsml" / "trajectory" / "1.xml"
    text = original.read_text(encoding="utf-8")
    stations = re.findall(r"<trajectoryStation .*?</trajectoryStation>", text, flags=re.S)
    body = text[: text.index(stations[0])], text[text.index(stations[-1]) + len(stations[-1]):]
    shuffled = tmp_path / "shuffled.xml"
    shuffled.write_text(body[0] + "".join(reversed(stations)) + body[1], encoding="utf-8")
    assert read_trajectory(shuffled).md_m.tolist() == read_trajectory(original).md_m.tolist()
    repeated = tmp_path / "repeated.xml"
    repeated.write_text(body[0] + "".join(stations + stations[3:4]) + body[1], encoding="utf-8")
    refused(lambda: read_trajectory(repeated), "repeated.xml", "the station at md", "increasing measured depth")


def test_units_rigs_report_in():
    assert conversion_factor("kkgf", "N") == pytest.approx(9806.65)
    assert conversion_factor("klbf", "kN") == pytest.approx(4.4482216152605)
    assert conversion_factor("rpm", "c/s") == pytest.approx(1.0 / 60.0)
    assert conversion_factor("deg", "rad") == pytest.approx(math.pi / 180.0)
    assert conversion_factor("gpm", "L/min") == pytest.approx(3.785411784)
    assert conversion_factor("lbm/ft", "kg/m") == pytest.approx(1.48816394)
    assert conversion_factor("Lpm", "m3/s") == conversion_factor("L/min", "m3/s")
    assert [unit_from_header(header) for header in ("flow_in_Lpm", "incl_deg", "wtPerLen_kg_per_m", "rpm")] == [
        "Lpm", "deg", "kg/m", None]


def test_csv_elapsed_time_must_agree_with_its_datetime(tmp_path):
    lines = F4_CSV.read_text(encoding="utf-8").splitlines(keepends=True)
    table = tmp_path / "trip.csv"
    table.write_text("".join(lines[:3] + [lines[3].replace("20,", "21,", 1)] + lines[4:]), encoding="utf-8")
    refused(lambda: read_time_log(table), "trip.csv", "line 4", "time_s 21.0", "2016-10-04T17:25:20")
    table.write_text("".join(line.split(",", 2)[0] + "," + line.split(",", 2)[2] for line in lines), encoding="utf-8")
    refused(lambda: read_time_log(table), "trip.csv", "'datetime'", "hook_load_kN")


def test_witsml_namespace_prefixed_or_absent_read_alike_and_another_refused(tmp_path):
    original = VOLVE / "F-9" / "witsml" / "wbGeometry" / "1.xml"
    text = original.read_text(encoding="utf-8")
    prefixed = tmp_path / "prefixed.xml"
    prefixed.write_text(re.sub(r"<(/?)(\w)", r"<\1w:\2", text).replace('xmlns="', 'xmlns:w="'), encoding="utf-8")
    plain = tmp_path / "plain.xml"
    plain.write_text(text.replace(' xmlns="http://www.witsml.org/schemas/1series"', ""), encoding="utf-8")
    expected = read_wellbore_geometry(original)
    assert read_wellbore_geometry(prefixed) == expected and read_wellbore_geometry(plain) == expected
    other = tmp_path / "other.xml"
    other.write_text(text.replace("http://www.witsml.org/schemas/1series", "http://www.energistics.org/energyml"),
                     encoding="utf-8")
    refused(lambda: read_wellbore_geometry(other), "other.xml", "energyml", "1series")
