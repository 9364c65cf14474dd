"""The physics sub-models against results derived by hand."""
import math
from pathlib import Path

import numpy as np
import pytest

from fmu_base import ParameterError
from hookload.scenarios.loading import parse as parse_scenario
from hookload_physics import DEFAULTS, HookLoadModel
from hookload_physics.drawworks import (DEADLINE, FAST_LINE, deadline_tension, fast_line_tension,
                                        indicated_hook_load, reading_gain)
from hookload_physics.drive import cruise_velocity, pull_kinematics, pull_profile
from hookload_physics.kernel import (eccentric_laminar_factor, eccentric_turbulent_factor,
                                    laminar_annulus_friction_number, normal_force, solve_friction_step)

ROOT = Path(__file__).resolve().parents[1]
G = 9.81


def pull(model, seconds, velocity, step=1e-3, flow=0.0):
    for _ in range(round(seconds / step)):
        model.advance(step, velocity, 0.0, flow)
    return model.outputs()


def hand_sliding_load(model, mu_pipe, mu_bha, beta=1.0):
    """Sum over elements of w (cos(inc) + mu_k sin(inc)), straight hole, all elements in the hole."""
    s = model.string
    inc = math.radians(model.p["inclination"])
    w = s.mass * G * beta
    mu = np.where(s.is_bha, mu_bha, mu_pipe)
    return float(np.sum(w * (math.cos(inc) + mu * math.sin(inc))))


def long_hole(**extra):
    """The rig's string in a hole long enough that no element leaves it during the test."""
    return {**dict(string_top_md=1.0, hole_length=8.0, annulus_sections="", top_spring_damping=150.0), **extra}


def test_steady_sliding_hook_load_is_weight_plus_kinetic_friction():
    model = HookLoadModel(long_hole())
    out = pull(model, 8.0, 0.12)
    expected = hand_sliding_load(model, 0.30, 0.80)
    assert out["stuck_element_count"] == 0
    assert out["hook_load"] == pytest.approx(expected, rel=1e-6)
    assert out["friction_force"] + out["weight_component"] == pytest.approx(expected, rel=1e-6)


def test_steady_sliding_with_mud_adds_drag_and_buoyancy():
    model = HookLoadModel(long_hole(annulus_filled=True))
    out = pull(model, 8.0, 0.12)
    beta = 1.0 - 1000.0 / 7850.0      # buoyancy factor, thesis eq. 2
    expected = hand_sliding_load(model, 0.30, 0.80, beta)
    s = model.string
    gap = math.pi / 4 * (0.0545 ** 2 - s.od ** 2)
    v_mud = -(math.pi / 4 * s.od ** 2) * 0.12 / gap          # eq. 33 with the displaced mud, no pump
    drag = np.sum(math.pi * s.od * 0.001 * s.length / (0.0545 - s.od) * (0.12 - v_mud))   # eq. 9
    assert out["fluid_drag_force"] == pytest.approx(drag, rel=1e-6)
    assert out["hook_load"] == pytest.approx(expected + drag + out["flow_pressure_force"], rel=1e-6)
    assert out["flow_pressure_force"] > 0.0   # swab: pulling against the mud drawn down the gap


def test_buoyancy_at_rest_in_equilibrium():
    model = HookLoadModel(dict(annulus_filled=True, initial_equilibrium=True, inclination=30.0))
    out = pull(model, 0.2, 0.0)
    beta = 1.0 - 1000.0 / 7850.0
    assert out["string_stuck"]
    assert out["hook_load"] == pytest.approx(model.string.mass.sum() * G * beta * math.cos(math.radians(30)), rel=1e-9)


def test_pull_below_static_limit_does_not_move_the_string():
    model = HookLoadModel({})
    top_static = 0.4 * model.string.mass[0] * G * math.sin(math.radians(84))
    stretch = 0.8 * top_static / 2730.0
    pull(model, stretch / 0.01, 0.01)
    out = pull(model, 0.5, 0.0)
    assert out["string_travel"] == 0.0 and out["string_stuck"]
    assert out["hook_load"] == pytest.approx(2730.0 * out["hook_position"], rel=1e-9)
    assert out["hook_load"] < top_static


def test_pull_beyond_static_limit_moves_the_string():
    model = HookLoadModel({})
    out = pull(model, 2.0, 0.12)
    assert out["string_travel"] > 0.1 and not out["string_stuck"]


def test_element_at_rest_breaks_free_only_above_static_bound():
    diagonal, off = np.array([2.0]), np.array([])
    v, impulse = solve_friction_step(off, diagonal, np.array([0.9]), np.array([1.0]), np.array([True]), np.zeros(1))
    assert v[0] == 0.0 and impulse[0] == pytest.approx(-0.9)
    v, impulse = solve_friction_step(off, diagonal, np.array([1.5]), np.array([1.0]), np.array([True]), np.zeros(1))
    assert v[0] == pytest.approx(0.25) and impulse[0] == pytest.approx(-1.0)


@pytest.mark.parametrize("frictionless", [0.0, 0.3])
def test_friction_step_satisfies_coulomb_conditions_on_a_chain(frictionless):
    """KKT conditions of one friction step, also with a share of elements without friction
    (a vertical hole): those carry no impulse whichever way they move."""
    rng = np.random.default_rng(3)
    n = 40
    off = -rng.uniform(0.1, 1.0, n - 1)
    diagonal = 1.0 + np.abs(np.concatenate([[0.0], off])) + np.abs(np.concatenate([off, [0.0]]))
    rhs = rng.normal(0.0, 2.0, n)
    bound = np.where(rng.random(n) < frictionless, 0.0, rng.uniform(0.0, 1.5, n))
    v, impulse = solve_friction_step(off, diagonal, rhs, bound, rng.random(n) < 0.5, rng.normal(size=n))
    product = diagonal * v
    product[:-1] += off * v[1:]
    product[1:] += off * v[:-1]
    assert np.allclose(product - rhs, impulse, atol=1e-12)
    assert np.all(np.abs(impulse) <= bound * (1 + 1e-9) + 1e-12)
    sliding = v != 0
    assert np.allclose(impulse[sliding], -bound[sliding] * np.sign(v[sliding]))
    assert np.all(impulse[bound == 0.0] == 0.0) and (frictionless == 0.0 or np.any(bound == 0.0))


def test_top_spring_goes_slack_and_cannot_push():
    model = HookLoadModel(dict(initial_top_spring_stretch=-0.05))
    out = pull(model, 0.3, 0.1)      # takes up 0.03 m of the 0.05 m slack
    assert out["hook_load"] == 0.0 and out["top_spring_stretch"] == 0.0 and out["string_travel"] == 0.0
    out = pull(model, 0.4, 0.1)      # 0.02 m beyond the slack
    assert out["hook_load"] > 0.0
    out = pull(model, 1.0, -0.1)     # block lowered: the spring cannot compress
    assert out["hook_load"] == 0.0


def test_restriction_holds_the_string_until_its_static_force_is_exceeded():
    free = HookLoadModel(long_hole(top_spring_damping=0.0))
    caught = HookLoadModel(long_hole(top_spring_damping=0.0, restrictions="4.0, 0.5, 60, 60, shoulder"))
    # the BHA shoulder starts at MD 5.9 and reaches the zone [4.0, 4.5] after 1.4 m of travel
    peak_free = max(pull(free, 0.05, 0.12)["hook_load"] for _ in range(300))
    peak_caught = max(pull(caught, 0.05, 0.12)["hook_load"] for _ in range(300))
    assert peak_caught > peak_free + 40.0


def test_kernel_shares_section_friction_scales_by_overlap_length():
    """An element across three annulus segments takes the in-hole coefficient times the mean of
    their friction scales weighted by the length it has in each (thesis Appendix A: the BHA's
    0.87 instead of 0.80 in the 52 mm section, i.e. a scale)."""
    model = HookLoadModel(long_hole(annulus_sections="1.2, 1.4, 0.052, 1.5; 1.4, 2.0, 0.082, 0.5"))
    loads = model.element_loads(np.zeros(model.string.count), np.zeros(model.string.count))
    top, bottom = 1.0, 1.0 + 4.9 / 9                      # the top pipe element
    lengths = np.array([1.2 - top, 0.2, bottom - 1.4])    # in the hole, the first and second section
    scale = float(np.dot(lengths, [1.0, 1.5, 0.5]) / lengths.sum())
    assert (loads.top[0], loads.bottom[0]) == pytest.approx((top, bottom))
    assert loads.mu_kinetic[0] == pytest.approx(0.30 * scale, rel=1e-12)
    assert loads.mu_static[0] == pytest.approx(0.40 * scale, rel=1e-12)
    second = np.array([2.0 - bottom, bottom + 4.9 / 9 - 2.0])            # the next: second section, then hole
    assert loads.mu_kinetic[1] == pytest.approx(0.30 * np.dot(second, [0.5, 1.0]) / second.sum(), rel=1e-12)
    assert loads.mu_kinetic[2] == pytest.approx(0.30, rel=1e-12)
    assert loads.mu_kinetic[-1] == pytest.approx(0.80, rel=1e-12)          # the BHA, in the plain hole


def test_viscous_friction_coefficient_of_the_bha_is_its_kinetic_coefficient_times_beta_by_overlap():
    """mu_v = mu_k,in sum_s beta_s L_s / L on a BHA element (Coulomb plus viscous friction,
    Armstrong-Helouvry 1991): the BHA (MD 5.9 to 6.83 m) lies 0.3 m in a section of beta 0.5
    s/m and 0.2 m in one of 2 s/m; the pipe gets none, whatever its section's beta."""
    model = HookLoadModel(long_hole(annulus_sections="1.0, 6.2, 0.0545, 1.0, 0.7; 6.2, 6.4, 0.052, 1.0, 2.0; "
                                                     "6.4, 6.7, 0.0545, 1.0, 0.5"))
    zero = np.zeros(model.string.count)
    loads = model.element_loads(zero, zero)
    bha = 6.83 - 5.9
    assert loads.mu_viscous[-1] == pytest.approx(0.80 * (0.3 * 0.7 + 0.2 * 2.0 + 0.3 * 0.5) / bha, rel=1e-12)
    assert np.all(loads.mu_viscous[:-1] == 0.0) and np.all(loads.mu_kinetic[:-1] == pytest.approx(0.30))


@pytest.mark.parametrize("velocity", [0.12, 0.36])
def test_sliding_bha_carries_coulomb_plus_viscous_friction_mu_k_n_1_plus_beta_v(velocity):
    """Steady sliding with the BHA in a section of beta = 0.5 s/m: the hook load and the friction
    output each gain mu_k,BHA w_BHA sin(inc) beta v over Coulomb friction (straight hole, eq. 6)."""
    beta = 0.5
    model = HookLoadModel(long_hole(annulus_sections=f"3.0, 8.0, 0.0545, 1.0, {beta}"))
    out = pull(model, 2.5, velocity)      # the BHA (from MD 5.9 m) stays in the section, the pipe in the hole
    s = model.string
    viscous = 0.80 * float(s.mass[s.is_bha.astype(bool)].sum()) * G * math.sin(math.radians(84.0)) * beta * velocity
    expected = hand_sliding_load(model, 0.30, 0.80) + viscous
    assert out["stuck_element_count"] == 0
    assert out["hook_load"] == pytest.approx(expected, rel=1e-6)
    assert out["friction_force"] + out["weight_component"] == pytest.approx(expected, rel=1e-6)


def test_viscous_friction_changes_nothing_while_the_string_is_held():
    """At rest the viscous part is zero: a pull below the static limit gives the same trace,
    bit for bit, with and without beta."""
    traces = []
    for sections in ("0.0, 5.83, 0.0545, 1.0, 5.0", "0.0, 5.83, 0.0545"):
        model = HookLoadModel({"annulus_sections": sections})
        top_static = 0.4 * model.string.mass[0] * G * math.sin(math.radians(84))
        stretch = 0.8 * top_static / 2730.0
        traces.append([pull(model, 0.01, 0.01) for _ in range(round(stretch / 0.01 / 0.01))])
        assert traces[-1][-1]["string_stuck"] and traces[-1][-1]["string_travel"] == 0.0
    assert traces[0] == traces[1]


def test_zero_beta_is_todays_physics_bit_for_bit():
    """A fifth column of 0 (the default) gives the trace of the four-column table exactly."""
    traces = []
    for sections in ("3.21, 4.12, 0.052, 1.0875", "3.21, 4.12, 0.052, 1.0875, 0.0"):
        model = HookLoadModel({"annulus_sections": sections, "friction_noise_amplitude": 0.02})
        traces.append([pull(model, 0.1, 0.12) for _ in range(40)])
    assert traces[0] == traces[1]


def test_a_joints_zone_resists_each_connection_inside_it_of_an_od_large_enough():
    """A zone of part joints gives its whole force to every element whose top face (its
    connection to the element above) lies inside it, here the pipe's second and third
    (tops 1.544 and 2.089 m); with a min_od only to those of that OD or more: the BHA (0.049 m)
    at 5.9 m, not the pipe (0.01 m) at 2.089 m.  Moved 0.2 m up, the connections leave it."""
    model = HookLoadModel(long_hole(restrictions="1.5, 0.6, 12, 8, joints; 5.8, 0.2, 9, 6, joints, 0.03; "
                                                 "2.0, 0.2, 5, 5, joints, 0.03"))
    zero = np.zeros(model.string.count)
    loads = model.element_loads(zero, zero)
    expected_static, expected_kinetic = np.zeros(10), np.zeros(10)
    expected_static[[1, 2]], expected_kinetic[[1, 2]] = 12.0, 8.0
    expected_static[9], expected_kinetic[9] = 9.0, 6.0
    np.testing.assert_array_equal(loads.restriction_static, expected_static)
    np.testing.assert_array_equal(loads.restriction_kinetic, expected_kinetic)
    moved = model.element_loads(np.full(10, 0.2), zero)   # tops 1.344, 1.889, ..., BHA 5.7
    np.testing.assert_array_equal(moved.restriction_static, np.where(np.arange(10) == 2, 12.0, 0.0))


def test_a_bottom_zone_resists_the_lowest_element_by_the_share_of_it_inside():
    """A zone of part bottom gives the string's lowest element (the BHA here, 5.9-6.83 m) its force
    times the share of that element's length inside the zone, and nothing to the others: 0.33 of
    0.93 m inside [6.5, 8] at rest, all of it once the element has moved 0.6 m down into it."""
    model = HookLoadModel(long_hole(restrictions="6.5, 1.5, 30, 20, bottom"))
    zero = np.zeros(model.string.count)
    loads = model.element_loads(zero, zero)
    length = 6.83 - 5.9
    np.testing.assert_allclose(loads.restriction_static, np.where(np.arange(10) == 9, 30.0 * 0.33 / length, 0.0),
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(loads.restriction_kinetic, np.where(np.arange(10) == 9, 20.0 * 0.33 / length, 0.0),
                               rtol=1e-12, atol=1e-12)
    deeper = model.element_loads(np.full(10, -0.6), zero)   # the element at 6.5-7.43 m, wholly inside
    assert deeper.restriction_static[9] == pytest.approx(30.0) and deeper.restriction_static[:9].sum() == 0.0


def test_kernel_shares_restriction_forces_by_overlap_length_and_part():
    """A zone shares its force among the elements of its part by the length of each inside it
    (over the zone's length); a shoulder zone gives its whole force to the BHA's top element
    while the shoulder (MD 5.9 m here) is inside it."""
    model = HookLoadModel(long_hole(restrictions="1.3, 0.4, 50, 20, all; 5.8, 0.2, 30, 10, pipe; "
                                                 "6.5, 1.0, 40, 40, bha; 5.85, 0.1, 7, 5, shoulder"))
    zero = np.zeros(model.string.count)
    loads = model.element_loads(zero, zero)
    pipe = 4.9 / 9
    expected_static, expected_kinetic = np.zeros(10), np.zeros(10)
    first, second = 1.0 + pipe - 1.3, 1.7 - (1.0 + pipe)           # zone [1.3, 1.7] over elements 0, 1
    expected_static[:2] += 50.0 * np.array([first, second]) / 0.4
    expected_kinetic[:2] += 20.0 * np.array([first, second]) / 0.4
    expected_static[8] += 30.0 * 0.1 / 0.2                          # [5.8, 6.0]: 0.1 m of pipe, the BHA not
    expected_kinetic[8] += 10.0 * 0.1 / 0.2
    expected_static[9] += 40.0 * (6.83 - 6.5) / 1.0 + 7.0            # the BHA in [6.5, 7.5], and its shoulder
    expected_kinetic[9] += 40.0 * (6.83 - 6.5) / 1.0 + 5.0
    np.testing.assert_allclose(loads.restriction_static, expected_static, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(loads.restriction_kinetic, expected_kinetic, rtol=1e-12, atol=1e-12)
    moved = model.element_loads(np.full(10, 0.2), zero)             # shoulder at 5.7 m: out of its zone
    assert moved.restriction_static[9] == pytest.approx(40.0 * (6.63 - 6.5))


def hand_annulus_friction_number(k):
    """f Re of laminar flow in a concentric annulus of radius ratio k (Bird, Stewart & Lightfoot,
    Transport Phenomena, eq. 2.4-17, on the hydraulic diameter): 64 (1-k)^2 / (1 + k^2 -
    (1-k^2) / ln(1/k)), dimensionless."""
    return 64.0 * (1.0 - k) ** 2 / (1.0 + k ** 2 - (1.0 - k ** 2) / math.log(1.0 / k))


def hand_pressure_force(string_od, hole_diameter, length, relative_velocity, rho=1000.0, mu=0.001):
    """Pressure force (N) of mud flowing at ``relative_velocity`` (m/s) past a string of
    ``string_od`` (m) through ``length`` (m) of annulus: A_string dp, Darcy-Weisbach dp = f (L /
    D_h) rho u |u| / 2 (White, Fluid Mechanics, ch. 6), D_h = d_h - d_s, f the larger of the
    laminar annulus law f Re / Re and Blasius 0.316 Re^-0.25, Re = rho |u| D_h / mu."""
    hydraulic = hole_diameter - string_od
    reynolds = rho * abs(relative_velocity) * hydraulic / mu
    friction = max(hand_annulus_friction_number(string_od / hole_diameter) / reynolds, 0.316 * reynolds ** -0.25)
    drop = friction * length / hydraulic * rho * relative_velocity * abs(relative_velocity) / 2.0
    return math.pi / 4.0 * string_od ** 2 * drop


def test_kernel_flow_force_on_the_bha_in_the_52_mm_section_is_blasius_by_hand():
    """37 L/min through the 1.5 mm gap round the BHA (0.93 m, all of it in 52 mm hole), string at
    rest: u = q / A_gap = 2.59 m/s, Re = 7780, turbulent; Blasius gives 66.1 N toward the exit.
    The same by the laminar law at a tenth of the flow (Re = 778)."""
    model = HookLoadModel(long_hole(annulus_filled=True, annulus_sections="5.5, 7.2, 0.052"))
    zero = np.zeros(model.string.count)
    gap = math.pi / 4.0 * (0.052 ** 2 - 0.049 ** 2)
    for flow, regime in ((0.000617, "turbulent"), (0.0000617, "laminar")):
        loads = model.element_loads(zero, zero, 0.0, flow)
        velocity = flow / gap
        expected = hand_pressure_force(0.049, 0.052, 0.93, velocity)
        assert loads.pressure[-1] == pytest.approx(expected, rel=1e-12), regime
        reynolds = 1000.0 * velocity * 0.003 / 0.001
        assert (reynolds > (hand_annulus_friction_number(0.049 / 0.052) / 0.316) ** (4 / 3)) == (regime == "turbulent")
    assert model.element_loads(zero, zero, 0.0, 0.000617).pressure[-1] == pytest.approx(66.1, abs=0.05)
    drag = math.pi * 0.049 * 0.001 * 0.93 / 0.003 * (0.000617 / gap - 0.0)   # eq. 9 toward the exit, BHA at rest
    assert model.element_loads(zero, zero, 0.0, 0.000617).drag[-1] == pytest.approx(drag, rel=1e-12)


def hand_eccentric_factor(eccentricity, radius_ratio, turbulent, n=1.0):
    """Pressure drop of an eccentric annulus over the concentric one for a power-law fluid of
    index n, as printed: laminar Haciislamoglu & Langlinais 1990, 1 - 0.072 (e/n) k^0.8454 -
    1.5 e^2 n^0.5 k^0.1852 + 0.96 e^3 n^0.5 k^0.2527; turbulent Haciislamoglu & Cartalos 1994,
    1 - 0.048 (e/n) k^0.8454 - (2/3) e^2 n^0.5 k^0.1852 + 0.285 e^3 n^0.5 k^0.2527 (k = d_s / d_h)."""
    a, b, c = (0.048, 2.0 / 3.0, 0.285) if turbulent else (0.072, 1.5, 0.96)
    e, k = eccentricity, radius_ratio
    return 1.0 - a * e / n * k ** 0.8454 - b * e ** 2 * n ** 0.5 * k ** 0.1852 + c * e ** 3 * n ** 0.5 * k ** 0.2527


def test_eccentric_annulus_factors_by_hand():
    """Laminar 1 / (1 + 1.5 e^2) (narrow-gap eccentric annulus, Piercy, Hooper & Winny 1933):
    0.727 at e = 0.5, 0.4 lying on the wall; within 2 % of Haciislamoglu & Langlinais's
    laminar correlation (n = 1; 0.398, 0.394) at the BHA's radius ratios 0.9 (49 mm in 54.5 mm) and 0.94
    (in 52 mm).  Turbulent: Haciislamoglu & Cartalos 1994 with n = 1, 0.576 for the BHA lying on
    the wall of the 52 mm section.  Both 1 when concentric."""
    assert eccentric_laminar_factor(0.0) == 1.0 and eccentric_turbulent_factor(0.0, 0.9) == 1.0
    assert eccentric_laminar_factor(0.5) == pytest.approx(1.0 / 1.375, rel=1e-15)
    assert eccentric_laminar_factor(1.0) == pytest.approx(0.4, rel=1e-15)
    for k in (0.049 / 0.0545, 0.049 / 0.052):
        assert eccentric_laminar_factor(1.0) == pytest.approx(hand_eccentric_factor(1.0, k, False), rel=0.02)
    for e, k in ((1.0, 0.049 / 0.052), (1.0, 0.049 / 0.0545), (0.5, 0.6), (0.95, 0.3)):
        assert eccentric_turbulent_factor(e, k) == pytest.approx(hand_eccentric_factor(e, k, True), rel=1e-13)
    assert eccentric_turbulent_factor(1.0, 0.049 / 0.052) == pytest.approx(0.5757, abs=1e-4)


def test_eccentric_bha_flow_forces_and_wall_shear_drag_by_hand():
    """37 L/min past the BHA lying on the wall of the 52 mm section (e = 1), at rest: the
    turbulent pressure force is Blasius's 66.1 N times 0.576, 38.1 N; the wall-shear drag is
    tau_w = f rho u |u| / 8 on the wetted area pi d_s L with the same (eccentric) f, 2.33 N
    (eq. 9 gives 0.12 N); at a tenth of the flow the laminar force is 0.4 times the concentric
    one.  The mud damping d(-F)/dv is the derivative of both forces together."""
    eccentric = long_hole(annulus_filled=True, annulus_sections="5.5, 7.2, 0.052", annulus_eccentricity=1.0,
                          drag_model=2)
    model = HookLoadModel(eccentric)
    zero = np.zeros(model.string.count)
    gap = math.pi / 4.0 * (0.052 ** 2 - 0.049 ** 2)
    turbulent = eccentric_turbulent_factor(1.0, 0.049 / 0.052)
    for flow, factor in ((0.000617, turbulent), (0.0000617, 0.4)):
        loads = model.element_loads(zero, zero, 0.0, flow)
        velocity = flow / gap
        assert loads.pressure[-1] == pytest.approx(factor * hand_pressure_force(0.049, 0.052, 0.93, velocity),
                                                   rel=1e-12)
        reynolds = 1000.0 * velocity * 0.003 / 0.001
        friction = factor * max(hand_annulus_friction_number(0.049 / 0.052) / reynolds, 0.316 * reynolds ** -0.25)
        shear = friction * 1000.0 * velocity * abs(velocity) / 8.0
        assert loads.drag[-1] == pytest.approx(shear * math.pi * 0.049 * 0.93, rel=1e-12)
    at_rest = model.element_loads(zero, zero, 0.0, 0.000617)
    assert at_rest.pressure[-1] == pytest.approx(38.1, abs=0.05)
    assert at_rest.drag[-1] == pytest.approx(2.33, abs=0.005)
    dv = 1e-7

    def force(v):
        loads = model.element_loads(zero, np.full(model.string.count, v), 0.0, 0.000617)
        return loads.drag + loads.pressure

    damping = model.element_loads(zero, np.full(model.string.count, 0.12), 0.0, 0.000617).damping
    assert damping == pytest.approx(-(force(0.12 + dv) - force(0.12 - dv)) / (2 * dv), rel=1e-6)


def test_concentric_annulus_and_eq_9_are_todays_physics():
    """A model that does not name annulus_eccentricity and drag_model gets the concentric annulus
    and eq. 9 (their defaults 0 and 1; the forces of both are checked by hand above); each switch
    alone changes only its own term."""
    assert (DEFAULTS["annulus_eccentricity"], DEFAULTS["drag_model"]) == (0.0, 1)
    base = long_hole(annulus_filled=True, annulus_sections="5.5, 7.2, 0.052")
    zero, moving = np.zeros(10), np.full(10, 0.12)

    def loads(**switches):
        return HookLoadModel({**base, **switches}).element_loads(zero, moving, 0.0, 0.000617)

    today = loads()
    eccentric, shear = loads(annulus_eccentricity=1.0), loads(drag_model=2)
    assert np.array_equal(eccentric.drag, today.drag) and np.all(eccentric.pressure < today.pressure)
    assert np.array_equal(shear.pressure, today.pressure) and np.all(np.abs(shear.drag) > np.abs(today.drag))


def test_normal_force_feels_curvature():
    w, inc, tension = 1000.0, math.radians(30.0), 50e3
    straight = normal_force(w, inc, 0.0, 0.0, tension)
    build = normal_force(w, inc, -0.01, 0.0, tension)     # inclination grows with depth
    drop = normal_force(w, inc, +0.01, 0.0, tension)
    turn = normal_force(w, inc, 0.0, 0.02, tension)
    assert straight == pytest.approx(w * math.sin(inc))    # eq. 6
    assert build == pytest.approx(abs(w * math.sin(inc) - tension * 0.01))
    assert drop == pytest.approx(w * math.sin(inc) + tension * 0.01)
    assert turn == pytest.approx(math.hypot(tension * 0.02 * math.sin(inc), w * math.sin(inc)))


@pytest.mark.parametrize("bad, name", [
    (dict(pipe_length=5.0, hole_length=5.0), "hole_length"),
    (dict(bha_od=0.06, annulus_sections=""), "hole_diameter"),
    (dict(annulus_sections="3.21, 4.12, 0.045"), "annulus_sections"),
    (dict(annulus_sections="3.21, x, 0.052"), "annulus_sections"),
    (dict(annulus_sections="4.12, 3.21, 0.052"), "annulus_sections"),
    (dict(restrictions="1, 0.1, 5, 10"), "restrictions"),
    (dict(restrictions="1, 0.1, 5, 1, collar"), "restrictions"),
    (dict(survey="0, 0; 0, 10"), "survey"),
    (dict(bha_element_count=10), "bha_element_count"),
    (dict(pipe_id=0.02), "pipe_id"),
    (dict(no_such_thing=1.0), "unknown parameter"),
    (dict(mu_static_pipe=0.2), "mu_static_pipe"),
])
def test_bad_parameters_are_named(bad, name):
    with pytest.raises(ParameterError, match=name):
        HookLoadModel(bad)


def test_deadline_tension():
    assert deadline_tension(1000.0, 8, 1.0, 0.5) == pytest.approx(125.0)
    hoisting = deadline_tension(1000.0, 8, 0.96, 0.5)
    lowering = deadline_tension(1000.0, 8, 0.96, -0.5)
    assert hoisting < 125.0 < lowering
    k = 0.96
    assert hoisting == pytest.approx(1000.0 * k ** 8 / sum(k ** i for i in range(1, 9)))
    assert indicated_hook_load(125.0, 8) == 1000.0


def test_fast_line_tension_reads_the_other_way_round():
    """T_fast = W / sum_i r^i (r = K hoisting, 1/K lowering): 8 lines at K = 0.96 read 1.1964 W
    hoisting and 0.8286 W lowering, W at rest; the deadline reads the opposite side of W."""
    k = 0.96
    assert fast_line_tension(1000.0, 8, k, 0.0) == pytest.approx(125.0)
    hoisting = fast_line_tension(1000.0, 8, k, 0.5)
    lowering = fast_line_tension(1000.0, 8, k, -0.5)
    assert hoisting == pytest.approx(1000.0 / sum(k ** i for i in range(1, 9)))
    assert lowering == pytest.approx(1000.0 / sum(k ** -i for i in range(1, 9)))
    assert 8 * hoisting / 1000.0 == pytest.approx(1.1964, abs=1e-4)
    assert 8 * lowering / 1000.0 == pytest.approx(0.8286, abs=1e-4)
    for velocity in (0.5, -0.5):
        assert reading_gain(8, k, velocity, FAST_LINE) == pytest.approx(8 * fast_line_tension(1.0, 8, k, velocity))
        assert reading_gain(8, k, velocity, DEADLINE) == pytest.approx(8 * deadline_tension(1.0, 8, k, velocity))
    assert reading_gain(8, k, 0.5, DEADLINE) < 1.0 < reading_gain(8, k, 0.5, FAST_LINE)


def test_the_model_reads_the_chosen_line():
    """The hook-load output is n times the sensed line's tension: hoisting over lossy sheaves, the
    fast-line sensor reads n / sum_i K^i times the load on the hook, the deadline n K^n / sum_i K^i."""
    parameters = {"number_of_lines": 4, "sheave_efficiency": 0.95, "block_mass": 1000.0}
    readings = {}
    for sensor in (DEADLINE, FAST_LINE):
        model = HookLoadModel({**parameters, "hook_load_sensor": sensor})
        model.advance(0.01, 0.05, 0.0, 0.0)
        out = model.outputs()
        load = out["string_top_force"] + 1000.0 * 9.81
        assert out["deadline_tension"] == pytest.approx(deadline_tension(load, 4, 0.95, 0.05))
        readings[sensor] = out["hook_load"] / load
    assert readings[DEADLINE] == pytest.approx(reading_gain(4, 0.95, 0.05, DEADLINE))
    assert readings[DEADLINE] == pytest.approx(4 * 0.95 ** 4 / sum(0.95 ** i for i in range(1, 5)))
    assert readings[FAST_LINE] == pytest.approx(4 / sum(0.95 ** i for i in range(1, 5)))


def test_laminar_annulus_limits():
    assert laminar_annulus_friction_number(1e-7) == pytest.approx(64.0, rel=0.1)
    assert laminar_annulus_friction_number(1 - 1e-3) == pytest.approx(96.0, rel=2e-3)
    assert laminar_annulus_friction_number(0.5) == pytest.approx(95.25, rel=1e-3)


def test_internal_step_convergence():
    coarse = HookLoadModel(dict(max_internal_step=1e-3))
    fine = HookLoadModel(dict(max_internal_step=1e-4))
    a = [pull(coarse, 0.01, 0.12, step=0.01)["hook_load"] for _ in range(300)]
    b = [pull(fine, 0.01, 0.12, step=0.01)["hook_load"] for _ in range(300)]
    assert np.max(np.abs(np.array(a) - b)) < 0.01 * np.max(b)


def test_steel_string_stable_at_ten_millisecond_steps():
    model = HookLoadModel(dict(top_spring_enabled=False, max_internal_step=0.01, annulus_sections=""))
    hook = [pull(model, 0.01, 0.12, step=0.01)["hook_load"] for _ in range(200)]
    assert np.all(np.isfinite(hook)) and max(hook) < 1000.0
    assert hook[-1] == pytest.approx(hand_sliding_load(model, 0.30, 0.80), rel=0.05)


def test_same_seed_same_trace_and_noise_changes_it():
    def trace(seed):
        model = HookLoadModel(dict(friction_noise_amplitude=0.02, seed=seed))
        return [pull(model, 0.05, 0.12)["hook_load"] for _ in range(60)]
    assert trace(4) == trace(4)
    assert trace(4) != trace(5)


def test_rough_wall_fluctuation_belongs_to_the_wall():
    """friction_noise_length > 0: an element's fluctuation is the draw of the length of hole its
    centre lies in, the same for every element that passes there, and it stays while the
    string stands; drawn in time (length 0) it changes while the string stands."""
    length, amplitude = 0.01, 0.05
    model = HookLoadModel(dict(friction_noise_amplitude=amplitude, friction_noise_length=length, element_count=40))
    s = model.string
    seen: dict[int, set[tuple[int, float]]] = {}
    for _ in range(40):
        pull(model, 0.049, 0.12)
        centre = s.top0 + 0.5 * s.length - model.state.displacement
        model.advance(1e-3, 0.12, 0.0, 0.0)   # a step uses the draws of where it begins
        for element, (cell, noise) in enumerate(zip(np.floor(centre / length).astype(int), model.state.friction_noise)):
            seen.setdefault(int(cell), set()).add((element, float(noise)))
    values = {cell: {noise for _, noise in pairs} for cell, pairs in seen.items()}
    assert all(len(noises) == 1 for noises in values.values())
    assert any(len({element for element, _ in pairs}) > 1 for pairs in seen.values())
    drawn = np.array([next(iter(noises)) for noises in values.values()])
    assert np.all(np.abs(drawn) <= amplitude) and len(set(drawn)) == len(drawn) > 50
    assert pull(model, 1.0, 0.0)["string_stuck"]
    standing = model.state.friction_noise.copy()
    pull(model, 0.5, 0.0)
    assert np.array_equal(model.state.friction_noise, standing)
    in_time = HookLoadModel(dict(friction_noise_amplitude=amplitude, friction_noise_interval=0.1))
    pull(in_time, 0.2, 0.0)
    first = in_time.state.friction_noise.copy()
    pull(in_time, 0.2, 0.0)
    assert not np.array_equal(in_time.state.friction_noise, first)


def test_every_default_is_within_its_own_range():
    from fmu_base import check_parameter
    from hookload_physics import VARIABLES
    parameters = [v for v in VARIABLES if v.causality == "parameter"]
    assert {v.name for v in parameters} == set(DEFAULTS)
    for variable in parameters:
        check_parameter(variable, DEFAULTS[variable.name])
    with pytest.raises(ParameterError, match="pipe_length"):
        check_parameter(next(v for v in parameters if v.name == "pipe_length"), 0.0)


def test_long_stiff_string_breaks_loose_without_the_slow_safeguard(monkeypatch):
    """1000 elements of 5 mm steel: the active set cycles at break-away and must still end
    exactly, changing one element at a time, without projected Gauss-Seidel."""
    model = HookLoadModel(dict(element_count=1000))
    out = pull(model, 0.1, 0.12, step=0.01)
    assert model.safeguarded_steps == 0
    assert out["string_travel"] > 0.0 and math.isfinite(out["hook_load"])


def test_thousand_element_field_string_at_the_benchmark_steps_matches_a_ten_times_finer_run():
    """Accuracy does not pay for speed: the 1000-element field string at the benchmark's steps
    (10 ms, 5 ms inside; scenarios/field_mme2012_1000_elements.toml) against 1 ms steps with
    0.5 ms inside, hook load within 0.5 % over the first 8 s (rest, break-away, pull)."""
    scenario = ROOT / "scenarios" / "field_mme2012_1000_elements.toml"
    data = parse_scenario(scenario).document.data
    parameters = {**data["components"]["hookload"]["parameters"], "block_drive": 2}
    block = data["components"]["block"]["parameters"]
    profile = pull_profile(block["start_time"], cruise_velocity(block["motor_frequency"], block["velocity_per_hz"]),
                           block["acceleration"], block["pull_distance"])
    step, internal = data["simulation"]["step_s"], parameters["max_internal_step"]
    assert (step, internal) == (0.01, 0.005)

    def run(step, internal):
        model = HookLoadModel({**parameters, "max_internal_step": internal})
        loads = []
        for k in range(round(8.0 / step)):
            start, end = pull_kinematics(profile, k * step), pull_kinematics(profile, (k + 1) * step)
            model.advance(step, end.velocity, end.acceleration, 0.0, start.position)
            loads.append(model.outputs()["hook_load"])
        return np.array(loads)

    coarse = run(step, internal)
    fine = run(step / 10, internal / 10)[9::10]
    assert np.max(np.abs(coarse - fine)) <= 0.005 * np.max(np.abs(fine))
    assert np.max(fine) > 1.05 * fine[150]      # the break-away peak lies in the compared span


def _survey_case(survey: str):
    """A model in ``survey`` (rows 'md, inclination[, azimuth]'), its element loads at a random
    displacement, the elements' top and bottom MD (m), and the stations' MD (m), inclination and
    azimuth (rad)."""
    model = HookLoadModel(dict(pipe_length=1800.0, bha_length=100.0, element_count=37, bha_element_count=3,
                               hole_length=2000.0, hole_diameter=0.3, pipe_od=0.127, bha_od=0.17,
                               survey=survey, string_top_md=50.0, annulus_sections=""))
    rng = np.random.default_rng(5)
    displacement = rng.uniform(-30.0, 30.0, model.string.count)
    loads = model.element_loads(displacement, np.zeros(model.string.count))
    stations = np.array([[float(x) for x in row.split(",")] + [0.0] * (3 - len(row.split(",")))
                         for row in survey.split(";")])
    top = model.string.top0 - displacement
    return loads, top, top + model.string.length, stations[:, 0], np.radians(stations[:, 1]), np.radians(stations[:, 2])


def _unit_tangent(inclination, azimuth):
    return np.stack([np.sin(inclination) * np.cos(azimuth), np.sin(inclination) * np.sin(azimuth),
                     np.cos(inclination)], axis=-1)


def _minimum_curvature_tangent(md_at, md, inclination, azimuth):
    """The unit tangent (north, east, down) at ``md_at`` by the minimum curvature method,
    t = (sin((1 - f) b) t1 + sin(f b) t2) / sin b at the fraction f of the stretch, b the dogleg
    angle (Sawaryn & Thorogood 2005, eqs. 1-4); held beyond the first and last station."""
    tangents = _unit_tangent(inclination, azimuth)
    result = []
    for point in np.atleast_1d(md_at):
        k = int(np.searchsorted(md, point, side="right"))
        if k == 0 or k == md.size:
            result.append(tangents[0 if k == 0 else -1])
            continue
        t1, t2 = tangents[k - 1], tangents[k]
        dogleg = np.arccos(np.clip(t1 @ t2, -1.0, 1.0))
        f = (point - md[k - 1]) / (md[k] - md[k - 1])
        result.append(t1 + f * (t2 - t1) if dogleg == 0.0
                      else (np.sin((1 - f) * dogleg) * t1 + np.sin(f * dogleg) * t2) / np.sin(dogleg))
    return np.array(result)


def test_element_geometry_in_a_vertical_plane_is_the_survey_interpolated_linearly():
    """Stations of one azimuth: the arcs lie in a vertical plane, where the minimum curvature
    method's inclination changes linearly in MD; the model's inclinations and their changes are
    numpy.interp's, in straight and curved stretches, across stations and beyond both ends."""
    loads, top, bottom, md, inclination, azimuth = _survey_case("100, 5, 10; 400, 5, 10; 700, 30, 10; "
                                                                "1000, 30, 10; 1500, 80, 10")
    np.testing.assert_allclose(loads.inclination, np.interp(0.5 * (top + bottom), md, inclination), atol=1e-12)
    np.testing.assert_allclose(loads.inclination_change,
                               np.interp(top, md, inclination) - np.interp(bottom, md, inclination), atol=1e-12)
    assert np.array_equal(loads.azimuth_change, np.zeros(top.size))
    np.testing.assert_allclose(loads.axial_weight, loads.weight * np.cos(loads.inclination), rtol=1e-14)
    assert np.any(loads.inclination_change != 0.0) and np.any(loads.inclination_change == 0.0)
    assert top[0] < md[0] and bottom[-1] > md[-1]


def test_element_geometry_between_stations_of_different_azimuths_follows_the_minimum_curvature_arc():
    """Turning stretches: each element's centre has the inclination of the arc's tangent there;
    its changes of inclination and azimuth are the parts of the tangent's change from top to
    bottom along the inclination's and the azimuth's directions, so that the element's dogleg
    is the arc's dogleg severity times its length (exactly, one stretch), and they differ from
    the differences of the arc's angles at the ends by third-order terms only."""
    loads, top, bottom, md, inclination, azimuth = _survey_case("100, 5; 400, 5, 10; 700, 30, 40; 1000, 30, 40; "
                                                                "1500, 80, 90")
    centre = _minimum_curvature_tangent(0.5 * (top + bottom), md, inclination, azimuth)
    horizontal = np.hypot(centre[:, 0], centre[:, 1])
    np.testing.assert_allclose(loads.inclination, np.arctan2(horizontal, centre[:, 2]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(loads.axial_weight, loads.weight * np.cos(loads.inclination), rtol=1e-14)
    change = (_minimum_curvature_tangent(top, md, inclination, azimuth)
              - _minimum_curvature_tangent(bottom, md, inclination, azimuth))
    cos_phi, sin_phi = centre[:, 0] / horizontal, centre[:, 1] / horizontal
    along_inclination = (centre[:, 2] * (change[:, 0] * cos_phi + change[:, 1] * sin_phi) - horizontal * change[:, 2])
    along_azimuth = -change[:, 0] * sin_phi + change[:, 1] * cos_phi
    np.testing.assert_allclose(loads.inclination_change, along_inclination, rtol=0, atol=1e-12)
    np.testing.assert_allclose(loads.azimuth_change * horizontal, along_azimuth, rtol=0, atol=1e-12)
    stretch = np.searchsorted(md, top, side="right")
    one_arc = (stretch == np.searchsorted(md, bottom, side="right")) & (stretch > 0) & (stretch < md.size)
    tangents = _unit_tangent(inclination, azimuth)
    dogleg = np.arccos(np.clip(np.sum(tangents[:-1] * tangents[1:], axis=1), -1.0, 1.0))
    severity = np.concatenate([[0.0], dogleg / np.diff(md), [0.0]])[stretch]
    element_dogleg = np.hypot(loads.inclination_change, loads.azimuth_change * horizontal)
    np.testing.assert_allclose(element_dogleg[one_arc], 2 * np.sin(0.5 * severity * (bottom - top))[one_arc],
                               rtol=1e-12)
    assert np.count_nonzero(one_arc & (severity > 0)) >= 10 and np.any(~one_arc)
    ends = [_minimum_curvature_tangent(points, md, inclination, azimuth) for points in (top, bottom)]
    angles = [(np.arctan2(np.hypot(t[:, 0], t[:, 1]), t[:, 2]), np.unwrap(np.arctan2(t[:, 1], t[:, 0])))
              for t in ends]
    turning = one_arc & (np.abs(azimuth[1:] - azimuth[:-1])[np.clip(stretch - 1, 0, md.size - 2)] > 0)
    third_order = (severity * (bottom - top))[turning] ** 3
    # measured: at most 0.93 and 10.9 times (k L)^3
    inclination_error = np.abs(loads.inclination_change - (angles[0][0] - angles[1][0]))[turning]
    azimuth_error = (np.abs(loads.azimuth_change - (angles[0][1] - angles[1][1])) * horizontal)[turning]
    assert np.all(inclination_error <= 3.0 * third_order) and np.all(azimuth_error <= 30.0 * third_order)
