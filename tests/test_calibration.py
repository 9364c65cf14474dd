"""The rig's three fitted values, refitted from scratch on their observations."""
from pathlib import Path

import pytest

from hookload.validation import calibration

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


@pytest.fixture(scope="module")
def fits(fmu_dir, built_fmus):
    return calibration.fit_all(SCENARIOS, fmu_dir)


@pytest.mark.parametrize("name, scenario, target", [("dry", "test01_20Hz.toml", 140.0),
                                                    ("wet", "test04_20Hz_circ.toml", 127.5)])
def test_refit_meets_its_target_and_agrees_with_the_file_to_its_last_digit(fits, name, scenario, target):
    """The secant fit reaches the observation's mean; the coefficient the file states lies
    within one unit of its last digit (0.001) of the refit (see docs/validation/README.md)."""
    fit = fits[name]
    assert (fit.scenario, fit.target_N) == (scenario, target)
    assert fit.mean_N == pytest.approx(target, abs=calibration.MEAN_TOLERANCE_N) and fit.runs <= 4
    assert fit.shipped == calibration.shipped_coefficient(SCENARIOS / scenario)
    assert abs(fit.fitted - fit.shipped) <= 10 ** -calibration.DIGITS + 1e-12


def test_beta_refit_meets_its_lowering_and_agrees_with_the_file_to_its_last_digit(fits):
    """The 52 mm section's viscous friction beta (s/m): the lowering of test 1's mean below test
    7's over travel 1.5-2.6 m reaches its target, and the file's beta lies within 0.001 s/m of the
    refit; every 52 mm row of the scenarios (the short-washout tests repeat it) states that beta
    with friction scale 1."""
    fit = fits["beta"]
    assert fit.target_N == calibration.LOWERING_TARGET_N == 1.5
    assert fit.mean_N == pytest.approx(fit.target_N, abs=calibration.MEAN_TOLERANCE_N) and fit.runs <= 5
    assert abs(fit.fitted - fit.shipped) <= 10 ** -calibration.DIGITS + 1e-12
    for path in sorted(SCENARIOS.glob("test*.toml")):
        if "exp1" not in path.name:
            assert calibration.section_row(path)[3:] == [1.0, fit.shipped], path.name
