"""The comparison table of issue 15: every model of a record against the same yardsticks."""
from pathlib import Path

import numpy as np
import pytest
import pandas as pd

from pyid.comparison import Candidate, StepSpec, evaluate, fmu_secant_gain, secant_gain
from pyid.controller import discretise
from pyid.design import lq_design
from pyid.linearize import linearise
from pyid.metrics import overshoot_pct, settling_time
from pyid.model_loop import simulate_loop
from pyid.plant import Signal
from pyid.redesign import choose_design
from pyid.results import COMPARISON_COLUMNS
from pyid.scenario import load_scenario
from pyid.yk import Model

ROOT = Path(__file__).resolve().parents[1]
TS = 1.0
TRUE = Model.of([1, 1 / 300], [-2 / 300])
WRONG = Model.of([1, 1 / 200], [-1.2 / 200])
NOMINAL = Model.of([1, 1 / 450], [-1.2 / 450])
CTRL = lq_design(NOMINAL.a, NOMINAL.b, 1.0, 200.0, -0.01)
METHODS = ["modified (n_R only)", "standard", "direct ARX", "direct output error",
           "subspace N4SID (nfoursid), order 1", "subspace N4SID (nfoursid)"]


def spec(n=2000):
    r = np.where(np.arange(n) * TS >= 100.0, 3.0, 0.0)
    return StepSpec(TS, (-1e9, 1e9), r, 0.0, 3.0, 100.0)


def test_evaluate_gain_error_loop_gap_reference_and_design():
    sp = spec()
    y_plant = simulate_loop(TRUE.a, TRUE.b, discretise(CTRL, TS), sp.r, TS).y

    def design(m):      # the rule "fixed": cheap, and the same function as the experiment's
        return choose_design(m.a, m.b, mu=1.0, phi=200.0, observer=-0.01, rule="fixed",
                             redesign_index=1, factor=1.5, max_overshoot_pct=0.5, Ts=TS,
                             limits=sp.limits, r=sp.r, r0=0.0, r1=3.0, t_step=100.0)
    rows = evaluate([Candidate("wrong", 1, WRONG), Candidate("true", 1, TRUE),
                     Candidate("failed", -1, None, "failed: no model")], CTRL, sp, y_plant, -2.0, design)
    wrong, true, failed = rows
    assert true.loop_gap < 1e-12 and wrong.loop_gap > 0.01
    assert abs(true.gain_error_pct) < 1e-10 and np.isclose(wrong.gain_error_pct, -40.0)
    assert np.isclose(true.tau, 300.0) and np.isclose(wrong.tau, 200.0)
    assert "reference model" in true.note and "reference" not in wrong.note
    # the reference achieves what it predicts; the wrong model's controller is judged on TRUE
    assert true.achieved_overshoot_pct == true.predicted_overshoot_pct
    c = design(WRONG).controller
    ml = simulate_loop(TRUE.a, TRUE.b, discretise(c, TS), sp.r, TS)
    assert wrong.achieved_overshoot_pct == overshoot_pct(ml.t, ml.y, 0.0, 3.0, 100.0)
    assert wrong.achieved_settling_s == settling_time(ml.t, ml.y, 0.0, 3.0, 100.0)
    assert wrong.predicted_settling_s == design(WRONG).predicted_settling_s
    assert failed.model is None and np.isnan(failed.loop_gap) and failed.note == "failed: no model"
    # without a design the design columns are NaN, never zeros
    plain = evaluate([Candidate("true", 1, TRUE)], CTRL, sp, y_plant, -2.0)[0]
    assert np.isnan(plain.predicted_overshoot_pct) and np.isnan(plain.achieved_settling_s)


def test_secant_gain_of_the_paper_step_lies_between_the_end_point_gains():
    sc = load_scenario(ROOT / "scenarios" / "paper.yaml")
    k, note = fmu_secant_gain(sc, sc.operating_point.y, sc.setpoint[-1].value)
    assert note == "" and np.isfinite(k)
    ends = []
    for y in (sc.operating_point.y, sc.setpoint[-1].value):     # small-signal DC gains, cm^3/s
        ends.append(linearise(sc.fmu_path, Signal("q_CH_cmd", 1e-6), Signal("T"), y,
                              sc.plant.start_values).transfer(0.0))
    assert min(ends) < k < max(ends), (ends, k)
    assert secant_gain(0.0, 3.0, 1.0, 1.0) != secant_gain(0.0, 3.0, 1.0, 1.0)    # NaN, no division


def test_secant_gain_of_a_plant_without_model_exchange_comes_from_the_co_simulation_search():
    """The vendor reactor has no Model Exchange: its secant gain came out NaN with a note telling
    the user to give nominal.polynomials, which were given (a probe's finding). Its steady
    states now come from the Co-Simulation search, and the gain equals the one of our own CSTR
    FMU (the same reactor, other units and names) by its Model Exchange root search. A step
    no input in the range holds is NaN with both reasons."""
    sc = load_scenario(ROOT / "scenarios" / "vendor_reactor.yaml")
    k, note = fmu_secant_gain(sc, sc.operating_point.y, sc.setpoint[-1].value)
    paper = load_scenario(ROOT / "scenarios" / "paper.yaml")
    k_me, note_me = fmu_secant_gain(paper, paper.operating_point.y, paper.setpoint[-1].value)
    assert note == "steady states by the Co-Simulation search" and note_me == ""
    assert k == pytest.approx(k_me, rel=1e-6), (k, k_me)
    k, note = fmu_secant_gain(sc, sc.operating_point.y, 260.0)       # needs more coolant than 2.33
    assert np.isnan(k) and note.startswith("secant gain unavailable: ") and "Model Exchange" in note, note
    assert np.isnan(fmu_secant_gain(sc, 1.0, 1.0)[0])


def test_paper_run_has_one_table_per_estimation(paper_run):
    c = pd.read_csv(paper_run / "comparison.csv")
    assert list(c.columns) == COMPARISON_COLUMNS
    s = pd.read_csv(paper_run / "summary.csv")
    assert sorted(set(c["estimation"])) == list(s["estimation"])
    report = (paper_run / "report.md").read_text()
    for i, rows in c.groupby("estimation"):
        assert len(rows) == len(METHODS)
        for m, scheme in zip(METHODS, rows["scheme"]):
            assert scheme.startswith(m)
        assert f"### Estimation {i}" in report
        assert rows["secant_gain"].nunique() == 1 and np.isfinite(rows["secant_gain"].iloc[0])
        ok = rows[rows["model_num"].notna()]
        k = ok["gain"].to_numpy()
        assert np.allclose(ok["gain_error_pct"], (k / rows["secant_gain"].iloc[0] - 1) * 100,
                           rtol=0, atol=1e-6)
        # a row without a model says why
        assert rows[rows["model_num"].isna()]["note"].str.len().gt(0).all()
    # the modified scheme's row is the model of summary.csv
    first = c[c["scheme"] == "modified (n_R only)"]
    assert list(first["model_num"]) == list(s["model_num"])
