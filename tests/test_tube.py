"""Tubes between the valves and the chambers (issue 30, part 1), from Python and the CLI: the
shipped 2 m bench runs, batches and checks; a bad tube is refused by name; a zero length is no
tube. The model itself is checked against the published step response in
crates/pneu-sim/tests/tube.rs."""

import re
import subprocess
import sys

import numpy as np
import pytest

import pneu


def test_the_2_m_bench_describes_its_tubes():
    b = pneu.Bench.load("abry16_tube")
    assert b.tubes.length_m == 2.0 and b.tubes.inner_diameter_m == 6e-3
    t = b.check()["tubes"]
    # 5 segments: ceil(8*2 m*100 Hz/343 m/s); L/c = 2/343.1 s; 2 * π(3 mm)² m³
    assert t["segments"] == 5
    assert t["transport_delay_s"] == pytest.approx(2.0 / (1.4 * 287 * 293) ** 0.5, rel=1e-12)
    assert t["volume_m3"] == pytest.approx(2.0 * np.pi * 3e-3**2, rel=1e-12)
    assert pneu.Bench.load("abry16_realistic").check()["tubes"] is None


def test_a_bad_tube_is_refused_naming_the_field():
    b = pneu.Bench.load("abry16_tube")
    b.tubes.inner_diameter_m = -6e-3
    with pytest.raises(ValueError, match="inner_diameter_m"):
        b.check()
    b = pneu.Bench.load("abry16_tube")
    b.tubes.roughness_m = 4e-3
    with pytest.raises(ValueError, match="roughness_m.*half the inner diameter"):
        b.check()
    with pytest.raises(ValueError, match="segment count from 1 to 8"):
        pneu.Bench.from_toml('extends = "abry16_tube"\n[tubes]\nlength_m = 1.0\ninner_diameter_m = 4e-3\nsegments = 9\n')


def test_a_zero_length_tube_runs_as_no_tube_bit_for_bit():
    plain = pneu.Bench.load("abry16_realistic")
    zero = pneu.Bench.load("abry16_tube")
    zero.tubes.length_m = 0.0
    zero.plant_step_s = plain.plant_step_s
    a = pneu.simulate("abry16_test2", plain).trace.arrays()
    b = pneu.simulate("abry16_test2", zero).trace.arrays()
    assert a.keys() == b.keys()
    assert all(np.array_equal(a[k], b[k]) for k in a)


def test_batches_step_a_tubed_bench_lane_for_lane():
    b = pneu.BatchBench("abry16_tube", 2)
    b.reset(seed=3)
    cmd = np.array([[5.0, 5.0], [6.0, 4.0]])
    for _ in range(50):
        obs, status = b.step(cmd)
    assert not status.any() and np.isfinite(obs).all()
    one = pneu.BatchBench("abry16_tube", 1)
    one.reset(seed=4)
    for _ in range(50):
        o1, _ = one.step(cmd[1:2])
    assert np.array_equal(o1[0], obs[1])
    # the open valve has moved the piston; the closed one has not
    assert obs[1, 4] != 0.0


def test_bench_check_prints_the_tubes():
    r = subprocess.run([sys.executable, "-m", "pneu.cli", "bench", "check", "abry16_tube"],
                       capture_output=True, text=True, check=True)
    assert "tubes                  2 m of 6 mm bore each side, 5 segments: 5.655e-5 m³, L/c = 5.83 ms" in r.stdout


def test_a_tube_length_30_percent_off_is_identified_within_10_percent():
    # issue 30's acceptance: the bench believes 2 m of tube, the truth is 2.6 m (bore and
    # everything else the same); the plan's valve pulses send pressure waves down the lines.
    # The fit needs a fixed segment count (5 here, what "auto" gives at 2 m)
    from pneu.identify import identify, plan

    b0 = pneu.Bench.load("abry16_tube")
    with pytest.raises(ValueError, match=r"fixed segment count: set \[tubes\] segments = 5"):
        plan(b0, ["tube"])
    b0.tubes.segments = 5
    true = pneu.Bench.from_toml(b0.to_toml())
    true.tubes.length_m = 2.6
    log = pneu.simulate(pneu.Scenario.from_toml(plan(b0, ["tube"]), "plan.toml"), true)
    ident = identify(log, b0, "tube")
    got = {p.name: p for p in ident.parameters}
    assert sorted(got) == ["tubes.inner_diameter_m", "tubes.length_m"]
    # measured: 2.588 m (-0.5 %) and a bore of 6.0003 mm; bound 2 %, well inside the 10 % asked
    length = got["tubes.length_m"]
    assert abs(length.value / 2.6 - 1) < 0.02, length
    bore = got["tubes.inner_diameter_m"]
    assert abs(bore.value / 6e-3 - 1) < 0.02, bore
    # the interval is reported (here +-0.25 %), and it is too narrow: the truth lies 0.2 % past
    # it. A replay reset takes one noisy sample's pressures (a tube's waves forbid the window
    # mean), and the fit does not count that error. Issue 29 (honest intervals) is open on it.
    assert 0.0 < length.ci_high - length.ci_low < 0.05 * length.value, length


def test_bench_new_commissions_with_the_tubes(tmp_path):
    from pneu.cli import main

    path = tmp_path / "far_valves.toml"
    assert main(["bench", "new", "--bore", "0.05", "--rod", "0.02", "--stroke", "0.2", "--mass", "10",
                 "--supply", "6e5", "--tube-length", "1.5", "--tube-bore", "4e-3", str(path)]) == 0
    b = pneu.Bench.load(path)
    assert b.tubes.length_m == 1.5 and b.tubes.inner_diameter_m == 4e-3
    assert b.check()["tubes"]["segments"] == 4  # ceil(8*1.5*100/343.1)
    assert main(["bench", "new", "--bore", "0.05", "--rod", "0.02", "--stroke", "0.2", "--mass", "10",
                 "--supply", "6e5", "--tube-length", "1.5", str(tmp_path / "x.toml")]) == 2


def test_the_design_map_of_the_2_m_bench_has_a_lower_stability_boundary():
    # issue 30's acceptance. Without the tube every point up to 4e6 N/m settles at minimal Bcl
    # (no boundary on the grid); with 2 m of tube the loop limit-cycles from 1.2e5 N/m at the
    # line's loaded quarter wave, and the simulated boundary lies between 6e4 (settling) and
    # 1.2e5 (measured 6.07e4 N/m, interpolated)
    grid = [3e4, 6e4, 1.2e5, 2.5e5, 5e5, 1e6, 2e6, 4e6]
    plain = pneu.design("abry16_realistic", kcl_n_per_m=grid, bcl_factors=[1.0]).data
    tube = pneu.design("abry16_tube", kcl_n_per_m=grid, bcl_factors=[1.0]).data
    assert plain["boundaries"][0]["simulated_kcl"] is None
    assert all(p["verdict"] in ("settled", "settling") for p in plain["points"])
    assert 6e4 <= tube["boundaries"][0]["simulated_kcl"] <= 1.2e5, tube["boundaries"]
    assert tube["points"][2]["verdict"] == "limit_cycle"


def test_the_tube_takes_phase_from_the_force_loop_as_the_docs_say():
    # docs/model/tubes.md, "The delay margin": the tube lowers the force channel's phase margin
    # and its crossover, so the delay margin (their ratio) does not fall by L/c; the page's
    # figures are these, to the digit it prints
    pytest.importorskip("control")
    from pathlib import Path

    from pneu.linear import margins

    page = (Path(__file__).resolve().parents[1] / "docs" / "model" / "tubes.md").read_text()
    plain = margins(pneu.linearize("abry16_realistic", 1e5))["force"]
    tube = margins(pneu.linearize("abry16_tube", 1e5))["force"]
    assert tube["phase_margin_deg"] < plain["phase_margin_deg"] and tube["gain_crossover_hz"] < plain["gain_crossover_hz"]
    assert tube["closed_loop_stable"] and plain["closed_loop_stable"]
    # the margin without the tube is shorter than the tube's delay: it could not fall by L/c
    delay = pneu.Bench.load("abry16_tube").check()["tubes"]["transport_delay_s"]
    assert plain["delay_margin_s"] < delay
    assert (f"phase\nmargin falls from {plain['phase_margin_deg']:.1f}° to {tube['phase_margin_deg']:.1f}°, "
            f"and the crossover falls from {plain['gain_crossover_hz']:.1f} Hz to {tube['gain_crossover_hz']:.1f} Hz") in page
    assert (f"The delay\nmargin is {1e3 * tube['delay_margin_s']:.2f} ms with the tube and "
            f"{1e3 * plain['delay_margin_s']:.2f} ms without it") in page



@pytest.mark.parametrize("segments", ["auto", 4])
def test_a_short_tube_takes_far_less_phase_than_its_transport_delay(segments):
    # docs/model/tubes.md: a line feeding a closed chamber keeps the phase below its resonance
    # (P_L/Q0 = 1/(j(sin(wT)/Z0 + wC cos(wT))) when lossless), so 0.2 m of tube moves the force
    # channel's phase margin by under a degree where a pure delay of L/c would take 9°. The
    # bound, a quarter of the pure delay's lag, leaves room for the friction's small lag while
    # failing for any model that delays the flow by L/c.
    pytest.importorskip("control")
    import math

    from pneu.linear import margins

    plain = margins(pneu.linearize("abry16_realistic", 1e5))["force"]
    b = pneu.Bench.load("abry16_realistic")
    b["tubes"] = {"length_m": 0.2, "inner_diameter_m": 6e-3, "fittings_loss_coefficient": 1.0, "segments": segments}
    b["plant_step_s"] = 1e-4
    delay = b.check()["tubes"]["transport_delay_s"]
    tube = margins(pneu.linearize(b, 1e5))["force"]
    pure_lag = math.degrees(2 * math.pi * plain["gain_crossover_hz"] * delay)
    assert pure_lag == pytest.approx(9.1, abs=0.1)  # the page's figure
    assert tube["closed_loop_stable"]
    assert abs(tube["phase_margin_deg"] - plain["phase_margin_deg"]) < 0.25 * pure_lag
    assert tube["gain_crossover_hz"] == pytest.approx(plain["gain_crossover_hz"], rel=0.05)
    assert abs(tube["phase_margin_deg"] - plain["phase_margin_deg"]) < 1.0  # "less than a degree"
    if segments != "auto":
        return
    # the page's figures (the lumped line), to the digit it prints
    from pathlib import Path

    page = (Path(__file__).resolve().parents[1] / "docs" / "model" / "tubes.md").read_text()
    assert f"less than a degree of phase margin ({tube['phase_margin_deg']:.1f}° against {plain['phase_margin_deg']:.1f}°" in page
    assert f"would take {pure_lag:.1f}° at the {plain['gain_crossover_hz']:.1f} Hz crossover" in page

def test_tune_on_the_tube_bench_names_the_tube_as_the_change():
    # at 2.5e5 N/m the 2 m tube's loop limit-cycles at every Bcl tried; with the valves at the
    # cylinder it is the realistic bench, which meets it at the (43) minimum (test_design)
    from pneu.design import tune

    (row,) = tune("abry16_tube", [2.5e5], force_n=500.0)
    assert row["bcl_n_s_per_m"] is None and row["verdict"] in ("limit_cycle", "diverged")
    assert row["binding"].startswith("dynamics:") and "the valves at the cylinder (no tube; now 2 m)" in row["binding"]
    # and the longest tube that still meets it, bisected, is named first: shorter than 2 m
    m = re.search(r"it is met with tubes of at most ([0-9.]+) m, or the valves at the cylinder", row["binding"])
    assert m and 0.0 < float(m.group(1)) < 2.0, row["binding"]
    from pathlib import Path

    page = (Path(__file__).resolve().parents[1] / "docs" / "model" / "tubes.md").read_text()
    assert f"tubes of at most\n{m.group(1)} m, or the valves at the cylinder" in page
    (plain,) = tune("abry16_realistic", [2.5e5], force_n=500.0)
    assert plain["bcl_factor"] == 1.0
