"""Figures of the design map and of a replay (needs matplotlib: ``pip install pneu[plot]``); the
papers' figures and a run's overview are in :mod:`pneu.figures`."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import numpy as np

from pneu._numbers import num as _num
from pneu.files import write_atomic


def _plt() -> Any:
    from pneu._optional import require

    require("matplotlib", "pneu's figures").use("Agg")
    return require("matplotlib.pyplot", "pneu's figures")


def _save(fig: Any, title: str, path: Path) -> Path:
    plt = _plt()
    fig.suptitle(title)
    fig.tight_layout()
    write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=90, format=Path(path).suffix.lstrip(".") or "png"))
    plt.close(fig)
    return path


# how each probe verdict of the design map is drawn: (marker, colour, label)
_VERDICT_STYLE = {
    "settled": ("o", "tab:green", "settled"),
    "settling": ("s", "0.6", "still settling (slow creep)"),
    "limit_cycle": ("x", "tab:orange", "limit cycle"),
    "diverged": ("X", "tab:red", "diverged"),
}


def design_map(m: Any, out: Path) -> Path:
    """The design map over ``Kcl`` (log) and ``Bcl`` as a multiple of its (43) minimum: probe
    verdicts and measured ``|ΔKcl|``, the linear and simulated stability boundaries, the
    reachable Kpneu at mid-stroke, the largest force step (L5) and the paper's tested tunings."""
    plt = _plt()
    pts = m.points
    mass = m.limits["mass_kg"]
    bmin = lambda kcl: 2 * np.sqrt(mass * (np.asarray(kcl) - mass))  # noqa: E731
    fig, ax = plt.subplots(figsize=(9.5, 6))
    k = np.array([p["kcl_n_per_m"] for p in pts])
    f = np.array([p["bcl_factor"] for p in pts])
    # reachable Kpneu at mid-stroke (static, L2)
    k0 = next(r for r in m.limits["kpneu"] if r["position_m"] == 0.0)
    ax.axvspan(k0["min_n_per_m"], k0["max_n_per_m"], color="tab:blue", alpha=0.08,
               label="reachable Kpneu at mid-stroke (L2)")
    # probe verdicts; settled points by |dKcl|
    for v, (marker, colour, label) in _VERDICT_STYLE.items():
        sel = [i for i, p in enumerate(pts) if p["verdict"] == v]
        if not sel:
            continue
        if v == "settled":
            d = np.array([abs(_num(pts[i]["dkcl_pct"])) for i in sel])
            for lo, hi, face, lab in [(0, 5, colour, "settled, |ΔKcl| < 5 %"),
                                      (5, 10, "gold", "settled, |ΔKcl| 5-10 %"),
                                      (10, np.inf, "white", "settled, |ΔKcl| > 10 %")]:
                s = [i for i, x in zip(sel, d) if lo <= x < hi]
                if s:
                    ax.scatter(k[s], f[s], marker=marker, s=46, facecolors=face, edgecolors=colour,
                               label=lab, zorder=3)
        else:
            ax.scatter(k[sel], f[sel], marker=marker, s=46, color=colour, label=label, zorder=3)
    # the boundaries, one Kcl per Bcl multiple
    for key, style, label in [("linear_without_dry_friction_kcl", "--", "linear boundary, no dry friction"),
                              ("linear_small_signal_kcl", ":", "linear boundary, small-signal dry friction"),
                              ("simulated_kcl", "-", "simulated boundary (probe runs)")]:
        rows = [(r[key], r["bcl_factor"]) for r in m.boundaries if r[key] is not None]
        if rows:
            ax.plot([x for x, _ in rows], [y for _, y in rows], style, color="black", lw=1.8,
                    marker="D", ms=4, label=label, zorder=4)
    # static: the largest force step within the valves' force rate (L5), on the grid
    step = np.array([p["max_force_step_n"] for p in pts])
    ks, fs = sorted(set(k)), sorted(set(f))
    if len(fs) > 1 and len(ks) * len(fs) == len(pts):
        grid = {(p["kcl_n_per_m"], p["bcl_factor"]): p["max_force_step_n"] for p in pts}
        z = np.array([[grid[(kv, fv)] for kv in ks] for fv in fs])
        levels = [x for x in (250, 500, 1000, 2000) if step.min() < x < step.max()]
        if levels:
            cs = ax.contour(np.array(ks), np.array(fs), z, levels=levels, colors="tab:purple", linewidths=0.9)
            ax.clabel(cs, fmt=lambda v: f"ΔF max {v:.0f} N (L5)", fontsize=7)
    # the paper's tested tunings
    if m.data["tested"]:
        tk = np.array([t["kcl_n_per_m"] for t in m.data["tested"]])
        tb = np.array([t["bcl_n_s_per_m"] for t in m.data["tested"]])
        tf = tb / bmin(tk)
        ax.scatter(tk, tf, marker="*", s=140, color="black", label="[Abry16] tested tunings", zorder=5)
        f = np.concatenate([f, tf])
    ax.set_xscale("log")
    ax.set_xlim(k.min() / 1.3, k.max() * 1.3)
    ax.set_yticks(fs)
    ax.set_ylim(min(f.min(), 0.9) - 0.1, f.max() + 0.3)
    ax.set_xlabel("closed-loop stiffness Kcl [N/m]")
    ax.set_ylabel("closed-loop damping Bcl / its minimum (43)")
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5), framealpha=0.9)
    out.mkdir(parents=True, exist_ok=True)
    return _save(fig, f"Design map: {m.bench} (probe {m.data['probe_force_n']:.4g} N)", out / f"design_{m.bench}.png")


def spring_region(r: Any, out: Path) -> Path:
    """The [Zheng16] spring region: the stiffness band reachable at each equilibrium, with the
    shortest valve pulse's stiffness step."""
    plt = _plt()
    xe = np.array([x["equilibrium_m"] for x in r.reach])
    lo = np.array([x["min_n_per_m"] for x in r.reach])
    hi = np.array([x["max_n_per_m"] for x in r.reach])
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.fill_between(1e3 * xe, 1e-3 * lo, 1e-3 * hi, color="tab:blue", alpha=0.25,
                    label="reachable with closed chambers, pressures in [Patm, Ps]")
    ax.plot(1e3 * xe, 1e-3 * lo, color="tab:blue", lw=1)
    ax.plot(1e3 * xe, 1e-3 * hi, color="tab:blue", lw=1)
    if r.data["pulse"]:
        a = r.data["pulse"][0]
        ax.annotate(f"one {1e3 * r.data['min_pulse_s']:.0f} ms pulse on chamber a: ΔK = +{1e-3 * a['fill_dk_n_per_m']:.2f} N/mm",
                    (0.02, 0.95), xycoords="axes fraction", fontsize=8, va="top")
    ax.set_xlabel("equilibrium xe [mm]")
    ax.set_ylabel("stiffness K [N/mm]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    out.mkdir(parents=True, exist_ok=True)
    return _save(fig, f"Spring region: {r.bench}", out / f"design_{r.bench}.png")


def replay(before: Mapping[str, Any], after: Mapping[str, Any] | None, out: Path) -> Path:
    """The recorded log against its replay: with the bench's values (``before``) and, when
    given, the fitted ones (``after``); one panel per compared signal, the error below each."""
    plt = _plt()
    t = before["time_s"]
    names = list(before["recorded"])
    fig, ax = plt.subplots(2 * len(names), 1, figsize=(9, 2.3 * 2 * len(names)), sharex=True,
                           gridspec_kw={"height_ratios": [2, 1] * len(names)})
    for i, s in enumerate(names):
        k, unit = (1e3, "mm") if s.endswith("_m") else (1e-5, "bar")
        label = s.replace("_m", "").replace("_pa", "").replace("_", " ")
        rec, b = before["recorded"][s], before["simulated"][s]
        top, err = ax[2 * i], ax[2 * i + 1]
        ek, eu = (1e6, "µm") if s.endswith("_m") else (1e-3, "kPa")
        top.plot(t, k * rec, color="0.2", lw=1.0, label="recorded")
        if after is None:
            top.plot(t, k * b, color="tab:blue", lw=0.8, label="replay")
            err.plot(t, ek * (b - rec), color="tab:blue", lw=0.6, label="error")
        else:
            a = after["simulated"][s]
            top.plot(t, k * b, color="tab:red", lw=0.8, alpha=0.8, label="replay, bench values")
            top.plot(t, k * a, color="tab:blue", lw=0.8, label="replay, fitted")
            err.plot(t, ek * (a - rec), color="tab:blue", lw=0.6, label="error after")
            err.plot(t, ek * (b - rec), color="tab:red", lw=0.6, alpha=0.7, label="error before")
        top.set_ylabel(f"{label} [{unit}]")
        err.set_ylabel(f"error [{eu}]")
        if i == 0:
            top.legend(loc="upper left", fontsize=8, ncol=3, framealpha=0.8)
            err.legend(loc="upper left", fontsize=8, ncol=2, framealpha=0.8)
    ax[-1].set_xlabel("time [s]")
    title = "Replay of the log" + (": bench values against fitted values" if after is not None else "")
    return _save(fig, title, out)
