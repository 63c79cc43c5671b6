"""Issue 34 part 7: a run streamed to its logs (``pneu.simulate_to_logs``, what ``pneu run``
does) gives the report of the run in memory and the same log bytes, holds only its windows
and its end in memory, and ``pneu run`` leaves the CSV of a run over 10 min to ``--csv``."""

import json
import subprocess
import sys

import numpy as np
import pytest

import pneu


def _messages_with_crcs_checked(path):
    """The messages of an MCAP file, read by the mcap package with every chunk's CRC and the
    data section's CRC checked (pneu writes the container itself, record/mcap_file.rs)."""
    from mcap.records import Message
    from mcap.stream_reader import StreamReader

    with open(path, "rb") as f:
        return [r for r in StreamReader(f, validate_crcs=True).records if isinstance(r, Message)]


def test_a_streamed_run_gives_the_in_memory_report_and_log_bytes(tmp_path):
    meta = {"scenario": "test 2"}
    streamed = pneu.simulate_to_logs("abry16_test2", logs={tmp_path / "s.mcap": 1, tmp_path / "s.csv": 10},
                                     metadata=meta)
    whole = pneu.simulate("abry16_test2")
    assert json.dumps(streamed.report.to_dict()) == json.dumps(whole.report.to_dict())
    whole.save_mcap(tmp_path / "w.mcap", meta)
    whole.save_csv(tmp_path / "w.csv", every=10)
    assert (tmp_path / "s.mcap").read_bytes() == (tmp_path / "w.mcap").read_bytes()
    assert (tmp_path / "s.csv").read_bytes() == (tmp_path / "w.csv").read_bytes()
    # seven channels a row, every CRC right
    assert len(_messages_with_crcs_checked(tmp_path / "s.mcap")) == 7 * 7500
    # 15 s at 500 Hz: 7500 rows, all of them in the preview; three windows of 3.5 s and the
    # last 30 s (the whole run) are what the report reads
    assert streamed.rows == len(whole.time_s) == 7500 and len(streamed.preview.time_s) == 7500
    assert (streamed.preview["position_m"] == whole["position_m"]).all()
    # a log rate gives every n-th row as SimResult.save's every does: 2 ms rows at 50 Hz
    r = pneu.simulate_to_logs("abry16_test2", logs={tmp_path / "r.csv": 1}, log_rate_hz=50.0)
    assert r.rows == 7500 and (tmp_path / "r.csv").read_bytes() == (tmp_path / "w.csv").read_bytes()


def test_a_streamed_run_refuses_an_unknown_format_and_keeps_no_temporary_file(tmp_path):
    with pytest.raises(ValueError, match="unknown output format"):
        pneu.simulate_to_logs("abry16_test2", logs={tmp_path / "s.parquet": 1})
    (tmp_path / "f").write_text("a file")
    with pytest.raises(OSError, match="is a file, not a folder"):
        pneu.simulate_to_logs("abry16_test2", logs={tmp_path / "f" / "s.mcap": 1})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f"]


def test_pneu_run_leaves_a_long_runs_csv_to_the_csv_option(tmp_path):
    # test 5 for 11 min: 330 000 rows. --out writes the report, the MCAP and the figure and
    # says where the CSV would go; --csv with a log rate writes a thinned one
    sc = pneu.Scenario.load("abry16_test5")
    sc["duration_s"] = 660.0
    sc.save(tmp_path / "long.toml")
    args = [sys.executable, "-m", "pneu.cli", "run", "long.toml", "--bench", "abry16_realistic", "--out", "o",
            "--csv", "thin.csv", "--log-rate", "10"]
    r = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    assert "the CSV log is left out of o: the run lasts 660 s, over 600 s; give --csv o/abry16_test5.csv" in r.stdout
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["abry16_test5.mcap", "abry16_test5.png",
                                                                  "report.json"]
    # 10 rows a second: every 50th of the 2 ms samples, plus the header
    assert len((tmp_path / "thin.csv").read_text().splitlines()) == 330_000 // 50 + 1
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    assert report["runs"][0]["tracking"]["verdict"] == "healthy"


def test_a_cdr_mcap_log_decodes_with_the_ros2_reader_to_every_value_bit_for_bit(tmp_path):
    # the `cdr` encoding (pneu run --mcap-encoding cdr): the mcap-ros2-support decoder, which
    # knows nothing of pneu, reads each channel's ros2msg schema and gives back every value of
    # the trace exactly, on its sample's log time; the streamed log is the saved one, byte for byte
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    streamed = pneu.simulate_to_logs("abry16_test2", logs={tmp_path / "s.mcap": 1}, mcap_encoding="cdr")
    whole = pneu.simulate("abry16_test2")
    whole.save_mcap(tmp_path / "w.mcap", encoding="cdr")
    assert (tmp_path / "s.mcap").read_bytes() == (tmp_path / "w.mcap").read_bytes()
    arrays = whole.trace.arrays()
    seen = {name: [] for name in whole.trace.names()}
    with open(tmp_path / "s.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
            assert message.log_time == round(whole.time_s[message.sequence] * 1e9)
            for name in decoded.__slots__:
                seen[name].append(getattr(decoded, name))
    for name, values in seen.items():
        assert np.array_equal(np.array(values), arrays[name], equal_nan=True), name
    assert streamed.rows == 7500
    assert len(_messages_with_crcs_checked(tmp_path / "s.mcap")) == 7 * 7500
    with pytest.raises(ValueError, match="MCAP encoding 'protobuf': one of json, cdr"):
        whole.save_mcap(tmp_path / "x.mcap", encoding="protobuf")


def test_pneu_run_writes_cdr_logs_on_request(tmp_path):
    args = [sys.executable, "-m", "pneu.cli", "run", "abry16_test2", "--mcap", "c.mcap", "--mcap-encoding", "cdr"]
    r = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    from mcap.reader import make_reader

    with open(tmp_path / "c.mcap", "rb") as f:
        channels = make_reader(f).get_summary().channels.values()
    assert {c.topic for c in channels} >= {"/state", "/measurement", "/command"}
    assert {c.message_encoding for c in channels} == {"cdr"}
    bad = subprocess.run(args[:-1] + ["xml"], cwd=tmp_path, capture_output=True, text=True, check=False)
    assert bad.returncode == 2 and "invalid choice: 'xml'" in bad.stderr
