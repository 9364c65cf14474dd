"""Shared fixtures: the FMUs, built once per test session, fmpy instances that record
their log messages (formatted by fmpy's logger proxy, as the FMI standard says), and Wine for
the Windows binaries."""
from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest
from fmpy import calloc, extract, free, read_model_description
from fmpy.logging import addLoggerProxy
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

from fmu_base.slave import communication_interval
from hookload.fmus.build import build_fmus
from hookload.fmus.native_build import NATIVE_FOLDER, build_native_fmus

ERROR = 3


class FmuInstance:
    """One co-simulation instance of an FMU, driven through fmpy, with its log in ``messages``."""

    def __init__(self, unzip_dir: Path, model_description, instance_name: str, logging: bool = True):
        self.variables = {v.name: v for v in model_description.modelVariables}
        self.messages: list[tuple[int, str]] = []
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = self._logger
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.slave = FMU2Slave(guid=model_description.guid, unzipDirectory=str(unzip_dir),
                               modelIdentifier=model_description.coSimulation.modelIdentifier,
                               instanceName=instance_name)
        addLoggerProxy(ctypes.byref(self._callbacks))
        self.slave.instantiate(callbacks=self._callbacks, loggingOn=logging)
        self.time = 0.0
        self.alive = True

    def _log(self, environment, instance_name, status, category, message):
        self.messages.append((status, message.decode()))

    def errors(self) -> str:
        """Every message logged with status error or worse, one per line."""
        return "\n".join(message for status, message in self.messages if status >= ERROR)

    def set(self, **values) -> None:
        for name, value in values.items():
            variable = self.variables[name]
            setter = {"Real": self.slave.setReal, "Integer": self.slave.setInteger,
                      "Boolean": self.slave.setBoolean, "String": self.slave.setString}[variable.type]
            setter([variable.valueReference], [value])

    def get(self, *names: str) -> tuple[float, ...]:
        return tuple(self.slave.getReal([self.variables[name].valueReference for name in names]))

    def initialize(self, experiment_start: float = 0.0, **parameters) -> None:
        self.slave.setupExperiment(startTime=experiment_start)
        self.slave.enterInitializationMode()
        self.set(**parameters)
        self.slave.exitInitializationMode()
        self.time = experiment_start

    def step(self, step_size: float) -> None:
        self.slave.doStep(self.time, step_size)
        self.time += step_size

    def trace(self, names: tuple[str, ...], step_size: float, steps: int) -> list[tuple[float, ...]]:
        """(time, outputs...) at the end of each of ``steps`` steps; the time is the step's
        end as the FMU takes it (on its 1 ns grid)."""
        rows = []
        for _ in range(steps):
            start, step = communication_interval(self.time, step_size)
            self.step(step_size)
            rows.append((start + step, *self.get(*names)))
        return rows

    def free(self) -> None:
        if self.alive:
            self.alive = False
            self.slave.freeInstance()


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fmus")


@pytest.fixture(scope="session")
def built_fmus(fmu_dir) -> dict[str, Path]:
    """Every FMU whose slave script exists, built once; model identifier -> path."""
    return {path.stem: path for path in build_fmus(fmu_dir)}


def _extracted(paths, tmp_path_factory) -> dict[str, tuple[Path, object]]:
    return {name: (Path(extract(str(path), unzipdir=str(tmp_path_factory.mktemp(name)))),
                   read_model_description(str(path))) for name, path in paths.items()}


@pytest.fixture(scope="session")
def unzipped(built_fmus, tmp_path_factory) -> dict[str, tuple[Path, object]]:
    """Each built FMU extracted once: model identifier -> (folder, model description)."""
    folders = _extracted(built_fmus, tmp_path_factory)
    yield folders
    for folder, _ in folders.values():
        shutil.rmtree(folder, ignore_errors=True)


@pytest.fixture(scope="session")
def native_fmu_dir(tmp_path_factory) -> Path:
    """A folder whose native/ holds the native FMUs (``hookload build --native``), built once."""
    folder = tmp_path_factory.mktemp("native_build")
    build_native_fmus(folder / NATIVE_FOLDER)
    return folder


@pytest.fixture(scope="session")
def native_fmus(native_fmu_dir) -> dict[str, Path]:
    """The native FMUs of :func:`native_fmu_dir`: model identifier -> path."""
    return {path.stem: path for path in sorted((native_fmu_dir / NATIVE_FOLDER).glob("*.fmu"))}


@pytest.fixture(scope="session")
def native_unzipped(native_fmus, tmp_path_factory) -> dict[str, tuple[Path, object]]:
    """Each native FMU extracted once: model identifier -> (folder, model description)."""
    folders = _extracted(native_fmus, tmp_path_factory)
    yield folders
    for folder, _ in folders.values():
        shutil.rmtree(folder, ignore_errors=True)


def _instances(unzipped):
    """Factory of :class:`FmuInstance` by model identifier; instances are freed after the test."""
    instances = []

    def make(model: str, instance_name: str | None = None, logging: bool = True) -> FmuInstance:
        if model not in unzipped:
            pytest.skip(f"{model}.fmu was not built")
        folder, description = unzipped[model]
        instance = FmuInstance(folder, description, instance_name or f"{model}_{len(instances)}", logging)
        instances.append(instance)
        return instance

    yield make
    for instance in instances:
        instance.free()


@pytest.fixture
def instantiate(unzipped):
    """Instances of the pythonfmu FMUs (see :func:`_instances`)."""
    yield from _instances(unzipped)


@pytest.fixture
def instantiate_native(native_unzipped):
    """Instances of the native FMUs (see :func:`_instances`)."""
    yield from _instances(native_unzipped)


def _wine() -> str | None:
    return shutil.which("wine") or shutil.which("wine64") or next(
        (path for path in ("/usr/lib/wine/wine64",) if os.access(path, os.X_OK)), None)


def _wineserver() -> str | None:
    return shutil.which("wineserver") or shutil.which("wineserver64") or next(
        (path for path in ("/usr/lib/wine/wineserver64",) if os.access(path, os.X_OK)), None)


@pytest.fixture(scope="session")
def wine_environment():
    """Wine to run the win64 binaries (tests/test_native_platforms.py, test_native_fmi3.py): a
    prefix of the session's own (made on the first start, 4 to 10 s) with its wineserver kept
    running between the runs, stopped and removed afterwards; (wine, environment)."""
    wine, server = _wine(), _wineserver()
    if wine is None or server is None:
        pytest.skip("needs Wine to run the win64 binaries: apt-get install wine wine64")
    with tempfile.TemporaryDirectory(prefix="hookload_wine_") as prefix:
        environment = {"PATH": os.environ["PATH"], "HOME": prefix, "WINEPREFIX": str(Path(prefix) / "prefix"),
                       "WINEDEBUG": "-all", "WINEDLLOVERRIDES": "mscoree,mshtml="}
        Path(environment["WINEPREFIX"]).mkdir()
        subprocess.run([server, "-p"], env=environment, check=True, timeout=60)
        try:
            yield wine, environment
        finally:
            subprocess.run([server, "-k"], env=environment, capture_output=True, timeout=60)
            subprocess.run([server, "-w"], env=environment, capture_output=True, timeout=60)
