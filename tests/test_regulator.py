"""A supply that sags (issue 30, part 3): the regulator and its reservoir from Python and the
CLI. The model is checked against hand computations in crates/pneu-sim/tests/regulator.rs."""

import subprocess
import sys

import numpy as np
import pytest

import pneu

REG = "\n[supply.regulator]\nreservoir_volume_m3 = 1e-3\ndroop_pa = 1e5\nrated_flow_l_min = 1400.0\n"


def test_bench_check_gives_the_time_constant_and_the_full_draw_pressure():
    r = pneu.Bench.load("abry16_regulator").check()["regulator"]
    # tau = V/(G r T), G = 1.185 kg/m³ × 1400 l/min / 1 bar, T = 293 K
    g = 1.185 * 1400 / 60_000 / 1e5
    assert r["time_constant_s"] == pytest.approx(1e-3 / (g * 287 * 293), rel=1e-12)
    assert r["set_pressure_pa"] == 7e5 and 5e5 < r["pressure_at_full_draw_pa"] < 7e5
    out = subprocess.run([sys.executable, "-m", "pneu.cli", "bench", "check", "abry16_regulator"],
                         capture_output=True, text=True, check=True).stdout
    assert "supply regulator       set 7.0000e5 Pa, droop 100000 Pa at 1400 l/min ANR" in out


def test_every_run_records_the_supply_pressure():
    plain = pneu.simulate("abry16_test1", "abry16_realistic")
    assert np.all(plain["supply_pressure_pa"] == 7e5), "without a regulator the supply never moves"
    sag = pneu.simulate("abry16_test1", "abry16_regulator")
    floor = pneu.Bench.load("abry16_regulator").check()["regulator"]["pressure_at_full_draw_pa"]
    assert floor <= sag["supply_pressure_pa"].min() < 7e5 - 1e3
    # ideal flow sources see no supply: the column is NaN
    ideal = pneu.simulate("abry16_test1", "abry16_ideal")
    assert np.isnan(ideal["supply_pressure_pa"]).all()


def test_a_smaller_regulator_sags_further():
    small = pneu.Bench.from_toml('extends = "abry16_realistic"\n' + REG.replace("1400.0", "200.0"))
    big = pneu.Bench.from_toml('extends = "abry16_realistic"\n' + REG)
    lows = [pneu.simulate("abry16_test5", b)["supply_pressure_pa"].min() for b in (big, small)]
    assert lows[1] < lows[0] < 7e5


def test_a_bad_regulator_is_refused_by_name():
    with pytest.raises(ValueError, match="droop_pa"):
        pneu.Bench.from_toml('extends = "abry16_realistic"\n' + REG.replace("1e5", "-1.0")).check()
    with pytest.raises(ValueError, match="reservoir_volum"):
        pneu.Bench.from_toml('extends = "abry16_realistic"\n' + REG.replace("reservoir_volume_m3", "reservoir_volum_m3"))
    with pytest.raises(ValueError, match="regulator"):
        pneu.Bench.from_toml('extends = "abry16_ideal"\n' + REG).check()


def test_batches_and_studies_see_the_regulator():
    b = pneu.BatchBench("abry16_regulator", 2)
    b.reset(seed=3)
    cmd = np.array([[5.0, 5.0], [10.0, 0.0]])
    for _ in range(50):
        obs, status = b.step(cmd)
    assert not status.any() and np.isfinite(obs).all()
    # a study varies the droop by its bench path
    bench = pneu.Bench.load("abry16_regulator")
    bench.supply.regulator.droop_pa = 3e5
    assert bench.check()["regulator"]["pressure_at_full_draw_pa"] < 5e5


def test_bench_new_writes_the_regulator_and_commissions_with_it(tmp_path):
    from pneu.cli import main

    path = tmp_path / "my_rig.toml"
    base = ["bench", "new", "--bore", "0.05", "--rod", "0.02", "--stroke", "0.2", "--mass", "10", "--supply", "6e5"]
    assert main([*base, "--regulator-droop", "1e5", "--regulator-flow", "1400", "--reservoir-volume", "1e-3",
                 str(path)]) == 0
    b = pneu.Bench.load(path)
    assert b.supply.pressure_pa == 6e5 and b.supply.regulator.droop_pa == 1e5
    assert b.check()["regulator"]["set_pressure_pa"] == 6e5
    # from Python, the same table
    again = pneu.Bench.new(bore_m=0.05, rod_m=0.02, stroke_m=0.2, mass_kg=10, supply_pa=6e5,
                           regulator={"reservoir_volume_m3": 1e-3, "droop_pa": 1e5, "rated_flow_l_min": 1400.0})
    assert again.supply.regulator.to_dict() == b.supply.regulator.to_dict()
    # one of the three without the others is a usage error
    assert main([*base, "--regulator-droop", "1e5", str(tmp_path / "x.toml")]) == 2
