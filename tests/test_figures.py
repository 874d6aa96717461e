"""The report's figures from the worker process: all on disk when the run returns, rendered
in-process when the worker is gone, and a run imports neither matplotlib nor python-control."""
import re
import subprocess
import sys
from pathlib import Path

import pyid
from pyid.figures import FigureWorker

ROOT = Path(__file__).resolve().parents[1]


def _listed_figures(d: Path) -> list:
    return re.findall(r"\]\(([^)]+\.png)\)", (d / "report.md").read_text())


def test_run_writes_every_listed_figure_without_importing_matplotlib(tmp_path):
    code = ("import sys, pyid; pyid.run_experiment(pyid.load_scenario('scenarios/short.yaml'), "
            f"{str(tmp_path)!r}, progress=False); "
            "print(sorted(m for m in ('matplotlib', 'control') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                         check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"
    figs = _listed_figures(tmp_path)
    assert figs == ["campaign.png", "estimation_1_loops.png", "nR_iterations.png", "J_delta.png"]
    assert all((tmp_path / f).stat().st_size > 1000 for f in figs)


def test_figures_are_rendered_in_process_when_the_worker_died(tmp_path):
    sc = pyid.load_scenario(ROOT / "scenarios" / "short.yaml")
    est = pyid.run_experiment(sc, tmp_path / "run", progress=False)
    worker = FigureWorker(sc.operating_point.y)
    worker.proc.kill()
    worker.proc.wait()
    worker.loop(tmp_path, est[0], 1.5, sc)                   # the child is gone: nothing sent
    names = worker.finish(tmp_path, sc, est, 1.5)
    assert names == ["estimation_1_loops.png"]
    for f in names + ["nR_iterations.png", "J_delta.png", "campaign.png"]:
        assert (tmp_path / f).stat().st_size > 1000
    assert worker.proc.poll() is not None
