"""The error of building an FMU, apart from the build itself, so that the command line and the
platforms' table can name it without importing the builder (pythonfmu, the FMU sources)."""
from __future__ import annotations


class FmuBuildError(RuntimeError):
    """An FMU could not be built."""
