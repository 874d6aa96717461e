"""Where the project's repository is, for the commands that need more than the installed package.

``pyid run``, ``sweep`` and ``export`` need only the package and the user's files. ``check`` and
``bless`` (the golden results in ``tests/golden``), ``bench`` (the committed FMU and scenarios)
and ``study`` without a scenario argument need a clone of the repository: installed from a
wheel, the package has none of those folders, and these commands then stop with one line
instead of reading or writing inside site-packages.
"""
from __future__ import annotations

from pathlib import Path

from .errors import PyidError

__all__ = ["ROOT", "RepositoryError", "repository"]

ROOT = Path(__file__).resolve().parents[1]


class RepositoryError(PyidError):
    """A command needs the project's repository, and the installed package has none."""


def repository(what: str, hint: str = "") -> Path:
    """The root of the repository pyid runs from; RepositoryError naming ``what`` needs it when
    pyid is an installed package without the repository around it."""
    if (ROOT / "fmus" / "MANIFEST.json").is_file() and (ROOT / "tests" / "golden").is_dir() \
            and (ROOT / "scenarios").is_dir():
        return ROOT
    raise RepositoryError(f"{what} needs the project's repository (fmus/, scenarios/, tests/golden/), "
                          f"and pyid at {ROOT / 'pyid'} is an installed package without it: run it "
                          f"from a clone of the repository{(', or ' + hint) if hint else ''}")
