"""Restrictions simulated by the dynamic model on a real trip's well and string: the loads a
ledge (F-7's tubing, 10 s log), a key seat and a gel (F-9's drill pipe and junk mill, 3 s log)
give, and the diagnosis scored on them on one trip."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hookload.field.diagnosis_dynamics import Simulated, zone
from hookload.field.diagnosis_injections import Restriction, random_restrictions, score
from hookload.field.diagnosis_injections import signature as drawn
from hookload.field.forecast import one_pull_ahead, prepare
from hookload.field.pulls import find_pulls
from hookload.field.replay import simulate_pull
from hookload.field.trip import load_trip

TRIPS = Path(__file__).resolve().parents[1] / "scenarios" / "trips"
SIZE_N = 100e3


def _forecast(name: str):
    trip = load_trip(TRIPS / f"{name}.toml")
    pulls, slips = find_pulls(trip)
    return trip, one_pull_ahead(prepare(trip, pulls, slips), [])


@pytest.fixture(scope="module")
def f9():
    return _forecast("F-9")


def _depth_the_pipe_passes(trip, forecasts) -> float:
    """A hole depth that drill-pipe tool joints pass in the first strokes: half the bit's depth
    at the first stroke."""
    return 0.5 * forecasts[0].pull.bit_depth_start_m


def test_a_simulated_ledge_holds_each_connection_that_meets_it():
    """A ledge of 100 kN simulated with the dynamic model on F-7 adds about its size where a
    coupling is inside it (its peak over a stroke 0.98-1.13 x its size, median 1.04: the string's
    stretch and release around it), in the strokes the drawn ledge names, mostly on two samples or
    more; the limits are a few times those spreads, and a zone without force adds nothing."""
    trip, forecasts = _forecast("F-7")
    ledge = Restriction("ledge", SIZE_N, 2, _depth_the_pipe_passes(trip, forecasts))
    simulated, sketched = Simulated()(trip, forecasts, ledge), drawn(trip, forecasts, ledge)
    assert simulated and set(simulated) == set(sketched)
    peaks = np.array([added.max() for added in simulated.values()]) / SIZE_N
    spans = np.array([np.sum(added >= 0.5 * SIZE_N) for added in simulated.values()])
    print(f"peaks / size {np.round(peaks, 2)}, samples at half or more {spans}")
    assert 0.9 <= np.median(peaks) <= 1.2 and peaks.max() <= 1.3
    assert np.mean(spans >= 2) >= 0.6
    nothing = Simulated()(trip, forecasts, Restriction("ledge", 0.0, 2, ledge.depth_m))
    assert all(np.abs(added).max() == 0.0 for added in nothing.values())


def test_a_key_seat_lets_the_smaller_ods_pass(f9):
    """The key seat's zone catches only the joints of the string's largest body OD (the mill):
    on a stroke whose drill-pipe joints pass the depth, the key seat's zone adds nothing and the
    ledge's zone there its size (the check fails if the zone caught every joint)."""
    trip, forecasts = f9
    depth = _depth_the_pipe_passes(trip, forecasts)
    ledge = Restriction("ledge", SIZE_N, 2, depth)
    index = sorted(drawn(trip, forecasts, ledge))[0]
    forecast = forecasts[index]
    seat = Restriction("key_seat", SIZE_N, 2, depth)
    clean = simulate_pull(trip, forecast.pull)
    caught = {r.kind: simulate_pull(trip, forecast.pull, restrictions=zone(trip, forecast, r, SIZE_N)) - clean
              for r in (ledge, seat)}
    assert caught["ledge"].max() >= 0.8 * SIZE_N
    assert np.abs(caught["key_seat"]).max() < 1e3


def test_a_gel_breakout_lasts_less_than_a_sample_and_the_score_says_how_many_span_two(f9):
    """Sticking simulated as static friction on the whole string (no kinetic part) holds the
    string only until the pull breaks it: on the 3 s log it stays below half its size at every
    sample.  Scored on simulated loads, each ledge injection spans two samples or more and is
    named a ledge or left undecided, never another kind; the log as it is has no diagnosis."""
    trip, forecasts = f9
    simulated = Simulated()
    gel, = random_restrictions(trip, forecasts, "sticking", 1, 3)
    assert max(np.abs(a).max() for a in simulated(trip, forecasts, gel).values()) < 0.5 * SIZE_N
    assert simulated.span(gel) == 0
    scored = score(trip, forecasts, ("ledge",), count=2, seed=4, signature_of=simulated)
    print([(o.restriction.depth_m, simulated.span(o.restriction), o.named) for o in scored.outcomes])
    assert len(scored.outcomes) == 2 and all(simulated.span(o.restriction) >= 2 for o in scored.outcomes)
    assert all(o.named in ("ledge", "undecided") for o in scored.outcomes)
    assert scored.false_strokes == 0


def test_a_simulated_cuttings_bed_builds_its_drag_with_the_travel():
    """A cuttings bed simulated as a bottom zone ahead of F-4's lowest tubing joint: on each of its
    strokes the added load rises along the travel (its rank correlation with the samples' order
    0.96-1.00 measured, the string's stick-slip setting it back by up to 13 kN a sample) to 1.20-1.25
    times its size (the fast line's sheave gain), where the drawn bed rises to its size at the
    stroke's end."""
    trip, forecasts = _forecast("F-4")
    bed, = random_restrictions(trip, forecasts, "cuttings_bed", 1, 7)
    for index, added in Simulated()(trip, forecasts, bed).items():
        ranks = np.argsort(np.argsort(added))
        rising = float(np.corrcoef(ranks, np.arange(added.size))[0, 1])
        print(f"stroke {forecasts[index].pull.number}: {np.round(added / 1e3).astype(int)} kN, rank correlation "
              f"{rising:.2f}")
        assert rising >= 0.8
        assert added[0] < 0.5 * SIZE_N and 0.8 * SIZE_N <= added.max() <= 1.5 * SIZE_N


def test_the_string_simulated_has_its_connections_where_the_tally_has_them():
    """model.tally_sections puts every element top of a section on a connection of the tally
    (diagnosis.string_elements, counted from the section's bottom up), its length kept; the
    forecasts' string_sections spreads the part of a joint left over through the section, so that
    F-9_tubing's tubing at 331 m has elements of 11.34 m against 11.5 m joints."""
    from hookload.field.diagnosis import string_elements
    from hookload.field.model import string_sections, tally_sections

    for name, depth in (("F-9_tubing", 331.0), ("F-4_stands", 2574.0), ("F-4", 2400.0), ("F-9", 190.0)):
        trip = load_trip(TRIPS / f"{name}.toml")
        spread, tallied = string_sections(trip, depth), tally_sections(trip, depth)
        assert sum(s.length for s in tallied) == pytest.approx(sum(s.length for s in spread), abs=1e-9)
        tops = []   # every element boundary's height above the bit (m), from the top of the lowest element up
        height = 0.0
        for section in reversed(tallied):
            for _ in range(section.element_count):
                height += section.length / section.element_count
                tops.append(height)
        connections = [e.offset_m for e in string_elements(trip) if "connection" in e.name and e.offset_m < tops[-1]]
        gaps = np.array([min(abs(c - t) for t in tops) for c in connections])
        joints = min(s.joint_length_m for s in trip.string if s.connection is not None)
        # on an element top, all but each section's topmost, which the part of a joint merged into it leaves
        # within half a joint of one
        assert np.sum(gaps > 1e-6) <= len(trip.string) and gaps.max() < 0.5 * joints, name
    spread = string_sections(load_trip(TRIPS / "F-9_tubing.toml"), 331.0)[0]
    assert spread.length / spread.element_count == pytest.approx(11.345, abs=1e-3)


def test_a_tight_hole_is_judged_worse_at_each_stroke_not_at_each_connection(f9):
    """F-9 pulls stands of three joints through a simulated tight hole at 36.2 m whose force grows
    by half its size at each stroke: its strokes catch one to four connections each, the catches in
    time order rising with rank correlation 0.82, below that of the median catch of each stroke (1.00,
    the strokes in their order: read per connection, the catches of one stroke scatter about the
    stroke's level), which rises with the strokes, a tight hole."""
    from hookload.field.diagnosis import _spearman, catches_of, diagnose
    from hookload.field.diagnosis_injections import _matching, with_load

    trip, forecasts = f9
    restriction = Restriction("tight_hole", SIZE_N, 3, 36.16057710537983)
    added = Simulated()(trip, forecasts, restriction)
    judged = [with_load(trip, f, added[i]) if i in added else f for i, f in enumerate(forecasts)]
    caught = [catches_of(trip, judged, index) for index in range(len(judged))]
    found = _matching(diagnose(trip, judged, catches=caught), set(added))
    sizes = np.array([c.size_N for c in found.catches])
    strokes = sorted({c.stroke for c in found.catches})
    assert len(found.catches) > len(strokes) >= 3
    passes = np.array([np.median([c.size_N for c in found.catches if c.stroke == stroke]) for stroke in strokes])
    in_time = _spearman(np.arange(sizes.size, dtype=float), sizes)
    per_stroke = _spearman(np.arange(passes.size, dtype=float), passes)
    print(f"rank correlation in time {in_time:.2f}, of the strokes' medians {per_stroke:.2f}")
    assert in_time < per_stroke
    assert found.kind == "tight_hole", found.evidence
