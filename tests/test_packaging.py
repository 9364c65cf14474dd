"""What the package declares agrees with what it needs and with what CI installs."""
from __future__ import annotations

import re
import tomllib
from pathlib import Path

from packaging.specifiers import SpecifierSet

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def _constraints() -> dict[str, str]:
    pins = {}
    for line in (ROOT / ".ci" / "constraints.txt").read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, version = line.split("==")
            pins[name.strip().lower()] = version.strip()
    return pins


def test_requires_python_admits_no_version_without_tomllib():
    sources = [*(ROOT / "runner").rglob("*.py"), *(ROOT / "fmu_src").rglob("*.py")]
    users = [path for path in sources if re.search(r"^import tomllib$", path.read_text(), re.MULTILINE)]
    assert users, "no module imports tomllib: this test proves nothing"
    allowed = SpecifierSet(PYPROJECT["project"]["requires-python"])
    assert "3.10" not in allowed, f"{users[0].relative_to(ROOT)} imports tomllib, new in Python 3.11"
    assert "3.11" in allowed


def test_ci_installs_the_pinned_versions_the_readme_states():
    pins = _constraints()
    assert {"fmpy", "libcosimpy", "pythonfmu"} <= set(pins)
    assert "-c .ci/constraints.txt" in (ROOT / ".ci" / "run").read_text()
    readme = (ROOT / "README.md").read_text()
    for name, version in pins.items():
        assert f"{name} {version}" in readme, f"README does not state the tested {name} {version}"
