"""``hookload export-release``: the native FMUs in the FMI cross-check's layout, each with a
reference result that an importer reproduces from the bundle's own inputs and options, and files
that keep the cross-check's rules."""
from __future__ import annotations

import fmpy
import numpy as np
from fmpy import simulate_fmu
from fmpy.util import read_csv, read_ref_opt_file

from hookload import cli
from hookload.fmus.native_build import NATIVE_FOLDERS, build_native_fmus
from hookload.fmus.release import bundle_problems, export_release
from hookload.fmus.platforms import PLATFORMS
from test_native_platforms import BUILDABLE, needs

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
        assert len(read_csv(str(folder / f"{model}_ref.csv")).dtype.names) - 1 <= 10
    # An importer's run: the options file and the inputs, stepped at the options' step (fmpy's
    # co-simulation steps at its output interval), the reference's outputs compared.
    hook = version / "HookLoad"
    options = read_ref_opt_file(str(hook / "HookLoad_ref.opt"))
    reference = read_csv(str(hook / "HookLoad_ref.csv"))
    inputs = read_csv(str(hook / "HookLoad_in.csv"))
    again = simulate_fmu(str(hook / "HookLoad.fmu"), start_time=options["StartTime"], stop_time=options["StopTime"],
                         output_interval=options["StepSize"], input=inputs)[::10]
    assert options == {"StepSize": 0.001, "StartTime": 0.0, "StopTime": 5.0, "RelTol": 1e-4}
    assert np.array_equal(again["time"], reference["time"]) and len(reference) == 501
    for name in reference.dtype.names[1:]:
        assert np.array_equal(again[name], reference[name]), name
    assert np.ptp(reference["hook_load"]) > 1.0 and reference["string_travel"][-1] > 0.1
    # Stepped at the output interval instead, the hook load differs by far more than the last bit.
    coarse = simulate_fmu(str(hook / "HookLoad.fmu"), stop_time=options["StopTime"], output_interval=0.01,
                          input=inputs)
    off = np.max(np.abs(coarse["hook_load"] - reference["hook_load"]))
    print(f"stepped at 0.01 s the hook load differs by up to {off:.3g} N")
    assert off > 0.1
    assert "10 of its 16 outputs" in (hook / "ReadMe.md").read_text()


def test_fmi3_release_has_a_folder_per_platform_tuple_named_so_in_its_readme(tmp_path):
    """A bundle of FMUs carrying x86_64 Linux binaries and another platform's (the first whose
    compiler is here): a folder per FMI 3.0 platform tuple (two for darwin64), the ReadMe naming
    them so, the same files in each."""
    other = next((name for name in ("win64", "aarch64-linux", "darwin64") if BUILDABLE[name] is None), None)
    if other is None:
        needs("win64")
    build_native_fmus(tmp_path / "build" / NATIVE_FOLDERS[3], fmi_version=3, platform_names=("linux64", other))
    folders = export_release(tmp_path / "build", tmp_path / "release", fmi_version=3)
    cs = tmp_path / "release" / "fmus" / "3.0" / "cs"
    tuples = ["x86_64-linux", *PLATFORMS[other].fmi3_folders]
    assert sorted(path.name for path in cs.iterdir()) == sorted(tuples)
    assert [folder.relative_to(cs).parts[0] for folder in folders] == [name for name in tuples for _ in MODELS]
    for folder in folders:
        assert bundle_problems(folder) == []
        readme = (folder / "ReadMe.md").read_text()
        assert f"- Binaries: {', '.join(tuples)} (" in readme and PLATFORMS[other].name not in readme
        for path in folders[0].parent.joinpath(folder.name).iterdir():
            assert (folder / path.name).read_bytes() == path.read_bytes()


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
