"""What a plant FMU logs reaches the user: quoted in the error of the call that failed (FMI 2
messages with printf arguments formatted), warnings shown and capped, refused start values named."""
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

from pyid import fmu_log
from pyid.fmu_log import FmuLog, FmuWarning
from pyid.plant import FMUPlant, PlantError, StepError

ROOT = Path(__file__).resolve().parents[1]
FAULTY = ROOT / "fmus" / "vendor" / "FaultyTank.fmu"
SPACE = ROOT / "fmus" / "vendor" / "StateSpace.fmu"


@pytest.mark.parametrize("mode,status,what", [(1, "Error", "the solver failed"),
                                              (2, "Discard", "the step was discarded")])
def test_the_fmus_own_words_are_in_the_step_error(mode, status, what):
    with FMUPlant(FAULTY, ["Q_set"], ["T_s"], start_values={"fail_time": 3.0, "fail_mode": mode}) as p:
        with pytest.raises(StepError) as ei:
            for _ in range(5):
                p.do_step(1.0)
        # the FMU's printf arguments (%d, %g) formatted: fmpy's proxy reached our logger
        assert str(ei.value).endswith(f"returned {status}; the FMU logged: [{status}] fail_mode {mode}: "
                                      f"{what} at t = 3 s (fail_time 3 s)")
        assert ei.value.step_index == 3
        assert p.log.quote() == ""                      # quoted once, not again in a later error


def test_a_start_value_the_fmu_refuses_is_named_with_the_fmus_reason():
    with pytest.raises(PlantError) as ei:
        FMUPlant(FAULTY, ["Q_set"], ["T_s"], start_values={"fail_mode": 7})
    assert str(ei.value) == (f"{FAULTY}: initialisation failed (start values): the FMU refused the start "
                             "value fail_mode = 7: fmi2SetReal failed with status 3 (error); the FMU "
                             "logged: [Error] fail_mode must be within 0..5, got 7")


def test_fmi3_a_structural_parameter_the_fmu_refuses():
    with pytest.raises(PlantError) as ei:
        FMUPlant(SPACE, ["u[1]"], ["y[1]"], start_values={"m": 6})
    msg = str(ei.value)
    assert "(configuration mode (structural parameters)): the FMU refused the start value m = 6: " \
           "fmi3SetUInt64 failed" in msg
    assert msg.endswith("; the FMU logged: [Error] structural parameter (value reference 1) = 6 exceeds "
                        "its maximum 5")


def test_warnings_are_shown_as_they_come_and_capped():
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        with FMUPlant(FAULTY, ["Q_set"], ["T_s"], start_values={"fail_time": 0.0, "fail_mode": 5}) as p:
            for _ in range(12):
                p.do_step(1.0)
            y = p.get_outputs()[0]
            kept = list(p.log.messages)
    shown = [str(w.message) for w in got if issubclass(w.category, FmuWarning)]
    assert len(shown) == fmu_log.SHOWN
    assert shown[0] == "FaultyTank.fmu (plant) logged a warning: fail_mode 5: a warning at t = 0 s (fail_time 0 s)"
    assert shown[-1].endswith("; further warnings of this instance are not shown")
    assert len(kept) == 12 and all(s == 1 for _, s, _, _ in kept)      # all kept, only 5 shown
    assert np.isfinite(y)                                               # the run itself goes on


def test_a_handled_failure_is_not_quoted_later():
    log = FmuLog("x.fmu", "plant")
    log.record(3, "cat", "reset is not supported")
    log.forget()
    log.record(2, "cat", "step discarded")
    assert log.quote() == "; the FMU logged: [Discard] step discarded"


def test_only_the_last_messages_are_quoted_and_long_ones_are_cut():
    log = FmuLog("x.fmu", "plant")
    log.record(0, "cat", "an OK message is never quoted")
    for i in range(5):
        log.record(3, "cat", f"error {i}")
    log.record(3, "cat", "x" * 1000)
    q = log.quote()
    assert q.startswith("; the FMU logged (3 earlier not shown): [Error] error 3 | [Error] error 4 | [Error] x")
    assert q.endswith("…") and len(q) < 400
    assert "OK message" not in q


def test_a_broken_message_never_raises_inside_the_fmus_call():
    log = FmuLog("x.fmu", "plant")
    log.record("not a status", None, object())          # swallowed: it runs inside C
    log.record(3, b"cat", b"\xff bytes that are not utf-8")
    assert "bytes that are not utf-8" in log.quote()


def test_instances_made_elsewhere_with_fmpys_defaults_still_print(tmp_path):
    # our logger serves every FMI 2 instance of the process (fmpy's proxy keeps one); one made
    # with fmpy's default callbacks prints as fmpy does
    code = f"""
import fmpy
from fmpy.fmi2 import FMU2Slave
from pyid.plant import FMUPlant
FMUPlant({str(FAULTY)!r}, ["Q_set"], ["T_s"]).close()        # installs our logger
md = fmpy.read_model_description({str(FAULTY)!r})
d = fmpy.extract({str(FAULTY)!r})
s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier)
s.instantiate()
try:
    s.setReal([10], [9.0])
except Exception as exc:
    print("raised", exc)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                         cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "[ERROR] fail_mode must be within 0..5, got 9" in out.stdout


def test_the_command_line_gives_the_fmus_reason_in_one_line(tmp_path):
    d = yaml.safe_load((ROOT / "scenarios" / "heated_tank.yaml").read_text())
    d["plant"]["fmu"] = str(FAULTY)
    d["plant"]["start_values"] = {"fail_time": 500.0, "fail_mode": 1}
    d["operating_point"].update(u=0.836, allow_unreachable_setpoint=True)   # no preflight simulation
    sc = tmp_path / "faulty.yaml"
    sc.write_text(yaml.safe_dump(d))
    out = subprocess.run([sys.executable, "-m", "pyid", "run", str(sc), "--out", str(tmp_path / "o")],
                         capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert out.returncode == 2, out.stderr
    lines = [x for x in out.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), out.stderr
    assert "returned Error; the FMU logged: [Error] fail_mode 1: the solver failed at t = 500 s" in lines[0]
    assert "[ERROR]" not in out.stdout                 # not printed a second time by fmpy
    status = (tmp_path / "o" / "status.txt").read_text()
    assert "the FMU logged: [Error] fail_mode 1" in status


def test_an_explained_error_keeps_one_punctuation():
    log = FmuLog("x.fmu", "plant")
    assert log.explain("fmi2SetReal failed with status 3 (error).") == "fmi2SetReal failed with status 3 (error)."
    log.record(3, "cat", "Variable x can only be set in event mode.")
    assert log.explain("fmi2SetReal failed with status 3 (error).") == (
        "fmi2SetReal failed with status 3 (error); the FMU logged: [Error] Variable x can only be set "
        "in event mode.")


def test_a_warnings_filter_error_stops_at_the_step_that_logged_it():
    """The warning is issued inside the FMU's call, where an exception would be lost: an
    'error' filter made the warnings vanish without a trace (a probe's find). The adapter raises
    it right after that call, in the step and the hot path alike."""
    for hot in (False, True):
        with warnings.catch_warnings():
            warnings.simplefilter("error", FmuWarning)
            with FMUPlant(FAULTY, ["Q_set"], ["T_s"], start_values={"fail_time": 2.5, "fail_mode": 5}) as p:
                step = p.hot_path(1.0)[1] if hot else (lambda u: p.do_step(1.0))
                with pytest.raises(FmuWarning, match=r"logged a warning: fail_mode 5: a warning at t = 2 s"):
                    for _ in range(5):
                        step(0.836)
                assert p.step_index == 2            # raised in the step from t = 2 s, not later


def test_a_run_stops_on_an_fmu_warning_made_an_error(tmp_path):
    """Through run_experiment: the warning-made-error stops the record at its step, as a RunError
    naming the FMU's words, and status.txt says so."""
    from pyid.cosim import RunError
    from pyid.experiment import run_experiment
    from pyid.scenario import load_scenario
    d = yaml.safe_load((ROOT / "scenarios" / "heated_tank.yaml").read_text())
    d["plant"]["fmu"] = str(FAULTY)
    d["plant"]["start_values"] = {"fail_time": 500.0, "fail_mode": 5}
    d["operating_point"].update(u=0.836, allow_unreachable_setpoint=True)
    (tmp_path / "w.yaml").write_text(yaml.safe_dump(d))
    with warnings.catch_warnings():
        warnings.simplefilter("error", FmuWarning)
        # the preflight's steady-state simulation reaches t = 500 s first
        with pytest.raises(FmuWarning, match=r"FaultyTank.fmu \(steady_state\) logged a warning: fail_mode 5: "
                                             r"a warning at t = 500 s"):
            run_experiment(load_scenario(tmp_path / "w.yaml"), tmp_path / "o", progress=False)
        d["plant"]["start_values"]["fail_time"] = 3500.0            # beyond it: in the record
        (tmp_path / "w.yaml").write_text(yaml.safe_dump(d))
        with pytest.raises(RunError, match=r"stopped at step 3500 \(t = 3500 s\): FaultyTank.fmu \(plant\) "
                                           r"logged a warning: fail_mode 5: a warning at t = 3500 s"):
            run_experiment(load_scenario(tmp_path / "w.yaml"), tmp_path / "o", progress=False)
    assert "logged a warning: fail_mode 5" in (tmp_path / "o" / "status.txt").read_text()


def test_the_command_line_turns_a_warning_made_an_error_into_one_line(tmp_path):
    d = yaml.safe_load((ROOT / "scenarios" / "heated_tank.yaml").read_text())
    d["plant"]["fmu"] = str(FAULTY)
    d["plant"]["start_values"] = {"fail_time": 3500.0, "fail_mode": 5}
    d["operating_point"].update(u=0.836, allow_unreachable_setpoint=True)
    (tmp_path / "w.yaml").write_text(yaml.safe_dump(d))
    out = subprocess.run([sys.executable, "-W", "error::UserWarning", "-m", "pyid", "run",
                          str(tmp_path / "w.yaml"), "--out", str(tmp_path / "o")],
                         capture_output=True, text=True, timeout=300, cwd=ROOT)
    lines = [x for x in out.stderr.splitlines() if x.strip()]
    assert out.returncode == 2 and len(lines) == 1, out.stderr
    assert "logged a warning: fail_mode 5: a warning at t = 3500 s" in lines[0] and "Traceback" not in out.stderr
