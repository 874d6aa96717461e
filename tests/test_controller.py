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


def test_a_controller_pole_growing_beyond_double_precision_per_sample_is_refused():
    """Unstable controller poles whose growth per sample, sum of Re(p) Ts, exceeds MAX_GROWTH
    (36: e^36 = 4e15) are a DesignError naming them, not a controller with coefficients near
    1e301 (a probe's pole +700 at Ts = 1 s passed); a double pole or a complex pair counts
    twice (35.9 twice gave coefficients of 1.5e31); at the limit the message shows every
    digit; below it, the same controllers are discretised."""
    import control
    import pytest
    from pyid.controller import MAX_GROWTH, growth_per_sample
    from pyid.errors import DesignError
    cases = [([700.0, -0.01], 1.0, "e\\^700 "), ([37.0, -0.01], 1.0, "e\\^37 "),
             ([35.9, 35.9], 1.0, "e\\^71.8 "), ([30 + 500j, 30 - 500j], 1.0, "e\\^60 "),
             ([3.6, -0.01], 10.0, "e\\^36.00000000000001 "),
             ([35.0, -0.01], 1.0, None), ([700.0, -0.01], 0.01, None), ([17.9, 17.9], 1.0, None)]
    for poles, Ts, growth in cases:
        tf = control.tf([1.0], list(np.real(np.poly(poles))))
        if growth:
            with pytest.raises(DesignError, match=rf"controller poles with positive real part .* at "
                                                  rf"Ts = {Ts:g} s grow by {growth}per sample"):
                discretise(tf, Ts, aw_roots=[-0.01, -0.02])
        else:
            dc = discretise(tf, Ts, aw_roots=[-0.01, -0.02])
            assert np.all(np.isfinite(dc.Ge)) and np.max(np.abs(np.r_[dc.Phi[0], dc.Gv])) < 1e16
    assert MAX_GROWTH == 36.0 and growth_per_sample([-1.0, 2.0, 3 + 1j, 3 - 1j], 2.0) == 16.0


def test_anti_windup_roots_and_periods_that_leave_no_controller_are_refused():
    """A probe's finds: aw_roots with a NaN gave a controller of NaNs, a text a raw ValueError;
    Ts = 1e-15 s gave N(z) = 0, a controller that does nothing, without a word. Each is now a
    DesignError naming discretise; a short but sound period still discretises exactly."""
    import re
    import pytest
    from pyid.errors import DesignError
    for aw, said in (([float("nan"), -1.0], "aw_roots must be 2 finite stable"),
                     ("x", "aw_roots must be 2 finite stable"), ([[-1.0, -2.0]], "aw_roots must be 2 finite"),
                     ([-1.0], "anti-windup roots .* must be 2 stable"), ([-1.0, 0.5], "anti-windup roots .* must be 2 stable"),
                     ([-1 + 1j, -2.0], "aw_roots: roots .* are not closed under conjugation")):
        with pytest.raises(DesignError, match=f"^discretise: {said}"):
            discretise(CTRL, 1.0, aw_roots=aw)
    for Ts in (1e-15, 1e-12, 1e-300):
        with pytest.raises(DesignError, match=re.escape(f"discretise: Ts = {Ts:g} s is too short for the controller's poles")):
            discretise(CTRL, Ts)
    Ts = 1e-4                                    # |p| Ts ~ 1e-6: still the exact ZOH equivalent
    dc = discretise(CTRL, Ts)
    num, den = sig.cont2discrete((CTRL.q, CTRL.p), Ts, method="zoh")[:2]
    ref = sig.lfilter(np.ravel(num) / den[0], den / den[0], np.ones(50))
    u = []
    for _ in range(50):
        u.append(dc.step(1.0, 0.0))
    assert np.max(np.abs(np.array(u) - ref)) <= 1e-9 * np.max(np.abs(ref)) and np.any(ref != 0)


def test_a_controller_whose_zoh_equivalent_rounds_to_zero_is_named_for_its_gain():
    """phi/mu = 1e36: the ZOH equivalent rounded to zero and the message blamed the period
    ('Ts = 1 s is too short ... |p| Ts down to 0.003 (below 1e-09)'), a contradiction (a probe's
    find). It names the gain now."""
    import pytest
    from pyid.errors import DesignError
    C = lq_design([1, 1 / 300], [-2 / 300], 1e-30, 1e6, -0.003)
    with pytest.raises(DesignError, match=r"^discretise: the ZOH equivalent of q/p at Ts = 1 s is zero .*: the "
                                          r"controller does nothing; its gain is below a double's resolution"):
        discretise(C, 1.0)
