"""Nominal model from a plant FMU: steady state, Jacobians, first-order reduction.

The nominal model of the first estimation is the linearisation of the plant model at the
operating point, computed by the toolchain itself from the FMU's Model Exchange interface
(FMI 2.0 or 3.0; nothing typed in by hand):

1. steady state: solve f(x, u) = 0 and y(x, u) = y_op for the states x and the input u
   (scipy.optimize.fsolve on the FMU's derivatives, parameter overrides applied as start values);
2. Jacobians A, B, C, D by central finite differences of the FMU's derivatives and outputs;
3. reduction to the design order (first order, docs/method.md section 8, eq. (23)) by matching the DC gain
   K = G(0) and the first time moment tau = -G'(0)/G(0) (the mean delay of the step response):
   G_N = K / (tau s + 1), i.e. a = s + 1/tau, b = K/tau.

A steady state that needs the input on a limit of its range (the valve fully open or closed)
has no usable linearisation: the model's own saturation makes df/du = 0 there. That is
reported as such, not as the root finder's message.

All values are in the user units of the scenario's signal mapping (fmu = scale * user + offset).
Finding the plant's operating point for the records is :mod:`pyid.operating_point`'s job.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.optimize
from fmpy.fmi1 import FMICallException

from .errors import OperatingPointError, PlantError
from .plant import FMUArchive, ModelExchange, Signal

__all__ = ["SteadyState", "Linearisation", "linearise", "first_order", "me_steady_state"]


@dataclass(frozen=True)
class SteadyState:
    """A steady state of the FMU: output y and input u (user units), states (FMU units)."""
    y: float
    u: float
    states: dict


OperatingPoint = SteadyState          # the name of earlier versions


@dataclass(frozen=True)
class Linearisation:
    op: SteadyState
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray

    def transfer(self, s):
        return (self.C @ np.linalg.solve(s * np.eye(self.A.shape[0]) - self.A, self.B) + self.D).item()


def _archive(fmu) -> tuple[FMUArchive, bool]:
    return (fmu, False) if isinstance(fmu, FMUArchive) else (FMUArchive(fmu), True)


def _state_scale(x0) -> np.ndarray:
    """The scale of each state in the root searches: its initialised magnitude, or 1 for a state
    that starts at zero (scaled by 1e-12 the search started from 1e-12 and gave up: the
    Reference FMUs' StateSpace, whose states start at 0, a probe's finding)."""
    a = np.abs(np.asarray(x0, float))
    return np.where(a > 1e-12, a, 1.0)


def me_steady_state(me: ModelExchange, y_op: float, u_range=None):
    """Joint root search f(x, u) = 0, y(x, u) = y_op on a Model Exchange evaluator.

    Returns ``(x, u)`` in FMU units, or None when the search does not converge to 1e-8 (scaled
    residual). ``u_range`` (FMU units) sets the scale of u, so an input start value of 0 does
    not wreck the conditioning.
    """
    inp, out = me.inp, me.out
    y_fmu = y_op * out.scale + out.offset
    xs = _state_scale(me.x0)
    span = abs(u_range[1] - u_range[0]) if u_range is not None else 0.0
    us = max(abs(me.u0), span, 1e-12)
    u_guess = me.u0
    if u_range is not None and not (min(u_range) <= me.u0 <= max(u_range)):
        u_guess = 0.5 * (u_range[0] + u_range[1])

    def residual(z):
        x, u = z[:-1] * xs, z[-1] * us
        dx, y = me.eval(x, u)
        return np.r_[dx * 1e3 / xs, (y - y_fmu) / max(abs(y_fmu), 1.0)]

    try:
        z, info, ier, msg = scipy.optimize.fsolve(residual, np.r_[np.ones(me.nx), u_guess / us],
                                                  full_output=True, xtol=1e-13)
        res = np.max(np.abs(residual(z)))
    except FMICallException as exc:
        raise PlantError(f"{me.path}: FMU failed during the steady-state search: "
                         f"{me.log.explain(exc)}") from exc
    if ier != 1 and not res <= 1e-10 or not res <= 1e-8:
        return None
    # an input below the search's resolution (xtol 1e-13 of its scale: the input range) is 0:
    # the root u = 0 came out as 1e-322 (the Reference FMUs' StateSpace at y_op = 0) and reached
    # report.md and controller.json
    u = 0.0 if abs(z[-1]) < 1e-15 else float(z[-1] * us)
    return z[:-1] * xs, u


def me_steady_output(me: ModelExchange, u_fmu: float):
    """Output (FMU units) of the steady state f(x, u) = 0 at the fixed input u (FMU units), by a
    root search on the states from the initialised ones; None when it does not converge."""
    xs = _state_scale(me.x0)

    def residual(z):
        dx, _ = me.eval(z * xs, u_fmu)
        return dx * 1e3 / xs

    try:
        z, info, ier, msg = scipy.optimize.fsolve(residual, np.ones(me.nx), full_output=True, xtol=1e-13)
        res = np.max(np.abs(residual(z))) if me.nx else 0.0
    except FMICallException as exc:
        raise PlantError(f"{me.path}: FMU failed during the steady-state search: "
                         f"{me.log.explain(exc)}") from exc
    if not res <= 1e-8:
        return None
    return float(me.eval(z * xs, u_fmu)[1])


def linearise(fmu, inp, out, y_op: float, start_values: dict | None = None,
              relative_step: float = 1e-6, u_range=None) -> Linearisation:
    """Steady state at output y_op (user units) and the Jacobians there, in user units.

    Parameters
    ----------
    fmu : str, Path or FMUArchive
        The plant FMU (with a Model Exchange interface, FMI 2.0 or 3.0).
    inp, out : Signal or str
        The mapped input and output (user units: fmu = scale * user + offset).
    y_op : float
        Output at the operating point (user units).
    start_values : dict, optional
        Parameter overrides of the model that is linearised.
    relative_step : float
        Central-difference step, relative to each variable's magnitude.
    u_range : (float, float), optional
        The input's range (user units): scales the search, and a steady state on its limits is
        reported as such.

    Raises
    ------
    OperatingPointError
        No steady state at y_op, or one whose input sits on a limit of ``u_range``.
    """
    inp, out = Signal.of(inp), Signal.of(out)
    archive, own = _archive(fmu)
    me = None
    try:
        me = ModelExchange(archive, inp, out, dict(start_values or {}))
        path = archive.path
        if me.nx == 0:      # e.g. a feedthrough y = D u: the checks below would call it a limit
            raise PlantError(f"{path}: the FMU's Model Exchange interface has no continuous states, so "
                             "its linearisation has no dynamics (no time constant) for the first-order "
                             "nominal model K/(tau s + 1); give nominal.polynomials if the plant has "
                             "dynamics this interface does not show")
        rng_fmu = None if u_range is None else [u_range[0] * inp.scale + inp.offset,
                                                u_range[1] * inp.scale + inp.offset]
        sol = me_steady_state(me, y_op, rng_fmu)
        if sol is None:
            raise OperatingPointError(f"{path}: no steady state found at y_op = {y_op:g} ({out.name} = "
                                      f"{y_op * out.scale + out.offset:g} in the FMU's units) for the "
                                      "linearisation, with the FMU's parameters and the given overrides "
                                      "only (the root search did not converge); give "
                                      "nominal.polynomials instead, or in nominal.linearise.start_values "
                                      "what the model shares with the plant")
        x_ss, u_ss = sol
        u_user = (u_ss - inp.offset) / inp.scale
        n = me.nx
        A = np.zeros((n, n)); B = np.zeros((n, 1)); C = np.zeros((1, n)); D = np.zeros((1, 1))
        for j in range(n):
            h = relative_step * max(abs(x_ss[j]), 1.0)
            e = np.zeros(n); e[j] = h
            fp, yp = me.eval(x_ss + e, u_ss); fm, ym = me.eval(x_ss - e, u_ss)
            A[:, j] = (fp - fm) / (2 * h); C[0, j] = (yp - ym) / (2 * h)
        h = relative_step * max(abs(u_ss), 1e-9)
        fp, yp = me.eval(x_ss, u_ss + h); fm, ym = me.eval(x_ss, u_ss - h)
        B[:, 0] = (fp - fm) / (2 * h); D[0, 0] = (yp - ym) / (2 * h)
        # one-sided differences tell a limit apart from a genuinely weak input: on a limit the
        # model's saturation makes f exactly insensitive to u on one side
        f0, _ = me.eval(x_ss, u_ss)
        on_limit = (not np.any(np.abs(B) > 0)) or np.array_equal(fp, f0) or np.array_equal(fm, f0)
        if u_range is not None:
            lo, hi = u_range
            tol = 1e-9 * max(1.0, abs(hi - lo))
            on_limit = on_limit or u_user <= lo + tol or u_user >= hi - tol
        if on_limit:
            raise OperatingPointError(
                f"{path}: the nominal linearisation's steady state at {out.name} = {y_op} needs "
                f"{inp.name} = {u_user:.6g} (user units), on a limit of its range "
                f"{list(u_range) if u_range is not None else ''}: the input has no effect there "
                "(df/du = 0); choose nominal start values whose operating point is inside the range, "
                "or give nominal.polynomials")
        # to user units: u_fmu = su u + ou, y_user = (y_fmu - oy) / sy
        B, D = B * inp.scale, D * inp.scale
        C, D = C / out.scale, D / out.scale
        op = SteadyState(y=float(y_op), u=float(u_user),
                         states=dict(zip(me.state_names, map(float, x_ss))))
        return Linearisation(op, A, B, C, D)
    finally:
        if me is not None:
            me.close()
        if own:
            archive.close()


def first_order(lin: Linearisation) -> tuple[np.ndarray, np.ndarray]:
    """(a, b) of K/(tau s + 1) matching G(0) and the first moment -G'(0)/G(0)."""
    A, B, C = lin.A, lin.B, lin.C
    if np.any(np.linalg.eigvals(A).real >= 0):
        eig = ", ".join(f"{z:.4g}" for z in np.linalg.eigvals(A))
        raise PlantError(f"the linearisation is not stable (eigenvalues {eig}); "
                         "a first-order nominal model needs a stable operating point")
    Ai_B = np.linalg.solve(A, B)
    K = float(-(C @ Ai_B).item() + lin.D.item())
    dG0 = float(-(C @ np.linalg.solve(A, Ai_B)).item())
    if K == 0:
        raise PlantError("the linearisation has zero steady-state gain")
    tau = -dG0 / K
    if not tau > 0:
        raise PlantError(f"first-moment time constant is not positive ({tau}); cannot reduce to first order")
    return np.array([1.0, 1.0 / tau]), np.array([K / tau])
