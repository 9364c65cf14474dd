"""The project as a user gets it: a platform wheel holding the compiled physics libraries,
installed (not editable) in a fresh virtual environment, builds the FMUs and runs a scenario from
another folder, and without a C compiler builds the FMUs (the native ones copied from the wheel), runs a
scenario, linearizes and replays a trip."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from email.parser import Parser
from pathlib import Path

import pytest
from hookload_physics import libraries

from hookload.cosim import container, step_loop
from hookload.fmus import native_build
from hookload.fmus.build import FMU_SOURCES, build_key, shipped_shim, stored_build_key

ROOT = Path(__file__).resolve().parents[1]
NOT_SOURCES = (".git", ".venv", "build", "results", "*.egg-info", "__pycache__", ".pytest_cache", "_kernel_*.so",
               "_drive_*.so", "_step_loop_*.so")


def _run(command, **options) -> subprocess.CompletedProcess:
    done = subprocess.run([str(part) for part in command], capture_output=True, text=True, timeout=600, **options)
    assert done.returncode == 0, f"{' '.join(map(str, command))}\n{done.stdout}\n{done.stderr}"
    return done


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel built from a copy of the working tree (so that no build folder of the tree's own
    can slip stale files in) as `pip install .` builds it in a fresh virtual environment: by the
    pip that `python -m venv` puts there, in its isolated build environment, which holds the build
    requirements of pyproject.toml only and reaches them through PYTHONPATH."""
    work = tmp_path_factory.mktemp("wheel")
    source = work / "source"
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(*NOT_SOURCES))
    _run([sys.executable, "-m", "venv", work / "builder"])
    _run([work / "builder" / "bin" / "python", "-m", "pip", "wheel", "--quiet", "--no-deps", "--wheel-dir",
          work / "dist", source])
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
def test_the_wheel_holds_the_fmu_sources_and_the_libraries_and_native_fmus_of_its_sources_for_this_platform(wheel):
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
        (metadata,) = [name for name in names if name.endswith(".dist-info/WHEEL")]
        tags = Parser().parsestr(archive.read(metadata).decode()).get_all("Tag")
    assert {"hookload_fmu_src/hook_load/hook_load_slave.py", "hookload_fmu_src/block_motion/block_motion_slave.py",
            "hookload_fmu_src/pump/pump_slave.py", "hookload_fmu_src/fmi_shim/fmi2_shim.c",
            "hookload_physics/kernel.c", "hookload_physics/kernel.h",
            "hookload_physics/model.c", "hookload_physics/model.h", "hookload_physics/well.c",
            "hookload_physics/random_stream.c", "fmu_base/slave.py", "fmu_base/start_values.py",
            "hookload_physics/drive.c", "hookload_physics/drive.h", "hookload_physics/layout.h",
            "hookload_physics/parameter_check.c", "hookload_physics/parameter_check.h", "hookload_physics/text.c",
            "hookload_physics/text.h", "hookload_fmu_src/fmi_native/cosimulation.c", "hookload_fmu_src/fmi_native/closed_form.c",
            "hookload/cosim/step_loop.c", "hookload_fmu_src/fmi_container/container.c",
            "hookload_fmu_src/fmi_native/cosimulation.h", "hookload_fmu_src/fmi_native/start_values.c",
            "hookload_fmu_src/fmi_native/start_values.h", "hookload_fmu_src/pump/pump.c",
            "hookload_fmu_src/block_motion/block_motion.c"} <= names
    shipped = {f"hookload_physics/{libraries.library_name(libraries.sources(name))}" for name in libraries.LIBRARIES}
    shipped.add(f"hookload/cosim/{libraries.library_name((step_loop.SOURCE,))}")
    assert {name for name in names if name.endswith(".so")} == {*shipped, f"hookload/fmus/{shipped_shim().name}",
                                                               f"hookload/cosim/{container.shipped_binary().name}"}
    assert not [name for name in names if "__pycache__" in name]
    prebuilt = {f"hookload/fmus/native_prebuilt/{source.model_name}.fmu": source for source in native_build.NATIVE_SOURCES}
    assert {name for name in names if name.endswith(".fmu")} == set(prebuilt)
    with zipfile.ZipFile(wheel) as archive, tempfile.TemporaryDirectory() as folder:
        for name, source in prebuilt.items():
            fmu = Path(archive.extract(name, folder))
            assert stored_build_key(fmu) == native_build.build_key(source), f"{name} is not made of this tree's sources"
    platform_tag = sysconfig.get_platform().replace("-", "_").replace(".", "_")
    assert tags == [f"py3-none-{platform_tag}"] and wheel.name.endswith(f"-py3-none-{platform_tag}.whl"), tags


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


@pytest.mark.wheel
def test_the_installed_wheel_needs_no_compiler_for_the_fmus_a_scenario_a_linearization_and_a_replay(
        environment, tmp_path):
    """PATH holds only the environment's bin and a folder without cc or gcc, CC names nothing:
    the physics libraries and the master's compiled loop are the wheel's (nothing is compiled
    into the cache folder; the native run steps compiled), the
    pythonfmu FMUs are built with them and the wheel's error shim, the native FMUs are the
    wheel's, copied as their build keys match, and a container FMU gets the wheel's binary."""
    python, hookload = environment / "bin" / "python", environment / "bin" / "hookload"
    tools = tmp_path / "tools"
    tools.mkdir()
    env = {**os.environ, "PATH": f"{environment / 'bin'}{os.pathsep}{tools}", "CC": "/nonexistent",
           "XDG_CACHE_HOME": str(tmp_path / "cache")}
    assert not [name for name in ("cc", "gcc") if shutil.which(name, path=env["PATH"])]
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    built = _run([hookload, "build", "--out", "fmus"], cwd=elsewhere, env=env)
    assert built.stdout.split() == [str(Path("fmus") / f"{source.model_name}.fmu") for source in FMU_SOURCES]
    assert "warning" not in built.stderr, built.stderr
    native = _run([hookload, "build", "--native", "--out", "fmus"], cwd=elsewhere, env=env)
    assert native.stdout.split() == [str(Path("fmus") / "native" / f"{source.model_name}.fmu")
                                     for source in native_build.NATIVE_SOURCES]
    assert native.stderr.count("copied from the package") == len(native_build.NATIVE_SOURCES), native.stderr
    keys = json.loads(_run([python, "-c", "import json; from hookload.fmus import build, native_build; print(json.dumps("
                                          "[[build.build_key(s) for s in build.FMU_SOURCES], "
                                          "[native_build.build_key(s) for s in native_build.NATIVE_SOURCES]]))"],
                           env=env).stdout)
    for source, key in zip(native_build.NATIVE_SOURCES, keys[1]):
        assert stored_build_key(source.fmu_path(elsewhere / "fmus" / "native")) == key
    exported = _run([hookload, "export-fmu", ROOT / "scenarios" / "test01_20Hz.toml", "--native", "--fmu-dir", "fmus",
                     "-o", "system.fmu"], cwd=elsewhere, env=env)
    assert "warning" not in exported.stderr, exported.stderr
    installed = Path(_run([python, "-c", "import hookload.cosim.container as c; print(c.__file__)"]).stdout.strip())
    with zipfile.ZipFile(elsewhere / "system.fmu") as archive:
        assert archive.read("binaries/linux64/container.so") == (installed.parent
                                                                 / container.shipped_binary().name).read_bytes()
    shim = (Path(_run([python, "-c", "import hookload.fmus.build as b; print(b.__file__)"]).stdout.strip()).parent
            / shipped_shim().name).read_bytes()
    for source, key in zip(FMU_SOURCES, keys[0]):
        fmu = elsewhere / "fmus" / f"{source.model_name}.fmu"
        assert stored_build_key(fmu) == key
        with zipfile.ZipFile(fmu) as archive:
            assert {f"resources/hookload_physics/{libraries.library_name(libraries.sources(name))}"
                    for name in libraries.LIBRARIES} <= set(archive.namelist())
            assert f"binaries/linux64/{source.model_name}_pythonfmu.so" in archive.namelist()
            assert archive.read(f"binaries/linux64/{source.model_name}.so") == shim
    for native_option, out in (([], "results"), (["--native"], "native_results")):
        _run([hookload, "run", ROOT / "scenarios" / "test01_20Hz.toml", *native_option, "--fmu-dir", "fmus",
              "--out", out, "--no-progress"], cwd=elsewhere, env=env)
        summary = json.loads((elsewhere / out / "test01_20Hz" / "summary.json").read_text())
        assert summary["status"] == "pass" and summary["error"] is None, summary
        assert summary["timings"]["stepping"] == ("compiled" if native_option else "per-call")
    assert ((elsewhere / "results" / "test01_20Hz" / "trace.csv").read_bytes()
            == (elsewhere / "native_results" / "test01_20Hz" / "trace.csv").read_bytes())
    linearized = _run([hookload, "linearize", ROOT / "scenarios" / "test01_20Hz.toml"], cwd=elsewhere, env=env)
    assert "highest mode of interest" in linearized.stdout
    replayed = _run([hookload, "replay", "scenarios/trips/F-4.toml", "--out", elsewhere / "replay", "--no-progress"],
                    cwd=ROOT, env=env)
    assert replayed.stdout.startswith("F-4: 41 pulls;"), replayed.stdout
    assert not (tmp_path / "cache" / "hookload").exists()
