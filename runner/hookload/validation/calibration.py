"""The fitted parameters of the laboratory rig, refitted from scratch.

Three values are fitted to the laboratory, in this order (each fit takes the other values as
the scenario files state them):

1. the BHA's viscous friction in the 52 mm section, beta (s/m; Coulomb plus viscous friction
   mu_k N (1 + beta abs(v)), Armstrong-Helouvry 1991; Olsson et al. 1998; the fifth column of its
   ``annulus_sections`` row), on observation 7 (thesis 5.3.3): with the long washout, dry, "nearly
   no difference" at 20 Hz, a lower mean at 40 and 60 Hz over string travel 1.5-2.6 m.  In a dry
   test the washout differs from the 52 mm section only by that section's friction, and the
   viscous part grows with speed, so the lowering at 40 Hz is twice that at 20 Hz: any beta > 0
   gives the lowering at 40 and 60 Hz, and "nearly no difference" (target 9: at most 3 N) bounds
   it from above.  The fitted quantity is the lowering at 20 Hz, the mean of test 1 minus that of
   test 7 over that travel, put at 1.5 N, the middle of the 0-3 N the observation admits
   (test 7 does not depend on beta: it is run once);
2. the BHA's kinetic friction dry (static equal to it: the rig shows no first high peak): the
   mean steady hook load of test 1 is 140 N (thesis 5.3.1, observation 1);
3. the BHA's kinetic friction wet: the mean steady hook load of test 4 is 125-130 N, taken as
   127.5 N (thesis 5.3.2, observation 4).

The steady mean is the one the validation report measures (:meth:`hookload.validation.traces.Trace.steady_mean`:
full pulling speed, string travel 0.3 to 4.6 m).  It grows almost linearly with the coefficient
(about the BHA's weight times sin 84 deg per unit, thesis eq. 4, 6), and the lowering of 1 grows
linearly with beta, so a secant iteration from the scenario's own value converges in two or
three runs.  Beta changes test 1's mean (by about 3 N per s/m), so the dry friction is fitted
after it; the dry friction changes the lowering in proportion (beta multiplies mu_k), so the two
are fitted in turn until neither moves (from the thesis's scale 1.0875 replaced by beta 0.2 and
the dry friction 0.835: beta 0.195, dry 0.848, then beta 0.192, dry 0.848; refitted once the
fluctuation became a rough wall and the damping 20 N s/m: beta 0.191, dry 0.846, wet 0.932, then
beta 0.190, dry 0.846); the files state that fixed point, which ``tests/test_calibration.py`` checks.

    python -m hookload.validation.calibration    # the three fits, compared with the scenario files
"""
from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

from ..cosim import master
from ..fmus.build import ensure_fmus
from ..scenarios.loading import parse
from ..scenarios.resolving import resolve
from .targets import WASHOUT_TRAVEL_M
from .traces import Trace

PARAMETERS = "components.hookload.parameters"
TARGETS = {"dry": ("test01_20Hz.toml", 140.0), "wet": ("test04_20Hz_circ.toml", 127.5)}
DIGITS = 3            # the scenario files state the coefficient to 0.001 (beta to 0.001 s/m)
MEAN_TOLERANCE_N = 0.01
# Fit 1: the 52 mm section's row (annulus_sections of scenarios/common/lab_rig.toml), the test
# without and the test with the long washout at 20 Hz, the travel window of target 9 (m) and the
# lowering sought there (N): the middle of the 0 to 3 N of target 9's "nearly no difference".
SECTION_SCENARIO, WASHOUT_SCENARIO = "test01_20Hz.toml", "test07_20Hz_exp1.toml"
LOWERING_TARGET_N = 1.5


@dataclass
class Fit:
    """A fitted value (rounded to ``DIGITS``), the mean (for beta: the lowering) it gives and the
    runs it took."""

    scenario: str
    target_N: float
    shipped: float
    fitted: float
    mean_N: float
    runs: int


def shipped_coefficient(path: Path) -> float:
    """The BHA's kinetic friction coefficient the scenario file (with what it extends) sets."""
    return float(parse(path).document.data["components"]["hookload"]["parameters"]["mu_kinetic_bha"])


def section_row(path: Path) -> list[float]:
    """The 52 mm section's row of the scenario's ``annulus_sections``: top, bottom, diameter,
    friction scale, friction per speed (the optional columns with their defaults)."""
    text = parse(path).document.data["components"]["hookload"]["parameters"]["annulus_sections"]
    rows = [[float(cell) for cell in row.split(",")] for row in text.split(";") if row.strip()]
    row = next(r for r in rows if r[2] == 0.052)
    return row + [1.0, 0.0][len(row) - 3:]


def shipped_friction_per_speed(path: Path) -> float:
    """The 52 mm section's beta (s/m) as the scenario file (with what it extends) states it."""
    return section_row(path)[4]


def _trace(path: Path, overrides: list[str], fmu_paths: dict) -> Trace:
    scenario = resolve(parse(path, overrides), fmu_paths)
    result = master.simulate(scenario)
    if result.failure:
        raise RuntimeError(f"{path.name}: {result.failure}")
    s = result.signals
    return Trace(0, result.time, s["hookload.hook_load"], s["hookload.string_travel"],
                 s["hookload.string_top_velocity"], s["block.block_velocity"],
                 s["hookload.friction_force"], s["hookload.fluid_drag_force"])


def steady_mean(path: Path, coefficient: float, fmu_paths: dict) -> float:
    """Mean steady hook load (N) of the scenario with the BHA's friction set to ``coefficient``."""
    return _trace(path, [f"{PARAMETERS}.mu_kinetic_bha={coefficient!r}",
                         f"{PARAMETERS}.mu_static_bha={coefficient!r}"], fmu_paths).steady_mean()


def travel_mean(path: Path, beta: float, fmu_paths: dict) -> float:
    """Mean hook load (N) over target 9's travel window of the scenario with the 52 mm section's
    friction per speed set to ``beta`` (s/m)."""
    top, bottom, diameter, scale, _ = section_row(path)
    sections = f"{top:g}, {bottom:g}, {diameter:g}, {scale:g}, {beta!r}"
    return _trace(path, [f'{PARAMETERS}.annulus_sections="{sections}"'], fmu_paths).travel_mean(*WASHOUT_TRAVEL_M)


def _secant(quantity, start: float, target: float, max_runs: int) -> tuple[float, float, int]:
    """The value where ``quantity`` meets ``target`` (to MEAN_TOLERANCE_N), by secant iteration
    from ``start`` and ``start`` + 0.01: the value, the quantity there, the runs it took."""
    points = [(start, quantity(start))]
    points.append((start + 0.01, quantity(start + 0.01)))
    while abs(points[-1][1] - target) > MEAN_TOLERANCE_N and len(points) < max_runs:
        (a, fa), (b, fb) = points[-2], points[-1]
        points.append((c := b + (target - fb) * (b - a) / (fb - fa), quantity(c)))
    value, reached = points[-1]
    return value, reached, len(points)


def fit(path: Path, target: float, fmu_paths: dict, max_runs: int = 8) -> Fit:
    """The coefficient whose steady mean is ``target`` N, by secant iteration from the file's value."""
    shipped = shipped_coefficient(path)
    coefficient, mean, runs = _secant(lambda c: steady_mean(path, c, fmu_paths), shipped, target, max_runs)
    return Fit(path.name, target, shipped, round(coefficient, DIGITS), mean, runs)


def fit_friction_per_speed(scenarios_dir: Path, fmu_paths: dict, max_runs: int = 8) -> Fit:
    """Beta (s/m) whose lowering of test 1's mean below test 7's over the travel window is
    ``LOWERING_TARGET_N``, by secant iteration from the file's value (``mean_N``: the lowering)."""
    section, washout = Path(scenarios_dir) / SECTION_SCENARIO, Path(scenarios_dir) / WASHOUT_SCENARIO
    shipped = shipped_friction_per_speed(section)
    without = _trace(washout, [], fmu_paths).travel_mean(*WASHOUT_TRAVEL_M)
    beta, lowering, runs = _secant(lambda b: travel_mean(section, b, fmu_paths) - without, shipped,
                                   LOWERING_TARGET_N, max_runs)
    return Fit(f"{SECTION_SCENARIO} - {WASHOUT_SCENARIO}", LOWERING_TARGET_N, shipped, round(beta, DIGITS), lowering,
               runs + 1)


def fit_all(scenarios_dir: Path, fmu_dir: Path) -> dict[str, Fit]:
    """The three fits in their order: beta (tests 1 and 7), dry friction (test 1), wet (test 4)."""
    fmu_paths = ensure_fmus(fmu_dir, ["BlockMotion", "HookLoad", "Pump"])
    fits = {"beta": fit_friction_per_speed(Path(scenarios_dir), fmu_paths)}
    fits.update({name: fit(Path(scenarios_dir) / file, target, fmu_paths) for name, (file, target) in TARGETS.items()})
    return fits


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m hookload.validation.calibration",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenarios", type=Path, default=Path("scenarios"), help="default: %(default)s")
    parser.add_argument("--fmu-dir", type=Path, default=Path("build"), help="default: %(default)s")
    args = parser.parse_args(argv)
    fits = fit_all(args.scenarios, args.fmu_dir)
    beta = fits["beta"]
    print(f"beta: {beta.scenario}: friction_per_speed_s_per_m = {beta.fitted:.{DIGITS}f} s/m in the 52 mm section "
          f"gives a lowering of {beta.mean_N:.2f} N over travel {WASHOUT_TRAVEL_M[0]:g}-{WASHOUT_TRAVEL_M[1]:g} m "
          f"(target {beta.target_N:g} N, {beta.runs} runs); the file states {beta.shipped:.{DIGITS}f}")
    for name in TARGETS:
        f = fits[name]
        print(f"{name}: {f.scenario}: mu_kinetic_bha = {f.fitted:.{DIGITS}f} gives {f.mean_N:.2f} N "
              f"(target {f.target_N:g} N, {f.runs} runs); the file states {f.shipped:.{DIGITS}f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
