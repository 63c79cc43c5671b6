"""The NumPy reimplementation of the ideal bench (benches/python/abry16_model.py) follows the
same equations as pneu: their trajectories agree to rounding. This keeps the speed
comparison of BENCHMARKS.md honest (same model, same answers)."""

import pathlib
import sys

import numpy as np

import pneu

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "benches" / "python"))
import abry16_model as model  # noqa: E402


def test_numpy_rk4_matches_pneu_ideal_bench():
    a = pneu.simulate("abry16_test1", bench="abry16_ideal")
    x = model.run_numpy(4.0)  # includes the 500 N step at 2.5 s and its transient
    n = len(x)
    assert np.max(np.abs(x[:, 0])) > 1e-3  # the piston did move: the comparison is not vacuous
    # both integrate the same model with the same RK4 step in f64: differences are
    # rounding only (the issue asks for 1e-6 relative; we see ~1e-14)
    assert np.max(np.abs(x[:, 0] - a["position_m"][:n])) < 1e-9 * 5e-3
    assert np.max(np.abs(x[:, 2] - a["pressure_p_pa"][:n]) / a["pressure_p_pa"][:n]) < 1e-9
