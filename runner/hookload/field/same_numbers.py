"""Two runs' field outputs compared as their readers see them: JSON and CSV tables equal with
their numbers to a relative tolerance (a run on another machine rounds differently in the last
digits), every other value exactly."""
from __future__ import annotations

import json
import math
from pathlib import Path


def same_numbers(ours, theirs, rtol: float) -> bool:
    """``ours`` and ``theirs`` (parsed JSON, or a CSV cell's text) equal, numbers to ``rtol``."""
    if isinstance(ours, str) and isinstance(theirs, str):
        try:
            ours, theirs = float(ours), float(theirs)
        except ValueError:
            return ours == theirs
    if isinstance(ours, dict) and isinstance(theirs, dict):
        return ours.keys() == theirs.keys() and all(same_numbers(ours[key], theirs[key], rtol) for key in ours)
    if isinstance(ours, list) and isinstance(theirs, list):
        return len(ours) == len(theirs) and all(same_numbers(a, b, rtol) for a, b in zip(ours, theirs))
    if isinstance(ours, float) and isinstance(theirs, (int, float)) and not isinstance(theirs, bool):
        return (math.isnan(ours) and math.isnan(theirs)) or math.isclose(ours, theirs, rel_tol=rtol, abs_tol=0)
    return type(ours) is type(theirs) and ours == theirs


def table(path: Path):
    """A JSON file parsed, or a CSV file as rows of cell texts."""
    text = Path(path).read_text()
    return json.loads(text) if Path(path).suffix == ".json" else [line.split(",") for line in text.splitlines()]
