"""pneu's bench and controller as FMI 2.0 co-simulation FMUs, and a master that runs them.

- :func:`export_fmu` writes the bench's plant, valves and sensors (``controller=False``) or
  its controller (``controller=True``) as an ``.fmu`` for Linux x86-64 (``pneu fmu export``).
- :func:`scenario_inputs` gives what a scenario feeds the loop at each controller sample: the
  references, the spring command, the external force and the tuning in force, named as the
  FMUs' inputs.
- :func:`cosimulate` runs a scenario on the two FMUs with FMPy as the master (``pip install
  fmpy``, or the ``fmu`` extra), in the order of ``pneu run``: in each communication step the
  controller steps on the bench's readings, then the bench steps under its command. With the
  bench's seeds, its result equals ``pneu.simulate`` of the same scenario, bit for bit.

``docs/fmu.md`` shows the FMUs in FMPy, OMSimulator and Simulink.
"""

from __future__ import annotations

import datetime
import os
from pathlib import Path
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np

from pneu import _pneu
from pneu.files import Bench, Scenario, as_bench, as_scenario, check_output

BenchLike = Union[str, "os.PathLike[str]", Bench]
ScenarioLike = Union[str, "os.PathLike[str]", Scenario]


def export_fmu(bench: BenchLike, path: Union[str, "os.PathLike[str]"], controller: bool = False,
               motion: Optional[ScenarioLike] = None) -> Path:
    """Writes ``bench`` (a shipped name, a ``.toml`` or a :class:`~pneu.Bench`) as an FMI 2.0
    co-simulation FMU at ``path`` (written atomically) and returns the path.

    ``controller=False``: the plant, valves and sensors (inputs: the valve commands, and the
    motor's ``force_command_n`` or the imposed motion; outputs: the sensor readings and the
    true states). ``controller=True``: the bench's controller at its sample period (inputs: the
    readings and references; outputs: the command, the fault bits and the controller's terms;
    ``kcl_n_per_m``, ``bcl_n_s_per_m``, ``bcl_minimum`` tunable for an [Abry16] law).
    ``motion``: a scenario whose ``[motion]`` a bench FMU of an imposed-motion bench plays
    itself (otherwise it takes the motion as inputs). Invalid input raises ``ValueError``."""
    b = as_bench(bench)
    m = None if motion is None else as_scenario(motion)._handle()
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    out = check_output(path)
    _pneu.export_fmu(b._handle(), str(out), "controller" if controller else "bench", date, m)
    return out


def scenario_inputs(scenario: ScenarioLike, bench: BenchLike) -> Tuple[np.ndarray, Dict[str, np.ndarray]]:
    """``(time_s, {name: array})``: what ``scenario`` feeds the loop on ``bench`` at each
    controller sample (the scenario checked as ``pneu run`` checks it).

    Columns: ``ref_position_m``, ``ref_velocity_m_s``, ``ref_acceleration_m_s2``,
    ``ref_jerk_m_s3``, ``ref_stiffness_n_per_m`` (the bench's default ``Kpneu`` where the
    scenario sets none), ``ref_stiffness_rate_n_per_m_s``, ``spring_command`` (1 when a
    [Zheng16] spring command is given), ``spring_stiffness_n_per_m``, ``spring_equilibrium_m``,
    ``force_command_n`` (N), and the tuning in force: ``kcl_n_per_m`` (N/m; NaN before the
    scenario's first tuning step), ``bcl_n_s_per_m`` (N·s/m; NaN for the (43) minimum) and
    ``bcl_minimum`` (1 for the minimum)."""
    t, cols = _pneu.scenario_inputs(as_scenario(scenario)._handle(), as_bench(bench)._handle())
    return t, dict(cols)


def cosimulate(bench_fmu: Union[str, "os.PathLike[str]"], controller_fmu: Union[str, "os.PathLike[str]"],
               scenario: ScenarioLike, bench: BenchLike) -> Tuple[np.ndarray, Dict[str, np.ndarray]]:
    """Runs ``scenario`` on the two FMUs exported from ``bench``, FMPy as the master, the
    communication step at the controller's sample period: ``(time_s, {name: array})`` with
    every output of both FMUs at each sample, before the bench steps (the rows of a ``pneu
    run`` trace). The tuning is retuned through ``fmi2SetReal`` where the scenario retunes.

    Per sample ``k`` at ``t = k*Ts``: set the tuning if it changed; pass the bench's readings
    and the scenario's references to the controller; step the controller (its command is for
    ``[t, t+Ts)``); record; pass the command and the force (or motion) to the bench; step the
    bench. Raises ``ImportError`` without FMPy, ``fmpy.fmi1.FMICallException`` (with the FMU's
    logged message) when an FMU refuses a call."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    if any(v.name == "motion_position_m" for v in read_model_description(str(bench_fmu)).modelVariables):
        raise ValueError(f"{bench_fmu} takes the imposed motion as inputs: export it with motion=SCENARIO "
                         "(pneu fmu export --motion) to play the scenario's [motion] inside the FMU")
    t, inputs = scenario_inputs(scenario, bench)
    ts = float(t[1] - t[0]) if len(t) > 1 else 0.0
    fmus: Dict[str, Any] = {}
    vrs: Dict[str, Dict[str, Any]] = {}
    messages: list = []

    def logger(_env: Any, _name: Any, status: int, _category: Any, message: bytes) -> None:
        messages.append((status, message.decode(errors="replace")))

    dirs = []
    for role, path in (("controller", controller_fmu), ("bench", bench_fmu)):
        md = read_model_description(str(path))
        unzipdir = extract(str(path))
        dirs.append(unzipdir)
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName=role)
        fmu.instantiate(loggingOn=False)
        fmu.setupExperiment(startTime=0.0, stopTime=float(len(t)) * ts)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmus[role] = fmu
        vrs[role] = {v.name: v for v in md.modelVariables}
    ctl, plant = fmus["controller"], fmus["bench"]
    cvars, bvars = vrs["controller"], vrs["bench"]
    readings = [n for n in ("meas_position_m", "meas_velocity_m_s", "meas_pressure_p_pa", "meas_pressure_n_pa")]
    ref_names = [n for n in inputs if n in cvars and cvars[n].causality == "input" and n != "spring_command"]
    r_vr = [bvars[n].valueReference for n in readings]
    c_meas_vr = [cvars[n].valueReference for n in readings]
    c_ref_vr = [cvars[n].valueReference for n in ref_names]
    spring_vr = [cvars["spring_command"].valueReference]
    commands = [v.name for v in cvars.values() if v.causality == "output" and v.name in bvars]
    c_cmd_vr = [cvars[n].valueReference for n in commands]
    b_cmd_vr = [bvars[n].valueReference for n in commands]
    force_vr = [bvars["force_command_n"].valueReference] if "force_command_n" in bvars else []
    tunable = "kcl_n_per_m" in cvars
    b_out = [v for v in bvars.values() if v.causality == "output"]
    c_out = [v for v in cvars.values() if v.causality == "output" and v.type == "Real"]
    # the tuning in force, recorded as pneu run records it
    c_out += [cvars[n] for n in ("kcl_n_per_m", "bcl_n_s_per_m") if n in cvars]
    b_out_vr = [v.valueReference for v in b_out]
    c_out_vr = [v.valueReference for v in c_out]
    fault_vr = [cvars["fault"].valueReference]
    n = len(t)
    rec = np.empty((n, len(b_out) + len(c_out) + 1))
    ref_cols = np.column_stack([inputs[k] for k in ref_names]) if ref_names else np.empty((n, 0))
    spring = inputs["spring_command"]
    force = inputs["force_command_n"]
    kcl, bcl, bmin = inputs["kcl_n_per_m"], inputs["bcl_n_s_per_m"], inputs["bcl_minimum"]
    tuned: Optional[Tuple[float, float, float]] = None
    try:
        for k in range(n):
            tk = float(t[k])
            if tunable and not np.isnan(kcl[k]):
                key = (float(kcl[k]), float(bcl[k]), float(bmin[k]))
                if key != tuned:
                    if bmin[k]:
                        ctl.setBoolean([cvars["bcl_minimum"].valueReference], [True])
                        ctl.setReal([cvars["kcl_n_per_m"].valueReference], [key[0]])
                    else:
                        ctl.setBoolean([cvars["bcl_minimum"].valueReference], [False])
                        ctl.setReal([cvars["kcl_n_per_m"].valueReference, cvars["bcl_n_s_per_m"].valueReference],
                                    [key[0], key[1]])
                    tuned = key
            ctl.setReal(c_meas_vr, plant.getReal(r_vr))
            if c_ref_vr:
                ctl.setReal(c_ref_vr, ref_cols[k].tolist())
            ctl.setBoolean(spring_vr, [bool(spring[k])])
            ctl.doStep(tk, ts)
            cmd = ctl.getReal(c_cmd_vr)
            rec[k, : len(b_out)] = plant.getReal(b_out_vr)
            rec[k, len(b_out): -1] = ctl.getReal(c_out_vr)
            rec[k, -1] = ctl.getInteger(fault_vr)[0]
            plant.setReal(b_cmd_vr, cmd)
            if force_vr:
                plant.setReal(force_vr, [float(force[k])])
            plant.doStep(tk, ts)
    finally:
        for fmu in fmus.values():
            fmu.terminate()
            fmu.freeInstance()
        import shutil

        for d in dirs:
            shutil.rmtree(d, ignore_errors=True)
    names = [v.name for v in b_out] + [v.name for v in c_out] + ["fault"]
    return t, {name: rec[:, i] for i, name in enumerate(names)}
