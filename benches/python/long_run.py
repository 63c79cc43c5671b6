"""A long run in bounded memory (issue 34 part 7): ``pneu run --out`` on [Abry16] test 5 lasting
``--hours`` (default 1), with its wall time and peak RSS, beside the same run streamed with no
log (the simulation and its report alone), with the MCAP log's messages in CDR
(``--mcap-encoding cdr``) and with ``--log-rate 50``, measured in one run.
Usage: ``python benches/python/long_run.py [--hours 1] [--python PYTHON]``; ``--python``
runs the ``pneu run`` rows with another environment's pneu (an older build, for old beside
new; a build without ``--mcap-encoding`` skips that row)."""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pneu


def child(cmd: list[str], cwd: Path) -> tuple[float, float]:
    """Wall time (s) and peak RSS (MB) of a child process (each row's own fresh child, so its
    RUSAGE_CHILDREN maximum is its own)."""
    probe = ("import resource, subprocess, sys, time; t = time.perf_counter(); "
             "subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL); "
             "print(time.perf_counter() - t, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024)")
    out = subprocess.run([sys.executable, "-c", probe, *cmd], cwd=cwd, capture_output=True, text=True, check=True)
    wall, rss = out.stdout.split()
    return float(wall), float(rss)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--hours", type=float, default=1.0)
    ap.add_argument("--python", default=sys.executable, help="the Python whose pneu runs `pneu run`")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        cwd = Path(d)
        sc = pneu.Scenario.load("abry16_test5")
        sc["duration_s"] = 3600.0 * a.hours
        sc.save(cwd / "long.toml")
        b = pneu.Bench.load("abry16_realistic")
        t = time.perf_counter()
        r = pneu.simulate_to_logs(sc, b, {})
        alone = time.perf_counter() - t
        print(f"{a.hours:g} h of test 5: {r.rows} rows, {r.kept_rows} kept in memory to measure them")
        print(f"the run and its report alone (no log): {alone:.1f} s")
        run = [a.python, "-m", "pneu.cli", "run", "long.toml", "--bench", "abry16_realistic"]
        has_cdr = "--mcap-encoding" in subprocess.run(run[:4] + ["--help"], capture_output=True, text=True).stdout
        for label, extra in (("pneu run --out (MCAP every row, figure)", ["--out", "o"]),
                             ("pneu run --out --mcap-encoding cdr", ["--out", "oc", "--mcap-encoding", "cdr"]),
                             ("pneu run --out --log-rate 50", ["--out", "o50", "--log-rate", "50"])):
            if "--mcap-encoding" in extra and not has_cdr:
                print(f"{label}: not in this build")
                continue
            wall, rss = child(run + extra, cwd)
            size = sum(p.stat().st_size for p in (cwd / extra[1]).iterdir()) / 1e6
            print(f"{label}: {wall:.1f} s wall ({wall / alone:.1f}x the run alone), peak RSS {rss:.0f} MB, "
                  f"{size:.0f} MB written")


if __name__ == "__main__":
    main()
