"""The report of a robustness sweep (written by the client from the variants' rows and records).

* ``envelope.png``: the last estimation's plant-loop responses of all variants over the set
  point: band of y and of u (min-max and 5-95 % over the variants that ran), variants that were
  not stabilised drawn singly, and the nominal (unperturbed) run.
* ``scatter.png``: settling time, overshoot and J^Delta of the last estimation against each
  perturbed parameter; variants not stabilised, not settled (settling time inf) and failed are
  marked.
* ``report.md``: fraction stabilised with its 95 % Clopper-Pearson interval (failed variants
  count as not stabilised), counts, spreads, the failed variants with their errors.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np
import pandas as pd

__all__ = ["write_report", "stabilised_fraction", "REPORT_FILES"]

REPORT_FILES = ("envelope.png", "scatter.png", "report.md")
METRICS = [("settling_time_s", "settling time [s]"), ("overshoot_pct", "overshoot [%]"),
           ("J_delta", "J^Δ")]


def stabilised_fraction(k: int, n: int, confidence: float = 0.95) -> tuple[float, float, float]:
    """(k/n, low, high): the fraction and its exact (Clopper-Pearson) confidence interval."""
    if n <= 0:
        return float("nan"), 0.0, 1.0
    from scipy.stats import binomtest
    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence, method="exact")
    return k / n, float(ci.low), float(ci.high)


def _records(out: Path, names) -> dict:
    recs = {}
    for n in names:
        p = out / "variants" / f"{n}.npz"
        if p.is_file():
            with np.load(p) as z:
                recs[n] = {c: z[c] for c in ("t", "r", "y", "u")}
    return recs


def _envelope(out: Path, spec, table: pd.DataFrame, nominal: Optional[dict], plt) -> bool:
    ok = table[table["status"] == "ok"] if len(table) else table
    recs = _records(out, [int(v) for v in ok["variant"]] if len(ok) else [])
    nom = _records(out, ["nominal"]).get("nominal") if nominal and nominal.get("status") == "ok" else None
    if not recs and nom is None:
        return False
    ref = nom if nom is not None else next(iter(recs.values()))
    t = ref["t"]
    stable = {int(r.variant): bool(r.stable) for r in ok.itertuples()} if len(ok) else {}
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for ax, sig, lab in zip(axes, ("y", "u"), ("y (plant output)", "u (plant input)")):
        if recs:
            M = np.vstack([np.interp(t, r["t"], r[sig]) for r in recs.values()])
            ax.fill_between(t, M.min(0), M.max(0), color="tab:blue", alpha=0.2,
                            label=f"min–max of {len(recs)} variants")
            ax.fill_between(t, np.percentile(M, 5, 0), np.percentile(M, 95, 0), color="tab:blue",
                            alpha=0.35, label="5–95 %")
            first = True
            for n, r in recs.items():
                if not stable.get(n, True):
                    ax.plot(r["t"], r[sig], color="tab:red", lw=0.8,
                            label="not stabilised" if first else None)
                    first = False
        if nom is not None:
            ax.plot(nom["t"], nom[sig], color="k", lw=1.2, label="nominal plant")
        if sig == "y":
            ax.plot(ref["t"], ref["r"], color="tab:green", lw=1.0, ls="--", label="set point")
        ax.set_ylabel(lab)
        ax.legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t [s] (last estimation's record)")
    fig.suptitle(f"sweep {spec.name}: plant-loop envelope of the last estimation")
    fig.tight_layout()
    fig.savefig(out / "envelope.png", dpi=100)
    plt.close(fig)
    return True


def _scatter(out: Path, spec, table: pd.DataFrame, plt) -> bool:
    # the perturbed parameters (one set by an override only has a value in that variant)
    perturbed = {f"param_{n}" for n in getattr(spec, "perturb", {}) or {}}
    params = [c for c in table.columns if c.startswith("param_")
              and (c in perturbed or not perturbed)] if len(table) else []
    if not params:
        return False
    ok = table["status"] == "ok"
    stable = table["stable"].astype(bool)
    fig, axes = plt.subplots(len(METRICS), len(params), figsize=(3.6 * len(params), 2.8 * len(METRICS)),
                             squeeze=False)
    for row, (col, lab) in enumerate(METRICS):
        vals = pd.to_numeric(table[col], errors="coerce") if col in table else pd.Series(np.nan, index=table.index)
        for c, p in enumerate(params):
            ax = axes[row][c]
            x = pd.to_numeric(table[p], errors="coerce")
            fin = ok & np.isfinite(vals)
            ax.plot(x[fin & stable], vals[fin & stable], "o", ms=4, color="tab:blue", label="stabilised")
            ax.plot(x[fin & ~stable], vals[fin & ~stable], "x", ms=6, color="tab:orange", label="not stabilised")
            tr = ax.get_xaxis_transform()             # x in data, y in axes fraction
            inf = ok & ~np.isfinite(vals) & vals.notna()
            ax.plot(x[inf], np.full(int(inf.sum()), 0.97), "^", ms=6, color="tab:gray", transform=tr,
                    label="inf (never settled)")
            ax.plot(x[~ok], np.full(int((~ok).sum()), 0.03), "v", ms=7, color="tab:red", transform=tr,
                    label="failed")
            if not fin.any():
                ax.set_yticks([])
                ax.text(0.5, 0.5, "no finite value", ha="center", va="center", transform=ax.transAxes,
                        color="tab:gray")
            ax.locator_params(nbins=4)   # the tick objects, made as the figure is drawn, took a
            # quarter of its drawing with the default number of ticks
            if row == len(METRICS) - 1:
                ax.set_xlabel(p[len("param_"):])
            if c == 0:
                ax.set_ylabel(lab)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", fontsize=8, ncol=4)
    fig.suptitle(f"sweep {spec.name}: last estimation against the perturbed parameters")
    # fixed margins (the panels' labels are short): tight_layout drew the figure twice
    width = 3.6 * len(params)
    fig.subplots_adjust(left=0.95 / width, right=1 - 0.15 / width, top=0.93, bottom=0.13,
                        wspace=0.32, hspace=0.3)
    fig.savefig(out / "scatter.png", dpi=100)
    plt.close(fig)
    return True


def write_report(out: Path, spec, table: pd.DataFrame, nominal: Optional[dict] = None,
                 interrupted: bool | str = False) -> None:
    """sweep_summary's figures and report.md; ``interrupted``: True or the signal's name (the
    report says that the sweep was interrupted, and by what)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = len(table)
    ok = table[table["status"] == "ok"] if n else table
    k_stable = int(table["stable"].astype(bool).sum()) if n else 0
    n_failed = int((table["status"] != "ok").sum()) if n else 0
    frac, lo, hi = stabilised_fraction(k_stable, n)
    has_env = _envelope(out, spec, table, nominal, plt) if spec.records else False
    has_sc = _scatter(out, spec, table, plt) if n else False

    def spread(col):
        if not len(ok) or col not in ok:
            return "–"
        raw = pd.to_numeric(ok[col], errors="coerce")
        v = raw.replace([np.inf, -np.inf], np.nan).dropna()
        n_inf = int(np.isinf(raw).sum())
        extra = f"; {n_inf} inf" if n_inf else ""
        if not len(v):
            return f"–{extra}"
        return f"median {v.median():.4g}, 5–95 % [{v.quantile(0.05):.4g}, {v.quantile(0.95):.4g}]{extra}"

    lines = [f"# Sweep `{spec.name}`", ""]
    if interrupted:
        by = f" by {interrupted}" if isinstance(interrupted, str) else ""
        lines += [f"**Interrupted**{by}: {n} of {spec.variants} variants finished; the others were "
                  "cancelled.", ""]
    lines += [f"Base scenario `{spec.scenario}`, {spec.variants} variants, seed {spec.seed}; parameters "
              f"perturbed uniformly: " + (", ".join(f"{k} ±{100 * v:g} %" for k, v in spec.perturb.items())
                                          or "none"), "",
              f"- stabilised: **{k_stable} of {n}** ({100 * frac:.1f} %, 95 % interval "
              f"{100 * lo:.1f}–{100 * hi:.1f} %, Clopper–Pearson; failed variants count as not "
              "stabilised): error in the last fifth of the record below 5 % of the step "
              "(`plant_loop_converged`)",
              f"- settled in the 2 % band within the record: "
              f"{int(table['settled'].astype(bool).sum()) if n else 0} of {n}",
              f"- the paper's shape (estimation 1 overshoot >= 10 %, every later one <= 1 %, the last "
              f"settling sooner and with a smaller J^Δ common than the first): "
              f"{int(table['paper_shape'].astype(bool).sum()) if n and 'paper_shape' in table else 0} of {n}",
              f"- failed: {n_failed}",
              f"- overshoot of the last estimation: {spread('overshoot_pct')} %",
              f"- settling time of the last estimation: {spread('settling_time_s')} s",
              f"- J^Δ of the last estimation: {spread('J_delta')}"]
    if nominal is not None:
        if nominal.get("status") == "ok":
            lines.append(f"- nominal plant: overshoot {nominal['overshoot_pct']:.4g} %, settling "
                         f"{nominal['settling_time_s']:.4g} s, J^Δ {nominal['J_delta']:.4g}, "
                         f"stabilised {nominal['stable']}")
        else:
            lines.append(f"- nominal plant: **failed**: {nominal.get('error')}")
    lines.append("")
    if has_env:
        lines += ["![envelope](envelope.png)", ""]
    if has_sc:
        lines += ["![scatter](scatter.png)", ""]
    lines += ["Per variant: `sweep_summary.csv`, `variants/<i>.json` (with the traceback of a failed "
              "variant)" + (", `variants/<i>.npz` (the last plant-loop record: t, r, y, u)."
                            if spec.records else " (`records: false`: no plant-loop records)."), ""]
    failed = table[table["status"] != "ok"] if n else table
    if len(failed):
        lines += ["## Failed variants", ""] + [f"- {r.variant}: {r.error}" for r in failed.itertuples()]
    (out / "report.md").write_text("\n".join(lines) + "\n")
