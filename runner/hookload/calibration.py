"""The two fitted parameters of the laboratory rig, refitted from scratch.

The BHA's kinetic friction (static equal to it: the rig shows no first high peak) is the one
parameter fitted to the laboratory, once dry and once wet:

* dry: the mean steady hook load of test 1 is 140 N (thesis 5.3.1, observation 1);
* wet: the mean steady hook load of test 4 is 125-130 N, taken as 127.5 N (thesis 5.3.2,
  observation 4).

The mean is the one the validation report measures (:meth:`hookload.validation.Trace.steady_mean`:
full pulling speed, string travel 0.3 to 4.6 m).  It grows almost linearly with the coefficient
(about the BHA's weight times sin 84 deg per unit, thesis eq. 4, 6), so a secant iteration from
the scenario's own value converges in two or three runs.

    python -m hookload.calibration            # both fits, compared with the scenario files
"""
from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

from . import master
from .build import ensure_fmus
from .scenario import parse, resolve
from .validation import Trace

PARAMETERS = "components.hookload.parameters"
TARGETS = {"dry": ("test01_20Hz.toml", 140.0), "wet": ("test04_20Hz_circ.toml", 127.5)}
DIGITS = 3            # the scenario files state the coefficient to 0.001
MEAN_TOLERANCE_N = 0.01


@dataclass
class Fit:
    """A fitted coefficient (rounded to ``DIGITS``), the mean it gives and the runs it took."""

    scenario: str
    target_N: float
    shipped: float
    fitted: float
    mean_N: float
    runs: int


def shipped_coefficient(path: Path) -> float:
    """The BHA's kinetic friction coefficient the scenario file (with what it extends) sets."""
    return float(parse(path).document.data["components"]["hookload"]["parameters"]["mu_kinetic_bha"])


def steady_mean(path: Path, coefficient: float, fmu_paths: dict) -> float:
    """Mean steady hook load (N) of the scenario with the BHA's friction set to ``coefficient``."""
    scenario = resolve(parse(path, [f"{PARAMETERS}.mu_kinetic_bha={coefficient!r}",
                                    f"{PARAMETERS}.mu_static_bha={coefficient!r}"]), fmu_paths)
    result = master.simulate(scenario)
    if result.failure:
        raise RuntimeError(f"{path.name}: {result.failure}")
    s = result.signals
    trace = Trace(0, result.time, s["hookload.hook_load"], s["hookload.string_travel"],
                  s["hookload.string_top_velocity"], s["block.block_velocity"],
                  s["hookload.friction_force"], s["hookload.fluid_drag_force"])
    return trace.steady_mean()


def fit(path: Path, target: float, fmu_paths: dict, max_runs: int = 8) -> Fit:
    """The coefficient whose steady mean is ``target`` N, by secant iteration from the file's value."""
    shipped = shipped_coefficient(path)
    points = [(shipped, steady_mean(path, shipped, fmu_paths))]
    points.append((shipped + 0.01, steady_mean(path, shipped + 0.01, fmu_paths)))
    while abs(points[-1][1] - target) > MEAN_TOLERANCE_N and len(points) < max_runs:
        (a, fa), (b, fb) = points[-2], points[-1]
        points.append((c := b + (target - fb) * (b - a) / (fb - fa), steady_mean(path, c, fmu_paths)))
    coefficient, mean = points[-1]
    return Fit(path.name, target, shipped, round(coefficient, DIGITS), mean, len(points))


def fit_all(scenarios_dir: Path, fmu_dir: Path) -> dict[str, Fit]:
    """Both fits, dry (test 1) and wet (test 4)."""
    fmu_paths = ensure_fmus(fmu_dir, ["BlockMotion", "HookLoad", "Pump"])
    return {name: fit(Path(scenarios_dir) / file, target, fmu_paths) for name, (file, target) in TARGETS.items()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m hookload.calibration", description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenarios", type=Path, default=Path("scenarios"), help="default: %(default)s")
    parser.add_argument("--fmu-dir", type=Path, default=Path("build"), help="default: %(default)s")
    args = parser.parse_args(argv)
    fits = fit_all(args.scenarios, args.fmu_dir)
    for name, f in fits.items():
        print(f"{name}: {f.scenario}: mu_kinetic_bha = {f.fitted:.{DIGITS}f} gives {f.mean_N:.2f} N "
              f"(target {f.target_N:g} N, {f.runs} runs); the file states {f.shipped:.{DIGITS}f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
