"""The simulator from Python: scenario runs, traces, MCAP logs read by the official reader, CLI."""

import importlib.util
import json
import subprocess
import sys

import numpy as np
import pytest
from mcap.reader import make_reader

import pneu

SCENARIOS = [
    "abry16_test1", "abry16_test2", "abry16_test3", "abry16_test4", "abry16_test5", "abry16_test6",
    "zheng16_exp1", "zheng16_exp2", "zheng16_pid",
]


def test_scenario_names():
    assert pneu.scenario_names() == SCENARIOS


def test_run_scenario_returns_summary_and_trace_arrays():
    text, traces = pneu.run_scenario("abry16_test5")
    s = json.loads(text)
    # 1000 N / 5e5 N/m = 2 mm within 10 % ([Abry16] test 5, issue 4); the paper's value is in the report
    assert s["paper"]["tracking_error_shift_mm"] == 2.0
    assert s["runs"][0]["stiffness"][0]["deflection_m"] == pytest.approx(2e-3, rel=0.1)
    # the report names its inputs with content hashes and the pneu version
    assert s["scenario"]["name"] == "abry16_test5" and len(s["scenario"]["hash"]) == 16
    assert s["runs"][0]["bench"]["name"] == "abry16_realistic" and s["pneu_version"] == pneu.__version__
    (label, tr), (pva_label, _) = traces
    assert (label, pva_label) == ("abry16_test5", "abry16_test5_pva")
    a = tr.arrays()
    assert a["time_s"].dtype == np.float64 and len(a["time_s"]) == len(tr) == 4000  # 8 s at 500 Hz
    assert set(tr.names()) <= set(a) and "position_m" in a
    # the recorded reference is the 3 Hz, 5 mm sine
    assert np.max(np.abs(a["ref_position_m"])) == pytest.approx(5e-3, rel=1e-3)


def test_mcap_reads_back_with_the_official_reader(tmp_path):
    _, traces = pneu.run_scenario("zheng16_pid")
    label, tr = traces[0]
    path = tmp_path / "pid.mcap"
    tr.save(path, "mcap")
    a = tr.arrays()
    with open(path, "rb") as f:
        reader = make_reader(f)
        topics = {c.topic for c in reader.get_summary().channels.values()}
        assert {"/state", "/reference", "/command", "/air"} <= topics
        n = 0
        for schema, channel, message in reader.iter_messages(topics=["/state"]):
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            if n == 1234:
                m = json.loads(message.data)
                assert m["pneumatic_force_n"] == a["pneumatic_force_n"][1234]
                assert message.log_time == round(a["time_s"][1234] * 1e9)
            n += 1
    assert n == len(tr)


def test_mcap_has_metadata_units_and_messages_that_fit_their_schemas(tmp_path):
    # issue 16: zstd chunks, a metadata record (version, bench and scenario TOML, units), and
    # every message valid against its channel's JSON schema
    from pneu.cli import main

    assert main(["run", "abry16_test2", "--mcap", str(tmp_path / "t2.mcap")]) == 0
    with open(tmp_path / "t2.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        assert meta["pneu"]["pneu_version"] == pneu.__version__
        assert pneu.Bench.from_toml(meta["pneu"]["bench"]).name == "abry16_realistic"
        assert pneu.Scenario.from_toml(meta["pneu"]["scenario"]).name == "abry16_test2"
        units = json.loads(meta["pneu"]["units"])
        assert units["position_m"] == "m" and units["pressure_p_pa"] == "Pa" and units["valve_flow_p_kg_s"] == "kg/s"
        schemas = {}
        n = 0
        for schema, channel, message in reader.iter_messages():
            if schema.id not in schemas:
                schemas[schema.id] = json.loads(schema.data)
                for name, prop in schemas[schema.id]["properties"].items():
                    assert prop["type"] == ["number", "null"]
                    assert prop["description"] == (f"{name} [{units[name]}]" if units[name] else name)
            props = schemas[schema.id]["properties"]
            m = json.loads(message.data)
            # valid against the schema: exactly its properties, each a number or null
            assert set(m) == set(props), (channel.topic, set(m) ^ set(props))
            assert all(v is None or isinstance(v, (int, float)) for v in m.values())
            n += 1
    assert n > 1000


def test_invalid_input_raises_clear_errors():
    with pytest.raises(ValueError, match="unknown reproduce entry"):
        pneu.run_scenario("abry16_test7")
    with pytest.raises(ValueError, match="unknown bench"):
        pneu.bench_toml("abry17")
    assert "plant_step_s" in pneu.bench_toml("abry16_realistic")


def test_cli_reproduce_writes_summary_figures_and_logs(tmp_path):
    out = tmp_path / "out"
    r = subprocess.run(
        [sys.executable, "-m", "pneu.cli", "reproduce", "--only", "abry16_test2,zheng16_exp2", "--out", str(out)],
        capture_output=True, text=True, check=False,
    )
    assert r.returncode == 0, r.stderr
    assert "Table IV" in r.stdout and "exp. 2" in r.stdout
    top = json.loads((out / "summary.json").read_text())
    # one versioned layout: format, version, time, then one report per entry, each with its
    # scenario's and benches' names and content hashes
    assert top["format"] == "pneu-summary/1" and top["pneu_version"] == pneu.__version__
    assert top["created_utc"].endswith("+00:00")
    s = top["entries"]
    assert set(s) == {"abry16_test2", "zheng16_exp2"}
    for e in s.values():
        assert len(e["scenario"]["hash"]) == 16 and all(len(r["bench"]["hash"]) == 16 for r in e["runs"])
    for row in s["abry16_test2"]["runs"][0]["stiffness"]:
        assert {"fext_n", "dkcl_pct", "paper_dkcl_pct", "z3_peak_pct_of_fext", "kcl_n_per_m", "kclm_n_per_m"} <= set(row)
        assert abs(row["dkcl_pct"]) <= 10.0  # the paper's claim
    z = s["zheng16_exp2"]["runs"][0]["spring"]
    assert z["valve_cycles"] == [2, 2]  # one cycle per chamber per command
    assert max(max(e) for e in z["target_mass_error_pct"]) < 5.0  # delay-aware within 5 %
    if importlib.util.find_spec("matplotlib"):
        figs = sorted(p.name for p in (out / "figures").iterdir())
        assert figs == ["abry16_fig09.png", "abry16_fig10.png", "zheng16_exp2_valves.png", "zheng16_fig09.png",
                        "zheng16_fig10.png"], figs
        assert all((out / "figures" / f).stat().st_size > 10_000 for f in figs)
    assert (out / "mcap" / "zheng16_exp2_paper_horizon.mcap").exists()
    # decimated logs: --log-rate 100 keeps every 5th row of a 500 Hz run
    r = subprocess.run([sys.executable, "-m", "pneu.cli", "run", "abry16_test2", "--log-rate", "100",
                        "--csv", str(tmp_path / "t.csv")], capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    rows = (tmp_path / "t.csv").read_text().splitlines()
    assert len(rows) - 1 == len(pneu.simulate("abry16_test2")) // 5 and rows[2].startswith("0.01,")
    bad = subprocess.run([sys.executable, "-m", "pneu.cli", "reproduce", "--only", "nope", "--out", str(out)],
                         capture_output=True, text=True, check=False)
    assert bad.returncode == 2
    assert bad.stderr.startswith('pneu reproduce: unknown entry "nope"; known: abry16_test1, abry16_test2,')


def test_trace_arrays_are_not_copies():
    _, traces = pneu.run_scenario("abry16_test5")
    tr = traces[0][1]
    a, b = tr.arrays(), tr.arrays()
    # the same numpy objects each time: the columns moved out of Rust once, uncopied
    assert a["position_m"] is b["position_m"]
    assert not a["position_m"].flags.owndata  # the memory is Rust's Vec, held by numpy


def test_a_refused_spring_command_leaves_a_note_naming_the_bound():
    # issue 29: a [Zheng16] command the predictive controller cannot hold (40 kN/m needs more
    # than the supply at the piston's position) was refused in silence, its mass error null
    import numpy as np

    sc = pneu.Scenario.load("zheng16_exp1")
    sc["spring"] = [{"time_s": 2.0, "stiffness_n_per_m": 40000.0, "equilibrium_m": 0.005}]
    sc["duration_s"] = 4.0
    r = pneu.simulate(sc, "zheng16_onoff", allow_infeasible=True)
    run = r.report.runs[0]
    assert np.count_nonzero(r["fault_bits"]) == 4000  # every sample from t = 2 s (2 kHz)
    note = [n for n in run.notes if "INVALID_REFERENCE" in n]
    assert len(note) == 1, run.notes
    assert "K = 4.000e4 N/m, xe = 5.000 mm" in note[0] and "1.013e5 .. 6.530e5 Pa" in note[0], note[0]
    assert run.spring.target_mass_error_pct == [[None, None]]
    # a command it holds raises no flag and leaves no such note
    ok = pneu.simulate("zheng16_exp1", "zheng16_onoff").report.runs[0]
    assert not [n for n in ok.notes if "raised" in n], ok.notes
