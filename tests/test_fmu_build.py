"""The FMU build: validation, completed model descriptions, rebuilds, error shim and CLI."""
from __future__ import annotations

import ctypes
import logging
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.validation import validate_fmu

from hookload import cli
from hookload.fmus import build
from hookload.fmus.build import (FMU_SOURCES, FmuBuildError, build_fmus, build_key, compile_shim, ensure_fmus,
                                 stored_build_key)

OWN_FMUS = ("BlockMotion", "Pump")


def test_own_fmus_are_built(built_fmus):
    assert set(OWN_FMUS) <= set(built_fmus)


def test_every_built_fmu_validates_without_problems(built_fmus):
    for path in built_fmus.values():
        assert validate_fmu(str(path)) == [], path.name


def test_model_description_carries_units_ranges_and_experiment(built_fmus):
    description = read_model_description(str(built_fmus["BlockMotion"]))
    variables = {v.name: v for v in description.modelVariables}
    assert variables["block_position"].unit == "m"
    assert variables["acceleration"].unit == "m/s2"
    assert 0.0 < float(variables["acceleration"].min) < 1e-300
    assert float(variables["pull_distance"].max) == 50.0
    assert all(v.description for v in description.modelVariables)
    assert {u.name for u in description.unitDefinitions} >= {"m", "m/s", "m/s2", "Hz", "s"}
    experiment = description.defaultExperiment
    assert (experiment.startTime, experiment.stopTime, experiment.stepSize) == ("0.0", "50.0", "0.01")
    assert description.coSimulation.canGetAndSetFMUstate


def test_outputs_have_no_direct_feedthrough(built_fmus):
    for path in built_fmus.values():
        description = read_model_description(str(path))
        assert description.outputs
        assert all(output.dependencies == [] for output in description.outputs)
        assert {u.variable.name for u in description.initialUnknowns} == {
            v.name for v in description.modelVariables if v.causality == "output"}


def test_unchanged_fmus_are_kept(built_fmus, fmu_dir):
    times = {name: path.stat().st_mtime_ns for name, path in built_fmus.items()}
    assert build_fmus(fmu_dir) == list(built_fmus.values())
    assert {name: path.stat().st_mtime_ns for name, path in built_fmus.items()} == times


def test_stale_or_broken_fmu_is_rebuilt(built_fmus, tmp_path):
    source = next(s for s in FMU_SOURCES if s.model_name == "Pump")
    stale = tmp_path / "Pump.fmu"
    with zipfile.ZipFile(built_fmus["Pump"]) as fresh, zipfile.ZipFile(stale, "w") as copy:
        for entry in fresh.infolist():
            data = fresh.read(entry)
            if entry.filename == "modelDescription.xml":
                data = data.replace(build_key(source).encode(), b"0" * 64)
            copy.writestr(entry, data)
    assert stored_build_key(stale) == "0" * 64
    assert ensure_fmus(tmp_path, ["Pump"]) == {"Pump": stale}
    assert stored_build_key(stale) == build_key(source)
    stale.write_bytes(b"not a zip file")
    ensure_fmus(tmp_path, ["Pump"])
    assert stored_build_key(stale) == build_key(source)


def test_ensure_fmus_rejects_unknown_names(tmp_path):
    with pytest.raises(FmuBuildError, match="unknown FMU"):
        ensure_fmus(tmp_path, ["Drawworks"])


def test_fmus_ship_the_project_packages(built_fmus):
    for path in built_fmus.values():
        with zipfile.ZipFile(path) as fmu:
            names = set(fmu.namelist())
        assert {"resources/fmu_base/slave.py", "resources/hookload_physics/drive.py"} <= names
        assert not any("__pycache__" in name for name in names)


def test_shim_fronts_the_pythonfmu_binary(built_fmus, tmp_path):
    if compile_shim(tmp_path) is None:
        pytest.skip("no C compiler: the FMUs keep pythonfmu's binary")
    for name, path in built_fmus.items():
        with zipfile.ZipFile(path) as fmu:
            names = set(fmu.namelist())
        assert {f"binaries/linux64/{name}.so", f"binaries/linux64/{name}_pythonfmu.so"} <= names


def test_instantiate_with_foreign_resources_returns_null(unzipped):
    folder, description = unzipped["Pump"]
    messages = []
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda env, name, status, category, text:
                                              messages.append(text.decode()))
    slave = FMU2Slave(guid=description.guid, unzipDirectory=str(folder),
                      modelIdentifier="Pump", instanceName="nowhere")
    component = slave.fmi2Instantiate(b"nowhere", 1, description.guid.encode(),
                                      b"file:///nonexistent/resources", ctypes.byref(callbacks), 0, 1)
    slave.freeLibrary()
    assert component is None
    assert any("slavemodule.txt" in message for message in messages)


def test_all_fmus_share_one_process_independently(instantiate, built_fmus):
    def block_and_pump():
        block, pump = instantiate("BlockMotion"), instantiate("Pump")
        block.initialize(start_time=0.0)
        pump.initialize(ramp_time=1.0)
        return block, pump

    def run(block, pump, others=()):
        rows = []
        for _ in range(200):
            for other in others:
                other.step(0.01)
            rows.append(block.trace(("block_position", "block_velocity"), 0.01, 1)
                        + pump.trace(("pump_flow_rate",), 0.01, 1))
        return rows

    alone = run(*block_and_pump())
    others = []
    for name in built_fmus:
        other = instantiate(name)
        other.initialize()
        others.append(other)
    assert run(*block_and_pump(), others) == alone


def test_cli_build_prints_the_fmus(built_fmus, fmu_dir, capsys):
    assert cli.main(["build", "--out", str(fmu_dir)]) == 0
    assert capsys.readouterr().out.split() == [str(path) for path in built_fmus.values()]


def test_cli_build_help_shows_an_example(capsys):
    with pytest.raises(SystemExit) as done:
        cli.main(["build", "--help"])
    assert done.value.code == 0
    assert "hookload build --out build" in capsys.readouterr().out


def test_cli_reports_build_errors(tmp_path, monkeypatch, capsys):
    def failing_build(out_dir, force):
        raise FmuBuildError("slave script missing")

    monkeypatch.setattr(build, "build_fmus", failing_build)   # the command imports it as it runs
    assert cli.main(["build", "--out", str(tmp_path)]) == 1
    assert "error: slave script missing" in capsys.readouterr().err


def test_missing_slave_script_is_skipped_with_a_message(monkeypatch, tmp_path, caplog):
    pump = next(s for s in FMU_SOURCES if s.model_name == "Pump")
    absent = build.FmuSource("HookLoad", "hook_load/absent_slave.py")
    monkeypatch.setattr(build, "FMU_SOURCES", (absent, pump))
    with caplog.at_level(logging.INFO, logger="hookload"):
        assert build_fmus(tmp_path) == [tmp_path / "Pump.fmu"]
    assert "HookLoad.fmu skipped" in caplog.text and "absent_slave.py does not exist yet" in caplog.text
    with pytest.raises(FmuBuildError, match="absent_slave.py"):
        ensure_fmus(tmp_path, ["HookLoad"])


def test_without_compiler_the_stock_binary_is_kept_and_later_replaced(monkeypatch, tmp_path, caplog):
    pump = next(s for s in FMU_SOURCES if s.model_name == "Pump")
    monkeypatch.setattr(build, "_compiler", lambda: None)
    with caplog.at_level(logging.WARNING, logger="hookload"):
        path = ensure_fmus(tmp_path, ["Pump"])["Pump"]
    assert "no C compiler" in caplog.text
    with zipfile.ZipFile(path) as fmu:
        assert "binaries/linux64/Pump_pythonfmu.so" not in fmu.namelist()
    assert validate_fmu(str(path)) == []
    assert build.is_current(pump, tmp_path)
    monkeypatch.undo()
    assert not build.is_current(pump, tmp_path)


def test_a_python_without_shared_libpython_is_told_that_c_hosts_cannot_load_the_fmus(monkeypatch, tmp_path, caplog):
    monkeypatch.setattr(build, "python_library_text", lambda: "")
    with caplog.at_level(logging.WARNING, logger="hookload"):
        (pump,) = [path for path in build.build_fmus(tmp_path) if path.stem == "Pump"]
    assert "has no shared libpython: the FMUs run in Python hosts only" in caplog.text
    with zipfile.ZipFile(pump) as archive:
        assert archive.read("resources/python_library.txt") == b""
