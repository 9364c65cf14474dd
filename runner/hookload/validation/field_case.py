"""The field case (Mme et al. 2012, the thesis's figure 10): its signature measured on the trace and
the sizes behind it from the field scenario's parameters."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from hookload_physics import HookLoadModel, drawworks

from ..scenarios.loading import parse
from .targets import Row


def field_signature(path: Path) -> tuple[Row, dict]:
    """Figure 10 of the thesis (Mme et al. 2012): low initial, first high peak, low after, steady."""
    frame = pd.read_csv(path, comment="#")
    time = frame["time_s"].to_numpy()
    load = frame["hook_load_N"].to_numpy()
    velocity = frame["block_velocity_m_per_s"].to_numpy()
    moving = np.flatnonzero(velocity > 0)
    start, cruise = moving[0], velocity.max()
    at_cruise = np.flatnonzero(velocity >= 0.999 * cruise)
    initial = float(np.median(load[time < time[start] - 0.1]))
    peak_index = start + int(np.argmax(load[start:at_cruise[0] + int(5.0 / np.median(np.diff(time)))]))
    low = float(load[peak_index:at_cruise[-1]].min())
    steady = float(load[at_cruise[len(at_cruise) // 2:]].mean())
    numbers = dict(initial_kN=initial / 1e3, first_peak_kN=float(load[peak_index]) / 1e3,
                   low_after_kN=low / 1e3, steady_kN=steady / 1e3, peak_time_s=float(time[peak_index]))
    passed = initial < steady < load[peak_index] and low < steady
    row = Row("F1", "field: low initial, first high peak, low after, steady state", "figure 10",
              f"{initial / 1e3:.0f} kN -> peak {load[peak_index] / 1e3:.0f} kN -> low {low / 1e3:.0f} kN -> "
              f"steady {steady / 1e3:.0f} kN", "order as in figure 10", bool(passed))
    return row, numbers


def field_budget(scenario_path: Path) -> dict:
    """The sizes behind figure 10's features, from the field scenario's parameters, kN.

    At rest (friction-free equilibrium) the hook carries the buoyed weight along the hole plus
    the block, W0 = sum w cos(theta) + m_block g.  Sliding adds the kinetic friction
    mu_k sum F_n, with F_n the soft-string normal force (eq. 12) at the hanging tension (in the
    build section tension presses the string to the high side); breaking the string free needs
    mu_s sum F_n instead, so the first peak exceeds the steady load by about (mu_s - mu_k)
    sum F_n, plus (string + block mass) x block acceleration while the block speeds up (eq. 20).
    While hoisting, the deadline reads the load times n r^n / sum r^i (sheave losses)."""
    data = parse(scenario_path).document.data
    parameters = data["components"]["hookload"]["parameters"]
    block = data["components"]["block"]["parameters"]
    model = HookLoadModel(parameters)
    zero = np.zeros(model.string.count)
    loads = model.element_loads(zero, zero)
    normal = float(np.sum(loads.normal))
    axial = float(np.sum(loads.axial_weight))
    block_weight = parameters["block_mass"] * parameters.get("gravity", 9.81)
    masses = float(model.string.mass.sum()) + parameters["block_mass"]
    mu_s, mu_k = parameters["mu_static_pipe"], parameters["mu_kinetic_pipe"]
    lines = parameters["number_of_lines"]
    hoisting = drawworks.indicated_hook_load(
        drawworks.deadline_tension(1.0, lines, parameters["sheave_efficiency"], 1.0), lines)
    return {"at_rest_kN": (axial + block_weight) / 1e3,
            "kinetic_friction_kN": mu_k * normal / 1e3,
            "hoisting_factor": hoisting,
            "steady_estimate_kN": hoisting * (axial + block_weight + mu_k * normal) / 1e3,
            "static_minus_kinetic_kN": (mu_s - mu_k) * normal / 1e3,
            "mass_times_acceleration_kN": masses * block["acceleration"] / 1e3}
