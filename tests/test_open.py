"""A new user's own actuator, end to end (issue 12): ``pneu bench new`` writes a bench for a
50 mm bore, 20 mm rod, 100 mm stroke, 8 kg cylinder on a 6 bar (absolute) supply; a scenario
file asks for a 20 mm min-jerk move, Kcl steps from 2e4 to 1e5 N/m with minimal Bcl and a
200 N step at each level; it runs through the CLI and through Python from the two paths."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pneu

SCENARIO = """\
name = "my_test"
description = "A 20 mm min-jerk move, then Kcl 2e4 -> 5e4 -> 1e5 N/m (minimal Bcl), 200 N at each level."
duration_s = 9.0
force = [
  { time_s = 0.0, force_n = 0.0 },
  { time_s = 2.0, force_n = 200.0 }, { time_s = 3.0, force_n = 0.0 },
  { time_s = 4.5, force_n = 200.0 }, { time_s = 5.5, force_n = 0.0 },
  { time_s = 7.0, force_n = 200.0 }, { time_s = 8.0, force_n = 0.0 },
]
tuning = [
  { time_s = 0.0, kcl_n_per_m = 2e4 },
  { time_s = 3.5, kcl_n_per_m = 5e4 },
  { time_s = 6.0, kcl_n_per_m = 1e5 },
]

[position]
kind = "min_jerk"
moves = [{ start_s = 0.2, duration_s = 0.5, to_m = 0.02 }]

[[windows]]
base_s = [1.5, 2.0]
loaded_s = [2.5, 3.0]
transient_s = [2.0, 2.5]

[[windows]]
base_s = [4.0, 4.5]
loaded_s = [5.0, 5.5]
transient_s = [4.5, 5.0]

[[windows]]
base_s = [6.5, 7.0]
loaded_s = [7.5, 8.0]
transient_s = [7.0, 7.5]
"""


def _pneu(*args, cwd):
    return subprocess.run([sys.executable, "-m", "pneu.cli", *args], capture_output=True, text=True, check=False, cwd=cwd)


def _check_stiffness(report):
    rows = report["runs"][0]["stiffness"]
    assert [r["kcl_n_per_m"] for r in rows] == [2e4, 5e4, 1e5]
    for r in rows:
        assert r["fext_n"] == 200.0
        # the acceptance: each measured stiffness within 10 % of its Kcl
        assert abs(r["kclm_n_per_m"] - r["kcl_n_per_m"]) <= 0.1 * r["kcl_n_per_m"], r


def test_new_actuator_from_files_through_the_cli_and_python(tmp_path):
    r = _pneu("bench", "new", "--bore", "50e-3", "--rod", "20e-3", "--stroke", "0.1", "--mass", "8",
              "--supply", "6e5", "my_cylinder.toml", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    # 5 bar over the 19.6 cm² bore pushing, over the rod side's 16.5 cm² annulus pulling
    assert "+979.1 N (P side) / -822.5 N (N side)" in r.stdout
    (tmp_path / "my_test.toml").write_text(SCENARIO)
    r = _pneu("run", "my_test.toml", "--bench", "my_cylinder.toml", "--out", "out",
              "--csv", "my_test.csv", "--mcap", "my_test.mcap", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "Kclm" in r.stdout
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    _check_stiffness(report)
    for f in ["my_test.csv", "my_test.mcap", "out/my_test.csv", "out/my_test.mcap"]:
        assert (tmp_path / f).stat().st_size > 10_000, f
    # the same from Python, from the two paths
    run = pneu.simulate(tmp_path / "my_test.toml", tmp_path / "my_cylinder.toml")
    _check_stiffness(run.report)
    # no fault flag anywhere (no faults injected), and the move reached 20 mm
    assert np.all(run["fault_bits"] == 0.0)
    assert run["position_m"][int(1.5 / 0.002)] == pytest.approx(0.02, abs=1e-3)
    # the CSV written by the CLI holds the same run
    csv = np.genfromtxt(tmp_path / "my_test.csv", delimiter=",", names=True)
    assert np.array_equal(csv["position_m"], run["position_m"])


def test_benches_and_scenarios_are_editable_objects(tmp_path):
    b = pneu.Bench.load("abry16_realistic")
    b.supply.pressure_pa = 6e5
    b.cylinder.moving_mass_kg = 100.0
    b.save(tmp_path / "b.toml")
    again = pneu.Bench.load(tmp_path / "b.toml")
    assert again.supply.pressure_pa == 6e5 and again.cylinder.moving_mass_kg == 100.0
    assert again.check()["force_capacity_plus_n"] == pytest.approx(5e5 * 7.238e-3)
    sc = pneu.Scenario.load("abry16_test2")
    sc.duration_s = 2.0
    sc.save(tmp_path / "s.toml")
    r = pneu.simulate(tmp_path / "s.toml", again)
    assert len(r) == 1000
    # a misspelled field is refused when it is set, naming it (issue 31: it used to be
    # refused only when the object was written out)
    with pytest.raises(AttributeError, match="moving_mas_kg"):
        b.cylinder.moving_mas_kg = 3.0
    b.to_toml()
    with pytest.raises(AttributeError, match="bore_mm"):
        _ = b.cylinder.bore_mm


def test_infeasible_and_mismatched_runs_are_refused_with_the_quantity(tmp_path):
    sc = pneu.Scenario.load("abry16_test2")
    sc.force[1]["force_n"] = 5000.0
    with pytest.raises(ValueError, match="external force = 5000 N .*above the maximum 4343 N"):
        pneu.simulate(sc, "abry16_realistic")
    r = pneu.simulate(sc, "abry16_realistic", allow_infeasible=True)
    assert np.any(r["fault_bits"] != 0.0)  # pushed to the stop: the position flag
    with pytest.raises(ValueError, match="imposes a motion"):
        pneu.simulate("zheng16_exp1", "abry16_pva")
    # the CLI says so in one line with exit code 2
    (tmp_path / "s.toml").write_text(sc.to_toml())
    out = _pneu("run", "s.toml", "--bench", "abry16_realistic", cwd=tmp_path)
    assert out.returncode == 2 and "external force" in out.stderr and "Traceback" not in out.stderr
    assert _pneu("run", "s.toml", "--bench", "abry16_realistic", "--allow-infeasible", cwd=tmp_path).returncode == 0


def test_kcl_override_and_scenario_export(tmp_path):
    r = pneu.simulate("abry16_test6", "abry16_realistic", kcl_n_per_m=2e5)
    assert r["kcl_n_per_m"][-1] == 2e5
    assert abs(r.report["runs"][0]["stiffness"][0]["dkcl_pct"]) < 10.0
    out = _pneu("scenario", "export", "abry16_test1", "t1.toml", cwd=tmp_path)
    assert out.returncode == 0
    assert pneu.Scenario.load(tmp_path / "t1.toml").tuning[3]["kcl_n_per_m"] == 1.5e6
    chk = _pneu("bench", "check", "zheng16_onoff", cwd=tmp_path)
    assert chk.returncode == 0 and "on_off (on_off commands)" in chk.stdout


@pytest.mark.parametrize(
    "name, reference, tuning, tracks",
    [
        ("abry16_realistic", "position", True, True),
        # one 5/3 valve: only the force channel is controllable, Kpneu is not tracked
        ("abry16_single_valve", "position", True, False),
        ("abry16_pva", "position", False, False),
        ("zheng16_onoff", "spring", False, False),
        ("zheng16_proportional", "spring", False, False),
    ],
)
def test_capabilities_come_from_the_controller_unit(name, reference, tuning, tracks):
    caps = pneu.Bench.load(name).capabilities()
    assert caps == {"reference": reference, "tuning": tuning, "tracks_stiffness": tracks}


def test_a_run_that_limit_cycles_warns_and_strict_fails_on_it(tmp_path):
    # issue 33: the README's 50 mm / 8 kg bench at the 125 kg bench's Kcl = 5e5 N/m ends in a
    # limit cycle (its design map marks it so); the run used to exit 0 with nothing said
    b = pneu.Bench.new(bore_m=50e-3, rod_m=20e-3, stroke_m=0.1, mass_kg=8.0, supply_pa=6e5)
    b.save(tmp_path / "mine.toml")
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    test = readme.split("A scenario, `my_test.toml`")[1].split("```toml\n")[1].split("```")[0]
    (tmp_path / "my_test.toml").write_text(test)
    ok = pneu.simulate(tmp_path / "my_test.toml", tmp_path / "mine.toml", strict=True)
    assert ok.report.runs[0].warnings == []
    with pytest.raises(pneu.StrictRunError, match="ends in a limit cycle") as e:
        pneu.simulate(tmp_path / "my_test.toml", tmp_path / "mine.toml", kcl_n_per_m=5e5, strict=True)
    # nothing is lost: the result rides on the error
    assert len(e.value.result) == 4500 and e.value.warnings == e.value.result.report.runs[0].warnings
    assert e.value.result.report.runs[0].oscillation.verdict == "limit_cycle"
    out = _pneu("run", "my_test.toml", "--bench", "mine.toml", "--kcl", "5e5", "--strict", "--out", "o", cwd=tmp_path)
    assert out.returncode == 1, out.stderr
    assert "warning: the run ends in a limit cycle" in out.stdout and "--strict" in out.stderr
    assert (tmp_path / "o" / "report.json").exists()  # written before the exit
    # without --strict the same run exits 0, and says so
    out = _pneu("run", "my_test.toml", "--bench", "mine.toml", "--kcl", "5e5", cwd=tmp_path)
    assert out.returncode == 0 and "warning: the run ends in a limit cycle" in out.stdout


def test_a_new_bench_file_carries_no_float_noise(tmp_path):
    # issue 31: `bench new` wrote viscous_n_s_per_m = 59.99999999999999 and
    # heat_transfer_w_k = 0.11999999999999998 (products of the scaled assumptions); the
    # estimates are now 4 significant digits, and every number reads as the user would write it
    import re

    pneu.Bench.new(bore_m=0.04, rod_m=0.016, stroke_m=0.2, mass_kg=2.0, supply_pa=6e5).save(tmp_path / "b.toml")
    text = (tmp_path / "b.toml").read_text()
    noisy = [m for m in re.findall(r"= (-?[0-9][0-9.e+-]*)$", text, re.M) if len(m.replace("-", "").replace(".", "")
                                                                                    .split("e")[0].strip("0")) > 8]
    assert noisy == [], noisy
    assert "viscous_n_s_per_m = 60.0" in text and "heat_transfer_w_k = 0.12" in text
