"""Discrete controller block: C = q/p at period Ts, valve saturation and anti-windup.

docs/method.md section 6, eqs. (20)-(21). C is discretised **ZOH-exactly**: C_d(z) = N(z)/P(z) is the ZOH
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

from . import lti, poly
from .checks import sampling_period
from .memo import remember
from .design import Controller
from .errors import DesignError, PolynomialError
from .interop import is_tf, make_tf, tf_pair

__all__ = ["DiscreteController", "discretise", "MAX_GROWTH", "growth_per_sample"]

# the largest growth per sample, sum of Re(p) Ts over the unstable poles p, of a controller
# that discretise accepts: beyond it the discrete controller's free response grows by more
# than e^36 (4e15, 1/eps of a double) per sample, the coefficients of its denominator span as
# much (its constant term is the product of the poles' exp(p Ts)), and its output is useless
# for any plant
MAX_GROWTH = 36.0


def growth_per_sample(poles, Ts: float):
    """sum of Re(p) Ts over the unstable ``poles`` (0 for a stable controller): the exponent of
    the discrete controller's growth per sample, checked against :data:`MAX_GROWTH`; for an
    array of shape (J, n), one controller's poles per row, the J growths."""
    re = np.real(np.asarray(poles, complex))
    growth = np.sum(np.where(re > 0, re, 0.0), axis=-1) * Ts
    return float(growth) if np.ndim(growth) == 0 else growth


@dataclass
class DiscreteController:
    """ZOH-discretised controller with valve saturation and anti-windup (docs/method.md §6).

    The state-space form of eq. (21) with inputs (e, v = sat(u)): x_{k+1} = Phi x_k + Ge e_k +
    Gv v_k, u_k = C x_k. Made by :func:`discretise`; ``step`` costs a few float operations.
    All signals are deviations from the operating point.

    Parameters
    ----------
    Phi : list of list of float, shape (n, n)
        State matrix (observable canonical form of A(z)).
    Ge, Gv : list of float, shape (n,)
        Input vectors of the control error e [K] and of the applied input v [cm³/s].
    C : list of float, shape (n,)
        Output row, u_k = C x_k.
    u_min, u_max : float
        Saturation limits of u [cm³/s] (deviations: valve range minus the operating flow).
    Ts : float
        Sampling period [s].

    Examples
    --------
    >>> from pyid import lq_design, discretise
    >>> C = lq_design([1, 1 / 300], [-2 / 300], mu=1.0, phi=1e6, observer=-0.003)
    >>> Cd = discretise(C, Ts=1.0, u_min=-1.5, u_max=0.8)
    >>> [round(Cd.step(r=3.0, y=0.0), 4) for _ in range(3)]   # no direct feed-through: u_0 = 0
    [0.0, -0.0028, -0.0055]
    >>> Cd.reset(); min(Cd.step(3.0, 0.0) for _ in range(2000))   # held at the valve limit
    -1.5
    """
    Phi: list
    Ge: list
    Gv: list
    C: list
    u_min: float
    u_max: float
    Ts: float

    def __post_init__(self):
        self.n = len(self.C)
        self._rows = tuple(zip(map(tuple, self.Phi), self.Ge, self.Gv))   # per step: no zip
        self._advance = _advance_2 if self.n == 2 else _advance_n
        self.reset()

    def reset(self) -> None:
        """Set the state to zero (the loop at rest at the operating point)."""
        self.x = [0.0] * self.n

    def to_tf(self):
        """The unsaturated controller N(z)/P(z) as a discrete ``control.TransferFunction``.

        While the valve is not saturated v = u and eq. (21) reduces to P(z) u = N(z) e, the
        ZOH equivalent of q/p (eq. (20)); the anti-windup polynomial A(z) cancels.

        Returns
        -------
        control.TransferFunction
            SISO, discrete with dt = ``Ts``: u [cm³/s] per e [K].

        Examples
        --------
        >>> import control
        >>> from pyid import lq_design, discretise
        >>> C = lq_design([1, 1 / 300], [-2 / 300], mu=1.0, phi=1e6, observer=-0.003)
        >>> Cz = discretise(C, Ts=1.0).to_tf()
        >>> Cz.dt, bool(abs(Cz.poles()).max() > 1 - 1e-12)    # the integrator at z = 1
        (1.0, True)
        """
        A = np.array(self.Phi) + np.outer(self.Gv, self.C)
        num, den = lti.ss2tf(A, np.array(self.Ge)[:, None], np.array(self.C)[None, :],
                                      np.zeros((1, 1)))
        num = np.ravel(num)
        num = num[np.flatnonzero(np.abs(num) > 1e-14 * np.max(np.abs(num)))[0]:]
        return make_tf(num, den, dt=self.Ts)

    def output(self) -> tuple[float, float]:
        """(u, sat(u)) from the current state."""
        u = sum(map(mul, self.C, self.x))
        v = self.u_max if u > self.u_max else (self.u_min if u < self.u_min else u)
        return u, v

    def step(self, r: float, y: float) -> float:
        """Return the saturated u_k for the sample (r_k, y_k) and advance the state to k+1."""
        _, v = self.output()
        self.advance(r - y, v)
        return v

    def advance(self, e: float, v: float) -> None:
        """Advance the state to k+1 with the error e_k = r_k - y_k and the applied v_k = sat(u_k)
        (the second value of :meth:`output`); :meth:`step` is output, then advance."""
        self.x = self._advance(self._rows, self.x, e, v)


def _advance_n(rows, x, e, v) -> list:
    """x_{k+1} = Phi x_k + Ge e_k + Gv v_k for any order."""
    return [sum(map(mul, row, x)) + ge * e + gv * v for row, ge, gv in rows]


def _advance_2(rows, x, e, v) -> list:
    """:func:`_advance_n` written out for two states (the LQ controllers of a first-order
    model): the same operations in the same order, so the same floats."""
    ((p00, p01), g0, h0), ((p10, p11), g1, h1) = rows
    x0, x1 = x
    return [p00 * x0 + p01 * x1 + g0 * e + h0 * v, p10 * x0 + p11 * x1 + g1 * e + h1 * v]


_AW: dict = {}


#: smallest |p| Ts of a nonzero controller pole that discretise accepts: below it exp(p Ts)
#: keeps fewer than about 7 of its 16 digits apart from 1
MIN_POLE_TS = 1e-9


def _aw_polynomial(lam: np.ndarray, Ts: float) -> np.ndarray:
    """A(z) with the roots exp(lam Ts); remembered for the last few (a redesign discretises one
    controller per observer root with the same LQ poles; the same array, bit for bit)."""
    def make():
        A_z = poly.from_roots(np.exp(lam * Ts))
        A_z.setflags(write=False)
        return A_z
    return remember(_AW, (lam.tobytes(), Ts), make, 16)


def discretise(ctrl: Controller, Ts: float, u_min: float = -np.inf, u_max: float = np.inf,
               aw_roots=None) -> DiscreteController:
    """ZOH-exact discrete controller with saturation and anti-windup (docs/method.md §6).

    C_d(z) = N(z)/P(z) is the ZOH equivalent of q/p (eq. (20)); it runs in the anti-windup
    form A(z) u = N(z) e + (A(z) - P(z)) sat(u) (eq. (21)).

    Parameters
    ----------
    ctrl : Controller or control.TransferFunction
        The continuous controller q/p (strictly proper). A transfer function has no design
        factors, so ``aw_roots`` must then be given.
    Ts : float
        Sampling period [s] (> 0).
    u_min, u_max : float, optional
        Saturation limits of u in deviation units [cm³/s] (default: none).
    aw_roots : array_like, shape (deg p,), optional
        Continuous-time roots [1/s] whose exp(root Ts) are the roots of A(z); default the roots
        of the design's m2 (the LQ poles).

    Returns
    -------
    DiscreteController

    Raises
    ------
    DesignError
        q/p not strictly proper, bad ``Ts`` or limits, anti-windup roots that are missing,
        of the wrong number or not stable; unstable controller poles whose growth per sample
        (:func:`growth_per_sample`) exceeds :data:`MAX_GROWTH`, or a ZOH equivalent that is not
        finite.

    Examples
    --------
    >>> import control
    >>> from pyid import lq_design, discretise
    >>> C = lq_design([1, 1 / 300], [-2 / 300], mu=1.0, phi=1e6, observer=-0.003)
    >>> Cz = discretise(C, 1.0).to_tf()
    >>> ref = control.sample_system(C.to_tf(), 1.0, method="zoh")
    >>> bool(abs(Cz(0.5) - ref(0.5)) < 1e-9 * abs(ref(0.5)))
    True
    """
    sampling_period(Ts, "discretise", DesignError)
    for name, v in (("u_min", u_min), ("u_max", u_max)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise DesignError(f"discretise: {name} must be a number, got {v!r}")
    if not u_min < u_max:
        raise DesignError(f"discretise: need u_min < u_max, got u_min={u_min}, u_max={u_max}")
    if is_tf(ctrl):
        if aw_roots is None:
            raise DesignError("discretise: a TransferFunction controller needs aw_roots (the "
                              "roots of the anti-windup polynomial A)")
        p, q = tf_pair(ctrl, "discretise controller", error=DesignError)
    elif isinstance(ctrl, Controller):
        p, q = poly.as_poly(ctrl.p), poly.as_poly(ctrl.q)
    else:
        raise DesignError(f"discretise: ctrl must be a Controller or a control.TransferFunction, "
                          f"got {type(ctrl).__name__}")
    n = poly.degree(p)
    if poly.degree(q) >= n:
        raise DesignError("controller q/p must be strictly proper for the anti-windup form")
    poles = np.roots(p)
    growth = growth_per_sample(poles, Ts) if np.all(np.isfinite(poles)) else 0.0
    if growth > MAX_GROWTH:
        unstable = ", ".join(f"{z:.4g}" for z in poles[poles.real > 0])
        g = f"{growth:.4g}"
        g = g if g != f"{MAX_GROWTH:g}" else repr(growth)        # at the limit: every digit
        raise DesignError(f"discretise: controller poles with positive real part {unstable} at "
                          f"Ts = {Ts:g} s grow by e^{g} per sample together (more than "
                          f"e^{MAX_GROWTH:g}): the controller is unstable far beyond what this "
                          "sampling period can hold")
    try:
        with np.errstate(all="ignore"):
            num, den, _ = lti.cont2discrete((q, p), Ts, method="zoh")
            num, den = np.ravel(num) / den[0], np.ravel(den) / den[0]
        finite = bool(np.all(np.isfinite(num)) and np.all(np.isfinite(den)))
    except (np.linalg.LinAlgError, ValueError):
        finite = False
    if not finite:
        raise DesignError(f"discretise: the ZOH equivalent of q/p at Ts = {Ts:g} s is not finite: "
                          f"controller poles {np.roots(p)} are too fast for this sampling period")
    # a period so short that exp(p Ts) rounds to 1 leaves no digits of the controller (Ts =
    # 1e-15 s gave N(z) = 0, a controller that does nothing, without a word)
    slow = np.abs(poles[np.abs(poles) > 0]) if np.all(np.isfinite(poles)) else np.zeros(0)
    if slow.size and float(np.min(slow)) * Ts < MIN_POLE_TS:
        raise DesignError(f"discretise: Ts = {Ts:g} s is too short for the controller's poles "
                          f"{np.roots(p)}: |p| Ts down to {float(np.min(slow)) * Ts if slow.size else 0.0:.3g} "
                          f"(below {MIN_POLE_TS:g}), so exp(p Ts) rounds to about 1 and the ZOH "
                          "equivalent loses its digits; sample slower")
    if not np.any(num):
        # q so small against p that its ZOH equivalent rounds to zero (phi/mu = 1e36): a
        # controller that does nothing; not a matter of the period (a probe's find)
        raise DesignError(f"discretise: the ZOH equivalent of q/p at Ts = {Ts:g} s is zero (q = {q}, "
                          f"p = {p}): the controller does nothing; its gain is below a double's "
                          "resolution, e.g. from a weight ratio phi/mu far too large")
    if aw_roots is None:
        lam = poly.roots(ctrl.m2)
    else:
        try:
            lam = np.asarray(aw_roots, complex)
        except (TypeError, ValueError):
            lam = None
        if lam is None or lam.ndim != 1 or not np.all(np.isfinite(lam)):
            raise DesignError(f"discretise: aw_roots must be {n} finite stable continuous-time roots "
                              f"[1/s], got {aw_roots!r}")
    if lam.size != n or np.any(lam.real >= 0):
        raise DesignError(f"discretise: anti-windup roots {lam} must be {n} stable continuous-time roots")
    try:
        A_z = _aw_polynomial(lam, float(Ts))
    except PolynomialError as exc:
        raise DesignError(f"discretise: aw_roots: {exc}") from None
    nv = A_z - den                                   # degree < n: leading coefficients cancel
    if abs(num[0]) > 1e-12 * np.max(np.abs(num)):
        raise DesignError("ZOH equivalent of q/p has a direct feed-through")
    # observable canonical form with inputs (e, v): x_{k+1} = A x_k + B [e_k, v_k], u_k = x_k[0]
    A = np.zeros((n, n))
    A[:, 0] = -A_z[1:]
    A[:-1, 1:] = np.eye(n - 1)
    return DiscreteController(A.tolist(), list(map(float, num[1:])), list(map(float, nv[1:])),
                              [1.0] + [0.0] * (n - 1), float(u_min), float(u_max), float(Ts))
