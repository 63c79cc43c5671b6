"""Gymnasium environments on :class:`pneu.BatchBench`: the [Abry16] task of tracking a position
and a pneumatic stiffness at once, with the valve voltages as the action (the ``gym`` extra,
``pip install 'pneu[gym]'``).

**Task.** Each episode starts at rest at mid-stroke with the bench's initial pressures, and
draws a position reference ``yd`` uniform in ``±position_range`` times the half stroke and a
stiffness reference ``Kd`` log-uniform in the bench's reachable ``Kpneu`` at mid-stroke
(([Abry16] (14) with both chambers between atmosphere and supply), shrunk by 20 % at each end.
The references hold for the episode. The reward per step (one controller period) is

``r = -((y - yd) / position_scale_m)² - (ln(Kpneu / Kd))²``

from the true position ``y`` and stiffness ``Kpneu``: 0 when both are met; 1 mm off costs as
much as a factor e off in stiffness. An episode ends (``terminated``) when the piston reaches
an end of its stroke or the plant goes non-finite, and is truncated after ``max_steps``.

**Observation** (float64, SI, pressures absolute Pa): ``[meas_position_m, meas_velocity_m_s,
meas_pressure_p_pa, meas_pressure_n_pa, ref_position_m, ref_stiffness_n_per_m]``: what a
controller measures, and its references. ``info`` gives the true ``position_m`` and
``kpneu_n_per_m``.

**Action** (float64): the valve voltages in V (``[voltage_p_v, voltage_n_v]`` for two
servovalves, ``[voltage_v]`` for one proportional valve), in ``neutral ± half_span``; values
outside are clipped.
"""

from __future__ import annotations

import math
import os
from typing import Any, Union

import numpy as np

from pneu._optional import require
from pneu.batch import BatchBench
from pneu.files import Bench, as_bench

require("gymnasium", "pneu.gym")  # a clear ImportError naming the extra when it is missing
import gymnasium  # noqa: E402
from gymnasium import spaces  # noqa: E402

#: observation names, in order
OBSERVATION_NAMES = ("meas_position_m", "meas_velocity_m_s", "meas_pressure_p_pa", "meas_pressure_n_pa",
                     "ref_position_m", "ref_stiffness_n_per_m")
#: the BatchBench columns the observation and the reward use
_MEAS = slice(0, 4)
_Y, _KPNEU = 4, 9


class _Task:
    """The spaces, references and reward of one bench (shared by both environments)."""

    def __init__(self, bench: Bench, position_range: float, position_scale_m: float, max_steps: int) -> None:
        if not 0.0 <= position_range < 1.0:
            raise ValueError(f"position_range = {position_range} must be in [0, 1) (a fraction of the half stroke)")
        if not 1e-9 <= position_scale_m <= 1e3:
            # below a nanometre the squared error of a stroke overflows and the reward is -inf
            raise ValueError(f"position_scale_m = {position_scale_m} must be in [1e-9, 1e3] m")
        if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
            raise ValueError(f"max_steps = {max_steps!r} must be a whole number >= 1")
        v = bench.valves
        if v.kind not in ("servovalves", "proportional"):
            raise ValueError(f"the environments drive voltage-commanded valves (servovalves, proportional), "
                             f"not {v.kind!r}")
        s = bench.check()
        self.half_stroke_m = float(s["geometry"]["half_stroke_m"])
        mid = next(r for r in s["kpneu"] if r["position_m"] == 0.0)
        self.k_range = (1.2 * mid["min_n_per_m"], 0.8 * mid["max_n_per_m"])
        self.position_range, self.position_scale_m, self.max_steps = position_range, position_scale_m, max_steps
        n_act = 2 if v.kind == "servovalves" else 1
        lo, hi = v.neutral_voltage_v - v.half_span_v, v.neutral_voltage_v + v.half_span_v
        self.action_space = spaces.Box(lo, hi, shape=(n_act,), dtype=np.float64)
        ps = float(bench.supply.pressure_pa)
        h = self.half_stroke_m
        # measured signals carry noise and offsets: their bounds are wide, not tight
        low = np.array([-2 * h, -100.0, 0.0, 0.0, -h, 0.0])
        high = np.array([2 * h, 100.0, 3 * ps, 3 * ps, h, 10 * self.k_range[1]])
        self.observation_space = spaces.Box(low, high, dtype=np.float64)

    def references(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``(n, 2)``: ``yd`` (m), ``Kd`` (N/m)."""
        yd = rng.uniform(-self.position_range, self.position_range, n) * self.half_stroke_m
        kd = np.exp(rng.uniform(math.log(self.k_range[0]), math.log(self.k_range[1]), n))
        return np.stack([yd, kd], axis=1)

    def observe(self, raw: np.ndarray, refs: np.ndarray) -> np.ndarray:
        out = np.concatenate([raw[:, _MEAS], refs], axis=1)
        return np.clip(out, self.observation_space.low, self.observation_space.high)

    def reward(self, raw: np.ndarray, refs: np.ndarray) -> np.ndarray:
        ey = (raw[:, _Y] - refs[:, 0]) / self.position_scale_m
        ek = np.log(np.maximum(raw[:, _KPNEU], 1e-9) / refs[:, 1])
        return -(ey * ey) - ek * ek  # type: ignore[no-any-return]

    def terminated(self, raw: np.ndarray, status: np.ndarray) -> np.ndarray:
        return (np.abs(raw[:, _Y]) >= 0.999 * self.half_stroke_m) | (status == 2)  # type: ignore[no-any-return]

    def info(self, raw: np.ndarray) -> dict[str, np.ndarray]:
        return {"position_m": raw[:, _Y].copy(), "kpneu_n_per_m": raw[:, _KPNEU].copy()}


def _seed_of(rng: np.random.Generator) -> int:
    return int(rng.integers(0, 2**63 - 1))


class StiffnessEnv(gymnasium.Env):  # type: ignore[type-arg]
    """One bench (default the [Abry16] realistic bench); see the module for the task, the
    spaces (SI units) and the reward."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, bench: Union[Bench, str, "os.PathLike[str]"] = "abry16_realistic", *,
                 max_steps: int = 500, position_range: float = 0.5, position_scale_m: float = 1e-3) -> None:
        b = as_bench(bench)
        self.task = _Task(b, position_range, position_scale_m, max_steps)
        self.action_space = self.task.action_space
        self.observation_space = self.task.observation_space
        self._bench = BatchBench(b, 1, threads=1)
        self._refs = np.zeros((1, 2))
        self._steps = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._refs = self.task.references(self.np_random, 1)
        raw = self._bench.reset(_seed_of(self.np_random), 0.0)
        self._steps = 0
        return self.task.observe(raw, self._refs)[0], {k: v[0] for k, v in self.task.info(raw).items()}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        box = self.task.action_space
        a = np.clip(np.asarray(action, dtype=np.float64), box.low, box.high)
        raw, status = self._bench.step(a.reshape(1, -1))
        self._steps += 1
        term = bool(self.task.terminated(raw, status)[0])
        info = {k: v[0] for k, v in self.task.info(raw).items()}
        return (self.task.observe(raw, self._refs)[0], float(self.task.reward(raw, self._refs)[0]), term,
                self._steps >= self.task.max_steps, info)


class StiffnessVectorEnv(gymnasium.vector.VectorEnv):  # type: ignore[type-arg]
    """``num_envs`` copies of :class:`StiffnessEnv` on one :class:`pneu.BatchBench`, stepped
    together with the GIL released. Finished episodes reset at the next step (Gymnasium's
    next-step autoreset): that step ignores their action and returns their first observation
    with reward 0."""

    metadata: dict[str, Any] = {"render_modes": [], "autoreset_mode": gymnasium.vector.AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int, bench: Union[Bench, str, "os.PathLike[str]"] = "abry16_realistic", *,
                 max_steps: int = 500, position_range: float = 0.5, position_scale_m: float = 1e-3,
                 threads: int | None = None) -> None:
        b = as_bench(bench)
        self.task = _Task(b, position_range, position_scale_m, max_steps)
        self.num_envs = int(num_envs)
        self._bench = BatchBench(b, self.num_envs, threads)
        self.single_action_space = self.task.action_space
        self.single_observation_space = self.task.observation_space
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self._refs = np.zeros((self.num_envs, 2))
        self._steps = np.zeros(self.num_envs, dtype=np.int64)
        self._done = np.zeros(self.num_envs, dtype=bool)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None:
            self._np_random, self._np_random_seed = gymnasium.utils.seeding.np_random(seed)
        self._refs = self.task.references(self.np_random, self.num_envs)
        raw = self._bench.reset(_seed_of(self.np_random), 0.0)
        self._steps[:] = 0
        self._done[:] = False
        return self.task.observe(raw, self._refs), self.task.info(raw)

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        box = self.task.action_space
        a = np.clip(np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1), box.low, box.high)
        raw, status = self._bench.step(a)
        self._steps += 1
        reward = self.task.reward(raw, self._refs)
        term = self.task.terminated(raw, status)
        trunc = self._steps >= self.task.max_steps
        restart = np.flatnonzero(self._done)
        if restart.size:
            # next-step autoreset: these lanes finished last step; they start again now
            self._refs[restart] = self.task.references(self.np_random, restart.size)
            for i in restart:
                self._bench.reset_lane(int(i), _seed_of(self.np_random), 0.0)
            self._steps[restart] = 0
            reward[restart] = 0.0
            term[restart] = False
            trunc[restart] = False
        self._done = term | trunc
        return self.task.observe(raw, self._refs), reward, term, trunc, self.task.info(raw)
