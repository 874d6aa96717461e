"""Online identifier block: the filters of (12)-(13) advanced over the record during the
co-simulation and n_R updated by recursive least squares, as the paper's recursive estimation did.

The block uses the filters of iteration 1 (the in-loop controller, the record's nominal model
and m3m4 approximated by it). The RLS is in information form: R_k = sum phi phi', f_k =
sum phi z_F; the estimate R_k^-1 f_k (Jacobi-scaled solve) is therefore exactly the batch least
squares of :func:`pyid.yk.estimate_nR` on the same samples, to rounding. The batch iterations of
the estimation then start from this estimate (``identify(..., initial_nR=...)``).

Two modes with the same estimate (to rounding, tests/test_identifier.py checks 1e-12):

* **batched** (default, ``block`` samples): every step only buffers (u_dev, y_meas); every
  ``block`` samples, and whenever ``n_R`` is read, the filter states are advanced over the
  buffered samples at once by the exact vectorised recursion of :func:`pyid.sampled.simulate_states`
  and R, f are updated by two matrix products;
* **per step** (``block=1``): the filters and R, f are advanced every step on plain floats.
"""
from __future__ import annotations

from operator import itemgetter, mul

import numpy as np
import scipy.linalg

from .checks import sampling_period
from .design import Controller
from .errors import IdentificationError
from .sampled import simulate_states
from .yk import Model, first_iteration_filters

__all__ = ["OnlineIdentifier"]

BLOCK = 1024         # samples per batched update (the estimate does not depend on it)


class OnlineIdentifier:
    """Co-simulation block: inputs u_dev and y_meas, publishes nothing; ``n_R`` on demand.

    Parameters
    ----------
    Ts : float
        Sampling period [s].
    in_loop : Controller
        The controller in the loop during the record.
    model : Model
        The record's nominal model.
    block : int, optional
        Samples buffered per batched filter update (default :data:`BLOCK`); 1: per-step mode.
    """
    inputs = ("u_dev", "y_meas")
    outputs = ()
    updates = False        # update() does nothing: the master may skip it

    def __init__(self, Ts: float, in_loop: Controller, model: Model, block: int = BLOCK):
        Ts = sampling_period(Ts, "OnlineIdentifier", IdentificationError)
        _, rf = first_iteration_filters(Ts, in_loop, model)
        self.Ts = Ts                         # its filters' period: run() checks it against its own
        self.rf = rf
        self.block = max(1, int(block))
        m = rf.Wy.shape[1] - 1
        self.n = 0
        self.xy = None
        if self.block > 1:
            self._R, self._f = np.zeros((m, m)), np.zeros(m)
            self._xy, self._xu = None, np.zeros(rf.fu.order)
            self._buf: list = []              # y_meas, u_dev of every step, flat
            self._pair = itemgetter("y_meas", "u_dev")
            self._full = 2 * self.block
            self._ey = rf.fy.Dd @ rf.Wy + rf.dy
            self._schur = (scipy.linalg.schur(rf.fy.Phi, output="real"),
                           scipy.linalg.schur(rf.fu.Phi, output="real"))
            self.output = self._buffer
            return
        # per step: plain floats (lists), no numpy allocation in the hot loop
        self._Py, self._Gy = rf.fy.Phi.tolist(), rf.fy.Gam.tolist()
        self._Pu, self._Gu = rf.fu.Phi.tolist(), rf.fu.Gam.tolist()
        self._Dy = rf.fy.Dd.tolist()
        self._WyT, self._WuT = rf.Wy.T.tolist(), rf.Wu.T.tolist()
        # direct term of y: the FOH basis has feed-through Dd, plus each filter's own direct term
        self._ey = (rf.fy.Dd @ rf.Wy + rf.dy).tolist()
        self._eu = rf.du.tolist()
        self.R = [[0.0] * m for _ in range(m)]
        self.f = [0.0] * m
        self.xu = [0.0] * rf.fu.order

    # -- batched mode ---------------------------------------------------------------------------
    def _buffer(self, k, t, s):
        buf = self._buf
        buf.extend(self._pair(s))
        if len(buf) >= self._full:
            self._advance()

    def _advance(self) -> None:
        """Advance the filters and R, f over the buffered samples (exact, vectorised)."""
        if not self._buf:
            return
        yu = np.array(self._buf).reshape(-1, 2)    # a flat list converts ten times faster
        self._buf = []
        y, u = yu[:, 0].copy(), yu[:, 1].copy()
        rf, fy, fu = self.rf, self.rf.fy, self.rf.fu
        if self._xy is None:                      # FOH filter at rest: see FilterBank.initial_state
            self._xy = -fy.Dd * y[0]
        Xy = simulate_states(fy.Phi, fy.Gam, y, self._xy, self._schur[0])
        Xu = simulate_states(fu.Phi, fu.Gam, u, self._xu, self._schur[1])
        self._xy = fy.Phi @ Xy[-1] + fy.Gam * y[-1]
        self._xu = fu.Phi @ Xu[-1] + fu.Gam * u[-1]
        out = Xy @ rf.Wy + Xu @ rf.Wu + np.outer(y, self._ey) + np.outer(u, rf.du)
        z, phi = out[:, 0], out[:, 1:]
        self._R += phi.T @ phi
        self._f += phi.T @ z
        self.n += y.size

    # -- per-step mode --------------------------------------------------------------------------
    def output(self, k, t, s):
        y, u = s["y_meas"], s["u_dev"]
        if self.xy is None:                       # FOH filter at rest: see FilterBank.initial_state
            self.xy = [-d * y for d in self._Dy]
        xy, xu = self.xy, self.xu
        out = [sum(map(mul, xy, wy)) + sum(map(mul, xu, wu)) + ey * y + eu * u
               for wy, wu, ey, eu in zip(self._WyT, self._WuT, self._ey, self._eu)]
        z, phi = out[0], out[1:]
        R, f = self.R, self.f
        for i, pi in enumerate(phi):
            Ri = R[i]
            for j, pj in enumerate(phi):
                Ri[j] += pi * pj
            f[i] += pi * z
        self.n += 1
        self.xy = [sum(map(mul, row, xy)) + g * y for row, g in zip(self._Py, self._Gy)]
        self.xu = [sum(map(mul, row, xu)) + g * u for row, g in zip(self._Pu, self._Gu)]

    def update(self, k, t, s):
        pass

    def normal_equations(self) -> tuple[np.ndarray, np.ndarray]:
        """(R, f) of the samples seen so far (batched mode: the buffer is processed first)."""
        if self.block > 1:
            self._advance()
            return self._R.copy(), self._f.copy()
        return np.array(self.R), np.array(self.f)

    @property
    def n_R(self) -> np.ndarray:
        """Current least-squares estimate of n_R (highest power first)."""
        R, f = self.normal_equations()
        d = np.sqrt(np.diag(R))
        if np.any(d == 0):
            return np.full(f.size, np.nan)
        return np.linalg.solve(R / np.outer(d, d), f / d) / d
