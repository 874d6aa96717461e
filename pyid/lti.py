"""The few scipy.signal routines the toolchain uses, without importing scipy.signal.

``import scipy.signal`` takes 0.5-1 s (it imports scipy.stats, scipy.interpolate, ...: half the
import time of a run) for five small functions. They are here, written as scipy 1.17 computes
them for the single-input single-output float systems of this package (same operations in the
same order, so the same floats; tests/test_lti.py compares them with scipy.signal bit for bit):

* :func:`tf2ss`, :func:`ss2tf`: controller canonical form and back;
* :func:`cont2discrete`: exact discretisation, ``"zoh"`` and ``"foh"`` (state space or transfer
  function);
* :func:`lfilter`: the compiled core of ``scipy.signal.lfilter`` for 1-D float arrays, loaded
  from scipy's extension module file without the scipy.signal package (when that fails, from
  the package).
"""
from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import sys

import numpy as np
import scipy.linalg

__all__ = ["tf2ss", "ss2tf", "cont2discrete", "lfilter"]

_SIGTOOLS = "scipy.signal._sigtools"


def _load_sigtools():
    """scipy.signal._sigtools (lfilter's C code) without running scipy/signal/__init__.py; it is
    registered under its name, so a later ``import scipy.signal`` uses this same module."""
    mod = sys.modules.get(_SIGTOOLS)
    if mod is not None:
        return mod
    try:
        import scipy
        folder = os.path.join(os.path.dirname(scipy.__file__), "signal")
        for suffix in importlib.machinery.EXTENSION_SUFFIXES:
            path = os.path.join(folder, "_sigtools" + suffix)
            if os.path.isfile(path):
                loader = importlib.machinery.ExtensionFileLoader(_SIGTOOLS, path)
                spec = importlib.util.spec_from_file_location(_SIGTOOLS, path, loader=loader)
                mod = importlib.util.module_from_spec(spec)
                loader.exec_module(mod)
                if not callable(getattr(mod, "_linear_filter", None)):
                    break
                sys.modules[_SIGTOOLS] = mod
                return mod
    except (ImportError, OSError, AttributeError):
        pass
    import scipy.signal._sigtools as mod               # the ordinary way
    return mod


_FILTER: list = []


def lfilter(b, a, x) -> np.ndarray:
    """``scipy.signal.lfilter(b, a, x)`` for 1-D float b, a (len(a) > 1) and a 1-D float x:
    the call lfilter makes for them, bit for bit."""
    if not _FILTER:
        _FILTER.append(_load_sigtools()._linear_filter)
    if type(b) is not np.ndarray:
        b = np.atleast_1d(b)
    if type(a) is not np.ndarray:
        a = np.atleast_1d(a)
    return _FILTER[0](b, a, np.asarray(x), -1)


def _trim_front(p: np.ndarray) -> np.ndarray:
    first = 0
    for c in p:
        if c != 0.0:
            break
        first += 1
    return p[first:]


def _normalize(num, den):
    """scipy.signal.normalize for a SISO float transfer function (num 1-D)."""
    den = np.atleast_1d(np.asarray(den))
    num = np.atleast_2d(np.asarray(num))
    if den.ndim != 1 or num.ndim != 2 or num.shape[0] != 1:
        raise ValueError("pyid.lti: SISO transfer functions only (1-D num and den)")
    if np.all(den == 0):
        raise ValueError("Denominator must have at least on nonzero element.")
    den = _trim_front(den)
    num, den = num / den[0], den / den[0]
    lead = 0
    for j in range(num.shape[-1]):
        if np.all(np.abs(num[:, j]) <= 1e-14):
            lead += 1
        else:
            break
    if lead:
        if lead == num.shape[1]:
            lead -= 1
        num = num[:, lead:]
    return num[0, :], den


def tf2ss(num, den):
    """Controller canonical state space (A, B, C, D) of num/den, as ``scipy.signal.tf2ss``."""
    num, den = _normalize(num, den)
    num = np.asarray([num], num.dtype)
    M, K = num.shape[1], len(den)
    if M > K:
        raise ValueError("Improper transfer function. `num` is longer than `den`.")
    num = np.hstack((np.zeros((num.shape[0], K - M), dtype=num.dtype), num))
    D = np.atleast_2d(num[:, 0])
    if K == 1:
        D = D.reshape(num.shape)
        return np.zeros((1, 1)), np.zeros((1, D.shape[1])), np.zeros((D.shape[0], 1)), D
    A = np.r_[-np.array([den[1:]]), np.eye(K - 2, K - 1)]
    B = np.eye(K - 1, 1)
    C = num[:, 1:] - np.outer(num[:, 0], den[1:])
    D = D.reshape((C.shape[0], B.shape[1]))
    return A, B, C, D


def ss2tf(A, B, C, D):
    """(num, den) of the single-input state space (A, B, C, D), as ``scipy.signal.ss2tf``."""
    A, B, C, D = (np.atleast_2d(np.asarray(M)) for M in (A, B, C, D))
    B, D = B[:, 0:1], D[:, 0:1]
    den = np.poly(A)
    nout = D.shape[0]
    type_test = A[:, 0] + B[:, 0] + C[0, :] + D + 0.0
    num = np.empty((nout, A.shape[0] + 1), type_test.dtype)
    for k in range(nout):
        num[k] = np.poly(A - np.dot(B, np.atleast_2d(C[k, :]))) + (D[k] - 1) * den
    return num, den


def cont2discrete(system, dt: float, method: str = "zoh"):
    """Exact discretisation of (A, B, C, D) or (num, den), as ``scipy.signal.cont2discrete``
    with ``method`` "zoh" or "foh"; returns (Ad, Bd, Cd, Dd, dt) or (num, den, dt)."""
    if len(system) == 2:
        sysd = cont2discrete(tf2ss(system[0], system[1]), dt, method=method)
        return ss2tf(sysd[0], sysd[1], sysd[2], sysd[3]) + (dt,)
    a, b, c, d = system
    if method == "zoh":
        em_upper = np.hstack((a, b))
        em_lower = np.hstack((np.zeros((b.shape[1], a.shape[0])), np.zeros((b.shape[1], b.shape[1]))))
        ms = scipy.linalg.expm(dt * np.vstack((em_upper, em_lower)))[:a.shape[0], :]
        return ms[:, 0:a.shape[1]], ms[:, a.shape[1]:], c, d, dt
    if method == "foh":
        n, m = a.shape[0], b.shape[1]
        em_upper = np.zeros((n + m, n + 2 * m))            # scipy.linalg.block_diag's result
        em_upper[:n, :n + m] = np.block([a, b]) * dt
        em_upper[n:, n + m:] = np.eye(m)
        em = np.block([[em_upper], [np.zeros((m, n + 2 * m))]])
        ms = scipy.linalg.expm(em)
        ms11, ms12, ms13 = ms[:n, 0:n], ms[:n, n:n + m], ms[:n, n + m:]
        return ms11, ms12 - ms13 + ms11 @ ms13, c, d + c @ ms13, dt
    raise ValueError(f"pyid.lti.cont2discrete: method must be 'zoh' or 'foh', got {method!r}")
