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
    assert "estimation_1/plant_loop.csv" in msg and "t = 777" in msg and "signal 'y'" in msg
    assert "band 1e-06 + 1e-09*|golden|" in msg


def test_summary_drift_is_reported(short_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(short_run, run)
    s = pd.read_csv(run / "summary.csv")
    s.loc[0, "J_delta"] *= 1.01
    s.to_csv(run / "summary.csv", index=False)
    problems = golden.compare(run, "short")
    assert any("summary.csv: first divergence at estimation = 1, signal 'J_delta'" in p for p in problems)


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
