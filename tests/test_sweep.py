"""``hookload sweep`` on a real Dask scheduler with two worker processes on the loopback interface,
and on a scheduler and a worker started as a user starts them, in folders of their own."""
import csv
import dataclasses
import json
import logging
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from dask.distributed import Client, LocalCluster

from hookload.cli import main
from hookload.cosim import sweep, worker_inputs
from hookload.scenarios import scenario_data
from hookload.scenarios.loading import parse
from hookload.scenarios.references import ReferenceUnavailable
from hookload.scenarios.resolving import resolve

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


def table_without_wall_time(out: Path) -> list[list[str]]:
    """The table's text, cell by cell, without the wall time (the one column that differs from run to run)."""
    with (out / sweep.TABLE_FILE).open(newline="") as handle:
        rows = list(csv.reader(handle))
    wall = rows[0].index("wall_s")
    return [row[:wall] + row[wall + 1:] for row in rows]


def _started(command: list[str], cwd: Path, env: dict, log: Path) -> subprocess.Popen:
    with log.open("w") as handle:
        return subprocess.Popen(command, cwd=cwd, env=env, stdout=handle, stderr=subprocess.STDOUT)


@pytest.fixture(scope="module")
def cluster_elsewhere(tmp_path_factory):
    """A scheduler and one worker started with ``dask scheduler`` and ``dask worker`` on the loopback
    interface, each in an empty folder, with another HOME and temporary folder than the client's."""
    root = tmp_path_factory.mktemp("elsewhere")
    folders = {name: root / name for name in ("scheduler", "worker", "home", "tmp")}
    for folder in folders.values():
        folder.mkdir()
    env = {key: value for key, value in os.environ.items() if key not in ("PYTHONPATH", "PWD")}
    env.update(HOME=str(folders["home"]), TMPDIR=str(folders["tmp"]))
    address_file = root / "scheduler.json"
    processes = [_started([sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port", "0",
                           "--no-dashboard", "--scheduler-file", str(address_file)],
                          folders["scheduler"], env, root / "scheduler.log")]
    try:
        deadline = time.monotonic() + 60
        while not address_file.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        address = json.loads(address_file.read_text())["address"]
        processes.append(_started([sys.executable, "-m", "dask", "worker", address, "--nworkers", "1",
                                   "--nthreads", "1", "--no-dashboard"], folders["worker"], env, root / "worker.log"))
        with Client(address, timeout="30s") as client:
            client.wait_for_workers(1, timeout=60)
        yield address, folders
    finally:
        for process in reversed(processes):
            process.terminate()
            process.wait(timeout=30)


def test_friction_grid_gives_one_row_per_variant_and_a_hook_load_rising_with_friction(sweep_on, tmp_path):
    traces = tmp_path / "traces"
    code, out = sweep_on("--grid", "mu_kinetic_bha=0.6,0.7,0.8", "--stop-time", 4, "--traces", traces)
    assert code == 0
    assert sorted(path.name for path in out.iterdir()) == [sweep.TABLE_FILE, sweep.PLOT_FILE]
    table = read_table(out)
    assert list(table["variant"]) == [0, 1, 2]
    assert list(table["mu_kinetic_bha"]) == [0.6, 0.7, 0.8]
    # A variant is another system: the base scenario's regression references do not judge it, and
    # test 1 has no other deciding check.
    assert set(table["status"]) == {sweep.RAN} and table["failed_checks"].isna().all()
    assert table["error"].isna().all()
    assert (table["simulated_s"] == 4.0).all()
    mean = table["hook_load_mean_N"]
    assert mean.is_monotonic_increasing and mean.iloc[0] < mean.iloc[-1]
    assert (table["hook_load_peak_N"] >= mean).all() and (mean >= table["hook_load_min_N"]).all()
    for index, row in table.iterrows():
        trace = pd.read_csv(sweep.trace_path(traces, index))
        steady = trace["block_velocity_m_per_s"] >= 0.99 * trace["block_velocity_m_per_s"].max()
        assert 0 < steady.sum() < len(trace)
        assert row["hook_load_mean_N"] == pytest.approx(trace["hook_load_N"][steady].mean(), rel=1e-8)   # the trace holds 10 digits
        assert row["hook_load_min_N"] == pytest.approx(trace["hook_load_N"][steady].min(), rel=1e-8)
        # Not the rest before the pull: the whole trace's mean is lower, and its minimum is the 0 N at t = 0.
        assert trace["hook_load_N"].mean() < row["hook_load_mean_N"] - 5.0
        assert trace["hook_load_N"].min() == 0.0 and row["hook_load_min_N"] > 0.5 * row["hook_load_mean_N"]


def test_with_references_a_variant_is_judged_by_the_base_scenarios_regression_trace(sweep_on):
    code, out = sweep_on("--grid", "mu_kinetic_bha=0.6,0.846", "--stop-time", 3, "--references")
    assert code == 0
    table = read_table(out)
    # Friction far from the scenario's 0.846 misses the regression trace; the scenario's own value does not.
    assert list(table["status"]) == ["fail", "pass"]
    assert "hook load RMS error" in table.loc[0, "failed_checks"]


def test_a_failing_variant_is_reported_in_its_row_and_the_others_run(sweep_on, tmp_path):
    traces = tmp_path / "traces"
    # 0.1 is in mu_static_bha's range but below mu_kinetic_bha: the FMU refuses it as it starts.
    code, out = sweep_on("--grid", "hookload.mu_static_bha=1.0,0.1", "--stop-time", 2, "--traces", traces)
    assert code == 1
    assert sorted(path.name for path in traces.iterdir()) == ["variant_0000.csv"]
    assert pd.read_csv(traces / "variant_0000.csv")["time_s"].iloc[-1] == pytest.approx(2.0)
    table = read_table(out)
    assert list(table["status"].iloc[:1]) != ["error"]
    assert table.loc[1, "status"] == "error"
    assert "mu_static_bha' = 0.1: accepted >= mu_kinetic_bha" in table.loc[1, "error"]
    assert pd.isna(table.loc[1, "hook_load_mean_N"]) and table.loc[0, "hook_load_mean_N"] > 0


def test_a_trace_that_cannot_be_written_makes_its_row_an_error(sweep_on, tmp_path):
    not_a_folder = tmp_path / "traces"
    not_a_folder.write_text("")
    code, out = sweep_on("--grid", "mu_kinetic_bha=0.7", "--stop-time", 2, "--traces", not_a_folder)
    assert code == 1
    table = read_table(out)
    assert table.loc[0, "status"] == "error" and "the trace could not be written" in table.loc[0, "error"]
    assert not pd.isna(table.loc[0, "hook_load_mean_N"])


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
    (("--grid", "mu_kinetic_bha=0.7,abc"), "'abc' has the wrong type"),
    (("--grid", "seed=1,-3"), "seed: -3 is out of range"),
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


def test_workers_elsewhere_need_nothing_of_the_clients_files_and_give_the_local_table(
        cluster_elsewhere, fmu_dir, built_fmus, tmp_path, monkeypatch):
    address, folders = cluster_elsewhere
    inputs = tmp_path / "inputs"
    shutil.copytree(ROOT / "scenarios", inputs / "scenarios")
    shutil.copytree(fmu_dir, inputs / "build")
    run_on_dask = sweep.run_on_dask

    def with_the_inputs_removed(*args, **kwargs):
        shutil.rmtree(inputs)
        return run_on_dask(*args, **kwargs)

    arguments = ("--grid", "mu_kinetic_bha=0.6,0.7,0.8", "--stop-time", 2, "--no-progress")
    monkeypatch.setattr(sweep, "run_on_dask", with_the_inputs_removed)
    code = hookload_sweep(inputs / "scenarios" / TEST01.name, "--scheduler", address, "--fmu-dir", inputs / "build",
                          "--out", tmp_path / "elsewhere", "--traces", tmp_path / "elsewhere_traces", *arguments)
    monkeypatch.undo()
    assert not inputs.exists()
    elsewhere = read_table(tmp_path / "elsewhere")
    assert code == 0, list(elsewhere["error"])
    assert hookload_sweep(TEST01, "--workers", 2, "--fmu-dir", fmu_dir, "--out", tmp_path / "local",
                          "--traces", tmp_path / "local_traces", *arguments) == 0
    assert list(elsewhere["variant"]) == [0, 1, 2] and elsewhere["error"].isna().all()
    assert table_without_wall_time(tmp_path / "elsewhere") == table_without_wall_time(tmp_path / "local")
    names = sorted(path.name for path in (tmp_path / "local_traces").iterdir())
    assert names == [f"variant_000{index}.csv" for index in range(3)]
    assert all((tmp_path / "elsewhere_traces" / name).read_bytes() == (tmp_path / "local_traces" / name).read_bytes()
               for name in names)
    assert not any(folders["worker"].iterdir()), "the worker wrote into its working folder"
    assert not list(folders["tmp"].glob("hookload_sweep_*")), "the worker kept the sweep's FMUs"


def test_a_worker_with_another_hookload_fails_every_variant_with_one_message(sweep_on, monkeypatch):
    monkeypatch.setattr(worker_inputs, "installed_release", lambda: "hookload 0.0.1 (code 000000000000)")
    code, out = sweep_on("--grid", "mu_kinetic_bha=0.7,0.8", "--stop-time", 1)
    assert code == 1
    table = read_table(out)
    assert list(table["status"]) == ["error", "error"]
    assert table["error"].nunique() == 1
    message = table.loc[0, "error"]
    assert "the client hookload 0.0.1 (code 000000000000)" in message and "runs hookload " in message
    assert "accepted: the client's hookload installed on every worker" in message


def test_a_resolved_scenario_and_its_references_survive_plain_data(fmu_dir, built_fmus):
    scenario = resolve(parse(TEST01, ["components.hookload.parameters.mu_kinetic_bha=0.7"]), built_fmus)
    ids = {component.fmu: component.model for component in scenario.components.values()}
    data = scenario_data.to_data(scenario, ids)
    assert scenario_data.from_data(data, {model: built_fmus[model] for model in ids.values()}) == scenario
    settings = scenario_data.run_settings(scenario)
    assert settings["parameters"]["hookload"]["mu_kinetic_bha"] == 0.7
    base = resolve(parse(TEST01), built_fmus)
    assert scenario_data.with_run_settings(base, settings) == dataclasses.replace(scenario, document=base.document)
    unavailable = scenario_data.reference_from_data(scenario_data.reference_data(ReferenceUnavailable("why")))
    assert isinstance(unavailable, ReferenceUnavailable) and str(unavailable) == "why"


def test_a_sweep_whose_workers_all_go_gives_up_and_writes_the_finished_variants(fmu_dir, built_fmus, tmp_path,
                                                                                monkeypatch, capsys):
    monkeypatch.setattr(sweep, "NO_WORKER_TIMEOUT_S", 2.0)
    with LocalCluster(host="127.0.0.1", n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=logging.ERROR) as cluster:
        run_on_dask = sweep.run_on_dask

        def workers_gone_after_the_first(prepared, scheduler, workers, progress, traces):
            def after(row):
                progress(row)
                cluster.scale(0)          # the cluster's only worker goes: nothing else can run
            return run_on_dask(prepared, scheduler, workers, after, traces)

        monkeypatch.setattr(sweep, "run_on_dask", workers_gone_after_the_first)
        started = time.monotonic()
        # values every variant runs with (0.9 is above test01's static factor, 0.846: an error row of its
        # own), and variants long enough (5 s simulated) that the worker cannot finish the next two
        # before it is removed
        code = hookload_sweep(TEST01, "--scheduler", cluster.scheduler_address, "--fmu-dir", fmu_dir, "--out",
                              tmp_path / "sweep", "--no-progress", "--grid", "mu_kinetic_bha=0.7,0.75,0.8",
                              "--stop-time", 5.0)
    assert code == 1 and time.monotonic() - started < 60
    table = read_table(tmp_path / "sweep")
    assert list(table["variant"]) == [0, 1, 2]
    assert (table["status"] == "error").sum() >= 1 and table["error"].isna().sum() >= 1
    given_up = table.loc[table["status"] == "error", "error"]
    assert all("the scheduler had no worker for 2 s" in message for message in given_up)
    assert "Traceback" not in capsys.readouterr().err
