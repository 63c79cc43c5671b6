"""Lower bound on the [Abry16] test-2 force-error transient on the realistic bench.

Suppose a controller knew ``Fext`` exactly and realised the ideal closed loop (44), so that the
pneumatic force it needs is ``Fd = (Bcl*s + Kcl)/(M*s^2 + Bcl*s + Kcl) * Fext``, with the TB30N
motor's first-order 8 ms step for ``Fext``. The actuator still delivers force late: the 100 Hz,
zeta = 0.7 spool lags by about ``2*zeta/wn`` = 2.2 ms and the zero-order hold at 500 Hz by half a
sample, 1 ms. Any ``Fpneu`` that lags ``Fd`` by ``tau`` leaves ``z3 = Fpneu - Fd``, and the
peak of ``|z3|/Fext`` is a lower bound for every controller that cannot see the disturbance
coming.

Usage: ``python benches/python/z3_bound.py`` (needs python-control and numpy).
"""

from __future__ import annotations

import control as ct
import numpy as np

MASS_KG = 125.0
KCL_N_PER_M = 5e5
MOTOR_TAU_S = 0.008


def z3_peak_pct(lag_s: float, kcl: float = KCL_N_PER_M, mass: float = MASS_KG) -> float:
    """Peak ``|Fd(t - lag) - Fd(t)|`` in % of a unit force step, minimal ``Bcl`` of (43)."""
    bcl = 2.0 * np.sqrt(mass * (kcl - mass))
    s = ct.tf("s")
    fd = (bcl * s + kcl) / (mass * s**2 + bcl * s + kcl) / (MOTOR_TAU_S * s + 1)
    t = np.linspace(0.0, 0.15, 15001)
    _, ideal = ct.step_response(fd, t)
    num, den = ct.pade(lag_s, 6)
    _, late = ct.step_response(fd * ct.tf(num, den), t)
    return float(100.0 * np.max(np.abs(ideal - late)))


def main() -> None:
    for lag in (1e-3, 2.2e-3, 3.2e-3, 5e-3):
        print(f"actuator lag {1e3 * lag:.1f} ms: |z3| peak >= {z3_peak_pct(lag):.1f} % of Fext")


if __name__ == "__main__":
    main()
