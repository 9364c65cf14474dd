"""The validation report against the laboratory: the observations of the thesis (5.3, collected in
``docs/lab_facts.md``) and the numeric targets derived from them, measured on the traces of the
18 test scenarios and the field case.

Which observations calibrate and which validate is stated in ``scenarios/common/`` and in each
row: the BHA's viscous friction in the 52 mm section is fitted to observation 7 (target 9, tests
1 and 7), its dry kinetic friction to target 1 on test 1 only, its wet friction to target 2 on
test 4 only (:mod:`hookload.validation.calibration` refits all three); every other row is a prediction.  The report reads the rig's values from the scenario files and states, for every
failing row, why it fails.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..atomic import write_text
from .field_case import field_budget, field_signature
from .figures import field_figure, lab_figures
from .rig import DRAG_MODEL_NAMES, Rig, outrun_limits
from .sections import damping_section, failure_reasons, hydraulics_section, slack_section
from .targets import Row, numeric_targets, observations, row_verdicts, seed_counts
from .traces import load_traces
from .variants import SEEDS, damping_runs, load_seeded_traces


@dataclass
class Report:
    rows: list[Row] = field(default_factory=list)
    figures: list[str] = field(default_factory=list)
    reasons: dict[str, str] = field(default_factory=dict)
    slack: str = ""
    hydraulics: str = ""
    damping: str = ""

    def row(self, key: str) -> Row:
        return next(r for r in self.rows if r.key == key)

    def calibration_rows(self) -> list[Row]:
        """Rows judged on a fitted quantity: not evidence."""
        return [r for r in self.rows if r.role.startswith("calibration")]

    def validation_rows(self) -> list[Row]:
        return [r for r in self.rows if not r.role.startswith("calibration")]


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _table(rows: list[Row]) -> str:
    lines = ["| # | quantity | thesis | ours | tolerance | result | role |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        cells = (r.key, r.quantity, r.thesis, r.ours, r.tolerance, "pass" if r.passed else "**fail**",
                 r.role + ("; " + r.note if r.note else ""))
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return "\n".join(lines)


def build_report(runs_dir: Path, out_dir: Path, scenarios_dir: Path = Path("scenarios")) -> Report:
    """Measure every row on the traces in ``runs_dir`` and write ``out_dir/README.md`` and figures."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    traces = load_traces(runs_dir)
    targets = numeric_targets(traces)
    field_path = Path(runs_dir) / "field_mme2012_one_stand" / "trace.csv"
    field_row, field_numbers = field_signature(field_path)
    field_numbers.update(field_budget(Path(scenarios_dir) / "field_mme2012_one_stand.toml"))
    rig = Rig.read(scenarios_dir)
    report = Report(observations(traces, targets) + targets + [field_row])
    seeded = load_seeded_traces(runs_dir, traces)
    for key, count in seed_counts({seed: row_verdicts(t) for seed, t in seeded.items()}).items():
        row = report.row(key)
        row.ours += f"; holds for {count} of {len(seeded)} seeds"
        row.passed = count == len(seeded)
    report.reasons = failure_reasons(traces, rig)
    report.damping = damping_section(damping_runs(runs_dir, seeded), rig)
    report.slack = slack_section(traces, *outrun_limits(scenarios_dir))
    report.hydraulics = hydraulics_section(traces, rig)
    report.figures = lab_figures(traces, out_dir) + [field_figure(field_path, out_dir)]
    write_text(out_dir / "README.md", render(report, field_numbers, rig))
    return report


def render(report: Report, field_numbers: dict, rig: Rig) -> str:
    """The report as Markdown."""
    validation_rows, calibration_rows = report.validation_rows(), report.calibration_rows()
    failing = [r for r in report.rows if not r.passed]
    reasons = "\n".join(f"- **{r.key}** ({r.quantity}): {report.reasons.get(r.key, 'no reason recorded')}"
                        for r in failing) or "None."
    figures = "\n".join(f"![{name}]({name})" for name in report.figures)
    heights = rig.restriction_heights
    f = field_numbers
    return f"""# Validation against the laboratory (Glomstad 2012)

Made by `hookload validate`, which runs the 18 test scenarios and the field scenario and measures
every row below on their traces. The 18 tests are run with {len(SEEDS)} seeds ({", ".join(str(n) for n in SEEDS)}) of the
friction fluctuation: every row says for how many it holds and passes only if it holds for all
(the numbers shown are seed {SEEDS[0]}'s, the shipped one; the field case has no fluctuation). Validation rows: {sum(r.passed for r in validation_rows)} of {len(validation_rows)} pass.
Calibration rows, counted apart because they are judged on the fitted quantities and are no evidence
({", ".join(r.key for r in calibration_rows)}): {sum(r.passed for r in calibration_rows)} of {len(calibration_rows)} pass. A failing row is a finding about
the physics, not hidden by a forced value: "Why the failing rows fail" gives the reason for
each. The thesis's observations and numbers are collected, with their sources, in
`docs/lab_facts.md`.

Calibrated (fitted, then not counted as evidence), in this order: the BHA's viscous friction in
the 52 mm section (beta = {rig.section_friction_per_speed:.3f} s/m: kinetic friction mu_k N (1 + beta |v|), Coulomb plus
viscous friction after Armstrong-Helouvry 1991 and Olsson et al. 1998, on observation 7: test 1's
mean over travel 1.5-2.6 m 1.5 N above test 7's, the middle of T9's 3 N of "nearly no difference"
at 20 Hz; T9 and O7), in place of the thesis's constant friction scale of 1.0875 there (Appendix A,
from the 20 Hz tests only, which lowered the mean by the same amount at every speed); the BHA's
kinetic friction dry ({rig.mu_bha_dry:.3f}, on test 1's mean of 140 N, T1) and wet
({rig.mu_bha_wet:.3f}, on test 4's mean of 127.5 N, T2); `python -m hookload.validation.calibration` refits all three from scratch
(`tests/test_calibration.py` checks that the refits lie within 0.001 of these values). Chosen
with T5 and T7 in view, before that fit: the top-spring damping ({rig.damping:g} N s/m, T7 and O3; "The damping:
T5 against T7"). Taken from the thesis: pipe friction, the fluctuation amplitude. Assumed: that
the fluctuation belongs to the hole's wall, a draw per {1000 * rig.noise_length:g} mm, and the four restrictions: positions from
table 6, which makes T5 a consistency check rather than a prediction; heights
{", ".join(f"{h:g}" for h in heights[:-1])} and {heights[-1]:g} N, which make T6 (and with T5, O2)
follow from the inputs. All values and their sources are written once in
`scenarios/common/lab_rig.toml` and `scenarios/common/lab_circulating.toml`; this report reads
them from there.

## Observations 1-9 and numeric targets

{_table(report.rows)}

## Field case

Measured on the trace (indicated hook load, n F_dl): low initial {f["initial_kN"]:.0f} kN, first
high peak {f["first_peak_kN"]:.0f} kN at {f["peak_time_s"]:.1f} s, low after it {f["low_after_kN"]:.0f} kN,
steady {f["steady_kN"]:.0f} kN. From the parameters (`field_budget`):

- low initial: buoyed weight along the hole plus the block, {f["at_rest_kN"]:.0f} kN; the string
  hangs in friction-free equilibrium before the pull;
- steady: that plus kinetic friction mu_k sum F_n = {f["kinetic_friction_kN"]:.0f} kN (eqs. 11, 12, with the
  tension pressing the string to the high side of the build section), times the hoisting factor
  {f["hoisting_factor"]:.3f} of the sheaves as the deadline sees it: {f["steady_estimate_kN"]:.0f} kN (at the
  hanging tension; pulling raises the tension and with it the side force in the build, so the
  measured steady load is a little higher);
- first high peak: static instead of kinetic friction, (mu_s - mu_k) sum F_n =
  {f["static_minus_kinetic_kN"]:.0f} kN, plus string and block mass times the block's acceleration,
  {f["mass_times_acceleration_kN"]:.0f} kN (eq. 20), both times the hoisting factor: an upper bound on the
  peak's height above the steady load, reached only if the whole string were at its static limit
  at once; it breaks free from the top down, element by element, so the peak stays below it;
- the low after it: the string, once free, accelerates faster than the block had (its stretch
  relaxes) and the friction drops from static to kinetic.

The well is assumed: see `scenarios/field_mme2012_one_stand.toml`.

## The slack wire (T8)

{report.slack}

## Annulus hydraulics (T4, T11)

{report.hydraulics}

## The damping: T5 against T7

{report.damping}

## Why the failing rows fail

The model has Coulomb friction (with a viscous part for the BHA in the 52 mm section), buoyancy, the mud's drag ({DRAG_MODEL_NAMES[rig.drag_model]}) and the pressure
force of the flow through each element's annular gap (eccentricity {rig.eccentricity:g}); with the calibrated
parameters:

{reasons}

The wet friction fitted to test 4 ({rig.mu_bha_wet:.3f}) is higher than the dry one ({rig.mu_bha_dry:.3f}),
which contradicts the thesis's reading of the mud as a lubricant: buoyancy alone lowers the
friction by {100 * rig.buoyancy_lowering:.0f} %.

## Figures

{figures}
"""
