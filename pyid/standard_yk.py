"""The standard dual-YK scheme (Theorem 1, eqs. 9-11), for comparison with the modified one.

On the same record and with the same in-loop controller:
  1. z = A_N y - B_N u and x = Q y + P u (exact sampled filters, u ZOH, y FOH);
  2. R = beta/alpha of a chosen order (alpha monic, deg beta < deg alpha: for a strictly proper
     plant R = n_R m2 / (m1 m3m4) is strictly proper, so G stays strictly proper) is identified from the
     open-loop problem z = R x + noise by the Steiglitz-McBride iteration: equation-error least
     squares of  alpha z = beta x  prefiltered by 1/L, with L <- alpha-hat at each pass;
  3. the plant model is rebuilt from (9), G = (B_N + P R)/(A_N - Q R), i.e.
        G = (b_N m2 alpha + p m1 beta) / (a_N m2 alpha - q m1 beta),
     whose order is deg a_N + deg m2 + deg alpha: **the order grows** with every identification;
  4. it is reduced back to the fixed order by balanced truncation (:func:`balanced_truncation`,
     the square-root method, which python-control's ``balred(..., method="truncate")`` runs in
     slycot; written here on scipy.linalg so that a run does not import python-control and
     matplotlib), the model-reduction step that the modified scheme avoids.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from . import poly
from .design import Controller, closed_loop_poly
from .sampled import FilterBank
from .yk import IdentificationError, Model, split_m1m2

__all__ = ["StandardResult", "identify_standard", "balanced_truncation"]


@dataclass(frozen=True)
class StandardResult:
    R_num: np.ndarray
    R_den: np.ndarray
    full: Model            # G from (9) before reduction
    reduced: Model         # after balanced truncation to the nominal model's order

    @property
    def full_order(self) -> int:
        return poly.degree(self.full.a)


def _companion(den, num):
    """Controllable canonical (A, B, C) of the strictly proper num/den (den monic)."""
    n = den.size - 1
    A = np.zeros((n, n))
    A[0, :] = -den[1:]
    A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1)); B[0, 0] = 1.0
    C = np.zeros((1, n)); C[0, n - num.size:] = num
    return A, B, C


def _psd_factor(X):
    """L with X = L L' for a symmetric positive semi-definite X (eigenvalues below 0 clipped)."""
    w, V = np.linalg.eigh((X + X.T) / 2)
    return V * np.sqrt(np.clip(w, 0.0, None))


def balanced_truncation(num, den, order: int):
    """Balanced truncation of the stable, strictly proper num(s)/den(s) to ``order`` states.

    The square-root method (Laub; Tombs and Postlethwaite): with the Gramians P = Lc Lc' and
    Q = Lo Lo' of (A, B, C), the SVD Lo' Lc = U S V' gives the balancing projection onto the
    ``order`` largest Hankel singular values. It is applied on the time-scaled model
    num(s~/T0)/den(s~/T0) (roots of order one: the companion form of the physical polynomials
    spans many decades); Hankel singular values and the truncated transfer function are
    invariant under that scaling, so the result is unscaled afterwards.

    Parameters
    ----------
    num, den : array_like
        Numerator and denominator in s, highest power first (deg num < deg den, den Hurwitz).
    order : int
        States kept (1 <= order <= deg den).

    Returns
    -------
    (ndarray, ndarray)
        Numerator and monic denominator of the reduced model, highest power first.

    Examples
    --------
    >>> import numpy as np
    >>> num, den = balanced_truncation([100.0], np.polymul([1, 1], [1, 100]), 1)
    >>> np.round(den, 4), np.round(num, 4)            # near the slow pole s = -1
    (array([1.    , 0.9619]), array([0.9712]))
    """
    from .sampled import time_scale
    num, den = poly.as_poly(num), poly.as_poly(den)
    den, num = den / den[0], num / den[0]
    n = den.size - 1
    T0 = time_scale(den)
    k = np.arange(n + 1)
    dt = den * T0 ** -(n - k)                     # D(s~/T0) up to the factor T0^-n
    nt = np.concatenate([np.zeros(n + 1 - num.size), num]) * T0 ** -(n - k)
    nt, dt = nt / dt[0], dt / dt[0]
    A, B, C = _companion(dt, poly.as_poly(nt[1:]))
    P = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
    Q = scipy.linalg.solve_continuous_lyapunov(A.T, -C.T @ C)
    Lc, Lo = _psd_factor(P), _psd_factor(Q)
    U, sv, Vt = np.linalg.svd(Lo.T @ Lc)
    r = int(order)
    S = 1.0 / np.sqrt(sv[:r])
    T = Lc @ Vt[:r].T * S                         # n x r
    Ti = (U[:, :r] * S).T @ Lo.T                  # r x n, Ti T = I
    Ar, Br, Cr = Ti @ A @ T, Ti @ B, C @ T
    den_r = np.real(np.poly(Ar))
    num_r = np.real(np.poly(Ar - Br @ Cr)) - den_r          # SISO, D = 0 (scipy's ss2tf)
    kr = np.arange(r + 1)
    den_r = den_r * T0 ** (r - kr)                # back to s = s~ T0 ... of the physical model
    num_r = num_r * T0 ** (r - kr)
    num_r, den_r = num_r / den_r[0], den_r / den_r[0]
    return num_r[1:], den_r


def _sm_regression(u, y, Ts, ctrl, model, m1, m2, L, n):
    """Columns s^i z / L (i = n-1..0), s^j x / L (j = n-1..0) and target s^n z / L, exactly."""
    D = poly.mul(m1, m2, L)
    fy = FilterBank.build(D, Ts, "foh")
    fu = FilterBank.build(D, Ts, "zoh", T0=fy.T0)
    By, Bu = fy.basis(y), fu.basis(u)
    zy, zu = poly.mul(m2, model.a), -poly.mul(m2, model.b)     # z = (a_N y - b_N u)/m1
    xy, xu = poly.mul(m1, ctrl.q), poly.mul(m1, ctrl.p)         # x = (q y + p u)/m2

    def sig(ny, nu, k):
        sk = np.zeros(k + 1); sk[0] = 1.0
        return fy.apply(poly.mul(sk, ny), y, By) + fu.apply(poly.mul(sk, nu), u, Bu)
    target = sig(zy, zu, n)
    cols = [-sig(zy, zu, i) for i in range(n - 1, -1, -1)] + [sig(xy, xu, j) for j in range(n - 1, -1, -1)]
    return target, np.column_stack(cols)


def identify_standard(u, y, Ts: float, in_loop: Controller, model0: Model, order: int,
                      passes: int = 10) -> StandardResult:
    """Standard dual-YK identification with R of the given order, then reduction (see module)."""
    u, y = np.asarray(u, float), np.asarray(y, float)
    cl = closed_loop_poly(model0.a, model0.b, in_loop.p, in_loop.q)
    m1, m2 = split_m1m2(cl, in_loop.observer)
    w = float(np.max(np.abs(np.roots(cl))))
    L = poly.from_roots([-w] * order)
    for _ in range(passes):
        target, X = _sm_regression(u, y, Ts, in_loop, model0, m1, m2, L, order)
        norms = np.sqrt(np.sum(X ** 2, axis=0))
        theta = np.linalg.lstsq(X / norms, target, rcond=None)[0] / norms
        alpha = np.r_[1.0, theta[:order]]
        beta = theta[order:]
        roots = np.roots(alpha)
        if np.any(roots.real >= 0):        # keep the prefilter stable: reflect unstable roots
            roots = np.where(roots.real >= 0, -np.abs(roots.real) + 1j * roots.imag, roots)
        L = poly.from_roots(roots)
    num = poly.add(poly.mul(model0.b, m2, alpha), poly.mul(in_loop.p, m1, beta))
    den = poly.sub(poly.mul(model0.a, m2, alpha), poly.mul(in_loop.q, m1, beta))
    full = Model.of(den, num)
    if not poly.is_hurwitz(full.a):
        raise IdentificationError(f"standard scheme: the rebuilt model of order {poly.degree(full.a)} "
                                  "is not stable, balanced truncation needs a stable model")
    n = poly.degree(model0.a)
    num_r, den_r = balanced_truncation(full.b, full.a, n)
    # truncation of a strictly proper model is strictly proper: drop rounding-level leading terms
    while num_r.size > den_r.size - 1 and abs(num_r[0]) <= 1e-9 * np.max(np.abs(num_r)):
        num_r = num_r[1:]
    red = Model.of(den_r, num_r)
    return StandardResult(beta, alpha, full, red)
