"""One comparison table per record: every identified model against the same yardsticks.

The rows are the dual-YK models (modified, standard) and the baselines of :mod:`pyid.baselines`
identified on the same record. For each model:

* **gain error**: (K_model - K_secant) / K_secant in %, against the large-signal secant gain of
  the set-point step, K_secant = (y_1 - y_0) / (u(y_1) - u(y_0)), from two steady states of the
  plant (:func:`fmu_secant_gain`: the FMU's Model Exchange root search at y_op and at the final
  set point, with the plant's own parameters). A linear model that is to bring the loop from
  y_0 to y_1 needs this gain, not the small-signal one;
* **loop gap**: rms of y between the plant loop and the loop of the in-loop controller with the
  model (the sampled model loop of :mod:`pyid.model_loop`), in the output's units;
* **design** (optional, ``design`` given): the controller that the experiment's next redesign
  would design from this model (the caller passes that exact call, :func:`pyid.redesign.choose_design`),
  its *predicted* overshoot and settling time (its model loop with the model it was designed from)
  and what it *achieves* on the model loop of the **reference model**: the row with the smallest
  loop gap on this record, i.e. the model that reproduces the plant loop best (its ``note`` says so).
  The reference is chosen by the measured loop gap, not by method, so no method is favoured by
  construction; the reference row's achieved values equal its predicted ones.

Pure math apart from :func:`fmu_secant_gain` (which reads the FMU); no files are written here.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .controller import discretise
from .errors import PyidError
from .model_loop import simulate_loop
from .yk import Model

__all__ = ["ComparisonRow", "Candidate", "StepSpec", "secant_gain", "fmu_secant_gain", "evaluate",
           "loop_gap"]

NAN = float("nan")


@dataclass(frozen=True)
class Candidate:
    """A model to compare: scheme name, order before reduction (-1: failed), model or None."""
    scheme: str
    order: int
    model: Model | None
    note: str = ""


@dataclass(frozen=True)
class StepSpec:
    """The set-point step and loop of the record: period, valve limits (deviations), reference."""
    Ts: float
    limits: tuple
    r: np.ndarray
    r0: float
    r1: float
    t_step: float
    steps: list | None = None      # a set-point profile (pyid.metrics.SetpointStep): worst step


@dataclass(frozen=True)
class ComparisonRow:
    scheme: str
    order: int
    model: Model | None
    loop_gap: float
    gain: float
    tau: float
    gain_error_pct: float
    predicted_overshoot_pct: float = NAN
    predicted_settling_s: float = NAN
    achieved_overshoot_pct: float = NAN
    achieved_settling_s: float = NAN
    note: str = ""
    secant_gain: float = NAN


def secant_gain(y0: float, y1: float, u0: float, u1: float) -> float:
    """(y1 - y0) / (u1 - u0); ValueError-free: NaN when the two inputs coincide."""
    du = u1 - u0
    return float((y1 - y0) / du) if du != 0 else NAN


def fmu_secant_gain(sc, y0: float, y1: float, fmu=None) -> tuple[float, str]:
    """(K_secant, note) of the step y0 -> y1 (user units) on the scenario's plant FMU.

    The steady-state inputs at y0 and y1 are found by the FMU's Model Exchange root search
    (:func:`pyid.linearize.linearise`, ``.op.u``) with the plant's own start values; ``fmu`` may
    be the run's :class:`pyid.plant.FMUArchive` (default: the scenario's FMU file). A plant
    without Model Exchange (or whose root search fails) gets them by the Co-Simulation
    steady-state search, and the note says so; a failed search or no step gives NaN and says
    why in the note.
    """
    from .linearize import linearise
    from .plant import FMUArchive, Signal
    if y1 == y0:
        return NAN, "no set-point step: secant gain undefined"
    inp = Signal(sc.plant.input.name, sc.plant.input.scale, sc.plant.input.offset)
    out = Signal(sc.plant.output.name, sc.plant.output.scale, sc.plant.output.offset)
    # the same for every record of a run: an archive (one run's FMU) remembers it
    key = (y0, y1, inp, out, repr(sorted(sc.plant.start_values.items())))
    cache = fmu.__dict__.setdefault("_secant_gains", {}) if isinstance(fmu, FMUArchive) else {}
    if key in cache:
        return cache[key]
    fmu = sc.fmu_path if fmu is None else fmu
    try:
        u0 = linearise(fmu, inp, out, y0, sc.plant.start_values).op.u
        u1 = linearise(fmu, inp, out, y1, sc.plant.start_values).op.u
    except PyidError as exc:
        # no Model Exchange (or its search failed): the Co-Simulation steady-state search
        try:
            op0, op1 = _steady_states(sc, fmu, inp, out, (y0, y1))
        except PyidError as exc2:
            cache[key] = (NAN, f"secant gain unavailable: {exc2} (Model Exchange: {exc})")
        else:
            how = {op0.method, op1.method}      # the search may still use Model Exchange
            note = ("steady states by the Co-Simulation search"
                    if how == {"Co-Simulation steady-state search"}
                    else f"steady states by the operating-point search ({', '.join(sorted(how))})")
            cache[key] = (secant_gain(y0, y1, op0.u, op1.u), note)
    else:
        cache[key] = (secant_gain(y0, y1, u0, u1), "")
    return cache[key]


def _steady_states(sc, fmu, inp, out, ys) -> list:
    """The operating points (user units) at the outputs ``ys`` by the operating-point search:
    its Model Exchange root search where that converges, else the Co-Simulation search (the FMU
    initialised at trial inputs and simulated until its output settles)."""
    from .operating_point import find_operating_point
    from .plant import FMUArchive
    own = not isinstance(fmu, FMUArchive)
    archive = FMUArchive(fmu) if own else fmu
    try:
        return [find_operating_point(archive, inp, out, y, sc.plant.input.range, sc.sampling_time,
                                     sc.plant.tolerance, sc.plant.start_values) for y in ys]
    finally:
        if own:
            archive.close()


def loop_gap(model: Model, ctrl, spec: StepSpec, y_plant) -> float:
    """rms(y_plant - y of the loop of ``ctrl`` with ``model``) on the record's reference."""
    ml = simulate_loop(model.a, model.b, discretise(ctrl, spec.Ts, *spec.limits), spec.r, spec.Ts)
    return float(np.sqrt(np.mean((np.asarray(y_plant, float) - ml.y) ** 2)))


def _gain_tau(model: Model) -> tuple[float, float]:
    gain = model.gain
    tau = float(1.0 / model.a[1]) if model.a.size == 2 and model.b.size == 1 else NAN
    return gain, tau


def _step_metrics(model: Model, ctrl, spec: StepSpec) -> tuple[float, float]:
    """Overshoot and settling of ``ctrl`` on the model loop of ``model``, measured exactly as the
    redesign rule measures its predictions (pyid.redesign._predict)."""
    from .redesign import _predict
    return _predict(model.a, model.b, ctrl, spec.Ts, spec.limits, spec.r, spec.r0, spec.r1,
                    spec.t_step, spec.steps)


def evaluate(candidates, in_loop, spec: StepSpec, y_plant, K_secant: float,
             design=None, secant_note: str = "") -> list[ComparisonRow]:
    """The comparison rows of one record (see the module docstring).

    ``in_loop``: the controller of the record (continuous :class:`pyid.design.Controller`);
    ``y_plant``: the plant loop's noise-free output (deviations); ``design``: None, or a callable
    model -> :class:`pyid.redesign.DesignChoice` (the experiment's next redesign for that model).
    A model whose loop or design fails gets NaN in those columns and the reason in ``note``.
    """
    rows = []
    for c in candidates:
        if c.model is None:
            rows.append(ComparisonRow(c.scheme, c.order, None, NAN, NAN, NAN, NAN, note=c.note,
                                      secant_gain=K_secant))
            continue
        gain, tau = _gain_tau(c.model)
        notes = [c.note] if c.note else []
        try:
            gap = loop_gap(c.model, in_loop, spec, y_plant)
        except PyidError as exc:
            gap = NAN
            notes.append(f"loop gap: {exc}")
        err = (gain - K_secant) / K_secant * 100.0 if np.isfinite(K_secant) and K_secant else NAN
        if secant_note:
            notes.append(secant_note)
        rows.append(ComparisonRow(c.scheme, c.order, c.model, gap, gain, tau, err,
                                  note="; ".join(notes), secant_gain=K_secant))
    if design is None:
        return rows
    finite = [r for r in rows if np.isfinite(r.loop_gap)]
    if not finite:
        return rows
    ref = min(finite, key=lambda r: r.loop_gap)
    out = []
    for row in rows:
        if row.model is None:
            out.append(row)
            continue
        notes = [row.note] if row.note else []
        try:
            choice = design(row.model)
            ach = _step_metrics(ref.model, choice.controller, spec)
            pred = (choice.predicted_overshoot_pct, choice.predicted_settling_s)
            if row is ref:
                notes.append("reference model (smallest loop gap): 'achieved' is on its loop")
        except PyidError as exc:
            pred, ach = (NAN, NAN), (NAN, NAN)
            notes.append(f"design: {exc}")
        out.append(ComparisonRow(row.scheme, row.order, row.model, row.loop_gap, row.gain, row.tau,
                                 row.gain_error_pct, pred[0], pred[1], ach[0], ach[1],
                                 "; ".join(notes), row.secant_gain))
    return out
