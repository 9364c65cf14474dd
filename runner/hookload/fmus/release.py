"""A release bundle of the native FMUs in the layout fmi-standard.org asks exporters for.

The FMI cross-check (modelica/fmi-cross-check, whose rules the "tools" page of fmi-standard.org
took over) files each exported FMU as ``fmus/<FMI version>/cs/<platform>/<tool>/<tool
version>/<model>/`` with ``<model>.fmu``, its reference result ``<model>_ref.csv`` (time first,
then variables of the FMU by name, time non-decreasing), the inputs it was computed from
``<model>_in.csv`` where the model has inputs, the simulation options ``<model>_ref.opt``
(``StepSize``, ``StartTime``, ``StopTime``, ``RelTol``) and a ReadMe naming how the result was
made, the validators used and the importers it ran in; an FMU at most 10 MB, any other file at
most 1 MB.  :func:`bundle_problems` checks a bundle against those rules as the cross-check's own
``validate_repo.py`` does.

HookLoad's inputs are the block motion and pump flow of the BlockMotion and Pump FMUs with
their default parameters (the laboratory system's drive, open loop), at every communication
step, so that an importer that holds each row's value over the step gives the same result.

Every reference is computed at the communication step its options file gives (fmpy's
``simulate_fmu`` steps a co-simulation FMU at its output interval, so it is run with the output
interval at that step and the result kept every :data:`OUTPUT_INTERVAL_S`), with the x86_64
Linux binary.  A bundle has a folder for every platform the FMUs carry a binary for, by the
FMI version's names (FMI 2.0 ``linux64``, ...; FMI 3.0 the platform tuples ``x86_64-linux``,
...), each with the same files.  The cross-check's rules recommend at most 10 variables in a
reference result: HookLoad's has the 10 of its 16 outputs in :data:`REFERENCE_VARIABLES`.
"""
from __future__ import annotations

import importlib.metadata
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from .build import FmuBuildError
from .native_build import NATIVE_SOURCES, fmu_platforms, native_fmu_paths
from .platforms import PLATFORMS

TOOL = "hookload"
STOP_S = 5.0                # the reference's end: the default pull has started (at 1 s) and broken away
OUTPUT_INTERVAL_S = 0.01    # of the reference result
REL_TOL = 1e-4              # required by the options file; the fixed-step FMUs take no tolerance
MAX_FMU_BYTES = 10e6
MAX_FILE_BYTES = 1e6
MAX_REFERENCE_VARIABLES = 10   # the cross-check's recommendation for a reference result
_HOST_FOLDER = {2: "linux64", 3: "x86_64-linux"}   # the binary the references are computed with
# The outputs in a model's reference (all of Pump's and BlockMotion's).  HookLoad's: the measured
# hook load and deadline tension, the string's top force, motion and stick-slip, and the forces
# along it; left out are those that follow from these and the parameters (bit depth, the top
# spring's stretch and length, string_stuck) and the nearly constant weight and pressure forces.
REFERENCE_VARIABLES = {"HookLoad": ("hook_load", "deadline_tension", "string_top_force", "hook_position",
                                    "string_travel", "string_top_velocity", "bit_velocity", "friction_force",
                                    "fluid_drag_force", "stuck_element_count")}
# HookLoad's inputs: (input, the drive FMU and output it is taken from).
_HOOK_INPUTS = (("block_velocity", "BlockMotion", "block_velocity"),
                ("block_position", "BlockMotion", "block_position"),
                ("block_acceleration", "BlockMotion", "block_acceleration"),
                ("pump_flow_rate", "Pump", "pump_flow_rate"))


def _version() -> str:
    return importlib.metadata.version("hookload")


def _options(description) -> dict[str, float]:
    experiment = description.defaultExperiment
    return {"StepSize": float(experiment.stepSize), "StartTime": 0.0,
            "StopTime": min(STOP_S, float(experiment.stopTime)), "RelTol": REL_TOL}


def _simulate(fmu: Path, options: dict[str, float], inputs=None, outputs=None) -> np.ndarray:
    """The FMU's result at every communication step of ``options`` (fmpy's co-simulation steps
    at the output interval)."""
    from fmpy import simulate_fmu
    return simulate_fmu(str(fmu), start_time=options["StartTime"], stop_time=options["StopTime"],
                        step_size=options["StepSize"], output_interval=options["StepSize"], input=inputs,
                        output=outputs, validate=True)


def reference_result(fmu: Path, options: dict[str, float], inputs=None, outputs=None) -> np.ndarray:
    """The reference: the result at the options' communication step, every :data:`OUTPUT_INTERVAL_S`."""
    steps_per_row = max(1, round(OUTPUT_INTERVAL_S / options["StepSize"]))
    return _simulate(fmu, options, inputs, outputs)[::steps_per_row]


def _hook_inputs(fmus: dict[str, Path], options: dict[str, float]) -> np.ndarray:
    """HookLoad's inputs at each of its communication steps, from the drive FMUs run at that step."""
    drives = {name: _simulate(fmus[name], options) for name in ("BlockMotion", "Pump")}
    time_s = drives["BlockMotion"]["time"]
    rows = np.zeros(len(time_s), dtype=[("time", float)] + [(name, float) for name, _, _ in _HOOK_INPUTS])
    rows["time"] = time_s
    for name, drive, output in _HOOK_INPUTS:
        rows[name] = drives[drive][output]
    return rows


def _numeric(result: np.ndarray) -> np.ndarray:
    """The result with Boolean columns as 0 and 1: the cross-check's CSV files hold numbers."""
    return result.astype([(name, np.int64 if result.dtype[name] == np.bool_ else result.dtype[name])
                          for name in result.dtype.names])


def platform_folders(fmu: Path, fmi_version: int) -> tuple[str, ...]:
    """The bundle's platform folders of an FMU: its platforms by the FMI version's names (FMI 3.0:
    the platform tuples, two for darwin64), the reference's platform first."""
    folders = [folder for name in fmu_platforms(fmu)
               for folder in ((name,) if fmi_version == 2 else PLATFORMS[name].fmi3_folders)]
    host = _HOST_FOLDER[fmi_version]
    return tuple(sorted(folders, key=lambda folder: folder != host))


def _readme(model: str, description, fmi_version: int, platforms: tuple[str, ...], options: dict[str, float],
            has_inputs: bool, columns: tuple[str, ...], problems: list) -> str:
    import fmpy
    fmpy_version = fmpy.__version__
    inputs = (f"from the inputs `{model}_in.csv` (the block motion and pump flow of this release's BlockMotion "
              "and Pump with their default parameters, at every communication step)" if has_inputs
              else "with the default parameters (the model has no inputs)")
    outputs = [v.name for v in description.modelVariables if v.causality == "output"]
    chosen = (f"every output ({', '.join(columns)})" if len(columns) == len(outputs) else
              f"{len(columns)} of its {len(outputs)} outputs ({', '.join(columns)}: the cross-check's rules "
              f"recommend at most {MAX_REFERENCE_VARIABLES} variables; the others follow from these and the "
              "parameters, or stay nearly constant)")
    steps_per_row = max(1, round(OUTPUT_INTERVAL_S / options["StepSize"]))
    stepping = (f"stepping at that step and keeping every {steps_per_row}th row" if steps_per_row > 1
                else "stepping at that step")
    return "\n".join([
        f"# {model} (FMI {description.fmiVersion} co-simulation), {TOOL} {_version()}", "",
        description.description or "", "",
        f"- Binaries: {', '.join(platforms)} (built from the C sources under `sources/`, which build on other "
        "platforms too). Every platform's folder of this release holds the same files.",
        f"- Reference result `{model}_ref.csv`: {chosen}, each {OUTPUT_INTERVAL_S:g} s from "
        f"{options['StartTime']:g} s to {options['StopTime']:g} s at a communication step of "
        f"{options['StepSize']:g} s (`{model}_ref.opt`; RelTol is required by the file's format, the FMU steps "
        f"without a tolerance), computed with FMPy {fmpy_version} `simulate_fmu` {stepping}, with the "
        f"{_HOST_FOLDER[fmi_version]} binary, {inputs}.",
        f"- Validated with FMPy {fmpy_version} `fmpy.validation.validate_fmu`: "
        f"{'no problem' if not problems else '; '.join(problems)}; and against the FMI cross-check's rules "
        "(file sizes, CSV columns named after the FMU's variables, time non-decreasing, options readable by "
        "`fmpy.util.read_ref_opt_file`).",
        f"- Importers: FMPy {fmpy_version} (`simulate_fmu`, this reference). The project's test suite runs this "
        "release in fmusim 0.0.39 (Reference-FMUs), which reproduces the reference from these options"
        + (" and inputs" if has_inputs else "") + " to the 16 digits it writes"
        + ("" if fmi_version != 2 else
           ", and in the FMU Compliance Checker (FMI Library 2.0.3), which reproduces it bit for bit" if not has_inputs
           else ", and in the FMU Compliance Checker (FMI Library 2.0.3), which interpolates the inputs linearly at "
           "its own summed communication points (up to 4e-13 s off the rows), which stick-slip makes a difference "
           "of about 0.015 N in the hook load")
        + f"; it runs the native FMI {fmi_version}.0 FMUs in its own co-simulation master (`hookload run`)"
        + (", in libcosim (libcosimpy 0.0.6, from SSP packages and from its C library), in FMPy's SSP simulation, "
           "in the container FMU of `hookload export-fmu`, and in the C hosts of `tests/c_host/` on Linux and, for the win64 and "
           "aarch64-linux binaries, under Wine and qemu-user (docs/guide/platforms.md)" if fmi_version == 2 else "")
        + ".", ""])


def bundle_problems(model_folder: Path) -> list[str]:
    """What breaks the FMI cross-check's rules in one model's folder of a bundle (sizes, the
    model description, the options file, the CSV files' columns and time); empty if nothing."""
    from fmpy import read_model_description
    from fmpy.util import read_ref_opt_file

    model = model_folder.name
    problems = []
    for path in sorted(model_folder.iterdir()):
        limit = MAX_FMU_BYTES if path.suffix == ".fmu" else MAX_FILE_BYTES
        if path.stat().st_size > limit:
            problems.append(f"{path.name} is larger than {limit / 1e6:g} MB")
    try:
        description = read_model_description(str(model_folder / f"{model}.fmu"), validate=True,
                                             validate_variable_names=True, validate_model_structure=True)
    except Exception as error:
        return [*problems, f"{model}.fmu: {error}"]
    if model_folder.parents[4].name != description.fmiVersion or description.coSimulation is None:
        problems.append(f"{model}.fmu is not an FMI {model_folder.parents[4].name} co-simulation FMU")
    try:
        read_ref_opt_file(str(model_folder / f"{model}_ref.opt"))
    except Exception as error:
        problems.append(f"{model}_ref.opt: {error}")
    names = {v.name for v in description.modelVariables}
    for suffix, required in (("_in.csv", False), ("_ref.csv", True)):
        path = model_folder / f"{model}{suffix}"
        if not path.is_file():
            if required:
                problems.append(f"{path.name} is missing")
            continue
        table = np.genfromtxt(path, delimiter=",", names=True, deletechars="")
        columns = table.dtype.names
        if columns[0] != "time" or np.any(np.diff(table["time"]) < 0):
            problems.append(f"{path.name}: the first column must be a non-decreasing time")
        unknown = [name for name in columns[1:] if name not in names]
        if unknown:
            problems.append(f"{path.name}: {', '.join(unknown)} are not variables of {model}.fmu")
    return problems


def export_release(fmu_dir: str | Path, out_dir: str | Path, fmi_version: int = 2) -> list[Path]:
    """Write the release bundle of the native FMUs built in ``fmu_dir`` (``hookload build
    --native [--fmi 3]``) into ``out_dir``, a folder per platform the FMUs carry; return the
    model folders, the reference's platform first.  Every model's files are made and checked
    before any is put in place; each platform's tool version folder is written whole (a previous
    one is replaced)."""
    from fmpy import read_model_description
    from fmpy.util import write_csv
    from fmpy.validation import validate_fmu

    names = [source.model_name for source in NATIVE_SOURCES]
    fmus = native_fmu_paths(fmu_dir, names, fmi_version)
    platforms = platform_folders(fmus["HookLoad"], fmi_version)
    cs_folder = Path(out_dir) / "fmus" / f"{fmi_version}.0" / "cs"
    (cs_folder / platforms[0] / TOOL).mkdir(parents=True, exist_ok=True)    # staged as deep as a version
    staging = Path(tempfile.mkdtemp(prefix=f".{_version()}_", dir=cs_folder / platforms[0] / TOOL))
    try:
        hook_options = _options(read_model_description(str(fmus["HookLoad"])))
        for model in names:
            folder = staging / model
            folder.mkdir()
            description = read_model_description(str(fmus[model]))
            options = hook_options if model == "HookLoad" else _options(description)
            shutil.copyfile(fmus[model], folder / f"{model}.fmu")
            inputs = _hook_inputs(fmus, hook_options) if model == "HookLoad" else None
            if inputs is not None:
                write_csv(folder / f"{model}_in.csv", inputs)
            columns = REFERENCE_VARIABLES.get(model) or tuple(v.name for v in description.modelVariables
                                                              if v.causality == "output")
            result = reference_result(fmus[model], options, inputs, list(columns))
            write_csv(folder / f"{model}_ref.csv", _numeric(result))
            (folder / f"{model}_ref.opt").write_text("".join(f"{key},{value!r}\n" for key, value in options.items()))
            problems = [str(problem) for problem in validate_fmu(str(fmus[model]))]
            (folder / "ReadMe.md").write_text(_readme(model, description, fmi_version, platforms, options,
                                                      inputs is not None, columns, problems))
            problems += bundle_problems(folder)
            carried = platform_folders(fmus[model], fmi_version)
            if carried != platforms:
                problems.append(f"{model}.fmu carries binaries for {', '.join(carried)}, HookLoad.fmu for "
                                f"{', '.join(platforms)}: build them together")
            if problems:
                raise FmuBuildError(f"the release of {model} breaks the rules: {'; '.join(problems)}")
        for platform in platforms:
            version_folder = cs_folder / platform / TOOL / _version()
            version_folder.parent.mkdir(parents=True, exist_ok=True)
            copy = Path(tempfile.mkdtemp(prefix=f".{_version()}_", dir=version_folder.parent))
            try:
                for model in names:
                    shutil.copytree(staging / model, copy / model)
                if version_folder.exists():
                    shutil.rmtree(version_folder)
                os.replace(copy, version_folder)
            finally:
                shutil.rmtree(copy, ignore_errors=True)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return [cs_folder / platform / TOOL / _version() / model for platform in platforms for model in names]
