"""Units are read from the Energistics symbols that WITSML files carry, defined once: a unit
built of them converts with the dictionary's exact factors, any other is refused naming it."""
from __future__ import annotations

import math

import pytest

from hookload.scenarios.units import SYMBOLS, UnitError, conversion_factor, dimension

# The factors to SI of the table the project read units with before, for the units it names:
# the conversions, and so the traces and reports made with them, are unchanged bit for bit.
EARLIER = {
    "N": 1.0, "kN": 1e3, "daN": 10.0, "kgf": 9.80665, "kkgf": 9806.65, "lbf": 4.4482216152605,
    "klbf": 4448.2216152605, "m": 1.0, "cm": 0.01, "mm": 1e-3, "ft": 0.3048, "in": 0.0254, "s": 1.0,
    "ms": 1e-3, "min": 60.0, "m/s": 1.0, "mm/s": 1e-3, "m/s2": 1.0, "m3/s": 1.0, "L/min": 1e-3 / 60.0,
    "Lpm": 1e-3 / 60.0, "Pa": 1.0, "kPa": 1e3, "bar": 1e5, "kg": 1.0, "kg/m": 1.0, "rad": 1.0,
    "deg": math.pi / 180.0,
}
SI = {"force": "N", "length": "m", "time": "s", "velocity": "m/s", "acceleration": "m/s2", "flow rate": "m3/s",
      "pressure": "Pa", "mass": "kg", "mass per length": "kg/m", "plane angle": "rad"}


@pytest.mark.parametrize("unit", sorted(EARLIER))
def test_the_units_the_project_names_convert_as_before_bit_for_bit(unit):
    assert conversion_factor(unit, SI[dimension(unit)]) == EARLIER[unit]


@pytest.mark.parametrize("unit, to, factor", [
    ("gal[US]/min", "m3/s", 3.785411784e-3 / 60), ("psi", "Pa", 4.4482216152605 / 6.4516e-4),
    ("kN.m", "J", 1e3), ("kg/m3", "g/L", 1.0), ("gon", "dega", 0.9), ("c/s", "rpm", 60.0),
    ("%", "Euc", 0.01), ("MPa", "bar", 10.0), ("ft/h", "m/s", 0.3048 / 3600), ("bbl/d", "m3/s", 0.158987294928 / 86400),
    ("mPa.s", "Pa.s", 1e-3), ("1/s", "Hz", 1.0), ("ft[US]", "m", 1200 / 3937), ("lbm/gal[US]", "kg/m3", 0.45359237 / 3.785411784e-3),
])
def test_an_energistics_unit_converts_with_the_dictionarys_factor(unit, to, factor):
    assert conversion_factor(unit, to) == pytest.approx(factor, rel=1e-9)


@pytest.mark.parametrize("unit, to, said", [
    ("dega", "Euc", "'dega' (plane angle) to 'Euc' (dimensionless)"),
    ("ohm.m", "m", "'ohm.m' ("), ("kN", "m", "accepted: a unit of length (m, cm, mm, ft, in)"),
    ("klb", "N", "'klb' is not a known unit"), ("m//s", "m/s", "'m//s' is not a known unit"),
    ("m-s", "m", "'m-s' is not a known unit"),
])
def test_any_other_unit_is_refused_by_name(unit, to, said):
    with pytest.raises(UnitError) as caught:
        conversion_factor(unit, to)
    assert said in str(caught.value)


def test_every_unit_the_project_names_is_known():
    assert all(dimension(unit) for unit in SYMBOLS)
