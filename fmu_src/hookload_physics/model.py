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
from .friction import coulomb_bound, normal_force
from .parameters import DEFAULTS
from .string_dynamics import chain_stiffness_product, solve_friction_step
from .well import Annulus, Restrictions, Survey


@dataclass
class StringState:
    """Everything that evolves: element displacements toward the exit (m) and velocities
    (m/s), which elements are at rest, the hook's travel (m), time (s) and the friction
    fluctuation with its random generator."""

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
    """Build from a parameter dict (missing names take the laboratory defaults)."""

    def __init__(self, parameters: dict):
        unknown = set(parameters) - set(DEFAULTS)
        if unknown:
            raise ParameterError(f"unknown parameter(s) {sorted(unknown)}; accepted: {sorted(DEFAULTS)}")
        p = {**DEFAULTS, **parameters}
        self.p = p
        self.string = DrillString.build(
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
        self.constant_inclination = np.full(s.count, self.survey.inclination[0])
        self.no_change = np.zeros(s.count)
        self.mu_static_in = np.where(s.is_bha, p["mu_static_bha"], p["mu_static_pipe"])
        self.mu_kinetic_in = np.where(s.is_bha, p["mu_kinetic_bha"], p["mu_kinetic_pipe"])
        self.top_damping = p["top_spring_damping"] if p["top_spring_enabled"] else 0.0
        self.top_spring = p["top_spring_stiffness"] if p["top_spring_enabled"] else 2.0 * s.axial_stiffness[0] / s.length[0]
        self.spring_offset, self.top_offset = self._initial_stretches()
        self.state = self.initial_state()
        self.last_forces = StepForces()
        self.block_velocity = 0.0
        self.block_acceleration = 0.0

    # -- set-up -----------------------------------------------------------------------------
    def _initial_stretches(self):
        """Spring stretches at zero displacement, m.  With ``initial_equilibrium`` each spring
        carries the weight component of what hangs below it (friction-free equilibrium);
        otherwise the springs are unstretched and the top spring has its initial stretch."""
        if not self.p["initial_equilibrium"]:
            return np.zeros(self.string.count - 1), self.p["initial_top_spring_stretch"]
        _, _, inside, inclination, _, _ = self.element_geometry(np.zeros(self.string.count))
        weight = self.buoyed_weight(inside)
        below = np.cumsum((weight * np.cos(inclination))[::-1])[::-1]
        return below[1:] / self.string.spring_stiffness, below[0] / self.top_spring

    def initial_state(self) -> StringState:
        n = self.string.count
        rng = np.random.default_rng(int(self.p["seed"]))
        return StringState(np.zeros(n), np.zeros(n), np.ones(n, dtype=bool), 0.0, 0.0, np.zeros(n), 0.0, rng)

    # -- geometry and forces ------------------------------------------------------------------
    def element_extent(self, displacement):
        top = self.string.top0 - displacement
        return top, top + self.string.length

    def element_geometry(self, displacement):
        """Top and bottom MD (m), fraction in the hole, inclination at the centre (rad) and
        inclination and azimuth change across each element (rad, upper minus lower end)."""
        top, bottom = self.element_extent(displacement)
        inside = np.clip(np.minimum(bottom, self.p["hole_length"]) - np.maximum(top, 0.0), 0.0, None)
        inside /= self.string.length
        if self.survey.md.size == 1:
            return top, bottom, inside, self.constant_inclination, self.no_change, self.no_change
        survey = self.survey
        inclination = survey.inclination_at(0.5 * (top + bottom))
        inclination_change = survey.inclination_at(top) - survey.inclination_at(bottom)
        azimuth_change = survey.azimuth_at(top) - survey.azimuth_at(bottom)
        return top, bottom, inside, inclination, inclination_change, azimuth_change

    def buoyed_weight(self, inside):
        """Buoyed weight w = m g (1 - f rho_mud / rho_steel) of each element, N (thesis eqs. 2, 3,
        applied to the immersed fraction f of the element)."""
        return self.mass * self.gravity * (1.0 - inside * self.mud_ratio)

    def spring_forces(self, displacement, hook_position):
        """Tension in the N-1 inner springs and in the hook connection, N (thesis eqs. 29, 32).
        The top spring cannot be compressed: it goes slack."""
        inner = self.string.spring_stiffness * (self.spring_offset + displacement[:-1] - displacement[1:])
        top_stretch = self.top_offset + hook_position - displacement[0]
        top = self.top_spring * top_stretch
        if self.p["top_spring_enabled"]:
            top = max(top, 0.0)
        return inner, top

    def _friction_coefficients(self, top, bottom, inside):
        """Static and kinetic coefficient per element: in-hole values (pipe or BHA, scaled by
        the sections the element lies in, plus the fluctuation) and outside values, weighted
        by the fraction of the element in the hole."""
        p = self.p
        overlap = self.annulus.overlap(top, bottom)
        in_length = overlap.sum(axis=1)
        scale = np.where(in_length > 0, (overlap @ self.annulus.friction_scale) / np.where(in_length > 0, in_length, 1.0), 1.0)
        noise = self.state.friction_noise
        mu_s = inside * np.maximum(self.mu_static_in * scale + noise, 0.0) + (1.0 - inside) * p["mu_static_outside"]
        mu_k = inside * np.maximum(self.mu_kinetic_in * scale + noise, 0.0) + (1.0 - inside) * p["mu_kinetic_outside"]
        return mu_s, mu_k, overlap

    def _fluid_forces(self, overlap, velocity, pump_flow_rate):
        """Mud forces toward the exit at ``velocity`` and their damping d(-F)/dv, per element.

        Viscous drag (thesis eq. 9 with the relative velocity of eq. 34, mud velocity eq. 33)
        and the pressure force A_string dp of the flow through the element's annular gap
        (thesis 7.2 names it as missing; dp from :func:`fluid.pressure_drop`).  Returns the
        drag, the pressure force and the damping coefficient (N s/m)."""
        n = velocity.size
        if not self.p["annulus_filled"]:
            zero = np.zeros(n)
            return zero, zero, zero
        od = self.string.od[:, None]
        diameter = self.annulus.diameter[None, :]
        gap = self.gap_area
        relative = (pump_flow_rate - velocity[:, None] * self.hole_area[None, :]) / gap
        du_dv = -self.hole_area[None, :] / gap
        drag_c = fluid.drag_coefficient(od, diameter, self.p["mud_viscosity"], overlap)
        drop, slope = fluid.pressure_drop(relative, overlap, diameter, od, self.p["mud_density"],
                                          self.p["mud_viscosity"])
        area = self.string_area[:, None]
        drag = (drag_c * relative).sum(axis=1)
        pressure = (area * drop).sum(axis=1)
        damping = -((drag_c + area * slope) * du_dv).sum(axis=1)
        return drag, pressure, damping

    # -- time stepping ------------------------------------------------------------------------
    def advance(self, duration: float, block_velocity: float, block_acceleration: float,
                pump_flow_rate: float, block_position: float | None = None) -> None:
        """Advance by ``duration`` (s) with the block moving at ``block_velocity`` (m/s); with
        ``block_position`` (m) given, the hook starts the step there (block_drive 2)."""
        if block_position is not None:
            self.state.hook_position = block_position
        steps = max(1, math.ceil(duration / self.p["max_internal_step"] - 1e-9))
        h = duration / steps
        for _ in range(steps):
            self._substep(h, block_velocity, pump_flow_rate)
        self.block_velocity = block_velocity
        self.block_acceleration = block_acceleration

    def _renew_friction_noise(self):
        st = self.state
        amplitude = self.p["friction_noise_amplitude"]
        while amplitude > 0.0 and st.time >= st.next_noise_time - 1e-12:
            st.friction_noise = st.rng.uniform(-amplitude, amplitude, st.displacement.size)
            st.next_noise_time += self.p["friction_noise_interval"]

    def _substep(self, h, block_velocity, pump_flow_rate):
        st = self.state
        self._renew_friction_noise()
        theta = self.p["theta"]
        s = self.string
        x, v = st.displacement, st.velocity
        top, bottom, inside, inclination, inclination_change, azimuth_change = self.element_geometry(x)
        weight = self.buoyed_weight(inside)
        hook_theta = st.hook_position + theta * h * block_velocity
        inner, top_force = self.spring_forces(x, hook_theta)
        tension = 0.5 * (np.concatenate([[top_force], inner]) + np.concatenate([inner, [0.0]]))
        normal = normal_force(weight, inclination, inclination_change, azimuth_change, tension)
        mu_s, mu_k, overlap = self._friction_coefficients(top, bottom, inside)
        r_static, r_kinetic = self.restrictions.forces(top, bottom, s.is_bha, s.shoulder_element)
        bound = np.where(st.at_rest, coulomb_bound(mu_s, mu_k, normal, True) + r_static,
                         coulomb_bound(mu_s, mu_k, normal, False) + r_kinetic)
        drag, pressure, damping = self._fluid_forces(overlap, v, pump_flow_rate)
        axial_weight = -weight * np.cos(inclination)
        inner_on_nodes = np.concatenate([[0.0], inner]) - np.concatenate([inner, [0.0]])
        external = inner_on_nodes + axial_weight + drag + pressure + damping * v
        top_linear = self.top_spring * (self.top_offset + hook_theta - x[0])
        c = h * h * theta * theta
        off = -c * s.spring_stiffness
        diag_inner = np.zeros(s.count)
        diag_inner[:-1] += s.spring_stiffness
        diag_inner[1:] += s.spring_stiffness
        taut = (not self.p["top_spring_enabled"]) or top_linear > 0.0
        for _ in range(4):
            k_top = self.top_spring if taut else 0.0
            kv = chain_stiffness_product(s.spring_stiffness, k_top, v)
            diagonal = self.mass + c * diag_inner + h * damping
            diagonal[0] += c * k_top + (h * self.top_damping if taut else 0.0)
            load = external.copy()
            load[0] += (top_linear + self.top_damping * block_velocity) if taut else 0.0
            rhs = self.mass * v + h * load - h * h * theta * (1.0 - theta) * kv
            v_new, impulse = solve_friction_step(off, diagonal, rhs, h * bound, st.at_rest, v)
            stretch_theta = self.top_offset + hook_theta - (x[0] + theta * h * ((1.0 - theta) * v[0] + theta * v_new[0]))
            now_taut = (not self.p["top_spring_enabled"]) or stretch_theta > 0.0
            if now_taut == taut:
                break
            taut = now_taut

        st.displacement = x + h * ((1.0 - theta) * v + theta * v_new)
        st.velocity = v_new
        st.at_rest = v_new == 0.0
        st.hook_position += h * block_velocity
        st.time += h
        drag_end, pressure_end, _ = self._fluid_forces(overlap, v_new, pump_flow_rate)
        self.last_forces = StepForces(friction=-float(impulse.sum()) / h, drag=-float(drag_end.sum()),
                                      pressure=-float(pressure_end.sum()), weight=-float(axial_weight.sum()))

    # -- outputs ------------------------------------------------------------------------------
    def outputs(self) -> dict:
        st = self.state
        _, top_force = self.spring_forces(st.displacement, st.hook_position)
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
