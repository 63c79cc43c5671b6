"""The [Abry16] law on single-rod cylinders (issue 27), through the Python surfaces: the new
bench, studies, BatchBench, the Gymnasium environment and identification all take one."""

from __future__ import annotations

import json

import numpy as np
import pytest

import pneu
from pneu import _pneu
from pneu.identify import identify, plan

BENCH = "abry16_single_rod"


def test_bench_new_writes_a_single_rod_cylinder_unless_through_rod():
    kw = dict(bore_m=50e-3, rod_m=20e-3, stroke_m=0.2, mass_kg=10.0, supply_pa=6e5)
    single = pneu.Bench.new(**kw)
    through = pneu.Bench.new(**kw, through_rod=True)
    assert single.cylinder.through_rod is False and through.cylinder.through_rod is True
    a = single.check()
    # the cap side has the whole bore, the rod side the annulus: pi/4*(50² - 20²) mm²
    assert a["geometry"]["area_p_m2"] == pytest.approx(np.pi / 4 * 0.05**2, rel=1e-12)
    assert a["geometry"]["area_n_m2"] == pytest.approx(np.pi / 4 * (0.05**2 - 0.02**2), rel=1e-12)
    # the controller's model is the single-rod one, and the commissioning verified a tuning
    m = a["controller_model"]
    assert m["area_n_m2"] == pytest.approx(a["geometry"]["area_n_m2"], rel=1e-12)
    assert single.commissioning["verified"], single.commissioning_text
    # the model of the through-rod bench leaves the N side unset (symmetric)
    assert through.check()["controller_model"]["area_n_m2"] is None


def test_a_study_over_the_mass_runs_on_the_single_rod_bench():
    df = pneu.study(BENCH, "abry16_test2", {"bench.cylinder.moving_mass_kg": [100.0, 150.0]})
    assert df["error"].isna().all()
    # test 2's Kcl = 5e5 N/m holds on either mass: |dKcl| well inside the paper's 10 %
    # (measured 0.04 % at 125 kg)
    assert (df["max_abs_dkcl_pct"] < 1.0).all(), df["max_abs_dkcl_pct"]


# the action space is the valve voltages in V, which the checker only recommends normalising
@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space:UserWarning")
def test_batch_bench_and_gym_env_run_the_single_rod_bench():
    b = pneu.BatchBench(BENCH, 2, threads=1)
    obs = b.reset(seed=3)
    # at rest with the neutral voltage on both valves: equal pressures push toward +y with
    # (SP - SN)*(p - patm), the rod's section, so lane 1 (P opened) moves further
    cmd = np.array([[5.0, 5.0], [6.0, 4.0]])
    for _ in range(100):
        obs, status = b.step(cmd)
    assert (status == 0).all() and np.isfinite(obs).all()
    assert obs[1, 4] > obs[0, 4]
    from gymnasium.utils.env_checker import check_env

    from pneu.gym import StiffnessEnv

    check_env(StiffnessEnv(BENCH), skip_render_check=True)


def test_identification_recovers_unequal_dead_volumes():
    # the "real" cylinder has its chambers' dead volumes +30 % (P) and -20 % (N): a
    # single-rod cylinder fits them apart (a symmetric one shares one value)
    b0 = pneu.Bench.load(BENCH)
    (q,) = json.loads(_pneu.fit_parameters(b0._json(), ["dead_volumes"]))[:1]
    assert q["paths"] == ["cylinder.dead_volume_p_m3"]
    true = pneu.Bench.from_toml(b0.to_toml())
    true.cylinder.dead_volume_p_m3 = 1.3 * b0.cylinder.dead_volume_p_m3
    true.cylinder.dead_volume_n_m3 = 0.8 * b0.cylinder.dead_volume_n_m3
    log = pneu.simulate(pneu.Scenario.from_toml(plan(b0, ["dead_volumes"]), "plan.toml"), true)
    ident = identify(log, b0, ["dead_volumes"])
    # the identification issue's tolerance for dead volumes: 5 %
    assert ident.value("cylinder.dead_volume_p_m3") == pytest.approx(true.cylinder.dead_volume_p_m3, rel=0.05)
    assert ident.value("cylinder.dead_volume_n_m3") == pytest.approx(true.cylinder.dead_volume_n_m3, rel=0.05)


def test_tune_and_the_linearised_loop_on_the_single_rod_bench():
    pytest.importorskip("control")
    # pneu tune: the paper's test 2 Kcl answers a 500 N step at minimal Bcl, as on the
    # through-rod bench
    from pneu.design import tune

    (row,) = tune(BENCH, [5e5], 500.0)
    assert row["bcl_factor"] == 1.0 and row["verdict"] == "settled", row
    assert abs(row["dkcl_pct"]) < 5.0
    # the loop broken at the valves, linearised about rest: stable with margins, and its
    # closed-loop modes are those of the Rust linearisation
    sys = pneu.linearize(BENCH, 5e5)
    m = pneu.margins(sys)
    assert all(c["closed_loop_stable"] for c in m.values()), m
    assert all(c["gain_margin"] > 1.0 and c["delay_margin_samples"] > 0.0 for c in m.values()), m
