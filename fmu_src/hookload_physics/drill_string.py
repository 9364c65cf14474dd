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
        return cls.from_sections(
            [Section(pipe_length, pipe_od, pipe_id, pipe_linear_mass, element_count - bha_element_count, False),
             Section(bha_length, bha_od, bha_id, bha_linear_mass, bha_element_count, True)],
            steel_density=steel_density, youngs_modulus=youngs_modulus, string_top_md=string_top_md)

    @classmethod
    def from_sections(cls, sections: list["Section"], *, steel_density: float, youngs_modulus: float,
                      string_top_md: float) -> "DrillString":
        """The string of ``sections`` from the top down, each split into equal elements."""
        length = np.concatenate([np.full(s.element_count, s.length / s.element_count) for s in sections])
        od = np.concatenate([np.full(s.element_count, s.od) for s in sections])
        area = np.concatenate([np.full(s.element_count, steel_area(s.od, s.id)) for s in sections])
        mass_per_m = np.concatenate([np.full(s.element_count, s.linear_mass if s.linear_mass > 0
                                             else steel_density * steel_area(s.od, s.id)) for s in sections])
        is_bha = np.concatenate([np.full(s.element_count, s.is_bha) for s in sections])
        mass = length * mass_per_m
        ea = youngs_modulus * area
        compliance = length / (2.0 * ea)
        springs = 1.0 / (compliance[:-1] + compliance[1:])
        top0 = string_top_md + np.concatenate([[0.0], np.cumsum(length)[:-1]])
        return cls(mass, length, od, mass / steel_density, ea, is_bha, top0, springs)


@dataclass(frozen=True)
class Section:
    """A tubular section of the string: length (m), outer and inner diameter (m), linear mass
    (kg/m; 0 for steel density x steel area), how many elements it is split into, and whether it
    belongs to the BHA (friction coefficients of the BHA, its top face the shoulder)."""

    length: float
    od: float
    id: float
    linear_mass: float
    element_count: int
    is_bha: bool
