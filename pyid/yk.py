"""Modified dual Youla-Kucera identification: identify n_R only (docs/method.md sections 3-4).

With the in-loop controller C = q/p and the nominal model G_N = b_N/a_N,
    z   = A_N y - B_N u = (a_N y - b_N u) / m1,       x = Q y + P u = (q y + p u) / m2,
    z_F = F1 z,  x_F = F2 x,   F1 = m3m4 / m2^2,  F2 = 1 / (m1 m2)                     (12)
    z_F = n_R x_F + noise,     n_R = a_N b0 - b_N a0                                    (13)
    a_N b^0 - b_N a^0 = n_R    (a^0 monic, same degrees as a_N, b_N)                    (14)
Every filter is written over the common denominator m1 m2^2 and applied exactly to the
sampled record (u: zero-order hold, y: first-order hold) by :mod:`pyid.sampled`.

**Which controller.** x = Q r is noise-free only for the controller that was in the loop when
the record was taken. Every iteration on one record therefore uses that controller (``in_loop``)
to build P, Q and m1 m2; the controller designed from the final model is a *different* object,
applied to the plant for the *next* record (see :mod:`pyid.experiment`).

Degrees: any monic a_N of degree n with deg b_N < n; n_R has degree n + deg b_N and the
regressors s^k x_F, k = 0..deg n_R, are proper filters of u and y (checked).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import poly
from .checks import sampling_period
from .design import Controller, closed_loop_poly
from .interop import is_tf, make_tf, tf_pair
from .sampled import FilterBank

__all__ = ["Model", "Iteration", "Identification", "IdentificationError", "ExcitationError",
           "UnstableModelError", "split_m1m2", "RegressionFilters", "regression_filters",
           "regressors", "estimate_nR", "update_model", "identify", "excitation_ratio",
           "first_iteration_filters"]


from .errors import ExcitationError, IdentificationError, UnstableModelError  # noqa: E402


@dataclass(frozen=True)
class Model:
    """Linear plant model G = b / a in deviation variables (docs/method.md eq. (5)).

    Parameters
    ----------
    a : ndarray, shape (n + 1,)
        Denominator coefficients in s, highest power first, monic (``a[0] == 1``); time in s.
    b : ndarray, shape (m + 1,)
        Numerator coefficients, highest power first, m < n; output units (K) per input units
        (cm³/s) times s^-k.

    See Also
    --------
    Model.of : build from any (a, b) pair or a ``control.TransferFunction``, normalised.

    Examples
    --------
    >>> from pyid import Model
    >>> G = Model.of([300.0, 1.0], [-3.6])       # gain -3.6 K/(cm³/s), time constant 300 s
    >>> G.a, G.b
    (array([1.        , 0.00333333]), array([-0.012]))
    >>> round(G.gain, 6)
    -3.6
    >>> import control
    >>> round(float(control.dcgain(G.to_tf())), 6)
    -3.6
    """
    a: np.ndarray
    b: np.ndarray

    @staticmethod
    def of(a, b=None) -> "Model":
        """Model b/a with a made monic; ``a`` may instead be a ``control.TransferFunction``.

        Parameters
        ----------
        a : array_like, shape (n + 1,), or control.TransferFunction
            Denominator (highest power first), or a continuous SISO transfer function (then
            ``b`` must be None).
        b : array_like, shape (m + 1,), optional
            Numerator (highest power first).

        Returns
        -------
        Model

        Raises
        ------
        IdentificationError
            When both a transfer function and ``b`` are given, ``b`` is missing, or the
            transfer function is not continuous SISO.
        """
        if is_tf(a):
            if b is not None:
                raise IdentificationError("Model.of: give either a TransferFunction or (a, b), not both")
            a, b = tf_pair(a, "model", error=IdentificationError)
        elif b is None:
            raise IdentificationError("Model.of: numerator b is missing (or pass a TransferFunction)")
        a, b = poly.as_poly(a), poly.as_poly(b)
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            raise IdentificationError(f"Model.of: coefficients must be finite, got a={a}, b={b}")
        if a[0] == 0:
            raise IdentificationError(f"Model.of: denominator a must be nonzero, got {a}")
        return Model(a / a[0], b / a[0])

    def to_tf(self):
        """The model as a continuous ``control.TransferFunction`` b(s)/a(s).

        Returns
        -------
        control.TransferFunction
            SISO, continuous time (dt = 0), time in s.

        Examples
        --------
        >>> from pyid import Model
        >>> import control
        >>> float(control.dcgain(Model.of([1, 0.01], [-0.02]).to_tf()))
        -2.0
        """
        return make_tf(self.b, self.a)

    @property
    def gain(self) -> float:
        return float(self.b[-1] / self.a[-1])

    def coefficients(self) -> np.ndarray:
        """Free coefficients (a without its monic 1, then b): the identified parameters."""
        return np.concatenate([self.a[1:], self.b])


@dataclass(frozen=True)
class Iteration:
    """One pass of steps 1-5 on a record: the n_R found (13) and the model after the update (14).

    ``excitation`` is the share of eq. (16); ``damping`` the factor applied to the update
    (1.0: none, 0.5: halved once, ...)."""
    index: int
    n_R: np.ndarray
    model: Model
    m3m4: np.ndarray
    m1: np.ndarray
    m2: np.ndarray
    damping: float
    excitation: float

    @property
    def n_R_rel(self) -> float:
        """max |n_R| relative to max |model coefficient| (the stopping measure)."""
        return float(np.max(np.abs(self.n_R)) / np.max(np.abs(self.model.coefficients())))


# An identification has converged when the last relative correction max|n_R| / max|coefficient|
# is below this (docs/method.md section 4.3): the model moved by less than one part in a
# million in the last iteration. Independent of ``tol`` (which only stops early).
NR_CONVERGED = 1e-6


@dataclass(frozen=True)
class Identification:
    """Full history of the iterations on one record (docs/method.md section 4).

    Parameters
    ----------
    in_loop : Controller
        The controller that was in the loop when the record was taken; every iteration's
        filters use it (eq. (12)).
    initial : Model
        The nominal model G_N the iterations started from.
    iterations : list of Iteration
        One entry per iteration: ``n_R`` (eq. (13)), the updated ``model`` (eq. (14)), ``m3m4``
        (eq. (8)), ``damping`` (1 = undamped update) and ``excitation`` (eq. (16)).
    converged : bool
        True when the iterations stopped early because max|n_R| / max|coefficient| fell below
        ``tol`` (also :attr:`stopped_early`; with the default ``tol = 0`` never).
    identification_converged : bool (property)
        The last iteration's relative correction max|n_R| / max|coefficient| is below
        :data:`NR_CONVERGED` (1e-6), whatever ``tol`` was: the iteration reached its fixed
        point (docs/method.md section 4.3).

    Examples
    --------
    >>> import numpy as np
    >>> from pyid import Model, lq_design, discretise, identify
    >>> from pyid.model_loop import simulate_loop
    >>> true, nominal = Model.of([1, 1 / 300], [-2 / 300]), Model.of([1, 1 / 450], [-1.2 / 450])
    >>> C = lq_design(nominal.a, nominal.b, mu=1.0, phi=200.0, observer=-0.01)
    >>> r = np.where(np.arange(1500) >= 50, 1.0, 0.0)
    >>> rec = simulate_loop(true.a, true.b, discretise(C, 1.0), r, 1.0)
    >>> ident = identify(rec.u, rec.y, 1.0, C, nominal, iterations=10)
    >>> ident.model is ident.iterations[-1].model, len(ident.iterations)
    (True, 10)
    """
    in_loop: Controller
    initial: Model
    iterations: list = field(default_factory=list)
    converged: bool = False

    @property
    def stopped_early(self) -> bool:
        """The iterations stopped before ``iterations`` because n_R fell below ``tol``."""
        return bool(self.converged)

    @property
    def identification_converged(self) -> bool:
        """Last max|n_R| / max|coefficient| < :data:`NR_CONVERGED`, independent of ``tol``."""
        return bool(self.iterations) and bool(self.iterations[-1].n_R_rel < NR_CONVERGED)

    @property
    def model(self) -> Model:
        return self.iterations[-1].model if self.iterations else self.initial


def split_m1m2(cl, observer) -> tuple[np.ndarray, np.ndarray]:
    """Split the closed-loop polynomial a_N p + b_N q into m1 (degree of ``observer``) and m2.

    m1 takes the real roots nearest to the in-loop design's observer roots, so that for the
    design model the split reproduces the design's own m1, m2 (step 5: "re-split m1 m2").
    When the model of an iteration moves the observer roots into complex pairs (a model of
    order two or more: fewer real roots than the observer degree), m1 is completed with the
    complex-conjugate pairs nearest to the remaining observer roots; m1 only has to be stable.
    """
    cl = poly.as_poly(cl)
    roots = poly.roots(cl)
    obs = np.atleast_1d(np.asarray(observer, float))
    is_real = np.abs(roots.imag) <= 1e-9 * np.maximum(1.0, np.abs(roots))
    real_idx = [i for i in range(roots.size) if is_real[i]]
    k = min(len(real_idx), obs.size)        # real roots for m1; pairs for the rest
    if (obs.size - k) % 2:
        k -= 1
    chosen = []
    for o in obs[:k]:
        cand = [i for i in real_idx if i not in chosen]
        chosen.append(min(cand, key=lambda i: abs(roots[i].real - o)))
    left = list(obs[k:])
    while left:
        upper = [i for i in range(roots.size) if not is_real[i] and roots[i].imag > 0
                 and i not in chosen]
        if len(left) < 2 or not upper:
            raise IdentificationError(
                f"cannot split a_N p + b_N q = {cl}: its real roots and complex pairs do not "
                f"make a stable m1 of degree {obs.size} (observer roots {obs.tolist()})")
        i = min(upper, key=lambda i: abs(roots[i] - left[0]))
        j = min((k for k in range(roots.size) if k not in chosen and k != i),
                key=lambda k: abs(roots[k] - np.conj(roots[i])))
        chosen += [i, j]
        left = left[2:]
    picked = np.where(is_real[chosen], roots[chosen].real, roots[chosen])
    m1 = poly.from_roots(picked)
    rest = np.delete(roots, chosen)
    m2 = poly.from_roots(rest, cl[0])
    return m1, m2


def excitation_ratio(x_F: np.ndarray, parts: tuple) -> float:
    """rms(x_F) / (sum of rms of its two parts): near 0 when P u + Q y = Q r carries no r."""
    denom = sum(np.sqrt(np.mean(p ** 2)) for p in parts)
    return float(np.sqrt(np.mean(x_F ** 2)) / denom) if denom > 0 else 0.0


@dataclass(frozen=True)
class RegressionFilters:
    """The filters of (12)-(13) over the common denominator m1 m2^2, as basis weights.

    Column 0 is the target z_F = F1 z, columns 1.. the regressors s^k x_F, k = deg n_R .. 0
    (highest power first). Each signal w = dy * y + By @ Wy + du * u + Bu @ Wu, where By, Bu are
    the basis signals of ``fy`` (FOH, for y) and ``fu`` (ZOH, for u).
    """
    fy: FilterBank
    fu: FilterBank
    dy: np.ndarray
    Wy: np.ndarray
    du: np.ndarray
    Wu: np.ndarray
    x_parts: tuple       # ((dy, wy), (du, wu)) of x_F itself, for the excitation measure

    def batch(self, u, y):
        """(target, X, excitation) for whole records u, y."""
        By, Bu = self.fy.basis(y), self.fu.basis(u)
        out = np.outer(y, self.dy) + By @ self.Wy + np.outer(u, self.du) + Bu @ self.Wu
        (ay, wy), (au, wu) = self.x_parts
        x_y, x_u = ay * y + By @ wy, au * u + Bu @ wu
        return out[:, 0], out[:, 1:], excitation_ratio(x_y + x_u, (x_y, x_u))


def regression_filters(Ts: float, ctrl: Controller, model: Model, m3m4, m1, m2) -> RegressionFilters:
    """Build the exact sampled filters of (12)-(13) and check that each is proper."""
    p, q = ctrl.p, ctrl.q
    D = poly.mul(m1, m2, m2)
    deg_nR = poly.degree(model.a) + poly.degree(model.b)
    # F1 z = m3m4 (a_N y - b_N u) / (m1 m2^2); x_F = (q y + p u) / (m1 m2^2)
    ny = [poly.mul(m3m4, model.a)]
    nu = [-poly.mul(m3m4, model.b)]
    for k in range(deg_nR, -1, -1):
        sk = np.zeros(k + 1); sk[0] = 1.0
        ny.append(poly.mul(sk, q)); nu.append(poly.mul(sk, p))
    for name, num in [("F1 z (y part)", ny[0]), ("F1 z (u part)", nu[0]),
                      (f"s^{deg_nR} x_F (y part)", ny[1]), (f"s^{deg_nR} x_F (u part)", nu[1])]:
        if not poly.is_proper(num, D):
            raise IdentificationError(f"filter {name} of degree {poly.degree(num)} over m1 m2^2 of "
                                      f"degree {poly.degree(D)} is not proper")
    fy = FilterBank.build(D, Ts, "foh")
    fu = FilterBank.build(D, Ts, "zoh", T0=fy.T0)
    cy = [fy.coefficients(n) for n in ny]
    cu = [fu.coefficients(n) for n in nu]
    return RegressionFilters(fy, fu, np.array([c[0] for c in cy]), np.column_stack([c[1] for c in cy]),
                             np.array([c[0] for c in cu]), np.column_stack([c[1] for c in cu]),
                             (fy.coefficients(q), fu.coefficients(p)))


def regressors(u, y, Ts: float, ctrl: Controller, model: Model, m3m4, m1, m2):
    """Target z_F and regressor matrix [s^k x_F], k = deg n_R .. 0 (eqs. 12-13), plus excitation."""
    return regression_filters(Ts, ctrl, model, m3m4, m1, m2).batch(np.asarray(u, float),
                                                                   np.asarray(y, float))


def estimate_nR(target, X, min_excitation: float, excitation: float,
                max_cond: float = 1e10) -> np.ndarray:
    """Least squares for n_R (13), columns normalised; ExcitationError on a poor record."""
    norms = np.sqrt(np.sum(X ** 2, axis=0))
    if excitation < min_excitation or np.any(norms == 0):
        raise ExcitationError(
            f"record has no useful excitation: x = P u + Q y carries {excitation:.2e} of its parts "
            f"(need >= {min_excitation:.2e}); change the set point or add a test signal")
    Xn = X / norms
    sv = np.linalg.svd(Xn, compute_uv=False)
    if sv[-1] <= 0 or sv[0] / sv[-1] > max_cond:
        raise ExcitationError(f"regressors [s^k x_F] are collinear (condition {sv[0] / max(sv[-1], 1e-300):.2e}"
                              f" > {max_cond:.0e}): the record does not excite the loop enough")
    theta, *_ = np.linalg.lstsq(Xn, target, rcond=None)
    return theta / norms


def update_model(model: Model, n_R) -> Model:
    """Solve a_N b^0 - b_N a^0 = n_R (14) for monic a^0 and b^0 of the model's degrees."""
    n, m = poly.degree(model.a), poly.degree(model.b)
    try:
        a_hat, b_hat = poly.diophantine(-model.b, model.a, n_R, n, m, monic_x=True)
    except poly.PolynomialError as exc:
        raise IdentificationError(f"model update (14) failed: {exc}") from exc
    a_hat = np.concatenate([np.zeros(n + 1 - a_hat.size), a_hat]) if a_hat.size < n + 1 else a_hat
    b_hat = np.concatenate([np.zeros(m + 1 - b_hat.size), b_hat]) if b_hat.size < m + 1 else b_hat
    return Model(a_hat, b_hat)


def first_iteration_filters(Ts: float, in_loop: Controller, model0: Model):
    """(m3m4_0, RegressionFilters) of iteration 1: m3m4 approximated by the nominal model."""
    m3m4 = closed_loop_poly(model0.a, model0.b, in_loop.p, in_loop.q)
    if not poly.is_hurwitz(m3m4):
        raise UnstableModelError(f"the in-loop controller does not stabilise the initial model: "
                                 f"a p + b q = {m3m4}, roots {np.roots(m3m4)}")
    m1, m2 = split_m1m2(m3m4, in_loop.observer)
    return m3m4, regression_filters(Ts, in_loop, model0, m3m4, m1, m2)


def identify(u, y, Ts: float, in_loop: Controller, model0: Model, iterations: int = 10,
             tol: float = 0.0, min_excitation: float = 0.05, max_halvings: int = 8,
             initial_nR=None) -> Identification:
    """Identify a model from one closed-loop record by the modified dual-YK scheme.

    Iterates steps 1-5 of docs/method.md section 4.3 on the record {u, y}: filters (12),
    least squares for n_R (13), model update (14), m3m4 = a^0 p + b^0 q (8), re-split of
    m1 m2. Stops after ``iterations`` or when max|n_R| / max|coefficient| < ``tol``. An
    update whose m3m4 is not Hurwitz is damped towards the previous model by halving
    (section 4.4).

    Parameters
    ----------
    u : array_like, shape (N,)
        Applied (saturated) input, deviation from the operating point, e.g. cm³/s; sample k
        is held over [k Ts, (k + 1) Ts). N >= 10.
    y : array_like, shape (N,)
        Measured output at t = k Ts, deviation from the operating point, e.g. K.
    Ts : float
        Sampling period [s].
    in_loop : Controller
        The controller that was in the loop when the record was taken (used for every
        iteration, docs/method.md section 4.3).
    model0 : Model or control.TransferFunction
        The nominal model G_N the iterations start from (continuous SISO, strictly proper).
    iterations : int, optional
        Maximum number of iterations (default 10).
    tol : float, optional
        Stop early when max|n_R| / max|coefficient| falls below it (default 0: never).
    min_excitation : float, optional
        Smallest acceptable excitation share of x = P u + Q y, eq. (16) (default 0.05).
    max_halvings : int, optional
        Halvings of an update towards the previous model before giving up (default 8).
    initial_nR : array_like, shape (deg a + deg b + 1,), optional
        An estimate of n_R (e.g. the online identifier's) that replaces the least squares of
        iteration 1.

    Returns
    -------
    Identification
        The history of the iterations; ``.model`` is the last model.

    Raises
    ------
    IdentificationError
        Bad arguments (Ts, in_loop, iterations, initial_nR), bad record shapes or values, or a
        filter that is not proper.
    ExcitationError
        The record does not excite the regression (eq. (16) below ``min_excitation``, or
        collinear regressors).
    UnstableModelError
        The in-loop controller does not stabilise the initial model, or an update even after
        ``max_halvings`` halvings.

    Examples
    --------
    >>> import numpy as np
    >>> from pyid import Model, lq_design, discretise, identify
    >>> from pyid.model_loop import simulate_loop
    >>> true, nominal = Model.of([1, 1 / 300], [-2 / 300]), Model.of([1, 1 / 450], [-1.2 / 450])
    >>> C = lq_design(nominal.a, nominal.b, mu=1.0, phi=200.0, observer=-0.01)
    >>> r = np.where(np.arange(1500) >= 50, 1.0, 0.0)       # unit set-point step at 50 s
    >>> rec = simulate_loop(true.a, true.b, discretise(C, 1.0), r, 1.0)
    >>> G = identify(rec.u, rec.y, 1.0, C, nominal.to_tf(), iterations=10).model
    >>> np.round(G.b / G.a[-1], 3), np.round(1 / G.a[-1], 1)     # gain and time constant
    (array([-2.]), np.float64(300.0))
    """
    if is_tf(model0):
        model0 = Model.of(model0)
    elif not isinstance(model0, Model):
        raise IdentificationError(f"model0 must be a Model or a control.TransferFunction, "
                                  f"got {type(model0).__name__}")
    a0, b0 = np.asarray(model0.a, float), np.asarray(model0.b, float)
    if not (np.all(np.isfinite(a0)) and np.all(np.isfinite(b0))):
        raise IdentificationError(f"model0 has coefficients that are not finite: a={a0}, b={b0}")
    if not np.any(b0) or poly.degree(b0) >= poly.degree(a0):
        raise IdentificationError(f"model0 must be strictly proper, deg b < deg a with b nonzero, got "
                                  f"a={a0}, b={b0} (Model.of takes the denominator first: Model.of(a, b))")
    u, y = np.asarray(u, float), np.asarray(y, float)
    if u.shape != y.shape or u.ndim != 1 or u.size < 10:
        raise IdentificationError(f"record u, y must be 1-D of equal length >= 10, got {u.shape}, {y.shape}")
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(y))):
        raise IdentificationError("record contains NaN or inf")
    sampling_period(Ts, "identify", IdentificationError)
    if not isinstance(in_loop, Controller):
        raise IdentificationError(f"in_loop must be the continuous Controller of the loop (from lq_design, the "
                                  f"one discretise was given), got {type(in_loop).__name__}")
    if isinstance(iterations, bool) or not isinstance(iterations, (int, np.integer)) or iterations < 1:
        raise IdentificationError(f"iterations must be a whole number >= 1, got {iterations!r}")
    if isinstance(max_halvings, bool) or not isinstance(max_halvings, (int, np.integer)) or max_halvings < 0:
        raise IdentificationError(f"max_halvings must be a whole number >= 0, got {max_halvings!r}")
    # tol=True stopped after one iteration, min_excitation=nan switched the excitation guard off
    for name, v, lo, hi in (("tol", tol, 0.0, np.inf), ("min_excitation", min_excitation, 0.0, 1.0)):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)) \
                or not (np.isfinite(v) and lo <= v <= hi):
            rng = f">= {lo:g}" if hi == np.inf else f"in [{lo:g}, {hi:g}]"
            raise IdentificationError(f"identify: {name} must be a finite number {rng}, got {v!r}")
    n_coef = poly.degree(model0.a) + poly.degree(model0.b) + 1
    if initial_nR is not None:
        try:
            nR0 = np.asarray(initial_nR, float)
        except (TypeError, ValueError):
            nR0 = None
        if nR0 is None or nR0.shape != (n_coef,) or not np.all(np.isfinite(nR0)):
            raise IdentificationError(f"identify: initial_nR must be {n_coef} finite coefficients (deg a + "
                                      f"deg b + 1), got {initial_nR!r}")
    model = model0
    try:
        m3m4, filters = first_iteration_filters(Ts, in_loop, model0)     # (m3m4)_0 from G_N
    except poly.PolynomialError as exc:
        raise IdentificationError(f"the filters of iteration 1: {exc}") from exc
    hist = []
    converged = False
    for i in range(1, iterations + 1):
        m1, m2 = split_m1m2(closed_loop_poly(model.a, model.b, in_loop.p, in_loop.q),
                            in_loop.observer)                                   # step 5 / step 1
        if i > 1:                               # iteration 1's filters came with (m3m4)_0
            filters = regression_filters(Ts, in_loop, model, m3m4, m1, m2)
        try:
            target, X, exc = filters.batch(u, y)                                 # step 1
        except (ValueError, np.linalg.LinAlgError) as err:       # Ts = 1e300: exp overflows
            raise IdentificationError(f"identify: iteration {i}: the filters cannot be discretised at "
                                      f"Ts = {Ts:g} s ({err}): is Ts the record's sampling period [s]?") from err
        if i == 1 and initial_nR is not None:
            if exc < min_excitation:
                estimate_nR(target, X, min_excitation, exc)                      # raises
            n_R = np.asarray(initial_nR, float)
        else:
            n_R = estimate_nR(target, X, min_excitation, exc)                    # step 2
        new = update_model(model, n_R)                                           # step 3
        lam = 1.0
        for _ in range(max_halvings + 1):
            cand = new if lam == 1.0 else Model(model.a + lam * (new.a - model.a),
                                                model.b + lam * (new.b - model.b))
            m3m4_new = closed_loop_poly(cand.a, cand.b, in_loop.p, in_loop.q)   # step 4
            if poly.is_hurwitz(m3m4_new):
                break
            lam /= 2
        else:
            raise UnstableModelError(
                f"iteration {i}: the updated model {new.b}/{new.a} is not stabilised by the in-loop "
                f"controller (m3m4 = {m3m4_new}, roots {np.roots(m3m4_new)}), even damped "
                f"{max_halvings} times")
        it = Iteration(i, n_R, cand, m3m4_new, m1, m2, lam, exc)
        hist.append(it)
        model, m3m4 = cand, m3m4_new                                             # step 5
        if it.n_R_rel < tol:
            converged = True
            break
    # a model whose poles no sample of the record resolves is no result: u and y swapped gave
    # tau = 4e-29 s at Ts = 1 s, returned as if identified (a probe's find)
    with np.errstate(all="ignore"):
        fast = float(np.max(np.abs(np.roots(model.a)))) * Ts if poly.degree(model.a) >= 1 else 0.0
    if not fast <= MAX_POLE_TS:
        raise IdentificationError(
            f"identify: the identified model {model.b}/{model.a} has a pole with |p| Ts = {fast:.3g}, "
            f"beyond what a record sampled at Ts = {Ts:g} s resolves (at most {MAX_POLE_TS:g}): are u "
            "and y swapped, or is Ts not the record's sampling period?")
    return Identification(in_loop, model0, hist, converged)


#: the largest |pole| * Ts of an identified model that :func:`identify` returns
MAX_POLE_TS = 1e3
