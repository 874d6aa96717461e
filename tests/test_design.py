"""LQ design: Bezout identity, factors, and agreement with python-control's lqr."""
import re

import control
import numpy as np
import pytest

from pyid import poly
from pyid.design import DesignError, lq_design


def augmented_lqr_poles(a, b, mu, phi):
    """Closed-loop poles of LQR on b/(s a) with input u' and cost mu y^2 + phi u'^2."""
    sys = control.ss(control.tf(b, np.polymul([1, 0], a)))
    Q = mu * sys.C.T @ sys.C
    K, _, _ = control.lqr(sys.A, sys.B, Q, np.array([[phi]]), method="scipy")
    # eigenvalues recomputed in double precision (lqr's own E may be single precision)
    return np.linalg.eigvals(np.asarray(sys.A, float) - np.asarray(sys.B, float) @ np.asarray(K, float))


CASES = [([1, 1 / 300], [-0.02], 1.0, 200.0, -0.01),
         ([1, 1 / 800], [-0.8 / 800], 5.0, 1e3, -0.004),
         ([1, 0.5, 0.06], [0.3, 0.1], 1.0, 1.0, [-0.5, -0.7])]


@pytest.mark.parametrize("a,b,mu,phi,obs", CASES)
def test_design_matches_lqr_and_bezout(a, b, mu, phi, obs):
    c = lq_design(a, b, mu, phi, obs)
    # Bezout identity (7): a p + b q = m1 m2 to 1e-10
    lhs = poly.add(poly.mul(a, c.p), poly.mul(b, c.q))
    assert np.max(np.abs(lhs - poly.mul(c.m1, c.m2))) <= 1e-10 * np.max(np.abs(lhs))
    # same closed-loop LQ poles as an independent state-space LQR, 1e-9 relative
    E = np.sort_complex(augmented_lqr_poles(a, b, mu, phi))
    R = np.sort_complex(np.roots(c.m2))
    assert np.all(np.abs(E - R) <= 1e-9 * np.abs(E))
    # integral action, properness and stability, checked independently with roots
    assert abs(c.p[-1]) < 1e-15
    assert poly.degree(c.q) < poly.degree(c.p)
    for den in (c.m1, c.m2):
        assert np.all(np.roots(den).real < 0)
    for num, den in ((a, c.m1), (b, c.m1), (c.p, c.m2), (c.q, c.m2)):
        assert poly.degree(num) <= poly.degree(den)


def test_design_errors():
    with pytest.raises(DesignError, match="weights"):
        lq_design([1, 0.01], [-1], 0.0, 1.0, -0.1)
    with pytest.raises(DesignError, match="observer"):
        lq_design([1, 0.01], [-1], 1.0, 1.0, 0.1)
    with pytest.raises(DesignError, match="deg b < deg a"):
        lq_design([1, 0.01], [1, 1], 1.0, 1.0, -0.1)


def test_slow_third_order_plants_are_designed_in_time_scaled_coordinates():
    """Time constants of 100-600 s make the Sylvester matrix in s ill conditioned (cond > 1e14
    for coprime a and b: it used to fail as 'not coprime'); the Diophantine equation is then
    solved in sigma = T0 s, and (7) holds to 1e-10 (check_factors)."""
    import numpy as np
    from pyid import poly
    from pyid.design import closed_loop_poly, lq_design
    a, b = [1, 1.8333e-2, 1e-4, 1.6667e-7], [1.5e-5, 1e-7]      # poles -1/100, -1/200, -1/300
    sa = poly.mul([1.0, 0.0], a)
    S = np.hstack([poly._conv_matrix(np.asarray(sa), 3, 7), poly._conv_matrix(np.asarray(b), 4, 7)])
    assert np.linalg.cond(S[:, 1:]) > 1e14                        # the unscaled system
    C = lq_design(a, b, mu=1.0, phi=1e4, observer=-0.01)
    cl, mm = closed_loop_poly(a, b, C.p, C.q), np.polymul(C.m1, C.m2)
    assert np.max(np.abs(cl - mm)) <= 1e-10 * np.max(np.abs(mm))
    rng = np.random.default_rng(1)
    for _ in range(20):                                           # random slow plants
        taus, z = rng.uniform(30, 600, 3), rng.uniform(30, 600)
        a = np.poly(-1 / taus)
        lq_design(a, np.poly([-1 / z]) * a[-1] * z * 2, mu=1.0, phi=1e4, observer=-0.01)


def test_time_scaled_diophantine_still_refuses_common_factors():
    import pytest
    from pyid import poly
    a = poly.mul([1, 1e-3], [1, 2e-3], [1, 5e-3])
    b = poly.mul([1, 2e-3], [1e-6])                               # shares the root -2e-3
    with pytest.raises(poly.PolynomialError, match="not coprime"):
        poly.diophantine(a, b, poly.mul(a, [1, 1e-2], [1, 1e-2]), 2, 2)


def test_a_design_whose_loop_misses_its_roots_is_refused_not_returned():
    """Observer roots 1e5 times slower than the model's poles: the Bezout gap relative to the
    leading coefficient is tiny, yet the loop a p + b q had two right-half-plane roots (probe:
    an unstable loop returned silently). The check weighs every coefficient on its own scale
    and compares the loop's roots with the designed ones."""
    import numpy as np
    import pytest
    from pyid.design import DesignError, lq_design
    r = [-1.0, -1.07, -1.14, -1.21]
    zr = [-0.137, -0.00137]
    a = np.poly(r)
    b = -3.6 * np.prod([-x for x in r]) / np.prod([-z for z in zr]) * np.poly(zr)
    with pytest.raises(DesignError, match="does not have the designed roots"):
        lq_design(a, b, mu=1.0, phi=1e6, observer=[-1e-5, -1.31e-5, -1.62e-5, -1.93e-5])
    C = lq_design(a, b, mu=1.0, phi=1e6, observer=-0.3)       # near the model's time scale
    assert np.all(np.roots(np.polyadd(np.polymul(a, C.p), np.polymul(b, C.q))).real < 0)


def test_lq_poles_a_million_times_slower_than_the_plant_are_not_taken_for_imaginary_ones():
    import numpy as np
    from pyid.design import lq_design
    C = lq_design(np.poly([-1.0, -1e-7]), [2e-7], mu=1e-3, phi=1e8, observer=-1.0)
    slow = np.roots(C.m2)[np.abs(np.roots(C.m2)) < 1e-3]
    assert slow.size == 2 and np.all(slow.real < -0.5 * np.abs(slow))     # damping about 0.7


@pytest.mark.filterwarnings("error")
def test_weights_whose_ratio_no_double_holds_are_a_design_error_without_warnings():
    """phi: 1e300 with mu: 1e-300 overflowed inside numpy's roots: a LinAlgError (not a
    DesignError) and RuntimeWarnings on stderr. The design depends on phi/mu alone: equal
    extreme weights design as (1, 1), a ratio beyond a double's range is named."""
    a, b = [1.0, 0.01], [0.002]
    ref = lq_design(a, b, 1.0, 1.0, -0.03)
    for w in (1e-300, 1e300):
        c = lq_design(a, b, w, w, -0.03)
        assert np.allclose(c.q, ref.q, rtol=1e-12) and np.allclose(c.p, ref.p, rtol=1e-12)
    for mu, phi in ((1e-300, 1e300), (1e300, 1e-300), (1e-150, 1e150)):
        with pytest.raises(DesignError, match=re.escape(f"lq_design: weights mu={mu:g}, phi={phi:g}: the design depends on phi/mu alone")):
            lq_design(a, b, mu, phi, -0.03)
    with pytest.raises(DesignError, match="^lq_design: LQ design failed for"):     # representable, but
        lq_design(a, b, 1e-100, 1e100, -0.03)                           # b b~ is lost in rounding


@pytest.mark.parametrize("obs", [0.5, 0.0, [-0.01], [-0.01, 0.02], [-0.01, float("nan")], "fast", "-0.003", True, [-0.1, "-0.2"], [[-0.1, -0.2]]])
def test_an_observer_that_is_not_n_negative_roots_is_named_alike_by_lq_design_and_a_scenario(obs):
    """One check (pyid.design.observer_roots) for lq_design and a scenario's design.observer
    (they had a check each, with other words)."""
    from pyid.design import observer_roots
    said = re.escape(f"the observer factor m1 needs 2 negative real roots [1/s] (the model is of order 2), got {obs!r}")
    with pytest.raises(DesignError, match=f"^lq_design: {said}$"):
        lq_design([1.0, 0.05, 0.0006], [0.002], 1.0, 1e3, obs)
    with pytest.raises(DesignError, match=f"^{said}$"):
        observer_roots(obs, 2)
    assert observer_roots(-0.1, 2).tolist() == [-0.1, -0.1]


@pytest.mark.parametrize("bad", [True, np.bool_(True), "1", None, [1.0]])
def test_lq_design_weights_must_be_numbers(bad):
    """mu=True designed as mu=1 and mu='1' raised a raw TypeError (a probe's find)."""
    for kw in (dict(mu=bad, phi=1e3), dict(mu=1.0, phi=bad)):
        name = "mu" if kw["mu"] is bad else "phi"
        said = f"{name} is required" if bad is None else f"{name} must be a number > 0, got {bad!r}"
        with pytest.raises(DesignError, match="^lq_design: " + re.escape(said)):
            lq_design([1.0, 0.01], [0.002], observer=-0.03, **kw)


def test_a_state_space_model_is_named_as_such():
    with pytest.raises(DesignError, match=r"^lq_design: the model must be a SISO TransferFunction or \(a, b\); "
                                          r"for a control.StateSpace G pass control.ss2tf\(G\)"):
        lq_design(control.ss(control.tf([0.002], [1.0, 0.01])), mu=1.0, phi=1e3, observer=-0.03)
