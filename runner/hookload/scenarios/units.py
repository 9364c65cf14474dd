"""Units of recorded and reference signals: column-name suffixes and conversion to the FMU's unit.

A unit is known by its dimension and its factor to the SI unit of that dimension; a unit not
in :data:`UNITS` is only compatible with itself.
"""
from __future__ import annotations

import math
import re

UNITS: dict[str, tuple[str, float]] = {
    "1": ("dimensionless", 1.0),
    "N": ("force", 1.0), "kN": ("force", 1e3), "daN": ("force", 10.0), "kgf": ("force", 9.80665),
    "kkgf": ("force", 9806.65), "lbf": ("force", 4.4482216152605), "klbf": ("force", 4448.2216152605),
    "m": ("length", 1.0), "cm": ("length", 0.01), "mm": ("length", 1e-3),
    "ft": ("length", 0.3048), "in": ("length", 0.0254),
    "s": ("time", 1.0), "ms": ("time", 1e-3), "min": ("time", 60.0),
    "m/s": ("velocity", 1.0), "mm/s": ("velocity", 1e-3), "ft/s": ("velocity", 0.3048),
    "ft/min": ("velocity", 0.3048 / 60.0),
    "m/s2": ("acceleration", 1.0),
    "m3/s": ("flow rate", 1.0), "L/min": ("flow rate", 1e-3 / 60.0), "Lpm": ("flow rate", 1e-3 / 60.0),
    "gpm": ("flow rate", 6.30901964e-5),
    "Pa": ("pressure", 1.0), "kPa": ("pressure", 1e3), "bar": ("pressure", 1e5), "psi": ("pressure", 6894.757),
    "kg": ("mass", 1.0),
    "kg/m": ("mass per length", 1.0), "lbm/ft": ("mass per length", 0.45359237 / 0.3048),
    "rad": ("plane angle", 1.0), "deg": ("plane angle", math.pi / 180.0),
    "c/s": ("rotational speed", 1.0), "rpm": ("rotational speed", 1.0 / 60.0),
}

_SUFFIX_SAFE = re.compile(r"[^A-Za-z0-9]+")


class UnitError(ValueError):
    """Two units that cannot be converted into each other."""


def column_suffix(unit: str) -> str:
    """The unit as written after a column name: 'N' -> 'N', 'm/s' -> 'm_per_s', '' or '1' -> ''."""
    if unit in ("", "1"):
        return ""
    return "_per_".join(_SUFFIX_SAFE.sub("", part) for part in unit.split("/"))


def column_name(variable: str, unit: str) -> str:
    """Column name of a signal with its unit, e.g. ``hook_load_N``, ``string_top_velocity_m_per_s``."""
    suffix = column_suffix(unit)
    return f"{variable}_{suffix}" if suffix else variable


_BY_SUFFIX = {column_suffix(unit): unit for unit in UNITS if column_suffix(unit)}
_BRACKETED = re.compile(r"^\s*(?P<name>.*?)\s*[\[(](?P<unit>[^\])]+)[\])]\s*$")


def unit_from_header(column: str) -> str | None:
    """The unit a column header states: ``hook_load [kN]``, ``hook_load (kN)`` or ``hook_load_kN``;
    None if it states none that is known."""
    bracketed = _BRACKETED.match(column)
    if bracketed:
        return bracketed.group("unit").strip()
    parts = column.split("_")
    for start in range(1, len(parts)):
        unit = _BY_SUFFIX.get("_".join(parts[start:]))
        if unit is not None:
            return unit
    return None


def conversion_factor(from_unit: str, to_unit: str) -> float:
    """Factor f with value_in_to_unit = f * value_in_from_unit; raises :class:`UnitError`."""
    if from_unit == to_unit or {from_unit, to_unit} <= {"", "1"}:
        return 1.0
    source, target = UNITS.get(from_unit), UNITS.get(to_unit)
    if source is None or target is None or source[0] != target[0]:
        known = ", ".join(UNITS)
        raise UnitError(f"cannot convert '{from_unit}' to '{to_unit}'; known units: {known}")
    return source[1] / target[1]
