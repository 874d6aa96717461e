"""Doctests of the package (``pytest --doctest-modules pyid``) run in the repository root, so
their examples can name ``scenarios/short.yaml`` and ``fmus/CSTR.fmu`` as a user there would."""
from pathlib import Path

import pytest
from _pytest.doctest import DoctestItem

ROOT = Path(__file__).resolve().parent


@pytest.fixture(autouse=True)
def _doctests_in_repository_root(request, monkeypatch):
    if isinstance(request.node, DoctestItem):
        monkeypatch.chdir(ROOT)
    yield
