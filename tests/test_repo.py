"""What a fresh machine needs from the repository itself."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_requirements_are_pinned_registry_packages():
    for line in (ROOT / "requirements.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            assert re.fullmatch(r"[A-Za-z0-9_.\-]+==[A-Za-z0-9_.\-]+", line), \
                f"requirements.txt: '{line}' is not a pinned registry package (name==version)"


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    first_block = readme.split("```")[1]
    assert "make scenario" in first_block and "make test" in first_block
    assert "\nmake test\n" in ci and "make fmu-verify" in ci
