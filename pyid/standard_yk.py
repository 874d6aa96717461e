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
  4. it is reduced back to the fixed order by balanced truncation with matched DC gain
     (python-control ``balred(..., method="truncate")``, slycot), the model-reduction step that the
     modified scheme avoids.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import poly
from .design import Controller, closed_loop_poly
from .sampled import FilterBank
from .yk import IdentificationError, Model, split_m1m2

__all__ = ["StandardResult", "identify_standard"]


@dataclass(frozen=True)
class StandardResult:
    R_num: np.ndarray
    R_den: np.ndarray
    full: Model            # G from (9) before reduction
    reduced: Model         # after balanced truncation to the nominal model's order

    @property
    def full_order(self) -> int:
        return poly.degree(self.full.a)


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
    import control          # here, not at import time: it imports matplotlib
    sys = control.balred(control.ss(control.tf(full.b, full.a)), n, method="truncate")
    tf = control.ss2tf(sys)
    den_r, num_r = np.ravel(tf.den[0][0]), np.ravel(tf.num[0][0])
    # truncation of a strictly proper model is strictly proper: drop rounding-level leading terms
    while num_r.size > den_r.size - 1 and abs(num_r[0]) <= 1e-9 * np.max(np.abs(num_r)):
        num_r = num_r[1:]
    red = Model.of(den_r, num_r)
    return StandardResult(beta, alpha, full, red)
