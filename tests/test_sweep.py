"""Robustness sweeps on a Dask LocalCluster: completion, a failing variant, determinism."""
from pathlib import Path

import pandas as pd
import pytest
import yaml

from pyid.scenario import ScenarioError
from pyid.sweep import load_sweep, local_cluster, run_sweep, variant_values

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client
    with local_cluster(2) as cluster, Client(cluster) as c:
        yield c


def sweep_file(tmp_path, **extra):
    d = {"name": "t4", "scenario": str(ROOT / "scenarios" / "short.yaml"), "variants": 4, "seed": 9,
         "perturb": {"k": 0.2, "alpha": 0.1}, **extra}
    p = tmp_path / "sweep.yaml"
    p.write_text(yaml.safe_dump(d))
    return load_sweep(p)


def test_four_variants_complete_and_are_deterministic(tmp_path, client):
    spec = sweep_file(tmp_path)
    a = run_sweep(spec, tmp_path / "a", progress=False, client=client)
    b = run_sweep(spec, tmp_path / "b", progress=False, client=client)
    assert list(a["variant"]) == [0, 1, 2, 3] and (a["status"] == "ok").all()
    assert a["stable"].all()
    for f in ("sweep.png", "report.md", "sweep_summary.csv", "variants/0.json", "variants/3.json"):
        assert (tmp_path / "a" / f).exists(), f
    drop = ["wall_s"]
    pd.testing.assert_frame_equal(a.drop(columns=drop), b.drop(columns=drop))
    # the variants really differ, and they follow from (seed, i) alone
    assert a["param_k"].nunique() == 4
    assert variant_values(spec, {"k": 1.19e-3, "alpha": 700.0}, 2)["k"] == pytest.approx(a["param_k"][2])


def test_failing_variant_is_reported_while_others_complete(tmp_path, client):
    spec = sweep_file(tmp_path, overrides={1: {"E": 5.0e6}})      # exp() overflows in the FMU
    t = run_sweep(spec, tmp_path / "f", progress=False, client=client)
    assert list(t["status"]) == ["ok", "failed", "ok", "ok"]
    err = str(t["error"][1])
    assert err.startswith("OperatingPointError") and "CSTR.fmu" in err and "returned Error" in err
    report = (tmp_path / "f" / "report.md").read_text()
    assert "3 of 4" in report and "## Failed variants" in report
    # written as it finished, not only at the end
    assert len(pd.read_csv(tmp_path / "f" / "sweep.csv")) == 4


def test_bad_sweep_file(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump({"name": "x", "scenario": str(ROOT / "scenarios" / "short.yaml"),
                                 "variants": 2, "perturbation": {"k": 0.1}}))
    with pytest.raises(ScenarioError, match=r"unknown key 'perturbation'; did you mean 'perturb'\?"):
        load_sweep(p)


def test_killed_worker_loses_only_its_variant(tmp_path, client):
    d = yaml.safe_load((ROOT / "scenarios" / "heated_tank.yaml").read_text())
    d.update({"name": "crash", "horizon": 1000.0, "estimations": 1,
              "operating_point": {"y": 313.15, "u": 0.836, "allow_unreachable_setpoint": True,
                                  "tolerance": 0.5}})   # F +-5 % moves y(0) at the fixed u by ~0.1 K
    d["plant"]["fmu"] = str(ROOT / "fmus" / "vendor" / "FaultyTank.fmu")
    (tmp_path / "crash.yaml").write_text(yaml.safe_dump(d))
    p = tmp_path / "sweep.yaml"
    p.write_text(yaml.safe_dump({"name": "crash", "scenario": "crash.yaml", "variants": 3, "seed": 1,
                                 "perturb": {"F": 0.05},
                                 "overrides": {1: {"fail_time": 200.0, "fail_mode": 4.0}}}))
    t = run_sweep(load_sweep(p), tmp_path / "out", progress=False, client=client)
    assert list(t["status"]) == ["ok", "failed", "ok"]
    assert "KilledWorker" in t["error"][1]
