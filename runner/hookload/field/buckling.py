"""Where a string lowered into the hole would buckle: the compression of each element in the
steady slack-off state against the critical loads of a pipe lying in an inclined hole.

- Sinusoidal (lateral) buckling, Dawson & Paslay (1984, "Drillpipe buckling in inclined holes",
  JPT 36(10)): F_s = 2 sqrt(E I w sin(theta) / r) (N), with E the Young's modulus (Pa),
  I = pi (OD^4 - ID^4) / 64 the second moment of area (m^4), w the buoyed weight per length
  (N/m), theta the inclination and r the radial clearance (hole ID - pipe OD) / 2 (m).
- Helical buckling, Chen, Lin & Cheatham (1990, "Tubing and casing buckling in horizontal
  wells", JPT 42(2)): F_h = 2 sqrt(2) sqrt(E I w sin(theta) / r) = sqrt(2) F_s (N).
- Near the vertical, where F_s tends to zero, a vertical string buckles under its own weight
  at Lubinski's (1950, "A study of the buckling of rotary drilling strings", API Drilling and
  Production Practice) F_v = 1.94 (E I w^2)^(1/3) (N); the critical load is the larger of the two.

The compression is the model's effective axial force (buoyed weights, thesis eq. 6), negative
tension; each element's inner diameter is that of its steel area (its mass per metre, connections
included, over the steel density), so I is the joint's average.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from hookload_physics.linear import steady_sliding

from .model import GRAVITY, STEEL_DENSITY, YOUNGS_MODULUS, hook_load_model
from .trip import Friction, Trip


@dataclass(frozen=True)
class Buckling:
    """The element of a slack-off state nearest to buckling: its measured depth (m), its
    compression (N, negative when in tension), its sinusoidal and helical critical loads (N) and
    what it does: "none", "sinusoidal" or "helical"."""

    md_m: float
    compression_N: float
    sinusoidal_N: float
    helical_N: float

    @property
    def state(self) -> str:
        if self.compression_N >= self.helical_N:
            return "helical"
        return "sinusoidal" if self.compression_N >= self.sinusoidal_N else "none"

    @property
    def margin_N(self) -> float:
        """How far the compression lies below the sinusoidal critical load (N)."""
        return self.sinusoidal_N - self.compression_N


def critical_loads(od_m: float, id_m: float, weight_N_per_m: float, inclination_rad: float,
                   clearance_m: float) -> tuple[float, float]:
    """Sinusoidal and helical critical loads (N) of the module description."""
    inertia = math.pi * (od_m ** 4 - id_m ** 4) / 64.0
    stiffness = YOUNGS_MODULUS * inertia
    lateral = 2.0 * math.sqrt(stiffness * weight_N_per_m * math.sin(inclination_rad) / clearance_m) \
        if clearance_m > 0.0 else math.inf
    vertical = 1.94 * (stiffness * weight_N_per_m ** 2) ** (1.0 / 3.0)
    sinusoidal = max(lateral, vertical)
    return sinusoidal, max(math.sqrt(2.0) * lateral, vertical)


def slack_off_buckling(trip: Trip, bit_depth: float, travel: float, velocity: float,
                       friction: Friction | None = None) -> Buckling:
    """The element nearest to buckling (largest compression over its sinusoidal critical load)
    with the string sliding down at ``velocity`` (m/s, < 0) ``travel`` (m, < 0) from where it hung
    with the bit at ``bit_depth`` (m MD)."""
    model = hook_load_model(trip, bit_depth, friction)
    state = steady_sliding(model, velocity, string_travel=travel)
    string = model.string
    tops = np.concatenate([[0.0], np.cumsum(string.length)[:-1]]) - state.displacement
    buoyancy = 1.0 - trip.fluid_density / STEEL_DENSITY
    md = trip.trajectory.md_m
    best = None
    for i in range(string.count):
        depth = float(tops[i])
        if depth <= 0.0:
            continue
        per_metre = string.mass[i] / string.length[i]
        inner = math.sqrt(max(string.od[i] ** 2 - 4.0 * per_metre / (STEEL_DENSITY * math.pi), 0.0))
        hole = next((h for h in trip.hole if h.top_md_m <= depth < h.bottom_md_m), trip.hole[-1])
        inclination = math.radians(float(np.interp(depth, md, trip.trajectory.inclination_deg)))
        sinusoidal, helical = critical_loads(float(string.od[i]), inner, per_metre * GRAVITY * buoyancy,
                                             inclination, 0.5 * (hole.inner_diameter_m - float(string.od[i])))
        candidate = Buckling(depth, float(-state.tension[i]), sinusoidal, helical)
        if best is None or candidate.compression_N / candidate.sinusoidal_N > best.compression_N / best.sinusoidal_N:
            best = candidate
    return best
