"""The project as a user gets it: a wheel, installed (not editable) in a fresh virtual
environment, builds the FMUs and runs a scenario from another folder."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

from hookload.fmus import native_build
from hookload.fmus.build import FMU_SOURCES, build_key, stored_build_key

ROOT = Path(__file__).resolve().parents[1]
NOT_SOURCES = (".git", ".venv", "build", "results", "*.egg-info", "__pycache__", ".pytest_cache", "_kernel_*.so",
               "_drive_*.so")


def _run(command, **options) -> subprocess.CompletedProcess:
    done = subprocess.run([str(part) for part in command], capture_output=True, text=True, timeout=600, **options)
    assert done.returncode == 0, f"{' '.join(map(str, command))}\n{done.stdout}\n{done.stderr}"
    return done


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel built from a copy of the working tree (so that no build folder of the tree's own
    can slip stale files in)."""
    work = tmp_path_factory.mktemp("wheel")
    source = work / "source"
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(*NOT_SOURCES))
    _run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation",
          "--wheel-dir", work / "dist", source])
    (built,) = (work / "dist").glob("hookload-*.whl")
    return built


@pytest.fixture(scope="module")
def environment(wheel, tmp_path_factory) -> Path:
    """A fresh virtual environment with only the wheel installed; the dependencies are this
    environment's, reached through a .pth file so that nothing is downloaded."""
    venv = tmp_path_factory.mktemp("venv")
    _run([sys.executable, "-m", "venv", "--without-pip", venv])
    python = venv / "bin" / "python"
    site = Path(_run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]).stdout.strip())
    (site / "dependencies.pth").write_text("\n".join(sorted({sysconfig.get_paths()["purelib"],
                                                            sysconfig.get_paths()["platlib"]})) + "\n")
    _run([sys.executable, "-m", "pip", "--python", python, "install", "--quiet", "--no-deps", wheel])
    return venv


@pytest.mark.wheel
def test_the_wheel_holds_the_fmu_sources_and_no_compiled_kernel(wheel):
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
    assert {"hookload_fmu_src/hook_load/hook_load_slave.py", "hookload_fmu_src/block_motion/block_motion_slave.py",
            "hookload_fmu_src/pump/pump_slave.py", "hookload_fmu_src/fmi_shim/fmi2_shim.c",
            "hookload_physics/kernel.c", "hookload_physics/kernel.h",
            "hookload_physics/model.c", "hookload_physics/model.h", "hookload_physics/well.c",
            "hookload_physics/random_stream.c", "fmu_base/slave.py",
            "hookload_physics/drive.c", "hookload_physics/drive.h", "hookload_physics/layout.h",
            "hookload_physics/parameter_check.c", "hookload_physics/parameter_check.h", "hookload_physics/text.c",
            "hookload_physics/text.h", "hookload_fmu_src/fmi_native/cosimulation.c", "hookload_fmu_src/fmi_native/closed_form.c",
            "hookload_fmu_src/fmi_native/cosimulation.h", "hookload_fmu_src/pump/pump.c",
            "hookload_fmu_src/block_motion/block_motion.c"} <= names
    assert not [name for name in names if name.endswith(".so") or "__pycache__" in name]


@pytest.mark.wheel
def test_the_installed_wheel_builds_the_fmus_and_runs_a_scenario_elsewhere(environment, tmp_path):
    python, hookload = environment / "bin" / "python", environment / "bin" / "hookload"
    where = _run([python, "-c", "import hookload, hookload_physics, hookload.fmus.build as b; "
                                "print(hookload.__file__, hookload_physics.__file__, b.SOURCE_ROOT)"]).stdout.split()
    assert all(Path(path).is_relative_to(environment) for path in where), where
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    built = _run([hookload, "build", "--out", "fmus"], cwd=elsewhere, env=env).stdout.split()
    assert built == [str(Path("fmus") / f"{source.model_name}.fmu") for source in FMU_SOURCES]
    for source in FMU_SOURCES:
        assert stored_build_key(elsewhere / "fmus" / f"{source.model_name}.fmu") == build_key(source), (
            f"{source.model_name}.fmu from the wheel is not made of this tree's sources")
    native = _run([hookload, "build", "--native", "--out", "fmus"], cwd=elsewhere, env=env).stdout.split()
    assert native == [str(Path("fmus") / "native" / f"{source.model_name}.fmu") for source in native_build.NATIVE_SOURCES]
    for source in native_build.NATIVE_SOURCES:
        assert stored_build_key(source.fmu_path(elsewhere / "fmus" / "native")) == native_build.build_key(source), (
            f"native {source.model_name}.fmu from the wheel is not made of this tree's sources")
    done = subprocess.run([hookload, "run", ROOT / "scenarios" / "test01_20Hz.toml", "--stop-time", "1",
                           "--fmu-dir", "fmus", "--no-progress"], capture_output=True, text=True, timeout=600,
                          cwd=elsewhere, env=env)
    assert "Traceback" not in done.stderr and done.returncode in (0, 1), done.stderr
    summary = json.loads((elsewhere / "results" / "test01_20Hz" / "summary.json").read_text())
    assert summary["status"] in ("pass", "fail") and summary["error"] is None, summary["error"]
    trace = (elsewhere / "results" / "test01_20Hz" / "trace.csv").read_text().splitlines()
    assert len(trace) > 100
