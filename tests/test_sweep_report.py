"""The sweep report's scatter figure: what it shows of the table, and that a figure drafted from
part of the rows (while the last variants run) ends as the same file as a fresh drawing."""
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from pyid import sweep_report as sr

SPEC = SimpleNamespace(name="t", scenario="x.yaml", variants=8, seed=1, records=False,
                       perturb={"k": 0.1, "alpha": 0.1})


def table(n=8, failed=(5,), unstable=(2,), never_settled=(3,)):
    rng = np.random.default_rng(n)
    rows = []
    for i in range(n):
        ok = i not in failed
        rows.append({"variant": i, "status": "ok" if ok else "failed", "stable": ok and i not in unstable,
                     "settled": ok and i not in never_settled,
                     "param_k": 1.19e-3 * (1 + rng.uniform(-0.1, 0.1)),
                     "param_alpha": 700 * (1 + rng.uniform(-0.1, 0.1)),
                     "overshoot_pct": rng.uniform(0, 5) if ok else np.nan,
                     "settling_time_s": (np.inf if i in never_settled else rng.uniform(300, 900)) if ok else np.nan,
                     "J_delta": rng.uniform(0.1, 2) if ok else np.nan, "paper_shape": ok,
                     "error": "" if ok else "PlantError: boom"})
    return pd.DataFrame(rows)


def test_each_point_of_the_scatter_is_its_variants_value_in_its_kind():
    t = table()
    sc = sr._scatter_figure(SPEC, sr._scatter_data(SPEC, t))
    assert set(sc.lines) == {(m, p) for m, _ in sr.METRICS for p in ("param_k", "param_alpha")}
    for (metric, p), lines in sc.lines.items():
        got = {kind: [tuple(map(float, xy)) for xy in zip(*line.get_data())] for kind, line in lines.items()}
        want = {"stabilised": [], "not stabilised": [], "inf": [], "failed": []}
        for r in t.itertuples():
            v, x = getattr(r, metric), getattr(r, p)
            if r.status != "ok":
                want["failed"].append((x, 0.03))           # at the panel's bottom edge
            elif np.isinf(v):
                want["inf"].append((x, 0.97))              # at its top edge
            else:
                want["stabilised" if r.stable else "not stabilised"].append((x, v))
        assert got == want, (metric, p)
    # the never-settled variant is an inf only in the settling time
    assert len(sc.lines["settling_time_s", "param_k"]["inf"].get_xdata()) == 1
    assert len(sc.lines["overshoot_pct", "param_k"]["inf"].get_xdata()) == 0


def _png(tmp_path, name, t, draft=None):
    out = tmp_path / name
    out.mkdir()
    sr.write_report(out, SPEC, t, draft=draft)
    return (out / "scatter.png").read_bytes(), (out / "report.md").read_text()


def _records(out, t, nominal=True):
    """variants/<i>.npz of the variants that ran: a step response each (the not-stabilised one
    oscillates), and the nominal run's."""
    (out / "variants").mkdir(parents=True)
    tt = np.linspace(0, 3000, 400)
    for r in t.itertuples():
        if r.status == "ok":
            g = 1 + 0.1 * r.variant
            y = 10 * g * (1 - np.exp(-tt / 400)) + (0 if r.stable else 3 * np.sin(tt / 50))
            np.savez(out / "variants" / f"{r.variant}.npz", t=tt, r=np.full_like(tt, 10), y=y, u=-y / g)
    if nominal:
        y = 10 * (1 - np.exp(-tt / 380))
        np.savez(out / "variants" / "nominal.npz", t=tt, r=np.full_like(tt, 10), y=y, u=-y)
    return {"status": "ok", "overshoot_pct": 0.5, "settling_time_s": 700.0, "J_delta": 1.0, "stable": True}


@pytest.mark.parametrize("part", [[0, 1, 2, 3, 4, 6, 7],           # the last one still running
                                  [0, 1],                           # most still running
                                  [0, 1, 2, 3, 4],                  # the failed one not yet in
                                  [5]])                             # only the failed one: no finite value
def test_a_figure_drafted_from_part_of_the_rows_ends_as_the_fresh_file(tmp_path, part):
    t = table()
    fresh, fresh_md = _png(tmp_path, "fresh", t)
    draft = sr.draft_report(tmp_path, SPEC, t.iloc[part].reset_index(drop=True)).scatter
    assert draft is not None
    # its axes are reused unless the final rows change the layout (a panel without any finite
    # value gets no ticks and a note)
    assert (draft.layout == sr._layout(sr._scatter_data(SPEC, t))) == (part != [5])
    draft = sr.ReportDraft(scatter=draft)
    drafted, drafted_md = _png(tmp_path, "drafted", t, draft)
    assert drafted == fresh and drafted_md == fresh_md
    # and a draft changes what is drawn: the points come from the final table
    other, _ = _png(tmp_path, "other", t.assign(J_delta=t["J_delta"] * 1.5))
    assert other != fresh


def test_a_draft_of_no_row_or_without_parameters_has_no_figure(tmp_path):
    assert sr.draft_report(tmp_path, SPEC, pd.DataFrame()) == sr.ReportDraft()
    t = table().drop(columns=["param_k", "param_alpha"])
    assert sr.draft_report(tmp_path, SPEC, t).scatter is None


REC = SimpleNamespace(**{**vars(SPEC), "records": True})


def test_the_envelope_bands_are_the_variants_min_max_and_the_unstable_one_is_drawn_alone(tmp_path):
    t = table()
    nominal = _records(tmp_path, t)
    env = sr._envelope_figure(REC, sr._envelope_data(tmp_path, t, nominal))
    ran = [r.variant for r in t.itertuples() if r.status == "ok"]
    tt = np.linspace(0, 3000, 400)
    ys = np.array([10 * (1 + 0.1 * i) * (1 - np.exp(-tt / 400)) + (0 if i != 2 else 3 * np.sin(tt / 50))
                   for i in ran])
    y_ax = env.axes[0]
    band = y_ax.collections[0].get_paths()[0].vertices     # fill_between: the lower edge, then the upper
    assert np.allclose(band[1:401, 1], ys.min(0)) and np.allclose(band[402:802, 1][::-1], ys.max(0))
    assert f"min–max of {len(ran)} variants" == y_ax.collections[0].get_label()
    red = [ln for ln in y_ax.lines if ln.get_color() == "tab:red"]
    assert len(red) == 1 and np.allclose(red[0].get_ydata(), ys[ran.index(2)])
    black = [ln for ln in y_ax.lines if ln.get_color() == "k"]
    assert len(black) == 1 and np.allclose(black[0].get_ydata(), 10 * (1 - np.exp(-tt / 380)))


@pytest.mark.parametrize("part, nominal_first", [([0, 1, 2, 3, 4, 6, 7], True), ([0, 1], False),
                                                  ([0, 1, 3], True)])
def test_an_envelope_drafted_from_part_of_the_records_ends_as_the_fresh_file(tmp_path, part, nominal_first):
    t = table()
    files = {}
    for name in ("fresh", "drafted"):
        out = tmp_path / name
        nominal = _records(out, t)
        draft = None
        if name == "drafted":
            draft = sr.draft_report(out, REC, t.iloc[part].reset_index(drop=True),
                                    nominal if nominal_first else None)
            assert draft.envelope is not None and draft.scatter is not None
        sr.write_report(out, REC, t, nominal, draft=draft)
        files[name] = [(out / f).read_bytes() for f in ("envelope.png", "scatter.png", "report.md")]
    assert files["drafted"] == files["fresh"]
