"""The plant as vendors ship it: every record starts at the operating point, whatever the FMU does
at initialisation; set points are checked before any record; FMI 3 arrays and Model Exchange."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from pyid import golden
from pyid.errors import OperatingPointError, PlantError
from pyid.experiment import nominal_model, run_experiment
from pyid.linearize import first_order, linearise
from pyid.operating_point import PlantStarter
from pyid.plant import FMUPlant, Signal
from pyid.results import parse_poly
from pyid.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
SC = ROOT / "scenarios"
FMUS = ROOT / "fmus"


def variant(tmp_path, base: str, name: str, **changes):
    """A copy of scenarios/<base> with dotted-key changes, its FMU path made absolute."""
    d = yaml.safe_load((SC / base).read_text())
    d["name"] = name
    d["plant"]["fmu"] = str((SC / d["plant"]["fmu"]).resolve())
    for key, value in changes.items():
        node = d
        *path, last = key.split(".")
        for p in path:
            node = node.setdefault(p, {})
        if value is None:
            node.pop(last, None)
        else:
            node[last] = value
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(d))
    return load_scenario(p)


def summary(out):
    return pd.read_csv(out / "summary.csv")


def gain_tau(row):
    a, b = parse_poly(row["model_den"]), parse_poly(row["model_num"])
    return b[-1] / a[-1], 1.0 / a[-1]


# -- records start at the operating point ------------------------------------------------------
def test_cstr_records_start_at_the_operating_point(paper_run):
    s = summary(paper_run)
    assert np.all(np.abs(s["y0"] - 303.15) <= 1e-3)
    assert s["start_method"][0] == "initialised at u_op"
    assert all(m.startswith("reset, initialised at u_op") for m in s["start_method"][1:])
    for i in (1, 2, 3):
        rec = pd.read_csv(paper_run / f"estimation_{i}" / "plant_loop.csv")
        assert rec["y"].iloc[0] == pytest.approx(303.15, abs=1e-9)
    report = (paper_run / "report.md").read_text()
    assert "## Start of each record" in report and "initialised at u_op" in report


def test_input_is_set_before_initialisation(tmp_path):
    """The heated tank initialises at the steady state of the input it sees during initialisation:
    at a new operating point (318.15 K instead of its start value's 313.15 K) the record starts
    there only because u_op reaches the FMU before exitInitializationMode."""
    sc = variant(tmp_path, "heated_tank.yaml", "tank318", **{
        "operating_point.y": 318.15, "setpoint": [{"time": 0.0, "value": 318.15},
                                                  {"time": 100.0, "value": 321.15}],
        "estimations": 1})
    run_experiment(sc, tmp_path / "o", progress=False)
    s = summary(tmp_path / "o")
    assert s["start_settled_s"][0] == 0 and s["start_method"][0] == "initialised at u_op"
    assert abs(s["y0"][0] - 318.15) < 1e-9
    # the FMU's own start value would have put it 5 K lower
    with FMUPlant(FMUS / "vendor" / "HeatedTank.fmu", ["Q_set"], ["T_s"]) as p:
        assert p.get_outputs()[0] == pytest.approx(313.15, abs=0.01)


def test_fmu_that_initialises_elsewhere_is_settled_and_reinstantiated(tmp_path):
    """ReactorInit starts at the steady state of its own calibration flow (~5 K off), cannot save
    its state and its reset fails: every record is re-instantiated and settled, and the campaign
    improves as on our own FMU."""
    sc = variant(tmp_path, "reactor_init.yaml", "ri")
    out = tmp_path / "ri"
    run_experiment(sc, out, progress=False)
    s = summary(out)
    assert np.all(np.abs(s["y0"] - 303.15) <= 1e-3)
    assert np.all(s["start_settled_s"] > 0)
    assert "settled" in s["start_method"][0]
    assert all(m.startswith("re-instantiated (reset failed)") for m in s["start_method"][1:])
    # without the settling, the FMU would have started far away
    with FMUPlant(FMUS / "vendor" / "ReactorInit.fmu", [Signal("Fc_cmd", 3.6)],
                  [Signal("T_reactor", 1.0, -273.15)], initial_inputs=[1.5]) as p:
        assert abs(p.get_outputs()[0] - 303.15) > 1.0
    ov, st, J = s["overshoot_pct"], s["settling_time_s"], s["J_delta"]
    assert len(s) == 3
    assert ov[2] <= 1.0 and J[2] <= J[0] and st[2] <= 1.1 * st[1]
    for i in (1, 2, 3):
        rec = pd.read_csv(out / f"estimation_{i}" / "plant_loop.csv")
        assert abs(rec["y"].iloc[0] - 303.15) <= 1e-3


def test_settling_that_does_not_reach_the_operating_point_is_one_clear_error():
    with FMUPlant(FMUS / "vendor" / "ReactorInit.fmu", [Signal("Fc_cmd", 3.6)],
                  [Signal("T_reactor", 1.0, -273.15)], initial_inputs=[1.5029]) as p:
        starter = PlantStarter(p, 1.5029, 303.15, 1e-3, settle_time=50.0, Ts=1.0)
        with pytest.raises(OperatingPointError) as ei:
            starter.start()
    msg = str(ei.value)
    assert "\n" not in msg
    for part in ("y(0) = ", "y_op = 303.15", "u_op = 1.5029", "for 50 s", "operating_point.tolerance"):
        assert part in msg, part


def test_saved_state_is_restored_before_each_record(tmp_path):
    """StateSpace can get and set its state: started off the operating point (x0 = 0.5), it is
    settled once, and every record starts from the same restored state."""
    sc = variant(tmp_path, "state_space.yaml", "ss_off", **{
        "plant.start_values.x0": [0.5], "horizon": 1000.0, "estimations": 2})
    run_experiment(sc, tmp_path / "o", progress=False)
    s = summary(tmp_path / "o")
    assert "FMU state saved" in s["start_method"][0]
    assert "state restored" in s["start_method"][1]
    assert s["y0"][0] == s["y0"][1] and abs(s["y0"][0]) <= 1e-3
    r1 = pd.read_csv(tmp_path / "o" / "estimation_1" / "plant_loop.csv")
    r2 = pd.read_csv(tmp_path / "o" / "estimation_2" / "plant_loop.csv")
    assert r1["y"].iloc[0] == r2["y"].iloc[0]


def test_a_state_restore_that_does_not_take_effect_is_caught_and_the_plant_reset(tmp_path, monkeypatch):
    """An FMU that declares canGetAndSetFMUstate but whose restore does nothing (a vendor's
    probe found one) must not start record 2 where record 1 ended (at the set point): the
    restore is checked against the saved output, and the plant is reset and settled instead,
    the start method saying so; no state is saved again."""
    sc = variant(tmp_path, "state_space.yaml", "ss_norestore", **{
        "plant.start_values.x0": [0.5], "horizon": 1000.0, "estimations": 3})
    monkeypatch.setattr(FMUPlant, "restore_state", lambda self, saved: None)
    run_experiment(sc, tmp_path / "o", progress=False)
    s = summary(tmp_path / "o")
    assert np.all(np.abs(s["y0"]) <= 1e-3), s["y0"].tolist()
    assert "FMU state saved" in s["start_method"][0]
    assert s["start_method"][1].startswith("FMU state restore ignored (y = ")
    assert "settled" in s["start_method"][1] and "saved" not in s["start_method"][1].split(";")[1]
    assert s["start_method"][2].startswith("FMU state restore not used (it did not restore the saved state); reset")
    assert "settled" in s["start_method"][2] and "state saved" not in s["start_method"][2]
    for i in (1, 2, 3):
        rec = pd.read_csv(tmp_path / "o" / f"estimation_{i}" / "plant_loop.csv")
        assert abs(rec["y"].iloc[0]) <= 1e-3


# -- checks before any record ------------------------------------------------------------------
def test_operating_point_input_outside_range(tmp_path):
    sc = variant(tmp_path, "short.yaml", "uout", **{"operating_point.u": 3.0})
    with pytest.raises(OperatingPointError, match=r"operating_point.u = 3 is outside plant.input.range \[0, 2.33\]"):
        run_experiment(sc, tmp_path / "o", progress=False)
    assert not (tmp_path / "o" / "estimation_1").exists()


def test_unreachable_setpoint_is_refused_then_allowed(tmp_path):
    """A -3 K step needs about 3 cm3/s of coolant, more than the 2.33 cm3/s valve."""
    sc = variant(tmp_path, "short.yaml", "minus3", **{
        "setpoint": [{"time": 0.0, "value": 303.15}, {"time": 50.0, "value": 300.15}]})
    with pytest.raises(OperatingPointError) as ei:
        run_experiment(sc, tmp_path / "o", progress=False)
    msg = str(ei.value)
    assert "set point 300.15 cannot be held" in msg and "[0, 2.33]" in msg
    need = float(msg.split("needs about ")[1].split()[0])
    assert 2.6 < need < 3.3
    assert "allow_unreachable_setpoint" in msg
    assert not (tmp_path / "o" / "estimation_1").exists()
    sc = variant(tmp_path, "short.yaml", "minus3ok", **{
        "setpoint": [{"time": 0.0, "value": 303.15}, {"time": 50.0, "value": 300.15}],
        "operating_point.allow_unreachable_setpoint": True})
    res = run_experiment(sc, tmp_path / "ok", progress=False)
    assert not res[0].steps_settled and not res[0].converged
    assert "**set point not reached:** 300.15 needs about" in (tmp_path / "ok" / "report.md").read_text().lower()
    assert summary(tmp_path / "ok")["steps_settled"][0] == False  # noqa: E712


def test_unreachable_setpoint_cli_exit_code(tmp_path):
    sc = variant(tmp_path, "short.yaml", "minus3cli", **{
        "setpoint": [{"time": 0.0, "value": 303.15}, {"time": 50.0, "value": 300.15}]})
    out = subprocess.run([sys.executable, "-m", "pyid", "run", sc.source, "--out", str(tmp_path / "o"),
                          "--quiet"], capture_output=True, text=True)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "set point 300.15" in out.stderr


def test_nominal_linearisation_on_the_valve_limit_is_named(tmp_path):
    """Nominal kinetics so fast that 303.15 K would need more coolant than the valve gives: the
    error says so instead of the root finder's message."""
    sc = variant(tmp_path, "short.yaml", "limit", **{
        "nominal.linearise.start_values": {"k": 1.19e-2, "E": 40000.0}})
    with pytest.raises(OperatingPointError) as ei:
        nominal_model(sc)
    msg = str(ei.value)
    assert "nominal" in msg and "valve" in msg.lower() or "limit" in msg
    assert "not making good progress" not in msg


# -- FMI 3 -------------------------------------------------------------------------------------
def test_fmi3_linearisation_equals_fmi2():
    sv = {"k": 1.785e-3, "E": 10000.0}
    inp, out = Signal("q_CH_cmd", 1e-6), Signal("T")
    l2 = linearise(FMUS / "CSTR.fmu", inp, out, 303.15, sv, u_range=(0.0, 2.33))
    l3 = linearise(FMUS / "CSTR_fmi3.fmu", inp, out, 303.15, sv, u_range=(0.0, 2.33))
    a2, b2 = first_order(l2)
    a3, b3 = first_order(l3)
    assert np.allclose(np.r_[a3, b3], np.r_[a2, b2], rtol=1e-9, atol=0)
    assert l3.op.u == pytest.approx(l2.op.u, rel=1e-9)


def test_fmi3_paper_scenario_agrees_with_golden(tmp_path):
    sc = variant(tmp_path, "paper.yaml", "paper", **{"plant.fmu": str(FMUS / "CSTR_fmi3.fmu")})
    run_experiment(sc, tmp_path / "p3", progress=False)
    assert golden.compare(tmp_path / "p3", "paper") == []


def test_state_space_fmu_with_arrays_is_identified(tmp_path):
    """StateSpace (FMI 3 arrays, forward Euler at 1 s) configured as K = -3.6, tau = 300 s."""
    sc = load_scenario(SC / "state_space.yaml")
    run_experiment(sc, tmp_path / "ss", progress=False)
    s = summary(tmp_path / "ss")
    for _, row in s.iterrows():
        K, tau = gain_tau(row)
        assert K == pytest.approx(-3.6, rel=5e-3)
        assert tau == pytest.approx(300.0, rel=1e-2)
    assert np.all(np.abs(s["y0"]) <= 1e-3)


def test_array_element_mapping_errors():
    f = FMUS / "vendor" / "StateSpace.fmu"
    one = {"m": 1, "n": 1, "r": 1, "A": [[-0.01]], "B": [[1.0]], "C": [[1.0]], "D": [[0.0]], "x0": [0.0]}
    with pytest.raises(PlantError, match=r"'y\[2\]': index out of range for array 'y' of shape \(1,\)"):
        FMUPlant(f, ["u[1]"], ["y[2]"], start_values=one)
    with pytest.raises(PlantError, match=r"'y' is an array of shape \(3,\); map one element"):
        FMUPlant(f, ["u[1]"], ["y"])
    with pytest.raises(PlantError, match=r"start value 'A' has 4 values; 'A' has 1"):
        FMUPlant(f, ["u[1]"], ["y[1]"], start_values={**one, "A": [[1.0, 0.0], [0.0, 1.0]]})
    with pytest.raises(PlantError, match=r"input variable 'uu\[1\]' not found.*close matches: u"):
        FMUPlant(f, ["uu[1]"], ["y[1]"], start_values=one)
    # the whole array is read and the element mapped: y[2] of the default 3x3 identity system
    with FMUPlant(f, ["u[2]"], ["y[2]", "y[3]"]) as p:
        p.check_step(1.0)
        p.set_inputs([5.0])
        assert p.get_outputs() == [5.0, 3.0]          # D = I: y = u, u[3] keeps its start value 3


def test_fixed_step_fmu_refuses_other_sampling_times(tmp_path):
    sc = variant(tmp_path, "state_space.yaml", "ss_half", **{"sampling_time": 0.5})
    with pytest.raises(PlantError, match=r"sampling_time 0.5 s is not a whole multiple of the FMU's "
                                         r"fixedInternalStepSize 1 s"):
        run_experiment(sc, tmp_path / "o", progress=False)


# -- set-point profiles ------------------------------------------------------------------------
def test_two_step_profile_has_finite_metrics_per_step(tmp_path):
    sc = variant(tmp_path, "paper.yaml", "profile", **{
        "setpoint": [{"time": 0.0, "value": 303.15}, {"time": 100.0, "value": 306.15},
                     {"time": 2600.0, "value": 303.15}],
        "horizon": 5000.0, "identification.standard_order": 0})
    res = run_experiment(sc, tmp_path / "o", progress=False)
    assert len(res) == 3
    steps = pd.read_csv(tmp_path / "o" / "steps.csv")
    assert len(steps) == 6 and list(steps["r_to"][:2]) == [306.15, 303.15]
    assert np.all(np.isfinite(steps["overshoot_pct"])) and np.all(np.isfinite(steps["settling_time_s"]))
    s = summary(tmp_path / "o")
    assert np.all(np.isfinite(s["J_delta"])) and s["steps_settled"].all()
    assert "## Set-point steps" in (tmp_path / "o" / "report.md").read_text()


# -- the reactor compiled by our pipeline with initial equations der(x) = 0 ---------------------
@pytest.mark.parametrize("fmu", ["ReactorSteadyInit.fmu", "ReactorSteadyInit_fmi3.fmu"])
def test_steady_state_initialising_reactor(tmp_path, fmu):
    """CSTRLab.ReactorSteadyInit initialises at the steady state of the input it sees during
    initialisation; its input start value is 1 cm3/s, not the operating point. With a rough
    nominal model and no operating_point.u, three estimations improve as on our CSTR."""
    with FMUPlant(FMUS / fmu, [Signal("F_cool", 0.06)], [Signal("theta", 1.0, -273.15)]) as p:
        assert abs(p.get_outputs()[0] - 303.15) > 1.0        # at its own start value: far off
    sc = variant(tmp_path, "steady_init.yaml", "si", **{"plant.fmu": str(FMUS / fmu)})
    assert sc.operating_point.u is None
    out = tmp_path / "si"
    run_experiment(sc, out, progress=False)
    s = summary(out)
    assert np.all(np.abs(s["y0"] - 303.15) <= 1e-3) and np.all(s["start_settled_s"] == 0)
    for i in (1, 2, 3):
        rec = pd.read_csv(out / f"estimation_{i}" / "plant_loop.csv")
        assert abs(rec["y"].iloc[0] - 303.15) <= 1e-3
    ov, st, J = s["overshoot_pct"], s["settling_time_s"], s["J_delta"]
    assert ov[2] <= 1.0 and J[2] <= J[0] and st[2] <= 1.1 * st[1]


def test_given_input_that_does_not_hold_the_operating_point(tmp_path):
    """StateSpace starts at x0 = 0 = y_op whatever u is, so y(0) passes; u = 0.5 holds -1.8."""
    sc = variant(tmp_path, "state_space.yaml", "ss_badu", **{"operating_point.u": 0.5})
    with pytest.raises(OperatingPointError) as ei:
        run_experiment(sc, tmp_path / "o", progress=False)
    msg = str(ei.value)
    assert msg.startswith(sc.source) and "\n" not in msg
    assert "operating_point.u = 0.5 does not hold operating_point.y = 0" in msg and "-1.8" in msg
    assert not (tmp_path / "o" / "estimation_1").exists()


@pytest.mark.parametrize("change,key,text", [
    ({"plant.input": {"name": "Fc_sett", "scale": 0.06, "range": [0.0, 2.33]}}, "plant.input.name",
     "close matches: Fc_set"),
    ({"plant.output": {"name": "Tr", "offset": -273.15}}, "plant.output.name", "'Tr' not found"),
    ({"plant.monitor": [{"name": "Fcc", "scale": 0.06}]}, "plant.monitor", "close matches: Fc"),
    ({"plant.start_values": {"k00": 1.0}}, "plant.start_values", "close matches: k0"),
    ({"plant.fmu": "nope.fmu"}, "plant.fmu", "FMU file not found"),
])
def test_mapping_errors_name_the_scenario_and_key(tmp_path, change, key, text):
    sc = variant(tmp_path, "vendor_reactor.yaml", "map", **change)
    with pytest.raises(PlantError) as ei:
        run_experiment(sc, tmp_path / "o", progress=False)
    msg = str(ei.value)
    assert msg.startswith(f"{sc.source}: {key}: ") and text in msg and "\n" not in msg
    assert "steady-state search" not in msg


def test_fmi3_model_exchange_takes_its_number_of_states_from_the_instance():
    """An FMI 3 FMU's structural parameters may size its states otherwise than the model
    description's numberOfContinuousStates (written for their defaults): the Reference FMUs'
    StateSpace configured with n = 1 failed 'fmi3GetContinuousStates failed with status 3'
    (a probe's finding). The evaluator asks the instance (fmi3GetNumberOfContinuousStates)."""
    from pyid.plant import FMUArchive, ModelExchange
    with FMUArchive(FMUS / "CSTR_fmi3.fmu") as archive:
        right = int(archive.md.numberOfContinuousStates)
        archive.md.numberOfContinuousStates = right + 4          # what the XML would say
        me = ModelExchange(archive, "q_CH_cmd", "T", {})
        try:
            assert me.nx == right and me.x0.size == right and len(me.state_names) == right
            dx, y = me.eval(me.x0, me.u0)
            assert dx.size == right and np.isfinite(y)
        finally:
            me.close()


class _LinearME:
    """A stand-in for pyid.plant.ModelExchange: dx = A x + B u, y = C x (FMU units), every state
    initialised at 0, as the Reference FMUs' StateSpace is."""
    path = "linear.fmu"

    def __init__(self, A, B, C):
        from pyid.plant import Signal
        self.A, self.B, self.C = (np.atleast_2d(np.asarray(m, float)) for m in (A, B, C))
        self.nx = self.A.shape[0]
        self.x0, self.u0 = np.zeros(self.nx), 0.0
        self.inp, self.out = Signal("u"), Signal("y")

    def eval(self, x, u):
        x = np.asarray(x, float)
        return self.A @ x + self.B[:, 0] * u, float(self.C[0] @ x)


@pytest.mark.parametrize("n", [1, 3])
def test_the_model_exchange_steady_state_search_starts_from_states_at_zero(n):
    """States initialised at 0 were scaled by 1e-12 and the root search gave up (fsolve ier 5 at
    x = 1.2e-4 instead of 1.8, a probe's finding): a state at 0 is scaled by 1. The steady
    state is checked against the linear algebra's."""
    from pyid.linearize import me_steady_output, me_steady_state
    A = np.diag([-1 / 300.0, -1 / 50.0, -1 / 20.0][:n]) + np.diag([1 / 50.0, 1 / 20.0][:n - 1], -1)
    B = np.r_[-0.012, np.zeros(n - 1)][:, None]
    C = np.r_[np.zeros(n - 1), 1.0][None, :]
    me = _LinearME(A, B, C)
    out = me_steady_state(me, 1.8, u_range=(-2.0, 2.0))
    assert out is not None
    x, u = out
    gain = (-C @ np.linalg.solve(A, B)).item()              # y = gain u in steady state
    assert u == pytest.approx(1.8 / gain, rel=1e-9)
    assert x == pytest.approx(-np.linalg.solve(A, B[:, 0] * u), rel=1e-9, abs=1e-12)
    assert me_steady_output(me, u) == pytest.approx(1.8, rel=1e-9)


class _Exponential:
    """A stand-in for the Co-Simulation plant: y' = p y + u, exact steps, y(0) = 0."""
    path = "plant.fmu"

    class md:
        class coSimulation:
            canHandleVariableCommunicationStepSize = True

    def __init__(self, p):
        self.p, self.y, self.u = p, 0.0, 0.0

    def reset(self, inputs):
        self.y, self.u = 0.0, inputs[0]

    def set_inputs(self, u):
        self.u = u[0]

    def do_step(self, h):
        e = np.exp(self.p * h)
        self.y = e * self.y + (e - 1) / self.p * self.u

    def get_outputs(self):
        return [self.y]


def test_a_plant_that_runs_away_at_constant_input_is_named_unstable():
    """The settling search waited 200000 s and said 'did not settle' for an open-loop unstable
    plant (a probe's finding, pointing the user the wrong way): an output whose change per
    window grows geometrically stops the search at once with what to do instead. A stable plant
    still settles to its steady state, u / -p."""
    from pyid.operating_point import settled_output
    with pytest.raises(OperatingPointError) as ei:
        settled_output(_Exponential(0.001), 1.0, 1.0)
    msg = str(ei.value)
    assert msg.startswith("plant.fmu: at input 1 the output runs away") and "unstable in open loop" in msg
    assert "operating_point.u" in msg and "allow_unreachable_setpoint" in msg and " in 4000 s" in msg
    assert settled_output(_Exponential(-0.01), 1.0, 1.0) == pytest.approx(100.0, rel=1e-9)


def test_an_unstable_linearisation_for_the_nominal_model_names_the_file_and_key(monkeypatch):
    """first_order's 'not stable' error named neither the scenario nor the key (a probe's
    finding): it does now, and says what to give instead; the eigenvalues on one line."""
    from pyid import experiment
    from pyid.linearize import Linearisation, first_order
    from pyid.plant import FMUArchive
    with pytest.raises(PlantError) as ei:
        first_order(Linearisation(A=np.array([[0.001, 0.0], [0.0, -1.0]]), B=np.ones((2, 1)),
                                  C=np.ones((1, 2)), D=np.zeros((1, 1)), op=None))
    assert "(eigenvalues 0.001, -1);" in str(ei.value)

    def unstable(lin):
        raise PlantError("the linearisation is not stable (eigenvalues 0.001); a first-order nominal "
                         "model needs a stable operating point")
    monkeypatch.setattr(experiment, "first_order", unstable)
    sc = load_scenario(SC / "paper.yaml")
    with FMUArchive(sc.fmu_path) as archive, pytest.raises(PlantError) as ei:
        experiment.prepare(sc, archive)
    msg = str(ei.value)
    assert msg.startswith(f"{sc.source}: nominal.linearise (no nominal.polynomials given): the "
                          "linearisation is not stable") and msg.endswith("give nominal.polynomials")


class _TwoLags:
    """A stand-in plant: x' = (u - x) / 50, y' = (x - y) / 20 (exact steps, u, x, y from 0), whose
    state restore brings back y but not x when ``partial`` (a probe's FMU did so: pythonfmu
    saves only the variables it registers)."""
    path = "twolags.fmu"
    can_save_state = True

    class md:
        class coSimulation:
            canHandleVariableCommunicationStepSize = True

    def __init__(self, partial, y_init=0.0):
        self.partial, self.y_init = partial, y_init
        self.x, self.y, self.time, self.step_index = 0.0, y_init, 0.0, 0
        self.initial_inputs, self.u = [0.0], 0.0

    def reset(self, inputs):
        self.x, self.y, self.time = 0.0, self.y_init, 0.0
        self.u, self.step_index = inputs[0], 0
        return "reset"

    def set_inputs(self, u):
        self.u = u[0]

    def do_step(self, h):
        import scipy.linalg
        A = np.array([[-1 / 50, 0.0], [1 / 20, -1 / 20]])
        Phi = scipy.linalg.expm(A * h)
        xu = np.linalg.solve(A, (Phi - np.eye(2)) @ np.array([1 / 50, 0.0])) * self.u
        self.x, self.y = Phi @ np.array([self.x, self.y]) + xu
        self.time += h
        self.step_index += 1

    def get_outputs(self):
        return [self.y]

    def save_state(self):
        return (self.x, self.y, self.time)

    def restore_state(self, s):
        if not self.partial:
            self.x = s[0]
        self.y, self.time, self.step_index = s[1], s[2], 0


@pytest.mark.parametrize("partial", [False, True])
def test_a_state_restore_that_misses_a_hidden_state_is_caught(partial):
    """A restore that brings the output back but not a hidden state passed the check of y and
    the record started in a wrong state (settling 0 s, J^Delta 170 times too large, exit 0: a
    probe's finding). The outputs with u_op held for a few steps are compared with those after
    the save: a partial restore is found, the plant is reset and settled; the hidden state at
    the start is then the steady one (x = y = u_op), as after a complete restore."""
    from pyid.operating_point import PlantStarter
    p = _TwoLags(partial)
    st = PlantStarter(p, 1.0, 1.0, 1e-6, settle_time=5000.0, Ts=1.0)
    first = st.start()
    assert "FMU state saved" in first.how and abs(p.x - 1.0) < 1e-6
    for _ in range(300):                      # a record: the input elsewhere
        p.set_inputs([2.0])
        p.do_step(1.0)
    again = st.start()
    assert abs(p.x - 1.0) < 1e-6 and abs(p.y - 1.0) < 1e-6, (p.x, p.y, again.how)
    if partial:
        assert again.how.startswith("FMU state restore incomplete") and "settled" in again.how
    else:
        assert again.how == f"settled {first.settled_s:g} s at u_op once, FMU state restored"


def test_an_output_at_y_op_over_a_hidden_state_that_is_not_steady_is_settled():
    """A probe's two-lag FMU initialised its output at y_op and its first lag empty: the record
    started 'initialised at u_op' and y dipped by 4 times the step before the step came (the
    identified tau 191 s instead of 326 s). An FMU that can save its state is held at u_op for a
    few steps from a copy; when y moves it is settled first. One that is steady starts at once."""
    from pyid.operating_point import PlantStarter
    p = _TwoLags(False, y_init=1.0)            # y(0) = y_op = 1 at u_op = 1, x(0) = 0 instead of 1
    st = PlantStarter(p, 1.0, 1.0, 1e-6, settle_time=5000.0, Ts=1.0)
    start = st.start()
    assert "y(0) at y_op but not steady" in start.how and start.settled_s > 0, start.how
    assert abs(p.x - 1.0) < 1e-6 and abs(p.y - 1.0) < 1e-6
    steady = _TwoLags(False, y_init=1.0)
    steady.reset = lambda inputs: (setattr(steady, "x", 1.0), setattr(steady, "y", 1.0), "reset")[-1]
    steady.x = 1.0
    st2 = PlantStarter(steady, 1.0, 1.0, 1e-6, settle_time=5000.0, Ts=1.0)
    assert st2.start().settled_s == 0.0 and steady.time == 0.0


def test_a_plant_that_overflows_within_one_window_is_called_unstable(tmp_path):
    """A state-space FMU whose A was left at an unstable value (the Reference FMUs' StateSpace
    defaults to A = I) overflowed within one settling window, before the runaway check could see
    the output grow: the error was 'output is nan at t = 1000 s', with nothing about why."""
    from pyid.scenario import load_scenario
    d = yaml.safe_load((ROOT / "scenarios" / "state_space.yaml").read_text())
    d["plant"]["fmu"] = str(ROOT / "fmus" / "vendor" / "StateSpace.fmu")
    d["plant"]["start_values"]["A"] = [[1.0]]          # x(k+1) = 2 x(k) + B u: inf after 1024 s
    p = tmp_path / "unstable.yaml"
    p.write_text(yaml.safe_dump(d))
    with pytest.raises(OperatingPointError) as ei:
        nominal_model(load_scenario(p))
    msg = str(ei.value)
    assert "\n" not in msg
    assert "the output overflowed to" in msg and "the plant looks unstable in open loop" in msg, msg
    assert "give operating_point.u and nominal.polynomials" in msg


def test_a_steady_state_at_zero_is_exactly_zero():
    """The root search's u at y_op = 0 of a linear plant came out as 1e-322 (the Reference FMUs'
    StateSpace), which reached report.md and the exported controller.json."""
    from pyid.linearize import me_steady_state
    from pyid.plant import Signal

    class LinearME:                  # der(x) = A x + B u, y = x1: the probe's configuration
        nx, x0, u0, path = 3, np.zeros(3), 0.0, Path("linear.fmu")
        inp, out = Signal("u[1]"), Signal("y[1]")

        def eval(self, x, u):
            return (np.diag([-1 / 300, -1.0, -1.0]) @ np.asarray(x) + np.array([-0.012, 0, 0]) * u,
                    float(x[0]))
    x, u = me_steady_state(LinearME(), 0.0, (-2.0, 2.0))
    assert u == 0.0 and np.all(np.abs(x) < 1e-300)
    x, u = me_steady_state(LinearME(), 1.0, (-2.0, 2.0))           # and elsewhere unchanged
    assert u == pytest.approx(-1 / 3.6, rel=1e-10) and x[0] == pytest.approx(1.0, rel=1e-12)
