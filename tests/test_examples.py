"""The examples run (on the short scenario) and produce what they promise, so they cannot rot."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _run(script, *args, cwd):
    out = subprocess.run([sys.executable, str(ROOT / "examples" / script), *map(str, args)],
                         cwd=cwd, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout


def test_identify_and_design_example_plots_with_python_control(tmp_path):
    out = _run("identify_and_design.py", "--out", tmp_path / "ex", cwd=tmp_path)
    assert "identified model G(s)" in out and "loop margins" in out
    for f in ("bode.png", "step.png", "run/summary.csv"):
        assert (tmp_path / "ex" / f).stat().st_size > 0, f


def test_pi_block_example_compares_pi_with_the_iterated_lq_design(tmp_path):
    out = _run("pi_in_the_loop.py", "--out", tmp_path / "ex", cwd=tmp_path)
    table = (tmp_path / "ex" / "comparison.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("| PI") or line.startswith("| LQ")]
    assert [r.split(" ")[1] for r in rows] == ["PI", "LQ,", "LQ,"], table
    assert "LQ, estimation 2" in table and table.strip() in out
    # the PI loop reaches its set point: a finite settling time within the record
    pi_settling = float(rows[0].split("|")[3])
    assert 0 < pi_settling < 1450
    assert (tmp_path / "ex" / "comparison.png").stat().st_size > 0


def test_pi_example_starts_an_fmu_that_initialises_elsewhere_at_the_operating_point(tmp_path):
    """ReactorInit initialises ~5 K off the operating point: the PI record is settled at u_op
    first (pyid.PlantStarter), as the LQ records are; it started 27 K off and reported a 477 %
    overshoot before (a probe's finding)."""
    out = _run("pi_in_the_loop.py", "--scenario", ROOT / "scenarios" / "reactor_init.yaml",
               "--estimations", 1, "--out", tmp_path / "ex", cwd=tmp_path)
    assert "PI record: initialised at u_op, settled " in out and "y(0) = 303.15" in out
    row = [line for line in (tmp_path / "ex" / "comparison.md").read_text().splitlines()
           if line.startswith("| PI")][0]
    assert 0 <= float(row.split("|")[2]) < 5, row        # overshoot %


def test_campaign_acceptance_example_checks_a_campaign(tmp_path):
    out = _run("campaign_acceptance.py", "--scenario", ROOT / "scenarios" / "paper.yaml",
               "--estimations", 4, cwd=tmp_path)
    lines = out.splitlines()
    assert lines[0].startswith("## paper, sigma 0.02, seed 20021") and lines[-1] == "OK", out
    assert [ln.split()[0] for ln in lines[1:5]] == ["1", "2", "3", "4"]
    assert "kept 3" in lines[4]


def test_campaign_acceptance_violations_are_found():
    sys.path.insert(0, str(ROOT / "examples"))
    try:
        from campaign_acceptance import violations
    finally:
        sys.path.pop(0)

    class J:
        def __init__(self, J):
            self.J = J

    class E:
        def __init__(self, i, ov, st, J_):
            self.index, self.overshoot_pct, self.settling_time_s, self.J_common = i, ov, st, J(J_)
    good = [E(1, 12, 1800, 1000), E(2, 0.1, 1200, 7), E(3, 0.0, 1210, 7.6)]
    assert violations(good) == []
    assert "settling" in violations(good[:2] + [E(3, 0, 1230, 7)])[0]
    assert "J^Delta" in violations(good[:2] + [E(3, 0, 1200, 7.8)])[0]
    assert "overshoot" in violations(good[:1] + [E(2, 1.2, 1200, 7)])[0]


def test_campaign_acceptance_example_refuses_a_bad_estimations(tmp_path):
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "campaign_acceptance.py"),
                          "--estimations", "0"], cwd=tmp_path, capture_output=True, text=True)
    assert out.returncode == 2 and "--estimations" in out.stderr and "OK" not in out.stdout
