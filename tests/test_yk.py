"""Modified dual-YK identification on linear plants (simulated with scipy, not the FMU)."""
import numpy as np
import pytest

from pyid import yk
from pyid.controller import discretise
from pyid.design import lq_design
from pyid.model_loop import simulate_loop
from pyid.yk import ExcitationError, Model, UnstableModelError, identify

K, TAU = -2.0, 300.0
TRUE = Model.of([1, 1 / TAU], [K / TAU])
# nominal off by 40 % in gain (x0.6) and time constant (x1.5)
NOMINAL = Model.of([1, 1 / (1.5 * TAU)], [0.6 * K / (1.5 * TAU)])
CTRL = lq_design(NOMINAL.a, NOMINAL.b, 1.0, 200.0, -0.01)


def record(Ts, noise_sigma=0.0, seed=0, step=3.0, horizon=3000.0):
    N = int(round(horizon / Ts))
    r = np.where(np.arange(N) * Ts >= 100.0, step, 0.0)
    noise = np.random.default_rng(seed).normal(0.0, noise_sigma, N) if noise_sigma else None
    return simulate_loop(TRUE.a, TRUE.b, discretise(CTRL, Ts), r, Ts, noise)


def rel_error(model):
    true = TRUE.coefficients()
    return np.max(np.abs(model.coefficients() - true) / np.abs(true))


def test_noise_free_recovery_and_ts_convergence():
    errs = {}
    for Ts in (1.0, 0.5):
        rec = record(Ts)
        res = identify(rec.u, rec.y_meas, Ts, CTRL, NOMINAL, iterations=10)
        errs[Ts] = rel_error(res.model)
        assert res.iterations[-1].n_R_rel < 1e-8
        # n_R is the gap a_N b0 - b_N a0: it must shrink by orders of magnitude
        assert res.iterations[-1].n_R_rel < 1e-6 * res.iterations[0].n_R_rel
    assert errs[1.0] < 1e-5
    assert errs[1.0] / errs[0.5] >= 3.0


def test_first_iteration_nR_matches_definition():
    """With the exact m3m4 the first n_R equals a_N b0 - b_N a0 (13)-(14), independently computed."""
    rec = record(0.25)
    m1, m2 = yk.split_m1m2(np.polyadd(np.polymul(NOMINAL.a, CTRL.p), np.polymul(NOMINAL.b, CTRL.q)),
                           CTRL.observer)
    m3m4_true = np.polyadd(np.polymul(TRUE.a, CTRL.p), np.polymul(TRUE.b, CTRL.q))
    target, X, exc = yk.regressors(rec.u, rec.y, 0.25, CTRL, NOMINAL, m3m4_true, m1, m2)
    n_R = yk.estimate_nR(target, X, 0.05, exc)
    expected = np.polysub(np.polymul(NOMINAL.a, TRUE.b), np.polymul(NOMINAL.b, TRUE.a))
    assert np.allclose(n_R, expected, rtol=1e-5, atol=0)
    # and (14) maps it back to the true plant exactly
    upd = yk.update_model(NOMINAL, expected)
    assert np.allclose(upd.coefficients(), TRUE.coefficients(), rtol=1e-12)


def test_noisy_recovery_is_unbiased():
    errs = []
    for seed in range(50):
        rec = record(1.0, noise_sigma=0.1, seed=seed)
        res = identify(rec.u, rec.y_meas, 1.0, CTRL, NOMINAL, iterations=10)
        errs.append(res.model.coefficients() - TRUE.coefficients())
    errs = np.array(errs)
    mean, se = errs.mean(axis=0), errs.std(axis=0, ddof=1) / np.sqrt(len(errs))
    assert np.all(np.abs(mean) <= 3 * se), (mean, se)
    # and the estimate is informative: spread well below the parameters themselves
    assert np.all(errs.std(axis=0) < 0.1 * np.abs(TRUE.coefficients()))


def test_unexcited_record_is_an_error():
    rec = record(1.0, noise_sigma=0.1, step=0.0)
    with pytest.raises(ExcitationError, match="no useful excitation"):
        identify(rec.u, rec.y_meas, 1.0, CTRL, NOMINAL)
    with pytest.raises(ExcitationError):
        identify(np.zeros(500), np.zeros(500), 1.0, CTRL, NOMINAL)


def test_unstabilised_intermediate_model(monkeypatch):
    rec = record(1.0)
    flipped = Model.of(TRUE.a, -TRUE.b)    # wrong-sign gain: C cannot stabilise it
    monkeypatch.setattr(yk, "update_model", lambda model, n_R: flipped)
    with pytest.raises(UnstableModelError, match="not stabilised by the in-loop controller"):
        identify(rec.u, rec.y, 1.0, CTRL, NOMINAL, iterations=2, max_halvings=0)
    # with damping allowed the update is pulled back towards the stable previous model
    res = identify(rec.u, rec.y, 1.0, CTRL, NOMINAL, iterations=1, max_halvings=8)
    assert res.iterations[0].damping < 1.0


def test_unstabilised_initial_model_is_an_error():
    rec = record(1.0)
    with pytest.raises(UnstableModelError, match="initial model"):
        identify(rec.u, rec.y, 1.0, CTRL, Model.of(TRUE.a, -TRUE.b))


def test_split_completes_m1_with_the_nearest_complex_pair():
    """An iteration's model can move the observer roots of a_N p + b_N q into a complex pair
    (models of order two or more): m1 then takes the pair nearest to the observer roots, and
    m1 m2 is the closed-loop polynomial; with enough real roots the split is the real one."""
    pair = lambda re, im: np.array([1.0, -2 * re, re * re + im * im])        # noqa: E731
    cl = np.polymul(np.polymul([1, 0.013], pair(-0.0044, 5e-4)), pair(-0.0019, 1.8e-3))
    m1, m2 = yk.split_m1m2(cl, [-0.003, -0.003])
    assert np.allclose(m1, pair(-0.0044, 5e-4), rtol=1e-9)
    assert np.allclose(np.polymul(m1, m2), cl, rtol=1e-10, atol=1e-22)
    # three real roots for a degree-3 observer: one real, then the nearest pair
    m1, _ = yk.split_m1m2(np.polymul(cl, [1, 0.002]), [-0.003, -0.003, -0.003])
    assert np.allclose(np.sort(np.roots(m1).real), np.sort([-0.002, -0.0044, -0.0044]), rtol=1e-6)
    # real roots first, as before
    real = np.polymul(np.polymul([1, 0.003], [1, 0.0031]), pair(-0.003, 1e-4))
    m1, _ = yk.split_m1m2(real, [-0.003, -0.003])
    assert np.allclose(np.sort(np.roots(m1)), [-0.0031, -0.003], rtol=1e-6)
    with pytest.raises(yk.IdentificationError, match="do not make a stable m1 of degree 1"):
        yk.split_m1m2(pair(-0.003, 1e-3), [-0.003])


def test_second_order_plant_recovered_from_a_second_order_nominal():
    """Exact recovery (noise-free) for a model of order two, whose iterations split m1 as a
    complex pair (the nominal's observer double root moves off the real axis)."""
    true = Model.of(np.polymul([1, 1 / 300], [1, 1 / 60]), [-2.0 / 300 / 60])
    nom = Model.of(np.polymul([1, 1 / 250], [1, 1 / 40]), [-3.0 / 250 / 40])
    ctrl = lq_design(nom.a, nom.b, 1.0, 1e6, -0.003)
    r = np.where(np.arange(3000) >= 100, 3.0, 0.0)
    rec = simulate_loop(true.a, true.b, discretise(ctrl, 1.0), r, 1.0)
    res = identify(rec.u, rec.y_meas, 1.0, ctrl, nom, iterations=15)
    err = np.max(np.abs(res.model.coefficients() - true.coefficients()) / np.abs(true.coefficients()))
    assert err < 2e-5 and res.iterations[-1].n_R_rel < 1e-10


def test_bad_arguments_of_identify_are_one_clear_error_naming_the_argument():
    """Ts = -1 returned a wrong model, iterations = -3 the nominal one, a DiscreteController or
    None an AttributeError, a wrong-length initial_nR a misleading UnstableModelError (a probe's
    findings): each is an IdentificationError naming the argument."""
    from pyid.errors import IdentificationError
    rec = record(1.0)
    cases = [(dict(Ts=-1.0), "Ts must be a sampling period > 0"), (dict(Ts=0.0), "Ts must be"),
             (dict(Ts=float("nan")), "Ts must be"), (dict(in_loop=None), "in_loop must be the continuous Controller"),
             (dict(in_loop=discretise(CTRL, 1.0)), "got DiscreteController"),
             (dict(iterations=-3), "iterations must be a whole number >= 1"), (dict(iterations=2.5), "iterations"),
             (dict(initial_nR=[1.0]), "identify: initial_nR must be 2 finite coefficients"),
             (dict(max_halvings=-1), "max_halvings must be a whole number >= 0"),
             (dict(max_halvings=2.5), "max_halvings must be")]
    for change, msg in cases:
        kw = {"iterations": 3, **{k: v for k, v in change.items() if k not in ("Ts", "in_loop")}}
        Ts, ctrl = change.get("Ts", 1.0), change.get("in_loop", CTRL)
        with pytest.raises(IdentificationError, match=msg):
            identify(rec.u, rec.y, Ts, ctrl, NOMINAL, **kw)
    assert identify(rec.u, rec.y, 1.0, CTRL, NOMINAL, iterations=3).model.a.size == 2     # the good call


def test_an_improper_or_not_finite_model0_is_refused():
    """Model.of(b, a) (the arguments swapped) as model0 returned a model of gain 4.3 for a true
    -2 with no error; a NaN coefficient was a bare LinAlgError (a probe's findings)."""
    from pyid.errors import IdentificationError
    rec = record(1.0)
    swapped = Model.of(NOMINAL.b, NOMINAL.a)
    with pytest.raises(IdentificationError, match=r"model0 must be strictly proper, deg b < deg a .*Model\.of\(a, b\)"):
        identify(rec.u, rec.y, 1.0, CTRL, swapped, iterations=3)
    with pytest.raises(IdentificationError, match="model0 must be strictly proper"):
        identify(rec.u, rec.y, 1.0, CTRL, Model(NOMINAL.a, np.zeros(1)), iterations=3)
    with pytest.raises(IdentificationError, match="model0 has coefficients that are not finite"):
        identify(rec.u, rec.y, 1.0, CTRL, Model(NOMINAL.a, np.array([np.nan])), iterations=3)
    with pytest.raises(IdentificationError, match="Model.of: coefficients must be finite"):
        Model.of([1, np.nan], [1])


def test_identify_refuses_tolerances_and_initial_estimates_that_are_not_numbers_in_range():
    """A probe's finds: tol=True stopped after one iteration (a wrong model, silently),
    min_excitation=nan switched the excitation guard off, a text or a NaN initial_nR or
    Ts = 1e300 gave raw tracebacks. One line each, naming identify and the argument."""
    import re
    from pyid.controller import discretise
    from pyid.design import lq_design
    from pyid.errors import IdentificationError
    from pyid.model_loop import simulate_loop
    from pyid.yk import Model, identify
    true, nominal = Model.of([1, 1 / 300], [-2 / 300]), Model.of([1, 1 / 450], [-1.2 / 450])
    C = lq_design(nominal.a, nominal.b, mu=1.0, phi=200.0, observer=-0.01)
    rec = simulate_loop(true.a, true.b, discretise(C, 1.0), np.where(np.arange(1500) >= 50, 1.0, 0.0), 1.0)
    for kw, said in ((dict(tol=True), "tol must be a finite number >= 0, got True"),
                     (dict(tol=float("nan")), "tol must be a finite number >= 0, got nan"),
                     (dict(tol=-1e-3), "tol must be a finite number >= 0"), (dict(tol="x"), "tol must be"),
                     (dict(min_excitation=float("nan")), "min_excitation must be a finite number in [0, 1], got nan"),
                     (dict(min_excitation=-1), "min_excitation must be"), (dict(min_excitation=True), "min_excitation must be"),
                     (dict(min_excitation=1.5), "min_excitation must be"),
                     (dict(initial_nR=[np.nan, 0.0]), "initial_nR must be 2 finite coefficients"),
                     (dict(initial_nR="ab"), "initial_nR must be 2 finite coefficients"),
                     (dict(initial_nR=[0.0]), "initial_nR must be 2 finite coefficients")):
        with pytest.raises(IdentificationError, match="^identify: " + re.escape(said)):
            identify(rec.u, rec.y, 1.0, C, nominal, **kw)
    with pytest.raises(IdentificationError, match=r"^identify: iteration 1: the filters cannot be discretised at Ts = 1e\+300 s"):
        identify(rec.u, rec.y, 1e300, C, nominal)
    G = identify(rec.u, rec.y, 1.0, C, nominal, tol=1e-9, min_excitation=0.0).model
    assert abs(G.b[-1] / G.a[-1] + 2.0) < 1e-4


def test_a_model_no_sample_resolves_is_refused_not_returned():
    """u and y swapped (identify(y, u, ...)) returned tau = 4e-29 s at Ts = 1 s as if it had
    been identified (a probe's find): a pole beyond |p| Ts = 1e3 is refused, naming the likely
    causes."""
    from pyid.errors import IdentificationError
    true, nominal = Model.of([1, 1 / 300], [-2 / 300]), Model.of([1, 1 / 450], [-1.2 / 450])
    C = lq_design(nominal.a, nominal.b, mu=1.0, phi=200.0, observer=-0.01)
    rec = simulate_loop(true.a, true.b, discretise(C, 1.0), np.where(np.arange(1500) >= 50, 1.0, 0.0), 1.0)
    with pytest.raises(IdentificationError, match=r"^identify: the identified model .* has a pole with \|p\| Ts = "
                                                  r".*: are u and y swapped, or is Ts not the record's sampling period\?$"):
        identify(rec.y, rec.u, 1.0, C, nominal)
    G = identify(rec.u, rec.y, 1.0, C, nominal).model
    assert abs(G.a[-1] - 1 / 300) < 1e-6 and abs(G.b[-1] + 2 / 300) < 1e-6
