"""The CSTR FMUs: open-loop agreement with an independent scipy integration, steady state,
FMI 3 vs FMI 2, tolerance pass-through, fmpy validation, checksums and the Modelica hash."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cstr_reference import rhs, simulate, steady_state
from pyid.plant import FMUPlant

ROOT = Path(__file__).resolve().parents[1]
FMU2, FMU3 = ROOT / "fmus" / "CSTR.fmu", ROOT / "fmus" / "CSTR_fmi3.fmu"
OUTS = ["c_A", "T", "T_CH", "q_CH"]
Q_OP = 1.5029395777648709e-6
# hold the steady flow, step down, command below 0 (closed valve), above 2.33 (open valve)
SEQ = [Q_OP] * 300 + [1.0e-6] * 400 + [-0.5e-6] * 300 + [3.0e-6] * 400 + [0.8e-6] * 200


def run_fmu(path, seq, tolerance=1e-10, dt=1.0):
    with FMUPlant(path, ["q_CH_cmd"], OUTS, tolerance=tolerance) as p:
        out = [p.get_outputs()]
        for q in seq:
            p.set_inputs([q])
            p.do_step(dt)
            out.append(p.get_outputs())
    return np.array(out)


@pytest.fixture(scope="module")
def fmi2_run():
    return run_fmu(FMU2, SEQ)


def test_steady_state_matches_method(fmi2_run):
    c_A, T, T_CH, q = fmi2_run[0]
    assert T == pytest.approx(303.15, abs=1e-12)
    assert c_A == pytest.approx(575, abs=1.0)          # docs/method.md section 1: c_A ~ 575 mol/m3
    assert T_CH == pytest.approx(301.3, abs=0.05)      # ~ 301.3 K
    assert q * 1e6 == pytest.approx(1.50, abs=0.005)   # ~ 1.50 cm3/s
    # the start values are derived, not typed: an independent root search gives the same
    c_ref, tch_ref, q_ref = steady_state(303.15)
    assert c_A == pytest.approx(c_ref, rel=1e-10)
    assert T_CH == pytest.approx(tch_ref, rel=1e-10)
    assert np.max(np.abs(rhs(0, [c_A, T, T_CH], q))) < 1e-9
    # holding the steady flow keeps the reactor at 303.15 K
    assert np.max(np.abs(fmi2_run[:300, 1] - 303.15)) < 1e-6
    # 306.15 K needs about 0.67 cm3/s
    assert steady_state(306.15)[2] == pytest.approx(0.67, abs=0.005)


def test_open_loop_matches_scipy(fmi2_run):
    ref = simulate(fmi2_run[0, :3], SEQ, 1.0)
    assert np.max(np.abs(fmi2_run[:, 1] - ref[:, 1])) < 1e-6      # T within 1e-6 K
    assert np.max(np.abs(fmi2_run[:, 2] - ref[:, 2])) < 1e-6      # T_CH within 1e-6 K
    assert np.max(np.abs(fmi2_run[:, 0] - ref[:, 0]) / ref[:, 0]) < 1e-8
    # saturation: the applied flow is clipped to [0, 2.33] cm3/s
    applied = fmi2_run[1:, 3]
    cmd = np.array(SEQ)
    assert np.allclose(applied, np.clip(cmd, 0.0, 2.33e-6), rtol=0, atol=1e-18)
    assert applied[800] == 0.0 and applied[1200] == pytest.approx(2.33e-6, abs=1e-18)


def test_fmi3_agrees_with_fmi2(fmi2_run):
    out3 = run_fmu(FMU3, SEQ)
    assert np.max(np.abs(out3 - fmi2_run)[:, 1:3]) < 1e-9
    assert np.max(np.abs(out3[:, 0] - fmi2_run[:, 0])) < 1e-7


def test_tolerance_reaches_the_solver():
    # at 1 s communication steps the solver's substeps are short anyway; at 100 s its
    # error control (setupExperiment tolerance) decides the accuracy
    seq = [1.0e-6] * 10 + [-0.5e-6] * 5
    loose = run_fmu(FMU2, seq, tolerance=1e-3, dt=100.0)
    tight = run_fmu(FMU2, seq, tolerance=1e-10, dt=100.0)
    ref = simulate(tight[0, :3], seq, 100.0)
    err_loose = np.max(np.abs(loose[:, 1] - ref[:, 1]))
    err_tight = np.max(np.abs(tight[:, 1] - ref[:, 1]))
    assert err_loose > 100 * err_tight


@pytest.mark.parametrize("fmu", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_fmpy_validate(fmu):
    out = subprocess.run([sys.executable, "-m", "fmpy.cli", "validate", str(fmu)],
                         capture_output=True, text=True)
    assert out.returncode == 0 and "No problems found" in out.stdout, out.stdout + out.stderr


def test_committed_fmus_match_manifest():
    sys.path.insert(0, str(ROOT / "tools"))
    import fmu as pipeline
    assert pipeline.verify() == []


def test_rebuild_from_sources_reproduces_sha256():
    """make test rebuilds the FMUs from the committed sources in a temporary folder."""
    sys.path.insert(0, str(ROOT / "tools"))
    import fmu as pipeline
    assert pipeline.rebuild_matches() == []


def test_model_edit_without_regenerated_sources_fails(tmp_path, monkeypatch):
    sys.path.insert(0, str(ROOT / "tools"))
    import fmu as pipeline
    edited = tmp_path / "modelica"
    shutil.copytree(ROOT / "modelica", edited)
    pkg = edited / "CSTRLab" / "package.mo"
    pkg.write_text(pkg.read_text().replace("alpha(unit = \"W/(m2.K)\") = 700", "alpha(unit = \"W/(m2.K)\") = 710"))
    monkeypatch.setattr(pipeline, "MODELICA", edited)
    problems = pipeline.verify()
    assert len(problems) == 1 and "make fmu-sources fmu" in problems[0]


def test_manifest_records_provenance():
    man = json.loads((ROOT / "fmus" / "MANIFEST.json").read_text())
    assert man["rumoca"] == {"version": "0.10.2", "features": "rumoca/fmi"}
    for key in ("gcc", "cmake", "fmpy"):
        assert man["tools"][key]
    for name in ("CSTR.fmu", "CSTR_fmi3.fmu"):
        assert len(man["fmus"][name]["sha256"]) == 64
        assert len(man["fmus"][name]["sources_sha256"]) == 64
