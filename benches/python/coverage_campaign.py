"""Do the identification's 95 % intervals cover the truth? A seeded campaign on the realistic
[Abry16] bench: each of ``--n`` "real" actuators has every parameter of four groups
(friction, dead volumes, heat exchange, valve) off by a random 5-30 % (either sign) and its
own sensor-noise seed; its excitation plan (70 s) is recorded with that noise and identified
from the nominal bench. The coverage is the fraction of (actuator, identifiable parameter)
pairs whose true value lies inside its interval; a well-calibrated 95 % interval covers 95 %.

    python benches/python/coverage_campaign.py [--n 40] [--seed 1] [--bootstrap B]

``tests/test_coverage.py`` runs it (40 actuators, seed 1) and holds the coverage to 90-99 %.

About 9 s per actuator on 2 cores (measured 2026-12-17: 5 min 49 s for 40). It prints one line per actuator,
then the coverage per parameter and overall, with a Wilson 95 % interval on the fraction.
"""

from __future__ import annotations

import argparse
import json
import math
import random
from typing import Any, Callable

import pneu
from pneu import _pneu
from pneu.identify import identify, plan

GROUPS = ["friction", "dead_volumes", "thermal", "valve"]


def perturbed(bench: pneu.Bench, rng: random.Random) -> tuple[pneu.Bench, dict[str, float]]:
    """``bench`` with each fitted parameter times ``1 ± U(0.05, 0.30)``, a fresh noise seed,
    and the true values by parameter name."""
    true = pneu.Bench.from_toml(bench.to_toml())
    truth = {}
    for q in json.loads(_pneu.fit_parameters(bench._json(), GROUPS)):
        factor = 1.0 + rng.choice((-1.0, 1.0)) * rng.uniform(0.05, 0.30)
        for p in q["paths"]:
            section, key = p.split(".")
            true[section][key] = q["start"] * factor
        truth[q["name"]] = q["start"] * factor
    true["sensors"]["seed"] = rng.randrange(1, 2**31)
    return true, truth


def wilson(k: int, n: int) -> tuple[float, float]:
    """The Wilson 95 % interval of a fraction ``k/n``."""
    if n == 0:
        return (math.nan, math.nan)
    z, p = 1.96, k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (centre - half, centre + half)


def campaign(n: int = 40, seed: int = 1, bootstrap: int = 0, threads: int | None = None,
             say: Callable[[str], Any] = print) -> dict[str, dict[str, list[bool]]]:
    """The campaign: ``n`` actuators drawn from ``seed``, each identified from the nominal
    bench; per kind of interval (``"linearised"``, and ``"bootstrap"`` with ``bootstrap``
    replicates) and per identifiable parameter, whether each true value lies inside. ``say``
    gets a line per actuator."""
    rng = random.Random(seed)
    b0 = pneu.Bench.load("abry16_realistic")
    sc = pneu.Scenario.from_toml(plan(b0, GROUPS), "plan.toml")
    hits: dict[str, dict[str, list[bool]]] = {"linearised": {}, **({"bootstrap": {}} if bootstrap else {})}
    for i in range(n):
        true, truth = perturbed(b0, rng)
        ident = identify(pneu.simulate(sc, true), b0, GROUPS, bootstrap=bootstrap, seed=i + 1, threads=threads)
        misses = []
        counted = 0
        for p in ident.parameters:
            if not p.identifiable:
                continue
            counted += 1
            for kind, lo, hi in (("linearised", p.ci_low, p.ci_high), ("bootstrap", p.boot_low, p.boot_high)):
                if kind not in hits or lo is None or hi is None:
                    continue
                inside = lo <= truth[p.name] <= hi
                hits[kind].setdefault(p.name, []).append(inside)
                if not inside:
                    misses.append(f"{p.name} {100 * (p.value / truth[p.name] - 1):+.1f} % "
                                  f"({kind} ±{50 * (hi - lo) / abs(p.value):.1f} %)")
        say(f"actuator {i + 1:3d}: {counted} identifiable, " + ("all inside" if not misses else "outside: " + "; ".join(misses)))
    return hits


def coverage(hits: dict[str, list[bool]]) -> tuple[int, int]:
    """Covered and total (actuator, parameter) pairs of one kind of interval."""
    return sum(sum(h) for h in hits.values()), sum(len(h) for h in hits.values())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=40)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--bootstrap", type=int, default=0, metavar="B",
                    help="also the segment bootstrap's intervals, B replicates (20 or more)")
    args = ap.parse_args()
    hits = campaign(args.n, args.seed, args.bootstrap, say=lambda line: print(line, flush=True))
    for kind, per in hits.items():
        print()
        print(f"{kind} intervals:")
        print()
        print("| parameter | covered | of | coverage |")
        print("| --- | --- | --- | --- |")
        for name, h in sorted(per.items()):
            print(f"| {name} | {sum(h)} | {len(h)} | {100 * sum(h) / len(h):.0f} % |")
        k, n = coverage(per)
        lo, hi = wilson(k, n)
        print(f"| all | {k} | {n} | {100 * k / n:.1f} % (Wilson 95 %: {100 * lo:.1f}-{100 * hi:.1f} %) |")


if __name__ == "__main__":
    main()
