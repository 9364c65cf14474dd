"""The platforms the native FMUs are built for from this machine (x86-64 Linux), the C compiler
of each, and the check that a built binary is what its platform needs.

Each platform is the folder of ``binaries/`` it fills.  FMI 2.0 names ``linux64``, ``win64`` and
``darwin64`` (FMI 2.0.4, section 2.3: "64" is 64-bit x86); a ``darwin64`` dylib here is universal,
x86_64 and arm64 slices, so that one folder serves both kinds of Mac, as FMI 2 importers look in
``darwin64`` on either.  For Linux on ARM FMI 2.0.4 asks for the FMI 3.0 platform tuple,
``aarch64-linux``.  The compilers come from the package registries: Debian's MinGW-w64 and
aarch64 GNU cross compilers, and ``zig cc`` of PyPI's ``ziglang`` for macOS (whose libc headers
and libSystem stubs it carries).
"""
from __future__ import annotations

import importlib.util
import os
import shutil
import sys
from dataclasses import dataclass

from .binary_formats import BinaryFormatError, read_libraries
from .errors import FmuBuildError

# Every platform's binary is compiled with these besides the physics' own flags: the FMI layer's
# symbols stay inside the binary; no compiler fuses a*b+c into one rounding (clang does by
# default, and an FMA instruction would make the ARM binaries step differently); a function
# called without a declaration is an error (on 64-bit targets its pointer result would be cut
# to an int).
NATIVE_FLAGS = ("-fvisibility=hidden", "-ffp-contract=off", "-Werror=implicit-function-declaration")
MACOS_MINIMUM = "11.0"   # Big Sur: the first macOS on Apple silicon


@dataclass(frozen=True)
class Platform:
    """One folder of ``binaries/``: what it runs on, the library's file suffix, format and
    architectures, the C compiler per architecture (a command, None for the host's ``$CC``),
    the flags beyond the common ones, the system libraries the binary may need (in lower case),
    what to install for the compiler and the folders of an FMI 3.0 FMU's binaries/, one per
    architecture (the platform tuples)."""

    name: str
    fmi3_folders: tuple[str, ...]
    runs_on: str
    suffix: str
    library_format: str
    compilers: tuple[tuple[str, tuple[str, ...] | None], ...]
    flags: tuple[str, ...]
    system_libraries: frozenset[str]
    install: str

    @property
    def architectures(self) -> tuple[str, ...]:
        return tuple(architecture for architecture, _ in self.compilers)

    def library_name(self, model_name: str) -> str:
        return f"{model_name}{self.suffix}"


def _zig(target: str) -> tuple[str, ...]:
    return (sys.executable, "-m", "ziglang", "cc", "-target", target)


HOST = "linux64"
PLATFORMS = {platform.name: platform for platform in (
    Platform("linux64", ("x86_64-linux",), "x86-64 Linux, glibc", ".so", "ELF", (("x86_64", None),), (),
             frozenset({"libc.so.6", "libm.so.6"}), "install gcc (or set CC to a C compiler)"),
    Platform("win64", ("x86_64-windows",), "x86-64 Windows", ".dll", "PE", (("x86_64", ("x86_64-w64-mingw32-gcc",)),),
             # C99 printf (%zu, the length of a message) from MinGW-w64 itself, not msvcrt.dll's;
             # libgcc linked in, so that the DLL needs only Windows' own DLLs.
             ("-D__USE_MINGW_ANSI_STDIO=1", "-static-libgcc"), frozenset({"kernel32.dll", "msvcrt.dll"}),
             "install Debian's MinGW-w64 cross compiler: apt-get install gcc-mingw-w64-x86-64-win32"),
    Platform("aarch64-linux", ("aarch64-linux",), "64-bit ARM Linux, glibc", ".so", "ELF", (("aarch64", ("aarch64-linux-gnu-gcc",)),),
             (), frozenset({"libc.so.6", "libm.so.6"}),
             "install Debian's aarch64 cross compiler: apt-get install gcc-aarch64-linux-gnu libc6-dev-arm64-cross"),
    Platform("darwin64", ("x86_64-darwin", "aarch64-darwin"), "macOS 11 or later, universal: Intel and Apple silicon", ".dylib", "Mach-O",
             (("x86_64", _zig(f"x86_64-macos.{MACOS_MINIMUM}")), ("aarch64", _zig(f"aarch64-macos.{MACOS_MINIMUM}"))),
             (), frozenset({"/usr/lib/libsystem.b.dylib"}),
             "install zig from PyPI: pip install ziglang (or pip install 'hookload[test]')"),
)}


def parse_platforms(text: str) -> tuple[str, ...]:
    """The platforms of ``--platforms``: names separated by commas, or ``all``; in the order
    of :data:`PLATFORMS`."""
    names = [name.strip() for name in text.split(",") if name.strip()]
    if names == ["all"]:
        return tuple(PLATFORMS)
    unknown = [name for name in names if name not in PLATFORMS]
    if unknown or not names:
        problem = f"unknown platform {', '.join(map(repr, unknown))}" if unknown else "no platform given"
        raise FmuBuildError(f"--platforms {text!r}: {problem}; accepted: 'all' or a comma-separated list of "
                            f"{', '.join(PLATFORMS)}")
    return tuple(name for name in PLATFORMS if name in names)


def _host_compiler() -> str | None:
    return shutil.which(os.environ.get("CC", "cc"))


def compiler_commands(platform: Platform) -> list[tuple[str, list[str]]]:
    """(architecture, compiler command) for each architecture of ``platform``; raises
    :class:`FmuBuildError` naming what to install if a compiler is missing."""
    commands = []
    for architecture, command in platform.compilers:
        if command is None:
            found = _host_compiler()
            missing = f"no C compiler '{os.environ.get('CC', 'cc')}'" if found is None else None
            command = (found,) if found else ()
        elif command[1:3] == ("-m", "ziglang"):
            missing = None if importlib.util.find_spec("ziglang") else "the Python package ziglang (zig cc) is not installed"
        else:
            missing = None if shutil.which(command[0]) else f"the C compiler {command[0]} is not on PATH"
        if missing:
            raise FmuBuildError(f"cannot build the native FMUs for {platform.name} ({platform.runs_on}): {missing}; "
                                f"{platform.install}")
        commands.append((architecture, list(command)))
    return commands


def binary_problems(platform: Platform, path, functions: tuple[str, ...],
                    architectures: tuple[str, ...] | None = None) -> list[str]:
    """What is wrong with ``path`` as ``platform``'s binary of an FMU that must export
    ``functions``: its format, architectures (by default all of the platform's, in order),
    missing exports, libraries beyond the system's, an unsigned arm64 Mach-O slice (Apple silicon
    loads only signed code).  Empty if nothing."""
    expected = platform.architectures if architectures is None else architectures
    try:
        libraries = read_libraries(path)
    except BinaryFormatError as error:
        return [f"not a shared library of a known format: {error}"]
    problems = []
    formats = {library.format for library in libraries}
    if formats != {platform.library_format}:
        problems.append(f"format {', '.join(sorted(formats))}, expected {platform.library_format}")
    found = tuple(library.architecture for library in libraries)
    if found != expected:
        problems.append(f"architectures {', '.join(found)}, expected {', '.join(expected)}")
    for library in libraries:
        missing = [name for name in functions if name not in library.exports]
        if missing:
            problems.append(f"{library.architecture}: does not export {', '.join(missing)}")
        extra = [name for name in library.needed if name.lower() not in platform.system_libraries]
        if extra:
            problems.append(f"{library.architecture}: needs {', '.join(extra)} beyond the system's libraries")
        if library.format == "Mach-O" and library.architecture == "aarch64" and not library.signed:
            problems.append("aarch64: no code signature")
    return problems
