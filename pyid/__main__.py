"""Command line: ``python -m pyid run SCENARIO.yaml`` (more verbs: see --help).

Exit codes (README, "Limits and exit codes"): 0 the command did what was asked; 1 ``check``:
outside the golden bands; 2 an error (one line on stderr: bad input, FMU failure, a results
folder in use ...); 3 the run finished but a set point was never reached (the summary line and
status.txt say where); 130 / 143 stopped by SIGINT / SIGTERM (status.txt: "interrupted at
estimation i, <phase>").
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from contextlib import nullcontext
from pathlib import Path

# One BLAS thread unless the user asks for more: the matrices of a run are small (at most a few
# thousand rows), and on a machine with few cores a second BLAS thread spinning for them costs
# several times the work itself (the sweep's workers do the same, pyid.sweep.WORKER_ENV). Set
# before numpy is imported; the figure and writer child processes inherit it.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from . import interrupt
from .errors import GoalNotReachedError, Interrupted, PyidError

# the experiment's modules (numpy, scipy, pandas, fmpy) are imported by main(), where a Ctrl-C
# during the imports is one line and exit 130 instead of a traceback
run_experiment = ResultWriter = goal_problem = load_scenario = None


#: the phase of a command before its run names its own (reading the scenario, checking the
#: arguments): a signal there stops it with "nothing was written"
STARTING = "command's start"


def _import_toolchain() -> None:
    global run_experiment, ResultWriter, goal_problem, load_scenario
    from .experiment import run_experiment
    from .results import ResultWriter, goal_problem
    from .scenario import load_scenario


def _import_command(command) -> None:
    """A sweep's modules, Dask's among them, in the early phase too (where a signal during the
    imports is held until they are done: raised inside one, it could be swallowed)."""
    if command == ["sweep"]:
        try:
            import dask.distributed  # noqa: F401
            from . import sweep  # noqa: F401
        except ImportError:          # the sweep command says what is missing (exit 2)
            pass


def _run(sc, out: Path, progress, compare_designs: bool = False) -> list:
    """run_experiment on ``out``: it takes the folder (lock) once its preflight is done (bad
    input, found against the FMU, the operating point, the nominal model and the first design,
    leaves the folder as it is), and records every stop from there in status.txt."""
    return run_experiment(sc, out, progress=progress, compare_designs=compare_designs)


def _preflight_phase() -> str:
    from .experiment import PREFLIGHT
    return PREFLIGHT


def _goal(sc, results) -> None:
    missed = [e for e in results if not e.converged]
    if missed:
        raise GoalNotReachedError(f"{sc.source}: {goal_problem(missed, sc)}")


def cmd_run(args) -> int:
    sc = load_scenario(args.scenario)
    out = Path(args.out).expanduser() if args.out else sc.output_dir
    t0 = time.perf_counter()
    results = _run(sc, out, progress=None if not args.quiet else False,
                   compare_designs=args.compare_designs)
    dt = time.perf_counter() - t0
    for e in results:
        print(f"estimation {e.index}: overshoot {e.overshoot_pct:.2f} %, settling "
              f"{e.settling_time_s:.0f} s, J_delta {e.J.J:.4g} (y {e.J.J_y:.4g}, du {e.J.J_du:.4g}), "
              f"n_R rel {e.identification.iterations[0].n_R_rel:.2e} -> "
              f"{e.identification.iterations[-1].n_R_rel:.2e}")
    print(f"results in {out}/ (report.md, summary.csv, iterations.csv) after {dt:.1f} s")
    _goal(sc, results)
    return 0


def cmd_bless(args) -> int:
    from .golden import bless, golden_dir
    sc = load_scenario(args.scenario)
    out = Path(args.out).expanduser() if args.out else sc.output_dir
    gdir = golden_dir(args.golden)         # before the run: an installed package has none
    _goal(sc, _run(sc, out, progress=False))
    g = bless(out, sc.name, args.reason, golden=gdir)
    print(f"blessed {sc.name}: {g} (reason recorded in {gdir / 'MANIFEST.json'})")
    return 0


def cmd_check(args) -> int:
    from .errors import GoldenError
    from .golden import _run_status, compare, golden_dir
    sc = load_scenario(args.scenario)
    out = Path(args.out).expanduser() if args.out else sc.output_dir
    gdir = golden_dir(args.golden)
    if not (gdir / sc.name).is_dir():
        golden = f" --golden {args.golden}" if args.golden else ""
        raise GoldenError(f"no golden result for scenario '{sc.name}' in {gdir} (bless one first: "
                          f"python -m pyid bless {args.scenario}{golden} --reason \"...\"; in the "
                          f"repository: make bless S={args.scenario} REASON=\"...\")")
    if not args.no_run:
        _run(sc, out, progress=False)
    elif not out.is_dir():          # nothing to compare: bad input (2), not a result outside the bands (1)
        raise GoldenError(f"--no-run: no results folder {out} to compare (run `pyid check "
                          f"{args.scenario}` without --no-run, or give the run's folder with --out)")
    else:                           # a run that did not finish is no result to compare either
        status = _run_status(out)
        if not status.startswith("finished"):
            raise GoldenError(f"--no-run: the run in {out} did not finish (status.txt: "
                              f"{status.splitlines()[0] if status else 'none'}); run `pyid check "
                              f"{args.scenario}` without --no-run")
    problems = compare(out, sc.name, golden=gdir)
    for p in problems:
        print(p, file=sys.stderr)
    print(f"{sc.name}: {'within' if not problems else 'OUTSIDE'} the golden bands")
    return 1 if problems else 0


def cmd_sweep(args) -> int:
    from .sweep import main as sweep_main
    return sweep_main([args.sweep] + (["--workers", str(args.workers)] if args.workers is not None else [])
                      + (["--out", args.out] if args.out else []) + (["--resume"] if args.resume else [])
                      + ({True: ["--progress"], False: ["--no-progress"]}.get(args.progress, [])))


def cmd_study(args) -> int:
    from .study import main as study_main
    return study_main(([args.scenario] if args.scenario else []) + ["--seeds", str(args.seeds), "--estimations", str(args.estimations),
                       "--sigma", *map(str, args.sigma)] + (["--out", args.out] if args.out else []))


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


class _Tolerant:
    """A standard stream whose write and flush failures (a full disk, a closed pipe) are not
    raised: the command's outcome, recorded in its results folder and its exit code, does not
    depend on whether its messages could be shown (the command line's own process only)."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text):
        try:
            return self._stream.write(text)
        except (OSError, ValueError):
            return len(text)

    def flush(self):
        try:
            self._stream.flush()
        except (OSError, ValueError):
            pass

    def __getattr__(self, name):
        return getattr(self._stream, name)


def problem_lines(text: str) -> list[str]:
    """The lines of an error message, one per problem: a line break inside brackets (numpy
    prints a long array over several lines) does not start a new problem."""
    out, buf, depth = [], [], 0
    for line in text.splitlines():
        buf.append(line.strip() if buf else line.rstrip())
        depth += sum(line.count(c) for c in "[(") - sum(line.count(c) for c in "])")
        if depth <= 0:
            out.append(" ".join(buf))
            buf, depth = [], 0
    if buf:
        out.append(" ".join(buf))
    return [x for x in out if x.strip()]


def main(argv=None) -> int:
    """The ``pyid`` command (see ``pyid --help``); returns the exit code."""
    if argv is None:
        for name in ("stdout", "stderr"):
            stream = getattr(sys, name)
            if stream is not None and not isinstance(stream, _Tolerant):
                setattr(sys, name, _Tolerant(stream))
    args = sys.argv[1:] if argv is None else list(argv)
    prestarted = args[:1] in (["run"], ["bless"], ["check"]) and "--no-run" not in args
    early = {"sig": "SIGINT", "phase": "imports"}
    old_handlers = _early_signals(early)
    rc = None
    try:
        if prestarted:
            from .figures import prestart      # matplotlib's import overlaps ours
            prestart()
        _import_toolchain()
        _import_command(args[:1])
        if early.get("held"):                  # came during an import: stop now
            raise KeyboardInterrupt
        # the early handler stays until the command installs its own: in between (the
        # arguments parsed), a SIGTERM ended the process silently under Python's default (a
        # probe's find); a command without its own handling gets the defaults back there
        early.update(phase="command", old=old_handlers)
        rc = _main(argv, early)
        if argv is None:         # the command is complete, its status written: nothing to stop
            interrupt.ignore()   # (only the process's own command line: a caller of
            _end_now(rc)         # main([...]) keeps its handlers, and its interpreter)
            if sys.flags.inspect:            # python -i: the prompt comes next, and its Ctrl-C
                _default_signals()
        return rc
    except (KeyboardInterrupt, ImportError) as exc:   # outside the command's own handling
        # a signal inside a C extension's initialisation surfaces as an ImportError
        # ("initialization failed") raised from the KeyboardInterrupt (or Interrupted)
        cause = exc if isinstance(exc, KeyboardInterrupt) else _interruption(exc)
        if cause is None:
            raise
        # before the command began (its imports, or its arguments read): nothing was written
        if early["phase"] not in ("imports", "command") or isinstance(cause, Interrupted):
            if argv is None:
                interrupt.ignore()
            if isinstance(cause, Interrupted):   # the command's own stop, inside an import
                print(f"stopped: {cause}", file=sys.stderr)
                return cause.exit_code
            if rc is not None:           # after the command had ended: its outcome stands
                return rc
            print("stopped: interrupted (SIGINT)", file=sys.stderr)
            return 130
        print(_not_started(early["sig"]), file=sys.stderr)
        code = 143 if early["sig"] == "SIGTERM" else 130
        if argv is not None:     # a program's call (a notebook): its process goes on
            return code
        _flush_std()
        # an interrupt inside an import can leave CPython's "unhandled KeyboardInterrupt" flag set,
        # and the interpreter would then end itself by SIGINT (exit -2) despite this handler
        _end_figure_child()
        os._exit(code)
    finally:
        if early["phase"] != "own":            # the early handler still in place: a caller
            _restore_signals(old_handlers)     # of main([...]) gets its handlers back
        if prestarted:
            _end_figure_child()


def _not_started(signame: str) -> str:
    """stderr's line for a signal that stopped the command before its run began."""
    return f"stopped: interrupted ({signame}) before the run started; nothing was written"


def _end_now(rc: int) -> None:
    """End the command line's process now with exit code ``rc``, skipping the interpreter's
    shutdown (0.1 s of module and object teardown with numpy, scipy and fmpy loaded): the exit
    functions run (the figure and writer children are ended, logging flushed) and the standard
    streams are flushed after them, as at a normal exit; every file of the run is closed by
    then. Only when this process is the ``pyid`` command and nothing else could still need the
    interpreter: not when the command runs under another program's main (``python -m cProfile
    -m pyid``, trace), a debugger is loaded (pdb, debugpy), a tracer or profiler is set,
    ``python -i`` (its prompt gets Python's default signal handling back), or another non-daemon
    thread is alive; then the normal exit happens instead. A standard stream that is closed
    (None) or cannot be flushed (a closed pipe) is left as it is."""
    import atexit
    import threading
    top = sys.modules.get("__main__")
    if (getattr(top, "main", None) is not main or sys.gettrace() is not None
            or sys.getprofile() is not None or sys.flags.inspect
            or any(m in sys.modules for m in ("bdb", "pydevd", "debugpy"))   # a debugger
            or any(t is not threading.current_thread() and t.is_alive() and not t.daemon
                   for t in threading.enumerate())):
        return
    atexit._run_exitfuncs()
    _flush_std()
    os._exit(rc)


def _default_signals() -> None:
    """SIGINT raises KeyboardInterrupt again and SIGTERM ends the process (Python's defaults)."""
    import signal
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _flush_std() -> None:
    """Flush stdout and stderr; a stream that is closed (None when the file descriptor was closed
    at start) or whose flush fails (a closed pipe) is skipped."""
    for f in (sys.stdout, sys.stderr):
        try:
            if f is not None:
                f.flush()
        except Exception:
            pass


def _interruption(exc: BaseException):
    """The KeyboardInterrupt or Interrupted in ``exc``'s chain of causes, or None."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, (KeyboardInterrupt, Interrupted)):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def _early_signals(early: dict):
    """SIGINT and SIGTERM during the imports stop the command with one line (exit 130 / 143),
    not silently. A signal that comes while a module is being imported is held and raised once
    the imports are done (``early["held"]``): raised inside an import it can be swallowed (an
    extension's initialisation turns it into an ImportError, which the optional imports of the
    standard library and others catch), and the Ctrl-C would be lost. Returns the previous
    handlers (None outside the main thread)."""
    import signal
    import threading
    if threading.current_thread() is not threading.main_thread():
        return None

    base = interrupt.import_depth(sys._getframe(1))     # main() itself may run in an import

    def handler(signum, frame):
        if early["phase"] == "done":          # the command's outcome is recorded
            return
        early["sig"] = signal.Signals(signum).name
        if interrupt.in_import(frame, base):
            early["held"] = True
            return
        raise KeyboardInterrupt
    return {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}


def _restore_signals(old) -> None:
    if old is not None:
        import signal
        for s, h in old.items():
            signal.signal(s, h)


def _end_figure_child() -> None:
    """End the prestarted figure child when no run took it over (an error before the run)."""
    figures = sys.modules.get("pyid.figures")
    if figures is not None:
        figures.end_prestarted()


def _main(argv=None, early=None) -> int:
    """The command of ``argv``. ``early``: main()'s state of its early signal handler, which is
    in place until the command installs its own handling (``phase`` "command"); then "done"
    once the command has ended (a signal changes nothing), or "own" for a command without any
    handling of its own (study, bench: Python's defaults)."""
    early = early if early is not None else {"phase": "own"}
    ap = argparse.ArgumentParser(prog="pyid", description="closed-loop YK identification on FMUs")
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("run", help="run a scenario end to end")
    p.add_argument("scenario")
    p.add_argument("--out", help="output folder (default: the scenario's output.dir, else "
                                 "results/<scenario name> in the working directory)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--compare-designs", action="store_true",
                   help="design a controller from every model of the comparison table (slower)")
    p.set_defaults(fn=cmd_run)
    p = sub.add_parser("bless", help="run a scenario and make its results the golden ones")
    p.add_argument("scenario")
    p.add_argument("--reason", required=True, help="why the golden results change (recorded)")
    p.add_argument("--out", help="results folder of the run (default: the scenario's output.dir, "
                                 "else results/<scenario name>)")
    p.add_argument("--golden", help="golden folder (default: the repository's tests/golden)")
    p.set_defaults(fn=cmd_bless)
    p = sub.add_parser("check", help="run a scenario and compare with its golden results")
    p.add_argument("scenario")
    p.add_argument("--out", help="results folder of the run (default: the scenario's output.dir, "
                                 "else results/<scenario name>)")
    p.add_argument("--no-run", action="store_true", help="compare the existing results folder")
    p.add_argument("--golden", help="golden folder (default: the repository's tests/golden)")
    p.set_defaults(fn=cmd_check)
    p = sub.add_parser("sweep", help="run a robustness sweep file on Dask")
    p.add_argument("sweep")
    p.add_argument("--workers", type=int, help="local worker processes (default: the sweep file's)")
    p.add_argument("--out")
    p.add_argument("--resume", action="store_true", help="skip variants whose JSON is complete")
    p.add_argument("--progress", dest="progress", action="store_true", default=None)
    p.add_argument("--no-progress", dest="progress", action="store_false")
    p.set_defaults(fn=cmd_sweep)
    p = sub.add_parser("study", help="bias study of every identification method over noise seeds")
    p.add_argument("scenario", nargs="?", default=None,
                   help="scenario file (default: the repository's scenarios/paper.yaml)")
    p.add_argument("--seeds", type=int, default=50)
    p.add_argument("--sigma", type=float, nargs="+", default=[0.02, 0.2], help="noise levels (K)")
    p.add_argument("--estimations", type=int, default=1, help="records per run (the first N)")
    p.add_argument("--out", help="output folder (default results/study/<scenario name>)")
    p.set_defaults(fn=cmd_study)
    p = sub.add_parser("bench", help="benchmarks -> results/bench/")
    p.set_defaults(fn=cmd_bench)
    p = sub.add_parser("export", help="export a designed controller as Modelica, FMI 2/3 FMUs and JSON",
                       description="Write RESULTS_DIR/controller/: Controller.mo, Controller.fmu (FMI 2.0 CS), "
                                   "Controller_fmi3.fmu (FMI 3.0 CS), controller.json and MANIFEST.json.")
    p.add_argument("results_dir", help="results folder of a finished run (with controllers.json)")
    p.add_argument("--estimation", type=int, metavar="N",
                   help="N = 1..E: the in-loop controller of estimation N; default E + 1: the controller "
                        "the campaign would apply next (the redesign rule's choice: a design from the last "
                        "identified model, or an earlier controller kept; controller.json says which)")
    p.add_argument("--verify", action="store_true",
                   help="rebuild into a temporary folder and compare with controller/MANIFEST.json")
    p.set_defaults(fn=cmd_export)
    args = ap.parse_args(argv)
    # run, bless, check: a signal becomes a recorded stop (sweep and bench keep their own);
    # export: its temporary folder is removed
    guard = (interrupt.handle_signals() if args.cmd in ("run", "bless", "check", "export")
             else nullcontext())
    import warnings                   # a warning is one line, as an error: "warning: ..."
    fmt, warnings.formatwarning = warnings.formatwarning, lambda msg, *a, **k: f"warning: {msg}\n"
    if early.get("held"):             # came inside an import of the arguments' reading
        raise KeyboardInterrupt
    if args.cmd in ("study", "bench") and early["phase"] == "command":   # no handling of their
        _restore_signals(early.get("old"))     # own: Python's defaults (a sweep installs its own)
        early["phase"] = "own"
    try:
        try:
            with guard:
                interrupt.phase(0, STARTING)  # until a run names its own phases (the preflight first)
                rc = args.fn(args)
                if argv is None:              # the process's own command line: it ends right after,
                    interrupt.ignore_on_exit()    # and a signal from here on changes nothing
                return rc
        finally:
            if early["phase"] == "command":   # the guard gave the early handler back: the
                early["phase"] = "done"       # outcome is what the command says
    except PyidError as exc:
        text = getattr(exc, "where", None) or str(exc)     # a run's failure: with its estimation
        if getattr(exc, "where", None) and getattr(args, "scenario", None):   # and its scenario,
            text = f"{args.scenario}: {text}"              # as the input errors name their file
        for line in problem_lines(text) or [type(exc).__name__]:   # several problems: one line each
            print(f"error: {line}", file=sys.stderr)
        return exc.exit_code
    except Warning as exc:            # a warnings filter "error" (PYTHONWARNINGS, -W): one line
        print(f"error: {exc} (a warning that a warnings filter made an error)", file=sys.stderr)
        return 2
    except Interrupted as exc:
        if args.cmd == "export":      # no run phase: the export's folder is as it was
            print(f"stopped: interrupted ({exc.signame}); {args.results_dir}/controller is as it was "
                  "before the export", file=sys.stderr)
        elif exc.where.startswith(f"the {STARTING},"):    # reading the scenario: nothing begun
            print(_not_started(exc.signame), file=sys.stderr)
        elif exc.where.startswith(f"the {_preflight_phase()}"):   # no folder taken
            print(f"stopped: interrupted ({exc.signame}) in the run's preflight, before it took its "
                  "results folder; nothing was written", file=sys.stderr)
        else:
            print(f"stopped: {exc}", file=sys.stderr)
        return exc.exit_code
    finally:
        warnings.formatwarning = fmt


if __name__ == "__main__":
    sys.exit(main())
