"""The compiled kernel: built and loaded on first use only, never deleting another process's
library, in a cache folder where its own is read-only, and checked against the C structures."""
from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import sys
import textwrap

import pytest

from hookload_physics import kernel, libraries


def test_importing_the_physics_neither_builds_nor_loads_the_kernel():
    script = textwrap.dedent("""
        import sys
        import hookload_physics
        import hookload_physics.kernel
        with open("/proc/self/maps") as maps:
            loaded = [line.split()[-1] for line in maps if "_kernel_" in line]
        print(loaded)
    """)
    if not os.path.exists("/proc/self/maps"):
        pytest.skip("needs /proc/self/maps to see the loaded libraries")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def _kernel_source_in(folder, monkeypatch):
    folder.mkdir()
    source = folder / "kernel.c"
    shutil.copy(kernel.SOURCE, source)
    monkeypatch.setattr(kernel, "SOURCE", source)
    return source


def test_building_a_kernel_leaves_other_versions_in_place(tmp_path, monkeypatch):
    source = _kernel_source_in(tmp_path / "package", monkeypatch)
    other = source.with_name("_kernel_0123456789abcdef.so")
    other.write_bytes(b"another version, loaded by another process")
    built = kernel.library_path()
    assert built.parent == source.parent and built != other
    assert other.read_bytes() == b"another version, loaded by another process"
    ctypes.CDLL(str(built)).hl_config_layout


def test_a_read_only_package_builds_its_kernel_in_the_cache_folder(tmp_path, monkeypatch):
    source = _kernel_source_in(tmp_path / "site-packages", monkeypatch)
    writable = os.access
    monkeypatch.setattr(libraries.os, "access", lambda path, mode: path != source.parent and writable(path, mode))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    built = kernel.library_path()
    assert built.parent == tmp_path / "cache" / "hookload"
    assert not any(source.parent.glob("_kernel_*.so"))
    assert kernel.library_path() == built


def test_the_ctypes_mirrors_match_the_c_structures():
    library = kernel.library()
    kernel.check_layout(kernel.Config, library.hl_config_layout())
    kernel.check_layout(kernel._Loads, library.hl_loads_layout())


def _mirror(fields):
    return type("Config", (ctypes.Structure,), {"_fields_": fields})


@pytest.mark.parametrize("change, named", [
    (lambda fields: [(n, ctypes.c_double if n == "shoulder" else t) for n, t in fields], "'shoulder'"),
    (lambda fields: [f for f in fields if f[0] != "gravity"], "'gravity'"),
    (lambda fields: fields[:-1], "'geometry_refresh'"),
    (lambda fields: [*fields, ("extra", ctypes.c_double)], "'extra'"),
    (lambda fields: [("m" if n == "mass" else n, t) for n, t in fields], "'mass'"),
])
def test_a_mismatched_mirror_is_refused_naming_the_first_wrong_field(change, named):
    mirror = _mirror(change(list(kernel.Config._fields_)))
    with pytest.raises(kernel.KernelError, match=f"Config does not match .* kernel.c at field .*{named}"):
        kernel.check_layout(mirror, kernel.library().hl_config_layout())
