"""Identification (issue 14): recovery of known parameters from synthetic logs, prediction of a
held-out scenario, the on/off valve's timing, non-identifiable parameters, measured flow
tables, and the whole path from files on the command line."""

from __future__ import annotations

import json

import numpy as np
import pytest

import pneu
from pneu import _pneu
from pneu.cli import main
from pneu.identify import identify, plan

GROUPS = ["friction", "dead_volumes", "thermal", "valve"]


def _perturbed(bench: pneu.Bench, groups: list[str], factor: float) -> tuple[pneu.Bench, dict[str, float]]:
    """``bench`` with every parameter of ``groups`` times ``factor``, and the true values."""
    true = pneu.Bench.from_toml(bench.to_toml())
    truth = {}
    for q in json.loads(_pneu.fit_parameters(bench._json(), groups)):
        for p in q["paths"]:
            section, key = p.split(".")
            true[section][key] = q["start"] * factor
        truth[q["name"]] = q["start"] * factor
    return true, truth


@pytest.fixture(scope="module")
def abry16_fit():
    """Every parameter of four groups of the realistic [Abry16] bench +30 % in the "real"
    actuator; its excitation plan recorded with the bench's sensor noise; identified from the
    nominal bench."""
    b0 = pneu.Bench.load("abry16_realistic")
    true, truth = _perturbed(b0, GROUPS, 1.3)
    log = pneu.simulate(pneu.Scenario.from_toml(plan(b0, GROUPS), "plan.toml"), true)
    return b0, true, truth, identify(log, b0, GROUPS)


def test_recovery_of_friction_dead_volume_heat_transfer_and_valve(abry16_fit):
    b0, _, truth, ident = abry16_fit
    # the issue's tolerances: friction and dead volumes 5 %, heat transfer 15 %, spool
    # bandwidth 10 %; the valve's gain and overlap have no stated bound and are held to 5 %.
    # Measured over sensor seeds 1-2: within 1.8 % everywhere
    tol = {"friction": 0.05, "cylinder": 0.05, "thermal": 0.15, "valves.natural_frequency_hz": 0.10, "valves": 0.05}
    assert sorted(p.name for p in ident.parameters) == sorted(truth)
    for p in ident.parameters:
        t = truth[p.name]
        bound = tol.get(p.name, tol[p.name.split(".")[0]])
        assert abs(p.value / t - 1) < bound, (p.name, p.value, t)
        # every true value inside its reported 95 % interval
        assert p.ci_low <= t <= p.ci_high, (p.name, p.ci_low, t, p.ci_high)
        assert p.identifiable, p
    assert not [w for w in ident.warnings if "identifiable" in w]
    # the replay error fell to near the sensor noise (2 µm, 300 Pa; segment starts add to it)
    assert ident.after["position_m"][0] < 0.5 * ident.before["position_m"][0]
    assert ident.after["pressure_p_pa"][0] < 800.0 < ident.before["pressure_p_pa"][0]
    # the fitted bench is a valid bench with the fitted numbers in it
    fitted = ident.bench
    assert fitted.friction.coulomb_n == pytest.approx(ident.value("friction.coulomb_n"), rel=1e-12)
    assert fitted.cylinder.dead_volume_n_m3 == fitted.cylinder.dead_volume_p_m3


def test_the_fitted_bench_predicts_a_held_out_scenario_better(abry16_fit, tmp_path):
    # test 5's sine, never seen by the fit, recorded on the "real" actuator: its replay on
    # the fitted bench is closer than on the bench the fit started from (the README's table)
    b0, true, _, ident = abry16_fit
    held = pneu.simulate("abry16_test5", true)
    rp = _pneu.Replayer(b0._json(), trace=held.trace, segment_s=0.2)
    before = rp.run([], [])["errors"]
    rp_fit = _pneu.Replayer(ident.bench._json(), trace=held.trace, segment_s=0.2)
    after = rp_fit.run([], [])["errors"]
    for s in ("position_m", "pressure_p_pa", "pressure_n_pa"):
        assert after[s][0] < 0.7 * before[s][0], (s, before[s], after[s])
    # the public face of the same replay, and its figure
    r = pneu.replay(held, ident.bench)
    assert r.errors["position_m"] == pytest.approx(after["position_m"])
    import matplotlib
    assert r.plot(tmp_path / "held.png").stat().st_size > 10_000


def test_zheng16_valve_delay_and_opening_time_are_recovered():
    # an on/off valve 30 % slower to start and to open than the bench says; its pulses logged
    # under the imposed (still) hand. The issue's bound: 10 %
    b0 = pneu.Bench.load("zheng16_onoff")
    true, truth = _perturbed(b0, ["switching"], 1.3)
    log = pneu.simulate(pneu.Scenario.from_toml(plan(b0, ["switching"]), "plan.toml"), true)
    stages = []
    ident = identify(log, b0, ["switching"], progress=lambda done, total: stages.append((done, total)))
    # the dead-time scan, the opening-time fit and its refit, each reported as it finishes
    assert stages == [(1, 3), (2, 3), (3, 3)]
    assert sorted(p.name for p in ident.parameters) == sorted(truth)
    for p in ident.parameters:
        assert abs(p.value / truth[p.name] - 1) < 0.10, (p.name, p.value, truth[p.name])
        assert p.ci_low <= truth[p.name] <= p.ci_high, p
    # the dead time is found in whole controller periods by a scan, and the scan is reported
    scan = ident.fit["delay_scan"]
    assert scan["period_s"] == pytest.approx(5e-4) and len(scan["costs"]) > 10


def test_a_parameter_the_log_cannot_separate_is_flagged_not_fitted():
    # the piston held still while the controller fills and empties the chambers: pressure
    # then moves with k/V only, so the dead volume and the polytropic index trade off exactly
    b = pneu.Bench.load("abry16_realistic")
    b.thermal = {"kind": "polytropic", "index": 1.2}
    sc = pneu.Scenario.from_toml(
        'name = "hold"\nduration_s = 6.0\n'
        "stiffness = [[0.0, 1.5e5], [1.0, 1.5e5], [1.5, 4e5], [3.0, 4e5], [3.5, 2.5e5]]\n", "hold.toml")
    true = pneu.Bench.from_toml(b.to_toml())
    true.thermal.index = 1.3
    true.cylinder.dead_volume_p_m3 *= 1.3
    true.cylinder.dead_volume_n_m3 *= 1.3
    log = pneu.simulate(sc, true)
    assert np.ptp(log["position_m"]) < 5e-5  # no motion to speak of
    ident = identify(log, b, ["dead_volumes", "thermal"])
    assert all(not p.identifiable for p in ident.parameters), ident.parameters
    assert all("correlated" in p.reason for p in ident.parameters)
    # not silently fitted: the fitted bench keeps the bench's values, and says why
    fitted = ident.bench
    assert fitted.thermal.index == 1.2 and fitted.cylinder.dead_volume_p_m3 == b.cylinder.dead_volume_p_m3
    assert sum("not identifiable" in w for w in ident.warnings) == 2
    assert "**no**" in ident.table()


def test_identify_from_a_user_csv_with_its_own_names_and_units(tmp_path, capsys):
    # a log as a data logger writes it: own names, ms, mm, gauge bar, semicolons, another
    # column order, one repeated row and one broken cell
    b0 = pneu.Bench.load("abry16_realistic")
    true, truth = _perturbed(b0, ["friction"], 1.3)
    r = pneu.simulate(pneu.Scenario.from_toml(plan(b0, ["friction"]), "plan.toml"), true)
    cols = {"t [ms]": 1e3 * r.time_s, "x [mm]": 1e3 * r["meas_position_m"],
            "pA [bar g]": (r["meas_pressure_p_pa"] - 1e5) / 1e5, "pB [bar g]": (r["meas_pressure_n_pa"] - 1e5) / 1e5,
            "uA [V]": r["voltage_p_v"], "uB [V]": r["voltage_n_v"], "F [N]": r["external_force_n"]}
    names = ["uB [V]", "x [mm]", "t [ms]", "pA [bar g]", "F [N]", "pB [bar g]", "uA [V]"]
    lines = [";".join(names)]
    for k in range(len(r.time_s)):
        lines.append(";".join(repr(float(cols[n][k])) for n in names))
    lines.insert(101, lines[100])  # a repeated row: its time does not increase
    cells = lines[2000].split(";")
    cells[1] = "err"
    lines[2000] = ";".join(cells)
    (tmp_path / "log.csv").write_text("\n".join(lines) + "\n")
    maps = ["t [ms]=time_s:ms", "x [mm]=position_m:mm", "pA [bar g]=pressure_p_pa:bar_g", "pB [bar g]=pressure_n_pa:bar_g",
            "uA [V]=voltage_p_v", "uB [V]=voltage_n_v", "F [N]=external_force_n"]
    args = ["identify", str(tmp_path / "log.csv"), "--bench", "abry16_realistic", "--fit", "friction", "--out", str(tmp_path / "out")]
    for m in maps:
        args += ["--column", m]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "friction.coulomb_n" in out and "wrote" in out
    rep = json.loads((tmp_path / "out" / "report.json").read_text())
    # nothing dropped silently: both bad rows are in the report with their lines
    issues = "\n".join(rep["log_issues"])
    assert "log.csv:102" in issues and "does not increase" in issues
    assert "log.csv:2001" in issues and "position_m" in issues
    fitted = pneu.Bench.load(tmp_path / "out" / "fitted.toml")
    # the gauge bar (atmosphere 1e5 Pa on this bench... the log's 1 atm is 101325 Pa) costs
    # nothing here: friction comes from the pressure difference
    assert fitted.friction.coulomb_n == pytest.approx(truth["friction.coulomb_n"], rel=0.05)
    assert (tmp_path / "out" / "replay.png").stat().st_size > 10_000


def test_identify_plan_cli_writes_a_scenario_that_runs(tmp_path, capsys):
    out = tmp_path / "plan.toml"
    assert main(["identify", "plan", "--bench", "abry16_realistic", "--fit", "thermal,dead_volumes", str(out)]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    sc = pneu.Scenario.load(out)
    assert sc.open_loop and sc.force  # pulses, and the closed-valve compression's force steps
    r = pneu.simulate(sc, "abry16_realistic")
    assert len(r) > 1000
    # unknown group: a clear error, rc 2
    assert main(["identify", "plan", "--bench", "abry16_realistic", "--fit", "frction", str(out)]) == 2
    assert "frction" in capsys.readouterr().err


def _measured(tmp_path, noise: float) -> tuple:
    b = pneu.Bench.load("abry16_realistic")
    clean = pneu.FlowTable.default()
    p, u, q = clean.arrays()
    rng = np.random.default_rng(3)
    rows = ["V,kPa,g/s"]
    full = np.max(np.abs(q))
    for i, pi in enumerate(p):
        for j, uj in enumerate(u):
            # a flow meter's noise: a fraction of its full scale (it breaks monotony where the
            # flow is flat, in the spool's dead band)
            rows.append(f"{uj},{pi / 1e3},{(q[i * len(u) + j] + noise * full * rng.uniform(-1, 1)) * 1e3}")
    path = tmp_path / "measured.csv"
    path.write_text("\n".join(rows) + "\n")
    return b, clean, path


def test_table_fit_projects_a_noisy_characterisation(tmp_path, capsys):
    _, clean, path = _measured(tmp_path, 0.03)
    cols = ["V=voltage_v", "kPa=pressure_pa:kpa", "g/s=mass_flow_kg_s:g_s"]
    args = ["table", "fit", str(path), str(tmp_path / "t.csv")]
    for c in cols:
        args += ["--column", c]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "cells moved" in out and f"wrote {tmp_path / 't.csv'}" in out
    t = pneu.FlowTable.from_csv((tmp_path / "t.csv").read_text())
    p, u, q = t.arrays()
    q = q.reshape(len(p), len(u))
    assert np.all(np.diff(q, axis=1) >= 0)  # valid: monotone in voltage on every row
    # within the noise of the clean table everywhere
    qc = clean.arrays()[2].reshape(len(p), len(u))
    assert np.max(np.abs(q - qc)) <= 0.03 * np.max(np.abs(qc))
    f = pneu.fit_table(path, dict(c.split("=") for c in cols))
    assert f.report["moved_cells"] > 0 and f.report["measurements"] == len(p) * len(u)


def test_table_fit_refuses_sparse_data_naming_the_rows(tmp_path, capsys):
    _, _, path = _measured(tmp_path, 0.0)
    lines = path.read_text().splitlines()
    # drop every voltage but three of the 300 kPa row
    kept = [l for l in lines if not (l.split(",")[1:2] == ["300.0"] and float(l.split(",")[0]) > 2.0)]
    path.write_text("\n".join(kept) + "\n")
    cols = ["--column", "V=voltage_v", "--column", "kPa=pressure_pa:kpa", "--column", "g/s=mass_flow_kg_s:g_s"]
    rc = main(["table", "fit", str(path), str(tmp_path / "t.csv"), *cols])
    err = capsys.readouterr().err
    assert rc == 2 and "too sparse" in err and "300000 Pa" in err, err
    assert not (tmp_path / "t.csv").exists()


def test_valve_leakage_and_discharge_coefficient_are_recovered():
    # leakage 30 % up; the discharge coefficient 30 % down (up would pass 1, beyond what an
    # orifice can do). Measured: -3.5 % and -0.2 %, each inside its interval; bound 5 %
    b0 = pneu.Bench.load("abry16_realistic")
    true = pneu.Bench.from_toml(b0.to_toml())
    true.valves.leakage_area_m2 *= 1.3
    true.valves.discharge_coefficient *= 0.7
    truth = {"valves.leakage_area_m2": true.valves.leakage_area_m2,
             "valves.discharge_coefficient": true.valves.discharge_coefficient}
    log = pneu.simulate(pneu.Scenario.from_toml(plan(b0, ["leakage", "nozzle"]), "plan.toml"), true)
    ident = identify(log, b0, "leakage,nozzle")
    assert sorted(p.name for p in ident.parameters) == sorted(truth)
    for p in ident.parameters:
        assert abs(p.value / truth[p.name] - 1) < 0.05, (p.name, p.value, truth[p.name])
        assert p.ci_low <= truth[p.name] <= p.ci_high, p


def test_identify_refuses_what_it_cannot_do_with_clear_errors(tmp_path):
    b = pneu.Bench.load("abry16_realistic")
    with pytest.raises(ValueError, match="fit group.*switching.*on/off"):
        identify(pneu.simulate("abry16_test2"), b, ["switching"])
    with pytest.raises(ValueError, match="frction.*friction"):
        identify(pneu.simulate("abry16_test2"), b, ["frction"])
    (tmp_path / "log.csv").write_text("time_s,position_m\n0,0\n0.002,0\n")
    with pytest.raises(ValueError, match="no pressure_p_pa"):
        identify(tmp_path / "log.csv", b, ["friction"])
    with pytest.raises(OSError):
        identify(tmp_path / "missing.csv", b, ["friction"])
    with pytest.raises(TypeError, match="CSV or MCAP path"):
        identify(42, b, ["friction"])


def test_a_table_in_any_column_order_and_delimiter_reads_and_says_what_it_matched(tmp_path, capsys):
    t = pneu.FlowTable.default()
    p, u, q = t.arrays()
    rows = ["mass_flow_kg_s;pressure_pa;voltage_v"]
    for i, pi in enumerate(p):
        for j, uj in enumerate(u):
            rows.append(f"{float(q[i * len(u) + j])!r};{float(pi)!r};{float(uj)!r}")
    (tmp_path / "t.csv").write_text("\n".join(rows) + "\n")
    back = pneu.read_table(tmp_path / "t.csv")
    assert back.to_csv() == t.to_csv()
    # own names, mapped: the CLI says which column became what
    (tmp_path / "m.csv").write_text("\n".join(rows).replace("mass_flow_kg_s;pressure_pa;voltage_v", "q;p;u") + "\n")
    assert main(["table", "show", str(tmp_path / "m.csv"), "--column", "q=mass_flow_kg_s", "--column", "p=pressure_pa",
                 "--column", "u=voltage_v"]) == 0
    out = capsys.readouterr().out
    assert "pressure_pa <- 'p'" in out and "valid flow table, 13 pressures x 21 voltages" in out
    # a decreasing row is refused with its line, pointing at table fit
    bad = rows[:]
    k = 1 + 3 * len(u) + 15  # the 4th pressure, 16th voltage
    cells = bad[k].split(";")
    cells[0] = "-1.0"
    bad[k] = ";".join(cells)
    (tmp_path / "bad.csv").write_text("\n".join(bad) + "\n")
    assert main(["table", "show", str(tmp_path / "bad.csv")]) == 2
    err = capsys.readouterr().err
    assert f"bad.csv:{k + 1}" in err and "pneu table fit" in err, err


def test_output_paths_are_checked_before_the_work_starts(tmp_path, capsys):
    # a log path that does not exist is not reached: the unwritable output fails first
    (tmp_path / "f.txt").write_text("")
    rc = main(["identify", str(tmp_path / "none.csv"), "--bench", "abry16_realistic", "--fit", "friction",
               "--out", str(tmp_path / "f.txt" / "sub")])
    err = capsys.readouterr().err
    assert rc == 2 and "f.txt is a file, not a folder" in err and "f.txt" in err
    # a file where a folder should be (a missing folder is made: test_writers.py)
    assert main(["identify", "plan", "--bench", "abry16_realistic", "--fit", "friction",
                 str(tmp_path / "f.txt" / "p.toml")]) == 2
    assert "is a file, not a folder" in capsys.readouterr().err
    assert main(["run", "abry16_test1", "--csv", str(tmp_path / "f.txt" / "x.csv")]) == 2
    captured = capsys.readouterr()
    assert "is a file, not a folder" in captured.err and "Kcl" not in captured.out  # refused before the run


def test_a_datasheet_valves_rating_and_critical_ratio_are_recovered():
    # issue 30: a valve given by its datasheet is identified in its own terms: its rating 25 %
    # below the catalogue's (700 -> 525 l/min) and b = 0.4 where the bench assumes 0.3.
    # Measured: 523.4 l/min (-0.3 %) and 0.399, each inside its interval, the spool's overlap
    # and bandwidth within 1 %; bound 5 %, as for the nozzle-law valve above
    b0 = pneu.Bench.load("abry16_datasheet")
    true = pneu.Bench.from_toml(b0.to_toml())
    true.valves.datasheet.nominal_flow_l_min *= 0.75
    true.valves.datasheet.critical_ratio = 0.4
    truth = {"valves.datasheet.nominal_flow_l_min": 525.0, "valves.datasheet.critical_ratio": 0.4,
             "valves.overlap": 0.06, "valves.natural_frequency_hz": 100.0}
    log = pneu.simulate(pneu.Scenario.from_toml(plan(b0, ["valve", "nozzle"]), "plan.toml"), true)
    ident = identify(log, b0, "valve,nozzle")
    assert sorted(p.name for p in ident.parameters) == sorted(truth)
    for p in ident.parameters:
        assert abs(p.value / truth[p.name] - 1) < 0.05, (p.name, p.value, truth[p.name])
        assert p.ci_low <= truth[p.name] <= p.ci_high, p


def test_the_segment_bootstrap_gives_intervals_beside_the_linearised_ones(tmp_path, capsys):
    # friction +30 %: the force-balance stage alone, so that 40 replicates cost seconds
    b0 = pneu.Bench.load("abry16_realistic")
    true, truth = _perturbed(b0, ["friction"], 1.3)
    log = pneu.simulate(pneu.Scenario.from_toml(plan(b0, ["friction"]), "plan.toml"), true)
    a = identify(log, b0, ["friction"], bootstrap=40, seed=3)
    refits = np.asarray(a.fit["bootstrap"]["refits"])
    assert refits.shape == (40, 4) and a.fit["bootstrap"]["seed"] == 3
    for i, p in enumerate(a.parameters):
        assert p.identifiable and p.boot_low is not None and p.boot_high is not None and p.boot_bias is not None
        assert p.boot_low < p.value < p.boot_high
        # a 95 % interval of each kind holds the truth (the linearised one is checked over 40
        # actuators by tests/test_coverage.py, the bootstrap's over 20 in BENCHMARKS.md; here
        # one actuator, so a single miss would be a 1-in-20 event per parameter, and this
        # seeded draw has none)
        assert p.ci_low <= truth[p.name] <= p.ci_high and p.boot_low <= truth[p.name] <= p.boot_high, p.name
        # the sandwich covariance is the bootstrap's linearisation: the two widths agree to
        # the scatter of 40 replicates' 2.5 and 97.5 percentiles (measured 0.89-1.18)
        ratio = (p.boot_high - p.boot_low) / (p.ci_high - p.ci_low)
        assert 0.6 < ratio < 1.6, (p.name, ratio)
        # the bias is the refits' mean minus the fit
        assert p.boot_bias == pytest.approx(float(np.mean(refits[:, i])) - p.value, rel=1e-9, abs=1e-15)
    assert "| bootstrap 95 % | bootstrap bias |" in a.table()
    # seeded: the same draws again, other draws from another seed
    again = identify(log, b0, ["friction"], bootstrap=20, seed=3)
    other = identify(log, b0, ["friction"], bootstrap=20, seed=4)
    assert np.array_equal(np.asarray(again.fit["bootstrap"]["refits"]), refits[:20])
    assert not np.array_equal(np.asarray(other.fit["bootstrap"]["refits"]), refits[:20])
    for bad in (5, 2001, -1, True):
        with pytest.raises(ValueError, match=r"bootstrap = .*20 to 2000"):
            identify(log, b0, ["friction"], bootstrap=bad)
    with pytest.raises(ValueError, match=r"seed = -2: give a whole number >= 0"):
        identify(log, b0, ["friction"], bootstrap=20, seed=-2)
    # the command line: the columns in the report, and the bound named on a bad count
    log.save_csv(tmp_path / "log.csv")
    args = ["identify", str(tmp_path / "log.csv"), "--bench", "abry16_realistic", "--fit", "friction", "--out", str(tmp_path / "out")]
    assert main(args + ["--bootstrap", "20", "--seed", "3"]) == 0
    assert "bootstrap 95 %" in (tmp_path / "out" / "report.md").read_text()
    assert main(args + ["--bootstrap", "5"]) == 2
    assert "bootstrap = 5: give 0 (none) or 20 to 2000 replicates" in capsys.readouterr().err
