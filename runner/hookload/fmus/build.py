"""Building the project's FMUs (HookLoad, BlockMotion, Pump) from ``fmu_src/``.

The sources are found as installed packages, so that a wheel builds FMUs as a source checkout
does: the slave scripts and the error shim are package data of ``hookload_fmu_src``
(``fmu_src/``), and the packages every FMU ships, ``hookload_physics`` (with its compiled kernel
and drives: the ones the wheel ships, else compiled first) and ``fmu_base``, are copied from
wherever they are imported from.  Each FMU is built
with pythonfmu, its model description is completed from the slave's variable table, and on
Linux its binary is fronted by the C library ``fmu_src/fmi_shim`` that reports a failed Python
call as fmi2Error instead of fmi2Fatal and, in a host process without Python (a C host), first
loads the shared libpython of the Python that built the FMU (compiled here, or without a C
compiler the one the wheel ships, see :func:`shipped_shim`).  A build key (a hash of every source that goes into the
FMU) is stored in the model description, so that an FMU is rebuilt only when one of its sources
has changed.
"""
from __future__ import annotations

import hashlib
import importlib.util
import logging
import os
import platform
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

from pythonfmu import FmuBuilder
from pythonfmu import __version__ as PYTHONFMU_VERSION

import hookload_fmu_src

from ..atomic import write_with
from .errors import FmuBuildError
from . import model_description

log = logging.getLogger(__name__)

SOURCE_ROOT = Path(hookload_fmu_src.__file__).resolve().parent
SHIPPED_PACKAGES = ("fmu_base", "hookload_physics")
SHIM_SOURCE = SOURCE_ROOT / "fmi_shim" / "fmi2_shim.c"
# The FMI 2.0 headers the shim includes: fmpy's copies (fmpy/c-code), also shipped in the native
# FMUs' sources; found without importing fmpy, which the CLI does not need to start.
FMI2_HEADER_FOLDER = Path(importlib.util.find_spec("fmpy").origin).resolve().parent / "c-code"
FMI2_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")
SHIM_PLATFORM = "linux64"
SHIM_FLAGS = ("-shared", "-fPIC", "-O2", "-std=gnu11", "-Wall", "-Wextra", "-fvisibility=hidden")
ENTRY_TEMPLATE = SOURCE_ROOT / "fmu_entry.py"
GUID_FILE = "model_guid.txt"   # resources/: the model's name and GUID, a line each (read by fmi2_shim.c)
# resources/: the executable of the Python that builds, then its shared libpython as a path and as
# a file name, a line each, which fmi2_shim.c loads into a host process that has no Python (a C host).
PYTHON_LIBRARY_FILE = "python_library.txt"
STAGE_FOLDER = "packages"
# Loaded as an FMU's code is imported (see fmu_entry.py): the physics kernel and the drives,
# found beside their sources.
PRELOAD = ("hookload_physics.kernel:library", "hookload_physics.drive:library")
_BUILD_CODE = (Path(__file__), Path(model_description.__file__), SHIM_SOURCE,
               *(FMI2_HEADER_FOLDER / name for name in FMI2_HEADERS), ENTRY_TEMPLATE)


@dataclass(frozen=True)
class FmuSource:
    """One FMU: its model identifier (= slave class name) and slave script under ``fmu_src/``."""

    model_name: str
    script: str

    @property
    def script_path(self) -> Path:
        return SOURCE_ROOT / self.script

    def fmu_path(self, out_dir: Path) -> Path:
        return Path(out_dir) / f"{self.model_name}.fmu"


FMU_SOURCES = (
    FmuSource("HookLoad", "hook_load/hook_load_slave.py"),
    FmuSource("BlockMotion", "block_motion/block_motion_slave.py"),
    FmuSource("Pump", "pump/pump_slave.py"),
)


def _shim_supported() -> bool:
    return sys.platform.startswith("linux") and platform.machine() == "x86_64"


def _compiler() -> str | None:
    return shutil.which(os.environ.get("CC", "cc"))


def package_folder(package: str) -> Path | None:
    """The folder a shipped package is imported from (without importing it), or None."""
    spec = importlib.util.find_spec(package)
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(list(spec.submodule_search_locations)[0]).resolve()


def _package_files() -> list[tuple[str, Path]]:
    """The source files of the shipped packages as (path inside the FMU's resources, file)."""
    files = []
    for package in SHIPPED_PACKAGES:
        root = package_folder(package)
        files += [(f"{package}/{path.relative_to(root).as_posix()}", path) for path in root.rglob("*")
                  if path.is_file() and "__pycache__" not in path.parts and path.suffix not in (".pyc", ".so")]
    return sorted(files)


def python_library_text() -> str:
    """:data:`PYTHON_LIBRARY_FILE`'s text: this Python's executable, then its shared libpython as
    its path and as its file name, a line each; empty for a Python without one (linked
    statically), whose FMUs then run in Python hosts only."""
    name = sysconfig.get_config_var("INSTSONAME") or ""
    library = Path(sysconfig.get_config_var("LIBDIR") or "") / name
    if not sysconfig.get_config_var("Py_ENABLE_SHARED") or not name:
        return ""
    return f"{sys.executable}\n{library}\n{name}\n"


def build_key(source: FmuSource) -> str:
    """SHA-256 over everything the FMU is made from: slave script, shipped packages, build code,
    pythonfmu version, whether the error shim is compiled in (compiled here, or the wheel's) and
    the shared libpython it loads into a C host."""
    digest = hashlib.sha256()
    shim = _shim_available()
    # The libpython a C host gets (not the executable: a virtual environment's FMUs stay current in another)
    library = "\n".join(python_library_text().splitlines()[1:])
    digest.update(f"pythonfmu {PYTHONFMU_VERSION}; shim {shim}; {library}\n".encode())
    code = [(path.relative_to(SOURCE_ROOT).as_posix() if path.is_relative_to(SOURCE_ROOT) else path.name, path)
            for path in _BUILD_CODE]
    for label, path in [(source.script, source.script_path), *_package_files(), *code]:
        digest.update(f"{label}\0".encode() + path.read_bytes() + b"\0")
    return digest.hexdigest()


def stored_build_key(fmu: Path) -> str | None:
    """The build key stored in an FMU, or None if the file is missing or not one of ours."""
    try:
        with zipfile.ZipFile(fmu) as archive:
            return model_description.stored_build_key(archive.read("modelDescription.xml"))
    except (OSError, KeyError, zipfile.BadZipFile):
        return None


def is_current(source: FmuSource, out_dir: Path) -> bool:
    """True if ``out_dir`` holds the FMU built from the present sources."""
    return stored_build_key(source.fmu_path(out_dir)) == build_key(source)


def slave_class(source: FmuSource) -> type:
    """The slave class of an FMU, imported from its script (it carries the VARIABLES table)."""
    spec = importlib.util.spec_from_file_location(f"_slave_{source.script_path.stem}", source.script_path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except Exception as error:
        raise FmuBuildError(f"{source.script} does not import: {type(error).__name__}: {error}") from error
    slave = getattr(module, source.model_name, None)
    if slave is None or not getattr(slave, "VARIABLES", ()):
        raise FmuBuildError(f"{source.script} defines no slave class {source.model_name} with a "
                            "VARIABLES table")
    return slave


def shipped_shim() -> Path:
    """Where the wheel ships the error shim compiled from these sources with these flags
    (setup.py, :func:`ship_shim`): ``fmi2_shim_<digest>.so`` beside this module."""
    digest = hashlib.sha256(" ".join(SHIM_FLAGS).encode())
    for path in (SHIM_SOURCE, *(FMI2_HEADER_FOLDER / name for name in FMI2_HEADERS)):
        digest.update(path.read_bytes())
    return Path(__file__).resolve().with_name(f"fmi2_shim_{digest.hexdigest()[:16]}.so")


def _shim_available() -> bool:
    return _shim_supported() and (_compiler() is not None or shipped_shim().is_file())


def _compile_shim_into(compiler: str, library: Path) -> Path:
    command = [compiler, *SHIM_FLAGS, "-I", str(FMI2_HEADER_FOLDER), "-o", str(library), str(SHIM_SOURCE),
               "-ldl", "-pthread"]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise FmuBuildError(f"compiling {SHIM_SOURCE} failed:\n{' '.join(command)}\n{result.stderr}")
    return library


def ship_shim() -> Path:
    """Compile the error shim to :func:`shipped_shim` (the wheel's build)."""
    compiler = _compiler()
    if compiler is None:
        raise FmuBuildError(f"no C compiler '{os.environ.get('CC', 'cc')}' found to build the error shim: "
                            "install gcc (or set CC to a C compiler)")
    return _compile_shim_into(compiler, shipped_shim())


def compile_shim(work_dir: Path) -> Path | None:
    """The error shim compiled into ``work_dir``, or without a C compiler the one the wheel
    ships; None (with a warning) where neither is at hand."""
    if not _shim_supported():
        log.warning("the fmi2Error shim is built for %s only; keeping pythonfmu's binaries, "
                    "whose failures are reported as fmi2Fatal", SHIM_PLATFORM)
        return None
    compiler = _compiler()
    if compiler is None:
        if shipped_shim().is_file():
            return shipped_shim()
        log.warning("no C compiler '%s' found; keeping pythonfmu's binaries, whose failures are reported as "
                    "fmi2Fatal instead of fmi2Error", os.environ.get("CC", "cc"))
        return None
    return _compile_shim_into(compiler, Path(work_dir) / "fmi2_shim.so")


def _compile_libraries() -> list[Path]:
    """The physics kernel (hookload_physics/kernel.c) and the drives (drive.c, with the parameter
    check parameter_check.c) compiled, so that the FMUs ship them built: the libraries the wheel
    ships beside their sources, else compiled first (see hookload_physics.libraries)."""
    try:
        from hookload_physics import drive, kernel
        return [kernel.library_path(), drive.library_path()]
    except (ImportError, RuntimeError, OSError) as error:
        raise FmuBuildError(f"the FMUs need the physics kernel: {error}") from error


def _stage_packages(work_dir: Path) -> None:
    """Copies of the shipped packages in ``work_dir``/STAGE_FOLDER, as the FMUs ship them: their
    sources and the one compiled kernel and drives of this source, not what else lies beside
    them (libraries of other versions, caches)."""
    libraries = _compile_libraries()
    stage = work_dir / STAGE_FOLDER
    for label, path in _package_files():
        (stage / label).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(path, stage / label)
    for library in libraries:
        shutil.copyfile(library, stage / "hookload_physics" / library.name)


def _run_pythonfmu(source: FmuSource, fmu: Path, stage: Path) -> None:
    """pythonfmu's build with the packages staged in ``stage``, without leaving the slave module
    or its folder in this process."""
    saved_path = list(sys.path)
    try:
        FmuBuilder.build_FMU(source.script_path, dest=fmu,
                             project_files=[stage / package for package in SHIPPED_PACKAGES],
                             canGetAndSetFMUstate=True)
    except Exception as error:
        raise FmuBuildError(f"pythonfmu could not build {source.script}: "
                            f"{type(error).__name__}: {error}") from error
    finally:
        sys.path[:] = saved_path
        sys.modules.pop(source.script_path.stem, None)


def _completed(source: FmuSource, xml: bytes, slave: type, key: str) -> bytes:
    try:
        return model_description.complete_model_description(
            xml, slave.VARIABLES, getattr(slave, "DEFAULT_EXPERIMENT", None), key)
    except model_description.ModelDescriptionError as error:
        raise FmuBuildError(f"{source.script}: {error}") from error


def entry_module(source: FmuSource, key: str) -> tuple[str, str]:
    """Name and text of the module pythonfmu imports first (``resources/slavemodule.txt``): the
    entry template (fmu_src/fmu_entry.py) and the slave class taken from the FMU's own copy of
    its script and packages (see the template's description)."""
    name = f"_hookload_{source.model_name}_{key[:16]}"
    packages = (*SHIPPED_PACKAGES, "pythonfmu")
    text = (f"{ENTRY_TEMPLATE.read_text()}\n\n"
            f"Fmi2Slave = own_slave_class(__name__, {source.script_path.stem!r}, {source.model_name!r}, "
            f"{packages!r}, {PRELOAD!r})\n\n\n"
            f"class {source.model_name}(Fmi2Slave):\n"
            f"    \"\"\"{source.model_name} as this FMU ships it.\"\"\"\n")
    return name, text


def _build_one(source: FmuSource, out_dir: Path, shim: Path | None, work_dir: Path) -> Path:
    slave = slave_class(source)
    stock = work_dir / f"{source.model_name}.fmu"
    _run_pythonfmu(source, stock, work_dir / STAGE_FOLDER)
    key = build_key(source)
    entry_name, entry_text = entry_module(source, key)
    binary = f"binaries/{SHIM_PLATFORM}/{source.model_name}.so"
    finished = work_dir / f"{source.model_name}.complete.fmu"
    with zipfile.ZipFile(stock) as built, zipfile.ZipFile(finished, "w", zipfile.ZIP_DEFLATED) as fmu:
        for entry in built.infolist():
            data = built.read(entry)
            if entry.filename == "modelDescription.xml":
                data = _completed(source, data, slave, key)
                # The front library compares the GUID a host instantiates with against this one.
                guid = ET.fromstring(data).get("guid")
                fmu.writestr(f"resources/{GUID_FILE}", f"{source.model_name}\n{guid}\n")
                fmu.writestr(f"resources/{PYTHON_LIBRARY_FILE}", python_library_text())
            elif entry.filename == "resources/slavemodule.txt":
                fmu.writestr(f"resources/{entry_name}.py", entry_text)
                data = entry_name.encode()
            elif entry.filename == binary and shim is not None:
                fmu.writestr(f"binaries/{SHIM_PLATFORM}/{source.model_name}_pythonfmu.so", data)
                data = shim.read_bytes()
            fmu.writestr(entry.filename, data)
    target = source.fmu_path(out_dir)
    # Copied beside the target and renamed there: the work folder may lie on another file system.
    write_with(target, lambda temporary: shutil.copyfile(finished, temporary))
    return target


def _check_sources() -> None:
    missing = [package for package in SHIPPED_PACKAGES if package_folder(package) is None]
    if missing:
        raise FmuBuildError(f"the packages the FMUs ship are not installed: {', '.join(missing)}; "
                            "reinstall hookload")


def _build(sources: list[FmuSource], out_dir: Path) -> None:
    if not sources:
        return
    with tempfile.TemporaryDirectory(prefix="hookload_build_") as work:
        _stage_packages(Path(work))
        out_dir.mkdir(parents=True, exist_ok=True)
        shim = compile_shim(Path(work))
        if shim is not None and not python_library_text():
            log.warning("this Python (%s) has no shared libpython: the FMUs run in Python hosts only, a C host "
                        "(fmusim, the FMU Compliance Checker) cannot load them; build with a Python configured with "
                        "--enable-shared, or use the native FMUs (hookload build --native)", sys.executable)
        for source in sources:
            log.info("%s: built", _build_one(source, out_dir, shim, Path(work)))


def build_fmus(out_dir: str | Path = "build", *, force: bool = False) -> list[Path]:
    """Build every FMU whose slave script exists into ``out_dir``; return their paths.

    An FMU whose stored build key matches its sources is kept unless ``force`` is given.
    A slave script that does not exist yet is skipped with a message.
    """
    out_dir = Path(out_dir)
    _check_sources()
    available, pending = [], []
    for source in FMU_SOURCES:
        if not source.script_path.is_file():
            log.warning("%s.fmu skipped: slave script %s does not exist yet", source.model_name,
                        source.script_path)
            continue
        available.append(source.fmu_path(out_dir))
        if force or not is_current(source, out_dir):
            pending.append(source)
        else:
            log.info("%s: up to date", source.fmu_path(out_dir))
    _build(pending, out_dir)
    return available


def ensure_fmus(out_dir: str | Path = "build", names: Iterable[str] | None = None) -> dict[str, Path]:
    """Make sure the FMUs ``names`` (model identifiers; default all) in ``out_dir`` are current.

    Missing or stale FMUs are built; the others are left alone.  Returns a mapping from model
    identifier to FMU path.  Raises :class:`FmuBuildError` if a requested FMU is unknown or has
    no slave script yet.
    """
    out_dir = Path(out_dir)
    _check_sources()
    known = {source.model_name: source for source in FMU_SOURCES}
    wanted = list(known) if names is None else list(names)
    unknown = [name for name in wanted if name not in known]
    if unknown:
        raise FmuBuildError(f"unknown FMU {', '.join(unknown)}; known: {', '.join(known)}")
    absent = [known[name].script for name in wanted if not known[name].script_path.is_file()]
    if absent:
        raise FmuBuildError(f"slave script missing under {SOURCE_ROOT}: {', '.join(absent)}")
    _build([known[name] for name in wanted if not is_current(known[name], out_dir)], out_dir)
    return {name: known[name].fmu_path(out_dir) for name in wanted}
