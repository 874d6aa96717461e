"""Golden results: compare a run with blessed reference results within per-signal bands.

tests/golden/<scenario>/ holds the blessed files (summary.csv, iterations.csv and the plant-loop
and model-loop series of every estimation), and tests/golden/MANIFEST.json records for each
scenario the sha256 of every golden file, when and why it was blessed, and the toolchain
versions. ``make bless S=... REASON="..."`` is the only way to change them.

The comparison follows the spirit of the FMI Cross-Check rules: a value passes when
|actual - golden| <= abs + rel * |golden| for its signal's band (tests/golden/bands.json).
Every column of every file is compared: numbers and each coefficient of a polynomial within
the column's band, flags and text exactly. A failure names the file, the column and the first
divergent row (with its time or its estimation/iteration/scheme), the values and the band.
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
    return repository("pyid check and bless (the golden results)", "pass --golden DIR") / "tests" / "golden"
SERIES_FILES = ("plant_loop.csv", "model_loop.csv")
# written only when the record is noisy (sigma > 0): the noise-free twin the metrics are taken on
OPTIONAL_SERIES_FILES = ("reference_response.csv",)
_SERIES = SERIES_FILES + OPTIONAL_SERIES_FILES
TABLE_FILES = ("summary.csv", "iterations.csv", "comparison.csv")
# the columns that name a row of a table in a failure message (compared exactly as well)
ROW_KEYS = {"summary.csv": ["estimation"], "iterations.csv": ["estimation", "iteration"],
            "comparison.csv": ["estimation", "scheme"]}
EXACT = "exact"


def golden_files(run_dir: Path) -> list[str]:
    """Relative paths of the files that make up a scenario's golden result."""
    run_dir = Path(run_dir)
    files = list(TABLE_FILES)
    for est in sorted(run_dir.glob("estimation_*/"), key=lambda p: int(p.name.split("_")[1])):
        files += [f"{est.name}/{name}" for name in SERIES_FILES]
        files += [f"{est.name}/{name}" for name in OPTIONAL_SERIES_FILES if (est / name).is_file()]
    return files


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _bands(golden: Path) -> dict:
    return json.loads((golden / "bands.json").read_text())


def _band_of(bands: dict, name: str, col: str):
    """The band of column ``col`` of file ``name``: the file's own table in bands.json
    (``"columns"``), else, for the series, the per-signal band; None when there is none."""
    own = bands.get("columns", {}).get(name, {})
    if col in own:
        return own[col]
    if name in _SERIES and col in bands:
        return bands[col]
    return None


def _numbers(cell: str):
    """A cell as a tuple of floats: a scalar, a polynomial (coefficients separated by blanks,
    results.fmt_poly) or () for an empty cell; None when it is not numeric."""
    try:
        return tuple(float(x) for x in cell.split())
    except ValueError:
        return None


def _cell_within(a: str, g: str, band) -> tuple[bool, str]:
    """(passes, tolerance text) of one cell: every coefficient within abs + rel*|golden|
    (NaN only matches NaN, inf only the same inf), or the same text for an exact column."""
    if band == EXACT:
        return a == g, "exact"
    an, gn = _numbers(a), _numbers(g)
    txt = f"band {band['abs']:g} + {band['rel']:g}*|golden|"
    if an is None or gn is None:
        return a == g, txt + " (not numeric: compared as text)"
    if len(an) != len(gn):
        return False, txt + f" ({len(an)} vs {len(gn)} coefficients)"
    for x, y in zip(an, gn):
        if np.isnan(x) or np.isnan(y):
            if not (np.isnan(x) and np.isnan(y)):
                return False, txt
        elif np.isinf(x) or np.isinf(y):
            if x != y:
                return False, txt
        elif not abs(x - y) <= band["abs"] + band["rel"] * abs(y):
            return False, txt
    return True, txt


def _read(path: Path) -> pd.DataFrame:
    # every cell as its text: polynomials, flags and notes are compared as written
    return pd.read_csv(path, dtype=str, keep_default_na=False)


def _row_name(name: str, gold: pd.DataFrame, i: int) -> str:
    if name in _SERIES:
        return f"row {i + 1} (t = {gold['t'].iloc[i]})"
    keys = ", ".join(f"{k} = {gold[k].iloc[i]}" for k in ROW_KEYS[name] if k in gold)
    return f"row {i + 1} ({keys})"


def _compare_file(path: Path, gpath: Path, name: str, bands: dict) -> list[str]:
    """Every column of one result file against its golden file: one message per column that
    diverges (its first divergent row, the values and the band, and how many rows diverge)."""
    act, gold = _read(path), _read(gpath)
    if list(act.columns) != list(gold.columns):
        return [f"{path}: columns {list(act.columns)} differ from golden {list(gold.columns)} "
                "(a change of columns is a change of results: `make bless` with a reason)"]
    if len(act) != len(gold):
        return [f"{path}: {len(act)} rows, golden has {len(gold)}"]
    problems = []
    for col in gold.columns:
        band = _band_of(bands, name, col)
        if band is None:
            problems.append(f"{path}: column '{col}' has no band in bands.json (every column of "
                            f"{name} is compared: give it a band or \"exact\")")
            continue
        if name in ROW_KEYS and col in ROW_KEYS[name]:
            band = EXACT
        bad, first_txt = [], ""
        for i, (a, g) in enumerate(zip(act[col], gold[col])):
            ok, txt = _cell_within(a, g, band)
            if not ok:
                if not bad:
                    first_txt = txt
                bad.append(i)
        if bad:
            i = bad[0]
            problems.append(f"{path}: first divergence at {_row_name(name, gold, i)}, column "
                            f"'{col}': {act[col].iloc[i]!r} vs golden {gold[col].iloc[i]!r} "
                            f"({first_txt}); {len(bad)} rows outside the band")
    return problems


def compare(run_dir: Path, scenario: str, golden=None) -> list[str]:
    """Divergences of run_dir from <golden>/<scenario> (empty list: within the bands).

    Every column of every golden file is compared (summary.csv, iterations.csv,
    comparison.csv and each estimation's plant-loop and model-loop series): numbers and every
    coefficient of a polynomial within their column's band (``abs + rel*|golden|``, bands.json),
    flags and text exactly. A column without a band is itself a divergence, so a new column
    cannot go unchecked. ``golden`` is the golden folder (default: :func:`golden_dir`).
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
        if not (run_dir / rel).is_file():
            problems.append(f"{run_dir / rel}: missing (golden has it)")
            continue
        problems += _compare_file(run_dir / rel, gdir / rel, Path(rel).name, bands)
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
        return (run_dir / "status.txt").read_text(errors="replace").strip()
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
    fmu_man = json.loads((repository("pyid bless (the FMU manifest)") / "fmus" / "MANIFEST.json").read_text())
    man[scenario] = {"reason": reason.strip(), "blessed": datetime.date.today().isoformat(),
                     "versions": _versions(),
                     "fmus": {k: v["sha256"] for k, v in fmu_man["fmus"].items()},
                     "files": {rel: _sha(gdir / rel) for rel in files}}
    mpath.write_text(json.dumps(man, indent=2, sort_keys=True) + "\n")
    return gdir
