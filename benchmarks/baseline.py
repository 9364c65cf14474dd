"""The physics of an earlier revision, for the benchmarks that time today's code against it in the
same run: ``hookload_physics`` of a git revision of this repository, imported under another name
(``baseline_hookload_physics``) with its own C library, beside today's.

Imported by the scripts of this folder (``python benchmarks/NAME.py`` puts the folder on the path).
"""
from __future__ import annotations

import importlib
import importlib.util
import io
import subprocess
import sys
import tarfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "fmu_src/hookload_physics"


def git(*arguments: str) -> subprocess.CompletedProcess:
    """``git`` run in the repository, its output captured."""
    return subprocess.run(["git", "-C", str(ROOT), *arguments], capture_output=True)


def import_baseline(revision: str, folder: Path):
    """The package hookload_physics of ``revision``, extracted into ``folder`` and imported as
    ``baseline_hookload_physics``, with its linear and drill_string modules."""
    archive = git("archive", "--format=tar", revision, PACKAGE)
    if archive.returncode != 0:
        raise RuntimeError(archive.stderr.decode())
    with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
        tar.extractall(folder, filter="data")
    source = folder / PACKAGE
    spec = importlib.util.spec_from_file_location("baseline_hookload_physics", source / "__init__.py",
                                                  submodule_search_locations=[str(source)])
    package = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = package
    spec.loader.exec_module(package)
    return package, importlib.import_module(f"{spec.name}.linear"), importlib.import_module(f"{spec.name}.drill_string")
