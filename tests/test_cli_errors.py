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
