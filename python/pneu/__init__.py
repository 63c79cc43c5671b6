"""pneu: models, simulation and control of electro-pneumatic actuators.

Implements [Abry16] (backstepping position control with real-time closed-loop stiffness and
damping tuning) and [Zheng16] (the cylinder as a variable-stiffness spring). All quantities
are SI; pressures are absolute Pa.
"""

from pneu._pneu import Tuning, __version__, min_damping

__all__ = ["Tuning", "min_damping", "__version__"]
