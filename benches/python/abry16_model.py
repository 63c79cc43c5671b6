"""[Abry16] test 1 on the ideal bench, written the way a user would without pneu: the
controller's model (1)-(5) as the plant, the backstepping law (16)-(32) at 500 Hz, the 8 ms
motor lag, in plain NumPy with fixed-step RK4, SciPy ``solve_ivp`` and python-control.

The equations and defaults are those of pneu's ideal bench (``pneu bench show abry16_ideal``),
so the trajectories must agree with ``pneu.simulate("abry16_test1", bench="abry16_ideal")`` to rounding.
"""

from __future__ import annotations

import json
import math

import numpy as np

from pneu import _pneu

P = json.loads(_pneu.default_params("backstepping"))
C = P["cylinder"]
S, V0, M, B = C["area_m2"], C["half_volume_m3"], C["mass_kg"], C["viscous_n_s_per_m"]
FS, VL, K, RT = C["dry_friction_n"], C["friction_velocity_m_s"], C["polytropic_index"], C["gas_constant_j_kg_k"] * C["temperature_k"]
C3, KI, C4, QMAX, TS = P["c3_per_s"], P["ki_per_s2"], P["c4_per_s"], P["max_flow_kg_s"], P["sample_period_s"]
A1, A2 = 2 * S * S * (K + 1), S * S * K * (K + 1)
B1, B2, B3 = S * RT * K / V0, S**3 * K * K * RT / V0, S * S * K * K * RT
TAU_M, FMAX = 8e-3, 4500.0
KD = 3e5
PERIOD = 6.25
LEVELS = [1e5, 5e5, 10e5, 15e5]


def gains(kcl: float) -> tuple[float, float]:
    """C1, C2 for Kcl with the minimal Bcl of (43): (42) with C2 = (Kcl - M)/(M*C1)."""
    bcl = 2 * math.sqrt(M * (kcl - M))
    c1 = (bcl + math.sqrt(max(bcl * bcl - 4 * M * (kcl - M), 0.0))) / (2 * M)
    return c1, (kcl - M) / (M * c1)


def force_cmd(t: float) -> float:
    """500 N from 0.4 to 0.8 of each 6.25 s level (test 1)."""
    ph = (t % PERIOD) / PERIOD
    return 500.0 if 0.4 <= ph + 1e-12 < 0.8 else 0.0


def dry(v: float) -> float:
    return FS * max(-1.0, min(1.0, v / VL))


class Law:
    """Backstepping law with the symmetric flow limits and anti-windup of pneu's defaults."""

    def __init__(self) -> None:
        self.z3i = 0.0
        self.c1, self.c2 = gains(LEVELS[0])

    def step(self, y: float, v: float, pp: float, pn: float) -> tuple[float, float]:
        c1, c2 = self.c1, self.c2
        vp, vn = V0 + S * y, V0 - S * y
        fp = S * (pp - pn)
        kp = K * S * S * (pp / vp + pn / vn)
        z1 = y
        z2 = v + c1 * z1
        fd = M * (-z2 * (c1 + c2) + z1 * (c1 * c1 - 1.0)) + B * v + dry(v)
        z3 = fp - fd
        fdry = dry(v)
        f0 = (M * kp * v - B * B * v - B * fdry + B * fp) / (M * B1)
        f1 = -M * (c1**3 - 2 * c1 - c2) / B1
        f2 = (M * M * (c1 * c1 + c1 * c2 + c2 * c2 - 1.0) - 1.0) / (M * B1)
        f3 = -(c1 + c2 + C3) / B1
        qa = f0 + f1 * z1 + f2 * z2 + f3 * z3 - KI / B1 * self.z3i
        z4 = kp - KD
        qt = (A2 * fp * v + vn * vp * (-C4 * z4) - A1 * kp * v * y + B2 * y * qa) / B3
        qp = vp * (qa + qt) / (2 * V0)
        qn = vn * (qt - qa) / (2 * V0)
        if abs(qp) > QMAX or abs(qn) > QMAX:
            raise RuntimeError("flow limit reached: this reference script omits the saturation branch")
        self.z3i += TS * z3
        return qp, qn


def rhs(x: np.ndarray, qp: float, qn: float, fcmd: float) -> np.ndarray:
    """(1)-(5) with the motor: x = [y, v, pP, pN, Fm]."""
    y, v, pp, pn, fm = x
    vp, vn = V0 + S * y, V0 - S * y
    return np.array([
        v,
        (S * (pp - pn) - B * v - dry(v) - fm) / M,
        K * RT / vp * (qp - S * pp * v / RT),
        K * RT / vn * (qn + S * pn * v / RT),
        (max(-FMAX, min(FMAX, fcmd)) - fm) / TAU_M,
    ])


def _samples(duration_s: float) -> int:
    return int(round(duration_s / TS))


def _sample_loop(duration_s: float, advance) -> np.ndarray:
    """The 500 Hz loop shared by every variant: retune at the level changes, record the state,
    step the law, then ``advance(x, t, qp, qn, f)`` integrates the plant over one sample with
    the command held."""
    x = np.array([0.0, 0.0, 4e5, 4e5, 0.0])
    law = Law()
    out = np.empty((_samples(duration_s), 5))
    for k in range(len(out)):
        t = k * TS
        law.c1, law.c2 = gains(LEVELS[min(int((t + 0.5 * TS) // PERIOD), 3)])
        out[k] = x
        qp, qn = law.step(*x[:4])
        x = advance(x, t, qp, qn, force_cmd(t))
    return out


def run_numpy(duration_s: float = 25.0, substeps: int = 20) -> np.ndarray:
    """Fixed-step RK4 (the ideal bench's 1e-4 s), controller held between samples."""
    h = TS / substeps

    def advance(x, t, qp, qn, f):
        for _ in range(substeps):
            k1 = rhs(x, qp, qn, f)
            k2 = rhs(x + 0.5 * h * k1, qp, qn, f)
            k3 = rhs(x + 0.5 * h * k2, qp, qn, f)
            k4 = rhs(x + h * k3, qp, qn, f)
            x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        return x

    return _sample_loop(duration_s, advance)


def run_scipy(duration_s: float = 25.0) -> np.ndarray:
    """SciPy ``solve_ivp`` (RK45, tight tolerances) between controller samples."""
    from scipy.integrate import solve_ivp

    def advance(x, t, qp, qn, f):
        sol = solve_ivp(lambda _t, s: rhs(s, qp, qn, f), (t, t + TS), x, rtol=1e-10, atol=[1e-12, 1e-10, 1e-3, 1e-3, 1e-6])
        return sol.y[:, -1]

    return _sample_loop(duration_s, advance)


def run_python_control(duration_s: float = 25.0) -> np.ndarray:
    """python-control: the plant as a ``nlsys`` simulated by ``input_output_response`` over each
    sample with the controller's command held."""
    import control as ct

    plant = ct.nlsys(lambda t, x, u, params: rhs(x, u[0], u[1], u[2]), None, inputs=3, states=5, outputs=5, name="cylinder")

    def advance(x, t, qp, qn, f):
        u = np.array([[qp, qp], [qn, qn], [f, f]])
        r = ct.input_output_response(plant, [t, t + TS], u, x, solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12})
        return r.states[:, -1]

    return _sample_loop(duration_s, advance)
