"""The report's figures rendered by a worker process while the run goes on.

matplotlib's import (about 0.5 s) and the figures (about 0.1 s each) used to come after the
last estimation, in the run's own process. A :class:`FigureWorker` is started when a run that
writes figures begins (:meth:`pyid.results.ResultWriter.start`): a child process that imports
matplotlib while the first record is taken, renders the loop figure of each estimation as soon
as its record is identified (:meth:`FigureWorker.loop`, while the run computes the record's
validation model and comparison table, which no figure shows), the summary figures as soon as
the last record is identified (:meth:`FigureWorker.summary`), and waits for them at the end
(:meth:`FigureWorker.finish`), with the same functions of :mod:`pyid.report` as an in-process
report.

The command line starts the child before its own imports (:func:`prestart`, for the commands
that run a scenario), so that matplotlib's import and a first warm-up rendering (fonts, caches)
overlap the run's imports; the run's :meth:`FigureWorker.start` takes that child over. One that
no run takes over is ended at exit.

The child renders each figure in a forked process of its own (Linux), at most two at a time:
during the run one beside the run's own process, after the last record the last loop figure and
the three summary figures two by two, on both cores, while the run's process waits for them.
A forked process dies with the child (PR_SET_PDEATHSIG); a figure whose process failed is
reported like any other failed figure. Elsewhere, on one core, or with the environment variable
``PYID_FIGURE_PROCESSES=1``, the child renders them one after another.

Every figure the report lists exists when :meth:`FigureWorker.finish` returns: a figure the
child could not render (or all of them, when the child died, or is stuck: it took no job for
:data:`SEND_TIMEOUT` seconds, or had not finished :data:`SYNC_TIMEOUT` seconds after the last
record, and is then ended) is rendered in-process then. The
child ignores SIGINT (the run decides how a Ctrl-C ends) and ends at the end of its input; a
run that fails or is interrupted ends it with :meth:`FigureWorker.close`, so it never outlives
the run.
"""
from __future__ import annotations

import atexit
import os
import pickle
import select
import struct
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

__all__ = ["FigureWorker", "estimation_data", "scenario_data", "prestart", "end_prestarted",
           "SEND_TIMEOUT", "SYNC_TIMEOUT"]

# a child that takes no job for SEND_TIMEOUT seconds, or has not finished its figures
# SYNC_TIMEOUT seconds after the last record, is stuck (stopped, deadlocked): it is ended and
# the run draws the figures itself (POSIX; elsewhere the pipes are used blocking)
SEND_TIMEOUT = 10.0
SYNC_TIMEOUT = 30.0
_TIMED = os.name == "posix"

_CHILD = r'''
import os, pickle, queue, signal, struct, sys, threading
signal.signal(signal.SIGINT, signal.SIG_IGN)
inp, out = sys.stdin.buffer, sys.stdout.buffer
jobs = queue.Queue()
def reader():                 # drain the pipe at once: the parent never waits for the imports
    while True:
        head = inp.read(8)
        if len(head) < 8:
            jobs.put(None)
            return
        n, = struct.unpack("<Q", head)
        jobs.put(inp.read(n))
threading.Thread(target=reader, daemon=True).start()
import matplotlib
matplotlib.use("Agg")
from pyid import report
if jobs.empty():              # warm-up while the run goes on: fonts, the Agg canvas, caches
    import io
    fig, ax = report._figure((2, 2))
    ax.plot([0, 1], [0, 1], label="x"); ax.set_title("warm-up"); ax.legend(fontsize=8)
    ax.set_yscale("log"); ax.grid(True, which="both")          # log tick labels: mathtext
    fig.savefig(io.BytesIO(), dpi=50)
# each figure in a forked process, at most PARALLEL at once: during a run one at a time beside
# the run's own process; after the last record the loop and summary figures side by side.
# Linux only (fork of a process with threads; elsewhere, and with one core, one after another)
PARALLEL = min(2, os.cpu_count() or 1) if sys.platform.startswith("linux") else 1
try:                          # PYID_FIGURE_PROCESSES=1: every figure in this process, in turn
    PARALLEL = max(1, min(PARALLEL, int(os.environ.get("PYID_FIGURE_PROCESSES", PARALLEL))))
except ValueError:
    pass
if PARALLEL > 1:
    import ctypes, gc, warnings
    gc.freeze()               # what the forks inherit is never scanned by their collector
    warnings.filterwarnings("ignore", message=".*fork.*", category=DeprecationWarning)
    _libc = ctypes.CDLL(None)
running, errors = {}, []
def reap(block):
    while running:
        pid, status = os.waitpid(-1, 0 if block else os.WNOHANG)
        if pid == 0:
            return
        key = running.pop(pid)
        if status:
            errors.append(key + (f"figure process ended with status {status}",))
        if block:
            return
def draw(key, fn, *args):
    if PARALLEL == 1:
        try:
            fn(*args)
        except Exception as exc:
            errors.append(key + (repr(exc),))
        return
    while len(running) >= PARALLEL:
        reap(True)
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:
        code = 1
        try:
            gc.disable()       # one figure and out: no collection (it would touch, and so copy,
                               # the inherited pages)
            _libc.prctl(1, signal.SIGKILL)            # PR_SET_PDEATHSIG: never outlive the worker
            if os.getppid() == parent:
                fn(*args)
                code = 0
        finally:
            os._exit(code)
    running[pid] = key
while True:
    if running:
        reap(False)
        try:
            data = jobs.get(timeout=0.005)
        except queue.Empty:
            continue
    else:
        data = jobs.get()
    if data is None:          # the end of the input: every figure is written; end now (an
        while running:        # interpreter's shutdown with matplotlib loaded takes 0.1-0.2 s,
            reap(True)        # which the run would wait for)
        out.flush()
        os._exit(0)
    msg = pickle.loads(data)
    if msg[0] == "sync":
        while running:
            reap(True)
        reply = pickle.dumps(errors)
        out.write(struct.pack("<Q", len(reply)) + reply); out.flush()
        errors = []
    elif msg[0] == "loop":
        draw(("loop", msg[2].index), report._fig_loop, *msg[1:])
    elif msg[0] == "summary":            # the costliest first
        for name in sorted(report.SUMMARY_FIGURES, key=lambda n: n != "campaign.png"):
            draw(("summary", None), report._fig_summary, msg[1], msg[2], (name,))
'''


def estimation_data(est) -> SimpleNamespace:
    """What :func:`pyid.report._fig_loop` and ``_fig_summary`` read of an Estimation (small to
    send: the plotted columns only, as numpy arrays, so the child does not import pandas)."""
    from .campaign import campaign_rows
    df = {c: np.array(est.record[c]) for c in ("t", "y_meas", "y", "r", "u")}
    ml = est.model_loop
    return SimpleNamespace(
        campaign=campaign_rows([est])[0],
        index=est.index, overshoot_pct=est.overshoot_pct, settling_time_s=est.settling_time_s,
        plant=df, model_loop=SimpleNamespace(t=ml.t, y=ml.y, u=ml.u),
        identification=SimpleNamespace(iterations=[SimpleNamespace(index=x.index, n_R_rel=x.n_R_rel)
                                                   for x in est.identification.iterations]),
        J=SimpleNamespace(J=est.J.J, J_y=est.J.J_y, J_du=est.J.J_du))


def scenario_data(sc) -> SimpleNamespace:
    """The scenario's axis labels (what the figures read of it)."""
    def sig(s):
        return SimpleNamespace(name=s.name, unit=getattr(s, "unit", None))
    return SimpleNamespace(plant=SimpleNamespace(output=sig(sc.plant.output), input=sig(sc.plant.input)))


class FigureWorker:
    """The figure child process of one run (see the module docstring).

    Parameters
    ----------
    y_op : float
        The operating-point output (the figures show absolute values).
    """

    def __init__(self, y_op: float, proc: subprocess.Popen | None = None):
        self.y_op = float(y_op)
        self.sent: dict = {}              # estimation index -> (estimation data, dir, u_op, sc)
        self.summary_sent = None          # the estimations of the summary figures sent (summary())
        self.proc = proc if proc is not None else _spawn()
        self.broken = False

    @classmethod
    def start(cls, y_op: float):
        """A worker (the prestarted child when there is one), or None when no child process
        can be started (figures in-process then)."""
        proc = _PRESTARTED.pop() if _PRESTARTED else None
        if proc is not None and proc.poll() is not None:
            proc = None
        try:
            return cls(y_op, proc)
        except OSError:
            return None

    def _send(self, msg) -> None:
        if self.broken:
            return
        data = pickle.dumps(msg, protocol=pickle.HIGHEST_PROTOCOL)
        data = struct.pack("<Q", len(data)) + data
        try:
            if not _TIMED:
                self.proc.stdin.write(data)
                self.proc.stdin.flush()
            elif not _write_all(self.proc.stdin.fileno(), data, SEND_TIMEOUT):
                self.kill()                         # stuck: the figures are drawn in-process
        except (OSError, ValueError):
            self.broken = True

    def _reply(self):
        """The child's list of failed figures after a sync, or None (it died, or is stuck)."""
        try:
            if not _TIMED:
                n, = struct.unpack("<Q", self.proc.stdout.read(8))
                return pickle.loads(self.proc.stdout.read(n))
            fd, deadline = self.proc.stdout.fileno(), time.monotonic() + SYNC_TIMEOUT
            head = _read_exact(fd, 8, deadline)
            body = _read_exact(fd, struct.unpack("<Q", head)[0], deadline) if head else None
            if body is None:
                self.kill()
                return None
            return pickle.loads(body)
        except (OSError, EOFError, pickle.UnpicklingError, ValueError, struct.error):
            return None

    def loop(self, d: Path, est, u_op: float, sc) -> None:
        """Render estimation ``est``'s loop figure (estimation_<i>_loops.png) in the child."""
        e, s = estimation_data(est), scenario_data(sc)
        self.sent[est.index] = (e, Path(d), u_op, s)
        self._send(("loop", Path(d), e, self.y_op, u_op, s))

    def summary(self, d: Path, results) -> None:
        """Render the summary figures of ``results`` (every estimation of the run) in the child,
        now (before :meth:`finish`, once the last estimation's figure data is known)."""
        self.summary_sent = [e.index for e in results]
        self._send(("summary", Path(d), [estimation_data(e) for e in results]))

    def finish(self, d: Path, sc, results, u_op: float) -> list:
        """Render the summary figures (unless :meth:`summary` did for these estimations), wait
        for every figure and return the loop figures' names; whatever the child did not render
        is rendered here."""
        from . import report
        d = Path(d)
        lite = [estimation_data(e) for e in results]
        if self.summary_sent != [e.index for e in results]:
            self._send(("summary", d, lite))
        self._send(("sync",))
        failed = None if self.broken else self._reply()
        self.close()
        names = []
        redo = failed is None
        bad = {(kind, i) for kind, i, _ in failed or []}
        s = scenario_data(sc)
        for e in lite:
            name = f"estimation_{e.index}_loops.png"
            if redo or ("loop", e.index) in bad or e.index not in self.sent \
                    or not (d / name).is_file():
                report._fig_loop(d, e, self.y_op, u_op, s)
            names.append(name)
        if redo or any(kind == "summary" for kind, _ in bad) or \
                not all((d / n).is_file() for n in report.SUMMARY_FIGURES):
            report._fig_summary(d, lite)
        return names

    def close(self) -> None:
        """End the child: end of its input, then wait (killed when it does not end at once)."""
        proc, self.broken = self.proc, True
        if proc.poll() is None:
            try:
                proc.stdin.close()
            except OSError:
                pass
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        for f in (proc.stdin, proc.stdout):
            try:
                f.close()
            except (OSError, ValueError):
                pass

    def kill(self) -> None:
        """Stop the child now (a failed or interrupted run): no figure is finished after this."""
        self.broken = True
        if self.proc.poll() is None:
            self.proc.kill()
        self.close()


def _write_all(fd: int, data: bytes, timeout: float) -> bool:
    """Write all of ``data`` to the pipe ``fd`` within ``timeout`` seconds (False: it did not
    take it: the reader is stuck)."""
    os.set_blocking(fd, False)
    deadline, view = time.monotonic() + timeout, memoryview(data)
    while view:
        left = deadline - time.monotonic()
        if left <= 0 or not select.select([], [fd], [], left)[1]:
            return False
        try:
            view = view[os.write(fd, view):]
        except BlockingIOError:
            continue
    return True


def _read_exact(fd: int, n: int, deadline: float) -> bytes | None:
    """n bytes from the pipe ``fd`` by ``deadline`` (time.monotonic), or None (end of file, or
    nothing came in time)."""
    buf = bytearray()
    while len(buf) < n:
        left = deadline - time.monotonic()
        if left <= 0 or not select.select([fd], [], [], left)[0]:
            return None
        chunk = os.read(fd, n - len(buf))
        if not chunk:
            return None
        buf += chunk
    return bytes(buf)


def _spawn() -> subprocess.Popen:
    root = str(Path(__file__).resolve().parents[1])
    env = dict(os.environ)
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env.setdefault("MPLBACKEND", "Agg")
    # in a session of its own: a terminal's Ctrl-C goes to the run only (the run ends this
    # child; caught in the child's own start-up it printed a "Fatal Python error" traceback)
    return subprocess.Popen([sys.executable, "-c", _CHILD], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, env=env, close_fds=True,
                            start_new_session=True)


_PRESTARTED: list = []


def prestart() -> None:
    """Start the figure child now, for the next :meth:`FigureWorker.start` (the command line
    calls this before its imports); it is ended at exit when no run takes it over."""
    if not _PRESTARTED:
        try:
            _PRESTARTED.append(_spawn())
        except OSError:
            pass


@atexit.register
def end_prestarted() -> None:
    """End a prestarted child that no run took over (the command line, when its command ends)."""
    while _PRESTARTED:
        proc = _PRESTARTED.pop()
        proc.kill()
        proc.wait()
        for f in (proc.stdin, proc.stdout):
            f.close()
