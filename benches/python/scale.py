"""Scale-out figures of issue 17, measured side by side in one run: Monte Carlo runs per second
(serial, Dask on 1 and 2 local workers), Dask's per-task overhead, and batched plant steps per
second (``pneu.BatchBench``) against one bench stepped from Python. Usage:
``python benches/python/scale.py [--runs 400] [--lanes 1024]``."""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import pneu
from pneu import studies

VARY = {"bench.cylinder.moving_mass_kg": studies.normal(125.0, 12.5),
        "bench.friction.coulomb_n": studies.uniform(20.0, 60.0)}


def monte_carlo(runs: int) -> None:
    import distributed

    t = time.perf_counter()
    serial = pneu.study("abry16_realistic", "abry16_test1", VARY, n=runs, seed=1, executor="serial", progress=False)
    t_serial = time.perf_counter() - t
    per_run = serial.attrs["timing"]["run_s"] / runs
    print(f"serial: {runs} runs of realistic test 1 in {t_serial:.2f} s: {runs / t_serial:.1f} runs/s, "
          f"{1e3 * per_run:.1f} ms per run")
    for workers in (1, 2):
        with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, dashboard_address=":0") as cl, \
                distributed.Client(cl) as client:
            client.submit(lambda: 0).result()  # workers up
            # the scheduler's own cost: empty tasks through the same executor path
            ex = client.get_executor(pure=False)
            t = time.perf_counter()
            list(ex.map(int, range(1000)))
            per_task = (time.perf_counter() - t) / 1000
            df = pneu.study("abry16_realistic", "abry16_test1", VARY, n=runs, seed=1, executor=client, progress=False)
            tm = df.attrs["timing"]
            assert df.equals(serial)
            print(f"dask, {workers} worker(s): {tm['wall_s']:.2f} s, {runs / tm['wall_s']:.1f} runs/s, "
                  f"speed-up {t_serial / tm['wall_s']:.2f}x over serial, {tm['chunks']} chunks, "
                  f"overhead {tm['overhead_pct']:.1f} %, empty task {1e3 * per_task:.2f} ms")
    chunk = studies.MAX_CHUNK
    for w in (100, 1000):
        # one task per chunk of MAX_CHUNK runs. The scheduler hands out tasks one after another,
        # at most 1 / per_task of them a second (the serial round trip measured above, an upper
        # bound on its cost); w workers ask for w / task_s a second. Each task also pays its
        # own hand-out once.
        task_s = chunk * per_run
        eff = min(1.0, task_s / (w * per_task)) * task_s / (task_s + per_task)
        print(f"projected, {w} workers, chunks of {chunk}: {w * eff / per_run:.0f} runs/s "
              f"(efficiency {100 * eff:.2f} %: a {task_s:.1f} s task against {1e3 * per_task:.2f} ms of scheduling)")


def batch(lanes: int, steps: int) -> None:
    b = pneu.BatchBench("abry16_realistic", lanes)
    cmd = np.full((lanes, 2), 5.0) + np.linspace(-1.0, 1.0, lanes)[:, None] * [1.0, -1.0]
    b.reset()
    b.step(cmd)
    t = time.perf_counter()
    for _ in range(steps):
        b.step(cmd)
    rate = lanes * steps / (time.perf_counter() - t)
    one = pneu.BatchBench("abry16_realistic", 1)
    one.reset()
    c1 = cmd[:1]
    t = time.perf_counter()
    for _ in range(steps):
        one.step(c1)
    rate1 = steps / (time.perf_counter() - t)
    print(f"BatchBench, {lanes} benches on {os.cpu_count()} CPUs: {rate / 1e6:.2f} M plant+sensor steps/s "
          f"({rate / rate1:.0f}x one bench stepped from Python, {rate1 / 1e3:.0f} k/s)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=400)
    ap.add_argument("--lanes", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=500)
    args = ap.parse_args()
    batch(args.lanes, args.steps)
    monte_carlo(args.runs)


if __name__ == "__main__":
    main()
