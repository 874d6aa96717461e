"""Experiments end to end on the FMU: short scenario, failure mid-run, the paper's acceptance."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import pyid

from pyid import plant as plant_mod
from pyid.cosim import RunError
from pyid.experiment import run_experiment
from pyid.results import parse_poly
from pyid.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def test_short_scenario_end_to_end(short_run):
    tmp_path = short_run
    for name in ("summary.csv", "iterations.csv", "report.md", "estimation_1_loops.png",
                 "nR_iterations.png", "J_delta.png", "estimation_1/plant_loop.csv",
                 "estimation_1/model_loop.csv"):
        assert (tmp_path / name).is_file(), name
    plant = pd.read_csv(tmp_path / "estimation_1" / "plant_loop.csv")
    assert len(plant) == 1500 and plant["u"].between(0.0, 2.33).all()
    # the FMU's applied flow at t_k is the u applied over [t_k-1, t_k): one-sample causality
    assert plant["q_CH"].to_numpy()[1:] == pytest.approx(plant["u"].to_numpy()[:-1], abs=1e-9)
    it = pd.read_csv(tmp_path / "iterations.csv")
    assert list(it["iteration"]) == [1, 2, 3, 4, 5]
    assert (tmp_path / "status.txt").read_text().startswith("finished")
    report = (tmp_path / "report.md").read_text()
    assert "sha256" in report and "reference response" in report and "## Campaign" in report
    assert (tmp_path / "campaign.png").is_file()


def test_failure_mid_run_keeps_partial_record(tmp_path, monkeypatch):
    sc = load_scenario(ROOT / "scenarios" / "short.yaml")
    real = plant_mod.FMUPlant.do_step

    def failing(self, h):
        if self.time >= 700.0:
            raise plant_mod.StepError(f"{self.path}: doStep from t = {self.time:g} s returned Error",
                                      self.time, self.step_index)
        real(self, h)
    monkeypatch.setattr(plant_mod.FMUPlant, "do_step", failing)
    with pytest.raises(RunError, match=r"stopped at step 700 \(t = 700 s\).*returned Error") as ei:
        run_experiment(sc, tmp_path, progress=False)
    assert ei.value.step == 700
    rec = pd.read_csv(tmp_path / "estimation_1" / "plant_loop.csv")
    assert len(rec) == 701 and rec["t"].iloc[-1] == 700.0     # rows up to the failing step
    status = (tmp_path / "status.txt").read_text()
    assert status.startswith("failed: estimation 1") and "plant_loop.csv" in status
    # the estimation named once, not "estimation 1: short estimation 1: stopped ..."
    assert status.startswith("failed: estimation 1: stopped at step 700 (t = 700 s): "), status


def test_interrupt_keeps_partial_record(tmp_path, monkeypatch):
    sc = load_scenario(ROOT / "scenarios" / "short.yaml")
    real = plant_mod.FMUPlant.do_step

    def interrupted(self, h):
        if self.time >= 333.0:
            raise KeyboardInterrupt
        real(self, h)
    monkeypatch.setattr(plant_mod.FMUPlant, "do_step", interrupted)
    # a Ctrl-C stays a KeyboardInterrupt: a RunError (a PyidError) was swallowed by a notebook's
    # ``except pyid.PyidError: continue`` over scenarios, which went on to the next one
    with pytest.raises(KeyboardInterrupt, match=r"interrupted at step 333") as ei:
        run_experiment(sc, tmp_path, progress=False)
    assert not isinstance(ei.value, pyid.PyidError) and ei.value.step == 333
    assert len(pd.read_csv(tmp_path / "estimation_1" / "plant_loop.csv")) == 334
    assert (tmp_path / "status.txt").read_text().strip() == (
        "interrupted at estimation 1, co-simulation, step 333 (t = 333 s) (KeyboardInterrupt)")


def test_paper_acceptance(paper_run):
    s = pd.read_csv(paper_run / "summary.csv")
    it = pd.read_csv(paper_run / "iterations.csv")
    assert list(s["estimation"]) == [1, 2, 3]
    ov, st, J = s["overshoot_pct"], s["settling_time_s"], s["J_delta"]
    assert ov[0] >= 10.0
    assert ov[1] <= 1.0 and ov[2] <= 1.0
    assert st[2] < st[1] < 2500.0
    assert J[0] > J[1] > J[2]
    assert np.allclose(s["J_delta"], s["J_delta_y"] + s["J_delta_du"], rtol=1e-9)
    for e in (1, 2, 3):
        rows = it[it["estimation"] == e].sort_values("iteration")
        assert len(rows) == 10
        first, last = rows.iloc[0], rows.iloc[-1]
        coeffs = np.r_[parse_poly(last["model_den"])[1:], parse_poly(last["model_num"])]
        rel = lambda nr: np.max(np.abs(parse_poly(nr))) / np.max(np.abs(coeffs))
        assert rel(last["nR"]) * 100 <= rel(first["nR"])
    assert s["y_loop_gap_rms"][2] < s["y_loop_gap_rms"][0]


def test_paper_is_deterministic(paper_run, tmp_path):
    run_experiment(load_scenario(ROOT / "scenarios" / "paper.yaml"), tmp_path, progress=False)
    assert (tmp_path / "summary.csv").read_bytes() == (paper_run / "summary.csv").read_bytes()
    assert (tmp_path / "iterations.csv").read_bytes() == (paper_run / "iterations.csv").read_bytes()


def test_paper_metrics_measure_one_thing_each(paper_run):
    """Issue 13: 2 % and 5 % settling, J^Delta with the campaign's common weights (C_1's) and
    each design's own, identification_converged independent of tol, stopped_early, and
    plant_loop_converged at 5 % of the step."""
    s = pd.read_csv(paper_run / "summary.csv")
    assert (s["settling_time_5pct_s"] < s["settling_time_s"]).all()
    assert (s["mu_common"] == s["mu"][0]).all() and (s["phi_common"] == s["phi"][0]).all()
    assert s["phi"][2] < s["phi"][0]                  # the third design has other weights ...
    assert s["J_delta_common"][2] > s["J_delta"][2]   # ... so its own J^Delta is another yardstick
    assert np.allclose(s["J_delta_common"][:2], s["J_delta"][:2], rtol=1e-12)  # same weights
    assert np.allclose(s["J_delta_common"], s["J_delta_common_y"] + s["J_delta_common_du"], rtol=1e-9)
    Jc = s["J_delta_common"]
    assert Jc[0] > Jc[1] > Jc[2]
    # the default tol is 0: never stopped early, yet every identification reached its fixed point
    assert not s["stopped_early"].any()
    assert s["identification_converged"].all() and (s["nR_rel_last"] < 1e-6).all()
    tail, step = s["plant_loop_tail_error"], 3.0
    assert (s["plant_loop_converged"] == (tail < 0.05 * step)).all()
    assert s["plant_loop_converged"].all()


def test_short_record_is_not_converged_by_the_new_criteria(short_run):
    """The short scenario (5 iterations, 1500 s, never settles in its 2 % band): n_R stays at
    3.8e-5 relative and the tail error is 12 % of the step, so both flags say no."""
    s = pd.read_csv(short_run / "summary.csv")
    assert not s["identification_converged"][0] and s["nR_rel_last"][0] > 1e-6
    assert not s["plant_loop_converged"][0] and s["plant_loop_tail_error"][0] > 0.05 * 3.0


def test_identification_converged_is_independent_of_tol(short_run):
    from pyid.yk import NR_CONVERGED
    sc = load_scenario(ROOT / "scenarios" / "paper.yaml")
    assert NR_CONVERGED == 1e-6
    sc1 = sc.model_copy(update={"estimations": 1, "identification":
                                sc.identification.model_copy(update={"tol": 1e-3})})
    est = run_experiment(sc1, short_run.parent / "tol_run", progress=False)[0]
    ident = est.identification
    assert ident.stopped_early and len(ident.iterations) < 10
    assert ident.iterations[-1].n_R_rel < 1e-3
    assert ident.identification_converged == (ident.iterations[-1].n_R_rel < 1e-6)


def test_evidence_phi_rule():
    from pyid.redesign import evidence_phi
    # met its prediction (within the 5 % margin): faster
    phi, failed, why = evidence_phi(1e6, 1.5, 1040.0, 1000.0, 0.1, 0.5)
    assert phi == pytest.approx(1e6 / 1.5) and failed == 0.0 and "faster" in why
    # slower than predicted beyond the 5 % margin, overshoot above the bound, never settled
    for st, ov in ((1060.0, 0.1), (900.0, 0.6), (float("inf"), 0.0)):
        phi, failed, why = evidence_phi(1e6, 1.5, st, 1000.0, ov, 0.5)
        assert phi == pytest.approx(1.5e6) and failed == 1e6 and "back off" in why
    # a bandwidth that failed is not tried again
    phi, failed, why = evidence_phi(1.5e6, 1.5, 900.0, 1000.0, 0.0, 0.5, phi_failed=1e6)
    assert phi == 1.5e6 and failed == 1e6 and "keep" in why


def test_evidence_rule_backs_off_after_a_record_worse_than_predicted(tmp_path):
    """Paper scenario, 8 estimations, rule evidence: the sixth design (phi 1.98e5) settles in
    1448 s against 880 s predicted; the seventh backs off to the fifth's phi and the eighth
    keeps it, so the last two settle within 2 % of the best earlier estimation (839 s), where
    zero_overshoot would go on alternating."""
    sc = load_scenario(ROOT / "scenarios" / "paper.yaml")
    rd = sc.design.redesign.model_copy(update={"rule": "evidence"})
    sc = sc.model_copy(update={"estimations": 8, "design": sc.design.model_copy(update={"redesign": rd})})
    res = run_experiment(sc, tmp_path, progress=False)
    phi = [e.controller.phi for e in res]
    st = [e.settling_time_s for e in res]
    assert phi[5] == pytest.approx(phi[4] / 1.5) and st[5] > 1.05 * res[5].predicted_settling_s
    assert phi[6] == pytest.approx(phi[4]) and phi[7] == pytest.approx(phi[4])
    best = min(st[:6])
    assert st[6] <= 1.02 * best and st[7] <= 1.02 * best
