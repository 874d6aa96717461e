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
