"""The redesign rule: which LQ design the toolchain applies for each estimation.

Goal (docs/method.md section 7, eq. (22)): no overshoot, and shorter settling as the model improves.

Rule ``zero_overshoot`` (the default):
  * weights: mu fixed; phi_j = phi / factor^(j-1) for the j-th redesign (C_2 is the first, with
    the scenario's phi; C_3 the second, ...): each redesign asks for a faster loop
    (the ratio mu/phi grows by ``factor``). This is the cautious, "windsurfer"-like schedule of
    iterative identification and control: the bandwidth is raised only once a model identified
    in closed loop is available, because the a-priori model cannot be trusted with a fast loop;
  * observer root: for those weights, the root o of m1 = s + o is chosen on a logarithmic grid
    to give the shortest predicted settling time (2 % band) subject to a predicted overshoot of
    at most ``max_overshoot_pct``, both measured on the model loop (the discrete controller with
    the model it is designed for, with the valve saturation, on the scenario's set-point step).
    The closed-loop zero of q sets the overshoot; m1 moves it, the LQ poles (m2) stay optimal.
  * if no grid point meets the overshoot bound, phi is raised (the loop slowed) by ``factor``
    until one does, at most 20 times.

Rule ``evidence`` (docs/method.md section 7): as ``zero_overshoot``, but the weight phi of each
redesign after the first is decided by what the last record showed (:func:`evidence_phi`): when
the plant loop of the last record did what its design predicted (settling within
``EVIDENCE_MARGIN`` of the prediction and overshoot within the rule's bound), the next design is
asked for a faster loop (phi / factor); when it did worse than predicted, the next design backs
off (phi x factor): the model did not support that bandwidth.

Rule ``fixed``: the scenario's mu, phi and observer every time.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .controller import discretise
from .design import Controller, DesignError, lq_design
from .metrics import overshoot_pct, settling_time, step_metrics
from .model_loop import simulate_loop

__all__ = ["DesignChoice", "choose_design", "evidence_phi", "EVIDENCE_MARGIN"]

# the ``evidence`` rule: a record "did what was predicted" when its measured settling time is at
# most (1 + EVIDENCE_MARGIN) times the predicted one and its overshoot within the rule's bound
EVIDENCE_MARGIN = 0.05


def evidence_phi(phi_last: float, factor: float, measured_settling: float,
                 predicted_settling: float, measured_overshoot: float,
                 max_overshoot_pct: float, phi_failed: float = 0.0) -> tuple[float, float, str]:
    """(phi of the next design, phi_failed, why) under rule ``evidence`` from the last record.

    The last record *met its prediction* when it settled within (1 + EVIDENCE_MARGIN) of the
    predicted settling time and its overshoot stayed within ``max_overshoot_pct``. Then the next
    design is faster (phi_last / factor), unless that weight is at or below ``phi_failed`` (the
    largest phi whose record did worse than predicted: that bandwidth is not tried again), in
    which case phi is kept. When it did worse, the next design backs off (phi_last * factor) and
    phi_last becomes ``phi_failed``. A record that never settled (inf) did worse.
    """
    met = (np.isfinite(measured_settling) and np.isfinite(predicted_settling)
           and measured_settling <= (1 + EVIDENCE_MARGIN) * predicted_settling
           and measured_overshoot <= max_overshoot_pct)
    if not met:
        return phi_last * factor, max(phi_failed, phi_last), "worse than predicted: back off"
    if phi_last / factor <= phi_failed * (1 + 1e-9):
        return phi_last, phi_failed, "met its prediction; faster failed before: keep"
    return phi_last / factor, phi_failed, "met its prediction: faster"


@dataclass(frozen=True)
class DesignChoice:
    controller: Controller
    predicted_overshoot_pct: float
    predicted_settling_s: float


def _predict(a, b, ctrl, Ts, limits, r, r0, r1, t_step, steps=None):
    ml = simulate_loop(a, b, discretise(ctrl, Ts, *limits), r, Ts)
    t = ml.t
    if steps is None:
        return overshoot_pct(t, ml.y, r0, r1, t_step), settling_time(t, ml.y, r0, r1, t_step)
    # a set-point profile: the worst step decides
    m = step_metrics(t, ml.y, steps)
    return max(x.overshoot_pct for x in m), max(x.settling_time_s for x in m)


def choose_design(a, b, *, mu: float, phi: float, observer, rule: str, redesign_index: int,
                  factor: float, max_overshoot_pct: float, Ts: float, limits, r, r0: float,
                  r1: float, t_step: float, grid: int = 48, steps=None,
                  phi_next: float | None = None) -> DesignChoice:
    """Apply the redesign rule for the ``redesign_index``-th redesign (see the module docstring).

    ``steps`` (a list of :class:`pyid.metrics.SetpointStep`) makes the prediction use every step
    of a set-point profile (the worst overshoot and settling time); without it the single step
    r0 -> r1 at t_step is used."""
    if rule == "fixed":
        ctrl = lq_design(a, b, mu, phi, observer)
        ov, st = _predict(a, b, ctrl, Ts, limits, r, r0, r1, t_step, steps)
        return DesignChoice(ctrl, ov, st)
    if rule not in ("zero_overshoot", "evidence"):
        raise DesignError(f"unknown redesign rule {rule!r}")
    if rule == "evidence" and phi_next is not None:
        phi_i = phi_next                       # decided from the last record (evidence_phi)
    else:
        phi_i = phi / factor ** (redesign_index - 1)
    for _ in range(21):
        best = None
        # observer roots from 1/50 to 5x the magnitude of the LQ poles
        probe = lq_design(a, b, mu, phi_i, -1.0)
        w = float(np.max(np.abs(np.roots(probe.m2))))
        for o in np.geomspace(w / 50, 5 * w, grid):
            try:
                ctrl = lq_design(a, b, mu, phi_i, -o)
            except DesignError:
                continue
            ov, st = _predict(a, b, ctrl, Ts, limits, r, r0, r1, t_step, steps)
            if ov <= max_overshoot_pct and (best is None or st < best.predicted_settling_s):
                best = DesignChoice(ctrl, ov, st)
        if best is not None:
            return best
        phi_i *= factor
    raise DesignError(f"no design with predicted overshoot <= {max_overshoot_pct} % for model "
                      f"{b}/{a} (phi raised up to {phi_i:g})")
