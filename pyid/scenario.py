"""YAML scenario -> validated Scenario object (pydantic schema, errors that name file and key).

Every key is documented in README.md ("Scenario keys"); an unknown key is an error with a
suggestion. Paths (the FMU, the output folder) are relative to the scenario file's folder.
"""
from __future__ import annotations

import difflib
from pathlib import Path
from typing import Literal, Optional, Union

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

__all__ = ["Scenario", "ScenarioError", "load_scenario"]


from .errors import ScenarioError  # noqa: E402  (re-exported)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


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
    start_values: dict[str, float] = Field(default_factory=dict)


class OperatingPoint(_Strict):
    y: float
    u: Optional[float] = None


class SetpointStep(_Strict):
    time: float = Field(ge=0)
    value: float


class NoiseSpec(_Strict):
    sigma: float = Field(0.0, ge=0)
    seed: int = 0


class Polynomials(_Strict):
    num: list[float] = Field(min_length=1)
    den: list[float] = Field(min_length=2)


class Linearise(_Strict):
    start_values: dict[str, float] = Field(default_factory=dict)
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
    rule: Literal["fixed", "zero_overshoot"] = "zero_overshoot"
    factor: float = Field(1.5, ge=1.0)
    max_overshoot_pct: float = Field(0.5, ge=0)


class DesignSpec(_Strict):
    mu: float = Field(gt=0)
    phi: float = Field(gt=0)
    observer: Union[float, list[float]]
    redesign: RedesignSpec = Field(default_factory=RedesignSpec)


class IdentificationSpec(_Strict):
    iterations: int = Field(10, ge=1, le=1000)
    tol: float = Field(0.0, ge=0)
    min_excitation: float = Field(0.05, ge=0, le=1)
    standard_order: int = Field(3, ge=0, le=12)


class OutputSpec(_Strict):
    dir: Optional[str] = None
    figures: bool = True
    flush_every: int = Field(200, ge=1)
    export: bool = False


class Scenario(_Strict):
    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    description: str = ""
    plant: PlantSpec
    operating_point: OperatingPoint
    sampling_time: float = Field(gt=0)
    horizon: float = Field(gt=0)
    setpoint: list[SetpointStep] = Field(min_length=1)
    noise: NoiseSpec = Field(default_factory=NoiseSpec)
    nominal: NominalSpec
    design: DesignSpec
    estimations: int = Field(3, ge=1, le=100)
    identification: IdentificationSpec = Field(default_factory=IdentificationSpec)
    output: OutputSpec = Field(default_factory=OutputSpec)
    source: Optional[str] = Field(None, exclude=True)

    @field_validator("setpoint")
    @classmethod
    def _sorted(cls, v):
        times = [s.time for s in v]
        if times != sorted(times) or times[0] != 0:
            raise ValueError("setpoint steps must start at time 0 and be in increasing time order")
        return v

    @model_validator(mode="after")
    def _steps(self):
        n = self.horizon / self.sampling_time
        if abs(n - round(n)) > 1e-9 * n or round(n) < 10:
            raise ValueError(f"horizon {self.horizon} must be a whole number (>= 10) of sampling_time "
                             f"{self.sampling_time}")
        return self

    # -- derived paths ---------------------------------------------------------------------------
    def path(self, p: str) -> Path:
        base = Path(self.source).parent if self.source else Path.cwd()
        q = Path(p)
        return q if q.is_absolute() else (base / q)

    @property
    def fmu_path(self) -> Path:
        return self.path(self.plant.fmu)

    @property
    def output_dir(self) -> Path:
        return Path(self.output.dir) if self.output.dir else Path("results") / self.name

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


def _format_errors(file: str, exc: ValidationError, model_cls=None) -> str:
    lines = []
    for err in exc.errors():
        loc = tuple(err["loc"])
        key = ".".join(str(p) for p in loc) or "(top level)"
        if err["type"] == "extra_forbidden":
            known = [k for k in _known_keys(model_cls or Scenario, loc) if k != "source"]
            close = difflib.get_close_matches(str(loc[-1]), known, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else f"; allowed keys: {', '.join(known)}"
            lines.append(f"{file}: unknown key '{key}'{hint}")
        elif err["type"] == "missing":
            lines.append(f"{file}: missing required key '{key}'")
        else:
            got = err.get("input")
            got_s = repr(got) if not isinstance(got, (dict, list)) else type(got).__name__
            lines.append(f"{file}: key '{key}': {err['msg']} (got {got_s})")
    return "\n".join(lines)


def load_scenario(path) -> Scenario:
    """Read and validate a scenario YAML file; raises ScenarioError with file, line or key."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read scenario file: {exc.strerror or exc}") from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ScenarioError(f"{path}: malformed YAML{where}: {problem}") from exc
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
