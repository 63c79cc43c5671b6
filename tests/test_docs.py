"""The documentation's examples run as written: every ``pycon`` block of docs/*.md is a
doctest (its output compared, ``...`` an ellipsis), every ``console`` block's ``$ pneu ...``
commands run in an empty folder, in page order, their output compared (a line ``...`` stands
for any lines). ``sh`` blocks are install commands, which CI itself runs: only those listed
here may appear. The site builds with ``mkdocs build --strict`` in scripts/test."""

import doctest
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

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


@pytest.mark.parametrize("page", [p for p in PAGES if _blocks(p, "console")], ids=_id)
def test_console_examples(page, tmp_path):
    for block in _blocks(page, "console"):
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
            r = subprocess.run([sys.executable, "-m", "pneu.cli", *args[1:]], cwd=tmp_path, capture_output=True,
                               text=True, check=False, env={**os.environ, "COLUMNS": "80"})
            got = (r.stdout + r.stderr).splitlines()
            assert _fnmatch_lines(want, got), f"{page.name}: `{cmd}` shows\n" + "\n".join(want) + "\nprints\n" + "\n".join(got)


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
    for page, block in blocks:
        exec(compile(block, str(page), "exec"), {"__name__": "__main__"})
    assert (tmp_path / "mass_study.parquet").exists()


def test_sh_blocks_are_the_install_commands_ci_runs():
    shown = {ln.strip() for p in PAGES for b in _blocks(p, "sh") for ln in b.splitlines() if ln.strip()}
    assert shown <= INSTALL, shown - INSTALL
    script = (Path(__file__).resolve().parents[1] / "scripts" / "test").read_text()
    assert 'pip install -q ".[dev]"' in script and "cargo build -p pneu-core --no-default-features --release" in script


def test_every_page_is_in_the_site_navigation():
    nav = (DOCS.parent / "mkdocs.yml").read_text()
    for p in PAGES:
        assert str(p.relative_to(DOCS)) in nav, p
