"""Identification: from a recorded log of an actuator to a bench that predicts it.

``pneu.identify(log, bench, fit=["friction", "valve"])`` fits the chosen parameter groups of a
bench to a recorded log (position, chamber pressures, valve commands and, where there is one,
the load force), with SciPy's ``least_squares`` (trust-region reflective, inside each
parameter's physical bounds) driving pneu's simulator. Two stages:

1. **friction** from the force balance along the recorded motion
   (``pneu_sim::identify::friction``): ``M*a = Fp - Fext - Ff(v)`` with ``v``, ``a`` from a
   Savitzky-Golay fit of the position, fitted where the piston moves;
2. **everything else** (dead volumes, heat exchange, valve gain, overlap and bandwidth,
   leakage, switching times, discharge coefficient) by minimising the *replay* error: the
   bench's plant driven open loop by the recorded valve commands and load, in segments that
   restart from the measured states (``pneu_sim::identify::replay``), against the recorded
   position and pressures; friction is held at the first stage's values.

Why two stages: an open-loop piston amplifies the noise of the states each replay segment
starts from through its stick-slip dynamics, and that error depends on the friction
parameters. Fitted by the replay, the viscous coefficient and the Stribeck velocity came out
4-20 % off on the [Abry16] bench's excitation; by the force balance, within 3 %. The other
parameters act on the pressures, which the replay predicts to the sensor noise.

Why ``least_squares`` on the simulator: the weighted residuals are smooth in every fitted
parameter, so Gauss-Newton converges in a few Jacobians, and the Jacobian gives the
intervals. Each evaluation is one run of pneu's simulator (a 40 s log in about 30 ms); the
Jacobian's columns run in parallel on ``threads`` threads in Rust.

The statistics, from the Jacobian ``J`` at the solution:
- residuals are weighted twice: first by the bench's sensor noise, then each signal scaled to
  unit RMS at the first solution (how well the replay predicts a signal sets its weight);
- the covariance is cluster-robust ("sandwich"), ``A⁻¹ (Σ_g J_gᵀ r_g r_gᵀ J_g) A⁻¹`` with
  ``A = JᵀJ``, over the replay's free-running segments (the force balance's 0.2 s blocks):
  residuals within a segment share the error of its start, across signals too, while
  segments are nearly independent. A plain ``s² A⁻¹`` would take correlated residuals for
  independent ones and give intervals several times too narrow;
- a systematic term: each stage is fitted a second time with its method's setting changed
  (the friction filter 10 -> 14 ms; the replay segment doubled), and the difference is added
  in quadrature as one more standard deviation;
- 95 % intervals ``value ± 1.96 σ``;
- on request (``bootstrap=B``), a *segment (cluster) bootstrap* beside them: the clusters of
  the sandwich (the replay's segments, the force balance's blocks) drawn with replacement,
  each drawn ``c`` times weighting its residuals by ``√c``, and every stage fitted again from
  the fitted values ``B`` times, with the friction refit carried into the replay stage. The
  two stages' clusters are drawn independently: they rest on different sensors (force and
  acceleration, pressures and position). The refits' spread is the estimator's scatter on
  this log without the linearisation, so a parameter near a bound or with a curved cost
  shows it; their mean minus the fit estimates the estimator's bias from its nonlinearity.
  The interval is the basic bootstrap one, ``[2v - q97.5, 2v - q2.5]``, scaled about its
  centre to carry the systematic term in quadrature. It costs ``B`` fits without their
  systematic refits (each about half the first fit's time). It does not see a bias the log
  cannot show (the method's own, for example a reset from a noisy sample): that is what the
  systematic term and the coverage campaign (``benches/python/coverage_campaign.py``) are for;
- a parameter is *not identifiable from this log* when its interval is wider than ±50 % of
  its value, or its correlation with another fitted parameter of the same stage exceeds 0.99
  in magnitude, or the log does not depend on it. Such a parameter keeps the bench's value in
  the fitted bench, and the report says so.
"""

from __future__ import annotations

import json
import math
import io
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence, Union

import numpy as np

from pneu import _pneu
from pneu.files import Bench, PathLike, _column_pairs, as_bench, as_path, is_file_object

#: the fit groups (``pneu_sim::identify::subsets``)
GROUPS: tuple[str, ...] = tuple(_pneu.fit_groups())

#: a relative 95 % half-width above which a parameter is reported not identifiable
MAX_RELATIVE_CI = 0.5
#: a correlation magnitude above which both parameters are reported not identifiable
MAX_CORRELATION = 0.99
#: the force balance's filter half-widths (s): the fit's, and the check's
FRICTION_WINDOW_S = (0.010, 0.014)
#: parameters that act in whole controller periods (scanned, not differentiated)
QUANTISED = frozenset({"valves.delay_s"})


def _from_force_balance(q: dict[str, Any]) -> bool:
    """Whether fit parameter ``q`` is fitted from the force balance (the friction group) and
    not from the replay: the one place that splits the two methods."""
    return bool(q["paths"][0].startswith("friction."))
#: the fewest bootstrap replicates that give a 95 % interval (its 2.5 and 97.5 percentiles
#: lie between refits), and the most
BOOTSTRAP_RANGE = (20, 2000)


@dataclass(frozen=True)
class Replay:
    """A log replayed on a bench (:func:`replay`): per compared signal the recorded and the
    simulated values, and ``errors[signal] = (rms, peak)`` (SI)."""

    time_s: np.ndarray
    recorded: dict[str, np.ndarray]
    simulated: dict[str, np.ndarray]
    errors: dict[str, tuple[float, float]]

    def plot(self, path: PathLike) -> Path:
        """The recorded and replayed signals overlaid, with the error below each (PNG; needs
        matplotlib)."""
        from pneu import plot

        return plot.replay({"time_s": self.time_s, "recorded": self.recorded, "simulated": self.simulated}, None,
                           Path(path))


def _replayer(log: Any, bench: Bench, columns: dict[str, str] | None, segment_s: float, drive: str | None) -> Any:
    cols = _column_pairs(columns)
    if isinstance(log, (str, os.PathLike)):
        return _pneu.Replayer(bench._json(), path=os.fspath(log), columns=cols, segment_s=segment_s, drive=drive)
    if hasattr(log, "trace"):
        return _pneu.Replayer(bench._json(), trace=log.trace, columns=cols, segment_s=segment_s, drive=drive)
    if is_file_object(log):
        data = log.read()
        data = data.encode() if isinstance(data, str) else data
        name = getattr(log, "name", "")
        suffix = ".mcap" if data[:5] == b"\x89MCAP" else ".csv"
        if isinstance(name, str) and os.path.isfile(name):
            return _replayer(name, bench, columns, segment_s, drive)
        with as_path(io.BytesIO(data), suffix) as p:
            return _pneu.Replayer(bench._json(), path=p, columns=cols, segment_s=segment_s, drive=drive)
    raise TypeError(f"log: give a CSV or MCAP path, an open file or a pneu.SimResult, not {type(log).__name__}")


def replay(log: Any, bench: Union[Bench, PathLike], *, columns: dict[str, str] | None = None, segment_s: float = 0.2,
           drive: str | None = None) -> Replay:
    """Replay a recorded ``log`` (a CSV or MCAP path, or a :class:`pneu.SimResult`) on
    ``bench``: its plant driven open loop by the log's valve commands and load, in segments of
    ``segment_s`` restarted from the measured states, against the recorded position and
    pressures. How well a bench predicts a log it was not fitted to."""
    d = _replayer(log, as_bench(bench), columns, segment_s, drive).run([], [])
    return Replay(d["time_s"], dict(d["recorded"]), dict(d["simulated"]), {k: tuple(v) for k, v in d["errors"].items()})


def _groups(fit: Union[str, Sequence[str]]) -> list[str]:
    g = [s.strip() for s in fit.split(",")] if isinstance(fit, str) else [str(s) for s in fit]
    g = [s for s in g if s]
    if not g:
        raise ValueError(f"fit: name at least one group of {', '.join(GROUPS)}")
    return g


def plan(bench: Union[Bench, PathLike], fit: Union[str, Sequence[str]]) -> str:
    """The excitation scenario (TOML text) for the fit groups on ``bench``: valve pulses at
    three mean pressures, slow-to-fast moves, closed-valve compression, as the groups need
    (``pneu identify plan``). Run it on the hardware, log it, and identify from the log."""
    return str(_pneu.identify_plan(as_bench(bench)._json(), _groups(fit)))


@dataclass
class Parameter:
    """One fitted parameter (SI): the bench's value, the fitted one and its 95 % interval."""

    name: str
    paths: list[str]
    start: float
    value: float
    ci_low: float
    ci_high: float
    identifiable: bool
    reason: str = ""
    #: the segment bootstrap's 95 % interval and its bias estimate (mean refit minus
    #: ``value``), when one was asked for; ``None`` otherwise (and for a scanned dead time)
    boot_low: float | None = None
    boot_high: float | None = None
    boot_bias: float | None = None

    @property
    def written(self) -> float:
        """The value in the fitted bench: the fitted one, or the start when not identifiable."""
        return self.value if self.identifiable else self.start


@dataclass
class Identification:
    """The result of :func:`identify` (SI throughout)."""

    parameters: list[Parameter]
    #: correlation matrix of the fitted parameters, in the order of ``parameters``
    correlation: np.ndarray
    #: per compared signal, ``(rms, peak)`` of the replay error with the bench's values
    before: dict[str, tuple[float, float]]
    #: the same with the fitted values
    after: dict[str, tuple[float, float]]
    #: the fitted bench as complete TOML (non-identifiable parameters kept at the bench's value)
    bench_toml: str
    #: warnings: non-identifiable parameters, log issues, a fit that stopped early
    warnings: list[str]
    #: what was wrong in the log (the first 50) and how many issues in all
    log_issues: list[str]
    log_issue_count: int
    #: the fit's own record: evaluations, cost before and after, SciPy's message, seconds
    fit: dict[str, Any] = field(default_factory=dict)
    _replays: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def bench(self) -> Bench:
        """The fitted bench."""
        return Bench.from_toml(self.bench_toml, "fitted.toml")

    def value(self, name: str) -> float:
        """A fitted parameter's value by name (its first bench path)."""
        for p in self.parameters:
            if p.name == name or name in p.paths:
                return p.value
        raise KeyError(f"no fitted parameter {name!r}; fitted: {[p.name for p in self.parameters]}")

    def table(self) -> str:
        """The report as Markdown: parameters, replay errors, correlations, warnings."""
        boot = any(p.boot_low is not None for p in self.parameters)
        lines = [
            "| parameter | bench | fitted | 95 % interval | " + ("bootstrap 95 % | bootstrap bias | " if boot else "")
            + "identifiable |",
            "| --- | ---: | ---: | --- | " + ("--- | ---: | " if boot else "") + "--- |",
        ]
        for p in self.parameters:
            ok = "yes" if p.identifiable else f"**no**: {p.reason}"
            cells = ""
            if boot:
                cells = ("| — | — " if p.boot_low is None
                     else f"| [{p.boot_low:.4g}, {p.boot_high:.4g}] | {100 * (p.boot_bias or 0.0) / max(abs(p.value), 1e-300):+.2f} % ")
            lines.append(f"| {p.name} | {p.start:.4g} | {p.value:.4g} | [{p.ci_low:.4g}, {p.ci_high:.4g}] {cells}| {ok} |")
        lines += ["", "| replay error | before (RMS / peak) | after (RMS / peak) |", "| --- | ---: | ---: |"]
        for s in self.before:
            b, a = self.before[s], self.after[s]
            lines.append(f"| {s} | {_fmt(s, b[0])} / {_fmt(s, b[1])} | {_fmt(s, a[0])} / {_fmt(s, a[1])} |")
        n = len(self.parameters)
        if n > 1:
            lines += ["", "Correlations above 0.8 in magnitude:", ""]
            pairs = [
                f"- {self.parameters[i].name} / {self.parameters[j].name}: {self.correlation[i, j]:+.3f}"
                for i in range(n)
                for j in range(i + 1, n)
                if abs(self.correlation[i, j]) > 0.8
            ]
            lines += pairs or ["- none"]
        if self.warnings:
            lines += ["", "Warnings:", ""] + [f"- {w}" for w in self.warnings]
        return "\n".join(lines) + "\n"

    def to_dict(self) -> dict[str, Any]:
        """The report as plain data (what ``report.json`` holds)."""
        return {
            "parameters": [p.__dict__ | {"written": p.written} for p in self.parameters],
            "correlation": self.correlation.tolist(),
            "replay_error_before": self.before,
            "replay_error_after": self.after,
            "warnings": self.warnings,
            "log_issues": self.log_issues,
            "log_issue_count": self.log_issue_count,
            "fit": self.fit,
        }

    def write(self, out: PathLike) -> list[Path]:
        """Writes ``fitted.toml``, ``report.md``, ``report.json`` and ``replay.png`` (the
        before/after replay; needs matplotlib) into the folder ``out``; returns the paths."""
        d = Path(out)
        d.mkdir(parents=True, exist_ok=True)
        paths = [d / "fitted.toml", d / "report.md", d / "report.json"]
        _pneu.write_text(os.fspath(paths[0]), self.bench_toml)
        _pneu.write_text(os.fspath(paths[1]), self.table())
        _pneu.write_text(os.fspath(paths[2]), json.dumps(self.to_dict(), indent=1, default=float) + "\n")
        from pneu import plot

        paths.append(plot.replay(self._replays["before"], self._replays["after"], d / "replay.png"))
        return paths

    def __repr__(self) -> str:
        fitted = ", ".join(f"{p.name}={p.value:.4g}" + ("" if p.identifiable else " (n.i.)") for p in self.parameters)
        return f"Identification({fitted})"


def _fmt(signal: str, v: float) -> str:
    if signal.endswith("_m"):
        return f"{v * 1e6:.1f} µm"
    if signal.endswith("_pa"):
        return f"{v:.0f} Pa"
    return f"{v:.4g}"


class _Problem:
    """A least-squares problem: scaled parameters ``x = value / scale`` to the residuals of a
    provider (a ``Replayer`` or a ``ForceBalance``), with other bench numbers held at
    ``fixed``."""

    def __init__(self, provider: Any, params: list[dict[str, Any]], threads: int,
                 fixed: tuple[list[str], list[float]] = ([], []), resample: np.ndarray | None = None) -> None:
        self.rp = provider
        #: a bootstrap draw: each residual's weight ``√c`` (its cluster drawn ``c`` times)
        self.resample = resample
        self.params = params
        self.threads = threads
        self.paths = list(fixed[0]) + [p for q in params for p in q["paths"]]
        self.fixed = list(fixed[1])
        self.scale = np.array([abs(q["start"]) if q["start"] != 0 else max(q["lower"], 1e-9) for q in params])
        self.nfev = 0
        self.size = 0

    def values(self, x: np.ndarray) -> list[float]:
        v = x * self.scale
        return self.fixed + [float(v[i]) for i, q in enumerate(self.params) for _ in q["paths"]]

    def residuals(self, x: np.ndarray) -> np.ndarray:
        self.nfev += 1
        try:
            r = np.asarray(self.rp.residuals(self.paths, self.values(x)))
        except _pneu.SimulationError:
            # a trial point where the plant cannot be integrated: a cost the step is refused on
            r = np.full(self.size, 1e6) if self.size else np.full(1, 1e6)
        self.size = len(r)
        return r * self.resample if self.resample is not None and len(r) == len(self.resample) else r

    def jacobian(self, x: np.ndarray, hi: np.ndarray, r0: np.ndarray) -> np.ndarray:
        """Forward differences (0.1 % of each scaled value, stepping inward at a bound), the
        columns on the threads at once."""
        h = 1e-3 * np.maximum(np.abs(x), 1e-2)
        step = np.where(x + h <= hi, h, -h)
        rows = np.array([self.values(x + step[i] * np.eye(len(x))[i]) for i in range(len(x))])
        self.nfev += len(x)
        try:
            rs = np.asarray(self.rp.residuals_many(self.paths, rows, self.threads))
            if self.resample is not None:
                rs = rs * self.resample[None, :]
        except _pneu.SimulationError:
            rs = np.array([self.residuals(x + step[i] * np.eye(len(x))[i]) for i in range(len(x))])
        return ((rs - r0[None, :]) / step[:, None]).T


@dataclass
class _Fit:
    values: np.ndarray
    sd: np.ndarray
    corr: np.ndarray
    zero: np.ndarray
    success: bool
    message: str
    nfev: int
    cost: tuple[float, float]
    clusters: int
    #: ``½‖r‖²`` at the solution with the sensor-noise weights alone (comparable between fits
    #: of one log)
    raw_cost: float = 0.0


def _fit(provider: Any, params: list[dict[str, Any]], threads: int, max_jacobians: int,
         fixed: tuple[list[str], list[float]] = ([], []), passes: int = 2, resample: np.ndarray | None = None) -> _Fit:
    """Weighted least squares of ``params`` on ``provider``, with the statistics of the
    module's docstring; ``resample`` weights the residuals by a bootstrap draw."""
    from pneu._optional import require

    least_squares = require("scipy.optimize", "pneu.identify").least_squares
    prob = _Problem(provider, params, threads, fixed, resample)
    n = len(params)
    lo = np.array([q["lower"] for q in params]) / prob.scale
    hi = np.array([q["upper"] if q["upper"] < 1e300 else np.inf for q in params]) / prob.scale
    x0 = np.ones(n)
    x0 = np.minimum(np.maximum(x0, lo + 1e-6 * np.maximum(np.abs(lo), 1e-6)), np.where(np.isfinite(hi), hi * (1 - 1e-6), np.inf))
    cache: dict[bytes, np.ndarray] = {}

    def fun(x: np.ndarray) -> np.ndarray:
        k = x.tobytes()
        if k not in cache:
            cache.clear()
            cache[k] = prob.residuals(x)
        return cache[k]

    r0 = fun(x0)
    names = [w[0] for w in provider.weights()]
    per = len(r0) // max(len(names), 1)
    # two passes: first with the sensor-noise weights, then with each signal's residual
    # scaled to unit RMS (the replay's own error sets how much each signal can be trusted)
    weight = np.ones(len(r0))
    sol = None
    for _ in range(passes):
        w = weight.copy()
        sol = least_squares(
            lambda x: fun(x) * w,
            sol.x if sol is not None else x0,
            jac=lambda x: prob.jacobian(x, hi, fun(x)) * w[:, None],
            bounds=(lo, hi),
            method="trf",
            x_scale="jac",
            max_nfev=max_jacobians,
            ftol=1e-8,
            xtol=1e-8,
            gtol=1e-10,
        )
        rr = fun(sol.x)
        for i in range(len(names)):
            blk = rr[i * per:(i + 1) * per]
            rms = float(np.sqrt(np.mean(blk[blk != 0.0] ** 2))) if np.any(blk != 0.0) else 1.0
            weight[i * per:(i + 1) * per] = 1.0 / max(rms, 1e-12)
    assert sol is not None
    x = sol.x
    r = fun(x) * weight
    jac = prob.jacobian(x, hi, fun(x)) * weight[:, None]
    zero = np.linalg.norm(jac, axis=0) == 0.0
    a_inv = np.linalg.pinv(jac.T @ jac)
    # cluster-robust ("sandwich") covariance over the provider's segments (replay segments,
    # or force-balance blocks): errors within one share a cause, across signals too;
    # different ones are nearly independent
    seg = np.tile(np.asarray(provider.segments(), dtype=np.int64), len(names))
    g = np.zeros((int(seg.max()) + 1, n))
    np.add.at(g, seg, jac * r[:, None])
    ng = int(np.count_nonzero(np.any(g != 0.0, axis=1)))
    cov = a_inv @ (g.T @ g * (ng / max(ng - 1, 1))) @ a_inv
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0)) * prob.scale
    with np.errstate(invalid="ignore", divide="ignore"):
        s_ = np.sqrt(np.maximum(np.diag(cov), 0.0))
        corr = np.nan_to_num(cov / np.outer(s_, s_), nan=0.0)
    np.fill_diagonal(corr, 1.0)
    w0 = r0 * weight
    raw = fun(x)
    return _Fit(x * prob.scale, sd, corr, zero, bool(sol.success), str(sol.message), prob.nfev,
                (float(0.5 * w0 @ w0), float(0.5 * r @ r)), ng, float(0.5 * raw @ raw))


def _named(text: str, start: Bench, groups: list[str], log: Any) -> str:
    """The fitted bench's TOML, named and described as what it is."""
    fb = Bench.from_toml(text, "fitted.toml")
    name = start["name"] if "name" in start._data else "bench"
    src = os.fspath(log) if isinstance(log, (str, os.PathLike)) else "a pneu run"
    fb.name = f"{name}_fitted"
    fb.description = (f"{name} with {', '.join(groups)} fitted by pneu identify to {src} "
                      f"(report.md beside this file gives the intervals).")
    return fb.to_toml()


def _scan_delay(rp: Any, q: dict[str, Any], smooth: list[dict[str, Any]], fixed: tuple[list[str], list[float]],
                threads: int, period: float, max_jacobians: int) -> tuple[float, list[tuple[float, float]]]:
    """The dead time, in whole controller periods from 0 to three times the bench's value (at
    most 60 candidates), that gives the least replay cost: scanned with the other parameters
    at the bench's values, then again around the best after fitting them."""
    top = max(3.0 * q["start"], 10 * period)
    step = max(1, int(np.ceil(top / period / 60)))
    cands = [k * period for k in range(0, int(top / period) + 1, step)]
    paths = fixed[0] + list(q["paths"]) + [p for s in smooth for p in s["paths"]]

    def costs(ds: list[float], others: list[float]) -> list[float]:
        rows = np.array([fixed[1] + [d] * len(q["paths"]) + others for d in ds])
        rs = np.asarray(rp.residuals_many(paths, rows, threads))
        return [float(0.5 * r @ r) for r in rs]

    starts = [float(s["start"]) for s in smooth for _ in s["paths"]]
    c = costs(cands, starts)
    best = cands[int(np.argmin(c))]
    sweep = list(zip(cands, c))
    if smooth:
        # the profile: around the best, the others refitted at each candidate
        near = [best + k * period for k in range(-2, 3) if best + k * period >= 0]
        prof = []
        for d in near:
            f = _fit(rp, smooth, threads, max(4, max_jacobians // 5), (fixed[0] + list(q["paths"]), fixed[1] + [d] * len(q["paths"])),
                     passes=1)
            prof.append(f.raw_cost)
        best = near[int(np.argmin(prof))]
        sweep += list(zip(near, prof))
    return best, sweep


def _draw(provider: Any, rng: np.random.Generator) -> np.ndarray:
    """One segment-bootstrap draw for ``provider``: its clusters (``segments()``) drawn with
    replacement, as each residual's weight ``√c``."""
    seg = np.asarray(provider.segments(), dtype=np.int64)
    ids, at = np.unique(seg, return_inverse=True)
    counts = rng.multinomial(len(ids), np.full(len(ids), 1.0 / len(ids)))
    return np.tile(np.sqrt(counts[at].astype(float)), len(provider.weights()))


def _bootstrap(rp: Any, stages: list[tuple[list[dict[str, Any]], _Fit, np.ndarray]],
               held: tuple[list[str], list[float]], threads: int, max_jacobians: int, replicates: int, seed: int,
               tick: Callable[[], None]) -> np.ndarray:
    """The segment bootstrap of the module's docstring: ``replicates`` draws (from ``seed``),
    each fitted again stage by stage from the fitted values, with ``held`` (a scanned dead
    time) at its fitted value. Returns the refits, a row each, in the order of the stages'
    parameters."""
    rng = np.random.default_rng(seed)
    balance = rp.force_balance(FRICTION_WINDOW_S[0]) if any(_from_force_balance(qs[0]) for qs, _, _ in stages) \
        else None
    out = np.empty((replicates, sum(len(qs) for qs, _, _ in stages)))
    for b in range(replicates):
        fixed: tuple[list[str], list[float]] = (list(held[0]), list(held[1]))
        row: list[float] = []
        for qs, f, _ in stages:
            start = [q | {"start": float(v)} for q, v in zip(qs, f.values)]
            if _from_force_balance(qs[0]):
                g = _fit(balance, start, threads, max_jacobians, resample=_draw(balance, rng))
                fixed = (fixed[0] + [p for q in qs for p in q["paths"]],
                         fixed[1] + [float(v) for q, v in zip(qs, g.values) for _ in q["paths"]])
            else:
                g = _fit(rp, start, threads, max_jacobians, fixed, resample=_draw(rp, rng))
            row += [float(v) for v in g.values]
        out[b] = row
        tick()
    return out


def _boot_interval(value: float, refits: np.ndarray, systematic_sd: float) -> tuple[float, float, float]:
    """The basic bootstrap 95 % interval ``[2v - q97.5, 2v - q2.5]`` of ``value`` from its
    ``refits``, scaled about its centre so that its half-width carries ``1.96 *
    systematic_sd`` in quadrature; and the bias estimate ``mean(refits) - value``."""
    q_lo, q_hi = np.quantile(refits, [0.025, 0.975])
    lo, hi = 2 * value - q_hi, 2 * value - q_lo
    c, h = 0.5 * (lo + hi), 0.5 * (hi - lo)
    k = math.hypot(h, 1.96 * systematic_sd) / h if h > 0 else 1.0
    if h <= 0:
        lo, hi = c - 1.96 * systematic_sd, c + 1.96 * systematic_sd
    return float(c - (c - lo) * k), float(c + (hi - c) * k), float(np.mean(refits) - value)


def identify(
    log: Any,
    bench: Union[Bench, PathLike],
    fit: Union[str, Sequence[str]] = ("friction",),
    *,
    columns: dict[str, str] | None = None,
    segment_s: float = 0.2,
    drive: str | None = None,
    threads: int | None = None,
    max_jacobians: int = 25,
    systematic: bool = True,
    bootstrap: int = 0,
    seed: int = 1,
    out: PathLike | None = None,
    progress: Callable[[int, int], Any] | None = None,
) -> Identification:
    """Fit the parameter groups ``fit`` (names of :data:`GROUPS`, or ``"friction,valve"``) of
    ``bench`` to a recorded ``log``.

    ``log`` is a CSV or MCAP path, or a :class:`pneu.SimResult` (a synthetic log: its measured
    signals are used). ``columns`` maps the log's column names to pneu's, with units:
    ``{"t": "time_s:ms", "x": "position_m:mm", "p1": "pressure_p_pa:bar_g", "u1": "voltage_p_v"}``.
    ``segment_s`` is the free-running replay segment; ``drive`` ``"force"`` or ``"motion"``
    (default from the bench's load). ``systematic`` fits each stage a second time with its
    method's setting changed and counts the difference in the intervals. ``bootstrap`` (0, or
    20 to 2000 replicates) adds the segment bootstrap's intervals and bias beside the
    linearised ones, its draws seeded by ``seed``. With ``out`` the fitted bench, the report and the
    before/after figure are written there (:meth:`Identification.write`). ``progress(done,
    total)`` is called as the fit's stages finish (each fit and refit, the dead-time scan,
    each bootstrap replicate).
    """
    from pneu._optional import require

    require("scipy.optimize", "pneu.identify")
    import time as _time

    if isinstance(bootstrap, bool) or not isinstance(bootstrap, int) or not (
            bootstrap == 0 or BOOTSTRAP_RANGE[0] <= bootstrap <= BOOTSTRAP_RANGE[1]):
        raise ValueError(f"bootstrap = {bootstrap!r}: give 0 (none) or {BOOTSTRAP_RANGE[0]} to {BOOTSTRAP_RANGE[1]} "
                         f"replicates (fewer cannot place a 95 % interval's percentiles between refits)")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed = {seed!r}: give a whole number >= 0")

    b = as_bench(bench)
    groups = _groups(fit)
    params = json.loads(_pneu.fit_parameters(b._json(), groups))
    rp = _replayer(log, b, columns, segment_s, drive)
    threads = threads or max(1, min(len(params), os.cpu_count() or 1))
    start = _time.perf_counter()

    def replayer(seg: float) -> Any:
        return _replayer(log, b, columns, seg, drive)

    # friction from the force balance, the rest from the replay with that friction; each
    # fit again with its method's setting changed (filter window, segment length), the
    # difference counting as a systematic uncertainty
    fric = [q for q in params if _from_force_balance(q)]
    rest = [q for q in params if not _from_force_balance(q)]
    # a dead time acts in whole controller periods: it is found by a scan, not a gradient
    delay = [q for q in rest if q["paths"][0] in QUANTISED]
    smooth = [q for q in rest if q["paths"][0] not in QUANTISED]
    total = (1 + systematic) * (bool(fric) + bool(smooth)) + bool(delay) + bootstrap
    done = 0

    def tick() -> None:
        nonlocal done
        done += 1
        if progress is not None:
            progress(done, total)

    stages: list[tuple[list[dict[str, Any]], _Fit, np.ndarray]] = []
    fixed: tuple[list[str], list[float]] = ([], [])
    if fric:
        ff = _fit(rp.force_balance(FRICTION_WINDOW_S[0]), fric, threads, max_jacobians)
        tick()
        sys_f = np.zeros(len(fric))
        if systematic:
            sys_f = np.abs(_fit(rp.force_balance(FRICTION_WINDOW_S[1]), fric, threads, max_jacobians).values - ff.values)
            tick()
        stages.append((fric, ff, sys_f))
        fixed = ([p for q in fric for p in q["paths"]], [float(v) for q, v in zip(fric, ff.values) for _ in q["paths"]])
    if delay:
        period = float(rp.period_s())
        delay_s, sweep = _scan_delay(rp, delay[0], smooth, fixed, threads, period, max_jacobians)
        tick()
        fixed = (fixed[0] + list(delay[0]["paths"]), fixed[1] + [delay_s] * len(delay[0]["paths"]))
        scan_info = {"parameter": delay[0]["name"], "period_s": period, "costs": sweep}
    if smooth:
        fr = _fit(rp, smooth, threads, max_jacobians, fixed)
        tick()
        sys_r = np.zeros(len(smooth))
        if systematic:
            sys_r = np.abs(_fit(replayer(2 * segment_s), smooth, threads, max_jacobians, fixed).values - fr.values)
            tick()
        stages.append((smooth, fr, sys_r))
    seconds = _time.perf_counter() - start
    refits = None
    if bootstrap and stages:
        held = (list(delay[0]["paths"]), [delay_s] * len(delay[0]["paths"])) if delay else ([], [])
        refits = _bootstrap(rp, stages, held, threads, max_jacobians, bootstrap, seed, tick)
    boot_seconds = _time.perf_counter() - start - seconds
    out_params: list[Parameter] = []
    warnings: list[str] = []
    n = len(params)
    corr = np.eye(n)
    i0 = 0
    for qs, f, sys_ in stages:
        k = len(qs)
        corr[i0:i0 + k, i0:i0 + k] = f.corr
        for i, q in enumerate(qs):
            v, s = float(f.values[i]), float(1.96 * math.hypot(f.sd[i], sys_[i]))
            reasons = []
            if f.zero[i]:
                reasons.append("the log does not depend on it")
            elif not (s <= MAX_RELATIVE_CI * abs(v)):
                reasons.append(f"95 % interval ±{100 * s / max(abs(v), 1e-300):.0f} % of its value")
            partners = [qs[j]["name"] for j in range(k) if j != i and abs(f.corr[i, j]) > MAX_CORRELATION]
            if partners:
                reasons.append(f"correlated above {MAX_CORRELATION} with {', '.join(partners)}")
            why = "; ".join(reasons)
            if reasons:
                warnings.append(f"{q['name']} is not identifiable from this log ({why}); the fitted bench keeps {q['start']:.4g}")
            par = Parameter(q["name"], list(q["paths"]), float(q["start"]), v, v - s, v + s, not reasons, why)
            if refits is not None:
                par.boot_low, par.boot_high, par.boot_bias = _boot_interval(v, refits[:, i0 + i], float(sys_[i]))
            out_params.append(par)
        if not f.success:
            warnings.append(f"the fit of {', '.join(q['name'] for q in qs)} stopped before converging: {f.message}")
        i0 += k
    if delay:
        q = delay[0]
        # resolved to one controller period; the scan's costs are in the report
        out_params.append(Parameter(q["name"], list(q["paths"]), float(q["start"]), delay_s, delay_s - period / 2,
                                    delay_s + period / 2, True, ""))
    paths = [p for q in out_params for p in q.paths]
    written = [float(p.written) for p in out_params for _ in p.paths]
    before = rp.run(paths, [float(p.start) for p in out_params for _ in p.paths])
    after = rp.run(paths, written)
    issues, count = rp.issues()
    if rp.drive() == "force" and not rp.has_force():
        warnings.append("the log has no external_force_n: the replay and the force balance take the load force as 0")
    if count:
        warnings.append(f"the log has {count} issue(s): see log_issues")
    ident = Identification(
        parameters=out_params,
        correlation=corr,
        before={k: tuple(v) for k, v in before["errors"].items()},
        after={k: tuple(v) for k, v in after["errors"].items()},
        bench_toml=_named(rp.bench_toml(paths, written), b, groups, log),
        warnings=warnings,
        log_issues=list(issues),
        log_issue_count=int(count),
        fit={
            "groups": groups,
            "stages": [{"parameters": [q["name"] for q in qs], "method": "force balance" if qs is fric else "replay",
                        "evaluations": f.nfev, "cost_before": f.cost[0], "cost_after": f.cost[1],
                        "message": f.message, "clusters": f.clusters,
                        "statistical_sd": f.sd.tolist(), "systematic_sd": sys_.tolist()} for qs, f, sys_ in stages],
            "seconds": seconds,
            "samples": rp.samples()[0],
            "drive": rp.drive(),
            "segment_s": segment_s,
            "delay_scan": scan_info if delay else None,
            "bootstrap": None if refits is None else {"replicates": bootstrap, "seed": seed, "seconds": boot_seconds,
                                                      "refits": refits.tolist()},
        },
        _replays={"before": before, "after": after},
    )
    if out is not None:
        ident.write(out)
    return ident


#: ``pneu.identify.plan(...)`` reads like ``pneu identify plan``
identify.plan = plan  # type: ignore[attr-defined]
