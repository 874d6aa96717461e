"""The command line: a clean run, and errors as one clear line with exit code 2."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def cli(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "pyid", *args], capture_output=True, text=True, cwd=cwd)


def test_run_short_scenario(tmp_path):
    out = cli("run", "scenarios/short.yaml", "--out", str(tmp_path / "o"), "--quiet")
    assert out.returncode == 0, out.stderr
    assert "estimation 1: overshoot" in out.stdout and (tmp_path / "o" / "summary.csv").is_file()


def test_bad_scenario_is_one_clear_error(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text((ROOT / "scenarios" / "short.yaml").read_text().replace("horizon:", "horizn:"))
    out = cli("run", str(bad))
    assert out.returncode == 2
    assert out.stderr.startswith(f"error: {bad}: ") and "Traceback" not in out.stderr
    assert "did you mean 'horizon'?" in out.stderr


def test_missing_fmu_is_one_clear_error(tmp_path):
    bad = tmp_path / "nofmu.yaml"
    bad.write_text((ROOT / "scenarios" / "short.yaml").read_text().replace("../fmus/CSTR.fmu", "nope.fmu"))
    out = cli("run", str(bad), "--out", str(tmp_path / "o"))
    assert out.returncode == 2 and "nope.fmu: FMU file not found" in out.stderr
    assert "Traceback" not in out.stderr
    # a relative plant.fmu is resolved against the scenario's folder, not the working directory:
    # the error says where it looked
    assert out.stderr.count("\n") == 1 and out.stderr.rstrip().endswith(
        f"(plant.fmu 'nope.fmu' is relative to the scenario file's folder: {tmp_path.resolve() / 'nope.fmu'})")


def test_ctrl_c_while_the_toolchain_is_imported_is_one_line(tmp_path):
    """A SIGINT before the run's own handlers are in place (imports take a second or two) is one
    line and exit 130, not a traceback."""
    import signal
    import time
    # the interpreter's own start-up (before pyid's first line) cannot be covered: measure it on
    # this machine, under its current load, and signal after it
    # (the slowest of three, with a margin: under load one start-up took longer than the one
    # measured, and the signal landed in the interpreter's site imports)
    def start_up():
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import importlib.util; importlib.util.find_spec('pyid')"],
                       check=True)
        return time.perf_counter() - t0
    startup = 1.3 * max(start_up() for _ in range(3))
    for delay in (0.05, 0.12, 0.2, 0.4):     # CPython once turned some of these into exit -2
        delay += startup
        p = subprocess.Popen([sys.executable, "-m", "pyid", "run", str(ROOT / "scenarios" / "short.yaml"),
                              "--out", str(tmp_path / f"o{delay}"), "--quiet"], stderr=subprocess.PIPE,
                             text=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        time.sleep(delay)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
        assert p.returncode == 130, (delay, p.returncode, err)
        assert "Traceback" not in err and len(err.strip().splitlines()) == 1, (delay, err)


def test_ctrl_c_inside_an_extensions_initialisation_is_one_line(tmp_path):
    """A Ctrl-C that lands inside a C extension's initialisation reaches us as
    'ImportError: initialization failed' raised from the KeyboardInterrupt: still one line
    and exit 130, not a traceback and exit 1."""
    code = ("import sys, pyid.__main__ as m\n"
            "def imports():\n"
            "    try:\n"
            "        raise KeyboardInterrupt\n"
            "    except KeyboardInterrupt as exc:\n"
            "        raise ImportError('initialization failed') from exc\n"
            "m._import_toolchain = imports\n"
            f"sys.argv = ['pyid', 'run', 'scenarios/short.yaml', '--out', {str(tmp_path / 'o')!r}]\n"
            "sys.exit(m.main())\n")
    p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 130, p.stderr
    assert "Traceback" not in p.stderr and p.stderr.strip().startswith("stopped: interrupted")
    assert len(p.stderr.strip().splitlines()) == 1


def test_a_numpy_array_over_several_lines_stays_in_its_problems_line():
    """The CLI prints one line per problem; numpy prints a long array over several lines (a
    probe saw a 'not Hurwitz: roots [...]' error on 3 lines): a break inside brackets joins."""
    from pyid.__main__ import problem_lines
    text = ("filter denominator [1.  0.0123 0.0004\n 0.000001] is not Hurwitz: roots [-0.01+0.02j\n"
            " -0.01-0.02j  0.003+0.j  ]\nkey 'horizon': expected a number (f(x) = [1, 2])\n\n")
    assert problem_lines(text) == [
        "filter denominator [1.  0.0123 0.0004 0.000001] is not Hurwitz: roots [-0.01+0.02j "
        "-0.01-0.02j  0.003+0.j  ]", "key 'horizon': expected a number (f(x) = [1, 2])"]
    assert problem_lines("a ] b\nc") == ["a ] b", "c"]       # a stray bracket never swallows the rest


def _second_design_fails(monkeypatch, exc: Exception) -> None:
    """pyid.experiment.choose_design raises ``exc`` at its second call (the design of
    estimation 2)."""
    from pyid import experiment
    real, calls = experiment.choose_design, []

    def fail_second(*a, **k):
        calls.append(1)
        if len(calls) == 2:
            raise exc
        return real(*a, **k)
    monkeypatch.setattr(experiment, "choose_design", fail_second)


def test_a_failure_that_names_its_estimation_is_not_named_twice_in_the_status(tmp_path, monkeypatch):
    """status.txt said 'estimation 2 ...: estimation 2: ...' (a probe's finding)."""
    import pytest
    from pyid import experiment
    from pyid.errors import DesignError, ExperimentError
    from pyid.scenario import load_scenario
    _second_design_fails(monkeypatch, DesignError("no design meets the bound"))
    sc = load_scenario(ROOT / "scenarios" / "short.yaml").model_copy(update={"estimations": 2})
    with pytest.raises(ExperimentError):
        experiment.run_experiment(sc, tmp_path / "o", progress=False)
    status = (tmp_path / "o" / "status.txt").read_text()
    assert status.startswith("failed: estimation 2") and status.count("estimation 2") == 1, status
    assert "no design meets the bound" in status


def test_a_run_that_fails_in_an_estimation_says_which_on_the_command_line(tmp_path, monkeypatch, capsys):
    """The CLI line of a failed run gave the error alone; status.txt said where (a probe's
    finding): the line names the estimation as the status does."""
    from pyid.__main__ import main
    from pyid.errors import PolynomialError
    _second_design_fails(monkeypatch, PolynomialError("filter denominator [1. 2.] is not Hurwitz"))
    short = tmp_path / "s.yaml"
    short.write_text((ROOT / "scenarios" / "short.yaml").read_text().replace("../fmus/", f"{ROOT}/fmus/")
                     .replace("estimations: 1", "estimations: 2"))
    rc = main(["run", str(short), "--out", str(tmp_path / "o"), "--quiet"])
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert rc == 2 and len(err) == 1, err
    assert err[0].startswith(f"error: {short}: estimation 2") and "is not Hurwitz" in err[0], err


def test_out_with_a_tilde_is_the_home_folder_and_check_without_a_run_folder_is_exit_2(tmp_path, monkeypatch):
    """``--out=~/x`` (which the shell leaves as it is) is the home folder's x; ``check --no-run``
    of a folder that does not exist is bad input (2, one line), not a result outside the bands (1)."""
    import os
    env = {**os.environ, "HOME": str(tmp_path)}
    p = subprocess.run([sys.executable, "-m", "pyid", "check", "scenarios/short.yaml", "--no-run",
                        "--out=~/nowhere"], capture_output=True, text=True, cwd=ROOT, env=env)
    assert p.returncode == 2, p
    assert p.stderr.count("\n") == 1 and f"no results folder {tmp_path / 'nowhere'} " in p.stderr, p.stderr
    # nor is a run that did not finish
    (tmp_path / "cut").mkdir()
    (tmp_path / "cut" / "status.txt").write_text("interrupted at estimation 1, co-simulation (SIGINT)\n")
    p = cli("check", "scenarios/short.yaml", "--no-run", "--out", str(tmp_path / "cut"))
    assert p.returncode == 2 and "did not finish (status.txt: interrupted at estimation 1" in p.stderr, p


def test_sigterm_during_an_export_leaves_no_temporary_folder(tmp_path):
    """A killed export left its .controller-* folder behind (the results folder was then refused
    by the next run as holding files pyid did not write): now the export stops in one line,
    exit 143, and the folder is as it was."""
    import signal
    import time
    r = cli("run", "scenarios/short.yaml", "--out", str(tmp_path / "o"), "--quiet")
    assert r.returncode == 0, r.stderr
    p = subprocess.Popen([sys.executable, "-m", "pyid", "export", str(tmp_path / "o")], cwd=ROOT,
                         stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not any(q.name.startswith(".controller-") for q in (tmp_path / "o").iterdir()):
        assert p.poll() is None and time.monotonic() < deadline, "the export ended before it was signalled"
        time.sleep(0.01)
    p.send_signal(signal.SIGTERM)
    err = p.communicate(timeout=60)[1]
    assert p.returncode == 143 and err.strip().endswith("controller is as it was before the export"), err
    assert not [q.name for q in (tmp_path / "o").iterdir() if q.name.startswith(".controller-")]
    assert not (tmp_path / "o" / "controller").exists()
    assert cli("run", "scenarios/short.yaml", "--out", str(tmp_path / "o"), "--quiet").returncode == 0


def test_check_without_golden_results_says_how_to_bless_outside_the_repository(tmp_path):
    """Outside the repository there is no Makefile: the advice is the command line's own."""
    empty = tmp_path / "golden"
    empty.mkdir()
    out = cli("check", str(ROOT / "scenarios" / "short.yaml"), "--golden", str(empty), "--no-run")
    assert out.returncode == 2 and out.stderr.count("\n") == 1, out.stderr
    assert (f"bless one first: python -m pyid bless {ROOT / 'scenarios' / 'short.yaml'} --golden {empty} "
            "--reason") in out.stderr, out.stderr
