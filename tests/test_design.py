"""The design map from Python and the CLI (issue 13): the boundaries the Rust tests check, the
table and the figure, and clear errors."""

import json
import math
import subprocess
import sys

import pytest

import pneu


def _row(m: pneu.DesignMap, factor: float) -> dict:
    return next(b for b in m.boundaries if b["bcl_factor"] == factor)


def test_design_map_of_the_realistic_bench_without_budget(tmp_path):
    b = pneu.Bench.load("abry16_realistic")
    b.controller.force_gain_budget_per_s = None
    m = pneu.design(b, bcl_factors=[1.0])
    r = _row(m, 1.0)
    lo, hi, sim = r["linear_without_dry_friction_kcl"], r["linear_small_signal_kcl"], r["simulated_kcl"]
    # the linear bracket (dry friction removed / at its small-signal slope), and the nonlinear
    # bench above it: the spool overlap's dead band lowers the small-signal valve gain
    assert 1.1e6 < lo < hi < sim < 2.0 * hi, r
    # the README's "limit-cycles from about 1.7e6 N/m"
    assert 1.5e6 < sim < 1.95e6
    # below the boundary the probes settle with the paper's |dKcl| < 10 %, above it they do not
    row = [p for p in m.points if p["bcl_factor"] == 1.0]
    for p in row:
        if 2e5 <= p["kcl_n_per_m"] < sim:
            assert p["verdict"] == "settled" and abs(p["dkcl_pct"]) < 10.0, p
        if p["kcl_n_per_m"] > 1.1 * sim:
            assert p["verdict"] in ("limit_cycle", "diverged"), p
            assert p["dkcl_pct"] is None  # NaN in Rust: no stiffness from an oscillating run
    # static limits: (Ps - Patm)*A = 6e5 * 7238 mm²
    assert m.limits["force_capacity_n"][0] == pytest.approx(6e5 * 7.238e-3, rel=1e-12)
    text = m.table()
    assert "| 1 |" in text and f"{sim:.2e}" in text


def test_cli_design_writes_table_json_and_figure(tmp_path):
    import matplotlib
    r = subprocess.run(
        [sys.executable, "-m", "pneu.cli", "design", "abry16_realistic", "--out", str(tmp_path),
         "--bcl-factors", "1,2", "--kcl", "1e5..6e6", "--points", "8"],
        capture_output=True, text=True, check=False,
    )
    assert r.returncode == 0, r.stderr
    assert "Design map of abry16_realistic" in r.stdout
    data = json.loads((tmp_path / "design_abry16_realistic.json").read_text())
    assert len(data["points"]) == 16 and [b["bcl_factor"] for b in data["boundaries"]] == [1.0, 2.0]
    # the paper's tested tunings are marked on its bench
    assert {"abry16_test1", "abry16_test3"} <= {t["label"] for t in data["tested"]}
    png = tmp_path / "design_abry16_realistic.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000


def test_design_reports_progress_as_probe_runs_finish():
    calls = []
    pneu.design("abry16_realistic", kcl_n_per_m=[1e5, 5e5], bcl_factors=[1.0], probe_s=3.0,
                progress=lambda done, total: calls.append((done, total)))
    # two grid points, then (no boundary inside this range: no bisection) the final call
    assert calls[:2] == [(1, 7), (2, 7)] and calls[-1] == (7, 7)
    assert all(d <= t for d, t in calls) and [d for d, _ in calls] == sorted(d for d, _ in calls)


def test_design_refuses_what_it_cannot_map(tmp_path):
    with pytest.raises(ValueError, match="no linearisation"):
        pneu.design("zheng16_onoff")  # a switching controller: its map is pneu.spring
    with pytest.raises(ValueError, match="Bcl factors >= 1"):
        pneu.design("abry16_realistic", bcl_factors=[0.5])
    r = subprocess.run([sys.executable, "-m", "pneu.cli", "design", "abry16_pva", "--bcl-factors", "0.5",
                        "--out", str(tmp_path)], capture_output=True, text=True, check=False)
    assert r.returncode == 2 and "pneu design:" in r.stderr and "Traceback" not in r.stderr
    r = subprocess.run([sys.executable, "-m", "pneu.cli", "design", "--kcl", "5e6..1e5"],
                       capture_output=True, text=True, check=False)
    assert r.returncode == 2  # a usage error, not a traceback


def test_every_run_report_carries_its_verdict():
    run = pneu.simulate("abry16_test2")
    o = run.report["runs"][0]["oscillation"]
    # test 2 ends 1 s after its last force step: at rest within the noise floor
    assert o["verdict"] == "settled" and o["position_amplitude_m"] < 5e-6
    assert 0.0 <= o["flow_limit_fraction"] < 0.01
    assert math.isclose(o["to_s"], 15.0, abs_tol=0.01)


def test_size_from_python_and_cli_with_a_catalogue_file(tmp_path):
    extra = tmp_path / "parts.toml"
    extra.write_text('[[cylinder]]\nstandard = "my shop"\nbore_m = 0.11\nrod_m = 0.025\nstrokes_m = [0.045]\n')
    r = pneu.size(mass_kg=125, max_force_n=1500, force_step_n=500, kcl_n_per_m=(1e5, 1.5e6),
                  supply_pa=7e5, catalogue=extra)
    mine = [c for c in r.meeting if c["standard"] == "my shop"]
    assert mine and mine[0]["stroke_m"] == pytest.approx(0.045)
    assert len(r.candidates) == 11 * 5
    out = subprocess.run(
        [sys.executable, "-m", "pneu.cli", "size", "--mass", "20", "--max-force", "800", "--kcl", "1e4..5e5",
         "--supply", "6e5", "--top", "3"], capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr
    assert "No pair of the 50 meets the specification" in out.stdout and "bound by dynamics" in out.stdout
    bad = subprocess.run(
        [sys.executable, "-m", "pneu.cli", "size", "--mass", "20", "--max-force", "800", "--kcl", "1e4..5e5",
         "--supply", "6e5", "--catalogue", str(tmp_path / "missing.toml")], capture_output=True, text=True, check=False)
    assert bad.returncode == 2 and "missing.toml" in bad.stderr and "Traceback" not in bad.stderr
    with pytest.raises(ValueError, match="specification"):
        pneu.size(mass_kg=20, max_force_n=800, kcl_n_per_m=(5e5, 1e4), supply_pa=6e5)


def test_spring_region_of_the_onoff_bench_from_python_and_cli(tmp_path):
    r = pneu.spring("zheng16_onoff")
    # [Zheng16] experiment 1 asks for 15 N/mm about 5 mm; experiment 2 spans 5-25 N/mm
    near = min(r.reach, key=lambda x: abs(x["equilibrium_m"] - 5e-3))
    assert near["min_n_per_m"] < 15e3 < near["max_n_per_m"]
    assert all(x["min_n_per_m"] < x["max_n_per_m"] for x in r.reach)
    a, b = r.data["pulse"]
    assert a["fill_dk_n_per_m"] > 0 > a["exhaust_dk_n_per_m"] and r.data["min_pulse_s"] > 0
    out = subprocess.run([sys.executable, "-m", "pneu.cli", "design", "zheng16_onoff", "--out", str(tmp_path)],
                         capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr
    assert "Spring region of zheng16_onoff" in out.stdout and "one shortest valve pulse" in out.stdout
    assert json.loads((tmp_path / "design_zheng16_onoff.json").read_text())["reach"]


def test_bench_new_is_commissioned_on_its_own_map_and_the_file_says_how(tmp_path):
    """`pneu bench new` writes the tuning its design map verifies, with the reasons as comments."""
    out = tmp_path / "c.toml"
    r = subprocess.run([sys.executable, "-m", "pneu.cli", "bench", "new", "--bore", "0.05", "--rod", "0.02",
                        "--stroke", "0.3", "--mass", "12", "--supply", "6e5", str(out)],
                       capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    text = out.read_text()
    assert "# Kcl and Bcl chosen by `pneu bench new`" in text and "verified by a 12 s run with the probe's force step: settled" in text
    b = pneu.Bench.load(out)
    c = pneu.Bench.new(bore_m=0.05, rod_m=0.02, stroke_m=0.3, mass_kg=12.0, supply_pa=6e5).commissioning
    assert c["verified"] and c["margin"] >= 2.0
    # the file holds the chosen Kcl (not the 125 kg bench's 5e5), and it is the one reported
    assert b.controller.kcl_n_per_m == c["kcl_n_per_m"] != 5e5
    # the long stroke: no constant Kpneu is reachable everywhere, so the reference follows
    assert b.default_kpneu == "follows_position"
    assert c["kpneu_band_n_per_m"][0] > c["kpneu_band_n_per_m"][1]


def test_tune_recommends_a_verified_bcl_and_names_the_limit_where_none_holds(tmp_path):
    """`pneu tune BENCH`: the Bcl per Kcl for a force step and an overshoot, verified on the
    bench, and where nothing meets it, the binding limit with numbers."""
    from pneu.design import tune

    assert pneu.tune is tune  # the package exports it, as pneu.design
    rows = tune("abry16_realistic", [1e5, 6.32e5, 1.59e6, 4e6], force_n=500.0, overshoot_pct=25.0)
    met = [r for r in rows if r["bcl_n_s_per_m"] is not None]
    # the paper's range holds at the (43) minimum: 0-7 % overshoot, |dKcl| under 0.5 %
    assert [r["kcl_n_per_m"] for r in met] == [1e5, 6.32e5]
    for r in met:
        assert r["bcl_factor"] == 1.0 and r["verdict"] == "settled"
        assert r["overshoot_pct"] <= 25.0 and abs(r["dkcl_pct"]) <= 5.0
        assert r["bcl_n_s_per_m"] == pytest.approx(pneu.tuning.min_damping(125.0, r["kcl_n_per_m"]), rel=1e-12)
    high, top = rows[2], rows[3]
    # at 1.59e6 N/m the overshoot (44 %) is the dynamics' and no single change fixes it
    assert high["overshoot_pct"] > 25.0 and high["binding"].startswith("dynamics: at Bcl = 1 x the minimum, overshoot")
    assert "lower Kcl" in high["binding"]
    # at 4e6 N/m the valves' force rate binds: a 500 N step against 341 N, 47 % larger orifices
    assert top["binding"].startswith("valve flow: the 500 N step needs 47 % more force rate")
    assert "supply_area_m2 >= 2.771e-05" in top["binding"] or "supply_area_m2 >= 2.771e-5" in top["binding"]
    # the CLI prints the table and exits 1 when some Kcl misses the specification
    r = subprocess.run([sys.executable, "-m", "pneu.cli", "tune", "abry16_realistic", "--kcl", "1e5..6.32e5",
                        "--points", "2", "--force", "500"], capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    assert "| 1e+05 | 7067 | 1 | settled |" in r.stdout
    bad = subprocess.run([sys.executable, "-m", "pneu.cli", "tune", "abry16_realistic", "--kcl", "1e5..6e5"],
                         capture_output=True, text=True, check=False)
    assert bad.returncode == 2 and "--force" in bad.stderr
    with pytest.raises(ValueError, match="Kcl values above the moving mass"):
        tune("abry16_realistic", [100.0], force_n=500.0)


def test_every_empty_cell_of_the_design_table_says_why():
    """Issue 33, part 4: no bare "-" in the boundary table; each reason has its legend line."""
    b = pneu.Bench.new(bore_m=0.025, rod_m=0.01, stroke_m=0.1, mass_kg=1.0, supply_pa=7e5, name="one")
    table = pneu.design(b).table()
    rows = [line for line in table.splitlines()
            if line.startswith("| ") and not line.startswith(("| Bcl", "| ---"))]
    cells = [c.strip() for r in rows for c in r.strip("|").split("|")]
    assert len(rows) == 4 and "-" not in cells
    # the grid grew below the default 3e4 N/m floor for this 1 kg loop, to the softest Kcl its
    # 62 N probe can push (4 F / half stroke = 4.94e3 N/m, at the default grid's spacing)
    points = pneu.design(b, bcl_factors=[1.0]).points
    assert 4.94e3 <= points[0]["kcl_n_per_m"] < 3e4 and len(points) > 25
    # at 3x Bcl the linearisation is unstable from the grown grid's first point, and at 2x and
    # 3x none of its probes settles within the 5 µm floor (stick-slip creep)
    assert f"< {points[0]['kcl_n_per_m']:.2e}" in cells and "none settled" in cells
    for mark in ("< K", "none settled"):
        assert f'"{mark}":' in table
    # the probe is a quarter of the smaller force capacity, in four significant digits
    assert "(probe: a 61.71 N force step;" in table
    # at minimal Bcl the linear boundary (small-signal friction) is within 25 % of the
    # simulated one (the acceptance); the row holds both
    lin, sim = (float(c) for c in rows[0].strip("|").split("|")[2:4])
    assert abs(lin / sim - 1) <= 0.25, rows[0]


def test_design_margins_without_python_control_names_the_extra_and_exits_2(tmp_path):
    code = f"""
import sys, importlib.abc
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name == "control" or name.startswith("control."):
            raise ImportError("blocked")
sys.meta_path.insert(0, Block())
from pneu.cli import main
sys.argv = ["pneu", "design", "abry16_realistic", "--bcl-factors", "1", "--margins", "--out", {str(tmp_path)!r}]
sys.exit(main())
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert r.returncode == 2 and "pip install 'pneu[control]'" in r.stderr, r.stderr
