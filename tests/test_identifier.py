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


def rel(a, b):
    """Norm-wise relative difference of two estimates: max |a - b| / max |b|."""
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


class Probe:
    """Reads n_R of both identifiers at the end of every block of the batched one."""
    inputs, outputs = (), ()

    def __init__(self, batched, per_step, block):
        self.batched, self.per_step, self.block, self.worst, self.checked = batched, per_step, block, 0.0, 0

    def output(self, k, t, s):
        if (k + 1) % self.block == 0 or k == 1999:
            a, b = self.batched.n_R, self.per_step.n_R
            self.worst = max(self.worst, rel(a, b))
            self.checked += 1

    def update(self, k, t, s):
        pass


def test_batched_identifier_equals_per_step_at_every_block_end():
    """The batched filter update gives the per-step estimate to 1e-12 (norm-wise, relative) at
    every block end and at the end of the record, in the middle of a block."""
    rec = record(1.0, noise_sigma=0.1, seed=5)
    n = 2000
    batched = OnlineIdentifier(1.0, CTRL, NOMINAL, block=300)
    per_step = OnlineIdentifier(1.0, CTRL, NOMINAL, block=1)
    probe = Probe(batched, per_step, 300)
    run([Replay(rec), per_step, batched, probe], n, 1.0, progress=False)
    assert probe.checked == n // 300 + 1
    assert probe.worst < 1e-12
    Rb, fb = batched.normal_equations()
    Rs, fs = per_step.normal_equations()
    assert rel(Rb, Rs) < 1e-11 and rel(fb, fs) < 1e-11
    # a block size that is not a divisor, and the default, read only at the end
    for block in (7, None):
        other = OnlineIdentifier(1.0, CTRL, NOMINAL, **({} if block is None else {"block": block}))
        run([Replay(rec), other], n, 1.0, progress=False)
        assert rel(other.n_R, per_step.n_R) < 1e-12
