"""Run a scenario through the pyid API and look at the result with python-control.

    python examples/identify_and_design.py                       # scenarios/short.yaml
    python examples/identify_and_design.py --scenario scenarios/paper.yaml --out /tmp/paper

For the last estimation it takes the identified model G (``Estimation.model.to_tf()``) and the
controller designed from it (``pyid.lq_design`` on that transfer function), and plots with
python-control: the Bode diagrams of G, C and the loop G C, and the step response of the
closed loop G C / (1 + G C) next to the measured plant-loop record. Figures and the run's
results go to ``--out`` (default: a new temporary folder).
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import control  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import pyid  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(REPO / "scenarios" / "short.yaml"))
    ap.add_argument("--out", help="output folder (default: a new temporary folder)")
    args = ap.parse_args(argv)
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="pyid-example-"))
    out.mkdir(parents=True, exist_ok=True)

    sc = pyid.load_scenario(args.scenario)
    estimations = pyid.run_experiment(sc, out / "run", progress=False)
    last = estimations[-1]
    G = last.model.to_tf()                                   # identified model, K per cm³/s
    C = pyid.lq_design(G, mu=sc.design.mu, phi=sc.design.phi, observer=sc.design.observer)
    L = G * C.to_tf()
    T = control.feedback(L, 1)                               # r -> y of the continuous loop
    gm, pm, _, _, wcp, _ = control.stability_margins(L)
    print(f"scenario {sc.name}: {len(estimations)} estimation(s), results in {out / 'run'}")
    print(f"identified model G(s) = {np.round(last.model.b, 6)} / {np.round(last.model.a, 6)}, "
          f"gain {last.model.gain:.3f} K/(cm³/s)")
    print(f"controller designed from it: closed-loop poles {np.round(T.poles(), 5)}")
    print(f"loop margins: gain {gm:.3g}, phase {pm:.1f} deg at {wcp:.3g} rad/s")

    plt.figure(figsize=(8, 6))
    control.bode_plot([G, C.to_tf(), L], omega=np.logspace(-5, -1, 300), dB=True,
                      label=["G (identified)", "C (LQ)", "G C"])
    plt.savefig(out / "bode.png", dpi=100)
    plt.close("all")

    df = last.plant
    t_step = sc.setpoint[-1].time if len(sc.setpoint) > 1 else 0.0
    r_step = sc.setpoint[-1].value - sc.operating_point.y
    t = np.arange(0.0, sc.horizon - t_step, sc.sampling_time)
    resp = control.step_response(T * r_step, T=t)
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(df["t"], df["y_dev"], label=f"plant loop, estimation {last.index} (FMU)")
    ax.plot(t + t_step, np.ravel(resp.outputs), "--", label="G C/(1 + G C), next design")
    ax.set_xlabel("t [s]"); ax.set_ylabel("y - y_op [K]"); ax.legend(); ax.grid(True)
    fig.savefig(out / "step.png", dpi=100)
    plt.close(fig)
    print(f"figures: {out / 'bode.png'}, {out / 'step.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
