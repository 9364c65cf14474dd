"""The string linearised about steady sliding, against closed forms, the rod limit, the
laboratory rig's spring-mass estimate and the nonlinear model (directly and as an FMU)."""
import json
import math
import shutil

import control
import numpy as np
import pytest

from fmu_base import ParameterError
from hookload.linear.analysis import (LinearizeInputError, analyse, dc_gain, frequency_response, linearize_scenario,
                                      low_frequency_mass, modal_analysis, numerical_damping, resolving_step,
                                      rod_convergence, rod_frequencies, rod_parameters, scenario_operating_point,
                                      string_state_space)
from hookload_physics import HookLoadModel
from hookload_physics.linear import OperatingPointError, linearize

V0 = 0.12
# The rig's string in a long straight hole (no element leaves it), laminar mud for damping, and
# the unbiased theta = 1/2 scheme with a short internal step.
SLIDING = dict(string_top_md=1.0, hole_length=8.0, annulus_sections="", annulus_filled=True,
               mud_viscosity=0.02, theta=0.5, max_internal_step=2e-4)


def frequencies(linear):
    return np.array([mode.frequency_hz for mode in modal_analysis(linear)])


def start_sliding(model, state):
    """Put the nonlinear model into the steady sliding state of the linearisation."""
    model.state.displacement = state.displacement.copy()
    model.state.velocity = np.full(model.string.count, state.block_velocity)
    model.state.at_rest[:] = False
    model.state.hook_position = state.hook_position
    model.block_velocity = state.block_velocity


def linear_step(linear, times, step):
    """Hook-load change (N) of the linear model after a block-velocity step ``step`` (m/s)."""
    response = control.step_response(linear.state_space(), np.concatenate([[0.0], times]),
                                      input_indices=0, output_indices=0)
    return step * np.asarray(response.outputs).ravel()[1:]


def nonlinear_step(parameters, step, duration=1.5, interval=1e-3):
    model = HookLoadModel(parameters)
    linear = linearize(model, V0)
    start_sliding(model, linear.operating_point)
    load = []
    for _ in range(round(duration / interval)):
        model.advance(interval, V0 + step, 0.0, 0.0)
        out = model.outputs()
        assert out["stuck_element_count"] == 0
        load.append(out["hook_load"] - linear.operating_point.hook_load)
    return linear, interval * np.arange(1, len(load) + 1), np.array(load)


@pytest.mark.parametrize("count", [2, 7, 40])
def test_uniform_chain_fixed_at_the_top_has_the_closed_form_frequencies(count):
    rod = rod_parameters(count, 30.0, 0.01, 0.0)
    k = HookLoadModel(rod).string.spring_stiffness[0]
    linear = linearize({**rod, "top_spring_enabled": True, "top_spring_stiffness": k}, V0)
    m = linear.mass[0]
    assert np.allclose(linear.mass, m, rtol=1e-12)
    j = np.arange(1, count + 1)
    expected = 2.0 * math.sqrt(k / m) * np.sin((2 * j - 1) * math.pi / (2 * (2 * count + 1))) / (2 * math.pi)
    assert frequencies(linear) == pytest.approx(expected, rel=1e-9)
    assert all(mode.damping_ratio == 0.0 for mode in modal_analysis(linear))


def test_steel_string_first_mode_tends_to_the_rod_quarter_wave():
    counts = [2, 5, 10, 20, 40, 80]
    exact, errors = rod_convergence(counts, 3000.0, 0.127, 0.1086, mode_count=3)
    assert exact[0] == pytest.approx(math.sqrt(210e9 / 7850.0) / (4 * 3000.0))
    first = np.abs(errors[:, 0])
    assert np.all(np.diff(first) < 0)
    assert first[1:] / first[:-1] == pytest.approx(np.array([1.0 / 6.25, 0.25, 0.25, 0.25, 0.25]), rel=0.1)
    recommended = counts.index(20)
    assert first[recommended] < 1e-3 and np.all(np.abs(errors[recommended]) < 0.01)
    assert rod_frequencies(3000.0, 210e9, 7850.0, 2)[1] == pytest.approx(3 * exact[0])


def test_lab_string_on_top_spring_mode():
    """Near sqrt(k / m_total) / (2 pi); lower by the pipe's compliance in series, which a
    Rayleigh quotient on the static shape under uniform acceleration reproduces."""
    linear = linearize({}, V0)
    model = HookLoadModel({})
    mass = model.string.mass
    total = mass.sum()
    rigid = math.sqrt(2730.0 / total) / (2 * math.pi)
    first = modal_analysis(linear)[0]
    assert rigid == pytest.approx(2.0296, abs=1e-4)
    assert first.frequency_hz < rigid and first.frequency_hz == pytest.approx(rigid, rel=1e-3)
    hanging = np.cumsum(mass[::-1])[::-1]                     # mass below each spring and the top one
    stretch = np.concatenate([[total / 2730.0], hanging[1:] / model.string.spring_stiffness])
    shape = np.cumsum(stretch)
    rayleigh = math.sqrt((hanging * stretch).sum() / (mass * shape ** 2).sum()) / (2 * math.pi)
    assert first.frequency_hz == pytest.approx(rayleigh, rel=1e-6)
    assert first.nodes == 0 and first.hook_load_share > 0.99 and first.bha_energy_share == pytest.approx(
        mass[model.string.is_bha].sum() / total, rel=1e-3)


# The annulus-hydraulics terms: the string lying on the wall, wall-shear drag.
ANNULUS_HYDRAULICS = dict(annulus_eccentricity=1.0, drag_model=2)


@pytest.mark.parametrize("hydraulics", [{}, ANNULUS_HYDRAULICS], ids=["thesis", "eccentric wall shear"])
def test_steady_sliding_state_is_an_equilibrium_of_the_nonlinear_model(hydraulics):
    model = HookLoadModel({**SLIDING, **hydraulics})
    state = linearize(model, V0).operating_point
    start_sliding(model, state)
    for _ in range(20):
        model.advance(0.005, V0, 0.0, 0.0)
        out = model.outputs()
        assert out["stuck_element_count"] == 0
        assert out["hook_load"] == pytest.approx(state.hook_load, rel=1e-9)


def test_nonlinear_model_follows_the_linear_step_response():
    step = 0.1 * V0
    linear, times, load = nonlinear_step(SLIDING, step)
    expected = linear_step(linear, times, step)
    assert np.max(np.abs(load - expected)) < 0.02 * np.max(np.abs(expected))


def test_turning_hole_needs_the_tension_dependent_friction():
    """Constant inclination 90 deg and azimuth turning 0.2 rad/m: the normal force grows with
    tension (eq. 12), which the linear model carries in its stiffness; dropping that term
    misses the nonlinear response by far more than 2 %.  theta 0.6: at theta = 1/2 the
    explicit tension in the friction bound lets the stiff modes grow at this internal step."""
    survey = "; ".join(f"{md}, 90, {math.degrees(0.2 * md):.12g}" for md in range(0, 21))
    parameters = {**SLIDING, "hole_length": 20.0, "survey": survey, "theta": 0.6}
    step = 0.1 * V0
    linear, times, load = nonlinear_step(parameters, step)
    expected = linear_step(linear, times, step)
    peak = np.max(np.abs(expected))
    assert np.max(np.abs(load - expected)) < 0.02 * peak
    model = HookLoadModel(parameters)
    stiffness = _chain(model)
    assert not np.allclose(stiffness, linear.stiffness)
    n = linear.element_count
    frictionless_in_tension = linear.A.copy()
    frictionless_in_tension[n:, :n] = -stiffness / linear.mass[:, None]
    without = control.ss(frictionless_in_tension, linear.B, linear.C, linear.D)
    response = control.step_response(without, np.concatenate([[0.0], times]), input_indices=0, output_indices=0)
    assert np.max(np.abs(load - step * np.asarray(response.outputs).ravel()[1:])) > 0.1 * peak


def _chain(model):
    """Stiffness matrix of the chain hung from the hook, assembled spring by spring (N/m)."""
    springs, n = model.string.spring_stiffness, model.string.count
    K = np.zeros((n, n))
    K[0, 0] = model.top_spring
    for j, k in enumerate(springs):
        K[j:j + 2, j:j + 2] += k * np.array([[1.0, -1.0], [-1.0, 1.0]])
    return K


def test_fmu_follows_the_linear_step_response(fmu_dir, tmp_path):
    """The HookLoad FMU through fmpy: started at rest, pulled at V0 until the start-up has died
    out in the mud, then given a 10 % step in block velocity."""
    build = pytest.importorskip("hookload.fmus.build", reason="hookload.fmus.build (ensure_fmus) is not available")
    if not hasattr(build, "ensure_fmus"):
        pytest.skip("hookload.fmus.build has no ensure_fmus yet")
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    fmu = build.ensure_fmus(fmu_dir, ["HookLoad"])["HookLoad"]
    description = read_model_description(str(fmu))
    folder = extract(str(fmu), unzipdir=str(tmp_path / "HookLoad"))
    variables = {v.name: v for v in description.modelVariables}
    slave = FMU2Slave(guid=description.guid, unzipDirectory=folder,
                      modelIdentifier=description.coSimulation.modelIdentifier, instanceName="linear_check")
    setters = {"Real": slave.setReal, "Integer": slave.setInteger, "Boolean": slave.setBoolean,
               "String": slave.setString}
    step, interval, settle, duration = 0.1 * V0, 1e-3, 2.0, 1.5
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        for name, value in SLIDING.items():
            setters[variables[name].type]([variables[name].valueReference], [value])
        slave.exitInitializationMode()
        velocity, hook_load, stuck = (variables[name].valueReference
                                      for name in ("block_velocity", "hook_load", "stuck_element_count"))
        time = 0.0
        slave.setReal([velocity], [V0])
        for _ in range(round(settle / interval)):
            slave.doStep(time, interval)
            time += interval
        before = slave.getReal([hook_load])[0]
        assert slave.getInteger([stuck])[0] == 0
        slave.setReal([velocity], [V0 + step])
        load = []
        for _ in range(round(duration / interval)):
            slave.doStep(time, interval)
            time += interval
            load.append(slave.getReal([hook_load])[0] - before)
            assert slave.getInteger([stuck])[0] == 0
        slave.terminate()
    finally:
        slave.freeInstance()
        shutil.rmtree(folder, ignore_errors=True)
    linear = linearize(SLIDING, V0)
    assert before == pytest.approx(linear.operating_point.hook_load, rel=1e-6)
    times = interval * np.arange(1, len(load) + 1)
    expected = linear_step(linear, times, step)
    assert np.max(np.abs(np.array(load) - expected)) < 0.02 * np.max(np.abs(expected))


def test_mud_sets_the_dc_gain_and_element_tensions():
    linear = linearize({**SLIDING, "top_spring_damping": 40.0}, V0, element_forces=True)
    damping = np.diag(linear.mud_damping)
    assert dc_gain(linear) == pytest.approx(damping.sum(), rel=1e-9)
    system = linear.state_space()
    gains = np.asarray(control.dcgain(system))[:, 0]
    for i in range(linear.element_count):
        assert gains[linear.output_names.index(f"tension_{i}")] == pytest.approx(damping[i:].sum(), rel=1e-9)
    assert gains[linear.output_names.index("bit_velocity")] == pytest.approx(1.0, rel=1e-9)
    analysis = analyse(linear)
    first = analysis.modes[0]
    assert first.damping_ratio == pytest.approx(first.damping_top_spring + first.damping_mud, rel=1e-6)
    assert first.damping_top_spring > 0.0 and first.damping_mud > 0.0


# The BHA in an annulus section with viscous friction (Coulomb plus viscous, Armstrong-Helouvry
# 1991): kinetic friction mu_k N (1 + beta |v|), beta = 2 s/m round the whole BHA.
VISCOUS = {**SLIDING, "annulus_filled": False, "annulus_sections": "5.5, 8.0, 0.0545, 1.0, 2.0",
           "top_spring_damping": 40.0}


def test_viscous_friction_enters_as_damping_and_in_the_steady_friction():
    """Without mud the only damping besides the top spring's is the BHA's viscous friction,
    C_f = mu_k beta F_n on the BHA: it sets the DC gain d(hook load)/dV, adds mu_k beta F_n V to
    the steady hook load, and a step of the block velocity follows the linear model."""
    model = HookLoadModel(VISCOUS)
    linear = linearize(model, V0)
    bha = model.string.is_bha.astype(bool)
    normal = model.string.mass[bha] * 9.81 * math.sin(math.radians(84.0))
    c = 0.80 * 2.0 * normal
    assert np.diag(linear.friction_damping)[bha] == pytest.approx(c, rel=1e-12)
    assert np.all(np.diag(linear.friction_damping)[~bha] == 0.0) and np.all(linear.mud_damping == 0.0)
    assert dc_gain(linear) == pytest.approx(float(c.sum()), rel=1e-9)
    coulomb = linearize({**VISCOUS, "annulus_sections": "5.5, 8.0, 0.0545"}, V0)
    assert linear.operating_point.hook_load - coulomb.operating_point.hook_load == pytest.approx(
        float(c.sum()) * V0, rel=1e-9)
    first = analyse(linear).modes[0]
    assert first.damping_friction > 0.0
    assert first.damping_ratio == pytest.approx(first.damping_top_spring + first.damping_friction, rel=1e-6)
    step = 0.1 * V0
    linear, times, load = nonlinear_step(VISCOUS, step)
    expected = linear_step(linear, times, step)
    assert np.max(np.abs(load - expected)) < 0.02 * np.max(np.abs(expected))


def test_modal_frequency_response_equals_the_state_space_one():
    linear = linearize({**SLIDING, "top_spring_damping": 40.0}, V0)
    system = linear.state_space()["hook_load", "block_velocity"]
    frequency = np.array([0.1, 2.0, 50.0, 900.0])
    expected = [complex(system(2j * math.pi * f)) for f in frequency]
    assert frequency_response(linear, frequency) == pytest.approx(expected, rel=1e-8)


def test_without_mud_the_hook_load_follows_the_string_mass():
    linear = linearize({}, V0)
    assert dc_gain(linear) == pytest.approx(0.0, abs=1e-9)
    assert low_frequency_mass(linear) == pytest.approx(linear.mass.sum(), rel=1e-9)
    analysis = analyse(linear)
    assert analysis.bandwidth_hz == pytest.approx(math.sqrt(1 + math.sqrt(2)) * analysis.modes[0].frequency_hz,
                                                  rel=1e-3)
    assert analysis.sliding_step_range[0] == pytest.approx(-V0 / 2, rel=1e-3)


@pytest.mark.parametrize("hydraulics", [{}, ANNULUS_HYDRAULICS], ids=["thesis", "eccentric wall shear"])
def test_pump_flow_enters_through_the_mud(hydraulics):
    parameters = {**SLIDING, "mud_viscosity": 0.001, **hydraulics}
    flow = 2e-4
    linear = linearize(parameters, V0, pump_flow_rate=flow)
    model = HookLoadModel(parameters)
    displacement = linear.operating_point.displacement
    velocity = np.full(model.string.count, V0)
    dq = 1e-9

    def force(q):
        loads = model.element_loads(displacement, velocity, 0.0, q)
        return loads.drag + loads.pressure

    slope = (force(flow + dq) - force(flow - dq)) / (2 * dq)
    column = linear.B[linear.element_count:, linear.input_names.index("pump_flow_rate")] * linear.mass
    assert column == pytest.approx(slope, rel=1e-5)
    assert "pump_flow_rate" not in linearize({}, V0).input_names


def test_state_space_names_and_block_inertia():
    system = string_state_space({"block_mass": 50.0, "number_of_lines": 4}, V0)
    assert isinstance(system, control.StateSpace)
    assert system.input_labels == ["block_velocity", "block_acceleration"]
    assert system.output_labels[:2] == ["hook_load", "bit_velocity"]
    assert system.nstates == 20
    assert np.asarray(system.D)[0, 1] == pytest.approx(50.0)


def test_numerical_damping_and_resolving_step():
    assert numerical_damping(10.0, 0.5, 1e-3) == pytest.approx(0.0, abs=1e-12)
    assert numerical_damping(10.0, 0.6, 1e-3) == pytest.approx(0.1 * 10.0 * 1e-3, rel=1e-3)
    h = resolving_step(2.0, 0.02)
    assert math.cos(math.pi * 2.0 * h) == pytest.approx(0.98)
    phases = np.linspace(0.0, 1.0, 1001)
    worst = min(np.max(np.cos(2 * math.pi * 2.0 * (np.arange(0.0, 2.0, h) + phase * h))) for phase in phases)
    assert worst >= 0.98 - 1e-9


@pytest.mark.parametrize("parameters, velocity, error, match", [
    ({}, 0.0, OperatingPointError, "block_velocity"),
    ({}, math.nan, OperatingPointError, "block_velocity"),
    ({}, -V0, OperatingPointError, "top spring only pulls"),
    ({"element_count": 0}, V0, ParameterError, "element_count"),
    ({"steel_density": 0.0}, V0, ParameterError, "steel_density"),
    ({"pipe_length": 0.0}, V0, ParameterError, "pipe_length"),
])
def test_bad_input_is_named(parameters, velocity, error, match):
    with pytest.raises(error, match=match):
        linearize(parameters, velocity)
    assert issubclass(error, ValueError)


def test_lowered_vertical_string_slides_on_its_weight():
    linear = linearize({"inclination": 0.0}, -V0)
    assert linear.operating_point.string_top_force > 0.0
    assert modal_analysis(linear)[0].frequency_hz == pytest.approx(modal_analysis(linearize({}, V0))[0].frequency_hz)


SCENARIO = """
[simulation]
stop_time_s = 1.0
step_s = 0.001

[components.hookload]
model = "HookLoad"

[components.hookload.parameters]
element_count = 6

[components.block]
model = "BlockMotion"

[components.block.parameters]
motor_frequency = 15.0

[[connections]]
from = "block.block_velocity"
to = "hookload.block_velocity"
"""


def test_scenario_gives_parameters_and_cruise_velocity(tmp_path):
    path = tmp_path / "pull.toml"
    path.write_text(SCENARIO)
    point = scenario_operating_point(path)
    assert point.component == "hookload" and point.parameters == {"element_count": 6}
    assert point.block_velocity == pytest.approx(15.0 * 0.006) and point.pump_flow_rate == 0.0
    _, linear = linearize_scenario(path, ["components.hookload.parameters.element_count=8"])
    assert linear.element_count == 8
    alone = tmp_path / "alone.toml"
    alone.write_text(SCENARIO.split("[[connections]]")[0])
    with pytest.raises(LinearizeInputError, match="block_velocity"):
        scenario_operating_point(alone)
    assert scenario_operating_point(alone, block_velocity=0.05).block_velocity == 0.05


def test_linearize_command(tmp_path, capsys, caplog):
    from hookload.cli import main

    path = tmp_path / "pull.toml"
    path.write_text(SCENARIO)
    assert main(["linearize", str(path), "--json", "--plot", str(tmp_path / "plots")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["modes"][0]["frequency_hz"] == pytest.approx(2.03, abs=0.01)
    assert data["communication_step"]["largest_step_s"] == pytest.approx(resolving_step(
        data["modes"][0]["frequency_hz"], 0.02))
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == ["bode.png", "step.png"]
    assert main(["linearize", str(path), "--block-velocity", "0"]) == 2
    assert "block_velocity = 0.0 m/s" in caplog.text


def test_docs_numbers_are_what_the_code_computes():
    """The numbers of docs/linear/README.md (laboratory rig and rod convergence) are those the
    code computes for the shipped test-1 scenario and the 3000 m rod of make_figures.py."""
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    text = (root / "docs" / "linear" / "README.md").read_text()
    point, linear = linearize_scenario(root / "scenarios" / "test01_20Hz.toml")
    a = analyse(linear, point.name)
    m, steel = a.modes, a.modes[1:]
    total = float(linear.mass.sum())
    rigid = math.sqrt(linear.top_spring / total) / (2.0 * math.pi)
    series = 1.0 / np.sum(1.0 / HookLoadModel(linear.parameters).string.spring_stiffness)
    expected = [
        f"| 1 | {m[0].frequency_hz:.5g} | {m[0].damping_ratio:.2g} | {100 * m[0].hook_load_share:.1f} % | whole string "
        f"in phase on the top spring, {100 * m[0].bha_energy_share:.0f} % of the kinetic energy in the BHA |",
        *(f"| {j + 1} | {m[j].frequency_hz:.4g} | {m[j].damping_ratio:.2g} | {100 * m[j].hook_load_share:.2f} % |"
          for j in (1, 2)),
        f"| 4-{len(m)} | {m[3].frequency_hz:.4g}-{m[-1].frequency_hz:.4g} | {m[-1].damping_ratio:.2g}-"
        f"{m[3].damping_ratio:.2g} | {100 * max(x.hook_load_share for x in m[3:]):.2f} % or less |",
        f"The only damping is the top spring's ({linear.parameters['top_spring_damping']:g} N s/m",
        f"DC gain {a.dc_gain:g} N/(m/s) (no mud), low-frequency mass {a.low_frequency_mass:.4g} kg",
        f"bandwidth\n  {a.bandwidth_hz:.3g} Hz.",
        f"within 2 %: {1000 * a.step.communication_step:.3g} ms, i.e. sample at {a.step.sampling_rate_hz:.3g} Hz",
        f"aliasing sets in above {a.step.nyquist_step:.3g} s.",
        f"down to {a.sliding_step_range[0]:.2g} m/s",
        f"adds a damping ratio of\n  {m[0].numerical_damping:.2g} to mode 1 and "
        f"{min(x.numerical_damping for x in steel):.2g}-{max(x.numerical_damping for x in steel):.2g} to the steel modes",
        f"k = {linear.top_spring:g} N/m and\nm_total = {total:.5g} kg: {rigid:.6g} Hz against the model's "
        f"{m[0].frequency_hz:.6g} Hz, {100 * (1 - m[0].frequency_hz / rigid):.3f} % lower.",
        f"({series / 1e6:.3g} MN/m, {series / linear.top_spring:.0f} times the top spring)",
    ]
    counts = [2, 5, 10, 20, 50, 200]
    exact, errors = rod_convergence(counts, length=3000.0, od=0.127, id_=0.1086, mode_count=3)
    expected.append(f"{exact[0]:.5g} Hz for L = 3000 m")
    expected += [f"| {n} | " + " | ".join("-" if not np.isfinite(e) else f"{100 * e:.3g} %" for e in row) + " |"
                 for n, row in zip(counts, errors)]
    missing = [line for line in expected if line not in text]
    assert not missing, "docs/linear/README.md is stale; run python docs/linear/make_figures.py:\n" + "\n".join(missing)
