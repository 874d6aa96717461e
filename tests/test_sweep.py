"""Robustness sweeps on a Dask LocalCluster: completion, a failing variant, determinism."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from pyid.scenario import ScenarioError
from pyid.errors import SweepError
from pyid.sweep import load_sweep, local_cluster, max_local_workers, run_sweep, variant_values

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client
    with local_cluster(2) as cluster, Client(cluster) as c:
        yield c


def short2(folder):
    """short.yaml with a 2500 s record: its 1500 s record ends before the a-priori loop settles
    (tail error 12 % of the step), so none of its variants would be "stabilised" (tail error
    below 5 % of the step, Estimation.plant_loop_converged); at 2500 s the loop has settled."""
    sc = yaml.safe_load((ROOT / "scenarios" / "short.yaml").read_text())
    sc.update(name="short2500", horizon=2500.0)
    sc["plant"]["fmu"] = str(ROOT / "fmus" / "CSTR.fmu")
    p = Path(folder) / "short2500.yaml"
    p.write_text(yaml.safe_dump(sc))
    return p


def sweep_file(tmp_path, **extra):
    d = {"name": "t4", "scenario": str(short2(tmp_path)), "variants": 4, "seed": 9,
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
    for f in ("envelope.png", "scatter.png", "report.md", "sweep_summary.csv", "variants/0.json",
              "variants/3.json", "variants/3.npz", "variants/nominal.json"):
        assert (tmp_path / "a" / f).exists(), f
    drop = ["wall_s"]
    pd.testing.assert_frame_equal(a.drop(columns=drop), b.drop(columns=drop))
    # the variants really differ, and they follow from (seed, i) alone
    assert a["param_k"].nunique() == 4
    assert variant_values(spec, {"k": 1.19e-3, "alpha": 700.0}, 2)["k"] == pytest.approx(a["param_k"][2])


@pytest.mark.parametrize("cpus", [8, 1])
def test_the_scatter_drawn_while_the_last_variants_run_is_that_of_the_whole_table(tmp_path, client,
                                                                                 monkeypatch, cpus):
    """Once no variant waits and a CPU of this machine is free, the sweep draws scatter.png's
    figure of the results so far and only moves its points at the end; with no CPU free it
    does not. Either way the figure is a new drawing of the whole table, pixel for pixel."""
    import numpy as np
    from PIL import Image
    from pyid import sweep, sweep_report
    drafts = []

    def spy(spec, table):
        drafts.append(len(table))
        return draft(spec, table)
    draft = sweep_report.scatter_draft
    monkeypatch.setattr(sweep_report, "scatter_draft", spy)
    monkeypatch.setattr(sweep, "local_cpus", lambda: cpus)
    spec = sweep_file(tmp_path, records=False)
    t = run_sweep(spec, tmp_path / "o", progress=False, client=client)
    if cpus == 1:
        assert drafts == []
    else:                       # 2 slots: the queue is empty once 2 of the 5 jobs have finished
        assert len(drafts) == 1 and 1 <= drafts[0] < 4, drafts
    (tmp_path / "new").mkdir()
    assert sweep_report._scatter(tmp_path / "new", spec, t)
    got, want = (np.asarray(Image.open(tmp_path / d / "scatter.png").convert("RGBA")) for d in ("o", "new"))
    assert got.shape == want.shape and (got == want).all()


def test_failing_variant_is_reported_while_others_complete(tmp_path, client, capsys):
    spec = sweep_file(tmp_path, overrides={1: {"E": 5.0e6}})      # exp() overflows in the FMU
    t = run_sweep(spec, tmp_path / "f", progress=True, client=client)
    bar = capsys.readouterr().err.replace("\r", "\n").strip().splitlines()[-1]
    assert bar.startswith("sweep t4: 100%") and "4/4" in bar and "failed=1" in bar, bar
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


def test_unknown_perturbed_parameter_names_file_key_and_close_match(tmp_path, client):
    spec = sweep_file(tmp_path, perturb={"alpah": 0.1})
    with pytest.raises(ScenarioError) as ei:
        run_sweep(spec, tmp_path / "o", progress=False, client=client)
    msg = str(ei.value)
    assert msg.startswith(f"{spec.source}: key 'perturb'") and "'alpah'" in msg
    assert "close matches: alpha" in msg and "\n" not in msg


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


# -- exit codes, bounds and one-line errors (issue 10's sweep items) --------------------------
@pytest.mark.parametrize("workers", ["-3", "0", "100000"])
def test_bad_worker_count_is_one_line_error(tmp_path, workers, capsys, monkeypatch):
    import time
    from pyid.__main__ import main
    monkeypatch.delenv("PYID_DASK_SCHEDULER", raising=False)
    spec = sweep_file(tmp_path)
    t0 = time.monotonic()
    code = main(["sweep", spec.source, "--workers", workers, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.strip() == (f"error: --workers: the number of local workers must be a whole number "
                           f"from 1 to {max_local_workers()} (4 per core on this machine), got {workers}")
    assert time.monotonic() - t0 < 10 and not (tmp_path / "o").exists()


def test_too_many_workers_in_the_sweep_file_names_the_key(tmp_path):
    spec = sweep_file(tmp_path, workers=max_local_workers() + 1)
    with pytest.raises(SweepError, match=rf"{spec.source}: key 'workers': the number of local workers"):
        run_sweep(spec, tmp_path / "o", progress=False)


def test_more_workers_than_cores_warns(tmp_path, monkeypatch):
    import os
    from pyid.sweep import check_workers
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    with pytest.warns(UserWarning, match="3 workers on 2 cores"):
        assert check_workers(3) == 3
    with pytest.raises(SweepError):
        check_workers(9)


def test_negative_seed_names_the_key(tmp_path):
    with pytest.raises(ScenarioError, match=r"sweep.yaml: key 'seed': Input should be greater than or equal to 0"):
        sweep_file(tmp_path, seed=-1)


def test_unreachable_scheduler_is_one_line_error_within_10_s(tmp_path, monkeypatch, capsys):
    import socket
    import time
    from pyid.sweep import main
    with socket.socket() as s:        # a port that nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    monkeypatch.setenv("PYID_DASK_SCHEDULER", f"tcp://127.0.0.1:{port}")
    spec = sweep_file(tmp_path)
    t0 = time.monotonic()
    code = main([spec.source, "--out", str(tmp_path / "o"), "--no-progress"])
    dt = time.monotonic() - t0
    err = capsys.readouterr().err.strip()
    assert code == 2 and dt < 5, (code, dt)       # refused at once: not Dask's 5 s of retries
    assert err == (f"error: sweep: cannot reach the Dask scheduler tcp://127.0.0.1:{port} (from "
                   f"PYID_DASK_SCHEDULER): nothing listens on 127.0.0.1 port {port} (connection refused); "
                   "is the scheduler running, and is this its port (8786 by default)?"), err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("fault,says", [
    ("gaierror", "the host name 'sched.example' is not known (Name or service not known)"),
    ("timeout", "no answer from sched.example port 8786 within 5 s (is the host up? a firewall may drop "
                "the connection)"),
    ("unreachable", "Network is unreachable")])
def test_a_scheduler_that_cannot_be_reached_is_named_with_its_cause(tmp_path, monkeypatch, fault, says):
    """Below Dask: the host name unknown, no answer at all (a host that is down, a firewall),
    no route; the address without a port is Dask's default port 8786."""
    import errno
    import socket
    from pyid.errors import SweepError
    from pyid.sweep import run_sweep
    seen = []

    def connect(addr, timeout=None):
        seen.append((addr, timeout))
        raise {"gaierror": socket.gaierror(socket.EAI_NONAME, "Name or service not known"),
               "timeout": socket.timeout("timed out"),
               "unreachable": OSError(errno.ENETUNREACH, "Network is unreachable")}[fault]
    monkeypatch.setattr(socket, "create_connection", connect)
    monkeypatch.setenv("PYID_DASK_SCHEDULER", "tcp://sched.example")
    with pytest.raises(SweepError) as ei:
        run_sweep(sweep_file(tmp_path), tmp_path / "o")
    assert str(ei.value) == ("sweep: cannot reach the Dask scheduler tcp://sched.example (from "
                             f"PYID_DASK_SCHEDULER): {says}")
    assert seen == [(("sched.example", 8786), 5.0)] and ei.value.exit_code == 2


def test_every_variant_failing_before_its_first_record_exits_2(tmp_path, client, monkeypatch, capsys):
    """No variant ran a record: the sweep's input is bad (here the FMU overflows at the
    operating point of every variant), which is exit code 2 with the first variant's error, not
    1 as for a sweep of variants that failed. The error names the scenario's FMU, not the
    worker's cached copy of it."""
    from pyid.sweep import fmu_cache_dir, main
    monkeypatch.setenv("PYID_DASK_SCHEDULER", client.scheduler.address)
    spec = sweep_file(tmp_path, variants=2, overrides={0: {"E": 5.0e6}, 1: {"E": 5.0e6}}, records=False)
    code = main([spec.source, "--out", str(tmp_path / "o"), "--no-progress"])
    cap = capsys.readouterr()
    assert code == 2, cap
    assert "0/2 stabilised, 2 failed" in cap.out
    err = cap.err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(
        "error: every variant failed before its first record (first: variant 0, the preflight, "
        "before the first record: OperatingPointError: "), err
    assert err.endswith(f"(see {tmp_path / 'o'}/report.md)")
    assert str(ROOT / "fmus" / "CSTR.fmu") in err and str(fmu_cache_dir()) not in err
    assert "- failed: 2" in (tmp_path / "o" / "report.md").read_text()
    t = pd.read_csv(tmp_path / "o" / "sweep.csv")
    assert list(t["failed_in"]) == ["the preflight, before the first record"] * 2
    import json
    row = json.loads((tmp_path / "o" / "variants" / "0.json").read_text())
    assert row["traceback"].startswith("Traceback") and str(fmu_cache_dir()) not in row["traceback"]


def test_every_variant_failing_in_its_record_exits_1(tmp_path, client, monkeypatch, capsys):
    """Every variant ran its record, and its FMU failed in it (doStep returns Error at 200 s):
    variants that failed, exit code 1."""
    from pyid.sweep import main
    monkeypatch.setenv("PYID_DASK_SCHEDULER", client.scheduler.address)
    d = yaml.safe_load((ROOT / "scenarios" / "heated_tank.yaml").read_text())
    d.update({"name": "fails", "horizon": 1000.0, "estimations": 1,
              "operating_point": {"y": 313.15, "u": 0.836, "allow_unreachable_setpoint": True,
                                  "tolerance": 0.5}})
    d["plant"]["fmu"] = str(ROOT / "fmus" / "vendor" / "FaultyTank.fmu")
    (tmp_path / "fails.yaml").write_text(yaml.safe_dump(d))
    p = tmp_path / "sweep.yaml"
    fail = {"fail_time": 200.0, "fail_mode": 1.0}
    p.write_text(yaml.safe_dump({"name": "fails", "scenario": "fails.yaml", "variants": 2, "seed": 1,
                                 "perturb": {"F": 0.05}, "records": False, "overrides": {0: fail, 1: fail}}))
    code = main([str(p), "--out", str(tmp_path / "o"), "--no-progress"])
    cap = capsys.readouterr()
    assert code == 1, cap
    assert cap.err.strip().endswith(f"error: 2 of 2 variants failed (see {tmp_path / 'o'}/report.md)")
    t = pd.read_csv(tmp_path / "o" / "sweep.csv")
    assert list(t["failed_in"]) == ["estimation 1, co-simulation"] * 2, list(t["error"])


def test_error_line_keeps_the_whole_first_paragraph():
    from pyid.sweep import error_line
    exc = RuntimeError("Error during deserialization of the task graph. This frequently\n"
                       "occurs if the Scheduler and Client have different environments.\n\nFor more...")
    assert error_line(exc) == ("RuntimeError: Error during deserialization of the task graph. This "
                               "frequently occurs if the Scheduler and Client have different environments.")


def test_failed_variant_has_its_traceback_in_json(tmp_path, client):
    import json
    spec = sweep_file(tmp_path, variants=1, overrides={0: {"E": 5.0e6}}, records=False)
    t = run_sweep(spec, tmp_path / "f", progress=False, client=client)
    row = json.loads((tmp_path / "f" / "variants" / "0.json").read_text())
    assert row["status"] == "failed" and row["error"] == t["error"][0]
    assert row["traceback"].startswith("Traceback (most recent call last)")
    assert row["traceback"].rstrip().splitlines()[-1].startswith("pyid.errors.")
    assert "\n" not in row["error"]


# -- environment check ------------------------------------------------------------------------
def test_version_mismatch_on_a_worker_is_one_line_error_before_submission(tmp_path, client):
    import pyid
    from pyid.sweep import check_environment

    def set_version(v):
        import pyid as p
        old, p.__version__ = p.__version__, v
        return old
    addr = sorted(client.scheduler_info(n_workers=-1)["workers"])[0]
    client.run(set_version, "0.0.1-fake", workers=[addr])
    old = tmp_path / "o" / "variants" / "0.json"      # a previous sweep's result: it stays
    old.parent.mkdir(parents=True)
    old.write_text("{}")
    (tmp_path / "o" / ".pyid-sweep").touch()          # the mark of a sweep's folder
    try:
        with pytest.raises(SweepError) as ei:
            run_sweep(sweep_file(tmp_path, name="fake"), tmp_path / "o", progress=False, client=client)
        msg = str(ei.value)
        assert "\n" not in msg
        assert msg == (f"sweep: environment differs from the client's: worker {addr} has pyid "
                       f"0.0.1-fake (client: {pyid.__version__}; install pyid=={pyid.__version__})")
        assert sorted((tmp_path / "o").rglob("*")) == [tmp_path / "o" / ".pyid-sweep", old.parent, old]
        assert old.read_text() == "{}"
        with pytest.raises(SweepError):
            check_environment(client, workers=[addr])
    finally:
        client.run(set_version, pyid.__version__, workers=[addr])
    assert check_environment(client) == sorted(client.scheduler_info(n_workers=-1)["workers"])


def test_compare_versions_names_every_process_and_what_to_install():
    from pyid.sweep import compare_versions
    mine = {"python": "3.11", "pyid": "0.2.0", "fmpy": "0.3.32", "numpy": "2.4.6", "scipy": "1.17.1",
            "dask": "1", "distributed": "1", "cloudpickle": "3"}
    probs = compare_versions(mine, {"scheduler tcp://a": {**mine, "scipy": None},
                                    "worker tcp://b": {**mine, "python": "3.12", "numpy": "1.26.4"},
                                    "worker tcp://c": dict(mine),
                                    "worker tcp://d": ModuleNotFoundError("No module named 'x'")})
    assert probs[0] == "scheduler tcp://a has no scipy (install scipy==1.17.1)"
    assert probs[1] == ("worker tcp://b has Python 3.12 (client: 3.11; use Python 3.11), "
                        "numpy 1.26.4 (client: 2.4.6; install numpy==2.4.6)")
    assert probs[2].startswith("worker tcp://d cannot run the environment check "
                               "(ModuleNotFoundError: No module named 'x'); install Python 3.11 with pyid==0.2.0")
    assert len(probs) == 3


# -- resume, report ----------------------------------------------------------------------------
def test_resume_skips_complete_variants_only(tmp_path, client):
    import json
    spec = sweep_file(tmp_path)
    out = tmp_path / "r"
    a = run_sweep(spec, out, progress=False, client=client)
    var = out / "variants"
    kept = {i: (var / f"{i}.json").read_text() for i in (0, 1)}
    (var / "2.json").unlink()                                   # never written
    (var / "3.json").write_text((var / "3.json").read_text()[:50])   # cut short
    b = run_sweep(spec, out, progress=False, client=client, resume=True)
    for i in (0, 1):                                            # the very same files
        assert (var / f"{i}.json").read_text() == kept[i]
    assert json.loads((var / "2.json").read_text())["status"] == "ok"
    pd.testing.assert_frame_equal(a.drop(columns=["wall_s"]), b.drop(columns=["wall_s"]))
    assert len(pd.read_csv(out / "sweep.csv")) == 4
    # another sweep (other seed, fewer variants) into the same folder: nothing of the old one
    # is reused, and nothing of it stays beside the new one's files
    spec2 = sweep_file(tmp_path, seed=10, variants=2)
    c = run_sweep(spec2, out, progress=False, client=client, resume=True)
    assert (c["param_k"] != a["param_k"][:2]).all()
    assert (var / "0.json").read_text() != kept[0]
    assert sorted(p.name for p in var.iterdir()) == ["0.json", "0.npz", "1.json", "1.npz",
                                                     "nominal.json", "nominal.npz"]


def test_rerun_without_resume_leaves_no_stale_variant(tmp_path, client):
    out = tmp_path / "s"
    run_sweep(sweep_file(tmp_path, variants=3, records=False), out, progress=False, client=client)
    run_sweep(sweep_file(tmp_path, variants=2, records=False), out, progress=False, client=client)
    assert sorted(p.name for p in (out / "variants").iterdir()) == ["0.json", "1.json"]
    assert len(pd.read_csv(out / "sweep_summary.csv")) == 2


def test_stabilised_fraction_clopper_pearson():
    from pyid.sweep_report import stabilised_fraction
    f, lo, hi = stabilised_fraction(4, 4)
    assert f == 1.0 and hi == 1.0 and lo == pytest.approx(0.025 ** 0.25, rel=1e-9)
    f, lo, hi = stabilised_fraction(0, 10)
    assert f == 0.0 and lo == 0.0 and hi == pytest.approx(1 - 0.025 ** 0.1, rel=1e-9)
    f, lo, hi = stabilised_fraction(16, 32)
    assert lo < 0.5 < hi and hi - lo == pytest.approx(2 * (0.5 - lo))
    # the same interval as scipy.stats' exact binomial test (computed from scipy.special, whose
    # import is a tenth of scipy.stats')
    from scipy.stats import binomtest
    for k, n in ((0, 1), (1, 1), (3, 7), (19, 20), (0, 200), (137, 200), (200, 200)):
        for conf in (0.9, 0.95, 0.99):
            ci = binomtest(k, n).proportion_ci(confidence_level=conf, method="exact")
            f, lo, hi = stabilised_fraction(k, n, conf)
            assert f == k / n and lo == pytest.approx(ci.low, rel=1e-12, abs=1e-15) \
                and hi == pytest.approx(ci.high, rel=1e-12, abs=1e-15), (k, n, conf)


def test_report_states_interval_and_marks_failed(tmp_path, client):
    spec = sweep_file(tmp_path, overrides={1: {"E": 5.0e6}})
    run_sweep(spec, tmp_path / "o", progress=False, client=client)
    rep = (tmp_path / "o" / "report.md").read_text()
    assert "stabilised: **3 of 4** (75.0 %, 95 % interval 19.4–99.4 %, Clopper–Pearson" in rep
    assert "![envelope](envelope.png)" in rep and "![scatter](scatter.png)" in rep
    assert "- nominal plant: overshoot" in rep


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_signal_while_the_results_are_written_does_not_lose_them(tmp_path, client, sig):
    """A signal that comes after the last variant, while the client closes and writes, is noted
    (a warning), not raised: the summary and the report are written, the exit code is 0."""
    import os
    import subprocess
    import sys
    spec = sweep_file(tmp_path, name="late", variants=2, records=False)
    out = tmp_path / "o"
    code = ("import os, signal, sys; import pyid.sweep_report as r; w = r.write_report\n"
            "def late(*a, **k):\n"
            f"    os.kill(os.getpid(), signal.{sig}); return w(*a, **k)\n"
            "r.write_report = late\n"
            "from pyid.sweep import main\n"
            f"sys.exit(main([{spec.source!r}, '--out', {str(out)!r}, '--no-progress']))")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYID_DASK_SCHEDULER"] = client.scheduler.address
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    assert f"warning: sweep late: {sig} came while the results were written" in p.stderr
    assert "stabilised" in (out / "report.md").read_text()
    assert len(pd.read_csv(out / "sweep_summary.csv")) == 2


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_ctrl_c_cancels_and_writes_what_finished(tmp_path, client, sig):
    import os
    import signal
    import subprocess
    import sys
    import time
    spec = sweep_file(tmp_path, name="intr", variants=60, records=False)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYID_DASK_SCHEDULER"] = client.scheduler.address
    out = tmp_path / "o"
    p = subprocess.Popen([sys.executable, "-m", "pyid", "sweep", spec.source, "--out", str(out),
                          "--no-progress"], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, start_new_session=True,
                         # a shell's background job ignores SIGINT, and Python then keeps ignoring
                         # it: give the child the default, so that it gets KeyboardInterrupt
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        t0 = time.monotonic()
        while len(list((out / "variants").glob("*.json"))) < 2 and time.monotonic() - t0 < 90:
            time.sleep(0.05)
        os.kill(p.pid, getattr(signal, sig))
        stdout, stderr = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            os.kill(p.pid, signal.SIGKILL)
            p.wait()
    assert p.returncode == {"SIGINT": 130, "SIGTERM": 143}[sig], stderr
    assert stderr.strip().splitlines()[-1].startswith(f"error: sweep intr: interrupted ({sig}); ")
    done = sorted(int(f.stem) for f in (out / "variants").glob("*.json"))
    assert 2 <= len(done) < 60
    summary = pd.read_csv(out / "sweep_summary.csv")
    assert sorted(summary["variant"]) == done and (summary["status"] == "ok").all()
    assert f"**Interrupted** by {sig}: {len(done)} of 60 variants finished" in (out / "report.md").read_text()
    time.sleep(1.0)                   # the cancelled variants do not come back
    assert sorted(int(f.stem) for f in (out / "variants").glob("*.json")) == done


def test_record_is_decimated_and_bounded():
    import io
    import numpy as np
    from pyid.sweep import _pack_record
    n = 10001
    df = pd.DataFrame({"t": np.arange(n, dtype=float), "r": np.full(n, 3.0), "y_dev": np.linspace(0, 3, n),
                       "u": np.sin(np.arange(n))})
    df["y"] = df["y_dev"] + 303.15
    with np.load(io.BytesIO(_pack_record(df, 100))) as z:
        t, r, y = z["t"], z["r"], z["y"]
    assert len(t) <= 101 and t[0] == 0 and t[-1] == n - 1 and np.all(np.diff(t) > 0)
    assert np.allclose(r, 306.15) and y[-1] == df["y"].iloc[-1]     # set point in user units


def test_output_folder_that_is_a_file_is_one_line_error_before_any_work(tmp_path, monkeypatch):
    monkeypatch.delenv("PYID_DASK_SCHEDULER", raising=False)
    (tmp_path / "afile").write_text("keep")
    with pytest.raises(SweepError, match=r"^sweep: the output folder .*afile is a file$"):
        run_sweep(sweep_file(tmp_path), tmp_path / "afile", workers=1, progress=False)
    assert (tmp_path / "afile").read_text() == "keep"


def test_sweep_csv_rows_are_written_as_pandas_writes_them(tmp_path):
    """sweep.csv is appended per variant with the csv module; its bytes are those of pandas'
    to_csv of each one-row table (header once), for ok and failed rows, numpy and Python
    scalars, inf and NaN, missing columns, and text that needs quoting."""
    import numpy as np
    from pyid.sweep import _append_csv, _columns
    ok = {"variant": 0, "param_k": np.float64(1.0370000000000001), "param_alpha": 0.95, "status": "ok",
          "stable": np.bool_(True), "settled": False, "tail_error": 1e-17, "overshoot_pct": 12.0,
          "settling_time_s": float("inf"), "J_delta": np.float64(7.178), "J_delta_first": 1021.3,
          "paper_shape": True, "estimations": np.int64(3), "overshoot_first": -0.0,
          "overshoot_later_max": float("nan"), "settling_time_first": 1.5e16,
          "model_num": "-0.006667", "model_den": "1 0.003333", "noise_seed": 7, "error": "",
          "wall_s": 0.2931, "worker": "tcp://127.0.0.1:1", "attempts": 1}
    failed = {"variant": 1, "param_k": 1.1, "param_alpha": 0.9, "noise_seed": 8, "status": "failed",
              "stable": False, "settled": False, "paper_shape": False,
              "error": 'PlantError: fmi2DoStep failed, "status 3"\nat t = 12 s', "traceback": "x",
              "wall_s": 0.01}
    ref = tmp_path / "pandas.csv"
    for row in (ok, failed, dict(ok, variant=2, J_delta=None, error="a, b")):
        _append_csv(tmp_path / "sweep.csv", row)
        pd.DataFrame([row]).reindex(columns=_columns(row)).to_csv(
            ref, mode="a", header=not ref.exists(), index=False)
    assert (tmp_path / "sweep.csv").read_bytes() == ref.read_bytes()
    assert len(pd.read_csv(tmp_path / "sweep.csv")) == 3


def test_the_local_cluster_runs_its_workers_without_the_statistical_profiler():
    """Sampling the running variant every 10 ms made it 25 % slower (docs/deployment.md): the
    local cluster's workers run without it, a worker that replaces a dead one too (it came
    back with the profiler on when only this process's configuration was set); the docs'
    environment setting turns it off as well. The periodic callbacks of scheduler, nannies and
    workers run at the intervals of LOCAL_SCHEDULER_CONFIG (Dask's defaults took 12 % of a core
    from the variants), in a restarted worker too, and work stealing is off."""
    import os
    import subprocess
    import sys
    import time
    import dask
    from dask.distributed import Client

    def enabled(c):
        return set(c.run(lambda: dask.config.get("distributed.worker.profile.enabled")).values())

    def intervals(c):
        def of(server):
            return {k: server.periodic_callbacks[k].callback_time for k in ("tick", "monitor", "memory_monitor")
                    if k in server.periodic_callbacks}
        want = {"tick": 500, "monitor": 2000, "memory_monitor": 250}
        for who in (c.run(lambda dask_worker: of(dask_worker)),
                    c.run(lambda dask_worker: of(dask_worker), nanny=True)):
            assert who and all(v == want for v in who.values()), who
        assert c.run_on_scheduler(lambda dask_scheduler: of(dask_scheduler)) == {"tick": 500, "monitor": 2000}
        assert "stealing" not in c.run_on_scheduler(lambda dask_scheduler: list(dask_scheduler.extensions))
    with local_cluster(1) as cluster, Client(cluster) as c:
        assert enabled(c) == {False}
        intervals(c)
        old = list(c.scheduler_info()["workers"])
        with pytest.raises(Exception):
            c.run(lambda: os._exit(1))                      # the worker dies; its nanny restarts it
        deadline = time.monotonic() + 60
        while set(c.scheduler_info()["workers"]) in (set(), set(old)) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert set(c.scheduler_info()["workers"]) - set(old)
        assert enabled(c) == {False}
        intervals(c)
    out = subprocess.run([sys.executable, "-c", "import dask, distributed; print(dask.config.get("
                          "'distributed.worker.profile.enabled'))"], capture_output=True, text=True,
                         env=dict(os.environ, DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED="False"),
                         check=True).stdout.strip()
    assert out == "False"


def test_a_parameter_only_an_override_sets_is_a_column_of_every_row(tmp_path, client):
    """An override naming a parameter that perturb does not: every row of sweep.csv has its
    column, so the file reads back (its rows had different field counts), and sweep_summary.csv
    keeps it (it was dropped). A variant that does not override it ran with its base value, and
    its cell says so (it was empty)."""
    import csv
    from pyid.scenario import load_scenario
    from pyid.sweep import _base_values
    spec = sweep_file(tmp_path, perturb={"k": 0.2}, overrides={2: {"alpha": 650.0}})
    base = _base_values(load_scenario(spec.path(spec.scenario)), ["alpha"])["alpha"]
    assert base != 650.0
    t = run_sweep(spec, tmp_path / "o", progress=False, client=client)
    with open(tmp_path / "o" / "sweep.csv", newline="") as f:
        assert len({len(fields) for fields in csv.reader(f)}) == 1
    back = pd.read_csv(tmp_path / "o" / "sweep.csv").sort_values("variant").reset_index(drop=True)
    summary = pd.read_csv(tmp_path / "o" / "sweep_summary.csv")
    for df in (back, summary, t):
        assert "param_alpha" in df.columns
        assert df["param_alpha"].astype(float).tolist() == [base, base, 650.0, base]
    assert list(back.columns) == list(summary.columns)
    # the same types from both files: a float column of whole values is no integer column
    assert (back.dtypes == summary.dtypes).all(), (back.dtypes[back.dtypes != summary.dtypes],
                                                   summary.dtypes[back.dtypes != summary.dtypes])


def test_an_override_for_a_variant_that_does_not_run_is_an_error(tmp_path):
    """overrides: {7: ...} in a 4-variant sweep was silently ignored (and added an empty
    column): one line naming the file, the key and the variants."""
    with pytest.raises(ScenarioError, match=r"sweep.yaml: key 'overrides': variant 7 is not one of "
                                            r"the sweep's variants 0 to 3 \(key 'variants' is 4\)$"):
        sweep_file(tmp_path, overrides={1: {"k": 1e-3}, 7: {"alpha": 650.0}})


def test_whole_floats_of_the_summary_read_back_as_floats(tmp_path):
    """sweep_summary.csv's number format (_float_text, 10 significant digits) keeps a float
    column of whole values a float column for read_csv ("1218" read as int64 while sweep.csv
    gave float64); NaN stays empty."""
    from pyid.sweep import _float_text
    df = pd.DataFrame({"settling_time_s": [1218.0, 3.0, float("nan")], "J": [0.1, 1e20, -0.0]})
    df.to_csv(tmp_path / "s.csv", index=False, float_format=_float_text)
    back = pd.read_csv(tmp_path / "s.csv")
    assert list(back.dtypes) == ["float64", "float64"]
    assert (tmp_path / "s.csv").read_text().splitlines()[1:] == ["1218.0,0.1", "3.0,1e+20", ",-0.0"]


def test_the_bench_speed_up_cancels_a_linear_drift_of_the_machine_speed():
    """pyid.sweep.speedup_blocks times 1 2 2 1, then 2 1 1 2: on a machine that gets slower by
    the same amount at every run the speed-up is still 1-worker time / 2-worker time, exactly
    (a median of single ratios taken 1 2 or 2 1 would be off by the drift)."""
    from pyid.sweep import speedup_blocks
    base, calls = {1: 8.0, 2: 4.0}, []

    def timed(n):
        calls.append(n)
        return base[n] * (1 + 0.05 * len(calls))
    out = speedup_blocks(timed, 3)
    assert calls == [1, 2, 2, 1, 2, 1, 1, 2, 1, 2, 2, 1]
    assert out["block_ratios"] == pytest.approx([2.0, 2.0, 2.0], rel=1e-12)
    assert out["median"] == pytest.approx(2.0, rel=1e-12) and out["repeats"] == 3
    assert len(out["t_1_worker_s"]) == len(out["t_2_workers_s"]) == 6


def test_a_block_over_which_the_machine_changed_speed_is_replaced_not_counted():
    """A VM switched between two speeds a factor 2 apart every few seconds: a block whose
    probe of the machine's speed (taken before each run and after the last) spread by more
    than 25 % is run again and left out of the median; when too few blocks are steady, the
    result says so."""
    from pyid.sweep import speedup_blocks
    calls = []
    slow = {6}                       # the machine is twice as slow in the 2nd block's 2nd run

    def timed(n):
        calls.append(n)
        return {1: 8.0, 2: 4.0}[n] * (2 if len(calls) in slow else 1)

    def probe():
        return 50.0 if len(calls) in slow else 25.0
    out = speedup_blocks(timed, 3, probe)
    assert len(calls) == 16 and out["block_steady"] == [True, False, True, True]
    assert out["steady"] and out["repeats"] == 3 and out["median"] == pytest.approx(2.0, rel=1e-12)
    assert out["block_ratios"][1] != pytest.approx(2.0)                # but it is still shown
    assert out["probe_ms"][1] == [25.0, 25.0, 50.0, 25.0, 25.0]

    calls.clear()
    slow = set(range(1, 100, 2))     # a speed change in every block
    out = speedup_blocks(timed, 2, probe)
    assert len(calls) == 16 and not out["steady"] and out["repeats"] == 4
    assert out["median"] == pytest.approx(float(np.median(out["block_ratios"])))


def test_the_bench_ceiling_runs_the_sweeps_variants_in_plain_processes():
    """pyid.bench.sweep_speedup_ceiling: the bench sweep's variants in 1 and 2 spawned
    processes (a failed variant would stop it); times are positive, one per run."""
    from pyid import bench
    out = bench.sweep_speedup_ceiling(variants=2, blocks=1)
    assert out["variants"] == 2 and len(out["t_1_worker_s"]) == 2 and len(out["t_2_workers_s"]) == 2
    assert min(out["t_1_worker_s"] + out["t_2_workers_s"]) > 0 and out["median"] > 0


def test_a_sweep_never_deletes_or_overwrites_files_it_did_not_write(tmp_path, client):
    """A probe's sweep into a folder with the user's report.md and variants/important.json
    replaced the one and deleted the other, exit 0. A folder a sweep did not write is refused
    before anything changes, a pyid run's results folder too; in the sweep's own folder
    (marked .pyid-sweep) a file the user added stays through a rerun."""
    from pyid.errors import SweepError
    spec = sweep_file(tmp_path, variants=2, records=False)
    user = tmp_path / "userdir"
    (user / "variants").mkdir(parents=True)
    (user / "variants" / "important.json").write_text('{"mine": 1}')
    (user / "report.md").write_text("notes")
    with pytest.raises(SweepError, match=r"holds files a sweep did not write \(e\.g\. 'report\.md'\); "
                                         r"nothing was changed"):
        run_sweep(spec, user, client=client)
    (user / "report.md").unlink()
    with pytest.raises(SweepError, match=r"e\.g\. 'variants/important\.json'"):
        run_sweep(spec, user, client=client)
    assert (user / "variants" / "important.json").read_text() == '{"mine": 1}'
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / ".pyid-results").write_text("")
    with pytest.raises(SweepError, match="holds the results of a pyid run"):
        run_sweep(spec, run_dir, client=client)
    own = tmp_path / "own"
    run_sweep(spec, own, client=client)
    assert (own / ".pyid-sweep").is_file()
    (own / "variants" / "mine.json").write_text("{}")
    (own / "my_notes.txt").write_text("x")
    table = run_sweep(spec, own, client=client)
    assert len(table) == 2 and (own / "variants" / "mine.json").read_text() == "{}"
    assert (own / "my_notes.txt").read_text() == "x"


def test_a_sweep_name_is_a_plain_name_and_its_file_has_each_key_once(tmp_path):
    """name '..' wrote the sweep into the working directory (a probe's finding); a key given
    twice was taken silently (the last one), as a scenario file refuses."""
    for bad in ("..", ".", "a/b", ""):
        with pytest.raises(ScenarioError, match="name"):
            sweep_file(tmp_path, name=bad)
    p = tmp_path / "dup.yaml"
    p.write_text(f"name: d\nscenario: {short2(tmp_path)}\nvariants: 2\nvariants: 3\n")
    with pytest.raises(ScenarioError, match=r"duplicate key 'variants' at line 4 \(first given at line 3\)"):
        load_sweep(p)


def test_a_scheduler_address_that_is_not_a_dask_scheduler_is_one_line_exit_2(tmp_path, monkeypatch):
    """A probe pointed sweeps at a server of another protocol: one answering HTTP garbage gave a
    40-line traceback (numpy asked for 3 EiB) and exit 1; one that accepts and never answers
    hung without a limit; tls:// and ucx:// gave tracebacks. Each is now one SweepError line
    (exit 2) within the connection timeout and its margin, and nothing is written."""
    import socket
    import threading
    import time
    from pyid import sweep
    from pyid.errors import SweepError
    monkeypatch.setattr(sweep, "CONNECT_TIMEOUT_S", 1.0)
    spec = sweep_file(tmp_path, variants=2, records=False)

    def server(reply: bytes | None):
        srv = socket.socket()
        srv.bind(("127.0.0.1", 0))
        srv.listen(8)
        held = []

        def serve():
            while True:
                try:
                    c, _ = srv.accept()
                except OSError:
                    return
                if reply is None:
                    held.append(c)            # accepted, never answered
                else:
                    c.sendall(reply)
                    c.close()
        threading.Thread(target=serve, daemon=True).start()
        return srv, held
    for reply in (b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n" * 40, b"\xff" * 6400, None):
        srv, held = server(reply)
        monkeypatch.setenv("PYID_DASK_SCHEDULER", f"tcp://127.0.0.1:{srv.getsockname()[1]}")
        t0 = time.monotonic()
        with pytest.raises(SweepError) as ei:
            run_sweep(spec, tmp_path / "out")
        assert time.monotonic() - t0 < 15 and "\n" not in str(ei.value)
        assert str(ei.value).startswith("sweep: ") and "127.0.0.1" in str(ei.value)
        assert ei.value.exit_code == 2 and not (tmp_path / "out").exists()
        if reply is not None and reply.startswith(b"\xff"):    # named, not "MemoryError: ... EiB"
            assert "did not answer as a Dask scheduler: its reply is not Dask's protocol" in str(ei.value)
        srv.close()
        for c in held:
            c.close()
    monkeypatch.setenv("PYID_DASK_SCHEDULER", "tls://127.0.0.1:1")
    with pytest.raises(SweepError, match="cannot reach the Dask scheduler tls://127.0.0.1:1"):
        run_sweep(spec, tmp_path / "out")


@pytest.mark.parametrize("signame,code", [("SIGINT", 130), ("SIGTERM", 143)])
def test_a_signal_to_the_process_group_of_a_local_sweep_is_one_line_and_leaves_no_variant_folder(
        tmp_path, signame, code):
    """A terminal's Ctrl-C (or a batch system's SIGTERM) reaches every process of the group:
    each local worker printed its KeyboardInterrupt traceback (63 lines of stderr), or died at
    once and left its variant's temporary folder (probes' findings). The sweep's own workers
    ignore both (the client stops them): one line, the signal's exit code, what finished is
    written, no pyid-variant-* folder left in TMPDIR (the FMU cache and Dask's scratch space
    stay, by design)."""
    import os
    import signal
    import subprocess
    import sys
    import time
    spec = sweep_file(tmp_path, variants=60, records=False)     # far from done at the signal
    out, tmp = tmp_path / "out", tmp_path / "tmp"
    tmp.mkdir()
    p = subprocess.Popen([sys.executable, "-m", "pyid", "sweep", spec.source, "--workers", "2", "--out", str(out),
                          "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True, env=dict(os.environ, TMPDIR=str(tmp)))
    t0 = time.monotonic()
    while not (out / "variants").is_dir() or not list((out / "variants").glob("*.json")):
        assert time.monotonic() - t0 < 120 and p.poll() is None, p.communicate()
        time.sleep(0.05)
    os.killpg(p.pid, getattr(signal, signame))
    _, err = p.communicate(timeout=120)
    lines = [line for line in err.splitlines() if line.strip()]
    assert p.returncode == code and len(lines) == 1, err[-3000:]
    assert lines[0].startswith(f"error: sweep t4: interrupted ({signame}); ")
    assert (out / "sweep_summary.csv").is_file() and f"Interrupted** by {signame}" in (out / "report.md").read_text()
    time.sleep(1.0)                                     # the workers' last clean-up
    assert not [x.name for x in tmp.iterdir() if x.name.startswith("pyid-variant-")], list(tmp.iterdir())


def test_one_sweep_at_a_time_per_folder_and_no_folder_inside_a_run_or_odd_entries(tmp_path, client):
    """Probe findings: two sweeps into one folder both exited 0, the second deleting the first's
    results; a sweep into a run's controller/ was wiped by the run's next export; a folder named
    report.md gave a traceback, a symlinked variants/ let the sweep overwrite and delete files
    elsewhere, an over-long path gave a traceback. Each is one SweepError line, exit 2, and
    nothing changes."""
    import os
    from pyid.errors import SweepError
    from pyid.sweep import check_out, lock_out
    spec = sweep_file(tmp_path, variants=2, records=False)
    busy = tmp_path / "busy"
    busy.mkdir()
    fd = lock_out(busy)
    try:
        with pytest.raises(SweepError, match=rf"is in use by PID {os.getpid()} \(another sweep"):
            run_sweep(spec, busy, client=client)
    finally:
        os.close(fd)
    assert len(run_sweep(spec, busy, client=client)) == 2          # free again: it runs
    run = tmp_path / "run"
    (run / "controller").mkdir(parents=True)
    (run / ".pyid-results").write_text("")
    with pytest.raises(SweepError, match="is inside the results folder .* of a pyid run"):
        run_sweep(spec, run / "controller", client=client)
    odd = tmp_path / "odd"
    (odd / "report.md").mkdir(parents=True)
    (odd / ".pyid-sweep").touch()
    with pytest.raises(SweepError, match=r"report\.md is not a regular file"):
        check_out(odd)
    elsewhere = tmp_path / "userdata"
    elsewhere.mkdir()
    (elsewhere / "0.json").write_text("mine")
    linked = tmp_path / "linked"
    linked.mkdir()
    (linked / ".pyid-sweep").touch()
    (linked / "variants").symlink_to(elsewhere)
    with pytest.raises(SweepError, match="is a symbolic link or a file"):
        run_sweep(spec, linked, client=client)
    assert (elsewhere / "0.json").read_text() == "mine"
    with pytest.raises(SweepError, match="cannot use the output folder"):
        check_out(tmp_path / ("x" * 300))
    mine = tmp_path / "mine"                 # a user's own sweep.csv and report.md: not an older sweep
    mine.mkdir()
    (mine / "sweep.csv").write_text("a,b\n")
    (mine / "report.md").write_text("notes")
    with pytest.raises(SweepError, match="holds files a sweep did not write"):
        check_out(mine)


def test_a_call_the_scheduler_does_not_answer_is_bounded():
    """A frozen scheduler (SIGSTOP: its connections stay open) held the sweep for good, signals
    too (a probe's finding): the client's calls to it are bounded (SchedulerLost)."""
    import time
    from pyid.sweep import SchedulerLost, _bounded
    t0 = time.monotonic()
    with pytest.raises(SchedulerLost, match="did not answer a test within 0.3 s"):
        _bounded(lambda: time.sleep(5), 0.3, "a test")
    assert time.monotonic() - t0 < 2
    assert _bounded(lambda: 42, 1.0, "x") == 42
    with pytest.raises(ZeroDivisionError):
        _bounded(lambda: 1 / 0, 1.0, "x")


@pytest.mark.parametrize("x", [-0.1, 1.0, True])
def test_a_perturbation_outside_0_to_1_is_bad_input(tmp_path, x):
    """perturb is a relative +-X: a negative one crashed with numpy's 'high - low < 0' (exit 1,
    which a sweep gives for failed variants); from 1 on a parameter could change sign."""
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump({"name": "x", "scenario": str(ROOT / "scenarios" / "short.yaml"),
                                 "variants": 2, "perturb": {"k": x}}))
    with pytest.raises(ScenarioError, match=r"bad\.yaml: key 'perturb(\.k': |': a boolean at 'k')"):
        load_sweep(p)


def test_a_users_variant_file_named_with_a_leading_zero_is_kept(tmp_path, client):
    """variants/007.json is no name a sweep writes (it writes 7.json): a rerun deleted it."""
    spec = sweep_file(tmp_path, variants=2)
    out = tmp_path / "s"
    run_sweep(spec, out, progress=False, client=client)
    (out / "variants" / "007.json").write_text("{}\n")
    run_sweep(spec, out, progress=False, client=client)
    assert (out / "variants" / "007.json").read_text() == "{}\n"


def test_perturbing_the_loops_input_is_bad_input(tmp_path):
    """perturb: {q_CH_cmd: 0.1} ran every variant the same (the controller sets the input):
    exit 0, nothing perturbed (a probe's finding)."""
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump({"name": "x", "scenario": str(short2(tmp_path)), "variants": 2,
                                 "perturb": {"q_CH_cmd": 0.1}}))
    from pyid.sweep import variant_jobs        # the sweep's first step, before any cluster
    with pytest.raises(ScenarioError, match=r"'q_CH_cmd' is a signal the scenario maps of CSTR\.fmu"):
        variant_jobs(load_sweep(p))


def test_an_empty_scheduler_address_is_refused_not_taken_for_the_local_cluster(tmp_path):
    """scheduler: "" ran the sweep on a local cluster, silently (a probe's find)."""
    from pyid.errors import ScenarioError
    with pytest.raises(ScenarioError, match=r"sweep.yaml: key 'scheduler': String should have at least 1 character"):
        sweep_file(tmp_path, scheduler="")


def test_a_check_across_the_keys_of_a_mapping_says_no_got_dict(tmp_path):
    """The weight-ratio check ended in "(got dict)" (a probe's find): a check across the keys of
    a mapping names them itself."""
    from pyid.errors import ScenarioError
    d = yaml.safe_load((ROOT / "scenarios" / "short.yaml").read_text())
    d["plant"]["fmu"] = str(ROOT / "fmus" / "CSTR.fmu")
    d["design"].update(mu=1e-300, phi=1e300)
    p = tmp_path / "w.yaml"
    p.write_text(yaml.safe_dump(d))
    from pyid.scenario import load_scenario
    with pytest.raises(ScenarioError) as ei:
        load_scenario(p)
    assert str(ei.value).endswith("the design needs 1e-290 <= phi/mu <= 1e290; it depends on the ratio alone)")


def test_the_local_clusters_workers_log_only_critical_errors(tmp_path):
    """A Ctrl-C to the process group: a worker whose last heartbeat met the scheduler the client
    had already closed printed a 28-line ERROR traceback after the sweep's one line (seen once
    in CI). The local cluster's workers (whose stderr is the terminal's) log only CRITICAL; the
    sweep says what happened itself."""
    from pyid.sweep import _client

    def levels():
        import logging
        return sorted({logging.getLogger(n).getEffectiveLevel() for n in
                       ("distributed", "distributed.worker", "distributed.comm", "distributed.core",
                        "distributed.utils_comm", "distributed.nanny")})
    spec = sweep_file(tmp_path, variants=1, workers=1, records=False)
    client, cluster = _client(spec, 1)
    try:
        assert list(client.run(levels).values()) == [[50]]
    finally:
        client.close()
        cluster.close()


def test_a_variant_whose_noisy_record_misses_its_set_point_shows_why_it_is_not_stable(tmp_path, client):
    """stable reads both tail errors (the noise-free reference's and the noisy record's), but
    sweep.csv showed only the noise-free one: stable=False next to a tail error of 0.2 % of
    the step, and nothing said why (a probe's find). With phi/mu = 1e-2 and sigma = 0.1 K the
    amplified noise holds the valve on a limit while the noise-free reference converges;
    sweep.csv carries record_tail_error, and stable follows both."""
    import numpy as np
    sc = yaml.safe_load((ROOT / "scenarios" / "paper.yaml").read_text())
    sc["plant"]["fmu"] = str(ROOT / "fmus" / "CSTR.fmu")
    sc.update(estimations=1, noise={"sigma": 0.1, "seed": 3})
    sc["design"]["phi"] = 1e-2 * sc["design"]["mu"]
    (tmp_path / "fast.yaml").write_text(yaml.safe_dump(sc))
    spec = sweep_file(tmp_path, variants=2, records=False, scenario=str(tmp_path / "fast.yaml"))
    run_sweep(spec, tmp_path / "o", progress=False, client=client)
    t = pd.read_csv(tmp_path / "o" / "sweep.csv")
    assert list(t.columns[t.columns.get_loc("tail_error"):][:2]) == ["tail_error", "record_tail_error"]
    assert (t["tail_error"] < 0.05 * 3.0).all() and (t["record_tail_error"] > 0.05 * 3.0).all()
    assert not t["stable"].any()
    assert list(t["stable"]) == list(np.maximum(t["tail_error"], t["record_tail_error"]) < 0.05 * 3.0)
    assert "`record_tail_error`" in (tmp_path / "o" / "report.md").read_text()


def _space_sweep(tmp_path, **extra):
    """A sweep over the FMI 3 state-space FMU (arrays A, B, C, D of shape (1, 1))."""
    sc = yaml.safe_load((ROOT / "scenarios" / "state_space.yaml").read_text())
    sc["plant"]["fmu"] = str(ROOT / "fmus" / "vendor" / "StateSpace.fmu")
    sc["horizon"] = 1500.0
    (tmp_path / "space.yaml").write_text(yaml.safe_dump(sc))
    doc = {"name": "space", "scenario": "space.yaml", "variants": 3, "seed": 2, "records": False, **extra}
    p = tmp_path / "sweep.yaml"
    p.write_text(yaml.safe_dump(doc))
    return load_sweep(p)


def test_an_array_element_is_swept_and_identified_exactly(tmp_path):
    """perturb 'B[1,1]': each variant's plant has that B, and the identified numerator follows it
    (a linear plant: the ratio of numerators is the ratio of the B's). A whole array in
    'perturb' crashed the sweep with a traceback (exit 1): the FMU's start string was read."""
    import hashlib
    from pyid.sweep import _cached_fmu, plant_start_values, run_variant, variant_jobs
    spec = _space_sweep(tmp_path, perturb={"B[1,1]": 0.2}, overrides={2: {"A": [[-0.004]]}})
    scenario, fmu_path, blob, sha, jobs = variant_jobs(spec)
    arrays = scenario["__arrays__"]
    assert arrays == {"B": ([-0.012], (1, 1))}                   # the scenario's B, not the FMU's
    b = {i: jobs[i][0]["B[1,1]"] for i in range(3)}
    assert len(set(b.values())) == 3 and all(-0.0144 <= x <= -0.0096 for x in b.values())
    assert plant_start_values(jobs[2][0], arrays) == {"A": [[-0.004]], "B": [[b[2]]]}
    # a scalar another variant overrides: the others run with (and report) its base value
    jobs2 = variant_jobs(_space_sweep(tmp_path, overrides={1: {"x0": [0.5]}, 2: {"A[1,1]": -0.004}}))[4]
    a0 = -0.0033333333333333335                                   # the scenario's A
    assert jobs2[0][0] == {"A[1,1]": a0} and jobs2[1][0] == {"A[1,1]": a0, "x0": [0.5]}
    assert jobs2[2][0] == {"A[1,1]": -0.004}
    # but not into an array the variant overrides whole: the base element replaced the override
    # (an external-cluster probe: A overridden to -0.004 ran, and was identified, at -0.00333)
    spec3 = _space_sweep(tmp_path, overrides={1: {"A": [[-0.004]]}, 2: {"A[1,1]": -0.005}})
    scenario3, _, _, _, jobs3 = variant_jobs(spec3)
    assert jobs3[1][0] == {"A": [[-0.004]]} and jobs3[0][0] == {"A[1,1]": a0}
    assert plant_start_values(jobs3[1][0], scenario3["__arrays__"]) == {"A": [[-0.004]]}
    _cached_fmu(blob, hashlib.sha256(blob).hexdigest(), fmu_path.name)
    rows = {i: run_variant(scenario, sha, fmu_path.name, i, *jobs[i], records=False)["row"] for i in range(3)}
    assert all(r["status"] == "ok" for r in rows.values()), [r.get("error") for r in rows.values()]
    num = {i: float(r["model_num"]) for i, r in rows.items()}
    assert num[1] / num[0] == pytest.approx(b[1] / b[0], rel=1e-6)
    # A overridden: the FMU's forward Euler at 1 s has the pole 1 - 0.004, i.e. s = ln(0.996)
    import math
    assert float(rows[2]["model_den"].split()[1]) == pytest.approx(-math.log(1 - 0.004), rel=1e-5)
    assert rows[0]["param_B[1,1]"] == b[0]


def test_array_parameters_a_sweep_cannot_take_are_refused_in_one_line_each(tmp_path):
    from pyid.sweep import variant_jobs
    with pytest.raises(ScenarioError, match=r"key 'perturb': 'B' is an array of shape \(1, 1\) in "
                                            r"StateSpace.fmu: perturb its elements, e.g. 'B\[1,1\]'"):
        variant_jobs(_space_sweep(tmp_path, perturb={"B": 0.2}))
    with pytest.raises(ScenarioError, match=r"'B\[2,1\]': index out of range for 'B' of shape \(1, 1\)"):
        variant_jobs(_space_sweep(tmp_path, perturb={"B[2,1]": 0.2}))
    with pytest.raises(ScenarioError, match=r"'B\[1\]': 'B' has shape \(1, 1\): give 2 indices, e.g. 'B\[1,1\]'"):
        variant_jobs(_space_sweep(tmp_path, perturb={"B[1]": 0.2}))
    with pytest.raises(ScenarioError, match=r"key 'perturb': 'm' is a UInt64 in StateSpace.fmu: a relative "
                                            r"perturbation would not be a whole number"):
        variant_jobs(_space_sweep(tmp_path, perturb={"m": 0.2}))
    with pytest.raises(ScenarioError, match=r"key 'overrides.1': .*start value 'A' has 2 values; 'A' has 1"):
        variant_jobs(_space_sweep(tmp_path, overrides={1: {"A": [[-0.004, 0.0]]}}))


def test_several_problems_of_a_sweep_file_are_one_error_line_each(tmp_path):
    import subprocess
    import sys
    _space_sweep(tmp_path)
    doc = yaml.safe_load((tmp_path / "sweep.yaml").read_text())
    doc.update(variants=0, workers=0)
    (tmp_path / "sweep.yaml").write_text(yaml.safe_dump(doc))
    out = subprocess.run([sys.executable, "-m", "pyid", "sweep", str(tmp_path / "sweep.yaml")],
                         capture_output=True, text=True, timeout=120, cwd=tmp_path)
    lines = [x for x in out.stderr.splitlines() if x.strip()]
    assert out.returncode == 2 and len(lines) == 2, out.stderr
    assert all(x.startswith(f"error: {tmp_path / 'sweep.yaml'}: key '") for x in lines), out.stderr


def test_a_local_workers_warnings_are_one_line_as_the_commands(client):
    """An FMU's warnings (pyid.FmuWarning) in a local worker came with the source line of the
    warnings.warn call under each, two lines per warning in the terminal."""
    import warnings
    from pyid.sweep import LocalWorkerPlugin
    client.register_plugin(LocalWorkerPlugin(), name="pyid-local-worker-test")
    got = client.run(lambda: warnings.formatwarning("FaultyTank.fmu (plant) logged a warning: x",
                                                    UserWarning, "fmu_log.py", 203))
    assert set(got.values()) == {"warning: FaultyTank.fmu (plant) logged a warning: x\n"}


def test_bench_md_tells_which_sweep_blocks_were_steady(tmp_path, monkeypatch):
    """pyid.bench.main with its measurements replaced by fixed figures: BENCH.md judges the
    goals and says, per sweep block, whether the machine held its speed; an unsteady
    speed-up is marked so next to its goal."""
    from pyid import bench, sweep

    def st(x):
        return {"median": x, "min": x, "max": x, "repeats": 1}
    blocks = {"median": 1.95, "min": 1.9, "max": 2.0, "repeats": 3, "block_ratios": [1.9, 1.5, 1.95, 2.0],
              "t_1_worker_s": [6.0] * 8, "t_2_workers_s": [3.1] * 8, "variants": 20, "steady": True,
              "block_steady": [True, False, True, True], "spread": 0.25,
              "probe_ms": [[25] * 5, [25, 50, 25, 25, 25], [25] * 5, [25] * 5]}
    monkeypatch.setattr(bench, "closed_loop", lambda: {k: st(1.0) for k in (
        "bare_step_us", "closed_loop_step_us", "closed_loop_per_step_us", "closed_loop_ratio",
        "closed_loop_per_step_ratio")})
    for name in ("simulate_fmu_step_us", "identification_ms_per_iteration", "baselines_ms_per_record",
                 "variant_s", "redesign_screen_ratio", "scenario_process_s"):
        monkeypatch.setattr(bench, name, lambda: st(0.3))
    monkeypatch.setattr(bench, "variant_scaling", lambda: {
        "steps": [1500, 3000], "variant_s": {"1500": st(0.1), "3000": st(0.2)}, "median_s": [0.1, 0.2],
        "fit_fixed_s": 0.0, "fit_s_per_1000_steps": 0.0667, "doubling": st(2.0)})
    monkeypatch.setattr(sweep, "bench_speedup", lambda probe=None: dict(blocks))
    monkeypatch.setattr(bench, "sweep_speedup_ceiling", lambda probe=None: {**blocks, "steady": False,
                                                                             "median": 1.7})
    bench.main(tmp_path)
    md = (tmp_path / "BENCH.md").read_text()
    row = next(ln for ln in md.splitlines() if ln.startswith("| `sweep_speedup_2_workers`"))
    assert "| >= 1.9 (met) |" in row
    ceil = next(ln for ln in md.splitlines() if ln.startswith("| `sweep_speedup_ceiling`"))
    assert "| machine unsteady |" in ceil
    assert ("`sweep_speedup_2_workers`: 3 of its 4 blocks were steady; the median is theirs" in md
            and "1.500 unsteady [25-50 ms]" in md)
    assert "`sweep_speedup_ceiling`: only 3 of its 4 blocks were steady; the median is of all" in md
