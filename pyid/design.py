"""Polynomial LQ controller design with integral action (docs/method.md section 5).

Cost  J = int mu e^2 + phi u'^2 dt  for the model G_N = b/a (deviation variables, a monic of
degree n, deg b < n). The integrator is put in the plant side: the LQ problem is solved for
b / (s a) with input u', whose optimal closed-loop poles are the roots of the stable spectral
factor d of

    d(-s) d(s) = phi (-s a(-s)) (s a(s)) + mu b(-s) b(s).                     (18)

Structure chosen (docs/method.md section 5, eq. (19)):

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
from .memo import remember
from .interop import is_tf, make_tf, tf_pair

__all__ = ["Controller", "lq_design", "DesignError", "closed_loop_poly", "check_factors"]


from .errors import DesignError  # noqa: E402  (re-exported)


@dataclass(frozen=True)
class Controller:
    """Continuous controller C = q/p with its Bezout factors and design inputs.

    Made by :func:`lq_design`; u = C (r - y) in deviation variables (docs/method.md eqs. (4),
    (6), (19)).

    Parameters
    ----------
    p : ndarray, shape (n + 2,)
        Controller denominator, highest power first, p = s p~ (integral action).
    q : ndarray, shape (n + 1,)
        Controller numerator; input units (cm³/s) per output units (K).
    m1 : ndarray, shape (n + 1,)
        Observer factor of the closed-loop polynomial, roots = ``observer`` [1/s].
    m2 : ndarray, shape (n + 2,)
        The LQ factor (stable spectral factor d, monic), eq. (18).
    mu, phi : float
        The weights of J = ∫ mu e² + phi u̇² dt, eq. (18).
    observer : tuple of float, length n
        Roots of m1 [1/s], negative.

    Examples
    --------
    >>> from pyid import lq_design
    >>> C = lq_design([1, 1 / 300], [-2 / 300], mu=1.0, phi=1e6, observer=-0.003)
    >>> C.p[-1], C.gain_sign                  # integral action; negative plant gain
    (np.float64(0.0), -1.0)
    >>> C.to_tf().poles()[-1]                 # the integrator
    np.complex128(0j)
    """
    p: np.ndarray
    q: np.ndarray
    m1: np.ndarray
    m2: np.ndarray
    mu: float
    phi: float
    observer: tuple

    @property
    def gain_sign(self) -> float:
        """Sign of the controller's low-frequency gain (that of q's constant term)."""
        return float(np.sign(self.q[-1]))

    def to_tf(self):
        """C(s) = q(s)/p(s) as a continuous ``control.TransferFunction``.

        Returns
        -------
        control.TransferFunction
            SISO, continuous time (dt = 0): u [cm³/s] per e [K].

        Examples
        --------
        >>> import control
        >>> import numpy as np
        >>> from pyid import Model, lq_design
        >>> G = Model.of([1, 1 / 300], [-2 / 300])
        >>> C = lq_design(G.to_tf(), mu=1.0, phi=1e6, observer=-0.003)
        >>> cl = control.feedback(G.to_tf() * C.to_tf(), 1)     # poles = roots of m1 m2 (7)
        >>> np.allclose(np.sort_complex(cl.poles()), np.sort_complex(np.roots(np.polymul(C.m1, C.m2))))
        True
        """
        return make_tf(self.q, self.p)


def closed_loop_poly(a, b, p, q) -> np.ndarray:
    """Characteristic polynomial a p + b q of the negative-feedback loop (eq. 7/8)."""
    return poly.add(poly.mul(a, p), poly.mul(b, q))


ROOT_TOL = 1e-3     # relative distance of every designed root to a root of a p + b q (a root
                    # repeated n times is computed to about eps^(1/n): 1e-4 for n = 4)


def check_factors(a, b, ctrl: Controller, tol: float = 1e-10) -> None:
    """Raise DesignError unless (7) holds and A_N, B_N, P, Q are proper and stable."""
    cl = closed_loop_poly(a, b, ctrl.p, ctrl.q)
    mm = poly.mul(ctrl.m1, ctrl.m2)
    # every coefficient on its own scale (poly.scaled_gap): relative to the largest one only,
    # a wrong constant term of a model with slow and fast poles would pass
    gap = poly.scaled_gap((poly.mul(a, ctrl.p), poly.mul(b, ctrl.q)), mm, poly.time_scale_of(a, b))
    if cl.size != mm.size or gap > tol:
        raise DesignError(f"Bezout identity (7) fails: a p + b q = {cl}, m1 m2 = {mm} (relative "
                          f"gap {gap:.2g} in time-scaled coefficients)")
    for name, den in (("m1", ctrl.m1), ("m2", ctrl.m2)):
        if not poly.is_hurwitz(den):
            raise DesignError(f"{name} = {den} is not Hurwitz: roots {np.roots(den)}")
    # the loop's own roots: a small coefficient gap can still move a cluster of slow roots far
    # (observer roots decades slower than the plant's poles); every designed root must be met
    designed = np.concatenate([poly.roots(ctrl.m1), poly.roots(ctrl.m2)])
    got = poly.roots(cl)
    miss = max((float(np.min(np.abs(got - r)) / abs(r)) for r in designed if r != 0), default=0.0)
    if not poly.is_hurwitz(cl) or miss > ROOT_TOL:
        worst = got[np.argmax(got.real)]
        raise DesignError(f"the loop a p + b q of this design does not have the designed roots "
                          f"(off by {miss:.2g} relative; rightmost root {worst:.3g}): numerically "
                          "unreliable, e.g. observer roots decades slower than the model's poles; "
                          "choose observer roots nearer the model's time scale")
    for name, num, den in (("A_N", a, ctrl.m1), ("B_N", b, ctrl.m1),
                           ("P", ctrl.p, ctrl.m2), ("Q", ctrl.q, ctrl.m2)):
        if not poly.is_proper(num, den):
            raise DesignError(f"{name} is not proper: deg {poly.degree(num)} > deg {poly.degree(den)}")


_LQ_POLES: dict = {}


def _lq_poles(sa: np.ndarray, b: np.ndarray, mu: float, phi: float) -> np.ndarray:
    """The stable spectral factor d of eq. (18) for s a(s), b(s) and the weights. The redesign
    rules design one controller per observer root for the same model and weights, so the last
    few are remembered (keyed by the exact coefficients; the same array, bit for bit)."""
    def make():
        spec = poly.add(phi * poly.mul(poly.reflect(sa), sa), mu * poly.mul(poly.reflect(b), b))
        d = poly.spectral_factor(spec)
        d.setflags(write=False)
        return d
    return remember(_LQ_POLES, (sa.tobytes(), b.tobytes(), mu, phi), make, 16)


def observer_roots(observer, n: int) -> np.ndarray:
    """The n roots of the observer polynomial m1 from ``observer`` (a scalar is used n times, a
    list must have n): each real, finite and negative [1/s]; else DesignError. The one check of
    lq_design and of a scenario's ``design.observer``."""
    def number(x):
        return not isinstance(x, (bool, np.bool_, str, bytes)) and np.ndim(x) == 0
    try:       # a text ('-0.003') or a boolean is no root, though float() takes them
        if number(observer):
            obs = np.full(n, float(observer))
        elif all(number(x) for x in np.ravel(np.asarray(observer, dtype=object))):
            obs = np.asarray(observer, float)
        else:
            obs = None
    except (TypeError, ValueError):
        obs = None
    if obs is None or obs.ndim != 1 or obs.size != n or not np.all(np.isfinite(obs)) or np.any(obs >= 0):
        raise DesignError(f"the observer factor m1 needs {n} negative real root{'s' if n > 1 else ''} "
                          f"[1/s] (the model is of order {n}), got {observer!r}")
    return obs


def lq_design(a, b=None, mu: float | None = None, phi: float | None = None,
              observer=None) -> Controller:
    """LQ design with integral action for the model b/a (docs/method.md section 5).

    Minimises J = ∫ mu e² + phi u̇² dt: the LQ poles are the roots of the stable spectral
    factor d of eq. (18); the controller C = q/p has p = s p~ and solves
    a p + b q = m1 d (eq. (19)) with m1 = the observer polynomial. The result is checked:
    Bezout identity (7) to 1e-10 (every coefficient on its own scale), the designed roots
    met by the loop a p + b q (1e-3 relative), A_N, B_N, P, Q proper and stable.

    Parameters
    ----------
    a : array_like, shape (n + 1,), or control.TransferFunction
        Model denominator, highest power first, monic, n >= 1 (time in s); or the model as a
        continuous SISO transfer function b/a (then ``b`` is omitted and the denominator is
        made monic).
    b : array_like, shape (m + 1,), m < n, optional
        Model numerator [output units per input units]; required unless ``a`` is a
        transfer function.
    mu : float
        Weight of the squared control error e² [1/K²] (> 0).
    phi : float
        Weight of the squared input rate u̇² [s²/(cm³/s)²] (> 0).
    observer : float or array_like, shape (n,)
        The n real negative roots of m1 [1/s]; a scalar is used n times.

    Returns
    -------
    Controller

    Raises
    ------
    DesignError
        A non-monic or zero-degree a, deg b >= deg a, missing or non-positive weights,
        observer roots that are not negative (the message names the argument), or a failed
        check of the factors.

    Examples
    --------
    >>> import numpy as np
    >>> from pyid import lq_design
    >>> C = lq_design([1, 1 / 300], [-2 / 300], mu=1.0, phi=1e6, observer=-0.003)
    >>> np.roots(C.m1), C.p.size - 1, C.q.size - 1   # observer root; deg p = 2, deg q = 1
    (array([-0.003]), 2, 1)
    """
    if is_tf(a):
        if b is not None:
            raise DesignError("lq_design: give the model either as a TransferFunction or as "
                              "(a, b), not both")
        a, b = tf_pair(a, "lq_design model", error=DesignError)
    elif b is None:
        if type(a).__name__ == "StateSpace":
            raise DesignError("lq_design: the model must be a SISO TransferFunction or (a, b); for a "
                              "control.StateSpace G pass control.ss2tf(G)")
        raise DesignError("lq_design: model numerator b is missing (or pass a TransferFunction)")
    for name, val in (("mu", mu), ("phi", phi), ("observer", observer)):
        if val is None:
            raise DesignError(f"lq_design: {name} is required")
    for name, val in (("mu", mu), ("phi", phi)):     # mu=True designed as mu=1, mu='1' raised a TypeError
        if isinstance(val, (bool, np.bool_)) or not isinstance(val, (int, float, np.integer, np.floating)):
            raise DesignError(f"lq_design: {name} must be a number > 0, got {val!r}")
    a, b = poly.as_poly(a), poly.as_poly(b)
    n = poly.degree(a)
    if n < 1 or abs(a[0] - 1.0) > 1e-12:
        raise DesignError(f"lq_design: model denominator a must be monic of degree >= 1, got {a}")
    if poly.degree(b) >= n or poly.degree(b) < 0:
        raise DesignError(f"lq_design: model numerator b must be nonzero with deg b < deg a, got {b}")
    if not (mu > 0 and phi > 0 and np.isfinite(mu) and np.isfinite(phi)):
        raise DesignError(f"lq_design: weights must be positive and finite: mu={mu}, phi={phi}")
    try:
        obs = observer_roots(observer, n)
    except DesignError as exc:
        raise DesignError(f"lq_design: {exc}") from None
    rho = float(phi) / float(mu)
    if not (np.isfinite(rho) and 1e-290 <= rho <= 1e290):
        raise DesignError(f"lq_design: weights mu={mu:g}, phi={phi:g}: the design depends on phi/mu alone, and "
                          "this ratio is beyond a double's range (1e-290 <= phi/mu <= 1e290)")
    sa = poly.mul([1.0, 0.0], a)
    try:
        with np.errstate(all="ignore"):      # an overflow is reported as the DesignError below
            d = _lq_poles(sa, b, float(mu), float(phi))
            if not np.all(np.isfinite(d)):
                raise poly.PolynomialError(f"the spectral factor overflows (mu={mu:g}, phi={phi:g})")
            m1 = poly.from_roots(obs)
            p_tilde, q = poly.diophantine(sa, b, poly.mul(m1, d / d[0]), n, n, monic_x=True)
    except (poly.PolynomialError, np.linalg.LinAlgError, ValueError) as exc:
        raise DesignError(f"lq_design: LQ design failed for a={a}, b={b}: {exc}") from exc
    ctrl = Controller(p=poly.mul([1.0, 0.0], p_tilde), q=q, m1=m1, m2=d / d[0],
                      mu=float(mu), phi=float(phi), observer=tuple(obs))
    check_factors(a, b, ctrl)
    return ctrl
