"""Well friction: normal force on each element and its Coulomb friction bound."""
from __future__ import annotations

import numpy as np


def normal_force(buoyed_weight, inclination, inclination_change, azimuth_change, tension):
    """Soft-string normal force, N (thesis eq. 12, after Bible, Hedayati & Choo 1991):
    F_n = sqrt((F_w dphi sin(theta))^2 + (w sin(theta) + F_w dtheta)^2).

    ``buoyed_weight`` w (N), ``inclination`` theta (rad) at the element's centre,
    ``inclination_change`` dtheta = theta_upper - theta_lower and ``azimuth_change`` dphi
    (rad) across the element, ``tension`` F_w (N) carried through it.  In a straight hole
    (dtheta = dphi = 0) this is eq. 6, F_n = w sin(theta); in a build section (inclination
    growing with depth) tension pulls the string to the high side and lowers F_n.
    """
    sin_inc = np.sin(inclination)
    return np.hypot(tension * azimuth_change * sin_inc, buoyed_weight * sin_inc + tension * inclination_change)


def coulomb_bound(mu_static, mu_kinetic, normal, at_rest):
    """Thesis eqs. 4 and 10: |F_f| <= mu F_n, with mu = mu_s for an element at rest (it stays
    at rest until the net force on it exceeds mu_s F_n) and mu_k while it slides, N."""
    return np.where(at_rest, mu_static, mu_kinetic) * normal
