"""The cost of a Python controller in the loop, per sample, measured in one process beside the
built-in law on the same run ([Abry16] test 1, 25 s, 12 500 samples, realistic bench):

    python benches/python/python_controller_cost.py

Each run repeats 5 times; the best is kept (the machines are shared and noisy).
"""

from __future__ import annotations

import time

import pneu
from pneu.controllers import PositionPid


class Neutral:
    """The cheapest controller: both valves at 5 V. Its cost is the protocol's own."""

    command = "servo"
    sample_period_s = 0.002

    def reset(self) -> None:
        pass

    def step(self, t_s, m, r):
        return (5.0, 5.0)


def best(f, n: int = 5) -> float:
    t = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        t.append(time.perf_counter() - t0)
    return min(t)


def main() -> dict[str, float]:
    sc = pneu.Scenario.load("abry16_test1")
    b = pneu.Bench.load("abry16_realistic")
    samples = round(sc.duration_s / 0.002)
    law = best(lambda: pneu.simulate(sc, b))
    neutral = best(lambda: pneu.simulate(sc, b, controller=Neutral()))
    pid = best(lambda: pneu.simulate(sc, b, controller=PositionPid(4000.0, 2e4, 30.0, 5e-3, 7.238e-3)))
    out = {"samples": samples, "law_s": law, "neutral_s": neutral, "pid_s": pid,
           "call_us": 1e6 * (neutral - law) / samples, "pid_us": 1e6 * (pid - law) / samples}
    print(f"{samples} samples: built-in law {law:.3f} s; Python no-op controller {neutral:.3f} s "
          f"({neutral / law:.2f}x, {out['call_us']:.2f} us per sample more); PositionPid {pid:.3f} s "
          f"({pid / law:.2f}x, {out['pid_us']:.2f} us per sample more)")
    return out


if __name__ == "__main__":
    main()
