"""The hook-load model: drawworks/block, string dynamics and well friction put together.

One object holds the configuration (built and checked once from the parameters) and a
:class:`StringState` (all that changes in time), so that a host can save and restore the
state whole.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from fmu_base import ParameterError

from . import drawworks, fluid
from .drill_string import DrillString
from .kernel import RESTRICTION_PARTS, ElementLoads, Kernel
from .parameters import DEFAULTS
from .well import Annulus, Restrictions, Survey


@dataclass
class StringState:
    """Everything that evolves: element displacements toward the exit (m) and velocities
    (m/s), which elements are at rest, the hook's travel (m), time (s) and the friction
    fluctuation with its random generator.  The compiled kernel changes the arrays in place."""

    displacement: np.ndarray
    velocity: np.ndarray
    at_rest: np.ndarray
    hook_position: float
    time: float
    friction_noise: np.ndarray
    next_noise_time: float
    rng: np.random.Generator = field(repr=False)


@dataclass
class StepForces:
    """Totals over the string at the end of a step, positive down-hole (adding to hook load), N."""

    friction: float = 0.0
    drag: float = 0.0
    pressure: float = 0.0
    weight: float = 0.0


class HookLoadModel:
    """Build from a parameter dict (missing names take the laboratory defaults); ``string``, if
    given, replaces the pipe-and-BHA string the parameters describe (a string of any sections,
    :meth:`DrillString.from_sections`).
    ``safeguarded_steps`` counts the steps whose friction problem needed the kernel's last
    safeguard (projected Gauss-Seidel)."""

    def __init__(self, parameters: dict, string: DrillString | None = None):
        unknown = set(parameters) - set(DEFAULTS)
        if unknown:
            raise ParameterError(f"unknown parameter(s) {sorted(unknown)}; accepted: {sorted(DEFAULTS)}")
        p = {**DEFAULTS, **parameters}
        self.p = p
        self.string = string or DrillString.build(
            pipe_length=p["pipe_length"], pipe_od=p["pipe_od"], pipe_id=p["pipe_id"],
            pipe_linear_mass=p["pipe_linear_mass"], bha_length=p["bha_length"], bha_od=p["bha_od"],
            bha_id=p["bha_id"], bha_linear_mass=p["bha_linear_mass"], element_count=int(p["element_count"]),
            bha_element_count=int(p["bha_element_count"]), steel_density=p["steel_density"],
            youngs_modulus=p["youngs_modulus"], string_top_md=p["string_top_md"])
        for part in ("pipe", "bha", "outside"):
            if p[f"mu_static_{part}"] < p[f"mu_kinetic_{part}"]:
                raise ParameterError(
                    f"parameter 'mu_static_{part}' = {p[f'mu_static_{part}']:g}: accepted >= mu_kinetic_{part} "
                    f"= {p[f'mu_kinetic_{part}']:g} (static friction is not below kinetic, thesis eq. 10)")
        if p["friction_noise_amplitude"] > 0.0 and p["friction_noise_interval"] < p["max_internal_step"]:
            raise ParameterError(
                f"parameter 'friction_noise_interval' = {p['friction_noise_interval']:g} s: accepted >= "
                f"max_internal_step = {p['max_internal_step']:g} s (at most one new draw per internal step)")
        self.survey = Survey.parse(p["survey"], p["inclination"])
        self.annulus = Annulus.parse(p["annulus_sections"], p["hole_diameter"], p["hole_length"])
        self.restrictions = Restrictions.parse(p["restrictions"])
        widest = float(self.string.od.max())
        narrowest = float(self.annulus.diameter.min())
        if narrowest <= widest:
            name = "hole_diameter" if narrowest == p["hole_diameter"] else "annulus_sections"
            raise ParameterError(
                f"parameter '{name}': the narrowest hole diameter {narrowest:g} m must exceed the string's "
                f"largest OD {widest:g} m (bha_od / pipe_od)")
        bottom = float(self.string.bottom0[-1])
        if bottom > p["hole_length"] + 1e-12:
            raise ParameterError(
                f"parameter 'hole_length' = {p['hole_length']:g} m: must be >= the initial bit depth "
                f"string_top_md + pipe_length + bha_length = {bottom:g} m")
        s = self.string
        self.gravity = p["gravity"]
        self.mass = s.mass
        self.mud_ratio = p["mud_density"] / p["steel_density"] if p["annulus_filled"] else 0.0
        self.string_area = math.pi / 4.0 * s.od ** 2
        self.hole_area = math.pi / 4.0 * self.annulus.diameter ** 2
        self.gap_area = fluid.annular_area(self.annulus.diameter[None, :], s.od[:, None])
        self.mu_static_in = np.where(s.is_bha, p["mu_static_bha"], p["mu_static_pipe"])
        self.mu_kinetic_in = np.where(s.is_bha, p["mu_kinetic_bha"], p["mu_kinetic_pipe"])
        self.top_damping = p["top_spring_damping"] if p["top_spring_enabled"] else 0.0
        self.top_spring = p["top_spring_stiffness"] if p["top_spring_enabled"] else 2.0 * s.axial_stiffness[0] / s.length[0]
        self.state = self.initial_state()
        self.spring_offset, self.top_offset = self._initial_stretches()
        self.kernel = self._kernel(self.spring_offset, self.top_offset)
        self.safeguarded_steps = 0
        self.last_forces = StepForces()
        self.block_velocity = 0.0
        self.block_acceleration = 0.0

    # -- set-up -----------------------------------------------------------------------------
    def _kernel(self, spring_offset, top_offset) -> Kernel:
        """The compiled model of this configuration (kernel.c) with the given initial stretches."""
        p, s = self.p, self.string
        survey, annulus, restrictions = self.survey, self.annulus, self.restrictions
        return Kernel(
            n=s.count, mass=s.mass, length=s.length, top0=s.top0, od=s.od, string_area=self.string_area,
            spring=s.spring_stiffness, spring_offset=spring_offset, mu_static_in=self.mu_static_in,
            mu_kinetic_in=self.mu_kinetic_in, is_bha=s.is_bha, shoulder=s.shoulder_element,
            mu_static_outside=p["mu_static_outside"], mu_kinetic_outside=p["mu_kinetic_outside"],
            gravity=self.gravity, mud_ratio=self.mud_ratio, hole_length=p["hole_length"],
            survey_count=survey.md.size, survey_md=survey.md, survey_inclination=survey.inclination,
            survey_azimuth=survey.azimuth,
            segment_count=annulus.diameter.size, segment_top=annulus.top, segment_bottom=annulus.bottom,
            segment_diameter=annulus.diameter, segment_scale=annulus.friction_scale, hole_area=self.hole_area,
            gap_area=self.gap_area,
            restriction_count=restrictions.md.size, restriction_md=restrictions.md,
            restriction_length=restrictions.length, restriction_static=restrictions.static_force,
            restriction_kinetic=restrictions.kinetic_force,
            restriction_part=[RESTRICTION_PARTS[part] for part in restrictions.part],
            annulus_filled=int(bool(p["annulus_filled"])), mud_density=p["mud_density"],
            mud_viscosity=p["mud_viscosity"], annulus_eccentricity=p["annulus_eccentricity"],
            drag_model=int(p["drag_model"]), top_spring_enabled=int(bool(p["top_spring_enabled"])),
            top_spring=self.top_spring, top_damping=self.top_damping, top_offset=top_offset, theta=p["theta"])

    def _initial_stretches(self):
        """Spring stretches at zero displacement, m.  With ``initial_equilibrium`` each spring
        carries the weight component of what hangs below it (friction-free equilibrium);
        otherwise the springs are unstretched and the top spring has its initial stretch."""
        unstretched = np.zeros(self.string.count - 1)
        if not self.p["initial_equilibrium"]:
            return unstretched, self.p["initial_top_spring_stretch"]
        zero = np.zeros(self.string.count)
        loads = self._kernel(unstretched, 0.0).element_loads(zero, zero, 0.0, 0.0, zero)
        below = np.cumsum(loads.axial_weight[::-1])[::-1]
        return below[1:] / self.string.spring_stiffness, below[0] / self.top_spring

    def initial_state(self) -> StringState:
        n = self.string.count
        rng = np.random.default_rng(int(self.p["seed"]))
        return StringState(np.zeros(n), np.zeros(n), np.ones(n, dtype=bool), 0.0, 0.0, np.zeros(n), 0.0, rng)

    # -- forces ------------------------------------------------------------------------------
    def element_loads(self, displacement, velocity, hook_position: float = 0.0,
                      pump_flow_rate: float = 0.0) -> ElementLoads:
        """Every element's geometry, weight, normal force, friction coefficients (with the
        current friction fluctuation), restriction and mud forces at this state (kernel.c,
        ``hl_element_loads``)."""
        return self.kernel.element_loads(displacement, velocity, hook_position, pump_flow_rate,
                                         self.state.friction_noise)

    # -- time stepping ------------------------------------------------------------------------
    def advance(self, duration: float, block_velocity: float, block_acceleration: float,
                pump_flow_rate: float, block_position: float | None = None) -> None:
        """Advance by ``duration`` (s) with the block moving at ``block_velocity`` (m/s); with
        ``block_position`` (m) given, the hook starts the step there (block_drive 2).  The
        steps themselves run in the compiled kernel (``hl_advance``: Moreau-Jean theta scheme,
        friction solved exactly per step)."""
        if block_position is not None:
            self.state.hook_position = block_position
        steps = max(1, math.ceil(duration / self.p["max_internal_step"] - 1e-9))
        h = duration / steps
        done = 0
        while done < steps:
            self._renew_friction_noise()
            due = self.state.next_noise_time if self.p["friction_noise_amplitude"] > 0.0 else math.inf
            count, totals = self.kernel.advance(self.state, steps - done, h, block_velocity, pump_flow_rate, due)
            done += count
        self.last_forces = StepForces(*(float(total) for total in totals[:4]))
        self.safeguarded_steps += int(totals[4])
        self.block_velocity = block_velocity
        self.block_acceleration = block_acceleration

    def _renew_friction_noise(self):
        st = self.state
        amplitude = self.p["friction_noise_amplitude"]
        while amplitude > 0.0 and st.time >= st.next_noise_time - 1e-12:
            st.friction_noise = st.rng.uniform(-amplitude, amplitude, st.displacement.size)
            st.next_noise_time += self.p["friction_noise_interval"]

    # -- outputs ------------------------------------------------------------------------------
    def outputs(self) -> dict:
        st = self.state
        top_force = self.kernel.top_spring_force(float(st.displacement[0]), st.hook_position)
        if top_force > 0.0:
            top_force += self.top_damping * (self.block_velocity - st.velocity[0])
        load = top_force + self.p["block_mass"] * (self.gravity + self.block_acceleration)
        lines = int(self.p["number_of_lines"])
        deadline = drawworks.deadline_tension(load, lines, self.p["sheave_efficiency"], self.block_velocity)
        stretch = self.top_offset + st.hook_position - st.displacement[0]
        forces = self.last_forces
        return {
            "hook_load": drawworks.indicated_hook_load(deadline, lines),
            "deadline_tension": deadline,
            "string_top_force": top_force,
            "hook_position": st.hook_position,
            "string_travel": float(st.displacement[0]),
            "string_top_velocity": float(st.velocity[0]),
            "bit_depth": float(self.string.bottom0[-1] - st.displacement[-1]),
            "bit_velocity": float(st.velocity[-1]),
            "top_spring_stretch": max(stretch, 0.0) if self.p["top_spring_enabled"] else 0.0,
            "top_spring_length": self.p["top_spring_free_length"] + max(stretch, 0.0),
            "friction_force": forces.friction,
            "fluid_drag_force": forces.drag,
            "flow_pressure_force": forces.pressure,
            "weight_component": forces.weight,
            "stuck_element_count": int(st.at_rest.sum()),
            "string_stuck": bool(st.at_rest.all()),
        }
