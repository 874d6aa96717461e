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

from .errors import one_line

__all__ = ["write_report", "stabilised_fraction", "REPORT_FILES"]

REPORT_FILES = ("envelope.png", "scatter.png", "report.md")
METRICS = [("settling_time_s", "settling time [s]"), ("overshoot_pct", "overshoot [%]"),
           ("J_delta", "J^Δ")]


def stabilised_fraction(k: int, n: int, confidence: float = 0.95) -> tuple[float, float, float]:
    """(k/n, low, high): the fraction and its exact (Clopper-Pearson) confidence interval."""
    if n <= 0:
        return float("nan"), 0.0, 1.0
    # the beta quantiles of scipy.stats.binomtest(k, n).proportion_ci(method="exact"), from
    # scipy.special: importing scipy.stats took 0.4-1.4 s at the end of every sweep
    from scipy.special import betaincinv
    k, n, tail = int(k), int(n), (1.0 - confidence) / 2.0
    low = 0.0 if k == 0 else float(betaincinv(k, n - k + 1, tail))
    high = 1.0 if k == n else float(betaincinv(k + 1, n - k, 1.0 - tail))
    return k / n, low, high


def _records(out: Path, names) -> dict:
    recs = {}
    for n in names:
        p = out / "variants" / f"{n}.npz"
        if p.is_file():
            with np.load(p) as z:
                recs[n] = {c: z[c] for c in ("t", "r", "y", "u")}
    return recs


def _envelope_data(out: Path, table: pd.DataFrame, nominal: Optional[dict]) -> Optional[dict]:
    """What envelope.png shows: the records of the variants that ran (from variants/<i>.npz),
    which of them were not stabilised, and the nominal run's; None when there is no record."""
    ok = table[table["status"] == "ok"] if len(table) else table
    recs = _records(out, [int(v) for v in ok["variant"]] if len(ok) else [])
    nom = _records(out, ["nominal"]).get("nominal") if nominal and nominal.get("status") == "ok" else None
    if not recs and nom is None:
        return None
    stable = {int(r.variant): bool(r.stable) for r in ok.itertuples()} if len(ok) else {}
    return {"recs": recs, "nominal": nom, "unstable": [n for n in recs if not stable.get(n, True)]}


def _envelope_figure(spec, data: dict):
    """envelope.png's figure of ``data`` (:func:`_envelope_data`): axes y and u, the bands of
    the variants, those not stabilised one by one, the nominal run and the set point."""
    from matplotlib.figure import Figure
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    recs, nom = data["recs"], data["nominal"]
    ref = nom if nom is not None else next(iter(recs.values()))
    t = ref["t"]
    fig = Figure(figsize=(9, 6.5))
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 1, sharex=True)
    for ax, sig, lab in zip(axes, ("y", "u"), ("y (plant output)", "u (plant input)")):
        if recs:
            M = np.vstack([np.interp(t, r["t"], r[sig]) for r in recs.values()])
            ax.fill_between(t, M.min(0), M.max(0), color="tab:blue", alpha=0.2,
                            label=f"min–max of {len(recs)} variants")
            ax.fill_between(t, np.percentile(M, 5, 0), np.percentile(M, 95, 0), color="tab:blue",
                            alpha=0.35, label="5–95 %")
            for k, n in enumerate(data["unstable"]):
                r = recs[n]
                ax.plot(r["t"], r[sig], color="tab:red", lw=0.8, label="not stabilised" if k == 0 else None)
        if nom is not None:
            ax.plot(nom["t"], nom[sig], color="k", lw=1.2, label="nominal plant")
        if sig == "y":
            ax.plot(ref["t"], ref["r"], color="tab:green", lw=1.0, ls="--", label="set point")
        ax.set_ylabel(lab)
        ax.legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t [s] (last estimation's record)")
    fig.suptitle(f"sweep {spec.name}: plant-loop envelope of the last estimation")
    # fixed margins, as tight_layout puts them for these labels: tight_layout drew the
    # figure an extra time
    fig.subplots_adjust(left=0.085, right=0.98, top=0.925, bottom=0.09, hspace=0.08)
    return fig


def _envelope(out: Path, spec, table: pd.DataFrame, nominal: Optional[dict]) -> bool:
    data = _envelope_data(out, table, nominal)
    if data is None:
        return False
    _envelope_figure(spec, data).savefig(out / "envelope.png", dpi=100)
    return True


def _scatter_data(spec, table: pd.DataFrame) -> Optional[dict]:
    """What scatter.png shows of ``table``: per (metric, parameter) panel the x and y of its
    four marker kinds; None when there is no perturbed parameter to plot against."""
    # the perturbed parameters (one set by an override only has a value in that variant)
    perturbed = {f"param_{n}" for n in getattr(spec, "perturb", {}) or {}}
    params = [c for c in table.columns if c.startswith("param_")
              and (c in perturbed or not perturbed)] if len(table) else []
    if not params:
        return None
    ok = (table["status"] == "ok").to_numpy()
    stable = table["stable"].astype(bool).to_numpy()
    xs = {p: pd.to_numeric(table[p], errors="coerce").to_numpy(float) for p in params}
    panels = {}
    for col, _ in METRICS:
        vals = (pd.to_numeric(table[col], errors="coerce").to_numpy(float) if col in table
                else np.full(len(table), np.nan))
        fin = ok & np.isfinite(vals)
        inf = ok & np.isinf(vals)
        for p in params:
            x = xs[p]
            panels[col, p] = {"stabilised": (x[fin & stable], vals[fin & stable]),
                              "not stabilised": (x[fin & ~stable], vals[fin & ~stable]),
                              "inf": (x[inf], np.full(int(inf.sum()), 0.97)),
                              "failed": (x[~ok], np.full(int((~ok).sum()), 0.03)),
                              "finite": bool(fin.any())}
    return {"params": params, "panels": panels}


# the marker of each kind of point: (plt.plot format, size, colour, legend label, y in axes
# fraction: the points without a finite value sit at the top or bottom edge of the panel)
_MARKERS = {"stabilised": ("o", 4, "tab:blue", "stabilised", False),
            "not stabilised": ("x", 6, "tab:orange", "not stabilised", False),
            "inf": ("^", 6, "tab:gray", "inf (never settled)", True),
            "failed": ("v", 7, "tab:red", "failed", True)}


def _scatter_figure(spec, data: dict):
    """scatter.png's figure of ``data`` (:func:`_scatter_data`) and its lines: (metric,
    parameter) -> {marker kind: Line2D}."""
    from matplotlib.figure import Figure
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    params = data["params"]
    width = 3.6 * len(params)
    fig = Figure(figsize=(width, 2.8 * len(METRICS)))
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(METRICS), len(params), squeeze=False)
    lines = {}
    for row, (col, lab) in enumerate(METRICS):
        for c, p in enumerate(params):
            ax = axes[row][c]
            lines[col, p] = {}
            for kind, (fmt, ms, color, label, edge) in _MARKERS.items():
                extra = {"transform": ax.get_xaxis_transform()} if edge else {}   # y: axes fraction
                lines[col, p][kind], = ax.plot(*data["panels"][col, p][kind], fmt, ms=ms, color=color,
                                               label=label, **extra)
            if not data["panels"][col, p]["finite"]:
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
    fig.subplots_adjust(left=0.95 / width, right=1 - 0.15 / width, top=0.93, bottom=0.13,
                        wspace=0.32, hspace=0.3)
    return fig, lines


def _scatter_layout(spec, data: dict) -> tuple:
    """What of scatter.png's figure does not follow from its points alone: the title, the
    panels, and which panels have no finite value (their text and empty y axis)."""
    return (spec.name, tuple(data["params"]), tuple(p["finite"] for p in data["panels"].values()))


def scatter_draft(spec, table: pd.DataFrame) -> Optional[tuple]:
    """scatter.png's figure of a partial ``table``, drawn once in memory; None when there is
    nothing to plot yet. The sweep makes it while its last variants run on the other CPUs, so
    that the figure at its end is this one with its points moved (:func:`_scatter`): the
    figure, its axes and the tick objects its first drawing makes, two thirds of the drawing,
    are made before the last result, not after it."""
    import matplotlib
    matplotlib.use("Agg")
    data = _scatter_data(spec, table)
    if data is None:
        return None
    fig, lines = _scatter_figure(spec, data)
    fig.canvas.draw()
    return fig, lines, _scatter_layout(spec, data)


def _moved(draft: tuple, spec, data: dict):
    """The draft's figure with the points of ``data``, rescaled as a new figure of them would
    be; None when its layout is not that of ``data`` (a new figure is then made)."""
    fig, lines, layout = draft
    if layout != _scatter_layout(spec, data):
        return None
    for key, kinds in lines.items():
        for kind, line in kinds.items():
            line.set_data(*data["panels"][key][kind])
    for ax in fig.axes:
        ax.relim()
        ax.autoscale_view()
    return fig


def _scatter(out: Path, spec, table: pd.DataFrame, draft: Optional[tuple] = None) -> bool:
    data = _scatter_data(spec, table)
    if data is None:
        return False
    fig = _moved(draft, spec, data) if draft is not None else None
    if fig is None:
        fig = _scatter_figure(spec, data)[0]
    fig.savefig(out / "scatter.png", dpi=100)
    return True


def write_report(out: Path, spec, table: pd.DataFrame, nominal: Optional[dict] = None,
                 interrupted: bool | str = False, draft: Optional[tuple] = None) -> None:
    """sweep_summary's figures and report.md; ``interrupted``: True or the signal's name (the
    report says that the sweep was interrupted, and by what); ``draft``: a
    :func:`scatter_draft` of part of ``table`` (scatter.png is the same with it and without)."""
    import matplotlib
    matplotlib.use("Agg")
    n = len(table)
    ok = table[table["status"] == "ok"] if n else table
    k_stable = int(table["stable"].astype(bool).sum()) if n else 0
    n_failed = int((table["status"] != "ok").sum()) if n else 0
    frac, lo, hi = stabilised_fraction(k_stable, n)
    has_env = _envelope(out, spec, table, nominal) if spec.records else False
    has_sc = _scatter(out, spec, table, draft) if n else False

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
    overrides = getattr(spec, "overrides", {}) or {}
    over = ""
    if overrides:
        shown = [f"variant {i}: " + ", ".join(f"{k} = {one_line(f'{v:g}' if isinstance(v, float) else v, 40)}"
                                              for k, v in sorted(o.items()))
                 for i, o in sorted(overrides.items())[:10]]
        more = f"; and {len(overrides) - 10} more variants" if len(overrides) > 10 else ""
        over = "; overrides (start values set per variant): " + "; ".join(shown) + more
    lines += [f"Base scenario `{spec.scenario}`, {spec.variants} variants, seed {spec.seed}; parameters "
              f"perturbed uniformly: " + (", ".join(f"{k} ±{100 * v:g} %" for k, v in spec.perturb.items())
                                          or "none") + over, "",
              f"- stabilised: **{k_stable} of {n}** ({100 * frac:.1f} %, 95 % interval "
              f"{100 * lo:.1f}–{100 * hi:.1f} %, Clopper–Pearson; failed variants count as not "
              "stabilised): error in the last fifth of the record below 5 % of the last set-point step, "
              "both noise-free (`tail_error`) and in the noisy record (`record_tail_error`) "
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
