"""YAML scenario -> validated Scenario object (pydantic schema, errors that name file and key).

Every key is documented in README.md ("Scenario keys"); an unknown key is an error with a
suggestion. Paths (the FMU, the output folder) are relative to the scenario file's folder.

Bounds checked here, before any work: every float is finite (no NaN or inf anywhere), a key
appears once per mapping (a duplicate names both lines), set-point times are strictly
increasing and inside the horizon, the scenario name is an identifier (never ``.``, ``..`` or
empty), and the number of steps and the estimated memory of the records stay within
``limits`` (README, "Limits and exit codes").
"""
from __future__ import annotations

import difflib
import math
import os
import re
import typing
from pathlib import Path
from typing import Literal, Optional, Union

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

__all__ = ["Scenario", "ScenarioError", "load_scenario", "read_yaml", "RESERVED_SIGNALS", "NAME_PATTERN"]


from .errors import ScenarioError  # noqa: E402  (re-exported)


def _types(ann) -> set:
    """``ann`` and every type inside it (Optional[list[float]] -> NoneType, list, float ...)."""
    out = {ann}
    for a in typing.get_args(ann):
        out |= _types(a)
    return out


def _bool_at(v, where: str = "") -> Optional[str]:
    """Where in ``v`` a boolean is ("" for v itself, ".k", "[0]"); None when there is none."""
    if isinstance(v, bool):
        return where
    items = v.items() if isinstance(v, dict) else enumerate(v) if isinstance(v, (list, tuple)) else ()
    for k, x in items:
        found = _bool_at(x, f"{where}.{k}" if isinstance(v, dict) else f"{where}[{k}]")
        if found is not None:
            return found
    return None


class _Strict(BaseModel):
    # allow_inf_nan=False: NaN or inf in any float (also inside lists and dicts) is an error
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _no_boolean_for_a_number(cls, v, info):
        """YAML's yes/no/on/off/true/false are booleans, and pydantic takes a boolean for the
        number 1 or 0 (``sampling_time: yes`` ran with 1 s): refused where no boolean belongs."""
        ts = _types(cls.model_fields[info.field_name].annotation)
        if bool in ts:
            return v
        nested = any(isinstance(t, type) and issubclass(t, BaseModel) for t in ts)   # checks its own
        where = "" if isinstance(v, bool) else None if nested else _bool_at(v)
        if where is not None:
            raise ValueError(f"a boolean{f' at {where.lstrip(chr(46))!r}' if where else ''} (YAML's true/false, "
                             "yes/no, on/off) where a number or a name is expected")
        return v


#: a scenario name: a letter or underscore, then letters, digits, ``_`` or ``-`` (so never
#: empty, ``.`` or ``..``, and never a path)
NAME_PATTERN = r"^[A-Za-z_][A-Za-z0-9_-]{0,99}$"

#: signal names the co-simulation itself publishes and records; a monitor may not reuse one
RESERVED_SIGNALS = ("k", "t", "r", "y", "y_dev", "y_meas", "u", "u_dev")


class SignalSpec(_Strict):
    name: str = Field(description="FMU variable name")
    scale: float = Field(1.0, description="fmu value = scale * user value + offset")
    offset: float = Field(0.0, description="see scale")
    unit: Optional[str] = Field(None, pattern=r"^[A-Za-z0-9_/.^()*+-]{1,32}$",
                                description="name of the user unit (documents exported controllers)")

    @field_validator("scale")
    @classmethod
    def _nonzero(cls, v):
        if v == 0:
            raise ValueError("scale must be nonzero")
        return v


class InputSpec(SignalSpec):
    range: tuple[float, float] = Field(description="actuator range [min, max] in user units")

    @field_validator("range")
    @classmethod
    def _ordered(cls, v):
        if not v[0] < v[1]:
            raise ValueError("range must be [min, max] with min < max")
        return v


class PlantSpec(_Strict):
    fmu: str
    input: InputSpec
    output: SignalSpec
    monitor: list[SignalSpec] = Field(default_factory=list)
    tolerance: float = Field(1e-8, gt=0, lt=1)
    start_values: dict[str, Union[float, list[float], list[list[float]]]] = Field(default_factory=dict)

    @field_validator("monitor")
    @classmethod
    def _no_clash(cls, v):
        names = [m.name for m in v]
        for n in names:
            if n in RESERVED_SIGNALS:
                raise ValueError(f"monitor '{n}' clashes with a signal the toolchain records "
                                 f"({', '.join(RESERVED_SIGNALS)}); these names are reserved")
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"monitor {', '.join(repr(d) for d in dup)} is listed more than once")
        return v


class OperatingPoint(_Strict):
    y: float
    u: Optional[float] = None
    tolerance: float = Field(1e-3, gt=0, description="largest accepted |y(0) - y_op| (output units)")
    settle_time: Optional[float] = Field(None, gt=0, description="longest hold of u_op before a "
                                         "record [s]; default 10 time constants of the nominal model")
    allow_unreachable_setpoint: bool = Field(False, description="run even when a set-point value "
                                             "cannot be held with an input inside the range")


class SetpointStep(_Strict):
    time: float = Field(ge=0)
    value: float


class NoiseSpec(_Strict):
    sigma: float = Field(0.0, ge=0)
    seed: int = Field(0, ge=0)          # numpy's generators take no negative seed


class Polynomials(_Strict):
    num: list[float] = Field(min_length=1)
    den: list[float] = Field(min_length=2)

    @model_validator(mode="after")
    def _strictly_proper(self):
        """b/a strictly proper with b nonzero (the model the design and identification take;
        found here, before a run takes its folder)."""
        num = list(self.num)
        while len(num) > 1 and num[0] == 0:
            num.pop(0)
        if self.den[0] == 0:
            raise ValueError("den: the first (highest-power) coefficient must be nonzero")
        if not any(num) or len(num) >= len(self.den):
            raise ValueError(f"num/den must be strictly proper with num nonzero "
                             f"(fewer coefficients in num than in den, highest power first), got "
                             f"num {list(self.num)}, den {list(self.den)}")
        return self


class Linearise(_Strict):
    start_values: dict[str, Union[float, list[float], list[list[float]]]] = Field(default_factory=dict)
    relative_step: float = Field(1e-6, gt=0, lt=1e-2)


class NominalSpec(_Strict):
    polynomials: Optional[Polynomials] = None
    linearise: Optional[Linearise] = None

    @model_validator(mode="after")
    def _one(self):
        if (self.polynomials is None) == (self.linearise is None):
            raise ValueError("give exactly one of 'polynomials' or 'linearise'")
        return self


class RedesignSpec(_Strict):
    rule: Literal["fixed", "zero_overshoot", "evidence", "model_aware"] = "model_aware"
    factor: float = Field(1.5, ge=1.0)
    max_overshoot_pct: float = Field(0.5, ge=0)


class DesignSpec(_Strict):
    mu: float = Field(gt=0)
    phi: float = Field(gt=0)
    observer: Union[float, list[float]]
    redesign: RedesignSpec = Field(default_factory=RedesignSpec)

    @model_validator(mode="after")
    def _weight_ratio(self):
        """The LQ design depends on phi/mu alone; a ratio a double cannot hold (phi: 1e300 with
        mu: 1e-300) fails every design, found here, before a run takes its folder."""
        rho = self.phi / self.mu
        if not (math.isfinite(rho) and 1e-290 <= rho <= 1e290):
            raise ValueError(f"phi/mu = {self.phi:g}/{self.mu:g} is beyond the range of a double's "
                             "ratio (the design needs 1e-290 <= phi/mu <= 1e290; it depends on the ratio alone)")
        return self


class IdentificationSpec(_Strict):
    iterations: int = Field(10, ge=1, le=1000)
    tol: float = Field(0.0, ge=0)
    min_excitation: float = Field(0.05, ge=0, le=1)
    standard_order: int = Field(3, ge=0, le=12)


class OutputSpec(_Strict):
    dir: Optional[str] = Field(None, min_length=1)
    figures: bool = True
    flush_every: int = Field(200, ge=1)
    export: bool = False


class LimitsSpec(_Strict):
    """Bounds on the work of one run, checked before it starts (raise them here on purpose)."""
    max_steps: int = Field(1_000_000, ge=10, description="steps per record")
    max_total_steps: int = Field(10_000_000, ge=10, description="steps of all records together")
    max_memory_mb: float = Field(2000.0, gt=0, description="estimated memory of the records [MB]")


#: estimated bytes per recorded value (row tuples while recording, the DataFrame and model loop
#: kept with each estimation, the identification's arrays). Measured with tracemalloc on the
#: short scenario at 15000 and 30000 steps: the peak grows by ~35 B per value; 64 leaves room
BYTES_PER_VALUE = 64


class Scenario(_Strict):
    """A validated scenario: plant FMU and mapping, operating point, set point, noise, nominal
    model, design weights, number of estimations, identification and output settings.

    Made by :func:`load_scenario` (or ``Scenario.model_validate(dict)``); immutable. The keys
    and their units are those of the YAML file (README.md, "Scenario keys").

    Parameters
    ----------
    name : str
        Result folder name: an identifier (letters, digits, ``_``, ``-``; not ``.`` or ``..``).
    plant, operating_point, setpoint, noise, nominal, design, identification, output
        The sections of the file (pydantic models with the same keys).
    sampling_time : float
        T_s of controller, identifier and communication step [s].
    horizon : float
        Length of one record [s], a whole number of ``sampling_time``.
    estimations : int or "auto"
        Number of records / estimations; ``auto``: run until an estimation improves neither
        the settling time nor J^Delta by more than the margins of :mod:`pyid.campaign`, at most
        ``max_estimations``.
    max_estimations : int
        The most estimations of an ``auto`` campaign (2..100, default 8; checked always, used
        only with ``auto``).

    Examples
    --------
    >>> from pyid import load_scenario
    >>> sc = load_scenario("scenarios/short.yaml")
    >>> sc.design.mu, sc.design.phi, sc.estimations
    (1.0, 1000000.0, 1)
    >>> sc.model_copy(update={"estimations": 2}).estimations
    2

    ``model_copy`` does not validate its update; :func:`pyid.run_experiment` validates the
    scenario it is given again (:func:`revalidated`).
    """
    name: str = Field(pattern=NAME_PATTERN)
    description: str = ""
    plant: PlantSpec
    operating_point: OperatingPoint
    sampling_time: float = Field(gt=0)
    horizon: float = Field(gt=0)
    setpoint: list[SetpointStep] = Field(min_length=1)
    noise: NoiseSpec = Field(default_factory=NoiseSpec)
    nominal: NominalSpec
    design: DesignSpec
    estimations: Union[Literal["auto"], int] = Field(3)
    max_estimations: int = Field(8, ge=2, le=100)
    identification: IdentificationSpec = Field(default_factory=IdentificationSpec)
    output: OutputSpec = Field(default_factory=OutputSpec)
    limits: LimitsSpec = Field(default_factory=LimitsSpec)
    source: Optional[str] = Field(None, exclude=True)

    @field_validator("setpoint")
    @classmethod
    def _sorted(cls, v):
        times = [s.time for s in v]
        if times[0] != 0:
            raise ValueError(f"the first setpoint step must be at time 0 (got {times[0]:g})")
        for j in range(1, len(times)):
            if not times[j] > times[j - 1]:
                what = "duplicate time" if times[j] == times[j - 1] else "time before the previous one"
                raise ValueError(f"setpoint step {j} ({times[j]:g} s): {what}; times must be strictly "
                                 "increasing")
        return v

    @field_validator("estimations", mode="before")
    @classmethod
    def _estimations(cls, v):
        if v == "auto":
            return v
        if isinstance(v, float) and v.is_integer():
            v = int(v)
        if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= 100:
            raise ValueError("estimations must be a whole number in 1..100 or 'auto'")
        return v

    @property
    def max_records(self) -> int:
        """The most records this scenario runs: ``estimations``, or ``max_estimations`` for
        ``auto``."""
        return self.max_estimations if self.estimations == "auto" else int(self.estimations)

    @model_validator(mode="after")
    def _steps(self):
        n = self.horizon / self.sampling_time
        if not math.isfinite(n) or abs(n - round(n)) > 1e-9 * n or round(n) < 10:
            raise ValueError(f"horizon {self.horizon} must be a whole number (>= 10) of sampling_time "
                             f"{self.sampling_time}")
        for j, st in enumerate(self.setpoint):
            k = st.time / self.sampling_time
            if abs(k - round(k)) > 1e-9 * max(1.0, k):
                # the reference changes at a sample; the metrics would count from the given time
                raise ValueError(f"setpoint step {j} ({st.time:g} s) is not at a sample: its time must be "
                                 f"a whole multiple of sampling_time {self.sampling_time:g} s (e.g. "
                                 f"{math.floor(k) * self.sampling_time:g} or {math.ceil(k) * self.sampling_time:g})")
        order = len(self.nominal.polynomials.den) - 1 if self.nominal.polynomials else 1   # linearise: first order
        from .design import DesignError, observer_roots
        try:             # found here, before a run takes its folder (the design of estimation 1 found it)
            observer_roots(self.design.observer, order)
        except DesignError as exc:
            raise ValueError(f"design.observer: {exc}") from None
        last = self.setpoint[-1].time
        if last >= self.horizon:
            raise ValueError(f"setpoint time {last:g} s is not inside the horizon {self.horizon:g} s")
        lim, steps = self.limits, int(round(n))
        if steps > lim.max_steps:
            raise ValueError(f"horizon/sampling_time = {steps} steps per record exceeds "
                             f"limits.max_steps = {lim.max_steps} (raise it on purpose)")
        if steps * self.max_records > lim.max_total_steps:
            raise ValueError(f"{self.max_records} estimations x {steps} steps = {steps * self.max_records} "
                             f"steps exceeds limits.max_total_steps = {lim.max_total_steps} "
                             "(raise it on purpose)")
        mb = self.estimated_memory_mb
        if mb > lim.max_memory_mb:
            raise ValueError(f"the records need about {mb:.0f} MB, more than limits.max_memory_mb = "
                             f"{lim.max_memory_mb:g} (raise it on purpose)")
        return self

    @property
    def estimated_memory_mb(self) -> float:
        """Rough memory of the records: every estimation keeps its record (k, t, 6 signals and
        the monitors per step) and the model loop (6 signals)."""
        values_per_step = (2 + 6 + len(self.plant.monitor) + 6) * self.max_records
        return self.steps * values_per_step * BYTES_PER_VALUE / 1e6

    # -- derived paths ---------------------------------------------------------------------------
    def path(self, p: str) -> Path:
        """A path of the scenario file: ``~`` is the user's home; relative to the file's folder."""
        base = Path(self.source).parent if self.source else Path.cwd()
        q = Path(p).expanduser()
        return q if q.is_absolute() else (base / q)

    @property
    def fmu_path(self) -> Path:
        return self.path(self.plant.fmu)

    @property
    def output_dir(self) -> Path:
        """``output.dir`` relative to the scenario file; default ``results/<name>`` (relative to
        the working directory, as ``make scenario`` expects)."""
        return self.path(self.output.dir) if self.output.dir else Path("results") / self.name

    def setpoint_profile(self) -> list[tuple[float, float]]:
        """The set-point steps as (time [s], value), each time at its sample: k Ts, k =
        round(time / Ts), the very float the loop's t = k Ts takes (a time given as 50.0 with
        Ts = 0.3333333333 is sample 150, 49.999999995 s: compared with t, it fell to 151)."""
        Ts = self.sampling_time
        return [(round(s.time / Ts) * Ts, s.value) for s in self.setpoint]

    @property
    def steps(self) -> int:
        return int(round(self.horizon / self.sampling_time))


def _known_keys(model_cls, loc) -> list[str]:
    """Field names valid at ``loc`` (for suggestions)."""
    cls = model_cls
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        field = cls.model_fields.get(part)
        if field is None:
            return []
        ann = field.annotation
        for cand in getattr(ann, "__args__", ()) + (ann,):
            inner = getattr(cand, "__args__", ())
            for c in (cand,) + inner:
                if isinstance(c, type) and issubclass(c, BaseModel):
                    cls = c
                    break
            else:
                continue
            break
        else:
            return []
    return list(cls.model_fields)


# the loc entries pydantic adds for the branches of a Union (float, list[float] ...): not keys
_UNION_BRANCH = re.compile(r"\A(float|int|str|bool|none|(list|dict|tuple|set|literal|function-\w+|union)\[.*\])\Z")


def _union_errors(errors: list) -> list:
    """One error per key: those of a Union's branches (a value no branch takes, also deeper in
    a branch: the key is the Union's) merged, their messages joined by '; or '."""
    merged: dict = {}
    for err in errors:
        loc = tuple(err["loc"])
        # an unknown key is the last entry, whatever its name (a top-level key 'none' was taken
        # for the None branch of a Union and cut away, found by tests/test_scenario_fuzz.py)
        tags = loc[:-1] if err["type"] == "extra_forbidden" else loc
        cut = next((i for i, p in enumerate(tags) if isinstance(p, str) and _UNION_BRANCH.match(p)), None)
        loc = loc if cut is None else loc[:cut]
        if loc in merged and merged[loc]["type"] not in ("extra_forbidden", "missing") and loc:
            first = merged[loc]
            if err["msg"] not in first["msg"]:
                first["msg"] = f"{first['msg']}; or {err['msg']}"
            continue
        merged[loc] = {**err, "loc": loc}
    return list(merged.values())


def _format_errors(file: str, exc: ValidationError, model_cls=None) -> str:
    lines = []
    for err in _union_errors(exc.errors()):
        loc = tuple(err["loc"])
        key = ".".join(str(p) for p in loc) or "(top level)"
        if err["type"] == "extra_forbidden":
            known = [k for k in _known_keys(model_cls or Scenario, loc) if k != "source"]
            close = difflib.get_close_matches(str(loc[-1]), known, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else f"; allowed keys: {', '.join(known)}"
            lines.append(f"{file}: unknown key '{key}'{hint}")
        elif err["type"] == "missing":
            lines.append(f"{file}: missing required key '{key}'")
        elif not loc:            # a check across keys: its message names them
            msg = err["msg"]
            lines.append(f"{file}: {msg[len('Value error, '):] if msg.startswith('Value error, ') else msg}")
        else:
            got = err.get("input")
            msg = err["msg"]
            msg = msg[len("Value error, "):] if msg.startswith("Value error, ") else msg
            if isinstance(got, dict) and err["type"] == "value_error":
                # a check across the keys of a mapping: its message names them ("(got dict)" said nothing)
                lines.append(f"{file}: key '{key}': {msg}")
                continue
            got_s = repr(got) if not isinstance(got, (dict, list)) else type(got).__name__
            lines.append(f"{file}: key '{key}': {msg} (got {got_s})")
    return "\n".join(lines)


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that refuses a key given twice in one mapping (YAML would keep the last)."""


class _DuplicateKey(yaml.YAMLError):
    def __init__(self, message: str):
        super().__init__(message)
        self.problem = message


def _construct_unique_mapping(loader, node, deep=False):
    # the mapping's own keys, each once; the keys a merge (<<: *anchor) brings in yield to them,
    # as YAML says (they were taken for duplicates of the keys that override them)
    seen = {}
    merges = [k for k, _ in node.value if k.tag == "tag:yaml.org,2002:merge"]
    if len(merges) > 1:              # the later one silently won; merge a list instead: <<: [*a, *b]
        raise _DuplicateKey(f"duplicate key '<<' at line {merges[1].start_mark.line + 1} (first given "
                            f"at line {merges[0].start_mark.line + 1}; merge several with <<: [*a, *b])")
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node, deep=deep)
        try:
            first = seen.get(key)
        except TypeError:            # an unhashable key: let PyYAML report it as usual
            break
        if first is not None:
            raise _DuplicateKey(f"duplicate key '{key}' at line {key_node.start_mark.line + 1} "
                                f"(first given at line {first})")
        seen[key] = key_node.start_mark.line + 1
    loader.flatten_mapping(node)
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                                 _construct_unique_mapping)


def read_yaml(path) -> object:
    """Read a YAML file (UTF-8 text, each key once per mapping); ScenarioError naming the file."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read scenario file: {exc.strerror or exc}") from exc
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not a text (UTF-8 YAML) file: undecodable byte at offset "
                            f"{exc.start}") from None
    if "\x00" in text:
        raise ScenarioError(f"{path}: not a text (YAML) file: it contains NUL bytes")
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)
    except _DuplicateKey as exc:
        raise ScenarioError(f"{path}: {exc.problem}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ScenarioError(f"{path}: malformed YAML{where}: {problem}") from exc
    except (RecursionError, ValueError, TypeError, OverflowError) as exc:
        raise ScenarioError(f"{path}: malformed YAML: {type(exc).__name__}: {exc}") from None


def load_scenario(path) -> Scenario:
    """Read and validate a scenario YAML file.

    Parameters
    ----------
    path : str or pathlib.Path
        The scenario file; the paths inside it (``plant.fmu``, ``output.dir``) are relative to
        its folder. The keys are listed in README.md ("Scenario keys").

    Returns
    -------
    Scenario
        The validated, immutable scenario; ``source`` is ``path``.

    Raises
    ------
    ScenarioError
        Unreadable file, malformed YAML (with line and column), an unknown key (with a close
        match), a missing key or an invalid value (with the key).

    Examples
    --------
    >>> from pyid import load_scenario
    >>> sc = load_scenario("scenarios/short.yaml")
    >>> sc.name, sc.sampling_time, sc.steps, sc.fmu_path.name
    ('short', 1.0, 1500, 'CSTR.fmu')
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ScenarioError(f"load_scenario: path must be a scenario file's path (str or Path), got "
                            f"{type(path).__name__}")
    path = Path(path)
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: a scenario is a YAML mapping of keys, got {type(data).__name__}")
    if "source" in data:
        raise ScenarioError(f"{path}: unknown key 'source' (reserved)")
    try:
        return Scenario.model_validate({**data, "source": str(path)})
    except ValidationError as exc:
        raise ScenarioError(_format_errors(str(path), exc)) from None
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{path}: {exc}") from None


def revalidated(sc: Scenario) -> Scenario:
    """``sc`` validated again, as :func:`load_scenario` validates a file: a Scenario changed
    with ``model_copy(update=...)`` is not (a set-point step off the samples, a horizon that is
    no whole number of samples ran). ScenarioError naming the key."""
    unknown = sorted(set(vars(sc)) - set(type(sc).model_fields))
    if unknown:                      # model_copy(update={"bogus": ...}) keeps it, model_dump drops it
        close = difflib.get_close_matches(unknown[0], list(type(sc).model_fields), n=1)
        raise ScenarioError(f"{sc.source or sc.name} (as changed by model_copy): unknown key "
                            f"'{unknown[0]}'" + (f"; did you mean '{close[0]}'?" if close else ""))
    try:
        return Scenario.model_validate({**sc.model_dump(warnings=False), "source": sc.source})
    except ValidationError as exc:
        raise ScenarioError(_format_errors(f"{sc.source or sc.name} (as changed by model_copy)", exc)) from None
