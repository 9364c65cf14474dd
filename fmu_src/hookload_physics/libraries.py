"""The C libraries of the model that Python loads with ctypes, and how they are built.

Standard library only, so that the wheel's build (``setup.py``) compiles them with the same
command, flags and names as :func:`compiled_library` does on first use.  A library is named
``_<stem>_<digest>.so`` after its first C file and a digest of its sources, of every header in
their folder and of the flags: a wheel ships the libraries of its own sources, found beside them,
and a checkout whose sources have changed since its libraries were built compiles new ones on
first use, with the system's C compiler (``$CC``, else ``cc``), beside the sources where that
folder is writable, else in ``$XDG_CACHE_HOME/hookload/`` (default ``~/.cache/hookload/``).
A library once built is never deleted: other processes may be using it.  The co-simulation
master's compiled stepping loop (``hookload.cosim.step_loop``) is built the same way by
:func:`compiled_library`, from its one C file beside it.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

FOLDER = Path(__file__).resolve().parent
FLAGS = ("-O2", "-std=c11", "-shared", "-fPIC", "-Wall", "-Wextra")
# Each library's C files, the one it is named after first: the kernel with the model's set-up,
# stepping and outputs (model.c), the well's tables (well.c), the friction fluctuation's random
# stream (random_stream.c) and their messages (text.c); the drives with the parameter check.
LIBRARIES = {
    "kernel": ("kernel.c", "model.c", "well.c", "random_stream.c", "text.c"),
    "drive": ("drive.c", "parameter_check.c"),
}


class KernelError(RuntimeError):
    """The compiled kernel could not be built or loaded."""


def sources(library: str) -> tuple[Path, ...]:
    """The C files of one of :data:`LIBRARIES`."""
    return tuple(FOLDER / name for name in LIBRARIES[library])


def _digest(sources: tuple[Path, ...]) -> str:
    """A digest of the C sources, of every header in their folders (the ones they include are
    among them) and of the flags."""
    digest = hashlib.sha256()
    for source in sources:
        digest.update(source.read_bytes())
    for folder in dict.fromkeys(source.parent for source in sources):
        for header in sorted(folder.glob("*.h")):
            digest.update(header.read_bytes())
    digest.update(" ".join(FLAGS).encode())
    return digest.hexdigest()[:16]


def library_name(sources: tuple[Path, ...]) -> str:
    """``_<stem of the first source>_<digest>.so``."""
    return f"_{sources[0].stem}_{_digest(sources)}.so"


def compile_library(sources: tuple[Path, ...], target: Path) -> None:
    """Compile ``sources`` into the shared library ``target`` (written whole or not at all)."""
    compiler = shutil.which(os.environ.get("CC", "cc"))
    if compiler is None:
        raise KernelError(f"no C compiler '{os.environ.get('CC', 'cc')}' found to build {target.name} from "
                          f"{sources[0]}: install gcc (or set CC to a C compiler)")
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, partial = tempfile.mkstemp(prefix=target.stem, suffix=".so", dir=target.parent)
    os.close(handle)
    folders = dict.fromkeys(str(source.parent) for source in sources)
    includes = [argument for folder in folders for argument in ("-I", folder)]
    try:
        result = subprocess.run([compiler, *FLAGS, *includes, "-o", partial, *map(str, sources), "-lm"],
                                capture_output=True, text=True)
        if result.returncode != 0:
            raise KernelError(f"compiling {', '.join(map(str, sources))} failed:\n{result.stderr}")
        os.chmod(partial, 0o755)
        os.replace(partial, target)
    finally:
        if os.path.exists(partial):
            os.unlink(partial)


def compiled_library(source: Path, *others: Path) -> Path:
    """The library of the C file ``source`` (with the C files ``others`` linked in): the one
    beside the source (shipped with the package, or built before), else built first beside the
    source where that folder is writable, else in the cache folder."""
    sources = (source, *others)
    name = library_name(sources)
    beside = source.with_name(name)
    if beside.exists():
        return beside
    if os.access(source.parent, os.W_OK):
        compile_library(sources, beside)
        return beside
    cached = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "hookload" / name
    if not cached.exists():
        compile_library(sources, cached)
    return cached
