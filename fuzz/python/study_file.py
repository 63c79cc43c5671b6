"""The study file reader on arbitrary bytes (issue 35), with Atheris: ``pneu.studies.load``,
then the parameter table (``samples``) and the keys' targets in the bench and the scenario,
which is everything ``pneu study`` does before its runs. Any input either passes or raises
``ValueError`` (the documented error, one line in the CLI); any other exception, a hang or
an allocation past libFuzzer's limit is a finding.

    python fuzz/python/study_file.py -max_total_time=20 fuzz/corpus/study_file fuzz/seeds/study_file

``fuzz/run`` runs it with the project's venv (it installs ``atheris`` there)."""

import io
import json
import sys

import atheris

with atheris.instrument_imports():
    from pneu import studies

import pneu

BENCH = json.loads(pneu.Bench.load("abry16_realistic")._json())
SCENARIO = json.loads(pneu.Scenario.load("abry16_test1")._json())


def one(data: bytes) -> None:
    try:
        kw = studies.load(io.BytesIO(data))
        keys, rows = studies.samples(kw["vary"], kw["n"], kw["seed"])
        assert rows.shape == (len(rows), len(keys)) and len(rows) <= studies.MAX_RUNS
        studies._targets(BENCH, SCENARIO, keys)
    except ValueError:
        pass


if __name__ == "__main__":
    atheris.Setup(sys.argv, one)
    atheris.Fuzz()
