"""Where a run is (estimation, phase), and SIGINT / SIGTERM turned into a recorded stop.

The experiment marks its phases with :func:`phase` (``design``/``redesign``, ``co-simulation``,
``identification``, ``report``). Inside :func:`handle_signals` (installed by the command line),
SIGINT and SIGTERM raise :class:`pyid.errors.Interrupted` at the point the program has reached,
carrying "estimation i, <phase>"; the command line then writes status.txt and exits with
128 + the signal number (130 for SIGINT, 143 for SIGTERM). A second signal while the first is
being handled is noted, not raised, so the record written so far is always flushed and closed.

Examples
--------
>>> from pyid import interrupt
>>> interrupt.phase(2, "identification")
>>> interrupt.where()
'estimation 2, identification'
"""
from __future__ import annotations

import contextlib
import signal
import sys
import threading

from .errors import Interrupted

__all__ = ["phase", "where", "BEFORE_RECORDS", "handle_signals", "deferred", "pending",
           "raise_pending", "ignore", "ignore_on_exit", "settle", "in_import", "Interrupted"]

_state = {"estimation": 1, "phase": "setup"}

#: how :func:`where` ends before the first record (a sweep tells such failures by it)
BEFORE_RECORDS = ", before the first record"


def phase(estimation: int, name: str) -> None:
    """Record that the run is now at ``estimation`` in phase ``name``; a signal held back
    because it came during an import (see :func:`handle_signals`) is raised here."""
    _state["estimation"] = int(estimation)
    _state["phase"] = str(name)
    _raise_held()


def where() -> str:
    """'estimation i, <phase>' of the last :func:`phase` call ('the <phase>, before the first
    record' before it)."""
    if _state["estimation"] == 0:
        return f"the {_state['phase']}{BEFORE_RECORDS}"
    return f"estimation {_state['estimation']}, {_state['phase']}"


_sig = {"fired": None, "defer": 0, "pending": None, "ignore_on_exit": False, "active": False,
        "settled": False, "held": False}


def import_depth(frame) -> int:
    """How many frames of the import machinery are among ``frame``'s callers."""
    n = 0
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib._bootstrap"):
            n += 1
        frame = frame.f_back
    return n


def in_import(frame, base: int = 0) -> bool:
    """Whether ``frame`` runs inside an import that started after the caller's ``base``
    (:func:`import_depth` where its handling began: a command run from a module's top level
    runs inside that import all along).

    An exception raised there can be turned into an ImportError by the extension module being
    initialised ("initialization failed") and swallowed by the many optional imports written
    ``try: import _accelerator except ImportError: ...`` (the standard library's among them):
    a stop raised inside an import is lost."""
    return import_depth(frame) > base


#: code whose exceptions Python reports as "Exception ignored in ..." and drops: a stop raised
#: there is lost (a sweep interrupted inside a Dask future's __del__ once exited 0)
_SWALLOWING = frozenset({"__del__"})


def in_swallowing_code(frame) -> bool:
    """Whether ``frame`` or a caller is a finaliser (``__del__``), where an exception raised
    by a signal handler is printed as "Exception ignored" and dropped."""
    while frame is not None:
        if frame.f_code.co_name in _SWALLOWING:
            return True
        frame = frame.f_back
    return False


def _raise_held() -> None:
    """Raise the signal held back during an import, once no import and no deferred write is
    running (from :func:`phase` and at the end of a :func:`deferred` block)."""
    if (_sig["held"] and _sig["active"] and _sig["defer"] == 0 and _sig["fired"] is None
            and _sig["pending"] is not None and not _sig["settled"]):
        signum = _sig["pending"]
        _sig.update(pending=None, held=False, fired=signum)
        raise Interrupted(signum, where())


def _redeliver_later(signum: int, delay: float = 0.05) -> None:
    """Deliver the held signal to the main thread again after ``delay`` s (it is held again
    while an import still runs)."""
    import _thread

    def again():
        if _sig["held"] and _sig["active"] and _sig["pending"] == signum:
            _sig.update(held=False, pending=None)
            _thread.interrupt_main(signum)
    t = threading.Timer(delay, again)
    t.daemon = True
    t.start()


def settle() -> None:
    """The command's outcome is recorded (its final status written: finished, failed or
    interrupted): a signal from here to the end of the enclosing :func:`handle_signals` block
    changes nothing, it is ignored, and the process ends with the recorded outcome's code."""
    _sig["settled"] = True


@contextlib.contextmanager
def handle_signals(signals=(signal.SIGINT, signal.SIGTERM)):
    """Within the block, the given signals raise :class:`Interrupted` (once); the previous
    handlers are restored on exit. Outside the main thread (where Python cannot install signal
    handlers) this does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _sig.update(fired=None, defer=0, pending=None, active=False, settled=False, held=False)
    phase(0, "setup")
    base = import_depth(sys._getframe())      # imports already running around this block

    def handler(signum, frame):
        if _sig["fired"] is not None or _sig["settled"]:   # already stopping, or the outcome
            return                                         # is recorded: nothing to stop
        if _sig["defer"] > 0:                # inside a write: raise when it is complete
            _sig["pending"] = signum
            return
        if in_import(frame, base) or in_swallowing_code(frame):   # raised there it could be
            _sig.update(pending=signum, held=True)         # swallowed: delivered again in 50 ms
            _redeliver_later(signum)                       # (or raised at the next phase)
            return
        _sig["fired"] = signum
        raise Interrupted(signum, where())

    old = {s: signal.signal(s, handler) for s in signals}
    _sig["active"] = True
    try:
        yield
    finally:
        if _sig["ignore_on_exit"]:
            ignore(tuple(old))
        else:
            for s, h in old.items():
                signal.signal(s, h)
        _sig.update(fired=None, defer=0, pending=None, ignore_on_exit=False, active=False,
                    settled=False, held=False)                            # nothing carries over


def ignore(signals=(signal.SIGINT, signal.SIGTERM)) -> None:
    """Ignore the signals from here on (in the main thread; elsewhere nothing): for a process
    whose command is complete, its final status written, and that ends right after, so that a
    late signal does not change its exit code (or print a traceback)."""
    if threading.current_thread() is threading.main_thread():
        for s in signals:
            signal.signal(s, signal.SIG_IGN)


def ignore_on_exit() -> None:
    """The signals of the enclosing :func:`handle_signals` block are ignored after it instead of
    restored: for a command whose work is complete (its final status written) in a process that
    ends right after, so that a late signal does not change its exit code."""
    _sig["ignore_on_exit"] = True


def pending() -> str | None:
    """The name of a signal held back by :func:`deferred` and not raised (None: none)."""
    return None if _sig["pending"] is None else signal.Signals(_sig["pending"]).name


def raise_pending() -> None:
    """Raise now a signal that a :func:`deferred` block with ``raise_after=False`` held (none:
    nothing happens): where the caller can record it, after what had to be finished."""
    with deferred():
        pass


@contextlib.contextmanager
def deferred(raise_after: bool = True):
    """Hold an interruption back while the block runs (a write and its bookkeeping) and raise it
    right after: a signal never lands between writing rows and counting them, so no row is
    written twice or lost. The Python-level handler runs in the main thread whatever thread
    the OS delivered the signal to, so this works with worker threads too.

    ``raise_after=False``: the held signal is not raised at the end of the block but stays
    noted (:func:`pending`): for what must be finished whatever comes (a sweep closing its
    cluster and writing its report)."""
    _sig["defer"] += 1
    try:
        yield
    finally:
        _sig["defer"] -= 1
        if (raise_after and _sig["defer"] == 0 and _sig["pending"] is not None
                and _sig["fired"] is None and not _sig["settled"]):
            signum, _sig["pending"] = _sig["pending"], None
            _sig.update(fired=signum, held=False)
            raise Interrupted(signum, where())
