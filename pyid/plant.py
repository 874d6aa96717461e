"""FMU plant adapter over fmpy: open, check, map names and units, set/step/get, reset.

Any FMI 2.0 or 3.0 Co-Simulation FMU with a binary for this platform can be the plant. Every
check happens when the FMU is opened and fails with a :class:`PlantError` naming the file and
the variable: missing file, not a zip, FMI version, no Co-Simulation interface, no binary for
this platform, unknown variable (with close matches), wrong causality or variability.

Units: a mapped variable may carry ``scale`` and ``offset`` with  fmu = scale * user + offset
(for example cm^3/s -> m^3/s is scale 1e-6; deg C -> K is offset 273.15), so the toolchain works
in its own sensible units whatever the FMU uses.

Tolerance: the integrator inside the FMU takes its tolerance from setupExperiment (FMI 2) or
enterInitializationMode (FMI 3). The adapter always passes one, ``DEFAULT_TOLERANCE`` unless the
scenario says otherwise, so results never depend on an exporter's unset default.

The hot path (``step``) reuses preallocated ctypes arrays and calls the FMI functions directly.
"""
from __future__ import annotations

import ctypes
import difflib
import math
import re
import shutil
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

import fmpy
import numpy as np
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException

__all__ = ["PlantError", "StepError", "Signal", "FMUPlant", "FMUArchive", "DEFAULT_TOLERANCE",
           "inspect_fmu", "read_fmu", "ModelExchange", "check_archive", "extract_fmu", "ARCHIVE_LIMITS"]

#: bounds on an FMU archive, checked before anything is read or extracted: number of members,
#: uncompressed size of one member and of all members together [bytes]
ARCHIVE_LIMITS = {"max_members": 10_000, "max_member_bytes": 512 * 2**20,
                  "max_total_bytes": 1024 * 2**20}

DEFAULT_TOLERANCE = 1e-8

from .errors import PlantError, StepError, one_line  # noqa: E402  (the first two re-exported)
from .fmu_log import FmuLog, status_label as _label  # noqa: E402


@dataclass(frozen=True)
class Signal:
    """A mapped FMU variable: fmu value = scale * user value + offset.

    Parameters
    ----------
    name : str
        The FMU variable's name.
    scale : float, optional
        Factor from the toolchain's units to the FMU's (cm³/s -> m³/s: 1e-6). Default 1.
    offset : float, optional
        Added after scaling (°C -> K: 273.15). Default 0.

    Examples
    --------
    >>> from pyid import Signal
    >>> Signal("q_CH_cmd", scale=1e-6), Signal.of("T")
    (Signal(name='q_CH_cmd', scale=1e-06, offset=0.0), Signal(name='T', scale=1.0, offset=0.0))
    """
    name: str
    scale: float = 1.0
    offset: float = 0.0

    def __post_init__(self):
        def number(x):
            try:
                return None if isinstance(x, bool) else float(x)
            except (TypeError, ValueError):
                return None
        sc, off = number(self.scale), number(self.offset)
        if sc is None or not math.isfinite(sc) or sc == 0:
            raise PlantError(f"Signal '{self.name}': scale must be a finite nonzero number, got {self.scale!r}")
        if off is None or not math.isfinite(off):
            raise PlantError(f"Signal '{self.name}': offset must be a finite number, got {self.offset!r}")

    @staticmethod
    def of(spec) -> "Signal":
        return spec if isinstance(spec, Signal) else Signal(str(spec))


def _platform_dir(fmi_version: str) -> str:
    return fmpy.platform if fmi_version.startswith("2") else fmpy.platform_tuple


def _unsafe_name(name: str) -> str | None:
    """Why a member name may not be extracted (None: it may)."""
    if "\\" in name:
        return "contains a backslash"
    if name.startswith("/") or (len(name) > 1 and name[1] == ":"):
        return "is an absolute path"
    if ".." in name.split("/"):
        return "contains '..'"
    if "\x00" in name:
        return "contains a NUL character"
    return None


def check_archive(path, limits: dict | None = None) -> list:
    """Check an FMU archive before anything is read from it; returns its zip members.

    Parameters
    ----------
    path : path-like
        The FMU file.
    limits : dict, optional
        ``max_members``, ``max_member_bytes``, ``max_total_bytes`` (default
        :data:`ARCHIVE_LIMITS`).

    Raises
    ------
    PlantError
        One line naming the file and the member: missing file, not a zip, too many members, a
        member or the whole archive too large uncompressed, or a member name that is absolute,
        contains ``..`` or a backslash.
    """
    path = Path(path)
    lim = {**ARCHIVE_LIMITS, **(limits or {})}
    if not path.is_file():
        raise PlantError(f"{path}: FMU file not found")
    if not zipfile.is_zipfile(path):
        raise PlantError(f"{path}: not an FMU (not a zip archive)")
    try:
        with zipfile.ZipFile(path) as z:
            infos = z.infolist()
    except (zipfile.BadZipFile, OSError, ValueError) as exc:
        raise PlantError(f"{path}: not a readable zip archive: {exc}") from None
    if len(infos) > lim["max_members"]:
        raise PlantError(f"{path}: the FMU archive has {len(infos)} members, more than the limit "
                         f"{lim['max_members']}")
    total = 0
    for info in infos:
        why = _unsafe_name(info.filename)
        if why:
            raise PlantError(f"{path}: archive member {info.filename!r} {why}; refused")
        if info.file_size > lim["max_member_bytes"]:
            raise PlantError(f"{path}: archive member {info.filename!r} is {info.file_size} bytes "
                             f"uncompressed, more than the limit {lim['max_member_bytes']}")
        total += info.file_size
    if total > lim["max_total_bytes"]:
        raise PlantError(f"{path}: the FMU archive is {total} bytes uncompressed, more than the "
                         f"limit {lim['max_total_bytes']}")
    return infos


def extract_fmu(path, dest=None, limits: dict | None = None) -> Path:
    """Extract a checked FMU archive (see :func:`check_archive`) into ``dest`` (default: a new
    temporary folder) and return the folder.

    Every member is streamed with its size bounded (a member that inflates beyond its declared
    size is refused) and written as a plain file strictly inside the folder. On any error the
    folder (if this function created it) or what was extracted is removed, then
    :class:`PlantError` is raised.
    """
    path = Path(path)
    infos = check_archive(path, limits)
    created = dest is None
    root = Path(tempfile.mkdtemp(prefix="pyid-fmu-")) if created else Path(dest)
    written: list[Path] = []
    try:
        root.mkdir(parents=True, exist_ok=True)
        root_r = root.resolve()
        with zipfile.ZipFile(path) as z:
            for info in infos:
                target = (root_r / info.filename).resolve()
                if root_r != target and root_r not in target.parents:
                    raise PlantError(f"{path}: archive member {info.filename!r} leaves the "
                                     "extraction folder; refused")
                if info.is_dir():
                    target.mkdir(parents=True, exist_ok=True)
                    continue
                target.parent.mkdir(parents=True, exist_ok=True)
                n = 0
                with z.open(info) as src, open(target, "wb") as dst:
                    written.append(target)
                    while True:
                        chunk = src.read(1 << 20)
                        if not chunk:
                            break
                        n += len(chunk)
                        if n > info.file_size:
                            raise PlantError(f"{path}: archive member {info.filename!r} inflates "
                                             f"beyond its declared size {info.file_size}; refused")
                        dst.write(chunk)
                if info.external_attr >> 16 & 0o111:
                    target.chmod(0o755)
    except BaseException as exc:
        if created:
            shutil.rmtree(root, ignore_errors=True)
        else:
            for w in written:
                w.unlink(missing_ok=True)
        if isinstance(exc, PlantError) or not isinstance(exc, Exception):
            raise
        raise PlantError(f"{path}: cannot extract the FMU: {exc}") from None
    return root


def declared_unit(md, name: str) -> str:
    """The unit the model description ``md`` declares for variable ``name`` (its own, else its
    declared type's); for an element ``x[i]`` of an FMI 3 array, the array's; "" when none."""
    import re
    names = {v.name for v in md.modelVariables}
    m = re.fullmatch(r"(.+)\[(\d+)\]", name)
    if name not in names and m:
        name = m.group(1)
    for v in md.modelVariables:
        if v.name == name:
            unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None)
            return unit or ""
    return ""


def read_fmu(path) -> "fmpy.model_description.ModelDescription":
    """Read an FMU file's model description; PlantError for a missing file, not a zip, an archive
    that fails :func:`check_archive`, a broken description or an FMI version other than 2.0 and
    3.0."""
    path = Path(path)
    check_archive(path)
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:  # fmpy raises plain Exceptions for malformed descriptions
        raise PlantError(f"{path}: cannot read modelDescription.xml: {exc}") from exc
    if md.fmiVersion not in ("2.0", "3.0"):
        raise PlantError(f"{path}: FMI version {md.fmiVersion} is not supported (need 2.0 or 3.0)")
    return md


def inspect_fmu(path, md=None) -> "fmpy.model_description.ModelDescription":
    """Read and check an FMU file as a Co-Simulation plant; returns its model description."""
    path = Path(path)
    md = md or read_fmu(path)
    if md.coSimulation is None:
        kinds = [k for k, v in (("Model Exchange", md.modelExchange),
                                ("Scheduled Execution", getattr(md, "scheduledExecution", None))) if v]
        raise PlantError(f"{path}: the FMU has no Co-Simulation interface (it offers "
                         f"{', '.join(kinds) or 'none'}); the plant must be a Co-Simulation FMU")
    pdir = _platform_dir(md.fmiVersion)
    ident = md.coSimulation.modelIdentifier
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
    binary = f"binaries/{pdir}/{ident}{fmpy.sharedLibraryExtension}"
    if binary not in names:
        have = sorted({n.split("/")[1] for n in names if n.startswith("binaries/") and n.count("/") >= 2})
        raise PlantError(f"{path}: no binary for this platform ({binary} missing; the FMU has "
                         f"binaries for: {', '.join(have) or 'no platform'})")
    return md


def check_communication_step(md, path, h: float) -> None:
    """PlantError unless h suits the FMU's Co-Simulation interface (a whole multiple of its
    ``fixedInternalStepSize``, if it declares one)."""
    fixed = getattr(md.coSimulation, "fixedInternalStepSize", None)
    if fixed:
        fixed = float(fixed)         # fmpy keeps the attribute as text
        n = h / fixed
        if abs(n - round(n)) > 1e-9 * max(1.0, n) or round(n) < 1:
            raise PlantError(f"{path}: sampling_time {h:g} s is not a whole multiple of the "
                             f"FMU's fixedInternalStepSize {fixed:g} s")


def _close_matches(md, name: str) -> str:
    lower = {}
    for v in md.modelVariables:
        lower.setdefault(v.name.lower(), v.name)
    base = name.split("[")[0].lower()
    close = [lower[c] for c in difflib.get_close_matches(name.lower(), list(lower), n=5, cutoff=0.5)]
    if not close and base != name.lower():
        close = [lower[c] for c in difflib.get_close_matches(base, list(lower), n=5, cutoff=0.5)]
    return f"; close matches: {', '.join(close)}" if close else ""


def _candidates(md, role: str) -> str:
    """'; the FMU's Real inputs: a, b' for a mapped signal's role ("input", "output", or
    "monitor"/"linearisation output": outputs): what the scenario can map instead."""
    causality = next((c for c in ("input", "output") if role.endswith(c)), None)
    if causality is None:
        return ""
    names = [v.name for v in md.modelVariables if v.causality == causality and v.type in _REAL
             and v.variability in ("continuous", "discrete")]
    if not names:
        return f"; the FMU has no Real {causality} (causality '{causality}')"
    more = f" and {len(names) - 8} more" if len(names) > 8 else ""
    return f"; the FMU's Real {causality}s: {', '.join(names[:8])}{more}"


def _variable(md, path, name: str, role: str):
    """The model variable called ``name`` (an array variable for ``x[2]``); PlantError with close
    matches when there is none."""
    vars_ = {v.name: v for v in md.modelVariables}
    if name in vars_:
        return vars_[name]
    m = _ELEMENT.match(name)
    if m and m.group(1) in vars_ and vars_[m.group(1)].dimensions:
        return vars_[m.group(1)]
    close = _close_matches(md, name)
    raise PlantError(f"{path}: {role} variable '{name}' not found in the FMU"
                     f"{close or _candidates(md, role)}")


_ELEMENT = re.compile(r"^(.+)\[\s*(\d+(?:\s*,\s*\d+)*)\s*\]$")


def _indices(name: str):
    """('x', [i, j]) of an element's name 'x[i,j]' (1-based indices), else None."""
    m = _ELEMENT.match(name)
    return (m.group(1), [int(i) for i in m.group(2).split(",")]) if m else None


def _flat_index(idx, shape) -> int:
    """The row-major flat index (as FMI 3 serialises arrays) of 1-based indices ``idx``."""
    return int(np.ravel_multi_index([i - 1 for i in idx], shape))
_REAL = ("Real", "Float64")
_INTEGER = ("Integer", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64")


def _shape(md, v, start_values: dict) -> tuple:
    """Current shape of variable v: fixed dimensions, or the value of the structural parameter
    that holds each dimension (the scenario's start value when it sets one)."""
    by_vr = {x.valueReference: x for x in md.modelVariables}
    shape = []
    for d in v.dimensions:
        if d.start is not None:
            shape.append(int(d.start))
        else:
            holder = by_vr[d.valueReference]
            shape.append(int(start_values.get(holder.name, holder.start)))
    return tuple(shape)


def _element(md, path, name: str, role: str, start_values: dict):
    """(variable, flat index or None, size): ``x[i,j]`` is element (i, j) (1-based, row-major as
    FMI 3 serialises arrays) of the array variable x; a one-element array may be named plainly."""
    v = _variable(md, path, name, role)
    if not v.dimensions:
        return v, None, 1
    shape = _shape(md, v, start_values)
    size = int(np.prod(shape)) if shape else 1
    if v.name == name:
        if size != 1:
            raise PlantError(f"{path}: {role} '{name}' is an array of shape {shape}; map one element, "
                             f"e.g. '{name}[1]'")
        return v, 0, 1
    idx = _indices(name)[1]
    if len(idx) != len(shape) or any(not 1 <= i <= n for i, n in zip(idx, shape)):
        raise PlantError(f"{path}: {role} '{name}': index out of range for array '{v.name}' of "
                         f"shape {shape} (indices start at 1)")
    return v, _flat_index(idx, shape), size


def _has_text_or_bool(v) -> bool:
    """A str or a bool anywhere in ``v`` (numpy would read "1.5" and True as numbers)."""
    if isinstance(v, (str, bytes, bool, np.bool_)):
        return True
    return isinstance(v, (list, tuple)) and any(_has_text_or_bool(x) for x in v)


def check_start_values(md, path, start_values: dict) -> None:
    """Check parameter overrides against the model description: known, settable, finite, of the
    variable's size (whole arrays) and type; PlantError naming the variable."""
    for name, value in start_values.items():
        v = _variable(md, path, name, "start value")
        if v.name != name:
            raise PlantError(f"{path}: start value '{name}': set the whole array '{v.name}' "
                             "(a list), not one element")
        if v.variability == "constant" or v.causality in ("independent", "calculatedParameter") \
                or v.type not in _REAL + _INTEGER:
            raise PlantError(f"{path}: cannot set a start value of '{name}' "
                             f"(causality {v.causality}, variability {v.variability}, type {v.type})")
        if v.causality in ("output", "local") and getattr(v, "initial", None) == "calculated":
            raise PlantError(f"{path}: cannot set a start value of '{name}': it is an {v.causality} "
                             "the FMU calculates (initial 'calculated'), so the value would be ignored; "
                             "set the parameter it depends on")
        try:
            if _has_text_or_bool(value):
                raise TypeError
            vals = np.ravel(np.asarray(value, dtype=float))
        except (TypeError, ValueError):
            raise PlantError(f"{path}: start value '{name}' must be a number (or a list of numbers "
                             f"for an array), got {value!r}") from None
        if not np.all(np.isfinite(vals)):
            raise PlantError(f"{path}: start value '{name}' is not finite: {value}")
        lo, hi = declared_limits(v)        # FMI: a value outside them is an error; many FMUs
        out = vals[(vals < lo) | (vals > hi)]   # do not check and compute with it anyway
        if out.size:
            where = f" (element {int(np.flatnonzero((vals < lo) | (vals > hi))[0]) + 1})" if vals.size > 1 else ""
            raise PlantError(f"{path}: start value '{name}'{where} = {out[0]:g} is outside "
                             f"[{lo:g}, {hi:g}], the range the FMU declares for it (its min/max)")
        if v.type in _INTEGER and np.any(vals != np.round(vals)):
            raise PlantError(f"{path}: start value '{name}' must be a whole number "
                             f"(type {v.type}), got {value}")
        if v.causality == "structuralParameter" and not md.fmiVersion.startswith("3"):
            raise PlantError(f"{path}: structural parameter '{name}' needs FMI 3")
        size = int(np.prod(_shape(md, v, start_values))) if v.dimensions else 1
        if vals.size != size:
            raise PlantError(f"{path}: start value '{name}' has {vals.size} values; "
                             f"'{name}' has {size} (shape {_shape(md, v, start_values)})")


def _mapped(md, path, sig, role: str, start_values: dict):
    """(variable, flat index, size) of a mapped plant signal, checked: a Real input (role
    "input") or a Real output or local (role "output"), continuous or discrete."""
    causalities = ("input",) if role == "input" else ("output", "local")
    v, flat, size = _element(md, path, sig.name, role, start_values)
    if v.causality in causalities and v.type == "Float32":
        raise PlantError(f"{path}: {role} '{sig.name}' is a Float32; the adapter exchanges Float64 "
                         f"(FMI 3) and Real (FMI 2) signals only{_candidates(md, role)}")
    if v.causality not in causalities or v.type not in _REAL:
        raise PlantError(f"{path}: {role} '{sig.name}' has causality '{v.causality}' and "
                         f"type {v.type}; a plant {role} must be a Real with causality "
                         f"{' or '.join(repr(c) for c in causalities)}{_candidates(md, role)}")
    if v.variability not in ("continuous", "discrete"):
        raise PlantError(f"{path}: {role} '{sig.name}' has variability '{v.variability}'; "
                         "a mapped signal must be continuous or discrete")
    return v, flat, size


def check_mapping(md, path, role: str, signals, start_values: dict) -> None:
    """Check mapped signals (role "input" or "output") against the model description, without
    loading the FMU; PlantError naming the variable (with close matches)."""
    for sig in signals:
        _mapped(md, path, Signal.of(sig), role, start_values)


def declared_limits(v) -> tuple[float, float]:
    """(min, max) an FMU declares for a variable (its own attributes, else its declared type's;
    -inf / inf where none is given)."""
    dt = getattr(v, "declaredType", None)

    def limit(attr, default):
        x = getattr(v, attr, None)
        if x is None and dt is not None:
            x = getattr(dt, attr, None)
        if x is None and attr == "min" and str(getattr(v, "type", "")).startswith("UInt"):
            x = 0           # fmpy reads no min/max of FMI 3 UInt types; their own bound is 0
        try:
            return float(x) if x is not None else default
        except (TypeError, ValueError):
            return default
    return limit("min", -math.inf), limit("max", math.inf)


def check_input_range(md, path, sig, user_range, start_values: dict) -> None:
    """The mapped input's range (user units) must lie inside the min/max the FMU declares for
    the variable: an FMU clamps, or refuses, inputs beyond them, and the records would show
    inputs the plant never received. PlantError naming both ranges and the one to give."""
    sig = Signal.of(sig)
    v, _, _ = _mapped(md, path, sig, "input", start_values)
    vmin, vmax = declared_limits(v)
    if vmin == -math.inf and vmax == math.inf:
        return
    ends = sorted(sig.scale * float(x) + sig.offset for x in user_range)
    slack = 1e-9 * max(1.0, abs(vmin) if math.isfinite(vmin) else 0.0, abs(vmax) if math.isfinite(vmax) else 0.0)
    if ends[0] >= vmin - slack and ends[1] <= vmax + slack:
        return
    # the declared limits in user units (scale may be negative)
    back = sorted((x - sig.offset) / sig.scale for x in (vmin, vmax))
    unit = f" {v.unit}" if getattr(v, "unit", None) else ""
    raise PlantError(f"{path}: input '{sig.name}' is declared within [{vmin:g}, {vmax:g}]{unit}, but "
                     f"the range [{float(user_range[0]):g}, {float(user_range[1]):g}] maps to "
                     f"[{ends[0]:g}, {ends[1]:g}]{unit} (scale {sig.scale:g}, offset {sig.offset:g}): "
                     f"the FMU would clamp or refuse the inputs beyond its limits; give a range "
                     f"inside [{back[0]:.6g}, {back[1]:.6g}]")


def _array_start(v, size: int) -> list:
    """Start values of an array variable as a flat list of floats."""
    if v.start is None:
        return [0.0] * size
    vals = [float(x) for x in str(v.start).split()]
    if len(vals) == 1 and size > 1:
        vals = vals * size
    if len(vals) != size:
        return (vals + [0.0] * size)[:size]
    return vals


def _flat(value) -> list:
    return [float(x) for x in np.ravel(np.asarray(value, dtype=float))]


class FMUArchive:
    """An FMU file read and extracted once per run, shared by every instance made from it (the
    Co-Simulation plant, the Model Exchange evaluator of the steady-state search and the
    linearisation).

    Parameters
    ----------
    path : str or Path
        The FMU file.
    """

    def __init__(self, path):
        self.path = Path(path)
        self.md = read_fmu(self.path)
        self._dir = None

    @property
    def unzip_dir(self) -> str:
        """The folder the FMU is extracted to (extracted on first use)."""
        if self._dir is None:
            self._dir = str(extract_fmu(self.path))    # checked, bounded; removed on error
        return self._dir

    def close(self) -> None:
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class FMUPlant:
    """A Co-Simulation FMU as the plant: named inputs in, named outputs out, one step.

    Opening checks the file, FMI version (2.0 or 3.0), Co-Simulation interface, platform
    binary, and the causality, type and variability of every mapped variable; then the FMU is
    instantiated and initialised at t = 0. Use it as a context manager or call ``close``.
    Initialisation follows the FMI standard's order (docs/method.md, "Operating point"): structural
    parameters in configuration mode (FMI 3), start values after instantiation, then the mapped
    inputs before and during initialisation mode, so the FMU's initial equations see the input
    the loop will apply (``initialise(inputs=...)``).

    Parameters
    ----------
    path : str or pathlib.Path
        The FMU file.
    inputs, outputs : sequence of Signal or str
        The mapped input and output variables (a str is a Signal with scale 1, offset 0).
    tolerance : float, optional
        Tolerance of the FMU's solver (default 1e-8).
    start_values : dict of str to float, optional
        Parameter overrides (FMU units) set before initialisation.
    instance_name : str, optional
        The FMU instance's name.
    archive : FMUArchive, optional
        An FMU already read and extracted (shared with the steady-state search and the
        linearisation); default: read ``path``.
    initial_inputs : sequence of float, optional
        The mapped inputs (user units) set before and during initialisation, e.g. u_op;
        default their start values.

    Raises
    ------
    PlantError
        The file cannot serve as the plant; the message names the file and the variable
        (unknown names come with close matches).

    Examples
    --------
    >>> from pyid import FMUPlant, Signal
    >>> with FMUPlant("fmus/CSTR.fmu", [Signal("q_CH_cmd", scale=1e-6)], ["T"]) as plant:
    ...     y0 = plant.get_outputs()[0]
    ...     plant.set_inputs([1.5]); plant.do_step(1.0)
    ...     t = plant.time
    >>> round(y0, 2), t                      # starts at its operating point, 303.15 K
    (303.15, 1.0)
    """

    def __init__(self, path, inputs, outputs, tolerance: float = DEFAULT_TOLERANCE,
                 start_values: dict | None = None, instance_name: str = "plant",
                 archive: FMUArchive | None = None, initial_inputs=None):
        self._own_archive = archive is None
        self.archive = archive or FMUArchive(path)
        self.path = self.archive.path
        self.md = md = self.archive.md
        try:
            self._setup(md, inputs, outputs, tolerance, start_values, instance_name, initial_inputs)
        except BaseException:
            self.close()
            raise

    def _setup(self, md, inputs, outputs, tolerance, start_values, instance_name, initial_inputs):
        inspect_fmu(self.path, md)
        self.fmi3 = md.fmiVersion.startswith("3")
        for role, sigs in (("inputs", inputs), ("outputs", outputs)):
            if isinstance(sigs, (str, Signal)) or not isinstance(sigs, (list, tuple)):
                raise PlantError(f"{self.path}: FMUPlant {role} must be a list of variable names or "
                                 f"Signals, got {sigs!r}" + (f" (did you mean [{sigs!r}]?)"
                                                             if isinstance(sigs, (str, Signal)) else ""))
        self.inputs = [Signal.of(s) for s in inputs]
        self.outputs = [Signal.of(s) for s in outputs]
        self.tolerance = float(tolerance)
        self.instance_name = instance_name
        if not (self.tolerance > 0 and math.isfinite(self.tolerance)):
            raise PlantError(f"{self.path}: tolerance must be positive, got {tolerance}")
        self.start_values = dict(start_values or {})
        self._check_start_values()
        mapped = [_mapped(md, self.path, sig, role, self.start_values)
                  for sig, role in [(x, "input") for x in self.inputs] + [(x, "output") for x in self.outputs]]
        self._vars = {v.name: v for v in md.modelVariables}
        self._vr = {v.name: v.valueReference for v in md.modelVariables}
        n_in = len(self.inputs)
        in_map, out_map = mapped[:n_in], mapped[n_in:]
        # unique value references in order; each mapped signal is an index into the flat buffer
        self._in_vars, self._in_idx, self._in_size = self._layout(in_map)
        self._out_vars, self._out_idx, self._out_size = self._layout(out_map)
        # the full input arrays: elements the scenario does not map keep their start values
        self._in_buf = (ctypes.c_double * self._in_size)(*self._input_start())
        self._out_val = (ctypes.c_double * self._out_size)()
        self._in_scale = [(s.scale, s.offset) for s in self.inputs]
        self._out_scale = [(1.0 / s.scale, s.offset) for s in self.outputs]
        self._fixed_h = None
        self.fmu = None
        self.reinstantiated = 0
        self.log = FmuLog(self.path, instance_name)    # what the FMU says; quoted in the errors
        self._instantiate()
        self.initialise(inputs=initial_inputs)

    @staticmethod
    def _layout(mapped):
        order, offsets, idx, total = [], {}, [], 0
        for v, flat, size in mapped:
            if v.name not in offsets:
                offsets[v.name] = total
                order.append((v, size))
                total += size
            idx.append(offsets[v.name] + (flat or 0))
        return order, idx, total

    def _input_start(self) -> list:
        return [x for v, size in self._in_vars for x in _input_buffer(v, size, self.start_values)]

    def _check_start_values(self) -> None:
        check_start_values(self.md, self.path, self.start_values)

    def _instantiate(self) -> None:
        md = self.md
        try:
            cls = fmpy.fmi3.FMU3Slave if self.fmi3 else fmpy.fmi2.FMU2Slave
            self.fmu = cls(guid=md.guid if not self.fmi3 else md.instantiationToken,
                           unzipDirectory=self.archive.unzip_dir,
                           modelIdentifier=md.coSimulation.modelIdentifier,
                           instanceName=self.instance_name)
            _instantiate_logged(self.fmu, self.fmi3, self.log)
        except PlantError:
            raise
        except Exception as exc:
            self.fmu = None
            raise PlantError(f"{self.path}: cannot load or instantiate the FMU: "
                             f"{self.log.explain(exc)}") from exc
        self._bind()

    def _bind(self) -> None:
        """Hot path: the FMI functions called with every argument already a ctypes object of
        the type fmpy declares for it; status checked here.

        fmpy sets ``argtypes`` on its functions, so every call converts each argument through
        ``from_param`` in Python: about 0.4 us of the 0.8 us a getReal costs. The hot path calls
        the same C function through a pointer without ``argtypes`` and passes instances of the
        declared types (built once here from fmpy's ``argtypes``, so the C signature is the one
        fmpy checked); ctypes then passes them as they are. The pointers stay valid while
        ``self.fmu`` holds the library (``_instantiate`` binds again after a new instance).
        """
        vr_t = ctypes.c_uint32
        in_vr = (vr_t * len(self._in_vars))(*[v.valueReference for v, _ in self._in_vars])
        out_vr = (vr_t * len(self._out_vars))(*[v.valueReference for v, _ in self._out_vars])
        self._in_vr, self._out_vr = in_vr, out_vr
        raw = self.fmu._functions
        names = (("fmi3SetFloat64", "fmi3GetFloat64", "fmi3DoStep") if self.fmi3
                 else ("fmi2SetReal", "fmi2GetReal", "fmi2DoStep"))
        fset, fget, fdo = (_unchecked(raw[n]) for n in names)
        at = raw[names[0]].argtypes                # (instance, vr*, size_t, double*[, size_t])
        comp, size_t = at[0](self.fmu.component), at[2]
        n_in, n_out = size_t(len(in_vr)), size_t(len(out_vr))
        buf, out = self._in_buf, self._out_val
        dat = raw[names[2]].argtypes               # (instance, t, h, noSetFMUStatePrior..., ...)
        double, true = dat[1], dat[3](True)
        set_args, get_args, do_tail = (comp, in_vr, n_in, buf), (comp, out_vr, n_out, out), (true,)
        if self.fmi3:                              # FMI 3: array sizes, and doStep's results
            set_args += (size_t(self._in_size),)
            get_args += (size_t(self._out_size),)
            ev, term, early, last = (ctypes.c_bool(), ctypes.c_bool(), ctypes.c_bool(), ctypes.c_double())
            do_tail += (ctypes.byref(ev), ctypes.byref(term), ctypes.byref(early), ctypes.byref(last))
        self._raw = (fset, set_args, fget, get_args, fdo, comp, double, do_tail)
        self._set = lambda: fset(*set_args)
        self._get = lambda: fget(*get_args)
        self._do = lambda t, h: fdo(comp, double(t), double(h), *do_tail)

    def check_step(self, h: float) -> None:
        """Check the communication step h against the FMU's Co-Simulation capabilities."""
        check_communication_step(self.md, self.path, h)
        if not getattr(self.md.coSimulation, "canHandleVariableCommunicationStepSize", True):
            self._fixed_h = h        # every doStep must then use this one step

    @property
    def can_save_state(self) -> bool:
        """True when the FMU declares canGetAndSetFMUState."""
        return bool(getattr(self.md.coSimulation, "canGetAndSetFMUstate", False))

    # -- lifecycle -----------------------------------------------------------------------------
    def _set_values(self, items) -> None:
        _set_named(self.fmu, self.fmi3, self._vars, items)

    def initialise(self, start_values: dict | None = None, inputs=None) -> None:
        """Initialise at t = 0: structural parameters in configuration mode (FMI 3), start values,
        then the mapped ``inputs`` (user units; default: their start values) before and during
        initialisation mode, then exit initialisation with the tolerance."""
        if start_values is not None:
            self.start_values = dict(start_values)
            self._check_start_values()
        if inputs is not None:
            if len(inputs) != len(self.inputs):
                raise PlantError(f"{self.path}: {len(inputs)} input values for {len(self.inputs)} mapped "
                                 f"input(s) ({', '.join(s.name for s in self.inputs)})")
            for i, (v, (sc, off)) in enumerate(zip(inputs, self._in_scale)):
                x = float(v)
                if not math.isfinite(x):
                    raise PlantError(f"{self.path}: input '{self.inputs[i].name}' = {v} is not finite")
                self._in_buf[self._in_idx[i]] = x * sc + off
        structural = [(n, x) for n, x in self.start_values.items()
                      if self._vars[n].causality == "structuralParameter"]
        others = [(n, x) for n, x in self.start_values.items()
                  if self._vars[n].causality != "structuralParameter"]
        step = "start values"
        try:
            if structural:
                step = "configuration mode (structural parameters)"
                self.fmu.enterConfigurationMode()
                self._set_values(structural)
                self.fmu.exitConfigurationMode()
            step = "start values"
            self._set_values(others)
            step = "inputs before initialisation"
            if not self.fmi3 and self._in_size:
                self._set_inputs_checked()
            step = "initialisation mode"
            if self.fmi3:
                self.fmu.enterInitializationMode(tolerance=self.tolerance, startTime=0.0)
            else:
                self.fmu.setupExperiment(tolerance=self.tolerance, startTime=0.0)
                self.fmu.enterInitializationMode()
            step = "inputs in initialisation mode"
            if self._in_size:
                self._set_inputs_checked()
            step = "exitInitializationMode"
            self.fmu.exitInitializationMode()
        except (FMICallException, AttributeError, ValueRefused) as exc:
            raise PlantError(f"{self.path}: initialisation failed ({step}): "
                             f"{self.log.explain(exc)}") from exc
        self.log.raise_pending()              # an FmuWarning a filter made an error
        self.time = 0.0
        self.step_index = 0
        self._initialised = True
        self.initial_inputs = [(self._in_buf[j] - off) / sc
                               for j, (sc, off) in zip(self._in_idx, self._in_scale)]

    def _set_inputs_checked(self) -> None:
        status = self._set()
        if status > 1:
            raise FMICallException(function="fmiSetReal (inputs)", status=status)

    def reset(self, start_values: dict | None = None, inputs=None) -> str:
        """Back to t = 0 and re-initialise, optionally with new start values and inputs.

        Uses fmi2Reset / fmi3Reset; when the FMU's reset fails, the instance is freed and
        instantiated again. Returns ``"reset"`` or ``"re-instantiated"``.
        """
        how = "reset"
        try:
            self.fmu.reset()
        except FMICallException:
            how = "re-instantiated"
            self.log.forget()              # handled: its complaint belongs to no later error
            self._free()
            self._instantiate()
            self.reinstantiated += 1
        self.initialise(start_values, inputs)
        return how

    def save_state(self):
        """The FMU's internal state (fmiGetFMUstate) and the adapter's time; see restore_state."""
        if not self.can_save_state:
            raise PlantError(f"{self.path}: the FMU cannot get and set its state "
                             "(canGetAndSetFMUState is not true)")
        try:
            return (self.fmu.getFMUState(), self.time)
        except FMICallException as exc:
            raise PlantError(f"{self.path}: fmiGetFMUstate failed: {self.log.explain(exc)}") from exc

    def restore_state(self, saved) -> None:
        """Restore a state from :meth:`save_state`; the step counter starts again at 0."""
        state, time = saved
        try:
            self.fmu.setFMUState(state)
        except FMICallException as exc:
            raise PlantError(f"{self.path}: fmiSetFMUstate failed: {self.log.explain(exc)}") from exc
        self.time = time
        self.step_index = 0

    def _free(self) -> None:
        self.fmu = _free_instance(getattr(self, "fmu", None))
        if getattr(self, "log", None) is not None:
            self.log.forget()              # what terminate and free said belongs to no error
        self._raw = None                   # hot paths check it: no call into a freed instance

        def closed(*_):                    # set_inputs, get_outputs, do_step after close: the
            raise PlantError(f"{self.path}: the FMU instance is closed")   # C calls segfaulted
        self._set = self._get = self._do = closed

    def close(self) -> None:
        self._free()
        if getattr(self, "_own_archive", False) and getattr(self, "archive", None) is not None:
            self.archive.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- signals -------------------------------------------------------------------------------
    def set_inputs(self, values) -> None:
        """Set the mapped inputs (user units), one value per mapped input, in their order."""
        if not hasattr(values, "__len__"):
            raise PlantError(f"{self.path}: set_inputs: give a list of values (one per mapped input "
                             f"{[s.name for s in self.inputs]}), got {values!r}")
        if len(values) != len(self._in_idx):        # zip() would drop the extra ones silently
            raise PlantError(f"{self.path}: set_inputs: {len(values)} values for the "
                             f"{len(self._in_idx)} mapped inputs {[s.name for s in self.inputs]}")
        if not all(map(math.isfinite, values)):      # one C-level pass in the hot loop
            i, v = next((i, v) for i, v in enumerate(values) if not math.isfinite(v))
            self._fail_input(i, v)
        buf = self._in_buf
        for j, v, (sc, off) in zip(self._in_idx, values, self._in_scale):
            buf[j] = v * sc + off
        status = self._set()
        if status > 1:
            self._fail(f"fmiSetReal returned {_label(status)}")

    def get_outputs(self) -> list:
        """Read the mapped outputs (user units); NaN or inf is a StepError."""
        status = self._get()
        if status > 1:
            self._fail(f"fmiGetReal returned {_label(status)}")
        val = self._out_val
        out = [(val[j] - off) * isc for j, (isc, off) in zip(self._out_idx, self._out_scale)]
        if not all(map(math.isfinite, out)):         # one C-level pass in the hot loop
            self._fail_outputs(out)
        return out

    def do_step(self, h: float) -> None:
        """Advance the FMU by one communication step h (doStep)."""
        if self._fixed_h is not None and h != self._fixed_h:
            self._fail_fixed_h(h)
        status = self._do(self.time, h)
        if status > 1:
            self._fail_step(h, status)
        if self.log.pending is not None:       # an FmuWarning a filter made an error
            self.log.raise_pending()
        self.time += h
        self.step_index += 1

    def hot_path(self, h: float):
        """(read, advance) for a loop that steps by h every period: the same calls, checks and
        floats as ``get_outputs`` and ``set_inputs`` + ``do_step(h)``, without their generic
        per-call work (zips, list building, method lookups).

        ``read()`` returns the mapped outputs (user units) as a tuple; ``advance(u)`` sets the
        one mapped input to u (user units) and steps by h. Written out for one input and one or
        two outputs (the toolchain's loops), a generic tuple otherwise. They follow a ``reset``
        that re-instantiates the FMU; after ``close`` they raise :class:`PlantError`.

        Parameters
        ----------
        h : float
            The communication step [s] of every ``advance``.

        Returns
        -------
        tuple of (callable, callable) or None
            None when the plant does not have exactly one input, or when ``get_outputs``,
            ``set_inputs`` or ``do_step`` is not this class's own (a subclass or a patch
            replaced it): the caller then calls those methods, so the replacement is honoured.

        Examples
        --------
        >>> from pyid import FMUPlant, Signal
        >>> with FMUPlant("fmus/CSTR.fmu", [Signal("q_CH_cmd", scale=1e-6)], ["T"]) as plant:
        ...     read, advance = plant.hot_path(1.0)
        ...     advance(1.5); y = read()
        ...     t = plant.time
        >>> len(y), t
        (1, 1.0)
        """
        cls = type(self)
        if len(self.inputs) != 1 or any(getattr(cls, m.__name__) is not m for m in _HOT_METHODS):
            return None
        isfinite = math.isfinite
        buf, (j_in,), ((sc, off),) = self._in_buf, self._in_idx, self._in_scale
        val, idx, scales = self._out_val, self._out_idx, self._out_scale
        raw = fset = set_args = fget = get_args = fdo = comp = double = do_tail = ch = None
        log = self.log

        def bind():
            """Take the current instance's functions (again after a reset re-instantiated it)."""
            nonlocal raw, fset, set_args, fget, get_args, fdo, comp, double, do_tail, ch
            if self._raw is None:
                raise PlantError(f"{self.path}: the FMU instance is closed")
            raw = self._raw
            fset, set_args, fget, get_args, fdo, comp, double, do_tail = raw
            ch = double(h)
        bind()

        def advance(u):
            if self._raw is not raw:
                bind()
            if not isfinite(u):
                self._fail_input(0, u)
            buf[j_in] = u * sc + off
            status = fset(*set_args)
            if status > 1:
                self._fail(f"fmiSetReal returned {_label(status)}")
            if self._fixed_h is not None and h != self._fixed_h:
                self._fail_fixed_h(h)
            t = self.time
            status = fdo(comp, double(t), ch, *do_tail)
            if status > 1:
                self._fail_step(h, status)
            if log.pending is not None:            # as do_step: a warning made an error
                log.raise_pending()
            self.time = t + h                      # as do_step's self.time += h
            self.step_index += 1

        # one read() per output count; their first lines (rebind, getReal, status) repeat on
        # purpose: a shared helper would be one more Python call in every step
        if len(idx) == 1:
            (j0,), ((i0, o0),) = idx, scales

            def read():
                if self._raw is not raw:
                    bind()
                status = fget(*get_args)
                if status > 1:
                    self._fail(f"fmiGetReal returned {_label(status)}")
                y0 = (val[j0] - o0) * i0
                if not isfinite(y0):
                    self._fail_outputs((y0,))
                return (y0,)
        elif len(idx) == 2:
            (j0, j1), ((i0, o0), (i1, o1)) = idx, scales

            def read():
                if self._raw is not raw:
                    bind()
                status = fget(*get_args)
                if status > 1:
                    self._fail(f"fmiGetReal returned {_label(status)}")
                y0, y1 = (val[j0] - o0) * i0, (val[j1] - o1) * i1
                if not (isfinite(y0) and isfinite(y1)):
                    self._fail_outputs((y0, y1))
                return y0, y1
        else:
            pairs = tuple(zip(idx, scales))

            def read():
                if self._raw is not raw:
                    bind()
                status = fget(*get_args)
                if status > 1:
                    self._fail(f"fmiGetReal returned {_label(status)}")
                out = tuple([(val[j] - off) * isc for j, (isc, off) in pairs])
                if not all(map(isfinite, out)):
                    self._fail_outputs(out)
                return out
        return read, advance

    def _fail_input(self, i: int, v) -> None:
        self._fail(f"input '{self.inputs[i].name}' is {v} (not set)")

    def _fail_outputs(self, out) -> None:
        """StepError naming the first output of ``out`` that is NaN or inf."""
        for sig, v in zip(self.outputs, out):
            if not math.isfinite(v):
                self._fail(f"output '{sig.name}' is {v}")

    def _fail_fixed_h(self, h: float) -> None:
        raise PlantError(f"{self.path}: the FMU cannot handle a variable communication step "
                         f"(canHandleVariableCommunicationStepSize=false): {h:g} s after {self._fixed_h:g} s")

    def _fail_step(self, h: float, status: int) -> None:
        self._fail(f"doStep from t = {self.time:g} s by h = {h:g} s (step {self.step_index}) "
                   f"returned {_label(status)}", where=False)

    def _fail(self, what: str, where: bool = True) -> None:
        loc = f" at t = {self.time:g} s (step {self.step_index})" if where else ""
        raise StepError(f"{self.path}: {what}{loc}{self.log.quote()}", self.time, self.step_index)


#: the methods :meth:`FMUPlant.hot_path` writes out; replaced ones (a subclass, a patch) turn it off
_HOT_METHODS = (FMUPlant.get_outputs, FMUPlant.set_inputs, FMUPlant.do_step)


class ModelExchange:
    """Model Exchange evaluator of an FMU (FMI 2.0 or 3.0): f(x, u) and y(x, u) at t = 0.

    Used by the steady-state search and the linearisation; never for the records (those use the
    Co-Simulation interface). Inputs and outputs are in FMU units; ``inp`` and ``out`` are the
    mapped variables (a scalar or an element ``x[i]`` of an FMI 3 array).

    Parameters
    ----------
    archive : FMUArchive
        The FMU, extracted once per run.
    inp, out : Signal
        The mapped input and output.
    start_values : dict
        Parameter overrides applied before initialisation.
    u_start : float, optional
        The input (FMU units) set before and during initialisation.
    """

    def __init__(self, archive: FMUArchive, inp, out, start_values: dict, u_start=None):
        md = archive.md
        path = archive.path
        if md.modelExchange is None:
            raise PlantError(f"{path}: the FMU has no Model Exchange interface; give "
                             "nominal.polynomials (and operating_point.u, or let the Co-Simulation "
                             "steady-state search find it)")
        self.md, self.path = md, path
        self.fmi3 = md.fmiVersion.startswith("3")
        self.inp, self.out = Signal.of(inp), Signal.of(out)
        sv = dict(start_values)
        vin, self._iu, nin = _element(md, path, self.inp.name, "linearisation input", sv)
        if vin.variability != "continuous":
            raise PlantError(f"{path}: input '{self.inp.name}' is {vin.variability}: the Model Exchange "
                             "interface takes it only in event mode, so the linearisation cannot vary it "
                             "in continuous time; give nominal.polynomials")
        vout, self._iy, nout = _element(md, path, self.out.name, "linearisation output", sv)
        self._iu, self._iy = self._iu or 0, self._iy or 0
        for name in sv:
            _variable(md, path, name, "linearisation start value")
        vars_ = {v.name: v for v in md.modelVariables}
        self.nx = int(md.numberOfContinuousStates)
        self.state_names = [d.variable.derivative.name if d.variable.derivative is not None else d.variable.name
                            for d in md.derivatives]
        cls = fmpy.fmi3.FMU3Model if self.fmi3 else fmpy.fmi2.FMU2Model
        token = md.instantiationToken if self.fmi3 else md.guid
        self.fmu = cls(guid=token, unzipDirectory=archive.unzip_dir,
                       modelIdentifier=md.modelExchange.modelIdentifier, instanceName="model_exchange")
        self.log = FmuLog(path, "model_exchange")     # what the FMU says; quoted in the errors
        self._get = self.fmu.getFloat64 if self.fmi3 else (lambda vr, n: self.fmu.getReal(vr))
        self._setr = self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal
        self.vr_u, self.vr_y = [vin.valueReference], [vout.valueReference]
        self._nu, self._ny = nin, nout
        self._ubuf = _input_buffer(vin, nin, sv)
        try:
            _instantiate_logged(self.fmu, self.fmi3, self.log)
            structural = [(n, x) for n, x in sv.items() if vars_[n].causality == "structuralParameter"]
            if structural:
                self.fmu.enterConfigurationMode()
                _set_named(self.fmu, self.fmi3, vars_, structural)
                self.fmu.exitConfigurationMode()
            _set_named(self.fmu, self.fmi3, vars_,
                       [(n, x) for n, x in sv.items() if vars_[n].causality != "structuralParameter"])
            if u_start is not None:
                self._ubuf[self._iu] = float(u_start)
                if not self.fmi3:
                    self._set_u()
            if self.fmi3:
                self.fmu.enterInitializationMode(startTime=0.0)
            else:
                self.fmu.setupExperiment(startTime=0.0)
                self.fmu.enterInitializationMode()
            if u_start is not None:
                self._set_u()
            self.fmu.exitInitializationMode()
            if self.fmi3:
                self.fmu.updateDiscreteStates()
                # the number of states after configuration: structural parameters (array sizes)
                # may have changed the one the model description gives for their defaults
                self.nx = int(self.fmu.getNumberOfContinuousStates())
                if self.nx != len(self.state_names):
                    self.state_names = [f"x[{i + 1}]" for i in range(self.nx)]
            self.fmu.enterContinuousTimeMode()
            self._x = (ctypes.c_double * max(self.nx, 1))()
            self._dx = (ctypes.c_double * max(self.nx, 1))()
            self.fmu.getContinuousStates(self._x, self.nx)
            self.x0 = np.array(self._x[:self.nx])
            self.u0 = self._get(self.vr_u, self._nu)[self._iu]
        except (FMICallException, ValueRefused) as exc:
            why = self.log.explain(exc)
            self.close()
            raise PlantError(f"{path}: Model Exchange initialisation failed: {why}") from exc
        except Exception as exc:       # fmpy's "Failed to instantiate FMU"
            why = self.log.explain(exc)
            self.close()
            if why == str(exc):        # the FMU said nothing: the error as it is
                raise
            raise PlantError(f"{path}: Model Exchange initialisation failed: {why}") from exc
        except BaseException:
            self.close()
            raise

    def _set_u(self):
        self._setr(self.vr_u, list(self._ubuf))

    def eval(self, x, u_fmu):
        """(dx/dt, y) at states x and input u (FMU units)."""
        self._x[:self.nx] = list(map(float, x))
        self.fmu.setContinuousStates(self._x, self.nx)
        self._ubuf[self._iu] = float(u_fmu)
        self._set_u()
        if self.fmi3:
            self.fmu.getContinuousStateDerivatives(self._dx, self.nx)
        else:
            self.fmu.getDerivatives(self._dx, self.nx)
        return np.array(self._dx[:self.nx]), self._get(self.vr_y, self._ny)[self._iy]

    def close(self):
        self.fmu = _free_instance(getattr(self, "fmu", None))


def _unchecked(fn):
    """The C function of fmpy's ``fn`` as a pointer without ``argtypes`` (returns the int
    status); its arguments must be ctypes instances of the declared types (see FMUPlant._bind)."""
    return ctypes.CFUNCTYPE(ctypes.c_int)(ctypes.cast(fn, ctypes.c_void_p).value)


def _instantiate_logged(fmu, fmi3: bool, log: FmuLog) -> None:
    """fmpy's instantiate with the instance's messages going to ``log``."""
    if fmi3:
        fmu.instantiate(logMessage=log.fmi3_callback())
    else:
        fmu.instantiate(callbacks=log.fmi2_callbacks())


def _free_instance(fmu) -> None:
    """Terminate and free an fmpy instance, ignoring the FMU's complaints; returns None."""
    if fmu is not None:
        for call in (fmu.terminate, fmu.freeInstance):
            try:
                call()
            except Exception:
                pass
    return None


def _input_buffer(v, size, start_values) -> list:
    """Values of input variable v before the loop sets it: the scenario's start value, else the
    FMU's (a whole array for an FMI 3 array variable)."""
    if v.name in start_values:
        return _flat(start_values[v.name])
    if v.dimensions:
        return _array_start(v, size)
    return [float(v.start) if v.start is not None else 0.0]


class ValueRefused(Exception):
    """The FMU refused a start value (its set call failed); the message names it."""


def _set_named(fmu, fmi3: bool, vars_: dict, items) -> None:
    """Set start values one variable at a time; ValueRefused names the one the FMU refused."""
    for name, value in items:
        v = vars_[name]
        real = v.type in _REAL
        vals = _flat(value) if real else [int(round(x)) for x in _flat(value)]
        try:
            if real:
                (fmu.setFloat64 if fmi3 else fmu.setReal)([v.valueReference], vals)
            else:
                getattr(fmu, f"set{v.type}" if fmi3 else "setInteger")([v.valueReference], vals)
        except FMICallException as exc:
            shown = value if real else vals if v.dimensions else vals[0]
            raise ValueRefused(f"the FMU refused the start value {name} = {one_line(shown, 60)}: "
                               f"{str(exc).rstrip('.')}") from exc
