"""The wheel's compiled part: the C libraries of ``hookload_physics`` and the master's stepping
loop (``hookload.cosim``) that Python loads with ctypes (see fmu_src/hookload_physics/libraries.py),
compiled as the package compiles them on first use (same compiler command, flags and names), and
on linux64 the FMUs' error shim, the container FMU's binary and the
native FMUs, built by ``hookload.fmus`` from the packages as built (so under the names and with
the build keys the installed package computes), so that the installed package needs no C
compiler.  The libraries are
declared as extensions so that the wheel is a platform wheel; they are not Python modules, so
its tag is ``py3-none-<platform>``.  Everything else is in pyproject.toml.
"""
import importlib.util
import os
import platform
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.bdist_wheel import bdist_wheel
from setuptools.command.build_ext import build_ext

_spec = importlib.util.spec_from_file_location(
    "_hookload_libraries", Path(__file__).resolve().parent / "fmu_src" / "hookload_physics" / "libraries.py")
libraries = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(libraries)


class BuildLibraries(build_ext):
    """Compiles each library with :func:`libraries.compile_library` under its own name, then, for
    a wheel (not an editable install, which compiles what it needs), the error shim beside
    ``hookload/fmus/build.py``, the native FMUs into ``hookload/fmus/native_prebuilt`` and the
    container FMU's binary beside ``hookload/cosim/container.py``."""

    def run(self):
        super().run()
        if self.inplace or self.editable_mode or not (sys.platform.startswith("linux")
                                                      and platform.machine() == "x86_64"):
            return
        command = ("from hookload.fmus import build, native_build; from hookload.cosim import container; "
                   "build.ship_shim(); native_build.build_native_fmus(native_build.PREBUILT); container.ship_binary()")
        # build_lib before what PYTHONPATH holds: pip's isolated build environment puts the build
        # requirements (pythonfmu among them) on the path through it
        path = os.pathsep.join(filter(None, (os.path.abspath(self.build_lib), os.environ.get("PYTHONPATH"))))
        done = subprocess.run([sys.executable, "-c", command], capture_output=True, text=True,
                              env={**os.environ, "PYTHONPATH": path})
        if done.returncode != 0:
            raise RuntimeError(f"building the error shim and the native FMUs failed:\n{done.stderr}")

    def get_ext_filename(self, fullname):
        return os.path.join(*fullname.split(".")) + ".so"

    def build_extension(self, ext):
        target = Path(self.get_ext_fullpath(ext.name))
        if not target.exists():
            libraries.compile_library(tuple(Path(source).resolve() for source in ext.sources), target)


class PlatformWheel(bdist_wheel):
    """A wheel for this platform and any Python 3: the libraries use no Python API."""

    def get_tag(self):
        return ("py3", "none", super().get_tag()[2])


# The co-simulation master's compiled stepping loop (runner/hookload/cosim/step_loop.py loads it).
STEP_LOOP = (Path(__file__).resolve().parent / "runner" / "hookload" / "cosim" / "step_loop.c",)

setup(
    ext_modules=[*(Extension(f"hookload_physics.{Path(name).stem}",
                             sources=[str(Path("fmu_src", "hookload_physics", source.name)) for source in sources])
                   for sources in map(libraries.sources, libraries.LIBRARIES)
                   for name in [libraries.library_name(sources)]),
                 Extension(f"hookload.cosim.{Path(libraries.library_name(STEP_LOOP)).stem}",
                           sources=[str(Path("runner", "hookload", "cosim", STEP_LOOP[0].name))])],
    cmdclass={"build_ext": BuildLibraries, "bdist_wheel": PlatformWheel},
)
