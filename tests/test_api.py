"""The public API: names, version, import cost, numpydoc docstrings, python-control interop."""
import importlib.metadata
import inspect
import re
import subprocess
import sys

import control
import numpy as np
import pytest

import pyid
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
from pyid import (Controller, DiscreteController, Model, PyidError, discretise, identify,
                  lq_design)
from pyid.errors import DesignError, IdentificationError
from pyid.model_loop import simulate_loop

TRUE = Model.of([1, 1 / 300], [-2 / 300])
NOMINAL = Model.of([1, 1 / 450], [-1.2 / 450])
CTRL = lq_design(NOMINAL.a, NOMINAL.b, 1.0, 200.0, -0.01)


def test_version_is_single_sourced_with_the_installed_metadata():
    assert re.fullmatch(r"\d+\.\d+\.\d+", pyid.__version__)
    assert importlib.metadata.version("pyid") == pyid.__version__


def test_all_names_exist_and_are_what_a_notebook_user_needs():
    for name in pyid.__all__:
        assert hasattr(pyid, name), name
    needed = {"load_scenario", "run_experiment", "Estimation", "identify", "Model", "lq_design",
              "Controller", "discretise", "DiscreteController", "FMUPlant", "Block", "run",
              "PyidError", "__version__"}
    assert needed <= set(pyid.__all__)
    assert len(pyid.__all__) == len(set(pyid.__all__))


def test_import_pyid_does_not_import_matplotlib_dask_or_control():
    code = ("import sys, pyid; print(sorted(m for m in ('matplotlib', 'dask', 'distributed', "
            "'control') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def _sections(doc: str) -> set:
    """numpydoc section headers: a title line followed by a line of dashes of its length."""
    lines = inspect.cleandoc(doc).splitlines()
    return {a.strip() for a, b in zip(lines, lines[1:])
            if b.strip() and set(b.strip()) == {"-"} and len(b.strip()) == len(a.strip())}


@pytest.mark.parametrize("name", [n for n in pyid.__all__ if n != "__version__"])
def test_every_public_name_has_a_numpydoc_docstring_with_an_example(name):
    obj = getattr(pyid, name)
    doc = inspect.getdoc(obj)
    assert doc and len(doc.splitlines()[0]) > 10, f"pyid.{name}: no summary line"
    sec = _sections(obj.__doc__)
    assert "Examples" in sec and ">>>" in doc.split("Examples", 1)[1], f"pyid.{name}: no Examples"
    if inspect.isfunction(obj):
        assert {"Parameters", "Returns"} <= sec, f"pyid.{name}: sections {sec}"
        assert "Raises" in sec, f"pyid.{name}: no Raises section"
    else:
        assert sec & {"Parameters", "Attributes"}, f"pyid.{name}: sections {sec}"


def test_the_docstring_checker_rejects_a_missing_section():
    def f(x):
        """Do something.

        Parameters
        ----------
        x : float
        """
    assert "Examples" not in _sections(f.__doc__) and "Parameters" in _sections(f.__doc__)


# ---- python-control interop --------------------------------------------------------------------

def test_model_to_tf_has_the_model_poles_and_gain():
    G = Model.of([2.0, 0.02], [-0.04]).to_tf()          # non-monic input, normalised by of()
    assert isinstance(G, control.TransferFunction) and G.dt == 0
    assert np.allclose(G.poles(), [-0.01]) and float(control.dcgain(G)) == pytest.approx(-2.0)
    back = Model.of(G)
    assert np.allclose(back.a, [1, 0.01]) and np.allclose(back.b, [-0.02])


def test_controller_to_tf_closed_loop_poles_are_m1_m2():
    C = CTRL.to_tf()
    assert isinstance(C, control.TransferFunction) and C.dt == 0
    cl = control.feedback(NOMINAL.to_tf() * C, 1)
    expected = np.roots(np.polymul(CTRL.m1, CTRL.m2))
    assert np.allclose(np.sort_complex(cl.poles()), np.sort_complex(expected), rtol=1e-8, atol=1e-12)
    # integral action: the controller has a pole at s = 0
    assert np.min(np.abs(C.poles())) < 1e-12


def test_discrete_to_tf_is_the_zoh_equivalent_of_control_sample_system():
    for Ts in (0.5, 1.0, 5.0):
        Cz = discretise(CTRL, Ts, -1.0, 1.0).to_tf()
        ref = control.sample_system(CTRL.to_tf(), Ts, method="zoh")
        assert isinstance(Cz, control.TransferFunction) and Cz.dt == Ts
        num, den = np.ravel(Cz.num[0][0]), np.ravel(Cz.den[0][0])
        rnum, rden = np.ravel(ref.num[0][0]) / ref.den[0][0][0], np.ravel(ref.den[0][0]) / ref.den[0][0][0]
        rnum = rnum[np.flatnonzero(np.abs(rnum) > 1e-14 * np.max(np.abs(rnum)))[0]:]
        assert np.allclose(den / den[0], rden, rtol=1e-9, atol=1e-12)
        assert np.allclose(num / den[0], rnum, rtol=1e-7, atol=1e-14 * np.max(np.abs(rnum)))


def test_discrete_to_tf_matches_the_controller_steps_while_unsaturated():
    dc = discretise(CTRL, 1.0)
    e = np.sin(np.arange(400) / 17.0) + (np.arange(400) > 30)
    u = [dc.step(ek, 0.0) for ek in e]           # r = e, y = 0
    resp = control.forced_response(dc.to_tf(), T=np.arange(400.0), U=e)
    assert np.allclose(u, np.ravel(resp.outputs), rtol=1e-9, atol=1e-9 * np.max(np.abs(u)))


def test_lq_design_accepts_a_transfer_function():
    G = control.tf([-1.2], [450.0, 1.0])         # denominator not monic: made monic
    c = lq_design(G, mu=1.0, phi=200.0, observer=-0.01)
    for f in ("p", "q", "m1", "m2"):
        assert np.allclose(getattr(c, f), getattr(CTRL, f), rtol=1e-12), f


def test_lq_design_transfer_function_errors_name_the_problem():
    G = control.tf([-1.2], [450.0, 1.0])
    with pytest.raises(DesignError, match="not both"):
        lq_design(G, [1.0], 1.0, 200.0, -0.01)
    with pytest.raises(DesignError, match="not both"):
        lq_design(G, G, 1.0, 200.0, -0.01)
    with pytest.raises(DesignError, match="continuous-time.*dt = 1"):
        lq_design(control.sample_system(G, 1.0), mu=1.0, phi=200.0, observer=-0.01)
    with pytest.raises(DesignError, match="SISO"):
        lq_design(control.tf([[[1.0], [1.0]]], [[[1.0, 1.0], [1.0, 2.0]]]), mu=1, phi=1, observer=-1)
    with pytest.raises(DesignError, match="phi is required"):
        lq_design(G, mu=1.0, observer=-0.01)
    with pytest.raises(DesignError, match="numerator b is missing"):
        lq_design([1.0, 0.01], mu=1.0, phi=1.0, observer=-0.01)


def test_discretise_accepts_a_transfer_function_with_anti_windup_roots():
    ref = discretise(CTRL, 1.0, -1.0, 0.5)
    dc = discretise(CTRL.to_tf(), 1.0, -1.0, 0.5, aw_roots=np.roots(CTRL.m2))
    for f in ("Phi", "Ge", "Gv", "C"):
        assert np.allclose(getattr(dc, f), getattr(ref, f), rtol=1e-12), f
    with pytest.raises(DesignError, match="aw_roots"):
        discretise(CTRL.to_tf(), 1.0)
    with pytest.raises(DesignError, match=r"discretise: Ts must be a sampling period > 0 \[s\], got 0.0"):
        discretise(CTRL, 0.0)
    with pytest.raises(DesignError, match="u_min < u_max"):
        discretise(CTRL, 1.0, 1.0, -1.0)
    with pytest.raises(DesignError, match="ctrl must be a Controller"):
        discretise((CTRL.q, CTRL.p), 1.0)


def test_identify_accepts_a_transfer_function_nominal_model():
    r = np.where(np.arange(1500) >= 50, 1.0, 0.0)
    rec = simulate_loop(TRUE.a, TRUE.b, discretise(CTRL, 1.0), r, 1.0)
    a = identify(rec.u, rec.y, 1.0, CTRL, NOMINAL, iterations=6)
    b = identify(rec.u, rec.y, 1.0, CTRL, control.tf([-1.2], [450.0, 1.0]), iterations=6)
    assert np.allclose(a.model.a, b.model.a, rtol=1e-12) and np.allclose(a.model.b, b.model.b, rtol=1e-12)
    assert np.allclose(b.model.a, TRUE.a, rtol=1e-3) and np.allclose(b.model.b, TRUE.b, rtol=1e-3)
    with pytest.raises(IdentificationError, match="model0 must be a Model"):
        identify(rec.u, rec.y, 1.0, CTRL, (NOMINAL.a, NOMINAL.b))


def test_public_classes_are_the_module_classes_and_errors_derive_from_pyiderror():
    assert pyid.Controller is Controller and pyid.DiscreteController is DiscreteController
    assert issubclass(DesignError, PyidError) and issubclass(IdentificationError, PyidError)


def test_bad_arguments_of_the_loop_api_are_one_clear_error_naming_the_argument(tmp_path):
    """A probe's findings: Signal(scale=0) was accepted (ZeroDivisionError later), PlantStarter(Ts=0)
    raised ZeroDivisionError, settle_time=nan settled 0 s, unsorted ReferenceBlock steps were
    dropped, NoiseBlock(sigma=-1) gave no noise, run(n_steps=-1) returned {}, run(Ts=0) ran at
    t = 0, FMUPlant took two initial inputs for one input, run_experiment("file.yaml") raised
    AttributeError. Each is a PyidError naming the argument; run_experiment takes a path."""
    import pyid
    from pyid.cosim import NoiseBlock, ReferenceBlock, run
    from pyid.errors import OperatingPointError, PlantError, WiringError
    with pytest.raises(PlantError, match="scale must be a finite nonzero number, got 0"):
        pyid.Signal("u", scale=0)
    with pytest.raises(PlantError, match="offset must be a finite number"):
        pyid.Signal("u", offset=float("nan"))
    assert pyid.Signal("u", scale=np.float64(2.0)).scale == 2.0
    with pytest.raises(WiringError, match="strictly increasing times"):
        ReferenceBlock([(0.0, 1.0), (200.0, 2.0), (100.0, 3.0)], 0.0)
    with pytest.raises(WiringError, match="sigma must be finite and >= 0, got -1"):
        NoiseBlock(-1, 0, 10, 0.0)
    with pytest.raises(WiringError, match="n_steps must be a whole number >= 0, got -1"):
        run([], -1, 1.0, progress=False)
    with pytest.raises(WiringError, match="Ts must be a sampling period > 0"):
        run([], 10, 0.0, progress=False)
    fmu = ROOT / "fmus" / "CSTR.fmu"
    with pytest.raises(PlantError, match="2 input values for 1 mapped input"):
        pyid.FMUPlant(fmu, [pyid.Signal("q_CH_cmd", 1e-6)], ["T"], initial_inputs=[1.5, 99])
    with pyid.FMUPlant(fmu, [pyid.Signal("q_CH_cmd", 1e-6)], ["T"]) as plant:
        for kw, name in ((dict(Ts=0.0), "Ts"), (dict(settle_time=float("nan")), "settle_time"),
                         (dict(tolerance=-1.0), "tolerance")):
            args = {**dict(u_op=1.5, y_op=303.15, tolerance=1e-3, settle_time=100.0, Ts=1.0), **kw}
            with pytest.raises(OperatingPointError, match=f"PlantStarter: {name} = "):
                pyid.PlantStarter(plant, **args)
    sc = pyid.load_scenario(ROOT / "scenarios" / "short.yaml")
    est = pyid.run_experiment(str(sc.source), tmp_path / "o", progress=False)
    assert len(est) == sc.estimations
    with pytest.raises(pyid.PyidError, match="sc must be a Scenario"):
        pyid.run_experiment(42, tmp_path / "o2")


def test_careless_arguments_of_the_api_are_one_error_naming_them(tmp_path):
    """A probe's findings: each was a TypeError, AttributeError, ValueError or numpy traceback,
    or was accepted silently (set_inputs with two values for one input, a string for a list
    split into characters, a Recorder with two 't' columns)."""
    import pyid
    from pyid.cosim import Recorder
    from pyid.errors import DesignError, ExperimentError, PlantError, ScenarioError, WiringError
    from pyid.plant import FMUPlant, Signal
    short = Path(__file__).resolve().parents[1] / "scenarios" / "short.yaml"
    fmu = str(Path(__file__).resolve().parents[1] / "fmus" / "CSTR.fmu")
    for bad in ({"name": "x"}, None, 3):
        with pytest.raises(ScenarioError, match="load_scenario: path must be a scenario file's path"):
            pyid.load_scenario(bad)
    model0, u_op = pyid.nominal_model(str(short))             # a path, as run_experiment takes
    assert model0.a.size == 2 and 1.4 < u_op < 1.6
    with pytest.raises(ExperimentError, match="out_dir must be a folder's path"):
        pyid.run_experiment(pyid.load_scenario(short), 5)
    C = pyid.lq_design(model0.a, model0.b, mu=1.0, phi=1e6, observer=-0.01)
    with pytest.raises(DesignError, match=r"discretise: Ts must be a sampling period > 0 \[s\], got '1'"):
        pyid.discretise(C, Ts="1")
    with pytest.raises(PlantError, match=r"inputs must be a list .* \(did you mean \['q_CH_cmd'\]\?\)"):
        FMUPlant(fmu, "q_CH_cmd", ["T"])
    for v in ("abc", True, [1.0, "x"]):
        with pytest.raises(PlantError, match="start value 'k' must be a number"):
            FMUPlant(fmu, ["q_CH_cmd"], ["T"], start_values={"k": v})
    with pytest.raises(WiringError, match=r"columns \['t', 'u'\] given twice"):
        Recorder(["t", "u", "y", "u"])
    assert Recorder(c for c in ["n"]).columns == ["k", "t", "n"]        # a generator, read once
    with pytest.raises(WiringError, match="path .* is a folder"):
        Recorder(["n"], path=tmp_path)
    sc = pyid.load_scenario(short)
    with pytest.raises(ScenarioError, match=r"unknown key 'estimation'; did you mean 'estimations'\?"):
        pyid.run_experiment(sc.model_copy(update={"estimation": 2}), tmp_path / "o", progress=False)
    assert not (tmp_path / "o").exists()
    p = FMUPlant(fmu, [Signal("q_CH_cmd", scale=1e-6)], ["T"])
    try:
        for v in ([1.0, 2.0], []):
            with pytest.raises(PlantError, match=rf"set_inputs: {len(v)} values for the 1 mapped inputs"):
                p.set_inputs(v)
        for v in (1.5, None):
            with pytest.raises(PlantError, match="set_inputs: give a list of values"):
                p.set_inputs(v)
        p.set_inputs([1.6])
    finally:
        p.close()
    # a closed plant's calls are an error, not a segfault in the freed instance (FMI 2 and 3)
    for f in (fmu, fmu.replace("CSTR.fmu", "CSTR_fmi3.fmu")):
        with FMUPlant(f, [Signal("q_CH_cmd", scale=1e-6)], ["T"]) as p:
            p.do_step(1.0)
        for call in (p.get_outputs, lambda: p.set_inputs([1.5]), lambda: p.do_step(1.0)):
            with pytest.raises(PlantError, match="the FMU instance is closed"):
                call()


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), True, np.bool_(True), "1", None,
                                 np.array([1.0]), np.array(True)])
def test_every_function_that_takes_a_sampling_period_refuses_the_same_values_alike(bad):
    """The check of Ts was written four times with four wordings, and run() took Ts=True for
    1 s: one check now (pyid.checks.sampling_period), the same words everywhere, the function
    named."""
    from pyid.cosim import run
    from pyid.errors import WiringError
    from pyid.identifier import OnlineIdentifier
    said = re.escape(f"Ts must be a sampling period > 0 [s], got {bad!r}")
    u = np.zeros(50)
    for who, err, call in (("discretise", DesignError, lambda: discretise(CTRL, bad)),
                           ("run", WiringError, lambda: run([], 1, bad, progress=False)),
                           ("identify", IdentificationError, lambda: identify(u, u, bad, CTRL, NOMINAL)),
                           ("OnlineIdentifier", IdentificationError, lambda: OnlineIdentifier(bad, CTRL, NOMINAL))):
        with pytest.raises(err, match=f"^{who}: {said}$"):
            call()


def test_a_sampling_period_as_a_0d_array_is_a_number_and_a_huge_int_is_refused():
    from pyid.checks import sampling_period
    assert sampling_period(np.array(2.5), "f", ValueError) == 2.5 and sampling_period(np.int64(3), "f", ValueError) == 3.0
    with pytest.raises(ValueError, match=r"^f: Ts must be a sampling period > 0 \[s\], got 1" + "0" * 19 + r"\.\.\. \(401 characters\)$"):
        sampling_period(10 ** 400, "f", ValueError)        # an OverflowError before
    assert discretise(CTRL, np.array(1.0)).Ts == 1.0


def test_a_writer_for_another_folder_or_scenario_is_refused(tmp_path):
    """run_experiment(sc_a, out_b, writer=ResultWriter(out_a, sc_b)) wrote sc_a's records into
    out_a, under sc_b's name and status (a probe's find); now refused before anything is
    written. A writer made for this run's folder and scenario (as the sweep makes it) runs."""
    import pyid
    from pyid.errors import ExperimentError
    from pyid.results import ResultWriter
    short = Path(__file__).resolve().parents[1] / "scenarios" / "short.yaml"
    sc = pyid.load_scenario(short)
    sc = sc.model_copy(update={"output": sc.output.model_copy(update={"figures": False})})
    other = sc.model_copy(update={"name": "other"})
    a, b = tmp_path / "a", tmp_path / "b"
    with pytest.raises(ExperimentError, match=rf"writer writes into {a}, not into out_dir {b}; "):
        pyid.run_experiment(sc, b, progress=False, writer=ResultWriter(a, sc))
    with pytest.raises(ExperimentError, match="writer was made for scenario 'other', not for this run's "
                                              "scenario 'short'"):
        pyid.run_experiment(sc, a, progress=False, writer=ResultWriter(a, other))
    with pytest.raises(ExperimentError, match="writer must be a pyid.results.ResultWriter, got str"):
        pyid.run_experiment(sc, a, progress=False, writer=str(a))
    assert not a.exists() and not b.exists()
    res = pyid.run_experiment(sc, a, progress=False, writer=ResultWriter(a, sc))
    assert len(res) == sc.estimations and (a / "status.txt").read_text().startswith("finished")
