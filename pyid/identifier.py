"""Online identifier block: the filters of (12)-(13) advanced one sample per co-simulation step
and n_R updated by recursive least squares, as the paper's recursive estimation did.

The block uses the filters of iteration 1 (the in-loop controller, the record's nominal model
and m3m4 approximated by it). The RLS is in information form: R_k = sum phi phi', f_k =
sum phi z_F; the estimate R_k^-1 f_k (Jacobi-scaled solve) is therefore exactly the batch least
squares of :func:`pyid.yk.estimate_nR` on the same samples, to rounding. The batch iterations of
the estimation then start from this estimate (``identify(..., initial_nR=...)``).
"""
from __future__ import annotations

from operator import mul

import numpy as np

from .design import Controller
from .yk import Model, first_iteration_filters

__all__ = ["OnlineIdentifier"]


class OnlineIdentifier:
    """Co-simulation block: inputs u_dev and y_meas, publishes nothing; ``n_R`` on demand."""
    inputs = ("u_dev", "y_meas")
    outputs = ()

    def __init__(self, Ts: float, in_loop: Controller, model: Model):
        _, rf = first_iteration_filters(Ts, in_loop, model)
        self.rf = rf
        # per-step arithmetic on plain floats (lists), no numpy allocation in the hot loop
        self._Py, self._Gy = rf.fy.Phi.tolist(), rf.fy.Gam.tolist()
        self._Pu, self._Gu = rf.fu.Phi.tolist(), rf.fu.Gam.tolist()
        self._Dy = rf.fy.Dd.tolist()
        self._WyT, self._WuT = rf.Wy.T.tolist(), rf.Wu.T.tolist()
        # direct term of y: the FOH basis has feed-through Dd, plus each filter's own direct term
        self._ey = (rf.fy.Dd @ rf.Wy + rf.dy).tolist()
        self._eu = rf.du.tolist()
        m = rf.Wy.shape[1] - 1
        self.R = [[0.0] * m for _ in range(m)]
        self.f = [0.0] * m
        self.n = 0
        self.xy = None
        self.xu = [0.0] * rf.fu.order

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

    @property
    def n_R(self) -> np.ndarray:
        """Current least-squares estimate of n_R (highest power first)."""
        R, f = np.array(self.R), np.array(self.f)
        d = np.sqrt(np.diag(R))
        if np.any(d == 0):
            return np.full(f.size, np.nan)
        return np.linalg.solve(R / np.outer(d, d), f / d) / d
