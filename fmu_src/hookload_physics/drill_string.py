"""The drill string as N lumped axial elements: pipe elements above, BHA elements below.

Thesis chapter 4 (figure 12) and Mme et al. (2012): each element is a point mass joined to
its neighbours by axial springs (eqs. 21-23, 31).  Here the spring between two elements is
the steel between their centres: two half elements in series, k = 1 / (L_a/(2 E A_a) +
L_b/(2 E A_b)) (Hooke's law, eqs. 16-19), N/m.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fmu_base import ParameterError


def steel_area(od: float, id_: float) -> float:
    """Steel cross-section of a tube, A = pi/4 (OD^2 - ID^2), m^2 (ID = 0 for a solid rod)."""
    return math.pi / 4.0 * (od ** 2 - id_ ** 2)


@dataclass(frozen=True)
class DrillString:
    """Element properties, top (index 0) to bottom, at their initial position."""

    mass: np.ndarray            # kg
    length: np.ndarray          # m
    od: np.ndarray              # m, outer diameter
    steel_volume: np.ndarray    # m^3, displaces mud (buoyancy, eq. 2)
    axial_stiffness: np.ndarray  # EA, N
    is_bha: np.ndarray          # bool
    top0: np.ndarray            # m MD, initial top of each element
    spring_stiffness: np.ndarray  # N/m, the N-1 springs between neighbours

    @property
    def count(self) -> int:
        return self.mass.size

    @property
    def bottom0(self) -> np.ndarray:
        return self.top0 + self.length

    @property
    def shoulder_element(self) -> int:
        """Index of the top BHA element, whose upper face is the BHA shoulder."""
        return int(np.argmax(self.is_bha))

    @classmethod
    def build(cls, *, pipe_length: float, pipe_od: float, pipe_id: float, pipe_linear_mass: float,
              bha_length: float, bha_od: float, bha_id: float, bha_linear_mass: float,
              element_count: int, bha_element_count: int, steel_density: float,
              youngs_modulus: float, string_top_md: float) -> "DrillString":
        """Split pipe and BHA into equal elements; a linear mass of 0 means steel density x steel area."""
        if bha_element_count >= element_count:
            raise ParameterError(
                f"parameter 'bha_element_count' = {bha_element_count}: accepted 1 to element_count - 1 "
                f"= {element_count - 1}")
        for name, od, id_ in (("pipe", pipe_od, pipe_id), ("bha", bha_od, bha_id)):
            if id_ >= od:
                raise ParameterError(f"parameter '{name}_id' = {id_:g} m: accepted [0, {name}_od = {od:g}) m")
        parts = []
        for length, od, id_, linear_mass, count, bha in (
                (pipe_length, pipe_od, pipe_id, pipe_linear_mass, element_count - bha_element_count, False),
                (bha_length, bha_od, bha_id, bha_linear_mass, bha_element_count, True)):
            area = steel_area(od, id_)
            mass_per_m = linear_mass if linear_mass > 0 else steel_density * area
            parts.append((np.full(count, length / count), od, area, mass_per_m, bha))
        length = np.concatenate([p[0] for p in parts])
        od = np.concatenate([np.full(p[0].size, p[1]) for p in parts])
        area = np.concatenate([np.full(p[0].size, p[2]) for p in parts])
        mass = np.concatenate([p[0] * p[3] for p in parts])
        is_bha = np.concatenate([np.full(p[0].size, p[4]) for p in parts])
        ea = youngs_modulus * area
        compliance = length / (2.0 * ea)
        springs = 1.0 / (compliance[:-1] + compliance[1:])
        top0 = string_top_md + np.concatenate([[0.0], np.cumsum(length)[:-1]])
        return cls(mass, length, od, mass / steel_density, ea, is_bha, top0, springs)
