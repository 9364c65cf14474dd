"""The steady sliding solution in C (hl_model_steady_sliding, model.c) against its regression
reference (tests/steady_sliding_reference.json, written by tests/steady_reference_cases.py: first
by the Python implementation it replaced, then again when the trip files changed), the batch
entry point against single calls, and its errors."""
import json
import math
from dataclasses import replace

import numpy as np
import pytest

import steady_reference_cases as cases
from hookload.field.calibration import applied
from hookload.field.model import hook_load_model
from fmu_base import ParameterError
from hookload_physics import HookLoadModel
from hookload_physics.linear import OperatingPointError, steady_hook_loads, steady_sliding

RELATIVE = 1e-9
REFERENCE = json.loads(cases.REFERENCE.read_text())
SCENARIOS = sorted({case["scenario"] for case in REFERENCE["cases"]})
SCALARS = ("hook_load", "hook_position")


def model_of(case: dict, **change) -> HookLoadModel:
    """The model of a reference case; ``change`` alters the trip's friction or the lab parameters."""
    path = cases.ROOT / case["scenario"]
    if case["kind"] == "trip":
        trip = applied(cases._trip(path), case["values"])
        if change:
            trip = replace(trip, friction=trip.friction.with_factors(**change))
        return hook_load_model(trip, case["bit_depth"])
    if change:
        from hookload.linear.analysis import scenario_operating_point
        return HookLoadModel({**scenario_operating_point(path).parameters, **change})
    return cases.lab_model(path)[0]


def differences(case: dict, model: HookLoadModel) -> dict[str, float]:
    """The largest relative difference of each reference quantity (inf where an element's
    reference is 0 and the value is not)."""
    state = steady_sliding(model, case["block_velocity"], case["pump_flow_rate"], case["string_travel"])
    assert state.tension.size == case["element_count"]
    found = {name: abs(getattr(state, name) - case[name]) / abs(case[name]) for name in SCALARS}
    for name in cases.PROFILES:
        value, reference = getattr(state, name)[case["elements"]], np.array(case[name])
        with np.errstate(divide="ignore", invalid="ignore"):
            relative = np.where(value == reference, 0.0, np.abs(value - reference) / np.abs(reference))
        found[name] = float(relative.max())
    return found


def test_the_reference_says_what_it_is_and_covers_every_trip_and_lab_scenario():
    assert "Regression reference of hookload_physics.linear.steady_sliding" in REFERENCE["about"]
    assert "not a validation" in REFERENCE["about"]
    trips = {path.relative_to(cases.ROOT).as_posix() for path in cases.trip_paths()}
    labs = {path.relative_to(cases.ROOT).as_posix() for path in cases.lab_paths()}
    assert trips | labs == set(SCENARIOS) and len(labs) == 18 and trips
    for trip in trips:
        chosen = [case for case in REFERENCE["cases"] if case["scenario"] == trip]
        assert {case["parameters"] for case in chosen} == {"starting", "fitted"}
        assert len({case["bit_depth"] for case in chosen}) >= 3
        assert {math.copysign(1, case["block_velocity"]) for case in chosen} == {1, -1}


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_steady_sliding_agrees_with_the_python_reference(scenario):
    worst = 0.0
    for case in (case for case in REFERENCE["cases"] if case["scenario"] == scenario):
        model = model_of(case)
        if "error" in case:
            with pytest.raises(OperatingPointError) as raised:
                steady_sliding(model, case["block_velocity"], case["pump_flow_rate"], case["string_travel"])
            assert str(raised.value) == case["error"]
            continue
        found = differences(case, model)
        assert max(found.values()) <= RELATIVE, (case["block_velocity"], case["string_travel"], found)
        worst = max(worst, *found.values())
    print(f"{scenario}: largest relative difference {worst:.3g}")


@pytest.mark.parametrize("kind, change", [("trip", "cased_hole"), ("lab", "mu_kinetic_pipe")])
def test_the_comparison_fails_for_a_friction_factor_off_by_one_part_in_a_million(kind, change):
    chosen = [case for case in REFERENCE["cases"] if case["kind"] == kind and "error" not in case
              and case.get("parameters") != "starting"]
    # the case with the most friction: one part in a million of a factor near zero, or in a vertical
    # hole, moves nothing the comparison resolves
    case = max(chosen, key=lambda case: float(np.abs(case["friction"]).sum()))
    if kind == "trip":
        factor = applied(cases._trip(cases.ROOT / case["scenario"]), case["values"]).friction.cased_hole
    else:
        factor = model_of(case).p["mu_kinetic_pipe"]
    assert max(differences(case, model_of(case)).values()) <= RELATIVE
    found = differences(case, model_of(case, **{change: factor * (1.0 + 1e-6)}))
    assert found["hook_load"] > RELATIVE and found["friction"] > 1e-7


def f4_model(values: dict | None = None, bit_depth: float = 2573.79) -> HookLoadModel:
    return cases.trip_model(cases.ROOT / "scenarios" / "trips" / "F-4.toml", values or {}, bit_depth)


def test_one_call_gives_the_hook_loads_of_single_calls_exactly():
    model = f4_model()
    velocity = np.array([0.05, 0.12, 0.3, -0.12])
    travel = np.array([[0.0], [3.0], [6.0]])
    loads = steady_hook_loads(model, velocity, 0.0, travel)
    assert loads.shape == (3, 4)
    for (row, column), load in np.ndenumerate(loads):
        assert load == steady_sliding(model, velocity[column], 0.0, travel[row, 0]).hook_load


def test_friction_scales_of_one_call_give_the_models_of_those_friction_factors_exactly():
    """A broomstick over the friction factor without a model per factor: the annulus segments'
    scales replaced per evaluation."""
    model = f4_model()
    factors = np.array([0.05, 0.15, 0.25])
    scales = factors[:, None] * np.ones(model.annulus_friction_scale.size)
    loads = steady_hook_loads(model, 0.12, 0.0, 5.0, friction_scale=scales)
    for factor, load in zip(factors, loads):
        own = f4_model({"friction": float(factor)})
        assert np.all(own.annulus_friction_scale == factor)
        assert load == steady_sliding(own, 0.12, 0.0, 5.0).hook_load
    assert steady_hook_loads(model, 0.12, 0.0, 5.0, friction_scale=model.annulus_friction_scale) \
        == steady_sliding(model, 0.12, 0.0, 5.0).hook_load


def test_bad_operating_points_are_errors_that_say_why():
    model = f4_model(bit_depth=2085.0)
    for velocity in (0.0, math.nan, math.inf):
        with pytest.raises(OperatingPointError, match="finite, nonzero block velocity"):
            steady_sliding(model, velocity)
    with pytest.raises(OperatingPointError, match="pump_flow_rate = nan: accepted a finite number"):
        steady_sliding(model, 0.1, math.nan)
    with pytest.raises(OperatingPointError, match="string_travel = inf: accepted a finite number"):
        steady_sliding(model, 0.1, 0.0, math.inf)
    sections = model.annulus_friction_scale.size
    with pytest.raises(OperatingPointError, match=r"operating point \(1,\): friction_scale: accepted finite"):
        steady_hook_loads(model, 0.1, friction_scale=[[0.1] * sections, [-0.1] * sections])
    with pytest.raises(OperatingPointError, match=r"operating point \(2,\): block_velocity = 0.0"):
        steady_hook_loads(model, [0.1, 0.2, 0.0])
    with pytest.raises(ValueError, match=f"accepted \\(..., {sections}\\)"):
        steady_hook_loads(model, 0.1, friction_scale=[0.1] * (sections + 1))
    loads = steady_hook_loads(model, [0.1, math.nan, 0.2], strict=False)
    assert np.isnan(loads[1]) and np.all(np.isfinite(loads[[0, 2]]))
    model.state.friction_noise = np.zeros(model.string.count - 1)
    with pytest.raises(TypeError, match="StringState.friction_noise: accepted a contiguous float64 array"):
        steady_sliding(model, 0.1)


def test_a_lowered_lab_string_that_cannot_slide_is_nan_in_a_lenient_batch():
    model, velocity, flow = cases.lab_model(cases.ROOT / "scenarios" / "test01_20Hz.toml")
    loads = steady_hook_loads(model, [velocity, -velocity], flow, strict=False)
    assert loads[0] == steady_sliding(model, velocity, flow).hook_load and np.isnan(loads[1])
    with pytest.raises(OperatingPointError, match=r"operating point \(1,\): .*top spring only pulls"):
        steady_hook_loads(model, [velocity, -velocity], flow)


def test_the_model_built_once_gives_each_bit_depth_what_its_own_model_gives_exactly():
    """steady_pulling_load(s) on the trip's SteadyModel (the string of each bit depth made in C,
    the tables passed as numbers) against steady_sliding on hook_load_model of the bit depth and
    friction: every bit depth, both directions, travels, another friction, a bit depth below the
    trip's deepest (a longer hole: another SteadyModel) and a broomstick over bit depths in one call."""
    from hookload.field.model import steady_model, steady_pulling_load, steady_pulling_loads
    from hookload.field.trip import Friction

    trip = cases._trip(cases.ROOT / "scenarios" / "trips" / "F-4.toml")
    rougher = replace(trip, friction=Friction(0.3, 0.25))
    deeper = trip.deepest_bit_depth + 40.0
    depths = np.array([1200.0, 2085.0, trip.deepest_bit_depth])
    speeds = np.array([0.12, -0.12])
    for depth in (*depths, deeper):
        for friction in (None, rougher.friction):
            own = hook_load_model(trip if friction is None else rougher, depth)
            for speed in speeds:
                expected = [steady_sliding(own, speed, 0.0, travel).hook_load for travel in (0.0, 7.5)]
                assert [steady_pulling_load(trip, depth, travel, speed, friction) for travel in (0.0, 7.5)] \
                    == expected
                assert list(steady_pulling_loads(trip, depth, np.array([0.0, 7.5]), np.full(2, speed),
                                                 friction)) == expected
    assert steady_model(trip, deeper) is not steady_model(trip, 1200.0) is steady_model(rougher, 2085.0)
    for travel in (0.0, 3.0):   # at 0 both directions start from the geometry of the string hung there, kept
        broomstick = steady_model(trip, 1200.0).hook_loads(depths[:, None], travel, speeds[None, :], rougher.friction)
        for (row, column), load in np.ndenumerate(broomstick):
            assert load == steady_sliding(hook_load_model(rougher, depths[row]), speeds[column], 0.0, travel).hook_load


def test_a_point_of_the_model_built_once_without_a_state_says_why():
    from hookload.field.model import steady_model

    trip = cases._trip(cases.ROOT / "scenarios" / "trips" / "F-4.toml")
    model = steady_model(trip, 2085.0)
    with pytest.raises(OperatingPointError, match=r"^operating point \(1,\): block_velocity = 0.0 m/s: the sliding"):
        model.hook_loads(2085.0, 0.0, [0.1, 0.0], trip.friction)
    with pytest.raises(OperatingPointError, match=r"^block_velocity = nan m/s: the sliding"):
        model.hook_load(2085.0, 0.0, math.nan, trip.friction)
    with pytest.raises(ParameterError, match=r"^operating point \(0,\): the string with its top section .* must be >= "
                                             r"the initial bit depth"):
        model.hook_loads([model.hole + 5.0, 2085.0], 0.0, 0.1, trip.friction)
    with pytest.raises(ValueError, match="top_length: accepted finite lengths > 0 m"):
        model.hook_loads([2085.0, math.nan], 0.0, 0.1, trip.friction)
    loads = model.strings.hook_loads(*model.top_section([2085.0, model.hole + 5.0]), 0.1, strict=False)
    assert np.isfinite(loads[0]) and np.isnan(loads[1])


def _balance_residual(model: HookLoadModel, velocity: float) -> float:
    """The largest residual of the elements' force balances (thesis eqs. 29-32 at zero
    acceleration) at the steady state, over the largest tension: T_i - T_(i+1) - w cos(theta) -
    F_fluid - sign(V) ((mu_k + mu_v |V|) F_n(T_mean) + F_r), F_fluid the mud's force toward the
    exit and T_i the tension at element i's top."""
    from hookload_physics.kernel import normal_force

    state = steady_sliding(model, velocity)
    loads = model.element_loads(state.displacement, np.full(model.string.count, velocity))
    below = np.append(state.tension[1:], 0.0)
    mean = 0.5 * (state.tension + below)
    mu = loads.mu_kinetic + loads.mu_viscous * abs(velocity)
    normal = normal_force(loads.weight, loads.inclination, loads.inclination_change, loads.azimuth_change, mean)
    residual = (state.tension - below - loads.axial_weight + loads.drag + loads.pressure
                - math.copysign(1.0, velocity) * (mu * normal + loads.restriction_kinetic))
    return float(np.abs(residual).max() / np.abs(state.tension).max())


def test_the_tensions_balance_every_element_and_a_bend_too_tight_locks_up():
    """The closed form (the quadratic's root on the friction's side) balances every element, also
    in a bend where the friction nearly outgrows the tension (mu sqrt(dphi^2 sin^2 theta + dtheta^2)
    just below 2: the tension of the bend many times the string's weight); beyond 2 Newton's
    method finds the lock-up, pulling and lowering."""
    def bent(mu: float) -> HookLoadModel:
        return HookLoadModel({"survey": "0, 0; 2.5, 0; 3.5, 60", "mu_kinetic_pipe": mu, "mu_static_pipe": mu,
                              "mu_kinetic_bha": mu, "mu_static_bha": mu})

    def bend(model: HookLoadModel, mu: float) -> float:
        loads = model.element_loads(np.zeros(model.string.count), np.zeros(model.string.count))
        return float((mu * np.hypot(loads.azimuth_change * np.sin(loads.inclination),
                                    loads.inclination_change)).max())

    near, tight = bent(3.4), bent(4.0)
    assert 1.9 < bend(near, 3.4) < 2.0 < bend(tight, 4.0)
    assert steady_sliding(near, 0.05).hook_load > 100 * near.element_loads(
        np.zeros(near.string.count), np.zeros(near.string.count)).weight.sum()
    for case, velocity in ((f4_model(), 0.12), (f4_model(), -0.12), (near, 0.05)):
        assert _balance_residual(case, velocity) < 5e-12   # 1.1e-12 measured (the near lock-up)
    for velocity in (0.05, -0.05):
        with pytest.raises(OperatingPointError, match="capstan lock-up"):
            steady_sliding(tight, velocity)
