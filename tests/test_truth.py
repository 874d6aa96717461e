"""Truth checks of the identification, independent of the identifier (issue 13).

* On the FMU: the large-signal (secant) gain of the set-point step, from the two steady states of
  the plant (the FMU's Model Exchange root search at y_op and at the set point,
  :func:`pyid.linearize.linearise` ``.op.u``), against the DC gain of the models identified in
  estimations 2 and 3 of the paper scenario (docs/method.md eqs. 12-14): within 2 %.
* On a linear third-order plant (the sampled loop of :mod:`pyid.model_loop`, no FMU): the
  identified first-order model's DC gain within 1 % of the plant's b(0)/a(0).
"""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pyid import poly
from pyid.controller import discretise
from pyid.design import lq_design
from pyid.linearize import linearise
from pyid.model_loop import simulate_loop
from pyid.plant import Signal
from pyid.results import parse_poly
from pyid.scenario import load_scenario
from pyid.yk import Model, identify

ROOT = Path(__file__).resolve().parents[1]


def _dc_gain(num, den) -> float:
    return float(num[-1] / den[-1])


def test_identified_gain_matches_the_fmu_secant_gain(paper_run):
    sc = load_scenario(ROOT / "scenarios" / "paper.yaml")
    inp = Signal(sc.plant.input.name, sc.plant.input.scale, sc.plant.input.offset)
    out = Signal(sc.plant.output.name, sc.plant.output.scale, sc.plant.output.offset)
    y0 = sc.operating_point.y
    y1 = sc.setpoint[-1].value
    u0 = linearise(sc.fmu_path, inp, out, y0, sc.plant.start_values, u_range=sc.plant.input.range).op.u
    u1 = linearise(sc.fmu_path, inp, out, y1, sc.plant.start_values, u_range=sc.plant.input.range).op.u
    K_secant = (y1 - y0) / (u1 - u0)
    assert -3.7 < K_secant < -3.5                   # the calibrated reactor (README: -3.614)
    s = pd.read_csv(paper_run / "summary.csv")
    for i in (2, 3):
        row = s[s["estimation"] == i].iloc[0]
        K = _dc_gain(parse_poly(row["model_num"]), parse_poly(row["model_den"]))
        assert abs(K / K_secant - 1) < 0.02, (i, K, K_secant)


@pytest.mark.parametrize("seed", [1, 2])
def test_first_order_model_of_a_third_order_plant_has_its_dc_gain(seed):
    """K = -3.6 with poles at 1/300, 1/40 and 1/15 1/s (a first-order model cannot fit it);
    the loop of an LQ controller designed from a first-order nominal model 40 % off, a 3 K step,
    white measurement noise sigma = 0.02; the identified first-order model keeps the DC gain."""
    K, poles = -3.6, [-1 / 300, -1 / 40, -1 / 15]
    a = poly.from_roots(poles).real
    b = np.array([K * a[-1]])
    assert abs(_dc_gain(b, a) - K) < 1e-12
    Ts, N = 1.0, 4000
    nominal = Model.of([1.0, 1 / 250], [0.6 * K / 250])     # gain 40 % low, tau 250 s
    ctrl = lq_design(nominal.a, nominal.b, 1.0, 1e6, -0.003)
    r = np.where(np.arange(N) * Ts >= 100, 3.0, 0.0)
    noise = np.random.default_rng(seed).normal(0.0, 0.02, N)
    rec = simulate_loop(a, b, discretise(ctrl, Ts, -1.5, 0.8), r, Ts, noise=noise)
    ident = identify(rec.u, rec.y_meas, Ts, ctrl, nominal, iterations=10)
    m = ident.model
    assert poly.degree(m.a) == 1
    assert abs(_dc_gain(m.b, m.a) / K - 1) < 0.01, _dc_gain(m.b, m.a)
    # and the check can fail: the nominal model's gain is 40 % off
    assert abs(_dc_gain(nominal.b, nominal.a) / K - 1) > 0.3
