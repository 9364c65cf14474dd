"""The regression limits of the shipped scenarios are tight enough to catch a change of the
physics: two small changes of the rig's assumed parameters fail the dry tests against their
shipped references.  That the unchanged scenarios pass is shown by
``test_validation.py::test_every_shipped_scenario_passes_its_regression_checks``."""
from __future__ import annotations

from pathlib import Path

import pytest

from hookload.cosim import runs
from hookload.scenarios.loading import parse
from hookload.scenarios.resolving import resolve

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
RESTRICTIONS = "components.hookload.parameters.restrictions"
PERTURBATIONS = {
    # peaks 1-3 (restriction heights) 20 N -> 26 N, peak 4 unchanged
    "peaks 1-3 at 26 N": f'{RESTRICTIONS}="3.87, 0.03, 26, 26, shoulder; 2.52, 0.03, 26, 26, shoulder; '
                         '1.83, 0.03, 26, 26, shoulder; 0.73, 0.03, 60, 60, shoulder"',
    "top-spring damping 25 N s/m": "components.hookload.parameters.top_spring_damping=25.0",
}
HOOK_LOAD_CHECKS = ("hook load RMS error", "hook load max abs error")


@pytest.mark.parametrize("name", ["test01_20Hz", "test03_60Hz"])
@pytest.mark.parametrize("perturbation", list(PERTURBATIONS))
def test_a_small_change_of_the_rig_fails_the_regression_checks(built_fmus, tmp_path, name, perturbation):
    path = SCENARIOS / f"{name}.toml"
    shipped = parse(path).document.data["components"]["hookload"]["parameters"]
    assert shipped["top_spring_damping"] == 20.0 and shipped["restrictions"].count(", 20, 20, shoulder") == 3
    scenario = resolve(parse(path, [PERTURBATIONS[perturbation]]), built_fmus)
    row = runs.run_scenario(scenario, tmp_path)
    assert row["status"] == "fail", row["checks"]
    for check in HOOK_LOAD_CHECKS:
        line = next(line for line in row["checks"] if line.startswith(check + ":"))
        assert line.endswith("(fail)"), line
