"""Do the identification's 95 % intervals cover the truth (issue 29 part 5)? The seeded
campaign of ``benches/python/coverage_campaign.py``: 40 actuators, every parameter of the
friction, dead-volume, heat-exchange and valve groups off by a random 5-30 % (either sign),
each with its own sensor noise, identified from the nominal realistic [Abry16] bench. About
8-9 min on 2 cores beside the rest of the suite (measured 2026-12-25): its own file, so that
it runs on a worker of its own."""

from __future__ import annotations

import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "benches" / "python"))

from coverage_campaign import GROUPS, campaign, coverage  # noqa: E402

import pneu  # noqa: E402
from pneu import _pneu  # noqa: E402


def test_the_linearised_95_percent_intervals_cover_90_to_99_percent_of_40_actuators():
    hits = campaign(40, seed=1, say=lambda line: None)["linearised"]
    k, n = coverage(hits)
    # every fitted group is in the campaign, each parameter in nearly every actuator: a
    # parameter flagged not identifiable is left out of the count (measured: the Stribeck
    # velocity in 4 of 40, where the perturbed friction hides it; every other one in all 40)
    names = {q["name"] for q in json.loads(_pneu.fit_parameters(pneu.Bench.load("abry16_realistic")._json(), GROUPS))}
    assert set(hits) == names
    assert all(len(h) >= 34 for h in hits.values()), {p: len(h) for p, h in hits.items()}
    assert {p.split(".")[0] for p in hits} >= {"friction", "cylinder", "thermal", "valves"}
    assert n >= 390
    # the acceptance band. Measured 380 of 396 (96.0 %, Wilson 93.5-97.5 %). With
    # normal errors, intervals a quarter narrower would cover about 88 %, and a third wider
    # about 99.4 %: either fails
    assert 0.90 <= k / n <= 0.99, f"coverage {k} of {n}"
