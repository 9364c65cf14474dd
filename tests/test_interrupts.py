"""Ctrl-C in commands that start worker processes: the terminal sends SIGINT to every process of
the command; the command stops with its one line and exit status 130, and no worker prints a
traceback, even one still starting."""
from __future__ import annotations

import multiprocessing
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hookload.cosim import interrupts

ROOT = Path(__file__).resolve().parents[1]
TEST_01 = ROOT / "scenarios" / "test01_20Hz.toml"
TEST_07 = ROOT / "scenarios" / "test07_20Hz_exp1.toml"


def interrupted(arguments: list[str], ready, cwd: Path) -> tuple[int, str]:
    """Run ``hookload ARGUMENTS`` in a process group of its own, send the group SIGINT (as a
    terminal's Ctrl-C does) once ``ready(stderr_so_far)`` holds, and return its exit status and
    standard error."""
    command = [sys.executable, "-c", "import sys; from hookload.cli import main; sys.exit(main())", *arguments]
    error_path = cwd / "stderr.txt"
    with error_path.open("wb") as error:
        process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=error, cwd=cwd, start_new_session=True)
        deadline = time.monotonic() + 60
        while not ready(error_path.read_text()) and process.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        os.killpg(process.pid, signal.SIGINT)
        status = process.wait(timeout=60)
    time.sleep(0.5)      # a worker still writing its traceback
    return status, error_path.read_text()


# Simulated seconds of a run that is still going when the interrupt comes: about 30 s of wall time
# here (test07's 45 s take 2.4 s), while the interrupt follows the first run's end at once.
LONG_RUN_S = 600.0


def long_scenario(folder: Path) -> Path:
    """test07 run for LONG_RUN_S."""
    path = folder / "long.toml"
    path.write_text(f'extends = "{TEST_07}"\n\n[simulation]\nstop_time_s = {LONG_RUN_S}\n')
    return path


def test_ctrl_c_while_a_sweep_s_workers_run_stops_it_with_one_line(fmu_dir, built_fmus, tmp_path):
    status, said = interrupted(["sweep", str(TEST_01), "--fmu-dir", str(fmu_dir), "--grid",
                                f"simulation.stop_time_s=2,{LONG_RUN_S}", "--workers", "1",
                                "--out", str(tmp_path / "sweep")],
                               lambda text: "| 1/2 [" in text, tmp_path)
    assert status == 130, said
    assert "Traceback" not in said, said
    assert said.splitlines()[0] == "2 variants of test01_20Hz on a local cluster of 1 worker processes"
    assert said.endswith("interrupted: the variants still running were stopped; no table was written\n"), said
    assert not (tmp_path / "sweep").exists()


def test_ctrl_c_while_a_batch_runs_stops_it_with_one_line_and_whole_folders(fmu_dir, built_fmus, tmp_path):
    """The scenario that finished is kept whole, the one still running leaves no folder (nor a
    failure that was the interrupt), and the page lists what the folder holds."""
    out = tmp_path / "results"
    out.mkdir()
    (out / "index.html").write_text("an earlier page")
    status, said = interrupted(["batch", str(TEST_01), str(long_scenario(tmp_path)), "--fmu-dir", str(fmu_dir),
                                "--jobs", "1", "--out", str(out), "--no-progress"],
                               lambda text: "test01_20Hz: pass" in text, tmp_path)
    assert status == 130, said
    assert "Traceback" not in said, said
    assert said.strip().splitlines()[-1].startswith("interrupted: the scenarios still running were stopped"), said
    assert sorted(path.name for path in out.iterdir() if path.name != ".hookload.lock") == ["index.html",
                                                                                           "test01_20Hz"]
    assert sorted(path.name for path in (out / "test01_20Hz").iterdir()) == ["plot.png", "summary.json", "trace.csv"]
    page = (out / "index.html").read_text()
    assert "test01_20Hz/summary.json" in page and "long" not in page


def _handler(queue) -> None:
    queue.put(str(signal.getsignal(signal.SIGINT)))


def test_workers_start_with_ctrl_c_ignored_and_the_command_keeps_its_handler():
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    with interrupts.ignored():
        process = context.Process(target=_handler, args=(queue,))
        process.start()
    process.join()
    assert queue.get(timeout=10) == str(signal.SIG_IGN)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


F9_TUBING = ROOT / "scenarios" / "trips" / "F-9_tubing.toml"
# Each field command and the files it writes together.
OUTPUT_SETS = {"calibrate": ("calibration.json", "calibration.png"),
               "replay": ("pulls.csv", "trace.csv", "summary.json", "replay.png", "broomstick.png"),
               "forecast": ("forecast.csv", "forecast.json", "forecast.png")}


@pytest.mark.parametrize("command", OUTPUT_SETS)
def test_ctrl_c_while_a_field_command_writes_leaves_its_earlier_outputs_whole(command, tmp_path, monkeypatch, capsys):
    """Ctrl-C as the plot is saved, after the tables are written: exit 130, and every output of
    the command is the earlier one (none new beside an old plot)."""
    from hookload.cli import main
    from hookload.field import forecast_outputs, outputs

    out = tmp_path / "out"
    out.mkdir()
    for name in OUTPUT_SETS[command]:
        (out / name).write_text(f"the earlier {name}")

    def interrupted_plot(figure, path):
        raise KeyboardInterrupt
    for module in (outputs, forecast_outputs):
        monkeypatch.setattr(module, "_save", interrupted_plot)
    assert main([command, str(F9_TUBING), "--out", str(out), "--no-progress"]) == 130
    assert "Traceback" not in capsys.readouterr().err
    assert {path.name: path.read_text() for path in out.iterdir()} == {
        name: f"the earlier {name}" for name in OUTPUT_SETS[command]}
