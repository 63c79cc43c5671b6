"""Tuning helpers of [Abry16] Sec. VII: gains, natural frequency and damping, and the
regulation transfer function (49) as a python-control ``TransferFunction``."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from pneu._pneu import Tuning, min_damping

if TYPE_CHECKING:
    import control

__all__ = ["Tuning", "min_damping", "regulation_tf"]


def regulation_tf(mass_kg: float, kcl_n_per_m: float, bcl_n_s_per_m: float | None = None) -> "control.TransferFunction":
    """The regulation transfer function ``z1/Fext = -1/(M s² + Bcl s + Kcl)`` (m/N) of
    [Abry16] eq. (49), for a moving mass ``mass_kg`` (kg) and the closed-loop stiffness
    (N/m) and damping (N·s/m); ``bcl_n_s_per_m=None`` takes the (43) minimum
    ``2*sqrt(M*(Kcl - M))``. Arguments in :class:`Tuning`'s order, validated by it
    (``ValueError`` naming the bound). Input ``fext_n``, output ``z1_m``. Needs the
    ``control`` extra (python-control)."""
    from pneu._optional import require

    ct: Any = require("control", "regulation_tf")

    t = Tuning(mass_kg, kcl_n_per_m, bcl_n_s_per_m)
    return ct.tf([-1.0], [mass_kg, t.bcl_n_s_per_m, t.kcl_n_per_m], inputs="fext_n", outputs="z1_m",
                 name="abry16_regulation")
