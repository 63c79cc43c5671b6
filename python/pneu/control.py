"""Controllers and models of pneu-core, taking the dataclasses of :mod:`pneu.params`.

Each class is the Rust type itself (a thin subclass that turns the parameter dataclass into
the strict JSON the Rust constructor validates); every method runs in Rust.
"""

from __future__ import annotations

import dataclasses
import json
from typing import Any

import numpy as np
import numpy.typing as npt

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
    :class:`FlowTable` it also returns the two valve voltages (Sec. III-C).

    ``single_valve=True`` (with the table of one side of the valve, symmetric about its neutral
    voltage) runs the law on one 5/3 proportional valve (beyond the paper,
    ``pneu_core::control::SingleValveController``): ``voltage_p_v`` is that valve's voltage
    and ``voltage_n_v`` is NaN; the stiffness reference is logged but not tracked."""

    def __new__(cls, params: Any = None, table: _pneu.FlowTable | None = None,
                single_valve: bool = False) -> "Backstepping":
        return super().__new__(cls, to_json(params if params is not None else BacksteppingParams()), table,
                               single_valve)

    def step_many(  # type: ignore[override]
        self,
        position_m: npt.ArrayLike,
        velocity_m_s: npt.ArrayLike,
        pressure_p_pa: npt.ArrayLike,
        pressure_n_pa: npt.ArrayLike,
        ref_position_m: npt.ArrayLike = 0.0,
        ref_velocity_m_s: npt.ArrayLike = 0.0,
        ref_acceleration_m_s2: npt.ArrayLike = 0.0,
        ref_jerk_m_s3: npt.ArrayLike = 0.0,
        ref_stiffness_n_per_m: npt.ArrayLike = 3e5,
        ref_stiffness_rate_n_per_m_s: npt.ArrayLike = 0.0,
        out: dict[str, npt.NDArray[np.float64]] | None = None,
    ) -> dict[str, npt.NDArray[np.float64]]:
        """:meth:`step` over a whole log in one call (the GIL released): array-likes of one
        length (lists, arrays, a scalar broadcast), named and defaulted as in :meth:`step`
        and as the trace columns are named (``position_m``, ``ref_stiffness_n_per_m``).
        Returns ``{term: array}`` for the law's terms (``qm_p_kg_s`` ... ``fault_bits``) and
        the voltages (NaN without a flow table).

        ``out``: such a dict (a previous call's, or one of writable, contiguous float64
        arrays of the log's length under the same names), written in place and returned.
        Logs run one after another then reuse their memory, where fresh output arrays
        cost the operating system's page faults, about half the call for the law alone
        (BENCHMARKS.md). A missing or extra name, a wrong length or dtype, a
        read-only array, or an array given twice or also as an input is a ``ValueError``."""
        args = [position_m, velocity_m_s, pressure_p_pa, pressure_n_pa, ref_position_m, ref_velocity_m_s,
                ref_acceleration_m_s2, ref_jerk_m_s3, ref_stiffness_n_per_m, ref_stiffness_rate_n_per_m_s]
        arrays = [np.asarray(a, dtype=np.float64) for a in args]
        n = arrays[0].shape
        if len(n) != 1:
            raise ValueError(f"position_m must be one-dimensional, got shape {n}")
        # a scalar goes as one value, which the Rust loop repeats: no n-long copy of it
        cols = [a.reshape(1) if a.ndim == 0 else np.ascontiguousarray(a) for a in arrays]
        y, v, pp, pn, r, rv, ra, rj, rk, rkd = cols
        return super().step_many(y, v, pp, pn, r, rv, ra, rj, rk, rkd, out=out)  # type: ignore[no-any-return]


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


def _dataclass(cls: Any, d: dict[str, Any]) -> Any:
    """The parameter dataclass ``cls`` with the values of ``d`` (a Rust struct as JSON), nested
    dataclasses included; every field of ``cls`` must be in ``d``."""
    default = cls()
    kw = {}
    for f in dataclasses.fields(cls):
        v, inner = d[f.name], getattr(default, f.name)
        kw[f.name] = _dataclass(type(inner), v) if dataclasses.is_dataclass(inner) else v
    return cls(**kw)


def from_bench_parts(kind: str, params_json: str, table: Any) -> Any:
    """The controller a built bench describes, from its parts (``BuiltBench.controller_parts``):
    what :meth:`pneu.Bench.build_controller` returns."""
    d = json.loads(params_json)
    if kind == "predictive":
        return PredictiveController(_dataclass(PredictiveParams, d))
    t = None if table is None else _pneu.FlowTable(*table)
    return Backstepping(_dataclass(BacksteppingParams, d), table=t, single_valve=kind == "single_valve")
