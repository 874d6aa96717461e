"""Step-synchronous co-simulation master and the small Block interface.

Each sample period Ts the master calls, in list order, ``output(k, t, s)`` on every block and
then ``update(k, t, s)`` on every block; ``s`` is one dict of named float signals. A block reads
the signals it needs and writes the ones it publishes. With the default block order this is, in
each period: the plant publishes y (its state at t_k); noise makes y_meas; the reference gives r;
the controller computes u (saturation included); the identifier takes (r, u, y_meas); the
recorder keeps the row; then u is written to the FMU and doStep(Ts) advances it.

A user adds a block (a disturbance, a noise source, a different controller) by writing a class
with ``inputs``, ``outputs``, ``output`` and ``update`` and putting it in the list; the master
checks that every input is published by an earlier block.

A failure inside a step (an FMU error, NaN) stops the run with :class:`RunError`, which says at
which step and time; a Ctrl-C stays a ``KeyboardInterrupt`` (with ``step``, ``time`` and the
same text), so that a caller's ``except PyidError`` does not swallow it. Blocks' ``close`` is
still called either way, so the recorder flushes the record up to that point.
"""
from __future__ import annotations

import csv
import math
import operator
import pickle
import sys
from pathlib import Path
from typing import Protocol, Sequence

import numpy as np

from .checks import sampling_period
from .controller import DiscreteController, _advance_2
from . import interrupt
from .interrupt import deferred
from .plant import FMUPlant

__all__ = ["Block", "RunError", "run", "PlantBlock", "ControllerBlock", "ReferenceBlock",
           "NoiseBlock", "Recorder", "Record"]


class Block(Protocol):
    """The interface of a block in the loop run by :func:`run` (the loop of docs/method.md eq. (4)).

    Any class with these four members is a block; no base class is needed.

    Attributes
    ----------
    inputs : tuple of str
        Names of the signals it reads from the signal dict ``s``.
    outputs : tuple of str
        Names of the signals it writes in ``output``.
    feedthrough : bool, optional
        False when the inputs are read only in ``update`` (the plant): then they may come from
        later blocks. Default True.
    updates : bool, optional
        False when ``update`` does nothing: the master then does not call it. Default True.

    Methods
    -------
    output(k, t, s)
        Publish the outputs at sample k, time t = k Ts [s], into ``s``.
    update(k, t, s)
        Advance the block's state from t_k to t_{k+1} (after every block's ``output``).
    close()
        Optional; called once when the run ends or fails.

    Examples
    --------
    >>> from pyid import run
    >>> class Ramp:
    ...     inputs, outputs = (), ("r",)
    ...     def output(self, k, t, s): s["r"] = 0.1 * t
    ...     def update(self, k, t, s): pass
    >>> class Integrator:
    ...     inputs, outputs = ("r",), ("x",)
    ...     def __init__(self): self.x = 0.0
    ...     def output(self, k, t, s): s["x"] = self.x
    ...     def update(self, k, t, s): self.x += s["r"]
    >>> s = run([Ramp(), Integrator()], n_steps=5, Ts=1.0, progress=False)
    >>> s["k"], round(s["x"], 9)            # x_4 = 0.1 (0 + 1 + 2 + 3): published before update
    (4, 0.6)
    """
    inputs: tuple          # signals read
    outputs: tuple         # signals published in output()
    # feedthrough: bool = True  (optional) False when inputs are read in update() only
    # updates: bool = True      (optional) False when update() does nothing (it is skipped)

    def output(self, k: int, t: float, s: dict) -> None: ...

    def update(self, k: int, t: float, s: dict) -> None: ...


from .errors import Interrupted, RunError, WiringError  # noqa: E402  (the last two re-exported)


class PlantBlock:
    """FMU plant block: publishes its mapped outputs at t_k, then applies u and calls doStep(Ts).

    Parameters
    ----------
    plant : FMUPlant
        The opened FMU (one input, any number of outputs, in the toolchain's units).
    Ts : float
        Communication step [s].
    input_signal : str, optional
        The signal applied to the FMU's input (absolute value, e.g. cm³/s); default "u".
    output_signals : sequence of str, optional
        Names under which the FMU's outputs are published, in order; default ("y",).

    Examples
    --------
    >>> import pyid
    >>> from pyid import FMUPlant, PlantBlock, ReferenceBlock, Recorder, Signal, run
    >>> plant = FMUPlant("fmus/CSTR.fmu", [Signal("q_CH_cmd", scale=1e-6)], ["T"])
    >>> class Valve:                       # a user block: constant coolant flow [cm³/s]
    ...     inputs, outputs = (), ("u",)
    ...     def output(self, k, t, s): s["u"] = 1.6
    ...     def update(self, k, t, s): pass
    >>> rec = Recorder(["u", "y"])
    >>> last = run([PlantBlock(plant, 1.0), Valve(), rec], n_steps=100, Ts=1.0, progress=False)
    >>> plant.close()
    >>> df = rec.frame(); bool(df["y"].iloc[-1] < df["y"].iloc[0])    # more coolant cools
    True
    """
    feedthrough = False    # u is read in update only: y_k depends on the state at t_k

    def __init__(self, plant: FMUPlant, Ts: float, input_signal: str = "u",
                 output_signals: Sequence[str] = ("y",)):
        self.plant, self.Ts = plant, sampling_period(Ts, "PlantBlock", WiringError)
        self.inputs = (input_signal,)
        self.outputs = tuple(output_signals)
        self._u = input_signal
        hot = getattr(plant, "hot_path", None)
        hot = hot(Ts) if hot is not None and len(self.outputs) == len(plant.outputs) else None
        if hot is not None:
            # the plant's written-out step (same checks, same floats) in place of the generic
            # methods below: about 1.5 us a step less on the CSTR loop
            self.output, self.update = _plant_io(*hot, input_signal, self.outputs)

    def output(self, k, t, s):
        s.update(zip(self.outputs, self.plant.get_outputs()))

    def update(self, k, t, s):
        self.plant.set_inputs((s[self._u],))
        self.plant.do_step(self.Ts)


def _plant_io(read, advance, u_name, names):
    """PlantBlock's output and update from the plant's ``hot_path``: direct stores for one and
    two outputs (no zip, no dict.update)."""
    if len(names) == 1:
        (n0,) = names

        def output(k, t, s):
            s[n0], = read()
    elif len(names) == 2:
        n0, n1 = names

        def output(k, t, s):
            s[n0], s[n1] = read()
    else:
        def output(k, t, s):
            s.update(zip(names, read()))

    def update(k, t, s):
        advance(s[u_name])
    return output, update


def _reached(t: float) -> float:
    """The time up to which a step counts as due at sample time t = k Ts: t plus 1e-9 of t (at
    least 1e-9 s), the scenario's tolerance for a step time on a sample. t = k Ts carries the
    rounding of k Ts: with Ts = 0.3333333333 s a step at 70 s is sample 210 (69.99999999 s),
    which an absolute 1e-9 s put at 211."""
    return t + 1e-9 * max(1.0, abs(t))


class ReferenceBlock:
    """Piecewise-constant set point r (deviation from y_op) from (time, value) steps.

    Parameters
    ----------
    steps : sequence of (float, float)
        (time [s], absolute set point [K]) pairs in increasing time, the first at 0; a step
        happens at the first sample t with t >= time (within 1e-9 of t).
    y_op : float
        The operating-point output [K]; r = value - y_op.

    Examples
    --------
    >>> from pyid import ReferenceBlock
    >>> ref = ReferenceBlock([(0.0, 303.15), (50.0, 306.15)], y_op=303.15)
    >>> ref.value(0.0), round(ref.value(50.0), 6)
    (0.0, 3.0)
    """
    inputs = ()
    outputs = ("r",)
    updates = False

    def __init__(self, steps, y_op: float):
        times = [float(st[0]) for st in steps]
        if not times or any(not b > a for a, b in zip(times, times[1:])) or not all(map(math.isfinite, times)):
            raise WiringError(f"ReferenceBlock: steps must be (time, value) pairs with finite, strictly "
                              f"increasing times, got times {times}")
        self.times = times
        self.values = [st[1] - y_op for st in steps]
        self._span = (float("inf"), float("-inf"), 0.0)    # (lo, hi, value): none yet
        self._constant = len(self.times) <= 1

    def value(self, t: float) -> float:
        v = self.values[0]
        x = _reached(t)
        for ti, vi in zip(self.times, self.values):
            if x >= ti:
                v = vi
        return v

    def output(self, k, t, s):
        if self._constant:
            s["r"] = self.values[0]
            return
        lo, hi, v = self._span
        x = _reached(t)
        if not (x >= lo and x < hi):
            # value(t) is the same for every t whose x = _reached(t) passes the same steps:
            # lo (the last step passed) <= x < hi (the first step not passed)
            v = self.value(t)
            lo = max((ti for ti in self.times if x >= ti), default=float("-inf"))
            hi = min((ti for ti in self.times if not x >= ti), default=float("inf"))
            self._span = (lo, hi, v)
        s["r"] = v

    def update(self, k, t, s):
        pass


class NoiseBlock:
    """Measured output: y_dev = y - y_op and y_meas = y_dev + white Gaussian noise.

    Parameters
    ----------
    sigma : float
        Standard deviation of the noise [K] (0: none).
    seed : int
        Seed of numpy's default generator; the n samples are drawn up front.
    n : int
        Number of samples of the run.
    y_op : float
        The operating-point output [K].

    Examples
    --------
    >>> from pyid import NoiseBlock
    >>> nb, s = NoiseBlock(sigma=0.0, seed=0, n=10, y_op=303.15), {"y": 304.15}
    >>> nb.output(0, 0.0, s); round(s["y_dev"], 6), round(s["y_meas"], 6)
    (1.0, 1.0)
    """
    inputs = ("y",)
    outputs = ("y_dev", "y_meas")
    updates = False

    def __init__(self, sigma: float, seed: int, n: int, y_op: float):
        if not (sigma >= 0 and math.isfinite(sigma)):
            raise WiringError(f"NoiseBlock: sigma must be finite and >= 0, got {sigma!r}")
        self.noise = (np.random.default_rng(seed).normal(0.0, sigma, n) if sigma > 0
                      else np.zeros(n)).tolist()
        self.y_op = y_op

    def output(self, k, t, s):
        s["y_dev"] = dev = s["y"] - self.y_op
        s["y_meas"] = dev + self.noise[k]

    def update(self, k, t, s):
        pass


class ControllerBlock:
    """Discrete controller block: u_dev from (r, y_meas); publishes u (absolute) and u_dev.

    Parameters
    ----------
    ctrl : DiscreteController
        From :func:`discretise` (reset here).
    u_op : float
        The operating-point input [cm³/s]; u = u_op + u_dev.

    Examples
    --------
    >>> from pyid import ControllerBlock, lq_design, discretise
    >>> C = lq_design([1, 1 / 300], [-2 / 300], mu=1.0, phi=1e6, observer=-0.003)
    >>> cb, s = ControllerBlock(discretise(C, 1.0), u_op=1.5), {"r": 3.0, "y_meas": 0.0}
    >>> cb.output(0, 0.0, s); s["u"], s["u_dev"]           # u_0 = u_op: no feed-through
    (1.5, 0.0)
    """
    inputs = ("r", "y_meas")
    outputs = ("u", "u_dev")

    def __init__(self, ctrl: DiscreteController, u_op: float):
        self.ctrl, self.u_op = ctrl, u_op
        ctrl.reset()
        if _two_states(ctrl):
            # written out for the LQ controllers of a first-order model: about 0.7 us a step
            # less than the generic methods below, the same floats
            self.output, self.update = _controller_io_2(ctrl, u_op)

    def output(self, k, t, s):
        _, v = self.ctrl.output()
        self._v = v
        s["u_dev"] = v
        s["u"] = v + self.u_op

    def update(self, k, t, s):
        self.ctrl.advance(s["r"] - s["y_meas"], self._v)     # = ctrl.step(r, y_meas)


#: DiscreteController's methods at import: a later patch of the class turns the fast path off
_CTRL_OUTPUT, _CTRL_ADVANCE = DiscreteController.output, DiscreteController.advance


def _two_states(ctrl) -> bool:
    """A DiscreteController of two states whose output, advance and state update are the
    class's own (a subclass or a patch that replaces them is called through its methods)."""
    cls = type(ctrl)
    return (isinstance(ctrl, DiscreteController) and ctrl.n == 2 and ctrl._advance is _advance_2
            and cls.output is _CTRL_OUTPUT and cls.advance is _CTRL_ADVANCE)


def _controller_io_2(ctrl, u_op):
    """ControllerBlock's output and update for a two-state controller: DiscreteController.output
    and :func:`pyid.controller._advance_2` written out, the same operations in the same order
    (so the same floats, tests/test_hot_paths.py); the state stays in ``ctrl.x``. The matrices
    and limits are taken now, as DiscreteController caches its rows at construction."""
    ((p00, p01), g0, h0), ((p10, p11), g1, h1) = ctrl._rows
    c0, c1 = ctrl.C
    lo, hi = ctrl.u_min, ctrl.u_max
    v = 0.0                                      # sat(u_k), from output to update

    def output(k, t, s):
        nonlocal v
        x0, x1 = ctrl.x
        u = 0.0 + c0 * x0 + c1 * x1              # sum(map(mul, C, x)): from 0, left to right
        v = hi if u > hi else (lo if u < lo else u)
        s["u_dev"] = v
        s["u"] = v + u_op

    def update(k, t, s):
        e = s["r"] - s["y_meas"]
        x0, x1 = ctrl.x
        ctrl.x = [p00 * x0 + p01 * x1 + g0 * e + h0 * v, p10 * x0 + p11 * x1 + g1 * e + h1 * v]
    return output, update


class Recorder:
    """Keeps every row and streams it to CSV every ``flush_every`` steps (and on close).

    Parameters
    ----------
    columns : sequence of str
        The signals to record (after k and t).
    path : str or pathlib.Path, optional
        CSV file to stream to (floats as repr: an exact round trip); none: memory only.
    flush_every : int, optional
        Rows between flushes (default 200).
    writer : {"process", "inline"}, optional
        Who formats and writes the rows: "process" (default) the writer child process of
        :mod:`pyid.rowwriter`, off the loop's core (in-process when it cannot be started);
        "inline": this process, at every flush (the per-step mode). The file is the same, and
        complete when :meth:`close` returns.

    Examples
    --------
    >>> from pyid import Recorder, run
    >>> class Count:
    ...     inputs, outputs = (), ("n",)
    ...     def output(self, k, t, s): s["n"] = 2 * k
    ...     def update(self, k, t, s): pass
    >>> rec = Recorder(["n"])
    >>> _ = run([Count(), rec], n_steps=3, Ts=0.5, progress=False)
    >>> rec.frame().to_dict("list")
    {'k': [0, 1, 2], 't': [0.0, 0.5, 1.0], 'n': [0, 2, 4]}
    """
    outputs = ()
    updates = False        # update() does nothing: the master may skip it

    def __init__(self, columns: Sequence[str], path: Path | None = None, flush_every: int = 200,
                 writer: str = "process"):
        if writer not in ("process", "inline"):
            raise ValueError(f"Recorder: writer must be 'process' or 'inline', got {writer!r}")
        if isinstance(columns, str) or not hasattr(columns, "__iter__"):
            raise WiringError(f"Recorder: columns must be a list of signal names, got {columns!r}")
        columns = list(columns)          # a generator is read once
        if not all(isinstance(c, str) for c in columns):
            raise WiringError(f"Recorder: columns must be a list of signal names, got {columns!r}")
        if path is not None and Path(path).is_dir():
            raise WiringError(f"Recorder: path {path} is a folder; give the CSV file's path")
        twice = sorted({c for c in columns if columns.count(c) > 1 or c in ("k", "t")})
        if twice:       # a frame with two columns of one name: df[name] is then a DataFrame
            raise WiringError(f"Recorder: columns {twice} given twice (k and t are recorded always)")
        self.inputs = tuple(columns)
        self.columns = ["k", "t", *columns]
        get = operator.itemgetter(*columns) if columns else (lambda s: ())
        self._get = get if len(columns) != 1 else (lambda s: (get(s),))
        self.rows: list = []
        self.path = Path(path) if path else None
        self.flush_every = flush_every
        self.writer = writer
        self._written = 0
        self._next = float("inf")      # row count at which the next flush is due
        self._file = None
        self._child = None             # (RowWriter, file id) while the child writes the file
        if self.path:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file = open(self.path, "w", newline="")
            self._csv = csv.writer(self._file)
            self._csv.writerow(self.columns)
            self._file.flush()
            self._next = flush_every

    def output(self, k, t, s):
        rows = self.rows
        rows.append((k, t) + self._get(s))
        if len(rows) >= self._next:
            self.flush()

    def update(self, k, t, s):
        pass

    def _start_child(self) -> None:
        """Hand the file to the writer child (at the first flush: a short record never starts
        one); stays in-process when there is none."""
        from .rowwriter import writer
        w = writer()
        if w is None:
            self.writer = "inline"
            return
        try:
            fid = w.open_file(self.path)
        except (OSError, ValueError):
            self.writer = "inline"
            return
        self._file.close()
        self._file = True              # open, written by the child
        self._child = (w, fid)

    def flush(self):
        if self._file is not None and len(self.rows) > self._written:
            with deferred():          # a signal here would write these rows twice on close
                n = len(self.rows)
                if self.writer == "process" and self._child is None:
                    self._start_child()
                if self._child is not None:
                    w, fid = self._child
                    try:
                        w.rows(fid, self.rows[self._written:n])
                    except (OSError, ValueError):
                        pass           # checked and repaired on close
                else:
                    self._csv.writerows(self.rows[self._written:n])   # floats as repr: exact
                    self._file.flush()
                self._written = n
                self._next = n + self.flush_every

    def close(self):
        self._next = float("inf")
        if self._file is None:
            return
        self.flush()
        if self._child is None:
            self._file.close()
        else:
            w, fid = self._child
            self._child = None
            with deferred():          # the file is complete when close returns
                try:
                    n = w.close_file(fid)
                except (OSError, ValueError, EOFError, pickle.UnpicklingError):
                    n = -1
                if n != len(self.rows):
                    self._rewrite()
        self._file = None

    def _rewrite(self) -> None:
        """Write the whole file in-process (the child could not finish it)."""
        with open(self.path, "w", newline="") as f:
            out = csv.writer(f)
            out.writerow(self.columns)
            out.writerows(self.rows)

    def frame(self):
        """The rows as a pandas DataFrame (columns k, t and the recorded signals)."""
        return self.record().frame()

    def record(self) -> "Record":
        """The rows as a :class:`Record` (numpy columns; a DataFrame on demand)."""
        return Record(self.columns, self.rows)


class Record:
    """A finished record: the rows of a :class:`Recorder` (k, t and its signals).

    ``record[name]`` is a column as a float numpy array; :meth:`frame` builds the pandas
    DataFrame of :meth:`Recorder.frame`. A run reads the columns only, so that a command that
    shows no DataFrame never imports pandas (about 0.3 s of a 3-second run).

    Examples
    --------
    >>> from pyid.cosim import Record
    >>> rec = Record(["k", "t", "y"], [(0, 0.0, 1.5), (1, 1.0, 2.5)])
    >>> rec["y"].tolist(), len(rec), rec.frame().shape
    ([1.5, 2.5], 2, (2, 3))
    """

    def __init__(self, columns: Sequence[str], rows: list):
        self.columns = list(columns)
        self.rows = rows
        self._index = {c: j for j, c in enumerate(self.columns)}
        self._array = None

    def __len__(self) -> int:
        return len(self.rows)

    def __iter__(self):
        """The column names, as iterating a DataFrame gives them (``len`` is the rows, as a
        DataFrame's)."""
        return iter(self.columns)

    def keys(self) -> list:
        """The column names."""
        return list(self.columns)

    def __contains__(self, name) -> bool:
        return name in self._index

    def __getitem__(self, name: str) -> np.ndarray:
        if not isinstance(name, str):
            raise TypeError(f"record columns are read one at a time by name (a str), got "
                            f"{type(name).__name__}; record.frame() gives a DataFrame")
        j = self._index.get(name)
        if j is None:
            raise KeyError(f"record has no column {name!r} (columns: {', '.join(self.columns)})")
        if self._array is None:
            a = np.array(self.rows, dtype=float)
            if a.shape != (len(self.rows), len(self.columns)):    # no rows
                a = np.zeros((len(self.rows), len(self.columns)))
            a.flags.writeable = False          # one array for every reader: its views stay read-only
            self._array = a
        return self._array[:, j]

    def __getstate__(self):
        # the rows are the record; the array is rebuilt (read-only) when a column is read
        return {"columns": self.columns, "rows": self.rows}

    def __setstate__(self, state):
        self.__init__(state["columns"], state["rows"])

    def frame(self):
        """The record as a pandas DataFrame (k as integers, the signals as floats)."""
        import pandas as pd
        return pd.DataFrame(self.rows, columns=self.columns)


def _check_wiring(blocks):
    """Inputs read in ``output`` (feedthrough blocks) must come from earlier blocks; inputs
    read only in ``update`` (``feedthrough = False``, e.g. the plant) from any block."""
    for b in blocks:                 # the Block protocol, checked before the first step
        missing = [a for a in ("inputs", "outputs", "output", "update") if not hasattr(b, a)]
        if missing or not (callable(b.output) and callable(b.update)):
            raise WiringError(f"block {type(b).__name__} does not follow the Block interface: it "
                              f"needs inputs, outputs, output(k, t, s) and update(k, t, s)"
                              f"{' (missing: ' + ', '.join(missing) + ')' if missing else ''}")
    everything = {"k", "t"}.union(*(b.outputs for b in blocks))
    published = {"k", "t"}
    owner = {"k": "the master", "t": "the master"}
    for b in blocks:                 # a signal has one publisher: never two values merged
        for o in b.outputs:
            if o in owner:
                raise WiringError(f"block {type(b).__name__} publishes signal '{o}', which "
                                  f"{owner[o]} already publishes; rename one of them")
            owner[o] = f"block {type(b).__name__}"
    for b in blocks:
        avail = published if getattr(b, "feedthrough", True) else everything
        missing = [i for i in b.inputs if i not in avail]
        if missing:
            where = "earlier block" if avail is published else "block"
            raise WiringError(f"block {type(b).__name__} needs signals {missing} that no {where} "
                             f"publishes (available: {sorted(avail)})")
        published.update(b.outputs)


def run(blocks: list, n_steps: int, Ts: float, progress: bool | None = None,
        label: str = "co-simulation") -> dict:
    """The step-synchronous master: run the blocks for n_steps sample periods.

    Each period k (t = k Ts): ``output(k, t, s)`` of every block in list order, then
    ``update(k, t, s)`` of every block; ``s`` is one dict of float signals (plus k, t).

    Parameters
    ----------
    blocks : list of Block
        In the order of the data flow; every input read in ``output`` must be published by an
        earlier block (checked before the run).
    n_steps : int
        Number of sample periods.
    Ts : float
        Sample period [s].
    progress : bool, optional
        Show a progress bar (after 2 s); default when stderr is a terminal.
    label : str, optional
        Name of the run in messages.

    Returns
    -------
    dict
        The signal dict after the last period.

    Raises
    ------
    WiringError
        A block reads a signal that no (earlier) block publishes.
    RunError
        Any failure during the run (FMU error, NaN), with the step and time; every block's
        ``close`` is still called.
    KeyboardInterrupt
        Ctrl-C, with ``step`` and ``time`` (not a RunError: ``except PyidError`` does not
        swallow it).

    Examples
    --------
    >>> import pyid
    >>> from pyid import FMUPlant, PlantBlock, ReferenceBlock, Recorder, Signal, run
    >>> plant = FMUPlant("fmus/CSTR.fmu", [Signal("q_CH_cmd", scale=1e-6)], ["T"])
    >>> class Valve:                       # a user block: constant coolant flow [cm³/s]
    ...     inputs, outputs = (), ("u",)
    ...     def output(self, k, t, s): s["u"] = 1.6
    ...     def update(self, k, t, s): pass
    >>> rec = Recorder(["u", "y"])
    >>> last = run([PlantBlock(plant, 1.0), Valve(), rec], n_steps=100, Ts=1.0, progress=False)
    >>> plant.close()
    >>> df = rec.frame(); bool(df["y"].iloc[-1] < df["y"].iloc[0])    # more coolant cools
    True
    """
    if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < 0:
        raise WiringError(f"run: n_steps must be a whole number >= 0, got {n_steps!r}")
    sampling_period(Ts, "run", WiringError)
    _check_wiring(blocks)
    for b in blocks:        # a block made for another period: its record's t would be wrong
        bts = getattr(b, "Ts", None)
        bts = getattr(getattr(b, "ctrl", None), "Ts", None) if bts is None else bts
        if isinstance(bts, (int, float, np.integer, np.floating)) and abs(bts - Ts) > 1e-12 * Ts:
            raise WiringError(f"run: {type(b).__name__} was made for Ts = {bts:g} s, the loop runs "
                              f"with Ts = {Ts:g} s: give both the same period")
    s: dict = {}
    bar = None
    if progress is None:
        progress = is_terminal(sys.stderr)
    if progress:
        from tqdm import tqdm
        # appears only once the run has taken 2 s: short runs stay quiet
        bar = tqdm(total=n_steps, desc=label, unit="step", mininterval=0.5, delay=2.0)
    outs = [b.output for b in blocks]
    ups = [b.update for b in blocks if getattr(b, "updates", True)]
    k, t = 0, 0.0
    try:
        for k in range(n_steps):
            t = k * Ts
            s["k"], s["t"] = k, t
            for f in outs:
                f(k, t, s)
            for f in ups:
                f(k, t, s)
            if bar is not None and k % 100 == 99:
                bar.update(100)
    except KeyboardInterrupt as exc:
        # a Ctrl-C stays a KeyboardInterrupt (not a RunError, which a caller's
        # ``except PyidError`` would swallow and go on), naming the step
        stop = KeyboardInterrupt(f"{label}: interrupted at step {k} (t = {t:g} s)")
        stop.step, stop.time = k, t
        stop.where = f"{interrupt.where()}, step {k} (t = {t:g} s)"
        raise stop from exc
    except Interrupted as exc:       # a signal (the CLI's handler): status.txt says the step too
        raise Interrupted(exc.signum, f"{exc.where}, step {k} (t = {t:g} s)") from None
    except Exception as exc:
        raise RunError(f"{label}: stopped at step {k} (t = {t:g} s): {exc}", k, t) from exc
    finally:
        if bar is not None:
            bar.close()
        for b in blocks:
            close = getattr(b, "close", None)
            if close is not None:
                close()
    return s


def is_terminal(stream) -> bool:
    """Whether ``stream`` is a terminal, for a progress bar (False when it is closed: None, or
    has no isatty)."""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False
