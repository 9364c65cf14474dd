"""Surface drives: the travelling-block pull profile, position-table replay and the mud-pump ramp.

Every function is a closed-form expression of time, so a value at the end of a communication
step does not depend on the step sizes that led there.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass


@dataclass(frozen=True)
class BlockKinematics:
    """Position (m, upward from the start position), velocity (m/s) and acceleration (m/s2)."""

    position: float
    velocity: float
    acceleration: float


@dataclass(frozen=True)
class PullProfile:
    """A trapezoidal pull of the travelling block over a fixed distance.

    The block rests until ``start_time``, accelerates at ``acceleration`` until ``cruise_start``,
    moves at ``peak_velocity`` until ``brake_start``, and decelerates at ``acceleration`` so
    that it comes to rest at ``pull_distance`` at ``stop_time``.  A distance too short to
    reach the cruise velocity gives a triangular profile (``cruise_start == brake_start``).
    """

    start_time: float
    cruise_start: float
    brake_start: float
    stop_time: float
    peak_velocity: float
    acceleration: float
    pull_distance: float


def cruise_velocity(motor_frequency: float, velocity_per_hz: float) -> float:
    """Block velocity of the drawworks at a motor frequency: v = k * f  (m/s = m/s/Hz * Hz)."""
    return velocity_per_hz * motor_frequency


def pull_profile(start_time: float, cruise: float, acceleration: float, pull_distance: float) -> PullProfile:
    """Plan a pull at cruise velocity ``cruise`` (m/s) over ``pull_distance`` (m).

    Accelerating to v takes t_a = v / a (s) and covers d_a = v**2 / (2 a) (m).  If
    2 d_a > pull_distance the block never reaches v; the peak is then v_p = sqrt(a D) (m/s).
    The cruise lasts t_c = (D - 2 d_a) / v_p (s).
    """
    peak = min(cruise, math.sqrt(acceleration * pull_distance))
    ramp = peak / acceleration
    cruise_time = max(0.0, (pull_distance - peak * ramp) / peak)
    cruise_start = start_time + ramp
    brake_start = cruise_start + cruise_time
    return PullProfile(start_time, cruise_start, brake_start, brake_start + ramp, peak,
                       acceleration, pull_distance)


def pull_kinematics(profile: PullProfile, time: float) -> BlockKinematics:
    """Block motion at ``time`` (s), phases closed on the left.

    accelerating: x = a (t - t0)**2 / 2,            v = a (t - t0)
    cruising:     x = x1 + v_p (t - t1),             v = v_p
    braking:      x = D - a (t_stop - t)**2 / 2,     v = a (t_stop - t)
    The braking phase is written from the end so that the block stops exactly at D.
    """
    p = profile
    if time < p.start_time:
        return BlockKinematics(0.0, 0.0, 0.0)
    if time < p.cruise_start:
        elapsed = time - p.start_time
        return BlockKinematics(0.5 * p.acceleration * elapsed * elapsed, p.acceleration * elapsed,
                               p.acceleration)
    if time < p.brake_start:
        ramp_distance = 0.5 * p.peak_velocity * (p.cruise_start - p.start_time)
        return BlockKinematics(ramp_distance + p.peak_velocity * (time - p.cruise_start),
                               p.peak_velocity, 0.0)
    if time < p.stop_time:
        remaining = p.stop_time - time
        return BlockKinematics(p.pull_distance - 0.5 * p.acceleration * remaining * remaining,
                               p.acceleration * remaining, -p.acceleration)
    return BlockKinematics(p.pull_distance, 0.0, 0.0)


def parse_position_table(text: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Parse ``"t0,x0;t1,x1;..."`` (s, m) into times and positions.

    Rows are separated by ``;`` (a trailing one is allowed), fields by ``,``.  Raises
    ``ValueError`` naming the offending row unless there are at least two rows of finite
    numbers with strictly increasing times.
    """
    rows = [row.strip() for row in text.strip().rstrip(";").split(";")]
    times: list[float] = []
    positions: list[float] = []
    for number, row in enumerate(rows, start=1):
        fields = row.split(",")
        if len(fields) != 2:
            raise ValueError(f"row {number} '{row}' does not have the form 'time,position'")
        try:
            time, position = float(fields[0]), float(fields[1])
        except ValueError:
            raise ValueError(f"row {number} '{row}' is not a pair of numbers") from None
        if not (math.isfinite(time) and math.isfinite(position)):
            raise ValueError(f"row {number} '{row}' contains a non-finite number")
        if times and time <= times[-1]:
            raise ValueError(f"row {number} '{row}': time {time:g} s does not increase "
                             f"(previous row has {times[-1]:g} s)")
        times.append(time)
        positions.append(position)
    if len(times) < 2:
        raise ValueError(f"at least 2 rows are needed, got {len(times)}")
    return tuple(times), tuple(positions)


def replay_kinematics(times: tuple[float, ...], positions: tuple[float, ...], time: float) -> BlockKinematics:
    """Piecewise-linear replay of a position table at ``time`` (s).

    Inside row i .. i+1: x = x_i + v_i (t - t_i) with v_i = (x_(i+1) - x_i) / (t_(i+1) - t_i)
    (m/s), segments closed on the left; before the first and from the last row on the block
    rests at the end position.  The acceleration within a segment is zero: the velocity
    steps at every row.
    """
    if time < times[0]:
        return BlockKinematics(positions[0], 0.0, 0.0)
    if time >= times[-1]:
        return BlockKinematics(positions[-1], 0.0, 0.0)
    row = bisect.bisect_right(times, time) - 1
    velocity = (positions[row + 1] - positions[row]) / (times[row + 1] - times[row])
    return BlockKinematics(positions[row] + velocity * (time - times[row]), velocity, 0.0)


def pump_flow_rate(setpoint: float, start_time: float, ramp_time: float, time: float) -> float:
    """Mud-pump flow rate (m3/s) at ``time`` (s): zero before ``start_time``, then a linear ramp
    q = q_set (t - t0) / t_ramp over ``ramp_time`` (s), then the setpoint q_set.  A ramp time of
    zero switches the pump on at ``start_time``.
    """
    if time < start_time:
        return 0.0
    elapsed = time - start_time
    if elapsed >= ramp_time:
        return setpoint
    return setpoint * (elapsed / ramp_time)
