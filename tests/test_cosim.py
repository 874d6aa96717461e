"""The master: block order, wiring checks, a user block added without touching the master."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pyid.controller import discretise
from pyid.cosim import ControllerBlock, Recorder, ReferenceBlock, RunError, run
from pyid.design import lq_design
from pyid.model_loop import plant_ss, simulate_loop

ROOT = Path(__file__).resolve().parents[1]


class LinearPlant:
    """A user block: a discrete linear plant (no feed-through, reads u in update)."""
    feedthrough = False
    inputs = ("u_in",)
    outputs = ("y_meas",)

    def __init__(self, a, b):
        self.Phi, self.Gam, self.C, _ = plant_ss(a, b, 1.0)
        self.x = np.zeros(self.Phi.shape[0])

    def output(self, k, t, s):
        s["y_meas"] = float(self.C @ self.x)

    def update(self, k, t, s):
        self.x = self.Phi @ self.x + self.Gam * s["u_in"]


class InputDisturbance:
    """A user block between controller and plant: a load step on u at t = 1500 s."""
    inputs = ("u_dev",)
    outputs = ("u_in",)

    def output(self, k, t, s):
        s["u_in"] = s["u_dev"] + (0.2 if t >= 1500 else 0.0)

    def update(self, k, t, s):
        pass


CTRL = lq_design([1, 1 / 300], [-2 / 300], 1.0, 200.0, -0.01)


def test_master_equals_reference_loop_and_accepts_user_blocks():
    a, b = [1, 1 / 300], [-2 / 300]
    ref = ReferenceBlock([(0.0, 0.0), (100.0, 3.0)], 0.0)
    rec = Recorder(["r", "y_meas", "u_dev", "u_in"])
    run([ref, LinearPlant(a, b), ControllerBlock(discretise(CTRL, 1.0), 0.0), InputDisturbance(), rec],
        4000, 1.0, progress=False)
    df = rec.frame()
    # before the disturbance, the master's loop is the model loop, sample by sample
    ml = simulate_loop(a, b, discretise(CTRL, 1.0), df["r"].to_numpy(), 1.0)
    assert np.allclose(df["y_meas"][:1500], ml.y[:1500], atol=1e-12)
    # after it, the integral action removes the load: u_dev moves by -0.2
    assert df["u_dev"].iloc[-1] - df["u_dev"].iloc[1499] == pytest.approx(-0.2, abs=0.005)


def test_record_columns_are_the_frames_and_read_only():
    ref = ReferenceBlock([(0.0, 0.0), (5.0, 3.0)], 0.0)
    rec = Recorder(["r", "y_meas", "u_dev"])
    run([ref, LinearPlant([1, 1 / 300], [-2 / 300]), ControllerBlock(discretise(CTRL, 1.0), 0.0),
         InputDisturbance(), rec], 50, 1.0, progress=False)
    record, df = rec.record(), rec.frame()
    assert len(record) == 50 and record.columns == list(df.columns)
    for c in df.columns:
        assert np.array_equal(record[c], df[c].to_numpy(dtype=float)), c
    col = record["y_meas"]
    with pytest.raises(ValueError):
        col[0] = 1.0                            # one array shared by every reader
    with pytest.raises(ValueError):
        col.flags.writeable = True              # nor can a reader make its view writeable
    with pytest.raises(KeyError, match="no column 'y' .*columns: k, t, r, y_meas, u_dev"):
        record["y"]
    with pytest.raises(TypeError, match="one at a time by name"):
        record[["t", "r"]]
    assert "y_meas" in record and "y" not in record and list(record) == list(df.columns)
    assert record.keys() == list(df.keys()) and len(record) == len(df)
    import pickle
    again = pickle.loads(pickle.dumps(record))  # read before pickling: the array is not pickled
    assert np.array_equal(again["y_meas"], col) and not again["y_meas"].flags.writeable
    assert len(pickle.dumps(record)) < 1.2 * len(pickle.dumps(record.rows))   # rows only


def test_wiring_errors_name_the_block_and_signal():
    with pytest.raises(ValueError, match=r"block ControllerBlock needs signals \['y_meas'\] that no earlier block"):
        run([ReferenceBlock([(0.0, 0.0)], 0.0), ControllerBlock(discretise(CTRL, 1.0), 0.0)], 10, 1.0)


def test_block_failure_reports_step_and_flushes(tmp_path):
    class Boom:
        inputs, outputs = (), ("r",)

        def output(self, k, t, s):
            if k == 42:
                raise FloatingPointError("sensor died")
            s["r"] = 1.0

        def update(self, k, t, s):
            pass
    rec = Recorder(["r"], tmp_path / "rec.csv", flush_every=1000)
    with pytest.raises(RunError, match=r"stopped at step 42 \(t = 42 s\): sensor died"):
        run([Boom(), rec], 100, 1.0, progress=False)
    assert len((tmp_path / "rec.csv").read_text().splitlines()) == 1 + 42


def test_block_without_update_is_a_wiring_error():
    from pyid.errors import WiringError

    class NoUpdate:
        inputs, outputs = (), ("u",)

        def output(self, k, t, s):
            s["u"] = 1.0
    with pytest.raises(WiringError, match=r"block NoUpdate does not follow the Block interface.*missing: update"):
        run([NoUpdate()], 3, 1.0, progress=False)


def test_nan_input_names_the_input():
    from pyid.plant import FMUPlant, Signal, StepError
    with FMUPlant(ROOT / "fmus" / "CSTR.fmu", [Signal("q_CH_cmd", 1e-6)], ["T"]) as p:
        with pytest.raises(StepError, match=r"input 'q_CH_cmd' is nan \(not set\) at t = 0 s"):
            p.set_inputs([float("nan")])


def _record(path, writer, values, flush_every=100):
    rec = Recorder(["a", "b"], path, flush_every=flush_every, writer=writer)
    for k, v in enumerate(values):
        rec.output(k, 0.1 * k, v)
    rec.close()
    return rec


def test_writer_process_writes_the_inline_file_byte_for_byte(tmp_path):
    """The writer child (pyid.rowwriter) and the in-process writer write the same bytes, for
    numbers (its fast path) and for anything else (csv.writer); the file is complete on close."""
    rng = np.random.default_rng(1)
    numbers = [{"a": float(rng.normal()) * 10.0 ** int(rng.integers(-30, 30)), "b": k} for k in range(1000)]
    mixed = [{"a": "x,y" if k % 7 == 0 else 1.5, "b": np.float64(k / 3)} for k in range(1000)]
    for name, values in (("numbers", numbers), ("mixed", mixed)):
        _record(tmp_path / f"{name}_p.csv", "process", values)
        _record(tmp_path / f"{name}_i.csv", "inline", values)
        assert (tmp_path / f"{name}_p.csv").read_bytes() == (tmp_path / f"{name}_i.csv").read_bytes()
    assert len((tmp_path / "numbers_p.csv").read_text().splitlines()) == 1001


def test_a_writer_process_that_dies_leaves_a_complete_file(tmp_path):
    from pyid import rowwriter
    rec = Recorder(["a", "b"], tmp_path / "r.csv", flush_every=10)
    for k in range(50):
        rec.output(k, float(k), {"a": 1.0 * k, "b": 2.0})
    w = rowwriter.writer()
    w.proc.kill()
    w.proc.wait()
    for k in range(50, 100):
        rec.output(k, float(k), {"a": 1.0 * k, "b": 2.0})
    rec.close()
    df = pd.read_csv(tmp_path / "r.csv")
    assert df["k"].tolist() == list(range(100)) and df["a"].tolist() == [1.0 * k for k in range(100)]
    assert rowwriter.writer() is not w                    # a fresh child for the next recorder


def test_a_block_made_for_another_sampling_period_is_a_wiring_error():
    """PlantBlock(plant, 1.0) in run(..., Ts=2.0): the FMU stepped 1 s while the record's t went
    by 2 s, silently (identified time constants off by the ratio)."""
    from pyid.cosim import PlantBlock
    from pyid.errors import WiringError
    from pyid.plant import FMUPlant, Signal
    plant = FMUPlant(str(Path(__file__).resolve().parents[1] / "fmus" / "CSTR.fmu"),
                     [Signal("q_CH_cmd", scale=1e-6)], ["T"])
    try:
        class Valve:
            inputs, outputs = (), ("u",)

            def output(self, k, t, s):
                s["u"] = 1.6

            def update(self, k, t, s):
                pass
        with pytest.raises(WiringError, match=r"PlantBlock was made for Ts = 1 s, the loop runs with Ts = 2 s"):
            run([PlantBlock(plant, 1.0), Valve(), Recorder(["u", "y"])], 5, 2.0, progress=False)
        assert plant.time == 0.0                             # refused before any step
        ref = ReferenceBlock([(0.0, 0.0)], 0.0)
        with pytest.raises(WiringError, match=r"ControllerBlock was made for Ts = 1 s, .* Ts = 0\.5 s"):
            run([ref, type("Y", (), {"inputs": (), "outputs": ("y_meas",), "output": lambda self, k, t, s: s.update(y_meas=0.0),
                                     "update": lambda self, k, t, s: None})(),
                 ControllerBlock(discretise(CTRL, 1.0), 0.0)], 5, 0.5, progress=False)
        last = run([PlantBlock(plant, 1.0), Valve(), Recorder(["u", "y"])], 5, 1.0, progress=False)
        assert plant.time == 5.0 and last["t"] == 4.0
    finally:
        plant.close()


def test_a_reference_step_happens_at_its_sample_whatever_the_rounding_of_k_ts():
    """Ts = 0.3333333333 s, a step at 70 s: sample 210 (t = 69.99999999 s), as the scenario
    accepts it; an absolute 1e-9 s put it at 211 (a probe's finding, examples/pi_in_the_loop)."""
    for Ts, t_step, k_step in ((0.3333333333, 70.0, 210), (0.1, 50.0, 500), (0.7, 70.0, 100), (1.0, 50.0, 50)):
        ref = ReferenceBlock([(0.0, 303.15), (t_step, 306.15)], 303.15)
        s, rs = {}, []
        for k in range(k_step + 3):
            ref.output(k, k * Ts, s)
            rs.append(s["r"])
        assert rs.index(3.0 if rs[-1] == 3.0 else rs[-1]) == k_step and rs[k_step - 1] == 0.0, (Ts, t_step)
        assert [ref.value(k * Ts) for k in range(k_step + 3)] == rs
