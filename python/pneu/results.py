"""Result objects in the habits of python-control's ``TimeResponseData``: labelled signals
with units, ``.to_pandas()`` (pandas optional) and ``.plot()`` (matplotlib optional)."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from pneu import _pneu

_UNITS = {
    "_m_s2": "m/s²", "_m_s3": "m/s³", "_m_s": "m/s", "_n_per_m_s": "N/(m·s)", "_n_per_m": "N/m",
    "_n_s_per_m": "N·s/m", "_n_s": "N·s", "_kg_s": "kg/s", "_kg": "kg", "_pa": "Pa", "_k": "K",
    "_n": "N", "_m": "m", "_v": "V", "_s": "s",
}


def unit_of(name: str) -> str:
    """The unit a signal name's suffix declares (``position_m`` -> ``m``), or ``""``."""
    for suffix in sorted(_UNITS, key=len, reverse=True):
        if name.endswith(suffix):
            return _UNITS[suffix]
    return ""


@dataclasses.dataclass(frozen=True)
class Signal:
    """One recorded signal: name, unit, log group."""

    name: str
    unit: str
    group: str


class SimResult:
    """A simulation run: ``time_s``, named signals as float64 arrays, labels with units."""

    def __init__(self, trace: _pneu.Trace, label: str = "") -> None:
        self.trace = trace
        self.label = label
        self._arrays = trace.arrays()
        self.time_s: np.ndarray = self._arrays["time_s"]
        self.signals = [Signal(n, unit_of(n), g) for n, g in zip(trace.names(), trace.groups())]

    def __getitem__(self, name: str) -> np.ndarray:
        return self._arrays[name]

    def __contains__(self, name: str) -> bool:
        return name in self._arrays

    def __len__(self) -> int:
        return len(self.time_s)

    def to_pandas(self) -> Any:
        """A ``pandas.DataFrame`` indexed by ``time_s`` (needs pandas)."""
        import pandas as pd

        return pd.DataFrame({s.name: self._arrays[s.name] for s in self.signals}, index=pd.Index(self.time_s, name="time_s"))

    def plot(self, names: list[str] | None = None, ax: Any = None) -> Any:
        """Plot signals against time, one axis per unit (needs matplotlib); returns the axes."""
        import matplotlib.pyplot as plt

        names = names or ["position_m"]
        units = sorted({unit_of(n) for n in names})
        if ax is None:
            _, ax = plt.subplots(len(units), 1, sharex=True, squeeze=False)
            ax = ax[:, 0]
        for a, u in zip(ax, units):
            for n in names:
                if unit_of(n) == u:
                    a.plot(self.time_s, self._arrays[n], label=n)
            a.set_ylabel(f"[{u}]")
            a.legend(loc="upper right")
        ax[-1].set_xlabel("t [s]")
        return ax

    def save_mcap(self, path: str) -> None:
        """Write the run as MCAP (atomically)."""
        self.trace.save_mcap(path)

    def save_csv(self, path: str) -> None:
        """Write the run as CSV (atomically)."""
        self.trace.save_csv(path)


def simulate(scenario: str, bench: str = "", bench_toml: str | None = None) -> SimResult:
    """Run ``scenario`` on a default bench by name (``pneu bench show`` lists them) or on a
    bench given as TOML text."""
    if bench_toml is None:
        if not bench:
            bench = "abry16_realistic" if scenario.startswith("abry16") else (
                "zheng16_proportional" if scenario == "zheng16_pid" else "zheng16_onoff")
        bench_toml = _pneu.bench_toml(bench)
    return SimResult(_pneu.simulate(scenario, bench_toml), scenario)


def sweep_kcl(kcl_n_per_m: list[float], workers: int | None = None) -> list[tuple[float, SimResult]]:
    """[Abry16] test 6 (Fig. 16) at each closed-loop stiffness: ``(dKcl %, result)`` per
    point, in input order. Runs in parallel threads (each run releases the GIL), with a
    progress bar when tqdm is installed and stderr is a terminal."""
    import concurrent.futures
    import sys

    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(_pneu.test6_point, float(k)) for k in kcl_n_per_m]
        it: Any = concurrent.futures.as_completed(futures)
        if sys.stderr.isatty():
            try:
                from tqdm import tqdm

                it = tqdm(it, total=len(futures), desc="abry16_test6")
            except ImportError:
                pass
        for _ in it:
            pass
    out = []
    for f, k in zip(futures, kcl_n_per_m):
        dkcl, trace = f.result()
        out.append((dkcl, SimResult(trace, f"abry16_test6@{k:g}")))
    return out


@dataclasses.dataclass(frozen=True)
class StiffnessMeasure:
    """One closed-loop stiffness measurement of an [Abry16] test, eq. (52)-(53)."""

    kcl_n_per_m: float
    kclm_n_per_m: float
    dkcl_pct: float
    paper_dkcl_pct: float | None
    fext_n: float
    kpneu_n_per_m: float
    deflection_mm: float
    z3_peak_pct_of_fext: float
    qma_peak_g_per_s: float
    overshoot_pct: float
    settling_time_s: float
    paper_qma_peak_g_per_s: float | None = None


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
    """A paper scenario on its default bench: metrics as dataclasses, runs as results."""

    name: str
    summary: dict[str, Any]
    stiffness: list[StiffnessMeasure]
    spring: SpringMetrics | None
    runs: list[SimResult]


def reproduce(name: str) -> ScenarioReport:
    """Runs one of ``pneu.scenario_names()`` with the paper's values beside ours."""
    import json

    text, traces = _pneu.run_scenario(name)
    s = json.loads(text)
    rows = [StiffnessMeasure(**r) for r in s.get("rows", [])]
    spring = None
    if name.startswith("zheng16"):
        spring = SpringMetrics(**{f.name: s[f.name] for f in dataclasses.fields(SpringMetrics)})
    return ScenarioReport(name, s, rows, spring, [SimResult(t, label) for label, t in traces])
