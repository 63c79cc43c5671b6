"""How long a full identification takes: the friction and valve groups of the realistic
[Abry16] bench fitted to a 20 s log (the first 20 s of their excitation plan, recorded on the
bench with every parameter of those groups 30 % off), on the threads the machine has.

Alongside, in the same run, what one replay of that log costs, and how many replays the fit
used: the figure scales with both, and a noisy machine moves them together.

    python benches/python/identify_speed.py
"""

from __future__ import annotations

import json
import os
import time

import pneu
from pneu import _pneu
from pneu.identify import identify, plan

GROUPS = ["friction", "valve"]


def main() -> None:
    b0 = pneu.Bench.load("abry16_realistic")
    sc = pneu.Scenario.from_toml(plan(b0, GROUPS), "plan.toml")
    sc.duration_s = 20.0
    true = pneu.Bench.from_toml(b0.to_toml())
    for q in json.loads(_pneu.fit_parameters(b0._json(), GROUPS)):
        for p in q["paths"]:
            section, key = p.split(".")
            true[section][key] = 1.3 * q["start"]
    log = pneu.simulate(sc, true)
    rp = _pneu.Replayer(b0._json(), trace=log.trace, segment_s=0.2)
    t = time.perf_counter()
    for _ in range(10):
        rp.residuals([], [])
    one = (time.perf_counter() - t) / 10
    t = time.perf_counter()
    ident = identify(log, b0, GROUPS)
    total = time.perf_counter() - t
    evals = sum(s["evaluations"] for s in ident.fit["stages"])
    print(f"20 s log, {len(log)} samples, {os.cpu_count()} cores")
    print(f"one replay: {1e3 * one:.1f} ms; the fit: {total:.1f} s, {evals} evaluations over the stages")
    for p in ident.parameters:
        ok = p.ci_low <= 1.3 * p.start <= p.ci_high
        print(f"  {p.name:32s} {100 * (p.value / (1.3 * p.start) - 1):+6.1f} %  (true value {'inside' if ok else 'OUTSIDE'} its interval)")


if __name__ == "__main__":
    main()
