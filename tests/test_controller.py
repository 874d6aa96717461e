"""Discrete controller block: ZOH-exact in the linear range, no wind-up when saturated."""
import numpy as np
import scipy.signal as sig

from pyid.controller import discretise
from pyid.design import lq_design

CTRL = lq_design([1, 1 / 450], [-0.6 * 2 / 450], 1.0, 200.0, -0.01)


def test_linear_range_equals_zoh_transfer_function():
    Ts, N = 1.0, 2000
    rng = np.random.default_rng(3)
    e = rng.normal(size=N)
    dc = discretise(CTRL, Ts)
    u = np.array([dc.step(ek, 0.0) for ek in e])
    num, den, _ = sig.cont2discrete((CTRL.q, CTRL.p), Ts, method="zoh")
    ref = sig.lfilter(np.ravel(num), den, e)
    assert np.allclose(u, ref, atol=1e-9 * np.max(np.abs(ref)))


def test_saturation_and_anti_windup():
    dc = discretise(CTRL, 1.0, u_min=-1.5, u_max=0.8)
    out, internal = [], []
    for _ in range(20000):             # a persistent error that a linear integrator would ramp
        out.append(dc.step(10.0, 0.0))
        internal.append(dc.output()[0])
    out, internal = np.array(out), np.array(internal)
    assert out.min() >= -1.5 and out.max() <= 0.8
    # the unsaturated controller output settles instead of growing without bound
    assert np.ptp(internal[-1000:]) < 1e-9 * max(1.0, abs(internal[-1]))
    # and recovery is immediate once the error changes sign
    dc2 = discretise(CTRL, 1.0, u_min=-1.5, u_max=0.8)
    for _ in range(20000):
        dc2.step(10.0, 0.0)
    back = [dc2.step(-10.0, 0.0) for _ in range(300)]
    assert max(back) == 0.8          # the integrator was not wound past the limit
