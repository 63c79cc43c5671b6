"""The parameter dataclasses: generated from the Rust definitions, typo-proof, documented."""

import dataclasses
import json
import pydoc
import subprocess
import sys
from pathlib import Path

import pytest

import pneu
from pneu import params

ROOT = Path(__file__).resolve().parents[1]


def test_committed_params_module_is_what_the_generator_writes():
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "gen_params.py"), "--check"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


@pytest.mark.parametrize("cls, kind", [
    (params.CylinderParams, "cylinder"), (params.NozzleParams, "nozzle"), (params.ServovalveParams, "servovalve"),
    (params.SpringParams, "spring"), (params.PredictorParams, "predictor"), (params.BacksteppingParams, "backstepping"),
    (params.PredictiveParams, "predictive"), (params.PidSpringParams, "pid_spring"),
])
def test_defaults_are_the_rust_defaults(cls, kind):
    assert json.loads(params.to_json(cls())) == json.loads(pneu._pneu.default_params(kind))


def test_a_misspelled_field_raises_and_names_the_fields():
    p = params.BacksteppingParams()
    with pytest.raises(AttributeError, match="BacksteppingParams has no field 'kcl_n_per_mm'; its fields are cylinder, kcl_n_per_m"):
        p.kcl_n_per_mm = 3e5  # type: ignore[attr-defined]
    with pytest.raises(AttributeError, match="CylinderParams has no field 'mass'"):
        p.cylinder.mass = 100.0  # type: ignore[attr-defined]
    with pytest.raises(TypeError):
        params.BacksteppingParams(kcl_n_per_mm=3e5)  # type: ignore[call-arg]
    # a real field still changes, nested ones too, and reaches the controller
    p.cylinder.mass_kg = 100.0
    p.kcl_n_per_m, p.bcl_n_s_per_m = 1e5, pneu.min_damping(100.0, 1e5)
    assert pneu.Backstepping(p).kcl_n_per_m == 1e5
    assert dataclasses.replace(p, c3_per_s=150.0).c3_per_s == 150.0


def test_help_shows_units_defaults_and_the_equation():
    text = pydoc.render_doc(params.BacksteppingParams, renderer=pydoc.plaintext)
    assert "kcl_n_per_m : float, default 500000.0" in text
    assert "Initial closed-loop stiffness ``Kcl`` (N/m), eq. (36)" in text
    assert "cylinder : CylinderParams, default CylinderParams()" in text
    horizon = pydoc.render_doc(params.PredictiveParams, renderer=pydoc.plaintext)
    assert '``{"Fixed": {"horizon_s": float}}``' in horizon and '``"DelayAware"``' in horizon


def test_mypy_sees_the_fields(tmp_path):
    import mypy
    src = tmp_path / "typo.py"
    src.write_text("from pneu.params import BacksteppingParams\n"
                   "p = BacksteppingParams(kcl_n_per_mm=1.0)\n"
                   "q = BacksteppingParams(kcl_n_per_m='a lot')\n")
    r = subprocess.run([sys.executable, "-m", "mypy", "--no-incremental", str(src)], capture_output=True, text=True, cwd=tmp_path)
    assert 'Unexpected keyword argument "kcl_n_per_mm"' in r.stdout, r.stdout
    assert 'incompatible type "str"; expected "float"' in r.stdout, r.stdout
