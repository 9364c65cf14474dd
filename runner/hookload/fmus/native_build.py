"""Building the native FMUs: HookLoad, Pump and BlockMotion as FMI 2.0 co-simulation FMUs of plain C.

The native FMUs have no Python inside: their binary is the project's FMI layer
(``fmu_src/fmi_native/cosimulation.c``), the model's file (``fmu_src/hook_load/hook_load.c``,
``fmu_src/pump/pump.c``, ``fmu_src/block_motion/block_motion.c``) and the physics the pythonfmu
FMUs call through ctypes (``hookload_physics/``: the model's set-up and kernel for HookLoad,
the drives for the others), compiled for linux64 with the system's C compiler (``$CC``, else
``cc``) and, on request, cross-compiled for the other platforms of :mod:`.platforms` (Windows,
Linux on ARM, macOS) into the same FMU; every binary is read back and checked to be of its
platform's format and architectures and to export every FMI 2.0 co-simulation function.  The
FMU ships those sources, fmpy's FMI 2 headers and the generated
``model_variables.h`` under ``sources/``, listed in the model description, so that another
platform can build them (``fmpy.build.build_platform_binary``).  The linux64 wheel ships the
native FMUs built when it was built (``PREBUILT``): without a C compiler, a shipped FMU whose
build key is that of the present sources is copied instead of compiled.  The model description is the
pythonfmu build's, made from the same slave class and variable table (same value references,
units, ranges, descriptions and default experiment), declaring what the native binary does:
no execution tool, FMU state get/set and serialisation.
"""
from __future__ import annotations

import hashlib
import logging
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from ..atomic import write_with
from . import binary_formats, build, fmi3_description, model_description, platforms
from .build import FmuBuildError, FmuSource
from .platforms import HOST, PLATFORMS, Platform

log = logging.getLogger(__name__)

# The folder of DIR a build writes into, by FMI version (`hookload build --native [--fmi 3]`).
NATIVE_FOLDERS = {2: "native", 3: "native_fmi3"}
NATIVE_FOLDER = NATIVE_FOLDERS[2]
FMI_VERSIONS = tuple(NATIVE_FOLDERS)
# The native FMUs the wheel's build made (setup.py), in the installed package.
PREBUILT = Path(__file__).resolve().with_name("native_prebuilt")
LAYER_FILES = ("cosimulation.c", "cosimulation.h", "start_values.c", "start_values.h")
CLOSED_FORM_FILES = (*LAYER_FILES, "closed_form.c")   # models whose outputs are functions of time alone
CHECK_FILES = ("parameter_check.c", "parameter_check.h", "text.c", "text.h")   # the range check, messages
LAYOUT_FILES = ("layout.h",)   # the layout tables of the structures
DRIVE_FILES = ("drive.c", "drive.h", *LAYOUT_FILES, *CHECK_FILES)
MODEL_FILES = ("kernel.c", "kernel.h", "model.c", "model.h", "well.c", "well.h", "random_stream.c", "random_stream.h",
               *LAYOUT_FILES, *CHECK_FILES)
FMI_HEADERS = build.FMI2_HEADERS
# An FMI 3.0 build adds its front (cosimulation3.c) over the FMI 2.0 layer, whose functions it
# keeps out of the exports, and fmpy's FMI 3.0 headers.
FMI3_FILES = ("cosimulation3.c",)
FMI3_HEADERS = ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")
FMI3_FLAGS = ("-DHL_FMI3_FRONT",)
BUILD_DESCRIPTION = "buildDescription.xml"
GENERATED_HEADER = "model_variables.h"
# The physics' flags are the ctypes library's (hookload_physics.libraries.FLAGS), so that both builds
# compile drive.c alike, with the native build's own (platforms.NATIVE_FLAGS).
_C_TYPES = {"Real": "HL_REAL", "Integer": "HL_INTEGER", "Boolean": "HL_BOOLEAN", "String": "HL_STRING"}
_C_CAUSALITIES = {"parameter": "HL_PARAMETER", "input": "HL_INPUT", "output": "HL_OUTPUT"}
_CO_SIMULATION = {
    "needsExecutionTool": "false", "canHandleVariableCommunicationStepSize": "true",
    "canInterpolateInputs": "false", "canBeInstantiatedOnlyOncePerProcess": "false",
    "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true",
    "canNotUseMemoryManagementFunctions": "true", "providesDirectionalDerivative": "false",
}


@dataclass(frozen=True)
class NativeSource:
    """One native FMU: its pythonfmu source (slave class and variable table), its model file, the
    files of the FMI layer (``fmi_native``) and of ``hookload_physics`` it is built with."""

    fmu: FmuSource
    model_file: str
    layer_files: tuple[str, ...]
    physics_files: tuple[str, ...]

    @property
    def model_name(self) -> str:
        return self.fmu.model_name

    def fmu_path(self, out_dir: Path) -> Path:
        return Path(out_dir) / f"{self.model_name}.fmu"


NATIVE_SOURCES = tuple(NativeSource(next(s for s in build.FMU_SOURCES if s.model_name == name), model_file,
                                    layer, files) for name, model_file, layer, files in (
    ("HookLoad", "hook_load/hook_load.c", LAYER_FILES, MODEL_FILES),
    ("Pump", "pump/pump.c", CLOSED_FORM_FILES, DRIVE_FILES),
    ("BlockMotion", "block_motion/block_motion.c", CLOSED_FORM_FILES, DRIVE_FILES),
))


def _source_files(source: NativeSource, fmi_version: int = 2) -> list[tuple[str, Path]]:
    """The files of ``sources/`` but the generated ones, as (name inside sources/, file)."""
    physics = build.package_folder("hookload_physics")
    if physics is None:
        raise FmuBuildError("the package hookload_physics is not installed; reinstall hookload")
    headers = build.FMI2_HEADER_FOLDER
    model = build.SOURCE_ROOT / source.model_file
    layer = (*source.layer_files, *(FMI3_FILES if fmi_version == 3 else ()))
    return ([(name, build.SOURCE_ROOT / "fmi_native" / name) for name in layer]
            + [(model.name, model)] + [(name, physics / name) for name in source.physics_files]
            + [(name, headers / name) for name in (*FMI_HEADERS, *(FMI3_HEADERS if fmi_version == 3 else ()))])


def build_key(source: NativeSource, fmi_version: int = 2) -> str:
    """SHA-256 over everything the native FMU is made from: its C sources and headers, the slave
    script (the variable table), this build code, the platforms' compilers and flags.  The
    platforms an FMU holds are told by its binaries/ (:func:`fmu_platforms`)."""
    from hookload_physics.libraries import FLAGS
    digest = hashlib.sha256(f"native FMI {fmi_version}; {' '.join((*FLAGS, *platforms.NATIVE_FLAGS))}\n".encode())
    files = [*_source_files(source, fmi_version), (source.fmu.script, source.fmu.script_path),
             *((Path(module.__file__).name, Path(module.__file__)) for module in
               (sys.modules[__name__], model_description, fmi3_description, platforms, binary_formats))]
    for label, path in files:
        digest.update(f"{label}\0".encode() + path.read_bytes() + b"\0")
    return digest.hexdigest()


def fmu_platforms(fmu: Path) -> tuple[str, ...]:
    """The platforms an FMU holds a binary for (by their FMI 2.0 or 3.0 folder of binaries/), in
    the order of :data:`PLATFORMS`; empty if the file is missing or not an FMU."""
    try:
        with zipfile.ZipFile(fmu) as archive:
            folders = {name.split("/")[1] for name in archive.namelist() if name.startswith("binaries/")}
    except (OSError, zipfile.BadZipFile):
        return ()
    return tuple(name for name, platform in PLATFORMS.items()
                 if name in folders or folders.issuperset(platform.fmi3_folders))


def is_current(source: NativeSource, out_dir: Path, platform_names: tuple[str, ...] = (HOST,),
               fmi_version: int = 2) -> bool:
    """True if ``out_dir`` holds the native FMU built from the present sources for exactly
    ``platform_names``."""
    path = source.fmu_path(out_dir)
    return build.stored_build_key(path) == build_key(source, fmi_version) and fmu_platforms(path) == platform_names


def cosimulation_functions(fmi_version: int = 2) -> tuple[str, ...]:
    """The functions a co-simulation FMU exports: for FMI 2.0 those fmpy's ``fmi2Functions.h``
    declares, less its "Functions for FMI2 for Model Exchange"; for FMI 3.0 every function of
    ``fmi3Functions.h`` (importers load them all)."""
    if fmi_version == 3:
        header = (build.FMI2_HEADER_FOLDER / "fmi3Functions.h").read_text()
        return tuple(re.findall(r"FMI3_Export\s+fmi3\w+TYPE\s+(fmi3\w+);", header))
    header = (build.FMI2_HEADER_FOLDER / "fmi2Functions.h").read_text()
    declarations = header[header.rindex("Common Functions"):]
    common, rest = declarations.split("Functions for FMI2 for Model Exchange")
    _, cosimulation = rest.split("Functions for FMI2 for Co-Simulation")
    return tuple(re.findall(r"FMI2_Export\s+fmi2\w+TYPE\s+(fmi2\w+);", common + cosimulation))


def _c_string(text: str) -> str:
    if any(not (" " <= character <= "~") for character in text):
        raise FmuBuildError(f"{text!r}: the native build writes printable ASCII text into C only")
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _c_number(value: float | None) -> str:
    return "0.0" if value is None else float(value).hex()


def variables_header(model_name: str, guid: str, variables) -> str:
    """``model_variables.h``: the variable table in C (value reference = row), made from the
    slave's ``VARIABLES``."""
    rows, references = [], []
    for reference, variable in enumerate(variables):
        if variable.type not in _C_TYPES:
            raise FmuBuildError(f"{model_name}: variable '{variable.name}' is of type {variable.type}; the native "
                                f"build handles {' and '.join(_C_TYPES)} variables only")
        real_start = None if variable.type == "String" or variable.start is None else float(variable.start)
        string_start = variable.start if variable.type == "String" else ""
        rows.append(f"    {{{_c_string(variable.name)}, {_C_TYPES[variable.type]}, "
                    f"{_C_CAUSALITIES[variable.causality]}, {_c_number(real_start)}, {_c_string(string_start)}, "
                    f"{int(variable.minimum is not None)}, {_c_number(variable.minimum)}, "
                    f"{int(variable.above is not None)}, {_c_number(variable.above)}, "
                    f"{int(variable.maximum is not None)}, {_c_number(variable.maximum)}, "
                    f"{_c_string(variable.unit)}, {_c_string(variable.accepted())}}},")
        references.append(f"#define VR_{variable.name.upper()} {reference}")
    return "\n".join([
        f"/* The variable table of {model_name}, generated by `hookload build --native` from the slave's",
        "   VARIABLES (fmu_base.Variable); numbers as C99 hexadecimal literals, exactly the table's. */",
        "#ifndef HOOKLOAD_MODEL_VARIABLES_H", "#define HOOKLOAD_MODEL_VARIABLES_H", "",
        f"#define HL_MODEL_NAME {_c_string(model_name)}", f"#define HL_GUID {_c_string(guid)}",
        f"#define HL_VARIABLE_COUNT {len(variables)}", "", *references, "",
        "static const hl_variable HL_VARIABLES[HL_VARIABLE_COUNT] = {", *rows, "};", "", "#endif", ""])


def native_model_description(source: NativeSource, slave: type, key: str) -> bytes:
    """The pythonfmu build's model description of ``slave`` (same variables and value
    references, completed from the variable table), declaring the native binary's
    capabilities and listing the C sources."""
    stock = slave(instance_name="modelDescription", resources=None).to_xml()
    completed = model_description.complete_model_description(
        ET.tostring(stock), slave.VARIABLES, getattr(slave, "DEFAULT_EXPERIMENT", None), key)
    root = ET.fromstring(completed)
    root.set("generationTool", "hookload native build (FMI layer fmu_src/fmi_native)")
    co_simulation = root.find("CoSimulation")
    for name, value in _CO_SIMULATION.items():
        co_simulation.set(name, value)
    files = ET.Element("SourceFiles")
    for name, _ in _source_files(source):
        if name.endswith(".c"):
            ET.SubElement(files, "File", name=name)
    co_simulation.insert(0, files)
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def _compile_slice(sources: Path, platform: Platform, architecture: str, compiler: list[str], output: Path,
                   fmi_version: int) -> Path:
    """One compiler run: the C files of ``sources`` into ``output`` for one architecture of
    ``platform``; the compiler's warnings are logged."""
    from hookload_physics.libraries import FLAGS
    output.parent.mkdir(parents=True, exist_ok=True)
    command = [*compiler, *FLAGS, *platforms.NATIVE_FLAGS, *platform.flags, *(FMI3_FLAGS if fmi_version == 3 else ()),
               "-I", str(sources),
               "-o", str(output), *sorted(str(path) for path in sources.glob("*.c")), "-lm"]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise FmuBuildError(f"compiling the native FMU for {platform.name} ({architecture}) failed:\n"
                            f"{' '.join(command)}\n{result.stderr}")
    if result.stderr.strip():
        log.warning("compiling %s for %s (%s):\n%s", output.name, platform.name, architecture, result.stderr)
    return output


def compile_binaries(sources: Path, binaries: list[tuple[str, tuple[str, ...], Path]], fmi_version: int = 2) -> None:
    """The binaries (platform, its architectures in the file, file) of the C files in ``sources``:
    one compiler run per architecture, side by side (each is a process of its own), the slices of
    a universal Mach-O joined; each binary checked (:func:`platforms.binary_problems`)."""
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        slices = [[pool.submit(_compile_slice, sources, PLATFORMS[name], architecture, compiler,
                               binary if len(architectures) == 1 else binary.with_name(f"{binary.name}.{architecture}"),
                               fmi_version)
                   for architecture, compiler in platforms.compiler_commands(PLATFORMS[name])
                   if architecture in architectures]
                  for name, architectures, binary in binaries]
        built = [[future.result() for future in futures] for futures in slices]
    for (name, architectures, binary), files in zip(binaries, built):
        if len(files) > 1:
            binary_formats.write_universal(files, binary)
        problems = platforms.binary_problems(PLATFORMS[name], binary, cosimulation_functions(fmi_version),
                                             architectures)
        if problems:
            raise FmuBuildError(f"the native FMU's {name} binary {binary.parent.name}/{binary.name} is not what "
                                f"{name} needs: {'; '.join(problems)}")


def _build_one(source: NativeSource, out_dir: Path, work_dir: Path, platform_names: tuple[str, ...],
               fmi_version: int) -> Path:
    slave = build.slave_class(source.fmu)
    key = build_key(source, fmi_version)
    description = native_model_description(source, slave, key)
    guid = ET.fromstring(description).get("guid")
    folder = work_dir / source.model_name
    sources = folder / "sources"
    sources.mkdir(parents=True)
    files = _source_files(source, fmi_version)
    for name, path in files:
        (sources / name).write_bytes(path.read_bytes())
    (sources / GENERATED_HEADER).write_text(variables_header(source.model_name, guid, slave.VARIABLES))
    if fmi_version == 3:
        description = fmi3_description.fmi3_model_description(description)
        (sources / BUILD_DESCRIPTION).write_bytes(fmi3_description.build_description(
            source.model_name, [name for name, _ in files if name.endswith(".c")]))
    # FMI 2.0: a folder per platform (darwin64 one universal dylib); FMI 3.0: one per architecture.
    binaries = []
    for name in platform_names:
        platform = PLATFORMS[name]
        targets = (zip(platform.fmi3_folders, ((architecture,) for architecture in platform.architectures))
                   if fmi_version == 3 else [(name, platform.architectures)])
        binaries += [(name, architectures, folder / "binaries" / binary_folder / platform.library_name(source.model_name))
                     for binary_folder, architectures in targets]
    compile_binaries(sources, binaries, fmi_version)
    finished = work_dir / f"{source.model_name}.fmu"
    with zipfile.ZipFile(finished, "w", zipfile.ZIP_DEFLATED) as fmu:
        fmu.writestr("modelDescription.xml", description)
        for _, _, binary in binaries:
            fmu.write(binary, f"binaries/{binary.parent.name}/{binary.name}")
        for path in sorted(sources.iterdir()):
            fmu.write(path, f"sources/{path.name}")
    target = source.fmu_path(out_dir)
    # Copied beside the target and renamed there: the work folder may lie on another file system.
    write_with(target, lambda temporary: shutil.copyfile(finished, temporary))
    return target


def build_native_fmus(out_dir: str | Path = Path("build") / NATIVE_FOLDER, *, force: bool = False,
                      platform_names: tuple[str, ...] = (HOST,), fmi_version: int = 2) -> list[Path]:
    """Build the native HookLoad.fmu, Pump.fmu and BlockMotion.fmu into ``out_dir`` with a binary for
    each of ``platform_names`` (names of :data:`PLATFORMS`); return their paths.  An FMU whose
    stored build key matches its sources and that holds those platforms is kept unless ``force``
    is given; for the host platform alone without a C compiler, the package's own FMI 2.0 FMUs
    (``PREBUILT``) are copied where their build key matches.  ``fmi_version`` 3 builds FMI 3.0
    co-simulation FMUs.  A missing cross compiler is reported before anything is built."""
    if not (sys.platform.startswith("linux") and platform.machine() == "x86_64"):
        raise FmuBuildError(f"the native FMUs are built on {HOST} (x86-64 Linux); on {sys.platform} "
                            f"{platform.machine()} build the sources/ of a native FMU "
                            "(fmpy.build.build_platform_binary)")
    if fmi_version not in FMI_VERSIONS:
        raise FmuBuildError(f"FMI version {fmi_version!r}: the native FMUs are built for FMI "
                            f"{' or '.join(map(str, FMI_VERSIONS))}")
    platform_names = tuple(name for name in PLATFORMS if name in platform_names)
    host_only = platform_names == (HOST,) and fmi_version == 2
    out_dir = Path(out_dir)
    stale = [source for source in NATIVE_SOURCES
             if force or not is_current(source, out_dir, platform_names, fmi_version)]
    if not (host_only and build._compiler() is None and all(is_current(source, PREBUILT) for source in stale)):
        for name in platform_names if stale else ():
            platforms.compiler_commands(PLATFORMS[name])
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    with tempfile.TemporaryDirectory(prefix="hookload_native_") as work:
        for source in NATIVE_SOURCES:
            if source not in stale:
                log.info("%s: up to date (%s)", source.fmu_path(out_dir), ", ".join(platform_names))
            elif host_only and build._compiler() is None and is_current(source, PREBUILT):
                shutil.copyfile(source.fmu_path(PREBUILT), source.fmu_path(out_dir))
                log.info("%s: copied from the package, built with it from the same sources (%s)",
                         source.fmu_path(out_dir), HOST)
            else:
                log.info("%s: built for %s", _build_one(source, out_dir, Path(work), platform_names, fmi_version),
                         ", ".join(f"{name} ({PLATFORMS[name].runs_on})" for name in platform_names))
            paths.append(source.fmu_path(out_dir))
    return paths


def native_fmu_paths(out_dir: str | Path, names, fmi_version: int = 2) -> dict[str, Path]:
    """The native FMUs ``names`` (model identifiers) built in ``out_dir``/native (FMI 2.0) or
    ``out_dir``/native_fmi3 (FMI 3.0), by model identifier.  Raises :class:`FmuBuildError` naming
    what to run if one is unknown, missing or built from other sources."""
    known = {source.model_name: source for source in NATIVE_SOURCES}
    unknown = [name for name in names if name not in known]
    if unknown:
        raise FmuBuildError(f"no native build of {', '.join(unknown)}; native FMUs: {', '.join(known)}")
    folder = Path(out_dir) / NATIVE_FOLDERS[fmi_version]
    command = f"hookload build --native{' --fmi 3' if fmi_version == 3 else ''} --out {out_dir}"
    paths = {}
    for name in names:
        path = known[name].fmu_path(folder)
        if not path.is_file():
            raise FmuBuildError(f"{path} does not exist: run `{command}` first")
        if build.stored_build_key(path) != build_key(known[name], fmi_version) or HOST not in fmu_platforms(path):
            raise FmuBuildError(f"{path} was built from other sources: run `{command}` to rebuild it")
        paths[name] = path
    return paths
