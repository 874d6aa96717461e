"""Golden results: compare a run with blessed reference results within per-signal bands.

tests/golden/<scenario>/ holds the blessed files (summary.csv, iterations.csv and the plant-loop
and model-loop series of every estimation), and tests/golden/MANIFEST.json records for each
scenario the sha256 of every golden file, when and why it was blessed, and the toolchain
versions. ``make bless S=... REASON="..."`` is the only way to change them.

The comparison follows the spirit of the FMI Cross-Check rules: a value passes when
|actual - golden| <= abs + rel * |golden| for its signal's band (tests/golden/bands.json).
A failure names the file and the first divergence: time (or row), signal, values and band.
"""
from __future__ import annotations

import datetime
import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd

from .errors import GoldenError

__all__ = ["compare", "bless", "golden_dir", "golden_files"]

ROOT = Path(__file__).resolve().parents[1]


def __getattr__(name):
    # ``GOLDEN`` is resolved when it is asked for, never at import time; a test may still set
    # ``golden.GOLDEN`` (monkeypatch) to redirect every function of this module
    if name == "GOLDEN":
        return ROOT / "tests" / "golden"
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def golden_dir(golden=None) -> Path:
    """The golden folder: ``golden`` if given, else ``GOLDEN`` if set on the module, else the
    repository's tests/golden (resolved now, not at import)."""
    if golden is not None:
        return Path(golden)
    g = globals().get("GOLDEN")
    if g is not None:
        return Path(g)
    from .repo import repository
    return repository("the golden results", "pass --golden DIR") / "tests" / "golden"
SERIES_COLUMNS = {"plant_loop.csv": ["r", "y", "y_meas", "u"], "model_loop.csv": ["y", "u"]}
SUMMARY_COLUMNS = ["overshoot_pct", "settling_time_s", "J_delta", "J_delta_y", "J_delta_du",
                   "y_loop_gap_rms", "nR_rel_first"]
ITERATION_COLUMNS = ["nR_rel"]


def golden_files(run_dir: Path) -> list[str]:
    """Relative paths of the files that make up a scenario's golden result."""
    run_dir = Path(run_dir)
    files = ["summary.csv", "iterations.csv"]
    for est in sorted(run_dir.glob("estimation_*/"), key=lambda p: int(p.name.split("_")[1])):
        files += [f"{est.name}/{name}" for name in SERIES_COLUMNS]
    return files


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _bands(golden: Path) -> dict:
    return json.loads((golden / "bands.json").read_text())


def _check(file: str, key_name: str, keys, signal: str, actual, golden, band) -> str | None:
    a, g = np.asarray(actual, float), np.asarray(golden, float)
    if a.shape != g.shape:
        return f"{file}: signal '{signal}' has {a.size} values, golden has {g.size}"
    both_inf = np.isinf(a) & np.isinf(g) & (np.sign(a) == np.sign(g))
    with np.errstate(invalid="ignore"):          # inf where both are inf: handled by both_inf
        tol = band["abs"] + band["rel"] * np.abs(g)
        bad = ~both_inf & ~(np.abs(a - g) <= tol)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        return (f"{file}: first divergence at {key_name} = {keys[i]:g}, signal '{signal}': "
                f"{a[i]:.12g} vs golden {g[i]:.12g} (band {band['abs']:g} + {band['rel']:g}*|golden| "
                f"= {tol[i]:.3g}); {int(bad.sum())} values outside the band")
    return None


def compare(run_dir: Path, scenario: str, golden=None) -> list[str]:
    """Divergences of run_dir from <golden>/<scenario> (empty list: within the bands).

    ``golden`` is the golden folder (default: :func:`golden_dir`, the repository's tests/golden).
    """
    root = golden_dir(golden)
    run_dir, gdir = Path(run_dir), _target(root, scenario)
    if not gdir.is_dir():
        return [f"no golden result for scenario '{scenario}' in {gdir} (run `make bless`)"]
    bands = _bands(root)
    problems = []
    man = json.loads((root / "MANIFEST.json").read_text()).get(scenario, {})
    for rel, sha in man.get("files", {}).items():
        if not (gdir / rel).exists() or _sha(gdir / rel) != sha:
            problems.append(f"golden file {gdir / rel} does not match its manifest sha256: golden "
                            "results change only through `make bless`")
    if sorted(golden_files(run_dir)) != sorted(golden_files(gdir)):
        problems.append(f"{run_dir}: files {golden_files(run_dir)} differ from golden {golden_files(gdir)}")
        return problems
    for rel in golden_files(gdir):
        act, gold = pd.read_csv(run_dir / rel), pd.read_csv(gdir / rel)
        name = Path(rel).name
        if name in SERIES_COLUMNS:
            cols, key_name, keys = SERIES_COLUMNS[name], "t", gold["t"].to_numpy()
        elif name == "summary.csv":
            cols, key_name, keys = SUMMARY_COLUMNS, "estimation", gold["estimation"].to_numpy()
        else:
            cols, key_name = ITERATION_COLUMNS, "row"
            keys = np.arange(len(gold))
        for c in cols:
            msg = _check(str(run_dir / rel), key_name, keys, c, act[c], gold[c], bands[c])
            if msg:
                problems.append(msg)
    return problems


def _target(root: Path, scenario: str) -> Path:
    """<root>/<scenario>, refused unless it is a folder strictly inside ``root`` (a name such as
    ``..``, ``.``, ``a/b`` or a symlink pointing elsewhere never reaches outside)."""
    from .scenario import NAME_PATTERN
    import re
    if not isinstance(scenario, str) or not re.match(NAME_PATTERN, scenario):
        raise GoldenError(f"golden: scenario name {scenario!r} is not a plain name "
                          "(letters, digits, '_' or '-', not starting with a digit or '-')")
    root_r = root.resolve()
    gdir = root / scenario
    g_r = gdir.resolve()
    if g_r.parent != root_r or g_r == root_r:
        raise GoldenError(f"golden: {gdir} resolves to {g_r}, which is not a folder strictly "
                          f"inside the golden folder {root_r}")
    return gdir


def _run_status(run_dir: Path) -> str:
    try:
        return (run_dir / "status.txt").read_text().strip()
    except OSError:
        return ""


def bless(run_dir: Path, scenario: str, reason: str, golden=None) -> Path:
    """Copy run_dir's result files to <golden>/<scenario> and record why in the manifest.

    Refused (:class:`GoldenError`, nothing changed) without a reason, for a run whose
    status.txt does not say "finished", or for a target that is not strictly inside the golden
    folder (``golden``, default :func:`golden_dir`).
    """
    if not reason or not reason.strip():
        raise GoldenError("bless needs a reason (REASON=\"...\"): it is recorded in the golden manifest")
    from .report import _versions
    root = golden_dir(golden)
    run_dir = Path(run_dir)
    gdir = _target(root, scenario)
    status = _run_status(run_dir)
    if not status.startswith("finished"):
        raise GoldenError(f"{run_dir / 'status.txt'}: the run is not finished "
                          f"({status.splitlines()[0] if status else 'no status'}); only a finished "
                          "run can be blessed")
    files = golden_files(run_dir)
    missing = [rel for rel in files if not (run_dir / rel).is_file()]
    if missing:
        raise GoldenError(f"{run_dir}: result files missing: {', '.join(missing)}")
    if gdir.is_symlink():
        gdir.unlink()
    elif gdir.exists():
        shutil.rmtree(gdir)
    for rel in files:
        (gdir / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(run_dir / rel, gdir / rel)
    mpath = root / "MANIFEST.json"
    man = json.loads(mpath.read_text()) if mpath.exists() else {}
    from .repo import repository
    fmu_man = json.loads((repository("bless (the FMU manifest)") / "fmus" / "MANIFEST.json").read_text())
    man[scenario] = {"reason": reason.strip(), "blessed": datetime.date.today().isoformat(),
                     "versions": _versions(),
                     "fmus": {k: v["sha256"] for k, v in fmu_man["fmus"].items()},
                     "files": {rel: _sha(gdir / rel) for rel in files}}
    mpath.write_text(json.dumps(man, indent=2, sort_keys=True) + "\n")
    return gdir
