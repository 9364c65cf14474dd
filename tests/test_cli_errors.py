"""Bad command-line arguments: a clear message, a non-zero exit and nothing written; progress
bars that never run past their total."""
from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from hookload.cli import main
from hookload.cosim import runs

TEST_01 = Path(__file__).resolve().parents[1] / "scenarios" / "test01_20Hz.toml"


@pytest.mark.parametrize("arguments", [
    ("batch", str(TEST_01), "--jobs", "0"),
    ("reference", str(TEST_01), "-j", "-3"),
    ("validate", "--jobs", "two"),
    ("sweep", str(TEST_01), "--grid", "seed=1,2", "--workers", "0"),
    ("sweep", str(TEST_01), "--grid", "seed=1,2", "--samples", "0"),
])
def test_counts_below_one_are_refused(arguments, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as caught:
        main(list(arguments))
    assert caught.value.code == 2
    assert "is not a whole number >= 1" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("command", ["export-ssp", "export-fmu"])
def test_export_into_a_missing_folder_creates_nothing(command, built_fmus, capsys, tmp_path):
    target = tmp_path / "missing" / "deeper" / "system.out"
    status = main([command, str(TEST_01), "-o", str(target), "--fmu-dir", str(built_fmus["HookLoad"].parent)])
    assert status == 2
    assert f"folder {target.parent} does not exist" in capsys.readouterr().err
    assert not (tmp_path / "missing").exists()


def test_progress_never_passes_its_total():
    bar = runs.time_bar(0.3, "test", True, "{n:.1f}/{total:.1f} s [{elapsed}<{remaining}]")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for _ in range(7):
            runs.advance(bar, 0.1)
        runs.advance(bar, 1e-4)
        assert bar.n == bar.total
        assert "<00:00" in str(bar) and "-" not in str(bar).split("[")[1]
    bar.close()


TRIP = Path(__file__).resolve().parents[1] / "scenarios" / "trips" / "F-4.toml"
FOLDER_COMMANDS = {"run": [str(TEST_01)], "batch": [str(TEST_01)], "validate": [], "calibrate": [str(TRIP)],
                   "replay": [str(TRIP)], "field": [], "forecast": [str(TRIP)]}


@pytest.mark.parametrize("option, command", [
    *(("--out", command) for command in FOLDER_COMMANDS),
    *(("--fmu-dir", command) for command in ("run", "batch", "validate")),
])
@pytest.mark.parametrize("under", [False, True])
def test_a_folder_option_naming_a_file_is_refused_in_one_line(tmp_path, capsys, monkeypatch, option, command, under):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "taken").write_text("not a folder")
    folder = Path("taken") / "sub" if under else Path("taken")
    assert main([command, *FOLDER_COMMANDS[command], option, str(folder), "--no-progress"]) == 2
    where = "lies under taken, which is a file" if under else "is a file"
    assert capsys.readouterr().err == f"error: {option} {folder}: {where}; accepted: a folder (made if missing)\n"
    assert [path.name for path in tmp_path.iterdir()] == ["taken"]
    assert (tmp_path / "taken").read_text() == "not a folder"


def test_json_into_a_pipe_closed_early_ends_quietly():
    import subprocess
    import sys

    process = subprocess.Popen([sys.executable, "-c", "import sys; from hookload.cli import main; sys.exit(main())",
                                "linearize", str(TEST_01), "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdout.close()
    error = process.stderr.read().decode()
    assert process.wait() == 1
    assert error == ""
