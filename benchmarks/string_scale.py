"""Speed against the number of string elements N, and the laboratory scenario end to end.

Part 1, the field string: the hook-load model of scenarios/field_mme2012_1000_elements.toml
(the Mme et al. 2012 string in a 3000 m J-well; 10 ms communication steps, 5 ms internal step)
with N = 10, 100, 1000 elements, pulled by the scenario's block profile over its first
``--seconds`` (rest, break-away, pull).  It is stepped directly as ``HookLoadModel`` and through
HookLoad.fmu, the pythonfmu build and the native build (``hookload build --native``), with
fmpy's FMI 2.0 co-simulation API.  Printed: microseconds per communication step, the real-time
factor, and the cost ratio N = 1000 / N = 10.

Part 2, the laboratory scenario scenarios/test01_20Hz.toml (1 ms communication steps, three
FMUs) run by the co-simulation master over ``--lab-seconds`` (the pythonfmu FMUs in its Python
loop, the native ones in its compiled loop): the real-time factor end to end,
the time inside each FMU's doStep and get/set calls, and the master's overhead ratios (loop
time / doStep time, and loop time / time inside the FMUs); for the pythonfmu FMUs and the native
ones, measured in the same run, with their ratio.
The pump FMU's doStep, a closed-form ramp, shows what one call into a Python FMU costs at least.

Part 3, the same laboratory system over ``--lab-seconds`` in a C host: tests/c_host/coupled_host.c
(compiled here with ``cc``), coupled as the master couples it (``hookload.cosim.c_coupling`` writes the
coupling; the trace is written as in part 2), with the native FMUs in a clean environment and with
the pythonfmu FMUs (libpython preloaded, PYTHONHOME and PYTHONPATH set): microseconds per step
and the real-time factor, and the ratios to part 2, all measured in the same run.

Usage (from the repository root):

    python benchmarks/string_scale.py
    python benchmarks/string_scale.py --seconds 4 --sizes 10 1000 --lab-seconds 5

This is a benchmark, not a test: it prints numbers and asserts nothing.  Accuracy at these
steps is tested in tests/test_physics.py and checked by the scenario's own reference.
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

import fmpy
from hookload.cosim import master
from hookload.cosim.c_coupling import embedded_python_environment, write_coupling
from hookload.fmus.build import ensure_fmus
from hookload.fmus.native_build import NATIVE_FOLDER, build_native_fmus
from hookload.scenarios.loading import parse
from hookload.scenarios.resolving import resolve
from hookload_physics import HookLoadModel
from hookload_physics.drive import cruise_velocity, pull_kinematics, pull_profile

ROOT = Path(__file__).resolve().parents[1]
FIELD = ROOT / "scenarios" / "field_mme2012_1000_elements.toml"
LAB = ROOT / "scenarios" / "test01_20Hz.toml"
COUPLED_HOST = ROOT / "tests" / "c_host" / "coupled_host.c"


def field_setup(n: int) -> tuple[dict, object, float]:
    """Hook-load parameters with N elements (BHA in proportion), the block profile, the step."""
    data = parse(FIELD).document.data
    parameters = dict(data["components"]["hookload"]["parameters"])
    parameters.update(element_count=n, bha_element_count=max(1, n * 50 // 1000), block_drive=2)
    block = data["components"]["block"]["parameters"]
    profile = pull_profile(block["start_time"], cruise_velocity(block["motor_frequency"], block["velocity_per_hz"]),
                           block["acceleration"], block["pull_distance"])
    return parameters, profile, data["simulation"]["step_s"]


def direct(n: int, seconds: float) -> float:
    """Microseconds per communication step of the model stepped in this process."""
    parameters, profile, step = field_setup(n)
    model = HookLoadModel(parameters)
    started = time.perf_counter()
    for k in range(round(seconds / step)):
        start, end = pull_kinematics(profile, k * step), pull_kinematics(profile, (k + 1) * step)
        model.advance(step, end.velocity, end.acceleration, 0.0, start.position)
        model.outputs()
    return (time.perf_counter() - started) / round(seconds / step) * 1e6


def through_fmu(fmu: Path, n: int, seconds: float) -> float:
    """Microseconds per communication step of HookLoad.fmu stepped through fmpy."""
    parameters, profile, step = field_setup(n)
    description = read_model_description(str(fmu))
    variables = {v.name: v for v in description.modelVariables}
    folder = extract(str(fmu), unzipdir=tempfile.mkdtemp(prefix="string_scale_"))
    slave = FMU2Slave(guid=description.guid, unzipDirectory=folder,
                      modelIdentifier=description.coSimulation.modelIdentifier, instanceName="hookload")
    setters = {"Real": slave.setReal, "Integer": slave.setInteger, "Boolean": slave.setBoolean,
               "String": slave.setString}
    inputs = [variables[name].valueReference for name in ("block_position", "block_velocity", "block_acceleration")]
    hook_load = [variables["hook_load"].valueReference]
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        for name, value in parameters.items():
            setters[variables[name].type]([variables[name].valueReference], [value])
        slave.exitInitializationMode()
        started = time.perf_counter()
        for k in range(round(seconds / step)):
            start, end = pull_kinematics(profile, k * step), pull_kinematics(profile, (k + 1) * step)
            slave.setReal(inputs, [start.position, end.velocity, end.acceleration])
            slave.doStep(k * step, step)
            slave.getReal(hook_load)
        return (time.perf_counter() - started) / round(seconds / step) * 1e6
    finally:
        slave.terminate()
        slave.freeInstance()
        shutil.rmtree(folder, ignore_errors=True)


def lab_end_to_end(seconds: float, fmu_paths: dict[str, Path]) -> master.RunResult:
    parsed = parse(LAB, [f"simulation.stop_time_s={seconds!r}"])
    scenario = resolve(parsed, {name: fmu_paths[name] for name in parsed.project_models})
    result = master.simulate(scenario)
    if result.failure is not None:
        raise SystemExit(f"the laboratory run failed: {result.failure}")
    return result


def compile_coupled_host(folder: Path) -> Path:
    program = folder / "coupled_host"
    headers = Path(fmpy.__file__).resolve().parent / "c-code"
    subprocess.run([os.environ.get("CC", "cc"), "-std=c11", "-D_POSIX_C_SOURCE=200809L", "-O2", "-I", str(headers),
                    "-o", str(program), str(COUPLED_HOST), "-ldl"], check=True)
    return program


def lab_in_c_host(program: Path, seconds: float, fmu_paths: dict[str, Path], environment: dict[str, str],
                  folder: Path) -> tuple[float, int, float]:
    """Seconds of the C host's stepping loop (the trace written to a file), the steps done and
    the communication step (s)."""
    parsed = parse(LAB, [f"simulation.stop_time_s={seconds!r}"])
    scenario = resolve(parsed, {name: fmu_paths[name] for name in parsed.project_models})
    unzipped = {name: extract(str(component.fmu), unzipdir=str(folder / name))
                for name, component in scenario.components.items()}
    coupling = write_coupling(scenario, unzipped, folder / "coupling.txt")
    result = subprocess.run([str(program), str(coupling), str(folder / "trace.txt")], capture_output=True,
                            text=True, env=environment)
    if result.returncode != 0:
        raise SystemExit(f"the C host failed (exit status {result.returncode}):\n{result.stderr}")
    _, steps, _, loop_s = result.stdout.split()
    return float(loop_s), int(steps), scenario.step


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10, 100, 1000], metavar="N")
    parser.add_argument("--seconds", type=float, default=8.0, help="simulated s of the field string (default: 8)")
    parser.add_argument("--lab-seconds", type=float, default=10.0, help="simulated s of the lab test (default: 10)")
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "build", metavar="DIR")
    args = parser.parse_args()
    fmus = ensure_fmus(args.fmu_dir)
    native = {path.stem: path for path in build_native_fmus(args.fmu_dir / NATIVE_FOLDER)}
    _, _, step = field_setup(min(args.sizes))
    rows = [(n, direct(n, args.seconds), through_fmu(fmus["HookLoad"], n, args.seconds),
             through_fmu(native["HookLoad"], n, args.seconds)) for n in args.sizes]
    print(f"field string ({FIELD.name}): {step * 1e3:g} ms communication steps, first {args.seconds:g} s")
    print(f"{'N':>6} {'direct us/step':>15} {'real-time':>10} {'FMU us/step':>12} {'real-time':>10} "
          f"{'native us/step':>15} {'real-time':>10}")
    for n, alone, fmu_cost, native_cost in rows:
        print(f"{n:6d} {alone:15.0f} {step * 1e6 / alone:9.1f}x {fmu_cost:12.0f} {step * 1e6 / fmu_cost:9.1f}x "
              f"{native_cost:15.0f} {step * 1e6 / native_cost:9.1f}x")
    (small, small_direct, small_fmu, small_native), (large, large_direct, large_fmu, large_native) = rows[0], rows[-1]
    print(f"cost ratio N={large} / N={small}: {large_direct / small_direct:.1f} direct, "
          f"{large_fmu / small_fmu:.1f} through the FMU, {large_native / small_native:.1f} through the native FMU")

    loops = {}
    for build, paths in (("pythonfmu", fmus), ("native", native)):
        run = lab_end_to_end(args.lab_seconds, paths)
        timings, steps = run.timings, run.steps_done
        loops[build] = timings.loop_s / steps
        print(f"\nlaboratory test 1 ({LAB.name}), {args.lab_seconds:g} s at {1e3 * run.simulated_s / steps:g} ms "
              f"steps, three {build} FMUs through the master:")
        print(f"  {timings.loop_s / steps * 1e6:.1f} us per step: {run.simulated_s / timings.loop_s:.1f}x real time "
              f"end to end")
        for name, spent in timings.do_step_s.items():
            print(f"  {name:9} doStep {spent / steps * 1e6:6.1f} us, get/set of its inputs and outputs "
                  f"{timings.exchange_s[name] / steps * 1e6:5.1f} us per step")
        print(f"  master overhead: loop / doStep time = {timings.overhead_ratio:.2f}; loop / time inside the FMUs "
              f"(doStep and get/set) = {timings.own_overhead_ratio:.2f}")
    speedup = loops["pythonfmu"] / loops["native"]
    print(f"\nlaboratory test 1 end to end: native {loops['native'] * 1e6:.1f} us per step, pythonfmu "
          f"{loops['pythonfmu'] * 1e6:.1f} us per step: the native FMUs run {speedup:.1f}x faster")

    python_environment = embedded_python_environment()
    hosted = {}
    with tempfile.TemporaryDirectory(prefix="string_scale_c_") as temporary:
        folder = Path(temporary)
        program = compile_coupled_host(folder)
        for build, paths, environment in (("native", native, {"PATH": os.defpath}),
                                          ("pythonfmu", fmus, python_environment)):
            if environment is None:
                print(f"\nC host, {build} FMUs: skipped, this Python has no shared libpython to preload")
                continue
            (folder / build).mkdir()
            loop_s, steps, step_s = lab_in_c_host(program, args.lab_seconds, paths, environment, folder / build)
            hosted[build] = loop_s / steps
            print(f"\nlaboratory test 1 ({LAB.name}), {args.lab_seconds:g} s, three {build} FMUs in the C host "
                  f"(tests/c_host/coupled_host.c):")
            print(f"  {hosted[build] * 1e6:.1f} us per step: {step_s / hosted[build]:.1f}x real time end to end; "
                  f"the Python master with the same FMUs takes {loops[build] / hosted[build]:.2f}x as long")
    if len(hosted) == 2:
        print(f"\nlaboratory test 1 in the C host: native {hosted['native'] * 1e6:.1f} us per step, pythonfmu "
              f"{hosted['pythonfmu'] * 1e6:.1f} us per step: the native FMUs run "
              f"{hosted['pythonfmu'] / hosted['native']:.1f}x faster")

if __name__ == "__main__":
    main()
