"""The claims of the unmodelled-errors study (``unmodelled_errors``), checked against its table.

Three questions, each a :class:`~experiments.verdicts.Claim`: does ρ0 still predict the error when
the truth carries errors the weightless model does not (and by how much it fails when the arm's
weight is ignored); does it predict it again with the weight in the model; and what do masses off
by ±10 % from the model's nominal ones cost.
"""

from __future__ import annotations

import math

from experiments.verdicts import FAILS, HOLDS, MC_TOLERANCE, PARTLY, Claim


def claim_unmodelled(t: dict) -> Claim:
    frame = t["unmodelled_errors"]
    off = frame[(frame.truth != "as modelled") & ~frame.model_gravity.astype(bool)]
    wins = cases = 0
    for _, group in off.groupby(["scenario", "truth"]):
        values = group.set_index("criterion")["mc_rho0_mm"]
        if "rho0" in values and len(values) > 1 and values.notna().all():
            cases += 1
            wins += bool(values["rho0"] <= values.drop("rho0").min())
    ratio = off["mc_ratio"].dropna()
    failed = int(off["mc_rho0_mm"].isna().sum())
    ignored = off[(off.truth == "gravity") & (off.criterion == "rho0")]
    verdict = HOLDS if failed == 0 and ratio.max() < 1.5 else FAILS
    return Claim("(beyond the paper) ρ0 still predicts the error when the truth carries errors "
                 "the model does not",
                 f"empirical / predicted {ratio.min():.1f}-{ratio.max():.0f}× under gravity or "
                 f"unidentified deviations; the arm's weight ignored by the model (ρ0 plans): "
                 + ", ".join(f"{s} {r:.3g}×" for s, r in zip(ignored.scenario, ignored.mc_ratio,
                                                             strict=True))
                 + f"; identification did not converge in {failed} of {len(off)} such checks; "
                 f"where both converged, the ρ0 plan beat the D-optimal one in {wins} of {cases} "
                 f"cases", verdict)


def claim_gravity_modelled(t: dict) -> Claim:
    frame = t["unmodelled_errors"]
    rows = frame[frame.model_gravity.astype(bool) & (frame.truth == "as modelled")]
    checked = rows.dropna(subset=["mc_ratio"])
    within = checked.mc_ratio.between(1 - MC_TOLERANCE, 1 + MC_TOLERANCE).all()
    inside = checked.mc_inside.astype(bool)
    better = (checked.mc_rho0_mm < checked.mc_uncalibrated_mm).all()
    verdict = (FAILS if not (len(checked) and within and better)
               else HOLDS if len(checked) == len(rows) and inside.all() else PARTLY)
    return Claim("(beyond the paper) With the arm's weight in the model, ρ0 predicts the "
                 f"Monte-Carlo error again (within {MC_TOLERANCE:.0%}, inside the 95 % interval) "
                 "and calibration lowers the test-pose error",
                 f"empirical / predicted {checked.mc_ratio.min():.3f}-{checked.mc_ratio.max():.3f}"
                 f" over the {len(checked)} plans judged of {', '.join(rows.scenario.unique())}"
                 f"{_unjudged(rows)}; the prediction inside the 95 % interval for "
                 f"{int(inside.sum())} of {len(checked)}; the test-pose error before -> after "
                 "calibration: "
                 + ", ".join(f"{s} {c} plan {b:.3g} -> {a:.2g} mm" for s, c, b, a in zip(
                     checked.scenario, checked.criterion, checked.mc_uncalibrated_mm,
                     checked.mc_rho0_mm, strict=True)),
                 verdict)


def claim_mass_error(t: dict) -> Claim:
    frame = t["unmodelled_errors"]
    off = frame[frame.model_gravity.astype(bool) & frame.truth.str.startswith("masses")]
    judged = off.dropna(subset=["mc_ratio"])
    parts = [f"{truth}: MC / ρ0 {g.mc_ratio.min():.3g}-{g.mc_ratio.max():.3g}×, the error "
             f"{g.mc_vs_as_modelled.min() + 1:.3g}-{g.mc_vs_as_modelled.max() + 1:.3g}× the one "
             f"with the masses right" for truth, g in judged.groupby("truth", sort=False)]
    worse = int((judged.mc_rho0_mm >= judged.mc_uncalibrated_mm).sum())
    worst = judged.mc_ratio.max() if len(judged) else math.inf
    verdict = HOLDS if worst <= 1 + MC_TOLERANCE else PARTLY if worst < 2.0 else FAILS
    return Claim("(beyond the paper) ρ0 still predicts the error when the truth's masses (links "
                 "and tool) are off by ±10 % from the model's nominal ones",
                 "; ".join(parts) + f" ({', '.join(off.scenario.unique())}{_unjudged(off)}); "
                 f"after calibration the test pose is no better than before in {worse} of "
                 f"{len(judged)} checks", verdict)


def _unjudged(rows) -> str:
    """The rows' plans that no Monte-Carlo run could judge, and why (``mc_note``), as a clause."""
    refused = rows[rows.mc_ratio.isna()].drop_duplicates(["scenario", "criterion"])
    if not len(refused):
        return ""
    return "; not judged: " + ", ".join(f"the {s} {c} plan ({note})" for s, c, note in zip(
        refused.scenario, refused.criterion, refused.mc_note, strict=True))
