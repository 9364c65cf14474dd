"""Restrictions simulated by the dynamic model on a real trip's well and string: the ground truth
the diagnosis is measured on, made with the project's own physics rather than drawn.

Each stroke that meets the restriction is replayed twice with the dynamic model (the FMU's
``HookLoadModel`` driven by the logged block position, :func:`replay.simulate_pull`, at the
stroke's fitted friction, the string's elements with their tops on the connections of the tally,
:func:`model.tally_sections`), once clean and once with the restriction as a zone of the model's
``restrictions`` parameter, and the difference at the stroke's moving samples is what the log
gets added (:func:`diagnosis_injections.outcome` judges it as it judges the drawn signatures of
:func:`diagnosis_injections.signature`, which pick the same strokes):

- *ledge*: a zone of part ``joints`` ending at hole depth D (starting there while lowering), as
  long as the string travels over ``span`` log samples at the block's speed mid-stroke but at
  most half the string's connection spacing (:func:`diagnosis_injections.held_length_m`: one
  connection held at a time, as a ledge holds them; a longer zone always holds one), resisting each
  connection inside it (the string's top faces: tool joints, couplings, section shoulders) by
  ``size_N`` (static and kinetic: a Coulomb resistance, thesis 2.4); pulling and lowering;
- *key seat*: the same, pulling only, catching only the joints of the string's largest body OD
  (the model's elements carry their body OD: the largest connections sit on them);
- *tight hole*: as a ledge, the zone's force growing by half of ``size_N`` at each stroke that
  meets it after the first (a formation closing in);
- *cuttings bed*: on each of its strokes zones of part ``bottom`` ahead of the string's lowest
  element (above it pulling, below it lowering), one every element length along the stroke's
  travel, sharing ``size_N``: the element ploughs into one after the other, its drag growing
  with the share of its length inside each, to ``size_N`` over the stroke (as the drawn
  signature grows to the stroke's end);
- *sticking*: a zone of part ``all`` over the whole string, static force ``size_N`` g(rest) /
  g(median rest) (:func:`diagnosis_injections.gel_factors`), kinetic none: a gel that holds
  the string until the pull breaks it, then lets go (its breakout lasts as long as the string's
  stretch takes, well under one 10 s sample).
"""
from __future__ import annotations

import numpy as np

from .calibration import applied
from .diagnosis_injections import Restriction, connection_spacing_m, cruise_speed, gel_factors, held_length_m
from .diagnosis_injections import signature as drawn_signature
from .forecast import PullForecast
from .model import tally_sections
from .pulls import UP
from .replay import simulate_pull
from .trip import Trip


def _lowest_element_m(trip: Trip, bit_depth_m: float) -> float:
    """The length (m) of the model's lowest element with the bit at ``bit_depth_m``: the bottom
    section's length over its elements (:func:`model.tally_sections`, the string simulated)."""
    lowest = tally_sections(trip, bit_depth_m)[-1]
    return lowest.length / lowest.element_count


def zone(trip: Trip, forecast: PullForecast, restriction: Restriction, stroke_size_N: float,
         rest_factor: float = 1.0) -> str:
    """The ``restrictions`` row (model parameter text) of ``restriction`` for the stroke of
    ``forecast`` (module description), the fixed kinds' force ``stroke_size_N``."""
    pull = forecast.pull
    if restriction.kind == "sticking":
        return f"0, {trip.deepest_bit_depth + 100.0!r}, {restriction.size_N * rest_factor!r}, 0, all"
    if restriction.kind == "cuttings_bed":
        lowest = _lowest_element_m(trip, pull.bit_depth_start_m)
        steps = max(1, round(pull.length_m / lowest))
        ahead, share = pull.length_m + lowest + 1.0, restriction.size_N / steps
        rows = []
        for step in range(steps):   # each a step of the bed further on: the drag builds over the whole stroke
            start = (pull.bit_depth_start_m - lowest - step * lowest - ahead if pull.direction == UP
                     else pull.bit_depth_start_m + step * lowest)
            rows.append(f"{start!r}, {ahead!r}, {share!r}, {share!r}, bottom")
        return "; ".join(rows)
    length = max(held_length_m(trip, cruise_speed(trip, forecast), restriction.span, connection_spacing_m(trip)), 0.1)
    start = restriction.depth_m - length if pull.direction == UP else restriction.depth_m
    smallest = max(s.od_m for s in trip.string) if restriction.kind == "key_seat" else 0.0
    return f"{start!r}, {length!r}, {stroke_size_N!r}, {stroke_size_N!r}, joints, {smallest!r}"


def signature(trip: Trip, forecasts: list[PullForecast], restriction: Restriction,
              clean: dict[int, np.ndarray] | None = None) -> dict[int, np.ndarray]:
    """The load the restriction adds at each stroke's moving samples (N, forecast position ->
    array over them; positive: more load on the hook), simulated; the strokes are those the
    drawn signature names.  ``clean``: each stroke's clean replay at its moving samples, kept
    between calls (filled as needed)."""
    drawn = drawn_signature(trip, forecasts, restriction)
    clean = {} if clean is None else clean
    met_by = sorted(drawn)
    gels = gel_factors(trip, forecasts, met_by) if restriction.kind == "sticking" else [1.0] * len(met_by)
    added = {}
    for met, (index, gel) in enumerate(zip(met_by, gels)):
        forecast = forecasts[index]
        fitted = applied(trip, forecast.fit.as_dict())
        moving = forecast.compared.moving - forecast.pull.start
        joints = tally_sections(fitted, forecast.pull.bit_depth_start_m)   # the connections where the tally has them
        if index not in clean:
            clean[index] = simulate_pull(fitted, forecast.pull, sections=joints)[moving]
        size = restriction.size_N * (1.0 + 0.5 * met if restriction.kind == "tight_hole" else 1.0)
        text = zone(trip, forecast, restriction, size, gel)
        added[index] = simulate_pull(fitted, forecast.pull, restrictions=text, sections=joints)[moving] - clean[index]
    return added


class Simulated:
    """:func:`signature` as :func:`diagnosis_injections.outcome` takes it (``signature_of``) for
    the forecasts of one trip, each stroke's clean replay kept for the next restriction and each
    restriction's load kept for :meth:`span`."""

    def __init__(self):
        self.clean: dict[int, np.ndarray] = {}
        self.loads: dict[Restriction, dict[int, np.ndarray]] = {}

    def __call__(self, trip: Trip, forecasts: list[PullForecast], restriction: Restriction) -> dict[int, np.ndarray]:
        if restriction not in self.loads:
            self.loads[restriction] = signature(trip, forecasts, restriction, self.clean)
        return self.loads[restriction]

    def span(self, restriction: Restriction) -> int:
        """The most consecutive moving samples of one stroke at which the simulated load stood at
        half the restriction's size or more (0 before it was simulated): how many log samples the
        anomaly spans, as the targets count them."""
        longest = 0
        for added in self.loads.get(restriction, {}).values():
            run = 0
            for high in np.abs(added) >= 0.5 * restriction.size_N:
                run = run + 1 if high else 0
                longest = max(longest, run)
        return longest

