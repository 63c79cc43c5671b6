"""Result objects in the habits of python-control's ``TimeResponseData``: labelled signals
with units, ``.to_pandas()`` (pandas optional) and ``.plot()`` (matplotlib optional)."""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterator, Union

import numpy as np

from pneu import _pneu
from pneu.report import Record

if TYPE_CHECKING:
    from pneu.files import Bench, Scenario

PathLike = Union[str, "os.PathLike[str]"]

def unit_of(name: str) -> str:
    """The unit a signal name's suffix declares (``position_m`` -> ``m``), or ``""``
    (``pneu_sim::record::trace::unit_of``, which the MCAP schemas use too)."""
    return str(_pneu.unit_of(name))


@dataclasses.dataclass(frozen=True)
class Signal:
    """One recorded signal: name, unit, log group."""

    name: str
    unit: str
    group: str


class SimResult:
    """A simulation run, in the habits of python-control's ``TimeResponseData`` and of a
    pandas ``DataFrame``.

    - ``time`` (alias ``time_s``): the sample times (s), one row per controller sample.
    - ``run["position_m"]``: any signal as a float64 array; ``signals`` lists them with unit
      and group; every name ends in its unit (``_m``, ``_pa`` absolute, ``_n_per_m``, ...).
    - ``outputs``/``output_labels``: what the controller measured (``meas_*``);
      ``states``/``state_labels``: the plant's state (position, velocity, pressures,
      temperatures, forces); ``inputs``/``input_labels``: the commands sent to the valves.
      Each is a ``(signals, samples)`` array, as in python-control.
    - ``len(run)`` is the number of samples and ``iter(run)`` gives the signal names, as for
      a DataFrame; ``keys()``/``items()`` as for a dict.
    - ``to_pandas()``, ``plot()``, ``save_mcap()``, ``save_csv()``; it pickles.
    """

    def __init__(self, trace: _pneu.Trace, label: str = "") -> None:
        self.trace = trace
        self.label = label
        self._arrays = trace.arrays()
        self.time_s: np.ndarray = self._arrays["time_s"]
        self.signals = [Signal(n, unit_of(n), g) for n, g in zip(trace.names(), trace.groups())]
        #: the run's report (metrics of its windows, notes, bench and scenario hashes), its
        #: fields as attributes (``report.runs[0].max_abs_dkcl_pct``); ``to_dict()`` for JSON
        self.report: Record = Record({})

    # python-control's names
    @property
    def time(self) -> np.ndarray:
        """Sample times (s)."""
        return self.time_s

    def _group(self, group: str) -> list[str]:
        return [s.name for s in self.signals if s.group == group]

    @property
    def output_labels(self) -> list[str]:
        """Names of the measured signals (what the controller saw)."""
        return self._group("measurement")

    @property
    def outputs(self) -> np.ndarray:
        """The measured signals, ``(len(output_labels), len(run))``."""
        return np.array([self._arrays[n] for n in self.output_labels])

    @property
    def state_labels(self) -> list[str]:
        """Names of the plant's state signals."""
        return self._group("state")

    @property
    def states(self) -> np.ndarray:
        """The plant's state signals, ``(len(state_labels), len(run))``."""
        return np.array([self._arrays[n] for n in self.state_labels])

    @property
    def input_labels(self) -> list[str]:
        """Names of the command signals (valve voltages or positions)."""
        return self._group("command")

    @property
    def inputs(self) -> np.ndarray:
        """The commands sent, ``(len(input_labels), len(run))``."""
        return np.array([self._arrays[n] for n in self.input_labels])

    def units(self) -> dict[str, str]:
        """``{signal name: unit}``, ``time_s`` included."""
        return {"time_s": "s", **{s.name: s.unit for s in self.signals}}

    def __getitem__(self, name: str) -> np.ndarray:
        if not isinstance(name, str):
            raise TypeError(f"index a SimResult by signal name (one of run.keys()), not {type(name).__name__}; "
                            "for sample i use run[name][i]")
        try:
            return self._arrays[name]
        except KeyError:
            raise KeyError(f"no signal {name!r} in this run; it has {', '.join(self.keys())}") from None

    def __contains__(self, name: object) -> bool:
        return name in self._arrays

    def __len__(self) -> int:
        return len(self.time_s)

    def __iter__(self) -> Iterator[str]:
        return iter(self.keys())

    def keys(self) -> list[str]:
        """Signal names, ``time_s`` first."""
        return ["time_s", *(s.name for s in self.signals)]

    def items(self) -> Iterator[tuple[str, np.ndarray]]:
        """``(name, array)`` pairs, ``time_s`` first."""
        return ((n, self._arrays[n]) for n in self.keys())

    def __repr__(self) -> str:
        n = len(self)
        span = f", t = {self.time_s[0]:g} .. {self.time_s[-1]:g} s" if n else ""
        groups: dict[str, int] = {}
        for s in self.signals:
            groups[s.group] = groups.get(s.group, 0) + 1
        g = ", ".join(f"{k} {v}" for k, v in groups.items())
        return f"<SimResult {self.label!r}: {n} samples{span}; {len(self.signals)} signals ({g})>"

    def __reduce__(self) -> tuple[Any, ...]:
        cols = [(s.name, self._arrays[s.name]) for s in self.signals]
        return (_restore, (self.label, self.report.to_dict(), self.time_s, cols))

    def to_pandas(self) -> Any:
        """A ``pandas.DataFrame`` indexed by ``time_s``, one column per signal; the units are
        in ``df.attrs["units"]`` (``{column: unit}``). Needs the ``pandas`` extra."""
        from pneu._optional import require

        pd: Any = require("pandas", "SimResult.to_pandas")

        df = pd.DataFrame({s.name: self._arrays[s.name] for s in self.signals}, index=pd.Index(self.time_s, name="time_s"))
        df.attrs["units"] = self.units()
        df.attrs["label"] = self.label
        return df

    def plot(self, names: list[str] | None = None, ax: Any = None) -> Any:
        """Plot signals against time, one axis per unit (needs the ``plot`` extra); returns the axes."""
        from pneu._optional import require

        plt: Any = require("matplotlib.pyplot", "SimResult.plot")

        names = names or ["position_m"]
        units = sorted({unit_of(n) for n in names})
        if ax is None:
            _, ax = plt.subplots(len(units), 1, sharex=True, squeeze=False)
            ax = ax[:, 0]
        for a, u in zip(ax, units):
            for n in names:
                if unit_of(n) == u:
                    a.plot(self.time_s, self[n], label=n)
            a.set_ylabel(f"[{u}]" if u else "[-]")
            a.legend(loc="best")
        ax[-1].set_xlabel("t [s]")
        if self.label:
            ax[0].set_title(self.label)
        return ax

    def save(
        self, path: PathLike, metadata: dict[str, str] | None = None, every: int = 1, format: str | None = None
    ) -> None:
        """Write the run to ``path`` (atomically) in ``format``: ``"csv"``, ``"mcap"`` (JSON
        messages), ``"mcap-cdr"`` (ROS 2 CDR messages, see :meth:`save_mcap`) or ``"jsonl"``
        (JSON Lines), by default the file's extension. ``metadata`` (e.g. the bench
        and scenario as TOML) goes where the format has room for it (MCAP's ``pneu`` record);
        ``every`` keeps every n-th sample. An unknown format is a ``ValueError`` listing them."""
        fmt = format if format is not None else Path(path).suffix.lstrip(".").lower()
        self.trace.save(os.fspath(path), fmt, metadata, every)

    def save_mcap(
        self, path: PathLike, metadata: dict[str, str] | None = None, every: int = 1, encoding: str = "json"
    ) -> None:
        """Write the run as MCAP (atomically, zstd chunks); ``metadata`` (e.g. the bench and
        scenario as TOML) goes into its ``pneu`` metadata record beside the version and units;
        ``every`` keeps every n-th sample. ``encoding`` is that of the messages: ``"json"``,
        or ``"cdr"`` (a ROS 2 ``float64`` per signal: the values bit for bit, NaN included,
        and several times faster to write, for long runs)."""
        self.save(path, metadata, every, format=mcap_format(encoding))

    def save_csv(self, path: PathLike, every: int = 1) -> None:
        """Write the run as CSV (atomically), every ``every``-th sample."""
        self.save(path, None, every, format="csv")


def _restore(label: str, report: dict[str, Any], time_s: np.ndarray, cols: list[tuple[str, np.ndarray]]) -> SimResult:
    """Unpickles a :class:`SimResult` (a Rust trace rebuilt from its columns)."""
    r = SimResult(_pneu.Trace.from_columns(time_s.tolist(), [(n, c.tolist()) for n, c in cols]), label)
    r.report = Record(report)
    return r


def _scenario_and_bench(scenario: Union["Scenario", PathLike],
                        bench: Union["Bench", PathLike, None]) -> tuple["Scenario", "Bench"]:
    """The scenario and bench objects of a run; without a bench, a shipped scenario's own."""
    from pneu.files import as_bench, as_scenario

    sc = as_scenario(scenario)
    if bench is None:
        name = _pneu.default_bench(str(scenario)) if isinstance(scenario, str) else None
        if name is None:
            raise ValueError(f"give a bench for scenario {sc['name']!r} (pneu.bench_names() lists the shipped ones)")
        bench = name
    return sc, as_bench(bench)


def simulate(
    scenario: Union["Scenario", PathLike],
    bench: Union["Bench", PathLike, None] = None,
    *,
    allow_infeasible: bool = False,
    kcl_n_per_m: float | None = None,
    bcl_n_s_per_m: float | None = None,
    strict: bool = False,
    controller: Any = None,
) -> SimResult:
    """Run ``scenario`` on ``bench``. Each is a shipped name, a ``.toml`` path or an object
    (:class:`pneu.Bench`, :class:`pneu.Scenario`); without a bench, a shipped scenario runs on
    the bench ``pneu reproduce`` uses for it. ``kcl_n_per_m`` (and ``bcl_n_s_per_m``, default
    the (43) minimum) replace the scenario's tuning schedule. A scenario beyond the bench's
    force, stiffness or stroke is refused with ``ValueError`` unless ``allow_infeasible``.
    The report's ``warnings`` judge the run (a window far from its ``Kcl``, a limit cycle);
    with ``strict`` a run with any raises :class:`StrictRunError`, which holds the result.
    ``controller``: an object of the :mod:`pneu.controllers` protocol runs in place of the
    bench's controller (the scenario's tuning goes to its optional ``set_tuning``); if it fails
    the run stops there and :class:`ControllerError` holds the result so far."""
    sc, b = _scenario_and_bench(scenario, bench)
    stopped = None
    if controller is None:
        report, trace = _pneu.simulate(sc._handle(), b._handle(), allow_infeasible, kcl_n_per_m, bcl_n_s_per_m)
    else:
        report, trace, stopped, cause = _pneu.simulate_with(sc._handle(), b._handle(), controller, allow_infeasible,
                                                            kcl_n_per_m, bcl_n_s_per_m)
    r = SimResult(trace, sc["name"])
    r.report = Record(json.loads(report))
    if stopped is not None:
        raise ControllerError(r, *stopped) from cause
    warnings = [w for run in r.report["runs"] for w in run["warnings"]]
    if strict and warnings:
        raise StrictRunError(r, warnings)
    return r


@dataclasses.dataclass
class LoggedRun:
    """A run streamed to its log files by :func:`simulate_to_logs`.

    - ``report``: the run's report, the one :func:`simulate` gives, bit for bit;
    - ``preview``: a :class:`SimResult` of every row of a run of up to ``pneu.PREVIEW_ROWS``
      rows (50 000: 100 s at 500 Hz), of every n-th row of a longer one (for its figure);
    - ``rows``: the rows the run recorded (every controller sample);
    - ``kept_rows``: the rows held in memory to measure it (its measure windows and its
      last 30 s), whatever its length."""

    report: Record
    preview: SimResult
    rows: int
    kept_rows: int


# the output format of each MCAP message encoding (pneu_sim::record::mcap)
MCAP_ENCODINGS = {"json": "mcap", "cdr": "mcap-cdr"}


def mcap_format(encoding: str) -> str:
    """The output format (``"mcap"`` or ``"mcap-cdr"``) of the MCAP message ``encoding``
    (``"json"`` or ``"cdr"``); any other is a ``ValueError`` that lists them."""
    if encoding not in MCAP_ENCODINGS:
        raise ValueError(f"MCAP encoding {encoding!r}: one of {', '.join(MCAP_ENCODINGS)}")
    return MCAP_ENCODINGS[encoding]


def simulate_to_logs(
    scenario: Union["Scenario", PathLike],
    bench: Union["Bench", PathLike, None] = None,
    logs: "dict[PathLike, int] | None" = None,
    *,
    metadata: dict[str, str] | None = None,
    log_rate_hz: float | None = None,
    allow_infeasible: bool = False,
    kcl_n_per_m: float | None = None,
    bcl_n_s_per_m: float | None = None,
    strict: bool = False,
    mcap_encoding: str = "json",
) -> LoggedRun:
    """Run ``scenario`` on ``bench`` (as :func:`simulate`) with its rows streamed to log files
    as it runs, so that memory stays bounded whatever the duration (a 1-hour run). ``logs``
    maps each path to the n of every n-th row it gets (1: all); its format is its extension
    (``.mcap``, ``.csv``, ``.jsonl``), and ``mcap_encoding`` that of the MCAP logs' messages
    (``"json"`` or ``"cdr"``, see :meth:`SimResult.save_mcap`); ``log_rate_hz`` gives every
    log about that many rows a second instead. ``metadata`` goes where a format has room for it (MCAP's
    ``pneu`` record). Each file is written atomically and is in place only when the run
    succeeds. With ``strict``, a run with warnings raises :class:`StrictRunError` (its
    ``result`` is the preview, with the report), after its logs are written."""
    sc, b = _scenario_and_bench(scenario, bench)
    mcap = mcap_format(mcap_encoding)

    def format_of(p: PathLike) -> str:
        ext = Path(p).suffix.lstrip(".").lower()
        return mcap if ext == "mcap" else ext

    files = [(os.fspath(p), format_of(p), int(every)) for p, every in (logs or {}).items()]
    report, preview, rows, kept = _pneu.simulate_logged(sc._handle(), b._handle(), files, metadata, log_rate_hz,
                                                        allow_infeasible, kcl_n_per_m, bcl_n_s_per_m)
    r = SimResult(preview, sc["name"])
    r.report = Record(json.loads(report))
    warnings = [w for run in r.report["runs"] for w in run["warnings"]]
    if strict and warnings:
        raise StrictRunError(r, warnings)
    return LoggedRun(r.report, r, rows, kept)


class ControllerError(RuntimeError):
    """A run whose Python controller (:mod:`pneu.controllers`) failed at ``sample``
    (0-based, at ``time_s`` s), for ``reason``. ``result`` is the run up to the sample before,
    with its report."""

    def __init__(self, result: SimResult, sample: int, time_s: float, reason: str) -> None:
        super().__init__(f"{result.label}: the controller failed at sample {sample} (t = {time_s} s): {reason}")
        self.result = result
        self.sample = sample
        self.time_s = time_s
        self.reason = reason


class StrictRunError(RuntimeError):
    """A run with ``strict=True`` that finished with warnings. Nothing is lost: ``result`` is
    the run's :class:`SimResult` (trace and report), ``warnings`` the report's warnings."""

    def __init__(self, result: SimResult, warnings: list[str]) -> None:
        super().__init__(f"{result.label}: " + "; ".join(warnings))
        self.result = result
        self.warnings = warnings


def sweep_kcl(kcl_n_per_m: list[float], workers: int | None = None) -> list[tuple[float, SimResult]]:
    """[Abry16] test 6 (Fig. 16) at each closed-loop stiffness: ``(dKcl %, result)`` per
    point, in input order. Runs in parallel threads (each run releases the GIL), with a
    progress bar when tqdm is installed and stderr is a terminal."""
    import concurrent.futures

    from pneu import progress
    from pneu.files import Bench, Scenario

    sc, b = Scenario.load("abry16_test6"), Bench.load("abry16_realistic")
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(simulate, sc, b, kcl_n_per_m=float(k)) for k in kcl_n_per_m]
        for _ in progress.bar(concurrent.futures.as_completed(futures), "abry16_test6", "run", len(futures)):
            pass
    out = []
    for f, k in zip(futures, kcl_n_per_m):
        r = f.result()
        r.label = f"abry16_test6@{k:g}"
        out.append((r.report["runs"][0]["stiffness"][0]["dkcl_pct"], r))
    return out


@dataclasses.dataclass(frozen=True)
class StiffnessMeasure:
    """One closed-loop stiffness measurement of an [Abry16] test, eq. (52)-(53)."""

    label: str | None
    kcl_n_per_m: float | None
    fext_n: float
    kpneu_n_per_m: float
    deflection_m: float
    kclm_n_per_m: float
    dkcl_pct: float | None
    #: ``Kclm`` from the bench's instruments (the position sensor, the motor's force) on the same windows
    kclm_lab_n_per_m: float | None
    #: ΔKcl (53) of ``kclm_lab_n_per_m`` (%)
    dkcl_lab_pct: float | None
    paper_dkcl_pct: float | None
    paper_qma_peak_g_per_s: float | None
    z3_peak_pct_of_fext: float | None
    qma_peak_g_per_s: float | None
    overshoot_pct: float
    settling_time_s: float


@dataclasses.dataclass(frozen=True)
class SpringMetrics:
    """Metrics of a [Zheng16] run."""

    valve_cycles: list[int]
    valve_activity_per_s: float
    valve_duty: float
    force_rms_error_n: float
    force_max_error_n: float
    hysteresis_area_j: float
    supply_air_g: float
    target_mass_error_pct: list[list[float]]


@dataclasses.dataclass(frozen=True)
class ScenarioReport:
    """A paper table on its shipped benches: the main run's metrics as dataclasses, the whole
    report (every run, the paper's claims, versions and content hashes) as ``summary``."""

    name: str
    summary: dict[str, Any]
    stiffness: list[StiffnessMeasure]
    spring: SpringMetrics | None
    runs: list[SimResult]


def reproduce(name: str) -> ScenarioReport:
    """Runs one of ``pneu.scenario_names()`` with the paper's values beside ours."""
    text, traces = _pneu.run_scenario(name)
    s = json.loads(text)
    main = s["runs"][0]
    rows = [StiffnessMeasure(**r) for r in main["stiffness"]]
    spring = SpringMetrics(**main["spring"]) if main["spring"] else None
    return ScenarioReport(name, s, rows, spring, [SimResult(t, label) for label, t in traces])
