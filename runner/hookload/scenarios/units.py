"""Units of recorded, reference and field signals: column-name suffixes, and conversion with pint.

A unit is written as the Energistics Unit of Measure Dictionary writes it, which is how WITSML
files give their ``uom``: atoms joined by ``.`` (times) and at most one ``/`` (everything after
it divides), each atom an SI prefix and a unit symbol with an optional integer power, e.g.
``kN``, ``m3/s``, ``kg/m3``, ``N.m``, ``gal[US]/min``; the project's own spellings (``Lpm``,
``gpm``, ``deg``, ``c/s``, ``1``) are aliases of those.  The atoms are defined once, below, with
the dictionary's exact factors to SI; pint does the parsing, the dimensions and the factors, so
that any unit built of these atoms converts to another of the same dimension and every other one
is refused naming it.  The plane angle is a dimension of its own, as in the dictionary (``A``):
an angle does not convert to a plain number.
"""
from __future__ import annotations

import functools
import re

DEFINITIONS = (
    # SI prefixes (Energistics allows them on the SI atoms).
    "giga- = 1e9 = G-", "mega- = 1e6 = M-", "kilo- = 1e3 = k-", "hecto- = 1e2 = h-", "deca- = 1e1 = da-",
    "deci- = 1e-1 = d-", "centi- = 1e-2 = c-", "milli- = 1e-3 = m-", "micro- = 1e-6 = u-", "nano- = 1e-9 = n-",
    # Base units; Euc is the dictionary's dimensionless unit, rad its plane angle.
    "metre = [length] = m", "kilogram = [mass] = kg", "second = [time] = s", "ampere = [current] = A",
    "kelvin = [temperature] = K", "mole = [substance] = mol", "candela = [luminosity] = cd",
    "radian = [angle] = rad", "euclid = [] = Euc = unitless",
    "pi = 3.1415926535897932384626433832795028841971693993751",
    # Derived SI units.
    "newton = kilogram * metre / second ** 2 = N", "pascal = newton / metre ** 2 = Pa",
    "joule = newton * metre = J", "watt = joule / second = W", "hertz = 1 / second = Hz",
    "volt = watt / ampere = V", "ohm = volt / ampere", "gram = 1e-3 * kilogram = g",
    # Atoms the dictionary defines by an exact factor to SI (its columns B / C).
    "percent = 0.01 * euclid = %", "litre = 1e-3 * metre ** 3 = L", "minute = 60 * second = min",
    "hour = 3600 * second = h", "day = 86400 * second = d", "tonne = 1e3 * kilogram = t",
    "foot = 0.3048 * metre = ft", "inch = 0.0254 * metre = in", "yard = 0.9144 * metre = yd",
    "mile = 1609.344 * metre = mi", "US_survey_foot = 1200 / 3937 * metre = ft_US",
    "pound_mass = 0.45359237 * kilogram = lbm", "pound_force = 4.4482216152605 * newton = lbf",
    "kilogram_force = 9.80665 * newton = kgf", "bar = 1e5 * pascal",
    "psi = 4.4482216152605 / 6.4516e-4 * pascal", "atmosphere = 101325 * pascal = atm",
    "US_gallon = 3.785411784e-3 * metre ** 3 = gal_US", "UK_gallon = 4.54609e-3 * metre ** 3 = gal_UK",
    "barrel = 0.158987294928 * metre ** 3 = bbl",
    "degree = pi / 180 * radian = dega", "gon = pi / 200 * radian", "revolution = 2 * pi * radian = rev",
    "revolution_per_minute = revolution / minute = rpm",
)
"""The unit atoms, once, in pint's definition syntax."""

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


@functools.cache
def _registry():
    """The pint registry of :data:`DEFINITIONS`, made on first use (pint is imported then)."""
    import pint

    registry = pint.UnitRegistry(None, on_redefinition="raise")
    for definition in DEFINITIONS:
        registry.define(definition)
    return registry


def _factor_text(text: str, symbol: str) -> str:
    """One side of a ``/`` as a pint expression: ``kg.m2`` -> ``kg * m ** 2``."""
    factors = []
    for part in text.split("."):
        if part == "1":
            factors.append("1")
            continue
        atom = _ATOM.match(part)
        if not atom:
            raise UnitError(f"'{symbol}' is not a known unit (no unit symbol {part!r})")
        name = atom["atom"] + (f"_{atom['qualifier']}" if atom["qualifier"] else "")
        factors.append(f"{name} ** {atom['power']}" if atom["power"] else name)
    return " * ".join(factors)


@functools.lru_cache(maxsize=None)
def _units(symbol: str):
    """The pint unit of an Energistics symbol (or an alias of one); raises :class:`UnitError`."""
    import pint

    written = ALIASES.get(symbol, symbol)
    numerator, slash, denominator = written.partition("/")
    if not numerator or (slash and (not denominator or "/" in denominator)):
        raise UnitError(f"'{symbol}' is not a known unit (accepted: atoms joined by '.' and at most one '/')")
    expression = _factor_text(numerator, symbol)
    if slash:
        expression = f"({expression}) / ({_factor_text(denominator, symbol)})"
    try:
        return _registry().parse_units(expression)
    except (pint.UndefinedUnitError, pint.DefinitionSyntaxError, ValueError, SyntaxError, TypeError):
        raise UnitError(f"'{symbol}' is not a known unit") from None


@functools.cache
def _names() -> dict:
    return {_units(unit).dimensionality: name for name, unit in QUANTITIES.items()}


def dimension(unit: str) -> str:
    """The name of a unit's dimension ('force', 'length', ...; pint's formula for one not in
    :data:`QUANTITIES`); raises :class:`UnitError` for a unit that is not known."""
    if unit == "":
        return "dimensionless"
    dimensionality = _units(unit).dimensionality
    return _names().get(dimensionality, str(dimensionality))


def alike(unit: str) -> list[str]:
    """The units of :data:`SYMBOLS` of the same dimension as ``unit``."""
    return [symbol for symbol in SYMBOLS if dimension(symbol) == dimension(unit)]


def is_known(unit: str) -> bool:
    """Whether ``unit`` is a unit of the atoms of :data:`DEFINITIONS`."""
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
    return float(_registry().Quantity(1.0, _units(from_unit or "1")).to(_units(to_unit or "1")).magnitude)
