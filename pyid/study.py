"""Bias study: every identification method over many noise seeds on one scenario (issue 15).

``python -m pyid study [SCENARIO] --seeds 50 --sigma 0.02 0.2`` (``make study``): for each noise
level sigma and seed s = 0..seeds-1, the scenario's first ``estimations`` records (default 1: the
record of the a-priori controller) are run on the plant FMU by :func:`pyid.experiment.run_experiment`
with noise.sigma = sigma and noise.seed = scenario seed + s, and every model of its comparison
table (:mod:`pyid.comparison`: the dual-YK schemes and the baselines) is collected. Written to
``OUT`` (default ``results/study/<scenario>/``):

  study_runs.csv   one row per (sigma, seed, estimation, method): K, tau, gain error, loop gap
  study.csv        per (sigma, estimation, method): runs, failures, mean and standard deviation
                   of K and tau, and the mean gain error against the secant gain of the step
  study.md         the same as a table;  study.png  mean +- standard deviation of K and tau
                   (axes 0 .. 2x the modified scheme's mean; a method far off is marked at the edge)

The study takes one experiment per (sigma, seed): about a second each for one record, so the
default (2 x 50) takes minutes; it is not part of ``make test`` (a test runs it with 2 seeds).
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from .errors import PyidError

__all__ = ["run_study", "summarise", "main"]

ROOT = Path(__file__).resolve().parents[1]
RUN_COLUMNS = ["sigma", "seed", "estimation", "method", "gain", "tau_s", "gain_error_pct",
               "loop_gap_rms", "secant_gain", "note"]


class StudyError(PyidError, ValueError):
    """The bias study cannot run with these settings."""


def run_study(sc, seeds: int = 50, sigmas=(0.02, 0.2), estimations: int = 1,
              progress: bool = True) -> pd.DataFrame:
    """All (sigma, seed) runs of the scenario ``sc``; returns the rows of study_runs.csv."""
    from .experiment import run_experiment
    if seeds < 1:
        raise StudyError(f"seeds must be >= 1, got {seeds}")
    if not sigmas or any(not (s > 0 and np.isfinite(s)) for s in sigmas):
        raise StudyError(f"sigma values must be positive and finite, got {list(sigmas)}")
    if not 1 <= estimations <= sc.max_records:
        raise StudyError(f"estimations must be in 1..{sc.max_records}, got {estimations}")
    rows = []
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="pyid-study-") as tmp:
        for sigma in sigmas:
            for s in range(seeds):
                run = sc.model_copy(update={
                    "noise": sc.noise.model_copy(update={"sigma": float(sigma), "seed": sc.noise.seed + s}),
                    "estimations": estimations,
                    "output": sc.output.model_copy(update={"figures": False})})
                for est in run_experiment(run, Path(tmp) / "run", progress=False):
                    for c in est.comparison:
                        rows.append([float(sigma), s, est.index, c.scheme, c.gain, c.tau,
                                     c.gain_error_pct, c.loop_gap, c.secant_gain, c.note])
                if progress:
                    print(f"study: sigma {sigma:g}, seed {s + 1}/{seeds} "
                          f"({time.perf_counter() - t0:.0f} s)", file=sys.stderr, flush=True)
    return pd.DataFrame(rows, columns=RUN_COLUMNS)


def summarise(runs: pd.DataFrame) -> pd.DataFrame:
    """Per (sigma, estimation, method): runs with a model, failures, mean/sd of K and tau."""
    out = []
    for (sigma, est, method), g in runs.groupby(["sigma", "estimation", "method"], sort=False):
        ok = g[np.isfinite(g["gain"])]
        out.append({"sigma": sigma, "estimation": est, "method": method, "runs": len(ok),
                    "failed": len(g) - len(ok),
                    "gain_mean": ok["gain"].mean(), "gain_sd": ok["gain"].std(ddof=1),
                    "tau_mean": ok["tau_s"].mean(), "tau_sd": ok["tau_s"].std(ddof=1),
                    "gain_error_pct_mean": ok["gain_error_pct"].mean(),
                    "secant_gain": g["secant_gain"].iloc[0]})
    return pd.DataFrame(out)


def _num(x, fmt):
    return "–" if not np.isfinite(x) else format(x, fmt)


def write(out: Path, sc, runs: pd.DataFrame, summary: pd.DataFrame, seeds: int) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out.mkdir(parents=True, exist_ok=True)
    runs.to_csv(out / "study_runs.csv", index=False, float_format="%.10g")
    summary.to_csv(out / "study.csv", index=False, float_format="%.10g")
    lines = [f"# Bias study: scenario `{sc.name}`", "",
             f"{seeds} noise seeds per σ (noise.seed = {sc.noise.seed} + s), the first "
             f"{int(summary['estimation'].max())} record(s) of the scenario each; K and τ of the "
             "first-order model of each method: mean ± standard deviation over the runs with a "
             "model (failed: runs where the method gave none). Secant gain of the step K_s = "
             f"{_num(float(summary['secant_gain'].iloc[0]), '.5g')}.", "",
             "| σ | estimation | method | runs | failed | K mean ± sd | τ s mean ± sd | "
             "gain error % (mean) |", "|---|---|---|---|---|---|---|---|"]
    for r in summary.itertuples():
        lines.append(f"| {r.sigma:g} | {r.estimation} | {r.method} | {r.runs} | {r.failed} | "
                     f"{_num(r.gain_mean, '.4g')} ± {_num(r.gain_sd, '.2g')} | "
                     f"{_num(r.tau_mean, '.4g')} ± {_num(r.tau_sd, '.2g')} | "
                     f"{_num(r.gain_error_pct_mean, '+.1f')} |")
    lines += ["", "![study](study.png)", ""]
    (out / "study.md").write_text("\n".join(lines))
    methods = list(dict.fromkeys(summary["method"]))
    sigmas = list(dict.fromkeys(summary["sigma"]))
    first = summary[summary["estimation"] == summary["estimation"].min()]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, (col, label) in zip(axes, (("gain", "gain K [K/(cm$^3$/s)]"), ("tau", "time constant τ [s]"))):
        for j, sigma in enumerate(sigmas):
            g = first[first["sigma"] == sigma].set_index("method").reindex(methods)
            x = np.arange(len(methods)) + (j - (len(sigmas) - 1) / 2) * 0.25
            ax.errorbar(x, g[f"{col}_mean"], yerr=g[f"{col}_sd"], fmt="o", capsize=3,
                        label=f"σ = {sigma:g} K")
        # the scale of the first method (the modified scheme): 0 .. 2x its mean; a method far off
        # (e.g. an unstable fit) is marked at the edge with its mean instead of squashing the rest
        c = first[f"{col}_mean"].dropna()
        if len(c) and c.iloc[0] != 0:
            lo, hi = sorted([0.0, 2.0 * float(c.iloc[0])])
            ax.set_ylim(lo, hi)
            for j, sigma in enumerate(sigmas):
                g = first[first["sigma"] == sigma].set_index("method").reindex(methods)
                for k, v in enumerate(g[f"{col}_mean"]):
                    if np.isfinite(v) and not lo <= v <= hi:
                        ax.annotate(f"off scale: {v:.3g}", (k, hi if v > hi else lo), fontsize=6,
                                    ha="center", va="top" if v > hi else "bottom",
                                    xytext=(0, (-4 if v > hi else 4) - 8 * j),
                                    textcoords="offset points")
        if col == "gain" and np.isfinite(first["secant_gain"].iloc[0]):
            ax.axhline(first["secant_gain"].iloc[0], color="k", lw=0.8, ls=":", label="secant gain")
        ax.set_xticks(np.arange(len(methods)))
        ax.set_xticklabels([m.split(" (")[0] if m.startswith(("modified", "standard")) else m
                            for m in methods], rotation=30, ha="right", fontsize=7)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{sc.name}: estimation {int(first['estimation'].iloc[0])}, mean ± sd over {seeds} seeds",
                 fontsize=9)
    fig.subplots_adjust(left=0.08, right=0.98, top=0.92, bottom=0.38, wspace=0.25)
    fig.savefig(out / "study.png", dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    from .scenario import load_scenario
    ap = argparse.ArgumentParser(prog="python -m pyid study", description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default=None,
                    help="scenario file (default: the repository's scenarios/paper.yaml)")
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--sigma", type=float, nargs="+", default=[0.02, 0.2])
    ap.add_argument("--estimations", type=int, default=1)
    ap.add_argument("--out", help="output folder (default results/study/<scenario name>)")
    args = ap.parse_args(argv)
    if args.scenario is None:
        from .repo import repository
        args.scenario = str(repository("pyid study without a scenario", "name a scenario file")
                            / "scenarios" / "paper.yaml")
    sc = load_scenario(args.scenario)
    out = Path(args.out).expanduser() if args.out else Path("results") / "study" / sc.name
    runs = run_study(sc, args.seeds, args.sigma, args.estimations)
    summary = summarise(runs)
    write(out, sc, runs, summary, args.seeds)
    print((out / "study.md").read_text())
    print(f"study written to {out}/ (study.csv, study_runs.csv, study.md, study.png)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
