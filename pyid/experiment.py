"""Estimations: run the loop on the plant FMU -> identify -> design -> next record (METHOD.md 6).

Estimation i (i = 1..E):
  1. C_i is designed from model_{i-1} (model_0 = the nominal model of the scenario): C_1 is the
     a-priori LQ design with the scenario's mu, phi and observer; C_2, C_3, ... follow the
     redesign rule of :mod:`pyid.redesign`;
  2. one closed-loop record is taken on the plant FMU with C_i in the loop (the **in-loop**
     controller of this record);
  3. the model loop (C_i with model_{i-1}, the model C_i was designed for) is simulated on the
     same reference: y_c, u_c of J^Delta (15);
  4. during the record the online identifier block (:mod:`pyid.identifier`) advances the
     filters every step and updates n_R by recursive least squares; after it, the iterations of
     :func:`pyid.yk.identify` start from that estimate and run on the record with C_i as the
     in-loop controller for every iteration; the last model is model_i;
  5. model_i is used to design C_{i+1}, which is applied to the plant for the next record.

Results are written as the run goes (see :mod:`pyid.results`); a failure says where it stopped.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import poly
from .controller import discretise
from .cosim import ControllerBlock, NoiseBlock, PlantBlock, Recorder, ReferenceBlock, RunError, run
from .design import Controller, DesignError
from .identifier import OnlineIdentifier
from .linearize import first_order, linearise, operating_point
from .metrics import PerformanceError, overshoot_pct, performance_error, settling_time, tail_error
from .model_loop import LoopRecord, simulate_loop
from .plant import FMUPlant, Signal
from .redesign import choose_design
from .standard_yk import identify_standard
from .results import ResultWriter
from .scenario import Scenario
from .yk import Identification, Model, identify

__all__ = ["Estimation", "run_experiment", "nominal_model", "ExperimentError"]


from .errors import ExperimentError  # noqa: E402  (re-exported)


@dataclass(frozen=True)
class Estimation:
    index: int
    design_model: Model
    controller: Controller
    plant: "object"                     # pandas DataFrame of the plant loop
    model_loop: LoopRecord
    overshoot_pct: float
    settling_time_s: float
    J: PerformanceError
    identification: Identification
    y_loop_gap: float                   # rms(y_plant - y_model_loop), K
    comparison: list                    # [(scheme, full order, model, loop gap rms)]
    tail_error: float                   # max |y - r| over the last fifth of the record
    converged: bool                     # plant-loop check: tail_error < 20 % of the step
    predicted_overshoot_pct: float      # model loop of the design (redesign rule's prediction)
    predicted_settling_s: float

    CONVERGED_SHARE = 0.2

    @property
    def model(self) -> Model:
        return self.identification.model


def _signal(spec) -> Signal:
    return Signal(spec.name, spec.scale, spec.offset)


def nominal_model(sc: Scenario):
    """(model_0, u at the operating point of the plant)."""
    u_op = sc.operating_point.u
    inp, out = _signal(sc.plant.input), _signal(sc.plant.output)
    if u_op is None:
        u_op = operating_point(sc.fmu_path, inp, out, sc.operating_point.y, sc.plant.input.range,
                               sc.sampling_time, sc.plant.tolerance, sc.plant.start_values)
    if sc.nominal.polynomials is not None:
        return Model.of(sc.nominal.polynomials.den, sc.nominal.polynomials.num), u_op
    lin = linearise(sc.fmu_path, inp, out, sc.operating_point.y, sc.nominal.linearise.start_values,
                    sc.nominal.linearise.relative_step)
    a, b = first_order(lin)
    return Model.of(a, b), u_op


def _step_info(sc: Scenario):
    y_op = sc.operating_point.y
    r0 = sc.setpoint[0].value - y_op
    r1 = sc.setpoint[-1].value - y_op
    t_step = sc.setpoint[-1].time if len(sc.setpoint) > 1 else 0.0
    return r0, r1, t_step


def _compare_schemes(sc, df, ctrl, model, ident, Ts, limits, r, y_dev) -> list:
    """Both schemes on the same record: each model's loop with the in-loop controller against
    the plant loop (rms of y), and the order before reduction."""
    def gap(m):
        ml = simulate_loop(m.a, m.b, discretise(ctrl, Ts, *limits), r, Ts)
        return float(np.sqrt(np.mean((y_dev - ml.y) ** 2)))
    rows = [("modified (n_R only)", poly.degree(ident.model.a), ident.model, gap(ident.model))]
    if sc.identification.standard_order:
        try:
            st = identify_standard(df["u_dev"].to_numpy(), df["y_meas"].to_numpy(), Ts, ctrl, model,
                                   sc.identification.standard_order)
            rows.append((f"standard (R order {sc.identification.standard_order}, balanced truncation)",
                         st.full_order, st.reduced, gap(st.reduced)))
        except Exception as exc:   # the comparison never stops the experiment; it is reported
            rows.append((f"standard (R order {sc.identification.standard_order}): failed: {exc}",
                         -1, None, float("nan")))
    return rows


def run_experiment(sc: Scenario, out_dir: Path | None = None, progress: bool | None = None,
                   writer: ResultWriter | None = None) -> list[Estimation]:
    out_dir = Path(out_dir) if out_dir else sc.output_dir
    model, u_op = nominal_model(sc)
    lo, hi = sc.plant.input.range
    # the plant starts from its own start values (the Modelica model derives them at the
    # operating point); the scenario may override parameters of the "true" plant
    start_values = dict(sc.plant.start_values)
    Ts, N = sc.sampling_time, sc.steps
    monitors = [m.name for m in sc.plant.monitor]
    plant = FMUPlant(sc.fmu_path, [_signal(sc.plant.input)],
                     [_signal(sc.plant.output)] + [_signal(m) for m in sc.plant.monitor],
                     tolerance=sc.plant.tolerance, start_values=start_values)
    plant.check_step(Ts)
    writer = writer or ResultWriter(out_dir, sc)
    writer.start(model, u_op)
    r0, r1, t_step = _step_info(sc)
    rd = sc.design.redesign
    ref = ReferenceBlock([(s.time, s.value) for s in sc.setpoint], sc.operating_point.y)
    r_design = np.array([ref.value(k * Ts) for k in range(N)])
    limits = (lo - u_op, hi - u_op)
    cols = ["r", "y", "y_dev", "y_meas", "u", "u_dev", *monitors]
    results = []
    i = 0
    try:
        for i in range(1, sc.estimations + 1):
            try:
                choice = choose_design(
                    model.a, model.b, mu=sc.design.mu, phi=sc.design.phi,
                    observer=sc.design.observer, rule="fixed" if i == 1 else rd.rule,
                    redesign_index=i - 1, factor=rd.factor, max_overshoot_pct=rd.max_overshoot_pct,
                    Ts=Ts, limits=limits, r=r_design, r0=r0, r1=r1, t_step=t_step)
            except DesignError as exc:
                raise ExperimentError(f"estimation {i}: controller design from model "
                                      f"{model.b}/{model.a} failed: {exc}") from exc
            ctrl = choice.controller
            dc = discretise(ctrl, Ts, *limits)
            if i > 1:
                plant.reset(start_values)
            rec = Recorder(cols, writer.plant_loop_path(i), sc.output.flush_every)
            online = OnlineIdentifier(Ts, ctrl, model)
            blocks = [ref, PlantBlock(plant, Ts, "u", ["y", *monitors]),
                      NoiseBlock(sc.noise.sigma, sc.noise.seed + 1000 * (i - 1), N, sc.operating_point.y),
                      ControllerBlock(dc, u_op), online, rec]
            run(blocks, N, Ts, progress=progress, label=f"{sc.name} estimation {i}")
            df = rec.frame()
            r = df["r"].to_numpy()
            ml = simulate_loop(model.a, model.b, dc, r, Ts)           # dc is reset by the loop
            writer.model_loop(i, ml)
            y_dev, u_dev = df["y_dev"].to_numpy(), df["u_dev"].to_numpy()
            J = performance_error(y_dev, ml.y, u_dev, ml.u, Ts, ctrl.mu, ctrl.phi)
            t = df["t"].to_numpy()
            ident = identify(u_dev, df["y_meas"].to_numpy(), Ts, ctrl, model,
                             iterations=sc.identification.iterations, tol=sc.identification.tol,
                             min_excitation=sc.identification.min_excitation,
                             initial_nR=online.n_R)
            tail = tail_error(y_dev, r)
            est = Estimation(i, model, ctrl, df, ml, overshoot_pct(t, y_dev, r0, r1, t_step),
                             settling_time(t, y_dev, r0, r1, t_step), J, ident,
                             float(np.sqrt(np.mean((y_dev - ml.y) ** 2))),
                             _compare_schemes(sc, df, ctrl, model, ident, Ts, limits, r, y_dev),
                             tail, tail < Estimation.CONVERGED_SHARE * (abs(r1 - r0) or 1.0),
                             choice.predicted_overshoot_pct, choice.predicted_settling_s)
            writer.estimation(est)
            results.append(est)
            model = ident.model
    except Exception as exc:
        where = (f"; the record up to there is in {writer.plant_loop_path(i)}"
                 if isinstance(exc, RunError) else "")
        writer.failed(f"estimation {i}: {exc}{where}")
        raise
    finally:
        plant.close()
    from .export import after_run
    after_run(out_dir, sc, results, u_op, writer)   # controllers.json; output.export: the next controller
    writer.finish(results)
    return results
