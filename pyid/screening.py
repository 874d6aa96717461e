"""A grid of candidate designs predicted at once, each prediction with an error margin.

The redesign rules (:mod:`pyid.redesign`) design one LQ controller per observer root of a grid
(48 roots, for one or two weights) and predict each on the model loop, and under rule
``model_aware`` also on the validation model V. On the exact path a candidate costs about
1 ms: the design and its checks (:func:`pyid.design.lq_design`), the ZOH discretisation
(:func:`pyid.controller.discretise`), the loop simulations (:func:`pyid.model_loop.simulate_loop`),
the metrics. Most of it is the fixed cost of many small numpy calls.

Here a whole grid is computed together:

* the designs: the Sylvester matrix of a x + b y = m1 m2 is the same for every observer root,
  so one solve gives every controller; the checks of :func:`pyid.design.check_factors` (the
  Bezout gap in time-scaled coefficients, the loop's roots against the designed ones) are
  made for all at once;
* the ZOH discretisations: one stacked matrix exponential; every controller shares the
  anti-windup polynomial A(z) (the LQ poles), so only its input vectors differ;
* the unsaturated loop of each controller with a plant: from the eigen-decomposition of its
  loop matrix, the response to the reference record is a sum of first-order modal responses;
* the metrics (overshoot, settling) and J^Delta on the stacked records.

Every value comes with a margin. For a loop response it is 1e-7 of the sum of the magnitudes of
its modal terms, which is what rounding and cancellation act on. The margin is chosen from
measurements, not proven: the exact path and this one differ by at most 1 % of it on random
first-order models, and by 11 % of it on the worst higher-order case found (both tested). The
small-gain value is decided beyond 1e-8 of 1, a loop's stability beyond 1e-9 of 1 (and only from
a well-conditioned eigen-decomposition). A decision that the margin does not settle -- a
prediction within its margin of a bound, a settling time that a margin-wide change of the band
would move, a valve limit within reach, a loop matrix whose eigenvectors are ill conditioned
(the repeated observer root of a model of order 2 or more), a design check near its threshold
-- is not taken here: the rule evaluates that candidate on the exact path. The rule also
recomputes the candidate it chooses on the exact path, and checks that it agrees with the
screen; otherwise, and when the screen fails numerically, it searches the whole grid on the
exact path again. So the rule's choice and its predictions are those of the exact path, bit
for bit, while a first-order model's grid costs a fraction of it (``python -m pyid.bench``:
``redesign_screen_ratio``); a higher-order model's grid mostly goes to the exact path and costs
about the same as before.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from . import lti, poly
from .controller import MAX_GROWTH, _aw_polynomial, growth_per_sample
from .design import ROOT_TOL, _lq_poles
from .model_loop import plant_ss

__all__ = ["DesignGrid", "LoopGrid", "design_grid", "loop_grid", "step_values", "robustness_grid",
           "performance_errors", "MARGIN", "STATS"]

# margin of a loop response: MARGIN times the sum of the magnitudes of its modal terms
MARGIN = 1e-7
# a loop matrix whose eigenvector matrix has a larger condition number is left to the exact path
MAX_COND = 1e5
# a design whose Bezout gap (time-scaled) exceeds this is left to the exact path (threshold 1e-10)
MAX_GAP = 1e-12
# how often each path was taken (tests and the benchmark read it)
STATS = {"screened": 0, "exact": 0, "fallbacks": 0}


@dataclass(frozen=True)
class DesignGrid:
    """The controllers of one grid of observer roots (same model and weights), approximately.

    ``ok[j]``: the design of root -obs[j] certainly passes every check of
    :func:`pyid.design.lq_design` (else it is left to the exact path). ``p``, ``q``: the
    continuous controllers (rows, highest power first); ``Ge``, ``Gv``: the input vectors of
    each discrete controller, whose state matrix ``Pc`` (A(z) in companion form) they share."""
    obs: np.ndarray
    ok: np.ndarray
    p: np.ndarray
    q: np.ndarray
    Ge: np.ndarray
    Gv: np.ndarray
    Pc: np.ndarray
    u_min: float
    u_max: float


@dataclass(frozen=True)
class LoopGrid:
    """Unsaturated loop responses of some controllers of a grid with one plant.

    Rows follow ``idx`` (indices into the grid). ``y``, ``u``: the records; ``dy``, ``du``:
    their margins; ``rho``: the spectral radius of each loop matrix (NaN for a design that did
    not pass); ``sure``: its eigen-decomposition is well conditioned, so ``rho`` decides the
    loop's stability (beyond 1e-9 of 1); ``ok``: the record is the exact path's to within the
    margins (stable, well conditioned, the valve never within reach of its limits); otherwise
    the row is not to be used."""
    idx: np.ndarray
    y: np.ndarray
    u: np.ndarray
    dy: np.ndarray
    du: np.ndarray
    rho: np.ndarray
    ok: np.ndarray
    sure: np.ndarray


def _poly_rows(roots: np.ndarray) -> np.ndarray:
    """Rows of monic polynomials (highest power first) with the given rows of roots; real
    parts (the roots of a real matrix come in conjugate pairs)."""
    J, m = roots.shape
    c = np.zeros((J, m + 1), complex)
    c[:, 0] = 1.0
    for k in range(m):
        c[:, 1:k + 2] = c[:, 1:k + 2] - roots[:, k:k + 1] * c[:, 0:k + 1]
    return c.real


def _charpoly(A: np.ndarray) -> np.ndarray:
    """Characteristic polynomials of stacked square matrices (as np.poly of each)."""
    return _poly_rows(np.linalg.eigvals(A))


def _conv_rows(P: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Each row of P times the polynomial q."""
    out = np.zeros((P.shape[0], P.shape[1] + q.size - 1))
    for i, c in enumerate(q):
        out[:, i:i + P.shape[1]] += c * P
    return out


def _pad_rows(P: np.ndarray, n: int) -> np.ndarray:
    return np.concatenate([np.zeros((P.shape[0], n - P.shape[1])), P], axis=1) if P.shape[1] < n else P


def design_grid(a, b, mu: float, phi: float, obs, Ts: float, limits) -> DesignGrid | None:
    """Every LQ controller of the grid of observer roots -obs (each used n times) for the model
    b/a and the weights, with its ZOH discretisation; None when the grid is not for this path
    (an ill-conditioned Sylvester matrix, a model of order 0): the exact path decides then."""
    a, b = poly.as_poly(a), poly.as_poly(b)
    obs = np.asarray(obs, float)
    n = poly.degree(a)
    if n < 1 or poly.degree(b) >= n or poly.degree(b) < 0 or abs(a[0] - 1.0) > 1e-12:
        return None
    if not (mu > 0 and phi > 0 and np.all(obs > 0) and np.all(np.isfinite(obs))):
        return None
    sa = poly.mul([1.0, 0.0], a)
    try:
        d = _lq_poles(sa, b, float(mu), float(phi))
    except poly.PolynomialError:
        return None
    m2 = d / d[0]
    if not poly.is_hurwitz(m2):
        return None
    J = obs.size
    # m1 = (s + o)^n, c = m1 m2
    k = np.arange(n + 1)
    m1 = np.array([math.comb(n, i) for i in k], float) * obs[:, None] ** k
    c = _conv_rows(m1, m2)                                           # (J, 2n + 2)
    nx = ny = n + 1
    nrows = 2 * n + 2
    S = np.hstack([poly._conv_matrix(sa, nx, nrows), poly._conv_matrix(b, ny, nrows)])
    rhs = _pad_rows(c, nrows) - S[:, 0]
    S = S[:, 1:]
    if np.any(S[0]) or np.any(np.abs(rhs[:, 0]) > 1e-12 * np.maximum(1.0, np.max(np.abs(c), axis=1))):
        return None
    S, rhs = S[1:], rhs[:, 1:]
    cond = np.linalg.cond(S)
    if not np.isfinite(cond) or cond > 1e12:
        return None
    sol = np.linalg.solve(S, rhs.T).T
    pt = np.concatenate([np.ones((J, 1)), sol[:, :n]], axis=1)       # p~, monic, degree n
    q = sol[:, n:]                                                   # degree n
    p = np.concatenate([pt, np.zeros((J, 1))], axis=1)               # p = s p~
    # the checks of check_factors: the Bezout gap in sigma = T0 s, the loop's roots
    ap, bq = _conv_rows(pt, sa), _pad_rows(_conv_rows(q, b), nrows)
    T0 = poly.time_scale_of(a, b)
    w = T0 ** -(nrows - 1 - np.arange(nrows)).astype(float)
    top = np.maximum(np.max(np.abs(c * w), axis=1),
                     np.maximum(np.max(np.abs(ap * w), axis=1), np.max(np.abs(bq * w), axis=1)))
    gap = np.max(np.abs((ap + bq - c) * w), axis=1) / top
    cl = ap + bq
    comp = np.zeros((J, nrows - 1, nrows - 1))
    comp[:, 0, :] = -cl[:, 1:] / cl[:, :1]
    comp[:, np.arange(1, nrows - 1), np.arange(nrows - 2)] = 1.0
    got = np.linalg.eigvals(comp)                                    # (J, 2n + 1)
    designed = np.concatenate([np.repeat(-obs[:, None], n, axis=1),
                               np.broadcast_to(poly.roots(m2), (J, n + 1))], axis=1)
    miss = np.max(np.min(np.abs(got[:, :, None] - designed[:, None, :]), axis=1)
                  / np.abs(designed), axis=1)
    hurwitz = np.all(got.real < -1e-9 * np.abs(got), axis=1)
    # (a leading coefficient of q within 1e-14 of zero is trimmed by the exact path's ZOH)
    ok = ((gap <= MAX_GAP) & (miss <= ROOT_TOL / 10) & hurwitz & np.all(np.isfinite(sol), axis=1)
          & (np.abs(q[:, 0]) > 1e-13))
    # ZOH of q/p (controller canonical form, as pyid.lti.cont2discrete((q, p), Ts)), of the
    # designs that passed (a refused one can have fast unstable poles: its exponential overflows)
    m = n + 1
    A_z = _aw_polynomial(poly.roots(m2), float(Ts))
    Ge, Gv = np.full((J, m), np.nan), np.full((J, m), np.nan)
    rows = np.flatnonzero(ok)
    if rows.size:                  # discretise's refusal of too fast unstable controller poles
        cp = np.zeros((rows.size, m, m))
        cp[:, 0, :] = -p[rows, 1:] / p[rows, :1]
        cp[:, np.arange(1, m), np.arange(m - 1)] = 1.0
        with np.errstate(all="ignore"):
            growth = growth_per_sample(np.linalg.eigvals(cp), Ts)
        if np.any(np.abs(growth - MAX_GROWTH) <= 1e-9 * MAX_GROWTH):
            raise ValueError("a controller pole at discretise's growth limit: the exact path decides")
        fast = growth > MAX_GROWTH
        ok[rows[fast]] = False
        rows = rows[~fast]
    if rows.size:
        E = np.zeros((rows.size, m + 1, m + 1))
        E[:, 0, :m] = -p[rows, 1:]
        E[:, np.arange(1, m), np.arange(m - 1)] = 1.0
        E[:, 0, m] = 1.0
        with np.errstate(all="ignore"):
            ms = scipy.linalg.expm(E * Ts)
        fin = np.all(np.isfinite(ms.reshape(rows.size, -1)), axis=1)
        ok[rows[~fin]] = False
        rows, ms = rows[fin], ms[fin]
    if rows.size:
        Ad, Bd = ms[:, :m, :m], ms[:, :m, m]
        den = _charpoly(Ad)
        num = _charpoly(Ad - Bd[:, :, None] * q[rows, None, :]) - den
        num, den = num / den[:, :1], den / den[:, :1]
        Ge[rows], Gv[rows] = num[:, 1:], (A_z - den)[:, 1:]
        ok &= np.all(np.isfinite(Ge), axis=1) & np.all(np.isfinite(Gv), axis=1)
    Pc = np.zeros((m, m))
    Pc[:, 0] = -A_z[1:]
    Pc[:-1, 1:] = np.eye(m - 1)
    u_min, u_max = (float(x) for x in limits)
    return DesignGrid(obs, ok, p, q, Ge, Gv, Pc, u_min, u_max)


def loop_grid(g: DesignGrid, idx, a, b, r, Ts: float) -> LoopGrid:
    """The unsaturated loops of the controllers ``idx`` of ``g`` with the plant b/a on the
    reference record r, from rest (as :func:`pyid.model_loop.simulate_loop` while the valve
    is inside its range)."""
    idx = np.asarray(idx, int)
    r = np.asarray(r, float)
    K, N = idx.size, r.size
    y, u = np.zeros((K, N)), np.zeros((K, N))
    dy, du = np.full(K, np.inf), np.full(K, np.inf)
    rho, ok, sure = np.full(K, np.nan), np.zeros(K, bool), np.zeros(K, bool)
    use = g.ok[idx] if K else np.zeros(0, bool)          # the designs that passed only
    if not use.any() or not np.all(np.isfinite(r)):
        return LoopGrid(idx, y, u, dy, du, rho, ok, sure)
    Phi, Gam, C, _ = plant_ss(a, b, Ts)
    n_p, m = Phi.shape[0], g.Pc.shape[0]
    n = n_p + m
    Ge, Gv = g.Ge[idx], g.Gv[idx]
    A = np.zeros((K, n, n))
    A[:, :n_p, :n_p] = Phi
    A[:, :n_p, n_p] = Gam                                  # Gam Cc, Cc = e1
    A[:, n_p:, :n_p] = -Ge[:, :, None] * C[None, None, :]
    A[:, n_p:, n_p:] = g.Pc
    A[:, n_p:, n_p] += Gv
    B = np.zeros((K, n))
    B[:, n_p:] = Ge
    A[~use], B[~use] = np.eye(n), 0.0                   # placeholders, not used
    lam, V = np.linalg.eig(A)
    rho = np.where(use, np.max(np.abs(lam), axis=1), np.nan)
    # eigenvectors' conditioning, free of the states' units (rows equilibrated)
    cond = np.linalg.cond(V / np.linalg.norm(V, axis=2, keepdims=True))
    sure = use & np.isfinite(cond) & (cond <= MAX_COND)
    good = sure & (rho < 1.0 - 1e-9)
    beta = np.zeros((K, n), complex)
    beta[good] = np.linalg.solve(V[good], B[good].astype(complex)[:, :, None])[:, :, 0]
    cy = np.einsum("j,kji->ki", C.astype(complex), V[:, :n_p, :]) * beta       # (K, n)
    cu = V[:, n_p, :] * beta
    # every mode once: a conjugate pair as twice the real part of its upper member
    wt = np.where(lam.imag > 0, 2.0, np.where(lam.imag < 0, 0.0, 1.0))
    _responses(lam, wt * cy, wt * cu, r, y, u, dy, du, np.flatnonzero(good))
    inside = (np.max(u, axis=1) < g.u_max - du) & (np.min(u, axis=1) > g.u_min + du)
    ok = good & inside
    return LoopGrid(idx, y, u, dy, du, rho, ok, sure)


def _responses(lam, cy, cu, r, y, u, dy, du, rows) -> None:
    """The loop responses of ``rows``: each mode lambda by one first-order filter 1/(z - lambda)
    of the record (a conjugate pair by its upper member, with weight 2 in cy, cu), record by
    record (a record's samples stay in the cache). The margin bounds each filter's output by
    min(N, 1 / (1 - |lambda|)) max|r|."""
    one, onec = np.array([0.0, 1.0]), np.array([0.0, 1.0], complex)
    rc = r.astype(complex)
    N = r.size
    rmax = float(np.max(np.abs(r))) if N else 0.0
    for i in rows:
        basis, coef = [], []                  # y and u as coef @ basis
        sy = su = 0.0
        for lk, a_y, a_u in zip(lam[i].tolist(), cy[i].tolist(), cu[i].tolist()):
            if a_y == 0 and a_u == 0:
                continue
            if lk.imag == 0:
                basis.append(lti.lfilter(one, np.array([1.0, -lk.real]), r))
                coef.append((a_y.real, a_u.real))
            else:                             # Re(a h) = Re a Re h - Im a Im h
                h = lti.lfilter(onec, np.array([1.0, -lk]), rc)
                basis += [h.real, h.imag]
                coef += [(a_y.real, a_u.real), (-a_y.imag, -a_u.imag)]
            top = rmax * min(N, 1.0 / (1.0 - abs(lk)))
            sy += abs(a_y) * top
            su += abs(a_u) * top
        if basis:
            y[i], u[i] = np.array(coef).T @ np.array(basis)
        dy[i], du[i] = MARGIN * sy, MARGIN * su


def _settling_rows(tt: np.ndarray, E: np.ndarray, tol: np.ndarray, t_step: float):
    """settling_time of each row of the distances E = |y - r1| (band given as an absolute
    tolerance per row)."""
    n = E.shape[1]
    outside = E > tol[:, None]
    last = n - 1 - np.argmax(outside[:, ::-1], axis=1)          # the last sample outside
    st = np.where(last >= n - 1, np.inf, tt[np.minimum(last + 1, n - 1)] - t_step)
    return np.where(outside.any(axis=1), st, 0.0)


def step_values(L: LoopGrid, Ts: float, r0: float, r1: float, t_step: float, steps=None):
    """(overshoot [%], its margin, settling [s], settling certain) of each row of L, as
    :func:`pyid.redesign._metrics` gives them on the exact records: the single step r0 -> r1
    at t_step, or the worst over the steps of a profile. A settling time is certain when a
    band narrower and wider by the margin give the same one; an overshoot is exactly 0 (margin
    0) when the response stays below the set point by more than its margin."""
    N = L.y.shape[1]
    t = np.arange(N) * Ts
    windows = ([(r0, r1, t_step, np.inf)] if steps is None
               else [(s.r_from, s.r_to, s.time, s.end) for s in steps])
    K = L.y.shape[0]
    ov, st, certain = np.zeros(K), np.zeros(K), np.ones(K, bool)
    dov = np.zeros(K)
    for f, to, ts, te in windows:
        step = to - f
        if step == 0:
            return None
        mask = (t >= ts) & (t < te)
        Y, tt = L.y[:, mask], t[mask]
        dev = Y - to
        peak = np.max(dev, axis=1) if step > 0 else -np.min(dev, axis=1)
        o = np.maximum(0.0, peak) / abs(step) * 100.0
        # no overshoot beyond the margin: the exact path's overshoot is exactly 0 (max(0, peak))
        d_o = np.where(peak + L.dy < 0.0, 0.0, L.dy / abs(step) * 100.0)
        tol = 0.02 * abs(step)
        E = np.abs(dev)
        lo = _settling_rows(tt, E, tol + L.dy, ts)
        hi = _settling_rows(tt, E, np.maximum(tol - L.dy, 0.0), ts)
        certain &= lo == hi
        ov, st = np.maximum(ov, o), np.maximum(st, lo)
        dov = np.maximum(dov, d_o)
    return ov, dov, st, certain


def robustness_grid(M, V, p: np.ndarray, q: np.ndarray, Ts: float, points: int = 400) -> np.ndarray:
    """:func:`pyid.redesign.robustness` of every controller q/p (rows)."""
    w = np.geomspace(1e-4 * np.pi / Ts, np.pi / Ts, points)
    s = 1j * w
    pv = np.polyval
    Mv, Vv = pv(M.b, s) / pv(M.a, s), pv(V.b, s) / pv(V.a, s)
    S = s[None, :] ** np.arange(p.shape[1] - 1, -1, -1)[:, None]          # powers, highest first
    Pv = p @ S
    Qv = q @ S[p.shape[1] - q.shape[1]:]
    L = Mv * Qv / Pv
    with np.errstate(all="ignore"):
        val = np.abs((Vv / Mv - 1.0) * L / (1.0 + L))
    out = np.max(val, axis=1)
    return np.where(np.all(np.isfinite(val), axis=1), out, np.inf)


def performance_errors(Lv: LoopGrid, Lm: LoopGrid, Ts: float, mu: float, phi: float):
    """(J^Delta, margin) of :func:`pyid.metrics.performance_error` between the rows of two
    loop grids (same rows): the loops with V against the loops with the design model."""
    dy = Lv.y - Lm.y
    du = (np.diff(Lv.u, axis=1, prepend=Lv.u[:, :1]) - np.diff(Lm.u, axis=1, prepend=Lm.u[:, :1])) / Ts
    N = dy.shape[1]
    ey = Lv.dy + Lm.dy
    eu = 2.0 * (Lv.du + Lm.du) / Ts
    Jy = mu * np.sum(dy ** 2, axis=1) * Ts
    Jdu = phi * np.sum(du ** 2, axis=1) * Ts
    J = Jy + Jdu
    with np.errstate(invalid="ignore"):
        dJ = (mu * Ts * (2.0 * ey * np.sum(np.abs(dy), axis=1) + N * ey ** 2)
              + phi * Ts * (2.0 * eu * np.sum(np.abs(du), axis=1) + N * eu ** 2) + 1e-10 * J)
    return J, np.where(Lv.ok & Lm.ok, dJ, np.inf)
