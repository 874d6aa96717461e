"""Vendor FMUs swapped in by scenario only; faults of a plant FMU end in clear errors."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from pyid.cosim import RunError
from pyid.design import Controller, DesignError, check_factors
from pyid.experiment import nominal_model, run_experiment
from pyid.plant import PlantError
from pyid.results import parse_poly
from pyid.scenario import load_scenario
from pyid.yk import ExcitationError

ROOT = Path(__file__).resolve().parents[1]
SC = ROOT / "scenarios"


def scenario_file(tmp_path, base: str, name: str | None = None, **changes):
    d = yaml.safe_load((SC / base).read_text())
    d["name"] = name or d["name"]
    d["plant"]["fmu"] = str((SC / d["plant"]["fmu"]).resolve())
    for key, value in changes.items():
        node = d
        *path, last = key.split(".")
        for p in path:
            node = node.setdefault(p, {})
        node[last] = value
    p = tmp_path / f"{d['name']}.yaml"
    p.write_text(yaml.safe_dump(d))
    return load_scenario(p)


def models(out):
    s = pd.read_csv(out / "summary.csv")
    return [np.r_[parse_poly(a)[1:], parse_poly(b)] for a, b in zip(s["model_den"], s["model_num"])]


def test_vendor_reactor_identifies_like_our_fmu(tmp_path):
    run_experiment(scenario_file(tmp_path, "vendor_reactor.yaml"), tmp_path / "vendor", progress=False)
    ours = scenario_file(tmp_path, "vendor_reactor.yaml", name="ours", **{
        "plant.fmu": str(ROOT / "fmus" / "CSTR.fmu"), "plant.input": {"name": "q_CH_cmd", "scale": 1e-6,
                                                                       "range": [0.0, 2.33]},
        "plant.output": {"name": "T"}, "plant.monitor": [{"name": "q_CH", "scale": 1e-6}]})
    run_experiment(ours, tmp_path / "ours", progress=False)
    for mv, mo in zip(models(tmp_path / "vendor"), models(tmp_path / "ours")):
        assert np.max(np.abs(mv - mo) / np.abs(mo)) < 1e-4
    # the vendor FMU's units were converted: the record is in K and cm3/s
    rec = pd.read_csv(tmp_path / "vendor" / "estimation_1" / "plant_loop.csv")
    assert rec["y"].iloc[0] == pytest.approx(303.15, abs=1e-9)
    assert rec["u"].iloc[0] == pytest.approx(1.50294, abs=1e-4)


def test_heated_tank_other_plant(tmp_path):
    sc = load_scenario(SC / "heated_tank.yaml")
    model0, u_op = nominal_model(sc)
    assert u_op == pytest.approx(0.836, abs=1e-6)           # steady-state search on the CS FMU
    run_experiment(sc, tmp_path, progress=False)
    a0, b0 = models(tmp_path)[-1]
    gain, tau = b0 / a0, 1 / a0
    assert gain == pytest.approx(1e3 / (1000 * 4180 * 1e-5), rel=0.05)   # 23.9 K/kW, positive
    assert tau == pytest.approx(1000 + 60, rel=0.15)                     # V/F plus sensor lag
    it = pd.read_csv(tmp_path / "iterations.csv")
    assert it.groupby("estimation")["nR_rel"].last().max() < 1e-6


@pytest.mark.parametrize("mode,pattern", [(1, r"returned Error"), (2, r"returned Discard"),
                                          (3, r"output 'T_s' is nan")])
def test_faulty_fmu_mid_run(tmp_path, mode, pattern):
    sc = scenario_file(tmp_path, "heated_tank.yaml", **{
        "plant.fmu": str(ROOT / "fmus" / "vendor" / "FaultyTank.fmu"),
        "plant.start_values": {"fail_time": 500.0, "fail_mode": float(mode)},
        "operating_point.u": 0.836, "operating_point.allow_unreachable_setpoint": True})
    out = tmp_path / "out"
    with pytest.raises(RunError, match=pattern) as ei:
        run_experiment(sc, out, progress=False)
    assert 500 <= ei.value.step <= 501
    rec = pd.read_csv(out / "estimation_1" / "plant_loop.csv")
    assert len(rec) == ei.value.step + (0 if mode == 3 else 1)
    assert (out / "status.txt").read_text().startswith("failed: estimation 1")


def test_unknown_variable_in_scenario(tmp_path):
    sc = scenario_file(tmp_path, "heated_tank.yaml", **{"plant.output": {"name": "Ts"}})
    with pytest.raises(PlantError, match=r"output variable 'Ts' not found in the FMU; close matches: T_s"):
        run_experiment(sc, tmp_path / "o", progress=False)


def test_unexcited_record_through_a_scenario(tmp_path):
    sc = scenario_file(tmp_path, "heated_tank.yaml", setpoint=[{"time": 0.0, "value": 313.15}],
                       estimations=1)
    with pytest.raises(ExcitationError, match="no useful excitation"):
        run_experiment(sc, tmp_path / "o", progress=False)
    status = (tmp_path / "o" / "status.txt").read_text()
    assert status.startswith("failed: estimation 1: record has no useful excitation")
    assert len(pd.read_csv(tmp_path / "o" / "estimation_1" / "plant_loop.csv")) == 4000


def test_controller_that_does_not_stabilise_the_model():
    a, b = np.array([1.0, 0.003]), np.array([-0.01])
    bad = Controller(p=np.array([1.0, 0.0, 0.0]), q=np.array([0.5, 0.01]), m1=np.array([1.0, 0.003]),
                     m2=np.polydiv(np.polyadd(np.polymul(a, [1, 0, 0]), np.polymul(b, [0.5, 0.01])),
                                   [1.0, 0.003])[0], mu=1.0, phi=1.0, observer=(-0.003,))
    with pytest.raises(DesignError, match="(Bezout identity|not Hurwitz)"):
        check_factors(a, b, bad)
