"""Baselines (direct ARX, output error, N4SID) against known answers, and the closed-loop bias
study of issue 15: coloured noise biases direct ARX, not the modified dual-YK scheme."""
import subprocess
import sys

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

from pyid import baselines as bl
from pyid.controller import discretise
from pyid.design import lq_design
from pyid.linearize import Linearisation, first_order
from pyid.model_loop import plant_ss, simulate_loop
from pyid.sampled import simulate_states
from pyid.yk import Model, identify

K, TAU, TS = -2.0, 300.0, 1.0
TRUE = Model.of([1, 1 / TAU], [K / TAU])
NOMINAL = Model.of([1, 1 / (1.5 * TAU)], [0.6 * K / (1.5 * TAU)])
CTRL = lq_design(NOMINAL.a, NOMINAL.b, 1.0, 200.0, -0.01)


def open_loop(n=3000, seed=1):
    """Noise-free ZOH-exact response of TRUE to a random binary staircase u (held 50 samples)."""
    rng = np.random.default_rng(seed)
    u = np.repeat(rng.choice([-1.0, 1.0], n // 50), 50)
    Phi, Gam, C, _ = plant_ss(TRUE.a, TRUE.b, TS)
    return u, simulate_states(Phi, Gam, u) @ C


def rel(b):
    return max(abs(b.gain - K) / abs(K), abs(b.tau - TAU) / TAU)


def test_arx_recovers_a_known_plant():
    u, y = open_loop()
    b = bl.arx(u, y, TS)
    assert rel(b) < 1e-6 and b.order == 1


def test_output_error_recovers_a_known_plant_from_a_wrong_start():
    u, y = open_loop()
    b = bl.output_error(u, y, TS, init=bl.first_order_model(-0.5, 900.0))
    assert rel(b) < 1e-6


@pytest.mark.parametrize("order", [1, None])
def test_subspace_recovers_a_known_plant(order):
    u, y = open_loop()
    b = bl.subspace(u, y, TS, order=order)
    assert rel(b) < 1e-6 and b.order == 1       # the selected order of a first-order plant is 1


def test_nfoursid_is_imported_without_pandas_and_matplotlib_which_stay_usable():
    code = ("import sys; from pyid import baselines as bl; import numpy as np; "
            "u = np.sin(np.arange(300) / 7.0); y = np.convolve(u, [0.0, 0.5, 0.25])[:300]; "
            "m = bl.subspace(u, y, 1.0, order=1); "
            "print(sorted(m for m in ('pandas', 'matplotlib') if m in sys.modules)); "
            "import nfoursid.state_space as ss, pandas; "
            "print(ss.pd.DataFrame is pandas.DataFrame, ss.plt.__name__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split("\n")[:2] == ["[]", "True matplotlib.pyplot"]


def test_economy_svd_override_takes_arrays_and_refuses_nan():
    u, y = open_loop(400)
    cls = bl._economy_nfoursid()
    sid = cls({"u": u, "y": y}, ["y"], ["u"], num_block_rows=6)
    assert sid.u_array.shape == (400, 1) and np.array_equal(sid.y_array[:, 0], y)
    with pytest.raises(ValueError, match="Output data cannot contain nulls"):
        cls({"u": u, "y": np.r_[y[:-1], np.nan]}, ["y"], ["u"], num_block_rows=6)


@pytest.mark.parametrize("shape, rows", [((50, 1), 6), ((37, 2), 5), ((9, 3), 9)])
def test_block_hankel_is_nfoursids_array(shape, rows):
    bl._import_nfoursid()
    from nfoursid.utils import Utils
    m = np.random.default_rng(sum(shape)).normal(size=shape)
    got, want = bl.block_hankel(m, rows), Utils.block_hankel_matrix(m, rows)
    assert got.shape == want.shape and np.array_equal(got, want)


def test_economy_svd_override_equals_stock_nfoursid():
    import pandas as pd
    from nfoursid.nfoursid import NFourSID
    u, y = open_loop(400)
    y = y + np.random.default_rng(3).normal(0, 0.01, y.size)
    fits = []
    for cls in (NFourSID, bl._economy_nfoursid()):
        sid = cls(pd.DataFrame({"u": u, "y": y}), ["y"], ["u"], num_block_rows=6)
        sid.subspace_identification()
        fits.append((sid.R32.copy(), sid.R22.copy()))
        ss, cov = sid.system_identification(rank=2)
        # a state basis is defined up to sign: compare invariants (eigenvalues, Markov parameters)
        fits.append((np.sort_complex(np.linalg.eigvals(ss.a)),
                     [(ss.c @ np.linalg.matrix_power(ss.a, k) @ ss.b).item() for k in range(4)],
                     ss.d.item(), cov[0, 0]))
    (r32_a, r22_a), a, (r32_b, r22_b), b = fits
    assert np.array_equal(r32_a, r32_b) and np.array_equal(r22_a, r22_b)    # the same QR
    for x, y_ in zip(a, b):
        assert np.allclose(x, y_, rtol=1e-9, atol=1e-12)


def test_d2c_inverts_zoh_sampling_and_reduction_matches_the_nominal_model():
    Ac = np.array([[-0.01, 0.002], [0.0, -0.004]])
    Bc, C, D = np.array([[0.0], [0.003]]), np.array([[1.0, 0.5]]), np.zeros((1, 1))
    A, B, *_ = scipy.signal.cont2discrete((Ac, Bc, C, D), 2.0, method="zoh")
    Ac2, Bc2, *_ = bl.d2c_zoh(A, B, C, D, 2.0)
    assert np.allclose(Ac2, Ac, rtol=1e-10, atol=1e-14) and np.allclose(Bc2, Bc, rtol=1e-10, atol=1e-14)
    # the first-order reduction is the nominal model's (DC gain and first moment)
    m = bl.reduce_first_order(Ac2, Bc2, C, D)
    a, b = first_order(Linearisation(None, Ac, Bc, C, D))
    assert np.allclose(m.a, a, rtol=1e-9) and np.allclose(m.b, b, rtol=1e-9)
    # the 1x1 case is the closed form tau = -Ts / ln z, K = b1 / (1 - z)
    z, b1 = 0.99, 0.03
    one = bl.reduce_first_order(*bl.d2c_zoh([[z]], [[b1]], [[1.0]], [[0.0]], TS))
    assert np.allclose(bl.gain_tau(one), (b1 / (1 - z), -TS / np.log(z)), rtol=1e-12)


def test_no_continuous_equivalent_is_an_error_not_a_fit():
    for z in (1.05, -0.5):
        with pytest.raises(bl.BaselineError, match="eigenvalue"):
            bl.d2c_zoh([[z]], [[0.1]], [[1.0]], [[0.0]], TS)
    with pytest.raises(bl.BaselineError, match="not in \\(0, 1\\)"):
        bl._discrete_first_order(-1.02, 0.1, TS)
    with pytest.raises(bl.BaselineError, match="ARX: u, y must be 1-D"):
        bl.arx(np.zeros(5), np.zeros(6), TS)
    with pytest.raises(bl.BaselineError, match="NaN"):
        bl.output_error(np.r_[np.nan, np.zeros(20)], np.zeros(21), TS)


def test_a_failing_baseline_is_a_row_not_an_exception():
    u = np.zeros(200)
    rows = bl.identify_baselines(u, np.zeros(200), TS)
    assert [r[1] for r in rows] == [None] * 4
    assert all(r[2] for r in rows)              # each says why
    assert "identically zero" in rows[0][2]


def test_select_order_takes_the_largest_gap():
    assert bl.select_order([10.0, 9.0, 0.01, 0.009], 3) == 2
    assert bl.select_order([10.0, 0.0, 0.0], 2) == 1


def coloured_noise(seed, n, sigma=0.05, pole=0.95):
    """Measurement noise through the filter 1 / (1 - pole q^-1): coloured, not white."""
    e = np.random.default_rng(seed).normal(0.0, sigma, n)
    return scipy.signal.lfilter([1.0], [1.0, -pole], e)


def closed_loop_bias(seeds=50, n=3000):
    """(K, tau) per seed of the modified dual-YK scheme and of direct ARX on closed-loop records
    of TRUE with the discrete LQ controller CTRL and coloured measurement noise."""
    r = np.where(np.arange(n) * TS >= 100.0, 3.0, 0.0)
    yk_est, arx_est = [], []
    for seed in range(seeds):
        rec = simulate_loop(TRUE.a, TRUE.b, discretise(CTRL, TS), r, TS, coloured_noise(seed, n))
        m = identify(rec.u, rec.y_meas, TS, CTRL, NOMINAL, iterations=10).model
        yk_est.append(bl.gain_tau(m))
        arx_est.append(bl.gain_tau(bl.arx(rec.u, rec.y_meas, TS).model))
    return np.array(yk_est), np.array(arx_est)


def test_coloured_noise_biases_direct_arx_but_not_the_modified_dual_yk():
    """Acceptance of issue 15 (numbers in README, "Baselines"): 50 seeds, 3 standard errors."""
    yk_est, arx_est = closed_loop_bias()
    truth = np.array([K, TAU])
    for est, unbiased in ((yk_est, True), (arx_est, False)):
        mean = est.mean(axis=0)
        se = est.std(axis=0, ddof=1) / np.sqrt(len(est))
        z = np.abs(mean - truth) / se
        if unbiased:
            assert np.all(z <= 3.0), (mean, se, z)
        else:
            assert np.all(z > 3.0), (mean, se, z)
