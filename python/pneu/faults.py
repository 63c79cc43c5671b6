"""``Fault``: the fault flags every controller returns with its command, as an
:class:`enum.IntFlag` (the same bits as ``pneu_core::control::Fault``; a test holds the two
equal).

A controller's ``step`` never raises on a bad measurement: it returns its documented safe
command for that sample and sets these flags, then recovers by itself at the first valid
sample. ``pneu.Fault(out.fault_bits)`` names them::

    >>> import pneu
    >>> out = pneu.Backstepping().step(float("nan"), 0.0, 4e5, 4e5)
    >>> pneu.Fault(out.fault_bits)
    <Fault.NON_FINITE_MEASUREMENT: 1>
"""

from __future__ import annotations

import enum

__all__ = ["Fault"]


class Fault(enum.IntFlag):
    """Fault flags of one controller sample (``0`` when the sample was valid)."""

    #: a measurement is NaN or infinite
    NON_FINITE_MEASUREMENT = 1
    #: a pressure is <= 0 Pa or above the plausible maximum (twice the supply)
    PRESSURE_OUT_OF_RANGE = 2
    #: the position is at or beyond the stroke limits
    POSITION_OUT_OF_RANGE = 4
    #: the reference is non-finite or outside its physical range
    INVALID_REFERENCE = 8
    #: the velocity magnitude exceeds the plausible maximum
    VELOCITY_OUT_OF_RANGE = 16
    #: the law computed a non-finite term from inputs that passed every check (a backstop)
    NON_FINITE_OUTPUT = 32
