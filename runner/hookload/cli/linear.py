"""``hookload linearize``: the string's modes, gains and communication step from a scenario.

Exit status: 0 on success, 1 when the physics kernel cannot be built (no C compiler), 2 for bad
input (a scenario that does not validate, parameters out of range, or no steady sliding at the
block velocity).
"""
from __future__ import annotations

import argparse
import json
import logging
from pathlib import Path

NAME = "linearize"
HELP = "modes, gains and communication step of the string linearised about steady sliding"
DESCRIPTION = (
    "Linearise the scenario's drill string about steady sliding at the block velocity (BlockMotion's "
    "cruise velocity unless --block-velocity is given) and print its modes (natural frequency, "
    "damping ratio with the top spring's and the mud's parts, which part of the string moves), "
    "the DC gain, low-frequency mass and bandwidth from block velocity to hook load, the largest "
    "communication step that resolves the highest mode of interest, and the block-velocity steps "
    "after which every element keeps sliding. --plot writes bode.png and step.png.")
EXAMPLE = "hookload linearize scenarios/test01_20Hz.toml --plot results/linear"

OK, FAILED, BAD_INPUT = 0, 1, 2
log = logging.getLogger("hookload")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", type=Path, metavar="SCENARIO", help="scenario TOML file")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument("--plot", type=Path, metavar="DIR", help="write bode.png and step.png into DIR")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario value, e.g. components.hookload.parameters.element_count=40")
    parser.add_argument("--block-velocity", type=float, metavar="M_S",
                        help="steady block velocity, m/s (default: the scenario's cruise velocity)")
    parser.add_argument("--pump-flow-rate", type=float, metavar="M3_S",
                        help="steady pump flow rate, m3/s (default: the scenario's pump setpoint, else 0)")
    parser.add_argument("--string-travel", type=float, default=0.0, metavar="M",
                        help="how far the string top has been pulled, m (default: %(default)s)")
    parser.add_argument("--peak-error", type=float, metavar="FRACTION",
                        help="peak error the communication step may make (default: 0.02)")
    parser.add_argument("--mode-threshold", type=float, metavar="FRACTION",
                        help="hook-load share above which a mode is of interest (default: the peak error)")


def run(args: argparse.Namespace) -> int:
    from hookload_physics.kernel import KernelError

    from ..linear.analysis import DEFAULT_PEAK_ERROR, analyse, format_report, linearize_scenario, write_plots
    from ..scenarios.scenario import ScenarioError

    peak_error = DEFAULT_PEAK_ERROR if args.peak_error is None else args.peak_error
    try:
        point, linear = linearize_scenario(args.scenario, args.overrides, args.block_velocity,
                                           args.pump_flow_rate, args.string_travel)
        analysis = analyse(linear, point.name, peak_error, args.mode_threshold)
        plots = write_plots(linear, analysis, args.plot) if args.plot else []
    except KernelError as error:
        log.error("%s", error)
        return FAILED
    except (ScenarioError, ValueError) as error:
        log.error("%s", error)
        return BAD_INPUT
    if args.json:
        data = analysis.to_dict()
        data["plots"] = [str(path) for path in plots]
        print(json.dumps(data, indent=2, allow_nan=False))
    else:
        print(format_report(analysis))
        for path in plots:
            print(path)
    return OK
