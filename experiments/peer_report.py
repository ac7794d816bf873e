"""The peer's part of REPORT.md: FIGAROH's section and claims, from the tables of
:mod:`experiments.peer_figaroh`.

The peer is optional, so are its tables: without them (a study run without FIGAROH, and no table
of an earlier run) the section says how to install it and the claims are left out.
"""

from __future__ import annotations

import pandas as pd

from experiments.claims import FAILS, HOLDS, MC_TOLERANCE, PARTLY, Claim, pct
from experiments.figaroh_calls import INSTALL
from testbed.markdown_table import markdown_table

TABLES = ("peer_figaroh_parameters", "peer_figaroh_plans")
_PEER = ("figaroh socp", "figaroh detmax")


def present(t: dict) -> bool:
    return all(name in t for name in TABLES)


def peer_section(t: dict) -> str:
    head = "## Beyond the paper: the best-known peer, FIGAROH\n\n"
    if not present(t):
        return (f"{head}Not run: FIGAROH is an optional peer (README, \"Optional peer: "
                f"FIGAROH\"); install it with `{INSTALL}`, then run "
                "`python -m experiments.peer_figaroh`.\n")
    counts, plans = t["peer_figaroh_parameters"], t["peer_figaroh_plans"]
    count_cols = ["robot", "joints", "testbed_count", "figaroh_count", "agree",
                  "figaroh_count_base_prepended", "figaroh_joint_base", "figaroh_renamed_base",
                  "figaroh_absorbed"]
    plan_cols = ["robot", "m_rule", "m", "planner", "pool", "distinct_poses", "rho0_mm",
                 "mc_rho0_mm", "mc_ci_low_mm", "mc_ci_high_mm", "mc_inside", "mc_vs_hybrid",
                 "wall_time_s", "cpu_time_s", "peak_rss_mb", "baseline_rss_mb", "mc_note"]
    pool = int(plans["pool"].dropna().iloc[0])
    return (f"{head}FIGAROH {counts.figaroh_version.iloc[0]} (its own code, "
            "`experiments/figaroh_calls.py`), reading each robot's MJCF through pinocchio, "
            "beside the testbed. Base parameters of the geometric parameters with the base frame "
            "and the tip unknown, position measured: `testbed_count` is the testbed's minimal set "
            "of that question, `figaroh_count` what FIGAROH calibrates (its QR's base columns "
            "of the joints' placements, `figaroh_joint_base`, whose first six it renames as the "
            "base frame, `figaroh_renamed_base`, plus the tip's three, less what its absorbed-"
            "parameter check drops, `figaroh_absorbed`); `figaroh_count_base_prepended` is the "
            "same check with the base frame added in front instead of renaming. The merges of "
            "both are in `peer_figaroh_parameters.md`.\n\n"
            f"{markdown_table(counts[count_cols])}\n\n{_renaming(counts)}\n\n"
            f"Plans of the `geometric` scenario: FIGAROH's SOCP (its m heaviest weights; one "
            f"relaxation per robot, whose time every SOCP row repeats) and Detmax choose from "
            f"one pool of {pool} feasible candidates drawn by the scenario's own sampler; the "
            "hybrid plans over the whole feasible space. `m_rule`: a fixed m, or FIGAROH's own "
            "counts (`threshold`: its weights above 1e-5, the relaxation's support; `iroc`: "
            "where its D-criterion stops growing). Every plan is judged by the testbed: ρ0 at "
            "the test pose and its Monte-Carlo error there (one truth per robot); `mc_vs_hybrid` "
            "is that error over the hybrid's at the same m (positive: worse than the hybrid). "
            "Every planner ran in a process of its own on one core: `peak_rss_mb` is that "
            "process's peak resident memory after the plan, `baseline_rss_mb` its peak before "
            "planning (imports, robot, pool); `distinct_poses` < m: Detmax chose a pose twice.\n\n"
            f"{markdown_table(plans[plan_cols])}\n")


def _renaming(counts: pd.DataFrame) -> str:
    """Why FIGAROH's count differs where it does: the renamed names that are not the first
    joint's placement, whose direction the base frame's six then do not carry."""
    parts = []
    for row in counts[~counts.agree.astype(bool)].itertuples():
        renamed = [n.strip() for n in row.figaroh_renamed_base.split(",")]
        first = renamed[0].split("_", 2)[-1]
        lost = [n for n in renamed if n.split("_", 2)[-1] != first]
        parts.append(
            f"{row.robot}: FIGAROH counts {row.figaroh_count} where the testbed counts "
            f"{row.testbed_count}. Its QR keeps only {len(renamed) - len(lost)} of joint "
            f"{first}'s six placement parameters (the others merge into the next joint's), so "
            f"its renaming of the first six base columns as the base frame also renames "
            f"{', '.join(lost)}: that direction is then carried by nothing (the base frame's six "
            f"span joint {first}'s), and the absorbed-parameter check leaves "
            f"{row.figaroh_count}. With the base frame prepended, not renamed, the same check "
            f"gives {row.figaroh_count_base_prepended}.")
    return " ".join(parts) or "FIGAROH's count agrees with the testbed's on every robot."


def claim_peer_plans(t: dict) -> Claim | None:
    """The hybrid against FIGAROH's designs at every m both planned: holds where the hybrid's
    Monte-Carlo error is the lower with disjoint 95 % intervals in every comparison, partly where
    it is the lower in every one."""
    if not present(t):
        return None
    plans = t["peer_figaroh_plans"]
    peer = plans[plans.planner.isin(_PEER) & plans.mc_vs_hybrid.notna()]
    hybrid = plans[plans.planner == "hybrid"].set_index(["robot", "m"])
    wins = peer.mc_vs_hybrid > 0
    apart = [row.mc_ci_low_mm > hybrid.loc[(row.robot, row.m), "mc_ci_high_mm"]
             for row in peer.itertuples()]
    kr270 = peer[peer.robot == "kr270.xml"]
    shown = "; ".join(f"m = {m}: hybrid {hybrid.loc[('kr270.xml', m), 'mc_rho0_mm']:.4f} mm, "
                      + ", ".join(f"{p.split()[1].upper() if p.endswith('socp') else 'Detmax'} "
                                  f"{v:.4f} mm ({pct(d)})" for p, v, d in zip(
                                      g.planner, g.mc_rho0_mm, g.mc_vs_hybrid, strict=True))
                      for m, g in kr270.groupby("m"))
    verdict = HOLDS if wins.all() and all(apart) else PARTLY if wins.all() else FAILS
    return Claim("(beyond the paper) The hybrid's ρ0 plans are more accurate at the test pose "
                 "than the best-known peer's D-optimal designs (FIGAROH's SOCP and Detmax, from "
                 "a pool of the same scenario's candidates)",
                 f"Monte-Carlo error at the test pose, KR 270: {shown}; on the "
                 f"{peer.robot.nunique()} robots the hybrid's is the lower in {int(wins.sum())} "
                 f"of {len(peer)} comparisons, with disjoint 95 % intervals in {sum(apart)}",
                 verdict)


def claim_peer_rho0(t: dict) -> Claim | None:
    """ρ0 recomputed by the testbed for plans another tool made: inside their Monte-Carlo
    intervals (holds), within ``MC_TOLERANCE`` (partly)."""
    if not present(t):
        return None
    plans = t["peer_figaroh_plans"]
    peer = plans[plans.planner.isin(_PEER)].dropna(subset=["mc_ratio"])
    inside = peer.mc_inside.astype(bool)
    within = peer.mc_ratio.between(1 - MC_TOLERANCE, 1 + MC_TOLERANCE)
    verdict = (HOLDS if len(peer) and inside.all() else PARTLY if len(peer) and within.all()
               else FAILS)
    return Claim("(this testbed) ρ0 predicts the test-pose error of plans it did not make "
                 "(FIGAROH's), within their Monte-Carlo interval",
                 f"ρ0 inside the 95 % interval for {int(inside.sum())} of {len(peer)} FIGAROH "
                 f"plans; empirical / predicted {peer.mc_ratio.min():.3f}-"
                 f"{peer.mc_ratio.max():.3f}", verdict)


def claim_peer_counts(t: dict) -> Claim | None:
    """FIGAROH's base-parameter count against the testbed's, robot by robot."""
    if not present(t):
        return None
    counts = t["peer_figaroh_parameters"]
    agree = counts.agree.astype(bool)
    return Claim("(beyond the paper) The peer (FIGAROH) counts the base parameters the testbed "
                 "counts, on every shipped robot",
                 ", ".join(f"{r}: FIGAROH {f}, testbed {s}" for r, f, s in zip(
                     counts.robot, counts.figaroh_count, counts.testbed_count, strict=True)),
                 HOLDS if agree.all() else FAILS)


PEER_CLAIMS = (claim_peer_plans, claim_peer_rho0, claim_peer_counts)
