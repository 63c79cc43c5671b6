"""Controllers and models from Python: values, errors naming parameters, parity with the Rust
runner, and the vectorised log call."""

import dataclasses
import math

import numpy as np
import pytest

import pneu
from pneu.params import BacksteppingParams, PredictiveParams


def test_backstepping_step_and_faults():
    c = pneu.Backstepping()
    o = c.step(0.0, 0.0, 4e5, 4e5, ref_stiffness_n_per_m=3e5)
    assert o.fault_bits == 0 and abs(o.z3_n) < 1e-9  # at rest on target with equal pressures
    bad = c.step(float("nan"), 0.0, 4e5, 4e5)
    assert bad.fault_bits & 1 and bad.qm_p_kg_s == 0.0 and bad.qm_n_kg_s == 0.0  # safe command
    with_table = pneu.Backstepping(table=pneu.FlowTable.default())
    o = with_table.step(0.001, 0.0, 4e5, 4e5)
    assert o.voltage_p_v < 5.0 < o.voltage_n_v  # too far to +y: vent P, fill N


@pytest.mark.parametrize(
    "change, field",
    [
        (dict(kcl_n_per_m=100.0), "kcl_n_per_m"),
        (dict(bcl_n_s_per_m=1e3), "bcl_n_s_per_m"),
        (dict(c3_per_s=-1.0), "c3_per_s"),
        (dict(sample_period_s=float("nan")), "sample_period_s"),
        (dict(force_observer_rad_s=0.0), "force_observer_rad_s"),
    ],
)
def test_invalid_parameters_raise_value_error_naming_them(change, field):
    with pytest.raises(ValueError, match=field):
        pneu.Backstepping(dataclasses.replace(BacksteppingParams(), **change))


def test_force_observer_estimate_from_python():
    # piston held with 400 N of pneumatic force: the estimate converges to the 400 N holding it
    c = pneu.Backstepping(dataclasses.replace(BacksteppingParams(), force_observer_rad_s=300.0))
    dp = 200.0 / BacksteppingParams().cylinder.area_m2
    for _ in range(400):
        o = c.step(0.0, 0.0, 4e5 + dp, 4e5 - dp)
    assert abs(o.fext_hat_n - 400.0) < 1e-6
    assert pneu.Backstepping().step(0.0, 0.0, 4e5 + dp, 4e5 - dp).fext_hat_n == 0.0  # none configured
    assert "force_observer_rad_s = 300.0" in pneu.bench_toml("abry16_realistic_with_observer")


def test_v0_bound_and_unknown_fields():
    p = BacksteppingParams()
    p.cylinder.half_volume_m3 = p.cylinder.area_m2 * p.cylinder.half_stroke_m
    with pytest.raises(ValueError, match="half_volume_m3.*V0 > S\\*ymax"):
        pneu.Backstepping(p)
    with pytest.raises(TypeError):
        pneu.Backstepping({"kcl_n_per_m": 1e5})  # a dict is not a parameter set
    with pytest.raises(ValueError, match="not monotonic|non-decreasing"):
        pneu.FlowTable([1e5, 7e5], [0.0, 10.0], [0.01, 0.0, 0.0, 0.01])


def test_retuning_and_tables():
    c = pneu.Backstepping()
    c.set_tuning(1e6)
    assert c.bcl_n_s_per_m == pytest.approx(pneu.min_damping(125.0, 1e6), rel=1e-12)
    with pytest.raises(ValueError, match="bcl_n_s_per_m"):
        c.set_tuning(1e5, 6.8e3)
    t = pneu.FlowTable.default()
    u, status = t.voltage(4e5, 0.005)
    assert status == "exact" and t.flow(4e5, u) == pytest.approx(0.005, abs=1e-15)
    back = pneu.FlowTable.from_csv(t.to_csv())
    assert np.array_equal(back.arrays()[2], t.arrays()[2])
    with pytest.raises(ValueError, match="line 3"):
        pneu.FlowTable.from_csv("pressure_pa,voltage_v,mass_flow_kg_s\n1e5,0,0\n1e5,x,0\n")


def test_parity_python_stepped_controller_reproduces_the_rust_runner():
    # ideal bench, exact sensors: feed the runner's recorded measurements and references
    # back through a Python-stepped controller; the commands must match bit for bit
    a = pneu.simulate("abry16_test2", bench="abry16_ideal")
    c = pneu.Backstepping()
    c.set_tuning(5e5)
    n = 2000
    for i in range(n):
        o = c.step(a["meas_position_m"][i], a["meas_velocity_m_s"][i], a["meas_pressure_p_pa"][i],
                   a["meas_pressure_n_pa"][i], a["ref_position_m"][i], 0.0, 0.0, 0.0, a["ref_stiffness_n_per_m"][i], 0.0)
        assert o.qm_p_kg_s == a["qm_p_kg_s"][i] and o.qm_n_kg_s == a["qm_n_kg_s"][i], i
    # the vectorised call gives the same result in one call
    c2 = pneu.Backstepping()
    c2.set_tuning(5e5)
    z = np.zeros(n)
    out = c2.step_many(a["meas_position_m"][:n], a["meas_velocity_m_s"][:n],
                       a["meas_pressure_p_pa"][:n], a["meas_pressure_n_pa"][:n],
                       a["ref_position_m"][:n], z, z, z, a["ref_stiffness_n_per_m"][:n], z)
    assert np.array_equal(out["qm_p_kg_s"], a["qm_p_kg_s"][:n])
    # named as the trace columns, the reference derivatives defaulted as in step: the same
    c3 = pneu.Backstepping()
    c3.set_tuning(5e5)
    named = c3.step_many(position_m=a["meas_position_m"][:n], velocity_m_s=a["meas_velocity_m_s"][:n],
                         pressure_p_pa=a["meas_pressure_p_pa"][:n], pressure_n_pa=a["meas_pressure_n_pa"][:n],
                         ref_position_m=a["ref_position_m"][:n], ref_stiffness_n_per_m=a["ref_stiffness_n_per_m"][:n])
    assert np.array_equal(named["qm_p_kg_s"], a["qm_p_kg_s"][:n])
    with pytest.raises(ValueError, match="ref_stiffness_rate_n_per_m_s has 3"):
        c2.step_many(z, z, z, z, z, z, z, z, z, np.zeros(3))


def test_step_many_writes_into_out_bit_for_bit_and_refuses_bad_buffers():
    # out= reuses a previous call's arrays: the same dict and arrays back, the same values as
    # a fresh call, bit for bit, with the table (voltages) and without
    a = pneu.simulate("abry16_test2", bench="abry16_realistic")
    n = 3000
    log = dict(position_m=a["meas_position_m"][:n], velocity_m_s=a["meas_velocity_m_s"][:n],
               pressure_p_pa=a["meas_pressure_p_pa"][:n], pressure_n_pa=a["meas_pressure_n_pa"][:n],
               ref_position_m=a["ref_position_m"][:n], ref_stiffness_n_per_m=a["ref_stiffness_n_per_m"][:n])
    for c in (pneu.Backstepping(), pneu.Backstepping(table=pneu.FlowTable.default())):
        fresh = c.step_many(**log)
        c.reset()
        out = {k: np.full(n, -7.0) for k in fresh}
        arrays = dict(out)
        assert c.step_many(**log, out=out) is out
        assert all(out[k] is arrays[k] for k in out)
        for k in fresh:
            assert np.array_equal(out[k], fresh[k], equal_nan=True), k
        assert not np.any(out["qm_p_kg_s"] == -7.0)
    ro = np.zeros(n)
    ro.flags.writeable = False
    bad = {
        "has no array": {k: v for k, v in out.items() if k != "voltage_n_v"},
        "not an output": {**out, "speed": np.zeros(n)},
        "has 2999 values": {**out, "z1_m": np.zeros(n - 1)},
        "float64": {**out, "z1_m": np.zeros(n, dtype=np.float32)},
        "contiguous": {**out, "z1_m": np.zeros(2 * n)[::2]},
        "not writeable": {**out, "z1_m": ro},
        # one array under two names, and an input written as an output
        "given twice": {**out, "z1_m": out["z3_n"]},
        "also as an input": {**out, "z1_m": log["position_m"]},
    }
    for words, o in bad.items():
        with pytest.raises(ValueError, match=words):
            c.step_many(**log, out=o)


@pytest.mark.parametrize("bench", ["abry16_realistic", "abry16_single_valve", "abry16_single_rod"])
def test_bench_controller_gives_the_runs_commands_bit_for_bit(bench):
    # the controller a bench describes (its characterised table, tuning, model and gains),
    # stepped on a run's own measurements and references, gives that run's commands; the
    # realistic bench's noisy sensors and 100 Hz spools included. Test 2 holds Kcl at the
    # bench's 5e5 N/m, so no retuning is needed.
    b = pneu.Bench.load(bench)
    ctl = b.build_controller()
    assert isinstance(ctl, pneu.Backstepping)
    a = pneu.simulate("abry16_test2", b)
    # test 2 holds y = 0: the reference's derivatives are 0, step_many's defaults
    out = ctl.step_many(**{k: a[f"meas_{k}"] for k in ("position_m", "velocity_m_s", "pressure_p_pa", "pressure_n_pa")},
                        ref_position_m=a["ref_position_m"], ref_stiffness_n_per_m=a["ref_stiffness_n_per_m"])
    for name in ("qm_a_kg_s", "z3_n"):
        assert np.array_equal(out[name], a[name]), name
    if bench == "abry16_single_valve":
        # one valve: its voltage is voltage_p_v of the controller, voltage_v of the run
        assert np.array_equal(out["voltage_p_v"], a["voltage_v"])
    else:
        assert np.array_equal(out["voltage_p_v"], a["voltage_p_v"])
        assert np.array_equal(out["voltage_n_v"], a["voltage_n_v"])
    # a controller without a Python class says so
    with pytest.raises(ValueError, match="pva has no Python class"):
        pneu.Bench.load("abry16_pva").build_controller()


def test_step_many_defaults_are_step_defaults():
    import inspect

    # step's defaults are in its Rust signature, step_many's in Python: held equal here
    step = inspect.signature(pneu._pneu.Backstepping.step).parameters
    many = inspect.signature(pneu.Backstepping.step_many).parameters
    # and step_many's last parameter, out (its output buffers), has no counterpart in step
    assert list(step) + ["out"] == list(many) and many["out"].default is None
    assert all(step[k].default == many[k].default for k in step)
    assert "ref_stiffness_n_per_m" in step and step["ref_stiffness_n_per_m"].default == 3e5


def test_fault_flags_are_named_in_python_and_rust():
    assert [(f.name, f.value) for f in pneu.Fault] == pneu._pneu.fault_flags()
    o = pneu.Backstepping().step(float("nan"), 0.0, 4e5, -1.0)
    f = pneu.Fault(o.fault_bits)
    assert f == pneu.Fault.NON_FINITE_MEASUREMENT | pneu.Fault.PRESSURE_OUT_OF_RANGE
    assert pneu.Fault.NON_FINITE_MEASUREMENT in f
    # the output's repr names the flags (Rust's Debug of Fault)
    assert repr(o).startswith("BacksteppingOutput(qm_p_kg_s=0.0, ") and "voltage_p_v=nan" in repr(o)
    assert repr(o).endswith("saturated=False, fault=Fault(NON_FINITE_MEASUREMENT | PRESSURE_OUT_OF_RANGE))")
    assert "fault=Fault(NONE)" in repr(pneu.Backstepping().step(0.0, 0.0, 4e5, 4e5))


def test_zheng16_models_from_python():
    s = pneu.Spring()
    ma, mb = s.masses_for(15e3, 5e-3)
    assert s.stiffness(ma, mb, 5e-3) == pytest.approx(15e3, rel=1e-12)
    assert s.equilibrium(ma, mb) == pytest.approx(5e-3, abs=1e-12)
    with pytest.raises(ValueError, match="pressure_[ab]_pa"):
        s.masses_for(400e3, 0.0)
    pred = pneu.Predictor()
    p = pred.predict(101325.0, 2e-5, 0.0, "supply", 0.005)
    assert 1.5e5 < p < 653e3
    with pytest.raises(ValueError, match="valve"):
        pred.predict(1e5, 2e-5, 0.0, "open", 0.005)
    c = pneu.PredictiveController(dataclasses.replace(PredictiveParams(), mass_deadband=0.02))
    o = c.update(0.0, 0.0, 101325.0, 101325.0, 15e3, 5e-3)
    assert (o.valve_a, o.valve_b, o.fault_bits) == (1, 1, 0)  # both fill
    assert repr(o) == "PredictiveOutput(valve_a=1, valve_b=1, fault=Fault(NONE))"
    q = pneu.nozzle_mass_flow(15e-6, 7e5, 1e5)
    assert q == pytest.approx(0.8 * 15e-6 * 7e5 * math.sqrt(1.4 / (287 * 293) * (2 / 2.4) ** 6), rel=1e-12)
    qa, qt = pneu.at_transform(2e-4, 2.5e-4, 1.5e-4, 0.01, -0.004)
    assert pneu.at_inverse(2e-4, 2.5e-4, 1.5e-4, qa, qt) == pytest.approx((0.01, -0.004), abs=1e-15)
    pid = pneu.PidSpring()
    o = pid.step(0.01, 0.0, 3e5, 3e5, 5e3, 0.0)
    assert o.desired_force_n == -50.0 and o.command < 0.0 and o.fault_bits == 0
    # the voltage is the command on the valve's map: 5 V neutral, 5 V half span
    assert o.voltage_v == pytest.approx(5.0 + 5.0 * o.command)
    assert pid.step(float("nan"), 0.0, 3e5, 3e5, 5e3, 0.0).fault_bits != 0


def test_single_valve_law_from_python_gives_one_voltage_that_realises_the_active_flow():
    import math

    table = pneu.FlowTable.default()
    c = pneu.Backstepping(table=table, single_valve=True)
    # piston 1 mm too far toward +y at equal pressures: vent P and fill N, i.e. spool below
    # the 5 V neutral; one valve, so no second voltage
    o = c.step(0.001, 0.0, 4e5, 4e5)
    assert o.voltage_p_v < 5.0 and math.isnan(o.voltage_n_v)
    # a small error inside the valve's range: the table's flows at the voltage give the law's
    # active flow, (S1)-(S4): qmA = V0*(qP/VP - qN/VN), N seeing the mirrored voltage
    o = c.step(1e-5, 0.0, 4e5, 4e5, ref_stiffness_n_per_m=3e5)
    p = pneu.params.BacksteppingParams().cylinder
    v0, s = p.half_volume_m3, p.area_m2
    vp, vn = v0 + s * 1e-5, v0 - s * 1e-5
    qp, qn = table.flow(4e5, o.voltage_p_v), table.flow(4e5, 10.0 - o.voltage_p_v)
    # inside the valve's range (-3.03 g/s at 4.28 V): the inverse is exact, not clipped
    assert not o.saturated and 0.0 < o.voltage_p_v < 5.0
    assert v0 * (qp / vp - qn / vn) == pytest.approx(o.qm_a_kg_s, rel=1e-9, abs=1e-12)
    many = c.step_many([1e-5, 2e-5], 0.0, 4e5, 4e5)
    assert math.isnan(many["voltage_n_v"][0]) and 0.0 <= many["voltage_p_v"][1] <= 10.0
    with pytest.raises(ValueError, match="single_valve needs the valve's flow table"):
        pneu.Backstepping(single_valve=True)
