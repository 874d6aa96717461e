"""Issue 10: no command loses or mixes data, every input is bounded, every stop is recorded.

One test (or one parametrised test) per item of the issue; each fails on the code before it.
Nothing here writes outside pytest's temporary folders: golden folders are temporary copies.
"""
import hashlib
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import pandas as pd
import pytest
import yaml

from pyid import golden
from pyid.cosim import ReferenceBlock, Recorder, WiringError, run
from pyid.errors import GoldenError, PlantError, ResultsError, ResultsLockedError, ScenarioError
from pyid.plant import FMUPlant, check_archive, extract_fmu
from pyid.results import LOCK_NAME, ResultWriter
from pyid.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
CSTR = ROOT / "fmus" / "CSTR.fmu"
SHORT = (ROOT / "scenarios" / "short.yaml").read_text().replace("../fmus/CSTR.fmu", str(CSTR))


def scenario_file(tmp_path, text=SHORT, name="s.yaml", **replace) -> Path:
    for a, b in replace.items():
        assert a in text, a
        text = text.replace(a, b)
    p = tmp_path / name
    p.write_text(text)
    return p


def doc(**updates) -> str:
    d = yaml.safe_load(SHORT)
    for dotted, v in updates.items():
        node = d
        *head, last = dotted.split("__")
        for h in head:
            node = node.setdefault(h, {})
        node[last] = v
    return yaml.safe_dump(d)


def cli(*args, cwd=ROOT, **kw):
    return subprocess.run([sys.executable, "-m", "pyid", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, **kw)


def popen(*args, cwd=ROOT):
    return subprocess.Popen([sys.executable, "-m", "pyid", *map(str, args)], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def tree_hash(root: Path, skip=()) -> dict:
    """path -> sha256 (files), 'dir' or 'link -> target' for everything under root."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        d = Path(dirpath)
        if any(d == s or s in d.parents for s in skip):
            continue
        for n in dirnames + filenames:
            p = d / n
            if p in skip:
                continue
            if p.is_symlink():
                out[str(p)] = f"link -> {os.readlink(p)}"
            elif p.is_dir():
                out[str(p)] = "dir"
            else:
                out[str(p)] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def wait_for(pred, timeout=60.0, what="condition"):
    t0 = time.monotonic()
    while not pred():
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.01)


def status(d: Path) -> str:
    try:
        return (d / "status.txt").read_text()
    except OSError:
        return ""


# -- inputs accepted that should not be -------------------------------------------------------

@pytest.mark.parametrize("key,value", [
    ("setpoint", [{"time": 0.0, "value": 303.15}, {"time": 50.0, "value": float("nan")}]),
    ("operating_point__u", float("inf")),
    ("noise__sigma", float("nan")),
    ("plant__start_values", {"k": float("nan")}),
    ("nominal__linearise__start_values", {"E": float("-inf")}),
    ("horizon", float("inf")),
    ("design__observer", [float("nan")]),
    ("plant__input__range", [0.0, float("inf")]),
])
def test_nan_and_inf_are_refused_with_the_key(tmp_path, key, value):
    p = scenario_file(tmp_path, doc(**{key: value}))
    with pytest.raises(ScenarioError) as e:
        load_scenario(p)
    msg = str(e.value)
    assert msg.startswith(str(p)) and key.split("__")[0] in msg and "finite" in msg


def test_duplicate_yaml_key_names_both_lines(tmp_path):
    p = scenario_file(tmp_path, SHORT + "horizon: 3000.0\n")
    first = SHORT.splitlines().index("horizon: 1500.0") + 1
    last = len(SHORT.splitlines()) + 1
    with pytest.raises(ScenarioError, match=rf"duplicate key 'horizon' at line {last} "
                                            rf"\(first given at line {first}\)"):
        load_scenario(p)
    assert "  output: {name: T" in SHORT
    nested = SHORT.replace("  output: {name: T", "  output: {name: T, name: q_CH", 1)
    with pytest.raises(ScenarioError, match="duplicate key 'name'"):
        load_scenario(scenario_file(tmp_path, nested, name="n.yaml"))


@pytest.mark.parametrize("steps,expect", [
    ([(0, 303.15), (50, 306.15), (50, 307.15)], "duplicate time"),
    ([(0, 303.15), (60, 306.15), (50, 307.15)], "before the previous"),
    ([(0, 303.15), (1500, 306.15)], "not inside the horizon"),
    ([(0, 303.15), (9000, 306.15)], "not inside the horizon"),
])
def test_setpoint_times_distinct_and_inside_horizon(tmp_path, steps, expect):
    p = scenario_file(tmp_path, doc(setpoint=[{"time": float(t), "value": v} for t, v in steps]))
    with pytest.raises(ScenarioError, match=expect) as e:
        load_scenario(p)
    assert "setpoint" in str(e.value)


@pytest.mark.parametrize("name", ["..", ".", "", "a/b", "../x", "1abc", "-x", "a b", "a.b"])
def test_names_are_identifiers(tmp_path, name):
    p = scenario_file(tmp_path, doc(name=name))
    with pytest.raises(ScenarioError, match=r"key 'name'"):
        load_scenario(p)


def test_binary_scenario_file_names_the_file(tmp_path):
    p = tmp_path / "scenario.yaml"
    p.write_bytes(CSTR.read_bytes()[:4000])
    with pytest.raises(ScenarioError) as e:
        load_scenario(p)
    assert str(e.value).startswith(f"{p}: not a text") and "\n" not in str(e.value)


def test_output_dir_is_relative_to_the_scenario_file(tmp_path, monkeypatch):
    (tmp_path / "sub").mkdir()
    p = scenario_file(tmp_path / "sub", doc(output__dir="out/x"))
    monkeypatch.chdir(tmp_path)
    assert load_scenario(p).output_dir == tmp_path / "sub" / "out" / "x"
    assert load_scenario(scenario_file(tmp_path, doc(output__dir=str(tmp_path / "abs")))).output_dir \
        == tmp_path / "abs"


@pytest.mark.parametrize("updates,key", [
    ({"sampling_time": 1e-9}, "limits.max_steps"),
    ({"horizon": 1e9}, "limits.max_steps"),
    ({"horizon": 600000.0, "estimations": 30}, "limits.max_total_steps"),
    ({"horizon": 900000.0, "estimations": 10, "limits": {"max_total_steps": 10**8}},
     "limits.max_memory_mb"),
])
def test_work_is_bounded_before_it_starts(tmp_path, updates, key):
    p = scenario_file(tmp_path, doc(**updates))
    t0 = time.perf_counter()
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        load_scenario(p)
    assert time.perf_counter() - t0 < 2.0


def test_limits_can_be_raised_on_purpose(tmp_path):
    p = scenario_file(tmp_path, doc(horizon=2_000_000.0, limits={"max_steps": 3_000_000,
                                                                 "max_total_steps": 3_000_000}))
    assert load_scenario(p).steps == 2_000_000


@pytest.mark.parametrize("name", ["r", "u", "y", "y_meas", "u_dev", "y_dev", "k", "t"])
def test_monitor_with_a_reserved_name_is_refused(tmp_path, name):
    p = scenario_file(tmp_path, doc(plant__monitor=[{"name": name}]))
    with pytest.raises(ScenarioError, match=rf"plant\.monitor.*monitor '{name}' clashes"):
        load_scenario(p)


def test_a_signal_published_twice_is_a_wiring_error():
    class Fake:
        inputs, outputs = (), ("r",)

        def output(self, k, t, s):
            s["r"] = 99.0

        def update(self, k, t, s):
            pass

    with pytest.raises(WiringError, match="publishes signal 'r', which block ReferenceBlock"):
        run([ReferenceBlock([(0.0, 1.0)], 0.0), Fake(), Recorder(["r"])], 5, 1.0, progress=False)


# -- results folders --------------------------------------------------------------------------

@pytest.fixture
def short_sc():
    return load_scenario(ROOT / "scenarios" / "short.yaml")


HOLD = """
import sys, time
from pyid.results import ResultWriter
from pyid.scenario import load_scenario
w = ResultWriter(sys.argv[1], load_scenario(sys.argv[2])).open()
print("holding", flush=True)
time.sleep(60)
"""


def test_second_writer_on_a_held_folder_stops_naming_the_holder(tmp_path, short_sc):
    d = tmp_path / "res"
    holder = subprocess.Popen([sys.executable, "-c", HOLD, str(d), short_sc.source],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "holding"
        (d / "summary.csv").write_text("the other run's rows\n")
        before = tree_hash(d)
        t0 = time.perf_counter()
        with pytest.raises(ResultsLockedError, match=rf"in use by PID {holder.pid} "):
            ResultWriter(d, short_sc).open()
        assert time.perf_counter() - t0 < 1.0
        assert tree_hash(d) == before
    finally:
        holder.kill()
        holder.wait()
    # the holder died without cleaning up (SIGKILL): its lock is stale and is taken over
    assert (d / LOCK_NAME).read_text().split()[0] == str(holder.pid)
    w = ResultWriter(d, short_sc).open()
    assert f"took over the stale lock of PID {holder.pid}" in w.notes[0]
    assert not (d / "summary.csv").exists()          # the previous run's files are gone
    w.close()


def test_stale_lock_of_a_dead_pid_is_taken_over_with_a_note(tmp_path, short_sc, capsys):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    d = tmp_path / "res"
    d.mkdir()
    (d / LOCK_NAME).write_text(f"{dead.pid} {os.uname().nodename}\n")
    w = ResultWriter(d, short_sc).open()
    assert f"took over the stale lock of PID {dead.pid}" in capsys.readouterr().err
    assert (d / LOCK_NAME).read_text().split()[0] == str(os.getpid())
    with pytest.raises(ResultsLockedError, match=rf"in use by PID {os.getpid()} "):
        ResultWriter(d, short_sc).open()              # a second writer, even in one process
    w.close()
    assert not (d / LOCK_NAME).exists()


def test_rerun_leaves_no_stale_file(tmp_path, short_run):
    d = tmp_path / "res"
    shutil.copytree(short_run, d)
    for extra in ("estimation_2/plant_loop.csv", "estimation_7_loops.png", "report.md"):
        (d / extra).parent.mkdir(exist_ok=True)
        (d / extra).write_text("from a previous run\n")
    sc = load_scenario(ROOT / "scenarios" / "short.yaml")
    sc = sc.model_copy(update={"output": sc.output.model_copy(update={"figures": False})})
    from pyid.experiment import run_experiment
    run_experiment(sc, d, progress=False)
    names = {str(p.relative_to(d)) for p in d.rglob("*")}
    assert not {"estimation_2", "estimation_2/plant_loop.csv", "estimation_7_loops.png",
                "report.md"} & names
    assert golden.compare(d, "short") == []
    # a symlink in the folder is the user's: the run is refused and nothing is followed
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "keep.txt").write_text("keep")
    (d / "estimation_9").symlink_to(outside)
    from pyid.results import ResultsError
    with pytest.raises(ResultsError, match="holds files pyid did not write \\(estimation_9\\)"):
        run_experiment(sc, d, progress=False)
    assert (outside / "keep.txt").read_text() == "keep" and (d / "estimation_9").is_symlink()


def test_a_users_file_inside_the_runs_folders_is_never_removed(tmp_path, short_run):
    """A file of the user's inside estimation_<i>/ or controller/, a figure of their own, a
    folder estimation_<n> of their own: the rerun and the export are refused naming them, and
    nothing is removed (they deleted them all, exit 0). A run and an export write only the
    names the ownership check knows."""
    from pyid.errors import ExportError
    from pyid.experiment import run_experiment
    from pyid.export import export
    from pyid.results import CONTROLLER_FILES, ResultsError, _foreign_entries
    d = tmp_path / "res"
    shutil.copytree(short_run, d)
    export(d)
    assert _foreign_entries(d) == [] and {p.name for p in (d / "controller").iterdir()} == CONTROLLER_FILES
    sc = load_scenario(ROOT / "scenarios" / "short.yaml")
    sc = sc.model_copy(update={"output": sc.output.model_copy(update={"figures": False})})
    for mine in ("estimation_1/my_analysis.txt", "my_bode.png", "estimation_7/notes.txt",
                 "controller/wiring.txt"):
        (d / mine).parent.mkdir(exist_ok=True)
        (d / mine).write_text("the user's\n")
        with pytest.raises(ResultsError, match=f"holds files pyid did not write \\({mine}\\)"):
            run_experiment(sc, d, progress=False)
        if mine.startswith("controller/"):
            with pytest.raises(ExportError, match="holds files pyid did not write \\(wiring.txt\\)"):
                export(d)
        assert (d / mine).read_text() == "the user's\n"
        assert (d / "summary.csv").is_file() and (d / "controller" / "controller.json").is_file()
        (d / mine).unlink()
        if mine == "estimation_7/notes.txt":
            (d / "estimation_7").rmdir()
    # nor is a run's folder inside another run's (the outer run's next run removed it)
    with pytest.raises(ResultsError, match=f"output folder {d / 'estimation_1' / 'nested'} is inside "
                                           f"the pyid results folder {d}: "):
        run_experiment(sc, d / "estimation_1" / "nested", progress=False)
    assert not (d / "estimation_1" / "nested").exists()
    # without them, the rerun replaces the earlier run's files, its export too
    run_experiment(sc, d, progress=False)
    assert not (d / "controller").exists() and _foreign_entries(d) == []
    assert golden.compare(d, "short") == []


def test_a_scenario_error_found_against_the_fmu_leaves_the_previous_results(tmp_path, short_run):
    """A start value of a variable the FMU does not have, an observer root that is not negative:
    bad input, found before the run takes its folder, so the previous run's results stay (they
    were wiped and replaced by 'failed: before the first record')."""
    d = tmp_path / "res"
    shutil.copytree(short_run, d)
    before = {str(p.relative_to(d)): p.read_bytes() for p in d.rglob("*") if p.is_file()}
    for bad, says in (({"plant__start_values": {"kk": 1.0}}, "plant.start_values: .*'kk' not found"),
                      ({"nominal__linearise__start_values": {"k": [1.0, 2.0]}},
                       "nominal.linearise.start_values: .*'k' has 2 values"),
                      ({"design__observer": 0.5}, "design.observer: the observer factor m1 needs 1 negative"),
                      # a weight ratio beyond a double's, and weights no design of the given
                      # nominal model can meet: found before the first design, not at it
                      ({"design__phi": 1e300, "design__mu": 1e-300}, "key 'design': phi/mu = 1e\\+300/1e-300 is beyond"),
                      ({"design__phi": 1e100, "design__mu": 1e-100, "polynomials": True},
                       "design \\(mu, phi, observer\\): the first controller cannot be designed from "
                       "the nominal model .* \\(nominal.polynomials\\): lq_design: LQ design failed"),
                      # the same with the nominal model of the linearisation (found after the
                      # operating point and the linearisation, still before the folder is taken)
                      ({"design__phi": 1e100, "design__mu": 1e-100},
                       "design \\(mu, phi, observer\\): the first controller cannot be designed from "
                       "the nominal model .* \\(the nominal linearisation \\(nominal.linearise\\)\\): lq_design: LQ design failed"),
                      # a controller so slow that the record would not move (the identification
                      # failed on it, opaquely, after the folder was taken)
                      ({"design__phi": 1e20}, "design \\(mu, phi\\): the first controller hardly moves the "
                       "output: on the nominal model \\(the nominal linearisation \\(nominal.linearise\\)\\) the loop's output moves "
                       "by at most .* % of the set-point change 3 \\(at least 1 % is needed"),
                      # a nominal model of the wrong sign (its controller drove the plant away, and
                      # the run failed opaquely after the folder was taken)
                      ({"polynomials": [0.0066]}, "the nominal model \\(nominal.polynomials\\) has "
                       "steady-state gain 2, but the plant's is negative: set point 306.15 needs q_CH_cmd = 0.6729 against u_op = 1.503"),
                      # and a set point no input can hold (found by the operating-point search)
                      ({"setpoint": [{"time": 0.0, "value": 303.15}, {"time": 50.0, "value": 400.0}]},
                       "set point 400 cannot be held in steady state")):
        sc = yaml.safe_load(doc(output__dir=str(d), **{k: v for k, v in bad.items() if k != "polynomials"}))
        if "nominal__linearise__start_values" in bad:
            sc["nominal"] = {"linearise": {"start_values": bad["nominal__linearise__start_values"]}}
        if "polynomials" in bad:
            num = [-0.0066] if bad["polynomials"] is True else bad["polynomials"]
            sc["nominal"] = {"polynomials": {"num": num, "den": [1.0, 0.0033]}}
        out = cli("run", scenario_file(tmp_path, yaml.safe_dump(sc)), "--quiet")
        assert out.returncode == 2 and out.stderr.count("\n") == 1, out.stderr
        assert re.search(says, out.stderr), out.stderr
        after = {str(p.relative_to(d)): p.read_bytes() for p in d.rglob("*") if p.is_file()}
        assert after == before


@pytest.mark.parametrize("mine", [".controller-bak/Controller.mo", "estimation_01/plant_loop.csv",
                                  "estimation_\u0661/plant_loop.csv", "J_delta.png\n",
                                  "estimation_1\n/plant_loop.csv"])
def test_a_users_entry_named_like_pyids_own_is_the_users(tmp_path, short_run, mine):
    """Names pyid never writes, though a loose pattern took them for its own and deleted them:
    a backup .controller-bak/ of an export, estimation_01/ (pyid writes estimation_1/), a
    Unicode digit, a trailing newline (which '$' let through)."""
    from pyid.experiment import run_experiment
    from pyid.results import ResultsError
    d = tmp_path / "res"
    shutil.copytree(short_run, d)
    (d / mine).parent.mkdir(exist_ok=True)
    (d / mine).write_text("the user's\n")
    sc = load_scenario(ROOT / "scenarios" / "short.yaml")
    sc = sc.model_copy(update={"output": sc.output.model_copy(update={"figures": False})})
    with pytest.raises(ResultsError, match="holds files pyid did not write"):
        run_experiment(sc, d, progress=False)
    assert (d / mine).read_text() == "the user's\n"


def test_failed_rerun_leaves_no_stale_file(tmp_path, short_run, monkeypatch, capsys):
    d = tmp_path / "res"
    shutil.copytree(short_run, d)
    before = {str(p.relative_to(d)): p.read_bytes() for p in d.rglob("*") if p.is_file()}
    # the FMU's exp() overflows at the operating point: found in the preflight, before the
    # folder is taken, so the earlier results stay as they were
    bad = scenario_file(tmp_path, doc(output__dir=str(d), plant__start_values={"E": 5.0e6}))
    out = cli("run", bad, "--quiet")
    assert out.returncode == 2 and "operating point" in out.stderr, out.stderr
    assert {str(p.relative_to(d)): p.read_bytes() for p in d.rglob("*") if p.is_file()} == before
    # a failure after the folder is taken (the design of estimation 1, made again in the
    # loop): the earlier run's files are gone, and no half-made one of this run stays
    from pyid import __main__ as cli_main
    from pyid import experiment
    from pyid.errors import DesignError

    def fails(*a, **k):
        raise DesignError("made to fail by the test")
    monkeypatch.setattr(experiment, "choose_design", fails)
    rc = cli_main.main(["run", str(ROOT / "scenarios" / "short.yaml"), "--out", str(d), "--quiet"])
    assert rc == 2 and "made to fail by the test" in capsys.readouterr().err
    assert status(d).startswith("failed: estimation 1")
    assert not (d / "summary.csv").exists() or len(pd.read_csv(d / "summary.csv")) == 0
    assert not (d / "estimation_1" / "model_loop.csv").exists()


def test_output_dir_that_is_a_file_or_unwritable_is_one_line(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    for out_dir in (f, f / "sub"):
        p = scenario_file(tmp_path, doc(output__dir=str(out_dir)))
        r = cli("run", p, "--quiet")
        assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
        assert r.stderr.count("\n") == 1 and str(f) in r.stderr
    assert f.read_text() == "x"


def test_foreign_folder_is_refused_and_untouched(tmp_path):
    foreign = tmp_path / "mine"
    (foreign / "sub").mkdir(parents=True)
    (foreign / "thesis.tex").write_text("precious")
    before = tree_hash(tmp_path)
    r = cli("run", ROOT / "scenarios" / "short.yaml", "--out", foreign, "--quiet")
    assert r.returncode == 2 and "holds files pyid did not write (sub, thesis.tex)" in r.stderr
    assert tree_hash(tmp_path) == before


def test_user_files_in_a_results_folder_are_never_removed(tmp_path):
    """A copied status.txt does not make a folder ours, and files a user put into a real results
    folder stop the next run instead of being deleted with the previous run's files."""
    out = tmp_path / "res"
    r = cli("run", ROOT / "scenarios" / "short.yaml", "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    (out / "mynotes.txt").write_text("mine")
    (out / "myanalysis").mkdir()
    before = tree_hash(tmp_path)
    r = cli("run", ROOT / "scenarios" / "short.yaml", "--out", out, "--quiet")
    assert r.returncode == 2 and "holds files pyid did not write (myanalysis, mynotes.txt)" in r.stderr
    assert tree_hash(tmp_path) == before
    proj = tmp_path / "proj"
    proj.mkdir()
    (proj / "thesis.tex").write_text("precious")
    (proj / "status.txt").write_text((out / "status.txt").read_text())
    r = cli("run", ROOT / "scenarios" / "short.yaml", "--out", proj, "--quiet")
    assert r.returncode == 2 and (proj / "thesis.tex").read_text() == "precious"


# -- names and paths: nothing outside the owned folder changes -------------------------------

def test_bless_refuses_targets_outside_its_golden_folder(tmp_path, short_run):
    g = tmp_path / "golden"
    shutil.copytree(ROOT / "tests" / "golden", g)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "x.txt").write_text("x")
    (g / "evil").symlink_to(elsewhere)
    before = tree_hash(tmp_path)
    for name in ("..", ".", "", "../golden", "short/..", "evil", "/tmp"):
        with pytest.raises(GoldenError):
            golden.bless(short_run, name, "test", golden=g)
    assert tree_hash(tmp_path) == before
    golden.bless(short_run, "short", "test: unchanged", golden=g)
    assert golden.compare(short_run, "short", golden=g) == []


def test_bless_refuses_a_run_that_did_not_finish(tmp_path, short_run):
    g = tmp_path / "golden"
    shutil.copytree(ROOT / "tests" / "golden", g)
    run = tmp_path / "run"
    shutil.copytree(short_run, run)
    before = tree_hash(g)
    for text in ("running: scenario short, estimation 1, identification",
                 "failed: estimation 1: boom", "interrupted at estimation 1, report (SIGTERM)"):
        (run / "status.txt").write_text(text + "\n")
        with pytest.raises(GoldenError, match="not finished"):
            golden.bless(run, "short", "test", golden=g)
    (run / "status.txt").unlink()
    with pytest.raises(GoldenError, match="not finished"):
        golden.bless(run, "short", "test", golden=g)
    assert tree_hash(g) == before


def test_golden_folder_is_not_resolved_at_import():
    code = ("import sys, pyid.golden as g; assert 'GOLDEN' not in vars(g); "
            "print(g.golden_dir())")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert Path(r.stdout.strip()) == ROOT / "tests" / "golden"


def test_cli_with_pathlike_names_and_symlinked_output_changes_nothing_outside(tmp_path):
    """`run` and `bless` with name '..' / '.', and `run` with a symlinked output.dir: the tree
    (a copy of the scenario folder with a fake tests/golden) is unchanged outside the owned
    folder."""
    work = tmp_path / "work"
    (work / "scenarios").mkdir(parents=True)
    (work / "tests").mkdir()
    shutil.copytree(ROOT / "tests" / "golden", work / "tests" / "golden")
    (work / "results").mkdir()
    foreign = work / "notes"
    foreign.mkdir()
    (foreign / "a.txt").write_text("a")
    before = tree_hash(work)
    for name in ("..", "."):
        p = scenario_file(work / "scenarios", doc(name=name), name=f"n{len(name)}.yaml")
        before = tree_hash(work)
        for verb in (["run", p, "--quiet"], ["bless", p, "--reason", "test"]):
            r = cli(*verb, cwd=work)
            assert r.returncode == 2 and "key 'name'" in r.stderr, r.stderr
            assert tree_hash(work) == before
    # output.dir a symlink to a foreign folder: refused, nothing changed
    (work / "results" / "to_notes").symlink_to(foreign)
    p = scenario_file(work / "scenarios", doc(output__dir="../results/to_notes"), name="l1.yaml")
    before = tree_hash(work)
    r = cli("run", p, "--quiet", cwd=work)
    assert r.returncode == 2 and "holds files pyid did not write (a.txt)" in r.stderr
    assert tree_hash(work) == before
    # output.dir a symlink to an empty folder: that folder is the one owned, nothing else changes
    owned = work / "owned"
    owned.mkdir()
    (work / "results" / "to_owned").symlink_to(owned)
    p = scenario_file(work / "scenarios", doc(output__dir="../results/to_owned",
                                              output__figures=False), name="l2.yaml")
    before = tree_hash(work, skip=(owned,))
    r = cli("run", p, "--quiet", cwd=work)
    assert r.returncode == 0, r.stderr
    assert tree_hash(work, skip=(owned,)) == before
    assert status(owned).startswith("finished") and not (owned / LOCK_NAME).exists()


# -- concurrency and stops --------------------------------------------------------------------

def test_two_runs_on_one_folder(tmp_path):
    """Started together: one owns the folder and finishes; the other stops at once (before the
    owner ends) naming the owner's PID; the folder holds one consistent run."""
    d = tmp_path / "res"
    sc = scenario_file(tmp_path, doc(estimations=2, output__figures=False,
                                     identification={"iterations": 60}))
    procs = [popen("run", sc, "--out", d, "--quiet") for _ in range(2)]
    first = None
    while first is None:
        for p in procs:
            if p.poll() is not None:
                first = p
                break
        time.sleep(0.01)
    other = procs[1 - procs.index(first)]
    assert other.poll() is None, "the second run must stop before the first one ends"
    _, err_first = first.communicate()
    _, err_other = other.communicate(timeout=300)
    assert first.returncode == 2 and f"is in use by PID {other.pid}" in err_first, err_first
    assert err_first.count("\n") == 1
    assert other.returncode == 0, err_other
    s = pd.read_csv(d / "summary.csv")
    assert list(s["estimation"]) == [1, 2]
    assert list(pd.read_csv(d / "iterations.csv")["estimation"]) == [1] * 60 + [2] * 60
    for i in (1, 2):
        k = pd.read_csv(d / f"estimation_{i}" / "plant_loop.csv")["k"].to_numpy()
        assert (k == range(len(k))).all() and len(k) == 1500
    assert status(d).startswith("finished") and not (d / LOCK_NAME).exists()


def _stop_during(tmp_path, sig, phase, delay=0.0, estimation=1, **updates):
    d = tmp_path / "res"
    sc = scenario_file(tmp_path, doc(**updates))
    p = popen("run", sc, "--out", d, "--quiet")
    wait_for(lambda: f"estimation {estimation}, {phase}" in status(d) or p.poll() is not None,
             what=f"phase {phase}")
    time.sleep(delay)
    p.send_signal(sig)
    out, err = p.communicate(timeout=60)
    return p, d, err


def test_sigterm_during_identification(tmp_path):
    p, d, err = _stop_during(tmp_path, signal.SIGTERM, "identification",
                             identification={"iterations": 200})
    assert p.returncode == 143, err
    assert status(d).strip() == "interrupted at estimation 1, identification (SIGTERM)"
    assert "Traceback" not in err
    rec = pd.read_csv(d / "estimation_1" / "plant_loop.csv")
    assert len(rec) == 1500 and (rec["k"].to_numpy() == range(1500)).all()
    assert not (d / LOCK_NAME).exists()


def test_sigint_during_cosimulation(tmp_path):
    # a record long enough (at about 10 us a step, 4 s) that the signal lands inside it
    p, d, err = _stop_during(tmp_path, signal.SIGINT, "co-simulation", delay=0.5,
                             horizon=400000.0)
    assert p.returncode == 130, err
    st = status(d).strip()
    m = re.fullmatch(r"interrupted at estimation 1, co-simulation, step (\d+) \(t = (\d+) s\) \(SIGINT\)", st)
    assert m and m[1] == m[2], st                # the step it stopped at (Ts = 1 s)
    rec = pd.read_csv(d / "estimation_1" / "plant_loop.csv")
    assert 0 < len(rec) < 400000 and (rec["k"].to_numpy() == range(len(rec))).all()
    assert len(rec) in (int(m[1]), int(m[1]) + 1)   # the record goes up to that step
    assert err.strip() == f"stopped: {st}", err


@pytest.mark.parametrize("sig,code,estimation,phase,updates", [
    # a 20000 s record: the redesign's predictions take about 0.2 s (75 ms at 1500 s, which a
    # loaded machine's polling missed once: the signal landed in the next co-simulation)
    (signal.SIGTERM, 143, 2, "redesign", {"estimations": 2, "horizon": 20000.0}),
    (signal.SIGINT, 130, 1, "report", {}),
])
def test_signal_during_redesign_and_report(tmp_path, sig, code, estimation, phase, updates):
    name = signal.Signals(sig).name
    for attempt in range(3):        # the phase is short: a signal that lands after it, again
        (tmp_path / str(attempt)).mkdir()
        p, d, err = _stop_during(tmp_path / str(attempt), sig, phase, estimation=estimation, **updates)
        assert p.returncode == code, err
        st = status(d).strip()
        assert re.fullmatch(f"interrupted at estimation [12], [a-z( )-]+ \\({name}\\)", st), st
        if st == f"interrupted at estimation {estimation}, {phase} ({name})":
            break
    assert st == f"interrupted at estimation {estimation}, {phase} ({name})"
    s = pd.read_csv(d / "summary.csv")
    assert list(s["estimation"]) == list(range(1, len(s) + 1)) and len(s) == 1
    assert not (d / LOCK_NAME).exists() and "Traceback" not in err


def test_set_point_never_reached_is_not_success(tmp_path):
    # refused before any record (exit 2, see test_operating_point); allowed, the run is no success
    sc = scenario_file(tmp_path, doc(setpoint=[{"time": 0.0, "value": 303.15},
                                               {"time": 50.0, "value": 400.0}],
                                     output__figures=False,
                                     operating_point__allow_unreachable_setpoint=True))
    r = cli("run", sc, "--out", tmp_path / "res", "--quiet")
    assert r.returncode == 3, (r.stdout, r.stderr)
    assert "set point 400 not reached in estimation 1" in r.stderr
    assert "set point 400 not reached" in status(tmp_path / "res")


# -- FMU archives -----------------------------------------------------------------------------

def _fmu_with(tmp_path, name, data=b"x", source=CSTR) -> Path:
    p = tmp_path / "evil.fmu"
    shutil.copy(source, p)
    with zipfile.ZipFile(p, "a") as z:
        z.writestr(zipfile.ZipInfo(name), data)
    return p


@pytest.mark.parametrize("name,why", [("/etc/evil", "absolute"), ("C:/evil", "absolute"),
                                      ("resources/../../evil", "'..'"),
                                      ("resources\\evil", "backslash")])
def test_unsafe_member_names_are_refused_without_leaking(tmp_path, monkeypatch, name, why):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    p = _fmu_with(tmp_path, name)
    with pytest.raises(PlantError, match=why):
        check_archive(p)
    with pytest.raises(PlantError, match=why):
        FMUPlant(p, ["q_CH_cmd"], ["T"])
    assert list(tmp.iterdir()) == []


def test_member_size_count_and_total_are_bounded(tmp_path, monkeypatch):
    p = _fmu_with(tmp_path, "resources/big.bin", b"\0" * 100_000)
    with pytest.raises(PlantError, match="'resources/big.bin' is 100000 bytes uncompressed"):
        check_archive(p, {"max_member_bytes": 50_000})
    with pytest.raises(PlantError, match="members, more than the limit 3"):
        check_archive(p, {"max_members": 3})
    with pytest.raises(PlantError, match="the FMU archive is 180298 bytes uncompressed, more than the limit 150000"):
        check_archive(p, {"max_total_bytes": 150_000})
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    import pyid.plant as plant
    monkeypatch.setitem(plant.ARCHIVE_LIMITS, "max_member_bytes", 50_000)
    with pytest.raises(PlantError, match="big.bin"):
        FMUPlant(p, ["q_CH_cmd"], ["T"])
    assert list(tmp.iterdir()) == []


def test_extract_fmu_writes_only_inside_and_cleans_up_on_error(tmp_path, monkeypatch):
    d = extract_fmu(CSTR, tmp_path / "x")
    assert (d / "modelDescription.xml").is_file()
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    real_open = zipfile.ZipFile.open
    calls = []

    def failing(self, *a, **k):
        calls.append(1)
        if len(calls) > 2:
            raise OSError("disk full")
        return real_open(self, *a, **k)

    monkeypatch.setattr(zipfile.ZipFile, "open", failing)
    with pytest.raises(PlantError, match="cannot extract the FMU: disk full"):
        extract_fmu(CSTR)
    assert list(tmp.iterdir()) == []


def test_temporary_folders_removed_when_the_fmu_fails_after_extraction(tmp_path, monkeypatch):
    import fmpy.fmi2

    from pyid import linearize
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))

    def boom(self, *a, **k):
        raise PlantError("initialisation failed (test)")

    monkeypatch.setattr(FMUPlant, "initialise", boom)
    with pytest.raises(PlantError, match="initialisation failed"):
        FMUPlant(CSTR, ["q_CH_cmd"], ["T"])
    assert list(tmp.iterdir()) == []

    def fail(self, *a, **k):
        raise RuntimeError("instantiate failed (test)")

    monkeypatch.setattr(fmpy.fmi2.FMU2Model, "instantiate", fail)
    with pytest.raises(RuntimeError, match="instantiate failed"):
        linearize.linearise(CSTR, linearize.Signal("q_CH_cmd", 1e-6), linearize.Signal("T"), 303.15)
    assert list(tmp.iterdir()) == []


def test_a_signal_never_duplicates_or_drops_recorded_rows(tmp_path):
    """A signal that lands between writing rows and counting them used to make close() write
    them again (a duplicated last row); flush_every=1 makes that window as wide as it gets."""
    import threading

    from pyid import interrupt
    bad = []
    for i in range(20):
        path = tmp_path / f"r{i}.csv"
        rec = Recorder(["a"], path, flush_every=1)
        threading.Timer(0.05 + 0.01 * i, os.kill, (os.getpid(), signal.SIGINT)).start()
        try:
            with interrupt.handle_signals():
                for k in range(10**7):
                    rec.output(k, float(k), {"a": 1.0})
        except interrupt.Interrupted:
            pass
        finally:
            rec.close()
        k = pd.read_csv(path)["k"].to_numpy()
        if not (len(k) == len(rec.rows) and (k == range(len(k))).all()):
            bad.append((i, len(k), len(rec.rows)))
    assert bad == []


@pytest.mark.parametrize("when", ["identify", "write_report"])
def test_results_folder_removed_during_the_run_is_one_error_naming_the_file(tmp_path, monkeypatch, when):
    """A results folder removed by someone else during a run (or a disk that stops taking
    files) ends it with a ResultsError (exit 2) naming the file it could not write, not with an
    OSError traceback; the status cannot be recorded in a folder that is gone."""
    import pyid
    import pyid.experiment as exp
    import pyid.report as rep
    out = tmp_path / "run"
    mod, name = (exp, "identify") if when == "identify" else (rep, "write_report")
    real = getattr(mod, name)

    def remove_then(*a, **k):
        shutil.rmtree(out, ignore_errors=True)
        return real(*a, **k)
    monkeypatch.setattr(mod, name, remove_then)
    with pytest.raises(ResultsError, match=r"cannot write \S+: No such file or directory \(the "
                                           r"results folder is gone"):
        pyid.run_experiment(load_scenario("scenarios/short.yaml"), out, progress=False)
    assert not out.exists()


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_during_the_imports_is_one_line_and_its_exit_code(tmp_path, sig, code):
    """SIGINT or SIGTERM before the run's own handling is in place (the toolchain's imports,
    made slow here by a module that sleeps) stops the command with one line, not a
    traceback or a silent -15."""
    slow = tmp_path / "slow"
    slow.mkdir()
    (slow / "slowimport.py").write_text("import time\ntime.sleep(3)\n")
    code_ = ("import sys, os; sys.path.insert(0, %r); import pyid.__main__ as m; real = m._import_toolchain\n"
             "def slow():\n    import slowimport; real()\n"
             "m._import_toolchain = slow\n"
             "sys.exit(m.main(['run', 'scenarios/short.yaml', '--out', %r]))") % (str(slow), str(tmp_path / "o"))
    p = subprocess.Popen([sys.executable, "-c", code_], cwd=ROOT, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(1.5)
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == code, err
    assert err.strip().splitlines() == [f"stopped: interrupted ({sig.name}) before the run started; "
                                        "nothing was written"]


def test_files_removed_from_the_folder_during_the_run_fail_it(tmp_path, monkeypatch):
    """Files deleted from a run's folder while it writes it (an rm -rf racing the run leaves
    the folder with some files gone and new ones made) end the run as failed, naming them,
    never as 'finished'; a removed results folder is not made again by a recorder."""
    import pyid
    import pyid.report as rep
    out = tmp_path / "run"
    real = rep.write_report

    def remove_then(d, *a, **k):
        (out / "iterations.csv").unlink()
        (out / ".pyid-results").unlink()
        return real(d, *a, **k)
    monkeypatch.setattr(rep, "write_report", remove_then)
    with pytest.raises(ResultsError, match=r"\.pyid-results, iterations\.csv removed while the run"):
        pyid.run_experiment(load_scenario("scenarios/short.yaml"), out, progress=False)
    assert (out / "status.txt").read_text().startswith("failed:")


def test_a_figure_left_being_written_does_not_block_the_next_run(tmp_path):
    """A run stopped while a figure was written leaves .<name>.png.tmp; the folder is still
    the toolchain's, and the next run takes it and removes the temporary."""
    out = tmp_path / "run"
    writer = ResultWriter(out, load_scenario("scenarios/short.yaml"))
    writer.open()
    writer.close()
    (out / ".J_delta.png.tmp").write_bytes(b"\x89PNG")
    ResultWriter(out, load_scenario("scenarios/short.yaml")).open().close()
    assert not (out / ".J_delta.png.tmp").exists()


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_signal_after_the_run_has_finished_does_not_change_its_exit_code(tmp_path, sig):
    """A signal in the last moments, after the run wrote 'finished' and its handling ended: the
    process exits with the run's code (0), not 130/143, -2/-15 or a false 'nothing written'."""
    _finishes_despite_a_late_signal(tmp_path, (
        "import contextlib, pyid.interrupt as it\n"
        "orig = it.handle_signals\n"
        "@contextlib.contextmanager\n"
        "def late(*a, **k):\n"
        "    with orig(*a, **k):\n"
        "        yield\n"
        f"    os.kill(os.getpid(), signal.{sig})\n"
        "it.handle_signals = late\n"))


def _finishes_despite_a_late_signal(tmp_path, patch: str) -> None:
    """The command line's run of short.yaml, with ``patch`` (code that sends a signal late)
    applied first, exits 0 with status finished and no 'stopped' line."""
    code = ("import os, signal, sys\nimport pyid.__main__ as m\n" + patch
            + f"sys.argv = ['pyid', 'run', 'scenarios/short.yaml', '--out', {str(tmp_path / 'run')!r}, '--quiet']\n"
            "sys.exit(m.main())\n")
    p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "stopped" not in p.stderr
    assert (tmp_path / "run" / "status.txt").read_text().startswith("finished")


@pytest.mark.parametrize("signame,code", [("SIGINT", 130), ("SIGTERM", 143)])
@pytest.mark.parametrize("command", ["run", "sweep"])
def test_a_signal_while_the_arguments_are_read_stops_with_one_line(tmp_path, signame, code, command):
    """Between the command line's imports and the command's own signal handling (its arguments
    parsed) Python's defaults were back: a SIGTERM there ended the process silently with -15
    (a probe's find, 2-7 ms wide). The early handler stays until the command installs its own:
    one line, 130 / 143, and an earlier run's folder as it was."""
    d = tmp_path / "res"
    d.mkdir()
    (d / "keep.txt").write_text("x")
    args = (["run", "scenarios/short.yaml", "--out", str(d), "--quiet"] if command == "run"
            else ["sweep", "scenarios/paper_seeds.yaml", "--out", str(d), "--no-progress"])
    code_py = ("import argparse, os, signal, sys, time\nimport pyid.__main__ as m\n"
               "real = argparse.ArgumentParser.parse_args\n"
               "def parse(self, *a, **k):\n"
               f"    os.kill(os.getpid(), signal.{signame}); time.sleep(0.2)\n"
               "    return real(self, *a, **k)\n"
               "argparse.ArgumentParser.parse_args = parse\n"
               f"sys.argv = ['pyid', *{args!r}]\nsys.exit(m.main())\n")
    p = subprocess.run([sys.executable, "-c", code_py], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode == code and p.stderr == (f"stopped: interrupted ({signame}) before the run started; "
                                                 "nothing was written\n"), (p.returncode, p.stderr)
    assert sorted(x.name for x in d.iterdir()) == ["keep.txt"]


def test_main_called_as_a_function_keeps_the_callers_signal_handlers(tmp_path):
    """pyid.__main__.main([...]) from a program (a test runner, a notebook) leaves SIGINT and
    SIGTERM as they were: only the command line's own process ignores late signals."""
    from pyid.__main__ import main
    before = (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM))
    assert main(["run", "scenarios/short.yaml", "--out", str(tmp_path / "run"), "--quiet"]) == 0
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before


def test_a_notebook_ctrl_c_records_the_stop_and_frees_the_folder(tmp_path, monkeypatch):
    """KeyboardInterrupt inside run_experiment (a notebook's Ctrl-C: no CLI handler turns it into
    Interrupted): status.txt says where, the folder's lock and figure worker are given up, and
    the same session can run into the folder again."""
    import pyid
    import pyid.experiment as ex
    real, calls = ex.identify, []

    def identify(*a, **k):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*a, **k)
    monkeypatch.setattr(ex, "identify", identify)
    sc = pyid.load_scenario(ROOT / "scenarios" / "short.yaml").model_copy(update={"estimations": 2})
    with pytest.raises(KeyboardInterrupt):
        pyid.run_experiment(sc, tmp_path, progress=False)
    assert (tmp_path / "status.txt").read_text().startswith(
        "interrupted at estimation 2, identification (KeyboardInterrupt)")
    assert not (tmp_path / ".lock").exists()
    monkeypatch.setattr(ex, "identify", real)
    assert len(pyid.run_experiment(sc, tmp_path, progress=False)) == 2


def _python_c(code: str, timeout: float):
    """``python -c code`` in the repository, output captured."""
    return subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def test_the_command_line_ends_its_process_after_running_the_exit_functions_and_flushing(monkeypatch):
    """main() without argv ends the process with os._exit(rc) once the command is complete (no
    interpreter shutdown): after the exit functions have run, then the streams are flushed
    (what an exit function prints is not lost); with the exit code kept when a stream is closed
    (None) or cannot be flushed. Not when another program's main runs pyid (cProfile, pdb), a
    tracer or profiler is set, or another non-daemon thread is alive."""
    import atexit
    import threading
    import types
    import pyid.__main__ as m
    calls = []

    class Exit(Exception):
        pass

    class Stream:
        def __init__(self, name, broken=False):
            self.name, self.broken = name, broken

        def flush(self):
            calls.append(("flush", self.name))
            if self.broken:
                raise BrokenPipeError(32, "Broken pipe")

    def fake_exit(rc):
        calls.append(("exit", rc))
        raise Exit
    monkeypatch.setattr(m.os, "_exit", fake_exit)
    monkeypatch.setattr(atexit, "_run_exitfuncs", lambda: calls.append(("atexit",)))
    monkeypatch.setitem(sys.modules, "__main__", types.SimpleNamespace(main=m.main))   # python -m pyid
    for debugger in ("bdb", "pydevd", "debugpy"):             # (pytest itself loads pdb)
        monkeypatch.delitem(sys.modules, debugger, raising=False)
    monkeypatch.setattr(m.sys, "stdout", Stream("out"))
    monkeypatch.setattr(m.sys, "stderr", Stream("err"))
    with pytest.raises(Exit):
        m._end_now(3)
    assert calls == [("atexit",), ("flush", "out"), ("flush", "err"), ("exit", 3)]

    for out in (None, Stream("out", broken=True)):           # closed, or a closed pipe
        calls.clear()
        monkeypatch.setattr(m.sys, "stdout", out)
        with pytest.raises(Exit):
            m._end_now(2)
        assert calls[0] == ("atexit",) and calls[-1] == ("exit", 2)

    calls.clear()
    stop = threading.Event()
    t = threading.Thread(target=stop.wait)            # a user's non-daemon thread
    t.start()
    try:
        m._end_now(0)                                 # returns: the normal exit joins it
    finally:
        stop.set()
        t.join()
    monkeypatch.setitem(sys.modules, "__main__", types.SimpleNamespace(main=lambda: 0))  # cProfile's
    m._end_now(0)
    monkeypatch.setitem(sys.modules, "__main__", types.SimpleNamespace(main=m.main))
    monkeypatch.setitem(sys.modules, "bdb", types.SimpleNamespace())                      # pdb
    m._end_now(0)
    monkeypatch.delitem(sys.modules, "bdb")
    monkeypatch.setattr(m.sys, "gettrace", lambda: (lambda *a: None))                    # coverage
    m._end_now(0)
    assert calls == []


def test_the_command_line_process_writes_everything_before_it_ends(tmp_path):
    """The ended-early process (os._exit) loses nothing: every line of output through a pipe,
    the exit code, the finished status and every figure."""
    p = subprocess.run([sys.executable, "-m", "pyid", "run", "scenarios/short.yaml", "--out",
                        str(tmp_path / "run")], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines()[-1].startswith(f"results in {tmp_path / 'run'}/")
    assert (tmp_path / "run" / "status.txt").read_text().startswith("finished")
    for f in ("campaign.png", "estimation_1_loops.png", "nR_iterations.png", "J_delta.png"):
        assert (tmp_path / "run" / f).stat().st_size > 1000
    p = subprocess.run([sys.executable, "-m", "pyid", "run", str(tmp_path / "missing.yaml")],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 2 and p.stderr.startswith("error: ") and "missing.yaml" in p.stderr


def test_the_command_keeps_its_exit_code_and_output_with_a_closed_stream(tmp_path):
    """A standard stream closed at start (None in Python): the run's code (0; 2 for bad input)
    and its output on the other stream, not 1 from an AttributeError in the final flush."""
    py = sys.executable
    run = f"{py} -m pyid run scenarios/short.yaml --quiet --out {tmp_path / 'r'}"
    for redirect, code in [(">&-", 0), ("2>&-", 0)]:
        p = subprocess.run(["bash", "-c", f"{run} {redirect}"], cwd=ROOT, capture_output=True,
                           text=True, timeout=300)
        assert p.returncode == code, (redirect, p.stdout, p.stderr)
        assert "Traceback" not in p.stdout + p.stderr
    p = subprocess.run(["bash", "-c", f"{py} -m pyid run {tmp_path / 'missing.yaml'} >&-"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 2 and p.stderr.startswith("error: ")


def test_what_runs_after_the_command_or_at_exit_is_not_lost(tmp_path):
    """The command under another program's main (python -m cProfile -m pyid) returns to it:
    the profile is written; an exit function that prints still prints (the streams are
    flushed after the exit functions)."""
    prof = tmp_path / "prof.out"
    p = subprocess.run([sys.executable, "-m", "cProfile", "-o", str(prof), "-m", "pyid", "run",
                        "scenarios/short.yaml", "--quiet", "--out", str(tmp_path / "a")],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert prof.stat().st_size > 10000
    code = ("from pyid.__main__ import main\nimport atexit, sys\n"
            "atexit.register(lambda: print('exit function ran'))\n"
            f"sys.argv = ['pyid', 'run', 'scenarios/short.yaml', '--quiet', '--out', {str(tmp_path / 'b')!r}]\n"
            "sys.exit(main())\n")
    p = _python_c(code, 300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines()[-1] == "exit function ran"


def test_a_signal_during_an_import_is_held_and_raised_after_it(tmp_path, monkeypatch):
    """Inside handle_signals a signal that comes while a module is imported is not raised there
    (an extension's initialisation would turn it into an ImportError that an optional import
    swallows): it is raised at the next phase, or delivered again once the import is over."""
    from pyid import interrupt
    monkeypatch.syspath_prepend(str(tmp_path))
    for name in ("slow_a", "slow_b"):
        (tmp_path / f"{name}.py").write_text(
            "import os, signal, time\nos.kill(os.getpid(), signal.SIGINT)\ntime.sleep(0.2)\n")
    with pytest.raises(interrupt.Interrupted) as ei:
        with interrupt.handle_signals():
            interrupt.phase(1, "identification")
            try:
                import slow_a  # noqa: F401   (the signal comes inside this import)
            except BaseException:     # an optional import's "except ImportError" and worse
                pass
            interrupt.phase(1, "validation model")          # raised here
    assert ei.value.where == "estimation 1, validation model"
    with pytest.raises(interrupt.Interrupted) as ei:
        with interrupt.handle_signals():
            interrupt.phase(2, "comparison")
            try:
                import slow_b  # noqa: F401
            except BaseException:
                pass
            time.sleep(2)                                   # delivered again within 50 ms
    assert ei.value.where == "estimation 2, comparison"


def test_a_ctrl_c_swallowed_by_an_import_during_the_commands_imports_still_stops_it(tmp_path):
    """A Ctrl-C while the command imports its modules, inside an import that swallows
    exceptions: held, and the command stops after its imports (one line, exit 130), instead of
    running on as if nothing had been pressed."""
    (tmp_path / "swallowing.py").write_text(
        "import os, signal, time\nos.kill(os.getpid(), signal.SIGINT)\ntime.sleep(0.2)\n")
    code = ("import sys\n"
            f"sys.path.insert(0, {str(tmp_path)!r})\n"
            "import pyid.__main__ as m\nreal = m._import_toolchain\n"
            "def imports():\n    try:\n        import swallowing\n    except BaseException:\n        pass\n"
            "    real()\n"
            "m._import_toolchain = imports\n"
            f"sys.argv = ['pyid', 'run', 'scenarios/short.yaml', '--quiet', '--out', {str(tmp_path / 'r')!r}]\n"
            "sys.exit(m.main())\n")
    p = _python_c(code, 300)
    assert p.returncode == 130, (p.returncode, p.stderr)
    assert p.stderr.strip() == "stopped: interrupted (SIGINT) before the run started; nothing was written"
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_signal_right_after_the_final_status_is_written_changes_nothing(tmp_path, sig):
    """Between status.txt saying 'finished' and the end of the command's signal handling a
    signal is ignored: exit 0, no 'stopped' line (it used to be 130 in 2 of 8 probe runs)."""
    _finishes_despite_a_late_signal(tmp_path, (
        "import pyid.results as r\n"
        "real = r.ResultWriter.finish\n"
        "def finish(self, results):\n"
        "    real(self, results)\n"
        f"    os.kill(os.getpid(), signal.{sig})\n"
        "r.ResultWriter.finish = finish\n"))


def test_output_that_cannot_be_written_does_not_change_the_outcome(tmp_path):
    """stdout to a full disk or a pipe closed at once, stderr to a full disk: the run's own code
    (0; 2 for bad input) and no traceback, its results complete; stderr closed: the run does
    not fail on its progress check (it failed with "'NoneType' object has no attribute
    'isatty'")."""
    py = sys.executable
    run = f"{py} -m pyid run scenarios/short.yaml --out {tmp_path}/r"
    for cmd, code in [(f"{run}1 > /dev/full", 0), (f"{run}2 | true", 0), (f"{run}3 2>&-", 0),
                      (f"{py} -m pyid run {tmp_path}/missing.yaml 2>/dev/full", 2)]:
        p = subprocess.run(["bash", "-o", "pipefail", "-c", cmd], cwd=ROOT, capture_output=True,
                           text=True, timeout=300)
        assert p.returncode == code, (cmd, p.stdout, p.stderr)
        assert "Traceback" not in p.stdout + p.stderr, cmd
    for k in (1, 2, 3):
        assert (tmp_path / f"r{k}" / "status.txt").read_text().startswith("finished")


def test_a_command_run_from_a_modules_top_level_still_stops_on_a_signal(tmp_path):
    """main() called while a module is imported (its top level), here a sweep, which marks no
    phases: a signal is not held for ever as if it came inside an import (the sweep ran to the
    end and returned 0): it stops it, 143."""
    (tmp_path / "runner.py").write_text(
        "import os, signal, sys, threading\n"
        "from pyid.__main__ import main\n"
        "threading.Timer(4.0, lambda: os.kill(os.getpid(), signal.SIGTERM)).start()\n"
        f"sys.exit(main(['sweep', {str(ROOT / 'scenarios' / 'robustness.yaml')!r}, '--workers', '1', "
        f"'--out', {str(tmp_path / 'out')!r}, '--no-progress']))\n")
    p = subprocess.run([sys.executable, "-c", "import runner"], cwd=tmp_path, capture_output=True,
                       text=True, timeout=300, env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert p.returncode == 143, (p.returncode, p.stderr[-2000:])


def test_a_ctrl_c_during_a_programs_call_of_main_returns_to_it(tmp_path):
    """main([...]) from a program (a notebook) stopped during its first imports returns 130 to
    it, with the one line, instead of ending the program's process (it killed a kernel)."""
    code = ("import pyid.__main__ as m\n"
            "def imports():\n    raise KeyboardInterrupt\n"
            "m._import_toolchain = imports\n"
            f"print('returned', m.main(['run', 'scenarios/short.yaml', '--out', {str(tmp_path / 'o')!r}]))\n"
            "print('still alive')\n")
    p = _python_c(code, 120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines() == ["returned 130", "still alive"]
    assert "stopped: interrupted (SIGINT) before the run started" in p.stderr


def test_the_command_under_a_debugger_or_python_i_returns_to_it(tmp_path):
    """python -m pdb -m pyid (continue without breakpoints): the debugger sees the program
    exit, it is not ended with it; python -i: the prompt comes, with Ctrl-C working again."""
    p = subprocess.run([sys.executable, "-m", "pdb", "-m", "pyid", "run", "scenarios/short.yaml",
                        "--quiet", "--out", str(tmp_path / "a")], cwd=ROOT, input="c\nq\n",
                       capture_output=True, text=True, timeout=300)
    assert "The program exited via sys.exit()" in p.stdout, p.stdout[-2000:]
    p = subprocess.run([sys.executable, "-i", "-m", "pyid", "run", "scenarios/short.yaml", "--quiet",
                        "--out", str(tmp_path / "b")], cwd=ROOT,
                       input="import signal; print('sigint', signal.getsignal(signal.SIGINT) is "
                             "signal.default_int_handler)\n", capture_output=True, text=True, timeout=300)
    assert "sigint True" in p.stdout, (p.stdout[-2000:], p.stderr[-2000:])


def test_a_run_refused_just_after_the_holder_took_the_lock_still_names_its_pid(tmp_path):
    """The holder writes its PID a moment after it takes the flock: a run refused in that
    moment read an empty lock file and said 'in use by another process' (a CI run of
    test_two_runs_on_one_folder caught it); it now reads again and names the PID."""
    import fcntl
    import threading
    d = tmp_path / "res"
    ResultWriter(d, load_scenario(ROOT / "scenarios" / "short.yaml")).open().close()
    fd = os.open(d / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    os.ftruncate(fd, 0)
    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)             # taken, no PID written yet
    later = threading.Timer(0.1, lambda: os.pwrite(fd, b"424242 elsewhere\n", 0))
    later.start()
    try:
        with pytest.raises(ResultsLockedError, match=r"is in use by PID 424242 on elsewhere "):
            ResultWriter(d, load_scenario(ROOT / "scenarios" / "short.yaml")).open()
    finally:
        later.join()
        os.close(fd)


def test_a_status_is_one_line_whatever_the_message(tmp_path):
    """A failure whose message held a numpy array was written over three lines of status.txt
    (numpy wraps long arrays), while stderr had one: a tool reading the first line got a
    truncated status (a probe's find)."""
    import numpy as np
    from pyid.results import ResultWriter
    sc = load_scenario(ROOT / "scenarios" / "short.yaml")
    w = ResultWriter(tmp_path / "res", sc)
    w.open()
    w.failed(f"estimation 1: filter denominator {np.linspace(1.0, 2.0, 40)} is not Hurwitz\n")
    w.close()
    text = (tmp_path / "res" / "status.txt").read_text()
    assert text.count("\n") == 1 and text.startswith("failed: estimation 1: filter denominator [1. ")
    assert text.endswith(" 2.        ] is not Hurwitz\n") and "  " not in text.split("[")[0]


def test_a_stop_in_the_preflight_writes_nothing_and_says_so(tmp_path, short_run, monkeypatch, capsys):
    """A signal while the run checks its scenario, finds the operating point and the nominal
    model and designs its first controller (its preflight), before it takes its folder: the
    earlier run's results stay as they were, and the command line says nothing was written
    instead of naming a status it did not write."""
    import signal as _signal
    from pyid import __main__ as cli_main
    from pyid import experiment, interrupt
    from pyid.errors import Interrupted
    d = tmp_path / "res"
    shutil.copytree(short_run, d)
    before = {str(p.relative_to(d)): p.read_bytes() for p in d.rglob("*") if p.is_file()}

    def stopped(sc, archive):
        raise Interrupted(_signal.SIGINT, interrupt.where())
    monkeypatch.setattr(experiment, "prepare", stopped)
    rc = cli_main.main(["run", str(ROOT / "scenarios" / "short.yaml"), "--out", str(d), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 130 and err == ("stopped: interrupted (SIGINT) in the run's preflight, before it took its "
                                 "results folder; nothing was written\n"), err
    assert {str(p.relative_to(d)): p.read_bytes() for p in d.rglob("*") if p.is_file()} == before


def test_a_stop_while_the_scenario_is_read_writes_nothing_and_says_so(tmp_path, short_run, monkeypatch,
                                                                    capsys):
    """A signal before the run has named a phase of its own (reading the scenario file): the
    command says the run had not started and that nothing was written, and the earlier
    results stay as they were."""
    import signal as _signal
    from pyid import __main__ as cli_main
    from pyid import interrupt, scenario
    from pyid.errors import Interrupted
    d = tmp_path / "res"
    shutil.copytree(short_run, d)
    before = {str(p.relative_to(d)): p.read_bytes() for p in d.rglob("*") if p.is_file()}
    seen = []

    def stopped(path, *a, **k):
        seen.append(interrupt.where())
        raise Interrupted(_signal.SIGTERM, interrupt.where())
    monkeypatch.setattr(scenario, "load_scenario", stopped)
    rc = cli_main.main(["run", str(ROOT / "scenarios" / "short.yaml"), "--out", str(d), "--quiet"])
    err = capsys.readouterr().err
    assert seen and seen[0].startswith(f"the {cli_main.STARTING},"), seen
    assert rc == 143 and err == "stopped: interrupted (SIGTERM) before the run started; nothing was written\n", err
    assert {str(p.relative_to(d)): p.read_bytes() for p in d.rglob("*") if p.is_file()} == before


@pytest.mark.parametrize("where", ["clean", "close"])
def test_a_signal_while_the_folder_is_taken_or_the_plant_closed_is_recorded(tmp_path, short_run, monkeypatch,
                                                                           capsys, where):
    """A probe's races: a SIGINT right after the folder was cleaned (the phase still the
    preflight's) said "nothing was written" while the earlier results were gone; one while the
    plant was closed after the last record left status.txt "running" and the lock. Both are
    recorded now, and stderr agrees with status.txt."""
    import os
    import signal as _signal
    from pyid import __main__ as cli_main
    from pyid.plant import FMUPlant
    from pyid.results import ResultWriter
    d = tmp_path / "res"
    shutil.copytree(short_run, d)
    cls, name = (ResultWriter, "_clean") if where == "clean" else (FMUPlant, "close")
    real = getattr(cls, name)
    fired = []

    def then_signal(self, *a, **k):
        out = real(self, *a, **k)
        if not fired:
            fired.append(1)
            os.kill(os.getpid(), _signal.SIGINT)
        return out
    monkeypatch.setattr(cls, name, then_signal)
    sc = scenario_file(tmp_path, doc(output__figures=False))
    rc = cli_main.main(["run", str(sc), "--out", str(d), "--quiet"])
    err = capsys.readouterr().err
    st = status(d).strip()
    assert rc == 130 and fired, err
    assert st.startswith("interrupted at ") and st.endswith("(SIGINT)"), st
    assert err.strip() == f"stopped: {st}" and not (d / LOCK_NAME).exists()
    if where == "clean":
        assert st == "interrupted at the setup, before the first record (SIGINT)"


def test_a_noisy_loop_that_misses_its_set_point_fails_the_goal_check(tmp_path):
    """phi/mu = 1e-10: the measurement noise, amplified, holds the valve on a limit, and the
    noisy record ends about half the step short of its set point, while its noise-free twin
    comes within 12 %. The goal check read only the twin and the run finished with exit 0 (a
    probe's find). record_tail_error is measured here again from plant_loop.csv."""
    d = tmp_path / "res"
    out = cli("run", scenario_file(tmp_path, doc(output__dir=str(d), design__phi=1e-10)), "--quiet")
    assert out.returncode == 3, out.stderr
    assert re.search(r"not reached in estimation 1 \(tail error 0\.\d+ noise-free, 1\.\d+ in the noisy "
                     r"record\)", out.stderr), out.stderr
    s = pd.read_csv(d / "summary.csv").iloc[0]
    rec = pd.read_csv(d / "estimation_1" / "plant_loop.csv")
    twin = pd.read_csv(d / "estimation_1" / "reference_response.csv")
    n = len(rec) // 5
    mine = (rec["y_dev"] - rec["r"]).abs().iloc[-n:].max()
    assert s["record_tail_error"] == pytest.approx(mine, rel=1e-8)
    assert s["plant_loop_tail_error"] == pytest.approx((twin["y_dev"] - twin["r"]).abs().iloc[-n:].max(), rel=1e-8)
    assert s["plant_loop_tail_error"] < 0.2 * 3.0 < s["record_tail_error"]
    assert not s["plant_loop_converged"]


def test_without_noise_the_record_is_its_own_reference_for_the_tail_error(tmp_path):
    from pyid.experiment import run_experiment
    sc = load_scenario(ROOT / "scenarios" / "state_space.yaml")
    sc = sc.model_copy(update={"output": sc.output.model_copy(update={"figures": False}), "estimations": 1})
    (e,) = run_experiment(sc, tmp_path / "o", progress=False)
    assert e.record_tail_error == e.tail_error and e.plant_loop_converged and e.converged


@pytest.mark.parametrize("profile,rc", [
    ([303.15, 303.25, 306.15], 0),      # 0.1 K, then 2.9 K: the last step settles
    ([303.15, 306.15, 306.55], 3)])     # 3 K, then 0.4 K at the end: the last step is missed
def test_the_goal_check_is_scaled_by_the_last_set_point_step(tmp_path, profile, rc):
    """Several set-point steps: the tail (the last fifth of the record) is judged against the
    last step's set point, so its size is the scale of the check. Scaled by the first step,
    a 0.1 K first step failed a loop 2 % off its 2.9 K last step (exit 3), and a 3 K first step
    passed a last step of 0.4 K missed by 99 % (exit 0; probe's finds). The figures are checked
    against the record itself."""
    d = tmp_path / "res"
    t2 = 300.0 if rc == 0 else 2900.0
    sp = [{"time": 0.0, "value": profile[0]}, {"time": 50.0, "value": profile[1]},
          {"time": t2, "value": profile[2]}]
    out = cli("run", scenario_file(tmp_path, doc(output__dir=str(d), setpoint=sp, horizon=3000.0,
                                                 noise__sigma=0.0)), "--quiet")
    assert out.returncode == rc, out.stderr
    rec = pd.read_csv(d / "estimation_1" / "plant_loop.csv")
    tail = (rec["y_dev"] - rec["r"]).abs().iloc[-len(rec) // 5:].max()
    last = abs(profile[2] - profile[1])
    s = pd.read_csv(d / "summary.csv").iloc[0]
    assert s["plant_loop_tail_error"] == pytest.approx(tail, rel=1e-8)
    assert (tail < 0.2 * last) == (rc == 0) and bool(s["plant_loop_converged"]) == (tail < 0.05 * last)
    if rc:
        assert out.stderr == (f"error: {d.parent / 's.yaml'}: set point 306.55 not reached in estimation 1 "
                              f"(tail error {tail:.3g}): the plant loop's error over the last fifth of the "
                              "record stays above 20 % of the last set-point step (0.4)\n"), out.stderr


def test_a_signal_inside_a_finaliser_is_delivered_after_it():
    """A stop raised inside a __del__ is printed as "Exception ignored" and dropped: a sweep
    interrupted while a Dask future was being finalised exited 0 (found in CI). The handler
    holds it there and delivers it again right after."""
    from pyid import interrupt
    from pyid.errors import Interrupted

    class Finalised:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.02)                     # the handler runs here, inside __del__

    with pytest.raises(Interrupted):
        with interrupt.handle_signals():
            obj = Finalised()
            del obj
            time.sleep(1.0)                      # redelivered within 50 ms
