"""The documentation's examples run as written: every ``pycon`` block of docs/*.md is a
doctest (its output compared, ``...`` an ellipsis), every ``console`` block's ``$ pneu ...``
commands run in an empty folder, in page order, their output compared (a line ``...`` stands
for any lines) and their exit code checked (0, or the ``[exit N]`` a block ends with).
``python`` blocks run and assert their results; ``toml`` and ``json`` blocks are loaded by
the reader they document and checked against what pneu itself writes. ``sh`` blocks are
install commands, which CI itself runs: only those listed here may appear. The site builds
with ``mkdocs build --strict`` in scripts/test."""

import doctest
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

import pneu

DOCS = Path(__file__).resolve().parents[1] / "docs"
PAGES = sorted(p for p in DOCS.rglob("*.md"))

# the install commands the docs show, each run by scripts/test (the pip install of the package
# with its extras, the no_std build of pneu-core)
INSTALL = {
    "pip install '.[plot]'",
    "cargo build -p pneu-core --no-default-features --release --target thumbv7em-none-eabihf",
}


def _blocks(page: Path, lang: str) -> list[str]:
    return re.findall(rf"^```{lang}\n(.*?)^```", page.read_text(), flags=re.S | re.M)


def _id(page: Path) -> str:
    return str(page.relative_to(DOCS))


@pytest.mark.parametrize("page", [p for p in PAGES if _blocks(p, "pycon")], ids=_id)
def test_pycon_examples(page, tmp_path, monkeypatch):
    import control
    import pandas
    monkeypatch.chdir(tmp_path)
    text = "\n".join(_blocks(page, "pycon"))
    test = doctest.DocTestParser().get_doctest(text, {}, page.name, str(page), 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    out: list[str] = []
    runner.run(test, out=out.append)
    assert runner.failures == 0, "".join(out)
    assert runner.tries > 0


def _fnmatch_lines(want: list[str], got: list[str]) -> bool:
    if not want:
        return not got
    if want[0] == "...":
        return any(_fnmatch_lines(want[1:], got[i:]) for i in range(len(got) + 1))
    return bool(got) and got[0] == want[0] and _fnmatch_lines(want[1:], got[1:])


# the processor-in-the-loop example needs QEMU and the firmware's pil image, which the CI's
# firmware/run builds before pytest (tests/test_pil.py fails the CI without them)
PIL_ELF = DOCS.parent / "firmware/target/thumbv7em-none-eabihf/release/pil"
PIL_READY = PIL_ELF.is_file() and __import__("shutil").which("qemu-system-arm") is not None


@pytest.mark.parametrize("page", [p for p in PAGES if _blocks(p, "console")], ids=_id)
def test_console_examples(page, tmp_path):
    for block in _blocks(page, "console"):
        if "--pil" in block and not PIL_READY:
            if os.environ.get("CI"):
                pytest.fail(f"{page.name}: the CI builds {PIL_ELF} before pytest")
            continue
        lines = block.splitlines()
        assert lines[0].startswith("$ "), block
        cmds: list[tuple[str, list[str]]] = []
        for ln in lines:
            if ln.startswith("$ "):
                cmds.append((ln[2:], []))
            else:
                cmds[-1][1].append(ln)
        for cmd, want in cmds:
            args = shlex.split(cmd)
            assert args[0] == "pneu", cmd
            code = 0
            if want and re.fullmatch(r"\[exit \d+\]", want[-1]):
                code = int(want.pop()[6:-1])
            r = subprocess.run([sys.executable, "-m", "pneu.cli", *args[1:]], cwd=tmp_path, capture_output=True,
                               text=True, check=False,
                               env={**os.environ, "COLUMNS": "80", "PNEU_PIL_ELF": os.fspath(PIL_ELF)})
            got = (r.stdout + r.stderr).splitlines()
            assert _fnmatch_lines(want, got), f"{page.name}: `{cmd}` shows\n" + "\n".join(want) + "\nprints\n" + "\n".join(got)
            assert r.returncode == code, f"{page.name}: `{cmd}` exits {r.returncode}, the page implies {code}"


def test_python_blocks_run(monkeypatch, tmp_path):
    """``python`` blocks run as scripts. The one that starts a SLURM cluster runs on a stand-in
    for dask-jobqueue's ``SLURMCluster``: a local cluster of two workers, the rest unchanged."""
    import types

    import distributed

    class SLURMCluster(distributed.LocalCluster):  # type: ignore[misc]
        def __init__(self, **_kw: object) -> None:
            super().__init__(n_workers=0, threads_per_worker=1, dashboard_address=":0")

        def scale(self, n: int = 0, **_kw: object) -> None:
            super().scale(min(n, 2))

    monkeypatch.setitem(sys.modules, "dask_jobqueue", types.SimpleNamespace(SLURMCluster=SLURMCluster))
    monkeypatch.chdir(tmp_path)
    blocks = [(p, b) for p in PAGES for b in _blocks(p, "python")]
    assert blocks
    assert [p.name for p, _ in blocks] == ["scale.md"]
    for page, block in blocks:
        exec(compile(block, str(page), "exec"), {"__name__": "__main__"})
    # the SLURM example's table: 200 finished runs, the masses drawn from N(125, 12.5): their
    # mean within 4 standard errors (12.5/sqrt(200) = 0.88 kg) of 125 kg
    import pandas

    df = pandas.read_parquet(tmp_path / "mass_study.parquet")
    assert len(df) == 200 and df["error"].isna().all()
    assert abs(df["bench.cylinder.moving_mass_kg"].mean() - 125.0) < 4 * 12.5 / 200**0.5
    assert (df["max_abs_dkcl_pct"] < 10.0).all()


def test_toml_blocks_load_with_the_reader_they_document(tmp_path):
    """The benches on the file-formats and datasheet pages load as benches and mean what their
    comments say; the study file on the scale page is, to the character, what ``--write-example`` writes, and
    loads as a study."""
    from pneu import studies

    (bench_block,) = _blocks(DOCS / "files.md", "toml")
    b = pneu.Bench.from_toml(bench_block, str(tmp_path / "my_bench.toml"))
    base = pneu.Bench.load("abry16_realistic")
    assert b.name == "my_bench" and b.supply.pressure_pa == 6e5
    # everything it does not set comes from the bench it extends
    assert b.cylinder.moving_mass_kg == base.cylinder.moving_mass_kg and b.valves.kind == base.valves.kind
    b.check()
    # the datasheet page's bench: its valve is the rating it states, through the ISO 6358 law
    (sheet_block,) = _blocks(DOCS / "model" / "valves.md", "toml")
    v = pneu.Bench.from_toml(sheet_block, str(tmp_path / "my_valve.toml"))
    assert v.valves.kind == "servovalves" and v.valves.datasheet.sonic_conductance_m3_s_pa == 1.2e-8
    assert v.valves.datasheet.critical_ratio == 0.35 and "supply_area_m2" not in v.to_toml()
    v.check()
    # the tubes page's bench: 2 m of 6 mm bore each side, cut into 5 segments for 100 Hz spools
    (tube_block,) = _blocks(DOCS / "model" / "tubes.md", "toml")
    tb = pneu.Bench.from_toml(tube_block, str(tmp_path / "my_tubes.toml"))
    assert tb.tubes.length_m == 2.0 and tb.tubes.fittings_loss_coefficient == 1.0
    assert tb.check()["tubes"]["segments"] == 5
    # the supply page's bench: the regulator's set pressure is the supply's, and it sags under flow
    (reg_block,) = _blocks(DOCS / "model" / "supply.md", "toml")
    rb = pneu.Bench.from_toml(reg_block, str(tmp_path / "my_supply.toml"))
    assert rb.supply.regulator.droop_pa == 1e5 and rb.supply.regulator.rated_flow_l_min == 1400.0
    reg = rb.check()["regulator"]
    assert reg["set_pressure_pa"] == 7e5 and 5e5 < reg["pressure_at_full_draw_pa"] < 7e5
    (study_block,) = _blocks(DOCS / "scale.md", "toml")
    assert study_block == studies.EXAMPLE
    (tmp_path / "study.toml").write_text(study_block)
    st = studies.load(tmp_path / "study.toml")
    assert (st["bench"], st["scenario"], st["n"], st["seed"]) == ("abry16_realistic", "abry16_test1", 500, 1)
    assert list(st["vary"]) == ["bench.cylinder.moving_mass_kg", "bench.friction.coulomb_n", "kcl_n_per_m"]


def _keys_within(doc: object, real: object, at: str = "") -> None:
    """Every key the documented JSON shows exists at the same place in ``real``, with a value of
    the same JSON type; ``"..."`` (as a key or a value) stands for anything."""
    if doc == "...":
        return
    if isinstance(doc, dict):
        assert isinstance(real, dict), f"{at}: documented an object, pneu writes {type(real).__name__}"
        for k, v in doc.items():
            if k != "...":
                assert k in real, f"{at}: the docs show {k!r}, pneu writes {sorted(real)}"
                _keys_within(v, real[k], f"{at}.{k}")
    elif isinstance(doc, list):
        assert isinstance(real, list) and real, f"{at}: documented a list"
        for v in doc:
            _keys_within(v, real[0], f"{at}[0]")
    elif doc is None:
        assert real is None, f"{at}: documented null, pneu writes {real!r}"
    else:
        assert type(doc) is type(real) or {type(doc), type(real)} <= {int, float}, f"{at}: {doc!r} against {real!r}"


def test_json_blocks_are_what_pneu_writes(tmp_path):
    """The ``summary.json`` on the file-formats page parses, and its layout is that of the file
    ``pneu reproduce`` writes."""
    import json

    (block,) = _blocks(DOCS / "files.md", "json")
    doc = json.loads(block)
    r = subprocess.run([sys.executable, "-m", "pneu.cli", "reproduce", "--only", "abry16_test2", "--no-plots",
                        "--out", str(tmp_path)], capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    real = json.loads((tmp_path / "summary.json").read_text())
    assert doc["format"] == real["format"] and set(doc) == set(real)
    _keys_within(doc, real)


def test_sh_blocks_are_the_install_commands_ci_runs():
    shown = {ln.strip() for p in PAGES for b in _blocks(p, "sh") for ln in b.splitlines() if ln.strip()}
    assert shown <= INSTALL, shown - INSTALL
    script = (Path(__file__).resolve().parents[1] / "scripts" / "test").read_text()
    assert 'pip install -q ".[dev]"' in script and "cargo build -p pneu-core --no-default-features --release" in script


def test_every_page_is_in_the_site_navigation():
    nav = (DOCS.parent / "mkdocs.yml").read_text()
    for p in PAGES:
        assert str(p.relative_to(DOCS)) in nav, p


def test_friction_page_table_is_what_its_script_prints(capsys):
    """The Table III sensitivity table of the friction page, to the character, is the output of
    the script the page names (ten runs of test 1, about 1 s)."""
    import importlib.util

    path = Path(__file__).resolve().parents[1] / "benches" / "python" / "stiction_sensitivity.py"
    spec = importlib.util.spec_from_file_location("stiction_sensitivity", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.main()
    printed = capsys.readouterr().out
    assert printed in (DOCS / "model" / "friction.md").read_text(), printed
