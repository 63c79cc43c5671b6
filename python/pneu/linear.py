"""The linearised sampled-data loop of a bench as a python-control model, and its margins.

:func:`linearize` exports the loop that ``pneu design`` analyses (plant, valve spools, sensor
filter, controller state, dead-time line; linearised in Rust about the rest point by finite
differences, ``pneu_sim::design::linear``) broken at the valve command, as a discrete-time
``control.StateSpace`` at the controller period. The plant is discretised exactly as the
simulator integrates it (RK4 over the period with the command held), so no continuous-time
approximation enters. In python-control's negative-feedback convention the loop closes with
``control.feedback(sys, numpy.eye(n))``, whose poles are the design map's modes.

:func:`margins` reads gain, phase and delay margins per channel. Two servovalves are read in
their physical channels: the force (differential) channel ``w = (+d, -d)``, ``u = (uP - uN)/2``,
and the stiffness (common) channel ``w = (+c, +c)``, ``u = (uP + uN)/2``, each with the other
closed (loop at a time). A single valve has one channel.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any, Union

import numpy as np

from pathlib import Path

from pneu import _pneu
from pneu._optional import require
from pneu.files import write_atomic

__all__ = ["bode_plot", "designed_poles", "frequency_response", "linearize", "margins", "poles"]


def _open_loop(bench: Any, kcl_n_per_m: float, bcl_n_s_per_m: float | None, dry_friction: str,
               position_m: float) -> dict[str, Any]:
    from pneu.files import as_bench

    return json.loads(_pneu.linear_loop(as_bench(bench)._json(), float(kcl_n_per_m), bcl_n_s_per_m, dry_friction,
                                        float(position_m)))


def linearize(bench: Union[Any, str, "os.PathLike[str]"], kcl_n_per_m: float, bcl_n_s_per_m: float | None = None,
              *, dry_friction: str = "small_signal", position_m: float = 0.0) -> Any:
    """The loop of ``bench`` at ``(Kcl, Bcl)`` (N/m, N·s/m; ``None``: the (43) minimum)
    linearised about rest at ``position_m`` (m), broken at the valve command: a discrete-time
    ``control.StateSpace`` (``dt`` = the controller period) from the command perturbation the
    valves receive (inputs ``w_<command>``, V for servovalves) to the controller's command
    perturbation (outputs ``u_<command>``), with negative feedback closing it (``D = 0``).
    States are named as the simulator's (``plant.velocity_m_s``, ``controller.state_0``, ...).
    ``dry_friction``: ``"small_signal"`` (the seals' slope at rest) or ``"removed"`` (large
    oscillations), the bracket of ``pneu design``. ``sys.kcl_n_per_m``, ``sys.bcl_n_s_per_m``,
    ``sys.modes`` (the closed loop's, from the Rust linearisation) and
    ``sys.fixed_point_residual`` ride along. Needs the ``control`` extra."""
    ct = require("control", "pneu.linearize", extra="control")
    lin = _open_loop(bench, kcl_n_per_m, bcl_n_s_per_m, dry_friction, position_m)
    ol = lin["open_loop"]
    a, b, c = (np.array(ol[k], dtype=float) for k in ("a", "b", "c"))
    names = ol["commands"]
    sys = ct.ss(a, b, -c, np.zeros((c.shape[0], b.shape[1])), dt=ol["sample_period_s"],
                inputs=[f"w_{n}" for n in names], outputs=[f"u_{n}" for n in names], states=lin["states"],
                name="pneu_loop")
    sys.kcl_n_per_m = lin["kcl_n_per_m"]
    sys.bcl_n_s_per_m = lin["bcl_n_s_per_m"]
    sys.modes = lin["modes"]
    sys.fixed_point_residual = lin["fixed_point_residual"]
    sys.command_at_rest = ol["command_at_rest"]
    return sys


def _channel(sys: Any, tin: np.ndarray, tout: np.ndarray) -> Any:
    """The SISO loop of one channel (negative feedback): its input direction ``tin`` opened,
    every other direction closed, ``w = (I - P) u + tin w_ch``, and ``u_ch = tout u``."""
    import control as ct

    a, b, c = np.asarray(sys.A), np.asarray(sys.B), -np.asarray(sys.C)
    p_in = tin @ np.linalg.pinv(tin)
    a_i = a + b @ (np.eye(b.shape[1]) - p_in) @ c
    return ct.ss(a_i, b @ tin, -(tout @ c), np.zeros((1, 1)), dt=float(sys.dt))


def _channels(sys: Any) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Input and output maps of each physical channel: ``(t_in (n x 1), t_out (1 x n))``."""
    n = sys.ninputs
    if n == 1:
        return {"command": (np.eye(1), np.eye(1))}
    return {"force": (np.array([[1.0], [-1.0]]), np.array([[0.5, -0.5]])),
            "stiffness": (np.array([[1.0], [1.0]]), np.array([[0.5, 0.5]]))}


def frequency_response(sys: Any, f_hz: np.ndarray) -> np.ndarray:
    """``L(e^{j 2 pi f dt}) = C (zI - A)^-1 B + D`` of a discrete state-space model at the
    frequencies ``f_hz`` (Hz): an array ``(len(f), outputs, inputs)``, one batched solve."""
    a, b, c, d = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    z = np.exp(1j * 2 * np.pi * np.asarray(f_hz, dtype=float) * float(sys.dt))
    x = np.linalg.solve(z[:, None, None] * np.eye(a.shape[0]) - a, np.broadcast_to(b, (len(z),) + b.shape))
    return c @ x + d


def _siso_margins(siso: Any, dt: float) -> dict[str, float]:
    """Margins of a discrete SISO loop (negative feedback) from its frequency response on a
    dense grid up to Nyquist, each crossing refined by linear interpolation: the gain margin
    at the phase crossover where |L| is largest, the phase margin and delay margin at the gain
    crossover that gives the smallest delay margin."""
    nyq = 0.5 / dt
    f = np.geomspace(1e-3 * nyq, nyq, 20_000)
    resp = frequency_response(siso, f)[:, 0, 0]
    mag = np.abs(resp)
    wrapped = np.angle(resp)  # in (-pi, pi]: -1 lies at +-pi
    out = {"gain_margin": math.inf, "lower_gain_margin": 0.0, "phase_crossover_hz": math.nan,
           "phase_margin_deg": math.inf, "gain_crossover_hz": math.nan, "delay_margin_s": math.inf}
    for i in np.nonzero(np.diff(np.sign(np.sin(wrapped))) != 0)[0]:
        if abs(wrapped[i]) < np.pi / 2:  # a crossing of 0 deg, not of 180 deg
            continue
        g = 0.5 * (mag[i] + mag[i + 1])
        if g < 1.0 and 1.0 / g < out["gain_margin"]:  # a gain increase reaches -1
            out["gain_margin"], out["phase_crossover_hz"] = 1.0 / g, 0.5 * (f[i] + f[i + 1])
        elif g > 1.0 and 1.0 / g > out["lower_gain_margin"]:  # a gain decrease does
            out["lower_gain_margin"] = 1.0 / g
    for i in np.nonzero(np.diff(np.sign(mag - 1.0)) != 0)[0]:
        t = (1.0 - mag[i]) / (mag[i + 1] - mag[i])
        fc = f[i] + t * (f[i + 1] - f[i])
        phc = wrapped[i] + t * (wrapped[i + 1] - wrapped[i]) if abs(wrapped[i + 1] - wrapped[i]) < np.pi else wrapped[i]
        pm = math.degrees(np.pi - abs(phc))  # distance to -180 deg
        dm = math.radians(pm) / (2 * np.pi * fc)
        if dm < out["delay_margin_s"]:
            out.update(phase_margin_deg=pm, gain_crossover_hz=fc, delay_margin_s=dm)
    return out


def _sample_period(sys: Any, what: str) -> float:
    """The sample period (s) of a loop :func:`linearize` returned; anything else is a
    ``TypeError`` saying what ``what`` takes."""
    if not all(hasattr(sys, k) for k in ("dt", "A", "B", "C")) or not isinstance(sys.dt, (int, float)):
        raise TypeError(f"{what} takes the sampled loop pneu.linearize returns (a python-control "
                        f"StateSpace), not {type(sys).__name__}")
    return float(sys.dt)


def margins(sys: Any) -> dict[str, dict[str, float]]:
    """Gain, phase and delay margins of the loop :func:`linearize` returns, per channel (loop
    at a time, the other channels closed), from its frequency response up to Nyquist:
    ``gain_margin`` (the factor of gain increase that reaches -1; inf if none),
    ``lower_gain_margin`` (the factor of decrease that does, for a conditionally stable loop
    such as a position loop whose phase is near -180° at low frequency; 0 if none),
    ``phase_crossover_hz``,
    ``phase_margin_deg`` and ``gain_crossover_hz`` at the gain crossover that limits the delay,
    ``delay_margin_s`` (the pure delay that takes the loop to the stability limit: phase
    margin over crossover frequency) and ``delay_margin_samples``; ``closed_loop_stable`` says
    whether the loop as linearised is stable (the margins mean little if not)."""
    require("control", "pneu.margins", extra="control")
    dt = _sample_period(sys, "margins")
    a, b, c = np.asarray(sys.A), np.asarray(sys.B), -np.asarray(sys.C)
    closed = bool(np.abs(np.linalg.eigvals(a + b @ c)).max() < 1.0)
    out: dict[str, dict[str, float]] = {}
    for name, (tin, tout) in _channels(sys).items():
        m = _siso_margins(_channel(sys, tin, tout), dt)
        m["delay_margin_samples"] = m["delay_margin_s"] / dt
        m["closed_loop_stable"] = closed
        out[name] = m
    return out


def poles(sys: Any) -> list[complex]:
    """The closed loop's poles as continuous-time equivalents ``ln(z)/Ts`` (1/s), slowest
    first (``sys`` from :func:`linearize`)."""
    dt = _sample_period(sys, "poles")
    a, b, c = np.asarray(sys.A), np.asarray(sys.B), -np.asarray(sys.C)
    z = np.linalg.eigvals(a + b @ c)
    s = [complex(np.log(complex(x)) / dt) for x in z if abs(x) > 1e-12]
    return sorted(s, key=lambda p: abs(p))


def designed_poles(bench: Any, kcl_n_per_m: float, bcl_n_s_per_m: float | None = None) -> dict[str, list[complex]]:
    """The poles the [Abry16] law is designed for at ``(Kcl, Bcl)`` (1/s), from the bench's own
    controller (:meth:`pneu.Bench.build_controller`, its model mass ``M``): the position block
    ``M s² + Bcl s + Kcl`` ((36), (39), (49)), the stiffness loop ``-C4`` (31) and the force
    loop ``s² + C3 s + Ki`` ((27)-(28)) with the ``C3``, ``Ki`` the law uses at that tuning
    (after its force-gain budget, if the bench sets one). Empty for another controller."""
    from pneu.control import from_bench_parts
    from pneu.files import as_bench

    b = as_bench(bench)
    if b["controller"]["kind"] != "backstepping":
        return {}
    kind, params_json, table = b._handle().controller_parts()
    p = json.loads(params_json)
    ctl = from_bench_parts(kind, params_json, table)
    ctl.set_tuning(kcl_n_per_m, bcl_n_s_per_m)
    m, bcl = float(p["cylinder"]["mass_kg"]), ctl.bcl_n_s_per_m
    c3, ki = ctl.force_gains
    roots = lambda *c: [complex(r) for r in np.roots(c)]  # noqa: E731
    return {"position": roots(m, bcl, kcl_n_per_m), "stiffness": [complex(-float(p["c4_per_s"]))],
            "force": roots(1.0, c3, ki)}


def bode_plot(sys: Any, path: Union[str, "os.PathLike[str]"], title: str = "") -> str:
    """Draws the Bode plot of each channel of the loop broken at the valve command (the
    others closed), with its margins marked, to ``path`` (PNG). Needs matplotlib."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nyq = 0.5 / float(sys.dt)
    f = np.geomspace(1e-3 * nyq, nyq, 4000)
    m = margins(sys)
    fig, ax = plt.subplots(2, 1, figsize=(9.5, 6.0), sharex=True)
    for name, (tin, tout) in _channels(sys).items():
        resp = frequency_response(_channel(sys, tin, tout), f)[:, 0, 0]
        mm = m[name]
        label = (f"{name}: gain margin {mm['gain_margin']:.2f}, phase margin {mm['phase_margin_deg']:.1f}°, "
                 f"delay margin {1e3 * mm['delay_margin_s']:.2f} ms ({mm['delay_margin_samples']:.2f} samples)")
        line = ax[0].semilogx(f, 20 * np.log10(np.abs(resp)), label=label)[0]
        ph = np.degrees(np.unwrap(np.angle(resp)))
        ph -= 360.0 * np.ceil(ph[0] / 360.0)  # the branch with the low-frequency phase in (-360, 0]
        ax[1].semilogx(f, ph, color=line.get_color())
        if np.isfinite(mm["gain_crossover_hz"]):
            ax[0].axvline(mm["gain_crossover_hz"], color=line.get_color(), ls=":", lw=1)
    ax[0].axhline(0.0, color="k", lw=0.8)
    ax[1].axhline(-180.0, color="k", lw=0.8)
    ax[0].set_ylabel("|L| [dB]")
    ax[1].set_ylabel("phase of L [deg]")
    ax[1].set_xlabel("frequency [Hz] (to Nyquist)")
    ax[0].legend(fontsize=7, loc="lower left")
    fig.suptitle(title or "loop broken at the valve command")
    fig.tight_layout()
    write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=110, format=Path(path).suffix.lstrip(".") or "png"))
    plt.close(fig)
    return str(path)
