"""Long campaigns that never get worse (docs/method.md section 7): run a scenario with many
estimations, for several noise seeds, and check every estimation against the best earlier one.

    python examples/campaign_acceptance.py                                  # paper, 8 estimations
    python examples/campaign_acceptance.py --sigma 0.1 --seeds 1 2 3 4 5    # noisier, 5 seeds
    python examples/campaign_acceptance.py --scenario scenarios/saturation.yaml   # the +6 K step

For each run it prints one line per estimation (phi, new or kept controller, overshoot, settling,
J^Delta with the common weights, the identified gain, the rule's reason) and checks:
  * from estimation 3 on: settling <= 1.02 x and J^Delta common <= 1.1 x the best earlier one;
  * from estimation 2 on: overshoot <= 1 %.
Exit code 0 when every run passes, 1 otherwise. Results go to a temporary folder.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def violations(res) -> list[str]:
    """What breaks the campaign's acceptance, one text per violation (empty: it passes)."""
    out = []
    for e in res:
        if e.index >= 2 and e.overshoot_pct > 1.0:
            out.append(f"estimation {e.index}: overshoot {e.overshoot_pct:.2f} % > 1 %")
        if e.index >= 3:
            earlier = res[:e.index - 1]
            st = min(x.settling_time_s for x in earlier)
            J = min(x.J_common.J for x in earlier)
            if e.settling_time_s > 1.02 * st:
                out.append(f"estimation {e.index}: settling {e.settling_time_s:.0f} s > 1.02 x {st:.0f} s")
            if e.J_common.J > 1.1 * J:
                out.append(f"estimation {e.index}: J^Delta common {e.J_common.J:.4g} > 1.1 x {J:.4g}")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "paper.yaml"))
    ap.add_argument("--estimations", default="8", help="a number 1..100 or 'auto' (default 8)")
    ap.add_argument("--sigma", type=float, help="noise sigma (default: the scenario's)")
    ap.add_argument("--seeds", type=int, nargs="+", help="noise seeds (default: the scenario's)")
    args = ap.parse_args(argv)
    import pyid
    sc = pyid.load_scenario(args.scenario)
    est = args.estimations if args.estimations == "auto" else None
    if est is None:
        try:
            est = int(args.estimations)
        except ValueError:
            est = 0
        if not 1 <= est <= 100:
            ap.error(f"--estimations: a whole number in 1..100 or 'auto', got {args.estimations!r}")
    seeds = args.seeds or [sc.noise.seed]
    failed = 0
    for seed in seeds:
        noise = sc.noise.model_copy(update={"seed": seed, **({"sigma": args.sigma} if args.sigma is not None else {})})
        run = sc.model_copy(update={"estimations": est, "noise": noise})
        with tempfile.TemporaryDirectory() as tmp:
            res = pyid.run_experiment(run, Path(tmp), progress=False)
        print(f"## {sc.name}, sigma {noise.sigma:g}, seed {seed}, rule {sc.design.redesign.rule}")
        for e in res:
            d = e.design
            who = "a-priori" if e.index == 1 else (f"kept {d.kept_from}" if d.kept_from else "new")
            print(f"{e.index} phi {e.controller.phi:.4g} {who:8s} overshoot {e.overshoot_pct:5.2f} % "
                  f"settling {e.settling_time_s:5.0f} s J^Delta common {e.J_common.J:9.4g} "
                  f"gain {e.model.gain:.4f} | {d.reason if d else ''}")
        bad = violations(res)
        failed += bool(bad)
        print("OK" if not bad else "FAIL: " + "; ".join(bad))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
