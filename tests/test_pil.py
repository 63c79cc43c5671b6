"""Processor in the loop from Python and from ``pneu run --pil m4f`` (issue 34 part 6): the
bench's controller on the emulated Cortex-M4F, checked against the same f32 controller on the
host. The firmware's ``pil`` image is built by ``./firmware/run``, which the CI runs before
pytest: there a missing image or QEMU fails these tests; elsewhere they are skipped."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import pneu
from pneu.pil import IMAGE, find_image

ROOT = Path(__file__).resolve().parents[1]
ELF = ROOT / IMAGE
READY = ELF.is_file() and shutil.which("qemu-system-arm") is not None
if not READY and os.environ.get("CI"):
    pytest.fail(f"the CI builds {IMAGE} (firmware/run) and installs QEMU before pytest", pytrace=False)
pytestmark = pytest.mark.skipif(not READY, reason=f"needs qemu-system-arm and {IMAGE} (./firmware/run builds it)")


def short(name: str, seconds: float) -> pneu.Scenario:
    sc = pneu.Scenario.load(name)
    sc["duration_s"] = seconds
    return sc


def test_the_servo_on_the_m4f_matches_the_host_and_is_judged_as_any_run():
    r = pneu.simulate_pil(short("abry16_test2", 3.0), "abry16_realistic", elf=ELF)
    assert r.identical, r.difference
    # 3 s at the 500 Hz of [Abry16] (Table II), every sample answered by the target
    assert len(r.result) == 1500
    # the servo f32 step on the M4F costs 1 000 to 2 000 instructions (firmware/README.md:
    # 1 266 mean in test 1), so a figure outside that is a broken count, not a slow step
    assert 1000 < r.instructions_mean <= r.instructions_max < 2000
    # the target's run is measured as any run: test 2's first force step at 1 s, its window
    run = r.result.report["runs"][0]
    assert run["stiffness"], run
    assert "MATCH" in r.verdict() and "MISMATCH" not in r.verdict()


def test_a_zheng16_run_on_the_m4f_is_identical_and_says_its_spring_metrics_are_left_out():
    r = pneu.simulate_pil(short("zheng16_exp1", 3.0), "zheng16_onoff", elf=ELF)
    assert r.identical, r.difference
    run = r.result.report["runs"][0]
    assert run["spring"] is None
    assert any("spring metrics that would judge this run are left out" in n for n in run["notes"]), run["notes"]


def test_pneu_run_pil_writes_the_target_run_and_exits_0_on_a_match(tmp_path):
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, "-m", "pneu.cli", "run", "abry16_test1", "--bench", "abry16_single_rod",
                        "--pil", "m4f", "--pil-elf", str(ELF), "--out", str(out)],
                       capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "trace identical to the host-only f32 run: MATCH" in p.stdout
    assert {"report.json", "abry16_test1.mcap", "abry16_test1.csv"} <= {f.name for f in out.iterdir()}
    import json
    rep = json.loads((out / "report.json").read_text())
    assert rep["pil"]["identical"] is True and rep["pil"]["difference"] is None


def test_a_missing_image_says_how_to_build_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("PNEU_PIL_ELF", raising=False)
    with pytest.raises(ValueError, match="cargo build --release --target thumbv7em-none-eabihf"):
        find_image()
    with pytest.raises(ValueError, match="does not exist"):
        find_image(tmp_path / "none.elf")
    # found from a folder below the repository's root
    monkeypatch.chdir(ROOT / "docs")
    assert find_image() == ROOT / IMAGE


def test_a_controller_the_target_does_not_run_is_a_clear_error():
    with pytest.raises(RuntimeError, match="PIL runs the servo and the predictive controllers"):
        pneu.simulate_pil(short("zheng16_pid", 0.5), "zheng16_proportional", elf=ELF)
