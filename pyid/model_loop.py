"""The sampled loop of the discrete controller with a continuous linear plant b/a.

Used for the "model loop" (C with the identified model, y_c and u_c of eq. 15) and for
linear-plant tests. The plant is discretised ZOH-exactly (u is a staircase), so the loop is
the same sampled-data loop as the co-simulation with the FMU, only with a linear plant.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from . import lti, poly
from .controller import DiscreteController
from .errors import PolynomialError
from .memo import remember
from .sampled import simulate_states

__all__ = ["LoopRecord", "simulate_loop", "plant_ss", "loop_matrix", "loop_is_stable"]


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


_PLANT_CACHE: dict = {}
_PLANT_CACHE_SIZE = 64


def plant_ss(a, b, Ts: float):
    """ZOH-exact discrete state space of the strictly proper plant b/a (time-scaled realisation).

    The redesign rule simulates many controllers with the same plant model, so the last
    ``_PLANT_CACHE_SIZE`` discretisations are kept (keyed by the exact coefficients and Ts); the
    returned arrays are read-only."""
    a, b = poly.as_poly(a), poly.as_poly(b)
    if poly.degree(b) >= poly.degree(a):
        raise PolynomialError(f"plant {b}/{a} must be strictly proper")

    def make():
        A, B, C, D = lti.tf2ss(b, a)
        Phi, Gam, Cd, Dd, _ = lti.cont2discrete((A, B, C, D), Ts, method="zoh")
        out = (Phi, Gam[:, 0].copy(), Cd[0].copy(), float(Dd[0, 0]))
        for x in out[:3]:
            x.setflags(write=False)
        return out
    return remember(_PLANT_CACHE, (a.tobytes(), b.tobytes(), float(Ts)), make, _PLANT_CACHE_SIZE)


def loop_matrix(Phi, Gam, C, ctrl: DiscreteController):
    """(A, B) of the unsaturated sampled loop, state [plant; controller], input r - noise."""
    n_p = Phi.shape[0]
    Pc, Ge, Gv, Cc = (np.array(ctrl.Phi), np.array(ctrl.Ge), np.array(ctrl.Gv), np.array(ctrl.C))
    n = n_p + Pc.shape[0]
    A = np.empty((n, n))              # the blocks of [[Phi, Gam Cc], [-Ge C, Pc + Gv Cc]]
    A[:n_p, :n_p] = Phi
    A[:n_p, n_p:] = np.outer(Gam, Cc)
    A[n_p:, :n_p] = -np.outer(Ge, C)
    A[n_p:, n_p:] = Pc + np.outer(Gv, Cc)
    B = np.zeros(n)
    B[n_p:] = Ge
    return A, B


def loop_is_stable(a, b, ctrl: DiscreteController, Ts: float) -> bool:
    """Every eigenvalue of the unsaturated sampled loop of b/a with ``ctrl`` inside the unit
    circle (spectral radius < 1)."""
    A, _ = loop_matrix(*plant_ss(a, b, Ts)[:3], ctrl)
    return bool(np.max(np.abs(np.linalg.eigvals(A))) < 1.0)


# a saturated stretch is simulated step by step until u has been inside the valve range for this
# many samples; then the loop is linear again and is simulated at once from its state, in windows
# of RESUME_WINDOW samples that double while no saturation comes (the first stretch, from k = 0,
# is the whole record), so that a long record with many saturated stretches costs O(N)
RESUME_AFTER = 20
RESUME_WINDOW = 256


def simulate_loop(a, b, ctrl: DiscreteController, r, Ts: float, noise=None) -> LoopRecord:
    """Run the loop over the reference record r (deviations); ``noise`` is added to y.

    While the valve is not saturated the loop is linear: it is simulated for a whole stretch at
    once (closed-loop state space, vectorised by :func:`pyid.sampled.simulate_states`). From the
    first sample whose u would leave the valve range it continues step by step with the
    saturating controller (anti-windup form), until u has stayed inside the range for
    :data:`RESUME_AFTER` samples; from there the loop is linear again and is simulated at once
    from the loop's state (in windows, :data:`RESUME_WINDOW`), and so on. The result is that of
    the step-by-step loop to the accuracy of the vectorised simulation: about 1e-10 relative
    for a first-order model; the loop of a higher-order model with close slow poles is
    non-normal, and there the two can differ by 1e-6 relative or more over long records.
    """
    r = np.asarray(r, float)
    N = r.size
    Phi, Gam, C, _ = plant_ss(a, b, Ts)
    noise = np.zeros(N) if noise is None else np.asarray(noise, float)
    ctrl.reset()
    n_p = Phi.shape[0]
    Cc = np.array(ctrl.C)
    A, B = loop_matrix(Phi, Gam, C, ctrl)
    v = r - noise
    schur = scipy.linalg.schur(A, output="real")     # one Schur form for every stretch
    y, u = np.empty(N), np.empty(N)
    k, x0, window = 0, None, N
    # an unstable loop's linear stretch grows past the valve range and on to overflow; only the
    # samples before its first out-of-range u are kept, so the overflow is no warning, and a NaN
    # u (inf - inf) counts as out of range, never as inside it. A model loop that diverges even
    # with the valve saturated ends in y = inf, its result (its loop gap is then inf)
    with np.errstate(over="ignore", invalid="ignore"):
        while k < N:
            stop = min(N, k + window)
            X = simulate_states(A, B, v[k:stop], x0, schur)
            y_lin, u_lin = X[:, :n_p] @ C, X[:, n_p:] @ Cc
            bad = np.flatnonzero(~((u_lin <= ctrl.u_max) & (u_lin >= ctrl.u_min)))
            end = stop if not bad.size else k + int(bad[0])
            y[k:end], u[k:end] = y_lin[:end - k], u_lin[:end - k]
            if end == N:
                break
            if not bad.size:                 # the window ended inside the range: the next one
                x0 = A @ X[-1] + B * v[stop - 1]
                k, window = stop, 2 * window
                continue
            x = X[end - k, :n_p].copy()
            ctrl.x = X[end - k, n_p:].tolist()
            inside = 0
            k = end
            while k < N and inside < RESUME_AFTER:
                y[k] = C @ x
                u_k, v_k = ctrl.output()
                u[k] = v_k
                ctrl.advance(r[k] - (y[k] + noise[k]), v_k)
                inside = inside + 1 if u_k == v_k else 0
                x = Phi @ x + Gam * u[k]
                k += 1
            x0, window = np.concatenate([x, ctrl.x]), RESUME_WINDOW
    return LoopRecord(np.arange(N) * Ts, r, y, y + noise, u)
