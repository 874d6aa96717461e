"""Argument checks shared by the public functions: one home for each, so that every function
that takes the same kind of argument refuses the same values with the same words."""
from __future__ import annotations

import math

import numpy as np


def sampling_period(Ts, who: str, error: type[Exception]) -> float:
    """``Ts`` as a float when it is a sampling period: a real number (not a bool), finite and
    > 0; else ``error`` naming ``who`` (the function) and the value."""
    if isinstance(Ts, np.ndarray) and Ts.ndim == 0 and Ts.dtype.kind in "iuf":
        Ts = Ts.item()               # np.array(1.0): a number, though not of a number's type
    try:
        ok = not isinstance(Ts, (bool, np.bool_)) and isinstance(Ts, (int, float, np.integer, np.floating)) \
            and math.isfinite(Ts) and Ts > 0
    except OverflowError:            # an int beyond a float (10**400)
        ok = False
    if not ok:
        text = repr(Ts)
        raise error(f"{who}: Ts must be a sampling period > 0 [s], got "
                    f"{text if len(text) <= 40 else text[:20] + '...' + f' ({len(text)} characters)'}")
    return float(Ts)
