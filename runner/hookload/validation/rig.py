"""The rig's fitted and assumed values as the scenario files state them, and the BHA's mud forces
they give."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from hookload_physics import DEFAULTS, HookLoadModel
from hookload_physics.kernel import eccentric_turbulent_factor

from ..scenarios.loading import parse

DRAG_MODEL_NAMES = {1: "thesis eq. 9", 2: "the wall shear of the gap flow"}   # parameter drag_model


@dataclass(frozen=True)
class HydraulicsRow:
    """The mud's forces toward the exit on the BHA (N) with test 4's flow, the BHA sliding at
    ``speed`` (m/s): the pressure force with a concentric annulus and with the scenarios'
    eccentricity, in the 52 mm section and in the 54.5 mm annulus, and the drag of thesis eq. 9
    and of the wall shear in the 52 mm section."""

    speed: float
    section_concentric: float
    section_eccentric: float
    annulus_concentric: float
    annulus_eccentric: float
    drag_eq9: float
    drag_wall_shear: float


@dataclass(frozen=True)
class Rig:
    """The rig's fitted and assumed values as the scenario files state them, and the flow and
    friction forces on the BHA in the 52 mm section that they give (test 4's settings); the
    annulus hydraulics (eccentricity, drag model) and the BHA's mud forces by variant."""

    mu_bha_dry: float
    mu_bha_wet: float
    damping: float
    noise_length: float
    restriction_heights: tuple[float, ...]
    section_friction_per_speed: float
    buoyancy_lowering: float
    cruise_velocity: float
    flow_force_at_rest: float
    flow_force_moving: float
    bha_kinetic_friction: float
    eccentricity: float
    drag_model: int
    turbulent_eccentric_factor: float
    hydraulics: tuple[HydraulicsRow, ...]
    string_mass: float
    top_spring: float

    @property
    def critical_damping(self) -> float:
        """2 sqrt(k m) of the string (mass m, kg) on the top spring (k, N/m), N s/m (Den Hartog 1956, ch. 2)."""
        return 2.0 * math.sqrt(self.top_spring * self.string_mass)

    @property
    def mode_frequency(self) -> float:
        """sqrt(k / m) / (2 pi) of the string as one mass on the top spring, Hz."""
        return math.sqrt(self.top_spring / self.string_mass) / (2.0 * math.pi)

    @classmethod
    def read(cls, scenarios_dir: Path) -> "Rig":
        """From ``test01_20Hz.toml`` (dry) and ``test04_20Hz_circ.toml`` (wet), with what they extend."""
        dry = _parameters(Path(scenarios_dir) / "test01_20Hz.toml")
        wet_data = parse(Path(scenarios_dir) / "test04_20Hz_circ.toml").document.data
        wet = wet_data["components"]["hookload"]["parameters"]
        block = wet_data["components"]["block"]["parameters"]
        flow = wet_data["components"]["pump"]["parameters"]["flow_rate_setpoint"]
        heights = tuple(float(row.split(",")[2]) for row in dry["restrictions"].split(";"))
        beta = float(dry["annulus_sections"].split(",")[4])
        model = HookLoadModel(wet)
        n = model.string.count
        section_top = float(wet.get("annulus_sections", dry["annulus_sections"]).split(",")[0])
        into_section = np.full(n, float(model.string.top0[model.string.shoulder_element]) - section_top)
        cruise = block["velocity_per_hz"] * block["motor_frequency"]
        at_rest = model.element_loads(into_section, np.zeros(n), 0.0, flow)
        moving = model.element_loads(into_section, np.full(n, cruise), 0.0, flow)
        merged, dry_merged = {**DEFAULTS, **wet}, {**DEFAULTS, **dry}
        ratio = merged["mud_density"] / merged["steel_density"]
        eccentricity = float(merged["annulus_eccentricity"])
        section_diameter = float(wet.get("annulus_sections", dry["annulus_sections"]).split(",")[2])
        turbulent = float(eccentric_turbulent_factor(eccentricity, merged["bha_od"] / section_diameter))
        return cls(float(dry["mu_kinetic_bha"]), float(wet["mu_kinetic_bha"]), float(dry["top_spring_damping"]),
                   float(dry_merged["friction_noise_length"]), heights, beta, ratio, cruise,
                   float(at_rest.pressure[-1]), float(moving.pressure[-1]),
                   float((moving.mu_kinetic[-1] + moving.mu_viscous[-1] * cruise) * moving.normal[-1]), eccentricity, int(merged["drag_model"]),
                   turbulent, _hydraulics(wet, into_section, flow, cruise), float(model.string.mass.sum()),
                   float(dry_merged["top_spring_stiffness"]))


def _hydraulics(wet: dict, into_section: np.ndarray, flow: float, cruise: float) -> tuple[HydraulicsRow, ...]:
    """The BHA's mud forces (:class:`HydraulicsRow`) at rest and at the cruise speeds of 20, 40
    and 60 Hz, the BHA in the 52 mm section (``into_section``) or, at the start, in the annulus."""
    def bha(eccentricity: float, drag_model: int, displacement: np.ndarray, speed: float):
        model = HookLoadModel({**wet, "annulus_eccentricity": eccentricity, "drag_model": drag_model})
        loads = model.element_loads(displacement, np.full(displacement.size, speed), 0.0, flow)
        return float(loads.pressure[-1]), float(loads.drag[-1])

    eccentricity = float({**DEFAULTS, **wet}["annulus_eccentricity"])
    in_annulus = np.zeros(into_section.size)
    rows = []
    for speed in (0.0, cruise, 2.0 * cruise, 3.0 * cruise):
        section_concentric, drag_eq9 = bha(0.0, 1, into_section, speed)
        section_eccentric, drag_wall_shear = bha(eccentricity, 2, into_section, speed)
        rows.append(HydraulicsRow(speed, section_concentric, section_eccentric, bha(0.0, 1, in_annulus, speed)[0],
                                  bha(eccentricity, 1, in_annulus, speed)[0], drag_eq9, drag_wall_shear))
    return tuple(rows)


def outrun_limits(scenarios_dir: Path) -> tuple[float, dict[str, tuple[float, float]]]:
    """The fastest the flow can carry the string ahead of the block, by hole around the BHA:
    ``(q m3/s, {name: (hole diameter m, q / A_hole m/s)})`` (docs/lab_facts.md, "slack wire").

    Continuity of an incompressible mud: moving at v toward the exit, the BHA leaves A_hole v of
    room behind it each second; of the pump's flow q (thesis 5.1) the rest, q - A_hole v, passes
    its gap relative to it.  The flow can push (higher pressure below the BHA than above) only
    while that rest flows toward the exit, so the string can outrun a block moving at v_block
    only if v_block < q / A_hole.  Diameters and q from test 4 (annulus, 52 mm section) and
    test 10 (washout)."""
    wet = _parameters(Path(scenarios_dir) / "test04_20Hz_circ.toml")
    washout = _parameters(Path(scenarios_dir) / "test10_20Hz_exp1_circ.toml")
    data = parse(Path(scenarios_dir) / "test04_20Hz_circ.toml").document.data
    flow = float(data["components"]["pump"]["parameters"]["flow_rate_setpoint"])
    diameters = {"annulus": float({**DEFAULTS, **wet}["hole_diameter"]),
                 "52 mm section": float(wet["annulus_sections"].split(",")[2]),
                 "washout": float(washout["annulus_sections"].split(",")[2])}
    return flow, {name: (d, flow / (np.pi / 4.0 * d ** 2)) for name, d in diameters.items()}


def _parameters(path: Path) -> dict:
    return parse(path).document.data["components"]["hookload"]["parameters"]
