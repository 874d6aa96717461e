"""Step-response metrics and the performance error J^Delta of eq. (15).

Overshoot and settling time refer to a set-point step r0 -> r1 at t_step; the final value is the
set point r1 (the controller has integral action). Which output they are measured on is the
caller's choice; the experiment uses the noise-free plant output (see README).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["overshoot_pct", "settling_time", "tail_error", "PerformanceError", "performance_error",
           "noise_free_input", "PLANT_LOOP_TOL", "tail_step",
           "SetpointStep", "setpoint_steps", "StepMetrics", "step_metrics"]


def overshoot_pct(t, y, r0: float, r1: float, t_step: float = 0.0, t_end: float = np.inf) -> float:
    """Largest excursion of y beyond r1, in the step's direction, in % of |r1 - r0| (>= 0), over
    t_step <= t < t_end. NaN when there is no set-point step (r1 = r0)."""
    t, y = np.asarray(t), np.asarray(y)
    step = r1 - r0
    if step == 0:
        return float("nan")
    after = y[(t >= t_step) & (t < t_end)]
    return float(max(0.0, np.max((after - r1) * np.sign(step))) / abs(step) * 100.0)


def settling_time(t, y, r0: float, r1: float, t_step: float = 0.0, band: float = 0.02,
                  t_end: float = np.inf) -> float:
    """Time after t_step from which y stays within band*|r1 - r0| of r1 until t_end; inf if it is
    still outside at the last sample before t_end. NaN when there is no step (r1 = r0)."""
    t, y = np.asarray(t), np.asarray(y)
    if r1 == r0:
        return float("nan")
    tol = band * abs(r1 - r0)
    mask = (t >= t_step) & (t < t_end)
    tt, yy = t[mask], y[mask]
    outside = np.flatnonzero(np.abs(yy - r1) > tol)
    if outside.size == 0:
        return 0.0
    last = outside[-1]
    if last == yy.size - 1:
        return float("inf")
    return float(tt[last + 1] - t_step)


def tail_error(y, r, fraction: float = 0.2) -> float:
    """max |y - r| over the last ``fraction`` of the record: the plant-loop check that the loop
    converged to its set point (docs/method.md section 9: a new controller is checked again on the
    plant loop)."""
    y, r = np.asarray(y, float), np.asarray(r, float)
    n = max(1, int(round(fraction * y.size)))
    return float(np.max(np.abs(y[-n:] - r[-n:])))


# plant_loop_converged: the tail error (max |y - r| over the last fifth of the record, noise-free
# output) is below this share of the last set-point step (docs/method.md section 9)
PLANT_LOOP_TOL = 0.05


def tail_step(steps) -> float:
    """|r_to - r_from| of the last set-point step of ``steps`` (:func:`setpoint_steps`): the
    scale of the plant-loop check, whose tail (the last fifth of the record) is judged against
    the set point that step leads to; 1.0 without a step. With several steps the first one's
    size made a 0.1 K first step and a 2.9 K last one fail a loop 2 % off its set point, and a
    3 K first step pass a last step missed by 99 % (a probe's finds)."""
    return abs(steps[-1].r_to - steps[-1].r_from) if steps else 1.0


def noise_free_input(ctrl, r, y) -> np.ndarray:
    """The input the in-loop discrete controller ``ctrl`` gives for the reference r and the
    noise-free plant output y (deviations): the record's controller replayed from rest on
    e = r - y instead of r - y_meas (docs/method.md section 9, eq. (26)).

    While the valve is not saturated the controller is linear, so this is the applied u minus the
    controller's response to the measurement noise; the plant's response to the noise-driven
    part of u stays in y. With noise-free measurements it is the applied u (tested). ``ctrl``
    is reset before and after.
    """
    r, y = np.asarray(r, float), np.asarray(y, float)
    ctrl.reset()
    step = ctrl.step
    u = np.array([step(rk, yk) for rk, yk in zip(r.tolist(), y.tolist())])
    ctrl.reset()
    return u


@dataclass(frozen=True)
class PerformanceError:
    """J^Delta = J_y + J_du of eq. (15), with the weights used."""
    J: float
    J_y: float
    J_du: float
    mu: float
    phi: float


def performance_error(y, y_c, u, u_c, Ts: float, mu: float, phi: float) -> PerformanceError:
    """J^Delta = int mu (y - y_c)^2 + phi (u' - u'_c)^2 dt   (15).

    u' is the finite difference of the staircase u, (u_k - u_{k-1}) / Ts, with u_{-1} = u_0
    (the loop starts at rest); integrals are sums times Ts (exact for the staircase u'). The
    experiment passes the noise-free plant output as y and :func:`noise_free_input` as u, so
    neither term carries the measurement noise (docs/method.md section 9, eq. (26)).
    """
    y, y_c, u, u_c = (np.asarray(v, float) for v in (y, y_c, u, u_c))
    du = np.diff(u, prepend=u[0]) / Ts
    du_c = np.diff(u_c, prepend=u_c[0]) / Ts
    J_y = float(mu * np.sum((y - y_c) ** 2) * Ts)
    J_du = float(phi * np.sum((du - du_c) ** 2) * Ts)
    return PerformanceError(J_y + J_du, J_y, J_du, float(mu), float(phi))


@dataclass(frozen=True)
class SetpointStep:
    """One step of a set-point profile (deviations): r_from -> r_to at ``time``, until ``end``."""
    time: float
    r_from: float
    r_to: float
    end: float


def setpoint_steps(profile, y_op: float, horizon: float) -> list[SetpointStep]:
    """The steps of a piecewise-constant set point given as (time, value) pairs in absolute
    units, in deviations from y_op. A first value other than y_op is a step at t = 0 from the
    operating point; repeated values are no step."""
    changes, prev = [], 0.0
    for t, v in profile:
        r = float(v) - y_op
        if r != prev:
            changes.append((float(t), prev, r))
        prev = r
    # the window of a step ends where the next real step starts (a repeated value is no step)
    ends = [t for t, _, _ in changes[1:]] + [float(horizon)]
    return [SetpointStep(t, r_from, r_to, end) for (t, r_from, r_to), end in zip(changes, ends)]


@dataclass(frozen=True)
class StepMetrics:
    """Overshoot [%] and settling time [s] of one set-point step, and whether it settled."""
    step: SetpointStep
    overshoot_pct: float
    settling_time_s: float

    @property
    def reached(self) -> bool:
        return bool(np.isfinite(self.settling_time_s))


def step_metrics(t, y, steps, band: float = 0.02) -> list[StepMetrics]:
    """Overshoot and settling time of y (deviations) for every step, each within its window."""
    return [StepMetrics(s, overshoot_pct(t, y, s.r_from, s.r_to, s.time, s.end),
                        settling_time(t, y, s.r_from, s.r_to, s.time, band, s.end)) for s in steps]
