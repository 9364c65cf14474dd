"""Building the native FMUs: HookLoad, Pump and BlockMotion as FMI 2.0 co-simulation FMUs of plain C.

The native FMUs have no Python inside: their binary is the project's FMI layer
(``fmu_src/fmi_native/cosimulation.c``), the model's file (``fmu_src/hook_load/hook_load.c``,
``fmu_src/pump/pump.c``, ``fmu_src/block_motion/block_motion.c``) and the physics the pythonfmu
FMUs call through ctypes (``hookload_physics/``: the model's set-up and kernel for HookLoad,
the drives for the others), compiled with the system's C compiler (``$CC``, else ``cc``) for
linux64.  The FMU ships those sources, fmpy's FMI 2 headers and the generated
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
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path

from ..atomic import write_with
from . import build, model_description
from .build import FmuBuildError, FmuSource

log = logging.getLogger(__name__)

PLATFORM = "linux64"
NATIVE_FOLDER = "native"
# The native FMUs the wheel's build made (setup.py), in the installed package.
PREBUILT = Path(__file__).resolve().with_name("native_prebuilt")
LAYER_FILES = ("cosimulation.c", "cosimulation.h")
CLOSED_FORM_FILES = (*LAYER_FILES, "closed_form.c")   # models whose outputs are functions of time alone
CHECK_FILES = ("parameter_check.c", "parameter_check.h", "text.c", "text.h")   # the range check, messages
LAYOUT_FILES = ("layout.h",)   # the layout tables of the structures
DRIVE_FILES = ("drive.c", "drive.h", *LAYOUT_FILES, *CHECK_FILES)
MODEL_FILES = ("kernel.c", "kernel.h", "model.c", "model.h", "well.c", "well.h", "random_stream.c", "random_stream.h",
               *LAYOUT_FILES, *CHECK_FILES)
FMI_HEADERS = build.FMI2_HEADERS
GENERATED_HEADER = "model_variables.h"
# The physics' flags are the ctypes library's (hookload_physics.libraries.FLAGS), so that both builds
# compile drive.c alike; the FMI layer's own symbols stay inside the binary.
EXTRA_FLAGS = ("-fvisibility=hidden",)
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


def _source_files(source: NativeSource) -> list[tuple[str, Path]]:
    """The files of ``sources/`` but the generated header, as (name inside sources/, file)."""
    physics = build.package_folder("hookload_physics")
    if physics is None:
        raise FmuBuildError("the package hookload_physics is not installed; reinstall hookload")
    headers = build.FMI2_HEADER_FOLDER
    model = build.SOURCE_ROOT / source.model_file
    return ([(name, build.SOURCE_ROOT / "fmi_native" / name) for name in source.layer_files]
            + [(model.name, model)] + [(name, physics / name) for name in source.physics_files]
            + [(name, headers / name) for name in FMI_HEADERS])


def build_key(source: NativeSource) -> str:
    """SHA-256 over everything the native FMU is made from: its C sources and headers, the slave
    script (the variable table), this build code and the compiler flags."""
    from hookload_physics.libraries import FLAGS
    digest = hashlib.sha256(f"native {PLATFORM}; {' '.join((*FLAGS, *EXTRA_FLAGS))}\n".encode())
    files = [*_source_files(source), (source.fmu.script, source.fmu.script_path),
             ("native_build.py", Path(__file__)), ("model_description.py", Path(model_description.__file__))]
    for label, path in files:
        digest.update(f"{label}\0".encode() + path.read_bytes() + b"\0")
    return digest.hexdigest()


def is_current(source: NativeSource, out_dir: Path) -> bool:
    """True if ``out_dir`` holds the native FMU built from the present sources."""
    return build.stored_build_key(source.fmu_path(out_dir)) == build_key(source)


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


def _compile(sources: Path, library: Path) -> None:
    from hookload_physics.libraries import FLAGS
    compiler = build._compiler()
    if compiler is None:
        raise FmuBuildError(f"no C compiler '{os.environ.get('CC', 'cc')}' found to build the native FMUs: "
                            "install gcc (or set CC to a C compiler)")
    library.parent.mkdir(parents=True, exist_ok=True)
    command = [compiler, *FLAGS, *EXTRA_FLAGS, "-I", str(sources), "-o", str(library),
               *sorted(str(path) for path in sources.glob("*.c")), "-lm"]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise FmuBuildError(f"compiling the native FMU failed:\n{' '.join(command)}\n{result.stderr}")


def _build_one(source: NativeSource, out_dir: Path, work_dir: Path) -> Path:
    slave = build.slave_class(source.fmu)
    key = build_key(source)
    description = native_model_description(source, slave, key)
    guid = ET.fromstring(description).get("guid")
    folder = work_dir / source.model_name
    sources = folder / "sources"
    sources.mkdir(parents=True)
    for name, path in _source_files(source):
        (sources / name).write_bytes(path.read_bytes())
    (sources / GENERATED_HEADER).write_text(variables_header(source.model_name, guid, slave.VARIABLES))
    binary = folder / "binaries" / PLATFORM / f"{source.model_name}.so"
    _compile(sources, binary)
    finished = work_dir / f"{source.model_name}.fmu"
    with zipfile.ZipFile(finished, "w", zipfile.ZIP_DEFLATED) as fmu:
        fmu.writestr("modelDescription.xml", description)
        fmu.write(binary, f"binaries/{PLATFORM}/{binary.name}")
        for path in sorted(sources.iterdir()):
            fmu.write(path, f"sources/{path.name}")
    target = source.fmu_path(out_dir)
    # Copied beside the target and renamed there: the work folder may lie on another file system.
    write_with(target, lambda temporary: shutil.copyfile(finished, temporary))
    return target


def build_native_fmus(out_dir: str | Path = Path("build") / NATIVE_FOLDER, *, force: bool = False) -> list[Path]:
    """Build the native HookLoad.fmu, Pump.fmu and BlockMotion.fmu into ``out_dir``; return their paths.  An
    FMU whose stored build key matches its sources is kept unless ``force`` is given; without a C
    compiler, the package's own (``PREBUILT``) is copied where its build key matches."""
    if not (sys.platform.startswith("linux") and platform.machine() == "x86_64"):
        raise FmuBuildError(f"the native FMUs are built for {PLATFORM} here; on {sys.platform} "
                            f"{platform.machine()} build the sources/ of a linux64 native FMU "
                            "(fmpy.build.build_platform_binary)")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    with tempfile.TemporaryDirectory(prefix="hookload_native_") as work:
        for source in NATIVE_SOURCES:
            if not force and is_current(source, out_dir):
                log.info("%s: up to date", source.fmu_path(out_dir))
            elif build._compiler() is None and is_current(source, PREBUILT):
                shutil.copyfile(source.fmu_path(PREBUILT), source.fmu_path(out_dir))
                log.info("%s: copied from the package, built with it from the same sources", source.fmu_path(out_dir))
            else:
                log.info("%s: built", _build_one(source, out_dir, Path(work)))
            paths.append(source.fmu_path(out_dir))
    return paths


def native_fmu_paths(out_dir: str | Path, names) -> dict[str, Path]:
    """The native FMUs ``names`` (model identifiers) built in ``out_dir``/native, by model
    identifier.  Raises :class:`FmuBuildError` naming what to run if one is unknown, missing or
    built from other sources."""
    known = {source.model_name: source for source in NATIVE_SOURCES}
    unknown = [name for name in names if name not in known]
    if unknown:
        raise FmuBuildError(f"no native build of {', '.join(unknown)}; native FMUs: {', '.join(known)}")
    folder = Path(out_dir) / NATIVE_FOLDER
    paths = {}
    for name in names:
        path = known[name].fmu_path(folder)
        if not path.is_file():
            raise FmuBuildError(f"{path} does not exist: run `hookload build --native --out {out_dir}` first")
        if not is_current(known[name], folder):
            raise FmuBuildError(f"{path} was built from other sources: run `hookload build --native --out {out_dir}` "
                                "to rebuild it")
        paths[name] = path
    return paths
