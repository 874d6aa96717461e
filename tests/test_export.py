"""The exported controller (pyid export): FMU-only loops against recorded pyid runs (FMI 2 and
FMI 3, with the valve saturating), the default export is the controller the campaign applies
next, step response against controller.json, validation, reproducible bytes, errors, CLI.

The FMU-only loop below deliberately uses fmpy alone: no pyid.cosim, no pyid.controller, no
pyid.plant. It is the example of README "Using the exported controller in another FMI tool"."""
import hashlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import scipy.signal
import yaml

import fmpy
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

ROOT = Path(__file__).resolve().parents[1]
FMUS = {"2": ROOT / "fmus" / "CSTR.fmu", "3": ROOT / "fmus" / "CSTR_fmi3.fmu"}
CTRL = {"2": "Controller.fmu", "3": "Controller_fmi3.fmu"}
U_LOW = 0.9      # a tight valve range: the 3 K step needs ~0.67 cm3/s, so u sits at 0.9 for a while


# -- the FMU-only loop (fmpy only) ----------------------------------------------------------------
class Slave:
    """An fmpy Co-Simulation instance addressed by variable names."""

    def __init__(self, path, tmp, name, tolerance=None, inputs=None):
        md = read_model_description(str(path))
        self.fmi3 = md.fmiVersion.startswith("3")
        unzip = fmpy.extract(str(path), str(Path(tmp) / name))
        cls = fmpy.fmi3.FMU3Slave if self.fmi3 else fmpy.fmi2.FMU2Slave
        self.fmu = cls(guid=md.instantiationToken if self.fmi3 else md.guid, unzipDirectory=unzip,
                       modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.md = md
        self.fmu.instantiate()
        if self.fmi3:
            self.fmu.enterInitializationMode(tolerance=tolerance, startTime=0.0)
        else:
            self.fmu.setupExperiment(tolerance=tolerance, startTime=0.0)
            self.fmu.enterInitializationMode()
        if inputs:                     # the plant's input at the operating point, before it initialises
            self.set(**inputs)
        self.fmu.exitInitializationMode()

    def get(self, name):
        vr = [self.vr[name]]
        return (self.fmu.getFloat64(vr) if self.fmi3 else self.fmu.getReal(vr))[0]

    def set(self, **values):
        vr, val = [self.vr[n] for n in values], [float(v) for v in values.values()]
        (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)(vr, val)

    def step(self, t, h):
        self.fmu.doStep(t, h)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def fmu_only_loop(plant_fmu, controller_fmu, r, noise, Ts, tolerance, tmp):
    """Plant and controller FMUs in a plain loop: y_k from the plant, u_k from the controller,
    then r_k and the noisy measurement to the controller, u_k to the plant, both doStep(Ts).
    The plant's variables and units from controller.json's plant_signals alone (fmu value =
    scale * controller value + offset)."""
    exp = json.loads((Path(controller_fmu).parent / "controller.json").read_text())
    sy, su = exp["plant_signals"]["y"], exp["plant_signals"]["u"]

    def plant_u(u):
        return {su["fmu_variable"]: su["scale"] * u + su["offset"]}
    plant = Slave(plant_fmu, tmp, "plant", tolerance, inputs=plant_u(exp["operating_point"]["u_op"]))
    ctrl = Slave(controller_fmu, tmp, "controller")
    ys, us = [], []
    for k in range(len(r)):
        t = k * Ts
        y, u = (plant.get(sy["fmu_variable"]) - sy["offset"]) / sy["scale"], ctrl.get("u")
        ys.append(y)
        us.append(u)
        ctrl.set(r=r[k], y=y + noise[k])
        plant.set(**plant_u(u))
        plant.step(t, Ts)
        ctrl.step(t, Ts)
    plant.close()
    ctrl.close()
    return np.array(ys), np.array(us)


# -- recorded pyid runs ---------------------------------------------------------------------------
def _scenario(tmp, name, fmi, estimations, export=False, nominal=None):
    sc = yaml.safe_load((ROOT / "scenarios" / "short.yaml").read_text())
    if nominal:    # the FMI 3 run reuses the FMI 2 run's nominal model and u_op: the same C_1
        sc["nominal"] = {"polynomials": {"num": nominal["b"], "den": nominal["a"]}}
        sc["operating_point"]["u"] = nominal["u_op"]
    sc["name"] = name
    sc["plant"]["fmu"] = str(FMUS[fmi])
    sc["plant"]["input"]["range"] = [U_LOW, 2.33]
    # 306.15 K needs ~0.67 cm3/s in steady state, below U_LOW: the valve stays saturated, on purpose
    sc["operating_point"]["allow_unreachable_setpoint"] = True
    sc["estimations"] = estimations
    sc["identification"] = {"iterations": 3, "standard_order": 0}
    sc["output"] = {"figures": False, "export": export}
    path = Path(tmp) / f"{name}.yaml"
    path.write_text(yaml.safe_dump(sc))
    return path


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """run2: FMI 2 plant, 2 estimations; run1: the same scenario with 1 estimation and
    output.export (its default export is C_2); run3: FMI 3 plant, 1 estimation (same C_1)."""
    from pyid.experiment import run_experiment
    from pyid.export import export
    from pyid.scenario import load_scenario
    tmp = tmp_path_factory.mktemp("export")
    out = {}
    nominal = None
    for key, fmi, n, exp in (("run2", "2", 2, False), ("run1", "2", 1, True), ("run3", "3", 1, False)):
        sc = load_scenario(_scenario(tmp, key, fmi, n, exp, nominal if fmi == "3" else None))
        out[key] = (sc, tmp / key)
        run_experiment(sc, tmp / key, progress=False)
        if key == "run2":
            rec = json.loads((tmp / key / "controllers.json").read_text())
            nominal = {**rec["estimations"][0]["design_model"], "u_op": rec["u_op"]}
    export(out["run2"][1], 1)
    shutil.copytree(out["run2"][1] / "controller", tmp / "run2_est1")
    out["exports"] = {"run2_est1": tmp / "run2_est1", "run1_next": out["run1"][1] / "controller"}
    # run3 started from run2's nominal model and operating point: its C_1 is run2's, bit for bit
    c1 = [json.loads((out[k][1] / "controllers.json").read_text())["estimations"][0]["controller"]
          for k in ("run2", "run3")]
    assert c1[0] == c1[1]
    return out


def _record(sc, out_dir, i):
    df = pd.read_csv(out_dir / f"estimation_{i}" / "plant_loop.csv")
    y_op = sc.operating_point.y
    t = df["t"].to_numpy()
    r = np.full(len(t), sc.setpoint[0].value)
    for s in sc.setpoint:                       # the set point, from the scenario's steps
        r[t >= s.time] = s.value
    assert np.max(np.abs(r - y_op - df["r"].to_numpy())) < 1e-12
    # the measurement-noise sequence of estimation i (seed + 1000 (i - 1)), as recorded
    noise = np.random.default_rng(sc.noise.seed + 1000 * (i - 1)).normal(0.0, sc.noise.sigma, len(t))
    assert np.max(np.abs(df["y_meas"] - df["y_dev"] - noise)) < 1e-12
    return df, r, noise


@pytest.mark.parametrize("case", [("2", "run2", 1, "run2_est1"), ("3", "run3", 1, "run2_est1"),
                                  ("2", "run2", 2, "run1_next"), ("3", "run2", 2, "run1_next")],
                         ids=["fmi2-saturating", "fmi3-saturating", "fmi2-next-controller",
                              "fmi3-controller-on-fmi2-plant"])
def test_fmu_only_loop_reproduces_pyid_run(runs, tmp_path, case):
    fmi, run, i, exported = case
    sc, out_dir = runs[run]
    df, r, noise = _record(sc, out_dir, i)
    plant = sc.fmu_path
    y, u = fmu_only_loop(plant, runs["exports"][exported] / CTRL[fmi], r, noise, sc.sampling_time,
                         sc.plant.tolerance, tmp_path)
    dy = np.max(np.abs(y - df["y"].to_numpy()))
    du = np.max(np.abs(u - df["u"].to_numpy()))
    print(f"{case}: max |dy| {dy:.3g} K, max |du| {du:.3g} cm3/s")
    assert dy <= 1e-9 and du <= 1e-9, f"FMU-only loop differs from pyid: y {dy:.3g} K, u {du:.3g} cm3/s"
    assert np.ptp(u) > 0.2                       # the controller acts
    if i == 1:                                    # the valve saturates in this record
        at_limit = np.abs(u - U_LOW) < 1e-12
        assert at_limit.sum() >= 20 and np.array_equal(np.abs(df["u"].to_numpy() - U_LOW) < 1e-12, at_limit)
        assert np.all(u >= U_LOW - 1e-12)


def test_default_export_is_the_next_controller(runs):
    """run1 (1 estimation, output.export) exported C_2 at its end; run2 ran C_2 in estimation 2."""
    rec2 = json.loads((runs["run2"][1] / "controllers.json").read_text())
    c2 = rec2["estimations"][1]["controller"]
    exp = json.loads((runs["exports"]["run1_next"] / "controller.json").read_text())
    assert exp["estimation"] == 2 and "next" in exp["role"]
    for key in ("q", "p", "m1", "m2", "mu", "phi", "observer"):
        assert exp["continuous"][key] == c2[key], key          # bit for bit
    # the set point is out of reach (the valve saturates): no design settles on the validation
    # model, and C_1 never settled either, so C_2 is the new design from the identified model
    assert exp["provenance"]["designed_from"] == "the model identified in estimation 1"
    assert c2 != rec2["estimations"][0]["controller"]
    assert not (runs["run3"][1] / "controller").exists()        # output.export is off by default


def test_controller_json_is_consistent(runs):
    exp = json.loads((runs["exports"]["run2_est1"] / "controller.json").read_text())
    c = exp["continuous"]
    num, den, _ = scipy.signal.cont2discrete((c["q"], c["p"]), exp["Ts"], method="zoh")
    num, den = np.ravel(num) / den[0], np.ravel(den) / den[0]
    assert exp["discrete"]["den"] == list(den)
    assert exp["discrete"]["num"][1:] == list(num[1:]) and exp["discrete"]["num"][0] == 0.0
    assert abs(num[0]) < 1e-12 * np.max(np.abs(num))
    m2_z = np.exp(np.roots(c["m2"]) * exp["Ts"])
    assert np.allclose(np.sort_complex(np.roots(exp["anti_windup"]["A"])), np.sort_complex(m2_z), atol=1e-12)
    assert exp["limits"]["u_min"] == U_LOW and exp["operating_point"]["y_op"] == 303.15
    assert exp["units"] == {"r": "K", "y": "K", "u": "cm3/s", "time": "s"}
    prov = exp["provenance"]
    assert prov["scenario"]["name"] == "run2" and prov["estimation"] == 1
    assert prov["designed_from"] == "the nominal model" and "pyid" in prov["run_versions"]


def _open_loop(path, tmp, e, steps, limits=None):
    c = Slave(path, tmp, "ctrl")
    u_op = c.get("u_op")
    if limits:
        c.set(u_min=limits[0], u_max=limits[1])
    out = []
    for k in range(steps):
        out.append(c.get("u") - u_op)
        c.set(r=303.15 + e[k], y=303.15)
        c.step(k * 1.0, 1.0)
    c.close()
    return np.array(out)


@pytest.mark.parametrize("fmi", ["2", "3"])
def test_step_response_equals_transfer_function(runs, tmp_path, fmi):
    d = runs["exports"]["run2_est1"]
    exp = json.loads((d / "controller.json").read_text())
    num, den = exp["discrete"]["num"], exp["discrete"]["den"]
    steps = 400
    e = np.ones(steps)
    u = _open_loop(d / CTRL[fmi], tmp_path, e, steps, limits=(-1e6, 1e6))   # tunable limits
    ref = scipy.signal.lfilter(num, den, e)
    assert np.max(np.abs(u - ref)) < 1e-12
    assert u[0] == 0.0 and np.ptp(u) > 0.05
    # with a tight valve: the anti-windup form A u = N e + (A - P) sat(u), written directly
    A, P = exp["anti_windup"]["A"], den
    lo, hi = -0.05, 0.05
    e = np.where(np.arange(steps) < 200, 1.0, -1.0)
    us, vs = np.zeros(steps), np.zeros(steps)
    n = len(A) - 1
    for k in range(steps):
        us[k] = sum(-A[j] * us[k - j] + num[j] * e[k - j] + (A[j] - P[j]) * vs[k - j]
                    for j in range(1, n + 1) if k - j >= 0)
        vs[k] = min(max(us[k], lo), hi)
    u_op = exp["operating_point"]["u_op"]
    u = _open_loop(d / CTRL[fmi], tmp_path, e, steps, limits=(u_op + lo, u_op + hi))
    assert np.max(np.abs(u - vs)) < 1e-12
    assert np.sum(np.abs(vs) == 0.05) > 50


@pytest.mark.parametrize("fmi", ["2", "3"])
def test_controller_fmu_is_valid_and_declares_its_interface(runs, tmp_path, fmi):
    path = runs["exports"]["run2_est1"] / CTRL[fmi]
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.coSimulation.canHandleVariableCommunicationStepSize is False
    assert float(md.defaultExperiment.stepSize) == 1.0
    if fmi == "3":
        assert float(md.coSimulation.fixedInternalStepSize) == 1.0
    v = {x.name: x for x in md.modelVariables}
    assert [n for n in v if v[n].causality == "input"] == ["r", "y"]
    assert [n for n in v if v[n].causality == "output"] == ["u"]
    assert {n: v[n].variability for n in ("u_min", "u_max", "u_op")} == \
        {"u_min": "tunable", "u_max": "tunable", "u_op": "fixed"}
    assert v["r"].unit == "K" and v["u"].unit == "cm3/s"
    c = Slave(path, tmp_path, "c")
    exp = json.loads((path.parent / "controller.json").read_text())
    assert c.get("u") == exp["operating_point"]["u_op"]          # starts at the operating point
    with pytest.raises(FMICallException):                       # Ts is the only step
        c.step(0.0, 0.5)
    with pytest.raises(FMICallException):                       # u is an output
        c.set(u=1.0)
    with pytest.raises(FMICallException):                       # u_op is fixed after init
        c.set(u_op=1.0)
    with pytest.raises(FMICallException):
        c.set(y=float("nan"))
    c.set(u_min=2.0, u_max=1.0)
    with pytest.raises(FMICallException):
        c.step(0.0, 1.0)


def test_rebuild_reproduces_the_manifest(runs):
    d = runs["run2"][1]
    man = json.loads((d / "controller" / "MANIFEST.json").read_text())
    assert man["estimation"] == 1 and set(man["files"]) == {
        "Controller.fmu", "Controller_fmi3.fmu", "Controller.mo", "controller.json"}
    for name, entry in man["files"].items():
        assert hashlib.sha256((d / "controller" / name).read_bytes()).hexdigest() == entry["sha256"]
    # a rebuild in a temporary folder (pyid.export.rebuild_problems) gives the same bytes
    res = subprocess.run([sys.executable, "-m", "pyid", "export", str(d), "--verify"],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "rebuild reproduces the manifest" in res.stdout


def test_rebuild_check_finds_a_changed_file(runs, tmp_path):
    from pyid.export import rebuild_problems
    d = tmp_path / "run"
    shutil.copytree(runs["run2"][1], d)
    mo = d / "controller" / "Controller.mo"
    text = mo.read_text()
    assert '= 2.33 "Valve upper limit' in text
    mo.write_text(text.replace('= 2.33 "Valve upper limit', '= 2.34 "Valve upper limit'))
    problems = rebuild_problems(d)
    assert len(problems) == 1 and "Controller.mo: sha256 on disk" in problems[0]


def test_modelica_names_match_the_json(runs):
    from pyid.export import INTERFACE
    d = runs["exports"]["run2_est1"]
    mo = (d / "Controller.mo").read_text()
    exp = json.loads((d / "controller.json").read_text())
    assert exp["interface"] == INTERFACE
    for name in INTERFACE["modelica_parameters"]:
        assert f"parameter Real {name}" in mo, name
    assert "input Real r(" in mo and "input Real y(" in mo and "output Real u(" in mo
    assert "when sample(0, Ts) then" in mo
    nums = ", ".join(repr(x) for x in exp["discrete"]["num"])
    assert f"parameter Real N[3] = {{{nums}}}" in mo


def test_export_errors(runs, tmp_path):
    from pyid.errors import ExportError, PyidError
    from pyid.export import export
    assert issubclass(ExportError, PyidError)
    with pytest.raises(ExportError, match="results folder not found"):
        export(tmp_path / "nope")
    with pytest.raises(ExportError, match="controllers.json not found"):
        export(tmp_path)
    with pytest.raises(ExportError, match=r"--estimation 4: the record has estimations 1\.\.2"):
        export(runs["run2"][1], 4)
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "controllers.json").write_text('{"format": "something else"}')
    with pytest.raises(ExportError, match="key 'format'"):
        export(bad)
    rec = json.loads((runs["run2"][1] / "controllers.json").read_text())
    del rec["estimations"][1]["controller"]["q"]
    (bad / "controllers.json").write_text(json.dumps(rec))
    with pytest.raises(ExportError, match=r"estimations\[1\]: key 'controller.q' is missing"):
        export(bad)
    del rec["step"]
    (bad / "controllers.json").write_text(json.dumps(rec))
    with pytest.raises(ExportError, match="key 'step' is missing"):
        export(bad)


def test_cli_export(tmp_path, capsys):
    from pyid.__main__ import main
    with pytest.raises(SystemExit) as exc:
        main(["export", "--help"])
    assert exc.value.code == 0 and "--estimation" in capsys.readouterr().out
    assert main(["export", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "results folder not found" in err


def test_controller_mo_flattens_with_rumoca(runs):
    """The check of make fmu-verify, on the exported files; skipped where the compiler is absent."""
    pytest.importorskip("rumoca")
    sys.path.insert(0, str(ROOT / "tools"))
    from fmu import check_controller_modelica, controller_step_problems
    for key in ("run2_est1", "run1_next"):
        d = runs["exports"][key]
        exported = json.loads((d / "controller.json").read_text())
        assert check_controller_modelica(d / "Controller.mo", exported) == []
        assert controller_step_problems(d / "Controller.mo", exported) == []
    bad = json.loads((runs["exports"]["run2_est1"] / "controller.json").read_text())
    bad["discrete"]["num"][1] *= 1 + 1e-9                     # the checks can fail
    assert check_controller_modelica(runs["exports"]["run2_est1"] / "Controller.mo", bad)
    assert controller_step_problems(runs["exports"]["run2_est1"] / "Controller.mo", bad)


def _synthetic_record(a, b, observer, **extra) -> dict:
    """A controllers.json written by hand, as run_experiment would (Ts = 2.5 s, one
    estimation designed from b/a with mu 1, phi 1e3); ``extra`` replaces or adds keys."""
    from pyid.design import lq_design
    from pyid.export import RECORD_FORMAT, _controller_dict
    ctrl = lq_design(a, b, 1.0, 1e3, observer)
    return {"format": RECORD_FORMAT, "scenario": {"name": "synthetic", "description": "", "file": None,
                                                   "sha256": None},
            "plant": {"fmu": None, "fmu_sha256": None, "input": "q", "output": "T"},
            "units": {"y": "degC", "u": "kW"}, "Ts": 2.5, "steps": 100, "y_op": 50.0, "u_op": 3.0,
            "range": [0.0, 10.0], "setpoint": [[0.0, 50.0], [10.0, 51.0]],
            "step": {"r0": 0.0, "r1": 1.0, "t_step": 10.0},
            "design": {"mu": 1.0, "phi": 1e3, "observer": observer, "rule": "fixed", "factor": 1.5,
                       "max_overshoot_pct": 0.5},
            "estimations": [{"index": 1, "controller": _controller_dict(ctrl), "design_model": {"a": a, "b": b},
                             "model": {"a": a, "b": b}, "predicted_overshoot_pct": 0.0,
                             "predicted_settling_s": 0.0}],
            "versions": {}, **extra}


def test_third_order_controller_at_another_sample_period(tmp_path):
    """A second-order model gives a third-order controller; Ts = 2.5 s. No plant run needed:
    the record is written by hand, as run_experiment would."""
    from pyid.export import RECORD, export
    a, b = [1.0, 0.05, 0.0006], [0.0, 0.002]
    rec = _synthetic_record(a, b, [-0.02, -0.03])
    (tmp_path / RECORD).write_text(json.dumps(rec))
    d = export(tmp_path, 1)
    exp = json.loads((d / "controller.json").read_text())
    num, den = exp["discrete"]["num"], exp["discrete"]["den"]
    assert len(den) == 4 and exp["Ts"] == 2.5
    assert "         -A[4]*pre(x[1]) + N[4]*(r - y) + (A[4] - P[4])*v};" in (d / "Controller.mo").read_text()
    e = np.ones(200)
    for fmi in ("2", "3"):
        assert validate_fmu(str(d / CTRL[fmi])) == []
        c = Slave(d / CTRL[fmi], tmp_path, f"c{fmi}")
        c.set(u_min=-1e6, u_max=1e6)
        u = []
        for k in range(len(e)):
            u.append(c.get("u") - 3.0)
            c.set(r=50.0 + e[k], y=50.0)
            c.step(k * 2.5, 2.5)
        c.close()
        # the anti-windup form (A and A - P, as pyid runs it) and lfilter's direct form round
        # differently; over 200 steps of a ramp to |u| ~ 3 that is ~1e-12: relative bound
        ref = scipy.signal.lfilter(num, den, e)
        assert np.max(np.abs(np.array(u) - ref)) < 1e-12 * np.max(np.abs(ref))
    # the next controller of this record is the same fixed-rule design from the same model
    export(tmp_path)
    nxt = json.loads((tmp_path / "controller" / "controller.json").read_text())
    assert nxt["estimation"] == 2 and nxt["continuous"]["q"] == exp["continuous"]["q"]


def test_unit_and_export_keys_are_validated(tmp_path):
    from pyid.scenario import ScenarioError, load_scenario
    d = yaml.safe_load((ROOT / "scenarios" / "short.yaml").read_text())
    d["plant"]["output"]["unit"] = 'K"; x'          # would break Controller.mo and the XML
    (tmp_path / "a.yaml").write_text(yaml.safe_dump(d))
    with pytest.raises(ScenarioError, match="plant.output.unit"):
        load_scenario(tmp_path / "a.yaml")
    d["plant"]["output"]["unit"] = "K"
    d["output"] = {"export": [1]}
    (tmp_path / "b.yaml").write_text(yaml.safe_dump(d))
    with pytest.raises(ScenarioError, match="output.export"):
        load_scenario(tmp_path / "b.yaml")


def _strict_load(path):
    """json.loads refusing NaN / Infinity, as JavaScript's JSON.parse and other strict parsers do."""
    def refuse(name):
        raise ValueError(f"{path}: non-standard JSON constant {name}")
    return json.loads(Path(path).read_text(), parse_constant=refuse)


def test_json_files_are_strict_json_and_keep_their_infinite_numbers(saturation_run, tmp_path):
    """The saturation run's first design predicts no settling (inf): controllers.json and the
    exported controller.json wrote it as Infinity, which strict parsers refuse (a probe's
    finding). Now the string "inf"; reading the record back gives the number again, and the
    export of estimation 1 works from it."""
    from pyid.export import export, load_record
    rec = _strict_load(saturation_run / "controllers.json")
    assert rec["estimations"][0]["predicted_settling_s"] == "inf"
    assert load_record(saturation_run)["estimations"][0]["predicted_settling_s"] == float("inf")
    run = tmp_path / "run"
    shutil.copytree(saturation_run, run)             # the session's run stays as it is
    c1 = _strict_load(export(run, estimation=1) / "controller.json")
    assert c1["provenance"]["predicted_settling_s"] == "inf", c1["provenance"]


def test_json_text_round_trip_of_non_finite_and_numpy_numbers(tmp_path):
    """pyid.results.json_text / json_numbers (used by controllers.json, controller.json, a
    sweep's variants/<i>.json, bench.json): strict JSON out, the same numbers back."""
    import math
    from pyid.results import json_numbers, json_text
    obj = {"a": np.float64("inf"), "b": [float("nan"), -np.inf, 1.5], "c": np.int64(3), "d": np.bool_(True),
           "s": "x", "n": None}
    p = tmp_path / "x.json"
    p.write_text(json_text(obj, indent=1))
    raw = _strict_load(p)
    assert raw == {"a": "inf", "b": ["nan", "-inf", 1.5], "c": 3, "d": True, "s": "x", "n": None}
    back = json_numbers(raw)
    assert back["a"] == math.inf and math.isnan(back["b"][0]) and back["b"][1:] == [-math.inf, 1.5]
    assert type(back["c"]) is int and back["d"] is True and back["s"] == "x" and back["n"] is None


def test_a_plant_in_other_units_is_driven_from_controller_json_alone(tmp_path):
    """The vendor reactor's FMU speaks degC and l/min, the controller K and cm3/s: the exported
    controller.json says how to connect them (plant_signals: variable, FMU unit, scale,
    offset), and a plain fmpy loop built from it alone reproduces the recorded run (a probe
    wired TR in degC straight into y, 273 K off, as nothing said otherwise)."""
    from pyid.experiment import run_experiment
    from pyid.export import export
    from pyid.scenario import load_scenario
    d = yaml.safe_load((ROOT / "scenarios" / "vendor_reactor.yaml").read_text())
    d["plant"]["fmu"] = str((ROOT / "scenarios" / d["plant"]["fmu"]).resolve())
    d.update(estimations=1, horizon=1500.0, identification={"iterations": 3, "standard_order": 0},
             output={"figures": False})
    p = tmp_path / "vendor.yaml"
    p.write_text(yaml.safe_dump(d))
    sc = load_scenario(p)
    out = tmp_path / "run"
    run_experiment(sc, out, progress=False)
    with pytest.warns(UserWarning, match="never settled"):    # a short record: asked for anyway
        ctrl = export(out, 1)
    sig = json.loads((ctrl / "controller.json").read_text())["plant_signals"]
    assert (sig["y"]["fmu_variable"], sig["y"]["scale"], sig["y"]["offset"]) == ("TR", 1.0, -273.15)
    assert (sig["u"]["fmu_variable"], sig["u"]["scale"], sig["u"]["offset"]) == ("Fc_set", 0.06, 0.0)
    cj = json.loads((ctrl / "controller.json").read_text())
    assert cj["units"] == {"r": "K", "y": "K", "u": "cm3/s", "time": "s"} and "units_note" not in cj
    df, r, noise = _record(sc, out, 1)
    y, u = fmu_only_loop(sc.fmu_path, ctrl / CTRL["2"], r, noise, sc.sampling_time, sc.plant.tolerance,
                         tmp_path)
    assert np.max(np.abs(y - df["y"].to_numpy())) <= 1e-9 and np.max(np.abs(u - df["u"].to_numpy())) <= 1e-9


def test_the_record_names_scenario_and_fmu_by_absolute_paths(tmp_path, monkeypatch):
    """controllers.json (and an export's provenance) named the FMU relative to the run's working
    directory (a probe's doubt): useless from anywhere else. Absolute now."""
    from pyid.experiment import run_experiment
    from pyid.scenario import load_scenario
    monkeypatch.chdir(ROOT)
    sc = load_scenario("scenarios/short.yaml").model_copy(update={"estimations": 1})
    run_experiment(sc, tmp_path / "o", progress=False)
    rec = json.loads((tmp_path / "o" / "controllers.json").read_text())
    assert rec["plant"]["fmu"] == str((ROOT / "fmus" / "CSTR.fmu").resolve())
    assert rec["scenario"]["file"] == str((ROOT / "scenarios" / "short.yaml").resolve())


def test_plant_signals_of_an_fmi3_array_element_name_the_array_and_index(tmp_path):
    """plant_signals said fmu_variable 'u[1]', which is not a name of the model description (a
    probe's finding): the array and the element's index are given too."""
    from pyid.experiment import run_experiment
    from pyid.export import export
    from pyid.scenario import load_scenario
    d = yaml.safe_load((ROOT / "scenarios" / "state_space.yaml").read_text())
    d["plant"]["fmu"] = str((ROOT / "scenarios" / d["plant"]["fmu"]).resolve())
    d.update(estimations=1, horizon=1000.0, output={"figures": False})
    p = tmp_path / "ss.yaml"
    p.write_text(yaml.safe_dump(d))
    run_experiment(load_scenario(p), tmp_path / "run", progress=False)
    with pytest.warns(UserWarning, match="never settled"):    # a short record: asked for anyway
        sig = json.loads((export(tmp_path / "run", 1) / "controller.json").read_text())["plant_signals"]
    md = read_model_description(str(d["plant"]["fmu"]))
    names = {v.name for v in md.modelVariables}
    for key, var in (("u", "u"), ("y", "y")):
        assert sig[key]["fmu_variable"] == f"{var}[1]" and sig[key]["fmu_array"] == var in names
        assert sig[key]["fmu_index"] == 1 and "whole array" in sig[key]["array_note"]


def test_an_undeclared_unit_of_a_scaled_signal_is_said_to_be_unknown(tmp_path):
    """A scenario that maps the FMU's variables by a scale or an offset and declares no unit:
    the user unit cannot be known (K - 273.15 is degC, but a scale says nothing of a name), so
    controllers.json, controller.json and the exported sources say so, name the key to set and
    how y and u relate to the FMU's variables, instead of an empty unit alone (a probe's find:
    only scale and offset then said what the controller's numbers were)."""
    from pyid.export import _units_note
    from pyid.scenario import load_scenario
    d = yaml.safe_load((ROOT / "scenarios" / "vendor_reactor.yaml").read_text())
    d["plant"]["fmu"] = str((ROOT / "scenarios" / d["plant"]["fmu"]).resolve())
    for k in ("input", "output"):
        d["plant"][k].pop("unit")
    p = tmp_path / "vendor.yaml"
    p.write_text(yaml.safe_dump(d))
    sc = load_scenario(p)
    note = _units_note(sc)["units_note"]
    assert note.startswith("y: unit unknown (the scenario sets no plant.output.unit); y = (FMU variable 'TR'")
    assert "- offset) / scale with offset -273.15, scale 1.0;" in note
    assert "u: unit unknown (the scenario sets no plant.input.unit); u = (FMU variable 'Fc_set'" in note
    assert note.endswith("- offset) / scale with offset 0.0, scale 0.06")
    d["plant"]["input"]["scale"] = 1 / 60                 # every digit, not 6 (:g gave 0.0166667)
    p.write_text(yaml.safe_dump(d))
    assert _units_note(load_scenario(p))["units_note"].endswith(f"scale {1 / 60!r}")
    d["plant"]["input"]["scale"] = 0.06
    d["plant"]["output"]["unit"] = "K"          # one declared: the note is the other's alone
    p.write_text(yaml.safe_dump(d))
    note = _units_note(load_scenario(p))["units_note"]
    assert note.startswith("u: ") and "y:" not in note
    d["plant"]["input"]["unit"] = "cm3/s"
    p.write_text(yaml.safe_dump(d))
    assert _units_note(load_scenario(p)) == {}


def test_the_units_note_reaches_controller_json_and_the_sources(tmp_path):
    """controllers.json's units_note (an unknown unit) is carried into the exported
    controller.json and the provenance of Controller.mo and the controller FMUs' C source."""
    from pyid.export import RECORD, export
    note = "y: unit unknown (the scenario sets no plant.output.unit); y = (FMU variable 'T' - offset 5) / scale 2"
    rec = _synthetic_record([1.0, 0.05], [0.0, 0.002], -0.03, units={"y": "", "u": "kW"}, units_note=note)
    (tmp_path / RECORD).write_text(json.dumps(rec))
    d = export(tmp_path, 1)
    exp = json.loads((d / "controller.json").read_text())
    assert exp["units_note"] == note and exp["units"]["y"] == "" and exp["units"]["u"] == "kW"
    assert f"  // {note}\n" in (d / "Controller.mo").read_text()
    import zipfile
    for fmi in ("2", "3"):
        with zipfile.ZipFile(d / CTRL[fmi]) as z:
            assert f" * {note}\n" in z.read("sources/controller.c").decode()
    del rec["units_note"]                       # an older record, or every unit known: no note
    (tmp_path / RECORD).write_text(json.dumps(rec))
    d = export(tmp_path, 1)
    assert "units_note" not in json.loads((d / "controller.json").read_text())
    assert "unit unknown" not in (d / "Controller.mo").read_text()


def test_the_unit_of_an_fmi3_array_element_is_the_arrays(tmp_path):
    """An FMI 3 array y with unit V mapped as y[1] (scale 1, offset 0): its unit was looked up
    under 'y[1]', which is no variable, so controller.json said the unit was unknown while its
    own plant_signals said fmu_unit V (a probe's find)."""
    import zipfile
    from pyid.export import _signal_dict, _unit, _units_note
    from pyid.scenario import load_scenario
    d = yaml.safe_load((ROOT / "scenarios" / "state_space.yaml").read_text())
    src = (ROOT / "scenarios" / d["plant"]["fmu"]).resolve()
    fmu = tmp_path / "StateSpaceUnits.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(fmu, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                text = text.replace('<DefaultExperiment', '<UnitDefinitions><Unit name="V"/><Unit name="A"/>'
                                                         '</UnitDefinitions>\n  <DefaultExperiment', 1)
                text = text.replace('<Float64 name="u" ', '<Float64 name="u" unit="A" ', 1)
                text = text.replace('<Float64 name="y" ', '<Float64 name="y" unit="V" ', 1)
                data = text.encode()
            zout.writestr(item, data)
    d["plant"]["fmu"] = str(fmu)
    for k in ("input", "output"):
        d["plant"][k].pop("unit", None)
    p = tmp_path / "ss.yaml"
    p.write_text(yaml.safe_dump(d))
    sc = load_scenario(p)
    assert sc.plant.output.name == "y[1]" and sc.plant.input.name == "u[1]"
    assert (_unit(sc, sc.plant.output), _unit(sc, sc.plant.input)) == ("V", "A")
    assert _signal_dict(sc, sc.plant.output)["fmu_unit"] == "V" and _units_note(sc) == {}


def test_a_declared_unit_that_contradicts_the_fmus_under_the_identity_mapping_is_warned_of(tmp_path):
    """output: {name: TR, unit: K} on an FMU that declares TR in degC, with scale 1 and offset
    0: the export would say K while plant_signals says degC, with nothing mapping one to the
    other (a probe's find). The preflight warns, naming the key and both units."""
    from pyid.experiment import check_scenario
    from pyid.scenario import load_scenario
    d = yaml.safe_load((ROOT / "scenarios" / "vendor_reactor.yaml").read_text())
    d["plant"]["fmu"] = str((ROOT / "scenarios" / d["plant"]["fmu"]).resolve())
    d["plant"]["output"] = {"name": "TR", "unit": "K"}
    p = tmp_path / "v.yaml"
    p.write_text(yaml.safe_dump(d))
    with pytest.warns(UserWarning, match=r"plant.output.unit: 'K', but ReactorVendor.fmu declares 'degC' for 'TR' "
                                         r"and the mapping is the identity"):
        check_scenario(load_scenario(p))
    d["plant"]["output"] = {"name": "TR", "unit": "degC"}      # agreeing, or mapped: no warning
    p.write_text(yaml.safe_dump(d))
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_scenario(load_scenario(p))


def test_a_controller_known_not_to_settle_is_not_exported_by_default(tmp_path):
    """A probe's run (a slow redesign: the observer root moved to -6e-5, the set point missed,
    exit 3) was exported with exit 0: the default export was the controller the redesign rule
    kept, the one that never settled. Refused now (exit 3) with the estimations that did
    settle; asked for with --estimation it is exported with a warning; a scenario that accepts
    an unreachable set point is not checked."""
    import warnings as w
    from pyid.errors import GoalNotReachedError
    from pyid.export import check_settles
    est = lambda s: {"outcome": {"settling_s": s}}                       # noqa: E731
    rec = {"estimations": [est(850.0), est("inf")]}
    kept = {"estimation": 3, "kept_from": 2, "predicted_settling_s": 900.0}
    with pytest.raises(GoalNotReachedError) as ei:
        check_settles(tmp_path, rec, kept, explicit=False)
    assert ei.value.exit_code == 3
    assert str(ei.value) == (f"{tmp_path}: export: the controller of estimation 2, which the redesign rule "
                             "keeps for the next estimation, never settled on the plant in record 2 "
                             "(settling time inf); nothing was exported. Estimations whose controller "
                             "settled: 1; export one with --estimation 1")
    with pytest.raises(GoalNotReachedError, match="the controller of estimation 2 never settled"):
        check_settles(tmp_path, rec, {"estimation": 2, "predicted_settling_s": 1.0}, explicit=False)
    with pytest.warns(UserWarning, match="export of estimation 2: the controller of estimation 2 never settled"):
        check_settles(tmp_path, rec, {"estimation": 2, "predicted_settling_s": 1.0}, explicit=True)
    new = {"estimation": 3, "kept_from": 0, "predicted_settling_s": float("inf")}
    with pytest.raises(GoalNotReachedError, match="the next controller is predicted never to settle"):
        check_settles(tmp_path, rec, new, explicit=False)
    with w.catch_warnings():
        w.simplefilter("error")
        check_settles(tmp_path, rec, {**new, "predicted_settling_s": 700.0}, explicit=False)   # settles
        check_settles(tmp_path, rec, {"estimation": 1, "predicted_settling_s": 1.0}, explicit=False)
        check_settles(tmp_path, {**rec, "allow_unreachable_setpoint": True}, kept, explicit=False)
    with pytest.raises(GoalNotReachedError, match="No estimation's controller settled"):
        check_settles(tmp_path, {"estimations": [est("inf"), est("inf")]}, kept, explicit=False)


def test_designed_from_follows_a_kept_controller_to_the_estimation_that_designed_it():
    """Estimation 3 ran the controller of estimation 2 again (kept), which was designed from
    the model identified in estimation 1; a next controller kept from estimation 1 (the first
    redesign can keep the a-priori controller) was designed from the nominal model. Before,
    the provenance named the estimation before the one exported."""
    from pyid.export import designed_from
    c1, c2, c4 = ({"q": [float(k)], "p": [1.0, 0.0]} for k in (1, 2, 4))
    ests = [{"controller": c1}, {"controller": c2}, {"controller": dict(c2)}, {"controller": c4}]
    assert [designed_from(ests, n) for n in (1, 2, 3, 4)] == [
        "the nominal model", "the model identified in estimation 1",
        "the model identified in estimation 1", "the model identified in estimation 3"]
    assert designed_from(ests, 5) == "the model identified in estimation 4"
    assert designed_from(ests, 5, kept_from=3) == "the model identified in estimation 1"
    assert designed_from(ests[:1], 2, kept_from=1) == "the nominal model"


def test_the_next_controller_follows_the_records_validation_problem(runs):
    """controllers.json carries each record's validation_problem; the export's redesign reads
    it as the run does: with a problem, V approves nothing and the next controller is the last
    record's, kept (designed from the nominal model); without, the new design of the run."""
    from pyid.export import load_record, select_controller
    rec = load_record(runs["run1"][1])
    assert rec["estimations"][-1]["validation_problem"] == ""
    new = select_controller(rec)
    assert new["kept_from"] == 0
    rec["estimations"][-1]["validation_problem"] = "V fits the record worse than ..."
    kept = select_controller(rec)
    assert kept["kept_from"] == 1 and kept["designed_from"] == "the nominal model"
    c1 = rec["estimations"][0]["controller"]
    for k in ("q", "p", "m1", "m2", "mu", "phi", "observer"):          # bit for bit
        assert np.array_equal(np.ravel(getattr(kept["controller"], k)), np.ravel(c1[k])), k
    assert "keeps the controller of estimation 1" in kept["role"]
    del rec["estimations"][-1]["validation_problem"]       # a record of an older pyid: no problem
    assert select_controller(rec)["kept_from"] == 0
