"""The bias study (pyid study), run with few seeds: files, statistics, determinism, errors."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pyid.scenario import load_scenario
from pyid.study import StudyError, run_study, summarise, write

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def paper():
    return load_scenario(ROOT / "scenarios" / "paper.yaml")


def test_study_with_two_seeds(paper, tmp_path):
    runs = run_study(paper, seeds=2, sigmas=(0.05,), progress=False)
    methods = runs["method"].unique()
    assert len(methods) == 6 and len(runs) == 2 * 6
    assert set(runs["seed"]) == {0, 1} and set(runs["sigma"]) == {0.05}
    summary = summarise(runs)
    for r in summary.itertuples():
        g = runs[(runs["method"] == r.method) & np.isfinite(runs["gain"])]
        assert r.runs == len(g) and r.failed == 2 - len(g)
        if len(g) == 2:
            assert np.isclose(r.gain_mean, g["gain"].mean()) and np.isclose(r.tau_sd, g["tau_s"].std(ddof=1))
    mod = summary[summary["method"] == "modified (n_R only)"].iloc[0]
    assert mod.runs == 2 and abs(mod.gain_error_pct_mean) < 10       # near the secant gain
    # the seeds differ: the two runs are not copies of each other
    g = runs[runs["method"] == "modified (n_R only)"]["gain"].to_numpy()
    assert g[0] != g[1]
    # determinism: seed 0 alone gives the same numbers
    again = run_study(paper, seeds=1, sigmas=(0.05,), progress=False)
    pd.testing.assert_frame_equal(again, runs[runs["seed"] == 0].reset_index(drop=True))
    write(tmp_path, paper, runs, summary, 2)
    for name in ("study_runs.csv", "study.csv", "study.md", "study.png"):
        assert (tmp_path / name).stat().st_size > 0
    md = (tmp_path / "study.md").read_text()
    assert all(m in md for m in methods)


@pytest.mark.parametrize("kw, match", [({"seeds": 0}, "seeds"), ({"sigmas": (0.0,)}, "sigma"),
                                       ({"estimations": 9}, "estimations")])
def test_study_settings_are_checked(paper, kw, match):
    with pytest.raises(StudyError, match=match):
        run_study(paper, **kw)
