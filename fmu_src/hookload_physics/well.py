"""The well: trajectory (survey), annulus sections of different diameter, and restrictions.

Positions are measured depths (MD, m) from the annulus exit (the rig's wellhead), growing
down-hole; the hole ends at ``hole_length``.  Elements above MD 0 have left the annulus.
These classes parse and check the parameters; the compiled kernel (``hl_element_loads`` in
kernel.c) evaluates them at the elements' positions.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fmu_base import ParameterError

from .tables import Column, parse_table

SURVEY_COLUMNS = (Column("md_m"), Column("inclination_deg"), Column("azimuth_deg", 0.0))
SECTION_COLUMNS = (Column("md_top_m"), Column("md_bottom_m"), Column("diameter_m"),
                   Column("friction_scale", 1.0))
RESTRICTION_PARTS = ("all", "pipe", "bha", "shoulder")
RESTRICTION_COLUMNS = (Column("md_m"), Column("length_m"), Column("static_force_N"),
                       Column("kinetic_force_N"), Column("part", "all", RESTRICTION_PARTS))


@dataclass(frozen=True)
class Survey:
    """Inclination and azimuth (rad) against MD (m), linearly interpolated between stations
    and held constant beyond the first and last station."""

    md: np.ndarray
    inclination: np.ndarray
    azimuth: np.ndarray

    @classmethod
    def parse(cls, text: str, inclination_deg: float) -> "Survey":
        rows = parse_table("survey", text, SURVEY_COLUMNS)
        if not rows:
            rows = [(0.0, inclination_deg, 0.0)]
        md = np.array([r[0] for r in rows])
        if np.any(np.diff(md) <= 0):
            raise ParameterError("parameter 'survey': measured depths must increase strictly from row to row")
        inc = np.array([r[1] for r in rows])
        if np.any((inc < 0) | (inc > 180)):
            raise ParameterError("parameter 'survey': inclination_deg accepted in [0, 180] deg")
        azi = np.unwrap(np.radians([r[2] for r in rows]))
        return cls(md, np.radians(inc), azi)


@dataclass(frozen=True)
class Annulus:
    """The hole from MD 0 to ``hole_length`` as piecewise-constant segments, each with a
    diameter (m) and a friction scale applied to in-hole friction coefficients."""

    top: np.ndarray
    bottom: np.ndarray
    diameter: np.ndarray
    friction_scale: np.ndarray

    @classmethod
    def parse(cls, text: str, hole_diameter: float, hole_length: float) -> "Annulus":
        rows = sorted(parse_table("annulus_sections", text, SECTION_COLUMNS))
        edges = [(0.0, hole_length, hole_diameter, 1.0)]
        for number, (top, bottom, diameter, scale) in enumerate(rows, start=1):
            if not 0.0 <= top < bottom <= hole_length:
                raise ParameterError(
                    f"parameter 'annulus_sections', section {number}: need 0 <= md_top < md_bottom "
                    f"<= hole_length = {hole_length:g} m, got {top:g} to {bottom:g} m")
            if diameter <= 0 or scale < 0:
                raise ParameterError(
                    f"parameter 'annulus_sections', section {number}: diameter_m accepted > 0 m, "
                    f"friction_scale >= 0")
            last_top, last_bottom, last_d, last_s = edges.pop()
            if top < last_top:
                raise ParameterError(f"parameter 'annulus_sections', section {number} overlaps the one before it")
            if top > last_top:
                edges.append((last_top, top, last_d, last_s))
            edges.append((top, bottom, diameter, scale))
            if bottom < last_bottom:
                edges.append((bottom, last_bottom, hole_diameter, 1.0))
        columns = np.array(edges).T
        return cls(*columns)


@dataclass(frozen=True)
class Restrictions:
    """Ledges and tight spots fixed in the well: a zone [md, md + length] (m) that adds a
    Coulomb resistance (static and kinetic, N) to the string part that passes it.

    ``part`` chooses what catches: every element overlapping the zone ("all"), pipe or BHA
    elements only (force shared by overlap length), or the BHA's top shoulder alone
    ("shoulder": the full force while the shoulder is inside the zone).
    """

    md: np.ndarray
    length: np.ndarray
    static_force: np.ndarray
    kinetic_force: np.ndarray
    part: tuple[str, ...]

    @classmethod
    def parse(cls, text: str) -> "Restrictions":
        rows = parse_table("restrictions", text, RESTRICTION_COLUMNS)
        for number, (md, length, static, kinetic, _) in enumerate(rows, start=1):
            if length <= 0 or static < 0 or kinetic < 0 or kinetic > static:
                raise ParameterError(
                    f"parameter 'restrictions', row {number}: accepted length_m > 0, "
                    f"0 <= kinetic_force_N <= static_force_N")
        return cls(np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
                   np.array([r[2] for r in rows]), np.array([r[3] for r in rows]),
                   tuple(r[4] for r in rows))

