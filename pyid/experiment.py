"""Estimations: run the loop on the plant FMU -> identify -> design -> next record (docs/method.md 7).

Estimation i (i = 1..E, or until the campaign stops under ``estimations: auto``):
  1. C_i is chosen by the redesign rule of :mod:`pyid.redesign`: C_1 is the a-priori LQ design
     from model_0 (the nominal model) with the scenario's mu, phi and observer; C_2, C_3, ... are
     designed from model_{i-1} or, under rule ``model_aware``, an earlier controller is kept
     unchanged (then its design model is the model it was designed for);
  2. one closed-loop record is taken on the plant FMU with C_i in the loop (the **in-loop**
     controller of this record) and, with measurement noise, its noise-free twin (the
     reference response, on which every performance figure is measured);
  3. the model loop (C_i with its design model) is simulated on the same reference: y_c, u_c of
     J^Delta (15);
  4. during the record the online identifier block (:mod:`pyid.identifier`) advances the
     filters every step and updates n_R by recursive least squares; after it, the iterations of
     :func:`pyid.yk.identify` start from that estimate and run on the record with C_i as the
     in-loop controller for every iteration; the last model is model_i; under rule
     ``model_aware`` the validation model of the record (:mod:`pyid.validation`) is fitted;
  5. model_i is used to choose C_{i+1}, which is applied to the plant for the next record.

After the last record, the comparison table of every record (:mod:`pyid.comparison`: the
standard scheme and the baselines on the same record) is computed, while the figure worker draws
the last figures: no design depends on it. A run that fails computes the tables of its finished
estimations before it stops; an interrupted one stops at once.

Results are written as the run goes (see :mod:`pyid.results`), comparison.csv after the last
record; a failure says where it stopped.
"""
from __future__ import annotations

import dataclasses
import os
import warnings
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from . import interrupt, poly
from .controller import discretise
from .cosim import (ControllerBlock, NoiseBlock, PlantBlock, Record, Recorder, ReferenceBlock,
                    RunError, run)
from .design import Controller, DesignError, lq_design
from .identifier import OnlineIdentifier
from .errors import OperatingPointError, PlantError
from .linearize import first_order, linearise
from .metrics import (PLANT_LOOP_TOL, PerformanceError, noise_free_input, performance_error, tail_step,
                      setpoint_steps, step_metrics, tail_error)
from .model_loop import LoopRecord, simulate_loop
from .operating_point import (OperatingPoint, PlantStarter, RecordStart, SetpointCheck, _Search,
                              check_setpoints,
                              default_settle_time, find_operating_point)
from .plant import (FMUArchive, FMUPlant, Signal, check_communication_step, check_input_range, check_mapping,
                    check_start_values, declared_unit, inspect_fmu)
from .campaign import stop_reason
from .redesign import Outcome, choose_design, evidence_phi
from .standard_yk import identify_standard
from .results import ResultWriter, results_error
from .validation import ValidationModel, validation_model
from .scenario import Scenario, load_scenario, revalidated
from .yk import Identification, Model, identify

__all__ = ["Estimation", "run_experiment", "nominal_model", "ExperimentError"]


from .errors import ExperimentError  # noqa: E402  (re-exported)


@dataclass(frozen=True)
class Estimation:
    """One estimation: the record taken with C_i in the loop and what was learnt from it.

    Signals are in the scenario's units (K, cm³/s). In the plant-loop record (and
    plant_loop.csv, reference_response.csv) ``y`` and ``u`` are absolute; ``r`` and ``y_meas``
    (what the controller sees), ``y_dev`` and ``u_dev`` are deviations from the operating point.
    model_loop.csv has ``r``, ``y``, ``u`` absolute and ``y_dev``, ``u_dev`` as deviations.

    Parameters
    ----------
    index : int
        i = 1, 2, ...
    design_model : Model
        The model C_i was designed for: model_{i-1} (model_0: the nominal model), or an earlier
        model when the redesign rule kept an earlier controller.
    controller : Controller
        C_i, the controller in the loop for this record (``.to_tf()`` for python-control).
    record : pyid.cosim.Record
        The plant-loop record, one row per sample: k, t [s], r, y, y_dev, y_meas, u, u_dev and
        the monitored outputs (``record["y"]``: a numpy column); ``plant`` is its DataFrame.
    model_loop : LoopRecord
        C_i with ``design_model`` on the same reference (y_c, u_c of eq. (15));
        ``.frame()`` gives a DataFrame.
    overshoot_pct, settling_time_s : float
        Of the reference response (the noise-free twin of the record; the record itself when
        sigma = 0), eqs. (24)-(25) [%, s]; settling into the 2 % band.
    J : PerformanceError
        J^Delta of eq. (15) with this design's weights (mu, phi of C_i), its y-term and u̇-term,
        on the reference response.
    identification : Identification
        The iterations on this record; ``.model`` (also ``Estimation.model``) is model_i.
    y_loop_gap : float
        rms(y_plant - y_model_loop) [K].
    comparison : list of ComparisonRow
        The comparison table of this record (:mod:`pyid.comparison`): the modified and the
        standard scheme and the baselines of :mod:`pyid.baselines`, each with its gain error,
        loop gap and (with ``compare_designs``) design.
    tail_error : float
        max |y - r| over the last fifth of the record [K].
    record_tail_error : float
        The same on the noisy record's plant output y (not its measurement), the loop as it
        ran; ``tail_error`` when sigma = 0.
    converged : bool
        ``tail_error`` and ``record_tail_error`` < 20 % of the last set-point step
        (:func:`pyid.metrics.tail_step`): the run's goal check (a record that misses it ends
        the run with exit code 3, "set point never reached").
    predicted_overshoot_pct, predicted_settling_s : float
        The redesign rule's prediction on the model loop [%, s].
    settling_time_5pct_s : float
        Settling time into the 5 % band (eq. (25) with 0.05) [s].
    J_common : PerformanceError
        J^Delta with the weights of the campaign's first design (mu, phi of C_1) for every
        estimation: one yardstick for the whole campaign (docs/method.md section 9).
    plant_loop_converged : bool
        ``tail_error`` and ``record_tail_error`` < :data:`pyid.metrics.PLANT_LOOP_TOL` (5 %) of
        the last set-point step; what a sweep counts as "stabilised".
    design : DesignChoice
        The redesign rule's choice of C_i with its predictions and reason (rule ``model_aware``:
        also on the validation model of the record before).
    validation : ValidationModel or None
        Rule ``model_aware``: V of this record (:mod:`pyid.validation`), against which the next
        design's candidates are checked.
    reference_record : pyid.cosim.Record or None
        The reference response: the same columns as ``record`` for the same controller on the
        same FMU without measurement noise (None when sigma = 0: the record is its own reference
        response); every metric above is measured on it. ``reference`` is its DataFrame.

    Attributes
    ----------
    plant, reference : pandas.DataFrame
        ``record`` and the reference response as DataFrames, built when first read.

    Examples
    --------
    >>> import tempfile
    >>> import pyid
    >>> est = pyid.run_experiment(pyid.load_scenario("scenarios/short.yaml"),
    ...                           tempfile.mkdtemp(), progress=False)[0]
    >>> est.index, list(est.plant.columns[:4]), est.model_loop.frame().shape
    (1, ['k', 't', 'r', 'y'], (1500, 5))
    >>> bool(est.J.J == est.J.J_y + est.J.J_du), est.model.to_tf().ninputs
    (True, 1)
    """
    index: int
    design_model: Model
    controller: Controller
    record: Record                      # the plant loop (numpy columns; .plant: DataFrame)
    model_loop: LoopRecord
    overshoot_pct: float
    settling_time_s: float
    J: PerformanceError
    identification: Identification
    y_loop_gap: float                   # rms(y_plant - y_model_loop), K
    comparison: list                    # [pyid.comparison.ComparisonRow]: schemes, baselines
    tail_error: float                   # max |y - r| over the last fifth of the record
    converged: bool                     # plant-loop check: both tail errors < 20 % of the step
    predicted_overshoot_pct: float      # model loop of the design (redesign rule's prediction)
    predicted_settling_s: float
    start: RecordStart = None           # how the record's first sample came about
    steps: tuple = ()                   # StepMetrics of every set-point step (noise-free output)
    settling_time_5pct_s: float = float("nan")
    J_common: PerformanceError = None   # J^Delta with the first design's weights
    plant_loop_converged: bool = False  # both tail errors < PLANT_LOOP_TOL of the step
    design: "object" = None             # DesignChoice of C_i
    validation: ValidationModel = None  # rule model_aware: V of this record
    reference_record: Record = None     # the noise-free twin (None: sigma = 0), the metrics' record
    record_tail_error: float = float("nan")  # tail_error of the noisy record's plant output

    @cached_property
    def plant(self):
        """The plant-loop record as a pandas DataFrame (built on first use)."""
        return self.record.frame()

    @cached_property
    def reference(self):
        """The reference response as a pandas DataFrame (``plant`` when sigma = 0)."""
        return self.plant if self.reference_record is None else self.reference_record.frame()

    @property
    def outcome(self) -> Outcome:
        """What this record showed, as the redesign rule ``model_aware`` reads it."""
        Jc = self.J_common or self.J
        if self.design is None:
            return Outcome(self.controller, self.design_model, float(self.settling_time_s),
                           float(self.overshoot_pct), float(Jc.J))
        return Outcome.of(self.design, self.design_model, self.settling_time_s,
                          self.overshoot_pct, Jc.J)

    CONVERGED_SHARE = 0.2

    @property
    def steps_settled(self) -> bool:
        """Every set-point step settled into its 2 % band before the next step (or the record's
        end). Not the same as the exit code 3 of the CLI, which says that the loop never came
        near its set point (see :func:`pyid.results.goal_problem`)."""
        return all(m.reached for m in self.steps)

    @property
    def model(self) -> Model:
        return self.identification.model


def _signal(spec) -> Signal:
    return Signal(spec.name, spec.scale, spec.offset)


@dataclass(frozen=True)
class Preparation:
    """What a run establishes before its first record (docs/method.md section 8)."""
    nominal: Model
    op: OperatingPoint
    setpoints: list                     # [SetpointCheck] for every distinct set-point value
    steps: list                         # [SetpointStep] of the set-point profile
    settle_time: float

    @property
    def unreachable(self) -> list:
        return [c for c in self.setpoints if not c.reachable]


def _archive(sc: Scenario) -> FMUArchive:
    """The scenario's FMU, read (extracted on first use); PlantError naming file and key."""
    try:
        return FMUArchive(sc.fmu_path)
    except PlantError as exc:
        where = ""
        if not sc.fmu_path.exists() and not Path(sc.plant.fmu).expanduser().is_absolute():
            where = (f" (plant.fmu '{sc.plant.fmu}' is relative to the scenario file's folder: "
                     f"{sc.fmu_path.resolve()})")
        raise PlantError(f"{sc.source or sc.name}: plant.fmu: {exc}{where}") from exc


def check_scenario(sc: Scenario, archive: FMUArchive | None = None) -> None:
    """The checks of a scenario against its FMU's model description that need no simulation:
    the mapped variables, the start values (plant and nominal.linearise), the input range
    against the declared limits, the communication step. A run makes them before it takes its
    results folder, so that bad input leaves an earlier run's results as they are. PlantError
    naming the file and key."""
    if archive is None:
        with _archive(sc) as archive:
            return check_scenario(sc, archive)
    inp, out = _signal(sc.plant.input), _signal(sc.plant.output)
    rng = sc.plant.input.range
    src = sc.source or sc.name
    md = archive.md
    for key, check in (
            ("plant.fmu", lambda: inspect_fmu(archive.path, md)),
            ("plant.start_values", lambda: check_start_values(md, archive.path, sc.plant.start_values)),
            ("plant.input.name", lambda: check_mapping(md, archive.path, "input", [inp], sc.plant.start_values)),
            ("plant.input.range", lambda: check_input_range(md, archive.path, inp, rng, sc.plant.start_values)),
            ("plant.output.name", lambda: check_mapping(md, archive.path, "output", [out], sc.plant.start_values)),
            ("plant.monitor", lambda: check_mapping(md, archive.path, "output",
                                                    [_signal(m) for m in sc.plant.monitor], sc.plant.start_values)),
            ("sampling_time", lambda: check_communication_step(md, archive.path, sc.sampling_time)),
            # applied alone in the linearisation (docs/method.md): checked as plant.start_values
            ("nominal.linearise.start_values", lambda: check_start_values(
                md, archive.path, sc.nominal.linearise.start_values) if sc.nominal.linearise else None)):
        try:
            check()
        except PlantError as exc:
            raise PlantError(f"{src}: {key}: {exc}") from exc
    for key, spec in (("plant.input.unit", sc.plant.input), ("plant.output.unit", sc.plant.output)):
        fu = declared_unit(md, spec.name)
        if spec.unit and fu and spec.unit != fu and spec.scale == 1.0 and spec.offset == 0.0:
            # the identity mapping says the user unit is the FMU's: one of the two is wrong
            warnings.warn(f"{src}: {key}: '{spec.unit}', but {archive.path.name} declares '{fu}' for "
                          f"'{spec.name}' and the mapping is the identity (scale 1, offset 0); the "
                          f"exported controller will say '{spec.unit}'", stacklevel=2)


#: the phase of a run before it takes its folder (an interruption there writes nothing)
PREFLIGHT = "preflight"


def preflight(sc: Scenario, archive: FMUArchive) -> Preparation:
    """What a run finds before it takes its results folder: :func:`prepare` (the scenario
    against the FMU, the operating point, the set points, the nominal model), then the first
    controller's design from the nominal model and its discretisation. An error here is bad
    input; it leaves the folder as it is.

    Raises
    ------
    PlantError, OperatingPointError
        As :func:`prepare`.
    ExperimentError
        No controller can be designed from the nominal model with the scenario's weights and
        observer, or discretised at its sampling time.
    """
    prep = prepare(sc, archive)
    lo, hi = sc.plant.input.range
    src = sc.source or sc.name
    m = prep.nominal
    where = _nominal_source(sc)
    try:
        ctrl = lq_design(m.a, m.b, sc.design.mu, sc.design.phi, sc.design.observer)
        dc = discretise(ctrl, sc.sampling_time, lo - prep.op.u, hi - prep.op.u)
    except DesignError as exc:
        raise ExperimentError(f"{src}: design (mu, phi, observer): the first controller cannot be designed "
                              f"from the nominal model {m.b}/{m.a} ({where}): {exc}") from exc
    # a controller so slow that the record would hardly move (phi: 1e20) gave no error until
    # the identification's filters failed, opaquely, after the folder was taken
    _, r = design_reference(sc)
    step = float(np.max(np.abs(r))) if r.size else 0.0
    if step > 0:
        with np.errstate(all="ignore"):
            y = simulate_loop(m.a, m.b, dc, r, sc.sampling_time).y
        moved = float(np.max(np.abs(y))) if np.all(np.isfinite(y)) else np.inf
        if moved < MIN_RESPONSE * step:
            raise ExperimentError(
                f"{src}: design (mu, phi): the first controller hardly moves the output: on the nominal "
                f"model ({where}) the loop's output moves by at most {moved:.3g} within the horizon, "
                f"{100 * moved / step:.2g} % of the set-point change {step:.4g} (at least "
                f"{100 * MIN_RESPONSE:g} % is needed for a record that excites the plant); lower phi/mu "
                f"(now {sc.design.phi / sc.design.mu:.3g}) or lengthen the horizon")
    return prep


def _check_writer(writer, sc: Scenario, out_dir) -> None:
    """A caller's writer must be made for this run: for its folder and its scenario (one for
    another folder or scenario wrote this run's records into that folder, mixed with the other
    scenario's status and tables)."""
    if not isinstance(writer, ResultWriter):
        raise ExperimentError(f"run_experiment: writer must be a pyid.results.ResultWriter, got "
                              f"{type(writer).__name__}")
    if out_dir is not None:
        mine, its = Path(out_dir).expanduser().resolve(), writer.requested.resolve()
        if mine != its:
            raise ExperimentError(f"run_experiment: writer writes into {writer.requested}, not into "
                                  f"out_dir {out_dir}; give the same folder to both, or omit one")
    theirs = writer.scenario
    same = theirs is sc or (isinstance(theirs, Scenario) and
                            theirs.model_dump(warnings=False) == sc.model_dump(warnings=False))
    if not same:
        name = getattr(theirs, "name", type(theirs).__name__)
        raise ExperimentError(f"run_experiment: writer was made for scenario {name!r}, not for this "
                              f"run's scenario {sc.name!r} ({sc.source or 'not from a file'}); make it "
                              "with ResultWriter(out_dir, sc)")


def design_reference(sc: Scenario) -> tuple[ReferenceBlock, np.ndarray]:
    """The set-point block of a record and its samples over the record (deviations from y_op),
    the reference the designs' model loops are simulated with."""
    ref = ReferenceBlock(sc.setpoint_profile(), sc.operating_point.y)
    return ref, np.array([ref.value(k * sc.sampling_time) for k in range(sc.steps)])


#: the least peak output of the first controller's loop on the nominal model, as a fraction of
#: the largest set-point change, that :func:`preflight` accepts
MIN_RESPONSE = 0.01


def prepare(sc: Scenario, archive: FMUArchive) -> Preparation:
    """Operating point, set-point reachability and nominal model, before any record.

    Raises
    ------
    OperatingPointError
        u_op outside the input range, a set point that no input in the range can hold (unless
        ``operating_point.allow_unreachable_setpoint``), a nominal linearisation on a limit.
    """
    check_scenario(sc, archive)
    inp, out = _signal(sc.plant.input), _signal(sc.plant.output)
    rng = sc.plant.input.range
    y_op = sc.operating_point.y
    src = sc.source or sc.name
    search = _Search(archive, inp, out, rng, sc.sampling_time, sc.plant.tolerance, sc.plant.start_values)
    try:
        try:
            op = find_operating_point(archive, inp, out, y_op, rng, sc.sampling_time, sc.plant.tolerance,
                                      sc.plant.start_values, u_given=sc.operating_point.u, search=search)
        except OperatingPointError as exc:
            if str(exc).startswith(src):
                raise
            raise OperatingPointError(f"{src}: {exc}") from exc
        except PlantError as exc:
            raise OperatingPointError(f"{src}: the steady-state search for the "
                                      f"operating point failed: {exc}") from exc
        if op.method == "given":
            _check_given_input(sc, search, op)
        try:
            checks = check_setpoints(search, [s.value for s in sc.setpoint], y_op, op.u)
        except PlantError as exc:
            if not sc.operating_point.allow_unreachable_setpoint:
                raise OperatingPointError(f"{sc.source or sc.name}: the steady-state check of the set "
                                          f"points failed: {exc}") from exc
            checks = [SetpointCheck(float(s.value), True, float("nan"), f"not checked: {exc}")
                      for s in sc.setpoint]
    finally:
        search.close()
    bad = [c for c in checks if not c.reachable]
    if bad and not sc.operating_point.allow_unreachable_setpoint:
        c = bad[0]
        need = f"about {c.u_needed:.4g}" if np.isfinite(c.u_needed) else "an input"
        raise OperatingPointError(
            f"{sc.source or sc.name}: set point {c.value:g} cannot be held in steady state: it needs "
            f"{need} of {sc.plant.input.name} (user units), outside plant.input.range "
            f"[{rng[0]:g}, {rng[1]:g}]; set operating_point.allow_unreachable_setpoint: true to run "
            "anyway")
    if sc.nominal.polynomials is not None:
        model = Model.of(sc.nominal.polynomials.den, sc.nominal.polynomials.num)
    else:
        nsv = sc.nominal.linearise.start_values
        try:
            lin = linearise(archive, inp, out, y_op, nsv, sc.nominal.linearise.relative_step, u_range=rng)
        except OperatingPointError as exc:
            if "did not converge" in str(exc):
                _nominal_limit(sc, archive, inp, out, nsv, exc)
            raise type(exc)(f"{src}: nominal.linearise: {exc}") from exc
        except PlantError as exc:              # the FMU, or a model it cannot linearise
            raise PlantError(f"{src}: nominal.linearise: {exc}") from exc
        try:
            model = Model.of(*first_order(lin))
        except PlantError as exc:
            raise PlantError(f"{src}: nominal.linearise (no nominal.polynomials given): {exc}; give "
                             "nominal.polynomials") from exc
    _check_gain_sign(sc, model, op, checks)
    steps = setpoint_steps(sc.setpoint_profile(), y_op, sc.horizon)
    settle = sc.operating_point.settle_time or default_settle_time(model.a)
    return Preparation(model, op, checks, steps, settle)


def _check_gain_sign(sc, model, op, checks) -> None:
    """The nominal model's steady-state gain must have the plant's sign, which the set-point
    checks measured on the FMU (each set point's input against u_op). A model of the wrong sign
    designs a controller that drives the plant away from the set point: the run failed late and
    opaquely ("Sylvester matrix is singular", a filter "not Hurwitz") after taking the folder."""
    a, b = np.asarray(model.a, float), np.asarray(model.b, float)
    if a[-1] == 0 or b[-1] == 0:
        return                       # an integrating model, or one without a steady-state gain
    gain = float(b[-1] / a[-1])
    for c in checks:
        du, dy = c.u_needed - op.u, c.value - op.y
        if not (np.isfinite(du) and np.isfinite(gain)) or du == 0 or dy == 0:
            continue
        if (dy / du > 0) == (gain > 0):
            return
        where = _nominal_source(sc)
        raise OperatingPointError(
            f"{sc.source or sc.name}: the nominal model ({where}) has steady-state gain {gain:.4g}, "
            f"but the plant's is {'positive' if dy / du > 0 else 'negative'}: set point {c.value:g} "
            f"needs {sc.plant.input.name} = {c.u_needed:.4g} against u_op = {op.u:.4g} (user units); "
            "a controller designed from it would drive the output away from the set point; check the "
            "sign of the model's numerator")


def _check_given_input(sc, search, op) -> None:
    """A given operating_point.u must hold operating_point.y in steady state (within
    operating_point.tolerance): else every record would drift away from the operating point."""
    src = sc.source or sc.name
    try:
        y_ss = search.steady_output(op.u)
    except PlantError as exc:
        if sc.operating_point.allow_unreachable_setpoint:
            return                       # the steady-state checks are waived for this FMU
        raise OperatingPointError(f"{src}: the steady-state check of operating_point.u failed: {exc}") \
            from exc
    if not abs(y_ss - op.y) <= sc.operating_point.tolerance:
        raise OperatingPointError(
            f"{src}: operating_point.u = {op.u:g} does not hold operating_point.y = {op.y:g}: its "
            f"steady-state output is {y_ss:.6g} (operating_point.tolerance "
            f"{sc.operating_point.tolerance:g}); omit operating_point.u to let the steady-state "
            "search find it")


def _nominal_source(sc) -> str:
    """Where the nominal model comes from, as the errors name it."""
    return ("nominal.polynomials" if sc.nominal.polynomials is not None
            else "the nominal linearisation (nominal.linearise)")


def _nominal_limit(sc, archive, inp, out, nsv, exc) -> None:
    """Explain a failed nominal steady-state search when the nominal model cannot reach y_op with
    an input in the range (its valve saturates there, so df/du = 0 and the root finder stalls)."""
    rng = sc.plant.input.range
    search = _Search(archive, inp, out, rng, sc.sampling_time, sc.plant.tolerance, nsv)
    try:
        y_lo, y_hi = search.ends()
        y_op = sc.operating_point.y
        if (y_lo - y_op) * (y_hi - y_op) > 0:
            need = search.needed_input(y_op)
            raise OperatingPointError(
                f"{sc.source or sc.name}: the nominal linearisation (nominal.linearise.start_values "
                f"{dict(nsv)}) has no steady state at {out.name} = {y_op:g} with {inp.name} inside "
                f"plant.input.range [{rng[0]:g}, {rng[1]:g}]: it would need about {need:.4g}, so its "
                "operating point sits on the valve limit, where the input has no effect (df/du = 0); "
                "choose other nominal start values or give nominal.polynomials") from exc
    except PlantError as other:
        if isinstance(other, OperatingPointError) and "nominal linearisation" in str(other):
            raise
    finally:
        search.close()


def design_steps(steps) -> tuple:
    """(r0, r1, t_step, profile) for :func:`pyid.redesign.choose_design` from the set-point steps:
    the first step, and the whole profile when there is more than one step (else None)."""
    first = steps[0] if steps else None
    r0, r1, t_step = (first.r_from, first.r_to, first.time) if first else (0.0, 0.0, 0.0)
    return r0, r1, t_step, (list(steps) if len(steps) > 1 else None)


def _scenario_arg(sc, who: str) -> Scenario:
    """``sc`` of the public functions: a Scenario (validated again: one changed with
    model_copy(update=...) is not) or a scenario file's path."""
    if isinstance(sc, (str, os.PathLike)):           # a scenario file, as the CLI takes it
        return load_scenario(sc)
    if not isinstance(sc, Scenario):
        raise ExperimentError(f"{who}: sc must be a Scenario (pyid.load_scenario) or the path of a "
                              f"scenario file, got {type(sc).__name__}")
    return revalidated(sc)


def nominal_model(sc: Scenario):
    """The nominal model of estimation 1 and the operating-point input, before any record.

    Runs the same preparation as :func:`run_experiment` (docs/method.md section 8): the FMU's
    steady-state search and the checks of the operating point and the set points, then the
    nominal model (the scenario's polynomials, or the FMU's first-order linearisation).

    Parameters
    ----------
    sc : Scenario
        From :func:`load_scenario`.

    Returns
    -------
    (Model, float)
        model_0 (deviations, user units) and u at the operating point (user units).

    Raises
    ------
    PlantError, OperatingPointError
        The FMU, its mapping, the operating point or a set point fails its check.

    Examples
    --------
    >>> import pyid
    >>> model0, u_op = pyid.nominal_model(pyid.load_scenario("scenarios/short.yaml"))
    >>> round(u_op, 3), model0.a.size
    (1.503, 2)
    """
    sc = _scenario_arg(sc, "nominal_model")
    with FMUArchive(sc.fmu_path) as archive:
        prep = prepare(sc, archive)
    return prep.nominal, prep.op.u


def _compare_schemes(sc, df, ctrl, model, ident, Ts, limits, r, y_dev, index=None, r_design=None,
                     step=(0.0, 0.0, 0.0), profile=None, archive=None,
                     compare_designs=False, rule_inputs=None) -> list:
    """All schemes and the baselines (:mod:`pyid.baselines`) on the same record, as the rows of
    :func:`pyid.comparison.evaluate`: gain error against the FMU's secant gain of the first
    set-point step (r0, r1, t_step = ``step``), loop gap with the in-loop controller (rms of y),
    and with ``compare_designs`` the design of the next redesign (the same :func:`choose_design`
    call as estimation ``index + 1``) from each model."""
    from .baselines import identify_baselines
    from .comparison import Candidate, StepSpec, evaluate, fmu_secant_gain
    u_dev, y_meas = df["u_dev"], df["y_meas"]
    rows = [Candidate("modified (n_R only)", poly.degree(ident.model.a), ident.model)]
    if sc.identification.standard_order:
        name = f"standard (R order {sc.identification.standard_order}, balanced truncation)"
        try:
            st = identify_standard(u_dev, y_meas, Ts, ctrl, model, sc.identification.standard_order)
            rows.append(Candidate(name, st.full_order, st.reduced))
        except Exception as exc:   # the comparison never stops the experiment; it is reported
            rows.append(Candidate(name, -1, None, f"failed: {exc}"))
    for method, b, err in identify_baselines(u_dev, y_meas, Ts):
        rows.append(Candidate(method, b.order, b.model, b.note) if b is not None
                    else Candidate(method, -1, None, f"failed: {err}"))
    r0, r1, t_step = step
    spec = StepSpec(Ts, limits, r, r0, r1, t_step, profile)
    y_op = sc.operating_point.y
    K_sec, sec_note = fmu_secant_gain(sc, y_op + r0, y_op + r1, archive)
    rd = sc.design.redesign

    def next_design(m):
        return choose_design(m.a, m.b, mu=sc.design.mu, phi=sc.design.phi,
                             observer=sc.design.observer, rule=rd.rule, redesign_index=index,
                             factor=rd.factor, max_overshoot_pct=rd.max_overshoot_pct, Ts=Ts,
                             limits=limits, r=r_design, r0=r0, r1=r1, t_step=t_step, steps=profile,
                             **(rule_inputs or {}))
    design = next_design if compare_designs else None
    return evaluate(rows, ctrl, spec, y_dev, K_sec, design, sec_note)


def run_experiment(sc: Scenario, out_dir: Path | None = None, progress: bool | None = None,
                   writer: ResultWriter | None = None,
                   compare_designs: bool = False, comparison: bool = True) -> list[Estimation]:
    """Run a scenario's estimations on its plant FMU (docs/method.md section 7).

    Each estimation designs C_i, takes one closed-loop record on the FMU with it, simulates
    the model loop, identifies model_i from the record and writes its results as it goes.

    Parameters
    ----------
    sc : Scenario, str or pathlib.Path
        From :func:`load_scenario`, or the path of a scenario file (loaded with it).
    out_dir : str or pathlib.Path, optional
        Results folder (default ``sc.output_dir``): summary.csv, iterations.csv, the records,
        figures and report.md (see :mod:`pyid.results`).
    progress : bool, optional
        Show a progress bar; default when stderr is a terminal.
    writer : ResultWriter, optional
        Writes the results; default a :class:`pyid.results.ResultWriter` on ``out_dir``.
    compare_designs : bool
        Also design a controller from every model of the comparison table (:mod:`pyid.comparison`;
        about one redesign's time per row and record, so off by default).
    comparison : bool
        Build the comparison table of every record (the standard scheme and the baselines on the
        same record); False leaves ``Estimation.comparison`` and comparison.csv empty (a sweep's
        variants, which report none of it).

    Returns
    -------
    list of Estimation
        One per estimation, in order.

    Raises
    ------
    PlantError
        The FMU cannot serve as the plant (also its subclasses for the operating point).
    RunError
        The co-simulation stopped (FMU error, NaN, Ctrl-C); the record up to there is on disk.
    ExperimentError, DesignError, IdentificationError
        A design or an identification failed; the message names the estimation.

    Examples
    --------
    >>> import tempfile
    >>> import pyid
    >>> sc = pyid.load_scenario("scenarios/short.yaml")
    >>> out = tempfile.mkdtemp()
    >>> [e.index for e in pyid.run_experiment(sc, out, progress=False)]
    [1]
    >>> import pathlib; (pathlib.Path(out) / "status.txt").read_text().split(":")[0]
    'finished'
    """
    sc = _scenario_arg(sc, "run_experiment")
    if out_dir is not None and not isinstance(out_dir, (str, os.PathLike)):
        raise ExperimentError(f"run_experiment: out_dir must be a folder's path (str or Path), got "
                              f"{type(out_dir).__name__}")
    if writer is not None:
        _check_writer(writer, sc, out_dir)
    out_dir = Path(out_dir).expanduser() if out_dir else sc.output_dir
    writer = writer or ResultWriter(out_dir, sc)
    archive = None                   # read once, extracted once: every FMU use of the run shares it
    plant = None
    results = []
    pending = []                     # (position in results, _compare_schemes arguments)
    i, stage = 0, ""
    prep = None
    if not writer._locked:           # own the folder only once the run can start: bad input
        interrupt.phase(0, PREFLIGHT)
        archive = _archive(sc)       # (the scenario against the FMU, an operating point or a
        try:                         # nominal model not found, weights no design meets) leaves
            prep = preflight(sc, archive)       # an earlier run's results as they are
        except BaseException:
            archive.close()
            raise
        # from here the folder is taken (locked, then cleaned): no longer the preflight, and a
        # signal during the taking is held and raised inside the try below, which records it
        # (it landed between the cleaning and the try once: the earlier results were gone
        # while stderr said nothing was written; a probe's find)
        interrupt.phase(0, "setup")
        writer._opened_by_start = True
        with interrupt.deferred(raise_after=False):
            writer.open()
    try:
        interrupt.raise_pending()                # a signal held while the folder was taken
        archive = archive or _archive(sc)
        if prep is None:             # the caller's writer owns the folder already
            writer.phase(0, "operating point")
            prep = preflight(sc, archive)
        model, u_op, steps = prep.nominal, prep.op.u, prep.steps
        lo, hi = sc.plant.input.range
        Ts, N = sc.sampling_time, sc.steps
        monitors = [m.name for m in sc.plant.monitor]
        plant = FMUPlant(sc.fmu_path, [_signal(sc.plant.input)],
                         [_signal(sc.plant.output)] + [_signal(m) for m in sc.plant.monitor],
                         tolerance=sc.plant.tolerance, start_values=dict(sc.plant.start_values),
                         archive=archive, initial_inputs=[u_op])
        plant.check_step(Ts)
        starter = PlantStarter(plant, u_op, sc.operating_point.y, sc.operating_point.tolerance,
                               prep.settle_time, Ts)
        writer.start(model, u_op, prep)
        r0, r1, t_step, profile = design_steps(steps)
        rd = sc.design.redesign
        ref, r_design = design_reference(sc)
        limits = (lo - u_op, hi - u_op)
        cols = ["r", "y", "y_dev", "y_meas", "u", "u_dev", *monitors]
        phi_failed = 0.0                              # rule evidence: largest phi that failed
        stopped = None
        common = None                                 # C_1's (mu, phi): J^Delta's one yardstick
        for i in range(1, sc.max_records + 1):
            writer.phase(i, "design" if i == 1 else "redesign")          # where a stop happened
            phi_next = None
            V_last = results[-1].validation if results else None     # rule model_aware's V
            if rd.rule == "evidence" and i >= 3:      # C_2 as zero_overshoot; then the evidence
                last = results[-1]
                phi_next, phi_failed, _why = evidence_phi(
                    last.controller.phi, rd.factor, last.settling_time_s, last.predicted_settling_s,
                    last.overshoot_pct, rd.max_overshoot_pct, phi_failed)
            try:
                choice = choose_design(
                    model.a, model.b, mu=sc.design.mu, phi=sc.design.phi,
                    observer=sc.design.observer, rule="fixed" if i == 1 else rd.rule,
                    redesign_index=i - 1, factor=rd.factor, max_overshoot_pct=rd.max_overshoot_pct,
                    Ts=Ts, limits=limits, r=r_design, r0=r0, r1=r1, t_step=t_step, steps=profile,
                    phi_next=phi_next, history=[e.outcome for e in results],
                    validation=V_last.model if V_last else None, common=common,
                    validation_problem=V_last.problem if V_last else "")
            except DesignError as exc:
                raise ExperimentError(f"estimation {i}: controller design from model "
                                      f"{model.b}/{model.a} failed: {exc}") from exc
            ctrl = choice.controller
            if choice.kept_from:               # a kept controller runs with the model it was designed for
                model = choice.design_model
            dc = discretise(ctrl, Ts, *limits)
            start = starter.start()
            rec = Recorder(cols, writer.plant_loop_path(i), sc.output.flush_every)
            online = OnlineIdentifier(Ts, ctrl, model)
            blocks = [ref, PlantBlock(plant, Ts, "u", ["y", *monitors]),
                      NoiseBlock(sc.noise.sigma, sc.noise.seed + 1000 * (i - 1), N, sc.operating_point.y),
                      ControllerBlock(dc, u_op), online, rec]
            writer.phase(i, "co-simulation")
            run(blocks, N, Ts, progress=progress, label=f"{sc.name} estimation {i}")
            df = rec.record()
            ref_df = df
            if sc.noise.sigma > 0:
                # the reference response: the same controller on the same plant without
                # measurement noise; every performance figure of the estimation is measured on
                # it (docs/method.md section 9), the identification uses the noisy record
                writer.phase(i, "noise-free twin")
                starter.start()
                twin = Recorder(cols, writer.reference_path(i), sc.output.flush_every)
                run([ref, PlantBlock(plant, Ts, "u", ["y", *monitors]),
                     NoiseBlock(0.0, 0, N, sc.operating_point.y),
                     ControllerBlock(discretise(ctrl, Ts, *limits), u_op), twin],
                    N, Ts, progress=False)
                ref_df = twin.record()
            writer.phase(i, "model loop")
            r = df["r"]
            ml = simulate_loop(model.a, model.b, dc, r, Ts)           # dc is reset by the loop
            writer.model_loop(i, ml)
            u_dev = df["u_dev"]
            y_dev = ref_df["y_dev"]
            # eq. (15) on the reference response: noise-free y, and the u the controller gives
            # for it (26); with sigma = 0 the record is its own reference response
            u_nf = noise_free_input(discretise(ctrl, Ts, *limits), r, y_dev)
            J = performance_error(y_dev, ml.y, u_nf, ml.u, Ts, ctrl.mu, ctrl.phi)
            if i == 1:
                common = (ctrl.mu, ctrl.phi)           # the campaign's yardstick: C_1's weights
            J_common = performance_error(y_dev, ml.y, u_nf, ml.u, Ts, *common)
            t = df["t"]
            writer.phase(i, "identification")
            ident = identify(u_dev, df["y_meas"], Ts, ctrl, model,
                             iterations=sc.identification.iterations, tol=sc.identification.tol,
                             min_excitation=sc.identification.min_excitation,
                             initial_nR=online.n_R)
            tail = tail_error(y_dev, r)
            # the noisy record's own plant output (not its measurement): the loop as it ran.
            # Its noise-driven input can hold the valve on a limit while the noise-free twin
            # converges (phi 1e-10: 52 % short against 12 %); the checks take the worse one
            rec_tail = tail if ref_df is df else tail_error(df["y_dev"], r)
            worst = max(tail, rec_tail)
            sm = tuple(step_metrics(t, y_dev, steps))
            ov = max((m.overshoot_pct for m in sm), default=float("nan"))
            st = max((m.settling_time_s for m in sm), default=float("nan"))
            st5 = max((m.settling_time_s for m in step_metrics(t, y_dev, steps, band=0.05)),
                      default=float("nan"))
            step_size = tail_step(steps)              # the step the tail is judged against
            est = Estimation(i, model, ctrl, df, ml, ov, st, J, ident,
                             float(np.sqrt(np.mean((y_dev - ml.y) ** 2))), [],
                             tail, worst < Estimation.CONVERGED_SHARE * step_size,
                             choice.predicted_overshoot_pct, choice.predicted_settling_s, start, sm,
                             st5, J_common, worst < PLANT_LOOP_TOL * step_size, choice, None,
                             None if ref_df is df else ref_df, rec_tail)
            # the figures read nothing of the validation model and the comparison: they are
            # drawn while those are computed (after the last record, the summary figures too)
            last = i == sc.max_records or (sc.estimations == "auto" and stop_reason(results + [est]))
            writer.figures(est, results + [est] if last else None)
            V = None
            if rd.rule == "model_aware":
                writer.phase(i, "validation model")
                V = validation_model(u_dev, df["y_meas"], Ts, ident.model)
            est = dataclasses.replace(est, validation=V)
            writer.estimation(est)
            if comparison:                # its table comes after the records (_add_comparisons)
                pending.append((len(results), (
                    sc, df, ctrl, model, ident, Ts, limits, r, y_dev, i, r_design,
                    (r0, r1, t_step), profile, archive, compare_designs,
                    {"history": [e.outcome for e in results]
                     + [Outcome.of(choice, model, st, ov, J_common.J)],
                     "validation": V.model, "common": common} if V is not None else None)))
            results.append(est)
            model = ident.model
            if sc.estimations == "auto":
                stopped = stop_reason(results)
                if stopped:
                    break
        if sc.estimations == "auto":
            stopped = stopped or f"max_estimations = {sc.max_estimations} reached"
        writer.stopped = stopped
        failed_at = _add_comparisons(results, pending, writer)
        if failed_at:
            i, stage = failed_at[0], ", comparison table"
            raise failed_at[1]
    except Exception as exc:
        if pending:                   # the tables of the finished estimations, as far as they go
            try:
                _add_comparisons(results, pending, writer)
            except Exception:         # the run's own error is the one reported
                pass
        rec_path = writer.plant_loop_path(i, make=False)
        where = (f"; the record up to there is in {rec_path}"
                 if isinstance(exc, RunError) and rec_path else "")
        def message(e):               # the record's own label ("<name> estimation i: ") once
            text = _without(_without(str(e), f"{sc.name} estimation {i}: "), f"estimation {i}: ")
            return f"estimation {i}{stage}: {text}{where}" if i else f"before the first record: {e}"
        err = _failed(writer, exc, message)
        if i:
            try:
                err.where = message(err)     # the estimation it stopped in: the command line says it
            except AttributeError:           # an exception type without attributes of its own
                pass
        if err is not exc:
            raise err from exc
        raise
    except BaseException as exc:      # interrupted: a notebook's Ctrl-C, or a signal
        _stopped(writer, exc)
        raise
    finally:
        # a signal during the closing is held (it escaped every handler here: status.txt stayed
        # "running" and the lock stayed; a probe's find) and raised in the try below, which
        # records it
        with interrupt.deferred(raise_after=False):
            if plant is not None:
                plant.close()
            if archive is not None:
                archive.close()
    from .export import after_run
    try:
        interrupt.raise_pending()               # a signal held by the closing above
        after_run(writer.dir, sc, results, u_op, writer)   # controllers.json; output.export: the next controller
        writer.finish(results)
    except Exception as exc:
        err = _failed(writer, exc, lambda e: f"report: {e}")
        if err is not exc:
            raise err from exc
        raise
    except BaseException as exc:
        _stopped(writer, exc)
        raise
    return results


def _add_comparisons(results: list, pending: list, writer: ResultWriter):
    """Compute the comparison table of each estimation in ``pending`` (:func:`_compare_schemes`),
    put it in ``results`` and write it to comparison.csv; ``pending`` is emptied as it goes. The
    tables are computed after the last record: no design depends on them, and the figure worker
    draws the last figures meanwhile. A table that fails does not stop the others: the first
    failure is returned, (estimation index, exception), else None; an error writing
    comparison.csv (the results folder) is returned at once."""
    first = None
    while pending:
        k, args = pending.pop(0)
        # the comparison of estimation k's record, made after the last record
        writer.phase(results[k].index, "comparison (after the last record)")
        try:
            rows = _compare_schemes(*args)
        except Exception as exc:
            first = first or (results[k].index, exc)
            continue
        results[k] = dataclasses.replace(results[k], comparison=rows)
        try:
            writer.comparison(results[k])
        except OSError as exc:        # the results folder: no other table can be written either
            return results[k].index, exc
    return first


def _stopped(writer: ResultWriter, exc: BaseException) -> None:
    """A run stopped by an interruption (not an error): when this run opened the folder, record
    where and give the folder up (its lock, the figure worker), so that a notebook user can run
    again into it; a caller's own writer is the caller's to close (its ``with`` block)."""
    if writer._opened_by_start and writer.final is None and writer._locked:
        writer.__exit__(type(exc), exc, exc.__traceback__)


def _without(text: str, prefix: str) -> str:
    """``text`` without a leading ``prefix`` (a message that names its estimation already)."""
    return text[len(prefix):] if text.startswith(prefix) else text


def _failed(writer: ResultWriter, exc: Exception, message) -> Exception:
    """Record a run's failure in its status (unless a failure is recorded already: export's own)
    and return the exception to raise: a ResultsError naming the file for an OSError on the
    results folder, else ``exc`` itself."""
    err = results_error(exc, writer.dir) if isinstance(exc, OSError) else exc
    if not (writer.final or "").startswith("failed"):
        writer.failed(message(err))
    return err
