"""What a user would do instead of the dual-YK scheme: direct identification on closed-loop data.

Pure math: arrays in, models out, no I/O. Every method takes the sampled record of one loop
(u: the applied input, held over [t_k, t_k+1); y: the measured output at t_k; deviations, period
Ts) and ignores that it was taken in closed loop, as a naive user would. Each returns a
continuous first-order model K / (tau s + 1) as :class:`pyid.yk.Model` (a = s + 1/tau monic,
b = K/tau), so that it can be compared with the dual-YK models with the same yardsticks.

Methods, and what is a library and what is written here:

* :func:`arx` -- direct ARX(1, 1) least squares, y_k + a1 y_{k-1} = b1 u_{k-1} + e_k.
  Written here: the regression is two columns and one ``numpy.linalg.lstsq`` call; no library
  adds anything, and writing it keeps the sample alignment (one-sample delay of the ZOH plant)
  explicit. With noise that is not white (or in closed loop with any noise) it is biased.
* :func:`output_error` -- direct output error by prediction-error minimisation: the simulated
  output of K/(tau s + 1) (ZOH-exact, ``scipy.signal.lfilter``) fitted to y by
  ``scipy.optimize.least_squares``, started from the ARX model. The optimiser is scipy's; the
  residual and the parametrisation (K, ln tau, stable by construction) are written here.
* :func:`subspace` -- N4SID/PO-MOESP subspace identification with the registry package
  ``nfoursid`` (library: the block Hankel matrices, the QR and SVD, the state-space fit). Written
  here: the order selection (nfoursid only plots the singular values): the order with the
  largest ratio between consecutive singular values, up to ``max_order``; and one override,
  :class:`_EconomyNFourSID`: nfoursid 1.0.2 takes a *full* SVD of the (block rows x N)
  observability estimate, whose N x N right factor costs seconds on a 3000-sample record; the
  override takes the economy SVD, which has the same leading singular triplets (the only ones
  the state-space fit uses); and its block Hankel matrices are built at once
  (:func:`block_hankel`, the same arrays). A test checks it against the stock class. PO-MOESP treats the
  future inputs as exogenous; in closed loop they are correlated with past noise through the
  controller, so on closed-loop records it is biased (on the paper records its order-1 model has
  an unstable pole and is reported as failed, not fitted).

Not here: the two-stage and indirect closed-loop methods (which use the known controller).

Conversion to continuous time (written here, scipy.linalg for the matrix logarithm; python-control
0.10 samples, c2d, but has no inverse of ZOH sampling): a discrete
model from ZOH-sampled data is converted by the exact inverse of ZOH sampling, the matrix
logarithm of [[A, B], [0, 1]] (:func:`d2c_zoh`); for a first-order model this is
tau = -Ts / ln(-a1), K = b1 / (1 + a1), the same formula. A model of higher order is then reduced
to first order by matching the DC gain and the first time moment tau = -G'(0)/G(0), the same
reduction as the nominal model of :mod:`pyid.linearize`. A discrete pole that has no real
continuous equivalent (negative real, or outside the unit circle) is an error, never a silent fit.
"""
from __future__ import annotations

import sys
import types
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize

from . import lti
from .errors import IdentificationError
from .yk import Model

__all__ = ["BaselineError", "Baseline", "first_order_model", "gain_tau", "d2c_zoh",
           "reduce_first_order", "arx", "output_error", "subspace", "select_order",
           "identify_baselines"]


class BaselineError(IdentificationError):
    """A baseline identification gave no usable continuous first-order model."""


@dataclass(frozen=True)
class Baseline:
    """One baseline's result: the first-order model and the order identified before reduction."""
    method: str
    model: Model
    order: int
    note: str = ""

    @property
    def gain(self) -> float:
        return self.model.gain

    @property
    def tau(self) -> float:
        return gain_tau(self.model)[1]


def first_order_model(K: float, tau: float) -> Model:
    """K / (tau s + 1) as Model(a = [1, 1/tau], b = [K/tau])."""
    if not (np.isfinite(K) and np.isfinite(tau) and tau > 0):
        raise BaselineError(f"first-order model needs finite K and tau > 0, got K={K}, tau={tau}")
    return Model(np.array([1.0, 1.0 / tau]), np.array([K / tau]))


def gain_tau(model: Model) -> tuple[float, float]:
    """(K, tau) of a first-order model b0 / (s + a0)."""
    if model.a.size != 2 or model.b.size != 1:
        raise BaselineError(f"model {model.b}/{model.a} is not first order K/(tau s + 1)")
    return float(model.b[0] / model.a[1]), float(1.0 / model.a[1])


def _check(u, y, name="record"):
    u, y = np.asarray(u, float), np.asarray(y, float)
    if u.shape != y.shape or u.ndim != 1 or u.size < 10:
        raise BaselineError(f"{name}: u, y must be 1-D of equal length >= 10, got {u.shape}, {y.shape}")
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(y))):
        raise BaselineError(f"{name}: u or y contains NaN or inf")
    return u, y


def d2c_zoh(A, B, C, D, Ts: float):
    """Continuous (Ac, Bc, C, D) whose ZOH sampling at Ts is (A, B, C, D): the matrix logarithm.

    expm([[Ac, Bc], [0, 0]] Ts) = [[A, B], [0, I]], so [[Ac, Bc], [0, 0]] = logm(...) / Ts.
    Raises BaselineError when A has an eigenvalue on the closed negative real axis or outside
    the unit circle (no real, stable continuous equivalent).
    """
    A, B = np.atleast_2d(np.asarray(A, float)), np.asarray(B, float).reshape(len(A), -1)
    n, m = A.shape[0], B.shape[1]
    ev = np.linalg.eigvals(A)
    bad = [z for z in ev if abs(z) >= 1.0 or (abs(z.imag) <= 1e-12 * max(1.0, abs(z)) and z.real <= 0)]
    if bad:
        raise BaselineError(f"discrete A has eigenvalue(s) {np.round(bad, 6)} with no stable real "
                            "continuous ZOH equivalent")
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:], M[n:, n:] = A, B, np.eye(m)
    L = scipy.linalg.logm(M)
    if np.max(np.abs(np.imag(L))) > 1e-9 * max(1.0, np.max(np.abs(L))):
        raise BaselineError(f"matrix logarithm of the discrete model is not real (eigenvalues {ev})")
    L = np.real(L) / Ts
    return L[:n, :n], L[:n, n:], np.atleast_2d(np.asarray(C, float)), np.atleast_2d(np.asarray(D, float))


def reduce_first_order(Ac, Bc, C, D) -> Model:
    """K / (tau s + 1) with the DC gain G(0) and first moment tau = -G'(0)/G(0) of (Ac, Bc, C, D)."""
    if np.any(np.linalg.eigvals(Ac).real >= 0):
        raise BaselineError(f"continuous model is not stable (eigenvalues {np.linalg.eigvals(Ac)})")
    AiB = np.linalg.solve(Ac, Bc)
    K = float(-(C @ AiB).item() + np.asarray(D).item())
    dG0 = float(-(C @ np.linalg.solve(Ac, AiB)).item())
    if K == 0:
        raise BaselineError("identified model has zero DC gain")
    tau = -dG0 / K
    if not tau > 0:
        raise BaselineError(f"identified model has a first-moment time constant {tau:.4g} <= 0")
    return first_order_model(K, tau)


def _discrete_first_order(a1: float, b1: float, Ts: float) -> Model:
    """Exact ZOH inverse of y_k + a1 y_{k-1} = b1 u_{k-1} (the 1x1 case of :func:`d2c_zoh`)."""
    z = -a1
    if not 0.0 < z < 1.0:
        raise BaselineError(f"discrete pole {z:.6g} of the first-order model is not in (0, 1): no "
                            "stable first-order continuous equivalent")
    return first_order_model(b1 / (1.0 - z), -Ts / np.log(z))


def arx(u, y, Ts: float) -> Baseline:
    """Direct ARX(1,1): least squares of y_k = -a1 y_{k-1} + b1 u_{k-1} (see the module)."""
    u, y = _check(u, y, "ARX")
    X = np.column_stack([-y[:-1], u[:-1]])
    norms = np.sqrt(np.sum(X ** 2, axis=0))
    if np.any(norms == 0):
        raise BaselineError("ARX: u or y is identically zero")
    theta = np.linalg.lstsq(X / norms, y[1:], rcond=None)[0] / norms
    return Baseline("direct ARX(1,1) least squares", _discrete_first_order(theta[0], theta[1], Ts), 1)


def _oe_sim(theta, u, Ts):
    K, tau = theta[0], np.exp(theta[1])
    z = np.exp(-Ts / tau)
    return lti.lfilter([0.0, K * (1.0 - z)], [1.0, -z], u)      # scipy.signal.lfilter's numbers


def output_error(u, y, Ts: float, init: Model | None = None) -> Baseline:
    """Direct output error: min over (K, tau) of sum (y - G u)^2, G = K/(tau s+1) ZOH-exact,
    from rest; started from ``init`` (default: the ARX model)."""
    u, y = _check(u, y, "output error")
    start = arx(u, y, Ts).model if init is None else init
    K0, tau0 = gain_tau(start)
    res = scipy.optimize.least_squares(lambda th: _oe_sim(th, u, Ts) - y, [K0, np.log(tau0)],
                                       method="lm", xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=2000)
    if not res.success:
        raise BaselineError(f"output error: the optimiser did not converge: {res.message}")
    K, tau = float(res.x[0]), float(np.exp(res.x[1]))
    return Baseline("direct output error (PEM, from ARX)", first_order_model(K, tau), 1)


def select_order(singular_values, max_order: int) -> int:
    """The order n in 1..max_order with the largest ratio s_n / s_{n+1} (a zero s_{n+1}: infinite)."""
    s = np.asarray(singular_values, float)
    top = min(max_order, s.size - 1)
    if top < 1:
        raise BaselineError(f"order selection needs at least 2 singular values, got {s.size}")
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = np.where(s[1:top + 1] > 0, s[:top] / s[1:top + 1], np.inf)
    return int(np.argmax(ratios)) + 1


class _NotImported(types.ModuleType):
    """Stand-in for matplotlib or pandas while nfoursid is imported: every attribute is another
    stand-in (its annotations and class bodies read them); replaced by a :class:`_Lazy` module
    right after the import."""

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return _NotImported(f"{self.__name__}.{name}")


class _Lazy(types.ModuleType):
    """The module of this name, imported when an attribute is first read (nfoursid's plotting
    and DataFrame methods, which the baselines never call, still work for a user who calls them)."""

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        import importlib
        return getattr(importlib.import_module(self.__name__), name)


_STUBBED = ("matplotlib", "matplotlib.pyplot", "matplotlib.figure", "pandas")


def _import_nfoursid():
    """nfoursid's modules import matplotlib.pyplot (about 0.5 s) and pandas (about 0.3 s) at
    their top, for plotting and DataFrame methods that the baselines never call (the records go
    in as numpy arrays, :class:`_EconomyNFourSID`). Those that are not loaded yet are imported as
    stand-ins, removed from ``sys.modules`` at once and, in nfoursid's modules, replaced by
    :class:`_Lazy` modules (a later ``import pandas`` is the real one, and so is nfoursid's use
    of it)."""
    if "nfoursid.nfoursid" in sys.modules:
        return
    stand_ins = {m: _NotImported(m) for m in _STUBBED if m not in sys.modules}
    if "matplotlib" in sys.modules:            # its submodules resolve through the real package
        stand_ins = {m: v for m, v in stand_ins.items() if not m.startswith("matplotlib")}
    sys.modules.update(stand_ins)
    try:
        import nfoursid.nfoursid  # noqa: F401
    finally:
        for m, mod in stand_ins.items():
            if sys.modules.get(m) is mod:
                del sys.modules[m]
        for name, mod in list(sys.modules.items()):
            if name == "nfoursid" or name.startswith("nfoursid."):
                for key, val in list(vars(mod).items()):
                    if isinstance(val, _NotImported):
                        setattr(mod, key, _Lazy(val.__name__))


def block_hankel(matrix: np.ndarray, num_block_rows: int) -> np.ndarray:
    """nfoursid's ``Utils.block_hankel_matrix`` (column j: rows j .. j + num_block_rows - 1 of
    ``matrix``, flattened row by row), the same array, built at once instead of column by column
    (36 000 Python-level copies on a paper run's records)."""
    m = np.asarray(matrix, dtype=float)
    win = np.lib.stride_tricks.sliding_window_view(m, (num_block_rows, m.shape[1]))[:, 0]
    return np.ascontiguousarray(win.reshape(win.shape[0], -1).T)


def _economy_nfoursid():
    _import_nfoursid()
    from nfoursid.nfoursid import NFourSID
    from nfoursid.utils import Decomposition, Utils

    class _EconomyNFourSID(NFourSID):
        """NFourSID with the economy SVD in the observability decomposition (see the module),
        on a DataFrame or on any mapping of column name to numpy array (pandas is not needed)."""

        def _set_input_output_data(self, data):
            def columns(names, what):
                x = np.column_stack([np.asarray(data[c], dtype=float) for c in names]) \
                    if names else np.zeros((len(data[self.y_columns[0]]), 0))
                if np.isnan(x).any():
                    raise ValueError(f"{what} data cannot contain nulls")
                return x
            self.u_array = columns(self.u_columns, "Input")
            self.y_array = columns(self.y_columns, "Output")
            self.u_dim, self.y_dim = self.u_array.shape[1], self.y_array.shape[1]

        def subspace_identification(self):
            # nfoursid 1.0.2's, with the block Hankel matrices built at once (block_hankel)
            k = self.num_block_rows
            u_hankel, y_hankel = block_hankel(self.u_array, k), block_hankel(self.y_array, k)
            self._u_and_y = np.concatenate([u_hankel, y_hankel])
            u_instrumental_y = np.concatenate([u_hankel[:, k:], u_hankel[:, :-k], y_hankel[:, :-k],
                                               y_hankel[:, k:]])
            r = np.linalg.qr(u_instrumental_y.T, mode="reduced")[1].T
            y_rows, u_rows = self.y_dim * k, self.u_dim * k
            self.R32 = r[-y_rows:, u_rows:-y_rows]
            self.R22 = r[u_rows:-y_rows, u_rows:-y_rows]
            self.R32_decomposition = Utils.eigenvalue_decomposition(self.R32)

        def _get_observability_matrix_decomposition(self) -> Decomposition:
            if getattr(self, "_u_and_y", None) is None:      # the same for every rank: once
                self._u_and_y = np.concatenate([block_hankel(self.u_array, self.num_block_rows),
                                                block_hankel(self.y_array, self.num_block_rows)])
            observability = self.R32 @ np.linalg.pinv(self.R22) @ self._u_and_y
            uu, s, vh = np.linalg.svd(observability, full_matrices=False)
            r = self.x_dim
            return Decomposition(uu[:, :r], np.diag(s[:r]), vh[:r, :])

    return _EconomyNFourSID


class _Subspace:
    """N4SID (nfoursid, PO-MOESP instruments) done once on a record; :meth:`fit` per order."""

    def __init__(self, u, y, block_rows: int = 8, max_order: int = 4):
        u, y = _check(u, y, "subspace")
        if block_rows < 2:
            raise BaselineError(f"subspace: block_rows must be >= 2, got {block_rows}")
        self.block_rows, self.max_order = block_rows, max_order
        self.sid = _economy_nfoursid()({"u": u, "y": y}, output_columns=["y"],
                                       input_columns=["u"], num_block_rows=block_rows)
        self.sid.subspace_identification()
        self.singular_values = np.diagonal(self.sid.R32_decomposition.eigenvalues).copy()

    def fit(self, order: int | None, Ts: float) -> Baseline:
        """Model of the given order, or of the selected one (None); continuous, first order."""
        if order is not None and not 1 <= order < self.block_rows:
            raise BaselineError(f"subspace: order must be in 1..{self.block_rows - 1}, got {order}")
        n = select_order(self.singular_values, self.max_order) if order is None else int(order)
        ss, _ = self.sid.system_identification(rank=n)
        model = reduce_first_order(*d2c_zoh(ss.a, ss.b, ss.c, ss.d, Ts))
        notes = [f"order {n} selected"] if order is None else []
        if n > 1:
            notes.append("reduced to first order (DC gain, first moment)")
        name = ("subspace N4SID (nfoursid), selected order" if order is None
                else f"subspace N4SID (nfoursid), order {n} (fixed)")
        return Baseline(name, model, n, "; ".join(notes))


def subspace(u, y, Ts: float, order: int | None = None, block_rows: int = 8,
             max_order: int = 4) -> Baseline:
    """N4SID of the given order, or of the order selected from the singular values
    (``order=None``), converted to continuous time and reduced to first order."""
    return _Subspace(u, y, block_rows, max_order).fit(order, Ts)


def identify_baselines(u, y, Ts: float) -> list:
    """Every baseline on one record: [(method, Baseline or None, error text)]. A method that
    fails on this record does not raise: its failure is returned for its row of the table."""
    errors = (BaselineError, np.linalg.LinAlgError, ValueError)
    out = []
    try:
        ax = arx(u, y, Ts)
        out.append((ax.method, ax, ""))
    except errors as exc:
        ax = None
        out.append(("direct ARX(1,1) least squares", None, f"{type(exc).__name__}: {exc}"))
    try:
        oe = output_error(u, y, Ts, init=ax.model if ax else None)
        out.append((oe.method, oe, ""))
    except errors as exc:
        out.append(("direct output error (PEM, from ARX)", None, f"{type(exc).__name__}: {exc}"))
    try:
        sub = _Subspace(u, y)
    except errors as exc:
        sub = exc
    for order, name in ((1, "subspace N4SID (nfoursid), order 1 (fixed)"),
                        (None, "subspace N4SID (nfoursid), selected order")):
        try:
            if isinstance(sub, Exception):
                raise sub
            sb = sub.fit(order, Ts)
            out.append((sb.method, sb, ""))
        except errors as exc:
            out.append((name, None, f"{type(exc).__name__}: {exc}"))
    return out
