"""Paper-versus-simulation tables of ``pneu reproduce`` (plain text, no dependencies)."""

from __future__ import annotations

import math
from typing import Any, Mapping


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


def _run(s: dict[str, Any], key: str = "") -> dict[str, Any]:
    for r in s["runs"]:
        if r["key"] == key:
            return r
    return {"stiffness": [], "spring": None}


def _stiction(s: dict[str, Any], rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The windows of the run on seals that stick (bench ``abry16_stiction``), or empty ones. The
    tables print them to one decimal: where a stick-slip loop stops moves with the plant step by
    up to 0.7 pt (docs/model/friction.md), so a second decimal would claim too much."""
    return _run(s, "stiction")["stiffness"] or [{} for _ in rows]


def _bench_of(run: dict[str, Any]) -> Any:
    """The bench a run of the report ran on, loaded by its name; ``None`` for a missing run."""
    if "bench" not in run:
        return None
    from .files import Bench

    return Bench.load(run["bench"]["name"])


def _stiction_note(s: dict[str, Any]) -> str:
    """The stiction column's parameters, read from the bench that ran it (``""`` without one)."""
    run = _run(s, "stiction")
    bench = _bench_of(run)
    if bench is None:
        return ""
    f = bench.friction
    if f.kind != "lugre":
        return ""
    return (f"\nstiction: bench {run['bench']['name']}, LuGre seals on the realistic bench's sliding curve; "
            f"sigma0 = {f.bristle_stiffness_n_per_m:.3g} N/m ({1e6 * f.static_n / f.bristle_stiffness_n_per_m:.0f} um "
            f"at breakaway), sigma1 = {f.bristle_damping_n_s_per_m:.3g} N*s/m (assumed: docs/model/friction.md)")


def _tube_note(s: dict[str, Any]) -> str:
    """The tube column's line, read from the bench that ran it (``""`` without one)."""
    run = _run(s, "tube")
    bench = _bench_of(run)
    if bench is None:
        return ""
    t = bench.check()["tubes"]
    return (f"\ntube: bench {run['bench']['name']}, {t['length_m']:g} m of {1e3 * t['inner_diameter_m']:g} mm bore "
            f"between each valve and its chamber (L/c = {1e3 * t['transport_delay_s']:.2f} ms, quarter wave "
            f"{t['quarter_wave_hz']:.1f} Hz): docs/model/tubes.md")


def _first_unsettled(rows: list[dict[str, Any]]) -> str:
    """The softest ``Kcl`` (N/m) of a sweep whose run limit-cycles or diverges: where the design
    map's simulated boundary lies on the sweep's grid."""
    bad = [r["kcl_n_per_m"] for r in rows if r.get("verdict") in ("limit_cycle", "diverged")]
    return _f(min(bad), "{:.3g}") if bad else ("none" if rows else "-")


def _sized_title(s: dict[str, Any]) -> str:
    """The heading of the column whose predictor sizes the air for the moving spring, with the
    frequency read from the bench that ran it."""
    bench = _bench_of(_run(s, "sized"))
    if bench is None:
        return "energy balance, sized"
    return f"energy balance, sized at {bench.controller.sizing_frequency_hz:g} Hz"


def _pct(x: Any) -> str:
    return _f(x, "{:.1f}")


def _versus(what: str, law: dict[str, Any], pva: dict[str, Any], siso: dict[str, Any]) -> str:
    cols = [law, pva, siso]
    return _table(
        f"[Abry16] {what}: the backstepping law beside the PVA baseline and the law on one 5/3 valve",
        ["quantity", "backstepping", "PVA", "backstepping, one 5/3 valve"],
        [["RMS tracking error [mm]", *[_f(c.get("tracking_rms_error_mm"), "{:.3f}") for c in cols]],
         ["max tracking error [mm]", *[_f(c.get("tracking_max_error_mm"), "{:.3f}") for c in cols]],
         ["supply air [g]", *[_f(c.get("supply_air_g"), "{:.1f}") for c in cols]]],
    )


def _verdicts(rows: list[dict[str, Any]]) -> str:
    """Counts of the sweep runs' limit-cycle verdicts (a run that completes is not thereby stable)."""
    names = ("settled", "settling", "limit_cycle", "diverged")
    return " / ".join(str(sum(r.get("verdict") == n for r in rows)) for n in names)


def render(name: str, s: dict[str, Any]) -> str:
    """The paper's table for report ``s`` of entry ``name`` with our values beside it. The
    paper's numbers come from the report (the scenario's windows and the entry's claims)."""
    main = _run(s)
    rows = main["stiffness"]
    paper = s.get("paper", {})
    if name == "abry16_test1":
        pva_run = _run(s, "pva")
        pva = pva_run["stiffness"] or [{} for _ in rows]
        rod = _run(s, "single_rod")["stiffness"] or [{} for _ in rows]
        stuck = _stiction(s, rows)
        tube = _run(s, "tube")["stiffness"] or [{} for _ in rows]
        return _table(
            "[Abry16] Table III - test 1: Fext = 500 N, Kcl stepped in real time, Bcl minimal (last columns: the PVA "
            "baseline's Kclm; the law on a single-rod cylinder; on seals that stick; with 2 m of tube to each chamber)",
            ["Kcl [N/m]", "Kclm [N/m]", "paper dKcl [%]", "ours dKcl [%]", "diff [pt]", "PVA Kclm [N/m]",
             "single-rod dKcl [%]", "stiction dKcl [%]", "tube dKcl [%]", "tube |z3| [% Fext]"],
            [[_f(r["kcl_n_per_m"], "{:.3g}"), _f(r["kclm_n_per_m"], "{:.4g}"), _f(r["paper_dkcl_pct"]),
              _f(r["dkcl_pct"]), _f(r["dkcl_pct"] - r["paper_dkcl_pct"]), _f(p.get("kclm_n_per_m"), "{:.3g}"),
              _f(d.get("dkcl_pct")), _f(t.get("dkcl_pct"), "{:.1f}"), _f(u.get("dkcl_pct"), "{:.1f}"),
              _f(u.get("z3_peak_pct_of_fext"), "{:.0f}")]
             for r, p, d, t, u in zip(rows, pva, rod, stuck, tube)],
        ) + _stiction_note(s) + _tube_note(s) + "\n\n" + _versus("test 1 (25 s)", main, pva_run, _run(s, "single_valve"))
    if name == "abry16_test2":
        obs = _run(s, "observer")["stiffness"] or [{} for _ in rows]
        siso = _run(s, "single_valve")["stiffness"] or [{} for _ in rows]
        rod = _run(s, "single_rod")["stiffness"] or [{} for _ in rows]
        stuck = _stiction(s, rows)
        tube = _run(s, "tube")["stiffness"] or [{} for _ in rows]
        below = _f(paper.get("z3_peak_pct_of_fext_below"), "< {:.0f}")
        return _table(
            "[Abry16] Table IV - test 2: Kcl = 5e5 N/m, force steps (last columns: with the Fext observer; "
            "on one 5/3 valve; on a single-rod cylinder; on seals that stick; with 2 m of tube to each chamber)",
            ["Fext [N]", "paper dKcl [%]", "ours dKcl [%]", "diff [pt]", "paper |z3| [% Fext]", "ours |z3| [% Fext]",
             "observer |z3| [% Fext]", "5/3 dKcl [%]", "5/3 |z3| [% Fext]", "single-rod dKcl [%]",
             "stiction dKcl [%]", "tube dKcl [%]", "tube |z3| [% Fext]"],
            [[_f(r["fext_n"], "{:.0f}"), _f(r["paper_dkcl_pct"]), _f(r["dkcl_pct"]),
              _f(r["dkcl_pct"] - r["paper_dkcl_pct"]), below, _pct(r["z3_peak_pct_of_fext"]),
              _pct(o.get("z3_peak_pct_of_fext")), _f(v.get("dkcl_pct")), _pct(v.get("z3_peak_pct_of_fext")),
              _f(d.get("dkcl_pct")), _f(t.get("dkcl_pct"), "{:.1f}"), _f(u.get("dkcl_pct"), "{:.1f}"),
              _f(u.get("z3_peak_pct_of_fext"), "{:.0f}")]
             for r, o, v, d, t, u in zip(rows, obs, siso, rod, stuck, tube)],
        ) + _stiction_note(s) + _tube_note(s)
    if name == "abry16_test3":
        return _table(
            "[Abry16] Fig. 11 - test 3: Kcl = 1e5 N/m, Bcl varied (paper: same static error, slower as Bcl grows)",
            ["Bcl [N*s/m]", "deflection [mm]", "dKcl [%]", "overshoot [%]", "settling [s]"],
            [[r["label"] or "-", _f(1e3 * r["deflection_m"], "{:.3f}"), _f(r["dkcl_pct"]), _pct(r["overshoot_pct"]),
              _f(r["settling_time_s"], "{:.3f}")] for r in rows],
        )
    if name == "abry16_test4":
        return _table(
            "[Abry16] Table V - test 4: Kcl = 3.5e5 N/m, Bcl = 1.5e4 N*s/m, Fext = 500 N",
            ["Kpneu paper", "Kpneu ours", "paper dKcl [%]", "ours dKcl [%]", "paper |qmA| [g/s]", "ours |qmA| [g/s]"],
            [[r["label"] or "-", _f(r["kpneu_n_per_m"], "{:.3g}"), _f(r["paper_dkcl_pct"]), _f(r["dkcl_pct"]),
              _f(r["paper_qma_peak_g_per_s"]), _f(r["qma_peak_g_per_s"])] for r in rows],
        )
    if name == "abry16_test5":
        pva_run = _run(s, "pva")
        pva = pva_run["stiffness"]
        shift = paper.get("tracking_error_shift_mm")
        return _table(
            "[Abry16] Figs. 14-15 - test 5: 3 Hz sine, Kcl = 5e5 N/m, 1000 N applied (last column: the PVA baseline)",
            ["quantity", "paper", "ours", "PVA"],
            [["tracking-error shift [mm]", _f(shift, "{:g} (= Fext/Kcl)"), _f(1e3 * rows[0]["deflection_m"], "{:.3f}"),
              _f(1e3 * pva[0]["deflection_m"], "{:.3f}") if pva else "-"],
             ["measured stiffness [N/m]", "-", _f(rows[0]["kclm_n_per_m"], "{:.3g}"),
              _f(pva[0]["kclm_n_per_m"], "{:.3g}") if pva else "-"],
             ["RMS tracking error [mm]", "-", _f(main["tracking_rms_error_mm"], "{:.3f}"),
              _f(pva_run.get("tracking_rms_error_mm"), "{:.3f}")],
             ["supply air [g]", "-", _f(main["supply_air_g"], "{:.1f}"), _f(pva_run.get("supply_air_g"), "{:.1f}")]],
        )
    if name == "abry16_test6":
        siso_run = _run(s, "single_valve")
        siso = siso_run["stiffness"]
        rod_run = _run(s, "single_rod")
        rod = rod_run["stiffness"]
        tube_run = _run(s, "tube")
        tube = tube_run["stiffness"]

        def at3(r: list[dict[str, Any]]) -> str:
            return " / ".join(_f(r[i]["dkcl_pct"]) for i in (0, len(r) // 2, -1)) if r else "-"

        def z3(r: list[dict[str, Any]]) -> str:
            return _pct(max(x["z3_peak_pct_of_fext"] for x in r)) if r else "-"

        return _table(
            f"[Abry16] Fig. 16 - test 6: {len(rows)} Kcl from 3e4 to 3e6 N/m, Bcl minimal (last columns: the law on one "
            "5/3 valve; on a single-rod cylinder; with 2 m of tube to each chamber)",
            ["quantity", "paper", "ours", "one 5/3 valve", "single-rod cylinder", "2 m tube"],
            [["max |dKcl| [%]", _f(paper.get("max_abs_dkcl_pct_below"), "< {:g}"), _f(main["max_abs_dkcl_pct"]),
              _f(siso_run.get("max_abs_dkcl_pct")), _f(rod_run.get("max_abs_dkcl_pct")),
              _f(tube_run.get("max_abs_dkcl_pct"))],
             ["dKcl at 3e4 / 3e5 / 3e6 [%]", "-", at3(rows), at3(siso), at3(rod), at3(tube)],
             ["largest |z3| [% Fext]", "-", z3(rows), z3(siso), z3(rod), z3(tube)],
             ["runs settled / settling / limit cycle / diverged", "-", _verdicts(rows), _verdicts(siso) if siso else "-",
              _verdicts(rod) if rod else "-", _verdicts(tube) if tube else "-"],
             ["softest Kcl that limit-cycles [N/m]", "-", _first_unsettled(rows), _first_unsettled(siso),
              _first_unsettled(rod), _first_unsettled(tube)]],
        ) + _tube_note(s)
    if name in ("zheng16_exp1", "zheng16_exp2"):
        keys = ("", "paper_horizon", "energy_balance", "sized", "isothermal_plant")
        runs = [main["spring"]] + [_run(s, k)["spring"] for k in keys[1:]]
        title = ("[Zheng16] exp. 1 (Figs. 5-8): 15 N/mm at 5 mm from atmosphere" if name.endswith("1")
                 else "[Zheng16] exp. 2 (Figs. 9-10): 5 N/mm at 5 mm, then 7 N/mm at 18 mm")

        def mass(m: dict[str, Any]) -> str:
            return "; ".join(f"{x:.1f}/{y:.1f}" for x, y in m["target_mass_error_pct"])

        def cycles(m: dict[str, Any], band_pct: float) -> str:
            # a chamber with fewer cycles than commands skipped one: with the paper's fixed
            # horizon, a pulse shorter than the horizon is decided before the valve opens. One
            # that ends every command inside the mass dead band needed no cycle ("in band").
            n = len(m["target_mass_error_pct"])
            a, b = m["valve_cycles"]
            notes = []
            for i, (ch, c) in enumerate((("a", a), ("b", b))):
                if c < n:
                    fine = all(e[i] <= band_pct for e in m["target_mass_error_pct"])
                    notes.append(f"{ch} {n - c} {'in band' if fine else 'skipped'}")
            return f"{a}/{b}" + (f" ({', '.join(notes)})" if notes else "")

        def band_pct(key: str) -> float:
            bench = _bench_of(main if key == "" else _run(s, key))
            return 0.0 if bench is None else 100.0 * bench.controller.mass_deadband

        return _table(
            title,
            ["quantity", "paper", "delay-aware", "paper horizon", "energy balance", _sized_title(s),
             "delay-aware, isothermal plant"],
            [["valve cycles a/b", "1/1 per command", *[cycles(m, band_pct(k)) for m, k in zip(runs, keys)]],
             ["mass error a/b [%]", "-", *[mass(m) for m in runs]],
             ["force RMS error [N]", "small (Fig. 6)", *[_pct(m["force_rms_error_n"]) for m in runs]],
             ["supply air [g]", "-", *[_f(m["supply_air_g"], "{:.3f}") for m in runs]]],
        )
    if name == "zheng16_pid":
        a = main["spring"]
        return _table(
            "[Zheng16] Sec. 4 (Figs. 11-14): PID force loop on a proportional valve, exp. 1 motion",
            ["quantity", "paper", "ours"],
            [["force RMS error [N]", "comparable, slightly worse", _pct(a["force_rms_error_n"])],
             ["valve duty (mean |u|)", "continuous action", _f(a["valve_duty"], "{:.4f}")],
             ["supply air [g]", "-", _f(a["supply_air_g"], "{:.3f}")]],
        )
    return render_run(s)


def render_run(s: Mapping[str, Any]) -> str:
    """Any run's report as tables: its stiffness windows and its spring metrics."""
    out = []
    for r in s["runs"]:
        head = f"{s['name']} on {r['bench']['name']}" + (f" ({r['key']})" if r["key"] else "")
        if r["stiffness"]:
            out.append(_table(
                f"{head}: closed-loop stiffness under the force steps",
                ["Fext [N]", "Kcl [N/m]", "Kclm [N/m]", "dKcl [%]", "deflection [mm]", "settling [s]"],
                [[_f(m["fext_n"], "{:.0f}"), _f(m["kcl_n_per_m"], "{:.4g}"), _f(m["kclm_n_per_m"], "{:.4g}"),
                  _f(m["dkcl_pct"]), _f(1e3 * m["deflection_m"], "{:.3f}"), _f(m["settling_time_s"], "{:.3f}")]
                 for m in r["stiffness"]],
            ))
        if r["spring"]:
            a = r["spring"]
            out.append(_table(f"{head}: spring", ["quantity", "value"],
                              [["valve cycles P/N", "{}/{}".format(*a["valve_cycles"])],
                               ["force RMS error [N]", _pct(a["force_rms_error_n"])],
                               ["supply air [g]", _f(a["supply_air_g"], "{:.3f}")]]))
        if not r["stiffness"] and not r["spring"]:
            out.append(f"{head}: no measurement windows in the scenario")
        out += [f"note: {n}" for n in r["notes"]]
        out += [f"warning: {w}" for w in r.get("warnings", [])]
    return "\n\n".join(out)
