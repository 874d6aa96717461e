"""Command line: ``python -m pyid run SCENARIO.yaml`` (more verbs: see --help)."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from .errors import PyidError
from .experiment import run_experiment
from .scenario import load_scenario


def cmd_run(args) -> int:
    sc = load_scenario(args.scenario)
    out = Path(args.out) if args.out else sc.output_dir
    t0 = time.perf_counter()
    results = run_experiment(sc, out, progress=None if not args.quiet else False)
    dt = time.perf_counter() - t0
    for e in results:
        print(f"estimation {e.index}: overshoot {e.overshoot_pct:.2f} %, settling "
              f"{e.settling_time_s:.0f} s, J_delta {e.J.J:.4g} (y {e.J.J_y:.4g}, du {e.J.J_du:.4g}), "
              f"n_R rel {e.identification.iterations[0].n_R_rel:.2e} -> "
              f"{e.identification.iterations[-1].n_R_rel:.2e}")
    print(f"results in {out}/ (report.md, summary.csv, iterations.csv) after {dt:.1f} s")
    return 0


def cmd_bless(args) -> int:
    from .golden import bless
    sc = load_scenario(args.scenario)
    out = Path(args.out) if args.out else sc.output_dir
    run_experiment(sc, out, progress=False)
    g = bless(out, sc.name, args.reason)
    print(f"blessed {sc.name}: {g} (reason recorded in tests/golden/MANIFEST.json)")
    return 0


def cmd_check(args) -> int:
    from .golden import compare
    sc = load_scenario(args.scenario)
    out = Path(args.out) if args.out else sc.output_dir
    if not args.no_run:
        run_experiment(sc, out, progress=False)
    problems = compare(out, sc.name)
    for p in problems:
        print(p, file=sys.stderr)
    print(f"{sc.name}: {'within' if not problems else 'OUTSIDE'} the golden bands")
    return 1 if problems else 0


def cmd_sweep(args) -> int:
    from .sweep import main as sweep_main
    return sweep_main([args.sweep] + (["--workers", str(args.workers)] if args.workers else [])
                      + (["--out", args.out] if args.out else []))


def cmd_bench(args) -> int:
    from .bench import main as bench_main
    bench_main()
    return 0


def cmd_export(args) -> int:
    from .export import export, rebuild_problems
    if args.verify:
        problems = rebuild_problems(args.results_dir)
        for p in problems:
            print(p, file=sys.stderr)
        print(f"{args.results_dir}/controller: {'rebuild reproduces the manifest' if not problems else 'DIFFERS'}")
        return 1 if problems else 0
    out = export(args.results_dir, args.estimation)
    print(f"controller exported to {out}/ (Controller.mo, Controller.fmu, Controller_fmi3.fmu, "
          "controller.json, MANIFEST.json)")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m pyid", description="closed-loop YK identification on FMUs")
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("run", help="run a scenario end to end")
    p.add_argument("scenario")
    p.add_argument("--out", help="output folder (default results/<scenario name>)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(fn=cmd_run)
    p = sub.add_parser("bless", help="run a scenario and make its results the golden ones")
    p.add_argument("scenario")
    p.add_argument("--reason", required=True, help="why the golden results change (recorded)")
    p.add_argument("--out")
    p.set_defaults(fn=cmd_bless)
    p = sub.add_parser("check", help="run a scenario and compare with its golden results")
    p.add_argument("scenario")
    p.add_argument("--out")
    p.add_argument("--no-run", action="store_true", help="compare the existing results folder")
    p.set_defaults(fn=cmd_check)
    p = sub.add_parser("sweep", help="run a robustness sweep file on Dask")
    p.add_argument("sweep")
    p.add_argument("--workers", type=int)
    p.add_argument("--out")
    p.set_defaults(fn=cmd_sweep)
    p = sub.add_parser("bench", help="benchmarks -> results/bench/")
    p.set_defaults(fn=cmd_bench)
    p = sub.add_parser("export", help="export a designed controller as Modelica, FMI 2/3 FMUs and JSON",
                       description="Write RESULTS_DIR/controller/: Controller.mo, Controller.fmu (FMI 2.0 CS), "
                                   "Controller_fmi3.fmu (FMI 3.0 CS), controller.json and MANIFEST.json.")
    p.add_argument("results_dir", help="results folder of a finished run (with controllers.json)")
    p.add_argument("--estimation", type=int, metavar="N",
                   help="N = 1..E: the in-loop controller of estimation N; default E + 1: the controller "
                        "the campaign would apply next, designed from the last identified model")
    p.add_argument("--verify", action="store_true",
                   help="rebuild into a temporary folder and compare with controller/MANIFEST.json")
    p.set_defaults(fn=cmd_export)
    args = ap.parse_args(argv)
    try:
        return args.fn(args)
    except PyidError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code


if __name__ == "__main__":
    sys.exit(main())
