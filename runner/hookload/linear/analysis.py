"""Linear analysis of the string dynamics: modes, gains, the communication step, plots.

Built on :mod:`hookload_physics.linear` (the string linearised about steady sliding) and
python-control.  The quantities, all for the channel block velocity -> hook load:

* modes: eigenvalues lambda of the state matrix, f_n = abs(lambda) / (2 pi), zeta = -Re lambda /
  abs(lambda).  With the displacement part phi of the eigenvector, lambda^2 m + lambda c + k = 0
  for m = phi^H M phi, c = phi^H C phi, k = phi^H K phi, so zeta = c / (2 m abs(lambda)) exactly
  when K is symmetric; split by C = C_top + C_mud it gives the top spring's and the mud's
  parts.
* hook-load share of a mode: its term abs(r / lambda) in the step response y(t) = G(0) +
  sum r (e^(lambda t) - 1) / lambda (r the residue of G at lambda), over the sum of all.
* DC gain G(0) (N per m/s: the mud drag's speed dependence; zero without mud) and the
  low-frequency mass m_eff = G'(0) (kg): at low frequency the hook load follows
  G(0) dV + m_eff dV/dt.  The bandwidth is where the inertial part,
  L(jw) = (G(jw) - G(0)) / (jw m_eff), falls to 1/sqrt(2) (-3 dB): how fast a block
  acceleration shows up in the hook load.
* communication step: sampled every h, the largest sample of a sinusoid of frequency f lies
  within a phase pi f h of its crest, so it reads at least cos(pi f h) of the peak; a peak
  error e needs h <= arccos(1 - e) / (pi f) (about 1 / (16 f) for 2 %).  Shannon's limit
  1 / (2 f) only avoids aliasing.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Iterable

import numpy as np

from hookload_physics.drive import cruise_velocity
from hookload_physics.linear import LinearString, linearize

from ..atomic import write_with
from ..fmus.build import FMU_SOURCES, slave_class
from ..scenarios.loading import parse

DEFAULT_PEAK_ERROR = 0.02
RIG_LOG_INTERVAL = 1.0      # s, the position samples of the thesis's laboratory log
_REAL_TOLERANCE = 1e-9
_NEGLIGIBLE = 1e-12
_RIPPLE = 1e-3
_INPUT = "block_velocity"
_OUTPUT = "hook_load"


class LinearizeInputError(ValueError):
    """A scenario that does not say enough to place the operating point."""


def string_state_space(parameters: dict, block_velocity: float, pump_flow_rate: float = 0.0,
                       string_travel: float = 0.0, element_forces: bool = False):
    """The string linearised about steady sliding at ``block_velocity`` (m/s) as a
    ``control.StateSpace``: inputs ``block_velocity`` (m/s) [, ``pump_flow_rate`` (m^3/s),
    ``block_acceleration`` (m/s^2)], outputs ``hook_load`` (N), ``bit_velocity`` (m/s)
    [, ``tension_i`` (N)]; ``parameters`` are the hook-load FMU's (missing: laboratory rig)."""
    return linearize(parameters, block_velocity, pump_flow_rate, string_travel, element_forces).state_space()


# -- scenarios -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class ScenarioOperatingPoint:
    """What a scenario says about steady sliding: the hook-load component's parameters, the
    block velocity (m/s) and the pump flow rate (m^3/s)."""

    name: str
    component: str
    parameters: dict
    block_velocity: float
    pump_flow_rate: float


def _defaults(model: str) -> dict:
    source = next(s for s in FMU_SOURCES if s.model_name == model)
    return {v.name: v.start for v in slave_class(source).VARIABLES if v.causality == "parameter"}


def _feeding(data: dict, target: str) -> tuple[str, str] | None:
    for connection in data.get("connections", []):
        if connection["to"] == target:
            component, output = connection["from"].split(".", 1)
            return component, output
    return None


def scenario_operating_point(path: str | Path, overrides: Iterable[str] = (),
                             block_velocity: float | None = None,
                             pump_flow_rate: float | None = None) -> ScenarioOperatingPoint:
    """Read a scenario (:func:`hookload.scenarios.loading.parse`, with ``--set`` style ``overrides``)
    and find its HookLoad component and the steady block velocity and flow rate feeding it.

    The block velocity is BlockMotion's cruise velocity, motor_frequency x velocity_per_hz
    (m/s), the flow rate the Pump's flow_rate_setpoint (m^3/s); ``block_velocity`` and
    ``pump_flow_rate`` override them.  Raises :class:`hookload.scenarios.scenario.ScenarioError` for a
    malformed file and :class:`LinearizeInputError` if the operating point cannot be found.
    """
    parsed = parse(path, overrides)
    data = parsed.document.data
    components = data["components"]
    hook_load = [name for name, table in components.items() if table.get("model") == "HookLoad"]
    if len(hook_load) != 1:
        raise LinearizeInputError(
            f"{path}: components: found {len(hook_load)} components of model HookLoad "
            f"({', '.join(hook_load) or 'none'}); accepted: exactly one")
    name = hook_load[0]
    if block_velocity is None:
        block_velocity = _scenario_block_velocity(path, data, name)
    if pump_flow_rate is None:
        pump_flow_rate = _scenario_flow_rate(data, name)
    return ScenarioOperatingPoint(parsed.name, name, dict(components[name].get("parameters", {})),
                                  float(block_velocity), float(pump_flow_rate))


def _scenario_block_velocity(path, data: dict, component: str) -> float:
    source = _feeding(data, f"{component}.block_velocity")
    table = data["components"].get(source[0], {}) if source else {}
    if table.get("model") != "BlockMotion" or source[1] != "block_velocity":
        raise LinearizeInputError(
            f"{path}: {component}.block_velocity is not fed by a BlockMotion component's block_velocity; "
            "accepted: such a connection, or the block velocity given (--block-velocity, m/s)")
    parameters = {**_defaults("BlockMotion"), **table.get("parameters", {})}
    if str(parameters["position_table"]).strip():
        raise LinearizeInputError(
            f"{path}: {source[0]} replays a position table, which has no single cruise velocity; "
            "accepted: the block velocity given (--block-velocity, m/s)")
    return cruise_velocity(parameters["motor_frequency"], parameters["velocity_per_hz"])


def _scenario_flow_rate(data: dict, component: str) -> float:
    source = _feeding(data, f"{component}.pump_flow_rate")
    table = data["components"].get(source[0], {}) if source else {}
    if table.get("model") != "Pump":
        return 0.0
    return float({**_defaults("Pump"), **table.get("parameters", {})}["flow_rate_setpoint"])


def linearize_scenario(path: str | Path, overrides: Iterable[str] = (), block_velocity: float | None = None,
                       pump_flow_rate: float | None = None, string_travel: float = 0.0,
                       element_forces: bool = False) -> tuple[ScenarioOperatingPoint, LinearString]:
    """The scenario's string linearised about steady sliding at its block velocity, with the
    string top ``string_travel`` (m) above its start; see :func:`scenario_operating_point`."""
    point = scenario_operating_point(path, overrides, block_velocity, pump_flow_rate)
    return point, linearize(point.parameters, point.block_velocity, point.pump_flow_rate, string_travel,
                            element_forces)


@dataclass(frozen=True)
class Mode:
    """One mode of the linearised string (a complex pair counted once, or a real pole).

    ``damping_top_spring``, ``damping_mud`` and ``damping_friction`` (the viscous friction) split
    ``damping_ratio``; ``numerical_damping``
    is the damping ratio the FMU's theta scheme adds at its ``max_internal_step``;
    ``hook_load_share`` the mode's part of the hook-load step response; ``nodes`` the sign
    changes of the mode shape along the string; the energy shares are fractions of the
    mode's kinetic energy in the BHA and of its strain energy in the top spring.
    """

    number: int
    frequency_hz: float
    damping_ratio: float
    damping_top_spring: float
    damping_mud: float
    damping_friction: float
    numerical_damping: float
    hook_load_share: float
    nodes: int
    bha_energy_share: float
    top_spring_energy_share: float
    peak_element: int
    peak_md: tuple[float, float]
    description: str


@dataclass(frozen=True)
class StepRecommendation:
    """The largest communication step (s) that resolves the highest mode of interest (a mode
    with ``hook_load_share >= mode_threshold``) to within ``peak_error`` of its peak."""

    mode_threshold: float
    peak_error: float
    mode_number: int
    frequency_hz: float
    communication_step: float
    sampling_rate_hz: float
    nyquist_step: float


@dataclass(frozen=True)
class LinearAnalysis:
    """Everything ``hookload linearize`` reports about one operating point."""

    name: str
    block_velocity: float
    pump_flow_rate: float
    hook_load: float
    element_count: int
    string_mass: float
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    modes: tuple[Mode, ...]
    dc_gain: float
    low_frequency_mass: float
    bandwidth_hz: float | None
    step: StepRecommendation
    sliding_step_range: tuple[float | None, float | None]

    def to_dict(self) -> dict:
        """Plain JSON-ready data (units in the key names)."""
        return {
            "scenario": self.name,
            "operating_point": {"block_velocity_m_s": self.block_velocity,
                                "pump_flow_rate_m3_s": self.pump_flow_rate,
                                "hook_load_N": self.hook_load, "element_count": self.element_count,
                                "string_mass_kg": self.string_mass},
            "inputs": list(self.inputs),
            "outputs": list(self.outputs),
            "modes": [_mode_dict(mode) for mode in self.modes],
            "dc_gain_N_per_m_s": self.dc_gain,
            "low_frequency_mass_kg": self.low_frequency_mass,
            "bandwidth_Hz": self.bandwidth_hz,
            "communication_step": {
                "highest_mode_of_interest": self.step.mode_number,
                "frequency_Hz": self.step.frequency_hz,
                "mode_threshold": self.step.mode_threshold,
                "peak_error": self.step.peak_error,
                "largest_step_s": self.step.communication_step,
                "sampling_rate_Hz": self.step.sampling_rate_hz,
                "nyquist_step_s": self.step.nyquist_step},
            "sliding_block_velocity_step_m_s": list(self.sliding_step_range),
        }


def _mode_dict(mode: Mode) -> dict:
    data = asdict(mode)
    data["peak_md"] = list(mode.peak_md)
    return data


# -- modes ---------------------------------------------------------------------------------------
def _channel(linear: LinearString, input_name: str = _INPUT, output_name: str = _OUTPUT):
    i = linear.input_names.index(input_name)
    o = linear.output_names.index(output_name)
    return linear.B[:, i], linear.C[o], float(linear.D[o, i])


def numerical_damping(omega: float, theta: float, step: float) -> float:
    """Damping ratio the theta scheme of the model's time stepping (kernel.c) gives an
    undamped oscillator of angular frequency ``omega`` (rad/s) at step ``step`` (s): from the
    eigenvalues z of one step, lambda = ln(z) / h and zeta = -Re lambda / abs(lambda);
    about (theta - 1/2) omega h for omega h << 1."""
    wh2 = (omega * step) ** 2
    scale = 1.0 + theta * theta * wh2
    v_from_v = (1.0 - theta * (1.0 - theta) * wh2) / scale
    v_from_x = -omega * omega * step / scale
    one_step = np.array([[v_from_v, v_from_x],
                         [step * ((1.0 - theta) + theta * v_from_v), 1.0 + step * theta * v_from_x]])
    z = np.linalg.eigvals(one_step).astype(complex)
    rate = np.log(z[np.argmax(z.imag)]) / step
    return float(-rate.real / abs(rate))


@dataclass(frozen=True)
class _ModalChannel:
    """One input-output channel in modal form, G(s) = D + sum_k r_k / (s - lambda_k), with the
    residues r_k = (C v_k)(w_k B) from the right eigenvectors v_k (columns of ``vectors``)."""

    eigenvalues: np.ndarray
    vectors: np.ndarray
    residues: np.ndarray
    feedthrough: float

    @classmethod
    def of(cls, linear: LinearString, input_name: str = _INPUT, output_name: str = _OUTPUT) -> "_ModalChannel":
        eigenvalues, vectors = np.linalg.eig(linear.A)
        b, c, d = _channel(linear, input_name, output_name)
        return cls(eigenvalues, vectors, (c @ vectors) * np.linalg.solve(vectors, b), d)

    def response(self, frequency_hz) -> np.ndarray:
        s = 2j * math.pi * np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        return self.feedthrough + (self.residues[None, :] / (s[:, None] - self.eigenvalues[None, :])).sum(axis=1)


def modal_analysis(linear: LinearString) -> list[Mode]:
    """The modes of ``linear`` sorted by frequency (see the module docstring for the formulas)."""
    n = linear.element_count
    channel = _ModalChannel.of(linear)
    eigenvalues, vectors, residues = channel.eigenvalues, channel.vectors, channel.residues
    upper = eigenvalues.imag > _REAL_TOLERANCE * np.abs(eigenvalues)
    real = np.abs(eigenvalues.imag) <= _REAL_TOLERANCE * np.abs(eigenvalues)
    keep = np.flatnonzero(upper | real)
    amplitude = np.abs(residues[keep] / eigenvalues[keep]) * np.where(upper[keep], 2.0, 1.0)
    share = amplitude / amplitude.sum() if amplitude.sum() > 0 else np.zeros(keep.size)
    theta = float(linear.parameters["theta"])
    step = float(linear.parameters["max_internal_step"])
    order = np.argsort(np.abs(eigenvalues[keep]))
    modes = []
    for number, j in enumerate(order, start=1):
        k = keep[j]
        modes.append(_mode(linear, number, eigenvalues[k], vectors[:n, k], float(share[j]), theta, step))
    return modes


def _mode(linear: LinearString, number: int, eigenvalue: complex, shape: np.ndarray, share: float,
          theta: float, step: float) -> Mode:
    omega = abs(eigenvalue)
    kinetic = linear.mass * np.abs(shape) ** 2
    modal_mass = kinetic.sum()

    def ratio(damping):
        return _clean(float(np.real(np.conj(shape) @ damping @ shape) / (2.0 * omega * modal_mass)))

    strain = float(np.real(np.conj(shape) @ linear.stiffness @ shape))
    top_share = float(linear.top_spring * abs(shape[0]) ** 2 / strain) if strain > 0 else 0.0
    peak = int(np.argmax(np.sqrt(linear.mass) * np.abs(shape)))
    aligned = np.real(shape * np.exp(-1j * np.angle(shape[peak])))
    significant = aligned[np.abs(aligned) > 1e-6 * np.abs(aligned).max()]
    nodes = int(np.count_nonzero(np.diff(np.sign(significant))))
    bha_share = float(kinetic[linear.is_bha].sum() / modal_mass)
    top_md = float(linear.element_top_md[peak])
    md = (top_md, top_md + float(linear.element_length[peak]))
    shape_words = "whole string in phase" if nodes == 0 else f"{nodes} node{'s' if nodes > 1 else ''}"
    if nodes == 0 and top_share > 0.5:
        shape_words += " on the top spring"
    description = (f"{shape_words}; {bha_share:.0%} of kinetic energy in the BHA; largest motion at "
                   f"element {peak} (MD {md[0]:.4g}-{md[1]:.4g} m)")
    return Mode(number=number, frequency_hz=omega / (2.0 * math.pi),
                damping_ratio=_clean(float(-eigenvalue.real / omega)),
                damping_top_spring=ratio(linear.top_damping), damping_mud=ratio(linear.mud_damping),
                damping_friction=ratio(linear.friction_damping),
                numerical_damping=_clean(numerical_damping(omega, theta, step)), hook_load_share=share,
                nodes=nodes, bha_energy_share=bha_share, top_spring_energy_share=top_share,
                peak_element=peak, peak_md=md, description=description)


def _clean(ratio: float) -> float:
    """A damping ratio with rounding noise of an undamped mode set to zero."""
    return 0.0 if abs(ratio) < _NEGLIGIBLE else ratio


# -- gains ---------------------------------------------------------------------------------------
def frequency_response(linear: LinearString, frequency_hz: np.ndarray, input_name: str = _INPUT,
                       output_name: str = _OUTPUT) -> np.ndarray:
    """G(j 2 pi f) = C (j w I - A)^-1 B + D of one channel (output unit per input unit),
    evaluated in modal form D + sum_k r_k / (j w - lambda_k)."""
    return _ModalChannel.of(linear, input_name, output_name).response(frequency_hz)


def dc_gain(linear: LinearString) -> float:
    """G(0) = D - C A^-1 B, hook load per block velocity (N per m/s)."""
    b, c, d = _channel(linear)
    return float(d - c @ np.linalg.solve(linear.A, b))


def low_frequency_mass(linear: LinearString) -> float:
    """m_eff = G'(0) = -C A^-2 B (kg): hook load per block acceleration at low frequency."""
    b, c, _ = _channel(linear)
    return float(-c @ np.linalg.solve(linear.A, np.linalg.solve(linear.A, b)))


def bandwidth(linear: LinearString, modes: list[Mode]) -> float | None:
    """Lowest frequency (Hz) at which abs(L(jw)) = abs((G(jw) - G(0)) / (jw m_eff)) falls to
    1/sqrt(2); None if the string has no inertial response (m_eff <= 0)."""
    mass = low_frequency_mass(linear)
    if not mass > 0.0:
        return None
    g0 = dc_gain(linear)
    channel = _ModalChannel.of(linear)

    def excess(f):
        f = np.atleast_1d(f)
        inertial = (channel.response(f) - g0) / (2j * math.pi * f * mass)
        return np.abs(inertial) - 1.0 / math.sqrt(2.0)

    lowest = min(m.frequency_hz for m in modes)
    highest = max(m.frequency_hz for m in modes)
    grid = np.geomspace(lowest / 100.0, highest * 100.0, 4000)
    below = np.flatnonzero(excess(grid) < 0.0)
    if below.size == 0:
        return None
    i = int(below[0])
    if i == 0:
        return float(grid[0])
    low, high = float(grid[i - 1]), float(grid[i])
    for _ in range(60):
        middle = math.sqrt(low * high)
        low, high = (middle, high) if excess(middle)[0] > 0.0 else (low, middle)
    return math.sqrt(low * high)


# -- sampling ------------------------------------------------------------------------------------
def resolving_step(frequency_hz: float, peak_error: float = DEFAULT_PEAK_ERROR) -> float:
    """Largest sample interval h (s) whose samples of a sinusoid of ``frequency_hz`` reach
    1 - ``peak_error`` of its peak: h = arccos(1 - e) / (pi f)."""
    if not 0.0 < peak_error < 1.0:
        raise ValueError(f"peak_error = {peak_error!r}: accepted a fraction in (0, 1)")
    return math.acos(1.0 - peak_error) / (math.pi * frequency_hz)


def recommend_step(modes: list[Mode], peak_error: float = DEFAULT_PEAK_ERROR,
                   mode_threshold: float | None = None) -> StepRecommendation:
    """Communication step and sampling rate for the highest mode with a hook-load share of
    at least ``mode_threshold`` (default ``peak_error``: a mode below it is beneath the
    accuracy asked for)."""
    if mode_threshold is None:
        mode_threshold = peak_error
    if not 0.0 <= mode_threshold < 1.0:
        raise ValueError(f"mode_threshold = {mode_threshold!r}: accepted a fraction in [0, 1)")
    of_interest = [m for m in modes if m.hook_load_share >= mode_threshold] or modes[:1]
    top = max(of_interest, key=lambda m: m.frequency_hz)
    step = resolving_step(top.frequency_hz, peak_error)
    return StepRecommendation(mode_threshold, peak_error, top.number, top.frequency_hz, step, 1.0 / step,
                              0.5 / top.frequency_hz)


def response_time_grid(modes: list[Mode], step: StepRecommendation, minimum_span: float = 0.0) -> np.ndarray:
    """Times (s) for step responses: until the slowest mode of interest has decayed to 2 %
    (at most 10 of its periods; at least ``minimum_span``), sampled 20 times finer than the
    recommended step."""
    of_interest = [m for m in modes if m.hook_load_share >= step.mode_threshold] or modes[:1]
    spans = []
    for mode in of_interest:
        period = 1.0 / mode.frequency_hz
        decay = 4.0 / (mode.damping_ratio * 2.0 * math.pi * mode.frequency_hz) if mode.damping_ratio > 0 else math.inf
        spans.append(min(decay, 10.0 * period))
    end = max(max(spans), minimum_span)
    count = int(math.ceil(end / (step.communication_step / 20.0))) + 1
    return np.linspace(0.0, end, min(count, 200001))


def sliding_step_range(linear: LinearString, times: np.ndarray) -> tuple[float | None, float | None]:
    """Range of block-velocity steps dV (m/s) after which every element keeps sliding in the
    linear response: V + dV s_i(t) keeps the sign of V, s_i the unit-step response of element
    i's velocity.  Dips of s_i below zero smaller than 0.1 % (the lumped chain's ripple ahead
    of the stress wave) are ignored.  None marks an unbounded side."""
    import control

    n = linear.element_count
    response = control.step_response(linear.state_space(), times, input_indices=0, return_states=True,
                                      squeeze=False)
    velocity = np.asarray(response.states)[n:2 * n].reshape(n, -1)
    highest, lowest = float(velocity.max()), float(velocity.min())
    relative_low = -1.0 / highest
    relative_high = -1.0 / lowest if lowest < -_RIPPLE else None
    v = linear.operating_point.block_velocity
    ends = [relative_low * v, relative_high * v if relative_high is not None else None]
    if v < 0.0:
        ends.reverse()
    return ends[0], ends[1]


# -- the whole analysis --------------------------------------------------------------------------
def analyse(linear: LinearString, name: str = "", peak_error: float = DEFAULT_PEAK_ERROR,
            mode_threshold: float | None = None) -> LinearAnalysis:
    """Modes, gains, bandwidth, communication step and sliding range of ``linear``."""
    modes = modal_analysis(linear)
    step = recommend_step(modes, peak_error, mode_threshold)
    point = linear.operating_point
    return LinearAnalysis(
        name=name, block_velocity=point.block_velocity, pump_flow_rate=point.pump_flow_rate,
        hook_load=point.hook_load, element_count=linear.element_count,
        string_mass=float(linear.mass.sum()), inputs=linear.input_names, outputs=linear.output_names,
        modes=tuple(modes), dc_gain=dc_gain(linear), low_frequency_mass=low_frequency_mass(linear),
        bandwidth_hz=bandwidth(linear, modes), step=step,
        sliding_step_range=sliding_step_range(linear, response_time_grid(modes, step)))


def format_report(analysis: LinearAnalysis, max_modes: int = 12) -> str:
    """The analysis as text: a mode table and the gains and step recommendation below it."""
    a = analysis
    lines = [f"Linearised string{f' of {a.name}' if a.name else ''}: steady sliding at "
             f"{a.block_velocity:g} m/s, hook load {a.hook_load:.6g} N, {a.element_count} elements, "
             f"{a.string_mass:.6g} kg",
             f"inputs: {', '.join(a.inputs)}; outputs: {', '.join(a.outputs)}",
             "",
             f"{'mode':>4} {'f_n (Hz)':>11} {'zeta':>9} {'top spr.':>9} {'mud':>9} {'friction':>9} {'integr.':>9} "
             f"{'hook load':>9}  moving part"]
    for mode in a.modes[:max_modes]:
        lines.append(f"{mode.number:>4} {mode.frequency_hz:>11.5g} {mode.damping_ratio:>9.3g} "
                     f"{mode.damping_top_spring:>9.3g} {mode.damping_mud:>9.3g} {mode.damping_friction:>9.3g} "
                     f"{mode.numerical_damping:>9.3g} "
                     f"{mode.hook_load_share:>9.2%}  {mode.description}")
    if len(a.modes) > max_modes:
        lines.append(f"     ... {len(a.modes) - max_modes} more modes up to {a.modes[-1].frequency_hz:.5g} Hz")
    s = a.step
    low, high = a.sliding_step_range
    bandwidth_text = f"{a.bandwidth_hz:.4g} Hz" if a.bandwidth_hz is not None else "none"
    lines += [
        "",
        "zeta: damping ratio, split into top spring and mud; integr.: damping the FMU's theta scheme adds "
        "at max_internal_step; hook load: share in the block-velocity step response",
        f"block velocity -> hook load: DC gain {a.dc_gain:.6g} N/(m/s), low-frequency mass "
        f"{a.low_frequency_mass:.6g} kg, bandwidth {bandwidth_text}",
        f"highest mode of interest (hook-load share >= {s.mode_threshold:.0%}): mode {s.mode_number}, "
        f"{s.frequency_hz:.5g} Hz",
        f"largest communication step resolving it within {s.peak_error:.0%} of its peak: "
        f"{s.communication_step:.4g} s (sample at >= {s.sampling_rate_hz:.4g} Hz; aliasing above a "
        f"{s.nyquist_step:.4g} s step; a {RIG_LOG_INTERVAL:g} s log "
        f"{'resolves' if RIG_LOG_INTERVAL <= s.communication_step else 'does not resolve'} it)",
        f"every element keeps sliding for block-velocity steps from "
        f"{_bound_text(low, '-inf')} to {_bound_text(high, '+inf')} m/s",
    ]
    return "\n".join(lines)


def _bound_text(value: float | None, unbounded: str) -> str:
    return unbounded if value is None else f"{value:+.4g}"


# -- plots ---------------------------------------------------------------------------------------
def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_plots(linear: LinearString, analysis: LinearAnalysis, directory: str | Path) -> list[Path]:
    """Write ``bode.png`` and ``step.png`` of block velocity -> hook load into ``directory``."""
    import control

    plt = _pyplot()
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    title = analysis.name or "linearised string"
    of_interest = [m for m in analysis.modes if m.hook_load_share >= analysis.step.mode_threshold]

    lowest, highest = analysis.modes[0].frequency_hz, analysis.modes[-1].frequency_hz
    frequency = np.geomspace(lowest / 30.0, highest * 3.0, 3000)
    frequency = np.unique(np.concatenate([frequency, [m.frequency_hz * r for m in analysis.modes
                                                      for r in (0.999, 1.001)]]))
    gain = frequency_response(linear, frequency)
    figure, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    top.loglog(frequency, np.abs(gain))
    bottom.semilogx(frequency, np.degrees(np.unwrap(np.angle(gain))))
    for mode in of_interest:
        for axis in (top, bottom):
            axis.axvline(mode.frequency_hz, color="0.6", linestyle="--", linewidth=0.8)
        top.annotate(f"mode {mode.number}\n{mode.frequency_hz:.3g} Hz", (mode.frequency_hz, np.abs(gain).min()),
                     fontsize=8, ha="left")
    if analysis.bandwidth_hz is not None:
        top.axvline(analysis.bandwidth_hz, color="tab:red", linestyle=":", linewidth=1.0,
                    label=f"bandwidth {analysis.bandwidth_hz:.3g} Hz")
        top.legend(loc="best", fontsize=8)
    top.set_ylabel("|hook load / block velocity| (N s/m)")
    bottom.set_ylabel("phase (deg)")
    bottom.set_xlabel("frequency (Hz)")
    top.set_title(f"{title}: block velocity to hook load at {analysis.block_velocity:g} m/s")
    for axis in (top, bottom):
        axis.grid(True, which="both", alpha=0.3)
    figure.tight_layout()
    bode_path = directory / "bode.png"
    write_with(bode_path, lambda temporary: figure.savefig(temporary, dpi=120, format="png"))
    plt.close(figure)

    times = response_time_grid(list(analysis.modes), analysis.step, 4.0 * RIG_LOG_INTERVAL)
    step_response = control.step_response(linear.state_space(), times, input_indices=0, squeeze=False)
    outputs = np.asarray(step_response.outputs)
    hook = outputs[linear.output_names.index(_OUTPUT), 0]
    bit = outputs[linear.output_names.index("bit_velocity"), 0]
    figure, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    top.plot(times, hook, label="linear model")
    h = analysis.step.communication_step
    for interval, marker, label in ((h, "o", f"sampled every {h:.3g} s (recommended)"),
                                    (RIG_LOG_INTERVAL, "s", f"sampled every {RIG_LOG_INTERVAL:g} s")):
        sample_times = np.arange(0.0, times[-1] + 1e-12, interval)
        if sample_times.size > 400:
            continue
        top.plot(sample_times, np.interp(sample_times, times, hook), marker, markersize=4, linestyle="none",
                 label=label)
    top.set_ylabel("hook load change per\nblock velocity step (N s/m)")
    top.legend(loc="best", fontsize=8)
    bottom.plot(times, bit)
    bottom.set_ylabel("bit velocity change per\nblock velocity step (1)")
    bottom.set_xlabel("time after the step (s)")
    top.set_title(f"{title}: step in block velocity from steady sliding at {analysis.block_velocity:g} m/s")
    for axis in (top, bottom):
        axis.grid(True, alpha=0.3)
    figure.tight_layout()
    step_path = directory / "step.png"
    write_with(step_path, lambda temporary: figure.savefig(temporary, dpi=120, format="png"))
    plt.close(figure)
    return [bode_path, step_path]


# -- the rod limit -------------------------------------------------------------------------------
def rod_parameters(element_count: int, length: float, od: float, id_: float, **extra) -> dict:
    """A uniform steel string of ``length`` (m), hung from the hook by its own steel
    (``top_spring_enabled`` false) in a vertical hole: the clamped-free rod."""
    bha_length = length / element_count
    return {"pipe_length": length - bha_length, "bha_length": bha_length, "pipe_od": od, "bha_od": od,
            "pipe_id": id_, "bha_id": id_, "element_count": element_count, "bha_element_count": 1,
            "top_spring_enabled": False, "inclination": 0.0, "annulus_sections": "",
            "hole_diameter": 2.0 * od, "hole_length": 2.0 * length, **extra}


def rod_frequencies(length: float, youngs_modulus: float, steel_density: float, count: int) -> np.ndarray:
    """Axial modes of a clamped-free rod, f_j = (2j - 1) c / (4 L), c = sqrt(E / rho), Hz."""
    c = math.sqrt(youngs_modulus / steel_density)
    return (2.0 * np.arange(1, count + 1) - 1.0) * c / (4.0 * length)


def rod_convergence(element_counts, length: float, od: float, id_: float, mode_count: int = 3,
                    block_velocity: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """Relative error f_j(N) / f_j,rod - 1 of the first ``mode_count`` modes for each N in
    ``element_counts``; returns the rod's frequencies (Hz) and the errors (len(counts), modes)."""
    errors = []
    exact = None
    for count in element_counts:
        linear = linearize(rod_parameters(int(count), length, od, id_), block_velocity)
        frequencies = np.array([m.frequency_hz for m in modal_analysis(linear)[:mode_count]])
        if exact is None:
            exact = rod_frequencies(length, linear.parameters["youngs_modulus"],
                                    linear.parameters["steel_density"], mode_count)
        padded = np.full(mode_count, np.nan)
        padded[:frequencies.size] = frequencies / exact[:frequencies.size] - 1.0
        errors.append(padded)
    return exact, np.array(errors)


def plot_rod_convergence(element_counts, errors: np.ndarray, exact: np.ndarray, path: str | Path,
                         recommended: int, label: str) -> Path:
    """Log-log plot of abs(f_j(N) / f_j,rod - 1) against N with the 1 % line."""
    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(7, 4.5))
    for j in range(errors.shape[1]):
        axis.loglog(element_counts, np.abs(errors[:, j]), "o-", markersize=3,
                    label=f"mode {j + 1} (rod {exact[j]:.4g} Hz)")
    axis.axhline(0.01, color="0.4", linestyle="--", linewidth=0.8, label="1 %")
    axis.axvline(recommended, color="tab:red", linestyle=":", linewidth=1.0, label=f"N = {recommended}")
    axis.set_xlabel("element count N")
    axis.set_ylabel("|f(N) / f_rod - 1|")
    axis.set_title(label)
    axis.grid(True, which="both", alpha=0.3)
    axis.legend(fontsize=8)
    figure.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path
