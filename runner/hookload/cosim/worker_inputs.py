"""What every worker of a sweep shares, sent once per worker: the FMUs' bytes, the resolved
scenario and the reference traces read from files.

The client reads them once and registers them with the Dask scheduler as a worker plugin,
which the scheduler hands to every worker, also to one that joins later.  On the worker the
plugin checks that the worker runs the client's hookload (version and a hash of its code),
writes each FMU into a worker-local temporary folder under its content hash and extracts it
there once, so that a variant neither reads nor extracts an FMU; the folder is removed when
the sweep unregisters the plugin at its end (or the worker stops).  Nothing of the client's
file system is needed on the worker.
"""
from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import io
import shutil
import tempfile
import zipfile
from pathlib import Path

from distributed import WorkerPlugin, get_worker

from ..scenarios import scenario_data

_PACKAGE = Path(__file__).resolve().parents[1]


class WorkerInputsError(RuntimeError):
    """A worker that cannot run the sweep's variants; the message says why and what to do."""


@functools.cache
def installed_release() -> str:
    """The hookload this process runs: its version and a hash of its code."""
    digest = hashlib.sha256()
    for path in sorted(_PACKAGE.rglob("*.py")):
        digest.update(f"{path.relative_to(_PACKAGE)}\0".encode() + path.read_bytes() + b"\0")
    return f"hookload {importlib.metadata.version('hookload')} (code {digest.hexdigest()[:12]})"


def fmu_id(data: bytes) -> str:
    """The identifier of an FMU file: the SHA-256 of its bytes."""
    return hashlib.sha256(data).hexdigest()


class SweepInputs(WorkerPlugin):
    """The inputs of one sweep on a worker.  Made by the client with plain data: ``scenario``
    (:func:`scenario_data.to_data`), ``references`` (name -> :func:`scenario_data.reference_data`),
    ``fmus`` (:func:`fmu_id` -> bytes) and the client's :func:`installed_release`."""

    def __init__(self, scenario: dict, references: dict[str, dict], fmus: dict[str, bytes], release: str):
        self.scenario_data = scenario
        self.references_data = references
        self.fmus = fmus
        self.release = release
        self.problem = ""
        self.folder: Path | None = None
        self.scenario = None
        self.extracted: dict[Path, str] = {}
        self.references: dict = {}

    def setup(self, worker) -> None:
        try:
            self._setup(worker.address)
        except Exception as error:
            self.problem = str(error) if isinstance(error, WorkerInputsError) else (
                f"worker {worker.address}: the sweep's inputs could not be set up: {type(error).__name__}: {error}")
            self.teardown(worker)
            raise WorkerInputsError(self.problem) from error

    def _setup(self, address: str) -> None:
        mine = installed_release()
        if mine != self.release:
            raise WorkerInputsError(f"worker {address} runs {mine}, the client {self.release}; accepted: "
                                    "the client's hookload installed on every worker")
        self.folder = Path(tempfile.mkdtemp(prefix="hookload_sweep_"))
        files = {}
        for identifier, data in self.fmus.items():
            files[identifier] = self.folder / f"{identifier}.fmu"
            files[identifier].write_bytes(data)
            unzipped = self.folder / identifier
            with zipfile.ZipFile(io.BytesIO(data)) as archive:
                archive.extractall(unzipped)
            self.extracted[files[identifier]] = str(unzipped)
        self.fmus = {}
        self.scenario = scenario_data.from_data(self.scenario_data, files)
        self.references = {name: scenario_data.reference_from_data(data)
                           for name, data in self.references_data.items()}

    def teardown(self, worker) -> None:
        if self.folder is not None:
            shutil.rmtree(self.folder, ignore_errors=True)
            self.folder = None


def on_this_worker(name: str) -> SweepInputs:
    """The inputs registered as ``name``, set up on the worker that runs the calling task;
    raises :class:`WorkerInputsError` when this worker has none."""
    worker = get_worker()
    inputs = worker.plugins.get(name)
    if not isinstance(inputs, SweepInputs):
        raise WorkerInputsError(f"worker {worker.address} has not got the sweep's inputs")
    if inputs.problem or inputs.folder is None:
        raise WorkerInputsError(inputs.problem or f"worker {worker.address}: the sweep's inputs are not set up")
    return inputs
