"""Operating point and nominal model from a plant FMU.

Operating point: with a Model Exchange interface, a root search on the derivatives (below); a
Co-Simulation-only FMU (a vendor's) is searched by simulation instead (:func:`steady_state_cs`):
the input held constant until the output settles, and Brent's method on the input.

The nominal model of the first estimation is the linearisation of the Modelica model at the
operating point, computed by the toolchain itself (nothing typed in by hand):

1. steady state: solve f(x, u) = 0 and y(x) = y_op for the states x and the input u
   (scipy.optimize.fsolve on the FMU's derivatives, parameter overrides applied as start values);
2. Jacobians A, B, C, D by central finite differences of the FMU's derivatives and outputs;
3. reduction to the design order (first order, METHOD.md section 5) by matching the DC gain
   K = G(0) and the first time moment tau = -G'(0)/G(0) (the mean delay of the step response):
   G_N = K / (tau s + 1), i.e. a = s + 1/tau, b = K/tau.

All values are in the user units of the scenario's signal mapping (fmu = scale * user + offset).
"""
from __future__ import annotations

import ctypes
import shutil
import tempfile
from dataclasses import dataclass

import numpy as np
import scipy.optimize

import fmpy
from fmpy.fmi1 import FMICallException

from .plant import PlantError, Signal, _variable, extract_fmu, read_fmu

__all__ = ["OperatingPoint", "Linearisation", "linearise", "first_order", "steady_state_cs",
           "operating_point"]


@dataclass(frozen=True)
class OperatingPoint:
    y: float
    u: float
    states: dict          # FMU state name -> value (FMU units)


@dataclass(frozen=True)
class Linearisation:
    op: OperatingPoint
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray

    def transfer(self, s):
        return (self.C @ np.linalg.solve(s * np.eye(self.A.shape[0]) - self.A, self.B) + self.D).item()


class _ME:
    """Minimal Model Exchange evaluator: f(x, u) and y(x, u) at t = 0."""

    def __init__(self, path, inp: Signal, out: Signal, start_values: dict):
        self._dir, self.fmu = "", None
        try:
            self._init(path, inp, out, start_values)
        except BaseException:            # the temporary folder never outlives a failure
            self.close()
            raise

    def _init(self, path, inp: Signal, out: Signal, start_values: dict):
        md = read_fmu(path)
        if md.modelExchange is None or not md.fmiVersion.startswith("2"):
            raise PlantError(f"{path}: linearisation needs an FMI 2.0 Model Exchange interface; "
                             "give nominal.polynomials and operating_point.u instead")
        self.md = md
        self.inp, self.out = inp, out
        vr = {v.name: v.valueReference for v in md.modelVariables}
        for name in [inp.name, out.name, *start_values]:
            _variable(md, path, name, "linearisation")
        self.nx = md.numberOfContinuousStates
        self.state_names = [d.variable.derivative.name for d in md.derivatives]
        self._dir = str(extract_fmu(path))        # checked and bounded (pyid.plant.check_archive)
        self.fmu = fmpy.fmi2.FMU2Model(guid=md.guid, unzipDirectory=self._dir,
                                       modelIdentifier=md.modelExchange.modelIdentifier,
                                       instanceName="linearise")
        self.fmu.instantiate()
        for name, value in start_values.items():
            self.fmu.setReal([vr[name]], [float(value)])
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.fmu.enterContinuousTimeMode()
        self.vr_u, self.vr_y = [vr[inp.name]], [vr[out.name]]
        self._x = (ctypes.c_double * self.nx)()
        self._dx = (ctypes.c_double * self.nx)()
        self.fmu.getContinuousStates(self._x, self.nx)
        self.x0 = np.array(self._x[:])
        self.u0 = self.fmu.getReal(self.vr_u)[0]

    def eval(self, x, u_fmu):
        self._x[:] = list(map(float, x))
        self.fmu.setContinuousStates(self._x, self.nx)
        self.fmu.setReal(self.vr_u, [float(u_fmu)])
        self.fmu.getDerivatives(self._dx, self.nx)
        return np.array(self._dx[:]), self.fmu.getReal(self.vr_y)[0]

    def close(self):
        try:
            self.fmu.terminate(); self.fmu.freeInstance()
        except Exception:
            pass
        if self._dir:
            shutil.rmtree(self._dir, ignore_errors=True)


def linearise(path, inp, out, y_op: float, start_values: dict | None = None,
              relative_step: float = 1e-6) -> Linearisation:
    """Steady state at output y_op (user units) and the Jacobians there, in user units."""
    inp, out = Signal.of(inp), Signal.of(out)
    me = _ME(path, inp, out, dict(start_values or {}))
    try:
        y_fmu = y_op * out.scale + out.offset
        xs = np.maximum(np.abs(me.x0), 1e-12)
        us = max(abs(me.u0), 1e-12)

        def residual(z):
            x, u = z[:-1] * xs, z[-1] * us
            dx, y = me.eval(x, u)
            return np.r_[dx * 1e3 / xs, (y - y_fmu) / max(abs(y_fmu), 1.0)]

        try:
            z, info, ier, msg = scipy.optimize.fsolve(residual, np.ones(me.nx + 1), full_output=True,
                                                      xtol=1e-13)
        except FMICallException as exc:
            raise PlantError(f"{path}: FMU failed during the steady-state search: {exc}") from exc
        if ier != 1 or np.max(np.abs(residual(z))) > 1e-8:
            raise PlantError(f"{path}: no steady state found at {out.name} = {y_op}: {msg}")
        x_ss, u_ss = z[:-1] * xs, z[-1] * us
        # central differences, step relative to each variable's magnitude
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
        # to user units: u_fmu = su u + ou, y_user = (y_fmu - oy) / sy
        B, D = B * inp.scale, D * inp.scale
        C, D = C / out.scale, D / out.scale
        op = OperatingPoint(y=float(y_op), u=float((u_ss - inp.offset) / inp.scale),
                            states=dict(zip(me.state_names, map(float, x_ss))))
        return Linearisation(op, A, B, C, D)
    finally:
        me.close()


def first_order(lin: Linearisation) -> tuple[np.ndarray, np.ndarray]:
    """(a, b) of K/(tau s + 1) matching G(0) and the first moment -G'(0)/G(0)."""
    A, B, C = lin.A, lin.B, lin.C
    if np.any(np.linalg.eigvals(A).real >= 0):
        raise PlantError(f"the linearisation is not stable (eigenvalues {np.linalg.eigvals(A)}); "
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


def steady_state_cs(path, inp, out, y_op: float, u_range, Ts: float, tolerance: float,
                    start_values: dict | None = None, window: float = 1000.0,
                    max_time: float = 200000.0) -> float:
    """Input u (user units) whose settled output is y_op, by simulating the CS FMU.

    Each evaluation resets the FMU, holds u and steps it (in multiples of Ts) until the output
    changes by less than 1e-10 relative over ``window`` seconds. The range's ends must bracket y_op.
    """
    import scipy.optimize

    from .plant import FMUPlant
    plant = FMUPlant(path, [inp], [out], tolerance=tolerance, start_values=start_values)
    try:
        h = Ts if not plant.md.coSimulation.canHandleVariableCommunicationStepSize else Ts * max(1, round(10 / Ts))
        per_window = max(1, int(round(window / h)))

        def settled(u: float) -> float:
            plant.reset()
            plant.set_inputs([u])
            y_prev = plant.get_outputs()[0]
            t = 0.0
            while t < max_time:
                for _ in range(per_window):
                    plant.set_inputs([u])
                    plant.do_step(h)
                t += per_window * h
                y = plant.get_outputs()[0]
                if abs(y - y_prev) <= 1e-10 * max(1.0, abs(y)):
                    return y
                y_prev = y
            raise PlantError(f"{path}: the output did not settle within {max_time:g} s at input {u:g}")

        lo, hi = float(u_range[0]), float(u_range[1])
        f_lo, f_hi = settled(lo) - y_op, settled(hi) - y_op
        if f_lo * f_hi > 0:
            raise PlantError(f"{path}: no steady state with {out.name if hasattr(out, 'name') else out} = "
                             f"{y_op} in the input range [{lo}, {hi}] (settled outputs "
                             f"{f_lo + y_op:.6g} and {f_hi + y_op:.6g})")
        return float(scipy.optimize.brentq(lambda u: settled(u) - y_op, lo, hi,
                                           xtol=1e-10 * max(1.0, abs(hi - lo)), rtol=1e-12))
    finally:
        plant.close()


def operating_point(path, inp, out, y_op: float, u_range, Ts: float, tolerance: float,
                    start_values: dict | None = None) -> float:
    """u at the operating point: Model Exchange root search when the FMU has it, else simulation."""
    md = read_fmu(path)
    if md.modelExchange is not None and md.fmiVersion.startswith("2"):
        return linearise(path, inp, out, y_op, start_values).op.u
    return steady_state_cs(path, inp, out, y_op, u_range, Ts, tolerance, start_values)
