"""The toolchain's exceptions: one base class, :class:`PyidError`, and a subclass per concept.

Every error the toolchain raises on purpose derives from :class:`PyidError`, so a script or the
command line can catch them all with one ``except``. Each message is one line that names the
file, key or variable concerned and what was expected. ``exit_code`` is the exit status of the
command line for that kind of error (see README, "Exit codes").

The specific classes stay importable from their concept's module (``pyid.plant.PlantError``,
``pyid.scenario.ScenarioError``, ...), which re-export them from here.

Examples
--------
>>> from pyid.errors import PyidError, ScenarioError
>>> issubclass(ScenarioError, PyidError) and issubclass(ScenarioError, ValueError)
True
"""
from __future__ import annotations

__all__ = ["PyidError", "ScenarioError", "PlantError", "StepError", "RunError", "DesignError",
           "PolynomialError", "IdentificationError", "ExcitationError", "UnstableModelError",
           "ExperimentError", "OperatingPointError", "SweepError", "ExportError", "WiringError",
           "GoldenError", "ResultsError", "ResultsLockedError", "GoalNotReachedError", "Interrupted"]


def one_line(value, limit: int) -> str:
    """``value`` as text for a one-line message: whitespace runs collapsed, at most ``limit``
    characters (cut with "…")."""
    text = " ".join(str(value).split())
    return text if len(text) <= limit else text[:limit - 1] + "…"


class PyidError(Exception):
    """Base class of every error the toolchain raises on purpose (CLI exit code 2).

    Parameters
    ----------
    message : str
        One line naming the file, key or variable concerned and what was expected.

    Examples
    --------
    >>> import pyid
    >>> try:
    ...     pyid.lq_design([1, 0.01], [-1], mu=0.0, phi=1.0, observer=-0.1)
    ... except pyid.PyidError as exc:
    ...     print(type(exc).__name__, exc.exit_code)
    DesignError 2
    """
    exit_code = 2


class ScenarioError(PyidError, ValueError):
    """A scenario or sweep file is malformed or invalid; the message names the file and key."""


class PlantError(PyidError, RuntimeError):
    """The FMU cannot serve as the plant (file, format, platform, variables)."""


class StepError(PlantError):
    """The FMU failed during a step; ``time`` and ``step_index`` say where."""

    def __init__(self, message: str, time: float, step_index: int):
        super().__init__(message)
        self.time = time
        self.step_index = step_index


class OperatingPointError(PlantError):
    """The operating point cannot be found, reached or held (range, set point, settling)."""


class RunError(PyidError, RuntimeError):
    """A co-simulation run stopped before its end; ``step`` and ``time`` say where."""

    def __init__(self, message: str, step: int, time: float):
        super().__init__(message)
        self.step = step
        self.time = time


class PolynomialError(PyidError, ValueError):
    """A polynomial operation is not defined for its arguments (degree, division, roots)."""


class DesignError(PyidError, ValueError):
    """The LQ design or its checks failed (properness, stability, Bezout identity)."""


class IdentificationError(PyidError, ValueError):
    """The identification cannot proceed on this record."""


class ExcitationError(IdentificationError):
    """The record does not excite the regression (no reference in x = P u + Q y)."""


class UnstableModelError(IdentificationError):
    """An intermediate model that the in-loop controller does not stabilise, after damping."""


class ExperimentError(PyidError, RuntimeError):
    """The experiment cannot continue; the message says at which estimation and why."""


class SweepError(PyidError, RuntimeError):
    """A sweep cannot start or finish (cluster, environment, variants)."""


class ExportError(PyidError, RuntimeError):
    """A controller cannot be exported (results folder, estimation, build)."""


class WiringError(PyidError, ValueError):
    """Blocks of a co-simulation read signals that no block publishes, or publish one twice; or a
    block or the master loop got an argument it cannot use (a negative sigma, Ts <= 0, ...)."""


class GoldenError(PyidError, ValueError):
    """Golden results cannot be blessed or compared (reason, folder, run status)."""


class ResultsError(PyidError, RuntimeError):
    """A results folder cannot be used: not a folder, not writable, or not a pyid result folder."""


class ResultsLockedError(ResultsError):
    """Another run holds the results folder (its lock file names the PID)."""


class GoalNotReachedError(PyidError, RuntimeError):
    """The run finished but did not do what was asked (a set point never reached): exit code 3."""
    exit_code = 3


class Interrupted(BaseException):
    """The run was stopped by SIGINT or SIGTERM; exit code 128 + signal number (130 / 143).

    Derives from BaseException, like KeyboardInterrupt, on purpose: an interruption is not an
    error, and no ``except Exception`` on the way (a comparison that must never stop the run, a
    wrapper that turns FMU failures into PlantError) may swallow or relabel it.
    """

    def __init__(self, signum: int, where: str):
        import signal as _signal
        self.signum = signum
        self.signame = _signal.Signals(signum).name
        self.where = where
        self.exit_code = 128 + signum
        super().__init__(f"interrupted at {where} ({self.signame})")
