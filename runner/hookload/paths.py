"""Paths as messages show them: relative to the working folder where they lie inside it."""
from __future__ import annotations

from pathlib import Path


def display_path(path: Path) -> str:
    """A path relative to the working folder where it lies inside it, else as it is."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)
