"""Golden results: runs stay within their bands; drift and tampering are reported precisely."""
import json
import shutil
import sys
from pathlib import Path

import pandas as pd
import pytest

from pyid import golden

ROOT = Path(__file__).resolve().parents[1]


def test_paper_within_golden_bands(paper_run):
    assert golden.compare(paper_run, "paper") == []


def test_short_within_golden_bands(short_run):
    assert golden.compare(short_run, "short") == []


def test_saturation_within_golden_bands(saturation_run):
    assert golden.compare(saturation_run, "saturation") == []


def test_saturation_scenario_closes_the_valve(saturation_run):
    """The third golden scenario pins saturation and anti-windup on the FMU only if the valve
    really sits on its limit for a good part of the first record (and not in the second)."""
    lo = 0.0                                            # plant.input.range of saturation.yaml
    u1 = pd.read_csv(saturation_run / "estimation_1" / "plant_loop.csv")["u"]
    u2 = pd.read_csv(saturation_run / "estimation_2" / "plant_loop.csv")["u"]
    assert 0.2 <= float((u1 <= lo + 1e-12).mean()) <= 0.4
    assert float((u2 <= lo + 1e-12).mean()) == 0.0


def _copy(run, tmp_path):
    d = tmp_path / "run"
    shutil.copytree(run, d)
    return d


def _scale_cell(path, row, col, factor, coef=None):
    """Multiply one written number (or one coefficient of a written polynomial) by ``factor``."""
    df = pd.read_csv(path, dtype=str, keep_default_na=False)
    c = [float(x) for x in df.loc[row, col].split()]
    for j in (range(len(c)) if coef is None else [coef]):
        c[j] *= factor
    df.loc[row, col] = " ".join(f"{x:.10g}" for x in c)
    df.to_csv(path, index=False)


@pytest.mark.parametrize("file, row, col, coef, where", [
    ("summary.csv", 1, "model_num", 0, "row 2 (estimation = 2), column 'model_num'"),
    ("summary.csv", 0, "model_den", 1, "row 1 (estimation = 1), column 'model_den'"),
    ("summary.csv", 1, "controller_num", 1, "row 2 (estimation = 2), column 'controller_num'"),
    ("summary.csv", 2, "m2", 2, "row 3 (estimation = 3), column 'm2'"),
    ("summary.csv", 2, "predicted_settling_time_s", None,
     "row 3 (estimation = 3), column 'predicted_settling_time_s'"),
    ("iterations.csv", 13, "model_num", 0,
     "row 14 (estimation = 2, iteration = 4), column 'model_num'"),
    ("iterations.csv", 4, "m3m4", 3, "row 5 (estimation = 1, iteration = 5), column 'm3m4'"),
    ("comparison.csv", 3, "model_den", 1,
     "row 4 (estimation = 1, scheme = direct output error (PEM, from ARX)), column 'model_den'"),
    ("comparison.csv", 0, "gain", None,
     "row 1 (estimation = 1, scheme = modified (n_R only)), column 'gain'"),
])
def test_written_coefficient_off_by_one_percent_fails(paper_run, tmp_path, file, row, col, coef,
                                                      where):
    run = _copy(paper_run, tmp_path)
    _scale_cell(run / file, row, col, 1.01, coef)
    problems = golden.compare(run, "paper")
    assert len(problems) == 1, problems
    assert problems[0].startswith(f"{run / file}: first divergence at {where}: ")


def test_flags_and_text_are_exact(paper_run, tmp_path):
    run = _copy(paper_run, tmp_path)
    s = pd.read_csv(run / "summary.csv", dtype=str, keep_default_na=False)
    s.loc[2, "plant_loop_converged"] = "False"
    s.loc[0, "start_method"] = "settled"
    s.to_csv(run / "summary.csv", index=False)
    c = pd.read_csv(run / "comparison.csv", dtype=str, keep_default_na=False)
    c.loc[1, "note"] = c.loc[1, "note"] + " "
    c.to_csv(run / "comparison.csv", index=False)
    problems = golden.compare(run, "paper")
    assert len(problems) == 3, problems
    assert "row 3 (estimation = 3), column 'plant_loop_converged': 'False' vs golden 'True' (exact)" in problems[0]
    assert "row 1 (estimation = 1), column 'start_method'" in problems[1]
    assert "comparison.csv: first divergence at row 2" in problems[2] and "column 'note'" in problems[2]


def test_every_column_needs_a_band(paper_run, tmp_path):
    g = tmp_path / "golden"
    shutil.copytree(golden.golden_dir(), g)
    bands = json.loads((g / "bands.json").read_text())
    del bands["columns"]["iterations.csv"]["excitation"]
    (g / "bands.json").write_text(json.dumps(bands))
    problems = golden.compare(paper_run, "paper", golden=g)
    assert problems == [f"{paper_run / 'iterations.csv'}: column 'excitation' has no band in "
                        "bands.json (every column of iterations.csv is compared: give it a band "
                        "or \"exact\")"]


def test_a_new_column_is_a_divergence(short_run, tmp_path):
    run = _copy(short_run, tmp_path)
    s = pd.read_csv(run / "summary.csv")
    s["extra"] = 1
    s.to_csv(run / "summary.csv", index=False)
    problems = golden.compare(run, "short")
    assert len(problems) == 1 and "summary.csv: columns" in problems[0]


def _run_saturation(tmp_path):
    from pyid.experiment import run_experiment
    from pyid.scenario import load_scenario
    out = tmp_path / "saturation"
    run_experiment(load_scenario(ROOT / "scenarios" / "saturation.yaml"), out, progress=False)
    return out


def test_anti_windup_roots_off_by_one_percent_fail(tmp_path, monkeypatch):
    """The roots of A(z) act only while the valve saturates: the saturation scenario pins them
    (a 1 % change of the continuous roots lambda, A's roots exp(1.01 lambda Ts))."""
    import numpy as np
    from pyid import controller, experiment
    real = controller.discretise

    def shifted(ctrl, Ts, u_min=-np.inf, u_max=np.inf, aw_roots=None):
        return real(ctrl, Ts, u_min, u_max, aw_roots=1.01 * np.roots(ctrl.m2))
    monkeypatch.setattr(experiment, "discretise", shifted)
    out = _run_saturation(tmp_path)
    problems = golden.compare(out, "saturation")
    assert any(p.startswith(f"{out / 'summary.csv'}: first divergence at row 1 (estimation = 1), "
                            "column 'J_delta'") for p in problems), problems
    assert any(p.startswith(f"{out / 'estimation_1' / 'plant_loop.csv'}: first divergence at row ")
               and "column 'u'" in p for p in problems), problems


def test_standard_scheme_passes_changed_fail(tmp_path, monkeypatch):
    """10 -> 2 passes of the standard scheme (the comparison table of every record).

    The scheme's fixed point is reached by pass 3 on this record: passes 3..9 give the model of
    10 passes within 1e-8 relative (no change of results, so no golden check can see it); 2
    passes move its denominator by 2.8e-6 relative, outside the 1e-6 band of the coefficients."""
    import functools
    from pyid import experiment, standard_yk
    monkeypatch.setattr(experiment, "identify_standard",
                        functools.partial(standard_yk.identify_standard, passes=2))
    out = _run_saturation(tmp_path)
    problems = golden.compare(out, "saturation")
    assert problems and all(p.startswith(f"{out / 'comparison.csv'}: ") for p in problems), problems
    assert any("row 8 (estimation = 2, scheme = standard (R order 3, balanced truncation)), "
               "column 'model_den'" in p for p in problems), problems


def test_drift_names_file_time_signal_value_and_band(short_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(short_run, run)
    f = run / "estimation_1" / "plant_loop.csv"
    df = pd.read_csv(f)
    df.loc[df["t"] == 777.0, "y"] += 1e-4
    df.to_csv(f, index=False)
    problems = golden.compare(run, "short")
    assert len(problems) == 1
    msg = problems[0]
    assert "estimation_1/plant_loop.csv" in msg and "t = 777" in msg and "column 'y'" in msg
    assert "band 1e-06 + 1e-09*|golden|" in msg and "1 rows outside the band" in msg


def test_summary_drift_is_reported(short_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(short_run, run)
    s = pd.read_csv(run / "summary.csv")
    s.loc[0, "J_delta"] *= 1.01
    s.to_csv(run / "summary.csv", index=False)
    problems = golden.compare(run, "short")
    assert any("summary.csv: first divergence at row 1 (estimation = 1), column 'J_delta'" in p
               for p in problems)


def test_tampered_golden_file_is_detected(short_run, tmp_path, monkeypatch):
    fake = tmp_path / "golden"
    shutil.copytree(golden.GOLDEN, fake)
    p = fake / "short" / "summary.csv"
    p.write_text(p.read_text().replace("1,", "1, ", 1))
    monkeypatch.setattr(golden, "GOLDEN", fake)
    problems = golden.compare(short_run, "short")
    assert any("does not match its manifest sha256" in m for m in problems)


def test_bless_records_reason(short_run, tmp_path, monkeypatch):
    fake = tmp_path / "golden"
    shutil.copytree(golden.GOLDEN, fake)
    monkeypatch.setattr(golden, "GOLDEN", fake)
    with pytest.raises(ValueError, match="needs a reason"):
        golden.bless(short_run, "short", " ")
    golden.bless(short_run, "short", "test: re-bless unchanged results")
    man = json.loads((fake / "MANIFEST.json").read_text())
    assert man["short"]["reason"] == "test: re-bless unchanged results"
    assert set(man["short"]["files"]) == set(golden.golden_files(short_run))
    assert golden.compare(short_run, "short") == []


def test_changed_fmu_fails_with_its_name(tmp_path, monkeypatch):
    sys.path.insert(0, str(ROOT / "tools"))
    import fmu as pipeline
    fake = tmp_path / "fmus"
    shutil.copytree(ROOT / "fmus", fake)
    data = bytearray((fake / "vendor" / "HeatedTank.fmu").read_bytes())
    data[-30] ^= 0xFF
    (fake / "vendor" / "HeatedTank.fmu").write_bytes(bytes(data))
    monkeypatch.setattr(pipeline, "FMUS", fake)
    problems = pipeline.verify()
    assert len(problems) == 1 and problems[0].startswith("fmus/vendor/HeatedTank.fmu: sha256")
