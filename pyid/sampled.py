"""Exact sampled-data filtering of whole records by continuous-time filters N(s)/D(s).

docs/method.md section 4.5: the filters of the identification have roots near 1e-3 rad/s, so their
companion-form coefficients span many decades. They are therefore realised **time-scaled**
(s = s~ / T0 with T0 chosen so that the roots of D~ are of order one) and discretised
**exactly** for the hold of each signal:

* ``"zoh"`` for the applied input u, a staircase held over [t_k, t_k+1) (exact);
* ``"foh"`` for the measured output y, a continuous signal, linearly interpolated between samples
  (holding it constant would bias the estimate at O(T_s); interpolation leaves O(T_s^2)).

Filters start from rest (zero state), which in deviation variables is the operating point.

All outputs with one denominator are linear combinations of the n basis signals s^j / D v,
j = 0..n-1 (the states of the controllable canonical form), plus a direct term. So a record is
simulated once per (D, hold) and any numerator applied afterwards as a matrix product.
The state recursion is vectorised: in the real Schur basis of the discrete transition matrix it
is solved block by block (1x1 and 2x2 blocks) with lfilter (:func:`pyid.lti.lfilter`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from . import lti, poly
from .errors import PolynomialError

def time_scale(den) -> float:
    """T0 = 1 / geometric mean of the root magnitudes of den: the roots of D(s~/T0) are O(1)."""
    r = np.abs(poly.roots(den))
    r = r[r > 0]
    return 1.0 if r.size == 0 else float(1.0 / np.exp(np.mean(np.log(r))))


def simulate_states(Phi: np.ndarray, Gam: np.ndarray, v: np.ndarray,
                    x0: np.ndarray | None = None, schur=None) -> np.ndarray:
    """States x_k of x_{k+1} = Phi x_k + Gam v_k from x_0 (default 0), for a scalar record v (N,).

    Vectorised: with Phi = Z T Z' (real Schur) the recursion is triangular in w = Z' x and is
    solved from the last diagonal block up, each 1x1 or 2x2 block by one lfilter call.
    ``schur``: (T, Z) of ``scipy.linalg.schur(Phi, output="real")`` when already known (a
    caller that advances the same filter block after block).
    """
    T, Z = scipy.linalg.schur(Phi, output="real") if schur is None else schur
    n = T.shape[0]
    g = np.outer(v, Z.T @ Gam)            # (N, n): forcing of w
    if x0 is not None:
        g[0] += Z.T @ (Phi @ x0)          # the free response enters as an impulse at k = 0
    w = np.zeros_like(g)
    i = n
    while i > 0:
        # block ending at row i: 2x2 when the subdiagonal entry above is nonzero
        size = 2 if i >= 2 and T[i - 1, i - 2] != 0.0 else 1
        lo = i - size
        e = g[:, lo:i] + w[:, i:] @ T[lo:i, i:].T if i < n else g[:, lo:i].copy()
        M = T[lo:i, lo:i]
        if size == 1:
            w[:, lo] = lti.lfilter([0.0, 1.0], [1.0, -M[0, 0]], e[:, 0])
        else:
            den = [1.0, -(M[0, 0] + M[1, 1]), M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]]
            w[:, lo] = (lti.lfilter([0.0, 1.0, -M[1, 1]], den, e[:, 0])
                        + lti.lfilter([0.0, 0.0, M[0, 1]], den, e[:, 1]))
            w[:, lo + 1] = (lti.lfilter([0.0, 0.0, M[1, 0]], den, e[:, 0])
                            + lti.lfilter([0.0, 1.0, -M[0, 0]], den, e[:, 1]))
        i = lo
    x = w @ Z.T
    if x0 is not None:
        x[0] += x0
    return x


def _is_identity(C) -> bool:
    """C is the identity (the basis realisation's output matrix): x @ C.T would be x."""
    return C.shape[0] == C.shape[1] and np.array_equal(C, np.eye(C.shape[0]))


@dataclass(frozen=True)
class FilterBank:
    """Discretised basis of 1/D(s) at period Ts for one hold (zoh or foh), time-scaled by T0.

    ``Phi, Gam, C, Dd`` is the exact discrete state space whose outputs are the scaled basis
    signals s~^j / D~(s~) v, j = 0..n-1.
    """
    den: np.ndarray      # D(s), physical, monic
    T0: float
    Ts: float
    hold: str
    Phi: np.ndarray
    Gam: np.ndarray
    C: np.ndarray
    Dd: np.ndarray

    @classmethod
    def build(cls, den, Ts: float, hold: str, T0: float | None = None) -> "FilterBank":
        den = poly.as_poly(den)
        den = den / den[0]
        if not poly.is_hurwitz(den):
            raise PolynomialError(f"filter denominator {den} is not Hurwitz: roots {np.roots(den)}")
        if hold not in ("zoh", "foh"):
            raise PolynomialError(f"hold must be 'zoh' or 'foh', got {hold!r}")
        T0 = time_scale(den) if T0 is None else float(T0)
        dt = poly.scale_s(den, 1.0 / T0)          # D(s~/T0)
        dt = dt / dt[0]
        n = dt.size - 1
        A = np.zeros((n, n))
        A[:-1, 1:] = np.eye(n - 1)
        A[-1, :] = -dt[::-1][:-1]                 # x_j = s~^j w, w = v / D~
        B = np.zeros((n, 1)); B[-1, 0] = 1.0
        Phi, Gam, C, Dd, _ = lti.cont2discrete((A, B, np.eye(n), np.zeros((n, 1))),
                                                        Ts / T0, method=hold)
        return cls(den, T0, float(Ts), hold, Phi, Gam[:, 0], C, Dd[:, 0])

    @property
    def order(self) -> int:
        return self.den.size - 1

    def initial_state(self, v0: float) -> np.ndarray:
        """Discrete state at k = 0 for a filter at rest: zero for zoh; for foh the state of
        scipy's triangle-hold realisation is x - Gamma2 v, and Gamma2 = Dd here (C = I)."""
        return -self.Dd * v0 if self.hold == "foh" else np.zeros(self.order)

    def basis(self, v: np.ndarray) -> np.ndarray:
        """Scaled basis signals (N, n) for the record v, from rest."""
        v = np.asarray(v, float)
        x = simulate_states(self.Phi, self.Gam, v, self.initial_state(v[0]))
        if not _is_identity(self.C):
            x = x @ self.C.T
        return x + np.outer(v, self.Dd)

    def coefficients(self, num) -> tuple[float, np.ndarray]:
        """Direct term and basis weights of N(s)/D(s): output = direct * v + basis @ weights."""
        num = poly.as_poly(num)
        n = self.order
        if poly.degree(num) > n:
            raise PolynomialError(f"filter {num}/{self.den} is not proper")
        # scale both by s = s~/T0 with the same power so that the ratio is unchanged
        nt = np.concatenate([np.zeros(n + 1 - num.size), num]) * self.T0 ** -(n - np.arange(n + 1))
        dt = self.den * self.T0 ** -(n - np.arange(n + 1))
        nt, dt = nt / dt[0], dt / dt[0]
        direct = nt[0]
        rem = nt - direct * dt                    # degree < n
        return float(direct), rem[1:][::-1].copy()  # weights for s~^0 .. s~^(n-1)

    def apply(self, num, v: np.ndarray, basis: np.ndarray | None = None) -> np.ndarray:
        """N(s)/D(s) applied to record v (exact for the hold), from rest."""
        b = self.basis(v) if basis is None else basis
        direct, wts = self.coefficients(num)
        return direct * np.asarray(v, float) + b @ wts
