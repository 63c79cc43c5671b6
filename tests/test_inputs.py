"""Hardened inputs from Python: wrong shapes, dtypes, NaN and malformed files raise clear
exceptions (or give the controller's documented fault output), never a crash."""

import numpy as np
import pytest

import pneu


def _args(n=5, dtype=np.float64):
    z = np.zeros(n, dtype=dtype)
    return [z] * 10


def test_step_many_takes_array_likes_and_rejects_wrong_shape_and_length():
    c = pneu.Backstepping()
    # integers and lists are array-likes: converted to float64, the same result as floats
    ints = c.step_many(*_args(dtype=np.int64))
    floats = pneu.Backstepping().step_many(*[list(map(float, a)) for a in _args()])
    assert all(np.array_equal(ints[k], floats[k], equal_nan=True) for k in floats)
    two_d = np.zeros((3, 2))
    with pytest.raises(ValueError, match="position_m must be one-dimensional"):
        c.step_many(two_d, *_args(3)[1:])
    with pytest.raises(ValueError, match="length of position_m"):
        c.step_many(np.zeros(4), *_args(5)[1:])
    with pytest.raises(ValueError, match="could not convert"):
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


def test_reliability_regression_r10_parameters_have_plausible_ranges():
    """Issue 19 R10: on 48b785d these parameters were accepted and made the models NaN or inf
    without a flag; each is now refused, naming the parameter and its bound."""
    import dataclasses as dc

    from pneu.params import BacksteppingParams, PidSpringParams, PredictorParams

    pp = PredictorParams()
    for field in ("gas_constant_j_kg_k", "temperature_k", "heat_capacity_ratio"):
        # R or T = 1e308 predicted NaN; a heat-capacity ratio of 1e308 gave a NaN flow
        with pytest.raises(ValueError, match=f"{field} = 1e308 must be <= "):
            pneu.Predictor(dc.replace(pp, nozzle=dc.replace(pp.nozzle, **{field: 1e308})))
    ps = PidSpringParams()
    # a PID spring with area_a_m2 = 1e308 reported a NaN force with fault bits 0
    with pytest.raises(ValueError, match="area_a_m2 = 1e308 must be <= 10 "):
        pneu.PidSpring(dc.replace(ps, spring=dc.replace(ps.spring, area_a_m2=1e308)))
    bp = BacksteppingParams()
    # a Backstepping with mass 5e-324 or Bcl 1e308 had inf/NaN law terms and no flag
    with pytest.raises(ValueError, match="mass_kg = 5e-324 must be >= 1e-6"):
        pneu.Backstepping(dc.replace(bp, cylinder=dc.replace(bp.cylinder, mass_kg=5e-324)))
    with pytest.raises(ValueError, match="bcl_n_s_per_m = 1e308 must be <= 1000000000000"):
        pneu.Backstepping(dc.replace(bp, bcl_n_s_per_m=1e308))
    # the defaults and the papers' values stay inside every range
    pneu.Predictor(pp), pneu.PidSpring(ps), pneu.Backstepping(bp)


def test_readers_take_a_path_or_an_open_file(tmp_path):
    import io

    pneu.Bench.load("abry16_ideal").save(tmp_path / "b.toml")
    pneu.Scenario.load("abry16_test2").save(tmp_path / "s.toml")
    (tmp_path / "t.csv").write_text(pneu.FlowTable.default().to_csv())
    with open(tmp_path / "b.toml") as f:
        assert pneu.Bench.load(f).to_toml() == pneu.Bench.load(tmp_path / "b.toml").to_toml()
    with open(tmp_path / "s.toml", "rb") as f:
        assert pneu.Scenario.load(f)["duration_s"] == 15.0
    want = pneu.read_table(tmp_path / "t.csv").arrays()
    for src in (open(tmp_path / "t.csv"), io.StringIO((tmp_path / "t.csv").read_text())):
        with src:
            got = pneu.read_table(src).arrays()
        assert all(np.array_equal(a, b) for a, b in zip(got, want))
    # an error in a stream names the line, and the stream rather than a temporary file
    with pytest.raises(ValueError, match=r"^<stream>:2: voltage_v: not a number"):
        pneu.read_table(io.StringIO("pressure_pa,voltage_v,mass_flow_kg_s\n1e5,x,0\n"))
    # a log as an open MCAP or CSV stream replays as its path does
    run = pneu.simulate("zheng16_exp1")
    run.save_mcap(tmp_path / "z.mcap")
    by_path = pneu.replay(tmp_path / "z.mcap", "zheng16_onoff")
    with open(tmp_path / "z.mcap", "rb") as f:
        by_stream = pneu.replay(io.BytesIO(f.read()), "zheng16_onoff")
    assert np.array_equal(by_path.simulated["pressure_p_pa"], by_stream.simulated["pressure_p_pa"])


def test_flow_table_takes_flat_or_grid_flows_and_names_a_wrong_shape():
    p, u, q = pneu.FlowTable.default().arrays()
    grid = q.reshape(len(p), len(u))
    assert np.array_equal(pneu.FlowTable(p, u, grid).arrays()[2], q)
    assert np.array_equal(pneu.FlowTable(list(p), list(u), grid.tolist()).arrays()[2], q)
    with pytest.raises(ValueError, match=r"flows_kg_s row 0 has 20 values; each row needs one per voltage \(21\)"):
        pneu.FlowTable(p, u, grid[:, :-1])
    with pytest.raises(ValueError, match="flows_kg_s has length 272, expected 273"):
        pneu.FlowTable(p, u, q[:-1])


def test_bench_and_scenario_fields_are_checked_at_assignment():
    # a misspelled field or a wrongly typed value is refused when it is set, naming the field
    # and the fields that exist; the document keeps its value
    b = pneu.Bench.load("abry16_realistic")
    with pytest.raises(AttributeError, match=r"bench field cylinder.bore_mm: unknown field `bore_mm`, expected one of `bore_m`"):
        b.cylinder.bore_mm = 40
    assert "bore_mm" not in b.cylinder.to_dict()
    with pytest.raises(TypeError, match=r'bench field cylinder.moving_mass_kg: invalid type: string "12", expected f64'):
        b.cylinder.moving_mass_kg = "12"
    assert b.cylinder.moving_mass_kg == 125.0
    b.cylinder.moving_mass_kg = 80.0  # a good value is taken
    assert b.check()["controller_model"]["mass_kg"] == 80.0
    # a number in the wrong unit parses; it is refused when the bench is checked, naming the
    # field the user wrote and the SI value it probably meant
    b.cylinder.stroke_m = 50.0
    with pytest.raises(ValueError, match=r"stroke_m = 50 m is beyond any cylinder's \(at most 10 m\): did you mean 50 mm = 0.05 m\?"):
        b.check()
    sc = pneu.Scenario.load("abry16_test1")
    with pytest.raises(TypeError, match="scenario field duration_s: invalid type"):
        sc.duration_s = "long"
    assert sc.duration_s == 25.0


def test_flow_table_from_csv_takes_a_path_a_file_or_text_like_read_table(tmp_path):
    # issue 31: from_csv(path) said "line 1: expected header ..." while read_table takes paths
    import io

    p = tmp_path / "table.csv"
    text = pneu.FlowTable.default().to_csv()
    p.write_text(text)
    want = pneu.FlowTable.from_csv(text).to_csv()
    assert pneu.FlowTable.from_csv(str(p)).to_csv() == want
    assert pneu.FlowTable.from_csv(p).to_csv() == want
    with open(p) as f:
        assert pneu.FlowTable.from_csv(f).to_csv() == want
    assert pneu.FlowTable.from_csv(io.BytesIO(text.encode())).to_csv() == want
    assert pneu.read_table(p).to_csv() == want
    # an error in a file names the file and the line
    p.write_text(text.replace("\n", "\nx,", 1).split("\n", 2)[0] + "\n" + "1e5,x,0\n")
    with pytest.raises(ValueError, match=r"table.csv: .*line 2"):
        pneu.FlowTable.from_csv(p)
    with pytest.raises(OSError):
        pneu.FlowTable.from_csv(tmp_path / "missing.csv")


def test_the_table_reader_is_linear_and_its_message_bounded(tmp_path):
    # issue 35: 60 000 sparse rows no longer returned within 90 s (quadratic), and the error
    # listed every row (505 KB for 5 000); the suite's budget is the only clock here
    import numpy as np

    n = 60_000
    rows = ["pressure_pa,voltage_v,mass_flow_kg_s"] + [f"{1e5 + i},{i * 1e-4},{i * 1e-9}" for i in range(n)]
    (tmp_path / "sparse.csv").write_text("\n".join(rows))
    with pytest.raises(ValueError, match=r"too sparse to project.*; and 59995 more rows$") as e:
        pneu.read_table(tmp_path / "sparse.csv")
    assert len(str(e.value)) < 2000
    # a dense table of 10^6 entries (1000 pressures x 1000 voltages) reads
    p = np.repeat(np.linspace(1e5, 7e5, 1000), 1000)
    u = np.tile(np.linspace(0.0, 10.0, 1000), 1000)
    q = (u - 5.0) * 1e-3 * p / 7e5
    np.savetxt(tmp_path / "dense.csv", np.column_stack([p, u, q]), delimiter=",", header="pressure_pa,voltage_v,mass_flow_kg_s",
               comments="")
    t = pneu.read_table(tmp_path / "dense.csv")
    assert isinstance(t, pneu.FlowTable)
