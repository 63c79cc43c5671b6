"""Tuning helpers of [Abry16] Sec. VII: gains, natural frequency and damping, and the
regulation transfer function (49) as a python-control ``TransferFunction``."""

from __future__ import annotations

from typing import Any

from pneu._pneu import Tuning, min_damping

__all__ = ["Tuning", "min_damping", "regulation_tf"]


def regulation_tf(kcl_n_per_m: float, bcl_n_s_per_m: float | None = None, mass_kg: float = 125.0) -> Any:
    """``z1/Fext = -1/(M s² + Bcl s + Kcl)`` (m/N), eq. (49), validated by (43); needs
    the ``control`` extra (python-control)."""
    from pneu._optional import require

    control: Any = require("control", "regulation_tf")

    t = Tuning(mass_kg, kcl_n_per_m, bcl_n_s_per_m)
    return control.tf([-1.0], [mass_kg, t.bcl_n_s_per_m, t.kcl_n_per_m])
