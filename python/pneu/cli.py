"""The ``pneu`` command line."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Any, Sequence

from pneu import _pneu, progress
from pneu._optional import require
from pneu._pneu import Tuning
from pneu.files import check_output, check_output_folder, write_atomic
from pneu.results import MCAP_ENCODINGS, mcap_format
from pneu.sizing import ORDERS
from pneu.tables import render, render_run


def _tune_bench(args: argparse.Namespace) -> int:
    """``pneu tune BENCH --kcl FROM..TO --force F [--overshoot P]``: the verified Bcl per Kcl."""
    from pneu.design import tune
    from pneu.files import Bench

    try:
        lo, hi = _kcl_range(args.kcl) if ".." in args.kcl else (float(args.kcl), float(args.kcl))
        n = args.points if hi > lo else 1
        if hi > lo and not 2 <= n <= _pneu.MAX_DESIGN_GRID:
            raise ValueError(f"--points = {n} must be in 2..{_pneu.MAX_DESIGN_GRID}")
        kcl = [lo * (hi / lo) ** (i / (n - 1)) for i in range(n)] if n > 1 else [lo]
        if args.force is None:
            raise ValueError("give the force step the loop must take: --force N")
        rows = tune(Bench.load(args.bench), kcl, args.force, args.overshoot)
    except (ValueError, OSError, argparse.ArgumentTypeError) as e:
        print(f"pneu tune: {e}", file=sys.stderr)
        return 2
    print(f"{args.bench}: Bcl for a {args.force:g} N force step, |dKcl| <= 5 %, overshoot <= {args.overshoot:g} %"
          " (each verified by a 12 s run)\n")
    print("| Kcl [N/m] | Bcl [N*s/m] | Bcl / minimum | verdict | dKcl [%] | overshoot [%] |")
    print("| --- | --- | --- | --- | --- | --- |")
    for r in rows:
        bcl = "-" if r["bcl_n_s_per_m"] is None else f"{r['bcl_n_s_per_m']:.4g}"
        fac = "-" if r["bcl_factor"] is None else f"{r['bcl_factor']:g}"
        print(f"| {r['kcl_n_per_m']:.3g} | {bcl} | {fac} | {r['verdict']} | {r['dkcl_pct']:.2f} | {r['overshoot_pct']:.0f} |")
    missed = [r for r in rows if r["bcl_n_s_per_m"] is None]
    for r in missed:
        print(f"\nKcl = {r['kcl_n_per_m']:.3g} N/m: {r['binding']}")
    if missed:
        print(f"\n{len(missed)} of {len(rows)} Kcl values do not meet the specification")
    return 0 if not missed else 1


def _tune(args: argparse.Namespace) -> int:
    if args.bench is not None:
        return _tune_bench(args)
    bcl = None if args.bcl == "min" else float(args.bcl)
    try:
        t = Tuning(args.mass, float(args.kcl), bcl)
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
    from pneu import figures

    return figures.run_overview(label, trace.arrays(), out)


def _print(bar: Any, text: str) -> None:
    """Prints to stdout without breaking a progress bar."""
    if hasattr(bar, "write"):
        bar.write(text, file=sys.stdout)
    else:
        print(text)


def _have_matplotlib(cmd: str) -> bool:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print(f"pneu {cmd}: matplotlib not installed (pip install 'pneu[plot]'); skipping plots", file=sys.stderr)
        return False
    return True


def _every(trace: _pneu.Trace, log_rate_hz: float | None) -> int:
    """The decimation that gives about ``log_rate_hz`` rows per second (1: every sample)."""
    t = trace.arrays()["time_s"]
    if not log_rate_hz or len(t) < 2:
        return 1
    return _pneu.log_every(float(t[1] - t[0]), log_rate_hz)


def _log_rate(s: str) -> float:
    v = float(s)  # argparse turns a ValueError into a usage error
    if not v > 0:
        raise ValueError(s)
    return v


def _writable(cmd: str, files: Sequence[str | None], folders: Sequence[str | None] = ()) -> bool:
    """Checks output paths before any work (:func:`pneu.files.check_output`,
    :func:`pneu.files.check_output_folder`). Prints a one-line error naming the path if not."""
    try:
        for f in filter(None, files):
            check_output(f)
        for d in filter(None, folders):
            check_output_folder(d)
    except ValueError as e:
        print(f"pneu {cmd}: {e}", file=sys.stderr)
        return False
    return True


def _write_json(path: Path, data: object) -> None:
    _pneu.write_text(path, json.dumps(data, indent=2, allow_nan=False, default=str))


def _reproduce(args: argparse.Namespace) -> int:
    names = _pneu.scenario_names()
    only = [n.strip() for n in args.only.split(",")] if args.only else names
    unknown = [n for n in only if n not in names]
    if unknown:
        quoted = ", ".join(f'"{n}"' for n in unknown)
        print(f"pneu reproduce: unknown entry {quoted}; known: {', '.join(names)}", file=sys.stderr)
        return 2
    out = Path(args.out)
    if not _writable("reproduce", [], [args.out, str(out / "mcap")]):
        return 2
    plots = not args.no_plots and _have_matplotlib("reproduce")
    summary: dict[str, object] = {}
    bar = progress.bar(only, "pneu reproduce", unit="table")
    for name in bar:
        if hasattr(bar, "set_postfix_str"):
            bar.set_postfix_str(name)
        text, traces = _pneu.run_scenario(name)
        s = json.loads(text)
        summary[name] = s
        _print(bar, render(name, s) + "\n")
        benches = {r["label"]: r["bench"]["name"] for r in s["runs"]}
        for label, tr in traces:
            meta = {"scenario": _pneu.scenario_toml(s["scenario"]["name"]), "entry": name}
            if label in benches:
                meta["bench"] = _pneu.bench_toml(benches[label])
            tr.save(out / "mcap" / f"{label}.mcap", mcap_format(args.mcap_encoding), meta, _every(tr, args.log_rate))
        if plots:
            from pneu import figures

            figures.for_entry(name, {label: tr.arrays() for label, tr in traces}, s, out / "figures")
    import datetime

    _write_json(out / "summary.json", {
        "format": "pneu-summary/1",
        "pneu_version": _pneu.__version__,
        "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "entries": summary,
    })
    print(f"wrote {out / 'summary.json'}, MCAP logs in {out / 'mcap'}" + (f", the papers' figures in {out / 'figures'}" if plots else ""))
    return 0


# --out writes a run's CSV log up to this simulated duration (s); a longer run's CSV (1.3 GB for
# an hour at 500 Hz) is written only when asked for with --csv
_CSV_IN_OUT_MAX_S = 600.0
_MCAP_ENCODING_HELP = ("the MCAP logs' messages: json (default; any JSON tool reads them) or cdr (ROS 2 float64 "
                       "messages, which Foxglove and the ROS 2 tools read: every value bit for bit, NaN included, "
                       "and several times faster to write, for long runs at the full log rate)")


def _run(args: argparse.Namespace) -> int:
    from pneu.files import Bench, Scenario
    from pneu.results import simulate_to_logs

    # the output paths first: a path that cannot be written fails before the run, not after
    if not _writable("run", [args.csv, args.mcap], [args.out]):
        return 2
    try:
        sc = Scenario.load(args.scenario)
        bench = Bench.load(args.bench) if args.bench else None
        if bench is None and _pneu.default_bench(args.scenario) is None:
            print(f'pneu run: give --bench for scenario "{args.scenario}" (a shipped bench: {_names("bench")})', file=sys.stderr)
            return 2
        bcl = None if args.bcl in (None, "min") else float(args.bcl)
        if args.bcl not in (None, "min") and args.kcl is None:
            print("pneu run: --bcl needs --kcl", file=sys.stderr)
            return 2
        b_used = bench if bench is not None else Bench.load(_pneu.default_bench(args.scenario) or "")
        label = sc["name"]
        if args.pil:
            return _run_pil(args, sc, b_used, bcl)
        logs: dict[Any, int] = {}
        left_out = None
        if args.out:
            out = Path(args.out)
            out.mkdir(parents=True, exist_ok=True)
            logs[out / f"{label}.mcap"] = 1
            if sc["duration_s"] <= _CSV_IN_OUT_MAX_S:
                logs[out / f"{label}.csv"] = 1
            else:
                left_out = out / f"{label}.csv"
        if args.mcap:
            logs[Path(args.mcap)] = 1
        if args.csv:
            logs[Path(args.csv)] = 1
        meta = {"scenario": sc.to_toml(), "bench": b_used.to_toml()}
        r = simulate_to_logs(sc, b_used, logs, metadata=meta, log_rate_hz=args.log_rate,
                             allow_infeasible=args.allow_infeasible, kcl_n_per_m=args.kcl, bcl_n_s_per_m=bcl,
                             mcap_encoding=args.mcap_encoding)
    except (ValueError, OSError) as e:
        print(f"pneu run: {e}", file=sys.stderr)
        return 2
    print(render_run(r.report))
    try:
        if args.out:
            _write_json(out / "report.json", r.report.to_dict())
            if _have_matplotlib("run"):
                _plot(label, r.preview.trace, out)
            what = "MCAP, CSV and figure" if left_out is None else "MCAP log and figure"
            print(f"wrote {out / 'report.json'} and the run's {what} in {out}")
            if left_out is not None:
                print(f"the CSV log is left out of {out}: the run lasts {sc['duration_s']:g} s, over "
                      f"{_CSV_IN_OUT_MAX_S:g} s; give --csv {left_out} to write it (or --log-rate to thin the logs)")
    except OSError as e:
        print(f"pneu run: {e}", file=sys.stderr)
        return 2
    if args.strict and any(run["warnings"] for run in r.report["runs"]):
        print("pneu run: --strict: the run finished with warnings", file=sys.stderr)
        return 1
    return 0


def _run_pil(args: argparse.Namespace, sc: Any, bench: Any, bcl: float | None) -> int:
    """``pneu run --pil m4f``: the run with the bench's controller on the emulated Cortex-M4F,
    checked against the same f32 controller on the host; the target's run is reported, judged
    and written as any run. Exit 1 when the traces differ."""
    from pneu.pil import simulate_pil

    p = simulate_pil(sc, bench, elf=args.pil_elf, allow_infeasible=args.allow_infeasible,
                     kcl_n_per_m=args.kcl, bcl_n_s_per_m=bcl)
    print(render_run(p.result.report))
    print(p.verdict())
    label = sc["name"]
    t = p.result.time_s
    every = 1 if args.log_rate is None or len(t) < 2 else _pneu.log_every(float(t[1] - t[0]), args.log_rate)
    meta = {"scenario": sc.to_toml(), "bench": bench.to_toml()}
    try:
        files = [Path(f) for f in (args.mcap, args.csv) if f]
        if args.out:
            out = Path(args.out)
            out.mkdir(parents=True, exist_ok=True)
            _write_json(out / "report.json", {**p.result.report.to_dict(), "pil": {
                "identical": p.identical, "difference": p.difference, "instructions_mean": p.instructions_mean,
                "instructions_max": p.instructions_max}})
            files.append(out / f"{label}.mcap")
            if sc["duration_s"] <= _CSV_IN_OUT_MAX_S:
                files.append(out / f"{label}.csv")
            if _have_matplotlib("run"):
                _plot(label, p.result.trace, out)
        for f in files:
            mcap = f.suffix == ".mcap"
            p.result.save(f, meta if mcap else None, every, mcap_format(args.mcap_encoding) if mcap else None)
        if args.out:
            print(f"wrote {out / 'report.json'} and the target's run in {out}")
    except OSError as e:
        print(f"pneu run: {e}", file=sys.stderr)
        return 2
    if not p.identical:
        return 1
    if args.strict and any(run["warnings"] for run in p.result.report["runs"]):
        print("pneu run: --strict: the run finished with warnings", file=sys.stderr)
        return 1
    return 0


def _design(args: argparse.Namespace) -> int:
    from pneu.design import design, spring
    from pneu.files import Bench

    if not _writable("design", [], [args.out]):
        return 2
    try:
        b = Bench.load(args.bench)
        if b.capabilities()["reference"] == "spring":
            r: Any = spring(b)
        else:
            factors = [float(f) for f in args.bcl_factors.split(",")] if args.bcl_factors else None
            kcl = None
            if args.kcl:
                lo, hi = args.kcl
                n = args.points
                if not 2 <= n <= _pneu.MAX_DESIGN_GRID:
                    raise ValueError(f"--points = {n} must be in 2..{_pneu.MAX_DESIGN_GRID}")
                kcl = [lo * (hi / lo) ** (i / (n - 1)) for i in range(n)]
            counter = progress.Counter("pneu design: probe runs")
            try:
                r = design(b, kcl_n_per_m=kcl, bcl_factors=factors, probe_force_n=args.probe_force, progress=counter)
            finally:
                counter.close()
        print(r.table())
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        _write_json(out / f"design_{r.bench}.json", r.data)
        wrote = [str(out / f"design_{r.bench}.json")]
        if _have_matplotlib("design"):
            wrote.append(str(r.plot(out)))
        if args.margins is not None and b.capabilities()["reference"] != "spring":
            wrote += _margins(b, args.margins, out)
    except (ValueError, OSError, ImportError) as e:
        print(f"pneu design: {e}", file=sys.stderr)
        return 2
    print(f"wrote {' and '.join(wrote)}")
    return 0


def _margins(b: Any, kcl: float, out: Path) -> list[str]:
    """Prints the margins of ``b``'s loop at ``kcl`` (minimal Bcl; 0: the bench's own Kcl) and
    its closed-loop poles beside the law's designed ones; draws the Bode plot."""
    from pneu import linear

    k = kcl or float(b["controller"]["kcl_n_per_m"])
    sys = linear.linearize(b, k)
    m = linear.margins(sys)
    print(f"\nloop broken at the valve command, Kcl = {k:.4g} N/m, Bcl minimal "
          f"({sys.nstates} states, sampled at {1 / sys.dt:g} Hz; closed loop "
          f"{'stable' if next(iter(m.values()))['closed_loop_stable'] else 'UNSTABLE'}):\n")
    print("| channel | gain margin | phase margin [deg] | gain crossover [Hz] | delay margin [ms] | delay margin [samples] |")
    print("| --- | --- | --- | --- | --- | --- |")
    for name, x in m.items():
        print(f"| {name} | {x['gain_margin']:.3g} | {x['phase_margin_deg']:.1f} | {x['gain_crossover_hz']:.1f} | "
              f"{1e3 * x['delay_margin_s']:.3g} | {x['delay_margin_samples']:.2f} |")
    designed = linear.designed_poles(b, k)
    if designed:
        cl = linear.poles(sys)
        print("\nthe law's designed poles [1/s] and the nearest closed-loop pole of the bench (each used once):")
        for name, ps in designed.items():
            for p in ps:
                near = min(cl, key=lambda q: abs(q - p))
                cl.remove(near)
                print(f"  {name:<9} {p.real:10.1f} {p.imag:+10.1f}j   bench {near.real:10.1f} {near.imag:+10.1f}j")
    wrote = []
    if _have_matplotlib("design --margins"):
        path = out / f"bode_{b['name'] or 'bench'}.png"
        wrote.append(linear.bode_plot(sys, path, f"{b['name']}: loop broken at the valve command, Kcl = {k:.4g} N/m"))
    return wrote


def _study(args: argparse.Namespace) -> int:
    from pneu import studies

    client = None
    if args.write_example:
        try:
            _pneu.write_text(args.file, studies.EXAMPLE)
        except OSError as e:
            print(f"pneu study: {e}", file=sys.stderr)
            return 2
        print(f"wrote {args.file}: a Monte Carlo study of abry16_test1 (edit it, then: pneu study {args.file})")
        return 0
    out = Path(args.out)
    try:
        # check the writer and the path before the runs, so that no study is lost to a missing
        # package or an unwritable --out
        check_output(out)
        if out.suffix != ".csv":
            require("pyarrow", "pneu study's Parquet output", extra="study")
        kw = studies.load(args.file)
        if args.n is not None:
            kw["n"] = args.n
        if args.seed is not None:
            kw["seed"] = args.seed
        executor: Any = args.executor
        if args.scheduler:
            distributed = require("distributed", "pneu study --scheduler", extra="study")
            client = distributed.Client(args.scheduler)
            executor = client
        df = studies.study(**kw, executor=executor, workers=args.workers)
        print(studies.summary(df))
        if out.suffix == ".csv":
            write_atomic(out, lambda tmp: df.to_csv(tmp, index=False))
        else:
            write_atomic(out, lambda tmp: df.to_parquet(tmp, index=False))
    except (ValueError, OSError, ImportError) as e:
        print(f"pneu study: {e}", file=sys.stderr)
        return 2
    finally:
        if client is not None:
            client.close()
    print(f"wrote {out} ({len(df)} runs)")
    return 0


def _size(args: argparse.Namespace) -> int:
    from pneu.sizing import size

    bcl = "min" if args.bcl == "min" else args.bcl.rstrip("x")
    try:
        r = size(mass_kg=args.mass, max_force_n=args.max_force, kcl_n_per_m=args.kcl, supply_pa=args.supply,
                 bcl=bcl, force_step_n=args.step, stroke_m=args.stroke, catalogue=args.catalogue, order=args.sort,
                 tube_bore_m=args.tube_bore)
    except (ValueError, OSError) as e:
        print(f"pneu size: {e}", file=sys.stderr)
        return 2
    print(r.table(args.top))
    return 0


def _columns(pairs: list[str] | None, cmd: str) -> dict[str, str]:
    """``["t=time_s:ms", "x=position_m:mm"]`` as a mapping; a pair without ``=`` is a usage error."""
    out: dict[str, str] = {}
    for p in pairs or []:
        name, sep, target = p.rpartition("=")
        if not sep or not name:
            raise ValueError(f"--column {p!r}: give YOUR_NAME=signal[:unit], e.g. 'x [mm]=position_m:mm'")
        out[name] = target
    return out


def _identify(args: argparse.Namespace) -> int:
    from pneu.files import Bench
    from pneu.identify import identify, plan

    what = args.args
    if what[0] != "plan" and not _writable("identify", [], [args.out]):
        return 2
    if what[0] == "plan" and len(what) == 2 and not _writable("identify plan", [what[1]]):
        return 2
    try:
        b = Bench.load(args.bench)
        if what[0] == "plan":
            if len(what) != 2:
                print("pneu identify plan: give the scenario file to write: pneu identify plan --bench B --fit G OUT.toml",
                      file=sys.stderr)
                return 2
            return _write("identify plan", what[1], plan(b, args.fit))
        if len(what) != 1:
            print("pneu identify: give one log (CSV or MCAP), or 'plan OUT.toml'", file=sys.stderr)
            return 2
        counter = progress.Counter("pneu identify: fit stages")
        try:
            r = identify(what[0], b, args.fit, columns=_columns(args.column, "identify"), segment_s=args.segment,
                         bootstrap=args.bootstrap, seed=args.seed, out=None, progress=counter)
        finally:
            counter.close()
        print(r.table())
        if not _have_matplotlib("identify"):
            return 2
        wrote = r.write(args.out)
    except (ValueError, OSError, ImportError) as e:
        print(f"pneu identify: {e}", file=sys.stderr)
        return 2
    except _pneu.SimulationError as e:
        print(f"pneu identify: the replay failed: {e}", file=sys.stderr)
        return 2
    print(f"wrote {', '.join(str(w) for w in wrote)}")
    return 0


def _bcl_factor(s: str) -> str:
    if s != "min":
        f = float(s.rstrip("x"))  # argparse turns a ValueError into a usage error
        if not f >= 1.0:
            raise ValueError(s)
    return s


def _kcl_range(s: str) -> tuple[float, float]:
    """``FROM..TO`` as ``(lo, hi)``; argparse reports the ArgumentTypeError as a usage error."""
    try:
        lo, hi = (float(x) for x in s.split(".."))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{s!r} is not FROM..TO (two numbers in N/m, e.g. 1e5..1e6)") from None
    if not (0 < lo < hi < math.inf):
        raise argparse.ArgumentTypeError(f"{s!r} needs 0 < FROM < TO, both finite (N/m)")
    return lo, hi


# `bench new`'s datasheet flags and the [valves.datasheet] fields they set
_DATASHEET_FLAGS = {"valve_c": "sonic_conductance_m3_s_pa", "valve_cv": "cv", "valve_kv": "kv",
                    "valve_qn": "nominal_flow_l_min", "valve_b": "critical_ratio"}


def _datasheet(args: argparse.Namespace) -> dict[str, float] | None:
    """The ``[valves.datasheet]`` fields ``bench new``'s flags give, or ``None`` without them."""
    given = {field: getattr(args, flag) for flag, field in _DATASHEET_FLAGS.items() if getattr(args, flag) is not None}
    if not given:
        return None
    if "critical_ratio" not in given:
        raise ValueError("--valve-b: a valve's datasheet rating needs its ISO 6358 critical ratio b "
                         "(0.3 where the datasheet gives none, the value the Cv rule assumes)")
    return given


def _tubes(args: argparse.Namespace) -> dict[str, float] | None:
    """The ``[tubes]`` fields ``bench new``'s ``--tube-length`` and ``--tube-bore`` give, or
    ``None`` without them."""
    if args.tube_length is None and args.tube_bore is None:
        return None
    if args.tube_length is None or args.tube_bore is None:
        raise ValueError("--tube-length and --tube-bore go together: a tube needs its length and its inner diameter (m)")
    return {"length_m": args.tube_length, "inner_diameter_m": args.tube_bore}


def _regulator(args: argparse.Namespace) -> dict[str, float] | None:
    """The ``[supply.regulator]`` fields ``bench new``'s ``--regulator-droop``,
    ``--regulator-flow`` and ``--reservoir-volume`` give, or ``None`` without them; some
    without the others is a usage error."""
    given = {"droop_pa": args.regulator_droop, "rated_flow_l_min": args.regulator_flow,
             "reservoir_volume_m3": args.reservoir_volume}
    if all(v is None for v in given.values()):
        return None
    if any(v is None for v in given.values()):
        raise ValueError("--regulator-droop, --regulator-flow and --reservoir-volume go together: a regulator needs its "
                         "droop (Pa) at a rated flow (l/min ANR) and the reservoir after it (m³)")
    return given


def _bench(args: argparse.Namespace) -> int:
    from pneu.files import Bench

    if args.action == "list":
        return _list("bench")
    try:
        if args.action == "new":
            b = Bench.new(bore_m=args.bore, rod_m=args.rod, stroke_m=args.stroke, mass_kg=args.mass,
                          supply_pa=args.supply, valve=args.valve, through_rod=args.through_rod,
                          name=Path(args.file).stem, valve_datasheet=_datasheet(args), tubes=_tubes(args),
                          regulator=_regulator(args))
            _pneu.write_text(os.fspath(args.file), b.new_text)
            print(f"wrote {args.file}")
            print(b.check_text(), end="")
            print("commissioning (also as comments in the file):")
            print(b.commissioning_text, end="")
            if b.commissioning["grid_points"] and not b.commissioning["verified"]:
                print(f"pneu bench new: warning: no tuning of {args.file} was verified; run pneu design on it",
                      file=sys.stderr)
            return 0
        if args.action == "check":
            print(Bench.load(args.name).check_text(), end="")
            return 0
        text = Bench.load(args.name).to_toml() if args.name.endswith(".toml") else _pneu.bench_toml(args.name)
    except (ValueError, OSError) as e:
        print(f"pneu bench: {e}", file=sys.stderr)
        return 2
    return _show_or_export(args, text)


def _scenario(args: argparse.Namespace) -> int:
    if args.action == "list":
        return _list("scenario")
    if not args.name:
        print(f"pneu scenario {args.action}: give a scenario name, one of: {_names('scenario')}", file=sys.stderr)
        return 2
    try:
        text = _pneu.scenario_toml(args.name)
    except ValueError as e:
        print(f"pneu scenario: {e}", file=sys.stderr)
        return 2
    return _show_or_export(args, text)


def _show_or_export(args: argparse.Namespace, text: str) -> int:
    """``show`` prints the TOML; ``export`` writes it to FILE (default NAME.toml)."""
    if args.action == "show":
        print(text)
        return 0
    return _write(f"{args.command} export", args.file or f"{Path(args.name).stem}.toml", text)


def _write(cmd: str, path: str, text: str) -> int:
    """Writes ``text`` to ``path`` atomically and says so; a path it cannot write is rc 2."""
    try:
        _pneu.write_text(path, text)
    except OSError as e:
        print(f"pneu {cmd}: {e}", file=sys.stderr)
        return 2
    print(f"wrote {path}")
    return 0


def _table(args: argparse.Namespace) -> int:
    if args.action == "default":
        return _write("table default", args.file, _pneu.FlowTable.default().to_csv())
    if args.action == "fit":
        from pneu.flow_table import fit_table

        if not args.out:
            print("pneu table fit: give the table file to write: pneu table fit MEASURED.csv OUT.csv", file=sys.stderr)
            return 2
        try:
            f = fit_table(args.file, _columns(args.column, "table fit"), neutral_voltage_v=args.neutral)
        except (OSError, ValueError) as e:
            print(f"pneu table fit: {e}", file=sys.stderr)
            return 2
        print(f"{args.file}: {f.summary()}")
        return _write("table fit", args.out, f.table.to_csv())
    from pneu.flow_table import read_table_matched

    try:
        t, matched = read_table_matched(args.file, _columns(args.column, "table"), neutral_voltage_v=args.neutral)
    except (OSError, ValueError) as e:
        # (the error names the file, with its line where there is one)
        print(f"pneu table: {e}", file=sys.stderr)
        return 2
    took = ", ".join(f"{q} <- {m!r}" for q, m in zip(("pressure_pa", "voltage_v", "mass_flow_kg_s"), matched) if m != q)
    if took:
        print(f"{args.file}: read {took}")
    if args.action == "convert":
        if not args.out:
            print("pneu table convert: give an output file", file=sys.stderr)
            return 2
        return _write("table convert", args.out, t.to_csv())
    p, u, q = t.arrays()
    print(f"{args.file}: valid flow table, {len(p)} pressures x {len(u)} voltages = {len(q)} entries")
    print(f"  pressure {p[0]:.6g} .. {p[-1]:.6g} Pa (absolute), voltage {u[0]:g} .. {u[-1]:g} V")
    print(f"  mass flow {q.min() * 1e3:.3f} .. {q.max() * 1e3:.3f} g/s (positive into the chamber)")
    return 0


def _names(kind: str) -> str:
    """The shipped names of ``kind`` (bench, scenario, entry) for help texts."""
    names = {"bench": _pneu.bench_names, "scenario": _pneu.shipped_scenario_names, "entry": _pneu.scenario_names}[kind]()
    return ", ".join(names)


def _list(kind: str) -> int:
    """``pneu bench list`` / ``pneu scenario list``: each shipped name and the first sentence
    of its description."""
    import textwrap

    from pneu.files import Bench, Scenario

    cls = Bench if kind == "bench" else Scenario
    names = _pneu.bench_names() if kind == "bench" else _pneu.shipped_scenario_names()
    width = max(len(n) for n in names)
    for n in names:
        d = " ".join(str(cls.load(n).to_dict().get("description", "")).split())
        first = d.split(": ")[0] if ": " in d[:100] else textwrap.shorten(d, 100, placeholder=" ...")
        print(f"{n:<{width}}  {first}")
    return 0


def _fmu(args: argparse.Namespace) -> int:
    from pneu.fmu import export_fmu

    try:
        out = export_fmu(args.bench, args.out, controller=args.controller, motion=args.motion)
    except (ValueError, OSError) as e:
        print(f"pneu fmu export: {e}", file=sys.stderr)
        return 2
    what = "controller" if args.controller else "plant, valves and sensors"
    print(f"wrote {out}: the {what} of {args.bench} (FMI 2.0 co-simulation, linux64)")
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``pneu design: argument --kcl: ... (pneu design --help
    lists the options)``, exit code 2, instead of the usage block and the error."""

    def error(self, message: str) -> Any:  # type: ignore[override]
        self.exit(2, f"{self.prog}: {message} ({self.prog} --help lists the options)\n")


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``pneu`` console script; returns the exit code."""
    p = _Parser(prog="pneu", description="pneu: electro-pneumatic actuator toolkit")
    p.add_argument("--version", action="version", version=f"pneu {_pneu.__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser("tune", help="(Kcl, Bcl) -> C1, C2, wn, xi, eq. (36)-(50) of [Abry16]; with a BENCH, the Bcl "
                                    "per Kcl that meets a force step and an overshoot, verified, and what limits it")
    t.add_argument("bench", nargs="?", help="a shipped bench or a bench .toml: recommend Bcl per Kcl on it")
    t.add_argument("--kcl", required=True, help="closed-loop stiffness Kcl (N/m); with a BENCH, a range FROM..TO")
    t.add_argument("--force", type=float, help="with a BENCH: the external-force step the loop must take (N)")
    t.add_argument("--overshoot", type=float, default=25.0, help="with a BENCH: the overshoot allowed (%%), default 25")
    t.add_argument("--points", type=int, default=7, help="with a BENCH: Kcl values over the range (default 7)")
    t.add_argument("--bcl", type=_number_or_min, default="min", help="closed-loop damping Bcl (N*s/m) or 'min'")
    t.add_argument("--mass", type=float, default=125.0, help="moving mass M (kg), default 125")
    t.set_defaults(func=_tune)
    r = sub.add_parser("reproduce", help="run every paper scenario; print the tables; write plots, MCAP, summary.json")
    r.add_argument("--out", default="pneu-out", help="output folder (default pneu-out)")
    r.add_argument("--only", default="", help="comma-separated entries, of: " + _names("entry"))
    r.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    r.add_argument("--log-rate", type=_log_rate, help="rows per second in the MCAP logs (default: every sample)")
    r.add_argument("--mcap-encoding", choices=list(MCAP_ENCODINGS), default="json", help=_MCAP_ENCODING_HELP)
    r.set_defaults(func=_reproduce)
    u = sub.add_parser("run", help="run a scenario (shipped name or .toml) on a bench (shipped name or .toml)")
    u.add_argument("scenario", help="a shipped scenario (" + _names("scenario") + ") or a scenario .toml")
    u.add_argument("--bench", help="a shipped bench (" + _names("bench") + ") or a bench .toml "
                                   "(default: the paper's bench of a shipped scenario)")
    u.add_argument("--kcl", type=float, help="closed-loop stiffness Kcl (N/m) for the whole run, replacing the scenario's schedule")
    u.add_argument("--bcl", type=_number_or_min, help="closed-loop damping Bcl (N*s/m) or 'min' (default), with --kcl")
    u.add_argument("--allow-infeasible", action="store_true", help="run a scenario beyond the bench's force, stiffness or stroke")
    u.add_argument("--strict", action="store_true",
                   help="exit 1 when the run finishes with a warning (a window far from its Kcl, a limit cycle); "
                        "the report and logs are still written")
    u.add_argument("--out", help="folder for report.json, the MCAP log, the figure, and the CSV log of a run up to "
                                 "10 min (a longer run's CSV only with --csv); the logs stream to disk as the run "
                                 "goes, so memory stays bounded whatever the duration")
    u.add_argument("--mcap", help="write the trace as MCAP")
    u.add_argument("--csv", help="write the trace as CSV")
    u.add_argument("--log-rate", type=_log_rate, help="rows per second in the MCAP and CSV logs (default: every sample)")
    u.add_argument("--mcap-encoding", choices=list(MCAP_ENCODINGS), default="json", help=_MCAP_ENCODING_HELP)
    u.add_argument("--pil", choices=["m4f"],
                   help="processor in the loop: the bench's controller (servo or predictive) in the firmware on an "
                        "emulated Cortex-M4F (QEMU), checked sample by sample against the same f32 controller on "
                        "the host; exit 1 when they differ. Needs qemu-system-arm and the firmware's pil image "
                        "(a clone: cd firmware && cargo build --release --target thumbv7em-none-eabihf "
                        "--features board-mps2-an386 --bin pil)")
    u.add_argument("--pil-elf", help="the pil image (default: $PNEU_PIL_ELF, or "
                                     "firmware/target/thumbv7em-none-eabihf/release/pil here or above)")
    u.set_defaults(func=_run)
    d = sub.add_parser("design", help="the design map: which (Kcl, Bcl) a bench holds, linear and simulated; "
                                      "for a spring bench its reachable (K, xe)")
    d.add_argument("bench", nargs="?", default="abry16_realistic",
                   help="a shipped bench (" + _names("bench") + ") or a bench .toml "
                        "(default abry16_realistic); a spring bench (zheng16_*) gives its (K, xe) region")
    d.add_argument("--out", default="pneu-design", help="folder for design_BENCH.json and .png (default pneu-design)")
    d.add_argument("--kcl", type=_kcl_range, help="Kcl range FROM..TO (N/m), log-spaced (default 3e4..8e6, grown downward when the bench's boundary lies near its floor)")
    d.add_argument("--points", type=int, default=25, help="Kcl values with --kcl (default 25)")
    d.add_argument("--bcl-factors", help="Bcl as multiples of the (43) minimum, comma-separated (default 1,1.5,2,3)")
    d.add_argument("--probe-force", type=float, help="the probe's external-force step (N), default 200 or a quarter of the force capacity if smaller")
    d.add_argument("--margins", type=float, nargs="?", const=0.0, metavar="KCL",
                   help="also the loop broken at the valve command at KCL (N/m; default the bench's Kcl), minimal "
                        "Bcl: gain, phase and delay margins per channel, the closed-loop poles beside the law's "
                        "designed ones, and bode_BENCH.png (needs the control extra)")
    d.set_defaults(func=_design)
    st = sub.add_parser("study", help="Monte Carlo or grid study: a scenario on many variants of a bench "
                                      "(a study TOML), every run's metrics to Parquet")
    st.add_argument("file", help="the study TOML: bench, scenario, n, seed and [vary.\"bench.FIELD\"] tables")
    st.add_argument("--out", default="study.parquet", help="Parquet file (or .csv) for the table (default study.parquet)")
    st.add_argument("-n", type=int, help="samples per grid combination (replaces the file's n)")
    st.add_argument("--seed", type=int, help="the sampling seed (replaces the file's seed)")
    st.add_argument("--executor", choices=["processes", "threads", "serial"], default="processes",
                    help="where the runs go (default processes: one per CPU)")
    st.add_argument("--workers", type=int, help="processes or threads (default: one per CPU)")
    st.add_argument("--scheduler", help="a Dask scheduler's address (tcp://host:8786): run on that cluster")
    st.add_argument("--write-example", action="store_true", help="write an example study file to FILE and stop")
    st.set_defaults(func=_study)
    z = sub.add_parser("size", help="the catalogue cylinders and valves that meet a specification, smallest first")
    z.add_argument("--mass", type=float, required=True, help="moving mass (kg)")
    z.add_argument("--max-force", type=float, required=True, help="largest external force (N)")
    z.add_argument("--kcl", type=_kcl_range, required=True, help="Kcl range FROM..TO (N/m)")
    z.add_argument("--bcl", type=_bcl_factor, default="min", help="'min' (default) or a multiple of the (43) minimum, e.g. 1.5x")
    z.add_argument("--supply", type=float, required=True, help="supply pressure (Pa absolute)")
    z.add_argument("--step", type=float, help="force step (N) to answer within the flow limit (default --max-force)")
    z.add_argument("--stroke", type=float, help="shortest stroke (m); default from the deflection at the softest Kcl")
    z.add_argument("--catalogue", help="a TOML file of more cylinders and valves (the shape of the shipped sizing.toml)")
    z.add_argument("--tube-bore", type=float,
                   help="inner diameter (m) of the tube from each valve to its chamber: each pair that meets the "
                        "specification gets the longest such tube that keeps it")
    z.add_argument("--top", type=int, default=10, help="candidates to list (default 10)")
    z.add_argument("--sort", choices=ORDERS, default="size",
                   help="size (default): the designs that meet first, smallest bore then valve class; margin: the "
                        "largest smallest margin first; force, flow, dynamics: that margin first")
    z.set_defaults(func=_size)
    b = sub.add_parser("bench", help="list, show, export, create or check a bench")
    bsub = b.add_subparsers(dest="action", required=True)
    bsub.add_parser("list", help="the shipped benches, each with its description")
    for act, hlp in [("show", "print a bench as TOML"), ("export", "write a bench as TOML")]:
        x = bsub.add_parser(act, help=hlp)
        x.add_argument("name", help="a shipped bench (" + _names("bench") + ") or a .toml")
        x.add_argument("file", nargs="?", help="output file for export (default NAME.toml)")
    x = bsub.add_parser("check", help="validate a bench and print what it derives")
    x.add_argument("name", help="a shipped bench (" + _names("bench") + ") or a bench .toml")
    x = bsub.add_parser("new", help="write a complete bench TOML for your cylinder (SI units, absolute Pa)")
    x.add_argument("--bore", type=float, required=True, help="bore diameter (m)")
    x.add_argument("--rod", type=float, required=True, help="rod diameter (m)")
    x.add_argument("--stroke", type=float, required=True, help="stroke (m)")
    x.add_argument("--mass", type=float, required=True, help="moving mass (kg)")
    x.add_argument("--supply", type=float, required=True, help="supply pressure (Pa absolute)")
    x.add_argument("--valve", choices=_pneu.bench_new_valves(), default="servovalves",
                   help="servovalves: [Abry16] backstepping (default); on_off: [Zheng16] predictive; proportional: PID spring")
    x.add_argument("--through-rod", action="store_true",
                   help="a through-rod (symmetric) cylinder, as [Abry16]'s; the default is single-rod, the rod in chamber N")
    x.add_argument("--valve-c", type=float, metavar="C",
                   help="the valves' ISO 6358 sonic conductance from their datasheet (m³/(s·Pa); "
                        "1 dm³/(s·bar) = 1e-8): the orifices follow the ISO 6358 law")
    x.add_argument("--valve-b", type=float, metavar="B", help="the datasheet's ISO 6358 critical ratio b")
    x.add_argument("--valve-cv", type=float, metavar="CV", help="the datasheet's Cv instead of C (C = 4e-8*Cv)")
    x.add_argument("--valve-kv", type=float, metavar="KV", help="the datasheet's Kv instead of C (Kv = 0.865*Cv)")
    x.add_argument("--valve-qn", type=float, metavar="QN",
                   help="the datasheet's nominal flow (l/min, 6 to 5 bar gauge) instead of C")
    x.add_argument("--tube-length", type=float, metavar="M",
                   help="a tube of this length (m) between each valve port and its chamber (with --tube-bore)")
    x.add_argument("--tube-bore", type=float, metavar="M", help="the tube's inner diameter (m): 4e-3 for 6 mm tubing")
    x.add_argument("--regulator-droop", type=float, metavar="PA",
                   help="a regulator whose outlet falls this far (Pa) below the supply at --regulator-flow "
                        "(with --regulator-flow and --reservoir-volume)")
    x.add_argument("--regulator-flow", type=float, metavar="L_MIN", help="the flow (l/min ANR) the droop is rated at")
    x.add_argument("--reservoir-volume", type=float, metavar="M3",
                   help="the volume (m³) between the regulator and the valves: receiver, bowl and line")
    # the default since the [Abry16] law took single-rod cylinders; accepted so that old scripts run
    x.add_argument("--single-rod", action="store_true", help=argparse.SUPPRESS)
    x.add_argument("file", help="the bench file to write")
    b.set_defaults(func=_bench)
    f = sub.add_parser("fmu", help="export a bench or its controller as an FMI 2.0 co-simulation FMU (Linux x86-64)")
    fsub = f.add_subparsers(dest="action", required=True)
    x = fsub.add_parser("export", help="write BENCH's plant, valves and sensors (or with --controller its controller) as OUT.fmu",
                        description="Inputs, outputs and parameters are listed in the FMU's modelDescription.xml; "
                                    "docs/fmu.md shows the FMUs in FMPy, OMSimulator and Simulink.")
    x.add_argument("bench", help="a shipped bench (" + _names("bench") + ") or a bench .toml")
    x.add_argument("out", help="the .fmu file to write")
    x.add_argument("--controller", action="store_true", help="the bench's controller instead of its plant")
    x.add_argument("--motion", metavar="SCENARIO",
                   help="an imposed-motion bench: play this scenario's [motion] inside the FMU (otherwise the motion is "
                        "an input)")
    f.set_defaults(func=_fmu)
    i = sub.add_parser("identify", help="fit a bench to a recorded log (CSV or MCAP), or write the excitation plan that makes one",
                       description="pneu identify LOG --bench B --fit friction,valve [--out DIR]: fit the groups to the log and "
                                   "write the fitted bench, the report and the before/after replay figure. "
                                   "pneu identify plan --bench B --fit GROUPS OUT.toml: write the scenario that excites them.")
    i.add_argument("args", nargs="+", metavar="LOG | plan OUT.toml", help="a log (CSV or MCAP), or 'plan' and the scenario to write")
    i.add_argument("--bench", required=True, help="the bench to start from: a shipped bench (" + _names("bench") + ") or a bench .toml")
    i.add_argument("--fit", required=True,
                   help="comma-separated groups: " + ", ".join(_pneu.fit_groups()))
    i.add_argument("--out", default="pneu-identify", help="folder for fitted.toml, report.md, report.json, replay.png")
    signals, units = _pneu.log_signals()
    i.add_argument("--column", action="append", metavar="NAME=SIGNAL[:UNIT]",
                   help="map a log column to a pneu signal, e.g. 'x [mm]=position_m:mm' or 'p1=pressure_p_pa:bar_g' "
                        f"(repeat). Signals: {', '.join(signals)}. Units: {units}")
    i.add_argument("--segment", type=float, default=0.2, help="replay segment (s), default 0.2")
    i.add_argument("--bootstrap", type=int, default=0, metavar="N",
                   help="also give segment-bootstrap intervals and biases from N refits (20 to 2000; each costs "
                        "about half the first fit); default 0, none")
    i.add_argument("--seed", type=int, default=1, help="seed of the bootstrap's draws, default 1")
    i.set_defaults(func=_identify)
    sc = sub.add_parser("scenario", help="list, show or export a shipped scenario")
    sc.add_argument("action", choices=["list", "show", "export"])
    sc.add_argument("name", nargs="?", help="a shipped scenario: " + _names("scenario"))
    sc.add_argument("file", nargs="?", help="output file for export (default NAME.toml)")
    sc.set_defaults(func=_scenario)
    tb = sub.add_parser("table", help="inspect, validate or convert a flow-table CSV (pressure_pa,voltage_v,mass_flow_kg_s)")
    tb.add_argument("action", choices=["show", "convert", "default", "fit"],
                    help="show: validate and summarise; convert: rewrite normalised; default: write the default table; "
                         "fit: project a measured characterisation (any column order and delimiter) onto a valid table")
    tb.add_argument("file")
    tb.add_argument("out", nargs="?")
    tb.add_argument("--neutral", type=float, default=5.0, help="neutral voltage (V), default 5")
    tb.add_argument("--column", action="append", metavar="NAME=COLUMN[:UNIT]",
                    help="map your column to pressure_pa, voltage_v or mass_flow_kg_s, e.g. 'p [bar]=pressure_pa:bar' "
                         "(columns already so named are found in any order and delimiter)")
    tb.set_defaults(func=_table)
    # `pneu identify plan --bench B --fit G OUT.toml`: argparse does not take a positional
    # after the options for a variable-length one, so identify's trailing positionals are
    # collected here
    args, extra = p.parse_known_args(argv)
    if extra and (getattr(args, "func", None) is not _identify or any(x.startswith("-") for x in extra)):
        p.error(f"unrecognized arguments: {' '.join(extra)}")
    if extra:
        args.args += extra
    try:
        code = int(args.func(args))
        sys.stdout.flush()
    except BrokenPipeError:
        # the reader closed the pipe (`pneu size ... | head -1`): stop quietly, as a Unix tool
        # does; stdout goes to /dev/null so that the interpreter's last flush cannot raise again
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    return code


if __name__ == "__main__":
    sys.exit(main())
