"""Rule model_aware, the validation model and campaigns (docs/method.md section 7, issue 13)."""
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pyid.campaign import STOP_J, STOP_SETTLING, stop_reason
from pyid.controller import discretise
from pyid.design import lq_design
from pyid.errors import DesignError
from pyid.model_loop import simulate_loop
from pyid.redesign import (GAIN, J_TOL, OVERSHOOT_TOL_PCT, SETTLING_TOL, Outcome, choose_design,
                           judge, robustness)
from pyid.validation import open_loop_output, validation_model
from pyid.yk import Model

ROOT = Path(__file__).resolve().parents[1]


def _outcome(st, J, ov=0.0, phi=1e6, validated=float("nan")):
    c = lq_design([1, 1 / 300], [-2 / 300], 1.0, phi, -0.003)
    return Outcome(c, Model.of([1, 1 / 300], [-2 / 300]), st, ov, J, validated)


# -- judge: the thresholds are what the docs say --------------------------------------------------
@pytest.mark.parametrize("st, J, ov, worse", [
    (1000 * (1 + SETTLING_TOL) * 0.999, 7.0, 0.0, False),
    (1000 * (1 + SETTLING_TOL) * 1.001, 7.0, 0.0, True),
    (1000.0, 7.0 * (1 + J_TOL) * 0.999, 0.0, False),
    (1000.0, 7.0 * (1 + J_TOL) * 1.001, 0.0, True),
    (1000.0, 7.0, 0.5 + OVERSHOOT_TOL_PCT - 1e-6, False),
    (1000.0, 7.0, 0.5 + OVERSHOOT_TOL_PCT + 1e-6, True),
    (float("inf"), 7.0, 0.0, True),
])
def test_judge_thresholds(st, J, ov, worse):
    hist = [_outcome(2000.0, 900.0), _outcome(1000.0, 7.0), _outcome(st, J, ov)]
    assert judge(hist, 0.5)[0] is worse


def test_stop_reason_margins():
    class E:
        def __init__(self, i, st, J):
            self.index, self.settling_time_s, self.J_common, self.J = i, st, None, type("J", (), {"J": J})
    base = [E(1, 1800.0, 1000.0), E(2, 1200.0, 7.0)]
    assert stop_reason(base[:1]) is None
    assert stop_reason(base) is None                                      # 2 improved on 1
    assert stop_reason(base + [E(3, 1200 * (1 - STOP_SETTLING) * 0.999, 7.0)]) is None
    assert stop_reason(base + [E(3, 1200.0, 7.0 * (1 - STOP_J) * 0.999)]) is None
    why = stop_reason(base + [E(3, 1200 * (1 - STOP_SETTLING) * 1.001, 7.0 * (1 - STOP_J) * 1.001)])
    assert why and "estimation 3 improved neither" in why


# -- the validation model ---------------------------------------------------------------------------
def test_validation_model_recovers_a_second_order_plant_from_a_noisy_closed_loop_record():
    """Closed loop, white measurement noise: the direct output-error fit of V is consistent, so V
    finds the true poles and zero of a plant one order above the first-order model."""
    truth = Model.of(np.polymul([200.0, 1.0], [60.0, 1.0]), [-3.6 * 150.0, -3.6])
    M = Model.of([300.0, 1.0], [-3.6])                       # the first-order model of the loop
    ctrl = lq_design(M.a, M.b, 1.0, 2e5, -0.005)
    N = 4000
    r = np.where(np.arange(N) >= 100, 3.0, 0.0) + np.where(np.arange(N) >= 2000, -2.0, 0.0)
    rec = simulate_loop(truth.a, truth.b, discretise(ctrl, 1.0), r, 1.0,
                        np.random.default_rng(1).normal(0, 0.02, N))
    v = validation_model(rec.u, rec.y_meas, 1.0, M)
    tau = np.sort(-1 / np.roots(v.model.a).real)
    assert tau == pytest.approx([60.0, 200.0], rel=0.05)
    assert -1 / np.roots(v.model.b)[0].real == pytest.approx(150.0, rel=0.05)
    assert v.model.b[-1] / v.model.a[-1] == pytest.approx(-3.6, rel=0.005)
    assert v.rms == pytest.approx(0.02, rel=0.05) and v.rms < v.rms_design


def test_validation_model_of_an_exact_model_is_no_worse_than_it():
    M = Model.of([300.0, 1.0], [-3.6])
    u = np.where(np.arange(3000) >= 100, -0.8, 0.0)
    y = open_loop_output(M, u, 1.0) + np.random.default_rng(0).normal(0, 0.02, 3000)
    v = validation_model(u, y, 1.0, M)
    assert v.rms <= v.rms_design
    assert v.model.b[-1] / v.model.a[-1] == pytest.approx(-3.6, rel=0.01)


def test_open_loop_output_matches_the_state_space_path_for_repeated_poles():
    """Near-repeated poles take the state-space path; both paths give the same output."""
    u = np.random.default_rng(2).normal(size=500)
    a = Model.of(np.polymul([100.0, 1.0], [100.0 * (1 + 1e-9), 1.0]), [-1.0])
    b = Model.of(np.polymul([100.0, 1.0], [100.0 * 1.01, 1.0]), [-1.0])
    ya, yb = open_loop_output(a, u, 1.0), open_loop_output(b, u, 1.0)
    assert np.max(np.abs(ya - yb)) < 0.02 * np.max(np.abs(ya))


# -- robustness (22d) ---------------------------------------------------------------------------
def test_robustness_small_gain_value():
    M = Model.of([1, 1 / 300], [-2 / 300])
    c = lq_design(M.a, M.b, 1.0, 1e6, -0.003)
    assert robustness(M, M, c, 1.0) < 1e-12
    # V = 2 M: Delta = 1 at every frequency, so the value is max |T| >= |T(0)| = 1 (integral action)
    assert robustness(M, Model.of(M.a, 2 * M.b), c, 1.0) >= 0.95
    # a lag that M misses, with a fast loop: a large relative error where |T| is near 1
    V = Model.of(np.polymul([1, 1 / 300], [1.0, 0.002]), [-2 / 300 * 0.002])
    fast = lq_design(M.a, M.b, 1.0, 1e2, -0.05)
    assert robustness(M, V, fast, 1.0) > 1.0 > robustness(M, V, c, 1.0)


# -- the rule itself on a linear plant ------------------------------------------------------------
def _linear_setup():
    M = Model.of([1, 1 / 300], [-2 / 300])
    r = np.where(np.arange(3000) >= 100, 3.0, 0.0)
    kw = dict(mu=1.0, phi=1e6, observer=-0.003, rule="model_aware", redesign_index=2, factor=1.5,
              max_overshoot_pct=0.5, Ts=1.0, limits=(-50.0, 50.0), r=r, r0=0.0, r1=3.0,
              t_step=100.0, common=(1.0, 1e6))
    return M, kw


def test_model_aware_exact_model_speeds_up_and_keeps_when_the_gain_is_small():
    """V = M (nothing unmodelled): every candidate has predicted J^Delta 0, so the faster one is
    taken while it settles at least GAIN sooner; a record that did as predicted is kept."""
    M, kw = _linear_setup()
    first = choose_design(M.a, M.b, history=[_outcome(3000.0, 100.0)], validation=M, **kw)
    assert first.controller.phi == 1e6 and "first redesign" in first.reason
    hist = [_outcome(3000.0, 100.0),
            Outcome(first.controller, M, first.validated_settling_s, 0.0, 0.0, first.validated_settling_s)]
    nxt = choose_design(M.a, M.b, history=hist, validation=M, **kw)
    assert nxt.kept_from == 0 and nxt.controller.phi == pytest.approx(1e6 / 1.5)
    assert nxt.validated_settling_s <= (1 - GAIN) * first.validated_settling_s
    assert nxt.predicted_J_common == pytest.approx(0.0, abs=1e-20)


def test_model_aware_keeps_the_best_record_when_the_candidates_fail_the_J_check():
    """V with a lag that M misses: the faster designs drift from their model loop, J^Delta
    predicted above the measured best, so the best record's controller is kept unchanged."""
    M, kw = _linear_setup()
    V = Model.of(np.polymul([1, 1 / 300], [1.0, 1 / 80]), [-2 / 300 / 80])
    c2 = choose_design(M.a, M.b, history=[_outcome(3000.0, 100.0)], validation=V, **kw)
    hist = [_outcome(3000.0, 100.0), Outcome(c2.controller, M, 1200.0, 0.0, 1e-6, float("nan"))]
    keep = choose_design(M.a, M.b, history=hist, validation=V, **kw)
    assert keep.kept_from == 2 and keep.controller is c2.controller and keep.design_model is M
    assert "keep the controller of estimation 2" in keep.reason


def test_model_aware_never_retries_a_bandwidth_that_made_the_loop_worse():
    M, kw = _linear_setup()
    c2 = choose_design(M.a, M.b, history=[_outcome(3000.0, 100.0)], validation=M, **kw)
    o2 = Outcome(c2.controller, M, 1200.0, 0.0, 7.0, float("nan"))
    fast = lq_design(M.a, M.b, 1.0, 1e6 / 1.5, -0.003)
    o3 = Outcome(fast, M, 1400.0, 0.0, 7.0, 1000.0)                 # predicted 1000, did 1400
    c4 = choose_design(M.a, M.b, history=[_outcome(3000.0, 100.0), o2, o3], validation=M, **kw)
    assert c4.kept_from == 2 or c4.controller.phi > 1e6 / 1.5 * (1 + 1e-9)


def test_model_aware_needs_its_inputs():
    M, kw = _linear_setup()
    with pytest.raises(DesignError, match="validation model"):
        choose_design(M.a, M.b, history=[_outcome(3000.0, 100.0)], validation=None, **kw)


# -- the acceptance of issue 13 on the FMU --------------------------------------------------------
def _campaign(tmp_path, **update):
    from pyid.experiment import run_experiment
    from pyid.scenario import load_scenario
    sc = load_scenario(ROOT / "scenarios" / "paper.yaml")
    sc = sc.model_copy(update=update)
    return run_experiment(sc, tmp_path, progress=False)


def _check_acceptance(res):
    for e in res[2:]:
        earlier = res[:e.index - 1]
        assert e.settling_time_s <= 1.02 * min(x.settling_time_s for x in earlier), e.index
        assert e.J_common.J <= 1.1 * min(x.J_common.J for x in earlier), e.index
    assert all(e.overshoot_pct <= 1.0 for e in res[1:])
    # the paper's shape
    assert res[0].overshoot_pct >= 10.0
    assert res[-1].settling_time_s < res[0].settling_time_s and res[-1].J_common.J < res[0].J_common.J


def test_eight_estimations_never_get_worse_than_the_best_earlier(tmp_path):
    res = _campaign(tmp_path, estimations=8)
    assert len(res) == 8
    _check_acceptance(res)
    summary = pd.read_csv(tmp_path / "summary.csv")
    assert (summary["kept_from"] >= 0).all() and summary["redesign_reason"].iloc[1].startswith("first")
    # a kept controller is the earlier one, coefficient for coefficient
    for e in res:
        if e.design.kept_from:
            assert np.array_equal(e.controller.q, res[e.design.kept_from - 1].controller.q)


def test_auto_campaign_stops_by_itself_and_says_why(tmp_path):
    res = _campaign(tmp_path, estimations="auto")
    assert 2 <= len(res) <= 8
    status = (tmp_path / "status.txt").read_text()
    assert "stopped: estimation" in status and "improved neither" in status, status
    report = (tmp_path / "report.md").read_text()
    assert "## Campaign" in report and "improved neither" in report
    assert (tmp_path / "campaign.png").is_file()
    _check_acceptance(res)


def test_export_next_controller_is_the_next_estimations_controller(tmp_path):
    """The controller `pyid export` designs as 'next' after E estimations is the one the run with
    E + 1 estimations applies in record E + 1 (same call, rebuilt from controllers.json)."""
    from pyid.export import load_record, select_controller
    a, b = tmp_path / "a", tmp_path / "b"
    _campaign(a, estimations=3)
    res4 = _campaign(b, estimations=4)
    nxt = select_controller(load_record(a))
    assert np.array_equal(nxt["controller"].q, res4[3].controller.q)
    assert np.array_equal(nxt["controller"].p, res4[3].controller.p)


def test_metrics_are_taken_on_the_noise_free_reference_response(paper_run):
    """summary.csv's overshoot, settling and J^Delta come from reference_response.csv (the same
    controller without measurement noise), recomputed here independently of the run."""
    from pyid.metrics import overshoot_pct, performance_error, settling_time
    summary = pd.read_csv(paper_run / "summary.csv")
    for i in summary["estimation"]:
        ref = pd.read_csv(paper_run / f"estimation_{i}" / "reference_response.csv")
        rec = pd.read_csv(paper_run / f"estimation_{i}" / "plant_loop.csv")
        ml = pd.read_csv(paper_run / f"estimation_{i}" / "model_loop.csv")
        row = summary[summary["estimation"] == i].iloc[0]
        assert (ref["y_meas"] == ref["y_dev"]).all()                 # no noise in the twin
        assert not np.allclose(rec["y_meas"], rec["y_dev"])          # the record is noisy
        t, y = ref["t"].to_numpy(), ref["y_dev"].to_numpy()
        assert overshoot_pct(t, y, 0.0, 3.0, 100.0) == pytest.approx(row["overshoot_pct"], abs=1e-6)
        assert settling_time(t, y, 0.0, 3.0, 100.0) == row["settling_time_s"]
        J = performance_error(y, ml["y_dev"], ref["u_dev"], ml["u_dev"], 1.0, row["mu_common"],
                              row["phi_common"])
        assert J.J == pytest.approx(row["J_delta_common"], rel=1e-8)


def test_exact_model_speeds_up_every_estimation_as_predicted(tmp_path):
    """On the linear FMU (vendor/StateSpace.fmu, first order: the identified model is exact,
    J^Delta ~ 1e-10) the rule asks for a faster loop at every redesign, and the FMU settles
    exactly when the validation model predicted: the rule's predictions checked against an
    independent loop (the FMU, not the model)."""
    from pyid.experiment import run_experiment
    from pyid.scenario import load_scenario
    sc = load_scenario(ROOT / "scenarios" / "state_space.yaml").model_copy(update={"estimations": 4})
    res = run_experiment(sc, tmp_path, progress=False)
    st = [e.settling_time_s for e in res]
    assert st[1] > st[2] > st[3], st
    for e in res[2:]:
        assert e.design.kept_from == 0 and e.controller.phi < res[e.index - 2].controller.phi
        assert abs(e.settling_time_s - e.design.validated_settling_s) <= 1.0
        assert e.J_common.J < 1e-8


@pytest.mark.parametrize("update, says", [
    *(({"estimations": bad}, "key 'estimations': ") for bad in (0, -1, 101, "abc", True, 2.5)),
    ({"sampling_time": 0.7}, "horizon 1500.0 must be a whole number"),
    ({"horizon": 1500.5}, "horizon 1500.5 must be a whole number"),
    ({"horizon": 40.0}, "setpoint time 50 s is not inside the horizon 40 s")])
def test_run_experiment_validates_a_scenario_changed_without_validation(tmp_path, update, says):
    """model_copy(update=...) does not validate: run_experiment validates again, names the key
    and writes nothing (no silent run of zero estimations, of a step between samples, of a
    horizon cut short; no numpy ValueError for a set point beyond the horizon)."""
    from pyid.experiment import run_experiment
    from pyid.scenario import ScenarioError, load_scenario
    sc = load_scenario(ROOT / "scenarios" / "short.yaml").model_copy(update=update)
    with pytest.raises(ScenarioError, match=r"short\.yaml \(as changed by model_copy\): " + re.escape(says)):
        run_experiment(sc, tmp_path / "out", progress=False)
    assert not (tmp_path / "out").exists()


def test_a_second_order_nominal_campaign_runs_and_improves_on_the_fmu(tmp_path):
    """The paper's campaign from a second-order nominal model (time constants 250 and 40 s, a
    repeated observer root): every estimation's identification converges (its observer split
    is a complex pair in some iterations), V has order three, and the campaign settles sooner
    without overshoot after the first record."""
    import pyid
    from pyid.scenario import NominalSpec, Polynomials
    sc = pyid.load_scenario(Path(__file__).resolve().parents[1] / "scenarios" / "paper.yaml")
    a = np.polymul([1, 1 / 250], [1, 1 / 40])
    sc = sc.model_copy(update={
        "nominal": NominalSpec(polynomials=Polynomials(den=a.tolist(), num=[float(-3.0 * a[-1])])),
        "output": sc.output.model_copy(update={"figures": False})})
    res = pyid.run_experiment(sc, tmp_path / "run", progress=False, comparison=False)
    assert [e.model.a.size for e in res] == [3, 3, 3]
    assert all(e.identification.iterations[-1].n_R_rel < 1e-9 for e in res)
    assert all(e.validation.model.a.size == 4 for e in res)
    assert res[-1].settling_time_s < 0.7 * res[0].settling_time_s
    assert all(e.overshoot_pct <= 0.5 + OVERSHOOT_TOL_PCT for e in res[1:])


def _lagged(lag):
    """M with a lag it misses: V = M / (lag s + 1)."""
    return Model.of(np.polymul([1, 1 / 300], [1.0, 1 / lag]), [-2 / 300 / lag])


def _overshoot_on(V, ctrl, kw):
    from pyid.metrics import overshoot_pct
    loop = simulate_loop(V.a, V.b, discretise(ctrl, kw["Ts"], *kw["limits"]), kw["r"], kw["Ts"])
    return overshoot_pct(loop.t, loop.y, kw["r0"], kw["r1"], kw["t_step"])


def test_model_aware_first_redesign_keeps_the_overshoot_bound_on_the_validation_model():
    """C_2 is the zero_overshoot design at the scenario's phi only when the validation model of
    record 1 predicts that it keeps the overshoot bound; when V predicts more (a lag of 120 s
    that M misses: 1.6 % against 0.5 %), the best design of the grid that keeps it on V is taken.
    Before, C_2 was applied whatever V predicted (a probe's plant: predicted and measured 13 %)."""
    M, kw = _linear_setup()
    zo = choose_design(M.a, M.b, **{**kw, "rule": "zero_overshoot", "redesign_index": 1})
    for lag, changed in ((80, False), (120, True)):
        V = _lagged(lag)
        assert (_overshoot_on(V, zo.controller, kw) > 0.5) is changed        # simulated here
        c = choose_design(M.a, M.b, history=[_outcome(3000.0, 100.0)], validation=V, **kw)
        if not changed:
            assert c.controller.observer == zo.controller.observer and c.controller.phi == zo.controller.phi
            assert c.reason == "first redesign: the scenario's phi with the identified model"
            continue
        assert c.kept_from == 0 and "the zero_overshoot design fails on the validation model" in c.reason
        assert "overshoot 1.6" in c.reason and "> 0.5 %" in c.reason
        assert _overshoot_on(V, c.controller, kw) <= 0.5 and c.robustness < 1.0
        assert _overshoot_on(M, c.controller, kw) <= 0.5
        assert c.validated_overshoot_pct == pytest.approx(_overshoot_on(V, c.controller, kw), abs=1e-9)


def test_model_aware_first_redesign_keeps_the_a_priori_controller_when_no_design_passes_on_V():
    """V of the opposite sign: no design from M has a stable loop with it. The a-priori
    controller is kept when record 1 settled and kept the overshoot bound; else (it broke the
    bound, or never settled: no better a bet) the zero_overshoot design runs, and its reason
    says what V predicts."""
    M, kw = _linear_setup()
    V = Model.of([1, 1 / 300], [2 / 300])
    h0 = _outcome(3000.0, 100.0, ov=0.3)
    keep = choose_design(M.a, M.b, history=[h0], validation=V, **kw)
    assert keep.kept_from == 1 and keep.controller is h0.controller and keep.design_model is h0.design_model
    assert keep.reason.startswith("keep the a-priori controller (estimation 1)")
    assert "its loop with the validation model is unstable" in keep.reason
    for h, said in ((_outcome(3000.0, 100.0, ov=5.0), "broke the overshoot bound in record 1 (5.00 %)"),
                    (_outcome(float("inf"), 100.0), "never settled in record 1")):
        bad = choose_design(M.a, M.b, history=[h], validation=V, **kw)
        assert bad.kept_from == 0 and "although the validation model predicts that it fails" in bad.reason
        assert bad.reason.endswith(f"the a-priori controller {said}"), bad.reason


UNDERDAMPED = """\
name: underdamped
plant:
  fmu: {fmu}
  input: {{name: "u[1]", range: [-2.0, 2.0]}}
  output: {{name: "y[1]"}}
  start_values: {{m: 1, n: 2, r: 1, A: [[0.0, 1.0], [-0.0004, -0.008]], B: [[0.0], [0.0008]],
                 C: [[1.0, 0.0]], D: [[0.0]], x0: [0.0, 0.0]}}
operating_point: {{y: 0.0}}
sampling_time: 1.0
horizon: 3000.0
setpoint: [{{time: 0.0, value: 0.0}}, {{time: 100.0, value: 1.0}}]
nominal: {{polynomials: {{num: [0.1], den: [1.0, 0.05]}}}}
design: {{mu: 1.0, phi: 1.0e5, observer: -0.01}}
estimations: 2
identification: {{iterations: 10, standard_order: 0}}
"""


def test_an_underdamped_plant_gets_a_first_redesign_that_keeps_the_bound(tmp_path):
    """The linear StateSpace FMU as 0.0008/(s^2 + 0.008 s + 0.0004) (damping 0.2), with the
    first-order model of its DC gain and first moment, 2/(20 s + 1). The zero_overshoot design
    for C_2 from the identified first-order model is predicted at 14.9 % overshoot on the
    validation model of record 1 (and, applied, measured 14.94 % in 2840 s); the first redesign
    now takes the grid's design that keeps the 0.5 % bound on V, and the plant shows it."""
    from pyid.experiment import run_experiment
    from pyid.scenario import load_scenario
    p = tmp_path / "underdamped.yaml"
    p.write_text(UNDERDAMPED.format(fmu=ROOT / "fmus" / "vendor" / "StateSpace.fmu"))
    res = run_experiment(load_scenario(p), tmp_path / "out", progress=False)
    summary = pd.read_csv(tmp_path / "out" / "summary.csv")
    why = summary["redesign_reason"].iloc[1]
    assert why.startswith("first redesign: the zero_overshoot design fails on the validation model "
                          "(overshoot 14.9"), why
    assert res[1].overshoot_pct <= 0.5 + OVERSHOOT_TOL_PCT and res[1].overshoot_pct < res[0].overshoot_pct
    assert res[1].settling_time_s < 1.05 * res[0].settling_time_s


def test_model_aware_reasons_say_when_phi_was_raised_and_when_a_controller_never_settles():
    """The first redesign's reason named "the scenario's phi" even when rule zero_overshoot had
    raised it; a new design's reason said "against inf s" for a kept controller that never
    settles on V."""
    M, kw = _linear_setup()
    hard = {**kw, "max_overshoot_pct": 0.0, "phi": 1.0}      # fast weights: the bound needs phi raised
    zo = choose_design(M.a, M.b, **{**hard, "rule": "zero_overshoot", "redesign_index": 1})
    assert zo.controller.phi > 1.0
    c = choose_design(M.a, M.b, history=[_outcome(3000.0, 100.0)], validation=M, **hard)
    assert c.controller.phi == zo.controller.phi
    assert c.reason == (f"first redesign: phi raised to {zo.controller.phi:.4g} with the identified "
                        "model (no design at the scenario's phi kept the overshoot bound on it)")
    slow = lq_design(M.a, M.b, 1.0, 1e6, -1e-5)    # its slow observer root: never settles in the record
    hist = [_outcome(3000.0, 100.0), Outcome(slow, M, float("inf"), 0.0, 1e-6, float("nan"))]
    nxt = choose_design(M.a, M.b, history=hist, validation=M, **kw)
    assert nxt.kept_from == 0 and "where the controller of estimation 2 never settles" in nxt.reason
    assert "inf" not in nxt.reason


def test_a_validation_model_that_fails_its_fit_check_approves_nothing():
    """V with a fit problem (pyid.validation.fit_problem) approves no design: the loop is left
    as measured (the best record's controller from estimation 2 on, else the last record's),
    and the reason says that V was not used and why."""
    M, kw = _linear_setup()
    problem = "V fits the record worse than an equation-error model of order 4: ..."
    h1 = _outcome(3000.0, 100.0)
    first = choose_design(M.a, M.b, history=[h1], validation=M, validation_problem=problem, **kw)
    assert first.kept_from == 1 and first.controller == h1.controller
    assert first.reason == ("keep the controller of estimation 1 (the last record): no new design "
                            f"can be checked (the validation model of record 1 is not used: {problem})")
    trusted = choose_design(M.a, M.b, history=[h1], validation=M, **kw)
    assert trusted.kept_from == 0                         # the same call with V trusted: a redesign
    good = _outcome(1500.0, 50.0, phi=1e6)
    bad = _outcome(1200.0, 40.0, ov=3.0, phi=5e5)         # faster but broke the bound
    c = choose_design(M.a, M.b, history=[h1, good, bad], validation=M, validation_problem=problem, **kw)
    assert c.kept_from == 2 and c.controller == good.controller
    assert c.reason.startswith("keep the controller of estimation 2 (best record): no new design")
    none_kept = choose_design(M.a, M.b, history=[h1, bad], validation=M, validation_problem=problem, **kw)
    assert none_kept.kept_from == 2 and "(the last record)" in none_kept.reason


THIRD_ORDER = UNDERDAMPED.replace("n: 2", "n: 3").replace(
    "A: [[0.0, 1.0], [-0.0004, -0.008]], B: [[0.0], [0.0008]],\n                 C: [[1.0, 0.0]], D: [[0.0]], x0: [0.0, 0.0]",
    "A: [[0.0, 1.0, 0.0], [-0.0004, -0.004, 1.0], [0.0, 0.0, -0.02]], B: [[0.0], [0.0], [0.02]],\n"
    "                 C: [[0.0008, 0.0, 0.0]], D: [[0.0]], x0: [0.0, 0.0, 0.0]")


@pytest.mark.parametrize("third", [False, True])
def test_a_lightly_damped_plant_keeps_the_bound_from_the_first_redesign(tmp_path, third):
    """Damping 0.1 on the StateSpace FMU, 0.0008/(s^2 + 0.004 s + 0.0004) (``third``: times
    1/(50 s + 1)), from the nominal 0.1/(s + 0.05). Before the fit's equation-error starts and
    its check, V_1 was a wrong resonance (or, for the third-order plant, of too low an order)
    and approved a C_2 that overshot by 561 % (2.94 %, then 2.16 % for the third order): now V is
    the plant, of order 2 or 3, and C_2 keeps the 0.5 % bound."""
    from pyid.experiment import run_experiment
    from pyid.scenario import load_scenario
    text = THIRD_ORDER if third else UNDERDAMPED.replace(
        "[-0.0004, -0.008]], B: [[0.0], [0.0008]],\n                 C: [[1.0, 0.0]]",
        "[-0.0004, -0.004]], B: [[0.0], [1.0]],\n                 C: [[0.0008, 0.0]]")
    assert text != UNDERDAMPED
    p = tmp_path / "resonant.yaml"
    p.write_text(text.format(fmu=ROOT / "fmus" / "vendor" / "StateSpace.fmu"))
    res = run_experiment(load_scenario(p), tmp_path / "out", progress=False)
    V = res[0].validation
    assert V.trusted and V.model.a.size == (4 if third else 3)
    assert res[1].overshoot_pct <= 0.5 + OVERSHOOT_TOL_PCT and np.isfinite(res[1].settling_time_s)
    summary = pd.read_csv(tmp_path / "out" / "summary.csv", keep_default_na=False)
    assert summary["validation_problem"].tolist() == ["", ""]
    assert float(summary["validation_reference_rms"].iloc[0]) == pytest.approx(V.rms_reference, rel=1e-9)


def test_with_nothing_to_keep_and_nothing_passing_a_slower_loop_or_the_last_controller():
    """No record from the second on kept the bound and no candidate at the best record's phi
    (or one step faster) passes on V: the rule raises phi as zero_overshoot does and takes the
    first slower design that passes on V; with none, the last record's controller runs again.
    (A two-step profile on the reactor, whose V of order 3 and 4 predicted its records'
    overshoot, once ended the run with a DesignError here.)"""
    M, kw = _linear_setup()
    kw = {**kw, "max_overshoot_pct": 0.5}
    h1, bad = _outcome(3000.0, 100.0), _outcome(1200.0, 40.0, ov=3.0, phi=1e4)
    V = _lagged(100)
    c = choose_design(M.a, M.b, history=[h1, bad], validation=V, **kw)
    assert c.kept_from == 0 and c.controller.phi > 1e4 * 1.5 ** 2
    assert c.reason.startswith(f"new design (phi {c.controller.phi:.4g}, raised): no earlier record")
    assert c.validated_overshoot_pct <= 0.5 and c.predicted_overshoot_pct <= 0.5
    assert _overshoot_on(V, c.controller, kw) <= 0.5                 # checked again, by hand
    last = choose_design(M.a, M.b, history=[h1, bad], validation=_lagged(200), **kw)
    assert last.kept_from == 2 and last.controller == bad.controller
    assert last.reason.startswith("keep the controller of estimation 2 (the last record): no record "
                                  "from the second on kept its overshoot bound, and no new design passes")
