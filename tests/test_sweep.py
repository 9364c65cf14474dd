"""``hookload sweep`` on a real Dask scheduler with two worker processes on the loopback interface."""
import logging
from pathlib import Path

import pandas as pd
import pytest
from dask.distributed import LocalCluster

from hookload import sweep
from hookload.cli import main

ROOT = Path(__file__).resolve().parents[1]
TEST01 = ROOT / "scenarios" / "test01_20Hz.toml"


def hookload_sweep(*arguments) -> int:
    return main(["sweep", *(str(argument) for argument in arguments)])


@pytest.fixture(scope="module")
def scheduler():
    with LocalCluster(host="127.0.0.1", n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=logging.ERROR) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        yield cluster.scheduler_address


@pytest.fixture
def sweep_on(scheduler, fmu_dir, built_fmus, tmp_path):
    def run(*arguments, out: Path | None = None) -> tuple[int, Path]:
        out = out or tmp_path / "sweep"
        code = hookload_sweep(TEST01, "--scheduler", scheduler, "--fmu-dir", fmu_dir, "--out", out, "--no-progress",
                              *arguments)
        return code, out
    return run


def read_table(out: Path) -> pd.DataFrame:
    return pd.read_csv(out / sweep.TABLE_FILE, keep_default_na=False, na_values=[""])


def test_friction_grid_gives_one_row_per_variant_and_a_hook_load_rising_with_friction(sweep_on):
    code, out = sweep_on("--grid", "mu_kinetic_bha=0.6,0.7,0.8", "--stop-time", 3)
    assert code == 0
    assert sorted(path.name for path in out.iterdir()) == [sweep.TABLE_FILE, sweep.PLOT_FILE]
    table = read_table(out)
    assert list(table["variant"]) == [0, 1, 2]
    assert list(table["mu_kinetic_bha"]) == [0.6, 0.7, 0.8]
    assert set(table["status"]) <= {"pass", "fail"}
    assert table["error"].isna().all()
    assert (table["simulated_s"] == 3.0).all()
    mean = table["hook_load_mean_N"]
    assert mean.is_monotonic_increasing and mean.iloc[0] < mean.iloc[-1]
    assert (table["hook_load_peak_N"] >= mean).all() and (mean >= table["hook_load_min_N"]).all()
    # Friction far from the scenario's 0.835 misses the regression trace.
    assert "hook load RMS error" in table.loc[0, "failed_checks"]


def test_a_failing_variant_is_reported_in_its_row_and_the_others_run(sweep_on, tmp_path):
    traces = tmp_path / "traces"
    code, out = sweep_on("--grid", "hookload.mu_kinetic_bha=0.7,-1", "--stop-time", 2, "--traces", traces)
    assert code == 1
    assert sorted(path.name for path in traces.iterdir()) == ["variant_0000.csv"]
    assert pd.read_csv(traces / "variant_0000.csv")["time_s"].iloc[-1] == pytest.approx(2.0)
    table = read_table(out)
    assert list(table["status"].iloc[:1]) != ["error"]
    assert table.loc[1, "status"] == "error"
    assert "mu_kinetic_bha" in table.loc[1, "error"] and "out of range" in table.loc[1, "error"]
    assert pd.isna(table.loc[1, "hook_load_mean_N"]) and table.loc[0, "hook_load_mean_N"] > 0


def test_the_same_seed_gives_the_same_table(sweep_on, tmp_path):
    arguments = ("--samples", 3, "--range", "mu_kinetic_bha=0.6:0.8", "--grid", "simulation.step_s=0.001,0.002",
                 "--stop-time", 2)
    tables = []
    for name, seed in (("first", 5), ("again", 5), ("other", 6)):
        code, out = sweep_on(*arguments, "--seed", seed, out=tmp_path / name)
        assert code == 0
        tables.append(read_table(out).drop(columns="wall_s"))
    first, again, other = tables
    assert len(first) == 6 and list(first["variant"]) == list(range(6))
    assert list(first["simulation.step_s"]) == [0.001] * 3 + [0.002] * 3
    assert list(first["mu_kinetic_bha"].iloc[:3]) == list(first["mu_kinetic_bha"].iloc[3:])
    pd.testing.assert_frame_equal(first, again)
    assert not first["mu_kinetic_bha"].equals(other["mu_kinetic_bha"])


@pytest.mark.parametrize("arguments, named", [
    (("--grid", "mu_kinetic_bhaa=0.7,0.8"), "mu_kinetic_bhaa"),
    (("--grid", "components.hookload.parameters.no_such=1"), "components.hookload.parameters.no_such"),
    (("--grid", "simulation.stop=1,2"), "simulation.stop"),
    (("--grid", "hookload.hook_load=1"), "hookload.hook_load"),
    (("--grid", "mu_kinetic_bha"), "mu_kinetic_bha"),
    (("--grid", "mu_kinetic_bha=0.7,,0.8"), "mu_kinetic_bha"),
    (("--samples", 2, "--range", "mu_kinetic_bha=0.9:0.6"), "mu_kinetic_bha"),
    (("--samples", 2, "--range", "mu_kinetic_bha=low:high"), "mu_kinetic_bha"),
    (("--samples", 2, "--range", "annulus_sections=0:1"), "annulus_sections"),
    (("--range", "mu_kinetic_bha=0.6:0.8"), "--range"),
    (("--grid", "mu_kinetic_bha=0.7", "--grid", "hookload.mu_kinetic_bha=0.8"), "mu_kinetic_bha"),
    ((), "nothing to sweep"),
])
def test_bad_sweep_arguments_exit_2_with_one_line_and_write_nothing(arguments, named, fmu_dir, built_fmus,
                                                                    tmp_path, capsys):
    out = tmp_path / "sweep"
    assert hookload_sweep(TEST01, "--fmu-dir", fmu_dir, "--out", out, "--no-progress", *arguments) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and named in lines[0]
    assert not out.exists()


def test_an_interrupted_sweep_writes_no_table(monkeypatch, fmu_dir, built_fmus, tmp_path, capsys):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep, "run_on_dask", interrupted)
    out = tmp_path / "sweep"
    assert hookload_sweep(TEST01, "--grid", "mu_kinetic_bha=0.7", "--fmu-dir", fmu_dir, "--out", out,
                          "--no-progress") == 130
    assert not out.exists()
    assert "no table was written" in capsys.readouterr().err


def test_grid_variants_are_the_cartesian_product_in_axis_order():
    axes = [sweep.Axis("a", "simulation.a", ("1", "2")), sweep.Axis("b", "simulation.b", ("true", "'x'", "3.5"))]
    plan = sweep.variants(axes, [], None, 0)
    assert [variant.index for variant in plan] == list(range(6))
    assert [tuple(variant.values.values()) for variant in plan] == [
        (1, True), (1, "x"), (1, 3.5), (2, True), (2, "x"), (2, 3.5)]
    assert plan[1].overrides == ("simulation.a=1", "simulation.b='x'")


def test_monte_carlo_draws_stay_in_their_ranges_and_round_integer_parameters():
    axes = [sweep.Axis("mu", "k.mu", low=0.2, high=0.4), sweep.Axis("n", "k.n", low=5, high=9, integer=True)]
    plan = sweep.variants([], axes, 50, 3)
    assert len(plan) == 50
    assert all(0.2 <= v.values["mu"] <= 0.4 and isinstance(v.values["n"], int) and 5 <= v.values["n"] <= 9
               for v in plan)
    assert plan[7].overrides == (f"k.mu={plan[7].values['mu']!r}", f"k.n={plan[7].values['n']}")
