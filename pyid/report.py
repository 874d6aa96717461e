"""Figures (the paper's Figs. 3-9) and report.md of an experiment.

matplotlib is imported by the figure functions only (object-oriented API on the Agg canvas, no
pyplot): a run renders them in the worker process of :mod:`pyid.figures`, so the run's own
process never imports it.
"""
from __future__ import annotations

import hashlib
import os
import platform
from pathlib import Path

import numpy as np

__all__ = ["write_report"]


def poly_str(p, var: str = "s") -> str:
    """Polynomial as text, highest power first, 4 significant digits: 's^2 + 0.0055 s'."""
    p = np.atleast_1d(np.asarray(p, float))
    n = p.size - 1
    terms = []
    for i, c in enumerate(p):
        k = n - i
        if c == 0 and p.size > 1:
            continue
        mag = f"{abs(c):.4g}"
        pw = "" if k == 0 else (var if k == 1 else f"{var}^{k}")
        body = pw if (mag == "1" and pw) else (f"{mag} {pw}".strip())
        sign = "-" if c < 0 else "+"
        terms.append((sign, body))
    if not terms:
        return "0"
    first = ("-" if terms[0][0] == "-" else "") + terms[0][1]
    return " ".join([first] + [f"{sg} {b}" for sg, b in terms[1:]])


def tf_str(num, den) -> str:
    return f"({poly_str(num)}) / ({poly_str(den)})"


def _sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    def v(name):                    # the installed version, without importing the package
        try:
            return version(name)
        except PackageNotFoundError:
            return "not installed"
    return {"python": platform.python_version(), "numpy": np.__version__, "scipy": v("scipy"),
            "control": v("control"), "fmpy": v("fmpy"), "pandas": v("pandas"),
            "matplotlib": v("matplotlib")}


def _figure(figsize, rows: int = 1, sharex: bool = False):
    """(figure, axes) on an Agg canvas, without pyplot (no figure manager, nothing to close)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, 1, sharex=sharex)


def _save(fig, path: Path) -> None:
    """The figure as PNG at ``path``, written under a temporary name first: a run stopped while
    it draws leaves no half-written PNG (the next run in the folder removes the temporary)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        fig.savefig(tmp, dpi=110, format="png")
        os.replace(tmp, path)
    except OSError as exc:                  # named by the figure, not by its temporary
        raise OSError(exc.errno, exc.strerror, str(path)) from exc


def _label(spec, fallback: str) -> str:
    """Axis label of a mapped signal: its FMU name and the scenario's unit (if given)."""
    unit = getattr(spec, "unit", None)
    return f"{spec.name} [{unit}]" if unit else f"{spec.name} ({fallback})"


def _fig_loop(d: Path, est, y_op: float, u_op: float, sc=None) -> str:
    df, ml = est.plant, est.model_loop
    fig, (ax1, ax2) = _figure((8, 6), 2, sharex=True)
    ax1.plot(df["t"], df["y_meas"] + y_op, color="0.75", lw=0.6, label="plant loop, measured")
    ax1.plot(df["t"], df["y"], label="plant loop (FMU), noise-free")
    ax1.plot(ml.t, ml.y + y_op, "--", label="model loop (C with its design model)")
    ax1.plot(df["t"], df["r"] + y_op, ":", color="k", lw=0.8, label="set point")
    ax1.set_ylabel(_label(sc.plant.output, "output, user units") if sc else "output")
    ax1.legend(fontsize=8)
    ax1.set_title(f"Estimation {est.index}: overshoot {est.overshoot_pct:.1f} %, "
                  f"settling {est.settling_time_s:.0f} s", y=1.0)
    ax2.step(df["t"], df["u"], where="post", label="plant loop")
    ax2.step(ml.t, ml.u + u_op, "--", where="post", label="model loop")
    ax2.set_ylabel(_label(sc.plant.input, "input, user units") if sc else "input")
    ax2.set_xlabel("time [s]")
    ax2.legend(fontsize=8)
    fig.subplots_adjust(left=0.1, right=0.97, top=0.94, bottom=0.08, hspace=0.12)
    name = f"estimation_{est.index}_loops.png"
    _save(fig, d / name)
    return name


def _num(x: float, fmt: str) -> str:
    return "–" if not np.isfinite(x) else format(x, fmt)


def _comparison_lines(results) -> list:
    """One table per estimation: dual-YK schemes and baselines (pyid.comparison) side by side."""
    lines = ["", "## Identification methods on the same records", "",
             "Every model identified from the same closed-loop record (u, y measured): the dual-YK "
             "schemes and what a user would run instead (`pyid/baselines.py`: direct ARX, direct "
             "output error, N4SID). Gain error: against the secant gain of the set-point step from "
             "two steady states of the plant FMU. Loop gap: rms of y, plant loop vs the loop of the "
             "in-loop controller with the model (K). Design: the controller the next redesign would "
             "make from the model; predicted on its own model loop, achieved on the loop of the "
             "reference model (the row with the smallest loop gap); – when not evaluated "
             "(`pyid run --compare-designs`). The standard scheme's order grows before reduction."]
    for e in results:
        k_sec = e.comparison[0].secant_gain if e.comparison else float("nan")
        lines += ["", f"### Estimation {e.index}", "",
                  f"Secant gain of the step K_s = {_num(k_sec, '.5g')}.", "",
                  "| method | order | model b/a | K | τ s | gain error % | loop gap (output units) | "
                  "overshoot % pred. / achieved | settling s pred. / achieved | note |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for c in e.comparison:
            mtxt = tf_str(c.model.b, c.model.a) if c.model else "–"
            lines.append(f"| {c.scheme} | {c.order if c.order >= 0 else '–'} | {mtxt} | {_num(c.gain, '.4g')} | "
                         f"{_num(c.tau, '.4g')} | {_num(c.gain_error_pct, '+.1f')} | "
                         f"{_num(c.loop_gap, '.4f')} | {_num(c.predicted_overshoot_pct, '.2f')} / "
                         f"{_num(c.achieved_overshoot_pct, '.2f')} | {_num(c.predicted_settling_s, '.0f')}"
                         f" / {_num(c.achieved_settling_s, '.0f')} | {c.note.replace('|', '/')} |")
    return lines


def _fig_campaign(d: Path, rows) -> str:
    """The campaign figure: settling (2 % and 5 %), overshoot, J^Delta (common weights) and the
    identified model's gain per estimation."""
    idx = [r.index for r in rows]
    fig, axs = _figure((6, 7), 4, sharex=True)
    axs[0].plot(idx, [r.settling_s for r in rows], "o-", label="2 % band")
    axs[0].plot(idx, [r.settling_5pct_s for r in rows], "s--", label="5 % band")
    axs[0].set_ylabel("settling [s]"); axs[0].legend(fontsize=8)
    axs[1].plot(idx, [r.overshoot_pct for r in rows], "o-")
    axs[1].set_ylabel("overshoot [%]")
    axs[2].semilogy(idx, [r.J_common for r in rows], "o-")
    axs[2].set_ylabel("J^Δ (common)")
    axs[3].plot(idx, [r.gain for r in rows], "o-")
    axs[3].set_ylabel("model gain")
    for r in rows:
        if r.kept_from:
            axs[0].annotate(f"kept {r.kept_from}", (r.index, r.settling_s), fontsize=7,
                            textcoords="offset points", xytext=(0, 6), ha="center")
    for ax in axs:
        ax.grid(True, which="both", alpha=0.3)
    axs[-1].set_xticks(idx); axs[-1].set_xlabel("estimation")
    fig.subplots_adjust(left=0.16, right=0.97, top=0.98, bottom=0.08, hspace=0.1)
    _save(fig, d / "campaign.png")
    return "campaign.png"


def _campaign_lines(d: Path, sc, results, stopped) -> list:
    from .campaign import campaign_rows
    rows = campaign_rows(results)
    rd = sc.design.redesign
    n = sc.estimations
    head = (f"`estimations: auto` (at most {sc.max_estimations}): stopped after estimation "
            f"{len(results)}: {stopped}." if n == "auto" else f"{n} estimations (fixed number).")
    lines = ["", "## Campaign", "", head + f" Redesign rule `{rd.rule}` (docs/method.md section 7).",
             "", "| estimation | φ | controller | overshoot % | settling s (2 %) | settling s (5 %) | "
             "J^Δ common | model gain | why this design |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        who = "a-priori" if r.index == 1 else (f"kept from {r.kept_from}" if r.kept_from else "new")
        lines.append(f"| {r.index} | {r.phi:.4g} | {who} | {r.overshoot_pct:.2f} | {r.settling_s:.0f} | "
                     f"{r.settling_5pct_s:.0f} | {r.J_common:.4g} | {r.gain:.4g} | "
                     f"{(r.reason or '–').replace('|', '/')} |")
    lines += ["", "![campaign](campaign.png)"]     # drawn with the summary figures
    return lines + _validation_lines(results)


def _validation_lines(results) -> list:
    """The validation model of each record (rule model_aware): its order, its fit against M's
    and the equation-error yardstick's, and the fit check (docs/method.md section 7)."""
    vs = [(e.index, e.validation) for e in results if getattr(e, "validation", None) is not None]
    if not vs:
        return []
    lines = ["", "### Validation models", "",
             "The model each record's redesign is checked against, its rms output error on the "
             "record against the identified model's and the best equation-error model's "
             "(the fit check: docs/method.md section 7).", "",
             "| record | V's order | rms V | rms M | rms ARX | fit check |", "|---|---|---|---|---|---|"]
    for i, V in vs:
        order = len(V.model.a) - 1
        check = ("passed" + (f" ({V.note})" if V.note else "")) if V.trusted else f"**failed**: {V.problem}"
        lines.append(f"| {i} | {order} | {V.rms:.4g} | {V.rms_design:.4g} | {V.rms_reference:.4g} | "
                     f"{check.replace('|', '/')} |")
    failed = [i for i, V in vs if not V.trusted]
    if failed:
        lines += ["", f"**The validation model of record(s) {', '.join(map(str, failed))} does not "
                      "describe its record: no new design was made from it** (the redesign kept the "
                      "controller that ran; see the campaign table)."]
    return lines


def _fig_campaign_of(d: Path, results) -> str:
    from .campaign import campaign_rows
    return _fig_campaign(d, [e.campaign if hasattr(e, "campaign") else campaign_rows([e])[0]
                             for e in results])


def _fig_nR(d: Path, results) -> str:
    """nR_iterations.png: max |n_R| / max |model coefficient| per iteration of every record."""
    fig, ax = _figure((7, 4))
    for est in results:
        it = est.identification.iterations
        ax.semilogy([x.index for x in it], [max(x.n_R_rel, 1e-17) for x in it], "o-",
                    label=f"estimation {est.index}")
    ax.set_xlabel("iteration"); ax.set_ylabel("max |n_R| / max |model coefficient|")
    ax.legend(); ax.grid(True, which="both", alpha=0.3)
    fig.subplots_adjust(left=0.14, right=0.97, top=0.96, bottom=0.12)
    _save(fig, d / "nR_iterations.png")
    return "nR_iterations.png"


def _fig_J(d: Path, results) -> str:
    """J_delta.png (Fig. 9): J^Delta and its two terms per estimation."""
    fig, ax = _figure((6, 4))
    idx = [e.index for e in results]
    ax.semilogy(idx, [e.J.J for e in results], "o-", label="J^Δ")
    ax.semilogy(idx, [e.J.J_y for e in results], "s--", label="y-term")
    ax.semilogy(idx, [max(e.J.J_du, 1e-300) for e in results], "^--", label="u̇-term")
    ax.set_xticks(idx); ax.set_xlabel("estimation"); ax.set_ylabel("performance error (15)")
    ax.legend(); ax.grid(True, which="both", alpha=0.3)
    fig.subplots_adjust(left=0.15, right=0.97, top=0.96, bottom=0.13)
    _save(fig, d / "J_delta.png")
    return "J_delta.png"


# the summary figures of a run, each drawn by its own function (the figure worker draws them
# side by side)
SUMMARY_DRAW = {"nR_iterations.png": _fig_nR, "J_delta.png": _fig_J, "campaign.png": _fig_campaign_of}
SUMMARY_FIGURES = tuple(SUMMARY_DRAW)


def _fig_summary(d: Path, results, names=SUMMARY_FIGURES) -> list:
    """nR_iterations.png (n_R per iteration), J_delta.png (Fig. 9) and campaign.png (or those of
    ``names``). ``results``: Estimations, or their :func:`pyid.figures.estimation_data` (with
    ``campaign``, the row of :func:`pyid.campaign.campaign_rows`)."""
    return [SUMMARY_DRAW[n](d, results) for n in names]


def write_report(d: Path, sc, results, nominal, u_op: float, prep=None, figures=None,
                 stopped=None) -> None:
    """Figures and report.md; ``figures``: a :class:`pyid.figures.FigureWorker` that has been
    rendering the loop figures during the run (default: all are rendered here); ``stopped``:
    why an ``estimations: auto`` campaign stopped."""
    d = Path(d)
    y_op = sc.operating_point.y
    if figures is not None:
        figs = figures.finish(d, sc, results, u_op)       # every figure on disk, or an error
    else:
        figs = [_fig_loop(d, est, y_op, u_op, sc) for est in results]
        _fig_summary(d, results)

    fmu = sc.fmu_path
    lines = [f"# Scenario `{sc.name}`", "", sc.description.strip(), "",
             f"- plant FMU: `{sc.plant.fmu}` (sha256 `{_sha256(fmu)}`)",
             f"- operating point: y = {y_op}, u = {u_op:.6g} (user units; "
             f"{prep.op.method if prep else 'given'})",
             f"- T_s = {sc.sampling_time} s, horizon {sc.horizon} s per record, noise σ = "
             f"{sc.noise.sigma} (seed {sc.noise.seed})",
             f"- nominal model G_N = {tf_str(nominal.b, nominal.a)} (deviations, user units)",
             f"- design: μ = {sc.design.mu}, φ = {sc.design.phi}, observer {sc.design.observer}, "
             f"redesign rule `{sc.design.redesign.rule}`",
             "- versions: " + ", ".join(f"{k} {v}" for k, v in _versions().items()), "",
             "Overshoot, settling time (2 % band; 5 % band in brackets) and J^Δ are measured on the "
             "**reference response** of each estimation: the same controller on the same plant FMU "
             "without measurement noise (`estimation_<i>/reference_response.csv`; with σ = 0 the "
             "record itself). The identification uses the noisy record. J^Δ (eq. 15) with each "
             "design's own weights and, for a comparison across the campaign, with the first "
             "design's weights (common) (docs/method.md section 9).", "",
             "## Summary", "",
             "| estimation | overshoot % (predicted) | settling s (predicted) [5 %] | J^Δ own | "
             "J^Δ y-term | J^Δ u̇-term | J^Δ common | controller C_i = q/p | identified model |",
             "|---|---|---|---|---|---|---|---|---|"]
    for e in results:
        Jc = e.J_common or e.J
        lines.append(f"| {e.index} | {e.overshoot_pct:.2f} ({e.predicted_overshoot_pct:.2f}) | "
                     f"{e.settling_time_s:.0f} ({e.predicted_settling_s:.0f}) "
                     f"[{e.settling_time_5pct_s:.0f}] | {e.J.J:.4g} | "
                     f"{e.J.J_y:.4g} | {e.J.J_du:.4g} | {Jc.J:.4g} | "
                     f"{tf_str(e.controller.q, e.controller.p)} | {tf_str(e.model.b, e.model.a)} |")
    lines += ["", "## Start of each record", "",
              f"Every record must start within operating_point.tolerance = {sc.operating_point.tolerance:g} "
              "of y_op; the input is set to u_op before and during the FMU's initialisation.", "",
              "| estimation | y(0) | y(0) − y_op | settled s | how the start state was obtained |",
              "|---|---|---|---|---|"]
    for e in results:
        if e.start is not None:
            lines.append(f"| {e.index} | {e.start.y0:.6g} | {e.start.y0 - y_op:.2e} | "
                         f"{e.start.settled_s:g} | {e.start.how} |")
    if any(len(e.steps) > 1 for e in results) or any(not e.steps_settled for e in results):
        lines += ["", "## Set-point steps", "",
                  "| estimation | step | time s | from → to | overshoot % | settling s (2 % band) | settled before the next step |",
                  "|---|---|---|---|---|---|---|"]
        for e in results:
            for j, m in enumerate(e.steps, 1):
                lines.append(f"| {e.index} | {j} | {m.step.time:g} | {m.step.r_from + y_op:g} → "
                             f"{m.step.r_to + y_op:g} | {m.overshoot_pct:.2f} | {m.settling_time_s:.0f} | "
                             f"{'yes' if m.reached else '**not settled in its window**'} |")
    if prep is not None and any(c.note for c in prep.setpoints):
        lines += ["", "Set-point reachability: " + "; ".join(f"{c.value:g}: {c.note}"
                                                            for c in prep.setpoints if c.note)]
    if prep is not None and prep.unreachable:
        lines += ["", "**Set point not reached:** " + "; ".join(
            f"{c.value:g} needs about {c.u_needed:.4g} (outside the input range "
            f"[{sc.plant.input.range[0]:g}, {sc.plant.input.range[1]:g}])" for c in prep.unreachable)
            + " — the run was allowed by operating_point.allow_unreachable_setpoint."]
    lines += ["", "Predicted: the model loop of C_i with the model it was designed for. "
              f"J^Δ weights: μ and φ of each design (φ = {', '.join(f'{e.J.phi:g}' for e in results)})."]
    lines += _campaign_lines(d, sc, results, stopped)
    lines += _comparison_lines(results)
    lines += ["", "Tables: `summary.csv`, `iterations.csv`, `comparison.csv`; time series: "
              "`estimation_<i>/*.csv`.", "",
              "## Plant loop vs model loop (Figs. 3-8)", ""]
    lines += [f"![estimation {e.index}]({f})" for e, f in zip(results, figs)]
    lines += ["", "## n_R per iteration", "", "![nR](nR_iterations.png)", "",
              "## Performance error (Fig. 9)", "", "![J](J_delta.png)", ""]
    (d / "report.md").write_text("\n".join(lines))
