"""Paper-versus-simulation tables of ``pneu reproduce`` (plain text, no dependencies)."""

from __future__ import annotations

import math
from typing import Any


def _f(x: Any, fmt: str = "{:.2f}") -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return fmt.format(x)


def _table(title: str, header: list[str], rows: list[list[str]]) -> str:
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    line = "  ".join(h.rjust(w) for h, w in zip(header, widths))
    out = [title, line, "-" * len(line)]
    out += ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in rows]
    return "\n".join(out)


def render(name: str, s: dict[str, Any]) -> str:
    """The paper's table for scenario ``name`` with our values beside it."""
    rows = s.get("rows", [])
    if name == "abry16_test1":
        return _table(
            "[Abry16] Table III - test 1: Fext = 500 N, Kcl stepped in real time, Bcl minimal",
            ["Kcl [N/m]", "Kclm [N/m]", "paper dKcl [%]", "ours dKcl [%]", "diff [pt]"],
            [[_f(r["kcl_n_per_m"], "{:.3g}"), _f(r["kclm_n_per_m"], "{:.4g}"), _f(r["paper_dkcl_pct"]),
              _f(r["dkcl_pct"]), _f(r["dkcl_pct"] - r["paper_dkcl_pct"])] for r in rows],
        )
    if name == "abry16_test2":
        obs = s.get("observer_rows") or [{} for _ in rows]
        return _table(
            "[Abry16] Table IV - test 2: Kcl = 5e5 N/m, force steps (last column: with the Fext observer)",
            ["Fext [N]", "paper dKcl [%]", "ours dKcl [%]", "diff [pt]", "paper |z3| [% Fext]", "ours |z3| [% Fext]",
             "observer |z3| [% Fext]"],
            [[_f(r["fext_n"], "{:.0f}"), _f(r["paper_dkcl_pct"]), _f(r["dkcl_pct"]),
              _f(r["dkcl_pct"] - r["paper_dkcl_pct"]), "< 20", _f(r["z3_peak_pct_of_fext"], "{:.1f}"),
              _f(o.get("z3_peak_pct_of_fext"), "{:.1f}")] for r, o in zip(rows, obs)],
        )
    if name == "abry16_test3":
        bcls = ["7.07e3 (min; paper 6.8e3, A6)", "12e3", "24e3"]
        return _table(
            "[Abry16] Fig. 11 - test 3: Kcl = 1e5 N/m, Bcl varied (paper: same static error, slower as Bcl grows)",
            ["Bcl [N*s/m]", "deflection [mm]", "dKcl [%]", "overshoot [%]", "settling [s]"],
            [[b, _f(r["deflection_mm"], "{:.3f}"), _f(r["dkcl_pct"]), _f(r["overshoot_pct"], "{:.1f}"),
              _f(r["settling_time_s"], "{:.3f}")] for b, r in zip(bcls, rows)],
        )
    if name == "abry16_test4":
        kp_paper = ["1.5e5", "3e5", "4.5e5"]
        return _table(
            "[Abry16] Table V - test 4: Kcl = 3.5e5 N/m, Bcl = 1.5e4 N*s/m, Fext = 500 N",
            ["Kpneu paper", "Kpneu ours", "paper dKcl [%]", "ours dKcl [%]", "paper |qmA| [g/s]", "ours |qmA| [g/s]"],
            [[p, _f(r["kpneu_n_per_m"], "{:.3g}"), _f(r["paper_dkcl_pct"]), _f(r["dkcl_pct"]),
              _f(r.get("paper_qma_peak_g_per_s")), _f(r["qma_peak_g_per_s"])] for p, r in zip(kp_paper, rows)],
        )
    if name == "abry16_test5":
        return _table(
            "[Abry16] Figs. 14-15 - test 5: 3 Hz sine, Kcl = 5e5 N/m, 1000 N applied",
            ["quantity", "paper", "ours"],
            [["tracking-error shift [mm]", "2 (= Fext/Kcl)", _f(s["tracking_error_shift_mm"], "{:.3f}")]],
        )
    if name == "abry16_test6":
        return _table(
            f"[Abry16] Fig. 16 - test 6: {len(rows)} Kcl from 3e4 to 3e6 N/m, Bcl minimal",
            ["quantity", "paper", "ours"],
            [["max |dKcl| [%]", "< 10", _f(s["max_abs_dkcl_pct"])],
             ["dKcl at 3e4 / 3e5 / 3e6 [%]", "-", " / ".join(_f(rows[i]["dkcl_pct"]) for i in (0, len(rows) // 2, -1))]],
        )
    if name in ("zheng16_exp1", "zheng16_exp2"):
        p = s["paper_horizon"]
        iso = s["isothermal_plant"]
        title = ("[Zheng16] exp. 1 (Figs. 5-8): 15 N/mm at 5 mm from atmosphere" if name.endswith("1")
                 else "[Zheng16] exp. 2 (Figs. 9-10): 5 N/mm at 5 mm, then 7 N/mm at 18 mm")

        def mass(m: dict[str, Any]) -> str:
            return "; ".join(f"{a:.1f}/{b:.1f}" for a, b in m["target_mass_error_pct"])

        return _table(
            title,
            ["quantity", "paper", "delay-aware", "paper horizon", "delay-aware, isothermal plant"],
            [["valve cycles a/b", "1/1 per command", "{}/{}".format(*s["valve_cycles"]),
              "{}/{}".format(*p["valve_cycles"]), "{}/{}".format(*iso["valve_cycles"])],
             ["mass error a/b [%]", "-", mass(s), mass(p), mass(iso)],
             ["force RMS error [N]", "small (Fig. 6)", _f(s["force_rms_error_n"], "{:.1f}"),
              _f(p["force_rms_error_n"], "{:.1f}"), _f(iso["force_rms_error_n"], "{:.1f}")],
             ["supply air [g]", "-", _f(s["supply_air_g"], "{:.3f}"), _f(p["supply_air_g"], "{:.3f}"),
              _f(iso["supply_air_g"], "{:.3f}")]],
        )
    if name == "zheng16_pid":
        return _table(
            "[Zheng16] Sec. 4 (Figs. 11-14): PID force loop on a proportional valve, exp. 1 motion",
            ["quantity", "paper", "ours"],
            [["force RMS error [N]", "comparable, slightly worse", _f(s["force_rms_error_n"], "{:.1f}")],
             ["valve duty (mean |u|)", "continuous action", _f(s["valve_duty"], "{:.4f}")],
             ["supply air [g]", "-", _f(s["supply_air_g"], "{:.3f}")]],
        )
    return f"{name}: {s}"
