"""Python call overhead of the controllers, measured in one run with timeit: ``step`` with
positional and with keyword arguments, ``step_many`` per sample into fresh arrays and into a
previous call's (``out=``), each with and without the flow table, beside an empty Python call.
Usage: ``python benches/python/calls.py``."""

from __future__ import annotations

import timeit

import numpy as np

import pneu


def per_call(f, number: int) -> float:
    """Best of five timeit repeats, in ns per call."""
    return 1e9 * min(timeit.repeat(f, number=number, repeat=5)) / number


def main() -> None:
    n = 100_000
    y, z, p = np.full(n, 1e-3), np.zeros(n), np.full(n, 4e5)
    empty = per_call(lambda: None, 200_000)
    print(f"empty Python call (the timeit lambda): {empty:.0f} ns")
    for label, c in (("law alone", pneu.Backstepping()), ("with the flow table", pneu.Backstepping(table=pneu.FlowTable.default()))):
        pos = per_call(lambda: c.step(1e-3, 0.0, 4e5, 4e5), 200_000)
        kw = per_call(lambda: c.step(position_m=1e-3, velocity_m_s=0.0, pressure_p_pa=4e5, pressure_n_pa=4e5,
                                     ref_stiffness_n_per_m=3e5), 200_000)
        many = per_call(lambda: c.step_many(y, z, p, p), 5) / n
        # the same log into the previous call's arrays (out=): no new memory, no page faults
        reuse = c.step_many(y, z, p, p)
        into = per_call(lambda: c.step_many(y, z, p, p, out=reuse), 5) / n
        print(f"{label}: step positional {pos:.0f} ns, step keywords {kw:.0f} ns, step_many {many:.0f} ns/sample, "
              f"into out= {into:.0f} ns/sample")


if __name__ == "__main__":
    main()
