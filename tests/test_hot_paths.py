"""The co-simulation's written-out hot paths give exactly what the generic code gives, and keep
its error checks: the plant's ``hot_path`` (one input, one, two or more outputs, FMI 2 and 3)
against ``get_outputs``/``set_inputs``/``do_step``; the two-state ControllerBlock against
DiscreteController.output/advance; the whole loop of the experiment (and of ``make bench``) in
its fast mode against its per-step, generic one."""
from pathlib import Path

import numpy as np
import pytest

from pyid.controller import DiscreteController, discretise
from pyid.cosim import ControllerBlock, NoiseBlock, PlantBlock, Recorder, ReferenceBlock, run
from pyid.design import lq_design
from pyid.identifier import OnlineIdentifier
from pyid.plant import FMUPlant, PlantError, Signal, StepError

ROOT = Path(__file__).resolve().parents[1]
FMU2 = ROOT / "fmus" / "CSTR.fmu"
FMU3 = ROOT / "fmus" / "CSTR_fmi3.fmu"
FAULTY = ROOT / "fmus" / "vendor" / "FaultyTank.fmu"
OUTPUTS = {1: ["T"], 2: ["T", Signal("q_CH", 1e-6)],
           3: [Signal("T", 1.0, -273.15), Signal("q_CH", 1e-6), "T_CH"]}


class Valve:
    """Coolant flow [cm³/s] with steps and a ramp: the plant moves."""
    inputs, outputs = (), ("u",)

    def output(self, k, t, s):
        s["u"] = 1.5 + (0.4 if k >= 30 else 0.0) - 0.002 * k

    def update(self, k, t, s):
        pass


def generic(block):
    """The block with its class's generic methods (the instance's fast ones removed)."""
    for name in ("output", "update"):
        block.__dict__.pop(name, None)
    return block


def plant_rows(fmu, outputs, fast):
    names = [f"y{i}" for i in range(len(outputs))]
    with FMUPlant(fmu, [Signal("q_CH_cmd", 1e-6)], outputs) as plant:
        pb = PlantBlock(plant, 1.0, "u", names)
        assert ("output" in vars(pb)) is True       # the plant offers its hot path
        rec = Recorder(["u", *names])
        run([pb if fast else generic(pb), Valve(), rec], 200, 1.0, progress=False)
        return rec.rows, plant.time, plant.step_index


@pytest.mark.parametrize("fmu", [FMU2, FMU3], ids=["fmi2", "fmi3"])
@pytest.mark.parametrize("n_out", [1, 2, 3])
def test_plant_hot_path_records_the_same_rows(fmu, n_out):
    fast = plant_rows(fmu, OUTPUTS[n_out], True)
    assert fast == plant_rows(fmu, OUTPUTS[n_out], False)      # every float, time, step count
    assert fast[1] == 200.0 and fast[2] == 200


def test_hot_path_read_and_advance_equal_the_methods():
    with FMUPlant(FMU2, [Signal("q_CH_cmd", 1e-6)], OUTPUTS[2]) as a, \
            FMUPlant(FMU2, [Signal("q_CH_cmd", 1e-6)], OUTPUTS[2]) as b:
        read, advance = a.hot_path(0.5)
        for u in (1.5, 2.0, 0.3, 0.3, 1.1):
            assert read() == tuple(b.get_outputs())
            advance(u)
            b.set_inputs([u]); b.do_step(0.5)
        assert (a.time, a.step_index) == (b.time, b.step_index) == (2.5, 5)


def test_hot_path_nan_input_names_the_input():
    with FMUPlant(FMU2, [Signal("q_CH_cmd", 1e-6)], ["T"]) as p:
        _, advance = p.hot_path(1.0)
        with pytest.raises(StepError, match=r"input 'q_CH_cmd' is nan \(not set\) at t = 0 s \(step 0\)"):
            advance(float("nan"))
        assert p.step_index == 0


@pytest.mark.parametrize("n_out", [1, 2, 3])
def test_hot_path_non_finite_output_names_the_output(n_out):
    # T in units of 1e-307 K is beyond the largest float: inf, in the last place of the outputs
    outputs = [Signal("q_CH", 1e-6), "T_CH"][:n_out - 1] + [Signal("T", 1e-307)]
    with FMUPlant(FMU2, [Signal("q_CH_cmd", 1e-6)], outputs) as p:
        read, _ = p.hot_path(1.0)
        with pytest.raises(StepError, match=r"output 'T' is inf at t = 0 s \(step 0\)"):
            read()
        with pytest.raises(StepError, match=r"output 'T' is inf"):
            p.get_outputs()


@pytest.mark.parametrize("mode,fail_time,pattern", [
    (3.0, 5.0, r"output 'T_s' is nan at t = [56] s"),
    # a failing step quotes what the FMU logged (pyid/fmu_log.py), in the hot path too
    (1.0, 2.0, r"the FMU logged: \[Error\] fail_mode 1: the solver failed at t = 2 s")],
    ids=["nan-output", "failing-step-quotes-the-fmu"])
def test_hot_path_fault_of_the_fmu_mid_run(mode, fail_time, pattern):
    with FMUPlant(FAULTY, ["Q_set"], ["T_s", "Q"], start_values={"fail_time": fail_time, "fail_mode": mode}) as p:
        read, advance = p.hot_path(1.0)
        with pytest.raises(StepError, match=pattern):
            for _ in range(10):
                read()
                advance(0.836)


def test_hot_path_failing_step_reports_time():
    # E = 5000 kJ/mol overflows exp() in the kinetics: the FMU's solver returns Error
    with FMUPlant(FMU2, ["q_CH_cmd"], ["T"], start_values={"E": 5e6}) as p:
        _, advance = p.hot_path(100.0)
        with pytest.raises(StepError, match=r"doStep from t = 0 s by h = 100 s \(step 0\) returned (Error|Discard)"):
            advance(1.5e-6)
        assert p.time == 0.0 and p.step_index == 0


def test_hot_path_keeps_the_fixed_step_check(tmp_path):
    from test_plant_errors import rewrite
    fixed = rewrite(tmp_path, "fixedstep.fmu", lambda md: md.replace(
        'canHandleVariableCommunicationStepSize="true"', 'canHandleVariableCommunicationStepSize="false"'))
    with FMUPlant(fixed, ["q_CH_cmd"], ["T"]) as p:
        _, advance = p.hot_path(10.0)
        p.check_step(1.0)                          # after the hot path was made: still checked
        with pytest.raises(PlantError, match="cannot handle a variable communication step"):
            advance(1.5e-6)


def test_replaced_methods_turn_the_hot_path_off(monkeypatch):
    """A subclass or a patch that replaces get_outputs, set_inputs or do_step is called."""
    calls = []

    class Logged(FMUPlant):
        def do_step(self, h):
            calls.append(h)
            super().do_step(h)
    with Logged(FMU2, [Signal("q_CH_cmd", 1e-6)], ["T"]) as p:
        assert p.hot_path(1.0) is None
        run([PlantBlock(p, 1.0), Valve()], 3, 1.0, progress=False)
    assert calls == [1.0, 1.0, 1.0]
    real = FMUPlant.get_outputs
    monkeypatch.setattr(FMUPlant, "get_outputs", lambda self: calls.append("get") or real(self))
    with FMUPlant(FMU2, [Signal("q_CH_cmd", 1e-6)], ["T"]) as p:
        assert p.hot_path(1.0) is None
        run([PlantBlock(p, 1.0), Valve()], 2, 1.0, progress=False)
    assert calls[3:] == ["get", "get"]


def test_hot_path_follows_a_new_instance_and_refuses_a_closed_one(monkeypatch):
    from fmpy.fmi1 import FMICallException
    with FMUPlant(FMU2, [Signal("q_CH_cmd", 1e-6)], ["T"]) as a, \
            FMUPlant(FMU2, [Signal("q_CH_cmd", 1e-6)], ["T"]) as b:
        read, advance = a.hot_path(1.0)
        advance(0.5)

        def fails():
            raise FMICallException(function="fmi2Reset", status=3)
        monkeypatch.setattr(a.fmu, "reset", fails)
        assert a.reset() == "re-instantiated"
        for u in (0.5, 2.0, 1.0):                  # the new instance's functions
            assert read() == tuple(b.get_outputs())
            advance(u)
            b.set_inputs([u]); b.do_step(1.0)
        assert read() == tuple(b.get_outputs())
    with pytest.raises(PlantError, match="the FMU instance is closed"):
        read()
    with pytest.raises(PlantError, match="the FMU instance is closed"):
        advance(1.5)


# -- the controller block ----------------------------------------------------------------------
class Errors:
    """r and y_meas from a list: errors that saturate the valve both ways, and exact zeros."""
    inputs, outputs = (), ("r", "y_meas")

    def __init__(self, e):
        self.e = e

    def output(self, k, t, s):
        s["r"], s["y_meas"] = (0.0, -0.0) if self.e[k] == 0 else (3.0, 3.0 - self.e[k])

    def update(self, k, t, s):
        pass


def bits(rows):
    return [tuple(x.hex() if isinstance(x, float) else x for x in r) for r in rows]


def controller_rows(dc, e, fast):
    cb = ControllerBlock(dc, 1.5)
    assert ("output" in vars(cb)) is (dc.n == 2)     # the written-out path for two states
    rec = Recorder(["r", "y_meas", "u", "u_dev"])
    run([Errors(e), cb if fast else generic(cb), rec], len(e), 1.0, progress=False)
    return bits(rec.rows), list(dc.x)


@pytest.mark.parametrize("a,b", [([1, 1 / 300], [-2 / 300]), ([1, 0.03, 0.0002], [1e-5, 2e-4])],
                         ids=["two states", "three states"])
def test_controller_block_records_the_same_bits(a, b):
    ctrl = lq_design(a, b, 1.0, 200.0, -0.01)
    rng = np.random.default_rng(5)
    e = np.concatenate([np.zeros(20), rng.normal(0, 50, 300), np.full(500, 40.0), np.full(500, -40.0),
                        rng.normal(0, 0.01, 300), np.zeros(50)]).tolist()
    fast = controller_rows(discretise(ctrl, 1.0, -1.5, 0.8), e, True)
    assert fast == controller_rows(discretise(ctrl, 1.0, -1.5, 0.8), e, False)
    dc = discretise(ctrl, 1.0, -1.5, 0.8)             # and DiscreteController.step, sample by sample
    steps = [dc.step(3.0 if x else 0.0, 3.0 - x if x else -0.0) for x in e]
    assert [r[5] for r in fast[0]] == [v.hex() for v in steps] and fast[1] == dc.x
    assert {r[5] for r in fast[0]} >= {(-1.5).hex(), (0.8).hex()}      # both limits reached


def test_replaced_controller_methods_are_called():
    calls = []

    class Logged(DiscreteController):
        def advance(self, e, v):
            calls.append(e)
            super().advance(e, v)
    dc = discretise(lq_design([1, 1 / 300], [-2 / 300], 1.0, 200.0, -0.01), 1.0)
    logged = Logged(dc.Phi, dc.Ge, dc.Gv, dc.C, dc.u_min, dc.u_max, dc.Ts)
    cb = ControllerBlock(logged, 0.0)
    assert "output" not in vars(cb)
    run([Errors([1.0, 2.0]), cb], 2, 1.0, progress=False)
    assert calls == [1.0, 2.0]


# -- the experiment's loop -----------------------------------------------------------------------
def cstr_loop(path, fast):
    """The loop of bench.closed_loop: fast (written-out plant and controller, batched identifier,
    writer process) or slow (generic methods, identifier per step, recorder inline)."""
    from pyid.yk import Model
    model = Model.of([1, 0.0032], [-0.0117])
    ctrl = lq_design(model.a, model.b, 1.0, 1e6, -0.003)
    with FMUPlant(FMU2, [Signal("q_CH_cmd", 1e-6)], ["T", Signal("q_CH", 1e-6)]) as plant:
        pb = PlantBlock(plant, 1.0, "u", ["y", "q_CH"])
        cb = ControllerBlock(discretise(ctrl, 1.0, -1.503, 0.827), 1.503)
        online = OnlineIdentifier(1.0, ctrl, model, **({} if fast else {"block": 1}))
        rec = Recorder(["r", "y", "y_dev", "y_meas", "u", "u_dev", "q_CH"], path,
                       writer="process" if fast else "inline")
        run([ReferenceBlock([(0.0, 303.15), (100.0, 306.15)], 303.15), pb if fast else generic(pb),
             NoiseBlock(0.02, 7, 3000, 303.15), cb if fast else generic(cb), online, rec],
            3000, 1.0, progress=False)
    return path.read_bytes(), online.n_R


def test_fast_loop_writes_the_per_step_loops_file(tmp_path):
    fast, nR_fast = cstr_loop(tmp_path / "fast.csv", True)
    slow, nR_slow = cstr_loop(tmp_path / "slow.csv", False)
    assert fast == slow and fast.count(b"\n") == 3001          # byte for byte, header + 3000 rows
    # the identifier's two modes differ by rounding only (1e-11 here: R of this record is less
    # well conditioned than tests/test_identifier.py's, checked there to 1e-12)
    assert np.linalg.norm(nR_fast - nR_slow) < 1e-10 * np.linalg.norm(nR_slow)
