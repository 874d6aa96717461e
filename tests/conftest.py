from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def paper_run(tmp_path_factory):
    """The default scenario, run once per test session (about two seconds)."""
    from pyid.experiment import run_experiment
    from pyid.scenario import load_scenario
    out = tmp_path_factory.mktemp("paper")
    run_experiment(load_scenario(ROOT / "scenarios" / "paper.yaml"), out, progress=False)
    return out


@pytest.fixture(scope="session")
def short_run(tmp_path_factory):
    from pyid.experiment import run_experiment
    from pyid.scenario import load_scenario
    out = tmp_path_factory.mktemp("short")
    run_experiment(load_scenario(ROOT / "scenarios" / "short.yaml"), out, progress=False)
    return out


@pytest.fixture(scope="session")
def saturation_run(tmp_path_factory):
    """scenarios/saturation.yaml (the +6 K step that closes the valve), run once per session."""
    from pyid.experiment import run_experiment
    from pyid.scenario import load_scenario
    out = tmp_path_factory.mktemp("saturation")
    run_experiment(load_scenario(ROOT / "scenarios" / "saturation.yaml"), out, progress=False)
    return out
