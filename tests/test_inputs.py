"""Hardened inputs from Python: wrong shapes, dtypes, NaN and malformed files raise clear
exceptions (or give the controller's documented fault output), never a crash."""

import numpy as np
import pytest

import pneu


def _args(n=5, dtype=np.float64):
    z = np.zeros(n, dtype=dtype)
    return [z] * 10


def test_step_many_rejects_wrong_dtype_shape_and_length():
    c = pneu.Backstepping()
    with pytest.raises(TypeError):
        c.step_many(*_args(dtype=np.int64))
    two_d = np.zeros((3, 2))
    with pytest.raises(TypeError):
        c.step_many(two_d, *_args(3)[1:])
    with pytest.raises(ValueError, match="length"):
        c.step_many(np.zeros(4), *_args(5)[1:])
    with pytest.raises(TypeError):
        c.step_many("not an array", *_args()[1:])


def test_nan_measurements_give_fault_outputs_not_exceptions():
    c = pneu.Backstepping(table=pneu.FlowTable.default())
    a = _args(4)
    nan = np.full(4, np.nan)
    out = c.step_many(nan, a[1], np.full(4, 4e5), np.full(4, 4e5), a[4], a[5], a[6], a[7], np.full(4, 3e5), a[9])
    assert np.all(out["fault_bits"] > 0) and np.all(out["qm_p_kg_s"] == 0.0) and np.all(out["voltage_p_v"] == 5.0)


def test_non_finite_parameters_and_bad_files_are_reported():
    import dataclasses
    from pneu.params import SpringParams

    with pytest.raises(ValueError, match="stroke_m"):
        pneu.Spring(dataclasses.replace(SpringParams(), stroke_m=float("inf")))
    with pytest.raises(ValueError, match=r"line 2.*expected 3 fields"):
        pneu.FlowTable.from_csv("pressure_pa,voltage_v,mass_flow_kg_s\n1e5,0\n")
    bad_toml = pneu.bench_toml("abry16_realistic").replace("plant_step_s", "plant_stepp_s", 1)
    with pytest.raises(ValueError, match=r"<bench>:\d+:.*plant_stepp_s"):
        pneu.simulate("abry16_test2", pneu.Bench.from_toml(bad_toml))


def test_reliability_regressions_r1_r9_r10():
    """Issue 19: each input aborted, returned inf or NaN, or was silently accepted on 48b785d."""
    # R1: 60 000 scattered points would span a 3.6e9-cell grid (57.6 GB, SIGABRT)
    lines = ["pressure_pa,voltage_v,mass_flow_kg_s"] + [f"{1e5 + i},{i * 1e-4},0" for i in range(60_000)]
    with pytest.raises(ValueError, match="cannot fill"):
        pneu.FlowTable.from_csv("\n".join(lines))
    with pytest.raises(ValueError, match="line 3: field mass_flow_kg_s is not a finite number"):
        pneu.FlowTable.from_csv("pressure_pa,voltage_v,mass_flow_kg_s\n2e5,0,0\n1e5,0,nan\n")
    # R9: a table of ±1e308 V made the inverse command an infinite voltage
    with pytest.raises(ValueError, match="voltages_v"):
        pneu.FlowTable([1e5, 7e5], [-1e308, 1e308], [-0.01, 0.01, -0.01, 0.01], neutral_voltage_v=0.0)
    # R10: min_damping(nan, 5e5) returned 0.0 and min_damping(125, inf) returned inf
    for m, k in [(float("nan"), 5e5), (125.0, float("inf")), (125.0, 100.0)]:
        with pytest.raises(ValueError):
            pneu.min_damping(m, k)
    assert pneu.min_damping(125.0, 1e5) == pytest.approx(2 * (125.0 * (1e5 - 125.0)) ** 0.5, rel=1e-12)


def test_reliability_regression_r3_predictor_substeps_are_bounded():
    """Issue 19 R3: 4294967295 substeps held the GIL for more than 20 s in one predict call."""
    import dataclasses

    from pneu.params import PredictorParams

    with pytest.raises(ValueError, match="substeps = 4294967295 must be <= 1000"):
        pneu.Predictor(dataclasses.replace(PredictorParams(), substeps=4294967295))
