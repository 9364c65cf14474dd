"""This project's steady pick-up and slack-off loads against the soft-string torque-and-drag
codes that can be installed from PyPI, on the same well, string, fluid and friction in one run:
pro-well-plan's ``torque_drag`` (with ``well_profile``) and ``welleng``, each the Johancsik et al.
(1984, SPE 11380-PA) sum from the bit up.

The case is scenarios/trips/F-4.toml's well (its survey), its 7 in tubing (one section, its
mass per metre, the steel density that gives it) and mud, the friction factors 0.15 in cased
hole and 0.30 in the open hole below 2630 m, no travelling equipment and ideal sheaves (the load
on the hook is the string's top tension), the bit at 2574 m.  The conventions that differ, and
how they are matched:

- the peers' elements are the intervals between survey stations: stations are added at most a
  joint (11.8 m) apart, inclination and azimuth linear between the given ones; ours are the
  joints, the survey between stations by minimum curvature;
- the peers take the normal force at the tension below an interval and its mean inclination;
  ours at the mean tension of the element, the inclination at its centre;
- the peers hang the string rigid; ours stretches (its elements move with the tension) and
  slides at a block speed (1 mm/s here, so that the mud's drag is negligible).

Printed: each code's pick-up and slack-off load (kN) and its difference from ours, the time of
one pick-up load at the bit depth (ours: the steady model built once, a new bit depth's string
made in C) and of a broomstick of 40 bit depths (2574 to 2085 m) pulling and lowering, and the
ratios ours / peer.

The peers are run by ``--peers-python`` (default: the environment variable
HOOKLOAD_PEERS_PYTHON), the Python of an environment they are installed in (their pins need not
suit this project's), with benchmarks/peers_worker.py; without it, or where a peer does not
import there, the script says so and prints this project's numbers alone.  For example:

    python3 -m venv /tmp/peers && /tmp/peers/bin/pip install torque-drag well-profile welleng
    python benchmarks/peers.py --peers-python /tmp/peers/bin/python

This is a benchmark, not a test: it prints numbers and asserts nothing.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
from dataclasses import replace
from pathlib import Path

import numpy as np

from hookload.field.model import steady_model
from hookload.field.trip import Friction, load_trip
from hookload_physics import drawworks
from timing import per_call

ROOT = Path(__file__).resolve().parents[1]
TRIP = ROOT / "scenarios" / "trips" / "F-4.toml"
WORKER = Path(__file__).resolve().parent / "peers_worker.py"
BIT_DEPTH = 2574.0
DEPTHS = np.linspace(BIT_DEPTH, 2085.0, 40)
FRICTION = Friction(cased_hole=0.15, open_hole=0.30)
OPEN_HOLE_TOP = 2630.0
SPEED = 1e-3   # m/s


def main() -> None:
    options = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    options.add_argument("--peers-python", default=os.environ.get("HOOKLOAD_PEERS_PYTHON"),
                         help="the Python of an environment with torque-drag, well-profile and welleng installed")
    arguments = options.parse_args()
    trip = load_trip(TRIP)
    tubing = trip.string[0]
    trip = replace(trip, travelling_weight=0.0, sheave_efficiency=1.0, hook_load_sensor=drawworks.DEADLINE,
                   friction=FRICTION, string=[replace(tubing, connection=None)])
    model = steady_model(trip, BIT_DEPTH)
    pickup, slackoff = (model.hook_load(BIT_DEPTH, 0.0, sign * SPEED, FRICTION) for sign in (1, -1))
    fresh = iter(range(10**9))
    one = per_call(lambda: model.hook_load(BIT_DEPTH - 1e-6 * next(fresh), 0.0, SPEED, FRICTION), 200)
    velocities = np.array([SPEED, -SPEED])
    broomstick = per_call(lambda: model.hook_loads(DEPTHS[:, None], 0.0, velocities[None, :], FRICTION), 3)
    area = math.pi / 4.0 * (tubing.od_m ** 2 - tubing.id_m ** 2)
    case = {"survey": np.column_stack([trip.trajectory.md_m, trip.trajectory.inclination_deg,
                                       trip.trajectory.azimuth_deg]).tolist(),
            "od_m": tubing.od_m, "id_m": tubing.id_m, "linear_mass_kg_per_m": tubing.linear_mass_kg_per_m,
            "steel_density": tubing.linear_mass_kg_per_m / area, "fluid_density": trip.fluid_density,
            "cased_hole": FRICTION.cased_hole, "open_hole": FRICTION.open_hole, "open_hole_top_m": OPEN_HOLE_TOP,
            "hole_id_m": trip.hole[-2].inner_diameter_m, "bit_depth": BIT_DEPTH, "depths": DEPTHS.tolist(),
            "station_spacing_m": tubing.joint_length_m}
    print(f"steady pick-up and slack-off of {TRIP.relative_to(ROOT)}'s tubing, bit at {BIT_DEPTH:g} m, friction "
          f"{FRICTION.cased_hole:g} cased / {FRICTION.open_hole:g} open hole, against the peers in one run")
    count = model.top_section(BIT_DEPTH)[1]
    print(f"  this project: pick-up {pickup / 1e3:.1f} kN, slack-off {slackoff / 1e3:.1f} kN ({int(count)} "
          f"elements); one pick-up load {one * 1e3:.4f} ms (the steady model built once), a broomstick of "
          f"{DEPTHS.size} bit depths pulling and lowering {broomstick * 1e3:.2f} ms")
    if not arguments.peers_python:
        print("  peers: not measured (no --peers-python or HOOKLOAD_PEERS_PYTHON: the Python of an environment with "
              "torque-drag, well-profile and welleng)")
        return
    try:
        done = subprocess.run([arguments.peers_python, str(WORKER)], input=json.dumps(case), capture_output=True,
                              text=True, timeout=600)
    except (OSError, subprocess.TimeoutExpired) as error:
        print(f"  peers: not measured ({arguments.peers_python} did not run: {error})")
        return
    if done.returncode != 0:
        print(f"  peers: not measured ({arguments.peers_python} failed: {done.stderr.strip().splitlines()[-1:]})")
        return
    for name, found in json.loads(done.stdout).items():
        if "skipped" in found:
            print(f"  {name}: skipped, {found['skipped']}")
            continue
        up, down = found["pickup_N"], found["slackoff_N"]
        print(f"  {name}: pick-up {up / 1e3:.1f} kN ({(up / pickup - 1) * 100:+.2f} % of ours), slack-off "
              f"{down / 1e3:.1f} kN ({(down / slackoff - 1) * 100:+.2f} %), {found['elements']} elements; one pick-up load {found['one_s'] * 1e3:.4f} ms, ours / its = "
              f"{one / found['one_s']:.3f}; broomstick {found['broomstick_s'] * 1e3:.2f} ms, ours / its = "
              f"{broomstick / found['broomstick_s']:.3f}")


if __name__ == "__main__":
    main()
