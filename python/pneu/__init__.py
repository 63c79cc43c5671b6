"""pneu: models, simulation and control of electro-pneumatic actuators.

Implements [Abry16] (backstepping position control with real-time closed-loop stiffness and
damping tuning) and [Zheng16] (the cylinder as a variable-stiffness spring). All quantities
are SI; pressures are absolute Pa.
"""

from pneu._pneu import (
    PREVIEW_ROWS,
    BacksteppingOutput,
    FlowTable,
    SimulationError,
    Trace,
    Tuning,
    __version__,
    at_inverse,
    at_transform,
    bench_names,
    bench_toml,
    min_damping,
    nozzle_mass_flow,
    run_scenario,
    scenario_names,
    scenario_toml,
    shipped_scenario_names,
)
from pneu.faults import Fault
from pneu.control import Backstepping, PidSpring, PredictiveController, Predictor, Spring
from pneu import params
from pneu.design import DesignMap, SpringRegion, design, spring, tune
from pneu.sizing import Sizing, size
from pneu.identify import Identification, Replay, identify, replay
from pneu.flow_table import TableFit, fit_table, read_table
from pneu.files import Bench, Scenario
from pneu.results import (ControllerError, LoggedRun, ScenarioReport, SimResult, SpringMetrics, StiffnessMeasure,
                          StrictRunError, reproduce, simulate, simulate_to_logs, sweep_kcl)
from pneu.tuning import regulation_tf
from pneu.linear import linearize, margins
from pneu.studies import study
from pneu.batch import BatchBench
from pneu.fmu import cosimulate, export_fmu, scenario_inputs
from pneu.pil import PilRun, simulate_pil

__all__ = [
    "Backstepping",
    "BatchBench",
    "cosimulate",
    "export_fmu",
    "scenario_inputs",
    "Fault",
    "Bench",
    "DesignMap",
    "Scenario",
    "design",
    "tune",
    "spring",
    "SpringRegion",
    "Sizing",
    "size",
    "Identification",
    "TableFit",
    "fit_table",
    "read_table",
    "identify",
    "Replay",
    "replay",
    "bench_names",
    "scenario_toml",
    "shipped_scenario_names",
    "BacksteppingOutput",
    "FlowTable",
    "PidSpring",
    "PredictiveController",
    "Predictor",
    "ScenarioReport",
    "SimResult",
    "LoggedRun",
    "PREVIEW_ROWS",
    "simulate_to_logs",
    "simulate_pil",
    "PilRun",
    "SimulationError",
    "Spring",
    "SpringMetrics",
    "StiffnessMeasure",
    "StrictRunError",
    "ControllerError",
    "linearize",
    "margins",
    "Trace",
    "Tuning",
    "__version__",
    "at_inverse",
    "at_transform",
    "bench_toml",
    "min_damping",
    "nozzle_mass_flow",
    "params",
    "run_scenario",
    "scenario_names",
    "regulation_tf",
    "reproduce",
    "simulate",
    "sweep_kcl",
    "study",
]
