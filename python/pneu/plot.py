"""Figures of ``pneu reproduce`` in the papers' layouts (needs matplotlib: ``pip install pneu[plot]``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import numpy as np


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, title: str, path: Path) -> Path:
    plt = _plt()
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def abry16(label: str, a: Mapping[str, np.ndarray], out: Path) -> Path:
    """[Abry16] Figs. 8-13 layout: position and reference, force, stiffness, z3, qmA."""
    plt = _plt()
    t = a["time_s"]
    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    ax[0].plot(t, 1e3 * a["position_m"], label="y")
    ax[0].plot(t, 1e3 * a["ref_position_m"], "--", label="yd")
    ax[0].set_ylabel("position [mm]")
    ax[0].legend(loc="upper right")
    ax[1].plot(t, a["external_force_n"], label="Fext (motor)")
    ax[1].set_ylabel("force [N]")
    ax[1].legend(loc="upper right")
    if "kpneu_n_per_m" in a:
        ax[2].plot(t, a["kpneu_n_per_m"], label="Kpneu")
    ax[2].plot(t, a["ref_stiffness_n_per_m"], "--", label="Kd")
    ax[2].plot(t, a["kcl_n_per_m"], ":", label="Kcl")
    ax[2].set_ylabel("stiffness [N/m]")
    ax[2].legend(loc="upper right")
    # the active flow on its own axis, so that z3 (N) stays readable beside it (g/s)
    q = ax[3].twinx() if "z3_n" in a else ax[3]
    q.plot(t, 1e3 * a["qm_a_kg_s"], color="tab:orange", lw=0.6, label="qmA [g/s]")
    q.set_ylabel("qmA [g/s]")
    q.legend(loc="lower right")
    if "z3_n" in a:
        ax[3].plot(t, a["z3_n"], color="tab:blue", lw=0.8, label="z3")
        ax[3].set_ylabel("z3 [N]")
        ax[3].set_zorder(q.get_zorder() + 1)
        ax[3].patch.set_visible(False)
        ax[3].legend(loc="upper right")
    ax[3].set_xlabel("t [s]")
    return _save(fig, label, out / f"{label}.png")


def zheng16(label: str, a: Mapping[str, np.ndarray], out: Path) -> Path:
    """[Zheng16] Figs. 5-10 layout: motion, force vs desired, force-position, valves."""
    plt = _plt()
    t = a["time_s"]
    fig, ax = plt.subplots(2, 2, figsize=(10, 7))
    ax[0, 0].plot(t, 1e3 * a["position_m"])
    ax[0, 0].set_ylabel("position [mm]")
    ax[0, 0].set_xlabel("t [s]")
    ax[0, 1].plot(t, -a["pneumatic_force_n"], label="measured (inverted)")
    ax[0, 1].plot(t, -a["spring_force_n"], "--", label="desired -K(x - xe) (inverted)")
    ax[0, 1].set_ylabel("force [N]")
    ax[0, 1].set_xlabel("t [s]")
    ax[0, 1].legend(loc="upper right")
    ax[1, 0].plot(1e3 * a["position_m"], a["pneumatic_force_n"], lw=0.6, label="measured")
    ax[1, 0].plot(1e3 * a["position_m"], a["spring_force_n"], "--", lw=0.6, label="desired spring")
    ax[1, 0].set_xlabel("position [mm]")
    ax[1, 0].set_ylabel("force [N]")
    ax[1, 0].legend(loc="upper right")
    if "valve_command" in a:
        ax[1, 1].plot(t, a["valve_command"], label="proportional command")
    else:
        ax[1, 1].step(t, a["valve_p"], label="valve a")
        ax[1, 1].step(t, a["valve_n"] - 2.5, label="valve b (offset)")
    ax[1, 1].set_xlabel("t [s]")
    ax[1, 1].set_ylabel("valve")
    ax[1, 1].legend(loc="upper right")
    return _save(fig, label, out / f"{label}.png")


def fig16(rows: list[Mapping[str, Any]], out: Path) -> Path:
    """[Abry16] Fig. 16 layout: closed-loop stiffness error over the tuning range (log axis)."""
    plt = _plt()
    kcl = np.array([r["kcl_n_per_m"] for r in rows], dtype=float)
    d = np.array([r["dkcl_pct"] for r in rows])
    fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    ax[0].loglog(kcl, kcl, "--", label="Kcl requested")
    ax[0].loglog(kcl, [r["kclm_n_per_m"] for r in rows], "o", ms=3, label="Kclm measured")
    ax[0].set_ylabel("stiffness [N/m]")
    ax[0].legend(loc="upper left")
    ax[1].semilogx(kcl, d, "o-", ms=3)
    ax[1].axhspan(-10, 10, alpha=0.15, label="paper: |dKcl| < 10 %")
    ax[1].set_ylabel("dKcl [%]")
    ax[1].set_xlabel("Kcl [N/m]")
    ax[1].legend(loc="upper left")
    return _save(fig, "abry16_test6 (Fig. 16)", out / "abry16_test6.png")
