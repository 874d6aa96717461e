"""The sampled loop of the discrete controller with a continuous linear plant b/a.

Used for the "model loop" (C with the identified model, y_c and u_c of eq. 15) and for
linear-plant tests. The plant is discretised ZOH-exactly (u is a staircase), so the loop is
the same sampled-data loop as the co-simulation with the FMU, only with a linear plant.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.signal

from . import poly
from .controller import DiscreteController

__all__ = ["LoopRecord", "simulate_loop", "plant_ss"]


@dataclass(frozen=True)
class LoopRecord:
    """Samples k = 0..N-1 at t = k Ts: reference, noise-free and measured output, applied input."""
    t: np.ndarray
    r: np.ndarray
    y: np.ndarray
    y_meas: np.ndarray
    u: np.ndarray


def plant_ss(a, b, Ts: float):
    """ZOH-exact discrete state space of the strictly proper plant b/a (time-scaled realisation)."""
    a, b = poly.as_poly(a), poly.as_poly(b)
    if poly.degree(b) >= poly.degree(a):
        raise ValueError(f"plant {b}/{a} must be strictly proper")
    A, B, C, D = scipy.signal.tf2ss(b, a)
    Phi, Gam, Cd, Dd, _ = scipy.signal.cont2discrete((A, B, C, D), Ts, method="zoh")
    return Phi, Gam[:, 0], Cd[0], float(Dd[0, 0])


def simulate_loop(a, b, ctrl: DiscreteController, r, Ts: float, noise=None) -> LoopRecord:
    """Run the loop over the reference record r (deviations); ``noise`` is added to y."""
    r = np.asarray(r, float)
    N = r.size
    Phi, Gam, C, _ = plant_ss(a, b, Ts)
    noise = np.zeros(N) if noise is None else np.asarray(noise, float)
    ctrl.reset()
    x = np.zeros(Phi.shape[0])
    y = np.empty(N); u = np.empty(N)
    for k in range(N):
        y[k] = C @ x
        u[k] = ctrl.step(r[k], y[k] + noise[k])
        x = Phi @ x + Gam * u[k]
    return LoopRecord(np.arange(N) * Ts, r, y, y + noise, u)
