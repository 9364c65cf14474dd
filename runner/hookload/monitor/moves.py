"""What the string did on the page's hook-load trace: each stretch of samples named as a pull
(kept, or left out and why) or as a move that is not one - in the slips, hanging on the hook with
the block still, working the pipe (moved on the hook, not pulled out), pumping or rotating -
so that a load far from every forecast is read for what it is."""
from __future__ import annotations

import numpy as np

from ..field.pulls import Pull, block_velocity, hanging_samples
from ..field.trip import Trip

MIN_MOVE_S = 30.0   # s: a stretch shorter than this is not labelled (one or two 10 s samples of a change)


def _kind(trip: Trip, index: int, hanging: np.ndarray, velocity: np.ndarray) -> str:
    """The move at one sample outside every pull."""
    if not hanging[index]:
        return "in slips"
    flow, rotation = trip.log.channels.get("flow_in"), trip.log.channels.get("rpm")
    if flow is not None and np.nan_to_num(flow[index]) > trip.max_flow:
        return "pumping"
    if rotation is not None and np.nan_to_num(rotation[index]) > trip.max_rotation:
        return "rotating"
    if abs(velocity[index]) > trip.min_speed:
        return "working the pipe"
    return "hanging, block still"


def trace_moves(trip: Trip, pulls: list[Pull], left_out: dict[int, str], first: int) -> list[dict]:
    """The stretches of samples ``first``.. of ``trip``'s log as ``{"start_s", "end_s", "label",
    "kind"}`` (log seconds), ``kind`` one of "pull", "left out", "in slips", "hanging, block still",
    "working the pipe", "pumping", "rotating"; ``left_out`` maps a pull's number to why it is left out."""
    time = trip.log.time_s
    known, hanging = hanging_samples(trip)
    velocity = block_velocity(trip)
    labels: list[tuple[str, str] | None] = [None] * time.size
    for index in range(first, time.size):
        if known[index]:
            kind = _kind(trip, index, hanging, velocity)
            labels[index] = (kind, kind)
    for pull in pulls:
        if pull.end < first:
            continue
        why = left_out.get(pull.number)
        label = (f"pull {pull.number} (left out: {why})", "left out") if why else (f"pull {pull.number}", "pull")
        for index in range(max(pull.start, first), pull.end + 1):
            labels[index] = label
    moves = []
    for index in range(first, time.size):
        if labels[index] is None:
            continue
        if moves and moves[-1]["end"] == index - 1 and (moves[-1]["label"], moves[-1]["kind"]) == labels[index]:
            moves[-1]["end"] = index
        else:
            moves.append({"label": labels[index][0], "kind": labels[index][1], "start": index, "end": index})
    stretches = []
    for move in moves:
        start_s, end_s = float(time[move["start"]]), float(time[move["end"]])
        if move["kind"] in ("pull", "left out") or end_s - start_s >= MIN_MOVE_S:
            stretches.append({"start_s": start_s, "end_s": end_s, "label": move["label"], "kind": move["kind"]})
    return stretches
