"""Mutated inputs and faults, each run through ``hookload.cli.main`` in this process: every case
ends in a clean outcome - the exit status it should have, one message line on standard error
naming what was wrong, no traceback and, for bad input, nothing written."""
from __future__ import annotations

import csv
import errno
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from hookload.cli import main
from hookload.paths import display_path

ROOT = Path(__file__).resolve().parents[1]
TEST_01 = ROOT / "scenarios" / "test01_20Hz.toml"
F4 = ROOT / "scenarios" / "trips" / "F-4.toml"
F4_LOG = ROOT / "data" / "volve" / "F-4" / "F-4_tripout_20161004T1725.csv"
F4_GEOMETRY = ROOT / "data" / "volve" / "F-4" / "F-4_wellbore_geometry.csv"
BAD_INPUT = 2
HANG_S = 60   # a case still running after this long has hung (each takes under 2 s here)


def check(**fields) -> str:
    """A --set of the scenario's checks to one check of the hook load with ``fields`` (a field
    given as None is left out)."""
    entries = {"name": "x", "kind": "window_mean", "signal": "hookload.hook_load", "value": 1.0,
               "tolerance": 1.0, **fields}
    text = ", ".join(f"{key} = {value!r}" if not isinstance(value, str) else f'{key} = "{value}"'
                     for key, value in entries.items() if value is not None)
    return f"checks=[{{{text}}}]"


def fifo(folder: Path) -> Path:
    path = folder / "pipe"
    os.mkfifo(path)
    return path


def geometry_with(folder: Path, old: str, new: str) -> str:
    """A --set of the trip's well.geometry to F-4's with ``old`` replaced by ``new``."""
    path = folder / "geometry.csv"
    text = F4_GEOMETRY.read_text()
    assert old in text
    path.write_text(text.replace(old, new))
    return f"well.geometry='{path}'"


# Scenario files: found when the scenario resolves, before anything runs.
SCENARIO_CASES = {
    "check unit that does not exist": (["--set", check(unit="Newtons")],
                                       "checks[0].unit: 'Newtons' is not a unit hookload.hook_load (N) converts to"),
    "check unit of another dimension": (["--set", check(kind="peak_time", unit="kN")],
                                        "checks[0].unit: 'kN' is not a unit a peak_time check's time (s) converts"),
    "empty check window": (["--set", check(window=[3.0, 1.0])], "checks[0].window: [3.0, 1.0] is empty"),
    "step nan": (["--set", "simulation.step_s=nan"], "simulation.step_s: nan is not a finite number"),
    "stop time 1e308": (["--set", "simulation.stop_time_s=1e308"], "simulation.stop_time_s: 1e+308 is above"),
    "steps above the limit": (["--set", "simulation.stop_time_s=1e5", "--set", "simulation.step_s=1e-4"],
                              "steps is above the limit"),
    "seed beyond 32 bits": (["--set", "components.hookload.parameters.seed=2147483648"],
                            "seed: 2147483648 does not fit the FMU's 32-bit Integer"),
    "lines beyond 64 bits": (["--set", "components.hookload.parameters.number_of_lines=9223372036854775807"],
                             "number_of_lines: 9223372036854775807 does not fit"),
    "negative friction": (["--set", "components.hookload.parameters.mu_kinetic_bha=-1"],
                          "mu_kinetic_bha: -1 is out of range"),
    "friction 1e308": (["--set", "components.hookload.parameters.mu_kinetic_bha=1e308"],
                       "mu_kinetic_bha: 1e+308 is out of range; accepted: [0.0, 10.0]"),
    "Young's modulus 1e308": (["--set", "components.hookload.parameters.youngs_modulus=1e308"],
                              "youngs_modulus: 1e+308 is out of range; accepted: [5e-324, 1200000000000.0] Pa"),
    "negative geometry refresh": (["--set", "components.hookload.parameters.geometry_refresh_distance=-0.1"],
                                  "geometry_refresh_distance: -0.1 is out of range; accepted: [0.0, 10.0] m"),
    "unknown key": (["--set", "simulation.no_such=1"], "simulation.no_such: unknown key"),
    "text for a number": (["--set", "components.hookload.parameters.mu_kinetic_bha=abc"],
                          "mu_kinetic_bha: 'abc' has the wrong type"),
    "NUL in a text parameter": (["--set", 'components.hookload.parameters.restrictions="1\\u0000x"'],
                                "restrictions: has a NUL character at position 1"),
    "unknown reference": (["--set", check(reference="nowhere", value=None)], "reference 'nowhere' does not exist"),
}

# Scenario files written wrong.
SCENARIO_FILES = {
    "extends a FIFO": (lambda tmp: f'extends = "{fifo(tmp)}"\n', "is a named pipe (FIFO), not a regular file"),
    "extends /dev/zero": (lambda tmp: 'extends = "/dev/zero"\n', "/dev/zero is a character device"),
    "extends a folder": (lambda tmp: f'extends = "{tmp}"\n', "is a folder, not a regular file"),
    "TOML syntax": (lambda tmp: 'title = "x\n[simulation\n', "TOML syntax error"),
    "extends itself": (lambda tmp: 'extends = "case.toml"\n', "case.toml"),
}

# Sweep arguments: the grid's values are resolved before a cluster starts.
SWEEP_CASES = {
    "grid value text": (["--grid", "mu_kinetic_bha=0.7,abc"], "mu_kinetic_bha: 'abc' has the wrong type"),
    "grid value below range": (["--grid", "seed=1,-3"], "seed: -3 is out of range"),
    "grid key unknown": (["--grid", "mu_kinetic_bhaa=0.7"], "mu_kinetic_bhaa: unknown key"),
    "range reversed": (["--samples", "2", "--range", "mu_kinetic_bha=0.9:0.6"], "--range mu_kinetic_bha=0.9:0.6"),
    "a billion samples": (["--samples", "1000000000", "--range", "mu_kinetic_bha=0.6:0.9"],
                          "1000000000 = 1000000000 variants; accepted: at most 100000"),
    "a 1000 x 1000 grid": (["--grid", "mu_kinetic_bha=" + ",".join(f"{0.5 + i * 1e-4:.4f}" for i in range(1000)),
                            "--grid", "mu_kinetic_pipe=" + ",".join(f"{0.2 + i * 1e-4:.4f}" for i in range(1000))],
                           "1000 x 1000 = 1000000 variants; accepted: at most 100000"),
}

# Numeric options out of their bounds: refused by the parser, nothing written.
OPTION_CASES = {
    "inject 1e300 kN": (["forecast", F4, "--inject", "1e300@2400"], "accepted a size > 0 kN, at most 10000 kN"),
    "inject at 1e9 m": (["forecast", F4, "--inject", "100@1e9"], "a depth > 0 m, at most 20000 m MD"),
    "sweep seed below 0": (["sweep", TEST_01, "--grid", "seed=1", "--seed", "-1"], "is not a whole number >= 0"),
    "sweep of 10^6 workers": (["sweep", TEST_01, "--grid", "seed=1", "--workers", "1000000"],
                              "is not a whole number >= 1 (at most 256)"),
    "monitor poll 1e300 s": (["monitor", F4, "--poll", "1e300"], "accepted a finite number > 0, at most 3600"),
    "monitor replay 1e300 x": (["monitor", F4, "--replay-speed", "1e300"], "at most 1e+06"),
    "monitor stall after inf": (["monitor", F4, "--stall-after", "inf"], "at most 86400"),
    "monitor set-up of 1e9 min": (["monitor", F4, "--setup-minutes", "1e9"], "at most 1440"),
}

# Trip files and what they name: found when the trip loads, before a fit or a replay.
TRIP_CASES = {
    "more pulls than the trip has": (lambda tmp: ["calibrate", "--pulls", "500"],
                                     "--pulls 500: ", "has 41 pulls to fit on; accepted: at most 41"),
    "calibration.pulls beyond the trip": (lambda tmp: ["calibrate", "--set", "calibration.pulls=42"],
                                          "calibration.pulls: 42 pulls, the log has 41"),
    "geometry with a gap": (lambda tmp: ["calibrate", "--set", geometry_with(tmp, "casing,593,", "casing,700,")],
                            "no hole section from 593 to 700 m MD"),
    "geometry below the surface": (lambda tmp: ["replay", "--set", geometry_with(tmp, "riser,0,", "riser,5,")],
                                   "no hole section from 0 to 5 m MD"),
    "21 lines": (lambda tmp: ["calibrate", "--set", "rig.number_of_lines=21"], "rig.number_of_lines: 21 is above"),
    "static ratio nan": (lambda tmp: ["calibrate", "--set", "friction.static_ratio=nan"],
                         "friction.static_ratio: nan is not a finite number"),
    "fluid density nan": (lambda tmp: ["replay", "--set", "well.fluid_density_kg_per_m3=nan"],
                          "well.fluid_density_kg_per_m3: nan is not a finite number"),
    "log a folder": (lambda tmp: ["calibrate", "--log", str(tmp)], "is a folder, not a regular file"),
    "log a FIFO": (lambda tmp: ["replay", "--log", str(fifo(tmp))], "is a named pipe (FIFO), not a regular file"),
    "friction a FIFO": (lambda tmp: ["replay", "--friction", str(fifo(tmp))],
                        "is a named pipe (FIFO), not a regular file"),
    "friction not a calibration": (lambda tmp: ["replay", "--friction", str(F4_GEOMETRY)],
                                   "not a readable calibration file"),
}


WITHOUT_PROGRESS_BAR = ("build", "linearize")   # the commands that have no --no-progress


def log_with(folder: Path, change) -> Path:
    """F-4's log as rows of cells, changed by ``change(rows)`` (header first), as log.csv."""
    with F4_LOG.open(newline="") as handle:
        rows = list(csv.reader(handle))
    path = folder / "log.csv"
    with path.open("w", newline="") as handle:
        csv.writer(handle).writerows(change(rows))
    return path


def with_cell(rows: list[list[str]], column: str, row: int, value: str) -> list[list[str]]:
    rows[row][rows[0].index(column)] = value
    return rows


# Time logs written wrong, given to calibrate with --log.
LOG_CASES = {
    "empty log": (lambda rows: [], "the file is empty"),
    "header only": (lambda rows: rows[:1], "has no rows"),
    "times going back": (lambda rows: [rows[0], rows[2], rows[1], *rows[3:]], "is not after the row before"),
    "text for a hook load": (lambda rows: with_cell(rows, "hook_load_kN", 5, "abc"), "'abc' is not a finite number"),
    "inf for a hook load": (lambda rows: with_cell(rows, "hook_load_kN", 5, "inf"), "'inf' is not a finite number"),
    "a short row": (lambda rows: [*rows, ["99999", "2016-10-04T23:59:00Z", "1"]], "has 3 values, the header 11"),
    "no hook load at all": (lambda rows: [rows[0], *([*row[:2], "", *row[3:]] for row in rows[1:])],
                            "every value of column 'hook_load_kN'"),
    "a time without zone": (lambda rows: with_cell(rows, "datetime", 3, "2016-10-04T17:25:20"),
                            "is not an ISO 8601 date and time with a UTC offset"),
    "a cell over the csv field limit": (lambda rows: with_cell(rows, "rpm", 7, "1" * (csv.field_size_limit() + 1)),
                                        "line 8: field larger than field limit"),
    "a hook load beyond a float in N": (lambda rows: with_cell(rows, "hook_load_kN", 5, "1e306"),
                                        "line 6: the value is beyond the range of a float"),
}


def outcome(arguments: list[str], capsys) -> tuple[int, list[str]]:
    """The exit status of ``hookload ARGUMENTS`` and its lines on standard error, after checking
    that no traceback was printed."""
    quiet = [] if arguments[0] in WITHOUT_PROGRESS_BAR else ["--no-progress"]
    def hung(signum, frame):
        raise TimeoutError(f"hookload {' '.join(map(str, arguments))} still runs after {HANG_S} s")

    previous = signal.signal(signal.SIGALRM, hung)
    signal.alarm(HANG_S)
    try:
        status = main([*map(str, arguments), *quiet])
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    said = capsys.readouterr()
    assert "Traceback" not in said.err and "Traceback" not in said.out
    return status, said.err.strip().splitlines()


def refused(arguments: list[str], fragment: str, out: Path, capsys) -> None:
    status, lines = outcome(arguments, capsys)
    assert status == BAD_INPUT, lines
    assert len(lines) == 1 and lines[0].startswith("error: ") and fragment in lines[0], lines
    assert not out.exists()


@pytest.mark.parametrize("arguments, fragment", SCENARIO_CASES.values(), ids=SCENARIO_CASES)
def test_a_mutated_scenario_is_refused_before_running(arguments, fragment, fmu_dir, built_fmus, tmp_path, capsys):
    out = tmp_path / "results"
    refused(["run", TEST_01, "--fmu-dir", fmu_dir, "--out", out, *arguments], fragment, out, capsys)


@pytest.mark.parametrize("arguments, fragment", SWEEP_CASES.values(), ids=SWEEP_CASES)
def test_a_mutated_sweep_is_refused_before_a_cluster_starts(arguments, fragment, fmu_dir, built_fmus, tmp_path,
                                                            capsys, monkeypatch):
    from hookload.cosim import sweep

    def no_cluster(*args, **kwargs):
        raise AssertionError("a cluster was started")

    monkeypatch.setattr(sweep, "run_on_dask", no_cluster)
    out = tmp_path / "sweep"
    refused(["sweep", TEST_01, "--fmu-dir", fmu_dir, "--out", out, "--stop-time", "0.5", *arguments], fragment,
            out, capsys)


@pytest.mark.parametrize("arguments, fragment", OPTION_CASES.values(), ids=OPTION_CASES)
def test_a_numeric_option_out_of_its_bounds_is_refused_by_the_parser(arguments, fragment, tmp_path, capsys):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as stop:
        main([*map(str, arguments), "--out", str(out)])
    err = capsys.readouterr().err
    assert stop.value.code == BAD_INPUT and fragment in err.strip().splitlines()[-1] and "Traceback" not in err, err
    assert not out.exists()


@pytest.mark.parametrize("case", TRIP_CASES.values(), ids=TRIP_CASES)
def test_a_mutated_trip_is_refused_before_fitting_or_replaying(case, tmp_path, capsys):
    arguments, *fragments = case
    out = tmp_path / "results"
    command, *options = arguments(tmp_path)
    status, lines = outcome([command, F4, "--out", out, *options], capsys)
    assert status == BAD_INPUT, lines
    assert len(lines) == 1 and lines[0].startswith("error: ") and all(part in lines[0] for part in fragments), lines
    assert not out.exists()


@pytest.mark.parametrize("text, fragment", SCENARIO_FILES.values(), ids=SCENARIO_FILES)
def test_a_scenario_file_written_wrong_is_refused(text, fragment, fmu_dir, built_fmus, tmp_path, capsys):
    path = tmp_path / "case.toml"
    path.write_text(text(tmp_path))
    out = tmp_path / "results"
    refused(["run", path, "--fmu-dir", fmu_dir, "--out", out], fragment, out, capsys)


@pytest.mark.parametrize("change, fragment", LOG_CASES.values(), ids=LOG_CASES)
def test_a_log_written_wrong_is_refused_naming_where(change, fragment, tmp_path, capsys):
    out = tmp_path / "results"
    log = log_with(tmp_path, change)
    status, lines = outcome(["calibrate", F4, "--log", log, "--out", out], capsys)
    assert status == BAD_INPUT, lines
    assert len(lines) == 1 and lines[0].startswith(f"error: {display_path(F4)}: log.file: log.csv") and fragment in lines[0], lines
    assert not out.exists()


def log_without_block_positions(folder: Path, rows: list[int]) -> Path:
    """F-4's log with the block position's cell emptied in the given data rows."""
    with F4_LOG.open(newline="") as handle:
        table = list(csv.reader(handle))
    column = table[0].index("block_position_m")
    for row in rows:
        table[row + 1][column] = ""
    path = folder / "log.csv"
    with path.open("w", newline="") as handle:
        csv.writer(handle).writerows(table)
    return path


def test_an_empty_block_position_is_a_gap_in_the_log(tmp_path, capsys):
    from hookload.field.pulls import MIN_STROKE_SAMPLES, all_pulls, find_pulls, left_out
    from hookload.field.trip import load_trip

    pulls, _ = find_pulls(load_trip(F4))
    sixth = pulls[5]
    middle = (sixth.start + sixth.end) // 2
    # In the slips (rows 300, 301), and in the middle of the sixth pull, which it cuts.
    log = log_without_block_positions(tmp_path, [300, 301, middle])
    gapped_trip = load_trip(F4, [f"log.file='{log}'"])
    every, _ = all_pulls(gapped_trip)
    assert len(every) == len(pulls)
    cut = every[5]
    assert cut.start > middle and cut.length_m < sixth.length_m
    # what is left of the sixth pull after the gap, two samples, is too few to judge
    assert cut.end - cut.start + 1 < MIN_STROKE_SAMPLES
    assert [entry.pull.number for entry in left_out(gapped_trip, every)] == [cut.number]
    gapped, _ = find_pulls(gapped_trip)
    assert [pull.start for pull in gapped[5:]] == [pull.start for pull in pulls[6:]]
    out = tmp_path / "results"
    status, lines = outcome(["calibrate", F4, "--log", log, "--out", out], capsys)
    assert status == 0 and not lines
    assert sorted(path.name for path in out.iterdir()) == ["calibration.json", "calibration.png"]


# Output folders that cannot be written: refused before anything runs (exit 2, one line).
OUTPUT_COMMANDS = {
    "run": lambda out, fmus: ["run", TEST_01, "--fmu-dir", fmus, "--out", out, "--stop-time", "0.1"],
    "batch": lambda out, fmus: ["batch", TEST_01, "--fmu-dir", fmus, "--out", out, "--stop-time", "0.1"],
    "validate": lambda out, fmus: ["validate", "--fmu-dir", fmus, "--out", out],
    "sweep": lambda out, fmus: ["sweep", TEST_01, "--fmu-dir", fmus, "--out", out, "--grid", "seed=1"],
    "calibrate": lambda out, fmus: ["calibrate", F4, "--out", out],
    "replay": lambda out, fmus: ["replay", F4, "--out", out],
    "forecast": lambda out, fmus: ["forecast", F4, "--out", out],
    "field": lambda out, fmus: ["field", "--out", out],
    "build": lambda out, fmus: ["build", "--out", out],
    "linearize": lambda out, fmus: ["linearize", TEST_01, "--plot", out],
}


def read_only_folder(tmp_path: Path, how: str) -> Path:
    """A folder no file can be made in: one without write permission (not for root, whom
    permissions do not stop), or one under /sys, where no one may make a folder."""
    if how == "chmod":
        if os.geteuid() == 0:
            pytest.skip("root ignores a folder's permissions; the /sys case covers root")
        folder = tmp_path / "read_only"
        folder.mkdir()
        folder.chmod(0o555)
        return folder / "out"
    if not (Path("/sys/kernel").is_dir() and sys.platform.startswith("linux")):
        pytest.skip("no sysfs here")
    return Path("/sys/hookload_test_out")


@pytest.mark.parametrize("how", ["chmod", "sysfs"])
@pytest.mark.parametrize("command", OUTPUT_COMMANDS.values(), ids=OUTPUT_COMMANDS)
def test_an_output_folder_that_cannot_be_written_is_refused_before_running(command, how, fmu_dir, built_fmus,
                                                                           tmp_path, capsys):
    out = read_only_folder(tmp_path, how)
    option = "--plot" if "--plot" in command(out, fmu_dir) else "--out"
    status, lines = outcome(command(out, fmu_dir), capsys)
    assert status == BAD_INPUT, lines
    assert len(lines) == 1 and lines[0].startswith(f"error: {option} {out}: cannot be written"), lines
    assert lines[0].endswith("; accepted: a folder this user can write")
    assert not out.exists()


class FullDisk:
    """``os`` for :mod:`hookload.atomic`, except that moving a finished file or folder into place
    fails as on a full disk (the writing before it went into the file system's cache)."""

    def __getattr__(self, name):
        return getattr(os, name)

    @staticmethod
    def replace(source, target):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(source))


FULL_DISK_COMMANDS = ("run", "calibrate", "forecast", "linearize", "build")   # replay writes as forecast does


@pytest.mark.parametrize("name", FULL_DISK_COMMANDS)
def test_a_full_disk_ends_a_command_in_one_line_and_leaves_no_half_output(name, fmu_dir, built_fmus, tmp_path,
                                                                          capsys, monkeypatch):
    import hookload.atomic

    out = tmp_path / "out"
    arguments = OUTPUT_COMMANDS[name](out, fmu_dir)
    monkeypatch.setattr(hookload.atomic, "os", FullDisk())
    status, lines = outcome(arguments, capsys)
    option = "--plot" if name == "linearize" else "--out"
    assert status == 1, lines
    assert lines[-1] == f"error: {option} {out}: cannot be written: No space left on device", lines
    left = [path for path in out.rglob("*") if path.is_file() and path.name != ".hookload.lock"] if out.exists() else []
    assert not left


@pytest.fixture
def full_file_system(tmp_path):
    """A folder on a 64 kB tmpfs filled but for 8 kB (mounting needs the right to: else skipped)."""
    folder = tmp_path / "full"
    folder.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(folder)], capture_output=True)
    if mounted.returncode != 0:
        pytest.skip(f"no tmpfs can be mounted here: {mounted.stderr.decode().strip()}")
    try:
        (folder / "filler").write_bytes(b"\0" * 56 * 1024)
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], check=True)


def test_a_batch_on_a_full_disk_stops_at_the_first_run_that_finds_no_room(full_file_system, fmu_dir, built_fmus,
                                                                          capsys):
    out = full_file_system / "results"
    scenarios = [TEST_01.with_name(name) for name in ("test01_20Hz.toml", "test02_40Hz.toml", "test07_20Hz_exp1.toml")]
    status, lines = outcome(["batch", *scenarios, "--fmu-dir", fmu_dir, "--out", out, "--stop-time", "1",
                             "--jobs", "1"], capsys)
    assert status == 1
    assert lines == ["test01_20Hz: error", f"error: --out {out}: cannot be written: No space left on device"]
    assert sorted(path.name for path in out.iterdir()) == [".hookload.lock"]
