"""Your own Python controller in the loop (issue 33, part 8): the protocol of
``pneu.controllers``, the PID example beside the built-in law, and a controller that fails
stopping the run with nothing recorded lost."""

import math
import pathlib
import sys

import numpy as np
import pytest

import pneu
from pneu.controllers import ControllerError, PositionPid

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "benches" / "python"))
import python_pid  # noqa: E402

HOLD = pneu.Scenario.from_toml('name = "hold"\nduration_s = 0.5\n')


class Neutral:
    """Both servovalves at 5 V: the piston stays where it is."""

    command = "servo"
    sample_period_s = 0.002
    term_names = ("calls",)

    def __init__(self, fail_at=None, returns=None):
        self.calls, self.resets, self.fail_at, self.returns, self.tunings = 0, 0, fail_at, returns, []

    def reset(self):
        self.resets += 1

    def step(self, t_s, m, r):
        if self.calls == self.fail_at:
            raise ZeroDivisionError("the user's bug")
        self.calls += 1
        if self.returns is not None and self.calls > 10:
            return self.returns
        return [5.0, 5.0], [float(self.calls)]


def test_the_python_pid_example_runs_and_each_controller_does_what_it_is_built_for(tmp_path, capsys):
    c = python_pid.main(tmp_path)
    printed = capsys.readouterr().out
    assert "PositionPid (Python)" in printed and (tmp_path / "python_pid.png").stat().st_size > 30_000
    law_rms, law_shift = python_pid.errors(c["law"])
    pid_rms, pid_shift = python_pid.errors(c["pid"])
    # the law complies by design: Fext/Kcl = 1000 N / 5e5 N/m = 2 mm, within its 0.5 % dKcl
    assert law_shift == pytest.approx(-2.0, rel=0.02)
    # the PID's integrator holds the load: no shift (within 0.1 mm, 5 % of the law's)
    assert abs(pid_shift) < 0.1
    # and it tracks the 3 Hz, 5 mm sine, if less tightly than the law (0.99 against 0.07 mm)
    assert 0.5 < pid_rms < 1.5 and law_rms < 0.2
    # the Python run gets the same report: the same keys, its terms in the trace
    law, pid = c["law"].report["runs"][0], c["pid"].report["runs"][0]
    assert law.keys() == pid.keys() and pid["warnings"] == []
    assert np.allclose(c["pid"]["pid_error_m"], c["pid"]["ref_position_m"] - c["pid"]["position_m"], atol=5e-5)


def test_terms_are_recorded_and_the_tuning_schedule_is_noted_when_not_taken():
    ctl = Neutral()
    r = pneu.simulate(HOLD, "abry16_realistic", controller=ctl)
    n = len(r.time_s)
    assert n == 250 and ctl.calls == 250 and ctl.resets == 1
    assert list(r["calls"]) == [float(k + 1) for k in range(n)]
    assert list(r["voltage_p_v"]) == [5.0] * n
    # abry16_test1 steps Kcl: a controller without set_tuning runs, and the report says so
    sc = pneu.Scenario.load("abry16_test1")
    sc.duration_s = 0.2
    r = pneu.simulate(sc, "abry16_realistic", controller=Neutral())
    assert any("tuning schedule was not used" in n for n in r.report["runs"][0]["notes"])

    class Tunable(Neutral):
        def set_tuning(self, kcl, bcl):
            self.tunings.append((kcl, bcl))

    t = Tunable()
    r = pneu.simulate(sc, "abry16_realistic", controller=t)
    assert t.tunings == [(1e5, None)]
    assert r["kcl_n_per_m"][0] == 1e5


def test_a_controller_that_raises_stops_the_run_there_and_keeps_the_trace():
    with pytest.raises(ControllerError) as e:
        pneu.simulate(HOLD, "abry16_realistic", controller=Neutral(fail_at=100))
    err = e.value
    assert (err.sample, err.time_s) == (100, pytest.approx(0.2))
    assert "ZeroDivisionError: the user's bug" in err.reason and "sample 100" in str(err)
    assert isinstance(err.__cause__, ZeroDivisionError)
    # the 100 samples before it, and a report that warns of the stop
    assert len(err.result.time_s) == 100 and err.result["calls"][-1] == 100.0
    assert err.result.report["runs"][0]["warnings"][0].startswith("the run stopped early")
    # at the first sample: an empty trace, still a report
    with pytest.raises(ControllerError) as e0:
        pneu.simulate(HOLD, "abry16_realistic", controller=Neutral(fail_at=0))
    assert e0.value.sample == 0 and len(e0.value.result.time_s) == 0


@pytest.mark.parametrize("returns, words", [
    ([5.0], "it must return 2 number(s) (voltage_p_v, voltage_n_v)"),
    ("volts", "it must return 2 number(s)"),
    (([5.0, 5.0], [1.0, 2.0]), "with 1 term(s)"),
    ([math.nan, 5.0], "is not a servo command"),
    ([5.0, math.inf], "is not a servo command"),
])
def test_a_wrong_shape_or_a_non_finite_command_stops_the_run_naming_the_value(returns, words):
    with pytest.raises(ControllerError) as e:
        pneu.simulate(HOLD, "abry16_realistic", controller=Neutral(returns=returns))
    assert e.value.sample == 10 and words in e.value.reason, e.value.reason
    assert len(e.value.result.time_s) == 10


def test_a_controller_that_does_not_fit_is_refused_before_the_run():
    class Spring(Neutral):
        command = "on_off"

    with pytest.raises(ValueError, match="the controller commands on_off, the bench's valves take servo"):
        pneu.simulate(HOLD, "abry16_realistic", controller=Spring())

    class NoPeriod:
        command = "servo"

    with pytest.raises(ValueError, match="sample_period_s"):
        pneu.simulate(HOLD, "abry16_realistic", controller=NoPeriod())

    class BadTerm(Neutral):
        term_names = ("position_m",)

    with pytest.raises(ValueError, match="term name .position_m. is a state column of every run"):
        pneu.simulate(HOLD, "abry16_realistic", controller=BadTerm())
    with pytest.raises(ValueError, match="kp_v_per_m = -1.0 must be finite and >= 0"):
        PositionPid(-1.0, 0.0, 0.0, 0.0, 7.238e-3)


def test_a_study_runs_a_python_controller_in_worker_processes_as_it_runs_serially():
    pytest.importorskip("pandas")
    sc = pneu.Scenario.load("abry16_test5")
    sc.duration_s = 1.5
    pid = PositionPid(area_m2=python_pid.AREA_M2, **python_pid.GAINS)
    vary = {"bench.cylinder.moving_mass_kg": [100.0, 125.0, 150.0]}
    serial = pneu.study("abry16_realistic", sc, vary, executor="serial", controller=pid, progress=False)
    procs = pneu.study("abry16_realistic", sc, vary, executor="processes", workers=2, controller=pid,
                       progress=False)
    assert list(serial["error"]) == [None] * 3
    # the controller pickled to the workers and ran afresh for each run: the same numbers
    assert list(serial["tracking_rms_error_mm"]) == list(procs["tracking_rms_error_mm"])
    # and it is the Python controller, not the bench's law: the built-in run differs
    law = pneu.study("abry16_realistic", sc, vary, executor="serial", progress=False)
    assert all(abs(a - b) > 0.1 for a, b in zip(serial["tracking_rms_error_mm"], law["tracking_rms_error_mm"]))
    assert pid.integral == 0.0, "the caller's object is not stepped"
