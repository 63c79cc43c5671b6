"""Sizing from a specification: which catalogue cylinders and valves meet a moving mass, a largest
external force and a ``Kcl`` range, ranked by margin, with the limit that binds (force, flow,
dynamics or stroke). The search is ``pneu_sim::design::sizing`` (Rust); this is its Python face.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from typing import Any


#: The orders ``Sizing.sorted`` and ``pneu size --sort`` offer: ``size`` (the designs that meet
#: the specification first, smallest bore, then smallest valve class, by its ISO 6358 sonic
#: conductance: what a buyer wants; then the others, nearest to meeting it first), ``margin``
#: (largest smallest margin first) and ``force``, ``flow``, ``dynamics`` (that margin, largest
#: first).
ORDERS = ("size", "margin", "force", "flow", "dynamics")


def _key(order: str) -> Any:
    field = "margin" if order in ("size", "margin") else f"{order}_margin"

    def by_margin(c: dict[str, Any]) -> float:
        x = c[field]
        return -x if x is not None and not math.isnan(x) else math.inf

    if order == "size":
        return lambda c: (0, c["bore_m"], c["valve_sonic_conductance_m3_s_pa"]) if c["meets"] else (1, by_margin(c))
    return by_margin


def _tube(length_m: float | None) -> str:
    if length_m is None:
        return "-"
    return f">= {length_m:g}" if length_m >= 10.0 else f"{length_m:.2f}"


@dataclass(frozen=True)
class Sizing:
    """The candidates, in the order asked of :func:`size` (default: the designs that meet the
    specification first, smallest first). Each is a dict: ``standard``, ``bore_m``, ``rod_m``,
    ``stroke_m``, ``valve``, ``valve_sonic_conductance_m3_s_pa``, ``force_margin``,
    ``flow_margin``, ``dynamics_margin`` (each ``achieved/required - 1``),
    ``unstable_from_kcl_n_per_m``, ``verdicts`` (probe runs at both ends of the ``Kcl``
    range), ``margin`` (the smallest), ``binding``, ``meets`` and ``longest_tube_m`` (with a
    ``tube_bore_m``: the longest tube of that bore between each valve and its chamber that keeps
    the specification, ``10.0`` meaning at least 10 m; ``None`` without a bore, or for a pair that
    does not meet it)."""

    spec: dict[str, Any]
    candidates: list[dict[str, Any]]

    def sorted(self, order: str) -> "Sizing":
        """The same candidates in another order (one of :data:`ORDERS`)."""
        if order not in ORDERS:
            raise ValueError(f"order {order!r}: give one of {', '.join(ORDERS)}")
        return Sizing(self.spec, sorted(self.candidates, key=_key(order)))

    @property
    def meeting(self) -> list[dict[str, Any]]:
        """The candidates that meet every margin."""
        return [c for c in self.candidates if c["meets"]]

    def table(self, top: int = 10) -> str:
        """The best ``top`` candidates as text, with a verdict line."""
        s = self.spec
        lo, hi = s["kcl_n_per_m"]
        lines = [
            f"Sizing: {s['mass_kg']:g} kg, largest force {s['max_force_n']:g} N"
            + (f" (step {s['force_step_n']:g} N)" if s.get("force_step_n") else "")
            + f", Kcl {lo:.2e}..{hi:.2e} N/m at {s['bcl_factor']:g} x the minimum Bcl, supply {s['supply_pa']:.3g} Pa",
            "",
        ]
        bore = s.get("tube_bore_m")
        tube = f" longest tube of {1e3 * bore:g} mm bore [m] |" if bore else ""
        lines += [
            "| bore [mm] | standard | stroke [mm] | valve | force | flow | dynamics | binds | meets |" + tube,
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- |" + (" --- |" if bore else ""),
        ]
        pct = lambda x: "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:+.0f} %"  # noqa: E731
        for c in self.candidates[:top]:
            stroke = "-" if c["stroke_m"] is None else f"{1e3 * c['stroke_m']:.0f}"
            lines.append(
                f"| {1e3 * c['bore_m']:.0f} | {c['standard']} | {stroke} | {c['valve']} | {pct(c['force_margin'])} "
                f"| {pct(c['flow_margin'])} | {pct(c['dynamics_margin'])} | {c['binding']} | {'yes' if c['meets'] else 'no'} |"
                + (f" {_tube(c.get('longest_tube_m'))} |" if bore else "")
            )
        n = len(self.meeting)
        if n:
            lines.append(f"\n{n} of {len(self.candidates)} cylinder-valve pairs meet the specification.")
        else:
            best = sorted(self.candidates, key=_key("margin"))[0]
            lines.append(
                f"\nNo pair of the {len(self.candidates)} meets the specification; the best "
                f"({1e3 * best['bore_m']:.0f} mm, {best['valve']}) is bound by {best['binding']} "
                f"({pct(best['margin'])})."
            )
        return "\n".join(lines)


def size(
    *,
    mass_kg: float,
    max_force_n: float,
    kcl_n_per_m: tuple[float, float],
    supply_pa: float,
    bcl: str | float = "min",
    force_step_n: float | None = None,
    stroke_m: float | None = None,
    catalogue: str | os.PathLike[str] | None = None,
    order: str = "size",
    tube_bore_m: float | None = None,
) -> Sizing:
    """Checks every cylinder and valve of the shipped catalogue (plus ``catalogue``, a TOML file of
    the same shape) against the specification: a moving mass (kg), the largest external force (N),
    the ``Kcl`` range ``(lo, hi)`` (N/m), the supply (Pa absolute), ``bcl`` (``"min"`` or a
    multiple of the (43) minimum), the force step to answer within the flow limit (default the
    largest force) and a shortest stroke (m). ``order`` is one of :data:`ORDERS` (default
    ``size``: the smallest design that meets the specification first). With ``tube_bore_m``
    (m), each pair that meets the specification is given the longest tube of that bore between
    each valve and its chamber that still keeps it (``longest_tube_m``). Raises ``ValueError``
    for an impossible specification."""
    from pneu import _pneu

    factor = 1.0 if bcl == "min" else float(bcl)
    spec = {
        "mass_kg": float(mass_kg),
        "max_force_n": float(max_force_n),
        "force_step_n": None if force_step_n is None else float(force_step_n),
        "kcl_n_per_m": [float(kcl_n_per_m[0]), float(kcl_n_per_m[1])],
        "bcl_factor": factor,
        "supply_pa": float(supply_pa),
        "stroke_m": None if stroke_m is None else float(stroke_m),
        "tube_bore_m": None if tube_bore_m is None else float(tube_bore_m),
    }
    from pneu.files import finite_json

    text = _pneu.size(finite_json(spec, "specification"), None if catalogue is None else os.fspath(catalogue))
    return Sizing(spec, json.loads(text)).sorted(order)
