"""Streaming result files of an experiment: written as the run goes, never only at the end.

results/<scenario>/
  status.txt                         running / finished / failed: where and why
  estimation_<i>/plant_loop.csv      streamed during the co-simulation (FMU loop)
  estimation_<i>/model_loop.csv      C_i with the model it was designed for
  summary.csv                        one row per estimation, appended when it ends
  iterations.csv                     one row per (estimation, iteration), appended likewise
  comparison.csv                     every estimation's comparison table, after the last record
  figures, report.md                 as the run goes and at the end (pyid.figures, pyid.report)
  .lock                              PID of the run that owns the folder (removed at its end)
  .pyid-results                      marks a folder this toolchain may clean
Polynomials are space-separated coefficients, highest power first. Columns of the series:
plant_loop.csv and reference_response.csv have ``y``, ``u`` absolute and ``r``, ``y_meas``
(what the controller sees), ``y_dev``, ``u_dev`` as deviations from the operating point;
model_loop.csv has ``r``, ``y``, ``u`` absolute and ``y_dev``, ``u_dev`` as deviations.

One run at a time owns a results folder: :meth:`ResultWriter.open` holds an exclusive flock on
the lock file for the whole run (the file names the holder's PID); a second run stops at once
with :class:`ResultsLockedError` naming that PID, and a lock left by a dead process (the kernel
released its flock) is taken over with a note. The folder is then emptied of
everything of the previous run (only inside the folder; a symlink in it is removed, never
followed), so no stale file survives a rerun. A folder that is not empty and is not a pyid
results folder is refused rather than cleaned.

A :class:`ResultWriter` subclass gets each estimation in :meth:`ResultWriter.estimation` with
an empty ``comparison``; the comparison tables come after the last record, one
:meth:`ResultWriter.comparison` call per estimation, in order.
"""
from __future__ import annotations

import csv
import fcntl
import os
import re
import socket
import sys
import time
from pathlib import Path

import numpy as np

from . import interrupt
from .errors import ResultsError, ResultsLockedError

__all__ = ["ResultWriter", "fmt_poly", "parse_poly", "SUMMARY_COLUMNS", "ITERATION_COLUMNS",
           "ResultsError", "ResultsLockedError", "LOCK_NAME", "MARKER_NAME", "results_error"]

LOCK_NAME = ".lock"
MARKER_NAME = ".pyid-results"
_STATUS_WORDS = ("running", "finished", "failed", "interrupted")

SUMMARY_COLUMNS = ["estimation", "overshoot_pct", "settling_time_s", "settling_time_5pct_s",
                   "J_delta", "J_delta_y", "J_delta_du", "mu", "phi",
                   "J_delta_common", "J_delta_common_y", "J_delta_common_du", "mu_common",
                   "phi_common", "model_num", "model_den", "design_model_num",
                   "design_model_den", "controller_num", "controller_den", "m1", "m2",
                   "y_loop_gap_rms", "nR_rel_first", "nR_rel_last", "iterations", "stopped_early",
                   "identification_converged", "plant_loop_tail_error", "record_tail_error",
                   "plant_loop_converged", "predicted_overshoot_pct", "predicted_settling_time_s", "y0", "start_settled_s", "start_method",
                   "steps_settled", "validated_overshoot_pct", "validated_settling_time_s",
                   "predicted_J_delta_common", "robustness", "kept_from", "redesign_reason",
                   "validation_model_num", "validation_model_den", "validation_rms",
                   "model_open_loop_rms", "validation_reference_rms", "validation_problem"]
STEP_COLUMNS = ["estimation", "step", "time_s", "r_from", "r_to", "overshoot_pct", "settling_time_s",
                "settled"]
COMPARISON_COLUMNS = ["estimation", "scheme", "order_before_reduction", "model_num", "model_den",
                      "loop_gap_rms", "gain", "tau_s", "gain_error_pct", "predicted_overshoot_pct",
                      "predicted_settling_time_s", "achieved_overshoot_pct",
                      "achieved_settling_time_s", "secant_gain", "note"]   # rows: pyid.comparison.ComparisonRow
ITERATION_COLUMNS = ["estimation", "iteration", "nR", "nR_rel", "model_num", "model_den", "m3m4",
                     "damping", "excitation"]


def fmt_float(x: float) -> str:
    return "inf" if x == float("inf") else f"{x:.10g}"


def fmt_poly(p) -> str:
    return " ".join(fmt_float(float(c)) for c in np.atleast_1d(p))


def parse_poly(text: str) -> np.ndarray:
    return np.array([float(c) for c in str(text).split()])


#: how the JSON files of the toolchain write numbers that are not finite (json.dumps would write
#: NaN / Infinity, which strict parsers, JavaScript's JSON.parse among them, refuse)
NON_FINITE = {"nan": float("nan"), "inf": float("inf"), "-inf": float("-inf")}


def _strict(x):
    if isinstance(x, dict):
        return {k: _strict(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_strict(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return x if np.isfinite(x) else ("nan" if x != x else ("inf" if x > 0 else "-inf"))
    return x


def json_text(obj, **kw) -> str:
    """Strict JSON (RFC 8259) of ``obj``: a number that is not finite is written as the string
    "nan", "inf" or "-inf" (:data:`NON_FINITE`), numpy scalars as numbers; ``kw`` as json.dumps."""
    import json
    return json.dumps(_strict(obj), allow_nan=False, **kw)


def json_numbers(obj):
    """``obj`` read from :func:`json_text` with the strings "nan", "inf", "-inf" made numbers
    again."""
    if isinstance(obj, dict):
        return {k: json_numbers(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [json_numbers(v) for v in obj]
    if isinstance(obj, str) and obj in NON_FINITE:
        return NON_FINITE[obj]
    return obj


#: what a run writes at the top of its folder; anything else there is the user's and is never
#: removed (a folder holding such files is refused)
RESULT_FILES = {"status.txt", ".status.txt.tmp", "summary.csv", "iterations.csv", "comparison.csv",
                "steps.csv", "controllers.json", "report.md", MARKER_NAME, LOCK_NAME}
# the figures of a run (report.py, figures.py), or one being written
# (names exactly as written: an index without leading zeros, ASCII digits, \Z not $, which
# also matches before a final newline)
_INDEX = r"[1-9][0-9]*"
_RESULT_FIGURES = re.compile(rf"\A(\.)?(J_delta|campaign|nR_iterations|estimation_{_INDEX}_loops)\.png(?(1)\.tmp)\Z")
#: what a run writes into estimation_<i>/, and `pyid export` into controller/ (pyid.export)
ESTIMATION_FILES = frozenset({"plant_loop.csv", "model_loop.csv", "reference_response.csv"})
CONTROLLER_FILES = frozenset({"Controller.mo", "controller.json", "MANIFEST.json", "Controller.fmu",
                              "Controller_fmi3.fmu"})
_RESULT_DIRS = {re.compile(rf"\Aestimation_{_INDEX}\Z"): ESTIMATION_FILES,
                re.compile(r"\Acontroller\Z"): CONTROLLER_FILES,
                # an export being written, or one killed while it was (pyid.export.export: the
                # 8 characters tempfile.mkdtemp adds; a user's .controller-backup is the user's)
                re.compile(r"\A\.controller-[a-z0-9_]{8}\Z"): CONTROLLER_FILES}


def _owned_dir(name: str):
    """The files a run or an export writes into the results' sub-folder ``name`` (None: no
    sub-folder of theirs)."""
    return next((files for pat, files in _RESULT_DIRS.items() if pat.match(name)), None)


def _own_files(e: os.DirEntry):
    """The names a run or export writes into the sub-folder entry ``e`` (None: ``e`` is not a
    folder of theirs, a symbolic link included)."""
    return None if e.is_symlink() or not e.is_dir() else _owned_dir(e.name)


def _own_file(e: os.DirEntry) -> bool:
    """``e`` is a file a run writes at the top of its folder (not a symbolic link)."""
    return not e.is_symlink() and e.is_file() and (e.name in RESULT_FILES or bool(_RESULT_FIGURES.match(e.name)))


def foreign_files(folder, files) -> list[str]:
    """The entries of ``folder`` that are not plain files named in ``files`` (the user's),
    sorted."""
    return sorted(f.name for f in os.scandir(folder)
                  if f.is_symlink() or not f.is_file() or f.name not in files)


def _foreign_entries(d: Path) -> list[str]:
    """Entries of d, and of its sub-folders that a run writes, that no run or export writes
    (the user's files), sorted; those inside a sub-folder as "estimation_1/notes.txt"."""
    out = []
    for e in os.scandir(d):
        files = _own_files(e)
        if files is not None:
            out += [f"{e.name}/{n}" for n in foreign_files(e.path, files)]
        elif not _own_file(e):
            out.append(e.name)
    return sorted(out)


def _is_results_folder(d: Path) -> bool:
    """Empty, or written by this toolchain (marker file, or a status.txt of ours) and holding
    nothing but what a run writes."""
    entries = [e.name for e in d.iterdir() if e.name != LOCK_NAME]
    if not entries:
        return True
    if _foreign_entries(d):
        return False
    if MARKER_NAME in entries:
        return True
    st = d / "status.txt"
    if "status.txt" in entries and st.is_file() and not st.is_symlink():
        try:
            return st.read_text(errors="replace").startswith(_STATUS_WORDS)
        except OSError:
            return False
    return False


class ResultWriter:
    """Writes one run's results folder; owns it (lock file) from :meth:`open` to :meth:`close`.

    Parameters
    ----------
    out_dir : Path
        The results folder (a symlink is resolved: the folder it points to is the one owned).
    scenario : Scenario
        The scenario of the run (name, output options).
    series : bool, optional
        Write the time series (estimation_<i>/plant_loop.csv, model_loop.csv); default True.
        A sweep's variant, whose folder is removed at its end, writes the tables only.
    """

    def __init__(self, out_dir: Path, scenario, series: bool = True):
        self.series = bool(series)
        self.requested = Path(out_dir).expanduser()      # "~/x": the home folder's, as on the command line
        self.dir = self.requested
        self.scenario = scenario
        self._locked = False
        self._opened_by_start = False
        self.final = None              # the last terminal status written (finished/failed/...)
        self.notes: list[str] = []
        self.stopped = None            # estimations: auto -- why the campaign stopped
        self._figures = None           # pyid.figures.FigureWorker while the run writes figures
        self._drawn = set()            # estimations whose loop figure was sent (figures())

    # -- ownership -------------------------------------------------------------------------------
    def open(self) -> "ResultWriter":
        """Take the folder: check it, lock it (PID), empty it of the previous run. Idempotent."""
        if self._locked:
            return self
        req = self.requested
        if req.exists() and not req.is_dir():
            raise ResultsError(f"output folder {req} exists and is not a folder")
        d = req.resolve()
        outer = next((a for a in d.parents if (a / MARKER_NAME).is_file()), None)
        if outer is not None:       # the outer run's next run would remove this one's files
            raise ResultsError(f"output folder {req} is inside the pyid results folder {outer}: "
                               "choose a folder outside it (nothing was changed)")
        try:
            if d.is_dir() and not _is_results_folder(d):
                foreign = _foreign_entries(d)
                held = (f"holds files pyid did not write ({', '.join(foreign[:3])}"
                        f"{', ...' if len(foreign) > 3 else ''}): move them or" if foreign
                        else "is not empty and is not a pyid results folder:")
                raise ResultsError(f"output folder {req} {held} choose a new or empty folder "
                                   "(nothing was changed)")
            d.mkdir(parents=True, exist_ok=True)
            self.dir = d
            self._lock()              # a run holding the folder stops us here, before any change
            (d / MARKER_NAME).write_text("results folder written by pyid; the next run replaces "
                                         "what pyid wrote here, and refuses the folder while it "
                                         "holds anything else\n")
            self._clean()
        except OSError as exc:
            self._unlock()
            raise ResultsError(f"output folder {req}: cannot write: {exc.strerror or exc}") from None
        except BaseException:          # an interruption while taking the folder: give it back
            self._unlock()
            raise
        self._status(f"running: scenario {self.scenario.name}, {interrupt.where()}")
        return self

    def _lock(self) -> None:
        """Hold an exclusive ``flock`` on ``.lock`` for the whole run and write our PID into it.

        The kernel drops the flock when the process dies, so a lock left by a dead run (or a
        killed one) is free to take: that is the stale case, reported with a note. The PID in
        the file only names the holder in the message of a run that is refused."""
        lock = self.dir / LOCK_NAME
        for _ in range(20):
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _holder(fd)
                os.close(fd)
                who = (f"PID {holder[0]}" + (f" on {holder[1]}" if len(holder) > 1
                                             and holder[1] != socket.gethostname() else "")
                       if holder else "another process")
                raise ResultsLockedError(f"output folder {self.requested} is in use by {who} "
                                         f"(lock file {lock}); wait for that run or choose another "
                                         "output folder") from None
            except BaseException:
                os.close(fd)
                raise
            try:                      # the file may have been removed by its last holder
                same = os.stat(lock).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if not same:
                os.close(fd)
                continue
            self._lock_fd = fd
            self._locked = True
            prev = os.pread(fd, 200, 0).decode(errors="replace").split()
            if prev and prev[0] != str(os.getpid()):
                note = (f"note: {self.requested}: took over the stale lock of PID {prev[0]} "
                        "(that run has ended)")
                print(note, file=sys.stderr)
                self.notes.append(note)
            claim(fd)
            return
        raise ResultsLockedError(f"output folder {self.requested}: could not take the lock file "
                                 f"{lock} (it keeps being replaced)")

    def _unlock(self) -> None:
        if self._locked:
            try:
                (self.dir / LOCK_NAME).unlink()      # while still holding it: no gap
            except OSError:
                pass
            os.close(self._lock_fd)
            self._locked = False

    def _clean(self) -> None:
        """Remove what an earlier run or export wrote into the owned folder (the lock and the
        marker stay): only its files, by name, and its sub-folders once they are empty; the
        folder was refused before if it held anything else (:func:`_foreign_entries`)."""
        for e in os.scandir(self.dir):
            if e.name in (LOCK_NAME, MARKER_NAME):
                continue
            files = _own_files(e)
            if files is not None:
                for f in os.scandir(e.path):
                    if not f.is_symlink() and f.is_file() and f.name in files:
                        os.unlink(f.path)
                try:
                    os.rmdir(e.path)
                except OSError:         # not empty: something came in meanwhile, it stays
                    pass
            elif _own_file(e):
                os.unlink(e.path)

    def close(self) -> None:
        """Give the folder up (remove the lock file). Idempotent."""
        self._stop_figures()
        self._unlock()

    def _stop_figures(self) -> None:
        """Stop the figure worker of a run that ends without its report (failed, interrupted)."""
        if self._figures is not None:
            self._figures.kill()
            self._figures = None

    def __enter__(self):
        return self.open()

    def __exit__(self, et, exc, tb):
        if exc is not None and self.final is None and self._locked:
            if isinstance(exc, (interrupt.Interrupted, KeyboardInterrupt)):
                self.interrupted(exc)
            else:
                self.failed(f"{interrupt.where()}: {exc}")
        self.close()
        return False

    # -- status ----------------------------------------------------------------------------------
    def _status(self, text: str) -> None:
        # one line, as the command line's error: a message with a numpy array in it was wrapped
        # over several lines, and a tool reading the first line got a truncated status
        text = re.sub(r"\s*\n\s*", " ", text.strip())
        tmp = self.dir / ".status.txt.tmp"
        try:
            tmp.write_text(text + "\n")
            os.replace(tmp, self.dir / "status.txt")     # never a half-written status
        except OSError as exc:
            named = OSError(exc.errno, exc.strerror, str(self.dir / "status.txt"))
            raise results_error(named, self.dir) from None

    def _last_status(self, text: str) -> None:
        """The status of a run that is stopping on an error: written if the folder still takes
        it (the error itself is what the caller reports)."""
        try:
            self._status(text)
        except ResultsError:
            pass

    def phase(self, estimation: int, name: str) -> None:
        """Mark the phase (for an interruption's status) and show it in status.txt."""
        interrupt.phase(estimation, name)
        if self._locked:
            self._status(f"running: scenario {self.scenario.name}, {interrupt.where()}")

    def interrupted(self, exc) -> None:
        """Status 'interrupted at estimation i, <phase> (SIGTERM)'; a KeyboardInterrupt (Ctrl-C in
        a notebook, where no handler turns it into :class:`pyid.errors.Interrupted`) is named
        as such."""
        self._stop_figures()
        where, name = ((exc.where, exc.signame) if isinstance(exc, interrupt.Interrupted)
                       else (getattr(exc, "where", None) or interrupt.where(), type(exc).__name__))
        self.final = f"interrupted at {where} ({name})"
        self._last_status(self.final)
        interrupt.settle()

    def start(self, nominal, u_op: float, prep=None) -> None:
        if not self._locked:
            self.open()
            self._opened_by_start = True
        self.prep = prep
        for name, cols in (("summary.csv", SUMMARY_COLUMNS), ("iterations.csv", ITERATION_COLUMNS),
                           ("comparison.csv", COMPARISON_COLUMNS), ("steps.csv", STEP_COLUMNS)):
            with open(self.dir / name, "w", newline="") as f:
                csv.writer(f).writerow(cols)
        self.u_op = u_op
        self.nominal = nominal
        if self.scenario.output.figures and self._figures is None:
            from .figures import FigureWorker     # imports matplotlib while the records run
            self._figures = FigureWorker.start(self.scenario.operating_point.y)
        self._status(f"running: scenario {self.scenario.name}")

    def _estimation_dir(self, i: int) -> Path:
        """estimation_<i>/, made inside the results folder only: a results folder removed during
        the run is an error (exit 2, the file named), never made again (with parents) by a
        recorder."""
        d = self.dir / f"estimation_{i}"
        try:
            d.mkdir(exist_ok=True)
        except OSError as exc:
            raise results_error(exc, self.dir) from None
        return d

    def plant_loop_path(self, i: int, make: bool = True) -> Path | None:
        """Where the recorder streams estimation i's record (None: not written, ``series``);
        ``make``: create estimation_<i>/ (not when only naming the file)."""
        if not self.series:
            return None
        return (self._estimation_dir(i) if make else self.dir / f"estimation_{i}") / "plant_loop.csv"

    def reference_path(self, i: int) -> Path | None:
        """The noise-free twin of record i (the reference response the metrics are taken on);
        None when the series are not written (``series``)."""
        return self._estimation_dir(i) / "reference_response.csv" if self.series else None

    def model_loop(self, i: int, ml) -> None:
        if not self.series:
            return
        y_op = self.scenario.operating_point.y
        cols = {"t": ml.t, "r": ml.r + y_op, "y": ml.y + y_op, "y_dev": ml.y,
                "u": ml.u + self.u_op, "u_dev": ml.u}
        path = self.dir / f"estimation_{i}" / "model_loop.csv"
        arrays = [np.asarray(v, float) for v in cols.values()]
        if all(np.isfinite(v).all() for v in arrays):
            # the text of DataFrame.to_csv(index=False, float_format="%.12g"), four times faster
            fmt = ",".join(["%.12g"] * len(arrays)) + "\n"
            path.write_text(",".join(cols) + "\n"
                            + "".join([fmt % row for row in zip(*(v.tolist() for v in arrays))]))
        else:
            import pandas as pd                 # NaN and inf as DataFrame.to_csv writes them
            pd.DataFrame(cols).to_csv(path, index=False, float_format="%.12g")

    def figures(self, est, last=None) -> None:
        """Draw estimation ``est``'s loop figure now, and with ``last`` (every estimation of the
        run, ``est`` the last) the summary figures: the figures read nothing that comes after
        the identification, so they are drawn while the rest of the estimation is computed.
        :meth:`estimation` draws the loop figure of an estimation not given here."""
        self._drawn.add(est.index)
        if self._figures is not None:
            self._figures.loop(self.dir, est, self.u_op, self.scenario)
            if last is not None:
                self._figures.summary(self.dir, last)

    def estimation(self, est) -> None:
        with interrupt.deferred():    # an estimation's rows land in all its files or in none
            self._estimation(est)
        if self._figures is not None and est.index not in self._drawn:
            self._figures.loop(self.dir, est, self.u_op, self.scenario)

    def _estimation(self, est) -> None:
        it = est.identification.iterations
        Jc = est.J_common or est.J
        row = [est.index, fmt_float(est.overshoot_pct), fmt_float(est.settling_time_s),
               fmt_float(est.settling_time_5pct_s),
               fmt_float(est.J.J), fmt_float(est.J.J_y), fmt_float(est.J.J_du),
               fmt_float(est.J.mu), fmt_float(est.J.phi),
               fmt_float(Jc.J), fmt_float(Jc.J_y), fmt_float(Jc.J_du), fmt_float(Jc.mu),
               fmt_float(Jc.phi),
               fmt_poly(est.model.b), fmt_poly(est.model.a),
               fmt_poly(est.design_model.b), fmt_poly(est.design_model.a),
               fmt_poly(est.controller.q), fmt_poly(est.controller.p),
               fmt_poly(est.controller.m1), fmt_poly(est.controller.m2),
               fmt_float(est.y_loop_gap), fmt_float(it[0].n_R_rel), fmt_float(it[-1].n_R_rel),
               len(it), est.identification.stopped_early,
               est.identification.identification_converged, fmt_float(est.tail_error),
               fmt_float(est.record_tail_error), est.plant_loop_converged,
               fmt_float(est.predicted_overshoot_pct), fmt_float(est.predicted_settling_s),
               fmt_float(est.start.y0) if est.start else "", fmt_float(est.start.settled_s) if est.start else "",
               est.start.how if est.start else "", est.steps_settled]
        d, V = est.design, est.validation
        row += [fmt_float(d.validated_overshoot_pct) if d else "",
                fmt_float(d.validated_settling_s) if d else "",
                fmt_float(d.predicted_J_common) if d else "",
                fmt_float(d.robustness) if d else "", d.kept_from if d else 0,
                d.reason if d else "",
                fmt_poly(V.model.b) if V else "", fmt_poly(V.model.a) if V else "",
                fmt_float(V.rms) if V else "", fmt_float(V.rms_design) if V else "",
                fmt_float(V.rms_reference) if V else "", V.problem if V else ""]
        with open(self.dir / "summary.csv", "a", newline="") as f:
            csv.writer(f).writerow(row)
        with open(self.dir / "iterations.csv", "a", newline="") as f:
            w = csv.writer(f)
            for x in it:
                w.writerow([est.index, x.index, fmt_poly(x.n_R), fmt_float(x.n_R_rel),
                            fmt_poly(x.model.b), fmt_poly(x.model.a), fmt_poly(x.m3m4),
                            fmt_float(x.damping), fmt_float(x.excitation)])
        if est.comparison:
            self._comparison(est)
        y_op = self.scenario.operating_point.y
        with open(self.dir / "steps.csv", "a", newline="") as f:
            w = csv.writer(f)
            for j, m in enumerate(est.steps, 1):
                w.writerow([est.index, j, fmt_float(m.step.time), fmt_float(m.step.r_from + y_op),
                            fmt_float(m.step.r_to + y_op), fmt_float(m.overshoot_pct),
                            fmt_float(m.settling_time_s), m.reached])
        self._status(f"running: scenario {self.scenario.name}, estimation {est.index} written")

    def comparison(self, est) -> None:
        """Append estimation ``est``'s comparison table to comparison.csv (the experiment computes
        the tables after the records, while the figures are drawn; :meth:`estimation` writes the
        table of an estimation that has it already)."""
        with interrupt.deferred():    # a table lands whole or not at all
            self._comparison(est)

    def _comparison(self, est) -> None:
        with open(self.dir / "comparison.csv", "a", newline="") as f:
            w = csv.writer(f)
            for c in est.comparison:
                m = c.model
                w.writerow([est.index, c.scheme, c.order, fmt_poly(m.b) if m else "",
                            fmt_poly(m.a) if m else "", fmt_float(c.loop_gap)]
                           + [fmt_float(x) for x in (c.gain, c.tau, c.gain_error_pct,
                                                     c.predicted_overshoot_pct, c.predicted_settling_s,
                                                     c.achieved_overshoot_pct, c.achieved_settling_s,
                                                     c.secant_gain)]
                           + [c.note])

    def failed(self, message: str) -> None:
        self._stop_figures()
        self.final = f"failed: {message}"
        self._last_status(self.final)
        interrupt.settle()               # the outcome is recorded: a later signal changes nothing
        if self._opened_by_start:
            self.close()

    def _check_complete(self, results) -> None:
        """ResultsError unless the folder still holds what the run wrote (someone removed files
        from it while it ran: the run must not end as 'finished' with them gone)."""
        want = [MARKER_NAME, "summary.csv", "iterations.csv", "comparison.csv", "steps.csv"]
        if self.series:
            want += [f"estimation_{e.index}/plant_loop.csv" for e in results]
        missing = [w for w in want if not (self.dir / w).exists()]
        if missing:
            raise ResultsError(f"{self.dir}: {', '.join(missing[:3])}{' ...' if len(missing) > 3 else ''} "
                               "removed while the run wrote the folder: the results are incomplete")

    def finish(self, results) -> None:
        from .report import write_report
        if self.scenario.output.figures:
            self.phase(len(results), "report")
            figures, self._figures = self._figures, None
            try:
                write_report(self.dir, self.scenario, results, self.nominal, self.u_op,
                             getattr(self, "prep", None), figures=figures, stopped=self.stopped)
            finally:
                if figures is not None:
                    figures.kill()        # no-op after finish; stops it if the report failed
        self._check_complete(results)
        missed = [e for e in results if not e.converged]
        text = f"finished: scenario {self.scenario.name}, {len(results)} estimations"
        if self.stopped:
            text += f" (estimations: auto; stopped: {self.stopped})"
        if missed:
            text += "; " + goal_problem(missed, self.scenario)
        with interrupt.deferred(raise_after=False):   # recorded, or not at all: a signal from
            self._status(text)                        # here on changes nothing (the command
            self.final = text                         # exits with this outcome's code)
            interrupt.settle()
        if self._opened_by_start:
            self.close()


def results_error(exc: OSError, folder: Path) -> ResultsError | OSError:
    """A ResultsError for an OSError on a file of the results folder (the folder removed during
    the run, a full disk, permissions), naming the file; any other OSError as it is."""
    folder = Path(folder)
    name = getattr(exc, "filename", None)
    try:
        rel = Path(os.path.abspath(name)).relative_to(os.path.abspath(folder)) if name else None
    except ValueError:
        rel = None
    if rel is None:
        return exc
    gone = "" if folder.is_dir() else " (the results folder is gone: removed during the run?)"
    return ResultsError(f"{folder}: cannot write {rel}: {exc.strerror or exc}{gone}")


def goal_problem(missed, scenario) -> str:
    """One line saying which estimations did not reach their set point and by how much: with
    measurement noise, the tail error of the noise-free reference and of the noisy record of
    each; the share of the last set-point step that the check allows, and that step."""
    from .metrics import tail_step
    sp = scenario.setpoint[-1].value
    steps = [m.step for m in missed[0].steps]
    noisy = any(e.reference_record is not None for e in missed)
    parts = [f"{e.index} (tail error {e.tail_error:.3g} noise-free, {e.record_tail_error:.3g} in the noisy record)"
             if noisy else f"{e.index} (tail error {e.tail_error:.3g})" for e in missed]
    which = "the last set-point step" if len(steps) > 1 else "the set-point step"
    return (f"set point {sp:g} not reached in estimation {', '.join(parts)}: the plant loop's "
            f"error over the last fifth of the record stays above "
            f"{int(100 * missed[0].CONVERGED_SHARE)} % of {which} ({tail_step(steps):g})")


def claim(fd: int) -> None:
    """Write "PID host" into a lock file whose flock this process holds: in one write, then the
    old line's rest is cut, so a refused process never reads an empty file (see :func:`_holder`)."""
    me = f"{os.getpid()} {socket.gethostname()}\n".encode()
    os.pwrite(fd, me, 0)
    os.ftruncate(fd, len(me))


def _holder(fd: int, wait: float = 0.5) -> list:
    """The [PID, host] a folder's lock file names, read through ``fd``. Its holder writes them
    just after it takes the flock: a lock taken a moment ago can still be empty, so an empty
    file is read again for up to ``wait`` seconds; [] if it stays empty."""
    deadline = time.monotonic() + wait
    while True:
        holder = os.pread(fd, 200, 0).decode(errors="replace").split()
        if holder or time.monotonic() >= deadline:
            return holder
        time.sleep(0.01)
