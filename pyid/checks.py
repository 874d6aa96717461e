"""Argument checks shared by the public functions: one home for each, so that every function
that takes the same kind of argument refuses the same values with the same words."""
from __future__ import annotations

import math

import numpy as np


def sampling_period(Ts, who: str, error: type[Exception]) -> float:
    """``Ts`` as a float when it is a sampling period: a real number (not a bool), finite and
    > 0; else ``error`` naming ``who`` (the function) and the value."""
    if isinstance(Ts, (bool, np.bool_)) or not isinstance(Ts, (int, float, np.integer, np.floating)) \
            or not (math.isfinite(Ts) and Ts > 0):
        raise error(f"{who}: Ts must be a sampling period > 0 [s], got {Ts!r}")
    return float(Ts)
