"""Experiments end to end on the FMU: short scenario, failure mid-run, the paper's acceptance."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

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
    assert "sha256" in report and "noise-free" in report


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


def test_interrupt_keeps_partial_record(tmp_path, monkeypatch):
    sc = load_scenario(ROOT / "scenarios" / "short.yaml")
    real = plant_mod.FMUPlant.do_step

    def interrupted(self, h):
        if self.time >= 333.0:
            raise KeyboardInterrupt
        real(self, h)
    monkeypatch.setattr(plant_mod.FMUPlant, "do_step", interrupted)
    with pytest.raises(RunError, match=r"interrupted at step 333"):
        run_experiment(sc, tmp_path, progress=False)
    assert len(pd.read_csv(tmp_path / "estimation_1" / "plant_loop.csv")) == 334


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
