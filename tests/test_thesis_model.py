"""The port of the thesis's Matlab hook-load model against numbers worked out by hand."""
import math

import numpy as np
import pytest

from hookload.scenarios.thesis_model import thesis_hook_load

G = 9.81
K = 2730.0
SIN = math.sin(math.radians(84))
COS = math.cos(math.radians(84))
M_PIPE = 4.9 / 9 * math.pi / 4 * 0.010 ** 2 * 7850  # kg, one of the nine pipe elements
M_BHA = 0.93 * math.pi / 4 * 0.049 ** 2 * 7850  # kg
BUOYANCY = 1 - 1000 / 7850
# Expected kinetic coefficients: mu0 + 0.04 E[R1] - 0.02 E[R2] (pipe), - 0.03 E[R2] (BHA).
MU_PIPE_MEAN = 0.30 + 0.04 * 0.5 - 0.02 * 0.5
MU_BHA_MEAN = 0.80 + 0.04 * 0.5 - 0.03 * 0.5
MU_BHA_52MM_MEAN = 0.87 + 0.04 * 0.5 - 0.03 * 0.5


def trace(velocities):
    """1 Hz samples (time, drill-string travel) of a pull with the given per-sample velocity."""
    v = np.asarray(velocities, dtype=float)
    return np.arange(v.size, dtype=float), np.concatenate([[0.0], np.cumsum(v[1:])])


def steady_velocities(n=45):
    """A 20 Hz pull: ramp over two samples, then 0.12 m/s."""
    return [0.0, 0.04, 0.08] + [0.12] * (n - 3)


def bha_in_52mm(travel):
    """The BHA's uphole end (4.9 m from the exit at rest) strictly inside 3.21..4.12 m."""
    top = 4.9 - travel
    return (top > 3.21) & (top < 4.12)


def expected_sliding_load(travel):
    """F_weight + sum of mean mu m g sin(84 deg), per sample, no circulation."""
    weight = (9 * M_PIPE + M_BHA) * G * COS
    ends = np.arange(1, 10) * 4.9 / 9
    in_hole = (ends[None, :] - travel[:, None]) > 0
    mu_pipe = np.where(in_hole, MU_PIPE_MEAN, 0.2)
    pipe = (mu_pipe * M_PIPE * G * SIN).sum(axis=1)
    mu_bha = np.where(bha_in_52mm(travel), MU_BHA_52MM_MEAN, MU_BHA_MEAN)
    return weight + pipe + mu_bha * M_BHA * G * SIN


def test_no_circulation_mean_matches_weight_plus_kinetic_friction():
    time, travel = trace(steady_velocities())
    window = slice(4, 36)  # block and string both at 0.12 m/s: eq. 45 gives dx = 0
    hand = expected_sliding_load(travel[window]).mean()
    assert 130.0 < hand < 150.0  # the average of the thesis's figure 30 is about 140 N
    for seed in range(5):
        out = thesis_hook_load(time, travel, circulating=False, expansion=0, seed=seed)
        assert out["spring_force_N"][window] == pytest.approx(np.zeros(32), abs=1e-9)
        assert out["hook_load_N"][window].mean() == pytest.approx(hand, abs=1.5)
        assert not out["hack_slack_wire_90"].any()
        assert not out["hack_circulation_spring_50"].any()
        assert np.all(out["drag_force_N"] == 0.0)


def test_weight_force_and_circulation_buoyancy():
    time, travel = trace(steady_velocities())
    dry = thesis_hook_load(time, travel, circulating=False, expansion=0)
    wet = thesis_hook_load(time, travel, circulating=True, expansion=0)
    hand = (9 * M_PIPE + M_BHA) * G * COS
    assert dry["weight_force_N"] == pytest.approx(np.full(45, hand), rel=1e-12)
    assert wet["weight_force_N"] == pytest.approx(np.full(45, hand * BUOYANCY), rel=1e-12)


def test_block_velocity_ramp_is_average_over_1_7():
    time, travel = trace(steady_velocities())
    out = thesis_hook_load(time, travel, circulating=False, expansion=0)
    block = out["block_velocity_m_s"]
    assert block[0] == 0.0 and block[1] == pytest.approx(0.04)
    assert block[2] == pytest.approx(0.04 + 0.12 / 1.7)
    assert block[3:44] == pytest.approx(np.full(41, 0.12))
    assert block[44] == 0.0  # the code's loop ends one sample short


def test_plus_50_hack_on_the_spring_peak_in_samples_36_to_39():
    v = steady_velocities()
    v[38] = 0.06  # the string slows for one sample: a spring peak
    time, travel = trace(v)
    out = thesis_hook_load(time, travel, circulating=False, expansion=0)
    assert list(np.flatnonzero(out["hack_spring_peak_plus_50"])) == [38]
    # Sample 38: acceleration -0.06 < -0.02, so eq. 44: dx = 0.12 - (0.12 + 0.06)/2 = 0.03 m.
    assert out["spring_dx_eq44"][38]
    assert out["spring_force_before_hacks_N"][38] == pytest.approx(K * 0.03)
    assert out["spring_force_N"][38] == pytest.approx(K * 0.03 + 50)
    # Sample 39: acceleration +0.06 > 0.02, eq. 44 again and the 0.8 correction factor.
    assert out["spring_factor_0_8"][39]
    assert out["spring_force_N"][39] == pytest.approx(0.8 * K * 0.03)
    diff = out["hook_load_N"] - out["hook_load_before_hacks_N"]
    assert diff[38] == pytest.approx(50) and np.all(np.delete(diff, 38) == 0)


def test_damped_spring_force_is_not_clamped_at_zero():
    v = steady_velocities()
    v[38] = 0.18  # the string speeds up: 0.8 k dx with dx = 0.12 - 0.15 < 0
    time, travel = trace(v)
    out = thesis_hook_load(time, travel, circulating=False, expansion=0)
    assert out["spring_force_N"][38] == pytest.approx(-0.8 * K * 0.03)


def test_no_plus_50_when_spring_window_is_not_positive():
    v = steady_velocities(37) + [0.0] * 8  # the motor is stopped at sample 37
    time, travel = trace(v)
    out = thesis_hook_load(time, travel, circulating=False, expansion=0)
    assert not out["hack_spring_peak_plus_50"].any()


def test_static_friction_when_the_string_has_not_moved():
    v = [0.0, 0.0, 0.0, 0.04, 0.08] + [0.12] * 32 + [0.0] * 8  # rest, pull, stop at 37
    time, travel = trace(v)
    out = thesis_hook_load(time, travel, circulating=False, expansion=0)
    hand_static = 0.4 * (9 * M_PIPE + M_BHA) * G * SIN
    assert out["friction_force_N"][1:3] == pytest.approx(np.full(2, hand_static))
    assert out["static_friction"][1:3].all()
    assert out["friction_force_N"][0] == 0.0  # the code's loops start at its sample 2
    # The BHA is static after the stop only while i < M - 6 (Matlab t < M-5): i = 37, 38.
    bha = out["static_friction"][:, 9]
    assert list(np.flatnonzero(bha[30:])) == [37 - 30, 38 - 30]
    assert list(np.flatnonzero(out["bha_static_suppressed"])) == list(range(39, 45))


def test_circulation_slack_wire_plateau_and_spring_hack():
    v = steady_velocities()
    # Within samples 9..29 the maximum velocity is at 15 and the minimum at 19.
    v[15:21] = [0.20, 0.17, 0.13, 0.08, 0.02, 0.12]
    time, travel = trace(v)
    out = thesis_hook_load(time, travel, circulating=True, expansion=0)
    assert list(np.flatnonzero(out["hack_slack_wire_90"])) == [15, 16, 17, 18, 19]
    assert out["hook_load_N"][15:20] == pytest.approx(np.full(5, 90.0))
    average = (0.12 * 16 + 0.20 + 0.17 + 0.13 + 0.08 + 0.02) / 21  # block velocity cap
    before = out["spring_force_before_hacks_N"]
    # Eq. 44 at 19 (acceleration -0.06): dx = average - (0.08 + 0.02)/2; at 20 (+0.10) with 0.8.
    assert before[19] == pytest.approx(K * (average - 0.05))
    assert before[20] == pytest.approx(0.8 * K * (average - 0.07))
    assert before[18] == pytest.approx(K * (average - 0.105))  # below 100 N: left alone
    # The hack acts from the sample after the maximum to the sample after the minimum.
    assert list(np.flatnonzero(out["hack_circulation_spring_50"])) == [19, 20]
    assert out["spring_force_N"][19:21] == pytest.approx([50.0, 50.0])
    assert out["hook_load_N"][20] == pytest.approx(
        out["weight_force_N"][20] + 50.0 + out["friction_force_N"][20] + out["drag_force_N"][20])

    dry = thesis_hook_load(time, travel, circulating=False, expansion=0)
    assert not dry["hack_slack_wire_90"].any() and not dry["hack_circulation_spring_50"].any()
    assert not np.any(dry["hook_load_N"][15:20] == 90.0)


def test_bha_drag_is_eq_9_with_the_relative_velocity_of_eq_34():
    time, travel = trace(steady_velocities())
    out = thesis_hook_load(time, travel, circulating=True, expansion=0)

    def drag(hole):
        mud = 0.00062 / (math.pi / 4 * (hole ** 2 - 0.049 ** 2))
        return 0.049 / (hole - 0.049) * math.pi * 0.93 * 0.001 * (0.12 - mud)

    assert bha_in_52mm(travel[8]) and not bha_in_52mm(travel[30])
    assert out["drag_force_N"][8] == pytest.approx(drag(0.052))
    assert out["drag_force_N"][30] == pytest.approx(drag(0.0545))


def test_expansions_change_geometry_and_the_bha_friction_of_the_52mm_section():
    time, travel = trace(steady_velocities())
    ext0 = thesis_hook_load(time, travel, circulating=False, expansion=0, seed=3)
    ext1 = thesis_hook_load(time, travel, circulating=False, expansion=1, seed=3)
    ext2 = thesis_hook_load(time, travel, circulating=False, expansion=2, seed=3)
    top = 4.9 - travel
    in52 = bha_in_52mm(travel)
    in52[0] = False  # sample 0 carries no friction
    extra = np.where(in52, 0.07 * M_BHA * G * SIN, 0.0)
    assert ext0["hook_load_N"] - ext1["hook_load_N"] == pytest.approx(extra, abs=1e-9)
    assert ext1["hole_diameter_m"][:, 9] == pytest.approx(
        np.where((top > 3.21) & (top < 4.17), 0.082, 0.0545))
    assert ext2["hole_diameter_m"][:, 9] == pytest.approx(
        np.where((top > 3.27) & (top < 3.47), 0.082, 0.0545))
    # Without circulation the washout only changes the (unused) geometry.
    assert np.array_equal(ext1["hook_load_N"], ext2["hook_load_N"])


def test_seed_reproducibility():
    time, travel = trace(steady_velocities())
    a = thesis_hook_load(time, travel, circulating=True, expansion=1, seed=7)
    b = thesis_hook_load(time, travel, circulating=True, expansion=1, seed=7)
    c = thesis_hook_load(time, travel, circulating=True, expansion=1, seed=8)
    for key in a:
        assert np.array_equal(a[key], b[key]), key
    assert not np.array_equal(a["hook_load_N"], c["hook_load_N"])


@pytest.mark.parametrize("change, name", [
    (dict(time_s=np.arange(44.0)), "string_position_m"),
    (dict(time_s=np.arange(45.0).reshape(5, 9)), "time_s"),
    (dict(time_s="soon"), "time_s"),
    (dict(string_position_m=np.r_[np.zeros(44), np.nan]), "string_position_m"),
    (dict(time_s=np.r_[0.0, 0.0, np.arange(2.0, 45.0)]), "time_s"),
    (dict(time_s=np.arange(39.0), string_position_m=np.zeros(39)), "time_s"),
    (dict(string_position_m=np.zeros(45)), "string_position_m"),
    (dict(expansion=3), "expansion"),
    (dict(expansion=True), "expansion"),
    (dict(circulating="yes"), "circulating"),
    (dict(seed=-1), "seed"),
])
def test_bad_inputs_raise_value_error_naming_the_argument(change, name):
    time, travel = trace(steady_velocities())
    args = dict(time_s=time, string_position_m=travel, circulating=False, expansion=0, seed=0)
    args.update(change)
    with pytest.raises(ValueError, match=name):
        thesis_hook_load(args.pop("time_s"), args.pop("string_position_m"), **args)
