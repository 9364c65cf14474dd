"""``--set KEY=VALUE`` overrides: the key's parts and the TOML value, set into a scenario document."""
from __future__ import annotations

import copy
import tomllib
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .scenario import ScenarioError

if TYPE_CHECKING:
    from .loading import Document


def parse_assignment(assignment: str, example: str,
                     error: type[ScenarioError] = ScenarioError) -> tuple[tuple[str, ...], Any]:
    """The key's parts and the value of a ``--set KEY=VALUE`` (VALUE read as TOML, else taken as
    text); raises ``error`` naming ``example`` for anything else."""
    key, separator, text = assignment.partition("=")
    if not separator or not key.strip():
        raise error([f"--set {assignment}: accepted: KEY=VALUE, e.g. {example}"])
    try:
        value = tomllib.loads(f"value = {text.strip()}")["value"]
    except tomllib.TOMLDecodeError:
        value = text.strip()
    return tuple(key.strip().split(".")), value


def set_override(document: Document, assignment: str) -> None:
    """Set one ``--set KEY=VALUE`` into the document (a relative FMU or CSV path taken from the working folder)."""
    parts, value = parse_assignment(assignment, "simulation.stop_time_s=5")
    if parts[0] in ("components", "references") and len(parts) > 3 and parts[2] in ("parameters", "overrides"):
        parts = (*parts[:3], ".".join(parts[3:]))
    if isinstance(value, str) and (parts[0], parts[-1]) in (("components", "fmu"), ("references", "file")):
        value = str(Path.cwd() / value)
    table = document.data
    for part in parts[:-1]:
        table = table.setdefault(part, {})
        if not isinstance(table, dict):
            raise ScenarioError([f"--set {assignment}: {'.'.join(parts[:-1])} is not a table"])
    document.written.setdefault(parts, copy.deepcopy(table.get(parts[-1])))
    table[parts[-1]] = value
    document.origin[parts] = "command line --set"
