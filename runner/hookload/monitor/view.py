"""The monitor's numbers as a person reads them on its page: the set-up values by name with their
units, and the fitted factors beside the range the literature gives them."""
from __future__ import annotations

import math

SETTING_WORDS = {
    "pulls.out_of_slips_above_kN": ("out-of-slips level (the hook load above which the string hangs on the hook)",
                                    "kN", 1),
    "rig.sheave_efficiency": ("sheave efficiency (read off the descending empty block)", "", 4),
    "rig.travelling_equipment_weight_kN": ("travelling equipment (the empty block read at rest in the slips)", "kN", 1),
}
"""A ``--set`` key of the set-up -> (what it is, its unit, the decimals it is shown with)."""

PLAUSIBLE_RANGES = {
    "cased_hole": (0.10, 0.40, "steel in cased hole in water-based fluid (Johancsik, Friesen & Dawson 1984, "
                               "SPE-11380)"),
}
"""A fitted factor -> (lowest, highest, for what and the source) of the values the literature
gives it: the sliding friction factors back-calculated from field torque and drag."""

FACTOR_WORDS = {"cased_hole": "friction factor in cased hole", "open_hole": "friction factor in open hole",
                "bha_linear_mass": "bottom-hole assembly's mass per metre (kg/m)",
                "section_linear_mass": "weighed section's mass per metre (kg/m)",
                "fluid_density": "hole fluid's density (kg/m3)"}


def readable_setting(item: str) -> dict:
    """One ``KEY=VALUE`` override of the set-up as ``{"name", "value", "key"}``: the name and the
    value with its unit for a key of :data:`SETTING_WORDS`, the key and its text otherwise."""
    key, _, text = item.partition("=")
    if key in SETTING_WORDS:
        name, unit, digits = SETTING_WORDS[key]
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if math.isfinite(value):
            return {"key": key, "name": name, "value": f"{value:.{digits}f} {unit}".strip()}
    return {"key": key, "name": key, "value": text}


def fitted_factors(fitted: dict[str, float], errors: dict[str, float]) -> list[dict]:
    """The fitted factors with their standard errors, names in words, and where a range is known
    (:data:`PLAUSIBLE_RANGES`) that range and whether the value falls inside it."""
    rows = []
    for name, value in fitted.items():
        row = {"name": name, "words": FACTOR_WORDS.get(name, name), "value": value, "standard_error": errors.get(name)}
        if name in PLAUSIBLE_RANGES:
            low, high, source = PLAUSIBLE_RANGES[name]
            row.update(range=[low, high], range_source=source, inside=bool(low <= value <= high))
        rows.append(row)
    return rows
