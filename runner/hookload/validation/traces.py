"""The recorded signals of the 18 laboratory tests, read from their runs' ``trace.csv``, and the
measures taken on one test's trace (steady mean, peaks, low plateaus, spread after peak 4)."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

PEAK_POSITIONS_M = (1.03, 2.38, 3.07, 4.17)   # thesis table 6
PEAK_SEARCH_M = 0.25          # half-width of the travel window searched for each peak
# Target 8, the "slack wire" of tests 4 and 5 (docs/lab_facts.md): the thesis shows a plateau, not
# a reading near 0 N.  Its level is the thesis's 90 N (Appendix A, `sum_HKL = 90`), against a
# circulating mean of 125-130 N (5.3.2); a sample counts as low when it is nearer the plateau
# than the mean's lower end, i.e. at or below their midpoint.  The plateau spans at least two of
# the thesis's 1 Hz samples (`posMax` to `posMin`), so it lasts at least 1 s.
SLACK_PLATEAU_N = 90.0
CIRCULATING_MEAN_LOW_N = 125.0
SLACK_LOW_N = (SLACK_PLATEAU_N + CIRCULATING_MEAN_LOW_N) / 2.0


@dataclass
class Trace:
    """One test's recorded signals (SI units) from ``trace.csv``."""

    test: int
    time: np.ndarray
    hook_load: np.ndarray
    travel: np.ndarray
    string_velocity: np.ndarray
    block_velocity: np.ndarray
    friction: np.ndarray
    drag: np.ndarray
    pressure: np.ndarray | None = None

    @classmethod
    def read(cls, test: int, path: Path) -> "Trace":
        frame = pd.read_csv(path, comment="#")
        column = lambda name: frame[name].to_numpy(dtype=float)  # noqa: E731
        return cls(test, column("time_s"), column("hook_load_N"), column("string_travel_m"),
                   column("string_top_velocity_m_per_s"), column("block_velocity_m_per_s"),
                   column("friction_force_N"), column("fluid_drag_force_N"),
                   column("flow_pressure_force_N"))

    @property
    def steady(self) -> np.ndarray:
        """Samples at full pulling speed, string travel 0.3 to 4.6 m (the mean-hook-load window)."""
        cruise = self.block_velocity.max()
        return (self.block_velocity >= 0.99 * cruise) & (self.travel > 0.3) & (self.travel < 4.6)

    def steady_mean(self) -> float:
        return float(self.hook_load[self.steady].mean())

    def travel_mean(self, low: float, high: float) -> float:
        """Mean hook load while the string travel is within [low, high] m."""
        window = (self.travel >= low) & (self.travel <= high)
        return float(self.hook_load[window].mean())

    def peaks(self) -> list[tuple[float, float, float]]:
        """(travel m, time s, hook load N) of the highest hook load near each table-6 position."""
        found = []
        for position in PEAK_POSITIONS_M:
            window = np.flatnonzero(np.abs(self.travel - position) <= PEAK_SEARCH_M)
            best = window[np.argmax(self.hook_load[window])]
            found.append((float(self.travel[best]), float(self.time[best]), float(self.hook_load[best])))
        return found

    def slack_intervals(self) -> list[float]:
        """Durations (s) of the low plateaus of target 8: runs of samples in the steady window
        with the hook load at or below ``SLACK_LOW_N`` during which the string's top moves
        faster than the block at least once (it outruns the block, 5.3.2)."""
        low = self.steady & (self.hook_load <= SLACK_LOW_N)
        ahead = self.string_velocity > self.block_velocity
        dt = float(np.median(np.diff(self.time)))
        durations = []
        edges = np.flatnonzero(np.diff(np.concatenate(([0], low.astype(int), [0]))))
        for begin, end in zip(edges[::2], edges[1::2]):
            if ahead[begin:end].any():
                durations.append((end - begin) * dt)
        return durations

    def longest_slack(self) -> float:
        return max(self.slack_intervals(), default=0.0)

    def std_after_peak4(self) -> float:
        """Standard deviation of the hook load in the 2 s after peak 4, N (target 7)."""
        _, t4, _ = self.peaks()[3]
        after = (self.time > t4) & (self.time <= t4 + 2.0)
        return float(self.hook_load[after].std())


def load_traces(runs_dir: Path) -> dict[int, Trace]:
    """The 18 tests' traces from a batch's output folder (``runs_dir/testNN_*/trace.csv``)."""
    return traces_in(runs_dir, range(1, 19))


def traces_in(folder: Path, tests) -> dict[int, Trace]:
    """The traces of ``tests`` from ``folder/testNN_*/trace.csv``."""
    folders = {int(f.name[4:6]): f for f in sorted(Path(folder).glob("test[0-9][0-9]_*"))}
    missing = sorted(set(tests) - set(folders))
    if missing:
        raise FileNotFoundError(f"{folder}: no trace of test(s) {missing}")
    return {n: Trace.read(n, folders[n] / "trace.csv") for n in tests}
