"""Benchmarks: ``make bench`` -> results/bench/bench.json and BENCH.md.

Every figure is the median of several repeats with its spread (min, max); every ratio is taken
between figures measured in this same process and run. Goals are listed in BENCH.md, never
asserted in tests.
"""
from __future__ import annotations

import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# one BLAS thread, as a run of the command line (pyid.__main__) and the sweep's workers
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FMU = ROOT / "fmus" / "CSTR.fmu"
PAPER = ROOT / "scenarios" / "paper.yaml"
N_STEPS = 3000

# the goals of issue 16 (``make bench``; never asserted in tests)
GOALS = {"scenario_process_s": ("<=", 1.5), "variant_s": ("<=", 0.4),
         "closed_loop_ratio": ("<=", 1.5), "closed_loop_vs_simulate_fmu": ("<=", 0.8),
         "identification_ms_per_iteration": ("<=", 2.0), "sweep_speedup_2_workers": (">=", 1.9),
         "variant_cost_doubling_ratio": ("<=", 2.2)}
DESCRIPTION = {
    "scenario_process_s": "`python -m pyid run scenarios/paper.yaml` as a subprocess, figures included, "
                          "the package's bytecode compiled (machine.writes_bytecode: whether this "
                          "Python would have written it itself) [s]",
    "variant_s": "one variant of scenarios/robustness.yaml in a warm worker (no figures) [s]",
    "closed_loop_ratio": "closed-loop step (batched identifier, writer process) / bare fmpy step, same FMU, same repeat",
    "closed_loop_per_step_ratio": "closed-loop step in per-step mode (identifier block=1, recorder inline) / bare step",
    "closed_loop_vs_simulate_fmu": "closed-loop step (batched) / fmpy.simulate_fmu step (open loop)",
    "bare_step_us": "fmpy FMU2Slave loop: setReal + doStep + getReal [us/step]",
    "simulate_fmu_step_us": "fmpy.simulate_fmu, open loop, same input [us/step]",
    "closed_loop_step_us": "co-simulation step: FMU, noise, controller, identifier (batched), recorder (writer process) [us/step]",
    "closed_loop_per_step_us": "the same in per-step mode: identifier block=1, recorder writer='inline' [us/step]",
    "identification_ms_per_iteration": "pyid.yk.identify on a 3000-sample record [ms/iteration]",
    "baselines_ms_per_record": "ARX, output error, N4SID on a 3000-sample record [ms/record]",
    "sweep_speedup_2_workers": "sweep wall time, 1 worker / 2 workers (20 variants, the size of scenarios/paper_seeds.yaml; "
                               "per block of runs 1 2 2 1: sum / sum)",
    "sweep_speedup_ceiling": "the same 20 variants without Dask: 1 / 2 plain worker processes, nothing written "
                             "(what this machine allows)",
    "sweep_dask_efficiency": "sweep_speedup_2_workers / sweep_speedup_ceiling (min: lowest over highest)",
    "variant_cost_doubling_ratio": "cost of one variant at 6000 steps / at 3000 steps (linear: <= 2, affine with a fixed part: less)",
    "redesign_screen_ratio": "the redesign searches of one variant of scenarios/robustness.yaml, screened grid / every candidate on the exact path (the same choices, checked)",
}


def _stats(samples):
    return {"median": statistics.median(samples), "min": min(samples), "max": max(samples),
            "repeats": len(samples)}


def _inputs(n=N_STEPS):
    t = np.arange(n)
    return (1.5029e-6 - 0.8e-6 * (t >= 100) + 0.3e-6 * np.sin(t / 50.0)).tolist()


def _bare_once(qs) -> float:
    """One bare fmpy loop on a fresh instance (freed afterwards: a second live instance of the
    same FMU slows the other one down), per step [us]."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(str(FMU))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = extract(str(FMU))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier)
    try:
        fmu.instantiate()
        fmu.setupExperiment(tolerance=1e-8, startTime=0.0)
        fmu.enterInitializationMode(); fmu.exitInitializationMode()
        t0 = time.perf_counter()
        t = 0.0
        for q in qs:
            fmu.setReal([vr["q_CH_cmd"]], [q])
            fmu.doStep(t, 1.0)
            fmu.getReal([vr["T"]])
            t += 1.0
        dt = (time.perf_counter() - t0) / len(qs) * 1e6
        fmu.terminate(); fmu.freeInstance()
    finally:
        import shutil
        shutil.rmtree(d, ignore_errors=True)
    return dt


def _closed_loop_once(rep: int, batched: bool, tmp: Path) -> float:
    """The full co-simulation step of the experiment: FMU, noise, controller, online identifier,
    streaming recorder; batched (identifier blocks, writer process) or per step [us]."""
    from .controller import discretise
    from .cosim import ControllerBlock, NoiseBlock, PlantBlock, Recorder, ReferenceBlock, run
    from .design import lq_design
    from .identifier import OnlineIdentifier
    from .plant import FMUPlant, Signal
    from .yk import Model
    model = Model.of([1, 0.0032], [-0.0117])
    ctrl = lq_design(model.a, model.b, 1.0, 1e6, -0.003)
    with FMUPlant(FMU, [Signal("q_CH_cmd", 1e-6)], ["T", Signal("q_CH", 1e-6)], tolerance=1e-8) as plant:
        blocks = [ReferenceBlock([(0.0, 303.15), (100.0, 306.15)], 303.15),
                  PlantBlock(plant, 1.0, "u", ["y", "q_CH"]),
                  NoiseBlock(0.02, rep, N_STEPS, 303.15),
                  ControllerBlock(discretise(ctrl, 1.0, -1.503, 0.827), 1.503),
                  OnlineIdentifier(1.0, ctrl, model, **({} if batched else {"block": 1})),
                  Recorder(["r", "y", "y_dev", "y_meas", "u", "u_dev", "q_CH"],
                           tmp / f"rec{rep}{batched}.csv", writer="process" if batched else "inline")]
        t0 = time.perf_counter()
        run(blocks, N_STEPS, 1.0, progress=False)          # close() included: the file complete
        return (time.perf_counter() - t0) / N_STEPS * 1e6


def closed_loop(repeats=7) -> dict:
    """Bare fmpy step, closed-loop step batched and per step, interleaved in every repeat (each
    ratio is taken within one repeat, then the median over the repeats)."""
    qs = _inputs()
    bare, cl, ps = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        _closed_loop_once(99, True, Path(tmp))             # starts the writer process
        for rep in range(repeats):
            bare.append(_bare_once(qs))
            cl.append(_closed_loop_once(rep, True, Path(tmp)))
            ps.append(_closed_loop_once(rep, False, Path(tmp)))
    r = [c / b for c, b in zip(cl, bare)]
    rp = [c / b for c, b in zip(ps, bare)]
    return {"bare_step_us": _stats(bare), "closed_loop_step_us": _stats(cl),
            "closed_loop_per_step_us": _stats(ps), "closed_loop_ratio": _stats(r),
            "closed_loop_per_step_ratio": _stats(rp)}


def simulate_fmu_step_us(repeats=3):
    """fmpy.simulate_fmu, open loop, the same input sequence, per step."""
    from fmpy import simulate_fmu
    qs = _inputs()
    sig = np.array([(float(i), q) for i, q in enumerate(qs)], dtype=[("time", float), ("q_CH_cmd", float)])
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate_fmu(str(FMU), fmi_type="CoSimulation", stop_time=float(len(qs)), step_size=1.0,
                     output_interval=1.0, input=sig, output=["T"], relative_tolerance=1e-8)
        out.append((time.perf_counter() - t0) / len(qs) * 1e6)
    return _stats(out)


def _linear_record():
    """A 3000-sample noisy closed-loop record of a linear first-order plant, with the nominal
    model and the in-loop controller it was taken with (identification benchmarks)."""
    from .controller import discretise
    from .design import lq_design
    from .model_loop import simulate_loop
    from .yk import Model
    true = Model.of([1, 1 / 300], [-2 / 300])
    nom = Model.of([1, 1 / 450], [-1.2 / 450])
    ctrl = lq_design(nom.a, nom.b, 1.0, 200.0, -0.01)
    r = np.where(np.arange(N_STEPS) >= 100, 3.0, 0.0)
    rec = simulate_loop(true.a, true.b, discretise(ctrl, 1.0), r, 1.0,
                        np.random.default_rng(0).normal(0, 0.02, N_STEPS))
    return nom, ctrl, rec


def identification_ms_per_iteration(repeats=5):
    from .yk import identify
    nom, ctrl, rec = _linear_record()
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = identify(rec.u, rec.y_meas, 1.0, ctrl, nom, iterations=10)
        out.append((time.perf_counter() - t0) / len(res.iterations) * 1e3)
    return _stats(out)


def baselines_ms_per_record(repeats=5):
    """The baselines of the comparison table (pyid.baselines: ARX, output error, N4SID orders 1
    and selected) on one 3000-sample closed-loop record, per record."""
    from .baselines import identify_baselines
    _, _, rec = _linear_record()
    identify_baselines(rec.u, rec.y_meas, 1.0)          # imports (nfoursid, pandas) outside the timing
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        identify_baselines(rec.u, rec.y_meas, 1.0)
        out.append((time.perf_counter() - t0) * 1e3)
    return _stats(out)


def scenario_process_s(repeats=3) -> dict:
    """The whole ``python -m pyid run scenarios/paper.yaml`` process, figures included [s].

    The package's bytecode is compiled first (:func:`compile_package`): the state of any
    Python that writes bytecode after its first run, and of an installed copy (pip compiles
    it). Without it a machine with PYTHONDONTWRITEBYTECODE set compiles every module of the
    package from source in every process (about 0.1 s here)."""
    compile_package()
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(repeats):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "pyid", "run", str(PAPER), "--quiet", "--out",
                            str(Path(tmp) / f"run{rep}")], check=True, cwd=ROOT,
                           stdout=subprocess.DEVNULL)
            out.append(time.perf_counter() - t0)
    return _stats(out)


def compile_package() -> bool:
    """Compile the bytecode of the package's modules (as Python does on import when it may
    write bytecode), checked against the source's hash, not its time and size (a source edited
    in the same second as the compile, to the same size, would run its old bytecode); False
    when it cannot be written (a read-only install: the processes then compile in memory)."""
    import compileall
    import py_compile
    return bool(compileall.compile_dir(
        str(Path(__file__).resolve().parent), quiet=2, maxlevels=0, force=True,
        invalidation_mode=py_compile.PycInvalidationMode.CHECKED_HASH))


def _variant_setup(horizon: float | None = None):
    """(run one variant i) for scenarios/robustness.yaml, as a sweep worker runs it (FMU in the
    worker's cache, scenario data, no figures, no record shipped); ``horizon`` overrides the
    record length [s]."""
    import hashlib
    from .scenario import load_scenario
    from .sweep import _base_values, _cached_fmu, load_sweep, run_variant, variant_values
    spec = load_sweep(ROOT / "scenarios" / "robustness.yaml")
    sc = load_scenario(spec.path(spec.scenario).resolve())
    data = sc.model_dump(mode="json")
    if horizon is not None:
        data["horizon"] = float(horizon)
    blob = sc.fmu_path.read_bytes()
    sha = hashlib.sha256(blob).hexdigest()
    _cached_fmu(blob, sha, sc.fmu_path.name)
    base = _base_values(sc, sorted(spec.perturb), spec.source)

    def one(i):
        t0 = time.perf_counter()
        res = run_variant(data, sha, sc.fmu_path.name, i, variant_values(spec, base, i),
                          sc.noise.seed + i, records=False)
        if res["row"]["status"] != "ok":
            raise RuntimeError(f"bench variant {i}: {res['row']['error']}")
        return time.perf_counter() - t0
    return one


class _WorkerEnv:
    """The environment of a sweep worker (pyid.sweep.WORKER_ENV: records written in-process)
    while a variant is timed as a worker runs it."""

    def __enter__(self):
        from .sweep import WORKER_ENV
        self.old = {k: os.environ.get(k) for k in WORKER_ENV}
        os.environ.update(WORKER_ENV)

    def __exit__(self, *exc):
        for k, v in self.old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def variant_s(repeats=5) -> dict:
    """One variant of scenarios/robustness.yaml in a warm worker (imports done, FMU cached,
    the worker's environment)."""
    with _WorkerEnv():
        one = _variant_setup()
        one(0)                                              # warm
        return _stats([one(i) for i in range(1, repeats + 1)])


_CEILING: dict = {}          # a ceiling process's scenario data and FMU (set by _ceiling_init)


def _ceiling_init(scenario, blob, sha, name, ready) -> None:
    from .sweep import _cached_fmu
    from . import experiment  # noqa: F401  (warm, as a sweep worker is)
    _cached_fmu(blob, sha, name)
    _CEILING.update(scenario=scenario, sha=sha, name=name)
    ready.put(os.getpid())


def _ceiling_variant(job) -> str:
    from .sweep import run_variant
    i, sv, seed = job
    row = run_variant(_CEILING["scenario"], _CEILING["sha"], _CEILING["name"], i, sv, seed,
                      records=False)["row"]
    return row["status"]


def sweep_speedup_ceiling(variants: int = 20, blocks: int = 3, probe=None) -> dict:
    """The speed-up of the bench's sweep (pyid.sweep.bench_spec) without Dask: the same
    variants run by 1 and by 2 plain worker processes (spawned and warmed beforehand, each
    taking the next variant when it is free, nothing written), in the same blocks. What the
    machine allows a sweep on 2 workers; sweep_speedup_2_workers / this is what Dask and the
    sweep's own work (its files, its report) leave of it."""
    import multiprocessing
    from .sweep import bench_spec, speedup_blocks, variant_jobs
    spec = bench_spec(variants)
    scenario, fmu_path, blob, sha, jobs = variant_jobs(spec)
    todo = [(i, sv, seed) for i, (sv, seed) in jobs.items()]
    ctx = multiprocessing.get_context("spawn")

    def timed(n: int) -> float:
        ready = ctx.Queue()
        with _WorkerEnv(), ctx.Pool(n, _ceiling_init, (scenario, blob, sha, fmu_path.name, ready)) as pool:
            for _ in range(n):
                ready.get(timeout=120)
            t0 = time.perf_counter()
            status = list(pool.imap_unordered(_ceiling_variant, todo, chunksize=1))
            el = time.perf_counter() - t0
        if status.count("ok") != len(todo):
            raise RuntimeError(f"bench ceiling: {len(todo) - status.count('ok')} variants failed")
        return el
    return {**speedup_blocks(timed, blocks, probe), "variants": variants}


def redesign_screen_ratio(repeats=5) -> dict:
    """The redesign searches (pyid.redesign.choose_design) of one variant of
    scenarios/robustness.yaml, replayed with the grid screened and with every candidate on the
    exact path, alternated; the choices must be the same, field by field."""
    import dataclasses
    from . import experiment, redesign
    calls = []
    real = experiment.choose_design

    def capture(*a, **k):
        out = real(*a, **k)
        calls.append((a, k))
        return out
    with _WorkerEnv():
        one = _variant_setup()
        experiment.choose_design = capture
        try:
            one(0)
        finally:
            experiment.choose_design = real

    def fields(c):
        return [fields(v) if dataclasses.is_dataclass(v) else
                (v.tobytes() if isinstance(v, np.ndarray) else repr(v))
                for v in (getattr(c, f.name) for f in dataclasses.fields(c))]
    times, choices = {True: [], False: []}, {}
    try:
        for _ in range(repeats):
            for screen in (True, False):
                redesign.SCREEN = screen
                t0 = time.perf_counter()
                out = [redesign.choose_design(*a, **k) for a, k in calls]
                times[screen].append(time.perf_counter() - t0)
                choices.setdefault(screen, [fields(c) for c in out])
    finally:
        redesign.SCREEN = True
    if choices[True] != choices[False]:
        raise RuntimeError("bench: the screened redesign search chose otherwise than the exact path")
    ratios = [a / b for a, b in zip(times[True], times[False])]
    out = _stats(ratios)
    out.update(screened_s=_stats(times[True]), exact_s=_stats(times[False]), calls=len(calls))
    return out


SCALING_STEPS = (1500, 3000, 6000, 12000)


def variant_scaling(repeats=3) -> dict:
    """Cost of one variant (warm, the worker's environment) at 1500 ... 12000 steps, the lengths
    interleaved in every repeat; the affine fit a + b N (a: what does not depend on the record
    length: designs, redesign search, comparisons) and the ratio of 6000 to 3000 steps."""
    with _WorkerEnv():
        ones = {n: _variant_setup(horizon=float(n)) for n in SCALING_STEPS}
        for one in ones.values():
            one(0)
        costs = {n: [] for n in SCALING_STEPS}
        for i in range(1, repeats + 1):
            for n, one in ones.items():
                costs[n].append(one(i))
    med = [statistics.median(costs[n]) for n in SCALING_STEPS]
    b, a = np.polyfit(np.array(SCALING_STEPS, float), np.array(med), 1)
    ratios = [x / y for x, y in zip(costs[6000], costs[3000])]
    return {"steps": list(SCALING_STEPS), "variant_s": {str(n): _stats(v) for n, v in costs.items()},
            "median_s": med, "fit_fixed_s": float(a), "fit_s_per_1000_steps": float(b * 1000),
            "doubling": _stats(ratios)}


def _goal_text(key, value):
    if key not in GOALS or value is None:
        return ""
    op, goal = GOALS[key]
    met = value <= goal if op == "<=" else value >= goal
    return f"{op} {goal} ({'met' if met else 'not met'})"


def reference_ms(repeats: int = 3) -> float:
    """A fixed CPU-bound workload (10^6 additions in a Python loop), best of ``repeats`` [ms]:
    the machine's speed at that moment. Taken at several points of a bench run; a VM whose
    speed changes under it (seen here: this workload from 150 to 300 ms within an hour on one
    2-core VM, and from 25 to 50 ms and back every few seconds on another) shows it as a
    spread, which every figure timed at different moments carries. One repeat is the probe of
    the sweeps' blocks (pyid.sweep.speedup_blocks): the best of 3 would hide a slow phase."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        s = 0
        for i in range(1_000_000):
            s += i
        best = min(best, time.perf_counter() - t0)
    return best * 1e3


def _probe() -> float:
    """The machine's speed between two runs of a sweep block (pyid.sweep.speedup_blocks)."""
    return reference_ms(1)


def _machine() -> dict:
    model = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"python": platform.python_version(), "processor": platform.processor() or model,
            "cpu_model": model, "cores": os.cpu_count(), "system": platform.platform(),
            "writes_bytecode": not sys.flags.dont_write_bytecode,
            "load_average_start": list(os.getloadavg()) if hasattr(os, "getloadavg") else None}


def scaling_figure(out_dir: Path, speed: dict, scaling: dict) -> str:
    """results/bench/scaling.png: variants per second on 1 and 2 workers, and the cost of one
    variant against the record length (with the line through the origin and the 3000-step
    point)."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(9, 3.8))
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.subplots(1, 2)
    if speed.get("t_1_worker_s"):
        n = speed["variants"]
        vps = [n / statistics.median(speed["t_1_worker_s"]), n / statistics.median(speed["t_2_workers_s"])]
        ax1.bar(["1 worker", "2 workers"], vps, color=["0.6", "C0"])
        for i, v in enumerate(vps):
            ax1.text(i, v, f"{v:.2f}", ha="center", va="bottom")
        ax1.set_ylabel("variants per second")
        ax1.set_title(f"sweep of {n} variants: speed-up {speed['median']:.2f}")
    steps, med = scaling["steps"], scaling["median_s"]
    lo = [scaling["variant_s"][str(n)]["min"] for n in steps]
    hi = [scaling["variant_s"][str(n)]["max"] for n in steps]
    ax2.errorbar(steps, med, yerr=[np.subtract(med, lo), np.subtract(hi, med)], fmt="o",
                 capsize=3, label="one variant, warm worker (median, min-max)")
    a, b = scaling["fit_fixed_s"], scaling["fit_s_per_1000_steps"] / 1000
    ax2.plot([0, steps[-1]], [a, a + b * steps[-1]], ":", color="k",
             label=f"{a:.2f} s + {1000 * b:.3f} s per 1000 steps")
    ax2.set_xlabel("record length [steps]"); ax2.set_ylabel("wall time [s]")
    ax2.set_xlim(0, steps[-1] * 1.05); ax2.set_ylim(0, max(hi) * 1.15)
    ax2.legend(fontsize=8, loc="upper left")
    ax2.set_title(f"cost per variant; 3000 -> 6000 steps: x {scaling['doubling']['median']:.2f}")
    fig.subplots_adjust(left=0.08, right=0.98, top=0.9, bottom=0.14, wspace=0.3)
    fig.savefig(out_dir / "scaling.png", dpi=100)
    return "scaling.png"


def main(out_dir: Path | None = None) -> dict:
    from .repo import repository
    from .results import json_text
    out_dir = Path(out_dir) if out_dir else repository("pyid bench (the committed FMU and scenarios)") \
        / "results" / "bench"
    out_dir.mkdir(parents=True, exist_ok=True)
    res = {"machine": _machine()}
    ref = {"start": reference_ms()}

    def step(name, fn):
        print(f"bench: {name} ...", file=sys.stderr, flush=True)
        return fn()
    res.update(step("closed loop (bare, batched, per step)", closed_loop))
    res["simulate_fmu_step_us"] = step("simulate_fmu_step_us", simulate_fmu_step_us)
    cl, sf = res["closed_loop_step_us"], res["simulate_fmu_step_us"]
    res["closed_loop_vs_simulate_fmu"] = {"median": cl["median"] / sf["median"],
                                          "min": cl["min"] / sf["max"], "max": cl["max"] / sf["min"],
                                          "repeats": min(cl["repeats"], sf["repeats"])}
    res["identification_ms_per_iteration"] = step("identification_ms_per_iteration",
                                                  identification_ms_per_iteration)
    res["baselines_ms_per_record"] = step("baselines_ms_per_record", baselines_ms_per_record)
    res["variant_s"] = step("variant_s", variant_s)
    res["redesign_screen_ratio"] = step("redesign_screen_ratio", redesign_screen_ratio)
    scaling = step("variant scaling (1500 ... 12000 steps)", variant_scaling)
    res["variant_cost_doubling_ratio"] = scaling["doubling"]
    res["variant_scaling"] = scaling
    res["scenario_process_s"] = step("scenario_process_s", scenario_process_s)
    ref["before_sweeps"] = reference_ms()
    try:
        from .sweep import bench_speedup
        speed = step("sweep_speedup_2_workers", lambda: bench_speedup(probe=_probe))
    except ImportError as exc:
        speed = {"median": None, "note": f"sweep not available: {exc}"}
    res["sweep_speedup_2_workers"] = speed
    if speed.get("median") is not None:
        ceiling = step("sweep_speedup_ceiling", lambda: sweep_speedup_ceiling(probe=_probe))
        res["sweep_speedup_ceiling"] = ceiling
        res["sweep_dask_efficiency"] = {"median": speed["median"] / ceiling["median"],
                                        "min": speed["min"] / ceiling["max"],
                                        "max": speed["max"] / ceiling["min"],
                                        "repeats": min(speed["repeats"], ceiling["repeats"])}
        res["sweep_variants_per_s"] = {
            "1": speed["variants"] / statistics.median(speed["t_1_worker_s"]),
            "2": speed["variants"] / statistics.median(speed["t_2_workers_s"])}
    res["figures"] = [step("scaling figure", lambda: scaling_figure(out_dir, speed, scaling))]
    res["machine"]["load_average_end"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    ref["end"] = reference_ms()
    res["machine"]["reference_ms"] = ref
    (out_dir / "bench.json").write_text(json_text(res, indent=2) + "\n")
    m = res["machine"]
    la = m.get("load_average_start") or []
    lines = ["# Benchmarks", "",
             f"{m['cpu_model'] or m['processor']}, {m['cores']} cores; {m['system']}, Python "
             f"{m['python']}. Load average (1, 5, 15 min) at the start "
             f"{', '.join(f'{x:.2f}' for x in la)}, at the end "
             f"{', '.join(f'{x:.2f}' for x in m.get('load_average_end') or [])}: other processes "
             "on the machine make every figure slower, the ratios less so.", "",
             f"Machine speed during the run: a fixed workload (pyid.bench.reference_ms, 10^6 additions in a "
             f"Python loop) took {ref['start']:.0f} ms at the start, {ref.get('before_sweeps', float('nan')):.0f} ms "
             f"before the sweeps and {ref['end']:.0f} ms at the end (spread "
             f"{100 * (max(ref.values()) / min(ref.values()) - 1):.0f} %); a VM whose speed changes during the "
             "run puts that change into every figure timed at different moments, the sweep's blocks among "
             "them.", "",
             "Median of the repeats, with min and max; every ratio is taken within this run "
             "(closed-loop ratios within each repeat). Goals of issue 16.", "",
             "| figure | median | min | max | goal | what |", "|---|---|---|---|---|---|"]
    def unsteady(v):
        return "machine unsteady" if v.get("steady") is False else ""
    for k, v in res.items():
        if k == "machine" or not isinstance(v, dict) or not isinstance(v.get("median"), (int, float)):
            continue
        lines.append(f"| `{k}` | {v['median']:.4g} | {v['min']:.4g} | {v['max']:.4g} | "
                     f"{'; '.join(filter(None, [_goal_text(k, v['median']), unsteady(v)]))} | "
                     f"{DESCRIPTION.get(k, '')} |")
    for k in ("sweep_speedup_2_workers", "sweep_speedup_ceiling"):
        v = res.get(k) or {}
        if "block_steady" in v:
            n_st, n_bl = sum(v["block_steady"]), len(v["block_steady"])
            said = (f"{n_st} of its {n_bl} blocks were steady; the median is theirs" if v["steady"] else
                    f"only {n_st} of its {n_bl} blocks were steady; the median is of all of them, "
                    "and it says more about the machine than about the sweep")
            lines += ["", f"`{k}`: {said} (a block is steady when the machine's speed, "
                      f"reference_ms(1) before each run and after the last, varied by at most "
                      f"{100 * v['spread']:.0f} %; per block: "
                      + ", ".join(f"{r:.3f} {'steady' if ok else 'unsteady'} "
                                  f"[{min(p):.0f}-{max(p):.0f} ms]"
                                  for r, ok, p in zip(v["block_ratios"], v["block_steady"], v["probe_ms"]))
                      + ")."]
    if "sweep_variants_per_s" in res:
        vps = res["sweep_variants_per_s"]
        lines += ["", f"Sweep: {vps['1']:.3g} variants/s on 1 worker, {vps['2']:.3g} on 2 workers."]
    lines += ["", "One variant against the record length (warm worker, median s): "
              + ", ".join(f"{n} steps {t:.3g}" for n, t in zip(scaling["steps"], scaling["median_s"]))
              + f"; affine fit {scaling['fit_fixed_s']:.3g} s + {scaling['fit_s_per_1000_steps']:.3g} s "
              "per 1000 steps (linear in the record length; the fixed part is the designs, the "
              "redesign search and the comparisons of each estimation).", "",
              "![scaling](scaling.png)", ""]
    (out_dir / "BENCH.md").write_text("\n".join(lines))
    print("\n".join(lines))
    return res


if __name__ == "__main__":
    main()
