"""Issue 19, R11-R12: every file pneu writes is replaced atomically, an output path that cannot
be written ends in a one-line error with exit code 2 and leaves no temporary file behind, and
temporary files of killed writers are cleaned up by the next write to the same path."""

import os
import resource
import subprocess
import sys

import pytest

import pneu
from pneu import _pneu


def _cli(*args, cwd, limit_bytes=None):
    def cap():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))

    return subprocess.run([sys.executable, "-m", "pneu.cli", *args], cwd=cwd, capture_output=True, text=True,
                          check=False, preexec_fn=cap if limit_bytes else None)


def _tmp_files(d):
    return [p.name for p in d.iterdir() if ".pneu-tmp." in p.name or p.name.endswith(".tmp")]


@pytest.mark.parametrize("cmd", [
    ("table", "convert", "src.csv", "out.csv"),
    ("bench", "export", "abry16_realistic", "out.csv"),
    ("table", "default", "out.csv"),
])
def test_writers_leave_the_old_file_whole_when_the_write_fails(tmp_path, cmd):
    # R11: under `ulimit -f 4` the old file used to be left truncated at 4096 B; 512 B
    # stops even the bench TOML (about 2 kB)
    (tmp_path / "src.csv").write_text(pneu.FlowTable.default().to_csv())
    old = "x" * 10_000
    (tmp_path / "out.csv").write_text(old)
    r = _cli(*cmd, cwd=tmp_path, limit_bytes=512)
    assert r.returncode != 0
    assert (tmp_path / "out.csv").read_text() == old
    assert _tmp_files(tmp_path) == []
    # and without the limit the same command succeeds and says what it wrote
    r = _cli(*cmd, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "wrote out.csv" in r.stdout
    assert (tmp_path / "out.csv").read_text() != old


def test_output_path_errors_are_one_line_rc_2_and_leave_nothing(tmp_path):
    (tmp_path / "adir").mkdir()
    (tmp_path / "afile").write_text("x")
    for args in [("run", "abry16_test2", "--csv", "adir"),        # R12: a directory as the CSV
                 ("run", "abry16_test2", "--mcap", "afile/x.mcap"),  # a file as its folder
                 ("run", "abry16_test2", "--out", "afile"),       # a file as the output folder
                 ("design", "--out", "afile"),
                 ("reproduce", "--only", "abry16_test3", "--out", "afile"),
                 ("scenario", "export", "abry16_test1", "adir")]:
        r = _cli(*args, cwd=tmp_path)
        assert r.returncode == 2, (args, r.stderr)
        assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, (args, r.stderr)
        assert _tmp_files(tmp_path) == [], args
    # the error names the path
    r = _cli("run", "abry16_test2", "--csv", "adir", cwd=tmp_path)
    assert "adir" in r.stderr
    # a missing folder is not an error: it is made (as `--out` folders are)
    r = _cli("bench", "export", "abry16_realistic", "new/deeper/b.toml", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert pneu.Bench.load(str(tmp_path / "new/deeper/b.toml")).to_toml() == pneu.Bench.load("abry16_realistic").to_toml()


def test_stale_temporary_files_of_killed_writers_are_removed(tmp_path):
    # a writer killed mid-write left .NAME.pneu-tmp.PID; PID 2**22 + 1 is beyond Linux's pid_max
    stale = tmp_path / f".x.toml.pneu-tmp.{2**22 + 1}"
    stale.write_text("partial")
    other = tmp_path / f".y.toml.pneu-tmp.{2**22 + 1}"
    other.write_text("partial")
    mine = tmp_path / f".x.toml.pneu-tmp.{os.getpid()}x"  # not a pid: left alone
    mine.write_text("keep")
    _pneu.write_text(tmp_path / "x.toml", "name = 1\n")
    assert (tmp_path / "x.toml").read_text() == "name = 1\n"
    assert not stale.exists()
    assert other.exists()  # another target's temporary is not this write's business
    assert mine.exists()



STUDY = """bench = "abry16_realistic"
scenario = "abry16_test2"
n = 2
seed = 1

[vary."bench.supply.pressure_pa"]
distribution = "uniform"
low = 6.5e5
high = 7e5
"""


def test_a_study_writes_atomically_and_checks_its_output_before_running(tmp_path):
    # issue 35: pneu study wrote Parquet and CSV straight to the final name (a file-size limit
    # left a half file where the good one was), and refused --out DIR only after every run
    (tmp_path / "s.toml").write_text(STUDY)
    (tmp_path / "dir").mkdir()
    r = _cli("study", "s.toml", "--out", "dir", "--executor", "serial", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.strip() == "pneu study: dir is a folder: give the file to write"
    assert "runs" not in r.stdout, "refused before the runs"
    old = "x" * 10_000
    (tmp_path / "out.csv").write_text(old)
    r = _cli("study", "s.toml", "--out", "out.csv", "--executor", "serial", cwd=tmp_path, limit_bytes=64)
    assert r.returncode != 0
    assert (tmp_path / "out.csv").read_text() == old
    assert _tmp_files(tmp_path) == []
    r = _cli("study", "s.toml", "--out", "out.csv", "--executor", "serial", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "out.csv").read_text().startswith("bench.supply.pressure_pa")


def test_write_atomic_keeps_the_old_file_when_the_writer_fails(tmp_path):
    from pneu.files import write_atomic

    target = tmp_path / "f.png"
    target.write_bytes(b"good")

    def half(tmp):
        with open(tmp, "wb") as f:
            f.write(b"half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        write_atomic(target, half)
    assert target.read_bytes() == b"good" and _tmp_files(tmp_path) == []
    def new(tmp):
        with open(tmp, "wb") as f:
            f.write(b"new")

    write_atomic(target, new)
    assert target.read_bytes() == b"new"
    with pytest.raises(ValueError, match="is a folder"):
        write_atomic(tmp_path, lambda tmp: None)
