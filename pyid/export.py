"""Export a designed controller as Modelica, as FMI 2.0 / 3.0 Co-Simulation FMUs and as JSON.

``pyid export RESULTS_DIR [--estimation N]`` writes ``RESULTS_DIR/controller/``:

  Controller.mo          the discrete controller in standard Modelica (``when sample(0, Ts)``)
  Controller.fmu         FMI 2.0 Co-Simulation, compiled from generated C with fmpy's build helper
  Controller_fmi3.fmu    FMI 3.0 Co-Simulation, the same C core
  controller.json        coefficients, Ts, limits, operating point, interface and provenance
  MANIFEST.json          sha256 of every file; a rebuild reproduces the FMU bytes

What is exported is the controller exactly as :mod:`pyid.controller` runs it in the loop: the
ZOH-exact C(z) = N(z)/P(z) of q/p, saturation to the valve range and the anti-windup observer
form A(z) u = N(z) e + (A(z) - P(z)) sat(u), on deviations from the operating point; the
exported interface is absolute (r, y, u in the scenario's user units, u = u_op + sat(...)).

Which controller (``--estimation N``): N = 1..E is the in-loop controller C_N of estimation N;
the default, N = E + 1, is the controller the campaign would apply next: the result of the
same redesign-rule call (:func:`pyid.redesign.choose_design`) as estimation E + 1 would make, a
design from the model identified in estimation E or, under rule ``model_aware``, an earlier
controller kept unchanged. Everything that call
needs is recorded at the end of every run in ``RESULTS_DIR/controllers.json`` (full-precision
floats), so the export needs neither the scenario file nor the plant.

The FMUs are built from generated C (templates in :mod:`pyid.export_c`), with the FMI headers
and CMake project that fmpy ships (``fmpy/c-code``), like ``tools/fmu.py`` builds the vendor
FMUs: fixed zip order and timestamps, no build paths in the binary, so a rebuild gives the
same bytes. No Modelica compiler is needed; ``Controller.mo`` is checked by loading and
flattening it with rumoca in ``make fmu-verify`` (rumoca 0.10.2's FMI targets refuse
``sample()``, so it cannot compile it to an FMU).
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import uuid
import warnings
import zipfile
from pathlib import Path

import numpy as np

from . import __version__, interrupt
from .controller import DiscreteController, discretise
from .design import Controller
from .errors import ExportError, GoalNotReachedError, PyidError
from .results import CONTROLLER_FILES, foreign_files, json_numbers, json_text

__all__ = ["RECORD", "export", "record_run", "after_run", "load_record", "select_controller",
           "rebuild_problems", "modelica_source", "modelica_for", "INTERFACE"]

RECORD = "controllers.json"
RECORD_FORMAT = "pyid controllers record 1"
FORMAT = "pyid exported controller 1"
FMU_FILES = {"2": "Controller.fmu", "3": "Controller_fmi3.fmu"}
ZIP_TIME = (1980, 1, 1, 0, 0, 0)
# names in Controller.mo / the FMUs (checked against the flattened model by make fmu-verify)
INTERFACE = {"inputs": ["r", "y"], "outputs": ["u"],
             "fmu_parameters": ["u_min", "u_max", "u_op"],
             "modelica_parameters": ["Ts", "N", "P", "A", "u_min", "u_max", "u_op", "y_op"]}


# -- the record written at the end of every run --------------------------------------------------
def _sha_file(path) -> str | None:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


_MODEL_DESCRIPTIONS: dict = {}     # the FMU's model description per (path, mtime, size)


def _fmu_unit(fmu_path, name: str) -> str:
    """The unit the FMU declares for ``name`` (:func:`pyid.plant.declared_unit`); "" when none
    or when the FMU cannot be read. The record asks for up to six units of one FMU: its model
    description is read once per version of the file."""
    from .memo import remember
    from .plant import declared_unit, read_fmu
    try:
        st = os.stat(fmu_path)
        md = remember(_MODEL_DESCRIPTIONS, (str(fmu_path), st.st_mtime_ns, st.st_size),
                      lambda: read_fmu(fmu_path), 4)
    except (PyidError, OSError):
        return ""
    return declared_unit(md, name)


def _unit(sc, spec) -> str:
    """The user unit of a mapped signal: the scenario's ``unit``, else the FMU's unit when the
    mapping is the identity, else none."""
    if getattr(spec, "unit", None):
        return spec.unit
    if spec.scale == 1.0 and spec.offset == 0.0:
        return _fmu_unit(sc.fmu_path, spec.name)
    return ""


def _units_note(sc) -> dict:
    """``{"units_note": ...}`` when a signal's user unit is unknown (the scenario declares no
    ``unit`` and maps the FMU's variable by a scale or an offset): the note says what the
    controller's numbers are then, and which key to set; else nothing."""
    notes = []
    for sig, spec, key in (("y", sc.plant.output, "plant.output.unit"), ("u", sc.plant.input, "plant.input.unit")):
        if _unit(sc, spec):
            continue
        fu = _fmu_unit(sc.fmu_path, spec.name)
        notes.append(f"{sig}: unit unknown (the scenario sets no {key}); {sig} = (FMU variable "
                     f"'{spec.name}'{f' [{fu}]' if fu else ''} - offset) / scale with offset "
                     f"{float(spec.offset)!r}, scale {float(spec.scale)!r}")
    return {"units_note": "; ".join(notes)} if notes else {}


def _signal_dict(sc, spec) -> dict:
    """How a controller signal (the scenario's user units) maps to the plant FMU's variable; for
    an element ``x[i]`` of an FMI 3 array, the array and the element's (1-based) index too."""
    import re
    m = re.fullmatch(r"(.+)\[(\d+)\]", spec.name)
    base = m.group(1) if m else spec.name
    out = {"fmu_variable": spec.name, "fmu_unit": _fmu_unit(sc.fmu_path, base),
           "scale": float(spec.scale), "offset": float(spec.offset)}
    if m:
        out.update(fmu_array=base, fmu_index=int(m.group(2)),
                   array_note=f"an element of the FMI 3 array '{base}': get and set the whole array "
                              f"(element {m.group(2)}, counted from 1; the others as the scenario's "
                              "plant.start_values give them, else their start values)")
    return out


def _plant_signals(rec: dict) -> dict:
    """controller.json's ``plant_signals``: the mapping of y and u to the plant's variables (a
    record written by an older pyid has none: said so)."""
    sig = rec["plant"].get("signals")
    if not sig:
        return {"note": "not recorded (the run was made by an older pyid): see the scenario's plant.input "
                        "and plant.output (scale, offset)"}
    return {**sig, "note": "fmu value = scale * controller value + offset: feed the controller "
                           "y = (plant output - offset_y) / scale_y and the plant input = scale_u * u + offset_u"}


def _controller_dict(c: Controller) -> dict:
    return {"q": [float(x) for x in c.q], "p": [float(x) for x in c.p],
            "m1": [float(x) for x in c.m1], "m2": [float(x) for x in c.m2],
            "mu": float(c.mu), "phi": float(c.phi), "observer": [float(x) for x in c.observer]}


def _model_dict(m) -> dict:
    return {"a": [float(x) for x in m.a], "b": [float(x) for x in m.b]}


def _versions() -> dict:
    import fmpy
    import scipy
    return {"pyid": __version__, "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "fmpy": fmpy.__version__}


def record_run(out_dir, sc, results, u_op: float) -> Path:
    """Write ``controllers.json``: every estimation's controller and models at full precision and
    the inputs of the next redesign (the rule's settings, Ts, limits, set point)."""
    from .experiment import design_steps
    from .metrics import setpoint_steps
    r0, r1, t_step, profile = design_steps(
        setpoint_steps(sc.setpoint_profile(), sc.operating_point.y, sc.horizon))
    rd = sc.design.redesign
    obs = sc.design.observer
    rec = {
        "format": RECORD_FORMAT,
        "scenario": {"name": sc.name, "description": sc.description,
                     "file": str(Path(sc.source).resolve()) if sc.source else None,
                     "sha256": _sha_file(sc.source) if sc.source else None},
        "plant": {"fmu": str(Path(sc.fmu_path).resolve()), "fmu_sha256": _sha_file(sc.fmu_path),
                  "input": sc.plant.input.name, "output": sc.plant.output.name,
                  "signals": {"u": _signal_dict(sc, sc.plant.input), "y": _signal_dict(sc, sc.plant.output)}},
        "units": {"y": _unit(sc, sc.plant.output), "u": _unit(sc, sc.plant.input)},
        **_units_note(sc),
        "Ts": float(sc.sampling_time), "steps": int(sc.steps),
        "y_op": float(sc.operating_point.y), "u_op": float(u_op),
        "range": [float(x) for x in sc.plant.input.range],
        "setpoint": [[float(t), float(v)] for t, v in sc.setpoint_profile()],
        # a set point the scenario accepts as out of reach: then no controller settles on it
        "allow_unreachable_setpoint": bool(sc.operating_point.allow_unreachable_setpoint),
        "step": {"r0": float(r0), "r1": float(r1), "t_step": float(t_step)},
        "profile": None if profile is None else [[float(x.time), float(x.r_from), float(x.r_to), float(x.end)]
                                                 for x in profile],
        "design": {"mu": float(sc.design.mu), "phi": float(sc.design.phi),
                   "observer": [float(x) for x in obs] if isinstance(obs, list) else float(obs),
                   "rule": rd.rule, "factor": float(rd.factor),
                   "max_overshoot_pct": float(rd.max_overshoot_pct)},
        "estimations": [{"index": e.index, "controller": _controller_dict(e.controller),
                         "design_model": _model_dict(e.design_model), "model": _model_dict(e.model),
                         "predicted_overshoot_pct": float(e.predicted_overshoot_pct),
                         "predicted_settling_s": float(e.predicted_settling_s),
                         # what rule model_aware reads of this record for the next redesign
                         "outcome": {"settling_s": float(e.settling_time_s),
                                     "overshoot_pct": float(e.overshoot_pct),
                                     "J_common": float(e.outcome.J_common),
                                     "validated_settling_s": float(e.outcome.validated_settling_s)},
                         "J_common_weights": [float(x) for x in ((e.J_common or e.J).mu,
                                                                 (e.J_common or e.J).phi)],
                         "validation_model": _model_dict(e.validation.model) if e.validation else None,
                         "validation_problem": e.validation.problem if e.validation else ""}
                        for e in results],
        "versions": _versions(),
    }
    path = Path(out_dir) / RECORD
    path.write_text(json_text(rec, indent=1) + "\n")
    return path


def after_run(out_dir, sc, results, u_op: float, writer=None) -> None:
    """End-of-run hook of :func:`pyid.experiment.run_experiment`: write the record and, with the
    scenario key ``output.export: true``, export the next controller."""
    try:
        try:
            record_run(out_dir, sc, results, u_op)
        except OSError as exc:
            raise ExportError(f"{Path(out_dir) / RECORD}: cannot write the record: {exc}") from exc
        if getattr(sc.output, "export", False):
            export(out_dir)
    except Exception as exc:
        if writer is not None:
            writer.failed(f"export: {exc}")
        raise


_RECORD_KEYS = ("scenario", "plant", "units", "Ts", "steps", "y_op", "u_op", "range", "setpoint", "step",
                "design", "estimations", "versions")


def designed_from(ests: list, n: int, kept_from: int = 0) -> str:
    """The model the controller of estimation ``n`` was designed for, in words: the nominal
    model for the a-priori controller, else the model identified in the estimation before the
    one that designed it. A controller the redesign rule kept runs unchanged, so it is that of
    the first estimation that ran it: the first estimation with the same controller as
    estimation ``kept_from`` (for the next controller, n = len(ests) + 1) or ``n`` (the record
    keeps no kept_from; a kept controller is the earlier one coefficient for coefficient)."""
    src = kept_from or n
    if src <= len(ests):        # that estimation's controller may itself be a kept one
        src = next(j for j in range(1, src + 1) if ests[j - 1]["controller"] == ests[src - 1]["controller"])
    return "the nominal model" if src == 1 else f"the model identified in estimation {src - 1}"


def load_record(results_dir) -> dict:
    path = Path(results_dir) / RECORD
    if not Path(results_dir).is_dir():
        raise ExportError(f"{results_dir}: results folder not found")
    if not path.is_file():
        status = Path(results_dir) / "status.txt"
        why = f" (status.txt: {' '.join(status.read_text().split())})" if status.is_file() else ""
        raise ExportError(f"{path} not found: the run did not finish or predates the export "
                          f"record{why}; run the scenario again")
    try:
        rec = json_numbers(json.loads(path.read_text()))
    except (OSError, ValueError) as exc:
        raise ExportError(f"{path}: cannot read the record: {exc}") from exc
    if not isinstance(rec, dict) or rec.get("format") != RECORD_FORMAT:
        raise ExportError(f"{path}: key 'format' is {rec.get('format') if isinstance(rec, dict) else rec!r}, "
                          f"expected {RECORD_FORMAT!r}")
    missing = [k for k in _RECORD_KEYS if k not in rec]
    if missing:
        raise ExportError(f"{path}: key '{missing[0]}' is missing")
    if not rec["estimations"]:
        raise ExportError(f"{path}: key 'estimations' is empty: no estimation finished")
    for j, e in enumerate(rec["estimations"]):
        bad = [k for k in ("index", "controller", "design_model", "model") if k not in e] or \
              [f"controller.{k}" for k in ("p", "q", "m1", "m2", "mu", "phi", "observer")
               if k not in e["controller"]]
        if bad or e["index"] != j + 1:
            what = f"key '{bad[0]}' is missing" if bad else f"index is {e['index']}, expected {j + 1}"
            raise ExportError(f"{path}: estimations[{j}]: {what}")
    return rec


def _controller(d: dict) -> Controller:
    return Controller(p=np.array(d["p"]), q=np.array(d["q"]), m1=np.array(d["m1"]), m2=np.array(d["m2"]),
                      mu=d["mu"], phi=d["phi"], observer=tuple(d["observer"]))


def _reference(rec: dict) -> np.ndarray:
    from .cosim import ReferenceBlock
    ref = ReferenceBlock([tuple(s) for s in rec["setpoint"]], rec["y_op"])
    return np.array([ref.value(k * rec["Ts"]) for k in range(rec["steps"])])


def _limits(rec: dict) -> tuple[float, float]:
    lo, hi = rec["range"]
    return (lo - rec["u_op"], hi - rec["u_op"])


def select_controller(rec: dict, estimation: int | None = None) -> dict:
    """The controller of ``estimation`` (1..E: the in-loop one; E + 1 or None: the next one)."""
    ests = rec["estimations"]
    E = len(ests)
    n = E + 1 if estimation is None else int(estimation)
    if not 1 <= n <= E + 1:
        raise ExportError(f"--estimation {n}: the record has estimations 1..{E}; "
                          f"{E + 1} (the default) is the controller the campaign would apply next")
    if n <= E:
        e = ests[n - 1]
        return {"estimation": n, "controller": _controller(e["controller"]),
                "role": f"in-loop controller of estimation {n} (ran on the plant in record {n})",
                "design_model": e["design_model"],
                "designed_from": designed_from(ests, n),
                "predicted_overshoot_pct": e["predicted_overshoot_pct"],
                "predicted_settling_s": e["predicted_settling_s"]}
    from .errors import DesignError
    from .metrics import SetpointStep
    from .redesign import Outcome, choose_design
    from .yk import Model
    model = ests[-1]["model"]
    d, st = rec["design"], rec["step"]
    extra = {}
    if d["rule"] == "model_aware":
        if any("outcome" not in e for e in ests) or ests[-1].get("validation_model") is None:
            raise ExportError("the record has no outcomes or validation model of its estimations "
                              "(written by an older pyid): rule model_aware cannot redesign from it")
        extra = {"history": [Outcome(_controller(e["controller"]),
                                     Model.of(e["design_model"]["a"], e["design_model"]["b"]),
                                     e["outcome"]["settling_s"], e["outcome"]["overshoot_pct"],
                                     e["outcome"]["J_common"], e["outcome"]["validated_settling_s"])
                             for e in ests],
                 "validation": Model.of(ests[-1]["validation_model"]["a"], ests[-1]["validation_model"]["b"]),
                 "common": tuple(ests[0]["J_common_weights"]),
                 "validation_problem": ests[-1].get("validation_problem", "")}
    try:
        # the call estimation n of pyid.experiment.run_experiment would make
        choice = choose_design(
            np.array(model["a"]), np.array(model["b"]), mu=d["mu"], phi=d["phi"],
            observer=d["observer"], rule="fixed" if n == 1 else d["rule"], redesign_index=n - 1,
            factor=d["factor"], max_overshoot_pct=d["max_overshoot_pct"], Ts=rec["Ts"],
            limits=_limits(rec), r=_reference(rec), r0=st["r0"], r1=st["r1"], t_step=st["t_step"],
            steps=None if not rec.get("profile") else [SetpointStep(*x) for x in rec["profile"]],
            **extra)
    except DesignError as exc:
        raise ExportError(f"estimation {n}: redesign from the model of estimation {E} failed: {exc}") from exc
    if choice.kept_from:
        model = _model_dict(choice.design_model)
    return {"estimation": n, "controller": choice.controller, "kept_from": choice.kept_from,
            "role": (f"next controller: the one estimation {n} would apply (not yet run on the plant)"
                     + (f"; the redesign rule keeps the controller of estimation {choice.kept_from}"
                        if choice.kept_from else "")),
            "design_model": model, "designed_from": designed_from(ests, n, choice.kept_from),
            "predicted_overshoot_pct": float(choice.predicted_overshoot_pct),
            "predicted_settling_s": float(choice.predicted_settling_s)}


# -- the discrete controller, as it runs ---------------------------------------------------------
def _discrete(rec: dict, ctrl: Controller):
    """(DiscreteController exactly as run_experiment builds it, N, P, A) with N(z)/P(z) the ZOH
    equivalent and A the anti-windup polynomial; the state-space form must match them bit for
    bit (else the export would not be the controller that ran)."""
    import scipy.signal
    from . import poly
    dc: DiscreteController = discretise(ctrl, rec["Ts"], *_limits(rec))
    num, den, _ = scipy.signal.cont2discrete((poly.as_poly(ctrl.q), poly.as_poly(ctrl.p)), rec["Ts"],
                                             method="zoh")
    num, den = np.ravel(num) / den[0], np.ravel(den) / den[0]
    A = np.concatenate([[1.0], -np.array(dc.Phi)[:, 0]])
    N = np.concatenate([[0.0], dc.Ge])
    n = dc.n
    problems = []
    if den.size != n + 1 or num.size != n + 1:
        problems.append(f"degrees: num {num.size - 1}, den {den.size - 1}, state {n}")
    else:
        if list(num[1:]) != list(dc.Ge):
            problems.append("N(z) differs from the state-space input vector of e")
        if list(A[1:] - den[1:]) != list(dc.Gv):
            problems.append("A(z) - P(z) differs from the state-space input vector of sat(u)")
    if problems:
        raise ExportError(f"discretised controller is not reproducible from q/p: {'; '.join(problems)}")
    return dc, N, den, A, float(num[0])


# -- artefacts -------------------------------------------------------------------------------------
def _lit(x: float) -> str:
    """Shortest exact decimal of a double; valid in C, Modelica and XML."""
    x = float(x)
    if not np.isfinite(x):
        raise ExportError(f"cannot export the non-finite value {x}")
    s = repr(x)
    return s if ("." in s or "e" in s or "n" in s) else s + ".0"


def _vec(v) -> str:
    return ", ".join(_lit(x) for x in v)


def _provenance(info: dict, rec: dict) -> list[str]:
    sc = rec["scenario"]
    dm = info["design_model"]
    return [f"scenario '{sc['name']}' ({Path(sc['file']).name if sc.get('file') else 'no file'}, "
            f"sha256 {sc.get('sha256') or 'unknown'})",
            f"estimation {info['estimation']}: {info['role']}",
            f"designed from {info['designed_from']}: G(s) = ({_vec(dm['b'])}) / ({_vec(dm['a'])})",
            f"pyid {__version__}"] + ([rec["units_note"]] if rec.get("units_note") else [])


def modelica_source(info: dict, rec: dict, dc: DiscreteController, N, P, A) -> str:
    n = dc.n
    uy, uu = rec["units"]["y"], rec["units"]["u"]
    yat = f'unit="{uy}", ' if uy else ""
    uat = f'unit="{uu}", ' if uu else ""
    py = f'(unit="{uy}")' if uy else ""
    pu = f'(unit="{uu}")' if uu else ""
    c = info["controller"]
    prov = "\n".join(f"  // {line}" for line in _provenance(info, rec))
    src = f"scenario {rec['scenario']['name']}, estimation {info['estimation']}"
    rows = []      # one vector equation (rumoca 0.10.2 rejects when-assignments to x[i] elements)
    for i in range(n):
        nxt = f" + pre(x[{i + 2}])" if i + 1 < n else ""
        rows.append(f"-A[{i + 2}]*pre(x[1]){nxt} + N[{i + 2}]*(r - y) + (A[{i + 2}] - P[{i + 2}])*v")
    rows = ["    x = {" + (",\n         ".join(rows)) + "};"]
    title = (f"Discrete LQ controller with integral action and anti-windup: scenario {rec['scenario']['name']}, "
             f"estimation {info['estimation']}")
    return f"""within ;
model Controller
  "{title}"
  // Generated by pyid.export (do not edit; re-export instead). Provenance:
{prov}
  //
  // All controller signals are deviations from the operating point (y_op, u_op). With
  // e = r - y and v = sat(u) to [u_min - u_op, u_max - u_op], the controller at period Ts is
  //   A(z) u = N(z) e + (A(z) - P(z)) v        (anti-windup observer form)
  // i.e. P(z) u = N(z) e while the valve is not saturated; C(z) = N(z)/P(z) is the ZOH-exact
  // equivalent of C(s) = q(s)/p(s) = ({_vec(c.q)}) / ({_vec(c.p)}).
  // Observable canonical form, state x (x[1] is the unsaturated deviation output): at every
  // sample t_k the output u = u_op + v is computed from x(t_k) and held until t_(k+1), and the
  // state advances with the samples r(t_k), y(t_k). Initial state: the operating point (x = 0).
  parameter Real Ts(unit="s") = {_lit(rec["Ts"])} "Sample period ({src})";
  parameter Real N[{n + 1}] = {{{_vec(N)}}}
    "Numerator of C(z), coefficients of z^{n} .. z^0 (N[1] = 0: no direct feed-through; {src})";
  parameter Real P[{n + 1}] = {{{_vec(P)}}}
    "Denominator of C(z) (monic; root z = 1: integral action; {src})";
  parameter Real A[{n + 1}] = {{{_vec(A)}}}
    "Anti-windup observer polynomial A(z), roots exp(Ts*roots(m2)) ({src})";
  parameter Real u_min{pu} = {_lit(rec["range"][0])} "Valve lower limit (absolute)";
  parameter Real u_max{pu} = {_lit(rec["range"][1])} "Valve upper limit (absolute)";
  parameter Real u_op{pu} = {_lit(rec["u_op"])} "Valve command at the operating point ({src})";
  parameter Real y_op{py} = {_lit(rec["y_op"])}
    "Controlled output at the operating point (C acts on r - y, so y_op only documents it)";
  input Real r({yat}start={_lit(rec["y_op"])}) "Set point";
  input Real y({yat}start={_lit(rec["y_op"])}) "Measurement of the controlled output";
  output Real u({uat}start={_lit(rec["u_op"])}) "Valve command u_op + v";
  discrete Real x[{n}](each start=0.0, each fixed=true) "Controller state (deviation)";
  discrete Real v(start=0.0, fixed=true) "Saturated controller output (deviation)";
equation
  when sample(0, Ts) then
    v = min(max(pre(x[1]), u_min - u_op), u_max - u_op);
{chr(10).join(rows)}
  end when;
  u = u_op + v;
  annotation (Documentation(info="<html><p>Exported by pyid from scenario {rec['scenario']['name']},
estimation {info['estimation']}. See controller.json beside this file for the continuous design
(q, p, m1, m2, mu, phi) and the provenance.</p></html>"));
end Controller;
"""


def modelica_for(results_dir, estimation: int | None = None) -> tuple[str, dict]:
    """(Controller.mo text, controller.json content) without building the FMUs."""
    rec = load_record(results_dir)
    info = select_controller(rec, estimation)
    dc, N, P, A, dropped = _discrete(rec, info["controller"])
    return modelica_source(info, rec, dc, N, P, A), _controller_json(info, rec, dc, N, P, A, dropped)


def _guid(parts: list[str]) -> str:
    h = hashlib.sha256("\0".join(parts).encode()).hexdigest()
    return str(uuid.UUID(h[:32], version=5))


def _fmu_layout(fmi: str, info: dict, rec: dict, dc, N, P, A) -> dict:
    """{path inside the FMU: text} of the source tree (the binary is added by the build)."""
    from . import export_c       # (xml.sax.saxutils imports urllib and ssl: not at a run's end)
    values = {"NX": str(dc.n), "TS": _lit(rec["Ts"]), "N": _vec(N), "P": _vec(P), "A": _vec(A),
              "Y_OP": _lit(rec["y_op"]), "U_OP": _lit(rec["u_op"]), "U_MIN": _lit(rec["range"][0]),
              "U_MAX": _lit(rec["range"][1])}
    desc = (f"Discrete LQ controller (anti-windup), scenario {rec['scenario']['name']}, "
            f"estimation {info['estimation']}")
    md_args = dict(description=desc, tool=f"pyid {__version__} (pyid.export, fmpy.build)", Ts=values["TS"],
                   y_op=values["Y_OP"], u_op=values["U_OP"], u_min=values["U_MIN"], u_max=values["U_MAX"],
                   unit_y=rec["units"]["y"], unit_u=rec["units"]["u"])
    prov = _provenance(info, rec)
    blank = "00000000-0000-0000-0000-000000000000"
    content = [fmi, export_c.model_description(fmi, guid=blank, **md_args),
               export_c.c_source(fmi, guid=blank, provenance=prov, values=values)]
    guid = _guid(content)
    files = {"modelDescription.xml": export_c.model_description(fmi, guid=guid, **md_args),
             "sources/controller.c": export_c.c_source(fmi, guid=guid, provenance=prov, values=values)}
    if fmi == "3":
        files["sources/buildDescription.xml"] = export_c.BUILD_DESCRIPTION_FMI3
    return files


def _cmake() -> str:
    bindir = str(Path(sys.executable).parent)
    exe = shutil.which("cmake", path=bindir + os.pathsep + os.environ.get("PATH", ""))
    if not exe:
        raise ExportError("cmake not found (neither beside the interpreter nor on PATH): install the "
                          "package's fmu-build extra (pip install -e '.[fmu-build]')")
    return exe


def _run(cmd: list[str], what: str) -> None:
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        tail = " | ".join((res.stdout + res.stderr).strip().splitlines()[-6:])
        raise ExportError(f"{what} failed (exit {res.returncode}): {tail}")


def _zip(folder: Path, out: Path) -> None:
    entries = sorted(p for p in folder.rglob("*") if p.is_file())
    with zipfile.ZipFile(out, "w") as z:
        for p in entries:
            info = zipfile.ZipInfo(p.relative_to(folder).as_posix(), date_time=ZIP_TIME)
            info.external_attr = (0o755 if p.suffix in (".so", ".dylib", ".dll") else 0o644) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            info.create_system = 3
            z.writestr(info, p.read_bytes(), compresslevel=9)


def build_fmu(files: dict, out: Path) -> None:
    """Lay out ``files``, compile the platform binary with fmpy's CMake project, zip to ``out``."""
    import fmpy
    from fmpy.build import create_cmake_settings
    cmake = _cmake()
    source_dir = Path(fmpy.__file__).parent / "c-code"      # fmpy's CMakeLists.txt and FMI headers
    with tempfile.TemporaryDirectory(prefix="pyid-export-") as tmp:
        unzip, build = Path(tmp) / "fmu", Path(tmp) / "build"
        build.mkdir()
        for rel, text in files.items():
            (unzip / rel).parent.mkdir(parents=True, exist_ok=True)
            (unzip / rel).write_text(text)
        # nothing of the temporary folders may reach the binary; no FMA contraction, so the
        # arithmetic is that of pyid.controller (IEEE double, one rounding per operation)
        flags = (f"-ffile-prefix-map={unzip}=. -ffile-prefix-map={build}=. -fno-ident "
                 "-ffp-contract=off -Wall")
        try:
            create_cmake_settings(str(unzip), str(build), cmake_options={
                "CMAKE_C_FLAGS": flags, "CMAKE_SHARED_LINKER_FLAGS": "-Wl,--build-id=sha1"})
        except Exception as exc:
            raise ExportError(f"{out.name}: fmpy could not set up the build: {exc}") from exc
        _run([cmake, "-S", str(source_dir), "-B", str(build)], f"{out.name}: cmake configure")
        _run([cmake, "--build", str(build), "--target", "install", "--config", "Release"],
             f"{out.name}: cmake build")
        _zip(unzip, out)


def _tools() -> dict:
    import fmpy
    def first(cmd):
        try:
            return subprocess.run(cmd, capture_output=True, text=True).stdout.splitlines()[0]
        except (OSError, IndexError):
            return "unknown"
    return {"cmake": first([_cmake(), "--version"]), "gcc": first(["gcc", "--version"]),
            "fmpy": fmpy.__version__}


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _controller_json(info: dict, rec: dict, dc, N, P, A, dropped: float) -> dict:
    c = info["controller"]
    lo, hi = rec["range"]
    dlo, dhi = _limits(rec)
    return {
        "format": FORMAT,
        "estimation": info["estimation"], "role": info["role"],
        "Ts": rec["Ts"], "units": {"r": rec["units"]["y"], "y": rec["units"]["y"], "u": rec["units"]["u"],
                                   "time": "s"},
        **({"units_note": rec["units_note"]} if rec.get("units_note") else {}),
        "plant_signals": _plant_signals(rec),
        "operating_point": {"u_op": rec["u_op"], "y_op": rec["y_op"]},
        "limits": {"u_min": lo, "u_max": hi, "u_min_deviation": dlo, "u_max_deviation": dhi},
        "continuous": {"C": "q(s)/p(s), deviations, e = r - y", **_controller_dict(c)},
        "discrete": {"method": "zoh", "num": [float(x) for x in N], "den": [float(x) for x in P],
                     "num_leading_dropped": dropped,
                     "note": "C(z) = num/den, coefficients of z^n .. z^0; num[0] = 0 (strictly proper)"},
        "anti_windup": {"A": [float(x) for x in A],
                        "form": "A(z) u = N(z) e + (A(z) - P(z)) sat(u)",
                        "roots_z": [[float(z.real), float(z.imag)] for z in np.roots(A)]},
        "state_space": {"Phi": dc.Phi, "Ge": dc.Ge, "Gv": dc.Gv, "C": dc.C,
                        "note": "x' = Phi x + Ge e + Gv sat(u), u = C x (observable canonical form)"},
        "interface": INTERFACE,
        "provenance": {
            "scenario": rec["scenario"], "plant": rec["plant"], "estimation": info["estimation"],
            "designed_from": info["designed_from"], "design_model": info["design_model"],
            "identified_models": {str(e["index"]): e["model"] for e in rec["estimations"]},
            "predicted_overshoot_pct": info["predicted_overshoot_pct"],
            "predicted_settling_s": info["predicted_settling_s"],
            "redesign": rec["design"], "run_versions": rec["versions"], "export_versions": _versions()},
    }


def _artefacts(results_dir, estimation: int | None, dest: Path, rec=None, info=None) -> dict:
    """Write every artefact into dest; returns the manifest. ``rec`` and ``info``: the record
    and the selected controller, when the caller has them."""
    rec = rec or load_record(results_dir)
    info = info or select_controller(rec, estimation)
    dc, N, P, A, dropped = _discrete(rec, info["controller"])
    dest.mkdir(parents=True, exist_ok=True)
    files = {}
    for fmi, name in FMU_FILES.items():
        layout = _fmu_layout(fmi, info, rec, dc, N, P, A)
        build_fmu(layout, dest / name)
        files[name] = {"sha256": _sha((dest / name).read_bytes()), "fmi": f"{fmi}.0",
                       "sources_sha256": _sha("".join(f"{k}\0{v}" for k, v in sorted(layout.items())).encode())}
    (dest / "Controller.mo").write_text(modelica_source(info, rec, dc, N, P, A))
    (dest / "controller.json").write_text(json_text(_controller_json(info, rec, dc, N, P, A, dropped),
                                                    indent=1) + "\n")
    for name in ("Controller.mo", "controller.json"):
        files[name] = {"sha256": _sha((dest / name).read_bytes())}
    manifest = {"note": "sha256 of the exported files; `pyid export RESULTS_DIR --verify` rebuilds the "
                        "FMUs and compares", "estimation": info["estimation"], "files": files,
                "tools": _tools()}
    (dest / "MANIFEST.json").write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    return manifest


def _settling(e: dict) -> float:
    try:
        return float(e["outcome"]["settling_s"])
    except (KeyError, TypeError, ValueError):
        return float("nan")


def check_settles(results_dir, rec: dict, info: dict, explicit: bool) -> None:
    """Refuse (GoalNotReachedError, exit 3) to export by default a controller whose own record
    never settled in the 2 % band (settling time inf), or a new design predicted never to settle:
    the controller handed to the plant would be one known not to reach its set point. One asked
    for with ``--estimation`` is exported with a warning; nothing is checked when the scenario
    accepts a set point out of reach (operating_point.allow_unreachable_setpoint)."""
    if rec.get("allow_unreachable_setpoint"):
        return                  # the scenario ran knowing that a set point is out of reach
    ests, n = rec["estimations"], info["estimation"]
    kept = n if n <= len(ests) else info.get("kept_from") or 0
    if kept:
        never = math.isinf(_settling(ests[kept - 1]))
        what = (f"the controller of estimation {kept}" + ("" if kept == n else ", which the redesign rule "
                                                          "keeps for the next estimation,")
                + f" never settled on the plant in record {kept} (settling time inf)")
    else:
        never = not math.isfinite(info["predicted_settling_s"])
        what = "the next controller is predicted never to settle (predicted settling time inf)"
    if not never:
        return
    good = [i + 1 for i, e in enumerate(ests) if math.isfinite(_settling(e))]
    if explicit:
        warnings.warn(f"{results_dir}: export of estimation {n}: {what}", stacklevel=3)
        return
    raise GoalNotReachedError(
        f"{results_dir}: export: {what}; nothing was exported. "
        + (f"Estimations whose controller settled: {', '.join(map(str, good))}; export one with "
           f"--estimation {good[-1]}" if good else "No estimation's controller settled; change the design "
           "(design.phi, design.observer) and run again"))


def export(results_dir, estimation: int | None = None) -> Path:
    """Write RESULTS_DIR/controller/ (see the module docstring); returns that folder."""
    results_dir = Path(results_dir)
    final = results_dir / "controller"
    if not results_dir.is_dir():
        raise ExportError(f"{results_dir}: results folder not found")
    rec = load_record(results_dir)
    info = select_controller(rec, estimation)       # (a redesign: made once, for the export too)
    check_settles(results_dir, rec, info, explicit=estimation is not None)
    if final.is_symlink() or final.exists() and not final.is_dir():
        raise ExportError(f"{final} is not a folder of a pyid export: move it (nothing was changed)")
    if final.is_dir():          # the export replaces the folder: nothing in it but its own files
        foreign = foreign_files(final, CONTROLLER_FILES)
        if foreign:
            raise ExportError(f"{final} holds files pyid did not write ({', '.join(foreign[:3])}"
                              f"{', ...' if len(foreign) > 3 else ''}): move them (nothing was changed)")
    tmp = Path(tempfile.mkdtemp(prefix=".controller-", dir=results_dir))
    try:
        try:
            _artefacts(results_dir, estimation, tmp, rec, info)
        except OSError as exc:
            raise ExportError(f"{final}: cannot write the export: {exc}") from exc
        tmp.chmod(0o755)                 # mkdtemp makes it private; the export is for sharing
        with interrupt.deferred():       # the old export goes only with the new one in its place
            if final.exists():
                shutil.rmtree(final)
            tmp.rename(final)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return final


def rebuild_problems(results_dir) -> list[str]:
    """Export again into a temporary folder with the manifest's estimation and compare sha256."""
    cdir = Path(results_dir) / "controller"
    try:
        man = json.loads((cdir / "MANIFEST.json").read_text())
    except (OSError, ValueError) as exc:
        raise ExportError(f"{cdir / 'MANIFEST.json'}: cannot read the manifest: {exc}") from exc
    with tempfile.TemporaryDirectory() as tmp:
        fresh = _artefacts(results_dir, man["estimation"], Path(tmp) / "controller")
    problems = []
    for name, entry in sorted(man["files"].items()):
        if name == "controller.json":
            continue          # carries the exporting versions; its numbers are in the sources
        got = fresh["files"].get(name, {}).get("sha256")
        if got != entry["sha256"]:
            problems.append(f"{cdir / name}: rebuilt sha256 {got} differs from the manifest's {entry['sha256']}")
        on_disk = _sha_file(cdir / name)
        if on_disk != entry["sha256"]:
            problems.append(f"{cdir / name}: sha256 on disk {on_disk} differs from the manifest's {entry['sha256']}")
    return problems
