"""The report's reasoning in words and numbers: why the failing rows fail, the annulus hydraulics,
the damping's trade-off between T5 and T7, and the slack wire."""
from __future__ import annotations

from .rig import DRAG_MODEL_NAMES, Rig
from .targets import (CIRCULATION_PAIRS, SLACK_MIN_S, SLACK_SHOWN, WASHOUT_TRAVEL_M, drag_small, format_values,
                      peak_placement, peaks_placed, ringing)
from .traces import CIRCULATING_MEAN_LOW_N, SLACK_LOW_N, SLACK_PLATEAU_N, Trace
from .variants import DAMPING_TESTS, DAMPING_VARIANTS, SEEDS


def failure_reasons(t: dict[int, Trace], rig: Rig) -> dict[str, str]:
    """Why each row the model may fail fails, with the numbers behind it (shown for failing rows)."""
    mean = {n: tr.steady_mean() for n, tr in t.items()}
    pressure = {n: float(t[n].pressure[t[n].steady].mean()) for n in (4, 5, 6)}
    spread, _ = ringing(t)
    mid = {n: t[n].travel_mean(*WASHOUT_TRAVEL_M) for n in (1, 2, 3, 7, 8, 9)}
    _, drag, _ = drag_small(t[4])
    lowest = {n: float(t[n].hook_load[t[n].steady].min()) for n in SLACK_SHOWN}
    slack = max(t[n].longest_slack() for n in SLACK_SHOWN)
    reasons = {
        "T4": "circulation's lowering fades with speed (T3: " + ", ".join(
            f"{d}->{c}: {mean[c] - mean[d]:+.1f} N" for d, c in CIRCULATION_PAIRS[:3]) + ") because the flow "
            "force follows the mud's velocity relative to the string: over the steady window it is "
            f"{pressure[4]:+.1f}, {pressure[5]:+.1f}, {pressure[6]:+.1f} N in tests 4, 5, 6 (negative: toward the "
            "exit); at 60 Hz the string displaces more water than the pump delivers and the force turns "
            f"down-hole. Test 6 therefore lies {mean[6] - mean[5]:+.1f} N above test 5, where the thesis saw "
            "about the same mean.",
        "T7": f"in the model the ringing after peak 4 is the string on the top spring (damping {rig.damping:g} "
              f"N s/m) released from the restriction of peak 4 ({rig.restriction_heights[-1]:g} N, "
              f"assumed); its spread at seed 1 is {format_values([spread[1], spread[2], spread[3]])} for tests "
              "1-3 and the same with the washout (tests 7-9), which the BHA has left by then; for how many seeds it "
              "grows with speed at this and other dampings, and how less damping moves the peaks of T5: \"The "
              "damping: T5 against T7\" above.",
        "T8": f"the model's lowest full-speed hook loads (test 4: {lowest[4]:.0f} N, test 5: {lowest[5]:.0f} N) "
              "are the ringing after a restriction lets go, below "
              f"{SLACK_LOW_N:g} N for at most {slack:.2f} s. The flow force on the BHA in the 52 mm section "
              f"(turbulent: Blasius on the 1.5 mm gap, times {rig.turbulent_eccentric_factor:.3f} for the annulus's "
              f"eccentricity {rig.eccentricity:g}) is {rig.flow_force_at_rest:.1f} N at rest and "
              f"{rig.flow_force_moving:.1f} N at {rig.cruise_velocity:g} m/s, against its friction of "
              f"{rig.bha_kinetic_friction:.1f} N (static equal to kinetic): it lowers the mean but cannot carry "
              "the string ahead of the block on its own. Missing is a force that, once the string runs ahead, holds the "
              "tension some 35-40 N down for a second or more and then lets it build again, such as the pressure "
              "below the BHA as a state fed by the pump through a compliance (Merritt 1967), within the "
              "continuity bound of \"The slack wire\" above.",
        "T9": "the long washout replaces the 52 mm section, which in a dry test acts only through the BHA's "
              f"viscous friction there (beta = {rig.section_friction_per_speed:g} s/m, calibrated on the 20 Hz pair "
              "of seed 1), so the lowering over 1.5-2.6 m grows with speed (" + ", ".join(
              f"{w}-{d}: {mid[w] - mid[d]:+.1f} N" for w, d in ((7, 1), (8, 2), (9, 3))) + "); with another seed of "
              "the friction fluctuation the lowering at 20 Hz leaves the 3 N of \"nearly no difference\" or that "
              "at 40 or 60 Hz vanishes.",
        "T11": f"the drag ({DRAG_MODEL_NAMES[rig.drag_model]}) with the rig's stated numbers gives {drag:.3f} N "
               "over test 4's steady window (the kernel's drag is checked by hand in tests/test_physics.py); "
               "the thesis quotes about -0.6 N from eq. 9 without stating all its inputs, so the difference "
               "cannot be traced.",
    }
    for observation, target in (("O3", "T7"), ("O4", "T4"), ("O5", "T8"), ("O7", "T9"), ("O9", "T11")):
        reasons[observation] = f"see {target}."
    return reasons


def hydraulics_section(t: dict[int, Trace], rig: Rig) -> str:
    """The annulus hydraulics of the circulating tests and what they do to T4 and T11 (Markdown)."""
    mean = {n: tr.steady_mean() for n, tr in t.items()}
    pressure = {n: float(t[n].pressure[t[n].steady].mean()) for n in (4, 5, 6)}
    _, drag, friction = drag_small(t[4])
    rows = "\n".join(
        f"| {h.speed:g} | {h.section_concentric:.2f} / {h.section_eccentric:.2f} | "
        f"{h.annulus_concentric:.2f} / {h.annulus_eccentric:.2f} | {h.drag_eq9:.3f} / {h.drag_wall_shear:.3f} |"
        for h in rig.hydraulics)
    cruise = {round(h.speed / rig.cruise_velocity): h for h in rig.hydraulics}
    fade_concentric = cruise[2].section_concentric - cruise[3].section_concentric
    fade_eccentric = cruise[2].section_eccentric - cruise[3].section_eccentric
    ratio = cruise[1].drag_wall_shear / cruise[1].drag_eq9
    return f"""The circulating tests take the BHA as lying on the low side of the inclined hole, its axis offset
by the whole radial clearance (`annulus_eccentricity` = {rig.eccentricity:g}, from the geometry), and the
mud's drag on the string as {DRAG_MODEL_NAMES[rig.drag_model]} (`drag_model` = {rig.drag_model}): tau_w =
f rho u|u| / 8 on the wetted surface, with the Darcy friction factor f of the same pressure drop
(Darcy-Weisbach), in place of eq. 9's Couette estimate mu u / (d_h - d_s). Both are set, with
their sources, in `scenarios/common/lab_rig.toml`; with a concentric annulus and eq. 9
(`annulus_eccentricity` = 0, `drag_model` = 1, the model's defaults) T4, and with it O4, and T11,
and with it O9, failed. The eccentric annulus lowers the gap flow's pressure drop at a given flow,
in laminar flow by 1 / (1 + 1.5 e^2) (Piercy, Hooper & Winny 1933; Bourgoyne et al. 1986) and in
turbulent flow by Haciislamoglu & Cartalos's correlation (1994, for a Newtonian mud), a factor
{rig.turbulent_eccentric_factor:.3f} round the BHA in the 52 mm section; that correlation is fitted up to
e = 0.95 and a diameter ratio of 0.9, the BHA's is 0.94 there and 0.90 in the annulus. The wet
friction of the BHA is fitted again on test 4 ({rig.mu_bha_wet:.3f}); the hydraulics do not act on the dry
one (no mud acts in a dry test), which is fitted on test 1 after the 52 mm section's viscous friction.

The BHA's mud forces toward the exit with test 4's flow (N), from the model's element loads:

| BHA speed, m/s | pressure force, 52 mm section: concentric / eccentric | pressure force, 54.5 mm annulus: concentric / eccentric | drag, 52 mm section: eq. 9 / wall shear |
|---|---|---|---|
{rows}

- **T4**: circulation's lowering fades with speed, because the flow force follows the mud's
  velocity relative to the string: over the steady window it is {pressure[4]:+.1f}, {pressure[5]:+.1f} and
  {pressure[6]:+.1f} N in tests 4, 5, 6 (negative: toward the exit). From 40 to 60 Hz the pressure force on
  the BHA in the 52 mm section falls by {fade_concentric:.1f} N in a concentric annulus and by
  {fade_eccentric:.1f} N in the eccentric one, so test 6 now lies {mean[6] - mean[5]:+.1f} N from test 5 (within
  3 N) and test 5 {mean[5] - mean[4]:+.1f} N above test 4.
- **T11**: the drag over test 4's steady window is {drag:.3f} N (friction {friction:.1f} N; negative: toward
  the exit): the wall shear is
  {ratio:.0f} times eq. 9's estimate at {rig.cruise_velocity:g} m/s in the 52 mm section. The thesis's "about
  -0.6 N" is eq. 9 with inputs it does not all state; the row compares sizes, and that the wall
  shear comes near the thesis's number is no evidence for how the thesis computed it."""


def damping_section(runs: dict[str, dict[int, dict[int, Trace]]], rig: Rig) -> str:
    """T5 against T7 over the top-spring damping and the friction fluctuation's kind, each variant
    at every seed (``damping_runs``): the values of seed 1 and for how many seeds each holds."""
    settings = {"shipped": {}, **DAMPING_VARIANTS}
    rows = ["| damping [N s/m] | damping ratio | friction fluctuation | T5: largest peak offset, seed 1 | T5 holds for "
            "| T7: spread after peak 4, tests 1-3; 7-9, seed 1 | T7 holds for |",
            "|---|---|---|---|---|---|---|"]
    counts = {}
    for name, by_seed in runs.items():
        damping = settings[name].get("top_spring_damping", rig.damping)
        length = settings[name].get("friction_noise_length", rig.noise_length)
        kind = (f"rough wall, a draw per {1000 * length:g} mm of hole" if length > 0 else
                f"drawn in time, every {settings[name]['friction_noise_interval']:g} s")
        measured = {seed: (peak_placement(t), ringing(t)) for seed, t in by_seed.items()}
        counts[name] = (sum(peaks_placed(*placement) for placement, _ in measured.values()),
                        sum(growing for _, (_, growing) in measured.values()))
        (offset, prominent, total), (spread, _) = measured[SEEDS[0]]
        rows.append(f"| {damping:g}{' (shipped)' if name == 'shipped' else ''} | {damping / rig.critical_damping:.3f} "
                    f"| {kind} | {offset:.3f} m ({prominent} of {total} peaks prominent) | {counts[name][0]} of {len(measured)} "
                    f"| {format_values([spread[n] for n in (1, 2, 3)])}; {format_values([spread[n] for n in (7, 8, 9)])} "
                    f"| {counts[name][1]} of {len(measured)} |")
    table = "\n".join(rows)
    both = [name for name, (placed, growing) in counts.items() if placed == growing == len(SEEDS)]
    shipped_both = "shipped" in both
    return f"""The thesis gives no damping of the spring and wire, and no ring-down to measure it on: its
figures are not published as data (`docs/lab_facts.md`), and its text describes the oscillation
after the peaks only in words ("the higher the velocity, the more oscillation after peaks",
figure 20). The damping is therefore chosen, with T5 and T7 in view, which makes T7 and O3
calibration rows; this table shows what the choice decides. The damping ratio is
c / (2 sqrt(k m)) of the string (m = {rig.string_mass:.1f} kg) on the top spring (k = {rig.top_spring:g} N/m), the
rig's {rig.mode_frequency:.1f} Hz mode. Measured on tests {", ".join(str(n) for n in DAMPING_TESTS)} (T5 here on these six tests
only) with each of the {len(SEEDS)} seeds:

{table}

Both hold for every seed on {len(both)} of the {len(rows) - 2} lines{" (the shipped one among them)" if shipped_both else "; the shipped one is not among them"}.
How the two pull apart: a ringing whose velocity amplitude exceeds the block's speed stops the
string, which then sticks (Den Hartog 1931), so a faster pull keeps more of its ringing and,
lightly damped, the spread after peak 4 grows with speed as the thesis saw; but then, in the
faster pulls, the ringing after one restriction tops the next peak and the highest load near a
table-6 position moves off it. Less damping favours T7 and costs T5, more damping the reverse.
The friction fluctuation decides where the window between them lies. Drawn anew in time, every
element's friction changes every 0.1 s whether it slides or not, and a stuck string is shaken
loose as often at 20 Hz as at 60 Hz. On a rough wall (the fluctuation belongs to the place in the
hole, `friction_noise_length`), a stuck element keeps its friction, and a faster pull meets new
wall faster, so the faster pulls' ringing is renewed more often. The rough wall is an
assumption: the thesis shows the scatter of the friction (Appendix A), not what it depends on.
Its length, {1000 * rig.noise_length:g} mm, is the travel at 20 Hz in the 0.1 s after which the fluctuation was
renewed in time, so that the 20 Hz tests meet new friction as often as before."""


def slack_section(t: dict[int, Trace], flow: float, limits: dict[str, tuple[float, float]]) -> str:
    """The reasoning behind target 8, with the continuity bound of :func:`outrun_limits` against
    the block's full speed in tests 4-6 (Markdown)."""
    speed = {n: float(t[n].block_velocity.max()) for n in (4, 5, 6, 10, 11, 12)}
    bound = {name: v for name, (_, v) in limits.items()}
    tight = min(bound["annulus"], bound["52 mm section"])
    met = [str(n) for n in (4, 5, 6) if speed[n] < tight]
    unmet = [str(n) for n in (4, 5, 6) if speed[n] >= tight]
    partly = [str(n) for n in (10, 11, 12) if bound["washout"] <= speed[n] < bound["annulus"]]
    nowhere = [str(n) for n in (10, 11, 12) if speed[n] >= bound["annulus"]]
    return f"""What the thesis shows (`docs/lab_facts.md`): in tests 4 and 5 a hook load "much lower than
the average value, and it is constant" (5.3.2, figures 21, 22), which the thesis's code sets to
{SLACK_PLATEAU_N:g} N (Appendix A, `sum_HKL = 90`), 35-40 N below the circulating mean of 125-130 N. The
load cell is in series with the spring and the wire (5.1, figure 14): a truly slack wire would
read the cell's zero, 0 N under the thesis's conversion of the logged signal (a factor of -50 and
no offset, Appendix A). The thesis reports no such reading, nor any zero reading of the cell: the
slack was seen on the rig and in the 1 Hz string velocity, while the trace shows a plateau. The
cell reads the spring's tension: with k = 2730 N/m (table 2) the drop to 90 N is 13-15 mm less
stretch, and a constant reading after it means the string moves with the block at the lower
tension; a slack wire needs the string to gain the whole stretch, 46-48 mm, on the block. T8
therefore looks for a plateau, not a zero: at full speed, a run of at least {SLACK_MIN_S:g} s (the plateau
spans at least two of the thesis's 1 Hz samples, Appendix A's `posMax` to `posMin`) with the hook
load at or below {SLACK_LOW_N:g} N, midway between the plateau's {SLACK_PLATEAU_N:g} N and the mean's lower end of
{CIRCULATING_MEAN_LOW_N:g} N, during which the string's top runs ahead of the block at least once. Expected in
tests 4 and 5; not in test 6 (figure 23), test 10 (figure 28; 11 and 12 taken alike, 5.3.3) or
the dry tests. Tests 16-18 are not reported by the thesis and are not judged.

A necessary condition, informational (continuity; `outrun_limits`): moving at v toward the exit,
the BHA leaves A_hole v of room behind it each second; of the pump's q = {flow:g} m3/s (5.1) the
rest, q - A_hole v, passes its gap relative to it, and the flow can push only while that rest
flows toward the exit. The string can therefore run ahead of the block only if v_block < q / A_hole:
{bound["annulus"]:.3f} m/s in the {1e3 * limits["annulus"][0]:g} mm annulus, {bound["52 mm section"]:.3f} m/s in the {1e3 * limits["52 mm section"][0]:g} mm section, {bound["washout"]:.3f} m/s in the
{1e3 * limits["washout"][0]:g} mm washout. The block's full speed in tests 4, 5, 6 is {format_values([speed[4], speed[5], speed[6]], "m/s", 2)}: the
condition holds in test(s) {", ".join(met) or "none"} and not in {", ".join(unmet) or "none"}, as the thesis reads test 6 ("Most likely
the block velocity has increased past the mud velocity", figure 23). In test(s) {", ".join(partly) or "none"} it fails
along the part of the BHA inside the washout but holds along the part in the annulus, so by
itself it does not exclude a plateau there and O6 rests on the force balance; test(s)
{", ".join(nowhere) or "none"} fail(s) it everywhere. The bound neglects the hole wall's drag on the gap flow,
which raises it by a few per cent in the 52 mm section."""
