"""What an FMU says through its logger callback: kept per FMU instance, quoted in the errors.

An FMU explains a failure in its log, not in the status a call returns: "Expected nValues >= 2
but was 1.", "the solver failed at t = 12 s". fmpy prints those lines on stdout by default, apart
from the error the toolchain then raises (and not at all where a worker's stdout goes nowhere).
Each instance the adapter makes (:class:`pyid.plant.FMUPlant`, :class:`pyid.plant.ModelExchange`)
therefore gets an :class:`FmuLog`:

* every message is kept (the last :data:`KEEP`), with its status and category;
* an error the adapter raises for a failed call quotes the messages of status Warning and above
  that no earlier error quoted (the last :data:`QUOTED`, each at most :data:`MAX_CHARS`
  characters): ``...: doStep ... returned Error; the FMU logged: [Error] the solver failed``;
* a message of status Warning is shown at once as a Python warning naming the FMU and the
  instance (the first :data:`SHOWN` of an instance; the last one shown says that more are not):
  a warning comes with no failed call that would quote it. A warnings filter "error" makes it
  an exception, which the adapter raises right after the FMU's call (the initialisation, the
  step) that logged it: inside the call it would be lost.

FMI 2 messages are printf formats with variadic arguments, which ctypes cannot pass to Python:
fmpy's native proxy (``fmpy.logging.addLoggerProxy``) formats them and calls one logger per
process; that logger finds the instance's log by the ``componentEnvironment`` pointer each
instance is given. Messages of instances made elsewhere with fmpy's default callbacks are printed
as fmpy prints them. FMI 3 messages come formatted; each instance gets its own callback.
"""
from __future__ import annotations

import collections
import itertools
import threading
import warnings
import weakref
from pathlib import Path

from .errors import one_line

__all__ = ["FmuLog", "FmuWarning", "KEEP", "QUOTED", "SHOWN", "MAX_CHARS"]

KEEP = 50          # messages kept per instance
QUOTED = 3         # messages quoted in one error
SHOWN = 5          # warnings shown per instance
MAX_CHARS = 300    # characters of one quoted message

#: the names of the FMI status values (fmi2Status, fmi3Status), for messages
STATUS = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]


class FmuWarning(UserWarning):
    """A message of status Warning that a plant FMU logged, shown as it came.

    The text names the FMU file and the instance; at most :data:`SHOWN` are shown per instance.

    Attributes
    ----------
    args : tuple of str
        The one-line message: ``"<fmu> (<instance>) logged a warning: <the FMU's text>"``.

    Examples
    --------
    Silence the FMU's warnings in a notebook (errors still quote what it logged):

    >>> import warnings, pyid
    >>> warnings.filterwarnings("ignore", category=pyid.FmuWarning)
    >>> warnings.resetwarnings()
    """


def _text(b) -> str:
    if b is None:
        return ""
    if isinstance(b, bytes):
        return b.decode("utf-8", errors="replace")
    return str(b)


def status_label(status: int) -> str:
    """The name of an FMI status value ("Error"), or "illegal status 7"."""
    return STATUS[status] if 0 <= status < len(STATUS) else f"illegal status {status}"


class FmuLog:
    """The log of one FMU instance.

    Parameters
    ----------
    path : str or Path
        The FMU file (named in the warnings).
    instance : str
        The instance's name (named in the warnings).

    Examples
    --------
    >>> log = FmuLog("plant.fmu", "plant")
    >>> log.record(3, "logStatusError", "the solver failed at t = 12 s")
    >>> log.quote()
    '; the FMU logged: [Error] the solver failed at t = 12 s'
    >>> log.quote()                     # quoted once
    ''
    """

    def __init__(self, path, instance: str):
        self.path, self.instance = Path(path), str(instance)
        self.messages: collections.deque = collections.deque(maxlen=KEEP)
        self._seq = 0           # messages recorded
        self._quoted = 0        # messages up to this one were quoted (or are too old)
        self._shown = 0         # warnings shown
        self._lock = threading.Lock()
        self._fmi2 = None
        self.pending = None     # a warning a filter turned into an exception, raised after the call

    # -- recording ---------------------------------------------------------------------------
    def record(self, status: int, category, message) -> None:
        """Keep one message; show it when it is a warning (never raises: it runs inside the
        FMU's call, where an exception would be lost)."""
        try:
            status, text = int(status), " ".join(_text(message).split())
            with self._lock:
                self._seq += 1
                self.messages.append((self._seq, status, _text(category), text))
                show = status == 1 and self._shown < SHOWN
                if show:
                    self._shown += 1
                    last = self._shown == SHOWN
            if show:
                more = "; further warnings of this instance are not shown" if last else ""
                try:
                    warnings.warn(FmuWarning(f"{self.path.name} ({self.instance}) logged a warning: "
                                             f"{text[:MAX_CHARS]}{more}"), stacklevel=2)
                except Exception as exc:    # a filter "error": raised by the adapter after the
                    self.pending = exc       # FMU's call (here it would be lost inside C)
        except Exception:       # a message that is not text
            pass

    def raise_pending(self) -> None:
        """Raise the warning a filter turned into an exception during the last FMU call."""
        exc, self.pending = self.pending, None
        if exc is not None:
            raise exc

    def fmi3_callback(self):
        """The ``logMessage`` function for fmpy's FMI 3 ``instantiate``."""
        def log_message(_env, status, category, message):
            self.record(status, category, message)
        return log_message

    def fmi2_callbacks(self):
        """The ``callbacks`` for fmpy's FMI 2 ``instantiate`` (kept alive by this log)."""
        if self._fmi2 is None:
            self._fmi2 = _fmi2_callbacks(self)
        return self._fmi2

    # -- reading -----------------------------------------------------------------------------
    def quote(self) -> str:
        """``"; the FMU logged: [Error] ..."``: the messages of status Warning and above that no
        earlier quote gave (the last QUOTED), or ``""``; marks them quoted."""
        with self._lock:
            new = [m for m in self.messages if m[0] > self._quoted and m[1] >= 1]
            self._quoted = self._seq
        if not new:
            return ""
        parts = [f"[{status_label(s)}] {one_line(t, MAX_CHARS)}" for _, s, _, t in new[-QUOTED:]]
        skipped = len(new) - len(parts)
        head = f"; the FMU logged ({skipped} earlier not shown): " if skipped else "; the FMU logged: "
        return head + " | ".join(parts)

    def explain(self, what) -> str:
        """``what`` (an error's text) followed by :meth:`quote` (its final full stop dropped
        when a quote follows)."""
        q = self.quote()
        text = str(what)
        return f"{text.rstrip('.')}{q}" if q else text

    def forget(self) -> None:
        """Mark every message so far as quoted (a failure that was handled: its messages belong
        to no later error)."""
        with self._lock:
            self._quoted = self._seq

    def __repr__(self) -> str:
        return f"FmuLog({str(self.path)!r}, {self.instance!r}, {len(self.messages)} messages)"


# -- FMI 2: one process-wide logger behind fmpy's formatting proxy -------------------------------
_LOGS: "weakref.WeakValueDictionary[int, FmuLog]" = weakref.WeakValueDictionary()
_IDS = itertools.count(1)
_FMI2 = {}


def _fmi2_logger():
    """The process's one FMI 2 logger (made once): finds the instance's log by the
    componentEnvironment its callbacks carry."""
    if "logger" not in _FMI2:
        from fmpy.fmi1 import printLogMessage
        from fmpy.fmi2 import fmi2CallbackLoggerTYPE

        def logger(env, instance_name, status, category, message):
            log = _LOGS.get(env or 0)
            if log is None:                         # fmpy's default callbacks: print as fmpy does
                try:
                    printLogMessage(env, instance_name, status, category, message)
                except Exception:
                    pass
            else:
                log.record(status, category, message)
        _FMI2["logger"] = fmi2CallbackLoggerTYPE(logger)
    return _FMI2["logger"]


def _fmi2_callbacks(log: FmuLog):
    from ctypes import byref, c_void_p
    from fmpy.fmi2 import defaultCallbacks, fmi2CallbackFunctions
    key = next(_IDS)
    _LOGS[key] = log
    cb = fmi2CallbackFunctions()
    cb.logger = _fmi2_logger()
    cb.allocateMemory = defaultCallbacks.allocateMemory
    cb.freeMemory = defaultCallbacks.freeMemory
    cb.componentEnvironment = c_void_p(key)
    try:        # formats the variadic arguments natively, then calls the logger above
        from fmpy.logging import addLoggerProxy
        addLoggerProxy(byref(cb))
    except Exception:       # no proxy for this platform: the messages come unformatted
        pass
    return cb
