"""What the string did on the page's hook-load trace: each stretch of samples named as a pull
(kept, or left out and why) or as a move that is not one - in the slips, hanging on the hook with
the block still, working the pipe (moved on the hook, not pulled out), pumping or rotating -
so that a load far from every forecast is read for what it is."""
from __future__ import annotations

import numpy as np

from ..field.pulls import Pull, block_velocity, hanging_samples
from ..field.trip import Trip

MIN_MOVE_S = 30.0   # s: a stretch shorter than this is not labelled (one or two 10 s samples of a change)


def trace_moves(trip: Trip, pulls: list[Pull], left_out: dict[int, str], first: int) -> list[dict]:
    """The stretches of samples ``first``.. of ``trip``'s log as ``{"start_s", "end_s", "label",
    "kind"}`` (log seconds), ``kind`` one of "pull", "left out", "in slips", "hanging, block still",
    "working the pipe", "pumping", "rotating"; ``left_out`` maps a pull's number to why it is left out."""
    time = trip.log.time_s
    known, hanging = (mask[first:] for mask in hanging_samples(trip))
    velocity = block_velocity(trip)[first:]
    flow, rotation = (trip.log.channels.get(name) for name in ("flow_in", "rpm"))
    kinds = np.full(time.size - first, "", dtype=object)   # "": no hook load or block position (a gap)
    kinds[known] = "hanging, block still"
    kinds[known & (np.abs(velocity) > trip.min_speed)] = "working the pipe"
    if rotation is not None:
        kinds[known & (np.nan_to_num(rotation[first:]) > trip.max_rotation)] = "rotating"
    if flow is not None:
        kinds[known & (np.nan_to_num(flow[first:]) > trip.max_flow)] = "pumping"
    kinds[known & ~hanging] = "in slips"
    labels: list[tuple[str, str] | None] = [(kind, kind) if kind else None for kind in kinds]
    for pull in pulls:
        if pull.end < first:
            continue
        why = left_out.get(pull.number)
        label = (f"pull {pull.number} (left out: {why})", "left out") if why else (f"pull {pull.number}", "pull")
        labels[max(pull.start, first) - first:pull.end + 1 - first] = [label] * (pull.end + 1 - max(pull.start, first))
    moves = []
    for offset, label in enumerate(labels):
        if label is None:
            continue
        index = first + offset
        if moves and moves[-1]["end"] == index - 1 and (moves[-1]["label"], moves[-1]["kind"]) == label:
            moves[-1]["end"] = index
        else:
            moves.append({"label": label[0], "kind": label[1], "start": index, "end": index})
    stretches = []
    for move in moves:
        start_s, end_s = float(time[move["start"]]), float(time[move["end"]])
        if move["kind"] in ("pull", "left out") or end_s - start_s >= MIN_MOVE_S:
            stretches.append({"start_s": start_s, "end_s": end_s, "label": move["label"], "kind": move["kind"]})
    return stretches
