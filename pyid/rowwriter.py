"""A child process that writes the recorder's CSV rows, off the co-simulation's core.

Formatting floats as text (repr, for an exact round trip) costs about 0.4 us per value, several
microseconds per step of a record with ten columns: more than the FMU's own step. The
:class:`pyid.cosim.Recorder` therefore sends each chunk of rows, pickled, through a pipe to one
writer process per Python process (:func:`writer`), which appends them to the file with the same
``csv.writer`` (so the file is byte for byte the one an in-process writer would write) and
flushes it: the record is still on disk as the run goes.

Robustness:

* the child ignores SIGINT (a Ctrl-C in the terminal reaches the whole process group; the parent
  decides what to record) and ends at the end of its input, so it never outlives its parent
  (closed at exit; a killed parent closes the pipe);
* :meth:`RowWriter.close_file` waits until the child has written every row it was sent and
  returns the number of rows in the file; the recorder compares it with its own rows and
  rewrites the file itself when they differ (a broken pipe, a child that died, a chunk cut by
  a signal), so the file is complete whenever ``Recorder.close`` returns;
* when no child can be started, :func:`writer` returns None and the recorder writes in-process;
  so it does with ``PYID_ROW_WRITER=inline`` in the environment, which the sweep's workers set
  (:data:`pyid.sweep.WORKER_ENV`): there every core already runs a variant, and a writer child
  would only take its time from another variant.
"""
from __future__ import annotations

import atexit
import os
import pickle
import struct
import subprocess
import sys
import threading

__all__ = ["RowWriter", "writer"]

# Runs in the child; the standard library only (numpy only if a row holds numpy scalars).
_CHILD = r'''
import csv, os, pickle, signal, struct, sys
signal.signal(signal.SIGINT, signal.SIG_IGN)
inp, out = sys.stdin.buffer, sys.stdout.buffer
files, fmts, NUM = {}, {}, (float, int)
def read(n):
    b = inp.read(n)
    if b is None or len(b) < n:
        raise EOFError
    return b
try:
    while True:
        n, = struct.unpack("<Q", read(8))
        msg = pickle.loads(read(n))
        op, fid = msg[0], msg[1]
        try:
            if op == "open":
                f = open(msg[2], "a", newline="")
                files[fid] = [f, csv.writer(f), 0, ""]
            elif op == "rows":
                e, rows = files[fid], msg[2]
                if not e[3]:
                    if all(type(x) in NUM for r in rows for x in r):
                        # the text csv.writer writes for numbers (repr), a third faster
                        fmt = fmts.get(len(rows[0])) or fmts.setdefault(
                            len(rows[0]), ",".join(["%r"] * len(rows[0])) + "\r\n")
                        e[0].write("".join([fmt % r for r in rows]))
                    else:
                        e[1].writerows(rows)
                    e[0].flush(); e[2] += len(rows)
            elif op == "close":
                e = files.pop(fid)
                e[0].close()
                out.write(pickle.dumps((fid, e[2], e[3])) + b"\n"); out.flush()
        except Exception as exc:
            if fid in files:
                files[fid][3] = repr(exc)
            else:
                out.write(pickle.dumps((fid, -1, repr(exc))) + b"\n"); out.flush()
except EOFError:
    pass
'''


class RowWriter:
    """The writer child process (see the module docstring); one per Python process."""

    def __init__(self):
        self.proc = subprocess.Popen([sys.executable, "-c", _CHILD], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, close_fds=True,
                                     # a terminal's Ctrl-C goes to the run only (the run ends
                                     # this child); caught in the child's own start-up it
                                     # printed a "Fatal Python error" traceback
                                     start_new_session=True)
        self._lock = threading.Lock()
        self._next = 0
        self.broken = False

    def _send(self, msg) -> None:
        data = pickle.dumps(msg, protocol=pickle.HIGHEST_PROTOCOL)
        try:
            self.proc.stdin.write(struct.pack("<Q", len(data)) + data)
            self.proc.stdin.flush()
        except BaseException:
            self.broken = True         # a cut frame would misalign the stream: stop using it
            raise

    def open_file(self, path) -> int:
        """Start appending to ``path`` (it exists, with its header); returns the file id."""
        with self._lock:
            self._next += 1
            fid = self._next
            self._send(("open", fid, os.fspath(path)))
            return fid

    def rows(self, fid: int, rows) -> None:
        """Append ``rows`` (a list of tuples) to file ``fid``."""
        with self._lock:
            self._send(("rows", fid, rows))

    def close_file(self, fid: int) -> int:
        """Close file ``fid`` once every row sent is written; the number of rows written
        (-1: unknown, the recorder then rewrites the file)."""
        with self._lock:
            try:
                self._send(("close", fid))
                line = self.proc.stdout.readline()
                got, n, err = pickle.loads(line)
            except BaseException:
                self.broken = True
                raise
            if got != fid:              # out of step: do not trust this child any more
                self.broken = True
                return -1
            return -1 if err else n

    def shutdown(self) -> None:
        """End the child (end of its input) and wait for it."""
        try:
            self.proc.stdin.close()
        except OSError:
            pass
        try:
            self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        if self.proc.stdout:
            self.proc.stdout.close()


_writer: dict = {"w": None, "pid": None, "failed": False}
_writer_lock = threading.Lock()


def writer() -> RowWriter | None:
    """The process's writer child, started on first use; None when none can run (the recorder
    then writes in-process)."""
    if os.environ.get("PYID_ROW_WRITER") == "inline":
        return None
    with _writer_lock:
        w = _writer["w"]
        if w is not None and _writer["pid"] == os.getpid() and not w.broken and w.proc.poll() is None:
            return w
        if _writer["failed"]:
            return None
        if w is not None and _writer["pid"] == os.getpid():
            w.shutdown()
        try:
            w = RowWriter()
        except OSError:
            _writer.update(w=None, failed=True)
            return None
        _writer.update(w=w, pid=os.getpid())
        return w


@atexit.register
def _shutdown() -> None:
    w = _writer["w"]
    if w is not None and _writer["pid"] == os.getpid():
        _writer["w"] = None
        w.shutdown()
