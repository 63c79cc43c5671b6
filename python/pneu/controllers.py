"""Your own controller in the loop of ``pneu.simulate``.

Any object with these attributes and methods runs in place of the bench's controller, in the
same sampled-data loop (plant, valves, sensors, faults, recording), so its run gets the same
trace, report, verdict, warnings and figures as a built-in controller::

    class MyController:
        command = "servo"            # what the bench's valves take: "servo" (two servovalve
                                     # voltages), "on_off" (two valve codes -1/0/+1),
                                     # "proportional" (one voltage) or "flows" (two kg/s)
        sample_period_s = 0.002      # s; a whole number of the bench's plant steps
        term_names = ("e_m",)        # optional: signals step returns, recorded in the trace

        def reset(self) -> None: ...                       # before the run, after open loop
        def step(self, t_s, m, r):                         # every sample
            return [u_p, u_n]                              # or ([u_p, u_n], [e])
        def set_tuning(self, kcl_n_per_m, bcl_n_s_per_m):  # optional: the scenario's schedule
            ...

``m`` is a :class:`LoopMeasurement` (``position_m``, ``velocity_m_s``, ``pressure_p_pa``,
``pressure_n_pa``: what the bench's sensors read, SI, absolute pressures) and ``r`` a
:class:`LoopReferences` (``position_m``, ``velocity_m_s``, ``acceleration_m_s2``,
``jerk_m_s3``, ``stiffness_n_per_m``, ``stiffness_rate_n_per_m_s`` and the [Zheng16] spring
command ``spring_stiffness_n_per_m``, ``spring_equilibrium_m``, NaN without one).

A step that raises, returns the wrong shape, or returns a non-finite command (or an on/off
code other than -1, 0, +1) stops the run at that sample: :class:`ControllerError` carries the
sample, its time, the reason, and the run's :class:`~pneu.SimResult` up to the sample before,
whose report warns of the stop; the Python exception is its ``__cause__``. Nothing recorded is
lost, and the plant never integrates a command that was not given.

The cost is one Python call per sample: 1.2 µs per sample more than the built-in law for a
no-op controller, 2.2 µs for :class:`PositionPid`, so a 25 s run at 500 Hz takes 1.8x and 2.4x
the built-in run (``benches/python/python_controller_cost.py``; ``BENCHMARKS.md``, "Python
controller in the loop").
"""

from __future__ import annotations

from typing import Any, Protocol, Sequence, Union, runtime_checkable

from pneu import _pneu
from pneu.results import ControllerError

LoopMeasurement = _pneu.LoopMeasurement
LoopReferences = _pneu.LoopReferences

__all__ = ["Controller", "ControllerError", "LoopMeasurement", "LoopReferences", "PositionPid"]


@runtime_checkable
class Controller(Protocol):
    """The protocol of a controller given to ``pneu.simulate(..., controller=obj)``."""

    command: str
    sample_period_s: float

    def reset(self) -> None:
        """Clear the internal state."""

    def step(self, t_s: float, m: Any, r: Any) -> Union[Sequence[float], tuple[Sequence[float], Sequence[float]]]:
        """The command for this sample (and optionally the terms named by ``term_names``)."""


class PositionPid:
    """A PID position loop on two servovalves with pressure-force damping, written in Python:
    the example of the protocol (not from either paper). With the error ``e = yd - y`` (m) and
    the pneumatic force ``F = area (pP - pN)`` (N),
    ``u = kp e + ki ∫e dt - kd v - kf F`` (V), both valves driven in opposition about
    ``neutral_v``: ``u_P = neutral + u``, ``u_N = neutral - u``, clamped to
    ``[0, 2 neutral]``. The derivative acts on the measured velocity so that a reference step
    does not kick, and the force term is what damps the air spring: the valves set the force's
    rate, so a position loop without it is third order and oscillates at any useful gain. The
    integrator holds a constant load (the ``-kf F`` it costs) and stops while the command
    saturates (anti-windup)."""

    command = "servo"
    term_names = ("pid_error_m", "pid_integral_m_s")

    def __init__(self, kp_v_per_m: float, ki_v_per_m_s: float, kd_v_s_per_m: float, kf_v_per_n: float,
                 area_m2: float, sample_period_s: float = 0.002, neutral_v: float = 5.0) -> None:
        for name, v in (("kp_v_per_m", kp_v_per_m), ("ki_v_per_m_s", ki_v_per_m_s),
                        ("kd_v_s_per_m", kd_v_s_per_m), ("kf_v_per_n", kf_v_per_n)):
            if not 0.0 <= v < float("inf"):
                raise ValueError(f"{name} = {v} must be finite and >= 0")
        for name, v in (("area_m2", area_m2), ("sample_period_s", sample_period_s), ("neutral_v", neutral_v)):
            if not 0.0 < v < float("inf"):
                raise ValueError(f"{name} = {v} must be finite and > 0")
        self.kp, self.ki, self.kd, self.kf = kp_v_per_m, ki_v_per_m_s, kd_v_s_per_m, kf_v_per_n
        self.area_m2 = area_m2
        self.sample_period_s = sample_period_s
        self.neutral_v = neutral_v
        self.integral = 0.0

    def reset(self) -> None:
        self.integral = 0.0

    def step(self, t_s: float, m: Any, r: Any) -> tuple[list[float], list[float]]:
        e = r.position_m - m.position_m
        force = self.area_m2 * (m.pressure_p_pa - m.pressure_n_pa)
        u = self.kp * e + self.ki * self.integral - self.kd * m.velocity_m_s - self.kf * force
        lo, hi = -self.neutral_v, self.neutral_v
        if lo < u < hi:
            self.integral += e * self.sample_period_s
        u = min(max(u, lo), hi)
        return [self.neutral_v + u, self.neutral_v - u], [e, self.integral]
