"""Valves from their datasheets (issue 30, part 2), from Python: ``Bench.new`` puts the
datasheet's rating on the spool valves and derives its tuning on that valve; a bad rating is a
``ValueError`` that names the field."""

import pytest

import pneu

CYL = {"bore_m": 0.04, "rod_m": 0.016, "stroke_m": 0.2, "mass_kg": 2.0, "supply_pa": 6e5}


def test_bench_new_takes_a_datasheet_rating_and_commissions_on_it():
    b = pneu.Bench.new(**CYL, valve_datasheet={"nominal_flow_l_min": 300.0, "critical_ratio": 0.3})
    assert b.valves.datasheet.nominal_flow_l_min == 300.0 and b.valves.datasheet.critical_ratio == 0.3
    # the nozzle-law orifices are not written beside the datasheet, and the file reads back
    assert "[valves.datasheet]" in b.new_text and "supply_area_m2" not in b.new_text
    assert pneu.Bench.from_toml(b.new_text).valves.datasheet.nominal_flow_l_min == 300.0
    # a 300 l/min valve on this 2 kg cylinder: the tuning is verified on the bench itself
    c = b.commissioning
    assert c["verified"], b.commissioning_text
    # the tuning is derived on the datasheet's valve: the MPYE-class default valve, 2.5x
    # larger, gives the same cylinder other probes (its simulated boundary, its verification
    # run). The linear readings agree: the law's flow-table inverse cancels the valve's gain.
    big = pneu.Bench.new(**CYL).commissioning
    assert big["linear_without_dry_friction_kcl"] == pytest.approx(c["linear_without_dry_friction_kcl"], rel=1e-9)
    assert big["simulated_kcl"] != c["simulated_kcl"]
    assert big["verify_dkcl_pct"] != pytest.approx(c["verify_dkcl_pct"], abs=0.1)


@pytest.mark.parametrize("sheet,field", [
    ({"cv": 0.3, "critical_ratio": 1.2}, "critical_ratio"),
    ({"cv": -0.3, "critical_ratio": 0.3}, "cv"),
    ({"cv": 0.3, "kv": 0.3, "critical_ratio": 0.3}, "exactly one of"),
    ({"cv": 0.3}, "critical_ratio"),
    ({"cv": 0.3, "critical_ratio": 0.3, "b": 0.3}, "unknown field"),
])
def test_a_bad_datasheet_is_refused_by_name(sheet, field):
    with pytest.raises(ValueError, match=field):
        pneu.Bench.new(**CYL, valve_datasheet=sheet)


def test_the_linearised_loop_sees_the_datasheet_valve_through_its_characterised_table():
    # the controller inverts the table measured on its own valve, so the loop gain at the valve
    # command is the law's, whatever the valve: at Kcl = 5e5 N/m the force channel's margins on
    # the catalogue-rated valve (22.8 g/s choked) match the fitted valve's (25 g/s) within
    # 0.1 %
    from pneu.linear import margins

    fitted, rated = (margins(pneu.linearize(b, 5e5))["force"] for b in ("abry16_realistic", "abry16_datasheet"))
    for key in ("gain_margin", "phase_margin_deg", "delay_margin_s", "gain_crossover_hz"):
        assert rated[key] == pytest.approx(fitted[key], rel=1e-3), key
    assert rated["closed_loop_stable"] == 1


def test_tune_names_the_datasheet_rating_when_the_valve_flow_binds():
    # at 4e6 N/m a 500 N step needs 70 % more force rate than the 700 l/min valves give (294 N):
    # the larger valve is named by the rating the bench gives, 1190 l/min
    from pneu.design import tune

    (row,) = tune("abry16_datasheet", [4e6], force_n=500.0, overshoot_pct=25.0)
    assert row["binding"].startswith("valve flow: the 500 N step needs 70 % more force rate"), row["binding"]
    assert "datasheet.nominal_flow_l_min >= 1.190e3, now 7.000e2" in row["binding"]
