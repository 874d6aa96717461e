"""Discrete controller block: C = q/p at period Ts, valve saturation and anti-windup.

METHOD.md section 5. C is discretised **ZOH-exactly**: C_d(z) = N(z)/P(z) is the ZOH
equivalent of q/p (exact for the sampled error held over each period). Being strictly proper,
C_d has no direct feed-through: u_k depends on past samples only, so there is no algebraic
loop through the saturation. Wind-up is prevented in the discrete anti-windup observer form
(Astrom and Wittenmark, Computer-Controlled Systems, section 9.6)

    A(z) u = N(z) e + (A(z) - P(z)) v,    v = sat(u),

with A(z) monic and stable of the degree of P; by default its roots are exp(lambda Ts) for the
roots lambda of the design's m2 (the LQ poles). While the valve is not saturated v = u and this
is exactly P u = N e; while it is, the controller's dynamics are those of A and the integrator
cannot wind up.

All signals are deviations from the operating point; the saturation limits are given in the
same deviation units (valve range minus the operating flow).
"""
from __future__ import annotations

from dataclasses import dataclass
from operator import mul

import numpy as np
import scipy.signal

from . import poly
from .design import Controller
from .errors import DesignError

__all__ = ["DiscreteController", "discretise"]


@dataclass
class DiscreteController:
    """ZOH-discretised anti-windup controller. ``step`` costs a few float operations."""
    Phi: list
    Ge: list
    Gv: list
    C: list
    u_min: float
    u_max: float
    Ts: float

    def __post_init__(self):
        self.n = len(self.C)
        self.reset()

    def reset(self) -> None:
        self.x = [0.0] * self.n

    def output(self) -> tuple[float, float]:
        """(u, sat(u)) from the current state."""
        u = sum(map(mul, self.C, self.x))
        v = self.u_max if u > self.u_max else (self.u_min if u < self.u_min else u)
        return u, v

    def step(self, r: float, y: float) -> float:
        """Return the saturated u_k for the sample (r_k, y_k) and advance the state to k+1."""
        e = r - y
        _, v = self.output()
        x = self.x
        self.x = [sum(map(mul, row, x)) + ge * e + gv * v
                  for row, ge, gv in zip(self.Phi, self.Ge, self.Gv)]
        return v


def discretise(ctrl: Controller, Ts: float, u_min: float = -np.inf, u_max: float = np.inf,
               aw_roots=None) -> DiscreteController:
    """ZOH-exact discrete C = q/p in the anti-windup form (see the module docstring)."""
    p, q = poly.as_poly(ctrl.p), poly.as_poly(ctrl.q)
    n = poly.degree(p)
    if poly.degree(q) >= n:
        raise DesignError("controller q/p must be strictly proper for the anti-windup form")
    num, den, _ = scipy.signal.cont2discrete((q, p), Ts, method="zoh")
    num, den = np.ravel(num) / den[0], np.ravel(den) / den[0]
    lam = np.roots(ctrl.m2) if aw_roots is None else np.asarray(aw_roots, complex)
    if lam.size != n or np.any(lam.real >= 0):
        raise DesignError(f"anti-windup roots {lam} must be {n} stable continuous-time roots")
    A_z = poly.from_roots(np.exp(lam * Ts))
    nv = A_z - den                                   # degree < n: leading coefficients cancel
    if abs(num[0]) > 1e-12 * np.max(np.abs(num)):
        raise DesignError("ZOH equivalent of q/p has a direct feed-through")
    # observable canonical form with inputs (e, v): x_{k+1} = A x_k + B [e_k, v_k], u_k = x_k[0]
    A = np.zeros((n, n))
    A[:, 0] = -A_z[1:]
    A[:-1, 1:] = np.eye(n - 1)
    return DiscreteController(A.tolist(), list(map(float, num[1:])), list(map(float, nv[1:])),
                              [1.0] + [0.0] * (n - 1), float(u_min), float(u_max), float(Ts))
