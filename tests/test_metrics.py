"""Overshoot, settling time and J^Delta against closed forms."""
import numpy as np
import pytest

from pyid.metrics import overshoot_pct, performance_error, settling_time


def test_second_order_overshoot_and_settling():
    zeta, wn = 0.5, 0.01
    t = np.arange(0.0, 3000.0, 0.05)
    wd = wn * np.sqrt(1 - zeta ** 2)
    y = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta ** 2) * np.sin(wd * t))
    assert overshoot_pct(t, 3 * y, 0, 3) == pytest.approx(100 * np.exp(-zeta * np.pi / np.sqrt(1 - zeta ** 2)), rel=1e-6)
    ts = settling_time(t, 3 * y, 0, 3)
    # last time the envelope-bounded response leaves the 2 % band, checked by brute force
    outside = t[np.abs(3 * y - 3) > 0.06]
    assert ts == pytest.approx(outside[-1] + 0.05, abs=1e-9)
    # a downward step and a shifted start are measured the same way
    assert overshoot_pct(t + 100, 5 - 3 * y, 5, 2, 100) == pytest.approx(overshoot_pct(t, 3 * y, 0, 3))
    assert settling_time(t, 0.5 * np.ones_like(t), 0, 3) == float("inf")
    assert np.isnan(overshoot_pct(t, y, 1, 1)) and np.isnan(settling_time(t, y, 1, 1))


def test_performance_error_terms():
    Ts = 2.0
    y = np.array([0.0, 1.0, 2.0, 2.0]); yc = np.array([0.0, 0.5, 2.0, 1.0])
    u = np.array([1.0, 3.0, 3.0, 2.0]); uc = np.array([1.0, 1.0, 1.0, 1.0])
    J = performance_error(y, yc, u, uc, Ts, mu=2.0, phi=10.0)
    assert J.J_y == pytest.approx(2.0 * (0.25 + 1.0) * Ts)
    # du = [0, 1, 0, -0.5] per second, du_c = 0
    assert J.J_du == pytest.approx(10.0 * (1.0 + 0.25) * Ts)
    assert J.J == pytest.approx(J.J_y + J.J_du)


def test_J_delta_du_term_is_not_driven_by_measurement_noise():
    """The u-dot term of J^Delta uses the controller replayed on the noise-free output
    (metrics.noise_free_input): noise-free, it is the applied input; with white noise of
    sigma = 0.2 K (10x the paper's) the applied input's u-dot term grows by half, the replayed
    one stays within 5 % of the noise-free loop's."""
    from pyid.controller import discretise
    from pyid.design import lq_design
    from pyid.metrics import noise_free_input
    from pyid.model_loop import simulate_loop
    a, b = np.array([1.0, 1 / 300]), np.array([-3.6 / 300])       # plant
    a0, b0 = np.array([1.0, 1 / 200]), np.array([-2.4 / 200])     # design model
    C = lq_design(a0, b0, 1.0, 1e6, -0.003)
    N, Ts = 3000, 1.0
    r = np.where(np.arange(N) >= 100, 3.0, 0.0)
    model_loop = simulate_loop(a0, b0, discretise(C, Ts, -1.5, 0.8), r, Ts)
    clean = simulate_loop(a, b, discretise(C, Ts, -1.5, 0.8), r, Ts)
    dc = discretise(C, Ts, -1.5, 0.8)
    assert np.allclose(noise_free_input(dc, r, clean.y), clean.u, rtol=0, atol=1e-10)

    def J_du(rec, u):
        return performance_error(rec.y, model_loop.y, u, model_loop.u, Ts, 1.0, 1e6).J_du
    J0 = J_du(clean, clean.u)
    noisy = simulate_loop(a, b, discretise(C, Ts, -1.5, 0.8), r, Ts,
                          noise=np.random.default_rng(3).normal(0, 0.2, N))
    applied = J_du(noisy, noisy.u)
    replayed = J_du(noisy, noise_free_input(dc, r, noisy.y))
    assert applied > 1.4 * J0                    # measured: 157.6 against 104.5 (+51 %)
    assert abs(replayed / J0 - 1) < 0.05, (J0, applied, replayed)   # measured: 100.9 (-3.4 %)
