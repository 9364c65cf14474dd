"""What the FMUs are built from: the packages as installed, and exactly one compiled kernel and
one compiled drives library, those of this source, wherever they were compiled."""
from __future__ import annotations

import zipfile

from hookload.fmus import build
from hookload_physics import drive, kernel


def _shipped_libraries(fmu) -> list[str]:
    with zipfile.ZipFile(fmu) as archive:
        return sorted(name for name in archive.namelist() if name.startswith("resources/") and name.endswith(".so"))


def test_an_fmu_ships_only_the_kernel_of_its_source(tmp_path):
    other = build.package_folder("hookload_physics") / "_kernel_0000000000000000.so"
    other.write_bytes(b"a kernel of another version")
    try:
        fmu = build.build_fmus(tmp_path, force=True)[0]
    finally:
        other.unlink()
    assert _shipped_libraries(fmu) == sorted(f"resources/hookload_physics/{library.name}" for library in
                                             (kernel.library_path(), drive.library_path()))


def test_a_kernel_compiled_in_the_cache_folder_is_shipped(tmp_path, monkeypatch):
    """As from a read-only site-packages: the library is wherever library_path() built it (here a
    copy marked at its end, so that it differs from the one beside the source)."""
    cached = tmp_path / "cache" / "hookload" / kernel.library_path().name
    cached.parent.mkdir(parents=True)
    cached.write_bytes(kernel.library_path().read_bytes() + b"built in the cache folder")
    monkeypatch.setattr(kernel, "library_path", lambda: cached)
    fmu = build.ensure_fmus(tmp_path / "fmus", ["Pump"])["Pump"]
    with zipfile.ZipFile(fmu) as archive:
        assert archive.read(f"resources/hookload_physics/{cached.name}") == cached.read_bytes()
