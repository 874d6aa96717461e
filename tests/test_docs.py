"""The method is documented inside the repository, and what cites it points at something real."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
METHOD = ROOT / "docs" / "method.md"
SKIP_DIRS = {".git", ".venv", "build", "results", "__pycache__", ".pytest_cache", ".hypothesis"}
# written split so that this file does not match itself
OUTSIDE = ["../" + "shared", "shared" + "/design", "/work/" + "shared"]


def _project_files():
    for p in ROOT.rglob("*"):
        rel = p.relative_to(ROOT)
        if p.is_file() and not (set(rel.parts) & SKIP_DIRS) and not any(
                part.endswith(".egg-info") for part in rel.parts):
            yield p


def test_no_project_file_refers_to_the_shared_folder_outside_the_repository():
    bad = []
    for p in _project_files():
        try:
            text = p.read_bytes().decode("utf-8")
        except UnicodeDecodeError:
            continue            # binaries (FMUs, figures)
        bad += [f"{p.relative_to(ROOT)}: {s}" for s in OUTSIDE if s in text]
    assert not bad, bad


def test_readme_links_the_method():
    assert "](docs/method.md)" in (ROOT / "README.md").read_text()


def _anchors():
    text = METHOD.read_text()
    sections = set(re.findall(r"^#{2,3} (\d+(?:\.\d+)?)\.? ", text, flags=re.M))
    equations = {int(n) for n in re.findall(r"\((\d+)\)\s*$", text, flags=re.M)}
    return sections, equations


def test_method_has_the_numbered_sections_and_equations():
    sections, equations = _anchors()
    assert {str(i) for i in range(1, 11)} <= sections
    assert set(range(1, 27)) == equations, sorted(set(range(1, 27)) ^ equations)


def _citations(text):
    """(sections, equations) cited right after each 'docs/method.md'; a quoted section name,
    docs/method.md, "Operating point", is mapped to its number."""
    secs, eqs = set(), set()
    headings = re.findall(r"^#{2,3} (\d+(?:\.\d+)?)\.? (.*)$", METHOD.read_text(), flags=re.M)
    for m in re.finditer(r"docs/method\.md(?=([^\n]{0,40}))", text):
        tail = m.group(1)
        for name in re.findall(r'^, "([^"]+)"', tail):
            secs.update([n for n, title in headings if title.startswith(name)] or [name])
        secs.update(re.findall(r"^\)?\s*(?:section|§)\s*(\d+(?:\.\d+)?)", tail))
        secs.update(re.findall(r"^ (\d+(?:\.\d+)?)\b", tail))
        if re.match(r"^ eqs?\.", tail):
            for a, b in re.findall(r"\((\d+)\)(?:\s*-\s*\((\d+)\))?", tail):
                eqs.update(range(int(a), int(b or a) + 1))
            for a, b in re.findall(r"eqs?\. (\d+)(?:[–-](\d+))?\b", tail):
                eqs.update(range(int(a), int(b or a) + 1))
    return secs, eqs


def test_every_citation_of_the_method_exists():
    sections, equations = _anchors()
    cited_files = 0
    for p in list((ROOT / "pyid").glob("*.py")) + [ROOT / "README.md"] + list((ROOT / "tests").glob("*.py")):
        if p.name == "test_docs.py":
            continue
        secs, eqs = _citations(p.read_text())
        cited_files += bool(secs or eqs)
        assert secs <= sections, f"{p.name} cites missing sections {secs - sections}"
        assert eqs <= equations, f"{p.name} cites missing equations {eqs - equations}"
    assert cited_files >= 8


def test_the_citation_parser_sees_sections_and_ranges():
    assert _citations("see docs/method.md section 4.3 and docs/method.md eqs. (20)-(21)") == \
        ({"4.3"}, {20, 21})
    assert _citations("(docs/method.md §5) and docs/method.md eqs. 12–14") == ({"5"}, {12, 13, 14})
    assert _citations('see docs/method.md, "Operating point"') == ({"8"}, set())
    assert _citations('see docs/method.md, "No such heading"') == ({"No such heading"}, set())


def test_equation_numbers_in_the_package_are_those_of_the_method():
    _, equations = _anchors()
    for p in (ROOT / "pyid").glob("*.py"):
        cited = {int(n) for n in re.findall(r"\beqs?\. \((\d+)\)", p.read_text())}
        assert cited <= equations, f"{p.name} cites equations {cited - equations} not in docs/method.md"
