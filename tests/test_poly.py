"""Polynomial layer checked against independent numpy computations."""
import numpy as np
import pytest

from pyid import poly


def test_arithmetic_matches_numpy():
    p, q = [1.0, -2.0, 3.0], [4.0, 5.0]
    assert np.allclose(poly.mul(p, q), np.polymul(p, q))
    assert np.allclose(poly.add(p, q), np.polyadd(p, q))
    assert np.allclose(poly.sub(p, q), np.polysub(p, q))
    s = 0.37
    assert np.isclose(np.polyval(poly.reflect(p), s), np.polyval(p, -s))
    assert np.isclose(np.polyval(poly.scale_s(p, 3.0), s), np.polyval(p, 3.0 * s))


@pytest.mark.parametrize("seed", range(5))
def test_diophantine_random_coprime(seed):
    rng = np.random.default_rng(seed)
    a = np.r_[1.0, rng.normal(size=3)]          # degree 3
    b = rng.normal(size=3)                       # degree 2
    c = np.r_[1.0, rng.normal(size=5)]           # degree 5 = deg a + deg x
    x, y = poly.diophantine(a, b, c, 2, 2, monic_x=True)
    assert np.isclose(x[0], 1.0)
    res = np.polyadd(np.polymul(a, x), np.polymul(b, y))
    assert np.allclose(res, c, atol=1e-10)
    # roots of a x + b y recomputed independently equal those of c
    assert np.allclose(np.sort_complex(np.roots(res)), np.sort_complex(np.roots(c)), atol=1e-8)


def test_diophantine_rejects_common_factor():
    a = np.polymul([1, 1], [1, 2])
    b = [1, 1]
    with pytest.raises(poly.PolynomialError, match="not coprime"):
        poly.diophantine(a, b, [1, 3, 3, 1], 1, 1, monic_x=True)


@pytest.mark.parametrize("seed", range(5))
def test_spectral_factor(seed):
    rng = np.random.default_rng(seed)
    d_true = np.poly(-np.abs(rng.normal(size=3)) - 0.1) * 2.0
    c = poly.mul(poly.reflect(d_true), d_true)
    d = poly.spectral_factor(c)
    assert poly.is_hurwitz(d) and d[0] > 0
    assert np.allclose(d, d_true, rtol=1e-8)
    assert np.allclose(poly.mul(poly.reflect(d), d), c, rtol=1e-10)


def test_spectral_factor_rejects_odd_and_axis_roots():
    with pytest.raises(poly.PolynomialError):
        poly.spectral_factor([1.0, 1.0, 1.0])
    with pytest.raises(poly.PolynomialError):
        poly.spectral_factor(poly.mul([1, 0, 1], [1, 0, 1]))   # roots at +-j


def test_hurwitz_and_proper_against_roots():
    rng = np.random.default_rng(9)
    for _ in range(50):
        p = np.r_[1.0, rng.normal(size=3)]
        assert poly.is_hurwitz(p) == bool(np.all(np.roots(p).real < 0))
    assert poly.is_proper([1, 2], [1, 2])
    assert not poly.is_proper([1, 2], [1, 2], strict=True)
    assert not poly.is_proper([1, 2, 3], [1, 2])


def test_remember_makes_once_and_drops_the_oldest():
    from pyid.memo import remember
    cache, made = {}, []
    for key in [1, 2, 1, 3, 1, 2]:
        remember(cache, key, lambda k=key: made.append(k) or k * 10, 2)
    # 1 is a hit once; 3 pushes the oldest (1) out, then 1 pushes 2 out, and 2 pushes 3 out
    assert made == [1, 2, 3, 1, 2] and cache == {1: 10, 2: 20}
