"""pneu: models, simulation and control of electro-pneumatic actuators.

Implements [Abry16] (backstepping position control with real-time closed-loop stiffness and
damping tuning) and [Zheng16] (the cylinder as a variable-stiffness spring). All quantities
are SI; pressures are absolute Pa.
"""

from pneu._pneu import (
    SimulationError,
    Trace,
    Tuning,
    __version__,
    bench_toml,
    min_damping,
    run_scenario,
    scenario_names,
)

__all__ = [
    "SimulationError",
    "Trace",
    "Tuning",
    "__version__",
    "bench_toml",
    "min_damping",
    "run_scenario",
    "scenario_names",
]
