"""Restrictions of each kind injected into a real trip's log, and the diagnosis scored on them.

The logs hold no recorded restriction, so the ground truth is made: each kind's load signature,
built from the string's tally (:func:`diagnosis.string_elements`: where its diameter changes
are) and the well (its trajectory), is added to the log's hook load at the strokes' moving
samples (taken from it on a lowering stroke, a set-down), and the strokes' forecasts (made on the
log as it is, so the fit and the band before each stroke are unchanged, as
:mod:`injections` does for the overpull flags) judge it:

- *ledge*: at hole depth D, ``size_N`` over ``span`` samples from the sample at which each
  element able to catch (:class:`diagnosis.Element`) reaches D, pulling and lowering (where two
  catches overlap, the larger: one element is held at a time), but over no more samples than the
  string travels half its connection spacing in at the stroke's speed (:func:`held_samples`): a
  restriction that held an element longer would hold the next one too, a tight section rather
  than a ledge, and on a 10 s log a ledge met at speed spans one sample;
- *key seat*: the same in a dogleg, pulling only, caught only by the elements whose OD is the
  string's largest connection or section OD;
- *tight hole*: as a ledge, its size growing by half of ``size_N`` at each catch (a formation
  closing in);
- *cuttings bed*: on ``strokes`` consecutive strokes from ``first``, drag rising in proportion
  to the travel from 0 to ``size_N`` at the stroke's end;
- *sticking*: on ``strokes`` consecutive strokes from ``first``, ``size_N`` times
  g(rest) / g(median rest) over the first ``span`` moving samples, g(t) = 1 - exp(-t / T_gel) the
  rise of a fluid's gel strength with rest time (T_gel = :data:`GEL_TIME_S`, of the order of the
  10 min of API RP 13B-1's gel reading).

Each is scored as the benchmark and the test do (:func:`score`): the kind named (undecided
counts as wrong), the hole-depth error of the candidate nearest the truth, the number of strokes
that met the restriction before its kind was first named right, and the false diagnoses on the
log as it is.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .diagnosis import DEVIATED_DEG, FIXED_KINDS, KINDS, UNDECIDED, Diagnosis, deviated_below, \
    diagnose, dogleg_severity, key_seat_possible, rest_before, stroke_catches, string_elements, DOGLEG_DEG_PER_30M
from .forecast import FIRST_SCORED_PULL, PullForecast, judged_on
from .pulls import UP, bit_depths_along, block_velocity, travel_along
from .trip import Trip
from .wellbore import section_at

GEL_TIME_S = 600.0     # s, the gel strength's rise time (assumption of the order of API RP 13B-1's 10 min gel)
DRAG_STROKES = 4       # strokes a cuttings bed or sticking lasts when injected
SIZES_N = (100e3,)     # the targets' size
SPANS = (2, 3)         # log samples a catch covers


class InjectionError(ValueError):
    """A restriction that cannot be injected as asked (a depth outside the strokes, a kind the
    trip's well or string cannot have)."""


@dataclass(frozen=True)
class Restriction:
    """A restriction to inject: its kind, hole depth (m MD; the fixed kinds), size (N), span
    (samples), and for the cuttings bed and sticking the first stroke (forecast position) and how
    many strokes."""

    kind: str
    size_N: float
    span: int = 2
    depth_m: float = math.nan
    first: int = 0
    strokes: int = DRAG_STROKES


def connection_spacing_m(trip: Trip) -> float:
    """The median distance (m) between consecutive diameter changes of the string that can catch
    (:func:`diagnosis.string_elements`): its joint length where joints of one length repeat."""
    offsets = np.unique([e.offset_m for e in string_elements(trip)])
    spacing = np.diff(offsets)
    return float(np.median(spacing)) if spacing.size else math.inf


def cruise_speed(trip: Trip, forecast: PullForecast) -> float:
    """The block's speed (m/s) over the stroke's moving samples, their median: the speed at which
    the string passes a restriction (the stroke's mean speed counts its starting and stopping)."""
    moving = forecast.compared.moving
    return float(np.median(np.abs(block_velocity(trip)[moving]))) if moving.size else forecast.pull.speed_m_per_s


def held_length_m(trip: Trip, speed_m_per_s: float, span: int, spacing_m: float) -> float:
    """How far (m) a restriction fixed in the hole holds each element that meets it: the travel
    of ``span`` log samples at the stroke's cruise speed ``speed_m_per_s`` (:func:`cruise_speed`),
    at most half the string's connection spacing ``spacing_m`` (:func:`connection_spacing_m`; one
    element held at a time: one that held it longer would hold the next one too)."""
    return min(span * trip.log_interval_s * speed_m_per_s, 0.5 * spacing_m)


def held_samples(trip: Trip, forecast: PullForecast, span: int, spacing_m: float) -> int:
    """:func:`held_length_m` in log samples at the stroke's cruise speed (at least one)."""
    speed = cruise_speed(trip, forecast)
    per_sample = trip.log_interval_s * speed
    return max(1, round(held_length_m(trip, speed, span, spacing_m) / per_sample)) if per_sample > 0 else span


def _catching(trip: Trip, restriction: Restriction, direction: int):
    elements = [e for e in string_elements(trip) if direction in e.catches]
    if restriction.kind == "key_seat":
        if direction != UP:
            return []
        largest = max(e.od_m for e in elements if e.name != "bit")
        elements = [e for e in elements if e.od_m >= largest]
    return elements


def signature(trip: Trip, forecasts: list[PullForecast], restriction: Restriction) -> dict[int, np.ndarray]:
    """The load added to each stroke's moving samples (N, forecast position -> array over its
    moving samples; positive: more load on the hook)."""
    if restriction.kind not in KINDS:
        raise InjectionError(f"kind {restriction.kind!r}: accepted: {', '.join(KINDS)}")
    added: dict[int, np.ndarray] = {}
    caught = 0
    if restriction.kind in FIXED_KINDS:
        spacing = connection_spacing_m(trip)
        offsets = {direction: np.array([e.offset_m for e in _catching(trip, restriction, direction)])
                   for direction in {f.pull.direction for f in forecasts}}
        for index, forecast in enumerate(forecasts):
            moving = forecast.compared.moving
            delta = np.zeros(moving.size)
            direction = forecast.pull.direction
            # each catching element's hole depth at the moving samples (elements x samples): it meets
            # the restriction at the first sample it has reached it, if it had not before the stroke
            along = bit_depths_along(trip, forecast.pull, moving)
            reached = direction * (restriction.depth_m - (along[None, :] - offsets[direction][:, None])) >= 0.0
            before = forecast.pull.bit_depth_start_m - offsets[direction]
            met = reached.any(axis=1) & (direction * (restriction.depth_m - before) < 0.0)
            meetings = np.argmax(reached, axis=1)[met].tolist() if moving.size else []
            held = held_samples(trip, forecast, restriction.span, spacing) if meetings else 0
            for first in sorted(meetings):   # in the order the elements meet it
                size = restriction.size_N * (1.0 + 0.5 * caught if restriction.kind == "tight_hole" else 1.0)
                span = slice(first, first + held)
                delta[span] = np.maximum(delta[span], size)   # one element held at a time
                caught += 1
            if delta.any():
                added[index] = direction * delta
        return added
    chosen = range(restriction.first, min(restriction.first + restriction.strokes, len(forecasts)))
    for index, gel in zip(chosen, gel_factors(trip, forecasts, chosen)):
        forecast = forecasts[index]
        moving, direction = forecast.compared.moving, forecast.pull.direction
        delta = np.zeros(moving.size)
        if restriction.kind == "cuttings_bed":
            travel = travel_along(trip, forecast.pull, moving)
            delta = restriction.size_N * np.clip(travel / max(float(travel.max()), 1e-9), 0.0, 1.0)
        else:
            delta[:restriction.span] = restriction.size_N * gel
        added[index] = direction * delta
    return added


def gel_factors(trip: Trip, forecasts: list[PullForecast], indices) -> list[float]:
    """g(rest) / g(median rest) of each stroke of ``indices`` (forecast positions), g(t) = 1 -
    exp(-t / GEL_TIME_S) the rise of a gel's strength with the rest before the stroke: how much of
    a sticking restriction's size each stroke's breakout carries."""
    rests = [rest_before(trip, forecasts, i) for i in indices]
    reference = 1.0 - math.exp(-float(np.median(rests)) / GEL_TIME_S) if rests else 1.0
    return [(1.0 - math.exp(-rest / GEL_TIME_S)) / reference for rest in rests]


def with_load(trip: Trip, forecast: PullForecast, delta: np.ndarray) -> PullForecast:
    """The forecast of a stroke judged on its log with ``delta`` (N) added at its moving samples
    (and so at its steady samples among them), judged by the flag with the scatters from before the
    stroke (:func:`forecast.judged_on`)."""
    c = forecast.compared
    moving = c.measured_moving + delta
    steady = c.measured_steady + delta[np.searchsorted(c.moving, c.steady)] if c.steady.size and \
        np.isin(c.steady, c.moving).all() else c.measured_steady
    judged = judged_on(trip, forecast, steady)
    return replace(judged, compared=replace(judged.compared, measured_moving=moving))


def injected(trip: Trip, forecasts: list[PullForecast], restriction: Restriction) -> list[PullForecast]:
    """The forecasts judged on the log with ``restriction`` added."""
    added = signature(trip, forecasts, restriction)
    return [with_load(trip, f, added[i]) if i in added else f for i, f in enumerate(forecasts)]


def fixed_depths(trip: Trip, forecasts: list[PullForecast], kind: str) -> tuple[float, float]:
    """The range of hole depths (m MD) that the catching elements cross in the scored strokes."""
    bit = trip.log.channels["bit_depth"]
    scored = forecasts[FIRST_SCORED_PULL - 1:] or forecasts
    low = min(float(np.nanmin(bit[f.compared.moving])) for f in scored if f.compared.moving.size)
    high = max(float(np.nanmax(bit[f.compared.moving])) for f in scored if f.compared.moving.size)
    offsets = [e.offset_m for e in string_elements(trip) if e.name != "bit"]
    return max(1.0, low - max(offsets, default=0.0)), high


def random_restrictions(trip: Trip, forecasts: list[PullForecast], kind: str, count: int, seed: int,
                        size_N: float = SIZES_N[0]) -> list[Restriction]:
    """``count`` restrictions of ``kind`` at random depths (fixed kinds: where the scored strokes'
    catching elements pass; a key seat only in open hole where the dogleg reaches
    DOGLEG_DEG_PER_30M, on a trip that pulls) or strokes (from the FIRST_SCORED_PULL-th), spans
    from SPANS (numpy's PCG64 with ``seed``); none where the trip cannot have the kind (a key seat
    without a dogleg of open hole, a cuttings bed without a deviated zone)."""
    generator = np.random.default_rng(seed)
    found = []
    first = min(FIRST_SCORED_PULL - 1, max(len(forecasts) - DRAG_STROKES, 0))
    if kind in FIXED_KINDS:
        low, high = fixed_depths(trip, forecasts, kind)
        if kind == "key_seat":
            if not any(f.pull.direction == UP for f in forecasts):
                return []
            md = trip.trajectory.md_m
            steep = [d for d in md[(md >= low) & (md <= high)] if key_seat_possible(trip, d)]
            if not steep:
                return []
        for _ in range(count):
            depth = float(generator.choice(steep) - generator.uniform(0.0, 5.0)) if kind == "key_seat" \
                else float(generator.uniform(low, high))
            found.append(Restriction(kind, size_N, int(generator.choice(SPANS)), depth))
        return found
    if kind == "cuttings_bed" and not deviated_below(trip, trip.deepest_bit_depth):
        return []
    for _ in range(count):
        start = int(generator.integers(first, max(first + 1, len(forecasts) - DRAG_STROKES + 1)))
        found.append(Restriction(kind, size_N, int(generator.choice(SPANS)), first=start))
    return found


@dataclass(frozen=True)
class Outcome:
    """One injected restriction diagnosed: the kind named at the end, the hole-depth error (m) of
    the candidate nearest the truth and how many candidates were left, the strokes that met it
    before its kind was first named right and, for the kinds fixed in the hole, before a
    diagnosis of two catches or more first said "fixed in the hole" (None: never), and how many
    strokes met it."""

    restriction: Restriction
    named: str
    depth_error_m: float
    candidates: int
    strokes_to_right: int | None
    strokes_to_fixed: int | None = None
    strokes_met: int = 0


def _matching(diagnoses: list[Diagnosis], met: set[int]) -> Diagnosis | None:
    touching = [d for d in diagnoses if met & {c.index for c in d.catches}]
    return max(touching, key=lambda d: len(met & {c.index for c in d.catches}), default=None)


def outcome(trip: Trip, forecasts: list[PullForecast], restriction: Restriction, signature_of=None) -> Outcome:
    """The diagnosis of the trip's strokes with ``restriction`` injected (see :class:`Outcome`):
    its load as ``signature_of(trip, forecasts, restriction)`` gives it (default :func:`signature`,
    drawn; :func:`diagnosis_dynamics.signature`, simulated)."""
    added = (signature_of or signature)(trip, forecasts, restriction)
    judged = [with_load(trip, f, added[i]) if i in added else f for i, f in enumerate(forecasts)]
    met = sorted(added)
    caught = [stroke_catches(trip, judged, index) for index in range(len(judged))]
    final = _matching(diagnose(trip, judged, catches=caught), set(met))
    if final is None:
        return Outcome(restriction, UNDECIDED, math.nan, 0, None, strokes_met=len(met))
    error = min((abs(c.depth_m - restriction.depth_m) for c in final.candidates), default=math.nan)
    right = fixed = None
    wanted = final.kind == restriction.kind, restriction.kind in FIXED_KINDS
    for count, index in enumerate(met, start=1):
        if not any(wanted) or (right is not None or not wanted[0]) and (fixed is not None or not wanted[1]):
            break
        early = _matching(diagnose(trip, judged, index + 1, caught), set(met[:count]))
        if early is None:
            continue
        if right is None and wanted[0] and early.kind == restriction.kind:
            right = count
        if fixed is None and wanted[1] and early.pattern == "fixed in the hole" and len(early.catches) >= 2:
            fixed = count
    return Outcome(restriction, final.kind, error, len(final.candidates), right, fixed, len(met))


@dataclass(frozen=True)
class DiagnosisScore:
    """The diagnosis measured on one trip: the outcomes, and the diagnoses on the log as it is."""

    trip: str
    outcomes: list[Outcome]
    false_strokes: int
    strokes: int

    def confusion(self) -> dict[str, dict[str, int]]:
        table = {kind: {named: 0 for named in (*KINDS, UNDECIDED)} for kind in KINDS}
        for o in self.outcomes:
            table[o.restriction.kind][o.named] += 1
        return {kind: row for kind, row in table.items() if sum(row.values())}

    @property
    def right_percent(self) -> float:
        return 100.0 * float(np.mean([o.named == o.restriction.kind for o in self.outcomes])) \
            if self.outcomes else math.nan

    def depth_errors(self) -> np.ndarray:
        return np.array([o.depth_error_m for o in self.outcomes
                         if o.restriction.kind in FIXED_KINDS and math.isfinite(o.depth_error_m)])

    @property
    def false_per_100(self) -> float:
        return 100.0 * self.false_strokes / self.strokes if self.strokes else math.nan

    def fixed_by_second(self, met_twice: bool = True) -> tuple[float, int]:
        """The share (%) of the restrictions fixed in the hole said so by the second stroke that
        meets them, and how many it is of: with ``met_twice`` of those that two strokes or more
        meet (one met by a single stroke has no second to be told by), else of all."""
        fixed = [o for o in self.outcomes if o.restriction.kind in FIXED_KINDS and (o.strokes_met >= 2 or not met_twice)]
        told = [o.strokes_to_fixed is not None and o.strokes_to_fixed <= 2 for o in fixed]
        return (100.0 * float(np.mean(told)) if told else math.nan), len(fixed)


def false_diagnoses(trip: Trip, forecasts: list[PullForecast]) -> int:
    """Strokes of the log as it is that a diagnosis naming a kind rests on."""
    return len({c.index for d in diagnose(trip, forecasts) if d.kind != UNDECIDED for c in d.catches})


def score(trip: Trip, forecasts: list[PullForecast], kinds=KINDS, count: int = 10, seed: int = 1,
          signature_of=None) -> DiagnosisScore:
    """Each of ``kinds`` injected ``count`` times at random (see :func:`random_restrictions`), one
    at a time, its load as ``signature_of`` gives it (:func:`outcome`), and the log as it is (a kind
    the trip cannot have is left out)."""
    outcomes = []
    for number, kind in enumerate(kinds):
        for restriction in random_restrictions(trip, forecasts, kind, count, seed + 100 * number):
            outcomes.append(outcome(trip, forecasts, restriction, signature_of))
    return DiagnosisScore(trip.name, outcomes, false_diagnoses(trip, forecasts), len(forecasts))


def parse_restriction(text: str) -> tuple[Restriction, int | None]:
    """``KIND:KN@WHERE`` (e.g. ``ledge:100@2400``: KN kN where WHERE is a hole depth in m MD for a
    ledge, key seat or tight hole; ``sticking:100@p7``: from stroke 7 on, for :data:`DRAG_STROKES`
    strokes, for sticking and a cuttings bed) as a restriction and the stroke number it names
    (None for a depth); raises InjectionError naming what is accepted."""
    form = "accepted: KIND:KN@WHERE, e.g. ledge:100@2400 (m MD) or sticking:100@p7 (from stroke 7)"
    kind, _, rest = text.partition(":")
    size, _, where = rest.partition("@")
    if kind not in KINDS:
        raise InjectionError(f"{text!r}: no kind {kind!r}; accepted: {', '.join(KINDS)}")
    try:
        size_N = float(size) * 1e3
        stroke = int(where[1:]) if where.startswith("p") else None
        depth = float(where) if stroke is None else math.nan
    except ValueError:
        raise InjectionError(f"{text!r}: {form}") from None
    if not (0.0 < size_N <= MAX_SIZE_N and math.isfinite(size_N)):
        raise InjectionError(f"{text!r}: size {size} kN; accepted: more than 0 and at most {MAX_SIZE_N / 1e3:g} kN")
    if (kind in FIXED_KINDS) != (stroke is None):
        what = "a hole depth in m MD" if kind in FIXED_KINDS else "a stroke as pN"
        raise InjectionError(f"{text!r}: a {kind} is injected at {what}; {form}")
    return Restriction(kind, size_N, SPANS[0], depth), stroke


MAX_SIZE_N = 10e6   # N, as hookload forecast --inject: beyond it no stroke's load means anything


def check_restriction(trip: Trip, forecasts: list[PullForecast], restriction: Restriction,
                      stroke: int | None) -> Restriction:
    """The restriction placed in the trip (its first stroke's position for a stroke number),
    or InjectionError where the log or the well cannot hold it: a depth no catching element
    passes in a stroke, a stroke the log does not have, a key seat outside a dogleg, a cuttings
    bed where the hole is nowhere deviated."""
    numbers = [f.pull.number for f in forecasts]
    if stroke is not None:
        if stroke not in numbers:
            raise InjectionError(f"stroke {stroke}: the log's strokes are {numbers[0]} to {numbers[-1]}; accepted: "
                                 "one of them")
        if restriction.kind == "cuttings_bed" and not deviated_below(trip, trip.deepest_bit_depth):
            raise InjectionError(f"a cuttings bed: the hole is nowhere inclined above {DEVIATED_DEG:g} deg; "
                                 "accepted: a trip whose hole is deviated")
        return replace(restriction, first=numbers.index(stroke))
    if not signature(trip, forecasts, restriction):
        low, high = fixed_depths(trip, forecasts, restriction.kind)
        raise InjectionError(f"{restriction.depth_m:g} m: no element of the string able to catch meets that depth "
                             f"in a stroke; accepted: a depth the strokes pass, about {low:.0f}-{high:.0f} m MD")
    if restriction.kind == "key_seat" and not key_seat_possible(trip, restriction.depth_m):
        section = section_at(trip.hole, restriction.depth_m)
        raise InjectionError(f"{restriction.depth_m:g} m: a key seat there, in {section.kind} "
                             f"({section.top_md_m:g}-{section.bottom_md_m:g} m MD) with a dogleg of "
                             f"{dogleg_severity(trip, restriction.depth_m):.2f} deg/30 m; accepted: a depth in open "
                             f"hole with a dogleg of at least {DOGLEG_DEG_PER_30M:g} deg/30 m (a key seat is worn "
                             "into the formation)")
    return restriction
