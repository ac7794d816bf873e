"""The paper's claims (and this study's), each checked against the experiments' tables.

A check reads the tables (by name, as :func:`experiments.report.load` returns them) and gives a
:class:`Claim`: what the paper says, what the tables measured, and a verdict, ``HOLDS``,
``PARTLY`` or ``FAILS``, by the thresholds below (:mod:`experiments.verdicts` holds the shared
ones). The paper's numbers come from :mod:`testbed.wu2013`; nothing measured is typed in. The
claims of the unmodelled-errors study are :mod:`experiments.unmodelled_claims`', the work cell's
:mod:`experiments.cell_claims`'.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import pandas as pd

from experiments.cell_claims import claim_cell
from experiments.unmodelled_claims import claim_gravity_modelled, claim_mass_error, claim_unmodelled
from experiments.verdicts import FAILS, HOLDS, MC_TOLERANCE, PARTLY, Claim, pct
from testbed.wu2013 import (
    WU2013_3X4_GAP,
    WU2013_GA_GAP,
    WU2013_GA_SPREAD,
    WU2013_PARALLEL_CORES,
    WU2013_PARALLEL_SPEEDUP,
    WU2013_RANDOM_GAP,
    WU2013_TIME,
    seconds,
)

NEAR_EQUAL = 0.02  # "nearly equal": within 2 %
ABOUT = 0.03  # "about x %": within 3 percentage points of x
PARALLEL_EFFICIENCY = 0.8  # speed-up per worker for "scales with the cores"


def best_by_planner(t1: pd.DataFrame) -> pd.DataFrame:
    """Best ρ0 [mm] of each planner (columns) for each m (rows)."""
    return t1.pivot(index="m", columns="planner", values="rho0_min_mm")


def claim_random_gap(t: dict) -> Claim:
    best = best_by_planner(t["table1_rho0"])
    optimum = best.drop(columns="random").min(axis=1)
    gap = best["random"] / optimum - 1.0
    lo, hi = WU2013_RANDOM_GAP
    inside = gap.between(lo, hi)
    verdict = HOLDS if inside.all() else PARTLY if (gap > 0).all() else FAILS
    measured = ", ".join(f"m = {m}: {pct(g)}" for m, g in gap.items())
    return Claim(f"Random search is worse than the optimum by {lo:.0%}-{hi:.0%} (Section 3.1)",
                 f"best random plan vs the best of the other planners: {measured}", verdict)


def claim_ga_vs_gradient(t: dict) -> Claim:
    best = best_by_planner(t["table1_rho0"])
    gap = best["genetic"] / best["gradient"] - 1.0
    close = gap.abs() <= WU2013_GA_GAP + 0.005
    verdict = HOLDS if close.all() else PARTLY if (gap <= WU2013_GA_GAP + 0.005).all() else FAILS
    measured = ", ".join(f"m = {m}: {pct(g)}" for m, g in gap.items())
    return Claim(f"The GA is within about {WU2013_GA_GAP:.0%} of the gradient search (Section 3.1)",
                 f"best GA plan vs best gradient plan: {measured} (negative: the GA is better)",
                 verdict)


def claim_ga_spread(t: dict) -> Claim:
    runs = t["figure1_ga"]
    spread = runs["rho0_mm"].max() / runs["rho0_mm"].min() - 1.0
    verdict = HOLDS if abs(spread - WU2013_GA_SPREAD) <= 0.10 else PARTLY if spread > 0.05 else FAILS
    return Claim(f"The GA's runs (m = 3) differ by about {WU2013_GA_SPREAD:.0%}, so it must be "
                 f"repeated (Figure 1)",
                 f"(max - min) / min over {len(runs)} runs: {pct(spread)}", verdict)


def claim_3x4(t: dict) -> Claim:
    gap = _factorization_gap(t["table4_repetition"], 12, 3)
    verdict = (HOLDS if abs(gap - WU2013_3X4_GAP) <= ABOUT else PARTLY if gap > 0 else FAILS)
    why = (": the repeated plan is better, the 12-pose search did not reach the optimum "
           "(Table 4)" if gap < 0 else "")
    return Claim(f"3×4 is about {WU2013_3X4_GAP:.0%} worse than 12×1 (Table 4)",
                 f"3×4 vs 12×1: {pct(gap)}{why}", verdict)


def claim_near_equal(t: dict) -> Claim:
    gaps = {m0: _factorization_gap(t["table4_repetition"], 12, m0) for m0 in (6, 4)}
    worst = max(abs(g) for g in gaps.values())
    verdict = HOLDS if worst <= NEAR_EQUAL else PARTLY if worst <= 2.5 * NEAR_EQUAL else FAILS
    measured = ", ".join(f"{m0}×{12 // m0} vs 12×1: {pct(g)}" for m0, g in gaps.items())
    return Claim(f"6×2 and 4×3 nearly equal 12×1 (within {NEAR_EQUAL:.0%}; Table 4)", measured,
                 verdict)


def claim_repetition_cheaper(t: dict) -> Claim:
    t4 = t["table4_repetition"]
    rows = t4[t4.m == 12].set_index("m0")["wall_time_s"]
    ratio = rows[12] / rows[3]
    verdict = HOLDS if ratio > 1.5 else PARTLY if ratio > 1.0 else FAILS
    return Claim("Planning 3 poses costs much less than planning 12 (Table 4)",
                 f"hybrid search time m0 = 12 vs m0 = 3: {ratio:.1f}×", verdict)


def claim_random_fast(t: dict) -> Claim:
    t2 = t["table2_wall_time"]
    slowest = t2.loc[t2.planner == "random", "wall_time_serial_s"].max()
    limit = seconds(WU2013_TIME["random"][-1]) + 20.0
    return Claim("Random search needs under 2 minutes (Tables 1-2)",
                 f"slowest random search here: {slowest:.1f} s on one core",
                 HOLDS if slowest < limit else FAILS)


def claim_ga_faster(t: dict) -> Claim:
    t2 = t["table2_wall_time"]
    column = "cpu_time_serial_s" if "cpu_time_serial_s" in t2 else "wall_time_serial_s"
    t2 = t2.pivot(index="m", columns="planner", values=column)
    ratio = t2["gradient"] / t2["genetic"]
    wu2013 = [seconds(g) / seconds(a)
              for g, a in zip(WU2013_TIME["gradient"], WU2013_TIME["genetic"], strict=True)]
    verdict = HOLDS if (ratio >= 2.0).all() else PARTLY if (ratio > 1.0).all() else FAILS
    measured = ", ".join(f"m = {m}: {r:.1f}×" for m, r in ratio.items())
    return Claim(f"The GA is several times faster than the gradient search (paper: "
                 f"{min(wu2013):.1f}-{max(wu2013):.1f}×; Table 2)",
                 f"gradient time / GA time, one core ({column.split('_')[0]} time): {measured}",
                 verdict)


def claim_parallel(t: dict) -> Claim:
    t3 = t["table3_all_cores"]
    heavy = t3[t3.planner.isin(["gradient", "genetic", "hybrid"])]
    workers = int(heavy["workers"].iloc[0])
    efficiency = heavy["speedup"] / workers
    lo, hi = WU2013_PARALLEL_SPEEDUP
    verdict = (HOLDS if (efficiency >= PARALLEL_EFFICIENCY).all()
               else PARTLY if (heavy["speedup"] > 1.0).all() else FAILS)
    runtime = t.get("runtime", {})
    load = runtime.get("load_average_at_start", {}).get("table1_efficiency")
    shared = (f"; the machine was shared (load average {load:.1f} on {runtime['cpu_count']} cores "
              f"when Tables 1-3 started), which distorts both times" if load is not None
              and load > runtime.get("cpu_count", math.inf) else "")
    return Claim(f"Parallel computing divides the time by about the number of cores (paper: "
                 f"{lo:.0f}-{hi:.0f}× on {WU2013_PARALLEL_CORES}; Table 3)",
                 f"speed-up on {workers} workers (gradient, GA, hybrid): "
                 f"{heavy['speedup'].min():.2f}-{heavy['speedup'].max():.2f}× "
                 f"(efficiency {efficiency.min():.0%}-{efficiency.max():.0%}){shared}", verdict)


def claim_identical(t: dict) -> Claim:
    t3 = t["table3_all_cores"]
    same = t3["identical_plans"].astype(bool)
    return Claim("(this testbed) Serial and parallel searches give the same plan, bit for bit",
                 f"{int(same.sum())} of {len(same)} plans identical", HOLDS if same.all() else FAILS)


def claim_hybrid_improves(t: dict) -> Claim:
    starts = t["figure2_hybrid"]
    gain = 1.0 - starts["final_rho0_mm"].min() / starts["ga_rho0_mm"].min()
    better = (starts["final_rho0_mm"] <= starts["ga_rho0_mm"] * (1 + 1e-12)).mean()
    verdict = HOLDS if gain > 0 and better == 1.0 else PARTLY if gain > 0 else FAILS
    return Claim("The hybrid's gradient phase improves on its GA starting points (Figure 2)",
                 f"best start {starts['ga_rho0_mm'].min():.5f} mm -> best solution "
                 f"{starts['final_rho0_mm'].min():.5f} mm ({pct(-gain)}); {better:.0%} of the "
                 f"{len(starts)} starts improved", verdict)


def claim_monte_carlo(t: dict) -> Claim:
    frames = [t[n] for n in ("table1_rho0", "table4_repetition", "criteria_comparison")]
    rows = pd.concat([f[["mc_rho0_mm", "mc_ci_low_mm", "mc_ci_high_mm", "mc_ratio"]]
                      .assign(predicted=f["mc_rho0_mm"] / f["mc_ratio"]) for f in frames])
    # a plan found by two experiments (the hybrid's m = 12 plan) is counted once
    rows = rows.dropna().drop_duplicates(subset=["predicted"])
    inside = ((rows.mc_ci_low_mm <= rows.predicted) & (rows.predicted <= rows.mc_ci_high_mm)).mean()
    verdict = (HOLDS if rows.mc_ratio.between(1 - MC_TOLERANCE, 1 + MC_TOLERANCE).all()
               else PARTLY if rows.mc_ratio.between(0.5, 2.0).all() else FAILS)
    return Claim("(this testbed) ρ0 of eq. 14 is the error the calibrated robot really has "
                 f"(within {MC_TOLERANCE:.0%}), when the model holds",
                 f"empirical / predicted {rows.mc_ratio.min():.3f}-{rows.mc_ratio.max():.3f} over "
                 f"the {len(rows)} distinct plans of Tables 1, 4 and the criteria study; the "
                 f"prediction lies inside the 95 % interval for {inside:.0%} of them (the plans "
                 f"share one truth and one seed of tracker noise, so these checks are correlated, "
                 f"not independent)", verdict)


def claim_central(t: dict) -> Claim:
    frame = t["criteria_comparison"]
    parts, wins = [], []
    for scenario, group in frame.groupby("scenario", sort=False):
        mine = group[group.criterion == "rho0"].dropna(subset=["mc_rho0_mm"])
        others = group[group.criterion != "rho0"].dropna(subset=["mc_rho0_mm"])
        if not len(mine):
            wins.append(False)
            parts.append(f"{scenario}: no ρ0 plan could be checked")
            continue
        ours = mine.loc[mine["mc_rho0_mm"].idxmin()]
        if not len(others):
            wins.append(True)
            parts.append(f"{scenario}: no other criterion gave a plan that could be checked")
            continue
        rival = others.loc[others["mc_rho0_mm"].idxmin()]
        margin = rival["mc_rho0_mm"] / ours["mc_rho0_mm"] - 1.0
        wins.append(margin > 0)
        apart = rival["mc_ci_low_mm"] > ours["mc_ci_high_mm"] or rival["mc_ci_high_mm"] < ours[
            "mc_ci_low_mm"]
        parts.append(f"{scenario}: ρ0 plan ({ours['planner']}) {ours['mc_rho0_mm']:.5f} mm, best "
                     f"other ({rival['criterion']}) {rival['mc_rho0_mm']:.5f} mm, {pct(margin)}"
                     f"{' (95 % intervals disjoint)' if apart else ' (95 % intervals overlap)'}")
    verdict = HOLDS if all(wins) else PARTLY if any(wins) else FAILS
    return Claim("The test-pose criterion ρ0 gives the best accuracy at the test pose "
                 "(the paper's premise)",
                 "Monte-Carlo error at the test pose, best ρ0 plan vs best plan of any other "
                 "criterion: " + "; ".join(parts), verdict)


def claim_real_chain(t: dict) -> Claim:
    frame = t["frames_and_tracker"]
    parts, wins, apart = [], [], []
    for m, group in frame.groupby("m"):
        paper, chain = (group[group.planned_for == f].iloc[0] for f in ("paper assumptions",
                                                                       "real chain"))
        wins.append(chain["mc_rho0_mm"] < paper["mc_rho0_mm"])
        apart.append(chain["mc_ci_high_mm"] < paper["mc_ci_low_mm"])
        parts.append(f"m = {m}: {paper['mc_rho0_mm']:.5f} -> {chain['mc_rho0_mm']:.5f} mm "
                     f"({pct(chain['mc_vs_paper_plan'])}, 95 % intervals "
                     f"{'disjoint' if apart[-1] else 'overlap'}; the paper plan's ρ0 "
                     f"× {paper['chain_ratio']:.2f} in the real chain)")
    inside = frame["mc_inside"].astype(bool)
    verdict = HOLDS if all(apart) else PARTLY if any(wins) else FAILS
    return Claim("(beyond the paper) Planning for the real chain (tracker frame, SMR unknown, "
                 "range-dependent noise) lowers the test-pose error against plans made with the "
                 "paper's assumptions",
                 "Monte-Carlo error at the test pose in the cell, paper-assumption plan -> "
                 "real-chain plan (hybrid, same budget): " + "; ".join(parts) + f"; predicted ρ0 "
                 f"inside the 95 % interval for {int(inside.sum())} of {len(inside)} plans",
                 verdict)


CLAIMS: tuple[Callable[[dict], Claim], ...] = (
    claim_random_gap, claim_ga_vs_gradient, claim_ga_spread, claim_3x4, claim_near_equal,
    claim_repetition_cheaper, claim_random_fast, claim_ga_faster, claim_parallel, claim_identical,
    claim_hybrid_improves, claim_monte_carlo, claim_central, claim_unmodelled, claim_real_chain,
    claim_gravity_modelled, claim_mass_error, claim_cell,
)


def claims(tables: dict) -> list[Claim]:
    return [check(tables) for check in CLAIMS]


def _factorization_gap(t4: pd.DataFrame, m: int, m0: int) -> float:
    rows = t4[t4.m == m].set_index("m0")["rho0_mm"]
    return float(rows[m0] / rows[m] - 1.0)

