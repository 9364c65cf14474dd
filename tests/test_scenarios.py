"""Scenario files: the shipped 18-test matrix and field case, inheritance, and validation errors
that name the file, the key and what is accepted (exit code 2, nothing written)."""
from __future__ import annotations

import argparse
import os
import re
import textwrap
from pathlib import Path

import pytest

from hookload.cli import run
from hookload.scenarios.loading import parse, scenario_files
from hookload.scenarios.resolving import resolve
from hookload.scenarios.scenario import ScenarioError

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
TABLE_4 = {n: (f, e, c) for n, (f, e, c) in enumerate(
    ((f, e, c) for e in (0, 1, 2) for c in (False, True) for f in (20, 40, 60)), start=1)}
SECTIONS = {0: "3.21, 4.12, 0.052, 1.0, 0.190", 1: "3.21, 4.17, 0.082",
            2: "3.21, 3.27, 0.052, 1.0, 0.190; 3.27, 3.47, 0.082; 3.47, 4.12, 0.052, 1.0, 0.190"}


def cli(*arguments: str) -> int:
    parser = argparse.ArgumentParser(prog="hookload")
    run.register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args([str(a) for a in arguments])
    return args.run(args)


@pytest.fixture(scope="module")
def shipped(built_fmus):
    return {path.stem: resolve(parse(path), built_fmus) for path in scenario_files([SCENARIOS])}


def test_every_shipped_scenario_validates_and_the_matrix_mirrors_table_4(shipped):
    tests = {s.test_matrix["test"]: s for s in shipped.values() if s.test_matrix}
    assert sorted(tests) == list(range(1, 19))
    assert any(name.startswith("field_") for name in shipped)
    for number, (frequency, expansion, circulation) in TABLE_4.items():
        scenario = tests[number]
        assert scenario.name.startswith(f"test{number:02d}_{frequency}Hz")
        assert scenario.test_matrix == {"test": number, "motor_frequency_Hz": frequency, "expansion": expansion,
                                        "circulation": circulation}
        hookload = scenario.components["hookload"].parameters
        block = scenario.components["block"].parameters
        pump = scenario.components["pump"].parameters
        assert block["motor_frequency"] == frequency
        assert block["acceleration"] == pytest.approx(0.006 * frequency / 1.7, rel=1e-3)
        assert hookload.get("annulus_sections", SECTIONS[0]) == SECTIONS[expansion]
        assert hookload.get("annulus_filled", False) is circulation
        assert pump["flow_rate_setpoint"] == (0.000617 if circulation else 0.0)
        rig = "common/lab_circulating.toml" if circulation else "common/lab_rig.toml"
        assert f'extends = "{rig}"' in scenario.path.read_text()
        if circulation:
            assert hookload["mu_kinetic_pipe"] == 0.28
        assert scenario.stop_time >= 1.0 + 2 * 1.7 + (4.9 - 0.006 * frequency * 1.7) / (0.006 * frequency)


def test_rig_values_are_written_once():
    rig_keys = ("velocity_per_hz", "pull_distance", "step_s", "record_interval_s", "[[connections]]",
                'model = "HookLoad"', "max_internal_step", "mu_kinetic_bha", "annulus_filled", "restrictions",
                "top_spring_damping", "flow_rate_setpoint")
    for path in SCENARIOS.glob("test*.toml"):
        text = path.read_text()
        assert 'extends = "common/lab_' in text
        for key in rig_keys:
            assert key not in text, f"{path.name} repeats the rig's {key}"


def test_regression_checks_decide_and_lab_observations_are_informational(shipped):
    for scenario in shipped.values():
        deciding = [c for c in scenario.checks if not c.get("informational")]
        assert deciding and all(c.get("reference") == "regression" for c in deciding)
        kinds = {c["kind"] for c in scenario.checks}
        assert {"rms_error", "max_abs_error", "window_mean", "peak_time"} <= kinds
        for check in scenario.checks:
            if check["name"].startswith(("lab:", "thesis model:")):
                assert check["informational"] is True
    for number in (1, 4, 7, 10, 13, 16):
        scenario = next(s for s in shipped.values() if s.test_matrix.get("test") == number)
        assert scenario.references["thesis"]["kind"] == "thesis_model"


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text))
    return path


BASE = """
    [simulation]
    stop_time_s = 0.1
    step_s = 0.01

    [components.hookload]
    model = "HookLoad"

    [components.block]
    model = "BlockMotion"

    [[connections]]
    from = "block.block_velocity"
    to = "hookload.block_velocity"
"""


def problems(folder: Path, text: str, fmus) -> list[str]:
    path = write(folder, "bad.toml", text)
    with pytest.raises(ScenarioError) as caught:
        resolve(parse(path), fmus)
    return caught.value.lines


@pytest.mark.parametrize("edit, key, accepted", [
    (("[simulation]", "[simulation]\nstop_tme_s = 3"), "simulation.stop_tme_s", "accepted: start_time_s, stop_time_s"),
    (("step_s = 0.01", 'step_s = "fast"'), "simulation.step_s", "accepted: a communication step > 0 (s)"),
    (("step_s = 0.01", "step_s = -0.01"), "simulation.step_s", "must be greater than 0"),
    (('model = "BlockMotion"', 'fmu = "missing/Other.fmu"'), "components.block.fmu", "does not exist; accepted"),
    (('model = "BlockMotion"', 'model = "Blockmotion"'), "components.block.model", "accepted: one of the project's"),
    (("block.block_velocity", "block.block_speed"), "connections[0].from", "block_velocity"),
    (('to = "hookload.block_velocity"', 'to = "hookload.hook_load"'), "connections[0].to", "causality input"),
    (("block.block_velocity", "block.block_position"), "connections[0]", "same unit"),
    (("[components.hookload]", "[components.hookload]\nparameters = { pipe_lenght = 5.0 }"),
     "components.hookload.parameters.pipe_lenght", "pipe_length"),
    (("[components.hookload]", "[components.hookload]\nparameters = { pipe_length = true }"),
     "components.hookload.parameters.pipe_length", "accepted: a number"),
    (("[components.hookload]", "[components.hookload]\nparameters = { pipe_length = -1.0 }"),
     "components.hookload.parameters.pipe_length", "out of range"),
    (("step_s = 0.01", "step_s = 0.03"), "simulation.step_s", "divides"),
])
def test_each_problem_is_one_line_naming_file_key_and_accepted(tmp_path, built_fmus, edit, key, accepted):
    lines = problems(tmp_path, BASE.replace(*edit), built_fmus)
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"{tmp_path / 'bad.toml'}: {key}:")
    assert accepted in lines[0] and "accepted" in lines[0]


def test_type_mismatch_between_connected_variables(tmp_path, built_fmus):
    text = BASE.replace("block.block_velocity", "hookload.stuck_element_count").replace(
        'to = "hookload.block_velocity"', 'to = "block2.motor_frequency"')
    lines = problems(tmp_path, text + '\n[components.block2]\nmodel = "BlockMotion"\n', built_fmus)
    assert any("connections[0]" in line for line in lines)


def test_error_in_an_extended_file_names_that_file(tmp_path, built_fmus):
    write(tmp_path, "common/rig.toml", BASE.replace("[simulation]", "[simulation]\nsheme = 'jacobi'"))
    path = write(tmp_path, "child.toml", 'extends = "common/rig.toml"\n')
    with pytest.raises(ScenarioError) as caught:
        parse(path)
    assert caught.value.lines == [
        f"{tmp_path / 'common' / 'rig.toml'}: simulation.sheme: unknown key; accepted: start_time_s, stop_time_s, "
        "step_s, record_interval_s, scheme, max_steps"]


def test_extends_merges_tables_replaces_lists_and_resolves_paths(tmp_path, built_fmus):
    write(tmp_path, "common/rig.toml", BASE + '\n[record]\nvariables = ["hookload.hook_load"]\n')
    path = write(tmp_path, "case/child.toml", """
        extends = "../common/rig.toml"
        [simulation]
        stop_time_s = 0.2
        [components.block.parameters]
        motor_frequency = 40.0
        [record]
        variables = ["hookload.string_travel"]
        [references.measured]
        kind = "regression"
        file = "traces/run.csv"
    """)
    scenario = resolve(parse(path, ["components.block.parameters.start_time=0.5"]), built_fmus)
    assert scenario.stop_time == 0.2 and scenario.step == 0.01
    assert scenario.components["block"].parameters == {"motor_frequency": 40.0, "start_time": 0.5}
    assert scenario.recorded == ["hookload.string_travel"]
    assert Path(scenario.references["measured"]["file"]) == tmp_path / "case" / "traces" / "run.csv"
    assert [p.name for p in scenario.sources] == ["rig.toml", "child.toml"]


def test_extends_cycle_is_reported(tmp_path):
    write(tmp_path, "a.toml", 'extends = "b.toml"\n')
    write(tmp_path, "b.toml", 'extends = "a.toml"\n')
    with pytest.raises(ScenarioError, match="extend each other"):
        parse(tmp_path / "a.toml")


def test_toml_syntax_error_is_one_line(tmp_path):
    path = write(tmp_path, "broken.toml", "[simulation\nstop_time_s = 1\n")
    with pytest.raises(ScenarioError) as caught:
        parse(path)
    assert len(caught.value.lines) == 1 and "TOML syntax error" in caught.value.lines[0]


def test_bad_input_exits_2_and_writes_nothing(tmp_path, fmu_dir, built_fmus, capsys):
    good = write(tmp_path, "good.toml", BASE)
    bad = write(tmp_path, "bad.toml", BASE.replace("step_s = 0.01", "step_s = -1"))
    out = tmp_path / "results"
    assert cli("batch", good, bad, "--out", out, "--fmu-dir", fmu_dir, "--no-progress") == 2
    assert cli("run", bad, "--out", out, "--fmu-dir", fmu_dir, "--no-progress") == 2
    assert not out.exists()
    errors = capsys.readouterr().err.strip().splitlines()
    assert errors and all(re.match(r"error: .*bad\.toml: simulation\.step_s: .*accepted: ", line) for line in errors)


def test_help_of_every_command_has_an_example(capsys):
    for command in ("run", "batch", "reference"):
        with pytest.raises(SystemExit) as caught:
            cli(command, "--help")
        assert caught.value.code == 0
        assert "example:\n  hookload " + command in capsys.readouterr().out


def test_measured_trace_columns_and_units_are_checked_before_running(tmp_path, built_fmus):
    (tmp_path / "measured.csv").write_text("time_s,HKL [kN],reel\n0,0.1,0\n1,0.1,0.1\n")
    reference = """
        [references.lab]
        kind = "trace"
        file = "measured.csv"
        columns = { "hookload.hook_load" = "HKL [kN]", "hookload.string_travel" = "%s" }
    """
    lines = problems(tmp_path, BASE + textwrap.dedent(reference % "position"), built_fmus)
    assert len(lines) == 1 and "references.lab.columns.hookload.string_travel: column 'position' is not in" in lines[0]
    lines = problems(tmp_path, BASE + textwrap.dedent(reference % "reel"), built_fmus)
    assert len(lines) == 1 and "the unit of column 'reel' is not stated; accepted:" in lines[0]
    units = '\n    units = { "reel" = "kN" }'
    lines = problems(tmp_path, BASE + textwrap.dedent(reference % "reel") + units, built_fmus)
    assert len(lines) == 1 and "cannot convert 'kN' (force) to 'm' (length); accepted: a unit of length" in lines[0]


@pytest.mark.parametrize("kind", ["trace", "regression"])
@pytest.mark.parametrize("target, expected", [
    ("/etc/passwd", {"trace": "column 'time_s' is not in the header of passwd",
                     "regression": "/etc/passwd is not a regression reference"}),
    (".", {"trace": "is not a file; accepted: a CSV file", "regression": "is not a file; accepted: a regression CSV"}),
])
def test_a_reference_that_is_not_a_readable_csv_is_bad_input(tmp_path, fmu_dir, built_fmus, capsys, kind, target,
                                                             expected):
    reference = f"""
        [references.measured]
        kind = "{kind}"
        file = "{target}"
        columns = {{ "hookload.hook_load" = "hook_load_N" }}
    """ if kind == "trace" else f"""
        [references.measured]
        kind = "regression"
        file = "{target}"
    """
    path = write(tmp_path, "case.toml", BASE + textwrap.dedent(reference))
    out = tmp_path / "results"
    assert cli("run", path, "--out", out, "--fmu-dir", fmu_dir, "--no-progress") == 2
    assert not out.exists()
    err = capsys.readouterr().err
    assert "case.toml: references.measured." in err and expected[kind] in err


@pytest.mark.parametrize("rows, message", [
    ("0,1\n1,oops\n", "column 'hook_load_N', data row 2: 'oops' is not a number"),
    ("0,1\n0,2\n", "column 'time_s' does not increase"),
    ("", "has a header but no rows"),
])
def test_a_trace_reference_with_bad_rows_is_bad_input(tmp_path, built_fmus, rows, message):
    (tmp_path / "measured.csv").write_text("time_s,hook_load_N\n" + rows)
    reference = """
        [references.measured]
        kind = "trace"
        file = "measured.csv"
        columns = { "hookload.hook_load" = "hook_load_N" }
    """
    lines = problems(tmp_path, BASE + textwrap.dedent(reference), built_fmus)
    assert len(lines) == 1 and message in lines[0]


@pytest.mark.parametrize("declared", ['""', '"1"'])
def test_unitless_columns_may_be_declared_empty_or_one(tmp_path, built_fmus, declared):
    (tmp_path / "measured.csv").write_text("time_s,stuck\n0,10\n1,3\n")
    reference = f"""
        [references.measured]
        kind = "trace"
        file = "measured.csv"
        columns = {{ "hookload.stuck_element_count" = "stuck" }}
        units = {{ "stuck" = {declared} }}
    """
    path = write(tmp_path, "case.toml", BASE + textwrap.dedent(reference))
    assert resolve(parse(path), built_fmus).references["measured"]["units"]["stuck"] == declared.strip('"')


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
@pytest.mark.parametrize("edit, key", [
    (("stop_time_s = 0.1", "stop_time_s = VALUE"), "simulation.stop_time_s"),
    (("step_s = 0.01", "step_s = VALUE"), "simulation.step_s"),
    (("[components.hookload]", "[components.hookload]\nparameters = { pipe_length = VALUE }"),
     "components.hookload.parameters.pipe_length"),
])
def test_a_number_that_is_not_finite_is_refused_by_its_key(tmp_path, fmu_dir, built_fmus, capsys, value, edit, key):
    bad = write(tmp_path, "bad.toml", BASE.replace(edit[0], edit[1].replace("VALUE", value)))
    out = tmp_path / "results"
    assert cli("run", bad, "--out", out, "--fmu-dir", fmu_dir, "--no-progress") == 2
    assert not out.exists()
    errors = capsys.readouterr().err.strip().splitlines()
    assert errors == [f"error: {bad}: {key}: {value} is not a finite number; accepted: " + errors[0].split(
        "; accepted: ", 1)[-1]]


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
@pytest.mark.parametrize("key", ["simulation.stop_time_s", "components.block.parameters.motor_frequency"])
def test_a_set_override_that_is_not_finite_is_refused_by_its_key(tmp_path, fmu_dir, built_fmus, capsys, value,
                                                                 key):
    good = write(tmp_path, "good.toml", BASE)
    out = tmp_path / "results"
    assert cli("batch", good, "--set", f"{key}={value}", "--out", out, "--fmu-dir", fmu_dir, "--no-progress") == 2
    assert not out.exists()
    errors = capsys.readouterr().err.strip().splitlines()
    assert len(errors) == 1 and f": {key}: {value} is not a finite number; accepted: " in errors[0]


@pytest.mark.parametrize("override, key, message", [
    ("components.hookload.parameters.seed=2147483648", "components.hookload.parameters.seed",
     "2147483648 does not fit the FMU's 32-bit Integer; accepted: an integer in [-2147483648, 2147483647]"),
    ("simulation.stop_time_s=1e308", "simulation.stop_time_s", "1e+308 is above the maximum 1000000000.0"),
    ("simulation.step_s=1e-9", "simulation.stop_time_s",
     "(stop_time_s - start_time_s) / step_s = 1e+08 steps is above the limit of 5e+07; accepted: at most 50000000 "
     "steps, or a higher simulation.max_steps (e.g. --set simulation.max_steps=N)"),
])
def test_a_run_too_big_for_the_fmus_or_the_machine_is_refused_before_it_runs(tmp_path, fmu_dir, built_fmus, capsys,
                                                                             override, key, message):
    good = write(tmp_path, "good.toml", BASE)
    out = tmp_path / "results"
    assert cli("run", good, "--set", override, "--out", out, "--fmu-dir", fmu_dir, "--no-progress") == 2
    assert not out.exists()
    errors = capsys.readouterr().err.strip().splitlines()
    assert len(errors) == 1 and f": {key}: {message}" in errors[0], errors


def test_max_steps_raises_the_limit_on_steps(tmp_path, built_fmus):
    good = write(tmp_path, "good.toml", BASE)
    with pytest.raises(ScenarioError, match="= 10 steps is above the limit of 9;"):
        resolve(parse(good, ["simulation.max_steps=9"]), built_fmus)
    assert resolve(parse(good, ["simulation.max_steps=10"]), built_fmus).stop_time == 0.1


@pytest.mark.parametrize("kind, message", [
    ("fifo", "is a named pipe (FIFO), not a regular file"),
    ("device", "is a character device, not a regular file"),
    ("folder", "is a folder, not a regular file"),
    ("large", "is 201 MB, above the limit of 200 MB"),
])
def test_an_extended_file_that_is_not_a_regular_file_is_refused_without_reading_it(tmp_path, kind, message):
    target = {"fifo": tmp_path / "rig.pipe", "device": Path("/dev/zero"), "folder": tmp_path / "rig",
              "large": tmp_path / "rig.toml"}[kind]
    if kind == "fifo":
        os.mkfifo(target)
    elif kind == "folder":
        target.mkdir()
    elif kind == "large":
        with target.open("wb") as handle:
            handle.truncate(201_000_000)
    path = write(tmp_path, "child.toml", f'extends = "{target}"\n')
    with pytest.raises(ScenarioError) as caught:
        parse(path)
    assert caught.value.lines == [f"{path}: extends: file {target} {message}; accepted: a TOML file, a regular file "
                                  "of at most 200 MB"]
