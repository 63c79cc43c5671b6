"""Controllers and models of pneu-core, taking the dataclasses of :mod:`pneu.params`.

Each class is the Rust type itself (a thin subclass that turns the parameter dataclass into
the strict JSON the Rust constructor validates); every method runs in Rust.
"""

from __future__ import annotations

from typing import Any

from pneu import _pneu
from pneu.params import (
    BacksteppingParams,
    PidSpringParams,
    PredictiveParams,
    PredictorParams,
    SpringParams,
    to_json,
)


class Backstepping(_pneu.Backstepping):
    """[Abry16] backstepping position/stiffness controller, eq. (16)-(32); with a
    :class:`FlowTable` it also returns the two valve voltages (Sec. III-C)."""

    def __new__(cls, params: Any = None, table: _pneu.FlowTable | None = None) -> "Backstepping":
        return super().__new__(cls, to_json(params if params is not None else BacksteppingParams()), table)


class PredictiveController(_pneu.PredictiveController):
    """[Zheng16] predictive on/off valve controller (Sec. 3, Fig. 3)."""

    def __new__(cls, params: Any = None) -> "PredictiveController":
        return super().__new__(cls, to_json(params if params is not None else PredictiveParams()))


class PidSpring(_pneu.PidSpring):
    """[Zheng16] PID artificial spring on a proportional valve (Sec. 4)."""

    def __new__(cls, params: Any = None) -> "PidSpring":
        return super().__new__(cls, to_json(params if params is not None else PidSpringParams()))


class Predictor(_pneu.Predictor):
    """Chamber pressure predictor, [Zheng16] eq. (20), (27)-(32)."""

    def __new__(cls, params: Any = None) -> "Predictor":
        return super().__new__(cls, to_json(params if params is not None else PredictorParams()))


class Spring(_pneu.Spring):
    """Single-rod cylinder as a variable-stiffness spring, [Zheng16] eq. (1)-(19)."""

    def __new__(cls, params: Any = None) -> "Spring":
        return super().__new__(cls, to_json(params if params is not None else SpringParams()))
