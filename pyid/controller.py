"""Discrete controller block: C = q/p at period Ts, valve saturation and anti-windup.

METHOD.md section 5. The control law p u = q e (e = r - y) is realised in the anti-windup
observer form (Astrom and Wittenmark, Computer-Controlled Systems, section 9.6):

    A_aw u = q e + (A_aw - p) v,    v = sat(u)

with A_aw a monic Hurwitz polynomial of the degree of p (default: the design's m2). While the
valve is not saturated v = u and this is exactly p u = q e; while it is, the integrator cannot
wind up because the controller's own dynamics are those of A_aw. Both transfer functions
q/A_aw and (A_aw - p)/A_aw are strictly proper, so the **ZOH-exact** discretisation (e and v are
staircases held over a sample) has no direct feed-through: u_k depends on the state only and
there is no algebraic loop through the saturation.

All signals are deviations from the operating point; the saturation limits are given in the
same deviation units (valve range minus the operating flow).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.signal

from . import poly
from .design import Controller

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
        u = 0.0
        for c, xi in zip(self.C, self.x):
            u += c * xi
        v = self.u_max if u > self.u_max else (self.u_min if u < self.u_min else u)
        return u, v

    def step(self, r: float, y: float) -> float:
        """Return the saturated u_k for the sample (r_k, y_k) and advance the state to k+1."""
        e = r - y
        _, v = self.output()
        x, n = self.x, self.n
        self.x = [sum(self.Phi[i][j] * x[j] for j in range(n)) + self.Ge[i] * e + self.Gv[i] * v
                  for i in range(n)]
        return v


def discretise(ctrl: Controller, Ts: float, u_min: float = -np.inf, u_max: float = np.inf,
               a_aw=None) -> DiscreteController:
    """ZOH-exact discrete realisation of the anti-windup form of C = q/p."""
    p, q = poly.as_poly(ctrl.p), poly.as_poly(ctrl.q)
    aw = poly.as_poly(ctrl.m2 if a_aw is None else a_aw)
    n = poly.degree(p)
    if poly.degree(aw) != n or not poly.is_hurwitz(aw):
        raise ValueError(f"anti-windup polynomial {aw} must be Hurwitz of degree deg p = {n}")
    if poly.degree(q) >= n:
        raise ValueError("controller q/p must be strictly proper for the anti-windup form")
    aw = aw / aw[0]
    nv = poly.sub(aw, p / p[0])
    q = q / p[0]

    def lower(num):
        num = poly.as_poly(num)
        return np.concatenate([np.zeros(n - num.size), num])[-n:]

    # observable canonical form with two inputs (e, v)
    A = np.zeros((n, n))
    A[:, 0] = -aw[1:]
    A[:-1, 1:] = np.eye(n - 1)
    B = np.column_stack([lower(q), lower(nv)])
    Cm = np.zeros((1, n)); Cm[0, 0] = 1.0
    Phi, Gam, Cd, _, _ = scipy.signal.cont2discrete((A, B, Cm, np.zeros((1, 2))), Ts, method="zoh")
    return DiscreteController(Phi.tolist(), Gam[:, 0].tolist(), Gam[:, 1].tolist(),
                              Cd[0].tolist(), float(u_min), float(u_max), float(Ts))
