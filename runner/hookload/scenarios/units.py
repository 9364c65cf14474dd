"""Units of recorded, reference and field signals: column-name suffixes, and conversion.

A unit is written as the Energistics Unit of Measure Dictionary writes it, which is how WITSML
files give their ``uom``: atoms joined by ``.`` (times) and at most one ``/`` (everything after
it divides), each atom an SI prefix and a unit symbol with an optional integer power, e.g.
``kN``, ``m3/s``, ``kg/m3``, ``N.m``, ``gal[US]/min``; the project's own spellings (``Lpm``,
``gpm``, ``deg``, ``c/s``, ``1``) are aliases of those.  The atoms are defined once, below, with
the dictionary's exact factors to SI and their dimensions as powers of the base units, so that
any unit built of them converts to another of the same dimension and every other one is refused
naming it.  The plane angle is a dimension of its own, as in the dictionary (``A``): an angle
does not convert to a plain number.  A unit is a product of powers, nothing more (no offset
units), which is all these files use: a factor and a dimension, read without a units library.
"""
from __future__ import annotations

import functools
import math
import re

BASES = ("length", "mass", "time", "current", "temperature", "substance", "luminosity", "angle")
"""The base dimensions, in the order of an atom's powers; their SI units m, kg, s, A, K, mol, cd, rad."""

PREFIXES = {"G": 1e9, "M": 1e6, "k": 1e3, "h": 1e2, "da": 1e1, "d": 1e-1, "c": 1e-2, "m": 1e-3, "u": 1e-6, "n": 1e-9}
"""The SI prefixes Energistics allows, by symbol."""
PREFIX_NAMES = {"giga": "G", "mega": "M", "kilo": "k", "hecto": "h", "deca": "da", "deci": "d", "centi": "c",
                "milli": "m", "micro": "u", "nano": "n"}

_N = (1, 1, -2)      # newton: kg m s-2, as (length, mass, time) powers
_PA = (-1, 1, -2)    # pascal: N / m2


def _powers(length=0, mass=0, time=0, current=0, temperature=0, substance=0, luminosity=0, angle=0
            ) -> tuple[int, ...]:
    return (length, mass, time, current, temperature, substance, luminosity, angle)


ATOMS = {
    # Base units; Euc is the dictionary's dimensionless unit, rad its plane angle.
    ("metre", "m"): (1.0, _powers(length=1)), ("kilogram", "kg"): (1.0, _powers(mass=1)),
    ("second", "s"): (1.0, _powers(time=1)), ("ampere", "A"): (1.0, _powers(current=1)),
    ("kelvin", "K"): (1.0, _powers(temperature=1)), ("mole", "mol"): (1.0, _powers(substance=1)),
    ("candela", "cd"): (1.0, _powers(luminosity=1)), ("radian", "rad"): (1.0, _powers(angle=1)),
    ("euclid", "Euc", "unitless"): (1.0, _powers()), ("pi",): (math.pi, _powers()),
    # Derived SI units.
    ("newton", "N"): (1.0, _powers(*_N)), ("pascal", "Pa"): (1.0, _powers(*_PA)),
    ("joule", "J"): (1.0, _powers(2, 1, -2)), ("watt", "W"): (1.0, _powers(2, 1, -3)),
    ("hertz", "Hz"): (1.0, _powers(time=-1)), ("volt", "V"): (1.0, _powers(2, 1, -3, -1)),
    ("ohm",): (1.0, _powers(2, 1, -3, -2)), ("gram", "g"): (1e-3, _powers(mass=1)),
    # Atoms the dictionary defines by an exact factor to SI (its columns B / C).
    ("percent", "%"): (0.01, _powers()), ("litre", "L"): (1e-3, _powers(length=3)),
    ("minute", "min"): (60.0, _powers(time=1)), ("hour", "h"): (3600.0, _powers(time=1)),
    ("day", "d"): (86400.0, _powers(time=1)), ("tonne", "t"): (1e3, _powers(mass=1)),
    ("foot", "ft"): (0.3048, _powers(length=1)), ("inch", "in"): (0.0254, _powers(length=1)),
    ("yard", "yd"): (0.9144, _powers(length=1)), ("mile", "mi"): (1609.344, _powers(length=1)),
    ("US_survey_foot", "ft_US"): (1200 / 3937, _powers(length=1)),
    ("pound_mass", "lbm"): (0.45359237, _powers(mass=1)),
    ("pound_force", "lbf"): (4.4482216152605, _powers(*_N)),
    ("kilogram_force", "kgf"): (9.80665, _powers(*_N)), ("bar",): (1e5, _powers(*_PA)),
    ("psi",): (4.4482216152605 / 6.4516e-4, _powers(*_PA)), ("atmosphere", "atm"): (101325.0, _powers(*_PA)),
    ("US_gallon", "gal_US"): (3.785411784e-3, _powers(length=3)),
    ("UK_gallon", "gal_UK"): (4.54609e-3, _powers(length=3)),
    ("barrel", "bbl"): (0.158987294928, _powers(length=3)),
    ("degree", "dega"): (math.pi / 180, _powers(angle=1)), ("gon",): (math.pi / 200, _powers(angle=1)),
    ("revolution", "rev"): (2 * math.pi, _powers(angle=1)),
    ("revolution_per_minute", "rpm"): (2 * math.pi / 60, _powers(time=-1, angle=1)),
}
"""The unit atoms, once: each by its names and symbols, its factor to SI and its powers of :data:`BASES`."""

_BY_ATOM = {name: value for names, value in ATOMS.items() for name in names}
_BY_PREFIX = sorted({**PREFIXES, **{name: PREFIXES[symbol] for name, symbol in PREFIX_NAMES.items()}}.items(),
                    key=lambda item: -len(item[0]))   # by symbol or name, the longest first

ALIASES = {"1": "Euc", "deg": "dega", "Lpm": "L/min", "gpm": "gal[US]/min", "galUS/min": "gal[US]/min",
           "c/s": "rev/s"}
"""The project's spellings (and older WITSML ones) of Energistics symbols."""

QUANTITIES = {
    "dimensionless": "Euc", "force": "N", "length": "m", "time": "s", "velocity": "m/s",
    "acceleration": "m/s2", "flow rate": "m3/s", "pressure": "Pa", "mass": "kg", "mass per length": "kg/m",
    "density": "kg/m3", "volume": "m3", "plane angle": "rad", "rotational speed": "rad/s",
    "frequency": "Hz", "energy or torque": "J", "power": "W", "temperature": "K", "dynamic viscosity": "Pa.s",
}
"""Names of the dimensions that messages name, each by a unit of it."""

SYMBOLS = (
    "1", "Euc", "unitless",
    "N", "kN", "daN", "kgf", "kkgf", "lbf", "klbf",
    "m", "cm", "mm", "ft", "in",
    "s", "ms", "min",
    "m/s", "mm/s", "ft/s", "ft/min", "m/s2",
    "m3/s", "L/min", "Lpm", "gal[US]/min", "gpm",
    "Pa", "kPa", "bar", "psi",
    "kg", "kg/m", "lbm/ft",
    "rad", "dega", "deg",
    "c/s", "rpm",
)
"""The units the project's files write, for column-name suffixes and for messages that list the
units of a dimension; any other unit of the atoms above converts as well."""

_ATOM = re.compile(r"^(?P<atom>[A-Za-z%]+)(?:\[(?P<qualifier>[A-Za-z]+)\])?(?P<power>[0-9]*)$")
_SUFFIX_SAFE = re.compile(r"[^A-Za-z0-9]+")


class UnitError(ValueError):
    """A unit that is not known, or two units that cannot be converted into each other."""


def _atom(name: str, symbol: str) -> tuple[float, tuple[int, ...]]:
    """An atom's factor and powers: a unit of :data:`ATOMS` by name or symbol, else an SI prefix
    (by symbol or name) before one."""
    if name in _BY_ATOM:
        return _BY_ATOM[name]
    for prefix, scale in _BY_PREFIX:
        if name.startswith(prefix) and name[len(prefix):] in _BY_ATOM:
            factor, powers = _BY_ATOM[name[len(prefix):]]
            return scale * factor, powers
    raise UnitError(f"'{symbol}' is not a known unit")


def _product(text: str, symbol: str) -> tuple[float, tuple[int, ...]]:
    """One side of a ``/``: ``kg.m2`` -> its factor to SI and its powers of :data:`BASES`."""
    factor, powers = 1.0, (0,) * len(BASES)
    for part in text.split("."):
        if part == "1":
            continue
        atom = _ATOM.match(part)
        if not atom:
            raise UnitError(f"'{symbol}' is not a known unit (no unit symbol {part!r})")
        name = atom["atom"] + (f"_{atom['qualifier']}" if atom["qualifier"] else "")
        power = int(atom["power"]) if atom["power"] else 1
        atom_factor, atom_powers = _atom(name, symbol)
        factor *= atom_factor ** power
        powers = tuple(have + power * more for have, more in zip(powers, atom_powers))
    return factor, powers


@functools.lru_cache(maxsize=None)
def _units(symbol: str) -> tuple[float, tuple[int, ...]]:
    """The factor to SI and the powers of :data:`BASES` of an Energistics symbol (or an alias of
    one); raises :class:`UnitError`."""
    written = ALIASES.get(symbol, symbol)
    numerator, slash, denominator = written.partition("/")
    if not numerator or (slash and (not denominator or "/" in denominator)):
        raise UnitError(f"'{symbol}' is not a known unit (accepted: atoms joined by '.' and at most one '/')")
    factor, powers = _product(numerator, symbol)
    if slash:
        below, below_powers = _product(denominator, symbol)
        factor, powers = factor / below, tuple(up - down for up, down in zip(powers, below_powers))
    return factor, powers


def _formula(powers: tuple[int, ...]) -> str:
    """A dimension by its powers, for one :data:`QUANTITIES` does not name: '[length] ** 2 / [time]'."""
    def side(sign: int, joint: str) -> str:
        return joint.join(f"[{base}]" + (f" ** {abs(power)}" if abs(power) != 1 else "")
                          for base, power in zip(BASES, powers) if power * sign > 0)
    above, below = side(1, " * "), side(-1, " / ")
    return (above or "1") + (f" / {below}" if below else "")


@functools.cache
def _names() -> dict:
    return {_units(unit)[1]: name for name, unit in QUANTITIES.items()}


def dimension(unit: str) -> str:
    """The name of a unit's dimension ('force', 'length', ...; its formula of base dimensions for
    one not in :data:`QUANTITIES`); raises :class:`UnitError` for a unit that is not known."""
    if unit == "":
        return "dimensionless"
    powers = _units(unit)[1]
    return _names().get(powers, _formula(powers))


def alike(unit: str) -> list[str]:
    """The units of :data:`SYMBOLS` of the same dimension as ``unit``."""
    return [symbol for symbol in SYMBOLS if dimension(symbol) == dimension(unit)]


def is_known(unit: str) -> bool:
    """Whether ``unit`` is a unit of the atoms of :data:`ATOMS`."""
    try:
        _units(unit)
    except UnitError:
        return False
    return True


def column_suffix(unit: str) -> str:
    """The unit as written after a column name: 'N' -> 'N', 'm/s' -> 'm_per_s', '' or '1' -> ''."""
    if unit in ("", "1"):
        return ""
    return "_per_".join(_SUFFIX_SAFE.sub("", part) for part in unit.split("/"))


def column_name(variable: str, unit: str) -> str:
    """Column name of a signal with its unit, e.g. ``hook_load_N``, ``string_top_velocity_m_per_s``."""
    suffix = column_suffix(unit)
    return f"{variable}_{suffix}" if suffix else variable


_BY_SUFFIX = {column_suffix(unit): unit for unit in SYMBOLS if column_suffix(unit)}
_BRACKETED = re.compile(r"^\s*(?P<name>.*?)\s*[\[(](?P<unit>[^\])]+)[\])]\s*$")


def unit_from_header(column: str) -> str | None:
    """The unit a column header states: ``hook_load [kN]``, ``hook_load (kN)`` or ``hook_load_kN``;
    None if it states none of :data:`SYMBOLS` by a suffix."""
    bracketed = _BRACKETED.match(column)
    if bracketed:
        return bracketed.group("unit").strip()
    parts = column.split("_")
    for start in range(1, len(parts)):
        unit = _BY_SUFFIX.get("_".join(parts[start:]))
        if unit is not None:
            return unit
    return None


@functools.lru_cache(maxsize=None)
def conversion_factor(from_unit: str, to_unit: str) -> float:
    """Factor f with value_in_to_unit = f * value_in_from_unit; raises :class:`UnitError`."""
    if from_unit == to_unit or {from_unit, to_unit} <= {"", "1"}:
        return 1.0
    source, target = dimension(from_unit), dimension(to_unit)
    if source != target:
        raise UnitError(f"cannot convert '{from_unit}' ({source}) to '{to_unit}' ({target}); accepted: a unit "
                        f"of {target} ({', '.join(alike(to_unit))})")
    return _units(from_unit or "1")[0] / _units(to_unit or "1")[0]
