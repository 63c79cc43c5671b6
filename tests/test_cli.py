"""The command line as a newcomer meets it: version, lists of names, help that names the
choices, errors that name them."""

import subprocess
import sys

import pneu


def _pneu(*args):
    return subprocess.run([sys.executable, "-m", "pneu.cli", *args], capture_output=True, text=True, check=False)


def test_version():
    r = _pneu("--version")
    assert r.returncode == 0 and r.stdout.strip() == f"pneu {pneu.__version__}"


def test_lists_name_every_shipped_bench_and_scenario():
    b = _pneu("bench", "list")
    assert b.returncode == 0 and [ln.split()[0] for ln in b.stdout.splitlines()] == pneu.bench_names()
    assert "abry16_realistic  " in b.stdout and "[Abry16] bench" in b.stdout
    s = _pneu("scenario", "list")
    assert s.returncode == 0 and [ln.split()[0] for ln in s.stdout.splitlines()] == pneu.shipped_scenario_names()


def test_help_and_errors_name_the_choices():
    for args in (["run", "--help"], ["bench", "show", "--help"], ["bench", "check", "--help"], ["identify", "--help"],
                 ["design", "--help"]):
        out = " ".join(_pneu(*args).stdout.split())
        assert "abry16_realistic," in out, args
    run = " ".join(_pneu("run", "--help").stdout.split())
    assert "zheng16_exp1," in run
    assert "abry16_test6," in " ".join(_pneu("reproduce", "--help").stdout.split())
    for args, kind in ((["run", "nope"], "scenario"), (["bench", "show", "nope"], "bench"), (["scenario", "show"], "scenario")):
        r = _pneu(*args)
        assert r.returncode == 2 and "abry16_" in r.stderr and kind in r.stderr, (args, r.stderr)
