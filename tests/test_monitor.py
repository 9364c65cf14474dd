"""The live trip monitor (hookload.monitor) fed a recorded trip a little at a time: its forecasts
are the offline forecaster's numbers, an injected overpull raises an alarm within 2 s of the
row that shows it, and a log that misbehaves (truncated, rewritten, rows late or twice, a
half-written line, a chunk that is not XML, a gap, a dropout, a frozen channel, a stall, a full
disk) is said and survived without losing an alarm; a monitor started again resumes."""
from __future__ import annotations

import datetime
import errno
import json
import time
import types
from pathlib import Path

import numpy as np
import pytest

from hookload.cli import main
from hookload.field.drawworks import at_rest_in_slips
from hookload.field.forecast import one_pull_ahead, prepare
from hookload.field.pulls import find_pulls
from hookload.field.trip import load_trip
from hookload.monitor import follow, live, record
from hookload.monitor.feed import Feed
from hookload.monitor.live import Monitor, MonitorError
from hookload.monitor.record import EVENTS, Record

ROOT = Path(__file__).resolve().parents[1]
TRIPS = ROOT / "scenarios" / "trips"
F9_TUBING = TRIPS / "F-9_tubing.toml"
F9_LOG = ROOT / "data" / "volve" / "F-9" / "F-9_tripout_20160929T1115.csv"


def _rows(path: Path = F9_LOG) -> tuple[str, list[str]]:
    lines = path.read_text().splitlines(keepends=True)
    return lines[0], lines[1:]


def _monitor(tmp_path: Path, header: str, rows: list[str], **options) -> tuple[Monitor, Path]:
    log = tmp_path / "growing.csv"
    log.write_text(header + "".join(rows))
    return Monitor(F9_TUBING, log, **options), log


def _drain(monitor: Monitor) -> list:
    """Look until a look brings no row; the events of every look."""
    events = []
    while True:
        before = len(monitor.live)
        events += monitor.look()
        if len(monitor.live) == before:
            return events


def _offline(settings: list[str]):
    trip = load_trip(F9_TUBING, settings)
    pulls, slips = find_pulls(trip)
    priors = [load_trip(path) for path in trip.priors]
    prior_data = [prepare(p, *find_pulls(p)) for p in priors]
    return one_pull_ahead(prepare(trip, pulls, slips), prior_data)


def _same(live_forecasts, offline) -> bool:
    return len(live_forecasts) == len(offline) and all(
        (a.pull.number, a.pull.start, a.pull.end) == (b.pull.number, b.pull.start, b.pull.end)
        and np.array_equal(a.pull.steady, b.pull.steady) for a, b in zip(live_forecasts, offline)) and all(
        a.predicted_N == b.predicted_N and a.sigma_N == b.sigma_N and a.measured_N == b.measured_N
        and a.overpull_N == b.overpull_N and a.flag_limit_N == b.flag_limit_N
        and np.array_equal(a.fit.values, b.fit.values) for a, b in zip(live_forecasts, offline))


@pytest.fixture(scope="module")
def grown(tmp_path_factory):
    """F-9_tubing's log written in pieces of uneven size that cut lines in two."""
    folder = tmp_path_factory.mktemp("grown")
    header, rows = _rows()
    text = "".join(rows).encode()
    log = folder / "growing.csv"
    log.write_text(header)
    monitor = Monitor(F9_TUBING, log)
    generator = np.random.default_rng(7)
    events, at = [], 0
    while at < len(text):
        size = int(generator.integers(50, 4000))
        with log.open("ab") as handle:
            handle.write(text[at:at + size])
        at += size
        events += monitor.look()
    events += monitor.look()
    return monitor, events


def test_forecasts_made_live_equal_the_offline_forecast_with_the_set_up_it_found(grown):
    monitor, events = grown
    assert monitor.settings and monitor.settings[0].startswith("rig.sheave_efficiency=")
    offline = _offline(monitor.settings)
    assert len(offline) == 11
    assert _same(monitor.forecaster.forecasts, offline)
    assert [e.id for e in events if e.kind == "pull"] == [f"pull-{f.pull.number}" for f in offline]
    # the comparison can fail: another efficiency gives other forecasts
    other = _offline([f"rig.sheave_efficiency={float(monitor.settings[0].split('=')[1]) - 1e-3!r}"])
    assert not _same(monitor.forecaster.forecasts, other)


def test_the_live_friction_trend_is_the_one_hookload_diagnose_finds_on_the_pulls_so_far(grown):
    """After the last pull the monitor's trend is friction_trend's on the offline forecast with the
    same set-up, to the last bit; after each pull it was the trend of the pulls so far."""
    from hookload.field.friction_trend import friction_trend

    monitor, _ = grown
    trip = load_trip(F9_TUBING, monitor.settings)
    data = prepare(trip, *find_pulls(trip))
    offline = friction_trend(data, one_pull_ahead(data, []))
    live = monitor.friction()
    assert [(p["pull"], p["factor"], p["sd"]) for p in live["pulls"]] == [(p.number, p.factor, p.sd)
                                                                          for p in offline.pulls]
    assert (live["baseline_mean"], live["baseline_sd"], live["alarm_pull"]) == (*offline.baseline, offline.alarm)
    assert live["pulls"][0]["time_utc"] == (trip.log.start + datetime.timedelta(
        seconds=data.pulls[0].start_time_s)).isoformat()


def test_the_set_up_uses_the_first_minutes_of_log_however_the_rows_arrive(tmp_path, grown):
    header, rows = _rows()
    monitor, _ = _monitor(tmp_path, header, rows)
    _drain(monitor)
    assert monitor.settings == grown[0].settings


def test_an_injected_overpull_raises_an_alarm_within_2_s_of_its_row_and_the_clean_log_none(tmp_path, grown):
    offline = grown[0].forecaster.forecasts
    target = offline[7]
    trip = load_trip(F9_TUBING)
    block = trip.log.channels["block_position"]
    travel = block[target.pull.steady] - block[max(target.pull.start - 1, 0)]
    depth = target.pull.bit_depth_start_m - float(np.median(travel))
    from hookload.cli.monitor import _injected_rows

    results = {}
    for size_kn in (0.0, 100.0):
        log = tmp_path / f"live{size_kn:g}.csv"
        feed = Feed(F9_LOG, log, 4000.0)
        extra = _injected_rows(F9_TUBING, [], feed, (size_kn * 1e3, depth)) if size_kn else {}
        assert size_kn == 0.0 or extra
        feed.add_to_hook_load(extra)
        monitor = Monitor(F9_TUBING, log)
        feed.start()
        alarms = []
        while not feed.done.is_set() or monitor.look():
            for event in monitor.look():
                if event.kind == "alarm" and event.details.get("alarm") == "overpull":
                    alarms.append((event, time.time()))
            time.sleep(0.05)
        results[size_kn] = (alarms, feed, extra)
    assert results[0.0][0] == []
    alarms, feed, extra = results[100.0]
    assert [event.details["pull"] for event, _ in alarms] == [target.pull.number]
    first_row = min(extra)
    latency = alarms[0][1] - feed.written[first_row]
    assert latency < 2.0, latency


def test_a_log_truncated_rewritten_and_sent_twice_loses_no_pull(tmp_path, grown):
    header, rows = _rows()
    half = len(rows) // 2
    monitor, log = _monitor(tmp_path, header, rows[:half])
    notes = [e.message for e in _drain(monitor)]
    log.write_text(header + "".join(rows[:100]))        # truncated and written again from the start
    notes += [e.message for e in monitor.look()]
    log.write_text(header + "".join(rows[:half + 10]))  # the old rows again and ten new ones
    notes += [e.message for e in monitor.look()]
    with log.open("a") as handle:
        handle.write("".join(rows[half - 5:half + 10]))  # late rows, sent twice
        handle.write("".join(rows[half + 10:]))
    notes += [e.message for e in _drain(monitor)]
    assert any("was truncated" in note or "was rewritten" in note for note in notes), notes
    assert any("late, or sent twice" in note for note in notes), notes
    assert len(monitor.live) == len(rows)
    assert _same(monitor.forecaster.forecasts, grown[0].forecaster.forecasts)


def test_a_row_that_does_not_read_is_left_out_with_the_reason(tmp_path):
    header, rows = _rows()
    broken = rows[:300] + ["2017-07-09T16:20:00Z,not,a,row\n"] + rows[300:400]
    monitor, _ = _monitor(tmp_path, header, broken)
    notes = [e.message for e in _drain(monitor)]
    assert any("row(s) left out" in note for note in notes), notes
    assert len(monitor.live) == 400


def test_a_gap_of_minutes_is_said(tmp_path):
    header, rows = _rows()
    monitor, _ = _monitor(tmp_path, header, rows[:200] + rows[300:400])
    notes = [e.message for e in _drain(monitor)]
    assert any(note.startswith("gap in the log") for note in notes), notes


def _with_cells(rows: list[str], header: str, index: range, column: str, value: str | None) -> list[str]:
    names = header.strip().split(",")
    at = names.index(column)
    changed = list(rows)
    for i in index:
        cells = changed[i].rstrip("\n").split(",")
        cells[at] = cells[at] if value is None else value
        changed[i] = ",".join(cells) + "\n"
    return changed


def test_a_dropout_and_a_frozen_channel_raise_alarms_that_clear(tmp_path, grown):
    header, rows = _rows()
    pull = grown[0].forecaster.forecasts[8].pull
    load_column = next(name for name in header.strip().split(",") if name.startswith("hook_load"))
    dropped = _with_cells(rows, header, range(pull.start - 1, pull.start + 3), load_column, "")
    monitor, _ = _monitor(tmp_path, header, dropped)
    events = _drain(monitor)
    raised = [e for e in events if e.kind == "alarm" and e.details["alarm"] == "dropout:hook_load"]
    assert len(raised) == 1 and any(e.kind == "cleared" and e.id == f"cleared-{raised[0].id}" for e in events)
    first = rows[pull.start].split(",")[header.strip().split(",").index(load_column)]
    frozen = _with_cells(rows, header, range(pull.start, pull.end + 1), load_column, first)
    (tmp_path / "frozen").mkdir()
    monitor, _ = _monitor(tmp_path / "frozen", header, frozen)
    events = _drain(monitor)
    assert pull.end - pull.start + 1 >= live.FROZEN_ROWS
    assert sum(e.kind == "alarm" and e.details["alarm"] == "frozen:hook_load" for e in events) == 1
    clean, _ = _monitor(tmp_path / "frozen", header, rows)
    assert not [e for e in _drain(clean) if e.kind == "alarm" and e.details["alarm"].startswith(("dropout", "frozen"))]


def test_a_log_that_stops_growing_raises_the_stalled_alarm_and_clears_it(tmp_path):
    header, rows = _rows()
    monitor, log = _monitor(tmp_path, header, rows[:100], stall_s=30.0)
    start = time.time()
    _drain(monitor)
    assert not monitor.look(start + 10.0)
    stalled = monitor.look(start + 31.0)
    assert [e.details["alarm"] for e in stalled] == ["stalled"]
    assert not monitor.look(start + 40.0)   # raised once
    with log.open("a") as handle:
        handle.write(rows[100])
    assert [e.kind for e in monitor.look(start + 41.0) if e.kind == "cleared"] == ["cleared"]


def test_witsml_chunks_are_read_in_order_and_one_that_is_not_xml_is_left_out(tmp_path, monkeypatch):
    monkeypatch.setattr(follow, "CHUNK_SETTLE_S", 0.0)
    header, rows = _rows()
    folder = tmp_path / "chunks"
    folder.mkdir()
    names = [name.strip() for name in header.strip().split(",")]
    mnemonics = {"hook_load": "HKLD", "block_position": "BLOCKCOMP", "bit_depth": "BITDEP"}
    columns = {channel: next(i for i, name in enumerate(names) if name.startswith(channel)) for channel in mnemonics}
    time_column = names.index("datetime")

    def chunk(part: list[str]) -> str:
        data = "".join(f"<data>{cells[time_column]},{cells[columns['hook_load']]},{cells[columns['block_position']]},"
                       f"{cells[columns['bit_depth']]}</data>" for cells in (row.strip().split(",") for row in part))
        return ('<?xml version="1.0"?><logs xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1">'
                '<log><indexType>date time</indexType><indexCurve>TIME</indexCurve>'
                '<logData><mnemonicList>TIME,HKLD,BLOCKCOMP,BITDEP</mnemonicList><unitList>s,kN,m,m</unitList>'
                f'{data}</logData></log></logs>')
    (folder / "0001.xml").write_text(chunk(rows[:150]))
    (folder / "0002.xml").write_text("<logs><log>cut short")
    (folder / "0003.xml").write_text(chunk(rows[150:300]))
    monitor = Monitor(F9_TUBING, folder)
    notes = [e.message for e in _drain(monitor)]
    assert len(monitor.live) == 300
    assert any(note.startswith("chunk 0002.xml left out") for note in notes), notes
    csv_monitor, _ = _monitor(tmp_path, header, rows[:300])
    _drain(csv_monitor)
    for channel in mnemonics:
        assert np.array_equal(monitor.live.time_log().channels[channel], csv_monitor.live.time_log().channels[channel],
                              equal_nan=True)


def test_a_full_disk_holds_the_events_and_says_when_writing_resumed(tmp_path, monkeypatch):
    header, rows = _rows()
    monitor, _ = _monitor(tmp_path, header, rows[:1000])
    out = tmp_path / "out"
    writes = record.Record(out, F9_TUBING)
    events = _drain(monitor)
    assert len(events) > 3
    clock = [1000.0]
    monkeypatch.setattr(record, "time", types.SimpleNamespace(time=lambda: clock[0]))
    real_write = record.os.write

    def full(handle, data):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(record.os, "write", full)
    writes.add(events, wall=1000.0)
    writes.flush(monitor)   # at 1000 s: the disk is full
    clock[0] = 2000.0
    writes.flush(monitor)   # at 2000 s: still full
    assert writes.problem and "No space left on device" in writes.problem
    assert not (out / EVENTS).exists() or (out / EVENTS).read_text() == ""
    monkeypatch.setattr(record.os, "write", real_write)
    clock[0] = 3000.0
    writes.flush(monitor)   # at 3000 s: written
    assert writes.problem is None
    written = [json.loads(line) for line in (out / EVENTS).read_text().splitlines()]
    assert [e["id"] for e in written[:-1]] == [e.id for e in events]
    assert written[-1]["message"].count("cannot be written") == 1
    assert "from 1970-01-01T00:16:40+00:00 to 1970-01-01T00:50:00+00:00" in written[-1]["message"], written[-1]


def test_a_monitor_started_again_on_its_folder_resumes_without_writing_an_event_twice(tmp_path, grown):
    header, rows = _rows()
    out = tmp_path / "out"
    log = tmp_path / "growing.csv"
    log.write_text(header + "".join(rows[:1500]))
    first, writes = Monitor(F9_TUBING, log), Record(out, F9_TUBING)
    writes.add(_drain(first))
    writes.flush(first)
    with log.open("a") as handle:
        handle.write("".join(rows[1500:]))
    again = Record(out, F9_TUBING)
    assert again.resumed and again.settings == first.settings
    second = Monitor(F9_TUBING, log, settings=again.settings)
    again.add(_drain(second))
    again.flush(second)
    ids = [json.loads(line)["id"] for line in (out / EVENTS).read_text().splitlines()]
    assert len(ids) == len(set(ids))
    assert [i for i in ids if i.startswith("pull-")] == [f"pull-{n}" for n in range(1, 12)]
    assert _same(second.forecaster.forecasts, grown[0].forecaster.forecasts)
    with pytest.raises(record.RecordError, match="another trip"):
        Record(out, TRIPS / "F-4.toml")


def test_a_trip_of_several_logs_is_refused_naming_the_key_unless_a_log_takes_their_place(tmp_path):
    """Followed as the file has it, F-7's two windows are not one growing log; a log named with
    --log takes the place of the file's whole log, later window included, and is followed alone."""
    with pytest.raises(MonitorError, match="log.later_windows: a growing log is one file"):
        Monitor(TRIPS / "F-7.toml")
    header, rows = _rows(ROOT / "data" / "volve" / "F-7" / "F-7_tripout_20160729T0503.csv")
    log = tmp_path / "growing.csv"
    log.write_text(header + "".join(rows))
    out = tmp_path / "out"
    assert main(["monitor", str(TRIPS / "F-7.toml"), "--log", str(log), "--out", str(out), "--quiet"]) == 0
    forecast = (out / "pulls.csv").read_text().splitlines()
    print(f"{len(forecast) - 1} pulls of the later window forecast")
    assert len(forecast) - 1 == 5


@pytest.mark.parametrize("arguments, message", [
    (["--host", "0.0.0.0", "--follow"], "the page has no login"),
    (["--host", "rig-01", "--follow"], "accepted an IP address"),
    (["--inject", "100@2300"], "only with --replay-speed"),
])
def test_bad_options_exit_2_with_one_line(tmp_path, capsys, arguments, message):
    assert main(["monitor", str(F9_TUBING), "--out", str(tmp_path / "out"), *arguments]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out" / EVENTS).exists()


@pytest.mark.parametrize("arguments, message", [
    (["--replay-speed", "0"], "accepted a finite number > 0"),
    (["--replay-speed", "nan"], "accepted a finite number > 0"),
    (["--port", "70000"], "accepted a port number"),
])
def test_bad_option_values_are_refused_by_the_parser(tmp_path, capsys, arguments, message):
    with pytest.raises(SystemExit) as stop:
        main(["monitor", str(F9_TUBING), "--out", str(tmp_path / "out"), *arguments])
    assert stop.value.code == 2 and message in capsys.readouterr().err


def test_an_out_folder_of_another_trip_or_a_port_in_use_exit_2(tmp_path, capsys):
    import socket

    out = tmp_path / "out"
    out.mkdir()
    (out / "monitor.json").write_text(json.dumps({"trip": "/elsewhere/other.toml"}))
    assert main(["monitor", str(F9_TUBING), "--out", str(out)]) == 2
    assert "holds the monitor of another trip" in capsys.readouterr().err
    busy = socket.socket()
    busy.bind(("127.0.0.1", 0))
    busy.listen(1)
    try:
        port = str(busy.getsockname()[1])
        assert main(["monitor", str(F9_TUBING), "--out", str(tmp_path / "other"), "--follow", "--port", port]) == 2
        assert "cannot be served" in capsys.readouterr().err
    finally:
        busy.close()


def test_weight_lost_while_pulling_raises_the_slack_off_alarm_and_the_clean_log_none(tmp_path):
    """F-4 (the string 350-600 kN above its out-of-slips level, room for a drop that is not the
    slips), its pull 20 fed a row at a time so that it is judged while it goes on, the rest in
    large pieces: 250 kN lost over 3 m of its travel (a parted string's kind of drop, above the
    slack-off limit of twice the overpull limit) is a slack-off on that pull; the log as it is
    raises no slack-off."""
    from hookload.cli.monitor import _injected_rows

    trip_path, source = TRIPS / "F-4.toml", ROOT / "data" / "volve" / "F-4" / "F-4_tripout_20161004T1725.csv"
    raised = {}
    for lost_kn in (0.0, 250.0):
        feed = Feed(source, tmp_path / "unused.csv", 1.0)
        if lost_kn:
            feed.add_to_hook_load(_injected_rows(trip_path, [], feed, (-lost_kn * 1e3, 2316.0)))
        log = tmp_path / f"live{lost_kn:g}.csv"
        log.write_text(feed.header)
        monitor = Monitor(trip_path, log)
        alarms = []
        cuts = [*range(0, 950, 190), *range(950, 975), *range(975, len(feed.rows), 200), len(feed.rows)]
        for first, stop in zip(cuts, cuts[1:]):   # pull 20 is rows 961-964
            with log.open("a") as handle:
                handle.write("".join(feed.rows[first:stop]))
            alarms += [e for e in monitor.look() if e.kind == "alarm" and e.details["alarm"] == "slack_off"]
        raised[lost_kn] = alarms
    assert raised[0.0] == []
    assert [e.details["pull"] for e in raised[250.0]] == [20]
    assert raised[250.0][0].details["size_kN"] < 0   # below the forecast


def test_the_broomstick_has_both_branches(grown):
    """Each friction curve of the page's broomstick comes pulling and lowering, the lowering one
    below the pulling one at every depth (the sheaves read it lower, friction takes weight off)
    and by more as friction grows."""
    monitor, _ = grown
    curves = monitor.curves["curves"]
    for name in ("friction 0.1", "friction 0.4", "fitted"):
        pulling, lowering = np.array(curves[name]), np.array(curves[f"{name}, lowering"])
        assert np.all(lowering < pulling), name
    spread = {name: float(np.mean(np.array(curves[name]) - np.array(curves[f"{name}, lowering"])))
              for name in ("friction 0.1", "friction 0.4")}
    assert spread["friction 0.4"] > spread["friction 0.1"] > 0.0


def test_a_set_up_whose_log_has_not_rested_the_empty_block_yet_waits_for_it(tmp_path):
    """The travelling equipment is read at rest in the slips (rig.travelling_equipment_weight_kN =
    "from_log"): a log whose first minutes hold no such sample leaves the monitor in its set-up,
    saying why, instead of stopping it; once the log has one the set-up is made."""
    header, rows = _rows()
    still = np.flatnonzero(at_rest_in_slips(load_trip(F9_TUBING, log_file=F9_LOG)))
    moving = [index for index in range(len(rows)) if index not in set(still)][:40]
    monitor, log = _monitor(tmp_path, header, [rows[index] for index in moving], setup_s=30.0)
    _drain(monitor)
    print(monitor.status)
    assert monitor.trip is None and monitor.status.startswith("set-up: ") and "from_log" in monitor.status
    with log.open("a") as handle:   # the log goes on, in time order, through the slips with the block at rest
        handle.write("".join(rows[moving[-1] + 1:moving[-1] + 400]))
    _drain(monitor)
    assert monitor.trip is not None and any(item.startswith("rig.travelling_equipment_weight_kN=")
                                            for item in monitor.settings)
