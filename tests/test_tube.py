"""Tubes between the valves and the chambers (issue 30, part 1), from Python and the CLI: the
shipped 2 m bench runs, batches and checks; a bad tube is refused by name; a zero length is no
tube. The model itself is checked against the published step response in
crates/pneu-sim/tests/tube.rs."""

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
