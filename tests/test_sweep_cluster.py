"""A sweep on a real Dask cluster: `dask scheduler` and `dask worker` processes started from the
installed package (the venv's bin), on 127.0.0.1, each with a working directory and temporary
folder of its own and no PYTHONPATH; the sweep is run by `pyid sweep` from a third working
directory. Nothing is shared but the scheduler address.

Checks: all variants ok and numerically identical to the same sweep on a LocalCluster; nothing
written under the workers' working directories, and in their temporary folders only the FMU
cache (and Dask's own scratch space); a worker killed mid-variant: the variant is resubmitted
(or had finished), a worker that joins late gets work, exit code 0; a worker without pyid: the
one-line error (exit 2) before any variant is submitted. Every process is stopped by its PID at
the end, also when a test fails.
"""
from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
VOLATILE = {"wall_s", "worker", "attempts", "sweep_fingerprint"}


def env_for(tmp: Path, **extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYID_DASK_SCHEDULER")}
    tmp.mkdir(parents=True, exist_ok=True)
    env.update({"TMPDIR": str(tmp), "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                # the deployment docs' scheduler setting: a worker death fails its variant at
                # once (the client resubmits it once)
                "DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "0",
                # and the workers' (no statistical profiler)
                "DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED": "False"}, **extra)
    return env


class Cluster:
    def __init__(self, base: Path):
        self.base = base
        self.procs: dict[str, subprocess.Popen] = {}
        self.address = None

    def _start(self, name: str, args: list, **env_extra) -> subprocess.Popen:
        cwd, tmp = self.base / name / "cwd", self.base / name / "tmp"
        cwd.mkdir(parents=True)
        log = open(self.base / name / "log.txt", "w")
        p = subprocess.Popen(args, cwd=cwd, env=env_for(tmp, **env_extra), stdout=log,
                             stderr=subprocess.STDOUT, start_new_session=True)
        self.procs[name] = p
        return p

    def start_scheduler(self):
        info = self.base / "scheduler-info" / "scheduler.json"     # read by this test only
        info.parent.mkdir(parents=True)
        self._start("scheduler", [str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
                                  "--no-dashboard", "--scheduler-file", str(info)])
        t0 = time.monotonic()
        while time.monotonic() - t0 < 60:
            if info.is_file():
                try:
                    self.address = json.loads(info.read_text())["address"]
                    return self.address
                except (ValueError, KeyError):
                    pass
            if self.procs["scheduler"].poll() is not None:
                break
            time.sleep(0.1)
        raise RuntimeError(f"dask scheduler did not start: {(self.base / 'scheduler' / 'log.txt').read_text()}")

    def start_worker(self, name: str, *extra):
        return self._start(name, [str(BIN / "dask"), "worker", self.address, "--name", name,
                                  "--nthreads", "1", "--no-nanny", "--no-dashboard",
                                  "--host", "127.0.0.1", *extra])

    def stop(self):
        """Workers first, then the scheduler; each by its PID (SIGTERM, then SIGKILL)."""
        order = [n for n in self.procs if n != "scheduler"] + ["scheduler"] * ("scheduler" in self.procs)
        for name in order:
            p = self.procs[name]
            if p.poll() is None:
                os.kill(p.pid, signal.SIGTERM)
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.kill(p.pid, signal.SIGKILL)
                p.wait(timeout=5)


def client_of(address):
    from dask.distributed import Client
    return Client(address, timeout=10, set_as_default=False)


def wait_workers(address, names, timeout=60):
    with client_of(address) as c:
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            have = {w["name"]: a for a, w in c.scheduler_info(n_workers=-1)["workers"].items()}
            if all(n in have for n in names):
                return {n: have[n] for n in names}
            time.sleep(0.2)
    raise RuntimeError(f"workers {names} did not join {address}")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = Cluster(tmp_path_factory.mktemp("cluster"))
    try:
        c.start_scheduler()
        c.start_worker("w0")
        c.start_worker("w1")
        wait_workers(c.address, ["w0", "w1"])
        yield c
    finally:
        c.stop()


def write_sweep(folder: Path, name: str, variants: int, **extra) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / f"{name}.yaml"
    # short.yaml with a 2500 s record: its 1500 s record ends before the a-priori loop settles,
    # so no variant would be "stabilised" (tail error below 5 % of the step)
    sc = yaml.safe_load((ROOT / "scenarios" / "short.yaml").read_text())
    sc.update(name="short2500", horizon=2500.0)
    sc["plant"]["fmu"] = str(ROOT / "fmus" / "CSTR.fmu")
    (folder / "short2500.yaml").write_text(yaml.safe_dump(sc))
    scenario = str(folder / "short2500.yaml")
    p.write_text(yaml.safe_dump({"name": name, "scenario": scenario,
                                 "variants": variants, "seed": 11, "perturb": {"k": 0.2, "alpha": 0.1},
                                 **extra}))
    return p


def pyid_sweep(cwd: Path, sweep: Path, out: Path, address, timeout=180, **popen):
    env = env_for(cwd.parent / "client-tmp", PYID_DASK_SCHEDULER=address)
    args = [str(BIN / "pyid"), "sweep", str(sweep), "--out", str(out), "--no-progress"]
    if popen:
        return subprocess.Popen(args, cwd=cwd, env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, start_new_session=True)
    return subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def rows(out: Path) -> dict:
    return {p.stem: json.loads(p.read_text()) for p in (out / "variants").glob("*.json")}


def files_under(d: Path) -> list:
    return sorted(str(p.relative_to(d)) for p in d.rglob("*"))


def test_cluster_sweep_matches_local_cluster_and_writes_nothing_on_workers(cluster, tmp_path):
    from pyid.sweep import load_sweep, run_sweep
    client_dir = tmp_path / "client" / "cwd"
    client_dir.mkdir(parents=True)
    sweep = write_sweep(tmp_path / "sweeps", "remote4", 4)
    t0 = time.monotonic()
    r = pyid_sweep(client_dir, sweep, client_dir / "out", cluster.address)
    wall = time.monotonic() - t0
    assert r.returncode == 0, r.stderr
    assert "4/4 stabilised, 0 failed" in r.stdout, r.stdout
    remote = rows(client_dir / "out")
    assert sorted(remote) == ["0", "1", "2", "3", "nominal"]
    assert all(v["status"] == "ok" for v in remote.values())
    workers_used = {v["worker"] for v in remote.values()}
    assert len(workers_used) == 2, workers_used          # both workers ran variants

    # the same sweep on a LocalCluster: identical numbers, identical records
    os.environ.pop("PYID_DASK_SCHEDULER", None)
    run_sweep(load_sweep(sweep), tmp_path / "local", workers=2, progress=False)
    local = rows(tmp_path / "local")
    assert sorted(local) == sorted(remote)
    for k in remote:
        a = {x: y for x, y in remote[k].items() if x not in VOLATILE}
        b = {x: y for x, y in local[k].items() if x not in VOLATILE}
        assert a == b, k
        with np.load(client_dir / "out" / "variants" / f"{k}.npz") as za, \
                np.load(tmp_path / "local" / "variants" / f"{k}.npz") as zb:
            for sig in ("t", "r", "y", "u"):
                assert np.array_equal(za[sig], zb[sig]), (k, sig)

    # nothing written under the workers' working directories; in their temporary folders only
    # the FMU cache (by sha256) and Dask's scratch space; no variant folder left behind
    sha = hashlib.sha256((ROOT / "fmus" / "CSTR.fmu").read_bytes()).hexdigest()
    for w in ("w0", "w1"):
        assert files_under(cluster.base / w / "cwd") == [], w
        tmp = cluster.base / w / "tmp"
        top = {p.name for p in tmp.iterdir()}
        cache = f"pyid-fmu-cache-{os.getuid()}"
        assert top <= {cache, "dask-scratch-space"}, (w, top)
        assert files_under(tmp / cache) == [sha, f"{sha}/CSTR.fmu"]
        assert hashlib.sha256((tmp / cache / sha / "CSTR.fmu").read_bytes()).hexdigest() == sha
    assert files_under(cluster.base / "scheduler" / "cwd") == []
    # the client wrote its results where it was asked to, and only there
    assert {p.split("/")[0] for p in files_under(client_dir)} == {"out"}
    for f in ("sweep.csv", "sweep_summary.csv", "report.md", "envelope.png", "scatter.png"):
        assert (client_dir / "out" / f).is_file(), f
    print(f"remote sweep of 4 variants: {wall:.1f} s")


def test_killed_worker_variant_is_resubmitted_and_late_worker_gets_work(cluster, tmp_path):
    client_dir = tmp_path / "client" / "cwd"
    client_dir.mkdir(parents=True)
    # longer variants (3 estimations) so that the kill lands in the middle of one
    sc = yaml.safe_load((ROOT / "scenarios" / "short.yaml").read_text())
    sc.update(name="short3", estimations=3, horizon=2500.0)   # 2500 s: the loop settles (see above)
    sc["plant"]["fmu"] = str(ROOT / "fmus" / "CSTR.fmu")
    (tmp_path / "sweeps").mkdir()
    (tmp_path / "sweeps" / "short3.yaml").write_text(yaml.safe_dump(sc))
    sweep = write_sweep(tmp_path / "sweeps", "kill8", 8, scenario="short3.yaml", records=False)
    victims = wait_workers(cluster.address, ["w0"])
    proc = pyid_sweep(client_dir, sweep, client_dir / "out", cluster.address, popen=True)
    killed_key = None
    try:
        with client_of(cluster.address) as c:
            t0 = time.monotonic()
            while time.monotonic() - t0 < 90 and killed_key is None:
                keys = c.processing(workers=[victims["w0"]]).get(victims["w0"], [])
                keys = [k for k in keys if "kill8-variant" in str(k)]
                if keys:                      # within ~30 ms of its start, of a ~1 s variant
                    os.kill(cluster.procs["w0"].pid, signal.SIGKILL)
                    killed_key = str(keys[0])
                time.sleep(0.02)
        assert killed_key is not None, "no variant ever ran on w0"
        cluster.start_worker("w2")            # joins while the sweep runs
        out, err = proc.communicate(timeout=150)
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 0, err
    assert "8/8 stabilised, 0 failed" in out, out + err
    res = rows(client_dir / "out")
    assert all(v["status"] == "ok" for v in res.values())
    name = killed_key.split("-")[2]           # <sweep>-variant-<name>-<run id>-<attempt>
    v = res[name]
    # resubmitted after the kill, on another worker (or it had just finished on w0)
    assert (v["attempts"] == 2 and v["worker"] != victims["w0"]) or \
        (v["attempts"] == 1 and v["worker"] == victims["w0"]), v
    assert v["attempts"] == 2, f"variant {name} finished before the kill"
    late = wait_workers(cluster.address, ["w2"])["w2"]
    assert any(r["worker"] == late for r in res.values()), {k: r["worker"] for k, r in res.items()}


def test_worker_without_pyid_is_one_line_error_before_any_submission(cluster, tmp_path):
    hide = tmp_path / "hide_pyid.py"          # this worker's environment lacks pyid
    hide.write_text("import sys\nsys.modules['pyid'] = None\n")
    cluster.start_worker("nopyid", "--preload", str(hide))
    bad = wait_workers(cluster.address, ["nopyid"])["nopyid"]
    client_dir = tmp_path / "client" / "cwd"
    client_dir.mkdir(parents=True)
    sweep = write_sweep(tmp_path / "sweeps", "envcheck", 4)
    t0 = time.monotonic()
    r = pyid_sweep(client_dir, sweep, client_dir / "out", cluster.address, timeout=60)
    assert r.returncode == 2, r.stdout + r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    from pyid import __version__
    assert lines[0].startswith("error: sweep: environment differs from the client's: ")
    assert f"worker {bad} has no pyid (install pyid=={__version__})" in lines[0], lines[0]
    assert "scheduler" not in lines[0].split(": ", 2)[2]          # only the bad worker is named
    assert not (client_dir / "out").exists()          # nothing written, nothing removed
    print(f"environment error after {time.monotonic() - t0:.1f} s")

    def prefixes():
        with client_of(cluster.address) as c:
            return c.run_on_scheduler(lambda dask_scheduler: sorted(dask_scheduler.task_prefixes))
    assert "envcheck-variant" not in prefixes()        # the scheduler never saw a variant
    # without that worker the same sweep runs (and its tasks do show up on the scheduler)
    os.kill(cluster.procs["nopyid"].pid, signal.SIGTERM)
    cluster.procs["nopyid"].wait(timeout=20)
    with client_of(cluster.address) as c:
        t1 = time.monotonic()
        while bad in c.scheduler_info(n_workers=-1)["workers"] and time.monotonic() - t1 < 20:
            time.sleep(0.1)
    r = pyid_sweep(client_dir, sweep, client_dir / "out", cluster.address)
    assert r.returncode == 0, r.stderr
    assert "envcheck-variant" in prefixes()


def test_a_scheduler_killed_mid_sweep_is_one_line_exit_2_and_resume_completes_it(tmp_path):
    """A probe killed the scheduler during a sweep: a Dask traceback, exit 1, no summary, no
    report. Now one line (exit 2) naming the loss and --resume, sweep_summary.csv and report.md
    of the variants that finished; --resume on a new cluster runs the others, and the rows
    equal those of an uninterrupted sweep on a LocalCluster."""
    from pyid.sweep import load_sweep, run_sweep
    c = Cluster(tmp_path / "c1")
    client_dir = tmp_path / "client" / "cwd"
    client_dir.mkdir(parents=True)
    sweep = write_sweep(tmp_path / "sweeps", "lost8", 8, records=False)
    out = client_dir / "out"
    try:
        c.start_scheduler()
        c.start_worker("w0")
        wait_workers(c.address, ["w0"])
        p = pyid_sweep(client_dir, sweep, out, c.address, popen=True)
        t0 = time.monotonic()
        while not list((out / "variants").glob("*.json")) and time.monotonic() - t0 < 120:
            time.sleep(0.1)
        os.kill(c.procs["scheduler"].pid, signal.SIGKILL)
        stdout, stderr = p.communicate(timeout=120)
    finally:
        c.stop()
    err = [line for line in stderr.splitlines() if line.strip()]
    assert p.returncode == 2, stderr
    assert len(err) == 1 and err[0].startswith("error: sweep lost8: the connection to the Dask scheduler "
                                               "was lost ("), stderr
    assert "run again with --resume" in err[0]
    done = rows(out)
    assert 1 <= len(done) < 8
    assert (out / "sweep_summary.csv").is_file()
    assert "**Interrupted** by the loss of the scheduler" in (out / "report.md").read_text()
    c2 = Cluster(tmp_path / "c2")
    try:
        c2.start_scheduler()
        c2.start_worker("w0")
        wait_workers(c2.address, ["w0"])
        env = env_for(tmp_path / "client-tmp2", PYID_DASK_SCHEDULER=c2.address)
        r = subprocess.run([str(BIN / "pyid"), "sweep", str(sweep), "--out", str(out), "--no-progress",
                            "--resume"], cwd=client_dir, env=env, capture_output=True, text=True, timeout=300)
    finally:
        c2.stop()
    assert r.returncode == 0, r.stderr
    os.environ.pop("PYID_DASK_SCHEDULER", None)
    run_sweep(load_sweep(sweep), tmp_path / "local", workers=1, progress=False)
    remote, local = rows(out), rows(tmp_path / "local")
    assert sorted(remote) == sorted(local) == [str(i) for i in range(8)]
    for k in remote:
        assert {x: y for x, y in remote[k].items() if x not in VOLATILE} == \
            {x: y for x, y in local[k].items() if x not in VOLATILE}, k


def test_a_frozen_scheduler_is_lost_after_the_timeout_not_waited_for_forever(tmp_path, monkeypatch):
    """A probe froze the scheduler (SIGSTOP) mid-sweep: the sweep hung for good, Ctrl-C and
    SIGTERM too. Its calls are bounded: the scheduler is lost after SCHEDULER_TIMEOUT_S (2 s
    here), what finished is written, one SweepError line."""
    import threading
    from pyid import sweep
    from pyid.errors import SweepError
    from pyid.sweep import load_sweep, run_sweep
    monkeypatch.setattr(sweep, "SCHEDULER_TIMEOUT_S", 2.0)
    monkeypatch.setattr(sweep, "CLEANUP_TIMEOUT_S", 2.0)
    c = Cluster(tmp_path / "c")
    out = tmp_path / "out"
    sweep_path = write_sweep(tmp_path / "sweeps", "frozen8", 8, records=False)
    try:
        c.start_scheduler()
        c.start_worker("w0")
        wait_workers(c.address, ["w0"])
        monkeypatch.setenv("PYID_DASK_SCHEDULER", c.address)

        def freeze():
            t0 = time.monotonic()
            while not list((out / "variants").glob("*.json")) if (out / "variants").is_dir() else True:
                if time.monotonic() - t0 > 120:
                    return
                time.sleep(0.05)
            os.kill(c.procs["scheduler"].pid, signal.SIGSTOP)
        threading.Thread(target=freeze, daemon=True).start()
        t0 = time.monotonic()
        with pytest.raises(SweepError) as ei:
            run_sweep(load_sweep(sweep_path), out, progress=False)
        took = time.monotonic() - t0
    finally:
        if c.procs.get("scheduler") and c.procs["scheduler"].poll() is None:
            os.kill(c.procs["scheduler"].pid, signal.SIGCONT)
        c.stop()
    msg = str(ei.value)
    assert "the connection to the Dask scheduler was lost" in msg and "did not answer" in msg, msg
    assert took < 90 and (out / "sweep_summary.csv").is_file()
    assert "**Interrupted** by the loss of the scheduler" in (out / "report.md").read_text()


def test_a_stopped_worker_is_named_by_the_environment_check_not_waited_for(tmp_path, monkeypatch):
    """A worker that does not answer (SIGSTOP here: its connections stay open) held the
    environment check, and with it the sweep, for good. The check is bounded
    (ENV_CHECK_TIMEOUT_S, 2 s here): one SweepError line naming that worker alone, before any
    variant is submitted, nothing written; once it answers again the sweep runs."""
    from pyid import sweep
    from pyid.errors import SweepError
    from pyid.sweep import load_sweep, run_sweep
    monkeypatch.setattr(sweep, "ENV_CHECK_TIMEOUT_S", 2.0)
    c = Cluster(tmp_path / "c")
    out = tmp_path / "out"
    sweep_path = write_sweep(tmp_path / "sweeps", "stopped2", 2, records=False)
    try:
        c.start_scheduler()
        c.start_worker("w0")
        c.start_worker("w1")
        addr = wait_workers(c.address, ["w0", "w1"])
        monkeypatch.setenv("PYID_DASK_SCHEDULER", c.address)
        os.kill(c.procs["w1"].pid, signal.SIGSTOP)
        t0 = time.monotonic()
        with pytest.raises(SweepError) as ei:
            run_sweep(load_sweep(sweep_path), out, progress=False)
        took = time.monotonic() - t0
        msg = str(ei.value)
        assert msg == (f"sweep: 1 worker(s) did not answer the environment check within 2 s (stopped, "
                       f"hung or overloaded): {addr['w1']}; restart them or remove them from the cluster"), msg
        assert took < 30 and not out.exists()
        os.kill(c.procs["w1"].pid, signal.SIGCONT)
        table = run_sweep(load_sweep(sweep_path), out, progress=False)
        assert list(table["status"]) == ["ok", "ok"]
    finally:
        if c.procs.get("w1") and c.procs["w1"].poll() is None:
            os.kill(c.procs["w1"].pid, signal.SIGCONT)
        c.stop()


def test_a_scheduler_killed_while_the_sweep_waits_for_workers_is_named_as_lost(tmp_path, monkeypatch):
    """A scheduler with no worker yet, killed while the sweep waits for its first one, was
    reported as "no worker joined within 60 s" (after the whole wait). Now the loss is named,
    and no folder is made."""
    import threading
    from pyid import sweep
    from pyid.errors import SweepError
    from pyid.sweep import load_sweep, run_sweep
    monkeypatch.setattr(sweep, "WORKER_WAIT_S", 20.0)
    c = Cluster(tmp_path / "c")
    out = tmp_path / "out"
    sweep_path = write_sweep(tmp_path / "sweeps", "nowork", 2, records=False)
    try:
        c.start_scheduler()
        monkeypatch.setenv("PYID_DASK_SCHEDULER", c.address)
        threading.Timer(2.0, lambda: os.kill(c.procs["scheduler"].pid, signal.SIGKILL)).start()
        with pytest.raises(SweepError) as ei:
            run_sweep(load_sweep(sweep_path), out, progress=False)
    finally:
        c.stop()
    msg = str(ei.value)
    assert msg.startswith(f"sweep: the connection to the Dask scheduler {c.address} (from "
                          "PYID_DASK_SCHEDULER) was lost while waiting for its first worker: "), msg
    assert not out.exists()
