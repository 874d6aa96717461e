"""The online identifier block equals the batch least squares on the same record."""
import numpy as np

from pyid import yk
from pyid.cosim import run
from pyid.identifier import OnlineIdentifier

from test_yk import CTRL, NOMINAL, record


class Replay:
    """Feeds a recorded loop into the master, sample by sample."""
    inputs = ()
    outputs = ("u_dev", "y_meas")

    def __init__(self, rec):
        self.u, self.y = rec.u.tolist(), rec.y_meas.tolist()

    def output(self, k, t, s):
        s["u_dev"], s["y_meas"] = self.u[k], self.y[k]

    def update(self, k, t, s):
        pass


def test_online_equals_batch_least_squares():
    rec = record(1.0, noise_sigma=0.1, seed=3)
    online = OnlineIdentifier(1.0, CTRL, NOMINAL)
    run([Replay(rec), online], rec.u.size, 1.0, progress=False)
    m3m4, rf = yk.first_iteration_filters(1.0, CTRL, NOMINAL)
    target, X, exc = rf.batch(rec.u, rec.y_meas)
    batch = yk.estimate_nR(target, X, 0.05, exc)
    assert np.max(np.abs(online.n_R - batch) / np.abs(batch)) < 1e-8
    # and the iterations started from it reproduce the batch iterations
    a = yk.identify(rec.u, rec.y_meas, 1.0, CTRL, NOMINAL, iterations=4)
    b = yk.identify(rec.u, rec.y_meas, 1.0, CTRL, NOMINAL, iterations=4, initial_nR=online.n_R)
    assert np.allclose(a.model.coefficients(), b.model.coefficients(), rtol=1e-8)
