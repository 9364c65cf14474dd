"""Every benchmark imports against the package as it is: a benchmark is run by hand, rarely, so
a function it uses that the package has since renamed or removed would otherwise be found only
when someone next wants its numbers (benchmarks/field_trips.py had kept importing a removed
calibration.predict). Importing runs nothing: each benchmark works under ``__main__`` only."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.mark.parametrize("path", sorted(BENCHMARKS.glob("*.py")), ids=lambda path: path.name)
def test_the_benchmark_imports(path, monkeypatch):
    monkeypatch.syspath_prepend(str(BENCHMARKS))   # the benchmarks import their shared helpers by name
    spec = importlib.util.spec_from_file_location(f"benchmark_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, spec.name, module)
    spec.loader.exec_module(module)
    assert callable(getattr(module, "main", None)) or path.stem in ("baseline", "timing", "peers_worker"), \
        f"{path.name} has no main()"
