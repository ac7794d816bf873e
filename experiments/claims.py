"""The paper's claims (and this study's), each checked against the experiments' tables.

A check reads the tables (by name, as :func:`experiments.report.load` returns them) and gives a
:class:`Claim`: what the paper says, what the tables measured, and a verdict, ``HOLDS``,
``PARTLY`` or ``FAILS``, by the thresholds below. The paper's numbers come from
:mod:`testbed.wu2013`; nothing measured is typed in. The checks follow the report's order: the
paper's tables and figures, then the studies beyond it (the criteria at the test pose, the real
measurement chain, errors the model does not carry, the work cell); :data:`CLAIMS` lists them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import pandas as pd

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

HOLDS, PARTLY, FAILS = "holds", "partly", "does not hold"
MC_TOLERANCE = 0.10  # empirical / predicted rho0 within 10 % for "rho0 is the real error"
NEAR_EQUAL = 0.02  # "nearly equal": within 2 %
ABOUT = 0.03  # "about x %": within 3 percentage points of x
PARALLEL_EFFICIENCY = 0.8  # speed-up per worker for "scales with the cores"


@dataclass(frozen=True)
class Claim:
    """A claim of the paper (or of this study), what the tables say, and the verdict."""

    claim: str
    measured: str
    verdict: str


def pct(x: float) -> str:
    return f"{100 * x:+.1f} %"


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

# The unmodelled-errors study (``unmodelled_errors``): does ρ0 still predict the error when the
# truth carries errors the weightless model does not, again with the arm's weight in the model,
# and with the truth's masses off by ±10 % from the model's nominal ones?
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
    rows = frame[frame.model_gravity.astype(bool) & (frame.truth == "as modelled")
                 & _masses_assumed(frame)]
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
    """The masses assumed (the nominal ones): the comparison for :func:`claim_mass_identified`."""
    frame = t["unmodelled_errors"]
    off = frame[frame.model_gravity.astype(bool) & frame.truth.str.startswith("masses")
                & _masses_assumed(frame)]
    judged = off.dropna(subset=["mc_ratio"])
    parts = [f"{truth}: MC / ρ0 {g.mc_ratio.min():.3g}-{g.mc_ratio.max():.3g}×, the error "
             f"{g.mc_vs_as_modelled.min() + 1:.3g}-{g.mc_vs_as_modelled.max() + 1:.3g}× the one "
             f"with the masses right" for truth, g in judged.groupby("truth", sort=False)]
    worse = int((judged.mc_rho0_mm >= judged.mc_uncalibrated_mm).sum())
    worst = judged.mc_ratio.max() if len(judged) else math.inf
    verdict = HOLDS if worst <= 1 + MC_TOLERANCE else PARTLY if worst < 2.0 else FAILS
    return Claim("(beyond the paper) ρ0 still predicts the error when the truth's masses (links "
                 "and tool) are off by ±10 % from the model's nominal ones, the masses assumed",
                 "; ".join(parts) + f" ({', '.join(off.scenario.unique())}{_unjudged(off)}); "
                 f"after calibration the test pose is no better than before in {worse} of "
                 f"{len(judged)} checks", verdict)


def claim_mass_identified(t: dict) -> Claim:
    """Holds where, with the weight's sag beyond the nominal masses identified (the family
    ``mass``), every check's predicted ρ0 lies inside its Monte-Carlo 95 % interval and the test
    pose is better after calibration than before; partly where the ratios are within
    ``MC_TOLERANCE`` instead."""
    frame = t["unmodelled_errors"]
    off = frame[frame.model_gravity.astype(bool) & frame.truth.str.startswith("masses")
                & ~_masses_assumed(frame)]
    judged = off.dropna(subset=["mc_ratio"])
    if not len(judged):
        return Claim(_MASS_IDENTIFIED, "no check with the masses identified could be judged"
                     + _unjudged(off), FAILS)
    inside = judged.mc_inside.astype(bool)
    better = judged.mc_rho0_mm < judged.mc_uncalibrated_mm
    within = judged.mc_ratio.between(1 - MC_TOLERANCE, 1 + MC_TOLERANCE)
    complete = len(judged) == len(off)
    verdict = (HOLDS if complete and inside.all() and better.all()
               else PARTLY if within.all() and better.all() else FAILS)
    parts = [f"{truth}: MC / ρ0 {g.mc_ratio.min():.3g}-{g.mc_ratio.max():.3g}×"
             for truth, g in judged.groupby("truth", sort=False)]
    return Claim(_MASS_IDENTIFIED, "; ".join(parts) + f" ({', '.join(off.scenario.unique())}"
                 f"{_unjudged(off)}); the prediction inside the 95 % interval in "
                 f"{int(inside.sum())} of {len(judged)} checks; after calibration the test pose is "
                 f"better than before in {int(better.sum())} of {len(judged)} (before -> after: "
                 f"{judged.mc_uncalibrated_mm.min():.3g}-{judged.mc_uncalibrated_mm.max():.3g} -> "
                 f"{judged.mc_rho0_mm.min():.2g}-{judged.mc_rho0_mm.max():.2g} mm)", verdict)


_MASS_IDENTIFIED = ("(beyond the paper) With the weight's sag beyond the nominal masses identified "
                    "([scenario] parameters + mass), ρ0 predicts the error when the truth's masses "
                    "are off by ±10 %, and calibration improves the test pose in every check")


def _masses_assumed(frame: pd.DataFrame) -> pd.Series:
    """The rows whose model took the nominal masses (every row of a table from before the
    ``model_masses`` column)."""
    if "model_masses" not in frame:
        return pd.Series(True, index=frame.index)
    return frame.model_masses.fillna("assumed") == "assumed"


def _unjudged(rows) -> str:
    """The rows' plans that no Monte-Carlo run could judge, and why (``mc_note``), as a clause."""
    refused = rows[rows.mc_ratio.isna()].drop_duplicates(["scenario", "criterion"])
    if not len(refused):
        return ""
    return "; not judged: " + ", ".join(f"the {s} {c} plan ({note})" for s, c, note in zip(
        refused.scenario, refused.criterion, refused.mc_note, strict=True))

# The work-cell study (``cell_constraints``), by its criteria table.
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


CLAIMS: tuple[Callable[[dict], Claim], ...] = (
    claim_random_gap, claim_ga_vs_gradient, claim_ga_spread, claim_3x4, claim_near_equal,
    claim_repetition_cheaper, claim_random_fast, claim_ga_faster, claim_parallel, claim_identical,
    claim_hybrid_improves, claim_monte_carlo, claim_central, claim_unmodelled, claim_real_chain,
    claim_gravity_modelled, claim_mass_error, claim_mass_identified, claim_cell,
)


def claims(tables: dict) -> list[Claim]:
    """Every claim's check, then the optional peer's where its tables are there
    (:mod:`experiments.peer_report`)."""
    from experiments.peer_report import PEER_CLAIMS

    peer = [check(tables) for check in PEER_CLAIMS]
    return [check(tables) for check in CLAIMS] + [c for c in peer if c is not None]


def _factorization_gap(t4: pd.DataFrame, m: int, m0: int) -> float:
    rows = t4[t4.m == m].set_index("m0")["rho0_mm"]
    return float(rows[m0] / rows[m] - 1.0)

