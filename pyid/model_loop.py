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
from .errors import PolynomialError
from .sampled import simulate_states

__all__ = ["LoopRecord", "simulate_loop", "plant_ss"]


@dataclass(frozen=True)
class LoopRecord:
    """Samples k = 0..N-1 at t = k Ts: reference, noise-free and measured output, applied input."""
    t: np.ndarray
    r: np.ndarray
    y: np.ndarray
    y_meas: np.ndarray
    u: np.ndarray

    def frame(self):
        """The record as a pandas DataFrame with columns t, r, y, y_meas, u."""
        import pandas as pd
        return pd.DataFrame({"t": self.t, "r": self.r, "y": self.y, "y_meas": self.y_meas,
                             "u": self.u})


def plant_ss(a, b, Ts: float):
    """ZOH-exact discrete state space of the strictly proper plant b/a (time-scaled realisation)."""
    a, b = poly.as_poly(a), poly.as_poly(b)
    if poly.degree(b) >= poly.degree(a):
        raise PolynomialError(f"plant {b}/{a} must be strictly proper")
    A, B, C, D = scipy.signal.tf2ss(b, a)
    Phi, Gam, Cd, Dd, _ = scipy.signal.cont2discrete((A, B, C, D), Ts, method="zoh")
    return Phi, Gam[:, 0], Cd[0], float(Dd[0, 0])


def simulate_loop(a, b, ctrl: DiscreteController, r, Ts: float, noise=None) -> LoopRecord:
    """Run the loop over the reference record r (deviations); ``noise`` is added to y.

    While the valve is not saturated the loop is linear: it is simulated for the whole record at
    once (closed-loop state space, vectorised by :func:`pyid.sampled.simulate_states`). From the
    first sample whose u would leave the valve range it continues step by step with the
    saturating controller, so the result is that of the step-by-step loop in every case.
    """
    r = np.asarray(r, float)
    N = r.size
    Phi, Gam, C, _ = plant_ss(a, b, Ts)
    noise = np.zeros(N) if noise is None else np.asarray(noise, float)
    ctrl.reset()
    n_p = Phi.shape[0]
    Pc, Ge, Gv, Cc = (np.array(ctrl.Phi), np.array(ctrl.Ge), np.array(ctrl.Gv), np.array(ctrl.C))
    A = np.block([[Phi, np.outer(Gam, Cc)], [-np.outer(Ge, C), Pc + np.outer(Gv, Cc)]])
    B = np.r_[np.zeros(n_p), Ge]
    X = simulate_states(A, B, r - noise)
    y = X[:, :n_p] @ C
    u = X[:, n_p:] @ Cc
    bad = np.flatnonzero((u > ctrl.u_max) | (u < ctrl.u_min))
    if bad.size:
        k0 = int(bad[0])
        x = X[k0, :n_p].copy()
        ctrl.x = X[k0, n_p:].tolist()
        for k in range(k0, N):
            y[k] = C @ x
            u[k] = ctrl.step(r[k], y[k] + noise[k])
            x = Phi @ x + Gam * u[k]
    return LoopRecord(np.arange(N) * Ts, r, y, y + noise, u)
