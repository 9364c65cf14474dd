"""Mud forces on the string: buoyancy, viscous drag and the pressure force of annular flow.

Sign convention of this module: velocities and forces are positive toward the annulus exit
(the direction the string is pulled).
"""
from __future__ import annotations

import math

import numpy as np


def buoyancy_factor(mud_density: float, steel_density: float) -> float:
    """Thesis eq. 2: beta = 1 - rho_mud / rho_steel (dimensionless)."""
    return 1.0 - mud_density / steel_density


def annular_area(hole_diameter, string_od):
    """Thesis eq. 39: A = pi/4 (ID_hole^2 - OD_string^2), m^2."""
    return math.pi / 4.0 * (hole_diameter ** 2 - string_od ** 2)


def mud_velocity(pump_flow_rate, string_velocity, string_area, gap_area):
    """Mean mud velocity in the annular gap, m/s.

    Thesis eq. 33 (v_mud = q_pump / A_cs) with the mud the moving string displaces
    (continuity for a closed-ended string pulled from a closed hole: the annulus carries
    q - A_string v past any cross-section).
    """
    return (pump_flow_rate - string_area * string_velocity) / gap_area


def drag_coefficient(string_od, hole_diameter, mud_viscosity, wetted_length):
    """Thesis eq. 9 / 25 written as F_D = c (v_string - v_mud): c = pi d_s mu L / (d_h - d_s), N s/m."""
    return math.pi * string_od * mud_viscosity * wetted_length / (hole_diameter - string_od)


def laminar_annulus_friction_number(radius_ratio):
    """f Re for laminar flow in a concentric annulus of radius ratio kappa = d_s / d_h
    (Bird, Stewart & Lightfoot, Transport Phenomena, eq. 2.4-17, with the Darcy friction
    factor on the hydraulic diameter d_h - d_s): 64 (1-k)^2 / (1 + k^2 - (1-k^2)/ln(1/k));
    64 for a pipe (k -> 0), 96 for a narrow slot (k -> 1)."""
    gap = 1.0 - np.clip(radius_ratio, 1e-9, 1.0 - 1e-6)
    log_ratio = -np.log1p(-gap)
    return 64.0 * gap ** 2 / (2.0 - 2.0 * gap + gap ** 2 - gap * (2.0 - gap) / log_ratio)


def pressure_drop(relative_velocity, length, hole_diameter, string_od, mud_density, mud_viscosity):
    """Frictional pressure drop (Pa) of mud flowing at mean velocity u relative to the string
    through the annular gap over ``length`` (Darcy-Weisbach, White, Fluid Mechanics, ch. 6):
    dp = f (L / D_h) rho u |u| / 2, D_h = d_h - d_s, with f the larger of the laminar
    annulus law and Blasius' turbulent law 0.316 Re^-0.25 (the two cross near Re = 2000).
    Positive when the mud moves toward the exit faster than the string.

    Returns the drop and its slope d(dp)/du (Pa s/m): n dp / u with n = 1 (laminar) or
    1.75 (turbulent), and the laminar limit f Re mu L / (2 D_h^2) at u = 0.
    """
    hydraulic_diameter = hole_diameter - string_od
    speed = np.abs(relative_velocity)
    reynolds = np.maximum(mud_density * speed * hydraulic_diameter / mud_viscosity, 1e-12)
    friction_number = laminar_annulus_friction_number(string_od / hole_diameter)
    laminar = friction_number / reynolds
    turbulent = 0.316 * reynolds ** -0.25
    friction = np.maximum(laminar, turbulent)
    drop = friction * length / hydraulic_diameter * mud_density * relative_velocity * speed / 2.0
    laminar_slope = friction_number * mud_viscosity * length / (2.0 * hydraulic_diameter ** 2)
    exponent = np.where(turbulent > laminar, 1.75, 1.0)
    moving = speed > 1e-9
    slope = np.where(moving, exponent * drop / np.where(moving, relative_velocity, 1.0), laminar_slope)
    return drop, slope
