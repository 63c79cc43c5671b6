"""pneu.study: sampled parameter studies, the same table on every executor (Dask included)."""

from __future__ import annotations

import math

import numpy as np
import re

import pytest

import pneu
from pneu import studies

import pandas as pd

BENCH, SCENARIO = "abry16_realistic", "abry16_test1"
#: the study the executors are compared on: the moving mass and the Coulomb friction (the two
#: parameters a user knows least) around the bench's values, two closed-loop stiffnesses
VARY = {
    "bench.cylinder.moving_mass_kg": studies.normal(125.0, 12.5),
    "bench.friction.coulomb_n": studies.uniform(20.0, 60.0),
    "kcl_n_per_m": [1e5, 1e6],
}


def test_samples_are_seeded_and_factorial():
    keys, rows = studies.samples(VARY, n=50, seed=3)
    assert keys == list(VARY)
    assert rows.shape == (100, 3)
    # the grid: 50 draws at each Kcl, in the order given
    assert (rows[:50, 2] == 1e5).all() and (rows[50:, 2] == 1e6).all()
    again = studies.samples(VARY, n=50, seed=3)[1]
    assert np.array_equal(rows, again)
    assert not np.array_equal(rows, studies.samples(VARY, n=50, seed=4)[1])
    # the draws follow their distributions: 100 uniform draws on [20, 60) stay inside it
    assert rows[:, 1].min() >= 20.0 and rows[:, 1].max() < 60.0
    lu = studies.samples({"kcl_n_per_m": studies.loguniform(1e4, 1e6)}, n=1000, seed=0)[1][:, 0]
    assert lu.min() >= 1e4 and lu.max() < 1e6
    # log-uniform: half the draws below the geometric mean 1e5 (1000 draws: +-5 % is 3 sigma)
    assert abs(np.mean(lu < 1e5) - 0.5) < 0.05


@pytest.mark.parametrize(
    "vary, n, message",
    [
        ({"bench.cylinder.bore_m": [0.1]}, None, "has no field 'bore_m'; it has through_rod"),
        ({"bench.cylinder.moving_mass_kg": studies.normal(1, 1)}, None, "n: give the number of samples"),
        ({"cylinder.moving_mass_kg": [1.0]}, None, "start with 'bench.' or 'scenario.'"),
        ({"bench.friction.kind": [1.0]}, None, "is 'stribeck', not a number"),
        ({"bench.cylinder.moving_mass_kg": [100.0]}, 10, "grids alone runs every combination"),
        ({"bcl_n_s_per_m": [1e3]}, None, "vary both"),
        ({}, None, "at least one parameter"),
        # issue 35: sizes, seeds and overflowing draws are refused before any allocation
        ({"bench.cylinder.moving_mass_kg": studies.normal(100, 1)}, 10**9, r"a study of n = 1000000000 = 1000000000 runs; at most 1000000"),
        ({f"bench.cylinder.{k}": list(np.linspace(1, 2, 2000)) for k in ("moving_mass_kg", "stroke_m", "dead_length_p_m")},
         None, r"2000 x 2000 x 2000 = 8000000000 runs; at most 1000000"),
        ({"bench.cylinder.moving_mass_kg": studies.normal(0.0, 1e308)}, 1000, "its draws overflow to infinity"),
    ],
)
def test_bad_studies_are_refused_before_running(vary, n, message):
    with pytest.raises(ValueError, match=message):
        pneu.study(BENCH, SCENARIO, vary, n, executor="serial")


@pytest.mark.parametrize("bad, message", [
    (lambda: studies.normal(1.0, -1.0), "std = -1.0 must be >= 0"),
    (lambda: studies.uniform(2.0, 1.0), "low = 2.0 must be below high = 1.0"),
    (lambda: studies.loguniform(0.0, 1.0), "needs 0 < low < high"),
    (lambda: studies.variation({"distribution": "gamma"}), "choose one of normal, uniform, loguniform"),
    (lambda: studies.variation({"distribution": "normal", "mean": 1.0}), "takes mean, std"),
    (lambda: studies.grid([1.0, math.nan]), "must be a finite number"),
    (lambda: studies.uniform(-1.7e308, 1.7e308), "overflows; give a narrower range"),
])
def test_bad_variations_name_the_bound(bad, message):
    with pytest.raises(ValueError, match=message):
        bad()


@pytest.mark.parametrize("seed", [-1, "abc", 1.5, True])
def test_a_bad_seed_is_refused_by_name(seed):
    with pytest.raises(ValueError, match=r"seed = .* must be a whole number >= 0"):
        pneu.study(BENCH, SCENARIO, {"bench.cylinder.moving_mass_kg": studies.normal(100, 1)}, 2, seed=seed,
                   executor="serial")


def test_a_study_file_that_never_ends_is_refused(tmp_path):
    import os

    link = tmp_path / "zero.toml"
    os.symlink("/dev/zero", link)
    with pytest.raises(ValueError, match="more than 1048576 characters"):
        studies.load(link)


def test_a_study_stream_that_never_ends_or_is_not_text_is_refused():
    # issue 35: the bound held for paths only; a stream was read whole. Bytes that are not
    # UTF-8 raised a bare UnicodeDecodeError.
    import io

    class Endless(io.RawIOBase):
        def readable(self):
            return True

        def readinto(self, b):
            b[:] = b"#" * len(b)
            return len(b)

    with pytest.raises(ValueError, match="more than 1048576 characters"):
        studies.load(io.BufferedReader(Endless()))
    with pytest.raises(ValueError, match=r"not UTF-8 text \(byte 2\)"):
        studies.load(io.BytesIO(b"# \xff"))
    with pytest.raises(ValueError, match="more than"):
        pneu.Bench.load(io.BufferedReader(Endless()))


@pytest.mark.parametrize("field,message", [
    ('bench = 0', "bench = 0 must be a bench name or file"),
    ('scenario = [1]', "scenario = [1] must be a scenario name or file"),
    ('n = 1.5', "n = 1.5 must be a whole number"),
    ('seed = "abc"', "seed = 'abc' must be a whole number"),
    ('allow_infeasible = 1', "allow_infeasible = 1 must be true or false"),
])
def test_study_file_fields_of_the_wrong_type_are_named(tmp_path, field, message):
    # the study_file fuzz target (Atheris) found `scenario = 0` reaching os.path.join as a
    # TypeError traceback
    key = field.split(" ")[0]
    lines = [ln for ln in STUDY_TOML.splitlines() if not ln.startswith(f"{key} =")]
    f = tmp_path / "s.toml"
    f.write_text(field + "\n" + "\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=re.escape(message)):
        studies.load(f)


@pytest.fixture(scope="module")
def serial():
    return pneu.study(BENCH, SCENARIO, VARY, n=100, seed=11, executor="serial")


def test_serial_study_measures_each_variant(serial):
    assert len(serial) == 200 and serial["error"].isna().all()
    t = serial.attrs["timing"]
    assert t["workers"] == 1 and t["run_s"] <= t["wall_s"]
    # the first row is the run of its variant, one by one through pneu.simulate
    row = serial.iloc[0]
    b = pneu.Bench.load(BENCH)
    b.cylinder.moving_mass_kg = row["bench.cylinder.moving_mass_kg"]
    b.friction.coulomb_n = row["bench.friction.coulomb_n"]
    one = pneu.simulate(SCENARIO, b, kcl_n_per_m=row["kcl_n_per_m"]).report["runs"][0]
    assert one["max_abs_dkcl_pct"] == row["max_abs_dkcl_pct"]
    assert one["supply_air_g"] == row["supply_air_g"]
    assert one["oscillation"]["verdict"] == row["oscillation.verdict"]
    # physics: the integral term holds |dKcl| (53) small at both Kcl for every mass and
    # friction drawn (the realistic bench's test 1 is within 2 %; 5 % leaves room for the tails)
    assert serial["max_abs_dkcl_pct"].max() < 5.0
    # a stiffer loop tracks the position steps better: median RMS error lower at 1e6 N/m
    by_k = serial.groupby("kcl_n_per_m")["tracking_rms_error_mm"].median()
    assert by_k[1e6] < by_k[1e5]


def test_threads_give_the_serial_table(serial):
    df = pneu.study(BENCH, SCENARIO, VARY, n=100, seed=11, executor="threads", workers=2, chunk_size=7)
    pd.testing.assert_frame_equal(df, serial, check_exact=True)


def test_dask_local_cluster_gives_the_serial_table_bit_for_bit(serial):
    import distributed
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster, distributed.Client(cluster) as client:
        df = pneu.study(BENCH, SCENARIO, VARY, n=100, seed=11, executor=client)
    assert df.attrs["timing"]["workers"] == 2
    pd.testing.assert_frame_equal(df, serial, check_exact=True)
    for c in serial.columns:
        if serial[c].dtype == float:
            a, b = serial[c].to_numpy(), df[c].to_numpy()
            assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), c


def test_a_run_that_fails_keeps_its_row():
    # a negative moving mass is refused by the bench: that run's row says why, the others run
    df = pneu.study(BENCH, SCENARIO, {"bench.cylinder.moving_mass_kg": [125.0, -1.0]}, executor="serial")
    assert df["error"].isna().tolist() == [True, False]
    assert "mass_kg = -1 must be >= 1e-6" in df["error"][1]
    assert math.isnan(df["max_abs_dkcl_pct"][1]) and df["max_abs_dkcl_pct"][0] < 2.0


STUDY_TOML = """
bench = "abry16_realistic"
scenario = "abry16_test1"
n = 3
seed = 5

[vary."bench.cylinder.moving_mass_kg"]
distribution = "normal"
mean = 125.0
std = 12.5

[vary."bench.supply.pressure_pa"]
grid = [6e5, 7e5]
"""


def test_cli_writes_the_api_table_to_parquet(tmp_path, capsys):
    import pyarrow
    from pneu.cli import main

    f = tmp_path / "study.toml"
    f.write_text(STUDY_TOML)
    out = tmp_path / "out" / "s.parquet"
    assert main(["study", str(f), "--out", str(out), "--executor", "serial"]) == 0
    printed = capsys.readouterr().out
    assert "6 runs, 0 failed" in printed and f"wrote {out}" in printed
    back = pd.read_parquet(out)
    api = pneu.study(BENCH, SCENARIO, studies.load(f)["vary"], 3, seed=5, executor="serial")
    pd.testing.assert_frame_equal(back, api, check_exact=True)
    assert (back["bench.supply.pressure_pa"].to_numpy() == [6e5] * 3 + [7e5] * 3).all()


def test_study_file_errors_name_the_field(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("samples = 3\n" + STUDY_TOML)
    with pytest.raises(ValueError, match="unknown field 'samples'"):
        studies.load(f)
    f.write_text(STUDY_TOML.replace('distribution = "normal"', 'distribution = "beta"'))
    with pytest.raises(ValueError, match="vary: distribution = 'beta'"):
        studies.load(f)


def test_the_example_study_file_is_the_one_the_docs_show_and_it_loads(tmp_path):
    from pathlib import Path

    page = (Path(__file__).resolve().parents[1] / "docs" / "scale.md").read_text()
    assert "```toml\n" + studies.EXAMPLE + "```" in page
    f = tmp_path / "s.toml"
    f.write_text(studies.EXAMPLE)
    kw = studies.load(f)
    assert kw["n"] == 500 and kw["seed"] == 1 and set(kw["vary"]) == {
        "bench.cylinder.moving_mass_kg", "bench.friction.coulomb_n", "kcl_n_per_m"}
    assert kw["vary"]["kcl_n_per_m"] == studies.Grid((1e5, 1e6))


def test_cli_names_the_extra_when_a_package_is_missing(tmp_path, capsys, monkeypatch):
    import importlib

    from pneu import _optional
    from pneu.cli import main

    real = importlib.import_module

    def no_pyarrow(name, *a, **k):
        if name.split(".")[0] == "pyarrow":
            raise ImportError("no pyarrow here")
        return real(name, *a, **k)

    f = tmp_path / "s.toml"
    f.write_text(STUDY_TOML)
    monkeypatch.setattr(_optional.importlib, "import_module", no_pyarrow)
    assert main(["study", str(f), "--out", str(tmp_path / "s.parquet"), "--executor", "serial"]) == 2
    err = capsys.readouterr().err
    assert "pneu study: pneu study's Parquet output needs pyarrow: pip install 'pneu[study]'" in err
    # checked before any run: nothing was simulated, nothing written
    assert not (tmp_path / "s.parquet").exists()


#: a 2 s scenario for a small cylinder: a 10 mm move at Kcl = 2e4 N/m, then a 30 N load step
SMALL_MOVE = """name = "small_move"
duration_s = 2.0
force = [{ time_s = 0.0, force_n = 0.0 }, { time_s = 1.2, force_n = 30.0 }]
tuning = [{ time_s = 0.0, kcl_n_per_m = 2e4 }]

[position]
kind = "min_jerk"
moves = [{ start_s = 0.2, duration_s = 0.4, to_m = 0.01 }]

[[windows]]
base_s = [0.9, 1.2]
loaded_s = [1.6, 2.0]
transient_s = [1.2, 1.6]
"""


def test_a_study_over_mass_and_friction_never_fails_on_the_plant_step(tmp_path):
    # issue 33: a 25 mm bore, 10 mm rod, 100 mm stroke, 1 kg, 7 bar cylinder from bench new,
    # whose plant_step_s = "auto"; 100 runs with the mass and the Coulomb friction each drawn
    # over 0.3-3x. The friction mode (b + Fs/v_eps)/M grows 3.3x at 0.3 kg, beyond RK4's
    # bound for the 1 kg bench's step, so with that step fixed the light draws are refused.
    b = pneu.Bench.new(bore_m=25e-3, rod_m=10e-3, stroke_m=0.1, mass_kg=1.0, supply_pa=7e5)
    assert b.plant_step_s == "auto"
    h1 = b.check()["plant_step_s"]
    b.save(tmp_path / "auto.toml")
    (tmp_path / "move.toml").write_text(SMALL_MOVE)
    fc = b.friction.coulomb_n
    vary = {"bench.cylinder.moving_mass_kg": studies.uniform(0.3, 3.0),
            "bench.friction.coulomb_n": studies.uniform(0.3 * fc, 3.0 * fc)}
    df = pneu.study(str(tmp_path / "auto.toml"), str(tmp_path / "move.toml"), vary, n=100, seed=1,
                    executor="serial")
    assert len(df) == 100
    assert df["error"].isna().all(), df["error"].dropna().tolist()[:3]
    # the control: the same study with the 1 kg bench's step written in
    b.plant_step_s = h1
    b.save(tmp_path / "fixed.toml")
    fixed = pneu.study(str(tmp_path / "fixed.toml"), str(tmp_path / "move.toml"), vary, n=100, seed=1,
                       executor="serial")
    failed = fixed["error"].dropna()
    assert len(failed) > 10 and all("plant_step_s" in e for e in failed), failed.tolist()[:3]
    light = fixed["bench.cylinder.moving_mass_kg"][fixed["error"].notna()]
    assert light.max() < 1.0  # only the lighter pistons
