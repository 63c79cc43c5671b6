"""Result objects, tuning helpers and sweeps from Python."""

import numpy as np
import pytest

import pneu


def test_sim_result_labels_units_pandas_and_plot(tmp_path):
    r = pneu.simulate("abry16_test5")
    assert r.label == "abry16_test5" and len(r) == 4000
    units = {s.name: s.unit for s in r.signals}
    assert units["position_m"] == "m" and units["pressure_p_pa"] == "Pa" and units["kcl_n_per_m"] == "N/m"
    assert units["qm_a_kg_s"] == "kg/s" and units["z3i_n_s"] == "N·s"
    assert "position_m" in r and r["position_m"].dtype == np.float64
    pd = pytest.importorskip("pandas")
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and df.index.name == "time_s" and len(df) == len(r)
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    ax = r.plot(["position_m", "ref_position_m", "external_force_n"])
    assert len(ax) == 2  # one axis per unit (m, N)
    r.save_csv(tmp_path / "r.csv")
    assert (tmp_path / "r.csv").read_text().startswith("time_s,")


def test_regulation_transfer_function_is_eq_49():
    control = pytest.importorskip("control")
    g = pneu.regulation_tf(5e5, mass_kg=125.0)
    # static gain -1/Kcl, eq. (50)
    assert control.dcgain(g) == pytest.approx(-1 / 5e5, rel=1e-12)
    wn, zeta, _ = control.damp(g, doprint=False)
    assert wn[0] == pytest.approx((5e5 / 125.0) ** 0.5, rel=1e-9)
    with pytest.raises(ValueError, match="bcl_n_s_per_m"):
        pneu.regulation_tf(1e5, 6.8e3)


def test_sweep_runs_in_parallel_in_input_order():
    kcls = [3e4, 3e5, 3e6]
    rs = pneu.sweep_kcl(kcls)
    assert [r.label for _, r in rs] == ["abry16_test6@30000", "abry16_test6@300000", "abry16_test6@3e+06"]
    for (dkcl, r), k in zip(rs, kcls):
        assert abs(dkcl) <= 10.0  # the paper's Fig. 16 claim
        assert r["kcl_n_per_m"][-1] == k


def test_reproduce_returns_metric_dataclasses():
    r = pneu.reproduce("abry16_test2")
    assert [m.fext_n for m in r.stiffness] == [500.0, 1000.0, 1500.0]
    assert all(abs(m.dkcl_pct) <= 10.0 for m in r.stiffness)
    assert r.spring is None and r.runs[0].label == "abry16_test2"
    z = pneu.reproduce("zheng16_pid")
    assert isinstance(z.spring, pneu.SpringMetrics) and z.spring.valve_duty > 0.0
