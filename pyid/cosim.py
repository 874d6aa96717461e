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

A failure inside a step (an FMU error, NaN, Ctrl-C) stops the run with :class:`RunError`, which
says at which step and time; blocks' ``close`` is still called, so the recorder flushes the
record up to that point.
"""
from __future__ import annotations

import csv
import operator
import sys
from pathlib import Path
from typing import Protocol, Sequence

import numpy as np
import pandas as pd

from .controller import DiscreteController
from .interrupt import deferred
from .plant import FMUPlant

__all__ = ["Block", "RunError", "run", "PlantBlock", "ControllerBlock", "ReferenceBlock",
           "NoiseBlock", "Recorder"]


class Block(Protocol):
    inputs: tuple          # signals read
    outputs: tuple         # signals published in output()
    # feedthrough: bool = True  (optional) False when inputs are read in update() only

    def output(self, k: int, t: float, s: dict) -> None: ...

    def update(self, k: int, t: float, s: dict) -> None: ...


from .errors import RunError, WiringError  # noqa: E402  (re-exported)


class PlantBlock:
    """FMU plant: publishes its mapped outputs at t_k, then applies u and calls doStep(Ts)."""
    feedthrough = False    # u is read in update only: y_k depends on the state at t_k

    def __init__(self, plant: FMUPlant, Ts: float, input_signal: str = "u",
                 output_signals: Sequence[str] = ("y",)):
        self.plant, self.Ts = plant, Ts
        self.inputs = (input_signal,)
        self.outputs = tuple(output_signals)
        self._u = input_signal

    def output(self, k, t, s):
        for name, v in zip(self.outputs, self.plant.get_outputs()):
            s[name] = v

    def update(self, k, t, s):
        self.plant.set_inputs((s[self._u],))
        self.plant.do_step(self.Ts)


class ReferenceBlock:
    """Piecewise-constant set point from (time, value) steps, in deviation from y_op."""
    inputs = ()
    outputs = ("r",)

    def __init__(self, steps, y_op: float):
        self.times = [st[0] for st in steps]
        self.values = [st[1] - y_op for st in steps]

    def value(self, t: float) -> float:
        v = self.values[0]
        for ti, vi in zip(self.times, self.values):
            if t + 1e-9 >= ti:
                v = vi
        return v

    def output(self, k, t, s):
        s["r"] = self.value(t) if len(self.times) > 1 else self.values[0]

    def update(self, k, t, s):
        pass


class NoiseBlock:
    """Measured output y_meas = y - y_op + white Gaussian noise (sigma, seed): deviations."""
    inputs = ("y",)
    outputs = ("y_dev", "y_meas")

    def __init__(self, sigma: float, seed: int, n: int, y_op: float):
        self.noise = (np.random.default_rng(seed).normal(0.0, sigma, n) if sigma > 0
                      else np.zeros(n)).tolist()
        self.y_op = y_op

    def output(self, k, t, s):
        s["y_dev"] = dev = s["y"] - self.y_op
        s["y_meas"] = dev + self.noise[k]

    def update(self, k, t, s):
        pass


class ControllerBlock:
    """Discrete controller: u_dev from (r, y_meas); publishes u (absolute) and u_dev."""
    inputs = ("r", "y_meas")
    outputs = ("u", "u_dev")

    def __init__(self, ctrl: DiscreteController, u_op: float):
        self.ctrl, self.u_op = ctrl, u_op
        ctrl.reset()

    def output(self, k, t, s):
        _, v = self.ctrl.output()
        s["u_dev"] = v
        s["u"] = v + self.u_op

    def update(self, k, t, s):
        self.ctrl.step(s["r"], s["y_meas"])


class Recorder:
    """Keeps every row and streams it to CSV every ``flush_every`` steps (and on close)."""
    outputs = ()

    def __init__(self, columns: Sequence[str], path: Path | None = None, flush_every: int = 200):
        self.inputs = tuple(columns)
        self.columns = ["k", "t", *columns]
        get = operator.itemgetter(*columns) if columns else (lambda s: ())
        self._get = get if len(columns) != 1 else (lambda s: (get(s),))
        self.rows: list = []
        self.path = Path(path) if path else None
        self.flush_every = flush_every
        self._written = 0
        self._file = None
        if self.path:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file = open(self.path, "w", newline="")
            self._csv = csv.writer(self._file)
            self._csv.writerow(self.columns)
            self._file.flush()

    def output(self, k, t, s):
        self.rows.append((k, t) + self._get(s))
        if self._file is not None and len(self.rows) - self._written >= self.flush_every:
            self.flush()

    def update(self, k, t, s):
        pass

    def flush(self):
        if self._file is not None and len(self.rows) > self._written:
            with deferred():          # a signal here would write these rows twice on close
                n = len(self.rows)
                self._csv.writerows(self.rows[self._written:n])   # floats as repr: exact round trip
                self._file.flush()
                self._written = n

    def close(self):
        self.flush()
        if self._file is not None:
            self._file.close()
            self._file = None

    def frame(self) -> pd.DataFrame:
        return pd.DataFrame(self.rows, columns=self.columns)


def _check_wiring(blocks):
    """Inputs read in ``output`` (feedthrough blocks) must come from earlier blocks; inputs
    read only in ``update`` (``feedthrough = False``, e.g. the plant) from any block."""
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
    """Run n_steps periods; returns the last signal dict. Raises RunError on any failure."""
    _check_wiring(blocks)
    s: dict = {}
    bar = None
    if progress is None:
        progress = sys.stderr.isatty()
    if progress:
        from tqdm import tqdm
        # appears only once the run has taken 2 s: short runs stay quiet
        bar = tqdm(total=n_steps, desc=label, unit="step", mininterval=0.5, delay=2.0)
    outs = [b.output for b in blocks]
    ups = [b.update for b in blocks]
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
        raise RunError(f"{label}: interrupted at step {k} (t = {t:g} s)", k, t) from exc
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
