"""The operating point: find u_op, bring the plant there, verify it, hand it to every record.

One home for what a run needs before its first record (docs/method.md section 8):

1. **Find u_op** (when the scenario does not give it): a joint root search f(x, u) = 0,
   y = y_op on the FMU's Model Exchange interface (FMI 2.0 or 3.0) when it has one; otherwise,
   or when that search fails, a bracketed search on the Co-Simulation interface: hold u,
   simulate until the output settles, and Brent's method on u over the input range.
2. **Check before any record**: u_op inside ``plant.input.range``; every set-point value
   reachable in steady state with an input inside the range (the settled outputs at the two
   ends of the range bracket it; the steady-state map is taken as monotonic between them). An
   unreachable set point stops the run with the value, the input it needs (extrapolated from
   the steady-state gain near the limit) and the range, unless the scenario opts in with
   ``operating_point.allow_unreachable_setpoint``.
3. **Initialise at u_op**: the mapped input is set to u_op before and during initialisation mode,
   so the FMU's initial equations see the input the loop applies (an FMU that initialises at the
   steady state of its own input start value would otherwise start every record elsewhere).
4. **Verify, then settle if needed**: y(0) is read after initialisation. When it is further than
   ``operating_point.tolerance`` from y_op, u_op is held and the plant simulated until the
   output is steady (at most ``operating_point.settle_time``, default 10 time constants of the
   nominal model); the record starts from there. With ``canGetAndSetFMUState`` the settled state
   is saved once and restored before each record (a restore after which y is not the saved y,
   or the outputs with u_op held for a few steps are not those after the save, did not take
   effect: the FMU is reset instead, and not saved again); otherwise the FMU is reset (re-instantiated
   when its reset fails) and settled again. Still off after settling: a one-line error with
   y(0), y_op, u_op and the time settled.

Every record's start is reported (:class:`RecordStart`): y(0), the settling time used, and how
the start state was obtained.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from .errors import OperatingPointError, PlantError, StepError
from .plant import FMUArchive, FMUPlant, ModelExchange, Signal

__all__ = ["OperatingPoint", "RecordStart", "SetpointCheck", "find_operating_point",
           "settled_output", "check_setpoints", "PlantStarter", "default_settle_time"]


@dataclass(frozen=True)
class OperatingPoint:
    """The operating point of a run (user units) and how u was obtained."""
    y: float
    u: float
    method: str       # "given", "Model Exchange root search", "Co-Simulation steady-state search"


@dataclass(frozen=True)
class RecordStart:
    """How a record's first sample came about."""
    y0: float              # output at the first sample (user units)
    settled_s: float       # time u_op was held before the record (0: none)
    how: str               # e.g. "initialised at u_op", "settled 1200 s at u_op, state restored"


@dataclass(frozen=True)
class SetpointCheck:
    """Steady-state reachability of one set-point value."""
    value: float
    reachable: bool
    u_needed: float        # input that holds it in steady state (extrapolated when unreachable)
    note: str = ""         # e.g. why it could not be checked


def default_settle_time(model_a) -> float:
    """10 time constants of the slowest pole of the nominal model's denominator ``a``."""
    roots = np.roots(np.atleast_1d(np.asarray(model_a, float)))
    rates = np.abs(roots.real[roots.real < 0])
    if rates.size == 0:
        return 10000.0
    return float(10.0 / np.min(rates))


def _step_for(plant: FMUPlant, Ts: float, chunk: float = 10.0) -> float:
    cs = plant.md.coSimulation
    if not getattr(cs, "canHandleVariableCommunicationStepSize", True):
        return Ts
    return Ts * max(1, round(chunk / Ts))


def settled_output(plant: FMUPlant, u: float, Ts: float, window: float = 1000.0,
                   max_time: float = 200000.0, rel_change: float = 1e-10) -> float:
    """Output of the Co-Simulation FMU settled at the constant input u (user units).

    The FMU is reset and initialised with u as input, then stepped (in multiples of Ts) until the
    output changes by less than ``rel_change`` relative over ``window`` seconds.
    """
    plant.reset(inputs=[u])
    h = _step_for(plant, Ts)
    per_window = max(1, int(round(window / h)))
    y_first = y_prev = plant.get_outputs()[0]
    t = 0.0
    changes, runaway = [], False
    while t < max_time:
        try:
            for _ in range(per_window):
                plant.set_inputs([u])
                plant.do_step(h)
            y = plant.get_outputs()[0]
        except StepError as exc:
            m = re.search(r"output '.*' is (nan|inf|-inf)\b", str(exc))
            if m is None:
                raise
            # overflowed within one window, before the runaway check below could see it grow
            raise OperatingPointError(
                f"{plant.path}: at input {u:g} the output overflowed to {m.group(1)} "
                f"at t = {exc.time:g} s (from {y_first:.6g}): the plant looks unstable in open loop "
                "(a parameter left at a default, e.g. a state matrix?), and the steady-state searches "
                "need a stable one; give operating_point.u and nominal.polynomials, and set "
                "operating_point.allow_unreachable_setpoint: true") from exc
        t += per_window * h
        if abs(y - y_prev) <= rel_change * max(1.0, abs(y)):
            return y
        changes.append(abs(y - y_prev))
        y_prev = y
        # the change per window grows geometrically: no steady state to wait for
        runaway = len(changes) >= 4 and all(b > 1.5 * a for a, b in zip(changes[-4:], changes[-3:]))
        if runaway:
            break
    if runaway:
        raise OperatingPointError(
            f"{plant.path}: at input {u:g} the output runs away ({y_first:.6g} -> {y_prev:.6g} in {t:g} s, "
            "faster every window): the plant looks unstable in open loop, and the steady-state searches "
            "need a stable one; give operating_point.u and nominal.polynomials, and set "
            "operating_point.allow_unreachable_setpoint: true")
    raise OperatingPointError(f"{plant.path}: the output did not settle within {max_time:g} s at "
                              f"input {u:g}")


def _range_fmu(inp: Signal, u_range):
    a, b = (u_range[0] * inp.scale + inp.offset, u_range[1] * inp.scale + inp.offset)
    return (min(a, b), max(a, b))


def me_can_vary(archive: FMUArchive, inp: Signal, start_values: dict) -> bool:
    """True when the mapped input is continuous: Model Exchange sets a discrete one only in
    event mode, not in the continuous-time mode in which its derivatives are evaluated."""
    from .plant import _element
    v, _, _ = _element(archive.md, archive.path, Signal.of(inp).name, "input", dict(start_values))
    return v.variability == "continuous"


class _Search:
    """Steady states of one FMU, by Model Exchange where possible, else by simulation."""

    def __init__(self, archive: FMUArchive, inp: Signal, out: Signal, u_range, Ts: float,
                 tolerance: float, start_values: dict):
        self.archive, self.inp, self.out = archive, inp, out
        self.u_range = (float(u_range[0]), float(u_range[1]))
        self.Ts, self.tolerance, self.start_values = Ts, tolerance, dict(start_values)
        self._plant = None
        self._ends = None
        # Model Exchange takes a discrete input only in event mode, not in the continuous-time
        # mode of the root search (the Reference FMUs' Feedthrough refused it there): simulate
        self.has_me = archive.md.modelExchange is not None and me_can_vary(archive, inp, start_values)

    def plant(self) -> FMUPlant:
        if self._plant is None:
            self._plant = FMUPlant(self.archive.path, [self.inp], [self.out], tolerance=self.tolerance,
                                   start_values=self.start_values, instance_name="steady_state",
                                   archive=self.archive)
        return self._plant

    def close(self):
        if self._plant is not None:
            self._plant.close()
            self._plant = None

    def me_input(self, y: float):
        """u (user units) with a steady state at output y, by the Model Exchange root search."""
        if not self.has_me:
            return None
        from .linearize import me_steady_state
        mid = 0.5 * (self.u_range[0] + self.u_range[1])
        me = ModelExchange(self.archive, self.inp, self.out, self.start_values,
                           u_start=mid * self.inp.scale + self.inp.offset)
        try:
            sol = me_steady_state(me, y, _range_fmu(self.inp, self.u_range))
        finally:
            me.close()
        if sol is None:
            return None
        return (sol[1] - self.inp.offset) / self.inp.scale

    def ends(self):
        """Settled outputs at the two ends of the input range (simulated, cached)."""
        if self._ends is None:
            lo, hi = self.u_range
            self._ends = (settled_output(self.plant(), lo, self.Ts), settled_output(self.plant(), hi, self.Ts))
        return self._ends

    def steady_output(self, u: float) -> float:
        """Steady-state output (user units) at the constant input u: the Model Exchange root
        search on the states when the FMU has that interface and it converges, else simulated."""
        if self.has_me:
            from .linearize import me_steady_output
            me = ModelExchange(self.archive, self.inp, self.out, self.start_values,
                               u_start=u * self.inp.scale + self.inp.offset)
            try:
                y = me_steady_output(me, u * self.inp.scale + self.inp.offset)
            finally:
                me.close()
            if y is not None:
                return (y - self.out.offset) / self.out.scale
        return settled_output(self.plant(), u, self.Ts)

    def cs_input(self, y: float) -> float:
        lo, hi = self.u_range
        y_lo, y_hi = self.ends()
        if (y_lo - y) * (y_hi - y) > 0:
            raise self.unreachable(y)
        return float(scipy.optimize.brentq(lambda u: settled_output(self.plant(), u, self.Ts) - y, lo, hi,
                                           xtol=1e-10 * max(1.0, abs(hi - lo)), rtol=1e-12))

    def needed_input(self, y: float) -> float:
        """Input that would hold y, extrapolated from the steady-state gain near the nearer limit."""
        lo, hi = self.u_range
        y_lo, y_hi = self.ends()
        near_hi = abs(y - y_hi) < abs(y - y_lo)
        u_end, y_end = (hi, y_hi) if near_hi else (lo, y_lo)
        du = 0.05 * (hi - lo) * (-1 if near_hi else 1)
        y_in = settled_output(self.plant(), u_end + du, self.Ts)
        gain = (y_end - y_in) / (-du) if du else 0.0
        if gain == 0 or not math.isfinite(gain):
            return float("nan")
        return float(u_end + (y - y_end) / gain)

    def unreachable(self, y: float) -> OperatingPointError:
        lo, hi = self.u_range
        y_lo, y_hi = self.ends()
        need = self.needed_input(y)
        need_s = f"about {need:.4g}" if math.isfinite(need) else "an input"
        return OperatingPointError(
            f"{self.archive.path}: no steady state with {self.out.name} = {y:g} for an input in the "
            f"range [{lo:g}, {hi:g}] (settled outputs {y_lo:.6g} at {lo:g} and {y_hi:.6g} at {hi:g}); "
            f"it needs {need_s} (user units)")


def find_operating_point(archive: FMUArchive, inp, out, y_op: float, u_range, Ts: float,
                         tolerance: float, start_values: dict | None = None,
                         u_given: float | None = None, search: "_Search | None" = None) -> OperatingPoint:
    """u at the operating point (user units), checked to lie inside ``u_range``.

    Model Exchange root search when the FMU has that interface and it converges; otherwise the
    bracketed Co-Simulation search (the FMU initialised at each trial input and simulated until
    its output settles).
    """
    inp, out = Signal.of(inp), Signal.of(out)
    lo, hi = float(u_range[0]), float(u_range[1])
    if u_given is not None:
        if not lo <= u_given <= hi:
            raise OperatingPointError(f"operating_point.u = {u_given:g} is outside plant.input.range "
                                      f"[{lo:g}, {hi:g}]")
        return OperatingPoint(float(y_op), float(u_given), "given")
    own = search is None
    search = search or _Search(archive, inp, out, u_range, Ts, tolerance, start_values or {})
    try:
        u = search.me_input(y_op)
        method = "Model Exchange root search"
        if u is None or not lo <= u <= hi:
            u = search.cs_input(y_op)
            method = "Co-Simulation steady-state search"
    finally:
        if own:
            search.close()
    if not lo <= u <= hi:
        raise OperatingPointError(f"{archive.path}: the operating point {out.name} = {y_op:g} needs "
                                  f"{inp.name} = {u:.6g}, outside plant.input.range [{lo:g}, {hi:g}]")
    return OperatingPoint(float(y_op), float(u), method)


def check_setpoints(search: _Search, values, y_op: float, u_op: float) -> list[SetpointCheck]:
    """Steady-state reachability of every distinct set-point value (user units)."""
    lo, hi = search.u_range
    checks = []
    for v in sorted(set(float(x) for x in values)):
        if v == y_op:
            checks.append(SetpointCheck(v, True, u_op))
            continue
        u = search.me_input(v)
        if u is not None and lo <= u <= hi:
            checks.append(SetpointCheck(v, True, u))
            continue
        y_lo, y_hi = search.ends()
        if (y_lo - v) * (y_hi - v) <= 0:
            checks.append(SetpointCheck(v, True, float("nan") if u is None else u))
        else:
            checks.append(SetpointCheck(v, False, search.needed_input(v)))
    return checks


#: steps of the check that a restored FMU state is the saved one (outputs with u_op held)
PROBE_STEPS = 5


def _same_outputs(a, b) -> bool:
    """The outputs of two probes are the same (a deterministic FMU gives the same bits)."""
    return len(a) == len(b) and all(
        len(x) == len(y) and all(abs(u - v) <= 1e-9 * max(1.0, abs(v)) for u, v in zip(x, y))
        for x, y in zip(a, b))


class PlantStarter:
    """Brings the plant to the operating point before every record (see the module docstring).

    Parameters
    ----------
    plant : FMUPlant
        The Co-Simulation plant, already created (it is initialised here).
    u_op, y_op : float
        The operating point (user units).
    tolerance : float
        Largest accepted |y(0) - y_op| (user units of the output).
    settle_time : float
        Longest time u_op is held to let the plant settle [s].
    Ts : float
        Sampling time; settling steps in whole multiples of it.

    Examples
    --------
    Start a loop of your own at the operating point, as every record of
    :func:`pyid.run_experiment` starts (create the plant with ``initial_inputs=[u_op]``, call
    :meth:`start` before each record):

    >>> import pyid
    >>> sc = pyid.load_scenario("scenarios/reactor_init.yaml")   # initialises ~5 K off
    >>> model0, u_op = pyid.nominal_model(sc)
    >>> s = sc.plant
    >>> with pyid.FMUPlant(sc.fmu_path, [pyid.Signal(s.input.name, s.input.scale, s.input.offset)],
    ...                    [pyid.Signal(s.output.name, s.output.scale, s.output.offset)],
    ...                    initial_inputs=[u_op]) as plant:
    ...     start = pyid.PlantStarter(plant, u_op, sc.operating_point.y, sc.operating_point.tolerance,
    ...                               settle_time=3000.0, Ts=sc.sampling_time).start()
    >>> abs(start.y0 - sc.operating_point.y) <= sc.operating_point.tolerance, start.settled_s > 0
    (True, True)
    """

    def __init__(self, plant: FMUPlant, u_op: float, y_op: float, tolerance: float,
                 settle_time: float, Ts: float):
        self.plant, self.u_op, self.y_op = plant, float(u_op), float(y_op)
        self.tolerance, self.settle_time, self.Ts = float(tolerance), float(settle_time), float(Ts)
        for name, x, ok in (("u_op", self.u_op, math.isfinite(self.u_op)), ("y_op", self.y_op, math.isfinite(self.y_op)),
                            ("tolerance", self.tolerance, self.tolerance > 0 and math.isfinite(self.tolerance)),
                            ("settle_time", self.settle_time, self.settle_time >= 0 and math.isfinite(self.settle_time)),
                            ("Ts", self.Ts, self.Ts > 0 and math.isfinite(self.Ts))):
            if not ok:
                raise OperatingPointError(f"PlantStarter: {name} = {x!r} (u_op, y_op finite; tolerance and "
                                          "Ts > 0; settle_time >= 0)")
        self._saved = None
        self._restore_works = True      # until a restore is seen not to take effect
        self._records = 0

    def _settle(self) -> float:
        """Hold u_op until y is steady and within tolerance, or settle_time has passed."""
        p, Ts = self.plant, self.Ts
        h = _step_for(p, Ts)
        window = max(h, min(self.settle_time / 20.0, 200.0))
        per = max(1, int(round(window / h)))
        t, y_prev = 0.0, p.get_outputs()[0]
        while t < self.settle_time - 1e-9:
            n = min(per, max(1, int(math.ceil((self.settle_time - t) / h - 1e-9))))
            for _ in range(n):
                p.set_inputs([self.u_op])
                p.do_step(h)
            t += n * h
            y = p.get_outputs()[0]
            steady = abs(y - y_prev) <= 0.01 * self.tolerance
            if steady and abs(y - self.y_op) <= self.tolerance:
                break
            y_prev = y
        return t

    def start(self) -> RecordStart:
        """Bring the plant to the operating point for the next record; returns how."""
        p = self.plant
        first = self._records == 0
        self._records += 1
        prefix = "" if self._restore_works else "FMU state restore not used (it did not restore the saved state); "
        if self._saved is not None:
            state, settled, y_saved, probe = self._saved
            p.restore_state(state)
            y0 = p.get_outputs()[0]
            # an FMU that declares canGetAndSetFMUstate but whose restore does not take effect
            # would start the record where the last one ended: checked, then reset instead; and
            # one that restores its output but not a hidden state (a delay line, a second lag)
            # gives other outputs when u_op is held for a few steps than it gave after the save
            if abs(y0 - y_saved) <= 0.01 * self.tolerance and abs(y0 - self.y_op) <= self.tolerance:
                again = self._probe(state)
                if again is not None and _same_outputs(again, probe):
                    return RecordStart(y0, settled, f"settled {settled:g} s at u_op once, FMU state restored")
                prefix = ("FMU state restore incomplete (with u_op held for "
                          f"{PROBE_STEPS} steps the outputs differ from those after the save); ")
            else:
                prefix = (f"FMU state restore ignored (y = {y0:.6g} after it, {y_saved:.6g} when "
                          "saved); ")
            self._saved, self._restore_works = None, False
        if first and p.step_index == 0 and p.time == 0.0 and \
                abs(p.initial_inputs[0] - self.u_op) <= 1e-12 * max(1.0, abs(self.u_op)):
            how = "initialised at u_op"          # the plant was created with u_op as its input
        else:
            how = prefix + ("reset, initialised at u_op" if p.reset(inputs=[self.u_op]) == "reset"
                            else "re-instantiated (reset failed), initialised at u_op")
        y_init = p.get_outputs()[0]
        if abs(y_init - self.y_op) <= self.tolerance:
            # y(0) is at y_op; a hidden state may still not be (a second lag that initialises
            # empty): u_op is held for a few steps, and the plant brought back (_drift)
            drift = self._drift()
            if drift <= 0.01 * self.tolerance:
                return RecordStart(y_init, 0.0, how)
            how += f", y(0) at y_op but not steady (y moved {drift:.3g} in {PROBE_STEPS} steps at u_op)"
        settled = self._settle()
        y0 = p.get_outputs()[0]
        if not abs(y0 - self.y_op) <= self.tolerance:
            raise OperatingPointError(
                f"{p.path}: the plant does not start at the operating point: y(0) = {y_init:.6g} after "
                f"initialisation at u_op = {self.u_op:.6g}, {y0:.6g} after holding u_op for "
                f"{settled:g} s; y_op = {self.y_op:g}, operating_point.tolerance = {self.tolerance:g} "
                "(raise operating_point.settle_time, or check the FMU's initialisation)")
        if p.can_save_state and self._restore_works:
            try:
                state = p.save_state()
                probe = self._probe(state)
            except PlantError:
                state = probe = None
            if probe is not None and abs(p.get_outputs()[0] - y0) <= 0.01 * self.tolerance:
                self._saved = (state, settled, y0, probe)
                return RecordStart(y0, settled, f"{how}, settled {settled:g} s, FMU state saved")
            self._saved = None
        return RecordStart(y0, settled, f"{how}, settled {settled:g} s")

    def _drift(self) -> float:
        """Largest |y - y(0)| over PROBE_STEPS steps at u_op from the initialised plant, which is
        then brought back: restored from a saved copy of its state when the FMU can save it,
        else reset and initialised at u_op again (the same initialisation)."""
        p = self.plant
        y0 = p.get_outputs()[0]
        if p.can_save_state:
            try:
                state = p.save_state()
            except PlantError:
                state = None
            out = self._probe(state) if state is not None else None
            if out is not None and abs(p.get_outputs()[0] - y0) <= 0.01 * self.tolerance:
                return max(abs(o[0] - y0) for o in out)
        out = self._hold()
        p.reset(inputs=[self.u_op])
        if abs(p.get_outputs()[0] - y0) > 0.01 * self.tolerance:
            return float("inf")              # the reset does not initialise where it did: settle
        return max(abs(o[0] - y0) for o in out)

    def _hold(self) -> list:
        """The outputs after each of PROBE_STEPS steps with u_op held, from where the plant is."""
        p, h = self.plant, _step_for(self.plant, self.Ts)
        out = []
        for _ in range(PROBE_STEPS):
            p.set_inputs([self.u_op])
            p.do_step(h)
            out.append(list(p.get_outputs()))
        return out

    def _probe(self, state):
        """The outputs after holding u_op for PROBE_STEPS steps from ``state``; the plant is then
        restored to ``state`` again. None when a restore fails."""
        p = self.plant
        try:
            p.restore_state(state)
            out = self._hold()
            p.restore_state(state)
        except PlantError:
            return None
        return out
