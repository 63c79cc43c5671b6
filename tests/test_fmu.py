"""The bench and its controller as FMI 2.0 co-simulation FMUs (issue 28), run by FMPy.

The closed loop of the two FMUs, FMPy as the master, is ``pneu run`` bit for bit: the FMUs
step the same code in the same order on the same seeds, so any difference is a defect, and
the comparison is exact (``array_equal``), not within a tolerance."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import pneu
from pneu import _pneu

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402


@pytest.fixture(scope="module")
def fmus(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("fmu")
    out = {
        "abry16_bench": pneu.export_fmu("abry16_realistic", d / "abry16_bench.fmu"),
        "abry16_controller": pneu.export_fmu("abry16_realistic", d / "abry16_controller.fmu", controller=True),
        "zheng16_bench": pneu.export_fmu("zheng16_onoff", d / "zheng16_bench.fmu", motion="zheng16_exp1"),
        "zheng16_controller": pneu.export_fmu("zheng16_onoff", d / "zheng16_controller.fmu", controller=True),
    }
    return out


def _same_as_run(t: np.ndarray, co: dict[str, np.ndarray], scenario: "str | pneu.Scenario", bench: str) -> int:
    r = pneu.simulate(scenario, bench)
    arrays = r.trace.arrays()
    np.testing.assert_array_equal(t, arrays["time_s"] if "time_s" in arrays else r.trace.time_s)
    shared = [n for n in co if n in arrays]
    for n in shared:
        assert np.array_equal(co[n], np.asarray(arrays[n]), equal_nan=True), f"{n} differs from pneu run"
    return len(shared)


def test_the_library_is_in_the_package() -> None:
    assert _pneu.fmu_binary_available()


def test_the_field_docs_table_is_what_the_generator_writes() -> None:
    root = Path(__file__).resolve().parents[1]
    r = subprocess.run([sys.executable, str(root / "scripts" / "gen_field_docs.py"), "--check"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_abry16_test1_through_the_two_fmus_is_pneu_run_bit_for_bit(fmus: dict[str, Path]) -> None:
    # test 1 retunes Kcl at 6.25, 12.5 and 18.75 s: through fmi2SetReal on kcl_n_per_m
    t, co = pneu.cosimulate(fmus["abry16_bench"], fmus["abry16_controller"], "abry16_test1", "abry16_realistic")
    assert len(t) == 12_500
    n = _same_as_run(t, co, "abry16_test1", "abry16_realistic")
    # states, readings, references' effect, command and the law's terms
    assert n >= 30
    for name in ("position_m", "meas_pressure_p_pa", "voltage_p_v", "z3_n", "kcl_n_per_m"):
        assert name in co
    # the retunes reached the law: the recorded Kcl steps through the schedule
    assert sorted(set(co["kcl_n_per_m"].tolist())) == [1e5, 5e5, 1e6, 1.5e6]
    assert not co["fault"].any()


def test_zheng16_exp1_through_the_two_fmus_is_pneu_run_bit_for_bit(fmus: dict[str, Path]) -> None:
    # the hand's motion is carried by the bench FMU (exported with motion="zheng16_exp1")
    t, co = pneu.cosimulate(fmus["zheng16_bench"], fmus["zheng16_controller"], "zheng16_exp1", "zheng16_onoff")
    assert len(t) == 24_000
    assert _same_as_run(t, co, "zheng16_exp1", "zheng16_onoff") >= 20
    assert set(np.unique(co["valve_p"])) <= {-1.0, 0.0, 1.0}


@pytest.mark.parametrize("bench, scenario", [
    ("abry16_pva", "abry16_test1"),            # PVA state feedback (no Kcl, Bcl tuning)
    ("abry16_single_valve", "abry16_test1"),   # the [Abry16] law on one 5/3 valve
    ("abry16_single_rod", "abry16_test1"),     # the law on a single-rod cylinder
    ("abry16_tube", "abry16_test1"),           # 2 m of tube between each valve and its chamber
    ("abry16_regulator", "abry16_test1"),      # a supply that sags behind its regulator
    ("abry16_ideal", "abry16_test1"),          # ideal flow sources (kg/s commands)
    ("zheng16_proportional", "zheng16_pid"),   # the [Zheng16] PID spring, imposed motion
])
def test_every_controller_kind_through_the_two_fmus_is_pneu_run(bench: str, scenario: str, tmp_path: Path) -> None:
    sc = pneu.Scenario.load(scenario)
    sc["duration_s"] = 4.0
    if bench == "abry16_pva":
        sc["tuning"] = []
    motion = sc if sc.to_dict().get("motion") else None
    b = pneu.export_fmu(bench, tmp_path / "b.fmu", motion=motion)
    c = pneu.export_fmu(bench, tmp_path / "c.fmu", controller=True)
    t, co = pneu.cosimulate(b, c, sc, bench)
    assert _same_as_run(t, co, sc, bench) >= 15


@pytest.mark.parametrize("bench", pneu.bench_names())
def test_every_shipped_bench_exports_two_valid_fmus(bench: str, tmp_path: Path) -> None:
    for controller in (False, True):
        path = pneu.export_fmu(bench, tmp_path / f"{bench}.fmu", controller=controller)
        problems = validate_fmu(str(path))
        assert problems == [], problems
        md = read_model_description(str(path))
        assert md.coSimulation.modelIdentifier == "pneu_fmu"
        names = {v.name: v for v in md.modelVariables}
        # units on the connectors, from the names' suffixes
        assert names["meas_pressure_p_pa"].unit == "Pa"
        # parameters are described by the bench fields' own docs
        assert names["bench.supply.pressure_pa"].description.startswith("Supply pressure (Pa absolute)")
        assert len(names["bench_hash"].start) == 16
        with zipfile.ZipFile(path) as z:
            assert "binaries/linux64/pneu_fmu.so" in z.namelist()
            assert "resources/bench.toml" in z.namelist()


def _logging_slave(path: Path) -> tuple[FMU2Slave, dict, list[str], str]:
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, \
        fmi2CallbackFreeMemoryTYPE, fmi2StepFinishedTYPE, fmi2True
    from fmpy import calloc, free

    md = read_model_description(str(path))
    unzipdir = extract(str(path))
    messages: list[str] = []

    def log(_env, _name, _status, _category, message):  # type: ignore[no-untyped-def]
        messages.append(message.decode())

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(log)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    callbacks.stepFinished = fmi2StepFinishedTYPE()
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="pneu_fmu", instanceName="t")
    fmu.instantiate(callbacks=callbacks, loggingOn=fmi2True)
    fmu._keep = (callbacks, log)  # the ctypes callbacks must outlive the instance
    return fmu, {v.name: v.valueReference for v in md.modelVariables}, messages, unzipdir


def test_nan_inputs_and_a_wrong_step_are_fmi2error_with_the_variable_named(fmus: dict[str, Path]) -> None:
    fmu, vr, messages, unzipdir = _logging_slave(fmus["abry16_bench"])
    try:
        fmu.setupExperiment(startTime=0.0, stopTime=1.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        with pytest.raises(FMICallException, match="status 3"):
            fmu.setReal([vr["force_command_n"]], [float("nan")])
        assert "force_command_n = NaN is not finite" in messages[-1]
        with pytest.raises(FMICallException, match="status 3"):
            fmu.setReal([vr["voltage_p_v"]], [12.0])
        assert "voltage_p_v = 12 is outside its range [0, 10]" in messages[-1]
        with pytest.raises(FMICallException, match="status 3"):
            fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
        assert "must be a whole number of the sample period 0.002 s" in messages[-1]
        with pytest.raises(FMICallException, match="status 3"):
            fmu.setReal([vr["bench.supply.pressure_pa"]], [6e5])
        assert "fixed parameter" in messages[-1]
        with pytest.raises(FMICallException, match="status 3"):
            fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=2.0)
        assert "passes the stop time 1" in messages[-1]
        # the instance still steps after refused calls
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.002)
    finally:
        fmu.terminate()
        fmu.freeInstance()
        shutil.rmtree(unzipdir, ignore_errors=True)


def test_reset_and_a_saved_state_give_the_same_run_again(fmus: dict[str, Path]) -> None:
    fmu, vr, messages, unzipdir = _logging_slave(fmus["abry16_bench"])
    out = [vr[n] for n in ("position_m", "pressure_p_pa", "meas_pressure_p_pa")]

    def run(steps: int, start: int = 0) -> list[float]:
        for k in range(start, start + steps):
            fmu.doStep(currentCommunicationPoint=k * 0.002, communicationStepSize=0.002)
        return fmu.getReal(out)

    firsts = []
    try:
        for _ in range(2):
            fmu.setupExperiment(startTime=0.0)
            fmu.setReal([vr["voltage_p_v"]], [7.0])
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            firsts.append(run(50))
            state = fmu.getFMUstate()
            later = run(50, 50)
            fmu.setFMUstate(state)
            assert run(50, 50) == later
            fmu.freeFMUstate(state)
            fmu.reset()
        # after fmi2Reset the same run again, bit for bit (the noise seed is a parameter)
        assert firsts[0] == firsts[1]
        assert messages == []
    finally:
        fmu.terminate()
        fmu.freeInstance()
        shutil.rmtree(unzipdir, ignore_errors=True)


def test_a_missing_library_is_a_clean_error(fmus: dict[str, Path], tmp_path: Path) -> None:
    broken = tmp_path / "no_library.fmu"
    with zipfile.ZipFile(fmus["abry16_bench"]) as src, zipfile.ZipFile(broken, "w") as dst:
        for item in src.infolist():
            if not item.filename.startswith("binaries/"):
                dst.writestr(item, src.read(item.filename))
    # FMPy checks the platforms an FMU carries before it loads anything
    with pytest.raises(Exception, match="cannot be simulated on the current platform"):
        fmpy.simulate_fmu(str(broken), stop_time=0.01, output_interval=0.002)


def test_a_parameter_set_before_initialisation_changes_the_bench(fmus: dict[str, Path]) -> None:
    # a lower supply gives a lower chamber pressure under the same full-open command
    ends = []
    for supply in (7e5, 5e5):
        r = fmpy.simulate_fmu(str(fmus["abry16_bench"]), stop_time=0.2, output_interval=0.002,
                              start_values={"bench.supply.pressure_pa": supply, "voltage_p_v": 10.0},
                              output=["pressure_p_pa"])
        ends.append(r["pressure_p_pa"][-1])
    assert ends[1] < ends[0]
    assert ends[1] < 5e5 + 1.0


def test_cli_exports_and_refuses_a_motion_on_a_motor_bench(tmp_path: Path) -> None:
    out = tmp_path / "c.fmu"
    r = subprocess.run([sys.executable, "-m", "pneu.cli", "fmu", "export", "abry16_realistic", str(out), "--controller"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "wrote" in r.stdout and validate_fmu(str(out)) == []
    r = subprocess.run([sys.executable, "-m", "pneu.cli", "fmu", "export", "abry16_realistic", str(tmp_path / "b.fmu"),
                        "--motion", "zheng16_exp1"], capture_output=True, text=True)
    assert r.returncode == 2
    assert "load is a motor" in r.stderr
    assert not (tmp_path / "b.fmu").exists()
    r = subprocess.run([sys.executable, "-m", "pneu.cli", "fmu", "export", "abry16_realistic", str(tmp_path)],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "is a folder" in r.stderr


def test_an_imposed_motion_bench_without_a_motion_takes_it_as_inputs(tmp_path: Path) -> None:
    path = pneu.export_fmu("zheng16_onoff", tmp_path / "hand.fmu")
    names = {v.name for v in read_model_description(str(path)).modelVariables}
    assert {"motion_position_m", "motion_velocity_m_s", "motion_acceleration_m_s2"} <= names
    assert "force_command_n" not in names
    with pytest.raises(ValueError, match="takes the imposed motion as inputs"):
        pneu.cosimulate(path, tmp_path / "unused.fmu", "zheng16_exp1", "zheng16_onoff")


IMPORTER = Path(__file__).resolve().parent / "fmi-import" / "target" / "release" / "fmi-import"


def test_a_second_importer_runs_the_bench_fmu_as_fmpy_does(fmus: dict[str, Path]) -> None:
    # rust-fmi (tests/fmi-import, its own model-description parser and loader), built by
    # scripts/test; on a machine without it (no libclang for its bindgen) the test is skipped
    # there, never in CI
    import os

    if not IMPORTER.is_file():
        if os.environ.get("CI"):
            pytest.fail(f"{IMPORTER} is not built: scripts/test builds it")
        pytest.skip("the second importer (tests/fmi-import) is not built")
    r = subprocess.run([str(IMPORTER), str(fmus["abry16_bench"]), "100", "10"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    theirs = np.array([[float(x) for x in ln.split()] for ln in r.stdout.splitlines()])
    ours = fmpy.simulate_fmu(str(fmus["abry16_bench"]), stop_time=0.2, output_interval=0.002,
                             start_values={"voltage_p_v": 10.0},
                             output=["pressure_p_pa", "meas_pressure_p_pa", "position_m"])
    assert theirs.shape == (100, 4)
    # FMPy records the start too; every sample after it equal, bit for bit
    for i, name in enumerate(["pressure_p_pa", "meas_pressure_p_pa", "position_m"], start=1):
        np.testing.assert_array_equal(theirs[:, i], ours[name][1:])
    np.testing.assert_allclose(theirs[:, 0], ours["time"][1:], rtol=1e-12)
