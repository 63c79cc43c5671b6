"""Type stubs of the compiled extension ``pneu._pneu``."""

import os

import numpy
import numpy.typing

__version__: str

class Tuning:
    """Closed-loop stiffness and damping tuning of [Abry16], eq. (36)-(50).

    Parameters
    ----------
    mass_kg : float
        Moving mass ``M`` (kg), > 0.
    kcl_n_per_m : float
        Closed-loop stiffness ``Kcl`` (N/m); must exceed ``M`` in SI units, eq. (43).
    bcl_n_s_per_m : float or None
        Closed-loop damping ``Bcl`` (N·s/m), at least ``2*sqrt(M*(Kcl - M))``, eq. (43).
        ``None`` selects that minimum (the paper's "Bcl minimal").

    Raises
    ------
    ValueError
        If a parameter is invalid; the message names it and its bound.
    """

    def __init__(self, mass_kg: float, kcl_n_per_m: float, bcl_n_s_per_m: float | None = None) -> None: ...
    @property
    def kcl_n_per_m(self) -> float:
        """Closed-loop stiffness ``Kcl`` (N/m), eq. (36)."""
    @property
    def bcl_n_s_per_m(self) -> float:
        """Closed-loop damping ``Bcl`` (N·s/m), eq. (39)."""
    @property
    def c1_per_s(self) -> float:
        """Gain ``C1`` (1/s), the larger root of eq. (42)."""
    @property
    def c2_per_s(self) -> float:
        """Gain ``C2`` (1/s), the smaller root of eq. (42)."""
    @property
    def natural_frequency_rad_s(self) -> float:
        """``wn = sqrt(Kcl/M)`` (rad/s), eq. (50)."""
    @property
    def damping_ratio(self) -> float:
        """``xi = Bcl/(2*sqrt(Kcl*M))``, eq. (50)."""
    @property
    def static_gain_m_per_n(self) -> float:
        """``G = -1/Kcl`` (m/N), eq. (50)."""

def min_damping(mass_kg: float, kcl_n_per_m: float) -> float:
    """Minimal damping ``2*sqrt(M*(Kcl - M))`` (N·s/m) of eq. (43) of [Abry16]."""

class SimulationError(RuntimeError):
    """A simulation failed; the message gives the simulated time of the failure."""

class Trace:
    """A recorded run: named signal columns (SI units in the names), one row per controller sample."""

    def names(self) -> list[str]:
        """Signal names in column order (``time_s`` excluded)."""
    def groups(self) -> list[str]:
        """Signal groups (log channels) in column order."""
    def arrays(self) -> dict[str, "numpy.typing.NDArray[numpy.float64]"]:
        """``{"time_s": ..., name: ...}`` as float64 arrays."""
    def __len__(self) -> int: ...
    def save_mcap(self, path: str | os.PathLike[str]) -> None:
        """Write as MCAP (JSON messages, one channel per group, ns times), atomically."""
    def save_csv(self, path: str | os.PathLike[str]) -> None:
        """Write as CSV, atomically."""

def scenario_names() -> list[str]:
    """The papers' scenarios: ``abry16_test1`` ... ``abry16_test6``, ``zheng16_exp1``, ``zheng16_exp2``, ``zheng16_pid``."""

def run_scenario(name: str) -> tuple[str, list[tuple[str, Trace]]]:
    """Run a scenario on its default bench: ``(summary_json, [(label, trace), ...])``.

    Raises
    ------
    ValueError
        For an unknown scenario.
    SimulationError
        If the run fails.
    """

def bench_toml(name: str) -> str:
    """A default bench as TOML (``abry16_realistic``, ``abry16_ideal``, ``zheng16_onoff``,
    ``zheng16_onoff_paper``, ``zheng16_proportional``)."""
