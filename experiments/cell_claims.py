"""The claim of the work-cell study (``cell_constraints``), checked against its criteria table."""

from __future__ import annotations

from experiments.verdicts import FAILS, HOLDS, PARTLY, Claim, pct


def claim_cell(t: dict) -> Claim:
    """ρ0 against the other criteria in the cell, by the Monte-Carlo errors of their plans: holds
    where the best ρ0 plan is better than every other with disjoint 95 % intervals, partly where
    it is better but the intervals overlap."""
    rows = t["cell_criteria"].dropna(subset=["mc_rho0_mm"]).sort_values("mc_rho0_mm")
    ours, others = rows[rows.criterion == "rho0"], rows[rows.criterion != "rho0"]
    text = "no ρ0 plan could be checked"
    wins = apart = False
    if len(ours):
        best, rival = ours.iloc[0], others.iloc[0] if len(others) else None
        wins = rival is None or rival.mc_rho0_mm > best.mc_rho0_mm
        apart = rival is None or rival.mc_ci_low_mm > best.mc_ci_high_mm
        text = f"ρ0 plan ({best.planner}) {best.mc_rho0_mm:.5f} mm" + ("" if rival is None else (
            f", best other ({rival.criterion}) {rival.mc_rho0_mm:.5f} mm, "
            f"{pct(rival.mc_rho0_mm / best.mc_rho0_mm - 1)}, 95 % intervals "
            f"{'disjoint' if apart else 'overlap'}"))
    return Claim("(beyond the paper) In the work cell (C5-C7 kept), ρ0 still gives the best "
                 "accuracy at the test pose", "Monte-Carlo error at the test pose, plans of m = "
                 f"{t['cell_criteria'].m.max()} optimised in the cell: {text}",
                 HOLDS if wins and apart else PARTLY if wins else FAILS)
