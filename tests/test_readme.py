"""The README's examples run as written: the new-actuator walk-through (its commands give the
output the README shows, to the character) and the Python blocks."""

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


def _blocks(section: str) -> list[tuple[str, str]]:
    """The fenced blocks ``(language, text)`` of the README section headed ``section``."""
    start = README.index(f"## {section}\n")
    end = README.find("\n## ", start + 1)
    body = README[start:end if end > 0 else None]
    return re.findall(r"```(\w*)\n(.*?)```", body, flags=re.S)


def _pneu(cmd: str, cwd: Path) -> subprocess.CompletedProcess:
    args = shlex.split(cmd)
    assert args[0] == "pneu"
    return subprocess.run([sys.executable, "-m", "pneu.cli", *args[1:]], cwd=cwd, capture_output=True, text=True, check=False)


def test_walk_through_gives_the_output_the_readme_shows(tmp_path, capsys):
    blocks = _blocks("Your own actuator, from files")
    langs = [b[0] for b in blocks]
    assert langs == ["sh", "text", "toml", "sh", "text", "python"], langs
    (tmp_path / "my_test.toml").write_text(blocks[2][1])
    for cmd_block, out_block in [(blocks[0], blocks[1]), (blocks[3], blocks[4])]:
        r = _pneu(cmd_block[1].strip(), tmp_path)
        assert r.returncode == 0, r.stderr
        assert r.stdout == out_block[1], f"README shows\n{out_block[1]}\nthe command prints\n{r.stdout}"
    cwd = os.getcwd()
    os.chdir(tmp_path)
    capsys.readouterr()
    try:
        exec(compile(blocks[5][1], "README walk-through", "exec"), {})
    finally:
        os.chdir(cwd)
    printed = capsys.readouterr().out.splitlines()
    # the measured stiffnesses of the run, within 10 % of 2e4, 5e4, 1e5 N/m
    kclm = [float(x) for x in printed[0].strip("[]").split(",")]
    assert all(abs(k - want) < 0.1 * want for k, want in zip(kclm, [2e4, 5e4, 1e5])), kclm
    # the comment's figure: (5e5 - 101325) Pa on the single-rod cylinder's 19.63 cm² bore
    assert float(printed[1]) == pytest.approx((5e5 - 101_325.0) * np.pi / 4 * 0.05**2, rel=1e-9)
    assert f"{round(float(printed[1]))} N" in blocks[5][1]
    assert (tmp_path / "my_cylinder_5bar.toml").exists()


def test_python_quick_start_runs(tmp_path, capsys):
    py = [b for lang, b in _blocks("Quick start") if lang == "python"]
    assert len(py) == 1
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        exec(compile(py[0], "README quick start", "exec"), {})
    finally:
        os.chdir(cwd)
    assert (tmp_path / "test2.mcap").stat().st_size > 100_000
    printed = capsys.readouterr().out.splitlines()
    assert len(printed) == 3, printed
    # 1 mm toward +y at equal pressures: P vents at full flow (0 V), N fills (10 V), and z3 is
    # the whole force the law asks for, Kcl*1 mm = 1000 N; no fault
    up, un, z3, fault = printed[0].split()
    assert (float(up), float(un), float(fault)) == (0.0, 10.0, 0.0)
    assert float(z3) == pytest.approx(1e6 * 1e-3, rel=1e-9)
    assert printed[1].startswith("<SimResult 'abry16_test2': 7500 samples, t = 0 .. 14.998 s;")
    # eq. (43) minimal Bcl: C1 = C2 = Bcl/(2M), wn = sqrt(Kcl/M), zeta = sqrt(1 - M/Kcl)
    c1, c2, wn, zeta = (float(x) for x in printed[2].split())
    bcl = 2 * (125.0 * (5e5 - 125.0)) ** 0.5
    assert (c1, c2) == (pytest.approx(bcl / 250.0, rel=1e-12), pytest.approx(bcl / 250.0, rel=1e-12))
    assert wn == pytest.approx((5e5 / 125.0) ** 0.5, rel=1e-12)
    assert zeta == pytest.approx((1 - 125.0 / 5e5) ** 0.5, rel=1e-12)


def test_design_map_section_gives_the_output_the_readme_shows(tmp_path, capsys):
    import matplotlib
    blocks = _blocks("What your actuator can hold: the design map")
    assert [b[0] for b in blocks] == ["sh", "text", "python"]
    r = _pneu(blocks[0][1].strip(), tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout == blocks[1][1], f"README shows\n{blocks[1][1]}\nthe command prints\n{r.stdout}"
    assert (tmp_path / "pneu-design" / "design_abry16_realistic.png").exists()
    cwd = os.getcwd()
    os.chdir(tmp_path)
    capsys.readouterr()
    try:
        exec(compile(blocks[2][1], "README design map", "exec"), {})
    finally:
        os.chdir(cwd)
    lo, hi, sim = (float(x) for x in capsys.readouterr().out.splitlines()[0].split())
    # the figures the section quotes: bracket 1.24e6-1.47e6, limit cycle from 1.73e6 N/m
    assert (round(lo, -4), round(hi, -4), round(sim, -4)) == (1.24e6, 1.47e6, 1.73e6)
    for figure in ("1.24e6-1.47e6", "1.73e6", "1.41e6"):
        assert figure in README


def test_sizing_section_gives_the_output_the_readme_shows(tmp_path, capsys):
    blocks = _blocks("Sizing from a specification")
    assert [b[0] for b in blocks] == ["sh", "text", "python"]
    r = _pneu(blocks[0][1].strip(), tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout == blocks[1][1], f"README shows\n{blocks[1][1]}\nthe command prints\n{r.stdout}"
    exec(compile(blocks[2][1], "README sizing", "exec"), {})
    meeting = capsys.readouterr().out
    assert "(100, 'proportional 1/8 HF class (MPYE-5-1/8-HF, [Abry16])')" in meeting
    assert "2 of 50 cylinder-valve pairs meet" in blocks[1][1]
    # the longest-tube paragraph's figures: the 100 mm bore with MPYE-class valves, 6 mm tubing
    import pneu

    def longest(hi: float) -> float:
        r = pneu.size(mass_kg=125, max_force_n=1500, force_step_n=500, kcl_n_per_m=(1e5, hi), supply_pa=7e5,
                      tube_bore_m=6e-3)
        (c,) = [c for c in r.meeting if c["bore_m"] == 0.1 and "HF" in c["valve"]]
        return c["longest_tube_m"]

    assert f"keeps it up to {longest(1.5e6):.2f} m of tube" in README
    assert f"up to 2e5 N/m, up to {longest(2e5):.2f} m" in README


def test_spring_reach_section_gives_the_output_the_readme_shows(tmp_path):
    blocks = _blocks("The spring's reach ([Zheng16])")
    assert [b[0] for b in blocks] == ["sh", "text"]
    r = _pneu(blocks[0][1].strip(), tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout == blocks[1][1], f"README shows\n{blocks[1][1]}\nthe command prints\n{r.stdout}"


def test_identification_section_gives_the_output_the_readme_shows(tmp_path, capsys):
    import scipy
    import matplotlib
    blocks = _blocks("Identifying your actuator from its logs")
    assert [b[0] for b in blocks] == ["toml", "sh", "text", "python", "text"]
    (tmp_path / "real.toml").write_text(blocks[0][1])
    printed = ""
    for cmd in blocks[1][1].strip().splitlines():
        r = _pneu(cmd, tmp_path)
        assert r.returncode == 0, r.stderr
        printed += r.stdout
    assert printed == blocks[2][1], f"README shows\n{blocks[2][1]}\nthe commands print\n{printed}"
    for f in ("fitted.toml", "report.md", "report.json", "replay.png"):
        assert (tmp_path / "fitted" / f).exists()
    cwd = os.getcwd()
    os.chdir(tmp_path)
    capsys.readouterr()
    try:
        exec(compile(blocks[3][1], "README identification", "exec"), {})
    finally:
        os.chdir(cwd)
    assert capsys.readouterr().out == blocks[4][1]


def test_results_tables_are_what_pneu_reproduce_prints(tmp_path):
    # the README shows the main job's output: the tables, character for character
    blocks = _blocks("The papers' results beside ours")
    assert [b[0] for b in blocks] == ["text"]
    r = _pneu(f"pneu reproduce --no-plots --out {tmp_path / 'out'}", tmp_path)
    assert r.returncode == 0, r.stderr
    tables = r.stdout[: r.stdout.rindex("\nwrote ")]
    assert tables == blocks[0][1].rstrip("\n") + "\n", "README tables differ from `pneu reproduce`; paste its output"
    # the size of the logs the README states, against what this run wrote: within 10 %
    written = sum(f.stat().st_size for f in (tmp_path / "out" / "mcap").iterdir()) / 1e6
    pairs = re.findall(r"MCAP logs \((\d+) MB|writes (\d+) MB of logs", README)
    stated = [float(a or b) for a, b in pairs]
    assert len(stated) == 2, stated
    for mb in stated:
        assert abs(mb / written - 1) <= 0.10, f"the README states {mb} MB of logs; pneu reproduce wrote {written:.1f} MB"


def test_quick_start_tune_block_is_what_pneu_tune_prints(tmp_path):
    text = [b for lang, b in _blocks("Quick start") if lang == "text"]
    assert len(text) == 1
    cmd, *shown = text[0].splitlines()
    assert cmd.startswith("$ pneu tune ")
    r = _pneu(cmd[2:], tmp_path)
    assert r.returncode == 0 and r.stdout.splitlines() == shown


# every README section with examples, and the test that runs them (the Rust quick start is a
# doctest of pneu-core: crates/pneu-core/src/lib.rs, ReadmeDoctests; Set-up is what .ci/run
# and scripts/test run; Layout is a listing)
def test_python_controller_example_runs(capsys):
    py = [b for lang, b in _blocks("Your own controller in the loop") if lang == "python"]
    assert len(py) == 1
    exec(compile(py[0], "README controller", "exec"), {})
    err, warnings = capsys.readouterr().out.strip().split(" ", 1)
    # the PID's last tracking error: inside its 1.6 mm peak on the 5 mm sine (RMS 0.99 mm),
    # with 0.4 mm to spare, and a run with no warning
    assert abs(float(err)) < 2e-3 and warnings == "[]"


def test_linearised_loop_example_runs(capsys):
    pytest.importorskip("control")
    py = [b for lang, b in _blocks("The linearised loop in your toolchain") if lang == "python"]
    assert len(py) == 1
    scope: dict = {}
    exec(compile(py[0], "README linear", "exec"), scope)
    gm, dm = (float(x) for x in capsys.readouterr().out.split())
    # the figures the text quotes
    assert (gm, dm) == (1.33, 0.42)
    assert np.abs(scope["closed"].poles()).max() < 1.0


def test_fmu_example_runs(capsys, tmp_path, monkeypatch):
    pytest.importorskip("fmpy")
    monkeypatch.chdir(tmp_path)
    py = [b for lang, b in _blocks("Your bench in another simulator: FMUs") if lang == "python"]
    assert len(py) == 1
    exec(compile(py[0], "README fmu", "exec"), {})
    # the comment in the block says what it prints
    assert capsys.readouterr().out.split() == ["True"]
    assert (tmp_path / "bench.fmu").is_file() and (tmp_path / "controller.fmu").is_file()


def test_commissioning_path_runs_every_step(tmp_path):
    pytest.importorskip("control")
    blocks = _blocks("Commissioning your cylinder: the whole path")
    assert [b[0] for b in blocks] == ["sh"]
    cmds = [c for c in blocks[0][1].strip().splitlines()]
    assert [c.split()[1] for c in cmds] == ["bench", "tune", "design", "run"]
    # the scenario of the walk-through above
    (tmp_path / "my_test.toml").write_text(_blocks("Your own actuator, from files")[2][1])
    rcs = []
    for c in cmds:
        r = _pneu(c, tmp_path)
        rcs.append(r.returncode)
        assert r.returncode in (0, 1), (c, r.stderr)
    text = (tmp_path / "my12kg.toml").read_text()
    assert "verified by a 12 s run" in text and 'default_kpneu = "follows_position"' in text
    assert (tmp_path / "my12kg-design" / "bode_my12kg.png").exists()
    assert (tmp_path / "my12kg-run" / "report.json").exists()
    assert rcs[0] == 0 and rcs[2] == 0 and rcs[3] == 0


COVERED = {
    "Set-up": "CI",
    "The papers' results beside ours": test_results_tables_are_what_pneu_reproduce_prints,
    "Your own actuator, from files": test_walk_through_gives_the_output_the_readme_shows,
    "What your actuator can hold: the design map": test_design_map_section_gives_the_output_the_readme_shows,
    "Commissioning your cylinder: the whole path": test_commissioning_path_runs_every_step,
    "Sizing from a specification": test_sizing_section_gives_the_output_the_readme_shows,
    "The spring's reach ([Zheng16])": test_spring_reach_section_gives_the_output_the_readme_shows,
    "Identifying your actuator from its logs": test_identification_section_gives_the_output_the_readme_shows,
    "The linearised loop in your toolchain": test_linearised_loop_example_runs,
    "Your bench in another simulator: FMUs": test_fmu_example_runs,
    "Your own controller in the loop": test_python_controller_example_runs,
    "Quick start": test_python_quick_start_runs,
    "Layout": "listing",
}


def test_every_readme_example_is_run_by_a_test():
    sections = re.findall(r"^## (.+)$", README, flags=re.M)
    with_blocks = {s for s in sections if _blocks(s)}
    assert with_blocks == set(COVERED), with_blocks ^ set(COVERED)
    # the Rust block is the doctest's, the set-up commands are .ci/run's
    assert [lang for lang, _ in _blocks("Quick start")] == ["rust", "python", "text"]
    setup = [b.strip() for _, b in _blocks("Set-up")]
    ci = (Path(__file__).resolve().parents[1] / ".ci" / "run").read_text()
    assert setup[1] == "./scripts/test" and "./scripts/test" in ci


# a wall-clock time in prose: "takes 1.7 s", "about 3 min 50 s", "about 26 minutes" (times in
# ms are the physics: a fill takes about 30 ms)
WALL_TIME = re.compile(r"\b(?:takes?|took|about)\s+\d+(?:\.\d+)?\s?(?:s|min|minutes|seconds)\b")


def test_every_wall_time_the_readme_and_docs_state_has_its_machine_and_date():
    # issue 31: times were stated without the conditions they were measured under; each
    # paragraph that states one now says when and on what it was measured (or points at
    # BENCHMARKS.md, which does)
    root = Path(__file__).resolve().parents[1]
    undated = []
    for f in [root / "README.md", *sorted((root / "docs").rglob("*.md"))]:
        text = re.sub(r"```.*?```", "", f.read_text(), flags=re.S)
        for para in re.split(r"\n\s*\n", text):
            dated = (re.search(r"(?i)measured", para) and re.search(r"20\d\d-\d\d-\d\d", para)) or "BENCHMARKS.md" in para
            if WALL_TIME.search(para) and not dated:
                undated.append(f"{f.name}: {WALL_TIME.search(para).group(0)!r} in {para[:80]!r}")
    assert undated == [], "\n".join(undated)
