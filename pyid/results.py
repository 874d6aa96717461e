"""Streaming result files of an experiment: written as the run goes, never only at the end.

results/<scenario>/
  status.txt                         running / finished / failed: where and why
  estimation_<i>/plant_loop.csv      streamed during the co-simulation (FMU loop)
  estimation_<i>/model_loop.csv      C_i with the model it was designed for
  summary.csv                        one row per estimation, appended when it ends
  iterations.csv                     one row per (estimation, iteration), appended likewise
  figures, report.md                 at the end (pyid.report)
Polynomials are space-separated coefficients, highest power first.
"""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["ResultWriter", "fmt_poly", "parse_poly", "SUMMARY_COLUMNS", "ITERATION_COLUMNS"]

SUMMARY_COLUMNS = ["estimation", "overshoot_pct", "settling_time_s", "J_delta", "J_delta_y",
                   "J_delta_du", "mu", "phi", "model_num", "model_den", "design_model_num",
                   "design_model_den", "controller_num", "controller_den", "m1", "m2",
                   "y_loop_gap_rms", "nR_rel_first", "nR_rel_last", "iterations", "converged",
                   "plant_loop_tail_error", "plant_loop_converged", "predicted_overshoot_pct",
                   "predicted_settling_time_s", "y0", "start_settled_s", "start_method",
                   "setpoint_reached"]
STEP_COLUMNS = ["estimation", "step", "time_s", "r_from", "r_to", "overshoot_pct", "settling_time_s",
                "reached"]
COMPARISON_COLUMNS = ["estimation", "scheme", "order_before_reduction", "model_num", "model_den",
                      "loop_gap_rms", "gain", "tau_s", "gain_error_pct", "predicted_overshoot_pct",
                      "predicted_settling_time_s", "achieved_overshoot_pct",
                      "achieved_settling_time_s", "secant_gain", "note"]   # rows: pyid.comparison.ComparisonRow
ITERATION_COLUMNS = ["estimation", "iteration", "nR", "nR_rel", "model_num", "model_den", "m3m4",
                     "damping", "excitation"]


def fmt_float(x: float) -> str:
    return "inf" if x == float("inf") else f"{x:.10g}"


def fmt_poly(p) -> str:
    return " ".join(fmt_float(float(c)) for c in np.atleast_1d(p))


def parse_poly(text: str) -> np.ndarray:
    return np.array([float(c) for c in str(text).split()])


class ResultWriter:
    def __init__(self, out_dir: Path, scenario):
        self.dir = Path(out_dir)
        self.scenario = scenario

    def _status(self, text: str) -> None:
        (self.dir / "status.txt").write_text(text + "\n")

    def start(self, nominal, u_op: float, prep=None) -> None:
        self.dir.mkdir(parents=True, exist_ok=True)
        self.prep = prep
        for name, cols in (("summary.csv", SUMMARY_COLUMNS), ("iterations.csv", ITERATION_COLUMNS),
                           ("comparison.csv", COMPARISON_COLUMNS), ("steps.csv", STEP_COLUMNS)):
            with open(self.dir / name, "w", newline="") as f:
                csv.writer(f).writerow(cols)
        self.u_op = u_op
        self.nominal = nominal
        self._status(f"running: scenario {self.scenario.name}")

    def plant_loop_path(self, i: int) -> Path:
        return self.dir / f"estimation_{i}" / "plant_loop.csv"

    def model_loop(self, i: int, ml) -> None:
        y_op = self.scenario.operating_point.y
        pd.DataFrame({"t": ml.t, "r": ml.r + y_op, "y": ml.y + y_op, "y_dev": ml.y,
                      "u": ml.u + self.u_op, "u_dev": ml.u}).to_csv(
            self.dir / f"estimation_{i}" / "model_loop.csv", index=False, float_format="%.12g")

    def estimation(self, est) -> None:
        it = est.identification.iterations
        row = [est.index, fmt_float(est.overshoot_pct), fmt_float(est.settling_time_s),
               fmt_float(est.J.J), fmt_float(est.J.J_y), fmt_float(est.J.J_du),
               fmt_float(est.J.mu), fmt_float(est.J.phi),
               fmt_poly(est.model.b), fmt_poly(est.model.a),
               fmt_poly(est.design_model.b), fmt_poly(est.design_model.a),
               fmt_poly(est.controller.q), fmt_poly(est.controller.p),
               fmt_poly(est.controller.m1), fmt_poly(est.controller.m2),
               fmt_float(est.y_loop_gap), fmt_float(it[0].n_R_rel), fmt_float(it[-1].n_R_rel),
               len(it), est.identification.converged, fmt_float(est.tail_error), est.converged,
               fmt_float(est.predicted_overshoot_pct), fmt_float(est.predicted_settling_s),
               fmt_float(est.start.y0) if est.start else "", fmt_float(est.start.settled_s) if est.start else "",
               est.start.how if est.start else "", est.setpoint_reached]
        with open(self.dir / "summary.csv", "a", newline="") as f:
            csv.writer(f).writerow(row)
        with open(self.dir / "iterations.csv", "a", newline="") as f:
            w = csv.writer(f)
            for x in it:
                w.writerow([est.index, x.index, fmt_poly(x.n_R), fmt_float(x.n_R_rel),
                            fmt_poly(x.model.b), fmt_poly(x.model.a), fmt_poly(x.m3m4),
                            fmt_float(x.damping), fmt_float(x.excitation)])
        with open(self.dir / "comparison.csv", "a", newline="") as f:
            w = csv.writer(f)
            for c in est.comparison:
                m = c.model
                w.writerow([est.index, c.scheme, c.order, fmt_poly(m.b) if m else "",
                            fmt_poly(m.a) if m else "", fmt_float(c.loop_gap)]
                           + [fmt_float(x) for x in (c.gain, c.tau, c.gain_error_pct,
                                                     c.predicted_overshoot_pct, c.predicted_settling_s,
                                                     c.achieved_overshoot_pct, c.achieved_settling_s,
                                                     c.secant_gain)]
                           + [c.note])
        y_op = self.scenario.operating_point.y
        with open(self.dir / "steps.csv", "a", newline="") as f:
            w = csv.writer(f)
            for j, m in enumerate(est.steps, 1):
                w.writerow([est.index, j, fmt_float(m.step.time), fmt_float(m.step.r_from + y_op),
                            fmt_float(m.step.r_to + y_op), fmt_float(m.overshoot_pct),
                            fmt_float(m.settling_time_s), m.reached])
        self._status(f"running: scenario {self.scenario.name}, estimation {est.index} written")

    def failed(self, message: str) -> None:
        self.dir.mkdir(parents=True, exist_ok=True)
        self._status(f"failed: {message}")

    def finish(self, results) -> None:
        from .report import write_report
        if self.scenario.output.figures:
            write_report(self.dir, self.scenario, results, self.nominal, self.u_op,
                         getattr(self, "prep", None))
        self._status(f"finished: scenario {self.scenario.name}, {len(results)} estimations")
