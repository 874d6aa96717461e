"""Exact sampled-data filtering against scipy.signal.lsim and a finer grid."""
import numpy as np
import pytest
import scipy.signal as sig

from pyid.sampled import FilterBank, simulate_states

DEN = np.poly([-0.01, -0.003 + 0.002j, -0.003 - 0.002j, -0.02, -0.02]).real
NUM = [0.5, 1e-3, 2e-5, 1e-7]


@pytest.fixture
def record():
    rng = np.random.default_rng(0)
    return np.cumsum(rng.normal(size=2000)) * 0.1


@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_filter_matches_lsim(record, hold):
    t = np.arange(record.size) * 1.0
    out = FilterBank.build(DEN, 1.0, hold).apply(NUM, record)
    if hold == "foh":
        _, ref, _ = sig.lsim((NUM, DEN), record, t, interp=True)
    else:   # staircase on a fine grid
        f = 20
        tf = np.arange((record.size - 1) * f + 1) / f
        _, yf, _ = sig.lsim((NUM, DEN), np.repeat(record, f)[:tf.size], tf, interp=False)
        ref = yf[::f]
    assert np.max(np.abs(out - ref)) <= 1e-9 * np.max(np.abs(ref))


def test_schur_recursion_matches_loop(record):
    fb = FilterBank.build(DEN, 1.0, "zoh")
    x = np.zeros(5); ref = []
    for v in record:
        ref.append(x.copy()); x = fb.Phi @ x + fb.Gam * v
    assert np.allclose(simulate_states(fb.Phi, fb.Gam, record), ref, rtol=0, atol=1e-10 * np.max(np.abs(ref)))


def test_unstable_or_improper_filter_rejected(record):
    with pytest.raises(ValueError, match="Hurwitz"):
        FilterBank.build([1, -0.01], 1.0, "zoh")
    with pytest.raises(ValueError, match="proper"):
        FilterBank.build([1, 0.01], 1.0, "zoh").apply([1, 0, 0], record)
