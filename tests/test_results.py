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
    import pandas as pd
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and df.index.name == "time_s" and len(df) == len(r)
    assert df.attrs["units"]["pressure_p_pa"] == "Pa" and df.attrs["units"]["time_s"] == "s"
    assert set(df.attrs["units"]) == {"time_s", *df.columns}
    import matplotlib
    import matplotlib

    matplotlib.use("Agg")
    ax = r.plot(["position_m", "ref_position_m", "external_force_n"])
    assert len(ax) == 2  # one axis per unit (m, N)
    r.save_csv(tmp_path / "r.csv")
    assert (tmp_path / "r.csv").read_text().startswith("time_s,")


def test_the_report_reads_as_attributes_and_as_a_mapping():
    import json
    import pickle

    r = pneu.simulate("abry16_test2")
    run = r.report.runs[0]
    assert run.max_abs_dkcl_pct == r.report["runs"][0]["max_abs_dkcl_pct"]
    assert run.stiffness[0].kclm_n_per_m == run["stiffness"][0]["kclm_n_per_m"] > 0
    assert run.bench.name == "abry16_realistic"
    with pytest.raises(AttributeError, match="no field 'max_dkcl'; fields: .*max_abs_dkcl_pct"):
        run.max_dkcl
    with pytest.raises(AttributeError, match="read-only"):
        run.supply_air_g = 0.0
    d = r.report.to_dict()
    assert isinstance(d["runs"], list) and isinstance(d["runs"][0], dict)
    assert json.loads(json.dumps(d)) == d and d == r.report
    assert pickle.loads(pickle.dumps(r.report)) == r.report


def test_save_picks_the_output_format_by_extension(tmp_path):
    import pandas as pd
    r = pneu.simulate("abry16_test2")
    r.save(tmp_path / "r.jsonl", every=50)
    back = pd.read_json(tmp_path / "r.jsonl", lines=True, precise_float=True)
    # every 50th sample, each value read back bit for bit (Rust writes the shortest
    # round-trip decimal; pandas parses it exactly with precise_float)
    assert len(back) == len(range(0, len(r), 50))
    assert np.array_equal(back["position_m"].to_numpy(), r["position_m"][::50])
    assert np.array_equal(back["time_s"].to_numpy(), r.time_s[::50])
    r.save(tmp_path / "r.txt", format="csv")
    assert (tmp_path / "r.txt").read_text().startswith("time_s,")
    with pytest.raises(ValueError, match="output format .*parquet.*csv, mcap, mcap-cdr, jsonl"):
        r.save(tmp_path / "r.parquet")
    assert not (tmp_path / "r.parquet").exists()


def test_sim_result_is_python_control_like_pickles_and_iterates():
    import pickle

    r = pneu.simulate("abry16_test2")
    assert r.time is r.time_s and r.time[1] - r.time[0] == pytest.approx(2e-3)
    assert r.output_labels == ["meas_position_m", "meas_velocity_m_s", "meas_pressure_p_pa", "meas_pressure_n_pa"]
    assert r.outputs.shape == (4, len(r)) and np.array_equal(r.outputs[0], r["meas_position_m"])
    assert r.state_labels[:2] == ["position_m", "velocity_m_s"] and r.states.shape == (8, len(r))
    assert r.input_labels == ["voltage_p_v", "voltage_n_v"] and r.inputs.shape == (2, len(r))
    # DataFrame habits: len is samples, iteration gives the names (time first), dict() works
    names = list(r)
    assert names[0] == "time_s" and names[1:] == [s.name for s in r.signals]
    assert list(dict(r.items())) == names and len(r) == 7500  # 15 s at 2 ms
    with pytest.raises(TypeError, match="by signal name"):
        r[0]  # type: ignore[index]
    with pytest.raises(KeyError, match="no signal 'position_mm'"):
        r["position_mm"]
    assert repr(r).startswith("<SimResult 'abry16_test2': 7500 samples, t = 0 .. 14.998 s; 43 signals (state 8, ")
    back = pickle.loads(pickle.dumps(r))
    assert back.label == r.label and back.report == r.report and list(back) == names
    assert all(np.array_equal(back[n], r[n], equal_nan=True) for n in names)
    assert [(s.name, s.group) for s in back.signals] == [(s.name, s.group) for s in r.signals]
    with pytest.raises(ValueError, match="position_mm"):
        pneu.Trace.from_columns([0.0], [("position_mm", [1.0])])
    with pytest.raises(ValueError, match="has 2 rows, time_s has 1"):
        pneu.Trace.from_columns([0.0], [("position_m", [1.0, 2.0])])


def test_regulation_transfer_function_is_eq_49():
    import control
    g = pneu.regulation_tf(125.0, 5e5)
    assert isinstance(g, control.TransferFunction)
    assert g.input_labels == ["fext_n"] and g.output_labels == ["z1_m"]
    # static gain -1/Kcl, eq. (50)
    assert control.dcgain(g) == pytest.approx(-1 / 5e5, rel=1e-12)
    wn, zeta, _ = control.damp(g, doprint=False)
    assert wn[0] == pytest.approx((5e5 / 125.0) ** 0.5, rel=1e-9)
    # Bcl at the (43) minimum 2*sqrt(M*(Kcl - M)): zeta = Bcl / (2*sqrt(M*Kcl)) = sqrt(1 - M/Kcl)
    assert zeta[0] == pytest.approx((1 - 125.0 / 5e5) ** 0.5, rel=1e-9)
    with pytest.raises(ValueError, match="bcl_n_s_per_m"):
        pneu.regulation_tf(125.0, 1e5, 6.8e3)
    with pytest.raises(TypeError):
        pneu.regulation_tf(5e5)  # type: ignore[call-arg]  # no silent default mass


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
