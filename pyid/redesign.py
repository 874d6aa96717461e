"""The redesign rule: which LQ design the toolchain applies for each estimation.

Goal (docs/method.md section 7, eq. (22)): no overshoot, and shorter settling as the model improves.

Rule ``zero_overshoot``:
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

Rule ``model_aware`` (the default; docs/method.md section 7, eqs. (22b)-(22d)): each candidate
is checked against the model error that the last record reveals, its validation model V
(:mod:`pyid.validation`):

  * the first redesign (C_2) keeps the scenario's phi, with the observer root of
    ``zero_overshoot``: the a-priori model is replaced by one identified in closed loop before
    any speed-up is asked for (the windsurfer's first step). It is checked against V as the new
    candidates below are (stable, small-gain, overshoot; not J^Delta); when it fails, the
    observer grid at phi, phi x factor, ... gives the passing candidate with the shortest
    settling on V (:func:`_first_on_v`), else the a-priori controller is kept when its record
    settled and kept the overshoot bound;
  * from C_3 on, the best record is the one of estimations 2, 3, ... with the shortest measured
    settling among those whose overshoot kept the bound (+ ``OVERSHOOT_TOL_PCT``); its
    controller, unchanged, is the **keep** candidate;
  * new candidates are designed from the identified model at the best record's phi and at
    phi / factor, each over the observer grid of ``zero_overshoot``. A new candidate passes when
    its loop with V is stable, the small-gain test (:func:`robustness`) is below 1, its overshoot
    on the model and on V is within the bound, and its predicted J^Delta (loop with V against
    loop with the model, common weights) is at most (1 + ``J_PREDICTED_TOL``) times the smallest
    measured J^Delta plus the noise floor :func:`J_floor`;
  * the passing candidate with the shortest settling on V is taken when it settles at least
    ``GAIN`` sooner on V than the keep candidate does on V; otherwise the best record's
    controller is kept;
  * when no record from the second on kept the bound and no new candidate passes, phi is
    raised by ``factor`` (at most 20 times) until one does; with none, the last record's
    controller runs again;
  * a new design whose record did worse than the best earlier one (:func:`judge`: settling
    more than ``SETTLING_TOL`` longer, J^Delta more than ``J_TOL`` larger, or the overshoot bound
    broken) made the loop worse: its phi and every faster one are not tried again.

When V does not describe the record it was fitted to, at any order it was fitted at (its fit
check, :func:`pyid.validation.fit_problem`), rule ``model_aware`` designs nothing
(:func:`_unvalidated`): it keeps the best record's controller (estimations 2, ...), else the
last record's, and the reason says that V was not used and why.

Rule ``fixed``: the scenario's mu, phi and observer every time.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from . import screening
from .controller import discretise
from .design import Controller, DesignError, lq_design
from .errors import PolynomialError
from .metrics import overshoot_pct, performance_error, settling_time, step_metrics
from .model_loop import loop_is_stable, simulate_loop

__all__ = ["DesignChoice", "choose_design", "robustness", "evidence_phi", "EVIDENCE_MARGIN", "Outcome", "judge",
           "SETTLING_TOL", "J_TOL", "J_PREDICTED_TOL", "GAIN", "OVERSHOOT_TOL_PCT", "J_FLOOR_SHARE",
           "J_floor"]

# rule model_aware (docs/method.md section 7): a record did worse than the best earlier one when
# its settling time is more than SETTLING_TOL longer or its J^Delta (common weights) more than
# J_TOL larger; a candidate passes when its predicted J^Delta on the validation model is at most
# (1 + J_PREDICTED_TOL) times the smallest measured one; a faster candidate is taken when its
# predicted settling time on the validation model is shorter by at least GAIN
SETTLING_TOL = 0.02
J_TOL = 0.10
# the overshoot bound of the rule is on predictions; a measured record keeps it when its
# overshoot is at most max_overshoot_pct + OVERSHOOT_TOL_PCT (the prediction's error budget)
OVERSHOOT_TOL_PCT = 0.5
J_PREDICTED_TOL = 0.05
GAIN = 0.02
# J^Delta below mu * (J_FLOOR_SHARE * |step|)^2 * record length -- an rms gap of 0.1 % of the
# step over the whole record -- is noise level: the J^Delta bounds never go below it (a model
# that is exact, J^Delta ~ 0, must not forbid every new design)
J_FLOOR_SHARE = 1e-3


# the search over a grid of observer roots is screened (pyid.screening: the grid predicted at
# once, every undecided candidate and the chosen one on the exact path); False: every candidate
# on the exact path (the tests compare the two; the choices are the same, bit for bit)
SCREEN = True


class _ScreenMiss(Exception):
    """The exact path contradicted a decision the screen was certain of: search again exactly."""


def J_floor(mu: float, step: float, duration: float) -> float:
    """The noise-level J^Delta: mu (J_FLOOR_SHARE |step|)^2 duration."""
    return float(mu * (J_FLOOR_SHARE * abs(step)) ** 2 * duration)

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
    """A redesign: the controller and its predictions on the model loop; under rule
    ``model_aware`` also on the validation model V (overshoot, settling, and J^Delta between the
    loop with V and the loop with the design model, common weights), why it was chosen, and
    ``kept_from`` = j > 0 when it is the controller of estimation j kept unchanged (then
    ``design_model`` is the model it was designed for)."""
    controller: Controller
    predicted_overshoot_pct: float
    predicted_settling_s: float
    validated_overshoot_pct: float = float("nan")
    validated_settling_s: float = float("nan")
    predicted_J_common: float = float("nan")
    reason: str = ""
    kept_from: int = 0
    design_model: object = None
    robustness: float = float("nan")     # max over w of |Delta(jw) T(jw)| (< 1: robustly stable)


@dataclass(frozen=True)
class Outcome:
    """What one record showed, as rule ``model_aware`` reads it: the controller that ran and the
    model it was designed for, and the measured settling time [s] (2 % band), overshoot [%]
    and J^Delta with the campaign's common weights."""
    controller: Controller
    design_model: object
    settling_s: float
    overshoot_pct: float
    J_common: float
    validated_settling_s: float = float("nan")   # its design's prediction on V (model_aware)

    @property
    def phi(self) -> float:
        return float(self.controller.phi)

    @classmethod
    def of(cls, design: DesignChoice, design_model, settling_s: float, overshoot_pct: float,
           J_common: float) -> "Outcome":
        """The outcome of a record run with ``design``'s controller; the prediction on V is
        kept for a new design only (a kept controller predicted nothing new)."""
        return cls(design.controller, design_model, float(settling_s), float(overshoot_pct),
                   float(J_common),
                   float("nan") if design.kept_from else float(design.validated_settling_s))


def judge(history, max_overshoot_pct: float, floor: float = 0.0) -> tuple[bool, str]:
    """(worse, why): did the last record of ``history`` (a list of :class:`Outcome`, oldest
    first, at least two) do worse than the best earlier one? ``floor``: the noise-level J^Delta
    (:func:`J_floor`). See the module docstring."""
    last, earlier = history[-1], history[:-1]
    best_st = min(o.settling_s for o in earlier)
    best_J = min(o.J_common for o in earlier)
    if not np.isfinite(last.settling_s) or last.settling_s > (1 + SETTLING_TOL) * best_st:
        return True, (f"settling {last.settling_s:.0f} s > {1 + SETTLING_TOL:g} x best earlier "
                      f"{best_st:.0f} s")
    if not last.J_common <= (1 + J_TOL) * best_J + floor:
        return True, f"J^Delta {last.J_common:.4g} > {1 + J_TOL:g} x best earlier {best_J:.4g}" + (
            f" + {floor:.3g}" if floor else "")
    if not last.overshoot_pct <= max_overshoot_pct + OVERSHOOT_TOL_PCT:
        return True, (f"overshoot {last.overshoot_pct:.2f} % > {max_overshoot_pct:g} + "
                      f"{OVERSHOOT_TOL_PCT:g} %")
    return False, "no worse than the best earlier record"


def _predict(a, b, ctrl, Ts, limits, r, r0, r1, t_step, steps=None):
    return _metrics(simulate_loop(a, b, discretise(ctrl, Ts, *limits), r, Ts), r0, r1, t_step, steps)


def _metrics(loop, r0, r1, t_step, steps):
    """(overshoot, settling) of a loop record: the single step, or the worst step of a profile."""
    if steps is None:
        return (overshoot_pct(loop.t, loop.y, r0, r1, t_step),
                settling_time(loop.t, loop.y, r0, r1, t_step))
    m = step_metrics(loop.t, loop.y, steps)
    return max(x.overshoot_pct for x in m), max(x.settling_time_s for x in m)


class _Checker:
    """Predictions of candidate controllers on the validation model V and on their design model:
    overshoot and settling on both, and J^Delta between the two loops (common weights)."""

    def __init__(self, V, Ts, limits, r, r0, r1, t_step, steps, common):
        self.V, self.Ts, self.limits, self.r = V, Ts, limits, r
        self.step, self.steps, self.common = (r0, r1, t_step), steps, common

    def check(self, ctrl, design_model, reason="", kept_from=0, max_overshoot=None) -> DesignChoice:
        """The predictions of ``ctrl``; with ``max_overshoot``, a candidate whose overshoot on
        its design model exceeds it is not simulated on V (it fails anyway: V fields inf)."""
        dm = design_model
        dc = discretise(ctrl, self.Ts, *self.limits)
        lm = simulate_loop(dm.a, dm.b, dc, self.r, self.Ts)       # dc is reset by each loop
        ov_m, st_m = _metrics(lm, *self.step, self.steps)
        if max_overshoot is not None and not ov_m <= max_overshoot:
            inf = float("inf")
            return DesignChoice(ctrl, ov_m, st_m, inf, inf, inf, reason, kept_from, dm, inf)
        rob = robustness(dm, self.V, ctrl, self.Ts)
        if not loop_is_stable(self.V.a, self.V.b, dc, self.Ts):
            inf = float("inf")
            return DesignChoice(ctrl, ov_m, st_m, inf, inf, inf, reason, kept_from, dm, rob)
        lv = simulate_loop(self.V.a, self.V.b, dc, self.r, self.Ts)
        ov, st = _metrics(lv, *self.step, self.steps)
        J = performance_error(lv.y, lm.y, lv.u, lm.u, self.Ts, *self.common).J
        return DesignChoice(ctrl, ov_m, st_m, ov, st, J, reason, kept_from, dm, rob)


def robustness(M, V, ctrl: Controller, Ts: float, points: int = 400) -> float:
    """max over w of |Delta(jw) T(jw)|, the small-gain test of the loop of C = q/p with M
    against the multiplicative model error Delta = V/M - 1 that the validation model reveals
    (docs/method.md eq. (22d)); T = b q / (a p + b q) is the complementary sensitivity of the
    loop with M. Below 1, every plant M (1 + s Delta), 0 <= s <= 1, between M and V is
    stabilised. Continuous-time frequency responses on a log grid from 1e-4 of the Nyquist
    frequency pi / Ts up to it: the loop bandwidths here are far below pi / Ts."""
    w = np.geomspace(1e-4 * np.pi / Ts, np.pi / Ts, points)
    s = 1j * w
    pv = np.polyval
    Mv, Vv = pv(M.b, s) / pv(M.a, s), pv(V.b, s) / pv(V.a, s)
    L = Mv * pv(ctrl.q, s) / pv(ctrl.p, s)
    with np.errstate(all="ignore"):
        val = np.abs((Vv / Mv - 1.0) * L / (1.0 + L))
    return float(np.max(val)) if np.all(np.isfinite(val)) else float("inf")


def _model_aware(a, b, *, mu, phi, observer, factor, max_overshoot_pct, Ts, limits, r, r0, r1,
                 t_step, grid, steps, history, validation, common, validation_problem="") -> DesignChoice:
    from .yk import Model
    M = Model.of(a, b)
    if not history:
        raise DesignError("rule model_aware needs the outcome of at least one record")
    chk = _Checker(validation, Ts, limits, r, r0, r1, t_step, steps, common)
    if validation_problem:
        return _unvalidated(chk, history, max_overshoot_pct, validation_problem)
    if len(history) == 1:
        c = choose_design(a, b, mu=mu, phi=phi, observer=observer, rule="zero_overshoot",
                          redesign_index=1, factor=factor, max_overshoot_pct=max_overshoot_pct,
                          Ts=Ts, limits=limits, r=r, r0=r0, r1=r1, t_step=t_step, grid=grid,
                          steps=steps)
        first = chk.check(c.controller, M)
        if _passes(first, max_overshoot_pct, np.inf, 0.0):
            return _with_reason(first, "first redesign: the scenario's phi with the identified model"
                                if first.controller.phi == phi else
                                f"first redesign: phi raised to {first.controller.phi:.4g} with the "
                                "identified model (no design at the scenario's phi kept the overshoot "
                                "bound on it)")
        return _first_on_v(first, chk, a, b, mu, phi, factor, grid, M, max_overshoot_pct, history[0])
    J_ref = min(o.J_common for o in history)
    floor = J_floor(common[0], r1 - r0, len(r) * Ts)
    J_max = (1 + J_PREDICTED_TOL) * J_ref + floor
    best = _best_record(history, max_overshoot_pct)
    if best is None:                      # no record kept its overshoot bound: only new designs
        hb = history[-1]
        keep = None
    else:
        hb = history[best]
        keep = _rerun(chk, history, best)
    # a new design (from the third record on) whose record did worse than the best earlier one
    # (judge) made the measured loop worse: the next design goes back to the best record's
    # controller (keep), and that bandwidth and faster ones are not tried again
    phi_failed = max((history[j].phi for j in range(2, len(history))
                      if np.isfinite(history[j].validated_settling_s)
                      and judge(history[:j + 1], max_overshoot_pct, floor)[0]), default=0.0)
    phis = (hb.phi, hb.phi / factor)
    grids = [(phi_i, _observer_grid(a, b, mu, phi_i, grid)) for phi_i in phis]
    candidates, top = _search_candidates(chk=chk, a=a, b=b, mu=mu, grids=grids, M=M,
                                         max_ov=max_overshoot_pct, J_max=J_max, phi_failed=phi_failed)
    if not candidates and keep is None:
        # nothing to keep and nothing passes at these weights: a slower loop, as rule
        # zero_overshoot raises phi (a two-step profile on the reactor, whose V of order 3 and 4
        # predicted its records' overshoot, once ended the run here)
        slower, phi_i = _slower_passing(chk, a, b, mu, hb.phi * factor, factor, grid, M,
                                        max_overshoot_pct, J_max, phi_failed, 20)
        if slower is not None:
            return _with_reason(slower, f"new design (phi {phi_i:.4g}, raised): no earlier record "
                                        "kept its overshoot bound and no design at phi "
                                        f"{phis[0]:.4g} or {phis[1]:.4g} passes the checks on the "
                                        f"validation model; settles in {slower.validated_settling_s:.0f} "
                                        "s on it")
        # none at all: the loop is left as it was measured (the last record's controller), as
        # when V cannot be used; the reason says that nothing passes
        j, phi_i = len(history) - 1, phi_i / factor            # the last phi tried
        nothing = ("rule model_aware: no record so far kept its overshoot bound and no new design "
                   "passes the checks on the validation model (stable, overshoot <= "
                   f"{max_overshoot_pct:g} %, J^Delta <= {J_max:.4g}), up to phi {phi_i:.4g}")
        try:
            last = _rerun(chk, history, j)
        except PolynomialError as exc:      # a V the checks cannot use (improper)
            raise DesignError(f"{nothing}; and the last record's controller cannot be checked on "
                              f"it: {exc}") from exc
        return _with_reason(last, f"keep the controller of estimation {j + 1} (the last record): no "
                                  "record from the second on kept its overshoot bound, and no new "
                                  "design passes the checks on the validation model (stable, "
                                  f"overshoot <= {max_overshoot_pct:g} %, J^Delta <= {J_max:.4g}) up "
                                  f"to phi {phi_i:.4g}")
    if keep is None:
        return _with_reason(top, f"new design (phi {top.controller.phi:.4g}): no earlier record kept "
                                 f"its overshoot bound; settles in {top.validated_settling_s:.0f} s "
                                 "on the validation model")
    if not candidates:
        return _with_reason(keep, f"keep the controller of estimation {best + 1} (best record): no "
                                  "new design passes the checks on the validation model (stable, "
                                  f"overshoot <= {max_overshoot_pct:g} %, J^Delta <= {J_max:.4g})")
    if top.validated_settling_s <= (1 - GAIN) * keep.validated_settling_s:
        kept_st = (f"against {keep.validated_settling_s:.0f} s for the controller of estimation {best + 1}"
                   if np.isfinite(keep.validated_settling_s) else
                   f"where the controller of estimation {best + 1} never settles")
        return _with_reason(top, f"new design (phi {top.controller.phi:.4g}): settles in "
                                 f"{top.validated_settling_s:.0f} s on the validation model {kept_st}, "
                                 f"J^Delta predicted {top.predicted_J_common:.4g} <= {J_max:.4g}")
    return _with_reason(keep, f"keep the controller of estimation {best + 1} (best record): the best "
                              f"new design settles in {top.validated_settling_s:.0f} s on the "
                              f"validation model against {keep.validated_settling_s:.0f} s for the "
                              f"kept one, not at least {GAIN:.0%} sooner")


def _best_record(history, max_ov):
    """The best record from the second on (estimation 1 ran the a-priori design): the shortest
    measured settling among those that kept the overshoot bound; None when none did."""
    kept_bound = [j for j in range(1, len(history))
                  if history[j].overshoot_pct <= max_ov + OVERSHOOT_TOL_PCT]
    return (min(kept_bound, key=lambda j: (history[j].settling_s, history[j].J_common))
            if kept_bound else None)


def _unvalidated(chk, history, max_ov, problem: str) -> DesignChoice:
    """Rule model_aware when the validation model of the last record does not describe it
    (``problem``, :func:`pyid.validation.fit_problem`) at any order it was fitted at: no model
    of the record can be trusted with a new design (M fits it worse than V, and a first-order M
    of a third-order plant, designed for unchecked, overshot by 747 %). The loop is left as it
    was measured: the best record's controller (estimations 2, ...: the shortest settling among
    those that kept the overshoot bound), else the controller of the last record, unchanged;
    the reason says that V was not used and why."""
    n = len(history)
    why = f"the validation model of record {n} is not used: {problem}"
    best = _best_record(history, max_ov)
    j = best if best is not None else n - 1
    keep = _rerun(chk, history, j)
    what = "best record" if best is not None else "the last record"
    return _with_reason(keep, f"keep the controller of estimation {j + 1} ({what}): no new design "
                              f"can be checked ({why})")


def _failed_checks(c: DesignChoice, max_ov) -> str:
    """What of the checks on V (stability, (22d), overshoot) candidate ``c`` fails."""
    if not np.isfinite(c.validated_settling_s) and not np.isfinite(c.validated_overshoot_pct):
        return "its loop with the validation model is unstable"
    why = []
    if not c.validated_overshoot_pct <= max_ov:
        why.append(f"overshoot {c.validated_overshoot_pct:.2f} % on the validation model > {max_ov:g} %")
    if not c.robustness < 1.0:
        why.append(f"small-gain test {c.robustness:.3g} >= 1")
    if not np.isfinite(c.validated_settling_s):
        why.append("it never settles on the validation model")
    return ", ".join(why) or "it fails the checks on the validation model"


def _first_on_v(first: DesignChoice, chk, a, b, mu, phi, factor, grid, M, max_ov,
                h0: "Outcome") -> DesignChoice:
    """The first redesign when the validation model V of record 1 predicts that the design of
    rule zero_overshoot (``first``) fails a check on V (stable, (22d), overshoot): the
    candidates of the observer grid at phi, then phi x factor, ... (at most 20 times, as
    zero_overshoot raises phi) that pass on M and on V, the shortest settling on V first;
    else the a-priori controller when record 1 settled and kept the overshoot bound (one that
    never settled is no better a bet than ``first``); else ``first``, saying what V predicts."""
    why = _failed_checks(first, max_ov)
    top, phi_i = _slower_passing(chk, a, b, mu, phi, factor, grid, M, max_ov, np.inf, 0.0, 21)
    if top is not None:
        slower = f"phi {phi_i:.4g}" + ("" if phi_i == phi else " (raised)")
        return _with_reason(top, f"first redesign: the zero_overshoot design fails on the "
                                 f"validation model ({why}); at {slower} the best "
                                 "design that passes on it settles in "
                                 f"{top.validated_settling_s:.0f} s on it")
    if not np.isfinite(h0.settling_s):
        c1 = "never settled in record 1"
    elif not h0.overshoot_pct <= max_ov + OVERSHOOT_TOL_PCT:
        c1 = f"broke the overshoot bound in record 1 ({h0.overshoot_pct:.2f} %)"
    else:
        return _with_reason(_rerun(chk, [h0], 0),
                            "keep the a-priori controller (estimation 1): the first redesign "
                                  f"fails on the validation model ({why}), and so does every "
                                  "design from the identified model up to phi "
                                  f"{phi_i / factor:.4g}")
    return _with_reason(first, "first redesign: the scenario's phi with the identified model, "
                               f"although the validation model predicts that it fails ({why}): "
                               f"no slower design passes, and the a-priori controller {c1}")


def _slower_passing(chk, a, b, mu, phi_i, factor, grid, M, max_ov, J_max, phi_failed, levels):
    """The top candidate of the first observer grid at phi_i, phi_i x factor, ... (at most
    ``levels`` of them, as rule zero_overshoot raises phi) that has a passing one: (top, its
    phi); or (None, the first phi not tried: a grid whose design fails ends the search)."""
    for _ in range(levels):
        try:
            grids = [(phi_i, _observer_grid(a, b, mu, phi_i, grid))]
        except DesignError:
            break
        _, top = _search_candidates(chk=chk, a=a, b=b, mu=mu, grids=grids, M=M, max_ov=max_ov,
                                    J_max=J_max, phi_failed=phi_failed)
        if top is not None:
            return top, phi_i
        phi_i *= factor
    return None, phi_i


def _rerun(chk, history, j: int) -> DesignChoice:
    """The controller of record j + 1, unchanged (kept_from j + 1), with its predictions on
    the model it was designed for and on V."""
    return chk.check(history[j].controller, history[j].design_model, "", j + 1)


def _passes(c: DesignChoice, max_ov, J_max, phi_failed) -> bool:
    """A new candidate of rule model_aware passes its checks on V (see the module docstring)."""
    return bool(np.isfinite(c.validated_settling_s) and c.robustness < 1.0
                and c.predicted_overshoot_pct <= max_ov and c.validated_overshoot_pct <= max_ov
                and c.predicted_J_common <= J_max and not c.controller.phi <= phi_failed * (1 + 1e-9))


def _exact_check(chk, a, b, mu, phi_i, o, M, max_ov):
    """The exact path's DesignChoice of one grid point, or None when its design fails."""
    try:                            # a design, or its discretisation, that fails is no candidate
        return chk.check(lq_design(a, b, mu, phi_i, -o), M, max_overshoot=max_ov)
    except DesignError:
        return None


def _search_candidates(**search) -> tuple:
    """(passing new candidates, top) of rule model_aware over ``search``'s grids: screened
    (:func:`_screened_candidates`) when SCREEN, on the exact path when the screen cannot
    decide or SCREEN is off; top is the shortest settling on V (then the smallest J^Delta),
    None when no candidate passes."""
    found = _screened(_screened_candidates, **search) if SCREEN else _NOT_SCREENED
    if found is not _NOT_SCREENED:
        return found
    candidates = _exact_candidates(**search)
    top = (min(candidates, key=lambda c: (c.validated_settling_s, c.predicted_J_common))
           if candidates else None)
    return candidates, top


def _exact_candidates(chk, a, b, mu, grids, M, max_ov, J_max, phi_failed) -> list:
    """The passing new candidates, every grid point on the exact path, in grid order."""
    out = []
    for phi_i, obs in grids:
        for o in obs:
            c = _exact_check(chk, a, b, mu, phi_i, o, M, max_ov)
            screening.STATS["exact"] += 1
            if c is not None and _passes(c, max_ov, J_max, phi_failed):
                out.append(c)
    return out


def _decide(value, margin, bound):
    """True / False: value <= bound whatever the error within margin; None: undecided."""
    if not np.isfinite(margin):
        return None
    if not np.isfinite(value):
        return bool(value <= bound)
    if value + margin <= bound:
        return True
    if value - margin > bound:
        return False
    return None


def _screened_candidates(chk, a, b, mu, grids, M, max_ov, J_max, phi_failed):
    """(passing candidates, top) as :func:`_exact_candidates` and the rule's min would give
    them: each grid predicted at once (:mod:`pyid.screening`), a grid point the screen cannot
    decide on the exact path, the top (and any candidate it cannot be told from) on the exact
    path. A candidate from the screen is (settling on V, J^Delta, its margin, phi, o)."""
    V, Ts, limits, r = chk.V, chk.Ts, chk.limits, chk.r
    (r0, r1, t_step), steps = chk.step, chk.steps
    found = []                      # in grid order: DesignChoice (exact) or a screened tuple
    for phi_i, obs in grids:
        if phi_i <= phi_failed * (1 + 1e-9):     # no candidate of this weight can pass
            continue
        g = screening.design_grid(a, b, mu, phi_i, obs, Ts, limits)
        if g is None:
            found += [("exact", phi_i, o) for o in obs]
            continue
        all_ = np.arange(obs.size)
        LM = screening.loop_grid(g, all_, M.a, M.b, r, Ts)
        vm = screening.step_values(LM, Ts, r0, r1, t_step, steps)
        if vm is None:
            found += [("exact", phi_i, o) for o in obs]
            continue
        ov_m, dov_m = vm[0], vm[1]
        todo = np.zeros(obs.size, bool)          # needs the exact path
        alive = np.zeros(obs.size, bool)         # passed every check so far
        for j in all_:
            if not (g.ok[j] and LM.ok[j]):
                todo[j] = True
                continue
            d = _decide(ov_m[j], dov_m[j], max_ov)
            if d is None:
                todo[j] = True
            elif d:
                alive[j] = True
        idx = np.flatnonzero(alive)
        rob = screening.robustness_grid(M, V, g.p[idx], g.q[idx], Ts)
        keep = []
        for k, j in enumerate(idx):       # the small-gain test: below 1 passes
            if rob[k] < 1.0 - 1e-8:
                keep.append(j)
            elif not (np.isfinite(rob[k]) and rob[k] >= 1.0 + 1e-8):
                todo[j] = True            # near 1, or not finite: the exact path decides
        idx = np.array(keep, int)
        LV = screening.loop_grid(g, idx, V.a, V.b, r, Ts)
        LMi = screening.LoopGrid(idx, LM.y[idx], LM.u[idx], LM.dy[idx], LM.du[idx], LM.rho[idx],
                                 LM.ok[idx], LM.sure[idx])
        vv = screening.step_values(LV, Ts, r0, r1, t_step, steps)
        J, dJ = screening.performance_errors(LV, LMi, Ts, *chk.common)
        for k, j in enumerate(idx):
            if LV.sure[k] and LV.rho[k] >= 1.0 + 1e-9:
                continue                  # unstable with V: fails
            if not LV.ok[k] or not vv[3][k]:
                todo[j] = True
                continue
            if not np.isfinite(vv[2][k]):
                continue                  # never settles on V: fails
            d_ov = _decide(vv[0][k], vv[1][k], max_ov)
            d_J = _decide(J[k], dJ[k], J_max)
            if d_ov is False or d_J is False:
                continue
            if d_ov is None or d_J is None:
                todo[j] = True
                continue
            found.append(("screened", phi_i, obs[j], float(vv[2][k]), float(J[k]), float(dJ[k])))
        for j in np.flatnonzero(todo):
            found.append(("exact", phi_i, obs[j]))
        screening.STATS["screened"] += int(obs.size - todo.sum())
    # the exact path for what the screen left open (in grid order: min keeps the first of ties)
    order = {}
    for n_, (phi_i, obs) in enumerate(grids):
        for m_, o in enumerate(obs):
            order[(phi_i, float(o))] = (n_, m_)
    found.sort(key=lambda f: order[(f[1], float(f[2]))])
    cands = []                      # (settling, J, margin, exact DesignChoice or None, phi, o)
    for f in found:
        if f[0] == "screened":
            cands.append((f[3], f[4], f[5], None, f[1], f[2]))
            continue
        screening.STATS["exact"] += 1
        c = _exact_check(chk, a, b, mu, f[1], f[2], M, max_ov)
        if c is not None and _passes(c, max_ov, J_max, phi_failed):
            cands.append((c.validated_settling_s, c.predicted_J_common, 0.0, c, f[1], f[2]))
    if not cands:
        return [], None
    best_st = min(c[0] for c in cands)
    near = [c for c in cands if c[0] == best_st]
    c0 = min(near, key=lambda c: c[1])
    exact = []
    for c in near:                  # every candidate that could be the top: on the exact path
        if c[1] - c[2] <= c0[1] + c0[2]:
            e = c[3] or _exact_check(chk, a, b, mu, c[4], c[5], M, max_ov)
            if e is None or not _passes(e, max_ov, J_max, phi_failed) or e.validated_settling_s != c[0]:
                raise _ScreenMiss(f"screen and exact path disagree at phi {c[4]:g}, observer {c[5]:g}")
            exact.append(e)
    top = min(exact, key=lambda c: (c.validated_settling_s, c.predicted_J_common))
    return cands, top


_NOT_SCREENED = object()


def _screened(search, *args, **kwargs):
    """``search(*args, **kwargs)`` (a screened search), or _NOT_SCREENED when the exact path must
    decide: the exact path contradicted the screen (:class:`_ScreenMiss`), or the screen or an
    input failed numerically (the exact path then gives its own result or its own error)."""
    try:
        return search(*args, **kwargs)
    except Exception:               # _ScreenMiss included; the exact path decides
        screening.STATS["fallbacks"] += 1
        return _NOT_SCREENED


def _exact_prediction(a, b, mu, phi_i, o, Ts, limits, r, r0, r1, t_step, steps):
    """The exact path's DesignChoice (predictions on the model loop) of one grid point of rule
    zero_overshoot, or None when its design, or its discretisation, fails."""
    try:                            # a design, or its discretisation, that fails is no candidate
        ctrl = lq_design(a, b, mu, phi_i, -o)
        return DesignChoice(ctrl, *_predict(a, b, ctrl, Ts, limits, r, r0, r1, t_step, steps))
    except DesignError:
        return None


def _exact_fastest(a, b, mu, phi_i, obs, Ts, limits, r, r0, r1, t_step, steps, max_ov):
    """Rule zero_overshoot on one grid, every point on the exact path: the first grid point
    with the shortest predicted settling among those within the overshoot bound, or None."""
    best = None
    for o in obs:
        screening.STATS["exact"] += 1
        c = _exact_prediction(a, b, mu, phi_i, o, Ts, limits, r, r0, r1, t_step, steps)
        if c is not None and c.predicted_overshoot_pct <= max_ov and (
                best is None or c.predicted_settling_s < best.predicted_settling_s):
            best = c
    return best


def _screened_fastest(a, b, mu, phi_i, obs, Ts, limits, r, r0, r1, t_step, steps, max_ov):
    """:func:`_exact_fastest` with the grid screened (:mod:`pyid.screening`): a point the
    screen cannot decide, and the chosen one, on the exact path."""
    g = screening.design_grid(a, b, mu, phi_i, obs, Ts, limits)
    if g is None:
        return _NOT_SCREENED
    L = screening.loop_grid(g, np.arange(obs.size), a, b, r, Ts)
    vals = screening.step_values(L, Ts, r0, r1, t_step, steps)
    if vals is None:
        return _NOT_SCREENED
    ov, dov, st, sure = vals
    point = (Ts, limits, r, r0, r1, t_step, steps)
    best, best_st, best_exact = None, None, None
    for j, o in enumerate(obs):
        d = _decide(ov[j], dov[j], max_ov) if g.ok[j] and L.ok[j] and sure[j] else None
        if d is None:                        # on the exact path
            screening.STATS["exact"] += 1
            c = _exact_prediction(a, b, mu, phi_i, o, *point)
            if c is not None and c.predicted_overshoot_pct <= max_ov and (
                    best is None or c.predicted_settling_s < best_st):
                best, best_st, best_exact = j, c.predicted_settling_s, c
            continue
        screening.STATS["screened"] += 1
        if d and (best is None or st[j] < best_st):
            best, best_st, best_exact = j, float(st[j]), None
    if best is None or best_exact is not None:
        return best_exact
    c = _exact_prediction(a, b, mu, phi_i, obs[best], *point)
    if c is None or not (c.predicted_overshoot_pct <= max_ov and c.predicted_settling_s == best_st):
        raise _ScreenMiss(f"screen and exact path disagree at phi {phi_i:g}, observer {obs[best]:g}")
    return c


def _observer_grid(a, b, mu, phi_i, grid):
    """Observer roots from 1/50 to 5x the magnitude of the LQ poles (log grid)."""
    probe = lq_design(a, b, mu, phi_i, -1.0)
    w = float(np.max(np.abs(np.roots(probe.m2))))
    return np.geomspace(w / 50, 5 * w, grid)


def _with_reason(c: DesignChoice, reason: str) -> DesignChoice:
    return dataclasses.replace(c, reason=reason)


def choose_design(a, b, *, mu: float, phi: float, observer, rule: str, redesign_index: int,
                  factor: float, max_overshoot_pct: float, Ts: float, limits, r, r0: float,
                  r1: float, t_step: float, grid: int = 48, steps=None,
                  phi_next: float | None = None, history=None, validation=None,
                  common=None, validation_problem: str = "") -> DesignChoice:
    """Apply the redesign rule for the ``redesign_index``-th redesign (see the module docstring).

    ``steps`` (a list of :class:`pyid.metrics.SetpointStep`) makes the prediction use every step
    of a set-point profile (the worst overshoot and settling time); without it the single step
    r0 -> r1 at t_step is used. Rule ``model_aware`` also needs ``history`` (the
    :class:`Outcome` of every record so far), ``validation`` (the validation model V of the last
    record, a :class:`pyid.yk.Model`) and ``common`` (the campaign's (mu, phi) of J^Delta);
    ``validation_problem`` (:attr:`pyid.validation.ValidationModel.problem`), when not empty,
    says that V does not describe the last record: then V approves no design."""
    if rule == "model_aware":
        if validation is None or common is None:
            raise DesignError("rule model_aware needs the validation model and the common weights")
        return _model_aware(a, b, mu=mu, phi=phi, observer=observer, factor=factor,
                            max_overshoot_pct=max_overshoot_pct, Ts=Ts, limits=limits, r=r, r0=r0,
                            r1=r1, t_step=t_step, grid=grid, steps=steps, history=list(history or []),
                            validation=validation, common=common,
                            validation_problem=validation_problem)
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
    for k in range(21):
        try:
            obs = _observer_grid(a, b, mu, phi_i, grid)
        except DesignError as exc:
            if k == 0:
                raise
            raise DesignError(f"no design with predicted overshoot <= {max_overshoot_pct} % for "
                              f"model {b}/{a}: none up to phi {phi_i / factor:g}, and at phi "
                              f"{phi_i:g} {exc}") from exc
        args = (a, b, mu, phi_i, obs, Ts, limits, r, r0, r1, t_step, steps, max_overshoot_pct)
        best = _screened(_screened_fastest, *args) if SCREEN else _NOT_SCREENED
        if best is _NOT_SCREENED:
            best = _exact_fastest(*args)
        if best is not None:
            return best
        phi_i *= factor
    unstable = np.any(np.roots(a).real >= 0)
    raise DesignError(f"no design with predicted overshoot <= {max_overshoot_pct} % for model "
                      f"{b}/{a} (phi raised up to {phi_i:g})"
                      + ("; the model has an open-loop pole in the closed right half-plane, and with it "
                         "(and the design's integral action) a stable loop's set-point step always "
                         "overshoots: raise design.redesign.max_overshoot_pct or use "
                         "design.redesign.rule: fixed" if unstable else ""))
