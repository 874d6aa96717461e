"""A user-written PI controller block in the loop with the plant FMU, against the iterated LQ design.

    python examples/pi_in_the_loop.py                            # scenarios/short.yaml
    python examples/pi_in_the_loop.py --scenario scenarios/paper.yaml --estimations 3

The PI block below is plain Python: it has ``inputs``, ``outputs``, ``output`` and ``update``
(the ``pyid.Block`` interface) and goes into the list of blocks that ``pyid.run`` steps, next
to the FMU (``pyid.PlantBlock``), the set point, the measurement noise and a recorder. It is
tuned by the lambda (IMC) rule from the same nominal model the LQ design starts from. The
iterated LQ design is ``pyid.run_experiment`` on the same scenario with ``--estimations``
records. One table compares overshoot and settling time (noise-free output, 2 % band), the
integrated absolute error and the total input travel. Output: ``--out`` (default: a temporary
folder) gets comparison.md, comparison.png and the LQ run's results.
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import pyid  # noqa: E402
from pyid.metrics import overshoot_pct, settling_time  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


class PIBlock:
    """u = u_op + Kp (e + (1/Ti) ∫ e dt), clamped to the valve range; the integral is frozen
    while the output is saturated in the direction of the error (conditional integration)."""
    inputs = ("r", "y_meas")
    outputs = ("u", "u_dev")

    def __init__(self, Kp: float, Ti: float, Ts: float, u_op: float, u_range):
        self.Kp, self.Ti, self.Ts, self.u_op = Kp, Ti, Ts, u_op
        self.lo, self.hi = u_range[0] - u_op, u_range[1] - u_op
        self.integral = 0.0
        self.u_dev = 0.0

    def _law(self, e: float) -> float:
        return self.Kp * (e + self.integral / self.Ti)

    def output(self, k, t, s):
        e = s["r"] - s["y_meas"]
        v = self._law(e)
        self.u_dev = min(max(v, self.lo), self.hi)
        s["u_dev"], s["u"] = self.u_dev, self.u_dev + self.u_op

    def update(self, k, t, s):
        e = s["r"] - s["y_meas"]
        saturated = self.u_dev != self._law(e)
        pushing_out = np.sign(self.Kp * e) == np.sign(self._law(e) - self.u_dev)
        if not (saturated and pushing_out):
            self.integral += e * self.Ts


def lambda_tuning(model: pyid.Model, closed_loop_tau: float):
    """PI for K/(tau s + 1): Ti = tau, Kp = tau / (K lambda)."""
    tau = 1.0 / model.a[-1]
    K = model.gain
    return tau / (K * closed_loop_tau), tau


def run_pi(sc: pyid.Scenario, Kp: float, Ti: float, u_op: float, model0: pyid.Model):
    """The PI loop on the scenario's FMU: one record of sc.horizon, noise as in the scenario,
    started at the operating point as the LQ records are (an FMU that initialises elsewhere is
    settled at u_op first: pyid.PlantStarter)."""
    from pyid.operating_point import default_settle_time
    sig = lambda spec: pyid.Signal(spec.name, spec.scale, spec.offset)  # noqa: E731
    Ts, N, y_op = sc.sampling_time, sc.steps, sc.operating_point.y
    rec = pyid.Recorder(["r", "y_dev", "y_meas", "u", "u_dev"])
    with pyid.FMUPlant(sc.fmu_path, [sig(sc.plant.input)], [sig(sc.plant.output)],
                       tolerance=sc.plant.tolerance, start_values=dict(sc.plant.start_values),
                       initial_inputs=[u_op]) as plant:
        plant.check_step(Ts)
        start = pyid.PlantStarter(plant, u_op, y_op, sc.operating_point.tolerance,
                                  sc.operating_point.settle_time or default_settle_time(model0.a), Ts).start()
        print(f"PI record: {start.how}, y(0) = {start.y0:.6g}")
        blocks = [pyid.ReferenceBlock([(s.time, s.value) for s in sc.setpoint], y_op),
                  pyid.PlantBlock(plant, Ts, "u", ["y"]),
                  pyid.NoiseBlock(sc.noise.sigma, sc.noise.seed, N, y_op),
                  PIBlock(Kp, Ti, Ts, u_op, sc.plant.input.range),
                  rec]
        pyid.run(blocks, N, Ts, progress=False, label="PI loop")
    return rec.frame()


def metrics(df, sc) -> dict:
    y_op = sc.operating_point.y
    r0, r1 = sc.setpoint[0].value - y_op, sc.setpoint[-1].value - y_op
    t_step = sc.setpoint[-1].time if len(sc.setpoint) > 1 else 0.0
    t, y, r, u = (df[c].to_numpy() for c in ("t", "y_dev", "r", "u_dev"))
    return {"overshoot %": overshoot_pct(t, y, r0, r1, t_step),
            "settling s": settling_time(t, y, r0, r1, t_step),
            "IAE K s": float(np.sum(np.abs(r - y)) * sc.sampling_time),
            "input travel cm³/s": float(np.sum(np.abs(np.diff(u))))}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(REPO / "scenarios" / "short.yaml"))
    ap.add_argument("--estimations", type=int, default=2, help="LQ records (default 2)")
    ap.add_argument("--lambda-s", type=float, default=400.0, dest="lam",
                    help="PI closed-loop time constant [s] (default 400)")
    ap.add_argument("--out", help="output folder (default: a new temporary folder)")
    args = ap.parse_args(argv)
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="pyid-example-"))
    out.mkdir(parents=True, exist_ok=True)

    sc = pyid.load_scenario(args.scenario).model_copy(update={"estimations": args.estimations})
    model0, u_op = pyid.nominal_model(sc)
    Kp, Ti = lambda_tuning(model0, args.lam)
    rows = [(f"PI (lambda {args.lam:g} s: Kp {Kp:.3g} cm³/s/K, Ti {Ti:.0f} s)", run_pi(sc, Kp, Ti, u_op, model0))]
    for est in pyid.run_experiment(sc, out / "lq", progress=False):
        what = "a-priori" if est.index == 1 else f"from the model of record {est.index - 1}"
        rows.append((f"LQ, estimation {est.index} ({what})", est.plant))

    cols = ["overshoot %", "settling s", "IAE K s", "input travel cm³/s"]
    lines = [f"Scenario {sc.name}: noise-free output, 2 % band.", "",
             "| controller | " + " | ".join(cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for name, df in rows:
        m = metrics(df, sc)
        lines.append(f"| {name} | " + " | ".join(f"{m[c]:.4g}" for c in cols) + " |")
    table = "\n".join(lines)
    (out / "comparison.md").write_text(table + "\n")
    print(table)

    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for name, df in rows:
        ax[0].plot(df["t"], df["y_dev"], label=name.split(" (")[0])
        ax[1].plot(df["t"], df["u"])
    ax[0].plot(rows[0][1]["t"], rows[0][1]["r"], "k:", label="set point")
    ax[0].set_ylabel("y - y_op [K]"); ax[0].legend(fontsize=8); ax[0].grid(True)
    ax[1].set_ylabel("u [cm³/s]"); ax[1].set_xlabel("t [s]"); ax[1].grid(True)
    fig.savefig(out / "comparison.png", dpi=100)
    plt.close(fig)
    print(f"table: {out / 'comparison.md'}, figure: {out / 'comparison.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
