"""Batched benches for learning controllers: ``BatchBench(bench, n)`` steps ``n`` independent
copies of a bench's plant, sensors and valve dead time by one controller period from a numpy
array of valve commands, with the GIL released and the lanes spread over threads
(``pneu_sim::batch``). There is no controller: the caller's policy is the controller.

``step`` writes into two arrays the object owns and returns them themselves, not copies: they
are overwritten by the next ``step`` or ``reset`` (copy what you keep). Observation columns
(SI, pressures absolute Pa) are :attr:`BatchBench.observation_names`: the four measured signals
(what a controller may use), then the true position, velocity and pressures, the pneumatic
force (N), the pneumatic stiffness ``Kpneu`` of [Abry16] (14) (N/m) and the air drawn from the
supply (kg). Lanes do not depend on each other or on the thread count: lane ``i`` of a batch
is the same as a batch of one reset with seed ``seed + i``.
"""

from __future__ import annotations

import os
from typing import Any, Union

import numpy as np

from pneu import _pneu
from pneu.files import Bench, as_bench

#: a lane's status after a step: stepped, a non-finite command replaced by the idle command,
#: a state gone non-finite (the lane holds until reset)
STATUS = {0: "ok", 1: "bad_command", 2: "diverged"}


def _real(x: Any, name: str) -> np.ndarray:
    """``x`` as an array of real numbers; complex, text or object arrays are a ``TypeError``
    naming ``name`` (numpy would drop an imaginary part or fail deep inside)."""
    a = np.asarray(x)
    if a.dtype.kind not in "biuf":
        raise TypeError(f"{name} must be real numbers, not {a.dtype}")
    return a


class BatchBench:
    """``n`` copies of ``bench`` (a shipped name, a ``.toml`` path or a :class:`pneu.Bench`) on
    ``threads`` worker threads (default: one per CPU)."""

    def __init__(self, bench: Union[Bench, str, "os.PathLike[str]"], n: int, threads: int | None = None) -> None:
        self.bench = as_bench(bench)
        self._b = _pneu.BatchBench(self.bench._json(), n, threads)
        #: number of lanes
        self.n: int = self._b.n
        #: one step's length: the bench controller's sample period (s)
        self.sample_period_s: float = self._b.sample_period_s
        #: the valves' command kind (``servo``, ``proportional``, ``on_off``, ``flows``)
        self.command_kind: str = self._b.command_kind
        #: names (with units) of a command row's values
        self.command_names: list[str] = list(self._b.command_names)
        #: names (with units) of the observation columns
        self.observation_names: list[str] = list(self._b.observation_names)

    def reset(self, seed: int = 0, position_m: Any = 0.0) -> np.ndarray:
        """Every lane at rest at ``position_m`` (m from mid-stroke; a scalar or one per lane)
        with the bench's initial pressures; lane ``i``'s sensor noise seeded ``seed + i``.
        Returns the ``(n, len(observation_names))`` observation array."""
        y = np.asarray(_real(position_m, "position_m"), dtype=np.float64)
        if y.shape not in ((), (self.n,)):
            raise ValueError(f"position_m must be a scalar or of shape ({self.n},); got {y.shape}")
        return self._b.reset(int(seed), np.atleast_1d(y).tolist())  # type: ignore[no-any-return]

    def reset_lane(self, i: int, seed: int, position_m: float = 0.0) -> None:
        """Lane ``i`` alone at rest at ``position_m``, its noise seeded ``seed``; its row of the
        observation array is updated."""
        self._b.reset_lane(int(i), int(seed), float(position_m))

    def step(self, commands: Any, force_n: Any = None) -> tuple[np.ndarray, np.ndarray]:
        """Advances every lane by one sample period under ``commands`` (``(n,
        len(command_names))``: valve voltages in V, on/off positions as -1/0/+1, or flows in
        kg/s) and the motor force ``force_n`` on each lane (N, toward ``-y``; default 0).
        Returns ``(observations, status)``: the ``(n, 11)`` float64 array and the ``(n,)``
        uint8 status (:data:`STATUS`), the same array objects at every call."""
        c = np.ascontiguousarray(_real(commands, "commands"), dtype=np.float64)
        want = (self.n, len(self.command_names))
        if c.shape != want:
            # never reshaped: a (k, n) or flat array would send commands to the wrong lanes
            raise ValueError(f"commands must have shape (n, {want[1]}) = {want}, one row per lane; got {c.shape}")
        f = None
        if force_n is not None:
            fa = np.asarray(_real(force_n, "force_n"), dtype=np.float64)
            if fa.shape not in ((), (self.n,)):
                raise ValueError(f"force_n must be a scalar or of shape ({self.n},); got {fa.shape}")
            f = np.ascontiguousarray(np.broadcast_to(fa, (self.n,)))
        return self._b.step(c, f)  # type: ignore[no-any-return]

    def __repr__(self) -> str:
        return f"BatchBench({self.bench['name']!r}, n={self.n}, {self.command_kind} commands)"
