"""Monte Carlo robustness sweeps on Dask: N variants of a scenario, in parallel.

The paper claims that the controller "stabilizes the reactor at an arbitrary set point in spite of
uncertainties in the kinetics". A sweep backs that with numbers: each variant perturbs the
plant's kinetic and heat-transfer parameters (FMU start values, uniformly within +-X %) and the
noise seed, then runs the whole iterative identification and design of the base scenario.

* Variant i draws its perturbation from numpy's generator seeded with (seed, i): the same sweep
  file gives the same variants and numbers in any order, on any number of workers.
* By default the sweep starts a ``LocalCluster`` of worker **processes** (one FMU instance per
  process); with ``scheduler`` in the sweep file or PYID_DASK_SCHEDULER it uses that cluster.
* Each variant's result is written the moment it finishes (variants/<i>.json, and a row of
  sweep.csv); a variant that raises, or whose worker dies, is reported as failed with its error
  while the others go on.
"""
from __future__ import annotations

import json
import os
import sys
import tempfile
import time
import traceback
import uuid
from pathlib import Path
from typing import Optional

import numpy as np
import pandas as pd
import yaml
from pydantic import Field, ValidationError

from .plant import PlantError, read_fmu
from .scenario import ScenarioError, _format_errors, _Strict, load_scenario

__all__ = ["SweepSpec", "load_sweep", "variant_values", "run_variant", "run_sweep", "bench_speedup",
           "local_cluster"]


class SweepSpec(_Strict):
    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    scenario: str
    variants: int = Field(ge=1, le=100000)
    seed: int = 0
    perturb: dict[str, float] = Field(default_factory=dict)      # FMU parameter -> relative +-X
    overrides: dict[int, dict[str, float]] = Field(default_factory=dict)   # variant -> start values
    workers: int = Field(2, ge=1, le=256)
    scheduler: Optional[str] = None
    output_dir: Optional[str] = None
    source: Optional[str] = Field(None, exclude=True)

    def path(self, p: str) -> Path:
        q = Path(p)
        return q if q.is_absolute() else Path(self.source).parent / q


def load_sweep(path) -> SweepSpec:
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read sweep file: {exc.strerror or exc}") from exc
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark else ""
        raise ScenarioError(f"{path}: malformed YAML{where}: {getattr(exc, 'problem', exc)}") from exc
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: a sweep file is a YAML mapping")
    try:
        spec = SweepSpec.model_validate({**data, "source": str(path)})
    except ValidationError as exc:
        raise ScenarioError(_format_errors(str(path), exc, SweepSpec)) from None
    load_scenario(spec.path(spec.scenario))           # fail early on a bad base scenario
    return spec


def variant_values(spec: SweepSpec, base_values: dict, i: int) -> dict:
    """FMU start values of variant i: base * (1 + U(-X, X)) per parameter, then overrides."""
    rng = np.random.default_rng([spec.seed, i])
    vals = {}
    for name in sorted(spec.perturb):
        x = spec.perturb[name]
        vals[name] = float(base_values[name] * (1.0 + rng.uniform(-x, x)))
    vals.update(spec.overrides.get(i, {}))
    return vals


def _base_values(scenario_path: Path, names) -> dict:
    sc = load_scenario(scenario_path)
    md = read_fmu(sc.fmu_path)
    starts = {v.name: v.start for v in md.modelVariables}
    missing = [n for n in names if n not in starts or starts[n] is None]
    if missing:
        raise ScenarioError(f"sweep: parameters {missing} have no start value in {sc.fmu_path}")
    vals = {n: float(starts[n]) for n in names}
    vals.update({k: v for k, v in sc.plant.start_values.items() if k in names})
    return vals


def run_variant(scenario_path: str, i: int, start_values: dict, noise_seed: int, out_dir: str) -> dict:
    """One variant, in a worker process: the whole experiment; never raises (errors are data)."""
    t0 = time.perf_counter()
    row = {"variant": i, **{f"param_{k}": v for k, v in start_values.items()}, "noise_seed": noise_seed}
    try:
        from .experiment import run_experiment
        sc = load_scenario(scenario_path)
        sc = sc.model_copy(update={
            "plant": sc.plant.model_copy(update={"start_values": {**sc.plant.start_values, **start_values}}),
            "noise": sc.noise.model_copy(update={"seed": noise_seed}),
            "output": sc.output.model_copy(update={"figures": False})})
        res = run_experiment(sc, Path(out_dir), progress=False)
        last = res[-1]
        # stable: the plant loop converged to the set point (see Estimation.converged);
        # settled: inside the 2 % band before the record ends
        tail_err = last.tail_error
        row.update({"status": "ok", "error": "", "stable": bool(last.converged),
                    "settled": bool(np.isfinite(last.settling_time_s)), "tail_error": tail_err,
                    "overshoot_pct": last.overshoot_pct, "settling_time_s": last.settling_time_s,
                    "J_delta": last.J.J, "J_delta_first": res[0].J.J,
                    "model_num": " ".join(f"{c:.10g}" for c in last.model.b),
                    "model_den": " ".join(f"{c:.10g}" for c in last.model.a),
                    "controller_num": " ".join(f"{c:.10g}" for c in last.controller.q),
                    "controller_den": " ".join(f"{c:.10g}" for c in last.controller.p)})
    except Exception as exc:           # reported per variant; the sweep goes on
        row.update({"status": "failed", "stable": False, "settled": False,
                    "error": f"{type(exc).__name__}: {exc}".splitlines()[0][:500],
                    "traceback": traceback.format_exc()[-2000:]})
    row["wall_s"] = time.perf_counter() - t0
    return row


COLUMNS_FIRST = ["variant", "status", "stable", "settled", "tail_error", "overshoot_pct", "settling_time_s", "J_delta",
                 "J_delta_first", "model_num", "model_den", "controller_num", "controller_den",
                 "noise_seed", "error"]


# one BLAS thread per worker process: the parallelism is across variants, not inside numpy;
# and no statistical profiler in the workers: it takes the GIL every 10 ms from the hot loop
WORKER_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
              "DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED": "False",
              "DASK_DISTRIBUTED__WORKER__PROFILE__INTERVAL": "10s",
              "DASK_DISTRIBUTED__WORKER__PROFILE__CYCLE": "100s"}


def local_cluster(n_workers: int):
    """LocalCluster of single-threaded worker processes. A variant whose worker dies (a crashing
    FMU binary) is retried once on a fresh worker, then reported as failed (KilledWorker)."""
    import dask
    from dask.distributed import LocalCluster
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                            dashboard_address=None, silence_logs=40, env=WORKER_ENV)


def _client(spec: SweepSpec, workers: int | None = None):
    from dask.distributed import Client
    address = os.environ.get("PYID_DASK_SCHEDULER") or spec.scheduler
    if address:
        return Client(address), None
    cluster = local_cluster(workers or spec.workers)
    return Client(cluster), cluster


def run_sweep(spec: SweepSpec, out_dir: Path | None = None, workers: int | None = None,
              progress: bool | None = None, client=None) -> pd.DataFrame:
    """Run every variant on Dask; write each result when it finishes; return the table."""
    from dask.distributed import as_completed
    out = Path(out_dir or spec.output_dir or Path("results") / spec.name)
    (out / "variants").mkdir(parents=True, exist_ok=True)
    scenario_path = str(spec.path(spec.scenario).resolve())
    base_sc = load_scenario(scenario_path)
    base = _base_values(Path(scenario_path), sorted(set(spec.perturb) | {k for o in spec.overrides.values() for k in o}))
    jobs = {i: (variant_values(spec, base, i), base_sc.noise.seed + i) for i in range(spec.variants)}
    own = client is None
    cluster = None
    if own:
        client, cluster = _client(spec, workers)
    rows = []
    csv_path = out / "sweep.csv"
    csv_path.unlink(missing_ok=True)
    run_id = uuid.uuid4().hex[:12]      # fresh task keys: never reuse another sweep's results
    try:
        futures = {client.submit(run_variant, scenario_path, i, sv, seed, str(out / "variants" / str(i)),
                                 key=f"{spec.name}-variant-{i}-{run_id}", pure=False): i
                   for i, (sv, seed) in jobs.items()}
        bar = None
        if progress is None:
            progress = sys.stderr.isatty()
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=len(futures), desc=f"sweep {spec.name}", unit="variant")
        for fut in as_completed(futures):
            i = futures[fut]
            try:
                row = fut.result()
            except Exception as exc:      # the worker died (KilledWorker) or the task was lost
                row = {"variant": i, "status": "failed", "stable": False, "settled": False,
                       "noise_seed": jobs[i][1],
                       "error": f"{type(exc).__name__}: {exc}".splitlines()[0][:500],
                       **{f"param_{k}": v for k, v in jobs[i][0].items()}}
            (out / "variants" / f"{i}.json").write_text(json.dumps(row, indent=1, default=float) + "\n")
            rows.append(row)
            pd.DataFrame([row]).reindex(columns=_columns(row)).to_csv(
                csv_path, mode="a", header=not csv_path.exists(), index=False)
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()
    table = pd.DataFrame(rows).sort_values("variant").reset_index(drop=True)
    table = table.reindex(columns=_columns(table.iloc[0].to_dict() if len(table) else {}))
    table.to_csv(out / "sweep_summary.csv", index=False, float_format="%.10g")
    _report(out, spec, table)
    return table


def _columns(row: dict) -> list:
    params = sorted(k for k in row if k.startswith("param_"))
    return COLUMNS_FIRST[:1] + params + COLUMNS_FIRST[1:] + ["wall_s"]


def _report(out: Path, spec: SweepSpec, table: pd.DataFrame) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ok = table[table["status"] == "ok"]
    stable = table["stable"].astype(bool)
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    for ax, col, lab in zip(axes, ["overshoot_pct", "settling_time_s", "J_delta"],
                            ["overshoot, last estimation [%]", "settling time [s]", "J^Δ, last estimation"]):
        vals = pd.to_numeric(ok[col], errors="coerce").replace([np.inf, -np.inf], np.nan).dropna()
        if len(vals):
            ax.hist(vals, bins=min(20, max(3, len(vals) // 2)))
        ax.set_xlabel(lab)
    axes[0].set_ylabel("variants")
    fig.suptitle(f"sweep {spec.name}: {int(stable.sum())}/{len(table)} variants stabilised")
    fig.subplots_adjust(left=0.06, right=0.98, bottom=0.15, top=0.88, wspace=0.25)
    fig.savefig(out / "sweep.png", dpi=100)
    plt.close(fig)

    def spread(col):
        v = pd.to_numeric(ok[col], errors="coerce").replace([np.inf, -np.inf], np.nan).dropna()
        if not len(v):
            return "–"
        return f"median {v.median():.4g}, 5-95 % [{v.quantile(0.05):.4g}, {v.quantile(0.95):.4g}]"
    lines = [f"# Sweep `{spec.name}`", "",
             f"Base scenario `{spec.scenario}`, {spec.variants} variants, seed {spec.seed}; parameters "
             f"perturbed uniformly: " + ", ".join(f"{k} ±{100 * v:g} %" for k, v in spec.perturb.items()), "",
             f"- stabilised: **{int(stable.sum())} of {len(table)}** ({100 * stable.mean():.1f} %): "
             "error in the last fifth of the record below 20 % of the step",
             f"- settled in the 2 % band within the record: {int(table['settled'].astype(bool).sum())} "
             f"of {len(table)}",
             f"- failed: {int((table['status'] != 'ok').sum())}",
             f"- overshoot of the last estimation: {spread('overshoot_pct')} %",
             f"- settling time of the last estimation: {spread('settling_time_s')} s",
             f"- J^Δ of the last estimation: {spread('J_delta')}", "",
             "![sweep](sweep.png)", "", "Per variant: `sweep_summary.csv`, `variants/<i>.json`.", ""]
    failed = table[table["status"] != "ok"]
    if len(failed):
        lines += ["## Failed variants", ""] + [f"- {int(r.variant)}: {r.error}" for r in failed.itertuples()]
    (out / "report.md").write_text("\n".join(lines) + "\n")


def bench_speedup(variants: int = 10, repeats: int = 2) -> dict:
    """Wall time of one sweep on 1 and on 2 workers (clusters started and warmed beforehand);
    the ratio is taken per repeat, alternating the order."""
    from dask.distributed import Client
    root = Path(__file__).resolve().parents[1]
    spec = SweepSpec(name="bench", scenario=str(root / "scenarios" / "paper.yaml"), variants=variants,
                     seed=3, perturb={"k": 0.1, "alpha": 0.1}, source=str(root / "scenarios" / "x.yaml"))

    def timed(n: int) -> float:
        with local_cluster(n) as cluster, Client(cluster) as client, \
                tempfile.TemporaryDirectory() as tmp:
            client.run(lambda: __import__("pyid.experiment"))          # warm the imports
            t0 = time.perf_counter()
            run_sweep(spec, Path(tmp), progress=False, client=client)
            return time.perf_counter() - t0
    ratios, t1s, t2s = [], [], []
    for rep in range(repeats):
        order = (1, 2) if rep % 2 == 0 else (2, 1)
        t = {n: timed(n) for n in order}
        t1s.append(t[1]); t2s.append(t[2]); ratios.append(t[1] / t[2])
    return {"median": float(np.median(ratios)), "min": min(ratios), "max": max(ratios),
            "repeats": repeats, "variants": variants, "t_1_worker_s": t1s, "t_2_workers_s": t2s}


def main(argv=None) -> int:
    import argparse
    ap = argparse.ArgumentParser(prog="python -m pyid.sweep")
    ap.add_argument("sweep")
    ap.add_argument("--workers", type=int)
    ap.add_argument("--out")
    args = ap.parse_args(argv)
    try:
        spec = load_sweep(args.sweep)
        table = run_sweep(spec, Path(args.out) if args.out else None, args.workers)
    except (ScenarioError, PlantError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    st = table["stable"].astype(bool)
    print(f"sweep {spec.name}: {int(st.sum())}/{len(table)} stabilised, "
          f"{int((table['status'] != 'ok').sum())} failed; results in "
          f"{args.out or spec.output_dir or Path('results') / spec.name}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
