"""Speed and agreement of pneu against NumPy, SciPy and python-control on [Abry16] test 1
(ideal bench, 25 s simulated), all in this process. Usage:
``python benches/python/compare.py [--duration 25] [--skip-slow]``."""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

import pneu
import abry16_model as model


def pneu_run(duration: float) -> tuple[np.ndarray, float]:
    t0 = time.perf_counter()
    a = pneu.simulate("abry16_test1", bench="abry16_ideal")
    dt = time.perf_counter() - t0
    n = int(round(duration / model.TS))
    x = np.stack([a["position_m"], a["velocity_m_s"], a["pressure_p_pa"], a["pressure_n_pa"], a["external_force_n"]], axis=1)
    return x[:n], dt * duration / 25.0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=25.0)
    ap.add_argument("--skip-slow", action="store_true", help="skip SciPy and python-control")
    args = ap.parse_args()
    ref, t_pneu = pneu_run(args.duration)
    print(f"machine: {platform.machine()} {platform.processor() or ''}, python {platform.python_version()}")
    print(f"[Abry16] test 1, ideal bench, {args.duration:g} s simulated")
    print(f"{'implementation':28s} {'wall [s]':>10s} {'pneu faster by':>15s} {'max|dy|/1mm':>12s} {'max|dpP|/pP':>12s}")
    print(f"{'pneu (Rust, via Python)':28s} {t_pneu:10.4f} {'1x':>15s} {'-':>12s} {'-':>12s}")
    runs = [("NumPy, fixed-step RK4", model.run_numpy)]
    if not args.skip_slow:
        runs += [("SciPy solve_ivp per sample", model.run_scipy), ("python-control nlsys", model.run_python_control)]
    for name, fn in runs:
        t0 = time.perf_counter()
        x = fn(args.duration)
        dt = time.perf_counter() - t0
        dy = np.max(np.abs(x[:, 0] - ref[:, 0])) / 1e-3
        dp = np.max(np.abs(x[:, 2] - ref[:, 2]) / ref[:, 2])
        print(f"{name:28s} {dt:10.4f} {dt / t_pneu:14.0f}x {dy:12.2e} {dp:12.2e}")


if __name__ == "__main__":
    main()
