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


def test_commands_that_need_the_repository_refuse_an_installed_copy(tmp_path, monkeypatch):
    """Installed from a wheel (no fmus/, scenarios/, tests/golden/ beside the package), check,
    bless and bench stop with one line instead of reading or writing inside site-packages."""
    import pytest
    from pyid import bench, golden, repo
    assert repo.repository("x") == ROOT
    monkeypatch.setattr(repo, "ROOT", tmp_path)
    with pytest.raises(repo.RepositoryError, match=r"^pyid check and bless \(the golden results\) needs "
                                                   r"the project's repository .*pass --golden DIR$"):
        golden.golden_dir()
    assert golden.golden_dir(tmp_path / "g") == tmp_path / "g"
    with pytest.raises(repo.RepositoryError, match=r"^pyid bench .* needs the project's repository"):
        bench.main()
    assert list(tmp_path.iterdir()) == []


def test_the_bench_compiles_the_package_bytecode_checked_against_the_source_hash():
    """pyid.bench.compile_package (and make venv) write the bytecode of every module of the
    package, validated by the source's hash (flags 3, PEP 552): a source edited within the same
    second to the same size is not run from its old bytecode."""
    import importlib.util
    import struct
    from pyid import bench
    pkg = Path(bench.__file__).resolve().parent
    assert bench.compile_package()
    for src in pkg.glob("*.py"):
        pyc = Path(importlib.util.cache_from_source(str(src)))
        head = pyc.read_bytes()[:16]
        assert head[:4] == importlib.util.MAGIC_NUMBER, src.name
        assert struct.unpack("<I", head[4:8])[0] == 3, src.name       # checked hash
        assert head[8:16] == importlib.util.source_hash(src.read_bytes()), src.name
