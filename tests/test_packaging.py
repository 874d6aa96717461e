"""The package as a user gets it: a wheel installed into a fresh virtual environment, the
``pyid`` console script run from another working directory, and ``--help`` on every verb."""
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from pyid.__main__ import main

ROOT = Path(__file__).resolve().parents[1]
VERBS = ["run", "bless", "check", "sweep", "bench"]


def _sh(cmd, cwd, timeout=300):
    out = subprocess.run([str(c) for c in cmd], cwd=cwd, capture_output=True, text=True,
                         timeout=timeout)
    assert out.returncode == 0, f"{' '.join(map(str, cmd))} failed ({out.returncode}):\n" \
                                f"{out.stdout[-2000:]}\n{out.stderr[-2000:]}"
    return out.stdout


def _help(argv, capsys) -> str:
    with pytest.raises(SystemExit) as exc:
        main(argv + ["--help"])
    assert exc.value.code == 0
    return capsys.readouterr().out


def test_every_verb_has_help(capsys):
    top = _help([], capsys)
    assert top.startswith("usage: pyid ")
    verbs = re.search(r"\{([a-z,-]+)\}", top).group(1).split(",")
    assert set(VERBS) <= set(verbs), verbs          # the verbs the README names, at least
    for verb in verbs:                              # and every verb the parser has
        text = _help([verb], capsys)
        assert text.startswith(f"usage: pyid {verb}"), text[:80]
        assert "-h, --help" in text


def test_wheel_installs_into_a_fresh_venv_and_runs_from_another_folder(tmp_path):
    # build from a copy: an in-tree build would leave build/ and *.egg-info in the checkout
    src = tmp_path / "src"
    shutil.copytree(ROOT / "pyid", src / "pyid", ignore=shutil.ignore_patterns("__pycache__"))
    for f in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / f, src / f)
    dist = tmp_path / "dist"
    _sh([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", dist, src], tmp_path)
    wheels = list(dist.glob("pyid-*.whl"))
    assert len(wheels) == 1, wheels

    # a fresh venv; this interpreter's pip installs into it (no pip bootstrap: faster)
    venv = tmp_path / "venv"
    _sh([sys.executable, "-m", "venv", "--without-pip", venv], tmp_path)
    py = venv / "bin" / "python"
    _sh([sys.executable, "-m", "pip", "--python", py, "install", "-q", "--no-compile",
         "-c", ROOT / "requirements.txt", wheels[0]], tmp_path, timeout=600)

    work = tmp_path / "work"
    work.mkdir()
    scenario = (ROOT / "scenarios" / "short.yaml").read_text()
    assert "fmu: ../fmus/CSTR.fmu" in scenario
    (work / "short.yaml").write_text(
        scenario.replace("fmu: ../fmus/CSTR.fmu", f"fmu: {ROOT / 'fmus' / 'CSTR.fmu'}"))

    assert "usage: pyid" in _sh([venv / "bin" / "pyid", "--help"], work)
    out = _sh([venv / "bin" / "pyid", "run", "short.yaml", "--quiet"], work)
    assert "estimation 1: overshoot" in out
    assert (work / "results" / "short" / "status.txt").read_text().startswith("finished")
    assert (work / "results" / "short" / "summary.csv").read_text().count("\n") == 2

    code = "import pyid; print(pyid.__version__); print(pyid.__file__)"
    version, where = _sh([py, "-c", code], work).split()
    # the standard-scheme comparison reduces models with control.balred, which needs slycot
    balred = ("import control; r = control.balred(control.ss(control.tf([1.0], [1.0, 3.0, 2.0])), 1, "
              "method='truncate'); print(r.nstates)")
    assert _sh([py, "-c", balred], work).strip() == "1"
    import pyid
    assert version == pyid.__version__
    assert Path(where).is_relative_to(venv), f"imported {where}, not the installed wheel"
