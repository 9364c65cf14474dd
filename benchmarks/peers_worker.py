"""The peers' side of benchmarks/peers.py, run by the Python of the environment the peers are
installed in (it imports nothing of this project): reads the case as JSON on standard input and
prints, as JSON, for each peer that imports (``torque_drag`` of pro-well-plan with
``well_profile``, ``welleng``), its pick-up and slack-off hook loads (N) and its times (s), or why
it was not measured.

The case: ``survey`` rows (MD m, inclination and azimuth deg), the string (``od_m``, ``id_m``,
``linear_mass_kg_per_m``, a steel density ``steel_density`` in kg/m3 that gives that mass),
``fluid_density`` (kg/m3), the friction factors ``cased_hole`` above ``open_hole_top_m`` (m MD)
and ``open_hole`` below, ``hole_id_m`` (m), ``bit_depth`` (m MD), ``depths`` of the broomstick
and ``station_spacing_m``, the spacing of the points the peers sum over (their elements).
"""
from __future__ import annotations

import json
import math
import sys

from timing import per_call


def stations(case: dict) -> list[tuple[float, float, float]]:
    """The survey with stations added between the given ones, at most ``station_spacing_m`` apart,
    inclination and azimuth interpolated linearly between them (the peers' elements)."""
    rows = case["survey"]
    spacing = case["station_spacing_m"]
    out = [tuple(rows[0])]
    for (md0, inc0, azi0), (md1, inc1, azi1) in zip(rows, rows[1:]):
        parts = max(1, math.ceil((md1 - md0) / spacing))
        for k in range(1, parts + 1):
            f = k / parts
            out.append((md0 + f * (md1 - md0), inc0 + f * (inc1 - inc0), azi0 + f * (azi1 - azi0)))
    return out


def torque_drag_peer(case: dict) -> dict:
    import torque_drag
    import well_profile

    points = stations(case)
    well = well_profile.load([{"md": md, "inc": inc, "azi": azi} for md, inc, azi in points],
                             set_info={"units": "metric"})
    trajectory = well.trajectory
    inch = 39.37   # torque_drag's own inches per metre
    dimensions = {"pipe": {"od": case["od_m"] * inch, "id": case["id_m"] * inch, "shoe": case["bit_depth"]},
                  "odAnn": case["hole_id_m"] * inch}
    densities = {"rhof": case["fluid_density"] / 1000.0, "rhod": case["steel_density"] / 1000.0}

    def friction(shoe: float) -> list[float]:
        # torque_drag takes a list per point (a single number is ignored: 0.24 is used)
        return [case["open_hole"] if point["md"] > case["open_hole_top_m"] else case["cased_hole"]
                for point in trajectory if point["md"] <= shoe]

    def loads(shoe: float, which: str = "all"):
        chosen = {**dimensions, "pipe": {**dimensions["pipe"], "shoe": shoe}}
        result = torque_drag.calc(trajectory, chosen, densities, case=which, fric=friction(shoe))
        return result.force

    force = loads(case["bit_depth"])
    one = per_call(lambda: loads(case["bit_depth"], "hoisting"), 20)
    broomstick = per_call(lambda: [loads(depth) for depth in case["depths"]], 1, 3)
    return {"pickup_N": force["hoisting"][0] * 1e3, "slackoff_N": force["lowering"][0] * 1e3,
            "one_s": one, "broomstick_s": broomstick, "elements": sum(1 for p in trajectory
                                                                       if p["md"] <= case["bit_depth"])}


def welleng_peer(case: dict) -> dict:
    import numpy as np
    from welleng.architecture import BHA, WellBore
    from welleng.survey import Survey
    from welleng.torque_drag import TorqueDrag

    points = np.array(stations(case))
    survey = Survey(md=points[:, 0], inc=points[:, 1], azi=points[:, 2])
    wellbore = WellBore(name="hole", top=0.0, bottom=float(points[-1, 0]), method="top_down")
    wellbore.add_section(id=case["hole_id_m"], coeff_friction_sliding=case["cased_hole"],
                         bottom=case["open_hole_top_m"])
    wellbore.add_section(id=case["hole_id_m"], coeff_friction_sliding=case["open_hole"], bottom=float(points[-1, 0]))

    def string(depth: float):
        made = BHA(name="string", top=0.0, bottom=depth, method="top_down")
        made.add_section(od=case["od_m"], id=case["id_m"], unit_weight=case["linear_mass_kg_per_m"] * 9.81,
                         density=case["steel_density"] / 1000.0, bottom=depth)
        return made

    def loads(depth: float):
        return TorqueDrag(survey, wellbore, string(depth), fluid_density=case["fluid_density"] / 1000.0).tension

    tension = loads(case["bit_depth"])
    one = per_call(lambda: loads(case["bit_depth"]), 5)
    broomstick = per_call(lambda: [loads(depth) for depth in case["depths"]], 1, 3)
    return {"pickup_N": float(tension["pickup"][0]), "slackoff_N": float(tension["slackoff"][0]),
            "one_s": one, "broomstick_s": broomstick,
            "elements": int(np.count_nonzero(points[:, 0] <= case["bit_depth"]))}


def main() -> None:
    case = json.load(sys.stdin)
    found = {}
    for name, peer in (("torque_drag", torque_drag_peer), ("welleng", welleng_peer)):
        try:
            found[name] = peer(case)
        except ImportError as error:
            found[name] = {"skipped": f"not installed here ({error})"}
        except Exception as error:   # a peer that fails on the case is reported, not fatal
            found[name] = {"skipped": f"failed on the case: {type(error).__name__}: {error}"}
    json.dump(found, sys.stdout)


if __name__ == "__main__":
    main()
