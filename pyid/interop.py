"""python-control interop: ``control.TransferFunction`` in and out of the polynomial world.

pyid works with coefficient arrays (highest power first, :mod:`pyid.poly`); python-control with
``TransferFunction`` objects whose ``num``/``den`` follow the same order. The functions here
convert both ways for single-input single-output transfer functions. ``control`` is imported
only when a conversion to a ``TransferFunction`` is asked for (it pulls in matplotlib), so
``import pyid`` stays light; recognising a ``TransferFunction`` argument needs no import at all
(if ``control`` was never imported, no argument can be one).
"""
from __future__ import annotations

import sys

import numpy as np

from . import poly
from .errors import PyidError

__all__ = ["is_tf", "tf_pair", "make_tf"]


def is_tf(obj) -> bool:
    """True when ``obj`` is a ``control.TransferFunction`` (without importing control)."""
    ctl = sys.modules.get("control")
    return ctl is not None and isinstance(obj, ctl.TransferFunction)


def tf_pair(tf, name: str = "G", continuous: bool = True, error=PyidError):
    """(den, num) of a SISO ``control.TransferFunction``, denominator made monic.

    Raises ``error`` (a :class:`PyidError` subclass) naming ``name`` when ``tf`` is not SISO,
    has the wrong time domain (``continuous``: dt 0 or None; else a sampled one) or a zero
    denominator.
    """
    if tf.ninputs != 1 or tf.noutputs != 1:
        raise error(f"{name} must be a SISO TransferFunction, got {tf.noutputs} outputs x "
                    f"{tf.ninputs} inputs")
    dt = tf.dt
    if continuous and dt not in (0, None):
        raise error(f"{name} must be a continuous-time TransferFunction (dt = 0), got dt = {dt}")
    num = poly.as_poly(np.asarray(tf.num[0][0], float))
    den = poly.as_poly(np.asarray(tf.den[0][0], float))
    if poly.degree(den) < 0:
        raise error(f"{name} has a zero denominator")
    return den / den[0], num / den[0]


def make_tf(num, den, dt=None):
    """``control.TransferFunction`` num/den (continuous when dt is None, else sampled at dt)."""
    import control
    num, den = poly.as_poly(num), poly.as_poly(den)
    return control.TransferFunction(num, den) if dt is None else control.TransferFunction(num, den, dt)
