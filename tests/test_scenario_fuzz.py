"""Property-based: whatever document the scenario loader is fed, a failure is a ScenarioError
with a message naming the file, never a raw traceback of another type; and what it accepts has
only finite floats, an identifier as name and every key once."""
import copy
import math
import re
from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pyid.scenario import NAME_PATTERN, Scenario, ScenarioError, load_scenario

ROOT = Path(__file__).resolve().parents[1]
BASE = yaml.safe_load((ROOT / "scenarios" / "paper.yaml").read_text())

scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=20))
values = st.recursive(scalars, lambda c: st.one_of(st.lists(c, max_size=4),
                                                  st.dictionaries(st.text(max_size=8), c, max_size=4)),
                      max_leaves=10)


def paths(d, prefix=()):
    for k, v in d.items():
        yield prefix + (k,)
        if isinstance(v, dict):
            yield from paths(v, prefix + (k,))


ALL_PATHS = list(paths(BASE))


@st.composite
def mutated(draw):
    doc = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(ALL_PATHS))
        node = doc
        for p in path[:-1]:
            node = node.get(p) if isinstance(node, dict) else None
            if not isinstance(node, dict):
                break
        if not isinstance(node, dict):
            continue
        action = draw(st.sampled_from(["delete", "replace", "add"]))
        if action == "delete":
            node.pop(path[-1], None)
        elif action == "replace":
            node[path[-1]] = draw(values)
        else:
            node[draw(st.text(min_size=1, max_size=10))] = draw(values)
    return yaml.safe_dump(doc)


def floats_of(x):
    if isinstance(x, float):
        yield x
    elif isinstance(x, dict):
        for v in x.values():
            yield from floats_of(v)
    elif isinstance(x, (list, tuple)):
        for v in x:
            yield from floats_of(v)


def check(tmp_path, text):
    p = tmp_path / "fuzz.yaml"
    p.write_text(text)
    try:
        sc = load_scenario(p)
    except ScenarioError as exc:
        assert str(exc).startswith(str(p)) and len(str(exc)) > len(str(p)) + 5
        return None
    assert isinstance(sc, Scenario)
    assert all(math.isfinite(f) for f in floats_of(sc.model_dump()))
    assert re.match(NAME_PATTERN, sc.name) and sc.name not in (".", "..", "")
    return sc


path_like = st.one_of(st.sampled_from(["..", ".", "", "/", "a/b", "../x", "./a", "a\\b", "~", "-x",
                                       "a.b", "..a", " ", "\x00"]),
                      st.text(alphabet="./\\~-_a0 ", max_size=6))
non_finite = st.sampled_from([float("nan"), float("inf"), float("-inf")])
def _get(d, path):
    for p in path:
        d = d[p]
    return d


FLOAT_PATHS = [p for p in ALL_PATHS if isinstance(_get(BASE, p), (float, int))
               and not isinstance(_get(BASE, p), bool)]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(path_like)
def test_path_like_names(tmp_path, name):
    doc = copy.deepcopy(BASE)
    doc["name"] = name
    sc = check(tmp_path, yaml.safe_dump(doc))
    assert sc is None or re.match(NAME_PATTERN, name)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from(FLOAT_PATHS), non_finite)
def test_non_finite_numbers_are_refused(tmp_path, path, value):
    doc = copy.deepcopy(BASE)
    node = doc
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value
    assert check(tmp_path, yaml.safe_dump(doc)) is None


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from([p for p in ALL_PATHS if len(p) == 1]), values)
def test_duplicate_keys_are_refused(tmp_path, path, value):
    text = yaml.safe_dump(BASE) + yaml.safe_dump({path[0]: value})
    p = tmp_path / "fuzz.yaml"
    p.write_text(text)
    try:
        load_scenario(p)
    except ScenarioError as exc:
        assert str(exc).startswith(f"{p}: duplicate key '{path[0]}' at line"), str(exc)
    else:
        raise AssertionError("a duplicate key was accepted")


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mutated())
def test_mutated_documents(tmp_path, text):
    check(tmp_path, text)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.one_of(st.text(max_size=200), values.map(lambda v: yaml.safe_dump(v))))
def test_random_documents(tmp_path, text):
    check(tmp_path, text)
