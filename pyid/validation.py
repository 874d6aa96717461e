"""The validation model: what the last record says the identified model misses (docs/method.md 7).

The identified model M = b/a keeps the nominal model's order n (first order for the CSTR), and
the modified dual-YK scheme fits it to the closed loop it was identified in. A faster controller
excites the plant where M is least accurate. The redesign rule (:mod:`pyid.redesign`, rule
``model_aware``) therefore checks each candidate controller against a second model of the same
record, one that can show the error of M: a model V of order n + 1 with n zeros,

    V(s) = (c_n s^n + ... + c_0) / prod_j (s^2 + 2 zeta_j w_j s + w_j^2) [ (s + p) ]      (22b)

with w_j, zeta_j, p > 0, so V is stable by construction, and with free numerator coefficients,
so right-half-plane zeros are allowed. It is fitted to the record by output error: the
open-loop simulation of V, driven by the applied input u from rest and ZOH-exact, is fitted
to the measured output y. In closed loop the direct output-error fit is consistent when the
noise is white measurement noise, because then its noise structure (H = 1) is the true one. It
starts from M times an extra pole at 2 and at 10 times M's slowest pole, and keeps the better fit.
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

__all__ = ["ValidationModel", "validation_model", "open_loop_output"]


@dataclass(frozen=True)
class ValidationModel:
    """V of eq. (22b), fitted to one record.

    Parameters
    ----------
    model : Model
        V in deviation variables (order n + 1 with n zeros), or M itself when no V of that
        form fits the record better (see ``note``).
    rms, rms_design : float
        The rms open-loop output error of V and of M on the record [output units].
    note : str
        Empty, or why V is M.
    """
    model: Model
    rms: float
    rms_design: float
    note: str = ""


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
    if not p.size or not np.all(p != 0):
        return None
    gaps = np.abs(p[:, None] - p[None, :])
    np.fill_diagonal(gaps, np.inf)
    return p if np.min(gaps) > 1e-3 * np.max(np.abs(p)) else None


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
        V and its fit; V = M (with a ``note``) when no V fits the record better than M.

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

    best = None
    for extra in (2 * slow, 10 * slow):
        quads, reals = _factors(list(roots) + [complex(-extra)])
        nq = len(quads)
        theta0 = np.r_[np.ravel(quads), reals]

        def denominator(theta, nq=nq):
            return _denominator(theta[:2 * nq].reshape(nq, 2), theta[2 * nq:])

        def resid(theta, denominator=denominator, last={}):
            # variable projection: for these poles the numerator is linear in the output, so it
            # is solved exactly (least squares); the optimiser moves the poles only. The
            # optimiser asks again for points it has had (its start; its last Jacobian, once
            # more for the result): the last eight are kept.
            key = theta.tobytes()
            if key not in last:
                B = _basis_outputs(denominator(theta), n, u, Ts)
                c = np.linalg.lstsq(B, y, rcond=None)[0]
                if len(last) == 8:
                    del last[next(iter(last))]
                last[key] = B @ c - y
            return last[key].copy()
        try:
            with np.errstate(all="ignore"):
                res = scipy.optimize.least_squares(resid, theta0, method="lm", x_scale="jac",
                                                   xtol=1e-10, ftol=1e-12, max_nfev=400)
        except (ValueError, np.linalg.LinAlgError):
            continue
        if np.all(np.isfinite(res.x)) and (best is None or res.cost < best[0].cost):
            best = (res, denominator)
    if best is not None:
        res, denominator = best
        a_v = denominator(res.x)
        c = np.linalg.lstsq(_basis_outputs(a_v, n, u, Ts), y, rcond=None)[0]
        best = (res, Model(a_v, c[::-1].copy()))
    if best is None:
        return ValidationModel(model, rms_m, rms_m, "no V could be fitted: V = M")
    res, V = best
    rms_v = float(np.sqrt(2.0 * res.cost / y.size))
    if not rms_v < rms_m:
        return ValidationModel(model, rms_m, rms_m, "no V fits the record better than M: V = M")
    return ValidationModel(V, rms_v, rms_m)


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
