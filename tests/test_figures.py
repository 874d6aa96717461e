"""The report's figures from the worker process: all on disk when the run returns, rendered
in-process when the worker is gone, and a run imports neither matplotlib nor python-control nor
pandas."""
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import pyid
from pyid.figures import FigureWorker

ROOT = Path(__file__).resolve().parents[1]


def _listed_figures(d: Path) -> list:
    return re.findall(r"\]\(([^)]+\.png)\)", (d / "report.md").read_text())


def test_run_writes_every_listed_figure_without_importing_matplotlib(tmp_path):
    # pandas is imported when a DataFrame is asked for (Estimation.plant), not by the run,
    # whose comparison table (N4SID of nfoursid among the baselines) takes numpy arrays
    code = ("import sys, pyid; est = pyid.run_experiment(pyid.load_scenario("
            f"'scenarios/short.yaml'), {str(tmp_path)!r}, progress=False); "
            "print(sorted(m for m in ('matplotlib', 'control', 'pandas') if m in sys.modules)); "
            "print(est[0].comparison[-1].scheme, est[0].comparison[-1].order); "
            "df = est[0].plant; print(type(df).__name__, list(df.columns[:3]), df['k'].dtype, "
            "bool((df['y'].to_numpy() == est[0].record['y']).all()), "
            "bool((est[0].reference['y'].to_numpy() == est[0].reference_record['y']).all()))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                         check=True).stdout
    lines = out.strip().splitlines()
    assert lines[-3] == "[]"
    assert lines[-2].startswith("subspace N4SID (nfoursid)")
    assert lines[-1] == "DataFrame ['k', 't', 'r'] int64 True True"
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


@pytest.mark.parametrize("processes", ["2", "1"])
def test_a_figure_that_fails_in_the_worker_is_reported_and_redrawn(tmp_path, monkeypatch, processes):
    """The worker renders each figure in a forked process (Linux): one that fails is named in
    the worker's reply, and finish renders it again in-process; the summary figures drawn side
    by side are the ones an in-process report draws."""
    monkeypatch.setenv("PYID_FIGURE_PROCESSES", processes)           # forked, or in turn
    sc = pyid.load_scenario(ROOT / "scenarios" / "short.yaml")
    est = pyid.run_experiment(sc, tmp_path / "run", progress=False)
    worker = FigureWorker(sc.operating_point.y)
    worker.loop(tmp_path / "missing" / "folder", est[0], 1.5, sc)    # savefig fails
    worker._send(("sync",))
    failed = worker._reply()
    assert [(kind, i) for kind, i, _ in failed] == [("loop", 1)] and failed[0][2]
    out = tmp_path / "out"
    out.mkdir()
    names = worker.finish(out, sc, est, 1.5)                          # redrawn here
    assert names == ["estimation_1_loops.png"]
    for f in names + ["nR_iterations.png", "J_delta.png", "campaign.png"]:
        assert (out / f).stat().st_size > 1000
    assert worker.proc.poll() is not None
    for f in ["nR_iterations.png", "J_delta.png", "campaign.png"]:      # the run's own files
        assert (out / f).stat().st_size == (tmp_path / "run" / f).stat().st_size, f


def test_a_figure_stopped_while_it_is_written_leaves_no_half_png(tmp_path, monkeypatch):
    """A PNG appears under its name only once complete (written under a temporary name first):
    a run stopped while a figure is written leaves no 0-byte or truncated PNG."""
    from types import SimpleNamespace
    from matplotlib.figure import Figure
    from pyid import report

    def half(self, fname, **kw):
        open(fname, "wb").write(b"\x89PNG")            # a few bytes, then the stop
        raise KeyboardInterrupt
    monkeypatch.setattr(Figure, "savefig", half)
    e = SimpleNamespace(index=1, J=SimpleNamespace(J=2.0, J_y=1.0, J_du=1.0))
    with pytest.raises(KeyboardInterrupt):
        report._fig_J(tmp_path, [e])
    assert not (tmp_path / "J_delta.png").exists()
    monkeypatch.undo()
    report._fig_J(tmp_path, [e])
    assert (tmp_path / "J_delta.png").read_bytes()[:4] == b"\x89PNG"
    assert [p.name for p in tmp_path.iterdir()] == ["J_delta.png"]    # the temporary renamed


@pytest.mark.parametrize("estimations", [2, "auto"])
def test_the_figures_are_drawn_while_the_validation_model_and_the_comparison_are_computed(
        tmp_path, monkeypatch, estimations):
    """The figures read nothing computed after the identification: each loop figure is sent
    before the record's validation model, and after the last record the summary figures too,
    once (finish only waits for them); the comparison tables are computed after the last
    record, while those figures are drawn, and written in order."""
    import pyid.experiment as ex
    events = []
    send = FigureWorker._send
    monkeypatch.setattr(FigureWorker, "_send", lambda self, msg: (events.append(msg[0]), send(self, msg))[1])
    for name in ("validation_model", "_compare_schemes"):
        real = getattr(ex, name)
        monkeypatch.setattr(ex, name, lambda *a, _real=real, _name=name, **k: (events.append(_name), _real(*a, **k))[1])
    if estimations == "auto":                 # the campaign stops after 2 of at most 5 records
        monkeypatch.setattr(ex, "stop_reason", lambda res: "test stop" if len(res) >= 2 else None)
    sc = pyid.load_scenario(ROOT / "scenarios" / "short.yaml")
    sc = sc.model_copy(update={"estimations": estimations, "max_estimations": 5})
    est = pyid.run_experiment(sc, tmp_path, progress=False)
    n = len(est)
    assert n == 2
    assert events == ["loop", "validation_model", "loop", "summary", "validation_model",
                      "_compare_schemes", "_compare_schemes", "sync"]
    assert all(e.validation is not None and e.comparison for e in est)
    rows = (tmp_path / "comparison.csv").read_text().splitlines()[1:]
    assert [int(r.split(",")[0]) for r in rows] == [1] * len(est[0].comparison) + [2] * len(est[1].comparison)
    for f in _listed_figures(tmp_path):
        assert (tmp_path / f).stat().st_size > 1000


def test_a_run_that_fails_writes_the_comparison_tables_of_its_finished_estimations(tmp_path, monkeypatch):
    """The tables come after the records; a run that fails in its second record still writes
    the table of the first."""
    import pyid.experiment as ex
    from pyid.errors import ExperimentError
    real, calls = ex.identify, []

    def identify(*a, **k):
        calls.append(1)
        if len(calls) == 2:
            raise ExperimentError("test: the second identification fails")
        return real(*a, **k)
    monkeypatch.setattr(ex, "identify", identify)
    sc = pyid.load_scenario(ROOT / "scenarios" / "short.yaml").model_copy(update={"estimations": 2})
    with pytest.raises(ExperimentError, match="second identification"):
        pyid.run_experiment(sc, tmp_path, progress=False)
    rows = (tmp_path / "comparison.csv").read_text().splitlines()[1:]
    assert rows and {r.split(",")[0] for r in rows} == {"1"}
    assert (tmp_path / "status.txt").read_text().startswith("failed")


@pytest.mark.parametrize("failing", [1, 2])
def test_a_comparison_that_fails_is_not_retried_and_the_others_are_written(tmp_path, monkeypatch, failing):
    """A comparison table that raises fails the run, naming its estimation and the phase; the
    other estimations' tables are still written, and the failing one is computed once."""
    import pyid.experiment as ex
    from pyid.errors import ExperimentError
    real, calls = ex._compare_schemes, []

    def compare(*a, **k):
        calls.append(a[9])                   # the estimation index
        if a[9] == failing:
            raise ExperimentError(f"test: comparison {failing} fails")
        return real(*a, **k)
    monkeypatch.setattr(ex, "_compare_schemes", compare)
    sc = pyid.load_scenario(ROOT / "scenarios" / "short.yaml").model_copy(update={"estimations": 2})
    with pytest.raises(ExperimentError, match=f"comparison {failing} fails"):
        pyid.run_experiment(sc, tmp_path, progress=False)
    assert calls == [1, 2]
    rows = (tmp_path / "comparison.csv").read_text().splitlines()[1:]
    assert rows and {r.split(",")[0] for r in rows} == {str(3 - failing)}
    assert (tmp_path / "status.txt").read_text().startswith(
        f"failed: estimation {failing}, comparison table: test: comparison {failing} fails")


@pytest.mark.parametrize("stop", ["before the jobs", "before the reply"])
def test_a_stuck_figure_worker_does_not_hang_the_run(tmp_path, monkeypatch, stop):
    """A child that stops (SIGSTOP, a deadlock): before it takes the run's jobs (they fill the
    pipe: the writes would block) or after (it never answers the final sync). The run does not
    wait for it forever: after the timeouts it ends the child and draws the figures itself."""
    import signal
    import time
    from pyid import figures
    monkeypatch.setattr(figures, "SEND_TIMEOUT", 1.0)
    monkeypatch.setattr(figures, "SYNC_TIMEOUT", 2.0)
    sc = pyid.load_scenario(ROOT / "scenarios" / "short.yaml")
    est = pyid.run_experiment(sc, tmp_path / "run", progress=False)
    worker = FigureWorker(sc.operating_point.y)
    out = tmp_path / "out"
    out.mkdir()
    t0 = time.monotonic()
    if stop == "before the jobs":
        os.kill(worker.proc.pid, signal.SIGSTOP)
        for _ in range(3):                   # more than a pipe holds
            worker.loop(out, est[0], 1.5, sc)
    else:
        worker.loop(out, est[0], 1.5, sc)
        time.sleep(0.5)                      # its reader has taken the job
        os.kill(worker.proc.pid, signal.SIGSTOP)
    names = worker.finish(out, sc, est, 1.5)
    assert time.monotonic() - t0 < 20
    assert worker.proc.poll() is not None
    for f in names + ["nR_iterations.png", "J_delta.png", "campaign.png"]:
        assert (out / f).stat().st_size > 1000


def test_a_worker_that_finished_its_figures_ends_by_itself_with_status_0(tmp_path, monkeypatch):
    """At the end of its input the child ends at once (os._exit after its last figure, no
    interpreter shutdown for the run to wait for: an exit function registered in the child
    never runs): status 0, not killed by the run."""
    site = tmp_path / "site"
    site.mkdir()
    marker = tmp_path / "shutdown-ran"
    (site / "sitecustomize.py").write_text(
        f"import atexit\natexit.register(lambda: open({str(marker)!r}, 'w').close())\n")
    monkeypatch.setenv("PYTHONPATH", str(site))
    sc = pyid.load_scenario(ROOT / "scenarios" / "short.yaml")
    est = pyid.run_experiment(sc, tmp_path / "run", progress=False)
    worker = FigureWorker(sc.operating_point.y)
    out = tmp_path / "out"
    out.mkdir()
    worker.loop(out, est[0], 1.5, sc)
    worker.summary(out, est)
    assert worker.finish(out, sc, est, 1.5) == ["estimation_1_loops.png"]
    assert worker.proc.returncode == 0
    assert not marker.exists()
    for f in ("estimation_1_loops.png", "nR_iterations.png", "J_delta.png", "campaign.png"):
        assert (out / f).stat().st_size > 1000


def test_the_helper_children_do_not_get_the_terminals_ctrl_c():
    """The figure and writer children run in sessions of their own: a terminal's Ctrl-C (sent
    to the foreground process group) reaches the run only, which ends them; caught in a
    child's own start-up it printed a 'Fatal Python error' traceback."""
    from pyid.rowwriter import RowWriter
    w, f = RowWriter(), FigureWorker(300.0)
    try:
        for proc in (w.proc, f.proc):
            assert os.getpgid(proc.pid) != os.getpgid(0)
    finally:
        w.shutdown()
        f.close()
    assert f.proc.returncode == 0 and w.proc.returncode == 0
