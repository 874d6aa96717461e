"""The campaign: the sequence of estimations of one run, when it stops, and its table.

``estimations: auto`` (docs/method.md section 7) runs estimations until one improves neither
the settling time (2 % band) by more than ``STOP_SETTLING`` nor J^Delta with the campaign's
common weights by more than ``STOP_J``, both relative to the best earlier estimation; at most
``max_estimations``. Under rule ``model_aware`` a campaign whose rule keeps the best controller
repeats that record, so it stops at the first estimation that keeps it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["STOP_SETTLING", "STOP_J", "stop_reason", "CampaignRow", "campaign_rows"]

STOP_SETTLING = 0.02
STOP_J = 0.05


def stop_reason(results) -> str | None:
    """Why an ``auto`` campaign stops after the last of ``results`` (a list of
    :class:`pyid.experiment.Estimation`), or None to go on. From the second estimation on: the
    last one improved neither settling nor J^Delta (common weights) beyond the margins."""
    if len(results) < 2:
        return None
    last, earlier = results[-1], results[:-1]
    st_best = min(e.settling_time_s for e in earlier)
    J_best = min(_J(e) for e in earlier)
    better_st = np.isfinite(last.settling_time_s) and last.settling_time_s < (1 - STOP_SETTLING) * st_best
    better_J = _J(last) < (1 - STOP_J) * J_best
    if better_st or better_J:
        return None
    return (f"estimation {last.index} improved neither the settling time ({last.settling_time_s:.0f} s, "
            f"best earlier {st_best:.0f} s) by more than {STOP_SETTLING:.0%} nor J^Delta "
            f"({_J(last):.4g}, best earlier {J_best:.4g}) by more than {STOP_J:.0%}")


def _J(e) -> float:
    return float((e.J_common or e.J).J)


@dataclass(frozen=True)
class CampaignRow:
    """One estimation of the campaign table (report.md, the campaign figure)."""
    index: int
    phi: float
    kept_from: int
    overshoot_pct: float
    settling_s: float
    settling_5pct_s: float
    J_common: float
    gain: float
    reason: str


def campaign_rows(results) -> list[CampaignRow]:
    """The campaign table: per estimation, the design's phi (and the estimation whose controller
    it kept), the measured overshoot, settling times, J^Delta (common weights), the identified
    model's DC gain and the redesign rule's reason."""
    rows = []
    for e in results:
        d = e.design
        rows.append(CampaignRow(e.index, float(e.controller.phi), int(getattr(d, "kept_from", 0) or 0),
                                float(e.overshoot_pct), float(e.settling_time_s),
                                float(e.settling_time_5pct_s), _J(e), float(e.model.gain),
                                getattr(d, "reason", "") if d is not None else ""))
    return rows
