"""The lower bound quoted for the [Abry16] test-2 |z3| transient (benches/python/z3_bound.py,
issue 4): a force that lags the ideal closed loop by tau leaves a peak of about
tau * max(dFd/dt) / Fext, 16-17 % for the realistic bench's 3.2 ms actuator lag."""

import pathlib
import sys

import control as ct
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "benches" / "python"))
import z3_bound  # noqa: E402


def test_bound_matches_first_order_estimate_and_grows_with_lag():
    m, k = z3_bound.MASS_KG, z3_bound.KCL_N_PER_M
    b = 2.0 * np.sqrt(m * (k - m))
    s = ct.tf("s")
    fd = (b * s + k) / (m * s**2 + b * s + k) / (z3_bound.MOTOR_TAU_S * s + 1)
    t = np.linspace(0.0, 0.15, 15001)
    _, y = ct.step_response(fd, t)
    rate = np.max(np.gradient(y, t))  # 1/s per newton of Fext
    for lag in (1e-3, 3.2e-3):
        got = z3_bound.z3_peak_pct(lag)
        # small-lag estimate tau * max rate; the lag also smooths the peak, so allow 5 %
        assert abs(got - 100 * lag * rate) <= 0.05 * got, (lag, got, 100 * lag * rate)
    peaks = [z3_bound.z3_peak_pct(x) for x in (1e-3, 2.2e-3, 3.2e-3, 5e-3)]
    assert peaks == sorted(peaks)
    assert 15.0 < z3_bound.z3_peak_pct(3.2e-3) < 18.0
