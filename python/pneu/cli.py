"""The ``pneu`` command line."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pneu import _pneu
from pneu._pneu import Tuning
from pneu.tables import render


def _tune(args: argparse.Namespace) -> int:
    bcl = None if args.bcl == "min" else float(args.bcl)
    try:
        t = Tuning(args.mass, args.kcl, bcl)
    except ValueError as e:
        print(f"pneu tune: {e}", file=sys.stderr)
        return 2
    print(f"Kcl = {t.kcl_n_per_m:.6g} N/m   Bcl = {t.bcl_n_s_per_m:.6g} N*s/m   M = {args.mass:g} kg")
    print(f"C1  = {t.c1_per_s:.6g} 1/s")
    print(f"C2  = {t.c2_per_s:.6g} 1/s")
    print(f"wn  = {t.natural_frequency_rad_s:.6g} rad/s")
    print(f"xi  = {t.damping_ratio:.6g}")
    print(f"G   = {t.static_gain_m_per_n:.6g} m/N")
    return 0


def _number_or_min(s: str) -> str:
    if s != "min":
        float(s)  # argparse turns the ValueError into a usage error (exit 2)
    return s


def _plot(label: str, trace: _pneu.Trace, out: Path) -> Path:
    from pneu import plot

    arrays = trace.arrays()
    return (plot.abry16 if label.startswith("abry16") else plot.zheng16)(label, arrays, out)


def _reproduce(args: argparse.Namespace) -> int:
    names = _pneu.scenario_names()
    only = [n.strip() for n in args.only.split(",")] if args.only else names
    unknown = [n for n in only if n not in names]
    if unknown:
        print(f"pneu reproduce: unknown scenario(s) {unknown}; choose from {names}", file=sys.stderr)
        return 2
    out = Path(args.out)
    (out / "mcap").mkdir(parents=True, exist_ok=True)
    plots = not args.no_plots
    if plots:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            print("pneu reproduce: matplotlib not installed (pip install 'pneu[plot]'); skipping plots", file=sys.stderr)
            plots = False
    summary: dict[str, object] = {}
    for name in only:
        text, traces = _pneu.run_scenario(name)
        s = json.loads(text)
        summary[name] = s
        print(render(name, s))
        print()
        for label, tr in traces:
            tr.save_mcap(out / "mcap" / f"{label}.mcap")
            if plots:
                _plot(label, tr, out)
        if plots and name == "abry16_test6":
            from pneu import plot

            plot.fig16(s["rows"], out)
    tmp = out / ".summary.json.tmp"
    tmp.write_text(json.dumps(summary, indent=2, allow_nan=False, default=str))
    tmp.replace(out / "summary.json")
    print(f"wrote {out / 'summary.json'}, MCAP logs in {out / 'mcap'}" + (", PNG figures" if plots else ""))
    return 0


def _run(args: argparse.Namespace) -> int:
    if args.scenario not in _pneu.scenario_names():
        print(f"pneu run: unknown scenario {args.scenario!r}", file=sys.stderr)
        return 2
    text, traces = _pneu.run_scenario(args.scenario)
    print(render(args.scenario, json.loads(text)))
    for label, tr in traces[:1]:
        if args.mcap:
            tr.save_mcap(Path(args.mcap))
        if args.csv:
            tr.save_csv(Path(args.csv))
    return 0


def _bench(args: argparse.Namespace) -> int:
    try:
        text = _pneu.bench_toml(args.name)
    except ValueError as e:
        print(f"pneu bench: {e}", file=sys.stderr)
        return 2
    if args.action == "show":
        print(text)
    else:
        Path(args.file or f"{args.name}.toml").write_text(text)
    return 0


def _table(args: argparse.Namespace) -> int:
    if args.action == "default":
        Path(args.file).write_text(_pneu.FlowTable.default().to_csv())
        return 0
    try:
        t = _pneu.FlowTable.from_csv(Path(args.file).read_text(), args.neutral)
    except (OSError, ValueError) as e:
        print(f"pneu table: {args.file}: {e}", file=sys.stderr)
        return 2
    if args.action == "convert":
        if not args.out:
            print("pneu table convert: give an output file", file=sys.stderr)
            return 2
        Path(args.out).write_text(t.to_csv())
        return 0
    p, u, q = t.arrays()
    print(f"{args.file}: valid flow table, {len(p)} pressures x {len(u)} voltages = {len(q)} entries")
    print(f"  pressure {p[0]:.6g} .. {p[-1]:.6g} Pa (absolute), voltage {u[0]:g} .. {u[-1]:g} V")
    print(f"  mass flow {q.min() * 1e3:.3f} .. {q.max() * 1e3:.3f} g/s (positive into the chamber)")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``pneu`` console script; returns the exit code."""
    p = argparse.ArgumentParser(prog="pneu", description="pneu: electro-pneumatic actuator toolkit")
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser("tune", help="(Kcl, Bcl) -> C1, C2, wn, xi, eq. (36)-(50) of [Abry16]")
    t.add_argument("--kcl", type=float, required=True, help="closed-loop stiffness Kcl (N/m)")
    t.add_argument("--bcl", type=_number_or_min, default="min", help="closed-loop damping Bcl (N*s/m) or 'min'")
    t.add_argument("--mass", type=float, default=125.0, help="moving mass M (kg), default 125")
    t.set_defaults(func=_tune)
    r = sub.add_parser("reproduce", help="run every paper scenario; print the tables; write plots, MCAP, summary.json")
    r.add_argument("--out", default="pneu-out", help="output folder (default pneu-out)")
    r.add_argument("--only", default="", help="comma-separated scenario names")
    r.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    r.set_defaults(func=_reproduce)
    u = sub.add_parser("run", help="run one scenario on its default bench")
    u.add_argument("scenario")
    u.add_argument("--mcap", help="write the trace as MCAP")
    u.add_argument("--csv", help="write the trace as CSV")
    u.set_defaults(func=_run)
    b = sub.add_parser("bench", help="print or write a default bench as TOML")
    b.add_argument("action", choices=["show", "export"])
    b.add_argument("name", help="abry16_realistic | abry16_realistic_with_observer | abry16_ideal | zheng16_onoff | zheng16_onoff_paper | zheng16_proportional")
    b.add_argument("file", nargs="?", help="output file for export (default NAME.toml)")
    b.set_defaults(func=_bench)
    tb = sub.add_parser("table", help="inspect, validate or convert a flow-table CSV (pressure_pa,voltage_v,mass_flow_kg_s)")
    tb.add_argument("action", choices=["show", "convert", "default"], help="show: validate and summarise; convert: rewrite normalised; default: write the default table")
    tb.add_argument("file")
    tb.add_argument("out", nargs="?")
    tb.add_argument("--neutral", type=float, default=5.0, help="neutral voltage (V), default 5")
    tb.set_defaults(func=_table)
    args = p.parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
