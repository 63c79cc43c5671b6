"""Property tests from Python (Hypothesis, deterministic via the derandomize setting)."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st

import pneu

finite = st.floats(allow_nan=False, allow_infinity=False)
SETTINGS = settings(max_examples=300, derandomize=True, deadline=None)


@SETTINGS
@given(y=st.floats(-0.0249, 0.0249), qp=st.floats(-0.03, 0.03), qn=st.floats(-0.03, 0.03))
def test_at_round_trip(y, qp, qn):
    s, v0 = 7.238e-3, 2.0095e-4
    vp, vn = v0 + s * y, v0 - s * y
    back = pneu.at_inverse(v0, vp, vn, *pneu.at_transform(v0, vp, vn, qp, qn))
    assert math.isclose(back[0], qp, abs_tol=1e-15) and math.isclose(back[1], qn, abs_tol=1e-15)


@SETTINGS
@given(p1=st.floats(1e4, 1e6), p2=st.floats(1e4, 1e6))
def test_nozzle_flow_is_odd_and_zero_at_equal_pressure(p1, p2):
    assert pneu.nozzle_mass_flow(1e-5, p1, p2) == -pneu.nozzle_mass_flow(1e-5, p2, p1)
    assert pneu.nozzle_mass_flow(1e-5, p1, p1) == 0.0


@SETTINGS
@given(m=st.floats(1.0, 500.0), ratio=st.floats(2.0, 1e5), extra=st.floats(1.0, 5.0))
def test_tuning_reproduces_kcl_bcl(m, ratio, extra):
    kcl = m * ratio
    bcl = pneu.min_damping(m, kcl) * extra
    t = pneu.Tuning(m, kcl, bcl)
    assert math.isclose(m * (t.c1_per_s * t.c2_per_s + 1), kcl, rel_tol=1e-9)
    assert math.isclose(m * (t.c1_per_s + t.c2_per_s), bcl, rel_tol=1e-9)


_CTL = pneu.Backstepping(table=pneu.FlowTable.default())


@SETTINGS
@given(y=finite, v=finite, pp=finite, pn=finite, yd=finite, kd=finite)
def test_step_never_raises_and_commands_stay_bounded(y, v, pp, pn, yd, kd):
    o = _CTL.step(y, v, pp, pn, yd, 0.0, 0.0, 0.0, kd, 0.0)
    assert abs(o.qm_p_kg_s) <= 0.025 and abs(o.qm_n_kg_s) <= 0.025
    assert 0.0 <= o.voltage_p_v <= 10.0 and 0.0 <= o.voltage_n_v <= 10.0
