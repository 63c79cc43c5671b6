"""The linearised loop exported to python-control (issue 33, part 5): it closes to the design
map's modes, its gain margin is where the closed loop's eigenvalues cross the unit circle,
and its delay margin predicts the valve dead time at which the simulated bench limit-cycles."""

import math
import subprocess
import sys

import numpy as np
import pytest

ct = pytest.importorskip("control")

import pneu  # noqa: E402
from pneu import linear  # noqa: E402


def _bench(budget):
    b = pneu.Bench.load("abry16_realistic")
    b.controller.force_gain_budget_per_s = budget
    return b


def test_the_exported_loop_closes_to_the_linearisations_modes_with_named_signals():
    sys_ = pneu.linearize("abry16_realistic", 5e5)
    assert isinstance(sys_, ct.StateSpace) and sys_.dt == 0.002
    assert sys_.input_labels == ["w_voltage_p_v", "w_voltage_n_v"]
    assert sys_.output_labels == ["u_voltage_p_v", "u_voltage_n_v"]
    assert "plant.velocity_m_s" in sys_.state_labels and sys_.nstates == len(sys_.modes)
    # negative feedback with the identity closes it: its poles are the Rust linearisation's,
    # to the finite differences' truncation (B and C are differenced apart from J: measured
    # 1.8e-6 in |z|, so 1e-5)
    cl = np.sort(np.abs(ct.feedback(sys_, np.eye(2)).poles()))[::-1]
    rust = np.array([m["magnitude"] for m in sys_.modes])
    assert np.allclose(cl, rust, rtol=0, atol=1e-5)
    assert sys_.fixed_point_residual < 5e-2 and sys_.kcl_n_per_m == 5e5


def test_the_gain_margin_is_where_the_force_channel_loses_stability():
    sys_ = pneu.linearize("abry16_realistic", 5e5)
    m = pneu.margins(sys_)
    gm = m["force"]["gain_margin"]
    assert 1.0 < gm < 3.0 and m["force"]["closed_loop_stable"]
    # scale the force channel by k with the stiffness channel closed: rho crosses 1 at the
    # margin (the frequency grid's interpolation: within 1 %)
    a, b, c = np.asarray(sys_.A), np.asarray(sys_.B), -np.asarray(sys_.C)
    tin, tout = np.array([[1.0], [-1.0]]), np.array([[0.5, -0.5]])
    a_i = a + b @ (np.eye(2) - tin @ np.linalg.pinv(tin)) @ c
    rho = lambda k: np.abs(np.linalg.eigvals(a_i + k * (b @ tin) @ (tout @ c))).max()  # noqa: E731
    assert rho(0.99 * gm) < 1.0 < rho(1.01 * gm)
    # the stiffness channel (C4 = 30 1/s) is slow and far from its limits
    assert m["stiffness"]["phase_margin_deg"] > 60 and m["stiffness"]["delay_margin_samples"] > 10


@pytest.mark.parametrize("budget", [400.0, 200.0, 100.0])
def test_the_delay_margin_predicts_the_dead_time_that_destabilises_the_simulated_bench(budget):
    dm = pneu.margins(pneu.linearize(_bench(budget), 5e5))["force"]["delay_margin_samples"]
    # the simulated bench: a valve dead time of d whole samples, Abry16 test 2 (a 500 N step)
    verdicts = []
    for d in range(5):
        b = _bench(budget)
        b.valves.dead_time_s = d * 0.002
        sc = pneu.Scenario.load("abry16_test2")
        sc.duration_s = 6.0
        o = pneu.simulate(sc, b, allow_infeasible=True).report["runs"][0]["oscillation"]
        verdicts.append(o["verdict"])
    unstable = [v in ("limit_cycle", "diverged") for v in verdicts]
    first = unstable.index(True)
    assert all(unstable[first:]), verdicts
    # the simulation resolves whole samples: the margin lies between the last stable dead time
    # and the first unstable one (measured 0.42 -> 1, 1.84 -> 2, 2.37 -> 3)
    assert first - 1 < dm <= first, (budget, dm, verdicts)
    if first >= 2:
        # the 30 %, where one sample is not already 30 % of the delay
        assert abs(dm - first) <= 0.3 * first


def test_design_margins_prints_the_table_and_draws_the_bode_plot(tmp_path):
    r = subprocess.run([sys.executable, "-m", "pneu.cli", "design", "abry16_realistic", "--margins",
                        "--bcl-factors", "1", "--out", str(tmp_path)], capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    assert "| force | 1.33 |" in r.stdout and "the law's designed poles" in r.stdout
    assert (tmp_path / "bode_abry16_realistic.png").stat().st_size > 30_000
    # designed poles: M s^2 + Bcl s + Kcl at the (43) minimum is a near-double root at -63.2 1/s
    p = linear.designed_poles("abry16_realistic", 5e5)["position"]
    assert all(math.isclose(x.real, -2 * math.sqrt(125 * (5e5 - 125)) / 250, rel_tol=1e-9) for x in p)
