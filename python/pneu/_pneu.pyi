"""Type stubs of the compiled extension ``pneu._pneu``."""

import os
from typing import Any, Self, Sequence, final

import numpy
import numpy.typing

__version__: str

@final
class Tuning:
    """Closed-loop stiffness and damping tuning of [Abry16], eq. (36)-(50).

    Parameters
    ----------
    mass_kg : float
        Moving mass ``M`` (kg), > 0.
    kcl_n_per_m : float
        Closed-loop stiffness ``Kcl`` (N/m); must exceed ``M`` in SI units, eq. (43).
    bcl_n_s_per_m : float or None
        Closed-loop damping ``Bcl`` (N·s/m), at least ``2*sqrt(M*(Kcl - M))``, eq. (43).
        ``None`` selects that minimum (the paper's "Bcl minimal").

    Raises
    ------
    ValueError
        If a parameter is invalid; the message names it and its bound.
    """

    def __new__(cls, mass_kg: float, kcl_n_per_m: float, bcl_n_s_per_m: float | None = None) -> Self: ...
    @property
    def kcl_n_per_m(self) -> float:
        """Closed-loop stiffness ``Kcl`` (N/m), eq. (36)."""
    @property
    def bcl_n_s_per_m(self) -> float:
        """Closed-loop damping ``Bcl`` (N·s/m), eq. (39)."""
    @property
    def c1_per_s(self) -> float:
        """Gain ``C1`` (1/s), the larger root of eq. (42)."""
    @property
    def c2_per_s(self) -> float:
        """Gain ``C2`` (1/s), the smaller root of eq. (42)."""
    @property
    def natural_frequency_rad_s(self) -> float:
        """``wn = sqrt(Kcl/M)`` (rad/s), eq. (50)."""
    @property
    def damping_ratio(self) -> float:
        """``xi = Bcl/(2*sqrt(Kcl*M))``, eq. (50)."""
    @property
    def static_gain_m_per_n(self) -> float:
        """``G = -1/Kcl`` (m/N), eq. (50)."""

def min_damping(mass_kg: float, kcl_n_per_m: float) -> float:
    """Minimal damping ``2*sqrt(M*(Kcl - M))`` (N·s/m) of eq. (43) of [Abry16]; ``ValueError`` for a
    non-finite input or ``Kcl <= M``."""

class SimulationError(RuntimeError):
    """A simulation failed; the message gives the simulated time of the failure."""

@final
class Trace:
    """A recorded run: named signal columns (SI units in the names), one row per controller sample."""

    def names(self) -> list[str]:
        """Signal names in column order (``time_s`` excluded)."""
    def groups(self) -> list[str]:
        """Signal groups (log channels) in column order."""
    def arrays(self) -> dict[str, "numpy.typing.NDArray[numpy.float64]"]:
        """``{"time_s": ..., name: ...}`` as float64 arrays."""
    def __len__(self) -> int: ...
    @staticmethod
    def from_columns(time_s: list[float], columns: list[tuple[str, list[float]]]) -> Trace:
        """A trace from named columns read back (a pickle); each name a signal pneu records."""
    def save(
        self, path: str | os.PathLike[str], format: str, metadata: dict[str, str] | None = None, every: int = 1
    ) -> None:
        """Write in output format ``format`` (``csv``; ``mcap``: JSON messages, one channel
        per group, ns times, zstd chunks, a ``pneu`` metadata record with the version, the
        units and ``metadata``; ``mcap-cdr``: the same with ROS 2 CDR messages, a ``float64``
        per signal; ``jsonl``: one JSON object per row), every ``every``-th row,
        atomically. An unknown format is a ``ValueError`` that lists the formats."""

def unit_of(name: str) -> str:
    """The unit a signal name's suffix declares (``position_m`` -> ``m``), or ``""``."""

def scenario_names() -> list[str]:
    """The ``pneu reproduce`` entries (the papers' tables): ``abry16_test1`` ... ``abry16_test6``,
    ``zheng16_exp1``, ``zheng16_exp2``, ``zheng16_pid``."""

def bench_names() -> list[str]:
    """The shipped benches (TOML files in pneu-sim's catalogue)."""

def shipped_scenario_names() -> list[str]:
    """The shipped scenarios (TOML files in pneu-sim's catalogue)."""

def run_scenario(name: str) -> tuple[str, list[tuple[str, Trace]]]:
    """Run a ``pneu reproduce`` entry: ``(report_json, [(label, trace), ...])``.

    Raises
    ------
    ValueError
        For an unknown entry.
    SimulationError
        If a run fails.
    """

def bench_toml(name: str) -> str:
    """A shipped bench's TOML text (``bench_names()``)."""

def default_bench(scenario: str) -> str | None:
    """The bench ``pneu reproduce`` runs a shipped scenario on, if any."""

def scenario_toml(name: str) -> str:
    """A shipped scenario's TOML text (``shipped_scenario_names()``)."""

@final
class BuiltBench:
    """A bench parsed and built once (``pneu.Bench`` keeps one per content)."""

    def __new__(cls, json: str) -> Self: ...
    def json(self) -> str: ...
    def to_toml(self) -> str: ...
    def controller_parts(self) -> tuple[str, str, tuple[list[float], list[float], list[float], float] | None]:
        """The controller this bench builds: ``(kind, params_json, table)``."""

@final
class ParsedScenario:
    """A scenario parsed once (``pneu.Scenario`` keeps one per content)."""

    def __new__(cls, json: str) -> Self: ...
    def json(self) -> str: ...
    def to_toml(self) -> str: ...

def bench_new_valves() -> list[str]:
    """The valve choices of ``pneu bench new --valve``."""

def bench_counts() -> tuple[int, int]:
    """``(parsed, built)`` benches in this process so far."""

def load_bench(name_or_path: str) -> tuple[str, BuiltBench]:
    """A shipped bench or a bench file (``.toml``): its JSON and the bench built once;
    ``ValueError`` names the file, line and field."""

def load_scenario(name_or_path: str) -> tuple[str, ParsedScenario]:
    """A shipped scenario or a scenario file (``.toml``): its JSON and the parsed scenario."""

def bench_from_toml(text: str, path: str) -> tuple[str, BuiltBench]:
    """Bench TOML text (``path`` labels errors and anchors ``extends``): JSON and built bench."""

def scenario_from_toml(text: str, path: str) -> tuple[str, ParsedScenario]:
    """Scenario TOML text (``path`` anchors waveform CSV files): JSON and parsed scenario."""

def bench_to_toml(json: str) -> str:
    """A bench (JSON) as complete TOML."""

def scenario_to_toml(json: str) -> str:
    """A scenario (JSON) as TOML."""

@final
class LoopMeasurement:
    """What a Python controller's ``step`` is given: this sample's measurement (SI, Pa absolute)."""

    @property
    def position_m(self) -> float: ...
    @property
    def velocity_m_s(self) -> float: ...
    @property
    def pressure_p_pa(self) -> float: ...
    @property
    def pressure_n_pa(self) -> float: ...

@final
class LoopReferences:
    """What a Python controller's ``step`` is given: this sample's references (SI; the spring
    command's fields are NaN without one)."""

    @property
    def position_m(self) -> float: ...
    @property
    def velocity_m_s(self) -> float: ...
    @property
    def acceleration_m_s2(self) -> float: ...
    @property
    def jerk_m_s3(self) -> float: ...
    @property
    def stiffness_n_per_m(self) -> float: ...
    @property
    def stiffness_rate_n_per_m_s(self) -> float: ...
    @property
    def spring_stiffness_n_per_m(self) -> float: ...
    @property
    def spring_equilibrium_m(self) -> float: ...

def simulate_with(
    scenario: ParsedScenario,
    bench: BuiltBench,
    controller: Any,
    allow_infeasible: bool = False,
    kcl: float | None = None,
    bcl: float | None = None,
) -> tuple[str, Trace, tuple[int, float, str] | None, BaseException | None]:
    """Run with a Python controller (``pneu.controllers``): ``(report_json, trace, stopped, error)``."""

def measure_with(
    scenario_json: str,
    bench_json: str,
    controller: Any,
    allow_infeasible: bool = False,
    kcl: float | None = None,
    bcl: float | None = None,
) -> tuple[str, str | None]:
    """``measure`` with a Python controller: ``(report_json, stopped)``."""

def linear_loop(
    bench_json: str,
    kcl: float,
    bcl: float | None = None,
    dry_friction: str = "small_signal",
    position_m: float = 0.0,
) -> str:
    """The loop linearised at ``(kcl, bcl)`` with the loop broken at the valve command (JSON)."""

def tune_bench(bench_json: str, kcl: list[float], force_n: float, overshoot_pct: float) -> str:
    """``pneu tune BENCH``: the Bcl per Kcl for a force step and an overshoot, verified (JSON rows)."""

def bench_check(json: str) -> tuple[str, str]:
    """Validate a bench (JSON): ``(summary_json, summary_text)`` with areas, volumes, force capacity, Kpneu range."""

def document_field_error(kind: str, json: str) -> tuple[str, str] | None:
    """The field of a bench or scenario document (JSON) that does not parse: ``(path, message)``."""

def bench_new(
    bore_m: float,
    rod_m: float,
    stroke_m: float,
    mass_kg: float,
    supply_pa: float,
    valve: str = "servovalves",
    through_rod: bool = False,
    name: str = "",
    datasheet_json: str | None = None,
    tubes_json: str | None = None,
    regulator_json: str | None = None,
) -> tuple[str, str, str]:
    """A complete bench for a cylinder (SI units, supply in Pa absolute), commissioned on its
    own design map: ``(toml_with_comments, commissioning_text, commissioning_json)``;
    ``datasheet_json`` is the valves' ``[valves.datasheet]`` table as JSON, ``tubes_json``
    the ``[tubes]`` table, ``regulator_json`` the ``[supply.regulator]`` table."""

def design_map(
    bench_json: str,
    kcl: list[float] | None = None,
    bcl_factors: list[float] | None = None,
    probe_force_n: float | None = None,
    probe_s: float | None = None,
    progress: Any = None,
) -> str:
    """The design map as JSON; ``progress(done, total)`` is called as probe runs finish."""
def size(spec_json: str, catalogue: str | None = None) -> str: ...
def spring_region(bench_json: str, n: int = 21) -> str: ...
def write_text(path: str | os.PathLike[str], text: str) -> None: ...
def log_every(period_s: float, rate_hz: float) -> int:
    """The n of every n-th row giving about ``rate_hz`` rows a second from rows ``period_s``
    apart (rounded half to even, at least 1)."""
def simulate_pil(
    elf: str | os.PathLike[str],
    scenario: ParsedScenario,
    bench: BuiltBench,
    uart: bool = False,
    allow_infeasible: bool = False,
    kcl: float | None = None,
    bcl: float | None = None,
    timeout_s: float = 10.0,
) -> tuple[str, Trace, tuple[int, float, str] | None, tuple[int, int], str, float]:
    """The bench's controller on the emulated Cortex-M4F (image ``elf`` under QEMU) and on the
    host: ``(report_json, trace, difference, (instructions_mean, instructions_max), verdict,
    wall_s)``, the report and trace the target's run, ``difference`` the first differing
    ``(sample, time_s, signal)`` or ``None``, ``verdict`` the comparison in words."""
    ...

def simulate_logged(
    scenario: ParsedScenario,
    bench: BuiltBench,
    logs: Sequence[tuple[str | os.PathLike[str], str, int]],
    metadata: dict[str, str] | None = None,
    log_rate_hz: float | None = None,
    allow_infeasible: bool = False,
    kcl: float | None = None,
    bcl: float | None = None,
) -> tuple[str, Trace, int, int]:
    """Run streamed to ``logs`` (``(path, format, every)``; with ``log_rate_hz``, about that
    many rows a second each), memory bounded whatever the duration: ``(report_json, preview, rows, kept_rows)``; the preview holds every row of a
    run of up to ``PREVIEW_ROWS`` rows, every n-th of a longer one.

    Raises
    ------
    ValueError
        An invalid bench or scenario, one that does not fit the bench, an infeasible one, or an
        unknown format.
    OSError
        A log that cannot be written.
    SimulationError
        If the plant goes non-finite.
    """
def simulate(
    scenario: ParsedScenario,
    bench: BuiltBench,
    allow_infeasible: bool = False,
    kcl: float | None = None,
    bcl: float | None = None,
) -> tuple[str, Trace]:
    """Run a parsed scenario on a built bench, neither parsed nor built again:
    ``(report_json, trace)``; ``kcl``/``bcl`` (N/m, N·s/m;
    ``bcl=None`` the (43) minimum) replace the scenario's tuning schedule.

    Raises
    ------
    ValueError
        An invalid bench or scenario, one that does not fit the bench, or an infeasible one.
    SimulationError
        If the plant goes non-finite.
    """

def measure(
    scenario_json: str,
    bench_json: str,
    allow_infeasible: bool = False,
    kcl: float | None = None,
    bcl: float | None = None,
) -> str:
    """Run a scenario (JSON) on a bench (JSON) and return only its report (JSON): one run of a
    study. Arguments and errors as for :func:`simulate`."""

def default_params(kind: str) -> str:
    """Default parameters as JSON: ``cylinder``, ``backstepping``, ``nozzle``, ``servovalve``,
    ``spring``, ``predictor``, ``predictive``, ``pid_spring``."""

@final
class BacksteppingOutput:
    """One [Abry16] sample: commanded flows (kg/s), the law's terms, faults, voltages (V)."""

    qm_p_kg_s: float
    qm_n_kg_s: float
    qm_a_kg_s: float
    qm_t_kg_s: float
    z1_m: float
    z2_m_s: float
    z3_n: float
    z3i_n_s: float
    z4_n_per_m: float
    fd_n: float
    fpneu_n: float
    kpneu_n_per_m: float
    fext_hat_n: float
    saturated: bool
    fault_bits: int
    voltage_p_v: float
    voltage_n_v: float

def fault_flags() -> list[tuple[str, int]]:
    """Every fault flag of pneu-core as ``(name, bit)``, in bit order."""

@final
class FlowTable:
    """Servovalve flow table (kg/s over absolute Pa × V), [Abry16] Sec. III-C, validated."""

    def __new__(cls, pressures_pa: Sequence[float], voltages_v: Sequence[float], flows_kg_s: Sequence[float] | Sequence[Sequence[float]], neutral_voltage_v: float = 5.0) -> Self:
        """From axes (Pa absolute, V) and the flows (kg/s), flat row-major or one row per pressure."""
    @staticmethod
    def default() -> FlowTable:
        """The generated MPYE-like table (273 entries, 1-7 bar × 0-10 V)."""
    @staticmethod
    def from_csv(source: str | os.PathLike[str] | Any, neutral_voltage_v: float = 5.0) -> FlowTable:
        """Parse ``pressure_pa,voltage_v,mass_flow_kg_s`` CSV from its text, a path or an open
        file (a ``str`` with a newline or a comma is the text); ``ValueError`` names the line."""
    def to_csv(self) -> str: ...
    def flow(self, p_pa: float, u_v: float) -> float:
        """Mass flow (kg/s), bilinear."""
    def voltage(self, p_pa: float, q_kg_s: float) -> tuple[float, str]:
        """Voltage (V) for a flow at a pressure, and ``exact``/``saturated_low``/``saturated_high``/``invalid_input``."""
    def arrays(self) -> tuple["numpy.typing.NDArray[numpy.float64]", "numpy.typing.NDArray[numpy.float64]", "numpy.typing.NDArray[numpy.float64]"]: ...

class Backstepping:
    """[Abry16] controller (16)-(32) from ``pneu.params.BacksteppingParams`` JSON; see ``pneu.Backstepping``."""

    def __new__(cls, params_json: str, table: FlowTable | None = None, single_valve: bool = False) -> Self: ...
    def step(self, position_m: float, velocity_m_s: float, pressure_p_pa: float, pressure_n_pa: float, ref_position_m: float = 0.0, ref_velocity_m_s: float = 0.0, ref_acceleration_m_s2: float = 0.0, ref_jerk_m_s3: float = 0.0, ref_stiffness_n_per_m: float = 3e5, ref_stiffness_rate_n_per_m_s: float = 0.0) -> BacksteppingOutput:
        """One sample (SI, absolute Pa); bad measurements give the safe command and ``fault_bits``."""
    def step_many(self, position_m: "numpy.typing.NDArray[numpy.float64]", velocity_m_s: "numpy.typing.NDArray[numpy.float64]", pressure_p_pa: "numpy.typing.NDArray[numpy.float64]", pressure_n_pa: "numpy.typing.NDArray[numpy.float64]", ref_position_m: "numpy.typing.NDArray[numpy.float64]", ref_velocity_m_s: "numpy.typing.NDArray[numpy.float64]", ref_acceleration_m_s2: "numpy.typing.NDArray[numpy.float64]", ref_jerk_m_s3: "numpy.typing.NDArray[numpy.float64]", ref_stiffness_n_per_m: "numpy.typing.NDArray[numpy.float64]", ref_stiffness_rate_n_per_m_s: "numpy.typing.NDArray[numpy.float64]", out: dict[str, "numpy.typing.NDArray[numpy.float64]"] | None = None) -> dict[str, "numpy.typing.NDArray[numpy.float64]"]:
        """A whole log in one call (GIL released), into ``out``'s arrays when given."""
    def set_tuning(self, kcl_n_per_m: float, bcl_n_s_per_m: float | None = None) -> None:
        """Change ``(Kcl, Bcl)`` between samples, validated by (43)."""
    def reset(self) -> None: ...
    @property
    def kcl_n_per_m(self) -> float: ...
    @property
    def bcl_n_s_per_m(self) -> float: ...
    @property
    def z3i_n_s(self) -> float: ...
    @property
    def force_gains(self) -> tuple[float, float]:
        """``(C3, Ki)`` in use (1/s, 1/s²): the parameters', or the force-gain budget's at the
        current tuning ((27)-(29))."""

@final
class PredictiveOutput:
    """One [Zheng16] predictive period: each chamber's valve (1 supply, 0 closed, -1 exhaust)
    and the fault flags."""

    valve_a: int
    valve_b: int
    fault_bits: int

@final
class PidSpringOutput:
    """One [Zheng16] PID spring sample: the normalised valve command in [-1, 1], its voltage
    (V), the desired and measured pneumatic force (N), the fault flags."""

    command: float
    voltage_v: float
    desired_force_n: float
    force_n: float
    fault_bits: int

class PredictiveController:
    """[Zheng16] predictive on/off valve controller."""

    def __new__(cls, params_json: str) -> Self: ...
    def update(self, position_m: float, velocity_m_s: float, pressure_p_pa: float, pressure_n_pa: float, spring_stiffness_n_per_m: float, spring_equilibrium_m: float) -> PredictiveOutput:
        """One control period: the valves (1 supply, 0 closed, -1 exhaust) and the faults."""
    def target_masses_kg(self) -> tuple[float, float]: ...
    def mass_estimates_kg(self) -> tuple[float, float] | None:
        """The energy-balance mass estimates ``(ma, mb)`` (kg), or ``None`` (isothermal model,
        or before the first sample)."""

class PidSpring:
    """[Zheng16] PID force-loop spring."""

    def __new__(cls, params_json: str) -> Self: ...
    def step(self, position_m: float, velocity_m_s: float, pressure_p_pa: float, pressure_n_pa: float, spring_stiffness_n_per_m: float, spring_equilibrium_m: float) -> PidSpringOutput:
        """One sample: the valve command, its voltage, the desired and measured force, faults."""

class Predictor:
    """Chamber pressure predictor, [Zheng16] (20), (27)-(32)."""

    def __new__(cls, params_json: str) -> Self: ...
    def predict(self, p0_pa: float, volume_m3: float, volume_rate_m3_s: float, valve: str, horizon_s: float) -> float: ...

class Spring:
    """Single-rod cylinder as a spring, [Zheng16] (1)-(19)."""

    def __new__(cls, params_json: str) -> Self: ...
    def masses_for(self, k_n_per_m: float, xe_m: float, x_now_m: float = 0.0, at: str = "equilibrium") -> tuple[float, float]: ...
    def stiffness(self, ma_kg: float, mb_kg: float, x_m: float) -> float: ...
    def equilibrium(self, ma_kg: float, mb_kg: float) -> float: ...
    def force(self, ma_kg: float, mb_kg: float, x_m: float) -> float: ...

def nozzle_mass_flow(area_m2: float, p1_pa: float, p2_pa: float, params_json: str | None = None) -> float:
    """Signed mass flow (kg/s) from ``p1_pa`` to ``p2_pa``, [Zheng16] (21)-(26)."""

def at_transform(v0_m3: float, vp_m3: float, vn_m3: float, qm_p_kg_s: float, qm_n_kg_s: float) -> tuple[float, float]:
    """``(qmA, qmT)``, [Abry16] (7)-(8)."""

def at_inverse(v0_m3: float, vp_m3: float, vn_m3: float, qm_a_kg_s: float, qm_t_kg_s: float) -> tuple[float, float]:
    """``(qmP, qmN)``, [Abry16] (32)."""

@final
class Replayer:
    """A log resampled to a bench's controller period, ready to replay on variants of the
    bench (``pneu_sim::identify::replay``); what :func:`pneu.identify` fits with."""

    def __new__(
        cls,
        bench_json: str,
        path: str | os.PathLike[str] | None = None,
        trace: Trace | None = None,
        columns: list[tuple[str, str]] | None = None,
        segment_s: float = 0.5,
        drive: str | None = None,
        velocity_window_s: float = 0.004,
    ) -> Self: ...
    def issues(self) -> tuple[list[str], int]:
        """What was wrong in the log (the first 50), and how many issues there were."""
    def weights(self) -> list[tuple[str, float]]:
        """The compared signals and their residual scales (SI)."""
    def drive(self) -> str:
        """``"force"`` or ``"motion"``."""
    def has_force(self) -> bool:
        """``True`` when the log has the load force."""
    def segments(self) -> "numpy.typing.NDArray[numpy.uint32]":
        """The free-running segment of each sample."""
    def period_s(self) -> float:
        """The resampled log's period (s): the bench's controller period."""
    def samples(self) -> tuple[int, int]:
        """Samples, and valid ones."""
    def residuals(self, paths: list[str], values: list[float]) -> "numpy.typing.NDArray[numpy.float64]":
        """Weighted residuals with the bench numbers at ``paths`` set to ``values``."""
    def residuals_many(
        self, paths: list[str], values: "numpy.typing.NDArray[numpy.float64]", threads: int
    ) -> "numpy.typing.NDArray[numpy.float64]":
        """Residuals for each row of ``values``, on ``threads`` threads."""
    def run(self, paths: list[str], values: list[float]) -> dict[str, Any]:
        """The replay: ``time_s``, ``valid``, ``recorded``, ``simulated``, ``errors``."""
    def force_balance(self, half_window_s: float = 0.01) -> ForceBalance:
        """The log's friction force balance (``pneu_sim::identify::friction``)."""
    def bench_toml(self, paths: list[str], values: list[float]) -> str:
        """The bench with the numbers set, validated, as TOML."""

@final
class ForceBalance:
    """A log's friction force balance, with the fitting interface of :class:`Replayer`."""

    def weights(self) -> list[tuple[str, float]]: ...
    def segments(self) -> "numpy.typing.NDArray[numpy.uint32]": ...
    def data(self) -> tuple["numpy.typing.NDArray[numpy.float64]", "numpy.typing.NDArray[numpy.float64]"]:
        """``(velocity_m_s, friction_n)`` of the used samples."""
    def min_speed_m_s(self) -> float: ...
    def residuals(self, paths: list[str], values: list[float]) -> "numpy.typing.NDArray[numpy.float64]": ...
    def residuals_many(
        self, paths: list[str], values: "numpy.typing.NDArray[numpy.float64]", threads: int
    ) -> "numpy.typing.NDArray[numpy.float64]": ...

def log_signals() -> tuple[list[str], str]:
    """The signals a log's columns may be mapped to, and the units they may be given in."""

def fit_parameters(bench_json: str, groups: list[str]) -> str:
    """The fit groups' parameters on a bench, as JSON."""

def identify_plan(bench_json: str, groups: list[str]) -> str:
    """The excitation scenario for the fit groups, as TOML."""

def fit_groups() -> list[str]:
    """The fit groups' names."""

def fit_flow_table(
    path: str | os.PathLike[str],
    columns: list[tuple[str, str]] | None = None,
    neutral_voltage_v: float = 5.0,
    atmosphere_pa: float = 101325.0,
) -> tuple[FlowTable, str]:
    """A measured characterisation projected onto a valid flow table, and the report (JSON)."""

def read_flow_table(
    path: str | os.PathLike[str],
    columns: list[tuple[str, str]] | None = None,
    neutral_voltage_v: float = 5.0,
    atmosphere_pa: float = 101325.0,
) -> tuple[FlowTable, list[str]]:
    """A flow-table CSV in any column order and delimiter, validated as it is, and the file's
    columns it matched (pressure, voltage, mass flow)."""

@final
class BatchBench:
    """``n`` copies of a bench stepped together (``pneu_sim::batch``); see :class:`pneu.BatchBench`."""

    def __new__(cls, bench_json: str, n: int, threads: int | None = None) -> BatchBench: ...
    @property
    def n(self) -> int: ...
    @property
    def sample_period_s(self) -> float: ...
    @property
    def command_kind(self) -> str: ...
    @property
    def command_names(self) -> list[str]: ...
    @property
    def observation_names(self) -> list[str]: ...
    def reset(self, seed: int, position_m: list[float]) -> numpy.typing.NDArray[numpy.float64]: ...
    def reset_lane(self, i: int, seed: int, position_m: float) -> None: ...
    def step(
        self, commands: numpy.typing.NDArray[numpy.float64], force_n: numpy.typing.NDArray[numpy.float64] | None = None
    ) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.uint8]]: ...

MAX_DESIGN_GRID: int
PREVIEW_ROWS: int
"""Most Kcl values (and most Bcl factors) of one design map."""
MAX_TEXT_BYTES: int
"""The largest bench, scenario, catalogue or flow-table text pneu reads (bytes)."""

def fmu_binary_available() -> bool:
    """Whether this build carries the FMU library (a pip-installed package does)."""

def export_fmu(bench: BuiltBench, path: str, kind: str, date: str, motion: ParsedScenario | None = None) -> None:
    """Writes the FMU ``kind`` (``"bench"`` or ``"controller"``) of ``bench`` to ``path``
    atomically; see :func:`pneu.export_fmu`.

    Raises
    ------
    ValueError
        For a bench or motion the FMU cannot carry, or an unwritable path.
    """

def scenario_inputs(
    scenario: ParsedScenario, bench: BuiltBench
) -> tuple[numpy.typing.NDArray[numpy.float64], dict[str, numpy.typing.NDArray[numpy.float64]]]:
    """The scenario's inputs at every controller sample; see :func:`pneu.scenario_inputs`."""
