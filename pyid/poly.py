"""Polynomial algebra in s for the polynomial LQ design and the YK identification.

One convention throughout the package: a polynomial is a 1-D float array of its
coefficients, **highest power first** (numpy.polyval's order), e.g. ``s + 2`` is
``[1, 2]``. Degrees follow from the array length after leading zeros are trimmed.
"""
from __future__ import annotations

import numpy as np

__all__ = [
    "as_poly", "degree", "add", "sub", "mul", "scale_s", "diophantine",
    "spectral_factor", "is_hurwitz", "is_proper", "reflect", "from_roots", "roots",
    "PolynomialError",
]


from .errors import PolynomialError  # noqa: E402  (re-exported)
from .memo import remember  # noqa: E402


def as_poly(p) -> np.ndarray:
    """Return p as a float array with leading (exact) zeros trimmed; the zero polynomial is [0]."""
    if type(p) is np.ndarray and p.dtype == np.float64 and p.ndim == 1 and p.size and p[0] != 0:
        return p.copy()               # the common case, without the general path's calls
    a = np.atleast_1d(np.asarray(p, dtype=float))
    if a.ndim != 1:
        raise PolynomialError(f"a polynomial is a 1-D coefficient array, got shape {a.shape}")
    nz = np.flatnonzero(a)
    return a[nz[0]:].copy() if nz.size else np.zeros(1)


def degree(p) -> int:
    """Degree of p; the zero polynomial has degree -1 by convention."""
    a = as_poly(p)
    return -1 if a.size == 1 and a[0] == 0 else a.size - 1


def _pad(p: np.ndarray, n: int) -> np.ndarray:
    return np.concatenate([np.zeros(n - p.size), p]) if p.size < n else p


def add(p, q) -> np.ndarray:
    p, q = as_poly(p), as_poly(q)
    n = max(p.size, q.size)
    return as_poly(_pad(p, n) + _pad(q, n))


def sub(p, q) -> np.ndarray:
    return add(p, -as_poly(q))


def mul(*ps) -> np.ndarray:
    out = np.ones(1)
    for p in ps:
        out = np.convolve(out, as_poly(p))
    return as_poly(out)


def reflect(p) -> np.ndarray:
    """p(-s)."""
    a = as_poly(p)
    n = a.size - 1
    return a * (-1.0) ** (n - np.arange(a.size))


def scale_s(p, c: float) -> np.ndarray:
    """p(c s): the coefficient of s^k is multiplied by c^k (time scaling s -> c s)."""
    a = as_poly(p)
    n = a.size - 1
    return a * float(c) ** (n - np.arange(a.size))


def from_roots(roots, lead: float = 1.0) -> np.ndarray:
    """Real polynomial lead * prod(s - r); complex roots must come in conjugate pairs."""
    c = np.poly(np.asarray(roots, dtype=complex)) if len(roots) else np.ones(1, dtype=complex)
    if np.max(np.abs(c.imag), initial=0.0) > 1e-9 * max(1.0, np.max(np.abs(c.real))):
        raise PolynomialError(f"roots {roots} are not closed under conjugation")
    return lead * c.real


def _conv_matrix(p: np.ndarray, ncols: int, nrows: int) -> np.ndarray:
    """Matrix M with M @ x = coefficients of p * x (x of length ncols), bottom-aligned in nrows."""
    m = np.zeros((nrows, ncols))
    for j in range(ncols):
        # x's coefficient j multiplies s^(ncols-1-j); place p shifted accordingly.
        shift = ncols - 1 - j
        top = nrows - shift - p.size
        if top < 0:
            raise PolynomialError("product degree exceeds the right-hand side degree")
        m[top:top + p.size, j] = p
    return m


def diophantine(a, b, c, deg_x: int, deg_y: int, monic_x: bool = False, _scaled: bool = False):
    """Solve a x + b y = c for x (degree deg_x) and y (degree deg_y) via the Sylvester matrix.

    This is the Bezout identity (7) a_N p + b_N q = m1 m2 of docs/method.md when c is the
    closed-loop polynomial, and the model update (14) a_N b - b_N a = n_R with a sign.
    With ``monic_x`` the leading coefficient of x is fixed to 1 and the system stays square
    when deg c = deg a + deg_x. Raises PolynomialError when the system is not square or singular
    (a and b not coprime).
    """
    a, b, c = as_poly(a), as_poly(b), as_poly(c)
    nx, ny = deg_x + 1, deg_y + 1
    nrows = max(degree(a) + deg_x, degree(b) + deg_y, degree(c)) + 1
    S = np.hstack([_conv_matrix(a, nx, nrows), _conv_matrix(b, ny, nrows)])
    rhs = _pad(c, nrows)
    if monic_x:
        rhs = rhs - S[:, 0]
        S = S[:, 1:]
        if S.shape[0] == S.shape[1] + 1 and not np.any(S[0]):
            # the top coefficient is fixed by the monic term alone: it must already match
            if abs(rhs[0]) > 1e-12 * max(1.0, np.max(np.abs(c))):
                raise PolynomialError("monic x: leading coefficients of a x and c disagree")
            S, rhs = S[1:], rhs[1:]
    if S.shape[0] != S.shape[1]:
        raise PolynomialError(f"Diophantine system is {S.shape[0]}x{S.shape[1]}, not square: "
                              f"deg a={degree(a)}, deg b={degree(b)}, deg c={degree(c)}, "
                              f"deg x={deg_x}, deg y={deg_y}")
    cond = np.linalg.cond(S)
    if not np.isfinite(cond) or cond > 1e14:
        if _scaled:
            raise PolynomialError(f"Sylvester matrix is singular or too ill conditioned (cond "
                                  f"{cond:.3g}): a and b not coprime, or their roots too many "
                                  "decades apart")
        return _diophantine_time_scaled(a, b, c, deg_x, deg_y, monic_x, cond)
    sol = np.linalg.solve(S, rhs)
    if monic_x:
        sol = np.concatenate([[1.0], sol])
    x, y = (as_poly(sol[:nx]) if nx else np.zeros(1)), as_poly(sol[nx:])
    gap = scaled_gap((mul(a, x), mul(b, y)), c, time_scale_of(a, b))
    if gap > 1e-10:                  # accurate in s's largest coefficients only: solve in sigma
        if _scaled:
            raise PolynomialError(f"Diophantine solution inaccurate (relative gap {gap:.2g} in "
                                  f"time-scaled coefficients, cond {cond:.3g})")
        return _diophantine_time_scaled(a, b, c, deg_x, deg_y, monic_x, cond)
    return x, y


def time_scale_of(*ps) -> float:
    """T0 = 1 / the geometric mean of the nonzero root magnitudes of the polynomials (1 if none)."""
    r = np.concatenate([np.abs(roots(p)) for p in ps if degree(p) > 0] or [np.ones(1)])
    r = r[r > 0]
    return 1.0 if not r.size else float(1.0 / np.exp(np.mean(np.log(r))))


def scaled_gap(terms, rhs, T0: float | None = None) -> float:
    """Backward error of sum(terms) = rhs: max |sum(terms) - rhs| / the largest coefficient of
    the terms and of rhs, all written in sigma = T0 s (default T0: :func:`time_scale_of` the
    terms and rhs), so that every coefficient is weighed on its own scale. Coefficients in s
    span many decades with time constants of seconds to hours, and a gap relative to the
    largest one (the leading 1) does not see an error of 100 % in the constant term."""
    terms = [as_poly(t) for t in terms]
    rhs = as_poly(rhs)
    n = max([rhs.size] + [t.size for t in terms])
    T0 = time_scale_of(*terms, rhs) if T0 is None else float(T0)
    k = (n - 1 - np.arange(n)).astype(float)     # the power of s of each coefficient
    w = T0 ** -k                                 # in sigma = T0 s: coefficient of s^k / T0^k
    gap = _pad(rhs, n).copy()
    top = np.max(np.abs(gap * w))
    for t in terms:
        gap -= _pad(t, n)
        top = max(top, float(np.max(np.abs(_pad(t, n) * w))))
    g = float(np.max(np.abs(gap * w)))
    return g / top if top > 0 else g


def _diophantine_time_scaled(a, b, c, deg_x, deg_y, monic_x, cond):
    """The Diophantine equation in the time-scaled variable sigma = T0 s, T0 = 1 / geometric
    mean of the nonzero root magnitudes of a, b and c: with time constants of hundreds of
    seconds the coefficients of s^k span many decades and the Sylvester matrix is ill
    conditioned in s (cond > 1e14 for coprime a and b), not in sigma. With
    A = T0^deg(a) a(sigma / T0), X = T0^deg_x x(sigma / T0) (monic stays monic), and B, Y, C
    alike, A X + B Y = C is the same equation; x and y are mapped back."""
    T0 = time_scale_of(a, b, c)
    na, k = degree(a), float(T0) ** (degree(a) + deg_x)
    A = scale_s(a, 1.0 / T0) * T0 ** na
    B = scale_s(b, 1.0 / T0) * T0 ** na
    C = scale_s(c, 1.0 / T0) * k
    try:
        X, Y = diophantine(A, B, C, deg_x, deg_y, monic_x, _scaled=True)
    except PolynomialError as exc:
        raise PolynomialError(f"{exc} (also time-scaled by T0 = {T0:.3g} s; unscaled cond "
                              f"{cond:.3g})") from None
    back = T0 ** -deg_x
    return as_poly(scale_s(X, T0) * back) if X.size else X, as_poly(scale_s(Y, T0) * back)


def spectral_factor(c) -> np.ndarray:
    """Stable spectral factor d of an even polynomial: d(-s) d(s) = c(s), d Hurwitz, lead > 0.

    c must be even (c(s) = c(-s)) and positive on the imaginary axis (no roots there),
    as the LQ polynomial  phi (-s a(-s))(s a(s)) + mu b(-s) b(s)  of docs/method.md eq. (18) is.
    """
    c = as_poly(c)
    n2 = c.size - 1
    if n2 % 2:
        raise PolynomialError(f"spectral factor needs an even degree, got {n2}")
    if np.max(np.abs(c - reflect(c))) > 1e-12 * np.max(np.abs(c)):
        raise PolynomialError("spectral factor needs an even polynomial c(s) = c(-s)")
    n = n2 // 2
    roots = np.roots(c)
    left = roots[roots.real < 0]
    # double roots on the axis split by ~sqrt(eps) of their own magnitude: a margin of 1e-6 of
    # each root's magnitude catches them (not of the largest root's: LQ poles can be 1e6 times
    # slower than the plant's fastest pole)
    if left.size != n or np.any(np.abs(roots.real) < 1e-6 * np.maximum(1e-300, np.abs(roots))):
        raise PolynomialError("spectral factor: c(s) has roots on the imaginary axis")
    lead = np.sqrt(abs(c[0]))
    d = from_roots(left, lead)
    return d


_ROOTS: dict = {}


def roots(p) -> np.ndarray:
    """``np.roots(p)``, remembered for the last polynomials asked for: one identification
    iteration asks for the roots of the same denominator several times (stability check, time
    scale, the two holds' filter banks). The same array as np.roots, bit for bit."""
    a = as_poly(p)
    return remember(_ROOTS, a.tobytes(), lambda: np.roots(a), 512).copy()


def is_hurwitz(p, margin: float = 0.0) -> bool:
    """True when every root of p has real part < -margin (and p has positive degree or is a constant)."""
    a = as_poly(p)
    if a.size == 1:
        return a[0] != 0
    return bool(np.all(roots(a).real < -margin))


def is_proper(num, den, strict: bool = False) -> bool:
    """num/den proper (deg num <= deg den) or strictly proper."""
    dn, dd = degree(num), degree(den)
    return dn < dd if strict else dn <= dd
