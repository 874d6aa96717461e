"""Scenario files: validation errors name the file, the key and what was expected."""
from pathlib import Path

import numpy as np
import pytest
import yaml

from pyid.scenario import ScenarioError, load_scenario

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "scenarios" / "paper.yaml"


def write(tmp_path, data, name="s.yaml"):
    p = tmp_path / name
    p.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return p


def paper():
    return yaml.safe_load(PAPER.read_text())


def test_shipped_scenarios_validate():
    from pyid.sweep import load_sweep
    for p in (ROOT / "scenarios").glob("*.yaml"):
        if "variants" in yaml.safe_load(p.read_text()):
            load_sweep(p)            # a sweep file over a scenario
            continue
        sc = load_scenario(p)
        assert sc.fmu_path.is_file(), p


def test_malformed_yaml_names_line(tmp_path):
    p = write(tmp_path, "name: x\nplant: {fmu: a\n  input: [\n")
    with pytest.raises(ScenarioError, match=r"s\.yaml: malformed YAML at line \d+, column \d+"):
        load_scenario(p)


def test_unknown_key_with_suggestion(tmp_path):
    d = paper(); d["design"]["phii"] = 3.0
    with pytest.raises(ScenarioError, match=r"s\.yaml: unknown key 'design\.phii'; did you mean 'phi'\?"):
        load_scenario(write(tmp_path, d))
    d = paper(); d["horizn"] = 10
    with pytest.raises(ScenarioError, match=r"unknown key 'horizn'; did you mean 'horizon'\?"):
        load_scenario(write(tmp_path, d))


def test_missing_key(tmp_path):
    d = paper(); del d["sampling_time"]
    with pytest.raises(ScenarioError, match=r"s\.yaml: missing required key 'sampling_time'"):
        load_scenario(write(tmp_path, d))
    d = paper(); del d["plant"]["input"]["range"]
    with pytest.raises(ScenarioError, match=r"missing required key 'plant\.input\.range'"):
        load_scenario(write(tmp_path, d))


def test_wrong_type(tmp_path):
    d = paper(); d["design"]["mu"] = "large"
    with pytest.raises(ScenarioError, match=r"s\.yaml: key 'design\.mu': .*valid number.*\(got 'large'\)"):
        load_scenario(write(tmp_path, d))
    d = paper(); d["estimations"] = 0
    with pytest.raises(ScenarioError, match=r"key 'estimations': .*whole number in 1..100 or 'auto'"):
        load_scenario(write(tmp_path, d))


def test_semantic_checks(tmp_path):
    d = paper(); d["horizon"] = 1000.5
    with pytest.raises(ScenarioError, match="whole number"):
        load_scenario(write(tmp_path, d))
    d = paper(); d["nominal"] = {}
    with pytest.raises(ScenarioError, match="exactly one of 'polynomials' or 'linearise'"):
        load_scenario(write(tmp_path, d))
    d = paper(); d["plant"]["input"]["range"] = [2.33, 0.0]
    with pytest.raises(ScenarioError, match="min < max"):
        load_scenario(write(tmp_path, d))


def test_not_a_mapping_and_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="a scenario is a YAML mapping"):
        load_scenario(write(tmp_path, "- a\n- b\n"))
    with pytest.raises(ScenarioError, match="nope.yaml: cannot read scenario file"):
        load_scenario(tmp_path / "nope.yaml")


def test_a_setpoint_step_between_samples_is_refused(tmp_path):
    """A step at 100.5 s with Ts = 1 s was accepted: the reference changed at 101 s while the
    metrics counted settling from 100.5 s (a probe's finding). One line naming the step and
    the two sample times next to it; a step on a sample of another Ts passes."""
    d = paper()
    d["setpoint"][1]["time"] = 100.5
    with pytest.raises(ScenarioError) as ei:
        load_scenario(write(tmp_path, d))
    msg = str(ei.value)
    assert "\n" not in msg and "setpoint step 1 (100.5 s) is not at a sample" in msg and "(e.g. 100 or 101)" in msg
    d["sampling_time"], d["horizon"] = 0.5, 3000.0
    assert load_scenario(write(tmp_path, d, "ok.yaml")).setpoint[1].time == 100.5


def test_a_path_that_starts_with_a_tilde_is_in_the_home_folder(tmp_path, monkeypatch):
    """``fmu: ~/plants/x.fmu`` and ``output.dir: ~/runs/x``, in scenario and sweep files and
    ``--out``, are the user's home folder's, not a folder named '~' beside the file."""
    import shutil
    from pyid.sweep import default_out, load_sweep
    home = tmp_path / "home"
    (home / "plants").mkdir(parents=True)
    shutil.copy(ROOT / "fmus" / "CSTR.fmu", home / "plants" / "x.fmu")
    monkeypatch.setenv("HOME", str(home))
    d = paper()
    d["plant"]["fmu"] = "~/plants/x.fmu"
    d.setdefault("output", {})["dir"] = "~/runs/x"
    sc = load_scenario(write(tmp_path, d))
    assert sc.fmu_path == home / "plants" / "x.fmu" and sc.output_dir == home / "runs" / "x"
    sw = write(tmp_path, {"name": "s", "scenario": "~/s.yaml", "variants": 2, "perturb": {"k": 0.1},
                          "output_dir": "~/sweeps/s"}, "sw.yaml")
    write(home, d, "s.yaml")
    spec = load_sweep(sw)
    assert default_out(spec) == home / "sweeps" / "s"
    assert not (tmp_path / "~").exists()
    # and the folder given to run_experiment (a probe found it made ./~/x there)
    from pyid.experiment import run_experiment
    monkeypatch.chdir(tmp_path)
    short = load_scenario(ROOT / "scenarios" / "short.yaml")
    short = short.model_copy(update={"output": short.output.model_copy(update={"figures": False})})
    run_experiment(short, "~/runs/short", progress=False)
    assert (home / "runs" / "short" / "summary.csv").is_file() and not (tmp_path / "~").exists()


@pytest.mark.parametrize("path, value", [(("sampling_time",), True), (("noise", "seed"), True),
                                         (("plant", "start_values"), {"k": True}),
                                         (("setpoint",), [{"time": 50.0, "value": "yes"}])])
def test_a_yaml_boolean_is_no_number(tmp_path, path, value):
    """yes/no/on/off/true/false are booleans in YAML, and were taken for 1 and 0."""
    d = paper()
    if path == ("setpoint",):
        value = [{"time": d["setpoint"][0]["time"], "value": True}]
    node = d
    for k in path[:-1]:
        node = node.setdefault(k, {})
    node[path[-1]] = value
    p = write(tmp_path, d)
    with pytest.raises(ScenarioError, match=r"s\.yaml: key '[a-z_.0-9]+': a boolean( at '\w+')? \(YAML's true/false"):
        load_scenario(p)
    d = paper()
    d.setdefault("output", {})["figures"] = False            # a boolean where one belongs
    assert load_scenario(write(tmp_path, d, "ok.yaml")).output.figures is False


def test_a_negative_noise_seed_is_refused_before_the_run(tmp_path):
    d = paper()
    d["noise"]["seed"] = -1
    with pytest.raises(ScenarioError, match=r"key 'noise\.seed': Input should be greater than or equal to 0"):
        load_scenario(write(tmp_path, d))


def test_a_yaml_merge_key_whose_keys_are_overridden_is_no_duplicate(tmp_path):
    from pyid.scenario import read_yaml
    p = tmp_path / "m.yaml"
    p.write_text("a: &s {name: x, range: [1, 2]}\nb: [{<<: *s, name: y, range: null}]\n")
    assert read_yaml(p)["b"] == [{"name": "y", "range": None}]
    p.write_text("a: {k: 1, k: 2}\n")
    with pytest.raises(ScenarioError, match="duplicate key 'k' at line 1"):
        read_yaml(p)
    p.write_text("a: &a {mu: 1.0}\nb: &b {mu: 2.0}\nc:\n  <<: *a\n  <<: *b\n")    # the later won
    with pytest.raises(ScenarioError, match=r"duplicate key '<<' at line 5 \(first given at line 4"):
        read_yaml(p)
    p.write_text("a: &a {mu: 1.0}\nb: &b {mu: 2.0, phi: 3.0}\nc: {<<: [*a, *b]}\n")
    assert read_yaml(p) == yaml.safe_load(p.read_text())        # as PyYAML merges a list
    # and errors of a Union's branches are one line: the key's
    d = paper()
    d["design"]["observer"] = [[-0.003]]
    with pytest.raises(ScenarioError) as ei:
        load_scenario(write(tmp_path, d))
    assert "\n" not in str(ei.value) and "key 'design.observer': " in str(ei.value)


def test_a_setpoint_step_happens_at_the_sample_its_time_is_accepted_for(tmp_path):
    """sampling_time 0.3333333333 s and a step at 50 s: accepted as sample 150 (the time is a
    multiple within rounding), and the loop must step there, not at 151 (t = 150 Ts is
    49.999999995 s, which compared with 50.0 fell a sample late)."""
    from pyid.experiment import run_experiment
    d = yaml.safe_load((ROOT / "scenarios" / "short.yaml").read_text())
    d["plant"]["fmu"] = str(ROOT / "fmus" / "CSTR.fmu")
    d.update(sampling_time=0.3333333333, horizon=1499.99999985, estimations=1)
    d.setdefault("output", {})["figures"] = False
    sc = load_scenario(write(tmp_path, d))
    (t_step, _), = [p for p in sc.setpoint_profile() if p[0] > 0]
    assert t_step == 150 * sc.sampling_time
    rec = run_experiment(sc, tmp_path / "o", progress=False)[0].record
    r = np.asarray(rec["r"])
    assert np.flatnonzero(r != 0)[0] == 150


@pytest.mark.parametrize("num, den", [([-0.0095, 1.0], [1.0, 0.0047]), ([0.0], [1.0, 0.0047]),
                                      ([-0.0095], [0.0, 1.0])])
def test_a_nominal_model_that_is_not_strictly_proper_is_refused_at_load(tmp_path, num, den):
    """Found at estimation 1's design before, after the run had taken (and emptied) its folder."""
    d = paper()
    d["nominal"] = {"polynomials": {"num": num, "den": den}}
    with pytest.raises(ScenarioError, match=r"key 'nominal\.polynomials': (num/den must be strictly proper|den: the first)"):
        load_scenario(write(tmp_path, d))


@pytest.mark.parametrize("key", ["none", "float", "int", "str"])
def test_an_unknown_key_named_like_a_union_branch_is_named(tmp_path, key):
    """A top-level key 'none' (the name pydantic gives the None branch of an Optional) was cut
    from the error's location: an IndexError instead of the one-line error (found by the fuzz
    test)."""
    d = yaml.safe_load((ROOT / "scenarios" / "short.yaml").read_text())
    d["plant"]["fmu"] = str(ROOT / "fmus" / "CSTR.fmu")
    d[key] = None
    p = tmp_path / "u.yaml"
    p.write_text(yaml.safe_dump(d))
    with pytest.raises(ScenarioError, match=f"u.yaml: unknown key '{key}'; "):
        load_scenario(p)
