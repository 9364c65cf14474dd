"""Each FMU runs the code it ships, whatever else the process has loaded: the FMUs one after
another in either order (fmpy deletes each FMU's folder after its run), two versions of the
hook-load FMU alive at once, and a host whose own copy of the packages differs."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest

from conftest import FmuInstance

ROOT = Path(__file__).resolve().parents[1]

SIMULATE = """
import sys
from fmpy import simulate_fmu
for path in sys.argv[1:]:
    result = simulate_fmu(path, stop_time=0.05, output_interval=0.01)
    print(path.rsplit("/", 1)[-1], repr(float(result[result.dtype.names[1]][-1])))
"""


def _run(code: str, *arguments: str, environment: dict | None = None, cwd: Path | None = None) -> list[str]:
    result = subprocess.run([sys.executable, "-c", textwrap.dedent(code), *arguments], capture_output=True,
                            text=True, timeout=300, env=environment, cwd=cwd)
    assert result.returncode == 0, result.stderr[-2000:]
    return result.stdout.splitlines()


@pytest.mark.parametrize("order", [("HookLoad", "Pump", "BlockMotion", "HookLoad"),
                                   ("Pump", "BlockMotion", "HookLoad", "Pump")])
def test_fmus_one_after_another_in_one_process(built_fmus, order):
    alone = {name: _run(SIMULATE, str(built_fmus[name]))[0] for name in set(order)}
    together = _run(SIMULATE, *(str(built_fmus[name]) for name in order))
    assert together == [alone[name] for name in order]


def test_an_fmu_that_failed_first_runs_again_from_another_copy(built_fmus):
    """The master removes each run's copy of the FMUs, also after a failure, which can come
    before the model first needs its kernel."""
    code = f"""
        import sys
        from pathlib import Path
        from hookload.cosim import master
        from hookload.scenarios.loading import parse
        from hookload.scenarios.resolving import resolve
        fmus = {{name: Path(path) for name, path in zip(("HookLoad", "BlockMotion", "Pump"), sys.argv[1:])}}
        scenario = {str(ROOT / "scenarios" / "test01_20Hz.toml")!r}
        bad = master.simulate(resolve(parse(scenario, ["components.hookload.parameters.mu_static_bha=0.1",
                                                        "simulation.stop_time_s=0.1"]), fmus))
        print(bad.failure.reason)
        good = master.simulate(resolve(parse(scenario, ["simulation.stop_time_s=0.1"]), fmus))
        print(good.failure)
    """
    lines = _run(code, *(str(built_fmus[name]) for name in ("HookLoad", "BlockMotion", "Pump")))
    assert "parameter 'mu_static_bha' = 0.1" in lines[0]
    assert lines[1] == "None"


def _other_version(fmu: Path, folder: Path, offset_n: float) -> Path:
    """A copy of the hook-load FMU as another build would make it: its own build key, and
    physics whose indicated hook load is ``offset_n`` higher."""
    copy = folder / fmu.name
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(copy, "w", zipfile.ZIP_DEFLATED) as target:
        entry = source.read("resources/slavemodule.txt").decode()
        other = entry[:-4] + "beef"
        for item in source.infolist():
            data = source.read(item)
            name = item.filename
            if name == "resources/slavemodule.txt":
                data = other.encode()
            elif name == f"resources/{entry}.py":
                name = f"resources/{other}.py"
            elif name == "resources/hookload_physics/model.py":
                data += f"\n\n_outputs = HookLoadModel.outputs\nHookLoadModel.outputs = lambda self: " \
                        f"{{**_outputs(self), 'hook_load': _outputs(self)['hook_load'] + {offset_n!r}}}\n".encode()
            target.writestr(name, data)
    return copy


def test_two_versions_of_an_fmu_alive_in_one_process_each_run_their_own_physics(built_fmus, unzipped, tmp_path):
    from fmpy import extract, read_model_description

    other = _other_version(built_fmus["HookLoad"], tmp_path, 1000.0)
    folder, description = unzipped["HookLoad"]
    first = FmuInstance(folder, description, "first")
    second = FmuInstance(Path(extract(str(other), unzipdir=str(tmp_path / "other"))),
                         read_model_description(str(other)), "second")
    try:
        for instance in (first, second):
            instance.initialize(block_velocity=0.05)
        for _ in range(100):
            for instance in (first, second):
                instance.set(block_velocity=0.05)
                instance.step(0.001)
        (ours,), (theirs,) = first.get("hook_load"), second.get("hook_load")
        assert not first.errors() and not second.errors()
        assert theirs - ours == pytest.approx(1000.0, abs=1e-9)
        assert "hookload_physics" not in sys.modules or "resources" not in str(sys.modules["hookload_physics"].__file__)
    finally:
        first.free()
        second.free()


def test_a_host_with_its_own_copy_of_the_packages(built_fmus, tmp_path):
    stray = tmp_path / "stray"
    for package in ("hookload_physics", "fmu_base", "pythonfmu"):
        (stray / package).mkdir(parents=True)
        (stray / package / "__init__.py").write_text(f"raise ImportError('the host\\'s own {package}')\n")
    host = """
        import sys, types
        sys.modules["fmu_base"] = before = types.ModuleType("fmu_base")
        from fmpy import simulate_fmu
        for path in sys.argv[1:]:
            result = simulate_fmu(path, stop_time=0.05, output_interval=0.01)
            print(path.rsplit("/", 1)[-1], repr(float(result[result.dtype.names[1]][-1])))
        assert sys.modules["fmu_base"] is before and "hookload_physics" not in sys.modules
        try:
            import hookload_physics
        except ImportError as error:
            print(error)
    """
    order = [str(built_fmus[name]) for name in ("HookLoad", "Pump", "BlockMotion")]
    clean = _run(SIMULATE, *order)
    environment = {**os.environ, "PYTHONPATH": str(stray)}
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    lines = _run(host, *order, environment=environment, cwd=elsewhere)
    assert lines == [*clean, "the host's own hookload_physics"]
    shutil.rmtree(stray)
