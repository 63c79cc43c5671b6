"""Your own controller in the loop: a PID position loop written in Python
(``pneu.controllers.PositionPid``) beside the built-in [Abry16] law, on [Abry16] test 5 (a
3 Hz, 5 mm sine with 1000 N applied) on the realistic bench.

    python benches/python/python_pid.py [OUT_DIR]

prints the comparison and writes ``python_pid.png``. The PID gains were found by a grid
search on this scenario (kp 500-4000 V/m, kd 0-30 V*s/m, kf 2e-3 to 1.5e-2 V/N, ki = 5 kp);
the search is not part of the example.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

import pneu
from pneu.controllers import PositionPid

SCENARIO, BENCH = "abry16_test5", "abry16_realistic"
AREA_M2 = 7.238e-3  # the bench's piston area (pneu bench show abry16_realistic)
GAINS = dict(kp_v_per_m=4000.0, ki_v_per_m_s=2e4, kd_v_s_per_m=30.0, kf_v_per_n=5e-3)


def compare() -> dict[str, Any]:
    """Both runs, their reports and the per-sample cost of the Python controller."""
    sc = pneu.Scenario.load(SCENARIO)
    t0 = time.perf_counter()
    law = pneu.simulate(sc, BENCH)
    t1 = time.perf_counter()
    pid = pneu.simulate(sc, BENCH, controller=PositionPid(area_m2=AREA_M2, **GAINS))
    t2 = time.perf_counter()
    samples = len(pid.time_s)
    return {"law": law, "pid": pid, "samples": samples, "law_s": t1 - t0, "pid_s": t2 - t1}


def errors(r: Any) -> tuple[float, float]:
    """RMS tracking error (mm) over 1-4 s, before the force, and the mean error (mm) over
    4.5-8 s, under the 1000 N force that arrives at 4 s."""
    e = 1e3 * (r["position_m"] - r["ref_position_m"])
    t = r.time_s
    free, loaded = (t > 1.0) & (t < 4.0), t > 4.5
    return float(np.sqrt(np.mean(e[free] ** 2))), float(np.mean(e[loaded]))


def table(c: dict[str, Any]) -> str:
    lines = ["controller                        RMS error 1-4 s [mm]  mean error under 1000 N [mm]  supply air [g]  warnings"]
    label = {"law": "[Abry16] backstepping (built in)", "pid": "PositionPid (Python)"}
    for name in ("law", "pid"):
        rep = c[name].report["runs"][0]
        rms, shift = errors(c[name])
        lines.append(f"{label[name]:<34}{rms:>20.3f}{shift:>30.3f}{rep['supply_air_g']:>16.1f}  {len(rep['warnings'])}")
    return "\n".join(lines)


def figure(c: dict[str, Any], out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 1, figsize=(9.5, 5.2), sharex=True)
    law, pid = c["law"], c["pid"]
    ax[0].plot(law.time_s, 1e3 * law["ref_position_m"], "k:", lw=1, label="reference")
    ax[0].plot(law.time_s, 1e3 * law["position_m"], label="[Abry16] backstepping (built in)")
    ax[0].plot(pid.time_s, 1e3 * pid["position_m"], label="PositionPid (Python)")
    ax[0].set_ylabel("position [mm]")
    ax[0].legend(loc="upper right", fontsize=8)
    ax[1].plot(law.time_s, 1e3 * (law["position_m"] - law["ref_position_m"]), label="backstepping")
    ax[1].plot(pid.time_s, 1e3 * (pid["position_m"] - pid["ref_position_m"]), label="PID")
    ax[1].set_ylabel("tracking error [mm]")
    ax[1].set_xlabel("time [s]")
    ax[1].legend(loc="upper right", fontsize=8)
    fig.suptitle("[Abry16] test 5 (3 Hz sine, 1000 N applied): a Python PID in the loop beside the built-in law")
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    path = out / "python_pid.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(out: Path) -> dict[str, Any]:
    c = compare()
    print(table(c))
    print(f"{c['samples']} samples: {c['pid_s']:.3f} s with the Python controller, {c['law_s']:.3f} s built in")
    print(f"wrote {figure(c, out)}")
    return c


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("pneu-out"))
