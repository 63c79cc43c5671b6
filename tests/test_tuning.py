"""Tuning from Python: values of eq. (36)-(50) of [Abry16], errors, and the CLI."""

import math
import subprocess
import sys

import pytest

import pneu


def test_gains_reproduce_kcl_and_bcl():
    t = pneu.Tuning(125.0, 5e5, 2e4)
    # Kcl = M*(C1*C2 + 1), Bcl = M*(C1 + C2): eq. (36), (39), to rounding
    assert 125.0 * (t.c1_per_s * t.c2_per_s + 1.0) == pytest.approx(5e5, rel=1e-12)
    assert 125.0 * (t.c1_per_s + t.c2_per_s) == pytest.approx(2e4, rel=1e-12)
    assert t.natural_frequency_rad_s == pytest.approx(math.sqrt(5e5 / 125.0), rel=1e-12)
    assert t.damping_ratio == pytest.approx(2e4 / (2 * math.sqrt(5e5 * 125.0)), rel=1e-12)


def test_min_damping_is_eq_43():
    assert pneu.min_damping(125.0, 1e5) == pytest.approx(2 * math.sqrt(125.0 * (1e5 - 125.0)), rel=1e-12)
    t = pneu.Tuning(125.0, 1e5)
    assert t.bcl_n_s_per_m == pytest.approx(pneu.min_damping(125.0, 1e5), rel=1e-12)


@pytest.mark.parametrize(
    "args, field",
    [
        ((125.0, 100.0, 1e4), "kcl_n_per_m"),
        ((125.0, 1e5, 6.8e3), "bcl_n_s_per_m"),  # test 3's Bcl is below (43): erratum A6
        ((0.0, 1e5, 1e4), "mass_kg"),
        ((125.0, float("nan"), 1e4), "kcl_n_per_m"),
    ],
)
def test_invalid_tuning_raises_value_error_naming_the_parameter(args, field):
    with pytest.raises(ValueError, match=field):
        pneu.Tuning(*args)


def test_cli_tune_prints_gains_and_exits_2_on_invalid():
    ok = subprocess.run(
        [sys.executable, "-m", "pneu.cli", "tune", "--kcl", "5e5", "--bcl", "min", "--mass", "125"],
        capture_output=True, text=True, check=False,
    )
    assert ok.returncode == 0, ok.stderr
    c1 = float(next(line for line in ok.stdout.splitlines() if line.startswith("C1")).split("=")[1].split()[0])
    assert c1 == pytest.approx(math.sqrt((5e5 - 125.0) / 125.0), rel=1e-5)  # double root at min Bcl
    bad = subprocess.run(
        [sys.executable, "-m", "pneu.cli", "tune", "--kcl", "100", "--mass", "125"],
        capture_output=True, text=True, check=False,
    )
    assert bad.returncode == 2
    assert "kcl_n_per_m" in bad.stderr


def test_cli_table_show_convert_and_errors(tmp_path):
    d = tmp_path / "default.csv"
    run = lambda *a: subprocess.run([sys.executable, "-m", "pneu.cli", "table", *map(str, a)], capture_output=True, text=True, check=False)
    assert run("default", d).returncode == 0
    r = run("show", d)
    assert r.returncode == 0 and "13 pressures x 21 voltages = 273 entries" in r.stdout
    bad = tmp_path / "bad.csv"
    bad.write_text("pressure_pa,voltage_v,mass_flow_kg_s\n1e5,0,0\n1e5,oops,0\n")
    r = run("show", bad)
    assert r.returncode == 2 and f"{bad}:3" in r.stderr and "voltage_v" in r.stderr
