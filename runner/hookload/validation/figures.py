"""The report's figures: hook load against travel and the mean hook loads of the 18 tests, and
the field case's trace."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from .traces import PEAK_POSITIONS_M, Trace  # noqa: E402

SPEEDS_HZ = {1: 20, 2: 40, 3: 60}


def lab_figures(t: dict[int, Trace], out_dir: Path) -> list[str]:
    """Hook load against travel (tests 1-6) and the 18 tests' mean hook loads; their file names."""
    names = []
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    for axis, (dry, wet) in zip(axes, ((1, 4), (2, 5), (3, 6))):
        for n, colour in ((dry, "tab:blue"), (wet, "tab:orange")):
            axis.plot(t[n].travel, t[n].hook_load, color=colour, lw=0.8,
                      label=f"test {n} ({'circulating' if n == wet else 'dry'})")
        for position in PEAK_POSITIONS_M:
            axis.axvline(position, color="grey", lw=0.6, ls="--")
        axis.set_ylabel("hook load [N]")
        axis.set_title(f"{SPEEDS_HZ[dry]} Hz, no expansion")
        axis.legend(loc="lower right", fontsize=8)
    axes[-1].set_xlabel("string travel [m] (dashed: table 6 peak positions)")
    fig.tight_layout()
    fig.savefig(out_dir / "hook_load_vs_travel.png", dpi=90)
    plt.close(fig)
    names.append("hook_load_vs_travel.png")

    fig, axis = plt.subplots(figsize=(10, 4))
    means = [t[n].steady_mean() for n in range(1, 19)]
    axis.bar(range(1, 19), means, color=["tab:orange" if n in (4, 5, 6, 10, 11, 12, 16, 17, 18) else "tab:blue"
                                         for n in range(1, 19)])
    axis.axhspan(135, 145, color="tab:blue", alpha=0.15, label="140 +/- 5 N (dry, target 1)")
    axis.axhspan(122, 133, color="tab:orange", alpha=0.15, label="125-130 +/- 3 N (test 4, target 2)")
    axis.set_xticks(range(1, 19))
    axis.set_xlabel("test (orange: circulating)")
    axis.set_ylabel("mean steady hook load [N]")
    axis.set_ylim(100, 160)
    axis.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out_dir / "mean_hook_load.png", dpi=90)
    plt.close(fig)
    names.append("mean_hook_load.png")
    return names


def field_figure(path: Path, out_dir: Path) -> str:
    """The field case's hook load and block position against time; its file name."""
    frame = pd.read_csv(path, comment="#")
    fig, axis = plt.subplots(figsize=(10, 4))
    axis.plot(frame["time_s"], frame["hook_load_N"] / 1e3, lw=0.8)
    axis.set_xlabel("time [s]")
    axis.set_ylabel("hook load [kN]")
    twin = axis.twinx()
    twin.plot(frame["time_s"], frame["block_position_m"], color="tab:red", lw=0.8)
    twin.set_ylabel("block position [m]", color="tab:red")
    axis.set_title("field case: pulling one stand (compare Mme et al. 2012, figure 10)")
    fig.tight_layout()
    fig.savefig(out_dir / "field_signature.png", dpi=90)
    plt.close(fig)
    return "field_signature.png"
