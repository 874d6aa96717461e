"""The validation model: what the last record says the identified model misses (docs/method.md 7).

The identified model M = b/a keeps the nominal model's order n (first order for the CSTR), and
the modified dual-YK scheme fits it to the closed loop it was identified in. A faster controller
excites the plant where M is least accurate. The redesign rule (:mod:`pyid.redesign`, rule
``model_aware``) therefore checks each candidate controller against a second model of the same
record, one that can show the error of M: a model V of order n + 1 with n zeros,

    V(s) = (c_n s^n + ... + c_0) / prod_j (s^2 + 2 zeta_j w_j s + w_j^2) [ (s + p) ]      (22b)

with w_j, zeta_j, p > 0 (parametrised by their logarithms), so V is stable unless a damping or
a pole underflows to zero (then V is refused), and with free numerator coefficients,
so right-half-plane zeros are allowed. It is fitted to the record by output error: the
open-loop simulation of V, driven by the applied input u from rest and ZOH-exact, is fitted
to the measured output y. In closed loop the direct output-error fit is consistent when the
noise is white measurement noise, because then its noise structure (H = 1) is the true one.

The output-error cost has local minima (a lightly damped plant is the typical case: a fit
started from a first-order M and an extra real pole lands on a resonance far from the true one).
The fit therefore starts from M times an extra pole at 2 and at 10 times M's slowest pole, and
from the poles of equation-error (ARX) models of the record (:func:`arx_models`: orders n + 1
and higher, their n + 1 slowest poles mapped to s = ln(z) / Ts), and keeps the best fit.

Its fit is then **checked, not assumed** (:data:`FIT_GATE`): the same ARX models, simulated
open loop from rest on the record's input, are a yardstick that needs no optimisation. When V
(or M, when no V fits better) fits the record worse than the best of them by more than
FIT_GATE of the record's output rms, V does not describe the record, and it is fitted again
with a pole more (order n + 2 with n + 1 zeros, ..., up to :data:`MAX_EXTRA_ORDER` more).
A plant of higher order than n + 1 can also hide below that check (noise-free within its
margin; with noise, which biases the ARX models). So V is always fitted with one pole more,
nested (V's poles and one more, whose zero can cancel it), and the pole is taken when that fits
the record better by more than :data:`ORDER_GAIN` of its output rms; V's ``note`` says why its
order was raised. When no order passes the fit check, ``problem`` says why, and rule
``model_aware`` designs nothing from this record (:mod:`pyid.redesign`).
V is never used for the design: the controller is always designed from M. V is only used for
three checks of a candidate controller: closed-loop stability, the predicted overshoot and
settling, and the predicted performance error J^Delta between V and M in the loop.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.optimize

from . import lti, poly
from .model_loop import plant_ss
from .yk import Model

__all__ = ["ValidationModel", "validation_model", "open_loop_output", "arx_models", "FIT_GATE"]

#: V does not describe the record when its rms output error exceeds the best equation-error
#: model's (:func:`arx_models`, simulated open loop) by more than this share of the record's
#: output rms: 0.5 %, a quarter of the 2 % band the settling predictions are read in and the
#: size of the scenarios' overshoot bound (a third-order plant whose V erred by 1.2 % of the
#: record had its designs approved at <= 0.5 % overshoot on V and measured 2.2-2.9 %)
FIT_GATE = 0.005
#: the orders of the equation-error models, from n + 1 (V's) up to n + 1 + ARX_EXTRA_ORDERS
ARX_EXTRA_ORDERS = 4
#: V's order is raised above n + 1 at most this many times
MAX_EXTRA_ORDER = 2
#: V's order is raised by one when that fits the record better by more than this share of the
#: record's output rms (sqrt(rms_k^2 - rms_{k+1}^2)): 0.3 %, above the 0.25 % that noise and the
#: reactor's nonlinearity gave on the repository's records (0.18 % on the paper's) and below
#: the 0.45 % of a fourth-order plant whose V of order 2 approved a C_2 that overshot by 16.5 %
ORDER_GAIN = 0.003
#: a V with a pole p, |p| Ts > FAST_POLE, is refused (the pole decays within a sample)
FAST_POLE = 20.0
#: ... and the raise must also gain more than this many times what fitting the noise alone
#: gains from two more parameters, sqrt(2 / N) rms_{k+1} (on a step of 0.03 with noise 0.01
#: the share of the output rms alone raised V's order on noise and slowed 7 of 16 campaigns)
ORDER_NOISE = 5.0
#: the residual evaluations of each start of the short fit that decides whether V's order is
#: raised (the decisions of 80 evaluations, at a fifth of their cost, on 30 probe records)
HIGHER_ORDER_EVALUATIONS = 20


@dataclass(frozen=True)
class ValidationModel:
    """V of eq. (22b), fitted to one record.

    Parameters
    ----------
    model : Model
        V in deviation variables (order n + 1 with n zeros; higher when that order fails the fit
        check, see ``note``), or M itself when no V of that form fits the record better.
    rms, rms_design : float
        The rms open-loop output error of V and of M on the record [output units].
    note : str
        Empty, or why V is M.
    rms_reference : float
        The smallest rms open-loop output error of the record's equation-error models
        (:func:`arx_models`), the yardstick of the fit check (nan: none is stable).
    problem : str
        Empty when V describes the record (the fit check, :data:`FIT_GATE`); else why not: then
        no design may be approved by V.
    """
    model: Model
    rms: float
    rms_design: float
    note: str = ""
    rms_reference: float = float("nan")
    problem: str = ""

    @property
    def trusted(self) -> bool:
        """V passed the fit check (``problem`` is empty)."""
        return not self.problem


def open_loop_output(model: Model, u, Ts: float) -> np.ndarray:
    """Output of ``model`` driven from rest by the staircase u (ZOH-exact, deviations).

    With well separated poles p_i (residues r_i) the ZOH equivalent is the sum of first-order
    terms r_i (e^{p_i Ts} - 1) / p_i / (z - e^{p_i Ts}), combined over one real denominator and
    filtered once; near-repeated poles use the discretised state space
    (:func:`pyid.model_loop.plant_ss`)."""
    u = np.asarray(u, float)
    p = _simple_poles(model.a)
    if p is not None:
        res = np.polyval(model.b, p) / np.polyval(np.polyder(model.a), p)
        z = np.exp(p * Ts)
        c = res * (z - 1.0) / p
        den = np.poly(z)
        num = np.zeros(z.size + 1, complex)
        for i in range(z.size):
            num[1:] += c[i] * np.poly(np.delete(z, i))
        return lti.lfilter(num.real, den.real, u)
    Phi, Gam, C, D = plant_ss(model.a, model.b, Ts)
    num, den = lti.ss2tf(Phi, Gam.reshape(-1, 1), C.reshape(1, -1), [[D]])
    return lti.lfilter(np.ravel(num), den, np.asarray(u, float))


def _simple_poles(a):
    """The roots of a when they are nonzero and well separated (a relative gap above 1e-3, so
    the partial-fraction expansion is accurate), else None."""
    p = _roots(a)
    return p if _separated(p) else None


def _separated(p) -> bool:
    """The roots p are nonzero and well separated: a relative gap above 1e-3."""
    if not p.size or not np.all(p != 0):
        return False
    gaps = np.abs(p[:, None] - p[None, :])
    np.fill_diagonal(gaps, np.inf)
    return bool(np.min(gaps) > 1e-3 * np.max(np.abs(p)))


def _roots(a) -> np.ndarray:
    """``np.roots(a)``, the same floats: for a float a without leading or trailing zeros the
    eigenvalues of np.roots' companion matrix, without its general set-up (a hot path of the
    fit: one call per residual)."""
    a = np.asarray(a)
    if a.dtype != np.float64 or a.ndim != 1 or a.size < 2 or a[0] == 0 or a[-1] == 0:
        return np.roots(a)
    A = np.diag(np.ones((a.size - 2,), a.dtype), -1)
    A[0, :] = -a[1:] / a[0]
    return np.linalg.eigvals(A)


def _poly(zeros: np.ndarray):
    """``np.poly(zeros)`` for a 1-D float or complex array, the same floats (the same
    convolutions; real when the zeros are closed under conjugation), without its set-up."""
    if zeros.size == 0:
        return 1.0
    dt = zeros.dtype
    a = np.ones((1,), dtype=dt)
    for zero in zeros:
        a = np.convolve(a, np.array([1, -zero], dtype=dt), mode="full")
    if dt.kind == "c" and np.all(np.sort(zeros) == np.sort(zeros.conjugate())):
        a = a.real.copy()
    return a


def _factors(roots) -> tuple[list, list]:
    """The stable roots as quadratic factors (log w, log zeta) and at most one real (log p)."""
    roots = sorted(roots, key=lambda z: (abs(z), z.imag))
    cplx = [z for z in roots if z.imag > 1e-12 * abs(z)]
    real = [z.real for z in roots if abs(z.imag) <= 1e-12 * abs(z)]
    quads = [(np.log(abs(z)), np.log(-z.real / abs(z))) for z in cplx]
    while len(real) >= 2:
        r1, r2 = real.pop(0), real.pop(0)
        w = np.sqrt(r1 * r2)
        quads.append((np.log(w), np.log(-(r1 + r2) / (2 * w))))
    return quads, [np.log(-r) for r in real]


def _denominator(quads, reals) -> np.ndarray:
    """prod (s^2 + 2 zeta w s + w^2) prod (s + p) for the (log w, log zeta) and log p (the same
    floats as poly.mul of the factors: its convolutions, without its checks)."""
    a = np.ones(1)
    for lw, lz in quads:
        w, z = np.exp(lw), np.exp(lz)
        a = np.convolve(a, np.array([1.0, 2 * z * w, w * w]))
    for lp in reals:
        a = np.convolve(a, np.array([1.0, np.exp(lp)]))
    return a


def validation_model(u, y, Ts: float, model: Model) -> ValidationModel:
    """Fit V of eq. (22b), order n + 1 with n zeros, to one closed-loop record by output error.

    Parameters
    ----------
    u, y : array_like, shape (N,)
        Applied input and measured output of the record, deviations from the operating point.
    Ts : float
        Sampling time [s].
    model : Model
        M, the identified model of this record (stable, strictly proper, order n).

    Returns
    -------
    ValidationModel
        V and its fit; V = M (with a ``note``) when no V fits the record better than M; its
        ``problem`` is not empty when it fails the fit check at every order tried.

    Examples
    --------
    >>> import numpy as np
    >>> from pyid.yk import Model
    >>> from pyid.validation import open_loop_output, validation_model
    >>> M = Model.of([300.0, 1.0], [-3.6])
    >>> truth = Model.of(np.polymul([200.0, 1.0], [60.0, 1.0]), [-3.6 * 150.0, -3.6])
    >>> u = np.where(np.arange(3000) >= 100, -0.8, 0.0) + 0.1 * np.sin(np.arange(3000) / 40)
    >>> v = validation_model(u, open_loop_output(truth, u, 1.0), 1.0, M)
    >>> np.round(np.sort(-np.roots(v.model.a)) ** -1, 3), np.round(-1 / np.roots(v.model.b), 3)
    (array([200.,  60.]), array([150.]))
    """
    u, y = np.asarray(u, float), np.asarray(y, float)
    n = poly.degree(model.a)
    rms_m = float(np.sqrt(np.mean((open_loop_output(model, u, Ts) - y) ** 2)))
    roots = np.roots(model.a)
    if np.any(roots.real >= 0):
        return ValidationModel(model, rms_m, rms_m, "M is not stable: V = M")
    slow = float(np.min(np.abs(roots)))
    arx = arx_models(u, y, range(n + 1, n + 2 + ARX_EXTRA_ORDERS))
    fitted = [m for m in arx if np.isfinite(m.rms)]
    rms_ref = min((m.rms for m in fitted), default=float("nan"))
    scale = float(np.sqrt(np.mean(y ** 2)))
    # V of eq. (22b), order n + 1, from M's starts and the equation-error models'. (The ARX
    # starts only after a failed fit check would cost nothing in the common case, but miss a
    # wrong minimum that noise hides: with noise sigma 0.02 on the damped record, V of M's starts
    # had rms 0.053 against the plant's 0.020, within the check's margin of the noise-biased ARX
    # models.)
    k = n + 1
    V, rms_v, note = _fit_order(k, u, y, Ts, model, _model_starts(roots, slow, 1)
                                + _arx_starts(fitted, k, Ts), rms_m)
    # one pole more (nested: V's poles and one more, whose zero can cancel it, so it fits at
    # least as well) while that fits the record better by more than ORDER_GAIN of its output
    # rms, or while V fails the fit check (then from M's and the ARX models' starts too)
    why = ""
    while k < n + 1 + MAX_EXTRA_ORDER:
        failed = fit_problem(rms_v, rms_ref, scale, fitted, V is model)
        starts = _nested_starts(V.a, k + 1)
        if failed:
            starts += _model_starts(roots, slow, k + 1 - n) + _arx_starts(fitted, k + 1, Ts)
        # a short fit decides (the gain shows within a few iterations); a raised V is then
        # fitted to the end from where it stopped
        W, rms_w, note_w = _fit_order(k + 1, u, y, Ts, model, starts, rms_m, HIGHER_ORDER_EVALUATIONS)
        if W is model or not rms_w < rms_v:
            break
        gain = float(np.sqrt(rms_v ** 2 - rms_w ** 2)) / scale
        noise = ORDER_NOISE * np.sqrt(2.0 / y.size) * rms_w / scale
        if not ((gain > ORDER_GAIN and gain > noise) or failed):
            break
        W2, rms_w2, note_w2 = _fit_order(k + 1, u, y, Ts, model, [list(np.roots(W.a))], rms_m)
        if W2 is not model and rms_w2 < rms_w:
            W, rms_w, note_w = W2, rms_w2, note_w2
            gain = float(np.sqrt(rms_v ** 2 - rms_w ** 2)) / scale
        why = (f"it fits the record better than order {k} by {gain:.2%} of the record's output rms "
               f"(rms {rms_w:.4g} against {rms_v:.4g})" if not failed else
               f"order {k} failed the fit check (rms {rms_v:.4g} against {rms_ref:.4g})")
        V, rms_v, note, k = W, rms_w, note_w, k + 1
    if k > n + 1:
        note = f"V of order {k} (with {k - 1} zeros): {why}"
    problem = fit_problem(rms_v, rms_ref, scale, fitted, V is model)
    if problem and k > n + 1:
        problem = f"at order {k} too: {problem}"
    return ValidationModel(V, rms_v, rms_m, note, rms_ref, problem)


def _nested_starts(a, k: int) -> list:
    """V's poles (the roots of a) and k - deg(a) more real poles, from 0.3 times the slowest of
    them (each further one 5 times slower). (A second start from 3 times the fastest found the
    same gains on the probes' records, at about twice the cost of this one: it is left out.)"""
    p = list(np.roots(a))
    slow = min(abs(x) for x in p)
    return [p + [complex(-slow * 0.3 / 5.0 ** i) for i in range(k - len(p))]]


def _model_starts(roots, slow: float, extra: int) -> list:
    """M's poles times ``extra`` more real poles, from 2 and from 10 times M's slowest pole
    (each further one 5 times faster)."""
    return [list(roots) + [complex(-f * slow * 5.0 ** i) for i in range(extra)] for f in (2, 10)]


def _arx_starts(fitted, k: int, Ts: float) -> list:
    """The k slowest poles of the order-k equation-error model and of the best-simulating one
    of a higher order (those that have k usable poles)."""
    out = []
    for m in ([x for x in fitted if x.order == k]
              + sorted((x for x in fitted if x.order > k), key=lambda x: x.rms)[:1]):
        p0 = _slowest_poles(m.poles, k, Ts)
        if p0 is not None:
            out.append(p0)
    return out


def _fit_order(k: int, u, y, Ts: float, model: Model, starts, rms_m: float,
               evaluations: int | None = None):
    """(V, its rms, note) of the output-error fit of a V of order k with k - 1 zeros from the
    start points ``starts`` (lists of k poles), each within ``evaluations`` residuals (default
    :data:`MAX_EVALUATIONS`); V is M (with a note) when no V fits better."""
    evaluations = MAX_EVALUATIONS if evaluations is None else evaluations
    best = None
    for start in starts:
        quads, reals = _factors(start)
        nq = len(quads)
        theta0 = np.r_[np.ravel(quads), reals]
        resid, jac, seen = _fit_functions(nq, k - 1, u, y, Ts, evaluations)
        try:
            with np.errstate(all="ignore"):
                res = scipy.optimize.least_squares(resid, theta0, jac=jac, method="lm",
                                                   x_scale="jac", xtol=1e-10, ftol=1e-12,
                                                   max_nfev=evaluations)
            x, cost = res.x, res.cost
        except _Budget:               # the best point it reached, as max_nfev would end it
            x, cost = seen["x"], seen["cost"]
        except (ValueError, np.linalg.LinAlgError):
            continue
        if np.all(np.isfinite(x)) and (best is None or cost < best[0]):
            best = (cost, x, nq)
    if best is None:
        return model, rms_m, "no V could be fitted: V = M"
    _, x, nq = best
    a_v = _theta_denominator(x, nq)
    with np.errstate(all="ignore"):
        c = np.linalg.lstsq(_basis_outputs(a_v, k - 1, u, Ts), y, rcond=None)[0]
    V = Model(a_v, c[::-1].copy())
    p = np.roots(a_v)
    # the parametrisation keeps V's poles in the open left half-plane, unless a damping or a
    # real pole underflows to zero (a pole pair on the imaginary axis, a pole at 0): no V then
    if not (np.all(np.isfinite(p)) and np.all(p.real < -1e-9 * np.abs(p)) and np.all(np.isfinite(c))):
        return model, rms_m, f"the fitted V is not stable (poles {p}): V = M"
    # a pole whose time constant is a hundred times the record's length is not seen in the
    # record (a fit of the saturating reactor's record at order 3 put one at 2e-14 1/s, a
    # near-integrator with a near-cancelling zero): such a V predicts nothing the record supports
    if np.min(np.abs(p)) * u.size * Ts < 0.01:
        return model, rms_m, (f"the fitted V has a pole ({np.min(np.abs(p)):.3g} 1/s) far slower "
                              "than the record can show: V = M")
    # nor is a pole that decays within a sample (|p| Ts > FAST_POLE: e^{p Ts} < 2e-9): the fit
    # is indifferent to it, and the loop predictions of such a V (poles up to 1e96 rad/s were
    # fitted to a noisy record of a small step) are rounding noise
    if np.max(np.abs(p)) * Ts > FAST_POLE:
        return model, rms_m, (f"the fitted V has a pole ({np.max(np.abs(p)):.3g} 1/s) that decays "
                              "within a sample: V = M")
    # V's rms from its own open-loop output, as M's: the same yardstick for both
    with np.errstate(all="ignore"):
        rms_v = float(np.sqrt(np.mean((open_loop_output(V, u, Ts) - y) ** 2)))
    if not rms_v < rms_m:
        return model, rms_m, "no V fits the record better than M: V = M"
    return V, rms_v, ""


def fit_problem(rms_v: float, rms_ref: float, scale: float, arx, is_m: bool = False) -> str:
    """Why V (or M, ``is_m``) does not describe the record, or "" when it does: its rms output
    error exceeds the best equation-error model's ``rms_ref`` by more than :data:`FIT_GATE`
    times the record's output rms ``scale``. ``arx`` are the fitted equation-error models."""
    if not np.isfinite(rms_v):
        return "its output error on the record is not finite"
    if not np.isfinite(rms_ref) or not rms_v > rms_ref + FIT_GATE * scale:
        return ""
    order = min(arx, key=lambda m: m.rms).order
    who = "V (= M)" if is_m else "V"
    return (f"{who} fits the record worse than an equation-error model of order {order}: output "
            f"error rms {rms_v:.4g} against {rms_ref:.4g}, more than {FIT_GATE:.1%} of the "
            f"record's output rms {scale:.4g}")


@dataclass(frozen=True)
class ArxModel:
    """One equation-error model of a record (:func:`arx_models`).

    ``a``, ``b`` are its polynomials in z^-1 (a[0] = 1, b[0] = 0), ``poles`` the roots of a
    (in z), ``rms`` the rms error of its open-loop simulation from rest on the record's input
    (inf when a is not stable)."""
    order: int
    a: np.ndarray
    b: np.ndarray
    poles: np.ndarray
    rms: float


def arx_models(u, y, orders) -> list:
    """Least-squares equation-error (ARX) models of the record, one per order m in ``orders``:

        y_k + a_1 y_{k-1} + ... + a_m y_{k-m} = b_1 u_{k-1} + ... + b_m u_{k-m} + e_k,

    each simulated open loop from rest on u (:class:`ArxModel`). In closed loop with
    measurement noise their poles are biased, so they are used as start points of V's fit and
    as a yardstick of its fit, never as models of the plant. Orders without 4 m samples are
    left out."""
    u, y = np.asarray(u, float), np.asarray(y, float)
    N, out = y.size, []
    for m in orders:
        if N < 4 * m or m < 1:
            continue
        X = np.empty((N - m, 2 * m))
        for i in range(1, m + 1):
            X[:, i - 1] = -y[m - i:N - i]
            X[:, m + i - 1] = u[m - i:N - i]
        norm = np.sqrt(np.sum(X * X, axis=0))
        if not np.all(np.isfinite(norm)) or not np.all(norm > 0):
            continue
        with np.errstate(all="ignore"):
            theta = np.linalg.lstsq(X / norm, y[m:], rcond=None)[0] / norm
        a, b = np.r_[1.0, theta[:m]], np.r_[0.0, theta[m:]]
        z = np.roots(a)
        rms = float("inf")
        if np.all(np.isfinite(a)) and np.all(np.isfinite(b)) and np.all(np.abs(z) < 1.0):
            with np.errstate(all="ignore"):
                e = lti.lfilter(b, a, u) - y
            r = float(np.sqrt(np.mean(e * e)))
            rms = r if np.isfinite(r) else rms
        out.append(ArxModel(m, a, b, z, rms))
    return out


def _slowest_poles(z, k: int, Ts: float):
    """The k slowest continuous poles s = ln(z) / Ts of the discrete poles z (conjugate pairs
    kept together: a pair that does not fit in the last slot is replaced by one real pole of
    its magnitude), or None when fewer than k are usable (inside the unit circle, not on the
    negative real axis, where z has no real-coefficient logarithm)."""
    z = np.asarray(z, complex)
    ok = (np.abs(z) > 1e-12) & (np.abs(z) < 1.0) & ~((np.abs(z.imag) <= 1e-12 * np.abs(z)) & (z.real < 0))
    s = np.log(z[ok]) / Ts
    s = s[s.imag >= -1e-12 * np.abs(s)]              # one of each pair (Im >= 0) and the reals
    s = s[np.argsort(np.abs(s), kind="stable")]
    out = []
    for p in s:
        left = k - len(out)
        if left <= 0:
            break
        if abs(p.imag) <= 1e-12 * abs(p):
            out.append(complex(p.real))
        elif left >= 2:
            out += [p, np.conj(p)]
        else:
            out.append(complex(-abs(p)))
    return out if len(out) == k else None


def _basis_outputs(a, n: int, u, Ts: float) -> np.ndarray:
    """Columns j = 0..n: the output of s^j / a(s) driven from rest by the staircase u, ZOH-exact
    (V's output is their combination with its numerator coefficients c_j). With well separated
    poles one partial-fraction expansion serves every column (as in :func:`open_loop_output`)."""
    p = _simple_poles(a)
    if p is None:
        return np.column_stack([open_loop_output(Model(a, np.r_[1.0, np.zeros(j)]), u, Ts)
                                for j in range(n + 1)])
    z = np.exp(p * Ts)
    den = _poly(z).real
    Q = np.array([_poly(np.concatenate((z[:i], z[i + 1:]))) for i in range(z.size)])  # (n+1, n+1)
    w = (z - 1.0) / (p * np.polyval(np.polyder(a), p))                  # ZOH step residues
    B = np.empty((np.shape(u)[0], n + 1))
    num = np.zeros(n + 2)
    for j in range(n + 1):
        num[1:] = ((w * p ** j) @ Q).real
        B[:, j] = lti.lfilter(num, den, u)
    return B


# -- the fit: variable-projection residual and its analytic Jacobian ---------------------------
#
# For the pole parameters theta (nq quadratic factors (log w, log zeta), then the real factor
# (log p), if any) V's output is B(theta) c, B's columns the outputs of s^j / a(s) (j = 0..n)
# and c the numerator. Variable projection fits theta alone: c = B^+ y for every theta, and the
# residual is r = B c - y = -P_perp y. With simple poles p_i (a'(p_i) = d_i) the columns are
# sums of modal signals, B_j = sum_i p_i^j g_i / d_i x_i, with x_i = u / (z - e^{p_i Ts}) (one
# first-order filter per pole, one per conjugate pair) and g_i = (e^{p_i Ts} - 1) / p_i, the
# ZOH-exact discretisation of 1 / (s - p_i). Their derivatives are ZOH outputs of
# -s^j a_k(s) / a(s)^2 (a_k = da/dtheta_k): double poles, whose ZOH discretisation is d/dp of
# g(p) / (z - e^{p Ts}), a combination of x_i and x2_i = u / (z - e^{p_i Ts})^2. The Jacobian is
# the exact (Golub-Pereyra) one, dr/dtheta_k = P_perp dB_k c + (B^+)^T dB_k^T P_perp y.
# Poles that are not well separated (or a basis near rank deficiency) use the general path
# instead: _basis_outputs and numpy's lstsq, and a central-difference Jacobian.

_EPS = np.finfo(float).eps


def _theta_denominator(theta, nq: int) -> np.ndarray:
    """a(s) of V for the pole parameters theta (nq quadratic factors, then the real factor)."""
    return _denominator(np.reshape(theta[:2 * nq], (nq, 2)), theta[2 * nq:])


def _modes(theta, nq: int):
    """V's poles for theta, one of each conjugate pair (Im > 0, weight 2) and the real ones
    (weight 1): (p, weight, d = a'(p), sigma = a''(p) / (2 a'(p))), the products and sums over
    all n + 1 poles; None when they are not finite, nonzero and well separated
    (:func:`_separated`, as :func:`_simple_poles`)."""
    ps, wt = [], []
    for k in range(nq):
        w, zeta = np.exp(theta[2 * k]), np.exp(theta[2 * k + 1])
        if zeta < 1.0:
            ps.append(complex(-zeta * w, w * np.sqrt(1.0 - zeta * zeta)))
            wt.append(2.0)
        else:
            r1 = -w * (zeta + np.sqrt(zeta * zeta - 1.0))
            ps += [complex(r1), complex(w * w / r1)]
            wt += [1.0, 1.0]
    for lp in theta[2 * nq:]:
        ps.append(complex(-np.exp(lp)))
        wt.append(1.0)
    p, wt = np.array(ps), np.array(wt)
    full = np.r_[p, np.conj(p[wt == 2.0])]
    if not (np.all(np.isfinite(full)) and _separated(full)):
        return None
    D = p[:, None] - full[None, :]
    own = np.arange(p.size)
    D[own, own] = 1.0
    inv = 1.0 / D
    inv[own, own] = 0.0
    return p, wt, np.prod(D, axis=1), np.sum(inv, axis=1)


def _orthonormal_rows(Bt):
    """Q^T and R of B = Q R for the rows Bt = B^T (classical Gram-Schmidt, twice: as accurate
    as Householder for these few columns); None when B is near rank deficiency (within a factor
    10 of where numpy's lstsq, rcond = eps max(N, n + 1), would cut a singular value)."""
    k, N = Bt.shape
    Qt = np.empty_like(Bt)
    R = np.zeros((k, k))
    for j in range(k):
        v = Bt[j].copy()
        if j:
            for _ in range(2):
                h = Qt[:j] @ v
                v -= h @ Qt[:j]
                R[:j, j] += h
        R[j, j] = np.sqrt(v @ v)
        Qt[j] = v / R[j, j]
    # B's singular values are R's; the cheap bound first (sigma_min >= prod |R_jj| /
    # ||R||_F^(k-1), sigma_max <= ||R||_F), R's singular values when it fails
    cut = 10.0 * _EPS * max(N, k)
    if np.prod(np.abs(np.diag(R))) > cut * np.sqrt(np.sum(R * R)) ** k:
        return Qt, R
    if not np.all(np.isfinite(R)):
        return None
    sv = np.linalg.svd(R, compute_uv=False)
    return (Qt, R) if sv[-1] > cut * sv[0] else None


def _vp_state(theta, nq: int, n: int, u, uc, y, Ts: float):
    """The variable-projection residual r = B c - y at theta and what its Jacobian reuses."""
    modes = _modes(theta, nq)
    if modes is not None:
        p, wt, d, sig = modes
        z = np.exp(p * Ts)
        X = np.empty((p.size, u.size), complex)
        for i in range(p.size):
            if p[i].imag == 0.0:
                X[i] = lti.lfilter(np.array([0.0, 1.0]), np.array([1.0, -z[i].real]), u)
            else:
                X[i] = lti.lfilter(np.array([0.0, 1.0 + 0j]), np.array([1.0, -z[i]]), uc)
        g = (z - 1.0) / p
        P = p[:, None] ** np.arange(n + 1)
        Bt = ((wt * g / d)[:, None] * P).T @ X
        Bt = np.ascontiguousarray(Bt.real)
        qr = _orthonormal_rows(Bt) if np.all(np.isfinite(Bt)) else None
        if qr is not None:
            Qt, R = qr
            h = Qt @ y
            e = y - h @ Qt
            return -e, (p, wt, d, sig, z, g, P, X, Qt, R, h, e)
    B = _basis_outputs(_theta_denominator(theta, nq), n, u, Ts)
    c = np.linalg.lstsq(B, y, rcond=None)[0]
    return B @ c - y, None


def _denominator_slopes(theta, nq: int, p):
    """a_k(p_i) and a_k'(p_i) for a_k = da/dtheta_k, at the poles p (shape (p.size, K))."""
    factors, slopes = [], []
    for k in range(nq):
        w, zeta = np.exp(theta[2 * k]), np.exp(theta[2 * k + 1])
        factors.append(np.array([1.0, 2 * zeta * w, w * w]))
        slopes.append([np.array([2 * zeta * w, 2 * w * w]), np.array([2 * zeta * w, 0.0])])
    for lp in theta[2 * nq:]:
        factors.append(np.array([1.0, np.exp(lp)]))
        slopes.append([np.array([np.exp(lp)])])
    A, Ad = [], []
    for f, dfs in enumerate(slopes):
        rest = np.array([1.0])
        for g, q in enumerate(factors):
            if g != f:
                rest = np.convolve(rest, q)
        for dq in dfs:
            ak = np.convolve(dq, rest)
            A.append(np.polyval(ak, p))
            Ad.append(np.polyval(np.polyder(ak), p) if ak.size > 1 else np.zeros_like(p))
    return np.array(A).T, np.array(Ad).T


def _vp_jacobian(theta, nq: int, n: int, Ts: float, st) -> np.ndarray:
    """dr/dtheta (N, K) at theta from its _vp_state parts (the exact Golub-Pereyra form)."""
    p, wt, d, sig, z, g, P, X, Qt, R, h, e = st
    X2 = np.empty_like(X)
    for i in range(p.size):
        if p[i].imag == 0.0:
            X2[i] = lti.lfilter(np.array([0.0, 1.0]), np.array([1.0, -z[i].real]), X[i].real)
        else:
            X2[i] = lti.lfilter(np.array([0.0, 1.0 + 0j]), np.array([1.0, -z[i]]), X[i])
    gd = (Ts * z * p - (z - 1.0)) / (p * p)             # dg/dp
    hz = g * Ts * z                                      # ZOH of 1/(s-p)^2 = gd x + hz x2
    A, Ad = _denominator_slopes(theta, nq, p)
    j = np.arange(n + 1)
    Pd = j * p[:, None] ** np.maximum(j - 1, 0)          # d p^j / dp
    dd = (d * d)[:, None, None]
    # -s^j a_k / a^2 = sum_i alpha / (s - p_i)^2 + beta / (s - p_i), indices (i, j, k)
    alpha = -P[:, :, None] * A[:, None, :] / dd
    beta = -(Pd[:, :, None] * A[:, None, :]
             + P[:, :, None] * (Ad - 2.0 * sig[:, None] * A)[:, None, :]) / dd
    k1 = wt[:, None, None] * (beta * g[:, None, None] + alpha * gd[:, None, None])
    k2 = wt[:, None, None] * alpha * hz[:, None, None]
    c = np.linalg.solve(R, h)
    T = (np.einsum("ijk,j->ki", k1, c) @ X + np.einsum("ijk,j->ki", k2, c) @ X2).real
    G = (np.einsum("ijk,i->jk", k1, X @ e) + np.einsum("ijk,i->jk", k2, X2 @ e)).real
    Jt = T - (T @ Qt.T) @ Qt + np.linalg.solve(R.T, G).T @ Qt
    return Jt.T


class _Budget(Exception):
    """The fit used up its residual evaluations (those of the difference Jacobians included)."""


# residual evaluations of one start, difference Jacobians included (the budget of the fit with
# scipy's difference Jacobian, which counts them against max_nfev)
MAX_EVALUATIONS = 400


def _fit_functions(nq: int, n: int, u, y, Ts: float, evaluations: int | None = None):
    """(residual, Jacobian, best) of the output-error fit of V over its pole parameters theta,
    for scipy.optimize.least_squares; the Jacobian reuses the residual's work at the same theta.
    ``best`` holds the best point evaluated ("x", "cost"); the general path's difference
    Jacobian raises :class:`_Budget` once the start has used :data:`MAX_EVALUATIONS`."""
    uc = u.astype(complex)
    last, best, count = {}, {}, [0]

    def evaluate(theta):
        count[0] += 1
        out = _vp_state(theta, nq, n, u, uc, y, Ts)
        cost = 0.5 * float(out[0] @ out[0])
        if np.isfinite(cost) and (not best or cost < best["cost"]):
            best.update(x=theta.copy(), cost=cost)
        return out

    def state(theta):
        key = theta.tobytes()
        if last.get("key") != key:
            last.clear()
            last["key"], last["state"] = key, evaluate(theta)
        return last["state"]

    def resid(theta):
        return state(theta)[0].copy()

    def jac(theta):
        r, st = state(theta)
        if st is not None:
            return _vp_jacobian(theta, nq, n, Ts, st)
        # the general path (rare): central differences; its residual carries the rounding of
        # one filter of order n + 1 per column, so the step is eps^(1/3), not eps^(1/2)
        if count[0] + 2 * theta.size > (MAX_EVALUATIONS if evaluations is None else evaluations):
            raise _Budget
        J = np.empty((r.size, theta.size))
        for k in range(theta.size):
            step = _EPS ** (1 / 3) * max(1.0, abs(theta[k]))
            hi, lo = theta.copy(), theta.copy()
            hi[k] += step
            lo[k] -= step
            J[:, k] = (evaluate(hi)[0] - evaluate(lo)[0]) / (hi[k] - lo[k])
        return J
    return resid, jac, best
