"""The papers' figures from pneu's runs: one PNG per figure of [Abry16] (Figs. 8-16) and
[Zheng16] (Figs. 5-14), titled with the paper's figure number and what it shows, plus the
panels the papers leave out (pressures, air masses and their targets, z3 against its 20 %
band). ``pneu reproduce`` writes them to ``<out>/figures``; :func:`for_entry` does it from
Python. Needs the ``plot`` extra (matplotlib).

Conventions: SI quantities are shown in readable units (mm, g/s, g, bar absolute), each axis
labelled with its unit; legends sit outside the axes, to the right, so that they never cover
data; a paper figure's quantity is the top or only panel.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from pneu.files import write_atomic

Arrays = Mapping[str, np.ndarray]
Runs = Mapping[str, Arrays]

__all__ = ["Figure", "FIGURES", "for_entry", "run_overview", "z3_percent_of_step"]


def _plt() -> Any:
    from pneu._optional import require

    require("matplotlib", "pneu's figures").use("Agg")
    return require("matplotlib.pyplot", "pneu's figures")


def _axes(rows: int, title: str, height: float = 2.3, width: float = 9.5, sharex: bool = True,
          ratios: Sequence[float] | None = None) -> tuple[Any, Any]:
    plt = _plt()
    fig, ax = plt.subplots(rows, 1, figsize=(width, 0.9 + height * rows), sharex=sharex, squeeze=False,
                           gridspec_kw={"height_ratios": list(ratios)} if ratios else None)
    fig.suptitle(_wrap(title), fontsize=11)
    return fig, ax[:, 0]


def _wrap(title: str) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(title, 95))


def _legend(ax: Any) -> None:
    """A legend outside the axes, right of them: it never covers the data."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False, borderaxespad=0.0)


def _save(fig: Any, path: Path) -> Path:
    for a in fig.axes:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=100, format=path.suffix.lstrip(".") or "png"))
    _plt().close(fig)
    return path


def _force_panel(ax: Any, a: Arrays) -> None:
    ax.plot(a["time_s"], a["external_force_n"], color="tab:gray", label="Fext (motor)")
    ax.set_ylabel("external force [N]")
    _legend(ax)


def _position_panel(ax: Any, runs: Sequence[tuple[str, Arrays]], ref: bool = True) -> None:
    for i, (label, a) in enumerate(runs):
        ax.plot(a["time_s"], 1e3 * a["position_m"], lw=1.0 if i == 0 else 0.8, alpha=1.0 if i == 0 else 0.7, label=label)
    if ref:
        a = runs[0][1]
        ax.plot(a["time_s"], 1e3 * a["ref_position_m"], "k--", lw=0.8, label="yd (reference)")
    ax.set_ylabel("position y [mm]")
    _legend(ax)


def _step_amplitude(t: np.ndarray, force: Sequence[Mapping[str, float]]) -> np.ndarray:
    """|ΔFext| of the most recent step of a scenario's force schedule, at each time (N)."""
    amp = np.full(t.shape, np.nan)
    prev = 0.0
    for f in force:
        step = abs(f["force_n"] - prev)
        if step > 0:
            amp[t >= f["time_s"]] = step
        prev = f["force_n"]
    return amp


def z3_percent_of_step(a: Arrays, force: Sequence[Mapping[str, float]]) -> np.ndarray:
    """``100 * z3 / |ΔFext|``: the pneumatic force error (23) as a percentage of the external
    force step last applied ([Abry16] Sec. VIII-B: "never exceeds 20 % of the external force
    applied"); NaN before the first step."""
    return 100.0 * a["z3_n"] / _step_amplitude(a["time_s"], force)


# ---------------------------------------------------------------------------- [Abry16]


def _abry16_response(a: Arrays, title: str, out: Path, third: str | None,
                     extra: Sequence[tuple[str, Arrays]] = ()) -> Path:
    """Fext, the position response and (optionally) the varied tuning quantity."""
    fig, ax = _axes(3 if third else 2, title, ratios=[1, 2, 1] if third else [1, 2])
    _force_panel(ax[0], a)
    _position_panel(ax[1], [("y (backstepping)", a), *extra])
    if third == "kcl":
        ax[2].step(a["time_s"], a["kcl_n_per_m"], where="post", label="Kcl (closed-loop stiffness)")
        ax[2].set_ylabel("Kcl [N/m]")
    elif third == "bcl":
        ax[2].step(a["time_s"], a["bcl_n_s_per_m"], where="post", color="tab:green", label="Bcl (closed-loop damping)")
        ax[2].set_ylabel("Bcl [N·s/m]")
    elif third == "kpneu":
        ax[2].plot(a["time_s"], a["kpneu_n_per_m"], lw=0.8, label="Kpneu (model, from p)")
        ax[2].step(a["time_s"], a["ref_stiffness_n_per_m"], "k--", where="post", lw=0.8, label="Kd (reference)")
        ax[2].set_ylabel("Kpneu [N/m]")
    if third:
        _legend(ax[2])
    ax[-1].set_xlabel("t [s]")
    return _save(fig, out)


def abry16_fig8(runs: Runs, scenario: Any, out: Path) -> Path:
    """Fig. 8: position under 500 N steps while Kcl is stepped in real time (test 1)."""
    return _abry16_response(runs["abry16_test1"], "[Abry16] Fig. 8: position response to external force steps "
                            "for a varying closed-loop stiffness (test 1)", out, "kcl")


def abry16_fig9(runs: Runs, scenario: Any, out: Path) -> Path:
    """Fig. 9: position under 500/1000/1500 N steps at Kcl = 5e5 N/m (test 2)."""
    return _abry16_response(runs["abry16_test2"], "[Abry16] Fig. 9: position response to force steps of "
                            "500 N to 1500 N, Kcl = 5e5 N/m (test 2)", out, None)


def abry16_fig10(runs: Runs, scenario: Any, out: Path) -> Path:
    """Fig. 10: the pneumatic force error z3, in N and as a percentage of the force step,
    against the paper's 20 % bound (test 2); with the force observer beside."""
    a = runs["abry16_test2"]
    obs = runs.get("abry16_test2_observer")
    fig, ax = _axes(3, "[Abry16] Fig. 10: pneumatic force error z3 under force steps of 500 N to 1500 N, "
                    "Kcl = 5e5 N/m (test 2)", ratios=[1, 1.5, 1.5])
    _force_panel(ax[0], a)
    t = a["time_s"]
    ax[1].plot(t, a["z3_n"], lw=0.8, label="z3 (paper's law)")
    if obs is not None:
        ax[1].plot(obs["time_s"], obs["z3_n"], lw=0.8, alpha=0.8, label="z3 with force observer")
    ax[1].set_ylabel("z3 [N]")
    _legend(ax[1])
    force = scenario["force"]
    ax[2].axhspan(-20, 20, color="tab:green", alpha=0.12, label="paper: |z3| < 20 % of Fext")
    ax[2].plot(t, z3_percent_of_step(a, force), lw=0.8, label="z3 / |ΔFext| (paper's law)")
    if obs is not None:
        ax[2].plot(obs["time_s"], z3_percent_of_step(obs, force), lw=0.8, alpha=0.8, label="z3 / |ΔFext| (observer)")
    ax[2].set_ylabel("z3 [% of Fext step]")
    _legend(ax[2])
    ax[-1].set_xlabel("t [s]")
    return _save(fig, out)


def abry16_fig11(runs: Runs, scenario: Any, out: Path) -> Path:
    """Fig. 11: position under force steps for three closed-loop damping tunings (test 3)."""
    return _abry16_response(runs["abry16_test3"], "[Abry16] Fig. 11: position response to external force steps "
                            "for three closed-loop damping tunings (test 3)", out, "bcl")


def abry16_fig12(runs: Runs, scenario: Any, out: Path) -> Path:
    """Fig. 12: position under force steps for a varying pneumatic stiffness (test 4)."""
    return _abry16_response(runs["abry16_test4"], "[Abry16] Fig. 12: position response to external force steps "
                            "for a varying pneumatic stiffness (test 4)", out, "kpneu")


def _rising_edges(t: np.ndarray, force: Sequence[Mapping[str, float]]) -> list[float]:
    prev, edges = 0.0, []
    for f in force:
        if f["force_n"] > prev:
            edges.append(float(f["time_s"]))
        prev = f["force_n"]
    return [e for e in edges if e < t[-1]]


def abry16_fig13(runs: Runs, scenario: Any, out: Path) -> Path:
    """Fig. 13: the active mass flow qmA over the first 0.3 s after each rising force edge,
    one trace per pneumatic stiffness (test 4)."""
    a = runs["abry16_test4"]
    t = a["time_s"]
    fig, ax = _axes(2, "[Abry16] Fig. 13: active mass flow after each rising edge of the external force, "
                    "three pneumatic stiffnesses (test 4)", ratios=[1, 2])
    for e in _rising_edges(t, scenario["force"]):
        sel = (t >= e - 0.02) & (t <= e + 0.3)
        k = a["ref_stiffness_n_per_m"][np.searchsorted(t, e)]
        lab = f"Kpneu = {k:.3g} N/m"
        ax[0].plot(t[sel] - e, a["external_force_n"][sel], lw=0.9, label=lab)
        ax[1].plot(t[sel] - e, 1e3 * a["qm_a_kg_s"][sel], lw=0.9, label=lab)
    ax[0].set_ylabel("external force [N]")
    ax[1].set_ylabel("qmA [g/s]")
    ax[1].set_xlabel("time after the rising edge [s]")
    _legend(ax[0])
    _legend(ax[1])
    return _save(fig, out)


def abry16_fig14(runs: Runs, scenario: Any, out: Path) -> Path:
    """Fig. 14: position while tracking a sinusoid under an external force (test 5)."""
    a = runs["abry16_test5"]
    extra = [("y (PVA baseline)", runs["abry16_test5_pva"])] if "abry16_test5_pva" in runs else []
    return _abry16_response(a, "[Abry16] Fig. 14: position response to an external force while tracking "
                            "a sinusoidal trajectory (test 5)", out, None, extra)


def abry16_fig15(runs: Runs, scenario: Any, out: Path) -> Path:
    """Fig. 15: the position error while tracking the sinusoid (test 5)."""
    a = runs["abry16_test5"]
    fig, ax = _axes(2, "[Abry16] Fig. 15: position error while tracking a sinusoidal trajectory (test 5)", ratios=[1, 2])
    _force_panel(ax[0], a)
    ax[1].plot(a["time_s"], 1e3 * (a["position_m"] - a["ref_position_m"]), lw=0.9, label="y - yd (backstepping)")
    if "abry16_test5_pva" in runs:
        p = runs["abry16_test5_pva"]
        ax[1].plot(p["time_s"], 1e3 * (p["position_m"] - p["ref_position_m"]), lw=0.8, alpha=0.7, label="y - yd (PVA baseline)")
    ax[1].set_ylabel("position error [mm]")
    ax[1].set_xlabel("t [s]")
    _legend(ax[1])
    return _save(fig, out)


def abry16_fig16(rows: Sequence[Mapping[str, Any]], out: Path) -> Path:
    """Fig. 16: measured closed-loop stiffness and its error over the tuning range (test 6)."""
    kcl = np.array([r["kcl_n_per_m"] for r in rows], dtype=float)
    d = np.array([r["dkcl_pct"] for r in rows], dtype=float)
    fig, ax = _axes(2, "[Abry16] Fig. 16: stiffness tuning range and precision (test 6)", height=2.6)
    ax[0].loglog(kcl, kcl, "k--", lw=0.8, label="Kcl requested")
    ax[0].loglog(kcl, [r["kclm_n_per_m"] for r in rows], "o", ms=3, label="Kclm measured (52)")
    ax[0].set_ylabel("stiffness [N/m]")
    _legend(ax[0])
    ax[1].axhspan(-10, 10, color="tab:green", alpha=0.12, label="paper: |ΔKcl| < 10 %")
    ax[1].semilogx(kcl, d, "o-", ms=3, label="ΔKcl (53)")
    ax[1].set_ylabel("ΔKcl [%]")
    ax[1].set_xlabel("Kcl requested [N/m]")
    _legend(ax[1])
    return _save(fig, out)


# --------------------------------------------------------------------------- [Zheng16]


def _motion(ax: Any, a: Arrays, equilibrium: bool) -> None:
    ax.plot(a["time_s"], 1e3 * a["position_m"], label="x (piston, moved by hand)")
    if equilibrium:
        # the equilibrium once a spring is commanded (before, there is none)
        xe = np.where(a["spring_stiffness_n_per_m"] > 0, a["spring_equilibrium_m"], np.nan)
        ax.step(a["time_s"], 1e3 * xe, "k--", where="post", lw=0.8, label="xe (equilibrium)")
    ax.set_ylabel("position [mm]")
    ax.set_xlabel("t [s]")
    _legend(ax)


def _forces(ax: Any, a: Arrays, measured: str = "pneumatic_force_n") -> None:
    # inverted, as in the papers' figures, to read beside the motion
    ax.plot(a["time_s"], -a[measured], lw=0.9, label="measured F (inverted)")
    ax.plot(a["time_s"], -a["spring_force_n"], "k--", lw=0.8, label="desired -K(x - xe) (inverted)")
    ax.set_ylabel("force [N]")
    ax.set_xlabel("t [s]")
    _legend(ax)


def _loop(ax: Any, a: Arrays) -> None:
    on = a["spring_stiffness_n_per_m"] > 0  # once the spring is commanded
    x, f, fd = a["position_m"][on], a["pneumatic_force_n"][on], a["spring_force_n"][on]
    ax.plot(1e3 * x, f, lw=0.6, label="measured")
    order = np.argsort(x)
    ax.plot(1e3 * x[order], fd[order], "k--", lw=0.8, label="desired spring")
    ax.set_xlabel("position [mm]")
    ax.set_ylabel("force [N]")
    _legend(ax)


def _one(title: str, draw: Callable[[Any], None], out: Path, height: float = 3.2) -> Path:
    fig, ax = _axes(1, title, height=height)
    draw(ax[0])
    return _save(fig, out)


def _first_switch(a: Arrays) -> float:
    moving = np.flatnonzero((a["valve_p"] != 0) | (a["valve_n"] != 0))
    return float(a["time_s"][moving[0]]) if moving.size else float(a["time_s"][0])


def _pulse_ms(t: np.ndarray, v: np.ndarray) -> list[float]:
    """Durations (ms) of the valve's open stretches."""
    on = (v != 0).astype(int)
    d = np.diff(np.r_[0, on, 0])
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    dt = t[1] - t[0] if len(t) > 1 else 0.0
    return [1e3 * (e - s) * dt for s, e in zip(starts, ends)]


def _nonzero(x: np.ndarray) -> np.ndarray:
    """``x`` with its zeros (a target or a prediction not yet set) as NaN, so they do not draw."""
    return np.where(x == 0.0, np.nan, x)


def _valves_air(a: Arrays, title: str, out: Path) -> Path:
    """On/off valves as step traces (whole run and a zoom on the first switching, where the
    pulse width shows), the chamber pressures with the predictor's closing prediction, and
    the chamber air masses with their targets."""
    plt = _plt()
    fig, ax = plt.subplots(4, 2, figsize=(12.5, 10), sharex="col", gridspec_kw={"width_ratios": [2.2, 1]})
    fig.suptitle(_wrap(title), fontsize=11)
    t = a["time_s"]
    t0 = _first_switch(a)
    z = (t >= t0 - 0.02) & (t <= t0 + 0.1)
    for col, sel in ((0, slice(None)), (1, z)):
        tt = t[sel] if col == 0 else 1e3 * (t[sel] - t0)
        for row, (key, name) in enumerate((("valve_p", "valve a (chamber a)"), ("valve_n", "valve b (chamber b)"))):
            ax[row, col].step(tt, a[key][sel], where="post", lw=1.0, color=f"C{row}")
            ax[row, col].set_yticks([-1, 0, 1], ["exhaust", "closed", "supply"])
            ax[row, col].set_ylim(-1.3, 1.3)
            ax[row, col].set_ylabel(name)
        ax[2, col].plot(tt, a["pressure_p_pa"][sel] / 1e5, label="pa (chamber a)")
        ax[2, col].plot(tt, a["pressure_n_pa"][sel] / 1e5, label="pb (chamber b)")
        if "predicted_pressure_p_pa" in a:
            ax[2, col].plot(tt, _nonzero(a["predicted_pressure_p_pa"][sel]) / 1e5, ":", color="C0", lw=0.9, label="pa predicted at closing")
            ax[2, col].plot(tt, _nonzero(a["predicted_pressure_n_pa"][sel]) / 1e5, ":", color="C1", lw=0.9, label="pb predicted at closing")
        ax[3, col].plot(tt, 1e3 * a["chamber_mass_p_kg"][sel], label="ma (chamber a)")
        ax[3, col].plot(tt, 1e3 * a["chamber_mass_n_kg"][sel], label="mb (chamber b)")
        if "target_mass_p_kg" in a:
            ax[3, col].step(tt, 1e3 * _nonzero(a["target_mass_p_kg"][sel]), "--", where="post", color="C0", lw=0.9, label="ma target (15)")
            ax[3, col].step(tt, 1e3 * _nonzero(a["target_mass_n_kg"][sel]), "--", where="post", color="C1", lw=0.9, label="mb target (15)")
        ax[2, col].set_ylabel("pressure [bar abs]")
        ax[3, col].set_ylabel("air mass [g]")
    ax[3, 0].set_xlabel("t [s]")
    ax[3, 1].set_xlabel(f"time after the first switching, t = {t0:.3f} s [ms]")
    pa, pb = _pulse_ms(t, a["valve_p"]), _pulse_ms(t, a["valve_n"])
    widths = lambda p: ", ".join(f"{w:.0f}" for w in p[:3]) + (" ..." if len(p) > 3 else "")  # noqa: E731
    ax[0, 1].set_title(f"zoom; pulses a: {widths(pa)} ms; b: {widths(pb)} ms", fontsize=9)
    _legend(ax[2, 1])
    _legend(ax[3, 1])
    return _save(fig, out)


def zheng16_exp1(runs: Runs, scenario: Any, out: Path) -> list[Path]:
    """Figs. 5-8: motion, force against the desired spring, position-force, valves (exp. 1)."""
    a = runs["zheng16_exp1"]
    d = out.parent
    return [
        _one("[Zheng16] Fig. 5: piston motion, moved by hand against the artificial spring (exp. 1)",
             lambda ax: _motion(ax, a, True), d / "zheng16_fig05.png"),
        _one("[Zheng16] Fig. 6: measured and desired output force (exp. 1)", lambda ax: _forces(ax, a), d / "zheng16_fig06.png"),
        _one("[Zheng16] Fig. 7: position-force relationship against the desired spring (exp. 1)",
             lambda ax: _loop(ax, a), d / "zheng16_fig07.png", height=4.2),
        _valves_air(a, "[Zheng16] Fig. 8: valve commands, with the chamber pressures and air masses "
                    "against their targets (exp. 1)", d / "zheng16_fig08.png"),
    ]


def zheng16_exp2(runs: Runs, scenario: Any, out: Path) -> list[Path]:
    """Figs. 9-10: motion against the switched equilibrium, forces (exp. 2); and its valves,
    pressures and air masses (not a figure of the paper)."""
    a = runs["zheng16_exp2"]
    d = out.parent
    return [
        _one("[Zheng16] Fig. 9: piston motion and the equilibrium, stiffness and equilibrium switched "
             "at t = 10 s (exp. 2)", lambda ax: _motion(ax, a, True), d / "zheng16_fig09.png"),
        _one("[Zheng16] Fig. 10: measured and desired output force (exp. 2)", lambda ax: _forces(ax, a),
             d / "zheng16_fig10.png"),
        _valves_air(a, "[Zheng16] exp. 2 (beside Figs. 9-10): valve commands, chamber pressures and air masses "
                    "against their targets", d / "zheng16_exp2_valves.png"),
    ]


def zheng16_pid(runs: Runs, scenario: Any, out: Path) -> list[Path]:
    """Figs. 11-14: the PID force loop on a proportional valve (motion, forces,
    position-force, normalised valve command), with the chamber pressures and air masses."""
    a = runs["zheng16_pid"]
    d = out.parent

    def command(path: Path) -> Path:
        fig, ax = _axes(3, "[Zheng16] Fig. 14: normalised valve command of the PID force loop, with the chamber "
                        "pressures and air masses (no mass target: the loop closes on force)", ratios=[1.3, 1, 1])
        t = a["time_s"]
        ax[0].plot(t, a["valve_command"], lw=0.8, label="command (+1: a to supply)")
        ax[0].set_ylim(-1.1, 1.1)
        ax[0].set_ylabel("command [-]")
        ax[1].plot(t, a["pressure_p_pa"] / 1e5, label="pa")
        ax[1].plot(t, a["pressure_n_pa"] / 1e5, label="pb")
        ax[1].set_ylabel("pressure [bar abs]")
        ax[2].plot(t, 1e3 * a["chamber_mass_p_kg"], label="ma")
        ax[2].plot(t, 1e3 * a["chamber_mass_n_kg"], label="mb")
        ax[2].set_ylabel("air mass [g]")
        ax[2].set_xlabel("t [s]")
        for x in ax:
            _legend(x)
        return _save(fig, path)

    return [
        _one("[Zheng16] Fig. 11: piston motion, PID force loop on a proportional valve", lambda ax: _motion(ax, a, True),
             d / "zheng16_fig11.png"),
        _one("[Zheng16] Fig. 12: measured and desired output force, PID force loop", lambda ax: _forces(ax, a),
             d / "zheng16_fig12.png"),
        _one("[Zheng16] Fig. 13: position-force relationship, PID force loop", lambda ax: _loop(ax, a),
             d / "zheng16_fig13.png", height=4.2),
        command(d / "zheng16_fig14.png"),
    ]


def run_overview(label: str, a: Arrays, out: Path) -> Path:
    """One run's overview (``pneu run``): for a position controller, Fext, the position, the
    stiffnesses, z3 and qmA, each on its own axis; for a spring controller, the motion, the
    force against the desired spring, the valve command(s) as step traces, the pressures and
    the air masses with their targets."""
    t = a["time_s"]
    if "z3_n" in a or "valve_p" not in a and "valve_command" not in a:
        rows = 3 + ("z3_n" in a) + ("qm_a_kg_s" in a)
        fig, ax = _axes(rows, f"{label}: position, stiffness and force loop")
        _force_panel(ax[0], a)
        _position_panel(ax[1], [("y", a)])
        if "kpneu_n_per_m" in a:
            ax[2].plot(t, a["kpneu_n_per_m"], lw=0.8, label="Kpneu (model, from p)")
        ax[2].step(t, a["ref_stiffness_n_per_m"], "k--", where="post", lw=0.8, label="Kd (reference)")
        ax[2].step(t, a["kcl_n_per_m"], ":", where="post", label="Kcl")
        ax[2].set_ylabel("stiffness [N/m]")
        _legend(ax[2])
        i = 3
        if "z3_n" in a:
            ax[i].plot(t, a["z3_n"], lw=0.8, label="z3 (force error)")
            ax[i].set_ylabel("z3 [N]")
            _legend(ax[i])
            i += 1
        if "qm_a_kg_s" in a:
            ax[i].plot(t, 1e3 * a["qm_a_kg_s"], lw=0.6, color="tab:orange", label="qmA (active flow)")
            ax[i].set_ylabel("qmA [g/s]")
            _legend(ax[i])
    else:
        fig, ax = _axes(5, f"{label}: spring, valves, pressures and air masses", height=1.9)
        _motion(ax[0], a, True)
        _forces(ax[1], a)
        if "valve_p" in a:
            ax[2].step(t, a["valve_p"], where="post", lw=0.9, label="valve a")
            ax[2].step(t, a["valve_n"], where="post", lw=0.9, alpha=0.8, label="valve b")
            ax[2].set_yticks([-1, 0, 1], ["exhaust", "closed", "supply"])
            ax[2].set_ylabel("valves")
        else:
            ax[2].plot(t, a["valve_command"], lw=0.8, label="command (+1: a to supply)")
            ax[2].set_ylabel("command [-]")
        _legend(ax[2])
        ax[3].plot(t, a["pressure_p_pa"] / 1e5, label="pa")
        ax[3].plot(t, a["pressure_n_pa"] / 1e5, label="pb")
        ax[3].set_ylabel("pressure [bar abs]")
        _legend(ax[3])
        ax[4].plot(t, 1e3 * a["chamber_mass_p_kg"], label="ma")
        ax[4].plot(t, 1e3 * a["chamber_mass_n_kg"], label="mb")
        if "target_mass_p_kg" in a:
            ax[4].step(t, 1e3 * _nonzero(a["target_mass_p_kg"]), "--", where="post", color="C0", lw=0.8, label="ma target")
            ax[4].step(t, 1e3 * _nonzero(a["target_mass_n_kg"]), "--", where="post", color="C1", lw=0.8, label="mb target")
        ax[4].set_ylabel("air mass [g]")
        _legend(ax[4])
        for x in ax[:-1]:
            x.set_xlabel("")
    ax[-1].set_xlabel("t [s]")
    return _save(fig, Path(out) / f"{label}.png")


@dataclass(frozen=True)
class Figure:
    """A paper figure: its paper, number(s), the ``pneu reproduce`` entry it comes from, and
    the function drawing it from that entry's runs (by label) and scenario."""

    paper: str
    numbers: tuple[int, ...]
    entry: str
    draw: Callable[[Runs, Any, Path], Any]

    @property
    def file(self) -> str:
        """The PNG's name (the first of several for a group)."""
        return f"{self.paper}_fig{self.numbers[0]:02d}.png"


#: every paper figure pneu draws, in paper order (Fig. 16 comes from test 6's sweep table)
FIGURES: list[Figure] = [
    Figure("abry16", (8,), "abry16_test1", abry16_fig8),
    Figure("abry16", (9,), "abry16_test2", abry16_fig9),
    Figure("abry16", (10,), "abry16_test2", abry16_fig10),
    Figure("abry16", (11,), "abry16_test3", abry16_fig11),
    Figure("abry16", (12,), "abry16_test4", abry16_fig12),
    Figure("abry16", (13,), "abry16_test4", abry16_fig13),
    Figure("abry16", (14,), "abry16_test5", abry16_fig14),
    Figure("abry16", (15,), "abry16_test5", abry16_fig15),
    Figure("zheng16", (5, 6, 7, 8), "zheng16_exp1", zheng16_exp1),
    Figure("zheng16", (9, 10), "zheng16_exp2", zheng16_exp2),
    Figure("zheng16", (11, 12, 13, 14), "zheng16_pid", zheng16_pid),
]


def for_entry(entry: str, runs: Runs, summary: Mapping[str, Any], out: Path) -> list[Path]:
    """Draws the paper figures of one ``pneu reproduce`` entry into ``out`` (a folder) from
    its runs (``{label: arrays}``) and its summary; returns the files written."""
    from pneu.files import Scenario

    out = Path(out)
    written: list[Path] = []
    if entry == "abry16_test6":
        written.append(abry16_fig16(summary["runs"][0]["stiffness"], out / "abry16_fig16.png"))
    for f in FIGURES:
        if f.entry != entry:
            continue
        sc = Scenario.load(summary["scenario"]["name"])
        r = f.draw(runs, sc, out / f.file)
        written += r if isinstance(r, list) else [r]
    return written
