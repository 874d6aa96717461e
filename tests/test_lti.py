"""pyid.lti gives scipy.signal's numbers bit for bit, without importing scipy.signal."""
import subprocess
import sys

import numpy as np
import pytest
import scipy.signal

from pyid import lti


def _systems():
    rng = np.random.default_rng(4)
    out = [([-2 / 300], [1, 1 / 300]), ([1e-6, 3e-9], np.poly([-1e-3, -2e-3, -5e-3, -3e-2])),
           ([2.5, 0.1, 0.003], [1.0, 0.02, 1.3e-4, 2e-7])]
    for n in range(1, 6):
        den = np.poly(-np.abs(rng.normal(size=n)) * 10.0 ** rng.uniform(-3, 0, n))
        out.append((rng.normal(size=rng.integers(1, n + 1)), den * rng.uniform(0.5, 2)))
    return out


@pytest.mark.parametrize("num, den", _systems())
def test_tf2ss_ss2tf_cont2discrete_are_scipys_bit_for_bit(num, den):
    mine, ref = lti.tf2ss(num, den), scipy.signal.tf2ss(num, den)
    assert all(np.array_equal(a, b) for a, b in zip(mine, ref))
    for method in ("zoh", "foh"):
        for dt in (1.0, 0.37):
            a = lti.cont2discrete(ref, dt, method=method)
            b = scipy.signal.cont2discrete(ref, dt, method=method)
            assert all(np.array_equal(x, y) for x, y in zip(a[:4], b[:4])) and a[4] == b[4]
    a, b = lti.cont2discrete((num, den), 1.0, "zoh"), scipy.signal.cont2discrete((num, den), 1.0, method="zoh")
    assert all(np.array_equal(x, y) for x, y in zip(a[:2], b[:2]))
    a, b = lti.ss2tf(*ref), scipy.signal.ss2tf(*ref)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))


def test_lfilter_is_scipys_bit_for_bit():
    x = np.random.default_rng(1).normal(size=3000)
    for b, a in (([0.0, 1.0], [1.0, -0.997]), ([0.0, 1.0, -0.5], [1.0, -1.99, 0.9901]),
                 ([0.0, 0.0, 0.3], [1.0, -1.2, 0.4])):
        assert np.array_equal(lti.lfilter(b, a, x), scipy.signal.lfilter(b, a, x))
        assert np.array_equal(lti.lfilter(b, a, x[::2]), scipy.signal.lfilter(b, a, x[::2]))


def test_lti_does_not_import_scipy_signal():
    code = ("import sys, numpy as np; from pyid import lti; lti.lfilter([0, 1.0], [1, -0.5], np.ones(4)); "
            "lti.cont2discrete(lti.tf2ss([1.0], [1.0, 2.0]), 1.0, 'foh'); "
            "print('scipy.signal' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True).stdout.strip() == "False"
