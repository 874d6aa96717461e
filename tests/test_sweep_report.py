"""The sweep report's figures: what the scatter shows of the table, and the envelope of the
records."""
from types import SimpleNamespace

import numpy as np
import pandas as pd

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
    _, lines_of = sr._scatter_figure(SPEC, sr._scatter_data(SPEC, t))
    assert set(lines_of) == {(m, p) for m, _ in sr.METRICS for p in ("param_k", "param_alpha")}
    for (metric, p), lines in lines_of.items():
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
    assert len(lines_of["settling_time_s", "param_k"]["inf"].get_xdata()) == 1
    assert len(lines_of["overshoot_pct", "param_k"]["inf"].get_xdata()) == 0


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


REC = SimpleNamespace(**{**vars(SPEC), "records": True})


def test_the_envelope_bands_are_the_variants_min_max_and_the_unstable_one_is_drawn_alone(tmp_path):
    t = table()
    nominal = _records(tmp_path, t)
    fig = sr._envelope_figure(REC, sr._envelope_data(tmp_path, t, nominal))
    ran = [r.variant for r in t.itertuples() if r.status == "ok"]
    tt = np.linspace(0, 3000, 400)
    ys = np.array([10 * (1 + 0.1 * i) * (1 - np.exp(-tt / 400)) + (0 if i != 2 else 3 * np.sin(tt / 50))
                   for i in ran])
    y_ax = fig.axes[0]
    band = y_ax.collections[0].get_paths()[0].vertices     # fill_between: the lower edge, then the upper
    assert np.allclose(band[1:401, 1], ys.min(0)) and np.allclose(band[402:802, 1][::-1], ys.max(0))
    assert f"min–max of {len(ran)} variants" == y_ax.collections[0].get_label()
    red = [ln for ln in y_ax.lines if ln.get_color() == "tab:red"]
    assert len(red) == 1 and np.allclose(red[0].get_ydata(), ys[ran.index(2)])
    black = [ln for ln in y_ax.lines if ln.get_color() == "k"]
    assert len(black) == 1 and np.allclose(black[0].get_ydata(), 10 * (1 - np.exp(-tt / 380)))


def test_the_report_names_its_figures_and_a_changed_value_changes_the_scatter(tmp_path):
    t = table()
    files = {}
    for name, tab in (("a", t), ("b", t.assign(J_delta=t["J_delta"] * 1.5))):
        out = tmp_path / name
        nominal = _records(out, tab)
        sr.write_report(out, REC, tab, nominal)
        files[name] = {f: (out / f).read_bytes() for f in ("envelope.png", "scatter.png", "report.md")}
    md = files["a"]["report.md"].decode()
    assert "![envelope](envelope.png)" in md and "![scatter](scatter.png)" in md and "## Failed variants" in md
    assert files["a"]["envelope.png"] == files["b"]["envelope.png"]       # J^Δ is not in it
    assert files["a"]["scatter.png"] != files["b"]["scatter.png"] and files["a"]["report.md"] != files["b"]["report.md"]


def test_the_report_lists_the_overrides(tmp_path):
    """A sweep of overrides only said "parameters perturbed uniformly: none" and nothing else."""
    spec = SimpleNamespace(**{**vars(SPEC), "perturb": {},
                              "overrides": {1: {"A": [[-0.004, 0.0], [0.0, -1.0]]}, 0: {"k": 0.0012}}})
    sr.write_report(tmp_path, spec, table(), None)
    md = (tmp_path / "report.md").read_text()
    assert ("parameters perturbed uniformly: none; overrides (start values set per variant): "
            "variant 0: k = 0.0012; variant 1: A = [[-0.004, 0.0], [0.0, -1.0]]") in md
    sr.write_report(tmp_path, SPEC, table(), None)           # none: nothing said
    assert "overrides" not in (tmp_path / "report.md").read_text()


def _pixels(path):
    from PIL import Image
    with Image.open(path) as im:
        return np.asarray(im.convert("RGBA"))


def _variants(t, keep):
    return t[t["variant"].isin(keep)].reset_index(drop=True)


def test_scatter_drawn_from_a_draft_of_part_of_the_table_is_pixel_for_pixel_a_new_one(tmp_path):
    """The sweep draws scatter.png once before its last results (sweep_report.scatter_draft)
    and moves the points at the end: the figure must be that of a new drawing of the whole
    table, its axes rescaled to the new points, whatever the draft held."""
    t = table(12, failed=(5, 9), unstable=(2,), never_settled=(3, 7))
    t.loc[11, "J_delta"] = 40.0                  # the last result stretches one panel's y axis
    t.loc[10, "param_k"] *= 1.3                  # and one column's x axis
    cases = {"all but the last two": _variants(t, range(10)),
             "only the first": _variants(t, [0]),
             "one of each kind but the extremes": _variants(t, [0, 2, 3, 5])}
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    assert sr._scatter(fresh, SPEC, t)
    want = _pixels(fresh / "scatter.png")
    for what, part in cases.items():
        out = tmp_path / what.replace(" ", "_")
        out.mkdir()
        draft = sr.scatter_draft(SPEC, part)
        assert draft is not None and sr._moved(draft, SPEC, sr._scatter_data(SPEC, t)) is not None, what
        assert sr._scatter(out, SPEC, t, draft)
        got = _pixels(out / "scatter.png")
        assert got.shape == want.shape and (got != want).any(axis=-1).sum() == 0, what
    # and the check can fail: the draft's figure, not moved, differs from the new one
    stale = tmp_path / "stale"
    stale.mkdir()
    sr.scatter_draft(SPEC, cases["all but the last two"])[0].savefig(stale / "scatter.png", dpi=100)
    assert (_pixels(stale / "scatter.png") != want).any()


def test_a_draft_whose_panels_differ_is_not_used():
    """A panel without a finite value in the draft (its text "no finite value", no y ticks)
    that has one at the end: the figure is drawn anew, not moved."""
    t = table(6, failed=(0, 1), unstable=(), never_settled=())
    draft = sr.scatter_draft(SPEC, _variants(t, [0, 1]))      # only failed variants so far
    assert draft is not None
    assert sr._moved(draft, SPEC, sr._scatter_data(SPEC, t)) is None
    assert sr.scatter_draft(SPEC, t.iloc[:0]) is None          # nothing to plot yet
