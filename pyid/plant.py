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
import shutil
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

import fmpy
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException

__all__ = ["PlantError", "StepError", "Signal", "FMUPlant", "DEFAULT_TOLERANCE", "inspect_fmu", "read_fmu",
           "check_archive", "extract_fmu", "ARCHIVE_LIMITS"]

#: bounds on an FMU archive, checked before anything is read or extracted: number of members,
#: uncompressed size of one member and of all members together [bytes]
ARCHIVE_LIMITS = {"max_members": 10_000, "max_member_bytes": 512 * 2**20,
                  "max_total_bytes": 1024 * 2**20}

DEFAULT_TOLERANCE = 1e-8
_STATUS = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]


def _label(status: int) -> str:
    return _STATUS[status] if 0 <= status < len(_STATUS) else f"illegal status {status}"


from .errors import PlantError, StepError  # noqa: E402  (re-exported)


@dataclass(frozen=True)
class Signal:
    """A mapped FMU variable: fmu value = scale * user value + offset."""
    name: str
    scale: float = 1.0
    offset: float = 0.0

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


def inspect_fmu(path) -> "fmpy.model_description.ModelDescription":
    """Read and check an FMU file as a Co-Simulation plant; returns its model description."""
    path = Path(path)
    md = read_fmu(path)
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


def _variable(md, path, name: str, role: str):
    vars_ = {v.name: v for v in md.modelVariables}
    if name not in vars_:
        lower = {}
        for n in vars_:
            lower.setdefault(n.lower(), n)
        close = [lower[c] for c in difflib.get_close_matches(name.lower(), list(lower), n=5, cutoff=0.5)]
        hint = f"; close matches: {', '.join(close)}" if close else ""
        raise PlantError(f"{path}: {role} variable '{name}' not found in the FMU{hint}")
    return vars_[name]


class FMUPlant:
    """A Co-Simulation FMU as the plant block: named inputs in, named outputs out, one step."""

    def __init__(self, path, inputs, outputs, tolerance: float = DEFAULT_TOLERANCE,
                 start_values: dict | None = None, instance_name: str = "plant"):
        self.path = Path(path)
        self.md = md = inspect_fmu(self.path)
        self.fmi3 = md.fmiVersion.startswith("3")
        self.inputs = [Signal.of(s) for s in inputs]
        self.outputs = [Signal.of(s) for s in outputs]
        self.tolerance = float(tolerance)
        if not (self.tolerance > 0 and math.isfinite(self.tolerance)):
            raise PlantError(f"{self.path}: tolerance must be positive, got {tolerance}")
        real_types = ("Real", "Float64")
        for sig, role, causalities in [(x, "input", ("input",)) for x in self.inputs] + \
                [(x, "output", ("output", "local")) for x in self.outputs]:
            v = _variable(md, self.path, sig.name, role)
            if v.causality not in causalities or v.type not in real_types:
                raise PlantError(f"{self.path}: {role} '{sig.name}' has causality '{v.causality}' and "
                                 f"type {v.type}; a plant {role} must be a Real with causality "
                                 f"{' or '.join(repr(c) for c in causalities)}")
            if v.variability not in ("continuous", "discrete"):
                raise PlantError(f"{self.path}: {role} '{sig.name}' has variability '{v.variability}'; "
                                 "a mapped signal must be continuous or discrete")
        self.start_values = dict(start_values or {})
        for name in self.start_values:
            v = _variable(md, self.path, name, "start value")
            if v.variability == "constant" or v.causality in ("independent", "calculatedParameter") \
                    or v.type not in real_types:
                raise PlantError(f"{self.path}: cannot set a start value of '{name}' "
                                 f"(causality {v.causality}, variability {v.variability}, type {v.type})")
        self._vr = {v.name: v.valueReference for v in md.modelVariables}
        self._unzip = str(extract_fmu(self.path))      # checked, bounded; removed on error
        try:
            cls = fmpy.fmi3.FMU3Slave if self.fmi3 else fmpy.fmi2.FMU2Slave
            self.fmu = cls(guid=md.guid if not self.fmi3 else md.instantiationToken,
                           unzipDirectory=self._unzip,
                           modelIdentifier=md.coSimulation.modelIdentifier,
                           instanceName=instance_name)
            self.fmu.instantiate()
        except Exception as exc:
            shutil.rmtree(self._unzip, ignore_errors=True)
            raise PlantError(f"{self.path}: cannot load or instantiate the FMU: {exc}") from exc
        n_in, n_out = len(self.inputs), len(self.outputs)
        vr_t = ctypes.c_uint32
        self._in_vr = (vr_t * n_in)(*[self._vr[s.name] for s in self.inputs])
        self._out_vr = (vr_t * n_out)(*[self._vr[s.name] for s in self.outputs])
        self._in_val = (ctypes.c_double * n_in)()
        self._out_val = (ctypes.c_double * n_out)()
        self._in_scale = [(s.scale, s.offset) for s in self.inputs]
        self._out_scale = [(1.0 / s.scale, s.offset) for s in self.outputs]
        # hot path: fmpy's raw ctypes functions (argtypes set by fmpy), status checked here
        raw = self.fmu._functions
        comp = self.fmu.component
        if self.fmi3:
            fset, fget, fdo = raw["fmi3SetFloat64"], raw["fmi3GetFloat64"], raw["fmi3DoStep"]
            ev, term, early, last = (ctypes.c_bool(), ctypes.c_bool(), ctypes.c_bool(), ctypes.c_double())
            refs = (ctypes.byref(ev), ctypes.byref(term), ctypes.byref(early), ctypes.byref(last))
            self._set = lambda: fset(comp, self._in_vr, n_in, self._in_val, n_in)
            self._get = lambda: fget(comp, self._out_vr, n_out, self._out_val, n_out)
            self._do = lambda t, h: fdo(comp, t, h, True, *refs)
        else:
            fset, fget, fdo = raw["fmi2SetReal"], raw["fmi2GetReal"], raw["fmi2DoStep"]
            self._set = lambda: fset(comp, self._in_vr, n_in, self._in_val)
            self._get = lambda: fget(comp, self._out_vr, n_out, self._out_val)
            self._do = lambda t, h: fdo(comp, t, h, True)
        self._initialised = False
        self._fixed_h = None
        try:
            self.initialise()
        except BaseException:          # free the instance and its temporary folder
            self.close()
            raise

    def check_step(self, h: float) -> None:
        """Check the communication step h against the FMU's Co-Simulation capabilities."""
        cs = self.md.coSimulation
        fixed = getattr(cs, "fixedInternalStepSize", None)
        if fixed:
            fixed = float(fixed)         # fmpy keeps the attribute as text
            n = h / fixed
            if abs(n - round(n)) > 1e-9 * max(1.0, n) or round(n) < 1:
                raise PlantError(f"{self.path}: sampling_time {h:g} s is not a whole multiple of the "
                                 f"FMU's fixedInternalStepSize {fixed:g} s")
        if not getattr(cs, "canHandleVariableCommunicationStepSize", True):
            self._fixed_h = h        # every doStep must then use this one step

    # -- lifecycle -----------------------------------------------------------------------------
    def initialise(self, start_values: dict | None = None) -> None:
        """Set start values, enter and exit initialisation at t = 0 with the tolerance."""
        if start_values is not None:
            self.start_values = dict(start_values)
        try:
            for name, value in self.start_values.items():
                vr = [self._vr[name]]
                (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)(vr, [float(value)])
            if self.fmi3:
                self.fmu.enterInitializationMode(tolerance=self.tolerance, startTime=0.0)
            else:
                self.fmu.setupExperiment(tolerance=self.tolerance, startTime=0.0)
                self.fmu.enterInitializationMode()
            self.fmu.exitInitializationMode()
        except FMICallException as exc:
            raise PlantError(f"{self.path}: initialisation failed: {exc}") from exc
        self.time = 0.0
        self.step_index = 0
        self._initialised = True

    def reset(self, start_values: dict | None = None) -> None:
        """Back to t = 0 and re-initialise (FMI reset), optionally with new start values."""
        try:
            self.fmu.reset()
        except FMICallException as exc:
            raise PlantError(f"{self.path}: reset failed: {exc}") from exc
        self.initialise(start_values)

    def close(self) -> None:
        if getattr(self, "fmu", None) is not None:
            try:
                self.fmu.terminate()
            except Exception:
                pass
            try:
                self.fmu.freeInstance()
            except Exception:
                pass
            self.fmu = None
        shutil.rmtree(getattr(self, "_unzip", ""), ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- signals -------------------------------------------------------------------------------
    def set_inputs(self, values) -> None:
        """Set the mapped inputs (user units)."""
        for i, (v, (sc, off)) in enumerate(zip(values, self._in_scale)):
            self._in_val[i] = v * sc + off
        status = self._set()
        if status > 1:
            self._fail(f"fmiSetReal returned {_label(status)}")

    def get_outputs(self) -> list:
        """Read the mapped outputs (user units); NaN or inf is a StepError."""
        status = self._get()
        if status > 1:
            self._fail(f"fmiGetReal returned {_label(status)}")
        out = [(self._out_val[i] - off) * isc for i, (isc, off) in enumerate(self._out_scale)]
        for sig, v in zip(self.outputs, out):
            if not math.isfinite(v):
                self._fail(f"output '{sig.name}' is {v}")
        return out

    def do_step(self, h: float) -> None:
        """Advance the FMU by one communication step h (doStep)."""
        if self._fixed_h is not None and h != self._fixed_h:
            raise PlantError(f"{self.path}: the FMU cannot handle a variable communication step "
                             f"(canHandleVariableCommunicationStepSize=false): {h:g} s after {self._fixed_h:g} s")
        status = self._do(self.time, h)
        if status > 1:
            self._fail(f"doStep from t = {self.time:g} s by h = {h:g} s (step {self.step_index}) "
                       f"returned {_label(status)}", where=False)
        self.time += h
        self.step_index += 1

    def _fail(self, what: str, where: bool = True) -> None:
        loc = f" at t = {self.time:g} s (step {self.step_index})" if where else ""
        raise StepError(f"{self.path}: {what}{loc}", self.time, self.step_index)
