"""Monte Carlo robustness sweeps on Dask: N variants of a scenario, in parallel.

The paper claims that the controller "stabilizes the reactor at an arbitrary set point in spite of
uncertainties in the kinetics". A sweep backs that with numbers: each variant perturbs the
plant's kinetic and heat-transfer parameters (FMU start values, uniformly within +-X %) and the
noise seed, then runs the whole iterative identification and design of the base scenario.

* Variant i draws its perturbation from numpy's generator seeded with (seed, i): the same sweep
  file gives the same variants and numbers in any order, on any number of workers.
* By default the sweep starts a ``LocalCluster`` of worker **processes** (one FMU instance per
  process); with ``scheduler`` in the sweep file or PYID_DASK_SCHEDULER it uses that cluster.
* Nothing is shared with the workers but the scheduler address: the client ships the validated
  scenario (data) and the FMU bytes (a worker plugin, so once per worker, also to workers that
  join or restart later; cached by sha256 in the worker's temporary folder); a variant runs in a temporary folder of its worker that is
  removed afterwards and returns everything the client writes (its row, and the last
  estimation's plant-loop record as compressed arrays, bounded in size).
* Before any variant is submitted, the versions of pyid, fmpy, numpy, scipy, dask, distributed
  and cloudpickle (and Python's major.minor) on the scheduler and every worker are compared
  with the client's; a difference is one error line naming the process and what to install.
  Workers that join later are checked when they join and retired when they differ.
* The client alone writes the results, each the moment its variant finishes (variants/<i>.json,
  variants/<i>.npz, a row of sweep.csv), then sweep_summary.csv, the figures and report.md
  (:mod:`pyid.sweep_report`). A variant that raises is reported with its error and traceback; a
  variant whose worker dies is resubmitted once, then reported failed; the others go on.
  Ctrl-C cancels what is still running and writes the report of what finished.

Exit codes of ``pyid sweep``: 0 every variant ran (status ok), 1 at least one variant (or the
nominal run) failed, 2 bad input or environment (sweep file, scenario, FMU, workers, scheduler,
versions; also every variant failed before its first record, in the run's preflight), 130 / 143
interrupted by SIGINT (Ctrl-C) / SIGTERM (what finished is written, and report.md says it was
interrupted and by which signal).
"""
from __future__ import annotations

import copy
import csv
import fcntl
import hashlib
import io
import json
import os
import re
import sys
import tempfile
import threading
import time
import traceback
import uuid
import warnings
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import pandas as pd
from pydantic import Field, ValidationError

from . import interrupt
from .cosim import is_terminal
from .errors import PyidError, SweepError
from .plant import PlantError, read_fmu
from .results import json_numbers, json_text
from .scenario import NAME_PATTERN, Scenario, ScenarioError, _format_errors, _Strict, load_scenario, read_yaml

__all__ = ["SweepSpec", "load_sweep", "variant_values", "run_variant", "run_sweep", "bench_speedup",
           "local_cluster", "check_environment", "SweepInterrupted", "EXIT_OK", "EXIT_FAILED",
           "EXIT_INPUT", "EXIT_INTERRUPTED", "EXIT_TERMINATED", "max_local_workers"]

EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130

CONNECT_TIMEOUT_S = 5.0          # an unreachable scheduler is an error after this
WORKER_WAIT_S = 60.0             # an external scheduler without workers: error after this
SCHEDULER_TIMEOUT_S = 30.0       # a scheduler that does not answer for this long is lost
CLEANUP_TIMEOUT_S = 10.0         # the plugin's removal at the end waits at most this
ENV_CHECK_TIMEOUT_S = 30.0       # a worker that does not answer the environment check in this
                                 # long is named, and the sweep does not start
MAX_RECORD_BYTES = 8 * 2 ** 20   # compressed record of one variant (after decimation)
PACKAGES = ("pyid", "fmpy", "numpy", "scipy", "dask", "distributed", "cloudpickle")


class SweepInterrupted(SweepError):
    """Ctrl-C / SIGINT (exit code 130) or SIGTERM (143) during a sweep: what finished is written."""
    exit_code = EXIT_INTERRUPTED


EXIT_TERMINATED = 143


def _interrupt_name(exc: BaseException) -> str:
    """SIGINT or SIGTERM: the signal of a stop (pyid.interrupt's Interrupted, or a plain
    KeyboardInterrupt when the sweep runs without the command's signal handling)."""
    return getattr(exc, "signame", "SIGINT")


def _interrupt_code(name: str) -> int:
    return EXIT_TERMINATED if name == "SIGTERM" else EXIT_INTERRUPTED


def local_cpus() -> int:
    """The CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:          # not on Linux
        return os.cpu_count() or 1


def max_local_workers() -> int:
    """Most worker processes a local sweep may start: 4 per core (documented in README)."""
    return 4 * (os.cpu_count() or 1)


class SweepSpec(_Strict):
    name: str = Field(pattern=NAME_PATTERN)
    scenario: str
    variants: int = Field(ge=1, le=100000)
    seed: int = Field(0, ge=0)
    # FMU parameter -> relative +-X (0.1: +-10 %; below 1, so that the sign stays)
    perturb: dict[str, Annotated[float, Field(ge=0, lt=1)]] = Field(default_factory=dict)
    # variant -> start values: a number, a whole array (a list, as in plant.start_values) or an
    # element 'x[i]' / 'x[i,j]' of an array parameter (1-based)
    overrides: dict[int, dict[str, float | list]] = Field(default_factory=dict)
    workers: int = Field(2, ge=1, le=256)
    scheduler: Optional[str] = Field(None, min_length=1)   # "" was the local cluster, silently
    output_dir: Optional[str] = None
    records: bool = True                  # ship the last plant-loop record (envelope figure)
    record_points: int = Field(4000, ge=10, le=200000)   # at most this many samples per signal
    source: Optional[str] = Field(None, exclude=True)

    def path(self, p: str) -> Path:
        """A path of the sweep file: ``~`` is the user's home; relative to the file's folder."""
        q = Path(p).expanduser()
        return q if q.is_absolute() else Path(self.source).parent / q


def load_sweep(path) -> SweepSpec:
    path = Path(path)
    data = read_yaml(path)           # UTF-8 text, each key once per mapping
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: a sweep file is a YAML mapping")
    if "source" in data:
        raise ScenarioError(f"{path}: unknown key 'source' (reserved)")
    try:
        spec = SweepSpec.model_validate({**data, "source": str(path)})
    except ValidationError as exc:
        raise ScenarioError(_format_errors(str(path), exc, SweepSpec)) from None
    outside = sorted(i for i in spec.overrides if not 0 <= i < spec.variants)
    if outside:                       # it would be silently ignored: no such variant runs
        raise ScenarioError(f"{path}: key 'overrides': variant {outside[0]} is not one of the "
                            f"sweep's variants 0 to {spec.variants - 1} (key 'variants' is "
                            f"{spec.variants})")
    load_scenario(spec.path(spec.scenario))           # fail early on a bad base scenario
    return spec


def variant_values(spec: SweepSpec, base_values: dict, i: int) -> dict:
    """FMU start values of variant i: base * (1 + U(-X, X)) per parameter (or array element),
    then overrides."""
    rng = np.random.default_rng([spec.seed, i])
    vals = {}
    for name in sorted(spec.perturb):
        x = spec.perturb[name]
        vals[name] = float(base_values[name] * (1.0 + rng.uniform(-x, x)))
    # a parameter another variant overrides keeps its base value here, set explicitly: its
    # param_<name> cell says the value this variant ran with (it was empty). Not an element of
    # an array this variant overrides whole: written into it, the base value replaced the override
    from .plant import _indices
    mine = spec.overrides.get(i, {})
    for name in sorted({k for o in spec.overrides.values() for k in o} - set(vals)):
        el = _indices(name)
        if isinstance(base_values.get(name), float) and not (el and el[0] in mine):
            vals[name] = base_values[name]
    vals.update(mine)
    return vals


def _base_values(sc: Scenario, names, source=None, perturbed=None, md=None) -> dict:
    """The base value of every swept name (the scenario's start value, else the FMU's), checked:
    a parameter with a start value, not a signal of the loop; an array only by its elements
    'x[i,j]' when perturbed (one factor for a whole matrix would be a guess), whole when
    overridden (then checked against its shape). Also returns, under ``ARRAYS``, the base
    arrays whose elements are swept: {array: (flat values, shape)}. ``md``: the FMU's model
    description, when the caller has read it."""
    from .plant import _flat_index, _indices, _input_buffer, _shape
    md = md or read_fmu(sc.fmu_path)
    where = f"{source or 'sweep'}: key 'perturb' or 'overrides'"
    perturbed = set(names if perturbed is None else perturbed)
    byname = {v.name: v for v in md.modelVariables}
    sv = dict(sc.plant.start_values)
    mapped = {sc.plant.input.name, sc.plant.output.name, *(s.name for s in sc.plant.monitor)}
    vals, arrays = {}, {}
    for n in names:
        el = _indices(n)
        whole = el[0] if el and el[0] in byname and byname[el[0]].dimensions else n
        v = byname.get(whole)
        if v is None or (v.start is None and whole not in sv):
            import difflib
            close = difflib.get_close_matches(n, [k for k, x in byname.items() if x.start is not None], n=3)
            hint = f"; close matches: {', '.join(close)}" if close else ""
            raise ScenarioError(f"{where}: parameter '{n}' has no start value in {sc.fmu_path}{hint}")
        if n in mapped or whole in mapped or v.causality in ("input", "output"):
            # the loop sets or computes these: a perturbation would change nothing
            raise ScenarioError(f"{where}: '{n}' is "
                                f"{'a signal the scenario maps' if n in mapped else 'an ' + v.causality} "
                                f"of {sc.fmu_path.name}, whose value comes from the loop, not its start value: "
                                "perturb a parameter of the plant")
        if n in perturbed and v.type not in ("Real", "Float64"):
            raise ScenarioError(f"{source or 'sweep'}: key 'perturb': '{n}' is a {v.type} in "
                                f"{sc.fmu_path.name}: a relative perturbation would not be a whole "
                                "number; give its values per variant in 'overrides'")
        if v.dimensions:
            shape = _shape(md, v, sv)
            if whole == n:
                if n in perturbed:
                    raise ScenarioError(f"{source or 'sweep'}: key 'perturb': '{n}' is an array of shape "
                                        f"{shape} in {sc.fmu_path.name}: perturb its elements, e.g. "
                                        f"'{n}[{','.join(['1'] * len(shape))}]', or give whole arrays "
                                        "in 'overrides'")
                continue
            idx = el[1]
            if len(idx) != len(shape):
                raise ScenarioError(f"{where}: '{n}': '{whole}' has shape {shape}: give {len(shape)} "
                                    f"ind{'ex' if len(shape) == 1 else 'ices'}, e.g. "
                                    f"'{whole}[{','.join(['1'] * len(shape))}]'")
            if any(not 1 <= k <= d for k, d in zip(idx, shape)):
                raise ScenarioError(f"{where}: '{n}': index out of range for '{whole}' of shape {shape} "
                                    "(indices start at 1)")
            if whole not in arrays:         # the scenario's start value, else the FMU's
                arrays[whole] = (_input_buffer(v, int(np.prod(shape)), sv), shape)
            vals[n] = float(arrays[whole][0][_flat_index(idx, shape)])
        else:
            vals[n] = float(sv.get(n, v.start))
    vals[ARRAYS] = arrays
    return vals


#: the key of _base_values' result that holds the base arrays of swept elements
ARRAYS = "__arrays__"


def _check_overrides(spec: SweepSpec, sc: Scenario, md) -> None:
    """Whole arrays in 'overrides' against the FMU's model description ``md`` (size, type,
    min/max), before any variant."""
    from .plant import check_start_values
    for i, over in sorted(spec.overrides.items()):
        arrays = {k: v for k, v in over.items() if isinstance(v, list)}
        try:
            check_start_values(md, sc.fmu_path, {**sc.plant.start_values, **arrays})
        except PlantError as exc:
            raise ScenarioError(f"{spec.source or 'sweep'}: key 'overrides.{i}': {exc}") from None


def plant_start_values(start_values: dict, arrays: dict) -> dict:
    """A variant's start values for the FMU: each swept element 'x[i,j]' written into its whole
    array (the scenario's, else the FMU's start: ``arrays`` from _base_values)."""
    from .plant import _flat, _flat_index, _indices
    elements = {n: el for n in start_values if (el := _indices(n)) and el[0] in arrays}
    out = {n: v for n, v in start_values.items() if n not in elements}
    full = {}
    for name, (whole, idx) in elements.items():
        base, shape = arrays[whole]
        if whole not in full:        # an override's whole array, else the base one
            full[whole] = _flat(out[whole]) if whole in out else list(base)
        full[whole][_flat_index(idx, shape)] = float(start_values[name])
    for whole, flat in full.items():
        out[whole] = np.reshape(flat, arrays[whole][1]).tolist()
    return out


# -- errors as data ---------------------------------------------------------------------------
def error_line(exc: BaseException) -> str:
    """``Type: message`` with the exception's whole first paragraph on one line (a message
    wrapped over several lines is joined, never cut in the middle of a sentence)."""
    text = str(exc).strip()
    para = text.split("\n\n", 1)[0]
    msg = " ".join(para.split())
    return f"{type(exc).__name__}: {msg}" if msg else type(exc).__name__


# -- worker side -------------------------------------------------------------------------------
_CACHE_LOCK = threading.Lock()
_VERIFIED: set = set()


def fmu_cache_dir() -> Path:
    """The FMU cache of this process: <temporary folder>/pyid-fmu-cache-<uid>/<sha256>/<name> (one
    per user, so a worker of another user never finds a folder it cannot write)."""
    return Path(tempfile.gettempdir()) / f"pyid-fmu-cache-{os.getuid() if hasattr(os, 'getuid') else 'user'}"


def _cached_fmu(blob: bytes, sha: str, name: str) -> Path:
    """The FMU bytes as a file in this worker's cache (written once, checked by sha256)."""
    name = Path(name).name or "plant.fmu"
    path = fmu_cache_dir() / sha / name
    with _CACHE_LOCK:
        if path in _VERIFIED and path.is_file():
            return path
        if path.is_file() and hashlib.sha256(path.read_bytes()).hexdigest() == sha:
            _VERIFIED.add(path)
            return path
        if hashlib.sha256(blob).hexdigest() != sha:
            raise SweepError(f"FMU {name}: the bytes received on the worker do not match sha256 {sha}")
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{name}.{os.getpid()}.{threading.get_ident()}.tmp")
        tmp.write_bytes(blob)
        os.replace(tmp, path)
        _VERIFIED.add(path)
        return path


try:
    from distributed.diagnostics.plugin import WorkerPlugin as _WorkerPlugin
except ImportError:                    # without the dask extra: no sweeps, the rest works
    _WorkerPlugin = object


class FmuPlugin(_WorkerPlugin):
    """Puts the FMU into the cache of every worker, present and future, once (by sha256)."""
    idempotent = False

    def __init__(self, blob: bytes, sha: str, name: str):
        self.blob, self.sha, self.name = blob, sha, name

    def setup(self, worker=None):
        _cached_fmu(self.blob, self.sha, self.name)


class LocalWorkerPlugin(_WorkerPlugin):
    """The local cluster's workers ignore SIGINT and SIGTERM: a Ctrl-C in the terminal (or a
    batch system's SIGTERM) reaches the whole process group, and each worker printed its
    KeyboardInterrupt traceback, or died at once leaving its variant's temporary folder behind,
    while the client, which handles the signal, stops them anyway: it cancels the variants and
    closes the cluster, whose nannies ask each worker to stop and kill it after a timeout (a
    worker whose client died exits by itself). Only for the cluster a sweep starts itself: a
    user's own workers keep theirs."""
    idempotent = True

    def setup(self, worker=None):
        import logging
        import signal
        try:
            for sig in (signal.SIGINT, signal.SIGTERM):
                signal.signal(sig, signal.SIG_IGN)
        except ValueError:                    # not the worker process's main thread: leave it
            pass
        # and its Dask logs only from CRITICAL up (its stderr is the terminal's): a worker whose
        # last heartbeat met a scheduler closed by the Ctrl-C printed a 28-line ERROR traceback
        # after the sweep's one line; the sweep reports what happened itself
        for name in [n for n in logging.root.manager.loggerDict if n.startswith("distributed")]:
            logging.getLogger(name).setLevel(logging.CRITICAL)
        logging.getLogger("distributed").setLevel(logging.CRITICAL)
        # a warning (an FMU's, pyid.FmuWarning) is one line, as the command's own are: the
        # default format added the source line of the warnings.warn call
        import warnings
        warnings.formatwarning = lambda msg, *a, **k: f"warning: {msg}\n"


def _cached_path(sha: str, name: str) -> Path:
    path = fmu_cache_dir() / sha / (Path(name).name or "plant.fmu")
    if path not in _VERIFIED or not path.is_file():
        raise SweepError(f"FMU {name} (sha256 {sha[:12]}...) is not in this worker's cache "
                         f"{fmu_cache_dir()}: the sweep's worker plugin did not run here")
    return path


def _pack_record(df, max_points: int) -> bytes:
    # df: a pyid.cosim.Record (or a DataFrame: the same columns)
    """The plant loop of the last estimation (t, r, y, u) as compressed .npz bytes, at most
    ``max_points`` samples per signal (uniform decimation, last sample kept)."""
    n = len(df)
    stride = max(1, -(-n // max_points))
    idx = np.arange(0, n, stride)
    if idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    cols = {c: np.asarray(df[c], dtype=float) for c in ("t", "r", "y", "y_dev", "u")}
    cols["r"] = cols["r"] + (cols["y"] - cols.pop("y_dev"))     # the set point in user units
    buf = io.BytesIO()
    np.savez_compressed(buf, **{c: v[idx] for c, v in cols.items()})
    data = buf.getvalue()
    if len(data) > MAX_RECORD_BYTES:
        raise SweepError(f"record of {len(data)} bytes exceeds {MAX_RECORD_BYTES}; lower 'record_points'")
    return data


def _worker_address() -> str:
    try:
        from distributed import get_worker
        return get_worker().address
    except Exception:          # run outside a Dask worker (tests, a plain call)
        return ""


def run_variant(scenario: dict, fmu_sha256: str, fmu_name: str, i, start_values: dict,
                noise_seed: int, records: bool = True, record_points: int = 4000) -> dict:
    """One variant, on a worker: the whole experiment in a temporary folder that is removed
    afterwards. Never raises (errors are data). Returns ``{"row": ..., "record": npz bytes or
    None}``; ``scenario`` is validated Scenario data; the FMU is the one :class:`FmuPlugin` put
    into this worker's cache."""
    t0 = time.perf_counter()
    row = {"variant": i, **{f"param_{k}": v for k, v in start_values.items()}, "noise_seed": noise_seed}
    record = None
    path = None
    interrupt.phase(0, "variant's setup")       # where() of an error before run_experiment's own
    try:
        from .experiment import run_experiment
        path = _cached_path(fmu_sha256, fmu_name)
        data = dict(scenario)
        arrays = data.pop(ARRAYS, {})      # swept elements x[i,j] go into their whole arrays
        plant = dict(data["plant"])
        plant.update(fmu=str(path), start_values={**plant.get("start_values", {}),
                                                  **plant_start_values(start_values, arrays)})
        data.update(plant=plant, noise={**data.get("noise", {}), "seed": noise_seed},
                    output={**data.get("output", {}), "dir": None, "figures": False})
        sc = Scenario.model_validate(data)
        from .results import ResultWriter
        with tempfile.TemporaryDirectory(prefix="pyid-variant-") as tmp:
            # the folder goes at the end: its time series are not written at all
            # and no comparison table: a variant reports none of it
            res = run_experiment(sc, Path(tmp), progress=False,
                                 writer=ResultWriter(Path(tmp), sc, series=False), comparison=False)
        last = res[-1]
        # stable: the plant loop converged to the set point, both tail errors (noise-free and
        # of the noisy record) below 5 % of the last step (Estimation.plant_loop_converged,
        # metrics.PLANT_LOOP_TOL);
        # settled: inside the 2 % band before the record ends
        row.update({"status": "ok", "error": "", "stable": bool(last.plant_loop_converged),
                    "settled": bool(np.isfinite(last.settling_time_s)), "tail_error": last.tail_error,
                    "record_tail_error": last.record_tail_error,
                    "overshoot_pct": last.overshoot_pct, "settling_time_s": last.settling_time_s,
                    "J_delta": last.J.J, "J_delta_first": res[0].J.J,
                    "estimations": len(res),
                    "overshoot_first": res[0].overshoot_pct,
                    "settling_time_first": res[0].settling_time_s,
                    "J_common_first": res[0].J_common.J, "J_common_last": last.J_common.J,
                    "overshoot_later_max": max((e.overshoot_pct for e in res[1:]), default=float("nan")),
                    "paper_shape": paper_shape(res),
                    "model_num": " ".join(f"{c:.10g}" for c in last.model.b),
                    "model_den": " ".join(f"{c:.10g}" for c in last.model.a),
                    "controller_num": " ".join(f"{c:.10g}" for c in last.controller.q),
                    "controller_den": " ".join(f"{c:.10g}" for c in last.controller.p)})
        if records:
            record = _pack_record(last.record, record_points)
    except Exception as exc:           # reported per variant; the sweep goes on
        # the error names the user's FMU, not this worker's cached copy of it
        mine = str(scenario.get("plant", {}).get("fmu", fmu_name))
        tb = traceback.format_exc()
        line = error_line(exc)
        if path is not None:
            line, tb = line.replace(str(path), mine), tb.replace(str(path), mine)
        row.update({"status": "failed", "stable": False, "settled": False, "paper_shape": False,
                    "error": line, "failed_in": interrupt.where(), "traceback": tb})
    row["wall_s"] = time.perf_counter() - t0
    row["worker"] = _worker_address()
    return {"row": row, "record": record}


def paper_shape(res) -> bool:
    """The paper's shape of a campaign (docs/method.md section 7): the first estimation
    overshoots by at least 10 %, every later one by at most 1 %, and the last settles sooner and
    has a smaller J^Delta (common weights) than the first. False for a single estimation."""
    if len(res) < 2:
        return False
    first, last = res[0], res[-1]
    return bool(first.overshoot_pct >= 10.0 and all(e.overshoot_pct <= 1.0 for e in res[1:])
                and last.settling_time_s < first.settling_time_s
                and last.J_common.J < first.J_common.J)


COLUMNS_FIRST = ["variant", "status", "stable", "settled", "tail_error", "record_tail_error",
                 "overshoot_pct", "settling_time_s", "J_delta", "J_delta_first", "paper_shape", "estimations", "overshoot_first",
                 "overshoot_later_max", "settling_time_first", "J_common_first", "J_common_last",
                 "model_num", "model_den", "controller_num", "controller_den",
                 "noise_seed", "error", "failed_in"]
# in the JSON, not compared between runs: where and how long, and how many attempts
VOLATILE = ("wall_s", "worker", "attempts")


# -- environment ---------------------------------------------------------------------------
# The probe is defined from source in a module that is not importable, so cloudpickle ships it
# by value: it runs on a scheduler or worker that lacks pyid (which is what it must report).
_PROBE_SRC = '''
def probe(names):
    import importlib, sys
    out = {"python": "%d.%d" % sys.version_info[:2]}
    for n in names:
        try:
            out[n] = str(getattr(importlib.import_module(n), "__version__", "unknown"))
        except Exception:
            out[n] = None
    return out
'''


def _probe():
    ns = {"__name__": "pyid_environment_probe"}
    exec(_PROBE_SRC, ns)
    return ns["probe"]


def local_versions() -> dict:
    return _probe()(PACKAGES)


def compare_versions(client_v: dict, others: dict) -> list[str]:
    """Differences of each process's versions from the client's, one phrase per process."""
    problems = []
    for who, v in others.items():
        if isinstance(v, BaseException) or not isinstance(v, dict):
            problems.append(f"{who} cannot run the environment check ({error_line(v) if isinstance(v, BaseException) else v}); "
                            f"install Python {client_v['python']} with "
                            + ", ".join(f"{p}=={client_v[p]}" for p in PACKAGES if client_v.get(p)))
            continue
        bad = []
        if v.get("python") != client_v["python"]:
            bad.append(f"Python {v.get('python')} (client: {client_v['python']}; use Python {client_v['python']})")
        for p in PACKAGES:
            want, got = client_v.get(p), v.get(p)
            if got == want:
                continue
            if got is None:
                bad.append(f"no {p} (install {p}=={want})")
            elif want is None:
                bad.append(f"{p} {got} which the client lacks")
            else:
                bad.append(f"{p} {got} (client: {want}; install {p}=={want})")
        if bad:
            problems.append(f"{who} has " + ", ".join(bad))
    return problems


def check_environment(client, workers=None) -> list[str]:
    """Compare the scheduler's and the workers' versions with the client's; raise SweepError
    (one line, every offending process named) when any differ. ``workers``: only these
    addresses (and not the scheduler). Returns the addresses checked."""
    probe = _probe()
    mine = probe(PACKAGES)
    others = {}
    if workers is None:
        try:
            others["scheduler " + client.scheduler.address] = _bounded(
                lambda: client.run_on_scheduler(probe, PACKAGES), SCHEDULER_TIMEOUT_S,
                "the environment check")
        except SchedulerLost:
            raise
        except Exception as exc:
            others["scheduler " + str(client.scheduler.address)] = exc
    try:
        res = _bounded(lambda: client.run(probe, PACKAGES, workers=workers, on_error="return"),
                       ENV_CHECK_TIMEOUT_S, "the environment check")
    except SchedulerLost:
        # one worker that does not answer (stopped, hung in a call that holds its event loop)
        # held the whole check, and the sweep, for good: each is asked alone, and those that
        # still do not answer are named
        hung = _silent_workers(client, probe, workers)
        if not hung:
            raise
        raise SweepError(f"sweep: {len(hung)} worker(s) did not answer the environment check within "
                         f"{ENV_CHECK_TIMEOUT_S:g} s (stopped, hung or overloaded): "
                         + ", ".join(hung[:5]) + (" ..." if len(hung) > 5 else "")
                         + "; restart them or remove them from the cluster") from None
    for addr, v in sorted(res.items()):
        others[f"worker {addr}"] = v
    problems = compare_versions(mine, others)
    if problems:
        raise SweepError("sweep: environment differs from the client's: " + "; ".join(problems))
    return sorted(res)


def _silent_workers(client, probe, workers=None) -> list[str]:
    """The workers (of ``workers``, default all) that do not answer the probe, each asked in a
    thread of its own, within ENV_CHECK_TIMEOUT_S together; sorted."""
    if workers is None:
        workers = list(_scheduler_info(client)["workers"])
    answered: set = set()

    def ask(addr):
        try:
            client.run(probe, PACKAGES, workers=[addr], on_error="return")
        except Exception:           # an error is an answer: the check itself reports it
            pass
        answered.add(addr)
    threads = [threading.Thread(target=ask, args=(a,), daemon=True, name="pyid-env-check")
               for a in workers]
    for t in threads:
        t.start()
    deadline = time.monotonic() + ENV_CHECK_TIMEOUT_S
    for t in threads:
        t.join(max(0.0, deadline - time.monotonic()))
    return sorted(set(workers) - answered)


# -- cluster ---------------------------------------------------------------------------------
# one BLAS thread per worker process: the parallelism is across variants, not inside numpy;
# the records written in the worker itself (no writer child process, pyid.rowwriter) for the
# same reason; and no statistical profiler in the workers: it takes the GIL every 10 ms from
# the hot loop
WORKER_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
              "PYID_ROW_WRITER": "inline",
              "DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED": "False",
              "DASK_DISTRIBUTED__WORKER__PROFILE__INTERVAL": "10s",
              "DASK_DISTRIBUTED__WORKER__PROFILE__CYCLE": "100s"}


def check_workers(n, origin: str = "workers", warn: bool = True) -> int:
    """Number of local worker processes: 1 ... max_local_workers(); more than cores warns.
    ``origin`` names where the number came from (the sweep file's key or --workers)."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= max_local_workers():
        raise SweepError(f"{origin}: the number of local workers must be a whole number from 1 to "
                         f"{max_local_workers()} (4 per core on this machine), got {n!r}")
    if warn and n > (os.cpu_count() or 1):
        warnings.warn(f"{origin}: {n} workers on {os.cpu_count()} cores; variants will share cores",
                      stacklevel=2)
    return int(n)


# how old the client's view of the workers (their slots) may be when no task was lost [s]
INFO_INTERVAL_S = 0.5

# a worker death fails its variant at once (run_sweep resubmits it once); no statistical
# profiler in the workers: sampling the running variant every 10 ms made it 25 % slower.
# The periodic callbacks slowed: with Dask's defaults (an event-loop tick every 20 ms in the
# scheduler, in each nanny and in each worker; the nannies' memory check every 100 ms; the
# system monitor every 500 ms) an idle 2-worker cluster used 12 % of a core, which a sweep on as
# many workers as cores takes from the variants; with these 3 % (docs/deployment.md, section 2).
# The tick only times how long an event loop was blocked (warned about after 3 s); a worker
# over its memory limit is still stopped within 0.25 s; work stealing has nothing to move when
# each worker holds at most one variant (run_sweep's slots).
LOCAL_SCHEDULER_CONFIG = {"distributed.scheduler.allowed-failures": 0,
                          "distributed.worker.profile.enabled": False,
                          "distributed.admin.tick.interval": "500ms",
                          "distributed.worker.memory.monitor-interval": "250ms",
                          "distributed.admin.system-monitor.interval": "2s",
                          "distributed.scheduler.work-stealing": False}


def local_cluster(n_workers: int):
    """LocalCluster of single-threaded worker processes. A variant whose worker dies (a crashing
    FMU binary) comes back at once as KilledWorker (allowed-failures 0); run_sweep resubmits it
    once, on a fresh worker, then reports it as failed."""
    import dask
    from dask.distributed import LocalCluster
    n_workers = check_workers(n_workers, warn=False)
    with dask.config.set(LOCAL_SCHEDULER_CONFIG):
        # this configuration given to each nanny too: a worker the cluster starts later (a
        # nanny made again after one died) gets the same, whatever this process's is by then.
        # Dask's own logs below CRITICAL stay out of the terminal: the sweep reports what
        # happened itself (a worker that died, a variant that failed), and a worker whose last
        # heartbeat met a scheduler already closed by a Ctrl-C printed a 28-line ERROR
        # traceback after the sweep's one line
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                            host="127.0.0.1", dashboard_address="127.0.0.1:0", silence_logs=50,
                            env=WORKER_ENV, config=copy.deepcopy(dask.config.config))


def scheduler_address(spec: SweepSpec) -> tuple[Optional[str], str]:
    env = os.environ.get("PYID_DASK_SCHEDULER")
    if env:
        return env, "PYID_DASK_SCHEDULER"
    if spec.scheduler:
        return spec.scheduler, f"{spec.source}: key 'scheduler'"
    return None, ""


def _connect(address: str, origin: str):
    """A Client of the scheduler at ``address``, or SweepError (exit 2) in one line: whatever
    the address leads to (nothing, a closed port, a server of another protocol that answers
    garbage or never answers, a scheme this environment cannot speak), within
    CONNECT_TIMEOUT_S plus a margin: the connection is made in a thread of its own, since a
    server that accepts but never answers Dask's handshake held distributed without a limit."""
    from dask.distributed import Client
    where = f"the Dask scheduler {address} (from {origin})"
    _check_reachable(address, where)
    try:
        return _bounded(lambda: Client(address, timeout=CONNECT_TIMEOUT_S), CONNECT_TIMEOUT_S + 5.0,
                        "the connection")
    except SchedulerLost:
        raise SweepError(f"sweep: {where} did not answer as a Dask scheduler within "
                         f"{CONNECT_TIMEOUT_S + 5.0:g} s (is it the scheduler's port, not its dashboard's?)") from None
    except Exception as exc:
        if _not_dask_protocol(exc):
            # distributed read a frame length, or a message, out of another protocol's bytes
            raise SweepError(f"sweep: the server at {address} (from {origin}) did not answer as a Dask "
                             "scheduler: its reply is not "
                             f"Dask's protocol ({type(exc).__name__}); is the address the "
                             "scheduler's port (tcp://host:8786 by default)?") from None
        timed_out = isinstance(exc, TimeoutError) or "timed out" in str(exc).lower()
        raise SweepError(f"sweep: cannot reach {where}"
                         + (f" within {CONNECT_TIMEOUT_S:g} s" if timed_out else "")
                         + f": {error_line(exc)}") from None


def _check_reachable(address: str, where: str) -> None:
    """SweepError (exit 2) naming the cause when a tcp:// or tls:// scheduler address cannot be
    reached at the socket level: nothing listens on the port (refused: at once, where Dask
    retried until its timeout and then said only "Timed out"), the host name is not known, or
    nothing answers within CONNECT_TIMEOUT_S (a host that is down, a firewall that drops the
    connection). Other schemes, and an address Dask's own parser refuses, go to Dask as they are."""
    import socket
    from distributed.comm.addressing import parse_address, parse_host_port
    try:
        scheme, loc = parse_address(address)
        host, port = parse_host_port(loc, 8786) if scheme in ("tcp", "tls") else (None, None)
    except (ValueError, TypeError):
        return
    if host is None:
        return
    try:
        socket.create_connection((host, port), timeout=CONNECT_TIMEOUT_S).close()
    except ConnectionRefusedError:
        raise SweepError(f"sweep: cannot reach {where}: nothing listens on {host} port {port} (connection "
                         "refused); is the scheduler running, and is this its port (8786 by default)?") from None
    except socket.gaierror as exc:
        raise SweepError(f"sweep: cannot reach {where}: the host name {host!r} is not known "
                         f"({exc.strerror or exc})") from None
    except (socket.timeout, TimeoutError):
        raise SweepError(f"sweep: cannot reach {where}: no answer from {host} port {port} within "
                         f"{CONNECT_TIMEOUT_S:g} s (is the host up? a firewall may drop the connection)") from None
    except OSError as exc:
        raise SweepError(f"sweep: cannot reach {where}: {exc.strerror or error_line(exc)}") from None


def _not_dask_protocol(exc: BaseException) -> bool:
    """``exc``, raised while connecting, comes from reading bytes that are not Dask's protocol
    (a server of another kind answered): a frame length read from them (MemoryError,
    ValueError "maximum allowed dimension" in distributed.protocol), a message that does not
    decode (msgpack, pickle) or is not the handshake's (an assertion in the client). Network
    errors (refused, timed out, closed) and configuration errors (tls:// without a context)
    are not."""
    import traceback
    if isinstance(exc, (OSError, TimeoutError)) or type(exc).__name__ in ("CommClosedError", "StreamClosedError"):
        return False
    if isinstance(exc, (MemoryError, OverflowError, AssertionError)):
        return True
    mod = type(exc).__module__ or ""
    if mod.startswith(("msgpack", "pickle", "_pickle")) or type(exc).__name__ == "UnpicklingError":
        return True
    frames = traceback.extract_tb(exc.__traceback__)
    return any("distributed/protocol/" in f.filename.replace(os.sep, "/") for f in frames)


def _client(spec: SweepSpec, workers: int | None = None):
    from dask.distributed import Client
    address, origin = scheduler_address(spec)
    if address:
        client = _connect(address, origin)
        try:                         # bounded: a frozen scheduler would hold the wait for good
            _bounded(lambda: client.wait_for_workers(1, timeout=WORKER_WAIT_S), WORKER_WAIT_S + 10.0,
                     "the wait for workers")
        except Exception as exc:
            # a scheduler killed or frozen during the wait was reported as "no worker joined"
            alive = not isinstance(exc, SchedulerLost) and _answers(client)
            try:
                _bounded(client.close, CLEANUP_TIMEOUT_S, "the client's close")
            except Exception:
                pass
            if not alive:
                raise SweepError(f"sweep: the connection to the Dask scheduler {address} (from {origin}) "
                                 f"was lost while waiting for its first worker: {error_line(exc)}") from None
            raise SweepError(f"sweep: no worker joined the scheduler {address} within "
                             f"{WORKER_WAIT_S:g} s") from None
        return client, None
    cluster = local_cluster(spec.workers if workers is None else workers)
    client = Client(cluster)
    client.register_plugin(LocalWorkerPlugin(), name="pyid-local-worker")
    return client, cluster


# -- the client --------------------------------------------------------------------------------
def fingerprint(spec: SweepSpec, scenario: dict, fmu_sha: str) -> str:
    """What determines the numbers of a sweep (not where or how fast it runs): a variant's JSON
    is reused by --resume only when this matches."""
    from . import __version__
    keep = spec.model_dump(mode="json", exclude={"workers", "scheduler", "output_dir", "source"})
    blob = json.dumps({"spec": keep, "scenario": scenario, "fmu": fmu_sha, "pyid": __version__},
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def _write_atomic(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _complete(out: Path, name, fp: str, records: bool) -> Optional[dict]:
    """The row of variants/<name>.json when it is complete for this sweep (else None)."""
    try:
        row = json_numbers(json.loads((out / "variants" / f"{name}.json").read_text()))
    except (OSError, ValueError):
        return None
    if not isinstance(row, dict) or row.get("sweep_fingerprint") != fp or row.get("status") not in ("ok", "failed"):
        return None
    if records and row.get("status") == "ok" and not (out / "variants" / f"{name}.npz").is_file():
        return None
    return row


#: the mark of a sweep's output folder (a folder without it that holds anything is refused)
SWEEP_MARKER = ".pyid-sweep"
# the names exactly as a sweep writes them (no leading zeros, ASCII digits; \Z, not $, which
# also matches before a final newline)
_VARIANT_FILE = re.compile(r"\A\.?(0|[1-9][0-9]*|nominal)\.(json|npz)(\.tmp)?\Z")


SWEEP_LOCK = ".lock"


def _sweep_files() -> set:
    from .sweep_report import REPORT_FILES
    return {"sweep.csv", "sweep_summary.csv", SWEEP_MARKER, SWEEP_LOCK, *REPORT_FILES}


def _older_sweep(var: Path) -> bool:
    """``var`` (a folder's variants/) holds a variant file an older pyid's sweep wrote."""
    for p in sorted(var.glob("*.json"))[:5]:
        try:
            if _VARIANT_FILE.match(p.name) and "sweep_fingerprint" in json.loads(p.read_text()):
                return True
        except (OSError, ValueError):
            continue
    return False


def lock_out(out: Path) -> int:
    """An exclusive flock on the sweep folder's .lock for the whole sweep (the fd; closing it
    releases): a second sweep into the same folder is refused naming the holder, before it
    removes anything. The kernel drops the flock of a process that dies."""
    from .results import _holder, claim
    path = out / SWEEP_LOCK
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise SweepError(f"sweep: cannot create the lock file {path}: {exc.strerror or exc}") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        holder = _holder(fd)
        os.close(fd)
        who = f"PID {holder[0]}" if holder else "another process"
        raise SweepError(f"sweep: the output folder {out} is in use by {who} (another sweep; lock file "
                         f"{path}); wait for it or give another folder") from None
    claim(fd)
    return fd


def check_out(out: Path) -> None:
    """SweepError unless ``out`` may be written by a sweep: missing, empty, marked as a sweep's
    folder (SWEEP_MARKER), or holding a sweep's table and only what a sweep writes (a folder of
    an older pyid).
    Checked before anything is removed or the cluster is asked for: a sweep never deletes or
    overwrites a file it did not write."""
    from .results import MARKER_NAME
    try:
        # inside a pyid run's results folder (its estimation_<i>/ or controller/): the run's
        # next rerun or export would remove the sweep's files
        for up in out.resolve().parents:
            if (up / MARKER_NAME).is_file():
                raise SweepError(f"sweep: the output folder {out} is inside the results folder {up} of a "
                                 "pyid run, which removes what it did not write there; give the sweep "
                                 "a folder of its own")
        if not out.exists():
            return
        if not out.is_dir():
            raise SweepError(f"sweep: the output folder {out} is a file")
        entries = sorted(p.name for p in out.iterdir())
        var = out / "variants"
        if var.is_symlink() or (var.exists() and not var.is_dir()):
            raise SweepError(f"sweep: {var} is a symbolic link or a file, not the sweep's folder of "
                             "variants; give another folder")
        inside = sorted(p.name for p in var.iterdir()) if var.is_dir() else []
        odd = [e for e in entries if e in _sweep_files() and ((out / e).is_symlink() or not (out / e).is_file())]
        odd += [f"variants/{e}" for e in inside if _VARIANT_FILE.match(e)
                and ((var / e).is_symlink() or not (var / e).is_file())]
        older = ("sweep.csv" in entries or "sweep_summary.csv" in entries) and var.is_dir() and _older_sweep(var)
    except OSError as exc:
        raise SweepError(f"sweep: cannot use the output folder {out}: {exc.strerror or exc}") from None
    if odd:
        raise SweepError(f"sweep: {out / odd[0]} is not a regular file (a folder or a symbolic link) where "
                         "the sweep writes one; give another folder")
    if MARKER_NAME in entries:
        raise SweepError(f"sweep: the output folder {out} holds the results of a pyid run; give "
                         "the sweep a folder of its own (--out or output_dir)")
    if SWEEP_MARKER in entries:
        return
    # a folder of an older pyid (no mark): a sweep's table, its variant files, only a sweep's files
    foreign = [e for e in entries if e not in ("variants", SWEEP_LOCK) and (not older or e not in _sweep_files())] + \
              [f"variants/{e}" for e in inside if not older or not _VARIANT_FILE.match(e)]
    if foreign:
        raise SweepError(f"sweep: the output folder {out} holds files a sweep did not write (e.g. "
                         f"'{foreign[0]}'); nothing was changed: give another folder (--out or "
                         "output_dir), or empty it")


def _clean(out: Path, keep=()) -> None:
    """Remove the files a previous sweep wrote into ``out`` (only those: a file the user put
    there, in ``variants/`` too, stays), except the variant files of the variants ``keep``."""
    keep = {str(n) for n in keep}
    var = out / "variants"
    if var.is_dir():
        for p in var.iterdir():
            m = _VARIANT_FILE.match(p.name)
            if p.is_file() and m and not (m.group(1) in keep and not p.name.startswith(".")):
                p.unlink()
    for f in _sweep_files() - {SWEEP_MARKER, SWEEP_LOCK}:
        (out / f).unlink(missing_ok=True)


def default_out(spec: SweepSpec) -> Path:
    """``output_dir`` (relative to the sweep file), else results/<name> in the working directory."""
    return spec.path(spec.output_dir) if spec.output_dir else Path("results") / spec.name


def variant_jobs(spec: SweepSpec):
    """(scenario data, FMU path, FMU bytes, its sha256, jobs) of a sweep: jobs maps each variant
    (0 ... variants-1, and "nominal" when records are kept) to (start values, noise seed)."""
    base_sc = load_scenario(spec.path(spec.scenario).resolve())
    scenario = base_sc.model_dump(mode="json")
    fmu_path = base_sc.fmu_path
    try:
        fmu_bytes = fmu_path.read_bytes()
    except OSError as exc:
        raise PlantError(f"{fmu_path}: cannot read the FMU: {exc.strerror or exc}") from None
    fmu_sha = hashlib.sha256(fmu_bytes).hexdigest()
    md = read_fmu(fmu_path)
    base = _base_values(base_sc, sweep_parameters(spec), spec.source, perturbed=spec.perturb, md=md)
    arrays = base.pop(ARRAYS)
    _check_overrides(spec, base_sc, md)
    jobs = {i: (variant_values(spec, base, i), base_sc.noise.seed + i) for i in range(spec.variants)}
    if spec.records:
        jobs["nominal"] = ({}, base_sc.noise.seed)       # the unperturbed plant, for the envelope
    if arrays:                         # the base arrays of swept elements, for run_variant
        scenario[ARRAYS] = arrays
    return scenario, fmu_path, fmu_bytes, fmu_sha, jobs


def run_sweep(spec: SweepSpec, out_dir: Path | None = None, workers: int | None = None,
              progress: bool | None = None, client=None, resume: bool = False) -> pd.DataFrame:
    """Run every variant on Dask; write each result when it finishes; return the table (one row
    per variant, sorted). Raises SweepError before submitting anything when the cluster cannot
    be reached or its environment differs, SweepInterrupted on Ctrl-C (after writing)."""
    held: list = []                   # the output folder's lock (its fd), once taken
    try:
        return _run_sweep(spec, out_dir, workers, progress, client, resume, held)
    finally:
        for fd in held:
            os.close(fd)


def _run_sweep(spec, out_dir, workers, progress, client, resume, held: list) -> pd.DataFrame:
    """run_sweep; the lock taken before the folder is changed goes into ``held``."""
    from .sweep_report import scatter_draft, write_report
    out = Path(out_dir) if out_dir else default_out(spec)
    if client is None:
        address, origin = scheduler_address(spec)
        if not address:
            if workers is None:
                check_workers(spec.workers, f"{spec.source}: key 'workers'")
            else:
                check_workers(workers, "--workers")
        elif workers is not None:
            warnings.warn(f"sweep: workers={workers} is ignored; the sweep runs on the workers of "
                          f"the scheduler {address} (from {origin})", stacklevel=2)
    scenario, fmu_path, fmu_bytes, fmu_sha, jobs = variant_jobs(spec)
    fp = fingerprint(spec, scenario, fmu_sha)

    check_out(out)
    rows: dict = {}
    if resume:                        # read only: nothing is removed before the cluster is checked
        for name in jobs:
            row = _complete(out, name, fp, spec.records)
            if row is not None:
                rows[name] = row
    todo = [n for n in jobs if n not in rows]

    def prepare_out():
        """The previous sweep's files go only once this one can start."""
        try:
            (out / "variants").mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise SweepError(f"sweep: cannot create the output folder {out}: {exc.strerror or exc}") from None
        held.append(lock_out(out))     # before anything is removed: one sweep at a time
        check_out(out)                 # again, under the lock: what another one left meanwhile
        try:
            (out / SWEEP_MARKER).touch()
        except OSError as exc:
            raise SweepError(f"sweep: cannot write into the output folder {out}: {exc.strerror or exc}") from None
        # --resume keeps the variants complete for this sweep and nothing else: files of
        # another sweep (another fingerprint, or more variants) would be mixed with this one's
        _clean(out, keep=rows if resume else ())
        names = sweep_parameters(spec)
        for name in sorted((n for n in rows if n != "nominal"), key=int):
            _append_csv(out / "sweep.csv", rows[name], names)

    draft: list = []                  # scatter.png's figure, drawn while the last variants run

    def on_tail():
        try:
            draft.append(scatter_draft(spec, _table(rows, sweep_parameters(spec))))
        except Exception:             # the report draws the figure anew, and says what failed
            pass

    own = client is None
    cluster = None
    interrupted = None                # the signal that stopped the collection (SIGINT, SIGTERM)
    lost = None                       # the error with which the scheduler was lost
    if not todo:
        prepare_out()
    else:
        if own:
            client, cluster = _client(spec, workers)
        try:
            checked = set(check_environment(client))          # before any variant is submitted
            prepare_out()
            try:
                interrupted = _collect(client, spec, scenario, fmu_bytes, fmu_sha, fmu_path.name, jobs,
                                       todo, rows, out, fp, checked, progress, on_tail)
            except SchedulerLost as exc:
                lost = str(exc)
                interrupted = "the loss of the scheduler"
        finally:
            with interrupt.deferred(raise_after=False):     # a signal now: the cluster is
                if own:                                      # still closed
                    try:                # bounded: a frozen scheduler would hold the stop for good
                        _bounded(client.close, CLEANUP_TIMEOUT_S, "the client's close")
                    except Exception:
                        pass
                    if cluster is not None:
                        cluster.close()
    with interrupt.deferred(raise_after=False):             # and what finished is written
        table = _table(rows, sweep_parameters(spec))
        if len(table):
            table.to_csv(out / "sweep_summary.csv", index=False, float_format=_float_text)
        write_report(out, spec, table, rows.get("nominal"), interrupted=interrupted or False,
                     draft=draft[0] if draft else None)
    if interrupt.pending() and not interrupted:
        warnings.warn(f"sweep {spec.name}: {interrupt.pending()} came while the results were "
                      f"written; every variant had finished, and all are in {out}/", stacklevel=2)
    if lost is not None:
        n_done = len([n for n in rows if n != "nominal"])
        raise SweepError(f"sweep {spec.name}: the connection to the Dask scheduler was lost ({lost}); "
                         f"{n_done} of {spec.variants} variants had finished and are written to {out}/; "
                         "run again with --resume to run the others")
    if interrupted:
        exc = SweepInterrupted(f"sweep {spec.name}: interrupted ({interrupted}); {len(table)} of "
                               f"{spec.variants} variants finished and written to {out}/")
        exc.exit_code = _interrupt_code(interrupted)
        raise exc
    return table


def _append_csv(csv_path: Path, row: dict, names=()) -> None:
    """One row of sweep.csv (the header first when the file is new), as pandas' to_csv of the
    one-row table writes it (tests/test_sweep.py compares them byte for byte), without building
    a DataFrame per row: 1 ms of the client's CPU per variant, which a sweep on as many workers
    as cores takes from the workers."""
    cols = _columns(row, names)
    new = not csv_path.exists()
    with open(csv_path, "a", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        if new:
            w.writerow(cols)
        w.writerow([_csv_cell(row.get(c)) for c in cols])


def _float_text(x: float) -> str:
    """A float of sweep_summary.csv: 10 significant digits, and always readable as a float
    ("1218.0", not "1218", which read_csv takes for an integer column)."""
    t = f"{x:.10g}"
    return t if any(c in t for c in ".eni") else t + ".0"


def _csv_cell(v) -> str:
    """A value as pandas' to_csv writes it: missing and NaN empty, floats by repr."""
    if v is None:
        return ""
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, (float, np.floating)):
        return "" if v != v else repr(float(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return str(v)


def _table(rows: dict, names=()) -> pd.DataFrame:
    vs = [rows[n] for n in sorted((n for n in rows if n != "nominal"), key=int)]
    table = pd.DataFrame(vs)
    if not len(table):
        return table
    names = set(names) | {k[len("param_"):] for v in vs for k in v if k.startswith("param_")}
    return table.reindex(columns=_columns(vs[0], names)).reset_index(drop=True)


def _collect(client, spec, scenario, fmu_bytes, fmu_sha, fmu_name, jobs, todo, rows, out, fp,
             checked: set, progress, on_tail=None) -> str | None:
    """Submit ``todo``, write each result as it arrives, resubmit once a variant whose worker
    died; check workers that join late; call ``on_tail()`` once, when no variant waits and
    fewer run than this machine has CPUs (one is free for the client's work) and one has
    finished. Returns the signal's name (SIGINT, SIGTERM) when interrupted, else None."""
    from dask.distributed import wait
    run_id = uuid.uuid4().hex[:12]      # fresh task keys: never reuse another sweep's results
    plugin = f"pyid-fmu-{fmu_sha[:16]}"
    client.register_plugin(FmuPlugin(fmu_bytes, fmu_sha, fmu_name), name=plugin)
    names = sweep_parameters(spec)        # the parameter columns of every sweep.csv row
    attempts = {n: 0 for n in todo}       # submissions
    deaths = {n: 0 for n in todo}         # failed submissions (worker died, task lost)

    def submit(name):
        attempts[name] += 1
        sv, seed = jobs[name]
        return client.submit(run_variant, scenario, fmu_sha, fmu_name, name, sv, seed,
                             spec.records, spec.record_points,
                             key=f"{spec.name}-variant-{name}-{run_id}-{attempts[name]}", pure=False)

    # At most as many variants in the cluster as it has worker threads (counted again as workers
    # come and go: at once after a lost task, else every INFO_INTERVAL_S): a worker that dies
    # takes only the variant it runs with it, never queued ones, whatever the scheduler's
    # queuing settings; a late worker's threads open more slots.
    queue = list(todo)
    pending: dict = {}

    def fill(info):
        slots = max(1, sum(int(w.get("nthreads", 1)) for w in info["workers"].values()))
        while queue and len(pending) < slots:
            n = queue.pop(0)
            pending[submit(n)] = n

    info, info_t, lost = _scheduler_info(client), time.monotonic(), False
    fill(info)
    n_total = len([n for n in jobs if n != "nominal"])
    bar = None
    if progress is None:
        progress = is_terminal(sys.stderr)
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=n_total, initial=len([n for n in rows if n != "nominal"]),
                   desc=f"sweep {spec.name}", unit="variant")
    failed = sum(1 for n, r in rows.items() if n != "nominal" and r.get("status") != "ok")
    last_check = 0.0
    cpus = local_cpus()
    try:
        while pending or queue:
            try:
                done, _ = wait(list(pending), timeout=1.0, return_when="FIRST_COMPLETED")
            except TimeoutError:                          # nothing finished within the second
                done = ()
            finished = [(fut, pending.pop(fut)) for fut in done]
            fill(info)            # the freed slots get their next variants before any writing
            for fut, name in finished:
                row, record = None, None
                if fut.status == "finished":
                    res = fut.result()
                    row, record = res["row"], res["record"]
                else:
                    # run_variant never raises: an error here is the infrastructure's (the
                    # worker died: KilledWorker; the task could not be deserialised or was lost)
                    if fut.status == "cancelled":
                        from distributed.client import FutureCancelledError
                        exc = FutureCancelledError(fut.key, "lost by the cluster")
                    else:
                        exc = fut.exception()
                    deaths[name] += 1
                    lost = True
                    if deaths[name] < 2:             # once more, on another (or a fresh) worker
                        queue.insert(0, name)
                        continue
                    sv, seed = jobs[name]
                    row = {"variant": name, "status": "failed", "stable": False, "settled": False,
                           "noise_seed": seed, "error": error_line(exc),
                           "failed_in": "the cluster (its worker died or its task was lost, twice)",
                           "traceback": "".join(traceback.format_exception(type(exc), exc, exc.__traceback__)),
                           **{f"param_{k}": v for k, v in sv.items()}}
                row["attempts"] = attempts[name]
                row["sweep_fingerprint"] = fp
                if record is not None:
                    _write_atomic(out / "variants" / f"{name}.npz", record)
                _write_atomic(out / "variants" / f"{name}.json",
                              (json_text(row, indent=1, default=float) + "\n").encode())
                rows[name] = row
                if name != "nominal":
                    _append_csv(out / "sweep.csv", row, names)
                    failed += row["status"] != "ok"
                    if bar is not None:
                        bar.set_postfix(failed=failed, refresh=False)
                        bar.update(1)
            # the workers (their slots) again after a lost task at once, else at most every
            # INFO_INTERVAL_S: the call is a round trip to the scheduler, 1.5 ms of the client's
            # CPU per variant when made after every result
            if lost or time.monotonic() - info_t >= INFO_INTERVAL_S:
                info, info_t, lost = _scheduler_info(client), time.monotonic(), False
            if time.monotonic() - last_check > 2.0:       # workers that joined since
                last_check = time.monotonic()
                new = set(info["workers"]) - checked
                if new:
                    _check_late(client, sorted(new), checked)
            fill(info)
            if (on_tail is not None and not queue and 0 < len(pending) < cpus
                    and any(n != "nominal" for n in rows)):
                on_tail()
                on_tail = None
    except (KeyboardInterrupt, interrupt.Interrupted) as exc:
        with interrupt.deferred(raise_after=False):   # a second signal: the cancelling goes on
            try:
                _bounded(lambda: client.cancel(list(pending)), CLEANUP_TIMEOUT_S, "the cancelling")
            except Exception:   # a frozen or lost scheduler: its variants go with it
                pass
        return _interrupt_name(exc)
    except Exception as exc:
        if _connection_lost(client, exc):
            raise SchedulerLost(error_line(exc)) from exc
        raise
    finally:
        with interrupt.deferred(raise_after=False):   # and the clean-up, after the last variant
            if bar is not None:
                bar.close()
            try:                    # bounded: a frozen scheduler would hold the stop for good
                _bounded(lambda: client.unregister_worker_plugin(plugin), CLEANUP_TIMEOUT_S,
                         "the plugin's removal")
            except Exception:       # the cluster is gone or interrupted: nothing left to clean
                pass
    return None


class SchedulerLost(Exception):
    """The client lost its scheduler during the collection (run_sweep writes what finished and
    raises SweepError, exit 2)."""


def _answers(client, timeout: float = 5.0) -> bool:
    """The client is connected and its scheduler answers a request within ``timeout`` s."""
    if getattr(client, "status", "running") not in ("running", "newly-created"):
        return False
    try:
        _bounded(client.scheduler_info, timeout, "a request")
        return True
    except Exception:
        return False


def _connection_lost(client, exc: BaseException) -> bool:
    """``exc`` (raised while collecting) means the scheduler is gone, not a bug of the sweep."""
    if type(exc).__name__ in ("FuturesCancelledError", "CommClosedError", "StreamClosedError",
                              "CancelledError") or isinstance(exc, (OSError, TimeoutError)):
        return True
    return getattr(client, "status", "running") not in ("running", "newly-created")


def _bounded(fn, timeout: float, what: str):
    """``fn()`` in a thread of its own, waited for at most ``timeout`` s: a scheduler process
    that is frozen (stopped, swapping) keeps its connections open, and distributed waits for
    its answer without a limit. SchedulerLost when it does not answer in time."""
    box: dict = {}

    def call():
        try:
            box["value"] = fn()
        except BaseException as exc:
            box["error"] = exc
    t = threading.Thread(target=call, name="pyid-sweep-call", daemon=True)
    t.start()
    t.join(timeout)
    if t.is_alive():
        raise SchedulerLost(f"the scheduler did not answer {what} within {timeout:g} s")
    if "error" in box:
        raise box["error"]
    return box.get("value")


def _scheduler_info(client) -> dict:
    """All workers (distributed >= 2025 returns only some unless asked for all); SchedulerLost
    when the scheduler does not answer within SCHEDULER_TIMEOUT_S."""
    def info():
        try:
            return client.scheduler_info(n_workers=-1)
        except TypeError:            # older distributed: no n_workers, always all
            return client.scheduler_info()
    return _bounded(info, SCHEDULER_TIMEOUT_S, "a request for its workers")


def _check_late(client, new: list, checked: set) -> None:
    """A worker that joined during the sweep gets work only when its environment matches."""
    try:
        check_environment(client, workers=new)
        checked.update(new)
    except SweepError as exc:
        print(f"warning: {exc}; retiring those workers", file=sys.stderr)
        try:                  # bounded: a hung worker may not answer its retirement either
            _bounded(lambda: client.retire_workers(workers=new, close_workers=True),
                     CLEANUP_TIMEOUT_S, "the retirement of workers")
        except Exception:
            pass
        checked.update(new)
    except Exception:          # the worker left again before it answered: check it next time
        pass


def sweep_parameters(spec: SweepSpec) -> list:
    """Every FMU parameter a variant of the sweep can set: the perturbed ones and those an
    override names (a column param_<name> of sweep.csv and sweep_summary.csv each)."""
    return sorted(set(spec.perturb) | {k for o in spec.overrides.values() for k in o})


def _columns(row: dict, names=()) -> list:
    """The columns of a row: the first ones, param_<name> of the row's own parameters and of
    ``names`` (the sweep's, :func:`sweep_parameters`: every row of a file has the same columns,
    empty where a variant does not set that parameter), the rest, wall_s."""
    params = sorted({k for k in row if k.startswith("param_")} | {f"param_{n}" for n in names})
    return COLUMNS_FIRST[:1] + params + COLUMNS_FIRST[1:] + ["wall_s"]


def exit_code(table: pd.DataFrame, nominal: Optional[dict] = None) -> int:
    """0 when every variant (and the nominal run) has status ok; 2 when every variant failed
    before its first record (:func:`all_failed_before_records`: the sweep's input is bad, not its
    variants); else 1 (see module docstring)."""
    if all_failed_before_records(table):
        return EXIT_INPUT
    if not len(table) or (table["status"] != "ok").any():
        return EXIT_FAILED
    if nominal is not None and nominal.get("status") != "ok":
        return EXIT_FAILED
    return EXIT_OK


def all_failed_before_records(table: pd.DataFrame) -> bool:
    """Every variant failed before its first record: in the run's preflight (the scenario
    against the FMU, the operating point, the nominal model, the first design) or in setting the
    variant up. Then no variant ran and the cause is the sweep's own input (a design no variant
    meets, a set point out of reach), which is exit code 2, not a sweep of failed variants."""
    if not len(table) or "failed_in" not in table:
        return False
    where = table["failed_in"].fillna("").astype(str)
    return bool(((table["status"] != "ok") & where.str.endswith(interrupt.BEFORE_RECORDS)).all())


def bench_spec(variants: int = 20) -> SweepSpec:
    """The sweep of ``make bench``: the paper scenario with k and alpha perturbed by 10 %, no
    records. 20 variants: the size of the smallest sweep of the repository
    (scenarios/paper_seeds.yaml); the fixed cost of a sweep (its report) weighs more on a
    smaller one."""
    root = Path(__file__).resolve().parents[1]
    return SweepSpec(name="bench", scenario=str(root / "scenarios" / "paper.yaml"), variants=variants,
                     seed=3, perturb={"k": 0.1, "alpha": 0.1}, records=False,
                     source=str(root / "scenarios" / "x.yaml"))


def speedup_blocks(timed, blocks: int, probe=None, spread: float = 0.25) -> dict:
    """Speed-up of 2 workers over 1 from ``timed(n)`` (wall time with n workers), in blocks of
    four runs ordered 1 2 2 1 (then 2 1 1 2, alternately): each block's speed-up is
    sum(1-worker times) / sum(2-worker times), so that a machine whose speed drifts linearly
    within a block gives the same figure as a steady one.

    ``probe()``, when given, is the machine's speed at that moment (a fixed workload's time),
    taken before each run of a block and after its last. A block over which it changed by more
    than ``spread`` (max / min - 1) is unsteady: the machine changed speed under it, which no
    ordering cancels (a VM was seen switching between two speeds a factor 2 apart every few
    seconds). Its ratio stays in block_ratios but not in the median, and another block is run
    in its place, at most ``blocks`` more. When fewer than ``blocks`` blocks are steady, the
    median is over all of them and "steady" is False. A change of speed that comes and goes
    within one run is not seen."""
    ratios, t1s, t2s, probes, steady = [], [], [], [], []
    b = 0
    while b < blocks or (probe is not None and sum(steady) < blocks and b < 2 * blocks):
        t, p = {1: [], 2: []}, []
        for n in ((1, 2, 2, 1) if b % 2 == 0 else (2, 1, 1, 2)):
            if probe is not None:
                p.append(probe())
            t[n].append(timed(n))
        if probe is not None:
            p.append(probe())
        t1s += t[1]; t2s += t[2]
        ratios.append(sum(t[1]) / sum(t[2]))
        probes.append(p)
        steady.append(not p or max(p) / min(p) - 1 <= spread)
        b += 1
    ok = sum(steady) >= blocks
    counted = [r for r, s in zip(ratios, steady) if s] if ok else ratios
    out = {"median": float(np.median(counted)), "min": min(counted), "max": max(counted),
           "repeats": len(counted), "block_ratios": ratios, "t_1_worker_s": t1s, "t_2_workers_s": t2s}
    if probe is not None:
        out.update(steady=ok, block_steady=steady, probe_ms=probes, spread=spread)
    return out


def bench_speedup(variants: int = 20, blocks: int = 5, probe=None) -> dict:
    """Wall time of one sweep (:func:`bench_spec`) on 1 and on 2 workers (clusters started and
    warmed beforehand, the client's report imports done once before: both timings then pay the
    same), in the blocks of :func:`speedup_blocks`."""
    from dask.distributed import Client
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401  (the sweep report's, imported by the first sweep)
    spec = bench_spec(variants)

    def timed(n: int) -> float:
        with local_cluster(n) as cluster, Client(cluster) as client, \
                tempfile.TemporaryDirectory() as tmp:
            client.run(lambda: __import__("pyid.experiment"))          # warm the imports
            t0 = time.perf_counter()
            run_sweep(spec, Path(tmp), progress=False, client=client)
            return time.perf_counter() - t0
    return {**speedup_blocks(timed, blocks, probe), "variants": variants}


def main(argv=None) -> int:
    import argparse
    ap = argparse.ArgumentParser(prog="pyid sweep",
                                 epilog="exit codes: 0 all variants ok, 1 variants failed, "
                                        "2 bad input or environment (or every variant failed its preflight), "
                                        "130 / 143 interrupted by SIGINT / SIGTERM")
    ap.add_argument("sweep")
    ap.add_argument("--workers", type=int, help=f"local worker processes (1..{max_local_workers()})")
    ap.add_argument("--out")
    ap.add_argument("--resume", action="store_true",
                    help="keep the variants whose JSON is complete for this sweep; run the others")
    ap.add_argument("--progress", dest="progress", action="store_true", default=None,
                    help="progress bar (default: when stderr is a terminal)")
    ap.add_argument("--no-progress", dest="progress", action="store_false")
    args = ap.parse_args(argv)
    fmt, warnings.formatwarning = warnings.formatwarning, lambda msg, *a, **k: f"warning: {msg}\n"
    try:
        with interrupt.handle_signals():     # SIGINT and SIGTERM: the same recorded stop
            return _main(args)
    finally:
        warnings.formatwarning = fmt


def _require_dask() -> None:
    """SweepError (exit 2) unless dask.distributed can be imported: it is the extra pyid[dask]."""
    try:
        import dask.distributed  # noqa: F401
    except ImportError as exc:
        raise SweepError(f"sweeps need dask.distributed, which is not installed here ({exc}); "
                         "install the extra: pip install 'pyid[dask]'") from None


def _main(args) -> int:
    import logging
    # Dask logs a lost connection or a dying worker at ERROR level, with tracebacks; the sweep
    # reports each in its own line (and in report.md), so the command shows only those
    for name in ["distributed", *(n for n in logging.root.manager.loggerDict if n.startswith("distributed."))]:
        logging.getLogger(name).setLevel(logging.CRITICAL)
    try:
        _require_dask()
        spec = load_sweep(args.sweep)
        out = Path(args.out).expanduser() if args.out else default_out(spec)
        table = run_sweep(spec, out, args.workers, progress=args.progress, resume=args.resume)
    except PyidError as exc:
        for line in str(exc).splitlines() or [type(exc).__name__]:   # several problems: one line each
            if line.strip():
                print(f"error: {line}", file=sys.stderr)
        return exc.exit_code
    except (KeyboardInterrupt, interrupt.Interrupted) as exc:   # before the collection loop
        print(f"error: sweep interrupted ({_interrupt_name(exc)})", file=sys.stderr)
        return _interrupt_code(_interrupt_name(exc))
    nominal = _read_nominal(out)
    st = table["stable"].astype(bool)
    n_failed = int((table["status"] != "ok").sum())
    print(f"sweep {spec.name}: {int(st.sum())}/{len(table)} stabilised, {n_failed} failed; "
          f"results in {out}/")
    code = exit_code(table, nominal if spec.records else None)
    if code == EXIT_INPUT:
        first = table.sort_values("variant", key=lambda c: c.astype(str)).iloc[0]
        print(f"error: every variant failed before its first record (first: variant {first['variant']}, "
              f"{first['failed_in']}: {first['error']}) (see {out}/report.md)", file=sys.stderr)
    elif code:
        what = f"{n_failed} of {len(table)} variants failed" if n_failed else "the nominal run failed"
        print(f"error: {what} (see {out}/report.md)", file=sys.stderr)
    return code


def _read_nominal(out: Path) -> Optional[dict]:
    try:
        return json_numbers(json.loads((out / "variants" / "nominal.json").read_text()))
    except (OSError, ValueError):
        return None


if __name__ == "__main__":
    sys.exit(main())
