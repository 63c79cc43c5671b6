"""The design map of a bench: which closed-loop stiffness and damping ``(Kcl, Bcl)`` the actuator
really holds, by a linearisation of its sampled-data loop and by short nonlinear runs that check
each other, with its static limits ([Abry16] Sec. VIII and XI). The computation is
``pneu_sim::design`` (Rust); this module is its Python face: the result, its table and its figure.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

from pneu import _pneu
from pneu._numbers import num as _num
from pneu.files import Bench



@dataclass(frozen=True)
class DesignMap:
    """A bench's design map (all SI). ``data`` is the full result as ``pneu_sim`` returns it:
    ``limits`` (static), ``points`` (one per ``(Kcl, Bcl)``), ``boundaries`` (one per ``Bcl``
    multiple), ``tested`` (the paper's tunings on an [Abry16] bench)."""

    data: dict[str, Any]

    @property
    def bench(self) -> str:
        """The bench's name."""
        return str(self.data["bench"])

    @property
    def points(self) -> list[dict[str, Any]]:
        """The grid: ``kcl_n_per_m``, ``bcl_n_s_per_m``, ``bcl_factor``, ``rho_without_dry_friction``,
        ``rho_small_signal``, ``verdict``, ``position_amplitude_m``, ``flow_limit_fraction``,
        ``dkcl_pct`` (eq. (53)), ``max_force_step_n``."""
        return list(self.data["points"])

    @property
    def boundaries(self) -> list[dict[str, Any]]:
        """Per ``Bcl`` multiple, the first unstable ``Kcl`` (N/m) by each method (``None``: not
        found on the grid)."""
        return list(self.data["boundaries"])

    @property
    def limits(self) -> dict[str, Any]:
        """The static limits: ``force_capacity_n``, ``kpneu`` ranges, ``max_force_rate_n_s``, ..."""
        return dict(self.data["limits"])

    def table(self) -> str:
        """The map as text: static limits, the boundary per ``Bcl`` multiple, where ``|ΔKcl|``
        stays under 5 % and 10 %."""
        lim = self.limits
        k0 = next(r for r in lim["kpneu"] if r["position_m"] == 0.0)
        lines = [
            f"Design map of {self.bench} (probe: a {self.data['probe_force_n']:.4g} N force step; "
            f"settled = within {1e6 * self.data['noise_floor_m']:.0f} µm)",
            "",
            f"static: force capacity +{lim['force_capacity_n'][0]:.0f} / -{lim['force_capacity_n'][1]:.0f} N; "
            f"Kpneu at mid-stroke {k0['min_n_per_m']:.2e} .. {k0['max_n_per_m']:.2e} N/m; "
            f"force rate at rest {min(lim['max_force_rate_n_s']):.2e} N/s",
            "",
            "first unstable Kcl [N/m] by each method, and the largest settled Kcl with ΔKcl (53) within 5 % / 10 %:",
            "",
            "| Bcl / Bcl_min | linear, no dry friction | linear, small-signal friction | simulated "
            "| ΔKcl within 5 % | within 10 % |",
            "| --- | --- | --- | --- | --- | --- |",
        ]
        fmt = lambda v: f"{v:.2e}"  # noqa: E731
        reasons: set[str] = set()

        def why(value: float | None, reason: str) -> str:
            if value is not None:
                return fmt(value)
            reasons.add(">" if reason.startswith(">") else reason)
            return reason

        for b in self.boundaries:
            f = b["bcl_factor"]
            row = [p for p in self.points if p["bcl_factor"] == f]
            top = f"> {row[-1]['kcl_n_per_m']:.2e}"
            norest = b.get("linear_without_rest_point", [0, 0])

            def linear(value: float | None, key: str, i: int) -> str:
                if value is None and norest[i] == len(row):
                    return why(None, "no rest point")
                rho = [_num(p[key]) for p in row]
                if value is not None and not any(r < 1.0 for r in rho):
                    reasons.add("<")
                    return f"< {row[0]['kcl_n_per_m']:.2e}"
                return why(value, top if any(r < 1.0 for r in rho) else "no rest point")

            settles = any(p["verdict"] in ("settled", "settling") for p in row)
            sim = why(b["simulated_kcl"], top if settles else "none settles")
            reach = [why(_reach(row, pct), "none settled") for pct in (5.0, 10.0)]
            lines.append(
                f"| {f:g} | {linear(b['linear_without_dry_friction_kcl'], 'rho_without_dry_friction', 0)} "
                f"| {linear(b['linear_small_signal_kcl'], 'rho_small_signal', 1)} | {sim} | {reach[0]} | {reach[1]} |"
            )
        legend = {
            ">": "\"> K\": the whole grid up to K holds (pneu design --kcl FROM..TO widens it)",
            "<": "\"< K\": the linearisation is unstable (or found no rest point) at every Kcl of the row from K "
                 "up, so its boundary, if any, lies below the grid (pneu design --kcl FROM..TO lowers it)",
            "no rest point": "\"no rest point\": the linearisation found no rest point at any Kcl of the row, so ρ says "
                             "nothing there",
            "none settles": "\"none settles\": no probe of the row settles or creeps, so there is no stable start for "
                            "the boundary",
            "none settled": "\"none settled\": no probe of the row settles within the noise floor (a soft loop creeping "
                            "against stick-slip friction, or an unstable one)",
        }
        if reasons:
            lines += [""] + [legend[r] for r in sorted(reasons) if r in legend]
        return "\n".join(lines)

    def to_json(self) -> str:
        """The map as JSON."""
        return json.dumps(self.data, indent=2)

    def plot(self, out: str | os.PathLike[str]) -> Path:
        """Draws the map in the ``(Kcl, Bcl)`` plane as ``design_BENCH.png`` in the folder ``out``
        and returns its path (needs matplotlib)."""
        from pneu.plot import design_map

        return design_map(self, Path(out))


def _reach(row: list[dict[str, Any]], pct: float) -> float | None:
    """The largest ``Kcl`` of the settled run of points, from the lowest, with ``|ΔKcl| < pct``."""
    best = None
    for p in row:
        d = _num(p["dkcl_pct"])
        if p["verdict"] == "settled" and math.isfinite(d) and abs(d) < pct:
            best = p["kcl_n_per_m"]
        elif best is not None and p["verdict"] in ("limit_cycle", "diverged"):
            break
    return best


@dataclass(frozen=True)
class SpringRegion:
    """The [Zheng16] spring's reach on a bench (all SI): ``reach``, one row per equilibrium
    ``xe`` with the smallest and largest closed-chamber stiffness (both pressures between the
    atmosphere and the supply), and ``pulse``, the mass and stiffness step of one shortest valve
    pulse (switching delay plus opening time) per chamber."""

    data: dict[str, Any]

    @property
    def bench(self) -> str:
        """The bench's name."""
        return str(self.data["bench"])

    @property
    def reach(self) -> list[dict[str, Any]]:
        """``equilibrium_m``, ``min_n_per_m``, ``max_n_per_m``, ``max_masses_kg`` per row."""
        return list(self.data["reach"])

    def table(self) -> str:
        """The region as text."""
        lines = [f"Spring region of {self.bench}: stiffness reachable with closed chambers, pressures in [Patm, Ps]", "",
                 "| xe [mm] | K min [N/mm] | K max [N/mm] |", "| --- | --- | --- |"]
        n = len(self.reach)
        for r in [self.reach[round(i * (n - 1) / 6)] for i in range(7)] if n >= 7 else self.reach:
            lines.append(f"| {1e3 * r['equilibrium_m']:+.1f} | {1e-3 * r['min_n_per_m']:.2f} | {1e-3 * r['max_n_per_m']:.2f} |")
        pulse = self.data["pulse"]
        if pulse:
            a, b = pulse
            lines += ["", f"one shortest valve pulse ({1e3 * self.data['min_pulse_s']:.1f} ms) at mid-stroke changes K by "
                          f"+{1e-3 * a['fill_dk_n_per_m']:.2f} / {1e-3 * a['exhaust_dk_n_per_m']:.2f} N/mm (chamber a) and "
                          f"+{1e-3 * b['fill_dk_n_per_m']:.2f} / {1e-3 * b['exhaust_dk_n_per_m']:.2f} N/mm (chamber b)"]
        return "\n".join(lines)

    def to_json(self) -> str:
        """The region as JSON."""
        return json.dumps(self.data, indent=2)

    def plot(self, out: str | os.PathLike[str]) -> Path:
        """Draws the region as ``design_BENCH.png`` in the folder ``out`` (needs matplotlib)."""
        from pneu.plot import spring_region

        return spring_region(self, Path(out))


def spring(bench: Bench | str | os.PathLike[str] = "zheng16_onoff", *, n: int = 21) -> SpringRegion:
    """The [Zheng16] spring region of ``bench`` at ``n`` equilibria across 90 % of the stroke."""
    b = bench if isinstance(bench, Bench) else Bench.load(bench)
    return SpringRegion(json.loads(_pneu.spring_region(b._json(), n)))


def design(
    bench: Bench | str | os.PathLike[str] = "abry16_realistic",
    *,
    kcl_n_per_m: Sequence[float] | None = None,
    bcl_factors: Sequence[float] | None = None,
    probe_force_n: float | None = None,
    probe_s: float | None = None,
    progress: Callable[[int, int], Any] | None = None,
) -> DesignMap:
    """The design map of ``bench`` (a :class:`Bench`, a shipped name or a ``.toml`` path) over
    ``kcl_n_per_m`` (N/m, increasing; default 25 values from 3e4 to 8e6, grown downward at the
    same spacing, to the softest ``Kcl`` the probe can push, while the lowest boundary at the
    first ``Bcl`` factor lies within a factor 2 of the grid's first point, as on a small
    cylinder; ``pneu_sim::design::map::design_map_for_bench``) and ``bcl_factors``
    (multiples of the (43) minimum; default 1, 1.5, 2, 3). ``probe_force_n`` (default 200 N, at
    most a quarter of the bench's smaller force capacity) is the probe's external-force step,
    ``probe_s`` (default 3.5 s) its length. Raises
    ``ValueError`` for a bench whose controller has no ``(Kcl, Bcl)`` tuning or linearisation.
    ``progress(done, total)`` is called (from worker threads, one call at a time, ``done``
    rising by one each call) as the probe runs finish."""
    b = bench if isinstance(bench, Bench) else Bench.load(bench)
    text = _pneu.design_map(
        b._json(),
        None if kcl_n_per_m is None else [float(k) for k in kcl_n_per_m],
        None if bcl_factors is None else [float(f) for f in bcl_factors],
        probe_force_n,
        probe_s,
        progress,
    )
    return DesignMap(json.loads(text))


def tune(bench: "Bench | str | os.PathLike[str]", kcl_n_per_m: Sequence[float], force_n: float,
         overshoot_pct: float = 25.0) -> list[dict[str, Any]]:
    """``pneu tune BENCH``: for each ``Kcl`` (N/m), the smallest ``Bcl`` (N·s/m; searched at 1,
    1.25, 1.5, 2 and 3 times the (43) minimum) whose 12 s verification run with an
    external-force step of ``force_n`` (N) settles with ``|ΔKcl|`` (53) within 5 % and at most
    ``overshoot_pct`` overshoot. Rows: ``kcl_n_per_m``, ``bcl_n_s_per_m`` and ``bcl_factor``
    (``None`` where nothing meets it), the run's ``verdict``, ``dkcl_pct``, ``overshoot_pct``,
    and ``binding``: where nothing meets it, the limit that binds in words with numbers (force
    capacity, valve flow with the orifice area that would do, or the dynamics with the
    changes that would: sample rate, spool overlap, friction, spool bandwidth, and on a bench with
    tubes, shorter tubes or none)."""
    from pneu.files import as_bench

    b = as_bench(bench)
    rows: list[dict[str, Any]] = json.loads(_pneu.tune_bench(b._json(), [float(k) for k in kcl_n_per_m],
                                                             float(force_n), float(overshoot_pct)))
    return rows
