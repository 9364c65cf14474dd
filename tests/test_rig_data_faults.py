"""Mutated rig data and faults for the field readers and the monitor: a cell over the csv
field limit, a NUL, bytes that are not UTF-8, a time or a value out of range, a log of one row,
a chunk of garbage, a file cut short by a crash, a disk that stays full, a page stopped by a
signal.  Each ends cleanly: a reader refuses the file with a message naming the line, a growing
log leaves the line out with a note naming it and goes on, nothing is half written or lost."""
from __future__ import annotations

import csv
import json
import signal
import subprocess
import sys
import time
import types
import urllib.request
from pathlib import Path

import pytest

from hookload.cli import main
from hookload.field.logs import read_time_log
from hookload.field.pulls import block_velocity
from hookload.field.sources import FieldDataError
from hookload.monitor import follow
from hookload.monitor.follow import ChunkFollower, CsvFollower
from hookload.monitor.live import Monitor
from hookload.monitor.record import EVENTS, STATE, Record

ROOT = Path(__file__).resolve().parents[1]
F9_TUBING = ROOT / "scenarios" / "trips" / "F-9_tubing.toml"
F9_LOG = ROOT / "data" / "volve" / "F-9" / "F-9_tripout_20160929T1115.csv"
LINES = F9_LOG.read_text().splitlines(keepends=True)
HEADER, ROWS = LINES[0], LINES[1:]
CUT = "events.jsonl.cut"   # where a resumed monitor sets a cut last line of events.jsonl aside
BAD_AT = 20   # the bad line is line BAD_AT + 2 of the file (after the header and BAD_AT rows)
LONG_CELL = "9" * (csv.field_size_limit() + 1)



def _with_cell(column: int, text: str) -> bytes:
    """Row BAD_AT with its cell ``column`` replaced by ``text``."""
    cells = ROWS[BAD_AT].rstrip("\n").split(",")
    cells[column] = text
    return (",".join(cells) + "\n").encode()


# A mutation of row BAD_AT: (name, the bytes that replace it, a part of the note that names it)
MUTATIONS = [
    ("a cell over the csv field limit", _with_cell(6, LONG_CELL), "field limit"),
    ("a NUL in a number", _with_cell(3, "\0" + ROWS[BAD_AT].split(",")[3]), "not a finite number"),
    ("bytes that are not UTF-8", b"\xff\xfe\x00\x01garbage,\x9c\n", "not UTF-8"),
    ("a time whose UTC is past year 9999", _with_cell(1, "9999-12-31T23:59:59-05:00"), "ISO 8601"),
    ("a value beyond a float in SI units", _with_cell(2, "1e306"), "beyond the range"),
]


def _mutated(folder: Path, bad: bytes, rows: int = 200) -> Path:
    path = folder / "log.csv"
    path.write_bytes(HEADER.encode() + "".join(ROWS[:BAD_AT]).encode() + bad + "".join(ROWS[BAD_AT + 1:rows]).encode())
    return path


@pytest.mark.parametrize("name,bad,said", MUTATIONS, ids=[m[0] for m in MUTATIONS])
def test_a_reader_refuses_a_mutated_line_naming_it(tmp_path, name, bad, said):
    with pytest.raises(FieldDataError) as raised:
        read_time_log(_mutated(tmp_path, bad))
    message = str(raised.value)
    assert f"line {BAD_AT + 2}" in message and said in message, message


@pytest.mark.parametrize("name,bad,said", MUTATIONS, ids=[m[0] for m in MUTATIONS])
def test_a_growing_log_leaves_a_mutated_line_out_naming_it_and_reads_on(tmp_path, name, bad, said):
    path = _mutated(tmp_path, bad)
    follower = CsvFollower(path)
    rows, notes = 0, []
    while True:
        arrived = follower.look()
        rows += sum(part.time_s.size for part in arrived.rows)
        notes += arrived.notes
        if not arrived.rows and not arrived.notes:
            break
    assert rows == 199
    assert len(notes) == 1 and f"line {BAD_AT + 2}" in notes[0] and said in notes[0], notes
    with path.open("ab") as handle:   # and the log goes on growing
        handle.write("".join(ROWS[200:210]).encode())
    assert sum(part.time_s.size for part in follower.look().rows) == 10


def test_a_monitor_fed_garbage_lines_forecasts_the_same_pulls(tmp_path):
    clean, dirty = tmp_path / "clean.csv", tmp_path / "dirty.csv"
    clean.write_text(HEADER + "".join(ROWS[:1200]))
    garbage = [mutation[1] for mutation in MUTATIONS]
    body = b"".join(row.encode() + (garbage[i // 100 % len(garbage)] if i % 100 == 50 else b"")
                    for i, row in enumerate(ROWS[:1200]))
    dirty.write_bytes(HEADER.encode() + body)
    monitors = []
    for path in (clean, dirty):
        monitor, events = Monitor(F9_TUBING, path), []
        while True:
            before = monitor.rows_read
            events += monitor.look()
            if monitor.rows_read == before:
                break
        monitors.append((monitor, events))
    (calm, _), (fed, events) = monitors
    assert fed.rows_read == calm.rows_read == 1200
    assert len(fed.forecaster.forecasts) == len(calm.forecaster.forecasts) > 3
    assert [f.predicted_N for f in fed.forecaster.forecasts] == [f.predicted_N for f in calm.forecaster.forecasts]
    left_out = [e.message for e in events if e.kind == "note" and "left out" in e.message]
    assert len(left_out) >= 1 and "line 53" in left_out[0], left_out


def test_a_log_of_one_row_has_no_block_velocity_to_fail_on():
    log = read_time_log(F9_LOG, end=None)
    one = types.SimpleNamespace(log=types.SimpleNamespace(time_s=log.time_s[:1],
                                                          channels={"block_position": log.channels["block_position"][:1]}))
    assert block_velocity(one).tolist() == [0.0]


def test_a_calibration_of_a_one_row_or_over_long_log_exits_2_writing_nothing(tmp_path, capsys):
    for name, text in (("one", HEADER + ROWS[0]), ("long", HEADER + ROWS[0] + ROWS[1].replace(",", "," + LONG_CELL, 1))):
        log, out = tmp_path / f"{name}.csv", tmp_path / f"out_{name}"
        log.write_text(text)
        assert main(["calibrate", str(F9_TUBING), "--log", str(log), "--out", str(out), "--no-progress"]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and "Traceback" not in err, err
        assert not out.exists()


def _chunk(rows: list[str]) -> str:
    names = [name.strip() for name in HEADER.strip().split(",")]
    columns = [names.index("datetime"), *(next(i for i, n in enumerate(names) if n.startswith(channel))
                                         for channel in ("hook_load", "block_position", "bit_depth"))]
    data = "".join("<data>" + ",".join(row.strip().split(",")[i] for i in columns) + "</data>" for row in rows)
    return ('<?xml version="1.0"?><logs xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1">'
            '<log><indexType>date time</indexType><indexCurve>TIME</indexCurve>'
            '<logData><mnemonicList>TIME,HKLD,BLOCKCOMP,BITDEP</mnemonicList><unitList>s,kN,m,m</unitList>'
            f'{data}</logData></log></logs>')


def test_witsml_chunks_of_garbage_are_left_out_naming_them_and_the_next_read(tmp_path, monkeypatch):
    monkeypatch.setattr(follow, "CHUNK_SETTLE_S", 0.0)
    (tmp_path / "0001.xml").write_text(_chunk(ROWS[:50]))
    (tmp_path / "0002.xml").write_bytes(b"\xff\xfe\x00<logs>\x00\x01")
    (tmp_path / "0003.xml").write_text(_chunk(ROWS[50:60]).replace(ROWS[55].split(",")[1], "\0", 1))
    (tmp_path / "0004.xml").write_text(_chunk(ROWS[60:100]).replace("<data>", "<data>" + LONG_CELL, 1))
    (tmp_path / "0005.xml").write_text(_chunk(ROWS[100:110]).replace(ROWS[105].split(",")[1], "garbage", 1))
    (tmp_path / "0006.xml").write_text(_chunk(ROWS[110:150]))
    arrived = ChunkFollower(tmp_path, {"hook_load": "HKLD", "block_position": "BLOCKCOMP",
                                       "bit_depth": "BITDEP"}).look()
    assert sum(part.time_s.size for part in arrived.rows) == 90
    notes = arrived.notes
    assert [note.split(":")[0] for note in notes] == [f"chunk 000{n}.xml left out" for n in (2, 3, 4, 5)], notes
    assert "not UTF-8" in notes[0] and "not well-formed" in notes[1], notes
    assert "<data> row 1" in notes[2] and "<data> row 6" in notes[3], notes


def _drained(monitor: Monitor) -> list:
    events = []
    while True:
        before = monitor.rows_read
        events += monitor.look()
        if monitor.rows_read == before:
            return events


def test_a_resumed_monitor_sets_a_cut_last_line_aside_and_loses_no_event(tmp_path):
    log, out = tmp_path / "log.csv", tmp_path / "out"
    log.write_text(HEADER + "".join(ROWS[:1500]))
    first, writes = Monitor(F9_TUBING, log), Record(out, F9_TUBING)
    writes.add(_drained(first))
    writes.flush(first)
    whole = (out / EVENTS).read_bytes()
    cut = whole[:-1].rfind(b"\n") + 1 + 40   # the last event cut 40 bytes in, as a crash leaves it
    (out / EVENTS).write_bytes(whole[:cut])
    with log.open("a") as handle:
        handle.write("".join(ROWS[1500:]))
    again = Record(out, F9_TUBING)
    second = Monitor(F9_TUBING, log, settings=again.settings)
    again.add(_drained(second))
    again.flush(second)
    lines = (out / EVENTS).read_text().splitlines()
    events = [json.loads(line) for line in lines]   # every line parses
    ids = [event["id"] for event in events]
    assert len(ids) == len(set(ids))
    assert [i for i in ids if i.startswith("pull-")] == [f"pull-{n}" for n in range(1, 12)]
    assert (out / CUT).read_bytes() == whole[cut - 40:cut] + b"\n"
    assert any(CUT in event["message"] and "cut short" in event["message"] for event in events)
    assert json.loads((out / STATE).read_text())["rows_read"] == second.rows_read == len(ROWS)


def test_monitor_json_says_the_rows_read_after_every_look(tmp_path):
    log, out = tmp_path / "log.csv", tmp_path / "out"
    log.write_text(HEADER + "".join(ROWS[:100]))
    monitor, writes = Monitor(F9_TUBING, log), Record(out, F9_TUBING)
    for stop in (100, 110, 125):
        with log.open("a") as handle:
            handle.write("".join(ROWS[monitor.rows_read:stop]) if stop > 100 else "")
        writes.add(monitor.look())
        writes.flush(monitor)
        assert json.loads((out / STATE).read_text())["rows_read"] == stop


@pytest.mark.parametrize("what", ["missing", "/dev/zero", "empty folder", "no bit_depth", "header only"])
def test_a_monitor_of_a_log_it_cannot_read_exits_2_writing_nothing(tmp_path, capsys, what):
    log = tmp_path / "log.csv"
    if what == "/dev/zero":
        log.symlink_to("/dev/zero")
    elif what == "empty folder":
        log = tmp_path / "chunks"
        log.mkdir()
    elif what == "no bit_depth":
        names = HEADER.strip().split(",")
        keep = [i for i, name in enumerate(names) if not name.startswith("bit_depth")]
        log.write_text("".join(",".join(line.strip().split(",")[i] for i in keep) + "\n" for line in LINES[:100]))
    elif what == "header only":
        log.write_text(HEADER)
    out = tmp_path / "out"
    assert main(["monitor", str(F9_TUBING), "--log", str(log), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


def test_a_monitor_with_sigint_ignored_stops_following_when_its_page_stops(tmp_path):
    log = tmp_path / "log.csv"
    log.write_text(HEADER + "".join(ROWS[:300]))
    monitor = subprocess.Popen(
        [str(Path(sys.executable).parent / "hookload"), "monitor", str(F9_TUBING), "--log", str(log), "--follow", "--port", "0",
         "--out", str(tmp_path / "out"), "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))   # as a background job of a script
    try:
        url = next(line.split()[1] for line in monitor.stdout if line.startswith("page: "))
        while True:   # the page serves (its signal handlers are in place)
            try:
                with urllib.request.urlopen(url + "state", timeout=5):
                    break
            except OSError:
                assert monitor.poll() is None, monitor.stderr.read()
                time.sleep(0.1)
        monitor.send_signal(signal.SIGINT)
        assert monitor.wait(timeout=60) == 0
    finally:
        if monitor.poll() is None:
            monitor.kill()
            monitor.wait()
