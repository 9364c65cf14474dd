"""Mud geometry and buoyancy used to set the model up.  The mud forces that change with the
state (the drag on the string's surface, thesis eq. 9 or the gap flow's wall shear, and the
pressure force of annular flow, with the annulus's eccentricity) are computed in
the compiled kernel (kernel.c)."""
from __future__ import annotations

import math


def buoyancy_factor(mud_density: float, steel_density: float) -> float:
    """Thesis eq. 2: beta = 1 - rho_mud / rho_steel (dimensionless)."""
    return 1.0 - mud_density / steel_density


def annular_area(hole_diameter, string_od):
    """Thesis eq. 39: A = pi/4 (ID_hole^2 - OD_string^2), m^2."""
    return math.pi / 4.0 * (hole_diameter ** 2 - string_od ** 2)
