"""Polynomial LQ controller design with integral action (METHOD.md section 5).

Cost  J = int mu e^2 + phi u'^2 dt  for the model G_N = b/a (deviation variables, a monic of
degree n, deg b < n). The integrator is put in the plant side: the LQ problem is solved for
b / (s a) with input u', whose optimal closed-loop poles are the roots of the stable spectral
factor d of

    d(-s) d(s) = phi (-s a(-s)) (s a(s)) + mu b(-s) b(s).                     (section 5)

Structure chosen (the "clean choice" of METHOD.md section 5):

    p = s p~,  p~ monic of degree n,   q of degree n   (C = q/p strictly proper, integral action)
    a p + b q = m1 m2,   m2 = d (degree n+1),   m1 = observer polynomial (degree n, real roots)

m1 is a design setting: its roots are the ``observer`` argument. This avoids splitting a quadratic
d with complex roots into real first-order factors. All factors of the Bezout identity (7),
A_N = a/m1, B_N = b/m1, P = p/m2, Q = q/m2, are proper and stable; this is checked, not assumed.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import poly

__all__ = ["Controller", "lq_design", "DesignError", "closed_loop_poly", "check_factors"]


from .errors import DesignError  # noqa: E402  (re-exported)


@dataclass(frozen=True)
class Controller:
    """C = q/p with its Bezout factors m1, m2 (a p + b q = m1 m2) and the design inputs."""
    p: np.ndarray
    q: np.ndarray
    m1: np.ndarray
    m2: np.ndarray
    mu: float
    phi: float
    observer: tuple

    @property
    def gain_sign(self) -> float:
        return float(np.sign(self.q[-1]))


def closed_loop_poly(a, b, p, q) -> np.ndarray:
    """Characteristic polynomial a p + b q of the negative-feedback loop (eq. 7/8)."""
    return poly.add(poly.mul(a, p), poly.mul(b, q))


def check_factors(a, b, ctrl: Controller, tol: float = 1e-10) -> None:
    """Raise DesignError unless (7) holds and A_N, B_N, P, Q are proper and stable."""
    cl = closed_loop_poly(a, b, ctrl.p, ctrl.q)
    mm = poly.mul(ctrl.m1, ctrl.m2)
    if cl.size != mm.size or np.max(np.abs(cl - mm)) > tol * np.max(np.abs(mm)):
        raise DesignError(f"Bezout identity (7) fails: a p + b q = {cl}, m1 m2 = {mm}")
    for name, den in (("m1", ctrl.m1), ("m2", ctrl.m2)):
        if not poly.is_hurwitz(den):
            raise DesignError(f"{name} = {den} is not Hurwitz: roots {np.roots(den)}")
    for name, num, den in (("A_N", a, ctrl.m1), ("B_N", b, ctrl.m1),
                           ("P", ctrl.p, ctrl.m2), ("Q", ctrl.q, ctrl.m2)):
        if not poly.is_proper(num, den):
            raise DesignError(f"{name} is not proper: deg {poly.degree(num)} > deg {poly.degree(den)}")


def lq_design(a, b, mu: float, phi: float, observer) -> Controller:
    """LQ design with integral action for b/a (METHOD.md section 5).

    ``observer`` gives the n real, negative roots of m1 (a scalar is used n times).
    Returns the controller and checks its factors (Bezout to 1e-10, properness, stability).
    """
    a, b = poly.as_poly(a), poly.as_poly(b)
    n = poly.degree(a)
    if n < 1 or abs(a[0] - 1.0) > 1e-12:
        raise DesignError(f"model denominator a must be monic of degree >= 1, got {a}")
    if poly.degree(b) >= n or poly.degree(b) < 0:
        raise DesignError(f"model numerator b must be nonzero with deg b < deg a, got {b}")
    if not (mu > 0 and phi > 0 and np.isfinite(mu) and np.isfinite(phi)):
        raise DesignError(f"weights must be positive and finite: mu={mu}, phi={phi}")
    obs = np.full(n, float(observer)) if np.ndim(observer) == 0 else np.asarray(observer, float)
    if obs.size != n or np.any(obs >= 0) or np.any(~np.isfinite(obs)):
        raise DesignError(f"observer needs {n} real negative roots, got {observer}")
    sa = poly.mul([1.0, 0.0], a)
    spec = poly.add(phi * poly.mul(poly.reflect(sa), sa), mu * poly.mul(poly.reflect(b), b))
    try:
        d = poly.spectral_factor(spec)
        m1 = poly.from_roots(obs)
        p_tilde, q = poly.diophantine(sa, b, poly.mul(m1, d / d[0]), n, n, monic_x=True)
    except poly.PolynomialError as exc:
        raise DesignError(f"LQ design failed for a={a}, b={b}: {exc}") from exc
    ctrl = Controller(p=poly.mul([1.0, 0.0], p_tilde), q=q, m1=m1, m2=d / d[0],
                      mu=float(mu), phi=float(phi), observer=tuple(obs))
    check_factors(a, b, ctrl)
    return ctrl
