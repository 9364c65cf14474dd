"""The variant sets ``hookload validate`` runs besides the shipped tests: every test at more seeds of
the friction fluctuation, and the damping variants of the dry tests; and their traces."""
from __future__ import annotations

from pathlib import Path

from .traces import Trace, traces_in

# Every test is also run with these seeds of the friction fluctuation (`seed` in
# scenarios/common/lab_rig.toml; 1 is the shipped one), into runs/seed<N>/: a row passes only if
# it holds for every seed.
SEEDS = (1, 2, 3, 4, 5)
SEEDED_TESTS = tuple(range(1, 19))
# The top-spring damping is calibrated with T5 and T7 in view (scenarios/common/lab_rig.toml): the
# dry tests that T5 and T7 share a speed series in are also run, at every seed, with the damping on
# either side of the shipped value and with the friction fluctuation drawn in time as it was
# before the rough wall (renewed every 0.1 s), into runs/<variant>/seed<N>/.
DAMPING_TESTS = (1, 2, 3, 7, 8, 9)
DAMPING_VARIANTS = {
    "damping10": {"top_spring_damping": 10.0},
    "damping30": {"top_spring_damping": 30.0},
    "in_time": {"friction_noise_length": 0.0, "friction_noise_interval": 0.1},
}


def load_seeded_traces(runs_dir: Path, traces: dict[int, Trace]) -> dict[int, dict[int, Trace]]:
    """``{seed: {test: Trace}}`` of ``SEEDED_TESTS``: seed 1 from ``traces``, the others from
    ``runs_dir/seed<N>/`` where ``hookload validate`` ran them."""
    seeded = {SEEDS[0]: {n: traces[n] for n in SEEDED_TESTS}}
    for seed in SEEDS[1:]:
        seeded[seed] = traces_in(Path(runs_dir) / f"seed{seed}", SEEDED_TESTS)
    return seeded


def damping_runs(runs_dir: Path, seeded: dict[int, dict[int, Trace]]) -> dict[str, dict[int, dict[int, Trace]]]:
    """``{variant: {seed: {test: Trace}}}`` of ``DAMPING_TESTS``: "shipped" from ``seeded``, each of
    ``DAMPING_VARIANTS`` from ``runs_dir/<variant>/seed<N>/``."""
    runs = {"shipped": {seed: {n: traces[n] for n in DAMPING_TESTS} for seed, traces in seeded.items()}}
    for name in DAMPING_VARIANTS:
        runs[name] = {seed: traces_in(Path(runs_dir) / name / f"seed{seed}", DAMPING_TESTS) for seed in SEEDS}
    return runs
