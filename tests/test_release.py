"""``hookload export-release``: the native FMUs in the FMI cross-check's layout, each with a
reference result that an importer reproduces from the bundle's own inputs and options, and files
that keep the cross-check's rules."""
from __future__ import annotations

import fmpy
import numpy as np
from fmpy import simulate_fmu
from fmpy.util import read_csv, read_ref_opt_file

from hookload import cli
from hookload.fmus.release import bundle_problems, export_release

MODELS = ("HookLoad", "Pump", "BlockMotion")


def test_release_bundle_is_laid_out_as_the_cross_check_asks_and_its_reference_reproduces(native_fmu_dir, tmp_path):
    folders = export_release(native_fmu_dir, tmp_path)
    version = folders[0].parent
    assert version.relative_to(tmp_path).parts[:5] == ("fmus", "2.0", "cs", "linux64", "hookload")
    assert [folder.name for folder in folders] == list(MODELS)
    for folder in folders:
        model = folder.name
        expected = {f"{model}.fmu", f"{model}_ref.csv", f"{model}_ref.opt", "ReadMe.md"}
        assert {path.name for path in folder.iterdir()} == expected | ({f"{model}_in.csv"} if model == "HookLoad"
                                                                      else set())
        assert bundle_problems(folder) == []
        readme = (folder / "ReadMe.md").read_text()
        assert f"FMPy {fmpy.__version__} `fmpy.validation.validate_fmu`: no problem" in readme
    # An importer's run: the options file and the inputs, the reference's outputs compared.
    hook = version / "HookLoad"
    options = read_ref_opt_file(str(hook / "HookLoad_ref.opt"))
    reference = read_csv(str(hook / "HookLoad_ref.csv"))
    again = simulate_fmu(str(hook / "HookLoad.fmu"), start_time=options["StartTime"], stop_time=options["StopTime"],
                         step_size=options["StepSize"], output_interval=0.01,
                         input=read_csv(str(hook / "HookLoad_in.csv")))
    assert options == {"StepSize": 0.001, "StartTime": 0.0, "StopTime": 5.0, "RelTol": 1e-4}
    assert np.array_equal(again["hook_load"], reference["hook_load"]) and len(reference) == 501
    assert np.ptp(reference["hook_load"]) > 1.0 and reference["string_travel"][-1] > 0.1


def test_bundle_problems_are_found_and_a_second_export_replaces_the_first(native_fmu_dir, tmp_path):
    (pump, *_) = [folder for folder in export_release(native_fmu_dir, tmp_path) if folder.name == "Pump"]
    rows = (pump / "Pump_ref.csv").read_text().splitlines()
    rows = [rows[0] + ',"pressure"', *(row + ",1" for row in rows[1:])]
    rows[3], rows[4] = rows[4], rows[3]
    (pump / "Pump_ref.csv").write_text("\n".join(rows) + "\n")
    (pump / "Pump_ref.opt").write_text("StepSize,0.01\nStartTime,0\nStopTime,5\n")
    assert bundle_problems(pump) == ["Pump_ref.opt: Missing element 'RelTol'",
                                     "Pump_ref.csv: the first column must be a non-decreasing time",
                                     "Pump_ref.csv: pressure are not variables of Pump.fmu"]
    export_release(native_fmu_dir, tmp_path)
    assert bundle_problems(pump) == []
    assert [path.name for path in pump.parent.parent.iterdir()] == [pump.parent.name]   # no staging left


def test_cli_export_release_without_built_fmus_says_how_to_build_them(tmp_path, capsys):
    assert cli.main(["export-release", "--fmu-dir", str(tmp_path / "build"), "--out", str(tmp_path / "release")]) == 1
    assert f"run `hookload build --native --out {tmp_path / 'build'}` first" in capsys.readouterr().err
    assert not (tmp_path / "release").exists()
