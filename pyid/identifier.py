"""Online identifier block: the filters of (12)-(13) advanced one sample per co-simulation step
and n_R updated by recursive least squares, as the paper's recursive estimation did.

The block uses the filters of iteration 1 (the in-loop controller, the record's nominal model
and m3m4 approximated by it). The RLS is in information form: R_k = sum phi phi', f_k =
sum phi z_F; the estimate R_k^-1 f_k (Jacobi-scaled solve) is therefore exactly the batch least
squares of :func:`pyid.yk.estimate_nR` on the same samples, to rounding. The batch iterations of
the estimation then start from this estimate (``identify(..., initial_nR=...)``).
"""
from __future__ import annotations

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
        self.Phi_y, self.Gam_y, self.Dd_y = rf.fy.Phi, rf.fy.Gam, rf.fy.Dd
        self.Phi_u, self.Gam_u = rf.fu.Phi, rf.fu.Gam
        self.Wy, self.Wu, self.dy, self.du = rf.Wy, rf.Wu, rf.dy, rf.du
        m = rf.Wy.shape[1] - 1
        self.R = np.zeros((m, m))
        self.f = np.zeros(m)
        self.n = 0
        self.xy = None
        self.xu = np.zeros(rf.fu.order)

    def output(self, k, t, s):
        y, u = s["y_meas"], s["u_dev"]
        if self.xy is None:                       # FOH filter at rest: see FilterBank.initial_state
            self.xy = -self.Dd_y * y
        out = (self.xy + self.Dd_y * y) @ self.Wy + self.xu @ self.Wu + self.dy * y + self.du * u
        phi = out[1:]
        self.R += np.outer(phi, phi)
        self.f += phi * out[0]
        self.n += 1
        self.xy = self.Phi_y @ self.xy + self.Gam_y * y
        self.xu = self.Phi_u @ self.xu + self.Gam_u * u

    def update(self, k, t, s):
        pass

    @property
    def n_R(self) -> np.ndarray:
        """Current least-squares estimate of n_R (highest power first)."""
        d = np.sqrt(np.diag(self.R))
        if np.any(d == 0):
            return np.full(self.f.size, np.nan)
        return np.linalg.solve(self.R / np.outer(d, d), self.f / d) / d
