"""The hook-load model of Glomstad (2012, NTNU), ported from the Matlab code of its Appendix A.

This is a comparison baseline for the laboratory's 20 Hz tests: it computes what the thesis's
code computes, with its hand-tuned corrections and its three hacks, and does not improve the
physics.  The hook load is eq. 35,

    HKL(t) = F_weight + F_spring(t) + sum_n F_f(t, n) + F_D,BHA(t),

over N = 10 elements: nine pipe elements (columns 0..8 here, column 0 nearest the annulus exit)
and the BHA as one element (column 9).  Element positions are metres from the annulus exit.

Inputs are the rig's 1 Hz samples of the drill-string travel (what ``extract_rev3`` keeps of
the 1000 Hz record, already converted from reel pulses to metres).  The measured hook load that
``extract_rev3`` also returns is not an input: the model never uses it.

Expansions (the exchangeable annulus section): 0 is the 52 mm, 0.91 m section ``ext0``, 1 the
96 cm washout ``ext1`` and 2 the 20 cm washout ``ext2``, as the thesis text (5.3.3, figure 27)
and its code number them; its table 5 numbers the two washouts the other way round.

Translation of the Matlab's 1-based sample numbers to 0-based indices (M samples):

    Matlab                                here
    Velocity(10:30), pos1 + 9             velocity[9:30], i_max = 9 + argmax  (= posMax - 1)
    Fspring(37:40), Fspring(pos + 36)     spring[36:40], spring[36 + argmax]
    Fspring(t+1) for t = posMax:posMin    spring[i_max + 1 .. i_min + 1]
    sum_HKL(posMax:posMin)                hook_load[i_max .. i_min]
    BHA static only if t < M - 5          i < M - 6
    0.8 spring factor only if t > 3       i >= 3
    v20(2) = Velocity(2); t = 3:M-1       block[1] = velocity[1]; i = 2..M-2; block[M-1] = 0
    loops from t = 2                      sample 0 keeps zero friction, drag and spring force

The uniform random numbers of the friction fluctuation come from a seeded numpy Generator:
Matlab's ``rand`` stream cannot be reproduced, so only the statistics of a thesis run can be
matched, not its sample-by-sample values.

The printed code has more ``end`` statements than blocks (page-break artefacts); it is read as
one flat script.  Where it is otherwise broken the evident intent is ported and a comment says
so at that place.
"""
from __future__ import annotations

import math
import numbers

import numpy as np

N_ELEMENTS = 10
BHA = N_ELEMENTS - 1
LENGTH_DS = 4.9  # m, pipe (table 2 says 5 m; the code uses 4.9)
LENGTH_BHA = 0.93  # m
LENGTH_ANN = LENGTH_DS + LENGTH_BHA  # m
OD_DS = 0.01  # m
OD_BHA = 0.049  # m
ID_ANN = 0.0545  # m
INCLINATION = 84 * math.pi / 180  # rad from vertical
STEEL_DENSITY = 7850.0  # kg/m3
MUD_DENSITY = 1000.0  # kg/m3
G = 9.81  # m/s2
MUD_VISCOSITY = 0.001  # Pa s
PUMP_RATE = 0.00062  # m3/s
MU_STATIC = 0.4
MU_PIPE_KINETIC = 0.3
MU_PIPE_OUTSIDE = 0.2  # pipe element out of the annulus (no fluctuation, no circulation term)
MU_BHA_KINETIC = 0.80
SPRING_K = 2730.0  # N/m
SPRING_FREE_LENGTH = 0.2  # m
BLOCK_RAMP_DIVISOR = 1.7
MIN_SAMPLES = 40  # the +50 hack reads Matlab samples 37..40

# Exchangeable section per expansion: (uphole end, downhole end, ID in m, BHA mu_k inside it).
# Ends are metres from the annulus exit (Matlab extN(3), extN(2)).  Only ext0 raises the BHA's
# friction (0.87); the expansion-1 block of the code keeps 0.80 inside the washout, and
# expansion 2 is built the same way.
SECTIONS = {
    0: (3.21, 4.12, 0.052, 0.87),
    1: (3.21, 4.17, 0.082, 0.80),
    2: (3.27, 3.47, 0.082, 0.80),
}

# Spring-force switches on the drill-string acceleration, m/s2.
ACC_EQ44_ABOVE = 0.01
ACC_EQ44_BELOW = -0.02
ACC_DAMPED_ABOVE = 0.02
SPRING_CORRECTION = 0.8

# Hack constants, N.
HACK_PEAK_ADD = 50.0
HACK_CIRC_SPRING_LIMIT = 100.0
HACK_CIRC_SPRING_VALUE = 50.0
HACK_SLACK_HOOK_LOAD = 90.0


def annular_area(hole_diameter: float, pipe_diameter: float) -> float:
    """Annular flow area pi/4 (d_h^2 - d_s^2), eq. 39 [m2]."""
    return math.pi / 4 * (hole_diameter ** 2 - pipe_diameter ** 2)


def buoyancy_factor(circulating: bool) -> float:
    """Buoyancy factor 1 - rho_mud/rho_steel [-] (table 3: 0.873); 1 when not circulating,
    since the annulus is filled only in the circulation tests."""
    return 1 - (MUD_DENSITY / STEEL_DENSITY) if circulating else 1.0


def element_masses(circulating: bool) -> tuple[float, float]:
    """Buoyed mass of one pipe element (4.9 m / 9) and of the BHA [kg], from the steel cross
    sections pi/4 OD^2 rho (table 3)."""
    beta = buoyancy_factor(circulating)
    mass_ds = math.pi / 4 * (OD_DS ** 2) * STEEL_DENSITY
    mass_bha = math.pi / 4 * (OD_BHA ** 2) * STEEL_DENSITY
    length_n = LENGTH_DS / (N_ELEMENTS - 1)
    return length_n * mass_ds * beta, LENGTH_BHA * mass_bha * beta


def string_kinematics(time: np.ndarray, position: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Drill-string velocity [m/s] and acceleration [m/s2] by backward differences of the 1 Hz
    positions, eq. 26 (``extract_rev3``); both are 0 at sample 0."""
    dt = np.diff(time)
    velocity = np.zeros(time.size)
    velocity[1:] = np.diff(position) / dt
    acceleration = np.zeros(time.size)
    acceleration[1:] = np.diff(velocity) / dt
    return velocity, acceleration


def element_positions(position: np.ndarray) -> np.ndarray:
    """Downhole end of each element [m from the annulus exit], u(t, n): pipe element n starts at
    (n + 1) * 4.9/9 m, the BHA at 5.83 m, and every element moves by the pulled distance.  The
    subtraction is sequential, as in the Matlab, so that "has not moved" is exact equality."""
    u = np.empty((position.size, N_ELEMENTS))
    u[0, :BHA] = np.arange(1, N_ELEMENTS) * (LENGTH_DS / (N_ELEMENTS - 1))
    u[0, BHA] = LENGTH_ANN
    pull = np.diff(position)
    for t in range(1, position.size):
        u[t] = u[t - 1] - pull[t - 1]
    return u


def _in_section(u_column: np.ndarray, expansion: int) -> np.ndarray:
    """Whether a position lies strictly inside the exchangeable section of ``expansion``."""
    uphole, downhole, _, _ = SECTIONS[expansion]
    return (u_column < downhole) & (u_column > uphole)


def annulus_geometry(u: np.ndarray, expansion: int) -> tuple[np.ndarray, np.ndarray]:
    """Annular area A(t, n) [m2] (eq. 39) and hole diameter D(t, n) [m] per element.

    Each element is located by its uphole end, the position of the neighbouring element on the
    exit side (Matlab ``u(t, n-1)``).  A pipe element out of the annulus gets A = 0 and D = 0.
    The code's loop starts at its element 2, so element 0 here is never assigned and stays 0;
    only the BHA's A and D are used further on (eq. 9).  The Matlab allocates D as
    ``D(1:M,1,N)``, a slip for the M x N matrix it then fills.
    """
    _, _, section_id, _ = SECTIONS[expansion]
    area = np.zeros_like(u)
    diameter = np.zeros_like(u)
    uphole_end = u[:, :BHA - 1]
    outside = uphole_end < 0
    inside = _in_section(uphole_end, expansion)
    area[:, 1:BHA] = np.where(outside, 0.0, np.where(
        inside, annular_area(section_id, OD_DS), annular_area(ID_ANN, OD_DS)))
    diameter[:, 1:BHA] = np.where(outside, 0.0, np.where(inside, section_id, ID_ANN))
    bha_inside = _in_section(u[:, BHA - 1], expansion)
    area[:, BHA] = np.where(bha_inside, annular_area(section_id, OD_BHA),
                            annular_area(ID_ANN, OD_BHA))
    diameter[:, BHA] = np.where(bha_inside, section_id, ID_ANN)
    return area, diameter


def kinetic_friction_coefficients(u: np.ndarray, circulating: bool, expansion: int,
                                  rng: np.random.Generator) -> np.ndarray:
    """Kinetic friction coefficient mu_k(t, n) [-] (6.1, set against the measured averages).

    Pipe: 0.30 - 0.02 C + 0.04 R1 - 0.02 R2 in the annulus, 0.2 once out of it (u < 0).
    BHA: 0.80 (0.87 in the 52 mm section of expansion 0) - 0.05 C + 0.04 R1 - 0.03 R2,
    where C is 1 when circulating and R1, R2 are uniform on [0, 1), drawn for every sample and
    element as the code's ``rand(M, N)``.
    """
    circ = 1.0 if circulating else 0.0
    r1 = rng.random(u.shape)
    r2 = rng.random(u.shape)
    mu = np.empty_like(u)
    mu[:, :BHA] = np.where(
        u[:, :BHA] < 0, MU_PIPE_OUTSIDE,
        MU_PIPE_KINETIC - 0.02 * circ + 0.04 * r1[:, :BHA] - 0.02 * r2[:, :BHA])
    base = np.where(_in_section(u[:, BHA - 1], expansion), SECTIONS[expansion][3], MU_BHA_KINETIC)
    mu[:, BHA] = base - 0.05 * circ + 0.04 * r1[:, BHA] - 0.03 * r2[:, BHA]
    return mu


def element_friction(u: np.ndarray, mu_kinetic: np.ndarray, mass_pipe: float,
                     mass_bha: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Coulomb friction F_f(t, n) = mu m g sin(inc) [N] per element (eq. 35's sum term), with
    the static coefficient 0.4 where the element has not moved since the previous sample.

    Pipe elements take the static value only while still in the annulus (u > 0).  The BHA never
    takes it in the last six samples (Matlab ``t < M-5``), an unexplained rule of the code.
    Returns the forces, the static mask and the mask of samples where that end rule turned a
    static BHA into a kinetic one.
    """
    m = u.shape[0]
    not_moved = np.zeros(u.shape, dtype=bool)
    not_moved[1:] = u[1:] == u[:-1]
    static = np.zeros(u.shape, dtype=bool)
    static[:, :BHA] = not_moved[:, :BHA] & (u[:, :BHA] > 0)
    before_end = np.arange(m) < m - 6
    static[:, BHA] = not_moved[:, BHA] & before_end
    bha_static_suppressed = not_moved[:, BHA] & ~before_end
    mass = np.full(N_ELEMENTS, mass_pipe)
    mass[BHA] = mass_bha
    mu = np.where(static, MU_STATIC, mu_kinetic)
    friction = mu * mass * G * math.sin(INCLINATION)
    friction[0] = 0.0
    return friction, static, bha_static_suppressed


def bha_fluid_drag(velocity: np.ndarray, area_bha: np.ndarray, diameter_bha: np.ndarray,
                   circulating: bool) -> np.ndarray:
    """Viscous drag on the BHA, eq. 9 with the relative velocity of eq. 34 [N]:
    C d_s / (d_h - d_s) pi L mu_mud (v_ds - q_pump / A), zero when not circulating (C = 0).
    At 0.12 m/s this gives about -0.03 N in the open annulus and -0.12 N in the 52 mm section
    (the thesis quotes about -0.6 N for its runs)."""
    circ = 1.0 if circulating else 0.0
    drag = np.zeros(velocity.size)
    drag[1:] = (circ * (OD_BHA / (diameter_bha[1:] - OD_BHA)) * math.pi * LENGTH_BHA
                * MUD_VISCOSITY * (velocity[1:] - (PUMP_RATE / area_bha[1:])))
    return drag


def weight_force(mass_pipe: float, mass_bha: float) -> float:
    """Axial weight component F_weight = sum m g cos(inc) over the elements, eq. 35 [N]."""
    return (mass_pipe * (N_ELEMENTS - 1) * G * math.cos(INCLINATION)
            + mass_bha * G * math.cos(INCLINATION))


def average_string_velocity(velocity: np.ndarray) -> float:
    """Mean of the positive drill-string velocities in Matlab samples 10..30 [m/s], summed in
    sample order as the code's loop does.  The code would divide by zero (NaN everywhere in the
    spring force) if none is positive; that is refused instead."""
    total = 0.0
    count = 0
    for v in velocity[9:30]:
        if v > 0:
            count += 1
            total += float(v)
    if count == 0:
        raise ValueError("string_position_m: the drill string must move forward at least once "
                         "in samples 9..29 (0-based); the block-velocity ramp is built from "
                         "the mean of those velocities")
    return total / count


def block_velocity(velocity: np.ndarray) -> np.ndarray:
    """Assumed block velocity v_block(t) [m/s] (6: not measured).  It starts at the string
    velocity of sample 1, then grows by average/1.7 per sample up to the average string velocity
    of samples 9..29, is 0 where the next sample shows no string motion, and 0 at the last
    sample (the code's loop stops one short)."""
    average = average_string_velocity(velocity)
    ramp = average / BLOCK_RAMP_DIVISOR
    block = np.zeros(velocity.size)
    block[1] = velocity[1]
    for t in range(2, velocity.size - 1):
        if velocity[t + 1] == 0:
            block[t] = 0.0
        else:
            block[t] = min(block[t - 1] + ramp, average)
    return block


def spring_force(time: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray,
                 block: np.ndarray) -> dict[str, np.ndarray]:
    """Top-spring force F_spring = k dx [N] (eqs. 32, 42-45), before the hacks.

    dx [m] is eq. 44 (mean of two samples) where the string acceleration is above 0.01 or below
    -0.02 m/s2, else eq. 45 (current sample).  The spring length x (eq. 43) starts at 0.2 m and
    cannot fall below it; the stretch x - 0.2 is computed but, as in the code, the force uses dx:
    0.8 k dx where the acceleration exceeds 0.02 m/s2 (from sample 3 on, not clamped, so it can
    be negative), else 0 for dx < 0 and k dx otherwise.  dt is the first sample interval, as in
    the code, for every sample.
    """
    m = time.size
    dt = time[1] - time[0]
    dx = np.zeros(m)
    length = np.full(m, SPRING_FREE_LENGTH)
    force = np.zeros(m)
    eq44 = np.zeros(m, dtype=bool)
    damped = np.zeros(m, dtype=bool)
    for t in range(1, m):
        v_avg = (velocity[t] + velocity[t - 1]) / 2
        if acceleration[t] > ACC_EQ44_ABOVE or acceleration[t] < ACC_EQ44_BELOW:
            eq44[t] = True
            dx[t] = ((block[t] + block[t - 1]) / 2 * dt) - (v_avg * dt)
        else:
            dx[t] = block[t] * dt - velocity[t] * dt
        length[t] = max(length[t - 1] + dx[t], SPRING_FREE_LENGTH)
        if t >= 3 and acceleration[t] > ACC_DAMPED_ABOVE:
            damped[t] = True
            force[t] = SPRING_CORRECTION * SPRING_K * dx[t]
        elif dx[t] < 0:
            force[t] = 0.0
        else:
            force[t] = SPRING_K * dx[t]
    return {"force": force, "dx": dx, "length": length, "stretch": length - SPRING_FREE_LENGTH,
            "eq44": eq44, "damped": damped}


def hack_peak_plus_50(spring: np.ndarray) -> np.ndarray:
    """HACK (Appendix A): adds 50 N to the largest spring force of Matlab samples 37..40
    (0-based 36..39, first one on a tie) if that maximum is positive.  Modifies ``spring`` in
    place and returns the mask of the sample it changed."""
    flag = np.zeros(spring.size, dtype=bool)
    window = spring[36:40]
    if window.max() > 0:
        index = 36 + int(np.argmax(window))
        spring[index] += HACK_PEAK_ADD
        flag[index] = True
    return flag


def slack_period(velocity: np.ndarray) -> tuple[int, int]:
    """0-based samples of the largest and of the smallest string velocity in Matlab samples
    10..30 (first one on a tie): the code's marker of the slack-wire period while circulating."""
    window = velocity[9:30]
    return 9 + int(np.argmax(window)), 9 + int(np.argmin(window))


def hack_circulation_spring(spring: np.ndarray, i_max: int, i_min: int) -> np.ndarray:
    """HACK (Appendix A, circulation only): sets the spring force to 50 N where it exceeds
    100 N, from the sample after the velocity maximum to the sample after the minimum (the
    code writes ``Fspring(t+1)`` for ``t = posMax:posMin``).  The 90 N hack then overwrites the
    hook load up to the minimum, so this one reaches the hook load only at the sample after it.
    Modifies ``spring`` in place and returns the mask of the samples it changed."""
    flag = np.zeros(spring.size, dtype=bool)
    for t in range(i_max + 1, i_min + 2):
        if spring[t] > HACK_CIRC_SPRING_LIMIT:
            spring[t] = HACK_CIRC_SPRING_VALUE
            flag[t] = True
    return flag


def hack_slack_wire(hook_load: np.ndarray, i_max: int, i_min: int) -> np.ndarray:
    """HACK (Appendix A, "drill string pushing phenomenon", circulation only): sets the hook
    load to 90 N from the velocity maximum to the velocity minimum of samples 9..29 (0-based).
    Modifies ``hook_load`` in place and returns the mask of the samples it changed."""
    # The code does this twice over the same samples: a loop guarded by posMax > 0 && posMin > 0
    # (both are set only when circulating) and a slice guarded by the mistyped
    # `Circ == 1 && posMax > 0 posMin > 0`, meant as `... && posMin > 0`.  Done once here.
    flag = np.zeros(hook_load.size, dtype=bool)
    flag[i_max:i_min + 1] = True
    hook_load[flag] = HACK_SLACK_HOOK_LOAD
    return flag


def _as_series(name: str, values) -> np.ndarray:
    try:
        array = np.array(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a 1-D array of finite numbers") from None
    if array.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array, got {array.ndim} dimensions")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: expected finite numbers only (no NaN or inf)")
    return array


def _validate(time_s, string_position_m, circulating, expansion, seed):
    time = _as_series("time_s", time_s)
    position = _as_series("string_position_m", string_position_m)
    if time.size != position.size:
        raise ValueError(f"string_position_m: expected as many samples as time_s ({time.size}), "
                         f"got {position.size}")
    if time.size < MIN_SAMPLES:
        raise ValueError(f"time_s: expected at least {MIN_SAMPLES} samples (the model's "
                         f"corrections read samples 36..39), got {time.size}")
    if np.any(np.diff(time) <= 0):
        raise ValueError("time_s: expected strictly increasing times")
    if not isinstance(circulating, (bool, np.bool_)):
        raise ValueError(f"circulating: expected True or False, got {circulating!r}")
    if (isinstance(expansion, (bool, np.bool_)) or not isinstance(expansion, numbers.Integral)
            or int(expansion) not in SECTIONS):
        raise ValueError(f"expansion: expected 0 (52 mm section), 1 (96 cm washout) or "
                         f"2 (20 cm washout), got {expansion!r}")
    if (isinstance(seed, (bool, np.bool_)) or not isinstance(seed, numbers.Integral)
            or seed < 0):
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    return time, position, bool(circulating), int(expansion), int(seed)


def thesis_hook_load(time_s, string_position_m, *, circulating: bool, expansion: int,
                     seed: int = 0) -> dict[str, np.ndarray]:
    """Hook load of the thesis's model (eq. 35) for one laboratory pull.

    ``time_s`` [s] and ``string_position_m`` [m of drill-string travel] are the rig's 1 Hz
    samples; the code's sample-numbered windows assume that rate.  ``expansion`` is 0 (52 mm
    section), 1 (96 cm washout) or 2 (20 cm washout); ``seed`` seeds the friction fluctuation.

    Returns arrays over the M samples (``[M, 10]`` for per-element ones, column 9 the BHA):
    the eq. 35 terms ``hook_load_N``, ``weight_force_N``, ``spring_force_N``,
    ``friction_force_N`` (sum over elements), ``drag_force_N``; ``block_velocity_m_s``,
    ``velocity_m_s``, ``acceleration_m_s2``; the intermediate ``element_position_m``,
    ``annulus_area_m2``, ``hole_diameter_m``, ``kinetic_friction_coefficient``,
    ``element_friction_N``, ``static_friction``, ``spring_dx_m``, ``spring_length_m``,
    ``spring_stretch_m``, ``spring_dx_eq44``, ``spring_factor_0_8``,
    ``bha_static_suppressed``; the values before the hacks ``spring_force_before_hacks_N`` and
    ``hook_load_before_hacks_N``; and the hack masks ``hack_spring_peak_plus_50``,
    ``hack_circulation_spring_50`` and ``hack_slack_wire_90``.
    """
    time, position, circulating, expansion, seed = _validate(
        time_s, string_position_m, circulating, expansion, seed)
    m = time.size
    rng = np.random.default_rng(seed)

    velocity, acceleration = string_kinematics(time, position)
    u = element_positions(position)
    area, diameter = annulus_geometry(u, expansion)
    mu_kinetic = kinetic_friction_coefficients(u, circulating, expansion, rng)
    mass_pipe, mass_bha = element_masses(circulating)
    friction, static, bha_static_suppressed = element_friction(u, mu_kinetic, mass_pipe, mass_bha)
    drag = bha_fluid_drag(velocity, area[:, BHA], diameter[:, BHA], circulating)
    weight = weight_force(mass_pipe, mass_bha)
    block = block_velocity(velocity)
    spring = spring_force(time, velocity, acceleration, block)

    spring_before = spring["force"]
    spring_hacked = spring_before.copy()
    flag_plus_50 = hack_peak_plus_50(spring_hacked)
    i_max, i_min = slack_period(velocity)
    if circulating:
        flag_circ_spring = hack_circulation_spring(spring_hacked, i_max, i_min)
    else:
        flag_circ_spring = np.zeros(m, dtype=bool)

    friction_sum = friction.sum(axis=1)
    hook_before = weight + spring_before + friction_sum + drag
    hook = weight + spring_hacked + friction_sum + drag
    if circulating:
        flag_slack = hack_slack_wire(hook, i_max, i_min)
    else:
        flag_slack = np.zeros(m, dtype=bool)

    return {
        "time_s": time,
        "string_position_m": position,
        "hook_load_N": hook,
        "weight_force_N": np.full(m, weight),
        "spring_force_N": spring_hacked,
        "friction_force_N": friction_sum,
        "drag_force_N": drag,
        "block_velocity_m_s": block,
        "velocity_m_s": velocity,
        "acceleration_m_s2": acceleration,
        "element_position_m": u,
        "annulus_area_m2": area,
        "hole_diameter_m": diameter,
        "kinetic_friction_coefficient": mu_kinetic,
        "element_friction_N": friction,
        "static_friction": static,
        "bha_static_suppressed": bha_static_suppressed,
        "spring_dx_m": spring["dx"],
        "spring_length_m": spring["length"],
        "spring_stretch_m": spring["stretch"],
        "spring_dx_eq44": spring["eq44"],
        "spring_factor_0_8": spring["damped"],
        "spring_force_before_hacks_N": spring_before,
        "hook_load_before_hacks_N": hook_before,
        "hack_spring_peak_plus_50": flag_plus_50,
        "hack_circulation_spring_50": flag_circ_spring,
        "hack_slack_wire_90": flag_slack,
    }
