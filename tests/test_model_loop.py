"""The vectorised model loop equals the step-by-step loop, with and without saturation."""
import numpy as np
import pytest

from pyid.controller import discretise
from pyid.design import lq_design
from pyid.model_loop import plant_ss, simulate_loop

A, B = [1, 1 / 300], [-2 / 300]
CTRL = lq_design([1, 1 / 450], [-1.2 / 450], 1.0, 200.0, -0.01)


def stepwise(ctrl, r, noise):
    Phi, Gam, C, _ = plant_ss(A, B, 1.0)
    ctrl.reset()
    x = np.zeros(Phi.shape[0]); y, u = [], []
    for k in range(r.size):
        y.append(C @ x); u.append(ctrl.step(r[k], y[-1] + noise[k])); x = Phi @ x + Gam * u[-1]
    return np.array(y), np.array(u)


@pytest.mark.parametrize("limits", [(-np.inf, np.inf), (-1.5, 0.8), (-0.3, 0.3)])
def test_vectorised_equals_stepwise(limits):
    r = np.where(np.arange(3000) >= 100, 3.0, 0.0)
    noise = np.random.default_rng(2).normal(0, 0.05, r.size)
    rec = simulate_loop(A, B, discretise(CTRL, 1.0, *limits), r, 1.0, noise)
    y, u = stepwise(discretise(CTRL, 1.0, *limits), r, noise)
    assert np.max(np.abs(rec.y - y)) < 1e-9 and np.max(np.abs(rec.u - u)) < 1e-9
    assert rec.u.min() >= limits[0] and rec.u.max() <= limits[1]


def test_several_saturated_stretches_equal_stepwise():
    """A profile that saturates the valve at every step: the loop goes back to the linear
    simulation after each saturated stretch (model_loop.RESUME_AFTER) and still is the
    step-by-step loop."""
    k = np.arange(4000)
    r = np.select([k < 100, k < 1200, k < 2300, k < 3200], [0.0, 3.0, -2.0, 4.0], -1.0)
    limits = (-0.4, 0.4)
    rec = simulate_loop(A, B, discretise(CTRL, 1.0, *limits), r, 1.0)
    y, u = stepwise(discretise(CTRL, 1.0, *limits), r, np.zeros(r.size))
    sat = (np.abs(u) >= 0.4 - 1e-12).astype(int)
    assert np.count_nonzero(np.diff(sat) == 1) >= 4           # four separate saturated stretches
    assert np.max(np.abs(rec.y - y)) < 1e-9 and np.max(np.abs(rec.u - u)) < 1e-9


def test_many_saturated_stretches_cost_linear_work(monkeypatch):
    """After each saturated stretch the linear simulation goes on in growing windows, not over
    the whole rest of the record: the samples simulated at once stay O(N) however many
    stretches there are (a count of work, not a timing)."""
    import pyid.model_loop as ml
    done = []
    real = ml.simulate_states
    monkeypatch.setattr(ml, "simulate_states", lambda A, B, v, *a: done.append(len(v)) or real(A, B, v, *a))
    k = np.arange(40000)
    r = np.where((k // 500) % 2 == 1, 0.6, -0.6)
    limits = (-0.4, 0.4)
    rec = ml.simulate_loop(A, B, discretise(CTRL, 1.0, *limits), r, 1.0)
    y, u = stepwise(discretise(CTRL, 1.0, *limits), r, np.zeros(r.size))
    assert len(done) > 80 and sum(done) - r.size <= 2 * r.size     # 80 stretches, ~linear work
    assert np.max(np.abs(rec.u - u)) < 1e-9


@pytest.mark.filterwarnings("error")
def test_a_loop_the_controller_destabilises_is_the_stepwise_loop_without_warnings():
    """A model of the wrong sign under the controller: its linear stretch grows without bound
    (the record-long vectorised stretch overflowed and numpy's RuntimeWarnings reached the
    user's stderr, from the comparison's loop gaps). The samples kept are those before u leaves
    the valve range, so the loop is still the step-by-step one, with and without a valve that
    holds it."""
    global A, B
    keep = A, B
    A, B = [1, 1 / 300], [2 / 300]                # the sign flipped: a positive feedback loop
    try:
        r = np.where(np.arange(6000) >= 100, 3.0, 0.0)
        rec = simulate_loop(A, B, discretise(CTRL, 1.0, -0.3, 0.3), r, 1.0)
        y, u = stepwise(discretise(CTRL, 1.0, -0.3, 0.3), r, np.zeros(r.size))
        assert np.all(np.isfinite(rec.y)) and np.max(np.abs(rec.y - y)) < 1e-9 * np.max(np.abs(y))
        assert np.array_equal(rec.u, u) and set(np.round(u[200:], 12)) <= {-0.3, 0.3}
        # no valve: the loop diverges, past a double's range within the record; it is the
        # step-by-step loop as long as that is finite
        r = np.where(np.arange(40000) >= 100, 3.0, 0.0)
        with np.errstate(over="ignore", invalid="ignore"):
            y, u = stepwise(discretise(CTRL, 1.0, -np.inf, np.inf), r, np.zeros(r.size))
        rec = simulate_loop(A, B, discretise(CTRL, 1.0, -np.inf, np.inf), r, 1.0)
        fin = np.isfinite(y) & (np.abs(y) < 1e100)
        assert fin.sum() > 5000 and not np.all(np.isfinite(rec.y))
        assert np.allclose(rec.y[fin], y[fin], rtol=1e-6, atol=1e-9)
    finally:
        A, B = keep
