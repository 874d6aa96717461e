"""The validation model's fit (pyid.validation) against the formulation it replaced.

The reference below is the fit as it was first written: np.roots, np.poly, np.delete and
poly.mul per basis, numpy's lstsq per residual and a forward-difference Jacobian. The helpers
that replaced those calls give the same floats. The fit itself now uses the modal basis and the
analytic variable-projection Jacobian: its residual is the reference's to rounding, its
Jacobian the residual's derivative, and its V the reference's optimum, reached more closely
(the reference's finite-difference Jacobian stops up to ~1e-4 short of it on these records).
"""
import numpy as np
import pytest
import scipy.optimize

from pyid import poly
from pyid import validation as val
from pyid.controller import discretise
from pyid.design import lq_design
from pyid.model_loop import plant_ss, simulate_loop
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
    if order == "pair":                  # the paper's near-double pair (docs/method.md 7), M as C_1's
        a = np.poly([-0.0048 + 0.0009j, -0.0048 - 0.0009j]).real
        true = Model.of(a, np.array([1.0, 0.011]) * -3.6 * 0.0048 ** 2 / 0.011 * (1 + 0.1 * seed))
        M = Model.of([250.0, 1.0], [-3.6])
        ctrl = lq_design(M.a, M.b, 1.0, 1e6, -0.005)
        rec = simulate_loop(true.a, true.b, discretise(ctrl, 1.0),
                            np.where(np.arange(3000) >= 100, 3.0, 0.0), 1.0,
                            np.random.default_rng(seed).normal(0, sigma, 3000))
        return rec.u, rec.y_meas, M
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


RECORDS = [(1, 2, 0.02), (2, 1, 0.1), (3, 2, 0.0), (4, 1, 0.0), (5, 2, 0.1), (0, "pair", 0.02),
           (1, "pair", 0.02)]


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


THETAS = [(1, [np.log(0.004), np.log(0.8)]),                     # a complex pair
          (1, [np.log(0.004), np.log(1.3)]),                     # two real poles
          (1, [np.log(0.01), np.log(0.3), np.log(0.02)]),        # a pair and a real pole
          (2, [np.log(0.004), np.log(1.5), np.log(0.01), np.log(0.7)]),
          (1, [np.log(0.004), 1e-9])]                            # near-double: general path


def _reference_residual(theta, nq, n, u, y, exact=False):
    """The reference's residual; ``exact``: its basis by the discretised state space instead (the
    reference's one filter of order n + 1 per column loses digits as n grows, ~1e-7 at n = 3)."""
    a = _ref_denominator(np.reshape(theta[:2 * nq], (nq, 2)), theta[2 * nq:])
    if exact:
        B = np.empty((u.size, n + 1))
        for j in range(n + 1):
            Phi, Gam, C, D = plant_ss(a, np.r_[1.0, np.zeros(j)], 1.0)
            x = np.zeros(Phi.shape[0])
            for t in range(u.size):
                B[t, j] = C @ x + D * u[t]
                x = Phi @ x + Gam * u[t]
    else:
        B = _ref_basis(a, n, u, 1.0)
    return B @ np.linalg.lstsq(B, y, rcond=None)[0] - y


@pytest.mark.parametrize("nq, theta", THETAS)
def test_residual_is_the_reference_and_the_jacobian_its_derivative(nq, theta):
    u, y, _ = _record(1, 2, 0.02)
    theta = np.array(theta)
    n = theta.size - 1
    resid, jac, _ = val._fit_functions(nq, n, u, y, 1.0)
    r_ref, r_exact = _reference_residual(theta, nq, n, u, y), _reference_residual(theta, nq, n, u, y, True)
    assert np.max(np.abs(resid(theta) - r_exact)) <= 1e-10 * np.max(np.abs(r_exact))
    assert np.max(np.abs(resid(theta) - r_ref)) <= (1e-8 if n < 3 else 1e-5) * np.max(np.abs(r_ref))
    J, Jc = jac(theta), np.empty((u.size, theta.size))
    for k in range(theta.size):
        h = np.zeros(theta.size)
        h[k] = 1e-6
        Jc[:, k] = (resid(theta + h) - resid(theta - h)) / 2e-6
    general = val._vp_state(theta, nq, n, u, u.astype(complex), y, 1.0)[1] is None
    assert general == (theta[1] == 1e-9)
    # analytic; on the general path central differences of a residual rounded to ~1e-11
    assert np.max(np.abs(J - Jc)) <= (1e-4 if general else 1e-6) * np.max(np.abs(Jc))


def _theta(model):
    quads, reals = val._factors(list(np.roots(model.a)))
    return np.r_[np.ravel(quads), reals], len(quads)


def _polished(u, y, V):
    """The optimum of the fit near V, to the last digits (tolerances at their floor)."""
    theta, nq = _theta(V)
    resid, jac, _ = val._fit_functions(nq, V.a.size - 2, u, y, 1.0)
    res = scipy.optimize.least_squares(resid, theta, jac=jac, method="lm", x_scale="jac",
                                       xtol=1e-15, ftol=1e-15, gtol=1e-15)
    return val._theta_denominator(res.x, nq), res.cost


@pytest.mark.parametrize("seed, order, sigma", RECORDS)
def test_validation_model_is_the_reference_fit_at_its_optimum(seed, order, sigma):
    u, y, M = _record(seed, order, sigma)
    v = validation_model(u, y, 1.0, M)
    V, rms, rms_m = _ref_validation_model(u, y, 1.0, M)
    assert v.note == "" and v.rms_design == rms_m
    # V's rms is that of its own open-loop output (as M's): its simulation's rounding, about
    # 1e-12 of the output, is the floor on the noise-free records
    floor = 1e-11 * np.sqrt(np.mean(y ** 2))
    assert v.rms <= rms * (1 + 1e-9) + floor         # a fit at least as good as the reference's
    a_opt, cost = _polished(u, y, v.model)
    assert v.rms == pytest.approx(np.sqrt(2 * cost / y.size), rel=1e-9, abs=floor)
    if order != 1:                                   # identifiable: one optimum, V is at it
        # (on the "pair" records the reference's V is 1.8e-6 and 2.5e-6 away from it)
        assert np.max(np.abs(v.model.a - a_opt) / a_opt) <= 1e-7
        assert np.max(np.abs(v.model.a - V.a) / V.a) <= 1e-3
        assert np.max(np.abs(v.model.b - V.b) / np.abs(V.b)) <= 1e-3


# -- what the fit returns is checked, not assumed (found by a probe) ------------------------------
@pytest.mark.parametrize("seed, order, sigma", [(1, 1, 0.02), (2, 2, 0.02), (3, "pair", 0.05)])
def test_the_reported_rms_is_that_of_the_returned_V(seed, order, sigma):
    """V's rms is measured on V's own open-loop output, as M's is: the fit's internal residual
    once reported a V better than M whose output was worse."""
    u, y, M = _record(seed, order, sigma)
    v = validation_model(u, y, 1.0, M)
    assert v.rms == float(np.sqrt(np.mean((open_loop_output(v.model, u, 1.0) - y) ** 2)))
    assert v.rms_design == float(np.sqrt(np.mean((open_loop_output(M, u, 1.0) - y) ** 2)))
    assert v.rms < v.rms_design or v.model is M


def test_a_fitted_V_with_a_pole_at_zero_is_refused(monkeypatch):
    """A damping or a real pole can underflow to zero (exp of a very negative parameter): V is
    then not stable and is refused, not used for the candidates' stability checks."""
    u, y, M = _record(1, 1, 0.02)
    real = val._theta_denominator
    monkeypatch.setattr(val, "_theta_denominator",
                        lambda theta, nq: np.r_[real(theta, nq)[:-1], 0.0])
    v = validation_model(u, y, 1.0, M)
    assert v.model is M and v.note.startswith("the fitted V is not stable")


def test_the_general_paths_difference_jacobian_keeps_to_the_evaluation_budget(monkeypatch):
    """Poles that are not well separated take the general path, whose difference Jacobian
    costs 2 K residuals: a start ends at its best point once MAX_EVALUATIONS are used (an
    unbounded fit once took 2 s on such a record)."""
    u, y, M = _record(2, 2, 0.02)
    monkeypatch.setattr(val, "_modes", lambda theta, nq: None)      # every point: general path
    monkeypatch.setattr(val, "MAX_EVALUATIONS", 40)
    monkeypatch.setattr(val, "HIGHER_ORDER_EVALUATIONS", 40)
    calls, starts = [], []
    real, real_fit = val._vp_state, val._fit_functions
    monkeypatch.setattr(val, "_vp_state", lambda *a: (calls.append(1), real(*a))[1])
    monkeypatch.setattr(val, "_fit_functions", lambda *a: (starts.append(1), real_fit(*a))[1])
    v = validation_model(u, y, 1.0, M)
    assert len(starts) >= 2 and len(calls) <= len(starts) * 40      # every start within budget
    assert v.rms <= v.rms_design


# -- start points and the fit check (found by a probe: a lightly damped plant) --------------------
def _resonant_record(third=False, sigma=0.0, lags=None):
    """C_1's record of the plant 0.0008/(s^2 + 0.004 s + 0.0004) (damping 0.1; ``third``: times
    1/(50 s + 1)), the controller designed from the first-order nominal 0.1/(s + 0.05); and M,
    the first-order model the YK scheme identified on the probe's record."""
    a = np.array([1.0, 0.004, 0.0004])
    true = Model.of(np.polymul(a, [50.0, 1.0]), [0.0008]) if third else Model.of(a, [0.0008])
    if lags:                  # the probe's fourth-order plant: another resonance, two lags
        a = np.array([1.0, 0.009, 0.0009])
        true = Model.of(np.polymul(np.polymul(a, [lags[0], 1.0]), [lags[1], 1.0]), [0.0018])
    nom = Model.of([1.0, 0.05], [0.1])
    ctrl = lq_design(nom.a, nom.b, 1.0, 1e5, -0.01)
    r = np.where(np.arange(3000) >= 100, 1.0, 0.0)
    rec = simulate_loop(true.a, true.b, discretise(ctrl, 1.0), r, 1.0,
                        np.random.default_rng(3).normal(0, sigma, 3000))
    return rec.u, rec.y_meas, Model.of([1.0, 0.09769483262], [0.1956598904]), true


def _same_poles(a, b, rel):
    pa, pb = np.sort_complex(np.roots(a)), np.sort_complex(np.roots(b))
    return pa.size == pb.size and np.max(np.abs(pa - pb) / np.abs(pb)) <= rel


def test_a_lightly_damped_plant_is_found_from_the_equation_error_start():
    """From M times an extra real pole the fit lands on a resonance near 1.5 rad/s with a
    right-half-plane zero (rms 0.057 against M's 0.059 on the probe's record) and approved a C_2
    that overshot by 561 %; the ARX start of order 2 gives the plant itself."""
    u, y, M, true = _resonant_record()
    v = validation_model(u, y, 1.0, M)
    assert v.trusted and v.note == "" and v.model.a.size == 3
    assert _same_poles(v.model.a, true.a, 1e-6)
    assert np.allclose(v.model.b, [0.0, 0.0008], rtol=1e-6, atol=1e-12)
    assert v.rms <= 1e-8 and v.rms_reference <= 1e-8


def test_without_the_equation_error_starts_the_fit_check_says_v_is_wrong(monkeypatch):
    """The same record with only M's start points (the fit as it was): V is the wrong resonance,
    and the fit check says so (the ARX models of the record simulate it almost exactly)."""
    u, y, M, true = _resonant_record()
    monkeypatch.setattr(val, "_slowest_poles", lambda z, k, Ts: None)
    monkeypatch.setattr(val, "MAX_EXTRA_ORDER", 0)
    v = validation_model(u, y, 1.0, M)
    assert not _same_poles(v.model.a, true.a, 0.1)
    assert not v.trusted and v.rms > 0.04 and v.rms_reference < 1e-6
    assert v.problem.startswith("V fits the record worse than an equation-error model of order")
    assert f"more than {val.FIT_GATE:.1%} of the record's output rms" in v.problem


def test_a_third_order_plant_gets_a_v_of_order_three():
    """V of order n + 1 = 2 cannot describe a third-order plant (rms 1.2 % of the record; it
    approved designs predicted at <= 0.5 % that overshot by 2.2-2.9 %): it fails the fit check
    and V of order 3 with 2 zeros is fitted, which is the plant."""
    u, y, M, true = _resonant_record(third=True)
    v = validation_model(u, y, 1.0, M)
    assert v.trusted and v.model.a.size == 4 and v.note.startswith("V of order 3 (with 2 zeros): ")
    assert _same_poles(v.model.a, true.a, 1e-5)
    # with V's order held at 2, the check fails
    lone = val.MAX_EXTRA_ORDER
    try:
        val.MAX_EXTRA_ORDER = 0
        v2 = validation_model(u, y, 1.0, M)
    finally:
        val.MAX_EXTRA_ORDER = lone
    assert v2.model.a.size == 3 and not v2.trusted
    assert v2.rms > val.FIT_GATE * np.sqrt(np.mean(y ** 2)) + v2.rms_reference


def test_when_no_order_passes_the_best_v_is_returned_with_the_problem(monkeypatch):
    u, y, M, _ = _resonant_record(third=True)
    monkeypatch.setattr(val, "MAX_EXTRA_ORDER", 1)
    monkeypatch.setattr(val, "FIT_GATE", -1.0)            # nothing can pass
    v = validation_model(u, y, 1.0, M)
    assert not v.trusted and v.problem.startswith("at order 3 too: ")
    assert v.model.a.size == 4                            # the better of the two fits


def test_noise_keeps_v_trusted_and_near_the_plant():
    """With measurement noise sigma 0.02 (2 % of the step) the ARX models are biased and V is
    the better fit: the check passes, and V is near the plant."""
    u, y, M, true = _resonant_record(sigma=0.02)
    v = validation_model(u, y, 1.0, M)
    assert v.trusted and v.rms <= v.rms_reference
    assert v.rms == pytest.approx(0.02, rel=0.1)
    assert _same_poles(v.model.a, true.a, 0.05)


def test_fit_problem_is_the_documented_threshold():
    arx = [val.ArxModel(3, np.ones(4), np.zeros(4), np.zeros(3), 0.01)]
    edge = 0.01 + val.FIT_GATE * 2.0
    assert val.fit_problem(edge, 0.01, 2.0, arx) == ""
    assert val.fit_problem(edge * (1 + 1e-9), 0.01, 2.0, arx).startswith(
        "V fits the record worse than an equation-error model of order 3")
    assert val.fit_problem(1.0, float("nan"), 2.0, []) == ""          # no stable ARX: no yardstick
    assert val.fit_problem(float("inf"), 0.01, 2.0, arx) != ""


def test_arx_models_recover_a_discrete_system_exactly():
    """On a noise-free record of a discrete second-order system (ARX form, independent of V's
    continuous parametrisation) the order-2 model is the system, its simulation error nil; an
    unstable fit is marked with rms inf, not simulated."""
    rng = np.random.default_rng(0)
    u = rng.normal(size=2000)
    zp = np.array([0.95 + 0.1j, 0.95 - 0.1j])
    a, b = np.poly(zp).real, np.array([0.0, 0.3, -0.1])
    y = val.lti.lfilter(b, a, u)
    m1, m2, m3 = val.arx_models(u, y, [1, 2, 3])
    assert (m1.order, m2.order, m3.order) == (1, 2, 3)
    assert np.allclose(m2.a, a, atol=1e-12) and np.allclose(m2.b, b, atol=1e-12)
    assert m2.rms < 1e-10 and m3.rms < 1e-9 and m1.rms > 0.1
    assert val.arx_models(u[:7], y[:7], [2]) == []                     # fewer than 4 m samples
    grow = np.cumsum(np.ones(200))                                     # y = integral of u: pole 1
    assert val.arx_models(np.ones(200), grow, [1])[0].rms == float("inf")


def test_slowest_poles_keep_pairs_and_map_to_s():
    z = np.exp(np.array([-0.01 + 0.02j, -0.01 - 0.02j, -0.5, -3.0 + 0j]))
    s = val._slowest_poles(z, 3, 1.0)
    assert np.allclose(sorted(s, key=lambda p: (abs(p), p.imag)), [-0.01 - 0.02j, -0.01 + 0.02j, -0.5])
    one = val._slowest_poles(z, 1, 1.0)                   # the pair does not fit: its magnitude
    assert np.allclose(one, [-abs(-0.01 + 0.02j)])
    assert val._slowest_poles(np.array([-0.5, 0.9]), 2, 1.0) is None   # negative real z: no log


def test_the_report_lists_each_records_validation_model_and_its_fit_check():
    from types import SimpleNamespace
    from pyid.report import _validation_lines
    ok = val.ValidationModel(Model.of([1.0, 0.3, 0.02], [0.1, 0.02]), 0.0201, 0.04, "", 0.03)
    high = val.ValidationModel(Model.of([1.0, 0.3, 0.02, 0.001], [0.1, 0.02, 0.01]), 1e-3, 0.04,
                               "V of order 3 (with 2 zeros): order 2 failed the fit check (...)", 1e-3)
    bad = val.ValidationModel(Model.of([1.0, 0.3, 0.02], [0.1, 0.02]), 0.05, 0.06, "", 0.001,
                              "V fits the record worse than an equation-error model of order 4: x")
    res = [SimpleNamespace(index=i, validation=v) for i, v in ((1, ok), (2, high), (3, bad))]
    lines = _validation_lines(res)
    rows = [x for x in lines if x.startswith("| ") and x[2].isdigit()]
    assert rows[0] == "| 1 | 2 | 0.0201 | 0.04 | 0.03 | passed |"
    assert rows[1].startswith("| 2 | 3 | 0.001 | 0.04 | 0.001 | passed (V of order 3")
    assert rows[2] == ("| 3 | 2 | 0.05 | 0.06 | 0.001 | **failed**: V fits the record worse than an "
                       "equation-error model of order 4: x |")
    assert "record(s) 3 does not describe its record: no new design" in lines[-1]
    assert _validation_lines([SimpleNamespace(index=1, validation=None)]) == []
    assert not any("does not describe" in x for x in _validation_lines(res[:2]))


@pytest.mark.parametrize("case", ["fourth order, noise-free", "third order, noise 0.005"])
def test_a_pole_more_is_taken_when_it_fits_the_record_better_by_order_gain(monkeypatch, case):
    """Two plants whose V of order 2 passes the ARX check and still approved bad designs (a
    probe): 0.0018/((s^2 + 0.009 s + 0.0009)(30 s + 1)(10 s + 1)) noise-free, V's error 0.46 %
    of the record (the check's margin is 0.5 %), C_2 measured 16.5 %; and the third-order plant
    with noise 0.005, where the ARX models are biased and V always beats them, C_2 measured
    2.9 %. A pole more fits either record better by more than ORDER_GAIN, and V takes it."""
    fourth = case.startswith("fourth")
    u, y, M, true = _resonant_record(third=not fourth, sigma=0.0 if fourth else 0.005,
                                     lags=(30.0, 10.0) if fourth else None)
    v = validation_model(u, y, 1.0, M)
    assert v.trusted and v.model.a.size >= 4
    assert "it fits the record better than order 2 by" in v.note
    if not fourth:
        assert v.rms == pytest.approx(0.005, rel=0.1)            # the noise level
        assert _same_poles(v.model.a, true.a, 0.05)
    order_gain = val.ORDER_GAIN
    monkeypatch.setattr(val, "ORDER_GAIN", np.inf)              # the rule off: V stays at order 2
    v2 = validation_model(u, y, 1.0, M)
    assert v2.model.a.size == 3 and v2.trusted                  # ... and passes the ARX check
    gain = np.sqrt(v2.rms ** 2 - v.rms ** 2) / np.sqrt(np.mean(y ** 2))
    assert gain > order_gain


def test_noise_alone_does_not_raise_the_order():
    """On records of a second-order plant with noise, a pole more fits only the noise: V stays
    at order 2 (the probe's noisy second-order plants, and the paper's records, gained at most
    0.18 % of the output rms from it)."""
    for seed, order, sigma in [(1, 2, 0.02), (5, 2, 0.1), (0, "pair", 0.02)]:
        u, y, M = _record(seed, order, sigma)
        v = validation_model(u, y, 1.0, M)
        assert v.model.a.size == 3 and v.trusted, (seed, v.note)
    u, y, M, true = _resonant_record(sigma=0.02)
    assert validation_model(u, y, 1.0, M).model.a.size == 3


def test_a_v_with_a_pole_slower_than_the_record_is_refused(monkeypatch):
    """A fit of the saturating reactor's record at order 3 put a pole at 2e-14 1/s (a
    near-integrator with a near-cancelling zero): V = M then."""
    u, y, M = _record(1, 1, 0.02)
    real = val._theta_denominator
    monkeypatch.setattr(val, "_theta_denominator",
                        lambda theta, nq: np.convolve(real(theta, nq)[:-1], [1.0, 3e-6]))
    v = val._fit_order(2, u, y, 1.0, M, val._model_starts(np.roots(M.a), float(np.min(np.abs(np.roots(M.a)))), 1), 1.0)
    assert v[0] is M and v[2].startswith("the fitted V has a pole (3e-06 1/s) far slower")
    monkeypatch.setattr(val, "_theta_denominator",              # 0.01 / 3000 s: just seen
                        lambda theta, nq: np.convolve(real(theta, nq)[:-1], [1.0, 4e-6]))
    v = val._fit_order(2, u, y, 1.0, M, val._model_starts(np.roots(M.a), float(np.min(np.abs(np.roots(M.a)))), 1), 1.0)
    assert "far slower" not in v[2]


def test_a_v_with_a_pole_that_decays_within_a_sample_is_refused(monkeypatch):
    """Poles up to 1e96 rad/s were fitted to noisy records of small steps; the loop predictions
    of such a V were rounding noise (an overshoot of 1.2e17 % in a reason): V = M then."""
    u, y, M = _record(1, 1, 0.02)
    starts = val._model_starts(np.roots(M.a), float(np.min(np.abs(np.roots(M.a)))), 1)
    monkeypatch.setattr(val, "_theta_denominator", lambda theta, nq: np.convolve([1.0, 0.01], [1.0, 25.0]))
    v = val._fit_order(2, u, y, 1.0, M, starts, 1.0)
    assert v[0] is M and v[2].startswith("the fitted V has a pole (25 1/s) that decays within a sample")
    monkeypatch.setattr(val, "_theta_denominator", lambda theta, nq: np.convolve([1.0, 0.01], [1.0, 15.0]))
    assert "decays within a sample" not in val._fit_order(2, u, y, 1.0, M, starts, 1.0)[2]


def test_the_order_is_not_raised_for_what_fitting_the_noise_gains(monkeypatch):
    """A record whose step is 10 noise sigmas: a pole more gains about sigma sqrt(2 / N) from the
    noise alone, more than ORDER_GAIN of so small an output; the noise term keeps V at order 2
    (a probe: steps of 0.03 with noise 0.01 raised V's order and slowed 7 of 16 campaigns)."""
    u, y, M = _record(2, 2, 0.3)
    assert validation_model(u, y, 1.0, M).model.a.size == 3
    monkeypatch.setattr(val, "ORDER_NOISE", 0.0)
    assert validation_model(u, y, 1.0, M).model.a.size == 4
