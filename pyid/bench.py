"""Benchmarks: ``make bench`` -> results/bench/bench.json and BENCH.md.

Every figure is the median of several repeats with its spread (min, max); every ratio is taken
between figures measured in this same process and run. Goals are listed in BENCH.md, never
asserted in tests.
"""
from __future__ import annotations

import json
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FMU = ROOT / "fmus" / "CSTR.fmu"
PAPER = ROOT / "scenarios" / "paper.yaml"
N_STEPS = 3000

GOALS = {"closed_loop_ratio": ("<=", 1.5), "identification_ms_per_iteration": ("<=", 5.0),
         "default_scenario_s": ("<=", 3.0), "sweep_speedup_2_workers": (">=", 1.8)}


def _stats(samples):
    return {"median": statistics.median(samples), "min": min(samples), "max": max(samples),
            "repeats": len(samples)}


def _inputs(n=N_STEPS):
    t = np.arange(n)
    return (1.5029e-6 - 0.8e-6 * (t >= 100) + 0.3e-6 * np.sin(t / 50.0)).tolist()


def bare_step_us(repeats=5):
    """fmpy FMU2Slave loop: setReal + doStep + getReal, per step."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(str(FMU))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = extract(str(FMU))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier)
    fmu.instantiate()
    qs = _inputs()
    out = []
    for _ in range(repeats):
        fmu.reset()
        fmu.setupExperiment(tolerance=1e-8, startTime=0.0)
        fmu.enterInitializationMode(); fmu.exitInitializationMode()
        t0 = time.perf_counter()
        t = 0.0
        for q in qs:
            fmu.setReal([vr["q_CH_cmd"]], [q])
            fmu.doStep(t, 1.0)
            fmu.getReal([vr["T"]])
            t += 1.0
        out.append((time.perf_counter() - t0) / len(qs) * 1e6)
    fmu.terminate(); fmu.freeInstance()
    return _stats(out)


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


def closed_loop_step_us(repeats=5):
    """The full co-simulation step of the experiment: FMU, noise, controller, online identifier,
    streaming recorder."""
    from .controller import discretise
    from .cosim import ControllerBlock, NoiseBlock, PlantBlock, Recorder, ReferenceBlock, run
    from .design import lq_design
    from .identifier import OnlineIdentifier
    from .plant import FMUPlant, Signal
    from .yk import Model
    model = Model.of([1, 0.0032], [-0.0117])
    ctrl = lq_design(model.a, model.b, 1.0, 1e6, -0.003)
    out = []
    with FMUPlant(FMU, [Signal("q_CH_cmd", 1e-6)], ["T", Signal("q_CH", 1e-6)], tolerance=1e-8) as plant, \
            tempfile.TemporaryDirectory() as tmp:
        for rep in range(repeats):
            plant.reset()
            blocks = [ReferenceBlock([(0.0, 303.15), (100.0, 306.15)], 303.15),
                      PlantBlock(plant, 1.0, "u", ["y", "q_CH"]),
                      NoiseBlock(0.02, rep, N_STEPS, 303.15),
                      ControllerBlock(discretise(ctrl, 1.0, -1.503, 0.827), 1.503),
                      OnlineIdentifier(1.0, ctrl, model),
                      Recorder(["r", "y", "y_meas", "u", "u_dev", "q_CH"], Path(tmp) / f"rec{rep}.csv")]
            t0 = time.perf_counter()
            run(blocks, N_STEPS, 1.0, progress=False)
            out.append((time.perf_counter() - t0) / N_STEPS * 1e6)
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


def default_scenario_s(repeats=3):
    from .experiment import run_experiment
    from .scenario import load_scenario
    sc = load_scenario(PAPER)
    out = []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            run_experiment(sc, Path(tmp), progress=False)
            out.append(time.perf_counter() - t0)
    return _stats(out)


def _goal_text(key, value):
    if key not in GOALS:
        return ""
    op, goal = GOALS[key]
    met = value <= goal if op == "<=" else value >= goal
    return f"{op} {goal} ({'met' if met else 'not met'})"


def main(out_dir: Path | None = None) -> dict:
    from .repo import repository
    out_dir = Path(out_dir) if out_dir else repository("pyid bench (the committed FMU and scenarios)") \
        / "results" / "bench"
    out_dir.mkdir(parents=True, exist_ok=True)
    res = {"machine": {"python": platform.python_version(), "processor": platform.processor(),
                       "system": platform.platform()}}
    for name, fn in (("bare_step_us", bare_step_us), ("closed_loop_step_us", closed_loop_step_us),
                     ("simulate_fmu_step_us", simulate_fmu_step_us),
                     ("identification_ms_per_iteration", identification_ms_per_iteration),
                     ("baselines_ms_per_record", baselines_ms_per_record),
                     ("default_scenario_s", default_scenario_s)):
        print(f"bench: {name} ...", file=sys.stderr, flush=True)
        res[name] = fn()
    res["closed_loop_ratio"] = {"median": res["closed_loop_step_us"]["median"] / res["bare_step_us"]["median"],
                                "min": res["closed_loop_step_us"]["min"] / res["bare_step_us"]["max"],
                                "max": res["closed_loop_step_us"]["max"] / res["bare_step_us"]["min"]}
    try:
        from .sweep import bench_speedup
        res["sweep_speedup_2_workers"] = bench_speedup()
    except ImportError as exc:
        res["sweep_speedup_2_workers"] = {"median": None, "note": f"sweep not available: {exc}"}
    (out_dir / "bench.json").write_text(json.dumps(res, indent=2) + "\n")
    lines = ["# Benchmarks", "", f"{res['machine']['system']}, Python {res['machine']['python']}. "
             "Median of the repeats, with min and max; ratios within this run.", "",
             "| figure | median | min | max | goal |", "|---|---|---|---|---|"]
    for k, v in res.items():
        if k == "machine" or not isinstance(v, dict) or v.get("median") is None:
            continue
        lines.append(f"| `{k}` | {v['median']:.4g} | {v['min']:.4g} | {v['max']:.4g} | {_goal_text(k, v['median'])} |")
    (out_dir / "BENCH.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return res


if __name__ == "__main__":
    main()
