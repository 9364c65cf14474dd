"""The live monitor on the shipped trips fed a few rows at a time, as a rig's logger delivers
them: a stroke in progress is judged as the finished stroke will be (its ends read as the
strokes so far read theirs, a pull for an overpull and weight lost, a lowering stroke for a
set-down), and a bit depth the model cannot take (the string's lower sections not all in the
hole, a register's glitch beyond the well) leaves the monitor following."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from hookload.cli import main
from hookload.field.trip import load_trip, trip_table
from hookload.monitor.live import Monitor

ROOT = Path(__file__).resolve().parents[1]
TRIPS = ROOT / "scenarios" / "trips"
JUDGED = ("overpull", "slack_off")


def _rows(trip_path: Path) -> tuple[str, list[str]]:
    """The header and rows of the trip file's log."""
    lines = (trip_path.parent / trip_table(trip_path)["log"]["file"]).read_text().splitlines(keepends=True)
    return lines[0], lines[1:]


def _follow(tmp_path: Path, trip_path: Path, header: str, rows: list[str], step: int = 2) -> tuple[Monitor, list]:
    """The monitor of ``trip_path`` following ``rows`` written ``step`` at a time; its events."""
    log = tmp_path / f"{trip_path.stem}_live.csv"
    log.write_text(header)
    monitor = Monitor(trip_path, log)
    events = []
    for first in range(0, len(rows), step):
        with log.open("a") as handle:
            handle.write("".join(rows[first:first + step]))
        events += monitor.look()
    return monitor, events


def _alarms(events: list, *names: str) -> list:
    return [e for e in events if e.kind == "alarm" and e.details["alarm"] in names]


def test_a_string_run_in_over_a_long_tubing_draws_its_broomstick_where_the_model_has_a_string(tmp_path):
    """F-4_tripin runs drill pipe in over 2054 m of tubing from 2054 m: three strokes above the
    shallowest bit depth would put the drill pipe's length below zero, which the steady model
    refuses (the monitor stopped there); the curves now begin at the shallowest stroke where three
    strokes above it would leave less than a joint of drill pipe."""
    trip = TRIPS / "F-4_tripin.toml"
    monitor, events = _follow(tmp_path, trip, *_rows(trip), step=6)
    below = load_trip(trip).lower_sections_m
    assert len(monitor.forecaster.forecasts) >= 10
    depths = np.array(monitor.curves["depths_m"])
    assert below < depths.min() <= min(p.bit_depth_start_m for p in monitor.pulls)
    assert not _alarms(events, "overpull")   # lowering strokes are judged for a set-down only


def test_a_restriction_named_that_a_later_stroke_reads_otherwise_is_said_so(tmp_path):
    """F-4_tripin with breakouts added at the second moving sample of strokes 12 and 13 (140 and
    150 kN under the log: their rests, 90 and 100 s, are alike, so they name a gel at half
    confidence) and of stroke 14 (250 kN after a shorter rest, 70 s: the breakouts fall with the
    rest, which the offline diagnosis of the whole trip reads as undecided): the alarm stays, and a
    note says the diagnosis now reads undecided, with its evidence.  The log as it is names
    nothing: its strokes' first samples, which follow the string in the slips, read low as the
    slips let go of it, not as a gel."""
    trip = TRIPS / "F-4_tripin.toml"
    header, rows = _rows(trip)
    (tmp_path / "clean").mkdir()
    _, events = _follow(tmp_path / "clean", trip, header, rows, step=6)
    assert not _alarms(events, "restriction")
    column = header.strip().split(",").index("hook_load_kN")
    for index, kN in ((426, 140.0), (446, 150.0), (463, 250.0)):   # the strokes' second moving samples
        cells = rows[index].rstrip("\n").split(",")
        cells[column] = repr(float(cells[column]) - kN)
        rows[index] = ",".join(cells) + "\n"
    _, events = _follow(tmp_path, trip, header, rows, step=6)
    assert [(e.details["kind"], e.details["strokes"]) for e in _alarms(events, "restriction")] == \
        [("sticking", [12, 13])]
    revised = [e for e in events if e.kind == "note" and e.id.startswith("revised-")]
    assert [(e.details["named"], e.details["kind"], e.details["strokes"]) for e in revised] == \
        [("sticking", "undecided", [12, 13, 14])]


def test_a_bit_depth_above_the_lower_sections_gives_no_next_pull_and_the_monitor_goes_on(tmp_path):
    """F-9's register reads 11.18 m from 21:49 on, shallower than its 12 m junk mill and BHA: no
    next pull is forecast there (the model has no string), and every pull before was."""
    trip = TRIPS / "F-9.toml"
    header, rows = _rows(trip)
    monitor, _ = _follow(tmp_path, trip, header, rows, step=20)
    assert load_trip(trip).log.channels["bit_depth"][-1] < load_trip(trip).lower_sections_m
    assert monitor.next_pull is None
    assert len(monitor.forecaster.forecasts) == 7


def test_a_glitch_of_the_depth_register_is_an_alarm_not_the_monitors_end(tmp_path):
    """A bit depth of 99999 m in three rows with the string in the slips, one inside the set-up's
    first 30 min: each raises a range alarm, cleared when the register reads within the well
    again; the monitor follows to the end and forecasts the pulls the clean log gives, to the
    last bit (offline such a log is refused: the well does not reach 99999 m)."""
    trip = TRIPS / "F-9_tubing.toml"
    header, rows = _rows(trip)
    column = header.strip().split(",").index("bit_depth_m")
    glitched = list(rows)
    for index in (300, 1100, 1450):
        cells = glitched[index].rstrip("\n").split(",")
        cells[column] = "99999"
        glitched[index] = ",".join(cells) + "\n"
    monitor, events = _follow(tmp_path, trip, header, glitched, step=40)
    (tmp_path / "clean").mkdir()
    clean, _ = _follow(tmp_path / "clean", trip, header, rows, step=40)
    ranges = _alarms(events, "range:bit_depth")
    assert [e.details["value_m"] for e in ranges] == [99999.0] * 3
    cleared = [e for e in events if e.kind == "cleared" and e.details["alarm"] == "range:bit_depth"]
    assert len(cleared) == 3
    assert "range:bit_depth" not in monitor.active
    assert len(clean.forecaster.forecasts) == 11
    assert [(f.pull.number, f.predicted_N, f.measured_N) for f in monitor.forecaster.forecasts] == \
        [(f.pull.number, f.predicted_N, f.measured_N) for f in clean.forecaster.forecasts]


def test_a_pull_in_progress_reads_its_last_sample_as_a_stroke_end_once_the_block_has_stopped(tmp_path):
    """F-4's pull 26, fed a row at a time: its last moving sample reads 66 kN under the steady
    model (the block stopping within the interval), which read as an ordinary sample moved the
    band's offset down and raised an overpull on its first sample that the finished pull (its
    ends read as the strokes so far read theirs) does not raise.  The log as it is: no alarm on a
    pull in progress, as none on a finished one."""
    trip = TRIPS / "F-4.toml"
    header, rows = _rows(trip)
    log = tmp_path / "live.csv"
    log.write_text(header)
    monitor = Monitor(trip, log)
    events = []
    cuts = [*range(0, 1190, 170), *range(1190, 1215), *range(1215, len(rows), 300), len(rows)]
    for first, stop in zip(cuts, cuts[1:]):   # pull 26 is rows 1201-1204
        with log.open("a") as handle:
            handle.write("".join(rows[first:stop]))
        events += monitor.look()
    assert len(monitor.forecaster.forecasts) == 41
    assert not _alarms(events, *JUDGED)


def test_weight_lost_while_pulling_is_judged_over_3_m_not_on_one_samples_dip(tmp_path):
    """F-9_tubing (3 s log, 3 m of travel in about 7 samples) fed two rows at a time: its pull 4
    has one sample 62 kN under the rest as the block jerks, which raised a weight-lost alarm;
    weight lost stays lost, so a pull's slack-off is judged over 3 m of travel or more.  An
    injected loss of 80 kN over 10 samples of pull 2 is caught; the same over one sample, which
    the one-sample rule caught at its limit of about 68 kN, is not."""
    trip = TRIPS / "F-9_tubing.toml"
    header, rows = _rows(trip)
    column = header.strip().split(",").index("hook_load_kN")
    clean, events = _follow(tmp_path, trip, header, rows)
    assert not _alarms(events, *JUDGED)
    pull = next(p for p in clean.pulls if p.number == 2)
    middle = int(pull.steady[pull.steady.size // 3])
    for samples, caught in ((10, True), (1, False)):
        lost = list(rows)
        for index in range(middle, middle + samples):
            cells = lost[index].rstrip("\n").split(",")
            cells[column] = repr(float(cells[column]) - 80.0)
            lost[index] = ",".join(cells) + "\n"
        folder = tmp_path / f"lost{samples}"
        folder.mkdir()
        _, events = _follow(folder, trip, header, lost)
        alarms = _alarms(events, "slack_off")
        assert [e.details["pull"] for e in alarms] == ([2] if caught else []), samples
        assert all(e.details["size_kN"] < 0 for e in alarms)


def test_a_trip_in_is_judged_for_set_downs_and_not_for_overpulls(tmp_path):
    """F-7_tripin, lowering strokes fed two rows at a time: a lowering stroke is judged for weight
    lost (a set-down) as the offline flag judges it, not for an overpull (the reading rising as
    the block stops at the floor raised one on stroke 5), and its verdict never speaks of one; the
    empty block hoisted fast above the set-up's out-of-slips level is no stroke to judge."""
    trip = TRIPS / "F-7_tripin.toml"
    _, events = _follow(tmp_path, trip, *_rows(trip))
    assert not _alarms(events, "overpull")
    lowering = [e for e in events if e.kind == "pull" and e.message.startswith("lowering stroke")]
    assert len(lowering) >= 9 and not any("overpull" in e.details["verdict"] for e in lowering)
    # the one up-stroke is the empty block hoisted at 1.7 m/s, read 762 and 773 kN, above the 760.3 kN
    # out-of-slips level of the set-up minutes: two samples, too few to judge; it used to be forecast as
    # a pull of the string and raise weight lost (198 kN under the pick-up forecast)
    assert not _alarms(events, "slack_off")
    [note] = [e for e in events if e.kind == "note" and e.details.get("pull") == 9]
    assert note.message == "pull 9 left out: 2 sample(s) on the hook while moving (judged from 3)"
    assert not any(e.kind == "pull" and e.details["pull"] == 9 for e in events)


def test_a_log_shorter_than_the_set_up_is_set_up_on_all_of_it_when_it_ends(tmp_path, capsys):
    """F-4_stands' 08:12 window is 22 min of log, shorter than the 30 min the set-up waits for:
    read to its end, the monitor found no pull (it waited for the set-up); now the set-up takes the
    whole log once it has ended, names what it found, and its pull is forecast."""
    out = tmp_path / "monitor"
    window = ROOT / "data" / "volve" / "F-4" / "F-4_tripout_20161005T0812.csv"
    assert main(["monitor", str(TRIPS / "F-4_stands.toml"), "--log", str(window), "--out", str(out)]) == 0
    state = json.loads((out / "monitor.json").read_text())
    assert [item.split("=")[0] for item in state["settings"]] == [
        "pulls.out_of_slips_above_kN", "rig.sheave_efficiency", "rig.travelling_equipment_weight_kN"]
    pulls = (out / "pulls.csv").read_text().splitlines()
    assert len(pulls) == 2 and pulls[1].startswith("1,")
    assert "1 pulls forecast" in capsys.readouterr().out


def test_a_stroke_that_turns_on_the_hook_has_ended_and_the_logs_end_ends_the_last(tmp_path):
    """F-4's window of 2016-10-05 22:05 followed as a later window of the string F-4_stands.toml
    pulls (lowering and pumping kept): its second judged stroke lowers the string and turns on the
    hook into a pull, which hangs on the hook until the log ends.  Fed a few rows at a time, the
    monitor forecasts the lowering stroke once the pull has begun, not only once the string is in
    the slips again (it never is), and the pull when the log ends; its forecasts are then those of
    'hookload forecast' on the same log.  Without the turn ending a stroke, only the first is."""
    trip = TRIPS / "F-4_stands.toml"
    wash = ROOT / "data" / "volve" / "F-4" / "F-4_wash_20161005T2205.csv"
    lines = wash.read_text().splitlines(keepends=True)
    log = tmp_path / "wash_live.csv"
    log.write_text(lines[0])
    kept = ["pulls.lowering=true", "pulls.pumping=true"]
    monitor = Monitor(trip, log, overrides=kept)
    turned_at = None
    for first in range(1, len(lines), 3):
        with log.open("a") as handle:
            handle.write("".join(lines[first:first + 3]))
        monitor.look()
        if turned_at is None and len(monitor.pulls) == 2:
            turned_at = first
    assert [pull.number for pull in monitor.pulls] == [1, 4]
    assert turned_at is not None and turned_at < len(lines) - 20   # long before the log's end
    monitor.close()
    assert [pull.number for pull in monitor.pulls] == [1, 4, 5]
    out = tmp_path / "forecast"
    assert main(["forecast", str(trip), "--log", str(wash), *(f"--set={item}" for item in kept), "--out", str(out),
                 "--no-progress", *(f"--set={item}" for item in monitor.settings)]) == 0
    rows = [line.split(",") for line in (out / "forecast.csv").read_text().splitlines()[1:]]
    predicted = [float(row[4]) for row in rows]
    live = [f.predicted_N / 1e3 for f in monitor.forecaster.forecasts]
    print(f"forecast {predicted} kN, monitor {np.round(live, 2)} kN")
    assert np.allclose(live, predicted, atol=0.01)
