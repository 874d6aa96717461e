"""The validation model's fit (pyid.validation) against the formulation it replaced.

The reference below is the fit as it was written before its hot path was made cheaper
(np.roots, np.poly, np.delete, poly.mul, one np.r_ and column_stack per basis): the helpers that
replaced those calls must give the same floats, and so the same V.
"""
import numpy as np
import pytest
import scipy.optimize

from pyid import poly
from pyid import validation as val
from pyid.controller import discretise
from pyid.design import lq_design
from pyid.model_loop import simulate_loop
from pyid.validation import open_loop_output, validation_model
from pyid.yk import Model


# -- the reference: the previous implementation, compactly ---------------------------------------
def _ref_simple_poles(a):
    p = np.roots(a)
    gaps = np.where(np.eye(p.size, dtype=bool), np.inf, np.abs(p[:, None] - p[None, :]))
    return p if p.size and np.all(p != 0) and np.min(gaps) > 1e-3 * np.max(np.abs(p)) else None


def _ref_denominator(quads, reals):
    a = np.array([1.0])
    for lw, lz in quads:
        w, z = np.exp(lw), np.exp(lz)
        a = poly.mul(a, [1.0, 2 * z * w, w * w])
    for lp in reals:
        a = poly.mul(a, [1.0, np.exp(lp)])
    return a


def _ref_basis(a, n, u, Ts):
    p = _ref_simple_poles(a)
    if p is None:
        return np.column_stack([open_loop_output(Model(a, np.r_[1.0, np.zeros(j)]), u, Ts)
                                for j in range(n + 1)])
    z = np.exp(p * Ts)
    den = np.poly(z).real
    Q = np.array([np.poly(np.delete(z, i)) for i in range(z.size)])
    w = (z - 1.0) / (p * np.polyval(np.polyder(a), p))
    return np.column_stack([val.lti.lfilter(np.r_[0.0, ((w * p ** j) @ Q).real], den, u)
                            for j in range(n + 1)])


def _ref_validation_model(u, y, Ts, model):
    u, y = np.asarray(u, float), np.asarray(y, float)
    n = poly.degree(model.a)
    rms_m = float(np.sqrt(np.mean((open_loop_output(model, u, Ts) - y) ** 2)))
    roots = np.roots(model.a)
    slow = float(np.min(np.abs(roots)))
    best = None
    for extra in (2 * slow, 10 * slow):
        quads, reals = val._factors(list(roots) + [complex(-extra)])
        nq = len(quads)

        def den(theta, nq=nq):
            return _ref_denominator(theta[:2 * nq].reshape(nq, 2), theta[2 * nq:])

        def resid(theta, den=den):
            B = _ref_basis(den(theta), n, u, Ts)
            return B @ np.linalg.lstsq(B, y, rcond=None)[0] - y
        with np.errstate(all="ignore"):
            res = scipy.optimize.least_squares(resid, np.r_[np.ravel(quads), reals], method="lm",
                                               x_scale="jac", xtol=1e-10, ftol=1e-12, max_nfev=400)
        if best is None or res.cost < best[0].cost:
            best = (res, den)
    res, den = best
    a_v = den(res.x)
    c = np.linalg.lstsq(_ref_basis(a_v, n, u, Ts), y, rcond=None)[0]
    return Model(a_v, c[::-1].copy()), float(np.sqrt(2.0 * res.cost / y.size)), rms_m


def _record(seed, order, sigma):
    """A 3000-sample closed-loop record of a random first- or second-order plant, and a random
    first-order M (the model the loop's controller was designed from)."""
    rng = np.random.default_rng(seed)
    if order == 1:
        true = Model.of([rng.uniform(100, 600), 1.0], [rng.uniform(-5, -1)])
    else:
        t1, t2, tz, K = rng.uniform(80, 400), rng.uniform(80, 400), rng.uniform(-100, 200), -3.0
        true = Model.of(np.polymul([t1, 1.0], [t2, 1.0]), [K * tz, K])
    M = Model.of([rng.uniform(150, 600), 1.0], [rng.uniform(-5, -1)])
    ctrl = lq_design(M.a, M.b, 1.0, 10 ** rng.uniform(4.5, 6), -0.005)
    r = np.where(np.arange(3000) >= 100, 3.0, 0.0) + np.where(np.arange(3000) >= 1800, -2.0, 0.0)
    rec = simulate_loop(true.a, true.b, discretise(ctrl, 1.0), r, 1.0,
                        rng.normal(0, 1, 3000) * sigma)
    return rec.u, rec.y_meas, M


RECORDS = [(1, 2, 0.02), (2, 1, 0.1), (3, 2, 0.0), (4, 1, 0.0), (5, 2, 0.1)]


# -- the helpers: the same floats as the numpy calls they replace --------------------------------
def test_roots_poly_denominator_and_basis_are_the_previous_floats():
    rng = np.random.default_rng(5)
    u = rng.normal(size=500)
    for _ in range(300):
        deg = int(rng.integers(1, 5))
        a = np.r_[1.0, rng.normal(size=deg) * 10.0 ** rng.uniform(-4, 1, deg)]
        assert np.array_equal(val._roots(a), np.roots(a))
        z = np.exp(np.roots(a))
        assert np.array_equal(val._poly(z), np.poly(z)) and val._poly(z).dtype == np.poly(z).dtype
        stable = np.poly(-np.abs(np.roots(a)))
        assert np.array_equal(val._basis_outputs(stable, deg - 1, u, 1.0),
                              _ref_basis(stable, deg - 1, u, 1.0))
        quads, reals = rng.normal(size=(deg // 2, 2)) - [5.0, 0.0], rng.normal(size=deg % 2) - 5
        assert np.array_equal(val._denominator(quads, reals), _ref_denominator(quads, reals))
    assert np.array_equal(val._roots([1.0, 3.0, 0.0]), np.roots([1.0, 3.0, 0.0]))   # a root at 0


@pytest.mark.parametrize("seed, order, sigma", RECORDS)
def test_validation_model_is_the_previous_fit(seed, order, sigma):
    u, y, M = _record(seed, order, sigma)
    v = validation_model(u, y, 1.0, M)
    V, rms, rms_m = _ref_validation_model(u, y, 1.0, M)
    assert v.note == ""
    assert np.array_equal(v.model.a, V.a) and np.array_equal(v.model.b, V.b)
    assert (v.rms, v.rms_design) == (rms, rms_m)
